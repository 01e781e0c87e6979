//! Estimators: a case plus one or more sampling techniques built from the warps, the sample
//! loop that runs them over a point set, and the report of their verdicts.
//!
//! - [`technique`]: directions at the origin with solid-angle densities (hemisphere, cosine,
//!   light area, light solid angle).
//! - [`kernel`]: the techniques and cases as `Copy` values with branch-free methods, and
//!   the batch loops over them that the single-technique and MIS estimators run.
//! - [`single`]: one technique, `Y = f(wi)/pdf(wi)`.
//! - [`mis`]: multiple importance sampling of two techniques (Veach 1997, ch. 9):
//!   multi-sample with the balance or power heuristic, and one-sample balance.
//! - [`line`](mod@line): one-dimensional estimators of the [`crate::case::Line1D`] integrals.
//! - [`rare_branch`]: what a rarely seen MIS branch can still contribute to the mean and
//!   the variance, from its bounded term and its hit count.
//! - [`run`]: the batched, parallel, deterministic sample loop.
//! - [`verdict`]: the [`EstimateReport`] of a finished run (its verdict, variance interval,
//!   cost); [`crate::catalog::estimate()`] looks a case and an estimator up by name and runs them.

pub mod kernel;
pub mod line;
pub mod lobe;
pub mod mis;
pub mod rare_branch;
pub mod run;
pub mod single;
pub mod technique;
pub mod verdict;

use crate::stats::moments::Moments;

/// A Monte Carlo estimator: a function `Y(u)` of `dims()` uniform numbers whose expectation
/// is the case's exact value.
pub trait Estimator: Send + Sync {
    /// How many uniform numbers one sample uses.
    fn dims(&self) -> usize;

    /// The estimate `Y(u)` from one point `u` (`u.len() == dims()`); finite.
    fn eval(&self, u: &[f64]) -> f64;

    /// Names of the sampling branches whose hits are counted (MIS: both techniques); empty
    /// for single-technique estimators, whose hits are the non-zero samples.
    fn branches(&self) -> &'static [&'static str] {
        &[]
    }

    /// For each branch of [`Estimator::branches`], a bound on the term it adds to a sample
    /// where it contributes (from the estimator's weights and its techniques' densities),
    /// used by the verdict to tell a rare branch that cannot matter from one that may
    /// ([`rare_branch`]). `None` where no bound is known: the verdict then flags a rarely
    /// seen branch whatever its size.
    fn branch_bounds(&self) -> [Option<rare_branch::BranchBound>; 2] {
        [None, None]
    }

    /// [`Estimator::eval`], also counting in `hits[i]` whether branch `i` contributed a
    /// non-zero term (a rare branch is invisible in `Y`'s non-zero count when another branch
    /// always contributes).
    fn eval_counting(&self, u: &[f64], hits: &mut [u64; 2]) -> f64 {
        let _ = hits;
        self.eval(u)
    }

    /// Adds `Y` of every point of `points` (`dims()` numbers each) to `t`.
    ///
    /// The batch's values are computed first, then summarised by
    /// [`Moments::from_batch`] (two passes, no per-value division or serial chain) and
    /// merged into `t`: the same result for the same points.
    fn accumulate(&self, points: &[f64], t: &mut Tally) {
        let d = self.dims();
        let hits = &mut t.branch_hits;
        let ys: Vec<f64> = points
            .chunks_exact(d)
            .map(|u| self.eval_counting(u, hits))
            .collect();
        t.moments.merge(&Moments::from_batch(&ys));
    }
}

impl<E: Estimator + ?Sized> Estimator for Box<E> {
    fn dims(&self) -> usize {
        (**self).dims()
    }
    fn eval(&self, u: &[f64]) -> f64 {
        (**self).eval(u)
    }
    fn branches(&self) -> &'static [&'static str] {
        (**self).branches()
    }
    fn eval_counting(&self, u: &[f64], hits: &mut [u64; 2]) -> f64 {
        (**self).eval_counting(u, hits)
    }
    fn branch_bounds(&self) -> [Option<rare_branch::BranchBound>; 2] {
        (**self).branch_bounds()
    }
    fn accumulate(&self, points: &[f64], t: &mut Tally) {
        (**self).accumulate(points, t)
    }
}

/// What a batch (or a run) accumulates: the moments of `Y` and, per MIS branch, how many
/// samples it contributed to.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Tally {
    /// Moments of `Y`.
    pub moments: Moments,
    /// Non-zero contributions of each branch ([`Estimator::branches`]).
    pub branch_hits: [u64; 2],
    /// Moments of the means of the full batches (one value per batch of
    /// [`run::ESTIMATOR_BATCH`] samples): independent replicates of a randomised point set, the error
    /// estimate for stratified and Sobol points ([`verdict::report_from_run`]).
    pub batch_means: Moments,
}

impl Tally {
    /// Adds `other` (moments merged, counts summed).
    pub fn merge(&mut self, other: &Tally) {
        self.moments.merge(&other.moments);
        self.branch_hits[0] += other.branch_hits[0];
        self.branch_hits[1] += other.branch_hits[1];
        self.batch_means.merge(&other.batch_means);
    }
}

/// `value/pdf`, and `0` where the sample carries nothing (`value = 0`), has no density or
/// the quotient is not finite. A select, not a branch (the quotient is formed always), so
/// loops over it vectorise.
#[inline(always)]
pub fn ratio(value: f64, pdf: f64) -> f64 {
    let y = value / pdf;
    if value == 0.0 || pdf <= 0.0 || !y.is_finite() {
        0.0
    } else {
        y
    }
}
pub use verdict::{ALPHA, EstimateReport, MAX_SAMPLES};
