//! The runner: a spec's grid of cells, each with its own seed, evaluated in parallel and
//! collected in cell order.
//!
//! The grid of a sweep is (parameter values, Cartesian, parameters in name order) ×
//! estimators × point sets × sample counts × repetitions, nested in that order (the last
//! varies fastest); sweeps are concatenated. Cell `i` has seed
//! `points::stream::stream_seed(spec.seed, i)`, so results depend on the spec alone, never
//! on the thread count. Evaluation is a call into an [`Evaluator`]: a closure from a cell
//! to result rows (one row, or several when the estimator is `all`).
//!
//! # Example
//!
//! ```
//! use mclab::experiment::results::{Row, Value};
//! use mclab::experiment::runner::{cells, run_cells, Size};
//! use mclab::experiment::spec::Spec;
//! let spec = Spec::from_toml_str(r#"
//!     name = "toy"
//!     title = "Toy"
//!     question = "?"
//!     seed = 3
//!     repetitions = 2
//!     [[sweep]]
//!     case = "power"
//!     estimators = ["uniform", "ideal"]
//!     samples = [10, 100]
//! "#).unwrap();
//! let grid = cells(&spec, Size::Default);
//! assert_eq!(grid.len(), 8);
//! let eval = |c: &mclab::experiment::runner::Cell| {
//!     let mut r = Row::default();
//!     r.set("mean", Value::Num(c.samples as f64));
//!     Ok(vec![r])
//! };
//! let table = run_cells(&grid, &eval, true, false).unwrap();
//! assert_eq!(table.rows[3].num("mean"), Some(100.0));
//! ```

use super::param_value::ParamValue;
use super::results::{Row, Table, Value};
use super::spec::{CellKind, NamedRegion, Spec};
use crate::ParamError;
use crate::points::PointSet;
use rayon::prelude::*;
use std::fmt;

/// How large a run is: the report's `--quick`, default and `--full`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Size {
    /// Sample counts ÷ 8 (at least 8) and repetitions ÷ 4 (at least 2 where the spec has
    /// 2 or more): every section, small numbers.
    Quick,
    /// The spec as written.
    Default,
    /// Sample counts × 10 and repetitions × 4: publication counts.
    Full,
}

impl Size {
    /// Scales a sample count.
    pub fn samples(self, n: u64) -> u64 {
        match self {
            Size::Quick => (n / 8).max(8).min(n),
            Size::Default => n,
            Size::Full => n.saturating_mul(10),
        }
    }

    /// Scales a repetition count.
    pub fn repetitions(self, n: u64) -> u64 {
        match self {
            Size::Quick if n >= 2 => n.div_ceil(4).max(2),
            Size::Quick => n,
            Size::Default => n,
            Size::Full => n.saturating_mul(4),
        }
    }

    /// The name (`quick`, `default`, `full`).
    pub fn name(self) -> &'static str {
        match self {
            Size::Quick => "quick",
            Size::Default => "default",
            Size::Full => "full",
        }
    }
}

/// One cell of the grid: everything its evaluation needs.
#[derive(Debug, Clone, PartialEq)]
pub struct Cell {
    /// The cell's index in the whole grid (all sweeps).
    pub index: u64,
    /// The sweep it belongs to.
    pub sweep: usize,
    /// Estimate or render.
    pub kind: CellKind,
    /// Case name, or scene path for renders.
    pub case: String,
    /// The case parameters (scene overrides for renders), in name order.
    pub params: Vec<(String, ParamValue)>,
    /// Estimator name (integrator for renders; may be `all`).
    pub estimator: String,
    /// The point set.
    pub points: PointSet,
    /// Sample count (samples per pixel for renders).
    pub samples: u64,
    /// Repetition number, `0..repetitions`.
    pub repetition: u64,
    /// The cell's seed, `stream_seed(spec.seed, index)`.
    pub seed: u64,
    /// Pixel regions to report (renders).
    pub regions: Vec<NamedRegion>,
}

