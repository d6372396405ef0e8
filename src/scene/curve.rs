//! A membrane profile as a chain of chart pieces, discretised by finite differences.
//!
//! A piece is one chart — r(z) (chart 1) or z(r) (chart 2) — on a mapped grid: the chart
//! coordinate runs from `start` to `end` (constants or problem variables) as
//! p = start + φ(s)(end − start) for nodes s_i = i/n, and the other coordinate is a free
//! value at every node. Every geometric quantity at a node (the point, and its first and
//! second derivatives in s) is affine in the local variables, so one parametric formula
//! ([`crate::physics::bending_parametric`]) serves both charts and every grid: central
//! differences inside (and at a junction, through a ghost node tied to the neighbouring
//! piece's curve by [`OnCurve`]), second-order one-sided differences at free ends. One-sided
//! differences with C² matching at junctions converged only at first order: the minimiser
//! kinks the join.

use crate::mesh::Mapping;
use crate::nlp::{LocalTerm, MAX_LOCAL_ARITY, Scalar};
use crate::physics::{
    CurvePoint, Particle, area_parametric, bending_parametric, excess_area_parametric, morse,
};
use num_dual::Dual2SVec64;
use smallvec::SmallVec;

/// A quantity that is either a problem variable or a constant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Src {
    Var(usize),
    Const(f64),
}

impl Src {
    pub fn value(&self, x: &[f64]) -> f64 {
        match *self {
            Src::Var(i) => x[i],
            Src::Const(c) => c,
        }
    }
}

/// Which coordinate a piece is parametrised by.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum Chart {
    /// Chart 1: r(z), the free values are radii.
    #[serde(rename = "r(z)")]
    RofZ,
    /// Chart 2: z(r), the free values are heights.
    #[serde(rename = "z(r)")]
    ZofR,
}

/// c + Σ w_k x_k over a term's local variables. A node's geometry holds six or more of
/// these, nearly all of at most four entries: kept inline, building a 1000-point model
/// spent a tenth of a warm solve in their allocations.
#[derive(Clone, Debug, Default)]
pub struct Lin {
    pub c: f64,
    pub w: SmallVec<[(u8, f64); 4]>,
}

impl Lin {
    /// self − other.
    pub fn sub(&self, other: &Lin) -> Lin {
        let mut out = self.clone();
        out.c -= other.c;
        for &(k, w) in &other.w {
            match out.w.iter_mut().find(|(kk, _)| *kk == k) {
                Some(e) => e.1 -= w,
                None => out.w.push((k, -w)),
            }
        }
        out
    }

    #[inline]
    pub fn eval<D: Scalar>(&self, x: &[D]) -> D {
        let mut acc = D::from(self.c);
        for &(k, w) in &self.w {
            acc += x[k as usize] * w;
        }
        acc
    }
}

/// Every scene keeps its nodes at d ≥ −CLEARANCE_DEPTH·ρ: deep in the Morse wall
/// (V(−3ρ) ≈ 360u), so that the energy, not a linearised row the QP runs into, stops a step
/// into a particle.
pub const CLEARANCE_DEPTH: f64 = 3.0;

/// Largest slope |dr/dz| (chart 1) or |dz/dr| (chart 2) between two nodes in any scene
/// (physical states stay well below: the single scene switches charts beyond 80°, a slope of
/// 5.7).
pub const MAX_CHART_SLOPE: f64 = 20.0;

/// The local variables of one term, collected while its affine pieces are built.
#[derive(Clone, Debug)]
pub struct Locals {
    pub vars: Vec<usize>,
}

/// Room for a node's local variables at once: five in a piece whose range moves, more only
/// where moving centres or a spacing join (growing the list one by one had been a tenth of
/// building a model).
const LOCALS_ROOM: usize = 8;

impl Default for Locals {
    fn default() -> Self {
        Self {
            vars: Vec::with_capacity(LOCALS_ROOM),
        }
    }
}

impl Locals {
    fn slot(&mut self, var: usize) -> u8 {
        match self.vars.iter().position(|&v| v == var) {
            Some(k) => k as u8,
            None => {
                self.vars.push(var);
                (self.vars.len() - 1) as u8
            }
        }
    }

    /// The affine combination Σ w·src.
    pub fn lin(&mut self, terms: &[(Src, f64)]) -> Lin {
        let mut out = Lin::default();
        for &(s, w) in terms {
            if w == 0.0 {
                continue;
            }
            match s {
                Src::Const(c) => out.c += w * c,
                Src::Var(v) => {
                    let k = self.slot(v);
                    match out.w.iter_mut().find(|(kk, _)| *kk == k) {
                        Some(e) => e.1 += w,
                        None => out.w.push((k, w)),
                    }
                }
            }
        }
        out
    }
}

