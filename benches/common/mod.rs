//! What the benchmarks share: the release binary run as a user runs it.

use std::process::{Command, Output};

/// `tubewrap` with these arguments (whitespace-separated), checked to succeed.
pub fn run(args: &str) -> Output {
    let out = Command::new(env!("CARGO_BIN_EXE_tubewrap"))
        .args(args.split_whitespace())
        .output()
        .expect("tubewrap runs");
    assert!(out.status.success(), "tubewrap {args} failed");
    out
}

/// `tubewrap solve --json` with these arguments, checked to succeed.
pub fn solve(args: &str) -> Output {
    run(&format!("solve --json {args}"))
}
