//! Every answer is the equilibrium (issue 29): where a point holds several local minima, the
//! lowest physical state is answered, the others listed as metastable, and a sweep's answer
//! at a point does not depend on its range.

mod common;
use common::{config, num, out_to, read_csv, solve_json};
use serde_json::Value;

/// `tubewrap solve --scene single --json <args>`, asserted to exit 0.
fn solve(args: &[&str]) -> Value {
    let mut all = vec!["--scene", "single"];
    all.extend_from_slice(args);
    let (code, v) = solve_json(&all);
    assert_eq!(code, 0, "{args:?}: {v}");
    v
}

/// The states a record lists as metastable: (branch, E).
fn metastable(v: &Value) -> Vec<(String, f64)> {
    let list = v["branches"].as_array().cloned().unwrap_or_default();
    let meta = list.iter().filter(|b| b["metastable"] == Value::Bool(true));
    meta.map(|b| (b["branch"].as_str().unwrap().to_string(), num(b, "E")))
        .collect()
}

/// Half the last digit of a reference given to 4 decimals: the independent solver's energies
/// (model.md, "Branches and the equilibrium": arc length and tangent angle, 2000 points) at
/// ρ = 0.05, σ̃ = 0.5, and the issue's.
const REFERENCE_ROUNDING: f64 = 5e-5;

#[test]
fn under_tension_the_lower_of_partial_and_deep_is_answered() {
    // (u, equilibrium branch, its reference E, metastable branch, its reference E)
    let cases = [
        (2.9, "partial", -6.6529, "deep", -6.0831),
        (3.1, "deep", -8.5146, "partial", -8.1337),
    ];
    for (u, branch, e_ref, other, e_other) in cases {
        let us = u.to_string();
        let args = [
            "--rho",
            "0.05",
            "--u",
            &us,
            "--sigma",
            "0.5",
            "--error-estimate",
        ];
        let v = solve(&args);
        assert_eq!(v["branch"], branch, "u = {u}: {v}");
        let (e, bar) = (
            num(&v["error"], "E_extrapolated"),
            num(&v["error"], "E_error_bar"),
        );
        assert!(
            (e - e_ref).abs() <= bar + REFERENCE_ROUNDING,
            "u = {u}: E∞ = {e} ± {bar} against {e_ref}"
        );
        // The metastable entry is a 1000-point energy: the equilibrium's 1000-point E is
        // 6.9e-4 (u = 2.9) and 8.0e-4 (u = 3.1) from the reference (measured), the
        // metastable ones 7.5e-4 and 7.8e-4.
        let meta = metastable(&v);
        assert_eq!(meta.len(), 1, "u = {u}: {meta:?}");
        assert_eq!(meta[0].0, other);
        assert!((meta[0].1 - e_other).abs() < 1e-3, "u = {u}: {meta:?}");
        assert!(meta[0].1 > num(&v, "E"));
    }
}

/// A branch the coarse grid finds survives its refinement: at ρ = 0.03, u = 3, σ̃ = 1.1 on
/// 3000 points the partially wrapped state (a shallow profile its start reached in the
/// wrapped layout, which no fine grid of it fits) had been dropped and the deep state,
/// 4.9 above it, answered. The partial state's E at 3000 and 8000 points differs by
/// 2.46e-5 (O(h²): the 3000-point error is about 2.9e-5), so it must lie within 5e-5 of the
/// 8000-point value −4.1209756.
#[test]
fn a_branch_the_coarse_grid_finds_is_not_lost_on_a_fine_grid() {
    let v = solve(&[
        "--rho", "0.03", "--u", "3", "--sigma", "1.1", "--points", "3000",
    ]);
    assert_eq!(v["branch"], "partial", "{v}");
    assert!((num(&v, "E") - -4.1209756).abs() < 5e-5, "{}", num(&v, "E"));
    let meta = metastable(&v);
    assert!(
        meta.iter()
            .any(|(b, e)| b == "deep" && *e > num(&v, "E") + 4.0),
        "{meta:?}"
    );
}

/// A state its own layout cannot fit is not answered for its lower E: at ρ = 0.1, u = 3 on
/// 500 points the wrapped layout (its junction slid to a profile never steeper than 50° at
/// σ̃ = 1.1 and 47° at 1.3, on a grid split for another shape) held −8.1388 at σ̃ = 1.1
/// and −7.7790 at 1.3, 0.059 and 0.044 below the converged minimum, and was answered. z(r) on 500 points is 2.1e-4 and
/// 2.7e-4 from the 8000-point values (O(h²): 4000 and 8000 points differ by 2.5e-6 and
/// 3.2e-6), so the answer must lie within 5e-4 of them.
#[test]
fn an_answer_is_not_a_layouts_artefact_below_the_converged_minimum() {
    for (sigma, e_ref) in [("1.1", -8.0801604), ("1.3", -7.7354998)] {
        let v = solve(&[
            "--rho", "0.1", "--u", "3", "--sigma", sigma, "--points", "500",
        ]);
        assert_eq!(v["status"], "converged", "{v}");
        assert!(
            (num(&v, "E") - e_ref).abs() < 5e-4,
            "σ̃ = {sigma}: {}",
            num(&v, "E")
        );
    }
}

