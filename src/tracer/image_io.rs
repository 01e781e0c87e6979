//! Image output: PFM (written here), single-channel EXR (`exr` crate), tonemapped PNG
//! (`image` crate); the caller writes them atomically with [`crate::output::write_atomic`].

use std::io::Cursor;

use std::path::{Path, PathBuf};

/// The most pixels an image mclab renders or merges may have: `2²⁴` (4096 × 4096, or
/// 16384 × 1024). A render holds about 126 bytes per pixel at its peak (the film's
/// moments, the mean and variance images, their encodings), so `2²⁴` pixels need about
/// 2.1 GB; each side may still be up to the camera's `MAX_RESOLUTION`, as long as the
/// product fits. A 16384 × 16384 image would need about 34 GB.
pub const MAX_PIXELS: u64 = 1 << 24;

/// Refuses a `width × height` image of more than [`MAX_PIXELS`] pixels, naming
/// `camera.width` and `camera.height`.
pub fn check_image_size(width: u32, height: u32) -> Result<(), crate::ParamError> {
    let pixels = u64::from(width) * u64::from(height);
    if pixels <= MAX_PIXELS {
        Ok(())
    } else {
        Err(crate::ParamError::new(
            "camera.width x camera.height",
            format!(
                "at most {MAX_PIXELS} pixels (4096 x 4096; a render needs about 126 bytes per pixel)"
            ),
            format!("{width}x{height} = {pixels}"),
        ))
    }
}

/// A single-channel PFM (`Pf`, little-endian, scale `−1`): rows bottom to top as the format
/// requires; `data` is row-major, top row first.
pub fn pfm_bytes(width: u32, height: u32, data: &[f64]) -> Vec<u8> {
    let mut out = format!("Pf\n{width} {height}\n-1.0\n").into_bytes();
    out.reserve(data.len() * 4);
    for y in (0..height as usize).rev() {
        for x in 0..width as usize {
            out.extend_from_slice(&(data[y * width as usize + x] as f32).to_le_bytes());
        }
    }
    out
}

/// Reads a PFM file (`Pf` single channel, or `PF` averaged to one channel), returning
/// `(width, height, data)` with data row-major, top row first.
pub fn read_pfm(path: &Path) -> Result<(usize, usize, Vec<f64>), String> {
    let bytes = std::fs::read(path).map_err(|e| e.to_string())?;
    parse_pfm(&bytes)
}

/// Parses PFM bytes (see [`read_pfm`]).
pub fn parse_pfm(bytes: &[u8]) -> Result<(usize, usize, Vec<f64>), String> {
    // Header: three whitespace-separated tokens after the magic, then one whitespace byte.
    let mut pos = 0;
    let mut tokens = Vec::new();
    while tokens.len() < 4 {
        while pos < bytes.len() && bytes[pos].is_ascii_whitespace() {
            pos += 1;
        }
        let start = pos;
        while pos < bytes.len() && !bytes[pos].is_ascii_whitespace() {
            pos += 1;
        }
        if start == pos {
            return Err("truncated PFM header".into());
        }
        tokens.push(String::from_utf8_lossy(&bytes[start..pos]).into_owned());
    }
    pos += 1;
    let channels = match tokens[0].as_str() {
        "Pf" => 1,
        "PF" => 3,
        m => return Err(format!("not a PFM file (magic {m})")),
    };
    let w: usize = tokens[1].parse().map_err(|_| "bad PFM width")?;
    let h: usize = tokens[2].parse().map_err(|_| "bad PFM height")?;
    let scale: f64 = tokens[3].parse().map_err(|_| "bad PFM scale")?;
    let n = w
        .checked_mul(h)
        .and_then(|n| n.checked_mul(channels * 4))
        .ok_or("PFM too large")?;
    let body = bytes.get(pos..pos + n).ok_or("truncated PFM data")?;
    let mut data = vec![0.0; w * h];
    for (i, chunk) in body.chunks_exact(4 * channels).enumerate() {
        let mut v = 0.0;
        for c in chunk.chunks_exact(4) {
            let b = [c[0], c[1], c[2], c[3]];
            v += if scale < 0.0 {
                f32::from_le_bytes(b)
            } else {
                f32::from_be_bytes(b)
            } as f64;
        }
        let (x, y_from_bottom) = (i % w, i / w);
        data[(h - 1 - y_from_bottom) * w + x] = v / channels as f64;
    }
    Ok((w, h, data))
}

