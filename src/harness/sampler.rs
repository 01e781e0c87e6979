//! [`Sampler`]: what the chi-square runner needs of a sampler under test.
//!
//! mclab's own warps present it through the catalog; a user's sampler presents it by
//! implementing these five methods (or by closures behind a small adapter). Samples are
//! embedded in `DVec3` and uniform inputs in `DVec2` as [`Chi2Chart`] states: a plane point
//! is `(x, y, 0)`, a point on the line or a category index `(x, 0, 0)`, a 1D input `u` is
//! `u.x` (its `u.y` is 0 and unused).

use crate::stats::chart::{ChartVisitor, Chi2Chart};
use crate::stats::chi2::{self, CellProbabilities, Layout};
use crate::stats::quadrature::Tolerance;
use glam::{DVec2, DVec3};

/// The probability of every cell of `layout` under the density `pdf` (in the measure of
/// `chart`), integrated in chart coordinates: `∫_cell pdf(x(s))·J(s) ds` by
/// [`chi2::cell_probabilities`], a non-finite value counting as `0`. Generic over `pdf`, so
/// that a concrete density is inlined into the quadrature's loops (the expected counts
/// evaluate it millions of times); the values are the same whichever way it is called.
pub fn charted_cell_probabilities<P: Fn(DVec3) -> f64 + Sync>(
    chart: &Chi2Chart,
    layout: &Layout,
    tol: Tolerance,
    pdf: P,
) -> CellProbabilities {
    /// The quadrature over the chart's map, monomorphic in it ([`Chi2Chart::with_map`]).
    struct Cells<'a, P> {
        layout: &'a Layout,
        tol: Tolerance,
        pdf: P,
    }
    impl<P: Fn(DVec3) -> f64 + Sync> ChartVisitor for Cells<'_, P> {
        type Output = CellProbabilities;
        fn visit<M: Fn(DVec2) -> (DVec3, f64) + Sync>(self, map: M) -> CellProbabilities {
            let pdf = self.pdf;
            let density = |s: DVec2| {
                let (x, jacobian) = map(s);
                let v = pdf(x) * jacobian;
                if v.is_finite() { v } else { 0.0 }
            };
            chi2::cell_probabilities(self.layout, &density, self.tol)
        }
    }
    chart.with_map(Cells { layout, tol, pdf })
}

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

    /// Whether sample `x` (as [`sample_batch`](Sampler::sample_batch) returned it) lies
    /// outside the sampler's support. The chart's binning rejects samples outside the
    /// chart's rectangle; a sampler whose support is smaller than that (a disk in its
    /// bounding square, unit directions among all vectors) says so here. `false` by default.
    fn outside_support(&self, x: DVec3) -> bool {
        let _ = x;
        false
    }

    /// The probability of every cell of `layout` under [`pdf`](Sampler::pdf), charted by
    /// `chart` ([`charted_cell_probabilities`]). mclab's own warps override it with their
    /// concrete density (the same values, computed without a dynamic call per point).
    fn cell_probabilities(
        &self,
        chart: &Chi2Chart,
        layout: &Layout,
        tol: Tolerance,
    ) -> CellProbabilities {
        charted_cell_probabilities(chart, layout, tol, |x| self.pdf(x))
    }
}
