//! A sequential quadratic programming solver for
//! min f(x) s.t. c_E(x) = 0, c_I(x) ≥ 0, l ≤ x ≤ u.
//!
//! Each iteration convexifies the Hessian of the Lagrangian (inertia correction), solves one
//! convex QP (by an active-set solve when the last active set is likely right, else by
//! Clarabel, elastic when the linearisation is inconsistent), and takes a step along it
//! chosen by a backtracking line search on the l1 merit function, with a second-order
//! correction against the Maratos effect. It knows nothing of membranes.
//!
//! The parts: [`Sqp`] checks the caller's data and runs the iteration (`iteration.rs`: one
//! step from an iterate to the next, or a stop with its reason); `convexify.rs`,
//! `step.rs` (the QP step), `qp.rs` (Clarabel and the QP layout), `active_set.rs`,
//! `line_search.rs`, `kkt.rs` (residuals); one place (`solution`) builds the
//! [`Solution`].

mod active_set;
mod convexify;
mod error;
mod iteration;
mod kkt;
mod line_search;
#[doc(hidden)]
pub mod phases;
mod qp;
mod settings;
mod solution;
mod step;

pub use error::SolveError;
pub use settings::{Settings, SettingsError};
pub use solution::{
    ActiveConstraint, ActiveKind, ConstraintRef, IterationRecord, Kkt, Solution, Status, Timing,
};

use crate::nlp::{Assembly, ConstraintKind, Evaluation, Nlp, Signature};
use convexify::Convexifier;
use iteration::{Iterate, Stop};
use nalgebra_sparse::factorization::CscSymbolicCholesky;
use qp::{QpLayout, Row};
use std::cell::RefCell;
use std::sync::Arc;
use std::time::Instant;

/// The solver: settings plus the algorithm.
///
/// ```
/// use tubewrap::problems::{catenoid, catenoid_parameter};
/// use tubewrap::sqp::{Sqp, Status};
///
/// // The minimal surface between two rings at z = ±0.5 of radius 1: r = c cosh(z/c).
/// let (nlp, z, x0) = catenoid(0.5, 1.0, 100);
/// let sol = Sqp::default().solve(&nlp, &x0).expect("a start of the right length");
/// assert_eq!(sol.status, Status::Converged);
/// let c = catenoid_parameter(0.5, 1.0).expect("a stable catenoid");
/// let error = sol.x.iter().zip(&z).map(|(r, z)| (r - c * (z / c).cosh()).abs());
/// // Second order in h = 0.01: 2.23e-6 measured (tests/continuum_limits.rs), so 3e-6.
/// assert!(error.fold(0.0, f64::max) < 3e-6);
/// ```
#[derive(Clone, Debug, Default)]
pub struct Sqp {
    /// Its settings.
    pub settings: Settings,
}

/// The problem's values at an iterate, and the QP constraint matrix built from its Jacobian.
#[derive(Clone, Debug, Default)]
pub(crate) struct Values {
    pub ev: Evaluation,
    pub a: Vec<f64>,
}

/// What a solve counts and times as it goes.
#[derive(Default)]
pub(crate) struct Stats {
    pub timing: Timing,
    pub history: Vec<IterationRecord>,
    pub qp_iterations: usize,
    /// Decrease-test stops above the stationarity's floor continued past so far.
    pub stalls: usize,
}

/// A solve in progress: the problem with its assembled structure, and what it has counted.
pub(crate) struct Run<'a> {
    pub nlp: &'a Nlp,
    pub settings: &'a Settings,
    pub asm: Arc<Assembly>,
    pub layout: Arc<QpLayout>,
    pub convexifier: Convexifier,
    /// Clarabel's solvers, kept from one QP to the next.
    pub qp_solvers: qp::KeptSolvers,
    pub stats: Stats,
}

/// What a solve builds from the problem's structure alone: the sparsity patterns, the QP's
/// layout and the Hessian's symbolic factorisation.
#[derive(Clone)]
pub(crate) struct Structure {
    signature: Arc<Signature>,
    pub(crate) asm: Arc<Assembly>,
    pub(crate) layout: Arc<QpLayout>,
    pub(crate) symbolic: Arc<CscSymbolicCholesky>,
}

thread_local! {
    /// The structure of the last problem solved on this thread. A continuation solves
    /// problems of one structure again and again (every step of a sweep in u on one grid),
    /// and building it was a quarter of a warm solve at 1000 points; the signature is
    /// compared in full, so a problem of another structure never meets a stale one.
    static LAST_STRUCTURE: RefCell<Option<Structure>> = const { RefCell::new(None) };
}

