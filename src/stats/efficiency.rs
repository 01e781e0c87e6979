//! Efficiency `1/(V·t)` of an estimator, its interval, and the samples or time a target
//! relative error needs.
//!
//! The efficiency's interval carries both of its measured inputs: the variance interval
//! (the values' sampling error) and a timing interval from replicate timings (a run's
//! [`TimePieces`], or repeated runs, [`mean_ci`]). The two are combined as a rectangle:
//! each at the Šidák level `√level`, mapped through `ε = 1/(V·t)`, which is monotone in
//! each ([`efficiency_ci_timed`]); ratios of efficiencies the same way ([`ratio_ci`]).
//!
//! Degenerate answers are `None`, never `inf` or `f64::MAX`: a zero-variance estimator has
//! no finite efficiency, a zero mean no relative error, a zero time per sample no cost.
//! JSON reports carry them as `null`.

use super::sidak::sidak_alpha;
use super::variance_ci::Interval;
use crate::error::{ParamError, non_negative, positive};
use serde::{Deserialize, Serialize};
use statrs::distribution::{ContinuousCDF, StudentsT};

/// The most timed pieces a run records ([`TimePieces`]).
pub const TIME_PIECES: usize = 8;

/// The fewest timing replicates that give a timing interval: 5 (a Student t interval with
/// 4 degrees of freedom; fewer leave the spread of the time itself too uncertain).
pub const MIN_TIME_REPLICATES: usize = 5;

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

/// The per-component level of a joint interval over `k` independent components at `level`:
/// Šidák's `level^(1/k)`[^sidak], so that all `k` cover together with probability `level`.
///
/// # Example
///
/// ```
/// use mclab::stats::efficiency::sidak_level;
///
/// assert!((sidak_level(0.95, 2) - 0.95f64.sqrt()).abs() < 1e-15);
/// ```
///
/// [^sidak]: Z. Šidák (1967), "Rectangular confidence regions for the means of multivariate
///     normal distributions", J. Amer. Statist. Assoc. 62(318).
pub fn sidak_level(level: f64, k: usize) -> f64 {
    1.0 - sidak_alpha(1.0 - level, k)
}

/// The two-sided Student t quantile `t_{(1+level)/2, dof}`.
fn student_quantile(level: f64, dof: usize) -> Option<f64> {
    let t = StudentsT::new(0.0, 1.0, dof as f64).ok()?;
    finite(t.inverse_cdf(0.5 * (1.0 + level)))
}

/// Wall-clock times of the pieces of one run: piece `i` took `seconds[i]` for `samples[i]`
/// samples. The run's time per sample is the ratio `Σ seconds / Σ samples`; the pieces are
/// its timing replicates ([`TimePieces::seconds_per_sample_ci`]).
///
/// A fixed array of at most [`TIME_PIECES`], so a run's result stays `Copy`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TimePieces {
    seconds: [f64; TIME_PIECES],
    samples: [u64; TIME_PIECES],
    len: usize,
}

impl TimePieces {
    /// Adds `seconds` for `samples` samples to piece `piece` (`< TIME_PIECES`; a larger
    /// index is folded into the last piece). Non-finite or negative seconds count as 0.
    pub fn add(&mut self, piece: usize, seconds: f64, samples: u64) {
        let i = piece.min(TIME_PIECES - 1);
        self.seconds[i] += finite(seconds).unwrap_or(0.0);
        self.samples[i] += samples;
        self.len = self.len.max(i + 1);
    }

