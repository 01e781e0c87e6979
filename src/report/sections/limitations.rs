//! Section 9, the limitations the Path tracing lecture ends on (`limitations`): a caustic
//! (light reaching the floor only through a specular surface), a point light beside a small
//! area light, an environment light, and a glossy plate whose Phong exponent is swept (the
//! bsdf-versus-light-sampling crossover), each scene rendered by its integrators and each
//! render compared with a reference of its view ([`super::versus`]); the caustic's pixels
//! are compared region against region, mean ± standard error, with a z test per integrator
//! (two-sided, family-wise `α = 0.01`, Šidák over the integrators of the scene).

use super::experiment::Experiment;
use super::gallery::Gallery;
use super::versus::{self, Versus};
use crate::report::Runs;
use crate::report::against::MeanSe;
use crate::report::page::{Section, num};
use crate::report::rows::{RenderRow, Rows};
use crate::stats::mean_test::two_sided_p;
use std::path::Path;

/// The experiment.
pub const NAME: &str = "limitations";

/// The family-wise level of the region tests of one scene.
pub const ALPHA: f64 = 0.01;

/// One integrator's mean over a named region against the reference's.
#[derive(Debug, Clone, PartialEq)]
pub struct RegionRow {
    /// The region.
    pub region: String,
    /// The integrator.
    pub integrator: String,
    /// Its spp.
    pub spp: u64,
    /// Its mean over the region.
    pub test: MeanSe,
    /// The reference's.
    pub reference: MeanSe,
    /// Whether the reference is the direct-only one.
    pub direct_only: bool,
    /// `z` of the difference.
    pub z: f64,
    /// Its two-sided p-value.
    pub p_value: f64,
    /// Whether it is below the Šidák level of the scene's family.
    pub differs: bool,
}

/// One scene of the section.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneFindings {
    /// The scene file.
    pub scene: String,
    /// Its images.
    pub gallery: Gallery,
    /// Each render against its reference.
    pub versus: Vec<Versus>,
    /// The named regions, render by render.
    pub regions: Vec<RegionRow>,
    /// The per-test level of the region tests (Šidák over them).
    pub region_alpha: f64,
}

/// What the section shows.
#[derive(Debug, Clone, PartialEq)]
pub struct Findings {
    /// Scene by scene, in the spec's order.
    pub scenes: Vec<SceneFindings>,
}

/// The region rows of `versus` (the regions each comparison computed).
pub fn region_rows(versus: &[Versus]) -> (Vec<RegionRow>, f64) {
    let tests = versus
        .iter()
        .filter_map(|v| v.against.as_ref().ok())
        .map(|a| a.regions.len())
        .sum::<usize>()
        .max(1);
    let level = crate::stats::sidak::sidak_alpha(ALPHA, tests);
    let mut rows = Vec::new();
    for v in versus {
        let Ok(a) = &v.against else { continue };
        for g in &a.regions {
            let z = g.z();
            let p = two_sided_p(z);
            rows.push(RegionRow {
                region: g.name.clone(),
                integrator: v.render.integrator.clone(),
                spp: v.render.spp,
                test: g.test,
                reference: g.reference,
                direct_only: a.direct_only,
                z,
                p_value: p,
                differs: p < level,
            });
        }
    }
    (rows, level)
}

/// The section's findings from the run; writes the galleries and error maps in `dir`.
pub fn findings(
    runs: &Runs,
    rows: &Rows,
    spec_regions: &[(String, String, [u32; 4])],
    dir: &Path,
) -> Findings {
    let renders: Vec<&RenderRow> = rows.renders().collect();
    let mut scenes: Vec<String> = Vec::new();
    for r in &renders {
        if !scenes.contains(&r.scene) {
            scenes.push(r.scene.clone());
        }
    }
    Findings {
        scenes: scenes
            .into_iter()
            .map(|scene| {
                let mine: Vec<&RenderRow> = renders
                    .iter()
                    .copied()
                    .filter(|r| r.scene == scene)
                    .collect();
                let regions: Vec<(String, [u32; 4])> = spec_regions
                    .iter()
                    .filter(|(s, _, _)| *s == scene)
                    .map(|(_, n, rect)| (n.clone(), *rect))
                    .collect();
                let versus = versus::versus(runs, dir, NAME, &mine, &regions, &|_| 1.0);
                let (region_rows, region_alpha) = region_rows(&versus);
                SceneFindings {
                    gallery: Gallery::build(dir, NAME, &mine),
                    versus,
                    regions: region_rows,
                    region_alpha,
                    scene,
                }
            })
            .collect(),
    }
}

/// The section.
pub fn section(runs: &Runs, dir: &Path) -> Section {
    let exp = Experiment::of(runs, NAME);
    let f = exp.done().zip(exp.rows()).map(|(d, rows)| {
        let spec_regions: Vec<(String, String, [u32; 4])> = d
            .outcome
            .spec
            .sweeps
            .iter()
            .flat_map(|s| {
                s.regions
                    .iter()
                    .map(move |g| (s.case.clone(), g.name.clone(), g.rect))
            })
            .collect();
        findings(runs, rows, &spec_regions, dir)
    });
    render(&exp, f.as_ref())
}

/// What a scene shows, in a sentence.
fn scene_title(scene: &str) -> &'static str {
    if scene.contains("caustic") {
        "A caustic: a glass sphere over a floor under a small sphere light"
    } else if scene.contains("point-light") {
        "A point light beside a small disk light"
    } else if scene.contains("environment") {
        "An environment light over a matte and a glossy sphere"
    } else if scene.contains("glossy") {
        "A glossy plate under a disk light, its Phong exponent swept"
    } else {
        "Another scene"
    }
}

