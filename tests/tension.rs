//! Membrane tension σ̃ (model.md, "Membrane tension σ"): the bare cylinder's radius and
//! energy, σ̃ = 0 unchanged, a truncation that does not move the energy, the enveloped state
//! with its tension, and bad input named.

mod common;

use common::{num, transitions_json};
use std::f64::consts::PI;

use common::solved as solve;

/// Without adhesion a tube is a cylinder of radius √(1/2σ̃) (outside the particles for
/// σ̃ < 1/2) with E/L = π/a + 2πσ̃a = 2π√(2σ̃): the period holds L = 2R. A cylinder is
/// exact in the finite differences (measured to 6e-14).
#[test]
fn a_bare_tube_is_the_cylinder_of_least_energy() {
    for sigma in [0.125f64, 0.02] {
        let s = sigma.to_string();
        let v = solve(&[
            "--scene", "tube", "--rho", "0.05", "--u", "0", "--sigma", &s,
        ]);
        let (l, a) = (num(&v, "L"), (0.5 / sigma).sqrt());
        let (e, r) = (num(&v, "E"), num(&v, "neck_radius"));
        let (be, te) = (num(&v, "E_be"), num(&v, "E_te"));
        let said = format!("σ̃ = {sigma}: L = {l}, r = {r}, E = {e}, E_be = {be}, E_te = {te}");
        assert_eq!(l, 2.0, "{said}");
        let per_length = 2.0 * PI * (2.0 * sigma).sqrt();
        assert!((e / l - per_length).abs() < 1e-9, "{said}");
        // E is quadratic in the radius about a: the solver's tolerance (1e-8 on the
        // stationarity) leaves the radius to ≈ 1e-6 (measured 1.0e-6 at a = 5).
        assert!((r - a).abs() < 1e-5, "{said}");
        // Bending and tension share the cylinder's energy equally at the optimum.
        assert!((te - be).abs() < 1e-5, "{said}");
    }
}

/// σ̃ = 0 is today's problem: the same energy to the last bit, and no tension column.
#[test]
fn zero_tension_changes_nothing() {
    let base = [
        "--scene", "single", "--rho", "0.1", "--u", "3", "--points", "400",
    ];
    let a = solve(&base);
    let b = solve(&[&base[..], &["--sigma", "0"]].concat());
    assert_eq!(num(&a, "E").to_bits(), num(&b, "E").to_bits());
    assert_eq!(num(&b, "E_te"), 0.0);
}

/// E extrapolated from 1000 and 2000 points at truncation radius `r_out` (R).
fn extrapolated(sigma: f64, r_out: f64) -> f64 {
    let (s, r) = (sigma.to_string(), r_out.to_string());
    common::extrapolated_reference(&["--sigma", &s, "--outer-radius", &r])
}

/// Under tension the far field beyond the truncation is the linearised K₀ tail with its
/// energy; moving the truncation from 6R to 12R leaves E within the discretisation error
/// (measured from 1000/2000 points: gaps 8.7e-5, 1.3e-5, 4e-7, 1e-7 for σ̃ = 0.01, 0.1, 1,
/// 10, while the Richardson correction itself is up to 3.8e-4 at 12R; 2e-4 allows twice
/// the largest gap, below that correction).
#[test]
fn moving_the_truncation_leaves_the_energy() {
    let sigmas = [0.01, 0.1, 1.0, 10.0];
    let gaps = common::on_threads(&sigmas, |sigma| {
        (extrapolated(sigma, 6.0) - extrapolated(sigma, 12.0)).abs()
    });
    for (sigma, gap) in sigmas.iter().zip(&gaps) {
        assert!(*gap < 2e-4, "σ̃ = {sigma}: {gaps:?}");
    }
}

