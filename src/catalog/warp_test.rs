//! The chi-square verdict on a warp: sample it, chart the samples, integrate its pdf over
//! every cell independently of the sampler, and test each binning of its family.

use super::chart::Chart;
use super::warps::DynWarp;
use crate::points::stream::{batch_rng, uniform};
use crate::stats::chi2::{self, Chi2Options, Layout};
use crate::stats::quadrature::Tolerance;
use crate::stats::trend::trend_test;
use glam::DVec2;
use rayon::prelude::*;
use serde::Serialize;
use std::collections::BTreeMap;

/// Samples per batch; batch `k` draws from stream `(seed, k)`.
pub const BATCH: u64 = 1 << 16;

/// The family-wise α of `warp-test` (before Šidák's correction over the tests run).
pub const FAMILY_ALPHA: f64 = 0.01;

/// One binning's outcome.
#[derive(Debug, Clone, Serialize)]
pub struct BinningResult {
    /// Which test: a chi-square binning (`grid`, `marginal-x`, `marginal-y`, `fine`,
    /// `coarse`, `categories`) or a trend test of the fine binning (`trend-x`, `trend-y`,
    /// `trend`; [`crate::stats::trend`]).
    pub binning: String,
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
    /// Why the test failed outright, if it did.
    pub failure: Option<String>,
}

/// The verdict on one warp: the contract's keys first, then the binnings behind it.
#[derive(Debug, Clone, Serialize)]
pub struct WarpTestReport {
    /// Warp name.
    pub warp: String,
    /// Parameters as given.
    pub params: BTreeMap<String, String>,
    /// Sample count.
    pub samples: u64,
    /// Seed.
    pub seed: u64,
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
    /// A failure outside the binnings (a non-finite or non-positive returned pdf).
    pub failure: Option<String>,
    /// Observed and expected counts of the first binning (for plots).
    #[serde(skip)]
    pub histogram: Option<Histogram>,
}

/// Observed and expected counts on a layout.
#[derive(Debug, Clone)]
pub struct Histogram {
    /// The layout.
    pub layout: Layout,
    /// Observed counts per cell.
    pub observed: Vec<f64>,
    /// Expected counts per cell.
    pub expected: Vec<f64>,
}

/// How many tests [`warp_test`] runs on `warp` at `samples` samples (for Šidák): one
/// chi-square test per layout of [`Chart::layouts`], and one trend test per axis of the
/// fine layout along which it has more than two cells ([`trend_axes`]).
pub fn tests_per_warp(warp: &dyn DynWarp, samples: u64) -> usize {
    let layouts = warp.chart().layouts(samples);
    layouts.len() + trend_axes(&layouts[0].1).len()
}

/// The trend tests of a fine layout: `(name, scores)` with each cell's score its centre
/// along one axis (`trend-x`, `trend-y`; `trend` for 1D and categories, scored by index),
/// for axes of more than two cells (with two, the trend is the χ² itself).
pub fn trend_axes(fine: &Layout) -> Vec<(&'static str, Vec<f64>)> {
    let centres = |e: &[f64]| -> Vec<f64> { e.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect() };
    match fine {
        Layout::OneD { edges } if edges.len() > 3 => vec![("trend", centres(edges))],
        Layout::Discrete { n } if *n > 2 => vec![("trend", (0..*n).map(|i| i as f64).collect())],
        Layout::TwoD { x_edges, y_edges } => {
            let (nx, ny) = (x_edges.len() - 1, y_edges.len() - 1);
            let (cx, cy) = (centres(x_edges), centres(y_edges));
            let mut out = Vec::new();
            if nx > 2 {
                out.push(("trend-x", (0..nx * ny).map(|k| cx[k % nx]).collect()));
            }
            if ny > 2 {
                out.push(("trend-y", (0..nx * ny).map(|k| cy[k / nx]).collect()));
            }
            out
        }
        _ => vec![],
    }
}

/// Draws `samples` samples of `warp` from `seed` and returns them in chart coordinates,
/// with the first problem of a returned pdf (non-finite, or not > 0), if any.
pub fn chart_samples(
    warp: &dyn DynWarp,
    chart: &Chart,
    samples: u64,
    seed: u64,
) -> (Vec<DVec2>, Option<String>) {
    let batches = samples.div_ceil(BATCH);
    let dims = warp.info().output.u_dims();
    let parts: Vec<(Vec<DVec2>, Option<String>)> = (0..batches)
        .into_par_iter()
        .map(|k| {
            let mut rng = batch_rng(seed, k);
            let n = BATCH.min(samples - k * BATCH);
            let mut out = Vec::with_capacity(n as usize);
            let mut problem = None;
            for i in 0..n {
                let u0 = uniform(&mut rng);
                let u = if dims == 2 {
                    DVec2::new(u0, uniform(&mut rng))
                } else {
                    DVec2::new(u0, 0.0)
                };
                let (x, pdf) = warp.sample(u);
                if problem.is_none() && !(pdf.is_finite() && pdf > 0.0) {
                    problem = Some(format!(
                        "sample {} at u = ({}, {}) returned pdf {pdf}",
                        k * BATCH + i,
                        u.x,
                        u.y
                    ));
                }
                out.push(chart.to_chart(x));
            }
            (out, problem)
        })
        .collect();
    let problem = parts.iter().find_map(|(_, p)| p.clone());
    (parts.into_iter().flat_map(|(v, _)| v).collect(), problem)
}

