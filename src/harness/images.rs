//! Users' renders read into one plane of numbers: OpenEXR (half, float or uint channels;
//! RGB, RGBA, Y or any named channel) and PFM (`Pf` grey, `PF` RGB), as mclab, Mitsuba 3
//! and pbrt-v4 write them: [`read_plane`].
//!
//! Every file is untrusted. The size a header claims is checked before anything is
//! allocated: at most [`MAX_PIXELS`] pixels, and (EXR) no more decoded bytes than the file
//! could hold at the largest ratio any EXR compression reaches ([`MAX_COMPRESSION_RATIO`],
//! beyond a floor of [`DECODE_FLOOR_BYTES`]), and no block (tile or group of scan lines,
//! which the exr crate allocates as a chunk claims it, up to the block's size) larger than
//! the layer's pixels or that floor; a PFM must hold every byte its header claims.
//! A truncated or corrupt file is an error naming the file, never a panic.

use crate::error::ParamError;
use std::io::{Read, Seek, SeekFrom};
use std::path::Path;

/// The most pixels an image may have: `2²⁶` (an 8192 × 8192 render).
pub const MAX_PIXELS: usize = 1 << 26;

/// The largest ratio of decoded to stored bytes an EXR may claim: zlib (ZIP, PXR24, DWA)
/// stays under 1032:1 and RLE under 64:1, PIZ's Huffman run codes under about 500:1; a
/// header claiming more than 4096 times the file's size lies about it.
pub const MAX_COMPRESSION_RATIO: u64 = 4096;

/// Decoded bytes always allowed whatever the file's size (64 MiB): a small file may
/// claim this much without being checked against [`MAX_COMPRESSION_RATIO`].
pub const DECODE_FLOOR_BYTES: u64 = 64 << 20;

/// The Rec. 709 (sRGB) luminance weights of linear `R, G, B` (ITU-R BT.709-6, item 3.2).
pub const LUMINANCE: [f64; 3] = [0.2126, 0.7152, 0.0722];

/// Which channel of an image to read.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Channel {
    /// Luminance: `0.2126 R + 0.7152 G + 0.0722 B` ([`LUMINANCE`]) when the image has
    /// `R`, `G`, `B`; else its `Y` channel; else its only channel.
    Luminance,
    /// The channel of this name (`R`, `Y`, `albedo.G`); a one-channel image gives its only
    /// channel whatever it is called.
    Named(String),
}

impl Channel {
    /// `luminance` for [`Channel::Luminance`], else the name.
    pub fn name(&self) -> &str {
        match self {
            Channel::Luminance => "luminance",
            Channel::Named(n) => n,
        }
    }
}

/// What a plane holds, which decides how channels combine into luminance.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Holds {
    /// Pixel values (means): luminance is the weighted sum of `R, G, B`.
    Values,
    /// Per-pixel variances of the means: luminance's variance is bounded by
    /// `(Σ w_c σ_c)²` (Cauchy–Schwarz; the channels' covariances are unknown, and equal
    /// to the bound when the channels' noise is perfectly correlated, as in a grey scene).
    Variances,
}

/// One channel (or the luminance) of an image: `width × height` numbers, row-major, top row
/// first.
#[derive(Debug, Clone, PartialEq)]
pub struct Plane {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// The values, `data[y·width + x]`.
    pub data: Vec<f64>,
    /// The relative spacing of the storage format's numbers (`2⁻¹⁰` for half floats,
    /// `2⁻²³` for 32-bit floats, `0` for integers and for planes built in memory): a
    /// stored value `v` is the true one rounded to within `spacing·|v|/2`.
    pub spacing: f64,
}

impl Plane {
    /// A plane from numbers held in memory (no storage rounding).
    pub fn new(width: usize, height: usize, data: Vec<f64>) -> Result<Plane, ParamError> {
        if width == 0 || height == 0 || width.checked_mul(height) != Some(data.len()) {
            return Err(ParamError::new(
                "image",
                "width × height values with width, height ≥ 1",
                format!("{width} × {height} with {} values", data.len()),
            ));
        }
        Ok(Plane {
            width,
            height,
            data,
            spacing: 0.0,
        })
    }
}

