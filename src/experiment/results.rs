//! Results: rows of named values, derived columns, aggregation over repetitions, CSV, and
//! least-squares power-law fits.
//!
//! # Example
//!
//! ```
//! use mclab::experiment::results::{fit_power_law, Row, Table, Value};
//! let mut t = Table::default();
//! for n in [100.0, 400.0, 1600.0] {
//!     let mut r = Row::default();
//!     r.set("samples", Value::Num(n));
//!     r.set("rmse", Value::Num(1.0 / f64::sqrt(n)));
//!     t.push(r);
//! }
//! let fit = fit_power_law(&t.numbers("samples"), &t.numbers("rmse")).unwrap();
//! assert!((fit.slope + 0.5).abs() < 1e-12);
//! assert!(t.to_csv().starts_with("samples,rmse\n"));
//! ```

use crate::stats::mean_test::ZERO_VARIANCE_REL;
use std::fmt::Write as _;

/// One value of a row.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// A number (non-finite numbers are kept and written as `NaN`/`inf`, so a bug shows).
    Num(f64),
    /// A text.
    Text(String),
}

impl Value {
    /// The number, if this is one.
    pub fn as_f64(&self) -> Option<f64> {
        match self {
            Value::Num(x) => Some(*x),
            Value::Text(_) => None,
        }
    }

    /// The value as a CSV field or label: numbers in their shortest round-trip form,
    /// scientific below `1e-4` and from `1e15` in magnitude.
    pub fn text(&self) -> String {
        match self {
            Value::Num(x) => {
                let a = x.abs();
                if a != 0.0 && a.is_finite() && !(1e-4..1e15).contains(&a) {
                    format!("{x:e}")
                } else {
                    format!("{x}")
                }
            }
            Value::Text(s) => s.clone(),
        }
    }
}

/// The suffixes naming a vector column's components, in order.
pub const COMPONENTS: [&str; 3] = [".x", ".y", ".z"];

/// Component `K.x|y|z` of the three-number text column `K` of `row`.
fn vector_component(row: &Row, name: &str) -> Option<f64> {
    COMPONENTS.iter().enumerate().find_map(|(i, suffix)| {
        let Value::Text(t) = row.get(name.strip_suffix(suffix)?)? else {
            return None;
        };
        let parts: Vec<&str> = t.split(',').collect();
        (parts.len() == 3).then(|| parts[i].trim().parse().ok())?
    })
}

/// One result row: named values in insertion order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Row {
    values: Vec<(String, Value)>,
}

impl Row {
    /// Sets (or replaces) column `name`.
    pub fn set(&mut self, name: &str, value: Value) {
        match self.values.iter_mut().find(|(n, _)| n == name) {
            Some(slot) => slot.1 = value,
            None => self.values.push((name.to_string(), value)),
        }
    }

    /// The value of column `name`.
    pub fn get(&self, name: &str) -> Option<&Value> {
        self.values.iter().find(|(n, _)| n == name).map(|(_, v)| v)
    }

    /// The number in column `name` (`None` if missing or a text). A name `K.x`, `K.y` or
    /// `K.z` that is not a column itself reads that component of column `K` when `K` is a
    /// vector (`"1,0,0.5"`), so a figure can put one coordinate of a swept vector on an
    /// axis.
    pub fn num(&self, name: &str) -> Option<f64> {
        match self.get(name) {
            Some(v) => v.as_f64(),
            None => vector_component(self, name),
        }
    }

    /// The value of column `name` as text (`""` if missing).
    pub fn text(&self, name: &str) -> String {
        self.get(name).map(Value::text).unwrap_or_default()
    }

    /// The columns in insertion order.
    pub fn columns(&self) -> impl Iterator<Item = &(String, Value)> {
        self.values.iter()
    }

    /// A row from a JSON object (such as `estimate --json`'s): numbers and strings become
    /// columns, a two-number array `k` becomes `k_lo` and `k_hi`, a non-empty array of
    /// strings one text joined by `"; "` (a verdict's `reasons`), `null` is skipped, and
    /// nested objects are skipped unless `prefix_objects` (then `k.sub`).
    pub fn from_json(v: &serde_json::Value, prefix_objects: bool) -> Row {
        let mut row = Row::default();
        if let serde_json::Value::Object(map) = v {
            for (k, v) in map {
                add_json(&mut row, k, v, prefix_objects);
            }
        }
        row
    }
}

