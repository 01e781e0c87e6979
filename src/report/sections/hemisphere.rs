//! Section 4, hemisphere sampling (`hemisphere-sampling`, and speeds measured in process):
//! cosine-weighted against uniform sampling case by case, Malley's method against
//! inversion (same density, speed), and MIS against its parts on the glossy scene.

use super::columns::{Column, add_columns_table, count, number, text};
use super::experiment::Experiment;
use super::gallery::Gallery;
use super::ranking::{Ranked, rank, ranking_text};
use crate::experiment::results::Value;
use crate::report::Runs;
use crate::report::page::{Section, num};
use crate::report::rows::{EstimateRow, RenderRow, Rows};
use crate::report::warp_speed::{INVERSION, MALLEY, WarpSpeed};
use crate::stats::efficiency::mean_ci;
use crate::stats::mean_test::Verdict;
use crate::stats::variance_ci::Interval;
use std::path::Path;

/// The experiment.
pub const NAME: &str = "hemisphere-sampling";

/// Relative variance per sample below which an estimate is exact up to rounding: samples
/// spread by less than 1000 ε relative to their mean.
pub const ROUNDING_REL_VARIANCE: f64 = (1000.0 * f64::EPSILON) * (1000.0 * f64::EPSILON);

const UNIFORM: &str = "uniform-hemisphere";
const COSINE: &str = "cosine-hemisphere";

/// Uniform against cosine-weighted sampling on one case.
#[derive(Debug, Clone, PartialEq)]
pub struct Gain {
    /// The case.
    pub case: String,
    /// Its `exponent`, as the spec gave it (empty where the case has none).
    pub exponent: String,
    /// The comparison.
    pub outcome: GainOutcome,
}

/// How uniform and cosine-weighted sampling compare on a case.
#[derive(Debug, Clone, PartialEq)]
pub enum GainOutcome {
    /// Both relative variances are at rounding level.
    BothExact,
    /// Uniform is exact, cosine-weighted is not (its relative variance and verdict).
    UniformExact {
        /// Cosine-weighted relative variance.
        cosine: f64,
        /// Its verdict.
        verdict: Option<Verdict>,
    },
    /// Cosine-weighted is exact, uniform is not.
    CosineExact {
        /// Uniform relative variance.
        uniform: f64,
    },
    /// Uniform relative variance / cosine-weighted.
    Ratio(f64),
}

/// MIS's per-sample variance against the better of its two techniques.
#[derive(Debug, Clone, PartialEq)]
pub struct MisVsParts {
    /// MIS's mean per-sample variance / the better part's.
    pub ratio: f64,
    /// The better part (`bsdf` or `light`).
    pub better: &'static str,
}

/// The glossy-scene renders.
#[derive(Debug, Clone, PartialEq)]
pub struct Renders {
    /// The images.
    pub gallery: Gallery,
    /// A table row each.
    pub rows: Vec<RenderRow>,
    /// Mean per-sample variance, lowest first.
    pub ranking: Vec<Ranked>,
    /// MIS against the better of bsdf and light sampling, where all three rendered.
    pub mis_vs_parts: Option<MisVsParts>,
}

/// What the experiment's rows show.
#[derive(Debug, Clone, PartialEq)]
pub struct Measured {
    /// The estimates (a table row each).
    pub estimates: Vec<EstimateRow>,
    /// Uniform against cosine-weighted, case by case.
    pub gains: Vec<Gain>,
    /// The renders, where there are any.
    pub renders: Option<Renders>,
}

/// Malley's method against inversion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MalleyVsInversion {
    /// Malley's method, ns per sample (median of the repeats).
    pub malley: f64,
    /// Inversion, ns per sample (median of the repeats).
    pub inversion: f64,
    /// Malley's time over inversion's: the geometric mean of the paired repeats' ratios
    /// (the repeats are interleaved, so each pair shares the machine's state).
    pub ratio: f64,
    /// Its 95 % interval: the Student t interval of the mean log ratio over the pairs
    /// (`n − 1` degrees of freedom; timing noise taken as log-normal), exponentiated;
    /// `None` with fewer than 5 repeats or a non-finite ratio.
    pub ratio_ci: Option<Interval>,
}

/// What the section shows.
#[derive(Debug, Clone)]
pub struct Findings<'a> {
    /// The warp speeds measured in process.
    pub speeds: &'a [WarpSpeed],
    /// Their seed.
    pub speed_seed: u64,
    /// Malley against inversion, where both were measured.
    pub malley_vs_inversion: Option<MalleyVsInversion>,
    /// The experiment.
    pub experiment: Experiment<'a>,
    /// Its findings, where it ran.
    pub measured: Option<Measured>,
}

