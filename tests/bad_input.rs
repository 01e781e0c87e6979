//! Bad input, catalogued: every row is a command line (with the scene or spec files it
//! names) that must be refused with exit code 2 and exactly one line on stderr, the line
//! given here, and never a panic. Then the fuzzers' kept inputs (`fuzz/regressions/`) are
//! replayed through the same checks the fuzz targets make (`fuzz/checks.rs`).
//!
//! Each row would catch: a panic or a crash (exit code other than 2, `panicked` on
//! stderr), bad input accepted (exit 0 or 1), an error that is several lines, and an
//! error whose words differ from the row's or do not name the argument or field.

#[path = "../fuzz/checks.rs"]
mod checks;

use std::path::{Path, PathBuf};
use std::process::Command;

const MCLAB: &str = env!("CARGO_BIN_EXE_mclab");

/// A small valid scene: 8×8 pixels, a ground, a blocker and a disk light.
const SCENE: &str = r#"
[camera]
eye = [0.0, -4.0, 2.6]
look_at = [0.0, 0.0, 0.0]
fov_deg = 45.0
width = 8
height = 8

[[shape]]
name = "ground"
type = "rectangle"
center = [0.0, 0.0, 0.0]
edge_u = [40.0, 0.0, 0.0]
edge_v = [0.0, 40.0, 0.0]
material = { type = "diffuse", albedo = 0.5 }

[[shape]]
name = "light"
type = "disk"
center = [0.0, 0.0, 3.0]
normal = [0.0, 0.0, -1.0]
radius = 0.5
emission = 10.0
"#;

/// The camera alone, to which each bad scene adds one shape.
const CAMERA: &str = "[camera]\neye = [0.0, -4.0, 2.6]\nlook_at = [0.0, 0.0, 0.0]\n\
                      fov_deg = 45.0\nwidth = 8\nheight = 8\n";

/// The head every spec shares.
const SPEC_HEAD: &str =
    "name = \"bad\"\ntitle = \"Bad\"\nquestion = \"Is it refused?\"\nseed = 1\n";

/// A valid sweep, to which bad specs add or change one thing.
const SWEEP: &str = "[[sweep]]\ncase = \"sine\"\nestimators = \"uniform\"\nsamples = [64]\n";

/// The files the rows name, written into the scratch folder `{dir}`.
fn files() -> Vec<(&'static str, Vec<u8>)> {
    let scene = |shape: &str| format!("{CAMERA}\n[[shape]]\n{shape}").into_bytes();
    let spec = |body: &str| format!("{SPEC_HEAD}{body}").into_bytes();
    vec![
        ("scene.toml", SCENE.as_bytes().to_vec()),
        (
            "collinear.toml",
            scene(
                "name = \"t\"\ntype = \"triangle\"\n\
                 vertices = [[0.0, 0.0, 0.0], [1.0, 1.0, 1.0], [2.0, 2.0, 2.0]]\n",
            ),
        ),
        (
            "zero-normal.toml",
            scene(
                "name = \"d\"\ntype = \"disk\"\ncenter = [0.0, 0.0, 1.0]\n\
                 normal = [0.0, 0.0, 0.0]\nradius = 1.0\n",
            ),
        ),
        (
            "nan.toml",
            scene(
                "name = \"d\"\ntype = \"disk\"\ncenter = [0.0, 0.0, 1.0]\n\
                 normal = [0.0, 0.0, 1.0]\nradius = nan\n",
            ),
        ),
        (
            "inf.toml",
            scene("name = \"s\"\ntype = \"sphere\"\ncenter = [0.0, 0.0, inf]\nradius = 1.0\n"),
        ),
        (
            "zero-radius.toml",
            scene("name = \"s\"\ntype = \"sphere\"\ncenter = [0.0, 0.0, 0.0]\nradius = 0.0\n"),
        ),
        (
            "unknown-shape.toml",
            scene("name = \"c\"\ntype = \"cube\"\ncenter = [0.0, 0.0, 0.0]\n"),
        ),
        (
            "unknown-key.toml",
            scene(
                "name = \"s\"\ntype = \"sphere\"\ncenter = [0.0, 0.0, 0.0]\nradius = 1.0\n\
                 colour = \"red\"\n",
            ),
        ),
        (
            "wrong-type.toml",
            scene("name = \"s\"\ntype = \"sphere\"\ncenter = [0.0, 0.0, 0.0]\nradius = \"one\"\n"),
        ),
        (
            "short-vector.toml",
            scene("name = \"s\"\ntype = \"sphere\"\ncenter = [0.0, 0.0]\nradius = 1.0\n"),
        ),
        (
            "albedo.toml",
            scene(
                "name = \"s\"\ntype = \"sphere\"\ncenter = [0.0, 0.0, 0.0]\nradius = 1.0\n\
                 material = { type = \"diffuse\", albedo = 2.0 }\n",
            ),
        ),
        (
            "duplicate-name.toml",
            format!(
                "{CAMERA}\n[[shape]]\nname = \"s\"\ntype = \"sphere\"\ncenter = [0.0, 0.0, 0.0]\n\
                 radius = 1.0\n[[shape]]\nname = \"s\"\ntype = \"sphere\"\n\
                 center = [0.0, 0.0, 3.0]\nradius = 1.0\n"
            )
            .into_bytes(),
        ),
        (
            "point-light.toml",
            format!(
                "{CAMERA}\n[[light]]\ntype = \"point\"\nposition = [0.0, 0.0, 1.0]\n\
                 intensity = -1.0\n"
            )
            .into_bytes(),
        ),
        (
            "environment.toml",
            format!("{CAMERA}\n[environment]\nmap = \"missing.pfm\"\n").into_bytes(),
        ),
        (
            "truncated.toml",
            SCENE.as_bytes()[..SCENE.find("edge_v").unwrap() + 14].to_vec(),
        ),
        ("binary.toml", b"\xff\xfe\x00[camera]".to_vec()),
        ("empty.toml", Vec::new()),
        ("a-file", b"not a folder".to_vec()),
        ("spec-no-sweep.toml", spec("")),
        ("spec-empty-sweep.toml", spec("sweep = []\n")),
        ("spec-n0.toml", spec(&SWEEP.replace("[64]", "[0]"))),
        (
            "spec-unknown-key.toml",
            spec(&format!("{SWEEP}colour = 1\n")),
        ),
        (
            "spec-wrong-type.toml",
            spec(&SWEEP.replace("[64]", "[\"many\"]")),
        ),
        (
            "spec-nan.toml",
            spec(&format!("{SWEEP}params = {{ a = nan }}\n")),
        ),
        (
            "spec-log0.toml",
            spec(&format!(
                "{SWEEP}params = {{ a = {{ log_from = 0, log_to = 1, points = 3 }} }}\n"
            )),
        ),
        (
            "spec-huge-points.toml",
            spec(&format!(
                "{SWEEP}params = {{ a = {{ from = 0, to = 1, points = 1000000000 }} }}\n"
            )),
        ),
        (
            "spec-too-many-cells.toml",
            spec(&format!(
                "{SWEEP}params = {{ a = {{ from = 0, to = 1, points = 10000 }}, \
                 b = {{ from = 0, to = 1, points = 10000 }} }}\n"
            )),
        ),
        (
            "spec-point-set.toml",
            spec(&format!("{SWEEP}points = [\"halton\"]\n")),
        ),
        (
            "spec-repetitions.toml",
            spec(&format!("repetitions = 0\n{SWEEP}")),
        ),
        (
            "spec-name.toml",
            format!("{}{SWEEP}", SPEC_HEAD.replace("\"bad\"", "\"Bad Name\"")).into_bytes(),
        ),
        (
            "spec-duplicate-key.toml",
            spec(&format!("seed = 2\n{SWEEP}")),
        ),
        (
            "spec-truncated.toml",
            b"name = \"bad\"\ntitle = \"Ba".to_vec(),
        ),
        ("spec-ok.toml", spec(SWEEP)),
        ("part-1.json", part("aaaa", 7, 1, 2, "[{\"unit\":0}]")),
        ("part-2.json", part("aaaa", 7, 2, 2, "[{\"unit\":1}]")),
        ("part-s8.json", part("aaaa", 7 + 1, 2, 2, "[{\"unit\":1}]")),
        ("part-b.json", part("bbbb", 7, 2, 2, "[{\"unit\":1}]")),
        ("part-n3.json", part("aaaa", 7, 2, 3, "[{\"unit\":1}]")),
        (
            "part-v3.json",
            String::from_utf8(part("aaaa", 7, 2, 2, "[{\"unit\":1}]"))
                .unwrap()
                .replace("\"version\":2", "\"version\":3")
                .into_bytes(),
        ),
        (
            "part-v1.json",
            b"{\"format\":\"mclab-part\",\"version\":1,\"kind\":\"run\",\"units\":[{\"unit\":1}]}"
                .to_vec(),
        ),
        (
            "part-cut.json",
            part("aaaa", 7, 2, 2, "[{\"unit\":1}]")[..60].to_vec(),
        ),
        ("part-empty.json", Vec::new()),
        ("not-part.json", b"{\"format\": \"csv\"}\n".to_vec()),
        // Render parts of a 2x1 image at 32 spp: one tile, two batches, two units.
        ("rp-1.json", render_part(1, 2, 2, &[0], 1)),
        ("rp-2.json", render_part(2, 2, 2, &[1], 1)),
        // Shard 2/2 holding unit 0, which is shard 1/2's.
        ("rp-overlap.json", render_part(2, 2, 2, &[0], 1)),
        // Shard 2/2 with a second unit line, and its end line counting one unit.
        ("rp-extra.json", render_part(2, 2, 2, &[1, 3], 1)),
        // Shard 2/2 whose end line claims two units.
        ("rp-end.json", render_part(2, 2, 2, &[1], 2)),
        // A set claiming four units of a run that has two.
        ("rp4-1.json", render_part(1, 2, 4, &[0, 2], 2)),
        ("rp4-2.json", render_part(2, 2, 4, &[1, 3], 2)),
        (
            "rp-altered.json",
            String::from_utf8(render_part(2, 2, 2, &[1], 1))
                .unwrap()
                .replacen("\"rays\":1", "\"rays\":2", 1)
                .into_bytes(),
        ),
    ]
}

