//! The end of wrapping (model.md, "Beyond the paper"): past the fold of the open-neck branch
//! a solve is the enveloped state, E = E_env exactly; the fold is bracketed and an
//! independent fixed-step continuation ends inside the bracket; a neck on the membrane
//! thickness is a tight neck whose multiplier is dE/dt; no state on a slope or fold-back
//! limit is ever converged.

mod common;

use common::{config, out_to, solve_json, transitions_json, tubewrap};
use tubewrap::physics::{Bilayer, Particle, enveloped};
use tubewrap::scene::follow::{FollowSettings, follow};
use tubewrap::scene::single::{Single, SingleOptions};
use tubewrap::scene::transitions;
use tubewrap::scene::{Role, Scene, Spec, cold, warm};
use tubewrap::sqp::Settings;

#[test]
fn past_the_fold_a_solve_is_the_enveloped_state_and_before_it_the_open_one() {
    let (code, v) = solve_json(&["--scene", "single", "--rho", "0.1", "--u", "10"]);
    assert_eq!(code, 0, "{v}");
    assert_eq!(v["phase"], "enveloped");
    let e = v["E"].as_f64().unwrap();
    // The closed form, minimised over d to round-off, and model.md's five decimals.
    assert!(
        (e - enveloped(Particle::SPHERE, 0.1, 10.0, Bilayer::default()).energy).abs() < 1e-12,
        "{e}"
    );
    assert!((e - (-101.92068)).abs() < 1e-6, "{e}");
    assert_eq!(v["E_enveloped"].as_f64(), Some(e));
    assert!(v["message"].as_str().unwrap().contains("u_fold ∈ ["), "{v}");
    assert_eq!(v["wrapped_fraction"], 1.0);
    // At u = 7.5 the open branch still exists and lies below E_env = −70.157: model.md's
    // −71.485 to its rounding plus the 1000-point discretisation error (3e-4).
    let (code, v) = solve_json(&["--scene", "single", "--rho", "0.1", "--u", "7.5"]);
    assert_eq!(code, 0, "{v}");
    assert_eq!(v["phase"], "open");
    let (e, env) = (v["E"].as_f64().unwrap(), v["E_enveloped"].as_f64().unwrap());
    assert!((e - (-71.485)).abs() < 1e-3, "{e}");
    assert!((env - (-70.15732)).abs() < 1e-5 && e < env, "{e} vs {env}");
}

#[test]
fn a_tube_and_a_chain_past_their_folds_are_enveloped_strings() {
    for (args, n) in [
        (vec!["--scene", "tube", "--rho", "0.1", "--u", "10"], 1.0),
        (
            vec![
                "--scene",
                "chain",
                "--particles",
                "2",
                "--rho",
                "0.1",
                "--u",
                "10",
            ],
            2.0,
        ),
    ] {
        let (code, v) = solve_json(&[args.as_slice(), &["--points", "400"]].concat());
        assert_eq!(code, 0, "{v}");
        assert_eq!(v["phase"], "enveloped", "{args:?}");
        let e = v["E"].as_f64().unwrap();
        assert!(
            (e - n * enveloped(Particle::SPHERE, 0.1, 10.0, Bilayer::default()).energy).abs()
                < 1e-10,
            "{e}"
        );
    }
}

/// 400 points: the fold moves by ~1e-3 from 250 to 1000 points, so a coarse grid tests the
/// bracketing, not the discretisation.
const POINTS: usize = 400;

#[test]
fn the_fold_is_bracketed_and_a_fixed_step_continuation_ends_inside() {
    let settings = Settings::default();
    let spec = Spec::with_options(0.1, 0.0, POINTS, SingleOptions::default());
    let (t, _) = transitions::single(&spec, &settings).unwrap();
    let fold = t.u_fold.expect("the open branch ends");
    // The bracket is bisected to 1e-3 (the issue allows 2e-3).
    assert!(fold.width() <= 1e-3 + 1e-12, "{fold:?}");
    // model.md: "near 7.68" at ρ = 0.1.
    assert!((fold.mid() - 7.68).abs() < 0.05, "{fold:?}");
    let half = t.u_half.expect("x passes 1/2");
    assert!(
        half.width() <= 1e-3 + 1e-12 && half.lo > 1.75 && half.hi < 2.25,
        "{half:?}"
    );
    // The bracketing against fixed steps of a quarter bracket, both from one state 0.01
    // below the fold (the grid is refitted along a path, and the fold of the discretised
    // problem moves with it by ~1e-3, so both start from the same state).
    const STEP: f64 = 2.5e-4;
    let start = cold::<Single>(&spec.at(0.1, fold.lo - 0.01), &settings).unwrap();
    assert!(start.is_physical());
    let f = follow(&start, 8.0, &settings, &FollowSettings::default());
    let (lo, hi) = (
        f.trace.last().unwrap().u,
        f.end_above.expect("the branch ends"),
    );
    assert!(hi - lo <= 1e-3, "[{lo}, {hi}]");
    let mut cur = start;
    let last = loop {
        let u = cur.model.spec.u + STEP;
        let s = spec.at(0.1, u);
        let next = warm(&s, &settings, &cur)
            .ok()
            .map(|n| Single::choose_charts(&s, &settings, n));
        match next {
            Some(n) if n.is_physical() => cur = n,
            _ => break cur.model.spec.u,
        }
        assert!(u < hi + 0.05, "the fixed steps passed the fold at {u}");
    };
    // The fixed-step end [last, last + STEP] meets the bracket.
    assert!(
        last <= hi && last + STEP >= lo,
        "fixed steps end at {last}, bracket [{lo}, {hi}]"
    );
}

