//! How the cost grows (`make scaling`): the time of a cold state against the number of
//! points (250 … 16000), a sweep's wall time on 1 and 2 threads (the parallel efficiency),
//! and what the sweep's own branch times predict for more cores and for the shards of a
//! job array. Runs the release binary as a user does; writes `results/scaling/*.csv`, which
//! docs/speed.md tables. Times belong to the machine that ran it (the committed ones: the
//! 2-core machine of the test suite).

mod common;

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

/// Points of the growth table (doubling).
const POINTS: [usize; 7] = [250, 500, 1000, 2000, 4000, 8000, 16000];
/// The cases of the growth table: label and `tubewrap solve` arguments.
const CASES: [(&str, &str); 4] = [
    ("single ρ = 0.1", "--scene single --rho 0.1 --u 3"),
    ("single ρ = 0.01", "--scene single --rho 0.01 --u 3"),
    ("tube ρ = 0.1", "--scene tube --rho 0.1 --u 3"),
    ("tube ρ = 0.01", "--scene tube --rho 0.01 --u 3"),
];
/// The sweep of the thread table: 16 branches (one per ρ) of 8 states, 500 points, as a
/// user's (ρ, u) map would be.
const SWEEP: &str = r#"[[sweep]]
name = "map"
scene = "single"
rho = { from = 0.02, to = 0.32, step = 0.02 }
u = { from = 1.0, to = 4.5, step = 0.5 }
points = 500
"#;
/// Cores and shards the branch times are scheduled on.
const WORKERS: [usize; 5] = [1, 2, 4, 8, 16];

fn binary() -> &'static str {
    env!("CARGO_BIN_EXE_tubewrap")
}

/// Where the CSVs go: `results/scaling` of the crate.
fn out_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("results/scaling")
}

/// One cold `tubewrap solve --json`: (status, iterations, solver time in s, E).
fn solve(args: &str, points: usize) -> (String, u64, f64, f64) {
    let out = common::solve(&format!("{args} --points {points}"));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let r = v.get("record").unwrap_or(&v);
    (
        r["status"].as_str().unwrap_or("?").to_string(),
        r["iterations"].as_u64().unwrap_or(0),
        r["time_s"].as_f64().unwrap_or(f64::NAN),
        r["E"].as_f64().unwrap_or(f64::NAN),
    )
}

fn points_table() -> String {
    let mut csv = String::from("case,points,status,iterations,time_s,us_per_point,E\n");
    for (label, args) in CASES {
        for n in POINTS {
            let (status, it, t, e) = solve(args, n);
            let us = 1e6 * t / n as f64;
            writeln!(csv, "{label},{n},{status},{it},{t:.4},{us:.1},{e}").unwrap();
            eprintln!("{label} {n}: {t:.3} s");
        }
    }
    csv
}

/// The sweep run on `threads` threads into `dir`: its wall time and every state's (ρ, time).
fn sweep(threads: usize, dir: &Path) -> (f64, Vec<(f64, f64)>) {
    let _ = std::fs::remove_dir_all(dir);
    std::fs::create_dir_all(dir).expect("a scratch directory");
    let cfg = dir.join("map.toml");
    std::fs::write(&cfg, SWEEP).expect("the config written");
    let t = Instant::now();
    let status = Command::new(binary())
        .env("RAYON_NUM_THREADS", threads.to_string())
        .arg("run")
        .arg(&cfg)
        .arg("--out")
        .arg(dir.join("out"))
        .output()
        .expect("tubewrap runs");
    assert!(status.status.success(), "tubewrap run failed");
    let wall = t.elapsed().as_secs_f64();
    let timings = std::fs::read_to_string(dir.join("out/map/timings.json")).expect("timings");
    let v: serde_json::Value = serde_json::from_str(&timings).expect("JSON");
    let states = v["per_state"].as_array().expect("per_state");
    let rows = states
        .iter()
        .map(|s| (s["rho"].as_f64().unwrap(), s["time_s"].as_f64().unwrap()))
        .collect();
    (wall, rows)
}

/// The makespan of `jobs` on `workers`, each job to the worker free first, in the order given
/// (as rayon's threads take branches).
fn makespan(jobs: &[f64], workers: usize) -> f64 {
    let mut free = vec![0.0f64; workers];
    for &j in jobs {
        let w = free
            .iter_mut()
            .min_by(|a, b| a.total_cmp(b))
            .expect("a worker");
        *w += j;
    }
    free.into_iter().fold(0.0, f64::max)
}

/// The time of the slowest of `shards` shards, branch k in shard k mod shards (one core each).
fn slowest_shard(jobs: &[f64], shards: usize) -> f64 {
    let mut sum = vec![0.0f64; shards];
    for (k, &j) in jobs.iter().enumerate() {
        sum[k % shards] += j;
    }
    sum.into_iter().fold(0.0, f64::max)
}

/// Each branch's time (its states' sum), one branch per ρ, in sweep order (ρ ascending).
fn branch_times(states: &[(f64, f64)]) -> Vec<f64> {
    let mut branch: BTreeMap<u64, f64> = BTreeMap::new();
    for &(rho, t) in states {
        *branch.entry((rho * 1e6).round() as u64).or_default() += t;
    }
    branch.into_values().collect()
}

fn threads_tables() -> (String, String) {
    let target = std::env::var("CARGO_TARGET_DIR").unwrap_or_else(|_| "target".into());
    let scratch = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(target)
        .join("scaling");
    let mut runs = Vec::new();
    for threads in [1, 2] {
        let (wall, states) = sweep(threads, &scratch.join(format!("t{threads}")));
        eprintln!("{threads} thread(s): {wall:.2} s");
        runs.push((threads, wall, states));
    }
    let mut csv =
        String::from("threads,states,branches,wall_s,state_time_sum_s,speedup,efficiency\n");
    let one = runs[0].1;
    for (threads, wall, states) in &runs {
        let sum: f64 = states.iter().map(|s| s.1).sum();
        let branches = branch_times(states).len();
        let speedup = one / wall;
        let eff = speedup / *threads as f64;
        writeln!(
            csv,
            "{threads},{},{},{wall:.2},{sum:.2},{speedup:.2},{eff:.2}",
            states.len(),
            branches
        )
        .unwrap();
    }
    let jobs = branch_times(&runs[0].2);
    let longest = jobs.iter().copied().fold(0.0, f64::max);
    let mut pred = String::from("workers,cores_makespan_s,shards_slowest_s,longest_branch_s\n");
    for w in WORKERS {
        writeln!(
            pred,
            "{w},{:.2},{:.2},{longest:.2}",
            makespan(&jobs, w),
            slowest_shard(&jobs, w)
        )
        .unwrap();
    }
    (csv, pred)
}

fn main() {
    // (`cargo bench` passes --bench; anything else, e.g. a filter, is ignored.)
    let dir = out_dir();
    std::fs::create_dir_all(&dir).expect("results/scaling");
    let points = points_table();
    std::fs::write(dir.join("points.csv"), &points).expect("points.csv");
    let (threads, predicted) = threads_tables();
    std::fs::write(dir.join("threads.csv"), &threads).expect("threads.csv");
    std::fs::write(dir.join("predicted.csv"), &predicted).expect("predicted.csv");
    println!("{points}\n{threads}\n{predicted}");
}
