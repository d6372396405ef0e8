//! The tube scene against the converged references of model.md: E_tube(ρ = 0.1, u = 3) =
//! −18.530 (the paper and an independent computation agree), ΔE(0.1, 3) = −2.766, the
//! constraint-active and inactive optima at ρ = 0.01, and pinned against free spacings.

use tubewrap::scene::single::{Single, SingleSpec};
use tubewrap::scene::spacing::Spacing;
use tubewrap::scene::tube::{Tube, TubeSpec, TubeState};
use tubewrap::scene::{Scene, cold};
use tubewrap::sqp::Settings;

fn tube(rho: f64, u: f64, points: usize, spacing: Spacing) -> TubeState {
    let mut spec = TubeSpec::new(rho, u, points);
    spec.options.spacing = spacing;
    let st = cold::<Tube>(&spec, &Settings::default()).unwrap();
    assert!(
        st.is_physical(),
        "ρ {rho} u {u} N {points}: {}",
        st.solution.message
    );
    st
}

const FREE: Spacing = Spacing::Free;

/// Richardson extrapolation at order 2 from N and 2N.
fn extrapolate(coarse: f64, fine: f64) -> f64 {
    fine + (fine - coarse) / 3.0
}

#[test]
fn tube_energy_matches_the_converged_reference() {
    let e = [500, 1000, 2000].map(|n| tube(0.1, 3.0, n, FREE).solution.objective);
    let e_inf = extrapolate(e[1], e[2]);
    // The reference −18.530 is rounded to 5e-4; E∞ itself is known to 2e-8 (make
    // convergence).
    assert!(
        (e_inf - (-18.530)).abs() < 5e-4 + 1e-6,
        "E∞ = {e_inf} from {e:?}"
    );
    // One chart, symmetric ends: the differences are already 3e-6 and 1e-6 (near the
    // solver tolerance), so an observed order would be noise; the spread is the check.
    assert!(
        (e[2] - e[1]).abs() < 1e-5 && (e[1] - e[0]).abs() < 1e-5,
        "{e:?}"
    );
    // L = 2R with the hard-sphere bound active, pushed together: dE/dL > 0.
    let st = tube(0.1, 3.0, 1000, FREE);
    let obs = Tube::observe(&st);
    assert!((obs.spacing.unwrap() - 2.0).abs() < 1e-9);
    assert!(obs.contact_force.unwrap() > 0.0);
    // ΔE = E_tube − E_1p from the same grids: −2.766 ± 0.005.
    let s = [500, 1000, 2000].map(|n| {
        cold::<Single>(&SingleSpec::new(0.1, 3.0, n), &Settings::default())
            .unwrap()
            .solution
            .objective
    });
    let s_inf = extrapolate(s[1], s[2]);
    // The converged reference −2.766 carries the independent computation's error (< 1e-3,
    // model.md); our two extrapolations add their GCI bars (1.25 |E_2N − E_N| / 3 each).
    let bars = [(e[1], e[2]), (s[1], s[2])].map(|(a, b)| 1.25 * (b - a).abs() / 3.0);
    assert!(
        (e_inf - s_inf - (-2.766)).abs() < 1e-3 + bars[0] + bars[1],
        "ΔE = {} (bars {bars:?})",
        e_inf - s_inf
    );
}

#[test]
fn at_short_range_the_spacing_bound_is_active_only_at_low_u() {
    let st = tube(0.01, 2.0, 1000, FREE);
    let obs = Tube::observe(&st);
    assert!((obs.spacing.unwrap() - 2.0).abs() < 1e-9 && obs.contact_force.unwrap() > 0.0);
    assert!(st.solution.active("hard_sphere").is_some());
    for u in [2.4, 3.0] {
        let st = tube(0.01, u, 1000, FREE);
        let l = st.spacings()[0];
        assert!(l > 2.1 && l < 2.6, "u {u}: L = {l}");
        assert!(st.solution.active("hard_sphere").is_none());
    }
}

