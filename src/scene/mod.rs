//! Scenes: the arrangements that are minimised. A scene knows its charts, the particles in
//! range and its symmetry; it builds an [`crate::nlp::Nlp`] from the physics and reads the
//! solver's answer back as a profile.

pub mod chain;
pub mod curve;
pub mod refit;
pub mod shape;
pub mod single;
pub mod tube;