/// A channel as read: its name, its relative spacing and its values.
struct Raw {
    name: String,
    spacing: f64,
    data: Vec<f64>,
}

const HALF_SPACING: f64 = 1.0 / 1024.0;
const FLOAT_SPACING: f64 = 1.0 / 8_388_608.0;

/// Reads `channel` of the OpenEXR or PFM image at `path` (the format by its first bytes).
///
/// # Errors
///
/// One [`ParamError`] named by the path: unreadable, neither EXR nor PFM, over
/// [`MAX_PIXELS`], claiming more data than it can hold, truncated or corrupt, without the
/// channel (the message lists the channels it has), subsampled channels, or (for
/// [`Holds::Variances`]) a channel used for luminance that is negative or not finite.
pub fn read_plane(path: &Path, channel: &Channel, holds: Holds) -> Result<Plane, ParamError> {
    let name = path.display().to_string();
    let open = || -> std::io::Result<(std::fs::File, u64)> {
        let f = std::fs::File::open(path)?;
        let len = f.metadata()?.len();
        Ok((f, len))
    };
    let (file, len) =
        open().map_err(|e| ParamError::new(&name, "a readable file", e.to_string()))?;
    decode(std::io::BufReader::new(file), len, &name, channel, holds)
}

/// Decodes `channel` of an OpenEXR or PFM image held in memory; errors are named `image`
/// (see [`read_plane`]).
pub fn decode_image(bytes: &[u8], channel: &Channel, holds: Holds) -> Result<Plane, ParamError> {
    decode(
        std::io::Cursor::new(bytes),
        bytes.len() as u64,
        "image",
        channel,
        holds,
    )
}

/// Decodes the `len` bytes of `reader`, named `name` in errors.
fn decode<R: Read + Seek>(
    mut reader: R,
    len: u64,
    name: &str,
    channel: &Channel,
    holds: Holds,
) -> Result<Plane, ParamError> {
    let bad = |allowed: &str, got: String| ParamError::new(name, allowed, got);
    let mut magic = [0u8; 4];
    if len < 4 {
        return Err(bad(
            "an OpenEXR or PFM image",
            "a file of under 4 bytes".into(),
        ));
    }
    reader
        .read_exact(&mut magic)
        .map_err(|e| bad("a readable file", e.to_string()))?;
    let rewind = |r: &mut R| r.seek(SeekFrom::Start(0)).map_err(|e| e.to_string());
    let (width, height, raws) = if magic == [0x76, 0x2f, 0x31, 0x01] {
        rewind(&mut reader)
            .and_then(|_| read_exr(reader, len))
            .map_err(|got| bad("a valid OpenEXR image", got))?
    } else if magic.starts_with(b"PF") || magic.starts_with(b"Pf") {
        rewind(&mut reader)
            .and_then(|_| read_pfm(reader, len))
            .map_err(|got| bad("a valid PFM image", got))?
    } else {
        return Err(bad(
            "an OpenEXR or PFM image",
            "a file that is neither (by its first bytes)".into(),
        ));
    };
    select(width, height, raws, channel, holds).map_err(|got| {
        ParamError::new(
            name,
            format!(
                "an image with the channel {} (or the one channel it has)",
                channel.name()
            ),
            got,
        )
    })
}