/// Part format lines: `header` (a JSON object), the `units` (JSON objects), and the end
/// line with `end_units` and the FNV-1a hash of the lines before it, as a shard writes it.
fn part_lines(header: &str, units: &[String], end_units: u64) -> Vec<u8> {
    let mut body = format!("{header}\n");
    for u in units {
        body.push_str(u);
        body.push('\n');
    }
    let mut h = mclab::shard::part::Fnv::default();
    h.bytes(body.as_bytes());
    body.push_str(&format!(
        "{{\"end\":\"mclab-part\",\"units\":{end_units},\"fnv\":\"{}\"}}\n",
        h.hex()
    ));
    body.into_bytes()
}

/// A hand-made part of a two-unit run (identity `id`), shard `i/n`, with `units` (a JSON
/// array): enough for every check `mclab merge` makes before it rebuilds the run.
fn part(id: &str, seed: u64, i: u64, n: u64, units: &str) -> Vec<u8> {
    let header = format!(
        "{{\"format\":\"mclab-part\",\"version\":2,\"kind\":\"run\",\"identity\":\"{id}\",\
         \"name\":\"x\",\"seed\":{seed},\"shard\":[{i},{n}],\"units_total\":2,\
         \"moments_fields\":[\"n\",\"mean\",\"mean_lo\",\"m2\",\"m3\",\"m4\",\"nonzero\",\"max_abs\"],\
         \"run\":{{}}}}"
    );
    let units: Vec<serde_json::Value> = serde_json::from_str(units).unwrap();
    let lines: Vec<String> = units.iter().map(|u| u.to_string()).collect();
    let n_units = lines.len() as u64;
    part_lines(&header, &lines, n_units)
}

/// A hand-made part of a 2x1 render at 32 spp (identity `cccc`), shard `i/n`, claiming
/// `total` units, holding the units `units` (tile `u / 2`, batch `u mod 2`, each pixel the
/// moments of 16 values of 1), its end line counting `end_units`.
fn render_part(i: u64, n: u64, total: u64, units: &[u64], end_units: u64) -> Vec<u8> {
    let header = format!(
        "{{\"format\":\"mclab-part\",\"version\":2,\"kind\":\"render\",\"identity\":\"cccc\",\
         \"name\":\"s.toml\",\"seed\":7,\"shard\":[{i},{n}],\"units_total\":{total},\
         \"moments_fields\":[\"n\",\"mean\",\"mean_lo\",\"m2\",\"m3\",\"m4\",\"nonzero\",\"max_abs\"],\
         \"run\":{{\"scene\":\"s.toml\",\"integrator\":\"mis\",\"width\":2,\"height\":1,\"spp\":32,\"spp_batch\":16}}}}"
    );
    let px = "[16,\"3ff0000000000000\",\"0000000000000000\",\"0000000000000000\",\"0000000000000000\",\"0000000000000000\",16,\"3ff0000000000000\"]";
    let lines: Vec<String> = units
        .iter()
        .map(|u| {
            format!(
                "{{\"unit\":{u},\"tile\":{},\"batch\":{},\"rays\":1,\"seconds\":0.0,\"pixels\":[{px},{px}]}}",
                u / 2,
                u % 2
            )
        })
        .collect();
    part_lines(&header, &lines, end_units)
}

/// One bad input: the arguments after `mclab` and the exact line on stderr, both with
/// `{dir}` standing for the scratch folder.
struct Bad {
    args: &'static [&'static str],
    stderr: &'static str,
}

const fn bad(args: &'static [&'static str], stderr: &'static str) -> Bad {
    Bad { args, stderr }
}

/// Every warp name, as the unknown-name error lists them.
const WARP_NAMES: &str = "uniform-disk-polar, uniform-disk-concentric, uniform-disk-area, \
    uniform-sphere, uniform-sphere-area, uniform-hemisphere, cosine-hemisphere, \
    cosine-hemisphere-inversion, cosine-power-lobe, uniform-cone, uniform-triangle, \
    uniform-rectangle, sphere-solid-angle, spherical-triangle, spherical-rectangle, linear, \
    tent, exponential, tabulated-1d, tabulated-2d, alias";

/// `mclab render SCENE` with a valid integrator, spp and output, then more arguments.
macro_rules! render {
    ($scene:literal $(, $arg:literal)*) => {
        &["render", concat!("{dir}/", $scene), "--integrator", "mis", "--spp", "1",
          "--out", "{dir}/out.pfm" $(, $arg)*]
    };
}

/// `mclab sample WARP -n 10 --seed 1`, then more arguments.
macro_rules! sample {
    ($warp:literal $(, $arg:literal)*) => {
        &["sample", $warp, "-n", "10", "--seed", "1" $(, $arg)*]
    };
}

