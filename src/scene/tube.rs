//! Scene `tube`: the central particle of a long periodic tube (model.md, scene 2). Particles
//! (spheres of radius 1, or spheroids with their long axis along the tube) sit at z = kL;
//! one period is symmetric about the particle, so half a period, z ∈ [0, L/2], in chart 1
//! describes it: r(z) with r′(0) = r′(L/2) = 0 by mirror ghosts. The spacing L is a
//! variable (L/2 is the piece's end) with the hard-core bound L ≥ 2a (2R for spheres), or
//! free down to L = a, or pinned; the adhesion includes every image particle whose potential
//! can reach the half period at the smallest L the bound allows. Energy per particle =
//! energy of one period.

use super::curve::{
    Adhesion, CLEARANCE_DEPTH, Chart, Clearance, Locals, MAX_CHART_SLOPE, NodeEnergy, Part, Piece,
    SlopeLimit, Spontaneous, Src, Tension,
};
use super::profile::coarse_points;
use super::roles::{Problem, Role};
use super::spacing::{Spacing, contact};
use super::{
    BranchKind, Fallback, Held, Model, PinnedEnvelope, Scene, SceneError, SpacingVar, Spec, Start,
    State, Sweep,
};
use crate::config::{Config, DEFAULT_MEMBRANE_THICKNESS, MIN_POINTS};
use crate::mesh::Mapping;
use crate::nlp::{ConstraintKind, LocalTerm, Scalar};
use crate::physics::{Particle, Repulsion};
use crate::scene::observe::{DensitySample, Observed, bound_fraction};
use num_dual::Dual64;
use serde::Serialize;
use std::sync::Arc;

/// The fewest points of the tube's coarse grid (nested iteration): refined from 250 onto
/// 1000 points a state diverged at ρ = 0.005 and 0.01 (u = 3) and 0.02 (u = 4), and the
/// solve fell back on the analytic starts (0.37–0.85 s in all, where the 1000 points' own
/// starts take 0.09 s at ρ = 0.01); from 500 onto 2000 it converged at every ρ = 0.0025 …
/// 0.1, u = 2 … 4 tried.
const TUBE_COARSE_POINTS: usize = 500;

/// The tube.
pub struct Tube;

/// What a tube state has besides (ρ, u, points on the half period).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TubeOptions {
    /// The bilayer thickness: the smallest radius of the tube (the necks' floor).
    pub membrane_thickness: f64,
    /// Spacing free (L ≥ 2a) or pinned.
    pub spacing: Spacing,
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
    /// The pair repulsion between neighbouring particles (None: none; left out of the
    /// options' identity then).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub repulsion: Option<Repulsion>,
}

impl Default for TubeOptions {
    fn default() -> Self {
        Self {
            membrane_thickness: DEFAULT_MEMBRANE_THICKNESS,
            spacing: Spacing::Free,
            sigma: 0.0,
            spontaneous_curvature: 0.0,
            particle: Particle::SPHERE,
            repulsion: None,
        }
    }
}

/// A tube's specification.
pub type TubeSpec = Spec<TubeOptions>;
/// A tube's solved state.
pub type TubeState = State<Tube>;

impl Spec<TubeOptions> {
    /// L free with the hard-sphere bound, the default neck floor.
    pub fn new(rho: f64, u: f64, points: usize) -> Self {
        Spec::with_options(rho, u, points, TubeOptions::default())
    }
}

/// The Morse potential is below 1e-9 u beyond this many ρ (model.md): particles farther
/// from the membrane need not be modelled.
pub const RANGE_IN_RHO: f64 = 20.0;

/// The image particles (multiples k of L, k ≠ 0, ascending) that come within
/// [`RANGE_IN_RHO`]·ρ of the half period z ∈ [0, L/2] when L is `shortest`; the set is taken
/// at most at the contact spacing 2a, so that spacings pinned above it keep the images of
/// contact.
pub fn images(rho: f64, shortest: f64, particle: Particle) -> Vec<f64> {
    let l = shortest.min(contact(particle));
    let (reach, a) = (RANGE_IN_RHO * rho, particle.half_length());
    // Nearest distance in z from z ∈ [0, L/2] to the tip of the particle at kL.
    let distance = |k: f64| {
        if k > 0.0 {
            (k - 0.5) * l - a
        } else {
            -k * l - a
        }
    };
    let kmax = ((reach + a) / l + 1.0).ceil() as i64;
    (-kmax..=kmax)
        .filter(|&k| k != 0)
        .map(|k| k as f64)
        .filter(|&k| distance(k) < reach)
        .collect()
}

