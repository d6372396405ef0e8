//! One convex QP subproblem in Clarabel's form:
//! min ½ pᵀHp + gᵀp  s.t.  A p + s = b, s ∈ {0}^{n_zero} × ℝ₊^{rest},
//! optionally in elastic form (l1-penalised slacks on the constraint rows) so that it is
//! feasible whatever the linearisation. [`QpLayout`] is the one place that knows how the
//! problem's constraint rows and bounds map onto Clarabel's rows and cones.

use crate::nlp::{Assembly, ConstraintKind, Nlp, csc_from_pairs, rows_of, slot};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, ZeroConeT,
};

/// Where a constraint row or a bound lands in the QP's constraint matrix.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Row {
    /// Equality constraint row, natural index `r` (zero cone).
    Equality(usize),
    /// Variable fixed by `lower == upper` (zero cone).
    Fixed(usize),
    /// Inequality constraint row, natural index `r` (nonnegative cone).
    Inequality(usize),
    Lower(usize),
    Upper(usize),
}

/// The QP rows: equalities and fixed variables first (zero cone), then inequalities and
/// finite bounds (nonnegative cone); the matrix A's structure and Clarabel's P layout.
pub(crate) struct QpLayout {
    pub n: usize,
    /// Natural constraint rows.
    pub m: usize,
    pub rows: Vec<Row>,
    /// Rows of the zero cone (they come first).
    pub n_zero: usize,
    /// QP row of natural constraint row r.
    pub qp_row: Vec<usize>,
    /// Sign of each natural row in A (+1 equality, −1 inequality: A p + s = b with s ≥ 0
    /// reads c + J p ≥ 0).
    pub sign: Vec<f64>,
    pub a_colptr: Vec<usize>,
    pub a_rowval: Vec<usize>,
    /// A's values with the bound rows filled in and the constraint entries zero.
    a_template: Vec<f64>,
    /// The A slot of each Jacobian slot, and the sign its value takes there.
    a_from_jac: Vec<usize>,
    jac_sign: Vec<f64>,
    /// Slots of the Hessian's diagonal.
    pub h_diag: Vec<usize>,
    /// (column, slot) of every entry of each QP row, columns ascending.
    pub a_rows: Vec<Vec<(usize, usize)>>,
    /// Hessian slots of each row's outer product (row-major over `a_rows[q]`); empty for
    /// rows too dense to augment.
    pub aug_slots: Vec<Vec<usize>>,
    /// Upper triangle of the Hessian in CSC for Clarabel: column pointers, row indices and
    /// the slots of the full pattern they take their values from.
    p_colptr: Vec<usize>,
    p_rowval: Vec<usize>,
    p_from: Vec<usize>,
}

impl QpLayout {
    pub fn new(nlp: &Nlp, asm: &Assembly) -> Self {
        let (rows, n_zero) = Self::row_order(nlp, &asm.con_first);
        let mut qp_row = vec![0; asm.m];
        let mut sign = vec![0.0; asm.m];
        for (q, r) in rows.iter().enumerate() {
            match *r {
                Row::Equality(r) => (qp_row[r], sign[r]) = (q, 1.0),
                Row::Inequality(r) => (qp_row[r], sign[r]) = (q, -1.0),
                _ => {}
            }
        }
        let n = asm.n;
        let mut pairs = Vec::new();
        for j in 0..n {
            for s in asm.j_colptr[j]..asm.j_colptr[j + 1] {
                pairs.push((j, qp_row[asm.j_rowval[s]]));
            }
        }
        for (q, r) in rows.iter().enumerate() {
            if let Row::Fixed(i) | Row::Lower(i) | Row::Upper(i) = *r {
                pairs.push((i, q));
            }
        }
        let (a_colptr, a_rowval) = csc_from_pairs(n, pairs);
        let mut a_template = vec![0.0; a_rowval.len()];
        for (q, r) in rows.iter().enumerate() {
            let (i, v) = match *r {
                Row::Fixed(i) | Row::Upper(i) => (i, 1.0),
                Row::Lower(i) => (i, -1.0),
                _ => continue,
            };
            a_template[slot(&a_colptr, &a_rowval, q, i)] = v;
        }
        let mut a_from_jac = vec![0; asm.j_rowval.len()];
        for j in 0..n {
            for s in asm.j_colptr[j]..asm.j_colptr[j + 1] {
                a_from_jac[s] = slot(&a_colptr, &a_rowval, qp_row[asm.j_rowval[s]], j);
            }
        }
        let jac_sign = asm.j_rowval.iter().map(|&r| sign[r]).collect();
        let a_rows = rows_of(&a_colptr, &a_rowval, rows.len());
        let aug_slots = rows
            .iter()
            .map(|r| match *r {
                Row::Equality(r) | Row::Inequality(r) => asm.row_products[r].clone(),
                Row::Fixed(i) | Row::Lower(i) | Row::Upper(i) => vec![asm.h_diag[i]],
            })
            .collect();
        let (p_colptr, p_rowval, p_from) = upper_triangle(asm);
        Self {
            n,
            m: asm.m,
            rows,
            n_zero,
            qp_row,
            sign,
            a_colptr,
            a_rowval,
            a_template,
            a_from_jac,
            jac_sign,
            h_diag: asm.h_diag.clone(),
            a_rows,
            aug_slots,
            p_colptr,
            p_rowval,
            p_from,
        }
    }

