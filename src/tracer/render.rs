//! Rendering: tiles in parallel (rayon), each pixel's samples in fixed batches, each batch
//! from its own stream.

use super::film::{Film, Moments, Region};
use super::image_io::{FloatFormat, output_paths, png_bytes};
use super::integrator::{Integrator, RayCount, Sampler};
use super::scene::Scene;
use super::tiling::{SPP_BATCH, TILE, batch_count, pixel_batch_rng, tiles};
use super::wavefront::Wavefront;
use crate::output::write_group;
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// A rendered film and the number of rays traced.
#[derive(Debug, Clone, PartialEq)]
pub struct Rendered {
    /// Per-pixel moments.
    pub film: Film,
    /// Rays traced (camera, continuation and shadow rays).
    pub rays: u64,
}

/// The moments of batch `b` (of [`batch_count`]`(spp)`) of pixel `(x, y)`: its
/// [`SPP_BATCH`] samples (fewer in the last batch), summarised by [`Moments::from_batch`].
#[inline]
fn pixel_batch(
    scene: &Scene,
    integrator: &Integrator,
    spp: u64,
    seed: u64,
    (x, y): (u32, u32),
    b: u64,
    rays: &mut RayCount,
) -> Moments {
    let index = y as u64 * scene.camera.width as u64 + x as u64;
    let mut sampler = Sampler::new(pixel_batch_rng(seed, index, b));
    let n = (spp - b * SPP_BATCH).min(SPP_BATCH) as usize;
    let mut values = [0.0; SPP_BATCH as usize];
    for v in &mut values[..n] {
        let ray = scene.camera.generate_ray(x, y, sampler.get_2d());
        *v = integrator.li(scene, ray, &mut sampler, rays);
    }
    Moments::from_batch(&values[..n])
}

/// The per-pixel moments of batch `b` over the tile `(x0, y0, x1, y1)` (row-major inside the
/// tile), and the rays traced: one unit of a sharded render (docs/distributed.md). Traced by
/// the [`Wavefront`] renderer where it applies (the same bits), else pixel by pixel.
pub fn tile_batch(
    scene: &Scene,
    integrator: &Integrator,
    spp: u64,
    seed: u64,
    tile: (u32, u32, u32, u32),
    b: u64,
) -> (Vec<Moments>, u64) {
    debug_assert!(b < batch_count(spp));
    match Wavefront::new(scene, integrator) {
        Some(w) => w.tile_batch(scene, spp, seed, tile, b),
        None => tile_batch_scalar(scene, integrator, spp, seed, tile, b),
    }
}

/// [`tile_batch`] pixel by pixel, whatever the scene (for tests: the wavefront renderer
/// must give the same bits).
#[doc(hidden)]
pub fn tile_batch_scalar(
    scene: &Scene,
    integrator: &Integrator,
    spp: u64,
    seed: u64,
    tile: (u32, u32, u32, u32),
    b: u64,
) -> (Vec<Moments>, u64) {
    let (x0, y0, x1, y1) = tile;
    let mut rays = RayCount::default();
    let mut out = Vec::with_capacity(((x1 - x0) * (y1 - y0)) as usize);
    for y in y0..y1 {
        for x in x0..x1 {
            out.push(pixel_batch(
                scene,
                integrator,
                spp,
                seed,
                (x, y),
                b,
                &mut rays,
            ));
        }
    }
    (out, rays.0)
}

