//! `mclab warp-test --external CMD` end to end: the shipped children (plain Python, NumPy,
//! C) pass on the hemisphere; a child with a wrong pdf fails (exit 1); every way a child can
//! misbehave (exits early, wrong field count, too many lines, a non-number, silence past
//! `--timeout`, a command that does not exist) is exit 2 with one line on stderr naming the
//! problem, quickly, with the child killed; NaN pdfs fail the test (exit 1).
//!
//! α = 0.01 family-wise (Šidák over the family), fixed before the runs; seed 1 (the
//! default) unless stated. Where `python3` with NumPy or `cc` is missing, the test using it
//! prints a loud SKIP line and passes.

use std::process::{Command, Output};
use std::time::{Duration, Instant};

fn mclab(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_mclab"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("the mclab binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn json(o: &Output) -> serde_json::Value {
    serde_json::from_slice(&o.stdout).expect("JSON on stdout")
}

/// The first of `python3`, `/usr/bin/python3` that runs `code` successfully.
fn python_with(code: &str) -> Option<&'static str> {
    ["python3", "/usr/bin/python3"].into_iter().find(|p| {
        Command::new(p)
            .args(["-c", code])
            .output()
            .is_ok_and(|o| o.status.success())
    })
}

/// A uniform-hemisphere child in awk, misbehaving in `mode` on sample requests: `ok`,
/// `fields` (two fields), `word` (a non-number), `nan` (NaN pdf), `extra` (one line too
/// many), `exit` (exits after 10 lines of its first sample answer), `wrongpdf` (pdf 1.2/(2π)).
fn awk_child(mode: &str) -> String {
    // mawk reads a pipe in blocks unless told it is interactive.
    let mawk = Command::new("awk")
        .args(["-W", "version"])
        .output()
        .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).contains("mawk"));
    let awk = if mawk { "awk -W interactive" } else { "awk" };
    format!(
        r#"{awk} -v mode={mode} 'function pdf(z) {{ return z >= 0 ? 1 / (2 * 3.141592653589793) : 0 }}
$1 == "pdf" {{ n = $2; for (i = 0; i < n; i++) {{ getline; printf "%.17g\n", (mode == "wrongpdf" ? 1.2 : 1) * pdf($3) }} fflush(); next }}
$1 == "sample" {{ n = $3; for (i = 0; i < n; i++) {{ if (mode == "exit" && i == 10) {{ fflush(); exit 3 }} getline; z = $1; r = sqrt(1 - z * z); p = 2 * 3.141592653589793 * $2;
  if (mode == "fields") printf "%.17g %.17g\n", z, z;
  else if (mode == "word") print "x 0 1 0.5";
  else if (mode == "nan") printf "%.17g %.17g %.17g nan\n", r * cos(p), r * sin(p), z;
  else printf "%.17g %.17g %.17g %.17g\n", r * cos(p), r * sin(p), z, pdf(z) }}
  if (mode == "extra") print "0 0 1 0.15"; fflush(); next }}'"#
    )
}

fn run_awk(mode: &str, extra: &[&str]) -> Output {
    let cmd = awk_child(mode);
    let mut args = vec![
        "warp-test",
        "--external",
        &cmd,
        "--domain",
        "hemisphere",
        "--samples",
        "20000",
    ];
    args.extend_from_slice(extra);
    mclab(&args)
}

/// Exit 2 and one line on stderr containing `needle`.
fn assert_bad_input(o: &Output, needle: &str) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(2), "stderr: {err}");
    assert_eq!(err.lines().count(), 1, "stderr: {err}");
    assert!(err.contains(needle), "wanted '{needle}' in: {err}");
}

