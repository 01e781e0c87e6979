//! The verdict on a finished run (unbiasedness, variance interval, cost, efficiency): [`EstimateReport`].

use crate::estimator::rare_branch::rare_branch_reason;
use crate::estimator::run::{ESTIMATOR_BATCH, RunResult};

use crate::error::ParamError;
use crate::params::Params;
use crate::points::PointSet;
use crate::points::spanning;
use crate::stats::efficiency::{
    efficiency, efficiency_ci_timed, sidak_level, time_for_relative_error,
};
use crate::stats::mean_test::{MIN_HITS, Verdict, ZERO_VARIANCE_REL, mean_verdict, two_sided_p};
use crate::stats::variance_ci::variance_ci;
use serde::Serialize;
use statrs::distribution::{ContinuousCDF, StudentsT};
use std::collections::BTreeMap;

/// Level of the z test of the mean against the exact value: `α = 0.01` (two-sided).
pub const ALPHA: f64 = 0.01;

/// Confidence level of the variance (Bonett) and efficiency intervals.
pub const CI_LEVEL: f64 = 0.95;

/// The widest extrapolation of a measured time: `time_to_1pct` is given only within
/// `[seconds/2, 2·seconds]` of the run's own time.
pub const MAX_TIME_EXTRAPOLATION: f64 = 2.0;

/// The largest sample count accepted: `10¹⁰` (about a minute for the fastest estimators on
/// two cores; the moments stay accurate there).
pub const MAX_SAMPLES: u64 = 10_000_000_000;

/// The target of `time_to_1pct`: a relative standard error of 1%.
pub const TARGET_REL_ERROR: f64 = 0.01;

/// Full batches needed before the verdict on stratified or Sobol points uses their batch
/// means as replicates (a t test with at least 31 degrees of freedom). Fewer are not
/// enough: a hit count in a strip or box is nearly fixed by a net's strata, so its batch
/// means take two or three values, and 12 replicates that happen to show one of them make
/// the t test confidently wrong (measured: uniform-hemisphere on the default sphere at
/// 50 000 Sobol samples, p < 10⁻⁴ for a correct estimator).
pub const MIN_REPLICATES: u64 = 32;

/// Largest relative standard error `√((κ − 1)/B)` of the replicate variance (`κ` the
/// batch means' moment kurtosis, `B` their number) at which the replicate t test is
/// trusted; above it the verdict is `unreliable`.
pub const MAX_REPLICATE_VARIANCE_REL_ERROR: f64 = 0.5;

/// One estimator's result on one case: the `estimate --json` contract keys, plus `reasons`,
/// `efficiency_ci` and `time_to_1pct`. Every number is finite or `null`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EstimateReport {
    /// Case name.
    pub case: String,
    /// The `--param` pairs given.
    pub params: BTreeMap<String, String>,
    /// Estimator name.
    pub estimator: String,
    /// Point set name.
    pub points: String,
    /// Samples drawn.
    pub samples: u64,
    /// Seed of the run.
    pub seed: u64,
    /// The exact value.
    pub exact: f64,
    /// The sample mean.
    pub mean: f64,
    /// Standard error of the mean `s/√N`.
    pub std_error: f64,
    /// `|mean − exact|/|exact|` (`null` when `exact = 0`).
    pub rel_error: Option<f64>,
    /// `(mean − exact)/std_error`.
    pub z: f64,
    /// Two-sided normal p-value of `z`.
    pub p_value: f64,
    /// The verdict at level [`ALPHA`].
    pub verdict: Verdict,
    /// Why the verdict is not a plain z test (always given for `unreliable`).
    pub reasons: Vec<String>,
    /// Sample variance of `Y` (per sample).
    pub variance: f64,
    /// Bonett's 95% interval for the variance `[lo, hi]` (`null` ends when unbounded).
    pub variance_ci: [Option<f64>; 2],
    /// Wall-clock seconds of the sample loop.
    pub seconds: f64,
    /// `10⁹·seconds/samples`.
    pub ns_per_sample: f64,
    /// `1/(variance × seconds per sample)`; `null` when the variance is `0` or at rounding
    /// level (standard deviation `≤ 10⁻¹²·|exact|`: unbounded efficiency), or time is `0`.
    pub efficiency: Option<f64>,
    /// The 95 % efficiency interval `[lo, hi]` covering both measured inputs: Bonett's
    /// variance interval and the timing interval of the run's timed pieces, each at the
    /// Šidák level `√0.95` ([`efficiency_ci_timed`]). `null` with fewer than 5 timed pieces
    /// (runs of fewer than 5 batches of 4096), when the efficiency is `null`, or when
    /// the variance interval is unbounded.
    pub efficiency_ci: Option<[f64; 2]>,
    /// Seconds to a relative standard error of 1% of exact, `V·t/(0.01·exact)²`, given only
    /// when it lies within [`MAX_TIME_EXTRAPOLATION`]× of the run's measured `seconds`
    /// (`null` outside, and if exact is 0 or N < 2): the run's `std_error` at `seconds` is
    /// the measured point.
    pub time_to_1pct: Option<f64>,
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

/// Checks a sample count: `1 ≤ N ≤` [`MAX_SAMPLES`].
pub fn check_samples(samples: u64) -> Result<u64, ParamError> {
    if (1..=MAX_SAMPLES).contains(&samples) {
        Ok(samples)
    } else {
        Err(ParamError::new(
            "--samples",
            format!("an integer in [1, {MAX_SAMPLES}]"),
            samples,
        ))
    }
}