/// How [`exr_bytes`] stores an image: RLE-compressed 64 × 64 tiles, in increasing order, so
/// that the same pixels give the same bytes (the writer compresses tiles in parallel, and
/// in the unspecified order it writes each tile when its compression ends).
const EXR_ENCODING: exr::prelude::Encoding = exr::prelude::Encoding {
    line_order: exr::prelude::LineOrder::Increasing,
    ..exr::prelude::Encoding::FAST_LOSSLESS
};

/// A single-channel (`Y`) 32-bit float OpenEXR image; `data` row-major, top row first.
pub fn exr_bytes(width: u32, height: u32, data: &[f64]) -> Result<Vec<u8>, String> {
    use exr::prelude::*;
    let samples: Vec<f32> = data.iter().map(|&v| v as f32).collect();
    let channel = AnyChannel::new("Y", FlatSamples::F32(samples));
    let mut list = SmallVec::new();
    list.push(channel);
    let layer = Layer::new(
        (width as usize, height as usize),
        LayerAttributes::default(),
        EXR_ENCODING,
        AnyChannels::sort(list),
    );
    let mut cursor = Cursor::new(Vec::new());
    Image::from_layer(layer)
        .write()
        .to_buffered(&mut cursor)
        .map_err(|e| e.to_string())?;
    Ok(cursor.into_inner())
}

/// The sRGB transfer function of a linear value clamped to `[0, 1]`, as an 8-bit value
/// (IEC 61966-2-1).
#[inline]
pub fn srgb8(v: f64) -> u8 {
    let v = if v.is_nan() { 0.0 } else { v.clamp(0.0, 1.0) };
    let s = if v <= 0.003_130_8 {
        12.92 * v
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    };
    (s * 255.0 + 0.5).clamp(0.0, 255.0) as u8
}

/// An 8-bit grey PNG of `data` (linear, clamped, sRGB-encoded).
pub fn png_bytes(width: u32, height: u32, data: &[f64]) -> Result<Vec<u8>, String> {
    let pixels: Vec<u8> = data.iter().map(|&v| srgb8(v)).collect();
    let img = image::GrayImage::from_raw(width, height, pixels).ok_or("bad image size")?;
    let mut cursor = Cursor::new(Vec::new());
    img.write_to(&mut cursor, image::ImageFormat::Png)
        .map_err(|e| e.to_string())?;
    Ok(cursor.into_inner())
}

/// The output format, from `--out`'s extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FloatFormat {
    /// `.exr`
    Exr,
    /// `.pfm`
    Pfm,
}

impl FloatFormat {
    /// The format of `path` by its extension (`exr` or `pfm`, any case).
    pub fn of(path: &Path) -> Option<FloatFormat> {
        match path.extension()?.to_str()?.to_ascii_lowercase().as_str() {
            "exr" => Some(FloatFormat::Exr),
            "pfm" => Some(FloatFormat::Pfm),
            _ => None,
        }
    }

    /// The extension.
    pub fn ext(self) -> &'static str {
        match self {
            FloatFormat::Exr => "exr",
            FloatFormat::Pfm => "pfm",
        }
    }

    /// Encodes a single-channel float image.
    pub fn encode(self, width: u32, height: u32, data: &[f64]) -> Result<Vec<u8>, String> {
        match self {
            FloatFormat::Exr => exr_bytes(width, height, data),
            FloatFormat::Pfm => Ok(pfm_bytes(width, height, data)),
        }
    }
}

