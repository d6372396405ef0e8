//! Where wrapping changes character as u grows, per ρ (model.md, "The end of wrapping"):
//! u_half (wrapped fraction 1/2), u_fold (the end of the open-neck branch) and, for a tube or
//! chain, the u where its spacing leaves contact and where ΔE = E/n − E_1p changes sign.
//! Each is bracketed: the branches are followed in u, and each crossing the steps pass is
//! bisected with warm solves to [`BRACKET`].

use super::drive::{cold, from_starts};
use super::follow::{
    BRACKET, ENVELOPING_FRACTION, FollowSettings, Followed, TracePoint, follow, step_to,
};
use super::single::{Single, SingleOptions};
use super::{Checkpoint, Scene, SceneError, Spec, State};
use crate::sqp::Settings;
use serde::Serialize;

/// Branches start here: weakly wrapped at every ρ of interest, an easy cold start.
pub const U_START: f64 = 0.5;
/// And are followed to here (past the open branch's end at every ρ ≥ 0.005).
pub const U_END: f64 = 12.0;
/// Steps of the follow: short enough that a crossing of x = 1/2 is seen where the
/// wrapping transition is sharp (at small ρ).
pub const MAX_STEP: f64 = 0.1;
/// The deeply wrapped branch beyond a jump is started this far above the partially
/// wrapped branch's end: past the end's bracket (only the deep state is left there) and
/// near it, so the deep branch is followed down from about where the jump lands.
pub const DEEP_START_MARGIN: f64 = 0.1;
/// Followed down, the deep branch has ended where a step changes the wrapped fraction by
/// more than this: the state has unwrapped onto the partially wrapped branch (a jump of
/// 0.4 … 0.9 in x where measured; along the branch a step changes x by < 0.05).
pub const UNWRAP_JUMP: f64 = 0.2;
/// Above the jump the deep branch is only drawn, not bisected: steps up to this long.
pub const DRAWN_STEP: f64 = 0.5;

/// The range of u the branches are followed over.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Span {
    pub start: f64,
    pub end: f64,
}

impl Default for Span {
    /// [`U_START`] to [`U_END`].
    fn default() -> Self {
        Self {
            start: U_START,
            end: U_END,
        }
    }
}

/// A value known to lie in [lo, hi].
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Bracket {
    pub lo: f64,
    pub hi: f64,
}

impl Bracket {
    pub fn mid(&self) -> f64 {
        0.5 * (self.lo + self.hi)
    }
    pub fn width(&self) -> f64 {
        self.hi - self.lo
    }
}

/// The transitions of one ρ.
#[derive(Clone, Debug, Serialize)]
pub struct Transitions {
    pub rho: f64,
    pub points: usize,
    /// The single particle's wrapped fraction reaches 1/2.
    pub u_half: Option<Bracket>,
    /// The single particle's neck comes to rest on the membrane thickness.
    pub u_tight: Option<Bracket>,
    /// The enveloped state becomes lower than the single particle's branch (where that
    /// happens before the branch ends, the change to envelopment is a jump here).
    pub u_enveloped: Option<Bracket>,
    /// The single particle's open-neck branch ends.
    pub u_fold: Option<Bracket>,
    /// The single particle's branch ends short of envelopment (x < 0.9 there): a spinodal
    /// from which the state jumps to deeper wrapping (under tension, the partially
    /// wrapped branch's end).
    pub u_jump: Option<Bracket>,
    /// Past a jump: the deeply wrapped branch, followed down from above `u_jump`, ends (the
    /// deep or enveloped branch's spinodal).
    pub u_unwrap: Option<Bracket>,
    /// Past a jump: the deeply wrapped branch falls below the partially wrapped one (the
    /// first-order transition between the two branches at this ρ).
    pub u_switch: Option<Bracket>,
    /// Tube or chain: its open-neck branch ends.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub u_fold_scene: Option<Bracket>,
    /// Tube or chain: the spacing leaves L = 2R.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub u_leaves_contact: Option<Bracket>,
    /// Tube or chain: ΔE = E/n − E_1p changes sign (from positive to negative).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub u_delta_e_zero: Option<Bracket>,
}

fn how() -> FollowSettings {
    FollowSettings {
        max_step: MAX_STEP,
        bracket: BRACKET,
        ..FollowSettings::default()
    }
}