#[test]
fn a_prolate_particle_answers_its_deep_state_not_its_tip_bound_one() {
    // The rows: E of the deep open state as the tool's sweeps found it (given to 3
    // decimals, ±5e-4), and the tip-bound state it had answered instead (given to 4, ±5e-5),
    // now listed as metastable.
    let cases = [
        ("0.01", "1.5", -6.067, -0.1055),
        ("0.1", "1.75", -13.548, -1.6694),
    ];
    for (rho, u, e_deep, e_tip) in cases {
        let v = solve(&["--rho", rho, "--u", u, "--aspect", "2"]);
        assert_eq!(v["branch"], "deep", "ρ = {rho}, u = {u}: {v}");
        assert_eq!(v["phase"], "open");
        assert!((num(&v, "E") - e_deep).abs() <= 5e-4, "{v}");
        let meta = metastable(&v);
        assert!(
            meta.iter()
                .any(|(b, e)| b == "weak" && (e - e_tip).abs() <= REFERENCE_ROUNDING),
            "ρ = {rho}, u = {u}: {meta:?}"
        );
    }
}

#[test]
fn past_the_deep_branch_the_enveloped_state_is_answered() {
    // The deep branch, followed up from u = 6, ends at 7.18 (below u = 8): the state is
    // enveloped; E_env is exact (the issue's −69.3466 is given to 4 decimals).
    let v = solve(&["--rho", "0.05", "--u", "8", "--sigma", "0.5"]);
    assert_eq!(v["phase"], "enveloped", "{v}");
    assert_eq!(v["branch"], "enveloped");
    assert_eq!(num(&v, "E"), num(&v, "E_enveloped"));
    assert!(
        (num(&v, "E") - (-69.3466)).abs() <= REFERENCE_ROUNDING,
        "{v}"
    );
}

/// The (u, E) rows of a single-particle sweep at ρ = 0.01, α = 2 over `us` (a TOML value).
fn sweep(us: &str) -> Vec<(f64, String)> {
    let cfg = config(&format!(
        "[scene]\nkind = \"single\"\n[model]\nrho = 0.01\nu = {us}\naspect = 2.0\n[grid]\npoints = 1000\n"
    ));
    let dir = tempfile::tempdir().unwrap();
    out_to("run", cfg.path(), dir.path()).success();
    let (head, rows) = read_csv(&dir.path().join("results.csv"));
    let col = |n: &str| head.iter().position(|h| h == n).unwrap();
    let (u, e) = (col("u"), col("E"));
    rows.iter()
        .map(|r| (r[u].parse().unwrap(), r[e].clone()))
        .collect()
}

#[test]
fn a_narrow_sweep_answers_what_a_wide_one_does() {
    // (The narrow sweep had stayed on the tip-bound branch; the answer at a point is now
    // the point's own, so the rows agree to the last digit.)
    let narrow = sweep("[1.3, 1.5, 1.75]");
    let wide = sweep("{ from = 1.2, to = 1.8, step = 0.05 }");
    for (u, e) in &narrow {
        let w = wide.iter().find(|(v, _)| (v - u).abs() < 1e-12).unwrap();
        assert_eq!(&w.1, e, "u = {u}");
    }
    assert!(narrow.iter().all(|(_, e)| e.parse::<f64>().unwrap() < -2.0));
}

#[test]
fn a_tube_state_at_the_gradients_precision_reports_its_floor() {
    // (It had stopped "converged" by the decrease test, stationarity 7.3e-3 against 1e-8.)
    let (code, v) = solve_json(&["--scene", "tube", "--rho", "0.05", "--u", "4"]);
    assert_eq!(code, 0, "{v}");
    let (kkt, raw, floor) = (num(&v, "kkt"), num(&v, "kkt_raw"), num(&v, "kkt_floor"));
    // The scaled residual is within tolerance although the gradient's is not: certified by
    // the Newton step (the gradient's residual at 1000 points is at its floor).
    assert!(
        kkt <= 1e-8 && raw > 1e-8 && raw <= floor,
        "{kkt} {raw} {floor}"
    );
    let message = v["message"].as_str().unwrap();
    assert!(message.contains("the full Newton step"), "{message}");
    // E agrees with the state the decrease test had stopped at (f7cf648: −27.036083).
    assert!((num(&v, "E") - (-27.036083)).abs() < 5e-7);
}

