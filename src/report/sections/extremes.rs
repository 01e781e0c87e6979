//! Section 8, numerical extremes (`extremes`): tiny and huge lights, grazing receivers,
//! far lights — whether any number is non-finite, and the verdicts — drawn as the relative
//! error `|estimate/exact − 1|` against the light's radius/distance (log axes, one colour
//! per estimator, unreliable points hollow, exact zeros on the bottom edge) beside the
//! table of every estimate; and every catalog warp at the corners of its input
//! ([`crate::report::warp_edges`]).

use super::columns::{Column, add_columns_table, number, text};
use super::experiment::Experiment;
use crate::experiment::figure::palette_index;
use crate::experiment::results::Value;
use crate::plot::{Chart, Mark, Series, short_number};
use crate::report::Runs;
use crate::report::page::Section;
use crate::report::rows::{EstimateRow, Rows};
use crate::report::warp_edges::{EdgeSample, corners};
use crate::stats::mean_test::Verdict;
use std::path::Path;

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

/// The section; its figures are written into `dir/extremes/`.
pub fn section(runs: &Runs, dir: &Path) -> Section {
    let exp = Experiment::of(runs, NAME);
    let f = exp.rows().map(findings);
    let figures = f
        .as_ref()
        .map(|f| write_figures(f, &dir.join(NAME)))
        .unwrap_or_default();
    render(&exp, f.as_ref(), &figures, runs.warp_edges.as_ref())
}

/// A figure of relative error against the light's size: its file (relative to the report
/// folder) and caption.
#[derive(Debug, Clone, PartialEq)]
pub struct ErrorFigure {
    /// `extremes/NAME.svg`.
    pub file: String,
    /// The caption.
    pub caption: String,
}

/// The light's distance from the receiver, from its `center` parameter (`x,y,z`).
fn distance(e: &EstimateRow) -> Option<f64> {
    let Some(Value::Text(c)) = &e.params.center else {
        return None;
    };
    let v: Vec<f64> = c
        .split(',')
        .map(|t| t.trim().parse().ok())
        .collect::<Option<_>>()?;
    (v.len() == 3).then(|| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt())
}

/// The relative error `|mean/exact − 1|` of a row, with the interval `± 1.96·s.e./|exact|`
/// (the standard error `√(variance/N)`) where the row has a variance.
pub fn relative_error(e: &EstimateRow) -> Option<(f64, Option<(f64, f64)>)> {
    let (mean, exact) = (e.mean?, e.exact?);
    if exact == 0.0 || !exact.is_finite() {
        return None;
    }
    let r = (mean / exact - 1.0).abs();
    let ci = e.variance.filter(|v| v.is_finite() && *v >= 0.0).map(|v| {
        let h = 1.96 * (v / e.samples.max(1) as f64).sqrt() / exact.abs();
        (r - h, r + h)
    });
    Some((r, ci))
}

/// The chart of `case`'s rows swept in radius (receiver normal at its default): one curve
/// per estimator in its fixed colour, `x = radius/distance`, unreliable points hollow.
pub fn error_chart(f: &Findings, case: &str) -> Option<Chart> {
    let mut series: Vec<Series> = Vec::new();
    for e in &f.estimates {
        if e.case != case || e.params.receiver_normal.is_some() {
            continue;
        }
        let (Some(radius), Some(d)) = (
            e.params.radius.as_ref().and_then(Value::as_f64),
            distance(e),
        ) else {
            continue;
        };
        let Some((r, ci)) = relative_error(e) else {
            continue;
        };
        let k = match series.iter().position(|s| s.label == e.estimator) {
            Some(k) => k,
            None => {
                let c = palette_index(&e.estimator, series.len());
                series.push(Series::new(e.estimator.clone(), c));
                series.len() - 1
            }
        };
        let mark = if e.verdict == Some(Verdict::Unreliable) {
            Mark::Hollow
        } else {
            Mark::Filled
        };
        series[k].push_marked(radius / d, r, ci, mark);
    }
    if series.is_empty() {
        return None;
    }
    Some(Chart {
        title: format!("{case} light: relative error against its size"),
        x_label: "radius / distance".into(),
        y_label: "|estimate/exact − 1|".into(),
        x_log: true,
        y_log: true,
        series,
        notes: vec![
            "bars: ± 1.96 standard errors / exact (from the point up where the interval \
             reaches 0); hollow: verdict unreliable (reasons in the table)"
                .into(),
        ],
    })
}

