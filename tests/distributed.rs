//! Sharded runs end to end (docs/distributed.md): `mclab run --shard i/n` and `mclab render
//! --shard i/n` parts merged by `mclab merge` equal the unsharded run bit for bit (timing
//! columns aside) for n = 1, 2, 3, 7 and parts given in shuffled order; incomplete, duplicated
//! or foreign sets are refused with one line; an interrupted study resumes; and the GNU
//! parallel example script runs a study on this machine.
//!
//! GNU parallel: the script test looks for `parallel` on PATH and, without it, skips with a
//! loud message (CI installs it, see `.ci/run`).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

mod common;
use common::{MCLAB, csv_fields, mclab, s};

/// The seed of the shuffles of the part order.
const SHUFFLE_SEED: u64 = 0x5eed_d157;

/// Columns that are timings, different from run to run (docs/distributed.md).
const TIMING: &[&str] = &[
    "seconds",
    "ns_per_sample",
    "efficiency",
    "efficiency_ci_lo",
    "efficiency_ci_hi",
    "time_to_1pct",
    "samples_per_second",
    "rays_per_second",
];

/// A spec with what a merge must get right: an `all` cell, several point sets, cells of
/// more than one chunk (2²⁰ samples), repetitions, and a render sweep with a region.
const SPEC: &str = r#"
name = "shards"
title = "Shards"
question = "Does a merge of shards equal the run?"
seed = 0x5eed_0600
repetitions = 2
[[sweep]]
case = "disk"
estimators = "all"
samples = [500]
params = { radius = [0.3, 1.0], center = "0,0,1" }
[[sweep]]
case = "power"
estimators = ["uniform", "linear"]
points = ["independent", "sobol"]
samples = [100, 2500000]
params = { a = 2.0 }
[[sweep]]
kind = "render"
scene = "experiments/scenes/shadow.toml"
integrators = ["nee"]
spp = [20]
params = { "camera.width" = 24, "camera.height" = 18 }
regions = { centre = [8, 6, 16, 12] }
[[figure]]
name = "variance"
x = "samples"
y = "variance"
group = "points"
x_log = true
y_log = true
"#;

fn ok(args: &[&str]) -> Output {
    let out = mclab(args);
    assert!(
        out.status.success(),
        "mclab {}: {}",
        args.join(" "),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn refused(args: &[&str]) -> String {
    let out = mclab(args);
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(
        out.status.code(),
        Some(2),
        "mclab {}: {err}",
        args.join(" ")
    );
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(!err.contains("panicked"), "{err}");
    err
}

use common::temp;

/// A permutation of `0..n` from a fixed seed (SplitMix64 keys).
fn shuffled(n: usize, salt: u64) -> Vec<usize> {
    let mut keyed: Vec<(u64, usize)> = (0..n)
        .map(|i| {
            let k = mclab::points::stream::stream_seed(SHUFFLE_SEED ^ salt, i as u64);
            (k, i)
        })
        .collect();
    keyed.sort();
    keyed.into_iter().map(|(_, i)| i).collect()
}

/// results.csv without the timing columns, row by row in file order, each keyed by
/// (cell, estimator).
type Results = Vec<((String, String), Vec<(String, String)>)>;

fn results(dir: &Path) -> Results {
    let text = std::fs::read_to_string(dir.join("results.csv")).unwrap();
    let mut lines = text.lines();
    let header = csv_fields(lines.next().unwrap());
    let mut out = Vec::new();
    for line in lines {
        let fields = csv_fields(line);
        assert_eq!(fields.len(), header.len(), "{line}");
        let get = |k: &str| fields[header.iter().position(|h| h == k).unwrap()].clone();
        let row: Vec<(String, String)> = header
            .iter()
            .zip(&fields)
            .filter(|(h, _)| !TIMING.contains(&h.as_str()))
            .map(|(h, f)| (h.clone(), f.clone()))
            .collect();
        out.push(((get("cell"), get("estimator")), row));
    }
    out
}

/// Every file of an output folder except results.csv, by relative path.
fn files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if p.file_name().unwrap() != "results.csv" {
                let rel = p.strip_prefix(dir).unwrap().display().to_string();
                out.insert(rel, std::fs::read(&p).unwrap());
            }
        }
    }
    out
}