/// Picks or combines the channels.
fn select(
    width: usize,
    height: usize,
    mut raws: Vec<Raw>,
    channel: &Channel,
    holds: Holds,
) -> Result<Plane, String> {
    let names = || {
        let list: Vec<&str> = raws.iter().map(|r| r.name.as_str()).collect();
        format!("channels {}", list.join(", "))
    };
    let plane = |raw: Raw| Plane {
        width,
        height,
        data: raw.data,
        spacing: raw.spacing,
    };
    if raws.len() == 1 {
        return Ok(plane(raws.pop().expect("one channel")));
    }
    let find = |raws: &[Raw], n: &str| raws.iter().position(|r| r.name == n);
    match channel {
        Channel::Named(n) => match find(&raws, n) {
            Some(i) => Ok(plane(raws.swap_remove(i))),
            None => Err(names()),
        },
        Channel::Luminance => {
            let rgb = [find(&raws, "R"), find(&raws, "G"), find(&raws, "B")];
            if let [Some(r), Some(g), Some(b)] = rgb {
                let (r, g, b) = (&raws[r], &raws[g], &raws[b]);
                for (c, raw) in [r, g, b].into_iter().enumerate() {
                    if holds == Holds::Variances
                        && let Some(i) = raw.data.iter().position(|v| !(v.is_finite() && *v >= 0.0))
                    {
                        return Err(format!(
                            "variance {} of channel {} at pixel ({}, {}), not finite and >= 0",
                            raw.data[i],
                            ["R", "G", "B"][c],
                            i % width,
                            i / width
                        ));
                    }
                }
                let [wr, wg, wb] = LUMINANCE;
                let data = match holds {
                    Holds::Values => (0..r.data.len())
                        .map(|i| wr * r.data[i] + wg * g.data[i] + wb * b.data[i])
                        .collect(),
                    Holds::Variances => (0..r.data.len())
                        .map(|i| {
                            let s = wr * r.data[i].sqrt()
                                + wg * g.data[i].sqrt()
                                + wb * b.data[i].sqrt();
                            s * s
                        })
                        .collect(),
                };
                let spacing = r.spacing.max(g.spacing).max(b.spacing);
                Ok(Plane {
                    width,
                    height,
                    data,
                    spacing,
                })
            } else if let Some(i) = find(&raws, "Y") {
                Ok(plane(raws.swap_remove(i)))
            } else {
                Err(format!("{} (no R, G, B and no Y)", names()))
            }
        }
    }
}

/// The channels of the first layer (EXR part) of the file, largest resolution level.
fn read_exr<R: Read + Seek>(
    mut reader: R,
    file_len: u64,
) -> Result<(usize, usize, Vec<Raw>), String> {
    use exr::prelude::*;
    let meta =
        exr::meta::MetaData::read_from_buffered(&mut reader, false).map_err(|e| e.to_string())?;
    let mut decoded: u64 = 0;
    for h in meta.headers.iter() {
        if h.deep {
            return Err("deep data (not supported)".into());
        }
        let (w, hgt) = (h.layer_size.width(), h.layer_size.height());
        let pixels = w.checked_mul(hgt).filter(|&p| p <= MAX_PIXELS && p > 0);
        let Some(pixels) = pixels else {
            return Err(format!(
                "a header claiming {w} x {hgt} pixels (allowed 1 to {MAX_PIXELS})"
            ));
        };
        for c in h.channels.list.iter() {
            if c.sampling != Vec2(1, 1) {
                return Err(format!("subsampled channel {} (not supported)", c.name));
            }
            let bytes = match c.sample_type {
                SampleType::F16 => 2,
                SampleType::F32 | SampleType::U32 => 4,
            };
            decoded = decoded.saturating_add(pixels as u64 * bytes);
        }
        // The reader allocates one block's bytes as the block's header claims them, up to
        // the largest block the header allows (bytes per pixel × tile area). A tile may be
        // larger than the image, but no block needs more bytes than the whole layer's
        // pixels (or the floor below which sizes are not questioned).
        let layer_bytes = (pixels as u64).saturating_mul(h.channels.bytes_per_pixel as u64);
        let block = h.max_block_byte_size() as u64;
        if block > layer_bytes.max(DECODE_FLOOR_BYTES) {
            let t = h.max_block_pixel_size();
            return Err(format!(
                "blocks of {} x {} pixels ({block} bytes) for a {w} x {hgt} image",
                t.0, t.1
            ));
        }
    }
    if decoded > DECODE_FLOOR_BYTES && decoded / MAX_COMPRESSION_RATIO > file_len {
        return Err(format!(
            "a header claiming {decoded} bytes of pixels in a file of {file_len} bytes"
        ));
    }
    reader.seek(SeekFrom::Start(0)).map_err(|e| e.to_string())?;
    let image = read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .first_valid_layer()
        .all_attributes()
        .from_buffered(reader)
        .map_err(|e| e.to_string())?;
    let layer = image.layer_data;
    let (w, h) = (layer.size.width(), layer.size.height());
    let raws = layer
        .channel_data
        .list
        .iter()
        .map(|ch| {
            let spacing = match &ch.sample_data {
                FlatSamples::F16(_) => HALF_SPACING,
                FlatSamples::F32(_) => FLOAT_SPACING,
                FlatSamples::U32(_) => 0.0,
            };
            let data: Vec<f64> = ch.sample_data.values_as_f32().map(f64::from).collect();
            Raw {
                name: ch.name.to_string(),
                spacing,
                data,
            }
        })
        .collect::<Vec<_>>();
    if raws.iter().any(|r| r.data.len() != w * h) {
        return Err("channels of the wrong length".into());
    }
    Ok((w, h, raws))
}

