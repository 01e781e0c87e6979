//! Helpers shared by the integration tests: running the `mclab` binary and fresh folders.
//!
//! Each test binary that declares `mod common;` compiles this file and uses a subset of it.
#![allow(dead_code)] // Each test binary uses only some of these helpers.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The `mclab` binary cargo built for these tests.
pub const MCLAB: &str = env!("CARGO_BIN_EXE_mclab");

/// A `mclab` command run from the package root (so relative paths such as
/// `experiments/scenes/shadow.toml` resolve).
pub fn command() -> Command {
    let mut c = Command::new(MCLAB);
    c.current_dir(env!("CARGO_MANIFEST_DIR"));
    c
}

/// Runs `mclab ARGS...` from the package root and returns its exit status and output.
pub fn mclab(args: &[&str]) -> Output {
    command()
        .args(args)
        .output()
        .expect("the mclab binary runs")
}

/// `mclab ARGS...` as (exit code, stdout, stderr); a death by signal is exit code `-1`.
pub fn mclab_text(args: &[&str]) -> (i32, String, String) {
    let out = mclab(args);
    (out.status.code().unwrap_or(-1), stdout(&out), stderr(&out))
}

/// Asserts that `mclab ARGS...` is bad input as the contract has it: exit 2, nothing on
/// stdout, exactly one line on stderr, and that line contains `want`.
pub fn assert_one_line_error(args: &[&str], want: &str) {
    let (code, out, err) = mclab_text(args);
    assert_eq!(code, 2, "{args:?}: {out}{err}");
    assert!(out.is_empty(), "{args:?}: {out}");
    assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
    assert!(err.contains(want), "{args:?}: {err}");
}

/// The process's standard output as text.
pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// The process's standard error as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A fresh, empty folder `mclab-BINARY-TAG-PID` under the system's temporary folder
/// (`BINARY` is the test file's name, so test files never share a folder).
pub fn temp(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!(
        "mclab-{}-{tag}-{}",
        env!("CARGO_CRATE_NAME"),
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("the temporary folder can be created");
    d
}

/// A path as `&str` (every path these tests build is UTF-8).
pub fn s(p: &Path) -> &str {
    p.to_str().expect("test paths are UTF-8")
}

/// The fields of one CSV line (double-quoted fields may hold commas and `""`).
pub fn csv_fields(line: &str) -> Vec<String> {
    let (mut out, mut cur, mut quoted) = (Vec::new(), String::new(), false);
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '"' if quoted && chars.peek() == Some(&'"') => {
                cur.push('"');
                chars.next();
            }
            '"' => quoted = !quoted,
            ',' if !quoted => out.push(std::mem::take(&mut cur)),
            _ => cur.push(c),
        }
    }
    out.push(cur);
    out
}