/// Builds the report of a finished run.
#[allow(clippy::too_many_arguments)]
pub fn report_from_run(
    case: &str,
    params: &Params,
    estimator: &str,
    points: PointSet,
    seed: u64,
    exact: f64,
    r: &RunResult,
) -> EstimateReport {
    let m = &r.moments;
    let mut v = mean_verdict(m, exact, ALPHA);
    // No hit at all: the zero spread is the absence of hits, not exactness, so the
    // zero-variance rule's `biased` would be a confident verdict on no evidence.
    let no_hits = m.count() > 0 && m.nonzero() == 0 && exact != 0.0;
    if no_hits {
        v.verdict = Verdict::Unreliable;
        v.z = 0.0;
        v.p_value = 1.0;
        v.reasons = vec![format!(
            "no non-zero samples in {} (need {MIN_HITS}): a rare-hit estimator whose expected \
             number of hits may be below one; zero variance here is no evidence",
            m.count()
        )];
    }
    // Zero spread above the exact value: every Y ≥ 0, so a rarely missed event (probability
    // p, a smaller value) lowers the mean by at most p·mean; if an event of probability
    // δ = (mean − exact)/mean goes unseen in N samples with probability (1 − δ)^N ≥ α, the
    // zero spread is no evidence of bias (cosine sampling of a disk covering all but 10⁻⁶ of
    // the hemisphere).
    let zero_spread_biased =
        v.verdict == Verdict::Biased && v.reasons.iter().any(|x| x.starts_with("zero variance"));
    if zero_spread_biased && exact > 0.0 && m.mean() > exact {
        let delta = (m.mean() - exact) / m.mean();
        let unseen = (m.count() as f64 * (-delta).ln_1p()).exp();
        if unseen >= ALPHA {
            v.verdict = Verdict::Unreliable;
            v.z = 0.0;
            v.p_value = 1.0;
            v.reasons = vec![format!(
                "zero spread in {} samples, mean above exact by {delta:.3e} relative: a rare \
                 smaller value of probability {delta:.3e} (a rare miss) goes unseen with \
                 probability {unseen:.3} >= alpha = {ALPHA}",
                m.count()
            )];
        }
    }
    // A MIS branch that rarely contributes carries a share of E the z test cannot see (the
    // other branch keeps Y non-zero). With fewer than MIN_HITS hits it makes the verdict
    // unreliable unless the estimator bounds its term and that bound, with the hit count,
    // shows its whole share below a tenth of the stated precision (rare_branch).
    let ci = variance_ci(m, CI_LEVEL);
    // The efficiency's two intervals, each at the Šidák level of a joint CI_LEVEL.
    let part_level = sidak_level(CI_LEVEL, 2);
    let eff_var_ci = variance_ci(m, part_level);
    let time_ci = r.pieces.seconds_per_sample_ci(part_level);
    if exact != 0.0 && !no_hits {
        let half_width = 0.5 * (ci.hi - ci.lo);
        let se = finite(m.std_error()).unwrap_or(0.0);
        for ((name, &hits), &bound) in r.branches.iter().zip(&r.branch_hits).zip(&r.branch_bounds) {
            if let Some(reason) =
                rare_branch_reason(name, hits, m.count(), bound, exact, se, half_width)
            {
                v.verdict = Verdict::Unreliable;
                v.reasons.push(reason);
            }
        }
    }
    // Stratified and Sobol points: the per-sample variance misstates the error of the mean
    // (stratification lowers it; a scrambled net's variance may exceed σ²/N by up to a
    // constant). Each full batch is an independently randomised point set, so the batch
    // means are i.i.d. replicates: the z test becomes a t test on them (Owen 2013, "Monte
    // Carlo theory, methods and examples", §17.2, replicated randomised QMC).
    let mut std_error = finite(m.std_error()).unwrap_or(0.0);
    let plain_z = v.reasons.is_empty() && v.verdict != Verdict::Unreliable;
    if points.spans_run() {
        spanning_verdict(points, m.count(), r.dims, plain_z, &mut v, &mut std_error);
    } else if points != PointSet::Independent
        && plain_z
        && let Some(se) = replicate_verdict(points, &r.batch_means, m.count(), exact, &mut v)
    {
        std_error = se;
    }
    let variance = m.variance().max(0.0);
    let samples = m.count();
    let t = r.seconds / samples.max(1) as f64;
    // Rounding-level spread (the zero-variance rule of `mean_verdict`): efficiency is
    // unbounded, reported as null, not as 1/(rounding noise).
    let zero_variance =
        !no_hits && m.std_dev() <= ZERO_VARIANCE_REL * m.mean().abs().max(exact.abs());
    let ci_lo = finite(ci.lo);
    let ci_hi = finite(ci.hi).filter(|h| *h < f64::MAX);
    EstimateReport {
        case: case.to_string(),
        params: params.pairs().clone(),
        estimator: estimator.to_string(),
        points: points.name().to_string(),
        samples,
        seed,
        exact,
        mean: m.mean(),
        std_error,
        rel_error: (exact != 0.0).then(|| ((m.mean() - exact) / exact).abs()),
        z: v.z,
        p_value: v.p_value,
        verdict: v.verdict,
        reasons: v.reasons,
        variance,
        variance_ci: if no_hits {
            [None, None]
        } else {
            [ci_lo, ci_hi]
        },
        seconds: r.seconds,
        ns_per_sample: 1e9 * t,
        efficiency: efficiency(variance, t).filter(|_| !zero_variance && !no_hits),
        efficiency_ci: match time_ci {
            _ if zero_variance || no_hits || eff_var_ci.hi >= f64::MAX => None,
            // efficiency_ci_timed's ends are finite whenever it gives them.
            Some(tc) => efficiency_ci_timed(eff_var_ci, tc).map(|i| [i.lo, i.hi]),
            None => None,
        },
        time_to_1pct: if exact == 0.0 || no_hits || samples < 2 {
            None
        } else {
            time_for_relative_error(variance, exact, t, TARGET_REL_ERROR)
                .ok()
                .flatten()
                .filter(|&x| {
                    x <= MAX_TIME_EXTRAPOLATION * r.seconds
                        && x * MAX_TIME_EXTRAPOLATION >= r.seconds
                })
        },
    }
}

