//! `mclab compare`: two renders of one scene with different seeds are `same` (and over 200
//! seed pairs the false alarms stay inside their binomial band); a light 2% brighter, a
//! light radius 5% larger and a vertically flipped image are `different`; bad input exits 2
//! with one line, and no file makes the reader panic or allocate what a header merely claims.
//!
//! Scene: `experiments/scenes/shadow.toml` at 32 × 32 pixels (`camera.width=32`,
//! `camera.height=32`), integrator `nee`: 16 blocks of 8 × 8. Family-wise α = 0.01 (the
//! default, fixed before these runs). Seeds are named in each test.

mod common;

use mclab::harness::compare::{Options, Side, compare};
use mclab::harness::images::{Channel, Holds, Plane, read_plane};
use mclab::stats::sidak::binomial_band;
use mclab::tracer::integrator::{Integrator, IntegratorKind, Mutant};
use mclab::tracer::render::render;
use mclab::tracer::scene::Scene;
use serde_json::Value;
use std::path::{Path, PathBuf};

const SCENE: &str = "experiments/scenes/shadow.toml";
const SIZE: [&str; 4] = ["--set", "camera.width=32", "--set", "camera.height=32"];

use common::mclab_text as mclab;

/// Renders the 32 × 32 shadow scene through the library: (mean, variance of the mean).
fn render_planes(sets: &[&str], spp: u64, seed: u64) -> (Plane, Plane) {
    let mut all: Vec<String> = vec!["camera.width=32".into(), "camera.height=32".into()];
    all.extend(sets.iter().map(|s| s.to_string()));
    let scene = Scene::load(Path::new(SCENE), &all).unwrap();
    let it = Integrator {
        kind: IntegratorKind::Nee,
        settings: scene.settings,
        mutant: Mutant::None,
    };
    let film = render(&scene, &it, spp, seed, &|| {}).film;
    let (w, h) = (film.width as usize, film.height as usize);
    (
        Plane::new(w, h, film.mean_image()).unwrap(),
        Plane::new(w, h, film.variance_image()).unwrap(),
    )
}

fn render_side(sets: &[&str], spp: u64, seed: u64) -> Side {
    let (m, v) = render_planes(sets, spp, seed);
    Side::with_variance("test", m, "variance", v).unwrap()
}

/// Renders through the CLI to `dir/NAME.exr` (and `NAME.variance.exr`).
fn render_cli(dir: &Path, name: &str, sets: &[&str], spp: u64, seed: u64) -> PathBuf {
    let out = dir.join(format!("{name}.exr"));
    let (spp, seed) = (spp.to_string(), seed.to_string());
    let mut args = vec![
        "render",
        SCENE,
        "--integrator",
        "nee",
        "--spp",
        &spp,
        "--seed",
        &seed,
        "--out",
        common::s(&out),
    ];
    args.extend(SIZE);
    for s in sets {
        args.extend(["--set", s]);
    }
    let (code, o, e) = mclab(&args);
    assert_eq!(code, 0, "{o}{e}");
    out
}

fn variance_of(p: &Path) -> PathBuf {
    p.with_extension("variance.exr")
}

fn json(stdout: &str) -> Value {
    serde_json::from_str(stdout).unwrap_or_else(|e| panic!("not JSON ({e}): {stdout}"))
}

