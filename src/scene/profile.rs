//! The profile of a membrane that starts at a pole on the axis and leaves for the flat
//! membrane: its layouts of chart pieces, their grids, the energy and constraint terms, and
//! starts interpolated from a shape. The single particle and the chain both use it.
//!
//! - **cap**: one chart-2 piece z(r) from the pole (r = 0) to the truncation radius;
//! - **wrapped**: chart 2 at the pole up to r = [`JUNCTION_RADIUS`], chart 1 r(z) over the
//!   wrapped part (equators, contact lines, necks), and chart 2 again for the catenoidal
//!   flare out to the truncation radius; the second junction sits where the tangent is at
//!   [`FLARE_JUNCTION_ANGLE`] (a constraint), so both charts meet where both are well
//!   conditioned.
//!
//! Constraints: pole symmetry z′(0) = 0; second-order junctions (ghost nodes on the
//! neighbouring piece's curve); every node near a particle keeps d ≥ −[`CLEARANCE_DEPTH`]·ρ;
//! chart-1 radii above the neck floor; a slope limit on every chart; the flare never turns
//! back down onto the particle (z non-decreasing outwards).

use super::curve::{
    Affine, CLEARANCE_DEPTH, Chart, Clearance, FarField, Locals, MAX_CHART_SLOPE, NodeEnergy,
    OnCurve, Piece, SlopeLimit, Src, TangentAngle, overlap_junction,
};
use super::reach::Reach;
use super::roles::{Problem, Role};
use super::shape::Shape;
use super::{Fit, Model, Scene, SceneError, Spec, Start};
use crate::mesh::Mapping;
use crate::nlp::ConstraintKind;
use crate::physics::Particle;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::sync::Arc;

/// Radius of the junction between the pole piece and chart 1 (polar angle 30° on a
/// sphere).
pub const JUNCTION_RADIUS: f64 = 0.5;
/// Tangent angle of the junction between chart 1 and the outer chart 2.
pub const FLARE_JUNCTION_ANGLE: f64 = PI / 4.0;
/// The centre of the first particle, its lower tip at z = 0 (the pole of the membrane is
/// near there): z = a (1 for a sphere).
pub fn first_centre(particle: Particle) -> f64 {
    particle.half_length()
}
/// A grid is re-fitted when the solution would split its points among the pieces
/// differently by more than this fraction (the energy at a given N then depends on the
/// path to the state by much less than its discretisation error).
pub const REFIT_SPLIT: f64 = 0.05;
/// A settled answer's contact bump may sit this fraction of its width from where its state
/// puts it (the bump's move changes E by far less than the solver's tolerance; an exact
/// match would re-solve forever on a continuous quantity).
pub const SETTLED_BUMP: f64 = 0.01;
/// Chart-2 nodes farther from the axis than this are not given a clearance row (the
/// membrane there cannot reach a particle).
pub const CLEARANCE_RADIUS: f64 = 1.3;
/// Points per particle of the coarse grid a cold start first solves on (nested iteration).
pub const COARSE_POINTS: usize = 250;
/// Grids refine by at most this factor per level of nested iteration, so fine grids start
/// close to their solution.
pub const REFINE_FACTOR: usize = 4;
/// The flare junction stays this far inside the truncation radius (the flare keeps a
/// length).
pub const FLARE_MARGIN: f64 = 0.25;
/// Chart 1 keeps at least this length in z.
pub const MIN_BELT_LENGTH: f64 = 0.05;
/// Smallest metric weight of a node (a node of zero width would divide residuals by zero).
const MIN_METRIC: f64 = 1e-6;
/// Smallest tangent of the pole junction's angle used to match grid spacings (a profile
/// nearly flat there would ask for no pole points at all).
const MIN_POLE_TANGENT: f64 = 0.2;
/// Fewest intervals of the belt, and of the pole and flare pieces.
const MIN_BELT_INTERVALS: usize = 8;
const MIN_END_INTERVALS: usize = 4;

