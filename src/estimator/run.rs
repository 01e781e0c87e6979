//! The sample loop: fixed-size batches, each from its own stream, run in parallel and merged
//! in batch order, so the result depends on the seed alone.

use super::rare_branch::BranchBound;
use super::{Estimator, Tally};
use crate::points::{PointSet, SOBOL_MAX_BATCH, lanes::LANES};
use crate::stats::efficiency::{TIME_PIECES, TimePieces};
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
    /// Dimensions of the estimator's points ([`Estimator::dims`]).
    pub dims: usize,
    /// Wall-clock seconds of the loop (`std::time::Instant`).
    pub seconds: f64,
    /// The loop's time cut into up to [`TIME_PIECES`] contiguous runs of batches, each
    /// timed on its own ([`piece_bounds`]): the timing replicates of the efficiency
    /// interval. Only times depend on them; the moments are the same bits.
    pub pieces: TimePieces,
}

/// The batch indices `b₀ = 0 < b₁ < … < b_P = batches` that cut a run of `batches` batches
/// into `P = min(TIME_PIECES, batches)` timed pieces of nearly equal size, each boundary a
/// multiple of [`LANES`] when every piece can hold a whole group of lanes.
pub fn piece_bounds(batches: u64) -> Vec<u64> {
    let p = (TIME_PIECES as u64).min(batches);
    let lanes = LANES as u64;
    let aligned = batches >= p * lanes;
    (0..=p)
        .map(|i| {
            let b = i * batches / p.max(1);
            if i == p || !aligned {
                b
            } else {
                b / lanes * lanes
            }
        })
        .collect()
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
    let mut t = Tally::default();
    for p in &batch_range_tallies(est, points, samples, seed, first, last) {
        t.merge(p);
    }
    t
}

