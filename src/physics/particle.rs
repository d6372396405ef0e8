//! The particle's shape (model.md, "Prolate particles"): a prolate spheroid with semi-axis
//! a = α along the axis and b = 1 (R) across it, a sphere at α = 1. Its surface in the
//! meridian plane, relative to its centre, is q(θ) = (sin θ, −a cos θ), θ ∈ [0, π] from the
//! lower tip (for the sphere, the polar angle from the pole the membrane starts at).
//!
//! The distance of a membrane point from the surface is the distance to the closest point:
//! θ* by safeguarded Newton steps in `f64`, then one Newton step in the caller's number
//! type. The signed distance (p − q(θ))·n(θ) is stationary in θ at θ*, so an error δ in θ
//! changes it by O(δ²); the one step leaves an error O(|Δp|²) in θ, O(|Δp|⁴) in the
//! distance: its first and second derivatives are exact.

use crate::scalar::Scalar;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Newton steps on the closest-point condition stop below this step in θ (radians): the
/// parameter is then exact to round-off (the root is simple on and near the surface).
pub const PARAMETER_TOLERANCE: f64 = 1e-15;
/// Most safeguarded Newton steps (quadratic convergence needs about six from the start).
pub const MAX_NEWTON_STEPS: usize = 100;
/// Largest aspect accepted: the tips' radius of curvature b²/a = 1/α stays many grid
/// spacings wide, and the figures go to α = 2.5.
pub const MAX_ASPECT: f64 = 3.0;

/// A particle on the axis: a prolate spheroid of aspect α = a/b ≥ 1 with b = R.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Particle {
    /// α = a/R: the semi-axis along the axis over the equatorial radius (1: sphere).
    pub aspect: f64,
}

impl Default for Particle {
    fn default() -> Self {
        Self::SPHERE
    }
}

/// asin(k x)/k, its limit x at k = 0 (a sphere's eccentricity).
fn asin_over(k: f64, x: f64) -> f64 {
    match k == 0.0 {
        true => x,
        false => (k * x).asin() / k,
    }
}

impl Particle {
    /// The sphere of radius R.
    pub const SPHERE: Particle = Particle { aspect: 1.0 };

    /// A spheroid of aspect α (a sphere at α = 1).
    pub fn spheroid(aspect: f64) -> Self {
        Self { aspect }
    }

    /// Whether it is a sphere (α = 1).
    pub fn is_sphere(&self) -> bool {
        self.aspect == 1.0
    }

    /// The semi-axis a along the axis (R): neighbours touch at the spacing 2a.
    pub fn half_length(&self) -> f64 {
        self.aspect
    }

    /// The spacing at which two neighbours on the axis touch: L = 2a (2R for spheres).
    pub fn contact_spacing(&self) -> f64 {
        2.0 * self.half_length()
    }

    /// The surface point at θ relative to the centre: (r, Δz).
    pub fn point(&self, theta: f64) -> (f64, f64) {
        (theta.sin(), -self.aspect * theta.cos())
    }

    /// The radius of the surface at height Δz from the centre (0 beyond the tips).
    pub fn radius_at(&self, dz: f64) -> f64 {
        let t = dz / self.aspect;
        (1.0 - t * t).max(0.0).sqrt()
    }

    /// |q′(θ)| = √(cos²θ + a² sin²θ) from sin θ and cos θ.
    #[inline]
    fn speed<D: Scalar>(&self, s: D, c: D) -> D {
        (c * c + s * s * (self.aspect * self.aspect)).sqrt()
    }

    /// The slope dr/dz of the surface at θ: cot θ / a.
    pub fn slope(&self, theta: f64) -> f64 {
        theta.cos() / (self.aspect * theta.sin())
    }

    /// The neck radius of the catenoid that leaves the surface tangentially at θ:
    /// r / √(1 + (dr/dz)²) = a sin²θ / |q′(θ)| (sin²θ for a sphere).
    pub fn tangent_neck(&self, theta: f64) -> f64 {
        let (s, c) = theta.sin_cos();
        self.aspect * s * s / self.speed(s, c)
    }

