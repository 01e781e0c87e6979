//! What each fuzz target checks, on one input. Shared by the fuzz targets
//! (`fuzz_targets/*.rs`) and by `tests/bad_input.rs`, which replays every kept input in
//! `fuzz/regressions/<target>/` under a plain `cargo test`.
//!
//! A check panics on a violation (that is what the fuzzer reports); bad input that is
//! rejected with a one-line error is fine.

#![allow(dead_code)]

use glam::DVec2;
use mclab::catalog::warps::{DynWarp, WARPS};
use mclab::math::ONE_MINUS_EPSILON;
use mclab::params::Params;
use std::path::Path;

/// Asserts that an error message is one non-empty line.
fn one_line(what: &str, msg: &str) {
    assert!(
        !msg.is_empty() && !msg.contains('\n') && !msg.contains('\r'),
        "{what}: the error is not one line: {msg:?}"
    );
}

/// Uniform inputs every warp must handle: the corners `0` and `1 − 2⁻⁵³`, and the middle.
const US: [DVec2; 5] = [
    DVec2::new(0.0, 0.0),
    DVec2::new(0.5, 0.5),
    DVec2::new(ONE_MINUS_EPSILON, ONE_MINUS_EPSILON),
    DVec2::new(0.0, ONE_MINUS_EPSILON),
    DVec2::new(ONE_MINUS_EPSILON, 0.0),
];

/// Samples `w` at [`US`]: every sample and density is finite, `pdf ≥ 0`, and `pdf(x)` and
/// `invert(x)` at the sample are finite too.
pub fn warp_is_finite(label: &str, w: &dyn DynWarp) {
    for u in US {
        let (x, pdf) = w.sample(u);
        assert!(x.is_finite(), "{label}: sample({u}) = {x}");
        assert!(
            pdf.is_finite() && pdf >= 0.0,
            "{label}: pdf at sample({u}) = {pdf}"
        );
        let p = w.pdf(x);
        assert!(p.is_finite() && p >= 0.0, "{label}: pdf({x}) = {p}");
        if let Some(v) = w.invert(x) {
            assert!(v.is_finite(), "{label}: invert({x}) = {v}");
        }
    }
}

/// Target `params`: the first byte picks a warp (modulo the catalog), the rest is one
/// `key=value` per line, as `--param` would pass them.
pub fn params(data: &[u8]) {
    let Some((&pick, rest)) = data.split_first() else {
        return;
    };
    let name = WARPS[pick as usize % WARPS.len()].name;
    let text = String::from_utf8_lossy(rest);
    let pairs: Vec<&str> = text.lines().collect();
    let label = format!("{name} {pairs:?}");
    let params = match Params::parse(&pairs) {
        Ok(p) => p,
        Err(e) => return one_line(&label, &e.to_string()),
    };
    match mclab::catalog::warps::build(name, &params) {
        Ok(w) => warp_is_finite(&label, w.as_ref()),
        Err(e) => one_line(&label, &e.to_string()),
    }
}

/// Splits `data` at NUL bytes into arguments after the program name.
fn argv(data: &[u8]) -> Vec<String> {
    std::iter::once("mclab".to_string())
        .chain(
            data.split(|&b| b == 0)
                .map(|a| String::from_utf8_lossy(a).into_owned()),
        )
        .collect()
}

/// Target `cli`: the whole argument parser on NUL-separated arguments. Parses only; no
/// command runs (some write files).
pub fn cli(data: &[u8]) {
    use clap::Parser;
    match mclab::cli::Cli::try_parse_from(argv(data)) {
        Ok(_) => {}
        Err(e) => {
            use clap::error::ErrorKind;
            let _ = e.render().to_string();
            if !matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) {
                one_line("cli", &mclab::cli::clap_error_line(&e));
            }
        }
    }
}

