//! Inertia correction: make the Hessian of the Lagrangian positive definite for the QP.
//!
//! A sparse Cholesky factorisation is attempted with no shift first; on failure the diagonal
//! is shifted by δ·w (w the variable metric, so δ means the same on every grid), δ growing
//! geometrically from a start remembered across iterations.

use nalgebra_sparse::factorization::{CscCholesky, CscSymbolicCholesky};

pub(crate) struct Convexifier {
    symbolic: CscSymbolicCholesky,
    last_delta: f64,
}

pub(crate) struct Convexified {
    pub delta: f64,
    pub factor: CscCholesky<f64>,
}

impl Convexifier {
    pub fn new(pattern: &nalgebra_sparse::pattern::SparsityPattern) -> Self {
        Self {
            symbolic: CscSymbolicCholesky::factor(pattern.clone()),
            last_delta: 0.0,
        }
    }

    /// Factorise `h` as it is, if it is positive definite.
    pub fn try_factor(&mut self, h: &[f64]) -> Option<Convexified> {
        let factor = CscCholesky::factor_numerical(self.symbolic.clone(), h).ok()?;
        self.last_delta /= 10.0;
        Some(Convexified { delta: 0.0, factor })
    }

    /// Shift `h` (values on the full pattern) in place by δ·w until it factorises. The first
    /// δ tried is the largest of `min_delta` (forced after a failed QP), `delta_init` and the
    /// last successful shift divided by `growth`; δ then grows by `growth`.
    #[allow(clippy::too_many_arguments)]
    pub fn convexify(
        &mut self,
        h: &mut [f64],
        diag: &[usize],
        metric: &[f64],
        min_delta: f64,
        delta_init: f64,
        growth: f64,
        delta_max: f64,
    ) -> Option<Convexified> {
        let base: Vec<f64> = diag.iter().map(|&s| h[s]).collect();
        let set = |h: &mut [f64], delta: f64| {
            for ((&s, b), w) in diag.iter().zip(&base).zip(metric) {
                h[s] = b + delta * w;
            }
        };
        let mut delta = min_delta.max(delta_init).max(self.last_delta / growth);
        while delta <= delta_max && delta.is_finite() {
            set(h, delta);
            // A failed numerical factorisation leaves its workspace dirty: start each
            // attempt from a fresh copy of the symbolic factorisation.
            if let Ok(factor) = CscCholesky::factor_numerical(self.symbolic.clone(), h) {
                self.last_delta = delta;
                return Some(Convexified { delta, factor });
            }
            delta *= growth;
        }
        set(h, 0.0);
        None
    }
}
