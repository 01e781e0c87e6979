//! The quick report, end to end: generated into a temporary folder, every file the page
//! refers to exists, and headless Chromium loads every image.
//!
//! Two reports are built: the real one (`mclab report --quick`, through whatever
//! subcommands this build has) and one through a toy evaluator (a small honest Monte Carlo
//! estimate of `∫₀¹ (π/2) sin(πx) dx = 1`, and tiny synthetic renders) so that figures and
//! images exist even before the estimator and tracer land. The toy numbers never reach a
//! shipped report: it exists only here.
//!
//! Chromium: the test looks for `chromium` / `chromium-browser` on PATH and, without one,
//! skips its browser checks with a loud message (CI installs it, see `.ci/run`).

use mclab::ParamError;
use mclab::experiment::evaluate::Evaluate;
use mclab::experiment::results::{Row, Value};
use mclab::experiment::runner::{Cell, Size};
use mclab::experiment::spec::CellKind;
use mclab::report::page::referenced_files;
use mclab::report::{ReportOptions, Status, build_report_with};
use std::path::{Path, PathBuf};
use std::process::Command;

mod common;
use common::temp;

/// A toy evaluator: estimate cells run a real Monte Carlo estimate of a fixed toy
/// integral with the cell's point set, seed and sample count; render cells write tiny
/// synthetic images in the render contract's file layout.
struct Toy;

impl Evaluate for Toy {
    fn available(&self, _: CellKind) -> bool {
        true
    }

    fn evaluate(&self, cell: &Cell, dir: &Path) -> Result<Vec<Row>, ParamError> {
        match cell.kind {
            CellKind::Estimate => {
                let names: Vec<String> = if cell.estimator == "all" {
                    vec!["toy-uniform".into(), "toy-ideal".into()]
                } else {
                    vec![cell.estimator.clone()]
                };
                Ok(names.iter().map(|n| toy_estimate(cell, n)).collect())
            }
            CellKind::Render => Ok(vec![toy_render(cell, dir)]),
        }
    }
}

fn toy_estimate(cell: &Cell, name: &str) -> Row {
    let n = cell.samples as usize;
    let mut rng = mclab::points::stream::batch_rng(cell.seed, 0);
    let mut pts = Vec::new();
    cell.points
        .fill(&mut rng, n.min(mclab::points::SOBOL_MAX_BATCH), 1, &mut pts);
    let ideal = name.ends_with("ideal");
    let ys: Vec<f64> = pts
        .iter()
        .map(|&u| {
            if ideal {
                1.0
            } else {
                std::f64::consts::FRAC_PI_2 * (std::f64::consts::PI * u).sin()
            }
        })
        .collect();
    let m = ys.len() as f64;
    let mean = ys.iter().sum::<f64>() / m;
    let var = ys.iter().map(|y| (y - mean) * (y - mean)).sum::<f64>() / (m - 1.0).max(1.0);
    let se = (var / m).sqrt();
    let mut r = Row::default();
    for (k, v) in [
        ("exact", 1.0),
        ("mean", mean),
        ("std_error", se),
        ("rel_error", mean - 1.0),
        ("variance", var),
        ("variance_ci_lo", var * 0.9),
        ("variance_ci_hi", var * 1.1),
        ("seconds", 1e-6 * m),
        ("ns_per_sample", 1.0),
    ] {
        r.set(k, Value::Num(v));
    }
    r.set("estimator", Value::Text(name.into()));
    r.set("verdict", Value::Text("consistent".into()));
    r
}

fn toy_render(cell: &Cell, dir: &Path) -> Row {
    let renders = dir.join("renders");
    std::fs::create_dir_all(&renders).unwrap();
    let stem = format!("cell{:04}-{}", cell.index, cell.estimator);
    let (w, h) = (16u32, 16u32);
    let img = image::GrayImage::from_fn(w, h, |x, y| image::Luma([(x * 16 + y) as u8]));
    img.save(renders.join(format!("{stem}.png"))).unwrap();
    img.save(renders.join(format!("{stem}.variance.png")))
        .unwrap();
    let mut r = Row::default();
    r.set("image", Value::Text(format!("renders/{stem}.png")));
    r.set(
        "variance_image",
        Value::Text(format!("renders/{stem}.variance.png")),
    );
    r.set("seconds", Value::Num(0.01));
    r.set("mean_sample_variance", Value::Num(1.0 + cell.index as f64));
    for reg in &cell.regions {
        r.set(&format!("{}_rel_variance", reg.name), Value::Num(0.5));
    }
    r
}

