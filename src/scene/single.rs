//! Scene `single`: one particle (a sphere of radius 1, or a prolate spheroid with its lower
//! tip at z = 0 and its centre at z = a, wrapped tip first) wrapped by a membrane that is
//! flat far away (model.md, scene 1). Its profile is a [`profile`](super::profile) in the cap
//! layout (states up to about half wrapped) or the wrapped layout; a state in one layout that
//! the other describes better is re-solved in it.
//!
//! The far end is truncated at a fixed radius with slope and height free (the free
//! membrane is a zero-energy catenoid; the natural boundary conditions of a free end are
//! those of its continuation).

use super::curve::{Adhesion, NodeEnergy, Part, Spontaneous, Tension};
use super::drive::{self, better, substeps, warm};
use super::profile::{
    COARSE_POINTS, FLARE_JUNCTION_ANGLE, Grid, Layout, ProfileTerms, cap_and_catenoid, cap_piece,
    clearance, coarse_points, cold_angle, first_centre, fit_wrapped, initial_cap, initial_wrapped,
    refit_start, wrapped_pieces,
};
use super::roles::Problem;
use super::shape::Shape;
use super::{Fallback, Fit, Model, Scene, SceneError, Spec, Start, State, Sweep};
use crate::config::{
    Config, DEFAULT_MEMBRANE_THICKNESS, DEFAULT_OUTER_RADIUS, GridKind, MIN_POINTS_SINGLE,
};
use crate::mesh::Mapping;
use crate::physics::Particle;
use crate::scene::observe::{Observed, observe};
use crate::sqp::{Settings, Solution};
use serde::Serialize;
use std::f64::consts::PI;

/// Graded grids are `1 + GRADING` times denser at the contact line than elsewhere…
pub const GRADING: f64 = 9.0;
/// …over an arc length of about this many ρ (at least [`MIN_CONTACT_WIDTH`]).
pub const CONTACT_WIDTH: f64 = 4.0;
/// …but no narrower than this (R), so a small ρ still has a contact zone of nodes.
pub const MIN_CONTACT_WIDTH: f64 = 0.04;
/// A z(r) profile steeper than this (radians) is re-solved with chart 1.
pub const SWITCH_TO_WRAPPED: f64 = 80.0 * PI / 180.0;
/// A wrapped profile never steeper than this is re-solved in z(r) alone.
pub const SWITCH_TO_CAP: f64 = 60.0 * PI / 180.0;
/// A cold start whose polar angle is below this starts in the cap layout.
pub const COLD_CAP_ANGLE: f64 = 75f64.to_radians();
/// The second cold start's polar angle under tension: x ≈ 0.25, the partially wrapped
/// states at σ̃ = 1 and u ≈ 3 (x = 0.25 … 0.3 at ρ = 0.005 … 0.02).
pub const TENSION_COLD_ANGLE: f64 = 60f64.to_radians();
/// The partially wrapped branch's start: half wrapped (the states under tension at
/// ρ = 0.05, σ̃ = 0.5, u = 2.9 have x = 0.50; every start from 75° to 130° reaches them).
pub const PARTIAL_ANGLE: f64 = 100f64.to_radians();
/// The deep branch's start (from 150° on the deep state x = 0.95 is reached there; 75° …
/// 165° reach the spheroid's deep state at ρ = 0.01, u = 1.5, which 20° and 40° miss).
pub const DEEP_ANGLE: f64 = 150f64.to_radians();
/// A branch start this close (radians) to a cold start's angle is left out: it reaches
/// the same state.
pub const SAME_START_ANGLE: f64 = 10f64.to_radians();
/// The wrapped layout needs a profile turning at least this much steeper than the flare
/// junction's angle.
pub const WRAPPED_MIN_EXCESS: f64 = 0.1;
/// Sub-steps a continuation step is split into when it leaves the physical branch.
pub const SUBSTEPS: usize = 4;

/// The single particle.
pub struct Single;

