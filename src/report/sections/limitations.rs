//! Section 9, the limitation the Path tracing lecture ends on (`limitations`): a caustic,
//! light reaching the floor only through a specular surface, seen by every integrator —
//! whose image mean falls short, and what its variance means then.

use super::columns::{Column, count, number, text, values_table};
use super::experiment::Experiment;
use super::gallery::Gallery;
use crate::experiment::results::Value;
use crate::report::Runs;
use crate::report::page::{Section, num};
use crate::report::rows::{RegionColumn, RenderRow, Rows, region_column};
use std::path::Path;

/// The experiment.
pub const NAME: &str = "limitations";

/// The integrator the others' means are compared with: MIS finds the light both ways.
pub const REFERENCE: &str = "mis";

/// One integrator's image mean against the reference's.
#[derive(Debug, Clone, PartialEq)]
pub struct AgainstReference {
    /// The integrator.
    pub integrator: String,
    /// Its image mean.
    pub mean: f64,
    /// `mean / reference mean − 1`.
    pub rel_difference: f64,
    /// Its mean per-sample variance.
    pub mean_sample_variance: Option<f64>,
}

/// What the section shows.
#[derive(Debug, Clone, PartialEq)]
pub struct Findings {
    /// The images.
    pub gallery: Gallery,
    /// The renders (a table row each).
    pub renders: Vec<RenderRow>,
    /// The spec's pixel regions (their mean and relative variance are table columns).
    pub regions: Vec<String>,
    /// Every render's mean against the reference's, where that is non-zero.
    pub against_reference: Option<Vec<AgainstReference>>,
}

/// Each render's mean against the [`REFERENCE`] render's (`None` without one, or when its
/// mean is zero or missing).
pub fn against_reference(renders: &[&RenderRow]) -> Option<Vec<AgainstReference>> {
    let m = renders
        .iter()
        .find(|r| r.integrator == REFERENCE)
        .and_then(|r| r.mean)
        .filter(|m| *m != 0.0)?;
    Some(
        renders
            .iter()
            .filter_map(|r| {
                Some(AgainstReference {
                    integrator: r.integrator.clone(),
                    mean: r.mean?,
                    rel_difference: r.mean? / m - 1.0,
                    mean_sample_variance: r.mean_sample_variance,
                })
            })
            .collect(),
    )
}

/// The findings from the run's rows; writes the gallery's shared-scale images in `dir`.
pub fn findings(rows: &Rows, dir: &Path) -> Findings {
    let renders: Vec<&RenderRow> = rows.renders().collect();
    let mut regions: Vec<String> = Vec::new();
    for r in &renders {
        for g in &r.regions {
            if !regions.contains(&g.name) {
                regions.push(g.name.clone());
            }
        }
    }
    Findings {
        gallery: Gallery::build(dir, NAME, &renders),
        against_reference: against_reference(&renders),
        renders: renders.into_iter().cloned().collect(),
        regions,
    }
}

/// The section.
pub fn section(runs: &Runs, dir: &Path) -> Section {
    let exp = Experiment::of(runs, NAME);
    let f = exp.rows().map(|r| findings(r, dir));
    render(&exp, f.as_ref())
}

const COLUMNS: [Column<RenderRow>; 5] = [
    ("estimator", |r| text(&r.integrator)),
    ("samples", |r| count(r.spp)),
    ("seconds", |r| number(r.seconds)),
    ("mean", |r| number(r.mean)),
    ("mean_sample_variance", |r| number(r.mean_sample_variance)),
];

/// The table: [`COLUMNS`], then each region's mean and relative variance.
fn renders_table(f: &Findings) -> String {
    let mut header: Vec<String> = COLUMNS.iter().map(|(h, _)| h.to_string()).collect();
    for region in &f.regions {
        for q in [RegionColumn::Mean, RegionColumn::RelVariance] {
            header.push(region_column(region, q));
        }
    }
    let cells: Vec<Vec<Option<Value>>> = f
        .renders
        .iter()
        .map(|r| {
            let mut c: Vec<Option<Value>> = COLUMNS.iter().map(|(_, value)| value(r)).collect();
            for g in &r.regions {
                c.push(number(g.mean));
                c.push(number(g.rel_variance));
            }
            c
        })
        .collect();
    values_table(&header, &cells)
}

/// The section's HTML from the experiment's state and, where it ran, its findings.
pub fn render(exp: &Experiment<'_>, f: Option<&Findings>) -> Section {
    let mut sec = Section::new(
        "limitations",
        "The lecture's limitations: caustics and hard-to-find paths",
        "How large is each estimator's variance where light arrives through a specular \
         surface (a caustic)?",
    );
    if !exp.render(&mut sec) {
        return sec;
    }
    let Some(f) = f else { return sec };
    f.gallery.render(&mut sec);
    sec.html(&renders_table(f));
    if let Some(parts) = &f.against_reference {
        let parts: Vec<String> = parts
            .iter()
            .map(|p| {
                format!(
                    "{} mean {} ({:+.1} % vs {REFERENCE}), per-sample variance {}",
                    p.integrator,
                    num(Some(p.mean)),
                    100.0 * p.rel_difference,
                    num(p.mean_sample_variance)
                )
            })
            .collect();
        sec.answer(&format!(
            "Image means against {REFERENCE}: {}. An integrator whose mean falls short of the \
             others is missing light it cannot sample (direct light sampling cannot find paths \
             through a specular surface); a low variance there is not accuracy.",
            parts.join("; ")
        ));
    }
    sec
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn means_are_compared_with_mis() {
        let r = |name: &str, mean: Option<f64>| RenderRow {
            integrator: name.into(),
            mean,
            ..RenderRow::default()
        };
        let rows = [r("light", Some(0.5)), r("mis", Some(0.8)), r("nee", None)];
        let got = against_reference(&rows.iter().collect::<Vec<_>>()).unwrap();
        let v: Vec<(&str, f64)> = got
            .iter()
            .map(|p| (p.integrator.as_str(), p.rel_difference))
            .collect();
        assert_eq!(v, [("light", 0.5 / 0.8 - 1.0), ("mis", 0.0)]);
        assert_eq!(
            against_reference(&rows[..1].iter().collect::<Vec<_>>()),
            None
        );
    }
}