#[test]
fn a_state_the_kkt_test_did_not_certify_is_stalled_with_its_numbers() {
    use tubewrap::scene::single::{Single, SingleSpec};
    use tubewrap::study::{RecordStatus, StateRecord};
    let spec = SingleSpec::new(0.1, 3.0, 250);
    let mut st = tubewrap::scene::cold::<Single>(&spec, &Default::default()).unwrap();
    let rec = StateRecord::of_states(&spec, std::slice::from_ref(&st), "test");
    assert_eq!(rec.status, RecordStatus::Converged);
    // The same state as a decrease-test stop above its floor (stationarity 1e-5 against
    // a tolerance of 1e-8 and a floor of 1e-6, no Newton step): flagged, numbers kept.
    let kkt = st.solution.kkt.as_mut().unwrap();
    (kkt.stationarity, kkt.stationarity_floor, kkt.tolerance) = (1e-5, 1e-6, 1e-8);
    kkt.newton_step = None;
    let stalled = StateRecord::of_states(&spec, std::slice::from_ref(&st), "test");
    assert_eq!(stalled.status, RecordStatus::Stalled);
    assert!(!stalled.converged() && stalled.is_result());
    assert_eq!(stalled.energy(), rec.energy());
    assert!(
        (stalled.kkt.unwrap() - 1e-7).abs() < 1e-20,
        "{:?}",
        stalled.kkt
    );
}

#[test]
fn a_curve_breaks_at_a_jump_not_where_a_branch_changes_its_label() {
    use tubewrap::scene::BranchKind::{self, *};
    use tubewrap::study::{BranchState, Phase, StateRecord};
    let rec = |b: BranchKind, metastable: &[BranchKind]| {
        let mut r = StateRecord::failed(0.1, 2.0, 500, String::new(), "test");
        r.branch = Some(b);
        r.branches = metastable
            .iter()
            .map(|&m| BranchState {
                branch: m,
                phase: Phase::Open,
                energy: 0.0,
                wrapped_fraction: 0.0,
                spacing: None,
                equilibrium: false,
                metastable: true,
            })
            .collect();
        r
    };
    // The spheroid: tip-bound, then deep with the tip-bound state metastable beside it.
    assert!(rec(Weak, &[]).jumps_to(&rec(Deep, &[Weak])));
    assert!(rec(Partial, &[Deep]).jumps_to(&rec(Deep, &[])));
    // A sphere wrapping on past x = 0.8: no state coexists, no jump.
    assert!(!rec(Partial, &[]).jumps_to(&rec(Deep, &[])));
    assert!(!rec(Deep, &[Weak]).jumps_to(&rec(Deep, &[Weak])));
    // Envelopment is a jump (model.md: the change at u_fold).
    assert!(rec(Deep, &[]).jumps_to(&rec(Enveloped, &[Deep])));
    assert!(rec(Deep, &[]).jumps_to(&rec(Enveloped, &[])));
}

/// `tubewrap transitions --json <args>`, asserted to exit 0: its first row and its meanings.
fn transitions(args: &[&str]) -> (Value, Value) {
    let v = common::transitions_json(args);
    (v["transitions"][0].clone(), v["meaning"].clone())
}

/// A line's bracket (lo, hi), asserted to be bisected to the 1e-3 `transitions` promises.
fn bracket(row: &Value, key: &str) -> (f64, f64) {
    let (lo, hi) = (num(&row[key], "lo"), num(&row[key], "hi"));
    assert!(0.0 < hi - lo && hi - lo <= 1e-3 + 1e-12, "{key}: {row}");
    (lo, hi)
}

/// How far either side of a bracket the independent solves are: past the bracket (1e-3)
/// and the path dependence of a branch's end (≤ 1e-3 in u, README), near enough that no
/// other line lies between.
const ASIDE: f64 = 0.03;

