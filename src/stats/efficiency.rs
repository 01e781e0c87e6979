//! Efficiency `1/(V·t)` of an estimator, its interval, and the samples or time a target
//! relative error needs.
//!
//! Degenerate answers are `None`, never `inf` or `f64::MAX`: a zero-variance estimator has
//! no finite efficiency, a zero mean no relative error, a zero time per sample no cost.
//! JSON reports carry them as `null`.

use super::variance_ci::Interval;
use crate::error::{ParamError, non_negative, positive};
use serde::{Deserialize, Serialize};

/// Measured cost of a run: wall-clock seconds for `samples` samples.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Cost {
    /// Wall-clock seconds (finite, `≥ 0`).
    pub seconds: f64,
    /// Samples drawn in that time.
    pub samples: u64,
}

impl Cost {
    /// A cost, validated: `seconds` finite and `≥ 0`, `samples > 0`.
    pub fn new(seconds: f64, samples: u64) -> Result<Cost, ParamError> {
        let seconds = non_negative("seconds", seconds)?;
        if samples == 0 {
            return Err(ParamError::new("samples", "> 0", samples));
        }
        Ok(Cost { seconds, samples })
    }

    /// Seconds per sample `seconds/samples` (`0` for `samples = 0`).
    pub fn seconds_per_sample(&self) -> f64 {
        debug_assert!(self.seconds.is_finite() && self.seconds >= 0.0);
        if self.samples == 0 {
            0.0
        } else {
            self.seconds / self.samples as f64
        }
    }

    /// Nanoseconds per sample `10⁹·seconds/samples` (`0` for `samples = 0`).
    pub fn ns_per_sample(&self) -> f64 {
        1e9 * self.seconds_per_sample()
    }
}

/// `Some(x)` when `x` is finite and positive-or-zero, else `None`.
fn finite(x: f64) -> Option<f64> {
    (x.is_finite() && x >= 0.0).then_some(x)
}

/// The efficiency `ε = 1/(V·t)` of an estimator with per-sample variance `V` and time per
/// sample `t`: the inverse of the work-normalised variance.
///
/// # Formula
///
/// With `N` samples the estimate has variance `V/N` and costs `N·t`; `ε = 1/((V/N)·(N·t))`
/// does not depend on `N`, so estimators compare at equal time.
///
/// # Source and edge cases
///
/// Veach 1997[^veach] §2.3 ("efficiency"), pbrt-v4[^pbrt] §2.1.4. `None` when `V·t = 0`
/// (zero-variance estimator or unmeasurably fast: infinite efficiency) or the result is not
/// finite, and when `V` or `t` is negative or not finite (a variance that overflowed has no
/// efficiency).
///
/// # Inverse
///
/// [`equal_time_variance`] is `1/(ε·budget)`.
///
/// # Example
///
/// ```
/// use mclab::stats::efficiency::efficiency;
///
/// assert_eq!(efficiency(2.0, 0.25), Some(2.0));
/// assert_eq!(efficiency(0.0, 1e-9), None);
/// ```
///
/// [^veach]: E. Veach (1997), "Robust Monte Carlo Methods for Light Transport Simulation",
///     PhD thesis, Stanford University.
/// [^pbrt]: M. Pharr, W. Jakob, G. Humphreys (2023), "Physically Based Rendering", 4th ed.
pub fn efficiency(variance: f64, seconds_per_sample: f64) -> Option<f64> {
    // `finite` rejects negative and non-finite inputs; `1/0 = ∞` is rejected by the last
    // `finite`, so a zero work needs no case of its own.
    let work = finite(variance)? * finite(seconds_per_sample)?;
    finite(1.0 / work)
}

/// The interval of the efficiency implied by an interval of the variance, the time per
/// sample treated as measured exactly.
///
/// # Formula
///
/// `ε = 1/(V·t)` is decreasing in `V`, so `V ∈ [lo, hi]` at some level gives
/// `ε ∈ [1/(hi·t), 1/(lo·t)]` at the same level. Timing noise is not propagated: `t` comes
/// from one wall-clock measurement of many samples and its run-to-run spread (load, caches)
/// is not a sampling error the moments could estimate.
///
/// # Edge cases
///
/// `None` when the upper end would be infinite (`lo = 0`, or `t = 0`) or an end is not
/// finite: a zero lower variance bound leaves the efficiency unbounded above. The lower
/// end is about `0` (`1/(f64::MAX·t)`, or `0` on underflow) for the uninformative
/// `hi = f64::MAX`.
///
/// # Inverse
///
/// None.
///
/// # Example
///
/// ```
/// use mclab::stats::efficiency::efficiency_ci;
/// use mclab::stats::variance_ci::Interval;
///
/// let ci = efficiency_ci(Interval { lo: 0.5, hi: 2.0 }, 0.5).unwrap();
/// assert_eq!((ci.lo, ci.hi), (1.0, 4.0));
/// assert!(efficiency_ci(Interval { lo: 0.0, hi: 2.0 }, 0.5).is_none());
/// ```
pub fn efficiency_ci(var_ci: Interval, seconds_per_sample: f64) -> Option<Interval> {
    debug_assert!(var_ci.lo <= var_ci.hi, "interval {var_ci:?}");
    let t = finite(seconds_per_sample)?;
    let (lo, hi) = (finite(var_ci.lo)?, finite(var_ci.hi)?);
    let upper = efficiency(lo, t)?;
    let lower = efficiency(hi, t).unwrap_or(0.0).min(upper);
    Some(Interval {
        lo: lower,
        hi: upper,
    })
}

