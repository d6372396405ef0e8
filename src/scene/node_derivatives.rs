//! The node energy's exact derivatives by parts. One dual number over all of a node's local
//! variables (five inside a piece whose range moves) pays for every variable in every
//! operation; at 1000 points that was half of a warm solve. Each part of the density reads
//! fewer quantities: the bending's numerator N five of (r, r_s, z_s, r_ss, z_ss) and the
//! bending itself only N, r and |x_s|²; the area element and the tension three, each
//! particle's Morse potential two (r and the axial offset from its centre). Each part is a
//! num-dual number over only those, pulled back to the local variables through the node's
//! geometry, which is affine in them (so the chain rule adds no term of its own: ∇ = Jᵀ∇f,
//! ∇² = Jᵀ∇²f J), or composed with its inner parts by the chain rule of second order; the
//! area element and the potential are multiplied by the product rule. N and |x_s|² of a node
//! with at most five local variables (most nodes: three to five) are dual numbers over those
//! variables directly, which is smaller and needs no pull-back.

use super::curve::{Centre, Lin, NodeEnergy, NodeGeom, Part};
use crate::physics::{CurvePoint, area_parametric, bending_from, bending_numerator, speed_squared};
use num_dual::{Derivative, Dual2SVec64};

/// Value, gradient and Hessian over K local variables.
#[derive(Clone, Copy)]
struct Local<const K: usize> {
    v: f64,
    g: [f64; K],
    h: [[f64; K]; K],
}

impl<const K: usize> Local<K> {
    const ZERO: Self = Self {
        v: 0.0,
        g: [0.0; K],
        h: [[0.0; K]; K],
    };

    /// f(y) at y = J x + c (N inputs; `j` holds the rows of J): f, Jᵀ∇f and Jᵀ∇²f J.
    fn pulled<const N: usize>(f: &Dual2SVec64<N>, j: &[[f64; K]; N]) -> Self {
        let mut out = Self::ZERO;
        out.v = f.re;
        if let Some(d) = &f.v1.0 {
            for (n, row) in j.iter().enumerate() {
                for a in 0..K {
                    out.g[a] += d[(0, n)] * row[a];
                }
            }
        }
        if let Some(d2) = &f.v2.0 {
            let mut t = [[0.0; K]; N]; // ∇²f J
            for n in 0..N {
                for m in 0..N {
                    let c = d2[(n, m)];
                    for a in 0..K {
                        t[n][a] += c * j[m][a];
                    }
                }
            }
            for n in 0..N {
                for a in 0..K {
                    let c = j[n][a];
                    if c != 0.0 {
                        for b in 0..K {
                            out.h[a][b] += c * t[n][b];
                        }
                    }
                }
            }
        }
        out
    }

    /// A dual number over the K local variables themselves.
    fn of(f: &Dual2SVec64<K>) -> Self {
        let mut out = Self::ZERO;
        out.v = f.re;
        if let Some(d) = &f.v1.0 {
            out.g = std::array::from_fn(|a| d[(0, a)]);
        }
        if let Some(d2) = &f.v2.0 {
            out.h = std::array::from_fn(|a| std::array::from_fn(|b| d2[(a, b)]));
        }
        out
    }

    /// An affine input: its value and row, no curvature.
    fn affine(v: f64, row: [f64; K]) -> Self {
        Self {
            v,
            g: row,
            h: [[0.0; K]; K],
        }
    }

    /// g(u(x)) for the inner parts u (over K) and g a dual number over them (M): the chain
    /// rule of second order, ∇²g = Σ g_mn ∇u_m ∇u_nᵀ + Σ g_m ∇²u_m.
    fn composed<const M: usize>(g: &Dual2SVec64<M>, inner: &[Self; M]) -> Self {
        let mut out = Self::ZERO;
        out.v = g.re;
        if let Some(d) = &g.v1.0 {
            for (m, u) in inner.iter().enumerate() {
                let c = d[(0, m)];
                for a in 0..K {
                    out.g[a] += c * u.g[a];
                    for b in 0..K {
                        out.h[a][b] += c * u.h[a][b];
                    }
                }
            }
        }
        if let Some(d2) = &g.v2.0 {
            for (m, um) in inner.iter().enumerate() {
                for (n, un) in inner.iter().enumerate() {
                    let c = d2[(m, n)];
                    for a in 0..K {
                        let ca = c * um.g[a];
                        for b in 0..K {
                            out.h[a][b] += ca * un.g[b];
                        }
                    }
                }
            }
        }
        out
    }