fn chromium() -> Option<PathBuf> {
    ["chromium", "chromium-browser", "google-chrome"]
        .into_iter()
        .find_map(|c| {
            let out = Command::new("sh")
                .args(["-c", &format!("command -v {c}")])
                .output()
                .ok()?;
            let p = String::from_utf8_lossy(&out.stdout).trim().to_string();
            (out.status.success() && !p.is_empty()).then(|| PathBuf::from(p))
        })
}

fn chromium_args(profile: &Path) -> Vec<String> {
    [
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--virtual-time-budget=15000",
    ]
    .iter()
    .map(|s| s.to_string())
    .chain([format!("--user-data-dir={}", profile.display())])
    .collect()
}

/// Opens `index` in headless Chromium; returns (images, broken images) as counted by the
/// page's own script, and writes a screenshot to `shot`.
fn browser_check(browser: &Path, index: &Path, shot: &Path, work: &Path) -> (i64, i64) {
    let url = format!("file://{}", index.canonicalize().unwrap().display());
    let profile = work.join("chromium-profile-dom");
    let out = Command::new(browser)
        .args(chromium_args(&profile))
        .arg("--dump-dom")
        .arg(&url)
        .output()
        .expect("chromium runs");
    let dom = String::from_utf8_lossy(&out.stdout);
    let attr = |name: &str| -> i64 {
        let key = format!("{name}=\"");
        let i = dom
            .find("id=\"image-check\"")
            .unwrap_or_else(|| panic!("no #image-check in the dumped DOM: {dom:.300}"));
        let rest = &dom[i..];
        let j = rest.find(&key).expect("attribute present") + key.len();
        rest[j..j + rest[j..].find('"').unwrap()].parse().unwrap()
    };
    let (total, broken) = (attr("data-total"), attr("data-broken"));
    let profile = work.join("chromium-profile-shot");
    let status = Command::new(browser)
        .args(chromium_args(&profile))
        .arg(format!("--screenshot={}", shot.display()))
        .arg("--window-size=1200,4000")
        .arg(&url)
        .output()
        .expect("chromium runs");
    assert!(
        shot.exists(),
        "screenshot not written: {}",
        String::from_utf8_lossy(&status.stderr)
    );
    (total, broken)
}

fn check_references(out: &Path) -> usize {
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    let refs = referenced_files(&html);
    for r in &refs {
        assert!(out.join(r).exists(), "index.html refers to missing {r}");
    }
    html.matches("<img ").count()
}

/// Reads a CSV with a header into maps from column to text.
fn read_csv(path: &Path) -> Vec<std::collections::HashMap<String, String>> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    lines
        .map(|l| {
            // The report's CSVs quote fields holding commas; split outside quotes.
            let mut fields = Vec::new();
            let (mut cur, mut quoted) = (String::new(), false);
            for c in l.chars() {
                match c {
                    '"' => quoted = !quoted,
                    ',' if !quoted => fields.push(std::mem::take(&mut cur)),
                    _ => cur.push(c),
                }
            }
            fields.push(cur);
            header.iter().cloned().zip(fields).collect()
        })
        .collect()
}

/// The equal-time renders exist, are on the page, and got the spp of their plan.
fn equal_time_renders_follow_their_plan(out: &Path, html: &str) {
    let dir = out.join("shadow-images-equal-time");
    let plan = read_csv(&dir.join("plan.csv"));
    let results = read_csv(&dir.join("results.csv"));
    assert!(plan.len() >= 5, "one plan row per integrator: {plan:?}");
    assert_eq!(plan.len(), results.len());
    let target: f64 = plan[0]["target_seconds"].parse().unwrap();
    assert!(target > 0.0);
    for (p, r) in plan.iter().zip(&results) {
        assert_eq!(p["integrator"], r["estimator"]);
        assert_eq!(p["spp"], r["samples"], "{p:?}");
        let per: f64 = p["seconds_per_spp"].parse().unwrap();
        let spp: f64 = p["spp"].parse().unwrap();
        assert_eq!(spp, (target / per).round().max(1.0), "{p:?}");
        let img = &r["image"];
        assert!(dir.join(img).exists(), "{img}");
        assert!(
            html.contains(&format!("shadow-images-equal-time/{img}")),
            "the page shows {img}"
        );
    }
    assert!(html.contains("At equal time") && html.contains("plan.csv"));
}

