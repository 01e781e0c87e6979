//! Section 2, the question of the Path tracing lecture: how the noise of hemisphere
//! sampling and of light sampling changes as the light shrinks (`variance-vs-light-size`):
//! fitted slopes of relative variance against light radius, classified, and the shadow
//! scene's geometric region counts.

use super::experiment::Experiment;
use super::versus::{self, Versus};
use crate::experiment::evaluate::read_pfm;
use crate::experiment::figure::CurveFit;
use crate::experiment::results::{PowerFit, Value};
use crate::report::Runs;
use crate::report::page::{Section, figure_html, num};
use crate::report::rows::{RenderRow, Rows, ShadowPixels};
use crate::stats::mean_test::Verdict;
use crate::tracer::image_io::png_bytes;
use std::path::Path;

/// The experiment.
pub const NAME: &str = "variance-vs-light-size";

/// Slope of relative variance per sample against light radius below which a curve grows as
/// the light shrinks: a curve grows when its interval's top is below it, does not grow when
/// its interval's bottom is above it, and is undetermined otherwise.
pub const GROWTH_SLOPE: f64 = -0.5;

/// One fitted slope of a curve in one figure.
#[derive(Debug, Clone, PartialEq)]
pub struct Slope {
    /// The figure's name.
    pub figure: String,
    /// The fit.
    pub fit: PowerFit,
    /// The theory's slope fitted on the same points, where theory exists.
    pub theory: Option<f64>,
}

/// A curve (estimator or region) and its slopes over the figures.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    /// The curve's label.
    pub group: String,
    /// Its slopes, in figure order.
    pub slopes: Vec<Slope>,
}

/// The curves by how their variance follows the light's radius.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Growth {
    /// Clearly grows as the light shrinks.
    pub grows: Vec<Curve>,
    /// Clearly does not.
    pub bounded: Vec<Curve>,
    /// Interval too wide, or no interval.
    pub unclear: Vec<Curve>,
}

impl Growth {
    /// Classifies every fit of `figures` (name, fits): a curve seen in several figures is
    /// listed once per class it falls in, with its slopes there. Curves not fitted (fewer
    /// than two usable points) are left out.
    pub fn classify<'a>(figures: impl IntoIterator<Item = (&'a str, &'a [CurveFit])>) -> Growth {
        let mut g = Growth::default();
        for (figure, fits) in figures {
            for f in fits {
                let Some(fit) = &f.fit else { continue };
                let group = &f.group;
                let list = match fit.slope_ci {
                    Some((_, hi)) if hi < GROWTH_SLOPE => &mut g.grows,
                    Some((lo, _)) if lo > GROWTH_SLOPE => &mut g.bounded,
                    _ => &mut g.unclear,
                };
                let slope = Slope {
                    figure: figure.to_string(),
                    fit: *fit,
                    theory: f.theory.map(|t| t.slope),
                };
                match list.iter_mut().find(|c| &c.group == group) {
                    Some(c) => c.slopes.push(slope),
                    None => list.push(Curve {
                        group: group.clone(),
                        slopes: vec![slope],
                    }),
                }
            }
        }
        g
    }

    /// Whether the measurement shows the lecture's contrast: a hemisphere curve grows and a
    /// light-sampling curve does not.
    pub fn shows_the_contrast(&self) -> bool {
        self.grows.iter().any(|c| c.group.contains("hemisphere"))
            && self.bounded.iter().any(|c| c.group.starts_with("light"))
    }

    fn is_empty(&self) -> bool {
        self.grows.is_empty() && self.bounded.is_empty() && self.unclear.is_empty()
    }
}

/// Which part of the scene a render sees.
#[derive(Debug, Clone, PartialEq)]
pub enum ViewKind {
    /// The scene's own camera.
    Whole,
    /// A camera zoomed on a point.
    Zoomed {
        /// The point looked at, as the spec gave it.
        look_at: String,
        /// The field of view, degrees.
        fov_deg: f64,
    },
}

/// The region counts of one view and light radius.
#[derive(Debug, Clone, PartialEq)]
pub struct RegionCounts {
    /// The view.
    pub view: ViewKind,
    /// `W×H` as the spec gave them.
    pub pixels: String,
    /// The light's radius.
    pub light_radius: Option<f64>,
    /// The counts.
    pub counts: ShadowPixels,
}

