//! The step of one iteration: the convex QP model solved by the active-set method when the
//! last active set is likely right, else by Clarabel (its inaccurate answers polished by the
//! active-set method), and in elastic form when the linearised constraints are inconsistent.

use super::active_set::{ActiveGuess, ActiveSetQp};
use super::convexify::Convexified;
use super::qp::{self, Elastic, KeptSolvers, QpInput, QpLayout, QpOutcome, QpSolution};
use super::settings::Settings;
use super::{Run, Stats, Values};
use clarabel::solver::SolverStatus;
use std::time::Instant;

/// Why no step was found.
pub(crate) enum StepError {
    /// The linearised violation cannot be reduced: a stationary point of the infeasibility.
    Infeasible,
    /// The QP could not be solved (retry with a larger shift).
    Failed(String),
}

/// The QP's answer (its elastic violation is the linearised l1 violation at x + p, 0
/// unless elastic) and how it was obtained.
pub(crate) struct Step {
    pub qp: QpSolution,
    pub elastic: bool,
    /// How the QP was solved when not plainly by Clarabel (for the verbose log).
    pub note: Option<String>,
}

/// Most raises of the elastic penalty before the last QP is taken, and the factor of each.
const MAX_PENALTY_RAISES: usize = 12;
const PENALTY_GROWTH: f64 = 10.0;
/// Steering rule: the elastic step must achieve this fraction of the reachable reduction of
/// the linearised violation.
const STEERING_FRACTION: f64 = 0.1;
/// A reachable reduction of the violation below this fraction of (1 + violation) is none.
const NO_REACHABLE_REDUCTION: f64 = 1e-9;

/// Largest l1 violation at which the QP is first tried by the active-set solve. A cold
/// membrane start violates its junction rows by at most ~1e-2 and its first iterations
/// took half of a cold solve in Clarabel; far out (HS015 from its start, violation 4) a
/// guessed working set can hold nearly dependent rows and give a wild step.
pub(super) const ACTIVE_SET_FIRST_VIOLATION: f64 = 0.1;

/// The QP model at one iterate.
pub(crate) struct Model<'a> {
    pub h: &'a [f64],
    pub g: &'a [f64],
    pub cx: &'a Convexified,
    pub values: &'a Values,
    pub b: &'a [f64],
    /// l1 violation at the iterate.
    pub violation: f64,
}

/// The QP of model `m` with right-hand side `b`.
pub(crate) fn qp_input<'b>(
    layout: &'b QpLayout,
    settings: &Settings,
    m: &Model<'b>,
    b: &'b [f64],
) -> QpInput<'b> {
    QpInput {
        layout,
        h: m.h,
        g: m.g,
        a: &m.values.a,
        b,
        tol: settings.qp_tol,
        max_iter: settings.qp_max_iterations,
    }
}

impl Stats {
    /// Solve a QP by Clarabel, timing it and counting its iterations.
    pub(crate) fn clarabel(
        &mut self,
        inp: &QpInput,
        elastic: Elastic,
        kept: &mut KeptSolvers,
    ) -> QpOutcome {
        let t = Instant::now();
        let outcome = qp::solve(inp, elastic, kept);
        self.timing.qp += t.elapsed().as_secs_f64();
        if let QpOutcome::Solved(q) = &outcome {
            self.qp_iterations += q.iterations as usize;
        }
        outcome
    }
}