/// Which charts a state uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Layout {
    /// z(r) alone.
    Cap,
    /// z(r) at the pole, r(z) over the wrapped part, z(r) for the flare.
    Wrapped,
}

impl Layout {
    /// Which charts it uses, in order.
    pub fn charts(&self) -> &'static str {
        match self {
            Layout::Cap => "z(r)",
            Layout::Wrapped => "z(r) | r(z) | z(r)",
        }
    }

    fn piece_names(&self) -> &'static [&'static str] {
        match self {
            Layout::Cap => &["cap"],
            Layout::Wrapped => &["pole", "belt", "flare"],
        }
    }
}

/// The discretisation: layout, intervals per piece and grid maps.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Grid {
    /// The layout of pieces.
    pub layout: Layout,
    /// Intervals of each piece.
    pub intervals: Vec<usize>,
    /// Node map of each piece.
    pub mappings: Vec<Mapping>,
    /// Which moving particles each node feels (a chain's; empty: all).
    #[serde(default, skip_serializing_if = "Reach::is_all")]
    pub reach: Reach,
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

    /// Whether `other` (fitted to a newer shape) differs at all: another split of points
    /// among the pieces, or a contact bump moved by more than [`SETTLED_BUMP`] of its width.
    /// (An answer settled until it does not holds a grid that is its own state's.)
    pub fn differs(&self, other: &Grid) -> bool {
        let bumps = match (self.bump(), other.bump()) {
            (Some((c1, w1)), Some((c2, _))) => (c1 - c2).abs() > SETTLED_BUMP * w1,
            _ => false,
        };
        self.layout != other.layout || self.intervals != other.intervals || bumps
    }

    /// Whether `other` (fitted to a newer shape) differs enough to re-solve on it: the split
    /// of points among the pieces changed, or the contact moved by more than half the bump's
    /// width. Re-fitting until neither happens makes the grid a function of the solution,
    /// not of the start.
    pub fn should_refit(&self, other: &Grid) -> bool {
        if self.layout != other.layout || self.intervals.len() != other.intervals.len() {
            return true;
        }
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

/// The start on a grid re-fitted to a solution, if the fitted grid differs from the model's
/// by `how`'s rule ([`Grid::should_refit`], [`Grid::differs`]); `initial` interpolates the
/// solution onto a model.
pub fn refit_start<S: Scene<Grid = Grid>>(
    model: &Model<S>,
    fitted: Result<Grid, SceneError>,
    how: Fit,
    initial: impl FnOnce(&Model<S>) -> Result<Vec<f64>, SceneError>,
) -> Option<Start<S>> {
    let differs = |g: &Grid| match how {
        Fit::Moved => model.grid.should_refit(g),
        Fit::Exact => model.grid.differs(g),
    };
    let grid = fitted.ok().filter(differs)?;
    let m = S::build(&model.spec, &grid);
    let x0 = initial(&m).ok()?;
    let (from, to) = (&model.grid.intervals, &m.grid.intervals);
    Some(Start {
        label: format!("grid refit: {from:?} → {to:?}"),
        model: m,
        x0,
        multipliers: None,
    })
}

/// The points of nested iteration's coarse grid for a grid of `points`, a coarse grid
/// having at least `floor`, if the grid is fine enough to need one.
pub fn coarse_points(points: usize, floor: usize) -> Option<usize> {
    (points > 2 * floor).then(|| (points / REFINE_FACTOR).max(floor))
}

/// The analytic start: the particle's surface from its lower tip up to the parameter θ₀
/// (the polar angle, for a sphere), then the catenoid that leaves it tangentially, out to
/// `outer` (dense polyline).
pub fn cap_and_catenoid(theta0: f64, outer: f64, particle: Particle) -> Shape {
    const SEGMENTS: usize = 2000;
    // The catenoid's neck radius, at least this (a cap barely bent needs a finite one).
    const MIN_NECK: f64 = 1e-3;
    let a = particle.half_length();
    let on_particle = |th: f64| {
        let (r, dz) = particle.point(th);
        (r, a + dz)
    };
    let m = SEGMENTS;
    let mut pts: Vec<(f64, f64)> = (0..=m)
        .map(|i| on_particle(theta0 * i as f64 / m as f64))
        .collect();
    let (rc, zc) = on_particle(theta0);
    // (Out to a little beyond the truncation radius, so every node can be interpolated.)
    let reach = 1.05 * outer;
    let (slope, n) = (
        particle.slope(theta0),
        particle.tangent_neck(theta0).max(MIN_NECK),
    );
    if theta0 <= PI / 2.0 {
        // z = z_c + n (acosh(r/n) − acosh(r_c/n)), r from r_c outwards.
        let w0 = (rc / n).max(1.0).acosh();
        for i in 1..=m {
            let r = rc + (reach - rc) * (i as f64 / m as f64);
            pts.push((r, zc + n * ((r / n).acosh() - w0)));
        }
    } else {
        // r = n cosh((z − z_n)/n): from the contact (w_c = asinh(slope) < 0) through the
        // neck (w = 0) up to r = outer.
        let wc = slope.asinh();
        let zn = zc - n * wc;
        let wend = (reach / n).acosh();
        for i in 1..=2 * m {
            let w = wc + (wend - wc) * (i as f64 / (2 * m) as f64);
            pts.push((n * w.cosh(), zn + n * w));
        }
    }
    Shape::new(pts)
}

/// The polar angle a cold start wraps to: about the ρ → 0 switch at u = 2, smoothed.
pub fn cold_angle(u: f64) -> f64 {
    (90.0 + 55.0 * (1.2 * (u - 2.0)).tanh()).to_radians()
}

/// The wrapped layout's grid for `points` in all: the pole and flare pieces get as many
/// points as make their spacing at the junctions equal to the belt's. `alpha`: the tangent
/// angle at the pole junction; `span`: the belt's length in z; `flare`: the flare's length
/// in r.
pub fn wrapped_grid(points: usize, alpha: f64, span: f64, flare: f64, belt: Mapping) -> Grid {
    // Spacing in z of the belt at its ends: span·G/(n g(end)).
    let total = belt.total_density();
    let (g0, g1) = (belt.density(0.0).0, belt.density(1.0).0);
    let cot_a = 1.0 / alpha.tan().max(MIN_POLE_TANGENT);
    // n_p = r_a g0 n_c/(span G cot α_a), n_o = (r_out − r_b) g1 n_c/(span G).
    let fp = JUNCTION_RADIUS * g0 / (span * total * cot_a);
    let fo = flare * g1 / (span * total);
    let avail = points.saturating_sub(1) as f64;
    let nc = ((avail / (1.0 + fp + fo)).round() as usize).max(MIN_BELT_INTERVALS);
    let np = ((fp * nc as f64).round() as usize).max(MIN_END_INTERVALS);
    let no = points.saturating_sub(1 + np + nc).max(MIN_END_INTERVALS);
    Grid {
        layout: Layout::Wrapped,
        intervals: vec![np, nc, no],
        mappings: vec![Mapping::Uniform, belt, Mapping::Uniform],
        reach: Reach::default(),
    }
}

/// The wrapped grid of a shape: its pole junction, the flare junction `(r_b, z_b)` the
/// scene located, and the points split as [`wrapped_grid`] does.
pub fn fit_wrapped<O>(
    spec: &Spec<O>,
    shape: &Shape,
    outer_radius: f64,
    flare_junction: (f64, f64),
    belt: impl FnOnce(f64, f64) -> Mapping,
) -> Result<Grid, SceneError> {
    let (ka, _, za) = shape
        .crossing(0, JUNCTION_RADIUS, 0)
        .ok_or_else(|| SceneError::Shape("the profile does not reach the pole junction".into()))?;
    let (rb, zb) = flare_junction;
    let span = zb - za;
    if span <= 0.0 {
        return Err(SceneError::Shape(
            "the profile's chart-1 part has no length".into(),
        ));
    }
    Ok(wrapped_grid(
        spec.points,
        shape.angle(ka),
        span,
        outer_radius - rb,
        belt(za, span),
    ))
}

/// The wrapped layout's three pieces on `grid` (pole z(r), belt r(z), flare z(r) out to
/// `r_out`) and the number of variables they use. Locals come first, in profile order (each
/// junction's two ghosts between the pieces they join), then the three junction variables
/// z_a, r_b, z_b.
pub fn wrapped_pieces(grid: &Grid, r_out: f64) -> (Vec<Piece>, usize) {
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
    let (c, m) = (Src::Const, &grid.mappings);
    let pole = Piece::new(Chart::ZofR, fp, c(0.0), c(JUNCTION_RADIUS), m[0])
        .with_ghosts(None, Some(Src::Var(gp)));
    let belt = Piece::new(Chart::RofZ, fc, Src::Var(za), Src::Var(zb), m[1])
        .with_ghosts(Some(Src::Var(gc0)), Some(Src::Var(gc1)));
    let flare = Piece::new(Chart::ZofR, fo, Src::Var(rb), c(r_out), m[2])
        .with_ghosts(Some(Src::Var(go)), None);
    (vec![pole, belt, flare], g + 3)
}

/// The single cap piece z(r) on `intervals`, out to `r_out`.
pub fn cap_piece(intervals: usize, mapping: Mapping, r_out: f64) -> Piece {
    let free = (0..=intervals).map(Src::Var).collect();
    Piece::new(
        Chart::ZofR,
        free,
        Src::Const(0.0),
        Src::Const(r_out),
        mapping,
    )
}

/// A clearance row: the node's variables and its geometry.
type ClearanceRow = (Vec<usize>, super::curve::NodeGeom);

/// What the profile terms need besides the pieces.
pub struct ProfileTerms<'a> {
    /// The layout of pieces.
    pub layout: Layout,
    /// The node energy.
    pub energy: &'a NodeEnergy,
    /// The floor of a neck's radius (R).
    pub membrane_thickness: f64,
    /// The truncation radius (R).
    pub r_out: f64,
    /// The clearance groups of piece k: a label for the group name and the term.
    pub clearances: &'a dyn Fn(usize) -> Vec<(String, Clearance)>,
}

