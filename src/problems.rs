//! Classic problems with known solutions, built on the generic [`Nlp`] interface. The tests
//! check the solver against them and the benchmarks time it on them.

use crate::nlp::{ConstraintKind, Nlp, Scalar, Stencil};

/// Area element of a surface of revolution on one cell of a uniform grid:
/// 2π h · ½(r_i + r_{i+1}) · √(1 + ((r_{i+1} − r_i)/h)²).
struct RevolvedArea;
impl Stencil<2> for RevolvedArea {
    type Param = f64; // h
    fn eval<D: Scalar>(&self, x: [D; 2], h: &f64) -> D {
        let slope = (x[1] - x[0]) / *h;
        (x[0] + x[1]) * (std::f64::consts::PI * h) * (slope * slope + 1.0).sqrt()
    }
}

/// Potential energy of a chain segment: h · ½(x_i + x_{i+1}) · √(1 + (Δx/h)²).
struct ChainPotential;
impl Stencil<2> for ChainPotential {
    type Param = f64;
    fn eval<D: Scalar>(&self, x: [D; 2], h: &f64) -> D {
        let slope = (x[1] - x[0]) / *h;
        (x[0] + x[1]) * (0.5 * h) * (slope * slope + 1.0).sqrt()
    }
}

/// Running arc length: s_{i+1} − s_i − h √(1 + (Δx/h)²) on variables (x_i, x_{i+1}, s_i, s_{i+1}).
struct ArcLength;
impl Stencil<4> for ArcLength {
    type Param = f64;
    fn eval<D: Scalar>(&self, v: [D; 4], h: &f64) -> D {
        let slope = (v[1] - v[0]) / *h;
        v[3] - v[2] - (slope * slope + 1.0).sqrt() * *h
    }
}

/// x_i − value (pins a node).
struct Pin;
impl Stencil<1> for Pin {
    type Param = f64;
    fn eval<D: Scalar>(&self, x: [D; 1], v: &f64) -> D {
        x[0] - *v
    }
    fn is_linear(&self) -> bool {
        true
    }
}

/// The minimal surface of revolution between two coaxial rings of radius `radius` at
/// z = ±`half_length`, on `intervals` uniform cells: min 2π∫ r √(1 + r'²) dz with r fixed at
/// both ends (by equality constraints). Returns the problem, the grid and a cylinder start.
pub fn catenoid(half_length: f64, radius: f64, intervals: usize) -> (Nlp, Vec<f64>, Vec<f64>) {
    let n = intervals + 1;
    let h = 2.0 * half_length / intervals as f64;
    let z: Vec<f64> = (0..n).map(|i| -half_length + h * i as f64).collect();
    let mut nlp = Nlp::new(n);
    for i in 0..n {
        nlp.set_bounds(i, 1e-6, f64::INFINITY).set_metric(i, h);
    }
    nlp.add_objective(
        RevolvedArea,
        (0..intervals).map(|i| ([i, i + 1], h)).collect(),
    );
    nlp.add_constraints(
        "ring",
        ConstraintKind::Equality,
        Pin,
        vec![([0], radius), ([n - 1], radius)],
    );
    (nlp, z, vec![radius; n])
}

/// The parameter c of the stable catenoid r = c cosh(z/c) through rings of radius `radius`
/// at ±`half_length` (the larger root of c cosh(L/c) = R); None if the rings are too far
/// apart for a catenoid.
pub fn catenoid_parameter(half_length: f64, radius: f64) -> Option<f64> {
    // c cosh(L/c) has its minimum at L/c = t*, t* tanh t* = 1; the stable root is c > L/t*.
    let f = |c: f64| c * (half_length / c).cosh() - radius;
    let t_star = 1.199_678_640_257_734;
    let (mut lo, mut hi) = (half_length / t_star, radius);
    if f(lo) > 0.0 {
        return None;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid) > 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Some(0.5 * (lo + hi))
}

