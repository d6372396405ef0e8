//! Scene `single`: one particle (centre at z = 1, radius 1) wrapped by a tensionless
//! membrane that is flat far away (model.md, scene 1).
//!
//! Two layouts of charts:
//! - **cap**: one chart-2 piece z(r) from the pole (r = 0) to the truncation radius: states
//!   whose profile never turns steeper than vertical (up to about half wrapped);
//! - **wrapped**: chart 2 at the pole up to r = [`JUNCTION_RADIUS`], chart 1 r(z) over the
//!   equator, the contact line and the neck, and chart 2 again for the catenoidal flare out
//!   to the truncation radius. The second junction sits where the tangent is at 45° (a
//!   constraint), so both charts meet where both are well conditioned.
//!
//! The far end is truncated at a fixed radius with slope and height free (the free
//! membrane is a zero-energy catenoid; the natural boundary conditions of a free end are
//! those of its continuation). Constraints: pole symmetry z′(0) = 0; C² junctions; every
//! node outside the particle's core (d ≥ −ρ); chart-1 radii above the neck floor; the flare
//! never turns back down onto the particle (z non-decreasing outwards).

use super::better;
use super::curve::{
    Adhesion, Affine, CLEARANCE_DEPTH, Chart, Clearance, Locals, MAX_CHART_SLOPE, NodeEnergy,
    OnCurve, Part, Piece, SlopeLimit, Src, TangentAngle, overlap_junction,
};
use super::refit::{Refit, solve_refitting};
use super::shape::Shape;
use crate::mesh::Mapping;
use crate::nlp::{ConstraintKind, Nlp};
use crate::observe::{Observables, observe};
use crate::sqp::{Settings, Solution};
use serde::Serialize;
use std::f64::consts::PI;

/// Radius of the junction between the pole piece and chart 1 (polar angle 30° on the
/// particle).
pub const JUNCTION_RADIUS: f64 = 0.5;
/// Tangent angle of the junction between chart 1 and the outer chart 2.
pub const FLARE_JUNCTION_ANGLE: f64 = PI / 4.0;
/// Graded grids are `1 + GRADING` times denser at the contact line than elsewhere…
pub const GRADING: f64 = 9.0;
/// …over an arc length of about this many ρ (at least [`MIN_CONTACT_WIDTH`]).
pub const CONTACT_WIDTH: f64 = 4.0;
pub const MIN_CONTACT_WIDTH: f64 = 0.04;

/// The particle centre.
pub const CENTRE: f64 = 1.0;

/// What defines a single-particle problem besides its grid.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SingleSpec {
    pub rho: f64,
    pub u: f64,
    /// Total number of profile points.
    pub points: usize,
    /// Gather points at the contact line.
    pub graded: bool,
    /// Truncation radius of the free membrane.
    pub outer_radius: f64,
    /// Smallest radius of chart 1 (keeps the neck open).
    pub neck_min: f64,
}

impl SingleSpec {
    pub fn new(rho: f64, u: f64, points: usize) -> Self {
        Self {
            rho,
            u,
            points,
            graded: false,
            outer_radius: 3.0,
            neck_min: 0.005,
        }
    }
}

/// Which charts a state uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Layout {
    /// z(r) alone.
    Cap,
    /// z(r) at the pole, r(z) over the equator and neck, z(r) for the flare.
    Wrapped,
}

impl Layout {
    pub fn charts(&self) -> &'static str {
        match self {
            Layout::Cap => "z(r)",
            Layout::Wrapped => "z(r) | r(z) | z(r)",
        }
    }
}

/// The discretisation: layout, intervals per piece and grid maps.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct Grid {
    pub layout: Layout,
    pub intervals: Vec<usize>,
    pub mappings: Vec<Mapping>,
}

/// A built problem: the pieces (to read solutions back) and the NLP.
pub struct SingleModel {
    pub spec: SingleSpec,
    pub grid: Grid,
    pub pieces: Vec<Piece>,
    pub nlp: Nlp,
    pub energy: NodeEnergy,
}

/// The end of the first bound stretch from the pole: the contact point (r, z), or None if
/// the pole itself is unbound.
pub fn contact_point(shape: &Shape, rho: f64) -> Option<(usize, (f64, f64))> {
    let d = |p: (f64, f64)| (p.0 * p.0 + (p.1 - CENTRE).powi(2)).sqrt() - 1.0;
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
    Some((pts.len() - 1, *pts.last().unwrap()))
}