/// Checks a target relative error: finite and `> 0`.
fn check_target(target_rel: f64) -> Result<f64, ParamError> {
    positive("target_rel", target_rel)
}

/// Samples `N = V/(r²·μ²)` for the standard error of the mean to be a fraction `r` of
/// `|μ|`.
///
/// # Formula
///
/// `SE = √(V/N)`; `SE/|μ| = r` solves to `N = V/(r·μ)²`.
///
/// # Errors
///
/// Errors name the parameter: `variance` finite and `≥ 0`, `mean` finite, `target_rel`
/// finite and `> 0`. `Ok(None)` when `μ = 0` (no relative error) or `N` overflows;
/// `Ok(Some(0))` for zero variance. `N` is real: round up for a count.
///
/// # Inverse
///
/// `r = √(V/N)/|μ|`.
///
/// # Example
///
/// ```
/// use mclab::stats::efficiency::samples_for_relative_error;
///
/// assert_eq!(samples_for_relative_error(4.0, 2.0, 0.01).unwrap(), Some(10_000.0));
/// assert_eq!(samples_for_relative_error(4.0, 0.0, 0.01).unwrap(), None);
/// assert!(samples_for_relative_error(4.0, 2.0, 0.0).is_err());
/// ```
pub fn samples_for_relative_error(
    variance: f64,
    mean: f64,
    target_rel: f64,
) -> Result<Option<f64>, ParamError> {
    let variance = non_negative("variance", variance)?;
    let mean = crate::error::finite("mean", mean)?;
    let r = check_target(target_rel)?;
    if variance == 0.0 {
        return Ok(Some(0.0));
    }
    if mean == 0.0 {
        return Ok(None);
    }
    // V/(r·μ)² as (√V/(r·|μ|))²: no intermediate underflow of (r·μ)².
    let ratio = variance.sqrt() / (r * mean.abs());
    Ok(finite(ratio * ratio))
}

/// Seconds `N·t` for the standard error to be a fraction `r` of `|μ|`, at `t` seconds per
/// sample: [`samples_for_relative_error`] times `t`.
///
/// # Formula
///
/// `T = V·t/(r·μ)² = 1/(ε·r²·μ²)`.
///
/// # Errors
///
/// As [`samples_for_relative_error`], with `seconds_per_sample` finite and `≥ 0`.
///
/// # Inverse
///
/// `r = 1/(|μ|·√(ε·T))`.
///
/// # Example
///
/// ```
/// use mclab::stats::efficiency::time_for_relative_error;
///
/// assert_eq!(time_for_relative_error(4.0, 2.0, 1e-6, 0.01).unwrap(), Some(0.01));
/// ```
pub fn time_for_relative_error(
    variance: f64,
    mean: f64,
    seconds_per_sample: f64,
    target_rel: f64,
) -> Result<Option<f64>, ParamError> {
    let t = non_negative("seconds_per_sample", seconds_per_sample)?;
    Ok(samples_for_relative_error(variance, mean, target_rel)?.and_then(|n| finite(n * t)))
}