/// Every state says the enveloped energy under its tension: 8π + 4π(1 + d)²(u V̂ + σ̃).
#[test]
fn the_enveloped_energy_carries_the_tension() {
    let v = solve(&[
        "--scene", "single", "--rho", "0.1", "--u", "3", "--sigma", "0.5", "--points", "400",
    ]);
    let e = tubewrap::physics::enveloped(
        tubewrap::physics::Particle::SPHERE,
        0.1,
        3.0,
        tubewrap::physics::Bilayer::tension(0.5),
    );
    assert_eq!(num(&v, "E_enveloped"), e.energy);
    let d = e.distance;
    let v_hat = (-2.0 * d / 0.1).exp() - 2.0 * (-d / 0.1).exp();
    let closed = 8.0 * PI + 4.0 * PI * (1.0 + d).powi(2) * (3.0 * v_hat + 0.5);
    assert!((e.energy - closed).abs() < 1e-12);
}

#[test]
fn a_negative_tension_is_refused_naming_the_flag() {
    let args = [
        "solve", "--scene", "single", "--rho", "0.1", "--u", "3", "--sigma", "-1",
    ];
    common::refused(&args, &["--sigma", "between 0 and"]);
}

/// A study sweep given σ in mN/m with [units]: σ̃ = σR²/κ (R = 20 nm, κ = 20 k_BT at 300 K,
/// σ = 0.1 mN/m: σ̃ = 1e-4 · 4e-16 / (20 k_B · 300) = 0.48286), in the table's `sigma`
/// column beside `E_te` and back in mN/m in `sigma_mN_per_m`; without a temperature the
/// conversion is refused, naming the key.
#[test]
fn a_tension_in_millinewton_per_metre_becomes_sigma() {
    let cfg = |units: &str| {
        common::config(&format!(
            "[units]\nradius_nm = 20.0\nkappa_kT = 20.0\n{units}\n\n[[sweep]]\nname = \"s\"\n\
             scene = \"single\"\nrho = 0.1\nu = 3.0\nsigma_mN_per_m = 0.1\npoints = 300\n"
        ))
    };
    let dir = tempfile::tempdir().unwrap();
    let good = cfg("temperature_K = 300.0");
    common::out_to("run", good.path(), dir.path()).success();
    let (head, rows) = common::read_csv(&dir.path().join("s/results.csv"));
    let col = |n: &str| {
        head.iter()
            .position(|h| h == n)
            .unwrap_or_else(|| panic!("{n}: {head:?}"))
    };
    let sigma: f64 = rows[0][col("sigma")].parse().unwrap();
    let expected = 1e-4 * 4e-16 / (20.0 * 1.380649e-23 * 300.0);
    assert!(
        (sigma / expected - 1.0).abs() < 1e-11,
        "{sigma} against {expected}"
    );
    let e_te: f64 = rows[0][col("E_te")].parse().unwrap();
    assert!(e_te > 0.0, "{e_te}");
    // The physical twin gives the tension back in mN/m (σ̃ was rounded to 12 digits).
    let back: f64 = rows[0][col("sigma_mN_per_m")].parse().unwrap();
    assert!((back / 0.1 - 1.0).abs() < 1e-11, "{back}");
    let bad = cfg("");
    let out = common::out_to("run", bad.path(), dir.path()).code(2);
    let err = String::from_utf8_lossy(&out.get_output().stderr).to_string();
    assert!(
        err.contains("sigma_mN_per_m") && err.contains("temperature_K"),
        "{err}"
    );
}

/// E of the single particle at (ρ, u) under σ̃ = 1, 1000 points.
fn partial(rho: f64, u: f64) -> f64 {
    let (r, u) = (rho.to_string(), u.to_string());
    let args = [
        "--scene", "single", "--rho", &r, "--u", &u, "--sigma", "1", "--points", "1000",
    ];
    num(&solve(&args), "E")
}

