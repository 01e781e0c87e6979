//! The catalog's interface to a warp: its entry ([`WarpInfo`]: name, measure, what it
//! samples, parameters, builder) and the type-erased [`DynWarp`] that the command line
//! uses and the chi-square runner tests (every [`DynWarp`] is a [`Sampler`]), with the
//! embeddings of points and `u` into `DVec3` and `DVec2` and [`custom`], which puts any
//! [`Warp`] behind it.

use super::param::Listed;
use crate::error::ParamError;
use crate::harness::Sampler;
use crate::harness::sampler::charted_cell_probabilities;
use crate::params::Params;
use crate::stats::chart::Chi2Chart;
use crate::stats::chi2::{CellProbabilities, Layout};
use crate::stats::quadrature::Tolerance;
use crate::warp::{Measure, Warp};
use glam::{DVec2, DVec3};

/// What a warp's samples are.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Output {
    /// Unit directions (`x,y,z`), density in solid angle.
    Direction,
    /// Points on a surface in 3D (`x,y,z`), density in area.
    Point3,
    /// Points in the plane (`x,y`), density in area.
    Plane,
    /// Points on the line (`x`), density in length.
    Line,
    /// Indices (`x`), a pmf.
    Discrete,
}

impl Output {
    /// The CSV header of `mclab sample` (contract).
    pub fn csv_header(self) -> &'static str {
        match self {
            Output::Direction | Output::Point3 => "u0,u1,x,y,z,pdf",
            Output::Plane => "u0,u1,x,y,pdf",
            Output::Line | Output::Discrete => "u0,x,pdf",
        }
    }

    /// Dimensions of `u`.
    pub fn u_dims(self) -> usize {
        match self {
            Output::Line | Output::Discrete => 1,
            _ => 2,
        }
    }
}

/// A builder of a warp entry: the entry itself (for the built warp's [`DynWarp::info`]) and
/// the `--param` values.
pub type WarpBuilder = fn(&'static WarpInfo, &Params) -> Result<Box<dyn DynWarp>, ParamError>;

/// A warp's entry in the catalog: its name, what it samples, its parameters (typed
/// defaults and ranges, [`Param`]) and its builder.
#[derive(Debug, Clone, Copy)]
pub struct WarpInfo {
    /// Command-line name.
    pub name: &'static str,
    /// One line.
    pub summary: &'static str,
    /// Measure of the density.
    pub measure: Measure,
    /// What the samples are.
    pub output: Output,
    /// Parameters, in the order `mclab list` prints them.
    pub params: &'static [&'static dyn Listed],
    /// Builds the warp from `--param` values already known to name only `params`.
    pub build: WarpBuilder,
}

/// A warp behind a uniform interface: points and `u` embedded in `DVec3` and `DVec2`
/// (a plane point is `(x, y, 0)`, a line point or index `(x, 0, 0)`, 1D `u` is `u.x`).
pub trait DynWarp: Send + Sync {
    /// The catalog entry.
    fn info(&self) -> &'static WarpInfo;
    /// Sample and its density.
    fn sample(&self, u: DVec2) -> (DVec3, f64);
    /// Density at `x`.
    fn pdf(&self, x: DVec3) -> f64;
    /// Inverse, where one exists.
    fn invert(&self, x: DVec3) -> Option<DVec2>;
    /// How its samples are binned for the chi-square test.
    fn chart(&self) -> Chi2Chart;
    /// The probability of every cell of `layout` under [`DynWarp::pdf`] charted by `chart`
    /// ([`Sampler::cell_probabilities`]).
    fn cell_probabilities(
        &self,
        chart: &Chi2Chart,
        layout: &Layout,
        tol: Tolerance,
    ) -> CellProbabilities {
        charted_cell_probabilities(chart, layout, tol, |x| self.pdf(x))
    }
}

