//! A render cut into timed passes: whole sample batches over all tiles (or, with fewer
//! batches than timing replicates need, each batch over interleaved groups of tiles), each
//! pass timed, the film after each whole batch range a checkpoint — a render at that spp.
//!
//! # Why the bits do not change
//!
//! Batch `b` of a pixel draws from its own stream ([`super::tiling::pixel_batch_rng`]) and
//! its moments are merged into the pixel in batch order whatever the pass it falls in, so
//! the film after all passes is the same bits as one pass over every batch (and as a
//! sharded render's merged units), and the film at a checkpoint after batches `0..k` is the
//! same bits as a render at `min(spp, 16·k)` spp.
//!
//! # Timing
//!
//! The passes' wall times are the render's timing replicates
//! ([`crate::stats::efficiency::TimePieces`]): seconds per spp is the ratio estimate
//! `Σsᵢ/Σnᵢ` times the pixel count, with its Student t interval from the variance of a
//! ratio estimate (Cochran 1977, ch. 6), as for an estimator's sample loop.

use crate::stats::efficiency::{MIN_TIME_REPLICATES, TIME_PIECES, TimePieces};
use crate::stats::variance_ci::Interval;
use std::ops::Range;

/// One timed pass: the batches `batches` of the tiles `t` with `t % groups == group`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Pass {
    /// The sample batches it renders.
    pub batches: Range<u64>,
    /// Its group of tiles: those whose index is `group` modulo `groups`.
    pub group: usize,
    /// The number of tile groups its batches are cut into (`1`: every tile).
    pub groups: usize,
}

impl Pass {
    /// Whether tile `t` is in this pass.
    pub fn has_tile(&self, t: usize) -> bool {
        t % self.groups == self.group
    }

    /// Whether the film after this pass is a checkpoint (every tile has its batches
    /// `0..batches.end`).
    pub fn ends_checkpoint(&self) -> bool {
        self.group + 1 == self.groups
    }
}

/// The passes of a render of `batches` sample batches over `tiles` tiles, in order.
///
/// # Rule
///
/// With at least [`MIN_TIME_REPLICATES`] batches: `P = min(batches, TIME_PIECES)` passes
/// of whole batches over all tiles, pass `p` the batches `⌊p·B/P⌋..⌊(p+1)·B/P⌋`. With
/// fewer (`B ≤ 4`, spp ≤ 64), each batch is cut into `g = min(⌊TIME_PIECES/B⌋, tiles)`
/// passes over the tiles `t ≡ j (mod g)` (interleaved, so each group spans the image):
/// `B·g` passes (8, 8, 6, 8 for `B = 1…4` on images of 8 tiles or more), checkpoints at
/// each batch's end. Empty for `batches = 0` or `tiles = 0`.
pub fn passes(batches: u64, tiles: usize) -> Vec<Pass> {
    if batches == 0 || tiles == 0 {
        return Vec::new();
    }
    if batches >= MIN_TIME_REPLICATES as u64 {
        let p = batches.min(TIME_PIECES as u64);
        return (0..p)
            .map(|i| Pass {
                batches: i * batches / p..(i + 1) * batches / p,
                group: 0,
                groups: 1,
            })
            .collect();
    }
    let g = (TIME_PIECES / batches as usize).clamp(1, tiles);
    (0..batches)
        .flat_map(|b| {
            (0..g).map(move |j| Pass {
                batches: b..b + 1,
                group: j,
                groups: g,
            })
        })
        .collect()
}

/// A render's timing: each pass's seconds and samples, and the checkpoints.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RenderTiming {
    /// The passes as timing replicates (seconds, samples = pixel samples).
    pub pieces: TimePieces,
    /// Each checkpoint's `(spp, seconds)`: the spp every pixel has after it and the
    /// seconds of the passes up to it, in order; the last is the whole render.
    pub checkpoints: Vec<(u64, f64)>,
    /// The image's pixel count.
    pub pixels: u64,
}

impl RenderTiming {
    /// Seconds per spp over the whole image, `pixels·Σsᵢ/Σnᵢ` (`None` without samples).
    pub fn seconds_per_spp(&self) -> Option<f64> {
        let (s, n) = self
            .pieces
            .pieces()
            .fold((0.0, 0u64), |(s, n), (si, ni)| (s + si, n + ni));
        let t = self.pixels as f64 * s / n as f64;
        (n > 0 && t.is_finite()).then_some(t)
    }

    /// The interval at `level` of seconds per spp: the passes' ratio-estimate interval
    /// ([`TimePieces::seconds_per_sample_ci`]) times the pixel count; `None` with fewer than
    /// [`MIN_TIME_REPLICATES`] passes.
    pub fn seconds_per_spp_ci(&self, level: f64) -> Option<Interval> {
        let ci = self.pieces.seconds_per_sample_ci(level)?;
        let k = self.pixels as f64;
        Some(Interval {
            lo: ci.lo * k,
            hi: ci.hi * k,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every (batch, tile) unit is in exactly one pass, batches in order per tile, and a
    /// checkpoint closes each pass range; the counts of the rule's table.
    #[test]
    fn passes_cover_every_unit_once_in_batch_order() {
        for batches in 0..=20u64 {
            for tiles in [0usize, 1, 3, 4, 16, 64] {
                let ps = passes(batches, tiles);
                let mut seen = vec![Vec::new(); tiles];
                for p in &ps {
                    for (t, s) in seen.iter_mut().enumerate() {
                        if p.has_tile(t) {
                            s.extend(p.batches.clone());
                        }
                    }
                }
                for s in &seen {
                    assert_eq!(*s, (0..batches).collect::<Vec<_>>(), "{batches} {tiles}");
                }
                let ends: Vec<u64> = ps
                    .iter()
                    .filter(|p| p.ends_checkpoint())
                    .map(|p| p.batches.end)
                    .collect();
                let mut want: Vec<u64> = ps.iter().map(|p| p.batches.end).collect();
                want.dedup();
                assert_eq!(ends, want);
                if tiles >= 8 && batches > 0 {
                    assert!((MIN_TIME_REPLICATES..=TIME_PIECES).contains(&ps.len()));
                }
            }
        }
        let count = |b| passes(b, 64).len();
        assert_eq!(
            [1, 2, 3, 4, 5, 7, 8, 100].map(count),
            [8, 8, 6, 8, 5, 7, 8, 8]
        );
        assert_eq!(passes(1, 3).len(), 3);
    }

    /// Seconds per spp is the pieces' ratio estimate times the pixels; no interval with
    /// fewer than five pieces.
    #[test]
    fn seconds_per_spp_from_the_pieces() {
        let mut t = RenderTiming {
            pixels: 100,
            ..RenderTiming::default()
        };
        for (i, s) in [1.0, 3.0, 5.0, 7.0].into_iter().enumerate() {
            t.pieces.add(i, s, 1000);
        }
        assert_eq!(t.seconds_per_spp_ci(0.95), None);
        t.pieces.add(4, 9.0, 1000);
        assert_eq!(t.seconds_per_spp(), Some(0.5));
        let per_sample = t.pieces.seconds_per_sample_ci(0.95).unwrap();
        let ci = t.seconds_per_spp_ci(0.95).unwrap();
        assert_eq!(
            (ci.lo, ci.hi),
            (per_sample.lo * 100.0, per_sample.hi * 100.0)
        );
        assert!(ci.lo < 0.5 && 0.5 < ci.hi);
        assert_eq!(RenderTiming::default().seconds_per_spp(), None);
    }
}
