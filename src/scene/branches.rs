//! The branches of one point: every local minimum the scene's branch starts reach there,
//! each start solved on its own (not only the best of them), so that the answer is the
//! lowest physical state and the others are known as metastable (model.md, "Branches and
//! the equilibrium"). Any [`Scene`]; the physical verdict comes from the roles of the active
//! constraints, the branch from what the state shows.

use super::drive::{COARSE_BRACKET, better, cold, follow_to, prefers, settle, solve, warm};
use super::{Scene, SceneError, Spec, State};
use crate::scene::observe::Observed;
use crate::sqp::Settings;
use serde::{Deserialize, Serialize};

/// The family of states a state belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BranchKind {
    /// Barely bound (for a spheroid: at its tip), x < [`WEAK_FRACTION`].
    Weak,
    /// Partially wrapped, an open neck or none.
    Partial,
    /// Deeply wrapped (x ≥ [`DEEP_FRACTION`]) with an open neck.
    Deep,
    /// A neck rests on the membrane thickness (a constraint-active optimum).
    TightNeck,
    /// Tube: the particles at or near contact (model.md, "Two tube branches").
    Shallow,
    /// Every particle enclosed by a closed shell (closed form).
    Enveloped,
}

impl BranchKind {
    /// Its name in tables and views.
    pub fn name(self) -> &'static str {
        match self {
            BranchKind::Weak => "weak",
            BranchKind::Partial => "partial",
            BranchKind::Deep => "deep",
            BranchKind::TightNeck => "tight_neck",
            BranchKind::Shallow => "shallow",
            BranchKind::Enveloped => "enveloped",
        }
    }

    /// The branch of a profile state by its wrapped fraction `x` and its neck.
    pub fn of_wrapping(x: f64, tight_neck: bool) -> Self {
        match (tight_neck, x) {
            (true, _) => BranchKind::TightNeck,
            (false, x) if x < WEAK_FRACTION => BranchKind::Weak,
            (false, x) if x < DEEP_FRACTION => BranchKind::Partial,
            _ => BranchKind::Deep,
        }
    }
}

impl std::fmt::Display for BranchKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Below this wrapped fraction a state is barely bound: the tip-bound spheroids measured
/// have x = 0.003 (ρ = 0.01) to 0.04 (ρ = 0.1) at u = 1.5 … 1.75, the partially wrapped
/// states x ≥ 0.25.
pub const WEAK_FRACTION: f64 = 0.1;
/// From this wrapped fraction on a state is deeply wrapped: the partially wrapped branch
/// under tension reaches x = 0.65 (ρ = 0.05, σ̃ = 0.5, u = 3.1), the deep ones measured
/// start at x = 0.86 (ρ = 0.1, u = 3) and 0.88 (the spheroid at ρ = 0.01, u = 1.5).
pub const DEEP_FRACTION: f64 = 0.8;

/// Two states of one point are one when their wrapped fractions differ by less than this…
/// (one state solved on 250 points from different starts differs by 1e-3 in x; distinct
/// branches measured differ by 0.3 and more).
pub const SAME_FRACTION: f64 = 0.02;
/// …their energies by less than this times 1 + |E| (one state from different starts on
/// 250 points: 3e-3 at E = −6.66; distinct branches: 0.4 at E = −8.5 and more)…
pub const SAME_ENERGY: f64 = 0.01;
/// …and their particle spacings by less than this (in R; the tube's branches differ by
/// 0.3 R and more).
pub const SAME_SPACING: f64 = 0.02;

/// Most SQP iterations of a branch start's solve and of its refinement: the physical states
/// measured take at most 27 from their analytic starts on 250 points and 10 from the coarse
/// state on 1000; a start that needs many more is running into a collapsing neck (200 and
/// more, 3–5 s each at 1000 points, at ρ = 0.05, σ̃ = 0.5, u = 8), and the scene's cold
/// solve follows the branches where no start reached one.
pub const START_ITERATIONS: usize = 40;

/// What tells two states of one point apart.
#[derive(Clone, Debug, PartialEq)]
pub struct Mark {
    /// Its energy (κ).
    pub energy: f64,
    /// Its wrapped fraction.
    pub wrapped_fraction: f64,
    /// Its spacings (R), empty for a single particle.
    pub spacings: Vec<f64>,
}

impl Mark {
    /// The mark of a state from its observables.
    pub fn of<S: Scene>(st: &State<S>, o: &Observed) -> Self {
        Self {
            energy: st.solution.objective,
            wrapped_fraction: o.wrapped_fraction,
            spacings: st.spacings(),
        }
    }