impl fmt::Display for Cell {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "cell {} ({}", self.index, self.case)?;
        for (k, v) in &self.params {
            write!(f, " {k}={v}")?;
        }
        write!(
            f,
            " {} {} n={} rep={})",
            self.estimator,
            self.points.name(),
            self.samples,
            self.repetition
        )
    }
}

/// The evaluation of one cell: result rows, or the parameter error that stopped it.
pub type Evaluator<'a> = dyn Fn(&Cell) -> Result<Vec<Row>, ParamError> + Sync + 'a;

/// The grid of `spec` at `size`, in cell order.
pub fn cells(spec: &Spec, size: Size) -> Vec<Cell> {
    let reps = size.repetitions(spec.repetitions);
    let mut out = Vec::new();
    for (si, sweep) in spec.sweeps.iter().enumerate() {
        let mut samples: Vec<u64> = Vec::new();
        for &n in &sweep.samples {
            let n = size.samples(n);
            if !samples.contains(&n) {
                samples.push(n);
            }
        }
        for params in cartesian(&sweep.params) {
            for est in &sweep.estimators {
                for &points in &sweep.points {
                    for &n in &samples {
                        for rep in 0..reps {
                            let index = out.len() as u64;
                            out.push(Cell {
                                index,
                                sweep: si,
                                kind: sweep.kind,
                                case: sweep.case.clone(),
                                params: params.clone(),
                                estimator: est.clone(),
                                points,
                                samples: n,
                                repetition: rep,
                                seed: crate::points::stream::stream_seed(spec.seed, index),
                                regions: sweep.regions.clone(),
                            });
                        }
                    }
                }
            }
        }
    }
    out
}

fn cartesian(params: &[super::spec::SweptParam]) -> Vec<Vec<(String, ParamValue)>> {
    let mut acc: Vec<Vec<(String, ParamValue)>> = vec![Vec::new()];
    for p in params {
        acc = acc
            .into_iter()
            .flat_map(|prefix| {
                p.values.iter().map(move |v| {
                    let mut next = prefix.clone();
                    next.push((p.name.clone(), v.clone()));
                    next
                })
            })
            .collect();
    }
    acc
}

/// A cell whose evaluation failed.
#[derive(Debug, Clone, PartialEq)]
pub struct CellFailure {
    /// The cell, as text (`cell 3 (disk radius=0.1 light-area independent n=1000 rep=0)`).
    pub cell: String,
    /// Why.
    pub error: ParamError,
}

impl fmt::Display for CellFailure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.cell, self.error)
    }
}

impl std::error::Error for CellFailure {}

/// The columns every row starts with: the cell's coordinates.
pub fn cell_columns(cell: &Cell) -> Row {
    let mut r = Row::default();
    r.set("cell", Value::Num(cell.index as f64));
    r.set("sweep", Value::Num(cell.sweep as f64));
    r.set("case", Value::Text(cell.case.clone()));
    for (k, v) in &cell.params {
        let v = match v {
            ParamValue::Num(x) => Value::Num(*x),
            ParamValue::Text(t) => Value::Text(t.clone()),
        };
        r.set(k, v);
    }
    r.set("estimator", Value::Text(cell.estimator.clone()));
    r.set("points", Value::Text(cell.points.name().to_string()));
    r.set("samples", Value::Num(cell.samples as f64));
    r.set("repetition", Value::Num(cell.repetition as f64));
    r.set("seed", Value::Text(cell.seed.to_string()));
    r
}

/// Evaluates `cells` (in parallel when `parallel`), collecting rows in cell order; each
/// row is the cell's columns followed by the evaluator's (which may replace them, e.g.
/// `estimator` when the cell asked for `all`), then the derived columns. Stops at the first
/// failure in cell order. A progress bar is drawn on stderr when `progress` and stderr is
/// a terminal.
pub fn run_cells(
    cells: &[Cell],
    eval: &Evaluator<'_>,
    parallel: bool,
    progress: bool,
) -> Result<Table, CellFailure> {
    let bar = progress_bar(cells.len() as u64, progress);
    let one = |cell: &Cell| {
        let out = eval(cell);
        bar.inc(1);
        out.map_err(|error| CellFailure {
            cell: cell.to_string(),
            error,
        })
    };
    let results: Vec<Result<Vec<Row>, CellFailure>> = if parallel {
        cells.par_iter().map(one).collect()
    } else {
        cells.iter().map(one).collect()
    };
    bar.finish_and_clear();
    let mut table = Table::default();
    for (cell, rows) in cells.iter().zip(results) {
        for r in rows? {
            let mut row = cell_columns(cell);
            for (k, v) in r.columns() {
                row.set(k, v.clone());
            }
            super::results::derive_columns(&mut row);
            table.push(row);
        }
    }
    Ok(table)
}