#[test]
fn two_seeds_of_one_scene_are_same_end_to_end() {
    let dir = common::temp("same");
    let a = render_cli(&dir, "a", &[], 64, 1);
    let b = render_cli(&dir, "b", &[], 64, 2);
    let map = dir.join("map.png");
    let (va, vb) = (variance_of(&a), variance_of(&b));
    let args = [
        "compare",
        common::s(&a),
        common::s(&b),
        "--test-variance",
        common::s(&va),
        "--reference-variance",
        common::s(&vb),
        "--out",
        common::s(&map),
        "--json",
    ];
    let (code, out, err) = mclab(&args);
    assert_eq!(code, 0, "{out}{err}");
    let v = json(&out);
    for key in [
        "same",
        "p_value",
        "alpha",
        "blocks",
        "rejected_blocks",
        "rel_mse",
        "mean_test",
        "mean_test_std_error",
        "mean_reference",
        "mean_reference_std_error",
    ] {
        assert!(v.get(key).is_some(), "missing {key}: {out}");
    }
    assert_eq!(v["same"], true);
    assert_eq!(
        (v["blocks"].as_u64(), v["rejected_blocks"].as_u64()),
        (Some(16), Some(0))
    );
    assert_eq!(v["alpha"].as_f64(), Some(0.01));
    let png = std::fs::read(&map).unwrap();
    assert!(png.starts_with(b"\x89PNG"), "a PNG");
    // Human output, and the reference as exact: a render with its noise against an exact
    // copy of itself is the same image.
    let (code, out, _) = mclab(&[
        "compare",
        common::s(&a),
        common::s(&a),
        "--test-variance",
        common::s(&va),
    ]);
    assert_eq!(code, 0, "{out}");
    assert!(out.contains(": same at"), "{out}");
    // The same render against an exact image of another seed, without either variance:
    // two exact images that differ are different.
    let (code, out, _) = mclab(&["compare", common::s(&a), common::s(&b), "--json"]);
    assert_eq!(code, 1, "{out}");
    assert_eq!(json(&out)["same"], false);
}

/// 200 pairs of renders (seeds 1000 + 2i and 1001 + 2i, 16 spp) through the library: the
/// number of `different` verdicts lies in the 99.9% binomial band of 200 tests at α = 0.01.
#[test]
fn false_alarms_over_200_seed_pairs_are_inside_the_binomial_band() {
    let pairs = 200;
    let mut alarms = 0;
    for i in 0..pairs {
        let a = render_side(&[], 16, 1000 + 2 * i);
        let b = render_side(&[], 16, 1001 + 2 * i);
        if !compare(&a, &b, Options::default()).unwrap().same {
            alarms += 1;
        }
    }
    let (lo, hi) = binomial_band(pairs, 0.01, 0.999);
    println!("false alarms: {alarms} of {pairs} (band [{lo}, {hi}])");
    assert!(
        (lo..=hi).contains(&alarms),
        "{alarms} of {pairs} not in [{lo}, {hi}]"
    );
}

/// The same calibration with each side given as 4 independent renders of 4 spp (the
/// replicate form, Student-t per block): 200 pairs, seeds 5000 + 8i ..
#[test]
fn replicate_sides_are_calibrated_too() {
    let pairs = 200;
    let mut alarms = 0;
    for i in 0..pairs {
        let reps = |base: u64| {
            let planes = (0..4).map(|k| render_planes(&[], 4, base + k).0).collect();
            Side::from_replicates(&[], planes).unwrap()
        };
        let (a, b) = (reps(5000 + 8 * i), reps(5004 + 8 * i));
        if !compare(&a, &b, Options::default()).unwrap().same {
            alarms += 1;
        }
    }
    let (lo, hi) = binomial_band(pairs, 0.01, 0.999);
    println!("false alarms (replicates): {alarms} of {pairs} (band [{lo}, {hi}])");
    assert!(
        (lo..=hi).contains(&alarms),
        "{alarms} of {pairs} not in [{lo}, {hi}]"
    );
}

fn flipped(s: &Side) -> Side {
    let (w, h) = (s.width, s.height);
    let flip = |v: &[f64]| (0..w * h).map(|i| v[(h - 1 - i / w) * w + i % w]).collect();
    Side {
        mean: flip(&s.mean),
        variance: flip(&s.variance),
        ..s.clone()
    }
}