/// The point and its s-derivatives at one node, affine in the local variables.
#[derive(Clone, Debug)]
pub struct NodeGeom {
    pub chart: Chart,
    /// Free coordinate and its first and second s-derivatives.
    pub f: [Lin; 3],
    /// Chart coordinate and its first and second s-derivatives.
    pub p: [Lin; 3],
    /// The particle spacing L of a periodic scene (None otherwise).
    pub spacing: Option<Lin>,
    /// Centres of particles that move with the variables.
    pub centres: Vec<Lin>,
}

impl NodeGeom {
    /// L at the local variables, if the scene is periodic.
    #[inline]
    pub fn spacing<D: Scalar>(&self, x: &[D]) -> Option<D> {
        self.spacing.as_ref().map(|l| l.eval(x))
    }

    /// The moving centres at the local variables, evaluated as they are consumed.
    #[inline]
    pub fn moving<'a, D: Scalar>(&'a self, x: &'a [D]) -> impl Iterator<Item = D> + 'a {
        self.centres.iter().map(move |l| l.eval(x))
    }

    /// The affine forms of the point and its s-derivatives.
    pub fn lins(&self) -> CurvePoint<&Lin> {
        let ([f, fs, fss], [p, ps, pss]) = (&self.f, &self.p);
        match self.chart {
            Chart::RofZ => CurvePoint {
                r: f,
                rs: fs,
                rss: fss,
                z: p,
                zs: ps,
                zss: pss,
            },
            Chart::ZofR => CurvePoint {
                r: p,
                rs: ps,
                rss: pss,
                z: f,
                zs: fs,
                zss: fss,
            },
        }
    }

    #[inline]
    pub fn eval<D: Scalar>(&self, x: &[D]) -> CurvePoint<D> {
        self.lins().map(|l| l.eval(x))
    }
}

/// One chart piece of a profile.
#[derive(Clone, Debug)]
pub struct Piece {
    pub chart: Chart,
    /// The free coordinate at nodes 0..=n.
    pub free: Vec<Src>,
    /// The chart coordinate at s = 0 and s = 1.
    pub start: Src,
    pub end: Src,
    pub mapping: Mapping,
    /// Ghost values one spacing before s = 0 and after s = 1: with a ghost, the end node
    /// uses central differences (its value is tied to the neighbouring piece's curve by an
    /// [`OnCurve`] constraint).
    pub ghosts: [Option<Src>; 2],
    /// L = factor · x[var] for a periodic scene: the particle images' spacing.
    pub spacing: Option<(usize, f64)>,
    /// Centres of particles that move with the variables, each Σ w·src.
    pub centres: Vec<Vec<(Src, f64)>>,
    nodes: Vec<(f64, f64, f64)>,
    ghost_map: [(f64, f64, f64); 2],
}

/// A difference stencil's sources and weights, inline (at most four).
type Difference = SmallVec<[(Src, f64); 4]>;

// Difference weights in s (times 1/h and 1/h²): central, and second order one-sided.
const D1_CENTRAL: [(isize, f64); 2] = [(-1, -0.5), (1, 0.5)];
const D2_CENTRAL: [(isize, f64); 3] = [(-1, 1.0), (0, -2.0), (1, 1.0)];
const D1_FORWARD: [(isize, f64); 3] = [(0, -1.5), (1, 2.0), (2, -0.5)];
const D2_FORWARD: [(isize, f64); 4] = [(0, 2.0), (1, -5.0), (2, 4.0), (3, -1.0)];

impl Piece {
    /// A piece with `free.len() − 1` intervals (at least 3).
    pub fn new(chart: Chart, free: Vec<Src>, start: Src, end: Src, mapping: Mapping) -> Self {
        assert!(free.len() >= 4, "a piece needs at least 3 intervals");
        let n = free.len() - 1;
        let nodes = mapping.nodes(n);
        let h = 1.0 / n as f64;
        Self {
            chart,
            free,
            start,
            end,
            mapping,
            ghosts: [None, None],
            spacing: None,
            centres: Vec::new(),
            nodes,
            ghost_map: [mapping.eval(-h), mapping.eval(1.0 + h)],
        }
    }

    /// The same piece with ghost values at its start and/or end.
    pub fn with_ghosts(mut self, start: Option<Src>, end: Option<Src>) -> Self {
        self.ghosts = [start, end];
        self
    }

    /// The same piece in a periodic scene with spacing L = factor · x[var].
    pub fn with_spacing(mut self, var: usize, factor: f64) -> Self {
        self.spacing = Some((var, factor));
        self
    }

