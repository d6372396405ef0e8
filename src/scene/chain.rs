//! Scene `chain`: n particles in a membrane tube that protrudes from the flat membrane
//! (model.md, scene 3). The membrane starts at the pole below the first particle (centre
//! z = a, 1 for a sphere), wraps every particle and leaves the last one for the free membrane.
//!
//! The layout is the single particle's wrapped [`profile`](super::profile) stretched over
//! the chain: z(r) at the pole, one r(z) belt over all particles and the necks between them,
//! and the z(r) flare beyond the last particle (its junction at a 45° tangent after the last
//! particle's steepest point). Particle k + 1 sits at a + L_1 + … + L_k; the spacings L_k are
//! the problem's last variables, each with the hard-core bound L_k ≥ 2a (or pinned). A node
//! feels the particles in its [`reach`](super::reach) (the grid records them); clearance rows
//! keep the pole and belt off the first particle's core, the belt off every core in reach,
//! and the flare off the last one's.

use super::curve::{Adhesion, NodeEnergy, Part, Spontaneous, Src, Tension};
use super::profile::{
    COARSE_POINTS, FLARE_JUNCTION_ANGLE, Grid, Layout, ProfileTerms, cap_and_catenoid, clearance,
    coarse_points, cold_angle, first_centre, fit_wrapped, initial_wrapped, refit_start,
    wrapped_pieces,
};
use super::reach::Reach;
use super::roles::Problem;
use super::shape::Shape;
use super::spacing::{Spacing, contact};
use super::tube::start_profile;
use super::{
    Fallback, Fit, Held, Model, PinnedEnvelope, Scene, SceneError, SpacingVar, Spec, Start, State,
    Sweep,
};
use crate::config::{Config, DEFAULT_MEMBRANE_THICKNESS, DEFAULT_OUTER_RADIUS, MIN_POINTS_SINGLE};
use crate::mesh::Mapping;
use crate::nlp::{LocalTerm, Scalar};
use crate::physics::{Particle, Repulsion};
use crate::scene::observe::ChainRecord;
use crate::scene::observe::{Observed, observe};
use crate::sqp::Solution;
use num_dual::Dual64;
use serde::Serialize;
use std::f64::consts::PI;

pub use crate::config::MAX_PARTICLES;
/// The flare junction is sought beyond this depth below the last particle's centre (past
/// the last neck).
pub const LAST_NECK_DEPTH: f64 = 0.3;
/// A chain's exit leaves its last particle at least this polar angle wrapped.
const MIN_EXIT_ANGLE_DEG: f64 = 100.0;
/// Segments per quarter circle and per half period of the analytic start.
const START_SEGMENTS: usize = 400;

/// A chain of particles.
pub struct Chain;

/// What a chain state has besides (ρ, u, points).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ChainOptions {
    /// Number of particles, 2 ≤ n ≤ [`MAX_PARTICLES`].
    pub particles: usize,
    /// Truncation radius of the free membrane.
    pub outer_radius: f64,
    /// The bilayer thickness: the smallest radius of the belt (the necks' floor).
    pub membrane_thickness: f64,
    /// Spacings free (L ≥ 2a) or pinned.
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
    /// The pair repulsion between the particles (None: none; left out of the options'
    /// identity then).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub repulsion: Option<Repulsion>,
}

/// A chain's specification.
pub type ChainSpec = Spec<ChainOptions>;
/// A chain's solved state.
pub type ChainState = State<Chain>;

impl ChainOptions {
    /// `particles` particles with L_k free under the hard-sphere bound, the default
    /// truncation and neck floor.
    pub fn new(particles: usize) -> Self {
        Self {
            particles,
            outer_radius: DEFAULT_OUTER_RADIUS,
            membrane_thickness: DEFAULT_MEMBRANE_THICKNESS,
            spacing: Spacing::Free,
            sigma: 0.0,
            spontaneous_curvature: 0.0,
            particle: Particle::SPHERE,
            repulsion: None,
        }
    }
}

impl Spec<ChainOptions> {
    /// A chain of `particles` with the default options.
    pub fn new(rho: f64, u: f64, particles: usize, points: usize) -> Self {
        Spec::with_options(rho, u, points, ChainOptions::new(particles))
    }
}

