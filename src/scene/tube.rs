//! Scene `tube`: the central particle of a long periodic tube (model.md, scene 2). Particles
//! of radius 1 sit at z = kL; one period is symmetric about the particle, so half a period,
//! z ∈ [0, L/2], in chart 1 describes it: r(z) with r′(0) = r′(L/2) = 0 by mirror ghosts.
//! The spacing L is a variable (L/2 is the piece's end) with the hard-sphere bound L ≥ 2R,
//! or free down to L = R, or pinned; the adhesion includes every image particle whose
//! potential can reach the half period at the smallest L the bound allows. Energy per
//! particle = energy of one period.

use super::curve::{
    Adhesion, CLEARANCE_DEPTH, Chart, Clearance, Locals, MAX_CHART_SLOPE, NodeEnergy, Part, Piece,
    SlopeLimit, Src, Tension,
};
use super::roles::{Problem, Role};
use super::spacing::{CONTACT, Spacing};
use super::{Fallback, Model, Scene, SceneError, SpacingVar, Spec, Start, State, Sweep};
use crate::config::{Config, DEFAULT_MEMBRANE_THICKNESS, MIN_POINTS};
use crate::mesh::Mapping;
use crate::nlp::{ConstraintKind, LocalTerm, Scalar};
use crate::observe::{DensitySample, Observed, wrapped_fraction};
use crate::physics::Repulsion;
use serde::{Deserialize, Serialize};

/// The tube.
pub struct Tube;

/// What a tube state has besides (ρ, u, points on the half period).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TubeOptions {
    /// The bilayer thickness: the smallest radius of the tube (the necks' floor).
    pub membrane_thickness: f64,
    pub spacing: Spacing,
    /// The membrane tension σ̃ = σR²/κ (0: tensionless; left out of the options' identity
    /// then, so tensionless states keep theirs).
    #[serde(skip_serializing_if = "crate::scene::is_zero")]
    pub sigma: f64,
    /// The pair repulsion between neighbouring particles (None: none; left out of the
    /// options' identity then).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub repulsion: Option<Repulsion>,
}

impl Default for TubeOptions {
    fn default() -> Self {
        Self {
            membrane_thickness: DEFAULT_MEMBRANE_THICKNESS,
            spacing: Spacing::Free { hard_sphere: true },
            sigma: 0.0,
            repulsion: None,
        }
    }
}

pub type TubeSpec = Spec<TubeOptions>;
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
/// at most at the contact spacing 2R, so that spacings pinned above it keep the images of
/// contact.
pub fn images(rho: f64, shortest: f64) -> Vec<f64> {
    let l = shortest.min(CONTACT);
    let reach = RANGE_IN_RHO * rho;
    // Nearest distance from z ∈ [0, L/2] to the surface of the particle at kL.
    let distance = |k: f64| {
        if k > 0.0 {
            (k - 0.5) * l - 1.0
        } else {
            -k * l - 1.0
        }
    };
    let kmax = ((reach + 1.0) / l + 1.0).ceil() as i64;
    (-kmax..=kmax)
        .filter(|&k| k != 0)
        .map(|k| k as f64)
        .filter(|&k| distance(k) < reach)
        .collect()
}

/// The start vector of `model` from a half-period profile r(z) on [0, L/2].
fn initial(model: &Model<Tube>, half: f64, r: impl Fn(f64) -> f64) -> Vec<f64> {
    let pc = &model.pieces[0];
    let floor = model.spec.options.membrane_thickness;
    let mut x: Vec<f64> = (0..=pc.n())
        .map(|i| r(pc.map_at(i).0 * half).max(floor))
        .collect();
    x.push(half);
    x
}

/// The particle's surface up to height z_c, then the catenoid neck that leaves it
/// tangentially (neck radius r_c² at z = L/2): returns L/2 and r(z).
pub fn sphere_and_neck(zc: f64) -> (f64, impl Fn(f64) -> f64) {
    let rc = (1.0 - zc * zc).sqrt();
    let a = rc * rc;
    let half = zc + a * (zc / rc).asinh();
    let r = move |z: f64| {
        if z <= zc {
            (1.0 - z * z).max(0.0).sqrt()
        } else {
            a * ((z - half) / a).cosh()
        }
    };
    (half, r)
}

/// The height of contact up to which the tangent family's L/2 rises (it falls beyond).
const TANGENT_FAMILY_PEAK: f64 = 0.82;
/// Bisection steps for the tangent start (2⁻⁶⁰: to round-off).
const BISECTIONS: usize = 60;
/// Beyond the tangent family: the sphere up to this height, then a Hermite arc.
const WIDE_CONTACT: f64 = 0.8;

