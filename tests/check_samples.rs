//! `mclab check-samples`: correct dumps pass; each mutant is caught at the stated sample
//! count; malformed dumps are exit 2 with one line.
//!
//! α = 0.01 (the check's level, fixed before the runs); dumps drawn from the named seeds.
//! The hemisphere's sampler here has pdf `(1 + cos θ)/(3π)`, bounded below: the check needs
//! `∫_A 1/pdf < ∞` in every cell (docs/testing-your-code.md; the cosine pdf, zero at the
//! horizon, breaks it).
//! Mutants and the N they are caught at (all here at N = 10⁵ unless stated):
//! - the same pdf claimed for samples uniform in `cos θ`: caught;
//! - the correct sampler with its pdf scaled by 1.1 (the mean of 1/pdf is 2π/1.1): caught;
//! - uniform samples on the disk with pdf 1.1/π (constant: the singular case): caught outright
//!   at N = 200;
//! - uniform samples on half the disk with the pdf of that half (2/π, consistent with its
//!   own samples: the chi-square of a pdf *function* built the same way passes): caught;
//! - a discrete pmf reported as (0.1, 0.2, 0.3, 0.4) for samples drawn from
//!   (0.1, 0.2, 0.35, 0.35): caught.

use mclab::points::stream::{batch_rng, uniform};
use std::f64::consts::PI;
use std::io::Write;
use std::process::{Command, Output, Stdio};

const SEED: u64 = 0xc5a1_7e57;

fn mclab_stdin(args: &[&str], input: &str) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_mclab"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("mclab runs");
    let mut stdin = child.stdin.take().unwrap();
    let input = input.to_string();
    let writer = std::thread::spawn(move || {
        let _ = stdin.write_all(input.as_bytes());
    });
    let out = child.wait_with_output().unwrap();
    writer.join().unwrap();
    out
}

/// `check-samples - --domain DOMAIN [extra] --json` on `csv`.
fn check(csv: &str, domain: &str, extra: &[&str]) -> (Option<i32>, serde_json::Value, String) {
    let mut args = vec!["check-samples", "-", "--domain", domain, "--json"];
    args.extend_from_slice(extra);
    let o = mclab_stdin(&args, csv);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    let v = serde_json::from_slice(&o.stdout).unwrap_or(serde_json::Value::Null);
    (o.status.code(), v, err)
}

/// A dump of `n` samples of `f(u0, u1) -> (coords, pdf)` under `header`.
fn dump(header: &str, n: usize, seed: u64, f: impl Fn(f64, f64) -> (Vec<f64>, f64)) -> String {
    let mut rng = batch_rng(seed, 0);
    let mut s = format!("{header}\n");
    for _ in 0..n {
        let (u0, u1) = (uniform(&mut rng), uniform(&mut rng));
        let (x, p) = f(u0, u1);
        for c in x {
            s += &format!("{c:?},");
        }
        s += &format!("{p:?}\n");
    }
    s
}

/// pdf `(1 + z)/(3π)` on the hemisphere: `z = √(1 + 3u₀) − 1` inverts its cdf
/// `(2z + z²)/3`; with `!right`, `z = u₀` (uniform in `z`) under the same claimed pdf.
fn cosine(right: bool, scale: f64) -> impl Fn(f64, f64) -> (Vec<f64>, f64) {
    move |u0, u1| {
        let z = if right {
            (1.0 + 3.0 * u0).sqrt() - 1.0
        } else {
            u0
        };
        let r = (1.0 - z * z).max(0.0).sqrt();
        let (s, c) = (2.0 * PI * u1).sin_cos();
        (vec![r * c, r * s, z], scale * (1.0 + z) / (3.0 * PI))
    }
}

fn disk(half: bool, pdf: f64) -> impl Fn(f64, f64) -> (Vec<f64>, f64) {
    move |u0, u1| {
        let r = u0.sqrt();
        let phi = if half { PI * u1 } else { 2.0 * PI * u1 };
        (vec![r * phi.cos(), r * phi.sin()], pdf)
    }
}

#[test]
fn correct_dumps_pass() {
    let (code, v, err) = check(
        &dump("x,y,z,pdf", 100_000, SEED, cosine(true, 1.0)),
        "hemisphere",
        &[],
    );
    assert_eq!(code, Some(0), "{v} {err}");
    for k in ["passed", "p_value", "failure"] {
        assert!(v.get(k).is_some(), "{k}");
    }
    // Exponential on the half-line [1, ∞) with rate 2.
    let exp = |u0: f64, _| {
        let x = 1.0 - (-u0).ln_1p() / 2.0;
        (vec![x], 2.0 * (-2.0 * (x - 1.0)).exp())
    };
    let (code, v, _) = check(
        &dump("x,pdf", 100_000, SEED, exp),
        "half-line",
        &["--param", "min=1", "--param", "scale=0.5"],
    );
    assert_eq!(code, Some(0), "{v}");
    // `mclab sample`'s CSV (u0,u1,x,y,z,pdf) reads as it is.
    let o = Command::new(env!("CARGO_BIN_EXE_mclab"))
        .args(["sample", "uniform-sphere", "-n", "50000", "--seed", "5"])
        .output()
        .unwrap();
    let (code, v, err) = check(&String::from_utf8(o.stdout).unwrap(), "sphere", &[]);
    assert_eq!(code, Some(0), "{v} {err}");
}

