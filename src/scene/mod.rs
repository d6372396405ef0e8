//! Scenes: the arrangements that are minimised. A scene knows its charts, the particles in
//! range and its symmetry; it builds an [`Nlp`] from the physics and reads the solver's
//! answer back as a profile.
//!
//! Every scene implements [`Scene`]: build the problem from a [`Spec`] on a grid, the
//! candidate cold starts, a continuation step from a neighbouring state, and what a state
//! shows. The algorithms that combine these — cold solves with nested iteration and a
//! continuation fallback, warm steps, sub-steps, the choice between two states — are written
//! once, in [`drive`], for every scene. Constraint groups and bounds carry a [`Role`], and
//! whether a state is physical is decided from the roles of its active constraints.
//!
//! Adding a scene: a file with a marker type implementing [`Scene`], a variant of
//! [`crate::config::SceneKind`], and its arm in [`with_scene!`](crate::with_scene).

pub mod branches;
pub mod chain;
pub mod curve;
pub mod drive;
#[cfg(test)]
mod evaluation_tests;
pub mod follow;
mod memo;
mod node_derivatives;
pub mod observe;
pub mod profile;
pub mod reach;
pub mod roles;
pub mod shape;
pub mod single;
pub mod spacing;
pub mod transitions;
pub mod tube;

pub use drive::{better, cold, from_neighbour, warm};
pub use memo::forget as forget_solves;

/// Whether an option is zero (an option that is zero by default is left out of a state's
/// identity, so that adding it keeps every earlier state's).
pub(crate) fn is_zero(v: &f64) -> bool {
    *v == 0.0
}
pub use branches::BranchKind;
pub use follow::BranchEnd;
pub use roles::{Problem, Role, Roles};

use crate::config::Config;
use crate::nlp::Nlp;
use crate::physics::Particle;
use crate::scene::observe::Observed;
use crate::sqp::{ConstraintRef, Settings, Solution, SolveError};
use curve::{NodeEnergy, Piece};
use serde::Serialize;
use serde::de::DeserializeOwned;
use shape::Shape;
use std::fmt::Debug;

/// What defines one state: the point in parameter space, the resolution, and the scene's
/// options.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Spec<O> {
    /// ρ = ρ_Morse/R.
    pub rho: f64,
    /// u = UR²/κ.
    pub u: f64,
    /// Number of profile points.
    pub points: usize,
    /// What the scene has besides (ρ, u, points).
    pub options: O,
}

impl<O: Clone> Spec<O> {
    /// A spec with these options.
    pub fn with_options(rho: f64, u: f64, points: usize, options: O) -> Self {
        Self {
            rho,
            u,
            points,
            options,
        }
    }

    /// The same spec at another (ρ, u).
    pub fn at(&self, rho: f64, u: f64) -> Self {
        Self {
            rho,
            u,
            ..self.clone()
        }
    }

    /// Whether `next` is this spec at another u only (a step a branch in u can take).
    pub fn steps_in_u_to(&self, next: &Self) -> bool
    where
        O: PartialEq,
    {
        self.rho == next.rho && self.u != next.u && self.at(next.rho, next.u) == *next
    }

    /// The same spec on another number of points.
    pub fn with_points(&self, points: usize) -> Self {
        Self {
            points,
            ..self.clone()
        }
    }
}

/// How a sweep in u continues its states.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sweep {
    /// Upwards in the order given, each state from the last converged one.
    OneWay,
    /// Upwards and downwards, keeping at each u the better state (for scenes with two
    /// branches that a one-way sweep can miss).
    BothWays,
}

/// Where a cold solve that found no physical state continues from, and in what steps of u;
/// above `follow_above` a cold solve continues from there first (its analytic start is far
/// from the states there, and the open branch may have ended).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fallback {
    /// Where the continuation starts.
    pub u: f64,
    /// Its step in u.
    pub step: f64,
    /// Above this u, continue first.
    pub follow_above: f64,
}

