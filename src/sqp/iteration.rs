//! The SQP iteration: from an [`Iterate`] one step to the next, or a [`Stop`] with the status
//! and the reason. Each step: a convex QP model, its step, the convergence test at the
//! current point with the step's multipliers, a line search, and the damping update.

use super::convexify::{Convexified, ModelInput};
use super::kkt::{kkt, stationarity_floor, violation};
use super::solution::{IterationRecord, Kkt, Status};
use super::step::{Model, Step, StepError};
use super::{Run, Values, dot, inf_norm};
use std::ops::ControlFlow;
use std::time::Instant;

/// Where the iteration stands.
pub(crate) struct Iterate {
    pub x: Vec<f64>,
    /// Constraint multipliers (≥ 0 on inequalities).
    pub lambda: Vec<f64>,
    /// Duals of the last QP, one per QP row.
    pub z: Vec<f64>,
    pub values: Values,
    /// l1 penalty of the merit function.
    mu: f64,
    /// Levenberg–Marquardt damping: grows while the line search cuts steps short (the
    /// quadratic model over-reaches, e.g. across a stiff potential well) and decays while
    /// full steps are taken, so the end game is undamped Newton.
    damping: f64,
    /// Smallest Hessian shift the next model uses.
    min_delta: f64,
    /// Consecutive failed QPs or line searches.
    failures: usize,
    /// The step of the last failed line search at this iterate (empty after a success).
    failed_step: Vec<f64>,
    /// Iterations completed.
    k: usize,
}

/// The KKT test's residuals and verdict.
pub(crate) struct KktTest {
    /// The residuals, their stationarity floor among them.
    pub r: Kkt,
    /// The stationarity residual's round-off floor (0 where not needed).
    floor: f64,
    /// Feasible and complementary to tol.
    feasible: bool,
    /// Feasible, and stationary to tol or its floor.
    passed: bool,
}

/// The stop message of a passed KKT test.
const KKT_PASSED: &str = "KKT residuals below tolerance";
/// Where the predicted-decrease test would stop a solve whose stationarity is above even
/// its floor, the iteration goes on for at most this many more steps: Newton's steps still
/// lower such a residual (measured: a single particle at ρ = 0.2, u = 1.6 had stopped after
/// 3 iterations at 1.7e-5, ten times its floor; one more step reaches 1.0e-7, below it).
const EXTRA_NEWTON_STEPS: usize = 3;

/// The message of a passed KKT test: with the stationarity's round-off floor where the
/// residual passed by it.
fn passed_message(stationarity: f64, tol: f64, floor: f64) -> String {
    match stationarity > tol {
        true => format!(
            "{KKT_PASSED} (stationarity {stationarity:.1e} at its round-off floor {floor:.1e}: \
             ∇L is as exact as the rounding of x allows)"
        ),
        false => KKT_PASSED.to_string(),
    }
}

/// The message of a solve stopped on its Newton step: a minimum to the tolerance, said
/// plainly (the step relative to x and its predicted decrease below tol); the gradient's
/// residual, above tol on a fine grid (ill-conditioned: 1e-6 of x in its shortest modes is a
/// residual of order 1), is named as what it is rather than as a failure.
fn newton_message(step: f64, stationarity: f64, tol: f64) -> String {
    format!(
        "a minimum to the tolerance {tol:.0e}: the full Newton step moves x by {step:.1e} of \
         its size and would lower E by less than the tolerance (the gradient's residual, \
         {stationarity:.1e}, is not the test on fine grids: their shortest modes amplify \
         rounding)"
    )
}

/// Why the iteration stopped.
pub(crate) struct Stop {
    pub status: Status,
    pub message: String,
    /// Whether the iterate's values are those of its point (not of a point that failed to
    /// evaluate).
    pub evaluated: bool,
    /// The undamped Newton step taken at the iterate's convergence test (None without one).
    pub newton_step: Option<f64>,
}

impl Stop {
    fn new(status: Status, message: String) -> Self {
        Stop {
            status,
            message,
            evaluated: true,
            newton_step: None,
        }
    }

    fn at<T>(status: Status, message: String) -> ControlFlow<Stop, T> {
        ControlFlow::Break(Self::new(status, message))
    }
}

