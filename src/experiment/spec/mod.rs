//! Experiment specs: the typed, validated spec a run is made from.
//!
//! The format is documented in `docs/experiments.md`. A spec is read in two steps:
//! `file.rs` is the TOML format as serde types (`deny_unknown_fields`: an unknown key is an
//! error); `parse.rs` validates it into the types here ([`Spec::from_toml_str`]), each error
//! one line naming its field path (`sweep[1].params.radius.points`) and what is allowed.
//! [`spacing`] spreads log and linear sweeps.
//!
//! # Example
//!
//! ```
//! use mclab::experiment::spec::Spec;
//! let spec = Spec::from_toml_str(r#"
//!     name = "demo"
//!     title = "A demo"
//!     question = "Does it run?"
//!     seed = 1
//!     [[sweep]]
//!     case = "disk"
//!     estimators = ["light-area"]
//!     samples = [1000, 10000]
//!     params = { radius = { log_from = 0.01, log_to = 1.0, points = 3 } }
//! "#).unwrap();
//! assert_eq!(spec.sweeps[0].params[0].values.len(), 3);
//! ```

mod file;
mod parse;
pub mod spacing;

use super::param_value::ParamValue;
use super::theory::Theory;
use crate::points::PointSet;

/// What a sweep's cells evaluate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum CellKind {
    /// An estimate of an analytic case (`mclab estimate`).
    Estimate,
    /// A render of a scene (`mclab render`).
    Render,
}

impl CellKind {
    /// The spec's name for the kind.
    pub fn name(self) -> &'static str {
        match self {
            CellKind::Estimate => "estimate",
            CellKind::Render => "render",
        }
    }
}

/// A swept (or fixed) parameter: its name and the values it takes, in order.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SweptParam {
    /// The name (`radius`, or a scene path such as `light.radius` for renders).
    pub name: String,
    /// The values, in sweep order (one value for a fixed parameter).
    pub values: Vec<ParamValue>,
}

/// A named pixel rectangle of a render: `x0,y0` inclusive, `x1,y1` exclusive, y down.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct NamedRegion {
    /// The region's name (`lit`, `penumbra`).
    pub name: String,
    /// `[x0, y0, x1, y1]`.
    pub rect: [u32; 4],
}

/// One sweep: a case (or scene), its parameters, and the methods, point sets and sizes.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Sweep {
    /// Estimate or render.
    pub kind: CellKind,
    /// The case name (estimates) or the scene path (renders).
    pub case: String,
    /// Parameters in name order; the grid is their Cartesian product.
    pub params: Vec<SweptParam>,
    /// Estimator names (or integrator names for renders); `["all"]` means every one.
    pub estimators: Vec<String>,
    /// Point sets (estimates only; renders use `independent`).
    pub points: Vec<PointSet>,
    /// Sample counts (samples per pixel for renders).
    pub samples: Vec<u64>,
    /// Pixel regions whose statistics a render reports (renders only).
    pub regions: Vec<NamedRegion>,
}

/// A figure to draw from the results.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Figure {
    /// File stem of the SVG (`variance` → `variance.svg`).
    pub name: String,
    /// The figure's title.
    pub title: String,
    /// The x column.
    pub x: String,
    /// The y column (`rmse` aggregates `sq_error` over repetitions).
    pub y: String,
    /// Axis labels with units (default: the column names).
    pub x_label: String,
    /// See `x_label`.
    pub y_label: String,
    /// Logarithmic x axis.
    pub x_log: bool,
    /// Logarithmic y axis.
    pub y_log: bool,
    /// Columns whose values split the rows into curves.
    pub group: Vec<String>,
    /// Draw `{y}_lo`–`{y}_hi` error bars where those columns exist.
    pub error_bars: bool,
    /// A theory curve drawn beside the data.
    pub theory: Option<Theory>,
    /// Fit `y = C·x^slope` per curve and print the slope with its 95 % interval.
    pub fit: bool,
    /// Keep only rows whose column equals the value (`case = "disk"`).
    pub filter: Vec<(String, String)>,
    /// Fit only points with `fit_x_min ≤ x ≤ fit_x_max` (the asymptotic regime), compared
    /// with a relative tolerance of [`WINDOW_TOLERANCE`].
    pub fit_x_min: Option<f64>,
    /// See `fit_x_min`.
    pub fit_x_max: Option<f64>,
    /// Regimes fitted separately (`fit_regimes`), each with its own window; when given they
    /// replace `fit_x_min`/`fit_x_max`, and a point on a shared edge belongs to both.
    pub fit_regimes: Vec<Regime>,
}