#[test]
fn a_tight_necks_multiplier_is_the_derivative_of_the_energy_in_the_thickness() {
    // At ρ = 0.1, u = 7.5 the open neck is 0.18R wide: t = 0.2 holds it on the floor.
    let settings = Settings::default();
    let solve = |t: f64| {
        let o = SingleOptions {
            membrane_thickness: t,
            ..SingleOptions::default()
        };
        cold::<Single>(&Spec::with_options(0.1, 7.5, POINTS, o), &settings).unwrap()
    };
    let st = solve(0.2);
    assert!(st.is_physical() && st.tight_neck());
    let floor =
        |a: &&tubewrap::sqp::ActiveConstraint| st.model.roles.of(a) == Some(Role::NeckFloor);
    let lambda: f64 = st
        .solution
        .active
        .iter()
        .filter(floor)
        .map(|a| a.multiplier)
        .sum();
    // Central difference: truncation h²|E'''|/6 and the solves' 1e-8 tolerance over 2h,
    // both below 1e-5; measured agreement 3.3e-6.
    let h = 1e-3;
    let fd = (solve(0.2 + h).solution.objective - solve(0.2 - h).solution.objective) / (2.0 * h);
    assert!(lambda > 0.1, "the floor holds the neck: {lambda}");
    assert!((lambda - fd).abs() < 1e-5, "λ = {lambda}, dE/dt = {fd}");
    // The run reports it: phase tight_neck, the floor active with its multiplier.
    let (code, v) = solve_json(&[
        "--scene",
        "single",
        "--rho",
        "0.1",
        "--u",
        "7.5",
        "--points",
        "400",
        "--membrane-thickness",
        "0.2",
    ]);
    assert_eq!(code, 0, "{v}");
    assert_eq!(v["phase"], "tight_neck");
    let active = v["active"].as_array().unwrap();
    assert!(active.iter().any(|a| a["role"] == "neck_floor"), "{v}");
}

#[test]
fn no_state_on_a_slope_or_fold_back_limit_is_converged() {
    let text = "[[sweep]]\nname = \"single\"\nscene = \"single\"\nrho = [0.1, 0.3]\n\
                u = [6.0, 7.0, 7.7, 8.0, 10.0]\npoints = 300\n\
                [[sweep]]\nname = \"tube\"\nscene = \"tube\"\nrho = 0.1\n\
                u = [8.0, 8.5, 9.0, 12.0]\npoints = 300\n";
    let f = config(text);
    let dir = tempfile::tempdir().unwrap();
    out_to("run", f.path(), dir.path()).success();
    let limits = ["slope_limit", "fold_back", "flare_reach"];
    let mut enveloped = 0;
    for sweep in ["single", "tube"] {
        let path = dir.path().join(sweep).join("summary.json");
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        for st in s["per_state"].as_array().unwrap() {
            if st["status"] != "converged" {
                continue;
            }
            enveloped += (st["phase"] == "enveloped") as usize;
            for a in st["active"].as_array().unwrap() {
                let role = a["role"].as_str().unwrap_or("");
                assert!(!limits.contains(&role), "{sweep}: {a} in a converged state");
            }
        }
    }
    assert!(enveloped >= 3, "past the folds the states are enveloped");
}

