//! [`UserSampler`]: a user's sampler as closures plus a [`Domain`], tested by the same
//! chi-square family as mclab's own warps, and the [`SamplerCheck`] report it returns.
//!
//! # Example
//! ```
//! use glam::{DVec2, DVec3};
//! use mclab::harness::{Domain, UserSampler};
//! use std::f64::consts::PI;
//! // Cosine-weighted hemisphere (Malley's method): r = √u₀, φ = 2π u₁.
//! let cosine = UserSampler::new(
//!     "my-cosine",
//!     Domain::Hemisphere,
//!     |u: DVec2| {
//!         let r = u.x.sqrt();
//!         let (s, c) = (2.0 * PI * u.y).sin_cos();
//!         let w = DVec3::new(r * c, r * s, (1.0 - u.x).max(0.0).sqrt());
//!         (w, w.z / PI)
//!     },
//!     |w: DVec3| w.z.max(0.0) / PI,
//! )
//! .unwrap();
//! let check = cosine.check_with(20_000, 7);
//! assert!(check.passed, "{check}");
//! ```

use super::domain::{Domain, Precision};
use super::sampler::Sampler;
use super::warp_test::{FAMILY_ALPHA, WarpTestReport, tests_per_warp, warp_test};
use crate::error::ParamError;
use crate::stats::chart::Chi2Chart;
use crate::stats::chi2::Layout;
use crate::stats::sidak::sidak_alpha;
use glam::{DVec2, DVec3};
use std::fmt;
use std::path::Path;

/// Samples of [`UserSampler::check`].
pub const DEFAULT_SAMPLES: u64 = 1_000_000;

/// Seed of [`UserSampler::check`].
pub const DEFAULT_SEED: u64 = 1;

/// A uniform input a user's sampler takes: `f64` (one number) or `DVec2` (two).
pub trait UniformInput: Copy + Send + Sync + 'static {
    /// How many numbers.
    const DIMS: usize;
    /// From the runner's `DVec2` (`u.x` for one number).
    fn from_u(u: DVec2) -> Self;
    /// Back into a `DVec2` (`(u, 0)` for one number).
    fn to_u(self) -> DVec2;
}

impl UniformInput for f64 {
    const DIMS: usize = 1;
    fn from_u(u: DVec2) -> Self {
        u.x
    }
    fn to_u(self) -> DVec2 {
        DVec2::new(self, 0.0)
    }
}

impl UniformInput for DVec2 {
    const DIMS: usize = 2;
    fn from_u(u: DVec2) -> Self {
        u
    }
    fn to_u(self) -> DVec2 {
        self
    }
}

/// A sample point of a user's sampler: `DVec3` (directions), `DVec2` (the plane), `f64` (the
/// line) or `usize` (a category).
pub trait SamplePoint: Copy + Send + Sync + 'static {
    /// How many coordinates.
    const COORDS: usize;
    /// Embedded in `DVec3` as the chart embeds samples.
    fn embed(self) -> DVec3;
    /// Back from `DVec3` (a category from a non-integer or negative `x` is clamped and
    /// truncated).
    fn extract(x: DVec3) -> Self;
}

impl SamplePoint for DVec3 {
    const COORDS: usize = 3;
    fn embed(self) -> DVec3 {
        self
    }
    fn extract(x: DVec3) -> Self {
        x
    }
}

impl SamplePoint for DVec2 {
    const COORDS: usize = 2;
    fn embed(self) -> DVec3 {
        self.extend(0.0)
    }
    fn extract(x: DVec3) -> Self {
        x.truncate()
    }
}

impl SamplePoint for f64 {
    const COORDS: usize = 1;
    fn embed(self) -> DVec3 {
        DVec3::new(self, 0.0, 0.0)
    }
    fn extract(x: DVec3) -> Self {
        x.x
    }
}

impl SamplePoint for usize {
    const COORDS: usize = 1;
    fn embed(self) -> DVec3 {
        DVec3::new(self as f64, 0.0, 0.0)
    }
    fn extract(x: DVec3) -> Self {
        x.x.max(0.0) as usize
    }
}

type SampleFn<U, X> = Box<dyn Fn(U) -> (X, f64) + Send + Sync>;
type PdfFn<X> = Box<dyn Fn(X) -> f64 + Send + Sync>;
type InvertFn<U, X> = Box<dyn Fn(X) -> U + Send + Sync>;

/// A user's sampler: `sample(u) → (x, pdf)`, `pdf(x)`, optionally `invert(x) → u`, on a
/// [`Domain`]. The pdf is a density in the domain's measure, `0` outside its support.
pub struct UserSampler<U: UniformInput, X: SamplePoint> {
    name: String,
    domain: Domain,
    precision: Precision,
    sample: SampleFn<U, X>,
    pdf: PdfFn<X>,
    invert: Option<InvertFn<U, X>>,
}