    /// The same piece with particles whose centres move with the variables.
    pub fn with_centres(mut self, centres: Vec<Vec<(Src, f64)>>) -> Self {
        self.centres = centres;
        self
    }

    /// L at x, if periodic.
    pub fn spacing_value(&self, x: &[f64]) -> Option<f64> {
        self.spacing.map(|(v, f)| f * x[v])
    }

    /// The moving centres at x.
    pub fn centre_values(&self, x: &[f64]) -> Vec<f64> {
        self.centres
            .iter()
            .map(|c| c.iter().map(|&(s, w)| w * s.value(x)).sum())
            .collect()
    }

    fn spacing_lin(&self, loc: &mut Locals) -> Option<Lin> {
        self.spacing.map(|(v, f)| loc.lin(&[(Src::Var(v), f)]))
    }

    fn centre_lins(&self, loc: &mut Locals) -> Vec<Lin> {
        self.centres.iter().map(|c| loc.lin(c)).collect()
    }

    /// The free value at node j (−1 and n + 1 are the ghosts).
    fn free_at(&self, j: isize) -> Src {
        let n = self.n() as isize;
        if j < 0 {
            self.ghosts[0].expect("no ghost at the start")
        } else if j > n {
            self.ghosts[1].expect("no ghost at the end")
        } else {
            self.free[j as usize]
        }
    }

    /// φ at node j (−1 and n + 1 included).
    fn map_ext(&self, j: isize) -> (f64, f64, f64) {
        let n = self.n() as isize;
        if j < 0 {
            self.ghost_map[0]
        } else if j > n {
            self.ghost_map[1]
        } else {
            self.nodes[j as usize]
        }
    }

    /// The chart coordinate of ghost 0 (before the start) or 1 (after the end) when the
    /// piece's range is `start`..`end` (the values of its end sources at some x).
    pub fn ghost_coordinate_at(&self, which: usize, start: f64, end: f64) -> f64 {
        let phi = self.ghost_map[which].0;
        start + phi * (end - start)
    }

    /// (free value, chart coordinate) of node j as affine forms.
    pub fn node_lins(&self, j: isize, loc: &mut Locals) -> (Lin, Lin) {
        let phi = self.map_ext(j).0;
        (
            loc.lin(&[(self.free_at(j), 1.0)]),
            loc.lin(&[(self.start, 1.0 - phi), (self.end, phi)]),
        )
    }

    /// Number of intervals.
    pub fn n(&self) -> usize {
        self.free.len() - 1
    }

    /// The grid spacing in s.
    pub fn h(&self) -> f64 {
        1.0 / self.n() as f64
    }

    /// Trapezoid weight of node i in s.
    pub fn weight(&self, i: usize) -> f64 {
        if i == 0 || i == self.n() {
            0.5 * self.h()
        } else {
            self.h()
        }
    }

    /// φ(s_i) etc.
    pub fn map_at(&self, i: usize) -> (f64, f64, f64) {
        self.nodes[i]
    }

    /// The geometry of node i, adding its variables to `loc`.
    pub fn geom(&self, i: usize, loc: &mut Locals) -> NodeGeom {
        let n = self.n() as isize;
        let h = self.h();
        let ii = i as isize;
        let pick = |st: &[(isize, f64)], scale: f64, mirror: bool| -> Difference {
            st.iter()
                .map(|&(o, w)| {
                    let j = if mirror { ii - o } else { ii + o };
                    (self.free_at(j), w * scale)
                })
                .collect()
        };
        let central = (ii > 0 || self.ghosts[0].is_some()) && (ii < n || self.ghosts[1].is_some());
        let (d1, d2) = if central {
            (
                pick(&D1_CENTRAL, 1.0 / h, false),
                pick(&D2_CENTRAL, 1.0 / (h * h), false),
            )
        } else if ii == 0 {
            (
                pick(&D1_FORWARD, 1.0 / h, false),
                pick(&D2_FORWARD, 1.0 / (h * h), false),
            )
        } else if ii == n {
            // Backward differences: mirror the forward ones (first derivative changes sign).
            (
                pick(&D1_FORWARD, -1.0 / h, true),
                pick(&D2_FORWARD, 1.0 / (h * h), true),
            )
        } else {
            (
                pick(&D1_CENTRAL, 1.0 / h, false),
                pick(&D2_CENTRAL, 1.0 / (h * h), false),
            )
        };
        let f = [loc.lin(&[(self.free[i], 1.0)]), loc.lin(&d1), loc.lin(&d2)];
        let (phi, dphi, ddphi) = self.nodes[i];
        let p = [
            loc.lin(&[(self.start, 1.0 - phi), (self.end, phi)]),
            loc.lin(&[(self.start, -dphi), (self.end, dphi)]),
            loc.lin(&[(self.start, -ddphi), (self.end, ddphi)]),
        ];
        let spacing = self.spacing_lin(loc);
        let centres = self.centre_lins(loc);
        NodeGeom {
            chart: self.chart,
            f,
            p,
            spacing,
            centres,
        }
    }