    /// Whether `self` and `other` are one state (within the tolerances above).
    pub fn same(&self, other: &Mark) -> bool {
        let de = (self.energy - other.energy).abs();
        let dx = (self.wrapped_fraction - other.wrapped_fraction).abs();
        let mut dl = self.spacings.iter().zip(&other.spacings);
        de <= SAME_ENERGY * (1.0 + self.energy.abs().min(other.energy.abs()))
            && dx < SAME_FRACTION
            && dl.all(|(a, b)| (a - b).abs() < SAME_SPACING)
    }
}

/// The states found at one point: the distinct physical ones, the best of the others, and a
/// state whose branch ended below the point (a continuation's evidence of envelopment).
pub struct Found<S: Scene> {
    physical: Vec<(Mark, State<S>)>,
    other: Option<State<S>>,
    ended: Option<State<S>>,
    /// The u of the point (a state of another u is a branch's last state below it).
    u: f64,
}

impl<S: Scene> Found<S> {
    /// Nothing found yet at `u`.
    pub fn new(u: f64) -> Self {
        Self {
            physical: Vec::new(),
            other: None,
            ended: None,
            u,
        }
    }

    /// Take a state: a physical one joins the list unless it is one already there (the
    /// lower of the two is kept), any other is kept if it is the best of its kind.
    pub fn add(&mut self, st: State<S>) {
        self.take(st, false)
    }

    /// Take a state reached from elsewhere (a neighbour's continuation): it joins the list
    /// only as a state not already there, so that the point's own states stay its answer
    /// whatever path reached it too (a discrete state depends on its path by 1e-5 in E).
    pub fn add_reached(&mut self, st: State<S>) {
        self.take(st, true)
    }

    fn take(&mut self, st: State<S>, reached: bool) {
        if st.branch_end.is_some() && st.model.spec.u != self.u {
            self.ended = Some(st);
            return;
        }
        if !st.is_physical() {
            self.other = match self.other.take() {
                Some(b) if prefers(&b, &st) => Some(b),
                _ => Some(st),
            };
            return;
        }
        let mark = Mark::of(&st, &S::observe(&st));
        match self.physical.iter_mut().find(|(m, _)| m.same(&mark)) {
            Some((m, kept)) if !reached && mark.energy < m.energy => (*m, *kept) = (mark, st),
            Some(_) => {}
            None => self.physical.push((mark, st)),
        }
    }

    /// Whether a branch was followed to its end below the point.
    pub fn has_ended(&self) -> bool {
        self.ended.is_some()
    }

    /// Whether a physical state of the point itself was found.
    pub fn has_physical(&self) -> bool {
        !self.physical.is_empty()
    }

    /// The states, the answer first: the physical ones lowest first; with none, the branch
    /// that ended below the point, else the best of the others.
    pub fn into_states(self) -> Vec<State<S>> {
        let mut p = self.physical;
        p.sort_by(|a, b| a.0.energy.total_cmp(&b.0.energy));
        match p.is_empty() {
            false => p.into_iter().map(|(_, s)| s).collect(),
            true => self.ended.or(self.other).into_iter().collect(),
        }
    }
}