#[test]
fn transitions_on_the_command_line_give_brackets_for_each_rho() {
    let v = transitions_json(&["--rho", "0.1,0.3", "--points", "300"]);
    let rows = v["transitions"].as_array().unwrap();
    assert_eq!(rows.len(), 2);
    for (row, rho) in rows.iter().zip([0.1, 0.3]) {
        assert_eq!(row["rho"], rho);
        let (lo, hi) = (
            row["u_fold"]["lo"].as_f64().unwrap(),
            row["u_fold"]["hi"].as_f64().unwrap(),
        );
        assert!(hi > lo && hi - lo <= 1e-3 + 1e-12, "{row}");
    }
    // model.md: the fold is near 7.68 at ρ = 0.1 (at ρ = 0.3 it says near 6.5; this model's
    // branch ends at 6.09 there, with its neck still 0.6R wide: see the README).
    let fold = |k: usize| rows[k]["u_fold"]["lo"].as_f64().unwrap();
    assert!((fold(0) - 7.68).abs() < 0.05 && fold(1) < fold(0), "{v}");
    // A bad ρ names the flag.
    let out = tubewrap()
        .args(["transitions", "--rho", "2"])
        .assert()
        .code(2);
    let err = String::from_utf8(out.get_output().stderr.clone()).unwrap();
    assert!(err.contains("--rho"), "{err}");
}

/// In the contact limit the energy of a tensionless particle is flat in x at u = 2 (bending
/// 8πx against adhesion 4πux), so x passes 1/2 there: u_half(ρ) is linear in ρ near 0, and
/// its extrapolation from ρ = 0.01 and 0.005 lands on 2. At ρ = 0.005 the weakly wrapped
/// z(r) cap turns vertical before x = 1/2 and the branch goes on in the wrapped layout.
#[test]
fn in_the_contact_limit_x_reaches_one_half_at_u_two() {
    let settings = Settings::default();
    let half = |rho: f64| {
        let spec = Spec::with_options(rho, 0.0, 500, SingleOptions::default());
        let (t, _) = transitions::single(&spec, &settings).unwrap();
        t.u_half
            .unwrap_or_else(|| panic!("x passes 1/2 at ρ = {rho}"))
    };
    let (a, b) = std::thread::scope(|s| {
        let a = s.spawn(|| half(0.005));
        let b = half(0.01);
        (a.join().unwrap(), b)
    });
    let limit = 2.0 * a.mid() - b.mid();
    // Brackets of 1e-3 (±5e-4 each, ±1.5e-3 extrapolated) and the 500-point discretisation
    // (u_half moves by 1e-4 from 500 to 1000 points at ρ = 0.1).
    assert!((limit - 2.0).abs() < 2e-3, "{a:?} {b:?} → {limit}");
}

/// On a membrane t = 0.1 R thick at ρ = 0.01 the open neck narrows onto the thickness, and
/// later the enveloped state falls below the tight neck: `transitions` brackets both, and
/// independent cold solves either side of the second are a tight neck above E_env and the
/// enveloped state.
#[test]
fn on_a_thick_membrane_the_neck_rests_on_it_and_then_the_particle_is_enveloped() {
    let v = transitions_json(&[
        "--rho",
        "0.01",
        "--points",
        "500",
        "--membrane-thickness",
        "0.1",
    ]);
    let row = &v["transitions"][0];
    let bracket = |k: &str| {
        (
            row[k]["lo"].as_f64().unwrap(),
            row[k]["hi"].as_f64().unwrap(),
        )
    };
    let (tight, env) = (bracket("u_tight"), bracket("u_enveloped"));
    assert!(tight.1 - tight.0 <= 1e-3 + 1e-12 && env.1 - env.0 <= 1e-3 + 1e-12);
    assert!(tight.1 < env.0, "{tight:?} {env:?}");
    let at = |u: f64| {
        let u = u.to_string();
        let args = [
            "--scene", "single", "--rho", "0.01", "--u", &u, "--points", "500",
        ];
        solve_json(&[&args[..], &["--membrane-thickness", "0.1"]].concat())
    };
    let (code, below) = at(env.0 - 0.02);
    assert_eq!(
        (code, below["phase"].as_str()),
        (0, Some("tight_neck")),
        "{below}"
    );
    let (e, e_env) = (below["E"].as_f64(), below["E_enveloped"].as_f64());
    assert!(e.unwrap() < e_env.unwrap(), "{below}");
    let (code, above) = at(env.1 + 0.02);
    assert_eq!(
        (code, above["phase"].as_str()),
        (0, Some("enveloped")),
        "{above}"
    );
}