    /// The point of node i only (no derivatives), adding its variables to `loc`.
    pub fn geom_value(&self, i: usize, loc: &mut Locals) -> NodeGeom {
        let phi = self.nodes[i].0;
        NodeGeom {
            chart: self.chart,
            f: [
                loc.lin(&[(self.free[i], 1.0)]),
                Lin::default(),
                Lin::default(),
            ],
            p: [
                loc.lin(&[(self.start, 1.0 - phi), (self.end, phi)]),
                Lin::default(),
                Lin::default(),
            ],
            spacing: self.spacing_lin(loc),
            centres: self.centre_lins(loc),
        }
    }

    /// One [`SlopeLimit`] row per interval: (variables, (Δ free value, Δ chart coordinate)).
    pub fn slope_rows(&self) -> Vec<(Vec<usize>, (Lin, Lin))> {
        (0..self.n())
            .map(|i| {
                let mut loc = Locals::default();
                let (f0, p0) = self.node_lins(i as isize, &mut loc);
                let (f1, p1) = self.node_lins(i as isize + 1, &mut loc);
                (loc.vars, (f1.sub(&f0), p1.sub(&p0)))
            })
            .collect()
    }

    /// The point and derivatives of node i at the solution x.
    pub fn point(&self, x: &[f64], i: usize) -> CurvePoint<f64> {
        Self::at(x, |loc| self.geom(i, loc))
    }

    /// Node i's (r, z) alone, the same values as [`Piece::point`]'s without its differences
    /// (a start shape or a refit reads every node's position).
    pub fn position(&self, x: &[f64], i: usize) -> (f64, f64) {
        let p = Self::at(x, |loc| self.geom_value(i, loc));
        (p.r, p.z)
    }

    /// A node geometry built by `geom` evaluated at the solution x.
    fn at(x: &[f64], geom: impl FnOnce(&mut Locals) -> NodeGeom) -> CurvePoint<f64> {
        let mut loc = Locals::default();
        let g = geom(&mut loc);
        let local: Vec<f64> = loc.vars.iter().map(|&v| x[v]).collect();
        g.eval(&local)
    }

    /// Whether the node's energy density is defined: chart 2 at r = 0 (a pole) is not; its
    /// density vanishes there (the integrand behaves like r), so it is left out.
    pub fn is_pole(&self, i: usize) -> bool {
        self.chart == Chart::ZofR && i == 0 && self.start == Src::Const(0.0)
    }
}

/// The adhesion: Morse potentials of particles centred on the axis.
#[derive(Clone, Debug)]
pub struct Adhesion {
    pub u: f64,
    pub rho: f64,
    /// The particles' shape (every particle of a scene has it).
    pub particle: Particle,
    /// Particle centres on the axis.
    pub centres: Vec<f64>,
    /// Periodic images: particles at k·L for each k listed (L from the node's geometry).
    pub images: Vec<f64>,
}

/// Where a particle of an [`Adhesion`] sits on the axis, with `T` the number type (or the
/// affine form) of a position that moves with the variables.
#[derive(Clone, Copy, Debug)]
pub enum Centre<T> {
    /// A fixed position.
    Fixed(f64),
    /// The periodic image k·L (k, L).
    Image(f64, T),
    /// A centre that moves with the variables.
    Moving(T),
}

impl<D: Scalar> Centre<D> {
    /// The position.
    #[inline]
    pub fn at(self) -> D {
        match self {
            Centre::Fixed(c) => D::from(c),
            Centre::Image(k, l) => l * k,
            Centre::Moving(c) => c,
        }
    }
}

impl Adhesion {
    /// Every particle that acts at a node (`spacing`: L for the images; `moving`: the
    /// centres that move with the variables), in a fixed order.
    #[inline]
    pub fn centres<T: Copy>(
        &self,
        spacing: Option<T>,
        moving: impl IntoIterator<Item = T>,
    ) -> impl Iterator<Item = Centre<T>> {
        let fixed = self.centres.iter().map(|&c| Centre::Fixed(c));
        let images = spacing
            .into_iter()
            .flat_map(|l| self.images.iter().map(move |&k| Centre::Image(k, l)));
        fixed
            .chain(moving.into_iter().map(Centre::Moving))
            .chain(images)
    }

