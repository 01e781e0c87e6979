//! The report's sections, in order; each is a function of the measured data ([`Runs`]).
//!
//! A section whose experiment could not run says so ("not yet measured") and shows no
//! numbers; every number on the page comes from the run's results.

use super::Runs;
use super::page::{Section, num, page, table};
use crate::experiment::Outcome;
use crate::experiment::figure::fit_text;
use crate::experiment::results::{Row, Table};
use crate::plot::escape;
use std::path::Path;

/// The whole page for `runs`; `dir` is the folder being built (to check image files).
pub fn render_page(runs: &Runs, dir: &Path) -> String {
    let sections = vec![
        lecture_images(runs, dir),
        light_size(runs),
        importance_1d(runs),
        hemisphere(runs, dir),
        speed(runs),
        convergence(runs),
        sampler_health(runs),
        extremes(runs),
        limitations(runs, dir),
        manifest(runs),
    ];
    page(
        "mclab — Monte Carlo estimator lab: report",
        &format!(
            "Generated {} at size “{}” in {:.1} s. Every number below was measured by this run; \
             sections whose inputs do not exist yet say so.",
            runs.started,
            runs.size.name(),
            runs.seconds
        ),
        &sections,
    )
}

/// Adds the experiment's status, figures, fitted slopes and CSV link; returns its outcome.
fn experiment<'a>(sec: &mut Section, runs: &'a Runs, name: &str) -> Option<&'a Outcome> {
    let Some(run) = runs.get(name) else {
        sec.not_measured(name, "no such experiment is shipped");
        return None;
    };
    match &run.status {
        super::Status::NotMeasured(why) => {
            sec.not_measured(&format!("experiment {name}"), why);
            None
        }
        super::Status::Failed(msg) => {
            sec.html(&format!(
                "<p class=\"failed\"><b>Experiment {} failed:</b> {}</p>\n",
                escape(name),
                escape(msg)
            ));
            None
        }
        super::Status::Done { outcome, missing } => {
            for k in missing {
                sec.not_measured(
                    &format!("the {} sweeps of {name}", k.name()),
                    &format!("`mclab {}` does not exist in this build yet", k.name()),
                );
            }
            sec.para(&outcome.spec.question);
            for f in &outcome.figures {
                if f.table.rows.is_empty() {
                    continue; // its sweeps did not run (said above)
                }
                sec.figure(&format!("{name}/{}", f.file), &f.title);
                if !f.fits.is_empty() {
                    let rows: Vec<Vec<String>> = f
                        .fits
                        .iter()
                        .map(|(g, fit)| vec![g.clone(), fit_text(fit), fit.n.to_string()])
                        .collect();
                    sec.html(&table(
                        &[
                            format!("{}: curve", f.title),
                            "fitted power law (95 % interval)".into(),
                            "points".into(),
                        ],
                        &rows,
                    ));
                }
            }
            sec.html(&format!(
                "<p>Data: <a href=\"{n}/results.csv\">{n}/results.csv</a> ({} cells, {} rows, \
                 {:.1} s).</p>\n",
                outcome.cells,
                outcome.table.rows.len(),
                outcome.seconds,
                n = escape(name)
            ));
            Some(outcome)
        }
    }
}

/// A table of `cols` (those present) for the rows of `t`.
fn columns_table(t: &Table, cols: &[&str]) -> String {
    let present: Vec<&str> = cols
        .iter()
        .copied()
        .filter(|c| t.rows.iter().any(|r| r.get(c).is_some()))
        .collect();
    let rows: Vec<Vec<String>> = t
        .rows
        .iter()
        .map(|r| present.iter().map(|c| cell(r, c)).collect())
        .collect();
    table(
        &present.iter().map(|c| c.to_string()).collect::<Vec<_>>(),
        &rows,
    )
}

fn cell(r: &Row, c: &str) -> String {
    match r.get(c) {
        Some(crate::experiment::results::Value::Num(x)) => num(Some(*x)),
        Some(v) => v.text(),
        None => "—".into(),
    }
}

fn image_file(dir: &Path, exp: &str, row: &Row) -> Option<String> {
    let png = row.text("image");
    if png.is_empty() {
        return None;
    }
    // The tracer writes FILE.png beside FILE.pfm; accept FILE.pfm.png too.
    let stem = png.trim_end_matches(".png");
    [png.clone(), format!("{stem}.pfm.png")]
        .into_iter()
        .find(|p| dir.join(exp).join(p).exists())
        .map(|p| format!("{exp}/{p}"))
}

/// The mean pixel variance of a render row: mean per-sample variance / spp.
fn pixel_variance(r: &Row) -> Option<f64> {
    match (r.num("mean_sample_variance"), r.num("samples")) {
        (Some(v), Some(n)) if n > 0.0 => Some(v / n),
        _ => None,
    }
}