impl ProfileTerms<'_> {
    /// The energy of the membrane beyond `r_out` under the energy's tension, at the last
    /// piece's last node (none without tension or without an excess-area reference).
    fn add_far_field(&self, prob: &mut Problem, pieces: &[Piece]) {
        let (Some(term), Some(pc)) = (
            FarField::of(self.energy.tension, self.energy.spontaneous, self.r_out),
            pieces.last(),
        ) else {
            return;
        };
        let mut loc = Locals::default();
        let g = pc.geom(pc.n(), &mut loc);
        prob.nlp.add_local_objective(term, vec![(loc.vars, g)]);
    }
}

impl ProfileTerms<'_> {
    /// The objective and the constraints of a profile of `pieces`: per piece its node
    /// energies, clearance rows, slope limit, metric and names; the pole symmetry; and in the
    /// wrapped layout the junctions, the flare junction's angle, the neck floor, the belt's
    /// length and the flare's no-fold-back rows.
    pub fn add(&self, prob: &mut Problem, pieces: &[Piece]) {
        for (k, (pc, name)) in pieces.iter().zip(self.layout.piece_names()).enumerate() {
            self.add_piece(prob, k, pc, name);
        }
        self.add_far_field(prob, pieces);
        let pc = &pieces[0];
        let mut loc = Locals::default();
        let g = pc.geom(0, &mut loc);
        let symmetry = vec![(loc.vars, g.f[1].clone())];
        prob.constrain(
            Role::Symmetry,
            "pole_symmetry",
            ConstraintKind::Equality,
            Affine,
            symmetry,
        );
        if self.layout == Layout::Wrapped {
            self.add_wrapped(prob, pieces);
        }
    }

    /// Piece k: every node's energy, the clearance rows, the slope limit, and each free
    /// value's metric (the node's quadrature weight in its chart coordinate) and name.
    fn add_piece(&self, prob: &mut Problem, k: usize, pc: &Piece, name: &str) {
        let mut inst = Vec::with_capacity(pc.n() + 1);
        for i in (0..=pc.n()).filter(|&i| !pc.is_pole(i)) {
            let mut loc = Locals::default();
            let g = pc.geom(i, &mut loc);
            inst.push((loc.vars, (g, pc.weight(i))));
        }
        prob.nlp.add_local_objective(self.energy.clone(), inst);
        let mut groups = (self.clearances)(k);
        // Rows are cloned for every group but the last, which takes them.
        let last = groups.pop();
        let rows = self.clearance_rows(pc);
        let felt = |term: &Clearance, i: usize| term.moving.is_none_or(|j| pc.feels(i, j));
        let mut add = |label: String, term: Clearance, rows: Vec<ClearanceRow>| {
            let group = format!("clearance.{name}{label}");
            let kind = ConstraintKind::Inequality;
            prob.constrain(Role::Clearance, &group, kind, term, rows);
        };
        for (label, term) in groups {
            let mine = rows.iter().filter(|(i, _)| felt(&term, *i));
            add(label, term, mine.map(|(_, row)| row.clone()).collect());
        }
        if let Some((label, term)) = last {
            let mine = rows.into_iter().filter(|(i, _)| felt(&term, *i));
            add(label, term, mine.map(|(_, row)| row).collect());
        }
        // No chart runs near-perpendicular to its axis: a jump between two nodes would gain
        // adhesion area for little bending (a spurious mode).
        let lim = SlopeLimit {
            max_slope: MAX_CHART_SLOPE,
        };
        let slope = format!("slope.{name}");
        prob.constrain(
            Role::SlopeLimit,
            &slope,
            ConstraintKind::Inequality,
            lim,
            pc.slope_rows(),
        );
        let span = match self.layout {
            Layout::Cap => self.r_out,
            Layout::Wrapped => 1.0,
        };
        let coordinate = if pc.chart == Chart::RofZ { "r" } else { "z" };
        let family: Arc<str> = format!("{name}.{coordinate}").into();
        for i in 0..=pc.n() {
            if let Src::Var(v) = pc.free[i] {
                let (_, dphi, _) = pc.map_at(i);
                prob.nlp
                    .set_metric(v, (pc.weight(i) * dphi * span).max(MIN_METRIC))
                    .set_indexed_name(v, &family, i);
            }
        }
    }

    /// Clearance rows of a piece, each with its node: every node with a variable that can
    /// reach a particle (chart-2 nodes beyond [`CLEARANCE_RADIUS`] from the piece's start
    /// cannot).
    fn clearance_rows(&self, pc: &Piece) -> Vec<(usize, ClearanceRow)> {
        let fixed = |s: Src, other: f64| match s {
            Src::Const(c) => c,
            Src::Var(_) => other,
        };
        let (r0, r1) = (fixed(pc.start, 0.0), fixed(pc.end, self.r_out));
        let mut rows = Vec::with_capacity(pc.n() + 1);
        for i in 0..=pc.n() {
            if pc.chart == Chart::ZofR && r0 + pc.map_at(i).0 * (r1 - r0) > CLEARANCE_RADIUS {
                continue;
            }
            let mut loc = Locals::default();
            let g = pc.geom_value(i, &mut loc);
            if !loc.vars.is_empty() {
                rows.push((i, (loc.vars, g)));
            }
        }
        rows
    }

    /// The wrapped layout's junctions and limits.
    fn add_wrapped(&self, prob: &mut Problem, pieces: &[Piece]) {
        let (pole, belt, flare) = (&pieces[0], &pieces[1], &pieces[2]);
        let eq = ConstraintKind::Equality;
        for (name, a, b) in [
            ("junction.pole", pole, belt),
            ("junction.flare", belt, flare),
        ] {
            prob.constrain(Role::Junction, name, eq, OnCurve, overlap_junction(a, b));
        }
        let mut loc = Locals::default();
        let g = belt.geom(belt.n(), &mut loc);
        let angle = vec![(loc.vars, (g, FLARE_JUNCTION_ANGLE))];
        prob.constrain(
            Role::Junction,
            "junction.flare.angle",
            eq,
            TangentAngle,
            angle,
        );
        // Chart-1 radii stay above the neck floor.
        for i in 1..=belt.n() {
            if let Src::Var(v) = belt.free[i] {
                prob.bound(v, self.membrane_thickness, f64::INFINITY, Role::NeckFloor);
            }
        }
        let (Src::Var(za), Src::Var(zb), Src::Var(rb)) = (belt.start, belt.end, flare.start) else {
            unreachable!("the wrapped layout's junctions are variables")
        };
        prob.nlp
            .set_name(za, "junction.pole.z")
            .set_name(zb, "junction.flare.z")
            .set_name(rb, "junction.flare.r");
        prob.bound(
            rb,
            self.membrane_thickness,
            self.r_out - FLARE_MARGIN,
            Role::NeckFloor,
        )
        .upper_role(rb, Role::FlareReach);
        let ineq = ConstraintKind::Inequality;
        let mut loc = Locals::default();
        let l = loc.lin(&[
            (Src::Var(zb), 1.0),
            (Src::Var(za), -1.0),
            (Src::Const(1.0), -MIN_BELT_LENGTH),
        ]);
        prob.constrain(
            Role::ChartLength,
            "belt_length",
            ineq,
            Affine,
            vec![(loc.vars, l)],
        );
        // The flare does not fold back: z non-decreasing outwards.
        let rows = (0..flare.n())
            .map(|i| {
                let mut loc = Locals::default();
                let l = loc.lin(&[(flare.free[i + 1], 1.0), (flare.free[i], -1.0)]);
                (loc.vars, l)
            })
            .collect();
        prob.constrain(Role::FoldBack, "no_fold_back", ineq, Affine, rows);
    }
}