    /// The closest-point condition f(θ) = (p − q(θ))·q′(θ) and its derivative in θ, from one
    /// sine and cosine (cos 2θ = c² − s²: the trigonometry had been a third of a prolate
    /// particle's solve).
    #[inline]
    fn condition<D: Scalar>(&self, r: D, dz: D, theta: D) -> (D, D) {
        let a = self.aspect;
        let (s, c) = theta.sin_cos();
        let f = r * c + dz * s * a + s * c * (a * a - 1.0);
        let df = -r * s + dz * c * a + (c * c - s * s) * (a * a - 1.0);
        (f, df)
    }

    /// θ* of the point (r ≥ 0, Δz from the centre): f(0) = r ≥ 0 ≥ −r = f(π) brackets it,
    /// and Newton steps that leave the bracket are replaced by bisection.
    pub fn closest(&self, r: f64, dz: f64) -> f64 {
        if self.is_sphere() {
            return r.atan2(-dz);
        }
        let (mut lo, mut hi) = (0.0, PI);
        let mut t = r.atan2(-dz / self.aspect);
        for _ in 0..MAX_NEWTON_STEPS {
            let (f, df) = self.condition(r, dz, t);
            if f == 0.0 {
                break;
            }
            match f > 0.0 {
                true => lo = t,
                false => hi = t,
            }
            let newton = t - f / df;
            // (A Newton step below the tolerance is the root, even where it rests on the
            // bracket's edge: bisecting away from it took some 50 more steps back.)
            if (newton - t).abs() < PARAMETER_TOLERANCE {
                return newton;
            }
            let next = match newton > lo && newton < hi {
                true => newton,
                false => 0.5 * (lo + hi),
            };
            let step = (next - t).abs();
            t = next;
            if step < PARAMETER_TOLERANCE || hi - lo < PARAMETER_TOLERANCE {
                break;
            }
        }
        t
    }

    /// The signed distance of the membrane point (r, Δz from the centre) from the surface
    /// (negative inside), with exact derivatives for dual numbers.
    #[inline]
    pub fn distance<D: Scalar>(&self, r: D, dz: D) -> D {
        if self.is_sphere() {
            return (r * r + dz * dz).sqrt() - 1.0;
        }
        let r = if r.re() < 0.0 { -r } else { r };
        let t0 = D::from(self.closest(r.re(), dz.re()));
        let (f, df) = self.condition(r, dz, t0);
        let t = t0 - f / df;
        let a = self.aspect;
        let (s, c) = t.sin_cos();
        (r * s * a - dz * c - a) / self.speed(s, c)
    }

    /// k = √(a² − 1) (the eccentricity times a).
    fn k(&self) -> f64 {
        (self.aspect * self.aspect - 1.0).max(0.0).sqrt()
    }

    /// G(c) with dA = 2π dG: the area between the lower tip and θ is 2π(G(1) − G(cos θ)).
    fn area_primitive(&self, c: f64) -> f64 {
        let (a, k) = (self.aspect, self.k());
        let g = (a * a - k * k * c * c).max(0.0).sqrt();
        0.5 * c * g + 0.5 * a * asin_over(k / a, c)
    }

    /// The surface area, 2π(1 + (a/e) asin e) with e = k/a (4π for the sphere).
    pub fn area(&self) -> f64 {
        4.0 * PI * self.area_primitive(1.0)
    }

    /// The area of the zone θ ∈ [θ₁, θ₂] (from the lower tip).
    pub fn zone_area(&self, theta1: f64, theta2: f64) -> f64 {
        2.0 * PI * (self.area_primitive(theta1.cos()) - self.area_primitive(theta2.cos()))
    }

    /// The fraction of the area in the zone θ ∈ [θ₁, θ₂] ((cos θ₁ − cos θ₂)/2 for a sphere).
    pub fn zone_fraction(&self, theta1: f64, theta2: f64) -> f64 {
        match self.is_sphere() {
            true => (theta1.cos() - theta2.cos()) / 2.0,
            false => self.zone_area(theta1, theta2) / self.area(),
        }
    }

