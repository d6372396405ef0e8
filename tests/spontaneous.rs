//! Spontaneous curvature m̃ (model.md, "Spontaneous curvature m"): m̃ = 0 unchanged to the
//! bit, the bare cylinder and the enveloped state against their closed forms, a truncation
//! that does not move the energy (the far field's boundary term), the sign convention, the
//! enveloped answer where no open neck exists, the physical form with [units], and bad input
//! named.

mod common;

use common::{REFERENCE, num, solved as solve};
use std::f64::consts::PI;
use tubewrap::physics::{Bilayer, Particle, enveloped};

/// The reference state with `extra` flags.
fn reference(extra: &[&str]) -> serde_json::Value {
    solve(&[&REFERENCE[..], extra].concat())
}

/// m̃ = 0 given is m̃ absent: the same energy to the last bit in every scene.
#[test]
fn zero_spontaneous_curvature_changes_nothing() {
    for base in [
        &[
            "--scene", "single", "--rho", "0.1", "--u", "3", "--points", "400",
        ][..],
        &[
            "--scene", "tube", "--rho", "0.1", "--u", "3", "--points", "300",
        ][..],
    ] {
        let a = solve(base);
        let b = solve(&[base, &["--spontaneous-curvature", "0"]].concat());
        assert_eq!(num(&a, "E").to_bits(), num(&b, "E").to_bits(), "{base:?}");
    }
}

/// Without adhesion a tube is a cylinder of radius a = 1/√(4m̃² + 2σ̃) (outside the
/// particles here) with E/L = 2π(1/(2a) − m̃)² a + 2πσ̃a = 2π√(4m̃² + 2σ̃) − 4πm̃, the period
/// at L = 2R. A cylinder is exact in the finite differences; the radius is left to ≈ 1e-6
/// by the solver's tolerance (E is quadratic about it), as without m̃ (tests/tension.rs).
#[test]
fn a_bare_tube_is_the_cylinder_of_least_energy_with_spontaneous_curvature() {
    for (sigma, m) in [(0.02f64, 0.2f64), (0.05, -0.3)] {
        let v = solve(&[
            "--scene",
            "tube",
            "--rho",
            "0.05",
            "--u",
            "0",
            "--sigma",
            &sigma.to_string(),
            "--spontaneous-curvature",
            &m.to_string(),
        ]);
        let (l, e, r) = (num(&v, "L"), num(&v, "E"), num(&v, "neck_radius"));
        let k = (4.0 * m * m + 2.0 * sigma).sqrt();
        let said = format!("σ̃ = {sigma}, m̃ = {m}: L = {l}, r = {r}, E = {e}");
        assert_eq!(l, 2.0, "{said}");
        assert!(
            (e / l - (2.0 * PI * k - 4.0 * PI * m)).abs() < 1e-9,
            "{said}"
        );
        assert!((r - 1.0 / k).abs() < 1e-5, "{said}");
    }
}

/// Every state says the enveloped energy at its m̃: 8π(1 − m̃(1 + d))² + 4π(1 + d)²(uV̂ + σ̃).
#[test]
fn the_enveloped_energy_carries_the_spontaneous_curvature() {
    let (rho, u, sigma, m) = (0.1, 3.0, 0.5, 0.1);
    let v = reference(&[
        "--sigma",
        "0.5",
        "--spontaneous-curvature",
        "0.1",
        "--points",
        "400",
    ]);
    let e = enveloped(Particle::SPHERE, rho, u, Bilayer { sigma, m });
    assert_eq!(num(&v, "E_enveloped"), e.energy);
    let d = e.distance;
    let v_hat = (-2.0 * d / rho).exp() - 2.0 * (-d / rho).exp();
    let closed = 8.0 * PI * (1.0 - m * (1.0 + d)).powi(2)
        + 4.0 * PI * (1.0 + d).powi(2) * (u * v_hat + sigma);
    assert!((e.energy - closed).abs() < 1e-12);
}

/// Where every open-neck start presses on the wrapping limits (m̃ = 0.5 at ρ = 0.1, u = 3:
/// the membrane would wrap further than an open neck allows), the answer is the enveloped
/// state, converged and said so, with its closed-form energy to the bit; it failed before.
#[test]
fn where_no_open_neck_state_exists_the_answer_is_the_enveloped_state() {
    let v = reference(&["--spontaneous-curvature", "0.5", "--points", "600"]);
    let e = enveloped(Particle::SPHERE, 0.1, 3.0, Bilayer { sigma: 0.0, m: 0.5 });
    assert_eq!(v["status"], "converged", "{v}");
    assert_eq!(v["phase"], "enveloped", "{v}");
    assert_eq!(num(&v, "E"), e.energy);
    let said = v["message"].as_str().unwrap();
    assert!(said.contains("no open-neck state"), "{said}");
    assert!(said.contains("wrapping limit(s)"), "{said}");
}

