//! Renders against their references, as a section shows them: one row per render (its
//! image mean ± standard error, the reference's, the relative MSE and the reference's
//! share of it, the block test's verdict, the efficiency), the references' images and the
//! error maps; renders of `light` are compared with the direct-only reference and say so.

use crate::report::Runs;
use crate::report::against::{ALPHA, Against, Rung, against};
use crate::report::page::{Section, figure_html, num};
use crate::report::references::{DIRECT, Reference};
use crate::report::rows::RenderRow;
use std::path::Path;

/// One render and, where its reference exists, the comparison.
#[derive(Debug, Clone, PartialEq)]
pub struct Versus {
    /// The render.
    pub render: RenderRow,
    /// Against its reference (or why not).
    pub against: Result<Against, String>,
    /// The reference's spp and image, where it exists.
    pub reference: Option<(u64, String, bool)>,
}

/// The target relative MSE of the time-to-target column.
pub const TARGET_REL_MSE: f64 = 1e-2;

/// The widest extrapolation of a measured render time: a time to the target is given
/// within `[shortest/2, 2·longest]` of the measured checkpoints of that integrator and
/// view.
pub const MAX_EXTRAPOLATION: f64 = 2.0;

/// The time a render needs for its own relative MSE to reach a target, from its measured
/// ladder of checkpoints.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TimeToTarget {
    /// Seconds: interpolated between two measured checkpoints, or scaled as 1/time from
    /// the nearest within [`MAX_EXTRAPOLATION`]× of the measured times.
    Within(f64),
    /// More than twice the longest checkpoint, which did not reach the target: that
    /// checkpoint. No figure is extrapolated past the measured range.
    Longer(Rung),
    /// Less than half the shortest checkpoint, which already met the target: that
    /// checkpoint.
    Shorter(Rung),
    /// No checkpoint with a positive own relative MSE and time.
    Unknown,
}

/// The time to an own relative MSE `target` on the measured `ladder` (checkpoints of one
/// integrator on one view, any order).
///
/// # Rule
///
/// A render's own error falls as `1/spp` (its pixels are means of independent samples),
/// and its time grows as `spp`, so between two checkpoints `log(relMSE)` is linear in
/// `log(time)`. Sorted by time, the first checkpoint at or under `target` and the one
/// before it bracket the answer, interpolated linearly in `log relMSE` ↔ `log time`. With
/// no bracket, the nearest checkpoint is scaled as `seconds·own/target` and given only
/// within `[shortest/2, 2·longest]` ([`MAX_EXTRAPOLATION`]); outside, the side and the
/// nearest checkpoint. Checkpoints whose own part is not positive (a render as close to
/// the reference as the reference's own noise) or whose time is not positive are left out.
pub fn time_to_rel_mse(ladder: &[Rung], target: f64) -> TimeToTarget {
    let mut rungs: Vec<Rung> = ladder
        .iter()
        .copied()
        .filter(|r| {
            r.own_rel_mse.is_finite()
                && r.own_rel_mse > 0.0
                && r.seconds.is_finite()
                && r.seconds > 0.0
        })
        .collect();
    rungs.sort_by(|a, b| a.seconds.total_cmp(&b.seconds));
    let (Some(&first), Some(&last)) = (rungs.first(), rungs.last()) else {
        return TimeToTarget::Unknown;
    };
    let scaled = |r: &Rung| r.seconds * r.own_rel_mse / target;
    let checked = |t: f64| (t.is_finite() && t > 0.0).then_some(t);
    match rungs.iter().position(|r| r.own_rel_mse <= target) {
        Some(0) => match checked(scaled(&first)) {
            Some(t) if t * MAX_EXTRAPOLATION >= first.seconds => TimeToTarget::Within(t),
            Some(_) => TimeToTarget::Shorter(first),
            None => TimeToTarget::Unknown,
        },
        Some(k) => {
            let (a, b) = (rungs[k - 1], rungs[k]);
            let slope =
                (b.seconds.ln() - a.seconds.ln()) / (b.own_rel_mse.ln() - a.own_rel_mse.ln());
            let lt = a.seconds.ln() + (target.ln() - a.own_rel_mse.ln()) * slope;
            match checked(lt.exp()) {
                Some(t) => TimeToTarget::Within(t.clamp(a.seconds, b.seconds)),
                None => TimeToTarget::Unknown,
            }
        }
        None => match checked(scaled(&last)) {
            Some(t) if t <= MAX_EXTRAPOLATION * last.seconds => TimeToTarget::Within(t),
            Some(_) => TimeToTarget::Longer(last),
            None => TimeToTarget::Unknown,
        },
    }
}

