//! The SQP solver on problems of the Hock–Schittkowski collection with published solutions
//! (W. Hock, K. Schittkowski, Test Examples for Nonlinear Programming Codes, 1981).
//! Each test checks x* and f* to 1e-6 and the active set (names of the active inequalities
//! and bounds).

use tubewrap::nlp::{ConstraintKind::*, Nlp};
use tubewrap::sqp::{Solution, SolveError, Sqp, Status};
use tubewrap::stencil;

const INF: f64 = f64::INFINITY;

fn solve(nlp: &Nlp, x0: &[f64]) -> Solution {
    let sol = Sqp::default().solve(nlp, x0).expect("valid input");
    assert_eq!(sol.status, Status::Converged, "{}", sol.message);
    sol
}

fn check(sol: &Solution, x_star: &[f64], f_star: f64, active: &[&str]) {
    for (i, (x, xs)) in sol.x.iter().zip(x_star).enumerate() {
        assert!((x - xs).abs() < 1e-6, "x[{i}] = {x}, expected {xs}");
    }
    assert!(
        (sol.objective - f_star).abs() < 1e-6 * (1.0 + f_star.abs()),
        "f = {}, expected {f_star}",
        sol.objective
    );
    let mut got: Vec<&str> = sol.active.iter().map(|a| a.name.as_str()).collect();
    got.sort();
    let mut want = active.to_vec();
    want.sort();
    assert_eq!(got, want, "active set");
    for a in &sol.active {
        assert!(
            a.multiplier >= -1e-8,
            "{} has multiplier {}",
            a.name,
            a.multiplier
        );
    }
}

#[test]
fn hs001_rosenbrock_with_bound() {
    stencil!(F<2>, |x| (x[1] - x[0] * x[0]).powi(2) * 100.0
        + (-x[0] + 1.0).powi(2));
    let mut nlp = Nlp::new(2);
    nlp.set_bounds(1, -1.5, INF);
    nlp.add_objective(F, vec![([0, 1], ())]);
    let sol = solve(&nlp, &[-2.0, 1.0]);
    check(&sol, &[1.0, 1.0], 0.0, &[]);
}

#[test]
fn hs006_equality_only() {
    stencil!(F<1>, |x| (-x[0] + 1.0).powi(2));
    stencil!(C<2>, |x| (x[1] - x[0] * x[0]) * 10.0);
    let mut nlp = Nlp::new(2);
    nlp.add_objective(F, vec![([0], ())]);
    nlp.add_constraints("c", Equality, C, vec![([0, 1], ())]);
    let sol = solve(&nlp, &[-1.2, 1.0]);
    check(&sol, &[1.0, 1.0], 0.0, &[]);
}

#[test]
fn hs007_equality_nonconvex_objective() {
    stencil!(F<2>, |x| (x[0] * x[0] + 1.0).ln() - x[1]);
    stencil!(C<2>, |x| (x[0] * x[0] + 1.0).powi(2) + x[1] * x[1] - 4.0);
    let mut nlp = Nlp::new(2);
    nlp.add_objective(F, vec![([0, 1], ())]);
    nlp.add_constraints("c", Equality, C, vec![([0, 1], ())]);
    let sol = solve(&nlp, &[2.0, 2.0]);
    check(&sol, &[0.0, 3f64.sqrt()], -(3f64.sqrt()), &[]);
}

#[test]
fn hs015_nonconvex_with_active_inequality_and_bound() {
    stencil!(F<2>, |x| (x[1] - x[0] * x[0]).powi(2) * 100.0
        + (-x[0] + 1.0).powi(2));
    stencil!(C1<2>, |x| x[0] * x[1] - 1.0);
    stencil!(C2<2>, |x| x[0] + x[1] * x[1]);
    let mut nlp = Nlp::new(2);
    nlp.set_bounds(0, -INF, 0.5).set_name(0, "x1");
    nlp.add_objective(F, vec![([0, 1], ())]);
    nlp.add_constraints("c1", Inequality, C1, vec![([0, 1], ())]);
    nlp.add_constraints("c2", Inequality, C2, vec![([0, 1], ())]);
    let sol = solve(&nlp, &[-2.0, 1.0]);
    check(&sol, &[0.5, 2.0], 306.5, &["c1[0]", "x1"]);
}

