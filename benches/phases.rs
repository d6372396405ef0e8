//! The parts of one SQP iteration and whole solves, at 250, 1000 and 4000 points: the
//! single-particle problem at ρ = 0.1, u = 3 at its converged state (stencil evaluation in
//! f64 and with sparse assembly of all derivatives, the convexifying Cholesky
//! factorisation, one QP by the active-set solve and by Clarabel), and the whole solve
//! warm-started from that state's neighbour at u = 3.05 and cold. Each grows linearly in N.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use tubewrap::scene::single::{Single, SingleSpec};
use tubewrap::scene::{cold, forget_solves, from_neighbour};
use tubewrap::sqp::Settings;
use tubewrap::sqp::phases::Phases;

fn bench(c: &mut Criterion) {
    let s = Settings::default();
    let sizes = [250usize, 1000, 4000];
    let states: Vec<_> = sizes
        .iter()
        .map(|&n| cold::<Single>(&SingleSpec::new(0.1, 3.0, n), &s).expect("cold solve"))
        .collect();
    let mut g = c.benchmark_group("phases");
    for (&n, st) in sizes.iter().zip(&states) {
        let model = &st.model;
        let (x, lambda) = (&st.solution.x, &st.solution.multipliers);
        let mut ph = Phases::new(&model.nlp, x, lambda);
        g.bench_with_input(BenchmarkId::new("objective_f64", n), &n, |b, _| {
            b.iter(|| black_box(ph.objective()))
        });
        g.bench_with_input(BenchmarkId::new("evaluate_and_assemble", n), &n, |b, _| {
            b.iter(|| black_box(ph.evaluate()))
        });
        g.bench_with_input(BenchmarkId::new("convexify", n), &n, |b, _| {
            b.iter(|| black_box(ph.convexify()))
        });
        g.bench_with_input(BenchmarkId::new("qp_active_set", n), &n, |b, _| {
            b.iter(|| black_box(ph.qp(true)))
        });
        g.bench_with_input(BenchmarkId::new("qp_clarabel", n), &n, |b, _| {
            b.iter(|| black_box(ph.qp(false)))
        });
    }
    g.finish();
    let mut g = c.benchmark_group("solve");
    g.sample_size(10);
    for (&n, st) in sizes.iter().zip(&states) {
        let next = SingleSpec::new(0.1, 3.05, n);
        g.bench_with_input(BenchmarkId::new("warm", n), &n, |b, _| {
            b.iter(|| {
                forget_solves();
                from_neighbour(black_box(&next), &s, st).unwrap()
            })
        });
        let spec = SingleSpec::new(0.1, 3.0, n);
        g.bench_with_input(BenchmarkId::new("cold", n), &n, |b, _| {
            b.iter(|| {
                forget_solves();
                cold::<Single>(black_box(&spec), &s).unwrap()
            })
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = bench
}
criterion_main!(benches);
