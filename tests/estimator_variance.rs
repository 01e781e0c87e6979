//! Exact variances against measurement (Bonett intervals), zero-variance estimators, the
//! infinite-variance and rare-hit cases reported `unreliable` with their reasons.

use glam::DVec3;
use mclab::case::{DiskLight, Sky, SphereLight};
use mclab::catalog::cases;
use mclab::catalog::estimate;
use mclab::params::Params;
use mclab::points::PointSet;
use mclab::stats::mean_test::Verdict;
use mclab::stats::sidak::sidak_alpha;

const SEED: u64 = 0x5eed_0003;

/// Three interval checks below; family level 0.01, Šidák per check, fixed before the run.
fn level() -> f64 {
    1.0 - sidak_alpha(0.01, 3)
}

fn check_variance(case: &str, pairs: Vec<(&str, &str)>, estimator: &str, exact_var: f64) {
    let params = Params::from_pairs(pairs);
    let r = estimate(
        case,
        &params,
        estimator,
        PointSet::Independent,
        2_000_000,
        SEED,
    )
    .unwrap();
    // Recompute Bonett's interval at the family level from the same run.
    let (c, e) = mclab::catalog::build(case, &params, estimator).unwrap();
    let run = mclab::estimator::run::run(&e, PointSet::Independent, 2_000_000, SEED);
    assert_eq!(run.moments.mean(), r.mean);
    assert_eq!(c.exact(), r.exact);
    let ci = mclab::stats::variance_ci::variance_ci(&run.moments, level());
    assert!(
        ci.contains(exact_var),
        "{case} {estimator}: exact variance {exact_var:e} outside Bonett {:?} (measured {:e})",
        ci,
        r.variance
    );
    // And the interval is informative: within ±2% of the exact variance.
    assert!(ci.hi - ci.lo < 0.04 * exact_var);
}

#[test]
fn coaxial_disk_area_sampling_variance_matches_closed_form() {
    let disk = DiskLight::coaxial(1.0, 0.8, 1.0, 0.0).unwrap();
    let e = disk.exact_irradiance();
    let var = disk.area_sampling_second_moment().unwrap() - e * e;
    check_variance(
        "disk",
        vec![("center", "0,0,1"), ("radius", "0.8")],
        "light-area",
        var,
    );
}

#[test]
fn facing_sphere_cone_sampling_variance_matches_closed_form() {
    let s = SphereLight::new(DVec3::new(0.3, 0.0, 1.5), 0.9, 1.0, DVec3::Z).unwrap();
    let e = s.exact_irradiance();
    let var = s.cone_sampling_second_moment().unwrap() - e * e;
    check_variance(
        "sphere",
        vec![("center", "0.3,0,1.5"), ("radius", "0.9")],
        "light-solid-angle",
        var,
    );
}

#[test]
fn sky_uniform_hemisphere_variance_is_pi_squared_over_three() {
    let sky = Sky::new(1.0, DVec3::Z).unwrap();
    let var = sky.uniform_hemisphere_variance();
    assert!((var - std::f64::consts::PI.powi(2) / 3.0).abs() < 1e-15);
    check_variance("sky", vec![], "uniform-hemisphere", var);
}

#[test]
fn zero_variance_estimators_have_rounding_level_variance() {
    type Run = (
        &'static str,
        Vec<(&'static str, &'static str)>,
        &'static str,
    );
    let runs: Vec<Run> = vec![
        ("power", vec![("a", "2")], "ideal"),
        ("power", vec![("a", "-0.6")], "ideal"),
        ("square", vec![], "ideal"),
        ("sine", vec![], "ideal"),
        ("bump", vec![], "ideal"),
        ("exp", vec![], "ideal"),
        ("step", vec![], "ideal"),
        ("step", vec![], "tabulated"),
        ("cosine-power", vec![("exponent", "4")], "cosine-power-lobe"),
        (
            "sky",
            vec![("receiver_normal", "1,2,3")],
            "cosine-hemisphere",
        ),
    ];
    for (case, pairs, name) in runs {
        let params = Params::from_pairs(pairs);
        let r = estimate(case, &params, name, PointSet::Independent, 100_000, SEED).unwrap();
        let exact = cases::build(case, &params).unwrap().exact();
        assert_eq!(r.verdict, Verdict::Consistent, "{case} {name}: {r:?}");
        assert!(
            r.variance.sqrt() <= 1e-13 * exact,
            "{case} {name}: variance {:e}",
            r.variance
        );
        assert!(r.reasons[0].starts_with("zero variance"), "{case} {name}");
        assert_eq!(r.efficiency, None, "unbounded efficiency is null");
    }
}

#[test]
fn infinite_variance_is_unreliable_with_the_reason() {
    for a in ["-0.5", "-0.75"] {
        let params = Params::from_pairs([("a", a)]);
        let r = estimate(
            "power",
            &params,
            "uniform",
            PointSet::Independent,
            1_000_000,
            SEED,
        )
        .unwrap();
        assert_eq!(r.verdict, Verdict::Unreliable, "a = {a}: {r:?}");
        assert!(
            r.reasons
                .iter()
                .any(|s| s.contains("infinite variance") || s.contains("unstable variance")),
            "a = {a}: {:?}",
            r.reasons
        );
    }
}