/// The three output paths for `--out FILE.ext`: `FILE.ext`, `FILE.png`,
/// `FILE.variance.ext`.
pub fn output_paths(out: &Path, format: FloatFormat) -> (PathBuf, PathBuf, PathBuf) {
    let png = out.with_extension("png");
    let var = out.with_extension(format!("variance.{}", format.ext()));
    (out.to_path_buf(), png, var)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pfm_round_trip_keeps_orientation() {
        let data = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0]; // 3 × 2, top row 0 1 2
        let bytes = pfm_bytes(3, 2, &data);
        assert!(bytes.starts_with(b"Pf\n3 2\n-1.0\n"));
        // First stored row is the bottom one: 3 4 5.
        let first = f32::from_le_bytes(bytes[12..16].try_into().unwrap());
        assert_eq!(first, 3.0);
        let (w, h, back) = parse_pfm(&bytes).unwrap();
        assert_eq!((w, h), (3, 2));
        assert_eq!(back, data);
    }

    #[test]
    fn exr_reads_back_one_channel() {
        use exr::prelude::*;
        let data: Vec<f64> = (0..12).map(|i| i as f64 * 0.25).collect();
        let bytes = exr_bytes(4, 3, &data).unwrap();
        let image = read()
            .no_deep_data()
            .largest_resolution_level()
            .all_channels()
            .all_layers()
            .all_attributes()
            .from_buffered(Cursor::new(bytes))
            .unwrap();
        let layer = &image.layer_data[0];
        assert_eq!(layer.size, Vec2(4, 3));
        assert_eq!(layer.channel_data.list.len(), 1);
        let ch = &layer.channel_data.list[0];
        assert_eq!(ch.name, Text::from("Y"));
        let back: Vec<f32> = ch.sample_data.values_as_f32().collect();
        assert_eq!(back, data.iter().map(|&v| v as f32).collect::<Vec<_>>());
    }

    /// The tiles are stored in increasing order, and the same pixels give the same bytes:
    /// 16 writes of a 640 × 480 image (80 tiles compressed in parallel) are one file. The
    /// library's default order, unspecified, is told apart by the header check.
    #[test]
    fn exr_bytes_are_the_same_for_the_same_pixels() {
        let (w, h) = (640u32, 480u32);
        let data: Vec<f64> = (0..w * h)
            .map(|i| f64::from(i % 977) * 0.37 + f64::from(i / 640))
            .collect();
        let first = exr_bytes(w, h, &data).unwrap();
        let order = |bytes: &[u8]| {
            exr::meta::MetaData::read_from_buffered(Cursor::new(bytes), false)
                .unwrap()
                .headers[0]
                .line_order
        };
        assert_eq!(order(&first), exr::prelude::LineOrder::Increasing);
        for _ in 0..15 {
            assert!(exr_bytes(w, h, &data).unwrap() == first);
        }
        assert_ne!(
            exr::prelude::Encoding::FAST_LOSSLESS.line_order,
            EXR_ENCODING.line_order
        );
    }

    #[test]
    fn srgb_endpoints_and_png() {
        assert_eq!(srgb8(0.0), 0);
        assert_eq!(srgb8(1.0), 255);
        assert_eq!(srgb8(7.0), 255);
        assert_eq!(srgb8(-1.0), 0);
        assert_eq!(srgb8(0.5), 188); // 255·(1.055·0.5^(1/2.4) − 0.055) = 188.43
        let png = png_bytes(2, 1, &[0.0, 1.0]).unwrap();
        assert!(png.starts_with(b"\x89PNG"));
    }

    #[test]
    fn paths_beside_out() {
        let (a, b, c) = output_paths(Path::new("d/img.exr"), FloatFormat::Exr);
        assert_eq!(a, Path::new("d/img.exr"));
        assert_eq!(b, Path::new("d/img.png"));
        assert_eq!(c, Path::new("d/img.variance.exr"));
        assert_eq!(FloatFormat::of(Path::new("x.PFM")), Some(FloatFormat::Pfm));
        assert_eq!(FloatFormat::of(Path::new("x.png")), None);
    }
}
