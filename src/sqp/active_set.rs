//! The QP by an active-set Newton solve on the convexified Hessian's Cholesky factor: the
//! equality-constrained QP on a working set of rows, solved exactly in range space
//! (S z = A_W p₀ − b_W, S = A_W H⁻¹ A_Wᵀ, p = p₀ − H⁻¹A_Wᵀz), then the set corrected (add
//! violated rows, drop negative multipliers) until it settles. Exact where an interior point
//! runs out of accuracy (ill-conditioned QPs of fine grids), and one solve when the active
//! set is known from the last iteration.

use super::qp::QpLayout;
use nalgebra::{DMatrix, DVector};
use nalgebra_sparse::factorization::CscCholesky;
use std::cell::RefCell;
use std::collections::HashMap;

/// Where the active-set solve starts.
#[derive(Clone, Copy)]
pub(crate) enum ActiveGuess<'a> {
    /// From an interior-point answer: rows whose dual exceeds their slack.
    Interior { p: &'a [f64], z: &'a [f64] },
    /// From the previous iteration's duals (rows with a clearly positive dual): a warm start.
    /// Where every dual is zero (a start without multipliers, or none active) the rows at
    /// their bound at the iterate: a state refined onto a new grid holds its hard-core
    /// spacings there.
    Previous { z: &'a [f64] },
}

/// Most corrections of the working set before the solve gives up.
const MAX_CORRECTIONS: usize = 8;
/// A previous dual counts as active above this fraction of the largest one (interior-point
/// duals leave ~1e-10 on inactive rows).
const CLEAR_DUAL: f64 = 1e-6;
/// Feasibility and sign tolerances of the check, relative to the scale of b and of the duals.
const CHECK_TOL: f64 = 1e-9;

/// H⁻¹a_qᵀ of the QP rows q that active-set solves with one factor have used. The step, each
/// correction of its working set and the second-order correction share the factor and the
/// rows, and solving for the working set anew at every correction was four fifths of the
/// active-set time (fig5, perf): each row is solved for once.
#[derive(Default)]
pub(crate) struct SolvedRows(RefCell<HashMap<usize, Vec<f64>>>);

/// The QP's data for the active-set solve.
pub(crate) struct ActiveSetQp<'a> {
    pub layout: &'a QpLayout,
    pub factor: &'a CscCholesky<f64>,
    /// The rows solved for with `factor` so far (kept with it).
    pub solved: &'a SolvedRows,
    pub g: &'a [f64],
    pub a: &'a [f64],
    pub b: &'a [f64],
    /// Largest working set handled (its Schur complement is dense).
    pub max_rows: usize,
}

