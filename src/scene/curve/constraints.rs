//! The constraint terms: junctions between pieces, the membrane kept outside the particles,
//! tangent angles, slope limits and affine rows.

use super::*;

/// Every scene keeps its nodes at d ≥ −CLEARANCE_DEPTH·ρ: deep in the Morse wall
/// (V(−3ρ) ≈ 360u), so that the energy, not a linearised row the QP runs into, stops a step
/// into a particle.
pub const CLEARANCE_DEPTH: f64 = 3.0;

/// Largest slope |dr/dz| (chart 1) or |dz/dr| (chart 2) between two nodes in any scene
/// (physical states stay well below: the single scene switches charts beyond 80°, a slope of
/// 5.7).
pub const MAX_CHART_SLOPE: f64 = 20.0;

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
    /// The particle.
    pub particle: Particle,
    /// Its centre on the axis.
    pub centre: f64,
    /// The floor of the distance.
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
        let moving = self.moving.map(|j| (g.centre(j), -1.0));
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

    /// The distance over its two inputs, pulled back (by `through_affine`): in a chain a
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
    /// The ghost's r.
    pub ghost_r: Lin,
    /// The ghost's z.
    pub ghost_z: Lin,
    /// The other piece's chart.
    pub chart: Chart,
    /// The other piece's nodes (free value, chart coordinate).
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
    /// The largest slope S.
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

    /// The row over its two inputs, pulled back (by `through_affine`).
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
