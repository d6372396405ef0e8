//! The enveloped particle (model.md, "The end of wrapping"): the particle enclosed by a
//! closed spherical shell at distance d from its surface, joined to the flat membrane by a
//! neck of vanishing radius (which costs nothing). Per particle
//!
//! E_env(ρ, u, σ̃) = min_d 8π + 4π(1 + d)² (u V̂(d) + σ̃),  V̂(d) = e^(−2d/ρ) − 2e^(−d/ρ),
//!
//! the bending of any sphere being 8π. The minimiser is d* ≈ ρ²(1 − σ̃/u); as ρ → 0,
//! E_env → 4π(2 − u + σ̃).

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

/// The enveloped state of one particle: its energy and parts (in κ), and the shell distance.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Enveloped {
    pub energy: f64,
    pub bending: f64,
    pub adhesion: f64,
    /// σ̃ times the shell's area.
    pub tension: f64,
    /// d*: the shell's distance from the particle's surface (units of R).
    pub distance: f64,
}

/// The shell energy at distance d, generic so that one formula gives f, f' and f''.
fn shell<D: Scalar>(d: D, rho: f64, u: f64, sigma: f64) -> D {
    let e = (-d / rho).exp();
    let v = e * e - e * 2.0;
    let area = (d + 1.0).powi(2) * (4.0 * PI);
    area * (v * u + sigma) + 8.0 * PI
}

/// f'(d) and f''(d).
fn slope_and_curvature(d: f64, rho: f64, u: f64, sigma: f64) -> (f64, f64) {
    let (_, g, h) = second_derivative(|d| shell(d, rho, u, sigma), d);
    (g, h)
}

/// The enveloped state at (ρ, u, σ̃): the minimum over d ≥ 0 of the shell energy in the
/// potential's well (the local minimum next to the particle; a shell drifting away from an
/// unattractive particle is not an enveloped state).
pub fn enveloped(rho: f64, u: f64, sigma: f64) -> Enveloped {
    let d = shell_distance(rho, u, sigma);
    let area = 4.0 * PI * (1.0 + d).powi(2);
    let e = (-d / rho).exp();
    let adhesion = area * u * (e * e - 2.0 * e);
    let tension = area * sigma;
    Enveloped {
        energy: 8.0 * PI + adhesion + tension,
        bending: 8.0 * PI,
        adhesion,
        tension,
        distance: d,
    }
}

/// d*: 0 where f'(0) ≥ 0 (no attraction beyond the tension), else the root of f' in the
/// well, by Newton steps kept inside a bracket (bisection where Newton leaves it).
fn shell_distance(rho: f64, u: f64, sigma: f64) -> f64 {
    let slope = |d: f64| slope_and_curvature(d, rho, u, sigma).0;
    if slope(0.0) >= 0.0 {
        return 0.0;
    }
    let mut hi = rho;
    while slope(hi) < 0.0 && hi < MAX_RANGES * rho {
        hi *= 2.0;
    }
    let (mut lo, mut d) = (0.0, (rho * rho * (1.0 - sigma / u)).clamp(0.0, hi));
    for _ in 0..MAX_STEPS {
        let (g, h) = slope_and_curvature(d, rho, u, sigma);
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

#[cfg(test)]
mod tests {
    use super::*;

    /// model.md's examples, printed to 5 decimals (so ±5e-6).
    #[test]
    fn model_md_examples() {
        for (rho, u, e) in [
            (0.1, 3.0, -12.98328),
            (0.1, 7.5, -70.15732),
            (0.1, 10.0, -101.92068),
            (0.01, 3.0, -12.57018),
        ] {
            let env = enveloped(rho, u, 0.0);
            assert!((env.energy - e).abs() < 5e-6, "ρ = {rho}, u = {u}: {env:?}");
        }
    }

    /// The minimiser is stationary to round-off and below a fine scan of the well.
    #[test]
    fn the_distance_minimises_the_shell_energy() {
        for (rho, u, sigma) in [(0.1, 3.0, 0.0), (0.01, 7.0, 0.5), (0.3, 2.5, 1.0)] {
            let env = enveloped(rho, u, sigma);
            let (g, h) = slope_and_curvature(env.distance, rho, u, sigma);
            assert!(g.abs() < 1e-9 * h, "f' = {g} at {env:?}");
            let f = |d: f64| shell(d, rho, u, sigma);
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
            let gap = |rho: f64| (enveloped(rho, u, sigma).energy - limit).abs();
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
        let env = enveloped(0.1, 0.5, 1.0);
        assert_eq!(env.distance, 0.0);
        assert!((env.energy - 4.0 * PI * (2.0 - 0.5 + 1.0)).abs() < 1e-12);
    }
}