/// When a grid is re-fitted to a solution.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fit {
    /// Where the fitted grid moved enough to matter during a solve ([`profile::REFIT_SPLIT`]).
    Moved,
    /// Wherever the fitted grid differs at all: a point's answer settled on the grid its
    /// own state fits, whatever grid its path came on.
    Exact,
}

/// A start: a built problem and a vector to start its solve from.
pub struct Start<S: Scene> {
    /// What the start is, for the state's path.
    pub label: String,
    /// The model the start belongs to.
    pub model: Model<S>,
    /// The starting point.
    pub x0: Vec<f64>,
    /// Multiplier estimates (warm starts).
    pub multipliers: Option<Vec<f64>>,
}

/// Why a scene could not produce a state.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SceneError {
    /// A start shape does not fit the charts (e.g. it never turns steep enough for chart 1).
    #[error("{0}")]
    Shape(String),
    /// The solver refused the problem (a bug in the scene: it built an inconsistent one).
    #[error("the scene built an invalid problem: {0}")]
    Solve(#[from] SolveError),
}

/// A scene: one arrangement of particles and membrane, and how to solve it.
///
/// A scene builds its problem ([`Scene::build`]) and analytic starts; the drivers
/// ([`cold`], [`warm`], [`from_neighbour`]) solve it, and [`Scene::observe`] turns a
/// solution into observables.
///
/// ```
/// use tubewrap::scene::single::{Single, SingleSpec};
/// use tubewrap::scene::{Scene, cold};
/// use tubewrap::sqp::Settings;
///
/// // One particle at ρ = 0.1, u = 3 on 1000 points, solved from the scene's own starts.
/// let spec = SingleSpec::new(0.1, 3.0, 1000);
/// let state = cold::<Single>(&spec, &Settings::default()).expect("a start that fits");
/// assert!(state.converged());
/// let observed = Single::observe(&state);
/// // The converged minimum is E_1p = −15.764 (model.md); the error bar at 1000 points is
/// // 2.2e-4 (`tubewrap solve --scene single --rho 0.1 --u 3 --error-estimate`), so 1e-3.
/// let energy = observed.bending + observed.adhesion;
/// assert!((energy + 15.764).abs() < 1e-3, "E = {energy}");
/// ```
pub trait Scene: Sized + Send + Sync + 'static {
    /// The name of the scene in configs and outputs.
    const NAME: &'static str;
    /// Where a cold solve that found no physical state continues from.
    const FALLBACK: Fallback;
    /// What a config sets besides (ρ, u, points).
    type Options: Clone + Debug + PartialEq + Send + Sync;
    /// The discretisation a problem is built on (stored in checkpoints).
    type Grid: Clone + Debug + PartialEq + Serialize + DeserializeOwned + Send + Sync;

    /// The options a config describes.
    fn options(cfg: &Config) -> Self::Options;
    /// How a sweep in u continues its states.
    fn sweep(options: &Self::Options) -> Sweep;
    /// Fewest points the scene accepts.
    fn min_points(options: &Self::Options) -> usize;
    /// The particles whose energy a state's energy is (a tube's period holds one).
    fn particles(_options: &Self::Options) -> usize {
        1
    }
    /// The membrane tension σ̃ of the scene's states.
    fn sigma(options: &Self::Options) -> f64;
    /// The spontaneous curvature m̃ of the scene's states.
    fn spontaneous_curvature(options: &Self::Options) -> f64;
    /// The membrane's tension and spontaneous curvature together.
    fn bilayer(options: &Self::Options) -> crate::physics::Bilayer {
        crate::physics::Bilayer {
            sigma: Self::sigma(options),
            m: Self::spontaneous_curvature(options),
        }
    }
    /// The particles' shape.
    fn particle(options: &Self::Options) -> Particle;
    /// The bilayer thickness t, the floor of every neck.
    fn membrane_thickness(options: &Self::Options) -> f64;
    /// The pair repulsion between the particles (None: none, or a single particle).
    fn repulsion(_options: &Self::Options) -> Option<crate::physics::Repulsion> {
        None
    }
    /// Whether the particles, each enclosed in a shell reaching `shell` from its centre
    /// along the axis, fit the scene (the enveloped state exists).
    fn fits_shells(_options: &Self::Options, _shell: f64) -> bool {
        true
    }
    /// The enveloped state's spacing where the scene pins it (None where L is free: the
    /// enveloped particles then part, and nothing depends on L).
    fn pinned_envelope(_options: &Self::Options) -> Option<PinnedEnvelope> {
        None
    }
    /// The problem of `spec` on `grid`.
    fn build(spec: &Spec<Self::Options>, grid: &Self::Grid) -> Model<Self>;
    /// The problem on a grid fitted to `solution`, the solution interpolated onto it, and a
    /// line saying how the grid changed; None if the grid should stay (by `fit`'s rule).
    fn refit(_model: &Model<Self>, _solution: &Solution, _fit: Fit) -> Option<Start<Self>> {
        None
    }
    /// A coarser spec to solve first (nested iteration), if the scene uses one.
    fn coarse(_spec: &Spec<Self::Options>) -> Option<Spec<Self::Options>> {
        None
    }
    /// The coarser spec a point's branch search solves its starts on first (None: on the
    /// point's own grid); the cold solve's by default.
    fn coarse_for_branches(spec: &Spec<Self::Options>) -> Option<Spec<Self::Options>> {
        Self::coarse(spec)
    }
    /// The analytic starts a cold solve tries (the better state wins).
    fn cold_starts(spec: &Spec<Self::Options>) -> Vec<Result<Start<Self>, SceneError>>;
    /// The starts of every branch the scene can have at `spec`, each solved on its own when
    /// all branches of a point are searched ([`branches::search`]); the cold starts unless
    /// the scene has more branches than they reach.
    fn branch_starts(spec: &Spec<Self::Options>) -> Vec<Result<Start<Self>, SceneError>> {
        Self::cold_starts(spec)
    }
    /// The branch of a physical state showing `observed`: by its wrapping unless the scene
    /// tells its branches otherwise.
    fn branch(state: &State<Self>, observed: &Observed) -> BranchKind {
        BranchKind::of_wrapping(observed.wrapped_fraction, state.tight_neck())
    }
    /// Whether a state of `prev` can warm-start `next` on its own grid.
    fn same_grid(prev: &Spec<Self::Options>, next: &Spec<Self::Options>) -> bool;
    /// A start for `spec` shaped like the state `prev` (on a grid fitted to it).
    fn start_like(
        spec: &Spec<Self::Options>,
        prev: &State<Self>,
    ) -> Result<Start<Self>, SceneError>;
    /// A start for `spec` shaped like `prev` but in the other charts the scene has (None if
    /// it has one layout): a branch that outgrows its charts continues in the others.
    fn start_in_other_charts(
        _spec: &Spec<Self::Options>,
        _prev: &State<Self>,
    ) -> Option<Result<Start<Self>, SceneError>> {
        None
    }
    /// One continuation step from a neighbouring state (no cold fallback).
    fn step(
        spec: &Spec<Self::Options>,
        settings: &Settings,
        prev: &State<Self>,
    ) -> Result<State<Self>, SceneError> {
        warm(spec, settings, prev)
    }
    /// A solved state, possibly re-solved in other charts (the better of the two).
    fn choose_charts(
        _spec: &Spec<Self::Options>,
        _settings: &Settings,
        state: State<Self>,
    ) -> State<Self> {
        state
    }
    /// What a state shows.
    fn observe(state: &State<Self>) -> Observed;
}