/// Three mutants of the scene against a reference of seed 1 (test seed 2), each at the
/// stated spp; the unmodified scene at the same spp and seeds is `same`.
#[test]
fn brighter_light_larger_light_and_flipped_image_are_different() {
    let spp = 64;
    let reference = render_side(&[], spp, 1);
    let same = render_side(&[], spp, 2);
    let c = compare(&same, &reference, Options::default()).unwrap();
    assert!(c.same, "{c:?}");
    let mutants = [
        (
            "light 2% brighter",
            render_side(&["light.emission=10.2"], spp, 2),
        ),
        (
            "light radius 5% larger",
            render_side(&["light.radius=0.525"], spp, 2),
        ),
        ("vertically flipped", flipped(&same)),
    ];
    for (name, test) in mutants {
        let c = compare(&test, &reference, Options::default()).unwrap();
        println!(
            "{name}: {} of {} blocks rejected, p {:.3e}, worst z {:.2}",
            c.rejected_blocks, c.blocks, c.p_value, c.worst_block.z
        );
        assert!(!c.same, "{name}: {c:?}");
    }
}

/// The replicate form and a half-float RGB image (as Mitsuba 3 and pbrt-v4 write) through
/// the CLI: four renders of 16 spp against one of 64 spp with its variance are the same; a
/// brighter light in the four is different.
#[test]
fn replicates_and_half_float_rgb_through_the_cli() {
    let dir = common::temp("replicates");
    let reference = render_cli(&dir, "ref", &[], 64, 1);
    let reps: Vec<PathBuf> = (0..4)
        .map(|k| render_cli(&dir, &format!("r{k}"), &[], 16, 10 + k))
        .collect();
    let rest: Vec<&str> = reps[1..].iter().map(|p| common::s(p)).collect();
    let rest = rest.join(",");
    let var = variance_of(&reference);
    let (code, out, err) = mclab(&[
        "compare",
        common::s(&reps[0]),
        common::s(&reference),
        "--test-replicates",
        &rest,
        "--reference-variance",
        common::s(&var),
        "--json",
    ]);
    assert_eq!(code, 0, "{out}{err}");
    assert_eq!(json(&out)["same"], true);
    let bright: Vec<PathBuf> = (0..4)
        .map(|k| render_cli(&dir, &format!("b{k}"), &["light.radius=0.525"], 16, 20 + k))
        .collect();
    let rest: Vec<&str> = bright[1..].iter().map(|p| common::s(p)).collect();
    let (code, out, _) = mclab(&[
        "compare",
        common::s(&bright[0]),
        common::s(&reference),
        "--test-replicates",
        &rest.join(","),
        "--reference-variance",
        common::s(&var),
        "--json",
    ]);
    assert_eq!(code, 1, "{out}");
    assert_eq!(json(&out)["same"], false);
    // Half-float RGB (a grey image in R, G, B and an alpha), read as luminance.
    let mean = read_plane(&reference, &Channel::Luminance, Holds::Values).unwrap();
    let rgb = dir.join("rgb.exr");
    write_half_rgba(&rgb, &mean);
    let other = render_cli(&dir, "other", &[], 64, 2);
    let (code, out, err) = mclab(&[
        "compare",
        common::s(&rgb),
        common::s(&other),
        "--test-variance",
        common::s(&var),
        "--reference-variance",
        common::s(&variance_of(&other)),
        "--json",
    ]);
    assert_eq!(code, 0, "{out}{err}");
    assert_eq!(json(&out)["same"], true);
    let (code, _, _) = mclab(&[
        "compare",
        common::s(&rgb),
        common::s(&other),
        "--channel",
        "A",
        "--test-variance",
        common::s(&var),
    ]);
    assert_eq!(code, 1, "alpha = 1 everywhere is not the render");
}