const TABLE: &[Bad] = &[
    // ---- the command line: names, numbers, counts ----
    bad(
        &[],
        "a subcommand is required: one of list, sample, warp-test, render, run, report, estimate, merge, check-values, compare, check-samples (see mclab --help)",
    ),
    bad(&["frobnicate"], "unrecognized subcommand 'frobnicate'"),
    bad(&["list", "--bogus"], "unexpected argument '--bogus' found"),
    bad(
        &["sample"],
        "the following required arguments were not provided: -n <N> --seed <SEED> <WARP>",
    ),
    bad(
        &["warp-test"],
        "the following required arguments were not provided: <WARP>",
    ),
    bad(sample!("nope"), "WARP: must be one of: {warps}, got 'nope'"),
    bad(
        &["warp-test", "nope"],
        "WARP: must be one of: {warps}, got 'nope'",
    ),
    bad(
        sample!("uniform-disk-polar", "--sed", "3"),
        "unexpected argument '--sed' found tip: a similar argument exists: '--seed'",
    ),
    bad(
        &["sample", "uniform-disk-polar", "-n", "abc", "--seed", "1"],
        "invalid value 'abc' for '-n <N>': invalid digit found in string",
    ),
    bad(
        &["sample", "uniform-disk-polar", "-n", "-5", "--seed", "1"],
        "unexpected argument '-5' found tip: to pass '-5' as a value, use '-- -5'",
    ),
    bad(
        &["sample", "uniform-disk-polar", "-n", "0", "--seed", "1"],
        "-n: must be an integer in [1, 100000000], got 0",
    ),
    bad(
        &[
            "sample",
            "uniform-disk-polar",
            "-n",
            "99999999999",
            "--seed",
            "1",
        ],
        "-n: must be an integer in [1, 100000000], got 99999999999",
    ),
    bad(
        &[
            "sample",
            "uniform-disk-polar",
            "-n",
            "99999999999999999999999",
            "--seed",
            "1",
        ],
        "invalid value '99999999999999999999999' for '-n <N>': number too large to fit in target type",
    ),
    bad(
        sample!("uniform-disk-polar", "--seed", "2"),
        "the argument '--seed <SEED>' cannot be used multiple times",
    ),
    bad(
        &["warp-test", "uniform-sphere", "--samples", "0"],
        "--samples: must be an integer in [100, 100000000], got 0",
    ),
    bad(
        &["warp-test", "uniform-sphere", "--samples", "2000000000"],
        "--samples: must be an integer in [100, 100000000], got 2000000000",
    ),
    // ---- --param: syntax, NaN and Inf, signs, sizes, unknown keys ----
    bad(
        sample!("uniform-disk-polar", "--param", "radius"),
        "--param: must be key=value, got 'radius'",
    ),
    bad(
        sample!("uniform-disk-polar", "--param", "=1"),
        "--param: must be key=value with a non-empty key, got '=1'",
    ),
    bad(
        sample!(
            "uniform-disk-polar",
            "--param",
            "radius=1",
            "--param",
            "radius=2"
        ),
        "--param radius: must be given once, got it twice",
    ),
    bad(
        sample!("uniform-disk-polar", "--param", "radius=nan"),
        "--param radius: must be a finite number, got 'nan'",
    ),
    bad(
        sample!("uniform-disk-polar", "--param", "radius=inf"),
        "--param radius: must be a finite number, got 'inf'",
    ),
    bad(
        sample!("uniform-disk-polar", "--param", "radius=1e999"),
        "--param radius: must be a finite number, got '1e999'",
    ),
    bad(
        sample!("uniform-disk-polar", "--param", "radius=big"),
        "--param radius: must be a finite number, got 'big'",
    ),
    bad(
        sample!("uniform-disk-polar", "--param", "radius=-1"),
        "--param radius: must be finite and > 0, got -1",
    ),
    bad(
        sample!("uniform-disk-polar", "--param", "radius=0"),
        "--param radius: must be finite and > 0, got 0",
    ),
    bad(
        sample!("uniform-disk-polar", "--param", "colour=red"),
        "--param colour: must be one of: radius, got 'colour'",
    ),
    bad(
        sample!("uniform-sphere", "--param", "radius=1"),
        "--param radius: must be none (this takes no parameters), got 'radius'",
    ),
    bad(
        sample!("uniform-disk-area", "--param", "normal=0,0,0"),
        "--param normal: must be a non-zero vector, got 0,0,0",
    ),
    bad(
        sample!("uniform-disk-area", "--param", "normal=0,0"),
        "--param normal: must be three comma-separated numbers x,y,z, got '0,0'",
    ),
    bad(
        sample!("uniform-triangle", "--param", "vertices=0,0,0;1,1,1;2,2,2"),
        "--param vertices: must be non-degenerate (edges not parallel: |e1×e2| > 0.000000000001·|e1|·|e2|, finite), got edges 1,1,1 and 2,2,2",
    ),
    bad(
        sample!("uniform-triangle", "--param", "vertices=0,0,0;1,1,1"),
        "--param vertices: must be exactly three points x,y,z;x,y,z;x,y,z, got 2 points",
    ),
    bad(
        sample!("uniform-rectangle", "--param", "edge_v=2,0,0"),
        "--param edge_u, edge_v: must be non-degenerate (edges not parallel: |e1×e2| > 0.000000000001·|e1|·|e2|, finite), got edges 1,0,0 and 2,0,0",
    ),
    bad(
        sample!("uniform-cone", "--param", "cos_theta_max=1"),
        "--param cos_theta_max: must be in [-1, 0.99999999999999], got 1",
    ),
    bad(
        sample!("sphere-solid-angle", "--param", "radius=3"),
        "--param radius: must be < |center| = 2 (the origin outside the sphere), got 3",
    ),
    bad(
        sample!(
            "spherical-triangle",
            "--param",
            "vertices=1,0,0;2,0,0;3,0,0"
        ),
        "--param vertices: must be a non-degenerate triangle (not collinear), got 1,0,0;2,0,0;3,0,0",
    ),
    bad(
        sample!("spherical-rectangle", "--param", "center=0,0,0"),
        "--param center: must be off the plane through the origin spanned by edge_u and edge_v, got 0,0,0",
    ),
    bad(
        sample!("spherical-rectangle", "--param", "edge_v=1,0,0"),
        "--param edge_v: must be orthogonal to edge_u (relative 1e-9), got 1,0,0",
    ),
    bad(
        sample!("linear", "--param", "a=0", "--param", "b=0"),
        "--param b: must be > 0 when a = 0, got 0",
    ),
    bad(
        sample!("tabulated-1d", "--param", "min=1", "--param", "max=0"),
        "--param max: must be finite and > min = 1, got 0",
    ),
    bad(
        sample!("tabulated-2d", "--param", "nu=2.5"),
        "--param nu: must be an integer in [1, 1000000], got 2.5",
    ),
    bad(
        sample!("tabulated-2d", "--param", "nu=2"),
        "--param values: must be nu·nv = 2·3 values, got 12 values",
    ),
    bad(
        sample!("alias", "--param", "weights=-1,2"),
        "--param weights[0]: must be finite and >= 0, got -1",
    ),
    bad(
        sample!("alias", "--param", "weights=0,0"),
        "--param weights: must be not all zero, got 2 zeros",
    ),
    bad(
        sample!("alias", "--param", "weights="),
        "--param weights: must be a finite number, got ''",
    ),
    bad(
        sample!("cosine-power-lobe", "--param", "exponent=1e9"),
        "--param exponent: must be in [0, 10000], got 1000000000",
    ),
    // ---- estimate: names, counts, degenerate geometry ----
    bad(
        &["estimate", "nope", "--estimator", "all", "--samples", "100"],
        "CASE: must be one of: disk, sphere, polygon, sky, cosine-power, power, sine, bump, exp, step, square, got 'nope'",
    ),
    bad(
        &[
            "estimate",
            "disk",
            "--estimator",
            "nope",
            "--samples",
            "100",
        ],
        "--estimator: must be one of: uniform-hemisphere, cosine-hemisphere, light-area, light-solid-angle, mis-balance, mis-power, mis-one-sample, cosine-power-lobe, uniform, linear, tent, exponential, tabulated, ideal, all, got 'nope'",
    ),
    bad(
        &[
            "estimate",
            "disk",
            "--estimator",
            "light-area",
            "--points",
            "halton",
            "--samples",
            "100",
        ],
        "--points: must be one of: independent, stratified, sobol, stratified-run, sobol-run, got 'halton'",
    ),
    bad(
        &[
            "estimate",
            "disk",
            "--estimator",
            "light-area",
            "--samples",
            "0",
        ],
        "--samples: must be an integer in [1, 10000000000], got 0",
    ),
    bad(
        &[
            "estimate",
            "disk",
            "--estimator",
            "light-area",
            "--samples",
            "99999999999999",
        ],
        "--samples: must be an integer in [1, 10000000000], got 99999999999999",
    ),
    bad(
        &[
            "estimate",
            "disk",
            "--estimator",
            "light-area",
            "--samples",
            "100",
            "--param",
            "center=0,0,0.1",
            "--param",
            "normal=1,0,0",
            "--param",
            "radius=1",
        ],
        "--param center: must be off the disk's plane (the origin lies in it) for a disk reaching the receiver's horizon (n·c − r·|n×m| <= 0), got 0,0,0.1",
    ),
    bad(
        &[
            "estimate",
            "disk",
            "--estimator",
            "light-area",
            "--samples",
            "100",
            "--param",
            "normal=0,0,0",
        ],
        "--param normal: must be a non-zero vector, got 0,0,0",
    ),
    bad(
        &[
            "estimate",
            "polygon",
            "--estimator",
            "light-area",
            "--samples",
            "100",
            "--param",
            "vertices=0,0,1;1,1,1;2,2,1",
        ],
        "--param vertices: must be a non-degenerate polygon (non-zero area), got area 0",
    ),
    bad(
        &[
            "estimate",
            "sphere",
            "--estimator",
            "light-area",
            "--samples",
            "100",
            "--param",
            "radius=nan",
        ],
        "--param radius: must be a finite number, got 'nan'",
    ),
    bad(
        &[
            "estimate",
            "power",
            "--estimator",
            "uniform",
            "--samples",
            "100",
            "--param",
            "a=-5",
        ],
        "--param a: must be finite and > -1 (the integral diverges otherwise), got -5",
    ),
    // ---- output that cannot be written ----
    bad(
        sample!("uniform-disk-polar", "--out", "{dir}/missing/x.csv"),
        "--out {dir}/missing/x.csv: cannot write (No such file or directory (os error 2))",
    ),
    bad(
        sample!("uniform-disk-polar", "--out", "{dir}/a-file/x.csv"),
        "--out {dir}/a-file/x.csv: cannot write (Not a directory (os error 20))",
    ),
    bad(
        &[
            "warp-test",
            "uniform-sphere",
            "--samples",
            "1000",
            "--plot",
            "{dir}/missing/x.svg",
        ],
        "--plot {dir}/missing/x.svg: cannot write (No such file or directory (os error 2))",
    ),
    bad(
        render!("scene.toml", "--out", "{dir}/missing/o.pfm"),
        "the argument '--out <OUT>' cannot be used multiple times",
    ),
    bad(
        &[
            "render",
            "{dir}/scene.toml",
            "--integrator",
            "mis",
            "--spp",
            "1",
            "--out",
            "{dir}/missing/o.pfm",
        ],
        "--out: must be in an existing directory, got {dir}/missing/o.pfm",
    ),
    bad(
        &[
            "render",
            "{dir}/scene.toml",
            "--integrator",
            "mis",
            "--spp",
            "1",
            "--out",
            "{dir}/a-file/o.pfm",
        ],
        "--out: must be in an existing directory, got {dir}/a-file/o.pfm",
    ),
    bad(
        &[
            "render",
            "{dir}/scene.toml",
            "--integrator",
            "mis",
            "--spp",
            "1",
            "--out",
            "/proc/o.pfm",
        ],
        "--out: must be writable, got /proc/o.pfm (No such file or directory (os error 2))",
    ),
    bad(
        &["run", "{dir}/spec-ok.toml", "--out", "{dir}/a-file/sub"],
        "--out: {dir}/a-file/sub: File exists (os error 17)",
    ),
    bad(
        &["run", "{dir}/spec-ok.toml", "--out", "/proc/sub"],
        "--out: /proc/sub: No such file or directory (os error 2)",
    ),
    bad(
        &[
            "render",
            "{dir}/scene.toml",
            "--integrator",
            "mis",
            "--spp",
            "1",
            "--out",
            "{dir}/o.png",
        ],
        "--out: must end in .exr or .pfm, got {dir}/o.png",
    ),
    // ---- sharding: --shard forms, merge refusals (docs/distributed.md) ----
    bad(
        &["run", "{dir}/spec-ok.toml", "--shard", "0/0"],
        "--shard: must be i/n with integers 1 <= i <= n <= 1048576, got '0/0'",
    ),
    bad(
        &["run", "{dir}/spec-ok.toml", "--shard", "3/2"],
        "--shard: must be i/n with integers 1 <= i <= n <= 1048576, got '3/2'",
    ),
    bad(
        &["run", "{dir}/spec-ok.toml", "--shard", "1/0"],
        "--shard: must be i/n with integers 1 <= i <= n <= 1048576, got '1/0'",
    ),
    bad(
        &["run", "{dir}/spec-ok.toml", "--shard", "a/b"],
        "--shard: must be i/n with integers 1 <= i <= n <= 1048576, got 'a/b'",
    ),
    bad(
        &["run", "{dir}/spec-ok.toml", "--shard", "1"],
        "--shard: must be i/n with integers 1 <= i <= n <= 1048576, got '1'",
    ),
    bad(
        &[
            "run",
            "{dir}/spec-ok.toml",
            "--shard",
            "1/2",
            "--out",
            "{dir}/a-file",
        ],
        "--out: must be a writable folder, got {dir}/a-file (File exists (os error 17))",
    ),
    bad(
        render!("scene.toml", "--shard", "0/0"),
        "--shard: must be i/n with integers 1 <= i <= n <= 1048576, got '0/0'",
    ),
    bad(
        render!("scene.toml", "--shard", "2/1"),
        "--shard: must be i/n with integers 1 <= i <= n <= 1048576, got '2/1'",
    ),
    bad(
        render!("scene.toml", "--shard", "1"),
        "--shard: must be i/n with integers 1 <= i <= n <= 1048576, got '1'",
    ),
    bad(
        &["merge", "{dir}/part-1.json", "--out", "{dir}/m"],
        "part 2/2 missing",
    ),
    bad(
        &[
            "merge",
            "{dir}/part-1.json",
            "{dir}/part-1.json",
            "--out",
            "{dir}/m",
        ],
        "shard 1/2 given twice ({dir}/part-1.json, {dir}/part-1.json)",
    ),
    bad(
        &[
            "merge",
            "{dir}/part-1.json",
            "{dir}/part-s8.json",
            "--out",
            "{dir}/m",
        ],
        "{dir}/part-s8.json: seed 8, but {dir}/part-1.json has seed 7: parts of different runs",
    ),
    bad(
        &[
            "merge",
            "{dir}/part-1.json",
            "{dir}/part-b.json",
            "--out",
            "{dir}/m",
        ],
        "{dir}/part-b.json: another spec than {dir}/part-1.json (x bbbb vs x aaaa): parts of different runs",
    ),
    bad(
        &[
            "merge",
            "{dir}/part-1.json",
            "{dir}/part-n3.json",
            "--out",
            "{dir}/m",
        ],
        "{dir}/part-n3.json: shard 2/3, but {dir}/part-1.json is shard 1/2: parts of different shard counts",
    ),
    bad(
        &[
            "merge",
            "{dir}/part-1.json",
            "{dir}/part-v3.json",
            "--out",
            "{dir}/m",
        ],
        "{dir}/part-v3.json: part format version 3, this mclab reads version 2 only",
    ),
    bad(
        &[
            "merge",
            "{dir}/part-1.json",
            "{dir}/part-v1.json",
            "--out",
            "{dir}/m",
        ],
        "{dir}/part-v1.json: part format version 1, this mclab reads version 2 only",
    ),
    bad(
        &[
            "merge",
            "{dir}/part-1.json",
            "{dir}/part-cut.json",
            "--out",
            "{dir}/m",
        ],
        "{dir}/part-cut.json: not a complete mclab part (unreadable or truncated: EOF while parsing a string at line 1 column 60)",
    ),
    bad(
        &["merge", "{dir}/part-empty.json", "--out", "{dir}/m"],
        "{dir}/part-empty.json: not a complete mclab part (an empty file)",
    ),
    bad(
        &[
            "merge",
            "{dir}/rp-1.json",
            "{dir}/rp-overlap.json",
            "--out",
            "{dir}/m.pfm",
        ],
        "{dir}/rp-overlap.json: unit: must be 1 (shard 2/2 holds the units u with u mod 2 = 1, in order), got 0",
    ),
    bad(
        &[
            "merge",
            "{dir}/rp-1.json",
            "{dir}/rp-extra.json",
            "--out",
            "{dir}/m.pfm",
        ],
        "{dir}/rp-extra.json: units: must be shard 2/2's 1 units of 2 (u mod 2 = 1), got more (a unit line after the last)",
    ),
    bad(
        &[
            "merge",
            "{dir}/rp-1.json",
            "{dir}/rp-end.json",
            "--out",
            "{dir}/m.pfm",
        ],
        "{dir}/rp-end.json: units: must be 1 (its shard's units), got 2 in its end line",
    ),
    bad(
        &[
            "merge",
            "{dir}/rp4-1.json",
            "{dir}/rp4-2.json",
            "--out",
            "{dir}/m.pfm",
        ],
        "{dir}/rp4-1.json: units_total: must be the units of 2x1 pixels at 32 spp (1 tiles x 2 batches), got 4",
    ),
    bad(
        &[
            "merge",
            "{dir}/rp-1.json",
            "{dir}/rp-altered.json",
            "--out",
            "{dir}/m.pfm",
        ],
        "{dir}/rp-altered.json: fnv: must be the hash of the part's lines (b467ab9a96ad2526), got d273ab623d49c871: the part was changed after it was written",
    ),
    bad(
        &[
            "merge",
            "{dir}/rp-1.json",
            "{dir}/part-2.json",
            "--out",
            "{dir}/m.pfm",
        ],
        "{dir}/part-2.json: a run part, but {dir}/rp-1.json is a render part",
    ),
    bad(
        &[
            "merge",
            "{dir}/rp-1.json",
            "{dir}/rp-2.json",
            "--out",
            "{dir}/m.pfm",
            "--region",
            "0,0,3,1",
        ],
        "--region: must be x0,y0,x1,y1 with 0 <= x0 < x1 <= 2 and 0 <= y0 < y1 <= 1, got 0,0,3,1",
    ),
    bad(
        &[
            "merge",
            "{dir}/rp-1.json",
            "{dir}/rp-2.json",
            "--out",
            "{dir}/m.pfm",
            "--region",
            "0,0,1",
        ],
        "--region: must be x0,y0,x1,y1 with 0 <= x0 < x1 <= 2 and 0 <= y0 < y1 <= 1, got 0,0,1",
    ),
    bad(
        &[
            "merge",
            "{dir}/part-1.json",
            "{dir}/part-2.json",
            "--out",
            "{dir}/m",
            "--region",
            "0,0,1,1",
        ],
        "--region: must be given with render parts only, got 0,0,1,1 with run parts ({dir}/part-1.json is a part of mclab run)",
    ),
    bad(
        &["merge", "{dir}/not-part.json", "--out", "{dir}/m"],
        "{dir}/not-part.json: not an mclab part (no \"format\": \"mclab-part\")",
    ),
    bad(
        &["merge", "{dir}/missing.json", "--out", "{dir}/m"],
        "{dir}/missing.json: cannot read part: No such file or directory (os error 2)",
    ),
    bad(
        &[
            "merge",
            "{dir}/part-1.json",
            "{dir}/part-2.json",
            "--out",
            "{dir}/m",
        ],
        "{dir}/part-1.json: no spec text in its run header",
    ),
    bad(
        &["merge", "--out", "{dir}/m"],
        "the following required arguments were not provided: <PARTS>...",
    ),
    bad(
        &["merge", "{dir}/part-1.json"],
        "the following required arguments were not provided: --out <OUT>",
    ),
    // ---- render: arguments ----
    bad(
        &[
            "render",
            "{dir}/scene.toml",
            "--integrator",
            "foo",
            "--spp",
            "1",
            "--out",
            "{dir}/o.pfm",
        ],
        "--integrator: must be one of hemisphere, bsdf, light, nee, mis, got foo",
    ),
    bad(
        &[
            "render",
            "{dir}/scene.toml",
            "--integrator",
            "mis",
            "--spp",
            "0",
            "--out",
            "{dir}/o.pfm",
        ],
        "--spp: must be an integer in [1, 2^53], got 0",
    ),
    bad(
        &[
            "render",
            "{dir}/scene.toml",
            "--integrator",
            "mis",
            "--spp",
            "99999999999999999999999",
            "--out",
            "{dir}/o.pfm",
        ],
        "--spp: must be an integer in [1, 2^53], got 99999999999999999999999",
    ),
    bad(
        &[
            "render",
            "{dir}/scene.toml",
            "--integrator",
            "mis",
            "--spp",
            "18446744073709551615",
            "--out",
            "{dir}/o.pfm",
        ],
        "--spp: must be an integer in [1, 2^53], got 18446744073709551615",
    ),
    bad(
        render!("scene.toml", "--seed", "x"),
        "--seed: must be an integer in [0, 2^64), got x",
    ),
    bad(
        render!("scene.toml", "--region", "0,0,0,0"),
        "--region: must be x0,y0,x1,y1 with 0 <= x0 < x1 <= 8 and 0 <= y0 < y1 <= 8, got 0,0,0,0",
    ),
    bad(
        render!("scene.toml", "--region", "0,0,9,9"),
        "--region: must be x0,y0,x1,y1 with 0 <= x0 < x1 <= 8 and 0 <= y0 < y1 <= 8, got 0,0,9,9",
    ),
    // ---- render: --set overrides ----
    bad(
        render!("scene.toml", "--set", "light.radius=nan"),
        "light.radius: must be finite and > 0, got NaN",
    ),
    bad(
        render!("scene.toml", "--set", "light.radius=inf"),
        "light.radius: must be finite and > 0, got inf",
    ),
    bad(
        render!("scene.toml", "--set", "light.radius=-1"),
        "light.radius: must be finite and > 0, got -1",
    ),
    bad(
        render!("scene.toml", "--set", "light.normal=0,0,0"),
        "light.normal: must be a non-zero vector, got 0,0,0",
    ),
    bad(
        render!("scene.toml", "--set", "light.colour=1"),
        "light.colour: unknown field (expected one of `name`, `type`, `center`, `radius`, `normal`, `edge_u`, `edge_v`, `vertices`, `emission`, `reverse_orientation`, `material`)",
    ),
    bad(
        render!("scene.toml", "--set", "light.radius"),
        "--set: must be path=value (e.g. light.radius=0.05), got light.radius",
    ),
    bad(
        render!("scene.toml", "--set", "nothing.radius=1"),
        "--set nothing.radius: must start with camera, integrator, environment or a shape or light name (ground, light), got nothing",
    ),
    bad(
        render!("scene.toml", "--set", "camera.width=0"),
        "camera.width: must be in [1, 16384], got 0",
    ),
    bad(
        render!("scene.toml", "--set", "camera.width=-3"),
        "camera.width: invalid value: integer `-3`, expected u32",
    ),
    bad(
        render!("scene.toml", "--set", "camera.width=\"wide\""),
        "camera.width: invalid type: string \"wide\", expected u32",
    ),
    bad(
        render!("scene.toml", "--set", "camera.fov_deg=180"),
        "camera.fov_deg: must be in (0, 180), got 180",
    ),
    bad(
        render!("scene.toml", "--set", "camera.look_at=0,-4,2.6"),
        "camera.look_at: must be a point different from eye, got eye",
    ),
    bad(
        render!("scene.toml", "--set", "camera.up=0,0,0"),
        "camera.up: must be a non-zero vector, got 0,0,0",
    ),
    bad(
        render!("scene.toml", "--set", "ground.edge_v=40,0,0"),
        "ground.edge_v: must be non-zero and not parallel to edge_u, got 40,0,0",
    ),
    bad(
        render!("scene.toml", "--set", "integrator.max_depth=0"),
        "integrator.max_depth: must be in [1, 1000000], got 0",
    ),
    // ---- scene files ----
    bad(
        render!("missing.toml"),
        "{dir}/missing.toml: cannot read: No such file or directory (os error 2)",
    ),
    bad(
        &[
            "render",
            "{dir}",
            "--integrator",
            "mis",
            "--spp",
            "1",
            "--out",
            "{dir}/o.pfm",
        ],
        "{dir}: cannot read: Is a directory (os error 21)",
    ),
    bad(
        render!("binary.toml"),
        "{dir}/binary.toml: cannot read: stream did not contain valid UTF-8",
    ),
    bad(
        render!("truncated.toml"),
        "{dir}/truncated.toml: line 14: unclosed array, expected `]`",
    ),
    bad(render!("empty.toml"), "camera: must be given, got nothing"),
    bad(
        render!("collinear.toml"),
        "t.vertices: must be three non-collinear points, got 0,0,0",
    ),
    bad(
        render!("zero-normal.toml"),
        "d.normal: must be a non-zero vector, got 0,0,0",
    ),
    bad(
        render!("nan.toml"),
        "d.radius: must be finite and > 0, got NaN",
    ),
    bad(
        render!("inf.toml"),
        "s.center: must be a vector of finite numbers, got 0,0,inf",
    ),
    bad(
        render!("zero-radius.toml"),
        "s.radius: must be finite and > 0, got 0",
    ),
    bad(
        render!("unknown-shape.toml"),
        "c.type: unknown variant `cube`, expected one of `sphere`, `disk`, `rectangle`, `triangle`",
    ),
    bad(
        render!("unknown-key.toml"),
        "s.colour: unknown field (expected one of `name`, `type`, `center`, `radius`, `normal`, `edge_u`, `edge_v`, `vertices`, `emission`, `reverse_orientation`, `material`)",
    ),
    bad(
        render!("wrong-type.toml"),
        "s.radius: invalid type: string \"one\", expected f64",
    ),
    bad(
        render!("short-vector.toml"),
        "s.center: invalid length 2, expected an array of length 3",
    ),
    bad(
        render!("albedo.toml"),
        "s.material.albedo: must be in [0, 1], got 2",
    ),
    bad(
        render!("duplicate-name.toml"),
        "s.name: must be unique, got s twice",
    ),
    bad(
        render!("point-light.toml"),
        "light[0].intensity: must be finite, >= 0 and <= 1e12, got -1",
    ),
    bad(
        render!("scene.toml", "--set", "light.emission=1e308"),
        "light.emission: must be finite, >= 0 and <= 1e12, got 1e308",
    ),
    bad(
        render!("environment.toml"),
        "environment.map: must be a readable PFM file, got missing.pfm (No such file or directory (os error 2))",
    ),
    // ---- experiment specs ----
    bad(
        &["run", "{dir}/missing.toml"],
        "{dir}/missing.toml: must be a readable TOML file, got No such file or directory (os error 2)",
    ),
    bad(
        &["run", "{dir}/binary.toml"],
        "{dir}/binary.toml: must be a readable TOML file, got stream did not contain valid UTF-8",
    ),
    bad(
        &["run", "{dir}/spec-truncated.toml"],
        "{dir}/spec-truncated.toml: title (line 2): must be of the documented form (docs/experiments.md), got invalid basic string, expected `\"`",
    ),
    bad(
        &["run", "{dir}/spec-no-sweep.toml"],
        "{dir}/spec-no-sweep.toml: sweep: must be given (docs/experiments.md), got nothing",
    ),
    bad(
        &["run", "{dir}/spec-empty-sweep.toml"],
        "{dir}/spec-empty-sweep.toml: sweep: must be at least one [[sweep]], got none",
    ),
    bad(
        &["run", "{dir}/spec-n0.toml"],
        "{dir}/spec-n0.toml: sweep[0].samples[0]: must be >= 1, got 0",
    ),
    bad(
        &["run", "{dir}/spec-unknown-key.toml"],
        "{dir}/spec-unknown-key.toml: sweep[0].colour (line 9): must be of the documented form (docs/experiments.md), got unknown field `colour`, expected one of `kind`, `case`, `scene`, `params`, `estimators`, `integrators`, `points`, `samples`, `spp`, `regions`",
    ),
    bad(
        &["run", "{dir}/spec-wrong-type.toml"],
        "{dir}/spec-wrong-type.toml: sweep[0].samples (line 8): must be a value or a list of values of the documented type, got something else",
    ),
    bad(
        &["run", "{dir}/spec-nan.toml"],
        "{dir}/spec-nan.toml: sweep[0].params.a.value: must be a finite number, got NaN",
    ),
    bad(
        &["run", "{dir}/spec-log0.toml"],
        "{dir}/spec-log0.toml: sweep[0].params.a.log_from: must be finite and > 0, got 0",
    ),
    bad(
        &["run", "{dir}/spec-huge-points.toml"],
        "{dir}/spec-huge-points.toml: sweep[0].params.a.points: must be in [1, 10000], got 1000000000",
    ),
    bad(
        &["run", "{dir}/spec-too-many-cells.toml"],
        "{dir}/spec-too-many-cells.toml: sweep: must be at most 1000000 cells in all, got 100000000 cells",
    ),
    bad(
        &["run", "{dir}/spec-point-set.toml"],
        "{dir}/spec-point-set.toml: sweep[0].points[0]: must be one of: independent, stratified, sobol, stratified-run, sobol-run, got halton",
    ),
    bad(
        &["run", "{dir}/spec-repetitions.toml"],
        "{dir}/spec-repetitions.toml: repetitions: must be >= 1, got 0",
    ),
    bad(
        &["run", "{dir}/spec-name.toml"],
        "{dir}/spec-name.toml: name: must be a non-empty name of lowercase letters, digits and '-', got \"Bad Name\"",
    ),
    bad(
        &["run", "{dir}/spec-duplicate-key.toml"],
        "{dir}/spec-duplicate-key.toml: seed (line 5): must be of the documented form (docs/experiments.md), got duplicate key",
    ),
];

