//! `mclab check-values` end to end: a stream of a user's estimates gets the verdict of
//! `mclab estimate` (α = 0.01, fixed before these runs, two-sided z test): a correct
//! estimator is `consistent`, wrong ones are `biased`, heavy tails `unreliable`; bad input
//! exits 2 with one line.
//!
//! The user's estimator throughout: `∫₀¹ x² dx = 1/3` by importance sampling with the
//! density `p(x) = 2x` (`x = √u`), whose estimate is `f(x)/p(x) = x/2` (variance `1/72`).

mod common;

use mclab::points::stream::{batch_rng, uniform};
use serde_json::Value;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Stdio;

const EXACT: f64 = 1.0 / 3.0;

use common::mclab_text as mclab;

/// `n` values of `estimate(x)` with `x = √u`, `u` from stream `(seed, 0)`.
fn values(n: usize, seed: u64, estimate: impl Fn(f64) -> f64) -> Vec<f64> {
    let mut rng = batch_rng(seed, 0);
    (0..n).map(|_| estimate(uniform(&mut rng).sqrt())).collect()
}

fn write_values(dir: &Path, name: &str, xs: &[f64]) -> PathBuf {
    let path = dir.join(name);
    let text: String = xs.iter().map(|x| format!("{x:e}\n")).collect();
    std::fs::write(&path, text).unwrap();
    path
}

fn json(stdout: &str) -> Value {
    serde_json::from_str(stdout).unwrap_or_else(|e| panic!("not JSON ({e}): {stdout}"))
}

const EXACT_ARG: &str = "0.3333333333333333";

#[test]
fn a_correct_estimator_is_consistent_and_the_keys_are_estimates() {
    let dir = common::temp("correct");
    let xs = values(100_000, 11, |x| x / 2.0);
    let path = write_values(&dir, "v.txt", &xs);
    let (code, out, err) = mclab(&[
        "check-values",
        common::s(&path),
        "--exact",
        EXACT_ARG,
        "--json",
    ]);
    assert_eq!(code, 0, "{out}{err}");
    let v = json(&out);
    for key in [
        "mean",
        "std_error",
        "rel_error",
        "z",
        "p_value",
        "verdict",
        "reasons",
        "variance",
        "variance_ci",
        "seconds",
        "ns_per_sample",
        "efficiency",
        "samples",
        "exact",
    ] {
        assert!(v.get(key).is_some(), "missing {key}: {out}");
    }
    assert_eq!(v["verdict"], "consistent");
    assert_eq!(v["samples"], 100_000);
    assert!((v["mean"].as_f64().unwrap() - EXACT).abs() < 5.0 * v["std_error"].as_f64().unwrap());
    let ci = v["variance_ci"].as_array().unwrap();
    let (lo, hi) = (ci[0].as_f64().unwrap(), ci[1].as_f64().unwrap());
    assert!(lo < 1.0 / 72.0 && 1.0 / 72.0 < hi, "{lo} {hi}");
    // The same numbers as the library's verdict on the same values.
    let m = mclab::stats::moments::Moments::from_slice(&xs);
    let lib = mclab::harness::values::check_values(&m, Some(EXACT));
    assert!((lib.mean - v["mean"].as_f64().unwrap()).abs() <= 1e-12 * EXACT);
    assert_eq!(lib.verdict.unwrap().name(), "consistent");
    // Human output: exit 0, the verdict in words.
    let (code, out, _) = mclab(&["check-values", common::s(&path), "--exact", EXACT_ARG]);
    assert_eq!(code, 0);
    assert!(out.contains("consistent"), "{out}");
}