/// The analytic start: the particle's surface up to the polar angle θ₀, then the catenoid
/// that leaves it tangentially (neck radius sin²θ₀), out to `outer` (dense polyline).
pub fn cap_and_catenoid(theta0: f64, outer: f64) -> Shape {
    let (st, ct) = (theta0.sin(), theta0.cos());
    let a = (st * st).max(1e-3);
    let (rc, zc) = (st, 1.0 - ct);
    let mut pts = Vec::new();
    let m = 2000;
    for i in 0..=m {
        let th = theta0 * i as f64 / m as f64;
        pts.push((th.sin(), 1.0 - th.cos()));
    }
    if theta0 <= PI / 2.0 {
        // z = z_c + a (acosh(r/a) − acosh(r_c/a)), r from r_c outwards.
        let w0 = (rc / a).max(1.0).acosh();
        for i in 1..=m {
            let r = rc + (1.05 * outer - rc) * (i as f64 / m as f64);
            pts.push((r, zc + a * ((r / a).acosh() - w0)));
        }
    } else {
        // r = a cosh((z − z_n)/a): from the contact (w_c = asinh(cot θ₀) < 0) through the
        // neck (w = 0) up to r = outer.
        let wc = (ct / st).asinh();
        let zn = zc - a * wc;
        let wend = (1.05 * outer / a).acosh();
        for i in 1..=2 * m {
            let w = wc + (wend - wc) * (i as f64 / (2 * m) as f64);
            pts.push((a * w.cosh(), zn + a * w));
        }
    }
    Shape::new(pts)
}

impl Grid {
    /// The grid for `layout` fitted to a start shape: points split among the pieces and
    /// (when graded) gathered at the shape's contact point. In the wrapped layout the pole
    /// and flare pieces get as many points as make their spacing at the junctions equal to
    /// the belt's, so each junction joins grids of one resolution.
    pub fn fit(spec: &SingleSpec, layout: Layout, shape: &Shape) -> Result<Grid, String> {
        let gain = if spec.graded { GRADING } else { 0.0 };
        let width = (CONTACT_WIDTH * spec.rho).max(MIN_CONTACT_WIDTH);
        let contact = contact_point(shape, spec.rho).map(|(_, p)| p);
        let r_out = spec.outer_radius;
        match layout {
            Layout::Cap => {
                if shape.max_angle() >= PI / 2.0 {
                    return Err("the profile turns vertical: z(r) cannot describe it".into());
                }
                let rc = contact.map_or(0.0, |p| p.0);
                Ok(Grid {
                    layout,
                    intervals: vec![spec.points - 1],
                    mappings: vec![Mapping::bump(rc / r_out, width / r_out, gain)],
                })
            }
            Layout::Wrapped => {
                let (ka, _, za) = shape
                    .crossing(0, JUNCTION_RADIUS, 0)
                    .ok_or("the profile does not reach the pole junction")?;
                let (_, (rb, zb)) = shape
                    .angle_point_after_steepest(FLARE_JUNCTION_ANGLE)
                    .filter(|_| shape.max_angle() > FLARE_JUNCTION_ANGLE + 0.1)
                    .ok_or("the profile never turns steeper than 45°: use z(r) alone")?;
                let span = zb - za;
                if span <= 0.0 {
                    return Err("the profile's chart-1 part has no length".into());
                }
                let zc = contact.map_or(0.5 * (za + zb), |p| p.1);
                let belt = Mapping::bump((zc - za) / span, width / span, gain);
                Ok(wrapped_grid(
                    spec.points,
                    shape.angle(ka),
                    span,
                    r_out - rb,
                    belt,
                ))
            }
        }
    }
}

/// The wrapped layout's grid for `points` in all: the pole and flare pieces get as many
/// points as make their spacing at the junctions equal to the belt's. `alpha`: the tangent
/// angle at the pole junction; `span`: the belt's length in z; `flare`: the flare's length
/// in r.
pub(crate) fn wrapped_grid(
    points: usize,
    alpha: f64,
    span: f64,
    flare: f64,
    belt: Mapping,
) -> Grid {
    // Spacing in z of the belt at its ends: span·G/(n g(end)).
    let total = belt.total_density();
    let (g0, g1) = (belt.density(0.0).0, belt.density(1.0).0);
    let cot_a = 1.0 / alpha.tan().max(0.2);
    // n_p = r_a g0 n_c/(span G cot α_a), n_o = (r_out − r_b) g1 n_c/(span G).
    let fp = JUNCTION_RADIUS * g0 / (span * total * cot_a);
    let fo = flare * g1 / (span * total);
    let avail = points.saturating_sub(1) as f64;
    let nc = ((avail / (1.0 + fp + fo)).round() as usize).max(8);
    let np = ((fp * nc as f64).round() as usize).max(4);
    let no = points.saturating_sub(1 + np + nc).max(4);
    Grid {
        layout: Layout::Wrapped,
        intervals: vec![np, nc, no],
        mappings: vec![Mapping::Uniform, belt, Mapping::Uniform],
    }
}

