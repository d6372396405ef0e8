//! Sparse assembly of gradient, constraint Jacobian and Hessian of the Lagrangian.
//!
//! The sparsity patterns are built once from the stencils' variable lists; each evaluation
//! then scatters local derivatives into fixed slots, O(number of terms).

use super::problem::{ConstraintKind, Nlp};
use nalgebra_sparse::pattern::SparsityPattern;

/// Where a constraint row or a bound lands in the QP's constraint matrix
/// `A p + s = b`, `s` in (zero cone)^{n_zero} × (nonnegative cone)^{rest}.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Row {
    /// Equality constraint row, natural index `r`.
    Equality(usize),
    /// Variable fixed by `lower == upper`.
    Fixed(usize),
    /// Inequality constraint row, natural index `r`.
    Inequality(usize),
    Lower(usize),
    Upper(usize),
}

/// Largest number of entries of an A row that may be used for Hessian augmentation.
const MAX_AUGMENT: usize = 16;

/// One QP row's entries (variable, slot in A) and the Hessian slots of its outer product,
/// empty for rows too dense to augment.
pub(crate) struct AugRow {
    pub entries: Vec<(usize, usize)>,
    pub hslots: Vec<usize>,
}

pub(crate) struct Assembly {
    pub n: usize,
    pub m: usize,
    pub aug_rows: Vec<AugRow>,
    /// Full symmetric Hessian pattern (both triangles, diagonal always present).
    pub h_pattern: SparsityPattern,
    pub h_diag: Vec<usize>,
    /// Upper triangle in CSC for Clarabel: column pointers, row indices and the slots of
    /// the full pattern they take their values from.
    pub p_colptr: Vec<usize>,
    pub p_rowval: Vec<usize>,
    pub p_from: Vec<usize>,
    obj_slots: Vec<Vec<usize>>,
    con_slots: Vec<Vec<usize>>,
    /// First natural row of each constraint group.
    con_first: Vec<usize>,
    /// The QP constraint matrix structure, values of the bound rows pre-filled.
    pub a_colptr: Vec<usize>,
    pub a_rowval: Vec<usize>,
    /// The same structure by rows: (column, value slot) of every entry of each QP row.
    pub a_rows: Vec<Vec<(usize, usize)>>,
    pub a_template: Vec<f64>,
    con_aslots: Vec<Vec<usize>>,
    pub rows: Vec<Row>,
    pub n_zero: usize,
    /// QP row of natural constraint row r.
    pub qp_row: Vec<usize>,
    /// Sign of each natural row in A (+1 equality, −1 inequality).
    pub sign: Vec<f64>,
}

/// Values at one iterate.
#[derive(Clone, Debug, Default)]
pub(crate) struct Evaluation {
    pub f: f64,
    pub g: Vec<f64>,
    /// Σ |local gradient contributions| per variable: the scale of ∇f's round-off.
    pub g_abs: Vec<f64>,
    pub c: Vec<f64>,
    /// Hessian of the Lagrangian on the full pattern.
    pub h: Vec<f64>,
    /// QP constraint matrix values (Jacobian rows signed, bound rows ±1).
    pub a: Vec<f64>,
}

impl Evaluation {
    pub fn is_finite(&self) -> bool {
        self.f.is_finite()
            && self.g.iter().all(|v| v.is_finite())
            && self.c.iter().all(|v| v.is_finite())
            && self.h.iter().all(|v| v.is_finite())
            && self.a.iter().all(|v| v.is_finite())
    }
}

/// Sorted unique (col, row) pairs → CSC; returns colptr, rowval.
fn csc_from_pairs(ncols: usize, mut pairs: Vec<(usize, usize)>) -> (Vec<usize>, Vec<usize>) {
    pairs.sort_unstable();
    pairs.dedup();
    let mut colptr = vec![0usize; ncols + 1];
    for &(c, _) in &pairs {
        colptr[c + 1] += 1;
    }
    for j in 0..ncols {
        colptr[j + 1] += colptr[j];
    }
    let rowval = pairs.into_iter().map(|(_, r)| r).collect();
    (colptr, rowval)
}

fn slot(colptr: &[usize], rowval: &[usize], row: usize, col: usize) -> usize {
    let range = colptr[col]..colptr[col + 1];
    let k = rowval[range.clone()]
        .binary_search(&row)
        .expect("entry is in the pattern");
    range.start + k
}