#[test]
fn csv_column_and_stdin_read_the_same_stream() {
    let dir = common::temp("layouts");
    let xs = values(5000, 12, |x| x / 2.0);
    let plain = write_values(&dir, "v.txt", &xs);
    let csv = dir.join("v.csv");
    let text: String = std::iter::once("index,value,weight\n".to_string())
        .chain(xs.iter().enumerate().map(|(i, x)| format!("{i},{x:e},1\n")))
        .collect();
    std::fs::write(&csv, &text).unwrap();
    let (_, a, _) = mclab(&["check-values", common::s(&plain), "--json"]);
    let (_, b, _) = mclab(&["check-values", common::s(&csv), "--json"]);
    assert_eq!(a, b);
    let mut child = common::command()
        .args(["check-values", "-", "--json"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(text.as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(0));
    assert_eq!(common::stdout(&out), a);
}

#[test]
fn without_exact_there_is_no_verdict() {
    let dir = common::temp("no-exact");
    let path = write_values(&dir, "v.txt", &values(20_000, 13, |x| x / 2.0));
    let (code, out, _) = mclab(&["check-values", common::s(&path), "--json"]);
    assert_eq!(code, 0);
    let v = json(&out);
    for key in ["exact", "z", "p_value", "verdict", "rel_error"] {
        assert!(v[key].is_null(), "{key}: {out}");
    }
    assert_eq!(v["reasons"].as_array().unwrap().len(), 0);
    let ci = v["mean_ci"].as_array().unwrap();
    assert!(ci[0].as_f64().unwrap() < EXACT && EXACT < ci[1].as_f64().unwrap());
}

/// Mutants of the user's estimator, each caught at the stated N (seed 14, α = 0.01).
#[test]
fn wrong_estimators_are_biased() {
    let dir = common::temp("biased");
    type Mutant = (&'static str, usize, fn(f64) -> f64);
    let mutants: [Mutant; 3] = [
        // The forgotten 1/pdf: f(x) = x² instead of f(x)/p(x); mean 1/2.
        ("forgotten 1/pdf", 1000, |x| x * x),
        // The pdf used as 2 instead of 2x (a wrong Jacobian): x²/2, mean 1/4.
        ("pdf without its x", 1000, |x| x * x / 2.0),
        // A pdf normalised 1% too high: mean 1/3 / 1.01 (z ≈ 0.028·√N, so ≈ 8.9 here).
        ("pdf 1% off", 100_000, |x| x / 2.02),
    ];
    for (name, n, estimate) in mutants {
        let path = write_values(&dir, "m.txt", &values(n, 14, estimate));
        let (code, out, err) = mclab(&[
            "check-values",
            common::s(&path),
            "--exact",
            EXACT_ARG,
            "--json",
        ]);
        assert_eq!(code, 1, "{name}: {out}{err}");
        let v = json(&out);
        println!("{name} at N = {n}: z {}", v["z"]);
        assert_eq!(v["verdict"], "biased", "{name}: {out}");
        assert!(v["p_value"].as_f64().unwrap() < 0.01, "{name}: {out}");
    }
    // The correct estimator at the same N and seed passes (the mutants' wrong input is
    // what makes them fail, not the seed).
    let path = write_values(&dir, "ok.txt", &values(100_000, 14, |x| x / 2.0));
    let (code, _, _) = mclab(&["check-values", common::s(&path), "--exact", EXACT_ARG]);
    assert_eq!(code, 0);
}

/// Values with infinite variance (Pareto of index 1.5, `x = u^(−1/1.5)`, mean 3) are
/// `unreliable` with the reason, exactly as a built-in estimator's would be; exit 1.
#[test]
fn heavy_tails_are_unreliable_with_the_reason() {
    let dir = common::temp("heavy");
    let mut rng = batch_rng(15, 0);
    let xs: Vec<f64> = (0..100_000)
        .map(|_| (1.0 - uniform(&mut rng)).powf(-1.0 / 1.5))
        .collect();
    let path = write_values(&dir, "pareto.txt", &xs);
    let (code, out, err) = mclab(&["check-values", common::s(&path), "--exact", "3", "--json"]);
    assert_eq!(code, 1, "{out}{err}");
    let v = json(&out);
    assert_eq!(v["verdict"], "unreliable", "{out}");
    let reasons: Vec<&str> = v["reasons"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r.as_str().unwrap())
        .collect();
    assert!(
        reasons
            .iter()
            .any(|r| r.contains("infinite variance") || r.contains("unstable variance")),
        "{reasons:?}"
    );
    // Without --exact the intervals are flagged with the same reasons; no test, exit 0.
    let (code, out, _) = mclab(&["check-values", common::s(&path), "--json"]);
    assert_eq!(code, 0);
    assert!(
        !json(&out)["reasons"].as_array().unwrap().is_empty(),
        "{out}"
    );
    // A rare-hit stream (10 non-zero values in 10⁵) is `unreliable` too.
    let rare: Vec<f64> = (0..100_000)
        .map(|i| if i % 10_000 == 0 { 1e4 } else { 0.0 })
        .collect();
    let path = write_values(&dir, "rare.txt", &rare);
    let (code, out, _) = mclab(&["check-values", common::s(&path), "--exact", "1", "--json"]);
    assert_eq!(code, 1);
    assert_eq!(json(&out)["verdict"], "unreliable", "{out}");
}

/// Bad input: one line on stderr naming the file (and line) or argument, exit 2.
#[test]
fn bad_input_exits_2_with_one_line() {
    let dir = common::temp("bad");
    let file = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        common::s(&p).to_string()
    };
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec![file("rows.csv", "a,value\n1,2\n3\n")],
            "line 3: must be a row of 2",
        ),
        (
            vec![file("col.csv", "a,b\n1,2\n")],
            "line 1: must be a number, or a CSV header",
        ),
        (
            vec![file("nan.txt", "1\n2\nNaN\n")],
            "line 3: must be a finite number, got 'NaN'",
        ),
        (
            vec![file("inf.csv", "value\n1\n-inf\n")],
            "line 3: must be a finite number",
        ),
        (
            vec![file("text.txt", "1\nabc\n")],
            "line 2: must be a finite number, got 'abc'",
        ),
        (vec![file("empty.txt", "")], "must be at least one value"),
        (
            vec![dir.join("missing.txt").display().to_string()],
            "must be a readable file",
        ),
        (
            vec![file("ok.txt", "1\n2\n"), "--exact".into(), "nan".into()],
            "--exact: must be a finite number, got nan",
        ),
        (
            vec![file("ok2.txt", "1\n2\n"), "--exact".into(), "x".into()],
            "--exact: must be a finite number, got x",
        ),
    ];
    for (args, want) in cases {
        let mut full = vec!["check-values".to_string()];
        full.extend(args);
        let refs: Vec<&str> = full.iter().map(String::as_str).collect();
        common::assert_one_line_error(&refs, want);
    }
}

