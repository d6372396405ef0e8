//! One chart piece of a profile and the difference stencils that give its node geometry.

use super::*;

/// One chart piece of a profile.
#[derive(Clone, Debug)]
pub struct Piece {
    /// r(z) or z(r).
    pub chart: Chart,
    /// The free coordinate at nodes 0..=n.
    pub free: Vec<Src>,
    /// The chart coordinate at s = 0 and s = 1.
    pub start: Src,
    /// Where the chart coordinate ends.
    pub end: Src,
    /// How the nodes are spread between start and end.
    pub mapping: Mapping,
    /// Ghost values one spacing before s = 0 and after s = 1: with a ghost, the end node
    /// uses central differences (its value is tied to the neighbouring piece's curve by an
    /// [`OnCurve`] constraint).
    pub ghosts: [Option<Src>; 2],
    /// L = factor · x\[var\] for a periodic scene: the particle images' spacing.
    pub spacing: Option<(usize, f64)>,
    /// Centres of particles that move with the variables, each Σ w·src.
    pub centres: Vec<Vec<(Src, f64)>>,
    /// Per moving particle, the first and last node that feel it (empty: every node feels
    /// every particle; see [`crate::scene::reach`]).
    pub reach: Vec<Option<(usize, usize)>>,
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
            reach: Vec::new(),
            nodes,
            ghost_map: [mapping.eval(-h), mapping.eval(1.0 + h)],
        }
    }

    /// The same piece with ghost values at its start and/or end.
    pub fn with_ghosts(mut self, start: Option<Src>, end: Option<Src>) -> Self {
        self.ghosts = [start, end];
        self
    }

    /// The same piece in a periodic scene with spacing L = factor · x\[var\].
    pub fn with_spacing(mut self, var: usize, factor: f64) -> Self {
        self.spacing = Some((var, factor));
        self
    }

    /// The same piece with particles whose centres move with the variables.
    pub fn with_centres(mut self, centres: Vec<Vec<(Src, f64)>>) -> Self {
        self.centres = centres;
        self
    }

    /// The same piece with node `i` feeling moving particle j only where `reach[j]` holds
    /// it (empty: every particle).
    pub fn with_reach(mut self, reach: Vec<Option<(usize, usize)>>) -> Self {
        self.reach = reach;
        self
    }

    /// Whether node `i` feels moving particle `j`.
    pub fn feels(&self, i: usize, j: usize) -> bool {
        self.reach.is_empty() || self.reach[j].is_some_and(|(a, b)| (a..=b).contains(&i))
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

    /// The centres node `i` feels, and which particles they are (empty: all of them).
    fn centre_lins(&self, i: usize, loc: &mut Locals) -> (Vec<Lin>, Vec<usize>) {
        if self.reach.is_empty() {
            return (
                self.centres.iter().map(|c| loc.lin(c)).collect(),
                Vec::new(),
            );
        }
        let ids: Vec<usize> = (0..self.centres.len())
            .filter(|&j| self.feels(i, j))
            .collect();
        (
            ids.iter().map(|&j| loc.lin(&self.centres[j])).collect(),
            ids,
        )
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
        let (centres, centre_ids) = self.centre_lins(i, loc);
        NodeGeom {
            chart: self.chart,
            f,
            p,
            spacing,
            centres,
            centre_ids,
        }
    }

    /// The point of node i only (no derivatives), adding its variables to `loc`.
    pub fn geom_value(&self, i: usize, loc: &mut Locals) -> NodeGeom {
        let phi = self.nodes[i].0;
        let f = [
            loc.lin(&[(self.free[i], 1.0)]),
            Lin::default(),
            Lin::default(),
        ];
        let p = [
            loc.lin(&[(self.start, 1.0 - phi), (self.end, phi)]),
            Lin::default(),
            Lin::default(),
        ];
        let spacing = self.spacing_lin(loc);
        let (centres, centre_ids) = self.centre_lins(i, loc);
        NodeGeom {
            chart: self.chart,
            f,
            p,
            spacing,
            centres,
            centre_ids,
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
