//! On `shadow.toml` (32 × 32 via `--set`), all integrators agree: two-sample z tests of the
//! mean radiance over pixel regions (penumbra, fully lit, umbra, lit blocker top), at a
//! family level α = 0.01 Šidák-corrected over every comparison in a test. Images are the
//! same bits whatever the thread count.

use mclab::stats::mean_test::two_sided_p;
use mclab::stats::sidak::sidak_alpha;
use mclab::tracer::film::{PixelStats, Region};
use mclab::tracer::integrator::{Integrator, IntegratorKind, Mutant};
use mclab::tracer::render::render;
use mclab::tracer::scene::Scene;
use std::path::Path;

const SEED: u64 = 0x5eed_5ad0;
const FAMILY_ALPHA: f64 = 0.01;

/// Regions of the 32 × 32 image (x0, y0 inclusive; x1, y1 exclusive; y down), read off a
/// light-sampled render: the blocker's shadow on the ground is columns 12–19, rows 14–17.
const REGIONS: [(&str, Region); 4] = [
    (
        "penumbra",
        Region {
            x0: 9,
            y0: 14,
            x1: 11,
            y1: 18,
        },
    ),
    (
        "umbra",
        Region {
            x0: 12,
            y0: 14,
            x1: 20,
            y1: 18,
        },
    ),
    (
        "lit",
        Region {
            x0: 12,
            y0: 21,
            x1: 20,
            y1: 25,
        },
    ),
    (
        "blocker",
        Region {
            x0: 12,
            y0: 7,
            x1: 20,
            y1: 10,
        },
    ),
];

fn shadow(extra: &[&str]) -> Scene {
    let mut sets = vec![
        "camera.width=32".to_string(),
        "camera.height=32".to_string(),
    ];
    sets.extend(extra.iter().map(|s| s.to_string()));
    Scene::load(Path::new("experiments/scenes/shadow.toml"), &sets).unwrap()
}

fn stats(
    scene: &Scene,
    kind: IntegratorKind,
    mutant: Mutant,
    spp: u64,
    seed: u64,
) -> Vec<PixelStats> {
    let it = Integrator {
        kind,
        settings: scene.settings,
        mutant,
    };
    let r = render(scene, &it, spp, seed, &|| {});
    assert!(
        r.film
            .pixels
            .iter()
            .all(|p| p.mean().is_finite() && p.m2().is_finite())
    );
    REGIONS
        .iter()
        .map(|(_, reg)| r.film.region_stats(*reg))
        .collect()
}

/// The two-sample p-value of `a` and `b` (independent renders); two zero-variance
/// estimates must agree to 1e-12.
fn p_two_sample(a: &PixelStats, b: &PixelStats) -> f64 {
    let v = a.variance_of_mean + b.variance_of_mean;
    if v == 0.0 {
        let scale = a.mean.abs().max(b.mean.abs()).max(1e-300);
        return if (a.mean - b.mean).abs() <= 1e-12 * scale {
            1.0
        } else {
            0.0
        };
    }
    two_sided_p((a.mean - b.mean) / v.sqrt())
}

/// Every pair (integrator, mis) over every region; returns the smallest p and its label.
fn compare(
    scene: &Scene,
    kinds: &[(IntegratorKind, Mutant, u64)],
    reference_spp: u64,
) -> Vec<(String, f64)> {
    let reference = stats(
        scene,
        IntegratorKind::Mis,
        Mutant::None,
        reference_spp,
        SEED,
    );
    let mut out = Vec::new();
    for (i, &(kind, mutant, spp)) in kinds.iter().enumerate() {
        let s = stats(scene, kind, mutant, spp, SEED + 1 + i as u64);
        for (j, (name, _)) in REGIONS.iter().enumerate() {
            let p = p_two_sample(&s[j], &reference[j]);
            eprintln!(
                "{} {mutant:?} {name}: {} ± {} vs mis {} ± {}: p = {p}",
                kind.name(),
                s[j].mean,
                s[j].variance_of_mean.sqrt(),
                reference[j].mean,
                reference[j].variance_of_mean.sqrt()
            );
            out.push((format!("{} {mutant:?} {name}", kind.name()), p));
        }
    }
    out
}

/// Direct lighting only (`max_depth = 1`): all five integrators estimate the same thing.
#[test]
fn all_integrators_agree_on_direct_lighting() {
    let scene = shadow(&["integrator.max_depth=1"]);
    let kinds = [
        (IntegratorKind::Hemisphere, Mutant::None, 1024),
        (IntegratorKind::Bsdf, Mutant::None, 1024),
        (IntegratorKind::Light, Mutant::None, 256),
        (IntegratorKind::Nee, Mutant::None, 256),
    ];
    let results = compare(&scene, &kinds, 256);
    let alpha = sidak_alpha(FAMILY_ALPHA, results.len());
    for (label, p) in results {
        assert!(p >= alpha, "{label}: p = {p} < {alpha}");
    }
}

/// Full global illumination (depth 64, roulette from vertex 3): every integrator but the
/// direct-only `light` agrees with `mis`; the nee mutant that counts light twice does not.
#[test]
fn global_illumination_integrators_agree_and_reject_the_double_count() {
    let scene = shadow(&[]);
    let kinds = [
        (IntegratorKind::Hemisphere, Mutant::None, 1024),
        (IntegratorKind::Bsdf, Mutant::None, 1024),
        (IntegratorKind::Nee, Mutant::None, 256),
    ];
    let results = compare(&scene, &kinds, 256);
    let alpha = sidak_alpha(FAMILY_ALPHA, results.len() + 1);
    for (label, p) in &results {
        assert!(*p >= alpha, "{label}: p = {p} < {alpha}");
    }
    // The double-counting nee is caught on the lit ground at 64 spp (at 16 spp p ≈ 8e-4, too
    // close to α for a reliable test).
    let bad = compare(
        &scene,
        &[(IntegratorKind::Nee, Mutant::NeeCountsLightTwice, 64)],
        256,
    );
    let lit = bad.iter().find(|(l, _)| l.ends_with("lit")).unwrap();
    assert!(lit.1 < alpha, "{}: p = {} not rejected", lit.0, lit.1);
}

/// The same image bits with 1 and with 2 threads, for every integrator.
#[test]
fn images_do_not_depend_on_the_thread_count() {
    let scene = shadow(&["camera.width=24", "camera.height=20"]);
    for kind in IntegratorKind::ALL {
        let it = Integrator {
            kind,
            settings: scene.settings,
            mutant: Mutant::None,
        };
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| render(&scene, &it, 8, SEED, &|| {}))
        };
        let (a, b) = (run(1), run(2));
        let bits = |r: &mclab::tracer::render::Rendered| -> Vec<(u64, u64, u64)> {
            r.film
                .pixels
                .iter()
                .map(|p| (p.count(), p.mean().to_bits(), p.m2().to_bits()))
                .collect()
        };
        assert_eq!(bits(&a), bits(&b), "{}", kind.name());
        assert_eq!(a.rays, b.rays);
        // A different seed gives a different image (the test can fail).
        let c = render(&scene, &it, 8, SEED + 1, &|| {});
        assert_ne!(bits(&a), bits(&c), "{}", kind.name());
    }
}
