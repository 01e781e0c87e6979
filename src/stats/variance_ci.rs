//! Confidence intervals for the variance `σ²` of the values summarised by [`Moments`].

use super::moments::Moments;
use crate::error::ParamError;
use serde::{Deserialize, Serialize};
use statrs::distribution::{ChiSquared, ContinuousCDF, Normal};

/// A closed interval `[lo, hi]` of finite numbers.
///
/// A variance interval with no information (too few samples) is `[0, f64::MAX]`: finite,
/// so JSON can carry it, and plainly uninformative.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Interval {
    /// The lower end.
    pub lo: f64,
    /// The upper end.
    pub hi: f64,
}

impl Interval {
    /// The interval of a variance we know nothing about, `[0, f64::MAX]`.
    pub const UNBOUNDED: Interval = Interval {
        lo: 0.0,
        hi: f64::MAX,
    };

    /// Whether `lo ≤ x ≤ hi`.
    pub fn contains(&self, x: f64) -> bool {
        self.lo <= x && x <= self.hi
    }

    /// The width `hi − lo`.
    pub fn width(&self) -> f64 {
        self.hi - self.lo
    }

    /// `[lo, hi]` forced into `[0, f64::MAX]` (a NaN end becomes the uninformative one).
    fn non_negative(lo: f64, hi: f64) -> Interval {
        let lo = if lo.is_nan() {
            0.0
        } else {
            lo.clamp(0.0, f64::MAX)
        };
        let hi = if hi.is_nan() {
            f64::MAX
        } else {
            hi.clamp(lo, f64::MAX)
        };
        Interval { lo, hi }
    }
}

/// Checks a confidence level: finite and in `(0, 1)`.
pub fn check_level(name: &str, level: f64) -> Result<f64, ParamError> {
    if level.is_finite() && level > 0.0 && level < 1.0 {
        Ok(level)
    } else {
        Err(ParamError::new(name, "in (0, 1)", level))
    }
}

/// The two-sided standard normal quantile `z_{(1−level)/2}`, or `None` for a bad level.
fn z_two_sided(level: f64) -> Option<f64> {
    debug_assert!(
        level > 0.0 && level < 1.0,
        "confidence level in (0, 1), got {level}"
    );
    if !(level > 0.0 && level < 1.0) {
        return None;
    }
    let normal = Normal::standard();
    let z = normal.inverse_cdf(0.5 + 0.5 * level);
    z.is_finite().then_some(z)
}

/// Bonett's interval for `σ²`, valid without normality: it scales the log-variance's
/// standard error by the sample kurtosis.
///
/// # Distribution
///
/// `ln s²` is asymptotically normal with variance `(κ − (n−3)/n)/(n − 1)`, `κ` the
/// (non-excess) kurtosis.
///
/// # Formula
///
/// Bonett 2006[^bonett], with `z = z_{(1−level)/2}`, `c = n/(n − z)` (his small-sample
/// adjustment) and `κ̂ = n·M₄/M₂²`:
/// `se = c·√((κ̂ − (n−3)/n)/(n − 1))`, `[lo, hi] = c·s²·exp(∓z·se)`.
/// Bonett estimates `κ` with a trimmed mean (trim `1/(2√(n−4))`) in the fourth-moment
/// numerator to reduce its small-sample bias; a streaming summary has no trimmed mean, so
/// this uses the sample mean (the difference vanishes as `n` grows; tested at `n = 1000`).
///
/// `[0, f64::MAX]` when `n ≤ max(3, z)`; `[0, 0]` when `s² = 0`. Precondition
/// (`debug_assert!`): `level ∈ (0, 1)` (validate with [`check_level`]); otherwise
/// `[0, f64::MAX]`.
///
/// # Example
///
/// ```
/// use mclab::stats::moments::Moments;
/// use mclab::stats::variance_ci::variance_ci;
///
/// let xs: Vec<f64> = (0..1000).map(|i| (i as f64 + 0.5) / 1000.0).collect();
/// let ci = variance_ci(&Moments::from_slice(&xs), 0.95);
/// assert!(ci.contains(1.0 / 12.0));
/// assert!(ci.lo > 0.07 && ci.hi < 0.1);
/// ```
///
/// [^bonett]: D. G. Bonett (2006), "Approximate confidence interval for standard deviation
///     of nonnormal distributions", Computational Statistics & Data Analysis 50(3), 775–782.
pub fn variance_ci(m: &Moments, level: f64) -> Interval {
    let Some(z) = z_two_sided(level) else {
        return Interval::UNBOUNDED;
    };
    let n = m.count() as f64;
    if m.count() < 4 || n <= z {
        return Interval::UNBOUNDED;
    }
    let s2 = m.variance();
    if s2 == 0.0 {
        return Interval { lo: 0.0, hi: 0.0 };
    }
    let c = n / (n - z);
    let kappa = m.kurtosis();
    let se = c * crate::math::safe_sqrt((kappa - (n - 3.0) / n) / (n - 1.0));
    let center = c * s2;
    Interval::non_negative(center * (-z * se).exp(), center * (z * se).exp())
}