/// A fit window: the points with `x_min ≤ x ≤ x_max` (each bound optional), compared with a
/// relative tolerance of [`WINDOW_TOLERANCE`] so that a swept value such as
/// `0.10000000000000006` counts as `0.1`.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Regime {
    /// What the regime is (shown in the legend and on the page).
    pub name: String,
    /// The lower bound.
    pub x_min: Option<f64>,
    /// The upper bound.
    pub x_max: Option<f64>,
}

/// The relative tolerance of a fit window's bounds.
pub const WINDOW_TOLERANCE: f64 = 1e-9;

impl Regime {
    /// Whether `x` lies in the window (bounds widened by [`WINDOW_TOLERANCE`] relative).
    pub fn contains(&self, x: f64) -> bool {
        let lo = self
            .x_min
            .is_none_or(|lo| x >= lo - WINDOW_TOLERANCE * lo.abs());
        let hi = self
            .x_max
            .is_none_or(|hi| x <= hi + WINDOW_TOLERANCE * hi.abs());
        lo && hi
    }

    /// The window in words: `x ≤ 0.1`, `64 ≤ x ≤ 4096`, `all x`.
    pub fn window_text(&self, x: &str) -> String {
        let n = |v: f64| crate::plot::short_number(v);
        match (self.x_min, self.x_max) {
            (None, None) => format!("all {x}"),
            (Some(lo), None) => format!("{x} ≥ {}", n(lo)),
            (None, Some(hi)) => format!("{x} ≤ {}", n(hi)),
            (Some(lo), Some(hi)) => format!("{} ≤ {x} ≤ {}", n(lo), n(hi)),
        }
    }
}

impl Figure {
    /// The regimes fitted: `fit_regimes`, or the one window `fit_x_min`–`fit_x_max`.
    pub fn regimes(&self) -> Vec<Regime> {
        if self.fit_regimes.is_empty() {
            vec![Regime {
                name: String::new(),
                x_min: self.fit_x_min,
                x_max: self.fit_x_max,
            }]
        } else {
            self.fit_regimes.clone()
        }
    }
}

/// A validated experiment spec.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Spec {
    /// Short name: the output folder (`reports/NAME/`).
    pub name: String,
    /// Human title.
    pub title: String,
    /// The question the experiment answers.
    pub question: String,
    /// The run's seed; each cell's seed derives from it and the cell index.
    pub seed: u64,
    /// Independent repetitions of every cell.
    pub repetitions: u64,
    /// Run cells in parallel (set `false` where cells are timed against each other).
    pub parallel: bool,
    /// The sweeps, whose grids are concatenated in order.
    pub sweeps: Vec<Sweep>,
    /// The figures to draw.
    pub figures: Vec<Figure>,
}

/// The most cells one spec may expand to (a guard against typos such as `points = 1e6`).
pub const MAX_CELLS: u64 = 1_000_000;

/// The most values one log or linear sweep may have.
pub const MAX_SWEEP_POINTS: u64 = 10_000;

impl Spec {
    /// The number of cells the spec expands to.
    pub fn cell_count(&self) -> u64 {
        self.sweeps
            .iter()
            .map(|s| sweep_cells(s).saturating_mul(self.repetitions))
            .fold(0u64, |a, b| a.saturating_add(b))
    }
}

fn sweep_cells(s: &Sweep) -> u64 {
    let params = s
        .params
        .iter()
        .map(|p| p.values.len() as u64)
        .fold(1u64, |a, b| a.saturating_mul(b));
    params
        .saturating_mul(s.estimators.len() as u64)
        .saturating_mul(s.points.len() as u64)
        .saturating_mul(s.samples.len() as u64)
}