fn add_json(row: &mut Row, k: &str, v: &serde_json::Value, prefix_objects: bool) {
    use serde_json::Value as J;
    match v {
        // Integers beyond 2⁵³ (seeds) would lose digits as f64: keep them as text.
        J::Number(n) if n.as_u64().is_some_and(|i| i > 1 << 53) => {
            row.set(k, Value::Text(n.to_string()))
        }
        J::Number(n) => row.set(k, Value::Num(n.as_f64().unwrap_or(f64::NAN))),
        J::String(s) => row.set(k, Value::Text(s.clone())),
        J::Bool(b) => row.set(k, Value::Text(b.to_string())),
        J::Array(a) if a.len() == 2 && a.iter().all(J::is_number) => {
            row.set(
                &format!("{k}_lo"),
                Value::Num(a[0].as_f64().unwrap_or(f64::NAN)),
            );
            row.set(
                &format!("{k}_hi"),
                Value::Num(a[1].as_f64().unwrap_or(f64::NAN)),
            );
        }
        // A list of texts (a verdict's `reasons`) becomes one column, joined by "; ".
        J::Array(a) if !a.is_empty() && a.iter().all(J::is_string) => {
            let parts: Vec<&str> = a.iter().filter_map(J::as_str).collect();
            row.set(k, Value::Text(parts.join("; ")))
        }
        J::Object(m) if prefix_objects => {
            for (k2, v2) in m {
                add_json(row, &format!("{k}.{k2}"), v2, false);
            }
        }
        J::Object(m) if m.contains_key("lo") && m.contains_key("hi") => {
            for end in ["lo", "hi"] {
                if let Some(x) = m[end].as_f64() {
                    row.set(&format!("{k}_{end}"), Value::Num(x));
                }
            }
        }
        _ => {}
    }
}

/// A table: rows in cell order; columns are the union of the rows' in first-seen order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Table {
    /// The rows.
    pub rows: Vec<Row>,
}

impl Table {
    /// Appends a row.
    pub fn push(&mut self, row: Row) {
        self.rows.push(row);
    }

    /// The column names, in first-seen order.
    pub fn columns(&self) -> Vec<String> {
        let mut cols: Vec<String> = Vec::new();
        for r in &self.rows {
            for (n, _) in r.columns() {
                if !cols.iter().any(|c| c == n) {
                    cols.push(n.clone());
                }
            }
        }
        cols
    }

    /// The numbers of column `name` (rows without one give `NaN`).
    pub fn numbers(&self, name: &str) -> Vec<f64> {
        self.rows
            .iter()
            .map(|r| r.num(name).unwrap_or(f64::NAN))
            .collect()
    }

    /// The table as CSV: header first, one line per row; missing values are empty.
    pub fn to_csv(&self) -> String {
        let cols = self.columns();
        let mut s = cols
            .iter()
            .map(|c| csv_field(c))
            .collect::<Vec<_>>()
            .join(",");
        s.push('\n');
        for r in &self.rows {
            let line = cols
                .iter()
                .map(|c| r.get(c).map(|v| csv_field(&v.text())).unwrap_or_default())
                .collect::<Vec<_>>()
                .join(",");
            let _ = writeln!(s, "{line}");
        }
        s
    }

    /// The count of non-finite numbers in the table.
    pub fn non_finite(&self) -> usize {
        self.rows
            .iter()
            .flat_map(|r| r.columns())
            .filter(|(_, v)| matches!(v, Value::Num(x) if !x.is_finite()))
            .count()
    }

    /// Rows whose `column` reads `value` (as text).
    pub fn filter(&self, column: &str, value: &str) -> Table {
        Table {
            rows: self
                .rows
                .iter()
                .filter(|r| r.text(column) == value)
                .cloned()
                .collect(),
        }
    }

