//! Solve, then re-fit the grid to the solution and solve again until the grid stays put:
//! the grids of the single-particle and chain scenes follow their solutions (the split of
//! points among the chart pieces follows the junctions, a graded grid the contact line), so
//! a state's grid is a function of the state, not of the start.

use crate::nlp::Nlp;
use crate::sqp::{Settings, Solution, Sqp};

/// A built problem whose grid can be re-fitted to a solution.
pub trait Refit: Sized {
    fn nlp(&self) -> &Nlp;
    /// The problem on the grid fitted to `solution`, the solution interpolated onto it, and
    /// a line saying how the grid changed; None if the grid should stay.
    fn refitted(&self, solution: &Solution) -> Option<(Self, Vec<f64>, String)>;
}

/// Most re-fits after the first solve.
pub const MAX_REFITS: usize = 3;

/// Solve `model` from `x0` (and multipliers `lambda`), re-fitting while the grid moves;
/// every solve and re-fit is appended to `path`.
pub fn solve_refitting<M: Refit>(
    settings: &Settings,
    mut model: M,
    mut x0: Vec<f64>,
    mut lambda: Option<Vec<f64>>,
    path: &mut Vec<String>,
) -> (M, Solution) {
    let sqp = Sqp::new(settings.clone());
    let mut refits = 0;
    loop {
        let solution = sqp
            .solve_warm(model.nlp(), &x0, lambda.as_deref())
            .expect("TEMP");
        path.push(format!(
            "{}: {} in {} iterations",
            if refits == 0 {
                "solve"
            } else {
                "re-solve on the refitted grid"
            },
            solution.status,
            solution.iterations
        ));
        if !solution.converged() || refits == MAX_REFITS {
            return (model, solution);
        }
        let Some((next, x, what)) = model.refitted(&solution) else {
            return (model, solution);
        };
        path.push(what);
        model = next;
        x0 = x;
        lambda = None;
        refits += 1;
    }
}
