//! Experiments: a spec (TOML) sweeps parameters over a grid of cells; the runner evaluates
//! them in parallel; the results become `results.csv` and the SVG figures the spec asks for,
//! written whole or not at all.
//!
//! - [`spec`]: the TOML format, typed and validated (documented in `docs/experiments.md`);
//!   [`param_value`]: one value of a swept parameter;
//! - [`runner`]: the grid, per-cell seeds, parallel evaluation in cell order, progress;
//! - [`results`]: rows, CSV, derived columns, aggregation, power-law fits;
//! - [`figure`]: a spec's figure from the results; [`theory`]: the typed theory curves and
//!   their exact values, [`exact_variance`]: the exact variance of the light estimators by
//!   quadrature; [`theory_columns`]: the theory columns of `results.csv`; [`columns`]: the columns a spec's results can have (what its
//!   figures may name);
//! - [`evaluate`]: cells evaluated through `mclab estimate` / `mclab render` (the report),
//!   and the render-row code `mclab run` and `mclab merge` share (in-process evaluation and
//!   sharding are in [`crate::shard::study`]);
//! - [`staging`]: output folders swapped into place by rename.
//!
//! # Example
//!
//! ```
//! use mclab::experiment::{run_experiment, RunOptions};
//! use mclab::experiment::results::{Row, Value};
//! use mclab::experiment::runner::Size;
//! use mclab::experiment::spec::Spec;
//! let spec = Spec::from_toml_str(r#"
//!     name = "toy"
//!     title = "Toy"
//!     question = "?"
//!     seed = 5
//!     [[sweep]]
//!     case = "power"
//!     estimators = "uniform"
//!     samples = [10, 100]
//!     [[figure]]
//!     name = "var"
//!     x = "samples"
//!     y = "variance"
//! "#).unwrap();
//! let eval = |c: &mclab::experiment::runner::Cell, _: &std::path::Path| {
//!     let mut r = Row::default();
//!     r.set("variance", Value::Num(1.0 / c.samples as f64));
//!     Ok(vec![r])
//! };
//! let out = std::env::temp_dir().join(format!("mclab-doc-exp-{}", std::process::id()));
//! let opts = RunOptions { size: Size::Default, progress: false };
//! let run = run_experiment(&spec, &eval, &out, &opts).unwrap();
//! assert!(out.join("results.csv").exists() && out.join("var.svg").exists());
//! assert_eq!(run.table.rows.len(), 2);
//! std::fs::remove_dir_all(&out).unwrap();
//! ```

pub mod columns;
pub mod evaluate;
pub mod exact_variance;
pub mod figure;
pub mod param_value;
pub mod results;
pub mod runner;
pub mod spec;
pub mod staging;
pub mod theory;
pub mod theory_columns;

use crate::ParamError;
use figure::CurveFit;
use results::{Row, Table, Value};
use runner::{Cell, CellFailure, Size};
use spec::Spec;
use std::fmt;
use std::path::Path;

/// A cell evaluator that may write files (renders) into the output folder being built.
pub type DirEvaluator<'a> = dyn Fn(&Cell, &Path) -> Result<Vec<Row>, ParamError> + Sync + 'a;

/// How to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RunOptions {
    /// Quick, default or full counts.
    pub size: Size,
    /// Draw a progress bar (on a terminal only).
    pub progress: bool,
}

/// A figure written by a run.
#[derive(Debug, Clone)]
pub struct FigureOutput {
    /// The spec's figure name; the file is `NAME.svg`.
    pub name: String,
    /// Its title.
    pub title: String,
    /// The file name inside the output folder.
    pub file: String,
    /// Every curve's fit in every regime (with the theory's slope and the points left out).
    pub fits: Vec<CurveFit>,
    /// The rows plotted (after filtering and aggregation).
    pub table: Table,
    /// The rows of its curves not drawn as points, with why.
    pub hidden: Vec<figure::Hidden>,
}