/// A branch of scene `S` followed from a cold state at the span's start to its end.
pub fn branch<S: Scene>(
    spec: &Spec<S::Options>,
    settings: &Settings,
    span: Span,
) -> Result<(State<S>, Followed<S>), SceneError> {
    let start = cold::<S>(&spec.at(spec.rho, span.start), settings)?;
    let f = follow(&start, span.end, settings, &how());
    Ok((start, f))
}

/// The end of a followed branch as a bracket, if it ended in envelopment.
fn fold<S: Scene>(f: &Followed<S>) -> Option<Bracket> {
    end_if(f, true)
}

/// The end of a followed branch as a bracket, if it ended in envelopment (`wrapping`) or
/// short of it (not `wrapping`).
fn end_if<S: Scene>(f: &Followed<S>, wrapping: bool) -> Option<Bracket> {
    let e = f.end(0).filter(|_| f.ends_wrapping() == wrapping)?;
    Some(Bracket {
        lo: e.last,
        hi: e.above,
    })
}

/// Bisect a predicate that is false at `lo` and true at `hi` to [`BRACKET`]; `probe(u)`
/// says whether it holds at u (None: no state there, the bracket stays as found).
fn bisect(mut lo: f64, mut hi: f64, mut probe: impl FnMut(f64) -> Option<bool>) -> Bracket {
    while hi - lo > BRACKET {
        let mid = 0.5 * (lo + hi);
        match probe(mid) {
            Some(true) => hi = mid,
            Some(false) => lo = mid,
            None => break,
        }
    }
    Bracket { lo, hi }
}

/// The first pair of neighbouring trace points where `pred` turns true.
fn crossing(trace: &[TracePoint], pred: impl Fn(&TracePoint) -> bool) -> Option<(f64, f64)> {
    trace
        .windows(2)
        .find(|w| !pred(&w[0]) && pred(&w[1]))
        .map(|w| (w[0].u, w[1].u))
}

/// A probe that solves scene `S` at u warm from the nearest state solved so far (starting
/// with a cold one at `u0`) and reads `value` of it (None where no physical state is found).
fn prober<S: Scene, T>(
    spec: &Spec<S::Options>,
    settings: &Settings,
    u0: f64,
    value: impl Fn(&State<S>) -> T,
) -> Result<impl FnMut(f64) -> Option<T>, SceneError> {
    let cur = cold::<S>(&spec.at(spec.rho, u0), settings)?;
    Ok(prober_from(spec, settings, cur, value))
}

/// A probe as [`prober`] starting from the state of `branch` at its point `u0` (a cold one
/// if the branch has no state there).
fn prober_on<S: Scene, T>(
    spec: &Spec<S::Options>,
    settings: &Settings,
    branch: &Branch,
    u0: f64,
    value: impl Fn(&State<S>) -> T,
) -> Result<impl FnMut(f64) -> Option<T>, SceneError> {
    let here = spec.at(spec.rho, u0);
    let k = branch.trace.iter().position(|p| p.u == u0);
    let restored = k
        .and_then(|k| branch.checkpoints.get(k))
        .and_then(|c| State::<S>::restore(&here, c));
    let cur = match restored {
        Some(st) => st,
        None => cold::<S>(&here, settings)?,
    };
    Ok(prober_from(spec, settings, cur, value))
}

/// A probe as [`prober`] from the state `cur` (of the branch to be probed).
fn prober_from<S: Scene, T>(
    spec: &Spec<S::Options>,
    settings: &Settings,
    mut cur: State<S>,
    value: impl Fn(&State<S>) -> T,
) -> impl FnMut(f64) -> Option<T> {
    let settings = settings.clone();
    let spec = spec.clone();
    move |u: f64| {
        let s = spec.at(spec.rho, u);
        let physical = |st: State<S>| st.is_physical().then_some(st);
        let st = step_to(&s, &settings, &cur, &how(), physical)?;
        let v = value(&st);
        cur = st;
        Some(v)
    }
}

/// A followed branch's points in increasing u and its states there.
#[derive(Clone, Debug, Default)]
struct Branch {
    trace: Vec<TracePoint>,
    checkpoints: Vec<Checkpoint>,
}

impl Branch {
    fn of<S: Scene>(f: &Followed<S>) -> Self {
        Self {
            trace: f.trace.clone(),
            checkpoints: f.checkpoints.clone(),
        }
    }
}