    /// The distinct texts of `column`, in first-seen order.
    pub fn distinct(&self, column: &str) -> Vec<String> {
        let mut out: Vec<String> = Vec::new();
        for r in &self.rows {
            let t = r.text(column);
            if !out.contains(&t) {
                out.push(t);
            }
        }
        out
    }
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// Adds derived columns where their inputs exist:
/// `rel_variance = variance/exact²` (relative variance per sample) with `rel_variance_lo`,
/// `rel_variance_hi` from `variance_ci_lo/hi` (`0` at rounding level, `≤ 10⁻²⁴`: zero
/// variance by the verdict's rule); `sq_error = (mean − exact)²`;
/// `abs_rel_error = |mean − exact|/|exact|`.
pub fn derive_columns(row: &mut Row) {
    let (Some(exact), Some(mean)) = (row.num("exact"), row.num("mean")) else {
        return;
    };
    row.set("sq_error", Value::Num((mean - exact) * (mean - exact)));
    if exact != 0.0 {
        row.set("abs_rel_error", Value::Num(((mean - exact) / exact).abs()));
        let e2 = exact * exact;
        for (from, to) in [
            ("variance", "rel_variance"),
            ("variance_ci_lo", "rel_variance_lo"),
            ("variance_ci_hi", "rel_variance_hi"),
        ] {
            if let Some(v) = row.num(from) {
                // A spread at rounding level (standard deviation ≤ 10⁻¹² of the value, the
                // verdict's zero-variance rule) is zero variance, not a number to plot.
                let rel = v / e2;
                let rel = if rel.abs() <= ZERO_VARIANCE_REL * ZERO_VARIANCE_REL {
                    0.0
                } else {
                    rel
                };
                row.set(to, Value::Num(rel));
            }
        }
    }
}

/// Aggregates rows over repetitions: rows agreeing on every column of `keys` form a group
/// (groups in first-seen order); each output row carries the keys, `repetitions`, `rmse`
/// `= √(mean sq_error)` with `rmse_lo/hi` (± 1.96 standard errors by the delta method,
/// `se(rmse) = se(mse)/(2 rmse)`), the mean of `seconds`, `rel_rmse = rmse/|exact|`, and
/// for independent points with a `theory_variance` the exact `theory_rmse =
/// √(theory_variance/samples)` (the RMSE of the mean of `N` independent samples).
pub fn aggregate_rmse(table: &Table, keys: &[String]) -> Table {
    let mut groups: Vec<(Vec<String>, Vec<&Row>)> = Vec::new();
    for r in &table.rows {
        let k: Vec<String> = keys.iter().map(|c| r.text(c)).collect();
        match groups.iter_mut().find(|(g, _)| *g == k) {
            Some((_, v)) => v.push(r),
            None => groups.push((k, vec![r])),
        }
    }
    let mut out = Table::default();
    for (k, rows) in groups {
        let mut row = Row::default();
        for (c, v) in keys.iter().zip(&k) {
            match rows[0].get(c) {
                Some(val) => row.set(c, val.clone()),
                None => row.set(c, Value::Text(v.clone())),
            }
        }
        let se: Vec<f64> = rows.iter().filter_map(|r| r.num("sq_error")).collect();
        row.set("repetitions", Value::Num(rows.len() as f64));
        if !se.is_empty() {
            let n = se.len() as f64;
            let mse = se.iter().sum::<f64>() / n;
            let rmse = mse.sqrt();
            row.set("rmse", Value::Num(rmse));
            if se.len() > 1 && rmse > 0.0 {
                let var = se.iter().map(|x| (x - mse) * (x - mse)).sum::<f64>() / (n - 1.0);
                let half = 1.96 * (var / n).sqrt() / (2.0 * rmse);
                row.set("rmse_lo", Value::Num((rmse - half).max(rmse * 1e-3)));
                row.set("rmse_hi", Value::Num(rmse + half));
            }
            if let Some(exact) = rows[0].num("exact")
                && exact != 0.0
            {
                row.set("rel_rmse", Value::Num(rmse / exact.abs()));
            }
        }
        if let (Some(v), Some(n)) = (rows[0].num("theory_variance"), rows[0].num("samples"))
            && rows[0].text("points") == "independent"
            && n > 0.0
        {
            row.set("theory_rmse", Value::Num((v / n).sqrt()));
        }
        let secs: Vec<f64> = rows.iter().filter_map(|r| r.num("seconds")).collect();
        if !secs.is_empty() {
            row.set(
                "seconds",
                Value::Num(secs.iter().sum::<f64>() / secs.len() as f64),
            );
        }
        out.push(row);
    }
    out
}

/// A least-squares fit of `ln y = intercept + slope · ln x`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PowerFit {
    /// The exponent.
    pub slope: f64,
    /// The 95 % confidence interval of the slope (Student's t with `n − 2` degrees of
    /// freedom; `None` with fewer than three points).
    pub slope_ci: Option<(f64, f64)>,
    /// `ln C` in `y = C·x^slope`.
    pub intercept: f64,
    /// The number of points used (positive, finite `x` and `y`).
    pub n: usize,
}

