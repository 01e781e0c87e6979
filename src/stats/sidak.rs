//! Šidák's correction for a family of independent tests, and the binomial band of false
//! rejections a family of correct tests should show.
//!
//! [^sidak]: Šidák 1967, "Rectangular confidence regions for the means of multivariate normal
//!     distributions", J. Amer. Statist. Assoc. 62(318).

use statrs::distribution::{Binomial, DiscreteCDF};

/// The per-test level `1 − (1 − α)^(1/m)` that keeps the family-wise error of `m`
/// independent tests at `α`[^sidak].
///
/// # Formula
/// Computed as `−expm1(ln1p(−α)/m)`, which has no cancellation for small `α` or large `m`
/// (the naive form loses every digit once `α/m < 2⁻⁵³`).
///
/// # Example
/// ```
/// use mclab::stats::sidak::sidak_alpha;
/// let a = sidak_alpha(0.01, 100);
/// assert!((1.0 - (1.0 - a).powi(100) - 0.01).abs() < 1e-15);
/// assert!(sidak_alpha(1e-20, 1000) > 0.0);
/// ```
///
/// Preconditions (`debug_assert!`): `0 ≤ α ≤ 1`; `m = 0` is treated as `m = 1`.
///
/// [^sidak]: Šidák 1967, "Rectangular confidence regions for the means of multivariate
///     normal distributions", J. Amer. Statist. Assoc. 62(318).
pub fn sidak_alpha(family_alpha: f64, tests: usize) -> f64 {
    debug_assert!((0.0..=1.0).contains(&family_alpha));
    let alpha = family_alpha.clamp(0.0, 1.0);
    let m = tests.max(1) as f64;
    if alpha == 1.0 {
        return 1.0;
    }
    -((-alpha).ln_1p() / m).exp_m1()
}

/// The central interval `[lo, hi]` of the number of rejections among `n` independent tests of
/// level `p` when every null is true: `Binomial(n, p)` quantiles at `(1 − level)/2` and
/// `(1 + level)/2`, so a correct harness lands inside with probability at least `level`.
///
/// # Example
/// ```
/// use mclab::stats::sidak::binomial_band;
/// let (lo, hi) = binomial_band(200, 0.05, 0.999);
/// assert!(lo <= 10 && 10 <= hi);
/// ```
///
/// Out-of-range input (`p ∉ [0, 1]`, `level ∉ (0, 1)`) gives the trivial band `(0, n)`.
pub fn binomial_band(n: u64, p: f64, level: f64) -> (u64, u64) {
    let Ok(binomial) = Binomial::new(p, n) else {
        return (0, n);
    };
    if !(level > 0.0 && level < 1.0) {
        return (0, n);
    }
    let tail = 0.5 * (1.0 - level);
    (binomial.inverse_cdf(tail), binomial.inverse_cdf(1.0 - tail))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sidak_matches_the_closed_form_and_survives_tiny_alpha() {
        for (a, m) in [(0.05, 1), (0.05, 20), (0.01, 1000), (0.5, 3)] {
            let s = sidak_alpha(a, m);
            let back = -(m as f64 * (-s).ln_1p()).exp_m1();
            assert!((back - a).abs() < 1e-15 * a.max(1e-300) * 10.0, "{a} {m}");
        }
        assert_eq!(sidak_alpha(0.05, 1), 0.05);
        let s = sidak_alpha(1e-18, 10);
        assert!((s - 1e-19).abs() < 1e-33);
        assert_eq!(sidak_alpha(0.05, 0), 0.05);
    }

    #[test]
    fn band_covers_the_mean_and_has_the_right_mass() {
        let (lo, hi) = binomial_band(200, 0.05, 0.999);
        let b = Binomial::new(0.05, 200).unwrap();
        let mass = b.cdf(hi) - if lo == 0 { 0.0 } else { b.cdf(lo - 1) };
        assert!(mass >= 0.999, "{lo} {hi} {mass}");
        assert!(lo < 10 && hi > 10 && hi < 40);
        assert_eq!(binomial_band(10, 2.0, 0.99), (0, 10));
    }

    /// A level outside `(0, 1)` gives the trivial band `(0, n)`, and so does level 1 (the
    /// quantiles at 0 and 1 are the ends of the support).
    #[test]
    fn band_at_a_level_outside_the_open_unit_interval_is_trivial() {
        for level in [0.0, -0.5, 1.5, f64::NAN, 1.0] {
            assert_eq!(binomial_band(200, 0.05, level), (0, 200), "level {level}");
        }
    }
}