/// Target `scene`: the scene parser with `--set` overrides. The input is the TOML text,
/// then NUL-separated `path=value` overrides. Relative file names resolve against a folder
/// that does not exist, so nothing on disk is read.
pub fn scene(data: &[u8]) {
    let mut parts = data.split(|&b| b == 0);
    let text = String::from_utf8_lossy(parts.next().unwrap_or_default()).into_owned();
    let sets: Vec<String> = parts
        .map(|s| String::from_utf8_lossy(s).into_owned())
        .collect();
    // Absolute file names would read the machine's files (and /dev/zero never ends).
    if text.contains("map") && (text.contains('/') || text.contains('\\')) {
        return;
    }
    let dir = Path::new("/nonexistent-mclab-fuzz-dir");
    match mclab::tracer::scene::Scene::from_toml(&text, &sets, dir) {
        Ok(scene) => {
            let (w, h) = (scene.camera.width, scene.camera.height);
            for (x, y) in [(0, 0), (w - 1, h - 1), (w / 2, h / 2)] {
                for u in [DVec2::ZERO, DVec2::splat(ONE_MINUS_EPSILON)] {
                    let ray = scene.camera.generate_ray(x, y, u);
                    assert!(
                        ray.o.is_finite() && ray.d.is_finite(),
                        "camera ray at ({x}, {y}), u = {u}: {ray:?}"
                    );
                    if let Some((hit, _)) = scene.intersect(&ray, f64::INFINITY) {
                        assert!(
                            hit.p.is_finite() && hit.n.is_finite() && hit.t.is_finite(),
                            "hit {hit:?} along {ray:?}"
                        );
                    }
                }
            }
        }
        Err(e) => one_line("scene", &e.0),
    }
}

/// Target `spec`: the experiment spec parser and validator.
pub fn spec(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    match mclab::experiment::spec::Spec::from_toml_str(&text) {
        Ok(spec) => {
            let _ = spec.cell_count();
        }
        Err(e) => one_line("spec", &e.to_string()),
    }
}

/// `images`: the bytes as an OpenEXR or PFM file (`harness::images::decode_image`), as
/// values and as variances, as luminance and as channel `R`: no panic, no allocation beyond
/// what the file can hold; errors are one line; a decoded plane has `width × height` values.
pub fn images(data: &[u8]) {
    use mclab::harness::images::{Channel, Holds, decode_image};
    let r = Channel::Named("R".into());
    for (channel, holds) in [
        (&Channel::Luminance, Holds::Values),
        (&Channel::Luminance, Holds::Variances),
        (&r, Holds::Values),
    ] {
        match decode_image(data, channel, holds) {
            Ok(p) => assert_eq!(p.data.len(), p.width * p.height, "plane size"),
            Err(e) => one_line("images", &e.to_string()),
        }
    }
}

/// `values`: the bytes as a `check-values` stream (`harness::values::read_values`): no
/// panic; errors are one line; the report of a stream that reads is finite where the JSON
/// contract says so, and a verdict on non-finite moments is `unreliable`.
pub fn values(data: &[u8]) {
    use mclab::harness::values::{check_values, read_values};
    use mclab::stats::mean_test::Verdict;
    match read_values(data, "fuzz") {
        Ok(m) => {
            assert!(m.count() >= 1, "a stream that reads has a value");
            for exact in [None, Some(0.0), Some(1.0)] {
                let r = check_values(&m, exact);
                if !(r.mean.is_finite() && r.variance.is_finite()) {
                    assert_ne!(r.verdict, Some(Verdict::Consistent), "{r:?}");
                    assert_ne!(r.verdict, Some(Verdict::Biased), "{r:?}");
                }
                if let Some(p) = r.p_value {
                    assert!((0.0..=1.0).contains(&p), "p {p}");
                }
            }
        }
        Err(e) => one_line("values", &e.to_string()),
    }
}

