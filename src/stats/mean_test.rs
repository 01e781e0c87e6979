//! The unbiasedness verdict: is a sample mean consistent with an exact value, and can the
//! z test that says so be trusted?

use super::moments::Moments;
use crate::error::ParamError;
use serde::{Deserialize, Serialize};

/// Fewest non-zero values ("hits") before the z test is trusted.
///
/// A rare-hit estimator (`x = 0` mostly, `x = f/p` large on a hit) has a sample mean that
/// is a scaled Poisson count: with `h` expected hits its skewness is `1/√h`, and the normal
/// approximation behind the z test misstates small tail probabilities until `h` is in the
/// thousands (at `h = 10`, a one-sided 1% tail is off by a factor of about two). With
/// `h ≥ 1000` the skewness of the mean is `≤ 0.03`, which moves a two-sided p-value near
/// `α = 0.05` by under 10% of itself.
pub const MIN_HITS: u64 = 1000;

/// Largest relative standard error of the sample variance, `√((κ − 1)/n)`, before the
/// z test is trusted.
///
/// `s²` has variance `≈ σ⁴(κ − 1)/n` (κ the non-excess kurtosis), so its relative standard
/// error is `√((κ − 1)/n)` and that of the standard error of the mean is half of it. At
/// `0.1`, `z` is known to about ±5%: a `|z| = 1.96` is really between `1.87` and `2.06`, a
/// p-value between `0.04` and `0.06`. Beyond it the denominator of `z` is itself noise. For
/// a rare-hit estimator `κ ≈ 1/p`, so this also asks for about 100 hits.
pub const MAX_VARIANCE_REL_ERROR: f64 = 0.1;

/// Largest share of one value in the raw second moment, `max xᵢ² / Σxᵢ²`, before infinite
/// variance is suspected.
///
/// With finite variance the share tends to `0` (like `(log n)/n` for light tails); when
/// `E[x²] = ∞` (`x²` in the domain of attraction of a stable law of index `< 1`), the
/// largest term stays a non-vanishing fraction of the sum at every `n`. At `0.05` a single
/// value carries a twentieth of the variance estimate: the standard error then rests on
/// about twenty values, whatever `n` is.
pub const MAX_SHARE: f64 = 0.05;

/// Relative tolerance of the zero-variance verdict: a spread of at most
/// `10⁻¹²·max(|x̄|, |exact|)` is rounding, and the mean must then equal `exact` within the
/// same tolerance.
pub const ZERO_VARIANCE_REL: f64 = 1e-12;

/// What the statistics say about an estimator's mean.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Verdict {
    /// The mean is consistent with the exact value (`p ≥ α`, or zero variance and equal).
    Consistent,
    /// The mean differs from the exact value (`p < α`, or zero variance and different).
    Biased,
    /// The z test cannot be trusted; the reasons say why.
    Unreliable,
}

impl Verdict {
    /// The lowercase name, as in JSON: `consistent`, `biased`, `unreliable`.
    pub fn name(self) -> &'static str {
        match self {
            Verdict::Consistent => "consistent",
            Verdict::Biased => "biased",
            Verdict::Unreliable => "unreliable",
        }
    }
}

impl std::fmt::Display for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The z statistic, its two-sided p-value, the verdict, and the reasons behind an
/// `Unreliable` (or zero-variance) verdict, one line each.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MeanVerdict {
    /// `(x̄ − exact)/SE`, finite: clamped to `±f64::MAX` when `SE = 0` and `x̄ ≠ exact`,
    /// `0` when undefined (`n < 2`, non-finite moments) or in a zero-variance match.
    pub z: f64,
    /// The two-sided normal p-value `2·Φ(−|z|)`, in `[0, 1]`.
    pub p_value: f64,
    /// The verdict.
    pub verdict: Verdict,
    /// Why the verdict is not a plain z test, one line each (empty for a plain z test).
    pub reasons: Vec<String>,
}

