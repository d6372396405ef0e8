//! One single-particle state at 1000 points (ρ = 0.1): cold (`cold`: coarse grid,
//! then refined) and warm (continued from the converged state at a neighbouring u, the step
//! a sweep takes), plus the bare SQP solve of a warm state on a fixed grid. Before timing,
//! one solve of each prints where its time goes.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use tubewrap::scene::single::{Single, SingleSpec};
use tubewrap::scene::{Scene, cold, forget_solves, from_neighbour};
use tubewrap::sqp::{Settings, Sqp};

fn bench(c: &mut Criterion) {
    let s = Settings::default();
    let base = cold::<Single>(&SingleSpec::new(0.1, 3.0, 1000), &s).expect("cold solve");
    assert!(base.converged());
    let next = SingleSpec::new(0.1, 3.05, 1000);
    let sv = Settings {
        verbose: std::env::var("V").is_ok(),
        ..Settings::default()
    };
    let warm = from_neighbour(&next, &sv, &base).expect("warm solve");
    eprintln!(
        "warm u 3.0 → 3.05: {} in {} iterations, SQP {}; path: {}",
        warm.solution.status,
        warm.solution.iterations,
        warm.solution.timing.describe(),
        warm.path.join("; ")
    );
    let mut g = c.benchmark_group("single_1000");
    g.sample_size(10);
    g.bench_function("cold", |b| {
        b.iter(|| {
            forget_solves();
            cold::<Single>(black_box(&SingleSpec::new(0.1, 3.0, 1000)), &s).unwrap()
        })
    });
    g.bench_function("warm_continuation", |b| {
        b.iter(|| {
            forget_solves();
            from_neighbour(black_box(&next), &s, &base).unwrap()
        })
    });
    // The SQP alone on the converged state's grid, from its x and multipliers.
    let model = Single::build(&next, &base.model.grid);
    let sqp = Sqp::new(s.clone());
    g.bench_function("warm_sqp_only", |b| {
        b.iter(|| {
            sqp.solve_warm(
                &model.nlp,
                black_box(&base.solution.x),
                Some(&base.solution.multipliers),
            )
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
