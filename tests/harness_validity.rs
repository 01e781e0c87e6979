//! Validity of the harness itself: calibration of the p-values of a correct estimator over
//! many seeds, mutants rejected, and results independent of the thread count.

use glam::{DVec2, DVec3};
use mclab::case::{DiskLight, LightCase};
use mclab::catalog::estimate;
use mclab::estimator::mis::Heuristic;
use mclab::estimator::run::run;
use mclab::estimator::technique::Technique;
use mclab::estimator::verdict::{ALPHA, report_from_run};
use mclab::estimator::{Estimator, ratio};
use mclab::params::Params;
use mclab::points::PointSet;
use mclab::stats::ks::ks_uniform;
use mclab::stats::mean_test::Verdict;
use mclab::stats::sidak::binomial_band;
use mclab::warp::Warp;
use mclab::warp::disk::DiskArea;

const SEED: u64 = 0x5eed_0004;

#[test]
fn p_values_of_a_correct_estimator_are_uniform() {
    // 200 seeds × 20 000 samples of light-area on an offset disk; α for the KS test 0.001,
    // the band of rejections at level 0.999 — both fixed before the run.
    const SEEDS: u64 = 200;
    let params = Params::from_pairs([("center", "0.7,0.2,2")]);
    let mut p = Vec::new();
    for s in 0..SEEDS {
        let r = estimate(
            "disk",
            &params,
            "light-area",
            PointSet::Independent,
            20_000,
            SEED + s,
        )
        .unwrap();
        assert!(r.reasons.is_empty());
        p.push(r.p_value);
    }
    let ks = ks_uniform(&p);
    assert!(ks.p_value >= 0.001, "KS p = {}", ks.p_value);
    let rejected = p.iter().filter(|&&x| x < ALPHA).count() as u64;
    let (lo, hi) = binomial_band(SEEDS, ALPHA, 0.999);
    assert!(
        (lo..=hi).contains(&rejected),
        "{rejected} rejections, band [{lo}, {hi}]"
    );
}

/// A tilted, offset disk: `cos θ′` varies over it, so Jacobian mistakes show.
fn disk() -> DiskLight {
    DiskLight::new(
        DVec3::new(0.3, 0.0, 1.5),
        DVec3::new(-0.6, 0.2, -1.0),
        0.6,
        1.0,
        DVec3::Z,
    )
    .unwrap()
}

/// Area sampling with a deliberately wrong density.
struct AreaMutant {
    light: DiskLight,
    warp: DiskArea,
    /// `true`: `pdf_ω = pdf_A` (area density used as solid-angle density);
    /// `false`: `pdf_ω = pdf_A·d²` (the `cos θ′` of the Jacobian forgotten).
    wrong_measure: bool,
}

impl Estimator for AreaMutant {
    fn dims(&self) -> usize {
        2
    }
    fn eval(&self, u: &[f64]) -> f64 {
        let s = self.warp.sample(DVec2::new(u[0], u[1]));
        let d2 = s.x.length_squared();
        let wi = s.x / d2.sqrt();
        let f = self.light.integrand(wi);
        let pdf = if self.wrong_measure {
            s.pdf
        } else {
            s.pdf * d2
        };
        ratio(f, pdf)
    }
}

/// Multi-sample MIS of cosine and area sampling with a deliberate mistake.
struct MisMutant {
    light: DiskLight,
    cos: Technique,
    area: Technique,
    /// `true`: the light branch gets weight 1 (weights sum to `1 + w_cos`);
    /// `false`: the cosine branch forgets its `1/pdf`.
    bad_weights: bool,
}

impl Estimator for MisMutant {
    fn dims(&self) -> usize {
        4
    }
    fn eval(&self, u: &[f64]) -> f64 {
        let h = Heuristic::Balance;
        let sa = self.cos.sample(&self.light, DVec2::new(u[0], u[1]));
        let wa = h.weight(sa.pdf, self.area.pdf(&self.light, sa.wi));
        let ya = if self.bad_weights {
            ratio(sa.value, sa.pdf) * wa
        } else {
            sa.value * wa
        };
        let sb = self.area.sample(&self.light, DVec2::new(u[2], u[3]));
        let wb = if self.bad_weights {
            1.0
        } else {
            h.weight(sb.pdf, self.cos.pdf(&self.light, sb.wi))
        };
        ya + ratio(sb.value, sb.pdf) * wb
    }
}

/// The verdict of `est` at `samples` samples on the mutant disk.
fn verdict(est: &dyn Estimator, samples: u64) -> Verdict {
    let d = disk();
    let r = run(est, PointSet::Independent, samples, SEED);
    report_from_run(
        "disk",
        &Params::default(),
        "mutant",
        PointSet::Independent,
        SEED,
        d.exact_irradiance(),
        &r,
    )
    .verdict
}

#[test]
fn mutants_are_rejected_at_100k_samples() {
    const N: u64 = 100_000;
    let d = disk();
    let warp = DiskArea::new(d.center(), d.normal(), d.radius()).unwrap();
    let cos = Technique::cosine_hemisphere(DVec3::Z);
    let area = Technique::disk_area(&d).unwrap();
    // The correct estimators on the same disk pass at N (so the rejections below are due to
    // the mutations).
    let ok = mclab::estimator::single::Single::new(d.clone(), area.clone());
    assert_eq!(verdict(&ok, N), Verdict::Consistent);
    let ok = mclab::estimator::mis::MultiSample::new(
        d.clone(),
        cos.clone(),
        area.clone(),
        Heuristic::Balance,
    );
    assert_eq!(verdict(&ok, N), Verdict::Consistent);
    for wrong_measure in [false, true] {
        let m = AreaMutant {
            light: d.clone(),
            warp,
            wrong_measure,
        };
        assert_eq!(
            verdict(&m, N),
            Verdict::Biased,
            "area mutant {wrong_measure}"
        );
    }
    for bad_weights in [false, true] {
        let m = MisMutant {
            light: d.clone(),
            cos: cos.clone(),
            area: area.clone(),
            bad_weights,
        };
        assert_eq!(verdict(&m, N), Verdict::Biased, "MIS mutant {bad_weights}");
    }
}

#[test]
fn results_are_identical_for_one_and_two_threads() {
    type Run = (
        &'static str,
        Vec<(&'static str, &'static str)>,
        &'static str,
        PointSet,
    );
    let cases: Vec<Run> = vec![
        (
            "disk",
            vec![("center", "0.7,0.2,2")],
            "light-area",
            PointSet::Independent,
        ),
        ("sphere", vec![], "mis-power", PointSet::Stratified),
        ("polygon", vec![], "mis-one-sample", PointSet::Sobol),
        ("bump", vec![], "tabulated", PointSet::Independent),
    ];
    for (case, pairs, name, points) in cases {
        // 300 000 samples: 74 batches, the last one partial.
        let go = |threads: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| {
                    let params = Params::from_pairs(pairs.clone());
                    estimate(case, &params, name, points, 300_000, SEED).unwrap()
                })
        };
        let (mut a, mut b) = (go(1), go(2));
        for r in [&mut a, &mut b] {
            r.seconds = 0.0;
            r.ns_per_sample = 0.0;
            r.efficiency = None;
            r.efficiency_ci = None;
            r.time_to_1pct = None;
        }
        assert_eq!(a, b, "{case} {name}");
        assert_eq!(a.mean.to_bits(), b.mean.to_bits());
    }
}