/// Fits `y = C·x^slope` by ordinary least squares on `(ln x, ln y)`, using only points with
/// positive finite coordinates; `None` with fewer than two such points or constant `x`.
///
/// The slope interval is `slope ± t₀.₉₇₅(n − 2)·s/√Sxx` with `s²` the residual variance,
/// the textbook OLS interval; it assumes independent, equal-variance residuals in log space.
pub fn fit_power_law(xs: &[f64], ys: &[f64]) -> Option<PowerFit> {
    let pts: Vec<(f64, f64)> = xs
        .iter()
        .zip(ys)
        .filter(|(x, y)| x.is_finite() && y.is_finite() && **x > 0.0 && **y > 0.0)
        .map(|(x, y)| (x.ln(), y.ln()))
        .collect();
    let n = pts.len();
    if n < 2 {
        return None;
    }
    let mx = pts.iter().map(|p| p.0).sum::<f64>() / n as f64;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / n as f64;
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx) * (p.0 - mx)).sum();
    if sxx.is_nan() || sxx <= 0.0 {
        return None;
    }
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let slope = sxy / sxx;
    let intercept = my - slope * mx;
    let slope_ci = (n > 2).then(|| {
        let rss: f64 = pts
            .iter()
            .map(|p| {
                let r = p.1 - intercept - slope * p.0;
                r * r
            })
            .sum();
        let se = (rss / (n - 2) as f64 / sxx).sqrt();
        let t = t_quantile_975((n - 2) as f64);
        (slope - t * se, slope + t * se)
    });
    Some(PowerFit {
        slope,
        slope_ci,
        intercept,
        n,
    })
}

/// Fits `y = C·x^slope` by weighted least squares on `(ln x, ln y)` with the standard
/// error `σᵢ` of each `ln yᵢ` known (from the points' intervals), using only points with
/// positive finite coordinates and `σᵢ > 0`; `None` with fewer than two such points or
/// constant `x`.
///
/// The slope interval is `slope ± 1.96·√(1/Sxx_w)·max(1, √(χ²/(n − 2)))` with
/// `Sxx_w = Σ wᵢ(ln xᵢ − x̄_w)²`, `wᵢ = 1/σᵢ²`: the interval the points' own errors give,
/// widened by the Birge ratio when the residuals scatter more than those errors say
/// (Bevington and Robinson 2003, *Data Reduction and Error Analysis*, §6.4). Unlike the
/// OLS interval of [`fit_power_law`] it does not shrink when a few noisy points happen to
/// lie on a line.
pub fn fit_power_law_weighted(xs: &[f64], ys: &[f64], sigmas: &[f64]) -> Option<PowerFit> {
    let pts: Vec<(f64, f64, f64)> = xs
        .iter()
        .zip(ys)
        .zip(sigmas)
        .filter(|((x, y), s)| {
            x.is_finite() && y.is_finite() && **x > 0.0 && **y > 0.0 && s.is_finite() && **s > 0.0
        })
        .map(|((x, y), s)| (x.ln(), y.ln(), 1.0 / (s * s)))
        .collect();
    let n = pts.len();
    if n < 2 {
        return None;
    }
    let sw: f64 = pts.iter().map(|p| p.2).sum();
    let mx = pts.iter().map(|p| p.2 * p.0).sum::<f64>() / sw;
    let my = pts.iter().map(|p| p.2 * p.1).sum::<f64>() / sw;
    let sxx: f64 = pts.iter().map(|p| p.2 * (p.0 - mx) * (p.0 - mx)).sum();
    if sxx.is_nan() || sxx <= 0.0 {
        return None;
    }
    let sxy: f64 = pts.iter().map(|p| p.2 * (p.0 - mx) * (p.1 - my)).sum();
    let slope = sxy / sxx;
    let intercept = my - slope * mx;
    let chi2: f64 = pts
        .iter()
        .map(|p| {
            let r = p.1 - intercept - slope * p.0;
            p.2 * r * r
        })
        .sum();
    let birge = if n > 2 {
        (chi2 / (n - 2) as f64).sqrt().max(1.0)
    } else {
        1.0
    };
    let half = 1.959_963_984_540_054 * birge / sxx.sqrt();
    Some(PowerFit {
        slope,
        slope_ci: Some((slope - half, slope + half)),
        intercept,
        n,
    })
}

