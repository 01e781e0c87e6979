//! The chi-square verdict on a [`Sampler`]: sample it, chart the samples, integrate its pdf
//! over every cell independently of the sampler, and test each binning of its family.

use super::sampler::Sampler;
use crate::points::stream::{batch_rng, stream_seed, uniform};
use crate::stats::chart::{Binning, Chi2Chart, aggregate};
use crate::stats::chi2::{self, Chi2Failure, Chi2Options, Layout};
use crate::stats::quadrature::Tolerance;
use crate::stats::trend::trend_test;
use glam::{DVec2, DVec3};
use rayon::prelude::*;
use serde::{Serialize, Serializer};
use std::collections::BTreeMap;
use std::fmt;

/// Uniform inputs per batch of the chi-square runner (and of `mclab sample`, which draws the
/// same inputs): batch `k` draws from stream `(seed, k)`.
pub const SAMPLER_BATCH: u64 = 1 << 16;

/// The family-wise α of `warp-test` (before Šidák's correction over the tests run).
pub const FAMILY_ALPHA: f64 = 0.01;

/// One binning's outcome.
#[derive(Debug, Clone, Serialize)]
pub struct BinningResult {
    /// Which test: a chi-square binning (`grid`, `marginal-x`, `marginal-y`, `fine`,
    /// `coarse`, `categories`) or a trend test of the fine binning (`trend-x`, `trend-y`,
    /// `trend`; [`crate::stats::trend`]).
    pub binning: Binning,
    /// Cells before pooling.
    pub cells: usize,
    /// Pearson's statistic.
    pub statistic: f64,
    /// Degrees of freedom after pooling.
    pub dof: u64,
    /// Upper-tail p-value.
    pub p_value: f64,
    /// Whether `p_value ≥ alpha`.
    pub passed: bool,
    /// Why the test failed outright, if it did (serialised as its one-line message).
    #[serde(serialize_with = "as_message")]
    pub failure: Option<Chi2Failure>,
}

/// The verdict on one sampler: the contract's keys first, then the binnings behind it.
#[derive(Debug, Clone, Serialize)]
pub struct WarpTestReport {
    /// The sampler's name ([`Sampler::name`]; for a catalog warp, its command-line name).
    pub warp: String,
    /// Parameters as given.
    pub params: BTreeMap<String, String>,
    /// Sample count.
    pub samples: u64,
    /// The run's seed, as given.
    pub seed: u64,
    /// The seed of the uniform stream this sampler drew from: `seed` itself for a single
    /// sampler, [`suite_seed`]`(seed, warp)` for each warp of a suite (`warp-test --all`,
    /// the report's sampler health). `mclab warp-test WARP --seed STREAM_SEED` reproduces
    /// the suite's result for that warp (its p-values; its α is that of its own family).
    pub stream_seed: u64,
    /// Statistic of the deciding binning (the smallest p-value).
    pub statistic: f64,
    /// Its degrees of freedom.
    pub dof: u64,
    /// Its p-value.
    pub p_value: f64,
    /// The α each binning is tested at (Šidák-corrected).
    pub alpha: f64,
    /// Whether every binning passed.
    pub passed: bool,
    /// Every binning.
    pub binnings: Vec<BinningResult>,
    /// A failure outside the binnings: the first sample outside the sampler's support
    /// ([`Sampler::outside_support`]) or with a non-finite or non-positive returned pdf
    /// (serialised as its one-line message).
    #[serde(serialize_with = "as_message")]
    pub failure: Option<PdfFailure>,
    /// Observed and expected counts of the first binning (for plots).
    #[serde(skip)]
    pub histogram: Option<Histogram>,
    /// The warped point cloud and grid (for plots).
    #[serde(skip)]
    pub views: Option<super::views::WarpViews>,
}

