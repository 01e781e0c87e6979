//! The one-degree-of-freedom trend test: is the mean cell score of the observed counts the
//! one the cell probabilities predict?
//!
//! Pearson's `X²` spreads its power over `k − 1` directions; a sampler whose density is off
//! by a slow, smooth tilt (a lobe sampled at exponent `1.01` and declared `1`) moves every
//! cell a little the same way, and only the first smooth component of `X²` sees it well.
//! That component is the trend statistic: with scores `cⱼ` (the cells' centres along one
//! chart axis) and counts `Oⱼ` of `N` samples in cells of probability `pⱼ`,
//!
//! `T = Σ cⱼ Oⱼ`, `E[T] = N c̄` with `c̄ = Σ cⱼ pⱼ`, `Var[T] = N Σ (cⱼ − c̄)² pⱼ`,
//!
//! and `Z² = (T − E[T])²/Var[T]` is asymptotically `χ²₁` under the multinomial null
//! (Neyman 1937, "Smooth test for goodness of fit", the first component; the trend test of
//! Cochran 1954 and Armitage 1955 is the same statistic on a contingency table). Everything
//! comes from the same cell probabilities as the `X²` test: no further quadrature.

use crate::math::NeumaierSum;
use statrs::distribution::{ChiSquared, ContinuousCDF};

/// The outcome of [`trend_test`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrendReport {
    /// The standardised trend `Z = (T − E[T])/√Var[T]`.
    pub z: f64,
    /// `Z²`.
    pub statistic: f64,
    /// `P(χ²₁ ≥ Z²)` (two-sided in `Z`).
    pub p_value: f64,
}

