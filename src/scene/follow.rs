//! Following a branch of physical states in u to where it ends (a fold) or to a target u:
//! warm steps that grow while they succeed and halve where they leave the branch, so the
//! end is bracketed between the last physical state and the nearest u above it that has
//! none. Any [`Scene`]: the verdict comes from the roles of the active constraints.

use super::drive::{substeps, warm};
use super::{Checkpoint, Scene, Spec, State};
use crate::sqp::Settings;

/// Where a followed branch of open necks ended: between `last` (its last physical state)
/// and `above` (the nearest u found without one), on `points` points.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BranchEnd {
    /// u of the branch's last physical state.
    pub last: f64,
    /// The nearest u above it without one.
    pub above: f64,
    /// Points of the states.
    pub points: usize,
}

impl BranchEnd {
    /// One line: where the branch ends.
    pub fn describe(&self) -> String {
        format!(
            "the open-neck branch ends at u_fold ∈ [{}, {}] ({} points)",
            self.last, self.above, self.points
        )
    }
}

/// How a branch is followed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FollowSettings {
    /// The first step in u.
    pub first_step: f64,
    /// Largest step in u: steps grow up to it while they succeed.
    pub max_step: f64,
    /// The end is bracketed to this width in u.
    pub bracket: f64,
    /// Most SQP iterations of one step: a step along the branch converges in a few (4–8
    /// measured at ρ = 0.1; with 15 the fold's bracket there is that found with 50, with 10
    /// the fold is lost), one that needs many has left it.
    pub max_iterations: usize,
    /// A step whose wrapped fraction changes by more than this has jumped to another
    /// branch (None: not checked). A branch followed down from deep wrapping needs it: at
    /// its end the state unwraps onto the partially wrapped branch, a change no shorter
    /// step makes continuous.
    pub max_fraction_jump: Option<f64>,
}

/// Branch ends (and the transitions built on them) are bracketed to this width in u.
pub const BRACKET: f64 = 1e-3;
/// The end of wrapping is where the open-neck branch ends with its particle nearly wholly
/// wrapped (x = 0.993 at the fold at ρ = 0.1); a branch that ends less wrapped (the weakly
/// wrapped one near u = 2 at small ρ) jumps to deeper wrapping, not to envelopment.
pub const ENVELOPING_FRACTION: f64 = 0.9;

/// A step that succeeded is followed by one this many times longer (up to the largest).
pub const GROWTH: f64 = 1.5;
/// A jump of the neck radius by more than this factor in one step is a switch to another
/// branch, not a continuation of this one (the open branch's neck narrows smoothly).
pub const NECK_JUMP: f64 = 4.0;

impl Default for FollowSettings {
    /// Steps of 0.1 to 0.5 in u; the end to 1e-3.
    fn default() -> Self {
        Self {
            first_step: 0.1,
            max_step: 0.5,
            bracket: BRACKET,
            max_iterations: 15,
            max_fraction_jump: None,
        }
    }
}

impl FollowSettings {
    /// `settings` with at most this follow's iterations per solve.
    pub fn capped(&self, settings: &Settings) -> Settings {
        settings.capped(self.max_iterations)
    }
}

/// Where a followed branch got to.
pub struct Followed<S: Scene> {
    /// The last physical state past the start (None if no step succeeded).
    pub last: Option<State<S>>,
    /// The nearest u above `last` found without a physical state on the branch; None if the
    /// target was reached.
    pub end_above: Option<f64>,
    /// Every physical state's (u, wrapped fraction, neck radius) along the way, in order.
    pub trace: Vec<TracePoint>,
    /// The states of the trace, point by point, to continue from (a prober at one of its
    /// u starts here instead of from a cold solve).
    pub checkpoints: Vec<Checkpoint>,
    /// Solves taken.
    pub solves: usize,
}