/// The wrapped layout's three pieces on `grid` (pole z(r), belt r(z), flare z(r) out to
/// `r_out`) and the number of variables they use. Locals come first, in profile order (each
/// junction's two ghosts between the pieces they join), then the three junction variables
/// z_a, r_b, z_b.
pub(crate) fn wrapped_pieces(grid: &Grid, r_out: f64) -> (Vec<Piece>, usize) {
    let (np, nc, no) = (grid.intervals[0], grid.intervals[1], grid.intervals[2]);
    let (gp, gc0) = (np, np + 1);
    let c0 = np + 2;
    let (gc1, go) = (c0 + nc - 1, c0 + nc);
    let o0 = go + 1;
    let g = o0 + no;
    let (za, rb, zb) = (g, g + 1, g + 2);
    let mut fp: Vec<Src> = (0..np).map(Src::Var).collect();
    fp.push(Src::Var(za));
    let mut fc = vec![Src::Const(JUNCTION_RADIUS)];
    fc.extend((0..nc - 1).map(|k| Src::Var(c0 + k)));
    fc.push(Src::Var(rb));
    let mut fo = vec![Src::Var(zb)];
    fo.extend((0..no).map(|k| Src::Var(o0 + k)));
    let pole = Piece::new(
        Chart::ZofR,
        fp,
        Src::Const(0.0),
        Src::Const(JUNCTION_RADIUS),
        grid.mappings[0],
    )
    .with_ghosts(None, Some(Src::Var(gp)));
    let belt = Piece::new(
        Chart::RofZ,
        fc,
        Src::Var(za),
        Src::Var(zb),
        grid.mappings[1],
    )
    .with_ghosts(Some(Src::Var(gc0)), Some(Src::Var(gc1)));
    let flare = Piece::new(
        Chart::ZofR,
        fo,
        Src::Var(rb),
        Src::Const(r_out),
        grid.mappings[2],
    )
    .with_ghosts(Some(Src::Var(go)), None);
    (vec![pole, belt, flare], g + 3)
}