/// The renders of `t` side by side, each with its variance image; variance images on one
/// shared scale where the variance files exist (see [`super::variance_images`]).
fn image_gallery(sec: &mut Section, dir: &Path, exp: &str, t: &Table) {
    let shared = super::variance_images::write_shared(dir, exp, t);
    let mut html = String::from("<div class=\"images\">\n");
    let mut any = false;
    for (i, r) in t.rows.iter().enumerate() {
        let caption = format!(
            "{} · {} spp · {} s · mean pixel variance {}",
            r.text("estimator"),
            r.text("samples"),
            num(r.num("seconds")),
            num(pixel_variance(r))
        );
        if let Some(src) = image_file(dir, exp, r) {
            html.push_str(&super::page::figure_html(&src, &caption));
            any = true;
        }
        let var = match shared
            .as_ref()
            .and_then(|s| s.files.get(i).cloned().flatten())
        {
            Some(f) => Some(f),
            None => Some(r.text("variance_image")).filter(|v| !v.is_empty()),
        };
        if let Some(var) = var.filter(|v| dir.join(exp).join(v).exists()) {
            html.push_str(&super::page::figure_html(
                &format!("{exp}/{var}"),
                &format!(
                    "{} · standard deviation of the pixel estimate",
                    r.text("estimator")
                ),
            ));
        }
    }
    html.push_str("</div>\n");
    if any {
        sec.html(&html);
        sec.para(&match &shared {
            Some(s) => format!(
                "Each render (tonemapped) is followed by its per-pixel standard deviation of \
                 the pixel estimate, √(sample variance / spp), all on one logarithmic grey \
                 scale: white is {} (the 99th percentile over these images together), black \
                 is {} or less ({} decades below), so brighter means noisier across the row.",
                num(Some(s.white)),
                num(Some(s.white / 10f64.powf(super::variance_images::DECADES))),
                super::variance_images::DECADES
            ),
            None => "Each render (tonemapped) is followed by its per-pixel standard deviation \
                     of the pixel estimate, each image scaled to its own 99th percentile."
                .to_string(),
        });
    } else {
        sec.not_measured("the rendered images", "the renders wrote no PNG files");
    }
}

/// `(integrator, value)` pairs sorted by value, as `a 1.2e-3 < b 4e-3`.
fn ranking(rows: &[&Row], value: impl Fn(&Row) -> Option<f64>) -> String {
    let mut v: Vec<(String, f64)> = rows
        .iter()
        .filter_map(|r| {
            Some((
                format!("{} ({} spp)", r.text("estimator"), r.text("samples")),
                value(r)?,
            ))
        })
        .collect();
    v.sort_by(|a, b| a.1.total_cmp(&b.1));
    v.iter()
        .map(|(n, x)| format!("{n} {}", num(Some(*x))))
        .collect::<Vec<_>>()
        .join(" < ")
}