/// The variance of the mean reached in `budget` seconds: `V·t/budget` (`budget/t` samples).
///
/// # Formula
///
/// `N = budget/t` samples give `Var(x̄) = V/N = V·t/budget = 1/(ε·budget)`.
///
/// # Errors
///
/// Errors name the parameter: `variance` and `seconds_per_sample` finite and `≥ 0`,
/// `budget_seconds` finite and `> 0`. `Ok(None)` when `t = 0` (no measured cost: the
/// sample count is unbounded) or the result is not finite. The count is treated as real
/// (no rounding down to whole samples).
///
/// # Inverse
///
/// `budget = V·t/Var(x̄)`.
///
/// # Example
///
/// ```
/// use mclab::stats::efficiency::equal_time_variance;
///
/// assert_eq!(equal_time_variance(2.0, 1e-6, 1.0).unwrap(), Some(2e-6));
/// ```
pub fn equal_time_variance(
    variance: f64,
    seconds_per_sample: f64,
    budget_seconds: f64,
) -> Result<Option<f64>, ParamError> {
    let v = non_negative("variance", variance)?;
    let t = non_negative("seconds_per_sample", seconds_per_sample)?;
    let budget = positive("budget_seconds", budget_seconds)?;
    if t == 0.0 {
        return Ok(None);
    }
    Ok(finite(v * (t / budget)))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A variance that overflowed (values near 1e223 squared) or a negative input has no
    /// efficiency: `None`, not a panic.
    #[test]
    fn efficiency_of_an_overflowed_variance_is_none() {
        assert_eq!(efficiency(f64::INFINITY, 1e-9), None);
        assert_eq!(efficiency(f64::NAN, 1e-9), None);
        assert_eq!(efficiency(1.0, f64::INFINITY), None);
        assert_eq!(efficiency(-1.0, 1e-9), None);
        assert_eq!(efficiency(1.0, -1e-9), None);
    }

    #[test]
    fn cost_per_sample() {
        let c = Cost::new(2.0, 1_000_000).unwrap();
        assert!((c.ns_per_sample() - 2000.0).abs() < 1e-9);
        assert_eq!(c.seconds_per_sample(), 2e-6);
        assert_eq!(
            Cost::new(1.0, 0).unwrap_err().to_string(),
            "samples: must be > 0, got 0"
        );
        assert!(Cost::new(-1.0, 5).is_err());
        assert!(Cost::new(f64::INFINITY, 5).is_err());
        let json = serde_json::to_string(&c).unwrap();
        assert_eq!(json, r#"{"seconds":2.0,"samples":1000000}"#);
    }

    #[test]
    fn efficiency_degenerate_cases_are_none() {
        assert_eq!(efficiency(0.0, 1.0), None);
        assert_eq!(
            efficiency(-0.0, 1.0),
            None,
            "1/(−0) is −∞, not an efficiency"
        );
        assert_eq!(efficiency(1.0, 0.0), None);
        assert_eq!(
            efficiency(1e-200, 1e-200),
            None,
            "overflow is None, not inf"
        );
        assert_eq!(efficiency(4.0, 0.5), Some(0.5));
        assert_eq!(efficiency(f64::MAX, 2.0), Some(0.0));
    }

    #[test]
    fn efficiency_interval_orders_and_handles_unbounded() {
        let ci = efficiency_ci(Interval::UNBOUNDED, 1.0);
        assert!(ci.is_none());
        let ci = efficiency_ci(
            Interval {
                lo: 1.0,
                hi: f64::MAX,
            },
            1.0,
        )
        .unwrap();
        assert!(ci.lo >= 0.0 && ci.lo < 1e-300 && ci.hi == 1.0);
        let ci = efficiency_ci(Interval { lo: 2.0, hi: 8.0 }, 0.25).unwrap();
        assert_eq!((ci.lo, ci.hi), (0.5, 2.0));
        assert!(efficiency_ci(Interval { lo: 2.0, hi: 8.0 }, 0.0).is_none());
    }

    #[test]
    fn target_errors_and_zero_cases() {
        assert_eq!(
            samples_for_relative_error(0.0, 0.0, 0.1).unwrap(),
            Some(0.0)
        );
        assert_eq!(
            samples_for_relative_error(1.0, -0.5, 0.1).unwrap(),
            Some(400.0)
        );
        assert_eq!(
            samples_for_relative_error(1.0, 1e-300, 1e-10).unwrap(),
            None
        );
        let e = samples_for_relative_error(-1.0, 1.0, 0.1).unwrap_err();
        assert_eq!(e.name, "variance");
        let e = samples_for_relative_error(1.0, f64::NAN, 0.1).unwrap_err();
        assert_eq!(e.name, "mean");
        assert_eq!(time_for_relative_error(1.0, 0.0, 1.0, 0.1).unwrap(), None);
        assert_eq!(
            time_for_relative_error(1.0, 1.0, -1.0, 0.1)
                .unwrap_err()
                .name,
            "seconds_per_sample"
        );
        assert_eq!(equal_time_variance(1.0, 0.0, 1.0).unwrap(), None);
        assert_eq!(equal_time_variance(0.0, 1.0, 1.0).unwrap(), Some(0.0));
        assert_eq!(
            equal_time_variance(1.0, 1.0, 0.0).unwrap_err().name,
            "budget_seconds"
        );
        // Equal-time variance is 1/(efficiency·budget).
        let (v, t, b) = (3.0, 2e-7, 10.0);
        let etv = equal_time_variance(v, t, b).unwrap().unwrap();
        assert!((etv - 1.0 / (efficiency(v, t).unwrap() * b)).abs() <= 1e-15 * etv);
    }
}
