//! Renders against their references, as a section shows them: one row per render (its
//! image mean ± standard error, the reference's, the relative MSE and the reference's
//! share of it, the block test's verdict, the efficiency), the references' images and the
//! error maps; renders of `light` are compared with the direct-only reference and say so.

use crate::report::Runs;
use crate::report::against::{ALPHA, Against, against};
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
/// within `[shortest/2, 2·longest]` of the renders of that integrator and view.
pub const MAX_EXTRAPOLATION: f64 = 2.0;

/// Seconds for a render whose own relative MSE (the part that is not the reference's) is
/// `own_rel_mse` after `seconds` to reach `target`: the render's error falls as 1/spp, so
/// `seconds·own_rel_mse/target`. `Ok` within [`MAX_EXTRAPOLATION`]× of the measured times
/// `[lo, hi]`, `Err` with the extrapolated value outside (or `Err(None)` when it has none).
pub fn time_to_rel_mse(
    own_rel_mse: f64,
    seconds: f64,
    target: f64,
    (lo, hi): (f64, f64),
) -> Result<f64, Option<f64>> {
    let t = seconds * own_rel_mse / target;
    if !(t.is_finite() && t > 0.0) {
        return Err(None);
    }
    if t * MAX_EXTRAPOLATION < lo || t > MAX_EXTRAPOLATION * hi {
        Err(Some(t))
    } else {
        Ok(t)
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

/// The table of `rows`, then the references' images and the error maps.
pub fn render(sec: &mut Section, rows: &[Versus]) {
    if rows.is_empty() {
        return;
    }
    // Each integrator's measured render times of each view in `rows`.
    let range = |r: &RenderRow| {
        let times = rows
            .iter()
            .filter(|w| w.render.integrator == r.integrator && w.render.view_key() == r.view_key())
            .filter_map(|w| w.render.seconds);
        times.fold((f64::INFINITY, 0.0f64), |(lo, hi), t| {
            (lo.min(t), hi.max(t))
        })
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
                    match r.seconds {
                        Some(s) => {
                            let own = a.comparison.rel_mse * (1.0 - a.reference_share.min(1.0));
                            match time_to_rel_mse(own, s, TARGET_REL_MSE, range(r)) {
                                Ok(t) => num(Some(t)),
                                Err(Some(t)) => format!(
                                    "outside 2× the measured {}–{} s ({} extrapolated)",
                                    num(Some(range(r).0)),
                                    num(Some(range(r).1)),
                                    num(Some(t))
                                ),
                                Err(None) => "—".into(),
                            }
                        }
                        None => "—".into(),
                    },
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
         share is given. The time to a relative MSE of 0.01 scales the render's own part \
         (without the reference's share) as 1/time, and is given only within 2× of the \
         times this integrator was measured at on this view; outside, the value is marked \
         as extrapolated.",
    );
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

    /// Own relative MSE 0.04 after 1 s reaches 0.01 at 4 s: given for measured times
    /// 0.5–2 s (4 = 2·2), marked for 0.5–1.9 s and for 9–10 s (4 < 9/2); no error gives none.
    #[test]
    fn time_to_rel_mse_within_twice_the_measured_range() {
        assert_eq!(time_to_rel_mse(0.04, 1.0, 0.01, (0.5, 2.0)), Ok(4.0));
        assert_eq!(time_to_rel_mse(0.04, 1.0, 0.01, (0.5, 1.9)), Err(Some(4.0)));
        assert_eq!(
            time_to_rel_mse(0.04, 1.0, 0.01, (9.0, 10.0)),
            Err(Some(4.0))
        );
        assert_eq!(time_to_rel_mse(0.04, 1.0, 0.01, (8.0, 10.0)), Ok(4.0));
        assert_eq!(time_to_rel_mse(0.0, 1.0, 0.01, (0.5, 2.0)), Err(None));
    }
}