#[test]
fn rare_hits_are_unreliable() {
    // Uniform-hemisphere sampling of a disk of radius 0.01 at distance 1: Ω ≈ 3.1e-4 sr, so
    // 10⁴ samples expect about 0.5 hits.
    let params = Params::from_pairs([("center", "0,0,1"), ("radius", "0.01")]);
    let r = estimate(
        "disk",
        &params,
        "uniform-hemisphere",
        PointSet::Independent,
        10_000,
        SEED,
    )
    .unwrap();
    assert_eq!(r.verdict, Verdict::Unreliable, "{r:?}");
    assert!(
        r.reasons.iter().any(|s| s.contains("non-zero samples")),
        "{:?}",
        r.reasons
    );
    assert!(r.variance_ci.iter().all(|x| x.is_none_or(f64::is_finite)));
    // A few hits (10⁵ samples expect about 8): still unreliable, with the count as reason.
    let r = estimate(
        "disk",
        &params,
        "uniform-hemisphere",
        PointSet::Independent,
        100_000,
        SEED,
    )
    .unwrap();
    assert!(r.mean > 0.0, "some hits expected");
    assert_eq!(r.verdict, Verdict::Unreliable, "{r:?}");
    assert!(
        r.reasons.iter().any(|s| s.contains("non-zero samples")),
        "{:?}",
        r.reasons
    );
}

#[test]
fn a_rarely_hitting_mis_branch_is_unreliable_not_biased() {
    // A disk of radius 10⁻³ at distance 1: the cosine branch hits with probability about
    // 10⁻⁶; 10⁵ samples expect 0.1 hits of it. Under the balance heuristic it carries about
    // 10⁻⁶ of E, far above the standard error (about 10⁻⁹ of E): unreliable. Under the power
    // heuristic its term is at most πr⁴·L, so it can move the mean by about 10⁻¹⁶, under a
    // tenth of the standard error (6·10⁻¹⁵). One-sample MIS hits it with probability
    // `≤ r²/2` and a value `≤ 2πr²L`: at most `3·10⁻¹²` of the mean (SE 10⁻⁸) and
    // `4·10⁻¹⁷` of the variance (a tenth of its interval's half-width is `8·10⁻¹⁷`). Both
    // stay plain z tests; at 4·10⁶ samples the one-sample variance interval is narrow enough
    // for the branch to matter (tests/verdict_rare_branch.rs, docs/estimators.md).
    let params = Params::from_pairs([("center", "0,0,1"), ("radius", "1e-3")]);
    for name in ["mis-power", "mis-one-sample"] {
        let r = estimate("disk", &params, name, PointSet::Independent, 100_000, SEED).unwrap();
        assert_eq!(r.verdict, Verdict::Consistent, "{name}: {r:?}");
        assert!(r.reasons.is_empty(), "{name}: {:?}", r.reasons);
    }
    let r = estimate(
        "disk",
        &params,
        "mis-balance",
        PointSet::Independent,
        100_000,
        SEED,
    )
    .unwrap();
    assert_eq!(r.verdict, Verdict::Unreliable, "mis-balance: {r:?}");
    assert!(
        r.reasons
            .iter()
            .any(|s| s.contains("MIS branch first technique")),
        "mis-balance: {:?}",
        r.reasons
    );
}

#[test]
fn rare_misses_are_unreliable_not_biased() {
    // Cosine sampling under a disk of radius 10³ at height 1 misses with probability 10⁻⁶:
    // 10⁵ samples all return π·L, above E by 10⁻⁶ relative.
    let params = Params::from_pairs([("center", "0,0,1"), ("radius", "1e3")]);
    let r = estimate(
        "disk",
        &params,
        "cosine-hemisphere",
        PointSet::Independent,
        100_000,
        SEED,
    )
    .unwrap();
    assert_eq!(r.verdict, Verdict::Unreliable, "{r:?}");
    assert!(r.reasons[0].contains("rare miss"), "{:?}", r.reasons);
    // A zero-spread estimator that is really wrong (mean far above exact) stays biased: the
    // ideal pdf of the step, normalised for the wrong case, via the 1D estimator directly.
    use mclab::estimator::line::{LineEstimator, Sampler1D};
    use mclab::estimator::verdict::report_from_run;
    let wrong = LineEstimator::new(
        mclab::case::Line1D::Step,
        Sampler1D::Tabulated(
            mclab::warp::tabulated::Tabulated1D::new(&[1.0, 0.25], 0.0, 1.0).unwrap(),
        ),
    );
    let run = mclab::estimator::run::run(&wrong, PointSet::Independent, 100_000, SEED);
    let rep = report_from_run(
        "step",
        &Params::default(),
        "m",
        PointSet::Independent,
        SEED,
        0.6,
        &run,
    );
    assert_eq!(rep.verdict, Verdict::Biased, "{rep:?}");
}