/// A spacing of a scene's particles held by a variable: L = factor · x\[var\].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpacingVar {
    /// The variable.
    pub var: usize,
    /// Spacing = factor × variable.
    pub factor: f64,
}

/// A built problem: the NLP with the roles of its constraints, and the profile's pieces and
/// energy to read solutions back.
pub struct Model<S: Scene> {
    /// What was asked for.
    pub spec: Spec<S::Options>,
    /// The grid the problem is built on.
    pub grid: S::Grid,
    /// The discretised problem.
    pub nlp: Nlp,
    /// What each constraint group means to the scene.
    pub roles: Roles,
    /// The chart pieces of the profile.
    pub pieces: Vec<Piece>,
    /// The node energy (for observables).
    pub energy: NodeEnergy,
    /// The particle spacings, in order along the axis.
    pub spacings: Vec<SpacingVar>,
}

impl<S: Scene> Model<S> {
    /// The model of `spec` on `grid`: the problem as built, and the profile it describes.
    pub fn new(
        spec: &Spec<S::Options>,
        grid: &S::Grid,
        problem: Problem,
        pieces: Vec<Piece>,
        energy: NodeEnergy,
        spacings: Vec<SpacingVar>,
    ) -> Self {
        Self {
            spec: spec.clone(),
            grid: grid.clone(),
            nlp: problem.nlp,
            roles: problem.roles,
            pieces,
            energy,
            spacings,
        }
    }