impl ActiveSetQp<'_> {
    fn dot_row(&self, q: usize, v: &[f64]) -> f64 {
        self.layout.a_rows[q]
            .iter()
            .map(|&(j, s)| self.a[s] * v[j])
            .sum()
    }

    fn initial_set(&self, guess: ActiveGuess) -> Vec<bool> {
        let l = self.layout;
        let m = l.rows.len();
        match guess {
            ActiveGuess::Interior { p, z } => (0..m)
                .map(|q| l.is_equality(q) || z[q] > (self.b[q] - self.dot_row(q, p)).max(0.0))
                .collect(),
            ActiveGuess::Previous { z } if z.iter().all(|&v| v == 0.0) => {
                let scale = self.b.iter().fold(1.0f64, |s, v| s.max(v.abs()));
                (0..m)
                    .map(|q| l.is_equality(q) || self.b[q] <= CHECK_TOL * scale)
                    .collect()
            }
            ActiveGuess::Previous { z } => {
                let zmax = z.iter().fold(1.0f64, |a, v| a.max(v.abs()));
                (0..m)
                    .map(|q| l.is_equality(q) || z.get(q).is_some_and(|&v| v > CLEAR_DUAL * zmax))
                    .collect()
            }
        }
    }

    /// The step and working-set multipliers of the equality-constrained QP on `w`.
    fn solve_on(&self, w: &[usize], p0: &[f64]) -> Option<(Vec<f64>, Vec<f64>)> {
        let n = self.layout.n;
        let mw = w.len();
        if mw == 0 {
            return Some((p0.to_vec(), Vec::new()));
        }
        let rows = &self.layout.a_rows;
        let v = self.columns(w); // H⁻¹ A_Wᵀ
        let mut s = DMatrix::<f64>::zeros(mw, mw);
        for (r, &q) in w.iter().enumerate() {
            for c in 0..mw {
                s[(r, c)] = rows[q]
                    .iter()
                    .map(|&(j, sl)| self.a[sl] * v[(j, c)])
                    .sum::<f64>();
            }
        }
        let rhs = DVector::from_iterator(mw, w.iter().map(|&q| self.dot_row(q, p0) - self.b[q]));
        let zw = match s.clone().cholesky() {
            Some(ch) => ch.solve(&rhs),
            None => s.lu().solve(&rhs)?,
        };
        let mut pp = p0.to_vec();
        for c in 0..mw {
            for j in 0..n {
                pp[j] -= zw[c] * v[(j, c)];
            }
        }
        Some((pp, zw.iter().copied().collect()))
    }

    /// H⁻¹A_Wᵀ: the rows of `w` not solved for with this factor before solved together (a
    /// column each, as one solve of them all gives), then kept.
    fn columns(&self, w: &[usize]) -> DMatrix<f64> {
        let n = self.layout.n;
        let mut kept = self.solved.0.borrow_mut();
        let missing: Vec<usize> = w
            .iter()
            .copied()
            .filter(|q| !kept.contains_key(q))
            .collect();
        if !missing.is_empty() {
            let mut at = DMatrix::<f64>::zeros(n, missing.len());
            for (c, &q) in missing.iter().enumerate() {
                for &(j, sl) in &self.layout.a_rows[q] {
                    at[(j, c)] += self.a[sl];
                }
            }
            let v = self.factor.solve(&at);
            for (c, &q) in missing.iter().enumerate() {
                kept.insert(q, v.column(c).iter().copied().collect());
            }
        }
        let cols: Vec<&Vec<f64>> = w.iter().map(|q| &kept[q]).collect();
        DMatrix::from_fn(n, w.len(), |j, c| cols[c][j])
    }

    /// Correct the working set: drop rows with negative multipliers, add violated rows.
    /// Returns whether it changed.
    fn correct(&self, active: &mut [bool], w: &[usize], zw: &[f64], p: &[f64]) -> bool {
        let l = self.layout;
        let scale = self.b.iter().fold(1.0f64, |s, v| s.max(v.abs()));
        let zmax = zw.iter().fold(1.0f64, |s, v| s.max(v.abs()));
        let mut changed = false;
        for (c, &q) in w.iter().enumerate() {
            if !l.is_equality(q) && zw[c] < -CHECK_TOL * zmax {
                active[q] = false;
                changed = true;
            }
        }
        for q in l.n_zero..l.rows.len() {
            if !active[q] && self.dot_row(q, p) > self.b[q] + CHECK_TOL * scale {
                active[q] = true;
                changed = true;
            }
        }
        changed
    }

    /// The exact QP answer (step, duals per QP row), or None if the set does not settle.
    pub fn solve(&self, guess: ActiveGuess) -> Option<(Vec<f64>, Vec<f64>)> {
        let l = self.layout;
        let m = l.rows.len();
        let mut active = self.initial_set(guess);
        let p0: Vec<f64> = {
            let rhs = DVector::from_iterator(l.n, self.g.iter().map(|v| -v));
            self.factor.solve(&rhs).iter().copied().collect()
        };
        for _ in 0..MAX_CORRECTIONS {
            let w: Vec<usize> = (0..m).filter(|&q| active[q]).collect();
            if w.len() > self.max_rows {
                return None;
            }
            let (pp, zw) = self.solve_on(&w, &p0)?;
            if pp.iter().chain(zw.iter()).any(|v| !v.is_finite()) {
                return None;
            }
            if !self.correct(&mut active, &w, &zw, &pp) {
                let mut zfull = vec![0.0; m];
                for (c, &q) in w.iter().enumerate() {
                    zfull[q] = if l.is_equality(q) {
                        zw[c]
                    } else {
                        zw[c].max(0.0)
                    };
                }
                return Some((pp, zfull));
            }
        }
        None
    }
}