/// The start vector of `model` from a half-period profile r(z) on [0, L/2].
fn initial(model: &Model<Tube>, half: f64, mut r: impl FnMut(f64) -> f64) -> Vec<f64> {
    let pc = &model.pieces[0];
    let floor = model.spec.options.membrane_thickness;
    let mut x: Vec<f64> = (0..=pc.n())
        .map(|i| r(pc.map_at(i).0 * half).max(floor))
        .collect();
    x.push(half);
    x
}

/// The particle's surface up to the contact at θ (past its equator, θ > π/2), then the
/// catenoid neck that leaves it tangentially (its neck at z = L/2): returns L/2 and r(z).
pub fn surface_and_neck(theta: f64, particle: Particle) -> (f64, impl Fn(f64) -> f64) {
    let zc = particle.point(theta).1;
    let n = particle.tangent_neck(theta);
    let half = zc - n * particle.slope(theta).asinh();
    let r = move |z: f64| match z <= zc {
        true => particle.radius_at(z),
        false => n * ((z - half) / n).cosh(),
    };
    (half, r)
}

/// The contact height, as a fraction of a, up to which the tangent family's L/2 rises (it
/// falls beyond: from 0.83 for a sphere, later for spheroids).
const TANGENT_FAMILY_PEAK: f64 = 0.82;
/// Bisection steps for the tangent start (2⁻⁶⁰: to round-off).
const BISECTIONS: usize = 60;
/// Beyond the tangent family: the surface up to this height (a fraction of a), then a
/// Hermite arc.
const WIDE_CONTACT: f64 = 0.8;

/// The parameter θ of the surface point at height s·a above the centre.
fn at_height(s: f64) -> f64 {
    (-s).acos()
}

/// A start's half-period profile r(z).
type Profile = Box<dyn Fn(f64) -> f64>;

/// Where the tangent family's deep side ends, as a fraction of a: its neck is then
/// 1 − 0.999² ≈ 0.002R for a sphere, below every membrane thickness modelled (the start is
/// clamped onto the thickness), its L/2 within 0.7% of a.
const DEEPEST_CONTACT: f64 = 0.999;

/// The contact height s (a fraction of a) in [lo, hi] at which the tangent family closes
/// the period at L/2 = `half`, by bisection (L/2 rising in s on the family's shallow side,
/// falling on its deep side); None where `half` lies outside the family's L/2 over [lo, hi].
fn tangent_contact(half: f64, lo: f64, hi: f64, particle: Particle) -> Option<f64> {
    let reach = |s: f64| surface_and_neck(at_height(s), particle).0;
    let (a, b) = (reach(lo), reach(hi));
    if half < a.min(b) || half > a.max(b) {
        return None;
    }
    let rising = b > a;
    let (mut lo, mut hi) = (lo, hi);
    for _ in 0..BISECTIONS {
        let mid = 0.5 * (lo + hi);
        match (reach(mid) < half) == rising {
            true => lo = mid,
            false => hi = mid,
        }
    }
    Some(0.5 * (lo + hi))
}

/// A start closing the period at L/2 = `half` on the tangent family's deep side: the
/// surface up to the higher contact whose tangent catenoid neck closes there (a sphere at
/// L = 2.05R: contact at 0.995R, neck 0.01R). The pinned spacings near contact have a deep
/// branch besides the shallow one (model.md, "Two tube branches"), which only this start
/// reaches; None beyond the family's peak (L/2 ≈ 1.2 for a sphere) or below its deep end.
pub fn deep_start_profile(half: f64, particle: Particle) -> Option<Profile> {
    let s = tangent_contact(half, TANGENT_FAMILY_PEAK, DEEPEST_CONTACT, particle)?;
    let (_, r) = surface_and_neck(at_height(s), particle);
    Some(Box::new(r))
}