/// An estimate whose verdict is `unreliable`: drawn hollow, never fitted.
#[derive(Debug, Clone, PartialEq)]
pub struct Unreliable {
    /// The case.
    pub case: String,
    /// The estimator.
    pub estimator: String,
    /// The light's radius.
    pub radius: Option<f64>,
    /// Samples.
    pub samples: u64,
    /// The measured `Var/E²`.
    pub rel_variance: Option<f64>,
    /// The exact `Var/E²`.
    pub theory: Option<f64>,
    /// Whether it entered a fit (it must not).
    pub in_fit: Option<bool>,
    /// The verdict's reasons.
    pub reasons: String,
}

/// The radius the strip's exposure is normalised to: the shipped shadow scene's light.
pub const STRIP_RADIUS: f64 = 0.5;

/// One render of the strip: the whole view at one radius by one integrator, its image at
/// the exposure of a light of radius [`STRIP_RADIUS`] and equal emitted power, and its
/// comparison with the reference at that radius.
#[derive(Debug, Clone, PartialEq)]
pub struct StripImage {
    /// The light's radius.
    pub radius: f64,
    /// The exposure the image was scaled by, `(0.5/r)²`.
    pub exposure: f64,
    /// The exposure-normalised PNG, relative to the page.
    pub image: Option<String>,
    /// The render against its reference.
    pub versus: Versus,
}

/// What the section shows.
#[derive(Debug, Clone, PartialEq)]
pub struct Findings {
    /// The lecture's picture: the whole view's renders as the light shrinks.
    pub strip: Vec<StripImage>,
    /// One row per view and radius (first render of each).
    pub regions: Vec<RegionCounts>,
    /// The fitted slopes, classified.
    pub growth: Growth,
    /// Estimates with zero relative variance (not on a log axis).
    pub zero_variance: usize,
    /// The estimates whose verdict is `unreliable`, in row order.
    pub unreliable: Vec<Unreliable>,
    /// Fits with a theory slope: how many, and in how many the measured interval holds it.
    pub theory_agreement: (usize, usize),
}

/// The strip: every whole-view render of the shadow scene (no zoom), its PNG rescaled by
/// `(0.5/r)²` from its PFM into `dir/NAME/renders/STEM.exposed.png`, against the
/// reference at its radius.
pub fn strip(runs: &Runs, rows: &Rows, dir: &Path) -> Vec<StripImage> {
    let whole: Vec<&RenderRow> = rows
        .renders()
        .filter(|r| r.view.fov_deg.is_none() && r.view.light_radius.is_some())
        .collect();
    let vs = versus::versus(runs, dir, NAME, &whole, &[], &|r| {
        r.view
            .light_radius
            .as_ref()
            .and_then(Value::as_f64)
            .map_or(1.0, |radius| (STRIP_RADIUS / radius).powi(2))
    });
    whole
        .iter()
        .zip(vs)
        .filter_map(|(r, v)| {
            let radius = r.view.light_radius.as_ref()?.as_f64()?;
            let exposure = (STRIP_RADIUS / radius).powi(2);
            let stem = r.image.strip_suffix(".png")?;
            let folder = dir.join(NAME);
            let image = read_pfm(&folder.join(format!("{stem}.pfm")))
                .ok()
                .and_then(|img| {
                    let data: Vec<f64> = img.data.iter().map(|&v| v as f64 * exposure).collect();
                    let png = png_bytes(img.width as u32, img.height as u32, &data).ok()?;
                    let rel = format!("{stem}.exposed.png");
                    crate::output::interrupt::write(&folder.join(&rel), png).ok()?;
                    Some(format!("{NAME}/{rel}"))
                });
            Some(StripImage {
                radius,
                exposure,
                image,
                versus: v,
            })
        })
        .collect()
}

