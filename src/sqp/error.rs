//! Mistakes in what a caller hands the solver: refused before any iteration, as Clarabel
//! refuses bad input data, so they never pass for a numerical outcome.

/// Why a solve could not start.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SolveError {
    #[error("the starting point has {got} entries, the problem {expected} variables")]
    StartLength { expected: usize, got: usize },
    #[error("the multiplier estimate has {got} entries, the problem {expected} constraint rows")]
    MultiplierLength { expected: usize, got: usize },
    #[error("entry {index} ({name}) of the starting point is not finite")]
    StartNotFinite { index: usize, name: String },
    #[error("a bound of {name} is NaN")]
    NanBound { name: String },
    #[error("the bounds of {name} cross: lower {lower} > upper {upper}")]
    CrossedBounds {
        name: String,
        lower: f64,
        upper: f64,
    },
}
