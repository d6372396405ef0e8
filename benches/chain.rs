//! A two-particle chain at 1500 points (ρ = 0.1): cold, and warm (continued from the
//! converged state at a neighbouring u, the step a sweep takes). Before timing, one warm
//! solve prints where its time goes.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use tubewrap::scene::chain::{Chain, ChainSpec};
use tubewrap::scene::{cold, forget_solves, from_neighbour};
use tubewrap::sqp::Settings;

fn bench(c: &mut Criterion) {
    let s = Settings::default();
    let spec = ChainSpec::new(0.1, 3.0, 2, 1500);
    let base = cold::<Chain>(&spec, &s).expect("cold solve");
    assert!(base.converged());
    let next = ChainSpec::new(0.1, 3.05, 2, 1500);
    let warm = from_neighbour(&next, &s, &base).expect("warm solve");
    eprintln!(
        "warm u 3.0 → 3.05: {} in {} iterations, SQP {}; path: {}",
        warm.solution.status,
        warm.solution.iterations,
        warm.solution.timing.describe(),
        warm.path.join("; ")
    );
    let mut g = c.benchmark_group("chain2_1500");
    g.sample_size(10);
    g.bench_function("cold", |b| {
        b.iter(|| {
            forget_solves();
            cold::<Chain>(black_box(&spec), &s).unwrap()
        })
    });
    g.bench_function("warm_continuation", |b| {
        b.iter(|| {
            forget_solves();
            from_neighbour(black_box(&next), &s, &base).unwrap()
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