/// A start closing the period at L/2 = `half`: the tangent surface-and-neck profile on the
/// family's shallow side when one reaches that far (L/2 up to ≈ 1.2 for a sphere), else the
/// surface up to z_c = 0.8a joined in value to the catenoid with its neck at L/2 (a wider
/// spacing than any tangent neck reaches).
pub fn start_profile(half: f64, particle: Particle) -> Profile {
    if let Some(s) = tangent_contact(half, 0.0, TANGENT_FAMILY_PEAK, particle) {
        let (_, r) = surface_and_neck(at_height(s), particle);
        return Box::new(r);
    }
    // The surface up to z_c, then a cubic Hermite arc leaving it tangentially and arriving
    // flat at the neck (radius r_c/2) at L/2: smooth, if not a minimiser.
    let theta = at_height(WIDE_CONTACT);
    let (rc, zc) = particle.point(theta);
    let slope = particle.slope(theta);
    let neck = 0.5 * rc;
    let len = half - zc;
    Box::new(move |z: f64| {
        if z <= zc {
            particle.radius_at(z)
        } else {
            let t = ((z - zc) / len).min(1.0);
            let (t2, t3) = (t * t, t * t * t);
            (2.0 * t3 - 3.0 * t2 + 1.0) * rc
                + (t3 - 2.0 * t2 + t) * len * slope
                + (-2.0 * t3 + 3.0 * t2) * neck
        }
    })
}

/// The half period `half` (from z = 0 up) extended to the whole period: its mirror image
/// (`flip`) reversed, then `half` without its first entry (the mirror's last).
fn mirrored<T: Copy>(half: &[T], flip: impl Fn(&T) -> T) -> Vec<T> {
    let mut period: Vec<T> = half.iter().rev().map(flip).collect();
    period.extend(half.iter().skip(1).copied());
    period
}

/// A period's profile repeated `periods` times along the axis, centred on the middle one
/// (L the period).
pub fn repeat_periods(profile: &[(f64, f64)], l: f64, periods: usize) -> Vec<(f64, f64)> {
    (0..periods)
        .flat_map(|k| {
            let shift = (k as f64 - (periods - 1) as f64 / 2.0) * l;
            profile.iter().map(move |&(r, z)| (r, z + shift))
        })
        .collect()
}

/// A tube state wrapped to this fraction or more…
/// (model.md, "Two tube branches", told apart by shape: at a pinned L both have the same
/// spacing). Measured at u = 3: where the two coexist at one pinned L the shallow state
/// has x ≤ 0.802 (ρ = 0.01, L = 2.2R) and the deep one x ≥ 0.893 (ρ = 0.01, L = 2.5R); the
/// one state at ρ = 0.1 stays at x ≤ 0.824 for every L.
pub const TUBE_DEEP_FRACTION: f64 = 0.85;
/// …with its neck narrower than this (R) is deeply wrapped, any other shallow: the deep
/// states measured have necks ≤ 0.46R (spheres, ρ = 0.1, u = 4) and ≤ 0.45R (spheroids past
/// contact), while spheroids held at contact, 85–90% wrapped along their sides, keep necks
/// of 0.59–0.65R between the tips.
pub const TUBE_DEEP_NECK: f64 = 0.5;

/// The pair repulsion per particle of the periodic row, in the half period hl = L/2.
#[derive(Clone)]
struct RowRepulsion {
    rep: Repulsion,
    /// Neighbours counted on each side.
    neighbours: usize,
    /// The spacing at which the particles touch, 2a.
    contact: f64,
}

impl LocalTerm for RowRepulsion {
    type Param = ();
    fn eval<D: Scalar>(&self, x: &[D], _: &()) -> D {
        self.rep
            .per_particle(x[0] * 2.0, self.neighbours, self.contact)
    }
}

/// The repulsion term of a tube spec: neighbours within range of the shortest spacing.
fn row_repulsion(spec: &TubeSpec) -> Option<RowRepulsion> {
    let (rep, p) = (spec.options.repulsion?, spec.options.particle);
    let contact = contact(p);
    let neighbours = rep.neighbours(spec.options.spacing.shortest(p), contact);
    Some(RowRepulsion {
        rep,
        neighbours,
        contact,
    })
}