/// A completed run.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// The spec run.
    pub spec: Spec,
    /// The size it ran at.
    pub size: Size,
    /// One row per cell (several for `estimators = "all"`), in cell order.
    pub table: Table,
    /// The figures written.
    pub figures: Vec<FigureOutput>,
    /// Number of cells.
    pub cells: usize,
    /// Wall time of the run, seconds.
    pub seconds: f64,
}

/// Why a run failed.
#[derive(Debug, Clone, PartialEq)]
pub enum ExperimentError {
    /// A cell's evaluation failed.
    Cell(CellFailure),
    /// Output could not be written.
    Io(String),
}

impl fmt::Display for ExperimentError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ExperimentError::Cell(c) => write!(f, "{c}"),
            ExperimentError::Io(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for ExperimentError {}

fn io(out: &Path) -> impl Fn(std::io::Error) -> ExperimentError + '_ {
    move |e| ExperimentError::Io(format!("{}: {e}", out.display()))
}

/// Sets `in_fit` (contract: `true`/`false`) on every row: whether it, or the aggregate of
/// its repetitions, is one of the `fitted` points of a figure. A fitted row is matched on the
/// cell's keys ([`figure::cell_keys`]), and on `repetition` where it has one.
pub fn mark_in_fit(spec: &Spec, table: &mut Table, fitted: &[Row]) {
    let keys = figure::cell_keys(spec);
    for row in &mut table.rows {
        let hit = fitted.iter().any(|f| {
            keys.iter().all(|k| f.text(k) == row.text(k))
                && (f.get("repetition").is_none() || f.text("repetition") == row.text("repetition"))
        });
        row.set("in_fit", Value::Text(hit.to_string()));
    }
}

/// Runs `spec` and writes `results.csv` and its figures into `out`, whole or not at all
/// (built in a sibling temporary folder and renamed into place).
pub fn run_experiment(
    spec: &Spec,
    eval: &DirEvaluator<'_>,
    out: &Path,
    opts: &RunOptions,
) -> Result<Outcome, ExperimentError> {
    run_experiment_where(spec, eval, out, opts, &|_| true)
}

/// [`run_experiment`] on the cells `keep` accepts only (the report leaves out sweeps whose
/// subcommand does not exist yet); kept cells keep their index and seed.
pub fn run_experiment_where(
    spec: &Spec,
    eval: &DirEvaluator<'_>,
    out: &Path,
    opts: &RunOptions,
    keep: &dyn Fn(&Cell) -> bool,
) -> Result<Outcome, ExperimentError> {
    let start = std::time::Instant::now();
    let staging = staging::Staging::new(out).map_err(io(out))?;
    let dir = staging.path().to_path_buf();
    let mut grid = runner::cells(spec, opts.size);
    grid.retain(|c| keep(c));
    let cell_eval = |c: &Cell| eval(c, &dir);
    let mut table = runner::run_cells(&grid, &cell_eval, spec.parallel, opts.progress)
        .map_err(ExperimentError::Cell)?;
    theory_columns::annotate(spec, &mut table);
    let mut figures = Vec::new();
    let mut fitted: Vec<Row> = Vec::new();
    for fig in &spec.figures {
        let drawn = figure::draw(spec, fig, &table);
        let file = format!("{}.svg", fig.name);
        crate::output::interrupt::write(&dir.join(&file), drawn.chart.to_svg(900, 620))
            .map_err(io(out))?;
        fitted.extend(drawn.fitted);
        figures.push(FigureOutput {
            name: fig.name.clone(),
            title: fig.title.clone(),
            file,
            fits: drawn.fits,
            table: drawn.table,
            hidden: drawn.hidden,
        });
    }
    mark_in_fit(spec, &mut table, &fitted);
    crate::output::interrupt::write(&dir.join("results.csv"), table.to_csv()).map_err(io(out))?;
    staging.commit().map_err(io(out))?;
    Ok(Outcome {
        spec: spec.clone(),
        size: opts.size,
        table,
        figures,
        cells: grid.len(),
        seconds: start.elapsed().as_secs_f64(),
    })
}
