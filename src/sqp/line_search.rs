//! Backtracking on the l1 merit function φ(x) = f(x) + μ·violation(x), with a second-order
//! correction (the QP re-solved with the constraints linearised about the trial point)
//! against the Maratos effect.

use super::kkt::violation;
use super::step::{Model, Step};
use super::{Run, dot};

/// Round-off allowance of the merit comparison: ten times 1e-14 (about 50 ulps) of
/// 1 + |f| + μ·violation; the merit function cannot be compared more finely.
const MERIT_NOISE: f64 = 1e-14;
const MERIT_NOISE_FACTOR: f64 = 10.0;
/// Backtracking keeps each new step length within these fractions of the last.
const BACKTRACK_MIN: f64 = 0.1;
const BACKTRACK_MAX: f64 = 0.5;

impl Run<'_> {
    /// The merit function at `x` (infinite where the problem is not finite).
    fn merit(&self, x: &[f64], mu: f64) -> f64 {
        let f = self.nlp.objective(x);
        let c = self.nlp.constraint_values(x);
        let v = f + mu * violation(self.nlp, &c);
        if v.is_finite() { v } else { f64::INFINITY }
    }

    fn trial(&self, x: &[f64], p: &[f64], alpha: f64) -> Vec<f64> {
        let mut xt: Vec<f64> = x.iter().zip(p).map(|(xi, pi)| xi + alpha * pi).collect();
        self.project(&mut xt);
        xt
    }

    /// The point accepted along the step and its length, or None if no step length down to
    /// `min_step` decreases the merit function enough.
    pub(crate) fn line_search(
        &mut self,
        x: &[f64],
        m: &Model,
        step: &Step,
        mu: f64,
    ) -> Option<(Vec<f64>, f64)> {
        let s = self.settings;
        let (f, p) = (m.values.ev.f, &step.qp.p);
        let viol = m.violation;
        let phi0 = f + mu * viol;
        let slope = dot(&m.values.ev.g, p) - mu * viol + mu * step.qp.elastic_violation;
        let noise = MERIT_NOISE * (1.0 + f.abs() + mu * viol) * MERIT_NOISE_FACTOR;
        let accept = |phi: f64, alpha: f64| phi <= phi0 + s.armijo * alpha * slope.min(0.0) + noise;
        let xt = self.trial(x, p, 1.0);
        let phi1 = self.merit(&xt, mu);
        if s.verbose {
            crate::diag!(
                "    line search: φ(x) {phi0:.10e} slope {slope:.3e} φ(x+p) {phi1:.10e} μ {mu:.3e}"
            );
        }
        if accept(phi1, 1.0) {
            return Some((xt, 1.0));
        }
        if s.second_order_correction
            && !self.layout.rows.is_empty()
            && let Some(xs) = self.second_order_correction(x, &xt, m, step)
            && accept(self.merit(&xs, mu), 1.0)
        {
            return Some((xs, 1.0));
        }
        // Along a direction that does not descend, a shorter step gains nothing: backtracking
        // would only find a length short enough for the change to hide in the round-off
        // allowance, a null step that resets the failure count while the iteration stalls.
        if slope >= 0.0 {
            return None;
        }
        let (mut alpha, mut phi_a) = (1.0, phi1);
        loop {
            // Safeguarded quadratic interpolation of φ along p.
            let denom = 2.0 * (phi_a - phi0 - slope * alpha);
            let next = if phi_a.is_finite() && denom > 0.0 {
                -slope * alpha * alpha / denom
            } else {
                BACKTRACK_MAX * alpha
            };
            alpha = next.clamp(BACKTRACK_MIN * alpha, BACKTRACK_MAX * alpha);
            if alpha < s.min_step {
                return None;
            }
            let xt = self.trial(x, p, alpha);
            phi_a = self.merit(&xt, mu);
            if accept(phi_a, alpha) {
                return Some((xt, alpha));
            }
        }
    }

    /// x + p̃ with p̃ the QP step for the constraints linearised about the trial point,
    /// c(x+p) − J p in place of c(x) (bound rows depend on x alone and stay as they were),
    /// by the active-set solve from the step's duals (the same Hessian factor, a shifted
    /// right-hand side); None where that does not settle, and the backtracking goes on. (A
    /// Clarabel QP in its place had cost a fifth of fig5's time, 96 QPs there, and changed
    /// no committed number: every table came out identical without it.)
    fn second_order_correction(
        &mut self,
        x: &[f64],
        xt: &[f64],
        m: &Model,
        step: &Step,
    ) -> Option<Vec<f64>> {
        let c_trial = self.nlp.constraint_values(xt);
        let mut ap = vec![0.0; self.layout.rows.len()];
        self.layout.a_mul(&m.values.a, &step.qp.p, &mut ap);
        let c_soc = self.layout.corrected(&c_trial, &ap);
        let b2 = self.layout.rhs(x, &self.nlp.lower, &self.nlp.upper, &c_soc);
        let p2 = self.active_set_step(m, &b2, &step.qp.z)?.qp.p;
        Some(self.trial(x, &p2, 1.0))
    }
}