    /// The Morse potential of one particle at axial offset `dz` from its centre.
    #[inline]
    pub fn one<D: Scalar>(&self, r: D, dz: D) -> D {
        morse(self.particle.distance(r, dz), self.u, self.rho)
    }

    /// ΣV at a point (`spacing`, `moving`: as for [`Adhesion::centres`]).
    #[inline]
    pub fn potential<D: Scalar>(
        &self,
        r: D,
        z: D,
        spacing: Option<D>,
        moving: impl IntoIterator<Item = D>,
    ) -> D {
        let mut v = D::from(0.0);
        for c in self.centres(spacing, moving) {
            v += self.one(r, z - c.at());
        }
        v
    }
}

/// Which part of the energy a term computes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Part {
    Total,
    Bending,
    Adhesion,
}

/// What the membrane's area costs at tension σ̃ (model.md, "Membrane tension σ").
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Tension {
    /// σ̃ (A − A_proj): a membrane spanning a frame drawn from a reservoir (single
    /// particle, chains), its profile running from the axis outwards.
    Excess(f64),
    /// σ̃ A: every area comes from the reservoir (a tube's period).
    Area(f64),
}

impl Tension {
    /// σ̃ (zero: the term is left out, so a tensionless energy is unchanged bit for bit).
    pub fn of(sigma: f64, excess: bool) -> Option<Tension> {
        (sigma != 0.0).then_some(match excess {
            true => Tension::Excess(sigma),
            false => Tension::Area(sigma),
        })
    }

    /// The tension's energy per unit parameter at a point.
    #[inline]
    pub fn density<D: Scalar>(&self, p: CurvePoint<D>) -> D {
        match *self {
            Tension::Excess(s) => excess_area_parametric(p) * s,
            Tension::Area(s) => area_parametric(p) * s,
        }
    }
}

/// Energy of one node: trapezoid weight × (bending + adhesion + tension) per unit s.
#[derive(Clone, Debug)]
pub struct NodeEnergy {
    pub adhesion: Adhesion,
    /// None: a tensionless membrane.
    pub tension: Option<Tension>,
    pub part: Part,
}

impl NodeEnergy {
    /// The densities (bending, adhesion) per unit s at a point (`spacing`, `moving`: as for
    /// [`Adhesion::potential`]).
    #[inline]
    pub fn densities<D: Scalar>(
        &self,
        p: CurvePoint<D>,
        spacing: Option<D>,
        moving: impl IntoIterator<Item = D>,
    ) -> (D, D) {
        let be = bending_parametric(p);
        let ad = area_parametric(p) * self.adhesion.potential(p.r, p.z, spacing, moving);
        (be, ad)
    }
}

impl LocalTerm for NodeEnergy {
    type Param = (NodeGeom, f64);
    #[inline]
    fn derivatives(
        &self,
        x: &[f64],
        (g, w): &Self::Param,
        gr: &mut [f64],
        h: &mut [f64],
    ) -> Option<f64> {
        super::node_derivatives::derivatives(self, x, g, *w, gr, h)
    }
    #[inline]
    fn eval<D: Scalar>(&self, x: &[D], (g, w): &Self::Param) -> D {
        let p = g.eval(x);
        let value = match self.part {
            Part::Bending => bending_parametric(p),
            Part::Adhesion => self.densities(p, g.spacing(x), g.moving(x)).1,
            Part::Total => {
                let (be, ad) = self.densities(p, g.spacing(x), g.moving(x));
                match self.tension {
                    Some(t) => be + ad + t.density(p),
                    None => be + ad,
                }
            }
        };
        value * *w
    }
}

/// The membrane beyond the truncation under tension: c · (dz/dr)² at the profile's last node
/// (`crate::physics::far_field_coefficient`).
#[derive(Clone, Copy, Debug)]
pub struct FarField {
    pub coefficient: f64,
}

impl FarField {
    /// The far field of a profile ending at `r_out` under `tension` (none without an
    /// excess-area tension: a tensionless far field is a catenoid, free).
    pub fn of(tension: Option<Tension>, r_out: f64) -> Option<FarField> {
        let Some(Tension::Excess(sigma)) = tension else {
            return None;
        };
        let coefficient = crate::physics::far_field_coefficient(r_out, sigma);
        Some(FarField { coefficient })
    }

    /// Its energy for the profile's last point `p`.
    #[inline]
    pub fn energy<D: Scalar>(&self, p: CurvePoint<D>) -> D {
        let slope = p.zs / p.rs;
        slope * slope * self.coefficient
    }
}

impl LocalTerm for FarField {
    type Param = NodeGeom;
    #[inline]
    fn eval<D: Scalar>(&self, x: &[D], g: &NodeGeom) -> D {
        self.energy(g.eval(x))
    }
}

