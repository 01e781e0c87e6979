//! A spec's figure drawn from its results: filtering, grouping into curves, aggregation over
//! repetitions (`y = "rmse"`), error bars, theory curves and fitted slopes.
//!
//! # Example
//!
//! ```
//! use mclab::experiment::figure::draw;
//! use mclab::experiment::results::{Row, Table, Value};
//! use mclab::experiment::spec::Spec;
//! let spec = Spec::from_toml_str(r#"
//!     name = "f"
//!     title = "F"
//!     question = "?"
//!     seed = 1
//!     [[sweep]]
//!     case = "power"
//!     estimators = "uniform"
//!     samples = [10, 100]
//!     [[figure]]
//!     name = "rmse"
//!     x = "samples"
//!     y = "variance"
//!     x_log = true
//!     y_log = true
//!     fit = true
//! "#).unwrap();
//! let mut t = Table::default();
//! for n in [10.0, 100.0] {
//!     let mut r = Row::default();
//!     r.set("estimator", Value::Text("uniform".into()));
//!     r.set("samples", Value::Num(n));
//!     r.set("variance", Value::Num(1.0 / n));
//!     t.push(r);
//! }
//! let out = draw(&spec, &spec.figures[0], &t);
//! assert!((out.fits[0].1.slope + 1.0).abs() < 1e-12);
//! ```

use super::param_value::ParamValue;
use super::results::{PowerFit, Table, aggregate_rmse, fit_power_law};
use super::spec::{Figure, Spec};
use super::theory::{Theory, rel_variance, slope_minus_half};
use crate::plot::{Chart, Series, Style};

/// A drawn figure: the chart and the fitted slope of each curve that has one.
#[derive(Debug, Clone)]
pub struct DrawnFigure {
    /// The chart (render with [`Chart::to_svg`]).
    pub chart: Chart,
    /// `(curve label, fit)` for each curve fitted.
    pub fits: Vec<(String, PowerFit)>,
    /// The rows plotted (after filtering and aggregation).
    pub table: Table,
}

/// The columns identifying a cell up to its repetition: the aggregation keys for `rmse`.
pub fn cell_keys(spec: &Spec) -> Vec<String> {
    let mut keys = vec!["sweep".to_string(), "case".to_string()];
    for s in &spec.sweeps {
        for p in &s.params {
            if !keys.contains(&p.name) {
                keys.push(p.name.clone());
            }
        }
    }
    keys.extend(["estimator", "points", "samples"].map(String::from));
    keys
}

/// Formats a fit as `slope −0.50 [−0.52, −0.48]`.
pub fn fit_text(f: &PowerFit) -> String {
    match f.slope_ci {
        Some((lo, hi)) => format!("slope {:.3} [{:.3}, {:.3}]", f.slope, lo, hi),
        None => format!("slope {:.3} (2 points, no interval)", f.slope),
    }
}

/// Draws `fig` from `table` (the experiment's rows).
pub fn draw(spec: &Spec, fig: &Figure, table: &Table) -> DrawnFigure {
    let mut t = table.clone();
    for (col, val) in &fig.filter {
        t = t.filter(col, val);
    }
    if fig.y.starts_with("rmse") || fig.y == "rel_rmse" {
        t = aggregate_rmse(&t, &cell_keys(spec));
    }
    let label_of = |r: &super::results::Row| {
        fig.group
            .iter()
            .map(|g| r.text(g))
            .collect::<Vec<_>>()
            .join(" · ")
    };
    let mut groups: Vec<String> = Vec::new();
    for r in &t.rows {
        let l = label_of(r);
        if !groups.contains(&l) {
            groups.push(l);
        }
    }
    let mut series = Vec::new();
    let mut fits = Vec::new();
    for (gi, g) in groups.iter().enumerate() {
        let mut rows: Vec<&super::results::Row> =
            t.rows.iter().filter(|r| label_of(r) == *g).collect();
        rows.sort_by(|a, b| {
            let (x, y) = (a.num(&fig.x), b.num(&fig.x));
            x.partial_cmp(&y).unwrap_or(std::cmp::Ordering::Equal)
        });
        let mut s = Series::new(g.clone(), gi);
        for r in &rows {
            let (Some(x), Some(y)) = (r.num(&fig.x), r.num(&fig.y)) else {
                continue;
            };
            let err = if fig.error_bars {
                match (
                    r.num(&format!("{}_lo", fig.y)),
                    r.num(&format!("{}_hi", fig.y)),
                ) {
                    (Some(lo), Some(hi)) => Some((lo, hi)),
                    _ => None,
                }
            } else {
                None
            };
            s.push(x, y, err);
        }
        if fig.fit {
            let lo = fig.fit_x_min.unwrap_or(f64::NEG_INFINITY);
            let hi = fig.fit_x_max.unwrap_or(f64::INFINITY);
            let (xs, ys): (Vec<f64>, Vec<f64>) = s
                .points
                .iter()
                .copied()
                .filter(|&(x, _)| lo <= x && x <= hi)
                .unzip();
            if let Some(f) = fit_power_law(&xs, &ys) {
                s.label = format!("{g}: {}", fit_text(&f));
                fits.push((g.clone(), f));
            }
        }
        let theory = match fig.theory {
            Some(Theory::RelVariance) => rows
                .iter()
                .map(|r| {
                    let x = r.num(&fig.x)?;
                    let params: Vec<(String, ParamValue)> = spec
                        .sweeps
                        .get(r.num("sweep")? as usize)?
                        .params
                        .iter()
                        .filter_map(|p| {
                            let v = r.get(&p.name)?;
                            Some((
                                p.name.clone(),
                                match v.as_f64() {
                                    Some(x) => ParamValue::Num(x),
                                    None => ParamValue::Text(v.text()),
                                },
                            ))
                        })
                        .collect();
                    let y = rel_variance(&r.text("case"), &params, &r.text("estimator"))?;
                    Some((x, y))
                })
                .collect::<Option<Vec<_>>>(),
            Some(Theory::SlopeMinusHalf) if gi == 0 => slope_minus_half(&s.points),
            _ => None,
        };
        let has_points = !s.points.is_empty();
        series.push(s);
        if let Some(pts) = theory.filter(|p| has_points && !p.is_empty()) {
            let mut th = Series::new(
                match fig.theory {
                    Some(Theory::SlopeMinusHalf) => format!(
                        "∝ {}^(−1/2) through the first point",
                        short_label(&fig.x_label)
                    ),
                    _ => format!("{g}: exact"),
                },
                gi,
            );
            th.style = Style::Theory;
            for (x, y) in pts {
                th.push(x, y, None);
            }
            series.push(th);
        }
    }
    DrawnFigure {
        chart: Chart {
            title: fig.title.clone(),
            x_label: fig.x_label.clone(),
            y_label: fig.y_label.clone(),
            x_log: fig.x_log,
            y_log: fig.y_log,
            series,
        },
        fits,
        table: t,
    }
}

fn short_label(label: &str) -> String {
    label.split_whitespace().next().unwrap_or("x").to_string()
}