/// The objective and the constraints of a profile of `pieces` in `layout` (one name per
/// piece): node energies; per piece the clearance rows (one group per particle that
/// `clearances(piece)` lists, with a label for the group name), the slope limit, metric and names; the pole symmetry; and in
/// the wrapped layout the junctions, the 45° flare junction, the neck floor, the belt's
/// length and the flare's no-fold-back rows.
pub(crate) fn add_profile_terms(
    nlp: &mut Nlp,
    pieces: &[Piece],
    layout: Layout,
    energy: &NodeEnergy,
    neck_min: f64,
    r_out: f64,
    clearances: &dyn Fn(usize) -> Vec<(String, Clearance)>,
) {
    let piece_names = match layout {
        Layout::Cap => vec!["cap"],
        Layout::Wrapped => vec!["pole", "belt", "flare"],
    };
    // Objective: every node's energy; metric: the node's quadrature weight in its chart
    // coordinate.
    for (k, (pc, name)) in pieces.iter().zip(&piece_names).enumerate() {
        let mut inst = Vec::new();
        for i in 0..=pc.n() {
            if pc.is_pole(i) {
                continue;
            }
            let mut loc = Locals::default();
            let g = pc.geom(i, &mut loc);
            inst.push((loc.vars, (g, pc.weight(i))));
        }
        nlp.add_local_objective(energy.clone(), inst);
        // Clearance from the particle's core: one row per node with a variable.
        let mut rows = Vec::new();
        for i in 0..=pc.n() {
            // Only where the membrane can reach the particle: chart-2 nodes beyond
            // r = CLEARANCE_RADIUS (measured from the piece's start) cannot.
            if pc.chart == Chart::ZofR {
                let r0 = match pc.start {
                    Src::Const(c) => c,
                    Src::Var(_) => 0.0,
                };
                let r1 = match pc.end {
                    Src::Const(c) => c,
                    Src::Var(_) => r_out,
                };
                if r0 + pc.map_at(i).0 * (r1 - r0) > CLEARANCE_RADIUS {
                    continue;
                }
            }
            let mut loc = Locals::default();
            let g = pc.geom_value(i, &mut loc);
            if !loc.vars.is_empty() {
                rows.push((loc.vars, g));
            }
        }
        for (label, term) in clearances(k) {
            add_grouped(nlp, &format!("clearance.{name}{label}"), term, rows.clone());
        }
        // No chart runs near-perpendicular to its axis: a jump between two nodes
        // would gain adhesion area for little bending (a spurious mode).
        let lim = SlopeLimit {
            max_slope: MAX_CHART_SLOPE,
        };
        add_grouped(nlp, &format!("slope.{name}"), lim, pc.slope_rows());
        for i in 0..=pc.n() {
            if let Src::Var(v) = pc.free[i] {
                let (_, dphi, _) = pc.map_at(i);
                let span = match layout {
                    Layout::Cap => r_out,
                    Layout::Wrapped => 1.0,
                };
                nlp.set_metric(v, (pc.weight(i) * dphi * span).max(1e-6));
                nlp.set_name(
                    v,
                    format!(
                        "{name}.{}[{i}]",
                        if pc.chart == Chart::RofZ { "r" } else { "z" }
                    ),
                );
            }
        }
    }
    // Pole symmetry z′(0) = 0.
    {
        let pc = &pieces[0];
        let mut loc = Locals::default();
        let g = pc.geom(0, &mut loc);
        nlp.add_local_constraints(
            "pole_symmetry",
            ConstraintKind::Equality,
            Affine,
            vec![(loc.vars, g.f[1].clone())],
        );
    }
    if layout == Layout::Wrapped {
        let (pole, belt, flare) = (&pieces[0], &pieces[1], &pieces[2]);
        for (name, a, b) in [
            ("junction.pole", pole, belt),
            ("junction.flare", belt, flare),
        ] {
            nlp.add_local_constraints(
                name,
                ConstraintKind::Equality,
                OnCurve,
                overlap_junction(a, b),
            );
        }
        {
            let mut loc = Locals::default();
            let g = belt.geom(belt.n(), &mut loc);
            nlp.add_local_constraints(
                "junction.flare.angle",
                ConstraintKind::Equality,
                TangentAngle,
                vec![(loc.vars, (g, FLARE_JUNCTION_ANGLE))],
            );
        }
        // Chart-1 radii stay above the neck floor.
        for i in 1..=belt.n() {
            if let Src::Var(v) = belt.free[i] {
                nlp.set_bounds(v, neck_min, f64::INFINITY);
            }
        }
        let (Src::Var(za), Src::Var(zb), Src::Var(rb)) = (belt.start, belt.end, flare.start) else {
            unreachable!()
        };
        nlp.set_name(za, "junction.pole.z")
            .set_name(zb, "junction.flare.z")
            .set_name(rb, "junction.flare.r");
        nlp.set_bounds(rb, neck_min, r_out - 0.25);
        // Chart 1 keeps a positive length.
        let mut loc = Locals::default();
        let l = loc.lin(&[
            (Src::Var(zb), 1.0),
            (Src::Var(za), -1.0),
            (Src::Const(1.0), -0.05),
        ]);
        nlp.add_local_constraints(
            "belt_length",
            ConstraintKind::Inequality,
            Affine,
            vec![(loc.vars, l)],
        );
        // The flare does not fold back: z non-decreasing outwards.
        let mut rows = Vec::new();
        for i in 0..flare.n() {
            let mut loc = Locals::default();
            let l = loc.lin(&[(flare.free[i + 1], 1.0), (flare.free[i], -1.0)]);
            rows.push((loc.vars, l));
        }
        nlp.add_local_constraints("no_fold_back", ConstraintKind::Inequality, Affine, rows);
    }
}

impl SingleModel {
    /// Build the problem on `grid`.
    pub fn build(spec: &SingleSpec, grid: &Grid) -> SingleModel {
        let r_out = spec.outer_radius;
        let (pieces, nvars) = match grid.layout {
            Layout::Cap => {
                let n = grid.intervals[0];
                let free = (0..=n).map(Src::Var).collect();
                let p = Piece::new(
                    Chart::ZofR,
                    free,
                    Src::Const(0.0),
                    Src::Const(r_out),
                    grid.mappings[0],
                );
                (vec![p], n + 1)
            }
            Layout::Wrapped => wrapped_pieces(grid, r_out),
        };
        let energy = NodeEnergy {
            adhesion: Adhesion {
                u: spec.u,
                rho: spec.rho,
                centres: vec![CENTRE],
                images: Vec::new(),
            },
            part: Part::Total,
        };
        let mut nlp = Nlp::new(nvars);
        let rho = spec.rho;
        let clearance = |_: usize| {
            vec![(
                String::new(),
                Clearance {
                    centre: CENTRE,
                    d_min: -CLEARANCE_DEPTH * rho,
                    image: None,
                    moving: None,
                },
            )]
        };
        add_profile_terms(
            &mut nlp,
            &pieces,
            grid.layout,
            &energy,
            spec.neck_min,
            r_out,
            &clearance,
        );
        SingleModel {
            spec: spec.clone(),
            grid: grid.clone(),
            pieces,
            nlp,
            energy,
        }
    }

