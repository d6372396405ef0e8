//! Inertia correction: make the Hessian of the Lagrangian positive definite for the QP.
//!
//! A sparse Cholesky factorisation is attempted with no change first; then with the Hessian
//! augmented by ρ·aᵀa along the QP rows expected active (which leaves the QP step unchanged
//! when the active set is right); then with the diagonal shifted by δ·w (w the variable
//! metric, so δ means the same on every grid), δ growing geometrically from a start
//! remembered across iterations.

use super::Values;
use super::active_set::SolvedRows;
use super::qp::QpLayout;
use super::settings::Settings;
use nalgebra_sparse::factorization::{CscCholesky, CscSymbolicCholesky};

pub(crate) struct Convexifier {
    symbolic: std::sync::Arc<CscSymbolicCholesky>,
    last_delta: f64,
}

pub(crate) struct Convexified {
    pub delta: f64,
    pub factor: CscCholesky<f64>,
    /// The QP rows the active-set solves have solved for with `factor`.
    pub solved: SolvedRows,
}

impl Convexified {
    pub(crate) fn new(delta: f64, factor: CscCholesky<f64>) -> Self {
        Self {
            delta,
            factor,
            solved: SolvedRows::default(),
        }
    }
}

/// The remembered shift falls by this factor at every iterate whose Hessian factorises as
/// it is, so a shift needed once does not linger.
const SHIFT_DECAY: f64 = 10.0;
/// Augmentation weights tried, as multiples of max|H_ii| / max‖a_q‖².
const AUGMENT_WEIGHTS: [f64; 2] = [1.0, 1e2];
/// An inequality counts as expected active when its last dual exceeds its slack, and the
/// slack is taken as at least this (a row exactly at its bound with a tiny dual is not).
const MIN_ACTIVE_SLACK: f64 = 1e-12;
/// Floor of ‖a_q‖² in the augmentation weight (a row of zeros must not divide by zero).
const MIN_ROW_NORM: f64 = 1e-12;

/// What the QP model is built from at one iterate: the iterate's values, the QP's
/// right-hand side and the last duals (which rows are expected active), the variable metric
/// of the shift and the smallest shift to use (forced after a failed QP or line search; 0 to
/// try none).
pub(crate) struct ModelInput<'a> {
    pub layout: &'a QpLayout,
    pub values: &'a Values,
    pub rhs_and_duals: (&'a [f64], &'a [f64]),
    pub metric: &'a [f64],
    pub min_delta: f64,
}

/// The augmentable QP rows expected active: equalities, and inequalities whose last dual
/// exceeds their slack (the usual interior-point identification: z → λ* > 0, slack → 0 on
/// active rows).
fn expected_active(inp: &ModelInput) -> Vec<usize> {
    let (l, (b, z)) = (inp.layout, inp.rhs_and_duals);
    let active = |q: usize| z.get(q).is_some_and(|&v| v > b[q].max(MIN_ACTIVE_SLACK));
    (0..l.rows.len())
        .filter(|&q| l.augmentable(q) && (l.is_equality(q) || active(q)))
        .collect()
}

impl Convexifier {
    pub fn new(symbolic: std::sync::Arc<CscSymbolicCholesky>) -> Self {
        Self {
            symbolic,
            last_delta: 0.0,
        }
    }

    /// Factorise `h` as it is, if it is positive definite.
    pub fn try_factor(&mut self, h: &[f64]) -> Option<Convexified> {
        let factor =
            CscCholesky::factor_numerical(CscSymbolicCholesky::clone(&self.symbolic), h).ok()?;
        self.last_delta /= SHIFT_DECAY;
        Some(Convexified::new(0.0, factor))
    }

    /// Make the QP model (`h`, `g`: Hessian and gradient, changed in place) convex: as it
    /// is, else augmented along the rows expected active, else shifted. None if no shift up
    /// to `delta_max` makes it positive definite.
    pub fn model(
        &mut self,
        inp: &ModelInput,
        settings: &Settings,
        h: &mut [f64],
        g: &mut [f64],
    ) -> Option<Convexified> {
        if inp.min_delta == 0.0
            && let Some(c) = self.try_factor(h)
        {
            return Some(c);
        }
        let l = inp.layout;
        let (a, (b, _)) = (&inp.values.a, inp.rhs_and_duals);
        let rows = expected_active(inp);
        if !rows.is_empty() {
            let hmax = l.h_diag.iter().fold(1.0f64, |m, &d| m.max(h[d].abs()));
            let norm = |q: usize| l.a_rows[q].iter().map(|&(_, s)| a[s] * a[s]).sum::<f64>();
            let amax = rows.iter().map(|&q| norm(q)).fold(MIN_ROW_NORM, f64::max);
            let rho0 = hmax / amax;
            let (h0, g0) = (h.to_vec(), g.to_vec());
            // (When a shift is forced, the last augmentation stays under the shift.)
            for w in AUGMENT_WEIGHTS {
                h.copy_from_slice(&h0);
                g.copy_from_slice(&g0);
                l.augment(&rows, w * rho0, a, b, h, g);
                if inp.min_delta == 0.0
                    && let Some(c) = self.try_factor(h)
                {
                    return Some(c);
                }
            }
        }
        self.shift(h, &l.h_diag, inp.metric, inp.min_delta, settings)
    }

    /// Shift `h` (values on the full pattern) in place by δ·w until it factorises. The first
    /// δ tried is the largest of `min_delta` (forced after a failed QP), `delta_init` and the
    /// last successful shift divided by `delta_growth`; δ then grows by `delta_growth`.
    pub fn shift(
        &mut self,
        h: &mut [f64],
        diag: &[usize],
        metric: &[f64],
        min_delta: f64,
        s: &Settings,
    ) -> Option<Convexified> {
        let base: Vec<f64> = diag.iter().map(|&d| h[d]).collect();
        let set = |h: &mut [f64], delta: f64| {
            for ((&d, b), w) in diag.iter().zip(&base).zip(metric) {
                h[d] = b + delta * w;
            }
        };
        let growth = s.delta_growth;
        let mut delta = min_delta.max(s.delta_init).max(self.last_delta / growth);
        while delta <= s.delta_max && delta.is_finite() {
            set(h, delta);
            // A failed numerical factorisation leaves its workspace dirty: start each
            // attempt from a fresh copy of the symbolic factorisation.
            if let Ok(factor) =
                CscCholesky::factor_numerical(CscSymbolicCholesky::clone(&self.symbolic), h)
            {
                self.last_delta = delta;
                return Some(Convexified::new(delta, factor));
            }
            delta *= growth;
        }
        set(h, 0.0);
        None
    }
}