/// The findings from the run's rows and its figures' fits.
pub fn findings<'a>(
    rows: &Rows,
    figures: impl IntoIterator<Item = (&'a str, &'a [CurveFit])> + Clone,
) -> Findings {
    let text = |v: &Option<Value>| v.as_ref().map(Value::text).unwrap_or_default();
    let mut seen: Vec<(ViewKind, String)> = Vec::new();
    let mut regions = Vec::new();
    for r in rows.renders() {
        let Some(counts) = r.shadow else { continue };
        let view = match r.view.fov_deg.as_ref().and_then(Value::as_f64) {
            Some(fov_deg) => ViewKind::Zoomed {
                look_at: text(&r.view.look_at),
                fov_deg,
            },
            None => ViewKind::Whole,
        };
        let key = (view.clone(), text(&r.view.light_radius));
        if seen.contains(&key) {
            continue;
        }
        seen.push(key);
        regions.push(RegionCounts {
            view,
            pixels: format!("{}×{}", text(&r.view.width), text(&r.view.height)),
            light_radius: r.view.light_radius.as_ref().and_then(Value::as_f64),
            counts,
        });
    }
    let mut agreement = (0, 0);
    for (_, fits) in figures.clone() {
        for f in fits {
            if let Some(ok) = f.agrees_with_theory() {
                agreement.0 += 1;
                agreement.1 += usize::from(ok);
            }
        }
    }
    Findings {
        strip: Vec::new(),
        regions,
        growth: Growth::classify(figures),
        zero_variance: rows
            .estimates()
            .filter(|e| e.rel_variance == Some(0.0))
            .count(),
        unreliable: rows
            .estimates()
            .filter(|e| e.verdict == Some(Verdict::Unreliable))
            .map(|e| Unreliable {
                case: e.case.clone(),
                estimator: e.estimator.clone(),
                radius: e.params.radius.as_ref().and_then(Value::as_f64),
                samples: e.samples,
                rel_variance: e.rel_variance,
                theory: e.theory_rel_variance,
                in_fit: e.in_fit,
                reasons: e.reasons.clone().unwrap_or_default(),
            })
            .collect(),
        theory_agreement: agreement,
    }
}

/// The section; writes the strip's images in `dir`.
pub fn section(runs: &Runs, dir: &Path) -> Section {
    let exp = Experiment::of(runs, NAME);
    let f = exp.done().zip(exp.rows()).map(|(d, rows)| {
        let mut f = findings(
            rows,
            d.outcome
                .figures
                .iter()
                .map(|f| (f.name.as_str(), f.fits.as_slice())),
        );
        f.strip = strip(runs, rows, dir);
        f
    });
    render(&exp, f.as_ref())
}

/// The strip: one row of images per integrator, the radius falling to the right; each
/// image's caption has its block test against the reference.
fn strip_html(sec: &mut Section, strip: &[StripImage]) {
    if strip.iter().all(|s| s.image.is_none()) {
        return;
    }
    let mut integrators: Vec<String> = Vec::new();
    for s in strip {
        if !integrators.contains(&s.versus.render.integrator) {
            integrators.push(s.versus.render.integrator.clone());
        }
    }
    sec.para(
        "The Path tracing lecture's picture: the shadow scene as the light shrinks, every image scaled \
         to the exposure of the shipped light (radius 0.5) of equal emitted power, (0.5/r)², \
         so that only the noise changes along a row. Hemisphere sampling gets noisier and \
         noisier as the light shrinks; light sampling does not (its noise stays in the \
         penumbra, which narrows); mis follows light sampling. Under each image: its test \
         against the reference of its radius (the relative MSE at this exposure).",
    );
    for integrator in &integrators {
        let mut row: Vec<&StripImage> = strip
            .iter()
            .filter(|s| &s.versus.render.integrator == integrator)
            .collect();
        row.sort_by(|a, b| b.radius.total_cmp(&a.radius));
        let mut html = String::from("<div class=\"images\">\n");
        for s in row {
            let Some(img) = &s.image else { continue };
            let verdict = match &s.versus.against {
                Ok(a) if !a.block_test_trusted() => format!(
                    "relMSE {}; block test not trusted ({:.0} % of the noisy pixels without \
                     a variance estimate at this spp)",
                    num(Some(a.comparison.rel_mse)),
                    100.0 * a.unestimated
                ),
                Ok(a) if a.same() => format!(
                    "same as reference ({} blocks), relMSE {}",
                    a.comparison.blocks,
                    num(Some(a.comparison.rel_mse))
                ),
                Ok(a) => format!(
                    "differs in {} of {} blocks, relMSE {}",
                    a.rejected_tested,
                    a.comparison.blocks,
                    num(Some(a.comparison.rel_mse))
                ),
                Err(e) => e.clone(),
            };
            html.push_str(&figure_html(
                img,
                &format!(
                    "{integrator} · r = {} · {} spp · exposure ×{} · {verdict}",
                    num(Some(s.radius)),
                    s.versus.render.spp,
                    num(Some(s.exposure))
                ),
            ));
        }
        html.push_str("</div>\n");
        sec.html(&html);
    }
    let rows: Vec<Versus> = strip.iter().map(|s| s.versus.clone()).collect();
    versus::render(sec, &rows);
}

