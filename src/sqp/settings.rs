//! Solver settings: one struct, documented defaults, read from a config's `[solver]` table.

use serde::{Deserialize, Serialize};

/// Settings of the SQP solver. Every field has a default; a config's `[solver]` table
/// overrides any of them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Settings {
    /// Tolerance on the scaled KKT residuals (stationarity, feasibility, complementarity).
    pub tol: f64,
    /// Alternative stopping test for large, ill-conditioned problems whose stationarity
    /// residual has a round-off floor: feasible, complementary, and the predicted decrease
    /// |gᵀp| + pᵀHp below `decrease_tol · (1 + |f|)`.
    pub decrease_tol: f64,
    /// Maximum number of SQP iterations.
    pub max_iterations: usize,
    /// Tolerance handed to Clarabel for each QP (gap and feasibility).
    pub qp_tol: f64,
    /// Maximum number of interior-point iterations per QP.
    pub qp_max_iterations: u32,
    /// First Hessian shift tried when the Hessian of the Lagrangian is not positive
    /// definite (in units of the variable metric).
    pub delta_init: f64,
    /// Factor by which the shift grows on each failed factorisation.
    pub delta_growth: f64,
    /// Largest shift tried before giving up.
    pub delta_max: f64,
    /// Armijo constant of the merit-function line search.
    pub armijo: f64,
    /// Smallest step length before the line search gives up.
    pub min_step: f64,
    /// Try a second-order correction when the full step is rejected (Maratos effect).
    pub second_order_correction: bool,
    /// Largest l1 penalty on constraint violation before a problem is declared infeasible.
    pub max_penalty: f64,
    /// Refine each QP answer by an active-set Newton solve (exact steps and multipliers
    /// where the interior point runs out of accuracy on fine grids).
    pub polish: bool,
    /// Largest l1 constraint violation (in the units of the constraint values) at which an
    /// iterate counts as near feasibility: there steps cut short by the line search raise a
    /// Levenberg–Marquardt damping (farther out a short step is the constraints' doing).
    pub near_feasibility: f64,
    /// Largest working set of the active-set QP solve: its Schur complement is dense
    /// (O(m²n) to form, O(m³) to factor), so larger active sets go to Clarabel's sparse
    /// interior point.
    pub active_set_max_rows: usize,
    /// Print one line per iteration on stderr.
    pub verbose: bool,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            tol: 1e-8,
            decrease_tol: 1e-13,
            max_iterations: 200,
            qp_tol: 1e-10,
            qp_max_iterations: 200,
            delta_init: 1e-4,
            delta_growth: 10.0,
            delta_max: 1e12,
            armijo: 1e-4,
            min_step: 1e-12,
            second_order_correction: true,
            max_penalty: 1e12,
            polish: true,
            near_feasibility: 1e-4,
            active_set_max_rows: 100,
            verbose: false,
        }
    }
}

/// A setting outside its range.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("`{key}` = {value}: {reason}")]
pub struct SettingsError {
    /// The field's name.
    pub key: &'static str,
    /// The value refused.
    pub value: String,
    /// Why.
    pub reason: &'static str,
}

impl Settings {
    /// These settings with at most `max_iterations` SQP iterations (the caps of branch
    /// starts, follow steps and refit re-solves).
    pub fn capped(&self, max_iterations: usize) -> Settings {
        Settings {
            max_iterations: self.max_iterations.min(max_iterations),
            ..self.clone()
        }
    }

    /// Check every field; the error names the field, its value and what is wrong.
    pub fn validate(&self) -> Result<(), SettingsError> {
        let bad = |key, value: String, reason| Err(SettingsError { key, value, reason });
        let positive = [
            ("tol", self.tol),
            ("decrease_tol", self.decrease_tol),
            ("qp_tol", self.qp_tol),
            ("delta_init", self.delta_init),
            ("delta_max", self.delta_max),
            ("armijo", self.armijo),
            ("min_step", self.min_step),
            ("max_penalty", self.max_penalty),
            ("near_feasibility", self.near_feasibility),
        ];
        for (k, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return bad(k, v.to_string(), "must be a finite number > 0");
            }
        }
        if self.tol >= 1.0 {
            return bad("tol", self.tol.to_string(), "must be < 1");
        }
        if self.armijo >= 0.5 {
            return bad("armijo", self.armijo.to_string(), "must be < 0.5");
        }
        if self.delta_growth.is_nan() || self.delta_growth <= 1.0 {
            return bad("delta_growth", self.delta_growth.to_string(), "must be > 1");
        }
        for (k, v) in [
            ("max_iterations", self.max_iterations),
            ("qp_max_iterations", self.qp_max_iterations as usize),
        ] {
            if v == 0 {
                return bad(k, "0".into(), "must be at least 1");
            }
        }
        Ok(())
    }
}
