//! Prolate particles (model.md, "Prolate particles"): spheroids of aspect α = a/b with b = R
//! and the long axis along the axis of symmetry. At α = 1 (through the spheroid's
//! closest-point distance) they are spheres; in a tube they touch at L = 2a with the
//! hard-core bound active, and a repulsion acts on their tip-to-tip gap as on spheres';
//! bad aspects are refused. (The distance against a brute-force closest point and its
//! derivatives, and the enveloped spheroid against its closed forms: unit tests of
//! `physics::particle` and `physics::envelope`; the problems' derivatives with spheroids:
//! tests/derivatives.rs.)

mod common;

use common::num;

use tubewrap::physics::Particle;
use tubewrap::scene::chain::{Chain, ChainSpec};
use tubewrap::scene::single::{Single, SingleSpec};
use tubewrap::scene::tube::{Tube, TubeSpec};
use tubewrap::scene::{Scene, Spec, cold};
use tubewrap::sqp::Settings;

/// An aspect this close to 1 takes the spheroid's path (Newton on the closest point) while
/// changing the energy by about dE/dα · 1e-12 ≈ 1e-10 at most.
const NEAR_SPHERE: f64 = 1.0 + 1e-12;

/// The energy of a physical cold solve of `spec`.
fn energy<S: Scene>(spec: &Spec<S::Options>) -> f64 {
    let st = cold::<S>(spec, &Settings::default()).expect("a state");
    assert!(st.is_physical(), "{:?}", st.verdict());
    st.solution.objective
}

/// α = 1 reproduces the sphere's energies in every scene, through the spheroid's distance
/// at α = 1 + 1e-12: the issue asks 1e-10 relative; held to 1e-11, five times the aspect's
/// own effect (measured 1.5e-12 to 1.7e-12).
#[test]
fn an_aspect_of_one_reproduces_the_sphere() {
    let near = Particle::spheroid(NEAR_SPHERE);
    let single = SingleSpec::new(0.1, 3.0, 500);
    let mut s2 = single.clone();
    s2.options.particle = near;
    let tube = TubeSpec::new(0.1, 3.0, 500);
    let mut t2 = tube.clone();
    t2.options.particle = near;
    let chain = ChainSpec::new(0.1, 3.0, 2, 600);
    let mut c2 = chain.clone();
    c2.options.particle = near;
    let pairs = [
        (energy::<Single>(&single), energy::<Single>(&s2)),
        (energy::<Tube>(&tube), energy::<Tube>(&t2)),
        (energy::<Chain>(&chain), energy::<Chain>(&c2)),
    ];
    for (sphere, spheroid) in pairs {
        let rel = (sphere - spheroid).abs() / sphere.abs();
        assert!(rel < 1e-11, "{sphere} vs {spheroid}: {rel:e}");
    }
}

/// A tube of spheroids (α = 2, ρ = 0.1, u = 3) touches at L = 2a = 4R on the hard-core
/// bound (contact force 2.44 at 500 points); a repulsion of contact force ε/λ_D = 1 leaves
/// it there and lowers the multiplier by exactly that (asked to 1e-7 as for spheres; the
/// second neighbours add e^(−40)), and ε/λ_D = 4 opens the gap.
#[test]
fn spheroids_touch_at_their_length_and_repulsion_acts_on_their_gap() {
    let tube = |extra: &[&str]| {
        let mut args = vec![
            "--scene", "tube", "--rho", "0.1", "--u", "3", "--aspect", "2",
        ];
        args.extend_from_slice(&["--points", "500"]);
        args.extend_from_slice(extra);
        let (code, v) = common::solve_json(&args);
        assert_eq!(code, 0, "solve {args:?} exited {code}");
        v
    };
    let bare = tube(&[]);
    assert_eq!(num(&bare, "L"), 4.0, "{bare}");
    assert_eq!(bare["aspect"].as_f64(), Some(2.0));
    let f = num(&bare, "contact_force");
    assert!(f > 1.5, "{bare}");
    let weak = tube(&["--repulsion-strength", "0.1", "--repulsion-range", "0.1"]);
    assert_eq!(num(&weak, "L"), 4.0, "{weak}");
    assert!(
        (f - num(&weak, "contact_force") - 1.0).abs() < 1e-7,
        "{weak}"
    );
    let strong = tube(&["--repulsion-strength", "0.4", "--repulsion-range", "0.1"]);
    assert!(num(&strong, "L") > 4.0 + 1e-3, "{strong}");
}

