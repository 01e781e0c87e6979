//! Crash-resume, proved (docs/distributed.md): a shard killed with SIGKILL while it writes —
//! before its temporary exists, once it exists, half-way and most of the way through its
//! part — leaves no part, only a temporary of a dead process, which the rerun sweeps; the
//! rerun computes the shard again and the merge is bit-identical to the unsharded run. A
//! part left empty or cut short at the shard's path (a copy or a filesystem interrupted
//! mid-write) is detected, not trusted because it exists, and computed again. A report
//! killed at any point leaves the previous complete report in place, byte for byte.
//!
//! Each test would catch: a part written in place (a killed shard leaves a part that looks
//! whole, or a half one that a rerun skips), a resume that trusts any file at the part's
//! path, a rerun that stumbles on a dead shard's temporary, an output folder swapped in a
//! way a kill can interrupt.

use std::collections::BTreeMap;
use std::os::unix::process::ExitStatusExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Stdio};
use std::time::{Duration, Instant};

mod common;
use common::{command, csv_fields, mclab, s, temp};

fn ok(args: &[&str]) -> std::process::Output {
    let out = mclab(args);
    assert!(
        out.status.success(),
        "mclab {}: {}",
        args.join(" "),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// The render the tests shard: one 8x8 tile, but 2048 sample batches per pixel, so that a
/// shard writes its part in many windows of units (a part of 683 units, about 5 MB).
const RENDER: [&str; 12] = [
    "render",
    "experiments/scenes/shadow.toml",
    "--integrator",
    "mis",
    "--spp",
    "32768",
    "--seed",
    "15",
    "--set",
    "camera.width=8",
    "--set",
    "camera.height=8",
];

/// Where a kill lands in a shard's run.
#[derive(Debug, Clone, Copy)]
enum Point {
    /// Right after the process is started (before or while it loads the scene).
    Start,
    /// Once its temporary part file exists.
    TempExists,
    /// Once its temporary holds this fraction of the complete part's bytes.
    Bytes(f64),
}

/// The temporary part files (`.NAME.partial-PID-HOST`) in `dir` and their sizes.
fn temporaries(dir: &Path, name: &str) -> Vec<(PathBuf, u64)> {
    let prefix = format!(".{name}.partial-");
    std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().starts_with(&prefix))
        .map(|e| (e.path(), e.metadata().map_or(0, |m| m.len())))
        .collect()
}

/// Waits until `ready()` or the child ends; true if `ready()` came first.
fn wait_for(child: &mut Child, ready: &dyn Fn() -> bool) -> bool {
    let start = Instant::now();
    while start.elapsed() < Duration::from_secs(120) {
        if ready() {
            return true;
        }
        if child.try_wait().unwrap().is_some() {
            return false;
        }
        std::thread::sleep(Duration::from_millis(1));
    }
    false
}

/// Starts `mclab args`, kills it with SIGKILL at `point` (the part being `name` in `dir`,
/// `full` bytes when complete) and reaps it. Asserts it died by the signal before it
/// finished, and that no part exists at `part`.
fn kill_at(args: &[&str], point: Point, dir: &Path, name: &str, full: u64) {
    let mut child = command()
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let reached = match point {
        Point::Start => true,
        Point::TempExists => wait_for(&mut child, &|| !temporaries(dir, name).is_empty()),
        Point::Bytes(f) => wait_for(&mut child, &|| {
            temporaries(dir, name)
                .iter()
                .any(|(_, n)| *n as f64 >= f * full as f64)
        }),
    };
    child.kill().unwrap();
    let status = child.wait().unwrap();
    assert!(reached, "{point:?}: the shard ended before the kill");
    assert_eq!(status.signal(), Some(9), "{point:?}: {status:?}");
    assert!(
        !dir.join(name).exists(),
        "{point:?}: a killed shard left a part at {name}"
    );
}

fn args(v: &[String]) -> Vec<&str> {
    v.iter().map(String::as_str).collect()
}

fn same_files(a: &Path, b: &Path) -> bool {
    std::fs::read(a).unwrap() == std::fs::read(b).unwrap()
}

/// A render shard killed at four points of its run, each time leaving no part; the rerun
/// sweeps the dead shards' temporaries, computes the shard and the merge of the three
/// parts writes the unsharded render's image, PNG and variance image byte for byte.
/// Then the shard's part replaced by an empty file, and by its first half, is each time
/// computed again on rerun (not skipped) and merges to the same bytes.
#[test]
fn a_killed_render_shard_is_computed_again_and_merges_to_the_unsharded_render() {
    let dir = temp("render");
    let with = |extra: &[&str]| -> Vec<String> {
        RENDER.iter().chain(extra).map(|a| a.to_string()).collect()
    };
    let run = |args: &[String]| {
        let a: Vec<&str> = args.iter().map(String::as_str).collect();
        ok(&a)
    };
    let whole = dir.join("whole.pfm");
    run(&with(&["--out", s(&whole)]));
    let stem = dir.join("img.pfm");
    let part = |i: u32| dir.join(format!("img.part-{i}-of-3.json"));
    for i in 1..=3 {
        run(&with(&["--out", s(&stem), "--shard", &format!("{i}/3")]));
    }
    let full = std::fs::metadata(part(2)).unwrap().len();
    std::fs::remove_file(part(2)).unwrap();
    let shard2 = with(&["--out", s(&stem), "--shard", "2/3"]);
    let shard2: Vec<&str> = shard2.iter().map(String::as_str).collect();
    let points = [
        Point::Start,
        Point::TempExists,
        Point::Bytes(0.3),
        Point::Bytes(0.7),
    ];
    for p in points {
        kill_at(&shard2, p, &dir, "img.part-2-of-3.json", full);
    }
    assert!(
        !temporaries(&dir, "img.part-2-of-3.json").is_empty(),
        "the killed shards left their temporaries"
    );
    let merge = |tag: &str| {
        let out = dir.join(format!("{tag}.pfm"));
        ok(&[
            "merge",
            s(&part(3)),
            s(&part(1)),
            s(&part(2)),
            "--out",
            s(&out),
        ]);
        for (w, g) in [
            ("whole.pfm", format!("{tag}.pfm")),
            ("whole.png", format!("{tag}.png")),
            ("whole.variance.pfm", format!("{tag}.variance.pfm")),
        ] {
            assert!(
                same_files(&dir.join(w), &dir.join(&g)),
                "{tag}: {g} differs from {w}"
            );
        }
    };
    let rerun = |expect_note: bool| {
        let out = ok(&shard2);
        let err = String::from_utf8_lossy(&out.stderr).to_string();
        assert_eq!(
            err.contains("computing shard 2/3 again"),
            expect_note,
            "{err}"
        );
        let text = String::from_utf8_lossy(&out.stdout).to_string();
        assert!(!text.contains("skipped"), "{text}");
    };
    rerun(false);
    assert!(
        temporaries(&dir, "img.part-2-of-3.json").is_empty(),
        "the rerun swept the dead shards' temporaries"
    );
    merge("after-kills");
    let complete = std::fs::read(part(2)).unwrap();
    std::fs::write(part(2), b"").unwrap();
    rerun(true);
    merge("after-empty");
    std::fs::write(part(2), &complete[..complete.len() / 2]).unwrap();
    rerun(true);
    merge("after-cut");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A spec with estimate cells (fast units) and a render cell (slow units).
const SPEC: &str = r#"
name = "crash"
title = "Crash"
question = "Does a killed study resume?"
seed = 0x0c4a54
[[sweep]]
case = "disk"
estimators = ["light-area", "cosine-hemisphere"]
samples = [2000, 1100000]
params = { radius = 0.5, center = "0,0,1" }
[[sweep]]
kind = "render"
scene = "experiments/scenes/shadow.toml"
integrators = ["mis"]
spp = [16384]
params = { "camera.width" = 8, "camera.height" = 8 }
"#;

/// results.csv without its timing columns, row by row.
fn untimed_results(dir: &Path) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(dir.join("results.csv")).unwrap();
    let mut lines = text.lines();
    let header = csv_fields(lines.next().unwrap());
    let timing = [
        "seconds",
        "ns_per_sample",
        "efficiency",
        "efficiency_ci_lo",
        "efficiency_ci_hi",
        "time_to_1pct",
        "samples_per_second",
        "rays_per_second",
    ];
    lines
        .map(|l| {
            let fields = csv_fields(l);
            assert_eq!(fields.len(), header.len(), "{l}");
            fields
                .into_iter()
                .zip(&header)
                .filter(|(_, h)| !timing.contains(&h.as_str()))
                .map(|(f, h)| format!("{h}={f}"))
                .collect()
        })
        .collect()
}

/// A sharded study (`mclab run SPEC --shard i/2`) whose second shard is killed at three
/// points resumes: the rerun computes it, and the merge equals the unsharded run (every
/// non-timing column, the render's images byte for byte).
#[test]
fn a_killed_study_shard_resumes_to_the_unsharded_results() {
    let dir = temp("study");
    let spec = dir.join("crash.toml");
    std::fs::write(&spec, SPEC).unwrap();
    let parts = dir.join("parts");
    let shard = |i: u32| -> Vec<String> {
        [
            "run",
            s(&spec),
            "--shard",
            &format!("{i}/2"),
            "--out",
            s(&parts),
        ]
        .iter()
        .map(|a| a.to_string())
        .collect()
    };
    let (one, two) = (shard(1), shard(2));
    ok(&args(&one));
    ok(&args(&two));
    let name = "part-2-of-2.json";
    let full = std::fs::metadata(parts.join(name)).unwrap().len();
    std::fs::remove_file(parts.join(name)).unwrap();
    for p in [Point::Start, Point::TempExists, Point::Bytes(0.5)] {
        kill_at(&args(&two), p, &parts, name, full);
    }
    ok(&args(&two));
    let merged = dir.join("merged");
    ok(&[
        "merge",
        s(&parts.join("part-1-of-2.json")),
        s(&parts.join(name)),
        "--out",
        s(&merged),
    ]);
    let whole = dir.join("whole");
    ok(&["run", s(&spec), "--out", s(&whole)]);
    assert_eq!(untimed_results(&merged), untimed_results(&whole));
    let renders = |d: &Path| -> BTreeMap<String, Vec<u8>> {
        std::fs::read_dir(d.join("renders"))
            .unwrap()
            .flatten()
            .map(|e| {
                (
                    e.file_name().to_string_lossy().to_string(),
                    std::fs::read(e.path()).unwrap(),
                )
            })
            .collect()
    };
    assert!(!renders(&whole).is_empty());
    assert!(
        renders(&merged) == renders(&whole),
        "the render cell differs"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Every file under `dir` with its bytes.
fn snapshot(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.insert(
                    p.strip_prefix(dir).unwrap().to_path_buf(),
                    std::fs::read(&p).unwrap(),
                );
            }
        }
    }
    out
}

