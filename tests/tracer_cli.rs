//! `mclab render` end to end: outputs parse, JSON has the contract keys, bad input exits 2
//! with one line naming the argument or field.

use std::path::{Path, PathBuf};

mod common;
use common::command as mclab;

/// A path `NAME` in this test file's temporary folder (created once, shared by its tests).
fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mclab-tracer-cli-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

const SCENE: &str = "experiments/scenes/shadow.toml";

#[test]
fn render_writes_images_and_json() {
    for ext in ["exr", "pfm"] {
        let out = tmp(&format!("img.{ext}"));
        let o = mclab()
            .args([
                "render",
                SCENE,
                "--integrator",
                "nee",
                "--spp",
                "4",
                "--seed",
                "7",
            ])
            .args([
                "--set",
                "camera.width=20",
                "--set",
                "camera.height=12",
                "--set",
                "light.radius=0.3",
            ])
            .arg("--out")
            .arg(&out)
            .args(["--region", "5,6,15,12", "--json"])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        for key in [
            "scene",
            "integrator",
            "width",
            "height",
            "spp",
            "seed",
            "seconds",
            "samples_per_second",
            "rays_per_second",
            "mean",
            "mean_sample_variance",
            "region_mean",
            "region_mean_sample_variance",
        ] {
            assert!(v.get(key).is_some(), "missing {key} in {v}");
        }
        assert_eq!(v["width"], 20);
        assert_eq!(v["height"], 12);
        assert_eq!(v["spp"], 4);
        assert_eq!(v["seed"], 7);
        assert_eq!(v["integrator"], "nee");
        assert!(v["mean"].as_f64().unwrap() > 0.0);
        let png = out.with_extension("png");
        let var = out.with_extension(format!("variance.{ext}"));
        assert!(std::fs::read(&png).unwrap().starts_with(b"\x89PNG"));
        assert!(var.exists() && out.exists());
        if ext == "pfm" {
            let (w, h, data) = mclab::tracer::image_io::read_pfm(&out).unwrap();
            assert_eq!((w, h), (20, 12));
            let mean = data.iter().sum::<f64>() / data.len() as f64;
            let json_mean = v["mean"].as_f64().unwrap();
            assert!(
                (mean - json_mean).abs() < 1e-6 * json_mean,
                "{mean} vs {json_mean}"
            );
            let (_, _, var_data) = mclab::tracer::image_io::read_pfm(&var).unwrap();
            assert!(var_data.iter().all(|x| x.is_finite() && *x >= 0.0));
        }
    }
}

#[test]
fn bad_input_exits_2_with_one_line() {
    let out = tmp("bad.exr");
    let out = out.to_str().unwrap();
    let cases: &[(&[&str], &str)] = &[
        (
            &["--integrator", "whitted", "--spp", "1", "--out", out],
            "--integrator",
        ),
        (
            &["--integrator", "nee", "--spp", "0", "--out", out],
            "--spp",
        ),
        (
            &[
                "--integrator",
                "nee",
                "--spp",
                "1",
                "--out",
                out,
                "--region",
                "0,0,999,1",
            ],
            "--region",
        ),
        (
            &[
                "--integrator",
                "nee",
                "--spp",
                "1",
                "--out",
                out,
                "--region",
                "3,0,2,1",
            ],
            "--region",
        ),
        (
            &[
                "--integrator",
                "nee",
                "--spp",
                "1",
                "--out",
                out,
                "--set",
                "light.colour=1",
            ],
            "light.colour",
        ),
        (
            &[
                "--integrator",
                "nee",
                "--spp",
                "1",
                "--out",
                out,
                "--set",
                "light.radius=nan",
            ],
            "light.radius",
        ),
        (
            &[
                "--integrator",
                "nee",
                "--spp",
                "1",
                "--out",
                "/nonexistent-dir/x.exr",
            ],
            "--out",
        ),
        (
            &["--integrator", "nee", "--spp", "1", "--out", "x.png"],
            "--out",
        ),
    ];
    for (args, name) in cases {
        let o = mclab()
            .args(["render", SCENE])
            .args(*args)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(name), "{args:?}: {err} lacks {name}");
        assert!(o.stdout.is_empty());
    }
    let o = mclab()
        .args([
            "render",
            "no-such-scene.toml",
            "--integrator",
            "nee",
            "--spp",
            "1",
            "--out",
            out,
        ])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(!Path::new(out).exists(), "no output for bad input");
}