    /// The particle spacings L_k at the variables `x`.
    pub fn spacing_values(&self, x: &[f64]) -> Vec<f64> {
        self.spacings.iter().map(|s| s.factor * x[s.var]).collect()
    }
}

/// A solved (or failed) state and how it was reached.
pub struct State<S: Scene> {
    /// The problem solved.
    pub model: Model<S>,
    /// The solver's answer.
    pub solution: Solution,
    /// The steps taken: starts, grid refits, chart switches, continuations.
    pub path: Vec<String>,
    /// Where the branch of open necks ended below this state's u, if a continuation found
    /// that it does (the state itself is then not on it).
    pub branch_end: Option<BranchEnd>,
}

/// A held spacing: dE/dL, and whether the hard core holds it (the particles touch, and
/// dE/dL is their contact force) rather than a pin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Held {
    /// dE/dL, the bound's multiplier (κ/R).
    pub de_dl: f64,
    /// Whether it is held at contact (L = 2a) rather than at a pinned value.
    pub at_contact: bool,
}

impl Held {
    /// dE/dL where the hard core holds the spacing (the force between touching particles).
    pub fn contact_force(self) -> Option<f64> {
        self.at_contact.then_some(self.de_dl)
    }
}

/// The enveloped state at a pinned spacing: the shells sit at L, joined by necks of
/// vanishing radius that cost nothing, so only the particles' repulsion depends on L.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PinnedEnvelope {
    /// The pinned spacing (R).
    pub spacing: f64,
    /// The repulsion between the particles at L (0 without one), in the scene's energy.
    pub repulsion: f64,
    /// dE/dL: the repulsion's derivative (0 without one).
    pub de_dl: f64,
}

/// Whether a state answers the question.
#[derive(Clone, Debug, PartialEq)]
pub enum Verdict {
    /// Converged, on no wrapping limit.
    Physical,
    /// Converged, but held by limits that keep the model on its physical branch (named).
    OnLimits(Vec<String>),
    /// The solver did not converge.
    Unconverged,
}

impl Verdict {
    /// How well a state answers: 0 physical, 1 on limits, 2 unconverged (lower is better).
    pub fn rank(&self) -> u8 {
        match self {
            Verdict::Physical => 0,
            Verdict::OnLimits(_) => 1,
            Verdict::Unconverged => 2,
        }
    }
}

/// What a continuation needs to resume from a state: its grid and solution.
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct Checkpoint {
    /// The scene's grid, as it serialises.
    pub grid: serde_json::Value,
    /// The solution vector.
    pub x: Vec<f64>,
    /// The multipliers.
    pub multipliers: Vec<f64>,
}

impl<S: Scene> State<S> {
    /// Whether the solver converged to a physical state.
    pub fn converged(&self) -> bool {
        self.solution.converged()
    }