/// The clearance of every node from the particle centred at `centre` (or, for a chain, the
/// moving centre `moving`), at d ≥ −[`CLEARANCE_DEPTH`]·ρ.
pub fn clearance(rho: f64, particle: Particle, centre: f64, moving: Option<usize>) -> Clearance {
    Clearance {
        particle,
        centre,
        d_min: -CLEARANCE_DEPTH * rho,
        image: None,
        moving,
    }
}

pub(crate) fn set(x: &mut [f64], s: Src, v: f64) {
    if let Src::Var(i) = s {
        x[i] = v;
    }
}

/// z of `shape` at radius r, searching from segment `from`.
fn z_at(shape: &Shape, r: f64, from: usize) -> Result<(usize, f64), SceneError> {
    shape
        .crossing(0, r, from)
        .map(|(k, _, z)| (k, z))
        .ok_or_else(|| SceneError::Shape(format!("the start shape does not reach r = {r:.3}")))
}

/// Interpolate `shape` onto the cap piece.
///
/// Each node's crossing is searched from the last one's segment, not from the start: the
/// nodes' coordinates move away from the start monotonically, so the first crossing of
/// each lies at or after the last one's (the same segments as searching from the start,
/// in linear time instead of quadratic: 6% of a chain of 8 on 6000 points, perf).
pub fn initial_cap(pc: &Piece, shape: &Shape, r_out: f64, x: &mut [f64]) -> Result<(), SceneError> {
    let mut from = 0;
    for i in 0..=pc.n() {
        let r = pc.map_at(i).0 * r_out;
        let z = if i == 0 {
            shape.points[0].1
        } else {
            let (k, z) = z_at(shape, r, from)?;
            from = k;
            z
        };
        set(x, pc.free[i], z);
    }
    Ok(())
}