/// The tangent at a node makes the angle α with the r axis: sin(γ − α) = 0, γ the tangent
/// angle. Places a junction where both charts are well conditioned.
#[derive(Clone, Copy, Debug)]
pub struct TangentAngle;

impl LocalTerm for TangentAngle {
    type Param = (NodeGeom, f64);
    fn eval<D: Scalar>(&self, x: &[D], (g, alpha): &Self::Param) -> D {
        let p = g.eval(x);
        let l = (p.rs * p.rs + p.zs * p.zs).sqrt();
        (p.zs * alpha.cos() - p.rs * alpha.sin()) / l
    }
}

/// Distance of a node from a particle's surface minus a floor: d − d_min ≥ 0.
#[derive(Clone, Copy, Debug)]
pub struct Clearance {
    pub particle: Particle,
    pub centre: f64,
    pub d_min: f64,
    /// For a periodic image: the particle at centre + k·L.
    pub image: Option<f64>,
    /// For a moving particle: its index among the node's moving centres (added to `centre`).
    pub moving: Option<usize>,
}

impl Clearance {
    /// The axial offset from the particle's centre, −centre + Σ c·l: the node's z, less the
    /// moving centre and the periodic image's shift where there are (one composition for
    /// the value and for the derivatives' rows).
    fn offset<'g>(&self, g: &'g NodeGeom) -> impl Iterator<Item = (&'g Lin, f64)> + use<'g> {
        let z = std::iter::once((g.lins().z, 1.0));
        let moving = self.moving.map(|j| (&g.centres[j], -1.0));
        let image = self.image.zip(g.spacing.as_ref()).map(|(k, sp)| (sp, -k));
        z.chain(moving).chain(image)
    }

    /// The node's r and its axial offset at x, each with its row over the local variables
    /// (both affine in them): the only inputs of the distance.
    fn inputs(&self, x: &[f64], g: &NodeGeom) -> [Row; 2] {
        let start = (-self.centre, [0.0; MAX_LOCAL_ARITY]);
        let dz = self
            .offset(g)
            .fold(start, |acc, (l, c)| add_row(acc, affine_row(x, l, c)));
        [affine_row(x, g.lins().r, 1.0), dz]
    }
}

/// A value affine in the local variables, with its dense row over them.
type Row = (f64, [f64; MAX_LOCAL_ARITY]);

/// c·l at x, with its row.
fn affine_row(x: &[f64], l: &Lin, c: f64) -> Row {
    let mut out = (c * l.eval(x), [0.0; MAX_LOCAL_ARITY]);
    for &(i, w) in &l.w {
        out.1[i as usize] += c * w;
    }
    out
}

/// The sum of two affine values.
fn add_row(a: Row, b: Row) -> Row {
    (a.0 + b.0, std::array::from_fn(|i| a.1[i] + b.1[i]))
}

impl LocalTerm for Clearance {
    type Param = NodeGeom;
    fn eval<D: Scalar>(&self, x: &[D], g: &NodeGeom) -> D {
        let start = D::from(-self.centre);
        let dz = self
            .offset(g)
            .fold(start, |acc, (l, c)| acc + l.eval(x) * c);
        self.particle.distance(g.lins().r.eval(x), dz) - self.d_min
    }

    /// The distance over its two inputs, pulled back ([`through_affine`]): in a chain a
    /// node's clearance rows see its own variables and several moving centres, and one dual
    /// number over all of them had been a sixth of an evaluation.
    fn derivatives(&self, x: &[f64], g: &NodeGeom, grad: &mut [f64], h: &mut [f64]) -> Option<f64> {
        let distance = |[r, dz]: [Dual2SVec64<2>; 2]| self.particle.distance(r, dz) - self.d_min;
        Some(through_affine(
            self.inputs(x, g),
            x.len(),
            grad,
            h,
            distance,
        ))
    }
}

/// f(y) at N inputs y affine in the k local variables (values and rows), with its
/// gradient into `g` and its row-major Hessian into `h` over them: f as a dual number over
/// the N inputs alone, pulled back (∇ = Jᵀ∇f, ∇² = Jᵀ∇²f J; affine inputs add no curvature
/// of their own).
fn through_affine<const N: usize>(
    inputs: [Row; N],
    k: usize,
    g: &mut [f64],
    h: &mut [f64],
    f: impl Fn([Dual2SVec64<N>; N]) -> Dual2SVec64<N>,
) -> f64 {
    let y = f(std::array::from_fn(|n| {
        Dual2SVec64::from_re(inputs[n].0).derivative(n)
    }));
    let rows: [&[f64; MAX_LOCAL_ARITY]; N] = std::array::from_fn(|n| &inputs[n].1);
    let d1 = y.v1.0.unwrap_or(nalgebra::SMatrix::zeros());
    let d2 = y.v2.0.unwrap_or(nalgebra::SMatrix::zeros());
    for a in 0..k {
        g[a] = (0..N).map(|n| d1[(0, n)] * rows[n][a]).sum();
        // (∇²f J) column a.
        let t: [f64; N] = std::array::from_fn(|n| (0..N).map(|m| d2[(n, m)] * rows[m][a]).sum());
        for b in 0..k {
            h[a * k + b] = (0..N).map(|n| t[n] * rows[n][b]).sum();
        }
    }
    y.re
}