impl<U: UniformInput, X: SamplePoint> UserSampler<U, X> {
    /// A sampler named `name` on `domain`; an error when `U`'s dimension is not the
    /// domain's ([`Domain::u_dims`]) or `X`'s coordinates are not ([`Domain::coords`]).
    pub fn new(
        name: impl Into<String>,
        domain: Domain,
        sample: impl Fn(U) -> (X, f64) + Send + Sync + 'static,
        pdf: impl Fn(X) -> f64 + Send + Sync + 'static,
    ) -> Result<Self, ParamError> {
        if U::DIMS != domain.u_dims() {
            return Err(ParamError::new(
                "sample",
                format!(
                    "a closure of {} uniform number(s) on domain {} ({})",
                    domain.u_dims(),
                    domain.name(),
                    if domain.u_dims() == 1 { "f64" } else { "DVec2" }
                ),
                format!("one of {}", U::DIMS),
            ));
        }
        if X::COORDS != domain.coords() {
            return Err(ParamError::new(
                "sample",
                format!(
                    "a closure returning {} coordinate(s) on domain {}",
                    domain.coords(),
                    domain.name()
                ),
                format!("{} coordinate(s)", X::COORDS),
            ));
        }
        Ok(UserSampler {
            name: name.into(),
            domain,
            precision: Precision::F64,
            sample: Box::new(sample),
            pdf: Box::new(pdf),
            invert: None,
        })
    }

    /// With an inverse `invert(sample(u).0) = u` (checked by
    /// [`check_point`](super::properties::check_point)).
    pub fn with_invert(mut self, invert: impl Fn(X) -> U + Send + Sync + 'static) -> Self {
        self.invert = Some(Box::new(invert));
        self
    }

    /// With the support test's precision ([`Precision`]; `F64` by default).
    pub fn with_precision(mut self, precision: Precision) -> Self {
        self.precision = precision;
        self
    }

    /// The domain.
    pub fn domain(&self) -> &Domain {
        &self.domain
    }

    /// The support test's precision.
    pub fn precision(&self) -> Precision {
        self.precision
    }

    /// The user's `sample(u)`.
    pub fn sample(&self, u: U) -> (X, f64) {
        (self.sample)(u)
    }

    /// The user's `pdf(x)`.
    pub fn pdf_at(&self, x: X) -> f64 {
        (self.pdf)(x)
    }

    /// The user's `invert(x)`, if given.
    pub fn invert(&self, x: X) -> Option<U> {
        self.invert.as_ref().map(|f| f(x))
    }

    /// The chi-square family at [`DEFAULT_SAMPLES`] samples, seed [`DEFAULT_SEED`].
    pub fn check(&self) -> SamplerCheck {
        self.check_with(DEFAULT_SAMPLES, DEFAULT_SEED)
    }

    /// The chi-square family at `samples` samples (at least 100) from `seed`, at
    /// family-wise level [`FAMILY_ALPHA`] (Šidák over its tests), as `mclab warp-test` runs
    /// it on mclab's own warps.
    pub fn check_with(&self, samples: u64, seed: u64) -> SamplerCheck {
        check_sampler(self, samples.max(100), seed)
    }
}

impl<U: UniformInput, X: SamplePoint> Sampler for UserSampler<U, X> {
    fn name(&self) -> &str {
        &self.name
    }
    fn u_dims(&self) -> usize {
        U::DIMS
    }
    fn sample_batch(&self, u: &[DVec2], points: &mut [DVec3], pdfs: &mut [f64]) {
        for ((u, x), pdf) in u.iter().zip(points.iter_mut()).zip(pdfs.iter_mut()) {
            let (s, p) = (self.sample)(U::from_u(*u));
            let e = s.embed();
            *x = self.domain.snap(e, self.precision).unwrap_or(e);
            *pdf = p;
        }
    }
    fn pdf(&self, x: DVec3) -> f64 {
        (self.pdf)(X::extract(x))
    }
    fn chart(&self) -> Chi2Chart {
        self.domain.chart(&|x| (self.pdf)(X::extract(x)))
    }
    fn outside_support(&self, x: DVec3) -> bool {
        self.domain.snap(x, self.precision).is_none()
    }
}

/// Runs the chi-square family on any [`Sampler`] at family-wise level [`FAMILY_ALPHA`]
/// (Šidák over its tests).
pub fn check_sampler<S: Sampler + ?Sized>(sampler: &S, samples: u64, seed: u64) -> SamplerCheck {
    let alpha = sidak_alpha(FAMILY_ALPHA, tests_per_warp(sampler, samples));
    SamplerCheck::from(warp_test(sampler, Default::default(), samples, seed, alpha))
}