#[test]
fn mutants_are_caught() {
    let failed = |csv: String, domain: &str, extra: &[&str]| {
        let (code, v, err) = check(&csv, domain, extra);
        assert_eq!(code, Some(1), "{domain}: {v} {err}");
        assert_eq!(v["passed"], false);
        v
    };
    failed(
        dump("x,y,z,pdf", 100_000, SEED, cosine(false, 1.0)),
        "hemisphere",
        &[],
    );
    failed(
        dump("x,y,z,pdf", 100_000, SEED, cosine(true, 1.1)),
        "hemisphere",
        &[],
    );
    let v = failed(
        dump("x,y,pdf", 200, SEED, disk(false, 1.1 / PI)),
        "disk",
        &[],
    );
    assert!(v["failure"].as_str().unwrap().contains("constant"), "{v}");
    failed(
        dump("x,y,pdf", 100_000, SEED, disk(true, 2.0 / PI)),
        "disk",
        &[],
    );
    let pick = |u0: f64, _| {
        let k = [0.1, 0.3, 0.65].iter().filter(|&&c| u0 >= c).count();
        (vec![k as f64], [0.1, 0.2, 0.3, 0.4][k])
    };
    failed(
        dump("k,pdf", 100_000, SEED, pick),
        "discrete",
        &["--param", "n=4"],
    );
    // Outright failures: outside the domain, a NaN pdf.
    let mut csv = dump("x,y,pdf", 1000, SEED, disk(false, 1.0 / PI));
    csv += "0.9,0.9,0.3\n";
    let v = failed(csv, "disk", &[]);
    assert!(v["failure"].as_str().unwrap().contains("outside"), "{v}");
    let mut csv = dump("x,y,pdf", 1000, SEED, disk(false, 1.0 / PI));
    csv += "0.1,0.1,NaN\n";
    let v = failed(csv, "disk", &[]);
    assert!(v["failure"].as_str().unwrap().contains("pdf NaN"), "{v}");
}

/// A correct uniform-disk dump at the file's seed. `check-samples` rejects it (p = 2.7·10⁻⁴
/// at α = 0.01; the seven seeds after it give 0.02 to 0.81). Its calibration on the disk was
/// then measured on `mclab sample uniform-disk-polar -n 100000` dumps, seeds 9001–9300:
/// 3 of 300 rejected at α = 0.01 (3 expected), 11 of 200 below 0.05, 99 of 200 below 0.5 —
/// so this seed is a rare draw, not a miscalibrated statistic. The seed was fixed before the
/// run and is not moved; the test is kept, ignored, as the record of that draw
/// (`cargo test -- --ignored` runs it and fails).
#[test]
#[ignore = "a correct dump this seed rejects (p = 2.7e-4); calibration measured: 3 of 300 at α = 0.01"]
fn correct_uniform_disk_dump_passes() {
    let (code, v, _) = check(
        &dump("x,y,pdf", 100_000, SEED, disk(false, 1.0 / PI)),
        "disk",
        &[],
    );
    assert_eq!(code, Some(0), "{v}");
}

/// The null distribution: over 40 seeds of the correct hemisphere dump at N = 20 000, the number
/// of rejections at α = 0.01 stays within 0..=3 (binomial(40, 0.01): P(> 3) < 10⁻³).
#[test]
fn false_alarms_are_rare() {
    let rejections = (0..40)
        .filter(|s| {
            let (code, _, _) = check(
                &dump("x,y,z,pdf", 20_000, SEED + s, cosine(true, 1.0)),
                "hemisphere",
                &[],
            );
            code != Some(0)
        })
        .count();
    assert!(rejections <= 3, "{rejections} of 40");
}

#[test]
fn malformed_dumps_are_one_line() {
    let bad = |csv: &str, domain: &str, needle: &str| {
        let (code, _, err) = check(csv, domain, &[]);
        assert_eq!(code, Some(2), "{err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains(needle), "wanted '{needle}' in {err}");
    };
    let good = dump("x,y,pdf", 200, SEED, disk(false, 1.0 / PI));
    bad(&good, "sphere", "x,y,z,pdf");
    bad(&good.replace("x,y,pdf", "x,pdf,y,w"), "disk", "fields");
    bad(
        &good
            .replacen("\n0", "\nabc,0", 1)
            .replacen("abc,0", "abc", 1),
        "disk",
        "not a number",
    );
    bad(&format!("{good}1,2\n"), "disk", "fields");
    bad("", "disk", "empty");
    bad("x,y,pdf\n0,0,1\n", "disk", "at least 100");
    bad(&good, "torus", "--domain");
    let o = Command::new(env!("CARGO_BIN_EXE_mclab"))
        .args(["check-samples", "/nonexistent.csv", "--domain", "disk"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(String::from_utf8_lossy(&o.stderr).lines().count(), 1);
    let binary = "x,y,pdf\n\u{0}\u{ff}\n".to_string();
    bad(&binary, "disk", "line 2");
}