/// One physical state along a followed branch.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct TracePoint {
    /// Adhesion strength.
    pub u: f64,
    /// Energy (κ).
    pub energy: f64,
    /// Wrapped fraction.
    pub wrapped_fraction: f64,
    /// Neck radius (R), where the state has a neck.
    pub neck_radius: Option<f64>,
    /// Whether a particle spacing is held on a bound (tube, chain).
    pub spacing_held: bool,
    /// Whether a neck rests on the membrane thickness.
    pub tight_neck: bool,
}

impl TracePoint {
    fn of<S: Scene>(st: &State<S>) -> Self {
        let o = S::observe(st);
        Self {
            u: st.model.spec.u,
            energy: st.solution.objective,
            wrapped_fraction: o.wrapped_fraction,
            neck_radius: o.neck_radius,
            spacing_held: st.spacing_holds().iter().any(Option::is_some),
            tight_neck: st.tight_neck(),
        }
    }
}

impl TracePoint {
    /// (E, x) along `trace` at u, linear between its points (None outside it).
    pub fn interpolate(trace: &[TracePoint], u: f64) -> Option<(f64, f64)> {
        let w = trace.windows(2).find(|w| w[0].u <= u && u <= w[1].u)?;
        let t = (u - w[0].u) / (w[1].u - w[0].u);
        let lerp = |a: f64, b: f64| a + t * (b - a);
        Some((
            lerp(w[0].energy, w[1].energy),
            lerp(w[0].wrapped_fraction, w[1].wrapped_fraction),
        ))
    }
}

/// Whether `next` continues the branch of `prev`: its neck did not jump, nor its wrapped
/// fraction by more than `max_jump` (if set).
fn continues(prev: &TracePoint, next: &TracePoint, max_jump: Option<f64>) -> bool {
    let dx = (next.wrapped_fraction - prev.wrapped_fraction).abs();
    let neck = match (prev.neck_radius, next.neck_radius) {
        (Some(a), Some(b)) => b < NECK_JUMP * a && a < NECK_JUMP * b,
        _ => true,
    };
    neck && max_jump.is_none_or(|m| dx <= m)
}

/// Follow the branch of `from` upwards in u to `target` (or downwards if below): the last
/// physical state, and where the branch ended if before `target`.
pub fn follow<S: Scene>(
    from: &State<S>,
    target: f64,
    settings: &Settings,
    how: &FollowSettings,
) -> Followed<S> {
    let dir = (target - from.model.spec.u).signum();
    let settings = &how.capped(settings);
    let mut step = how.first_step;
    let mut here = TracePoint::of(from);
    let (mut last, mut trace, mut solves) = (None::<State<S>>, vec![here], 0);
    let mut checkpoints = vec![from.checkpoint()];
    let (mut end_above, mut confirmed) = (None, false);
    while (target - here.u) * dir > 0.0 {
        // Within a bracket of an end found by a long step, the end itself is tried once
        // more from here: a long step can fail where a short one does not.
        let near = end_above.filter(|e: &f64| (e - here.u).abs() <= how.bracket);
        if near.is_some() && confirmed {
            break;
        }
        let u = match (near, (target - here.u).abs() <= step) {
            (Some(e), _) => e,
            (None, true) => target,
            (None, false) => here.u + dir * step,
        };
        let prev = last.as_ref().unwrap_or(from);
        let spec: Spec<S::Options> = prev.model.spec.at(prev.model.spec.rho, u);
        solves += 1;
        // (A step that fails in its charts may succeed in those its shape needs.) Each
        // candidate is observed once.
        let on_branch = |s: State<S>| {
            let p = TracePoint::of(&s);
            (s.is_physical() && continues(&here, &p, how.max_fraction_jump)).then_some((p, s))
        };
        let next = step_to(&spec, settings, prev, how, on_branch);
        match next {
            Some((p, s)) => {
                here = p;
                trace.push(here);
                checkpoints.push(s.checkpoint());
                last = Some(s);
                end_above = end_above.filter(|&e: &f64| (e - u) * dir > 0.0);
                step = (step * GROWTH).min(how.max_step);
                if let Some(e) = end_above {
                    step = step.min(0.5 * (e - u).abs());
                }
            }
            None => {
                // A short step's failure is the end; a long one's is tried again.
                confirmed = (u - here.u).abs() <= how.bracket;
                end_above = Some(u);
                step = 0.5 * (u - here.u).abs();
            }
        }
    }
    Followed {
        last,
        end_above,
        trace,
        checkpoints,
        solves,
    }
}

