//! The number type shared by the physics and the problem interface: `f64` for values, and
//! num-dual's dual numbers for exact derivatives. Kept apart so that neither the physics nor
//! the solver's problem interface owns it.

use num_dual::DualNum;

/// A real number that a term can be evaluated with: `f64`, or a dual number carrying
/// derivatives.
pub trait Scalar: DualNum<Primitive = f64> + Copy {}
impl<D: DualNum<Primitive = f64> + Copy> Scalar for D {}