/// A ghost point lies on the neighbouring piece's curve: the cubic through four of its
/// nodes, in that piece's chart, evaluated at the ghost's coordinate. Ties two charts
/// together to fourth order in position (second order in curvature), so a junction needs no
/// one-sided differences.
#[derive(Clone, Copy, Debug)]
pub struct OnCurve;

/// The ghost's (r, z) and the other piece's chart and nodes (free value, chart coordinate).
#[derive(Clone, Debug)]
pub struct OnCurveParam {
    pub ghost_r: Lin,
    pub ghost_z: Lin,
    pub chart: Chart,
    pub nodes: Vec<(Lin, Lin)>,
}

impl LocalTerm for OnCurve {
    type Param = OnCurveParam;
    fn eval<D: Scalar>(&self, x: &[D], p: &OnCurveParam) -> D {
        let (gr, gz) = (p.ghost_r.eval(x), p.ghost_z.eval(x));
        // In the other piece's chart: abscissa t (its chart coordinate), ordinate f.
        let (t, f) = match p.chart {
            Chart::RofZ => (gz, gr),
            Chart::ZofR => (gr, gz),
        };
        let pts: Vec<(D, D)> = p
            .nodes
            .iter()
            .map(|(fv, pv)| (pv.eval(x), fv.eval(x)))
            .collect();
        let mut acc = D::from(0.0);
        for (k, &(tk, fk)) in pts.iter().enumerate() {
            let mut l = D::from(1.0);
            for (j, &(tj, _)) in pts.iter().enumerate() {
                if j != k {
                    l = l * (t - tj) / (tk - tj);
                }
            }
            acc += l * fk;
        }
        acc - f
    }
}

/// Join `a`'s end to `b`'s start through their ghosts: a's ghost lies on b's curve (through
/// b's ghost and nodes 0..=2), b's ghost on a's curve (a's nodes n−2..=n and its ghost).
/// Returns the two constraint instances.
pub fn overlap_junction(a: &Piece, b: &Piece) -> Vec<(Vec<usize>, OnCurveParam)> {
    let mut out = Vec::new();
    let na = a.n() as isize;
    for (ghost_of, gj, other, nodes) in [
        (a, na + 1, b, [-1isize, 0, 1, 2]),
        (b, -1, a, [na - 2, na - 1, na, na + 1]),
    ] {
        let mut loc = Locals::default();
        let (gf, gp) = ghost_of.node_lins(gj, &mut loc);
        let (ghost_r, ghost_z) = match ghost_of.chart {
            Chart::RofZ => (gf, gp),
            Chart::ZofR => (gp, gf),
        };
        let nodes = nodes
            .iter()
            .map(|&j| other.node_lins(j, &mut loc))
            .collect();
        out.push((
            loc.vars,
            OnCurveParam {
                ghost_r,
                ghost_z,
                chart: other.chart,
                nodes,
            },
        ));
    }
    out
}

/// A bound on a chart's slope between two nodes, |Δf| ≤ S·Δp (Δp > 0 along a piece), in one
/// row: S·Δp − Δf²/(S·Δp) ≥ 0. Chart 1 at steep slopes, and chart 2 likewise, charge little
/// bending for a jump between two nodes while the adhesive area grows: a spurious mode this
/// rules out.
#[derive(Clone, Copy, Debug)]
pub struct SlopeLimit {
    pub max_slope: f64,
}

impl SlopeLimit {
    /// The row's value from the two differences it bounds: its slack, ≥ 0 where the slope
    /// is within the limit.
    fn slack<D: Scalar>(&self, df: D, dp: D) -> D {
        let sp = dp * self.max_slope;
        sp - df * df / sp
    }
}

impl LocalTerm for SlopeLimit {
    type Param = (Lin, Lin);
    fn eval<D: Scalar>(&self, x: &[D], (df, dp): &(Lin, Lin)) -> D {
        self.slack(df.eval(x), dp.eval(x))
    }

