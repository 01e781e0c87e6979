//! The command line end to end (the `mclab` binary): `list --json` names every contract warp,
//! `sample` writes the contract's CSV columns and row count, `warp-test --json` has the
//! contract's keys, `warp-test --all` passes with each warp on its own stream, `--plot`
//! writes an SVG with labelled axes and the drawn binning's p-value, and bad input exits 2
//! with exactly one line on stderr naming the problem — never a panic.

use serde_json::Value;

mod common;
use common::{mclab, stderr, stdout};

/// The warp names of the contract (ARCHITECTURE.md, "Names").
const CONTRACT_WARPS: &[&str] = &[
    "uniform-disk-polar",
    "uniform-disk-concentric",
    "uniform-sphere",
    "uniform-hemisphere",
    "cosine-hemisphere",
    "cosine-hemisphere-inversion",
    "cosine-power-lobe",
    "uniform-cone",
    "uniform-triangle",
    "uniform-rectangle",
    "sphere-solid-angle",
    "spherical-triangle",
    "spherical-rectangle",
    "linear",
    "tent",
    "exponential",
    "tabulated-1d",
    "tabulated-2d",
    "alias",
];

#[test]
fn list_json_names_every_contract_warp() {
    let o = mclab(&["list", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_str(&stdout(&o)).expect("list --json is one JSON value");
    let warps = v["warps"].as_array().expect("a warps array");
    let names: Vec<&str> = warps.iter().filter_map(|w| w["name"].as_str()).collect();
    for name in CONTRACT_WARPS {
        assert!(names.contains(name), "{name} missing from list --json");
    }
    for w in warps {
        assert!(w["params"].is_array(), "{w}");
        for p in w["params"].as_array().unwrap() {
            assert!(p["name"].is_string() && p["allowed"].is_string(), "{p}");
        }
    }
}

/// `sample` prints the contract's header and `n` rows of that many finite numbers, pdf > 0,
/// `u` in `[0, 1)`; directions have unit length.
#[test]
fn sample_csv_has_the_contract_columns() {
    let cases: &[(&str, &[&str], &str)] = &[
        ("uniform-sphere", &[], "u0,u1,x,y,z,pdf"),
        (
            "uniform-triangle",
            &["--param", "vertices=0,0,1;2,0,0;0,3,0"],
            "u0,u1,x,y,z,pdf",
        ),
        ("uniform-disk-concentric", &[], "u0,u1,x,y,pdf"),
        ("tabulated-2d", &[], "u0,u1,x,y,pdf"),
        ("exponential", &["--param", "rate=2"], "u0,x,pdf"),
        ("alias", &[], "u0,x,pdf"),
    ];
    const N: usize = 777;
    for (warp, extra, header) in cases {
        let mut args = vec!["sample", warp, "-n", "777", "--seed", "12345"];
        args.extend_from_slice(extra);
        let o = mclab(&args);
        assert!(o.status.success(), "{warp}: {}", stderr(&o));
        let text = stdout(&o);
        let mut lines = text.lines();
        assert_eq!(lines.next(), Some(*header), "{warp}");
        let rows: Vec<&str> = lines.collect();
        assert_eq!(rows.len(), N, "{warp}");
        let cols = header.split(',').count();
        for row in &rows {
            let v: Vec<f64> = row
                .split(',')
                .map(|s| s.parse::<f64>().expect("a number"))
                .collect();
            assert_eq!(v.len(), cols, "{warp}: {row}");
            assert!(v.iter().all(|x| x.is_finite()), "{warp}: {row}");
            assert!(v[cols - 1] > 0.0, "{warp}: pdf in {row}");
            let dims = if cols == 3 { 1 } else { 2 };
            assert!(v[..dims].iter().all(|u| (0.0..1.0).contains(u)), "{row}");
            if *warp == "uniform-sphere" {
                let len = (v[2] * v[2] + v[3] * v[3] + v[4] * v[4]).sqrt();
                assert!((len - 1.0).abs() < 1e-12, "{row}");
            }
            if *warp == "alias" {
                assert_eq!(v[1].fract(), 0.0, "an index: {row}");
            }
        }
    }
}

/// The same seed gives the same CSV; `--out` writes it to a file.
#[test]
fn sample_is_deterministic_and_writes_out() {
    let a = mclab(&["sample", "uniform-cone", "-n", "100", "--seed", "7"]);
    let b = mclab(&["sample", "uniform-cone", "-n", "100", "--seed", "7"]);
    assert!(a.status.success() && a.stdout == b.stdout);
    let dir = std::env::temp_dir().join(format!("mclab-warp-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("cone.csv");
    let o = mclab(&[
        "sample",
        "uniform-cone",
        "-n",
        "100",
        "--seed",
        "7",
        "--out",
        path.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(std::fs::read(&path).unwrap(), a.stdout);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn warp_test_json_has_the_contract_keys() {
    let o = mclab(&[
        "warp-test",
        "uniform-cone",
        "--param",
        "cos_theta_max=0.5",
        "--samples",
        "100000",
        "--seed",
        "3",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_str(&stdout(&o)).expect("one JSON object");
    for key in [
        "warp",
        "params",
        "samples",
        "seed",
        "statistic",
        "dof",
        "p_value",
        "alpha",
        "passed",
    ] {
        assert!(v.get(key).is_some(), "key {key} missing in {v}");
    }
    assert_eq!(v["warp"], "uniform-cone");
    assert_eq!(v["params"]["cos_theta_max"], "0.5");
    assert_eq!(v["samples"], 100_000);
    assert_eq!(v["seed"], 3);
    assert_eq!(v["passed"], true);
    let alpha = v["alpha"].as_f64().unwrap();
    assert!(alpha > 0.0 && alpha < 0.01);
}

/// Every warp at its defaults, 10⁶ samples each (the command's defaults), passes: exit 0.
#[test]
fn warp_test_all_exits_zero() {
    let o = mclab(&["warp-test", "--all", "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stdout(&o));
    let v: Value = serde_json::from_str(&stdout(&o)).expect("a JSON array");
    let names: Vec<&str> = v
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|r| r["warp"].as_str())
        .collect();
    for name in CONTRACT_WARPS {
        assert!(names.contains(name), "{name} not tested by --all");
    }
}

/// Under `--all` each warp draws its own stream: no two warps share a p-value (with one
/// stream, the six warps that consume `u` alike and are charted alike — uniform sphere,
/// sphere by area, hemisphere, cone, rectangle, sphere-solid-angle — got the same
/// statistic: the shared-stream run below is the mutant this check must reject, and does at
/// 20000 samples), and a warp's result under `--all` is the single-warp run at its
/// `stream_seed`.
#[test]
fn warp_test_all_gives_each_warp_its_own_stream() {
    let n = "20000";
    let rows = |o: &std::process::Output| -> Vec<(String, u64, f64, f64)> {
        let v: Value = serde_json::from_str(&stdout(o)).expect("a JSON array");
        v.as_array()
            .unwrap()
            .iter()
            .map(|r| {
                (
                    r["warp"].as_str().unwrap().to_string(),
                    r["stream_seed"].as_u64().expect("stream_seed"),
                    r["p_value"].as_f64().unwrap(),
                    r["statistic"].as_f64().unwrap(),
                )
            })
            .collect()
    };
    let o = mclab(&[
        "warp-test",
        "--all",
        "--samples",
        n,
        "--seed",
        "5",
        "--json",
    ]);
    assert!(o.status.code().is_some_and(|c| c <= 1), "{}", stderr(&o));
    let all = rows(&o);
    let shared = |r: &[(String, u64, f64, f64)]| -> Vec<(String, String)> {
        let mut out = Vec::new();
        for (i, a) in r.iter().enumerate() {
            for b in &r[i + 1..] {
                if a.2 == b.2 {
                    out.push((a.0.clone(), b.0.clone()));
                }
            }
        }
        out
    };
    assert!(
        shared(&all).is_empty(),
        "identical p-values: {:?}",
        shared(&all)
    );
    let mut seeds: Vec<u64> = all.iter().map(|r| r.1).collect();
    seeds.sort_unstable();
    seeds.dedup();
    assert_eq!(seeds.len(), all.len(), "stream seeds not distinct");
    // The mutant: every warp on the run's own seed, as one stream for the suite.
    let one_stream: Vec<(String, u64, f64, f64)> = all
        .iter()
        .map(|(w, ..)| {
            let o = mclab(&["warp-test", w, "--samples", n, "--seed", "5", "--json"]);
            let v: Value = serde_json::from_str(&stdout(&o)).expect("one JSON object");
            assert_eq!(
                v["stream_seed"], 5,
                "a single warp draws from --seed itself"
            );
            (
                w.clone(),
                5,
                v["p_value"].as_f64().unwrap(),
                v["statistic"].as_f64().unwrap(),
            )
        })
        .collect();
    assert!(
        !shared(&one_stream).is_empty(),
        "one stream for every warp should give identical p-values"
    );
    for (w, stream, p, stat) in all.iter().step_by(4) {
        let o = mclab(&[
            "warp-test",
            w,
            "--samples",
            n,
            "--seed",
            &stream.to_string(),
            "--json",
        ]);
        let v: Value = serde_json::from_str(&stdout(&o)).expect("one JSON object");
        assert_eq!(v["p_value"].as_f64(), Some(*p), "{w}");
        assert_eq!(v["statistic"].as_f64(), Some(*stat), "{w}");
    }
}

#[test]
fn warp_test_plot_writes_an_svg() {
    let dir = std::env::temp_dir().join(format!("mclab-warp-plot-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("lobe.svg");
    let o = mclab(&[
        "warp-test",
        "cosine-power-lobe",
        "--samples",
        "50000",
        "--plot",
        path.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let svg = std::fs::read_to_string(&path).expect("the SVG was written");
    assert!(svg.contains("<svg") && svg.trim_end().ends_with("</svg>"));
    std::fs::remove_dir_all(&dir).ok();
}

/// The figure names the chart's coordinates on its axes, gives the p-value of the binning
/// drawn (the grid) and names the binning that decides when it is another one; it shows the
/// warped cloud and grid. The old title — the deciding p-value alone, as if the grid's — is
/// what the second assertion rejects whenever the grid does not decide.
#[test]
fn warp_test_plot_labels_its_axes_and_the_binning_drawn() {
    let dir = std::env::temp_dir().join(format!("mclab-warp-labels-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (warp, axes) in [
        ("cosine-hemisphere", ["φ (rad)", "1 − cos θ"]),
        ("uniform-disk-concentric", ["x (local)", "y (local)"]),
    ] {
        let path = dir.join(format!("{warp}.svg"));
        let o = mclab(&[
            "warp-test",
            warp,
            "--samples",
            "50000",
            "--json",
            "--plot",
            path.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let v: Value = serde_json::from_str(&stdout(&o)).expect("one JSON object");
        let svg = std::fs::read_to_string(&path).expect("the SVG was written");
        for a in axes {
            assert!(svg.contains(a), "{warp}: axis name {a} missing");
        }
        let binnings = v["binnings"].as_array().unwrap();
        let grid = binnings.iter().find(|b| b["binning"] == "grid").unwrap();
        let drawn = format!(
            "drawn: the grid binning, p = {:.4}",
            grid["p_value"].as_f64().unwrap()
        );
        assert!(svg.contains(&drawn), "{warp}: {drawn} missing");
        let p = v["p_value"].as_f64().unwrap();
        let decider = binnings
            .iter()
            .find(|b| b["p_value"].as_f64() == Some(p))
            .unwrap();
        if decider["binning"] != "grid" {
            let d = format!(
                "decided by {}, p = {p:.4}",
                decider["binning"].as_str().unwrap()
            );
            assert!(svg.contains(&d), "{warp}: {d} missing");
        }
        assert!(
            svg.contains("warped grid") && svg.contains("samples"),
            "{warp}"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// Bad input: exit 2, exactly one line on stderr, naming the offending argument (each
/// `needle` must appear in it), nothing on stdout, and no panic.
#[test]
fn bad_input_exits_2_with_one_line() {
    let cases: &[(&[&str], &[&str])] = &[
        (&["warp-test", "no-such-warp"], &["no-such-warp", "one of"]),
        (
            &["sample", "no-such-warp", "-n", "10", "--seed", "1"],
            &["no-such-warp"],
        ),
        (
            &["warp-test", "uniform-cone", "--param", "cos_theta_max=2"],
            &["cos_theta_max"],
        ),
        (
            &["warp-test", "cosine-power-lobe", "--param", "exponent=1e5"],
            &["exponent"],
        ),
        (
            &["warp-test", "uniform-disk-polar", "--param", "radius=abc"],
            &["radius", "abc"],
        ),
        (
            &["warp-test", "uniform-disk-polar", "--param", "radius=nan"],
            &["radius"],
        ),
        (
            &["warp-test", "uniform-disk-polar", "--param", "radius=-1"],
            &["radius"],
        ),
        (
            &["warp-test", "uniform-sphere", "--param", "bogus=1"],
            &["bogus"],
        ),
        (&["warp-test", "linear", "--param", "a"], &["--param"]),
        (
            &["sample", "uniform-sphere", "-n", "0", "--seed", "1"],
            &["-n"],
        ),
        (&["sample", "uniform-sphere", "--seed", "1"], &["-n"]),
        (
            &["sample", "uniform-sphere", "-n", "ten", "--seed", "1"],
            &["ten"],
        ),
        (
            &["warp-test", "uniform-sphere", "--samples", "0"],
            &["--samples"],
        ),
        (
            &[
                "sample",
                "tabulated-1d",
                "--param",
                "values=1,-2,3",
                "-n",
                "5",
                "--seed",
                "1",
            ],
            &["values"],
        ),
        (
            &[
                "sample",
                "uniform-triangle",
                "--param",
                "vertices=0,0,0;1,0,0",
                "-n",
                "5",
                "--seed",
                "1",
            ],
            &["vertices"],
        ),
        (&["warp-test"], &["WARP"]),
    ];
    for (args, needles) in cases {
        let o = mclab(args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{args:?}: {err:?}");
        for needle in *needles {
            assert!(err.contains(needle), "{args:?}: {err:?} lacks {needle}");
        }
        assert!(o.stdout.is_empty(), "{args:?}: stdout {}", stdout(&o));
    }
}
