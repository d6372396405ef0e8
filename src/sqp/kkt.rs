//! The optimality measures of an iterate: scaled KKT residuals, the round-off floor of the
//! stationarity residual, and the l1 constraint violation.

use super::Values;
use super::qp::QpLayout;
use super::solution::Kkt;
use crate::nlp::{ConstraintKind, Nlp};

/// Safety factor on the round-off floor of the stationarity residual: ε times the size of
/// the summed terms is the floor's order; a thousand ulps keep the test clear of it.
const ROUNDOFF_SAFETY: f64 = 1e3;

/// l1 violation of the equality and inequality constraints at constraint values `c`.
pub(crate) fn violation(nlp: &Nlp, c: &[f64]) -> f64 {
    let mut v = 0.0;
    let mut r = 0;
    for g in &nlp.constraints {
        for k in 0..g.rows {
            v += match g.kind {
                ConstraintKind::Equality => c[r + k].abs(),
                ConstraintKind::Inequality => (-c[r + k]).max(0.0),
            };
        }
        r += g.rows;
    }
    v
}

/// Scaled KKT residuals at x with QP duals `z` and constraint multipliers `lambda`:
/// stationarity ‖W⁻¹(∇f + Aᵀz)‖∞ / (1 + ‖W⁻¹∇f‖∞) (W the variable metric), the largest
/// violation, and the largest |multiplier × slack|.
pub(crate) fn kkt(
    nlp: &Nlp,
    layout: &QpLayout,
    x: &[f64],
    v: &Values,
    z: &[f64],
    lambda: &[f64],
) -> Kkt {
    let (ev, n) = (&v.ev, layout.n);
    let mut r = vec![0.0; n];
    layout.a_transpose_mul(&v.a, z, &mut r);
    let mut stat = 0.0f64;
    let mut gnorm = 0.0f64;
    for i in 0..n {
        let w = nlp.metric[i];
        stat = stat.max(((ev.g[i] + r[i]) / w).abs());
        gnorm = gnorm.max((ev.g[i] / w).abs());
    }
    let (mut feas, mut comp) = (0.0f64, 0.0f64);
    let mut row = 0;
    for g in &nlp.constraints {
        for k in 0..g.rows {
            let c = ev.c[row + k];
            match g.kind {
                ConstraintKind::Equality => feas = feas.max(c.abs()),
                ConstraintKind::Inequality => {
                    feas = feas.max((-c).max(0.0));
                    comp = comp.max((lambda[row + k] * c).abs());
                }
            }
        }
        row += g.rows;
    }
    let nu = layout.bound_multipliers(z);
    for i in 0..n {
        let (l, u) = (nlp.lower[i], nlp.upper[i]);
        feas = feas.max(l - x[i]).max(x[i] - u);
        if l < u {
            let gap = if nu[i] > 0.0 { x[i] - l } else { u - x[i] };
            if gap.is_finite() {
                comp = comp.max((nu[i] * gap).abs());
            }
        }
    }
    Kkt {
        stationarity: stat / (1.0 + gnorm),
        feasibility: feas,
        complementarity: comp,
        stationarity_floor: 0.0,
        tolerance: 0.0,
        newton_step: None,
    }
}

/// Safety factor on the conditioning part of the floor: a gradient cannot be computed more
/// precisely than x is stored, and ∇f moves by Σ_j |H_ij| |x_j| ε when each x_j moves by
/// its rounding. Measured on a tube at ρ = 0.05, u = 4, 1000 points: a relative
/// perturbation of 1e-15 (4.5 ulp) moves the gradient by 5e-5 where Newton's iteration
/// settles at a residual of 1.5e-5 and cannot go below it (a further Newton step leaves
/// 1e-5); ε Σ|H||x| is 2.4 times that one-ulp noise there, so three times it sits about
/// seven times above the noise. Applied only where the iteration has stopped progressing
/// (the decrease test; [`crate::sqp::Solution`]'s report).
const CONDITIONING_SAFETY: f64 = 3.0;

/// The round-off floor of the scaled stationarity residual, scaled like the residual: ε
/// times the magnitude of the terms summed into ∇f + Aᵀz (each variable's local gradient
/// contributions and multiplier-weighted matrix entries) times [`ROUNDOFF_SAFETY`], plus ε
/// times `h_abs_x` (Σ_j |H_ij| |x_j|, where the iterate has its Hessian) times
/// [`CONDITIONING_SAFETY`].
pub(crate) fn stationarity_floor(
    nlp: &Nlp,
    layout: &QpLayout,
    v: &Values,
    z: &[f64],
    h_abs_x: Option<&[f64]>,
) -> f64 {
    let abs_a: Vec<f64> = v.a.iter().map(|x| x.abs()).collect();
    let abs_z: Vec<f64> = z.iter().map(|x| x.abs()).collect();
    let mut acc = vec![0.0; layout.n];
    layout.a_transpose_mul(&abs_a, &abs_z, &mut acc);
    let mut floor = 0.0f64;
    let mut gnorm = 0.0f64;
    for i in 0..layout.n {
        let conditioning = h_abs_x.map_or(0.0, |h| CONDITIONING_SAFETY * h[i]);
        let sums = ROUNDOFF_SAFETY * (acc[i] + v.ev.g_abs[i]);
        floor = floor.max((sums + conditioning) / nlp.metric[i]);
        gnorm = gnorm.max((v.ev.g[i] / nlp.metric[i]).abs());
    }
    f64::EPSILON * floor / (1.0 + gnorm)
}