    /// The number of pieces.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether no piece was timed.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The pieces as `(seconds, samples)`.
    pub fn pieces(&self) -> impl Iterator<Item = (f64, u64)> + '_ {
        (0..self.len).map(|i| (self.seconds[i], self.samples[i]))
    }

    /// The interval at `level` of the time per sample of the run's conditions, from its
    /// pieces as replicates: `None` with fewer than [`MIN_TIME_REPLICATES`] pieces, a piece
    /// without samples, or no positive lower end.
    ///
    /// # Formula
    ///
    /// The ratio estimate `t̂ = Σsᵢ/Σnᵢ` over `P` pieces of `nᵢ` samples taking `sᵢ`
    /// seconds, with the variance of a ratio estimate from its sample, Cochran 1977[^cochran]
    /// ch. 6: `Var(t̂) ≈ Σ(sᵢ − t̂·nᵢ)²/(P(P − 1)·n̄²)`, `n̄ = Σnᵢ/P`; the interval is
    /// `t̂ ± t_{P−1}·√Var(t̂)` (Student t, `P − 1` degrees of freedom). Pieces of unequal
    /// size or speed (a short last piece, a piece running fewer parallel groups) only widen
    /// it. It is the time of this run's conditions: another run under another load is
    /// another quantity (repeated runs and [`mean_ci`] measure that).
    ///
    /// [^cochran]: W. G. Cochran (1977), "Sampling Techniques", 3rd ed., Wiley, ch. 6
    ///     ("Ratio estimators").
    pub fn seconds_per_sample_ci(&self, level: f64) -> Option<Interval> {
        let p = self.len;
        if p < MIN_TIME_REPLICATES || self.samples[..p].contains(&0) {
            return None;
        }
        let (s, n): (f64, f64) = (
            self.seconds[..p].iter().sum(),
            self.samples[..p].iter().map(|&n| n as f64).sum(),
        );
        let t = finite(s / n)?;
        let ss: f64 = (0..p)
            .map(|i| {
                let d = self.seconds[i] - t * self.samples[i] as f64;
                d * d
            })
            .sum();
        let nbar = n / p as f64;
        let se = finite((ss / (p * (p - 1)) as f64).sqrt() / nbar)?;
        let half = student_quantile(level, p - 1)? * se;
        let lo = t - half;
        (lo > 0.0 && lo.is_finite()).then_some(Interval { lo, hi: t + half })
    }
}

/// The mean of i.i.d. replicates `xs` and its Student t interval at `level`
/// (`x̄ ± t_{n−1}·s/√n`): `None` with fewer than [`MIN_TIME_REPLICATES`] replicates or a
/// non-finite one. Used for quantities measured once per repeated run (the time per sample,
/// the per-sample variance).
///
/// # Example
///
/// ```
/// use mclab::stats::efficiency::mean_ci;
///
/// let (m, ci) = mean_ci(&[1.0, 2.0, 3.0, 4.0, 5.0], 0.95).unwrap();
/// assert_eq!(m, 3.0);
/// assert!(ci.lo < 3.0 && ci.hi > 3.0);
/// assert!(mean_ci(&[1.0, 2.0], 0.95).is_none());
/// ```
pub fn mean_ci(xs: &[f64], level: f64) -> Option<(f64, Interval)> {
    let n = xs.len();
    if n < MIN_TIME_REPLICATES || xs.iter().any(|x| !x.is_finite()) {
        return None;
    }
    let mean = xs.iter().sum::<f64>() / n as f64;
    let ss: f64 = xs.iter().map(|x| (x - mean) * (x - mean)).sum();
    let se = (ss / ((n - 1) * n) as f64).sqrt();
    let half = student_quantile(level, n - 1)? * se;
    finite(half).map(|h| {
        (
            mean,
            Interval {
                lo: mean - h,
                hi: mean + h,
            },
        )
    })
}

/// The efficiency interval from an interval of the variance and one of the time per sample,
/// each at the Šidák level `√level` for a joint `level` ([`sidak_level`]).
///
/// # Formula
///
/// `ε = 1/(V·t)` decreases in `V` and in `t`, so the rectangle `[V_lo, V_hi] × [t_lo, t_hi]`
/// maps into `[1/(V_hi·t_hi), 1/(V_lo·t_lo)]`; the variance depends on the seed alone and
/// the time on the machine, so the two cover together with probability at least the product
/// of their levels (Šidák 1967), and the efficiency interval at least that. This is the
/// conservative product of intervals; it covers the timing spread that
/// [`efficiency_ci`] leaves out.
///
/// # Edge cases
///
/// `None` when the upper end would be infinite (`V_lo = 0` or `t_lo = 0`) or not finite;
/// the lower end is `0` when `V_hi·t_hi` overflows.
///
/// # Example
///
/// ```
/// use mclab::stats::efficiency::efficiency_ci_timed;
/// use mclab::stats::variance_ci::Interval;
///
/// let ci = efficiency_ci_timed(Interval { lo: 0.5, hi: 2.0 }, Interval { lo: 0.25, hi: 1.0 });
/// assert_eq!(ci.map(|i| (i.lo, i.hi)), Some((0.5, 8.0)));
/// ```
pub fn efficiency_ci_timed(var_ci: Interval, time_ci: Interval) -> Option<Interval> {
    let (t_lo, t_hi) = (finite(time_ci.lo)?, finite(time_ci.hi)?);
    let upper = efficiency(finite(var_ci.lo)?, t_lo)?;
    let lower = efficiency(finite(var_ci.hi)?, t_hi)
        .unwrap_or(0.0)
        .min(upper);
    Some(Interval {
        lo: lower,
        hi: upper,
    })
}