#[test]
fn every_shipped_scene_renders() {
    for scene in [
        "shadow",
        "cornell",
        "veach-mis",
        "point-light",
        "environment",
        "caustic",
    ] {
        let out = tmp(&format!("{scene}.pfm"));
        let o = mclab()
            .args([
                "render",
                &format!("experiments/scenes/{scene}.toml"),
                "--integrator",
                "mis",
                "--spp",
                "2",
            ])
            .args([
                "--set",
                "camera.width=16",
                "--set",
                "camera.height=12",
                "--json",
            ])
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "{scene}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let m = v["mean"].as_f64().unwrap();
        assert!(m.is_finite() && m > 0.0, "{scene}: mean {m}");
    }
}

/// Renders `text` as a scene file named `file` and checks that it is refused: exit 2, no
/// output, and exactly `line` on stderr.
fn refused_scene(file: &str, text: &str, line: &str) {
    let scene = tmp(file);
    std::fs::write(&scene, text).unwrap();
    let out = tmp(&format!("{file}.pfm"));
    let o = mclab()
        .arg("render")
        .arg(&scene)
        .args(["--integrator", "nee", "--spp", "1", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{file}");
    assert_eq!(
        String::from_utf8_lossy(&o.stderr),
        format!("mclab: {line}\n")
    );
    assert!(o.stdout.is_empty() && !out.exists(), "{file}");
}

fn shadow_scene() -> String {
    std::fs::read_to_string(SCENE).unwrap()
}

fn point_light(name: &str, x: f64) -> String {
    format!(
        "\n[[light]]\nname = \"{name}\"\ntype = \"point\"\nposition = [{x:?}, 0.0, 2.0]\nintensity = 1.0\n"
    )
}

/// `--set p.intensity=…` could change only one of two lights named `p`.
#[test]
fn two_lights_with_one_name_are_refused() {
    let text = shadow_scene() + &point_light("p", 0.0) + &point_light("p", 1.0);
    refused_scene(
        "two-lights.toml",
        &text,
        "p.name: must be unique, got p twice",
    );
}

/// Shapes and lights share one namespace: `--set blocker.…` must find one of them.
#[test]
fn a_light_named_like_a_shape_is_refused() {
    let text = shadow_scene() + &point_light("blocker", 0.0);
    refused_scene(
        "light-like-shape.toml",
        &text,
        "blocker.name: must be unique, got blocker twice",
    );
}

const NAME_RULE: &str = "must be a non-empty name of letters, digits, '-' and '_', not camera, integrator or environment";

/// `--set camera.…` addresses the `[camera]` table, never a shape.
#[test]
fn a_shape_named_camera_is_refused() {
    let text = shadow_scene().replace("name = \"ground\"", "name = \"camera\"");
    refused_scene(
        "shape-camera.toml",
        &text,
        &format!("shape[0].name: {NAME_RULE}, got \"camera\""),
    );
}

#[test]
fn an_empty_name_is_refused() {
    let text = shadow_scene().replace("name = \"ground\"", "name = \"\"");
    refused_scene(
        "empty-name.toml",
        &text,
        &format!("shape[0].name: {NAME_RULE}, got \"\""),
    );
}

/// `--set a.b.radius=…` splits at the dots: a dotted name cannot be addressed.
#[test]
fn a_dotted_name_is_refused() {
    let text = shadow_scene().replace("name = \"blocker\"", "name = \"a.b\"");
    refused_scene(
        "dotted-name.toml",
        &text,
        &format!("shape[1].name: {NAME_RULE}, got \"a.b\""),
    );
}