fn t_quantile_975(dof: f64) -> f64 {
    use statrs::distribution::{ContinuousCDF, StudentsT};
    StudentsT::new(0.0, 1.0, dof)
        .map(|t| t.inverse_cdf(0.975))
        .unwrap_or(f64::INFINITY)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_quotes_texts_with_commas_and_fills_missing() {
        let mut t = Table::default();
        let mut a = Row::default();
        a.set("center", Value::Text("0,0,1".into()));
        a.set("x", Value::Num(0.5));
        let mut b = Row::default();
        b.set("x", Value::Num(1.0));
        b.set("y", Value::Num(2.0));
        t.push(a);
        t.push(b);
        assert_eq!(t.to_csv(), "center,x,y\n\"0,0,1\",0.5,\n,1,2\n");
    }

    #[test]
    fn a_vector_columns_components_read_as_numbers() {
        let mut a = Row::default();
        a.set("center", Value::Text("1,0,-0.45".into()));
        a.set("light.radius", Value::Num(0.5));
        assert_eq!(a.num("center.x"), Some(1.0));
        assert_eq!(a.num("center.z"), Some(-0.45));
        assert_eq!(a.num("center"), None);
        assert_eq!(a.num("center.w"), None);
        assert_eq!(a.num("light.radius"), Some(0.5));
        a.set("pair", Value::Text("1,2".into()));
        assert_eq!(a.num("pair.x"), None);
    }

    #[test]
    fn exact_power_law_is_recovered_with_a_tight_interval() {
        let xs: Vec<f64> = (0..10).map(|i| 10f64.powi(i)).collect();
        let ys: Vec<f64> = xs.iter().map(|x| 3.0 * x.powf(-2.0)).collect();
        let f = fit_power_law(&xs, &ys).unwrap();
        assert!((f.slope + 2.0).abs() < 1e-12);
        assert!((f.intercept - 3f64.ln()).abs() < 1e-10);
        let (lo, hi) = f.slope_ci.unwrap();
        assert!(lo <= f.slope && f.slope <= hi && hi - lo < 1e-9);
    }

    #[test]
    fn noisy_fit_interval_covers_the_true_slope() {
        // Deterministic "noise": alternating ±10 % about y = x^0.5.
        let xs: Vec<f64> = (1..=12).map(|i| i as f64).collect();
        let ys: Vec<f64> = xs
            .iter()
            .enumerate()
            .map(|(i, x)| x.sqrt() * if i % 2 == 0 { 1.1 } else { 0.9 })
            .collect();
        let f = fit_power_law(&xs, &ys).unwrap();
        let (lo, hi) = f.slope_ci.unwrap();
        assert!(lo < 0.5 && 0.5 < hi, "{lo} {hi}");
        assert!(hi - lo < 0.3);
    }

    /// The weighted interval comes from the points' errors: exact points on a line with
    /// 10 % errors give ±1.96·σ/√Sxx, however well they happen to line up; scatter beyond
    /// the errors widens it by the Birge ratio.
    #[test]
    fn weighted_fit_interval_follows_the_points_errors() {
        let xs = [1.0, std::f64::consts::E, std::f64::consts::E.powi(2)];
        let ys: Vec<f64> = xs.iter().map(|x| 2.0 * x * x).collect();
        let f = fit_power_law_weighted(&xs, &ys, &[0.1; 3]).unwrap();
        assert!((f.slope - 2.0).abs() < 1e-12);
        // ln x = 0, 1, 2: Sxx_w = 2/0.01 = 200.
        let (lo, hi) = f.slope_ci.unwrap();
        assert!((hi - lo - 2.0 * 1.959_963_984_540_054 / 200f64.sqrt()).abs() < 1e-12);
        let two = fit_power_law_weighted(&xs[..2], &ys[..2], &[0.1; 2]).unwrap();
        assert!(
            two.slope_ci.is_some(),
            "two points with known errors have an interval"
        );
        let bent = [ys[0], ys[1] * 1.5, ys[2]];
        let w = fit_power_law_weighted(&xs, &bent, &[0.1; 3]).unwrap();
        let (lo2, hi2) = w.slope_ci.unwrap();
        assert!(
            hi2 - lo2 > hi - lo,
            "scatter beyond the errors widens the interval"
        );
        assert!(fit_power_law_weighted(&xs, &ys, &[0.0; 3]).is_none());
    }

    #[test]
    fn fit_skips_non_positive_points_and_needs_two() {
        assert!(fit_power_law(&[1.0, 0.0], &[1.0, 1.0]).is_none());
        assert!(fit_power_law(&[1.0, 1.0], &[1.0, 2.0]).is_none());
        let f = fit_power_law(&[1.0, 2.0, -1.0], &[1.0, 4.0, 5.0]).unwrap();
        assert_eq!(f.n, 2);
        assert!(f.slope_ci.is_none());
    }

    #[test]
    fn rmse_aggregates_repetitions() {
        let mut t = Table::default();
        for (rep, err) in [(0, 1.0), (1, -3.0)] {
            let mut r = Row::default();
            r.set("samples", Value::Num(10.0));
            r.set("repetition", Value::Num(rep as f64));
            r.set("exact", Value::Num(2.0));
            r.set("mean", Value::Num(2.0 + err));
            derive_columns(&mut r);
            t.push(r);
        }
        for r in &mut t.rows {
            r.set("points", Value::Text("independent".into()));
            r.set("theory_variance", Value::Num(40.0));
        }
        let a = aggregate_rmse(&t, &["samples".to_string()]);
        assert_eq!(a.rows.len(), 1);
        assert_eq!(a.rows[0].num("theory_rmse"), Some(2.0));
        assert_eq!(a.rows[0].num("rmse"), Some(5f64.sqrt()));
        assert_eq!(a.rows[0].num("rel_rmse"), Some(5f64.sqrt() / 2.0));
    }

    #[test]
    fn json_rows_flatten_intervals() {
        let v: serde_json::Value = serde_json::from_str(
            r#"{"case":"disk","mean":1.5,"variance_ci":[0.1,0.2],"params":{"r":1},"x":null}"#,
        )
        .unwrap();
        let r = Row::from_json(&v, false);
        assert_eq!(r.text("case"), "disk");
        let seed: serde_json::Value =
            serde_json::from_str(r#"{"seed":7655830777820271617,"x":3e-11}"#).unwrap();
        let s = Row::from_json(&seed, false);
        assert_eq!(s.text("seed"), "7655830777820271617");
        assert_eq!(s.text("x"), "3e-11");
        assert_eq!(r.num("variance_ci_hi"), Some(0.2));
        assert!(r.get("params").is_none() && r.get("x").is_none());
        let v: serde_json::Value =
            serde_json::from_str(r#"{"reasons":["few hits","heavy tail"],"none":[]}"#).unwrap();
        let r = Row::from_json(&v, false);
        assert_eq!(r.text("reasons"), "few hits; heavy tail");
        assert!(r.get("none").is_none());
    }
}
