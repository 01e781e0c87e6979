//! The wavefront renderer gives the same bits as the per-pixel path wherever it applies:
//! every (tile, batch) unit's per-pixel moments and ray count, on `shadow.toml` and
//! variants of it (partial tiles, a short last batch, roulette from the first vertex, one
//! bounce, a one-sided blocker, a tiny light), for `light`, `bsdf`, `nee` and `mis`; its AVX2 and baseline
//! copies agree; and it declines the scenes and integrators it does not handle.

use mclab::math::simd::Width;
use mclab::tracer::integrator::{Integrator, IntegratorKind, Mutant};
use mclab::tracer::render::{render, tile_batch_scalar};
use mclab::tracer::scene::Scene;
use mclab::tracer::tiling::{SPP_BATCH, batch_count, tiles};
use mclab::tracer::wavefront::Wavefront;
use std::path::Path;

const SEED: u64 = 0x5eed_3a7e;

/// The integrators the wavefront runs.
const WAVE: [IntegratorKind; 4] = [
    IntegratorKind::Light,
    IntegratorKind::Bsdf,
    IntegratorKind::Nee,
    IntegratorKind::Mis,
];

fn scene(file: &str, extra: &[&str]) -> Scene {
    let sets: Vec<String> = extra.iter().map(|s| s.to_string()).collect();
    Scene::load(&Path::new("experiments/scenes").join(file), &sets).unwrap()
}

fn integrator(scene: &Scene, kind: IntegratorKind) -> Integrator {
    Integrator {
        kind,
        settings: scene.settings,
        mutant: Mutant::None,
    }
}

/// Every unit of a 37 × 29 render (partial tiles on two sides) with `2·SPP_BATCH + 5`
/// samples: the wavefront's moments and ray counts are the per-pixel path's, bit for bit.
/// Would catch any change of draw order, of an operation's order, of a check (back side,
/// edge-on light, occluder list, roulette) or of a ray count.
#[test]
fn same_bits_as_the_per_pixel_path() {
    let variants: [&[&str]; 6] = [
        &[],
        &["integrator.rr_start=1"],
        &["integrator.max_depth=1"],
        &["integrator.max_depth=5", "blocker.material.two_sided=false"],
        &["light.radius=0.05", "light.center=0.3,-0.2,2.5"],
        &["ground.material.albedo=0.9", "blocker.center=0.2,0.1,0.4"],
    ];
    let spp = 2 * SPP_BATCH + 5;
    let mut units = 0;
    for extra in variants {
        let mut sets = vec!["camera.width=37", "camera.height=29"];
        sets.extend_from_slice(extra);
        let s = scene("shadow.toml", &sets);
        for kind in WAVE {
            let it = integrator(&s, kind);
            let w = Wavefront::new(&s, &it).expect("shadow.toml is a wavefront scene");
            for (t, &tile) in tiles(37, 29).iter().enumerate() {
                for b in 0..batch_count(spp) {
                    let seed = SEED + t as u64;
                    let fast = w.tile_batch(&s, spp, seed, tile, b);
                    let slow = tile_batch_scalar(&s, &it, spp, seed, tile, b);
                    assert_eq!(
                        fast.1, slow.1,
                        "{kind:?} {extra:?} tile {tile:?} batch {b}: rays"
                    );
                    for (i, (f, p)) in fast.0.iter().zip(&slow.0).enumerate() {
                        assert_eq!(f, p, "{kind:?} {extra:?} tile {tile:?} batch {b} pixel {i}");
                    }
                    units += 1;
                }
            }
        }
    }
    assert_eq!(units, 6 * 4 * 6 * 3);
}