/// Every shadow-scene render of the light-size experiment has geometric regions; the
/// zoomed view has penumbra pixels at every radius, the whole view has lit pixels.
fn regions_come_from_the_geometry(out: &Path) {
    let rows = read_csv(&out.join("variance-vs-light-size/results.csv"));
    let renders: Vec<_> = rows.iter().filter(|r| !r["image"].is_empty()).collect();
    assert!(!renders.is_empty());
    for r in renders {
        let count = |c: &str| -> f64 { r[&format!("{c}_pixels")].parse().unwrap() };
        let zoomed = !r["camera.fov_deg"].is_empty();
        if zoomed {
            assert!(
                count("penumbra") > 0.0,
                "zoomed view without penumbra: {r:?}"
            );
        } else {
            assert!(count("lit") > 0.0 && count("umbra") > 0.0, "{r:?}");
        }
        let total = count("lit") + count("penumbra") + count("umbra");
        let pixels = |c: &str| -> f64 { r[c].parse().unwrap() };
        assert!(total <= pixels("width") * pixels("height"), "{r:?}");
    }
}

/// The manifest names the code commit and the working tree's state, on the page and in
/// manifest.json.
fn manifest_names_the_code_and_the_tree(out: &Path, html: &str) {
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap();
    let commit = m["code_commit"].as_str().unwrap();
    assert!(commit.len() == 40 || commit == "unknown", "{commit}");
    assert!(html.contains(commit));
    let tree = m["working_tree"].as_str().unwrap();
    assert!(
        tree == "clean" || tree.starts_with("dirty") || tree.starts_with("unknown"),
        "{tree}"
    );
    assert!(html.contains("code commit (git HEAD when the report ran)"));
    assert!(html.contains("cargo run --release -- report --quick"));
    let names: Vec<&str> = m["experiments"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["name"].as_str().unwrap())
        .collect();
    assert!(names.contains(&"shadow-images-equal-time"), "{names:?}");
}

#[test]
fn quick_report_of_this_build_is_complete_and_loads() {
    let work = temp("real");
    let out = work.join("reports");
    let status = Command::new(env!("CARGO_BIN_EXE_mclab"))
        .args(["report", "--quick", "--json", "--out"])
        .arg(&out)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );
    // No shipped experiment may fail (one that cannot run yet is "not yet measured").
    let summary: serde_json::Value = serde_json::from_slice(&status.stdout).unwrap();
    for e in summary["experiments"].as_array().unwrap() {
        assert_ne!(
            e["status"],
            "failed",
            "{e}: {}",
            String::from_utf8_lossy(&status.stderr)
        );
    }
    let images = check_references(&out);
    // Only the report folder is left beside it: no temporary folders.
    let names: Vec<String> = std::fs::read_dir(&work)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    assert_eq!(
        names,
        vec!["reports".to_string()],
        "only the report folder remains"
    );
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    for heading in [
        "1. The Path tracing lecture",
        "7. Sampler health",
        "10. Manifest",
    ] {
        assert!(html.contains(heading), "missing section {heading}");
    }
    equal_time_renders_follow_their_plan(&out, &html);
    regions_come_from_the_geometry(&out);
    manifest_names_the_code_and_the_tree(&out, &html);
    match chromium() {
        Some(b) => {
            let (total, broken) =
                browser_check(&b, &out.join("index.html"), &work.join("real.png"), &work);
            assert_eq!(total as usize, images);
            assert_eq!(broken, 0, "{broken} of {total} images failed to load");
        }
        None => eprintln!("!!!!! chromium not found: SKIPPING the browser checks !!!!!"),
    }
    std::fs::remove_dir_all(&work).unwrap();
}

