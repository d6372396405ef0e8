//! Helpers the command-line tests share: the binary, a config in a temporary file, CSV rows.
#![allow(dead_code)]

use assert_cmd::Command;
use std::io::Write;

/// The tubewrap binary built for these tests.
pub fn tubewrap() -> Command {
    Command::cargo_bin("tubewrap").unwrap()
}

/// `tubewrap <command> <config> --out <dir>`, asserted on by the caller.
pub fn out_to(
    command: &str,
    config: impl AsRef<std::ffi::OsStr>,
    dir: impl AsRef<std::ffi::OsStr>,
) -> assert_cmd::assert::Assert {
    tubewrap()
        .arg(command)
        .arg(config)
        .arg("--out")
        .arg(dir)
        .assert()
}

/// `tubewrap solve --json <args>`: its exit code and the JSON it printed (null if none).
pub fn solve_json(args: &[&str]) -> (i32, serde_json::Value) {
    let out = tubewrap()
        .args(["solve", "--json"])
        .args(args)
        .output()
        .unwrap();
    let v = serde_json::from_slice(&out.stdout).unwrap_or(serde_json::Value::Null);
    (out.status.code().unwrap(), v)
}

/// A solve that must succeed (exit 0), as JSON.
pub fn solved(args: &[&str]) -> serde_json::Value {
    let (code, v) = solve_json(args);
    assert_eq!(code, 0, "solve {args:?} exited {code}");
    v
}

/// The reference state's flags: a single particle at ρ = 0.1, u = 3.
pub const REFERENCE: [&str; 6] = ["--scene", "single", "--rho", "0.1", "--u", "3"];

/// E of the reference state with `extra` flags, extrapolated from 1000 and 2000 points
/// (Richardson, order 2).
pub fn extrapolated_reference(extra: &[&str]) -> f64 {
    let at = |n: &str| {
        let args = [&REFERENCE[..], &["--points", n], extra].concat();
        num(&solved(&args), "E")
    };
    let (coarse, fine) = (at("1000"), at("2000"));
    fine + (fine - coarse) / 3.0
}

/// `text` in a temporary `.toml` file (removed when dropped).
pub fn config(text: &str) -> tempfile::NamedTempFile {
    let mut f = tempfile::Builder::new().suffix(".toml").tempfile().unwrap();
    f.write_all(text.as_bytes()).unwrap();
    f
}

/// The rows of a CSV table (cells with commas are quoted).
pub fn csv_rows(text: &str) -> Vec<Vec<String>> {
    text.lines()
        .map(|l| {
            let (mut cells, mut cur, mut quoted) = (Vec::new(), String::new(), false);
            for c in l.chars() {
                match c {
                    '"' => quoted = !quoted,
                    ',' if !quoted => cells.push(std::mem::take(&mut cur)),
                    c => cur.push(c),
                }
            }
            cells.push(cur);
            cells
        })
        .collect()
}

/// A CSV file as its header and rows.
pub fn read_csv(path: &std::path::Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut rows = csv_rows(&text).into_iter();
    let head = rows.next().unwrap();
    (head, rows.collect())
}

/// `tubewrap <args>` is refused as bad input (exit 2) with a message containing each of
/// `said`.
pub fn refused(args: &[&str], said: &[&str]) {
    let out = tubewrap().args(args).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert!(said.iter().all(|s| err.contains(s)), "{args:?}: {err}");
}

/// The number at key `k` of a JSON object (a test failure naming it if absent).
/// `tubewrap transitions --json <args>`, asserted to exit 0: the JSON it printed.
#[allow(dead_code)] // (not every test binary reads transitions)
pub fn transitions_json(args: &[&str]) -> serde_json::Value {
    let out = tubewrap()
        .args(["transitions", "--json"])
        .args(args)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{args:?}: {err}");
    serde_json::from_slice(&out.stdout).unwrap()
}

pub fn num(v: &serde_json::Value, k: &str) -> f64 {
    v[k].as_f64().unwrap_or_else(|| panic!("{k} in {v}"))
}

/// results.csv without the columns that time the run.
pub fn results_without_times(dir: &std::path::Path) -> String {
    let text = std::fs::read_to_string(dir.join("results.csv")).unwrap();
    let header = text.lines().next().unwrap();
    assert!(
        !header.split(',').any(|h| h == "time_s"),
        "wall times are kept out of results.csv (timings.json): {header}"
    );
    text
}

/// Run `config` as `count` shards into `dir/shard<i>`: the shards' folders.
pub fn run_shards(
    config: &std::path::Path,
    count: usize,
    dir: &std::path::Path,
) -> Vec<std::path::PathBuf> {
    (1..=count)
        .map(|i| {
            let d = dir.join(format!("shard{i}"));
            tubewrap()
                .arg("run")
                .arg(config)
                .args(["--shard", &format!("{i}/{count}"), "--out"])
                .arg(&d)
                .assert()
                .success();
            d
        })
        .collect()
}

/// `tubewrap merge --out <out> <shards…>`, asserted on by the caller.
pub fn merge(out: &std::path::Path, shards: &[std::path::PathBuf]) -> assert_cmd::assert::Assert {
    tubewrap()
        .args(["merge", "--out"])
        .arg(out)
        .args(shards)
        .assert()
}

/// The u of `line` at spontaneous curvature `m` (as written) in a lines table of a diagram
/// along m̃ (`<panel>_lines.csv`).
pub fn line_at_curvature(path: &std::path::Path, line: &str, m: &str) -> f64 {
    let (head, rows) = read_csv(path);
    let col = |n: &str| head.iter().position(|h| h == n).unwrap();
    let r = rows
        .iter()
        .find(|r| r[col("line")] == line && r[col("spontaneous_curvature")] == m)
        .unwrap_or_else(|| panic!("{line} at m̃ = {m}: {rows:?}"));
    r[col("u")].parse().unwrap()
}

/// `f` of each of `values`, each on a thread of its own (the tests' long solves), in order.
pub fn on_threads<T: Copy + Send + Sync>(values: &[T], f: impl Fn(T) -> f64 + Sync) -> Vec<f64> {
    std::thread::scope(|s| {
        let f = &f;
        let handles: Vec<_> = values.iter().map(|&v| s.spawn(move || f(v))).collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    })
}

/// The contact limit's onset of binding from the wrapped fraction `x(ρ, u)`: x extrapolated
/// to ρ → 0 in √ρ from ρ = 0.01 and 0.005 at u = 2.2 and 2.4 (past a tangential contact line
/// the membrane within ρ of the particle reaches ∝ √ρ further), and the u where the line
/// through the two extrapolated x meets x = 0. Also returns the four x.
pub fn contact_onset(x: impl Fn(f64, f64) -> f64 + Sync) -> (f64, Vec<f64>) {
    let cases = [(0.01, 2.2), (0.005, 2.2), (0.01, 2.4), (0.005, 2.4)];
    let xs = on_threads(&cases, |(rho, u)| x(rho, u));
    let root = 2f64.sqrt() - 1.0;
    let limit = |coarse: f64, fine: f64| fine - (coarse - fine) / root;
    let (x1, x2) = (limit(xs[0], xs[1]), limit(xs[2], xs[3]));
    (2.2 - x1 * 0.2 / (x2 - x1), xs)
}
