//! Local terms whose number of variables is known only when the problem is built (an end
//! node of a profile touches four values, an interior node three; a chart may or may not
//! have a variable range). A [`LocalTerm`] is written once over a slice of local values;
//! [`Nlp::add_local_objective`] groups the instances by arity and evaluates each group with
//! fixed-size dual numbers, so no derivative is computed on padding.

use super::problem::{ConstraintKind, GroupId, Nlp, Split};
use super::stencil::{Scalar, Stencil};

/// A scalar function of a few local variables, generic over the number type.
pub trait LocalTerm: Clone + Send + Sync + 'static {
    /// Constant data of one instance.
    type Param: Send + Sync + 'static;
    /// The value at the local variables `x` (as many as the instance lists).
    fn eval<D: Scalar>(&self, x: &[D], p: &Self::Param) -> D;
    /// True if the term is affine in `x`.
    fn is_linear(&self) -> bool {
        false
    }
    /// The value, with the gradient into `g` and the row-major Hessian into `h` (every
    /// entry written), by a route cheaper than one dual number over all of `x`; None (the
    /// default) takes that route.
    fn derivatives(
        &self,
        _x: &[f64],
        _p: &Self::Param,
        _g: &mut [f64],
        _h: &mut [f64],
    ) -> Option<f64> {
        None
    }
}

/// A [`LocalTerm`] seen as a fixed-arity [`Stencil`].
struct Fixed<T, const K: usize>(T);

impl<T: LocalTerm, const K: usize> Stencil<K> for Fixed<T, K> {
    type Param = T::Param;
    #[inline]
    fn eval<D: Scalar>(&self, x: [D; K], p: &T::Param) -> D {
        self.0.eval(&x, p)
    }
    fn is_linear(&self) -> bool {
        self.0.is_linear()
    }
    #[inline]
    fn derivatives(&self, x: &[f64; K], p: &T::Param, g: &mut [f64], h: &mut [f64]) -> Option<f64> {
        self.0.derivatives(x, p, g, h)
    }
}

/// Largest arity a local term may have.
pub const MAX_LOCAL_ARITY: usize = 16;

type Instances<P> = Vec<(Vec<usize>, P)>;

/// Instances of one arity split as the problem keeps them (each parameter moved once).
fn to_fixed<P, const K: usize>(inst: Instances<P>) -> Split<P, K> {
    inst.into_iter()
        .map(|(v, p)| {
            let a: [usize; K] = v.try_into().expect("instances grouped by arity");
            (a, p)
        })
        .unzip()
}

macro_rules! dispatch {
    ($k:expr, $inst:expr, |$kk:ident, $fixed:ident| $call:expr, [$($n:literal),*]) => {
        match $k {
            $($n => { const $kk: usize = $n; let $fixed = to_fixed::<_, $n>($inst); $call })*
            k => panic!("local term of arity {k} (1..={MAX_LOCAL_ARITY} supported)"),
        }
    };
}

/// Split instances into runs of equal arity, keeping their order.
fn by_arity<P>(instances: Instances<P>) -> Vec<(usize, Instances<P>)> {
    let arity = instances.first().map(|(v, _)| v.len());
    if let Some(k) = arity.filter(|&k| instances.iter().all(|(v, _)| v.len() == k)) {
        // (One arity: the list as it is, no item moved.)
        return vec![(k, instances)];
    }
    let mut out: Vec<(usize, Instances<P>)> = Vec::new();
    let total = instances.len();
    for (v, p) in instances {
        let k = v.len();
        match out.iter_mut().find(|(kk, _)| *kk == k) {
            Some((_, list)) => list.push((v, p)),
            None => {
                // Most instances share one arity: room for all avoids regrowing big items.
                let mut list = Vec::with_capacity(total);
                list.push((v, p));
                out.push((k, list));
            }
        }
    }
    out
}

impl Nlp {
    /// Add objective terms of any arity (grouped by arity internally).
    pub fn add_local_objective<T: LocalTerm>(
        &mut self,
        term: T,
        instances: Instances<T::Param>,
    ) -> &mut Self {
        for (k, inst) in by_arity(instances) {
            dispatch!(
                k,
                inst,
                |K, fixed| {
                    self.add_objective_split(Fixed::<T, K>(term.clone()), fixed);
                },
                [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16]
            );
        }
        self
    }

    /// Add a named constraint group, one row per instance; all instances must have the same
    /// arity (so that the group's rows keep their order and names). None if there are no
    /// instances (no group is added).
    pub fn add_local_constraints<T: LocalTerm>(
        &mut self,
        name: impl Into<String>,
        kind: ConstraintKind,
        term: T,
        instances: Instances<T::Param>,
    ) -> Option<GroupId> {
        let k = instances.first().map(|(v, _)| v.len())?;
        assert!(
            instances.iter().all(|(v, _)| v.len() == k),
            "a constraint group needs one arity"
        );
        let name = name.into();
        let id = dispatch!(
            k,
            instances,
            |K, fixed| self.add_constraints_split(name, kind, Fixed::<T, K>(term), fixed),
            [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16]
        );
        Some(id)
    }

    /// Add constraint rows of mixed arity as one group per arity, named `name`, `name.1`,
    /// `name.2`, … in the order the arities first appear; returns the groups.
    pub fn add_local_constraint_groups<T: LocalTerm>(
        &mut self,
        name: &str,
        kind: ConstraintKind,
        term: T,
        instances: Instances<T::Param>,
    ) -> Vec<GroupId> {
        by_arity(instances)
            .into_iter()
            .enumerate()
            .filter_map(|(j, (_, rows))| {
                let group = if j == 0 {
                    name.to_string()
                } else {
                    format!("{name}.{j}")
                };
                self.add_local_constraints(group, kind, term.clone(), rows)
            })
            .collect()
    }
}