/// Deserno's contact theory (J. Phys.: Condens. Matter 16, S2061, Fig. 3; w̃ = 2u): at
/// σ̃ = 1 the partially wrapped and the enveloped particle have equal energy at u = 3.0710
/// (w̃ = 6.141983). The partially wrapped energy extrapolated to ρ → 0 from ρ = 0.02, 0.01,
/// 0.005 (E = E₀ + aρ^p, p fitted: 0.59 … 0.60) crosses the contact-limit E_env = 4π(3 − u)
/// between u = 3.0 and 3.1 at 3.084 (measured); the three-point extrapolation's next order
/// is not known, so the test asks for 0.03.
#[test]
fn envelopment_under_tension_is_where_deserno_puts_it() {
    let extrapolated = |u: f64| {
        let e: Vec<f64> = std::thread::scope(|s| {
            let hs: Vec<_> = [0.02, 0.01, 0.005]
                .into_iter()
                .map(|rho| s.spawn(move || partial(rho, u)))
                .collect();
            hs.into_iter().map(|h| h.join().unwrap()).collect()
        });
        let (d1, d2) = (e[1] - e[0], e[2] - e[1]);
        e[2] + d2 / (d1 / d2 - 1.0)
    };
    let gap = |u: f64| extrapolated(u) - 4.0 * PI * (3.0 - u);
    let (g0, g1) = (gap(3.0), gap(3.1));
    assert!(g0 < 0.0 && g1 > 0.0, "{g0} {g1}");
    let u_env = 3.0 + 0.1 * (-g0) / (g1 - g0);
    assert!((u_env - 3.0710).abs() < 0.03, "{u_env}");
}

/// The wrapped fraction of the single particle at (ρ, u, σ̃), 1000 points.
fn fraction(rho: f64, u: f64, sigma: f64) -> f64 {
    let (r, u, s) = (rho.to_string(), u.to_string(), sigma.to_string());
    let args = [
        "--scene", "single", "--rho", &r, "--u", &u, "--sigma", &s, "--points", "1000",
    ];
    num(&solve(&args), "wrapped_fraction")
}

/// In the contact limit binding starts at u = 2 for every σ̃ (model.md), and the wrapped
/// fraction grows from 0 linearly in u − 2. At finite ρ, x counts the membrane within ρ of
/// the particle, which past a tangential contact line reaches ∝ √ρ further: x(ρ) is
/// extrapolated to ρ → 0 in √ρ from ρ = 0.01 and 0.005 at u = 2.2 and 2.4, and the line
/// through the two extrapolated x meets x = 0 at 2.021, 2.010, 2.019 for σ̃ = 0.5, 1, 2
/// (measured; ρ = 0.02 and 0.01 give 1.993 at σ̃ = 1, so the extrapolation is good to about
/// 0.03, and the test asks for 0.05). (At σ̃ ≲ 0.25 the partially wrapped range ends
/// before u = 2.4 at these ρ.)
#[test]
fn binding_starts_at_u_2_for_every_tension_in_the_contact_limit() {
    for sigma in [0.5, 1.0, 2.0] {
        let (onset, x) = common::contact_onset(|rho, u| fraction(rho, u, sigma));
        assert!(
            (onset - 2.0).abs() < 0.05,
            "σ̃ = {sigma}: x = {x:?}, onset {onset}"
        );
    }
}

/// Under tension the partially wrapped branch ends short of envelopment and the deeply
/// wrapped branch, followed down, ends below that (both exist in between: the change is
/// first order); the deep branch falls below the partial one in between. Each is
/// bracketed to 1e-3 (at ρ = 0.1, σ̃ = 1, 500 points: 3.7934, 4.2238, 4.3902).
#[test]
fn tension_makes_the_change_to_deep_wrapping_first_order() {
    let v = transitions_json(&["--rho", "0.1", "--sigma", "1", "--points", "500"]);
    let t = &v["transitions"][0];
    let bracket = |k: &str| {
        let (lo, hi) = (num(&t[k], "lo"), num(&t[k], "hi"));
        assert!(hi - lo <= 1e-3 + 1e-12, "{k}: [{lo}, {hi}]");
        0.5 * (lo + hi)
    };
    let (unwrap, switch, jump) = (bracket("u_unwrap"), bracket("u_switch"), bracket("u_jump"));
    assert!(unwrap < switch && switch < jump, "{unwrap} {switch} {jump}");
}

