//! One state of a study as it is reported and checkpointed: the solver's outcome, the
//! scene's observables, the error estimate, how it was reached, and what a continuation
//! needs to resume from it.

use super::estimate::ErrorEstimate;
use crate::observe::Observed;
use crate::scene::{Checkpoint, Scene, Spec, State};
use crate::sqp::{ActiveKind, Solution, Status};
use serde::{Deserialize, Serialize};

/// How a state ended: the solver's status, or `failed` when no start could be solved.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RecordStatus {
    Converged,
    MaxIterations,
    Infeasible,
    NumericalFailure,
    /// The scene produced no state (no start fitted its charts).
    Failed,
}

impl From<Status> for RecordStatus {
    fn from(s: Status) -> Self {
        match s {
            Status::Converged => RecordStatus::Converged,
            Status::MaxIterations => RecordStatus::MaxIterations,
            Status::Infeasible => RecordStatus::Infeasible,
            Status::NumericalFailure => RecordStatus::NumericalFailure,
        }
    }
}

impl std::fmt::Display for RecordStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            RecordStatus::Converged => "converged",
            RecordStatus::MaxIterations => "max_iterations",
            RecordStatus::Infeasible => "infeasible",
            RecordStatus::NumericalFailure => "numerical_failure",
            RecordStatus::Failed => "failed",
        })
    }
}

/// An active constraint as reported.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Active {
    pub name: String,
    pub kind: ActiveKind,
    pub multiplier: f64,
}

/// One solved state of a sweep.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct StateRecord {
    pub rho: f64,
    pub u: f64,
    pub points: usize,
    pub status: RecordStatus,
    pub message: String,
    pub energy: f64,
    #[serde(flatten)]
    pub observed: Observed,
    pub iterations: usize,
    pub time_s: f64,
    pub kkt: Option<f64>,
    pub active: Vec<Active>,
    /// Wrapping constraints that are active (the state sits on a limit of the model).
    pub wrapping_limits: Vec<String>,
    pub error: Option<ErrorEstimate>,
    pub path: Vec<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub checkpoint: Option<Checkpoint>,
}

fn active_list(sol: &Solution) -> Vec<Active> {
    sol.active
        .iter()
        .map(|a| Active {
            name: a.name.clone(),
            kind: a.kind,
            multiplier: a.multiplier,
        })
        .collect()
}

impl StateRecord {
    pub fn converged(&self) -> bool {
        self.status == RecordStatus::Converged
    }

    /// The record of a state of `spec` (which the state answers; its own spec may differ
    /// by round-off after sub-steps).
    pub fn of<S: Scene>(spec: &Spec<S::Options>, st: &State<S>, time_s: f64) -> Self {
        let sol = &st.solution;
        Self {
            rho: spec.rho,
            u: spec.u,
            points: spec.points,
            status: sol.status.into(),
            message: sol.message.clone(),
            energy: sol.objective,
            observed: S::observe(st),
            iterations: sol.iterations,
            time_s,
            kkt: sol.kkt.map(|k| k.max()),
            active: active_list(sol),
            wrapping_limits: st.wrapping_limits(),
            error: None,
            path: st.path.clone(),
            checkpoint: Some(st.checkpoint()),
        }
    }

    /// The record of a state no start could produce.
    pub fn failed(rho: f64, u: f64, points: usize, message: String) -> Self {
        Self {
            rho,
            u,
            points,
            status: RecordStatus::Failed,
            message,
            energy: f64::NAN,
            observed: Observed::none(),
            iterations: 0,
            time_s: 0.0,
            kkt: None,
            active: Vec::new(),
            wrapping_limits: Vec::new(),
            error: None,
            path: Vec::new(),
            checkpoint: None,
        }
    }

    /// Say in the message of a state on a wrapping limit what that means and what to try.
    pub fn explain_limits(&mut self) {
        if self.wrapping_limits.is_empty() {
            return;
        }
        let n = self.wrapping_limits.len();
        let first = self.wrapping_limits[..n.min(3)].join(", ");
        self.message = format!(
            "{}; on {n} wrapping limit(s) ({first}{}): no physical state (open necks, no \
             fold-back) was found at this (ρ, u) — at large u and ρ the necks close and the \
             free membrane collapses onto the wrapped particle (model.md, Pitfalls); lower u, \
             or sweep u upwards from a physical state to find where the physical branch ends",
            self.message,
            if n > 3 { ", …" } else { "" }
        );
    }
}