    /// The bending energy of the bare surface, 2∫M² dA = ½∫(k₁ + k₂)² dA (8π for any
    /// sphere): with c = cos θ and g = √(a² − k²c²) the integrand is
    /// πa²(g⁻⁵ + 2g⁻³ + g⁻¹) dc, integrated in closed form.
    pub fn bending(&self) -> f64 {
        let (a, k) = (self.aspect, self.k());
        let a2 = a * a;
        let i5 = 2.0 * (a2 + 2.0) / (3.0 * a2 * a2);
        let i3 = 2.0 / a2;
        let i1 = 2.0 * asin_over(k / a, 1.0) / a;
        PI * a2 * (i5 + 2.0 * i3 + i1)
    }

    /// The principal curvatures (meridional, azimuthal) and the area per unit θ, 2πr|q′|,
    /// at θ (outward normal; both curvatures positive).
    pub fn curvatures(&self, theta: f64) -> (f64, f64, f64) {
        let (a, (s, c)) = (self.aspect, theta.sin_cos());
        let g = self.speed(s, c);
        (a / (g * g * g), a / g, 2.0 * PI * s * g)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sphere_has_its_closed_forms() {
        let p = Particle::SPHERE;
        assert!((p.area() - 4.0 * PI).abs() < 1e-14);
        assert!((p.bending() - 8.0 * PI).abs() < 1e-13);
        assert!((p.zone_area(0.0, 1.0) - 2.0 * PI * (1.0 - 1f64.cos())).abs() < 1e-14);
    }

    /// The area against a fine trapezoid sum of the area per unit θ, for the closed form's
    /// eccentric branch.
    #[test]
    fn spheroid_area_and_zones_match_their_integrals() {
        let p = Particle::spheroid(2.0);
        let n = 200_000;
        let h = PI / n as f64;
        let sum: f64 = (0..=n)
            .map(|i| {
                let w = if i == 0 || i == n { 0.5 } else { 1.0 };
                w * p.curvatures(i as f64 * h).2 * h
            })
            .sum();
        assert!((p.area() - sum).abs() < 1e-8, "{} vs {sum}", p.area());
        let half = p.zone_area(0.0, PI / 2.0);
        assert!((half - 0.5 * p.area()).abs() < 1e-12);
    }

    /// Newton's path at an aspect next to 1 finds the sphere's radial closest point.
    #[test]
    fn the_closest_point_of_a_near_sphere_is_radial() {
        let p = Particle::spheroid(1.0 + 1e-12);
        for (r, dz) in [(0.6, -1.6), (1.2, 0.3), (0.01, 0.9)] {
            let t = p.closest(r, dz);
            assert!((t - r.atan2(-dz)).abs() < 1e-10, "({r}, {dz}): {t}");
            let d = (r * r + dz * dz).sqrt() - 1.0;
            assert!((p.distance(r, dz) - d).abs() < 1e-10);
        }
    }

    /// The closest point on a polygon of `n` vertices on the ellipse, refined on its best
    /// segment's neighbourhood by golden-section search on the exact ellipse: an
    /// independent brute-force distance.
    fn brute_force(p: Particle, r: f64, dz: f64, n: usize) -> f64 {
        let d2 = |t: f64| {
            let (qr, qz) = p.point(t);
            (r - qr).powi(2) + (dz - qz).powi(2)
        };
        let h = PI / n as f64;
        let k = (0..=n)
            .min_by(|&i, &j| d2(i as f64 * h).total_cmp(&d2(j as f64 * h)))
            .unwrap();
        let (mut lo, mut hi) = (
            (k as f64 - 1.0).max(0.0) * h,
            (k as f64 + 1.0).min(n as f64) * h,
        );
        let g = 0.5 * (5f64.sqrt() - 1.0);
        for _ in 0..200 {
            let (m1, m2) = (hi - g * (hi - lo), lo + g * (hi - lo));
            match d2(m1) < d2(m2) {
                true => hi = m2,
                false => lo = m1,
            }
        }
        let t = 0.5 * (lo + hi);
        let inside = (r * r + (dz / p.aspect).powi(2)) < 1.0;
        let d = d2(t).sqrt();
        if inside { -d } else { d }
    }

    /// Points in the shell |d| ≤ 0.5 around spheroids of aspect 1.3, 2 and 3 (where a
    /// membrane can be), against the brute-force closest point: the issue asks 1e-9; held
    /// to 1e-13 here, since the golden-section search brackets θ to round-off and the
    /// distance is stationary in θ (measured 7.8e-16).
    #[test]
    fn the_distance_is_that_of_the_closest_point() {
        let mut seed: u64 = 0x9E3779B97F4A7C15;
        let mut uniform = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut worst = 0.0f64;
        for aspect in [1.3, 2.0, 3.0] {
            let p = Particle::spheroid(aspect);
            for _ in 0..300 {
                let (t, d) = (PI * uniform(), 0.5 * (2.0 * uniform() - 1.0));
                let (qr, qz) = p.point(t);
                let (k1, k2, _) = p.curvatures(t);
                // Stay outside the evolute: |d| below the meridian's radius of curvature.
                let d = d.max(-0.9 / k1.max(k2));
                let g = (t.cos().powi(2) + (aspect * t.sin()).powi(2)).sqrt();
                let (r, dz) = (qr + d * aspect * t.sin() / g, qz - d * t.cos() / g);
                let exact = p.distance(r, dz);
                worst = worst.max((exact - brute_force(p, r, dz, 4000)).abs());
                assert!(
                    (exact - d).abs() < 1e-12,
                    "α = {aspect}, θ = {t}, d = {d}: {exact}"
                );
            }
        }
        assert!(worst < 1e-13, "worst {worst}");
    }

    /// The closest point is Newton's root to round-off, not the bracket's: one more Newton
    /// step from it moves θ by less than [`PARAMETER_TOLERANCE`] (at most 4.3e-16 measured
    /// over the grid; θ ≈ 1 has an ulp of 2.2e-16). At (1.72, −0.92) the root fell on the
    /// bracket's edge and the search bisected away from it, ending 1.1e-15 off after 54
    /// steps.
    #[test]
    fn the_closest_point_is_the_newton_root() {
        let p = Particle::spheroid(2.0);
        let grid = (0..12)
            .flat_map(|i| (0..25).map(move |j| (0.05 + 0.25 * i as f64, -3.0 + 0.25 * j as f64)));
        for (r, dz) in std::iter::once((1.7194388777555112, -0.9224058432917943)).chain(grid) {
            let t = p.closest(r, dz);
            let (f, df) = p.condition(r, dz, t);
            assert!(
                (f / df).abs() < PARAMETER_TOLERANCE,
                "({r}, {dz}): θ = {t}, Newton step {:e}",
                f / df
            );
        }
    }

    /// First and second derivatives through num-dual against central differences of the
    /// value, step 1e-4 (truncation ~1e-9 f‴ and ~1e-9 f⁗ near the tip, where derivatives
    /// grow; round-off ~1e-16/h² ≈ 1e-8 for the second): tolerances 1e-7 and 1e-6.
    #[test]
    fn distance_derivatives_are_exact() {
        use nalgebra::SVector;
        use num_dual::{gradient, hessian};
        let p = Particle::spheroid(2.0);
        for (r, dz) in [
            (0.9, -0.5),
            (0.3, -2.05),
            (1.1, 0.7),
            (0.05, 1.9),
            (0.6, -1.8),
        ] {
            let f = |v: SVector<f64, 2>| p.distance(v[0], v[1]);
            let x = SVector::from([r, dz]);
            let (_, g) = gradient(|v| p.distance(v[0], v[1]), &x);
            let (_, _, h) = hessian(|v| p.distance(v[0], v[1]), &x);
            for i in 0..2 {
                let e = |k: usize, s: f64| SVector::from_fn(|j, _| if j == k { s } else { 0.0 });
                let fd = (f(x + e(i, 1e-4)) - f(x - e(i, 1e-4))) / 2e-4;
                assert!(
                    (g[i] - fd).abs() < 1e-7,
                    "∂{i} at ({r}, {dz}): {} vs {fd}",
                    g[i]
                );
                for j in 0..2 {
                    let s = 1e-4;
                    let fd2 = (f(x + e(i, s) + e(j, s))
                        - f(x + e(i, s) - e(j, s))
                        - f(x - e(i, s) + e(j, s))
                        + f(x - e(i, s) - e(j, s)))
                        / (4.0 * s * s);
                    assert!(
                        (h[(i, j)] - fd2).abs() < 1e-6,
                        "∂{i}∂{j}: {} vs {fd2}",
                        h[(i, j)]
                    );
                }
            }
        }
    }
}