/// The verdict on a user's sampler: `passed`, the deciding `p_value`, and the full
/// chi-square report. Its `Display` shows every test and the cells farthest from their
/// expected counts.
#[derive(Debug, Clone)]
pub struct SamplerCheck {
    /// Whether every test passed and every sample was inside the support with a finite
    /// pdf `> 0`.
    pub passed: bool,
    /// The smallest p-value of the family.
    pub p_value: f64,
    /// The chi-square report (the same value `mclab warp-test --json` prints).
    pub report: WarpTestReport,
}

impl From<WarpTestReport> for SamplerCheck {
    fn from(report: WarpTestReport) -> Self {
        SamplerCheck {
            passed: report.passed,
            p_value: report.p_value,
            report,
        }
    }
}

impl SamplerCheck {
    /// Panics with the report's tables unless the sampler passed: the one-line assertion
    /// for `#[test]`.
    #[track_caller]
    pub fn assert_passes(&self) {
        if !self.passed {
            panic!("sampler failed the chi-square family\n{self}");
        }
    }

    /// Writes the observed and expected histograms of the fine binning and their
    /// standardised difference, the warped point cloud and the warped grid as SVG
    /// ([`super::plot::warp_histograms`]).
    pub fn write_plot(&self, path: &Path) -> std::io::Result<()> {
        super::plot::warp_histograms(&self.report, path)
    }
}

/// How many cells [`SamplerCheck`]'s `Display` lists.
const SHOWN_CELLS: usize = 8;

impl fmt::Display for SamplerCheck {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let r = &self.report;
        writeln!(
            f,
            "{}: {} ({} samples, seed {}, α = {:.3e} per test, smallest p = {:.4e})",
            r.warp,
            if r.passed { "pass" } else { "FAIL" },
            r.samples,
            r.seed,
            r.alpha,
            r.p_value
        )?;
        if let Some(x) = &r.failure {
            writeln!(f, "  failure: {x}")?;
        }
        writeln!(
            f,
            "  {:<11} {:>6} {:>12} {:>6} {:>11}  verdict",
            "test", "cells", "statistic", "dof", "p-value"
        )?;
        for b in &r.binnings {
            write!(
                f,
                "  {:<11} {:>6} {:>12.2} {:>6} {:>11.4e}  {}",
                b.binning.as_str(),
                b.cells,
                b.statistic,
                b.dof,
                b.p_value,
                if b.passed { "pass" } else { "FAIL" }
            )?;
            match &b.failure {
                Some(x) => writeln!(f, " ({x})")?,
                None => writeln!(f)?,
            }
        }
        if let Some(h) = &r.histogram {
            let mut cells: Vec<(usize, f64)> = h
                .observed
                .iter()
                .zip(&h.expected)
                .enumerate()
                .filter(|(_, (o, e))| **o > 0.0 || **e > 0.0)
                .map(|(k, (o, e))| {
                    let z = if *e > 0.0 {
                        (o - e) / e.sqrt()
                    } else {
                        f64::INFINITY
                    };
                    (k, z)
                })
                .collect();
            cells.sort_by(|a, b| b.1.abs().total_cmp(&a.1.abs()));
            writeln!(
                f,
                "  cells of the fine binning farthest from expectation ((O − E)/√E):"
            )?;
            for (k, z) in cells.iter().take(SHOWN_CELLS) {
                writeln!(
                    f,
                    "    cell {:<5} {:<44} observed {:>9} expected {:>11.1}  z = {:+.2}",
                    k,
                    cell_range(&h.layout, *k),
                    h.observed[*k],
                    h.expected[*k],
                    z
                )?;
            }
        }
        Ok(())
    }
}

/// Cell `k`'s range in chart coordinates.
fn cell_range(layout: &Layout, k: usize) -> String {
    match layout {
        Layout::OneD { edges } => format!("[{:.4}, {:.4})", edges[k], edges[k + 1]),
        Layout::TwoD { x_edges, y_edges } => {
            let nx = x_edges.len() - 1;
            let (i, j) = (k % nx, k / nx);
            format!(
                "[{:.4}, {:.4}) × [{:.4}, {:.4})",
                x_edges[i],
                x_edges[i + 1],
                y_edges[j],
                y_edges[j + 1]
            )
        }
        Layout::Discrete { .. } => format!("k = {k}"),
    }
}

/// Asserts that a [`UserSampler`] (or anything with its `check` / `check_with`) passes the
/// chi-square family; the panic message has the report's tables.
///
/// `assert_sampler!(s)` runs [`UserSampler::check`]; `assert_sampler!(s, samples, seed)`
/// runs [`UserSampler::check_with`].
#[macro_export]
macro_rules! assert_sampler {
    ($sampler:expr) => {
        $sampler.check().assert_passes()
    };
    ($sampler:expr, $samples:expr, $seed:expr) => {
        $sampler.check_with($samples, $seed).assert_passes()
    };
}