    /// Names of the active constraints whose role is a wrapping limit.
    pub fn wrapping_limits(&self) -> Vec<String> {
        self.solution
            .active
            .iter()
            .filter(|a| self.model.roles.of(a).is_some_and(Role::is_wrapping_limit))
            .map(|a| a.name.clone())
            .collect()
    }

    /// What the state is: converged, or why not.
    pub fn verdict(&self) -> Verdict {
        if !self.converged() {
            return Verdict::Unconverged;
        }
        match self.wrapping_limits() {
            l if l.is_empty() => Verdict::Physical,
            l => Verdict::OnLimits(l),
        }
    }

    /// Converged and on no wrapping limit.
    pub fn is_physical(&self) -> bool {
        self.verdict() == Verdict::Physical
    }

    /// A copy of this state, its problem rebuilt from its spec and grid.
    pub fn clone_of(&self) -> Self {
        Self {
            model: S::build(&self.model.spec, &self.model.grid),
            solution: self.solution.clone(),
            path: self.path.clone(),
            branch_end: self.branch_end,
        }
    }

    /// Whether a neck rests on the membrane thickness (a tight neck).
    pub fn tight_neck(&self) -> bool {
        let floor =
            |a: &&crate::sqp::ActiveConstraint| self.model.roles.of(a) == Some(Role::NeckFloor);
        self.solution.active.iter().any(|a| floor(&a))
    }

    /// The profile as a polyline from its start outwards.
    pub fn shape(&self) -> Shape {
        Shape::of_pieces(&self.model.pieces, &self.solution.x)
    }

    /// The particle spacings L_k.
    pub fn spacings(&self) -> Vec<f64> {
        self.model.spacing_values(&self.solution.x)
    }

    /// How each spacing L_k is held: dE/dL_k where it is (pinned, or on an active bound),
    /// and whether by the hard core; None where L_k is free.
    pub fn spacing_holds(&self) -> Vec<Option<Held>> {
        self.model
            .spacings
            .iter()
            .map(|s| {
                let at = ConstraintRef::Bound { var: s.var };
                let held = self.solution.active.iter().find(|a| a.at == at)?;
                Some(Held {
                    de_dl: self.solution.bound_multipliers[s.var] / s.factor,
                    at_contact: self.model.roles.of(held) == Some(Role::HardSphere),
                })
            })
            .collect()
    }

    /// What a continuation needs to resume from this state.
    pub fn checkpoint(&self) -> Checkpoint {
        Checkpoint {
            grid: serde_json::to_value(&self.model.grid).unwrap_or(serde_json::Value::Null),
            x: self.solution.x.clone(),
            multipliers: self.solution.multipliers.clone(),
        }
    }

    /// A state rebuilt from a checkpoint of a state of `spec` (to continue a sweep from it);
    /// None if the checkpoint does not fit the problem.
    pub fn restore(spec: &Spec<S::Options>, c: &Checkpoint) -> Option<Self> {
        let grid: S::Grid = serde_json::from_value(c.grid.clone()).ok()?;
        let model = S::build(spec, &grid);
        if c.x.len() != model.nlp.num_vars() || c.multipliers.len() != model.nlp.num_constraints() {
            return None;
        }
        Some(Self {
            model,
            solution: Solution::restored(c.x.clone(), c.multipliers.clone()),
            path: vec!["restored from a checkpoint".into()],
            branch_end: None,
        })
    }
}

/// Run `$body` with the type alias `$S` bound to the scene a [`crate::config::SceneKind`]
/// names: the one place a new scene's kind is connected to its type.
#[macro_export]
macro_rules! with_scene {
    ($kind:expr, $S:ident => $body:expr) => {
        match $kind {
            $crate::config::SceneKind::Single => {
                type $S = $crate::scene::single::Single;
                $body
            }
            $crate::config::SceneKind::Tube => {
                type $S = $crate::scene::tube::Tube;
                $body
            }
            $crate::config::SceneKind::Chain => {
                type $S = $crate::scene::chain::Chain;
                $body
            }
        }
    };
}