/// A fresh scratch folder holding [`files`].
fn scratch() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("mclab-bad-input-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    for (name, bytes) in files() {
        std::fs::write(dir.join(name), bytes).unwrap();
    }
    dir
}

fn fill(text: &str, dir: &Path) -> String {
    text.replace("{dir}", &dir.display().to_string())
        .replace("{warps}", WARP_NAMES)
}

#[test]
fn every_bad_input_is_refused_with_its_one_line_and_exit_code_2() {
    assert!(TABLE.len() >= 40, "the catalogue has {} rows", TABLE.len());
    let dir = scratch();
    let mut failures = Vec::new();
    for row in TABLE {
        let args: Vec<String> = row.args.iter().map(|a| fill(a, &dir)).collect();
        let out = Command::new(MCLAB).args(&args).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        let expected = format!("mclab: {}\n", fill(row.stderr, &dir));
        let code = out.status.code();
        if stderr.contains("panicked") || code != Some(2) || stderr != expected {
            failures.push(format!(
                "mclab {}\n    exit {code:?}\n    stderr   {stderr:?}\n    expected {expected:?}",
                args.join(" ")
            ));
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
    assert!(
        failures.is_empty(),
        "{} of {} bad inputs were not refused as catalogued:\n{}",
        failures.len(),
        TABLE.len(),
        failures.join("\n")
    );
}

/// Every input a fuzzer found and we kept, replayed through the check its target makes.
#[test]
fn fuzz_regressions_replay_cleanly() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/regressions");
    type Check = fn(&[u8]);
    let targets: [(&str, Check); 6] = [
        ("params", checks::params),
        ("cli", checks::cli),
        ("scene", checks::scene),
        ("spec", checks::spec),
        ("images", checks::images),
        ("values", checks::values),
    ];
    let mut replayed = 0;
    for (target, check) in targets {
        let Ok(entries) = std::fs::read_dir(root.join(target)) else {
            continue;
        };
        let mut paths: Vec<PathBuf> = entries.map(|e| e.unwrap().path()).collect();
        paths.sort();
        for path in paths.into_iter().filter(|p| p.is_file()) {
            if path.file_name().is_some_and(|n| n == "README.md") {
                continue;
            }
            let data = std::fs::read(&path).unwrap();
            let result = std::panic::catch_unwind(|| check(&data));
            assert!(result.is_ok(), "{target}: {} panics", path.display());
            replayed += 1;
        }
    }
    println!("replayed {replayed} kept fuzz inputs");
}

/// The fuzz checks accept what mclab ships (so a check that fails on valid input, and
/// would make the fuzzers report nothing but itself, is caught here).
#[test]
fn fuzz_checks_pass_on_the_shipped_files_and_defaults() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for i in 0..mclab::catalog::warps::WARPS.len() {
        checks::params(&[i as u8]);
    }
    checks::params(b"\x0avertices=0,0,0;1e-7,0,0;0,1e-7,0");
    checks::cli(b"sample\0uniform-cone\0-n\x0010\0--seed\x001\0--param\0cos_theta_max=-1");
    checks::cli(
        b"render\0experiments/scenes/shadow.toml\0--integrator\0mis\0--spp\x004\0--out\0x.pfm",
    );
    checks::values(b"1\n2.5\n-3e-2\n");
    checks::values(b"index,value\n0,1\n1,2\n");
    let exr = mclab::tracer::image_io::exr_bytes(2, 2, &[0.0, 1.0, 2.0, 3.0]).unwrap();
    checks::images(&exr);
    checks::images(&mclab::tracer::image_io::pfm_bytes(
        2,
        2,
        &[0.0, 1.0, 2.0, 3.0],
    ));
    checks::scene(SCENE.as_bytes());
    checks::scene(format!("{SCENE}\0light.radius=1e-7\0camera.fov_deg=179.99").as_bytes());
    for entry in std::fs::read_dir(root.join("experiments/scenes")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            checks::scene(&std::fs::read(&path).unwrap());
        }
    }
    for entry in std::fs::read_dir(root.join("experiments")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            checks::spec(&std::fs::read(&path).unwrap());
        }
    }
}