    /// The QP rows in cone order and the number in the zero cone (`first`: each group's
    /// first natural row).
    fn row_order(nlp: &Nlp, first: &[usize]) -> (Vec<Row>, usize) {
        let (lower, upper) = (&nlp.lower, &nlp.upper);
        let n = lower.len();
        let group_rows = |kind: ConstraintKind, wrap: fn(usize) -> Row| {
            let mut out = Vec::new();
            for (g, &f) in nlp.constraints.iter().zip(first) {
                if g.kind == kind {
                    out.extend((0..g.rows).map(|k| wrap(f + k)));
                }
            }
            out
        };
        let mut rows = group_rows(ConstraintKind::Equality, Row::Equality);
        rows.extend((0..n).filter(|&i| lower[i] == upper[i]).map(Row::Fixed));
        let n_zero = rows.len();
        rows.extend(group_rows(ConstraintKind::Inequality, Row::Inequality));
        let free = |i: &usize| lower[*i] != upper[*i];
        rows.extend(
            (0..n)
                .filter(free)
                .filter(|&i| lower[i].is_finite())
                .map(Row::Lower),
        );
        rows.extend(
            (0..n)
                .filter(free)
                .filter(|&i| upper[i].is_finite())
                .map(Row::Upper),
        );
        (rows, n_zero)
    }

    /// Whether QP row q is an equality (zero cone).
    pub fn is_equality(&self, q: usize) -> bool {
        q < self.n_zero
    }

    /// The values of A from the Jacobian's (constraint rows signed, bound rows ±1).
    pub fn matrix(&self, jac: &[f64], a: &mut Vec<f64>) {
        a.clear();
        a.extend_from_slice(&self.a_template);
        for ((&s, &sign), &v) in self.a_from_jac.iter().zip(&self.jac_sign).zip(jac) {
            a[s] = sign * v;
        }
    }

    /// Right-hand side b of the plain QP at x for constraint values c.
    pub fn rhs(&self, x: &[f64], lower: &[f64], upper: &[f64], c: &[f64]) -> Vec<f64> {
        self.rows
            .iter()
            .map(|r| match *r {
                Row::Equality(r) => -c[r],
                Row::Fixed(i) | Row::Upper(i) => upper[i] - x[i],
                Row::Inequality(r) => c[r],
                Row::Lower(i) => x[i] - lower[i],
            })
            .collect()
    }

    /// c(x + p) − J p: the constraints linearised about a trial point, for a second-order
    /// correction (`ap` = A p).
    pub fn corrected(&self, c_trial: &[f64], ap: &[f64]) -> Vec<f64> {
        (0..self.m)
            .map(|r| c_trial[r] - self.sign[r] * ap[self.qp_row[r]])
            .collect()
    }