fn last_centre(spacings: &[f64], particle: Particle) -> f64 {
    *centres_at(spacings, particle)
        .last()
        .expect("the first particle")
}

/// The flare junction of a chain's shape: the first point at a 45° tangent after the
/// steepest point beyond the last particle's lower part (past the last neck).
pub fn flare_junction(shape: &Shape, last_centre: f64) -> Option<(usize, (f64, f64))> {
    let (k0, _, _) = shape.crossing(1, last_centre - LAST_NECK_DEPTH, 0)?;
    let k_steep =
        (k0..shape.segments()).max_by(|&a, &b| shape.angle(a).total_cmp(&shape.angle(b)))?;
    if shape.angle(k_steep) < FLARE_JUNCTION_ANGLE + super::single::WRAPPED_MIN_EXCESS {
        return None;
    }
    shape.angle_point_after_steepest_from(k0, FLARE_JUNCTION_ANGLE)
}

fn no_flare() -> SceneError {
    SceneError::Shape("the profile never turns steeper than 45° after the last particle".into())
}

/// The grid for a chain's shape (the wrapped layout's split of points, uniform, and the
/// particles in reach of each node where the shape lies), with the shape interpolated onto
/// it: the profile's variables, which placed the nodes and start a model on that grid.
pub fn fit_grid(
    spec: &ChainSpec,
    shape: &Shape,
    spacings: &[f64],
) -> Result<(Grid, Vec<f64>), SceneError> {
    let (p, r_out) = (spec.options.particle, spec.options.outer_radius);
    let fj = flare_junction(shape, last_centre(spacings, p)).ok_or_else(no_flare)?;
    let mut grid = fit_wrapped(spec, shape, r_out, fj.1, |_, _| Mapping::Uniform)?;
    let (pieces, nv) = wrapped_pieces(&grid, r_out);
    let mut x = vec![0.0; nv];
    initial_wrapped(&pieces, shape, r_out, fj, &mut x)?;
    let centres = centres_at(spacings, p);
    grid.reach = Reach::fitted(&pieces, &x, &centres, p, spec.rho);
    Ok((grid, x))
}

/// The start on `model`'s grid with every particle, from `solution`, if the solution
/// needs a particle the model's reach left out.
fn every_particle(model: &Model<Chain>, solution: &Solution) -> Option<Start<Chain>> {
    let (spec, x) = (&model.spec, &solution.x);
    let centres = model.pieces[0].centre_values(x);
    let needed = Reach::needed(&model.pieces, x, &centres, spec.options.particle, spec.rho);
    if model.grid.reach.covers(&needed) {
        return None;
    }
    let mut grid = model.grid.clone();
    grid.reach = Reach::default();
    Some(Start {
        label: "a node came within the Morse range of a particle its model left out: \
                re-solved with every particle"
            .into(),
        model: Chain::build(spec, &grid),
        x0: x.clone(),
        multipliers: Some(solution.multipliers.clone()),
    })
}

/// The particles' centres at these spacings.
fn centres_at(spacings: &[f64], particle: Particle) -> Vec<f64> {
    let first = first_centre(particle);
    std::iter::once(first)
        .chain(spacings.iter().scan(first, |c, l| {
            *c += l;
            Some(*c)
        }))
        .collect()
}

/// The start vector of `model`, built on the grid `profile` was interpolated onto by
/// [`fit_grid`] (the profile's variables come first): the spacings clamped into their bounds.
fn initial(model: &Model<Chain>, profile: &[f64], spacings: &[f64]) -> Vec<f64> {
    let mut x = profile.to_vec();
    x.resize(model.nlp.num_vars(), 0.0);
    let (lo, hi, _, _) = model
        .spec
        .options
        .spacing
        .bounds(model.spec.options.particle);
    for (s, &l) in model.spacings.iter().zip(spacings) {
        x[s.var] = l.clamp(lo, hi);
    }
    x
}