/// The large-sample (fourth-moment) interval for `σ²`: `s² ± z·√(Var̂(s²))`.
///
/// # Distribution
///
/// `s²` is asymptotically normal with `Var(s²) = (μ₄ − σ⁴(n−3)/(n−1))/n`.
///
/// # Formula
///
/// The variance of the sample variance (e.g. Cramér 1946, "Mathematical Methods of
/// Statistics", §27.4), estimated with `μ̂₄ = M₄/n` and `σ̂⁴ = s⁴`; the lower end is
/// clamped at `0`. Symmetric, so it undercovers for skewed `s²`; for comparison with
/// [`variance_ci`]. Same degenerate cases and precondition as [`variance_ci`].
///
/// # Example
///
/// ```
/// use mclab::stats::moments::Moments;
/// use mclab::stats::variance_ci::variance_ci_asymptotic;
///
/// let xs: Vec<f64> = (0..1000).map(|i| (i as f64 + 0.5) / 1000.0).collect();
/// assert!(variance_ci_asymptotic(&Moments::from_slice(&xs), 0.95).contains(1.0 / 12.0));
/// ```
pub fn variance_ci_asymptotic(m: &Moments, level: f64) -> Interval {
    let Some(z) = z_two_sided(level) else {
        return Interval::UNBOUNDED;
    };
    let n = m.count() as f64;
    if m.count() < 4 {
        return Interval::UNBOUNDED;
    }
    let s2 = m.variance();
    if s2 == 0.0 {
        return Interval { lo: 0.0, hi: 0.0 };
    }
    let var_s2 = (m.fourth_central_moment() - s2 * s2 * (n - 3.0) / (n - 1.0)) / n;
    let half = z * crate::math::safe_sqrt(var_s2);
    Interval::non_negative(s2 - half, s2 + half)
}

