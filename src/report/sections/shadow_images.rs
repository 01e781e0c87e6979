//! Section 1, the shadow scene of the Path tracing lecture rendered by every integrator: at
//! equal samples (`shadow-images`) and at equal time (`shadow-images-equal-time`, spp from
//! the measured speeds, see [`crate::report::equal_time`]).

use super::experiment::Experiment;
use super::gallery::Gallery;
use super::ranking::{Ranked, rank, ranking_text};
use super::versus::{self, Versus, direct_only};
use crate::report::Runs;
use crate::report::equal_time::{self, Plan};
use crate::report::page::{Section, num};
use crate::report::rows::RenderRow;
use crate::stats::variance_ci::Interval;
use std::path::Path;

/// `x [lo, hi]`, or `x` alone without an interval (`—` without `x`).
fn with_interval(x: Option<f64>, ci: Option<Interval>) -> String {
    match (x, ci) {
        (Some(_), Some(c)) => format!("{} [{}, {}]", num(x), num(Some(c.lo)), num(Some(c.hi))),
        _ => num(x),
    }
}

/// The experiment of the equal-samples renders.
pub const EQUAL_SAMPLES: &str = "shadow-images";

/// What the section shows.
#[derive(Debug, Clone)]
pub struct Findings<'a> {
    /// The equal-samples experiment.
    pub equal_samples: Experiment<'a>,
    /// Its renders, where it ran.
    pub renders: Option<Renders>,
    /// The equal-time plan and renders, where the equal-samples renders were timed.
    pub equal_time: Option<Planned<'a>>,
}

/// The equal-time part: the plan, its experiment, and what the renders show.
#[derive(Debug, Clone)]
pub struct Planned<'a> {
    /// The spp chosen from the measured speeds.
    pub plan: &'a Plan,
    /// The equal-time experiment.
    pub experiment: Experiment<'a>,
    /// Its renders, where it ran.
    pub renders: Option<EqualTime>,
}

/// The equal-samples renders.
#[derive(Debug, Clone, PartialEq)]
pub struct Renders {
    /// The images.
    pub gallery: Gallery,
    /// The renders (a table row each).
    pub rows: Vec<RenderRow>,
    /// Mean pixel variance of the full-transport renders, lowest first (`light` is
    /// direct-only and is not ranked against them).
    pub ranking: Vec<Ranked>,
    /// Each render against its reference.
    pub versus: Vec<Versus>,
}

/// One equal-time render against the plan and its equal-samples pilot.
#[derive(Debug, Clone, PartialEq)]
pub struct EqualTimeRow {
    /// The integrator.
    pub integrator: String,
    /// Seconds per spp measured in its pilot render.
    pub seconds_per_spp: Option<f64>,
    /// Its interval at the Šidák level √0.95 ([`equal_time::timing_level`]).
    pub seconds_per_spp_ci: Option<Interval>,
    /// The spp it got.
    pub spp: u64,
    /// The interval of the equal-time spp at 0.95 (the plan's `spp_ci`).
    pub spp_ci: Option<Interval>,
    /// Its spp over the reference integrator's, unrounded, and the interval at 0.95.
    pub spp_ratio: Option<(f64, Option<Interval>)>,
    /// Seconds per spp measured in this render, with its interval at 0.95.
    pub measured_per_spp: Option<(f64, Option<Interval>)>,
    /// Its render time, seconds.
    pub seconds: Option<f64>,
    /// Its mean pixel variance.
    pub pixel_variance: Option<f64>,
    /// The mean pixel variance its pilot predicts at `spp`: pilot per-sample variance / spp.
    pub predicted: Option<f64>,
    /// `pixel_variance` / the reference integrator's.
    pub ratio: Option<f64>,
}