#[test]
fn hs021_active_lower_bound() {
    stencil!(F<2>, |x| x[0] * x[0] * 0.01 + x[1] * x[1] - 100.0);
    stencil!(linear C<2>, |x| x[0] * 10.0 - x[1] - 10.0);
    let mut nlp = Nlp::new(2);
    nlp.set_bounds(0, 2.0, 50.0).set_name(0, "x1");
    nlp.set_bounds(1, -50.0, 50.0).set_name(1, "x2");
    nlp.add_objective(F, vec![([0, 1], ())]);
    nlp.add_constraints("c", Inequality, C, vec![([0, 1], ())]);
    let sol = solve(&nlp, &[-1.0, -1.0]);
    check(&sol, &[2.0, 0.0], -99.96, &["x1"]);
    // The bound multiplier is ∂f/∂x1 = 0.02 x1 = 0.04.
    assert!((sol.active("x1").unwrap().multiplier - 0.04).abs() < 1e-7);
}

#[test]
fn hs028_linear_equality() {
    stencil!(F<3>, |x| (x[0] + x[1]).powi(2) + (x[1] + x[2]).powi(2));
    stencil!(linear C<3>, |x| x[0] + x[1] * 2.0 + x[2] * 3.0 - 1.0);
    let mut nlp = Nlp::new(3);
    nlp.add_objective(F, vec![([0, 1, 2], ())]);
    nlp.add_constraints("c", Equality, C, vec![([0, 1, 2], ())]);
    let sol = solve(&nlp, &[-4.0, 1.0, 1.0]);
    check(&sol, &[0.5, -0.5, 0.5], 0.0, &[]);
}

#[test]
fn hs035_convex_qp_active_inequality() {
    stencil!(F<3>, |x| -x[0] * 8.0 - x[1] * 6.0 - x[2] * 4.0
        + x[0] * x[0] * 2.0
        + x[1] * x[1] * 2.0
        + x[2] * x[2]
        + x[0] * x[1] * 2.0
        + x[0] * x[2] * 2.0
        + 9.0);
    stencil!(linear C<3>, |x| -x[0] - x[1] - x[2] * 2.0 + 3.0);
    let mut nlp = Nlp::new(3);
    for i in 0..3 {
        nlp.set_bounds(i, 0.0, INF);
    }
    nlp.add_objective(F, vec![([0, 1, 2], ())]);
    nlp.add_constraints("c", Inequality, C, vec![([0, 1, 2], ())]);
    let sol = solve(&nlp, &[0.5, 0.5, 0.5]);
    check(
        &sol,
        &[4.0 / 3.0, 7.0 / 9.0, 4.0 / 9.0],
        1.0 / 9.0,
        &["c[0]"],
    );
    // Published multiplier of the constraint: 2/9.
    assert!((sol.active("c[0]").unwrap().multiplier - 2.0 / 9.0).abs() < 1e-7);
}

#[test]
fn hs039_nonlinear_equalities() {
    stencil!(F<1>, |x| -x[0]);
    stencil!(C1<3>, |x| x[1] - x[0].powi(3) - x[2] * x[2]);
    stencil!(C2<3>, |x| x[0] * x[0] - x[1] - x[2] * x[2]);
    let mut nlp = Nlp::new(4);
    nlp.add_objective(F, vec![([0], ())]);
    nlp.add_constraints("c1", Equality, C1, vec![([0, 1, 2], ())]);
    nlp.add_constraints("c2", Equality, C2, vec![([0, 1, 3], ())]);
    let sol = solve(&nlp, &[2.0, 2.0, 2.0, 2.0]);
    check(&sol, &[1.0, 1.0, 0.0, 0.0], -1.0, &[]);
}

