//! The edges new users found (issue 31): inputs the documentation allows are answered or
//! refused with a reason, never ignored; a full stream, a second run or a shard past the
//! branches ends in a clear exit code; tables keep one schema and one vocabulary.

mod common;

use common::{config, refused, tubewrap};
use std::fs::OpenOptions;
use std::process::Command;

/// The binary as a plain process (its streams redirected by the caller).
fn bin() -> Command {
    Command::new(assert_cmd::cargo::cargo_bin("tubewrap"))
}

/// `/dev/full`: every write fails with "no space left" (Linux).
fn full() -> std::process::Stdio {
    OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap()
        .into()
}

#[test]
fn a_full_stream_ends_in_an_exit_code_not_an_abort() {
    let empty = config("");
    // Bad input with nowhere to say so: still exit 2 (not SIGABRT, 134).
    let out = bin()
        .arg("check")
        .arg(empty.path())
        .stderr(full())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "{:?}", out.status);
    // A refused solve: exit 2.
    let args = [
        "solve", "--scene", "single", "--rho", "0.1", "--u", "3", "--points", "20",
    ];
    let out = bin().args(args).stderr(full()).output().unwrap();
    assert_eq!(out.status.code(), Some(2), "{:?}", out.status);
    // Help or a result that cannot be written is not a success.
    for args in [
        &["--help"][..],
        &["solve", "--scene", "single", "--rho", "0.1", "--u", "3"],
    ] {
        let out = bin().args(args).stdout(full()).output().unwrap();
        assert_eq!(out.status.code(), Some(1), "{args:?}: {:?}", out.status);
    }
}

/// `solve --scene <scene> --rho <rho> --u <u>` followed by `more`, as arguments.
fn solve_args<'a>(scene: &'a str, rho: &'a str, u: &'a str, more: &[&'a str]) -> Vec<&'a str> {
    let base = ["solve", "--scene", scene, "--rho", rho, "--u", u];
    [&base[..], more].concat()
}

/// `solve --json` with `args` after the scene, ρ and u: exit code and record.
fn solve(scene: &str, rho: &str, u: &str, more: &[&str]) -> (i32, serde_json::Value) {
    common::solve_json(&solve_args(scene, rho, u, more)[1..])
}

#[test]
fn options_a_scene_has_no_use_for_are_refused_naming_the_scene() {
    let tube = |more| solve_args("tube", "0.1", "3", more);
    refused(
        &tube(&["--outer-radius", "5"]),
        &["--outer-radius", "scene tube"],
    );
    refused(&tube(&["--grid", "graded"]), &["--grid", "scene tube"]);
    let chain = solve_args(
        "chain",
        "0.1",
        "3",
        &["--particles", "2", "--grid", "graded"],
    );
    refused(&chain, &["--grid", "scene chain"]);
    let single = "[scene]\nkind = \"single\"\n[model]\nrho = 0.1\nu = 3.0\n";
    let f = config(&format!("{single}[output]\ntube_periods = 3\n"));
    let path = f.path().to_str().unwrap();
    refused(&["check", path], &["output.tube_periods", "scene single"]);
    let study = "[output]\ntube_periods = 3\n[[sweep]]\nname = \"s\"\nscene = \"single\"\n\
                 rho = 0.1\nu = 3.0\n";
    let f = config(study);
    let path = f.path().to_str().unwrap();
    refused(&["check", path], &["output.tube_periods", "no tube sweep"]);
}

#[test]
fn every_documented_truncation_radius_is_answered_or_refused_with_the_points_it_needs() {
    let (_, near) = solve("single", "0.1", "3", &[]);
    // 50R at 1000 points: refused with the points it needs (it used to fail on the start).
    let far = |r| solve_args("single", "0.1", "3", &["--outer-radius", r]);
    refused(&far("50"), &["--points", "at least 4000"]);
    // 20R at 1000 points failed on a wrapping limit: now it needs 1600.
    refused(&far("20"), &["at least 1600"]);
    // At the points asked for, converged, E within the discretisation error of the near
    // truncation (the far field is a free catenoid; measured 1.1e-3 at 50R, 4000 points,
    // whose spacing is four times the default's).
    for (r, n) in [("20", "1600"), ("50", "4000"), ("1.5", "1000")] {
        let (code, far) = solve("single", "0.1", "3", &["--outer-radius", r, "--points", n]);
        assert_eq!(
            (code, far["status"].as_str()),
            (0, Some("converged")),
            "{r}: {far}"
        );
        let gap = (far["E"].as_f64().unwrap() - near["E"].as_f64().unwrap()).abs();
        assert!(gap < 2e-3, "{r}R: {gap}");
    }
}

#[test]
fn rho_has_a_documented_floor_and_numbers_print_short() {
    let args = |rho| solve_args("single", rho, "3", &[]);
    for rho in ["1e-20", "1e-300", "0.0005"] {
        refused(&args(rho), &["--rho", "between 0.001 and 1"]);
    }
    let (code, v) = solve("single", "0.001", "3", &[]);
    assert_eq!((code, v["status"].as_str()), (0, Some("converged")), "{v}");
    // A long input prints in at most 12 significant digits.
    let out = tubewrap()
        .args(args("0.1000000000000001"))
        .output()
        .unwrap();
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.starts_with("scene single, rho = 0.1, u = 3,"),
        "{text}"
    );
}