/// Draws the disk's and the sphere's figure into `dir` (the experiment's folder).
pub fn write_figures(f: &Findings, dir: &Path) -> Vec<ErrorFigure> {
    let mut out = Vec::new();
    for (case, what) in [
        (
            "disk",
            "a disk light facing the receiver at distance 1, radius 1e-7 to 1e4",
        ),
        (
            "sphere",
            "a sphere light at distance 1e6, radius 0.1 to 1e5",
        ),
    ] {
        let Some(chart) = error_chart(f, case) else {
            continue;
        };
        let name = format!("relative-error-{case}.svg");
        if crate::output::write_atomic(&dir.join(&name), chart.to_svg(900, 560).as_bytes()).is_ok()
        {
            out.push(ErrorFigure {
                file: format!("{NAME}/{name}"),
                caption: format!(
                    "Relative error of every estimator against the light's radius/distance \
                     ({what}), log axes."
                ),
            });
        }
    }
    out
}

/// A comma-separated vector with each component short ([`short_number`]).
fn short_vector(v: &Option<Value>) -> Option<Value> {
    match v {
        Some(Value::Text(t)) => Some(Value::Text(
            t.split(',')
                .map(|c| c.trim().parse::<f64>().map_or(c.to_string(), short_number))
                .collect::<Vec<_>>()
                .join(", "),
        )),
        other => other.clone(),
    }
}

const COLUMNS: [Column<EstimateRow>; 10] = [
    ("case", |e| text(&e.case)),
    ("radius", |e| e.params.radius.clone()),
    ("center", |e| short_vector(&e.params.center)),
    ("receiver_normal", |e| {
        short_vector(&e.params.receiver_normal)
    }),
    ("estimator", |e| text(&e.estimator)),
    ("exact", |e| number(e.exact)),
    ("mean", |e| number(e.mean)),
    ("|rel error|", |e| number(relative_error(e).map(|r| r.0))),
    ("z", |e| number(e.z)),
    ("verdict (reasons)", |e| {
        e.verdict.map(|v| {
            Value::Text(match (&e.reasons, v) {
                (Some(r), Verdict::Unreliable) if !r.is_empty() => format!("{}: {r}", v.name()),
                _ => v.name().to_string(),
            })
        })
    }),
];

/// The section's HTML from the experiment's state, its findings and figures where it ran,
/// and the warps at the edges of their input.
pub fn render(
    exp: &Experiment<'_>,
    f: Option<&Findings>,
    figures: &[ErrorFigure],
    edges: Result<&Vec<EdgeSample>, &String>,
) -> Section {
    let mut sec = Section::new(
        "extremes",
        "Numerical extremes",
        "At radius 1e-7 to 1e4 of the distance, grazing receivers of 89.99° and lights at \
         1e6: any NaN or Inf, and are the exact values right? And every warp at u = 0 and \
         u = 1 − 2⁻⁵³?",
    );
    if exp.render(&mut sec)
        && let Some(f) = f
    {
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
        for fig in figures {
            sec.figure(&fig.file, &fig.caption);
        }
        sec.html(&format!(
            "<details><summary>Every estimate ({} rows)</summary>\n",
            f.estimates.len()
        ));
        add_columns_table(&mut sec, &f.estimates.iter().collect::<Vec<_>>(), &COLUMNS);
        sec.html("</details>\n");
    }
    edges_table(&mut sec, edges);
    sec
}