/// Renders `scene` with `integrator`, `spp ≥ 1` samples per pixel, seeded `seed`.
///
/// # Mapping
///
/// Pixel `(x, y)`'s samples are cut into batches of [`SPP_BATCH`]; batch `b` draws from
/// [`pixel_batch_rng`]`(seed, y·width + x, b)`, its sample `j` a box-filter jitter in the
/// pixel then whatever the integrator needs, in order, pushed into the batch's
/// [`Moments`]; the pixel's moments are the batch moments merged in batch order. Tiles of
/// [`TILE`]² pixels run in parallel (rayon) and are gathered in tile order, so the film is
/// the same bits whatever the thread count, and the same as a sharded render's merged parts
/// (the units of [`tile_batch`] folded per pixel in batch order). `on_tile` is called once
/// per finished tile (for a progress bar).
///
/// # Example
///
/// ```
/// use mclab::tracer::integrator::{Integrator, IntegratorKind, Mutant};
/// use mclab::tracer::render::render;
/// use mclab::tracer::scene::Scene;
/// let sets = ["camera.width=8".to_string(), "camera.height=8".to_string()];
/// let scene = Scene::load("experiments/scenes/shadow.toml".as_ref(), &sets).unwrap();
/// let it = Integrator { kind: IntegratorKind::Nee, settings: scene.settings, mutant: Mutant::None };
/// let r = render(&scene, &it, 4, 1, &|| {});
/// assert_eq!(r.film.pixels.len(), 64);
/// assert!(r.film.stats().mean > 0.0);
/// ```
pub fn render(
    scene: &Scene,
    integrator: &Integrator,
    spp: u64,
    seed: u64,
    on_tile: &(dyn Fn() + Sync),
) -> Rendered {
    debug_assert!(spp >= 1);
    let (w, h) = (scene.camera.width, scene.camera.height);
    let tiles = tiles(w, h);
    let batches = batch_count(spp);
    let wave = Wavefront::new(scene, integrator);
    let done: Vec<(Vec<Moments>, u64)> = tiles
        .par_iter()
        .map(|&(x0, y0, x1, y1)| {
            if let Some(w) = &wave {
                // Batch by batch over the tile, merged per pixel in batch order: the same
                // operations on each pixel's moments as the loop below.
                let mut out = vec![Moments::new(); ((x1 - x0) * (y1 - y0)) as usize];
                let mut rays = 0;
                for b in 0..batches {
                    let (m, r) = w.tile_batch(scene, spp, seed, (x0, y0, x1, y1), b);
                    for (acc, m) in out.iter_mut().zip(&m) {
                        acc.merge(m);
                    }
                    rays += r;
                }
                on_tile();
                return (out, rays);
            }
            let mut out = Vec::with_capacity(((x1 - x0) * (y1 - y0)) as usize);
            let mut rays = RayCount::default();
            for y in y0..y1 {
                for x in x0..x1 {
                    let mut m = Moments::new();
                    for b in 0..batches {
                        m.merge(&pixel_batch(
                            scene,
                            integrator,
                            spp,
                            seed,
                            (x, y),
                            b,
                            &mut rays,
                        ));
                    }
                    out.push(m);
                }
            }
            on_tile();
            (out, rays.0)
        })
        .collect();
    let mut film = Film::new(w, h);
    let mut rays = 0;
    for (&tile, (pixels, r)) in tiles.iter().zip(done) {
        rays += r;
        film.merge_tile(tile, &pixels);
    }
    Rendered { film, rays }
}

/// The number of tiles [`render`] cuts the image into.
pub fn tile_count(scene: &Scene) -> u64 {
    scene.camera.width.div_ceil(TILE) as u64 * scene.camera.height.div_ceil(TILE) as u64
}

