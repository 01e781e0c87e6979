//! `mclab run` and the experiment pipeline end to end: spec errors exit 2 with one line
//! naming the field, the shipped specs parse, and outputs are identical whatever the
//! thread count.

use mclab::ParamError;
use mclab::experiment::results::{Row, Value};
use mclab::experiment::runner::{Cell, Size};
use mclab::experiment::spec::Spec;
use mclab::experiment::{RunOptions, run_experiment};
use std::path::Path;

mod common;
use common::{mclab, temp};

const SPEC: &str = r#"
name = "tiny"
title = "Tiny"
question = "Does the pipeline run?"
seed = 0x5eed_0100
repetitions = 3
[[sweep]]
case = "power"
estimators = "uniform"
points = ["independent", "sobol"]
samples = [64, 256]
params = { a = 2.0 }
[[figure]]
name = "rmse"
x = "samples"
y = "rmse"
group = "points"
x_log = true
y_log = true
fit = true
"#;

#[test]
fn unknown_key_exits_2_with_one_line_naming_the_field() {
    let dir = temp("badkey");
    let p = dir.join("bad.toml");
    std::fs::write(&p, SPEC.replace("repetitions = 3", "repetitons = 3")).unwrap();
    let out = mclab(&[
        "run",
        p.to_str().unwrap(),
        "--out",
        dir.join("o").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains("repetitons (line"), "{err}");
    assert!(!dir.join("o").exists(), "no output on bad input");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_values_name_their_path() {
    let cases = [
        (
            "samples = [64, 256]",
            "samples = [64, 0]",
            "sweep[0].samples[1]: must be >= 1",
        ),
        (
            "points = [\"independent\", \"sobol\"]",
            "points = [\"halton\"]",
            "sweep[0].points[0]: must be one of: independent, stratified, sobol, stratified-run, sobol-run, got halton",
        ),
        (
            "params = { a = 2.0 }",
            "params = { a = { log_from = 1, log_to = 2, points = 0 } }",
            "sweep[0].params.a.points: must be in [1, 10000], got 0",
        ),
        (
            "fit = true",
            "fit = true\ntheory = \"magic\"",
            "figure[0].theory: must be one of",
        ),
        (
            "repetitions = 3",
            "repetitions = 0",
            "repetitions: must be >= 1, got 0",
        ),
    ];
    for (from, to, want) in cases {
        let e = Spec::from_toml_str(&SPEC.replace(from, to))
            .unwrap_err()
            .to_string();
        assert!(e.starts_with(want), "{to}: {e}");
        assert!(!e.contains('\n'));
    }
}

#[test]
fn shipped_specs_parse_and_have_exact_curves_where_promised() {
    for (name, text) in mclab::report::SHIPPED {
        let s = Spec::from_toml_str(text).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(s.name, name);
        assert!(s.cell_count() <= 2000, "{name}: {} cells", s.cell_count());
    }
    // The exact relative variance of hemisphere sampling exists in every estimate cell of
    // variance-vs-light-size: the coaxial disk and sphere sweeps and the disk sinking
    // through the horizon.
    let (_, text) = mclab::report::SHIPPED[1];
    let s = Spec::from_toml_str(text).unwrap();
    for cell in mclab::experiment::runner::cells(&s, Size::Default) {
        if cell.kind != mclab::experiment::spec::CellKind::Estimate {
            continue;
        }
        for e in ["uniform-hemisphere", "cosine-hemisphere"] {
            let v = mclab::experiment::theory::rel_variance(&cell.case, &cell.params, e);
            assert!(v.is_some_and(|v| v.is_finite() && v >= 0.0), "{cell}: {e}");
        }
    }
}

/// A toy cell evaluation: the mean of `samples` points of the cell's stream.
fn toy(cell: &Cell, _: &Path) -> Result<Vec<Row>, ParamError> {
    let mut rng = mclab::points::stream::batch_rng(cell.seed, 0);
    let mut pts = Vec::new();
    cell.points
        .fill(&mut rng, cell.samples as usize, 1, &mut pts);
    let mean = pts.iter().sum::<f64>() / pts.len() as f64;
    let mut r = Row::default();
    r.set("exact", Value::Num(0.5));
    r.set("mean", Value::Num(mean));
    Ok(vec![r])
}

#[test]
fn outputs_are_identical_with_one_and_two_threads() {
    let spec = Spec::from_toml_str(SPEC).unwrap();
    let dir = temp("threads");
    let run = |threads: usize, out: &Path| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                let opts = RunOptions {
                    size: Size::Default,
                    progress: false,
                };
                run_experiment(&spec, &toy, out, &opts).unwrap()
            })
    };
    let (a, b) = (dir.join("a"), dir.join("b"));
    let ra = run(1, &a);
    run(2, &b);
    for f in ["results.csv", "rmse.svg"] {
        assert_eq!(
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
            "{f} differs"
        );
    }
    assert_eq!(ra.table.rows.len(), 12);
    let csv = std::fs::read_to_string(a.join("results.csv")).unwrap();
    assert!(csv.starts_with("cell,sweep,case,a,estimator,points,samples,repetition,seed,"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn run_without_the_estimator_layer_says_so_or_runs() {
    let dir = temp("cli");
    let p = dir.join("tiny.toml");
    std::fs::write(&p, SPEC).unwrap();
    let out_dir = dir.join("out");
    let has_estimate = mclab(&["estimate", "--help"]).status.success();
    let out = mclab(&[
        "run",
        p.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
        "--json",
    ]);
    if has_estimate {
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(v["cells"], 12);
        assert!(out_dir.join("results.csv").exists() && out_dir.join("rmse.svg").exists());
    } else {
        assert_eq!(out.status.code(), Some(2));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("needs `mclab estimate`"), "{err}");
        assert!(!out_dir.exists());
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