/// Add the tube's energy and constraints: both halves of the period in every node's
/// weight; clearance from the central particle and its neighbour; the slope limit; radii
/// above the neck floor; the bounds of L/2.
fn add_terms(prob: &mut Problem, spec: &TubeSpec, piece: &Piece, energy: &NodeEnergy, hl: usize) {
    let n = piece.n();
    let inst = (0..=n)
        .map(|i| {
            let mut loc = Locals::default();
            let g = piece.geom(i, &mut loc);
            (loc.vars, (g, 2.0 * piece.weight(i)))
        })
        .collect();
    prob.nlp.add_local_objective(energy.clone(), inst);
    let ineq = ConstraintKind::Inequality;
    for (name, image) in [
        ("clearance.central", None),
        ("clearance.neighbour", Some(1.0)),
    ] {
        let rows = (0..=n)
            .map(|i| {
                let mut loc = Locals::default();
                let g = piece.geom_value(i, &mut loc);
                (loc.vars, g)
            })
            .collect();
        let d_min = -CLEARANCE_DEPTH * spec.rho;
        let term = Clearance {
            particle: spec.options.particle,
            centre: 0.0,
            d_min,
            image,
            moving: None,
        };
        prob.constrain(Role::Clearance, name, ineq, term, rows);
    }
    let lim = SlopeLimit {
        max_slope: MAX_CHART_SLOPE,
    };
    prob.constrain(Role::SlopeLimit, "slope", ineq, lim, piece.slope_rows());
    let family: Arc<str> = "r".into();
    for i in 0..=n {
        prob.bound(
            i,
            spec.options.membrane_thickness,
            f64::INFINITY,
            Role::NeckFloor,
        );
        prob.nlp
            .set_indexed_name(i, &family, i)
            .set_metric(i, 2.0 * piece.weight(i));
    }
    let (lo, hi, role, name) = spec.options.spacing.bounds(spec.options.particle);
    prob.bound(hl, lo / 2.0, hi / 2.0, role);
    prob.nlp.set_name(hl, name);
}

impl Scene for Tube {
    const NAME: &'static str = "tube";
    /// At u = 2 both branches meet the hard-sphere bound.
    const FALLBACK: Fallback = Fallback {
        u: 2.0,
        step: 0.1,
        follow_above: f64::INFINITY,
    };
    type Options = TubeOptions;
    /// A uniform grid of `points` on the half period: nothing to store.
    type Grid = ();

    /// The tube has two branches a one-way sweep can miss (model.md).
    fn sweep(_: &TubeOptions) -> Sweep {
        Sweep::BothWays
    }

    fn fits_shells(o: &TubeOptions, shell: f64) -> bool {
        o.spacing.fits_shells(shell)
    }

    /// Per particle: the row's repulsion at the pinned L and its derivative.
    fn pinned_envelope(o: &TubeOptions) -> Option<PinnedEnvelope> {
        let Spacing::Pinned(l) = o.spacing else {
            return None;
        };
        let touch = contact(o.particle);
        let (repulsion, de_dl) = o.repulsion.map_or((0.0, 0.0), |rep| {
            let e = rep.per_particle(
                Dual64::from(l).derivative(),
                rep.neighbours(l, touch),
                touch,
            );
            (e.re, e.eps)
        });
        Some(PinnedEnvelope {
            spacing: l,
            repulsion,
            de_dl,
        })
    }

    fn options(cfg: &Config) -> TubeOptions {
        TubeOptions {
            membrane_thickness: cfg.model.membrane_thickness(),
            spacing: Spacing::of(cfg),
            sigma: cfg.model.sigma(),
            spontaneous_curvature: cfg.model.spontaneous_curvature(),
            repulsion: cfg.model.repulsion(),
            particle: cfg.model.particle(),
        }
    }

    fn sigma(o: &TubeOptions) -> f64 {
        o.sigma
    }

    fn spontaneous_curvature(o: &TubeOptions) -> f64 {
        o.spontaneous_curvature
    }