#[test]
fn hs043_rosen_suzuki() {
    stencil!(F<4>, |x| x[0] * x[0]
        + x[1] * x[1]
        + x[2] * x[2] * 2.0
        + x[3] * x[3]
        - x[0] * 5.0
        - x[1] * 5.0
        - x[2] * 21.0
        + x[3] * 7.0);
    stencil!(C1<4>, |x| -x[0] * x[0]
        - x[1] * x[1]
        - x[2] * x[2]
        - x[3] * x[3]
        - x[0]
        + x[1]
        - x[2]
        + x[3]
        + 8.0);
    stencil!(C2<4>, |x| -x[0] * x[0]
        - x[1] * x[1] * 2.0
        - x[2] * x[2]
        - x[3] * x[3] * 2.0
        + x[0]
        + x[3]
        + 10.0);
    stencil!(C3<4>, |x| -x[0] * x[0] * 2.0
        - x[1] * x[1]
        - x[2] * x[2]
        - x[0] * 2.0
        + x[1]
        + x[3]
        + 5.0);
    let mut nlp = Nlp::new(4);
    nlp.add_objective(F, vec![([0, 1, 2, 3], ())]);
    nlp.add_constraints("c1", Inequality, C1, vec![([0, 1, 2, 3], ())]);
    nlp.add_constraints("c2", Inequality, C2, vec![([0, 1, 2, 3], ())]);
    nlp.add_constraints("c3", Inequality, C3, vec![([0, 1, 2, 3], ())]);
    let sol = solve(&nlp, &[0.0; 4]);
    check(&sol, &[0.0, 1.0, 2.0, -1.0], -44.0, &["c1[0]", "c3[0]"]);
    // Published multipliers: λ = (1, 0, 2).
    let lam = &sol.multipliers;
    assert!((lam[0] - 1.0).abs() < 1e-6 && lam[1].abs() < 1e-6 && (lam[2] - 2.0).abs() < 1e-6);
}

#[test]
fn hs065_bounds_and_ball() {
    stencil!(F<3>, |x| (x[0] - x[1]).powi(2)
        + (x[0] + x[1] - 10.0).powi(2) / 9.0
        + (x[2] - 5.0).powi(2));
    stencil!(C<3>, |x| -x[0] * x[0] - x[1] * x[1] - x[2] * x[2] + 48.0);
    let mut nlp = Nlp::new(3);
    nlp.set_bounds(0, -4.5, 4.5);
    nlp.set_bounds(1, -4.5, 4.5);
    nlp.set_bounds(2, -5.0, 5.0);
    nlp.add_objective(F, vec![([0, 1, 2], ())]);
    nlp.add_constraints("ball", Inequality, C, vec![([0, 1, 2], ())]);
    let sol = solve(&nlp, &[-5.0, 5.0, 0.0]);
    check(
        &sol,
        &[3.650461821, 3.650461821, 4.620417050],
        0.9535288567,
        &["ball[0]"],
    );
}

/// HS071 with named bounds x1…x4.
fn hs071() -> Nlp {
    stencil!(F<4>, |x| x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2]);
    stencil!(C1<4>, |x| x[0] * x[1] * x[2] * x[3] - 25.0);
    stencil!(C2<4>, |x| x[0] * x[0]
        + x[1] * x[1]
        + x[2] * x[2]
        + x[3] * x[3]
        - 40.0);
    let mut nlp = Nlp::new(4);
    for i in 0..4 {
        nlp.set_bounds(i, 1.0, 5.0)
            .set_name(i, format!("x{}", i + 1));
    }
    let all = vec![([0, 1, 2, 3], ())];
    nlp.add_objective(F, all.clone());
    nlp.add_constraints("product", Inequality, C1, all.clone());
    nlp.add_constraints("sphere", Equality, C2, all);
    nlp
}

#[test]
fn hs071_nonconvex_with_equality_inequality_and_bounds() {
    let nlp = hs071();
    let sol = solve(&nlp, &[1.0, 5.0, 5.0, 1.0]);
    check(
        &sol,
        &[1.0, 4.74299963, 3.82114998, 1.37940829],
        17.0140173,
        &["product[0]", "x1"],
    );
    // Ipopt's multipliers for this problem: 0.55229366 (product), −0.16146856 (sphere,
    // with L = f − λ c), 1.08787121 (bound on x1).
    assert!((sol.multipliers[0] - 0.55229366).abs() < 1e-6);
    assert!((sol.multipliers[1] + 0.16146856).abs() < 1e-6);
    assert!((sol.active("x1").unwrap().multiplier - 1.08787121).abs() < 1e-6);
}

