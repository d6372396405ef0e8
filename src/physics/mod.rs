//! The membrane model as pure functions, generic over the number type so that one definition
//! gives values (`f64`) and exact derivatives (num-dual): the Morse adhesion potential and the
//! energy densities of the two profile charts. Lengths in units of R, energies in units of κ.

mod density;
mod envelope;
mod far_field;
mod morse;
mod particle;
mod repulsion;

pub use density::{
    ChartPoint, CurvePoint, area_parametric, area_r_of_z, area_z_of_r, bending_from,
    bending_numerator, bending_parametric, bending_r_of_z, bending_z_of_r, excess_area_parametric,
    meridional_curvature, speed_squared,
};
pub use envelope::{Bilayer, Enveloped, engulfment_limit, enveloped};
pub use far_field::far_field_coefficient;
pub use morse::morse;
pub use particle::{MAX_ASPECT, Particle};
pub use repulsion::Repulsion;
