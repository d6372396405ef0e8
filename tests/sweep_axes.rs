//! Any numeric model key is a sweep axis: the states are the product of the axes, each
//! answered as the same state solved alone (so the answer does not depend on the path), the
//! derived quantities pair states by every key their sweeps vary, and checkpoints, resume,
//! shards and merge work over every axis.

mod common;

use common::{config, csv_rows, out_to, results_without_times, tubewrap};

/// The energy `solve` answers at one point, alone and cold.
fn solved_alone(args: &[&str]) -> f64 {
    let (code, v) = common::solve_json(args);
    assert_eq!(code, 0, "{args:?}: {v}");
    v["E"].as_f64().expect("an energy")
}

/// The rows of a CSV file under `dir`, keyed by the header.
fn table(path: &std::path::Path) -> (Vec<String>, Vec<Vec<String>>) {
    let rows = csv_rows(&std::fs::read_to_string(path).unwrap());
    (rows[0].clone(), rows[1..].to_vec())
}

fn cell(head: &[String], row: &[String], name: &str) -> f64 {
    let k = head.iter().position(|h| h == name).expect(name);
    row[k]
        .parse()
        .unwrap_or_else(|_| panic!("{name}: `{}`", row[k]))
}

/// States at the same point agree to this (relative): both are the lowest state found
/// there, settled on the grid it fits, each converged to the solver's tolerance 1e-8
/// (measured: bit-identical in every case below).
const SAME_STATE: f64 = 1e-8;

const TENSION_SCAN: &str = "\
[[sweep]]
name = \"single\"
scene = \"single\"
rho = 0.1
u = 3.0
sigma = { from = 0.0, to = 1.0, step = 0.5 }
points = 300

[[sweep]]
name = \"tube\"
scene = \"tube\"
rho = 0.1
u = 3.0
sigma = { from = 0.0, to = 1.0, step = 0.5 }
points = 200

[[derived]]
name = \"delta_E\"
formula = \"tube - single\"

[[panel]]
name = \"dE_sigma\"
kind = \"derived\"
derived = \"delta_E\"
x = \"sigma\"
";

#[test]
fn a_tension_scan_is_one_sweep_pair_with_its_derived_difference() {
    let f = config(TENSION_SCAN);
    let dir = tempfile::tempdir().unwrap();
    out_to("figure", f.path(), dir.path()).success();
    let (head, rows) = table(&dir.path().join("delta_E.csv"));
    assert_eq!(&head[..4], ["rho", "u", "sigma", "delta_E"]);
    assert_eq!(rows.len(), 3);
    for (row, sigma) in rows.iter().zip(["0", "0.5", "1"]) {
        assert_eq!(row[2], sigma);
        let (tube, single) = (cell(&head, row, "E_tube"), cell(&head, row, "E_single"));
        assert_eq!(cell(&head, row, "delta_E"), tube - single);
        // Each state is the one solved alone at its point, whichever neighbour it
        // continued from along σ̃.
        let alone = |scene: &str, points: &str| {
            let args = [
                "--scene", scene, "--rho", "0.1", "--u", "3", "--sigma", sigma,
            ];
            solved_alone(&[args.as_slice(), &["--points", points]].concat())
        };
        let (ts, ss) = (alone("tube", "200"), alone("single", "300"));
        assert!(
            (tube - ts).abs() <= SAME_STATE * ts.abs(),
            "σ̃ = {sigma}: {tube} vs {ts}"
        );
        assert!(
            (single - ss).abs() <= SAME_STATE * ss.abs(),
            "σ̃ = {sigma}: {single} vs {ss}"
        );
    }
    // The panel plots ΔE against σ̃, its axis labelled in σR²/κ.
    let (head, rows) = table(&dir.path().join("dE_sigma.csv"));
    assert_eq!(head, ["rho", "u", "sigma", "delta_E", "delta_E_error_bar"]);
    assert_eq!(rows.len(), 3);
    let svg = std::fs::read_to_string(dir.path().join("dE_sigma.svg")).unwrap();
    assert!(svg.contains("σR"), "the x axis names σR²/κ");
    // Each sweep's table has a column for the key it varies.
    let (head, rows) = table(&dir.path().join("single/results.csv"));
    assert!(head.contains(&"sigma".to_string()));
    assert_eq!(rows.len(), 3);
}

const GRID_OF_AXES: &str = "[scene]\nkind = \"single\"\n[model]\nrho = [0.05, 0.1]\n\
                            u = [2.5, 3.0]\nsigma = [0.0, 0.5]\n[grid]\npoints = 200\n";