/// Whether a render is compared with the direct-only reference.
pub fn direct_only(r: &RenderRow) -> bool {
    r.integrator == DIRECT
}

/// Each of `renders` (files in `dir/exp/`) against its reference in `runs`, with the named
/// pixel rectangles `regions`, at the exposure `exposure` gives each render.
pub fn versus(
    runs: &Runs,
    dir: &Path,
    exp: &str,
    renders: &[&RenderRow],
    regions: &[(String, [u32; 4])],
    exposure: &dyn Fn(&RenderRow) -> f64,
) -> Vec<Versus> {
    renders
        .iter()
        .map(|r| {
            let reference: Option<&Reference> = runs.reference(&r.view_key(), direct_only(r));
            Versus {
                render: (*r).clone(),
                against: match reference {
                    Some(rf) => against(dir, exp, r, rf, regions, exposure(r)),
                    None => Err("no reference render for this view".to_string()),
                },
                reference: reference.map(|rf| (rf.wanted.spp, rf.image.clone(), rf.direct_only())),
            }
        })
        .collect()
}

/// A time-to-target cell: the seconds, or the side of the measured range with the nearest
/// checkpoint (its own relative MSE says how far it is from the target; no time is
/// extrapolated past the range).
fn time_cell(t: TimeToTarget) -> String {
    let rung = |r: &Rung| {
        format!(
            "own relMSE {} at {} spp, {} s",
            num(Some(r.own_rel_mse)),
            r.spp,
            num(Some(r.seconds))
        )
    };
    match t {
        TimeToTarget::Within(t) => num(Some(t)),
        TimeToTarget::Longer(r) => format!(
            "> {} s: beyond 2× the longest checkpoint ({})",
            num(Some(MAX_EXTRAPOLATION * r.seconds)),
            rung(&r)
        ),
        TimeToTarget::Shorter(r) => format!(
            "< {} s: below half the shortest checkpoint ({})",
            num(Some(r.seconds / MAX_EXTRAPOLATION)),
            rung(&r)
        ),
        TimeToTarget::Unknown => "—".into(),
    }
}

