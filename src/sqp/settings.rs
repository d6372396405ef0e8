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
            verbose: false,
        }
    }
}

impl Settings {
    /// Check every field; the error names the field, its value and what is wrong.
    pub fn validate(&self) -> Result<(), (String, String, String)> {
        let positive = [
            ("tol", self.tol),
            ("decrease_tol", self.decrease_tol),
            ("qp_tol", self.qp_tol),
            ("delta_init", self.delta_init),
            ("delta_max", self.delta_max),
            ("armijo", self.armijo),
            ("min_step", self.min_step),
            ("max_penalty", self.max_penalty),
        ];
        for (k, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err((
                    k.into(),
                    v.to_string(),
                    "must be a finite number > 0".into(),
                ));
            }
        }
        if self.tol >= 1.0 {
            return Err(("tol".into(), self.tol.to_string(), "must be < 1".into()));
        }
        if self.armijo >= 0.5 {
            return Err((
                "armijo".into(),
                self.armijo.to_string(),
                "must be < 0.5".into(),
            ));
        }
        if self.delta_growth.is_nan() || self.delta_growth <= 1.0 {
            return Err((
                "delta_growth".into(),
                self.delta_growth.to_string(),
                "must be > 1".into(),
            ));
        }
        if self.max_iterations == 0 {
            return Err((
                "max_iterations".into(),
                "0".into(),
                "must be at least 1".into(),
            ));
        }
        if self.qp_max_iterations == 0 {
            return Err((
                "qp_max_iterations".into(),
                "0".into(),
                "must be at least 1".into(),
            ));
        }
        Ok(())
    }
}