/// A start from a shape and spacings on a grid fitted to them.
pub fn start_from(
    spec: &ChainSpec,
    shape: &Shape,
    spacings: &[f64],
    label: &str,
) -> Result<Start<Chain>, SceneError> {
    let (grid, profile) = fit_grid(spec, shape, spacings)?;
    let model = Chain::build(spec, &grid);
    let x0 = initial(&model, &profile, spacings);
    Ok(Start {
        label: label.into(),
        model,
        x0,
        multipliers: None,
    })
}

/// An analytic start: particle 1 wrapped from its lower tip to its equator; between
/// neighbours the tube's half-period start profile (spacing 2·`half`) and its mirror image;
/// the last particle wrapped up to the parameter θ₀ and left along the tangent catenoid out
/// to `outer`. Returns the shape and the spacings.
pub fn chain_start(
    n: usize,
    half: f64,
    theta0: f64,
    outer: f64,
    particle: Particle,
) -> (Shape, Vec<f64>) {
    let m = START_SEGMENTS;
    let first = first_centre(particle);
    let mut pts: Vec<(f64, f64)> = (0..=m)
        .map(|i| {
            let (r, dz) = particle.point(0.5 * PI * i as f64 / m as f64);
            (r, first + dz)
        })
        .collect();
    let prof = start_profile(half, particle);
    let mut c = first;
    for _ in 1..n {
        for i in 1..=m {
            let t = half * i as f64 / m as f64;
            pts.push((prof(t), c + t));
        }
        for i in (0..m).rev() {
            let t = half * i as f64 / m as f64;
            pts.push((prof(t), c + 2.0 * half - t));
        }
        c += 2.0 * half;
    }
    let exit_angle = theta0.max(MIN_EXIT_ANGLE_DEG.to_radians());
    let exit = cap_and_catenoid(exit_angle, outer, particle);
    pts.extend(
        exit.points
            .iter()
            .filter(|p| p.1 > first)
            .map(|&(r, z)| (r, z + c - first)),
    );
    (Shape::new(pts), vec![2.0 * half; n - 1])
}

/// The repulsion of a chain with `spacings` spacings and its pairs (i, j), i < j, within
/// range (the neighbours of the shortest spacing): the spacings L_i … L_(j−1) separate
/// them (indices into the spacings).
fn repulsive_pairs(o: &ChainOptions, spacings: usize) -> Option<(Repulsion, Vec<(usize, usize)>)> {
    let (rep, p) = (o.repulsion?, o.particle);
    let (n, reach) = (
        spacings + 1,
        rep.neighbours(o.spacing.shortest(p), contact(p)),
    );
    let pairs = (0..n)
        .flat_map(|i| (i + 1..n.min(i + reach + 1)).map(move |j| (i, j)))
        .collect();
    Some((rep, pairs))
}

/// The repulsion of one pair in the spacings between them: V(Σ L − 2a), 2a the spacing
/// at which they touch.
#[derive(Clone)]
struct PairRepulsion {
    rep: Repulsion,
    contact: f64,
}

impl LocalTerm for PairRepulsion {
    type Param = ();
    fn eval<D: Scalar>(&self, x: &[D], _: &()) -> D {
        let centres = x.iter().fold(D::zero(), |a, &l| a + l);
        self.rep.energy(centres - self.contact)
    }
}

impl Scene for Chain {
    const NAME: &'static str = "chain";
    type Grid = Grid;
    type Options = ChainOptions;
    /// At u = 3 both cold starts reach physical states.
    const FALLBACK: Fallback = Fallback {
        u: 3.0,
        step: 0.5,
        follow_above: f64::INFINITY,
    };

    fn sweep(_: &ChainOptions) -> Sweep {
        Sweep::OneWay
    }

    fn sigma(o: &ChainOptions) -> f64 {
        o.sigma
    }

    fn spontaneous_curvature(o: &ChainOptions) -> f64 {
        o.spontaneous_curvature
    }

    fn min_points(o: &ChainOptions) -> usize {
        MIN_POINTS_SINGLE * o.particles
    }

    fn particles(o: &ChainOptions) -> usize {
        o.particles
    }

    fn fits_shells(o: &ChainOptions, shell: f64) -> bool {
        o.spacing.fits_shells(shell)
    }