fn lecture_images(runs: &Runs, dir: &Path) -> Section {
    let mut sec = Section::new(
        "lecture-images",
        "The lecture's images",
        "Hemisphere sampling, light-area sampling and light sampling of the shadow scene \
         (and bsdf, nee, mis): how noisy is each at equal samples and at equal time?",
    );
    sec.html("<h3>At equal samples</h3>\n");
    let Some(out) = experiment(&mut sec, runs, "shadow-images") else {
        return sec;
    };
    image_gallery(&mut sec, dir, "shadow-images", &out.table);
    let t = &out.table;
    let rows: Vec<Vec<String>> = t
        .rows
        .iter()
        .map(|r| {
            vec![
                r.text("estimator"),
                r.text("samples"),
                num(r.num("seconds")),
                num(r.num("mean_sample_variance")),
                num(pixel_variance(r)),
            ]
        })
        .collect();
    sec.html(&table(
        &[
            "integrator".into(),
            "spp".into(),
            "render time (s)".into(),
            "mean per-sample variance".into(),
            "mean pixel variance".into(),
        ],
        &rows,
    ));
    let equal_samples: Vec<&Row> = t.rows.iter().collect();
    sec.answer(&format!(
        "Mean pixel variance at the renders' sample counts, lowest first: {}.",
        ranking(&equal_samples, pixel_variance)
    ));
    sec.html("<h3>At equal time</h3>\n");
    let Some(plan) = &runs.equal_time else {
        sec.not_measured(
            "the equal-time renders",
            "no equal-samples render was timed, so no spp could be chosen",
        );
        return sec;
    };
    sec.para(&format!(
        "Target time per render: {} s, the measured time of the {} render above. Each \
         integrator's spp is that time divided by its seconds per spp measured in its \
         equal-samples render (at the largest spp it was rendered with), rounded. These spp \
         depend on timings on this machine (shared with other work) and change from run to \
         run; they are recorded in {}/plan.csv, in results.csv and in the manifest.",
        num(Some(plan.target_seconds)),
        plan.reference,
        super::equal_time::NAME
    ));
    let Some(eq) = experiment(&mut sec, runs, super::equal_time::NAME) else {
        return sec;
    };
    image_gallery(&mut sec, dir, super::equal_time::NAME, &eq.table);
    let reference = eq
        .table
        .rows
        .iter()
        .find(|r| r.text("estimator") == plan.reference)
        .and_then(pixel_variance);
    let rows: Vec<Vec<String>> = eq
        .table
        .rows
        .iter()
        .map(|r| {
            let e = plan
                .entries
                .iter()
                .find(|e| e.integrator == r.text("estimator"));
            let pilot = t
                .rows
                .iter()
                .filter(|p| p.text("estimator") == r.text("estimator"))
                .find(|p| Some(p.num("samples").unwrap_or(0.0) as u64) == e.map(|e| e.pilot_spp));
            let predicted = match (
                pilot.and_then(|p| p.num("mean_sample_variance")),
                r.num("samples"),
            ) {
                (Some(v), Some(n)) if n > 0.0 => Some(v / n),
                _ => None,
            };
            vec![
                r.text("estimator"),
                num(e.map(|e| e.seconds_per_spp())),
                r.text("samples"),
                num(r.num("seconds")),
                num(pixel_variance(r)),
                num(predicted),
                num(pixel_variance(r).zip(reference).map(|(v, f)| v / f)),
            ]
        })
        .collect();
    sec.html(&table(
        &[
            "integrator".into(),
            "measured s per spp".into(),
            "spp chosen".into(),
            "render time (s)".into(),
            "mean pixel variance".into(),
            "predicted from the equal-samples render".into(),
            format!("variance / {}'s", plan.reference),
        ],
        &rows,
    ));
    sec.html(&format!(
        "<p>Plan: <a href=\"{n}/plan.csv\">{n}/plan.csv</a>.</p>\n",
        n = super::equal_time::NAME
    ));
    let equal_time: Vec<&Row> = eq.table.rows.iter().collect();
    let times: Vec<f64> = eq.table.numbers("seconds");
    let (lo, hi) = (
        times.iter().copied().fold(f64::INFINITY, f64::min),
        times.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    );
    let mean_time = times.iter().filter(|t| t.is_finite()).sum::<f64>()
        / times.iter().filter(|t| t.is_finite()).count().max(1) as f64;
    sec.answer(&format!(
        "At equal time (target {} s; measured render times {}–{} s, within ±{:.0} % of their \
         mean {} s, which is {:+.0} % off the target: a change of the machine's load between \
         the pilot renders and these shifts all times alike), mean pixel variance, lowest \
         first: {}.",
        num(Some(plan.target_seconds)),
        num(Some(lo)),
        num(Some(hi)),
        50.0 * (hi - lo) / mean_time,
        num(Some(mean_time)),
        100.0 * (mean_time / plan.target_seconds - 1.0),
        ranking(&equal_time, pixel_variance)
    ));
    sec
}

