//! The enveloped particle (model.md, "The end of wrapping"): the particle enclosed by a
//! closed shell at distance d from its surface (its parallel surface), joined to the flat
//! membrane by a neck of vanishing radius (which costs nothing). Per particle
//!
//! E_env(ρ, u, σ̃, m̃) = min_d B(d) − 2m̃ I(d) + A(d) (u V̂(d) + σ̃ + 2m̃²),
//! V̂(d) = e^(−2d/ρ) − 2e^(−d/ρ),
//!
//! with B(d), I(d) = ∫2M dA and A(d) the shell's bending energy, integrated mean curvature
//! and area: 2∫(M − m̃)² dA over the shell less the flat membrane's 2m̃² per unit of its area
//! (model.md, "Spontaneous curvature m"; M > 0 where the membrane curves around the
//! particle). For a sphere B = 8π, I = 8π(1 + d) and A = 4π(1 + d)²: at m̃ = 0 the minimiser
//! is d* ≈ ρ²(1 − σ̃/u) and as ρ → 0, E_env → 8π(1 − m̃)² + 4π(σ̃ − u).
//! For a spheroid the shell's principal curvatures are k_i/(1 + d k_i) and its area element
//! (1 + d k₁)(1 + d k₂) dA, integrated by Gauss–Legendre quadrature in cos θ (the integrand
//! is analytic there); as ρ → 0, E_env → B(0) − (u − σ̃) A(0), the bare spheroid's integrals.

use super::particle::Particle;
use crate::scalar::Scalar;
use num_dual::second_derivative;
use std::f64::consts::PI;

/// Newton steps on f'(d) = 0 stop once a step is below this (in units of R): the shell
/// distance is then exact to round-off (f is smooth and f'' > 0 there).
pub const DISTANCE_TOLERANCE: f64 = 1e-14;
/// Most Newton or bisection steps (quadratic convergence needs about ten).
pub const MAX_STEPS: usize = 200;
/// The search for the far end of the bracket stops this many ranges ρ out: beyond it the
/// potential is below e^(−60) and f' has the sign of its tension and curvature terms.
pub const MAX_RANGES: f64 = 60.0;
/// Gauss–Legendre nodes of a spheroid's shell integrals: the integrand in cos θ is analytic
/// with its nearest singularity at cos θ = ±a/k, so the rule converges geometrically (at
/// α = 3 to round-off with about 60; tested against the closed forms).
pub const QUADRATURE_NODES: usize = 128;

/// The enveloped state of one particle: its energy and parts (in κ), and the shell distance.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Enveloped {
    /// Total energy (κ).
    pub energy: f64,
    /// Bending energy (κ): 2∫(M − m̃)² dA over the shell less 2m̃² per unit of its area.
    pub bending: f64,
    /// Adhesion energy (κ).
    pub adhesion: f64,
    /// σ̃ times the shell's area.
    pub tension: f64,
    /// d*: the shell's distance from the particle's surface (units of R).
    pub distance: f64,
}

/// The particle's surface as the shell integrals need it.
enum Surface {
    /// Closed forms.
    Sphere,
    /// Per quadrature node: the principal curvatures and the area weight.
    Spheroid(Vec<(f64, f64, f64)>),
}

impl Surface {
    fn of(particle: Particle) -> Self {
        if particle.is_sphere() {
            return Surface::Sphere;
        }
        // The rule is the same for every spheroid: computed once.
        static RULE: std::sync::OnceLock<Vec<(f64, f64)>> = std::sync::OnceLock::new();
        let nodes = RULE
            .get_or_init(|| gauss_legendre(QUADRATURE_NODES))
            .iter()
            .map(|&(c, w)| {
                let (k1, k2, da) = particle.curvatures(c.acos());
                // dθ = dc / sin θ.
                (k1, k2, w * da / (1.0 - c * c).sqrt())
            })
            .collect();
        Surface::Spheroid(nodes)
    }

    /// The shell's bending energy B(d) = 2∫M² dA and area A(d).
    #[cfg(test)]
    fn shell<D: Scalar>(&self, d: D) -> (D, D) {
        let (b, _, a) = self.integrals(d);
        (b, a)
    }