/// The interval of the ratio `a/b` of two positive quantities from their intervals:
/// `[a_lo/b_hi, a_hi/b_lo]`, covering with probability at least the product of the two
/// levels for independent intervals (Šidák 1967; give each `√level` for a joint `level`).
/// `None` when `b_lo ≤ 0`, an end is negative or the result is not finite.
///
/// # Example
///
/// ```
/// use mclab::stats::efficiency::ratio_ci;
/// use mclab::stats::variance_ci::Interval;
///
/// let r = ratio_ci(Interval { lo: 2.0, hi: 4.0 }, Interval { lo: 1.0, hi: 2.0 }).unwrap();
/// assert_eq!((r.lo, r.hi), (1.0, 4.0));
/// ```
pub fn ratio_ci(a: Interval, b: Interval) -> Option<Interval> {
    let (a_lo, a_hi) = (finite(a.lo)?, finite(a.hi)?);
    let (b_lo, b_hi) = (finite(b.lo)?, finite(b.hi)?);
    if b_lo <= 0.0 {
        return None;
    }
    Some(Interval {
        lo: finite(a_lo / b_hi)?,
        hi: finite(a_hi / b_lo)?,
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
    use crate::points::stream::uniform;
    use crate::stats::moments::Moments;
    use crate::stats::sidak::binomial_band;
    use crate::stats::variance_ci::variance_ci;
    use rand::SeedableRng;
    use rand_xoshiro::Xoshiro256PlusPlus;

    /// A standard normal deviate by Box–Muller (`u₁ ∈ (0, 1]`).
    fn normal(rng: &mut Xoshiro256PlusPlus) -> f64 {
        let (u1, u2) = (1.0 - uniform(rng), uniform(rng));
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }

    /// One simulated measurement with a known efficiency: `n` values uniform on `[0, 1)`
    /// (`V = 1/12`) and 8 pieces of `n/8` samples whose times are `t·nᵢ·(1 + σ·z)`
    /// (`t = 10⁻⁸` s, `z` standard normal), so `ε = 12·10⁸`. Returns whether the timed
    /// rule's interval and the variance-only rule's cover `ε`, both at joint level 0.95.
    fn covers(rng: &mut Xoshiro256PlusPlus, n: u64, sigma: f64) -> (bool, bool) {
        let (v, t) = (1.0 / 12.0, 1e-8);
        let truth = 1.0 / (v * t);
        let mut m = Moments::new();
        for _ in 0..n {
            m.push(uniform(rng));
        }
        let mut pieces = TimePieces::default();
        for i in 0..TIME_PIECES {
            let z = normal(rng);
            pieces.add(i, t * (n / 8) as f64 * (1.0 + sigma * z), n / 8);
        }
        let part = sidak_level(0.95, 2);
        let timed = pieces
            .seconds_per_sample_ci(part)
            .and_then(|tc| efficiency_ci_timed(variance_ci(&m, part), tc))
            .is_some_and(|ci| ci.contains(truth));
        let t_hat = pieces.pieces().map(|(s, _)| s).sum::<f64>() / n as f64;
        let variance_only =
            efficiency_ci(variance_ci(&m, 0.95), t_hat).is_some_and(|ci| ci.contains(truth));
        (timed, variance_only)
    }

    /// Coverage of the efficiency interval against a known efficiency, with α fixed before
    /// the run: the misses of `M` simulated runs (seed `0x5eed_ef1c`) must stay at or under
    /// the upper end of the central 99.5 % band of Binomial(M, 0.05) (one-sided α = 0.0025
    /// per check; Šidák over the 4 checks gives a family α of 0.01). The timed rule is tested
    /// where timing dominates (±10 % per piece, 2·10⁴ values: time error ≈ 3.5 %, variance
    /// error ≈ 0.6 %) and where the variance dominates (±1 %, 2000 values); it is
    /// conservative by construction (coverage ≥ 0.95), so only too many misses fail. The
    /// wrong rule, the variance interval alone with the time taken as exact, must be
    /// rejected where timing dominates: its coverage there is about 0.27, caught at
    /// `M = 100` (about 73 misses against a limit of 11) and here at `M = 1000`.
    #[test]
    fn timed_efficiency_interval_covers_and_variance_only_does_not() {
        const SEED: u64 = 0x5eed_ef1c;
        const M: u64 = 1000;
        let (_, limit) = binomial_band(M, 0.05, 0.995);
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(SEED);
        let mut miss = [[0u64; 2]; 2];
        for (k, &(n, sigma)) in [(20_000u64, 0.1), (2_000, 0.01)].iter().enumerate() {
            for _ in 0..M {
                let (timed, variance_only) = covers(&mut rng, n, sigma);
                miss[k][0] += u64::from(!timed);
                miss[k][1] += u64::from(!variance_only);
            }
        }
        assert!(
            miss[0][0] <= limit && miss[1][0] <= limit,
            "timed rule misses {:?} of {M}, limit {limit}",
            [miss[0][0], miss[1][0]]
        );
        assert!(
            miss[0][1] > limit,
            "variance-only rule misses {} of {M} where timing dominates, limit {limit}",
            miss[0][1]
        );
        // The same wrong rule at M = 100: caught already.
        let (_, limit100) = binomial_band(100, 0.05, 0.995);
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(SEED);
        let caught = (0..100)
            .filter(|_| !covers(&mut rng, 20_000, 0.1).1)
            .count() as u64;
        assert!(
            caught > limit100,
            "{caught} misses of 100, limit {limit100}"
        );
    }

    /// The ratio-estimate timing interval by hand: pieces `(1, 10)`, `(3, 10)`, … `(9, 10)`
    /// s/samples give `t̂ = 25/50 = 0.5`, residuals `−4, −2, 0, 2, 4`, `Var = 40/(5·4·10²)`
    /// = `0.02`; the 95 % interval is `0.5 ± t₄·√0.02` (`t₄ = 2.7764451051977934`). Four
    /// pieces, or a piece of no samples, give none.
    #[test]
    fn timing_interval_by_hand() {
        let mut p = TimePieces::default();
        for (i, s) in [1.0, 3.0, 5.0, 7.0, 9.0].into_iter().enumerate() {
            p.add(i, s, 10);
        }
        let ci = p.seconds_per_sample_ci(0.95).unwrap();
        let half = 2.7764451051977934 * 0.02f64.sqrt();
        assert!((ci.lo - (0.5 - half)).abs() < 1e-12 && (ci.hi - (0.5 + half)).abs() < 1e-12);
        let mut four = TimePieces::default();
        for i in 0..4 {
            four.add(i, 1.0, 10);
        }
        assert_eq!(four.seconds_per_sample_ci(0.95), None);
        let mut empty = four;
        empty.add(4, 0.0, 0);
        assert_eq!(empty.seconds_per_sample_ci(0.95), None);
        // An index past the last piece folds into it.
        let mut folded = TimePieces::default();
        folded.add(20, 1.0, 3);
        assert_eq!(
            (folded.len(), folded.pieces().next()),
            (TIME_PIECES, Some((0.0, 0)))
        );
        // Ratio and timed intervals reject a non-positive denominator.
        let unit = Interval { lo: 1.0, hi: 2.0 };
        assert_eq!(ratio_ci(unit, Interval { lo: 0.0, hi: 1.0 }), None);
        assert_eq!(
            efficiency_ci_timed(unit, Interval { lo: 0.0, hi: 1.0 }),
            None
        );
    }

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

    /// The replicate interval by hand: `1, 2, 3, 4, 5` have mean `3`, `s²/n = 2.5/5 = 0.5`
    /// and the 95 % interval `3 ± t₄·√0.5` (`t₄ = 2.7764451051977934`); the same at the
    /// scale `10⁻⁹` of a time per sample. Five equal replicates give the zero-width
    /// interval; four replicates, or five with one not finite, give none.
    #[test]
    fn mean_ci_by_hand_at_five_replicates() {
        let t4 = 2.7764451051977934;
        for scale in [1.0, 1e-9] {
            let xs: Vec<f64> = [1.0, 2.0, 3.0, 4.0, 5.0]
                .iter()
                .map(|x| x * scale)
                .collect();
            let (m, ci) = mean_ci(&xs, 0.95).unwrap();
            let half = t4 * 0.5f64.sqrt() * scale;
            assert!((m / (3.0 * scale) - 1.0).abs() < 1e-15, "{m}");
            assert!(
                (ci.lo - (3.0 * scale - half)).abs() < 1e-12 * scale
                    && (ci.hi - (3.0 * scale + half)).abs() < 1e-12 * scale,
                "{ci:?} at scale {scale}"
            );
        }
        let (m, ci) = mean_ci(&[0.25; 5], 0.95).unwrap();
        assert_eq!((m, ci.lo, ci.hi), (0.25, 0.25, 0.25));
        assert_eq!(mean_ci(&[1.0, 2.0, 3.0, 4.0], 0.95), None);
        for bad in [f64::NAN, f64::INFINITY] {
            assert_eq!(mean_ci(&[1.0, 2.0, bad, 4.0, 5.0], 0.95), None, "{bad}");
        }
    }

    /// The replicate interval's spread is the sum of squared deviations from the mean, with
    /// no cancellation: replicates `10⁹ + y` (a common offset ten orders above their spread
    /// `y = 0.1 … 0.5`, as times per sample agree to many digits) give the half-width of
    /// `y` themselves. `x − 10⁹` is exact here (Sterbenz), and the offset mean's rounding
    /// `δ` (under an ulp of `5·10⁹` over 5, `2·10⁻⁷`) moves the sum of squares by
    /// `n·δ² < 10⁻¹²`. The ends are stored at the offset's magnitude, half an ulp of `10⁹`
    /// (`6·10⁻⁸`) each, so the half-widths differ by at most that; the test allows
    /// `2·10⁹·ε` (`4.4·10⁻⁷`). The one-pass form
    /// `Σ(x² − m²) = Σ(x − m)² + 2·n·m·(x̄ − m)` carries the mean's rounding times `2·n·m`,
    /// hundreds here against a sum of squares of `0.1`.
    #[test]
    fn mean_ci_is_shift_invariant_far_from_zero() {
        let offset = 1e9;
        let xs: Vec<f64> = [0.1, 0.2, 0.3, 0.4, 0.5]
            .iter()
            .map(|y| offset + y)
            .collect();
        let ys: Vec<f64> = xs.iter().map(|x| x - offset).collect();
        let (_, shifted) = mean_ci(&xs, 0.95).unwrap();
        let (_, near_zero) = mean_ci(&ys, 0.95).unwrap();
        let (h_shifted, h_near) = (
            0.5 * (shifted.hi - shifted.lo),
            0.5 * (near_zero.hi - near_zero.lo),
        );
        assert!(
            (h_shifted - h_near).abs() <= 2.0 * offset * f64::EPSILON,
            "half-width {h_shifted} at offset {offset}, {h_near} near zero"
        );
    }

    /// The ratio interval is `[a_lo/b_hi, a_hi/b_lo]`: `[2, 6]/[0.5, 4]` is `[0.5, 12]`; a
    /// denominator interval reaching `0` gives none.
    #[test]
    fn ratio_interval_divides_the_opposite_ends() {
        let r = ratio_ci(Interval { lo: 2.0, hi: 6.0 }, Interval { lo: 0.5, hi: 4.0 }).unwrap();
        assert_eq!((r.lo, r.hi), (0.5, 12.0));
        let a = Interval { lo: 2.0, hi: 6.0 };
        assert_eq!(ratio_ci(a, Interval { lo: 0.0, hi: 4.0 }), None);
    }

    /// The time to a target relative error is the samples it needs times the time per
    /// sample: `V = 4`, `μ = 2`, `r = 1 %` need `10⁴` samples, at `3·10⁻⁶` s each `0.03` s.
    #[test]
    fn time_for_relative_error_is_samples_times_seconds() {
        let n = samples_for_relative_error(4.0, 2.0, 0.01).unwrap().unwrap();
        assert!((n / 1e4 - 1.0).abs() < 1e-12, "{n}");
        let t = time_for_relative_error(4.0, 2.0, 3e-6, 0.01)
            .unwrap()
            .unwrap();
        assert!((t / 0.03 - 1.0).abs() < 1e-12, "{t}");
        assert_eq!(
            time_for_relative_error(4.0, 2.0, 0.0, 0.01).unwrap(),
            Some(0.0)
        );
    }

    /// Pieces are kept in their order, an untimed piece between two timed ones as
    /// `(0, 0)`; no piece is empty, one piece is not.
    #[test]
    fn time_pieces_keep_their_order_and_count() {
        let mut p = TimePieces::default();
        assert!(p.is_empty());
        assert_eq!((p.len(), p.pieces().count()), (0, 0));
        p.add(0, 0.5, 3);
        assert!(!p.is_empty());
        p.add(2, 0.25, 7);
        assert_eq!(p.len(), 3);
        let got: Vec<(f64, u64)> = p.pieces().collect();
        assert_eq!(got, vec![(0.5, 3), (0.0, 0), (0.25, 7)]);
    }

    /// A timing interval whose lower end would not be positive is none: four pieces at
    /// `0.1` s per sample and one at `10` s per sample give `t̂ = 2.08` s per sample with a
    /// half-width of about `5.5`.
    #[test]
    fn timing_interval_reaching_zero_is_none() {
        let mut p = TimePieces::default();
        for (i, s) in [1.0, 1.0, 1.0, 1.0, 100.0].into_iter().enumerate() {
            p.add(i, s, 10);
        }
        assert_eq!(p.seconds_per_sample_ci(0.95), None);
    }

    /// A timing interval whose lower end is exactly zero is none too: five pieces that took
    /// no measurable time (0 s for 10 samples each) give `t̂ = 0` with a zero spread, so the
    /// interval would be `[0, 0]`, with no positive lower end. One piece of `10⁻⁹` s among
    /// them leaves the lower end negative (also none); five equal pieces of `10⁻⁹` s give
    /// the one-point interval at `10⁻¹⁰` s a sample.
    #[test]
    fn timing_interval_of_zero_time_is_none() {
        let pieces = |s: [f64; 5]| {
            let mut p = TimePieces::default();
            for (i, s) in s.into_iter().enumerate() {
                p.add(i, s, 10);
            }
            p.seconds_per_sample_ci(0.95)
        };
        assert_eq!(pieces([0.0; 5]), None);
        assert_eq!(pieces([0.0, 0.0, 0.0, 0.0, 1e-9]), None);
        assert_eq!(
            pieces([1e-9; 5]),
            Some(Interval {
                lo: 1e-10,
                hi: 1e-10
            })
        );
    }

    /// The timed efficiency interval by hand: `V ∈ [0.5, 2]`, `t ∈ [0.25, 1]` give
    /// `ε ∈ [1/(2·1), 1/(0.5·0.25)] = [0.5, 8]`; a variance bound of `f64::MAX` leaves the
    /// lower end `0`.
    #[test]
    fn timed_efficiency_interval_by_hand() {
        let v = Interval { lo: 0.5, hi: 2.0 };
        let t = Interval { lo: 0.25, hi: 1.0 };
        let ci = efficiency_ci_timed(v, t).unwrap();
        assert_eq!((ci.lo, ci.hi), (0.5, 8.0));
        let wide = Interval {
            lo: 0.5,
            hi: f64::MAX,
        };
        let ci = efficiency_ci_timed(wide, Interval { lo: 0.25, hi: 2.0 }).unwrap();
        assert_eq!((ci.lo, ci.hi), (0.0, 8.0));
    }

    /// Šidák's per-component level: `0.95` for one component, `√0.95` for two, and a
    /// joint `0.99` over 4 gives `0.99^(1/4)`.
    #[test]
    fn sidak_level_is_the_kth_root() {
        assert!((sidak_level(0.95, 1) - 0.95).abs() < 1e-15);
        assert!((sidak_level(0.95, 2) - 0.95f64.sqrt()).abs() < 1e-15);
        assert!((sidak_level(0.99, 4) - 0.99f64.powf(0.25)).abs() < 1e-15);
    }
}
