//! Whole SQP solves of the foundation's reference problems from rough starts: the 1000-point
//! catenoid and the COPS hanging chain at nh = 800, and the catenoid at 250/1000/4000
//! points to show the cost growing linearly. Before timing, one solve of each prints where
//! its time goes (derivatives, convexification, Clarabel, line search).

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use tubewrap::problems::{catenoid, hanging_chain};
use tubewrap::sqp::{Solution, Sqp};

fn report(name: &str, sol: &Solution) {
    let t = &sol.timing;
    let ms = |s: f64| s * 1e3;
    eprintln!(
        "{name}: {} in {} iterations ({} QP iterations), {:.2} ms: derivatives {:.2} ms, \
         convexify {:.2} ms, Clarabel {:.2} ms, line search {:.2} ms (includes any \
         second-order-correction QPs)",
        sol.status,
        sol.iterations,
        sol.qp_iterations,
        ms(t.total),
        ms(t.derivatives),
        ms(t.convexify),
        ms(t.qp),
        ms(t.line_search)
    );
}

fn bench(c: &mut Criterion) {
    let sqp = Sqp::default();
    let mut group = c.benchmark_group("catenoid");
    for points in [250usize, 1000, 4000] {
        let (nlp, _, x0) = catenoid(0.5, 1.0, points - 1);
        report(
            &format!("catenoid {points} points"),
            &sqp.solve(&nlp, &x0).unwrap(),
        );
        group.bench_with_input(BenchmarkId::from_parameter(points), &points, |b, _| {
            b.iter(|| black_box(sqp.solve(&nlp, &x0).unwrap()))
        });
    }
    group.finish();
    let mut group = c.benchmark_group("hanging_chain");
    for nh in [200usize, 800, 3200] {
        let (nlp, x0) = hanging_chain(1.0, 3.0, 4.0, nh);
        report(
            &format!("hanging chain nh = {nh}"),
            &sqp.solve(&nlp, &x0).unwrap(),
        );
        group.bench_with_input(BenchmarkId::from_parameter(nh), &nh, |b, _| {
            b.iter(|| black_box(sqp.solve(&nlp, &x0).unwrap()))
        });
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10);
    targets = bench
}
criterion_main!(benches);