    fn particle(o: &TubeOptions) -> Particle {
        o.particle
    }

    fn membrane_thickness(o: &TubeOptions) -> f64 {
        o.membrane_thickness
    }

    fn repulsion(o: &TubeOptions) -> Option<Repulsion> {
        o.repulsion
    }

    fn min_points(_: &TubeOptions) -> usize {
        MIN_POINTS
    }

    fn build(spec: &TubeSpec, _: &()) -> Model<Tube> {
        let n = spec.points - 1;
        let hl = n + 1;
        let free: Vec<Src> = (0..=n).map(Src::Var).collect();
        let piece = Piece::new(
            Chart::RofZ,
            free,
            Src::Const(0.0),
            Src::Var(hl),
            Mapping::Uniform,
        )
        .with_ghosts(Some(Src::Var(1)), Some(Src::Var(n - 1)))
        .with_spacing(hl, 2.0);
        let p = spec.options.particle;
        let images = images(spec.rho, spec.options.spacing.shortest(p), p);
        let energy = NodeEnergy {
            adhesion: Adhesion {
                u: spec.u,
                rho: spec.rho,
                particle: p,
                centres: vec![0.0],
                images,
            },
            tension: Tension::of(spec.options.sigma, false),
            spontaneous: Spontaneous::of(spec.options.spontaneous_curvature, false),
            part: Part::Total,
        };
        let mut prob = Problem::new(n + 2);
        add_terms(&mut prob, spec, &piece, &energy, hl);
        if let Some(term) = row_repulsion(spec) {
            prob.nlp.add_local_objective(term, vec![(vec![hl], ())]);
        }
        let spacings = vec![SpacingVar {
            var: hl,
            factor: 2.0,
        }];
        Model::new(spec, &(), prob, vec![piece], energy, spacings)
    }

    /// A cold solve on a fine grid starts from a coarse solution (nested iteration): at
    /// small ρ the analytic starts diverge on 2000 points where they converge on 500
    /// (ρ = 0.0025, u = 3).
    fn coarse(spec: &TubeSpec) -> Option<TubeSpec> {
        Some(spec.with_points(coarse_points(spec.points, TUBE_COARSE_POINTS)?))
    }

    /// None: the branch starts are solved on the point's own grid, since a coarse grid
    /// loses branches (ρ = 0.1, u = 2.4, L pinned at 2.05: the tight-neck state, 5.2 above
    /// the shallow one, exists on 1000 points, and its start reaches none on 250). Where
    /// no start reaches a physical state, the search's cold solve nests.
    fn coarse_for_branches(_spec: &TubeSpec) -> Option<TubeSpec> {
        None
    }

    /// A touching state (L = 2a) and a deeply wrapped one (L ≈ 2a + 0.35R); at a pinned L
    /// a shallow and, where the tangent family reaches L/2 on its deep side, a deep one.
    fn cold_starts(spec: &TubeSpec) -> Vec<Result<Start<Tube>, SceneError>> {
        let p = spec.options.particle;
        let mut profiles: Vec<(f64, String, Profile)> = (spec.options.spacing)
            .starts(p)
            .into_iter()
            .map(|(l, label)| (l, label, start_profile(0.5 * l, p)))
            .collect();
        if let Spacing::Pinned(l) = spec.options.spacing {
            let deep = deep_start_profile(0.5 * l, p);
            let label = "deeply wrapped start at the pinned spacing";
            profiles.extend(deep.map(|r| (l, label.to_string(), r)));
        }
        let start = |(l, label, r): (f64, String, Profile)| {
            let model = Tube::build(spec, &());
            let x0 = initial(&model, 0.5 * l, r);
            Ok(Start {
                label,
                model,
                x0,
                multipliers: None,
            })
        };
        profiles.into_iter().map(start).collect()
    }

    fn same_grid(prev: &TubeSpec, next: &TubeSpec) -> bool {
        prev.points == next.points
    }

