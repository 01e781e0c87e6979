//! The verdict on stratified and Sobol points: a t test on the means of the independently
//! randomised batches, which sees what the per-sample z test cannot.
//!
//! Sobol points on `∫₀^π sin x dx = 2` (uniform sampling, `σ ≈ 0.97`): at `N = 2¹⁷` the
//! per-sample standard error is `σ/√N ≈ 2.7·10⁻³`, while the 32 scrambled nets' means
//! scatter by about `10⁻⁶` (measured: standard error 1.5·10⁻⁶). An estimator shifted by `10⁻⁴`
//! (`5·10⁻⁵` relative) is invisible to the per-sample z test (`z ≈ 0.04`) and must be
//! rejected by the replicate t test at `α = 0.01` (measured `t = 68`); the
//! unshifted estimator must be consistent on the same seed. With independent points the
//! replicate rule does not apply (the per-sample z test is exact there).

use mclab::catalog::{cases, estimators};
use mclab::estimator::Estimator;
use mclab::estimator::run::run;
use mclab::estimator::verdict::report_from_run;
use mclab::params::Params;
use mclab::points::PointSet;
use mclab::stats::mean_test::Verdict;

const SEED: u64 = 0x5eed_4e91;
const SAMPLES: u64 = 1 << 17;
const SHIFT: f64 = 1e-4;

/// A deliberately wrong estimator: the correct one plus a constant.
struct Shifted(Box<dyn Estimator>);

impl Estimator for Shifted {
    fn dims(&self) -> usize {
        self.0.dims()
    }
    fn eval(&self, u: &[f64]) -> f64 {
        self.0.eval(u) + SHIFT
    }
}

#[test]
fn sobol_replicates_catch_a_bias_the_per_sample_z_test_misses() {
    let params = Params::default();
    let case = cases::build("sine", &params).unwrap();
    let exact = 2.0;
    let report = |e: &dyn Estimator, points: PointSet| {
        let r = run(e, points, SAMPLES, SEED);
        report_from_run("sine", &params, "uniform", points, SEED, exact, &r)
    };
    let right = estimators::build(&case, "uniform", &params).unwrap();
    let wrong = Shifted(estimators::build(&case, "uniform", &params).unwrap());
    let ok = report(&right, PointSet::Sobol);
    let bad = report(&wrong, PointSet::Sobol);
    let per_sample_z = SHIFT / (ok.variance / SAMPLES as f64).sqrt();
    for (name, r) in [("correct", &ok), ("shifted", &bad)] {
        println!(
            "sobol {name}: mean {:.9} se {:.3e} t {:.2} p {:.3e} {} — {:?}",
            r.mean, r.std_error, r.z, r.p_value, r.verdict, r.reasons
        );
    }
    println!("per-sample z of the shift: {per_sample_z:.3}");
    assert!(
        per_sample_z < 0.1,
        "the shift should be invisible per sample"
    );
    assert_eq!(ok.verdict, Verdict::Consistent);
    assert_eq!(bad.verdict, Verdict::Biased);
    assert!(
        bad.reasons
            .iter()
            .any(|r| r.contains("32 independently randomised batches"))
    );
    // Stratified points use the replicates too; independent points keep the plain z test.
    let strat = report(&right, PointSet::Stratified);
    assert_eq!(strat.verdict, Verdict::Consistent, "{:?}", strat.reasons);
    assert!(strat.reasons.iter().any(|r| r.contains("t test")));
    let indep = report(&right, PointSet::Independent);
    assert!(indep.reasons.is_empty(), "{:?}", indep.reasons);
    // Too few batches: said so, not hidden.
    let small = run(&right, PointSet::Sobol, 4 * 4096, SEED);
    let r = report_from_run(
        "sine",
        &params,
        "uniform",
        PointSet::Sobol,
        SEED,
        exact,
        &small,
    );
    assert!(
        r.reasons
            .iter()
            .any(|x| x.contains("fewer than 32 full batches"))
    );
}

/// Calibration of the replicate t test: over 200 seeds of 2¹⁷ Sobol points on the sine and
/// on the disk light (light-area), the correct estimators are rejected at `α = 0.01` a
/// number of times inside the 99.9% binomial band of `Binomial(200, 0.01)` (0 to 8), on
/// each case. A t test miscalibrated by the replicates' lattice or tails lands above it.
#[test]
fn replicate_t_test_rejects_correct_estimators_at_rate_alpha() {
    use mclab::stats::sidak::binomial_band;
    const RUNS: u64 = 200;
    const SEED_CAL: u64 = 0x5eed_4e92;
    let (lo, hi) = binomial_band(RUNS, 0.01, 0.999);
    for (case_name, estimator) in [("sine", "uniform"), ("disk", "light-area")] {
        let params = Params::default();
        let case = cases::build(case_name, &params).unwrap();
        let exact = case.exact();
        let est = estimators::build(&case, estimator, &params).unwrap();
        let mut rejected = 0;
        let mut unreliable = 0;
        for k in 0..RUNS {
            let seed = SEED_CAL + k;
            let r = run(&est, PointSet::Sobol, SAMPLES, seed);
            let rep = report_from_run(
                case_name,
                &params,
                estimator,
                PointSet::Sobol,
                seed,
                exact,
                &r,
            );
            match rep.verdict {
                Verdict::Biased => rejected += 1,
                Verdict::Unreliable => unreliable += 1,
                Verdict::Consistent => {}
            }
        }
        println!(
            "{case_name}/{estimator}: {rejected} of {RUNS} rejected (band {lo}..={hi}), {unreliable} unreliable"
        );
        assert!(
            (lo..=hi).contains(&rejected),
            "{case_name}: {rejected} rejections"
        );
        assert!(
            unreliable <= RUNS / 10,
            "{case_name}: {unreliable} unreliable"
        );
    }
}