#[test]
fn a_correct_awk_child_passes_and_a_wrong_pdf_fails() {
    let svg = std::env::temp_dir().join(format!("mclab-external-{}.svg", std::process::id()));
    let o = run_awk("ok", &["--json", "--plot", svg.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let drawn = std::fs::read_to_string(&svg).expect("--plot writes the SVG");
    assert!(
        drawn.starts_with("<svg"),
        "{}",
        &drawn[..drawn.len().min(80)]
    );
    let _ = std::fs::remove_file(&svg);
    let v = json(&o);
    assert_eq!(v["passed"], true);
    assert_eq!(v["params"]["domain"], "hemisphere");
    for k in [
        "warp",
        "params",
        "samples",
        "seed",
        "statistic",
        "dof",
        "p_value",
        "alpha",
    ] {
        assert!(v.get(k).is_some(), "{k}");
    }
    assert!(v.get("failure").is_some());
    // pdf 1.2/(2π): the expected counts sum to 1.2 N, an outright failure.
    let o = run_awk("wrongpdf", &["--json"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert_eq!(json(&o)["passed"], false);
}

#[test]
fn nan_pdf_is_a_test_failure() {
    let o = run_awk("nan", &["--json"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let v = json(&o);
    assert_eq!(v["passed"], false);
    assert!(v["failure"].as_str().unwrap().contains("pdf NaN"), "{v}");
}

#[test]
fn misbehaving_children_are_bad_input() {
    assert_bad_input(&run_awk("fields", &[]), "has 2 fields, expected 4");
    assert_bad_input(&run_awk("word", &[]), "'x', not a number");
    assert_bad_input(&run_awk("extra", &[]), "more lines than asked for");
    assert_bad_input(&run_awk("exit", &[]), "exited");
    let o = mclab(&[
        "warp-test",
        "--external",
        "echo 'cannot open the scene' >&2; exit 1",
        "--domain",
        "sphere",
    ]);
    assert_bad_input(&o, "child's last stderr line: cannot open the scene");
    let o = mclab(&[
        "warp-test",
        "--external",
        "/nonexistent/sampler",
        "--domain",
        "disk",
    ]);
    assert_bad_input(&o, "exited");
}

/// A child that never answers: `--timeout 1` ends the run within a few seconds, and the
/// child's own children (the `sleep`) are killed with it.
#[test]
fn a_silent_child_times_out_and_is_killed() {
    let marker = format!("sleep 31{}", std::process::id() % 1000);
    let cmd = format!("{marker}; echo done");
    let start = Instant::now();
    let o = mclab(&[
        "warp-test",
        "--external",
        &cmd,
        "--domain",
        "square",
        "--timeout",
        "1",
    ]);
    assert!(
        start.elapsed() < Duration::from_secs(20),
        "{:?}",
        start.elapsed()
    );
    assert_bad_input(&o, "did not answer within --timeout 1 s");
    std::thread::sleep(Duration::from_millis(200));
    let ps = Command::new("ps").args(["-eo", "args"]).output().unwrap();
    let ps = String::from_utf8_lossy(&ps.stdout);
    assert!(
        !ps.lines().any(|l| l.trim() == marker),
        "the child's sleep survived"
    );
}

#[test]
fn bad_external_arguments_are_one_line() {
    let o = mclab(&["warp-test", "--external", "true", "--domain", "torus"]);
    assert_bad_input(&o, "--domain");
    let o = mclab(&["warp-test", "--external", "true"]);
    assert_eq!(o.status.code(), Some(2));
    let o = mclab(&[
        "warp-test",
        "--external",
        "true",
        "--domain",
        "cone",
        "--param",
        "cos_theta_max=2",
    ]);
    assert_bad_input(&o, "cos_theta_max");
    let o = mclab(&[
        "warp-test",
        "--external",
        "true",
        "--domain",
        "disk",
        "--timeout",
        "0",
    ]);
    assert_bad_input(&o, "--timeout");
    let o = mclab(&[
        "warp-test",
        "--external",
        "true",
        "--domain",
        "disk",
        "--precision",
        "f16",
    ]);
    assert_bad_input(&o, "--precision");
    let o = mclab(&["warp-test", "--external", "true", "--domain", "discrete"]);
    assert_bad_input(&o, "n");
}

fn assert_child_passes(cmd: &str, samples: &str) {
    let o = mclab(&[
        "warp-test",
        "--external",
        cmd,
        "--domain",
        "hemisphere",
        "--samples",
        samples,
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(0), "{cmd}: {}", stderr(&o));
    assert_eq!(json(&o)["passed"], true, "{cmd}");
}

#[test]
fn plain_python_child_passes() {
    match python_with("import math") {
        Some(py) => {
            assert_child_passes(&format!("{py} examples/external/cosine_plain.py"), "50000")
        }
        None => eprintln!("SKIP plain_python_child_passes: no python3 on this machine"),
    }
}

#[test]
fn numpy_child_passes_at_a_million() {
    match python_with("import numpy") {
        Some(py) => assert_child_passes(
            &format!("{py} examples/external/cosine_numpy.py"),
            "1000000",
        ),
        None => eprintln!(
            "SKIP numpy_child_passes_at_a_million: no python3 with NumPy (apt-get install -y python3-numpy)"
        ),
    }
}

#[test]
fn c_child_passes() {
    let exe = std::env::temp_dir().join(format!("mclab-cosine-{}", std::process::id()));
    let built = Command::new("cc")
        .args(["-O2", "-o"])
        .arg(&exe)
        .arg("examples/external/cosine.c")
        .arg("-lm")
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output();
    match built {
        Ok(o) if o.status.success() => {
            assert_child_passes(exe.to_str().unwrap(), "200000");
            let _ = std::fs::remove_file(&exe);
        }
        _ => eprintln!("SKIP c_child_passes: no working cc on this machine"),
    }
}

/// `--precision f32`: a child rounding its directions to float32 is failed by the support
/// test in f64 (exit 1) and passes with `--precision f32`.
#[test]
fn float32_child_needs_precision_f32() {
    let Some(py) = python_with("import numpy") else {
        eprintln!("SKIP float32_child_needs_precision_f32: no python3 with NumPy");
        return;
    };
    let cmd = format!("{py} examples/external/cosine_numpy.py --float32");
    let args = |p: &'static str| {
        vec![
            "warp-test".to_string(),
            "--external".into(),
            cmd.clone(),
            "--domain".into(),
            "hemisphere".into(),
            "--samples".into(),
            "100000".into(),
            "--precision".into(),
            p.into(),
        ]
    };
    let run = |p| {
        let a = args(p);
        mclab(&a.iter().map(String::as_str).collect::<Vec<_>>())
    };
    assert_eq!(run("f64").status.code(), Some(1));
    let o = run("f32");
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}