/// Checks a significance level: finite and in `(0, 1)`.
pub fn check_alpha(name: &str, alpha: f64) -> Result<f64, ParamError> {
    if alpha.is_finite() && alpha > 0.0 && alpha < 1.0 {
        Ok(alpha)
    } else {
        Err(ParamError::new(name, "in (0, 1)", alpha))
    }
}

/// The two-sided normal p-value `2·Φ(−|z|) = erfc(|z|/√2)` (statrs' `erfc`: relative error
/// about `5·10⁻¹¹`, no cancellation in the far tail).
pub fn two_sided_p(z: f64) -> f64 {
    if z.is_nan() {
        return 1.0;
    }
    statrs::function::erf::erfc(z.abs() / std::f64::consts::SQRT_2).clamp(0.0, 1.0)
}

/// Tests `H₀: E[x] = exact` from the moments `m` at level `alpha`.
///
/// # Distribution
///
/// Under `H₀` and the central limit theorem, `z = (x̄ − exact)/SE` with `SE = √(s²/n)` is
/// standard normal; `p = 2·Φ(−|z|)` (statrs' `erfc`).
///
/// # Formula
///
/// In order:
/// 1. `n < 2` or non-finite moments: `Unreliable` (no variance estimate).
/// 2. Zero variance (`s ≤ 10⁻¹²·max(|x̄|, |exact|)`, [`ZERO_VARIANCE_REL`]): `Consistent` if
///    `|x̄ − exact| ≤ 10⁻¹²·max(|x̄|, |exact|)`, else `Biased` (a zero-variance estimator
///    is exact or wrong, no test needed).
/// 3. `Unreliable`, with one reason each, when: fewer than [`MIN_HITS`] non-zero values;
///    the relative standard error of `s²`, `√((κ − 1)/n)` with `κ` the moment kurtosis,
///    exceeds [`MAX_VARIANCE_REL_ERROR`]; the largest `xᵢ²` exceeds [`MAX_SHARE`] of `Σxᵢ²`
///    (infinite variance suspected). `z` and `p` are still reported.
/// 4. Otherwise `Consistent` if `p ≥ alpha`, else `Biased`.
///
/// Precondition (`debug_assert!`): `alpha ∈ (0, 1)` (validate user input with
/// [`check_alpha`]). `exact` must be finite; otherwise the verdict is `Unreliable`.
///
/// # Example
///
/// ```
/// use mclab::stats::mean_test::{mean_verdict, Verdict};
/// use mclab::stats::moments::Moments;
///
/// let xs: Vec<f64> = (0..4000).map(|i| (i as f64 + 0.5) / 4000.0).collect();
/// let v = mean_verdict(&Moments::from_slice(&xs), 0.5, 0.05);
/// assert_eq!(v.verdict, Verdict::Consistent);
/// let v = mean_verdict(&Moments::from_slice(&xs), 0.52, 0.05);
/// assert_eq!(v.verdict, Verdict::Biased);
/// ```
pub fn mean_verdict(m: &Moments, exact: f64, alpha: f64) -> MeanVerdict {
    debug_assert!(
        alpha > 0.0 && alpha < 1.0,
        "mean_verdict: alpha in (0, 1), got {alpha}"
    );
    let unreliable = |reason: String| MeanVerdict {
        z: 0.0,
        p_value: 1.0,
        verdict: Verdict::Unreliable,
        reasons: vec![reason],
    };
    let n = m.count();
    if n < 2 {
        return unreliable(format!("{n} samples: a variance needs at least 2"));
    }
    let (mean, var) = (m.mean(), m.variance());
    if !(mean.is_finite() && var.is_finite() && m.m4().is_finite() && m.sum_sq().is_finite()) {
        return unreliable("non-finite moments (overflow or non-finite samples)".into());
    }
    if !exact.is_finite() {
        return unreliable(format!("exact value {exact} is not finite"));
    }
    let se = m.std_error();
    let diff = mean - exact;
    let z_raw = diff / se;
    let z = if z_raw.is_finite() {
        z_raw
    } else if diff == 0.0 {
        0.0
    } else {
        f64::MAX.copysign(diff)
    };

    let scale = mean.abs().max(exact.abs());
    if m.std_dev() <= ZERO_VARIANCE_REL * scale || m.m2() == 0.0 {
        return if diff.abs() <= ZERO_VARIANCE_REL * scale {
            MeanVerdict {
                z: 0.0,
                p_value: 1.0,
                verdict: Verdict::Consistent,
                reasons: vec![format!(
                    "zero variance: mean equals exact within {ZERO_VARIANCE_REL:e} relative"
                )],
            }
        } else {
            MeanVerdict {
                z,
                p_value: 0.0,
                verdict: Verdict::Biased,
                reasons: vec![format!(
                    "zero variance: mean {mean:e} differs from exact {exact:e} beyond rounding"
                )],
            }
        };
    }

    let p_value = two_sided_p(z);
    let mut reasons = Vec::new();
    if m.nonzero() < MIN_HITS {
        reasons.push(format!(
            "only {} non-zero samples (need {MIN_HITS}): the mean is a small count, \
             not yet normal",
            m.nonzero()
        ));
    }
    let kappa = m.kurtosis();
    let var_rel_error = crate::math::safe_sqrt((kappa - 1.0) / n as f64);
    if var_rel_error > MAX_VARIANCE_REL_ERROR {
        reasons.push(format!(
            "unstable variance estimate: relative standard error of the variance \
             sqrt((kurtosis - 1)/n) = {var_rel_error:.3} > {MAX_VARIANCE_REL_ERROR} \
             (kurtosis {kappa:.3e})"
        ));
    }
    let share = m.max_share();
    if share > MAX_SHARE {
        reasons.push(format!(
            "infinite variance suspected: the largest sample holds {:.1}% of the sum of \
             squares (limit {}%)",
            100.0 * share,
            100.0 * MAX_SHARE
        ));
    }
    let verdict = if !reasons.is_empty() {
        Verdict::Unreliable
    } else if p_value >= alpha {
        Verdict::Consistent
    } else {
        Verdict::Biased
    };
    MeanVerdict {
        z,
        p_value,
        verdict,
        reasons,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn verdict_serializes_lowercase() {
        assert_eq!(
            serde_json::to_string(&Verdict::Unreliable).unwrap(),
            "\"unreliable\""
        );
        assert_eq!(Verdict::Consistent.to_string(), "consistent");
        let v = mean_verdict(&Moments::from_slice(&[1.0]), 1.0, 0.05);
        let json = serde_json::to_value(&v).unwrap();
        assert_eq!(json["verdict"], "unreliable");
    }

    #[test]
    fn zero_variance_estimators() {
        let exact = 0.1 + 0.2;
        let m = Moments::repeated(exact, 1000);
        let v = mean_verdict(&m, exact, 0.05);
        assert_eq!((v.verdict, v.z, v.p_value), (Verdict::Consistent, 0.0, 1.0));
        // Rounding-level spread still counts as zero variance.
        let mut m = Moments::repeated(0.3, 500);
        m.merge(&Moments::repeated(0.1 + 0.2, 500));
        assert_eq!(mean_verdict(&m, 0.3, 0.05).verdict, Verdict::Consistent);
        let v = mean_verdict(&Moments::repeated(0.31, 10), 0.3, 0.05);
        assert_eq!((v.verdict, v.p_value), (Verdict::Biased, 0.0));
        assert!(v.z.is_finite() && v.z > 0.0);
        let v = mean_verdict(&Moments::repeated(0.0, 10), 0.0, 0.05);
        assert_eq!(v.verdict, Verdict::Consistent);
    }

    #[test]
    fn degenerate_inputs_are_unreliable_not_nan() {
        for m in [Moments::new(), Moments::from_slice(&[2.0])] {
            let v = mean_verdict(&m, 1.0, 0.05);
            assert_eq!(v.verdict, Verdict::Unreliable);
            assert!(v.z.is_finite() && v.p_value.is_finite());
        }
        let m = Moments::from_slice(&[1e200, -1e200, 3e200]);
        let v = mean_verdict(&m, 0.0, 0.05);
        assert_eq!(v.verdict, Verdict::Unreliable);
        let v = mean_verdict(&Moments::from_slice(&[1.0, 2.0]), f64::NAN, 0.05);
        assert_eq!(v.verdict, Verdict::Unreliable);
    }

    /// Two samples are the fewest with a variance: the z test runs on them (`unreliable` for
    /// too few hits, but `z` and `p` are the statistic's), and two equal samples are a
    /// zero-variance estimator, judged exact or wrong.
    #[test]
    fn two_samples_are_enough_for_a_variance() {
        // 1 and 3: mean 2, s² = 2, SE = √(2/2) = 1, so z = (2 − 1.5)/1 = 0.5 exactly.
        let v = mean_verdict(&Moments::from_slice(&[1.0, 3.0]), 1.5, 0.05);
        assert_eq!(v.verdict, Verdict::Unreliable);
        assert_eq!((v.z, v.p_value), (0.5, two_sided_p(0.5)));
        let v = mean_verdict(&Moments::from_slice(&[3.0, 3.0]), 3.0, 0.05);
        assert_eq!(v.verdict, Verdict::Consistent);
        let v = mean_verdict(&Moments::from_slice(&[3.0, 3.0]), 2.0, 0.05);
        assert_eq!((v.verdict, v.p_value), (Verdict::Biased, 0.0));
    }

    /// Moments of which only some overflow are non-finite moments: a finite mean and
    /// variance with an infinite fourth moment, and a constant whose square overflows
    /// `Σx²`, are `unreliable` with `z = 0`, `p = 1`, not tested on the finite part.
    #[test]
    fn partially_overflowed_moments_are_unreliable() {
        // 0 and 1e100: mean 5e99, s² = 5e199, Σx² = 1e200, but M₄ = 1.25e399 overflows.
        let tail = Moments::from_slice(&[0.0, 1e100]);
        assert!(tail.mean().is_finite() && tail.variance().is_finite());
        assert!(tail.sum_sq().is_finite() && !tail.m4().is_finite());
        // 1e155 twice: zero central sums, but Σx² = 2e310 overflows.
        let constant = Moments::repeated(1e155, 2);
        assert!(constant.m4() == 0.0 && !constant.sum_sq().is_finite());
        // ±1e103 summarised in one batch (the estimator loop's path): Σ(x − x̄)⁴ = 2e412.
        let batch = Moments::from_batch(&[-1e103, 1e103]);
        for (m, exact) in [(tail, 0.0), (constant, 1e155), (batch, 0.0)] {
            let v = mean_verdict(&m, exact, 0.05);
            assert_eq!((v.verdict, v.z, v.p_value), (Verdict::Unreliable, 0.0, 1.0));
            assert!(
                v.reasons[0].starts_with("non-finite moments"),
                "{:?}",
                v.reasons
            );
        }
    }

    /// The zero-variance rule is relative to the size of the values: at `10⁶` a spread of
    /// one ulp is rounding and a constant off by `10⁻¹⁴` relative is exact, a constant off
    /// by `10⁻⁹` relative is biased; at `10⁻⁶` a real spread is tested by `z`, not taken
    /// for rounding, and a constant off by `10⁻¹⁰` relative is biased.
    #[test]
    fn zero_variance_rule_scales_with_the_values() {
        let big = 1e6;
        let mut ulp_spread = Moments::repeated(big, 1000);
        ulp_spread.merge(&Moments::repeated(big.next_up(), 1000));
        assert!(ulp_spread.m2() > 0.0);
        let v = mean_verdict(&ulp_spread, big, 0.05);
        assert_eq!((v.verdict, v.z, v.p_value), (Verdict::Consistent, 0.0, 1.0));
        let constant = Moments::repeated(big, 10);
        let v = mean_verdict(&constant, big * (1.0 + 1e-14), 0.05);
        assert_eq!(v.verdict, Verdict::Consistent);
        let v = mean_verdict(&constant, big * (1.0 + 1e-9), 0.05);
        assert_eq!((v.verdict, v.p_value), (Verdict::Biased, 0.0));

        let small = 1e-6;
        let xs: Vec<f64> = (0..4000)
            .map(|i| small * (i as f64 + 0.5) / 4000.0)
            .collect();
        let spread = Moments::from_slice(&xs);
        let v = mean_verdict(&spread, 0.5 * small, 0.05);
        assert_eq!(v.verdict, Verdict::Consistent);
        assert!(v.reasons.is_empty(), "{:?}", v.reasons);
        let v = mean_verdict(&spread, 0.52 * small, 0.05);
        assert_eq!(v.verdict, Verdict::Biased);
        assert!(v.reasons.is_empty() && v.p_value > 0.0, "{:?}", v.reasons);
        let v = mean_verdict(&Moments::repeated(small, 10), small * (1.0 + 1e-10), 0.05);
        assert_eq!((v.verdict, v.p_value), (Verdict::Biased, 0.0));
    }

    /// `n` values `±1` (as many of each) padded with zeros to `len`, summarised in one
    /// batch: mean exactly `0`, `M₂ = M₄ = n`, `Σx² = n`, all exact in floating point.
    fn symmetric_hits(hits: usize, len: usize) -> Moments {
        let mut xs = vec![0.0; len];
        for (i, x) in xs.iter_mut().take(hits).enumerate() {
            *x = if i % 2 == 0 { 1.0 } else { -1.0 };
        }
        Moments::from_batch(&xs)
    }

    fn has_reason(v: &MeanVerdict, start: &str) -> bool {
        v.reasons.iter().any(|r| r.starts_with(start))
    }

    /// The hit rule asks for at least [`MIN_HITS`] non-zero values: exactly `1000` hits
    /// (among 4000 values, so no other rule objects) give a plain z test, `999` and `2` hits
    /// are too few.
    #[test]
    fn min_hits_is_reached_at_exactly_min_hits() {
        let v = mean_verdict(&symmetric_hits(1000, 4000), 0.0, 0.05);
        assert_eq!(v.verdict, Verdict::Consistent);
        assert!(v.reasons.is_empty(), "{:?}", v.reasons);
        for hits in [999, 2] {
            let v = mean_verdict(&symmetric_hits(hits, 4000), 0.0, 0.05);
            assert_eq!(v.verdict, Verdict::Unreliable);
            assert!(
                has_reason(&v, &format!("only {hits} non-zero")),
                "{:?}",
                v.reasons
            );
        }
    }

    /// The variance-error rule rejects only a relative error that exceeds
    /// [`MAX_VARIANCE_REL_ERROR`]: 50 values `±1` among `n` give `κ = n/50`, so
    /// `√((κ − 1)/n)` is `0.0995` at `n = 99`, exactly `0.1` at `n = 100` (`κ = 2`,
    /// `√0.01 = 0.1` in floating point) and `0.1005` at `n = 101`.
    #[test]
    fn variance_error_rule_rejects_only_beyond_its_threshold() {
        let unstable = "unstable variance estimate";
        let at = symmetric_hits(50, 100);
        assert_eq!(at.kurtosis(), 2.0);
        assert_eq!(
            crate::math::safe_sqrt((2.0 - 1.0) / 100.0),
            MAX_VARIANCE_REL_ERROR
        );
        let v = mean_verdict(&at, 0.0, 0.05);
        assert!(!has_reason(&v, unstable), "{:?}", v.reasons);
        let v = mean_verdict(&symmetric_hits(50, 99), 0.0, 0.05);
        assert!(!has_reason(&v, unstable), "{:?}", v.reasons);
        let v = mean_verdict(&symmetric_hits(50, 101), 0.0, 0.05);
        assert!(has_reason(&v, unstable), "{:?}", v.reasons);
    }

    /// The share rule rejects only a largest square that holds more than [`MAX_SHARE`] of
    /// `Σx²`: twenty values `±1` give a share of exactly `1/20 = 0.05` (accepted), nineteen
    /// give `1/19` (rejected), twenty-one `1/21` (accepted).
    #[test]
    fn share_rule_rejects_only_beyond_its_threshold() {
        let infinite = "infinite variance suspected";
        let at = symmetric_hits(20, 20);
        assert_eq!(at.max_share(), MAX_SHARE);
        for (m, rejected) in [
            (at, false),
            (symmetric_hits(19, 19), true),
            (symmetric_hits(21, 21), false),
        ] {
            let v = mean_verdict(&m, 0.0, 0.05);
            assert_eq!(has_reason(&v, infinite), rejected, "{:?}", v.reasons);
            assert_eq!(v.verdict, Verdict::Unreliable); // too few hits in every case
        }
    }

    /// `z` is the mean's error in standard errors, at standard errors far from 1: values
    /// `a` and `5a` have mean `3a` and `SE = 2a`, so `exact = 2a` gives `z = 0.5` and
    /// `exact = 4a` gives `z = −0.5`, for `a = 10⁻³` and `a = 10³`.
    #[test]
    fn z_is_the_error_in_standard_errors() {
        for a in [1e-3, 1e3] {
            let m = Moments::from_slice(&[a, 5.0 * a]);
            assert!((m.std_error() - 2.0 * a).abs() <= 1e-15 * a);
            for (exact, z) in [(2.0 * a, 0.5), (4.0 * a, -0.5)] {
                let v = mean_verdict(&m, exact, 0.05);
                assert!((v.z - z).abs() < 1e-12, "a {a}: z {} expected {z}", v.z);
                assert_eq!(v.p_value, two_sided_p(v.z));
            }
        }
    }

    /// A p-value equal to α is consistent (the rule is `p ≥ α`); the next larger α rejects.
    #[test]
    fn p_value_equal_to_alpha_is_consistent() {
        let xs: Vec<f64> = (0..4000).map(|i| (i as f64 + 0.5) / 4000.0).collect();
        let m = Moments::from_slice(&xs);
        let p = mean_verdict(&m, 0.505, 0.05).p_value;
        assert!(p > 0.01 && p < 0.99, "{p}");
        let v = mean_verdict(&m, 0.505, p);
        assert_eq!((v.verdict, v.p_value), (Verdict::Consistent, p));
        assert_eq!(
            mean_verdict(&m, 0.505, p.next_up()).verdict,
            Verdict::Biased
        );
    }

    #[test]
    fn alpha_is_checked() {
        assert!(check_alpha("alpha", 0.05).is_ok());
        for a in [0.0, 1.0, -0.1, f64::NAN] {
            let e = check_alpha("alpha", a).unwrap_err();
            assert!(e.to_string().starts_with("alpha: must be in (0, 1)"));
        }
    }

    #[test]
    fn p_value_tail() {
        assert_eq!(two_sided_p(0.0), 1.0);
        // statrs' erfc is accurate to about 5e-11 relative here (measured: 0.04999999999775):
        // ample for a p-value, so the check is at 1e-9.
        assert!((two_sided_p(1.959_963_984_540_054) - 0.05).abs() < 0.05 * 1e-9);
        assert!((two_sided_p(5.0) - 5.733_031_437_583_892e-7).abs() < 5.8e-7 * 1e-9);
        let far = two_sided_p(30.0);
        assert!(far > 0.0 && far < 1e-190);
        assert_eq!(two_sided_p(f64::MAX), 0.0);
    }
}