/// E extrapolated from 1000 and 2000 points at truncation `r_out` (R).
fn extrapolated(m: f64, r_out: f64) -> f64 {
    let (m, r) = (m.to_string(), r_out.to_string());
    common::extrapolated_reference(&["--spontaneous-curvature", &m, "--outer-radius", &r])
}

/// The far field beyond the truncation decays at σ̃ + 2m̃², and the boundary term of
/// −4m̃∫M dA is left out of the profile as the far field cancels it (docs/model.md): moving
/// the truncation from 6R to 12R leaves E within the discretisation error (2e-4 as for
/// tension alone, tests/tension.rs; measured 5e-5 at m̃ = 0.1), the energy converging at
/// second order (with the boundary term kept it converged at first order, gaps 1e-3 to 8e-3).
#[test]
fn moving_the_truncation_leaves_the_energy_with_spontaneous_curvature() {
    let ms = [0.1, -0.3];
    let gaps = common::on_threads(&ms, |m| {
        (extrapolated(m, 6.0) - extrapolated(m, 12.0)).abs()
    });
    for (m, gap) in ms.iter().zip(&gaps) {
        assert!(*gap < 2e-4, "m̃ = {m}: {gaps:?}");
    }
}

/// The sign convention: m̃ > 0 curves the membrane around the particle, so it wraps deeper
/// and its energy is lower; m̃ < 0 the other way.
#[test]
fn positive_spontaneous_curvature_favours_wrapping() {
    let at = |m: &str| reference(&["--points", "400", "--spontaneous-curvature", m]);
    let (minus, zero, plus) = (at("-0.2"), at("0"), at("0.2"));
    let e = |v: &serde_json::Value| num(v, "E");
    let x = |v: &serde_json::Value| num(v, "wrapped_fraction");
    assert!(e(&plus) < e(&zero) && e(&zero) < e(&minus));
    assert!(x(&plus) > x(&zero) && x(&zero) > x(&minus));
}

/// With [units] a curvature in 1/nm becomes m̃ = mR (0.01/nm at R = 20 nm: 0.2), in the
/// table's `spontaneous_curvature` column and back in 1/nm beside it; a table whose config
/// does not set the key has no such column (tables from before the key stay as they were).
#[test]
fn a_curvature_per_nanometre_becomes_the_reduced_one() {
    let cfg = common::config(
        "[units]\nradius_nm = 20.0\nkappa_kT = 20.0\n\n[[sweep]]\nname = \"s\"\n\
         scene = \"single\"\nrho = 0.1\nu = 3.0\nspontaneous_curvature_per_nm = 0.01\n\
         points = 300\n\n[[sweep]]\nname = \"plain\"\nscene = \"single\"\nrho = 0.1\n\
         u = 3.0\npoints = 300\n",
    );
    let dir = tempfile::tempdir().unwrap();
    common::out_to("run", cfg.path(), dir.path()).success();
    let (head, rows) = common::read_csv(&dir.path().join("s/results.csv"));
    let col = |n: &str| {
        head.iter()
            .position(|h| h == n)
            .unwrap_or_else(|| panic!("{n}: {head:?}"))
    };
    let m: f64 = rows[0][col("spontaneous_curvature")].parse().unwrap();
    assert!((m - 0.2).abs() < 1e-12, "{m}");
    let per_nm: f64 = rows[0][col("spontaneous_curvature_per_nm")]
        .parse()
        .unwrap();
    assert!((per_nm - 0.01).abs() < 1e-12, "{per_nm}");
    let (plain, _) = common::read_csv(&dir.path().join("plain/results.csv"));
    assert!(
        !plain.iter().any(|h| h.starts_with("spontaneous_curvature")),
        "{plain:?}"
    );
}

#[test]
fn a_spontaneous_curvature_out_of_range_is_refused_naming_the_flag() {
    let args = [
        &["solve"][..],
        &REFERENCE,
        &["--spontaneous-curvature", "3"],
    ]
    .concat();
    common::refused(&args, &["--spontaneous-curvature", "between"]);
}