fn light_size(runs: &Runs) -> Section {
    let mut sec = Section::new(
        "light-size",
        "The lecture's question: shrinking the light",
        "With hemisphere sampling, if the light shrinks toward a point the image gets noisier \
         and noisier. What happens with light sampling, and why?",
    );
    let Some(out) = experiment(&mut sec, runs, "variance-vs-light-size") else {
        return sec;
    };
    region_counts(&mut sec, &out.table);
    // Classify each fitted curve: it grows as the light shrinks when its slope (in the
    // radius) is clearly negative (the interval's top below −0.5), does not grow when the
    // interval's bottom is above −0.5, and is undetermined otherwise (or without an
    // interval).
    let mut grows: Vec<(String, String)> = Vec::new();
    let mut bounded: Vec<(String, String)> = Vec::new();
    let mut unclear: Vec<(String, String)> = Vec::new();
    for f in &out.figures {
        let short = f.name.clone();
        for (g, fit) in &f.fits {
            let text = match fit.slope_ci {
                Some((lo, hi)) => format!("{short} {:.2} [{:.2}, {:.2}]", fit.slope, lo, hi),
                None => format!("{short} {:.2}, {} points", fit.slope, fit.n),
            };
            let list = match fit.slope_ci {
                Some((_, hi)) if hi < -0.5 => &mut grows,
                Some((lo, _)) if lo > -0.5 => &mut bounded,
                _ => &mut unclear,
            };
            match list.iter_mut().find(|(name, _)| name == g) {
                Some((_, t)) => {
                    t.push_str("; ");
                    t.push_str(&text);
                }
                None => list.push((g.clone(), text)),
            }
        }
    }
    let join = |v: &[(String, String)]| {
        if v.is_empty() {
            "none".to_string()
        } else {
            v.iter()
                .map(|(g, t)| format!("{g} ({t})"))
                .collect::<Vec<_>>()
                .join(", ")
        }
    };
    if grows.is_empty() && bounded.is_empty() && unclear.is_empty() {
        sec.para("No fitted slopes: the figures had too few positive points to fit.");
    } else {
        let hemi_grows = grows.iter().any(|(g, _)| g.contains("hemisphere"));
        let light_bounded = bounded.iter().any(|(g, _)| g.starts_with("light"));
        let why = if hemi_grows && light_bounded {
            " Why: a hemisphere sample finds the light with probability proportional to its \
             solid angle (∝ radius² for a small light, hence slopes near −2), so ever fewer \
             samples carry ever larger values; a light sample always lands on the light, and \
             its relative variance is set by how the integrand varies over the light (and by \
             visibility in the penumbra), which does not blow up as the light becomes a point."
        } else {
            ""
        };
        sec.answer(&format!(
            "Measured slopes of relative variance per sample against light radius (figure, \
             slope, 95 % interval). Grows as the light shrinks: {}. Does not grow: {}. \
             Undetermined (interval too wide or too few points with hits): {}.{why}",
            join(&grows),
            join(&bounded),
            join(&unclear)
        ));
    }
    let hidden = out
        .table
        .rows
        .iter()
        .filter(|r| r.num("rel_variance") == Some(0.0))
        .count();
    if hidden > 0 {
        sec.para(&format!(
            "{hidden} estimate(s) had zero sample variance (no sample found the light, or a \
             zero-variance estimator); a log axis cannot show them, and the exact curves \
             (dashed) show where they belong."
        ));
    }
    sec
}

/// The geometric regions' pixel counts of each shadow-scene render (one row per view and
/// radius), and how they were found.
fn region_counts(sec: &mut Section, t: &Table) {
    let mut seen: Vec<(String, String)> = Vec::new();
    let mut rows = Vec::new();
    for r in t.rows.iter().filter(|r| r.get("lit_pixels").is_some()) {
        let view = match r.num("camera.fov_deg") {
            Some(f) => format!(
                "zoomed on {} (field of view {}°)",
                r.text("camera.look_at"),
                num(Some(f))
            ),
            None => "whole view".to_string(),
        };
        let key = (view.clone(), r.text("light.radius"));
        if seen.contains(&key) {
            continue;
        }
        seen.push(key);
        rows.push(vec![
            view,
            format!("{}×{}", r.text("camera.width"), r.text("camera.height")),
            num(r.num("light.radius")),
            r.text("lit_pixels"),
            r.text("penumbra_pixels"),
            r.text("umbra_pixels"),
        ]);
    }
    if rows.is_empty() {
        return;
    }
    sec.para(
        "The shadow scene's regions are computed for every render from the scene's geometry \
         (report/regions.rs): from a ground point, the blocker hides the part of the light's \
         disk inside the blocker's projection onto the light's plane, a convex polygon; the \
         point is fully lit when the disk misses it, umbra when the disk lies inside it, \
         penumbra otherwise (exact tests). A pixel counts for a region when all 25 points of \
         a 5×5 lattice over its footprint (the camera's box filter) see the ground in that \
         region; pixels straddling a boundary, or seeing the blocker, are left out. Regions \
         with no pixel have no point in the figures. Pixels per render:",
    );
    sec.html(&table(
        &[
            "view".into(),
            "pixels".into(),
            "light radius".into(),
            "fully lit".into(),
            "penumbra".into(),
            "umbra".into(),
        ],
        &rows,
    ));
}

fn importance_1d(runs: &Runs) -> Section {
    let mut sec = Section::new(
        "importance-1d",
        "Importance sampling in 1D",
        "How does the choice of pdf change the variance of f(X)/p(X), from uniform to the \
         zero-variance pdf — and where is the variance infinite?",
    );
    let Some(out) = experiment(&mut sec, runs, "importance-1d") else {
        return sec;
    };
    sec.html(&columns_table(
        &out.table,
        &[
            "case",
            "a",
            "estimator",
            "samples",
            "exact",
            "mean",
            "rel_error",
            "rel_variance",
            "verdict",
        ],
    ));
    let flagged: Vec<String> = out
        .table
        .rows
        .iter()
        .filter(|r| r.text("verdict") == "unreliable")
        .map(|r| {
            format!(
                "{} {} ({})",
                r.text("case"),
                r.text("a"),
                r.text("estimator")
            )
        })
        .collect();
    let zero: Vec<String> = out
        .table
        .rows
        .iter()
        .filter(|r| r.num("variance") == Some(0.0))
        .map(|r| match r.text("a") {
            a if a.is_empty() => format!("{} ({})", r.text("case"), r.text("estimator")),
            a => format!("{} a = {a} ({})", r.text("case"), r.text("estimator")),
        })
        .collect();
    sec.answer(&format!(
        "Zero measured variance: {}. Flagged unreliable by the verdict (e.g. suspected \
         infinite variance): {}.",
        if zero.is_empty() {
            "none".to_string()
        } else {
            zero.join(", ")
        },
        if flagged.is_empty() {
            "none".to_string()
        } else {
            flagged.join(", ")
        }
    ));
    sec
}

