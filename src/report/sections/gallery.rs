//! A gallery of renders: each tonemapped image followed by its per-pixel standard deviation,
//! all variance images of the gallery on one shared scale where the variance files exist
//! ([`crate::report::variance_images`]).

use crate::report::page::{Section, figure_html, num};
use crate::report::rows::RenderRow;
use crate::report::variance_images::{DECADES, SharedScale, write_shared};
use std::path::Path;

/// One render of a gallery.
#[derive(Debug, Clone, PartialEq)]
pub struct Shown {
    /// The integrator.
    pub integrator: String,
    /// The scene overrides of its view other than the camera's (`plate.material.exponent =
    /// 100`), empty where there are none.
    pub view: String,
    /// Samples per pixel.
    pub spp: u64,
    /// Render time, seconds.
    pub seconds: Option<f64>,
    /// Mean pixel variance.
    pub pixel_variance: Option<f64>,
    /// The render's PNG, relative to the page, where the file exists.
    pub image: Option<String>,
    /// Its standard-deviation image, relative to the page, where the file exists.
    pub variance: Option<String>,
}

/// The renders of one experiment as the page shows them.
#[derive(Debug, Clone, PartialEq)]
pub struct Gallery {
    /// The renders, in order.
    pub shown: Vec<Shown>,
    /// The shared grey scale, where the variance files exist.
    pub scale: Option<SharedScale>,
}

impl Gallery {
    /// The gallery of `renders` of experiment `exp` in the report folder `dir`: writes the
    /// shared-scale images, and keeps the files that exist.
    pub fn build(dir: &Path, exp: &str, renders: &[&RenderRow]) -> Gallery {
        let scale = write_shared(dir, exp, renders);
        let exists = |p: &str| dir.join(exp).join(p).exists();
        let shown = renders
            .iter()
            .enumerate()
            .map(|(i, r)| {
                // The tracer writes FILE.png beside FILE.pfm; accept FILE.pfm.png too.
                let image = (!r.image.is_empty())
                    .then(|| {
                        let stem = r.image.trim_end_matches(".png");
                        [r.image.clone(), format!("{stem}.pfm.png")]
                            .into_iter()
                            .find(|p| exists(p))
                    })
                    .flatten();
                let variance = scale
                    .as_ref()
                    .and_then(|s| s.files.get(i).cloned().flatten())
                    .or_else(|| r.variance_image.clone().filter(|v| !v.is_empty()))
                    .filter(|v| exists(v));
                Shown {
                    integrator: r.integrator.clone(),
                    view: r
                        .overrides
                        .iter()
                        .filter(|(k, _)| !k.starts_with("camera."))
                        .map(|(k, v)| format!("{k} = {v}"))
                        .collect::<Vec<_>>()
                        .join(", "),
                    spp: r.spp,
                    seconds: r.seconds,
                    pixel_variance: r.pixel_variance(),
                    image: image.map(|p| format!("{exp}/{p}")),
                    variance: variance.map(|p| format!("{exp}/{p}")),
                }
            })
            .collect();
        Gallery { shown, scale }
    }

    /// Appends the gallery and its note on the grey scale (or that there are no images).
    pub fn render(&self, sec: &mut Section) {
        let mut html = String::from("<div class=\"images\">\n");
        for s in &self.shown {
            let view = if s.view.is_empty() {
                String::new()
            } else {
                format!(" · {}", s.view)
            };
            let caption = format!(
                "{}{view} · {} spp · {} s · mean pixel variance {}",
                s.integrator,
                s.spp,
                num(s.seconds),
                num(s.pixel_variance)
            );
            if let Some(src) = &s.image {
                html.push_str(&figure_html(src, &caption));
            }
            if let Some(var) = &s.variance {
                html.push_str(&figure_html(
                    var,
                    &format!(
                        "{} · standard deviation of the pixel estimate",
                        s.integrator
                    ),
                ));
            }
        }
        html.push_str("</div>\n");
        if !self.shown.iter().any(|s| s.image.is_some()) {
            sec.not_measured("the rendered images", "the renders wrote no PNG files");
            return;
        }
        sec.html(&html);
        sec.para(&match &self.scale {
            Some(s) => format!(
                "Each render (tonemapped) is followed by its per-pixel standard deviation of \
                 the pixel estimate, √(sample variance / spp), all on one logarithmic grey \
                 scale: white is {} (the 99th percentile over these images together), black \
                 is {} or less ({} decades below), so brighter means noisier across the row.",
                num(Some(s.white)),
                num(Some(s.white / 10f64.powf(DECADES))),
                DECADES
            ),
            None => "Each render (tonemapped) is followed by its per-pixel standard deviation \
                     of the pixel estimate, each image scaled to its own 99th percentile."
                .to_string(),
        });
    }
}
