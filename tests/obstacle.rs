//! The SQP solver on a discrete obstacle problem: a string under a uniform load resting on
//! a hump, a miniature of a membrane pressed onto a particle. Started at its own solution
//! without multipliers (as a state refined onto a new grid is), the QP's unconstrained
//! Newton step crosses about 200 of the hump's rows, twice the active-set solve's row
//! limit, while 21 bound the answer (the continuum's contact, checked to a spacing), and
//! those are the rows at their bound at the start. The active-set solve, started from
//! them, must confirm the solution without one interior-point iteration.

use tubewrap::nlp::{ConstraintKind, Nlp, Scalar, Stencil};
use tubewrap::sqp::{ActiveKind, ConstraintRef, Settings, Solution, Sqp, Status};

/// Nodes of the string on [0, 1] (its ends held at 0).
const NODES: usize = 1001;
/// The hump's top and curvature: φ(t) = −TOP − CURVATURE (t − ½)².
const TOP: f64 = 0.1;
const CURVATURE: f64 = 2.0;

/// ½ (x₁ − x₀)² / h, the string's stretching energy over one spacing h (param: 1/h).
struct Stretch;
impl Stencil<2> for Stretch {
    type Param = f64;
    fn eval<D: Scalar>(&self, x: [D; 2], inv_h: &f64) -> D {
        (x[1] - x[0]).powi(2) * (0.5 * inv_h)
    }
}

/// The unit load's work on one node, x h (param: h).
struct Load;
impl Stencil<1> for Load {
    type Param = f64;
    fn eval<D: Scalar>(&self, x: [D; 1], h: &f64) -> D {
        x[0] * *h
    }
    fn is_linear(&self) -> bool {
        true
    }
}

/// The node above the hump, x − φ ≥ 0 (param: φ at the node).
struct Above;
impl Stencil<1> for Above {
    type Param = f64;
    fn eval<D: Scalar>(&self, x: [D; 1], phi: &f64) -> D {
        x[0] - *phi
    }
    fn is_linear(&self) -> bool {
        true
    }
}

fn t(i: usize) -> f64 {
    i as f64 / (NODES - 1) as f64
}

fn hump(t: f64) -> f64 {
    -TOP - CURVATURE * (t - 0.5).powi(2)
}

fn string_on_hump() -> Nlp {
    let h = t(1);
    let mut nlp = Nlp::new(NODES);
    nlp.set_bounds(0, 0.0, 0.0);
    nlp.set_bounds(NODES - 1, 0.0, 0.0);
    let springs = (0..NODES - 1).map(|i| ([i, i + 1], 1.0 / h)).collect();
    nlp.add_objective(Stretch, springs);
    nlp.add_objective(Load, (1..NODES - 1).map(|i| ([i], h)).collect());
    let rows = (1..NODES - 1).map(|i| ([i], hump(t(i)))).collect();
    nlp.add_constraints("above", ConstraintKind::Inequality, Above, rows);
    nlp
}

fn solve(x0: &[f64]) -> Solution {
    let sol = Sqp::default()
        .solve(&string_on_hump(), x0)
        .expect("valid input");
    assert_eq!(sol.status, Status::Converged, "{}", sol.message);
    sol
}

#[test]
fn a_start_at_the_solution_without_multipliers_is_confirmed_by_the_active_set_method() {
    // The free string, x = −t(1 − t)/2, lies below the hump wherever |t − ½| < 0.1.
    let crossed = (1..NODES - 1)
        .filter(|&i| -0.5 * t(i) * (1.0 - t(i)) < hump(t(i)))
        .count();
    let limit = Settings::default().active_set_max_rows;
    assert!(crossed > limit, "{crossed} rows crossed, the limit {limit}");
    let first = solve(&vec![0.0; NODES]);
    // The contact of the continuum: |t − ½| ≤ a = (1 − √0.96)/2 = 0.0101 (the free parts
    // x'' = 1 meet the hump tangentially), 21 nodes; the discrete one within a spacing h.
    let (a, h) = ((1.0 - 0.96f64.sqrt()) / 2.0, t(1));
    let contact: Vec<f64> = first
        .active
        .iter()
        .filter_map(|c| match (c.kind, &c.at) {
            (ActiveKind::Inequality, ConstraintRef::Row { index, .. }) => Some(t(index + 1)),
            _ => None,
        })
        .collect();
    assert!(contact.len() < limit, "{} rows active", contact.len());
    assert!(
        contact.iter().all(|&ti| (ti - 0.5).abs() <= a + h),
        "{contact:?}"
    );
    let inner = (1..NODES - 1)
        .filter(|&i| (t(i) - 0.5).abs() <= a - h)
        .count();
    assert!(
        contact.len() >= inner,
        "{} rows active, {inner} inside",
        contact.len()
    );
    let again = solve(&first.x);
    assert_eq!(again.qp_iterations, 0, "an interior-point QP was solved");
    let df = (again.objective - first.objective).abs();
    assert!(df < 1e-12, "ΔE = {df:e}");
}