    /// The start vector: the shape interpolated onto this grid.
    pub fn initial(&self, shape: &Shape) -> Result<Vec<f64>, String> {
        let mut x = vec![0.0; self.nlp.num_vars()];
        let r_out = self.spec.outer_radius;
        let z_at = |r: f64, from: usize| -> Result<(usize, f64), String> {
            shape
                .crossing(0, r, from)
                .map(|(k, _, z)| (k, z))
                .ok_or_else(|| format!("the start shape does not reach r = {r:.3}"))
        };
        match self.grid.layout {
            Layout::Cap => {
                let pc = &self.pieces[0];
                for i in 0..=pc.n() {
                    let r = pc.map_at(i).0 * r_out;
                    let z = if i == 0 {
                        shape.points[0].1
                    } else {
                        z_at(r, 0)?.1
                    };
                    set(&mut x, pc.free[i], z);
                }
            }
            Layout::Wrapped => {
                let fj = shape
                    .angle_point_after_steepest(FLARE_JUNCTION_ANGLE)
                    .ok_or("the start shape never turns steeper than 45°")?;
                initial_wrapped(&self.pieces, shape, r_out, fj, &mut x)?;
            }
        }
        Ok(x)
    }

    /// The profile at x as a polyline from the pole outwards.
    pub fn shape(&self, x: &[f64]) -> Shape {
        Shape::of_pieces(&self.pieces, x)
    }
}

/// Interpolate `shape` onto the wrapped layout's `pieces` (the flare out to `r_out`), with
/// the flare junction at `flare_junction` (segment, point) of the shape.
pub(crate) fn initial_wrapped(
    pieces: &[Piece],
    shape: &Shape,
    r_out: f64,
    flare_junction: (usize, (f64, f64)),
    x: &mut [f64],
) -> Result<(), String> {
    let z_at = |r: f64, from: usize| -> Result<(usize, f64), String> {
        shape
            .crossing(0, r, from)
            .map(|(k, _, z)| (k, z))
            .ok_or_else(|| format!("the start shape does not reach r = {r:.3}"))
    };
    let (pole, belt, flare) = (&pieces[0], &pieces[1], &pieces[2]);
    let (ka, za) = z_at(JUNCTION_RADIUS, 0)?;
    let (kb, (rb, zb)) = flare_junction;
    for i in 0..=pole.n() {
        let r = pole.map_at(i).0 * JUNCTION_RADIUS;
        let z = if i == 0 {
            shape.points[0].1
        } else {
            z_at(r, 0)?.1
        };
        set(x, pole.free[i], z);
    }
    set(x, pole.free[pole.n()], za);
    set(x, belt.start, za);
    set(x, belt.end, zb);
    for i in 1..belt.n() {
        let z = za + belt.map_at(i).0 * (zb - za);
        let (_, _, r) = shape
            .crossing(1, z, ka)
            .ok_or_else(|| format!("the start shape does not reach z = {z:.3}"))?;
        set(x, belt.free[i], r);
    }
    set(x, belt.free[belt.n()], rb);
    set(x, flare.start, rb);
    for i in 1..=flare.n() {
        let r = rb + flare.map_at(i).0 * (r_out - rb);
        set(x, flare.free[i], z_at(r, kb)?.1);
    }
    set(x, flare.free[0], zb);
    // Ghosts: the shape one spacing beyond each junction.
    let (_, _, zg) = shape
        .crossing(0, pole.ghost_coordinate_at(1, 0.0, JUNCTION_RADIUS), 0)
        .ok_or("start shape too short")?;
    set(x, pole.ghosts[1].unwrap(), zg);
    let (_, _, rg) = shape
        .crossing(1, belt.ghost_coordinate_at(0, za, zb), 0)
        .ok_or("start shape too short")?;
    set(x, belt.ghosts[0].unwrap(), rg);
    let (_, _, rg) = shape
        .crossing(1, belt.ghost_coordinate_at(1, za, zb), ka)
        .ok_or("start shape too short")?;
    set(x, belt.ghosts[1].unwrap(), rg);
    let (_, _, zg) = shape
        .crossing_back(0, flare.ghost_coordinate_at(0, rb, r_out), kb + 1)
        .ok_or("start shape too short")?;
    set(x, flare.ghosts[0].unwrap(), zg);
    Ok(())
}