impl Assembly {
    pub fn new(nlp: &Nlp) -> Self {
        let n = nlp.num_vars();
        // Constraint rows in QP order.
        let mut con_first = Vec::new();
        let mut m = 0;
        for g in &nlp.constraints {
            con_first.push(m);
            m += g.rows;
        }
        let mut rows = Vec::new();
        for (gi, g) in nlp.constraints.iter().enumerate() {
            if g.kind == ConstraintKind::Equality {
                rows.extend((0..g.rows).map(|k| Row::Equality(con_first[gi] + k)));
            }
        }
        for i in 0..n {
            if nlp.lower[i] == nlp.upper[i] {
                rows.push(Row::Fixed(i));
            }
        }
        let n_zero = rows.len();
        for (gi, g) in nlp.constraints.iter().enumerate() {
            if g.kind == ConstraintKind::Inequality {
                rows.extend((0..g.rows).map(|k| Row::Inequality(con_first[gi] + k)));
            }
        }
        for i in 0..n {
            if nlp.lower[i] != nlp.upper[i] && nlp.lower[i].is_finite() {
                rows.push(Row::Lower(i));
            }
        }
        for i in 0..n {
            if nlp.lower[i] != nlp.upper[i] && nlp.upper[i].is_finite() {
                rows.push(Row::Upper(i));
            }
        }
        let mut qp_row = vec![0; m];
        let mut sign = vec![0.0; m];
        for (q, r) in rows.iter().enumerate() {
            match *r {
                Row::Equality(r) => {
                    qp_row[r] = q;
                    sign[r] = 1.0;
                }
                Row::Inequality(r) => {
                    qp_row[r] = q;
                    sign[r] = -1.0;
                }
                _ => {}
            }
        }
        // A pattern.
        let mut apairs = Vec::new();
        for (gi, g) in nlp.constraints.iter().enumerate() {
            for k in 0..g.terms.len() {
                let q = qp_row[con_first[gi] + g.row_of[k]];
                for &i in g.terms.vars(k) {
                    apairs.push((i, q));
                }
            }
        }
        for (q, r) in rows.iter().enumerate() {
            if let Row::Fixed(i) | Row::Lower(i) | Row::Upper(i) = *r {
                apairs.push((i, q));
            }
        }
        let (a_colptr, a_rowval) = csc_from_pairs(n, apairs);
        let mut a_template = vec![0.0; a_rowval.len()];
        for (q, r) in rows.iter().enumerate() {
            let (i, v) = match *r {
                Row::Fixed(i) | Row::Upper(i) => (i, 1.0),
                Row::Lower(i) => (i, -1.0),
                _ => continue,
            };
            a_template[slot(&a_colptr, &a_rowval, q, i)] = v;
        }
        let con_aslots = nlp
            .constraints
            .iter()
            .enumerate()
            .map(|(gi, g)| {
                let mut s = Vec::new();
                for k in 0..g.terms.len() {
                    let q = qp_row[con_first[gi] + g.row_of[k]];
                    for &i in g.terms.vars(k) {
                        s.push(slot(&a_colptr, &a_rowval, q, i));
                    }
                }
                s
            })
            .collect();
        // Hessian pattern.
        let mut pairs: Vec<(usize, usize)> = (0..n).map(|i| (i, i)).collect();
        let nonlinear_cons = nlp.constraints.iter().filter(|g| !g.terms.is_linear());
        for t in nlp.objective.iter().chain(nonlinear_cons.map(|g| &g.terms)) {
            for k in 0..t.len() {
                let v = t.vars(k);
                for &i in v {
                    for &j in v {
                        pairs.push((j, i));
                    }
                }
            }
        }
        // A by rows; rows with few entries may be added to the Hessian as ρ·aᵀa
        // (augmentation).
        let mut a_rows: Vec<Vec<(usize, usize)>> = vec![Vec::new(); rows.len()];
        for j in 0..n {
            for s in a_colptr[j]..a_colptr[j + 1] {
                a_rows[a_rowval[s]].push((j, s));
            }
        }
        let mut row_entries = a_rows.clone();
        for e in row_entries.iter_mut() {
            if e.len() > MAX_AUGMENT {
                e.clear();
            }
            for &(i, _) in e.iter() {
                for &(j, _) in e.iter() {
                    pairs.push((j, i));
                }
            }
        }
        let (hcol, hrow) = csc_from_pairs(n, pairs);
        let aug_rows = row_entries
            .into_iter()
            .map(|e| {
                let hslots = e
                    .iter()
                    .flat_map(|&(i, _)| e.iter().map(move |&(j, _)| (i, j)))
                    .map(|(i, j)| slot(&hcol, &hrow, i, j))
                    .collect();
                AugRow { entries: e, hslots }
            })
            .collect();
        let h_diag = (0..n).map(|i| slot(&hcol, &hrow, i, i)).collect();
        let group_slots = |t: &dyn super::stencil::TermGroup| -> Vec<usize> {
            let mut s = Vec::with_capacity(t.len() * t.arity() * t.arity());
            for k in 0..t.len() {
                let v = t.vars(k);
                for &i in v {
                    for &j in v {
                        s.push(slot(&hcol, &hrow, i, j));
                    }
                }
            }
            s
        };
        let obj_slots = nlp
            .objective
            .iter()
            .map(|t| group_slots(t.as_ref()))
            .collect();
        let con_slots = nlp
            .constraints
            .iter()
            .map(|g| {
                if g.terms.is_linear() {
                    Vec::new()
                } else {
                    group_slots(g.terms.as_ref())
                }
            })
            .collect();
        let (mut p_colptr, mut p_rowval, mut p_from) = (vec![0], Vec::new(), Vec::new());
        for j in 0..n {
            for s in hcol[j]..hcol[j + 1] {
                if hrow[s] <= j {
                    p_rowval.push(hrow[s]);
                    p_from.push(s);
                }
            }
            p_colptr.push(p_rowval.len());
        }
        let h_pattern = SparsityPattern::try_from_offsets_and_indices(n, n, hcol, hrow)
            .expect("valid Hessian pattern");
        Self {
            n,
            m,
            aug_rows,
            h_pattern,
            h_diag,
            p_colptr,
            p_rowval,
            p_from,
            obj_slots,
            con_slots,
            con_first,
            a_colptr,
            a_rowval,
            a_rows,
            a_template,
            con_aslots,
            rows,
            n_zero,
            qp_row,
            sign,
        }
    }

