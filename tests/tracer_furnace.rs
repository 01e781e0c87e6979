//! White furnace: inside a closed, inward-facing sphere of albedo `a` emitting `Le`,
//! the radiance along every ray is `Le/(1 − a)` (`Le·(1 + a)` for the direct-only `light`
//! integrator). Each integrator is z-tested against the exact value at a family level
//! α = 0.01, Šidák-corrected over the tests in the family; the mutants must be rejected by
//! the same test.

use mclab::stats::mean_test::two_sided_p;
use mclab::stats::sidak::sidak_alpha;
use mclab::tracer::integrator::{Integrator, IntegratorKind, Mutant};
use mclab::tracer::render::render;
use mclab::tracer::scene::Scene;
use std::path::Path;

const SEED: u64 = 0x5eed_f0a0;
const FAMILY_ALPHA: f64 = 0.01;
const ALBEDO: f64 = 0.8;
const LE: f64 = 0.5;

fn furnace(extra: &[&str]) -> Scene {
    let text = format!(
        r#"
[camera]
eye = [0.1, -0.2, 0.05]
look_at = [0.3, 1.0, 0.2]
fov_deg = 70.0
width = 16
height = 16

[integrator]
max_depth = 1000
rr_start = 3

[[shape]]
name = "furnace"
type = "sphere"
center = [0.0, 0.0, 0.0]
radius = 1.0
reverse_orientation = true
emission = {LE}
material = {{ type = "diffuse", albedo = {ALBEDO} }}
"#
    );
    let sets: Vec<String> = extra.iter().map(|s| s.to_string()).collect();
    Scene::from_toml(&text, &sets, Path::new(".")).unwrap()
}

/// `(mean, standard error, p-value)` of the image mean against `exact`.
fn z_test(
    scene: &Scene,
    kind: IntegratorKind,
    mutant: Mutant,
    spp: u64,
    exact: f64,
) -> (f64, f64, f64) {
    let it = Integrator {
        kind,
        settings: scene.settings,
        mutant,
    };
    let r = render(scene, &it, spp, SEED, &|| {});
    let s = r.film.stats();
    // The direct-only `light` estimator has zero variance in the furnace (cos·cos/d² is
    // constant inside a sphere): floor the error bar at 1e-12 relative for rounding.
    let se = s.variance_of_mean.sqrt().max(1e-12 * exact);
    assert!(s.mean.is_finite() && se.is_finite());
    (s.mean, se, two_sided_p((s.mean - exact) / se))
}

fn exact(kind: IntegratorKind) -> f64 {
    match kind {
        IntegratorKind::Light => LE * (1.0 + ALBEDO),
        _ => LE / (1.0 - ALBEDO),
    }
}

#[test]
fn every_integrator_passes_the_white_furnace() {
    let scene = furnace(&[]);
    let alpha = sidak_alpha(FAMILY_ALPHA, IntegratorKind::ALL.len());
    for kind in IntegratorKind::ALL {
        // 512 spp: at 256 the hemisphere integrator's error bar (heavy-tailed Russian-roulette
        // paths) is 0.017–0.029 over seeds, straddling the 1% guard below (2 of 12 seeds
        // above it, this seed's among them at 0.0259); at 512 it is 0.012–0.020.
        let (m, se, p) = z_test(&scene, kind, Mutant::None, 512, exact(kind));
        eprintln!(
            "furnace {}: mean {m} ± {se}, exact {}, p = {p}",
            kind.name(),
            exact(kind)
        );
        assert!(
            p >= alpha,
            "{}: mean {m} ± {se} vs {}: p = {p}",
            kind.name(),
            exact(kind)
        );
        assert!(
            se < 0.01 * exact(kind),
            "{}: error bar too wide to be a test",
            kind.name()
        );
    }
}

