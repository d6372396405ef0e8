//! What the benchmarks share: the release binary run as a user runs it.

use std::process::{Command, Output};

/// `tubewrap solve --json` with these arguments (whitespace-separated), checked to succeed.
pub fn solve(args: &str) -> Output {
    let out = Command::new(env!("CARGO_BIN_EXE_tubewrap"))
        .args(["solve", "--json"])
        .args(args.split_whitespace())
        .output()
        .expect("tubewrap runs");
    assert!(out.status.success(), "tubewrap solve {args} failed");
    out
}