fn write_half_rgba(path: &Path, p: &Plane) {
    use exr::prelude::*;
    let half = |v: &[f64]| FlatSamples::F16(v.iter().map(|&x| f16::from_f64(x)).collect());
    let ones = vec![1.0; p.data.len()];
    let mut list = SmallVec::new();
    for (n, v) in [("R", &p.data), ("G", &p.data), ("B", &p.data), ("A", &ones)] {
        list.push(AnyChannel::new(n, half(v)));
    }
    let layer = Layer::new(
        (p.width, p.height),
        LayerAttributes::default(),
        Encoding::FAST_LOSSLESS,
        AnyChannels::sort(list),
    );
    Image::from_layer(layer).write().to_file(path).unwrap();
}

/// The offset of the `dataWindow` attribute's four `i32`s in an EXR header.
fn data_window_at(bytes: &[u8]) -> usize {
    let key = b"dataWindow\0box2i\0";
    let i = bytes.windows(key.len()).position(|w| w == key).unwrap();
    i + key.len() + 4
}

/// Bad input: one line on stderr naming the file or argument, nothing on stdout, exit 2.
#[test]
fn bad_input_exits_2_with_one_line() {
    let dir = common::temp("bad");
    let a = render_cli(&dir, "a", &[], 4, 1);
    let va = variance_of(&a);
    let small = dir.join("small.pfm");
    let (code, _, _) = mclab(&[
        "render",
        SCENE,
        "--integrator",
        "nee",
        "--spp",
        "1",
        "--out",
        common::s(&small),
        "--set",
        "camera.width=16",
        "--set",
        "camera.height=16",
    ]);
    assert_eq!(code, 0);
    let bytes = std::fs::read(&a).unwrap();
    let truncated = dir.join("truncated.exr");
    std::fs::write(&truncated, &bytes[..bytes.len() / 2]).unwrap();
    // Headers that lie about the size: 2³⁰ × 2³⁰ (the exr crate's own limit), 16384 × 16384
    // (over MAX_PIXELS), 8192 × 8192 floats in a file of a few kilobytes (over the
    // compression bound), 4096 × 4096 (within both bounds: the data is missing).
    let lie = |name: &str, max: i32| {
        let p = dir.join(name);
        let mut b = bytes.clone();
        let at = data_window_at(&b);
        b[at + 8..at + 12].copy_from_slice(&max.to_le_bytes());
        b[at + 12..at + 16].copy_from_slice(&max.to_le_bytes());
        std::fs::write(&p, &b).unwrap();
        p
    };
    let enormous = lie("enormous.exr", 1 << 30);
    let huge = lie("huge.exr", 16383);
    let dense = lie("dense.exr", 8191);
    let big = lie("big.exr", 4095);
    let pfm = |name: &str, values: &[f32]| {
        let p = dir.join(name);
        let mut out = b"Pf\n2 2\n-1\n".to_vec();
        for v in values {
            out.extend_from_slice(&v.to_le_bytes());
        }
        std::fs::write(&p, out).unwrap();
        p
    };
    let m2 = pfm("m2.pfm", &[1.0; 4]);
    let neg = pfm("neg.pfm", &[0.1, -0.1, 0.1, 0.1]);
    let nanv = pfm("nanv.pfm", &[0.1, f32::NAN, 0.1, 0.1]);
    let nanm = pfm("nanm.pfm", &[1.0, 1.0, f32::INFINITY, 1.0]);
    let text = dir.join("text.exr");
    std::fs::write(&text, "not an image\n").unwrap();
    let missing = dir.join("missing.exr");
    let s = |p: &PathBuf| common::s(p).to_string();
    let cases: Vec<(Vec<String>, &str)> = vec![
        (vec![s(&a), s(&small)], "must be the size of"),
        (vec![s(&a), s(&missing)], "must be a readable file"),
        (vec![s(&text), s(&a)], "must be an OpenEXR or PFM image"),
        (
            vec![s(&truncated), s(&a)],
            "truncated.exr: must be a valid OpenEXR image",
        ),
        (
            vec![s(&enormous), s(&a)],
            "enormous.exr: must be a valid OpenEXR image",
        ),
        (
            vec![s(&huge), s(&a)],
            "huge.exr: must be a valid OpenEXR image, got a header claiming 16384 x 16384 pixels",
        ),
        (
            vec![s(&dense), s(&a)],
            "dense.exr: must be a valid OpenEXR image, got a header claiming 268435456 bytes",
        ),
        (
            vec![s(&big), s(&a)],
            "big.exr: must be a valid OpenEXR image",
        ),
        (
            vec![s(&m2), s(&m2), "--test-variance".into(), s(&neg)],
            "neg.pfm: must be a variance image of finite values >= 0, got -0.1",
        ),
        (
            vec![s(&m2), s(&m2), "--reference-variance".into(), s(&nanv)],
            "nanv.pfm: must be a variance image",
        ),
        (
            vec![s(&nanm), s(&m2)],
            "nanm.pfm: must be an image of finite pixel values, got inf",
        ),
        (
            vec![s(&a), s(&a), "--test-variance".into(), s(&small)],
            "must be the size of",
        ),
        (
            vec![s(&a), s(&a), "--alpha".into(), "1".into()],
            "--alpha: must be in (0, 1), got 1",
        ),
        (
            vec![s(&a), s(&a), "--block".into(), "0".into()],
            "--block: must be an integer >= 1, got 0",
        ),
        (
            vec![s(&a), s(&a), "--out".into(), s(&dir.join("map.txt"))],
            "--out: must be a .png file",
        ),
        (
            vec![
                s(&a),
                s(&a),
                "--channel".into(),
                "Z".into(),
                "--test-variance".into(),
                s(&va),
                "--test-replicates".into(),
                s(&a),
            ],
            "cannot be combined",
        ),
        (
            vec![s(&a), s(&a), "--test-replicates".into(), s(&small)],
            "must be the size of",
        ),
    ];
    for (args, want) in cases {
        let mut full = vec!["compare".to_string()];
        full.extend(args);
        let refs: Vec<&str> = full.iter().map(String::as_str).collect();
        common::assert_one_line_error(&refs, want);
    }
}