/// Per-cell quadrature tolerance of the expected counts.
pub const CELL_TOLERANCE: Tolerance = Tolerance {
    abs: 1e-12,
    rel: 1e-9,
    max_evals: 20_000,
};

/// The probability of every cell of `layout` under `warp`'s pdf, integrated independently
/// of the sampler, with a bound on the error of their sum.
pub fn expected_probabilities(
    warp: &dyn DynWarp,
    chart: &Chart,
    layout: &Layout,
) -> (Vec<f64>, f64) {
    if let Chart::Discrete { pmf } = chart {
        return (pmf.clone(), chi2::MIN_SUM_TOLERANCE);
    }
    let density = |s: DVec2| {
        let v = warp.pdf(chart.from_chart(s)) * chart.jacobian(s);
        if v.is_finite() { v } else { 0.0 }
    };
    let cp = chi2::cell_probabilities(layout, &density, CELL_TOLERANCE);
    let tol = cp.sum_tolerance();
    (cp.p, tol)
}

/// Runs the chi-square family on `warp`: every binning at level `alpha` each.
pub fn warp_test(
    warp: &dyn DynWarp,
    params: BTreeMap<String, String>,
    samples: u64,
    seed: u64,
    alpha: f64,
) -> WarpTestReport {
    let chart = warp.chart();
    let (points, pdf_problem) = chart_samples(warp, &chart, samples, seed);
    let options = Chi2Options {
        alpha,
        min_expected: 5.0,
    };
    let mut binnings = Vec::new();
    let mut histogram = None;
    let layouts = chart.layouts(samples);
    let fine = &layouts[0].1;
    let (p_fine, sum_tol) = expected_probabilities(warp, &chart, fine);
    // Bin once on the fine layout; every other layout's counts are sums of its cells'
    // (their edges are a subset), as their probabilities are.
    let binned = chi2::bin_samples(fine, &points);
    for (name, layout) in &layouts {
        let is_fine = std::ptr::eq(layout, fine);
        let r = match &binned {
            Err(f) => {
                binnings.push(BinningResult {
                    binning: name.to_string(),
                    cells: layout.cells(),
                    statistic: 0.0,
                    dof: 0,
                    p_value: 0.0,
                    passed: false,
                    failure: Some(f.to_string()),
                });
                continue;
            }
            Ok(counts) if is_fine => chi2::chi2_test_counts(counts, &p_fine, &options, sum_tol),
            Ok(counts) => {
                let c: Vec<f64> = counts.iter().map(|&c| c as f64).collect();
                let counts: Vec<u64> = super::chart::aggregate(fine, &c, layout)
                    .iter()
                    .map(|&c| c as u64)
                    .collect();
                let p = super::chart::aggregate(fine, &p_fine, layout);
                chi2::chi2_test_counts(&counts, &p, &options, sum_tol)
            }
        };
        if histogram.is_none() {
            histogram = Some(Histogram {
                layout: layout.clone(),
                observed: r.observed.clone(),
                expected: r.expected.clone(),
            });
        }
        binnings.push(BinningResult {
            binning: name.to_string(),
            cells: layout.cells(),
            statistic: r.statistic,
            dof: r.dof,
            p_value: r.p_value,
            passed: r.passed,
            failure: r.failure.as_ref().map(|f| f.to_string()),
        });
    }
    for (name, scores) in trend_axes(fine) {
        let result = match &binned {
            Ok(counts) => trend_test(counts, &p_fine, &scores),
            Err(_) => None,
        };
        let (statistic, p_value, failure) = match (&binned, result) {
            (Err(f), _) => (0.0, 0.0, Some(f.to_string())),
            (Ok(_), Some(t)) => (t.statistic, t.p_value, None),
            // Nothing varies along this axis where the pdf lives: nothing to test.
            (Ok(_), None) => (0.0, 1.0, None),
        };
        binnings.push(BinningResult {
            binning: name.to_string(),
            cells: scores.len(),
            statistic,
            dof: 1,
            p_value,
            passed: failure.is_none() && p_value >= alpha,
            failure,
        });
    }
    let decider = binnings
        .iter()
        .min_by(|a, b| {
            a.p_value
                .partial_cmp(&b.p_value)
                .unwrap_or(std::cmp::Ordering::Less)
        })
        .cloned();
    let passed = pdf_problem.is_none() && binnings.iter().all(|b| b.passed);
    let d = decider.unwrap_or(BinningResult {
        binning: String::new(),
        cells: 0,
        statistic: f64::NAN,
        dof: 0,
        p_value: 0.0,
        passed: false,
        failure: None,
    });
    WarpTestReport {
        warp: warp.info().name.to_string(),
        params,
        samples,
        seed,
        statistic: d.statistic,
        dof: d.dof,
        p_value: d.p_value,
        alpha,
        passed,
        binnings,
        failure: pdf_problem,
        histogram,
    }
}