/// At the shortest range the studies use (ρ = 0.0025, u = 3) every grid's cold solve
/// converges on the deep branch (x > 0.99, the spacing off its bound), and E converges at
/// the scheme's second order. On 2000 points the answer is the 500-point solution refined
/// (the analytic starts diverge there; before the tube had a coarse grid the same answer
/// came, in 11 s, from following the branch up from u = 2): this checks that answer, the
/// time is `make speed`'s. Measured: E(500, 1000, 2000) = −12.707263, −12.706458,
/// −12.706258, order 2.01; 4000 points give −12.706208 (order 2.00 again).
#[test]
fn at_the_shortest_range_every_grid_converges_at_second_order() {
    // The observed order of two halvings of h lies within this of 2 (measured 2.01; the
    // differences, 8e-4 and 2e-4, are discretisation alone at the solver tolerance 1e-8).
    // An error in E(2000) of 2.5e-5 upwards or 3.1e-5 downwards, below the 2000-point
    // discretisation error itself (5e-5 against 4000 points), moves it out.
    const ORDER_TOL: f64 = 0.2;
    let states = [500, 1000, 2000].map(|n| tube(0.0025, 3.0, n, FREE));
    for st in &states {
        let obs = Tube::observe(st);
        assert!(
            st.converged(),
            "{}: {}",
            st.model.spec.points,
            st.solution.message
        );
        assert!(obs.wrapped_fraction > 0.99, "x = {}", obs.wrapped_fraction);
        assert!(st.solution.active("hard_sphere").is_none());
    }
    let e = states.map(|st| st.solution.objective);
    let order = ((e[1] - e[0]) / (e[2] - e[1])).log2();
    assert!((order - 2.0).abs() < ORDER_TOL, "order {order} from {e:?}");
}

#[test]
fn a_pinned_spacing_never_beats_the_free_optimum() {
    for (rho, u) in [(0.1, 3.0), (0.01, 2.0), (0.01, 3.0), (0.03, 2.5)] {
        let free = tube(rho, u, 600, FREE).solution.objective;
        for l in [2.0, 2.3, 2.6, 3.0] {
            let pinned = tube(rho, u, 600, Spacing::Pinned(l)).solution.objective;
            // Both are minima of the same discretisation; the pinned one is constrained.
            assert!(
                pinned >= free - 1e-8,
                "ρ {rho} u {u} L {l}: {pinned} < {free}"
            );
        }
    }
}

/// ΔE(u) = E_tube − E_1p, each extrapolated from N = 1000 and 2000 (order 2).
fn delta_e(rho: f64, u: f64) -> f64 {
    let t = [1000, 2000].map(|n| tube(rho, u, n, FREE).solution.objective);
    let s = [1000, 2000].map(|n| {
        cold::<Single>(&SingleSpec::new(rho, u, n), &Settings::default())
            .unwrap()
            .solution
            .objective
    });
    extrapolate(t[0], t[1]) - extrapolate(s[0], s[1])
}

/// The minimum of a parabola through the lowest sample and its neighbours: (u*, value).
fn parabola_min(us: &[f64], vs: &[f64]) -> (f64, f64) {
    let k = (1..us.len() - 1)
        .min_by(|&a, &b| vs[a].total_cmp(&vs[b]))
        .expect("an interior sample");
    let (h, a, b, c) = (us[k + 1] - us[k], vs[k - 1], vs[k], vs[k + 1]);
    let curv = (a - 2.0 * b + c) / (h * h);
    let slope = (c - a) / (2.0 * h);
    let du = -slope / curv;
    (us[k] + du, b + slope * du + 0.5 * curv * du * du)
}

#[test]
fn the_energy_gain_has_its_minimum_between_u_2_and_3() {
    for (rho, us, reference) in [
        (0.1, [2.2, 2.3, 2.4, 2.5, 2.6], -3.32),
        (0.03, [2.0, 2.1, 2.2, 2.3, 2.4], -1.78),
    ] {
        let de: Vec<f64> = us.iter().map(|&u| delta_e(rho, u)).collect();
        let (u_min, de_min) = parabola_min(&us, &de);
        assert!((2.0..3.0).contains(&u_min), "ρ {rho}: u* = {u_min}");
        assert!(
            (de_min - reference).abs() < 0.02,
            "ρ {rho}: min ΔE = {de_min} ({de:?})"
        );
        // ΔE changes sign between u = 1 and 2.
        assert!(delta_e(rho, 1.0) > 0.0 && delta_e(rho, 2.0) < 0.0);
    }
}

#[test]
fn the_largest_optimal_spacing_at_short_range_is_between_2_4_and_2_6() {
    let us = [2.3, 2.4, 2.5, 2.6, 2.7];
    let ls: Vec<f64> = us
        .iter()
        .map(|&u| tube(0.01, u, 1000, FREE).spacings()[0])
        .collect();
    let (_, l_max) = parabola_min(&us, &ls.iter().map(|l| -l).collect::<Vec<_>>());
    assert!(
        (2.4..2.6).contains(&-l_max),
        "max L = {} from {ls:?}",
        -l_max
    );
}