/// A small phase diagram: both plots, every grid state classed, the lines from
/// `transitions` with brackets of 1e-3, and the diagram's regions (read off the followed
/// branches on the panel's own ρ) giving every state of the sweeps its class and ΔE.
#[test]
fn a_phase_diagram_draws_classes_and_bracketed_lines() {
    let cfg = common::config(
        r#"
[[sweep]]
name = "single"
scene = "single"
rho = [0.1]
u = [1.5, 2.5, 4.0, 8.0]
points = 300

[[sweep]]
name = "tube"
scene = "tube"
rho = [0.1]
u = [1.5, 2.5, 4.0, 8.0]
points = 300

[[derived]]
name = "dE"
formula = "tube - single"

[[panel]]
name = "p"
kind = "phases"
single = "single"
tube = "tube"
derived = "dE"
levels = [-1.0]
rho = [0.05, 0.1]
caption = "test"
"#,
    );
    let dir = tempfile::tempdir().unwrap();
    out_to("figure", cfg.path(), dir.path()).success();
    for f in ["p.svg", "p.png", "p_delta_e.svg", "p_delta_e.png"] {
        assert!(dir.path().join(f).is_file(), "{f}");
    }
    let (head, states) = common::read_csv(&dir.path().join("p_states.csv"));
    let class = head.iter().position(|h| h == "class").unwrap();
    let classes: Vec<&str> = states.iter().map(|r| r[class].as_str()).collect();
    assert_eq!(
        classes[..2],
        ["weakly wrapped (x < 1/2)", "deeply wrapped, open neck"]
    );
    let col = |n: &str| head.iter().position(|h| h == n).unwrap();
    for r in &states {
        assert_eq!(r[col("class")], r[col("class_in_diagram")], "{r:?}");
        let d = |n: &str| r[col(n)].parse::<f64>().unwrap();
        // Between the followed branches' steps (h ≤ 0.5 in u) each E is interpolated
        // linearly, to h²/8 · |E''| with |E''| = 4π |dx/du| ≲ 4π · 0.25 here; ΔE takes two.
        let h: f64 = 0.5;
        let bound = 2.0 * h * h / 8.0 * 4.0 * std::f64::consts::PI * 0.25;
        let (sweep, diagram) = (d("delta_E"), d("delta_E_in_diagram"));
        assert!((sweep - diagram).abs() <= bound, "{r:?}");
    }
    let (head, lines) = common::read_csv(&dir.path().join("p_lines.csv"));
    let col = |n: &str| head.iter().position(|h| h == n).unwrap();
    let half = lines
        .iter()
        .find(|r| r[col("line")] == "u_half")
        .expect("u_half");
    let (lo, hi): (f64, f64) = (
        half[col("u_lo")].parse().unwrap(),
        half[col("u_hi")].parse().unwrap(),
    );
    assert!(hi - lo <= 1e-3 + 1e-12 && lo > 1.5 && hi < 2.5, "{half:?}");
}

/// A phase diagram along the spontaneous curvature at one ρ: its columns are values of m̃
/// (a column `spontaneous_curvature` in both tables), every state of the sweeps gets the
/// class the diagram gives it and its ΔE within the interpolation between the followed
/// branches' steps (as over ρ above), and m̃ > 0 moves x = 1/2 to lower u.
#[test]
fn a_phase_diagram_along_the_spontaneous_curvature_classes_every_state() {
    let sweep = |name: &str| {
        format!(
            "[[sweep]]\nname = \"{name}\"\nscene = \"{name}\"\nrho = [0.1]\nu = [1.0, 2.0]\n\
             spontaneous_curvature = [-0.25, 0.25]\npoints = 300\n"
        )
    };
    let panel = "[[derived]]\nname = \"dE\"\nformula = \"tube - single\"\n\
                 [[panel]]\nname = \"p\"\nkind = \"phases\"\nsingle = \"single\"\n\
                 tube = \"tube\"\nderived = \"dE\"\nrho = [0.1]\n\
                 along = \"spontaneous_curvature\"\nvalues = [-0.25, 0.25]\n";
    let cfg = config(&format!("{}{}{panel}", sweep("single"), sweep("tube")));
    let dir = tempfile::tempdir().unwrap();
    out_to("figure", cfg.path(), dir.path()).success();
    let (head, states) = common::read_csv(&dir.path().join("p_states.csv"));
    let col = |n: &str| head.iter().position(|h| h == n).unwrap();
    assert_eq!(states.len(), 4);
    for r in &states {
        assert_eq!(r[col("class")], r[col("class_in_diagram")], "{r:?}");
        let d = |n: &str| r[col(n)].parse::<f64>().unwrap();
        // The bound of the diagram over ρ: steps h ≤ 0.5, |E''| ≲ 4π · 0.25, two energies.
        let bound = 2.0 * 0.5f64.powi(2) / 8.0 * 4.0 * std::f64::consts::PI * 0.25;
        assert!(
            (d("delta_E") - d("delta_E_in_diagram")).abs() <= bound,
            "{r:?}"
        );
    }
    let half = |m: &str| common::line_at_curvature(&dir.path().join("p_lines.csv"), "u_half", m);
    assert!(half("0.25") < half("-0.25"));
}
