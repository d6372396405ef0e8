//! Study configs through the command line: a figure's config with other ρ writes exactly
//! those ρ, a derived ΔE carries the sweeps' error bars combined (checked against model.md's
//! converged ΔE), `[units]` adds physical columns that are the dimensionless ones converted,
//! `solve` takes physical inputs, and a panel asking for a state no sweep has is refused
//! with both named.

mod common;

use common::{config, out_to, read_csv, tubewrap};
use std::collections::BTreeSet;

/// The values of column `name` as numbers (None for empty cells).
fn column(table: &(Vec<String>, Vec<Vec<String>>), name: &str) -> Vec<Option<f64>> {
    let k = table
        .0
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name}: {:?}", table.0));
    table.1.iter().map(|r| r[k].parse().ok()).collect()
}

/// configs/fig5.toml with other ρ, three u (those its profile panel draws) and a coarse grid.
fn fig5_with(rhos: &str, us: &str) -> String {
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/configs/fig5.toml")).unwrap();
    text.lines()
        .map(|l| match l.split('=').next().map(str::trim) {
            Some("rho") => format!("rho = {rhos}"),
            Some("u") if l.trim_start().starts_with("u = [1.0") => format!("u = {us}"),
            Some("points") => "points = 400".to_string(),
            _ => l.to_string(),
        })
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn fig5_with_other_rho_writes_exactly_those() {
    let f = config(&fig5_with("[0.05, 0.15]", "[2.0, 2.4, 3.0]"));
    let dir = tempfile::tempdir().unwrap();
    out_to("figure", f.path(), dir.path()).success();
    let table = read_csv(&dir.path().join("delta_E.csv"));
    let rhos: BTreeSet<String> = table.1.iter().map(|r| r[0].clone()).collect();
    assert_eq!(
        rhos,
        BTreeSet::from(["0.05".to_string(), "0.15".to_string()])
    );
    assert_eq!(table.1.len(), 6);
    assert!(column(&table, "delta_E").iter().all(Option::is_some));
    let plotted = read_csv(&dir.path().join("fig5c.csv"));
    let rhos: BTreeSet<String> = plotted.1.iter().map(|r| r[0].clone()).collect();
    assert_eq!(rhos.len(), 2);
    for ext in ["svg", "png"] {
        let p = dir.path().join(format!("fig5c.{ext}"));
        assert!(
            std::fs::metadata(&p)
                .map(|m| m.len() > 1000)
                .unwrap_or(false),
            "{}",
            p.display()
        );
    }
}

#[test]
fn a_panel_asking_for_a_missing_state_is_refused_naming_both() {
    // fig5a draws u = 2, 2.4 and 3 of the tube sweep; this sweep has no u = 2.4.
    let f = config(&fig5_with("[0.05]", "[2.0, 3.0]"));
    let out = tubewrap().arg("check").arg(f.path()).assert().code(2);
    let err = String::from_utf8(out.get_output().stderr.clone()).unwrap();
    for fragment in ["fig5a", "`tube`", "2.4"] {
        assert!(err.contains(fragment), "`{fragment}` missing in: {err}");
    }
}

/// ΔE = E_tube − E_1p at ρ = 0.1, u = 3 with error estimates, and R = 10 nm, κ = 20 k_BT, so
/// the range is 1 nm and U = uκ/R² = 0.6 k_BT/nm².
const DELTA_E: &str = "[units]\nradius_nm = 10.0\nkappa_kT = 20.0\n\
    [[sweep]]\nname = \"tube\"\nscene = \"tube\"\nrho = 0.1\nu = 3.0\npoints = 500\nerror_estimate = true\n\
    [[sweep]]\nname = \"single\"\nscene = \"single\"\nrho = 0.1\nu = 3.0\npoints = 500\nerror_estimate = true\n\
    [[derived]]\nname = \"delta_E\"\nformula = \"tube - single\"\n";

#[test]
fn a_derived_delta_e_has_combined_error_bars_and_physical_columns() {
    let f = config(DELTA_E);
    let dir = tempfile::tempdir().unwrap();
    out_to("run", f.path(), dir.path()).success();
    let d = read_csv(&dir.path().join("delta_E.csv"));
    let one = |name: &str| column(&d, name)[0].unwrap_or_else(|| panic!("{name} empty"));
    let (de, bar) = (one("delta_E"), one("delta_E_error_bar"));
    // GCI bars are bounds: the difference's bar is the sum of the terms' bars.
    let terms = one("E_tube_error_bar") + one("E_single_error_bar");
    assert!(
        (bar - terms).abs() <= 1e-15 * terms.max(1.0),
        "{bar} vs {terms}"
    );
    assert!((de - (one("E_tube") - one("E_single"))).abs() < 1e-12);
    // model.md: ΔE(0.1, 3) = −2.766, rounded to ±5e-4; the extrapolated value must lie
    // within its own bar of that.
    // The two 1000-point sweeps' GCI bars (from 500/1000 points) were measured at 9.5e-4 in
    // sum; 2e-3 allows a factor two for the solver's path, and no more.
    assert!(bar > 0.0 && bar < 2e-3, "bar {bar}");
    assert!((de - (-2.766)).abs() < bar + 5e-4, "ΔE {de} ± {bar}");
    assert!((one("delta_E_kT") - 20.0 * de).abs() < 1e-9);
    assert!((one("delta_E_error_bar_kT") - 20.0 * bar).abs() < 1e-9);
    // The sweep tables carry the physical twins of their columns.
    let t = read_csv(&dir.path().join("tube").join("results.csv"));
    let first = |name: &str| column(&t, name)[0].unwrap_or_else(|| panic!("{name} empty"));
    assert!((first("E_kT") - 20.0 * first("E")).abs() < 1e-9);
    assert!((first("L_nm") - 10.0 * first("L")).abs() < 1e-12);
    assert!((first("dE_dL_kT_per_nm") - 2.0 * first("dE_dL")).abs() < 1e-12);
    assert!((first("range_nm") - 1.0).abs() < 1e-12);
    assert!((first("U_kT_per_nm2") - 0.6).abs() < 1e-12);
    // A single-particle table has no tube columns (every table has the equilibrium's
    // `branch`).
    let s = read_csv(&dir.path().join("single").join("results.csv"));
    assert!(
        !s.0.iter().any(|h| h == "L" || h.starts_with("dE_dL")),
        "{:?}",
        s.0
    );
}

#[test]
fn solve_takes_physical_inputs() {
    let solve = |args: &[&str]| -> serde_json::Value {
        let out = tubewrap()
            .args(["solve", "--scene", "single", "--points", "400", "--json"])
            .args(args)
            .assert()
            .success();
        serde_json::from_slice(&out.get_output().stdout).unwrap()
    };
    // R = 10 nm, κ = 20 k_BT, a range of 1 nm and U = 0.6 k_BT/nm²: ρ = 0.1, u = 3.
    let physical = solve(&[
        "--radius-nm",
        "10",
        "--kappa-kt",
        "20",
        "--range-nm",
        "1",
        "--adhesion-kt-per-nm2",
        "0.6",
    ]);
    let plain = solve(&["--rho", "0.1", "--u", "3"]);
    assert!((physical["rho"].as_f64().unwrap() - 0.1).abs() < 1e-15);
    assert!((physical["u"].as_f64().unwrap() - 3.0).abs() < 1e-12);
    let (a, b) = (
        physical["E"].as_f64().unwrap(),
        plain["E"].as_f64().unwrap(),
    );
    // u converted from nm and k_BT differs from 3 by rounding (< 1e-12 above), which moves E
    // by |∂E/∂u| · 1e-12 ≈ 1e-11 at most; the solver's path is the same otherwise.
    assert!((a - b).abs() < 1e-9, "{a} vs {b}");
    // The table view gives the energy in k_BT.
    let out = tubewrap()
        .args(["solve", "--scene", "single", "--points", "400"])
        .args([
            "--radius-nm",
            "10",
            "--kappa-kt",
            "20",
            "--range-nm",
            "1",
            "--adhesion-kt-per-nm2",
            "0.6",
        ])
        .assert()
        .success();
    let text = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    assert!(text.contains(&format!("{:.4} k_BT", 20.0 * a)), "{text}");
}

#[test]
fn physical_inputs_need_units() {
    let f = config("[[sweep]]\nname = \"s\"\nscene = \"single\"\nrange_nm = 1.0\nu = 3.0\n");
    let out = tubewrap().arg("check").arg(f.path()).assert().code(2);
    let err = String::from_utf8(out.get_output().stderr.clone()).unwrap();
    assert!(err.contains("range_nm") && err.contains("units"), "{err}");
}
