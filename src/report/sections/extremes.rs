//! Section 8, numerical extremes (`extremes`): tiny and huge lights, grazing receivers,
//! far lights — whether any number is non-finite, and the verdicts.

use super::columns::{Column, columns_table, number, text};
use super::experiment::Experiment;
use crate::experiment::results::Value;
use crate::report::Runs;
use crate::report::page::Section;
use crate::report::rows::{EstimateRow, Rows};
use crate::stats::mean_test::Verdict;

/// The experiment.
pub const NAME: &str = "extremes";

/// What the section shows.
#[derive(Debug, Clone, PartialEq)]
pub struct Findings {
    /// The estimates (a table row each).
    pub estimates: Vec<EstimateRow>,
    /// Rows of the run (estimates or not).
    pub rows: usize,
    /// Non-finite numbers anywhere in the results.
    pub non_finite: usize,
    /// The distinct verdicts, in first-seen order (`None`: a row without one).
    pub verdicts: Vec<Option<Verdict>>,
}

/// The findings from the run's rows.
pub fn findings(rows: &Rows) -> Findings {
    let mut verdicts = Vec::new();
    for e in rows.estimates() {
        if !verdicts.contains(&e.verdict) {
            verdicts.push(e.verdict);
        }
    }
    Findings {
        estimates: rows.estimates().cloned().collect(),
        rows: rows.rows.len(),
        non_finite: rows.non_finite,
        verdicts,
    }
}

/// The section.
pub fn section(runs: &Runs) -> Section {
    let exp = Experiment::of(runs, NAME);
    let f = exp.rows().map(findings);
    render(&exp, f.as_ref())
}

const COLUMNS: [Column<EstimateRow>; 10] = [
    ("case", |e| text(&e.case)),
    ("radius", |e| e.params.radius.clone()),
    ("center", |e| e.params.center.clone()),
    ("receiver_normal", |e| e.params.receiver_normal.clone()),
    ("estimator", |e| text(&e.estimator)),
    ("exact", |e| number(e.exact)),
    ("mean", |e| number(e.mean)),
    ("rel_error", |e| number(e.rel_error)),
    ("z", |e| number(e.z)),
    ("verdict", |e| {
        e.verdict.map(|v| Value::Text(v.name().into()))
    }),
];

/// The section's HTML from the experiment's state and, where it ran, its findings.
pub fn render(exp: &Experiment<'_>, f: Option<&Findings>) -> Section {
    let mut sec = Section::new(
        "extremes",
        "Numerical extremes",
        "At radius 1e-7 to 1e4 of the distance, grazing receivers of 89.99° and lights at \
         1e6: any NaN or Inf, and are the exact values right?",
    );
    if !exp.render(&mut sec) {
        return sec;
    }
    let Some(f) = f else { return sec };
    sec.html(&columns_table(
        &f.estimates.iter().collect::<Vec<_>>(),
        &COLUMNS,
    ));
    let seen = if f.verdicts.iter().all(Option::is_none) {
        "none reported".to_string()
    } else {
        f.verdicts
            .iter()
            .map(|v| v.map_or("", |v| v.name()))
            .collect::<Vec<_>>()
            .join(", ")
    };
    sec.answer(&format!(
        "{} rows, {} non-finite numbers in the results; verdicts seen: {seen}.",
        f.rows, f.non_finite
    ));
    sec
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::rows::ResultRow;

    #[test]
    fn verdicts_are_listed_once_and_non_finite_numbers_counted() {
        let e = |v| {
            ResultRow::Estimate(EstimateRow {
                verdict: v,
                ..EstimateRow::default()
            })
        };
        let rows = Rows {
            rows: vec![
                e(Some(Verdict::Consistent)),
                e(Some(Verdict::Unreliable)),
                e(Some(Verdict::Consistent)),
            ],
            non_finite: 2,
        };
        let f = findings(&rows);
        assert_eq!(
            f.verdicts,
            [Some(Verdict::Consistent), Some(Verdict::Unreliable)]
        );
        assert_eq!((f.rows, f.non_finite), (3, 2));
    }
}
