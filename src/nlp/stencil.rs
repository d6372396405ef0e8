//! Local terms: a scalar function of a few variables, written once and generic over the
//! number type, so that one definition yields the value (with `f64`), and the exact gradient
//! and Hessian (with num-dual's second-order dual vectors).

pub use crate::scalar::Scalar;
use num_dual::{Dual2SVec64, DualSVec64};

/// A scalar function of `K` variables with per-instance constant data `Param`.
///
/// Implement `eval` once, generically; the problem evaluates it with `f64` in line searches,
/// with `DualSVec64<K>` (value and gradient) where a first-order test may end the solve, and
/// with `Dual2SVec64<K>` (value, gradient and Hessian in one pass) at iterates.
pub trait Stencil<const K: usize>: Send + Sync + 'static {
    /// Constant data of one instance (a grid coordinate, a quadrature weight, a target).
    type Param: Send + Sync + 'static;

    /// The value of the term at the local variables `x`.
    fn eval<D: Scalar>(&self, x: [D; K], p: &Self::Param) -> D;

    /// True if the term is affine in `x` (its Hessian is skipped).
    fn is_linear(&self) -> bool {
        false
    }

    /// The value, with the gradient into `g[..K]` and the row-major Hessian into
    /// `h[..K*K]` (every entry written), by a route cheaper than one dual number over all K
    /// variables; None (the default) takes that route.
    fn derivatives(
        &self,
        _x: &[f64; K],
        _p: &Self::Param,
        _g: &mut [f64],
        _h: &mut [f64],
    ) -> Option<f64> {
        None
    }
}

/// Many instances of one stencil, each on its own variables, behind an object-safe face.
pub(crate) trait TermGroup: Send + Sync {
    fn len(&self) -> usize;
    fn arity(&self) -> usize;
    fn is_linear(&self) -> bool;
    /// Global variable indices of instance `k`.
    fn vars(&self, k: usize) -> &[usize];
    fn value(&self, k: usize, x: &[f64]) -> f64;
    /// Value; gradient into `g[..K]`; Hessian (row-major) into `h[..K*K]`.
    fn derivatives(&self, k: usize, x: &[f64], g: &mut [f64], h: &mut [f64]) -> f64;
    /// Value; gradient into `g[..K]` (first-order dual numbers: no Hessian paid for).
    fn gradient(&self, k: usize, x: &[f64], g: &mut [f64]) -> f64;
}

pub(crate) struct Terms<S: Stencil<K>, const K: usize> {
    pub stencil: S,
    pub vars: Vec<[usize; K]>,
    pub params: Vec<S::Param>,
}

impl<S: Stencil<K>, const K: usize> TermGroup for Terms<S, K> {
    fn len(&self) -> usize {
        self.vars.len()
    }
    fn arity(&self) -> usize {
        K
    }
    fn is_linear(&self) -> bool {
        self.stencil.is_linear()
    }
    fn vars(&self, k: usize) -> &[usize] {
        &self.vars[k]
    }
    #[inline]
    fn value(&self, k: usize, x: &[f64]) -> f64 {
        let idx = &self.vars[k];
        let local: [f64; K] = std::array::from_fn(|a| x[idx[a]]);
        self.stencil.eval(local, &self.params[k])
    }
    #[inline]
    fn derivatives(&self, k: usize, x: &[f64], g: &mut [f64], h: &mut [f64]) -> f64 {
        let idx = &self.vars[k];
        let values: [f64; K] = std::array::from_fn(|a| x[idx[a]]);
        if let Some(v) = self.stencil.derivatives(&values, &self.params[k], g, h) {
            return v;
        }
        let local: [Dual2SVec64<K>; K] =
            std::array::from_fn(|a| Dual2SVec64::<K>::from_re(values[a]).derivative(a));
        let r = self.stencil.eval(local, &self.params[k]);
        match &r.v1.0 {
            Some(m) => {
                for a in 0..K {
                    g[a] = m[(0, a)];
                }
            }
            None => g[..K].fill(0.0),
        }
        match &r.v2.0 {
            Some(m) => {
                for a in 0..K {
                    for b in 0..K {
                        h[a * K + b] = m[(a, b)];
                    }
                }
            }
            None => h[..K * K].fill(0.0),
        }
        r.re
    }
    #[inline]
    fn gradient(&self, k: usize, x: &[f64], g: &mut [f64]) -> f64 {
        let idx = &self.vars[k];
        let local: [DualSVec64<K>; K] =
            std::array::from_fn(|a| DualSVec64::<K>::from_re(x[idx[a]]).derivative(a));
        let r = self.stencil.eval(local, &self.params[k]);
        match &r.eps.0 {
            Some(m) => {
                for a in 0..K {
                    g[a] = m[a];
                }
            }
            None => g[..K].fill(0.0),
        }
        r.re
    }
}

/// Define a parameterless stencil from an expression in its local variables.
///
/// ```
/// tubewrap::stencil!(Rosenbrock<2>, |x| (x[1] - x[0] * x[0]).powi(2) * 100.0 + (-x[0] + 1.0).powi(2));
/// tubewrap::stencil!(linear Sum<3>, |x| x[0] + x[1] + x[2] - 1.0);
/// ```
/// Constants go on the right of an operator (`x[0] * 2.0`, not `2.0 * x[0]`).
#[macro_export]
macro_rules! stencil {
    (linear $name:ident<$k:literal>, |$x:ident| $body:expr) => {
        $crate::stencil!(@def $name, $k, $x, $body, true);
    };
    ($name:ident<$k:literal>, |$x:ident| $body:expr) => {
        $crate::stencil!(@def $name, $k, $x, $body, false);
    };
    (@def $name:ident, $k:literal, $x:ident, $body:expr, $lin:expr) => {
        #[derive(Clone, Copy, Debug)]
        pub struct $name;
        impl $crate::nlp::Stencil<$k> for $name {
            type Param = ();
            #[inline]
            fn eval<D: $crate::nlp::Scalar>(&self, $x: [D; $k], _: &()) -> D {
                $body
            }
            fn is_linear(&self) -> bool {
                $lin
            }
        }
    };
}