/// Calibration through the library: the correct estimator over 200 seeds (1000 + i) of
/// 2000 values each is `biased` at α = 0.01 a number of times inside the 99.9% binomial
/// band, and never `unreliable`; the 1%-off mutant at 10⁵ values is `biased` at every one
/// of 20 seeds (2000 + i).
#[test]
fn verdicts_are_calibrated_over_seeds() {
    use mclab::harness::values::check_values;
    use mclab::stats::mean_test::Verdict;
    use mclab::stats::moments::Moments;
    let mut biased = 0;
    for i in 0..200 {
        let m = Moments::from_slice(&values(2000, 1000 + i, |x| x / 2.0));
        match check_values(&m, Some(EXACT)).verdict {
            Some(Verdict::Biased) => biased += 1,
            Some(Verdict::Consistent) => {}
            other => panic!("seed {}: {other:?}", 1000 + i),
        }
    }
    let (lo, hi) = mclab::stats::sidak::binomial_band(200, 0.01, 0.999);
    println!("correct estimator: biased at {biased} of 200 seeds (band [{lo}, {hi}])");
    assert!((lo..=hi).contains(&biased), "{biased} not in [{lo}, {hi}]");
    for i in 0..20 {
        let m = Moments::from_slice(&values(100_000, 2000 + i, |x| x / 2.02));
        assert_eq!(
            check_values(&m, Some(EXACT)).verdict,
            Some(Verdict::Biased),
            "seed {}",
            2000 + i
        );
    }
}