#[test]
fn hs076_linear_constraints_active_bound() {
    stencil!(F<4>, |x| x[0] * x[0]
        + x[1] * x[1] * 0.5
        + x[2] * x[2]
        + x[3] * x[3] * 0.5
        - x[0] * x[2]
        + x[2] * x[3]
        - x[0]
        - x[1] * 3.0
        + x[2]
        - x[3]);
    stencil!(linear C1<4>, |x| -x[0] - x[1] * 2.0 - x[2] - x[3] + 5.0);
    stencil!(linear C2<4>, |x| -x[0] * 3.0 - x[1] - x[2] * 2.0 + x[3] + 4.0);
    stencil!(linear C3<4>, |x| x[1] + x[2] * 4.0 - 1.5);
    let mut nlp = Nlp::new(4);
    for i in 0..4 {
        nlp.set_bounds(i, 0.0, INF)
            .set_name(i, format!("x{}", i + 1));
    }
    let all = vec![([0, 1, 2, 3], ())];
    nlp.add_objective(F, all.clone());
    nlp.add_constraints("c1", Inequality, C1, all.clone());
    nlp.add_constraints("c2", Inequality, C2, all.clone());
    nlp.add_constraints("c3", Inequality, C3, all);
    let sol = solve(&nlp, &[0.5; 4]);
    check(
        &sol,
        &[3.0 / 11.0, 23.0 / 11.0, 0.0, 6.0 / 11.0],
        -103.0 / 22.0,
        &["c1[0]", "x3"],
    );
}

#[test]
fn inconsistent_linear_constraints_are_infeasible() {
    stencil!(F<2>, |x| x[0] * x[0] + x[1] * x[1]);
    stencil!(linear Ge3<2>, |x| x[0] + x[1] - 3.0);
    stencil!(linear Le1<2>, |x| -x[0] - x[1] + 1.0);
    let mut nlp = Nlp::new(2);
    nlp.add_objective(F, vec![([0, 1], ())]);
    nlp.add_constraints("ge3", Inequality, Ge3, vec![([0, 1], ())]);
    nlp.add_constraints("le1", Inequality, Le1, vec![([0, 1], ())]);
    let sol = Sqp::default().solve(&nlp, &[0.0, 0.0]).unwrap();
    assert_eq!(sol.status, Status::Infeasible, "{}", sol.message);
    assert!(sol.x.iter().all(|v| v.is_finite()));
}

#[test]
fn disc_and_halfplane_that_do_not_meet_are_infeasible() {
    stencil!(F<2>, |x| x[0] + x[1] * 2.0);
    stencil!(Disc<2>, |x| -x[0] * x[0] - x[1] * x[1] + 1.0);
    stencil!(linear Half<2>, |x| x[0] + x[1] - 3.0);
    let mut nlp = Nlp::new(2);
    nlp.add_objective(F, vec![([0, 1], ())]);
    nlp.add_constraints("disc", Inequality, Disc, vec![([0, 1], ())]);
    nlp.add_constraints("half", Inequality, Half, vec![([0, 1], ())]);
    let sol = Sqp::default().solve(&nlp, &[0.1, -0.2]).unwrap();
    assert_eq!(sol.status, Status::Infeasible, "{}", sol.message);
    assert!(sol.x.iter().all(|v| v.is_finite()));
}

#[test]
fn caller_mistakes_are_errors_before_any_iteration() {
    stencil!(F<1>, |x| x[0] * x[0]);
    let crossed = {
        let mut nlp = Nlp::new(1);
        nlp.set_bounds(0, 2.0, 1.0).set_name(0, "x");
        nlp.add_objective(F, vec![([0], ())]);
        nlp
    };
    assert_eq!(
        Sqp::default().solve(&crossed, &[0.0]).unwrap_err(),
        SolveError::CrossedBounds {
            name: "x".into(),
            lower: 2.0,
            upper: 1.0
        }
    );
    let mut nlp = Nlp::new(1);
    nlp.add_objective(F, vec![([0], ())]);
    assert_eq!(
        Sqp::default().solve(&nlp, &[0.0, 1.0]).unwrap_err(),
        SolveError::StartLength {
            expected: 1,
            got: 2
        }
    );
    assert!(matches!(
        Sqp::default().solve(&nlp, &[f64::NAN]),
        Err(SolveError::StartNotFinite { index: 0, .. })
    ));
    assert!(matches!(
        Sqp::default().solve_warm(&nlp, &[0.0], Some(&[1.0])),
        Err(SolveError::MultiplierLength {
            expected: 0,
            got: 1
        })
    ));
    nlp.set_bounds(0, f64::NAN, 1.0);
    assert!(matches!(
        Sqp::default().solve(&nlp, &[0.0]),
        Err(SolveError::NanBound { .. })
    ));
}