/// The followed branches of a single particle: the one from weak wrapping and, past a
/// jump, the deeply wrapped one; each in increasing u.
#[derive(Clone, Debug, Default)]
pub struct Traces {
    pub partial: Vec<TracePoint>,
    pub deep: Vec<TracePoint>,
}

/// The transitions of the single particle `spec` (its u is ignored) over the default span.
pub fn single(
    spec: &Spec<SingleOptions>,
    settings: &Settings,
) -> Result<(Transitions, Traces), SceneError> {
    single_in(spec, settings, Span::default())
}

/// The transitions of the single particle `spec` with its branches followed over `span`.
pub fn single_in(
    spec: &Spec<SingleOptions>,
    settings: &Settings,
    span: Span,
) -> Result<(Transitions, Traces), SceneError> {
    let (_, f) = branch::<Single>(spec, settings, span)?;
    let partial = Branch::of(&f);
    let half = |st: &State<Single>| Single::observe(st).wrapped_fraction >= 0.5;
    let u_half = bracketed(
        spec,
        settings,
        &partial,
        |p| p.wrapped_fraction >= 0.5,
        half,
    )?;
    let u_tight = bracketed(
        spec,
        settings,
        &partial,
        |p| p.tight_neck,
        State::tight_neck,
    )?;
    let u_jump = end_if(&f, false);
    let deep = match u_jump {
        Some(jump) => deep_branch(spec, settings, jump, span)?,
        None => None,
    };
    let u_switch = match &deep {
        Some(d) => switch(spec, settings, &partial, d)?,
        None => None,
    };
    let t = Transitions {
        rho: spec.rho,
        points: spec.points,
        u_half,
        u_tight,
        u_enveloped: enveloped_below(spec, settings, &partial)?,
        u_fold: fold(&f),
        u_jump,
        u_unwrap: deep.as_ref().and_then(|d| d.end),
        u_switch,
        u_fold_scene: None,
        u_leaves_contact: None,
        u_delta_e_zero: None,
    };
    let deep = deep.map_or_else(Vec::new, |d| d.branch.trace);
    Ok((
        t,
        Traces {
            partial: partial.trace,
            deep,
        },
    ))
}

/// Where `on_trace` first turns true along `branch`, bisected with `on_state` (the same
/// predicate of a solved state).
fn bracketed(
    spec: &Spec<SingleOptions>,
    settings: &Settings,
    branch: &Branch,
    on_trace: impl Fn(&TracePoint) -> bool,
    on_state: impl Fn(&State<Single>) -> bool,
) -> Result<Option<Bracket>, SceneError> {
    let Some((lo, hi)) = crossing(&branch.trace, on_trace) else {
        return Ok(None);
    };
    let probe = prober_on::<Single, _>(spec, settings, branch, lo, on_state)?;
    Ok(Some(bisect(lo, hi, probe)))
}

/// The deeply wrapped branch beyond a jump (in increasing u) and where it ends followed
/// down.
struct Deep {
    branch: Branch,
    end: Option<Bracket>,
}

/// The deeply wrapped branch above the partially wrapped branch's end `jump`: started just
/// above it and followed down to where it ends and up to the span's end (None if no deeply
/// wrapped state is found there). Upwards it is only drawn: longer steps.
fn deep_branch(
    spec: &Spec<SingleOptions>,
    settings: &Settings,
    jump: Bracket,
    span: Span,
) -> Result<Option<Deep>, SceneError> {
    let u0 = (jump.hi + DEEP_START_MARGIN).min(span.end);
    let at = spec.at(spec.rho, u0);
    let deep = |st: State<Single>| {
        let x = Single::observe(&st).wrapped_fraction;
        (st.is_physical() && x >= ENVELOPING_FRACTION).then_some(st)
    };
    // (No deep state found there: the jump lands on the enveloped state.)
    let Some(start) = from_starts::<Single>(&at, settings).ok().and_then(deep) else {
        return Ok(None);
    };
    let along = FollowSettings {
        max_fraction_jump: Some(UNWRAP_JUMP),
        ..how()
    };
    let down = follow(&start, span.start, settings, &along);
    let upwards = FollowSettings {
        max_step: DRAWN_STEP,
        ..along
    };
    let up = follow(&start, span.end, settings, &upwards);
    let end = down
        .end_above
        .zip(down.trace.last())
        .map(|(below, last)| Bracket {
            lo: below,
            hi: last.u,
        });
    let mut branch = Branch::of(&down);
    branch.trace.reverse();
    branch.checkpoints.reverse();
    branch.trace.extend(up.trace.into_iter().skip(1));
    branch
        .checkpoints
        .extend(up.checkpoints.into_iter().skip(1));
    Ok(Some(Deep { branch, end }))
}