/// Every distinct state the scene's branch starts reach at `spec`, the answer first (see
/// [`Found::into_states`]). Each start is solved on its own, on the scene's coarse grid
/// for branches ([`Scene::coarse_for_branches`]) first where it has one, and each
/// distinct coarse state refined; past the scene's
/// `follow_above` (where the analytic starts are far from the states) every state they
/// reach there is followed up to the point; the scene's cold solve (with its continuation
/// from an easy state) is added where none of these nor `extra` reached a physical state or
/// a branch's end. `extra`: states of the point
/// reached otherwise (a sweep's continuation from a neighbour), taken where they are not
/// states the point's own search found.
pub fn search<S: Scene>(
    spec: &Spec<S::Options>,
    settings: &Settings,
    extra: Vec<State<S>>,
) -> Result<Vec<State<S>>, SceneError> {
    let mut found = Found::new(spec.u);
    let mut err = None;
    let capped = settings.capped(START_ITERATIONS);
    match S::coarse_for_branches(spec) {
        Some(c) => {
            for coarse in each_start::<S>(&c, &capped, &mut err) {
                match refined(spec, (settings, &capped), &coarse) {
                    Ok(fine) => found.add(fine),
                    Err(e) => err = Some(e),
                }
            }
        }
        None => each_start::<S>(spec, &capped, &mut err)
            .into_iter()
            .for_each(|s| found.add(s)),
    }
    if spec.u > S::FALLBACK.follow_above {
        followed_up::<S>(spec, settings, &capped)
            .into_iter()
            .for_each(|s| found.add(s));
    }
    // (A neighbour's physical state is a continuation already, as is a branch followed up
    // to its end: the scene's own cold solve, from its easy state, is needed only where
    // nothing else reached the point's branches.)
    let continued = extra.iter().any(State::is_physical) || found.has_ended();
    if !found.has_physical() && !continued {
        match cold(spec, settings) {
            Ok(st) => found.add(st),
            Err(e) => err = Some(e),
        }
    }
    extra.into_iter().for_each(|s| found.add_reached(s));
    // (Settling moves a state's E by up to 3e-5: the lowest is found again.)
    let mut states: Vec<State<S>> = found
        .into_states()
        .into_iter()
        .map(|s| settle(settings, s))
        .collect();
    if states.iter().all(State::is_physical) {
        states.sort_by(|a, b| a.solution.objective.total_cmp(&b.solution.objective));
    }
    match (states.is_empty(), err) {
        (true, Some(e)) => Err(e),
        (true, None) => Err(SceneError::Shape("the scene has no branch start".into())),
        _ => Ok(states),
    }
}

/// A state a start reached on the coarse grid, on `spec`'s grid: warm and capped as a start
/// is (in the other charts where its own cannot hold its shape on this grid), and where that
/// does not converge, as a continuation step is (uncapped, again from its shape on a fresh
/// grid, in sub-steps), so that a branch the coarse grid found is not lost to its
/// refinement (ρ = 0.03, u = 3, σ̃ = 1.1 on 3000 to 6000 points: the partially wrapped
/// state, 4.9 below the deep one, was, since its wrapped layout fits no grid of a profile
/// never steeper than 45°, and the deep one was the answer).
fn refined<S: Scene>(
    spec: &Spec<S::Options>,
    (settings, capped): (&Settings, &Settings),
    coarse: &State<S>,
) -> Result<State<S>, SceneError> {
    let warmed = match warm(spec, capped, coarse) {
        Ok(st) => st,
        Err(e) => super::follow::other_charts(spec, capped, coarse).ok_or(e)?,
    };
    let fine = S::choose_charts(spec, capped, warmed);
    if fine.converged() {
        return Ok(fine);
    }
    Ok(match S::step(spec, settings, coarse) {
        Ok(st) => better(fine, st),
        Err(_) => fine,
    })
}

/// Past the scene's `follow_above` the analytic starts are far from the states, and a
/// branch near its end is reached only along it: every distinct state the starts reach at
/// `follow_above` (on the coarse grid, refined there) followed up to `spec`'s u on its grid;
/// a branch that ends below u in envelopment gives its last state with the end (as the
/// cold solve's does). The end is bracketed only to [`COARSE_BRACKET`]: the point needs to
/// know which side of it it lies, not where it is.
fn followed_up<S: Scene>(
    spec: &Spec<S::Options>,
    settings: &Settings,
    capped: &Settings,
) -> Vec<State<S>> {
    let below = spec.at(spec.rho, S::FALLBACK.follow_above);
    let grid = S::coarse(&below).unwrap_or_else(|| below.clone());
    each_start::<S>(&grid, capped, &mut None)
        .into_iter()
        .filter_map(|c| match grid.points == below.points {
            true => Some(c),
            false => warm(&below, capped, &c).ok(),
        })
        .map(|st| S::choose_charts(&below, capped, st))
        .filter(State::is_physical)
        .filter_map(|st| follow_to(spec, settings, st, COARSE_BRACKET))
        .collect()
}

/// The distinct physical states the scene's branch starts reach at `spec`, each start
/// solved on its own (re-solved in the charts its shape needs); errors into `err`.
fn each_start<S: Scene>(
    spec: &Spec<S::Options>,
    settings: &Settings,
    err: &mut Option<SceneError>,
) -> Vec<State<S>> {
    let mut found = Found::new(spec.u);
    for start in S::branch_starts(spec) {
        match start.and_then(|s| solve(settings, s)) {
            Ok(st) => found.add(S::choose_charts(spec, settings, st)),
            Err(e) => *err = Some(e),
        }
    }
    let states = found.into_states();
    states.into_iter().filter(State::is_physical).collect()
}