/// What a single-particle state has besides (ρ, u, points).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SingleOptions {
    /// Gather points at the contact line.
    pub graded: bool,
    /// Truncation radius of the free membrane.
    pub outer_radius: f64,
    /// The bilayer thickness: the smallest radius of chart 1 (the neck's floor).
    pub membrane_thickness: f64,
    /// The membrane tension σ̃ = σR²/κ (0: tensionless; left out of the options' identity
    /// then, so tensionless states keep theirs).
    #[serde(skip_serializing_if = "crate::scene::is_zero")]
    pub sigma: f64,
    /// The spontaneous curvature m̃ = mR (0: none; left out of the options' identity then,
    /// so states without it keep theirs).
    #[serde(skip_serializing_if = "crate::scene::is_zero")]
    pub spontaneous_curvature: f64,
    /// The particles' shape (a sphere: left out of the options' identity, so that spheres
    /// keep theirs).
    #[serde(skip_serializing_if = "Particle::is_sphere")]
    pub particle: Particle,
}

impl Default for SingleOptions {
    fn default() -> Self {
        Self {
            graded: false,
            outer_radius: DEFAULT_OUTER_RADIUS,
            membrane_thickness: DEFAULT_MEMBRANE_THICKNESS,
            sigma: 0.0,
            spontaneous_curvature: 0.0,
            particle: Particle::SPHERE,
        }
    }
}

/// A single particle's specification.
pub type SingleSpec = Spec<SingleOptions>;
/// A single particle's solved state.
pub type SingleState = State<Single>;

impl Spec<SingleOptions> {
    /// A uniform grid with the default truncation and neck floor.
    pub fn new(rho: f64, u: f64, points: usize) -> Self {
        Spec::with_options(rho, u, points, SingleOptions::default())
    }
}

/// The end of the first bound stretch from the pole: the contact point (r, z), or None if
/// the pole itself is unbound.
pub fn contact_point(shape: &Shape, rho: f64, particle: Particle) -> Option<(usize, (f64, f64))> {
    let centre = first_centre(particle);
    let d = |p: (f64, f64)| particle.distance(p.0, p.1 - centre);
    let pts = &shape.points;
    if pts.is_empty() || d(pts[0]) >= rho {
        return None;
    }
    for k in 1..pts.len() {
        let (d0, d1) = (d(pts[k - 1]), d(pts[k]));
        if d1 >= rho {
            let t = (rho - d0) / (d1 - d0);
            let (a, b) = (pts[k - 1], pts[k]);
            return Some((k - 1, (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1))));
        }
    }
    pts.last().map(|&p| (pts.len() - 1, p))
}

/// The grid for `layout` fitted to a shape: points split among the pieces and (when graded)
/// gathered at the shape's contact point.
pub fn fit(spec: &SingleSpec, layout: Layout, shape: &Shape) -> Result<Grid, SceneError> {
    let o = &spec.options;
    let gain = if o.graded { GRADING } else { 0.0 };
    let width = (CONTACT_WIDTH * spec.rho).max(MIN_CONTACT_WIDTH);
    let contact = contact_point(shape, spec.rho, o.particle).map(|(_, p)| p);
    let r_out = o.outer_radius;
    match layout {
        Layout::Cap => {
            if shape.max_angle() >= PI / 2.0 {
                let why = "the profile turns vertical: z(r) cannot describe it";
                return Err(SceneError::Shape(why.into()));
            }
            let rc = contact.map_or(0.0, |p| p.0);
            Ok(Grid {
                layout,
                intervals: vec![spec.points - 1],
                mappings: vec![Mapping::bump(rc / r_out, width / r_out, gain)],
                reach: Default::default(),
            })
        }
        Layout::Wrapped => {
            let (_, (rb, zb)) = shape
                .angle_point_after_steepest(FLARE_JUNCTION_ANGLE)
                .filter(|_| shape.max_angle() > FLARE_JUNCTION_ANGLE + WRAPPED_MIN_EXCESS)
                .ok_or_else(|| {
                    SceneError::Shape(
                        "the profile never turns steeper than 45°: use z(r) alone".into(),
                    )
                })?;
            fit_wrapped(spec, shape, r_out, (rb, zb), |za, span| {
                let zc = contact.map_or(0.5 * (za + zb), |p| p.1);
                Mapping::bump((zc - za) / span, width / span, gain)
            })
        }
    }
}

