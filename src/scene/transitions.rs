//! Where wrapping changes character as u grows, per ρ (model.md, "The end of wrapping"):
//! u_half (wrapped fraction 1/2), u_fold (the end of the open-neck branch) and, for a tube or
//! chain, the u where its spacing leaves contact and where ΔE = E/n − E_1p changes sign.
//! Each is bracketed: the branches are followed in u, and each crossing the steps pass is
//! bisected with warm solves to [`BRACKET`].

use super::branches::{DEEP_FRACTION, START_ITERATIONS};
use super::drive::{better, cold, from_starts, solve, warm};
use super::follow::{BRACKET, FollowSettings, Followed, TracePoint, follow, step_to};
use super::single::{Single, SingleOptions, deep_start};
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
/// Where no deeper state is found that far above the jump, the margin is doubled up to
/// this many times (to 1.6 above it): near the jump the deeper branch can be hard to reach
/// (at ρ = 0.3, α = 2 the landing 0.1 above it is found by a step capped as the follow's;
/// uncapped, that step and the branch starts end on the cap chart's slope limit up to 0.35
/// above it, and the branch starts find the branch from 0.45 above it).
pub const DEEP_TRIES: usize = 5;
/// A followed branch of the single particle has ended where a step changes the wrapped
/// fraction by more than this: followed down, the deep branch has unwrapped onto the
/// partially wrapped one; followed up, the partially wrapped branch has jumped onto a
/// deeper one (jumps of 0.4 … 0.9 in x where measured; along a branch a step changes x by
/// < 0.05, and a steeper stretch is followed in shorter steps).
pub const UNWRAP_JUMP: f64 = 0.2;
/// Above the jump the deep branch is only drawn, not bisected: steps up to this long.
pub const DRAWN_STEP: f64 = 0.5;

/// The range of u the branches are followed over.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Span {
    /// Where it starts.
    pub start: f64,
    /// Where it ends.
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
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
}

impl Bracket {
    /// Its midpoint.
    pub fn mid(&self) -> f64 {
        0.5 * (self.lo + self.hi)
    }
    /// Its width.
    pub fn width(&self) -> f64 {
        self.hi - self.lo
    }
}

/// The lines `transitions` reports: each a u where the equilibrium changes, or where a
/// branch that coexists with it ends.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Line {
    /// Where the half-wrapped state is reached (x = 1/2).
    Half,
    /// Where the neck reaches its floor (tight neck).
    Tight,
    /// Where the enveloped state becomes the equilibrium.
    Enveloped,
    /// Where the open-neck branch ends (fold).
    Fold,
    /// Where the equilibrium jumps between branches.
    Jump,
    /// Where the particle unwraps (the deep branch ends going down in u).
    Unwrap,
    /// Where the single particle's profile switches charts.
    Switch,
    /// Where the scene's own branch folds.
    FoldScene,
    /// Where the membrane leaves contact with the particle.
    LeavesContact,
    /// Where ΔE, the scene against single wrapping, changes sign.
    DeltaEZero,
}

impl Line {
    /// The single particle's lines, in the order of the table.
    pub const SINGLE: [Line; 7] = [
        Line::Half,
        Line::Tight,
        Line::Enveloped,
        Line::Fold,
        Line::Jump,
        Line::Unwrap,
        Line::Switch,
    ];
    /// A tube's or chain's own lines.
    pub const SCENE: [Line; 3] = [Line::FoldScene, Line::LeavesContact, Line::DeltaEZero];

    /// Its name in tables and JSON.
    pub fn key(self) -> &'static str {
        match self {
            Line::Half => "u_half",
            Line::Tight => "u_tight",
            Line::Enveloped => "u_enveloped",
            Line::Fold => "u_fold",
            Line::Jump => "u_jump",
            Line::Unwrap => "u_unwrap",
            Line::Switch => "u_switch",
            Line::FoldScene => "u_fold_scene",
            Line::LeavesContact => "u_leaves_contact",
            Line::DeltaEZero => "u_delta_E_zero",
        }
    }

    /// What the line is (`transitions --help` and `--json` say it).
    pub fn meaning(self) -> &'static str {
        match self {
            Line::Half => {
                "the equilibrium's wrapped fraction reaches 1/2 (at a jump between branches: the jump)"
            }
            Line::Tight => "the equilibrium's neck comes to rest on the membrane thickness",
            Line::Enveloped => {
                "the enveloped state falls below every open state: the first-order change to envelopment"
            }
            Line::Fold => {
                "the open-neck branch that is the equilibrium before envelopment ends, nearly wholly wrapped (its fold); past it only the enveloped state is left"
            }
            Line::Jump => {
                "the branch followed from weak wrapping ends short of envelopment (x < 0.9): its spinodal, from which it jumps to deeper wrapping"
            }
            Line::Unwrap => {
                "the deeply wrapped branch, followed down in u, ends (unwraps): its spinodal"
            }
            Line::Switch => {
                "the deeply wrapped branch falls below the partially wrapped one: the first-order change of the equilibrium between them"
            }
            Line::FoldScene => "the tube's or chain's open-neck branch ends",
            Line::LeavesContact => "the tube's or chain's spacing leaves L = 2R",
            Line::DeltaEZero => {
                "ΔE = E/n − E_1p (E_1p the single particle's equilibrium) changes sign from positive to negative"
            }
        }
    }

    /// Its bracket in `t`, if it exists in the span.
    pub fn of(self, t: &Transitions) -> Option<Bracket> {
        match self {
            Line::Half => t.u_half,
            Line::Tight => t.u_tight,
            Line::Enveloped => t.u_enveloped,
            Line::Fold => t.u_fold,
            Line::Jump => t.u_jump,
            Line::Unwrap => t.u_unwrap,
            Line::Switch => t.u_switch,
            Line::FoldScene => t.u_fold_scene,
            Line::LeavesContact => t.u_leaves_contact,
            Line::DeltaEZero => t.u_delta_e_zero,
        }
    }
}