/// A small tension figure: the branch plots, a diagram per ρ (its name keeps the digits
/// after the dot), both branches in the table with x ≥ 0.9 on the deep one, the spinodals
/// in the lines table; and a panel comparing two sweeps.
#[test]
fn a_tension_figure_draws_both_branches_and_the_diagram() {
    let cfg = common::config(
        r#"
[[sweep]]
name = "s0"
scene = "single"
rho = [0.1]
u = [3.0, 3.5]
points = 300

[[sweep]]
name = "s1"
scene = "single"
rho = [0.1]
u = [3.0, 3.5]
points = 300
sigma = 1.0

[[panel]]
name = "t"
kind = "transitions"
sweep = "s0"
rho = [0.1]
along = "sigma"
values = [1.0]
u = [3.5, 4.8]
branches_rho = 0.1
branches = [1.0]
caption = "test"

[[panel]]
name = "e_0.1"
kind = "compare"
sweeps = ["s0", "s1"]
labels = ["0", "1"]
y = "E"
rho = 0.1
caption = "test"
"#,
    );
    let dir = tempfile::tempdir().unwrap();
    common::out_to("figure", cfg.path(), dir.path()).success();
    for f in ["t_energy", "t_fraction", "t_diagram_rho_0.1", "e_0.1"] {
        for ext in ["svg", "png"] {
            assert!(dir.path().join(format!("{f}.{ext}")).is_file(), "{f}.{ext}");
        }
    }
    let (head, rows) = common::read_csv(&dir.path().join("t_branches.csv"));
    let col = |n: &str| head.iter().position(|h| h == n).unwrap();
    let deep: Vec<f64> = rows
        .iter()
        .filter(|r| r[col("branch")] == "deep")
        .map(|r| r[col("wrapped_fraction")].parse().unwrap())
        .collect();
    assert!(
        !deep.is_empty() && deep.iter().all(|&x| x >= 0.9),
        "{deep:?}"
    );
    let (head, lines) = common::read_csv(&dir.path().join("t_lines.csv"));
    let names: Vec<&str> = lines.iter().map(|r| r[0].as_str()).collect();
    assert_eq!(head[0], "line");
    for l in ["u_jump", "u_unwrap", "u_switch"] {
        assert!(names.contains(&l), "{l} in {names:?}");
    }
}

/// The contact limit of the (σ̃, u) diagram's lines against Deserno's contact theory at
/// σ̃ = 1 (envelopment u = 3.0710, the partially wrapped branch's spinodal 3.7321):
/// extrapolated from ρ = 0.01, 0.005, 0.0025 (1000 points) with the order fitted to the three.
/// The crossing of the branches approaches its limit like ρ^0.65 and the spinodal like ρ^0.95,
/// so the next order is unknown: 0.03, as for the energies' extrapolation above.
#[test]
fn the_diagrams_contact_limit_meets_deserno_at_unit_tension() {
    let cfg = common::config(
        r#"
[[sweep]]
name = "s"
scene = "single"
rho = [0.01]
u = [3.0]
points = 1000
sigma = 1.0

[[panel]]
name = "t"
kind = "transitions"
sweep = "s"
rho = [0.01]
along = "sigma"
values = [1.0]
u = [1.5, 5.0]
branches_rho = 0.01
branches = [1.0]
contact_limit = { rho = [0.01, 0.005, 0.0025], points = 1000 }
caption = "test"
"#,
    );
    let dir = tempfile::tempdir().unwrap();
    common::out_to("figure", cfg.path(), dir.path()).success();
    let (head, rows) = common::read_csv(&dir.path().join("t_contact_limit.csv"));
    let col = |n: &str| head.iter().position(|h| h == n).unwrap();
    let limit = |line: &str| -> f64 {
        let r = rows.iter().find(|r| r[col("line")] == line).expect(line);
        r[col("u_limit")]
            .parse()
            .unwrap_or_else(|_| panic!("{r:?}"))
    };
    let (switch, jump) = (limit("u_switch"), limit("u_jump"));
    assert!((switch - 3.0710).abs() < 0.03, "{switch}");
    assert!((jump - 3.7321).abs() < 0.03, "{jump}");
}