/// The polar angles of the cold starts: one that grows with u; under tension a partially
/// wrapped one; for a spheroid one wrapped as far as its tip's curvature allows.
fn cold_angles(spec: &SingleSpec) -> Vec<f64> {
    let mut angles = vec![cold_angle(spec.u)];
    if spec.options.sigma > 0.0 {
        angles.push(TENSION_COLD_ANGLE);
    }
    // A spheroid's tip binds from u = 2α² in the contact limit (its curvature is α): the
    // sphere's wrapping angle at u/α² is the start of a barely wrapped tip.
    let p = spec.options.particle;
    if !p.is_sphere() {
        angles.push(cold_angle(spec.u / (p.aspect * p.aspect)));
    }
    angles
}

/// The analytic start wrapped to the polar angle `th`: in the cap layout below
/// [`COLD_CAP_ANGLE`], else in the wrapped one.
fn start_at(spec: &SingleSpec, th: f64) -> Result<Start<Single>, SceneError> {
    let layout = match th < COLD_CAP_ANGLE {
        true => Layout::Cap,
        false => Layout::Wrapped,
    };
    let o = &spec.options;
    start_in(
        spec,
        layout,
        &cap_and_catenoid(th, o.outer_radius, o.particle),
    )
}

/// The deeply wrapped branch start of `spec` (polar angle [`DEEP_ANGLE`]): where a branch
/// search is wanted for that branch alone.
pub fn deep_start(spec: &SingleSpec) -> Result<Start<Single>, SceneError> {
    start_at(spec, DEEP_ANGLE)
}

/// The start vector of `model`: `shape` interpolated onto its grid.
fn initial(model: &Model<Single>, shape: &Shape) -> Result<Vec<f64>, SceneError> {
    let mut x = vec![0.0; model.nlp.num_vars()];
    let r_out = model.spec.options.outer_radius;
    match model.grid.layout {
        Layout::Cap => initial_cap(&model.pieces[0], shape, r_out, &mut x)?,
        Layout::Wrapped => {
            let fj = shape
                .angle_point_after_steepest(FLARE_JUNCTION_ANGLE)
                .ok_or_else(|| {
                    SceneError::Shape("the start shape never turns steeper than 45°".into())
                })?;
            initial_wrapped(&model.pieces, shape, r_out, fj, &mut x)?;
        }
    }
    Ok(x)
}

/// Whether two states of one point are one state (as the branch search tells them apart).
fn same_state(a: &SingleState, b: &SingleState) -> bool {
    let mark = |s: &SingleState| super::branches::Mark::of(s, &Single::observe(s));
    mark(a).same(&mark(b))
}

/// A start from `shape` in `layout`, on a grid fitted to it.
pub fn start_in(
    spec: &SingleSpec,
    layout: Layout,
    shape: &Shape,
) -> Result<Start<Single>, SceneError> {
    let model = Single::build(spec, &fit(spec, layout, shape)?);
    let x0 = initial(&model, shape)?;
    Ok(Start {
        label: format!("start from a shape in {}", layout.charts()),
        model,
        x0,
        multipliers: None,
    })
}

impl Scene for Single {
    type Options = SingleOptions;
    type Grid = Grid;
    const NAME: &'static str = "single";
    /// u = 2 is about half wrapped at every ρ: an easy state. From u = 6 on the particle is
    /// wrapped beyond x = 0.97 and the open branch ends from u ≈ 6.5 (ρ = 0.3): the
    /// continuation is the quicker way there and finds the end.
    const FALLBACK: Fallback = Fallback {
        u: 2.0,
        step: 0.25,
        follow_above: 6.0,
    };

    fn options(cfg: &Config) -> SingleOptions {
        let graded = cfg.grid.kind == GridKind::Graded;
        let (outer_radius, membrane_thickness) = (
            cfg.scene.outer_radius(cfg.model.effective_tension()),
            cfg.model.membrane_thickness(),
        );
        SingleOptions {
            graded,
            outer_radius,
            membrane_thickness,
            sigma: cfg.model.sigma(),
            spontaneous_curvature: cfg.model.spontaneous_curvature(),
            particle: cfg.model.particle(),
        }
    }