/// The seed of warp `name`'s uniform stream in a suite run seeded `seed`:
/// `stream_seed(seed, h)` with `h` the 64-bit FNV-1a hash of the name's UTF-8 bytes
/// (Fowler, Noll, Vo; offset basis `0xcbf29ce484222325`, prime `0x100000001b3`). Each warp
/// of a suite so draws its own stream, whatever its place in the catalog: warps that
/// consume uniforms alike get independent statistics (on one shared stream they would be
/// identical), and Šidák's correction over the suite, which assumes independent tests,
/// applies.
pub fn suite_seed(seed: u64, name: &str) -> u64 {
    let h = name.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    });
    stream_seed(seed, h)
}

/// A sample whose returned density is not finite and `> 0`, or that lies outside the
/// sampler's support.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PdfFailure {
    /// Index of the sample in the run.
    pub sample: u64,
    /// Its uniform input.
    pub u: DVec2,
    /// The density returned with it.
    pub pdf: f64,
    /// The sample, when the failure is that it lies outside the support.
    pub outside: Option<DVec3>,
}

impl fmt::Display for PdfFailure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.outside {
            Some(x) => write!(
                f,
                "sample {} at u = ({}, {}) is ({}, {}, {}), outside the support",
                self.sample, self.u.x, self.u.y, x.x, x.y, x.z
            ),
            None => write!(
                f,
                "sample {} at u = ({}, {}) returned pdf {}",
                self.sample, self.u.x, self.u.y, self.pdf
            ),
        }
    }
}

/// Serialises a failure as its message (`null` when there is none).
fn as_message<T: fmt::Display, S: Serializer>(v: &Option<T>, s: S) -> Result<S::Ok, S::Error> {
    match v {
        Some(f) => s.collect_str(f),
        None => s.serialize_none(),
    }
}