/// The section's HTML from the experiment's state and, where it ran, its findings.
pub fn render(exp: &Experiment<'_>, f: Option<&Findings>) -> Section {
    let mut sec = Section::new(
        "light-size",
        "The Path tracing lecture's question: shrinking the light",
        "With hemisphere sampling, if the light shrinks toward a point the image gets noisier \
         and noisier. What happens with light sampling, and why?",
    );
    if !exp.render(&mut sec) {
        return sec;
    }
    let Some(f) = f else { return sec };
    strip_html(&mut sec, &f.strip);
    sec.para(
        "Theory of the traced curves: over the fully lit pixels the direct-only light \
         integrator has an exact per-sample variance (report/traced_theory.rs): the spread \
         of the irradiance over each pixel's footprint, which does not depend on the light's \
         radius, plus the light sample's, which grows as r⁴ — the floor at small radii is \
         the pixel footprint, not the light. It is drawn dashed. Hemisphere and mis also \
         carry light after a bounce (from the blocker and the ground), and the penumbra \
         depends on the visible part of the light; no closed form covers those, so they have \
         no theory curve, and the lit figure fits no single power law.",
    );
    sec.para(
        "The disk sinking through the horizon (figure disk-horizon): a disk facing the \
         receiver from the side, its centre lowered from above the receiver's horizon to \
         below it. While the horizon cuts it, only the part above lights the receiver: the \
         exact irradiance is Lambert's contour integral over the visible arc of the rim and \
         the horizon chord, and the exact variances (dashed) integrate only that part. Light \
         sampling still draws points on the whole disk, and those below the horizon score \
         zero, so its relative variance grows as the disk sinks, as the hemisphere \
         techniques' do; the MIS estimators follow the better of their two techniques.",
    );
    region_counts(&mut sec, &f.regions);
    if f.growth.is_empty() {
        sec.para("No fitted slopes: the figures had too few positive points to fit.");
    } else {
        let why = if f.growth.shows_the_contrast() {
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
            curves_text(&f.growth.grows),
            curves_text(&f.growth.bounded),
            curves_text(&f.growth.unclear)
        ));
    }
    let (with_theory, agree) = f.theory_agreement;
    if with_theory > 0 {
        sec.para(&format!(
            "Against theory: the exact relative variance of every estimator is drawn dashed \
             (closed forms where known, deterministic quadrature for MIS and off-axis lights, \
             see experiment::exact_variance); the same power law fitted to the exact values at \
             the fitted points gives the theory's slope beside each measured one. In {agree} \
             of {with_theory} fits the measured 95 % interval holds the theory's slope."
        ));
    }
    if f.zero_variance > 0 {
        sec.para(&format!(
            "{} estimate(s) had zero sample variance (no sample found the light, or a \
             zero-variance estimator); they are drawn as ▽ on the bottom edge, and the exact \
             curves (dashed) show where they belong.",
            f.zero_variance
        ));
    }
    unreliable_table(&mut sec, &f.unreliable);
    sec
}