/// A progress bar on stderr, hidden unless `wanted` and stderr is a terminal.
pub fn progress_bar(len: u64, wanted: bool) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if wanted && std::io::stderr().is_terminal() {
        let bar = indicatif::ProgressBar::new(len);
        if let Ok(style) =
            indicatif::ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} cells {eta}")
        {
            bar.set_style(style.progress_chars("=> "));
        }
        bar
    } else {
        indicatif::ProgressBar::hidden()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec() -> Spec {
        Spec::from_toml_str(
            r#"
            name = "t"
            title = "T"
            question = "?"
            seed = 11
            repetitions = 3
            [[sweep]]
            case = "disk"
            estimators = ["a", "b"]
            points = ["independent", "sobol"]
            samples = [16, 64]
            params = { radius = [0.1, 1.0], center = "0,0,1" }
            [[sweep]]
            case = "power"
            estimators = "all"
            samples = 8
            "#,
        )
        .unwrap()
    }

    #[test]
    fn grid_order_sizes_and_seeds() {
        let s = spec();
        let c = cells(&s, Size::Default);
        assert_eq!(c.len() as u64, s.cell_count());
        assert_eq!(c.len(), 2 * 2 * 2 * 2 * 3 + 3);
        // The last coordinate (repetition) varies fastest; parameters in name order.
        assert_eq!(c[0].params[0].0, "center");
        assert_eq!((c[0].repetition, c[1].repetition), (0, 1));
        assert_eq!(c[3].samples, 64);
        assert_eq!(c[24].params[1].1, ParamValue::Num(1.0));
        for (i, cell) in c.iter().enumerate() {
            assert_eq!(cell.index, i as u64);
            assert_eq!(cell.seed, crate::points::stream::stream_seed(11, i as u64));
        }
        let seeds: std::collections::HashSet<u64> = c.iter().map(|c| c.seed).collect();
        assert_eq!(seeds.len(), c.len());
    }

    #[test]
    fn quick_and_full_scale_counts() {
        let s = spec();
        let q = cells(&s, Size::Quick);
        assert!(q.iter().all(|c| c.samples >= 8 && c.repetition < 2));
        let f = cells(&s, Size::Full);
        assert_eq!(f.iter().map(|c| c.samples).max(), Some(640));
    }

    #[test]
    fn results_are_in_cell_order_whatever_the_threads() {
        let s = spec();
        let c = cells(&s, Size::Default);
        let eval = |cell: &Cell| {
            let mut rng = crate::points::stream::batch_rng(cell.seed, 0);
            let mut r = Row::default();
            r.set("mean", Value::Num(crate::points::stream::uniform(&mut rng)));
            Ok(vec![r])
        };
        let run = |threads| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| run_cells(&c, &eval, true, false).unwrap())
        };
        let (a, b) = (run(1), run(2));
        assert_eq!(a, b);
        assert_eq!(
            a.to_csv(),
            run_cells(&c, &eval, false, false).unwrap().to_csv()
        );
        assert_eq!(a.rows.len(), c.len());
    }

    #[test]
    fn first_failure_in_cell_order_is_reported() {
        let s = spec();
        let c = cells(&s, Size::Default);
        let eval = |cell: &Cell| {
            if cell.index >= 5 {
                Err(ParamError::new("radius", "small", cell.index))
            } else {
                Ok(vec![])
            }
        };
        let e = run_cells(&c, &eval, true, false).unwrap_err();
        assert!(e.to_string().starts_with("cell 5 (disk"), "{e}");
        assert!(e.to_string().ends_with("radius: must be small, got 5"));
    }
}