/// The active wrapping limits of a profile built by [`add_profile_terms`]: the neck floor
/// on the belt, the slope limits, the flare's fold-back rows and the flare junction's radius
/// bound.
pub(crate) fn wrapping_limits(solution: &Solution) -> Vec<String> {
    solution
        .active
        .iter()
        .filter(|a| {
            a.name.starts_with("belt.r")
                || a.name.starts_with("slope.")
                || a.name.starts_with("no_fold_back")
                || a.name == "junction.flare.r"
        })
        .map(|a| a.name.clone())
        .collect()
}

/// A grid is re-fitted when the solution would split its points among the pieces
/// differently by more than this fraction (the energy at a given N then depends on the
/// path to the state by much less than its discretisation error).
pub const REFIT_SPLIT: f64 = 0.05;

/// Chart-2 nodes farther from the axis than this are not given a clearance row.
pub const CLEARANCE_RADIUS: f64 = 1.3;

/// Add inequality rows of mixed arity as groups `name`, `name.1`, … (one per arity).
fn add_grouped<T: crate::nlp::LocalTerm>(
    nlp: &mut Nlp,
    name: &str,
    term: T,
    rows: Vec<(Vec<usize>, T::Param)>,
) {
    type Rows<P> = Vec<(Vec<usize>, P)>;
    let mut by_k: Vec<(usize, Rows<T::Param>)> = Vec::new();
    for r in rows {
        if r.0.is_empty() {
            continue;
        }
        match by_k.iter_mut().find(|(k, _)| *k == r.0.len()) {
            Some((_, v)) => v.push(r),
            None => by_k.push((r.0.len(), vec![r])),
        }
    }
    for (j, (_, rows)) in by_k.into_iter().enumerate() {
        let gname = if j == 0 {
            name.to_string()
        } else {
            format!("{name}.{j}")
        };
        nlp.add_local_constraints(gname, ConstraintKind::Inequality, term.clone(), rows);
    }
}

fn set(x: &mut [f64], s: Src, v: f64) {
    if let Src::Var(i) = s {
        x[i] = v;
    }
}

/// A solved (or failed) single-particle state and how it was reached.
pub struct SingleState {
    pub model: SingleModel,
    pub solution: Solution,
    /// The steps taken: start, grid refits, chart switches, continuation.
    pub path: Vec<String>,
}

impl SingleState {
    /// A state rebuilt from a stored grid and solution (to continue a sweep from it).
    pub fn restore(
        spec: &SingleSpec,
        grid: &Grid,
        x: Vec<f64>,
        multipliers: Vec<f64>,
    ) -> Option<Self> {
        let model = SingleModel::build(spec, grid);
        if x.len() != model.nlp.num_vars() || multipliers.len() != model.nlp.num_constraints() {
            return None;
        }
        let solution = Solution::restored(x, multipliers);
        Some(Self {
            model,
            solution,
            path: vec!["restored from a checkpoint".into()],
        })
    }

    pub fn shape(&self) -> Shape {
        self.model.shape(&self.solution.x)
    }

    pub fn observe(&self) -> Observables {
        observe(&self.model.pieces, &self.model.energy, &self.solution.x)
    }

    pub fn layout(&self) -> Layout {
        self.model.grid.layout
    }

    pub fn converged(&self) -> bool {
        self.solution.converged()
    }

    /// Active wrapping constraints (neck floor, fold-back): the state sits on the edge the
    /// constraints draw around the physical branch.
    pub fn wrapping_limits(&self) -> Vec<String> {
        wrapping_limits(&self.solution)
    }

    /// Converged and off the wrapping limits.
    pub fn is_physical(&self) -> bool {
        self.converged() && self.wrapping_limits().is_empty()
    }
}

impl Grid {
    /// The contact bump (centre, width) of the graded piece, if any.
    fn bump(&self) -> Option<(f64, f64)> {
        let k = match self.layout {
            Layout::Cap => 0,
            Layout::Wrapped => 1,
        };
        match self.mappings[k] {
            Mapping::Bump { centre, width, .. } => Some((centre, width)),
            _ => None,
        }
    }