/// Where the deep branch first lies below the partially wrapped one.
fn switch(
    spec: &Spec<SingleOptions>,
    settings: &Settings,
    partial: &Branch,
    deep: &Deep,
) -> Result<Option<Bracket>, SceneError> {
    let below = |p: &TracePoint| interpolate(&partial.trace, p.u).map(|e| p.energy < e);
    let both: Vec<TracePoint> = deep
        .branch
        .trace
        .iter()
        .filter(|p| below(p).is_some())
        .copied()
        .collect();
    let Some((lo, hi)) = crossing(&both, |p| below(p) == Some(true)) else {
        return Ok(None);
    };
    // Each probe continues its own branch: the deep one from its state at lo, the partial
    // one from its nearest state below lo.
    let energy = |st: &State<Single>| st.solution.objective;
    let mut on_deep = prober_on::<Single, _>(spec, settings, &deep.branch, lo, energy)?;
    let below_lo = partial
        .trace
        .iter()
        .rev()
        .find(|p| p.u <= lo)
        .map_or(lo, |p| p.u);
    let mut on_partial = prober_on::<Single, _>(spec, settings, partial, below_lo, energy)?;
    let mut lower = |u: f64| Some(on_deep(u)? < on_partial(u)?);
    Ok(match (lower(lo), lower(hi)) {
        (Some(false), Some(true)) => Some(bisect(lo, hi, lower)),
        _ => None,
    })
}

/// Where the enveloped state first lies below the single particle's branch.
fn enveloped_below(
    spec: &Spec<SingleOptions>,
    settings: &Settings,
    partial: &Branch,
) -> Result<Option<Bracket>, SceneError> {
    let (rho, sigma, particle) = (spec.rho, spec.options.sigma, spec.options.particle);
    let env = |u: f64| crate::physics::enveloped(particle, rho, u, sigma).energy;
    bracketed(
        spec,
        settings,
        partial,
        |p| env(p.u) < p.energy,
        |st| env(st.model.spec.u) < st.solution.objective,
    )
}

/// The transitions of a tube or chain `spec` added to those of the single particle
/// (`single` is its followed trace, `single_spec` its spec).
pub fn scene<S: Scene>(
    t: &mut Transitions,
    spec: &Spec<S::Options>,
    single: (&[TracePoint], &Spec<SingleOptions>),
    settings: &Settings,
) -> Result<(), SceneError> {
    let (_, f) = branch::<S>(spec, settings, Span::default())?;
    t.u_fold_scene = fold(&f);
    let free = |st: &State<S>| st.spacing_forces().iter().all(Option::is_none);
    let on = Branch::of(&f);
    t.u_leaves_contact = match crossing(&f.trace, |p| !p.spacing_held) {
        Some((lo, hi)) => Some(bisect(
            lo,
            hi,
            prober_on::<S, _>(spec, settings, &on, lo, free)?,
        )),
        None => None,
    };
    let n = S::particles(&spec.options) as f64;
    let below = |p: &TracePoint| interpolate(single.0, p.u).map(|e1| p.energy / n - e1 < 0.0);
    let from = f.trace.iter().filter(|p| below(p).is_some()).copied();
    let Some((lo, hi)) = crossing(&from.collect::<Vec<_>>(), |p| below(p) == Some(true)) else {
        return Ok(());
    };
    let mut tube = prober_on::<S, _>(spec, settings, &on, lo, |st| st.solution.objective / n)?;
    let mut one = prober::<Single, _>(single.1, settings, lo, |st| st.solution.objective)?;
    let mut negative = |u: f64| Some(tube(u)? - one(u)? < 0.0);
    t.u_delta_e_zero = match (negative(lo), negative(hi)) {
        (Some(false), Some(true)) => Some(bisect(lo, hi, negative)),
        _ => None,
    };
    Ok(())
}

/// The energy of a followed trace at u, linear between its points (None outside it).
fn interpolate(trace: &[TracePoint], u: f64) -> Option<f64> {
    TracePoint::interpolate(trace, u).map(|(e, _)| e)
}
