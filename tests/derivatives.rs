//! num-dual gradients, Jacobians and Hessians of the Lagrangian, as assembled for the
//! solver, agree with central finite differences at random points.

use proptest::prelude::*;
use tubewrap::nlp::{ConstraintKind::*, Nlp};
use tubewrap::problems::{catenoid, hanging_chain};
use tubewrap::stencil;

/// Largest relative disagreement between exact and central-difference derivatives.
/// With steps h = 1e-6(1 + |x|) the truncation error is O(h²) ≈ 1e-12 and the round-off
/// ε·|f|/h ≈ 2e-10·|f|; with values up to O(10) that bounds the disagreement by ≈ 2e-8
/// (the largest seen over these cases: 2.4e-9).
fn fd_mismatch(nlp: &Nlp, x: &[f64], lambda: &[f64]) -> f64 {
    fd_mismatch_with(nlp, x, lambda, 1e-6)
}

/// The same with relative step `step`.
fn fd_mismatch_with(nlp: &Nlp, x: &[f64], lambda: &[f64], step: f64) -> f64 {
    let d = nlp.dense_derivatives(x, lambda);
    let n = x.len();
    let lagrangian_grad = |x: &[f64]| {
        let e = nlp.dense_derivatives(x, lambda);
        (0..n)
            .map(|j| {
                e.gradient[j]
                    - (0..lambda.len())
                        .map(|r| lambda[r] * e.jacobian[r][j])
                        .sum::<f64>()
            })
            .collect::<Vec<f64>>()
    };
    let mut worst = 0.0f64;
    let rel = |a: f64, b: f64| (a - b).abs() / (1.0 + a.abs().max(b.abs()));
    for j in 0..n {
        let h = step * (1.0 + x[j].abs());
        let (mut xp, mut xm) = (x.to_vec(), x.to_vec());
        xp[j] += h;
        xm[j] -= h;
        // Gradient of f and Jacobian of c from values.
        let fd = (nlp.objective(&xp) - nlp.objective(&xm)) / (2.0 * h);
        worst = worst.max(rel(d.gradient[j], fd));
        let (cp, cm) = (nlp.constraint_values(&xp), nlp.constraint_values(&xm));
        for r in 0..cp.len() {
            worst = worst.max(rel(d.jacobian[r][j], (cp[r] - cm[r]) / (2.0 * h)));
        }
        // Hessian column j of the Lagrangian from exact gradients.
        let (gp, gm) = (lagrangian_grad(&xp), lagrangian_grad(&xm));
        for i in 0..n {
            worst = worst.max(rel(d.hessian[i][j], (gp[i] - gm[i]) / (2.0 * h)));
        }
    }
    worst
}

/// Exact derivatives of a scene's problem: no step makes central differences agree to
/// better than ~1e-6 there (third derivatives ~ 1/h_grid⁵ and u/ρ³; below 1e-7 round-off
/// takes over), but their disagreement falls like h² between steps 3e-6 and 3e-7, clear of
/// round-off (ε|f|/h ≈ 1.5e-8): a ratio of 100 (measured 99.8 … 100.2 for every scene,
/// layout, tension and aspect below), where a wrong derivative leaves a floor (a ratio near
/// 1). Asked: 90 to 110, and the finer disagreement below 3e-5 (measured ≤ 1.6e-5).
fn assert_exact(nlp: &Nlp, x: &[f64], lambda: &[f64], what: &str) {
    let (coarse, fine) = (
        fd_mismatch_with(nlp, x, lambda, 3e-6),
        fd_mismatch_with(nlp, x, lambda, 3e-7),
    );
    let ratio = coarse / fine;
    assert!(
        fine < 3e-5 && (90.0..110.0).contains(&ratio),
        "{what}: {coarse:e} → {fine:e}, ratio {ratio}"
    );
}

stencil!(F<4>, |x| x[0] * x[3] * (x[0] + x[1] + x[2])
    + x[2]
    + (x[1] * x[2]).sin());
stencil!(C1<4>, |x| x[0] * x[1] * x[2] * x[3] - 25.0);
stencil!(C2<3>, |x| (x[0] * x[0] + x[1] * x[1]).sqrt() * x[2].exp()
    - 1.0);

fn mixed_problem() -> Nlp {
    let mut nlp = Nlp::new(5);
    nlp.add_objective(F, vec![([0, 1, 2, 3], ()), ([4, 3, 2, 1], ())]);
    nlp.add_constraints(
        "product",
        Inequality,
        C1,
        vec![([0, 1, 2, 3], ()), ([1, 2, 3, 4], ())],
    );
    nlp.add_integral_constraint("sum", Equality, C2, vec![([0, 1, 4], ()), ([2, 3, 0], ())]);
    nlp
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn mixed_stencils_with_shared_variables(
        x in prop::collection::vec(0.5f64..2.0, 5),
        lambda in prop::collection::vec(-2.0f64..2.0, 3),
    ) {
        let m = fd_mismatch(&mixed_problem(), &x, &lambda);
        prop_assert!(m < 2e-8, "mismatch {m}");
    }

    #[test]
    fn catenoid_area(x in prop::collection::vec(0.3f64..2.0, 11)) {
        let (nlp, _, _) = catenoid(0.5, 1.0, 10);
        let m = fd_mismatch(&nlp, &x, &[0.3, -0.7]);
        prop_assert!(m < 2e-8, "mismatch {m}");
    }

    #[test]
    fn hanging_chain_with_arc_length(
        x in prop::collection::vec(-1.0f64..3.0, 18),
        lambda in prop::collection::vec(-2.0f64..2.0, 12),
    ) {
        let (nlp, _) = hanging_chain(1.0, 3.0, 4.0, 8);
        let m = fd_mismatch(&nlp, &x, &lambda);
        prop_assert!(m < 2e-8, "mismatch {m}");
    }
}