    /// Evaluate f, ∇f, c, the QP matrix A and the Hessian of the Lagrangian
    /// ∇²f − Σ λ_r ∇²c_r at `x`.
    pub fn evaluate(&self, nlp: &Nlp, x: &[f64], lambda: &[f64], out: &mut Evaluation) {
        const MAXK: usize = 16;
        out.f = 0.0;
        out.g.clear();
        out.g.resize(self.n, 0.0);
        out.g_abs.clear();
        out.g_abs.resize(self.n, 0.0);
        out.c.clear();
        out.c.resize(self.m, 0.0);
        out.h.clear();
        out.h.resize(self.h_pattern.nnz(), 0.0);
        out.a.clear();
        out.a.extend_from_slice(&self.a_template);
        let mut g = [0.0; MAXK];
        let mut h = [0.0; MAXK * MAXK];
        for (t, slots) in nlp.objective.iter().zip(&self.obj_slots) {
            let k2 = t.arity() * t.arity();
            assert!(t.arity() <= MAXK, "stencils have at most {MAXK} variables");
            for k in 0..t.len() {
                out.f += t.derivatives(k, x, &mut g, &mut h);
                for (a, &i) in t.vars(k).iter().enumerate() {
                    out.g[i] += g[a];
                    out.g_abs[i] += g[a].abs();
                }
                for (s, hv) in slots[k * k2..(k + 1) * k2].iter().zip(&h[..k2]) {
                    out.h[*s] += hv;
                }
            }
        }
        for (gi, grp) in nlp.constraints.iter().enumerate() {
            let t = &grp.terms;
            let ka = t.arity();
            let k2 = ka * ka;
            let aslots = &self.con_aslots[gi];
            let hslots = &self.con_slots[gi];
            for k in 0..t.len() {
                let r = self.con_first[gi] + grp.row_of[k];
                out.c[r] += t.derivatives(k, x, &mut g, &mut h);
                for (s, gv) in aslots[k * ka..(k + 1) * ka].iter().zip(&g[..ka]) {
                    out.a[*s] += self.sign[r] * gv;
                }
                let l = lambda.get(r).copied().unwrap_or(0.0);
                if !hslots.is_empty() && l != 0.0 {
                    for (s, hv) in hslots[k * k2..(k + 1) * k2].iter().zip(&h[..k2]) {
                        out.h[*s] -= l * hv;
                    }
                }
            }
        }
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
            let r = &self.aug_rows[q];
            let k = r.entries.len();
            for (ia, &(i, si)) in r.entries.iter().enumerate() {
                g[i] -= rho * b[q] * a[si];
                for (jb, &(_, sj)) in r.entries.iter().enumerate() {
                    h[r.hslots[ia * k + jb]] += rho * a[si] * a[sj];
                }
            }
        }
    }

    /// y = Aᵀ z for the QP constraint matrix with values `a`.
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

    /// y = H p on the full symmetric pattern.
    pub fn h_mul(&self, h: &[f64], p: &[f64], y: &mut [f64]) {
        let off = self.h_pattern.major_offsets();
        let idx = self.h_pattern.minor_indices();
        y.fill(0.0);
        for j in 0..self.n {
            for s in off[j]..off[j + 1] {
                y[idx[s]] += h[s] * p[j];
            }
        }
    }
}