    fn add(&mut self, o: &Self) {
        self.v += o.v;
        for a in 0..K {
            self.g[a] += o.g[a];
            for b in 0..K {
                self.h[a][b] += o.h[a][b];
            }
        }
    }

    /// The product rule: (fg)″ = f g″ + g f″ + f′g′ᵀ + g′f′ᵀ.
    fn times(&self, o: &Self) -> Self {
        let mut out = Self::ZERO;
        out.v = self.v * o.v;
        for a in 0..K {
            out.g[a] = self.v * o.g[a] + o.v * self.g[a];
            for b in 0..K {
                out.h[a][b] = self.v * o.h[a][b]
                    + o.v * self.h[a][b]
                    + self.g[a] * o.g[b]
                    + o.g[a] * self.g[b];
            }
        }
        out
    }
}

/// The dense row of an affine form over K local variables.
fn row<const K: usize>(l: &Lin) -> [f64; K] {
    let mut r = [0.0; K];
    for &(k, w) in &l.w {
        r[k as usize] += w;
    }
    r
}

/// N dual numbers, each seeded on its own direction.
fn seeded<const N: usize>(values: [f64; N]) -> [Dual2SVec64<N>; N] {
    std::array::from_fn(|n| Dual2SVec64::from_re(values[n]).derivative(n))
}

/// The bending density π N²/(r |x_s|⁵): N and |x_s|² over what they read, the density
/// over (N, r, |x_s|²), composed (eight dual operations where the whole density took
/// sixteen).
fn bending<const K: usize>(
    e: &NodeEnergy,
    q: &CurvePoint<f64>,
    rows: &CurvePoint<[f64; K]>,
    p1: &CurvePoint<Dual2SVec64<3>>,
) -> Local<K> {
    let [num, l2] = match K <= BENDING_INPUTS {
        true => numerator_local(q, rows),
        false => numerator_pulled(q, rows),
    };
    let inner = [num, Local::affine(q.r, rows.r), l2];
    let [n, r, l2] = seeded([inner[0].v, inner[1].v, inner[2].v]);
    let mut total = Local::composed(&bending_from(n, r, l2), &inner);
    if let Some(m) = e.spontaneous {
        // The linear term over (N, r_s, z_s), and 2m̃² per unit area over (r, r_s, z_s).
        let outer = [
            inner[0],
            Local::affine(q.rs, rows.rs),
            Local::affine(q.zs, rows.zs),
        ];
        let [n, rs, zs] = seeded([outer[0].v, outer[1].v, outer[2].v]);
        total.add(&Local::composed(&m.linear(n, rs, zs), &outer));
        total.add(&Local::pulled(&m.area(*p1), &[rows.r, rows.rs, rows.zs]));
    }
    total
}

/// The inputs of the bending's numerator: r, r_s, z_s, r_ss, z_ss. A node of at most as
/// many local variables takes N's derivatives over its own variables directly (smaller
/// dual numbers, no pull-back); a node of more over these five, pulled back.
const BENDING_INPUTS: usize = 5;

/// N and |x_s|² as dual numbers over the node's K local variables (each input affine in
/// them: its row as gradient, no curvature).
fn numerator_local<const K: usize>(
    q: &CurvePoint<f64>,
    rows: &CurvePoint<[f64; K]>,
) -> [Local<K>; 2] {
    let lift = |v: f64, row: &[f64; K]| {
        let g = nalgebra::SMatrix::<f64, 1, K>::from_row_slice(row);
        Dual2SVec64::new(v, Derivative::some(g), Derivative::none())
    };
    let p = CurvePoint {
        r: lift(q.r, &rows.r),
        z: Dual2SVec64::from_re(q.z),
        rs: lift(q.rs, &rows.rs),
        zs: lift(q.zs, &rows.zs),
        rss: lift(q.rss, &rows.rss),
        zss: lift(q.zss, &rows.zss),
    };
    let l2 = speed_squared(p);
    [Local::of(&bending_numerator(p, l2)), Local::of(&l2)]
}

