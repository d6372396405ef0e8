//! Backtracking on the l1 merit function φ(x) = f(x) + μ·violation(x), with a second-order
//! correction (the QP re-solved with the constraints linearised about the trial point)
//! against the Maratos effect.

use super::kkt::violation;
use super::qp::{Elastic, QpOutcome};
use super::step::{Model, Step, qp_input};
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
            eprintln!(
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
        let (mut alpha, mut phi_a) = (1.0, phi1);
        loop {
            // Safeguarded quadratic interpolation of φ along p.
            let denom = 2.0 * (phi_a - phi0 - slope * alpha);
            let next = if phi_a.is_finite() && denom > 0.0 && slope < 0.0 {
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
    /// c(x+p) − J p in place of c(x) (bound rows depend on x alone and stay as they were):
    /// by the active-set solve from the step's duals (the same Hessian factor, a shifted
    /// right-hand side), else by Clarabel (whose correction QPs were a third of fig5's time).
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
        let p2 = match self.active_set_step(m, &b2, &step.qp.z) {
            Some(s) => s.qp.p,
            None => {
                let inp = qp_input(&self.layout, self.settings, m, &b2);
                let QpOutcome::Solved(q) = self.stats.clarabel(&inp, Elastic::Off) else {
                    return None;
                };
                q.p
            }
        };
        let mut xs: Vec<f64> = x.iter().zip(&p2).map(|(a, b)| a + b).collect();
        self.project(&mut xs);
        Some(xs)
    }
}