#[test]
fn undefined_start_is_a_numerical_failure_not_a_panic() {
    stencil!(F<1>, |x| x[0].ln() + x[0] * x[0]);
    let mut nlp = Nlp::new(1);
    nlp.add_objective(F, vec![([0], ())]);
    let sol = Sqp::default().solve(&nlp, &[-1.0]).unwrap();
    assert_eq!(sol.status, Status::NumericalFailure);
    assert!(!sol.message.is_empty());
}

#[test]
fn unbounded_problem_ends_with_a_failure_status() {
    // f = −x² − x has no minimum and only a maximum as stationary point; the solver must
    // stop with a failure status, finite x, no panic.
    stencil!(F<1>, |x| -x[0] * x[0] - x[0]);
    let mut nlp = Nlp::new(1);
    nlp.add_objective(F, vec![([0], ())]);
    let sol = Sqp::default().solve(&nlp, &[1.0]).unwrap();
    assert_ne!(sol.status, Status::Converged, "{}", sol.message);
    assert!(sol.x.iter().all(|v| v.is_finite()));
}

#[test]
fn superlinear_local_convergence() {
    // HS071 from its standard start: the KKT residual falls superlinearly at the end.
    let nlp = hs071();
    let sol = Sqp::default().solve(&nlp, &[1.0, 5.0, 5.0, 1.0]).unwrap();
    assert_eq!(sol.status, Status::Converged);
    // The residuals down to the QP's accuracy (≈ 1e-9, set by solver.qp_tol).
    let r: Vec<f64> = sol
        .history
        .iter()
        .map(|h| h.kkt.max())
        .take_while(|&r| r > 1e-8)
        .collect();
    let n = r.len();
    assert!(n >= 4, "{r:?}");
    // Ratios of successive residuals over the last three steps shrink towards zero
    // (linear convergence would keep them near a constant).
    let q: Vec<f64> = (n - 3..n).map(|k| r[k] / r[k - 1]).collect();
    assert!(
        q[2] < q[1] && q[1] < q[0] && q[2] < 1e-2,
        "ratios {q:?} of {r:?}"
    );
}

/// A solve whose last iterate passes the convergence test before its Hessian is evaluated
/// (the multipliers of the step that led there, no QP) ends where the full test would:
/// min x₀ + x₁ on the circle x₀² + x₁² = 2 has x* = (−1, −1) and λ* = −1/2 (∇f = λ∇c).
/// The last record is that test's (no QP, no step), and the stationarity recomputed from
/// the exact derivatives at the answer is within the solver's tolerance (1e-8).
#[test]
fn last_iterate_settled_without_its_hessian() {
    stencil!(linear F<2>, |x| x[0] + x[1]);
    stencil!(C<2>, |x| x[0] * x[0] + x[1] * x[1] - 2.0);
    let mut nlp = Nlp::new(2);
    nlp.add_objective(F, vec![([0, 1], ())]);
    nlp.add_constraints("circle", Equality, C, vec![([0, 1], ())]);
    let sol = solve(&nlp, &[-1.3, -0.6]);
    let last = sol.history.last().expect("a history");
    assert!(
        last.qp_iterations == 0 && last.step_norm == 0.0 && sol.history.len() > 1,
        "ended by the first-order test: {:?}",
        sol.history
    );
    for x in &sol.x {
        assert!((x + 1.0).abs() < 1e-8, "x = {:?}", sol.x);
    }
    assert!(
        (sol.multipliers[0] + 0.5).abs() < 1e-8,
        "λ = {:?}",
        sol.multipliers
    );
    let d = nlp.dense_derivatives(&sol.x, &sol.multipliers);
    let l = sol.multipliers[0];
    for j in 0..2 {
        let r = d.gradient[j] - l * d.jacobian[0][j];
        assert!(r.abs() < 1e-8, "stationarity {r:e} in x[{j}]");
    }
}