/// The hanging chain of the COPS benchmark set (Dolan, Moré, Munson 2004): a chain of
/// length `length` between heights `a` at t = 0 and `b` at t = 1 minimising its potential
/// energy ∫ x √(1 + x'²) dt, on `intervals` uniform cells.
///
/// The length constraint is written as a running arc length s(t) with s(0) = 0,
/// s(1) = length and s' = √(1 + x'²) on every cell: local equality constraints whose
/// Jacobian rows have four entries, so the solver can convexify along them (one dense
/// integral row would force a Hessian shift and linear convergence). Variables are
/// interleaved, (x_0, s_0, x_1, s_1, …), to keep the Hessian banded. Returns the problem
/// and COPS's rough start for x, the parabola x = 4|b − a| t (t/2 − t_min) + a (a straight
/// line would be a stationary point of the length violation), with s its arc length.
pub fn hanging_chain(a: f64, b: f64, length: f64, intervals: usize) -> (Nlp, Vec<f64>) {
    let n = intervals + 1;
    let h = 1.0 / intervals as f64;
    let (xi, si) = (|i: usize| 2 * i, |i: usize| 2 * i + 1);
    let mut nlp = Nlp::new(2 * n);
    for i in 0..2 * n {
        nlp.set_metric(i, h);
    }
    nlp.add_objective(
        ChainPotential,
        (0..intervals).map(|i| ([xi(i), xi(i + 1)], h)).collect(),
    );
    nlp.add_constraints(
        "arc_length",
        ConstraintKind::Equality,
        ArcLength,
        (0..intervals)
            .map(|i| ([xi(i), xi(i + 1), si(i), si(i + 1)], h))
            .collect(),
    );
    nlp.add_constraints(
        "ends",
        ConstraintKind::Equality,
        Pin,
        vec![
            ([xi(0)], a),
            ([xi(n - 1)], b),
            ([si(0)], 0.0),
            ([si(n - 1)], length),
        ],
    );
    let tmin = if b > a { 0.25 } else { 0.75 };
    let x: Vec<f64> = (0..n)
        .map(|i| {
            let t = i as f64 * h;
            4.0 * (b - a).abs() * t * (0.5 * t - tmin) + a
        })
        .collect();
    let mut v = vec![0.0; 2 * n];
    for i in 0..n {
        v[xi(i)] = x[i];
        if i > 0 {
            v[si(i)] = v[si(i - 1)] + h * (1.0 + ((x[i] - x[i - 1]) / h).powi(2)).sqrt();
        }
    }
    (nlp, v)
}

/// The exact potential energy of the hanging chain: the catenary x = c cosh((t − t0)/c) + m
/// through (0, a) and (1, b) with arc length `length`.
pub fn catenary_energy(a: f64, b: f64, length: f64) -> f64 {
    // Unknowns c, t0 from: c[sinh((1−t0)/c) + sinh(t0/c)] = L, c[cosh((1−t0)/c) − cosh(t0/c)] = b − a.
    let res = |c: f64, t0: f64| {
        let (s1, s0) = ((1.0 - t0) / c, -t0 / c);
        (
            c * (s1.sinh() - s0.sinh()) - length,
            c * (s1.cosh() - s0.cosh()) - (b - a),
        )
    };
    let (mut c, mut t0) = (0.25, 0.5);
    for _ in 0..100 {
        let (f1, f2) = res(c, t0);
        let e = 1e-7;
        let (f1c, f2c) = res(c + e, t0);
        let (f1t, f2t) = res(c, t0 + e);
        let (j11, j12, j21, j22) = (
            (f1c - f1) / e,
            (f1t - f1) / e,
            (f2c - f2) / e,
            (f2t - f2) / e,
        );
        let det = j11 * j22 - j12 * j21;
        let dc = (f1 * j22 - f2 * j12) / det;
        let dt = (j11 * f2 - j21 * f1) / det;
        let damp = if (c - dc) <= 0.0 {
            0.5 * c / dc.abs()
        } else {
            1.0
        };
        c -= damp * dc;
        t0 -= damp * dt;
        if dc.abs() + dt.abs() < 1e-15 {
            break;
        }
    }
    let m = a - c * (t0 / c).cosh();
    let (s0, s1) = (-t0 / c, (1.0 - t0) / c);
    let prim = |s: f64| s / 2.0 + (2.0 * s).sinh() / 4.0;
    c * c * (prim(s1) - prim(s0)) + m * length
}