    /// The shell's 2∫M² dA, ∫2M dA and area (the principal curvatures of the parallel
    /// surface are k_i/(1 + d k_i), its area element (1 + d k₁)(1 + d k₂) dA).
    fn integrals<D: Scalar>(&self, d: D) -> (D, D, D) {
        match self {
            Surface::Sphere => (
                D::from(8.0 * PI),
                (d + 1.0) * (8.0 * PI),
                (d + 1.0).powi(2) * (4.0 * PI),
            ),
            Surface::Spheroid(nodes) => nodes.iter().fold(
                (D::zero(), D::zero(), D::zero()),
                |(b, i, a), &(k1, k2, w)| {
                    let (s1, s2) = (d * k1 + 1.0, d * k2 + 1.0);
                    let stretch = s1 * s2;
                    let sum = s2 * k1 + s1 * k2;
                    (
                        b + sum * sum / stretch * (0.5 * w),
                        i + sum * w,
                        a + stretch * w,
                    )
                },
            ),
        }
    }

    /// The shell's bending relative to the flat membrane at spontaneous curvature `m`,
    /// B − 2m I + 2m² A, and its area.
    fn bending_and_area<D: Scalar>(&self, d: D, m: f64) -> (D, D) {
        let (b, i, a) = self.integrals(d);
        match m == 0.0 {
            true => (b, a),
            false => (b - i * (2.0 * m) + a * (2.0 * m * m), a),
        }
    }

    /// The shell energy at distance d, generic so that one formula gives f, f' and f''.
    fn energy<D: Scalar>(&self, d: D, rho: f64, u: f64, bilayer: Bilayer) -> D {
        let e = (-d / rho).exp();
        let v = e * e - e * 2.0;
        let (bending, area) = self.bending_and_area(d, bilayer.m);
        area * (v * u + bilayer.sigma) + bending
    }

    /// f'(d) and f''(d).
    fn slope_and_curvature(&self, d: f64, rho: f64, u: f64, bilayer: Bilayer) -> (f64, f64) {
        let (_, g, h) = second_derivative(|d| self.energy(d, rho, u, bilayer), d);
        (g, h)
    }
}

/// The n-point Gauss–Legendre rule on [−1, 1]: nodes (roots of P_n, by Newton from
/// Chebyshev-like guesses) and weights.
fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    (0..n)
        .map(|i| {
            let mut x = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            let mut dp = 1.0;
            for _ in 0..MAX_STEPS {
                let (mut p0, mut p1) = (1.0, x);
                for k in 2..=n {
                    let k = k as f64;
                    (p0, p1) = (p1, ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k);
                }
                dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                let step = p1 / dp;
                x -= step;
                if step.abs() < DISTANCE_TOLERANCE {
                    break;
                }
            }
            (x, 2.0 / ((1.0 - x * x) * dp * dp))
        })
        .collect()
}

/// The membrane's own parameters besides its adhesion: the tension σ̃ (the multiplier of
/// its area) and the spontaneous curvature m̃ = mR.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Bilayer {
    /// σ̃ = σR²/κ.
    pub sigma: f64,
    /// m̃ = mR (> 0: the membrane curves spontaneously around the particles).
    pub m: f64,
}

impl Bilayer {
    /// A membrane at tension σ̃ without spontaneous curvature.
    pub fn tension(sigma: f64) -> Self {
        Self { sigma, m: 0.0 }
    }
}

/// The enveloped state at (ρ, u, σ̃, m̃): the minimum over d ≥ 0 of the shell energy in the
/// potential's well (the local minimum next to the particle; a shell drifting away from an
/// unattractive particle is not an enveloped state).
pub fn enveloped(particle: Particle, rho: f64, u: f64, bilayer: Bilayer) -> Enveloped {
    let surface = Surface::of(particle);
    let d = shell_distance(&surface, rho, u, bilayer);
    let (bending, area) = surface.bending_and_area(d, bilayer.m);
    let e = (-d / rho).exp();
    let adhesion = area * u * (e * e - 2.0 * e);
    let tension = area * bilayer.sigma;
    Enveloped {
        energy: bending + adhesion + tension,
        bending,
        adhesion,
        tension,
        distance: d,
    }
}