/// Observed and expected counts on a layout.
#[derive(Debug, Clone)]
pub struct Histogram {
    /// The binning the counts are of.
    pub binning: Binning,
    /// The names of the chart's coordinates ([`Chi2Chart::axis_names`]).
    pub axes: [&'static str; 2],
    /// The layout.
    pub layout: Layout,
    /// Observed counts per cell.
    pub observed: Vec<f64>,
    /// Expected counts per cell.
    pub expected: Vec<f64>,
}

/// How many tests [`warp_test`] runs on `sampler` at `samples` samples (for Šidák): one
/// chi-square test per layout of [`Chi2Chart::layouts`], and one trend test per axis of the
/// fine layout along which it has more than two cells ([`trend_axes`]).
pub fn tests_per_warp<S: Sampler + ?Sized>(sampler: &S, samples: u64) -> usize {
    let layouts = sampler.chart().layouts(samples);
    layouts.len() + trend_axes(&layouts[0].1).len()
}

/// The trend tests of a fine layout: `(name, scores)` with each cell's score its centre
/// along one axis (`trend-x`, `trend-y`; `trend` for 1D and categories, scored by index),
/// for axes of more than two cells (with two, the trend is the χ² itself).
pub fn trend_axes(fine: &Layout) -> Vec<(Binning, Vec<f64>)> {
    let centres = |e: &[f64]| -> Vec<f64> { e.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect() };
    match fine {
        Layout::OneD { edges } if edges.len() > 3 => vec![(Binning::Trend, centres(edges))],
        Layout::Discrete { n } if *n > 2 => {
            vec![(Binning::Trend, (0..*n).map(|i| i as f64).collect())]
        }
        Layout::TwoD { x_edges, y_edges } => {
            let (nx, ny) = (x_edges.len() - 1, y_edges.len() - 1);
            let (cx, cy) = (centres(x_edges), centres(y_edges));
            let mut out = Vec::new();
            if nx > 2 {
                out.push((Binning::TrendX, (0..nx * ny).map(|k| cx[k % nx]).collect()));
            }
            if ny > 2 {
                out.push((Binning::TrendY, (0..nx * ny).map(|k| cy[k / nx]).collect()));
            }
            out
        }
        _ => vec![],
    }
}

/// Draws `samples` samples of `sampler` from `seed` and returns them in chart coordinates,
/// with the first returned pdf that is not finite and `> 0`, if any.
pub fn chart_samples<S: Sampler + ?Sized>(
    sampler: &S,
    chart: &Chi2Chart,
    samples: u64,
    seed: u64,
) -> (Vec<DVec2>, Option<PdfFailure>) {
    let batches = samples.div_ceil(SAMPLER_BATCH);
    let parts: Vec<(Vec<DVec2>, Option<PdfFailure>)> = (0..batches)
        .into_par_iter()
        .map_init(Batch::default, |buffers, k| {
            let problem = buffers.draw(sampler, samples, seed, k);
            let points = buffers.x.iter().map(|&x| chart.to_chart(x)).collect();
            (points, problem)
        })
        .collect();
    let problem = parts.iter().find_map(|(_, p)| *p);
    (parts.into_iter().flat_map(|(v, _)| v).collect(), problem)
}

/// Counts per cell (or the first sample outside the chart or not finite), with the first
/// sample whose returned pdf is not finite and `> 0` or that lies outside the support.
pub type Binned = (Result<Vec<u64>, Chi2Failure>, Option<PdfFailure>);

/// The count of `samples` samples of `sampler`, drawn from `seed`, in each cell of `layout`
/// (a layout of `chart`), or the first sample outside the chart or not finite
/// ([`chi2::bin_samples`] of [`chart_samples`]' points, the same counts and the same
/// failure); with the first returned pdf that is not finite and `> 0`, if any. Each batch is
/// binned as it is drawn, into buffers each worker reuses, so the run's points are never
/// held at once.
pub fn binned_samples<S: Sampler + ?Sized>(
    sampler: &S,
    chart: &Chi2Chart,
    layout: &Layout,
    samples: u64,
    seed: u64,
) -> Binned {
    let batches = samples.div_ceil(SAMPLER_BATCH);
    let locator = chi2::CellLocator::new(layout);
    let parts: Vec<Binned> = (0..batches)
        .into_par_iter()
        .map_init(Batch::default, |buffers, k| {
            let problem = buffers.draw(sampler, samples, seed, k);
            let first = (k * SAMPLER_BATCH) as usize;
            let mut counts = vec![0u64; locator.cells()];
            let binned = buffers
                .x
                .iter()
                .enumerate()
                .try_for_each(|(i, &x)| locator.add(first + i, chart.to_chart(x), &mut counts))
                .map(|()| counts);
            (binned, problem)
        })
        .collect();
    let problem = parts.iter().find_map(|(_, p)| *p);
    let mut counts = vec![0u64; locator.cells()];
    for (part, _) in parts {
        match part {
            Ok(c) => counts.iter_mut().zip(c).for_each(|(a, b)| *a += b),
            Err(f) => return (Err(f), problem),
        }
    }
    (Ok(counts), problem)
}

/// One batch's uniform inputs, samples and returned densities, reused from batch to batch.
#[derive(Default)]
struct Batch {
    u: Vec<DVec2>,
    x: Vec<DVec3>,
    pdf: Vec<f64>,
}

impl Batch {
    /// Draws batch `k` of a run of `samples` from `seed` (stream `(seed, k)`) and maps it
    /// through `sampler`; returns its first sample with a returned pdf that is not finite and
    /// `> 0`, or outside the sampler's support.
    fn draw<S: Sampler + ?Sized>(
        &mut self,
        sampler: &S,
        samples: u64,
        seed: u64,
        k: u64,
    ) -> Option<PdfFailure> {
        let dims = sampler.u_dims();
        let mut rng = batch_rng(seed, k);
        let n = SAMPLER_BATCH.min(samples - k * SAMPLER_BATCH) as usize;
        self.u.clear();
        self.u.extend((0..n).map(|_| {
            let u0 = uniform(&mut rng);
            if dims == 2 {
                DVec2::new(u0, uniform(&mut rng))
            } else {
                DVec2::new(u0, 0.0)
            }
        }));
        self.x.clear();
        self.x.resize(n, DVec3::ZERO);
        self.pdf.clear();
        self.pdf.resize(n, 0.0);
        sampler.sample_batch(&self.u, &mut self.x, &mut self.pdf);
        let (u, x, pdf) = (&self.u, &self.x, &self.pdf);
        (0..n)
            .find(|&i| {
                !(pdf[i].is_finite() && pdf[i] > 0.0)
                    || (x[i].is_finite() && sampler.outside_support(x[i]))
            })
            .map(|i| PdfFailure {
                sample: k * SAMPLER_BATCH + i as u64,
                u: u[i],
                pdf: pdf[i],
                outside: (pdf[i].is_finite() && pdf[i] > 0.0).then_some(x[i]),
            })
    }
}

/// Per-cell quadrature tolerance of the expected counts.
pub const CELL_TOLERANCE: Tolerance = Tolerance {
    abs: 1e-12,
    rel: 1e-9,
    max_evals: 20_000,
};

/// The probability of every cell of `layout` under `sampler`'s pdf, integrated
/// independently of the sampler, with a bound on the error of their sum.
pub fn expected_probabilities<S: Sampler + ?Sized>(
    sampler: &S,
    chart: &Chi2Chart,
    layout: &Layout,
) -> (Vec<f64>, f64) {
    if let Chi2Chart::Discrete { pmf } = chart {
        return (pmf.clone(), chi2::MIN_SUM_TOLERANCE);
    }
    let cp = sampler.cell_probabilities(chart, layout, CELL_TOLERANCE);
    let tol = cp.sum_tolerance();
    (cp.p, tol)
}

/// Runs the chi-square family on `sampler`: every binning at level `alpha` each, with the
/// histogram of the first binning and the sampler's views ([`super::views::warp_views`],
/// one more call of [`Sampler::sample_batch`]) for plots.
pub fn warp_test<S: Sampler + ?Sized>(
    sampler: &S,
    params: BTreeMap<String, String>,
    samples: u64,
    seed: u64,
    alpha: f64,
) -> WarpTestReport {
    let chart = sampler.chart();
    let options = Chi2Options {
        alpha,
        min_expected: 5.0,
    };
    let mut binnings = Vec::new();
    let mut histogram = None;
    let layouts = chart.layouts(samples);
    let fine = &layouts[0].1;
    // Bin once on the fine layout, batch by batch as the samples are drawn; every other
    // layout's counts are sums of its cells' (their edges are a subset), as their
    // probabilities are.
    let (binned, pdf_problem) = binned_samples(sampler, &chart, fine, samples, seed);
    let (p_fine, sum_tol) = expected_probabilities(sampler, &chart, fine);
    for (name, layout) in &layouts {
        let is_fine = std::ptr::eq(layout, fine);
        let r = match &binned {
            Err(f) => {
                binnings.push(BinningResult {
                    binning: *name,
                    cells: layout.cells(),
                    statistic: 0.0,
                    dof: 0,
                    p_value: 0.0,
                    passed: false,
                    failure: Some(f.clone()),
                });
                continue;
            }
            Ok(counts) if is_fine => chi2::chi2_test_counts(counts, &p_fine, &options, sum_tol),
            Ok(counts) => {
                let c: Vec<f64> = counts.iter().map(|&c| c as f64).collect();
                let counts: Vec<u64> = aggregate(fine, &c, layout)
                    .iter()
                    .map(|&c| c as u64)
                    .collect();
                let p = aggregate(fine, &p_fine, layout);
                chi2::chi2_test_counts(&counts, &p, &options, sum_tol)
            }
        };
        if histogram.is_none() {
            histogram = Some(Histogram {
                binning: *name,
                axes: chart.axis_names(),
                layout: layout.clone(),
                observed: r.observed.clone(),
                expected: r.expected.clone(),
            });
        }
        binnings.push(BinningResult {
            binning: *name,
            cells: layout.cells(),
            statistic: r.statistic,
            dof: r.dof,
            p_value: r.p_value,
            passed: r.passed,
            failure: r.failure,
        });
    }
    for (name, scores) in trend_axes(fine) {
        let result = match &binned {
            Ok(counts) => trend_test(counts, &p_fine, &scores),
            Err(_) => None,
        };
        let (statistic, p_value, failure) = match (&binned, result) {
            (Err(f), _) => (0.0, 0.0, Some(f.clone())),
            (Ok(_), Some(t)) => (t.statistic, t.p_value, None),
            // Nothing varies along this axis where the pdf lives: nothing to test.
            (Ok(_), None) => (0.0, 1.0, None),
        };
        binnings.push(BinningResult {
            binning: name,
            cells: scores.len(),
            statistic,
            dof: 1,
            p_value,
            passed: failure.is_none() && p_value >= alpha,
            failure,
        });
    }
    // The deciding binning: the smallest p-value (NaN ranks first).
    let decider = binnings.iter().min_by(|a, b| {
        a.p_value
            .partial_cmp(&b.p_value)
            .unwrap_or(std::cmp::Ordering::Less)
    });
    let passed = pdf_problem.is_none() && binnings.iter().all(|b| b.passed);
    let (statistic, dof, p_value) =
        decider.map_or((f64::NAN, 0, 0.0), |d| (d.statistic, d.dof, d.p_value));
    WarpTestReport {
        warp: sampler.name().to_string(),
        params,
        samples,
        seed,
        stream_seed: seed,
        statistic,
        dof,
        p_value,
        alpha,
        passed,
        binnings,
        failure: pdf_problem,
        histogram,
        views: Some(super::views::warp_views(sampler, seed)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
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

    /// Ramp, with sample `bad` moved to `x` (outside the chart, or not finite).
    struct Spoilt(u64, f64);

    impl Sampler for Spoilt {
        fn name(&self) -> &str {
            "spoilt"
        }
        fn u_dims(&self) -> usize {
            1
        }
        fn sample_batch(&self, u: &[DVec2], points: &mut [DVec3], pdfs: &mut [f64]) {
            Ramp.sample_batch(u, points, pdfs);
            // The inputs identify the sample: the same u as the run's sample `self.0`.
            let mut rng = batch_rng(7, self.0 / SAMPLER_BATCH);
            let target = (0..=self.0 % SAMPLER_BATCH)
                .map(|_| uniform(&mut rng))
                .last();
            for (u, x) in u.iter().zip(points) {
                if Some(u.x) == target {
                    x.x = self.1;
                }
            }
        }
        fn pdf(&self, x: DVec3) -> f64 {
            Ramp.pdf(x)
        }
        fn chart(&self) -> Chi2Chart {
            Ramp.chart()
        }
    }

    /// Binning each batch as it is drawn gives the counts, and the first bad sample, of
    /// binning all the points at once: on a run of three batches and a part, clean and with a
    /// bad sample in the second batch (outside the chart; not finite).
    #[test]
    fn batches_binned_as_drawn_are_the_points_binned_at_once() {
        let n = 3 * SAMPLER_BATCH + 1234;
        let samplers: [&dyn Sampler; 3] = [&Ramp, &Spoilt(70_000, 1.5), &Spoilt(70_000, f64::NAN)];
        for (k, sampler) in samplers.into_iter().enumerate() {
            let chart = sampler.chart();
            let fine = chart.layouts(n).swap_remove(0).1;
            let (points, p1) = chart_samples(sampler, &chart, n, 7);
            let (counts, p2) = binned_samples(sampler, &chart, &fine, n, 7);
            let at_once = chi2::bin_samples(&fine, &points);
            assert_eq!(counts, at_once, "sampler {k}");
            assert_eq!(p1, p2);
            assert_eq!(counts.is_ok(), k == 0, "sampler {k}: {counts:?}");
        }
        let (counts, _) = binned_samples(
            &Spoilt(70_000, 1.5),
            &Ramp.chart(),
            &Ramp.chart().layouts(n)[0].1,
            n,
            7,
        );
        assert!(
            matches!(
                counts,
                Err(Chi2Failure::OutsideDomain { index: 70_000, .. })
            ),
            "{counts:?}"
        );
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