/// Every prefix of an EXR and of a PFM, and every single-byte corruption of the EXR's
/// header, is an error or an image, never a panic.
#[test]
fn truncated_and_corrupt_files_never_panic() {
    let dir = common::temp("cuts");
    let (m, _) = render_planes(&[], 1, 3);
    let small = Plane::new(8, 8, m.data[..64].to_vec()).unwrap();
    let exr = dir.join("s.exr");
    write_half_rgba(&exr, &small);
    let bytes = std::fs::read(&exr).unwrap();
    let cut = dir.join("cut.exr");
    for n in 0..bytes.len() {
        std::fs::write(&cut, &bytes[..n]).unwrap();
        assert!(
            read_plane(&cut, &Channel::Luminance, Holds::Values).is_err(),
            "cut {n}"
        );
    }
    for i in 0..bytes.len().min(400) {
        let mut b = bytes.clone();
        b[i] ^= 0xa5;
        std::fs::write(&cut, &b).unwrap();
        let _ = read_plane(&cut, &Channel::Luminance, Holds::Values);
    }
    assert!(read_plane(&exr, &Channel::Luminance, Holds::Values).is_ok());
}

/// The power table of docs/testing-your-code.md: over 20 seed pairs (reference seed
/// 100 + 2i, test seed 101 + 2i), how often each mutant is `different` at each spp, and how
/// often the unmodified scene is. Run with `--ignored --nocapture`.
#[test]
#[ignore]
fn power_table() {
    for spp in [4, 16, 64, 256] {
        let mut hits = [0; 4];
        for i in 0..20 {
            let reference = render_side(&[], spp, 100 + 2 * i);
            let plain = render_side(&[], spp, 101 + 2 * i);
            let tests = [
                render_side(&[], spp, 101 + 2 * i),
                render_side(&["light.emission=10.2"], spp, 101 + 2 * i),
                render_side(&["light.radius=0.525"], spp, 101 + 2 * i),
                flipped(&plain),
            ];
            for (k, t) in tests.iter().enumerate() {
                if !compare(t, &reference, Options::default()).unwrap().same {
                    hits[k] += 1;
                }
            }
        }
        println!(
            "spp {spp}: different in 20 pairs: unmodified {}, emission +2% {}, radius +5% {}, flipped {}",
            hits[0], hits[1], hits[2], hits[3]
        );
    }
}