/// N and |x_s|² over (r, r_s, z_s, r_ss, z_ss), pulled back to the K local variables.
fn numerator_pulled<const K: usize>(
    q: &CurvePoint<f64>,
    rows: &CurvePoint<[f64; K]>,
) -> [Local<K>; 2] {
    let [r, rs, zs, rss, zss] = seeded([q.r, q.rs, q.zs, q.rss, q.zss]);
    let z = Dual2SVec64::from_re(q.z);
    let p = CurvePoint {
        r,
        z,
        rs,
        zs,
        rss,
        zss,
    };
    let l2 = speed_squared(p);
    let num = bending_numerator(p, l2);
    let j = [rows.r, rows.rs, rows.zs, rows.rss, rows.zss];
    [Local::pulled(&num, &j), Local::pulled(&l2, &j)]
}

/// The point as dual numbers over (r, r_s, z_s), what the area element and the tension read.
fn first_order(q: &CurvePoint<f64>) -> CurvePoint<Dual2SVec64<3>> {
    let [r, rs, zs] = seeded([q.r, q.rs, q.zs]);
    let c = Dual2SVec64::from_re;
    CurvePoint {
        r,
        z: c(q.z),
        rs,
        zs,
        rss: c(q.rss),
        zss: c(q.zss),
    }
}

/// ΣV at the node, each particle over (r, z − its centre).
fn potential<const K: usize>(
    e: &NodeEnergy,
    x: &[f64],
    geom: &NodeGeom,
    q: &CurvePoint<f64>,
    rows: &CurvePoint<[f64; K]>,
) -> Local<K> {
    let mut v = Local::ZERO;
    // Each affine position once, with its row (the spacing serves every image).
    let affine = |l: &Lin| (l.eval(x), row::<K>(l));
    let spacing = geom.spacing.as_ref().map(affine);
    for c in e.adhesion.centres(spacing, geom.centres.iter().map(affine)) {
        let (at, shift): (f64, [f64; K]) = match c {
            Centre::Fixed(c) => (c, [0.0; K]),
            Centre::Image(k, (l, row)) => (l * k, row.map(|w| w * k)),
            Centre::Moving(moving) => moving,
        };
        let [r, dz] = seeded([q.r, q.z - at]);
        let dz_row = std::array::from_fn(|a| rows.z[a] - shift[a]);
        v.add(&Local::pulled(&e.adhesion.one(r, dz), &[rows.r, dz_row]));
    }
    v
}

/// The node's density per unit s (as [`NodeEnergy`]'s `eval` sums it) over K variables.
fn parts<const K: usize>(e: &NodeEnergy, x: &[f64], geom: &NodeGeom) -> Local<K> {
    let l = geom.lins();
    let (q, rows) = (l.map(|l| l.eval(x)), l.map(row::<K>));
    let p1 = first_order(&q);
    let area = || Local::pulled(&area_parametric(p1), &[rows.r, rows.rs, rows.zs]);
    let adhesion = || area().times(&potential(e, x, geom, &q, &rows));
    match e.part {
        Part::Bending => bending(e, &q, &rows, &p1),
        Part::Adhesion => adhesion(),
        Part::Total => {
            let mut total = bending(e, &q, &rows, &p1);
            total.add(&adhesion());
            if let Some(t) = e.tension {
                total.add(&Local::pulled(&t.density(p1), &[rows.r, rows.rs, rows.zs]));
            }
            total
        }
    }
}

/// w × the node's density: the value, the gradient into `g`, the row-major Hessian into `h`.
fn weighted<const K: usize>(d: Local<K>, w: f64, g: &mut [f64], h: &mut [f64]) -> f64 {
    for a in 0..K {
        g[a] = d.g[a] * w;
        for b in 0..K {
            h[a * K + b] = d.h[a][b] * w;
        }
    }
    d.v * w
}

/// The node energy's value and derivatives by parts, for nodes of up to sixteen local
/// variables, as many as the stencils' dispatch (more take the one-dual route: None).
pub(super) fn derivatives(
    e: &NodeEnergy,
    x: &[f64],
    geom: &NodeGeom,
    w: f64,
    g: &mut [f64],
    h: &mut [f64],
) -> Option<f64> {
    macro_rules! by_arity {
        ($($k:literal),*) => {
            match x.len() {
                $($k => Some(weighted(parts::<$k>(e, x, geom), w, g, h)),)*
                _ => None,
            }
        };
    }
    by_arity!(1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16)
}

