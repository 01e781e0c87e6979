//! Variance images on one shared scale, so renders shown side by side can be compared by
//! eye: each render's per-pixel standard deviation of the pixel estimate (`√variance`, from
//! its `.variance.pfm`) mapped to grey on a logarithmic scale of [`DECADES`] decades with
//! the same white point for every image of a gallery, the 99th percentile of all their
//! pixels pooled (so a few hot pixels do not darken the rest). Integrators whose noise
//! differs by orders of magnitude stay visible side by side.

use crate::experiment::evaluate::read_pfm;
use crate::report::rows::RenderRow;
use std::path::Path;

/// Decades of standard deviation the grey scale spans: black is `white / 10^DECADES` (and 0).
pub const DECADES: f64 = 3.0;

/// The shared-scale images of a gallery.
#[derive(Debug, Clone, PartialEq)]
pub struct SharedScale {
    /// The standard deviation shown as white.
    pub white: f64,
    /// For each render, its image (relative to the experiment's folder), if the
    /// render had a variance file.
    pub files: Vec<Option<String>>,
}

/// Writes `renders/STEM.sd-shared.png` beside each of `renders` (with image
/// `renders/STEM.png` and `renders/STEM.variance.pfm` in `dir/exp`); `None` when no render
/// has a variance file or the images cannot be written.
pub fn write_shared(dir: &Path, exp: &str, renders: &[&RenderRow]) -> Option<SharedScale> {
    let folder = dir.join(exp);
    let mut images = Vec::new();
    for r in renders {
        let img = r
            .image
            .strip_suffix(".png")
            .map(|stem| {
                (
                    stem.to_string(),
                    folder.join(format!("{stem}.variance.pfm")),
                )
            })
            .and_then(|(stem, p)| read_pfm(&p).ok().map(|i| (stem, i)));
        images.push(img);
    }
    let mut pooled: Vec<f32> = images
        .iter()
        .flatten()
        .flat_map(|(_, i)| i.data.iter().map(|v| v.max(0.0).sqrt()))
        .filter(|v| v.is_finite())
        .collect();
    if pooled.is_empty() {
        return None;
    }
    pooled.sort_by(f32::total_cmp);
    let white = pooled[((pooled.len() - 1) as f64 * 0.99) as usize] as f64;
    let mut files = Vec::new();
    for img in &images {
        let Some((stem, var)) = img else {
            files.push(None);
            continue;
        };
        let pixels: Vec<u8> = var
            .data
            .iter()
            .map(|v| {
                let sd = v.max(0.0).sqrt() as f64;
                if !sd.is_finite() {
                    255
                } else if sd > 0.0 && white > 0.0 {
                    let t = ((sd / white).log10() + DECADES) / DECADES;
                    (255.0 * t).round().clamp(0.0, 255.0) as u8
                } else {
                    0
                }
            })
            .collect();
        let name = format!("{stem}.sd-shared.png");
        let ok =
            image::GrayImage::from_raw(var.width as u32, var.height as u32, pixels).and_then(|g| {
                crate::output::interrupt::while_running(|| {
                    g.save(folder.join(&name)).map_err(std::io::Error::other)
                })
                .ok()
            });
        files.push(ok.map(|_| name));
    }
    Some(SharedScale { white, files })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write_pfm(path: &Path, w: usize, h: usize, data: &[f32]) {
        let mut bytes = format!("Pf\n{w} {h}\n-1.0\n").into_bytes();
        for row in (0..h).rev() {
            for v in &data[row * w..(row + 1) * w] {
                bytes.extend(v.to_le_bytes());
            }
        }
        std::fs::write(path, bytes).unwrap();
    }

    #[test]
    fn one_logarithmic_scale_for_every_image_of_a_gallery() {
        let dir = std::env::temp_dir().join(format!("mclab-varimg-{}", std::process::id()));
        let renders = dir.join("exp/renders");
        std::fs::create_dir_all(&renders).unwrap();
        // Variances: image a holds sd 1 (100 pixels), image b sd 1e-3 and sd 10^-1.5.
        write_pfm(&renders.join("a.variance.pfm"), 10, 10, &[1.0; 100]);
        write_pfm(&renders.join("b.variance.pfm"), 2, 1, &[1e-6, 1e-3]);
        let rows: Vec<RenderRow> = ["a", "b", "c"]
            .iter()
            .map(|stem| RenderRow {
                image: format!("renders/{stem}.png"),
                ..RenderRow::default()
            })
            .collect();
        let s = write_shared(&dir, "exp", &rows.iter().collect::<Vec<_>>()).unwrap();
        assert_eq!(s.white, 1.0);
        assert_eq!(s.files[2], None, "c has no variance file");
        let b = image::open(dir.join("exp").join(s.files[1].as_ref().unwrap()))
            .unwrap()
            .to_luma8();
        let a = image::open(dir.join("exp").join(s.files[0].as_ref().unwrap()))
            .unwrap()
            .to_luma8();
        assert_eq!(a.get_pixel(0, 0).0[0], 255);
        assert_eq!(
            b.get_pixel(0, 0).0[0],
            0,
            "three decades below white is black"
        );
        assert_eq!(b.get_pixel(1, 0).0[0], 128, "1.5 decades below is mid-grey");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