    /// Whether `other` (fitted to a newer shape) differs enough to re-solve on it: the split
    /// of points among the pieces changed, or the contact moved by more than half the bump's
    /// width. Re-fitting until neither happens makes the grid a function of the solution,
    /// not of the start.
    pub(crate) fn should_refit(&self, other: &Grid) -> bool {
        if self.layout != other.layout || self.intervals.len() != other.intervals.len() {
            return true;
        }
        // The split of points among the pieces follows the solution's junctions.
        let moved = self
            .intervals
            .iter()
            .zip(&other.intervals)
            .any(|(&a, &b)| (a as f64 - b as f64).abs() > REFIT_SPLIT * a as f64 + 1.0);
        moved
            || match (self.bump(), other.bump()) {
                (Some((c1, w1)), Some((c2, _))) => (c1 - c2).abs() > 0.5 * w1,
                _ => false,
            }
    }
}

/// Solve in one layout from a shape (or warm from a state in the same layout and grid),
/// re-fitting a graded grid to the solution's contact line until it stays put.
pub fn solve_layout(
    spec: &SingleSpec,
    settings: &Settings,
    layout: Layout,
    shape: &Shape,
    warm: Option<&SingleState>,
) -> Result<SingleState, String> {
    let mut path = Vec::new();
    let reuse = warm.filter(|w| {
        w.layout() == layout
            && w.model.spec.points == spec.points
            && w.model.spec.graded == spec.graded
            && w.model.spec.outer_radius == spec.outer_radius
    });
    // Each model is built once: the one a start vector is interpolated onto is the one
    // solved.
    let (model, x0, lambda) = match reuse {
        Some(w) => {
            path.push(format!("warm start in {}", layout.charts()));
            (
                SingleModel::build(spec, &w.model.grid),
                w.solution.x.clone(),
                Some(w.solution.multipliers.clone()),
            )
        }
        None => {
            let m = SingleModel::build(spec, &Grid::fit(spec, layout, shape)?);
            let x = m.initial(shape)?;
            path.push(format!("start from a shape in {}", layout.charts()));
            (m, x, None)
        }
    };
    let (model, solution) = solve_refitting(settings, model, x0, lambda, &mut path);
    Ok(SingleState {
        model,
        solution,
        path,
    })
}

impl Refit for SingleModel {
    fn nlp(&self) -> &Nlp {
        &self.nlp
    }

    fn refitted(&self, solution: &Solution) -> Option<(Self, Vec<f64>, String)> {
        let sh = self.shape(&solution.x);
        let grid = Grid::fit(&self.spec, self.grid.layout, &sh)
            .ok()
            .filter(|g| self.grid.should_refit(g))?;
        let m = SingleModel::build(&self.spec, &grid);
        let x = m.initial(&sh).ok()?;
        let what = format!(
            "grid refit: {:?} → {:?}",
            self.grid.intervals, m.grid.intervals
        );
        Some((m, x, what))
    }
}

/// Where a solve starts.
pub enum Start<'a> {
    /// From an analytic cap-and-catenoid guess, continuing from an easy state if needed.
    Cold,
    /// From a neighbouring state (a sweep's previous point).
    From(&'a SingleState),
}

/// The polar angle a cold start wraps to: about the ρ → 0 switch at u = 2, smoothed.
pub fn cold_angle(u: f64) -> f64 {
    (90.0 + 55.0 * (1.2 * (u - 2.0)).tanh()).to_radians()
}

impl super::Candidate for SingleState {
    fn solution(&self) -> &Solution {
        &self.solution
    }
    fn is_physical(&self) -> bool {
        SingleState::is_physical(self)
    }
}

/// Solve a state, choosing the charts it needs: a z(r) solution that turns steeper than
/// [`SWITCH_TO_WRAPPED`] is re-solved in the wrapped layout, a wrapped one that never turns
/// steeper than [`SWITCH_TO_CAP`] in z(r) alone; the lower converged energy wins.
pub fn solve_single(
    spec: &SingleSpec,
    settings: &Settings,
    start: Start,
) -> Result<SingleState, String> {
    let (shape, warm, layout) = match start {
        Start::From(prev) => (prev.shape(), Some(prev), prev.layout()),
        Start::Cold => {
            let th = cold_angle(spec.u);
            let layout = if th < 75f64.to_radians() {
                Layout::Cap
            } else {
                Layout::Wrapped
            };
            (cap_and_catenoid(th, spec.outer_radius), None, layout)
        }
    };
    let mut best = solve_layout(spec, settings, layout, &shape, warm)?;
    if warm.is_some() && !best.converged() {
        // Retry from the neighbour's shape on a fresh grid, without its multipliers.
        let retry = solve_layout(spec, settings, layout, &shape, None)?;
        best = better(best, retry);
    }
    // A continuation step that leaves the physical branch is retried in smaller steps.
    if let Some(prev) = warm
        && !best.is_physical()
        && prev.is_physical()
        && let Some(sub) = substeps(spec, settings, prev, SUBSTEPS)
    {
        best = better(best, sub);
    }
    let other = match best.layout() {
        Layout::Cap if best.shape().max_angle() > SWITCH_TO_WRAPPED => Some(Layout::Wrapped),
        Layout::Wrapped if best.shape().max_angle() < SWITCH_TO_CAP => Some(Layout::Cap),
        _ => None,
    };
    if let Some(l) = other {
        let sh = best.shape();
        if let Ok(mut alt) = solve_layout(spec, settings, l, &sh, None) {
            alt.path
                .insert(0, format!("switch charts from {}", best.layout().charts()));
            best = better(best, alt);
        }
    }
    Ok(best)
}

