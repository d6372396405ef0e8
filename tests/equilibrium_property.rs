//! The equilibrium is a function of the point (issue 29): for random points in the supported
//! ranges of (ρ, u, σ̃, α), `solve`'s equilibrium energy is at most the state any sweep
//! through the point reaches there — upwards, downwards, narrow or wide.

mod common;
use common::{config, num, out_to, read_csv, solve_json};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

/// The points per profile: the property holds on every grid, and 500 keeps a case near 5 s.
const POINTS: usize = 500;
/// Relative slack: a state's energy depends on its path only through the grid it is solved
/// on, and every answer is settled on the grid its own state fits, so the same state agrees
/// to the solver's tolerance (1e-8) — the bound of 1e-6 is kept.
const SAME_STATE: f64 = 1e-6;
/// The sweeps through u: a narrow and a wide one (steps of [`STEP`]), each up and down.
const NARROW: usize = 1;
const WIDE: usize = 3;
const STEP: f64 = 0.2;

/// The energy a sweep over `us` (in that order) reaches at its point `u`.
fn swept(point: (f64, f64, f64, f64), us: &[f64]) -> f64 {
    let (rho, u, sigma, aspect) = point;
    let list: Vec<String> = us.iter().map(|v| format!("{v:.6}")).collect();
    let cfg = config(&format!(
        "[scene]\nkind = \"single\"\n[model]\nrho = {rho}\nu = [{}]\nsigma = {sigma}\naspect = {aspect}\n[grid]\npoints = {POINTS}\n",
        list.join(", ")
    ));
    let dir = tempfile::tempdir().unwrap();
    out_to("run", cfg.path(), dir.path()).success();
    let (head, rows) = read_csv(&dir.path().join("results.csv"));
    let col = |n: &str| head.iter().position(|h| h == n).unwrap();
    let at = format!("{u:.6}").parse::<f64>().unwrap();
    let row = rows
        .iter()
        .find(|r| r[col("u")].parse::<f64>().unwrap() == at)
        .unwrap_or_else(|| panic!("u = {at} in the sweep {list:?}"));
    row[col("E")].parse().unwrap()
}

/// The sweeps' u lists through u: narrow and wide, each upwards and downwards.
fn sweeps(u: f64) -> Vec<Vec<f64>> {
    let mut out = Vec::new();
    for half in [NARROW, WIDE] {
        let up: Vec<f64> = (0..=2 * half)
            .map(|k| u + (k as f64 - half as f64) * STEP)
            .collect();
        let mut down = up.clone();
        down.reverse();
        out.extend([up, down]);
    }
    out
}

fn property() -> Config {
    Config {
        cases: 4,
        // (A fixed seed: the same points on every run; failures are reproducible.)
        rng_seed: RngSeed::Fixed(29),
        failure_persistence: None,
        ..Config::default()
    }
}

proptest! {
    #![proptest_config(property())]

    #[test]
    fn the_equilibrium_of_a_point_is_at_most_what_any_sweep_reaches(
        rho in 0.03f64..0.2,
        u in 1.4f64..4.5,
        sigma in prop_oneof![Just(0.0), 0.0f64..1.0],
        aspect in prop_oneof![Just(1.0), 1.0f64..2.0],
    ) {
        let u = format!("{u:.6}").parse::<f64>().unwrap();
        let (rs, us, ss, aa) = (rho.to_string(), u.to_string(), sigma.to_string(), aspect.to_string());
        let pts = POINTS.to_string();
        let args = ["--scene", "single", "--rho", &rs, "--u", &us, "--sigma", &ss, "--aspect", &aa, "--points", &pts];
        let (code, v) = solve_json(&args);
        prop_assert_eq!(code, 0, "{}", v);
        let e = num(&v, "E");
        for list in sweeps(u) {
            let reached = swept((rho, u, sigma, aspect), &list);
            prop_assert!(
                e <= reached + SAME_STATE * e.abs(),
                "{:?}: solve {} against the sweep {:?}: {}", args, e, list, reached
            );
        }
    }
}
