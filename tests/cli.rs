//! The command line: bad input stops before any work with exit code 2 and one message
//! naming the file (or command line), the key, the value and what is wrong.

mod common;

use common::{config, csv_rows, out_to, results_without_times, tubewrap};
use predicates::prelude::*;

const GOOD: &str = "[scene]\nkind = \"single\"\n[model]\nrho = 0.1\nu = [1.0, 2.0, 3.0]\n";

/// Runs `check` on `text`; asserts exit 2, a one-line message, no backtrace, and that the
/// message contains every fragment.
fn rejects(text: &str, fragments: &[&str]) {
    let f = config(text);
    let name = f.path().display().to_string();
    let out = tubewrap().arg("check").arg(f.path()).assert().code(2);
    let err = String::from_utf8(out.get_output().stderr.clone()).unwrap();
    assert_eq!(err.trim().lines().count(), 1, "one line: {err}");
    assert!(err.contains(&name), "names the file: {err}");
    assert!(
        !err.contains("panicked") && !err.contains("backtrace"),
        "{err}"
    );
    for frag in fragments {
        assert!(err.contains(frag), "`{frag}` missing in: {err}");
    }
}

#[test]
fn a_good_config_checks() {
    let f = config(GOOD);
    tubewrap()
        .arg("check")
        .arg(f.path())
        .assert()
        .success()
        .stdout(
            predicate::str::contains("3 state(s)").and(predicate::str::contains("of checkpoint")),
        );
}

#[test]
fn the_example_configs_check() {
    for entry in std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/configs")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            tubewrap().arg("check").arg(&path).assert().success();
        }
    }
}

#[test]
fn unknown_key() {
    rejects(
        &format!("{GOOD}rhoo = 3\n"),
        &["model.rhoo", "unknown key", "line 6"],
    );
    rejects(
        &format!("{GOOD}[solvr]\ntol = 1e-8\n"),
        &["`solvr`", "unknown key"],
    );
}

#[test]
fn missing_key() {
    rejects(
        "[scene]\nkind = \"single\"\n[model]\nu = 3\n",
        &["model.rho", "missing"],
    );
    rejects("[model]\nrho = 0.1\nu = 3\n", &["`scene`", "missing"]);
}

#[test]
fn wrong_type() {
    rejects(
        "[scene]\nkind = \"single\"\n[model]\nrho = \"small\"\nu = 3\n",
        &["model.rho", "invalid type", "\"small\""],
    );
    rejects(
        &format!("{GOOD}[grid]\npoints = 1.5\n"),
        &["grid.points", "invalid type"],
    );
    rejects(
        &format!("{GOOD}[grid]\nkind = \"wiggly\"\n"),
        &["grid.kind", "\"wiggly\""],
    );
}

/// A sweep of 1002001 states (ρ and u of 1001 values each).
const HUGE: &str = "[scene]\nkind = \"single\"\n[model]\nrho = { from = 0.001, to = 1.0, step = 0.000999 }\nu = { from = 0.01, to = 10.0, step = 0.00999 }\n";

/// A study that could never finish is refused before any work, with its estimate and the
/// key that raises the limit: by `check`, and by `run` in well under a second without
/// writing anything; past a raised state limit the time limit still holds.
#[test]
fn a_study_too_large_is_refused_with_its_estimate() {
    rejects(
        HUGE,
        &[
            "output.max_states",
            "1002001 states",
            " h and ",
            "GB of checkpoint",
            "raise",
        ],
    );
    let f = config(HUGE);
    let dir = tempfile::tempdir().unwrap();
    let t = std::time::Instant::now();
    out_to("run", f.path(), dir.path()).code(2);
    assert!(t.elapsed().as_secs_f64() < 1.0, "{:?}", t.elapsed());
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    rejects(
        &format!("{HUGE}[output]\nmax_states = 2000000\n"),
        &["output.max_hours", "raise"],
    );
}

#[test]
fn output_counts_have_bounds() {
    for n in ["0", "1000000"] {
        rejects(
            &format!("{GOOD}[output]\ntube_periods = {n}\n"),
            &["output.tube_periods", n, "between 1 and 100"],
        );
    }
    rejects(
        &format!("{GOOD}[output]\nmax_states = 0\n"),
        &["output.max_states", "≥ 1"],
    );
}