#[test]
fn a_sweep_over_tension_resumes_and_shards_merge_to_the_whole() {
    let f = config(GRID_OF_AXES);
    let dir = tempfile::tempdir().unwrap();
    let whole = dir.path().join("whole");
    out_to("run", f.path(), &whole).success();
    let (head, rows) = table(&whole.join("results.csv"));
    assert_eq!(rows.len(), 8, "2 ρ × 2 σ̃ × 2 u");
    let at = |r: &Vec<String>| {
        (
            cell(&head, r, "rho"),
            cell(&head, r, "sigma"),
            cell(&head, r, "u"),
        )
    };
    let order: Vec<(f64, f64, f64)> = rows.iter().map(at).collect();
    let mut sorted = order.clone();
    sorted.sort_by(|a, b| a.partial_cmp(b).unwrap());
    assert_eq!(order, sorted, "branches by ρ then σ̃, each along u");
    // Shards split the four branches and merge into the whole run's files.
    let shards = common::run_shards(f.path(), 3, dir.path());
    let merged = dir.path().join("merged");
    common::merge(&merged, &shards).success();
    assert_eq!(
        results_without_times(&whole),
        results_without_times(&merged)
    );
    // Killed after three states: the rerun reuses them and ends with the same table.
    let ck = whole.join("checkpoint.jsonl");
    let text = std::fs::read_to_string(&ck).unwrap();
    let kept: Vec<&str> = text.lines().take(3).collect();
    std::fs::write(&ck, kept.join("\n") + "\n").unwrap();
    let before = results_without_times(&whole);
    let out = tubewrap()
        .arg("run")
        .arg(f.path())
        .arg("--out")
        .arg(&whole)
        .output()
        .unwrap();
    let said = String::from_utf8(out.stdout).unwrap();
    assert!(said.contains("3 reused, 5 computed"), "{said}");
    assert_eq!(before, results_without_times(&whole));
    // The merged folder resumes whole: every state under its own settings.
    let out = tubewrap()
        .arg("run")
        .arg(f.path())
        .arg("--out")
        .arg(&merged)
        .output()
        .unwrap();
    let said = String::from_utf8(out.stdout).unwrap();
    assert!(said.contains("8 reused, 0 computed"), "{said}");
}

#[test]
fn a_chain_sweeps_its_number_of_particles() {
    let f = config(
        "[scene]\nkind = \"chain\"\nparticles = [2, 3]\n[model]\nrho = 0.1\nu = 3.0\n\
         [grid]\npoints = 300\n",
    );
    let dir = tempfile::tempdir().unwrap();
    out_to("run", f.path(), dir.path()).success();
    let (head, rows) = table(&dir.path().join("results.csv"));
    assert_eq!(rows.len(), 2);
    for (row, n) in rows.iter().zip(["2", "3"]) {
        assert_eq!(cell(&head, row, "particles").to_string(), n);
        let args = [
            "--scene",
            "chain",
            "--particles",
            n,
            "--rho",
            "0.1",
            "--u",
            "3",
        ];
        let alone = solved_alone(&[args.as_slice(), &["--points", "300"]].concat());
        let e = cell(&head, row, "E");
        assert!(
            (e - alone).abs() <= SAME_STATE * alone.abs(),
            "n = {n}: {e} vs {alone}"
        );
    }
}

/// `check` on `text` exits 2 with every fragment in its message.
fn refused(text: &str, said: &[&str]) {
    let f = config(text);
    let path = f.path().display().to_string();
    common::refused(&["check", &path], said);
}

#[test]
fn swept_keys_are_checked_value_by_value_and_panels_ask_for_what_is_swept() {
    let one = "[scene]\nkind = \"KIND\"\nPARTICLES\n[model]\nrho = 0.1\nu = 3.0\nMORE\n";
    let case = |kind: &str, more: &str| {
        let particles = if kind == "chain" {
            "particles = [2, 2.5]"
        } else {
            ""
        };
        one.replace("KIND", kind)
            .replace("PARTICLES", particles)
            .replace("MORE", more)
    };
    refused(
        &case("single", "sigma = [0.0, -1.0]"),
        &["model.sigma", "-1"],
    );
    refused(
        &case("single", "aspect = [1.0, 4.0]"),
        &["model.aspect", "4"],
    );
    refused(
        &case(
            "tube",
            "membrane_thickness = { from = 0.1, to = 0.6, step = 0.1 }",
        ),
        &["model.membrane_thickness", "= 0.5", "< 0.5"],
    );
    refused(
        &case(
            "tube",
            "repulsion = { strength = [0.5, -0.5], range = 0.1 }",
        ),
        &["model.repulsion.strength", "-0.5"],
    );
    refused(
        &case("chain", ""),
        &["scene.particles", "2.5", "whole number"],
    );
    let study = |single: &str, tube: &str, panel: &str| {
        format!(
            "[[sweep]]\nname = \"single\"\nscene = \"single\"\nrho = 0.1\nu = 3.0\n{single}\n\
             [[sweep]]\nname = \"tube\"\nscene = \"tube\"\nrho = 0.1\nu = 3.0\n{tube}\n\
             [[derived]]\nname = \"d\"\nformula = \"tube - single\"\n{panel}"
        )
    };
    refused(
        &study("aspect = [1.0, 2.0]", "sigma = [0.0, 0.5]", ""),
        &["derived[0].formula", "varies every key"],
    );
    let curves = "[[panel]]\nname = \"p\"\nkind = \"curves\"\nsweep = \"single\"\ny = \"E\"\nx = \"sigma\"\n";
    refused(
        &study("", "", curves),
        &["panel[0].x", "does not vary sigma"],
    );
    let profiles = "[[panel]]\nname = \"p\"\nkind = \"profiles\"\nsweep = \"single\"\nu = [3.0]\n";
    refused(
        &study("sigma = [0.0, 0.5]", "sigma = [0.0, 0.5]", profiles),
        &["panel[0].u", "also varies sigma"],
    );
}
