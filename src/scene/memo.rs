//! The last few solves of this thread, by everything a solve depends on: a point's search
//! meets the same start more than once (the cold solve after the branch starts repeats the
//! starts it shares with them; a refinement that does not converge is tried again from the
//! same coarse state), and on a state pressing on the wrapping limits each such solve took
//! up to a second (ρ = 0.1, m̃ = 0.5, u = 3, 600 points: two of sixteen solves, 1.9 of
//! 4.7 s). A solve is a function of its settings, its start's label, spec, grid, starting
//! point and multipliers, all compared in full (no hash), so a recalled state is the one
//! the solve would return, to the bit.

use super::{Model, Scene, Spec, Start, State};
use crate::sqp::{Settings, Solution};
use std::any::Any;
use std::cell::RefCell;

/// How many solves a thread remembers: a point's search holds a few dozen; the repeats
/// come within a few solves of each other (measured: at most six apart).
const REMEMBERED: usize = 8;

/// What a solve depends on.
pub struct Key<S: Scene> {
    settings: Settings,
    label: String,
    spec: Spec<S::Options>,
    grid: S::Grid,
    x0: Vec<f64>,
    multipliers: Option<Vec<f64>>,
}

impl<S: Scene> Key<S> {
    /// The key of solving `start` under `settings`.
    pub fn of(settings: &Settings, start: &Start<S>) -> Self {
        Self {
            settings: settings.clone(),
            label: start.label.clone(),
            spec: start.model.spec.clone(),
            grid: start.model.grid.clone(),
            x0: start.x0.clone(),
            multipliers: start.multipliers.clone(),
        }
    }

    /// Equal in every input, floats compared by their bits (so −0 ≠ 0 and NaN = NaN: the
    /// solve sees bits).
    fn same(&self, other: &Self) -> bool {
        let multipliers = || match (&self.multipliers, &other.multipliers) {
            (Some(a), Some(b)) => same_bits(a, b),
            (a, b) => a.is_none() && b.is_none(),
        };
        self.settings == other.settings
            && self.label == other.label
            && self.spec == other.spec
            && self.grid == other.grid
            && same_bits(&self.x0, &other.x0)
            && multipliers()
    }
}

/// Whether two vectors hold the same bits (every recall compares a start of ~1000 values
/// against each remembered one: no copies).
fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

/// A solve's outcome, enough to rebuild its state: the model it ended on (rebuilt by
/// [`Scene::build`] from its spec and grid), the solution and the path.
struct Outcome<S: Scene> {
    key: Key<S>,
    spec: Spec<S::Options>,
    grid: S::Grid,
    solution: Solution,
    path: Vec<String>,
}

thread_local! {
    /// The last [`REMEMBERED`] solves of this thread, newest last, of any scene.
    static SOLVES: RefCell<Vec<Box<dyn Any>>> = const { RefCell::new(Vec::new()) };
}

/// The state the solve of `key` returned, if this thread remembers it.
pub fn recall<S: Scene>(key: &Key<S>) -> Option<State<S>> {
    SOLVES.with(|solves| {
        let solves = solves.borrow();
        let o = solves
            .iter()
            .filter_map(|b| b.downcast_ref::<Outcome<S>>())
            .find(|o| o.key.same(key))?;
        let model: Model<S> = S::build(&o.spec, &o.grid);
        Some(State {
            model,
            solution: o.solution.clone(),
            path: o.path.clone(),
            branch_end: None,
        })
    })
}

/// Remember that solving `key` gave `st`.
pub fn keep<S: Scene>(key: Key<S>, st: &State<S>) {
    let o = Outcome {
        key,
        spec: st.model.spec.clone(),
        grid: st.model.grid.clone(),
        solution: st.solution.clone(),
        path: st.path.clone(),
    };
    SOLVES.with(|solves| {
        let mut solves = solves.borrow_mut();
        if solves.len() == REMEMBERED {
            solves.remove(0);
        }
        solves.push(Box::new(o));
    });
}

/// Forget every solve this thread remembers: a benchmark that repeats one solve measures
/// the solve, not the recall.
pub fn forget() {
    SOLVES.with(|solves| solves.borrow_mut().clear());
}