/// `mclab report --quick` killed with SIGKILL at three points — right after it starts,
/// once its staging folder holds the first experiment, and once it holds all but the last
/// experiments — leaves the previous complete report in place, every file byte for byte.
#[test]
fn a_killed_report_leaves_the_previous_complete_report() {
    let dir = temp("report");
    let out = dir.join("rep");
    ok(&["report", "--quick", "--out", s(&out), "--json"]);
    let before = snapshot(&out);
    assert!(
        before.contains_key(Path::new("index.html")),
        "{:?}",
        before.keys()
    );
    let staging = || -> Option<PathBuf> {
        std::fs::read_dir(&dir)
            .unwrap()
            .flatten()
            .map(|e| e.path())
            .find(|p| {
                p.file_name()
                    .unwrap()
                    .to_string_lossy()
                    .starts_with(".rep.tmp-")
            })
    };
    let entries = |d: &Path| std::fs::read_dir(d).map_or(0, |d| d.count());
    // The complete report's folder: one folder per experiment, the manifest, the page.
    let all = entries(&out);
    assert!(all >= 6, "{all} entries");
    let points: [(&str, &dyn Fn() -> bool); 3] = [
        ("start", &|| true),
        ("first experiment", &|| {
            staging().is_some_and(|s| entries(&s) >= 2)
        }),
        ("last experiments", &|| {
            staging().is_some_and(|s| entries(&s) >= all - 3)
        }),
    ];
    for (what, ready) in points {
        let mut child = command()
            .args(["report", "--quick", "--out", s(&out), "--json"])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let reached = wait_for(&mut child, ready);
        child.kill().unwrap();
        let status = child.wait().unwrap();
        assert!(reached, "{what}: the report ended before the kill");
        assert_eq!(status.signal(), Some(9), "{what}: {status:?}");
        assert!(
            snapshot(&out) == before,
            "{what}: the previous report changed"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