/// The convergence test's verdict.
enum Test {
    Continue,
    /// Stop with the multipliers of the last accepted point.
    Diverged(Stop),
    /// Stop with the step's multipliers.
    Converged(Stop),
}

/// Consecutive failed QPs or line searches before the solve gives up: each raises the
/// Hessian shift a hundredfold, so six span the useful range of shifts.
const MAX_FAILURES: usize = 6;
/// Factor by which a failed QP or line search raises the shift of the next model.
const FAILURE_SHIFT_GROWTH: f64 = 100.0;
/// A retried step within this (relative, in the max norm) of the step that failed before it
/// was not changed by the hundredfold larger shift: the step is set by the constraints'
/// linearisation, not the Hessian, and larger shifts repeat it (the tube at ρ = 0.0025,
/// 2000 points: the same step and the same merit at x + p, to 10 digits, from δ = 1e6 to
/// 1e12, each retry a QP solve), so the line search is out of retries.
const SAME_STEP: f64 = 1e-6;
/// An accepted step that moves x by at most this (relative, in the max norm) is a null step:
/// it passes the line search by the merit's round-off allowance alone, so it neither resets
/// the count of failed line searches nor clears the step that failed (ρ = 0.05, σ̃ = 0.5,
/// u = 7.2 on 1000 points: a start alternated a failed Newton step and a null step of 1e-13
/// for 90 iterations, up to the iteration cap: 3 s of the 7.6 s the state took).
const NULL_STEP: f64 = 1e-12;
/// A scaled stationarity residual this large means the multipliers have blown up.
const DIVERGED: f64 = 1e30;
/// An objective below this is taken as unbounded.
const UNBOUNDED: f64 = -1e30;
/// The merit penalty is this multiple of the largest multiplier (it must exceed it for the
/// l1 merit function to be exact), and at least [`MIN_PENALTY`].
const PENALTY_MARGIN: f64 = 1.5;
const MIN_PENALTY: f64 = 1e-8;
/// A step cut to this fraction or less raises the damping.
const CUT_STEP: f64 = 0.25;
/// The damping starts at (and falls to zero below) this multiple of `delta_init`…
const DAMPING_FLOOR: f64 = 100.0;
/// …and stays below this fraction of `delta_max` (reserved for the inertia correction).
const DAMPING_CAP: f64 = 1e-4;

