//! Large runs accumulate without loss (slow: `cargo test --release --features slow-tests
//! --test large_exact`): at 10⁹ samples and beyond, against exact values.
//!
//! 1. A deterministic sequence with an exact mean and variance, accumulated as the sample
//!    loop accumulates (each batch of `ESTIMATOR_BATCH` summarised by `Moments::from_batch`, chunks of `GROUP` batches
//!    merged in batch order in parallel, chunks merged in chunk order): `xᵢ = 10⁸ + (i mod m)`,
//!    `m = 1 000 003` (prime, so batches never repeat), over `N = 1000·m` values (≈ 10⁹):
//!    mean `10⁸ + (m − 1)/2`, `M₂ = N·(m² − 1)/12`, both exact in `f64`. A plain `f64`
//!    running sum of 10⁹ values near 10⁸ (total ≈ 10¹⁷, ulp 16) would lose ~10⁻⁹ relative;
//!    the requirement here is 10⁻¹² for the mean and 10⁻¹¹ for the variance.
//! 2. The real sample loop (`estimator::run::run`) at 10⁹ samples of a 1D estimator with an
//!    exact mean and variance: `Y = 2x²`, `x ~ U(0, 2)`: `E[Y] = 8/3`, `Var Y = 256/45`; z
//!    tests of both at α = 0.001 each (chosen before the run).

#![cfg(feature = "slow-tests")]

use mclab::estimator::run::{ESTIMATOR_BATCH, GROUP};
use mclab::stats::moments::Moments;
use rayon::prelude::*;

#[test]
fn a_billion_values_keep_their_exact_mean_and_variance() {
    const M: u64 = 1_000_003;
    const N: u64 = 1000 * M;
    const C: f64 = 1e8;
    let value = |i: u64| C + (i % M) as f64;
    let batches = N.div_ceil(ESTIMATOR_BATCH);
    let start = std::time::Instant::now();
    let mut total = Moments::new();
    let mut first = 0;
    while first < batches {
        let last = (first + GROUP).min(batches);
        let parts: Vec<Moments> = (first..last)
            .into_par_iter()
            .map(|k| {
                let xs: Vec<f64> = (k * ESTIMATOR_BATCH..((k + 1) * ESTIMATOR_BATCH).min(N))
                    .map(value)
                    .collect();
                Moments::from_batch(&xs)
            })
            .collect();
        let mut chunk = Moments::new();
        for p in &parts {
            chunk.merge(p);
        }
        total.merge(&chunk);
        first = last;
    }
    let exact_mean = C + (M - 1) as f64 / 2.0;
    let pop_var = ((M * M - 1) / 12) as f64; // (m² − 1)/12 = 83 333 833 334 exactly
    let exact_var = pop_var * (N as f64 / (N - 1) as f64);
    let mean_err = (total.mean() - exact_mean).abs() / exact_mean;
    let var_err = (total.variance() - exact_var).abs() / exact_var;
    println!(
        "N = {N}: mean {:.17e} (rel err {mean_err:.2e}), variance {:.17e} (rel err {var_err:.2e}), {:.1} s",
        total.mean(),
        total.variance(),
        start.elapsed().as_secs_f64()
    );
    assert_eq!(total.count(), N);
    assert!(mean_err <= 1e-12, "mean relative error {mean_err:e}");
    assert!(var_err <= 1e-11, "variance relative error {var_err:e}");
}

#[test]
fn the_sample_loop_at_a_billion_samples_agrees_with_the_exact_moments() {
    use mclab::case::Line1D;
    use mclab::estimator::line::{LineEstimator, Sampler1D};
    use mclab::points::PointSet;
    const SEED: u64 = 0x5eed_1e09;
    const N: u64 = 1_000_000_000;
    // Y = 8t², t ~ U(0,1): raw moments E[Yᵏ] = 8ᵏ/(2k + 1).
    let raw = |k: i32| 8f64.powi(k) / (2 * k + 1) as f64;
    let (m1, m2, m3, m4) = (raw(1), raw(2), raw(3), raw(4));
    let var = m2 - m1 * m1;
    let mu4 = m4 - 4.0 * m1 * m3 + 6.0 * m1 * m1 * m2 - 3.0 * m1.powi(4);
    assert!((m1 - 8.0 / 3.0).abs() < 1e-15 && (var - 256.0 / 45.0).abs() < 1e-14);
    let est = LineEstimator::new(
        Line1D::Square,
        Sampler1D::Uniform {
            lo: 0.0,
            width: 2.0,
        },
    );
    let r = mclab::estimator::run::run(&est, PointSet::Independent, N, SEED);
    let n = N as f64;
    let z_mean = (r.moments.mean() - m1) / (var / n).sqrt();
    let z_var = (r.moments.variance() - var) / ((mu4 - var * var) / n).sqrt();
    println!(
        "run at N = {N}: mean {:.15} (z {z_mean:.3}), variance {:.15} (z {z_var:.3}), {:.1} s",
        r.moments.mean(),
        r.moments.variance(),
        r.seconds
    );
    // α = 0.001 two-sided each: |z| < 3.2905.
    assert!(z_mean.abs() < 3.2905, "mean z = {z_mean}");
    assert!(z_var.abs() < 3.2905, "variance z = {z_var}");
}