fn part(dir: &Path, i: usize, n: usize) -> PathBuf {
    dir.join(format!("part-{i}-of-{n}.json"))
}

/// Runs the `n` shards of `spec` into `parts`, last shard first.
fn shards(spec: &Path, parts: &Path, n: usize) {
    for i in (1..=n).rev() {
        ok(&[
            "run",
            s(spec),
            "--shard",
            &format!("{i}/{n}"),
            "--out",
            s(parts),
        ]);
    }
}

/// The merged results of n = 1, 2, 3, 7 shards, parts in shuffled order, equal the
/// unsharded run's: every non-timing column of every row, the render images and the
/// figure (whose y is the variance, not a timing), byte for byte. Would catch a merge that
/// folds in part order, a unit numbering that depends on n, moments that lose bits in the
/// part file, or a render whose pixels fold their batches differently from the parts.
#[test]
fn merged_runs_equal_the_unsharded_run_for_any_n_and_order() {
    let dir = temp("runs");
    let spec = dir.join("shards.toml");
    std::fs::write(&spec, SPEC).unwrap();
    let whole = dir.join("whole");
    ok(&["run", s(&spec), "--out", s(&whole)]);
    let (want, want_files) = (results(&whole), files(&whole));
    // Cells 0–3: disk, all; 4–19: power; 20, 21: the renders.
    assert!(want.len() > 4 + 16 + 2, "{} rows", want.len());
    assert!(
        want.iter()
            .any(|(k, _)| *k == ("21".to_string(), "nee".to_string()))
    );
    assert!(
        want_files.contains_key("renders/cell0021-nee.pfm"),
        "{:?}",
        want_files.keys()
    );
    for n in [1, 2, 3, 7] {
        let parts = dir.join(format!("parts{n}"));
        shards(&spec, &parts, n);
        let order = shuffled(n, n as u64);
        let mut args = vec!["merge".to_string()];
        args.extend(order.iter().map(|i| s(&part(&parts, i + 1, n)).to_string()));
        let merged = dir.join(format!("merged{n}"));
        args.extend(["--out".to_string(), s(&merged).to_string()]);
        let a: Vec<&str> = args.iter().map(String::as_str).collect();
        ok(&a);
        assert!(results(&merged) == want, "n = {n}: results.csv differs");
        let got = files(&merged);
        assert_eq!(
            got.keys().collect::<Vec<_>>(),
            want_files.keys().collect::<Vec<_>>()
        );
        for (k, v) in &want_files {
            assert!(got[k] == *v, "n = {n}: {k} differs");
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The render of the same scene, integrator, spp and seed: `mclab merge` of its parts writes
/// the same image, PNG and variance image bytes, and the same non-timing JSON numbers, for
/// n = 1, 2, 3, 7 in shuffled order.
#[test]
fn merged_renders_equal_the_unsharded_render_for_any_n_and_order() {
    let dir = temp("render");
    let base = [
        "render",
        "experiments/scenes/shadow.toml",
        "--integrator",
        "mis",
        "--spp",
        "37",
        "--seed",
        "1234",
        "--set",
        "camera.width=40",
        "--set",
        "camera.height=21",
    ];
    let whole = dir.join("whole.pfm");
    let mut args = base.to_vec();
    args.extend(["--out", s(&whole), "--json"]);
    let want: serde_json::Value = serde_json::from_slice(&ok(&args).stdout).unwrap();
    for n in [1usize, 2, 3, 7] {
        let stem = dir.join(format!("sharded{n}.pfm"));
        for i in 1..=n {
            let sh = format!("{i}/{n}");
            let mut a = base.to_vec();
            a.extend(["--out", s(&stem), "--shard", &sh]);
            ok(&a);
        }
        let mut m = vec!["merge".to_string()];
        for i in shuffled(n, 100 + n as u64) {
            m.push(s(&dir.join(format!("sharded{n}.part-{}-of-{n}.json", i + 1))).to_string());
        }
        let out = dir.join(format!("merged{n}.pfm"));
        m.extend(["--out".into(), s(&out).into(), "--json".into()]);
        let a: Vec<&str> = m.iter().map(String::as_str).collect();
        let got: serde_json::Value = serde_json::from_slice(&ok(&a).stdout).unwrap();
        for k in [
            "width",
            "height",
            "spp",
            "seed",
            "integrator",
            "mean",
            "mean_sample_variance",
        ] {
            assert_eq!(got[k], want[k], "n = {n}: {k}");
        }
        for (w, g) in [
            ("whole.pfm", format!("merged{n}.pfm")),
            ("whole.png", format!("merged{n}.png")),
            ("whole.variance.pfm", format!("merged{n}.variance.pfm")),
        ] {
            assert!(
                std::fs::read(dir.join(w)).unwrap() == std::fs::read(dir.join(&g)).unwrap(),
                "n = {n}: {g} differs from {w}"
            );
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A small spec for the refusal and resume tests (one chunk per cell, fast).
fn small_spec(seed: u64, samples: u64) -> String {
    format!(
        "name = \"small\"\ntitle = \"S\"\nquestion = \"?\"\nseed = {seed}\nrepetitions = 2\n\
         [[sweep]]\ncase = \"sine\"\nestimators = [\"uniform\", \"ideal\"]\nsamples = [{samples}, 999]\n"
    )
}

/// Sets that are not one complete run are refused, one line each, and nothing is written:
/// a missing part, a duplicated part, a part of another seed, of another spec, of another
/// shard count, a truncated part, a file that is not a part, a part of another format
/// version, and a render part among run parts.
#[test]
fn merge_refuses_incomplete_duplicated_and_foreign_sets() {
    let dir = temp("refuse");
    let write = |name: &str, text: String| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let a = write("a.toml", small_spec(7, 300));
    let b = write("b.toml", small_spec(8, 300));
    let c = write("c.toml", small_spec(7, 301));
    let (pa, pb, pc, p4) = (
        dir.join("pa"),
        dir.join("pb"),
        dir.join("pc"),
        dir.join("p4"),
    );
    shards(&a, &pa, 3);
    shards(&b, &pb, 3);
    shards(&c, &pc, 3);
    shards(&a, &p4, 4);
    let out = dir.join("out");
    let (a1, a2, a3) = (part(&pa, 1, 3), part(&pa, 2, 3), part(&pa, 3, 3));
    let merge = |ps: &[&Path]| {
        let mut v: Vec<&str> = vec!["merge"];
        v.extend(ps.iter().map(|p| s(p)));
        v.extend(["--out", s(&out)]);
        refused(&v)
    };
    let e = merge(&[&a1, &a3]);
    assert_eq!(e, "mclab: part 2/3 missing\n");
    let e = merge(&[&a1, &a2, &a2, &a3]);
    assert!(e.starts_with("mclab: shard 2/3 given twice ("), "{e}");
    let e = merge(&[&a1, &part(&pb, 2, 3), &a3]);
    assert!(e.contains("seed 8, but") && e.contains("has seed 7"), "{e}");
    let e = merge(&[&a1, &part(&pc, 2, 3), &a3]);
    assert!(e.contains("another spec than"), "{e}");
    let e = merge(&[&a1, &part(&p4, 2, 4), &a3]);
    assert!(
        e.contains("another spec than") || e.contains("shard counts"),
        "{e}"
    );
    let text = std::fs::read_to_string(&a2).unwrap();
    let cut = write("cut.json", text[..text.len() / 2].to_string());
    let e = merge(&[&a1, &cut, &a3]);
    assert!(e.contains("not a complete mclab part (truncated"), "{e}");
    let e = merge(&[&a1, &a, &a3]);
    assert!(e.contains("not an mclab part"), "{e}");
    let v3 = write(
        "v3.json",
        text.replacen("\"version\":2", "\"version\":3", 1),
    );
    let e = merge(&[&a1, &v3, &a3]);
    assert!(
        e.contains("part format version 3, this mclab reads version 2 only"),
        "{e}"
    );
    let img = dir.join("img.pfm");
    ok(&[
        "render",
        "experiments/scenes/shadow.toml",
        "--integrator",
        "nee",
        "--spp",
        "2",
        "--set",
        "camera.width=8",
        "--set",
        "camera.height=8",
        "--out",
        s(&img),
        "--shard",
        "2/3",
    ]);
    let e = merge(&[&a1, &dir.join("img.part-2-of-3.json"), &a3]);
    assert!(e.contains("a render part, but"), "{e}");
    assert!(!out.exists(), "a refused merge writes nothing");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// An interrupted study resumes: a shard whose part exists is skipped (`"skipped": true`,
/// the file untouched), a shard killed before its atomic rename left no part and a stale
/// temporary file that nothing reads, and the merge after the rerun equals the unsharded
/// run. A part of another run where the shard's part should be is refused, not
/// overwritten.
#[test]
fn an_interrupted_study_resumes_from_its_complete_parts() {
    let dir = temp("resume");
    let spec = dir.join("small.toml");
    std::fs::write(&spec, small_spec(11, 2000)).unwrap();
    let parts = dir.join("parts");
    ok(&["run", s(&spec), "--shard", "1/3", "--out", s(&parts)]);
    ok(&["run", s(&spec), "--shard", "3/3", "--out", s(&parts)]);
    // Shard 2 "was killed": only its temporary file exists.
    std::fs::write(
        parts.join(".part-2-of-3.json.partial-99999"),
        "{\"format\":",
    )
    .unwrap();
    let before = std::fs::metadata(part(&parts, 1, 3))
        .unwrap()
        .modified()
        .unwrap();
    let bytes = std::fs::read(part(&parts, 1, 3)).unwrap();
    for i in 1..=3 {
        let out = ok(&[
            "run",
            s(&spec),
            "--shard",
            &format!("{i}/3"),
            "--out",
            s(&parts),
            "--json",
        ]);
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(v["skipped"], i != 2, "shard {i}: {v}");
    }
    assert_eq!(std::fs::read(part(&parts, 1, 3)).unwrap(), bytes);
    assert_eq!(
        std::fs::metadata(part(&parts, 1, 3))
            .unwrap()
            .modified()
            .unwrap(),
        before
    );
    let merged = dir.join("merged");
    let whole = dir.join("whole");
    ok(&[
        "merge",
        s(&part(&parts, 1, 3)),
        s(&part(&parts, 2, 3)),
        s(&part(&parts, 3, 3)),
        "--out",
        s(&merged),
    ]);
    ok(&["run", s(&spec), "--out", s(&whole)]);
    assert!(results(&merged) == results(&whole));
    let other = dir.join("other.toml");
    std::fs::write(&other, small_spec(12, 2000)).unwrap();
    let e = refused(&["run", s(&other), "--shard", "1/3", "--out", s(&parts)]);
    assert!(e.contains("exists and is shard 1/3 of another run"), "{e}");
    assert_eq!(std::fs::read(part(&parts, 1, 3)).unwrap(), bytes);
    std::fs::remove_dir_all(&dir).unwrap();
}

fn gnu_parallel() -> bool {
    Command::new("parallel")
        .arg("--version")
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false)
}

/// `scripts/parallel-study.sh` on this machine: 5 shards with GNU parallel (`-j 2`), then
/// the merge; the result equals the unsharded run. Run again after deleting two parts and
/// cutting a third in half, it recomputes only those three (resume) and merges the same
/// result.
#[test]
fn the_gnu_parallel_script_runs_a_study_and_resumes() {
    if !gnu_parallel() {
        eprintln!(
            "\n*** SKIPPED: GNU parallel is not installed; scripts/parallel-study.sh was NOT \
             exercised (CI installs it: .ci/run) ***\n"
        );
        return;
    }
    let dir = temp("parallel");
    let spec = dir.join("small.toml");
    std::fs::write(&spec, small_spec(21, 5000)).unwrap();
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/parallel-study.sh");
    let out = dir.join("study");
    let run_script = || {
        let o = Command::new("bash")
            .arg(&script)
            .args([s(&spec), "5", s(&out), "-j", "2"])
            .env("MCLAB", MCLAB)
            .env("HOME", &dir)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stderr).to_string()
    };
    let log = run_script();
    assert!(log.contains("5 of 5 shards to run"), "{log}");
    let whole = dir.join("whole");
    ok(&["run", s(&spec), "--out", s(&whole)]);
    assert!(
        results(&out) == results(&whole),
        "the script's merge differs"
    );
    let parts = dir.join("study.parts");
    std::fs::remove_file(part(&parts, 2, 5)).unwrap();
    std::fs::remove_file(part(&parts, 5, 5)).unwrap();
    let cut = std::fs::read(part(&parts, 4, 5)).unwrap();
    std::fs::write(part(&parts, 4, 5), &cut[..cut.len() / 2]).unwrap();
    let log = run_script();
    assert!(
        log.contains("3 of 5 shards to run, 2 already complete"),
        "{log}"
    );
    assert!(
        results(&out) == results(&whole),
        "the resumed merge differs"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The values of a `--json` object other than the timings (and `out`, which names each
/// command's own folder).
fn untimed(v: &serde_json::Value) -> BTreeMap<String, serde_json::Value> {
    v.as_object()
        .unwrap()
        .iter()
        .filter(|(k, _)| !TIMING.contains(&k.as_str()) && k.as_str() != "out")
        .map(|(k, v)| (k.clone(), v.clone()))
        .collect()
}

/// The `render --json` keys of its timed passes (docs/scenes.md), which a merged render,
/// having no passes, does not print.
const PASS_TIMING: [&str; 4] = [
    "seconds_per_spp",
    "seconds_per_spp_ci",
    "pieces",
    "checkpoints",
];

fn keys(v: &serde_json::Value) -> Vec<String> {
    v.as_object().unwrap().keys().cloned().collect()
}

/// `merge --json` prints the keys of the unsharded command, `render --json` or `run
/// --json`, with the same values apart from timings; `merge --region` reports the
/// region's statistics as `render --region` does (the same numbers to the bit), and
/// without `--region` neither has region keys. Would catch a merge that summarises a
/// different rectangle, drops a key, or adds one.
#[test]
fn merge_json_and_region_are_the_unsharded_commands() {
    let dir = temp("json");
    let base = [
        "render",
        "experiments/scenes/shadow.toml",
        "--integrator",
        "nee",
        "--spp",
        "40",
        "--seed",
        "99",
        "--set",
        "camera.width=24",
        "--set",
        "camera.height=18",
    ];
    let stem = dir.join("img.pfm");
    for i in 1..=3 {
        let sh = format!("{i}/3");
        let mut a = base.to_vec();
        a.extend(["--out", s(&stem), "--shard", &sh]);
        ok(&a);
    }
    let parts: Vec<String> = (1..=3)
        .map(|i| s(&dir.join(format!("img.part-{i}-of-3.json"))).to_string())
        .collect();
    for region in [None, Some("3,2,17,11"), Some("0,17,1,18")] {
        let whole = dir.join("whole.pfm");
        let mut a = base.to_vec();
        a.extend(["--out", s(&whole), "--json"]);
        let mut m: Vec<&str> = vec!["merge"];
        m.extend(parts.iter().map(String::as_str));
        let merged = dir.join("merged.pfm");
        m.extend(["--out", s(&merged), "--json"]);
        if let Some(r) = region {
            a.extend(["--region", r]);
            m.extend(["--region", r]);
        }
        let mut want: serde_json::Value = serde_json::from_slice(&ok(&a).stdout).unwrap();
        let got: serde_json::Value = serde_json::from_slice(&ok(&m).stdout).unwrap();
        // The timed passes are a render's own (a merge of parts has none): every other key
        // is the same.
        for k in PASS_TIMING {
            assert!(want.get(k).is_some() && got.get(k).is_none(), "{k}");
            want.as_object_mut().unwrap().remove(k);
        }
        assert_eq!(keys(&got), keys(&want), "{region:?}");
        assert_eq!(untimed(&got), untimed(&want), "{region:?}");
        assert_eq!(
            want.get("region_mean").is_some(),
            region.is_some(),
            "{want}"
        );
    }
    let spec = dir.join("small.toml");
    std::fs::write(&spec, small_spec(31, 3000)).unwrap();
    let pdir = dir.join("parts");
    shards(&spec, &pdir, 2);
    let want: serde_json::Value = serde_json::from_slice(
        &ok(&["run", s(&spec), "--out", s(&dir.join("whole")), "--json"]).stdout,
    )
    .unwrap();
    let got: serde_json::Value = serde_json::from_slice(
        &ok(&[
            "merge",
            s(&part(&pdir, 1, 2)),
            s(&part(&pdir, 2, 2)),
            "--out",
            s(&dir.join("merged")),
            "--json",
        ])
        .stdout,
    )
    .unwrap();
    assert_eq!(keys(&got), keys(&want));
    assert_eq!(untimed(&got), untimed(&want));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A spec formatted two ways (comments, key order, `0.5` and `5e-1`, hex seed, defaults
/// written out) is one run: a shard of either skips a part of the other, and parts from
/// both merge into the unsharded run's results.
#[test]
fn shards_of_a_reformatted_spec_are_one_run() {
    let dir = temp("reformat");
    let a = dir.join("a.toml");
    let b = dir.join("b.toml");
    std::fs::write(
        &a,
        "name = \"fmt\"\ntitle = \"F\"\nquestion = \"?\"\nseed = 77\n[[sweep]]\n\
         case = \"power\"\nestimators = [\"uniform\", \"linear\"]\nsamples = [3000, 800]\n\
         params = { a = 0.5 }\n",
    )
    .unwrap();
    std::fs::write(
        &b,
        "# the same spec\nseed = 0x4d\nquestion = \"?\"\ntitle = \"F\"\nname = \"fmt\"\n\
         repetitions = 1\n\n[[sweep]]\nparams.a = 5e-1\nsamples = [ 3_000, 800 ]\n\
         points = [\"independent\"]\nestimators = [ \"uniform\", \"linear\" ]\ncase = \"power\"\n",
    )
    .unwrap();
    let parts = dir.join("parts");
    ok(&["run", s(&a), "--shard", "1/2", "--out", s(&parts)]);
    let out = ok(&["run", s(&b), "--shard", "1/2", "--out", s(&parts), "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["skipped"], true, "{v}");
    ok(&["run", s(&b), "--shard", "2/2", "--out", s(&parts)]);
    let merged = dir.join("merged");
    ok(&[
        "merge",
        s(&part(&parts, 2, 2)),
        s(&part(&parts, 1, 2)),
        "--out",
        s(&merged),
    ]);
    let whole = dir.join("whole");
    ok(&["run", s(&a), "--out", s(&whole)]);
    assert!(results(&merged) == results(&whole));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `scripts/slurm-local.sh`: a one-node Slurm cluster started on this machine runs
/// `scripts/slurm-study.sbatch` end to end (job array, dependent merge, resubmission that
/// skips every complete part) and checks the merge against the unsharded run. Needs root
/// and Debian's `slurm-wlm`; about a minute, so it is run by hand (docs/distributed.md):
/// `cargo test --release --test distributed -- --ignored`.
#[test]
#[ignore]
fn the_slurm_example_runs_on_a_one_node_cluster() {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/slurm-local.sh");
    let o = Command::new("bash")
        .arg(&script)
        .args(["experiments/convergence.toml", "4"])
        .env("MCLAB", MCLAB)
        .output()
        .unwrap();
    let log = String::from_utf8_lossy(&o.stdout).to_string() + &String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{log}");
    assert!(log.contains("equals the unsharded run's"), "{log}");
    assert!(
        log.contains("4 of 4 tasks skipped their complete part"),
        "{log}"
    );
}
