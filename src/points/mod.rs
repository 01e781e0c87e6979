//! Point sets: where the uniform numbers come from.
//!
//! A run has a `seed`; its samples are cut into batches, and batch `k` gets its own
//! stream ([`stream::batch_rng`]). A [`PointSet`] fills a batch's points, `dims` numbers in
//! `[0, 1)` per sample, from the batch's stream alone, so the result of a batch depends on
//! `(seed, k)` and nothing else.

pub mod lanes;
pub mod spanning;
pub mod stream;

use rand::Rng;
use rand_xoshiro::Xoshiro256PlusPlus;
use stream::uniform;

/// The largest batch a Sobol point set can fill: `sobol_burley` scrambles sequences of at
/// most 2¹⁶ points.
pub const SOBOL_MAX_BATCH: usize = 1 << 16;

/// Which points a sample loop uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum PointSet {
    /// Independent uniform numbers from the batch's Xoshiro256++ stream.
    Independent,
    /// Jittered (stratified) sampling: each consecutive pair of dimensions is a jittered
    /// `nx × ny` grid over the batch (`nx·ny = n`, `nx` the largest divisor of `n` not above
    /// `√n`), pairs decorrelated by independent random shuffles of the strata (pbrt-v4's
    /// "padded" stratification, §8.5); an odd last dimension is jittered in 1D.
    Stratified,
    /// Owen-scrambled Sobol points (Burley 2020, "Practical hash-based Owen scrambling",
    /// JCGT 9(4)), via `sobol_burley`; each batch is an independently scrambled net of at most
    /// [`SOBOL_MAX_BATCH`] points, its scrambling seed drawn from the batch's stream.
    /// Points are `f32` values (24 bits) widened to `f64`.
    Sobol,
    /// One jittered grid over the whole run of `N` points (`N` cells in 1D, an
    /// `n_x × n_y = N` grid in 2D), whichever batch a point falls in ([`spanning`]).
    StratifiedRun,
    /// One Owen-scrambled Sobol net over the whole run: point `i` of the run is point `i`
    /// of one scrambled sequence of up to 2³² points, a `(0, m, 2)`-net when `N = 2^m`
    /// ([`spanning`]).
    SobolRun,
}

impl PointSet {
    /// Every point set, in the order `mclab list` prints them.
    pub const ALL: [PointSet; 5] = [
        PointSet::Independent,
        PointSet::Stratified,
        PointSet::Sobol,
        PointSet::StratifiedRun,
        PointSet::SobolRun,
    ];

    /// Whether one point set spans the whole run (rather than each batch being its own).
    pub fn spans_run(self) -> bool {
        matches!(self, PointSet::StratifiedRun | PointSet::SobolRun)
    }

    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            PointSet::Independent => "independent",
            PointSet::Stratified => "stratified",
            PointSet::Sobol => "sobol",
            PointSet::StratifiedRun => "stratified-run",
            PointSet::SobolRun => "sobol-run",
        }
    }

    /// The point set with command-line name `name`.
    pub fn from_name(name: &str) -> Option<PointSet> {
        PointSet::ALL.into_iter().find(|p| p.name() == name)
    }

    /// Fills `out` with `n` points of `dims` numbers each (`out[i·dims + j]` is dimension `j`
    /// of point `i`), drawing any randomness from `rng` (the batch's stream). A spanning set
    /// fills one set of `n` points, its scrambling seeded from `rng`; a batch of a longer
    /// run is filled by [`PointSet::fill_batches`].
    pub fn fill(self, rng: &mut Xoshiro256PlusPlus, n: usize, dims: usize, out: &mut Vec<f64>) {
        out.clear();
        out.resize(n * dims, 0.0);
        if n == 0 || dims == 0 {
            return;
        }
        match self {
            PointSet::Independent => out.iter_mut().for_each(|x| *x = uniform(rng)),
            PointSet::Stratified => fill_stratified(rng, n, dims, out),
            PointSet::StratifiedRun | PointSet::SobolRun => {
                let span = spanning::Span {
                    seed: rng.next_u64(),
                    offset: 0,
                    total: n as u64,
                };
                spanning::fill(self, span, rng, n, dims, out);
            }
            PointSet::Sobol => {
                assert!(
                    n <= SOBOL_MAX_BATCH,
                    "a Sobol batch holds at most 2^16 points"
                );
                assert!(
                    dims <= sobol_burley::NUM_DIMENSIONS as usize,
                    "too many Sobol dimensions"
                );
                let scramble = rng.next_u64() as u32;
                for i in 0..n {
                    for j in 0..dims {
                        out[i * dims + j] =
                            sobol_burley::sample(i as u32, j as u32, scramble) as f64;
                    }
                }
            }
        }
    }
}

impl PointSet {
    /// Fills `bufs[j]` with the points of batch `first + j` of a run of `total` points seeded
    /// `seed`, cut into batches of `batch_len` (`ns[j]` points of `dims` numbers, for
    /// `j < ns.len() ≤ LANES`). A per-batch set is [`PointSet::fill_batches`]; a spanning set
    /// fills points `(first + j)·batch_len ..` of its one set ([`spanning::fill`]), the
    /// jitter from each batch's own stream.
    #[allow(clippy::too_many_arguments)]
    pub fn fill_run_batches(
        self,
        seed: u64,
        first: u64,
        batch_len: u64,
        total: u64,
        ns: &[usize],
        dims: usize,
        bufs: &mut [Vec<f64>; lanes::LANES],
    ) {
        if !self.spans_run() {
            return self.fill_batches(seed, first, ns, dims, bufs);
        }
        assert!(ns.len() <= lanes::LANES, "at most LANES batches at once");
        for (j, &n) in ns.iter().enumerate() {
            let k = first + j as u64;
            let span = spanning::Span {
                seed,
                offset: k * batch_len,
                total,
            };
            spanning::fill(
                self,
                span,
                &mut stream::batch_rng(seed, k),
                n,
                dims,
                &mut bufs[j],
            );
        }
    }