/// A `transitions` panel along m̃ on a sweep that does not set the key: each column at its
/// own m̃ (m̃ > 0 brings x = 1/2 to lower u), not every column at the default.
#[test]
fn a_diagram_along_the_spontaneous_curvature_sets_it_in_every_column() {
    let cfg = common::config(
        "[[sweep]]\nname = \"s\"\nscene = \"single\"\nrho = [0.1]\nu = [1.0]\npoints = 300\n\
         [[panel]]\nname = \"t\"\nkind = \"transitions\"\nsweep = \"s\"\nrho = [0.1]\n\
         along = \"spontaneous_curvature\"\nvalues = [0.0, 0.25]\nu = [0.5, 3.0]\n\
         branches_rho = 0.1\nbranches = [0.0, 0.25]\ncaption = \"test\"\n",
    );
    let dir = tempfile::tempdir().unwrap();
    common::out_to("figure", cfg.path(), dir.path()).success();
    let half = |m: &str| common::line_at_curvature(&dir.path().join("t_lines.csv"), "u_half", m);
    // (At ρ = 0.1: 1.94 at m̃ = 0, 1.23 at 0.25 on 500 points, results/curvature/.)
    assert!(half("0.25") < half("0") - 0.5);
}

/// The wrapped fraction of the single particle at (ρ, u, m̃), 1000 points.
fn fraction(rho: f64, u: f64, m: f64) -> f64 {
    let (r, u, m) = (rho.to_string(), u.to_string(), m.to_string());
    let args = [
        "--scene",
        "single",
        "--rho",
        &r,
        "--u",
        &u,
        "--spontaneous-curvature",
        &m,
        "--points",
        "1000",
    ];
    num(&solve(&args), "wrapped_fraction")
}

/// In the contact limit binding starts at u = 2 whatever m̃ (docs/model.md: the cap's
/// −4m̃∫M dA is cancelled by the free membrane's), where a cap's spontaneous curvature alone
/// would move it to 2 − 4m̃ (4 at m̃ = −0.5, 3 at −0.25). As for tension (tests/tension.rs),
/// x(ρ) is extrapolated in √ρ from ρ = 0.01 and 0.005 at u = 2.2 and 2.4, and the line
/// through the two meets x = 0 at 1.977 (m̃ = −0.5) and 1.976 (−0.25) (measured). The
/// estimate moves by up to 0.05 with the pairs chosen (ρ = 0.0025 and 0.00125: 2.008,
/// 2.017; u = 2.1 and 2.2: 1.934 … 1.969; at 2000 points x changes by < 1e-4), so the test
/// asks for 0.05, not the 1e-2 issue 35 hoped for. (For m̃ > 0 the partially wrapped branch
/// ends below u = 2 at these ρ.)
#[test]
fn binding_starts_at_u_2_for_every_spontaneous_curvature_in_the_contact_limit() {
    for m in [-0.5, -0.25] {
        let (onset, x) = common::contact_onset(|rho, u| fraction(rho, u, m));
        assert!(
            (onset - 2.0).abs() < 0.05,
            "m̃ = {m}: x = {x:?}, onset {onset}"
        );
    }
}

/// The lower end of the deeply wrapped branch (`u_unwrap`) at m̃ = 0.15, 1000 points, ρ =
/// 0.02, 0.01, 0.005: 1.2230, 1.1494, 1.0982 (measured), extrapolated to ρ → 0 as
/// u₀ + cρ^p with p fitted to the three (0.52): 0.981, where the contact limit's engulfed
/// sphere stays engulfed from u = 2(1 − 2m̃)² = 0.98 (the neck condition, docs/model.md), not
/// from its first-order 2 − 8m̃ = 0.8. The same extrapolation lands 0.003 below the closed
/// form at m̃ = 0.1 and 0.043 below at m̃ = 0.2 (from ρ = 0.01 … 0.0025: 0.011, 0.014, 0.046;
/// the next order is not known), so the test asks for 0.05.
#[test]
fn the_deep_branch_ends_where_the_engulfed_neck_opens_in_the_contact_limit() {
    let m = 0.15;
    let ends = common::on_threads(&[0.02, 0.01, 0.005], |rho| {
        let (r, m) = (rho.to_string(), m.to_string());
        let args = [
            "--rho",
            &r,
            "--spontaneous-curvature",
            &m,
            "--points",
            "1000",
        ];
        let unwrap = &common::transitions_json(&args)["transitions"][0]["u_unwrap"];
        0.5 * (num(unwrap, "lo") + num(unwrap, "hi"))
    });
    let (d1, d2) = (ends[1] - ends[0], ends[2] - ends[1]);
    let limit = ends[2] + d2 / (d1 / d2 - 1.0);
    let closed = tubewrap::physics::engulfment_limit(m);
    assert!(
        (limit - closed).abs() < 0.05,
        "{ends:?} → {limit}, {closed}"
    );
}