    /// Add ½ρ(a_q·p − b_q)² to the QP model for each row q in `rows`: ρ a_qᵀa_q to the
    /// Hessian, −ρ b_q a_q to the gradient. Zero at any step that keeps the row active, so
    /// for equalities (and correctly predicted active inequalities) the QP step is unchanged,
    /// while a Hessian indefinite only off the constraints' tangent space becomes definite.
    pub fn augment(
        &self,
        rows: &[usize],
        rho: f64,
        a: &[f64],
        b: &[f64],
        h: &mut [f64],
        g: &mut [f64],
    ) {
        for &q in rows {
            let (entries, hslots) = (&self.a_rows[q], &self.aug_slots[q]);
            let k = entries.len();
            for (ia, &(i, si)) in entries.iter().enumerate() {
                g[i] -= rho * b[q] * a[si];
                for (jb, &(_, sj)) in entries.iter().enumerate() {
                    h[hslots[ia * k + jb]] += rho * a[si] * a[sj];
                }
            }
        }
    }

    /// Whether row q may be augmented (few enough entries).
    pub fn augmentable(&self, q: usize) -> bool {
        !self.aug_slots[q].is_empty()
    }

    /// y = Aᵀ z.
    pub fn a_transpose_mul(&self, a: &[f64], z: &[f64], y: &mut [f64]) {
        for (j, yj) in y.iter_mut().enumerate().take(self.n) {
            *yj = (self.a_colptr[j]..self.a_colptr[j + 1])
                .map(|s| a[s] * z[self.a_rowval[s]])
                .sum();
        }
    }

    /// y = A p.
    pub fn a_mul(&self, a: &[f64], p: &[f64], y: &mut [f64]) {
        y.fill(0.0);
        for (j, pj) in p.iter().enumerate().take(self.n) {
            for s in self.a_colptr[j]..self.a_colptr[j + 1] {
                y[self.a_rowval[s]] += a[s] * pj;
            }
        }
    }

    /// The constraint multipliers λ (≥ 0 on inequalities) from the QP duals.
    pub fn constraint_multipliers(&self, z: &[f64]) -> Vec<f64> {
        let mut lambda = vec![0.0; self.m];
        for (q, row) in self.rows.iter().enumerate() {
            match *row {
                Row::Equality(r) => lambda[r] = -z[q],
                Row::Inequality(r) => lambda[r] = z[q],
                _ => {}
            }
        }
        lambda
    }

    /// Bound multipliers per variable (> 0 on an active lower bound, < 0 on an upper).
    pub fn bound_multipliers(&self, z: &[f64]) -> Vec<f64> {
        let mut nu = vec![0.0; self.n];
        for (q, row) in self.rows.iter().enumerate() {
            match *row {
                Row::Lower(i) => nu[i] += z[q],
                Row::Upper(i) | Row::Fixed(i) => nu[i] -= z[q],
                _ => {}
            }
        }
        nu
    }
}

/// The upper triangle of the full Hessian pattern (Clarabel reads P's upper triangle only).
fn upper_triangle(asm: &Assembly) -> (Vec<usize>, Vec<usize>, Vec<usize>) {
    let (hcol, hrow) = (asm.h_pattern.major_offsets(), asm.h_pattern.minor_indices());
    let (mut colptr, mut rowval, mut from) = (vec![0], Vec::new(), Vec::new());
    for j in 0..asm.n {
        for s in hcol[j]..hcol[j + 1] {
            if hrow[s] <= j {
                rowval.push(hrow[s]);
                from.push(s);
            }
        }
        colptr.push(rowval.len());
    }
    (colptr, rowval, from)
}

pub(crate) struct QpSolution {
    /// The step (first n entries of Clarabel's x).
    pub p: Vec<f64>,
    /// Unscaled duals, one per QP row of the plain problem.
    pub z: Vec<f64>,
    /// Σ elastic slacks (0 for a plain QP): the linearised constraint violation.
    pub elastic_violation: f64,
    pub iterations: u32,
    /// Clarabel's status (for the verbose log).
    pub status: SolverStatus,
}

pub(crate) enum QpOutcome {
    Solved(QpSolution),
    Infeasible,
    Failed(String),
}

pub(crate) struct QpInput<'a> {
    pub layout: &'a QpLayout,
    /// Convexified Hessian on the full pattern.
    pub h: &'a [f64],
    pub g: &'a [f64],
    pub a: &'a [f64],
    pub b: &'a [f64],
    pub tol: f64,
    pub max_iter: u32,
}

