//! Scene `chain`: n particles in a membrane tube that protrudes from the flat membrane
//! (model.md, scene 3). The membrane starts at the pole below the first particle (centre
//! z = 1), wraps every particle and leaves the last one for the free membrane.
//!
//! The layout is the single particle's wrapped one stretched over the chain: z(r) at the
//! pole, one r(z) belt over all particles and the necks between them, and the z(r) flare
//! beyond the last particle (its junction at a 45° tangent after the last particle's
//! steepest point). Particle k + 1 sits at 1 + L_1 + … + L_k; the spacings L_k are the
//! problem's last variables, each with the hard-sphere bound L_k ≥ 2R (or pinned). Every node
//! feels every particle; clearance rows keep the pole and belt off the first particle's core,
//! the belt off every core, and the flare off the last one's.

use super::better;
use super::curve::{Adhesion, CLEARANCE_DEPTH, Clearance, NodeEnergy, Part, Piece, Src};
use super::refit::{self, Refit};
use super::shape::Shape;
use super::single::{
    CENTRE, COARSE_POINTS, FLARE_JUNCTION_ANGLE, Grid, JUNCTION_RADIUS, Layout, add_profile_terms,
    cap_and_catenoid, cold_angle, initial_wrapped, wrapped_grid, wrapped_pieces, wrapping_limits,
};
use super::tube::{Spacing, start_profile};
use crate::mesh::Mapping;
use crate::nlp::Nlp;
use crate::observe::{DensitySample, Observables, observe};
use crate::sqp::{Settings, Solution};
use serde::Serialize;
use std::f64::consts::PI;

/// Most particles a chain may hold: every spacing is a local variable of every node, and a
/// belt node's stencil (3 values, 2 junctions, n − 1 spacings) must stay within
/// [`crate::nlp::MAX_LOCAL_ARITY`].
pub const MAX_PARTICLES: usize = 8;

/// What defines a chain problem besides its grid.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ChainSpec {
    pub rho: f64,
    pub u: f64,
    /// Number of particles, 2 ≤ n ≤ [`MAX_PARTICLES`].
    pub particles: usize,
    /// Total number of profile points.
    pub points: usize,
    /// Truncation radius of the free membrane.
    pub outer_radius: f64,
    /// Smallest radius of the belt (keeps the necks open).
    pub neck_min: f64,
    pub spacing: Spacing,
}

impl ChainSpec {
    pub fn new(rho: f64, u: f64, particles: usize, points: usize) -> Self {
        Self {
            rho,
            u,
            particles,
            points,
            outer_radius: 3.0,
            neck_min: 0.005,
            spacing: Spacing::Free { hard_sphere: true },
        }
    }
}

/// Bounds on every L_k and the name an active bound is reported under.
fn spacing_bounds(spacing: Spacing) -> (f64, f64, &'static str) {
    match spacing {
        Spacing::Free { hard_sphere: true } => (2.0, f64::INFINITY, "hard_sphere"),
        Spacing::Free { hard_sphere: false } => (1.0, f64::INFINITY, "spacing_floor"),
        Spacing::Pinned(l) => (l, l, "pinned_spacing"),
    }
}

/// A built chain problem.
pub struct ChainModel {
    pub spec: ChainSpec,
    pub grid: Grid,
    pub pieces: Vec<Piece>,
    pub nlp: Nlp,
    pub energy: NodeEnergy,
    /// The variables holding L_1 … L_(n−1).
    pub spacing_vars: Vec<usize>,
}