/// PFM renders (`mclab render --out FILE.pfm`) compare as EXRs do: two seeds (1, 2) at
/// 16 spp are `same`; a render with the light radius 5% larger (seed 2) against the first
/// is `different`.
#[test]
fn pfm_renders_compare_too() {
    let dir = common::temp("pfm");
    let render = |name: &str, sets: &[&str], seed: u64| {
        let out = dir.join(format!("{name}.pfm"));
        let seed = seed.to_string();
        let mut args = vec![
            "render",
            SCENE,
            "--integrator",
            "nee",
            "--spp",
            "16",
            "--seed",
            &seed,
        ];
        args.extend(["--out", common::s(&out)]);
        args.extend(SIZE);
        for s in sets {
            args.extend(["--set", s]);
        }
        assert_eq!(mclab(&args).0, 0);
        (
            common::s(&out).to_string(),
            common::s(&out.with_extension("variance.pfm")).to_string(),
        )
    };
    let (a, va) = render("a", &[], 1);
    let (b, vb) = render("b", &[], 2);
    let (c, vc) = render("c", &["light.radius=0.525"], 2);
    let run = |t: &str, vt: &str, r: &str, vr: &str| {
        mclab(&[
            "compare",
            t,
            r,
            "--test-variance",
            vt,
            "--reference-variance",
            vr,
        ])
        .0
    };
    assert_eq!(run(&a, &va, &b, &vb), 0);
    assert_eq!(run(&c, &vc, &a, &va), 1);
}

/// A header whose tiles are far larger than its image (the kept fuzz input: a 4 × 4 image
/// in tiles of 64 × 16 515 136 pixels) is refused from the header, before the reader
/// allocates a block of the size a chunk claims: under a 400 MB address-space cap the
/// command ends with one line and exit 2, not an allocation abort. A small image in tiles
/// larger than itself (8 × 8 in 64 × 64) is a valid file and reads.
#[test]
fn tiles_larger_than_the_layer_allows_are_refused_before_allocating() {
    let kept = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fuzz/regressions/images/tiles-larger-than-the-image.exr");
    let script = "ulimit -v 400000; exec \"$0\" compare \"$1\" \"$1\"";
    let out = std::process::Command::new("sh")
        .args(["-c", script, common::MCLAB, &kept.display().to_string()])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(
        stderr.contains("blocks of 64 x 16515136 pixels"),
        "{stderr}"
    );

    use exr::prelude::*;
    let dir = common::temp("tiles");
    let path = dir.join("tiled.exr");
    let values: Vec<f32> = (0..64).map(|i| i as f32 / 64.0).collect();
    let channel = AnyChannel::new("Y", FlatSamples::F32(values));
    let encoding = Encoding {
        blocks: Blocks::Tiles(Vec2(64, 64)),
        ..Encoding::UNCOMPRESSED
    };
    let layer = Layer::new(
        (8, 8),
        LayerAttributes::default(),
        encoding,
        AnyChannels::sort(SmallVec::from_elem(channel, 1)),
    );
    Image::from_layer(layer).write().to_file(&path).unwrap();
    let plane = read_plane(&path, &Channel::Luminance, Holds::Values).unwrap();
    assert_eq!((plane.width, plane.height), (8, 8));
    assert_eq!(plane.data[9], 9.0 / 64.0);
}
