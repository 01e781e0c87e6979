//! Variance images on one shared scale, so renders shown side by side can be compared by
//! eye: each render's per-pixel standard deviation of the pixel estimate (`√variance`, from
//! its `.variance.pfm`) mapped to grey with the same white point for every image of a
//! gallery, the 99th percentile of all their pixels pooled (so a few hot pixels do not
//! darken the rest).

use crate::experiment::evaluate::read_pfm;
use crate::experiment::results::Table;
use std::path::Path;

/// The shared-scale images of a gallery.
#[derive(Debug, Clone, PartialEq)]
pub struct SharedScale {
    /// The standard deviation shown as white.
    pub white: f64,
    /// For each row of the table, its image (relative to the experiment's folder), if the
    /// render had a variance file.
    pub files: Vec<Option<String>>,
}

/// Writes `renders/STEM.sd-shared.png` beside each render of `table` (rows with `image` =
/// `renders/STEM.png` and `renders/STEM.variance.pfm` in `dir/exp`); `None` when no render
/// has a variance file or the images cannot be written.
pub fn write_shared(dir: &Path, exp: &str, table: &Table) -> Option<SharedScale> {
    let folder = dir.join(exp);
    let mut images = Vec::new();
    for r in &table.rows {
        let img = r
            .text("image")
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
    let scale = if white > 0.0 { 255.0 / white } else { 0.0 };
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
                if sd.is_finite() {
                    (sd * scale).round().clamp(0.0, 255.0) as u8
                } else {
                    255
                }
            })
            .collect();
        let name = format!("{stem}.sd-shared.png");
        let ok = image::GrayImage::from_raw(var.width as u32, var.height as u32, pixels)
            .and_then(|g| g.save(folder.join(&name)).ok());
        files.push(ok.map(|_| name));
    }
    Some(SharedScale { white, files })
}
