//! The sample loop: fixed-size batches, each from its own stream, run in parallel and merged
//! in batch order, so the result depends on the seed alone.

use super::rare_branch::BranchBound;
use super::{Estimator, Tally};
use crate::points::{PointSet, SOBOL_MAX_BATCH, lanes::LANES};
use crate::stats::moments::Moments;
use rayon::prelude::*;
use std::time::Instant;

/// Samples per batch (a Sobol batch is one independently scrambled net of this many points,
/// within [`SOBOL_MAX_BATCH`]).
pub const ESTIMATOR_BATCH: u64 = 4096;

/// Batches handed to rayon at once; the loop's memory is `O(GROUP)` whatever `N` is.
pub const GROUP: u64 = 256;

const _: () = assert!(ESTIMATOR_BATCH as usize <= SOBOL_MAX_BATCH);

/// What a run measured: the merged moments of `Y` and the wall time of the loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunResult {
    /// Moments of the `samples` values of `Y`, merged in batch order.
    pub moments: Moments,
    /// Moments of the full batches' means ([`Tally::batch_means`]).
    pub batch_means: Moments,
    /// The estimator's MIS branches and how many samples each contributed to.
    pub branches: &'static [&'static str],
    /// Non-zero contributions per branch.
    pub branch_hits: [u64; 2],
    /// The estimator's bounds on each branch's term ([`Estimator::branch_bounds`]).
    pub branch_bounds: [Option<BranchBound>; 2],
    /// Wall-clock seconds of the loop (`std::time::Instant`).
    pub seconds: f64,
}

/// Samples per chunk: [`GROUP`] batches of [`ESTIMATOR_BATCH`] (`2²⁰`), the unit of work a sharded
/// run hands out (`mclab run --shard`, docs/distributed.md).
pub const CHUNK: u64 = ESTIMATOR_BATCH * GROUP;

/// The number of chunks of a run of `samples` samples (the last one may be shorter).
pub fn chunk_count(samples: u64) -> u64 {
    samples.div_ceil(CHUNK)
}

/// The tally of chunk `c` of a run of `samples` samples seeded `seed`: its batches
/// `c·GROUP ..` (at most [`GROUP`]) in parallel, merged in batch order.
///
/// # Formula
///
/// Batch `k` draws from `batch_rng(seed, k)` as in [`run`]; the chunk's tally is the fold
/// `((t₀ ⊕ t₁) ⊕ t₂) ⊕ …` of its batch tallies in batch order, so it is a function of
/// `(est, points, samples, seed, c)` alone, whichever machine, process or thread computes it.
pub fn chunk_tally<E: Estimator + ?Sized>(
    est: &E,
    points: PointSet,
    samples: u64,
    seed: u64,
    c: u64,
) -> Tally {
    debug_assert!(c < chunk_count(samples));
    let batches = samples.div_ceil(ESTIMATOR_BATCH);
    let first = c * GROUP;
    let last = (first + GROUP).min(batches);
    let groups: Vec<u64> = (first..last).step_by(LANES).collect();
    let parts: Vec<Vec<Tally>> = groups
        .into_par_iter()
        .map_init(
            || std::array::from_fn::<Vec<f64>, LANES, _>(|_| Vec::new()),
            |bufs, k0| {
                let ks: Vec<u64> = (k0..(k0 + LANES as u64).min(last)).collect();
                let n = |k: u64| (samples - k * ESTIMATOR_BATCH).min(ESTIMATOR_BATCH) as usize;
                points.fill_batches(
                    seed,
                    k0,
                    &ks.iter().map(|&k| n(k)).collect::<Vec<_>>(),
                    est.dims(),
                    bufs,
                );
                ks.iter()
                    .zip(bufs.iter())
                    .map(|(&k, buf)| batch_tally(est, buf, n(k)))
                    .collect()
            },
        )
        .collect();
    let mut t = Tally::default();
    for p in parts.iter().flatten() {
        t.merge(p);
    }
    t
}

/// The tally of one batch of `n` samples whose points are `buf`.
fn batch_tally<E: Estimator + ?Sized>(est: &E, buf: &[f64], n: usize) -> Tally {
    let mut t = Tally::default();
    est.accumulate(buf, &mut t);
    if n as u64 == ESTIMATOR_BATCH {
        t.batch_means.push(t.moments.mean());
    }
    t
}

/// Runs `samples` samples of `est` over `points`, seeded `seed`, on the current rayon pool.
///
/// # Formula
///
/// Batch `k` (size [`ESTIMATOR_BATCH`], the last one shorter) draws its points from
/// `batch_rng(seed, k)` (eight batches at a time by [`PointSet::fill_batches`], the same
/// points as [`PointSet::fill`] from each batch's stream) and accumulates its own
/// [`Moments`]; groups of [`LANES`] batches of a chunk of [`GROUP`] run in parallel and are merged in batch order into the chunk's
/// tally ([`chunk_tally`]), and the chunk tallies are merged in chunk order. The moments are
/// therefore bit-identical for any number of threads, and equal to the merge of the chunks
/// computed anywhere else (a sharded run); only `seconds` differs. Memory is `O(GROUP)`
/// batch tallies whatever `samples` is.
///
/// # Example
///
/// ```
/// use mclab::case::Line1D;
/// use mclab::estimator::{line::{LineEstimator, Sampler1D}, run::run};
/// use mclab::points::PointSet;
/// let est = LineEstimator::new(Line1D::Square, Sampler1D::Uniform { lo: 0.0, width: 2.0 });
/// let r = run(&est, PointSet::Independent, 10_000, 7);
/// assert_eq!(r.moments.count(), 10_000);
/// assert!((r.moments.mean() - 8.0 / 3.0).abs() < 0.1);
/// ```
pub fn run<E: Estimator + ?Sized>(est: &E, points: PointSet, samples: u64, seed: u64) -> RunResult {
    let start = Instant::now();
    let mut total = Tally::default();
    for c in 0..chunk_count(samples) {
        total.merge(&chunk_tally(est, points, samples, seed, c));
    }
    RunResult {
        moments: total.moments,
        branches: est.branches(),
        branch_hits: total.branch_hits,
        branch_bounds: est.branch_bounds(),
        batch_means: total.batch_means,
        seconds: start.elapsed().as_secs_f64(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::case::Line1D;
    use crate::estimator::line::{LineEstimator, Sampler1D};

    /// A run is the fold of its chunks in chunk order, bit for bit (what a merge of shards
    /// reproduces); would catch a loop that merges batches straight into the total.
    #[test]
    fn run_is_the_fold_of_its_chunks() {
        const SEED: u64 = 0x5eed_c401;
        let est = LineEstimator::new(
            Line1D::Square,
            Sampler1D::Uniform {
                lo: 0.0,
                width: 2.0,
            },
        );
        let samples = 2 * CHUNK + 12_345;
        let r = run(&est, PointSet::Independent, samples, SEED);
        let mut t = Tally::default();
        for c in 0..chunk_count(samples) {
            t.merge(&chunk_tally(&est, PointSet::Independent, samples, SEED, c));
        }
        assert_eq!(chunk_count(samples), 3);
        assert_eq!(r.moments, t.moments);
        assert_eq!(r.moments.count(), samples);
    }
}