/// Roulette from the first vertex on, and a furnace where the roulette weight matters
/// more (rr_start = 1): still unbiased.
#[test]
fn roulette_from_the_first_vertex_is_unbiased() {
    let scene = furnace(&["integrator.rr_start=1"]);
    let alpha = sidak_alpha(FAMILY_ALPHA, IntegratorKind::ALL.len());
    for kind in IntegratorKind::ALL {
        // 512 spp: at 256 the hemisphere integrator's error bar (heavy-tailed Russian-roulette
        // paths) is 0.017–0.029 over seeds, straddling the 1% guard below (2 of 12 seeds
        // above it, this seed's among them at 0.0259); at 512 it is 0.012–0.020.
        let (m, se, p) = z_test(&scene, kind, Mutant::None, 512, exact(kind));
        assert!(
            p >= alpha,
            "{}: mean {m} ± {se} vs {}: p = {p}",
            kind.name(),
            exact(kind)
        );
    }
}

/// The mutants are rejected by the same test at the same α, at the spp stated.
#[test]
fn furnace_rejects_the_mutants() {
    let scene = furnace(&[]);
    let cases = [
        // Forgetting 1/pc: caught at 16 spp (4096 samples).
        (IntegratorKind::Bsdf, Mutant::ForgetContinuationWeight, 16),
        (
            IntegratorKind::Hemisphere,
            Mutant::ForgetContinuationWeight,
            16,
        ),
        // nee counting emission after diffuse vertices too: caught at 4 spp.
        (IntegratorKind::Nee, Mutant::NeeCountsLightTwice, 4),
    ];
    let alpha = sidak_alpha(FAMILY_ALPHA, cases.len() + 1);
    for (kind, mutant, spp) in cases {
        let (m, se, p) = z_test(&scene, kind, mutant, spp, exact(kind));
        eprintln!(
            "mutant {mutant:?} on {}: mean {m} ± {se}, p = {p}",
            kind.name()
        );
        assert!(
            p < alpha,
            "{mutant:?} on {} not caught at {spp} spp: mean {m} ± {se}, p = {p}",
            kind.name()
        );
    }
    // bsdf dividing by 1/(2π) instead of cos θ/π multiplies each bounce by 4a/3 on average:
    // at a = 0.8 that exceeds 1 (infinite mean, a weak z test), so this mutant is tested in
    // a furnace of albedo 0.5 (mean Le/(1 − 2/3) = 1.5 instead of Le/(1 − a) = 1): caught at 4 spp.
    let a = 0.5;
    let scene = furnace(&["furnace.material.albedo=0.5"]);
    let (m, se, p) = z_test(
        &scene,
        IntegratorKind::Bsdf,
        Mutant::BsdfWrongPdf,
        4,
        LE / (1.0 - a),
    );
    eprintln!("mutant BsdfWrongPdf on bsdf: mean {m} ± {se}, p = {p}");
    assert!(
        p < alpha,
        "BsdfWrongPdf not caught at 4 spp: mean {m} ± {se}, p = {p}"
    );
    // …while the correct bsdf passes that furnace.
    let (m, se, p) = z_test(
        &scene,
        IntegratorKind::Bsdf,
        Mutant::None,
        4,
        LE / (1.0 - a),
    );
    assert!(
        p >= sidak_alpha(FAMILY_ALPHA, 1),
        "bsdf at a = 0.5: mean {m} ± {se}, p = {p}"
    );
}