/// The verdict of a run over a point set that spans it ([`PointSet::spans_run`]): its
/// batches are parts of one set, not replicates, so the error of the mean comes from the
/// bound `Var[Ȳ] ≤ Γ·σ²/N` ([`spanning::variance_factor`]): the z test's standard error
/// is scaled by `√Γ` (a conservative test), and where no bound is known the verdict is
/// `unreliable`. `plain_z`: the z test decided `v` (no other rule did).
fn spanning_verdict(
    points: PointSet,
    samples: u64,
    dims: usize,
    plain_z: bool,
    v: &mut crate::stats::mean_test::MeanVerdict,
    std_error: &mut f64,
) {
    let name = points.name();
    let Some(g) = spanning::variance_factor(points, samples, dims) else {
        v.verdict = Verdict::Unreliable;
        v.reasons.push(format!(
            "{name} points: one point set spans the run of {samples} samples in {dims} \
             dimension(s), where no bound on the variance of its mean is known (it needs at \
             most 2 dimensions, and for sobol-run N a power of two up to 2^32); judge it \
             over repetitions"
        ));
        return;
    };
    *std_error *= g.sqrt();
    if plain_z {
        v.z /= g.sqrt();
        v.p_value = two_sided_p(v.z);
        v.verdict = if v.p_value < ALPHA {
            Verdict::Biased
        } else {
            Verdict::Consistent
        };
    }
    v.reasons.push(format!(
        "{name} points: one point set spans the run, so the z test uses the bound \
         Var[mean] <= {g}·σ²/N (jittered sampling: Owen 2013 §10.4; a scrambled (0,m,s)-net: \
         Owen 1998), a conservative test"
    ));
}