/// What `mclab render` reports about a film: the `--json` object of the contract
/// (ARCHITECTURE.md): `scene, integrator, width, height, spp, seed, seconds,
/// samples_per_second, rays_per_second, mean, mean_sample_variance`, and the region's two
/// statistics when `region` is given. `seconds` is the render's (or the sum of a sharded
/// render's parts'); it and the two rates are timings, everything else is a function of the
/// film.
#[allow(clippy::too_many_arguments)]
pub fn summary_json(
    scene: &str,
    integrator: &str,
    film: &Film,
    spp: u64,
    seed: u64,
    seconds: f64,
    rays: u64,
    region: Option<Region>,
) -> serde_json::Value {
    let all = film.stats();
    let samples = film.width as f64 * film.height as f64 * spp as f64;
    let secs = seconds.max(1e-9);
    let mut obj = serde_json::json!({
        "scene": scene,
        "integrator": integrator,
        "width": film.width,
        "height": film.height,
        "spp": spp,
        "seed": seed,
        "seconds": seconds,
        "samples_per_second": samples / secs,
        "rays_per_second": rays as f64 / secs,
        "mean": all.mean,
        "mean_sample_variance": all.mean_sample_variance,
    });
    if let Some(r) = region {
        let s = film.region_stats(r);
        obj["region_mean"] = s.mean.into();
        obj["region_mean_sample_variance"] = s.mean_sample_variance.into();
    }
    obj
}

/// Writes the files of a render to `out` (`FILE.exr` or `FILE.pfm`): the mean image, the
/// tonemapped `FILE.png` and `FILE.variance.EXT` (sample variance / spp), all three or none.
/// Returns the three paths; the error is one line naming the file.
pub fn write_outputs(
    out: &Path,
    format: FloatFormat,
    film: &Film,
) -> Result<(PathBuf, PathBuf, PathBuf), String> {
    let (w, h) = (film.width, film.height);
    let (mean_path, png, var_path) = output_paths(out, format);
    let mean = film.mean_image();
    let encoded = |path: &Path, bytes: Result<Vec<u8>, String>| {
        bytes.map_err(|e| format!("--out: cannot encode {}: {e}", path.display()))
    };
    let mean_bytes = encoded(&mean_path, format.encode(w, h, &mean))?;
    let png_data = encoded(&png, png_bytes(w, h, &mean))?;
    let var_bytes = encoded(&var_path, format.encode(w, h, &film.variance_image()))?;
    // All three or none (`write_group`): a failed write leaves no half result.
    write_group(&[
        (&mean_path, &mean_bytes),
        (&png, &png_data),
        (&var_path, &var_bytes),
    ])
    .map_err(|e| format!("--out: must be writable, got {} ({e})", mean_path.display()))?;
    Ok((mean_path, png, var_path))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tracer::integrator::{IntegratorKind, Mutant};

    const SEED: u64 = 0x5eed_7e17;

    fn scene() -> (Scene, Integrator) {
        let sets = [
            "camera.width=19".to_string(),
            "camera.height=17".to_string(),
        ];
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments/scenes/shadow.toml");
        let scene = Scene::load(&path, &sets).unwrap();
        let it = Integrator {
            kind: IntegratorKind::Nee,
            settings: scene.settings,
            mutant: Mutant::None,
        };
        (scene, it)
    }

    /// The film of a render equals its (tile, batch) units folded per pixel in batch order,
    /// whatever order the units are computed in; would catch a render whose streams or
    /// merge order differ from the units a sharded render writes.
    #[test]
    fn render_is_the_fold_of_its_tile_batches() {
        let (scene, it) = scene();
        let spp = 2 * SPP_BATCH + 5;
        let r = render(&scene, &it, spp, SEED, &|| {});
        let ts = tiles(19, 17);
        assert_eq!(ts.len(), 4);
        let mut units: Vec<_> = (0..ts.len())
            .flat_map(|t| (0..batch_count(spp)).map(move |b| (t, b)))
            .map(|(t, b)| (t, b, tile_batch(&scene, &it, spp, SEED, ts[t], b)))
            .collect();
        units.reverse();
        units.sort_by_key(|&(_, b, _)| b);
        let mut film = Film::new(19, 17);
        let mut rays = 0;
        for (t, _, (m, n)) in &units {
            film.merge_tile(ts[*t], m);
            rays += n;
        }
        assert_eq!(film, r.film);
        assert_eq!(rays, r.rays);
        assert!(film.pixels.iter().all(|p| p.count() == spp));
    }
}