impl Structure {
    /// The structure of `nlp`: the last one built on this thread if the signatures agree.
    fn of(nlp: &Nlp) -> Self {
        let signature = nlp.signature();
        LAST_STRUCTURE.with(|last| {
            let mut last = last.borrow_mut();
            if let Some(s) = last.as_ref().filter(|s| *s.signature == signature) {
                return s.clone();
            }
            let s = Self::build(nlp, signature);
            *last = Some(s.clone());
            s
        })
    }

    /// The structure of `nlp` built anew (`signature`: its own).
    pub(crate) fn build(nlp: &Nlp, signature: Signature) -> Self {
        let asm = Assembly::new(nlp);
        let layout = QpLayout::new(nlp, &asm);
        let symbolic = CscSymbolicCholesky::factor(asm.h_pattern.clone());
        Structure {
            signature: Arc::new(signature),
            asm: Arc::new(asm),
            layout: Arc::new(layout),
            symbolic: Arc::new(symbolic),
        }
    }
}

/// An inequality or bound within this of holding is reported active (iterates are feasible
/// to the solver tolerance, 1e-8 by default, and a bound an interior point approaches stays
/// a little inside).
const ACTIVE_TOL: f64 = 1e-7;
/// Values within this (relative) of a bound are snapped onto it, so the active set is
/// judged on exact bounds.
const SNAP_TO_BOUND: f64 = 1e-10;