/// Malley's method against inversion in `speeds`.
pub fn malley_vs_inversion(speeds: &[WarpSpeed]) -> Option<MalleyVsInversion> {
    let speed = |name: &str| speeds.iter().find(|w| w.warp == name);
    let (m, i) = (speed(MALLEY)?, speed(INVERSION)?);
    // The repeats are interleaved, so repeat k of each is a pair measured back to back.
    let logs: Vec<f64> = m
        .ns_replicates
        .iter()
        .zip(&i.ns_replicates)
        .map(|(a, b)| (a / b).ln())
        .collect();
    let mean = logs.iter().sum::<f64>() / logs.len().max(1) as f64;
    Some(MalleyVsInversion {
        malley: m.ns_per_sample,
        inversion: i.ns_per_sample,
        ratio: mean.exp(),
        ratio_ci: mean_ci(&logs, 0.95).map(|(_, ci)| Interval {
            lo: ci.lo.exp(),
            hi: ci.hi.exp(),
        }),
    })
}

/// Uniform against cosine-weighted sampling for every case both estimated.
pub fn gains(estimates: &[&EstimateRow]) -> Vec<Gain> {
    let exponent = |e: &EstimateRow| {
        e.params
            .exponent
            .as_ref()
            .map(Value::text)
            .unwrap_or_default()
    };
    let mut out = Vec::new();
    for u in estimates.iter().filter(|e| e.estimator == UNIFORM) {
        let twin = estimates
            .iter()
            .find(|c| c.estimator == COSINE && c.case == u.case && exponent(c) == exponent(u));
        let (Some(uv), Some(cv)) = (u.rel_variance, twin.and_then(|c| c.rel_variance)) else {
            continue;
        };
        let outcome = match (uv < ROUNDING_REL_VARIANCE, cv < ROUNDING_REL_VARIANCE) {
            (true, true) => GainOutcome::BothExact,
            (true, false) => GainOutcome::UniformExact {
                cosine: cv,
                verdict: twin.and_then(|t| t.verdict),
            },
            (false, true) => GainOutcome::CosineExact { uniform: uv },
            (false, false) => GainOutcome::Ratio(uv / cv),
        };
        out.push(Gain {
            case: u.case.clone(),
            exponent: exponent(u),
            outcome,
        });
    }
    out
}

/// MIS against the better of bsdf and light sampling among `renders`.
pub fn mis_vs_parts(renders: &[&RenderRow]) -> Option<MisVsParts> {
    let msv = |name: &str| {
        renders
            .iter()
            .find(|r| r.integrator == name)
            .and_then(|r| r.mean_sample_variance)
    };
    match (msv("mis"), msv("bsdf"), msv("light")) {
        (Some(m), Some(b), Some(l)) if b.min(l) > 0.0 => Some(MisVsParts {
            ratio: m / b.min(l),
            better: if b < l { "bsdf" } else { "light" },
        }),
        _ => None,
    }
}

/// What the run's rows show; writes the gallery's shared-scale images in `dir`.
pub fn measured(rows: &Rows, dir: &Path) -> Measured {
    let estimates: Vec<&EstimateRow> = rows.estimates().collect();
    let renders: Vec<&RenderRow> = rows.renders().collect();
    Measured {
        gains: gains(&estimates),
        estimates: estimates.into_iter().cloned().collect(),
        renders: (!renders.is_empty()).then(|| Renders {
            gallery: Gallery::build(dir, NAME, &renders),
            ranking: rank(renders.iter().copied(), |r| r.mean_sample_variance),
            mis_vs_parts: mis_vs_parts(&renders),
            rows: renders.into_iter().cloned().collect(),
        }),
    }
}

/// The section's findings from the runs; writes the gallery's shared-scale images in `dir`.
pub fn findings<'a>(runs: &'a Runs, dir: &Path) -> Findings<'a> {
    let experiment = Experiment::of(runs, NAME);
    let measured = experiment.rows().map(|r| measured(r, dir));
    Findings {
        speeds: &runs.warp_speeds,
        speed_seed: runs.warp_speed_seed,
        malley_vs_inversion: malley_vs_inversion(&runs.warp_speeds),
        experiment,
        measured,
    }
}

/// The section.
pub fn section(runs: &Runs, dir: &Path) -> Section {
    render(&findings(runs, dir))
}

const ESTIMATE_COLUMNS: [Column<EstimateRow>; 8] = [
    ("case", |e| text(&e.case)),
    ("exponent", |e| e.params.exponent.clone()),
    ("estimator", |e| text(&e.estimator)),
    ("samples", |e| count(e.samples)),
    ("rel_variance", |e| number(e.rel_variance)),
    ("ns_per_sample", |e| number(e.ns_per_sample)),
    ("efficiency", |e| number(e.efficiency)),
    ("verdict", |e| {
        e.verdict.map(|v| Value::Text(v.name().into()))
    }),
];