    /// One way for a sphere, whose wrapping grows continuously at finite ρ; both ways for a
    /// spheroid, where a branch barely bound at its tip and a deeply wrapped one coexist
    /// over a range of u (a sweep up stays on the first past where the second is lower).
    fn sweep(o: &SingleOptions) -> Sweep {
        match o.particle.is_sphere() {
            true => Sweep::OneWay,
            false => Sweep::BothWays,
        }
    }

    fn sigma(o: &SingleOptions) -> f64 {
        o.sigma
    }

    fn spontaneous_curvature(o: &SingleOptions) -> f64 {
        o.spontaneous_curvature
    }

    fn particle(o: &SingleOptions) -> Particle {
        o.particle
    }

    fn membrane_thickness(o: &SingleOptions) -> f64 {
        o.membrane_thickness
    }

    fn min_points(_: &SingleOptions) -> usize {
        MIN_POINTS_SINGLE
    }

    fn build(spec: &SingleSpec, grid: &Grid) -> Model<Single> {
        let r_out = spec.options.outer_radius;
        let (pieces, nvars) = match grid.layout {
            Layout::Cap => {
                let n = grid.intervals[0];
                (vec![cap_piece(n, grid.mappings[0], r_out)], n + 1)
            }
            Layout::Wrapped => wrapped_pieces(grid, r_out),
        };
        let energy = NodeEnergy {
            adhesion: Adhesion {
                u: spec.u,
                rho: spec.rho,
                particle: spec.options.particle,
                centres: vec![first_centre(spec.options.particle)],
                images: Vec::new(),
            },
            tension: Tension::of(spec.options.sigma, true),
            spontaneous: Spontaneous::of(spec.options.spontaneous_curvature, true),
            part: Part::Total,
        };
        let mut prob = Problem::new(nvars);
        let rho = spec.rho;
        let p = spec.options.particle;
        let clearances = |_: usize| vec![(String::new(), clearance(rho, p, first_centre(p), None))];
        let terms = ProfileTerms {
            layout: grid.layout,
            energy: &energy,
            membrane_thickness: spec.options.membrane_thickness,
            r_out,
            clearances: &clearances,
        };
        terms.add(&mut prob, &pieces);
        let spacings = Vec::new();
        Model::new(spec, grid, prob, pieces, energy, spacings)
    }

    fn refit(model: &Model<Single>, solution: &Solution, how: Fit) -> Option<Start<Single>> {
        let sh = super::shape::Shape::of_pieces(&model.pieces, &solution.x);
        refit_start(model, fit(&model.spec, model.grid.layout, &sh), how, |m| {
            initial(m, &sh)
        })
    }

    /// A uniform coarse grid: grading needs the contact line it is looking for.
    fn coarse(spec: &SingleSpec) -> Option<SingleSpec> {
        let mut c = spec.with_points(coarse_points(spec.points, COARSE_POINTS)?);
        c.options.graded = false;
        Some(c)
    }

    /// The particle's surface up to a polar angle that grows with u, joined tangentially
    /// to a catenoid; under tension also a partially wrapped cap (tension keeps wrapping
    /// partial over a range of u, where the deep start finds a metastable state); for a
    /// spheroid also a cap wrapped as far as its tip's curvature allows.
    fn cold_starts(spec: &SingleSpec) -> Vec<Result<Start<Single>, SceneError>> {
        cold_angles(spec)
            .into_iter()
            .map(|th| start_at(spec, th))
            .collect()
    }

    /// The cold starts and one half wrapped and one deeply wrapped cap, each branch's
    /// start (the angles of the others left out where a cold start is as near).
    fn branch_starts(spec: &SingleSpec) -> Vec<Result<Start<Single>, SceneError>> {
        let mut angles = cold_angles(spec);
        for th in [PARTIAL_ANGLE, DEEP_ANGLE] {
            if angles.iter().all(|a| (a - th).abs() > SAME_START_ANGLE) {
                angles.push(th);
            }
        }
        angles.into_iter().map(|th| start_at(spec, th)).collect()
    }