/// The tallies of batches `first..last` of a run, in batch order, computed in parallel in
/// groups of [`LANES`] batches starting at `first`.
fn batch_range_tallies<E: Estimator + ?Sized>(
    est: &E,
    points: PointSet,
    samples: u64,
    seed: u64,
    first: u64,
    last: u64,
) -> Vec<Tally> {
    thread_local! {
        /// A group's point buffers, kept per thread between groups and runs: a buffer of the
        /// right length is overwritten, never cleared or allocated again. A group takes them
        /// out while it runs and puts them back, so an estimator that runs rayon jobs itself
        /// (and this thread another group meanwhile) finds empty buffers, not a borrow.
        static BUFS: std::cell::Cell<[Vec<f64>; LANES]> =
            const { std::cell::Cell::new([const { Vec::new() }; LANES]) };
    }
    let groups: Vec<u64> = (first..last).step_by(LANES).collect();
    let parts: Vec<Vec<Tally>> = groups
        .into_par_iter()
        .map(|k0| {
            let mut bufs = BUFS.take();
            let ks: Vec<u64> = (k0..(k0 + LANES as u64).min(last)).collect();
            let n = |k: u64| (samples - k * ESTIMATOR_BATCH).min(ESTIMATOR_BATCH) as usize;
            points.fill_run_batches(
                seed,
                k0,
                ESTIMATOR_BATCH,
                samples,
                &ks.iter().map(|&k| n(k)).collect::<Vec<_>>(),
                est.dims(),
                &mut bufs,
            );
            let tallies = ks
                .iter()
                .zip(bufs.iter())
                .map(|(&k, buf)| batch_tally(est, buf, n(k)))
                .collect();
            BUFS.set(bufs);
            tallies
        })
        .collect();
    parts.into_iter().flatten().collect()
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
    let batches = samples.div_ceil(ESTIMATOR_BATCH);
    let bounds = piece_bounds(batches);
    let mut pieces = TimePieces::default();
    let mut total = Tally::default();
    for c in 0..chunk_count(samples) {
        // The chunk's tally as `chunk_tally` folds it, its batches computed piece by piece
        // so that each piece is timed.
        let (first, last) = (c * GROUP, ((c + 1) * GROUP).min(batches));
        let mut chunk = Tally::default();
        for (i, w) in bounds.windows(2).enumerate() {
            let (a, b) = (w[0].max(first), w[1].min(last));
            if a >= b {
                continue;
            }
            let t0 = Instant::now();
            for p in &batch_range_tallies(est, points, samples, seed, a, b) {
                chunk.merge(p);
            }
            let n = (b * ESTIMATOR_BATCH).min(samples) - a * ESTIMATOR_BATCH;
            pieces.add(i, t0.elapsed().as_secs_f64(), n);
        }
        total.merge(&chunk);
    }
    RunResult {
        moments: total.moments,
        branches: est.branches(),
        branch_hits: total.branch_hits,
        branch_bounds: est.branch_bounds(),
        batch_means: total.batch_means,
        dims: est.dims(),
        seconds: start.elapsed().as_secs_f64(),
        pieces,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::case::Line1D;
    use crate::estimator::line::{LineEstimator, Sampler1D};

    /// `x²` on `[0, 2]` by uniform samples: a cheap estimator for the loop's tests.
    fn square_on_0_2() -> LineEstimator {
        LineEstimator::new(
            Line1D::Square,
            Sampler1D::Uniform {
                lo: 0.0,
                width: 2.0,
            },
        )
    }

    /// A run is the fold of its chunks in chunk order, bit for bit (what a merge of shards
    /// reproduces); would catch a loop that merges batches straight into the total.
    #[test]
    fn run_is_the_fold_of_its_chunks() {
        const SEED: u64 = 0x5eed_c401;
        let est = square_on_0_2();
        let samples = 2 * CHUNK + 12_345;
        let r = run(&est, PointSet::Independent, samples, SEED);
        let mut t = Tally::default();
        for c in 0..chunk_count(samples) {
            t.merge(&chunk_tally(&est, PointSet::Independent, samples, SEED, c));
        }
        assert_eq!(chunk_count(samples), 3);
        assert_eq!(r.moments, t.moments);
        assert_eq!(r.moments.count(), samples);
        assert_eq!(r.batch_means, t.batch_means);
        // Its timed pieces hold every sample, within the loop's time.
        assert_eq!(r.pieces.len(), TIME_PIECES);
        assert_eq!(r.pieces.pieces().map(|(_, n)| n).sum::<u64>(), samples);
        assert!(r.pieces.pieces().map(|(s, _)| s).sum::<f64>() <= r.seconds);
    }

    /// Only full batches give a batch mean (the replicates of stratified and Sobol
    /// points): a run of two full batches and 100 samples more has the two of a run of two
    /// batches; one batch's is the mean of its values; a run shorter than one batch has none.
    #[test]
    fn only_full_batches_give_batch_means() {
        const SEED: u64 = 0x5eed_ba7c;
        let est = square_on_0_2();
        let samples = 2 * ESTIMATOR_BATCH + 100;
        let r = run(&est, PointSet::Independent, samples, SEED);
        assert_eq!(r.batch_means.count(), 2);
        let whole = run(&est, PointSet::Independent, 2 * ESTIMATOR_BATCH, SEED);
        assert_eq!(r.batch_means, whole.batch_means);
        let one = run(&est, PointSet::Independent, ESTIMATOR_BATCH, SEED);
        assert_eq!(one.batch_means.count(), 1);
        assert_eq!(one.batch_means.mean(), one.moments.mean());
        let short = run(&est, PointSet::Independent, ESTIMATOR_BATCH - 1, SEED);
        assert_eq!(short.batch_means.count(), 0);
    }

    /// Piece boundaries: increasing, ending at the batch count, multiples of the lane
    /// width when every piece can hold a group of lanes, one batch a piece below eight.
    #[test]
    fn piece_bounds_cut_the_batches() {
        assert_eq!(piece_bounds(0), vec![0]);
        assert_eq!(piece_bounds(3), vec![0, 1, 2, 3]);
        let b = piece_bounds(245);
        assert_eq!((b.len(), b[0], b[8]), (9, 0, 245));
        assert!(b.windows(2).all(|w| w[0] < w[1]));
        assert!(b[..8].iter().all(|x| x % LANES as u64 == 0), "{b:?}");
        let b = piece_bounds(20);
        assert_eq!(b, vec![0, 2, 5, 7, 10, 12, 15, 17, 20]);
    }
}