const RENDER_COLUMNS: [Column<RenderRow>; 5] = [
    ("estimator", |r| text(&r.integrator)),
    ("samples", |r| count(r.spp)),
    ("seconds", |r| number(r.seconds)),
    ("mean", |r| number(r.mean)),
    ("mean_sample_variance", |r| number(r.mean_sample_variance)),
];

/// The section's HTML from its findings.
pub fn render(f: &Findings<'_>) -> Section {
    let mut sec = Section::new(
        "hemisphere",
        "Uniform vs cosine hemisphere; Malley vs inversion; MIS vs its parts",
        "How much does cosine-weighted sampling gain over uniform, do Malley's method and \
         inversion (same density) differ in speed, and is MIS better than its parts?",
    );
    if !f.speeds.is_empty() {
        speeds(&mut sec, f);
    }
    if !f.experiment.render(&mut sec) {
        return sec;
    }
    let Some(m) = &f.measured else { return sec };
    add_columns_table(
        &mut sec,
        &m.estimates.iter().collect::<Vec<_>>(),
        &ESTIMATE_COLUMNS,
    );
    if !m.gains.is_empty() {
        let gains: Vec<String> = m.gains.iter().map(gain_text).collect();
        sec.answer(&format!(
            "Variance of uniform hemisphere sampling divided by that of cosine-weighted \
             sampling (relative variance per sample): {}. (Exact: relative variance below \
             {:.1e}, samples spread by less than 1000 ε, i.e. rounding; such points sit at \
             the bottom of the figure.)",
            gains.join("; "),
            ROUNDING_REL_VARIANCE
        ));
    }
    if let Some(r) = &m.renders {
        sec.html("<h3>MIS against its parts (glossy plates, area lights)</h3>\n");
        r.gallery.render(&mut sec);
        add_columns_table(
            &mut sec,
            &r.rows.iter().collect::<Vec<_>>(),
            &RENDER_COLUMNS,
        );
        let versus = match &r.mis_vs_parts {
            Some(v) => format!(
                " MIS's is {} times that of the better of its parts ({}).",
                num(Some(v.ratio)),
                v.better
            ),
            None => String::new(),
        };
        sec.answer(&format!(
            "Mean per-sample variance over the image, lowest first: {}.{versus} Where a \
             variance image is dark and another bright, the dark one's strategy wins there.",
            ranking_text(&r.ranking)
        ));
    }
    sec
}

fn speeds(sec: &mut Section, f: &Findings<'_>) {
    let rows: Vec<Vec<String>> = f
        .speeds
        .iter()
        .map(|w| {
            vec![
                w.warp.to_string(),
                num(Some(w.ns_per_sample)),
                format!("{:.6} ± {:.6}", w.mean_cos, w.std_error),
                num(Some(w.exact_cos)),
                format!("{:.2}", w.z),
                num(Some(w.max_pdf_error)),
            ]
        })
        .collect();
    sec.table(
        &[
            "warp".into(),
            "ns per sample (median of 5)".into(),
            "mean cos θ ± s.e.".into(),
            "exact".into(),
            "z".into(),
            "max |pdf/claimed − 1|".into(),
        ],
        &rows,
    );
    if let Some(v) = f.malley_vs_inversion {
        sec.answer(&format!(
            "Malley's method and inversion sample the same density (cos θ/π; see the pdf \
             column and the z scores of the mean of cos θ over {} samples, seed {:#x}); \
             Malley's method took {} ns per sample and inversion {} ns (medians); over the \
             {} interleaved repeats, Malley's time is {:.3} × inversion's (geometric mean of \
             the paired ratios), 95 % interval {}.",
            f.speeds[0].samples,
            f.speed_seed,
            num(Some(v.malley)),
            num(Some(v.inversion)),
            f.speeds[0].ns_replicates.len(),
            v.ratio,
            match v.ratio_ci {
                Some(ci) => format!("[{:.3}, {:.3}]", ci.lo, ci.hi),
                None => "— (fewer than 5 repeats, or a repeat without a time)".to_string(),
            },
        ));
    }
}