    /// Fills `bufs[j]` with the points of batch `first + j` of a run seeded `seed`, `ns[j]`
    /// points of `dims` numbers, for `j < ns.len() ≤ LANES`: the same bits as
    /// [`PointSet::fill`] from each batch's own stream ([`stream::batch_rng`]). Independent
    /// points come from the batches' streams stepped together ([`lanes::StreamLanes`]);
    /// the other point sets fill batch by batch (a spanning set as one set per batch: runs
    /// fill it by [`PointSet::fill_run_batches`]).
    pub fn fill_batches(
        self,
        seed: u64,
        first: u64,
        ns: &[usize],
        dims: usize,
        bufs: &mut [Vec<f64>; lanes::LANES],
    ) {
        assert!(ns.len() <= lanes::LANES, "at most LANES batches at once");
        match self {
            PointSet::Independent => {
                // Every number is overwritten, so a buffer of the right length is not cleared.
                for (j, b) in bufs.iter_mut().enumerate() {
                    b.resize(ns.get(j).map_or(0, |&n| n * dims), 0.0);
                }
                let mut l = lanes::StreamLanes::batches(seed, first);
                let mut outs = bufs.each_mut().map(|b| b.as_mut_slice());
                l.fill_each(&mut outs);
            }
            _ => {
                for (j, &n) in ns.iter().enumerate() {
                    let mut rng = stream::batch_rng(seed, first + j as u64);
                    self.fill(&mut rng, n, dims, &mut bufs[j]);
                }
            }
        }
    }
}

fn fill_stratified(rng: &mut Xoshiro256PlusPlus, n: usize, dims: usize, out: &mut [f64]) {
    let (nx, ny) = spanning::grid(n as u64);
    let (nx, ny) = (nx as usize, ny as usize);
    let mut order: Vec<usize> = (0..n).collect();
    let mut j = 0;
    while j < dims {
        shuffle(rng, &mut order);
        if j + 1 < dims {
            for (i, &cell) in order.iter().enumerate() {
                let (cx, cy) = (cell % nx, cell / nx);
                out[i * dims + j] = jitter(cx, nx, uniform(rng));
                out[i * dims + j + 1] = jitter(cy, ny, uniform(rng));
            }
            j += 2;
        } else {
            for (i, &cell) in order.iter().enumerate() {
                out[i * dims + j] = jitter(cell, n, uniform(rng));
            }
            j += 1;
        }
    }
}

/// The point `(cell + u)/count`, kept below one.
#[inline]
fn jitter(cell: usize, count: usize, u: f64) -> f64 {
    ((cell as f64 + u) / count as f64).min(crate::math::ONE_MINUS_EPSILON)
}

/// Fisher–Yates shuffle from the batch stream.
fn shuffle(rng: &mut Xoshiro256PlusPlus, v: &mut [usize]) {
    for i in (1..v.len()).rev() {
        let j = stream::below(rng, (i + 1) as u64) as usize;
        v.swap(i, j);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `fill_batches` gives every batch the points `fill` gives it from its own stream, for
    /// each point set, a full group and a short one with a short last batch.
    #[test]
    fn fill_batches_is_fill_per_batch() {
        const SEED: u64 = 0x5eed_f111;
        for p in PointSet::ALL {
            for ns in [vec![64usize; lanes::LANES], vec![64, 64, 17]] {
                let mut bufs: [Vec<f64>; lanes::LANES] = std::array::from_fn(|_| Vec::new());
                p.fill_batches(SEED, 5, &ns, 3, &mut bufs);
                for (j, &n) in ns.iter().enumerate() {
                    let mut one = Vec::new();
                    p.fill(&mut stream::batch_rng(SEED, 5 + j as u64), n, 3, &mut one);
                    assert_eq!(bufs[j], one, "{p:?} batch {j}");
                }
            }
        }
    }

    #[test]
    fn names_round_trip() {
        for p in PointSet::ALL {
            assert_eq!(PointSet::from_name(p.name()), Some(p));
        }
        assert_eq!(PointSet::from_name("halton"), None);
    }

    #[test]
    fn stratified_puts_one_point_in_each_stratum() {
        let mut rng = stream::batch_rng(7, 0);
        let mut out = Vec::new();
        PointSet::Stratified.fill(&mut rng, 64, 3, &mut out);
        let mut seen = [false; 64];
        for i in 0..64 {
            let (x, y) = (out[i * 3], out[i * 3 + 1]);
            let cell = (x * 8.0) as usize + 8 * (y * 8.0) as usize;
            assert!(!seen[cell]);
            seen[cell] = true;
        }
        let mut seen1 = [false; 64];
        for i in 0..64 {
            let c = (out[i * 3 + 2] * 64.0) as usize;
            assert!(!seen1[c]);
            seen1[c] = true;
        }
    }

    #[test]
    fn sobol_points_are_in_range_and_stratified() {
        let mut rng = stream::batch_rng(7, 0);
        let mut out = Vec::new();
        PointSet::Sobol.fill(&mut rng, 256, 2, &mut out);
        assert!(out.iter().all(|&x| (0.0..1.0).contains(&x)));
        let mut seen = [false; 256];
        for i in 0..256 {
            let c = (out[2 * i] * 16.0) as usize + 16 * (out[2 * i + 1] * 16.0) as usize;
            assert!(!seen[c], "a (0,2)-net has one point in each 16×16 cell");
            seen[c] = true;
        }
    }
}