impl Run<'_> {
    /// The first iterate: x0 on the bounds, evaluated, with the warm start's multipliers.
    pub(crate) fn start(&mut self, x0: &[f64], lambda0: Option<&[f64]>) -> Iterate {
        let mut x = x0.to_vec();
        self.project(&mut x);
        let lambda = lambda0.map_or_else(|| vec![0.0; self.layout.m], <[f64]>::to_vec);
        let z = self.initial_duals(&lambda);
        let mut values = Values::default();
        self.evaluate(&x, &lambda, &mut values);
        Iterate {
            x,
            lambda,
            z,
            values,
            mu: 0.0,
            damping: 0.0,
            min_delta: 0.0,
            failures: 0,
            failed_step: Vec::new(),
            k: 0,
        }
    }

    /// Iterate until a stop.
    pub(crate) fn iterate(&mut self, it: &mut Iterate) -> Stop {
        if !it.values.ev.is_finite() {
            return Stop {
                status: Status::NumericalFailure,
                message: "objective, constraints or their derivatives are not finite at the \
                          starting point: start inside the domain where the problem is defined"
                    .into(),
                evaluated: false,
                newton_step: None,
            };
        }
        while it.k < self.settings.max_iterations {
            if let ControlFlow::Break(stop) = self.iteration(it) {
                return stop;
            }
        }
        Stop {
            status: Status::MaxIterations,
            message: format!(
                "no convergence in {} iterations: raise solver.max_iterations, loosen \
                 solver.tol, or start closer to the solution",
                self.settings.max_iterations
            ),
            evaluated: true,
            newton_step: None,
        }
    }

    /// One iteration (or a retry of it with a larger shift after a failed QP or line search).
    fn iteration(&mut self, it: &mut Iterate) -> ControlFlow<Stop> {
        let viol = violation(self.nlp, &it.values.ev.c);
        let b = self
            .layout
            .rhs(&it.x, &self.nlp.lower, &self.nlp.upper, &it.values.ev.c);
        let (mut h, mut g) = (it.values.ev.h.clone(), it.values.ev.g.clone());
        let cx = self.convex_model(it, &b, &mut h, &mut g)?;
        let model = Model {
            h: &h,
            g: &g,
            cx: &cx,
            values: &it.values,
            b: &b,
            violation: viol,
        };
        let step = match self.step(&model, &mut it.mu, &it.z) {
            Ok(step) => step,
            Err(StepError::Infeasible) => {
                return Stop::at(
                    Status::Infeasible,
                    format!(
                        "the constraints cannot be satisfied: the linearised violation \
                         {viol:.3e} cannot be reduced (a stationary point of the infeasibility)"
                    ),
                );
            }
            Err(StepError::Failed(msg)) => return self.qp_failed(it, &cx, &msg),
        };
        it.z = step.qp.z.clone();
        let lambda_new = self.layout.constraint_multipliers(&it.z);
        match self.converged(it, &model, &step, &lambda_new) {
            Test::Continue => {}
            Test::Diverged(stop) => return ControlFlow::Break(stop),
            Test::Converged(stop) => {
                it.lambda = lambda_new;
                return ControlFlow::Break(stop);
            }
        }
        let lmax = inf_norm(&lambda_new);
        let penalty = PENALTY_MARGIN * lmax;
        it.mu = if step.elastic {
            it.mu.max(penalty)
        } else {
            penalty
        }
        .max(MIN_PENALTY);
        let t = Instant::now();
        let accepted = self.line_search(&it.x, &model, &step, it.mu);
        self.stats.timing.line_search += t.elapsed().as_secs_f64();
        let Some((x_new, alpha)) = accepted else {
            return self.line_search_failed(it, &cx, viol, &step.qp.p);
        };
        if let Some(r) = self.stats.history.last_mut() {
            r.step_length = alpha;
        }
        // (A null step is no progress: the failures before it still count.)
        if alpha * inf_norm(&step.qp.p) > NULL_STEP * (1.0 + inf_norm(&it.x)) {
            it.failures = 0;
            it.failed_step.clear();
        }
        it.damping = self.damping(it.damping, alpha, step.elastic, viol);
        it.min_delta = it.damping;
        self.advance(it, x_new, lambda_new)
    }

    /// The convexified QP model (h, g changed in place).
    fn convex_model(
        &mut self,
        it: &Iterate,
        b: &[f64],
        h: &mut [f64],
        g: &mut [f64],
    ) -> ControlFlow<Stop, Convexified> {
        let t = Instant::now();
        let inp = ModelInput {
            layout: &self.layout,
            values: &it.values,
            rhs_and_duals: (b, &it.z),
            metric: &self.nlp.metric,
            min_delta: it.min_delta,
        };
        let cx = self.convexifier.model(&inp, self.settings, h, g);
        self.stats.timing.convexify += t.elapsed().as_secs_f64();
        match cx {
            Some(cx) => ControlFlow::Continue(cx),
            None => Stop::at(
                Status::NumericalFailure,
                format!(
                    "the Hessian could not be made positive definite with a shift up to {:e} at \
                     iteration {}: its curvature is enormous or not finite here; start closer \
                     to a solution (continue from a neighbouring state)",
                    self.settings.delta_max, it.k
                ),
            ),
        }
    }

    fn qp_failed(&mut self, it: &mut Iterate, cx: &Convexified, msg: &str) -> ControlFlow<Stop> {
        it.failures += 1;
        if it.failures > MAX_FAILURES {
            return Stop::at(
                Status::NumericalFailure,
                format!(
                    "QP subproblem failed at iteration {}: {msg}; start closer to a solution or \
                     loosen solver.qp_tol",
                    it.k
                ),
            );
        }
        it.min_delta = (cx.delta * FAILURE_SHIFT_GROWTH).max(self.settings.delta_init);
        ControlFlow::Continue(())
    }

    /// A failed line search along `p`: the shift raised for a retry, or the solve stopped
    /// after [`MAX_FAILURES`] of them or once a raised shift left the step as it was.
    fn line_search_failed(
        &mut self,
        it: &mut Iterate,
        cx: &Convexified,
        viol: f64,
        p: &[f64],
    ) -> ControlFlow<Stop> {
        it.failures += 1;
        if unchanged(&it.failed_step, p) {
            it.failures = it.failures.max(MAX_FAILURES + 1);
        }
        it.failed_step = p.to_vec();
        let s = self.settings;
        if it.failures > MAX_FAILURES && viol > s.tol.sqrt() {
            return Stop::at(
                Status::Infeasible,
                format!(
                    "the constraint violation {viol:.3e} cannot be reduced further: the \
                     constraints appear locally infeasible"
                ),
            );
        }
        if it.failures > MAX_FAILURES {
            return Stop::at(
                Status::NumericalFailure,
                format!(
                    "line search failed at iteration {}: no step along the QP direction \
                     decreases the merit function (f = {:.6e}, violation {viol:.1e}); the \
                     problem may be badly scaled or non-smooth",
                    it.k, it.values.ev.f
                ),
            );
        }
        it.min_delta = (cx.delta * FAILURE_SHIFT_GROWTH).max(s.delta_init * FAILURE_SHIFT_GROWTH);
        ControlFlow::Continue(())
    }

    /// The convergence test at x with the step's multipliers (recorded in the history): the
    /// KKT residuals below tolerance (stationarity at least to its round-off floor), or a
    /// predicted decrease below `decrease_tol` at a feasible point of an unshifted model.
    fn converged(&mut self, it: &Iterate, m: &Model, step: &Step, lambda_new: &[f64]) -> Test {
        let s = self.settings;
        let KktTest {
            r,
            floor,
            feasible,
            passed,
        } = self.kkt_test(it, lambda_new);
        let mut hp = vec![0.0; self.layout.n];
        self.asm.h_mul(m.h, &step.qp.p, &mut hp);
        let decrease = dot(&it.values.ev.g, &step.qp.p).abs() + dot(&step.qp.p, &hp).abs();
        // (Only an undamped Newton step measures the distance to the solution.)
        let newton = (!step.elastic && m.cx.delta == 0.0)
            .then(|| inf_norm(&step.qp.p) / (1.0 + inf_norm(&it.x)));
        let r = Kkt {
            newton_step: newton,
            ..r
        };
        self.record(it, m, step, r, floor);
        if (r.stationarity.is_nan() || r.stationarity >= DIVERGED) && m.violation <= s.tol.sqrt() {
            // (Far from feasibility diverging multipliers are the infeasibility's sign; the
            // elastic and line-search logic reports that.)
            return Test::Diverged(Stop::new(
                Status::NumericalFailure,
                format!(
                    "the multipliers diverged at iteration {} (stationarity {:.1e}): the \
                     linearised constraints are nearly dependent here; start elsewhere or \
                     continue from a nearby state",
                    it.k, r.stationarity
                ),
            ));
        }
        let threshold = s.decrease_tol * (1.0 + it.values.ev.f.abs());
        let short = newton.is_some_and(|p| p <= s.tol);
        let message = if passed {
            passed_message(r.stationarity, s.tol, floor)
        } else if feasible && short && decrease <= s.tol * (1.0 + it.values.ev.f.abs()) {
            newton_message(newton.unwrap_or(0.0), r.stationarity, s.tol)
        } else if feasible && !step.elastic && m.cx.delta == 0.0 && decrease <= threshold {
            let floor = self.conditioned_floor(it);
            let at_floor = r.stationarity <= floor;
            if !at_floor && self.stats.stalls < EXTRA_NEWTON_STEPS {
                self.stats.stalls += 1;
                return Test::Continue;
            }
            match at_floor {
                true => passed_message(r.stationarity, s.tol, floor),
                false => format!(
                    "feasible, and the predicted decrease {decrease:.1e} is below \
                     decrease_tol·(1 + |f|) = {threshold:.1e}; the stationarity residual \
                     {:.1e} stays above the tolerance {:.0e} and its round-off floor \
                     {floor:.1e}",
                    r.stationarity, s.tol
                ),
            }
        } else {
            return Test::Continue;
        };
        Test::Converged(Stop {
            newton_step: newton,
            ..Stop::new(Status::Converged, message)
        })
    }

    /// The KKT part of the convergence test at x with the iterate's QP duals and
    /// multipliers `lambda`: feasible and complementary to tol, stationary to tol or to its
    /// round-off floor (computed only where the rest passes).
    pub(crate) fn kkt_test(&self, it: &Iterate, lambda: &[f64]) -> KktTest {
        let s = self.settings;
        let r = kkt(self.nlp, &self.layout, &it.x, &it.values, &it.z, lambda);
        let feasible = r.feasibility <= s.tol && r.complementarity <= s.tol;
        let floor = if feasible && r.stationarity > s.tol {
            stationarity_floor(self.nlp, &self.layout, &it.values, &it.z, None)
        } else {
            0.0
        };
        KktTest {
            r: Kkt {
                stationarity_floor: floor,
                tolerance: s.tol,
                ..r
            },
            floor,
            feasible,
            passed: feasible && r.stationarity <= s.tol.max(floor),
        }
    }

    /// The stationarity's floor with the rounding of x (Σ_j |H_ij| |x_j| ε) where the
    /// iterate has its Hessian (not after a first-order evaluation), else without it. Only
    /// where Newton's iteration has stopped making progress (the decrease test, the
    /// solution's report): as a convergence test it would stop solves whose residual could
    /// still fall (a bare cylinder's radius settles to 4e-6 instead of 1e-6 then).
    pub(crate) fn conditioned_floor(&self, it: &Iterate) -> f64 {
        let h = &it.values.ev.h;
        let h_abs_x = (h.len() == self.asm.h_pattern.nnz()).then(|| {
            let abs_h: Vec<f64> = h.iter().map(|v| v.abs()).collect();
            let abs_x: Vec<f64> = it.x.iter().map(|v| v.abs()).collect();
            let mut out = vec![0.0; abs_x.len()];
            self.asm.h_mul(&abs_h, &abs_x, &mut out);
            out
        });
        let (nlp, layout) = (self.nlp, &self.layout);
        stationarity_floor(nlp, layout, &it.values, &it.z, h_abs_x.as_deref())
    }

    /// One row of the history (and of the verbose log).
    fn record(&mut self, it: &Iterate, m: &Model, step: &Step, r: Kkt, floor: f64) {
        let record = IterationRecord {
            iteration: it.k,
            objective: it.values.ev.f,
            kkt: r,
            step_norm: inf_norm(&step.qp.p),
            step_length: 0.0,
            delta: m.cx.delta,
            qp_iterations: step.qp.iterations,
            elastic: step.elastic,
        };
        self.log(record, floor, step.note.as_deref().unwrap_or(""));
    }

    /// Keep `record` in the history, and print it if verbose.
    fn log(&mut self, record: IterationRecord, floor: f64, note: &str) {
        if self.settings.verbose {
            let r = &record.kkt;
            crate::diag!(
                "sqp {:4} f {:+.12e} stat {:.2e} (floor {floor:.1e}) feas {:.2e} comp {:.2e} \
                 |p| {:.2e} delta {:.1e} qp {}{}{note}",
                record.iteration,
                record.objective,
                r.stationarity,
                r.feasibility,
                r.complementarity,
                record.step_norm,
                record.delta,
                record.qp_iterations,
                if record.elastic { " elastic" } else { "" },
            );
        }
        self.stats.history.push(record);
    }

    /// The convergence test at a new point before its Hessian is evaluated: the KKT
    /// residuals with the multipliers of the step that led here. Near a solution Newton's
    /// steps are so short that these pass about where the next QP's would (measured: the
    /// two stationarity residuals agree to three digits at the last iterate of a warm
    /// solve), so the last iterate costs first-order derivatives and no QP. Passing is a
    /// KKT certificate whichever multipliers pass it.
    fn settled(&mut self, it: &Iterate) -> Option<Stop> {
        let t = self.kkt_test(it, &it.lambda);
        if !t.passed {
            return None;
        }
        let (r, floor) = (t.r, t.floor);
        let record = IterationRecord {
            iteration: it.k,
            objective: it.values.ev.f,
            kkt: r,
            step_norm: 0.0,
            step_length: 0.0,
            delta: 0.0,
            qp_iterations: 0,
            elastic: false,
        };
        self.log(record, floor, " (no QP: the last step's multipliers)");
        Some(Stop::new(
            Status::Converged,
            format!(
                "{} (with the last step's multipliers)",
                passed_message(r.stationarity, self.settings.tol, floor)
            ),
        ))
    }

    /// The damping after a step of length `alpha`. Only near feasibility: there a cut step
    /// means the model of the objective over-reached; far from it the cut is the
    /// constraints' doing (and elastic steps chase feasibility, saying nothing of the model).
    fn damping(&self, damping: f64, alpha: f64, elastic: bool, viol: f64) -> f64 {
        let s = self.settings;
        let floor = DAMPING_FLOOR * s.delta_init;
        if elastic || viol > s.near_feasibility {
            0.0
        } else if alpha <= CUT_STEP {
            (damping * s.delta_growth)
                .max(floor)
                .min(DAMPING_CAP * s.delta_max)
        } else if alpha >= 1.0 {
            let d = damping / s.delta_growth;
            if d < floor { 0.0 } else { d }
        } else {
            damping
        }
    }

    /// Move to the accepted point and evaluate there: where the step came from close to a
    /// solution ([`Self::near_solution`]), first-order derivatives, then the Hessian unless
    /// the point already passes the convergence test.
    fn advance(
        &mut self,
        it: &mut Iterate,
        x_new: Vec<f64>,
        lambda_new: Vec<f64>,
    ) -> ControlFlow<Stop> {
        it.x = x_new;
        it.lambda = lambda_new;
        let (step, near) = (it.k, self.near_solution());
        match near {
            true => self.evaluate_first_order(&it.x, &mut it.values),
            false => self.evaluate(&it.x, &it.lambda, &mut it.values),
        }
        evaluable(&it.values, step)?;
        if it.values.ev.f < UNBOUNDED {
            return Stop::at(
                Status::NumericalFailure,
                format!(
                    "the objective appears unbounded below (f = {:.3e} at iteration {step}): \
                     add bounds or constraints",
                    it.values.ev.f
                ),
            );
        }
        it.k += 1;
        if !near {
            return ControlFlow::Continue(());
        }
        if let Some(stop) = self.settled(it) {
            return ControlFlow::Break(stop);
        }
        self.evaluate(&it.x, &it.lambda, &mut it.values);
        evaluable(&it.values, step)
    }

    /// Whether the last iterate's residuals were at most √tol: Newton's convergence squares
    /// them, so the step from there may land within tol, and the first-order test is worth
    /// its fifth of an evaluation (measured at 1000 points); farther out it would be wasted.
    fn near_solution(&self) -> bool {
        let near = self.settings.tol.sqrt();
        let last = self.stats.history.last();
        last.is_some_and(|r| r.kkt.stationarity <= near && r.kkt.feasibility <= near)
    }
}