/// The normal-theory chi-square interval for `σ²`, for comparison only: it assumes normal
/// data and undercovers badly for heavier tails.
///
/// # Distribution
///
/// For normal data `(n − 1)s²/σ² ~ χ²ₙ₋₁`.
///
/// # Formula
///
/// `[(n−1)s²/χ²_{1−a/2}, (n−1)s²/χ²_{a/2}]`, `a = 1 − level`, quantiles from statrs up to
/// `10⁵` degrees of freedom and by Wilson and Hilferty's cube-root approximation[^wh] above
/// (relative error `O(1/dof)`). Same degenerate cases and precondition as [`variance_ci`]
/// (`n < 2` gives `[0, f64::MAX]`).
///
/// # Example
///
/// ```
/// use mclab::stats::moments::Moments;
/// use mclab::stats::variance_ci::variance_ci_chi2;
///
/// let xs: Vec<f64> = (0..1000).map(|i| (i as f64 + 0.5) / 1000.0).collect();
/// assert!(variance_ci_chi2(&Moments::from_slice(&xs), 0.95).contains(1.0 / 12.0));
/// ```
///
/// [^wh]: E. B. Wilson, M. M. Hilferty (1931), "The distribution of chi-square", PNAS 17(12).
pub fn variance_ci_chi2(m: &Moments, level: f64) -> Interval {
    let Some(z) = z_two_sided(level) else {
        return Interval::UNBOUNDED;
    };
    if m.count() < 2 {
        return Interval::UNBOUNDED;
    }
    let s2 = m.variance();
    if s2 == 0.0 {
        return Interval { lo: 0.0, hi: 0.0 };
    }
    let dof = (m.count() - 1) as f64;
    let a = 1.0 - level;
    let (q_lo, q_hi) = if dof <= 1e5 {
        match ChiSquared::new(dof) {
            Ok(chi) => (chi.inverse_cdf(0.5 * a), chi.inverse_cdf(1.0 - 0.5 * a)),
            Err(_) => return Interval::UNBOUNDED,
        }
    } else {
        let wh = |zq: f64| {
            let t = 2.0 / (9.0 * dof);
            dof * (1.0 - t + zq * t.sqrt()).powi(3)
        };
        (wh(-z), wh(z))
    };
    let m2 = dof * s2;
    Interval::non_negative(m2 / q_hi, m2 / q_lo)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chi2_matches_a_tabulated_quantile() {
        // n = 11, s² = 1: χ²₁₀ quantiles 3.246973 and 20.483177 (standard tables).
        let mut m = Moments::new();
        for i in 0..11 {
            m.push(if i % 2 == 0 { 1.0 } else { -1.0 });
        }
        let s2 = m.variance();
        let ci = variance_ci_chi2(&m, 0.95);
        assert!((ci.lo - 10.0 * s2 / 20.483_177).abs() < 1e-6);
        assert!((ci.hi - 10.0 * s2 / 3.246_973).abs() < 1e-5);
    }

    #[test]
    fn bonett_and_asymptotic_match_a_hand_computation() {
        // xs = 1..=10, computed independently (Python, two-pass): s² = 55/6,
        // κ̂ = 1.77574…, z = 1.959963984540054. Measured agreement ~1e-15; bound 1e-12.
        let xs: Vec<f64> = (1..=10).map(f64::from).collect();
        let m = Moments::from_slice(&xs);
        let b = variance_ci(&m, 0.95);
        let a = variance_ci_asymptotic(&m, 0.95);
        let rel = |x: f64, y: f64| ((x - y) / y).abs();
        assert!(rel(b.lo, 4.908_273_708_388_649) < 1e-12);
        assert!(rel(b.hi, 26.483_666_897_041_14) < 1e-12);
        assert!(rel(a.lo, 4.548_983_128_172_859) < 1e-12);
        assert!(rel(a.hi, 13.784_350_205_160_473) < 1e-12);
    }

    #[test]
    fn wilson_hilferty_branch_is_continuous() {
        // Just below and above the switch at 10⁵ dof the intervals agree closely.
        let below = Moments::repeated(1.0, 50_000);
        let mut a = below;
        a.merge(&Moments::repeated(-1.0, 50_000));
        let mut b = a;
        b.merge(&Moments::repeated(0.0, 2));
        let (ca, cb) = (variance_ci_chi2(&a, 0.95), variance_ci_chi2(&b, 0.95));
        assert!((ca.lo / a.variance() - cb.lo / b.variance()).abs() < 1e-6);
        assert!((ca.hi / a.variance() - cb.hi / b.variance()).abs() < 1e-6);
    }

    #[test]
    fn degenerate_cases_are_finite() {
        let tiny = Moments::from_slice(&[1.0, 2.0]);
        for f in [variance_ci, variance_ci_asymptotic] {
            assert_eq!(f(&tiny, 0.95), Interval::UNBOUNDED);
            assert_eq!(
                f(&Moments::repeated(3.0, 100), 0.95),
                Interval { lo: 0.0, hi: 0.0 }
            );
        }
        assert_eq!(variance_ci_chi2(&Moments::new(), 0.95), Interval::UNBOUNDED);
        // A heavy single outlier: huge kurtosis, still finite ends.
        let mut m = Moments::repeated(0.0, 10);
        m.push(1e150);
        for f in [variance_ci, variance_ci_asymptotic, variance_ci_chi2] {
            let ci = f(&m, 0.999);
            assert!(ci.lo.is_finite() && ci.hi.is_finite() && ci.lo <= ci.hi);
        }
        let big = Moments::repeated(1.0, 5_000_000_000);
        let mut big2 = big;
        big2.merge(&Moments::repeated(-1.0, 5_000_000_000));
        let ci = variance_ci_chi2(&big2, 0.95);
        assert!(ci.contains(1.0) && ci.width() < 1e-4);
        assert!(variance_ci(&big2, 0.95).contains(1.0));
    }

    /// Moments whose fourth moment overflowed (`±1e103`) carry no kurtosis: Bonett's
    /// interval is the uninformative `[0, f64::MAX]`, not a point at `s²`.
    #[test]
    fn overflowed_fourth_moment_gives_the_uninformative_interval() {
        let xs: Vec<f64> = (0..100)
            .map(|i| if i % 2 == 0 { -1e103 } else { 1e103 })
            .collect();
        let m = Moments::from_batch(&xs);
        assert!(m.variance().is_finite());
        assert_eq!(variance_ci(&m, 0.95), Interval::UNBOUNDED);
    }

    /// Four samples are the fewest with Bonett's and the fourth-moment interval (three give
    /// `[0, f64::MAX]`); two are the fewest with the chi-square interval (one gives it).
    #[test]
    fn fewest_samples_for_each_interval() {
        let four = Moments::from_slice(&[1.0, 2.0, 3.0, 4.0]);
        let three = Moments::from_slice(&[1.0, 2.0, 3.0]);
        for f in [variance_ci, variance_ci_asymptotic] {
            let ci = f(&four, 0.95);
            assert!(ci.hi < f64::MAX && ci.contains(four.variance()), "{ci:?}");
            assert_eq!(f(&three, 0.95), Interval::UNBOUNDED);
        }
        let two = Moments::from_slice(&[1.0, 2.0]);
        let ci = variance_ci_chi2(&two, 0.95);
        assert!(ci.hi < f64::MAX && ci.contains(two.variance()), "{ci:?}");
        let one = Moments::from_slice(&[1.0]);
        assert_eq!(variance_ci_chi2(&one, 0.95), Interval::UNBOUNDED);
    }

    /// A level outside `(0, 1)` breaks the precondition: a debug build panics
    /// (`debug_assert!`), a release build gives the uninformative `[0, f64::MAX]` from every
    /// interval.
    #[test]
    fn a_bad_level_gives_the_uninformative_interval() {
        let m = Moments::from_slice(&(1..=10).map(f64::from).collect::<Vec<_>>());
        for level in [0.0, 1.0, -0.5, 1.5, f64::NAN] {
            for f in [variance_ci, variance_ci_asymptotic, variance_ci_chi2] {
                let ci = std::panic::catch_unwind(|| f(&m, level));
                if cfg!(debug_assertions) {
                    assert!(ci.is_err(), "level {level}: {ci:?}");
                } else {
                    assert_eq!(ci.ok(), Some(Interval::UNBOUNDED), "level {level}");
                }
            }
        }
    }

    /// The interval is closed (both ends belong to it, an exact tie is inside), nothing
    /// outside it or NaN does, and its width is `hi − lo`.
    #[test]
    fn interval_is_closed_and_its_width_is_hi_minus_lo() {
        let i = Interval { lo: 0.5, hi: 2.0 };
        assert!(i.contains(0.5) && i.contains(2.0) && i.contains(1.0));
        assert!(!i.contains(0.25) && !i.contains(2.5) && !i.contains(f64::NAN));
        assert_eq!(i.width(), 1.5);
    }

    #[test]
    fn level_is_checked() {
        assert!(check_level("level", 0.95).is_ok());
        assert!(check_level("level", 1.0).is_err());
        assert_eq!(
            check_level("level", 0.0).unwrap_err().to_string(),
            "level: must be in (0, 1), got 0"
        );
    }

    #[test]
    fn interval_serializes() {
        let s = serde_json::to_string(&Interval { lo: 0.5, hi: 2.0 }).unwrap();
        assert_eq!(s, r#"{"lo":0.5,"hi":2.0}"#);
    }
}
