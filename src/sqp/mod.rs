//! A sequential quadratic programming solver for
//! min f(x) s.t. c_E(x) = 0, c_I(x) ≥ 0, l ≤ x ≤ u.
//!
//! Each iteration convexifies the Hessian of the Lagrangian (inertia correction), solves one
//! convex QP with Clarabel (elastic when the linearisation is inconsistent), and takes a step
//! along it chosen by a backtracking line search on the l1 merit function, with a
//! second-order correction against the Maratos effect. It knows nothing of membranes.

mod convexify;
#[doc(hidden)]
pub mod phases;
mod qp;
mod settings;
mod solution;

pub use settings::Settings;
pub use solution::{ActiveConstraint, ActiveKind, IterationRecord, Kkt, Solution, Status, Timing};

use crate::nlp::{Assembly, ConstraintKind, Evaluation, Nlp, Row};
use convexify::{Convexified, Convexifier};
use qp::{Elastic, QpInput, QpOutcome, QpSolution};
use std::time::Instant;

/// The solver: settings plus the algorithm.
#[derive(Clone, Debug, Default)]
pub struct Sqp {
    pub settings: Settings,
}

struct State<'a> {
    nlp: &'a Nlp,
    asm: Assembly,
    timing: Timing,
    history: Vec<IterationRecord>,
    qp_iterations: usize,
}