#[test]
fn values_out_of_range() {
    rejects(
        "[scene]\nkind = \"single\"\n[model]\nrho = -0.1\nu = 3\n",
        &["model.rho", "-0.1", "between 0.001 and 1"],
    );
    rejects(
        "[scene]\nkind = \"single\"\n[model]\nrho = 0.1\nu = [1, -2]\n",
        &["model.u", "-2", "≥ 0"],
    );
    rejects(
        &format!("{GOOD}[grid]\npoints = 5\n"),
        &["grid.points", "= 5", "between"],
    );
    rejects(
        &format!("{GOOD}[solver]\ntol = 0\n"),
        &["solver.tol", "= 0", "> 0"],
    );
    rejects(
        &format!("{GOOD}[solver]\ntol = -1e-3\n"),
        &["solver.tol", "-0.001"],
    );
    rejects(
        "[scene]\nkind = \"single\"\n[model]\nrho = 0.1\nu = { from = 1, to = 2, step = 0 }\n",
        &["model.u.step", "> 0"],
    );
    rejects(
        "[scene]\nkind = \"chain\"\n[model]\nrho = 0.1\nu = 3\n",
        &["scene.particles", "missing"],
    );
    rejects(
        "[scene]\nkind = \"chain\"\nparticles = 12\n[model]\nrho = 0.1\nu = 3\n",
        &["scene.particles", "12", "between 2 and 8"],
    );
    rejects(
        "[scene]\nkind = \"chain\"\nparticles = 4\n[model]\nrho = 0.1\nu = 3\n[grid]\npoints = 300\n",
        &["grid.points", "300", "100 per particle"],
    );
    rejects(
        "[scene]\nkind = \"tube\"\npin_spacing = 1.5\n[model]\nrho = 0.1\nu = 3\n",
        &["scene.pin_spacing", "1.5", "overlap"],
    );
}

#[test]
fn not_toml() {
    rejects("[scene\nkind = \"single\"\n", &["not valid TOML", "line 1"]);
}

#[test]
fn unreadable_file() {
    tubewrap()
        .args(["check", "/nonexistent/study.toml"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("/nonexistent/study.toml"))
        .stderr(predicate::str::contains("cannot read"));
}

#[test]
fn solve_flags_out_of_range() {
    for (flag, value, frag) in [
        ("--rho", "-1", "between 0.001 and 1"),
        ("--rho", "0", "between 0.001 and 1"),
        ("--u", "-0.5", "≥ 0"),
        ("--points", "3", "between"),
        ("--tol", "0", "> 0"),
    ] {
        let mut args = vec!["solve", "--scene", "single", "--rho", "0.1", "--u", "3"];
        if let Some(i) = args.iter().position(|a| *a == flag) {
            args[i + 1] = value;
        } else {
            args.extend([flag, value]);
        }
        tubewrap()
            .args(&args)
            .assert()
            .code(2)
            .stderr(predicate::str::contains("command line"))
            .stderr(predicate::str::contains(format!("`{flag}` = {value}")))
            .stderr(predicate::str::contains(frag));
    }
}

/// `transitions --grid graded` grades only a single particle's grid: with a tube it stops
/// before any work, naming the flag.
#[test]
fn transitions_refuses_a_graded_grid_for_a_tube() {
    tubewrap()
        .args([
            "transitions",
            "--scene",
            "tube",
            "--rho",
            "0.1",
            "--grid",
            "graded",
        ])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("command line"))
        .stderr(predicate::str::contains("--grid"))
        .stderr(predicate::str::contains("only a single particle's grid"));
}