/// The table of `rows`, then the references' images and the error maps.
pub fn render(sec: &mut Section, rows: &[Versus]) {
    if rows.is_empty() {
        return;
    }
    // The checkpoints of every render of each integrator on each view in `rows`.
    let pooled = |r: &RenderRow| -> Vec<Rung> {
        rows.iter()
            .filter(|w| w.render.integrator == r.integrator && w.render.view_key() == r.view_key())
            .filter_map(|w| w.against.as_ref().ok())
            .flat_map(|a| a.ladder.iter().copied())
            .collect()
    };
    let body: Vec<Vec<String>> = rows
        .iter()
        .map(|v| {
            let r = &v.render;
            let reference = match &v.reference {
                Some((spp, _, true)) => format!("direct-only ({DIRECT}, {spp} spp)"),
                Some((spp, _, false)) => format!("full transport (mis, {spp} spp)"),
                None => "none".into(),
            };
            match &v.against {
                Ok(a) => vec![
                    r.integrator.clone(),
                    r.spp.to_string(),
                    num(r.seconds),
                    a.test.text(),
                    reference,
                    a.reference.text(),
                    format!(
                        "{} ({:.0} % the reference's)",
                        num(Some(a.comparison.rel_mse)),
                        100.0 * a.reference_share.min(1.0)
                    ),
                    if !a.block_test_trusted() {
                        format!(
                            "not trusted: {:.0} % of the noisy pixels have no variance estimate \
                             (too few spp)",
                            100.0 * a.unestimated
                        )
                    } else {
                        let untested = if a.untested_blocks > 0 {
                            format!(", {} untested", a.untested_blocks)
                        } else {
                            String::new()
                        };
                        if a.same() {
                            format!("same (0 of {} blocks{untested})", a.comparison.blocks)
                        } else {
                            format!(
                                "different ({} of {} blocks{untested})",
                                a.rejected_tested, a.comparison.blocks
                            )
                        }
                    },
                    num(a.efficiency),
                    time_cell(time_to_rel_mse(&pooled(r), TARGET_REL_MSE)),
                ],
                Err(e) => vec![
                    r.integrator.clone(),
                    r.spp.to_string(),
                    num(r.seconds),
                    "—".into(),
                    reference,
                    "—".into(),
                    "—".into(),
                    e.clone(),
                    "—".into(),
                    "—".into(),
                ],
            }
        })
        .collect();
    sec.table(
        &[
            "integrator".into(),
            "spp".into(),
            "time (s)".into(),
            "image mean ± s.e.".into(),
            "reference".into(),
            "reference mean ± s.e.".into(),
            "relative MSE vs reference".into(),
            format!("block test (8×8, Šidák, α = {ALPHA})"),
            "efficiency 1/(relMSE × s)".into(),
            format!("time to relMSE {TARGET_REL_MSE} (s)"),
        ],
        &body,
    );
    sec.para(
        "Each render is compared with a reference of the same view, rendered once at many \
         more samples per pixel and cached between reports (report/references.rs): the \
         full-transport integrators with mis, the direct-only light integrator with a \
         direct-only reference (light at high spp), so light is never judged against light \
         it does not compute. The block test asks, per 8×8 block, whether the two images' \
         expected values differ (a z test on the block means with both images' variances, \
         Šidák-corrected over the blocks); a block with a pixel whose variance the render \
         could not estimate (zero where the reference's is not) is left untested, and the \
         whole test is not trusted where more than 10 % of the pixels whose reference \
         varies have zero sample variance in the render (a rare-hit integrator at few spp: \
         no hit in the pixel yet). The \
         relative MSE mean((t − r)²/(r² + 0.01)) includes the reference's own noise, whose \
         share is given. Each render is timed in passes of whole sample batches; after each \
         pass its film is a render at that spp (a checkpoint), compared with the same \
         reference. The time to a relative MSE of 0.01 is read off these measured \
         checkpoints of the integrator on the view: the render's own part (the \
         reference's share taken off) interpolated log–log between the two checkpoints \
         that bracket 0.01 (the own error falls as 1/spp), or scaled as 1/time from the \
         nearest checkpoint within half the shortest to twice the longest; outside that, \
         the cell gives only the bound (more than twice the longest, or less than half the \
         shortest checkpoint's time) and that checkpoint, with no time extrapolated.",
    );
    let ladders: Vec<Vec<String>> = rows
        .iter()
        .filter_map(|v| Some((&v.render, v.against.as_ref().ok()?)))
        .filter(|(_, a)| a.ladder.len() > 1)
        .flat_map(|(r, a)| {
            a.ladder.iter().map(move |k| {
                vec![
                    r.integrator.clone(),
                    r.spp.to_string(),
                    k.spp.to_string(),
                    num(Some(k.seconds)),
                    num(Some(k.rel_mse)),
                    num(Some(k.own_rel_mse)),
                ]
            })
        })
        .collect();
    if !ladders.is_empty() {
        sec.html(
            "<details><summary>The checkpoints of each render against its reference</summary>\n",
        );
        sec.table(
            &[
                "integrator".into(),
                "render spp".into(),
                "checkpoint spp".into(),
                "time (s)".into(),
                "relative MSE".into(),
                "own relative MSE".into(),
            ],
            &ladders,
        );
        sec.html("</details>\n");
    }
    let mut refs: Vec<(String, String)> = Vec::new();
    for v in rows {
        if let Some((spp, img, direct)) = &v.reference
            && !refs.iter().any(|(i, _)| i == img)
        {
            refs.push((
                img.clone(),
                format!(
                    "reference · {} · {spp} spp",
                    if *direct {
                        "direct-only (light)"
                    } else {
                        "full transport (mis)"
                    }
                ),
            ));
        }
    }
    let mut html = String::from("<div class=\"images\">\n");
    for (img, caption) in &refs {
        html.push_str(&figure_html(img, caption));
    }
    for v in rows {
        if let Ok(a) = &v.against
            && let Some(m) = &a.map
        {
            html.push_str(&figure_html(
                m,
                &format!(
                    "{} ({} spp) | reference | per-block z",
                    v.render.integrator, v.render.spp
                ),
            ));
        }
    }
    html.push_str("</div>\n");
    sec.html(&html);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rung(spp: u64, seconds: f64, own: f64) -> Rung {
        Rung {
            spp,
            seconds,
            rel_mse: own + 1e-3,
            own_rel_mse: own,
        }
    }

    /// A ladder following the law exactly, own relMSE `c/spp` at `a·spp` seconds, gives
    /// the known answer `a·c/target` between its checkpoints (to rounding) and within 2×
    /// outside them; beyond, the side and the nearest checkpoint. The planted wrong rule,
    /// linear interpolation of relMSE against time, misses the answer between the same
    /// checkpoints by 4 %, which the same check rejects.
    #[test]
    fn time_to_rel_mse_on_a_one_over_spp_ladder() {
        let (a, c) = (1e-3, 2.0);
        let ladder: Vec<Rung> = (1..=7u64)
            .map(|k| {
                let spp = (16 * k).min(100);
                rung(spp, a * spp as f64, c / spp as f64)
            })
            .collect();
        let known = |target: f64| a * c / target;
        for target in [0.1, 0.05, 0.03, 0.025] {
            let TimeToTarget::Within(t) = time_to_rel_mse(&ladder, target) else {
                panic!("{target}");
            };
            assert!((t / known(target) - 1.0).abs() < 1e-12, "{target}: {t}");
        }
        // Just outside the checkpoints: scaled as 1/time, within 2×.
        assert!(matches!(time_to_rel_mse(&ladder, 0.011),
            TimeToTarget::Within(t) if (t / known(0.011) - 1.0).abs() < 1e-12));
        assert!(matches!(time_to_rel_mse(&ladder, 0.2),
            TimeToTarget::Within(t) if (t / known(0.2) - 1.0).abs() < 1e-12));
        // Beyond: which side, and the nearest checkpoint.
        assert_eq!(
            time_to_rel_mse(&ladder, 0.009),
            TimeToTarget::Longer(ladder[6])
        );
        assert_eq!(
            time_to_rel_mse(&ladder, 0.3),
            TimeToTarget::Shorter(ladder[0])
        );
        // Order does not matter; unusable rungs are left out.
        let mut shuffled = ladder.clone();
        shuffled.reverse();
        shuffled.push(rung(8, 0.0, 1.0));
        shuffled.push(rung(9, 1.0, -0.5));
        assert_eq!(
            time_to_rel_mse(&shuffled, 0.05),
            time_to_rel_mse(&ladder, 0.05)
        );
        assert_eq!(time_to_rel_mse(&[], 0.01), TimeToTarget::Unknown);
        // The planted wrong rule: linear in time between the bracketing checkpoints
        // (32 and 48 spp for 0.05, the answer at 40 spp).
        let linear = |target: f64| {
            let k = ladder.iter().position(|r| r.own_rel_mse <= target).unwrap();
            let (p, q) = (ladder[k - 1], ladder[k]);
            p.seconds
                + (target - p.own_rel_mse) * (q.seconds - p.seconds)
                    / (q.own_rel_mse - p.own_rel_mse)
        };
        let wrong = linear(0.05);
        assert!((wrong / known(0.05) - 1.0).abs() > 1e-12, "{wrong}");
    }
}