fn gain_text(g: &Gain) -> String {
    let what = match g.exponent.as_str() {
        "" => g.case.clone(),
        e => format!("{} n = {e}", g.case),
    };
    match &g.outcome {
        GainOutcome::BothExact => format!("{what}: both exact"),
        GainOutcome::UniformExact { cosine, verdict } => format!(
            "{what}: uniform is exact, cosine-weighted {} (verdict {})",
            num(Some(*cosine)),
            verdict.map_or("", |v| v.name())
        ),
        GainOutcome::CosineExact { uniform } => {
            format!(
                "{what}: cosine-weighted is exact, uniform {}",
                num(Some(*uniform))
            )
        }
        GainOutcome::Ratio(r) => format!("{what}: ×{}", num(Some(*r))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn speed(warp: &'static str, ns: &[f64]) -> WarpSpeed {
        WarpSpeed {
            warp,
            ns_per_sample: ns[ns.len() / 2],
            ns_replicates: ns.to_vec(),
            mean_cos: 0.0,
            std_error: 0.0,
            exact_cos: 0.0,
            z: 0.0,
            max_pdf_error: 0.0,
            samples: 1,
        }
    }

    /// Malley over inversion: paired ratios 0.5·e^{±0.1}, 0.5·e^{±0.05} and 0.5 have the
    /// geometric mean 0.5 exactly; the interval is `0.5·exp(±t₄·s/√5)` with
    /// `s² = 2·(0.01 + 0.0025)/4`, `t₄ = 2.7764451051977934`. A slow spell shared by a pair
    /// (repeat 3 ten times slower for both) leaves the ratio alone. Three repeats give no
    /// interval.
    #[test]
    fn malley_over_inversion_carries_an_interval() {
        let e = f64::exp;
        let b = [20.0, 20.0, 200.0, 20.0, 20.0];
        let a = [
            10.0 * e(0.1),
            10.0 * e(-0.1),
            100.0,
            10.0 * e(0.05),
            10.0 * e(-0.05),
        ];
        let v = malley_vs_inversion(&[speed(MALLEY, &a), speed(INVERSION, &b)]).unwrap();
        assert!((v.ratio - 0.5).abs() < 1e-15, "{}", v.ratio);
        let ci = v.ratio_ci.unwrap();
        let half = 2.7764451051977934 * (2.0 * (0.01 + 0.0025) / 4.0 / 5.0f64).sqrt();
        assert!((ci.lo / (0.5 * e(-half)) - 1.0).abs() < 1e-9, "{ci:?}");
        assert!((ci.hi / (0.5 * e(half)) - 1.0).abs() < 1e-9, "{ci:?}");
        let v = malley_vs_inversion(&[speed(MALLEY, &a[..3]), speed(INVERSION, &b[..3])]);
        assert_eq!(v.unwrap().ratio_ci, None);
    }
    use crate::report::rows::CaseParams;

    fn estimate(estimator: &str, exponent: f64, rel_variance: f64) -> EstimateRow {
        EstimateRow {
            case: "cosine-power".into(),
            estimator: estimator.into(),
            params: CaseParams {
                exponent: Some(Value::Num(exponent)),
                ..CaseParams::default()
            },
            rel_variance: Some(rel_variance),
            verdict: Some(Verdict::Consistent),
            ..EstimateRow::default()
        }
    }

    #[test]
    fn uniform_over_cosine_case_by_case_with_exact_cases_named() {
        let rows = [
            estimate(UNIFORM, 0.0, 0.0),
            estimate(COSINE, 0.0, 1.0),
            estimate(UNIFORM, 1.0, 0.5),
            estimate(COSINE, 1.0, 0.0),
            estimate(UNIFORM, 4.0, 3.0),
            estimate(COSINE, 4.0, 1.5),
            estimate(UNIFORM, 9.0, 1.0), // no cosine twin
        ];
        let g = gains(&rows.iter().collect::<Vec<_>>());
        let outcomes: Vec<&GainOutcome> = g.iter().map(|g| &g.outcome).collect();
        assert_eq!(
            outcomes,
            [
                &GainOutcome::UniformExact {
                    cosine: 1.0,
                    verdict: Some(Verdict::Consistent)
                },
                &GainOutcome::CosineExact { uniform: 0.5 },
                &GainOutcome::Ratio(2.0),
            ]
        );
        assert_eq!(gain_text(&g[2]), "cosine-power n = 4: ×2");
    }

    #[test]
    fn mis_is_compared_with_the_better_part() {
        let r = |name: &str, msv: f64| RenderRow {
            integrator: name.into(),
            mean_sample_variance: Some(msv),
            ..RenderRow::default()
        };
        let rows = [r("bsdf", 4.0), r("light", 2.0), r("mis", 1.0)];
        let v = mis_vs_parts(&rows.iter().collect::<Vec<_>>()).unwrap();
        assert_eq!((v.ratio, v.better), (0.5, "light"));
        assert_eq!(mis_vs_parts(&rows[..2].iter().collect::<Vec<_>>()), None);
    }
}
