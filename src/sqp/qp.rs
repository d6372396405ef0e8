//! One convex QP subproblem, solved by Clarabel:
//! min ½ pᵀHp + gᵀp  s.t.  A p + s = b, s ∈ {0}^{n_zero} × ℝ₊^{rest},
//! optionally in elastic form (l1-penalised slacks on the constraint rows) so that it is
//! feasible whatever the linearisation.

use crate::nlp::{Assembly, Row};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, ZeroConeT,
};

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

/// Right-hand side b of the plain QP at x for constraint values c.
pub(crate) fn rhs(asm: &Assembly, x: &[f64], lower: &[f64], upper: &[f64], c: &[f64]) -> Vec<f64> {
    asm.rows
        .iter()
        .map(|r| match *r {
            Row::Equality(r) => -c[r],
            Row::Fixed(i) | Row::Upper(i) => upper[i] - x[i],
            Row::Inequality(r) => c[r],
            Row::Lower(i) => x[i] - lower[i],
        })
        .collect()
}

pub(crate) struct QpInput<'a> {
    pub asm: &'a Assembly,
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

/// Solve the QP (plain or elastic).
pub(crate) fn solve(inp: &QpInput, elastic: Elastic) -> QpOutcome {
    let asm = inp.asm;
    let n = asm.n;
    // Scale the objective so that Clarabel's absolute tolerances are meaningful.
    let gmax = inp.g.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let mut sigma = 1.0 / gmax.max(1e-8);
    let (h_scale, g_scale, slack_cost) = match elastic {
        Elastic::Off => (sigma, sigma, None),
        Elastic::Penalty(mu) => (sigma, sigma, Some(sigma * mu)),
        Elastic::Feasibility => {
            let hmax = asm
                .h_diag
                .iter()
                .fold(0.0f64, |m, &s| m.max(inp.h[s].abs()));
            sigma = 1.0;
            (1e-6 / hmax.max(1e-12), 0.0, Some(1.0))
        }
    };
    let mut p_colptr = asm.p_colptr.clone();
    let p_rowval = asm.p_rowval.clone();
    let p_nz: Vec<f64> = asm.p_from.iter().map(|&s| h_scale * inp.h[s]).collect();
    let mut q: Vec<f64> = inp.g.iter().map(|v| g_scale * v).collect();
    let mut a_colptr = asm.a_colptr.clone();
    let mut a_rowval = asm.a_rowval.clone();
    let mut a_nz = inp.a.to_vec();
    let mut b = inp.b.to_vec();
    let m_plain = asm.rows.len();
    let mut n_total = n;
    let mut n_slack = 0;
    if let Some(cost) = slack_cost {
        // Slack columns: (+,−) pairs for equality rows, one for inequality rows.
        let mut cols: Vec<(usize, f64)> = Vec::new();
        for (qrow, r) in asm.rows.iter().enumerate() {
            match r {
                Row::Equality(_) => {
                    cols.push((qrow, -1.0));
                    cols.push((qrow, 1.0));
                }
                Row::Inequality(_) => cols.push((qrow, -1.0)),
                _ => {}
            }
        }
        n_slack = cols.len();
        for (k, (qrow, v)) in cols.into_iter().enumerate() {
            a_rowval.push(qrow);
            a_nz.push(v);
            a_rowval.push(m_plain + k);
            a_nz.push(-1.0);
            a_colptr.push(a_rowval.len());
            p_colptr.push(p_rowval.len());
            q.push(cost);
            b.push(0.0);
        }
        n_total += n_slack;
    }
    let m_total = b.len();
    if m_total == 0 {
        return QpOutcome::Failed("QP without constraints is solved directly".into());
    }
    let p = CscMatrix::new(n_total, n_total, p_colptr, p_rowval, p_nz);
    let a = CscMatrix::new(m_total, n_total, a_colptr, a_rowval, a_nz);
    let mut cones = Vec::new();
    if asm.n_zero > 0 {
        cones.push(ZeroConeT(asm.n_zero));
    }
    if m_total > asm.n_zero {
        cones.push(NonnegativeConeT(m_total - asm.n_zero));
    }
    let settings = DefaultSettings {
        verbose: false,
        equilibrate_enable: false,
        presolve_enable: false,
        tol_gap_abs: inp.tol,
        tol_gap_rel: inp.tol,
        tol_feas: inp.tol,
        tol_ktratio: inp.tol.sqrt().min(1e-6),
        max_iter: inp.max_iter,
        ..DefaultSettings::default()
    };
    let mut solver = match DefaultSolver::new(&p, &q, &a, &b, &cones, settings) {
        Ok(s) => s,
        Err(e) => return QpOutcome::Failed(format!("Clarabel rejected the QP: {e:?}")),
    };
    solver.solve();
    let sol = &solver.solution;
    let usable = match sol.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => true,
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
            return QpOutcome::Infeasible;
        }
        // Stalled near the optimum: accept if the point is primal-feasible to tolerance.
        SolverStatus::InsufficientProgress | SolverStatus::MaxIterations => {
            sol.r_prim.is_finite() && sol.r_prim < 1e3 * inp.tol
        }
        _ => false,
    };
    if !usable || sol.x.iter().any(|v| !v.is_finite()) || sol.z.iter().any(|v| !v.is_finite()) {
        return QpOutcome::Failed(format!("Clarabel status {:?}", sol.status));
    }
    let elastic_violation = sol.x[n..n + n_slack].iter().map(|v| v.max(0.0)).sum();
    QpOutcome::Solved(QpSolution {
        p: sol.x[..n].to_vec(),
        z: sol.z[..m_plain].iter().map(|v| v / sigma).collect(),
        elastic_violation,
        iterations: sol.iterations,
        status: sol.status,
    })
}