/// A PFM: `Pf` (one channel, `Y`) or `PF` (`R, G, B`), rows stored bottom to top, the
/// sign of the scale giving the byte order (negative: little-endian).
fn read_pfm<R: Read>(mut reader: R, file_len: u64) -> Result<(usize, usize, Vec<Raw>), String> {
    // Header plus three channels of 2²⁶ pixels: a larger file is not one PFM.
    let most = 1024 + 12 * MAX_PIXELS as u64;
    if file_len > most {
        return Err(format!(
            "a file of {file_len} bytes (a PFM of at most {MAX_PIXELS} pixels is smaller)"
        ));
    }
    let mut bytes = Vec::new();
    reader.read_to_end(&mut bytes).map_err(|e| e.to_string())?;
    parse_pfm(&bytes)
}

/// Parses PFM bytes into channels (see [`read_pfm`]).
fn parse_pfm(bytes: &[u8]) -> Result<(usize, usize, Vec<Raw>), String> {
    let mut pos = 0;
    let mut tokens: Vec<&str> = Vec::new();
    while tokens.len() < 4 {
        while pos < bytes.len() && bytes[pos].is_ascii_whitespace() {
            pos += 1;
        }
        let start = pos;
        while pos < bytes.len() && !bytes[pos].is_ascii_whitespace() && pos - start < 32 {
            pos += 1;
        }
        if start == pos {
            return Err("a truncated header".into());
        }
        tokens.push(
            std::str::from_utf8(&bytes[start..pos]).map_err(|_| "a header that is not text")?,
        );
    }
    pos += 1; // the single whitespace byte before the data
    let names: &[&str] = match tokens[0] {
        "Pf" => &["Y"],
        "PF" => &["R", "G", "B"],
        m => return Err(format!("magic {m} (allowed Pf, PF)")),
    };
    let dim = |t: &str| t.parse::<usize>().ok().filter(|&d| d >= 1);
    let (Some(w), Some(h)) = (dim(tokens[1]), dim(tokens[2])) else {
        return Err(format!("size {} x {}", tokens[1], tokens[2]));
    };
    let scale: f64 = tokens[3]
        .parse()
        .ok()
        .filter(|s: &f64| s.is_finite() && *s != 0.0)
        .ok_or_else(|| format!("scale {}", tokens[3]))?;
    let pixels = w
        .checked_mul(h)
        .filter(|&p| p <= MAX_PIXELS)
        .ok_or_else(|| {
            format!("a header claiming {w} x {h} pixels (allowed at most {MAX_PIXELS})")
        })?;
    let c = names.len();
    let need = pixels * c * 4;
    let body = pos
        .checked_add(need)
        .and_then(|end| bytes.get(pos..end))
        .ok_or_else(|| {
            format!(
                "truncated data: the header claims {w} x {h} x {c} floats, {need} bytes, the file holds {}",
                bytes.len().saturating_sub(pos)
            )
        })?;
    let mut data = vec![vec![0.0f64; pixels]; c];
    for (i, px) in body.chunks_exact(4 * c).enumerate() {
        let (x, y) = (i % w, h - 1 - i / w);
        for (k, b) in px.chunks_exact(4).enumerate() {
            let b = [b[0], b[1], b[2], b[3]];
            let v = if scale < 0.0 {
                f32::from_le_bytes(b)
            } else {
                f32::from_be_bytes(b)
            };
            data[k][y * w + x] = f64::from(v);
        }
    }
    let raws = names
        .iter()
        .zip(data)
        .map(|(n, data)| Raw {
            name: n.to_string(),
            spacing: FLOAT_SPACING,
            data,
        })
        .collect();
    Ok((w, h, raws))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pfm_rgb(w: usize, h: usize, px: &[[f32; 3]]) -> Vec<u8> {
        let mut out = format!("PF\n{w} {h}\n-1\n").into_bytes();
        for y in (0..h).rev() {
            for x in 0..w {
                for c in px[y * w + x] {
                    out.extend_from_slice(&c.to_le_bytes());
                }
            }
        }
        out
    }

    #[test]
    fn pfm_rgb_luminance_and_channels() {
        let px = [
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
            [2.0, 2.0, 2.0],
        ];
        let (w, h, raws) = parse_pfm(&pfm_rgb(2, 2, &px)).unwrap();
        let p = select(w, h, raws, &Channel::Luminance, Holds::Values).unwrap();
        let want = [0.2126, 0.7152, 0.0722, 2.0];
        for (a, b) in p.data.iter().zip(want) {
            assert!((a - b).abs() < 1e-12, "{a} {b}");
        }
        let (w, h, raws) = parse_pfm(&pfm_rgb(2, 2, &px)).unwrap();
        let g = select(w, h, raws, &Channel::Named("G".into()), Holds::Values).unwrap();
        assert_eq!(g.data, [0.0, 1.0, 0.0, 2.0]);
        let (w, h, raws) = parse_pfm(&pfm_rgb(2, 2, &px)).unwrap();
        let e = select(w, h, raws, &Channel::Named("Z".into()), Holds::Values).unwrap_err();
        assert_eq!(e, "channels R, G, B");
        // A variance image: the Cauchy–Schwarz bound (Σ w σ)², equal to the variance for a
        // grey pixel.
        let (w, h, raws) = parse_pfm(&pfm_rgb(2, 2, &px)).unwrap();
        let v = select(w, h, raws, &Channel::Luminance, Holds::Variances).unwrap();
        assert!((v.data[3] - 2.0).abs() < 1e-12);
        assert!((v.data[0] - 0.2126f64.powi(2)).abs() < 1e-12);
    }

    #[test]
    fn pfm_lies_and_truncations_are_errors() {
        let good = pfm_rgb(2, 2, &[[1.0; 3]; 4]);
        for cut in 0..good.len() {
            assert!(parse_pfm(&good[..cut]).is_err(), "cut at {cut}");
        }
        assert!(parse_pfm(&good).is_ok());
        for header in [
            "PF\n100000 100000\n-1\n",
            "PF\n18446744073709551615 2\n-1\n",
            "PF\n0 2\n-1\n",
            "PF\n2 2\nnan\n",
            "P6\n2 2\n255\n",
        ] {
            let mut bytes = header.as_bytes().to_vec();
            bytes.extend_from_slice(&[0u8; 64]);
            assert!(parse_pfm(&bytes).is_err(), "{header:?}");
        }
    }
}