/// The warps at `u ∈ {0, 1 − 2⁻⁵³}` per coordinate: a row per warp, a column per corner
/// (the returned pdf, or what fails), and every sample in full in `warp-edges.csv`.
fn edges_table(sec: &mut Section, edges: Result<&Vec<EdgeSample>, &String>) {
    sec.html("<h3>Every warp at the edges of its input</h3>\n");
    let edges = match edges {
        Ok(e) => e,
        Err(why) => {
            sec.not_measured("the warps at u = 0 and u = 1 − 2⁻⁵³", why);
            return;
        }
    };
    let corner = |u: f64| if u == 0.0 { "0" } else { "1⁻" };
    let mut warps: Vec<&str> = Vec::new();
    for e in edges {
        if !warps.contains(&e.warp.as_str()) {
            warps.push(&e.warp);
        }
    }
    let bad = edges.iter().filter(|e| !e.ok()).count();
    sec.answer(&format!(
        "{} of {} samples of {} warps at the corners of their input (every coordinate of u \
         at 0 or at 1⁻ = 1 − 2⁻⁵³) are finite, inside the support, with a finite pdf > 0.",
        edges.len() - bad,
        edges.len(),
        warps.len()
    ));
    let mut header = vec!["warp".to_string()];
    for u in corners(2) {
        header.push(format!("u = ({}, {})", corner(u.x), corner(u.y)));
    }
    header.push("all finite, inside, pdf > 0".into());
    let rows: Vec<Vec<String>> = warps
        .iter()
        .map(|w| {
            let mine: Vec<&EdgeSample> = edges.iter().filter(|e| e.warp == *w).collect();
            let mut row = vec![w.to_string()];
            let cell = |e: &EdgeSample| {
                if e.ok() {
                    format!("pdf {}", short_number(e.pdf))
                } else {
                    e.problems()
                }
            };
            if mine.first().is_some_and(|e| e.u_dims == 1) {
                // 1D: u₀ only, shown in the (u₀, 0) columns.
                for u in corners(2) {
                    row.push(
                        mine.iter()
                            .find(|e| e.u.x == u.x && u.y == 0.0)
                            .map_or("—".to_string(), |e| cell(e)),
                    );
                }
            } else {
                for u in corners(2) {
                    row.push(
                        mine.iter()
                            .find(|e| e.u == u)
                            .map_or("—".to_string(), |e| cell(e)),
                    );
                }
            }
            row.push(
                if mine.iter().all(|e| e.ok()) {
                    "yes"
                } else {
                    "NO"
                }
                .into(),
            );
            row
        })
        .collect();
    sec.table(&header, &rows);
    let full_header: Vec<String> = [
        "warp",
        "u0",
        "u1",
        "x",
        "y",
        "z",
        "pdf",
        "pdf_at_x",
        "finite",
        "inside",
        "pdf_positive",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let full: Vec<Vec<String>> = edges
        .iter()
        .map(|e| {
            vec![
                e.warp.clone(),
                format!("{:?}", e.u.x),
                if e.u_dims == 2 {
                    format!("{:?}", e.u.y)
                } else {
                    String::new()
                },
                format!("{:?}", e.x.x),
                format!("{:?}", e.x.y),
                format!("{:?}", e.x.z),
                format!("{:?}", e.pdf),
                format!("{:?}", e.pdf_at_x),
                e.finite().to_string(),
                e.inside().to_string(),
                e.pdf_positive().to_string(),
            ]
        })
        .collect();
    let path = "tables/warp-edges.csv".to_string();
    sec.html(&format!(
        "<p class=\"csv\">Every sample in full (round-trip digits): <a href=\"{path}\">{path}</a></p>\n"
    ));
    sec.files
        .push((path, crate::report::page::csv(&full_header, &full)));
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

    fn disk(estimator: &str, radius: f64, mean: f64, verdict: Verdict) -> EstimateRow {
        EstimateRow {
            case: "disk".into(),
            estimator: estimator.into(),
            samples: 100,
            params: crate::report::rows::CaseParams {
                radius: Some(Value::Num(radius)),
                center: Some(Value::Text("0,0,2".into())),
                ..Default::default()
            },
            exact: Some(2.0),
            mean: Some(mean),
            variance: Some(4.0),
            verdict: Some(verdict),
            reasons: (verdict == Verdict::Unreliable).then(|| "3 hits of 100".to_string()),
            ..EstimateRow::default()
        }
    }

    #[test]
    fn the_error_figure_draws_relative_error_against_radius_over_distance() {
        let grazing = EstimateRow {
            params: crate::report::rows::CaseParams {
                receiver_normal: Some(Value::Text("1,0,0".into())),
                ..disk("light-area", 0.5, 2.0, Verdict::Consistent).params
            },
            ..disk("light-area", 0.5, 2.0, Verdict::Consistent)
        };
        let f = Findings {
            estimates: vec![
                disk("light-area", 0.5, 2.5, Verdict::Consistent),
                disk("light-area", 1.0, 2.0, Verdict::Consistent),
                disk("uniform-hemisphere", 0.5, 1.0, Verdict::Unreliable),
                grazing,
            ],
            rows: 4,
            non_finite: 0,
            verdicts: vec![],
        };
        let c = error_chart(&f, "disk").expect("a chart");
        assert!(c.x_log && c.y_log);
        assert_eq!(
            c.series.len(),
            2,
            "the grazing row is not on the radius sweep"
        );
        let light = &c.series[0];
        // x = radius/distance = 0.5/2; |2.5/2 − 1| = 0.25, s.e. √(4/100)/2 = 0.1.
        assert_eq!(light.points, [(0.25, 0.25), (0.5, 0.0)]);
        let (lo, hi) = light.errors[0].unwrap();
        assert!((lo - (0.25 - 0.196)).abs() < 1e-15 && (hi - (0.25 + 0.196)).abs() < 1e-15);
        assert_eq!(light.color, palette_index("light-area", 99));
        let hemi = &c.series[1];
        assert_eq!((hemi.marks[0], hemi.errors[0]), (Mark::Hollow, None));
        assert!(error_chart(&f, "sphere").is_none());
    }

    #[test]
    fn the_table_gives_unreliable_with_its_reasons_and_short_vectors() {
        let e = disk("uniform-hemisphere", 0.5, 1.0, Verdict::Unreliable);
        assert_eq!(
            (COLUMNS[9].1)(&e),
            Some(Value::Text("unreliable: 3 hits of 100".into()))
        );
        let long = Some(Value::Text(
            "0.9999999847691292,0,0.00017453292431333682".into(),
        ));
        assert_eq!(
            short_vector(&long),
            Some(Value::Text("1, 0, 1.75e-4".into()))
        );
    }
}