    /// The chain's repulsion at the pinned L (every pair in range), and its derivative in
    /// the first spacing L_1 (the pairs across it).
    fn pinned_envelope(o: &ChainOptions) -> Option<PinnedEnvelope> {
        let Spacing::Pinned(l) = o.spacing else {
            return None;
        };
        let touch = contact(o.particle);
        let (repulsion, de_dl) =
            repulsive_pairs(o, o.particles - 1).map_or((0.0, 0.0), |(rep, pairs)| {
                let pair = |&(i, j): &(usize, usize)| {
                    let v = rep.energy(Dual64::from((j - i) as f64 * l - touch).derivative());
                    (v.re, if i == 0 { v.eps } else { 0.0 })
                };
                pairs
                    .iter()
                    .map(pair)
                    .fold((0.0, 0.0), |a, b| (a.0 + b.0, a.1 + b.1))
            });
        Some(PinnedEnvelope {
            spacing: l,
            repulsion,
            de_dl,
        })
    }

    /// (A config's validation guarantees the number of particles.)
    fn options(cfg: &Config) -> ChainOptions {
        let mut o = ChainOptions::new(cfg.scene.particles().unwrap_or(2));
        (o.outer_radius, o.membrane_thickness) = (
            cfg.scene.outer_radius(cfg.model.effective_tension()),
            cfg.model.membrane_thickness(),
        );
        o.spacing = Spacing::of(cfg);
        o.sigma = cfg.model.sigma();
        o.spontaneous_curvature = cfg.model.spontaneous_curvature();
        o.repulsion = cfg.model.repulsion();
        o.particle = cfg.model.particle();
        o
    }

    fn particle(o: &ChainOptions) -> Particle {
        o.particle
    }

    fn membrane_thickness(o: &ChainOptions) -> f64 {
        o.membrane_thickness
    }

    fn repulsion(o: &ChainOptions) -> Option<Repulsion> {
        o.repulsion
    }

    fn build(spec: &ChainSpec, grid: &Grid) -> Model<Chain> {
        let n = spec.options.particles;
        assert!(
            (2..=MAX_PARTICLES).contains(&n),
            "a chain has 2 to {MAX_PARTICLES} particles"
        );
        let r_out = spec.options.outer_radius;
        let (pieces, nv) = wrapped_pieces(grid, r_out);
        let spacing_vars: Vec<usize> = (nv..nv + n - 1).collect();
        let p = spec.options.particle;
        let centres: Vec<Vec<(Src, f64)>> = (0..n)
            .map(|j| {
                let mut c = vec![(Src::Const(first_centre(p)), 1.0)];
                c.extend(spacing_vars[..j].iter().map(|&v| (Src::Var(v), 1.0)));
                c
            })
            .collect();
        let reach = |k: usize| grid.reach.modelled.get(k).cloned().unwrap_or_default();
        let pieces: Vec<_> = pieces
            .into_iter()
            .enumerate()
            .map(|(k, p)| p.with_centres(centres.clone()).with_reach(reach(k)))
            .collect();
        let adhesion = Adhesion {
            u: spec.u,
            rho: spec.rho,
            particle: p,
            centres: Vec::new(),
            images: Vec::new(),
        };
        let energy = NodeEnergy {
            adhesion,
            tension: Tension::of(spec.options.sigma, true),
            spontaneous: Spontaneous::of(spec.options.spontaneous_curvature, true),
            part: Part::Total,
        };
        let mut prob = Problem::new(nv + n - 1);
        let rho = spec.rho;
        // The pole off the first particle, the belt off every one, the flare off the last.
        let clearances = |piece: usize| {
            let which: Vec<usize> = match piece {
                0 => vec![0],
                1 => (0..n).collect(),
                _ => vec![n - 1],
            };
            which
                .into_iter()
                .map(|j| (format!(".p{}", j + 1), clearance(rho, p, 0.0, Some(j))))
                .collect()
        };
        let terms = ProfileTerms {
            layout: Layout::Wrapped,
            energy: &energy,
            membrane_thickness: spec.options.membrane_thickness,
            r_out,
            clearances: &clearances,
        };
        terms.add(&mut prob, &pieces);
        if let Some((rep, pairs)) = repulsive_pairs(&spec.options, spacing_vars.len()) {
            let pairs = pairs
                .into_iter()
                .map(|(i, j)| (spacing_vars[i..j].to_vec(), ()))
                .collect();
            let term = PairRepulsion {
                rep,
                contact: contact(p),
            };
            prob.nlp.add_local_objective(term, pairs);
        }
        let (lo, hi, role, name) = spec.options.spacing.bounds(p);
        for (k, &v) in spacing_vars.iter().enumerate() {
            prob.bound(v, lo, hi, role);
            prob.nlp.set_name(v, format!("{name}[{}]", k + 1));
        }
        let spacings = spacing_vars
            .into_iter()
            .map(|var| SpacingVar { var, factor: 1.0 })
            .collect();
        Model::new(spec, grid, prob, pieces, energy, spacings)
    }