#[test]
fn quick_report_with_figures_and_images_loads_in_chromium() {
    let work = temp("toy");
    let out = work.join("reports");
    let opts = ReportOptions {
        out: out.clone(),
        size: Size::Quick,
        progress: false,
    };
    let summary = build_report_with(&opts, &Toy).unwrap();
    for r in &summary.runs.runs {
        assert!(
            matches!(r.status, Status::Done { .. }),
            "{}: {:?}",
            r.name,
            r.status
        );
    }
    let images = check_references(&out);
    assert!(images >= 20, "only {images} images");
    let shot = std::env::var_os("MCLAB_REPORT_SCREENSHOT")
        .map(PathBuf::from)
        .unwrap_or_else(|| work.join("toy.png"));
    match chromium() {
        Some(b) => {
            let (total, broken) = browser_check(&b, &out.join("index.html"), &shot, &work);
            assert_eq!(total as usize, images);
            assert_eq!(broken, 0, "{broken} of {total} images failed to load");
        }
        None => eprintln!("!!!!! chromium not found: SKIPPING the browser checks !!!!!"),
    }
    std::fs::remove_dir_all(&work).unwrap();
}

/// An evaluator that fails in the middle of the run.
struct Crashing;

impl Evaluate for Crashing {
    fn available(&self, _: CellKind) -> bool {
        true
    }
    fn evaluate(&self, cell: &Cell, _: &Path) -> Result<Vec<Row>, ParamError> {
        if cell.index == 3 {
            panic!("simulated crash in cell 3");
        }
        Ok(vec![Row::default()])
    }
}

#[test]
fn a_crash_leaves_the_previous_report_whole() {
    let work = temp("crash");
    let out = work.join("reports");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("index.html"), "previous complete report").unwrap();
    let opts = ReportOptions {
        out: out.clone(),
        size: Size::Quick,
        progress: false,
    };
    let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        build_report_with(&opts, &Crashing)
    }));
    assert!(r.is_err(), "the crash propagates");
    assert_eq!(
        std::fs::read_to_string(out.join("index.html")).unwrap(),
        "previous complete report"
    );
    let names: Vec<String> = std::fs::read_dir(&work)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    assert_eq!(names, vec!["reports".to_string()]);
    std::fs::remove_dir_all(&work).unwrap();
}

/// The toy evaluator without `estimate`: renders only.
struct RendersOnly;

impl Evaluate for RendersOnly {
    fn available(&self, kind: CellKind) -> bool {
        kind == CellKind::Render
    }
    fn evaluate(&self, cell: &Cell, dir: &Path) -> Result<Vec<Row>, ParamError> {
        Toy.evaluate(cell, dir)
    }
}

#[test]
fn sections_without_inputs_say_not_yet_measured_and_show_no_numbers() {
    let work = temp("missing");
    let out = work.join("reports");
    let opts = ReportOptions {
        out: out.clone(),
        size: Size::Quick,
        progress: false,
    };
    let summary = build_report_with(&opts, &RendersOnly).unwrap();
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    for id in ["importance-1d", "speed", "convergence", "extremes"] {
        let start = html.find(&format!("<section id=\"{id}\">")).unwrap();
        let end = start + html[start..].find("</section>").unwrap();
        // The extremes section's table of every warp at the edges of its input is measured
        // in process, not by an experiment: only the part before it must be empty.
        let body = &html[start..end];
        let body = body
            .find("<h3>Every warp at the edges")
            .map_or(body, |k| &body[..k]);
        assert!(body.contains("Not yet measured"), "{id}: {body}");
        assert!(
            !body.contains("<table>") && !body.contains("<img"),
            "{id}: {body}"
        );
    }
    // Estimate-only experiments did not run; render-only ones did.
    let status = |name: &str| {
        summary
            .runs
            .runs
            .iter()
            .find(|r| r.name == name)
            .map(|r| matches!(r.status, Status::NotMeasured(_)))
            .unwrap()
    };
    assert!(status("convergence") && !status("shadow-images"));
    check_references(&out);
    std::fs::remove_dir_all(&work).unwrap();
}
