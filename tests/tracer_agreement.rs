//! The shipped glossy and box scenes, small: `bsdf`, `light`, `nee` and `mis` agree on the
//! image mean of direct lighting (`max_depth = 1`) — this exercises the Phong lobe's pdf,
//! sphere-cone and spherical-rectangle light sampling and their MIS weights — and `bsdf`,
//! `nee`, `mis` agree at full depth. Two-sample z tests against `mis` at a family level
//! α = 0.01, Šidák-corrected over every comparison in the test.

use mclab::stats::mean_test::two_sided_p;
use mclab::stats::sidak::sidak_alpha;
use mclab::tracer::film::PixelStats;
use mclab::tracer::integrator::{Integrator, IntegratorKind, Mutant};
use mclab::tracer::render::render;
use mclab::tracer::scene::Scene;
use std::path::Path;

const SEED: u64 = 0x5eed_a9ee;
const FAMILY_ALPHA: f64 = 0.01;

fn stats(scene: &Scene, kind: IntegratorKind, spp: u64, seed: u64) -> PixelStats {
    let it = Integrator {
        kind,
        settings: scene.settings,
        mutant: Mutant::None,
    };
    render(scene, &it, spp, seed, &|| {}).film.stats()
}

fn load(name: &str, extra: &[&str]) -> Scene {
    let mut sets = vec![
        "camera.width=24".to_string(),
        "camera.height=18".to_string(),
    ];
    sets.extend(extra.iter().map(|s| s.to_string()));
    Scene::load(Path::new(&format!("experiments/scenes/{name}.toml")), &sets).unwrap()
}

/// A scene, its `--set` overrides, and the integrators compared with `mis` at their spp.
type Case<'a> = (&'a str, &'a [&'a str], &'a [(IntegratorKind, u64)]);

#[test]
fn glossy_and_box_scenes_agree() {
    let cases: &[Case] = &[
        (
            "veach-mis",
            &["integrator.max_depth=1"],
            &[
                (IntegratorKind::Bsdf, 2048),
                (IntegratorKind::Light, 512),
                (IntegratorKind::Nee, 512),
            ],
        ),
        (
            "cornell",
            &["integrator.max_depth=1"],
            &[
                (IntegratorKind::Bsdf, 512),
                (IntegratorKind::Light, 128),
                (IntegratorKind::Nee, 128),
            ],
        ),
        (
            "cornell",
            &[],
            &[(IntegratorKind::Bsdf, 256), (IntegratorKind::Nee, 64)],
        ),
        (
            "environment",
            &[],
            &[(IntegratorKind::Bsdf, 256), (IntegratorKind::Nee, 64)],
        ),
    ];
    let total: usize = cases.iter().map(|c| c.2.len()).sum();
    let alpha = sidak_alpha(FAMILY_ALPHA, total);
    for (k, (name, sets, kinds)) in cases.iter().enumerate() {
        let scene = load(name, sets);
        let reference = stats(&scene, IntegratorKind::Mis, 512, SEED + 100 * k as u64);
        for (i, &(kind, spp)) in kinds.iter().enumerate() {
            let s = stats(&scene, kind, spp, SEED + 100 * k as u64 + 1 + i as u64);
            let z = (s.mean - reference.mean)
                / (s.variance_of_mean + reference.variance_of_mean).sqrt();
            let p = two_sided_p(z);
            eprintln!(
                "{name} {sets:?} {}: {} ± {} vs mis {} ± {}: p = {p}",
                kind.name(),
                s.mean,
                s.variance_of_mean.sqrt(),
                reference.mean,
                reference.variance_of_mean.sqrt()
            );
            assert!(p >= alpha, "{name} {sets:?} {}: p = {p}", kind.name());
        }
    }
}