/// Under tension the deeply wrapped branch ends at u_fold (the sweep put its end
/// near 7.18): `transitions` brackets it, says why the lines it has not found are absent,
/// echoes what it searched; and `solve`, on its own, answers the open deep state just below
/// the bracket and the enveloped one just above.
#[test]
fn transitions_under_tension_bracket_the_deep_branch_end_that_solve_sees() {
    let (row, meaning) = transitions(&["--rho", "0.05", "--sigma", "0.5"]);
    let (lo, hi) = bracket(&row, "u_fold");
    assert!(7.17 < lo && hi < 7.19, "{row}");
    assert_eq!((num(&row, "sigma"), num(&row, "aspect")), (0.5, 1.0));
    assert_eq!(row["u_range"], serde_json::json!([0.5, 12.0]));
    for key in ["u_tight", "u_enveloped"] {
        let why = row[key]["absent"].as_str().unwrap_or("");
        assert!(!why.is_empty(), "{key}: {row}");
    }
    assert!(
        meaning["u_fold"]
            .as_str()
            .is_some_and(|m| m.contains("fold"))
    );
    let at = |u: f64| {
        let us = format!("{u:.4}");
        solve(&["--rho", "0.05", "--u", &us, "--sigma", "0.5"])
    };
    let below = at(lo - ASIDE);
    assert_eq!(below["branch"], "deep", "{below}");
    assert!(num(&below, "E") < num(&below, "E_enveloped"), "{below}");
    let above = at(hi + ASIDE);
    assert_eq!(above["phase"], "enveloped", "{above}");
}

/// A prolate particle (α = 2, ρ = 0.1) has a tip-bound branch that ends (u_jump) above
/// where a deeply wrapped one beside it takes over: `transitions` finds the second, its
/// u_switch is where `solve` changes its answer from the first to the second (each listing
/// the other as metastable), and its u_half is that jump: the two brackets, each bisected
/// on its own to 1e-3, share a point.
#[test]
fn transitions_of_a_spheroid_follow_its_equilibrium_across_the_switch() {
    let (row, _) = transitions(&["--rho", "0.1", "--aspect", "2", "--points", "500"]);
    let (lo, hi) = bracket(&row, "u_switch");
    let (half_lo, half_hi) = bracket(&row, "u_half");
    assert!(half_lo <= hi && lo <= half_hi, "{row}");
    // (Its branch from weak wrapping ends at u_jump: the follow had stepped across it onto
    // the deep branch, from x = 0.05 to 0.93, and lost it.)
    assert!(hi < bracket(&row, "u_jump").0, "{row}");
    assert!(num(&row["u_unwrap"], "hi") < lo, "{row}");
    let at = |u: f64| {
        let us = format!("{u:.4}");
        solve(&[
            "--rho", "0.1", "--u", &us, "--aspect", "2", "--points", "500",
        ])
    };
    let (below, above) = (at(lo - ASIDE), at(hi + ASIDE));
    assert_eq!(below["branch"], "weak", "{below}");
    assert_eq!(above["branch"], "deep", "{above}");
    assert!(!metastable(&below).is_empty() && !metastable(&above).is_empty());
}

/// The branch from weak wrapping is followed only while each step keeps its wrapped
/// fraction (above: at ρ = 0.1, α = 2 u_jump was lost). At ρ = 0.3, α = 2 the branch it
/// jumps to lands at x ≈ 0.87, short of envelopment; it is still found, followed down to
/// where it unwraps, and is the equilibrium from u_switch on, well below the jump, as
/// `solve` answers there (the old follow had put x = 1/2 at the jump, 1.35).
#[test]
fn transitions_of_a_spheroid_keep_the_jump_and_the_branch_it_lands_on() {
    let (row, _) = transitions(&["--rho", "0.3", "--aspect", "2", "--points", "500"]);
    let (unwrap, switch) = (bracket(&row, "u_unwrap"), bracket(&row, "u_switch"));
    let (jump, half) = (bracket(&row, "u_jump"), bracket(&row, "u_half"));
    assert!(unwrap.1 < switch.0 && switch.1 < jump.0, "{row}");
    assert!(half.0 <= switch.1 && switch.0 <= half.1, "{row}");
    assert!(bracket(&row, "u_fold").0 > jump.1, "{row}");
    let us = format!("{:.4}", jump.0 - ASIDE);
    let below_jump = solve(&[
        "--rho", "0.3", "--u", &us, "--aspect", "2", "--points", "500",
    ]);
    assert_eq!(below_jump["branch"], "deep", "{below_jump}");
    assert!(!metastable(&below_jump).is_empty(), "{below_jump}");
}

/// `transitions` takes lists of σ̃ (and α, t): one row per value, each the row that value
/// gives alone.
#[test]
fn transitions_take_a_list_of_tensions() {
    let v = common::transitions_json(&["--rho", "0.1", "--points", "300", "--sigma", "0.7,1.0"]);
    let rows = v["transitions"].as_array().unwrap();
    let sigmas: Vec<f64> = rows.iter().map(|r| num(r, "sigma")).collect();
    assert_eq!(sigmas, [0.7, 1.0]);
    let (alone, _) = transitions(&["--rho", "0.1", "--points", "300", "--sigma", "1.0"]);
    assert_eq!(rows[1]["u_half"], alone["u_half"]);
}