    /// A solution that needs a particle its model left out (a node moved into a particle's
    /// range beyond the reach's margin) is re-solved on its grid with every particle,
    /// whatever `how` says; otherwise the grid is refitted by `how`'s rule.
    fn refit(model: &Model<Chain>, solution: &Solution, how: Fit) -> Option<Start<Chain>> {
        if let Some(start) = every_particle(model, solution) {
            return Some(start);
        }
        let sh = Shape::of_pieces(&model.pieces, &solution.x);
        let l = model.spacing_values(&solution.x);
        // (A shape no grid fits has no refit: refit_start answers None for it too.)
        let (grid, profile) = fit_grid(&model.spec, &sh, &l).ok()?;
        refit_start(model, Ok(grid), how, |m| Ok(initial(m, &profile, &l)))
    }

    /// The contact lines are found on a coarse grid, then refined.
    fn coarse(spec: &ChainSpec) -> Option<ChainSpec> {
        Some(spec.with_points(coarse_points(
            spec.points,
            COARSE_POINTS * spec.options.particles,
        )?))
    }

    /// Touching particles and deeply wrapped ones (or the pinned spacing).
    fn cold_starts(spec: &ChainSpec) -> Vec<Result<Start<Chain>, SceneError>> {
        let theta0 = cold_angle(spec.u);
        let o = &spec.options;
        o.spacing
            .starts(o.particle)
            .into_iter()
            .map(|(l, label)| {
                let half = 0.5 * l;
                let (shape, ls) =
                    chain_start(o.particles, half, theta0, o.outer_radius, o.particle);
                start_from(spec, &shape, &ls, &label)
            })
            .collect()
    }

    fn same_grid(prev: &ChainSpec, next: &ChainSpec) -> bool {
        let (a, b) = (&prev.options, &next.options);
        prev.points == next.points && a.particles == b.particles && a.outer_radius == b.outer_radius
    }

    fn start_like(spec: &ChainSpec, prev: &ChainState) -> Result<Start<Chain>, SceneError> {
        let label = "start from a neighbouring state on another grid";
        start_from(spec, &prev.shape(), &prev.spacings(), label)
    }

