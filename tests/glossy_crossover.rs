//! The crossover the report's `glossy-crossover` figure draws (experiments/scenes/glossy.toml,
//! the `limitations` experiment): on a Phong plate reflecting a disk light, light sampling has
//! the lower pixel variance at exponent 1 and BSDF sampling at exponent 10⁴, and `mis` is
//! within 2× of the better of the two at both ends (Veach 1997, fig. 9.2).
//!
//! Each claim compares mean per-pixel sample variances of renders with fixed seeds (64², 16
//! spp). The claims ask for a factor of 10; at this seed and size the winner's variance is
//! 5·10³ times lower at exponent 1 and 1.3·10² times lower at 10⁴, so the margins hold far
//! beyond any seed's spread. The same comparison rejects `bsdf` with the planted wrong
//! density (`Mutant::BsdfWrongPdf`: the uniform hemisphere's `1/(2π)` in place of the
//! lobe's): at exponent 10⁴ its pixel variance is about 9·10⁶ against light sampling's 14,
//! caught at this size (16 spp, 64²).

use mclab::tracer::integrator::{Integrator, IntegratorKind, Mutant};
use mclab::tracer::render::render;
use mclab::tracer::scene::Scene;
use std::path::Path;

const SEED: u64 = 0x5eed_9105;
const SPP: u64 = 16;
/// The factor by which the winning technique must beat the other.
const MARGIN: f64 = 10.0;

fn scene(exponent: f64) -> Scene {
    let sets = [
        "camera.width=64".to_string(),
        "camera.height=64".to_string(),
        format!("plate.material.exponent={exponent}"),
    ];
    Scene::load(Path::new("experiments/scenes/glossy.toml"), &sets).unwrap()
}

/// Mean per-pixel sample variance of `kind` (with `mutant`) on the plate of `exponent`.
fn variance(exponent: f64, kind: IntegratorKind, mutant: Mutant) -> f64 {
    let s = scene(exponent);
    let it = Integrator {
        kind,
        settings: s.settings,
        mutant,
    };
    let v = render(&s, &it, SPP, SEED, &|| {})
        .film
        .stats()
        .mean_sample_variance;
    assert!(v.is_finite() && v > 0.0, "{kind:?} at {exponent}: {v}");
    v
}

#[test]
fn light_sampling_wins_on_a_wide_lobe_and_bsdf_sampling_on_a_sharp_one() {
    use IntegratorKind::{Bsdf, Light, Mis};
    let none = Mutant::None;
    let (light_1, bsdf_1, mis_1) = (
        variance(1.0, Light, none),
        variance(1.0, Bsdf, none),
        variance(1.0, Mis, none),
    );
    assert!(
        MARGIN * light_1 < bsdf_1,
        "exponent 1: light {light_1:e} should beat bsdf {bsdf_1:e} by {MARGIN}×"
    );
    assert!(
        mis_1 < 2.0 * light_1,
        "exponent 1: mis {mis_1:e} vs light {light_1:e}"
    );

    let (light_n, bsdf_n, mis_n) = (
        variance(1e4, Light, none),
        variance(1e4, Bsdf, none),
        variance(1e4, Mis, none),
    );
    assert!(
        MARGIN * bsdf_n < light_n,
        "exponent 1e4: bsdf {bsdf_n:e} should beat light {light_n:e} by {MARGIN}×"
    );
    assert!(
        mis_n < 2.0 * bsdf_n,
        "exponent 1e4: mis {mis_n:e} vs bsdf {bsdf_n:e}"
    );

    // The planted wrong density fails the sharp-lobe claim.
    let wrong = variance(1e4, Bsdf, Mutant::BsdfWrongPdf);
    eprintln!(
        "exponent 1: light {light_1:e}, bsdf {bsdf_1:e}, mis {mis_1:e}; exponent 1e4: light \
         {light_n:e}, bsdf {bsdf_n:e}, mis {mis_n:e}, wrong-pdf bsdf {wrong:e}"
    );
    assert!(
        MARGIN * wrong >= light_n,
        "the wrong-pdf bsdf {wrong:e} passed against light {light_n:e}"
    );
}