#[cfg(test)]
mod tests {
    //! The parts against one dual number over all variables (the route they replace).
    use super::*;
    use crate::nlp::LocalTerm;
    use crate::physics::Particle;
    use crate::scene::curve::{Adhesion, Chart, Spontaneous, Tension};

    /// A deterministic pseudo-random number in [0, 1).
    fn uniform(seed: &mut u64) -> f64 {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*seed >> 11) as f64 / (1u64 << 53) as f64
    }

    /// An affine form c + Σ w x over some of K variables.
    fn lin(seed: &mut u64, k: usize, c: f64, scale: f64) -> Lin {
        let mut l = Lin {
            c,
            ..Lin::default()
        };
        for j in 0..k as u8 {
            if uniform(seed) < 0.6 {
                l.w.push((j, scale * (uniform(seed) - 0.5)));
            }
        }
        l
    }

    fn reference<const K: usize>(e: &NodeEnergy, x: &[f64; K], p: &(NodeGeom, f64)) -> Local<K> {
        let d: [Dual2SVec64<K>; K] =
            std::array::from_fn(|a| Dual2SVec64::from_re(x[a]).derivative(a));
        let r = e.eval(&d, p);
        let mut out = Local::ZERO;
        out.v = r.re;
        let (g, h) = (r.v1.0.unwrap(), r.v2.0.unwrap());
        for a in 0..K {
            out.g[a] = g[(0, a)];
            for b in 0..K {
                out.h[a][b] = h[(a, b)];
            }
        }
        out
    }

    /// Nodes of both charts near a particle, with images, moving centres, tension,
    /// spontaneous curvature and a spheroid; every entry within 1e-13 of the largest (round-off of sums of ~30 terms;
    /// the worst measured over these 2400 nodes is 3.2e-14).
    fn check<const K: usize>(seed: &mut u64, part: Part, aspect: f64) {
        let tension = [None, Some(Tension::Excess(0.3)), Some(Tension::Area(0.2))];
        let spontaneous = [
            None,
            Spontaneous::of(0.4, true),
            Spontaneous::of(-0.3, false),
        ];
        let e = NodeEnergy {
            adhesion: Adhesion {
                u: 3.0,
                rho: 0.1,
                particle: Particle::spheroid(aspect),
                centres: vec![0.0],
                images: vec![-1.0, 1.0],
            },
            tension: tension[(uniform(seed) * 3.0) as usize],
            spontaneous: spontaneous[(uniform(seed) * 3.0) as usize],
            part,
        };
        let chart = if uniform(seed) < 0.5 {
            Chart::RofZ
        } else {
            Chart::ZofR
        };
        let f = [
            lin(seed, K, 1.0, 0.4),
            lin(seed, K, 0.5, 3.0),
            lin(seed, K, 0.0, 30.0),
        ];
        let p = [
            lin(seed, K, 0.3, 0.4),
            lin(seed, K, 1.0, 3.0),
            lin(seed, K, 0.0, 30.0),
        ];
        let geom = NodeGeom {
            chart,
            f,
            p,
            spacing: Some(lin(seed, K, 2.2, 0.1)),
            centres: vec![lin(seed, K, 0.1, 0.1)],
            centre_ids: Vec::new(),
        };
        let x: [f64; K] = std::array::from_fn(|_| uniform(seed) - 0.5);
        let param = (geom, 0.01);
        let want = reference(&e, &x, &param);
        let (mut g, mut h) = ([0.0; K], vec![0.0; K * K]);
        let v = e
            .derivatives(&x, &param, &mut g, &mut h)
            .expect("split route");
        let scale = want
            .h
            .iter()
            .flatten()
            .chain(&want.g)
            .fold(want.v.abs(), |m, c| m.max(c.abs()));
        assert_eq!(v, want.v, "values identical bit for bit");
        for a in 0..K {
            assert!((g[a] - want.g[a]).abs() <= 1e-13 * scale, "g[{a}]");
            for b in 0..K {
                assert!(
                    (h[a * K + b] - want.h[a][b]).abs() <= 1e-13 * scale,
                    "h[{a}][{b}]"
                );
            }
        }
    }

    /// The largest difference between a term's own route and one dual number over all K
    /// variables, relative to the largest entry.
    fn own_route_mismatch<T: LocalTerm, const K: usize>(t: &T, p: &T::Param, x: &[f64; K]) -> f64 {
        let d: [Dual2SVec64<K>; K] =
            std::array::from_fn(|a| Dual2SVec64::from_re(x[a]).derivative(a));
        let want = t.eval(&d, p);
        let wg = want.v1.0.unwrap_or(nalgebra::SMatrix::zeros());
        let wh = want.v2.0.unwrap_or(nalgebra::SMatrix::zeros());
        let (mut g, mut h) = ([0.0; K], vec![0.0; K * K]);
        let v = t.derivatives(x, p, &mut g, &mut h).expect("own route");
        let scale = wh
            .iter()
            .chain(wg.iter())
            .fold(want.re.abs(), |m, c| m.max(c.abs()));
        let mut worst = (v - want.re).abs();
        for a in 0..K {
            worst = worst.max((g[a] - wg[(0, a)]).abs());
            for b in 0..K {
                worst = worst.max((h[a * K + b] - wh[(a, b)]).abs());
            }
        }
        worst / scale
    }

    /// A clearance row (a sphere or a spheroid, a moving centre, a periodic image) and a
    /// slope limit at random points.
    fn rows_mismatch<const K: usize>(seed: &mut u64, aspect: f64) -> f64 {
        use crate::scene::curve::{Clearance, SlopeLimit};
        let c = Clearance {
            particle: Particle::spheroid(aspect),
            centre: 0.2,
            d_min: -0.3,
            image: (uniform(seed) < 0.5).then_some(1.0),
            moving: (uniform(seed) < 0.5).then_some(0),
        };
        let lins = |seed: &mut u64, c0: f64| {
            [
                lin(seed, K, c0, 0.4),
                lin(seed, K, 0.5, 3.0),
                lin(seed, K, 0.0, 30.0),
            ]
        };
        let geom = NodeGeom {
            chart: Chart::RofZ,
            f: lins(seed, 1.0),
            p: lins(seed, 0.3),
            spacing: Some(lin(seed, K, 2.2, 0.1)),
            centres: vec![lin(seed, K, 0.1, 0.1)],
            centre_ids: Vec::new(),
        };
        let x: [f64; K] = std::array::from_fn(|_| uniform(seed) - 0.5);
        let slope = SlopeLimit { max_slope: 4.0 };
        let steps = (lin(seed, K, 0.1, 0.2), lin(seed, K, 1.0, 0.2));
        own_route_mismatch(&c, &geom, &x).max(own_route_mismatch(&slope, &steps, &x))
    }

    /// Round-off of the two routes' sums (worst measured over these 1200 cases: 1.4e-15).
    const ROWS_TOL: f64 = 4e-15;

    /// The clearance and slope rows' own routes (a dual number over their two affine
    /// inputs, pulled back) against one dual number over all variables.
    #[test]
    fn rows_through_their_inputs_equal_one_dual_number_over_all_variables() {
        let mut seed = 11;
        let mut worst = 0.0f64;
        for _ in 0..200 {
            for aspect in [1.0, 1.7] {
                worst = worst.max(rows_mismatch::<3>(&mut seed, aspect));
                worst = worst.max(rows_mismatch::<8>(&mut seed, aspect));
                worst = worst.max(rows_mismatch::<13>(&mut seed, aspect));
            }
        }
        eprintln!("rows: worst mismatch {worst:e}");
        assert!(worst <= ROWS_TOL, "worst mismatch {worst:e}");
    }

    #[test]
    fn parts_equal_one_dual_number_over_all_variables() {
        let mut seed = 7;
        for _ in 0..200 {
            for part in [Part::Total, Part::Bending, Part::Adhesion] {
                for aspect in [1.0, 1.7] {
                    check::<3>(&mut seed, part, aspect);
                    check::<5>(&mut seed, part, aspect);
                    check::<8>(&mut seed, part, aspect);
                    check::<13>(&mut seed, part, aspect);
                }
            }
        }
    }
}