    fn observe(state: &ChainState) -> Observed {
        let (x, m) = (&state.solution.x, &state.model);
        let obs = observe(&m.pieces, &m.energy, x);
        let centres = m.pieces[0].centre_values(x);
        // Necks: the narrowest radius between neighbouring centres, then beyond the last
        // (the profile's pole part lies below the first centre; its flare is wider than the
        // exit neck).
        let necks: Vec<f64> = (0..centres.len())
            .map(|k| {
                let hi = centres.get(k + 1).copied().unwrap_or(f64::INFINITY);
                obs.profile
                    .iter()
                    .filter(|p| p.1 > centres[k] && p.1 < hi)
                    .map(|p| p.0)
                    .fold(f64::INFINITY, f64::min)
            })
            .collect();
        let held = state.spacing_holds();
        let record = ChainRecord {
            particles: m.spec.options.particles,
            energy_per_particle: obs.energy / m.spec.options.particles as f64,
            spacings: state.spacings(),
            de_dl: held.iter().map(|h| h.map(|h| h.de_dl)).collect(),
            contact_forces: held
                .iter()
                .map(|h| h.and_then(Held::contact_force))
                .collect(),
            wrapped_fractions: obs.wrapped_fraction.clone(),
            necks: necks.clone(),
            centres,
        };
        let mut o = Observed::of_profile(obs, m.grid.layout.charts());
        let (l, touch) = (state.spacings(), contact(m.spec.options.particle));
        o.repulsion = repulsive_pairs(&m.spec.options, l.len()).map_or(0.0, |(rep, pairs)| {
            let gap = |(i, j): (usize, usize)| l[i..j].iter().sum::<f64>() - touch;
            pairs.into_iter().map(|p| rep.energy(gap(p))).sum()
        });
        o.neck_radius = necks.first().copied();
        o.chain = Some(record);
        o
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::tube::RANGE_IN_RHO;
    use crate::sqp::{Settings, Sqp, Status};

    /// Every node–particle pair the test's reach leaves out lies beyond this (R) of the
    /// particle's surface at the solution (checked): 2.5R at the start, less what the nodes
    /// moved.
    const LEFT_OUT_BEYOND: f64 = 2.4;
    /// The Morse tail beyond [`LEFT_OUT_BEYOND`] at ρ = 0.1, u = 3 over the belt's ≈ 40 R²
    /// (2e^(−24)·3·40 ≈ 9e-9): what the minimum may differ by.
    const TAIL_BOUND: f64 = 1e-8;

    /// A chain's nodes feel only the particles within 20ρ (+ 0.5R) of them: the minimum is
    /// that of the model in which every node feels every particle, to the Morse tail left
    /// out, with a fraction of its clearance rows. At the solution every pair left out is
    /// checked to lie beyond [`LEFT_OUT_BEYOND`] = 2.4R of the surface (24ρ: tail 2e^(−24) u
    /// ≈ 7.6e-11 u per unit area), so u = 3 over the belt's ≈ 40 R² bounds the gap by
    /// 9e-9; measured 3.1e-10.
    #[test]
    fn the_particles_in_reach_give_the_minimum_of_all_particles() {
        let spec = ChainSpec::new(0.1, 3.0, 5, 1250);
        let start = Chain::cold_starts(&spec)
            .remove(0)
            .expect("an analytic start");
        let mut all = start.model.grid.clone();
        all.reach = Reach::default();
        let full = Chain::build(&spec, &all);
        let rows = |m: &Model<Chain>| m.nlp.num_constraints();
        assert!(
            3 * rows(&start.model) < 2 * rows(&full),
            "{} rows in reach against {} for every particle",
            rows(&start.model),
            rows(&full)
        );
        let sqp = Sqp::new(Settings::default());
        let solve = |m: &Model<Chain>| sqp.solve(&m.nlp, &start.x0).expect("a solve");
        let (near, every) = (solve(&start.model), solve(&full));
        assert_eq!(
            (near.status, every.status),
            (Status::Converged, Status::Converged)
        );
        // The solution stays within the reach its grid was fitted with, and what it left
        // out lies beyond 2.4R (the pairs a reach at ρ' = 2.4R / 20 would need).
        let centres = start.model.pieces[0].centre_values(&near.x);
        let within = |rho: f64| {
            let p = spec.options.particle;
            Reach::needed(&start.model.pieces, &near.x, &centres, p, rho)
        };
        let reach = &start.model.grid.reach;
        assert!(reach.covers(&within(spec.rho)));
        assert!(reach.covers(&within(LEFT_OUT_BEYOND / RANGE_IN_RHO)));
        let gap = (near.objective - every.objective).abs();
        assert!(gap < TAIL_BOUND, "E differs by {gap:e}");
        assert!(every_particle(&start.model, &near).is_none());
        // Had its belt been left without the third particle, it is re-solved with all.
        let mut narrow = start.model.grid.clone();
        narrow.reach.modelled[1][2] = None;
        let stale = every_particle(&Chain::build(&spec, &narrow), &near);
        assert!(stale.is_some_and(|s| s.model.grid.reach.is_all()));
    }
}