/// Which QP to solve.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Elastic {
    /// The plain QP.
    Off,
    /// Slacks on every constraint row with l1 penalty μ added to the objective.
    Penalty(f64),
    /// Least l1 violation of the linearised constraints (objective dropped, H kept as a
    /// small proximal term).
    Feasibility,
}

/// Smallest ‖g‖∞ the objective scaling divides by (a zero gradient is not scaled up).
const MIN_GRADIENT_SCALE: f64 = 1e-8;
/// Weight of the Hessian kept as a proximal term in the feasibility QP, relative to its
/// largest diagonal entry: enough to make the QP strictly convex, too little to matter.
const FEASIBILITY_PROXIMAL: f64 = 1e-6;
/// Smallest Hessian diagonal the proximal weight divides by.
const MIN_PROXIMAL_SCALE: f64 = 1e-12;
/// A QP that stalled (InsufficientProgress, MaxIterations) is used if its primal residual is
/// within this factor of the tolerance.
const STALLED_PRIMAL_FACTOR: f64 = 1e3;
/// Clarabel's KKT-ratio tolerance: √tol, at most this.
const MAX_KT_RATIO_TOL: f64 = 1e-6;

/// The objective scaling: (σ the duals are unscaled by, H scale, g scale, slack cost).
fn scaling(inp: &QpInput, elastic: Elastic) -> (f64, f64, f64, Option<f64>) {
    // Scale the objective so that Clarabel's absolute tolerances are meaningful.
    let gmax = inp.g.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let sigma = 1.0 / gmax.max(MIN_GRADIENT_SCALE);
    match elastic {
        Elastic::Off => (sigma, sigma, sigma, None),
        Elastic::Penalty(mu) => (sigma, sigma, sigma, Some(sigma * mu)),
        Elastic::Feasibility => {
            let l = inp.layout;
            let hmax = l.h_diag.iter().fold(0.0f64, |m, &s| m.max(inp.h[s].abs()));
            let h_scale = FEASIBILITY_PROXIMAL / hmax.max(MIN_PROXIMAL_SCALE);
            (1.0, h_scale, 0.0, Some(1.0))
        }
    }
}

/// The QP data in Clarabel's CSC form, with elastic slack columns when `slack_cost` is set:
/// (+,−) pairs for equality rows, one for each inequality row, each with its own
/// nonnegativity row.
struct QpData {
    p: CscMatrix<f64>,
    q: Vec<f64>,
    a: CscMatrix<f64>,
    b: Vec<f64>,
    n_slack: usize,
}

fn qp_data(inp: &QpInput, h_scale: f64, g_scale: f64, slack_cost: Option<f64>) -> QpData {
    let l = inp.layout;
    let n = l.n;
    let mut p_colptr = l.p_colptr.clone();
    let p_rowval = l.p_rowval.clone();
    let p_nz: Vec<f64> = l.p_from.iter().map(|&s| h_scale * inp.h[s]).collect();
    let mut q: Vec<f64> = inp.g.iter().map(|v| g_scale * v).collect();
    let mut a_colptr = l.a_colptr.clone();
    let mut a_rowval = l.a_rowval.clone();
    let mut a_nz = inp.a.to_vec();
    let mut b = inp.b.to_vec();
    let m_plain = l.rows.len();
    let mut n_slack = 0;
    if let Some(cost) = slack_cost {
        let mut cols: Vec<(usize, f64)> = Vec::new();
        for (qrow, r) in l.rows.iter().enumerate() {
            match r {
                Row::Equality(_) => cols.extend([(qrow, -1.0), (qrow, 1.0)]),
                Row::Inequality(_) => cols.push((qrow, -1.0)),
                _ => {}
            }
        }
        n_slack = cols.len();
        for (k, (qrow, v)) in cols.into_iter().enumerate() {
            a_rowval.extend([qrow, m_plain + k]);
            a_nz.extend([v, -1.0]);
            a_colptr.push(a_rowval.len());
            p_colptr.push(p_rowval.len());
            q.push(cost);
            b.push(0.0);
        }
    }
    let n_total = n + n_slack;
    QpData {
        p: CscMatrix::new(n_total, n_total, p_colptr, p_rowval, p_nz),
        q,
        a: CscMatrix::new(b.len(), n_total, a_colptr, a_rowval, a_nz),
        b,
        n_slack,
    }
}