impl ChainModel {
    pub fn build(spec: &ChainSpec, grid: &Grid) -> ChainModel {
        let n = spec.particles;
        assert!(
            (2..=MAX_PARTICLES).contains(&n),
            "a chain has 2 to {MAX_PARTICLES} particles"
        );
        let r_out = spec.outer_radius;
        let (pieces, nv) = wrapped_pieces(grid, r_out);
        let spacing_vars: Vec<usize> = (nv..nv + n - 1).collect();
        let centres: Vec<Vec<(Src, f64)>> = (0..n)
            .map(|j| {
                let mut c = vec![(Src::Const(CENTRE), 1.0)];
                c.extend(spacing_vars[..j].iter().map(|&v| (Src::Var(v), 1.0)));
                c
            })
            .collect();
        let pieces: Vec<Piece> = pieces
            .into_iter()
            .map(|p| p.with_centres(centres.clone()))
            .collect();
        let energy = NodeEnergy {
            adhesion: Adhesion {
                u: spec.u,
                rho: spec.rho,
                centres: Vec::new(),
                images: Vec::new(),
            },
            part: Part::Total,
        };
        let mut nlp = Nlp::new(nv + n - 1);
        let d_min = -CLEARANCE_DEPTH * spec.rho;
        let clearance = |piece: usize| {
            let which: Vec<usize> = match piece {
                0 => vec![0],
                1 => (0..n).collect(),
                _ => vec![n - 1],
            };
            which
                .into_iter()
                .map(|j| {
                    (
                        format!(".p{}", j + 1),
                        Clearance {
                            centre: 0.0,
                            d_min,
                            image: None,
                            moving: Some(j),
                        },
                    )
                })
                .collect()
        };
        add_profile_terms(
            &mut nlp,
            &pieces,
            Layout::Wrapped,
            &energy,
            spec.neck_min,
            r_out,
            &clearance,
        );
        let (lo, hi, name) = spacing_bounds(spec.spacing);
        for (k, &v) in spacing_vars.iter().enumerate() {
            nlp.set_bounds(v, lo, hi)
                .set_name(v, format!("{name}[{}]", k + 1));
        }
        ChainModel {
            spec: spec.clone(),
            grid: grid.clone(),
            pieces,
            nlp,
            energy,
            spacing_vars,
        }
    }

    /// The start vector: the shape interpolated onto this grid, with the given spacings.
    pub fn initial(&self, shape: &Shape, spacings: &[f64]) -> Result<Vec<f64>, String> {
        let mut x = vec![0.0; self.nlp.num_vars()];
        let (lo, hi, _) = spacing_bounds(self.spec.spacing);
        for (&v, &l) in self.spacing_vars.iter().zip(spacings) {
            x[v] = l.clamp(lo, hi);
        }
        let fj = flare_junction(shape, last_centre(spacings))
            .ok_or("the start shape never turns steeper than 45° after the last particle")?;
        initial_wrapped(&self.pieces, shape, self.spec.outer_radius, fj, &mut x)?;
        Ok(x)
    }

    /// The particle centres at x.
    pub fn centres(&self, x: &[f64]) -> Vec<f64> {
        self.pieces[0].centre_values(x)
    }

    /// The profile at x as a polyline from the pole outwards.
    pub fn shape(&self, x: &[f64]) -> Shape {
        Shape::of_pieces(&self.pieces, x)
    }
}

fn last_centre(spacings: &[f64]) -> f64 {
    CENTRE + spacings.iter().sum::<f64>()
}

/// The flare junction of a chain's shape: the first point at a 45° tangent after the
/// steepest point beyond the last particle's lower part (its centre minus 0.3R, past the last
/// neck).
pub fn flare_junction(shape: &Shape, last_centre: f64) -> Option<(usize, (f64, f64))> {
    let (k0, _, _) = shape.crossing(1, last_centre - 0.3, 0)?;
    let k_steep =
        (k0..shape.segments()).max_by(|&a, &b| shape.angle(a).total_cmp(&shape.angle(b)))?;
    if shape.angle(k_steep) < FLARE_JUNCTION_ANGLE + 0.1 {
        return None;
    }
    shape.angle_point_after_steepest_from(k0, FLARE_JUNCTION_ANGLE)
}

/// The grid for a chain's shape: the wrapped layout's split of points, uniform.
pub fn fit_grid(spec: &ChainSpec, shape: &Shape, spacings: &[f64]) -> Result<Grid, String> {
    let (ka, _, za) = shape
        .crossing(0, JUNCTION_RADIUS, 0)
        .ok_or("the profile does not reach the pole junction")?;
    let (_, (rb, zb)) = flare_junction(shape, last_centre(spacings))
        .ok_or("the profile never turns steeper than 45° after the last particle")?;
    let span = zb - za;
    if span <= 0.0 {
        return Err("the profile's chart-1 part has no length".into());
    }
    Ok(wrapped_grid(
        spec.points,
        shape.angle(ka),
        span,
        spec.outer_radius - rb,
        Mapping::Uniform,
    ))
}