/// The state of `spec` continued from `prev` as a step of a follow is: warm, on a grid
/// refitted to `prev`'s shape, in sub-steps near an end, or in the scene's other charts;
/// the first candidate `accept` takes (it says what of it is kept).
pub fn step_to<S: Scene, T>(
    spec: &Spec<S::Options>,
    settings: &Settings,
    prev: &State<S>,
    how: &FollowSettings,
    accept: impl Fn(State<S>) -> Option<T>,
) -> Option<T> {
    warm(spec, settings, prev)
        .ok()
        .map(|s| S::choose_charts(spec, settings, s))
        .and_then(&accept)
        .or_else(|| refitted(spec, settings, prev).and_then(&accept))
        .or_else(|| near_end(spec, settings, prev, how).and_then(&accept))
        .or_else(|| other_charts(spec, settings, prev).and_then(&accept))
}

/// A step from the neighbour's shape on a grid fitted to it (a warm step keeps the
/// neighbour's grid, which a moving neck can outgrow).
fn refitted<S: Scene>(
    spec: &Spec<S::Options>,
    settings: &Settings,
    prev: &State<S>,
) -> Option<State<S>> {
    let start = S::start_like(spec, prev).ok()?;
    let st = super::drive::solve(settings, start).ok()?;
    Some(S::choose_charts(spec, settings, st))
}

/// A step from the neighbour's shape in the scene's other charts (a z(r) cap that turns
/// vertical continues in the wrapped layout).
pub(super) fn other_charts<S: Scene>(
    spec: &Spec<S::Options>,
    settings: &Settings,
    prev: &State<S>,
) -> Option<State<S>> {
    let start = S::start_in_other_charts(spec, prev)?.ok()?;
    super::drive::solve(settings, start).ok()
}

/// Close to a fold Newton's basin shrinks: a failed step no longer than
/// [`SUBSTEP_SPAN`] brackets is retried in sub-steps of a quarter bracket each (at most
/// four), so that the end found does not depend on the step that found it.
pub const SUBSTEP_SPAN: f64 = 1.0;

/// The state of `spec` reached from `prev` in sub-steps of a quarter bracket, where the
/// step is short enough ([`SUBSTEP_SPAN`]).
fn near_end<S: Scene>(
    spec: &Spec<S::Options>,
    settings: &Settings,
    prev: &State<S>,
    how: &FollowSettings,
) -> Option<State<S>> {
    let span = (spec.u - prev.model.spec.u).abs();
    let n = (span / (0.25 * how.bracket)).ceil() as usize;
    (span <= SUBSTEP_SPAN * how.bracket && n > 1).then(|| substeps(spec, settings, prev, n))?
}

impl<S: Scene> Followed<S> {
    /// Whether the branch ended (before its target) in envelopment: its last state nearly
    /// wholly wrapped ([`ENVELOPING_FRACTION`]).
    pub fn ends_wrapping(&self) -> bool {
        self.end_above.is_some()
            && self
                .trace
                .last()
                .is_some_and(|p| p.wrapped_fraction >= ENVELOPING_FRACTION)
    }

    /// Where the branch ended, if before the target: between the last physical u and the
    /// nearest u above it without one, on the branch's grid.
    pub fn end(&self, points: usize) -> Option<BranchEnd> {
        let last = self.trace.last()?.u;
        self.end_above.map(|above| BranchEnd {
            last,
            above,
            points,
        })
    }
}