    fn start_like(spec: &TubeSpec, prev: &TubeState) -> Result<Start<Tube>, SceneError> {
        let sh = prev.shape();
        let half = 0.5 * prev.spacings()[0];
        let model = Tube::build(spec, &());
        // (Each node's crossing searched from the last one's segment: the nodes' z rise from
        // the shape's start, so their first crossings do too; see `profile::initial_cap`.)
        let mut from = 0;
        let x0 = initial(&model, half, |z| match sh.crossing(1, z, from) {
            Some((k, _, r)) => {
                from = k;
                r
            }
            None => 1.0,
        });
        let label = "continued on a new grid".into();
        Ok(Start {
            label,
            model,
            x0,
            multipliers: None,
        })
    }

    /// Shallow or deep by the shape: the wrapped fraction and the neck
    /// ([`TUBE_DEEP_FRACTION`], [`TUBE_DEEP_NECK`]), not by L (a pinned L holds both); a
    /// tight neck is its own.
    fn branch(state: &TubeState, observed: &Observed) -> BranchKind {
        let neck = observed.neck_radius.unwrap_or(0.0);
        let deep = observed.wrapped_fraction >= TUBE_DEEP_FRACTION && neck < TUBE_DEEP_NECK;
        match (state.tight_neck(), deep) {
            (true, _) => BranchKind::TightNeck,
            (false, false) => BranchKind::Shallow,
            (false, true) => BranchKind::Deep,
        }
    }

    fn observe(state: &TubeState) -> Observed {
        let (x, m) = (&state.solution.x, &state.model);
        let pc = &m.pieces[0];
        let (l, held) = (state.spacings()[0], state.spacing_holds()[0]);
        let (mut be, mut ad, mut te) = (0.0, 0.0, 0.0);
        let (mut half, mut dens) = (Vec::new(), Vec::new());
        for i in 0..=pc.n() {
            let p = pc.point(x, i);
            let (b, a) = m
                .energy
                .densities(p, pc.spacing_value(x), pc.centre_values(x));
            let t = m.energy.tension.map_or(0.0, |t| t.density(p));
            be += 2.0 * b * pc.weight(i);
            ad += 2.0 * a * pc.weight(i);
            te += 2.0 * t * pc.weight(i);
            half.push((p.r, p.z));
            let (e_be, e_ad) = (b / p.zs, a / p.zs);
            dens.push(DensitySample {
                z: p.z,
                e_be,
                e_ad,
                e: (a + b + t) / p.zs,
            });
        }
        // One period, z ∈ [−L/2, L/2], by mirroring.
        let period = mirrored(&half, |&(r, z)| (r, -z));
        let densities = mirrored(&dens, |d| DensitySample { z: -d.z, ..*d });
        let repulsion =
            row_repulsion(&m.spec).map_or(0.0, |t| t.rep.per_particle(l, t.neighbours, t.contact));
        Observed {
            bending: be,
            adhesion: ad,
            tension: te,
            repulsion,
            wrapped_fraction: bound_fraction(
                &period,
                0.0,
                m.spec.rho,
                m.spec.u,
                m.spec.options.particle,
            ),
            profile: period,
            contact_angle: None,
            neck_radius: half.last().map(|p| p.0),
            charts: "r(z)".into(),
            spacing: Some(l),
            de_dl: held.map(|h| h.de_dl),
            contact_force: held.and_then(Held::contact_force),
            chain: None,
            densities,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn images_in_range_follow_the_shortest_spacing() {
        // ρ = 0.1 reaches 2R: at contact the two neighbours; at L = R also the particles two
        // and three periods up (surfaces 0.5 and 1.5 from the half period) and two down (1).
        let s = Particle::SPHERE;
        assert_eq!(images(0.1, 2.0, s), vec![-1.0, 1.0]);
        assert_eq!(images(0.1, 1.0, s), vec![-2.0, -1.0, 1.0, 2.0, 3.0]);
        // A spacing pinned wider keeps the images of contact.
        assert_eq!(images(0.1, 3.0, s), images(0.1, 2.0, s));
        // Spheroids touching at 2a = 4R: the tip above reaches the half period's end, the
        // one below (at z = −2) stays 20ρ from it.
        assert_eq!(images(0.1, 4.0, Particle::spheroid(2.0)), vec![1.0]);
        assert_eq!(images(0.11, 4.0, Particle::spheroid(2.0)), vec![-1.0, 1.0]);
    }
}