/// d*: 0 where f'(0) ≥ 0 (no attraction beyond the tension), else the root of f' in the
/// well, by Newton steps kept inside a bracket (bisection where Newton leaves it).
fn shell_distance(surface: &Surface, rho: f64, u: f64, bilayer: Bilayer) -> f64 {
    let slope = |d: f64| surface.slope_and_curvature(d, rho, u, bilayer).0;
    if slope(0.0) >= 0.0 {
        return 0.0;
    }
    let mut hi = rho;
    while slope(hi) < 0.0 && hi < MAX_RANGES * rho {
        hi *= 2.0;
    }
    let guess = rho * rho * (1.0 - bilayer.sigma / u);
    let (mut lo, mut d) = (0.0, guess.clamp(0.0, hi));
    for _ in 0..MAX_STEPS {
        let (g, h) = surface.slope_and_curvature(d, rho, u, bilayer);
        match g < 0.0 {
            true => lo = d,
            false => hi = d,
        }
        let newton = d - g / h;
        let next = match h > 0.0 && newton > lo && newton < hi {
            true => newton,
            false => 0.5 * (lo + hi),
        };
        let step = (next - d).abs();
        d = next;
        if step < DISTANCE_TOLERANCE || hi - lo < DISTANCE_TOLERANCE {
            break;
        }
    }
    d
}

/// Spontaneous curvature from which the engulfed sphere's closed neck is stable for every u.
const NECK_ALWAYS_CLOSED: f64 = 0.5;