/// The verdict of a stratified or Sobol run from its full batches' means `b` (replicates;
/// `samples` in all, the partial last batch left out), replacing the per-sample z test in
/// `v`; returns the replicates' standard error when it decided. With fewer than
/// [`MIN_REPLICATES`] batches (or no finite spread) `v` keeps its z test and says why it
/// misstates the error; replicates equal to rounding are exact or biased; replicates too
/// heavy-tailed are `unreliable`; otherwise a t test with `B − 1` degrees of freedom.
fn replicate_verdict(
    points: PointSet,
    b: &crate::stats::moments::Moments,
    samples: u64,
    exact: f64,
    v: &mut crate::stats::mean_test::MeanVerdict,
) -> Option<f64> {
    let name = points.name();
    let reps = b.count();
    let se = (b.variance().max(0.0) / reps.max(1) as f64).sqrt();
    if reps < MIN_REPLICATES || !se.is_finite() {
        v.reasons.push(format!(
            "{name} points: fewer than {MIN_REPLICATES} full batches of {ESTIMATOR_BATCH} for replicate \
             error bars; the z test uses the per-sample variance, which misstates the \
             error of the mean of stratified or quasi-random points"
        ));
        return None;
    }
    let left_out = samples - reps * ESTIMATOR_BATCH;
    let tail = if left_out > 0 {
        format!(" (the last {left_out} samples, a partial net, are left out of the test)")
    } else {
        String::new()
    };
    let scale = b.mean().abs().max(exact.abs());
    if b.std_dev() <= ZERO_VARIANCE_REL * scale {
        // Every net gives the same mean (a hit count fixed by the net's strata): as for a
        // zero-variance estimator, it is exact or wrong.
        let exact_match = (b.mean() - exact).abs() <= ZERO_VARIANCE_REL * scale;
        (v.z, v.p_value, v.verdict) = if exact_match {
            (0.0, 1.0, Verdict::Consistent)
        } else {
            (f64::MAX.copysign(b.mean() - exact), 0.0, Verdict::Biased)
        };
        v.reasons.push(format!(
            "{name} points: all {reps} independently randomised batches of {ESTIMATOR_BATCH} give the \
             same mean to rounding{tail}"
        ));
        return Some(0.0);
    }
    if ((b.kurtosis() - 1.0).max(0.0) / reps as f64).sqrt() > MAX_REPLICATE_VARIANCE_REL_ERROR {
        v.verdict = Verdict::Unreliable;
        v.reasons.push(format!(
            "{name} points: the {reps} batch means are too heavy-tailed (kurtosis {:.1}) for a \
             t test on them{tail}",
            b.kurtosis()
        ));
        return None;
    }
    let z = (b.mean() - exact) / se;
    let t = StudentsT::new(0.0, 1.0, (reps - 1) as f64).expect("reps ≥ 2");
    let p = (2.0 * t.sf(z.abs())).clamp(0.0, 1.0);
    v.z = z;
    v.p_value = p;
    v.verdict = if p < ALPHA {
        Verdict::Biased
    } else {
        Verdict::Consistent
    };
    v.reasons.push(format!(
        "{name} points: t test on the mean of {reps} independently randomised batches of \
         {ESTIMATOR_BATCH} ({} dof), not the per-sample variance{tail}",
        reps - 1
    ));
    Some(se)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::efficiency::{TIME_PIECES, TimePieces};
    use crate::stats::moments::Moments;

    /// `samples` cut into `min(8, samples)` pieces that each took the same time per sample,
    /// `seconds` in all.
    fn even_pieces(samples: u64, seconds: f64) -> TimePieces {
        let p = (TIME_PIECES as u64).min(samples);
        let mut t = TimePieces::default();
        for i in 0..p {
            let n = (i + 1) * samples / p - i * samples / p;
            t.add(i as usize, seconds * n as f64 / samples as f64, n);
        }
        t
    }

    /// The report of the run `r` on independent points, of a case of exact value `exact`.
    fn report_of(r: &RunResult, exact: f64) -> EstimateReport {
        report_from_run(
            "case",
            &Params::default(),
            "e",
            PointSet::Independent,
            7,
            exact,
            r,
        )
    }

    /// The report of a run on independent points whose values have moments `m`.
    fn report(m: Moments, exact: f64) -> EstimateReport {
        report_mis(m, exact, &[], [0, 0])
    }

    /// As [`report`], for a MIS estimator whose `branches` contributed `hits`.
    fn report_mis(
        m: Moments,
        exact: f64,
        branches: &'static [&'static str],
        hits: [u64; 2],
    ) -> EstimateReport {
        let r = RunResult {
            moments: m,
            batch_means: Moments::new(),
            branches,
            branch_hits: hits,
            branch_bounds: [None, None],
            dims: 1,
            seconds: 1e-3,
            pieces: even_pieces(m.count(), 1e-3),
        };
        let params = Params::default();
        report_from_run(
            "case",
            &params,
            "estimator",
            PointSet::Independent,
            7,
            exact,
            &r,
        )
    }

    /// The report of a run on `points` of `samples` values `exact ± 1` whose full batches
    /// have means `b`.
    fn report_replicates(points: PointSet, samples: u64, b: Moments, exact: f64) -> EstimateReport {
        let mut m = Moments::repeated(exact + 1.0, samples / 2);
        m.merge(&Moments::repeated(exact - 1.0, samples - samples / 2));
        report_points(points, m, b, exact)
    }

    /// The report of a one-dimensional run on `points` whose values have moments `m` and
    /// whose full batches have means `b`.
    fn report_points(points: PointSet, m: Moments, b: Moments, exact: f64) -> EstimateReport {
        report_points_in(points, 1, m, b, exact)
    }

    /// As [`report_points`], for an estimator of `dims` dimensions.
    fn report_points_in(
        points: PointSet,
        dims: usize,
        m: Moments,
        b: Moments,
        exact: f64,
    ) -> EstimateReport {
        let params = Params::default();
        let r = run_of(m, b, dims, 1e-3);
        report_from_run("case", &params, "estimator", points, 7, exact, &r)
    }

    /// A run of a single-technique estimator of `dims` dimensions whose values have moments
    /// `m` and whose full batches have means `b`, taking `seconds` in evenly timed pieces.
    fn run_of(m: Moments, b: Moments, dims: usize, seconds: f64) -> RunResult {
        RunResult {
            moments: m,
            batch_means: b,
            branches: &[],
            branch_hits: [0, 0],
            branch_bounds: [None, None],
            dims,
            seconds,
            pieces: even_pieces(m.count(), seconds),
        }
    }

    /// A point set that spans the run widens the z test's standard error by `√Γ` and
    /// divides z by it, then judges the new z at `ALPHA`. The run: 2¹⁶ values `exact +
    /// shift ± 1`, `shift` three standard errors of independent points. With the scrambled
    /// Sobol' run in 2 dimensions (`Γ = 2`) the standard error is `√2·SE`, z = 3/√2 ≈ 2.12
    /// and p ≈ 0.034 ≥ α: consistent. Jittered points (`Γ = 1`) keep SE and z = 3, p ≈ 0.0027
    /// < α: biased. Three dimensions, or a Sobol' run of 2¹⁶ + 2 samples, have no bound:
    /// unreliable, with the z test's values as it left them.
    #[test]
    fn spanning_sets_judge_z_over_the_root_of_their_variance_bound() {
        let (exact, n) = (0.5, 1u64 << 16);
        let values = |n: u64, shift: f64| {
            let mut m = Moments::repeated(exact + shift - 1.0, n / 2);
            m.merge(&Moments::repeated(exact + shift + 1.0, n - n / 2));
            m
        };
        let se = values(n, 0.0).std_error();
        let m = values(n, 3.0 * se);
        assert!((m.std_error() / se - 1.0).abs() < 1e-12);
        let rel = |a: f64, b: f64| ((a - b) / b).abs();
        for (set, gamma, verdict) in [
            (PointSet::SobolRun, 2.0f64, Verdict::Consistent),
            (PointSet::StratifiedRun, 1.0, Verdict::Biased),
        ] {
            let r = report_points_in(set, 2, m, Moments::new(), exact);
            assert!(
                rel(r.std_error, gamma.sqrt() * se) < 1e-12,
                "{set:?}: {}",
                r.std_error
            );
            assert!(rel(r.z, 3.0 / gamma.sqrt()) < 1e-9, "{set:?}: {}", r.z);
            assert_eq!(r.p_value, two_sided_p(r.z));
            assert_eq!(r.verdict, verdict, "{set:?}: {:?}", r.reasons);
            let bound = format!("Var[mean] <= {gamma}·σ²/N");
            assert!(r.reasons.iter().any(|x| x.contains(&bound)), "{set:?}");
        }
        let odd = values(n + 2, 3.0 * se);
        for (set, dims, m) in [
            (PointSet::StratifiedRun, 3, m),
            (PointSet::SobolRun, 2, odd),
        ] {
            let r = report_points_in(set, dims, m, Moments::new(), exact);
            assert_eq!(r.verdict, Verdict::Unreliable, "{set:?} in {dims}");
            assert!(
                r.reasons
                    .iter()
                    .any(|x| x.contains("no bound on the variance"))
            );
            assert!(rel(r.z, 3.0) < 1e-4, "{set:?} in {dims}: z {}", r.z);
        }
    }

    /// The z test's `p < ALPHA` has no tie: no f64 z gives a p-value of exactly
    /// `ALPHA = 0.01`. `two_sided_p` falls monotonically over the 2·10⁵ floats around its
    /// root and skips 0.01 (its step there is about 1.3·10⁻¹⁷, eight ulps of 0.01); farther
    /// away p is more than 10⁻¹² from 0.01, beyond statrs' `erfc` error. So `p < ALPHA`
    /// and `p <= ALPHA` decide alike for every input.
    #[test]
    fn no_z_has_a_p_value_of_exactly_alpha() {
        let (mut lo, mut hi) = (2.0f64, 3.0f64);
        while lo.next_up() < hi {
            let mid = 0.5 * (lo + hi);
            if two_sided_p(mid) > ALPHA {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        assert!(two_sided_p(lo) > ALPHA && two_sided_p(hi) < ALPHA);
        let mut z = lo;
        for _ in 0..100_000 {
            z = z.next_down();
        }
        let mut prev = two_sided_p(z);
        assert!(prev - ALPHA > 1e-12, "{prev}");
        for _ in 0..200_000 {
            z = z.next_up();
            let p = two_sided_p(z);
            assert!(p != ALPHA && p <= prev, "z {z:e}: p {p:e}");
            prev = p;
        }
        assert!(ALPHA - prev > 1e-12, "{prev}");
    }

    /// `b` full batch means: half `exact + shift − d`, half `exact + shift + d`, so that
    /// their t statistic is `shift·√(b − 1)/d`.
    fn two_point_means(b: u64, exact: f64, shift: f64, d: f64) -> Moments {
        let mut m = Moments::repeated(exact + shift - d, b / 2);
        m.merge(&Moments::repeated(exact + shift + d, b - b / 2));
        m
    }

    /// Stratified and Sobol points need [`MIN_REPLICATES`] full batches for the replicate t
    /// test: with 31 the per-sample z test stands (and says it misstates the error), with
    /// 32 the t test decides and reports the replicates' standard error; samples past the
    /// last full batch are said to be left out.
    #[test]
    fn replicate_t_test_needs_32_full_batches() {
        let exact = 0.5;
        let n31 = 31 * ESTIMATOR_BATCH;
        let r = report_replicates(
            PointSet::Sobol,
            n31,
            two_point_means(31, exact, 0.0, 1e-3),
            exact,
        );
        assert_eq!(r.verdict, Verdict::Consistent);
        assert_eq!(r.reasons.len(), 1);
        assert!(r.reasons[0].starts_with("sobol points: fewer than 32 full batches of 4096"));
        // The per-sample SE of ±1 around the mean: s² = N/(N − 1), SE = 1/√(N − 1).
        assert!((r.std_error - 1.0 / (n31 as f64 - 1.0).sqrt()).abs() < 1e-15);
        let n32 = 32 * ESTIMATOR_BATCH;
        for (samples, tail) in [
            (n32, ""),
            (
                n32 + 100,
                " (the last 100 samples, a partial net, are left out of the test)",
            ),
        ] {
            let b = two_point_means(32, exact, 0.0, 1e-3);
            let r = report_replicates(PointSet::Stratified, samples, b, exact);
            assert_eq!(r.verdict, Verdict::Consistent);
            let t_test = "stratified points: t test on the mean of 32 independently randomised \
                          batches of 4096 (31 dof), not the per-sample variance";
            assert_eq!(r.reasons, vec![format!("{t_test}{tail}")]);
            // s² = 32·d²/31, so SE = √(s²/32) = d/√31.
            assert!(
                (r.std_error - 1e-3 / 31f64.sqrt()).abs() < 1e-15,
                "{}",
                r.std_error
            );
        }
    }

    /// The replicate test is a t test with 31 degrees of freedom for 32 batches: `t = 2.741`
    /// has `p = 0.01007` there (consistent at α = 0.01; it would be `0.00994` at 32 dof and
    /// `0.0061` for a normal z), `t = 2.80` has `p = 0.0087` (biased).
    #[test]
    fn replicate_t_test_has_b_minus_one_degrees_of_freedom() {
        let (exact, d) = (0.5, 1e-3);
        for (t, verdict) in [(2.741, Verdict::Consistent), (2.80, Verdict::Biased)] {
            let b = two_point_means(32, exact, t * d / 31f64.sqrt(), d);
            let r = report_replicates(PointSet::Sobol, 32 * ESTIMATOR_BATCH, b, exact);
            assert!((r.z - t).abs() < 1e-9, "{}", r.z);
            assert_eq!(r.verdict, verdict, "t = {t}: p = {}", r.p_value);
        }
    }

    /// A zero-variance run on Sobol points is judged by the zero-variance rule alone (exact
    /// or wrong): its replicates add no test and no reason.
    #[test]
    fn zero_variance_on_sobol_points_needs_no_replicates() {
        let n = 32 * ESTIMATOR_BATCH;
        let r = report_points(
            PointSet::Sobol,
            Moments::repeated(0.25, n),
            Moments::repeated(0.25, 32),
            0.25,
        );
        assert_eq!((r.verdict, r.z, r.p_value), (Verdict::Consistent, 0.0, 1.0));
        assert_eq!(r.reasons.len(), 1, "{:?}", r.reasons);
        assert!(r.reasons[0].starts_with("zero variance"), "{:?}", r.reasons);
    }

    /// Replicates equal to rounding (relative to their size, here `10⁶`) are exact or
    /// biased, with `z = ±f64::MAX` on the side of the bias; replicates whose kurtosis puts the relative error of their variance above
    /// `0.5` are `unreliable`: 3 of 32 batch means apart (kurtosis 8.8, error 0.49) are
    /// tested, 1 of 32 apart (kurtosis 30) is not.
    #[test]
    fn replicates_at_rounding_and_heavy_tailed_replicates() {
        let n = 32 * ESTIMATOR_BATCH;
        let big = 1e6;
        let mut ulp = Moments::repeated(big, 16);
        ulp.merge(&Moments::repeated(big.next_up(), 16));
        for exact in [big, big * (1.0 + 1e-14)] {
            let r = report_replicates(PointSet::Sobol, n, ulp, exact);
            assert_eq!((r.verdict, r.z, r.p_value), (Verdict::Consistent, 0.0, 1.0));
            assert_eq!(r.std_error, 0.0);
            assert!(r.reasons[0].contains("all 32 independently randomised batches"));
        }
        // Biased either way, with z of the sign of `mean − exact`: `mean + exact` or
        // `mean/exact` would make the second one positive.
        for (exact, z) in [
            (big * (1.0 - 1e-9), f64::MAX),
            (big * (1.0 + 1e-9), -f64::MAX),
        ] {
            let r = report_replicates(PointSet::Sobol, n, ulp, exact);
            assert_eq!((r.verdict, r.z, r.p_value), (Verdict::Biased, z, 0.0));
        }

        let exact = 0.5;
        for (apart, verdict) in [(3, Verdict::Consistent), (1, Verdict::Unreliable)] {
            let mut b = Moments::repeated(exact, 32 - apart);
            b.merge(&Moments::repeated(exact + 1e-3, apart));
            let r = report_replicates(PointSet::Sobol, n, b, b.mean());
            assert_eq!(r.verdict, verdict, "{apart} apart: {:?}", r.reasons);
        }
    }

    /// Efficiency is unbounded (`null`) for a spread at rounding level relative to the
    /// values, here `10⁶` with one ulp of spread; a spread of `±1` at `10⁶` is a variance
    /// and has an efficiency (`1/(1·5·10⁻⁹)` at `10⁻³` s for `2·10⁵` samples).
    #[test]
    fn efficiency_is_null_for_a_spread_at_rounding_level() {
        let big = 1e6;
        let mut ulp = Moments::repeated(big, 100_000);
        ulp.merge(&Moments::repeated(big.next_up(), 100_000));
        let r = report(ulp, big);
        assert_eq!(r.verdict, Verdict::Consistent);
        assert!(r.variance > 0.0);
        assert_eq!((r.efficiency, r.efficiency_ci), (None, None));
        let mut spread = Moments::repeated(big - 1.0, 100_000);
        spread.merge(&Moments::repeated(big + 1.0, 100_000));
        let r = report(spread, big);
        let e = r.efficiency.expect("a variance of 1 has an efficiency");
        assert!((e / 2e8 - 1.0).abs() < 1e-4, "{e}");
        assert!(r.efficiency_ci.is_some());
    }

    /// The relative error is `|mean − exact|/|exact|`, `null` for an exact value of 0.
    #[test]
    fn relative_error_of_the_mean() {
        let m = Moments::from_slice(&[0.4, 0.6]);
        let r = report(m, 0.4);
        assert!(
            (r.rel_error.unwrap() - 0.25).abs() < 1e-15,
            "{:?}",
            r.rel_error
        );
        let r = report(m, -0.4);
        assert!(
            (r.rel_error.unwrap() - 2.25).abs() < 1e-15,
            "{:?}",
            r.rel_error
        );
        assert_eq!(report(m, 0.0).rel_error, None);
    }

    /// The per-branch hit rule of MIS: a branch seen in fewer than `MIN_HITS` samples makes
    /// the verdict `unreliable`; with exact value 0 every branch's share is 0 and the z test
    /// stands; a run without any hit says so once, not once more per branch.
    #[test]
    fn mis_branch_rule() {
        const AB: &[&str] = &["a", "b"];
        let mut m = Moments::repeated(1.0, 1000);
        m.merge(&Moments::repeated(-1.0, 1000));
        let r = report_mis(m, 0.0, AB, [MIN_HITS, MIN_HITS - 1]);
        assert_eq!(r.verdict, Verdict::Consistent, "{:?}", r.reasons);
        assert!(r.reasons.is_empty(), "{:?}", r.reasons);
        let r = report_mis(m, 1e-3, AB, [MIN_HITS, MIN_HITS - 1]);
        assert_eq!(r.verdict, Verdict::Unreliable);
        assert_eq!(r.reasons.len(), 1);
        assert!(r.reasons[0].starts_with("MIS branch b contributed in only 999 samples"));
        let r = report_mis(m, 1e-3, AB, [MIN_HITS, MIN_HITS]);
        assert_eq!(r.verdict, Verdict::Consistent, "{:?}", r.reasons);
        let r = report_mis(Moments::repeated(0.0, 5000), 0.5, AB, [0, 0]);
        assert_eq!(r.verdict, Verdict::Unreliable);
        assert_eq!(r.reasons.len(), 1, "{:?}", r.reasons);
        assert!(r.reasons[0].starts_with("no non-zero samples in 5000"));
        assert_eq!((r.efficiency, r.time_to_1pct), (None, None));
    }

    /// A rare branch's variance bound is judged against the half-width `(hi − lo)/2` of
    /// the report's variance interval: with values `−0.5`, `0.5`, `1.5` equally often in
    /// `10⁶` samples (`s² = 2/3`, kurtosis 1.5, `h ≈ 6·10⁻⁴`) and a branch seen 3 times
    /// whose term bound `M = 10` gives `B_μ < 0.1·SE` but `0.1·h < B_σ² < 0.01`, the
    /// verdict is `unreliable` for the variance; at `M = 0.5` (`B_σ² < 0.1·h`) it stays
    /// `consistent`. A half-width taken as `0.5 + (hi − lo)`, `0.5/(hi − lo)`, `hi/(2lo)`
    /// or `(hi + lo)/2` would be about 0.5 or more and pass `M = 10`.
    #[test]
    fn rare_branch_variance_is_judged_against_the_interval_half_width() {
        use crate::estimator::rare_branch::{BranchBound, Coupling, rare_share};
        let n = 999_999u64;
        let mut m = Moments::repeated(1.5, n / 3);
        m.merge(&Moments::repeated(0.5, n / 3));
        m.merge(&Moments::repeated(-0.5, n / 3));
        let ci = variance_ci(&m, CI_LEVEL);
        let h = 0.5 * (ci.hi - ci.lo);
        let report_with = |max_term: f64| {
            let bound = BranchBound {
                max_term,
                hit_probability: 3e-6,
                coupling: Coupling::Independent,
            };
            let s = rare_share(bound, 3, n, 0.5, m.std_dev());
            let r = RunResult {
                moments: m,
                batch_means: Moments::new(),
                branches: &["a", "b"],
                branch_hits: [MIN_HITS, 3],
                branch_bounds: [None, Some(bound)],
                dims: 1,
                seconds: 1e-3,
                pieces: even_pieces(n, 1e-3),
            };
            (s, report_of(&r, 0.5))
        };
        let (s, r) = report_with(10.0);
        assert!(s.mean_bound < 0.1 * m.std_error(), "{s:?}");
        assert!(
            s.variance_bound > 0.1 * h && s.variance_bound < 0.01,
            "{s:?}, h = {h}"
        );
        assert_eq!(r.verdict, Verdict::Unreliable, "{:?}", r.reasons);
        assert!(
            r.reasons.iter().any(|x| x.contains("variance")),
            "{:?}",
            r.reasons
        );
        let (s, r) = report_with(0.5);
        assert!(s.variance_bound < 0.1 * h, "{s:?}, h = {h}");
        assert_eq!(r.verdict, Verdict::Consistent, "{:?}", r.reasons);
    }

    /// The report's variance interval: both ends for a run of many samples (`lo < s² <
    /// hi`, finite).
    #[test]
    fn variance_interval_is_reported_with_both_ends() {
        let mut m = Moments::repeated(1.5, 5000);
        m.merge(&Moments::repeated(-0.5, 5000));
        let r = report(m, 0.5);
        let [lo, hi] = r.variance_ci;
        let (lo, hi) = (lo.unwrap(), hi.expect("a finite upper end"));
        assert!(
            lo < r.variance && r.variance < hi,
            "[{lo}, {hi}] vs {}",
            r.variance
        );
    }

    /// The sample count's range is `[1, MAX_SAMPLES]`, both ends included, and a count in
    /// it is returned unchanged: 0 and `MAX_SAMPLES + 1` are errors naming `--samples`.
    #[test]
    fn sample_counts_from_one_to_the_maximum() {
        for n in [1, 2, 12_345, MAX_SAMPLES] {
            assert_eq!(check_samples(n), Ok(n));
        }
        for n in [0, MAX_SAMPLES + 1, u64::MAX] {
            let e = check_samples(n).unwrap_err();
            assert!(e.to_string().contains("--samples"), "{e}");
        }
    }

    /// Runs of 0 and 1 samples have no variance estimate: `unreliable` for that reason (not
    /// for want of hits), no upper variance bound, and no efficiency or time to 1%; at 2
    /// samples the variance and efficiency are reported, and the time to 1% where it lies
    /// within 2× of the measured time.
    #[test]
    fn runs_of_zero_one_and_two_samples() {
        for (m, n) in [(Moments::new(), 0), (Moments::from_slice(&[0.4]), 1)] {
            let r = report(m, 0.5);
            assert_eq!(r.verdict, Verdict::Unreliable);
            assert_eq!(
                r.reasons,
                vec![format!("{n} samples: a variance needs at least 2")]
            );
            assert_eq!(r.variance_ci, [Some(0.0), None]);
            assert_eq!(
                (r.efficiency, r.efficiency_ci, r.time_to_1pct),
                (None, None, None)
            );
        }
        // 0.4 and 0.6: s² = 0.02, t = 5e-4 s per sample; 1% of 0.5 needs
        // N = 0.02/0.005² = 800 samples, 0.4 s, 400 times the measured 1 ms: not given.
        // Efficiency 1/(0.02·5e-4) = 1e5; two timed pieces give no timing interval.
        let r = report(Moments::from_slice(&[0.4, 0.6]), 0.5);
        assert!((r.variance - 0.02).abs() < 1e-15);
        assert_eq!((r.ns_per_sample, r.rel_error), (5e5, Some(0.0)));
        assert_eq!(r.time_to_1pct, None);
        assert!((r.efficiency.unwrap() - 1e5).abs() < 1e-6);
        assert_eq!(r.efficiency_ci, None);
        // 0.495 and 0.505: s² = 5e-5 needs N = 5e-5/0.005² = 2 samples for 1 % of 0.5,
        // the measured 1 ms itself: two samples are enough for a time to 1 %.
        let r = report(Moments::from_slice(&[0.495, 0.505]), 0.5);
        let t = r
            .time_to_1pct
            .expect("two samples, within the measured range");
        assert!((t / 1e-3 - 1.0).abs() < 1e-12, "{t}");
    }

    /// A time to 1 % needs a relative error: with an exact value of 0, or no non-zero sample,
    /// none is given, even for a run whose clock did not advance (`seconds = 0`), where a
    /// spread of zero would otherwise need zero seconds and pass the 2× window. The
    /// control: the same zero-second run of a constant equal to a non-zero exact value is
    /// given that time, 0 s.
    #[test]
    fn no_time_to_1pct_without_a_relative_error_even_at_zero_seconds() {
        let zero_time = |m: Moments| run_of(m, Moments::new(), 1, 0.0);
        let constant = Moments::repeated(0.7, 2 * MIN_HITS);
        let no_hits = Moments::repeated(0.0, 2 * MIN_HITS);
        for (m, exact, expected) in [
            (constant, 0.0, None),
            (no_hits, 0.5, None),
            (constant, 0.7, Some(0.0)),
        ] {
            let r = report_of(&zero_time(m), exact);
            assert_eq!(r.time_to_1pct, expected, "mean {} exact {exact}", r.mean);
            assert_eq!((r.efficiency, r.efficiency_ci), (None, None));
        }
    }

    /// `time_to_1pct` is given within 2× of the measured time only, on both sides. Values
    /// `0.5 ± 1` (`s² = N/(N − 1)`) need `N₁% = 40000·N/(N − 1)` samples for 1 % of 0.5, so
    /// `T = 40000/(N − 1)·seconds`: `4×` at `N = 10000` and `2.0001×` at `20000` (not
    /// given), `1.9999×` at `20002`, `1.000025×` at `40000` and `0.500006×` at `80000`
    /// (given), `0.49999×` at `80004` and `0.4×` at `100000` (not given: the run is already
    /// more precise than 1 %, and the time is an interpolation below half the measured
    /// one). A rule that extrapolates without limit would give all seven.
    #[test]
    fn time_to_1pct_is_not_extrapolated_beyond_twice_the_measured_time() {
        for (n, given) in [
            (10_000u64, false),
            (20_000, false),
            (20_002, true),
            (40_000, true),
            (80_000, true),
            (80_004, false),
            (100_000, false),
        ] {
            let mut m = Moments::repeated(1.5, n / 2);
            m.merge(&Moments::repeated(-0.5, n / 2));
            let r = report(m, 0.5);
            let want = 40_000.0 / (n as f64 - 1.0) * 1e-3;
            match r.time_to_1pct {
                Some(t) => {
                    assert!(given, "N = {n}: {t} s given");
                    assert!((t / want - 1.0).abs() < 1e-12, "N = {n}: {t} vs {want}");
                }
                None => assert!(!given, "N = {n}: not given"),
            }
        }
    }

    /// The efficiency interval carries the timing spread of the run's pieces: pieces of
    /// equal speed leave the variance interval's (at the Šidák level √0.95, so wider than
    /// the 95 % variance interval's image); pieces ±20 % apart widen it; four pieces give
    /// no interval.
    #[test]
    fn efficiency_interval_carries_the_timing_spread() {
        let mut m = Moments::repeated(1.5, 100_000);
        m.merge(&Moments::repeated(-0.5, 100_000));
        let mk = |pieces: TimePieces| {
            let r = RunResult {
                moments: m,
                batch_means: Moments::new(),
                branches: &[],
                branch_bounds: [None, None],
                branch_hits: [0, 0],
                dims: 1,
                seconds: 1e-2,
                pieces,
            };
            report_of(&r, 0.5)
        };
        let even = mk(even_pieces(200_000, 1e-2));
        let [lo, hi] = even.efficiency_ci.unwrap();
        let v95 = variance_ci(&m, CI_LEVEL);
        let t = 1e-2 / 200_000.0;
        assert!(lo < 1.0 / (v95.hi * t) && hi > 1.0 / (v95.lo * t));
        let e = even.efficiency.unwrap();
        assert!(lo < e && e < hi);
        let mut spread = TimePieces::default();
        for i in 0..8 {
            let f = if i % 2 == 0 { 0.8 } else { 1.2 };
            spread.add(i, f * 1e-2 / 8.0, 25_000);
        }
        let [slo, shi] = mk(spread).efficiency_ci.unwrap();
        // t̂ is the same; its standard error is 0.2/√7 = 7.6 % of t̂ and the t₇ quantile at
        // the Šidák level √0.95 is 2.8: the time interval is t̂·[0.785, 1.215].
        assert!(
            slo < 0.85 * lo && shi > 1.15 * hi,
            "[{slo}, {shi}] vs [{lo}, {hi}]"
        );
        let mut four = TimePieces::default();
        for i in 0..4 {
            four.add(i, 1e-2 / 4.0, 50_000);
        }
        assert_eq!(mk(four).efficiency_ci, None);
    }

    /// The rare-miss rule (zero spread above the exact value, a smaller value unseen) is for
    /// zero-variance runs judged biased only: a zero-variance run above the exact value by
    /// rounding stays consistent, and a precise run biased by the z test stays biased even
    /// when a miss of its relative bias would go unseen (`(1 − 10⁻⁵)^(10⁵) ≈ 0.37 ≥ α`).
    #[test]
    fn rare_miss_rule_only_relabels_zero_spread_bias() {
        let r = report(Moments::repeated(0.1 + 0.2, 1000), 0.3);
        assert!(r.mean > r.exact);
        assert_eq!(r.verdict, Verdict::Consistent);
        let (mean, spread) = (1.0 + 1e-5, 1e-7);
        let mut m = Moments::repeated(mean - spread, 50_000);
        m.merge(&Moments::repeated(mean + spread, 50_000));
        let r = report(m, 1.0);
        assert_eq!(r.verdict, Verdict::Biased, "{:?}", r.reasons);
        assert!(r.reasons.is_empty() && r.z > 1e4, "{:?}", r.reasons);
    }

    /// The rare-miss rule on values of size `10³` (relative quantities, not absolute): zero
    /// spread `10⁻⁶` relative above the exact value in `10⁵` samples is a miss of probability
    /// `10⁻⁶` unseen with probability `0.905 ≥ α` (`unreliable`); `10⁻⁴` relative would be
    /// seen but for probability `e⁻¹⁰ < α` (`biased`).
    #[test]
    fn rare_miss_rule_is_relative_to_the_mean() {
        let exact = 1e3;
        let r = report(Moments::repeated(exact * (1.0 + 1e-6), 100_000), exact);
        assert_eq!(r.verdict, Verdict::Unreliable, "{:?}", r.reasons);
        assert!(
            r.reasons[0].contains("probability 0.905"),
            "{:?}",
            r.reasons
        );
        let r = report(Moments::repeated(exact * (1.0 + 1e-4), 100_000), exact);
        assert_eq!(
            (r.verdict, r.p_value),
            (Verdict::Biased, 0.0),
            "{:?}",
            r.reasons
        );
    }
}