/// The equal-time renders.
#[derive(Debug, Clone, PartialEq)]
pub struct EqualTime {
    /// The images.
    pub gallery: Gallery,
    /// A row per render.
    pub rows: Vec<EqualTimeRow>,
    /// Shortest measured render time, seconds.
    pub fastest: f64,
    /// Longest measured render time, seconds.
    pub slowest: f64,
    /// Mean of the finite render times, seconds.
    pub mean_seconds: f64,
    /// Mean pixel variance of the full-transport renders, lowest first.
    pub ranking: Vec<Ranked>,
    /// Each render against its reference.
    pub versus: Vec<Versus>,
}

/// The section's findings from the runs; writes the galleries' shared-scale images in `dir`.
pub fn findings<'a>(runs: &'a Runs, dir: &Path) -> Findings<'a> {
    let equal_samples = Experiment::of(runs, EQUAL_SAMPLES);
    let Some(rows) = equal_samples.rows() else {
        return Findings {
            equal_samples,
            renders: None,
            equal_time: None,
        };
    };
    let pilots: Vec<&RenderRow> = rows.renders().collect();
    let equal_spp = pilots.iter().map(|r| r.spp).max();
    let renders = Renders {
        gallery: Gallery::build(dir, EQUAL_SAMPLES, &pilots),
        rows: pilots.iter().map(|r| (*r).clone()).collect(),
        // At equal samples: the renders at the largest spp (the 1-spp renders are the
        // first rungs of the time to a target, not part of the comparison).
        ranking: rank(
            pilots
                .iter()
                .copied()
                .filter(|r| !direct_only(r) && Some(r.spp) == equal_spp),
            RenderRow::pixel_variance,
        ),
        versus: versus::versus(runs, dir, EQUAL_SAMPLES, &pilots, &[], &|_| 1.0),
    };
    let equal_time = runs.equal_time.as_ref().map(|plan| {
        let experiment = Experiment::of(runs, equal_time::NAME);
        let renders = experiment.rows().map(|rows| {
            let renders: Vec<&RenderRow> = rows.renders().collect();
            let mut eq = equal_time_findings(
                plan,
                &pilots,
                &renders,
                Gallery::build(dir, equal_time::NAME, &renders),
            );
            eq.versus = versus::versus(runs, dir, equal_time::NAME, &renders, &[], &|_| 1.0);
            eq
        });
        Planned {
            plan,
            experiment,
            renders,
        }
    });
    Findings {
        equal_samples,
        renders: Some(renders),
        equal_time,
    }
}

/// The equal-time renders against `plan` and their equal-samples `pilots`.
pub fn equal_time_findings(
    plan: &Plan,
    pilots: &[&RenderRow],
    renders: &[&RenderRow],
    gallery: Gallery,
) -> EqualTime {
    let reference = renders
        .iter()
        .find(|r| r.integrator == plan.reference)
        .and_then(|r| r.pixel_variance());
    let rows = renders
        .iter()
        .map(|r| {
            let entry = plan.entries.iter().find(|e| e.integrator == r.integrator);
            let pilot = pilots
                .iter()
                .filter(|p| p.integrator == r.integrator)
                .find(|p| Some(p.spp) == entry.map(|e| e.pilot_spp));
            let predicted = match (pilot.and_then(|p| p.mean_sample_variance), r.spp) {
                (Some(v), n) if n > 0 => Some(v / n as f64),
                _ => None,
            };
            EqualTimeRow {
                integrator: r.integrator.clone(),
                seconds_per_spp: entry.map(|e| e.seconds_per_spp()),
                seconds_per_spp_ci: entry.and_then(|e| e.per_spp_ci),
                spp: r.spp,
                spp_ci: entry.and_then(|e| e.spp_ci),
                spp_ratio: entry.map(|e| (e.ratio, e.ratio_ci)),
                measured_per_spp: r
                    .seconds_per_spp()
                    .map(|t| (t, r.seconds_per_spp_ci(equal_time::LEVEL))),
                seconds: r.seconds,
                pixel_variance: r.pixel_variance(),
                predicted,
                ratio: r.pixel_variance().zip(reference).map(|(v, f)| v / f),
            }
        })
        .collect();
    let times: Vec<f64> = renders
        .iter()
        .map(|r| r.seconds.unwrap_or(f64::NAN))
        .collect();
    let finite: Vec<f64> = times.iter().copied().filter(|t| t.is_finite()).collect();
    EqualTime {
        gallery,
        rows,
        fastest: times.iter().copied().fold(f64::INFINITY, f64::min),
        slowest: times.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        mean_seconds: finite.iter().sum::<f64>() / finite.len().max(1) as f64,
        ranking: rank(
            renders.iter().copied().filter(|r| !direct_only(r)),
            RenderRow::pixel_variance,
        ),
        versus: Vec::new(),
    }
}

