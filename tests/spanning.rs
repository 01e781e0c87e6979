//! Point sets that span a whole run (`stratified-run`, `sobol-run`): the variance of the
//! mean stays within the bound `Γσ²/N` the verdict uses, the verdict is consistent on correct
//! estimators and rejects a shifted one, and runs are the same bits on 1 and 2 threads.
//!
//! - The bound: 128 repetitions of `N = 2¹⁴` points on a smooth and on a discontinuous 2D
//!   integrand, the mean squared error of their means against the exact integral tested
//!   against `Γσ²/N` by the χ² upper limit of `R·MSE/bound` (`R` degrees of freedom) at
//!   `α = 0.01` (Šidák over the 4 set × integrand pairs). A planted wrong construction — each
//!   point takes its batch's first index (`offset` instead of `offset + t`), so a batch's
//!   points share one net point and differ only in the digits past the 32nd — must exceed it.
//! - The verdict: at `N = 2¹⁸` the disk's light-area estimator is `consistent` under both
//!   sets; the same estimator scaled by `1 + 10⁻²` (about 10 bounded standard errors) is
//!   `biased`.

use mclab::catalog::{cases, estimators};
use mclab::estimator::Estimator;
use mclab::estimator::run::run;
use mclab::estimator::verdict::report_from_run;
use mclab::params::Params;
use mclab::points::PointSet;
use mclab::points::spanning::{self, Span, variance_factor};
use mclab::points::stream::batch_rng;
use mclab::stats::mean_test::Verdict;
use mclab::stats::sidak::sidak_alpha;
use statrs::distribution::{ChiSquared, ContinuousCDF};

const SEED: u64 = 0x5eed_5a13;
const N: u64 = 1 << 14;
const BATCH: u64 = 4096;
const REPETITIONS: u64 = 128;