#[test]
fn solve_rejects_an_unknown_scene_and_missing_flags() {
    tubewrap()
        .args(["solve", "--scene", "torus", "--rho", "0.1", "--u", "3"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("torus"));
    tubewrap()
        .args(["solve", "--scene", "single", "--u", "3"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("--rho"));
}

/// `solve --json` for a state that must converge; its record.
fn solve_json(scene: &str, rho: f64, u: f64) -> serde_json::Value {
    let out = tubewrap()
        .args(["solve", "--scene", scene, "--json"])
        .args(["--rho", &rho.to_string(), "--u", &u.to_string()])
        .assert()
        .success();
    serde_json::from_slice(&out.get_output().stdout).unwrap()
}

#[test]
fn solve_single_reports_a_converged_state() {
    let v = solve_json("single", 0.1, 3.0);
    assert_eq!(v["status"], "converged");
    // The reference −15.764 ± 0.001 plus the 1000-point discretisation error (≤ 3e-4: the
    // energy differs from the 500-point one by 5e-4, a quarter of that remains at order 2).
    let e = v["E"].as_f64().unwrap();
    assert!((e - (-15.764)).abs() < 1.3e-3, "{e}");
    assert_eq!(v["charts"], "z(r) | r(z) | z(r)");
    assert!(v["wrapped_fraction"].as_f64().unwrap() > 0.5);
}

#[test]
fn run_writes_tables_and_summary_and_resumes() {
    let f = config(
        "[scene]\nkind = \"single\"\n[model]\nrho = 0.1\nu = [1.0, 2.0]\n[grid]\npoints = 400\n",
    );
    let dir = tempfile::tempdir().unwrap();
    out_to("run", f.path(), dir.path()).success();
    for name in [
        "results.csv",
        "profiles.csv",
        "densities.csv",
        "summary.json",
        "checkpoint.jsonl",
    ] {
        assert!(dir.path().join(name).exists(), "{name}");
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["states"], 2);
    assert_eq!(summary["converged"], 2);
    assert_eq!(summary["tubewrap_version"], env!("CARGO_PKG_VERSION"));
    let before = std::fs::read_to_string(dir.path().join("results.csv")).unwrap();
    // A second run finds every state in the checkpoint and writes the same numbers.
    out_to("run", f.path(), dir.path()).success();
    let after = std::fs::read_to_string(dir.path().join("results.csv")).unwrap();
    assert_eq!(before, after);
}

#[test]
fn solve_tube_reports_the_spacing_and_its_multiplier() {
    let v = solve_json("tube", 0.1, 3.0);
    assert_eq!(v["status"], "converged");
    // −18.530 (paper and converged agree, to its rounding ±5e-4); this grid is converged to
    // 4e-6.
    assert!((v["E"].as_f64().unwrap() - (-18.530)).abs() < 5.1e-4);
    assert!((v["L"].as_f64().unwrap() - 2.0).abs() < 1e-9);
    assert!(v["contact_force"].as_f64().unwrap() > 0.0);
    assert_eq!(v["branch"], "shallow");
}

#[test]
fn solve_chain_reports_every_spacing_and_its_bound() {
    let out = tubewrap()
        .args(["solve", "--scene", "chain", "--particles", "2", "--json"])
        .args(["--rho", "0.1", "--u", "2", "--points", "1000"])
        .assert()
        .success();
    let v: serde_json::Value = serde_json::from_slice(&out.get_output().stdout).unwrap();
    assert_eq!(v["status"], "converged");
    let c = &v["chain"];
    assert_eq!(c["particles"], 2);
    assert!((c["L"][0].as_f64().unwrap() - 2.0).abs() < 1e-9);
    assert!(c["contact_forces"][0].as_f64().unwrap() > 0.0);
    assert_eq!(c["wrapped_fraction"].as_array().unwrap().len(), 2);
    assert!(
        v["active"]
            .as_array()
            .unwrap()
            .iter()
            .any(|a| a["name"] == "hard_sphere[1]")
    );
    // The table view names the held spacing too.
    tubewrap()
        .args(["solve", "--scene", "chain", "--particles", "2"])
        .args(["--rho", "0.1", "--u", "2", "--points", "1000"])
        .assert()
        .success()
        .stdout(predicate::str::contains("L_1 = 2.000000, held"));
}

#[test]
fn shards_merge_into_the_files_of_one_run_and_threads_do_not_change_results() {
    let f = config(
        "[scene]\nkind = \"tube\"\n[model]\nrho = [0.03, 0.1, 0.2]\nu = [2.5, 3.0]\n\
         [grid]\npoints = 400\n",
    );
    let dir = tempfile::tempdir().unwrap();
    let whole = dir.path().join("whole");
    let serial = dir.path().join("serial");
    let merged = dir.path().join("merged");
    out_to("run", f.path(), &whole).success();
    // One thread: the branches run one after another.
    tubewrap()
        .env("RAYON_NUM_THREADS", "1")
        .arg("run")
        .arg(f.path())
        .arg("--out")
        .arg(&serial)
        .assert()
        .success();
    let shard_dirs = common::run_shards(f.path(), 2, dir.path());
    // A missing shard is named.
    common::merge(&merged, &shard_dirs[..1])
        .failure()
        .stderr(predicate::str::contains("shard 2/2 is missing"));
    let reversed: Vec<_> = shard_dirs.iter().rev().cloned().collect();
    common::merge(&merged, &reversed).success();
    for other in [&serial, &merged] {
        assert_eq!(results_without_times(&whole), results_without_times(other));
        for name in ["profiles.csv", "densities.csv"] {
            assert_eq!(
                std::fs::read(whole.join(name)).unwrap(),
                std::fs::read(other.join(name)).unwrap(),
                "{name} of {}",
                other.display()
            );
        }
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(merged.join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["states"], 6);
    assert!(summary.get("shard").is_none());
    tubewrap()
        .args(["run", "--shard", "3/2"])
        .arg(f.path())
        .assert()
        .code(2)
        .stderr(predicate::str::contains("1 ≤ I ≤ N"));
}

#[test]
fn an_interrupted_chain_sweep_resumes_to_the_same_results() {
    interrupted_sweep_resumes(
        "[scene]\nkind = \"chain\"\nparticles = 2\n[model]\nrho = 0.1\nu = [2.5, 3.0, 3.5]\n\
         [grid]\npoints = 400\n",
    );
}

#[test]
fn an_interrupted_tube_sweep_resumes_to_the_same_results() {
    // Two ρ branches; the one cut short is recomputed whole (both sweep directions).
    interrupted_sweep_resumes(
        "[scene]\nkind = \"tube\"\n[model]\nrho = [0.03, 0.1]\nu = [2.0, 2.5, 3.0]\n\
         [grid]\npoints = 300\n",
    );
}

/// Run a sweep, cut its checkpoint after the first state in the middle of the second line
/// (a kill mid-write), delete the table, rerun: the same table.
fn interrupted_sweep_resumes(text: &str) {
    let f = config(text);
    let dir = tempfile::tempdir().unwrap();
    let run = || {
        out_to("run", f.path(), dir.path()).success();
    };
    run();
    let before = results_without_times(dir.path());
    // Killed after the first state, in the middle of writing the second.
    let ck = dir.path().join("checkpoint.jsonl");
    let text = std::fs::read_to_string(&ck).unwrap();
    let mut lines = text.lines();
    let first = lines.next().unwrap();
    let second = lines.next().unwrap();
    std::fs::write(&ck, format!("{first}\n{}", &second[..second.len() / 2])).unwrap();
    std::fs::remove_file(dir.path().join("results.csv")).unwrap();
    run();
    assert_eq!(before, results_without_times(dir.path()));
}

/// Run `text` as a config into `dir`; the exit code and stdout.
fn run_into(text: &str, dir: &std::path::Path) -> (i32, String) {
    let f = config(text);
    let out = tubewrap()
        .arg("run")
        .arg(f.path())
        .arg("--out")
        .arg(dir)
        .output()
        .unwrap();
    let code = out.status.code().expect("exited");
    (code, String::from_utf8(out.stdout).unwrap())
}

const TUBE: &str = "[scene]\nkind = \"tube\"\nSCENE\n[model]\nrho = 0.1\nu = [2.5, 3.0]\nMODEL\n\
                    [grid]\nGRID\nMORE";
const SINGLE: &str = "[scene]\nkind = \"single\"\nSCENE\n[model]\nrho = 0.1\nu = [2.0, 3.0]\nMODEL\n\
                      [grid]\nGRID\nMORE";

/// A config from `base` with scene keys, grid keys (300 points unless given) and further
/// tables; model keys after `;` in `scene`.
fn variant(base: &str, scene: &str, grid: &str, more: &str) -> String {
    let (scene, model) = scene.split_once(';').unwrap_or((scene, ""));
    let grid = if grid.contains("points") {
        grid.to_string()
    } else {
        format!("points = 300\n{grid}")
    };
    base.replace("SCENE", scene)
        .replace("MODEL", model)
        .replace("GRID", &grid)
        .replace("MORE", more)
}

#[test]
fn a_rerun_under_other_settings_recomputes_what_changed() {
    let cases = [
        (TUBE, "", "points = 200", "", "points 300 → 200"),
        (
            TUBE,
            "",
            "",
            "[solver]\ntol = 1e-6\n",
            "solver.tol 1e-8 → 1e-6",
        ),
        (TUBE, "pin_spacing = 2.2", "", "", "spacing"),
        (
            TUBE,
            ";membrane_thickness = 0.01",
            "",
            "",
            "membrane_thickness 0.005 → 0.01",
        ),
        (
            TUBE,
            "",
            "",
            "[output]\nerror_estimate = true\n",
            "error_estimate false → true",
        ),
        (SINGLE, "", "kind = \"graded\"", "", "graded false → true"),
        (
            SINGLE,
            "outer_radius = 3.5",
            "",
            "",
            "outer_radius 3.0 → 3.5",
        ),
    ];
    for (base, scene, grid, more, change) in cases {
        let dir = tempfile::tempdir().unwrap();
        let (code, _) = run_into(&variant(base, "", "", ""), dir.path());
        assert_eq!(code, 0);
        let changed = variant(base, scene, grid, more);
        let (code, said) = run_into(&changed, dir.path());
        assert_eq!(code, 0, "{said}");
        assert!(
            said.contains("0 reused, 2 computed") && said.contains(change),
            "{said}"
        );
        let fresh = tempfile::tempdir().unwrap();
        run_into(&changed, fresh.path());
        assert_eq!(
            results_without_times(dir.path()),
            results_without_times(fresh.path()),
            "{change}"
        );
        // Under the same settings everything is reused.
        let (_, said) = run_into(&changed, dir.path());
        assert!(said.contains("2 reused, 0 computed"), "{said}");
    }
}

#[test]
fn a_state_that_is_not_physical_fails_the_run_and_leaves_its_numbers_out() {
    let dir = tempfile::tempdir().unwrap();
    // Two SQP iterations cannot reach a state (past the fold at u = 12 the answer would be
    // the enveloped state, a physical one).
    let text = "[scene]\nkind = \"tube\"\n[model]\nrho = 0.1\nu = [3.0]\n\
                [grid]\npoints = 300\n[solver]\nmax_iterations = 2\n";
    let f = config(text);
    let out = out_to("run", f.path(), dir.path()).code(1);
    let said = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    assert!(said.contains("ρ = 0.1, u = 3: max_iterations:"), "{said}");
    let err = String::from_utf8(out.get_output().stderr.clone()).unwrap();
    assert!(err.contains("1 of 1 states are not physical"), "{err}");
    let table = std::fs::read_to_string(dir.path().join("results.csv")).unwrap();
    let mut rows = csv_rows(&table);
    let header = rows.remove(0);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let failed = &rows[0];
    assert_eq!(failed[col("status")], "max_iterations");
    for name in [
        "E",
        "E_enveloped",
        "E_be",
        "E_ad",
        "E_te",
        "E_rep",
        "wrapped_fraction",
        "L",
        "dE_dL",
        "neck_radius",
    ] {
        assert_eq!(failed[col(name)], "", "{name} of a failed state");
    }
    assert_eq!(failed[col("phase")], "");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("summary.json")).unwrap())
            .unwrap();
    let state = &summary["per_state"][0];
    assert!(
        state["E"].is_null() && state["E_enveloped"].is_null(),
        "{state}"
    );
    assert_eq!(state["last_iterate"]["is_solution"], false);
    assert!(state["last_iterate"]["E"].is_number());
    assert_eq!(summary["fingerprint"].as_str().unwrap().len(), 16);
}

#[test]
fn multipliers_and_labels_are_those_of_the_spacing_itself() {
    // At u = 0.3 the hard-sphere bound holds L = 2R: the bound's multiplier is dE/dL, the
    // variable L/2 notwithstanding.
    let v = solve_json("tube", 0.1, 0.3);
    let a = &v["active"][0];
    assert_eq!(a["name"], "hard_sphere");
    let f = v["contact_force"].as_f64().unwrap();
    assert!((a["multiplier"].as_f64().unwrap() - f).abs() < 1e-12 * f.abs());
    // A pinned spacing is an active equality with its multiplier dE/dL, and the text says
    // where L is held.
    let args = [
        "solve",
        "--scene",
        "tube",
        "--rho",
        "0.1",
        "--u",
        "3",
        "--pin-spacing",
        "2.4",
    ];
    let out = tubewrap().args(args).arg("--json").assert().success();
    let v: serde_json::Value = serde_json::from_slice(&out.get_output().stdout).unwrap();
    let a = &v["active"][0];
    assert_eq!(
        (a["name"].as_str(), a["kind"].as_str()),
        (Some("pinned_spacing"), Some("fixed"))
    );
    // (Pinned at 2.4R the particles do not touch: dE/dL, no contact force.)
    assert!(v.get("contact_force").is_none(), "{}", v["dE_dL"]);
    let f = v["dE_dL"].as_f64().unwrap();
    assert!((a["multiplier"].as_f64().unwrap() - f).abs() < 1e-12 * f.abs());
    let out = tubewrap().args(args).assert().success();
    let text = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    assert!(
        text.contains("pinned at L = 2.4") && !text.contains("2R"),
        "{text}"
    );
    assert!(!text.contains("active     none"), "{text}");
}

#[test]
fn the_text_view_condenses_constraint_groups_and_json_keeps_every_row() {
    // A thick floor under a tube held long: the line search fails with a stretch of the tube
    // on the floor (135 radii), a group the text view condenses.
    let args = [
        "solve",
        "--scene",
        "tube",
        "--rho",
        "0.1",
        "--u",
        "4",
        "--points",
        "300",
        "--membrane-thickness",
        "0.4",
        "--pin-spacing",
        "3.5",
    ];
    let out = tubewrap().args(args).assert().code(1);
    let text = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    let lines: Vec<&str> = text.lines().filter(|l| l.starts_with("active")).collect();
    assert!(
        lines
            .iter()
            .any(|l| l.contains("neck_floor (lower_bound): ")),
        "{text}"
    );
    let out = tubewrap().args(args).arg("--json").assert().code(1);
    let v: serde_json::Value = serde_json::from_slice(&out.get_output().stdout).unwrap();
    assert_eq!(v["status"], "numerical_failure");
    let rows = v["active"].as_array().unwrap().len();
    assert!(rows > lines.len(), "{rows} rows in {} lines", lines.len());
}

#[test]
fn a_reader_that_closes_the_pipe_ends_the_output_quietly() {
    use std::io::Read;
    let mut child = std::process::Command::new(assert_cmd::cargo::cargo_bin("tubewrap"))
        .args([
            "solve", "--scene", "tube", "--rho", "0.1", "--u", "3", "--json",
        ])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Read the first bytes only (the record is far larger than a pipe's buffer), then close.
    let mut head = [0u8; 64];
    child.stdout.take().unwrap().read_exact(&mut head).unwrap();
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success() && err.is_empty(),
        "{:?}: {err}",
        out.status
    );
}

#[test]
fn a_range_whose_end_is_off_its_step_names_the_nearest_ends() {
    rejects(
        "[scene]\nkind = \"single\"\n[model]\nrho = 0.1\nu = { from = 1.5, to = 4.0, step = 0.3 }\n",
        &["model.u.to", "3.9", "4.2"],
    );
}

/// `solve --json` at `--tol tol` for one scene at ρ = 0.1, u = 3: (E, scaled KKT residual).
fn at_tolerance(scene: &str, tol: &str) -> (f64, f64) {
    let args = [
        "solve", "--scene", scene, "--rho", "0.1", "--u", "3", "--tol", tol,
    ];
    let out = tubewrap().args(args).arg("--json").assert().success();
    let v: serde_json::Value = serde_json::from_slice(&out.get_output().stdout).unwrap();
    assert_eq!(v["status"], "converged", "{v}");
    (v["E"].as_f64().unwrap(), v["kkt"].as_f64().unwrap())
}

#[test]
fn the_tolerance_is_honoured_by_the_tube_as_by_a_single_particle() {
    // A looser tolerance stops earlier, on the Newton step where the gradient's residual
    // (ill-conditioned at 1000 points: its round-off floor is 5e-2 for the tube) cannot
    // certify: the energies differ, each state's residual is below its tolerance, and the
    // looser energy is within its tolerance of the tighter one (relative to 1 + |E|).
    for scene in ["tube", "single"] {
        let (loose, r_loose) = at_tolerance(scene, "1e-4");
        let (tight, r_tight) = at_tolerance(scene, "1e-10");
        assert!(loose != tight, "{scene}: E = {loose} at both tolerances");
        assert!(
            r_loose <= 1e-4 && r_tight <= 1e-10,
            "{scene}: {r_loose}, {r_tight}"
        );
        assert!(
            (loose - tight).abs() <= 1e-4 * (1.0 + tight.abs()),
            "{scene}"
        );
    }
}

#[test]
fn particles_never_overlap() {
    // The hard core is the model: no switch drops it, and no pinned spacing goes below it.
    let tube = "[scene]\nkind = \"tube\"\n";
    let model = "[model]\nrho = 0.1\nu = 3.0\n";
    rejects(
        &format!("{tube}hard_sphere = false\n{model}"),
        &["scene.hard_sphere", "unknown key"],
    );
    rejects(
        &format!("{tube}pin_spacing = [2.0, 1.5]\n{model}"),
        &["scene.pin_spacing", "1.5", "overlap"],
    );
    let args = ["solve", "--scene", "tube", "--rho", "0.1", "--u", "3"];
    tubewrap()
        .args(args)
        .arg("--no-hard-sphere")
        .assert()
        .code(2);
}