/// Relative variance per sample below which an estimate is exact up to rounding: samples
/// spread by less than 1000 ε relative to their mean.
const ROUNDING_REL_VARIANCE: f64 = (1000.0 * f64::EPSILON) * (1000.0 * f64::EPSILON);

fn hemisphere(runs: &Runs, dir: &Path) -> Section {
    let mut sec = Section::new(
        "hemisphere",
        "Uniform vs cosine hemisphere; Malley vs inversion; MIS vs its parts",
        "How much does cosine-weighted sampling gain over uniform, do Malley's method and \
         inversion (same density) differ in speed, and is MIS better than its parts?",
    );
    if !runs.warp_speeds.is_empty() {
        let rows: Vec<Vec<String>> = runs
            .warp_speeds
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
        sec.html(&table(
            &[
                "warp".into(),
                "ns per sample (median of 5)".into(),
                "mean cos θ ± s.e.".into(),
                "exact".into(),
                "z".into(),
                "max |pdf/claimed − 1|".into(),
            ],
            &rows,
        ));
        let speed = |name: &str| {
            runs.warp_speeds
                .iter()
                .find(|w| w.warp == name)
                .map(|w| w.ns_per_sample)
        };
        if let (Some(m), Some(i)) = (
            speed("cosine-hemisphere"),
            speed("cosine-hemisphere-inversion"),
        ) {
            sec.answer(&format!(
                "Malley's method and inversion sample the same density (cos θ/π; see the pdf \
                 column and the z scores of the mean of cos θ over {} samples, seed {:#x}); \
                 Malley's method took {} ns per sample and inversion {} ns, a ratio of {:.2}.",
                runs.warp_speeds[0].samples,
                runs.warp_speed_seed,
                num(Some(m)),
                num(Some(i)),
                m / i
            ));
        }
    }
    let Some(out) = experiment(&mut sec, runs, "hemisphere-sampling") else {
        return sec;
    };
    let estimates = Table {
        rows: out
            .table
            .rows
            .iter()
            .filter(|r| r.get("image").is_none())
            .cloned()
            .collect(),
    };
    let renders = Table {
        rows: out
            .table
            .rows
            .iter()
            .filter(|r| r.get("image").is_some())
            .cloned()
            .collect(),
    };
    sec.html(&columns_table(
        &estimates,
        &[
            "case",
            "exponent",
            "estimator",
            "samples",
            "rel_variance",
            "ns_per_sample",
            "efficiency",
            "verdict",
        ],
    ));
    // Cosine-weighted against uniform: the ratio of relative variances, case by case.
    let mut gains = Vec::new();
    for r in estimates
        .rows
        .iter()
        .filter(|r| r.text("estimator") == "uniform-hemisphere")
    {
        let twin = estimates.rows.iter().find(|c| {
            c.text("estimator") == "cosine-hemisphere"
                && c.text("case") == r.text("case")
                && c.text("exponent") == r.text("exponent")
        });
        if let (Some(u), Some(c)) = (
            r.num("rel_variance"),
            twin.and_then(|c| c.num("rel_variance")),
        ) {
            let what = match r.text("exponent") {
                e if e.is_empty() => r.text("case"),
                e => format!("{} n = {e}", r.text("case")),
            };
            gains.push(
                match (u < ROUNDING_REL_VARIANCE, c < ROUNDING_REL_VARIANCE) {
                    (true, true) => format!("{what}: both exact"),
                    (true, false) => format!(
                        "{what}: uniform is exact, cosine-weighted {} (verdict {})",
                        num(Some(c)),
                        twin.map_or(String::new(), |t| t.text("verdict"))
                    ),
                    (false, true) => {
                        format!("{what}: cosine-weighted is exact, uniform {}", num(Some(u)))
                    }
                    (false, false) => format!("{what}: ×{}", num(Some(u / c))),
                },
            );
        }
    }
    if !gains.is_empty() {
        sec.answer(&format!(
            "Variance of uniform hemisphere sampling divided by that of cosine-weighted \
             sampling (relative variance per sample): {}. (Exact: relative variance below \
             {:.1e}, samples spread by less than 1000 ε, i.e. rounding; such points sit at \
             the bottom of the figure.)",
            gains.join("; "),
            ROUNDING_REL_VARIANCE
        ));
    }
    if !renders.rows.is_empty() {
        sec.html("<h3>MIS against its parts (glossy plates, area lights)</h3>\n");
        image_gallery(&mut sec, dir, "hemisphere-sampling", &renders);
        sec.html(&columns_table(
            &renders,
            &[
                "estimator",
                "samples",
                "seconds",
                "mean",
                "mean_sample_variance",
            ],
        ));
        let line: Vec<&Row> = renders.rows.iter().collect();
        let msv = |name: &str| {
            renders
                .rows
                .iter()
                .find(|r| r.text("estimator") == name)
                .and_then(|r| r.num("mean_sample_variance"))
        };
        let versus = match (msv("mis"), msv("bsdf"), msv("light")) {
            (Some(m), Some(b), Some(l)) if b.min(l) > 0.0 => format!(
                " MIS's is {} times that of the better of its parts ({}).",
                num(Some(m / b.min(l))),
                if b < l { "bsdf" } else { "light" }
            ),
            _ => String::new(),
        };
        sec.answer(&format!(
            "Mean per-sample variance over the image, lowest first: {}.{versus} Where a \
             variance image is dark and another bright, the dark one's strategy wins there.",
            ranking(&line, |r| r.num("mean_sample_variance"))
        ));
    }
    sec
}

