//! One tube state at 1000 points (ρ = 0.1, u = 3, and the deep branch at ρ = 0.01): cold
//! (both starts, the lower kept) and warm (continued from the converged state at u − 0.05,
//! a sweep step).

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use tubewrap::scene::tube::{Tube, TubeSpec};
use tubewrap::scene::{cold, forget_solves, from_neighbour};
use tubewrap::sqp::Settings;

fn bench(c: &mut Criterion) {
    let s = Settings::default();
    let mut g = c.benchmark_group("tube_1000");
    g.sample_size(10);
    for rho in [0.1, 0.01] {
        let base = cold::<Tube>(&TubeSpec::new(rho, 2.95, 1000), &s).unwrap();
        assert!(base.converged());
        let next = TubeSpec::new(rho, 3.0, 1000);
        let warm = from_neighbour(&next, &s, &base).unwrap();
        eprintln!(
            "ρ = {rho}: warm {} in {} iterations, {:.2} ms (Clarabel and active-set QPs {:.2} ms), L = {:.4}",
            warm.solution.status,
            warm.solution.iterations,
            warm.solution.timing.total * 1e3,
            warm.solution.timing.qp * 1e3,
            warm.spacings()[0]
        );
        g.bench_function(format!("cold_rho_{rho}"), |b| {
            b.iter(|| {
                forget_solves();
                cold::<Tube>(black_box(&next), &s).unwrap()
            })
        });
        g.bench_function(format!("warm_rho_{rho}"), |b| {
            b.iter(|| {
                forget_solves();
                from_neighbour(black_box(&next), &s, &base).unwrap()
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
