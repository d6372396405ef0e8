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
//!
//! The parts: [`node`] (sources, affine values and the geometry at a node), [`piece`] (a
//! chart piece and its difference stencils), [`energy`] (the terms whose sum is the energy)
//! and [`constraints`] (the terms that tie pieces together and keep the membrane outside
//! the particles).

use crate::mesh::Mapping;
use crate::nlp::{LocalTerm, MAX_LOCAL_ARITY, Scalar};
use crate::physics::{
    CurvePoint, Particle, area_parametric, bending_numerator, bending_parametric,
    excess_area_parametric, morse, speed_squared,
};
use num_dual::Dual2SVec64;
use smallvec::SmallVec;
use std::f64::consts::PI;

pub mod constraints;
pub mod energy;
pub mod node;
pub mod piece;

pub use constraints::*;
pub use energy::*;
pub use node::*;
pub use piece::*;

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

    /// The polar angle of the unit-sphere cap the quadrature tests integrate over.
    const CAP_ANGLE: f64 = 1.0;

    /// The observed order of `sum(piece, x) − exact` on the cap of [`CAP_ANGLE`] on one
    /// chart-2 piece of 200, 400 and 800 points (pre-asymptotic below n ≈ 200: the
    /// integrand's derivatives grow like (1 − r²)^(−k)).
    fn cap_order(exact: f64, sum: impl Fn(&Piece, &[f64], usize) -> f64) -> (f64, Vec<f64>) {
        let errs: Vec<f64> = [200, 400, 800]
            .into_iter()
            .map(|n| {
                let (pc, x) = piece_z_of_r(
                    |r| 1.0 - (1.0 - r * r).sqrt(),
                    0.0,
                    CAP_ANGLE.sin(),
                    n,
                    Mapping::Uniform,
                );
                let e: f64 = (0..=n)
                    .filter(|&i| !pc.is_pole(i))
                    .map(|i| sum(&pc, &x, i))
                    .sum();
                e - exact
            })
            .collect();
        ((errs[1] / errs[2]).log2(), errs)
    }

    #[test]
    fn cap_energy_converges_at_second_order() {
        // Bending of the cap, 4π(1 − cos θ), trapezoid in s.
        let exact = 4.0 * std::f64::consts::PI * (1.0 - CAP_ANGLE.cos());
        let term = NodeEnergy {
            adhesion: Adhesion {
                u: 0.0,
                rho: 0.1,
                particle: Particle::SPHERE,
                centres: vec![],
                images: vec![],
            },
            tension: None,
            spontaneous: None,
            part: Part::Bending,
        };
        let (order, errs) = cap_order(exact, |pc, x, i| {
            let mut loc = Locals::default();
            let g = pc.geom(i, &mut loc);
            let local: Vec<f64> = loc.vars.iter().map(|&v| x[v]).collect();
            term.eval(&local, &(g, pc.weight(i)))
        });
        assert!(order > 1.8 && order < 2.2, "{errs:?}");
    }

    /// The spontaneous curvature's linear term on the same cap: Σ w (−4πm̃ N/|x_s|²) →
    /// −4m̃ ∫M dA = −4m̃ · 2π(1 − cos θ) for the unit sphere (M = 1), at second order.
    #[test]
    fn mean_curvature_integral_converges_at_second_order() {
        let m = 0.5;
        let exact = -4.0 * m * 2.0 * std::f64::consts::PI * (1.0 - CAP_ANGLE.cos());
        let share = Spontaneous { m, excess: false };
        let (order, errs) = cap_order(exact, |pc, x, i| {
            let p = pc.point(x, i);
            let l2 = speed_squared(p);
            share.linear(bending_numerator(p, l2), p.rs, p.zs) * pc.weight(i)
        });
        assert!(order > 1.8 && order < 2.2, "{errs:?}");
    }
}