/// The single-particle problem (both layouts, every constraint kind: overlap junctions,
/// clearance, slope limits, fold-back, pole symmetry) at a perturbed analytic start, for a
/// sphere and a spheroid (the closest-point distance in the adhesion and clearance rows).
#[test]
fn single_particle_derivatives_match_differences() {
    use tubewrap::physics::Particle;
    use tubewrap::scene::profile::{Layout, cap_and_catenoid};
    use tubewrap::scene::single::{SingleSpec, start_in};
    // Tensionless, and with tension (its excess-area stencils and the far-field term).
    let cases = [(Layout::Wrapped, 2.4), (Layout::Cap, 0.9)]
        .into_iter()
        .flat_map(|c| [(c, 0.0, 1.0), (c, 0.7, 1.0), (c, 0.0, 2.0)]);
    for ((layout, theta), sigma, aspect) in cases {
        let mut spec = SingleSpec::new(0.1, 3.0, 150);
        spec.options.sigma = sigma;
        spec.options.particle = Particle::spheroid(aspect);
        let shape = cap_and_catenoid(theta, spec.options.outer_radius, spec.options.particle);
        let start = start_in(&spec, layout, &shape).unwrap();
        let (model, mut x) = (start.model, start.x0);
        for (i, v) in x.iter_mut().enumerate() {
            *v += 1e-3 * ((i as f64 * 0.7).sin());
        }
        let m = model.nlp.num_constraints();
        let lambda: Vec<f64> = (0..m).map(|r| 0.5 + (r as f64 * 1.3).cos()).collect();
        let what = format!("{layout:?}, σ̃ = {sigma}, α = {aspect}");
        assert_exact(&model.nlp, &x, &lambda, &what);
    }
}

/// The chain problem: particle centres that move with the spacing variables, in the energy
/// and the clearance rows of every particle, at a perturbed analytic start; under tension
/// and with a pair repulsion (λ_D = 0.5: both neighbours and the outer pair), for spheres
/// and for spheroids of aspect 1.5.
#[test]
fn chain_derivatives_match_differences() {
    for aspect in [1.0, 1.5] {
        chain_derivatives_at(aspect);
    }
}

fn chain_derivatives_at(aspect: f64) {
    use tubewrap::physics::{Particle, Repulsion};
    use tubewrap::scene::chain::{ChainSpec, chain_start, start_from};
    let mut spec = ChainSpec::new(0.1, 3.0, 3, 330);
    spec.options.sigma = 0.7;
    spec.options.repulsion = Some(Repulsion {
        strength: 0.3,
        range: 0.5,
    });
    let p = Particle::spheroid(aspect);
    spec.options.particle = p;
    let half = aspect + 0.1;
    let (shape, l) = chain_start(3, half, 2.4, spec.options.outer_radius, p);
    let start = start_from(&spec, &shape, &l, "perturbed analytic start").unwrap();
    let (model, mut x) = (start.model, start.x0);
    for (i, v) in x.iter_mut().enumerate() {
        *v += 1e-3 * ((i as f64 * 0.7).sin());
    }
    let m = model.nlp.num_constraints();
    let lambda: Vec<f64> = (0..m).map(|r| 0.5 + (r as f64 * 1.3).cos()).collect();
    assert_exact(&model.nlp, &x, &lambda, &format!("chain, α = {aspect}"));
}

/// The tube under tension (σ̃ A of the period, with the spacing variable in every node) and
/// with a pair repulsion (a term in the spacing alone; λ_D = 0.5 counts four neighbours),
/// for spheres and spheroids of aspect 2.
#[test]
fn tube_derivatives_with_tension_and_repulsion_match_differences() {
    for aspect in [1.0, 2.0] {
        tube_derivatives_at(aspect);
    }
}

fn tube_derivatives_at(aspect: f64) {
    use tubewrap::physics::{Particle, Repulsion};
    use tubewrap::scene::tube::TubeSpec;
    use tubewrap::scene::{Scene, tube::Tube};
    let mut spec = TubeSpec::new(0.1, 3.0, 120);
    spec.options.particle = Particle::spheroid(aspect);
    spec.options.sigma = 0.7;
    spec.options.repulsion = Some(Repulsion {
        strength: 0.3,
        range: 0.5,
    });
    let start = Tube::cold_starts(&spec).remove(0).unwrap();
    let (model, mut x) = (start.model, start.x0);
    for (i, v) in x.iter_mut().enumerate() {
        *v += 1e-3 * ((i as f64 * 0.7).sin());
    }
    let m = model.nlp.num_constraints();
    let lambda: Vec<f64> = (0..m).map(|r| 0.5 + (r as f64 * 1.3).cos()).collect();
    // (The half period's length is a variable every node's z scales with: third
    // derivatives are largest here.)
    assert_exact(&model.nlp, &x, &lambda, &format!("tube, α = {aspect}"));
}