/// An integrand on the unit square and its exact integral.
type Integrand = (&'static str, fn(&[f64]) -> f64, f64);

/// A smooth 2D integrand and a discontinuous one (a half-plane indicator across the square),
/// with their integrals: `(1 − cos 3)/3 · 4/3`, and `1 − ∫₀¹ (0.8 − 0.7y) dy = 0.55`.
fn integrands() -> [Integrand; 2] {
    [
        (
            "smooth",
            |u| (3.0 * u[0]).sin() * (1.0 + u[1] * u[1]),
            (1.0 - 3f64.cos()) / 3.0 * 4.0 / 3.0,
        ),
        (
            "step",
            |u| f64::from(u16::from(u[0] + 0.7 * u[1] > 0.8)),
            0.55,
        ),
    ]
}

/// The mean of `f` over one run of `N` points of `set` seeded `seed`, filled batch by batch;
/// `first_index_only` plants the wrong construction.
fn run_mean(set: PointSet, seed: u64, f: fn(&[f64]) -> f64, first_index_only: bool) -> f64 {
    let mut sum = 0.0;
    let mut buf = Vec::new();
    for k in 0..N / BATCH {
        let mut rng = batch_rng(seed, k);
        let span = Span {
            seed,
            offset: k * BATCH,
            total: N,
        };
        if first_index_only {
            let mut one = Vec::new();
            buf.clear();
            for _ in 0..BATCH {
                spanning::fill(set, span, &mut rng, 1, 2, &mut one);
                buf.extend_from_slice(&one);
            }
        } else {
            spanning::fill(set, span, &mut rng, BATCH as usize, 2, &mut buf);
        }
        sum += buf.chunks_exact(2).map(f).sum::<f64>();
    }
    sum / N as f64
}

/// `σ²` of `f` under independent uniform points (10⁶ of them, midpoint grid of 1000²).
fn variance_of(f: fn(&[f64]) -> f64) -> f64 {
    let m = 1000;
    let vals: Vec<f64> = (0..m * m)
        .map(|i| {
            let u = [
                ((i % m) as f64 + 0.5) / m as f64,
                ((i / m) as f64 + 0.5) / m as f64,
            ];
            f(&u)
        })
        .collect();
    let mean = vals.iter().sum::<f64>() / vals.len() as f64;
    vals.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / vals.len() as f64
}

#[test]
fn the_variance_of_the_mean_is_within_the_bound_and_a_collapsed_set_exceeds_it() {
    let alpha = sidak_alpha(0.01, 4);
    let chi = ChiSquared::new(REPETITIONS as f64).unwrap();
    let limit = chi.inverse_cdf(1.0 - alpha);
    for set in [PointSet::StratifiedRun, PointSet::SobolRun] {
        let gamma = variance_factor(set, N, 2).unwrap();
        for (name, f, exact) in integrands() {
            let bound = gamma * variance_of(f) / N as f64;
            let statistic = |planted: bool| {
                let means: Vec<f64> = (0..REPETITIONS)
                    .map(|r| run_mean(set, SEED + r, f, planted))
                    .collect();
                means.iter().map(|x| (x - exact).powi(2)).sum::<f64>() / bound
            };
            let right = statistic(false);
            let wrong = statistic(true);
            println!(
                "{set:?} {name}: R·MSE/bound {right:.3} (planted {wrong:.3e}), limit {limit:.1}"
            );
            assert!(right <= limit, "{set:?} {name}: {right} > {limit}");
            assert!(
                wrong > limit,
                "{set:?} {name}: the planted set passes ({wrong})"
            );
        }
    }
}

/// A deliberately wrong estimator: the correct one scaled by `1 + SCALE`.
struct Scaled(Box<dyn Estimator>);

const SCALE: f64 = 1e-2;

impl Estimator for Scaled {
    fn dims(&self) -> usize {
        self.0.dims()
    }
    fn eval(&self, u: &[f64]) -> f64 {
        self.0.eval(u) * (1.0 + SCALE)
    }
}

#[test]
fn the_verdict_is_consistent_on_the_disk_and_rejects_a_scaled_estimator() {
    let params = Params::parse(&["radius=0.5", "center=0,0,1"]).unwrap();
    let case = cases::build("disk", &params).unwrap();
    let exact = case.exact();
    let samples = 1 << 18;
    for set in [PointSet::StratifiedRun, PointSet::SobolRun] {
        let report = |e: &dyn Estimator| {
            let r = run(e, set, samples, SEED);
            report_from_run("disk", &params, "light-area", set, SEED, exact, &r)
        };
        let right = estimators::build(&case, "light-area", &params).unwrap();
        let ok = report(&right);
        let bad = report(&Scaled(
            estimators::build(&case, "light-area", &params).unwrap(),
        ));
        println!(
            "{set:?}: {:?} z {:.2}; scaled {:?} z {:.2}",
            ok.verdict, ok.z, bad.verdict, bad.z
        );
        assert_eq!(ok.verdict, Verdict::Consistent, "{set:?}: {:?}", ok.reasons);
        assert!(ok.reasons.iter().any(|r| r.contains("spans the run")));
        assert_eq!(bad.verdict, Verdict::Biased, "{set:?}: {:?}", bad.reasons);
    }
    // Where no bound is known (four dimensions), the verdict says so.
    let mis = estimators::build(&case, "mis-balance", &params).unwrap();
    let r = run(&mis, PointSet::SobolRun, samples, SEED);
    let rep = report_from_run(
        "disk",
        &params,
        "mis-balance",
        PointSet::SobolRun,
        SEED,
        exact,
        &r,
    );
    assert_eq!(rep.verdict, Verdict::Unreliable);
}

#[test]
fn spanning_runs_do_not_depend_on_the_thread_count() {
    let params = Params::parse(&["radius=0.5", "center=0,0,1"]).unwrap();
    let case = cases::build("disk", &params).unwrap();
    let est = estimators::build(&case, "light-area", &params).unwrap();
    for set in [PointSet::StratifiedRun, PointSet::SobolRun] {
        let go = |threads: usize, seed: u64| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| run(&est, set, 300_000, seed).moments)
        };
        let one = go(1, SEED);
        assert_eq!(one, go(2, SEED), "{set:?}");
        assert_ne!(one, go(2, SEED + 1), "{set:?}: another seed");
    }
}