/// Interpolate `shape` onto the wrapped layout's `pieces` (the flare out to `r_out`), with
/// the flare junction at `flare_junction` (segment, point) of the shape.
pub fn initial_wrapped(
    pieces: &[Piece],
    shape: &Shape,
    r_out: f64,
    flare_junction: (usize, (f64, f64)),
    x: &mut [f64],
) -> Result<(), SceneError> {
    let (pole, belt, flare) = (&pieces[0], &pieces[1], &pieces[2]);
    let (ka, za) = z_at(shape, JUNCTION_RADIUS, 0)?;
    let (kb, (rb, zb)) = flare_junction;
    initial_cap(pole, shape, JUNCTION_RADIUS, x)?;
    set(x, pole.free[pole.n()], za);
    set(x, belt.start, za);
    set(x, belt.end, zb);
    // (Each node searched from the last one's segment, as in `initial_cap`.)
    let mut from = ka;
    for i in 1..belt.n() {
        let z = za + belt.map_at(i).0 * (zb - za);
        let (k, r) = r_of_z(shape, z, from)?;
        from = k;
        set(x, belt.free[i], r);
    }
    set(x, belt.free[belt.n()], rb);
    set(x, flare.start, rb);
    let mut from = kb;
    for i in 1..=flare.n() {
        let r = rb + flare.map_at(i).0 * (r_out - rb);
        let (k, z) = z_at(shape, r, from)?;
        from = k;
        set(x, flare.free[i], z);
    }
    set(x, flare.free[0], zb);
    initial_ghosts(pieces, shape, r_out, (ka, za), (kb, (rb, zb)), x)
}

