//! [`Sampler`]: what the chi-square runner needs of a sampler under test.
//!
//! mclab's own warps present it through the catalog; a user's sampler presents it by
//! implementing these five methods (or by closures behind a small adapter). Samples are
//! embedded in `DVec3` and uniform inputs in `DVec2` as [`Chi2Chart`] states: a plane point
//! is `(x, y, 0)`, a point on the line or a category index `(x, 0, 0)`, a 1D input `u` is
//! `u.x` (its `u.y` is 0 and unused).

use crate::stats::chart::Chi2Chart;
use glam::{DVec2, DVec3};

/// A sampler under test: a map from uniform inputs to samples with a claimed density.
///
/// The runner draws the inputs (batch `k` from stream `(seed, k)`), so results depend on
/// the seed alone; the sampler only maps them. `pdf` must be the density of the samples
/// in the measure of [`chart`](Sampler::chart) (solid angle, area, length, or a pmf), `0`
/// outside the support; [`sample_batch`](Sampler::sample_batch) returns, for each sample,
/// the density it claims, which the runner checks is finite and `> 0`.
pub trait Sampler: Send + Sync {
    /// The name reports carry.
    fn name(&self) -> &str;

    /// How many coordinates of `u` the sampler reads: 1 (`u.x`) or 2.
    fn u_dims(&self) -> usize;

    /// Maps every `u[i]` to `points[i]` with its density `pdfs[i]` (the three slices have
    /// one length).
    fn sample_batch(&self, u: &[DVec2], points: &mut [DVec3], pdfs: &mut [f64]);

    /// The density at `x`, `0` outside the support.
    fn pdf(&self, x: DVec3) -> f64;

    /// The domain and its measure: how samples are charted into cells of known measure.
    fn chart(&self) -> Chi2Chart;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::harness::warp_test::{FAMILY_ALPHA, tests_per_warp, warp_test};
    use crate::stats::sidak::sidak_alpha;

    /// A sampler that is not a catalog warp: `x = √u` on `[0, 1]`, density `2x`.
    struct Ramp;

    impl Sampler for Ramp {
        fn name(&self) -> &str {
            "ramp"
        }
        fn u_dims(&self) -> usize {
            1
        }
        fn sample_batch(&self, u: &[DVec2], points: &mut [DVec3], pdfs: &mut [f64]) {
            for ((u, x), p) in u.iter().zip(points).zip(pdfs) {
                let s = u.x.sqrt();
                (*x, *p) = (DVec3::new(s, 0.0, 0.0), 2.0 * s);
            }
        }
        fn pdf(&self, x: DVec3) -> f64 {
            if (0.0..=1.0).contains(&x.x) {
                2.0 * x.x
            } else {
                0.0
            }
        }
        fn chart(&self) -> Chi2Chart {
            Chi2Chart::Interval { a: 0.0, b: 1.0 }
        }
    }

    #[test]
    fn a_sampler_of_ones_own_runs_through_the_same_runner() {
        let n = 100_000;
        let alpha = sidak_alpha(FAMILY_ALPHA, tests_per_warp(&Ramp, n));
        let r = warp_test(&Ramp, Default::default(), n, 7, alpha);
        assert_eq!(r.warp, "ramp");
        assert!(
            r.binnings.iter().all(|b| b.failure.is_none()),
            "{:?}",
            r.binnings
        );
        assert!(r.binnings.iter().all(|b| b.passed), "{:?}", r.binnings);
    }
}
