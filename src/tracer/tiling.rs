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
