//! What a node of a piece is made of: sources (variables or constants), values affine in
//! the local variables, and the point with its s-derivatives.

use super::*;

/// A quantity that is either a problem variable or a constant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Src {
    /// Problem variable with this index.
    Var(usize),
    /// A constant.
    Const(f64),
}

impl Src {
    /// Its value at `x`.
    pub fn value(&self, x: &[f64]) -> f64 {
        match *self {
            Src::Var(i) => x[i],
            Src::Const(c) => c,
        }
    }
}

/// Which coordinate a piece is parametrised by.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum Chart {
    /// Chart 1: r(z), the free values are radii.
    #[serde(rename = "r(z)")]
    RofZ,
    /// Chart 2: z(r), the free values are heights.
    #[serde(rename = "z(r)")]
    ZofR,
}

/// c + Σ w_k x_k over a term's local variables. A node's geometry holds six or more of
/// these, nearly all of at most four entries: kept inline, building a 1000-point model
/// spent a tenth of a warm solve in their allocations.
#[derive(Clone, Debug, Default)]
pub struct Lin {
    /// Constant part.
    pub c: f64,
    /// Weights on local variables (local index, weight).
    pub w: SmallVec<[(u8, f64); 4]>,
}

impl Lin {
    /// self − other.
    pub fn sub(&self, other: &Lin) -> Lin {
        let mut out = self.clone();
        out.c -= other.c;
        for &(k, w) in &other.w {
            match out.w.iter_mut().find(|(kk, _)| *kk == k) {
                Some(e) => e.1 -= w,
                None => out.w.push((k, -w)),
            }
        }
        out
    }

    #[inline]
    /// Its value at local values `x`.
    pub fn eval<D: Scalar>(&self, x: &[D]) -> D {
        let mut acc = D::from(self.c);
        for &(k, w) in &self.w {
            acc += x[k as usize] * w;
        }
        acc
    }
}

/// The local variables of one term, collected while its affine pieces are built.
#[derive(Clone, Debug)]
pub struct Locals {
    /// Problem indices of the local variables, in local order.
    pub vars: Vec<usize>,
}

/// Room for a node's local variables at once: five in a piece whose range moves, more only
/// where moving centres or a spacing join (growing the list one by one had been a tenth of
/// building a model).
const LOCALS_ROOM: usize = 8;

impl Default for Locals {
    fn default() -> Self {
        Self {
            vars: Vec::with_capacity(LOCALS_ROOM),
        }
    }
}

impl Locals {
    fn slot(&mut self, var: usize) -> u8 {
        match self.vars.iter().position(|&v| v == var) {
            Some(k) => k as u8,
            None => {
                self.vars.push(var);
                (self.vars.len() - 1) as u8
            }
        }
    }

    /// The affine combination Σ w·src.
    pub fn lin(&mut self, terms: &[(Src, f64)]) -> Lin {
        let mut out = Lin::default();
        for &(s, w) in terms {
            if w == 0.0 {
                continue;
            }
            match s {
                Src::Const(c) => out.c += w * c,
                Src::Var(v) => {
                    let k = self.slot(v);
                    match out.w.iter_mut().find(|(kk, _)| *kk == k) {
                        Some(e) => e.1 += w,
                        None => out.w.push((k, w)),
                    }
                }
            }
        }
        out
    }
}

/// The point and its s-derivatives at one node, affine in the local variables.
#[derive(Clone, Debug)]
pub struct NodeGeom {
    /// The piece's chart.
    pub chart: Chart,
    /// Free coordinate and its first and second s-derivatives.
    pub f: [Lin; 3],
    /// Chart coordinate and its first and second s-derivatives.
    pub p: [Lin; 3],
    /// The particle spacing L of a periodic scene (None otherwise).
    pub spacing: Option<Lin>,
    /// Centres of particles that move with the variables (those in the node's reach).
    pub centres: Vec<Lin>,
    /// The particle of each centre, where the node feels only some (empty: all, in order).
    pub centre_ids: Vec<usize>,
}

impl NodeGeom {
    /// L at the local variables, if the scene is periodic.
    #[inline]
    pub fn spacing<D: Scalar>(&self, x: &[D]) -> Option<D> {
        self.spacing.as_ref().map(|l| l.eval(x))
    }

    /// The moving centres at the local variables, evaluated as they are consumed.
    #[inline]
    pub fn moving<'a, D: Scalar>(&'a self, x: &'a [D]) -> impl Iterator<Item = D> + 'a {
        self.centres.iter().map(move |l| l.eval(x))
    }

    /// The centre of moving particle `particle` (one the node feels).
    pub fn centre(&self, particle: usize) -> &Lin {
        if self.centre_ids.is_empty() {
            return &self.centres[particle];
        }
        let k = self.centre_ids.iter().position(|&j| j == particle);
        &self.centres[k.expect("a clearance row of a node in the particle's reach")]
    }

    /// The affine forms of the point and its s-derivatives.
    pub fn lins(&self) -> CurvePoint<&Lin> {
        let ([f, fs, fss], [p, ps, pss]) = (&self.f, &self.p);
        match self.chart {
            Chart::RofZ => CurvePoint {
                r: f,
                rs: fs,
                rss: fss,
                z: p,
                zs: ps,
                zss: pss,
            },
            Chart::ZofR => CurvePoint {
                r: p,
                rs: ps,
                rss: pss,
                z: f,
                zs: fs,
                zss: fss,
            },
        }
    }

    #[inline]
    /// The point and its derivatives at local values `x`.
    pub fn eval<D: Scalar>(&self, x: &[D]) -> CurvePoint<D> {
        self.lins().map(|l| l.eval(x))
    }
}