/// A warp is tested as a [`Sampler`]: its name, its `u` dimensions, one sample per input.
impl<T: DynWarp + ?Sized> Sampler for T {
    fn name(&self) -> &str {
        self.info().name
    }
    fn u_dims(&self) -> usize {
        self.info().output.u_dims()
    }
    fn sample_batch(&self, u: &[DVec2], points: &mut [DVec3], pdfs: &mut [f64]) {
        for ((u, x), pdf) in u.iter().zip(points.iter_mut()).zip(pdfs.iter_mut()) {
            (*x, *pdf) = DynWarp::sample(self, *u);
        }
    }
    fn pdf(&self, x: DVec3) -> f64 {
        DynWarp::pdf(self, x)
    }
    fn chart(&self) -> Chi2Chart {
        DynWarp::chart(self)
    }
    fn cell_probabilities(
        &self,
        chart: &Chi2Chart,
        layout: &Layout,
        tol: Tolerance,
    ) -> CellProbabilities {
        DynWarp::cell_probabilities(self, chart, layout, tol)
    }
}

/// Values a warp's samples can be embedded in `DVec3` from.
pub trait Embed: Copy {
    /// Into `DVec3`.
    fn embed(self) -> DVec3;
    /// Back from `DVec3`.
    fn extract(x: DVec3) -> Self;
}
impl Embed for f64 {
    fn embed(self) -> DVec3 {
        DVec3::new(self, 0.0, 0.0)
    }
    fn extract(x: DVec3) -> Self {
        x.x
    }
}
impl Embed for DVec2 {
    fn embed(self) -> DVec3 {
        self.extend(0.0)
    }
    fn extract(x: DVec3) -> Self {
        x.truncate()
    }
}
impl Embed for DVec3 {
    fn embed(self) -> DVec3 {
        self
    }
    fn extract(x: DVec3) -> Self {
        x
    }
}
impl Embed for usize {
    fn embed(self) -> DVec3 {
        DVec3::new(self as f64, 0.0, 0.0)
    }
    fn extract(x: DVec3) -> Self {
        if x.x >= 0.0 && x.x.fract() == 0.0 {
            x.x as usize
        } else {
            usize::MAX
        }
    }
}

/// Uniform inputs embedded in `DVec2`.
pub trait EmbedU: Copy {
    /// From `DVec2`.
    fn from_u(u: DVec2) -> Self;
    /// Into `DVec2`.
    fn into_u(self) -> DVec2;
}
impl EmbedU for f64 {
    fn from_u(u: DVec2) -> Self {
        u.x
    }
    fn into_u(self) -> DVec2 {
        DVec2::new(self, 0.0)
    }
}
impl EmbedU for DVec2 {
    fn from_u(u: DVec2) -> Self {
        u
    }
    fn into_u(self) -> DVec2 {
        self
    }
}

struct Adapter<W> {
    warp: W,
    info: &'static WarpInfo,
    chart: Chi2Chart,
}

impl<W> DynWarp for Adapter<W>
where
    W: Warp + Send + Sync,
    W::U: EmbedU,
    W::X: Embed,
{
    fn info(&self) -> &'static WarpInfo {
        self.info
    }
    fn sample(&self, u: DVec2) -> (DVec3, f64) {
        let s = self.warp.sample(W::U::from_u(u));
        (s.x.embed(), s.pdf)
    }
    fn pdf(&self, x: DVec3) -> f64 {
        self.warp.pdf(W::X::extract(x))
    }
    fn invert(&self, x: DVec3) -> Option<DVec2> {
        self.warp.invert(W::X::extract(x)).map(EmbedU::into_u)
    }
    fn chart(&self) -> Chi2Chart {
        self.chart.clone()
    }
    fn cell_probabilities(
        &self,
        chart: &Chi2Chart,
        layout: &Layout,
        tol: Tolerance,
    ) -> CellProbabilities {
        // The concrete warp's density, inlined into the quadrature.
        let warp = &self.warp;
        charted_cell_probabilities(chart, layout, tol, |x| warp.pdf(W::X::extract(x)))
    }
}

/// Any [`Warp`] behind the [`DynWarp`] interface, with a catalog entry and a chart: how
/// users' own warps (and the test suite's deliberately wrong ones) reach
/// [`warp_test`](crate::harness::warp_test::warp_test).
pub fn custom<W>(warp: W, info: &'static WarpInfo, chart: Chi2Chart) -> Box<dyn DynWarp>
where
    W: Warp + Send + Sync + 'static,
    W::U: EmbedU,
    W::X: Embed,
{
    Box::new(Adapter { warp, info, chart })
}