impl Run<'_> {
    fn active_set_qp<'b>(&'b self, m: &Model<'b>, b: &'b [f64]) -> ActiveSetQp<'b> {
        ActiveSetQp {
            layout: &self.layout,
            factor: &m.cx.factor,
            solved: &m.cx.solved,
            g: m.g,
            a: &m.values.a,
            b,
            max_rows: self.settings.active_set_max_rows,
        }
    }

    /// The QP of model `m` with right-hand side `b` by the active-set solve warm-started
    /// from the duals `z` (timed as a QP): step and duals, if the working set settles and
    /// the iterate is near enough to feasibility for a guessed set to be trusted.
    pub(crate) fn active_set_step(&mut self, m: &Model, b: &[f64], z: &[f64]) -> Option<Step> {
        if !self.settings.polish || m.violation > ACTIVE_SET_FIRST_VIOLATION {
            return None;
        }
        let t = Instant::now();
        let solved = self.active_set_qp(m, b).solve(ActiveGuess::Previous { z });
        self.stats.timing.qp += t.elapsed().as_secs_f64();
        let (p, z) = solved?;
        let mut s = Step::plain(p, z);
        s.note = Some(" (active set)".into());
        Some(s)
    }

    /// The step at this iterate; `mu` is the merit penalty (raised by an elastic step).
    pub(crate) fn step(
        &mut self,
        m: &Model,
        mu: &mut f64,
        z_prev: &[f64],
    ) -> Result<Step, StepError> {
        if self.layout.rows.is_empty() {
            let rhs = nalgebra::DVector::from_iterator(m.g.len(), m.g.iter().map(|v| -v));
            return Ok(Step::plain(
                m.cx.factor.solve(&rhs).iter().copied().collect(),
                Vec::new(),
            ));
        }
        // On these problems the active set rarely changes between iterations, and then one
        // solve with the Hessian's factor is the exact QP answer.
        if let Some(s) = self.active_set_step(m, m.b, z_prev) {
            return Ok(s);
        }
        let inp = qp_input(&self.layout, self.settings, m, m.b);
        match self
            .stats
            .clarabel(&inp, Elastic::Off, &mut self.qp_solvers)
        {
            QpOutcome::Solved(q) => self.polished(m, q),
            QpOutcome::Failed(msg) => Err(StepError::Failed(msg)),
            QpOutcome::Infeasible => self.elastic(m, mu),
        }
    }

    /// Clarabel's answer, polished by the active-set solve where it is not plainly solved.
    fn polished(&mut self, m: &Model, mut q: QpSolution) -> Result<Step, StepError> {
        let mut note = note(q.status);
        if self.settings.polish && q.status != SolverStatus::Solved {
            let t = Instant::now();
            let guess = ActiveGuess::Interior { p: &q.p, z: &q.z };
            let polish = self.active_set_qp(m, m.b).solve(guess);
            self.stats.timing.qp += t.elapsed().as_secs_f64();
            match polish {
                Some((p, z)) => {
                    (q.p, q.z) = (p, z);
                    note = Some(format!("{} polished", note.unwrap_or_default()));
                }
                // Neither the interior point nor the polish is accurate: retry with a larger
                // shift (a better conditioned QP), unless the equalities alone are too many
                // for the polish, which then can never help.
                None if self.layout.n_zero <= self.settings.active_set_max_rows => {
                    return Err(StepError::Failed(format!(
                        "QP inaccurate ({:?}) and its polish did not settle",
                        q.status
                    )));
                }
                None => note = Some(format!("{} polish failed", note.unwrap_or_default())),
            }
        }
        Ok(Step {
            qp: q,
            elastic: false,
            note,
        })
    }

    /// Elastic mode. First the least linearised violation any step can reach (a
    /// feasibility QP); if it is no better than the current violation, x is a stationary
    /// point of the infeasibility. Then the penalised QP, with the penalty raised until the
    /// step achieves a fraction of the reachable reduction (steering rule).
    fn elastic(&mut self, m: &Model, mu: &mut f64) -> Result<Step, StepError> {
        let inp = qp_input(&self.layout, self.settings, m, m.b);
        let best = match self
            .stats
            .clarabel(&inp, Elastic::Feasibility, &mut self.qp_solvers)
        {
            QpOutcome::Solved(q) => q.elastic_violation,
            QpOutcome::Infeasible => {
                return Err(StepError::Failed(
                    "feasibility QP reported infeasible".into(),
                ));
            }
            QpOutcome::Failed(msg) => return Err(StepError::Failed(msg)),
        };
        let viol = m.violation;
        let reachable = viol - best;
        if reachable <= NO_REACHABLE_REDUCTION * (1.0 + viol) {
            return Err(if viol > self.settings.tol {
                StepError::Infeasible
            } else {
                StepError::Failed("linearised constraints inconsistent at a feasible point".into())
            });
        }
        let mut penalty = (*mu).max(1.0);
        let mut last = None;
        for _ in 0..MAX_PENALTY_RAISES {
            match self
                .stats
                .clarabel(&inp, Elastic::Penalty(penalty), &mut self.qp_solvers)
            {
                QpOutcome::Solved(q) => {
                    let enough = viol - q.elastic_violation >= STEERING_FRACTION * reachable;
                    last = Some(q);
                    if enough {
                        break;
                    }
                }
                QpOutcome::Infeasible => {
                    return Err(StepError::Failed("elastic QP reported infeasible".into()));
                }
                QpOutcome::Failed(_) if last.is_some() => break,
                QpOutcome::Failed(msg) => return Err(StepError::Failed(msg)),
            }
            if penalty >= self.settings.max_penalty {
                break;
            }
            penalty *= PENALTY_GROWTH;
        }
        let q = last.expect("at least one elastic QP solved");
        *mu = mu.max(penalty);
        Ok(Step {
            note: note(q.status),
            qp: q,
            elastic: true,
        })
    }
}

impl Step {
    /// A step solved exactly by factorisation (no interior-point iterations).
    fn plain(p: Vec<f64>, z: Vec<f64>) -> Self {
        let qp = QpSolution {
            p,
            z,
            elastic_violation: 0.0,
            iterations: 0,
            status: SolverStatus::Solved,
        };
        Self {
            qp,
            elastic: false,
            note: None,
        }
    }
}

/// A note on a QP that was not plainly solved.
fn note(status: SolverStatus) -> Option<String> {
    match status {
        SolverStatus::Solved => None,
        other => Some(format!(" ({other:?})")),
    }
}