/// At ρ = 0.3 the potential reaches 20ρ = 6R: with L at contact (2R, u = 2) image
/// particles up to three periods away reach the half period. The reported energy must equal
/// that of the same profile with every image out to 50 periods: the Morse tail beyond the
/// 20ρ the scene models is below 2u·e^(−20) ≈ 8e-9 per unit area, on a membrane of area < 4.
#[test]
fn at_contact_every_image_particle_in_range_adheres() {
    use tubewrap::nlp::LocalTerm;
    use tubewrap::scene::curve::{Adhesion, Locals, NodeEnergy, Part};
    let st = tube(0.3, 2.0, 600, FREE);
    assert_eq!(st.spacings()[0], 2.0, "L rests on the hard core");
    assert!(st.model.energy.adhesion.images.len() >= 6);
    let all = NodeEnergy {
        adhesion: Adhesion {
            u: 2.0,
            rho: 0.3,
            particle: tubewrap::physics::Particle::SPHERE,
            centres: vec![0.0],
            images: (-50..=50).filter(|&k| k != 0).map(|k| k as f64).collect(),
        },
        tension: None,
        spontaneous: None,
        part: Part::Total,
    };
    let (pc, x) = (&st.model.pieces[0], &st.solution.x);
    let brute: f64 = (0..=pc.n())
        .map(|i| {
            let mut loc = Locals::default();
            let g = pc.geom(i, &mut loc);
            let local: Vec<f64> = loc.vars.iter().map(|&v| x[v]).collect();
            all.eval(&local, &(g, 2.0 * pc.weight(i)))
        })
        .sum();
    let e = st.solution.objective;
    assert!(
        (e - brute).abs() < 1e-7,
        "E = {e}, with every image {brute}"
    );
}

/// The equilibrium of the tube at ρ = 0.01, u = 3 with L pinned at `l` (1000 points): the
/// record `solve` answers.
fn pinned(rho: f64, l: f64) -> tubewrap::study::StateRecord {
    let text = format!(
        "[scene]\nkind = \"tube\"\npin_spacing = {l}\n[model]\nrho = {rho}\nu = 3.0\n[grid]\npoints = 1000\n"
    );
    let cfg = tubewrap::config::Config::parse(&text, "test").unwrap();
    tubewrap::study::solve_one(&cfg, rho, 3.0).unwrap()
}

#[test]
fn at_a_pinned_spacing_the_equilibrium_is_the_lowest_branch_and_named_by_its_shape() {
    use tubewrap::scene::BranchKind;
    use tubewrap::study::Phase;
    // ρ = 0.01, u = 3 (the constraints figure): at L = 2R the shallow state (x = 0.70);
    // at 2.05R the deeply wrapped one (x ≈ 1, a neck of 0.01R), below the enveloped state
    // (−12.570) and the shallow one (−11.33, listed as metastable): a jump; at 3R the
    // enveloped state, its L kept and dE/dL = 0 (nothing depends on L there).
    let (touch, near, far) = (pinned(0.01, 2.0), pinned(0.01, 2.05), pinned(0.01, 3.0));
    assert_eq!(touch.branch, Some(BranchKind::Shallow));
    assert_eq!(near.branch, Some(BranchKind::Deep));
    let (e, env) = (near.energy().unwrap(), near.energy_enveloped.unwrap());
    // (Below the enveloped state by 0.16κ, a hundred times the 1000-point error.)
    assert!(e < env - 0.1, "E = {e}, E_env = {env}");
    assert_eq!(
        near.lowest_metastable().map(|m| m.branch),
        Some(BranchKind::Shallow)
    );
    assert!(touch.jumps_to(&near));
    assert_eq!(far.phase, Some(Phase::Enveloped));
    let o = &far.values.as_ref().unwrap().observed;
    assert_eq!(
        (o.spacing, o.de_dl, o.contact_force),
        (Some(3.0), Some(0.0), None)
    );
    // A pinned spacing has dE/dL and no contact force; at ρ = 0.1 its dE/dL at 2R is the
    // free optimum's contact force (the hard core holds it there), 0.2008κ/R.
    let o = touch.values.as_ref().unwrap().observed.clone();
    assert!(o.de_dl.is_some_and(|f| f < 0.0) && o.contact_force.is_none());
    let at_contact = pinned(0.1, 2.0).values.unwrap().observed;
    let free = tube(0.1, 3.0, 1000, FREE);
    let force = Tube::observe(&free)
        .contact_force
        .expect("held by the hard core");
    let f = at_contact.de_dl.unwrap();
    assert!(
        (f - force).abs() < 1e-6 && (f - 0.2008).abs() < 5e-5,
        "{f} {force}"
    );
}