/// A start closing the period at L/2 = `half`: the tangent sphere-and-neck profile when one
/// reaches that far (L/2 up to ≈ 1.2), else the sphere up to z_c = 0.8 joined in value to
/// the catenoid with its neck at L/2 (a wider spacing than any tangent neck reaches).
pub fn start_profile(half: f64) -> Box<dyn Fn(f64) -> f64> {
    let (mut lo, mut hi) = (0.0, TANGENT_FAMILY_PEAK);
    if sphere_and_neck(hi).0 >= half {
        for _ in 0..BISECTIONS {
            let mid = 0.5 * (lo + hi);
            if sphere_and_neck(mid).0 < half {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let (_, r) = sphere_and_neck(0.5 * (lo + hi));
        return Box::new(r);
    }
    // The sphere up to z_c, then a cubic Hermite arc leaving it tangentially and arriving
    // flat at the neck (radius r_c/2) at L/2: smooth, if not a minimiser.
    let zc = WIDE_CONTACT;
    let rc = (1.0 - zc * zc).sqrt();
    let slope = -zc / rc;
    let neck = 0.5 * rc;
    let len = half - zc;
    Box::new(move |z: f64| {
        if z <= zc {
            (1.0 - z * z).max(0.0).sqrt()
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

/// Which family of states a tube state belongs to (model.md, "Two tube branches").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Branch {
    /// Near L = 2R: particles in contact or nearly.
    Shallow,
    /// Deeply wrapped, L ≈ 2.3–2.4R.
    Deep,
}

/// Spacings below this are the shallow branch.
pub const BRANCH_SPLIT: f64 = 2.15;

impl Branch {
    /// Its name in tables.
    pub fn name(self) -> &'static str {
        match self {
            Branch::Shallow => "shallow",
            Branch::Deep => "deep",
        }
    }

    pub fn of(spacing: f64) -> Self {
        if spacing < BRANCH_SPLIT {
            Branch::Shallow
        } else {
            Branch::Deep
        }
    }
}

/// The pair repulsion per particle of the periodic row, in the half period hl = L/2.
#[derive(Clone)]
struct RowRepulsion {
    rep: Repulsion,
    /// Neighbours counted on each side.
    neighbours: usize,
}

impl LocalTerm for RowRepulsion {
    type Param = ();
    fn eval<D: Scalar>(&self, x: &[D], _: &()) -> D {
        self.rep.per_particle(x[0] * 2.0, self.neighbours)
    }
}

/// The repulsion term of a tube spec: neighbours within range of the shortest spacing.
fn row_repulsion(spec: &TubeSpec) -> Option<RowRepulsion> {
    let rep = spec.options.repulsion?;
    let neighbours = rep.neighbours(spec.options.spacing.shortest());
    Some(RowRepulsion { rep, neighbours })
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
    for i in 0..=n {
        prob.bound(
            i,
            spec.options.membrane_thickness,
            f64::INFINITY,
            Role::NeckFloor,
        );
        prob.nlp
            .set_name(i, format!("r[{i}]"))
            .set_metric(i, 2.0 * piece.weight(i));
    }
    let (lo, hi, role, name) = spec.options.spacing.bounds();
    prob.bound(hl, lo / 2.0, hi / 2.0, role);
    prob.nlp.set_name(hl, name);
}

impl Scene for Tube {
    const NAME: &'static str = "tube";
    /// The tube has two branches a one-way sweep can miss (model.md).
    const SWEEP: Sweep = Sweep::BothWays;
    /// At u = 2 both branches meet the hard-sphere bound.
    const FALLBACK: Fallback = Fallback {
        u: 2.0,
        step: 0.1,
        follow_above: f64::INFINITY,
    };
    type Options = TubeOptions;
    /// A uniform grid of `points` on the half period: nothing to store.
    type Grid = ();

    fn fits_shells(o: &TubeOptions, shell: f64) -> bool {
        o.spacing.fits_shells(shell)
    }

    fn options(cfg: &Config) -> TubeOptions {
        TubeOptions {
            membrane_thickness: cfg.model.membrane_thickness(),
            spacing: Spacing::of(cfg),
            sigma: cfg.model.sigma(),
            repulsion: cfg.model.repulsion,
        }
    }

    fn sigma(o: &TubeOptions) -> f64 {
        o.sigma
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
        let images = images(spec.rho, spec.options.spacing.shortest());
        let energy = NodeEnergy {
            adhesion: Adhesion {
                u: spec.u,
                rho: spec.rho,
                centres: vec![0.0],
                images,
            },
            tension: Tension::of(spec.options.sigma, false),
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

    /// A touching state (L = 2R) and a deeply wrapped one (L ≈ 2.35R), or the pinned L.
    fn cold_starts(spec: &TubeSpec) -> Vec<Result<Start<Tube>, SceneError>> {
        let starts = spec.options.spacing.starts();
        starts
            .into_iter()
            .map(|(l, label)| {
                let model = Tube::build(spec, &());
                let half = 0.5 * l;
                let x0 = initial(&model, half, start_profile(half));
                Ok(Start {
                    label: label.into(),
                    model,
                    x0,
                    multipliers: None,
                })
            })
            .collect()
    }

    fn same_grid(prev: &TubeSpec, next: &TubeSpec) -> bool {
        prev.points == next.points
    }

    fn start_like(spec: &TubeSpec, prev: &TubeState) -> Result<Start<Tube>, SceneError> {
        let sh = prev.shape();
        let half = 0.5 * prev.spacings()[0];
        let model = Tube::build(spec, &());
        let x0 = initial(&model, half, |z| sh.crossing(1, z, 0).map_or(1.0, |c| c.2));
        let label = "continued on a new grid".into();
        Ok(Start {
            label,
            model,
            x0,
            multipliers: None,
        })
    }

    fn observe(state: &TubeState) -> Observed {
        let (x, m) = (&state.solution.x, &state.model);
        let pc = &m.pieces[0];
        let l = state.spacings()[0];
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
        let repulsion = row_repulsion(&m.spec).map_or(0.0, |t| t.rep.per_particle(l, t.neighbours));
        Observed {
            bending: be,
            adhesion: ad,
            tension: te,
            repulsion,
            wrapped_fraction: wrapped_fraction(&period, 0.0, m.spec.rho),
            profile: period,
            contact_angle: None,
            neck_radius: half.last().map(|p| p.0),
            charts: "r(z)".into(),
            spacing: Some(l),
            contact_force: state.spacing_forces()[0],
            branch: Some(Branch::of(l)),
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
        assert_eq!(images(0.1, 2.0), vec![-1.0, 1.0]);
        assert_eq!(images(0.1, 1.0), vec![-2.0, -1.0, 1.0, 2.0, 3.0]);
        // A spacing pinned wider keeps the images of contact.
        assert_eq!(images(0.1, 3.0), images(0.1, 2.0));
    }
}
