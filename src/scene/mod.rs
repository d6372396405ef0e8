//! Scenes: the arrangements that are minimised. A scene knows its charts, the particles in
//! range and its symmetry; it builds an [`crate::nlp::Nlp`] from the physics and reads the
//! solver's answer back as a profile.

pub mod chain;
pub mod curve;
pub mod refit;
pub mod shape;
pub mod single;
pub mod tube;

/// A solved state as the scenes compare them when several starts or paths lead to one (ρ, u).
pub trait Candidate {
    fn solution(&self) -> &crate::sqp::Solution;
    /// Converged and off the wrapping limits.
    fn is_physical(&self) -> bool;
}

/// The better of two states: physical first, then converged, then the lower energy.
pub fn better<S: Candidate>(a: S, b: S) -> S {
    let key = |s: &S| (!s.is_physical(), !s.solution().converged());
    match key(&a).cmp(&key(&b)) {
        std::cmp::Ordering::Less => a,
        std::cmp::Ordering::Greater => b,
        _ if a.solution().objective <= b.solution().objective => a,
        _ => b,
    }
}