/// The transitions of one ρ (and the σ̃, α, t and span they were searched under).
#[derive(Clone, Debug, Serialize)]
pub struct Transitions {
    /// ρ.
    pub rho: f64,
    /// Points of the states.
    pub points: usize,
    /// σ̃.
    pub sigma: f64,
    /// m̃ (absent: 0).
    #[serde(default, skip_serializing_if = "crate::scene::is_zero")]
    pub spontaneous_curvature: f64,
    /// α.
    pub aspect: f64,
    /// The membrane thickness (R).
    pub membrane_thickness: f64,
    /// The u range the branches were followed over.
    pub span: (f64, f64),
    /// Why each line that is not bracketed does not exist in the span.
    #[serde(skip)]
    pub absent: Vec<(Line, String)>,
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

/// [`how`] with a step that changes the wrapped fraction by more than [`UNWRAP_JUMP`]
/// counted as the branch's end: the single particle's branches are followed so, since a
/// step across a spinodal can land on the other branch (from x = 0.05 to 0.93 in one step
/// of 0.1 at ρ = 0.1, α = 2), which would hide the end and the jump.
fn along() -> FollowSettings {
    FollowSettings {
        max_fraction_jump: Some(UNWRAP_JUMP),
        ..how()
    }
}

/// A branch of scene `S` followed from a cold state at the span's start to its end, each
/// step as `steps` says.
pub fn branch<S: Scene>(
    spec: &Spec<S::Options>,
    settings: &Settings,
    span: Span,
    steps: &FollowSettings,
) -> Result<(State<S>, Followed<S>), SceneError> {
    let start = cold::<S>(&spec.at(spec.rho, span.start), settings)?;
    let f = follow(&start, span.end, settings, steps);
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

/// A probe as [`prober_on`] starting from the state of `branch` nearest u0 (a cold one at
/// u0 if the branch has no state): each probe continues from the state the last one
/// reached, and takes only states `on` accepts (every physical state: `|_| true`).
fn prober_on<S: Scene, T, V, O>(
    spec: &Spec<S::Options>,
    settings: &Settings,
    branch: &Branch,
    u0: f64,
    value: V,
    on: O,
) -> Result<impl FnMut(f64) -> Option<T> + use<S, T, V, O>, SceneError>
where
    V: Fn(&State<S>) -> T,
    O: Fn(&State<S>) -> bool,
{
    let nearest = (0..branch.trace.len())
        .min_by(|&a, &b| {
            let d = |k: usize| (branch.trace[k].u - u0).abs();
            d(a).total_cmp(&d(b))
        })
        .and_then(|k| {
            let here = spec.at(spec.rho, branch.trace[k].u);
            State::<S>::restore(&here, branch.checkpoints.get(k)?)
        });
    let cur = match nearest {
        Some(st) => st,
        None => cold::<S>(&spec.at(spec.rho, u0), settings)?,
    };
    Ok(prober_from(spec, settings, cur, value, on))
}

/// A probe from the state `cur` (of the branch to be probed): solves at u warm from the
/// state the last probe reached and reads `value` of it (None where no physical state
/// that `on` accepts is found).
fn prober_from<S: Scene, T, V, O>(
    spec: &Spec<S::Options>,
    settings: &Settings,
    mut cur: State<S>,
    value: V,
    on: O,
) -> impl FnMut(f64) -> Option<T> + use<S, T, V, O>
where
    V: Fn(&State<S>) -> T,
    O: Fn(&State<S>) -> bool,
{
    let settings = settings.clone();
    let spec = spec.clone();
    move |u: f64| {
        let s = spec.at(spec.rho, u);
        let accept = |st: State<S>| (st.is_physical() && on(&st)).then_some(st);
        let st = step_to(&s, &settings, &cur, &how(), accept)?;
        let v = value(&st);
        cur = st;
        Some(v)
    }
}

/// A followed branch's points in increasing u and its states there.
#[derive(Clone, Debug, Default)]
pub struct Branch {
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

    /// Whether a state of wrapped fraction `x` at u is on this branch: within
    /// [`UNWRAP_JUMP`] of the branch's x there (of its nearest end outside its range).
    fn holds(&self, u: f64, x: f64) -> bool {
        let near = match TracePoint::interpolate(&self.trace, u) {
            Some((_, xb)) => Some(xb),
            None => self
                .trace
                .iter()
                .min_by(|a, b| (a.u - u).abs().total_cmp(&(b.u - u).abs()))
                .map(|p| p.wrapped_fraction),
        };
        near.is_some_and(|xb| (x - xb).abs() <= UNWRAP_JUMP)
    }

    /// Whether a solved state is on this branch ([`Branch::holds`]), for a probe to keep.
    fn accepts<S: Scene>(&self) -> impl Fn(&State<S>) -> bool + use<S> {
        let own = self.clone();
        move |st: &State<S>| own.holds(st.model.spec.u, S::observe(st).wrapped_fraction)
    }
}

/// The followed branches of a single particle: the one from weak wrapping and, where one
/// coexists with it, the deeply wrapped one; each in increasing u, with its states to
/// continue from.
#[derive(Clone, Debug, Default)]
pub struct Traces {
    branches: Vec<Branch>,
}

impl Traces {
    /// The branch from weak wrapping.
    pub fn partial(&self) -> &[TracePoint] {
        self.branches.first().map_or(&[], |b| &b.trace)
    }

    /// The deeply wrapped branch beside it (empty if none was found).
    pub fn deep(&self) -> &[TracePoint] {
        self.branches.get(1).map_or(&[], |b| &b.trace)
    }

    /// The equilibrium's trace: every point of a branch that lies lowest where the branches
    /// coexist, in increasing u.
    pub fn equilibrium(&self) -> Vec<TracePoint> {
        equilibrium_trace(&self.branches)
    }
}

/// The points of `branches` each lowest where another branch exists too, in increasing u.
fn equilibrium_trace(branches: &[Branch]) -> Vec<TracePoint> {
    let lowest = |k: usize, p: &TracePoint| {
        branches.iter().enumerate().all(|(j, b)| {
            j == k
                || interpolate(&b.trace, p.u)
                    .is_none_or(|e| p.energy < e || (p.energy == e && k < j))
        })
    };
    let mut t: Vec<TracePoint> = branches
        .iter()
        .enumerate()
        .flat_map(|(k, b)| b.trace.iter().filter(move |p| lowest(k, p)).copied())
        .collect();
    t.sort_by(|a, b| a.u.total_cmp(&b.u));
    t
}

/// The transitions of the single particle `spec` (its u is ignored) over the default span.
pub fn single(
    spec: &Spec<SingleOptions>,
    settings: &Settings,
) -> Result<(Transitions, Traces), SceneError> {
    single_in(spec, settings, Span::default())
}

/// The transitions of the single particle `spec` with its branches followed over `span`:
/// the branch from weak wrapping, the deeply wrapped one where one coexists with it (found
/// above the first branch's end, or by the scene's branch starts beside it), and the lines
/// of their equilibrium (the lower of the two) and of their ends.
pub fn single_in(
    spec: &Spec<SingleOptions>,
    settings: &Settings,
    span: Span,
) -> Result<(Transitions, Traces), SceneError> {
    let (_, f) = branch::<Single>(spec, settings, span, &along())?;
    let partial = Branch::of(&f);
    let u_jump = end_if(&f, false);
    let deep = match u_jump {
        // (Where the jump lands on the enveloped state, a deep branch may still coexist
        // with the partial one below the jump.)
        Some(jump) => match deep_above(spec, settings, (&f, jump), span)? {
            Some(d) => Some(d),
            None => deep_beside(spec, settings, &partial, (span, true))?,
        },
        None => deep_beside(spec, settings, &partial, (span, false))?,
    };
    let switched = match &deep {
        Some(d) => switch(spec, settings, &partial, d)?,
        None => Err(None),
    };
    let u_switch = switched.ok();
    let mut branches = vec![partial];
    branches.extend(deep.as_ref().map(|d| d.branch.clone()));
    let eq = equilibrium_trace(&branches);
    let on_deep = deep.as_ref().is_some_and(|d| {
        eq.last()
            .is_some_and(|p| d.branch.trace.iter().any(|q| q == p))
    });
    let u_fold = match (&deep, on_deep) {
        (Some(d), true) => d.fold,
        _ => fold(&f),
    };
    let half = |st: &State<Single>| Single::observe(st).wrapped_fraction >= 0.5;
    let first = |on_trace: &dyn Fn(&TracePoint) -> bool,
                 on_state: &dyn Fn(&State<Single>) -> bool| {
        first_on(spec, settings, &branches, &eq, on_trace, on_state)
    };
    let env = enveloped_energy(spec);
    let mut t = Transitions::of(spec, span);
    t.u_half = first(&|p| p.wrapped_fraction >= 0.5, &half)?;
    t.u_tight = first(&|p| p.tight_neck, &State::tight_neck)?;
    t.u_enveloped = first(&|p| env(p.u) < p.energy, &|st| {
        env(st.model.spec.u) < st.solution.objective
    })?;
    (t.u_fold, t.u_jump, t.u_switch) = (u_fold, u_jump, u_switch);
    t.u_unwrap = deep.as_ref().and_then(|d| d.end);
    let unconfirmed = switched.err().flatten();
    t.absent = single_absent(&t, (&eq, &f), (deep.as_ref(), unconfirmed), span);
    Ok((t, Traces { branches }))
}

/// E_env at u for the particle, ρ, σ̃ and m̃ of `spec`.
fn enveloped_energy(spec: &Spec<SingleOptions>) -> impl Fn(f64) -> f64 {
    let (rho, particle) = (spec.rho, spec.options.particle);
    let bilayer = Single::bilayer(&spec.options);
    move |u| crate::physics::enveloped(particle, rho, u, bilayer).energy
}

impl Transitions {
    /// The midpoints of the lines of `lines` that are bracketed here.
    pub fn mids(&self, lines: &[Line]) -> Vec<f64> {
        lines
            .iter()
            .filter_map(|l| Some(l.of(self)?.mid()))
            .collect()
    }

    /// No line yet, for the options of `spec` over `span`.
    fn of(spec: &Spec<SingleOptions>, span: Span) -> Self {
        Self {
            rho: spec.rho,
            points: spec.points,
            sigma: spec.options.sigma,
            spontaneous_curvature: spec.options.spontaneous_curvature,
            aspect: spec.options.particle.aspect,
            membrane_thickness: spec.options.membrane_thickness,
            span: (span.start, span.end),
            absent: Vec::new(),
            u_half: None,
            u_tight: None,
            u_enveloped: None,
            u_fold: None,
            u_jump: None,
            u_unwrap: None,
            u_switch: None,
            u_fold_scene: None,
            u_leaves_contact: None,
            u_delta_e_zero: None,
        }
    }

    /// Why `line` does not exist in the span ("" where it does or nothing was said).
    pub fn why_absent(&self, line: Line) -> &str {
        self.absent
            .iter()
            .find(|(l, _)| *l == line)
            .map_or("", |(_, w)| w.as_str())
    }
}

/// Why each single-particle line missing from `t` is missing.
fn single_absent(
    t: &Transitions,
    (eq, f): (&[TracePoint], &Followed<Single>),
    (deep, unconfirmed): (Option<&Deep>, Option<(f64, f64)>),
    span: Span,
) -> Vec<(Line, String)> {
    let last = short(eq.last().map_or(span.start, |p| p.u));
    let first = short(eq.first().map_or(span.start, |p| p.u));
    let fold_text = match (deep, f.end_above) {
        (Some(_), _) => format!("the deeply wrapped branch reaches u = {last} without ending"),
        (None, None) => format!("the open branch reaches u = {last} without ending"),
        (None, Some(_)) => "the branch from weak wrapping ends short of envelopment (u_jump) and no deeply wrapped state is found above it: it jumps onto the enveloped state".into(),
    };
    let why = |l: Line| -> String {
        match l {
            Line::Half if eq.first().is_some_and(|p| p.wrapped_fraction >= 0.5) => {
                format!("x ≥ 1/2 already at u = {first}")
            }
            Line::Half => format!("the equilibrium's x stays below 1/2 up to u = {last}"),
            Line::Tight => format!(
                "no equilibrium neck rests on the membrane thickness t = {} up to u = {last}",
                t.membrane_thickness
            ),
            Line::Enveloped if t.u_fold.is_some() => "E_env stays above the open equilibrium until its branch ends (u_fold): enveloped from there".into(),
            Line::Enveloped => format!("E_env stays above the open equilibrium over u ∈ [{first}, {last}]"),
            Line::Fold => fold_text.clone(),
            Line::Jump if f.end_above.is_some() => "the branch from weak wrapping ends in envelopment (u_fold), not short of it".into(),
            Line::Jump => format!(
                "the branch from weak wrapping reaches u = {} without ending",
                short(f.trace.last().map_or(span.start, |p| p.u))
            ),
            Line::Unwrap | Line::Switch if deep.is_none() => format!("no deeply wrapped branch coexists with the branch from weak wrapping (the scene's branch starts at u = {SEED_U:?} and above u_jump found none)"),
            Line::Unwrap => format!("the deeply wrapped branch reaches u = {} followed down without unwrapping", span.start),
            Line::Switch if let Some((lo, hi)) = unconfirmed => format!("the traces of the deeply wrapped branch fall below the partially wrapped one's between u = {} and {}, but the solved states do not (probed from there along the traces)", short(lo), short(hi)),
            _ => "the deeply wrapped branch does not cross the partially wrapped one where both exist".into(),
        }
    };
    Line::SINGLE
        .into_iter()
        .filter(|&l| l.of(t).is_none())
        .map(|l| (l, why(l)))
        .collect()
}

/// Where `on_trace` first turns true along the equilibrium trace `eq` of `branches`,
/// bisected with `on_state` of the lowest state the branches' probes reach.
fn first_on(
    spec: &Spec<SingleOptions>,
    settings: &Settings,
    branches: &[Branch],
    eq: &[TracePoint],
    on_trace: &dyn Fn(&TracePoint) -> bool,
    on_state: &dyn Fn(&State<Single>) -> bool,
) -> Result<Option<Bracket>, SceneError> {
    let Some((lo, hi)) = crossing(eq, on_trace) else {
        return Ok(None);
    };
    let mut probe = lowest::<Single, _, _>(spec, settings, branches, lo, |st| on_state(st))?;
    Ok(Some(bisect(lo, hi, &mut probe)))
}

/// A probe of the equilibrium of `branches` from u0: each branch continued on its own from
/// its state nearest u0 (only to states on it, [`Branch::holds`]); `value` of the lowest
/// state reached (None where no branch has a state).
fn lowest<S: Scene, T, V>(
    spec: &Spec<S::Options>,
    settings: &Settings,
    branches: &[Branch],
    u0: f64,
    value: V,
) -> Result<impl FnMut(f64) -> Option<T> + use<S, T, V>, SceneError>
where
    V: Fn(&State<S>) -> T + Clone,
{
    let mut probes = Vec::new();
    for b in branches {
        let v = value.clone();
        let on = b.accepts::<S>();
        let probe = prober_on(
            spec,
            settings,
            b,
            u0,
            move |st: &State<S>| (st.solution.objective, v(st)),
            on,
        )?;
        probes.push(probe);
    }
    Ok(move |u: f64| {
        probes
            .iter_mut()
            .filter_map(|p| p(u))
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(_, v)| v)
    })
}

/// Where the deep branch starts being sought beside the branch from weak wrapping (that
/// has no end short of envelopment): u from weak wrapping to past the tensionless
/// crossings of x = 1/2 near 2; the first where the scene's branch starts reach a deeply
/// wrapped state the weak branch is not in is the deep branch's start.
pub const SEED_U: [f64; 6] = [1.0, 1.5, 2.0, 3.0, 4.0, 6.0];

/// The deeply wrapped branch beside the branch from weak wrapping `partial`: sought at
/// [`SEED_U`] (and at the span's start if `at_start`: below a jump onto the enveloped
/// state the deep branch may exist at weak adhesion only) below where `partial` itself is
/// deeply wrapped, from the deep branch start on the coarse grid (capped as a branch
/// search's starts), refined and followed (None if none is found).
fn deep_beside(
    spec: &Spec<SingleOptions>,
    settings: &Settings,
    partial: &Branch,
    (span, at_start): (Span, bool),
) -> Result<Option<Deep>, SceneError> {
    let capped = settings.capped(START_ITERATIONS);
    let first = at_start.then_some(span.start);
    for u in first.into_iter().chain(
        SEED_U
            .into_iter()
            .filter(|&u| span.start < u && u < span.end),
    ) {
        let x_partial = TracePoint::interpolate(&partial.trace, u).map(|(_, x)| x);
        if x_partial.is_none_or(|x| x >= DEEP_FRACTION) {
            break;
        }
        let at = spec.at(spec.rho, u);
        let deep = |st: &State<Single>| {
            st.is_physical() && Single::observe(st).wrapped_fraction >= DEEP_FRACTION
        };
        let coarse = Single::coarse(&at).unwrap_or_else(|| at.clone());
        let refined = deep_start(&coarse)
            .and_then(|s| solve(&capped, s))
            .ok()
            .map(|c| Single::choose_charts(&coarse, &capped, c))
            .filter(deep)
            .and_then(|c| warm(&at, settings, &c).ok())
            .map(|st| Single::choose_charts(&at, settings, st))
            .filter(deep);
        if let Some(start) = refined {
            return Ok(Some(deep_from(start, settings, span)));
        }
    }
    Ok(None)
}

/// The deeply wrapped branch beyond a jump (in increasing u), where it ends followed down,
/// and its fold followed up (if it ends in envelopment).
struct Deep {
    branch: Branch,
    end: Option<Bracket>,
    fold: Option<Bracket>,
}

/// The branch the partially wrapped branch `partial` jumps to at its end `jump`: started
/// above it from the jump's landing (a step of the follow from its last state) or
/// the scene's branch starts, the lower of them, each only if it wraps more than the
/// partial branch's last state by over [`UNWRAP_JUMP`] (however deep: at ρ = 0.3, α = 2 it
/// lands at x = 0.87). Sought [`DEEP_START_MARGIN`] above the jump, then at margins
/// doubled [`DEEP_TRIES`] times; None if never found: the jump lands on the enveloped state.
fn deep_above(
    spec: &Spec<SingleOptions>,
    settings: &Settings,
    (partial, jump): (&Followed<Single>, Bracket),
    span: Span,
) -> Result<Option<Deep>, SceneError> {
    let x_end = partial.trace.last().map_or(0.0, |p| p.wrapped_fraction);
    let deeper = |st: State<Single>| {
        let x = Single::observe(&st).wrapped_fraction;
        (st.is_physical() && x > x_end + UNWRAP_JUMP).then_some(st)
    };
    let margins = (0..DEEP_TRIES).map(|k| DEEP_START_MARGIN * 2f64.powi(k as i32));
    for u0 in margins.map(|m| (jump.hi + m).min(span.end)) {
        let at = spec.at(spec.rho, u0);
        let landing = partial
            .last
            .as_ref()
            .and_then(|last| step_to(&at, &how().capped(settings), last, &how(), deeper));
        let started = from_starts::<Single>(&at, settings).ok().and_then(deeper);
        let start = match (landing, started) {
            (Some(a), Some(b)) => Some(better(a, b)),
            (a, b) => a.or(b),
        };
        if let Some(s) = start {
            return Ok(Some(deep_from(s, settings, span)));
        }
        if u0 >= span.end {
            break;
        }
    }
    Ok(None)
}

/// The deeply wrapped branch of `start` followed down to where it ends and up to the span's
/// end or its fold; upwards only drawn (longer steps), the fold still bracketed.
fn deep_from(start: State<Single>, settings: &Settings, span: Span) -> Deep {
    let along = along();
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
    let fold = fold(&up);
    let mut branch = Branch::of(&down);
    branch.trace.reverse();
    branch.checkpoints.reverse();
    branch.trace.extend(up.trace.into_iter().skip(1));
    branch
        .checkpoints
        .extend(up.checkpoints.into_iter().skip(1));
    Deep { branch, end, fold }
}

/// Where the deep branch first lies below the partially wrapped one; where it does not,
/// the traces' points between which it would (Some) if probes ([`confirmed`]) refute it.
fn switch(
    spec: &Spec<SingleOptions>,
    settings: &Settings,
    partial: &Branch,
    deep: &Deep,
) -> Result<Result<Bracket, Option<(f64, f64)>>, SceneError> {
    let Some((us, w)) = falls_below(&deep.branch.trace, &partial.trace) else {
        return Ok(Err(None));
    };
    let lo = us[w];
    // Each probe continues its own branch (only to states on it): the deep one from its
    // state at lo, the partial one from its nearest state.
    let energy = |st: &State<Single>| st.solution.objective;
    let mut on_deep = prober_on::<Single, _, _, _>(
        spec,
        settings,
        &deep.branch,
        lo,
        energy,
        deep.branch.accepts::<Single>(),
    )?;
    let mut on_partial = prober_on::<Single, _, _, _>(
        spec,
        settings,
        partial,
        lo,
        energy,
        partial.accepts::<Single>(),
    )?;
    let mut lower = |u: f64| Some(on_deep(u)? < on_partial(u)?);
    Ok(match confirmed(&us, w, &mut lower) {
        Some((lo, hi)) => Ok(bisect(lo, hi, lower)),
        None => Err(Some((us[w], us[w + 1]))),
    })
}

/// The transitions of a tube or chain `spec` added to those of the single particle
/// (`single`: its followed branches and its spec; ΔE is taken against its equilibrium);
/// the scene's followed branch, energies per particle.
pub fn scene<S: Scene>(
    t: &mut Transitions,
    spec: &Spec<S::Options>,
    single: (&Traces, &Spec<SingleOptions>),
    settings: &Settings,
) -> Result<Vec<TracePoint>, SceneError> {
    let span = Span::default();
    let (_, f) = branch::<S>(spec, settings, span, &how())?;
    t.u_fold_scene = fold(&f);
    let free = |st: &State<S>| st.spacing_holds().iter().all(Option::is_none);
    let on = Branch::of(&f);
    let any = |_: &State<S>| true;
    t.u_leaves_contact = match crossing(&f.trace, |p| !p.spacing_held) {
        Some((lo, hi)) => Some(bisect(
            lo,
            hi,
            prober_on::<S, _, _, _>(spec, settings, &on, lo, free, any)?,
        )),
        None => None,
    };
    let tube = continued::<S>(spec, settings, &f, span);
    let delta_e = delta_e_zero::<S>(spec, single, settings, &tube)?;
    t.u_delta_e_zero = delta_e.as_ref().ok().copied();
    let last = tube.trace.last().map_or(span.start, |p| p.u);
    t.absent
        .extend(scene_absent(t, &f, (single.0, delta_e.err()), (span, last)));
    let n = S::particles(&spec.options) as f64;
    let per_particle = |p: &TracePoint| TracePoint {
        energy: p.energy / n,
        ..*p
    };
    Ok(tube.trace.iter().map(per_particle).collect())
}

/// How many times a scene's followed branch is restarted past an end short of envelopment
/// (each such end a jump to another of its branches; the tubes measured make one).
const MAX_RESTARTS: usize = 4;

/// The scene's branch `f` continued past every end short of envelopment: restarted from
/// the scene's analytic starts [`DEEP_START_MARGIN`] above the end (as the single
/// particle's deep branch is past its jump) and followed on, to the span's end or an end in
/// envelopment; the traces joined in increasing u.
fn continued<S: Scene>(
    spec: &Spec<S::Options>,
    settings: &Settings,
    f: &Followed<S>,
    span: Span,
) -> Branch {
    let mut branch = Branch::of(f);
    let mut end = end_if(f, false);
    for _ in 0..MAX_RESTARTS {
        let Some(u0) = end
            .map(|e| e.hi + DEEP_START_MARGIN)
            .filter(|&u| u < span.end)
        else {
            break;
        };
        let start = from_starts::<S>(&spec.at(spec.rho, u0), settings);
        let Some(start) = start.ok().filter(State::is_physical) else {
            break;
        };
        let next = follow(&start, span.end, settings, &how());
        branch.trace.extend(next.trace.iter().copied());
        branch.checkpoints.extend(next.checkpoints.iter().cloned());
        end = end_if(&next, false);
    }
    branch
}

/// Where ΔE = E/n − E_1p of the followed branch `f` of `spec` (continued past its jumps)
/// turns negative, each energy the lower of its state and E_env (the enveloped particles,
/// equal in both scenes), E_1p the single particle's equilibrium, the two compared at the
/// points of both traces ([`shared_us`]) and the crossing confirmed by probes
/// ([`confirmed`]); where it has none, why.
fn delta_e_zero<S: Scene>(
    spec: &Spec<S::Options>,
    single: (&Traces, &Spec<SingleOptions>),
    settings: &Settings,
    f: &Branch,
) -> Result<Result<Bracket, NoZero>, SceneError> {
    let n = S::particles(&spec.options) as f64;
    let (eq, env) = (single.0.equilibrium(), enveloped_energy(single.1));
    let delta = |e: f64, e1: f64, u: f64| e.min(env(u)) - e1.min(env(u));
    let below = |u: f64| Some(delta(interpolate(&f.trace, u)? / n, interpolate(&eq, u)?, u) < 0.0);
    let us = shared_us(&f.trace, &eq);
    let Some(w) = turn(&us, below) else {
        let start = us.first().filter(|&&u| below(u) == Some(true)).copied();
        return Ok(Err(start.map_or(NoZero::Positive, NoZero::NegativeFrom)));
    };
    let energy = |st: &State<S>| st.solution.objective / n;
    let mut tube = prober_on::<S, _, _, _>(spec, settings, f, us[w], energy, |_| true)?;
    let e1 = |st: &State<Single>| st.solution.objective;
    let mut one = lowest::<Single, _, _>(single.1, settings, &single.0.branches, us[w], e1)?;
    let mut negative = |u: f64| Some(delta(tube(u)?, one(u)?, u) < 0.0);
    Ok(match confirmed(&us, w, &mut negative) {
        Some((lo, hi)) => Ok(bisect(lo, hi, negative)),
        None => Err(NoZero::Unconfirmed(us[w], us[w + 1])),
    })
}

/// Why ΔE has no zero.
#[derive(Clone, Copy, Debug, PartialEq)]
enum NoZero {
    /// ΔE is negative from the branch's first point on (that point's u).
    NegativeFrom(f64),
    /// The traces' ΔE turns negative between these points, but no solved states do.
    Unconfirmed(f64, f64),
    /// ΔE stays positive.
    Positive,
}

/// Why each of a tube's or chain's lines missing from `t` is missing (`no_zero`: why ΔE
/// has no zero, where it has none).
fn scene_absent<S: Scene>(
    t: &Transitions,
    f: &Followed<S>,
    (single, no_zero): (&Traces, Option<NoZero>),
    (span, continued_to): (Span, f64),
) -> Vec<(Line, String)> {
    let last = short(f.trace.last().map_or(span.start, |p| p.u));
    let continued_to = short(continued_to);
    let delta_e = match no_zero {
        Some(NoZero::NegativeFrom(u)) => format!(
            "ΔE < 0 from the branch's first state on: the tube is favoured over all of \
             u ∈ [{}, {continued_to}]",
            short(u)
        ),
        Some(NoZero::Unconfirmed(lo, hi)) => format!(
            "the traces' ΔE turns negative between u = {} and {}, but the solved states do not \
             (probed from there along the trace)",
            short(lo),
            short(hi)
        ),
        _ => format!(
            "ΔE does not turn negative over u ∈ [{}, {continued_to}]",
            span.start
        ),
    };
    let why = |l: Line| match l {
        Line::FoldScene if f.end_above.is_some() => {
            "its open branch ends short of envelopment".to_string()
        }
        Line::FoldScene => format!("its open branch reaches u = {last} without ending"),
        Line::LeavesContact if f.trace.first().is_some_and(|p| !p.spacing_held) => {
            format!("the spacing is free already at u = {}", span.start)
        }
        Line::LeavesContact => format!("the spacing stays at its bound up to u = {last}"),
        _ if single.partial().is_empty() => "the single particle has no branch".into(),
        _ => delta_e.clone(),
    };
    Line::SCENE
        .into_iter()
        .filter(|&l| l.of(t).is_none())
        .map(|l| (l, why(l)))
        .collect()
}

/// Decimals a u is said with in a reason: finer than any bracket.
const REASON_DECIMALS: i32 = 6;

/// u rounded to [`REASON_DECIMALS`] (a bisected u prints 16 digits otherwise).
fn short(u: f64) -> f64 {
    let scale = 10f64.powi(REASON_DECIMALS);
    (u * scale).round() / scale
}

/// Where trace `a` first turns from above trace `b` to below it, compared at the points of
/// both ([`shared_us`]): those points, and the w of the turn from `us[w]` to `us[w + 1]`.
fn falls_below(a: &[TracePoint], b: &[TracePoint]) -> Option<(Vec<f64>, usize)> {
    let us = shared_us(a, b);
    let w = turn(&us, |u| Some(interpolate(a, u)? < interpolate(b, u)?))?;
    Some((us, w))
}

/// The first w where `pred` turns from false at `us[w]` to true at `us[w + 1]` (a u where
/// it has no answer counts as neither).
fn turn(us: &[f64], pred: impl Fn(f64) -> Option<bool>) -> Option<usize> {
    us.windows(2)
        .position(|w| pred(w[0]) == Some(false) && pred(w[1]) == Some(true))
}

/// The turn of `probe` (solved states) near the turn `w` of `us` found between traces'
/// points: the window moved along `us`, any number of points either way, until the probes
/// at its ends turn (false, true). A trace is linear between its points and E(u) is
/// concave, so a crossing found between them can lie off (ρ = 0.00681: the tube's
/// interpolated ΔE at 1.7664 was −2.2e-3, its state's +4.2e-4). A window moved forward
/// has its lower end probed false already, so only an unmoved one is walked back. None if
/// the probes do not turn within `us`.
fn confirmed(
    us: &[f64],
    w: usize,
    mut probe: impl FnMut(f64) -> Option<bool>,
) -> Option<(f64, f64)> {
    let (mut lo, mut hi) = (w, w + 1);
    while !probe(us[hi])? {
        (lo, hi) = (hi, hi + 1);
        us.get(hi)?;
    }
    if lo == w {
        while probe(us[lo])? {
            (lo, hi) = (lo.checked_sub(1)?, lo);
        }
    }
    Some((us[lo], us[hi]))
}

/// The u of the points of traces `a` and `b` that lie where both have states, in increasing
/// u: the two are compared there (at the points of one only, a crossing between its last
/// shared point and the other's end is missed: ρ = 0.1, α = 1.25, where the deep branch's
/// next point lies past the partial branch's end).
fn shared_us(a: &[TracePoint], b: &[TracePoint]) -> Vec<f64> {
    let inside = |t: &[TracePoint], u: f64| {
        t.first()
            .zip(t.last())
            .is_some_and(|(f, l)| f.u <= u && u <= l.u)
    };
    let mut us: Vec<f64> = a
        .iter()
        .chain(b)
        .map(|p| p.u)
        .filter(|&u| inside(a, u) && inside(b, u))
        .collect();
    us.sort_by(f64::total_cmp);
    us.dedup();
    us
}

/// The energy of a followed trace at u, linear between its points (None outside it).
fn interpolate(trace: &[TracePoint], u: f64) -> Option<f64> {
    TracePoint::interpolate(trace, u).map(|(e, _)| e)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trace(points: &[(f64, f64)]) -> Vec<TracePoint> {
        let point = |&(u, energy): &(f64, f64)| TracePoint {
            u,
            energy,
            wrapped_fraction: 0.0,
            neck_radius: None,
            spacing_held: false,
            tight_neck: false,
        };
        points.iter().map(point).collect()
    }

    /// The deep branch at ρ = 0.1, α = 1.25 (500 points, as followed): above the partial
    /// branch at its points up to 1.40859, its next point (1.50859) past the partial
    /// branch's end (1.50781), where it lies below. The crossing is between the deep
    /// branch's last shared point and the partial branch's end (compared at the deep
    /// branch's points only, it was missed and u_switch said absent).
    #[test]
    fn a_crossing_past_the_last_shared_point_of_one_trace_is_found() {
        let deep = trace(&[
            (1.37656, -1.66542),
            (1.38359, -1.72299),
            (1.40859, -1.94393),
            (1.50859, -2.93633),
        ]);
        let partial = trace(&[
            (1.3, -1.86087),
            (1.4, -2.06689),
            (1.5, -2.30961),
            (1.50781, -2.33263),
        ]);
        let (us, w) = falls_below(&deep, &partial).expect("a crossing");
        assert_eq!((us[w], us[w + 1]), (1.40859, 1.5));
        assert_eq!(falls_below(&partial, &deep), None);
    }

    /// A turn found between traces' points is moved to where the probes turn: forward where
    /// its upper end probes false (the ρ = 0.00681 tube, whose interpolated ΔE turned a
    /// point early), back where its lower end probes true; none where they never turn.
    #[test]
    fn a_turn_is_moved_to_where_the_probes_turn() {
        let us = [1.0, 1.2, 1.4, 1.6, 1.8];
        let probe = |u: f64| Some(u > 1.5);
        assert_eq!(confirmed(&us, 0, probe), Some((1.4, 1.6)));
        assert_eq!(confirmed(&us, 3, probe), Some((1.4, 1.6)));
        assert_eq!(confirmed(&us, 2, probe), Some((1.4, 1.6)));
        assert_eq!(confirmed(&us, 1, |_| Some(false)), None);
        assert_eq!(confirmed(&us, 1, |_| Some(true)), None);
        assert_eq!(confirmed(&us, 1, |_| None), None);
    }

    /// A window moved forward is not walked back: each of its points is probed once (each
    /// probe a solved state).
    #[test]
    fn a_window_moved_forward_probes_each_point_once() {
        let us = [1.0, 1.2, 1.4, 1.6, 1.8];
        let mut probed = Vec::new();
        let probe = |u: f64| {
            probed.push(u);
            Some(u > 1.5)
        };
        assert_eq!(confirmed(&us, 0, probe), Some((1.4, 1.6)));
        assert_eq!(probed, [1.2, 1.4, 1.6]);
    }

    fn followed<S: Scene>(points: &[(f64, f64)]) -> Followed<S> {
        Followed {
            last: None,
            end_above: None,
            trace: trace(points),
            checkpoints: Vec::new(),
            solves: 0,
        }
    }

    /// Where the traces cross but the solved states refute it, the reasons say so (u_switch
    /// and u_ΔE=0), not that the traces never cross.
    #[test]
    fn a_crossing_the_states_refute_is_said_to_be_one() {
        let spec = Spec::with_options(0.1, 3.0, 500, SingleOptions::default());
        let t = Transitions::of(&spec, Span::default());
        let eq = trace(&[(1.0, -1.0), (2.0, -2.0)]);
        let f = followed::<Single>(&[(1.0, -1.0), (2.0, -2.0)]);
        let deep = Deep {
            branch: Branch::of(&f),
            end: None,
            fold: None,
        };
        let single = single_absent(
            &t,
            (&eq, &f),
            (Some(&deep), Some((2.1, 2.2))),
            Span::default(),
        );
        let switch = single
            .iter()
            .find(|(l, _)| *l == Line::Switch)
            .expect("absent");
        assert!(switch.1.contains("fall below the partially wrapped one's between u = 2.1 and 2.2, but the solved states do not"), "{}", switch.1);
        let traces = Traces {
            branches: vec![Branch::of(&f)],
        };
        let no_zero = Some(NoZero::Unconfirmed(2.1, 2.2));
        let scene = scene_absent(&t, &f, (&traces, no_zero), (Span::default(), 2.0));
        let de = scene
            .iter()
            .find(|(l, _)| *l == Line::DeltaEZero)
            .expect("absent");
        assert!(
            de.1.contains("turns negative between u = 2.1 and 2.2, but the solved states do not"),
            "{}",
            de.1
        );
    }
}