#[test]
fn without_adhesion_nothing_is_bound() {
    let (code, v) = solve("single", "0.1", "0", &[]);
    assert_eq!(code, 0, "{v}");
    assert_eq!(v["wrapped_fraction"].as_f64(), Some(0.0), "{v}");
    assert!(v["contact_angle_deg"].is_null(), "{v}");
    assert_eq!(v["E"].as_f64().map(f64::abs).map(|e| e < 1e-9), Some(true));
}

#[test]
fn physical_units_convert_every_energy_and_length_and_echo_the_tension() {
    let units = [
        "--radius-nm",
        "20",
        "--kappa-kt",
        "20",
        "--temperature-k",
        "300",
    ];
    let args = solve_args(
        "single",
        "0.1",
        "3",
        &[&units[..], &["--sigma-mn-per-m", "0.02"]].concat(),
    );
    let out = tubewrap().args(args).output().unwrap();
    let text = String::from_utf8(out.stdout).unwrap();
    let units = text
        .lines()
        .position(|l| l.starts_with("units"))
        .expect("units");
    let after = &text.lines().collect::<Vec<_>>()[units..];
    assert!(after[0].contains("T = 300 K, σ = 0.02 mN/m"), "{text}");
    for part in ["E ", "E_be", "E_ad", "E_te", "E_env"] {
        let line = after.iter().find(|l| l.starts_with(part)).expect(part);
        assert!(line.ends_with("k_BT"), "{line}");
    }
    assert!(
        after
            .iter()
            .any(|l| l.starts_with("neck") && l.ends_with("nm"))
    );
    // The tube's E_te says what it is.
    let tube = solve_args("tube", "0.1", "3", &["--sigma", "0.5"]);
    let text = String::from_utf8(tubewrap().args(tube).output().unwrap().stdout).unwrap();
    assert!(text.contains("σ̃ A: the period's whole area"), "{text}");
}

#[test]
fn a_converged_state_says_so_plainly() {
    let (code, v) = solve("tube", "0.1", "3", &[]);
    let message = v["message"].as_str().unwrap();
    assert_eq!((code, v["status"].as_str()), (0, Some("converged")));
    assert!(
        message.starts_with("a minimum to the tolerance"),
        "{message}"
    );
    assert!(!message.contains("stays above"), "{message}");
}

#[test]
fn json_keys_are_the_column_names() {
    let tube = "[scene]\nkind = \"tube\"\n[model]\nrho = 0.1\nu = 3.0\n[grid]\npoints = 300\n";
    let (header, _, _dir) = first_row(tube);
    let (_, v) = solve("tube", "0.1", "3", &["--points", "300"]);
    for name in [
        "E",
        "E_enveloped",
        "E_be",
        "E_ad",
        "E_te",
        "wrapped_fraction",
        "L",
        "dE_dL",
    ] {
        assert!(header.iter().any(|h| h == name), "{name} in {header:?}");
        assert!(v[name].is_number(), "{name} in the record");
    }
    for old in [
        "energy",
        "bending",
        "adhesion",
        "spacing",
        "tension",
        "energy_enveloped",
    ] {
        assert!(v.get(old).is_none(), "{old} is no key");
    }
}

/// The header and first row of a one-sweep run of `text` (asserted to succeed).
fn first_row(text: &str) -> (Vec<String>, Vec<String>, tempfile::TempDir) {
    let dir = tempfile::tempdir().unwrap();
    let f = config(text);
    common::out_to("run", f.path(), dir.path()).success();
    let (header, rows) = common::read_csv(&dir.path().join("results.csv"));
    (header, rows[0].clone(), dir)
}

