//! The pair repulsion between particles in a tube and in a chain (model.md, "Repulsion
//! between the particles"): where the hard-sphere bound holds, a repulsion whose contact force ε/λ_D is
//! below the bound's force leaves L = 2R and lowers its multiplier by exactly ε/λ_D; a
//! stronger one opens the gap; bad input is refused naming the flag.

mod common;

use common::num;

/// A tube solve at ρ = 0.1, u = 2 (L = 2R held without repulsion) with `extra` flags.
fn tube(extra: &[&str]) -> serde_json::Value {
    let mut args = vec!["--scene", "tube", "--rho", "0.1", "--u", "2"];
    args.extend_from_slice(extra);
    let (code, v) = common::solve_json(&args);
    assert_eq!(code, 0, "solve {args:?} exited {code}");
    v
}

/// λ_D = 0.1: the second neighbours add e^(−20) of the contact value, so the row's force at
/// contact is ε/λ_D to 2e-9 relative. Without repulsion dE/dL = 2.535 at L = 2R; ε/λ_D = 1
/// lowers it to 1.535 (measured to 4e-9; asked to 1e-7, ten times the solver's tolerance
/// 1e-8 on the scaled multipliers), and ε/λ_D = 5 > 2.535 opens the gap (L = 2.064R).
#[test]
fn a_weak_repulsion_lowers_the_contact_force_and_a_strong_one_opens_the_gap() {
    let bare = tube(&[]);
    let f = num(&bare, "contact_force");
    assert_eq!(num(&bare, "L"), 2.0);
    let weak = tube(&["--repulsion-strength", "0.1", "--repulsion-range", "0.1"]);
    assert_eq!(num(&weak, "L"), 2.0, "{weak}");
    let lowered = num(&weak, "contact_force");
    assert!((f - lowered - 1.0).abs() < 1e-7, "{f} → {lowered}");
    assert!((num(&weak, "E_rep") - 0.1).abs() < 1e-9, "{weak}");
    let strong = tube(&["--repulsion-strength", "0.5", "--repulsion-range", "0.1"]);
    assert!(num(&strong, "L") > 2.0 + 1e-3, "{strong}");
    assert!(strong.get("contact_force").is_none(), "{strong}");
}

/// A repulsion of zero strength leaves the tube's energy as without one (to round-off).
#[test]
fn a_zero_repulsion_changes_nothing() {
    let bare = tube(&[]);
    let zero = tube(&["--repulsion-strength", "0", "--repulsion-range", "0.1"]);
    assert_eq!(num(&bare, "E"), num(&zero, "E"));
}

/// A single particle has no neighbours; a negative strength and a zero range are refused.
#[test]
fn a_repulsion_outside_a_tube_or_out_of_range_is_refused() {
    let cases = [
        (
            [
                "--scene",
                "single",
                "--repulsion-strength",
                "0.1",
                "--repulsion-range",
                "0.1",
            ],
            "tube",
        ),
        (
            [
                "--scene",
                "tube",
                "--repulsion-strength",
                "-1",
                "--repulsion-range",
                "0.1",
            ],
            "--repulsion-strength",
        ),
        (
            [
                "--scene",
                "tube",
                "--repulsion-strength",
                "1",
                "--repulsion-range",
                "0",
            ],
            "--repulsion-range",
        ),
    ];
    for (args, said) in cases {
        let mut all = vec!["solve"];
        all.extend_from_slice(&args);
        all.extend_from_slice(&["--rho", "0.1", "--u", "2"]);
        common::refused(&all, &[said]);
    }
}

/// In a chain of two the pair's repulsion lowers the contact force of their spacing by
/// ε/λ_D alike (dE/dL = 2.2973 at ρ = 0.1, u = 2, 900 points: 1.2973 with ε/λ_D = 1,
/// measured to 4e-13) and a stronger one opens their gap (L = 2.0245R at ε/λ_D = 3).
#[test]
fn in_a_chain_the_pair_repulsion_acts_on_the_spacing_alike() {
    let chain = |extra: &[&str]| {
        let mut args = vec![
            "--scene",
            "chain",
            "--particles",
            "2",
            "--rho",
            "0.1",
            "--u",
            "2",
            "--points",
            "900",
        ];
        args.extend_from_slice(extra);
        let (code, v) = common::solve_json(&args);
        assert_eq!(code, 0, "solve {args:?} exited {code}");
        v["chain"].clone()
    };
    let first = |v: &serde_json::Value, k: &str| v[k][0].as_f64();
    let bare = chain(&[]);
    let f = first(&bare, "contact_forces").expect("held at 2R");
    let weak = chain(&["--repulsion-strength", "0.1", "--repulsion-range", "0.1"]);
    assert_eq!(first(&weak, "L"), Some(2.0), "{weak}");
    let lowered = first(&weak, "contact_forces").expect("still held");
    assert!((f - lowered - 1.0).abs() < 1e-7, "{f} → {lowered}");
    let strong = chain(&["--repulsion-strength", "0.3", "--repulsion-range", "0.1"]);
    assert!(first(&strong, "L").unwrap() > 2.0 + 1e-3, "{strong}");
    assert_eq!(first(&strong, "contact_forces"), None, "{strong}");
}

/// With [units] the range may be given as the Debye length in nm: 2 nm around R = 20 nm
/// particles is λ_D = 0.1R, so at contact (L = 2R held at ρ = 0.1, u = 2) E_rep = ε plus
/// the second neighbours' ε e^(−20). Without [units] range_nm is refused, naming the key.
#[test]
fn the_debye_length_in_nanometres_becomes_the_range() {
    let cfg = |units: &str| {
        common::config(&format!(
            "{units}[[sweep]]\nname = \"t\"\nscene = \"tube\"\nrho = 0.1\nu = 2.0\npoints = 300\n\
             repulsion = {{ strength = 0.1, range_nm = 2.0 }}\n"
        ))
    };
    let dir = tempfile::tempdir().unwrap();
    let good = cfg("[units]\nradius_nm = 20.0\nkappa_kT = 20.0\n\n");
    common::out_to("run", good.path(), dir.path()).success();
    let (head, rows) = common::read_csv(&dir.path().join("t/results.csv"));
    let col = |n: &str| head.iter().position(|h| h == n).unwrap();
    let e_rep: f64 = rows[0][col("E_rep")].parse().unwrap();
    let expected = 0.1 * (1.0 + (-20.0f64).exp());
    assert!((e_rep / expected - 1.0).abs() < 1e-9, "{e_rep}");
    let bad = cfg("");
    let out = common::out_to("run", bad.path(), dir.path()).code(2);
    let err = String::from_utf8_lossy(&out.get_output().stderr).to_string();
    assert!(
        err.contains("repulsion.range_nm") && err.contains("[units]"),
        "{err}"
    );
}
