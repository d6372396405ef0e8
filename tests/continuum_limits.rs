//! Discretised variational problems with analytic solutions: the SQP solution must converge
//! to them at the second order of the discretisation.

use tubewrap::problems::{catenary_energy, catenoid, catenoid_parameter, hanging_chain};
use tubewrap::sqp::{Sqp, Status};

fn order(errors: &[f64]) -> Vec<f64> {
    errors.windows(2).map(|w| (w[0] / w[1]).log2()).collect()
}

#[test]
fn catenoid_converges_to_cosh_at_second_order() {
    let (half, radius) = (0.5, 1.0);
    let c = catenoid_parameter(half, radius).unwrap();
    let mut errors = Vec::new();
    for intervals in [50, 100, 200, 400] {
        let (nlp, z, x0) = catenoid(half, radius, intervals);
        let sol = Sqp::default().solve(&nlp, &x0).unwrap();
        assert_eq!(sol.status, Status::Converged, "{}", sol.message);
        let err = sol
            .x
            .iter()
            .zip(&z)
            .map(|(r, z)| (r - c * (z / c).cosh()).abs())
            .fold(0.0, f64::max);
        errors.push(err);
    }
    let p = order(&errors);
    eprintln!("catenoid c = {c}, errors {errors:?}, orders {p:?}");
    // Halving h quarters the error: observed orders within 0.1 of 2.
    assert!(p.iter().all(|p| (p - 2.0).abs() < 0.1), "orders {p:?}");
    assert!(errors[3] < 1e-5);
}

#[test]
fn cops_hanging_chain_energy_converges_at_second_order() {
    let (a, b, length) = (1.0, 3.0, 4.0);
    let exact = catenary_energy(a, b, length);
    // COPS 3.0 reports 5.06852 for this instance.
    assert!((exact - 5.06852).abs() < 1e-4, "exact {exact}");
    let mut errors = Vec::new();
    for nh in [50, 100, 200, 400, 800] {
        let (nlp, x0) = hanging_chain(a, b, length, nh);
        let sol = Sqp::default().solve(&nlp, &x0).unwrap();
        assert_eq!(sol.status, Status::Converged, "nh = {nh}: {}", sol.message);
        let s_end = sol.x[2 * nh + 1];
        assert!((s_end - length).abs() < 1e-8, "length {s_end}");
        errors.push((sol.objective - exact).abs());
    }
    let p = order(&errors);
    eprintln!("chain exact {exact}, errors {errors:?}, orders {p:?}");
    assert!(p.iter().all(|p| (p - 2.0).abs() < 0.1), "orders {p:?}");
}