/// Sub-steps a continuation step is split into when it leaves the physical branch.
pub const SUBSTEPS: usize = 4;

/// Continue from `prev` to `spec` in `n` equal steps of (ρ, u); None if a step fails.
fn substeps(
    spec: &SingleSpec,
    settings: &Settings,
    prev: &SingleState,
    n: usize,
) -> Option<SingleState> {
    let (u0, r0) = (prev.model.spec.u, prev.model.spec.rho);
    let mut cur: Option<SingleState> = None;
    for k in 1..=n {
        let t = k as f64 / n as f64;
        let s = SingleSpec {
            u: u0 + t * (spec.u - u0),
            rho: r0 + t * (spec.rho - r0),
            ..spec.clone()
        };
        let from = cur.as_ref().unwrap_or(prev);
        let next = solve_layout(&s, settings, from.layout(), &from.shape(), Some(from)).ok()?;
        if !next.converged() {
            return None;
        }
        cur = Some(next);
    }
    let mut st = cur?;
    st.path.insert(0, format!("continued in {n} sub-steps"));
    Some(st)
}

/// Points of the coarse grid a cold start first solves on.
pub const COARSE_POINTS: usize = 250;

/// A z(r) profile steeper than this (radians) is re-solved with chart 1.
pub const SWITCH_TO_WRAPPED: f64 = 80.0 * PI / 180.0;
/// A wrapped profile never steeper than this is re-solved in z(r) alone.
pub const SWITCH_TO_CAP: f64 = 60.0 * PI / 180.0;

/// Solve from a cold start; if that state is not physical (not converged, or on a wrapping
/// limit), continue from u = 2 (half wrapped, an easy state) in steps towards u and keep
/// the better state.
pub fn solve_cold(spec: &SingleSpec, settings: &Settings) -> Result<SingleState, String> {
    if spec.points > 2 * COARSE_POINTS {
        // Nested iteration: find the contact line on a coarse grid, where each iteration
        // is cheap, then refine (a few Newton steps on the fine grid); grids refine by at
        // most 4× per level, so fine grids start close to their solution.
        // (A uniform coarse grid: grading needs the contact line it is looking for.)
        let coarse_spec = SingleSpec {
            points: (spec.points / 4).max(COARSE_POINTS),
            graded: false,
            ..spec.clone()
        };
        let coarse = solve_cold(&coarse_spec, settings)?;
        if coarse.converged() {
            let mut fine = solve_single(spec, settings, Start::From(&coarse))?;
            if fine.converged() {
                fine.path.insert(
                    0,
                    format!("refined from a {}-point solution", coarse_spec.points),
                );
                return Ok(fine);
            }
        }
    }
    let direct = solve_single(spec, settings, Start::Cold);
    if direct.as_ref().is_ok_and(|s| s.is_physical()) {
        return direct;
    }
    let mut s = SingleSpec {
        u: 2.0,
        ..spec.clone()
    };
    let mut state = solve_single(&s, settings, Start::Cold)?;
    let steps = ((spec.u - 2.0).abs() / 0.25).ceil().max(1.0) as usize;
    for k in 1..=steps {
        s.u = if k == steps {
            spec.u
        } else {
            2.0 + (spec.u - 2.0) * k as f64 / steps as f64
        };
        let next = solve_single(&s, settings, Start::From(&state))?;
        if !next.converged() {
            break;
        }
        state = next;
    }
    // A continuation that stopped short describes another u: it is no answer here.
    if state.model.spec.u != spec.u {
        return direct;
    }
    let mut cont = state;
    cont.path
        .insert(0, format!("continued from u = 2 in {steps} steps"));
    Ok(match direct {
        Ok(d) => better(d, cont),
        Err(_) => cont,
    })
}