/// r of `shape` at height z, searching from segment `from`: (segment, r).
fn r_of_z(shape: &Shape, z: f64, from: usize) -> Result<(usize, f64), SceneError> {
    shape
        .crossing(1, z, from)
        .map(|(k, _, r)| (k, r))
        .ok_or_else(|| SceneError::Shape(format!("the start shape does not reach z = {z:.3}")))
}

/// The ghosts: the shape one spacing beyond each junction.
fn initial_ghosts(
    pieces: &[Piece],
    shape: &Shape,
    r_out: f64,
    (ka, za): (usize, f64),
    (kb, (rb, zb)): (usize, (f64, f64)),
    x: &mut [f64],
) -> Result<(), SceneError> {
    let (pole, belt, flare) = (&pieces[0], &pieces[1], &pieces[2]);
    let short = || SceneError::Shape("start shape too short".into());
    let ghost = |s: Option<Src>| s.expect("the wrapped layout's pieces have ghosts");
    let zg = z_at(shape, pole.ghost_coordinate_at(1, 0.0, JUNCTION_RADIUS), 0)?.1;
    set(x, ghost(pole.ghosts[1]), zg);
    let rg = r_of_z(shape, belt.ghost_coordinate_at(0, za, zb), 0)?.1;
    set(x, ghost(belt.ghosts[0]), rg);
    let rg = r_of_z(shape, belt.ghost_coordinate_at(1, za, zb), ka)?.1;
    set(x, ghost(belt.ghosts[1]), rg);
    let (_, _, zg) = shape
        .crossing_back(0, flare.ghost_coordinate_at(0, rb, r_out), kb + 1)
        .ok_or_else(short)?;
    set(x, ghost(flare.ghosts[0]), zg);
    Ok(())
}