fn inf_norm(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

impl Sqp {
    pub fn new(settings: Settings) -> Self {
        Self { settings }
    }

    /// Solve from `x0` (projected onto the bounds).
    pub fn solve(&self, nlp: &Nlp, x0: &[f64]) -> Solution {
        self.solve_warm(nlp, x0, None)
    }

    /// Solve from `x0` with constraint multiplier estimates (a warm start from a
    /// neighbouring solution).
    pub fn solve_warm(&self, nlp: &Nlp, x0: &[f64], lambda0: Option<&[f64]>) -> Solution {
        let start = Instant::now();
        let mut st = State {
            nlp,
            asm: Assembly::new(nlp),
            timing: Timing::default(),
            history: Vec::new(),
            qp_iterations: 0,
        };
        let mut sol = self.run(&mut st, x0, lambda0);
        st.timing.total = start.elapsed().as_secs_f64();
        sol.timing = st.timing;
        sol.history = st.history;
        sol.qp_iterations = st.qp_iterations;
        sol
    }

    fn run(&self, st: &mut State, x0: &[f64], lambda0: Option<&[f64]>) -> Solution {
        let s = &self.settings;
        let nlp = st.nlp;
        let (n, m) = (st.asm.n, st.asm.m);
        let mut x: Vec<f64> = (0..n).map(|i| x0.get(i).copied().unwrap_or(0.0)).collect();
        let mut lambda = vec![0.0; m];
        if let Some(l0) = lambda0.filter(|l| l.len() == m) {
            lambda.copy_from_slice(l0);
        }
        // QP-row duals; a warm start's inequality multipliers seed the active set.
        let mut z: Vec<f64> = st
            .asm
            .rows
            .iter()
            .map(|r| match *r {
                Row::Inequality(k) => lambda[k].max(0.0),
                _ => 0.0,
            })
            .collect();
        if x0.len() != n {
            return self.finish(
                st,
                Status::NumericalFailure,
                format!(
                    "starting point has {} entries, the problem {n} variables",
                    x0.len()
                ),
                x,
                &lambda,
                &z,
                None,
            );
        }
        if let Some(i) = (0..n).find(|&i| {
            let (l, u) = (nlp.lower[i], nlp.upper[i]);
            l.is_nan() || u.is_nan() || l > u
        }) {
            return self.finish(
                st,
                Status::Infeasible,
                format!(
                    "bounds of {} are inconsistent: lower {} > upper {}",
                    nlp.var_name(i),
                    nlp.lower[i],
                    nlp.upper[i]
                ),
                x,
                &lambda,
                &z,
                None,
            );
        }
        self.project(nlp, &mut x);
        let mut ev = Evaluation::default();
        self.evaluate(st, &x, &lambda, &mut ev);
        if !ev.is_finite() {
            return self.finish(
                st,
                Status::NumericalFailure,
                "objective, constraints or their derivatives are not finite at the starting \
                 point: start inside the domain where the problem is defined"
                    .into(),
                x,
                &lambda,
                &z,
                None,
            );
        }
        let mut convexifier = Convexifier::new(&st.asm.h_pattern);
        let mut mu = 0.0f64;
        let mut min_delta = 0.0;
        // Levenberg–Marquardt damping: grows while the line search cuts steps short (the
        // quadratic model over-reaches, e.g. across a stiff potential well) and decays
        // while full steps are taken, so the end game is undamped Newton.
        let mut damping = 0.0f64;
        let mut failures = 0;
        let mut iteration = 0;
        while iteration < s.max_iterations {
            // 1. A convex model: the Hessian of the Lagrangian, augmented along the
            //    constraints expected active, shifted if still not positive definite.
            let viol = self.violation(nlp, &ev.c);
            let b = qp::rhs(&st.asm, &x, &nlp.lower, &nlp.upper, &ev.c);
            let t = Instant::now();
            let mut h = ev.h.clone();
            let mut g_model = ev.g.clone();
            let cx = self.convexify(
                st,
                &mut convexifier,
                &mut h,
                &mut g_model,
                &ev,
                &b,
                &z,
                min_delta,
            );
            st.timing.convexify += t.elapsed().as_secs_f64();
            let Some(cx) = cx else {
                return self.finish(
                    st,
                    Status::NumericalFailure,
                    format!(
                        "the Hessian could not be made positive definite with a shift up to \
                         {:e} at iteration {iteration}: its curvature is enormous or not finite \
                         here; start closer to a solution (continue from a neighbouring state)",
                        s.delta_max
                    ),
                    x,
                    &lambda,
                    &z,
                    Some(&ev),
                );
            };
            // 2. The QP step (elastic if the linearisation is inconsistent).
            let qp = match self.step(st, &h, &g_model, &cx, &ev, &b, viol, &mut mu, &z) {
                Ok(qp) => qp,
                Err(StepError::Infeasible) => {
                    return self.finish(
                        st,
                        Status::Infeasible,
                        format!(
                            "the constraints cannot be satisfied: the linearised violation \
                             {viol:.3e} cannot be reduced (a stationary point of the \
                             infeasibility)"
                        ),
                        x,
                        &lambda,
                        &z,
                        Some(&ev),
                    );
                }
                Err(StepError::Failed(msg)) => {
                    failures += 1;
                    if failures > 6 {
                        return self.finish(
                            st,
                            Status::NumericalFailure,
                            format!(
                                "QP subproblem failed at iteration {iteration}: {msg}; \
                                 start closer to a solution or loosen solver.qp_tol"
                            ),
                            x,
                            &lambda,
                            &z,
                            Some(&ev),
                        );
                    }
                    min_delta = (cx.delta * 100.0).max(s.delta_init);
                    continue;
                }
            };
            let (p, elastic, qp_note) = (qp.p, qp.elastic, qp.qp_note);
            z = qp.z;
            let lambda_new = self.constraint_multipliers(&st.asm, &z);

            // 3. Convergence at x with the new multipliers.
            let kkt = self.kkt(st, &x, &ev, &z, &lambda_new);
            let feasible = kkt.feasibility <= s.tol && kkt.complementarity <= s.tol;
            // The round-off floor matters only once the rest of the KKT test passes.
            let floor = if feasible && kkt.stationarity > s.tol {
                self.stationarity_floor(st, &ev, &z)
            } else {
                0.0
            };
            let mut hp = vec![0.0; n];
            st.asm.h_mul(&h, &p, &mut hp);
            let decrease = dot(&ev.g, &p).abs() + dot(&p, &hp).abs();
            let record = IterationRecord {
                iteration,
                objective: ev.f,
                kkt,
                step_norm: inf_norm(&p),
                step_length: 0.0,
                delta: cx.delta,
                qp_iterations: qp.iterations,
                elastic,
            };
            if s.verbose {
                eprintln!(
                    "sqp {iteration:4} f {:+.12e} stat {:.2e} (floor {:.1e}) feas {:.2e} comp \
                     {:.2e} |p| {:.2e} delta {:.1e} qp {}{}{}",
                    ev.f,
                    kkt.stationarity,
                    floor,
                    kkt.feasibility,
                    kkt.complementarity,
                    record.step_norm,
                    cx.delta,
                    qp.iterations,
                    if elastic { " elastic" } else { "" },
                    qp_note.as_deref().unwrap_or("")
                );
            }
            st.history.push(record);
            if (kkt.stationarity.is_nan() || kkt.stationarity >= 1e30) && viol <= s.tol.sqrt() {
                // (Far from feasibility diverging multipliers are the infeasibility's sign;
                // the elastic and line-search logic below reports that.)
                return self.finish(
                    st,
                    Status::NumericalFailure,
                    format!(
                        "the multipliers diverged at iteration {iteration} (stationarity \
                         {:.1e}): the linearised constraints are nearly dependent here; start \
                         elsewhere or continue from a nearby state",
                        kkt.stationarity
                    ),
                    x,
                    &lambda,
                    &z,
                    Some(&ev),
                );
            }
            if feasible && kkt.stationarity <= s.tol.max(floor) {
                return self.finish(
                    st,
                    Status::Converged,
                    "KKT residuals below tolerance".into(),
                    x,
                    &lambda_new,
                    &z,
                    Some(&ev),
                );
            }
            if feasible
                && !elastic
                && cx.delta == 0.0
                && decrease <= s.decrease_tol * (1.0 + ev.f.abs())
            {
                return self.finish(
                    st,
                    Status::Converged,
                    format!(
                        "predicted decrease {decrease:.1e} below tolerance (stationarity \
                         {:.1e} at its round-off floor)",
                        kkt.stationarity
                    ),
                    x,
                    &lambda_new,
                    &z,
                    Some(&ev),
                );
            }

            // 4. Line search on the l1 merit function.
            // The penalty follows the current multipliers (up and down), so an outlier from
            // a heavily shifted QP does not leave the merit function blind to the objective;
            // an elastic step's penalty holds for its own line search.
            let lmax = inf_norm(&lambda_new);
            mu = if elastic {
                mu.max(1.5 * lmax)
            } else {
                1.5 * lmax
            }
            .max(1e-8);
            let t = Instant::now();
            let accepted =
                self.line_search(st, &x, &ev, &p, &h, &g_model, viol, mu, qp.linear_violation);
            st.timing.line_search += t.elapsed().as_secs_f64();
            let Some((x_new, alpha)) = accepted else {
                failures += 1;
                if failures > 6 && viol > s.tol.sqrt() {
                    return self.finish(
                        st,
                        Status::Infeasible,
                        format!(
                            "the constraint violation {viol:.3e} cannot be reduced further: \
                             the constraints appear locally infeasible"
                        ),
                        x,
                        &lambda,
                        &z,
                        Some(&ev),
                    );
                }
                if failures > 6 {
                    return self.finish(
                        st,
                        Status::NumericalFailure,
                        format!(
                            "line search failed at iteration {iteration}: no step along the QP \
                             direction decreases the merit function (f = {:.6e}, violation \
                             {viol:.1e}); the problem may be badly scaled or non-smooth",
                            ev.f
                        ),
                        x,
                        &lambda,
                        &z,
                        Some(&ev),
                    );
                }
                min_delta = (cx.delta * 100.0).max(s.delta_init * 100.0);
                continue;
            };
            if let Some(r) = st.history.last_mut() {
                r.step_length = alpha;
            }
            failures = 0;
            let floor = 100.0 * s.delta_init;
            // (Elastic steps chase feasibility; their cuts say nothing about the model.)
            // Only near feasibility: there a cut step means the model of the objective
            // over-reached; far from it the cut is the constraints' doing.
            damping = if elastic || viol > DAMPING_MAX_VIOLATION {
                0.0
            } else if alpha <= 0.25 {
                // Capped well below delta_max, which is reserved for the inertia correction.
                (damping * s.delta_growth)
                    .max(floor)
                    .min(1e-4 * s.delta_max)
            } else if alpha >= 1.0 {
                let d = damping / s.delta_growth;
                if d < floor { 0.0 } else { d }
            } else {
                damping
            };
            min_delta = damping;
            x = x_new;
            lambda = lambda_new;
            self.evaluate(st, &x, &lambda, &mut ev);
            if !ev.is_finite() {
                return self.finish(
                    st,
                    Status::NumericalFailure,
                    format!(
                        "derivatives are not finite at iteration {iteration}: the iterate left \
                         the domain of the problem; start closer to a solution"
                    ),
                    x,
                    &lambda,
                    &z,
                    None,
                );
            }
            if ev.f < -1e30 {
                return self.finish(
                    st,
                    Status::NumericalFailure,
                    format!(
                        "the objective appears unbounded below (f = {:.3e} at iteration \
                         {iteration}): add bounds or constraints",
                        ev.f
                    ),
                    x,
                    &lambda,
                    &z,
                    Some(&ev),
                );
            }
            iteration += 1;
        }
        self.finish(
            st,
            Status::MaxIterations,
            format!(
                "no convergence in {} iterations: raise solver.max_iterations, loosen \
                 solver.tol, or start closer to the solution",
                s.max_iterations
            ),
            x,
            &lambda,
            &z,
            Some(&ev),
        )
    }

    fn evaluate(&self, st: &mut State, x: &[f64], lambda: &[f64], ev: &mut Evaluation) {
        let t = Instant::now();
        st.asm.evaluate(st.nlp, x, lambda, ev);
        st.timing.derivatives += t.elapsed().as_secs_f64();
    }

    /// Clamp onto the bounds, snapping values within round-off of a bound onto it.
    fn project(&self, nlp: &Nlp, x: &mut [f64]) {
        for ((xi, &l), &u) in x.iter_mut().zip(&nlp.lower).zip(&nlp.upper) {
            *xi = xi.clamp(l, u);
            if l.is_finite() && (*xi - l).abs() <= 1e-10 * (1.0 + l.abs()) {
                *xi = l;
            }
            if u.is_finite() && (*xi - u).abs() <= 1e-10 * (1.0 + u.abs()) {
                *xi = u;
            }
        }
    }

    /// l1 violation of the equality and inequality constraints.
    fn violation(&self, nlp: &Nlp, c: &[f64]) -> f64 {
        let mut v = 0.0;
        let mut r = 0;
        for g in &nlp.constraints {
            for k in 0..g.rows {
                v += match g.kind {
                    ConstraintKind::Equality => c[r + k].abs(),
                    ConstraintKind::Inequality => (-c[r + k]).max(0.0),
                };
            }
            r += g.rows;
        }
        v
    }

    fn constraint_multipliers(&self, asm: &Assembly, z: &[f64]) -> Vec<f64> {
        let mut lambda = vec![0.0; asm.m];
        for (q, row) in asm.rows.iter().enumerate() {
            match *row {
                Row::Equality(r) => lambda[r] = -z[q],
                Row::Inequality(r) => lambda[r] = z[q],
                _ => {}
            }
        }
        lambda
    }

    fn bound_multipliers(&self, asm: &Assembly, z: &[f64]) -> Vec<f64> {
        let mut nu = vec![0.0; asm.n];
        for (q, row) in asm.rows.iter().enumerate() {
            match *row {
                Row::Lower(i) => nu[i] += z[q],
                Row::Upper(i) | Row::Fixed(i) => nu[i] -= z[q],
                _ => {}
            }
        }
        nu
    }

    fn kkt(&self, st: &State, x: &[f64], ev: &Evaluation, z: &[f64], lambda: &[f64]) -> Kkt {
        let nlp = st.nlp;
        let n = st.asm.n;
        let mut r = vec![0.0; n];
        st.asm.a_transpose_mul(&ev.a, z, &mut r);
        let mut stat = 0.0f64;
        let mut gnorm = 0.0f64;
        for i in 0..n {
            let w = nlp.metric[i];
            stat = stat.max(((ev.g[i] + r[i]) / w).abs());
            gnorm = gnorm.max((ev.g[i] / w).abs());
        }
        let mut feas = 0.0f64;
        let mut comp = 0.0f64;
        let mut row = 0;
        for g in &nlp.constraints {
            for k in 0..g.rows {
                let c = ev.c[row + k];
                match g.kind {
                    ConstraintKind::Equality => feas = feas.max(c.abs()),
                    ConstraintKind::Inequality => {
                        feas = feas.max((-c).max(0.0));
                        comp = comp.max((lambda[row + k] * c).abs());
                    }
                }
            }
            row += g.rows;
        }
        let nu = self.bound_multipliers(&st.asm, z);
        for i in 0..n {
            feas = feas.max(nlp.lower[i] - x[i]).max(x[i] - nlp.upper[i]);
            if nlp.lower[i] < nlp.upper[i] {
                let gap = if nu[i] > 0.0 {
                    x[i] - nlp.lower[i]
                } else {
                    nlp.upper[i] - x[i]
                };
                if gap.is_finite() {
                    comp = comp.max((nu[i] * gap).abs());
                }
            }
        }
        Kkt {
            stationarity: stat / (1.0 + gnorm),
            feasibility: feas,
            complementarity: comp,
        }
    }

    /// The round-off floor of the scaled stationarity residual: the gradient cannot be
    /// resolved below ε·Σ_j |H_ij x_j| (large for fine grids of high-order energies).
    /// The round-off floor of the scaled stationarity residual: ε times the magnitude of the
    /// terms summed into ∇f − Aᵀz (each variable's local gradient contributions and
    /// multiplier-weighted Jacobian entries), with a safety factor 1e3.
    fn stationarity_floor(&self, st: &State, ev: &Evaluation, z: &[f64]) -> f64 {
        let nlp = st.nlp;
        let abs_a: Vec<f64> = ev.a.iter().map(|v| v.abs()).collect();
        let abs_z: Vec<f64> = z.iter().map(|v| v.abs()).collect();
        let mut acc = vec![0.0; st.asm.n];
        st.asm.a_transpose_mul(&abs_a, &abs_z, &mut acc);
        let mut floor = 0.0f64;
        let mut gnorm = 0.0f64;
        for i in 0..st.asm.n {
            floor = floor.max((acc[i] + ev.g_abs[i]) / nlp.metric[i]);
            gnorm = gnorm.max((ev.g[i] / nlp.metric[i]).abs());
        }
        1e3 * f64::EPSILON * floor / (1.0 + gnorm)
    }
}

impl Sqp {
    /// Make the QP model convex. First the plain Hessian; then, if it is not positive
    /// definite, augmented by ρ·aᵀa along the QP rows expected active (equalities, and rows
    /// whose last dual was positive), which leaves the step unchanged when the active set is
    /// right; then shifted by δ·W.
    #[allow(clippy::too_many_arguments)]
    fn convexify(
        &self,
        st: &State,
        convexifier: &mut Convexifier,
        h: &mut [f64],
        g: &mut [f64],
        ev: &Evaluation,
        b: &[f64],
        z: &[f64],
        min_delta: f64,
    ) -> Option<Convexified> {
        let s = &self.settings;
        let asm = &st.asm;
        if min_delta == 0.0
            && let Some(c) = convexifier.try_factor(h)
        {
            return Some(c);
        }
        // An inequality counts as active when its last dual exceeds its current slack (the
        // usual interior-point identification: z → λ* > 0, slack → 0 on active rows).
        let rows: Vec<usize> = (0..asm.rows.len())
            .filter(|&q| {
                !asm.aug_rows[q].entries.is_empty()
                    && (q < asm.n_zero || z.get(q).is_some_and(|&v| v > b[q].max(1e-12)))
            })
            .collect();
        if !rows.is_empty() {
            let hmax = asm.h_diag.iter().fold(1.0f64, |m, &d| m.max(h[d].abs()));
            let amax = rows
                .iter()
                .map(|&q| {
                    asm.aug_rows[q]
                        .entries
                        .iter()
                        .map(|&(_, s)| ev.a[s] * ev.a[s])
                        .sum::<f64>()
                })
                .fold(1e-12f64, f64::max);
            let rho0 = hmax / amax;
            let (h0, g0) = (h.to_vec(), g.to_vec());
            for rho in [rho0, 1e2 * rho0] {
                h.copy_from_slice(&h0);
                g.copy_from_slice(&g0);
                asm.augment(&rows, rho, &ev.a, b, h, g);
                if min_delta == 0.0
                    && let Some(c) = convexifier.try_factor(h)
                {
                    return Some(c);
                }
            }
        }
        convexifier.convexify(
            h,
            &asm.h_diag,
            &st.nlp.metric,
            min_delta,
            s.delta_init,
            s.delta_growth,
            s.delta_max,
        )
    }
}

enum StepError {
    Infeasible,
    Failed(String),
}

struct Step {
    p: Vec<f64>,
    z: Vec<f64>,
    elastic: bool,
    /// Linearised l1 violation at x + p (0 unless elastic).
    linear_violation: f64,
    iterations: u32,
    /// Clarabel's status when it was not plainly `Solved`.
    qp_note: Option<String>,
}

impl Sqp {
    #[allow(clippy::too_many_arguments)]
    fn step(
        &self,
        st: &mut State,
        h: &[f64],
        g_model: &[f64],
        cx: &Convexified,
        ev: &Evaluation,
        b: &[f64],
        viol: f64,
        mu: &mut f64,
        z_prev: &[f64],
    ) -> Result<Step, StepError> {
        let s = &self.settings;
        if st.asm.rows.is_empty() {
            let rhs = nalgebra::DVector::from_iterator(g_model.len(), g_model.iter().map(|v| -v));
            let p = cx.factor.solve(&rhs);
            return Ok(Step {
                p: p.iter().copied().collect(),
                z: Vec::new(),
                elastic: false,
                linear_violation: 0.0,
                iterations: 0,
                qp_note: None,
            });
        }
        let inp = QpInput {
            asm: &st.asm,
            h,
            g: g_model,
            a: &ev.a,
            b,
            tol: s.qp_tol,
            max_iter: s.qp_max_iterations,
        };
        let t = Instant::now();
        // First the active-set solve warm-started from the last duals: on these problems
        // the active set rarely changes between iterations, and then one solve with the
        // Hessian's Cholesky factor is the exact QP answer. Clarabel otherwise.
        if s.polish
            && viol <= DAMPING_MAX_VIOLATION
            && let Some((p, z)) = qp::polish(
                &st.asm,
                &cx.factor,
                g_model,
                &ev.a,
                b,
                qp::ActiveGuess::Previous { z: z_prev },
            )
        {
            st.timing.qp += t.elapsed().as_secs_f64();
            return Ok(Step {
                p,
                z,
                elastic: false,
                linear_violation: 0.0,
                iterations: 0,
                qp_note: Some(" (active set)".into()),
            });
        }
        let outcome = qp::solve(&inp, Elastic::Off);
        st.timing.qp += t.elapsed().as_secs_f64();
        match outcome {
            QpOutcome::Solved(q) => {
                st.qp_iterations += q.iterations as usize;
                let mut qp_note = note(q.status);
                let (mut p, mut z) = (q.p, q.z);
                // Polish only what the interior point did not solve to tolerance.
                if s.polish && q.status != clarabel::solver::SolverStatus::Solved {
                    let t = Instant::now();
                    let guess = qp::ActiveGuess::Interior { p: &p, z: &z };
                    match qp::polish(&st.asm, &cx.factor, g_model, &ev.a, b, guess) {
                        Some((pp, zz)) => {
                            p = pp;
                            z = zz;
                            qp_note = Some(format!("{} polished", qp_note.unwrap_or_default()));
                        }
                        None if q.status != clarabel::solver::SolverStatus::Solved
                            && st.asm.n_zero <= qp::POLISH_MAX_ACTIVE =>
                        {
                            // Neither the interior point nor the polish is accurate: retry
                            // with a larger shift (a better conditioned QP).
                            return Err(StepError::Failed(format!(
                                "QP inaccurate ({:?}) and its polish did not settle",
                                q.status
                            )));
                        }
                        None => {
                            qp_note =
                                Some(format!("{} polish failed", qp_note.unwrap_or_default()));
                        }
                    }
                    st.timing.qp += t.elapsed().as_secs_f64();
                }
                return Ok(Step {
                    p,
                    z,
                    elastic: false,
                    linear_violation: 0.0,
                    iterations: q.iterations,
                    qp_note,
                });
            }
            QpOutcome::Failed(msg) => return Err(StepError::Failed(msg)),
            QpOutcome::Infeasible => {}
        }
        // Elastic mode. First the least linearised violation any step can reach (a
        // feasibility QP); if it is no better than the current violation, x is a stationary
        // point of the infeasibility.
        let t = Instant::now();
        let best = qp::solve(&inp, Elastic::Feasibility);
        st.timing.qp += t.elapsed().as_secs_f64();
        let best = match best {
            QpOutcome::Solved(q) => {
                st.qp_iterations += q.iterations as usize;
                q.elastic_violation
            }
            QpOutcome::Infeasible => {
                return Err(StepError::Failed(
                    "feasibility QP reported infeasible".into(),
                ));
            }
            QpOutcome::Failed(msg) => return Err(StepError::Failed(msg)),
        };
        let reachable = viol - best;
        if reachable <= 1e-9 * (1.0 + viol) {
            return Err(if viol > s.tol {
                StepError::Infeasible
            } else {
                StepError::Failed("linearised constraints inconsistent at a feasible point".into())
            });
        }
        // Then the penalised QP, with the penalty raised until the step achieves a tenth of
        // the reachable reduction of the violation (steering rule).
        let mut penalty = (*mu).max(1.0);
        let mut last = None;
        for _ in 0..12 {
            let t = Instant::now();
            let outcome = qp::solve(&inp, Elastic::Penalty(penalty));
            st.timing.qp += t.elapsed().as_secs_f64();
            match outcome {
                QpOutcome::Solved(q) => {
                    st.qp_iterations += q.iterations as usize;
                    let enough = viol - q.elastic_violation >= 0.1 * reachable;
                    last = Some(q);
                    if enough {
                        break;
                    }
                }
                QpOutcome::Infeasible => {
                    return Err(StepError::Failed("elastic QP reported infeasible".into()));
                }
                QpOutcome::Failed(msg) => {
                    if last.is_some() {
                        break;
                    }
                    return Err(StepError::Failed(msg));
                }
            }
            if penalty >= s.max_penalty {
                break;
            }
            penalty *= 10.0;
        }
        let q: QpSolution = last.expect("at least one elastic QP solved");
        *mu = mu.max(penalty);
        Ok(Step {
            p: q.p,
            z: q.z,
            elastic: true,
            linear_violation: q.elastic_violation,
            iterations: q.iterations,
            qp_note: note(q.status),
        })
    }

    /// Backtracking on φ(x) = f(x) + μ·violation(x); returns the accepted point and α.
    #[allow(clippy::too_many_arguments)]
    fn line_search(
        &self,
        st: &mut State,
        x: &[f64],
        ev: &Evaluation,
        p: &[f64],
        h: &[f64],
        g_model: &[f64],
        viol: f64,
        mu: f64,
        linear_violation: f64,
    ) -> Option<(Vec<f64>, f64)> {
        let s = &self.settings;
        let nlp = st.nlp;
        let phi0 = ev.f + mu * viol;
        let slope = dot(&ev.g, p) - mu * viol + mu * linear_violation;
        // Round-off allowance: the merit function cannot be compared more finely.
        let noise = 1e-14 * (1.0 + ev.f.abs() + mu * viol) * 10.0;
        let merit = |xt: &[f64]| -> f64 {
            let f = nlp.objective(xt);
            let c = nlp.constraint_values(xt);
            let v = f + mu * self.violation(nlp, &c);
            if v.is_finite() { v } else { f64::INFINITY }
        };
        let trial = |alpha: f64| -> Vec<f64> {
            let mut xt: Vec<f64> = x.iter().zip(p).map(|(xi, pi)| xi + alpha * pi).collect();
            self.project(nlp, &mut xt);
            xt
        };
        let mut alpha = 1.0;
        let xt = trial(1.0);
        let phi1 = merit(&xt);
        if s.verbose {
            eprintln!(
                "    line search: φ(x) {phi0:.10e} slope {slope:.3e} φ(x+p) {phi1:.10e} μ {mu:.3e}"
            );
        }
        if phi1 <= phi0 + s.armijo * slope.min(0.0) + noise {
            return Some((xt, 1.0));
        }
        // Second-order correction: re-solve the QP with the constraints linearised about
        // the trial point, c(x+p) − J p in place of c(x).
        if s.second_order_correction && !st.asm.rows.is_empty() {
            let c_trial = nlp.constraint_values(&xt);
            let mut ap = vec![0.0; st.asm.rows.len()];
            st.asm.a_mul(&ev.a, p, &mut ap);
            let mut c_soc = vec![0.0; st.asm.m];
            for r in 0..st.asm.m {
                // (A p)_q = sign_r (J p)_r
                c_soc[r] = c_trial[r] - st.asm.sign[r] * ap[st.asm.qp_row[r]];
            }
            // Bound rows depend on x alone and so are those of the original QP.
            let b2 = qp::rhs(&st.asm, x, &nlp.lower, &nlp.upper, &c_soc);
            let inp = QpInput {
                asm: &st.asm,
                h,
                g: g_model,
                a: &ev.a,
                b: &b2,
                tol: s.qp_tol,
                max_iter: s.qp_max_iterations,
            };
            let t = Instant::now();
            let outcome = qp::solve(&inp, Elastic::Off);
            st.timing.qp += t.elapsed().as_secs_f64();
            if let QpOutcome::Solved(q) = outcome {
                st.qp_iterations += q.iterations as usize;
                let mut xs: Vec<f64> = x.iter().zip(&q.p).map(|(a, b)| a + b).collect();
                self.project(nlp, &mut xs);
                if merit(&xs) <= phi0 + s.armijo * slope.min(0.0) + noise {
                    return Some((xs, 1.0));
                }
            }
        }
        let mut phi_a = phi1;
        loop {
            // Safeguarded quadratic interpolation of φ along p.
            let denom = 2.0 * (phi_a - phi0 - slope * alpha);
            let mut next = if phi_a.is_finite() && denom > 0.0 && slope < 0.0 {
                -slope * alpha * alpha / denom
            } else {
                0.5 * alpha
            };
            next = next.clamp(0.1 * alpha, 0.5 * alpha);
            alpha = next;
            if alpha < s.min_step {
                return None;
            }
            let xt = trial(alpha);
            phi_a = merit(&xt);
            if phi_a <= phi0 + s.armijo * alpha * slope.min(0.0) + noise {
                return Some((xt, alpha));
            }
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn finish(
        &self,
        st: &mut State,
        status: Status,
        message: String,
        x: Vec<f64>,
        lambda: &[f64],
        z: &[f64],
        ev: Option<&Evaluation>,
    ) -> Solution {
        let nlp = st.nlp;
        let objective = ev.map(|e| e.f).unwrap_or_else(|| nlp.objective(&x));
        let constraints = ev
            .map(|e| e.c.clone())
            .unwrap_or_else(|| nlp.constraint_values(&x));
        let bound_multipliers = if z.len() == st.asm.rows.len() {
            self.bound_multipliers(&st.asm, z)
        } else {
            vec![0.0; st.asm.n]
        };
        let kkt = match ev {
            Some(e) if z.len() == st.asm.rows.len() => Some(self.kkt(st, &x, e, z, lambda)),
            _ => None,
        };
        // Active set: inequalities and bounds holding with equality.
        let tol_active = 1e-7;
        let mut active = Vec::new();
        let mut row = 0;
        for g in &nlp.constraints {
            for k in 0..g.rows {
                let c = constraints[row + k];
                if g.kind == ConstraintKind::Inequality && c <= tol_active {
                    active.push(ActiveConstraint {
                        name: format!("{}[{k}]", g.name),
                        kind: ActiveKind::Inequality,
                        multiplier: lambda[row + k],
                        value: c,
                    });
                }
            }
            row += g.rows;
        }
        for i in 0..st.asm.n {
            let (l, u) = (nlp.lower[i], nlp.upper[i]);
            if l == u {
                continue;
            }
            if l.is_finite() && x[i] - l <= tol_active * (1.0 + l.abs()) {
                active.push(ActiveConstraint {
                    name: nlp.var_name(i),
                    kind: ActiveKind::LowerBound,
                    multiplier: bound_multipliers[i],
                    value: x[i] - l,
                });
            } else if u.is_finite() && u - x[i] <= tol_active * (1.0 + u.abs()) {
                active.push(ActiveConstraint {
                    name: nlp.var_name(i),
                    kind: ActiveKind::UpperBound,
                    multiplier: -bound_multipliers[i],
                    value: u - x[i],
                });
            }
        }
        let iterations = st.history.len();
        Solution {
            status,
            message,
            x,
            objective,
            constraints,
            multipliers: lambda.to_vec(),
            bound_multipliers,
            groups: nlp.constraint_groups(),
            active,
            kkt,
            iterations,
            qp_iterations: 0,
            history: Vec::new(),
            timing: Timing::default(),
        }
    }
}

/// Largest constraint violation at which cut steps raise the Levenberg–Marquardt damping
/// and the QP is first tried as an active-set solve (far from feasibility the linearised
/// constraints may be nearly inconsistent, which the interior point detects better).
const DAMPING_MAX_VIOLATION: f64 = 1e-4;

/// A note on a QP that was not plainly solved.
fn note(status: clarabel::solver::SolverStatus) -> Option<String> {
    match status {
        clarabel::solver::SolverStatus::Solved => None,
        other => Some(format!(" ({other:?})")),
    }
}