/// The trend test of `counts` against `probabilities` with cell `scores` (all of one length),
/// or `None` when the scores do not vary over the cells of positive probability (nothing to
/// test) or nothing was counted.
///
/// The probabilities are normalised by their (Neumaier) sum, so a quadrature error in their
/// total does not shift `E[T]`; scores are centred on `c̄` before summing, so large offsets
/// do not cancel.
///
/// # Example
/// ```
/// use mclab::stats::trend::trend_test;
/// let p = [0.25; 4];
/// let scores = [0.125, 0.375, 0.625, 0.875];
/// let fair = trend_test(&[250, 250, 250, 250], &p, &scores).unwrap();
/// assert_eq!(fair.z, 0.0);
/// let tilted = trend_test(&[200, 230, 270, 300], &p, &scores).unwrap();
/// assert!(tilted.z > 3.0 && tilted.p_value < 0.01);
/// ```
pub fn trend_test(counts: &[u64], probabilities: &[f64], scores: &[f64]) -> Option<TrendReport> {
    debug_assert!(counts.len() == probabilities.len() && counts.len() == scores.len());
    let n: u64 = counts.iter().sum();
    let mut total = NeumaierSum::new();
    probabilities.iter().for_each(|&p| total.add(p.max(0.0)));
    let total = total.value();
    if n == 0 || total.is_nan() || total <= 0.0 {
        return None;
    }
    let mut mean = NeumaierSum::new();
    for (&p, &c) in probabilities.iter().zip(scores) {
        mean.add(p.max(0.0) / total * c);
    }
    let c_bar = mean.value();
    let (mut dev, mut var) = (NeumaierSum::new(), NeumaierSum::new());
    for ((&o, &p), &c) in counts.iter().zip(probabilities).zip(scores) {
        let d = c - c_bar;
        dev.add(d * o as f64);
        var.add(d * d * (p.max(0.0) / total));
    }
    let nf = n as f64;
    let var = nf * var.value();
    if var.is_nan() || var <= 0.0 {
        return None;
    }
    // Σ (cⱼ − c̄) pⱼ = 0 after normalisation, so T − E[T] = Σ (cⱼ − c̄) Oⱼ.
    let z = dev.value() / var.sqrt();
    let statistic = z * z;
    let p_value = ChiSquared::new(1.0)
        .map(|d| d.sf(statistic))
        .unwrap_or(0.0)
        .clamp(0.0, 1.0);
    Some(TrendReport {
        z,
        statistic,
        p_value,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::points::stream::{batch_rng, uniform};

    const SEED: u64 = 0x5eed_7e4d;

    /// `Z` of a multinomial sample of a known tilt matches its expectation: counts drawn
    /// from `q` but tested against `p` give `E[Z] ≈ √N (Σ c q − Σ c p)/σ_p` (to within the
    /// sampling error ±1 plus the variance-ratio effect, here ≤ 0.02).
    #[test]
    fn z_tracks_the_tilt() {
        let k = 16;
        let scores: Vec<f64> = (0..k).map(|j| (j as f64 + 0.5) / k as f64).collect();
        let p = vec![1.0 / k as f64; k];
        // q ∝ 1 + ε(c − ½): a linear tilt.
        let eps = 0.05;
        let q: Vec<f64> = scores
            .iter()
            .map(|c| (1.0 + eps * (c - 0.5)) / k as f64)
            .collect();
        let n = 1_000_000u64;
        let mut rng = batch_rng(SEED, 0);
        let mut counts = vec![0u64; k];
        let cdf: Vec<f64> = q
            .iter()
            .scan(0.0, |s, &x| {
                *s += x;
                Some(*s)
            })
            .collect();
        for _ in 0..n {
            let u = uniform(&mut rng) * cdf[k - 1];
            counts[cdf.partition_point(|&c| c <= u).min(k - 1)] += 1;
        }
        let r = trend_test(&counts, &p, &scores).unwrap();
        let mean_p: f64 = scores.iter().zip(&p).map(|(c, p)| c * p).sum();
        let mean_q: f64 = scores.iter().zip(&q).map(|(c, q)| c * q).sum();
        let var_p: f64 = scores
            .iter()
            .zip(&p)
            .map(|(c, p)| (c - mean_p).powi(2) * p)
            .sum();
        let expect = (n as f64).sqrt() * (mean_q - mean_p) / var_p.sqrt();
        // 5σ of a standard normal: α = 5.7e-7 for this single check.
        assert!((r.z - expect).abs() < 5.0, "z {} expected {expect}", r.z);
        assert!(expect > 10.0);
    }

    #[test]
    fn constant_scores_and_empty_counts_have_nothing_to_test() {
        assert_eq!(trend_test(&[3, 4], &[0.5, 0.5], &[1.0, 1.0]), None);
        assert_eq!(trend_test(&[0, 0], &[0.5, 0.5], &[0.0, 1.0]), None);
        // Scores that vary only where p = 0 do not vary.
        assert_eq!(trend_test(&[5, 0], &[1.0, 0.0], &[0.0, 1.0]), None);
    }

    /// The test depends on the probabilities only through their ratios (they are
    /// normalised by their sum), and its p-value is that of a χ²₁ at `Z²`, the two-sided
    /// normal tail of `Z`.
    #[test]
    fn probabilities_are_normalised_and_p_is_the_chi2_1_tail() {
        let (counts, scores) = ([30u64, 25, 45], [0.0, 1.0, 2.0]);
        let p = [0.2, 0.3, 0.5];
        let r = trend_test(&counts, &p, &scores).unwrap();
        for k in [3.0, 0.25] {
            let scaled: Vec<f64> = p.iter().map(|x| k * x).collect();
            let s = trend_test(&counts, &scaled, &scores).unwrap();
            assert!(
                (s.z - r.z).abs() < 1e-12 * r.z.abs(),
                "×{k}: {} vs {}",
                s.z,
                r.z
            );
        }
        // c̄ = 1.3, Var[T] = 100·Σ(c − c̄)²p = 61, T − E[T] = 115 − 130: Z = −15/√61.
        assert!((r.z + 15.0 / 61f64.sqrt()).abs() < 1e-12, "{}", r.z);
        assert_eq!(r.statistic, r.z * r.z);
        let normal_tail = crate::stats::mean_test::two_sided_p(r.z);
        assert!(
            (r.p_value - normal_tail).abs() < 1e-9 * normal_tail,
            "{}",
            r.p_value
        );
        // An infinite probability leaves no distribution to test.
        assert_eq!(
            trend_test(&counts, &[0.2, f64::INFINITY, 0.5], &scores),
            None
        );
    }

    #[test]
    fn exact_counts_give_zero_and_p_one() {
        let r = trend_test(&[10, 30, 60], &[0.1, 0.3, 0.6], &[0.0, 1.0, 2.0]).unwrap();
        assert!(r.z.abs() < 1e-12, "{}", r.z);
        assert!((r.p_value - 1.0).abs() < 1e-9);
    }
}