/// The section.
pub fn section(runs: &Runs, dir: &Path) -> Section {
    render(&findings(runs, dir))
}

/// The section's HTML from its findings.
pub fn render(f: &Findings<'_>) -> Section {
    let mut sec = Section::new(
        "lecture-images",
        "The Path tracing lecture's images",
        "Hemisphere sampling, light-area sampling and light sampling of the shadow scene \
         (and bsdf, nee, mis): how noisy is each at equal samples and at equal time?",
    );
    sec.html("<h3>At equal samples</h3>\n");
    if !f.equal_samples.render(&mut sec) {
        return sec;
    }
    let Some(r) = &f.renders else {
        return sec;
    };
    r.gallery.render(&mut sec);
    let rows: Vec<Vec<String>> = r
        .rows
        .iter()
        .map(|r| {
            vec![
                r.integrator.clone(),
                r.spp.to_string(),
                num(r.seconds),
                with_interval(r.seconds_per_spp(), r.seconds_per_spp_ci(equal_time::LEVEL)),
                num(r.mean_sample_variance),
                num(r.pixel_variance()),
            ]
        })
        .collect();
    sec.table(
        &[
            "integrator".into(),
            "spp".into(),
            "render time (s)".into(),
            "s per spp [0.95 interval]".into(),
            "mean per-sample variance".into(),
            "mean pixel variance".into(),
        ],
        &rows,
    );
    versus::render(&mut sec, &r.versus);
    sec.answer(&format!(
        "Mean pixel variance of the full-transport integrators at the renders' sample \
         counts, lowest first: {}. light computes direct illumination only (no light \
         arriving after a bounce), so its lower variance is not comparable with theirs: it \
         is compared above with a direct-only reference instead, and left out of this \
         ranking.",
        ranking_text(&r.ranking)
    ));
    sec.html("<h3>At equal time</h3>\n");
    let Some(Planned {
        plan,
        experiment,
        renders,
    }) = &f.equal_time
    else {
        sec.not_measured(
            "the equal-time renders",
            "no equal-samples render was timed, so no spp could be chosen",
        );
        return sec;
    };
    sec.para(&format!(
        "Target time per render: {} s, the measured time of the {} render above (its \
         timed passes). Each integrator's spp is that time divided by its seconds per spp \
         measured in its equal-samples render (at the largest spp it was rendered with), \
         rounded. Every render is timed in passes of whole sample batches (at least five); \
         seconds per spp is the passes' ratio estimate Σs/Σn with its Student t interval \
         from the passes as replicates (Cochran 1977, ch. 6), at the Šidák level √0.95 \
         for the pilots. An integrator's spp over the reference's is the ratio of two \
         independent timings, s_ref/s: the two intervals divided end by end cover it with \
         probability at least 0.95 (Šidák 1967), and the equal-time spp carries the \
         reference's spp times that interval. Renders of fewer than five passes have no \
         interval. These spp depend on timings on this machine (shared with other work) \
         and change from run to run; they are recorded in {}/plan.csv with their \
         intervals, in results.csv and in the manifest.",
        num(Some(plan.target_seconds)),
        plan.reference,
        equal_time::NAME
    ));
    if !experiment.render(&mut sec) {
        return sec;
    }
    let Some(eq) = renders else {
        return sec;
    };
    eq.gallery.render(&mut sec);
    let rows: Vec<Vec<String>> = eq
        .rows
        .iter()
        .map(|r| {
            vec![
                r.integrator.clone(),
                with_interval(r.seconds_per_spp, r.seconds_per_spp_ci),
                match r.spp_ci {
                    Some(c) => format!("{} [{}, {}]", r.spp, num(Some(c.lo)), num(Some(c.hi))),
                    None => r.spp.to_string(),
                },
                with_interval(r.spp_ratio.map(|x| x.0), r.spp_ratio.and_then(|x| x.1)),
                num(r.seconds),
                with_interval(
                    r.measured_per_spp.map(|x| x.0),
                    r.measured_per_spp.and_then(|x| x.1),
                ),
                num(r.pixel_variance),
                num(r.predicted),
                num(r.ratio),
            ]
        })
        .collect();
    sec.table(
        &[
            "integrator".into(),
            "pilot s per spp [√0.95 interval]".into(),
            "spp chosen [0.95 interval]".into(),
            format!("spp / {}'s [0.95 interval]", plan.reference),
            "render time (s)".into(),
            "its s per spp [0.95 interval]".into(),
            "mean pixel variance".into(),
            "predicted from the equal-samples render".into(),
            format!("variance / {}'s", plan.reference),
        ],
        &rows,
    );
    sec.html(&format!(
        "<p>Plan: <a href=\"{n}/plan.csv\">{n}/plan.csv</a>.</p>\n",
        n = equal_time::NAME
    ));
    versus::render(&mut sec, &eq.versus);
    sec.answer(&format!(
        "At equal time (target {} s; measured render times {}–{} s, within ±{:.0} % of their \
         mean {} s, which is {:+.0} % off the target: a change of the machine's load between \
         the pilot renders and these shifts all times alike), mean pixel variance of the \
         full-transport integrators, lowest first (light, direct-only, left out): {}.",
        num(Some(plan.target_seconds)),
        num(Some(eq.fastest)),
        num(Some(eq.slowest)),
        50.0 * (eq.slowest - eq.fastest) / eq.mean_seconds,
        num(Some(eq.mean_seconds)),
        100.0 * (eq.mean_seconds / plan.target_seconds - 1.0),
        ranking_text(&eq.ranking)
    ));
    sec
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::equal_time::plan;

    fn render(name: &str, spp: u64, seconds: f64, msv: f64) -> RenderRow {
        RenderRow {
            integrator: name.into(),
            spp,
            seconds: Some(seconds),
            mean_sample_variance: Some(msv),
            ..RenderRow::default()
        }
    }

    #[test]
    fn equal_time_rows_compare_with_the_pilots_prediction_and_the_reference() {
        let pilots = [
            render("hemisphere", 100, 1.0, 40.0),
            render("mis", 100, 2.0, 4.0),
            render("mis", 10, 0.5, 99.0), // not the pilot: fewer spp
        ];
        let p = plan(&pilots).unwrap();
        assert_eq!(p.entries[1].spp, 50);
        let eq = [
            render("hemisphere", 100, 1.1, 42.0),
            render("mis", 50, 0.9, 5.0),
        ];
        let refs: Vec<&RenderRow> = pilots.iter().collect();
        let got = equal_time_findings(
            &p,
            &refs,
            &eq.iter().collect::<Vec<_>>(),
            Gallery {
                shown: vec![],
                scale: None,
            },
        );
        let mis = &got.rows[1];
        assert_eq!(mis.seconds_per_spp, Some(0.02));
        assert_eq!(mis.pixel_variance, Some(0.1));
        assert_eq!(mis.predicted, Some(4.0 / 50.0));
        assert_eq!(mis.ratio, Some(0.1 / 0.42));
        assert_eq!((got.fastest, got.slowest), (0.9, 1.1));
        assert!((got.mean_seconds - 1.0).abs() < 1e-15);
        let order: Vec<&str> = got.ranking.iter().map(|r| r.integrator.as_str()).collect();
        assert_eq!(order, ["mis", "hemisphere"]);
    }
}