    /// The row over its two inputs, pulled back ([`through_affine`]).
    fn derivatives(
        &self,
        x: &[f64],
        (df, dp): &(Lin, Lin),
        g: &mut [f64],
        h: &mut [f64],
    ) -> Option<f64> {
        let inputs = [affine_row(x, df, 1.0), affine_row(x, dp, 1.0)];
        Some(through_affine(inputs, x.len(), g, h, |[f, p]| {
            self.slack(f, p)
        }))
    }
}

/// An affine row c + Σ w x (pole symmetry, monotone heights, ordered junctions).
#[derive(Clone, Copy, Debug)]
pub struct Affine;

impl LocalTerm for Affine {
    type Param = Lin;
    fn eval<D: Scalar>(&self, x: &[D], l: &Lin) -> D {
        l.eval(x)
    }
    fn is_linear(&self) -> bool {
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A chart-2 piece holding z = f(r) exactly at its nodes.
    fn piece_z_of_r(
        f: impl Fn(f64) -> f64,
        r0: f64,
        r1: f64,
        n: usize,
        m: Mapping,
    ) -> (Piece, Vec<f64>) {
        let nodes = m.nodes(n);
        let x: Vec<f64> = nodes
            .iter()
            .map(|&(t, _, _)| f(r0 + t * (r1 - r0)))
            .collect();
        let free = (0..=n).map(Src::Var).collect();
        (
            Piece::new(Chart::ZofR, free, Src::Const(r0), Src::Const(r1), m),
            x,
        )
    }

    #[test]
    fn position_is_the_point_without_its_differences() {
        // A range that moves with the variables (its ends are variables n + 1 and n + 2).
        let (n, m) = (30, Mapping::bump(0.4, 0.1, 3.0));
        let (_, mut x) = piece_z_of_r(f64::sin, 0.2, 1.4, n, m);
        x.extend([0.2, 1.4]);
        let free = (0..=n).map(Src::Var).collect();
        let (start, end) = (Src::Var(n + 1), Src::Var(n + 2));
        let pc = Piece::new(Chart::ZofR, free, start, end, m);
        for i in 0..=n {
            let p = pc.point(&x, i);
            assert_eq!(pc.position(&x, i), (p.r, p.z), "node {i}");
        }
    }

    #[test]
    fn differences_are_second_order_everywhere() {
        // z = sin(r) on a clustered grid: derivatives at interior and end nodes.
        let m = Mapping::bump(0.4, 0.1, 3.0);
        let mut errs = Vec::new();
        for n in [40, 80, 160] {
            let (pc, x) = piece_z_of_r(f64::sin, 0.2, 1.4, n, m);
            let mut e: f64 = 0.0;
            for i in 0..=n {
                let p = pc.point(&x, i);
                let (z1, z2) = (p.r.cos(), -p.r.sin());
                let zs_exact = z1 * p.rs;
                let zss_exact = z2 * p.rs * p.rs + z1 * p.rss;
                e = e
                    .max((p.zs - zs_exact).abs())
                    .max((p.zss - zss_exact).abs());
            }
            errs.push(e);
        }
        for w in errs.windows(2) {
            let order = (w[0] / w[1]).log2();
            assert!(order > 1.8, "{errs:?}");
        }
    }

    #[test]
    fn cap_energy_converges_at_second_order() {
        // Bending of a cap of polar angle 1 on one chart-2 piece, trapezoid in s.
        let theta: f64 = 1.0;
        let exact = 4.0 * std::f64::consts::PI * (1.0 - theta.cos());
        let term = NodeEnergy {
            adhesion: Adhesion {
                u: 0.0,
                rho: 0.1,
                particle: Particle::SPHERE,
                centres: vec![],
                images: vec![],
            },
            tension: None,
            part: Part::Bending,
        };
        let mut errs = Vec::new();
        for n in [200, 400, 800] {
            let (pc, x) = piece_z_of_r(
                |r| 1.0 - (1.0 - r * r).sqrt(),
                0.0,
                theta.sin(),
                n,
                Mapping::Uniform,
            );
            let mut e = 0.0;
            for i in 0..=n {
                if pc.is_pole(i) {
                    continue;
                }
                let mut loc = Locals::default();
                let g = pc.geom(i, &mut loc);
                let local: Vec<f64> = loc.vars.iter().map(|&v| x[v]).collect();
                e += term.eval(&local, &(g, pc.weight(i)));
            }
            errs.push(e - exact);
        }
        // Pre-asymptotic below n ≈ 200 (the integrand's derivatives grow like (1 − r²)^(−k)).
        let order = (errs[1] / errs[2]).log2();
        assert!(order > 1.8 && order < 2.2, "{errs:?}");
    }
}