#[cfg(test)]
mod tests {
    //! The line search on f(x) = (x − 1)², unconstrained, from x = 0 (f′ = −2, f = 1).
    use super::*;
    use crate::nlp::{Nlp, Scalar, Stencil};
    use crate::sqp::convexify::Convexified;
    use crate::sqp::qp::QpSolution;
    use crate::sqp::{Settings, Structure, Values};
    use clarabel::solver::SolverStatus;
    use nalgebra_sparse::CscMatrix;
    use nalgebra_sparse::factorization::CscCholesky;

    struct Square;
    impl Stencil<1> for Square {
        type Param = ();
        fn eval<D: Scalar>(&self, x: [D; 1], _: &()) -> D {
            (x[0] - 1.0) * (x[0] - 1.0)
        }
    }

    /// The point and step length the line search accepts along `p` from x = 0.
    fn search(p: f64) -> Option<(Vec<f64>, f64)> {
        let mut nlp = Nlp::new(1);
        nlp.add_objective(Square, vec![([0], ())]);
        let settings = Settings::default();
        let mut run = Run::new(&nlp, &settings, Structure::build(&nlp, nlp.signature()));
        let mut values = Values::default();
        run.evaluate(&[0.0], &[], &mut values);
        let factor = CscCholesky::factor(&CscMatrix::identity(1)).expect("identity factorises");
        let cx = Convexified::new(0.0, factor);
        let (h, g) = (values.ev.h.clone(), values.ev.g.clone());
        let model = Model {
            h: &h,
            g: &g,
            cx: &cx,
            values: &values,
            b: &[],
            violation: 0.0,
        };
        let qp = QpSolution {
            p: vec![p],
            z: Vec::new(),
            elastic_violation: 0.0,
            iterations: 0,
            status: SolverStatus::Solved,
        };
        let step = Step {
            qp,
            elastic: false,
            note: None,
        };
        run.line_search(&[0.0], &model, &step, 1.0)
    }

    #[test]
    fn a_newton_step_is_taken_whole() {
        let (x, alpha) = search(1.0).expect("descent");
        assert_eq!((x[0], alpha), (1.0, 1.0));
    }

    #[test]
    fn an_overlong_descent_step_is_cut_to_a_decrease() {
        // f(4) = 9 > f(0) = 1: the step is shortened until f falls (Armijo, 1e-4 of the slope).
        let (x, alpha) = search(4.0).expect("descent");
        assert!(alpha < 1.0);
        assert!((x[0] - 1.0).powi(2) < 1.0 - 1e-4 * alpha * 8.0);
    }

    #[test]
    fn an_ascent_direction_fails_instead_of_a_null_step() {
        // Backtracking along p = −1e-3 (slope +2e-3) could only reach a length whose rise
        // hides in the round-off allowance (~1e-13): a null step. It must fail instead.
        assert!(search(-1e-3).is_none());
    }
}