fn settings(tol: f64, max_iter: u32) -> DefaultSettings<f64> {
    DefaultSettings {
        verbose: false,
        equilibrate_enable: false,
        presolve_enable: false,
        tol_gap_abs: tol,
        tol_gap_rel: tol,
        tol_feas: tol,
        tol_ktratio: tol.sqrt().min(MAX_KT_RATIO_TOL),
        max_iter,
        ..DefaultSettings::default()
    }
}

/// Clarabel solvers kept between the QPs of one SQP solve, one per form (plain, and elastic,
/// whose slack columns the feasibility and penalty QPs share): the structure a solver builds
/// (the KKT pattern, its AMD ordering and symbolic factorisation) is the layout's, the same
/// at every iterate, so each later QP swaps in its values only. (Building a solver was an
/// eighth of a single-particle solve at 1000 points, measured with perf.)
#[derive(Default)]
pub(crate) struct KeptSolvers {
    plain: Option<DefaultSolver<f64>>,
    elastic: Option<DefaultSolver<f64>>,
}

/// A solver for `data`: the kept one with the data swapped in where it has the same
/// structure, else a new one.
fn solver_for(
    kept: Option<DefaultSolver<f64>>,
    data: &QpData,
    cones: &[clarabel::solver::SupportedConeT<f64>],
    set: DefaultSettings<f64>,
) -> Result<DefaultSolver<f64>, String> {
    if let Some(mut s) = kept
        && s.update_data(&data.p, &data.q, &data.a, &data.b).is_ok()
    {
        return Ok(s);
    }
    DefaultSolver::new(&data.p, &data.q, &data.a, &data.b, cones, set)
        .map_err(|e| format!("Clarabel rejected the QP: {e:?}"))
}

/// Solve the QP (plain or elastic) with a solver kept in `kept` (and left there).
pub(crate) fn solve(inp: &QpInput, elastic: Elastic, kept: &mut KeptSolvers) -> QpOutcome {
    let (sigma, h_scale, g_scale, slack_cost) = scaling(inp, elastic);
    let data = qp_data(inp, h_scale, g_scale, slack_cost);
    let m_total = data.b.len();
    if m_total == 0 {
        return QpOutcome::Failed("QP without constraints is solved directly".into());
    }
    let n_zero = inp.layout.n_zero;
    let mut cones = Vec::new();
    if n_zero > 0 {
        cones.push(ZeroConeT(n_zero));
    }
    if m_total > n_zero {
        cones.push(NonnegativeConeT(m_total - n_zero));
    }
    let set = settings(inp.tol, inp.max_iter);
    let slot = match slack_cost {
        None => &mut kept.plain,
        Some(_) => &mut kept.elastic,
    };
    let mut solver = match solver_for(slot.take(), &data, &cones, set) {
        Ok(s) => s,
        Err(e) => return QpOutcome::Failed(e),
    };
    let outcome = solved(inp, &mut solver, sigma, data.n_slack);
    *slot = Some(solver);
    outcome
}

/// Run `solver` and read its answer (duals unscaled by `sigma`; `n_slack` elastic columns).
fn solved(inp: &QpInput, solver: &mut DefaultSolver<f64>, sigma: f64, n_slack: usize) -> QpOutcome {
    solver.solve();
    let sol = &solver.solution;
    let usable = match sol.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => true,
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
            return QpOutcome::Infeasible;
        }
        // Stalled near the optimum: accept if the point is primal-feasible to tolerance.
        SolverStatus::InsufficientProgress | SolverStatus::MaxIterations => {
            sol.r_prim.is_finite() && sol.r_prim < STALLED_PRIMAL_FACTOR * inp.tol
        }
        _ => false,
    };
    if !usable || sol.x.iter().any(|v| !v.is_finite()) || sol.z.iter().any(|v| !v.is_finite()) {
        return QpOutcome::Failed(format!("Clarabel status {:?}", sol.status));
    }
    let n = inp.layout.n;
    QpOutcome::Solved(QpSolution {
        p: sol.x[..n].to_vec(),
        z: sol.z[..inp.layout.rows.len()]
            .iter()
            .map(|v| v / sigma)
            .collect(),
        elastic_violation: sol.x[n..n + n_slack].iter().map(|v| v.max(0.0)).sum(),
        iterations: sol.iterations,
        status: sol.status,
    })
}
