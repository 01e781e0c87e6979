//! The film: per-pixel streaming moments of the radiance estimates.
//!
//! Each pixel keeps a [`Moments`] (the lab's mergeable moments: count, double-word mean,
//! central sums to fourth order, hit count, largest value). A pixel's samples are taken in
//! fixed batches, each in order by one task, and the batches' moments are merged into the
//! pixel in batch order, so the result is independent of the thread count. Cost: measured with callgrind on `shadow.toml` (`light`, 64 × 64 × 16), a push
//! is about 74 instructions more than a three-field Welford accumulator, 5% of the
//! cheapest integrator's 1390 per sample (less for the others) — accepted for one
//! accumulator across the lab, its double-word mean, and its diagnostics (`nonzero`,
//! `max_abs` flag firefly pixels).

pub use crate::stats::moments::Moments;

/// The variance of a pixel estimate (its mean): sample variance / n (`0` when empty).
#[inline]
pub fn variance_of_mean(m: &Moments) -> f64 {
    if m.count() == 0 {
        0.0
    } else {
        m.variance() / m.count() as f64
    }
}

/// A pixel rectangle `[x0, x1) × [y0, y1)`, `y` down from the top row.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Region {
    /// Left column (inclusive).
    pub x0: u32,
    /// Top row (inclusive).
    pub y0: u32,
    /// Right column (exclusive).
    pub x1: u32,
    /// Bottom row (exclusive).
    pub y1: u32,
}

/// Mean statistics over a set of pixels of a film (a [`Region`] or the whole image).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PixelStats {
    /// Mean over pixels of the pixel estimates.
    pub mean: f64,
    /// Mean over pixels of the per-sample variance.
    pub mean_sample_variance: f64,
    /// Variance of `mean` as an estimator: `Σ Var(pixel estimate) / npix²` (pixels are
    /// independent).
    pub variance_of_mean: f64,
    /// Number of pixels.
    pub pixels: u64,
}

/// An image of per-pixel moments, row-major, top row first.
#[derive(Debug, Clone, PartialEq)]
pub struct Film {
    /// Width.
    pub width: u32,
    /// Height.
    pub height: u32,
    /// Per-pixel moments, `pixels[y·width + x]`.
    pub pixels: Vec<Moments>,
}

impl Film {
    /// An empty film.
    pub fn new(width: u32, height: u32) -> Film {
        Film {
            width,
            height,
            pixels: vec![Moments::new(); width as usize * height as usize],
        }
    }

    /// Merges per-pixel moments of the tile `(x0, y0, x1, y1)` (row-major inside the tile)
    /// into the film: `pixels[y·width + x].merge(tile[i])`. Merging the batches of a pixel in
    /// batch order is how a render and a merge of render parts build the same bits.
    pub fn merge_tile(&mut self, tile: (u32, u32, u32, u32), moments: &[Moments]) {
        let (x0, y0, x1, y1) = tile;
        let tw = (x1 - x0) as usize;
        debug_assert_eq!(moments.len(), tw * (y1 - y0) as usize);
        for (i, m) in moments.iter().enumerate() {
            let (x, y) = (x0 as usize + i % tw, y0 as usize + i / tw);
            self.pixels[y * self.width as usize + x].merge(m);
        }
    }

    /// The image of pixel means.
    pub fn mean_image(&self) -> Vec<f64> {
        self.pixels.iter().map(|p| p.mean()).collect()
    }

    /// The image of the variance of each pixel estimate (sample variance / spp).
    pub fn variance_image(&self) -> Vec<f64> {
        self.pixels.iter().map(variance_of_mean).collect()
    }

    /// Statistics over the whole image.
    pub fn stats(&self) -> PixelStats {
        self.region_stats(Region {
            x0: 0,
            y0: 0,
            x1: self.width,
            y1: self.height,
        })
    }

    /// Statistics over `region` (which must lie inside the film and be non-empty).
    pub fn region_stats(&self, region: Region) -> PixelStats {
        let mut mean = crate::math::NeumaierSum::new();
        let mut var = crate::math::NeumaierSum::new();
        let mut var_mean = crate::math::NeumaierSum::new();
        let mut count = 0u64;
        for y in region.y0..region.y1.min(self.height) {
            for x in region.x0..region.x1.min(self.width) {
                let p = &self.pixels[(y * self.width + x) as usize];
                mean.add(p.mean());
                var.add(p.variance());
                var_mean.add(variance_of_mean(p));
                count += 1;
            }
        }
        let c = count.max(1) as f64;
        PixelStats {
            mean: mean.value() / c,
            mean_sample_variance: var.value() / c,
            variance_of_mean: var_mean.value() / (c * c),
            pixels: count,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pixel_variance_of_the_mean() {
        // Deviations −2.5, −1.5, 0.5, 3.5: M2 = 21, s² = 7, Var(mean) = 7/4.
        let m = Moments::from_slice(&[1.0, 2.0, 4.0, 7.0]);
        assert_eq!(m.mean(), 3.5);
        assert!(
            (m.m2() - 21.0).abs() <= 4.0 * f64::EPSILON * 21.0,
            "{}",
            m.m2()
        );
        assert!((variance_of_mean(&m) - 7.0 / 4.0).abs() <= 4.0 * f64::EPSILON * 1.75);
        assert_eq!(variance_of_mean(&Moments::new()), 0.0);
    }

    #[test]
    fn region_statistics() {
        let mut f = Film::new(2, 2);
        for (i, p) in f.pixels.iter_mut().enumerate() {
            p.push(i as f64);
            p.push(i as f64 + 2.0);
        }
        let r = f.region_stats(Region {
            x0: 1,
            y0: 0,
            x1: 2,
            y1: 2,
        });
        // Pixels 1 and 3: means 2 and 4; sample variance 2 each; variance of mean 1 each.
        assert_eq!((r.mean, r.mean_sample_variance, r.pixels), (3.0, 2.0, 2));
        assert_eq!(r.variance_of_mean, 0.5);
    }
}