/// What the integrators can and cannot find in a scene, as the tracer implements them.
fn scene_note(scene: &str) -> &'static str {
    if scene.contains("caustic") {
        "Light reaches the caustic only along light → glass → glass → floor. light \
         (direct only) takes one light sample at the floor, which the glass blocks, so it \
         cannot see the caustic at all; hemisphere and bsdf find it when a sampled \
         direction happens to pass through the glass to the small light; nee and mis find \
         it the same way (emission met after a specular bounce is counted, since no light \
         sample was taken there)."
    } else if scene.contains("point-light") {
        "A point light is a delta light: no sampled direction ever hits it, so hemisphere \
         and bsdf miss its light entirely and converge to the disk light's part alone; light, \
         nee and mis connect to it by light sampling."
    } else if scene.contains("environment") {
        "The environment map is importance-sampled by its tabulated L·sin θ in light, nee and \
         mis; hemisphere and bsdf find it only by their sampled directions escaping the \
         scene, which works here (the whole sky is bright) but is noisier around the sun."
    } else if scene.contains("glossy") {
        "The plate reflects the light in its mirror direction (one bounce: every integrator \
         computes direct light here). A low Phong exponent spreads the lobe far wider than \
         the light, so a BSDF-sampled direction rarely meets it and light sampling wins; a \
         high exponent narrows the lobe inside the light's solid angle, where light samples \
         mostly fall outside the lobe and BSDF sampling wins; mis follows the better of \
         the two on both sides (Veach 1997, fig. 9.2). The figure above draws the crossover."
    } else {
        ""
    }
}

/// The section's HTML from the experiment's state and, where it ran, its findings.
pub fn render(exp: &Experiment<'_>, f: Option<&Findings>) -> Section {
    let mut sec = Section::new(
        "limitations",
        "The Path tracing lecture's limitations: caustics, point lights, environment light, glossy \
         reflection",
        "Which integrators find light that arrives through a specular surface, from a point \
         light or from an environment, and how close is each image to a reference?",
    );
    if !exp.render(&mut sec) {
        return sec;
    }
    let Some(f) = f else { return sec };
    for s in &f.scenes {
        sec.html(&format!("<h3>{}</h3>\n", scene_title(&s.scene)));
        s.gallery.render(&mut sec);
        versus::render(&mut sec, &s.versus);
        let note = scene_note(&s.scene);
        if !note.is_empty() {
            sec.para(note);
        }
        if !s.regions.is_empty() {
            region_table(&mut sec, s);
        }
        let parts: Vec<String> = s
            .versus
            .iter()
            .filter_map(|v| {
                let a = v.against.as_ref().ok()?;
                let d = a.test.mean - a.reference.mean;
                let z = a.test.z_against(&a.reference);
                Some(format!(
                    "{} {} vs {} ({:+.2} %, z = {:.1}{})",
                    v.render.integrator,
                    a.test.text(),
                    a.reference.text(),
                    100.0 * d / a.reference.mean,
                    z,
                    if a.direct_only {
                        ", against the direct-only reference"
                    } else {
                        ""
                    }
                ))
            })
            .collect();
        if !parts.is_empty() {
            sec.answer(&format!(
                "Image means ± standard errors against the reference: {}. A difference of a \
                 few standard errors is noise, not a ranking; the block test above says \
                 whether an image differs from its reference anywhere.",
                parts.join("; ")
            ));
        }
    }
    sec
}

fn region_table(sec: &mut Section, s: &SceneFindings) {
    let rows: Vec<Vec<String>> = s
        .regions
        .iter()
        .map(|g| {
            vec![
                g.region.clone(),
                g.integrator.clone(),
                g.spp.to_string(),
                g.test.text(),
                format!(
                    "{}{}",
                    g.reference.text(),
                    if g.direct_only { " (direct-only)" } else { "" }
                ),
                if g.reference.mean == 0.0 {
                    if g.test.mean == 0.0 {
                        "both exactly 0".into()
                    } else {
                        format!("{} (reference 0)", g.test.text())
                    }
                } else {
                    format!(
                        "{:+.1} % ± {:.1} %",
                        100.0 * (g.test.mean / g.reference.mean - 1.0),
                        100.0 * g.test.se.hypot(g.reference.se) / g.reference.mean
                    )
                },
                format!("{:.2}", g.z),
                if g.differs {
                    format!("differs (p = {})", num(Some(g.p_value)))
                } else {
                    "consistent".into()
                },
            ]
        })
        .collect();
    sec.table(
        &[
            "region".into(),
            "integrator".into(),
            "spp".into(),
            "region mean ± s.e.".into(),
            "reference's".into(),
            "difference ± s.e.".into(),
            "z".into(),
            format!(
                "verdict (α = {ALPHA} over the scene, per test {})",
                num(Some(s.region_alpha))
            ),
        ],
        &rows,
    );
    let full = s
        .regions
        .iter()
        .find(|g| !g.direct_only)
        .map(|g| g.reference);
    if let (Some(full), Some(light)) = (full, s.regions.iter().find(|g| g.integrator == "light")) {
        sec.para(&format!(
            "In the caustic's pixels the full-transport reference has {}; light has {} \
             there, {:.1} % of it: light sampling cannot reach a light seen only through \
             glass, and light (direct only) misses the caustic by {:.0} % ± {:.0} % of the \
             reference's mean. Its own direct-only reference agrees with it (the direct-only \
             row above), so this is a limitation of the estimator, not noise.",
            full.text(),
            light.test.text(),
            100.0 * light.test.mean / full.mean,
            100.0 * (1.0 - light.test.mean / full.mean),
            100.0 * light.test.se.hypot(full.se) / full.mean
        ));
    }
}