/// A stop if the values at the point iteration `k` stepped to are not finite (it left the
/// problem's domain).
fn evaluable(values: &Values, k: usize) -> ControlFlow<Stop> {
    if values.ev.is_finite() {
        return ControlFlow::Continue(());
    }
    ControlFlow::Break(Stop {
        status: Status::NumericalFailure,
        message: format!(
            "derivatives are not finite at iteration {k}: the iterate left the domain of the \
             problem; start closer to a solution"
        ),
        evaluated: false,
        newton_step: None,
    })
}

/// Whether step `p` is the failed step `before` again (within [`SAME_STEP`]); never where
/// there is none.
fn unchanged(before: &[f64], p: &[f64]) -> bool {
    let diff = before
        .iter()
        .zip(p)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    !before.is_empty() && before.len() == p.len() && diff <= SAME_STEP * inf_norm(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A retry's step is the failed one again within [`SAME_STEP`] of its size; a first
    /// failure (nothing before) or a step the shift moved is not.
    #[test]
    fn a_step_the_shift_left_as_it_was_is_unchanged() {
        let p = [0.27, -0.1, 0.0];
        let nudged = [0.27 * (1.0 + 1e-9), -0.1, 0.0];
        let moved = [0.2, -0.1, 0.0];
        assert!(unchanged(&p, &nudged));
        assert!(!unchanged(&p, &moved));
        assert!(!unchanged(&[], &p));
        assert!(!unchanged(&p[..2], &p));
    }
}
