//! The picture of a comparison ([`map_png`]): the test image, the reference and the map of
//! per-block z side by side, with the z scale's legend strip under the map.
//!
//! The two images share one exposure (the 99th percentile of the reference's pixels maps to
//! white) and the sRGB transfer curve, so a brightness difference shows. The map colours each
//! block's z on a diverging scale — blue where the test is darker, white at `0`, red where
//! it is brighter — from `−2·z_c` to `+2·z_c`, `z_c` the per-block Šidák critical `|z|`:
//! blocks that reject are the strongly coloured ones. The legend strip below the map shows
//! the scale with ticks and labels at `−2z_c, −z_c, 0, z_c, 2z_c`. Each panel is resampled
//! (box filter down, nearest pixel up) to about 256 pixels on its longer side.

use super::compare::{Comparison, Side};
use crate::tracer::image_io::srgb8;
use image::{Rgb, RgbImage};
use statrs::distribution::{ContinuousCDF, Normal};

/// The longer side of each panel, in pixels (about: an integer factor up, or a box filter
/// down).
pub const PANEL: usize = 256;

const GAP: u32 = 6;
const LEGEND: u32 = 14;
const LABEL: u32 = 12;
const BACKGROUND: Rgb<u8> = Rgb([40, 40, 40]);

/// Diverging end and middle colours (Moreland 2009, "Diverging color maps for scientific
/// visualization", the cool-warm map's end points).
const COOL: [f64; 3] = [59.0, 76.0, 192.0];
const MIDDLE: [f64; 3] = [242.0, 242.0, 242.0];
const WARM: [f64; 3] = [180.0, 4.0, 38.0];

/// The colour of `t ∈ [−1, 1]` on the diverging scale.
pub fn diverging(t: f64) -> Rgb<u8> {
    let t = if t.is_nan() { 0.0 } else { t.clamp(-1.0, 1.0) };
    let end = if t < 0.0 { COOL } else { WARM };
    let a = t.abs();
    let c = |k: usize| (MIDDLE[k] + a * (end[k] - MIDDLE[k])).round() as u8;
    Rgb([c(0), c(1), c(2)])
}

/// The size of a panel showing a `w × h` image.
fn panel_size(w: usize, h: usize) -> (usize, usize) {
    let long = w.max(h);
    if long <= PANEL {
        let f = (PANEL / long).max(1);
        (w * f, h * f)
    } else {
        let d = long.div_ceil(PANEL);
        (w.div_ceil(d), h.div_ceil(d))
    }
}

/// The source rectangle `[a, b)` of output index `i` of `out` over `n` inputs.
fn span(i: usize, out: usize, n: usize) -> (usize, usize) {
    let a = i * n / out;
    let b = ((i + 1) * n / out).max(a + 1).min(n);
    (a, b)
}

/// `data` (`w × h`) resampled to `pw × ph` by averaging each output pixel's source box.
fn resample(data: &[f64], w: usize, h: usize, pw: usize, ph: usize) -> Vec<f64> {
    let mut out = Vec::with_capacity(pw * ph);
    for py in 0..ph {
        let (y0, y1) = span(py, ph, h);
        for px in 0..pw {
            let (x0, x1) = span(px, pw, w);
            let mut s = 0.0;
            for y in y0..y1 {
                s += data[y * w + x0..y * w + x1].iter().sum::<f64>();
            }
            out.push(s / ((y1 - y0) * (x1 - x0)) as f64);
        }
    }
    out
}

/// 3 × 5 glyphs for the legend's numbers: bit `4 − column` of row `r`.
fn glyph(c: char) -> [u8; 5] {
    match c {
        '0' => [7, 5, 5, 5, 7],
        '1' => [2, 6, 2, 2, 7],
        '2' => [7, 1, 7, 4, 7],
        '3' => [7, 1, 7, 1, 7],
        '4' => [5, 5, 7, 1, 1],
        '5' => [7, 4, 7, 1, 7],
        '6' => [7, 4, 7, 5, 7],
        '7' => [7, 1, 1, 1, 1],
        '8' => [7, 5, 7, 5, 7],
        '9' => [7, 5, 7, 1, 7],
        '-' => [0, 0, 7, 0, 0],
        '.' => [0, 0, 0, 0, 2],
        _ => [0; 5],
    }
}