/// The contact limit's lowest u at which an engulfed sphere (R = κ = 1) on a flat
/// tensionless membrane stays engulfed (docs/model.md, "Spontaneous curvature"): its closed
/// neck is stable while the mean curvatures on its two sides sum to at most 2m̃ (the neck
/// condition), the free membrane's at the contact line being 1 − √(u/2) (the contact
/// curvature condition) and the flat membrane's 0: u ≥ 2(1 − 2m̃)², every u from m̃ = 1/2 on.
/// Derived, not confirmed by the solver to better than a few hundredths (model.md).
pub fn engulfment_limit(m: f64) -> f64 {
    if m >= NECK_ALWAYS_CLOSED {
        0.0
    } else {
        2.0 * (1.0 - 2.0 * m).powi(2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The engulfment limit: u = 2 without spontaneous curvature (engulfment and binding
    /// coincide), 2 − 8m̃ to first order, 0 at m̃ = 1/2 (a bud of the particle's radius on a
    /// flat membrane is the limit shape of the neck condition with no adhesion at all).
    #[test]
    fn engulfment_limit_at_its_exact_points() {
        assert_eq!(engulfment_limit(0.0), 2.0);
        assert_eq!(engulfment_limit(0.5), 0.0);
        assert_eq!(engulfment_limit(0.7), 0.0);
        let h = 1e-6;
        let slope = (engulfment_limit(h) - engulfment_limit(-h)) / (2.0 * h);
        assert!((slope + 8.0).abs() < 1e-8, "{slope}");
    }

    /// model.md's examples, printed to 5 decimals (so ±5e-6).
    #[test]
    fn model_md_examples() {
        for (rho, u, e) in [
            (0.1, 3.0, -12.98328),
            (0.1, 7.5, -70.15732),
            (0.1, 10.0, -101.92068),
            (0.01, 3.0, -12.57018),
        ] {
            let env = enveloped(Particle::SPHERE, rho, u, Bilayer::default());
            assert!((env.energy - e).abs() < 5e-6, "ρ = {rho}, u = {u}: {env:?}");
        }
    }

    /// The minimiser is stationary to round-off and below a fine scan of the well.
    #[test]
    fn the_distance_minimises_the_shell_energy() {
        for (rho, u, sigma) in [(0.1, 3.0, 0.0), (0.01, 7.0, 0.5), (0.3, 2.5, 1.0)] {
            let env = enveloped(Particle::SPHERE, rho, u, Bilayer::tension(sigma));
            let surface = Surface::of(Particle::SPHERE);
            let (g, h) = surface.slope_and_curvature(env.distance, rho, u, Bilayer::tension(sigma));
            assert!(g.abs() < 1e-9 * h, "f' = {g} at {env:?}");
            let f = |d: f64| surface.energy(d, rho, u, Bilayer::tension(sigma));
            let scan = (0..=20000).map(|k| f(k as f64 * 5.0 * rho / 20000.0));
            let least = scan.fold(f64::INFINITY, f64::min);
            assert!(env.energy <= least + 1e-12, "{env:?} vs scan {least}");
            assert!((env.energy - f(env.distance)).abs() < 1e-12);
        }
    }

    /// The contact limit: E_env → 4π(2 − u + σ̃). The gap closes as ρ² (d* ≈ ρ²(1 − σ̃/u)
    /// gains the area 8πd*(u − σ̃)): halving ρ quarters it.
    #[test]
    fn contact_limit() {
        for (u, sigma) in [(3.0, 0.0), (5.0, 1.0)] {
            let limit = 4.0 * PI * (2.0 - u + sigma);
            let gap = |rho: f64| {
                (enveloped(Particle::SPHERE, rho, u, Bilayer::tension(sigma)).energy - limit).abs()
            };
            for rho in [0.01, 0.001] {
                let order = (gap(rho) / gap(rho / 2.0)).log2();
                assert!((order - 2.0).abs() < 0.02, "ρ = {rho}: order {order}");
            }
            let lead = 4.0 * PI * (u - sigma).powi(2) / u;
            let rho = 1e-3;
            assert!((gap(rho) / (rho * rho) - lead).abs() < 0.01 * lead);
        }
    }

    #[test]
    fn no_attraction_leaves_the_shell_on_the_particle() {
        let env = enveloped(Particle::SPHERE, 0.1, 0.5, Bilayer::tension(1.0));
        assert_eq!(env.distance, 0.0);
        assert!((env.energy - 4.0 * PI * (2.0 - 0.5 + 1.0)).abs() < 1e-12);
    }

    /// The quadrature against the bare spheroid's closed forms (d = 0), and the shell of a
    /// spheroid of aspect 1 + 1e-9 against the sphere's closed forms at d ≠ 0: its bending
    /// to round-off (measured 1.6e-13), its area to the aspect's own effect
    /// (dA/dα · 1e-9 = 8π/3 · 1e-9 ≈ 8.4e-9 at d = 0; measured ≤ 1.1e-8 up to d = 0.3).
    #[test]
    fn spheroid_shells_match_the_closed_forms() {
        for aspect in [1.5, 2.0, 3.0] {
            let p = Particle::spheroid(aspect);
            let (b, a): (f64, f64) = Surface::of(p).shell(0.0);
            assert!((b - p.bending()).abs() < 1e-11 * b, "α = {aspect}: B {b}");
            assert!((a - p.area()).abs() < 1e-12 * a, "α = {aspect}: A {a}");
        }
        let near = Surface::of(Particle::spheroid(1.0 + 1e-9));
        for d in [0.0f64, 0.01, 0.3] {
            let (b, a): (f64, f64) = near.shell(d);
            let (bs, as_): (f64, f64) = Surface::Sphere.shell(d);
            assert!((b - bs).abs() < 1e-12 && (a - as_).abs() < 2e-8, "d = {d}");
        }
    }

    /// The enveloped spheroid in the contact limit: E_env → B(0) − (u − σ̃) A(0), the gap
    /// closing as ρ² like the sphere's; and its distance minimises the shell energy.
    #[test]
    fn enveloped_spheroid_contact_limit() {
        let p = Particle::spheroid(2.0);
        let (u, sigma) = (6.0, 0.5);
        let limit = p.bending() - (u - sigma) * p.area();
        let gap = |rho: f64| enveloped(p, rho, u, Bilayer::tension(sigma)).energy - limit;
        let order = (gap(0.002) / gap(0.001)).log2();
        assert!(
            gap(0.001) < 0.0 && (order - 2.0).abs() < 0.02,
            "order {order}"
        );
        let env = enveloped(p, 0.05, u, Bilayer::tension(sigma));
        let f = |d: f64| Surface::of(p).energy(d, 0.05, u, Bilayer::tension(sigma));
        let scan = (0..=4000).map(|k| f(k as f64 * 0.25 / 4000.0));
        let least = scan.fold(f64::INFINITY, f64::min);
        assert!(env.energy <= least + 1e-12 && (env.energy - f(env.distance)).abs() < 1e-12);
    }

    /// The sphere with spontaneous curvature against its closed form,
    /// f(d) = 8π(1 − m̃(1 + d))² + 4π(1 + d)²(u V̂(d) + σ̃), minimised here by golden
    /// sections on the well (independent of the Newton steps): equal to 1e-12 (the issue asks
    /// 1e-9; both minimise to round-off).
    #[test]
    fn sphere_with_spontaneous_curvature_matches_its_closed_form() {
        let closed = |d: f64, rho: f64, u: f64, b: Bilayer| {
            let e = (-d / rho).exp();
            let v = e * e - 2.0 * e;
            8.0 * PI * (1.0 - b.m * (1.0 + d)).powi(2)
                + 4.0 * PI * (1.0 + d).powi(2) * (u * v + b.sigma)
        };
        for (rho, u, sigma, m) in [
            (0.1, 3.0, 0.0, 0.3),
            (0.05, 4.0, 0.5, -0.5),
            (0.01, 2.5, 1.0, 0.5),
        ] {
            let b = Bilayer { sigma, m };
            let env = enveloped(Particle::SPHERE, rho, u, b);
            let f = |d: f64| closed(d, rho, u, b);
            let (mut lo, mut hi) = (0.0, 3.0 * rho);
            let g = (5f64.sqrt() - 1.0) / 2.0;
            for _ in 0..200 {
                let (a, c) = (hi - g * (hi - lo), lo + g * (hi - lo));
                match f(a) < f(c) {
                    true => hi = c,
                    false => lo = a,
                }
            }
            let least = f(0.5 * (lo + hi));
            assert!(
                (env.energy - least).abs() < 1e-12,
                "{b:?}: {} vs {least}",
                env.energy
            );
            let parts = env.bending + env.adhesion + env.tension;
            assert!((parts - env.energy).abs() < 1e-12);
        }
    }

    /// The contact limit with spontaneous curvature: E_env → 8π(1 − m̃)² + 4π(σ̃ − u), the gap
    /// closing as ρ².
    #[test]
    fn contact_limit_with_spontaneous_curvature() {
        for (u, sigma, m) in [(3.0, 0.0, 0.4), (5.0, 1.0, -0.3)] {
            let b = Bilayer { sigma, m };
            let limit = 8.0 * PI * (1.0 - m).powi(2) + 4.0 * PI * (sigma - u);
            let gap = |rho: f64| (enveloped(Particle::SPHERE, rho, u, b).energy - limit).abs();
            let order = (gap(0.002) / gap(0.001)).log2();
            assert!((order - 2.0).abs() < 0.02, "{b:?}: order {order}");
        }
    }

    /// A spheroid's integrated mean curvature: at aspect 1 + 1e-9 the sphere's 8π(1 + d) to
    /// the aspect's own effect (≈ 1e-8), and m̃ = 0 leaves the bending as it was bit for bit.
    #[test]
    fn spheroid_mean_curvature_integral() {
        let near = Surface::of(Particle::spheroid(1.0 + 1e-9));
        for d in [0.0f64, 0.01, 0.3] {
            let (_, i, _): (f64, f64, f64) = near.integrals(d);
            assert!((i - 8.0 * PI * (1.0 + d)).abs() < 5e-8, "d = {d}: {i}");
        }
        let s = Surface::of(Particle::spheroid(2.0));
        let (b, a): (f64, f64) = s.shell(0.02);
        assert_eq!(s.bending_and_area(0.02, 0.0), (b, a));
    }
}
