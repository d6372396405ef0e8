//! The speed table of the README (`make speed`): each row of issue 17's table as a criterion
//! benchmark, then the table itself printed from criterion's own medians beside the
//! baseline measured side by side with the code before the speed work, and the cost of a
//! single-particle state, cold and warm, against the number of points (250 … 8000).
//!
//! Rows marked "whole process" run the release binary (`tubewrap solve`), start-up, cold
//! starts, nested grids and output included. Last, issue 36's cases where users waited
//! seconds, each a whole process timed once beside its time at f7cf648.

mod common;

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::path::Path;
use std::time::{Duration, Instant};
use tubewrap::scene::chain::{Chain, ChainSpec};
use tubewrap::scene::single::{Single, SingleSpec};
use tubewrap::scene::{cold, forget_solves, from_neighbour};
use tubewrap::sqp::Settings;

/// A row of the table: criterion group and id, what it measures, and the baseline median
/// (ms) this bench measured on 2026-12-17 side by side on commit 8ba79a1, the code before
/// the speed work.
struct Row {
    group: &'static str,
    id: &'static str,
    what: &'static str,
    baseline_ms: f64,
}

const ROWS: [Row; 5] = [
    Row {
        group: "speed",
        id: "warm_single_1000",
        what: "warm continuation step, single, 1000 points",
        baseline_ms: 25.1,
    },
    Row {
        group: "speed",
        id: "cold_single_1000_process",
        what: "cold solve, single ρ = 0.1, u = 3, 1000 points (whole process)",
        baseline_ms: 155.0,
    },
    Row {
        group: "speed",
        id: "cold_tube_1000_process",
        what: "cold solve, tube ρ = 0.01, u = 2.4, 1000 points (whole process)",
        baseline_ms: 352.0,
    },
    Row {
        group: "speed",
        id: "chain3_1800",
        what: "chain of 3, ρ = 0.1, u = 3, 1800 points (cold)",
        baseline_ms: 1414.0,
    },
    Row {
        group: "speed_points",
        id: "cold_8000",
        what: "single ρ = 0.1, u = 3, 8000 points (cold)",
        baseline_ms: 1068.0,
    },
];

/// One of issue 36's slow cases: `tubewrap <args>`, and its wall time (s) at f7cf648, the
/// code the issue measured, built and run side by side with 9409e09 on 2026-12-24 on the
/// project's 2-core machine.
struct Case {
    args: &'static str,
    baseline_s: f64,
}

const CASES: &[Case] = &[
    Case {
        args: "solve --scene tube --rho 0.0025 --u 3 --points 2000",
        baseline_s: 15.2,
    },
    Case {
        args: "transitions --rho 0.05 --sigma 0.5 --points 500",
        baseline_s: 3.75,
    },
    Case {
        args: "transitions --rho 0.01 --aspect 2 --points 500",
        baseline_s: 2.95,
    },
    Case {
        args: "solve --scene single --rho 0.05 --u 4 --sigma 0.8 --points 1000",
        baseline_s: 0.63,
    },
];

/// Points of the growth table.
const POINTS: [usize; 6] = [250, 500, 1000, 2000, 4000, 8000];

/// `tubewrap solve` with these arguments, as a user runs it.
fn process(args: &str) {
    common::solve(args);
}

fn rows(c: &mut Criterion) {
    let s = Settings::default();
    let mut g = c.benchmark_group("speed");
    g.sample_size(10).measurement_time(Duration::from_secs(3));
    let base = cold::<Single>(&SingleSpec::new(0.1, 3.0, 1000), &s).expect("cold solve");
    let next = SingleSpec::new(0.1, 3.05, 1000);
    g.bench_function(ROWS[0].id, |b| {
        b.iter(|| {
            forget_solves();
            from_neighbour(black_box(&next), &s, &base).unwrap()
        })
    });
    g.bench_function(ROWS[1].id, |b| {
        b.iter(|| process("--scene single --rho 0.1 --u 3 --points 1000"))
    });
    g.bench_function(ROWS[2].id, |b| {
        b.iter(|| process("--scene tube --rho 0.01 --u 2.4 --points 1000"))
    });
    let chain = ChainSpec::new(0.1, 3.0, 3, 1800);
    g.bench_function(ROWS[3].id, |b| {
        b.iter(|| {
            forget_solves();
            cold::<Chain>(black_box(&chain), &s).unwrap()
        })
    });
    g.finish();
}

fn growth(c: &mut Criterion) {
    let s = Settings::default();
    let mut g = c.benchmark_group("speed_points");
    g.sample_size(10).measurement_time(Duration::from_secs(3));
    for n in POINTS {
        let spec = SingleSpec::new(0.1, 3.0, n);
        g.bench_function(format!("cold_{n}"), |b| {
            b.iter(|| {
                forget_solves();
                cold::<Single>(black_box(&spec), &s).unwrap()
            })
        });
        let base = cold::<Single>(&spec, &s).expect("cold solve");
        let next = SingleSpec::new(0.1, 3.05, n);
        g.bench_function(format!("warm_{n}"), |b| {
            b.iter(|| {
                forget_solves();
                from_neighbour(black_box(&next), &s, &base).unwrap()
            })
        });
    }
    g.finish();
}

/// Criterion's median of a benchmark in ms (from its estimates file), if it ran.
fn median_ms(group: &str, id: &str) -> Option<f64> {
    let dir = std::env::var("CARGO_TARGET_DIR").unwrap_or_else(|_| "target".into());
    let path = Path::new(&dir)
        .join("criterion")
        .join(group)
        .join(id)
        .join("new/estimates.json");
    let text = std::fs::read_to_string(path).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    Some(v["median"]["point_estimate"].as_f64()? / 1e6)
}

fn fmt(ms: Option<f64>) -> String {
    match ms {
        Some(t) if t >= 100.0 => format!("{t:.0} ms"),
        Some(t) => format!("{t:.1} ms"),
        None => "not run".into(),
    }
}

fn table(_: &mut Criterion) {
    println!("\n| measure | baseline (8ba79a1) | now | speed-up |\n|---|---|---|---|");
    for r in &ROWS {
        let now = median_ms(r.group, r.id);
        let gain = now.map_or("".into(), |t| format!("{:.1}×", r.baseline_ms / t));
        println!(
            "| {} | {} | {} | {gain} |",
            r.what,
            fmt(Some(r.baseline_ms)),
            fmt(now)
        );
    }
    println!("\n| points | cold | warm |\n|---|---|---|");
    for n in POINTS {
        let (c, w) = (&format!("cold_{n}"), &format!("warm_{n}"));
        let cell = |id: &str| fmt(median_ms("speed_points", id));
        println!("| {n} | {} | {} |", cell(c), cell(w));
    }
}

/// Issue 36's cases, each run once (they take seconds: criterion's ten samples would take
/// minutes), beside their baseline.
fn cases(_: &mut Criterion) {
    println!("\n| case (whole process) | baseline (f7cf648) | now | speed-up |\n|---|---|---|---|");
    for c in CASES {
        let t = Instant::now();
        common::run(c.args);
        let now = t.elapsed().as_secs_f64();
        let gain = c.baseline_s / now;
        println!(
            "| `tubewrap {}` | {:.2} s | {now:.2} s | {gain:.1}× |",
            c.args, c.baseline_s
        );
    }
}

criterion_group!(benches, rows, growth, table, cases);
criterion_main!(benches);