/// An analytic start: particle 1 wrapped from its pole to its equator; between neighbours
/// the tube's half-period start profile (spacing 2·`half`) and its mirror image; the last
/// particle wrapped up to the polar angle θ₀ and left along the tangent catenoid out to
/// `outer`. Returns the shape and the spacings.
pub fn chain_start(n: usize, half: f64, theta0: f64, outer: f64) -> (Shape, Vec<f64>) {
    let m = 400;
    let mut pts: Vec<(f64, f64)> = (0..=m)
        .map(|i| {
            let th = 0.5 * PI * i as f64 / m as f64;
            (th.sin(), CENTRE - th.cos())
        })
        .collect();
    let prof = start_profile(half);
    let mut c = CENTRE;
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
    let exit = cap_and_catenoid(theta0.max(100f64.to_radians()), outer);
    pts.extend(
        exit.points
            .iter()
            .filter(|p| p.1 > CENTRE)
            .map(|&(r, z)| (r, z + c - CENTRE)),
    );
    (Shape::new(pts), vec![2.0 * half; n - 1])
}

/// A solved (or failed) chain state and how it was reached.
pub struct ChainState {
    pub model: ChainModel,
    pub solution: Solution,
    pub path: Vec<String>,
}

/// What a chain state shows, beyond the profile observables.
#[derive(Clone, Debug, Serialize)]
pub struct ChainObservables {
    /// E_np, the whole chain.
    pub energy: f64,
    pub energy_per_particle: f64,
    pub bending: f64,
    pub adhesion: f64,
    /// L_1 … L_(n−1).
    pub spacings: Vec<f64>,
    /// dE/dL_k where L_k is held (its hard-sphere bound active, or pinned), else None.
    pub contact_forces: Vec<Option<f64>>,
    /// Each particle's wrapped fraction.
    pub wrapped_fraction: Vec<f64>,
    /// Narrowest radius between neighbours k and k + 1, then of the exit neck.
    pub necks: Vec<f64>,
    pub centres: Vec<f64>,
    pub profile: Vec<(f64, f64)>,
    pub densities: Vec<DensitySample>,
    pub contact_angle: Option<f64>,
}

impl ChainState {
    pub fn converged(&self) -> bool {
        self.solution.converged()
    }

    pub fn spacings(&self) -> Vec<f64> {
        self.model
            .spacing_vars
            .iter()
            .map(|&v| self.solution.x[v])
            .collect()
    }

    pub fn shape(&self) -> Shape {
        self.model.shape(&self.solution.x)
    }

    /// Active wrapping limits (neck floor, slope, fold-back, flare junction radius).
    pub fn wrapping_limits(&self) -> Vec<String> {
        wrapping_limits(&self.solution)
    }

    pub fn is_physical(&self) -> bool {
        self.converged() && self.wrapping_limits().is_empty()
    }

    /// The profile observables (energies, wrapped fractions, densities).
    pub fn profile_observables(&self) -> Observables {
        observe(&self.model.pieces, &self.model.energy, &self.solution.x)
    }

    pub fn observe(&self) -> ChainObservables {
        let x = &self.solution.x;
        let obs = self.profile_observables();
        let centres = self.model.centres(x);
        let (_, _, held_name) = spacing_bounds(self.model.spec.spacing);
        let pinned = matches!(self.model.spec.spacing, Spacing::Pinned(_));
        let contact_forces = self
            .model
            .spacing_vars
            .iter()
            .enumerate()
            .map(|(k, &v)| {
                let name = format!("{held_name}[{}]", k + 1);
                let held = pinned || self.solution.active.iter().any(|a| a.name == name);
                held.then(|| self.solution.bound_multipliers[v])
            })
            .collect();
        // Necks: the narrowest radius between neighbouring centres, then beyond the last
        // (the profile's pole part lies below the first centre; its flare is wider than the
        // exit neck).
        let necks = (0..centres.len())
            .map(|k| {
                let hi = centres.get(k + 1).copied().unwrap_or(f64::INFINITY);
                obs.profile
                    .iter()
                    .filter(|p| p.1 > centres[k] && p.1 < hi)
                    .map(|p| p.0)
                    .fold(f64::INFINITY, f64::min)
            })
            .collect();
        let np = self.model.spec.particles as f64;
        ChainObservables {
            energy: obs.energy,
            energy_per_particle: obs.energy / np,
            bending: obs.bending,
            adhesion: obs.adhesion,
            spacings: self.spacings(),
            contact_forces,
            wrapped_fraction: obs.wrapped_fraction,
            necks,
            centres,
            profile: obs.profile,
            densities: obs.densities,
            contact_angle: obs.contact_angle,
        }
    }