/// The estimates whose verdict is `unreliable`, one row per case and estimator: the
/// radii, the measured value against the exact one, and the verdict's first reason.
fn unreliable_table(sec: &mut Section, u: &[Unreliable]) {
    if u.is_empty() {
        sec.para("No estimate's verdict is unreliable.");
        return;
    }
    let fitted = u.iter().filter(|x| x.in_fit == Some(true)).count();
    sec.para(&format!(
        "{} estimate(s) have the verdict unreliable: they are drawn hollow, without an \
         interval, and left out of every fit ({fitted} of them in a fit). Where the rare \
         large values of a rare-hit estimator were not drawn, its measured relative \
         variance lies below the exact curve, which continues where the points stop. Per \
         case and estimator (measured / exact over the radii listed; the first reason \
         given, with the number of estimates that gave it):",
        u.len()
    ));
    let mut groups: Vec<(String, String, Vec<&Unreliable>)> = Vec::new();
    for x in u {
        match groups
            .iter_mut()
            .find(|g| g.0 == x.case && g.1 == x.estimator)
        {
            Some(g) => g.2.push(x),
            None => groups.push((x.case.clone(), x.estimator.clone(), vec![x])),
        }
    }
    let rows: Vec<Vec<String>> = groups
        .iter()
        .map(|(case, estimator, xs)| {
            let radii: Vec<f64> = xs.iter().filter_map(|x| x.radius).collect();
            let lo = radii.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = radii.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let ratios: Vec<f64> = xs
                .iter()
                .filter_map(|x| match (x.rel_variance, x.theory) {
                    (Some(m), Some(t)) if t > 0.0 => Some(m / t),
                    _ => None,
                })
                .collect();
            let rlo = ratios.iter().copied().fold(f64::INFINITY, f64::min);
            let rhi = ratios.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            // Reasons alike up to their numbers count as one (the first one's text shown).
            let shape = |r: &str| -> String {
                r.chars()
                    .filter(|c| !c.is_ascii_digit() && *c != '.' && *c != 'e')
                    .collect()
            };
            let mut reasons: Vec<(String, String, usize)> = Vec::new();
            for x in xs {
                let first = x.reasons.split("; ").next().unwrap_or("").to_string();
                let key = shape(&first);
                match reasons.iter_mut().find(|r| r.1 == key) {
                    Some(r) => r.2 += 1,
                    None => reasons.push((first, key, 1)),
                }
            }
            vec![
                case.clone(),
                estimator.clone(),
                xs.len().to_string(),
                if radii.is_empty() {
                    "—".into()
                } else {
                    format!("{} – {}", num(Some(lo)), num(Some(hi)))
                },
                if ratios.is_empty() {
                    "—".into()
                } else {
                    format!("{} – {}", num(Some(rlo)), num(Some(rhi)))
                },
                reasons
                    .iter()
                    .map(|(r, _, k)| match k {
                        1 => r.clone(),
                        k => format!("{r} (and {} alike)", k - 1),
                    })
                    .collect::<Vec<_>>()
                    .join("; "),
            ]
        })
        .collect();
    sec.table(
        &[
            "case".into(),
            "estimator".into(),
            "estimates".into(),
            "radii".into(),
            "measured / exact Var/E²".into(),
            "why unreliable (first reason)".into(),
        ],
        &rows,
    );
}