/// Runs mclab on `args`: exit code and stderr.
fn run_mclab(args: &[&str]) -> (Option<i32>, String) {
    let out = Command::new(MCLAB).args(args).output().unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// The range `mclab list --json` states for a number is the range enforced: for every
/// warp and case parameter listed as exactly `in [a, b]`, `finite and > a`,
/// `finite and >= a` or `an integer in [a, b]`, values at the ends (and far inside, for an
/// open end: `1e300`, `1e-300`) are accepted — or refused for another parameter — and
/// values just outside are refused for this one, with the listed words.
#[test]
fn listed_ranges_are_the_enforced_ranges() {
    let out = Command::new(MCLAB)
        .args(["list", "--json"])
        .output()
        .unwrap();
    let list: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let next_up = |x: f64| match x {
        0.0 => f64::from_bits(1),
        x if x > 0.0 => f64::from_bits(x.to_bits() + 1),
        x => f64::from_bits(x.to_bits() - 1),
    };
    let next_down = |x: f64| -next_up(-x);
    let mut failures = Vec::new();
    let mut checked = 0;
    for (section, kind) in [("warps", "sample"), ("cases", "estimate")] {
        for item in list[section].as_array().unwrap() {
            let name = item["name"].as_str().unwrap();
            for p in item["params"].as_array().unwrap() {
                let (key, allowed) = (p["name"].as_str().unwrap(), p["allowed"].as_str().unwrap());
                let num = |s: &str| s.trim().parse::<f64>().ok();
                // `[a, b]` with both ends numbers.
                let ends = |r: Option<&str>| {
                    let (a, b) = r?.strip_suffix(']')?.split_once(", ")?;
                    Some((num(a)?, num(b)?))
                };
                let (inside, outside): (Vec<f64>, Vec<f64>) =
                    if let Some((a, b)) = ends(allowed.strip_prefix("in [")) {
                        (vec![a, b], vec![next_down(a), next_up(b)])
                    } else if let Some((a, b)) = ends(allowed.strip_prefix("an integer in [")) {
                        (vec![a, b], vec![a - 1.0, b + 1.0, a + 0.5])
                    } else if let Some(a) = allowed.strip_prefix("finite and >= ").and_then(num) {
                        (vec![a, a.max(1.0) * 1e300], vec![next_down(a)])
                    } else if let Some(a) = allowed.strip_prefix("finite and > ").and_then(num) {
                        (vec![next_up(a), a + 1e-300, a + 1e300], vec![a])
                    } else {
                        continue;
                    };
                for (x, ok) in inside
                    .iter()
                    .map(|x| (x, true))
                    .chain(outside.iter().map(|x| (x, false)))
                {
                    let kv = format!("{key}={x:e}");
                    let args: Vec<&str> = if kind == "sample" {
                        vec!["sample", name, "-n", "2", "--seed", "1", "--param", &kv]
                    } else {
                        vec![
                            "estimate",
                            name,
                            "--estimator",
                            "all",
                            "--samples",
                            "100",
                            "--param",
                            &kv,
                        ]
                    };
                    let (code, stderr) = run_mclab(&args);
                    let about_key = stderr.starts_with(&format!("mclab: --param {key}:"));
                    let good = if ok {
                        code != Some(2) || !about_key
                    } else {
                        code == Some(2) && about_key
                    };
                    checked += 1;
                    if !good {
                        failures.push(format!(
                            "{name} {kv} (listed {allowed:?}, expected {}): exit {code:?} {stderr:?}",
                            if ok { "accepted" } else { "refused" }
                        ));
                    }
                }
            }
        }
    }
    assert!(checked > 40, "only {checked} values checked");
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// A finite, non-zero vector is a direction however large or small its components:
/// `1e300,0,0` is not "not non-zero".
#[test]
fn huge_and_tiny_vectors_are_directions() {
    for axis in [
        "axis=1e300,0,0",
        "axis=1e300,1e300,1e300",
        "axis=0,1e-320,0",
    ] {
        let (code, stderr) = run_mclab(&[
            "sample",
            "cosine-power-lobe",
            "-n",
            "2",
            "--seed",
            "1",
            "--param",
            axis,
        ]);
        assert_eq!(code, Some(0), "{axis}: {stderr}");
    }
    let (code, stderr) = run_mclab(&[
        "estimate",
        "disk",
        "--estimator",
        "light-area",
        "--samples",
        "100",
        "--param",
        "normal=0,0,-1e300",
    ]);
    assert!(code != Some(2), "{stderr}");
}

/// Numbers in messages are short: `1e300`, not 301 digits.
#[test]
fn numbers_in_messages_are_short() {
    let cases: &[&[&str]] = &[
        &[
            "sample",
            "uniform-disk-polar",
            "-n",
            "1",
            "--seed",
            "1",
            "--param",
            "radius=1e300",
        ],
        &[
            "sample",
            "tent",
            "-n",
            "1",
            "--seed",
            "1",
            "--param",
            "radius=1e-200",
        ],
        &[
            "sample",
            "uniform-triangle",
            "-n",
            "1",
            "--seed",
            "1",
            "--param",
            "vertices=1e300,0,0;2e300,0,0;3e300,0,0",
        ],
        &[
            "sample",
            "uniform-rectangle",
            "-n",
            "1",
            "--seed",
            "1",
            "--param",
            "edge_u=1e300,0,0",
            "--param",
            "edge_v=2e300,0,0",
        ],
    ];
    for args in cases {
        let (code, stderr) = run_mclab(args);
        assert_eq!(code, Some(2), "{args:?}: {stderr}");
        let longest = stderr
            .split(|c: char| !(c.is_ascii_digit() || c == '.'))
            .map(str::len)
            .max()
            .unwrap_or(0);
        assert!(
            longest <= 21,
            "{args:?}: a number of {longest} characters in {stderr:?}"
        );
    }
    let (_, stderr) = run_mclab(&[
        "sample",
        "uniform-disk-polar",
        "-n",
        "1",
        "--seed",
        "1",
        "--param",
        "radius=1e300",
    ]);
    assert_eq!(
        stderr,
        "mclab: --param radius: must be in [1e-150, 1e150], got 1e300\n"
    );
}

/// A polygon in a plane through the origin is refused for solid-angle sampling naming its
/// `vertices`, not a `reference` parameter that does not exist.
#[test]
fn polygon_through_the_origin_names_its_vertices() {
    for estimator in ["light-solid-angle", "mis-balance", "all"] {
        let (code, stderr) = run_mclab(&[
            "estimate",
            "polygon",
            "--estimator",
            estimator,
            "--samples",
            "100",
            "--param",
            "vertices=0,0,0;1,0,1;0,1,1",
        ]);
        assert_eq!(code, Some(2), "{estimator}: {stderr}");
        assert!(
            stderr.starts_with("mclab: --param vertices: ") && !stderr.contains("reference"),
            "{estimator}: {stderr}"
        );
    }
}

// ---- Nothing lost, nothing panics: output targets, stdout, signals, untrusted parts ----

/// A scratch folder of its own for one of the tests below.
fn own_scratch(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("mclab-bad-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs mclab; asserts exit 2 and one line on stderr containing `needle`; returns it.
fn refused_with(args: &[&str], needle: &str) -> String {
    let out = Command::new(MCLAB).args(args).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(
        out.status.code(),
        Some(2),
        "mclab {}: {stderr}",
        args.join(" ")
    );
    assert!(
        stderr.starts_with("mclab: ") && stderr.lines().count() == 1,
        "mclab {}: not one line: {stderr:?}",
        args.join(" ")
    );
    assert!(
        stderr.contains(needle),
        "mclab {}: {stderr}",
        args.join(" ")
    );
    stderr
}

/// Runs mclab and asserts exit 0.
fn succeeds(args: &[&str]) -> std::process::Output {
    let out = Command::new(MCLAB).args(args).output().unwrap();
    assert!(
        out.status.success(),
        "mclab {}: {}",
        args.join(" "),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// A device twin `name` (major, minor) in `dir` made with `mknod`, or `None` where this
/// process may not make devices (not root).
fn device_twin(dir: &Path, name: &str, major: u32, minor: u32) -> Option<PathBuf> {
    let p = dir.join(name);
    let ok = Command::new("mknod")
        .arg(&p)
        .args(["c", &major.to_string(), &minor.to_string()])
        .status()
        .is_ok_and(|s| s.success());
    ok.then_some(p)
}

fn is_char_device(p: &Path) -> bool {
    use std::os::unix::fs::FileTypeExt;
    std::fs::symlink_metadata(p).is_ok_and(|m| m.file_type().is_char_device())
}

/// The names in `dir`, sorted.
fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// A small estimate spec: two cells of the sine case, in few units.
const SMALL_SPEC: &str = "name = \"small\"\ntitle = \"S\"\nquestion = \"?\"\nseed = 3\n\
    [[sweep]]\ncase = \"sine\"\nestimators = [\"uniform\", \"ideal\"]\nsamples = [5000]\n";

/// Data loss and half results: an `--out` of the wrong kind is refused and left as it was
/// (a file named as a results folder, a report folder, a merge's own part or parts
/// folder); a device twin is written into, not replaced; a symlink is written through; a
/// render whose PNG or variance image cannot be written leaves none of its three files.
#[test]
fn an_existing_file_named_by_out_is_never_lost_moved_or_replaced() {
    let dir = own_scratch("out-kinds");
    let d = |n: &str| dir.join(n).display().to_string();
    std::fs::write(dir.join("f"), "hi\n").unwrap();
    let spec = d("small.toml");
    std::fs::write(&spec, SMALL_SPEC).unwrap();
    refused_with(&["run", &spec, "--out", &d("f")], "a file, not a folder");
    refused_with(
        &["report", "--quick", "--out", &d("f")],
        "a file, not a folder",
    );
    assert_eq!(std::fs::read(dir.join("f")).unwrap(), b"hi\n");
    std::fs::create_dir(dir.join("docs")).unwrap();
    std::fs::write(dir.join("docs/thesis.tex"), "years").unwrap();
    refused_with(&["run", &spec, "--out", &d("docs")], "not an mclab output");
    assert!(dir.join("docs/thesis.tex").exists());
    // A merge never touches its inputs.
    let parts = d("parts");
    for i in 1..=2 {
        succeeds(&["run", &spec, "--shard", &format!("{i}/2"), "--out", &parts]);
    }
    let (p1, p2) = (d("parts/part-1-of-2.json"), d("parts/part-2-of-2.json"));
    let before = std::fs::read(&p1).unwrap();
    refused_with(&["merge", &p1, &p2, "--out", &p1], "input part");
    refused_with(&["merge", &p1, &p2, "--out", &parts], "input part");
    assert_eq!(std::fs::read(&p1).unwrap(), before);
    assert_eq!(
        names(&dir.join("parts")),
        ["part-1-of-2.json", "part-2-of-2.json"]
    );
    // A symlink is written through; a device twin is written into and stays a device.
    std::os::unix::fs::symlink("real.csv", dir.join("link.csv")).unwrap();
    succeeds(&[
        "sample",
        "uniform-disk-polar",
        "-n",
        "3",
        "--seed",
        "1",
        "--out",
        &d("link.csv"),
    ]);
    assert!(
        std::fs::symlink_metadata(dir.join("link.csv"))
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert!(
        std::fs::read_to_string(dir.join("real.csv"))
            .unwrap()
            .starts_with("u0,u1,x,y,pdf")
    );
    if let Some(null) = device_twin(&dir, "null", 1, 3) {
        let null = null.display().to_string();
        succeeds(&[
            "sample",
            "uniform-disk-polar",
            "-n",
            "3",
            "--seed",
            "1",
            "--out",
            &null,
        ]);
        assert!(
            is_char_device(Path::new(&null)),
            "the null twin was replaced"
        );
        let full = device_twin(&dir, "full", 1, 7).unwrap();
        let full_s = full.display().to_string();
        refused_with(
            &[
                "sample",
                "uniform-disk-polar",
                "-n",
                "3",
                "--seed",
                "1",
                "--out",
                &full_s,
            ],
            "No space left on device",
        );
        assert!(is_char_device(&full), "the full twin was replaced");
    }
    // A render's three files appear together or not at all.
    let scene = d("scene.toml");
    std::fs::write(&scene, SCENE).unwrap();
    let render = |out: &str| {
        vec![
            "render".to_string(),
            scene.clone(),
            "--integrator".into(),
            "mis".into(),
            "--spp".into(),
            "1".into(),
            "--out".into(),
            out.to_string(),
        ]
    };
    let imgs = dir.join("imgs");
    std::fs::create_dir(&imgs).unwrap();
    for blocker in ["h.png", "h.variance.pfm"] {
        std::fs::create_dir(imgs.join(blocker)).unwrap();
        let args = render(&imgs.join("h.pfm").display().to_string());
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        refused_with(&args, "a folder, not a file");
        assert_eq!(names(&imgs), [blocker], "half a render was left");
        std::fs::remove_dir(imgs.join(blocker)).unwrap();
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Leftovers on signals: SIGTERM during `sample --out` and SIGINT during `report` remove
/// their temporaries (`.NAME.partial-…`, `.NAME.tmp-…`) and end the process by the
/// signal; a stale temporary of a dead process of this host is swept by the next run,
/// one of a live process or of another naming is not.
#[test]
fn signals_leave_no_temporaries_and_stale_ones_are_swept() {
    use std::os::unix::process::ExitStatusExt;
    let dir = own_scratch("signals");
    let wait_for_temp = |tag: &str| {
        for _ in 0..600 {
            if names(&dir).iter().any(|n| n.contains(tag)) {
                return;
            }
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
        panic!("no {tag} temporary appeared: {:?}", names(&dir));
    };
    let big = dir.join("big.csv").display().to_string();
    let mut child = Command::new(MCLAB)
        .args([
            "sample",
            "uniform-sphere",
            "-n",
            "100000000",
            "--seed",
            "1",
            "--out",
            &big,
        ])
        .spawn()
        .unwrap();
    wait_for_temp(".partial-");
    let pid = child.id().to_string();
    Command::new("kill").args(["-TERM", &pid]).status().unwrap();
    let status = child.wait().unwrap();
    assert_eq!(status.signal(), Some(15), "{status:?}");
    assert!(names(&dir).is_empty(), "left behind: {:?}", names(&dir));
    // The report is interrupted at several points of its run (its experiments run `mclab`
    // children that write into the report's temporary folder): the signal reaches the
    // report alone, which ends its children before it removes the folder.
    let out = dir.join("report").display().to_string();
    let mentions_dir = || -> Vec<String> {
        let needle = dir.display().to_string();
        let mut found = Vec::new();
        for e in std::fs::read_dir("/proc").unwrap().flatten() {
            if let Ok(cmd) = std::fs::read(e.path().join("cmdline")) {
                let cmd = String::from_utf8_lossy(&cmd).replace('\0', " ");
                if cmd.contains(&needle) {
                    found.push(cmd);
                }
            }
        }
        found
    };
    // The full report (minutes on a 2-core machine) so that every point below falls
    // inside its run; the middle point waits for a child.
    for (wait_ms, after_a_child) in [(300, false), (0, true), (4000, false)] {
        let mut child = Command::new(MCLAB)
            .args(["report", "--out", &out])
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        wait_for_temp(".report.tmp-");
        if after_a_child {
            // A process whose parent (the fourth field of /proc/PID/stat, after the
            // parenthesised name) is the report.
            let parent = child.id().to_string();
            let has_child = || {
                std::fs::read_dir("/proc").unwrap().flatten().any(|e| {
                    std::fs::read_to_string(e.path().join("stat")).is_ok_and(|stat| {
                        stat.rsplit_once(") ")
                            .and_then(|(_, rest)| rest.split(' ').nth(1))
                            .is_some_and(|ppid| ppid == parent)
                    })
                })
            };
            let mut seen = false;
            for _ in 0..2000 {
                if has_child() {
                    seen = true;
                    break;
                }
                std::thread::sleep(std::time::Duration::from_millis(5));
            }
            assert!(seen, "no child of the report appeared");
        }
        std::thread::sleep(std::time::Duration::from_millis(wait_ms));
        Command::new("kill")
            .args(["-INT", &child.id().to_string()])
            .status()
            .unwrap();
        let status = child.wait().unwrap();
        assert_eq!(status.signal(), Some(2), "after {wait_ms} ms: {status:?}");
        assert!(
            names(&dir).is_empty(),
            "after {wait_ms} ms, left behind: {:?}",
            names(&dir)
        );
        assert_eq!(mentions_dir(), Vec::<String>::new(), "after {wait_ms} ms");
    }
    // The sweep: a dead pid (above the kernel's pid_max) of this host goes; others stay.
    let host = mclab::output::temps::host();
    let stale = format!(".a.csv.partial-4194999-{host}");
    let stale_dir = format!(".out.tmp-4194999-{host}");
    let live = format!(".b.csv.partial-{}-{host}", std::process::id());
    for f in [&stale, &live, &".c.csv.partial-99".to_string()] {
        std::fs::write(dir.join(f), "x").unwrap();
    }
    std::fs::create_dir(dir.join(&stale_dir)).unwrap();
    let small = dir.join("s.csv").display().to_string();
    succeeds(&[
        "sample",
        "uniform-sphere",
        "-n",
        "5",
        "--seed",
        "1",
        "--out",
        &small,
    ]);
    assert_eq!(
        names(&dir),
        [
            ".b.csv.partial-".to_string() + &format!("{}-{host}", std::process::id()),
            ".c.csv.partial-99".to_string(),
            "s.csv".to_string()
        ]
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Panics and aborts on output: a reader that closes the pipe ends the output quietly
/// (exit as without it, nothing on stderr); a full device (a `/dev/full` twin) as stdout is
/// one line and exit 2 for every subcommand and for `--help`.
#[test]
fn a_closed_pipe_ends_quietly_and_a_full_stdout_is_one_line_exit_2() {
    use std::process::Stdio;
    let dir = own_scratch("stdout");
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, SCENE).unwrap();
    let spec = dir.join("small.toml");
    std::fs::write(&spec, SMALL_SPEC).unwrap();
    let (scene, spec) = (scene.display().to_string(), spec.display().to_string());
    let img = dir.join("img.pfm").display().to_string();
    let res = dir.join("res").display().to_string();
    let commands: Vec<Vec<&str>> = vec![
        vec!["list", "--json"],
        vec!["list"],
        vec!["--help"],
        vec![
            "estimate",
            "sine",
            "--estimator",
            "all",
            "--samples",
            "1000",
            "--json",
        ],
        vec!["warp-test", "--all", "--samples", "1000"],
        vec!["sample", "uniform-sphere", "-n", "200000", "--seed", "1"],
        vec![
            "render",
            &scene,
            "--integrator",
            "mis",
            "--spp",
            "1",
            "--out",
            &img,
            "--json",
        ],
        vec!["run", &spec, "--out", &res, "--json"],
    ];
    for args in &commands {
        let mut child = Command::new(MCLAB)
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        // The reader goes before the child has written anything (it is still starting).
        drop(child.stdout.take());
        let out = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(0), "{args:?}: {stderr}");
        assert!(stderr.is_empty(), "{args:?}: {stderr}");
    }
    if let Some(full) = device_twin(&dir, "full", 1, 7) {
        for args in &commands {
            let out = Command::new(MCLAB)
                .args(args)
                .stdout(std::fs::OpenOptions::new().write(true).open(&full).unwrap())
                .output()
                .unwrap();
            let stderr = String::from_utf8_lossy(&out.stderr);
            assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
            assert_eq!(
                stderr, "mclab: stdout: cannot write (No space left on device (os error 28))\n",
                "{args:?}"
            );
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Allocation from untrusted sizes and maxima that fit in memory: a part claiming 2⁶⁴ − 1
/// or 10¹⁰ units, a sharded render of 2⁶⁴ − 1 spp, a warp test of 10⁹ samples and a
/// 16384² render are refused with one line before anything large is allocated.
#[test]
fn sizes_from_input_are_checked_before_allocating() {
    let dir = own_scratch("sizes");
    let d = |n: &str| dir.join(n).display().to_string();
    for (name, total) in [("max.json", u64::MAX), ("ten.json", 10_000_000_000)] {
        let text = String::from_utf8(part("aaaa", 7, 1, 1, "[{\"unit\":0}]"))
            .unwrap()
            .replace("\"units_total\":2", &format!("\"units_total\":{total}"));
        std::fs::write(dir.join(name), text).unwrap();
        refused_with(
            &["merge", &d(name), "--out", &d("m")],
            "(its shard's units)",
        );
    }
    let scene = d("scene.toml");
    std::fs::write(&scene, SCENE).unwrap();
    let render = |spp: &str, extra: &[&str]| {
        let mut v: Vec<String> = [
            "render",
            &scene,
            "--integrator",
            "mis",
            "--spp",
            spp,
            "--out",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        v.push(d("img.pfm"));
        v.extend(extra.iter().map(|s| s.to_string()));
        v
    };
    let args = render("9007199254740992", &["--shard", "1/2"]);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    refused_with(
        &args,
        "--spp: must be small enough that shard 1/2's part fits in 1024 GiB",
    );
    let args = render(
        "1",
        &[
            "--set",
            "camera.width=16384",
            "--set",
            "camera.height=16384",
        ],
    );
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    refused_with(
        &args,
        "camera.width x camera.height: must be at most 16777216 pixels",
    );
    refused_with(
        &["warp-test", "uniform-sphere", "--samples", "1000000000"],
        "--samples: must be an integer in [100, 100000000], got 1000000000",
    );
    assert_eq!(names(&dir), ["max.json", "scene.toml", "ten.json"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Validation gaps: a part is untrusted data. Parts of a real run tampered in one field
/// each — a unit's count (2⁶⁴ − 1, 0), its M₂ (−1), its cell, estimator, chunk, seconds
/// or batch means, the spec text or size in one part's header — are refused with one line
/// and nothing is written; the untampered set merges. A spec whose figure names a missing
/// column, and a render sweep's region outside the image, are refused.
#[test]
fn tampered_parts_and_specs_naming_what_does_not_exist_are_refused() {
    let dir = own_scratch("tamper");
    let d = |n: &str| dir.join(n).display().to_string();
    let spec = d("small.toml");
    std::fs::write(&spec, SMALL_SPEC).unwrap();
    for i in 1..=2 {
        succeeds(&[
            "run",
            &spec,
            "--shard",
            &format!("{i}/2"),
            "--out",
            &d("parts"),
        ]);
    }
    let p1 = std::fs::read_to_string(dir.join("parts/part-1-of-2.json")).unwrap();
    let p2 = d("parts/part-2-of-2.json");
    // The part as one object: its header line's keys and its unit lines as `units`; the
    // end line is written back as it was (each field's own check refuses a tampered part
    // before the end line's hash is compared).
    let lines: Vec<&str> = p1.lines().collect();
    let (end, unit_lines) = lines[1..].split_last().unwrap();
    let mut v: serde_json::Value = serde_json::from_str(lines[0]).unwrap();
    v["units"] = unit_lines
        .iter()
        .map(|l| serde_json::from_str::<serde_json::Value>(l).unwrap())
        .collect();
    let to_part = |mut t: serde_json::Value| {
        let units = t.as_object_mut().unwrap().remove("units").unwrap();
        let mut text = format!("{t}\n");
        for u in units.as_array().unwrap() {
            text.push_str(&format!("{u}\n"));
        }
        text + end + "\n"
    };
    type Tamper = fn(&mut serde_json::Value);
    let cases: [(&str, Tamper, &str); 10] = [
        (
            "n-max",
            |v| v["units"][0]["moments"][0] = u64::MAX.into(),
            "moments",
        ),
        (
            "n-zero",
            |v| v["units"][0]["moments"][0] = 0.into(),
            "moments",
        ),
        (
            "m2-negative",
            |v| v["units"][0]["moments"][3] = "bff0000000000000".into(),
            "m2",
        ),
        ("cell", |v| v["units"][0]["cell"] = 1.into(), "cell"),
        (
            "estimator",
            |v| v["units"][0]["estimator"] = "ideal".into(),
            "estimator",
        ),
        ("chunk", |v| v["units"][0]["chunk"] = 3.into(), "chunk"),
        (
            "seconds",
            |v| v["units"][0]["seconds"] = (-1.0).into(),
            "seconds",
        ),
        (
            "batch-means",
            |v| v["units"][0]["batch_means"][0] = 7.into(),
            "batch_means",
        ),
        (
            "spec-text",
            |v| {
                let t = v["run"]["spec"]
                    .as_str()
                    .unwrap()
                    .replace("title = \"S\"", "title = \"T\"");
                v["run"]["spec"] = t.into();
            },
            "run header",
        ),
        ("size", |v| v["run"]["size"] = "quick".into(), "run header"),
    ];
    for (name, tamper, needle) in cases {
        let mut t = v.clone();
        tamper(&mut t);
        let path = d(&format!("{name}.json"));
        std::fs::write(&path, to_part(t)).unwrap();
        let line = refused_with(&["merge", &path, &p2, "--out", &d("merged")], needle);
        assert!(!dir.join("merged").exists(), "{name}: {line}");
    }
    succeeds(&[
        "merge",
        &d("parts/part-1-of-2.json"),
        &p2,
        "--out",
        &d("merged"),
    ]);
    // Specs: a missing column, a region outside the image.
    let bad_figure =
        format!("{SMALL_SPEC}[[figure]]\nname = \"v\"\nx = \"samples\"\ny = \"varaince\"\n");
    std::fs::write(dir.join("figure.toml"), bad_figure).unwrap();
    refused_with(
        &["run", &d("figure.toml"), "--out", &d("fig")],
        "figure[0] (v).y: must be a column of results.csv (see docs/experiments.md), got \"varaince\"",
    );
    std::fs::write(dir.join("scene.toml"), SCENE).unwrap();
    let region = format!(
        "name = \"r\"\ntitle = \"R\"\nquestion = \"?\"\nseed = 1\n[[sweep]]\nkind = \"render\"\n\
         scene = \"{}\"\nintegrators = \"mis\"\nspp = 1\nregions = {{ far = [0, 0, 9, 4] }}\n",
        d("scene.toml")
    );
    std::fs::write(dir.join("region.toml"), region).unwrap();
    refused_with(
        &["run", &d("region.toml"), "--out", &d("reg")],
        "regions.far: must be [x0, y0, x1, y1] with 0 <= x0 < x1 <= 8 and 0 <= y0 < y1 <= 8",
    );
    assert!(!dir.join("fig").exists() && !dir.join("reg").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The `part` fuzz target's kept inputs (`fuzz/regressions/part/`: the adversarial probe's
/// crafted parts), replayed through its check as the other targets' are above.
#[test]
fn fuzz_part_regressions_replay_cleanly() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/regressions/part");
    let mut paths: Vec<PathBuf> = std::fs::read_dir(&root)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    paths.sort();
    assert!(paths.len() >= 6, "{paths:?}");
    for path in paths {
        let data = std::fs::read(&path).unwrap();
        let result = std::panic::catch_unwind(|| checks::part(&data));
        assert!(result.is_ok(), "part: {} panics", path.display());
    }
}

// ---- The harness's inputs: sample dumps (`check-samples`), external children
// (`warp-test --external`; the misbehaving children themselves are in tests/external.rs).

/// The `harness` fuzz target's kept inputs and a few handmade ones, through its check.
#[test]
fn harness_parsers_reject_bad_input_in_one_line() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/regressions/harness");
    let mut paths: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    paths.sort();
    assert!(!paths.is_empty());
    for p in paths {
        checks::harness(&std::fs::read(&p).unwrap());
    }
    for d in 0..36u8 {
        checks::harness(&[d]);
        checks::harness(&[d, b'\n', b'\n']);
        let mut rows = vec![d];
        rows.extend_from_slice(b"x,y,z,k,pdf\n");
        for i in 0..150 {
            rows.extend_from_slice(format!("0.{i},0.5,0.5,{},0.25\n", i % 4).as_bytes());
        }
        checks::harness(&rows);
    }
}

/// `check-samples` and `warp-test --external` on bad arguments: exit 2, one line naming
/// the argument.
#[test]
fn harness_commands_name_their_bad_arguments() {
    for (args, needle) in [
        (
            vec!["check-samples", "/nonexistent.csv", "--domain", "disk"],
            "/nonexistent.csv",
        ),
        (vec!["check-samples", "-", "--domain", "cube"], "--domain"),
        (
            vec![
                "check-samples",
                "-",
                "--domain",
                "disk",
                "--param",
                "radius=-1",
            ],
            "radius",
        ),
        (
            vec![
                "check-samples",
                "-",
                "--domain",
                "triangle",
                "--param",
                "vertices=0,0;1,1;2,2",
            ],
            "vertices",
        ),
        (
            vec![
                "check-samples",
                "-",
                "--domain",
                "interval",
                "--param",
                "min=2",
            ],
            "max",
        ),
        (
            vec![
                "warp-test",
                "--external",
                "true",
                "--domain",
                "half-line",
                "--param",
                "scale=0",
            ],
            "scale",
        ),
        (
            vec![
                "warp-test",
                "--external",
                "true",
                "--domain",
                "disk",
                "--samples",
                "5",
            ],
            "--samples",
        ),
    ] {
        let (code, stderr) = run_mclab(&args);
        assert_eq!(code, Some(2), "{args:?}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{args:?}: {stderr}");
        assert!(stderr.contains(needle), "{args:?}: {stderr}");
    }
}