    /// A state rebuilt from a stored grid and solution (to continue a sweep from it).
    pub fn restore(
        spec: &ChainSpec,
        grid: &Grid,
        x: Vec<f64>,
        multipliers: Vec<f64>,
    ) -> Option<Self> {
        let model = ChainModel::build(spec, grid);
        if x.len() != model.nlp.num_vars() || multipliers.len() != model.nlp.num_constraints() {
            return None;
        }
        Some(Self {
            model,
            solution: Solution::restored(x, multipliers),
            path: vec!["restored from a checkpoint".into()],
        })
    }
}

impl super::Candidate for ChainState {
    fn solution(&self) -> &Solution {
        &self.solution
    }
    fn is_physical(&self) -> bool {
        ChainState::is_physical(self)
    }
}

impl Refit for ChainModel {
    fn nlp(&self) -> &Nlp {
        &self.nlp
    }

    fn refitted(&self, solution: &Solution) -> Option<(Self, Vec<f64>, String)> {
        let sh = self.shape(&solution.x);
        let l: Vec<f64> = self.spacing_vars.iter().map(|&v| solution.x[v]).collect();
        let grid = fit_grid(&self.spec, &sh, &l)
            .ok()
            .filter(|g| self.grid.should_refit(g))?;
        let m = ChainModel::build(&self.spec, &grid);
        let x = m.initial(&sh, &l).ok()?;
        let what = format!(
            "grid refit: {:?} → {:?}",
            self.grid.intervals, m.grid.intervals
        );
        Some((m, x, what))
    }
}

/// Solve on a model from x0, re-fitting the grid to the solution until it stays put.
fn solve_refitting(
    settings: &Settings,
    model: ChainModel,
    x0: Vec<f64>,
    lambda: Option<Vec<f64>>,
    mut path: Vec<String>,
) -> ChainState {
    let (model, solution) = refit::solve_refitting(settings, model, x0, lambda, &mut path);
    ChainState {
        model,
        solution,
        path,
    }
}

/// Solve from a shape and spacings on a grid fitted to them.
fn solve_from_shape(
    spec: &ChainSpec,
    settings: &Settings,
    shape: &Shape,
    spacings: &[f64],
    what: &str,
) -> Result<ChainState, String> {
    let model = ChainModel::build(spec, &fit_grid(spec, shape, spacings)?);
    let x0 = model.initial(shape, spacings)?;
    Ok(solve_refitting(
        settings,
        model,
        x0,
        None,
        vec![what.to_string()],
    ))
}

/// Solve from a neighbouring state: warm on its grid when the grid fits, else from its
/// shape and spacings (no cold fallback: continuations must not recurse into cold starts).
fn solve_warm(
    spec: &ChainSpec,
    settings: &Settings,
    prev: &ChainState,
) -> Result<ChainState, String> {
    let same = prev.model.spec.points == spec.points
        && prev.model.spec.particles == spec.particles
        && prev.model.spec.outer_radius == spec.outer_radius;
    if !same {
        return solve_from_shape(
            spec,
            settings,
            &prev.shape(),
            &prev.spacings(),
            "start from a neighbouring state on another grid",
        );
    }
    let model = ChainModel::build(spec, &prev.model.grid);
    let mut x0 = prev.solution.x.clone();
    let (lo, hi, _) = spacing_bounds(spec.spacing);
    for &v in &model.spacing_vars {
        x0[v] = x0[v].clamp(lo, hi);
    }
    Ok(solve_refitting(
        settings,
        model,
        x0,
        Some(prev.solution.multipliers.clone()),
        vec!["warm start".into()],
    ))
}