/// The AVX2 copy (picked at run time) and the baseline copy give the same bits; and a whole
/// render (wavefront inside) is the fold of its per-pixel units. Would catch a fused or
/// reordered operation in one copy.
#[test]
fn both_compiled_copies_and_the_render_agree() {
    let s = scene(
        "shadow.toml",
        &[
            "camera.width=24",
            "camera.height=20",
            "integrator.max_depth=5",
        ],
    );
    for kind in WAVE {
        let it = integrator(&s, kind);
        let w = Wavefront::new(&s, &it).unwrap();
        for &tile in &tiles(24, 20) {
            let a = w.tile_batch(&s, 9, SEED, tile, 0);
            let b = w
                .tile_batch_with(Width::Baseline, &s, 9, SEED, tile, 0)
                .expect("the baseline always runs");
            assert_eq!(a, b, "{kind:?} tile {tile:?}");
        }
        let r = render(&s, &it, 9, SEED, &|| {});
        let mut rays = 0;
        for &tile in &tiles(24, 20) {
            let (m, n) = tile_batch_scalar(&s, &it, 9, SEED, tile, 0);
            rays += n;
            let (x0, y0, x1, _) = tile;
            for (i, m) in m.iter().enumerate() {
                let tw = (x1 - x0) as usize;
                let (x, y) = (x0 as usize + i % tw, y0 as usize + i / tw);
                assert_eq!(&r.film.pixels[y * 24 + x], m, "{kind:?} pixel ({x}, {y})");
            }
        }
        assert_eq!(r.rays, rays);
    }
}

/// The wavefront takes only what it handles: `light`, `bsdf`, `nee` and `mis` without mutants on scenes of
/// rectangles and disks, diffuse, one disk light, no environment.
#[test]
fn declines_what_it_does_not_handle() {
    let s = scene("shadow.toml", &[]);
    for kind in IntegratorKind::ALL {
        let it = integrator(&s, kind);
        let expected = WAVE.contains(&kind);
        assert_eq!(Wavefront::new(&s, &it).is_some(), expected, "{kind:?}");
    }
    let mut it = integrator(&s, IntegratorKind::Nee);
    it.mutant = Mutant::NeeCountsLightTwice;
    assert!(Wavefront::new(&s, &it).is_none());
    for mutant in [Mutant::BsdfWrongPdf, Mutant::ForgetContinuationWeight] {
        let mut it = integrator(&s, IntegratorKind::Bsdf);
        it.mutant = mutant;
        assert!(Wavefront::new(&s, &it).is_none(), "{mutant:?}");
    }
    for file in [
        "caustic.toml",
        "cornell.toml",
        "environment.toml",
        "point-light.toml",
        "veach-mis.toml",
    ] {
        let s = scene(file, &[]);
        for kind in WAVE {
            assert!(
                Wavefront::new(&s, &integrator(&s, kind)).is_none(),
                "{file}"
            );
        }
    }
    let s = scene(
        "shadow.toml",
        &["blocker.material.type=phong", "blocker.material.exponent=8"],
    );
    assert!(Wavefront::new(&s, &integrator(&s, IntegratorKind::Light)).is_none());
}

/// Every compiled copy this CPU can run (baseline, AVX2, AVX-512) gives the per-pixel path's
/// bits, for `light`, `bsdf`, `nee` and `mis` with roulette from the first vertex, on partial tiles. Would
/// catch a copy whose kernels fuse, reorder or mask differently.
#[test]
fn every_width_gives_the_per_pixel_bits() {
    use mclab::math::simd::Width;
    let s = scene(
        "shadow.toml",
        &[
            "camera.width=21",
            "camera.height=19",
            "integrator.max_depth=5",
            "integrator.rr_start=1",
        ],
    );
    let mut ran = 0;
    for kind in WAVE {
        let it = integrator(&s, kind);
        let w = Wavefront::new(&s, &it).unwrap();
        for &tile in &tiles(21, 19) {
            let slow = tile_batch_scalar(&s, &it, 11, SEED, tile, 0);
            for width in Width::ALL {
                match w.tile_batch_with(width, &s, 11, SEED, tile, 0) {
                    Some(fast) => {
                        assert_eq!(fast, slow, "{kind:?} {width:?} tile {tile:?}");
                        ran += 1;
                    }
                    None => assert!(!width.available(), "{width:?}"),
                }
            }
        }
    }
    // The baseline always runs.
    assert!(ran >= 4 * 4);
}