/// Draws `text` centred at `cx`, top at `y`, in 2× glyphs.
fn label(img: &mut RgbImage, text: &str, cx: i64, y: u32) {
    let width = text.chars().count() as i64 * 8 - 2;
    let mut x = cx - width / 2;
    for c in text.chars() {
        for (r, bits) in glyph(c).iter().enumerate() {
            for col in 0..3 {
                if bits >> (2 - col) & 1 == 1 {
                    for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                        let (px, py) = (x + 2 * col + dx, y as i64 + 2 * r as i64 + dy);
                        if px >= 0 && (px as u32) < img.width() && (py as u32) < img.height() {
                            img.put_pixel(px as u32, py as u32, Rgb([230, 230, 230]));
                        }
                    }
                }
            }
        }
        x += 8;
    }
}

/// The per-block critical `|z|` of a comparison: the normal quantile at `1 − block_alpha/2`.
pub fn critical_z(c: &Comparison) -> f64 {
    Normal::standard().inverse_cdf(1.0 - 0.5 * c.block_alpha)
}

/// The PNG of test | reference | z map (with its legend), as bytes.
pub fn map_png(test: &Side, reference: &Side, c: &Comparison) -> Result<Vec<u8>, String> {
    let (w, h) = (c.width, c.height);
    let (pw, ph) = panel_size(w, h);
    let width = 3 * pw as u32 + 4 * GAP + 2 * LABEL;
    let height = ph as u32 + 3 * GAP + LEGEND + LABEL;
    let mut img = RgbImage::from_pixel(width, height, BACKGROUND);
    let mut sorted: Vec<f64> = reference.mean.clone();
    sorted.sort_by(f64::total_cmp);
    let white = sorted[(sorted.len() - 1) * 99 / 100];
    let exposure = if white > 0.0 { 1.0 / white } else { 1.0 };
    for (panel, side) in [test, reference].into_iter().enumerate() {
        let small = resample(&side.mean, w, h, pw, ph);
        let x0 = GAP + panel as u32 * (pw as u32 + GAP);
        for (i, v) in small.iter().enumerate() {
            let g = srgb8(v * exposure);
            img.put_pixel(x0 + (i % pw) as u32, GAP + (i / pw) as u32, Rgb([g, g, g]));
        }
    }
    let zc = critical_z(c);
    let zmax = 2.0 * zc;
    let x0 = GAP + 2 * (pw as u32 + GAP);
    for py in 0..ph {
        let y = span(py, ph, h).0;
        for px in 0..pw {
            let x = span(px, pw, w).0;
            let b = (y / c.block) * c.columns + x / c.block;
            img.put_pixel(
                x0 + px as u32,
                GAP + py as u32,
                diverging(c.block_z[b] / zmax),
            );
        }
    }
    let ly = ph as u32 + 2 * GAP;
    for px in 0..pw as u32 {
        let t = 2.0 * (px as f64 + 0.5) / pw as f64 - 1.0;
        for dy in 0..LEGEND {
            img.put_pixel(x0 + px, ly + dy, diverging(t));
        }
    }
    for z in [-zmax, -zc, 0.0, zc, zmax] {
        let px = ((z / zmax + 1.0) / 2.0 * (pw as f64 - 1.0)).round() as u32;
        for dy in 0..LEGEND / 2 {
            img.put_pixel(x0 + px, ly + LEGEND / 2 + dy, Rgb([0, 0, 0]));
        }
        let text = if z == 0.0 {
            "0".to_string()
        } else {
            format!("{z:.1}")
        };
        label(&mut img, &text, (x0 + px) as i64, ly + LEGEND + 2);
    }
    let mut bytes = std::io::Cursor::new(Vec::new());
    img.write_to(&mut bytes, image::ImageFormat::Png)
        .map_err(|e| e.to_string())?;
    Ok(bytes.into_inner())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scale_and_panels() {
        assert_eq!(diverging(0.0), Rgb([242, 242, 242]));
        assert_eq!(diverging(-1.0), Rgb([59, 76, 192]));
        assert_eq!(diverging(7.0), Rgb([180, 4, 38]));
        assert_eq!(panel_size(32, 16), (256, 128));
        assert_eq!(panel_size(1000, 500), (250, 125));
        let r = resample(&[0.0, 2.0, 4.0, 6.0], 2, 2, 1, 1);
        assert_eq!(r, [3.0]);
        let r = resample(&[0.0, 2.0], 2, 1, 4, 1);
        assert_eq!(r, [0.0, 0.0, 2.0, 2.0]);
    }
}
