//! How a render is cut into work: square tiles of pixels, and each pixel's samples into
//! fixed batches, each batch drawing from its own stream. The per-pixel and wavefront paths
//! and sharded renders cut it the same way, so they produce the same bits.

use crate::points::stream::{batch_rng, stream_seed};

/// Side of a square tile, in pixels.
pub const TILE: u32 = 16;

/// Samples per pixel per batch: a pixel's samples are cut into batches of this many, the
/// last one shorter; batch `b` of pixel `p` draws from its own stream. Fixed (never
/// dependent on how a render is sharded), so a sharded render merges into the same bits.
pub const SPP_BATCH: u64 = 16;

/// The number of sample batches of a pixel with `spp` samples.
pub fn batch_count(spp: u64) -> u64 {
    spp.div_ceil(SPP_BATCH)
}

/// The stream of batch `b` of pixel `index = y·width + x`: `batch_rng(stream_seed(seed,
/// index), b)`.
pub fn pixel_batch_rng(seed: u64, index: u64, b: u64) -> rand_xoshiro::Xoshiro256PlusPlus {
    batch_rng(stream_seed(seed, index), b)
}

/// The tiles of a `width × height` image in tile order (row of tiles by row of tiles),
/// each as its pixel rectangle `(x0, y0, x1, y1)`.
pub fn tiles(width: u32, height: u32) -> Vec<(u32, u32, u32, u32)> {
    let tiles_x = width.div_ceil(TILE);
    let tiles_y = height.div_ceil(TILE);
    (0..tiles_y)
        .flat_map(|ty| (0..tiles_x).map(move |tx| (tx, ty)))
        .map(|(tx, ty)| {
            let (x0, y0) = (tx * TILE, ty * TILE);
            (x0, y0, (x0 + TILE).min(width), (y0 + TILE).min(height))
        })
        .collect()
}

/// Each tile's rows of a row-major `width × height` image `pixels`, as disjoint mutable
/// slices: `rows[t][r]` is row `r` of tile `t` of [`tiles`]`(width, height)` (its pixels
/// `x0..x1` of image row `y0 + r`), so the tiles can be written in parallel in place.
/// Precondition (debug-asserted): `pixels.len() == width·height`; pixels past it are in no
/// tile.
pub(crate) fn tile_rows<T>(pixels: &mut [T], width: u32, height: u32) -> Vec<Vec<&mut [T]>> {
    debug_assert_eq!(pixels.len(), width as usize * height as usize);
    let tiles_x = width.div_ceil(TILE) as usize;
    let tiles_y = height.div_ceil(TILE) as usize;
    let mut rows: Vec<Vec<&mut [T]>> = (0..tiles_x * tiles_y)
        .map(|_| Vec::with_capacity(TILE as usize))
        .collect();
    for (y, mut row) in pixels
        .chunks_mut(width.max(1) as usize)
        .take(height as usize)
        .enumerate()
    {
        let first = y / TILE as usize * tiles_x;
        for tile in &mut rows[first..first + tiles_x] {
            let (piece, rest) = row.split_at_mut(row.len().min(TILE as usize));
            tile.push(piece);
            row = rest;
        }
    }
    rows
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Whether `rows` is the tile layout of a `w × h` image whose pixel `(x, y)` holds
    /// `y·w + x`: tile `t`'s row `r` holds the pixels `x0..x1` of image row `y0 + r`.
    fn is_tile_layout(rows: &[Vec<&mut [u32]>], w: u32, h: u32) -> bool {
        let ts = tiles(w, h);
        rows.len() == ts.len()
            && rows.iter().zip(&ts).all(|(r, &(x0, y0, x1, y1))| {
                r.len() == (y1 - y0) as usize
                    && r.iter().enumerate().all(|(k, row)| {
                        let y = y0 + k as u32;
                        *row == (x0..x1).map(|x| y * w + x).collect::<Vec<_>>().as_slice()
                    })
            })
    }

    /// The tiles' rows are the pixels of [`tiles`], on images whose sides are and are not
    /// multiples of [`TILE`]; a layout one pixel off (a tile's rows taken from the row
    /// below) is rejected by the same check.
    #[test]
    fn tile_rows_are_the_pixels_of_each_tile() {
        for (w, h) in [(19, 17), (32, 16), (1, 1), (40, 3), (256, 256)] {
            let mut image: Vec<u32> = (0..w * h).collect();
            assert!(
                is_tile_layout(&tile_rows(&mut image, w, h), w, h),
                "{w}×{h}"
            );
        }
        let (w, h) = (19, 17);
        let mut image: Vec<u32> = (0..w * h).collect();
        let mut shifted: Vec<u32> = (w..w * h + w).collect();
        assert!(is_tile_layout(&tile_rows(&mut image, w, h), w, h));
        assert!(!is_tile_layout(&tile_rows(&mut shifted, w, h), w, h));
    }
}