    fn same_grid(prev: &SingleSpec, next: &SingleSpec) -> bool {
        let (a, b) = (&prev.options, &next.options);
        prev.points == next.points && a.graded == b.graded && a.outer_radius == b.outer_radius
    }

    fn start_like(spec: &SingleSpec, prev: &SingleState) -> Result<Start<Single>, SceneError> {
        start_in(spec, prev.model.grid.layout, &prev.shape())
    }

    /// The cap layout's shape in the wrapped layout where it is steeper than
    /// [`SWITCH_TO_CAP`], the wrapped one's in the cap layout where it is never steeper than
    /// [`SWITCH_TO_WRAPPED`] (other shapes the other layout cannot hold).
    fn start_in_other_charts(
        spec: &SingleSpec,
        prev: &SingleState,
    ) -> Option<Result<Start<Single>, SceneError>> {
        let shape = prev.shape();
        let other = match prev.model.grid.layout {
            Layout::Cap if shape.max_angle() > SWITCH_TO_CAP => Layout::Wrapped,
            Layout::Wrapped if shape.max_angle() < SWITCH_TO_WRAPPED => Layout::Cap,
            _ => return None,
        };
        Some(start_in(spec, other, &shape))
    }

    /// A warm step; if it does not converge, again from the neighbour's shape on a fresh
    /// grid; if it leaves the physical branch, in [`SUBSTEPS`] sub-steps; then in the charts
    /// the state needs.
    fn step(
        spec: &SingleSpec,
        settings: &Settings,
        prev: &SingleState,
    ) -> Result<SingleState, SceneError> {
        let mut best = warm(spec, settings, prev)?;
        if !best.converged() {
            let retry = Self::start_like(spec, prev)?;
            best = better(best, drive::solve(settings, retry)?);
        }
        if !best.is_physical()
            && prev.is_physical()
            && let Some(sub) = substeps(spec, settings, prev, SUBSTEPS)
        {
            best = better(best, sub);
        }
        Ok(Self::choose_charts(spec, settings, best))
    }

    /// A z(r) solution that turns steeper than [`SWITCH_TO_WRAPPED`] is re-solved in the
    /// wrapped layout, a wrapped one never steeper than [`SWITCH_TO_CAP`] in z(r) alone; the
    /// better state wins, except over a state its own layout cannot fit (it sits on a grid
    /// split for another shape): that one is replaced where the other layout reaches the
    /// same state, whatever the energies. (At ρ = 0.1, u = 3, σ̃ = 1.3 on 500 points the
    /// wrapped layout, its junction slid to a profile never steeper than 47°, held −7.7790,
    /// z(r) −7.7358, and the converged value is −7.7355.)
    fn choose_charts(spec: &SingleSpec, settings: &Settings, best: SingleState) -> SingleState {
        let shape = best.shape();
        let layout = best.model.grid.layout;
        let other = match layout {
            Layout::Cap if shape.max_angle() > SWITCH_TO_WRAPPED => Layout::Wrapped,
            Layout::Wrapped if shape.max_angle() < SWITCH_TO_CAP => Layout::Cap,
            _ => return best,
        };
        let misfit = fit(spec, layout, &shape).is_err();
        match start_in(spec, other, &shape).and_then(|s| drive::solve(settings, s)) {
            Ok(mut alt) => {
                alt.path
                    .insert(0, format!("switch charts from {}", layout.charts()));
                let holds = alt.verdict().rank() <= best.verdict().rank();
                match misfit && holds && same_state(&alt, &best) {
                    true => alt,
                    false => better(best, alt),
                }
            }
            Err(_) => best,
        }
    }

    fn observe(state: &SingleState) -> Observed {
        let m = &state.model;
        let obs = observe(&m.pieces, &m.energy, &state.solution.x);
        Observed::of_profile(obs, m.grid.layout.charts())
    }
}