/// Aspects below 1 (oblate), beyond the largest accepted and not numbers are refused,
/// naming the flag and the key.
#[test]
fn bad_aspects_are_refused() {
    for a in ["0.5", "3.5", "NaN"] {
        let args = [
            "solve", "--scene", "single", "--rho", "0.1", "--u", "2", "--aspect", a,
        ];
        common::refused(&args, &["--aspect"]);
    }
    let cfg =
        common::config("[scene]\nkind = \"tube\"\n[model]\nrho = 0.1\nu = 2.0\naspect = 0.9\n");
    let path = cfg.path().to_string_lossy().into_owned();
    common::refused(&["run", &path], &["model.aspect"]);
}

/// The bending energy per unit z of membrane lying on the spheroid at height z (lower tip at
/// z = 0, centre at a): 2M² dA/dz = πa(1 + g²)²/g⁵ with g = |q′(θ)|, cos θ = (a − z)/a
/// (2M² = 2α² at the tip, 4π per unit z for a sphere).
fn bound_bending_density(a: f64, z: f64) -> f64 {
    let c = (a - z) / a;
    let g = (c * c + a * a * (1.0 - c * c)).sqrt();
    std::f64::consts::PI * a * (1.0 + g * g).powi(2) / g.powi(5)
}

/// A deeply wrapped spheroid (α = 1.5, ρ = 0.01, u = 6, 1000 points; x = 0.992) carries on
/// its bound membrane the bending density of the spheroid's own surface, from the tip
/// (2M² = 2α² per area: in the contact limit binding there pays from u = 2α²) along the
/// flanks. The membrane lies at d ≈ ρ² = 1e-4 off the surface, varying with the curvature,
/// so its curvature differs from the surface's by O(d k + d″) ~ 1e-3 relative at the tip
/// (measured 7.9e-4 on z ∈ [0.02, 0.15], the pole piece; 6.7e-4 at 2000 points, so not
/// discretisation) and by about d k ≈ 1.5e-4 on the flanks (measured 1.4e-4 on
/// [0.3, 2.25], past the pole junction at z = 0.2); tolerances 1.2e-3 and 2.5e-4.
#[test]
fn bound_membrane_has_the_spheroid_bending_density_from_the_tip() {
    let a = 1.5;
    let mut spec = SingleSpec::new(0.01, 6.0, 1000);
    spec.options.particle = Particle::spheroid(a);
    let st = cold::<Single>(&spec, &Settings::default()).expect("a state");
    assert!(st.is_physical());
    let obs = Single::observe(&st);
    assert!(obs.wrapped_fraction > 0.99, "{}", obs.wrapped_fraction);
    for ((lo, hi), tol) in [((0.02, 0.15), 1.2e-3), ((0.3, 2.25), 2.5e-4)] {
        let devs: Vec<f64> = obs
            .densities
            .iter()
            .filter(|s| (lo..hi).contains(&s.z))
            .map(|s| (s.e_be / bound_bending_density(a, s.z) - 1.0).abs())
            .collect();
        assert!(devs.len() > 20, "[{lo}, {hi}]: {} nodes", devs.len());
        let worst = devs.iter().fold(0.0f64, |m, &d| m.max(d));
        assert!(worst < tol, "[{lo}, {hi}]: {worst:e}");
    }
}