/// Where the active-set solve starts.
#[derive(Clone, Copy)]
pub(crate) enum ActiveGuess<'a> {
    /// From an interior-point answer: rows whose dual exceeds their slack.
    Interior { p: &'a [f64], z: &'a [f64] },
    /// From the previous iteration's duals (rows with a positive dual): a warm start.
    Previous { z: &'a [f64] },
}

/// Largest active set the polish handles (its Schur complement is dense): membranes have a
/// handful of junction rows; problems with many equalities go to the interior point.
pub(crate) const POLISH_MAX_ACTIVE: usize = 100;

/// Refine an interior-point QP answer by an active-set Newton solve: take the rows the
/// interior point marks active (equalities, and inequalities whose dual exceeds their
/// slack), solve the equality-constrained QP on them exactly with the Hessian's Cholesky
/// factor (range space: S z = A_W p₀ − b_W, S = A_W H⁻¹ A_Wᵀ, p = p₀ − H⁻¹A_Wᵀz), and
/// correct the set a few times (add violated rows, drop negative multipliers). Interior
/// points lose accuracy on the ill-conditioned QPs of fine grids (condition ~ N⁴); this
/// recovers the exact step and multipliers. None if the set does not settle.
pub(crate) fn polish(
    asm: &Assembly,
    factor: &nalgebra_sparse::factorization::CscCholesky<f64>,
    g: &[f64],
    a: &[f64],
    b: &[f64],
    guess: ActiveGuess,
) -> Option<(Vec<f64>, Vec<f64>)> {
    use nalgebra::{DMatrix, DVector};
    let n = asm.n;
    let m = asm.rows.len();
    let rows = &asm.a_rows;
    let dot_row = |q: usize, v: &[f64]| rows[q].iter().map(|&(j, s)| a[s] * v[j]).sum::<f64>();
    let scale = b.iter().fold(1.0f64, |s, v| s.max(v.abs()));
    let mut active: Vec<bool> = match guess {
        ActiveGuess::Interior { p, z } => (0..m)
            .map(|q| q < asm.n_zero || z[q] > (b[q] - dot_row(q, p)).max(0.0))
            .collect(),
        ActiveGuess::Previous { z } => {
            // Interior-point duals leave ~1e-10 on inactive rows: count clear ones only.
            let zmax = z.iter().fold(1.0f64, |a, v| a.max(v.abs()));
            (0..m)
                .map(|q| q < asm.n_zero || z.get(q).is_some_and(|&v| v > 1e-6 * zmax))
                .collect()
        }
    };
    let p0: Vec<f64> = {
        let rhs = DVector::from_iterator(n, g.iter().map(|v| -v));
        factor.solve(&rhs).iter().copied().collect()
    };
    for _ in 0..8 {
        let w: Vec<usize> = (0..m).filter(|&q| active[q]).collect();
        if w.len() > POLISH_MAX_ACTIVE {
            return None;
        }
        let mw = w.len();
        let (pp, zw) = if mw == 0 {
            (p0.clone(), Vec::new())
        } else {
            let mut at = DMatrix::<f64>::zeros(n, mw);
            for (c, &q) in w.iter().enumerate() {
                for &(j, sl) in &rows[q] {
                    at[(j, c)] += a[sl];
                }
            }
            let v = factor.solve(&at); // H⁻¹ A_Wᵀ
            let mut s = DMatrix::<f64>::zeros(mw, mw);
            for (r, &q) in w.iter().enumerate() {
                for c in 0..mw {
                    s[(r, c)] = rows[q]
                        .iter()
                        .map(|&(j, sl)| a[sl] * v[(j, c)])
                        .sum::<f64>();
                }
            }
            let rhs = DVector::from_iterator(mw, w.iter().map(|&q| dot_row(q, &p0) - b[q]));
            let zw = match s.clone().cholesky() {
                Some(ch) => ch.solve(&rhs),
                None => s.lu().solve(&rhs)?,
            };
            let mut pp = p0.clone();
            for c in 0..mw {
                for j in 0..n {
                    pp[j] -= zw[c] * v[(j, c)];
                }
            }
            (pp, zw.iter().copied().collect())
        };
        if pp.iter().chain(zw.iter()).any(|v| !v.is_finite()) {
            return None;
        }
        // Check: inactive rows satisfied, active inequality multipliers non-negative.
        let tol = 1e-9 * scale;
        let mut changed = false;
        let mut zfull = vec![0.0; m];
        for (c, &q) in w.iter().enumerate() {
            zfull[q] = zw[c];
        }
        let zmax = zw.iter().fold(1.0f64, |s, v| s.max(v.abs()));
        for (c, &q) in w.iter().enumerate() {
            if q >= asm.n_zero && zw[c] < -1e-9 * zmax {
                active[q] = false;
                changed = true;
            }
        }
        for q in asm.n_zero..m {
            if !active[q] && dot_row(q, &pp) > b[q] + tol {
                active[q] = true;
                changed = true;
            }
        }
        if !changed {
            for q in asm.n_zero..m {
                zfull[q] = zfull[q].max(0.0);
            }
            return Some((pp, zfull));
        }
    }
    None
}