#[test]
fn a_scene_has_one_schema_and_floats_read_as_floats() {
    let single = |more: &str| {
        format!(
            "[scene]\nkind = \"single\"\n[model]\nrho = 0.1\nu = 4\n{more}[grid]\npoints = 300\n"
        )
    };
    let (plain, row, _d) = first_row(&single(""));
    let (tense, _, _e) = first_row(&single("sigma = 0.5\n"));
    assert_eq!(plain, tense, "the same columns with and without tension");
    let cell = |name: &str| &row[plain.iter().position(|h| h == name).unwrap()];
    assert_eq!((cell("u").as_str(), cell("sigma").as_str()), ("4.0", "0.0"));
    assert_eq!(cell("E_te"), "0.0");
    assert_eq!(cell("wrapping_limits"), "none");
    // A physical column reads back as entered, not through the conversion's rounding.
    let units = "[units]\nradius_nm = 20.0\nkappa_kT = 20.0\ntemperature_K = 300.0\n";
    let text = format!(
        "[scene]\nkind = \"single\"\n[model]\nrho = 0.1\nU_kT_per_nm2 = 0.15\n\
         sigma_mN_per_m = 0.02\n[grid]\npoints = 300\n{units}"
    );
    let (header, row, _f) = first_row(&text);
    let cell = |name: &str| &row[header.iter().position(|h| h == name).unwrap()];
    assert_eq!(cell("sigma_mN_per_m"), "0.02");
    assert_eq!(cell("U_kT_per_nm2"), "0.15");
}

#[test]
fn timings_stay_out_of_the_tables_so_a_rerun_leaves_them_unchanged() {
    let text =
        "[scene]\nkind = \"single\"\n[model]\nrho = 0.1\nu = [2.0, 3.0]\n[grid]\npoints = 300\n";
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let f = config(text);
    for d in [&a, &b] {
        common::out_to("run", f.path(), d.path()).success();
    }
    for name in ["results.csv", "summary.json"] {
        let read = |d: &tempfile::TempDir| std::fs::read_to_string(d.path().join(name)).unwrap();
        assert_eq!(read(&a), read(&b), "{name}");
        assert!(!read(&a).contains("time_s"), "{name}");
    }
    let t: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(a.path().join("timings.json")).unwrap())
            .unwrap();
    assert!(t["wall_time_s"].as_f64().unwrap() > 0.0);
    assert_eq!(t["per_state"].as_array().unwrap().len(), 2);
}

#[test]
fn shards_past_the_branches_and_a_merge_onto_its_input_are_refused() {
    let f = config(
        "[scene]\nkind = \"single\"\n[model]\nrho = [0.05, 0.1, 0.2]\nu = 3.0\n[grid]\npoints = 300\n",
    );
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s5");
    let path = f.path().to_str().unwrap();
    let args = [
        "run",
        path,
        "--shard",
        "5/5",
        "--out",
        out.to_str().unwrap(),
    ];
    refused(&args, &["--shard", "5/5", "3 independent branch"]);
    let shards = common::run_shards(f.path(), 3, dir.path());
    let first = shards[0].to_str().unwrap();
    let mut merge = vec!["merge", "--out", first];
    merge.extend(shards.iter().map(|s| s.to_str().unwrap()));
    refused(&merge, &["--out", "overwrite its own input"]);
}

#[test]
fn a_second_run_into_a_directory_being_written_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    // The lock of a run that is still going: this test's own process holds it.
    let lock = dir.path().join(".tubewrap.lock");
    std::fs::write(&lock, format!("{}\n", std::process::id())).unwrap();
    let f =
        config("[scene]\nkind = \"single\"\n[model]\nrho = 0.1\nu = 3.0\n[grid]\npoints = 300\n");
    let out = common::out_to("run", f.path(), dir.path()).code(1);
    let err = String::from_utf8(out.get_output().stderr.clone()).unwrap();
    assert!(
        err.contains("another tubewrap") && err.contains(".tubewrap.lock"),
        "{err}"
    );
    assert!(!dir.path().join("results.csv").exists(), "nothing written");
    // Its holder gone, the lock is taken over and released at the end.
    std::fs::write(&lock, format!("{}\n", u32::MAX)).unwrap();
    common::out_to("run", f.path(), dir.path()).success();
    assert!(!lock.exists());
}