/// Where a cold start that fails continues from.
pub const FALLBACK_U: f64 = 3.0;

/// Continue from a cold state at u = [`FALLBACK_U`] towards `spec.u` in steps of at most
/// 0.5; an error names the step that failed.
fn continue_from_fallback(spec: &ChainSpec, settings: &Settings) -> Result<ChainState, String> {
    let mut s = ChainSpec {
        u: FALLBACK_U,
        ..spec.clone()
    };
    let mut cur = solve_chain(&s, settings, ChainStart::Cold)?;
    let steps = ((spec.u - FALLBACK_U).abs() / 0.5).ceil().max(1.0) as usize;
    for k in 1..=steps {
        s.u = if k == steps {
            spec.u
        } else {
            FALLBACK_U + (spec.u - FALLBACK_U) * k as f64 / steps as f64
        };
        let next = solve_warm(&s, settings, &cur)?;
        if !next.converged() {
            return Err(format!(
                "the continuation from u = {FALLBACK_U} failed at u = {}: {}",
                s.u, next.solution.message
            ));
        }
        cur = next;
    }
    cur.path.insert(
        0,
        format!("continued from u = {FALLBACK_U} in {steps} steps"),
    );
    Ok(cur)
}

/// Where a chain solve starts.
pub enum ChainStart<'a> {
    /// From analytic starts: touching particles and deeply wrapped ones; the lower wins.
    Cold,
    /// From a neighbouring state (a sweep's previous point, or the same chain on another
    /// grid).
    From(&'a ChainState),
}

/// Solve a chain state.
pub fn solve_chain(
    spec: &ChainSpec,
    settings: &Settings,
    start: ChainStart,
) -> Result<ChainState, String> {
    match start {
        ChainStart::From(prev) => {
            let st = solve_warm(spec, settings, prev)?;
            if st.converged() {
                return Ok(st);
            }
            let cold = solve_chain(spec, settings, ChainStart::Cold)?;
            Ok(better(st, cold))
        }
        ChainStart::Cold => {
            if spec.points > 2 * COARSE_POINTS * spec.particles {
                // Nested iteration, as for a single particle: the contact lines are found on
                // a coarse grid, then refined.
                let coarse_spec = ChainSpec {
                    points: (spec.points / 4).max(COARSE_POINTS * spec.particles),
                    ..spec.clone()
                };
                let coarse = solve_chain(&coarse_spec, settings, ChainStart::Cold)?;
                if coarse.converged() {
                    // (Not ChainStart::From: its cold fallback would come back here.)
                    let mut fine = solve_warm(spec, settings, &coarse)?;
                    if fine.converged() {
                        fine.path.insert(
                            0,
                            format!("refined from a {}-point solution", coarse_spec.points),
                        );
                        return Ok(fine);
                    }
                }
            }
            let theta0 = cold_angle(spec.u);
            let halves: Vec<(f64, &str)> = match spec.spacing {
                Spacing::Pinned(l) => vec![(0.5 * l, "start at the pinned spacing")],
                Spacing::Free { .. } => vec![
                    (1.0, "shallow start, L = 2R"),
                    (1.175, "deep start, L = 2.35R"),
                ],
            };
            let mut best: Option<ChainState> = None;
            let mut err = String::new();
            for (half, what) in halves {
                let (shape, l) = chain_start(spec.particles, half, theta0, spec.outer_radius);
                match solve_from_shape(spec, settings, &shape, &l, what) {
                    Ok(st) => {
                        best = Some(match best {
                            None => st,
                            Some(b) => better(b, st),
                        })
                    }
                    Err(e) => err = e,
                }
            }
            if best.as_ref().is_some_and(|b| b.is_physical()) || spec.u == FALLBACK_U {
                return best.ok_or(err);
            }
            // No start reached a physical state: continue from u = 3, where both starts
            // do, in steps of at most 0.5.
            match (best, continue_from_fallback(spec, settings)) {
                (Some(b), Ok(c)) => Ok(better(b, c)),
                (None, Ok(c)) => Ok(c),
                (Some(b), Err(e)) => {
                    let mut b = b;
                    b.path.push(e);
                    Ok(b)
                }
                (None, Err(e)) => Err(format!("{err}; {e}")),
            }
        }
    }
}