pub(crate) fn inf_norm(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

impl Sqp {
    /// A solver with these settings.
    pub fn new(settings: Settings) -> Self {
        Self { settings }
    }

    /// Solve from `x0` (projected onto the bounds).
    pub fn solve(&self, nlp: &Nlp, x0: &[f64]) -> Result<Solution, SolveError> {
        self.solve_warm(nlp, x0, None)
    }

    /// Solve from `x0` with constraint multiplier estimates (a warm start from a
    /// neighbouring solution). Mistakes in the data (lengths, bounds) are errors before any
    /// iteration; every numerical outcome is a [`Solution`] with its [`Status`].
    pub fn solve_warm(
        &self,
        nlp: &Nlp,
        x0: &[f64],
        lambda0: Option<&[f64]>,
    ) -> Result<Solution, SolveError> {
        check_input(nlp, x0, lambda0)?;
        let start = Instant::now();
        let mut run = Run::new(nlp, &self.settings, Structure::of(nlp));
        let mut it = run.start(x0, lambda0);
        let stop = run.iterate(&mut it);
        let mut sol = run.solution(it, stop);
        run.stats.timing.total = start.elapsed().as_secs_f64();
        sol.timing = run.stats.timing;
        sol.history = run.stats.history;
        sol.qp_iterations = run.stats.qp_iterations;
        Ok(sol)
    }
}

/// The caller's data, checked before anything is computed.
fn check_input(nlp: &Nlp, x0: &[f64], lambda0: Option<&[f64]>) -> Result<(), SolveError> {
    let (n, m) = (nlp.num_vars(), nlp.num_constraints());
    if x0.len() != n {
        return Err(SolveError::StartLength {
            expected: n,
            got: x0.len(),
        });
    }
    if let Some(l) = lambda0.filter(|l| l.len() != m) {
        return Err(SolveError::MultiplierLength {
            expected: m,
            got: l.len(),
        });
    }
    if let Some(i) = x0.iter().position(|v| !v.is_finite()) {
        let name = nlp.var_name(i);
        return Err(SolveError::StartNotFinite { index: i, name });
    }
    for i in 0..n {
        let (lower, upper) = (nlp.lower[i], nlp.upper[i]);
        if lower.is_nan() || upper.is_nan() {
            return Err(SolveError::NanBound {
                name: nlp.var_name(i),
            });
        }
        if lower > upper {
            let name = nlp.var_name(i);
            return Err(SolveError::CrossedBounds { name, lower, upper });
        }
    }
    Ok(())
}

impl<'a> Run<'a> {
    /// A solve of `nlp` on its structure, nothing counted yet.
    pub(crate) fn new(nlp: &'a Nlp, settings: &'a Settings, structure: Structure) -> Self {
        Run {
            nlp,
            settings,
            asm: structure.asm,
            layout: structure.layout,
            convexifier: Convexifier::new(structure.symbolic),
            qp_solvers: qp::KeptSolvers::default(),
            stats: Stats::default(),
        }
    }

    /// Evaluate the problem at x (with multipliers λ) into `v`.
    pub(crate) fn evaluate(&mut self, x: &[f64], lambda: &[f64], v: &mut Values) {
        self.fill(x, Some(lambda), v);
    }

    /// Evaluate the problem at x into `v` but for the Hessian (left empty).
    pub(crate) fn evaluate_first_order(&mut self, x: &[f64], v: &mut Values) {
        self.fill(x, None, v);
    }

    /// The assembly's evaluation (with the Hessian where λ is given) and the QP matrix,
    /// timed.
    fn fill(&mut self, x: &[f64], lambda: Option<&[f64]>, v: &mut Values) {
        let t = Instant::now();
        self.asm.fill(self.nlp, x, lambda, &mut v.ev);
        self.layout.matrix(&v.ev.jac, &mut v.a);
        self.stats.timing.derivatives += t.elapsed().as_secs_f64();
    }

    /// Clamp onto the bounds, snapping values within round-off of a bound onto it.
    pub(crate) fn project(&self, x: &mut [f64]) {
        let nlp = self.nlp;
        for ((xi, &l), &u) in x.iter_mut().zip(&nlp.lower).zip(&nlp.upper) {
            *xi = xi.clamp(l, u);
            if l.is_finite() && (*xi - l).abs() <= SNAP_TO_BOUND * (1.0 + l.abs()) {
                *xi = l;
            }
            if u.is_finite() && (*xi - u).abs() <= SNAP_TO_BOUND * (1.0 + u.abs()) {
                *xi = u;
            }
        }
    }

    /// The one place a [`Solution`] is built: the iterate where the solve stopped, its
    /// multipliers, residuals (where it could be evaluated) and active set.
    fn solution(&self, it: Iterate, stop: Stop) -> Solution {
        let nlp = self.nlp;
        let evaluated = stop.evaluated.then_some(&it.values);
        let objective = evaluated.map_or_else(|| nlp.objective(&it.x), |v| v.ev.f);
        let constraints =
            evaluated.map_or_else(|| nlp.constraint_values(&it.x), |v| v.ev.c.clone());
        let bound_multipliers = self.layout.bound_multipliers(&it.z);
        // (The floor reported is the one with the rounding of x where the stationarity is
        // above tolerance: the solve has stopped there.)
        let kkt = evaluated.map(|_| {
            let t = self.kkt_test(&it, &it.lambda);
            let r = Kkt {
                newton_step: stop.newton_step,
                ..t.r
            };
            match r.stationarity_floor > 0.0 {
                true => Kkt {
                    stationarity_floor: self.conditioned_floor(&it),
                    ..r
                },
                false => r,
            }
        });
        let active = self.active_set(&it.x, &constraints, &it.lambda, &bound_multipliers);
        Solution {
            status: stop.status,
            message: stop.message,
            objective,
            constraints,
            multipliers: it.lambda,
            bound_multipliers,
            groups: nlp.constraint_groups(),
            active,
            kkt,
            iterations: self.stats.history.len(),
            qp_iterations: 0,
            history: Vec::new(),
            timing: Timing::default(),
            x: it.x,
        }
    }

    /// Inequalities and bounds holding with equality (to [`ACTIVE_TOL`]), and fixed
    /// variables.
    fn active_set(
        &self,
        x: &[f64],
        c: &[f64],
        lambda: &[f64],
        nu: &[f64],
    ) -> Vec<ActiveConstraint> {
        let nlp = self.nlp;
        let mut active = Vec::new();
        let mut row = 0;
        for (gi, g) in nlp.constraints.iter().enumerate() {
            for k in (0..g.rows)
                .filter(|k| g.kind == ConstraintKind::Inequality && c[row + k] <= ACTIVE_TOL)
            {
                active.push(ActiveConstraint {
                    name: format!("{}[{k}]", g.name),
                    kind: ActiveKind::Inequality,
                    at: ConstraintRef::Row {
                        group: crate::nlp::GroupId(gi),
                        index: k,
                    },
                    multiplier: lambda[row + k],
                    value: c[row + k],
                });
            }
            row += g.rows;
        }
        for i in 0..self.asm.n {
            let (l, u) = (nlp.lower[i], nlp.upper[i]);
            let bound = |kind, multiplier, value| ActiveConstraint {
                name: nlp.var_name(i),
                kind,
                at: ConstraintRef::Bound { var: i },
                multiplier,
                value,
            };
            if l == u {
                active.push(bound(ActiveKind::Fixed, nu[i], 0.0));
            } else if l.is_finite() && x[i] - l <= ACTIVE_TOL * (1.0 + l.abs()) {
                active.push(bound(ActiveKind::LowerBound, nu[i], x[i] - l));
            } else if u.is_finite() && u - x[i] <= ACTIVE_TOL * (1.0 + u.abs()) {
                active.push(bound(ActiveKind::UpperBound, -nu[i], u - x[i]));
            }
        }
        active
    }

    /// The QP-row duals a warm start's multipliers give: inequality multipliers seed the
    /// active set.
    fn initial_duals(&self, lambda: &[f64]) -> Vec<f64> {
        self.layout
            .rows
            .iter()
            .map(|r| match *r {
                Row::Inequality(k) => lambda[k].max(0.0),
                _ => 0.0,
            })
            .collect()
    }
}
