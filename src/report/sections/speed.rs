//! Section 5, speed against accuracy (`speed-vs-accuracy`): the estimators ranked by
//! efficiency at their largest sample count, with the time each needs for 1 % relative
//! error.

use super::experiment::Experiment;
use crate::report::Runs;
use crate::report::page::{Section, num};
use crate::report::rows::{EstimateRow, Rows};
use std::cmp::Ordering;

/// The experiment.
pub const NAME: &str = "speed-vs-accuracy";

/// One estimator at its largest sample count.
#[derive(Debug, Clone, PartialEq)]
pub struct Ranked {
    /// The estimate.
    pub estimate: EstimateRow,
    /// Seconds to reach 1 % relative error: `N₁% = rel_variance/0.01²` samples at the
    /// measured cost per sample.
    pub time_to_1pct: Option<f64>,
}

/// What the section shows: the estimators, most efficient first.
#[derive(Debug, Clone, PartialEq)]
pub struct Findings {
    /// Most efficient first.
    pub ranked: Vec<Ranked>,
}

/// The findings from the run's rows: each estimator's estimate at its largest sample count
/// (the last such row), sorted by efficiency, highest first (estimates without one last).
pub fn findings(rows: &Rows) -> Findings {
    let mut names: Vec<&str> = Vec::new();
    for e in rows.estimates() {
        if !names.contains(&e.estimator.as_str()) {
            names.push(&e.estimator);
        }
    }
    let mut best: Vec<&EstimateRow> = names
        .iter()
        .filter_map(|name| {
            rows.estimates()
                .filter(|e| e.estimator == *name)
                .max_by_key(|e| e.samples)
        })
        .collect();
    let efficiency = |e: &EstimateRow| e.efficiency.unwrap_or(f64::NEG_INFINITY);
    best.sort_by(|a, b| {
        efficiency(b)
            .partial_cmp(&efficiency(a))
            .unwrap_or(Ordering::Equal)
    });
    Findings {
        ranked: best
            .into_iter()
            .map(|e| Ranked {
                time_to_1pct: match (e.rel_variance, e.ns_per_sample) {
                    (Some(rv), Some(ns)) if rv > 0.0 => Some(rv / 1e-4 * ns * 1e-9),
                    _ => None,
                },
                estimate: e.clone(),
            })
            .collect(),
    }
}

/// The section.
pub fn section(runs: &Runs) -> Section {
    let exp = Experiment::of(runs, NAME);
    let f = exp.rows().map(findings);
    render(&exp, f.as_ref())
}

/// The section's HTML from the experiment's state and, where it ran, its findings.
pub fn render(exp: &Experiment<'_>, f: Option<&Findings>) -> Section {
    let mut sec = Section::new(
        "speed",
        "Speed versus accuracy",
        "Which estimator reaches a given error soonest: RMSE against wall time, efficiency \
         ranking, and the time to 1 % relative error?",
    );
    if !exp.render(&mut sec) {
        return sec;
    }
    let Some(f) = f else { return sec };
    let rows: Vec<Vec<String>> = f
        .ranked
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let e = &r.estimate;
            vec![
                (i + 1).to_string(),
                e.estimator.clone(),
                num(e.efficiency),
                format!("[{}, {}]", num(e.efficiency_lo), num(e.efficiency_hi)),
                num(e.ns_per_sample),
                num(r.time_to_1pct),
            ]
        })
        .collect();
    sec.table(
        &[
            "rank".into(),
            "estimator".into(),
            "efficiency 1/(Var·t)".into(),
            "interval".into(),
            "ns per sample".into(),
            "time to 1 % relative error (s)".into(),
        ],
        &rows,
    );
    if let Some(r) = f.ranked.first() {
        sec.answer(&format!(
            "Most efficient at the largest sample count: {} (efficiency {}).",
            r.estimate.estimator,
            num(r.estimate.efficiency)
        ));
    }
    sec
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::rows::ResultRow;

    fn estimate(name: &str, samples: u64, efficiency: Option<f64>) -> ResultRow {
        ResultRow::Estimate(EstimateRow {
            estimator: name.into(),
            samples,
            efficiency,
            rel_variance: Some(0.5),
            ns_per_sample: Some(20.0),
            ..EstimateRow::default()
        })
    }

    #[test]
    fn largest_sample_count_of_each_estimator_ranked_by_efficiency() {
        let rows = Rows {
            rows: vec![
                estimate("light-area", 100, Some(9.0)),
                estimate("light-area", 1000, Some(2.0)),
                estimate("uniform-hemisphere", 1000, Some(5.0)),
                estimate("mis-balance", 1000, None),
            ],
            non_finite: 0,
        };
        let f = findings(&rows);
        let got: Vec<(&str, Option<f64>)> = f
            .ranked
            .iter()
            .map(|r| (r.estimate.estimator.as_str(), r.estimate.efficiency))
            .collect();
        assert_eq!(
            got,
            [
                ("uniform-hemisphere", Some(5.0)),
                ("light-area", Some(2.0)),
                ("mis-balance", None)
            ]
        );
        // 0.5/0.01² = 5000 samples at 20 ns.
        assert!((f.ranked[0].time_to_1pct.unwrap() - 1e-4).abs() < 1e-18);
    }
}