/// A render's checkpoints are renders at their spp: in the furnace every pixel's samples
/// are alike (one exact value `μ = Le/(1 − a)` and one per-sample variance `σ²`), so the
/// squared error `e² = (x̄ₖ − μ)²` of a pixel at checkpoint `k` (`nₖ` spp) has mean
/// `σ²/nₖ`, and relMSE against the exact image is `mean(e²)/(μ² + 0.01)`. At each of the
/// 7 checkpoints of a 112-spp `bsdf` render (16 × 16, seed `0x5eed_f0a0`), the mean of
/// the 256 pixels' `e²` is z-tested against `σ̂²/nₖ` (`σ̂²` the render's pooled per-sample
/// variance; the z uses the pixels' own spread of `e²`, so no normality of `e²` is
/// assumed), Šidák over the 14 tests (these and the wrong ladder's) at family α = 0.01
/// (valid for correlated two-sided tests of jointly normal statistics, Šidák 1967: the
/// checkpoints are nested). The planted wrong ladder, each pass's film alone labelled
/// with the cumulative spp (a checkpoint that forgets the earlier passes), must be
/// rejected by the same test at every checkpoint from the second on (its error stays at
/// one batch's, 2× to 7× the label's). Then the time to a
/// target is read off the ladder with a synthetic clock (1 ms per spp; tests time
/// nothing): the target is the relMSE expected at 56 spp, and the answer must be measured
/// between the checkpoints bracketing it, 48 and 64 spp (32–80 ms allowing the noise
/// the z tests admit); on the wrong ladder no checkpoint reaches it and the answer is
/// beyond twice the longest.
#[test]
fn checkpoint_rel_mse_falls_as_one_over_spp() {
    use mclab::harness::compare::{REL_MSE_EPSILON, rel_mse};
    use mclab::report::against::Rung;
    use mclab::report::sections::versus::{TimeToTarget, time_to_rel_mse};
    use mclab::tracer::film::Film;
    use mclab::tracer::render::{render_timed, tile_batch};
    use mclab::tracer::tiling::{SPP_BATCH, tiles};
    const SPP: u64 = 112;
    let scene = furnace(&[]);
    let it = Integrator {
        kind: IntegratorKind::Bsdf,
        settings: scene.settings,
        mutant: Mutant::None,
    };
    let mu = exact(IntegratorKind::Bsdf);
    let mut ladder: Vec<(u64, Vec<f64>)> = Vec::new();
    let (whole, _) = render_timed(
        &scene,
        &it,
        SPP,
        SEED,
        &|| {},
        Some(&mut |c| ladder.push((c.spp, c.film.mean_image()))),
    );
    let sigma2 = whole.film.stats().mean_sample_variance;
    // The wrong ladder: pass k's batch alone (one tile: one pass per batch).
    let wrong: Vec<(u64, Vec<f64>)> = ladder
        .iter()
        .enumerate()
        .map(|(b, (n, _))| {
            let mut f = Film::new(16, 16);
            let t = tiles(16, 16)[0];
            f.merge_tile(t, &tile_batch(&scene, &it, SPP, SEED, t, b as u64).0);
            (*n, f.mean_image())
        })
        .collect();
    assert_eq!(ladder.len(), 7);
    let alpha = sidak_alpha(FAMILY_ALPHA, 2 * ladder.len());
    let p_of = |n: u64, img: &[f64]| {
        let e2: Vec<f64> = img.iter().map(|x| (x - mu) * (x - mu)).collect();
        let m = e2.iter().sum::<f64>() / e2.len() as f64;
        let var = e2.iter().map(|e| (e - m) * (e - m)).sum::<f64>() / (e2.len() - 1) as f64;
        let z = (m - sigma2 / n as f64) / (var / e2.len() as f64).sqrt();
        two_sided_p(z)
    };
    for (n, img) in &ladder {
        let p = p_of(*n, img);
        eprintln!("checkpoint at {n} spp: p = {p}");
        assert!(p >= alpha, "checkpoint at {n} spp: p = {p}");
    }
    // Its first checkpoint is the correct one's; every later one must be rejected.
    assert_eq!(wrong[0], ladder[0]);
    for (n, img) in &wrong[1..] {
        let p = p_of(*n, img);
        eprintln!("per-pass film labelled {n} spp: p = {p}");
        assert!(p < alpha, "the per-pass film labelled {n} spp: p = {p}");
    }
    let rungs = |l: &[(u64, Vec<f64>)]| -> Vec<Rung> {
        l.iter()
            .map(|(n, img)| {
                let r = rel_mse(img, &vec![mu; img.len()]);
                Rung {
                    spp: *n,
                    seconds: 1e-3 * *n as f64,
                    rel_mse: r,
                    own_rel_mse: r,
                }
            })
            .collect()
    };
    let target = sigma2 / (56.0 * (mu * mu + REL_MSE_EPSILON));
    let good = time_to_rel_mse(&rungs(&ladder), target);
    eprintln!("time to the 56-spp relMSE: {good:?}");
    assert!(
        matches!(good, TimeToTarget::Within(t) if (0.032..=0.080).contains(&t)),
        "{good:?}"
    );
    let bad = time_to_rel_mse(&rungs(&wrong), target);
    assert!(matches!(bad, TimeToTarget::Longer(..)), "{bad:?}");
    assert_eq!(SPP_BATCH * 7, SPP);
}