fn curves_text(curves: &[Curve]) -> String {
    if curves.is_empty() {
        return "none".to_string();
    }
    curves
        .iter()
        .map(|c| {
            let slopes: Vec<String> = c
                .slopes
                .iter()
                .map(|s| match s.fit.slope_ci {
                    Some((lo, hi)) => {
                        format!("{} {:.2} [{:.2}, {:.2}]", s.figure, s.fit.slope, lo, hi)
                    }
                    None => format!("{} {:.2}, {} points", s.figure, s.fit.slope, s.fit.n),
                } + &match s.theory {
                    Some(t) => format!(", theory {t:.2}"),
                    None => String::new(),
                })
                .collect();
            format!("{} ({})", c.group, slopes.join("; "))
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// The geometric regions' pixel counts of each shadow-scene render, and how they were found.
fn region_counts(sec: &mut Section, regions: &[RegionCounts]) {
    if regions.is_empty() {
        return;
    }
    let rows: Vec<Vec<String>> = regions
        .iter()
        .map(|r| {
            vec![
                match &r.view {
                    ViewKind::Whole => "whole view".to_string(),
                    ViewKind::Zoomed { look_at, fov_deg } => format!(
                        "zoomed on {look_at} (field of view {}°)",
                        num(Some(*fov_deg))
                    ),
                },
                r.pixels.clone(),
                num(r.light_radius),
                r.counts.lit.to_string(),
                r.counts.penumbra.to_string(),
                r.counts.umbra.to_string(),
            ]
        })
        .collect();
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
    sec.table(
        &[
            "view".into(),
            "pixels".into(),
            "light radius".into(),
            "fully lit".into(),
            "penumbra".into(),
            "umbra".into(),
        ],
        &rows,
    );
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::rows::{EstimateRow, RenderRow, ResultRow, View};

    fn fit(group: &str, slope: f64, ci: Option<(f64, f64)>) -> CurveFit {
        CurveFit {
            group: group.to_string(),
            regime: crate::experiment::spec::Regime {
                name: String::new(),
                x_min: None,
                x_max: None,
            },
            fit: Some(PowerFit {
                slope,
                slope_ci: ci,
                intercept: 0.0,
                n: 5,
            }),
            theory: None,
            used: vec![],
            left_out: vec![],
        }
    }

    #[test]
    fn slopes_are_classified_against_minus_one_half() {
        let a = vec![
            fit("uniform-hemisphere", -2.0, Some((-2.2, -1.8))),
            fit("light-area", 0.1, Some((-0.2, 0.4))),
            fit("mis-balance", -0.5, Some((-0.9, -0.1))),
        ];
        let b = vec![fit("uniform-hemisphere", -1.9, None)];
        let g = Growth::classify([("lit", a.as_slice()), ("penumbra", b.as_slice())]);
        let names = |c: &[Curve]| c.iter().map(|c| c.group.clone()).collect::<Vec<_>>();
        assert_eq!(names(&g.grows), ["uniform-hemisphere"]);
        assert_eq!(names(&g.bounded), ["light-area"]);
        assert_eq!(names(&g.unclear), ["mis-balance", "uniform-hemisphere"]);
        assert!(g.shows_the_contrast());
        assert_eq!(
            curves_text(&g.unclear),
            "mis-balance (lit -0.50 [-0.90, -0.10]), uniform-hemisphere (penumbra -1.90, 5 points)"
        );
    }

    #[test]
    fn one_region_row_per_view_and_radius_and_zero_variances_counted() {
        let shadow = |radius: f64, fov: Option<f64>, lit: u64| {
            ResultRow::Render(RenderRow {
                view: View {
                    light_radius: Some(Value::Num(radius)),
                    fov_deg: fov.map(Value::Num),
                    look_at: fov.map(|_| Value::Text("0.75,0,0".into())),
                    width: Some(Value::Num(64.0)),
                    height: Some(Value::Num(64.0)),
                },
                shadow: Some(ShadowPixels {
                    lit,
                    penumbra: 1,
                    umbra: 2,
                }),
                ..RenderRow::default()
            })
        };
        let zero = ResultRow::Estimate(EstimateRow {
            rel_variance: Some(0.0),
            ..EstimateRow::default()
        });
        let rows = Rows {
            rows: vec![
                shadow(0.5, None, 100),
                shadow(0.5, None, 999), // same view and radius: not listed again
                shadow(0.5, Some(10.0), 7),
                shadow(0.1, None, 50),
                zero,
            ],
            non_finite: 0,
        };
        let f = findings(&rows, std::iter::empty());
        let got: Vec<(ViewKind, Option<f64>, u64)> = f
            .regions
            .iter()
            .map(|r| (r.view.clone(), r.light_radius, r.counts.lit))
            .collect();
        assert_eq!(
            got,
            vec![
                (ViewKind::Whole, Some(0.5), 100),
                (
                    ViewKind::Zoomed {
                        look_at: "0.75,0,0".into(),
                        fov_deg: 10.0
                    },
                    Some(0.5),
                    7
                ),
                (ViewKind::Whole, Some(0.1), 50),
            ]
        );
        assert_eq!(f.regions[0].pixels, "64×64");
        assert_eq!(f.zero_variance, 1);
    }
}