fn speed(runs: &Runs) -> Section {
    let mut sec = Section::new(
        "speed",
        "Speed versus accuracy",
        "Which estimator reaches a given error soonest: RMSE against wall time, efficiency \
         ranking, and the time to 1 % relative error?",
    );
    let Some(out) = experiment(&mut sec, runs, "speed-vs-accuracy") else {
        return sec;
    };
    // Ranking by efficiency at the largest sample count of each estimator.
    let mut best: Vec<&Row> = Vec::new();
    for e in out.table.distinct("estimator") {
        if let Some(r) = out
            .table
            .rows
            .iter()
            .filter(|r| r.text("estimator") == e)
            .max_by(|a, b| {
                a.num("samples")
                    .partial_cmp(&b.num("samples"))
                    .unwrap_or(std::cmp::Ordering::Equal)
            })
        {
            best.push(r);
        }
    }
    best.sort_by(|a, b| {
        b.num("efficiency")
            .unwrap_or(f64::NEG_INFINITY)
            .partial_cmp(&a.num("efficiency").unwrap_or(f64::NEG_INFINITY))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    let rows: Vec<Vec<String>> = best
        .iter()
        .enumerate()
        .map(|(i, r)| {
            // Time to 1 % relative error: N₁% = Var/(0.01·E)² samples at the measured cost.
            let t1 = match (r.num("rel_variance"), r.num("ns_per_sample")) {
                (Some(rv), Some(ns)) if rv > 0.0 => Some(rv / 1e-4 * ns * 1e-9),
                _ => None,
            };
            vec![
                (i + 1).to_string(),
                r.text("estimator"),
                num(r.num("efficiency")),
                format!(
                    "[{}, {}]",
                    num(r.num("efficiency_ci_lo")),
                    num(r.num("efficiency_ci_hi"))
                ),
                num(r.num("ns_per_sample")),
                num(t1),
            ]
        })
        .collect();
    sec.html(&table(
        &[
            "rank".into(),
            "estimator".into(),
            "efficiency 1/(Var·t)".into(),
            "interval".into(),
            "ns per sample".into(),
            "time to 1 % relative error (s)".into(),
        ],
        &rows,
    ));
    if let Some(r) = best.first() {
        sec.answer(&format!(
            "Most efficient at the largest sample count: {} (efficiency {}).",
            r.text("estimator"),
            num(r.num("efficiency"))
        ));
    }
    sec
}

fn convergence(runs: &Runs) -> Section {
    let mut sec = Section::new(
        "convergence",
        "Convergence",
        "How fast does the RMSE fall with N for independent, stratified and Sobol points?",
    );
    let Some(out) = experiment(&mut sec, runs, "convergence") else {
        return sec;
    };
    let lines: Vec<String> = out
        .figures
        .iter()
        .flat_map(|f| {
            f.fits.iter().map(move |(g, fit)| {
                let half = match fit.slope_ci {
                    Some((lo, hi)) if lo <= -0.5 && -0.5 <= hi => ", consistent with N^(−1/2)",
                    Some((_, hi)) if hi < -0.5 => ", steeper than N^(−1/2)",
                    Some(_) => ", shallower than N^(−1/2)",
                    None => "",
                };
                format!("{} — {g}: RMSE ∝ N^s, {}{half}", f.name, fit_text(fit))
            })
        })
        .collect();
    if !lines.is_empty() {
        sec.answer(&format!("Measured (95 % intervals): {}.", lines.join("; ")));
    }
    sec
}

fn sampler_health(runs: &Runs) -> Section {
    let mut sec = Section::new(
        "sampler-health",
        "Sampler health",
        "Does every warp produce its claimed density (chi-square), and at what sample counts \
         are deliberately wrong warps caught?",
    );
    let h = match &runs.health {
        Ok(h) => h,
        Err(e) => {
            sec.not_measured("the chi-square verdicts of the warps", e);
            return sec;
        }
    };
    let rows: Vec<Vec<String>> = h
        .verdicts
        .iter()
        .map(|v| {
            vec![
                v.warp.clone(),
                v.samples.to_string(),
                format!("{:.4}", v.p_value),
                format!("{:.2e}", v.alpha),
                if v.passed { "pass" } else { "FAIL" }.to_string(),
            ]
        })
        .collect();
    let failed = h.verdicts.iter().filter(|v| !v.passed).count();
    sec.answer(&format!(
        "{} of {} warps pass the chi-square test at their default parameters (family α = {}, \
         Šidák-corrected per test; seed {:#x}).",
        h.verdicts.len() - failed,
        h.verdicts.len(),
        h.family_alpha,
        h.seed
    ));
    sec.html(&table(
        &[
            "warp".into(),
            "samples".into(),
            "smallest p over binnings".into(),
            "α per test".into(),
            "verdict".into(),
        ],
        &rows,
    ));
    let counts: Vec<u64> = h
        .mutants
        .first()
        .map(|m| m.trials.iter().map(|t| t.samples).collect())
        .unwrap_or_default();
    let mut header = vec!["mutant".to_string(), "what is wrong".to_string()];
    header.extend(counts.iter().map(|n| format!("p at N = {n}")));
    header.push("caught at N".into());
    let rows: Vec<Vec<String>> = h
        .mutants
        .iter()
        .map(|m| {
            let mut r = vec![m.name.clone(), m.what.clone()];
            r.extend(m.trials.iter().map(|t| {
                let mut c = format!("{:.2e}", t.p_value);
                if t.rejected {
                    c.push_str(" rejected");
                }
                if let Some(f) = &t.failure {
                    c.push_str(&format!(" ({f})"));
                }
                if !t.parent_passed {
                    c.push_str(" — the correct warp failed too");
                }
                c
            }));
            r.push(
                m.caught_at()
                    .map_or("not caught".to_string(), |n| n.to_string()),
            );
            r
        })
        .collect();
    sec.html(&table(&header, &rows));
    sec.html("<div class=\"histograms\">\n");
    for v in &h.verdicts {
        if let Some(f) = &v.figure {
            sec.figure(f, &format!("{}: observed, expected, (O − E)/√E", v.warp));
        }
    }
    sec.html("</div>\n");
    sec
}

fn extremes(runs: &Runs) -> Section {
    let mut sec = Section::new(
        "extremes",
        "Numerical extremes",
        "At radius 1e-7 to 1e4 of the distance, grazing receivers of 89.99° and lights at \
         1e6: any NaN or Inf, and are the exact values right?",
    );
    let Some(out) = experiment(&mut sec, runs, "extremes") else {
        return sec;
    };
    sec.html(&columns_table(
        &out.table,
        &[
            "case",
            "radius",
            "center",
            "receiver_normal",
            "estimator",
            "exact",
            "mean",
            "rel_error",
            "z",
            "verdict",
        ],
    ));
    let bad = out.table.non_finite();
    let verdicts = out.table.distinct("verdict");
    sec.answer(&format!(
        "{} rows, {} non-finite numbers in the results; verdicts seen: {}.",
        out.table.rows.len(),
        bad,
        if verdicts.iter().all(|v| v.is_empty()) {
            "none reported".to_string()
        } else {
            verdicts.join(", ")
        }
    ));
    sec
}

fn limitations(runs: &Runs, dir: &Path) -> Section {
    let mut sec = Section::new(
        "limitations",
        "The lecture's limitations: caustics and hard-to-find paths",
        "How large is each estimator's variance where light arrives through a specular \
         surface (a caustic)?",
    );
    let Some(out) = experiment(&mut sec, runs, "limitations") else {
        return sec;
    };
    image_gallery(&mut sec, dir, "limitations", &out.table);
    sec.html(&columns_table(
        &out.table,
        &[
            "estimator",
            "samples",
            "seconds",
            "mean",
            "mean_sample_variance",
            "caustic_mean",
            "caustic_rel_variance",
        ],
    ));
    let t = &out.table;
    let reference = t.rows.iter().find(|r| r.text("estimator") == "mis");
    if let Some(m) = reference.and_then(|r| r.num("mean")).filter(|m| *m != 0.0) {
        let parts: Vec<String> = t
            .rows
            .iter()
            .filter_map(|r| {
                Some(format!(
                    "{} mean {} ({:+.1} % vs mis), per-sample variance {}",
                    r.text("estimator"),
                    num(r.num("mean")),
                    100.0 * (r.num("mean")? / m - 1.0),
                    num(r.num("mean_sample_variance"))
                ))
            })
            .collect();
        sec.answer(&format!(
            "Image means against mis: {}. An integrator whose mean falls short of the others \
             is missing light it cannot sample (direct light sampling cannot find paths \
             through a specular surface); a low variance there is not accuracy.",
            parts.join("; ")
        ));
    }
    sec
}

fn manifest(runs: &Runs) -> Section {
    let mut sec = Section::new(
        "manifest",
        "Manifest",
        "What produced this report: commit, machine, seeds, sample counts, wall times.",
    );
    let m = &runs.machine;
    let p = &runs.provenance;
    let size_flag = match runs.size {
        crate::experiment::runner::Size::Quick => " --quick",
        crate::experiment::runner::Size::Default => "",
        crate::experiment::runner::Size::Full => " --full",
    };
    let tree = match &p.dirty {
        None => "unknown: git could not tell whether the working tree had changes".to_string(),
        Some(d) if d.is_empty() => {
            "clean: no changes outside the report's folder, so the commit reproduces it".into()
        }
        Some(d) => format!(
            "dirty: {} path(s) differed from the commit ({}{}), so the commit alone does not \
             reproduce this report",
            d.len(),
            d.iter().take(8).cloned().collect::<Vec<_>>().join(", "),
            if d.len() > 8 { ", …" } else { "" }
        ),
    };
    sec.para(
        "The code commit is the one checked out when the report ran (the generated report \
         is committed after it). Re-running the command at that commit reproduces every \
         number up to timings (render and sample times, and the equal-time spp chosen from \
         them), which depend on the machine and its load.",
    );
    sec.html(&table(
        &["item".into(), "value".into()],
        &[
            vec![
                "code commit (git HEAD when the report ran)".into(),
                p.commit.clone(),
            ],
            vec!["working tree".into(), tree],
            vec![
                "to reproduce".into(),
                format!(
                    "git checkout {} && cargo run --release -- report{size_flag}",
                    p.commit
                ),
            ],
            vec!["mclab version".into(), env!("CARGO_PKG_VERSION").into()],
            vec!["started".into(), runs.started.clone()],
            vec!["size".into(), runs.size.name().into()],
            vec!["cpu".into(), m.cpu.clone()],
            vec!["logical cores".into(), m.cores.to_string()],
            vec!["rayon threads".into(), m.threads.to_string()],
            vec!["os".into(), m.os.clone()],
            vec!["total wall time (s)".into(), format!("{:.2}", runs.seconds)],
            vec![
                "seed of the hemisphere warp speeds".into(),
                format!("{:#x}", runs.warp_speed_seed),
            ],
            vec![
                "equal-time renders (spp chosen from measured speeds)".into(),
                runs.equal_time.as_ref().map_or("—".to_string(), |e| {
                    format!(
                        "target {} s ({}), seed {:#x}: {}",
                        num(Some(e.target_seconds)),
                        e.reference,
                        super::equal_time::EQUAL_TIME_SEED,
                        e.entries
                            .iter()
                            .map(|x| format!("{} {} spp", x.integrator, x.spp))
                            .collect::<Vec<_>>()
                            .join(", ")
                    )
                }),
            ],
            vec![
                "seed of the sampler-health tests".into(),
                runs.health
                    .as_ref()
                    .map_or("—".to_string(), |h| format!("{:#x}", h.seed)),
            ],
        ],
    ));
    let rows: Vec<Vec<String>> = runs
        .runs
        .iter()
        .map(|r| {
            let (status, cells, samples) = match &r.status {
                super::Status::Done { outcome, .. } => {
                    let counts = outcome.table.distinct("samples");
                    (
                        "ran".to_string(),
                        outcome.cells.to_string(),
                        counts.join(" "),
                    )
                }
                super::Status::NotMeasured(why) => {
                    (format!("not yet measured: {why}"), "0".into(), "—".into())
                }
                super::Status::Failed(msg) => (format!("failed: {msg}"), "—".into(), "—".into()),
            };
            vec![
                r.name.clone(),
                format!("{:#x}", r.spec.seed),
                r.spec.repetitions.to_string(),
                cells,
                samples,
                format!("{:.2}", r.seconds),
                status,
            ]
        })
        .collect();
    sec.html(&table(
        &[
            "experiment".into(),
            "seed".into(),
            "repetitions (spec)".into(),
            "cells".into(),
            "sample counts".into(),
            "wall time (s)".into(),
            "status".into(),
        ],
        &rows,
    ));
    sec.html("<p>The same, for programs: <a href=\"manifest.json\">manifest.json</a>.</p>\n");
    sec
}