/// Target `part`: a part file's bytes, as `mclab merge` reads them — untrusted data from
/// another host. Reading and checking never panics and errors are one line: the header,
/// then every unit line (its number against the shard's, its moments checked), then the
/// end line; a part that is a complete set on its own (shard 1/1) of a small render is
/// assembled, every unit checked, without panicking (renders above 2¹⁶ pixels are skipped:
/// the film is allocated once the sizes check out, and the fuzzer's memory is small).
pub fn part(data: &[u8]) {
    use mclab::shard::part::{PartReader, unit_moments};
    let mut part = match PartReader::new("fuzz-part.json", data) {
        Ok(p) => p,
        Err(e) => return one_line("part", &e),
    };
    let header = part.header().clone();
    let run = &header.run;
    let dim = |k: &str| run.get(k).and_then(|v| v.as_u64()).unwrap_or(u64::MAX);
    if header.kind == "render"
        && header.shard.count == 1
        && dim("width").saturating_mul(dim("height")) <= 1 << 16
    {
        let result = mclab::shard::image::film_size(run, header.units_total).and_then(|size| {
            mclab::shard::image::assemble(size, &mut || {
                part.next_unit()?.ok_or_else(|| "ends early".to_string())
            })
        });
        if let Err(e) = result {
            one_line("part assemble", &e);
        }
        return;
    }
    loop {
        match part.next_unit() {
            Ok(Some(u)) => {
                for key in ["moments", "batch_means"] {
                    let n = u.get(key).and_then(|m| m.get(0)).and_then(|n| n.as_u64());
                    if let Err(e) = unit_moments(&u, key, n.unwrap_or(0)) {
                        one_line("part moments", &e.to_string());
                    }
                }
            }
            Ok(None) => return,
            Err(e) => return one_line("part unit", &e),
        }
    }
}

/// The domains the `harness` target picks from by its first byte.
fn harness_domain(b: u8) -> mclab::harness::Domain {
    use mclab::harness::Domain;
    match b % 9 {
        0 => Domain::Sphere,
        1 => Domain::Hemisphere,
        2 => Domain::Cone {
            cos_theta_max: 0.5,
            axis: glam::DVec3::Z,
        },
        3 => Domain::Disk { radius: 1.0 },
        4 => Domain::Square,
        5 => Domain::Triangle {
            vertices: [DVec2::ZERO, DVec2::X, DVec2::Y],
        },
        6 => Domain::Interval { min: 0.0, max: 1.0 },
        7 => Domain::HalfLine {
            min: 0.0,
            scale: 1.0,
        },
        _ => Domain::Discrete { n: 4 },
    }
}

/// Target `harness`: first byte a domain (and a field count), the rest a sample dump for
/// `check-samples` and, split at newlines, a child's answer for `warp-test --external`.
/// `parse_dump` and `parse_answer`: no panic, errors are one line; a dump that parses gives
/// a report whose p-value is in `[0, 1]`.
pub fn harness(data: &[u8]) {
    use mclab::harness::Precision;
    use mclab::harness::check_samples::{check_samples, parse_dump};
    use mclab::harness::external::parse_answer;
    let Some((&first, rest)) = data.split_first() else {
        return;
    };
    let domain = harness_domain(first);
    match parse_dump(rest, &domain) {
        Ok(samples) => {
            let r = check_samples(&samples, &domain, Default::default(), Precision::F32);
            assert!((0.0..=1.0).contains(&r.p_value), "p = {}", r.p_value);
            if let Some(f) = &r.failure {
                one_line("check-samples failure", &f.to_string());
            }
        }
        Err(e) => one_line("parse_dump", &e.to_string()),
    }
    let lines: Vec<String> = String::from_utf8_lossy(rest)
        .lines()
        .map(str::to_string)
        .collect();
    let fields = 1 + (first as usize / 9) % 4;
    match parse_answer(&lines, fields, "sample") {
        Ok(v) => assert_eq!(v.len(), lines.len() * fields),
        Err(p) => {
            let e = mclab::harness::external::ExternalError {
                problem: p,
                stderr: String::new(),
            };
            one_line("parse_answer", &e.to_string());
        }
    }
}
