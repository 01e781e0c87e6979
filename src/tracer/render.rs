//! Rendering: tiles in parallel (rayon), each pixel's samples in fixed batches, each batch
//! from its own stream, the batches in timed passes ([`super::passes`]).

use super::film::{Film, Moments, Region};
use super::image_io::{FloatFormat, output_paths, png_bytes};
use super::integrator::{Integrator, RayCount, Sampler};
use super::passes::{RenderTiming, passes};
use super::scene::Scene;
use super::tiling::{SPP_BATCH, TILE, batch_count, pixel_batch_rng, tile_rows, tiles};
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
/// [`TILE`]² pixels run in parallel (rayon), in the timed passes of [`passes`], so the
/// film is the same bits whatever the thread count and the passes, and the same as a
/// sharded render's merged parts (the units of [`tile_batch`] folded per pixel in batch
/// order). `on_tile` is called once per finished tile (for a progress bar).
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
    render_timed(scene, integrator, spp, seed, on_tile, None).0
}

/// The film after the passes up to a checkpoint of [`render_timed`]: a render at `spp`.
#[derive(Debug, Clone, Copy)]
pub struct Checkpoint<'a> {
    /// Samples every pixel has.
    pub spp: u64,
    /// Wall-clock seconds of the passes up to here.
    pub seconds: f64,
    /// The film: the same bits as [`render`] at `spp`.
    pub film: &'a Film,
}

/// [`render`], timed pass by pass ([`passes`]): the film, and each pass's seconds and
/// samples with the checkpoints' spp and cumulative seconds. `on_checkpoint`, where given,
/// sees the film at each checkpoint (the last is the whole render): the render's own film,
/// lent between passes, never a copy.
///
/// # Example
///
/// ```
/// use mclab::tracer::integrator::{Integrator, IntegratorKind, Mutant};
/// use mclab::tracer::render::{render, render_timed};
/// use mclab::tracer::scene::Scene;
/// let sets = ["camera.width=8".to_string(), "camera.height=8".to_string()];
/// let scene = Scene::load("experiments/scenes/shadow.toml".as_ref(), &sets).unwrap();
/// let it = Integrator { kind: IntegratorKind::Nee, settings: scene.settings, mutant: Mutant::None };
/// let mut spp = Vec::new();
/// let (r, timing) = render_timed(&scene, &it, 40, 1, &|| {}, Some(&mut |c| spp.push(c.spp)));
/// assert_eq!(spp, [16, 32, 40]); // one tile: one pass per batch
/// assert_eq!(timing.checkpoints.len(), 3);
/// assert_eq!(r, render(&scene, &it, 40, 1, &|| {}));
/// ```
pub fn render_timed(
    scene: &Scene,
    integrator: &Integrator,
    spp: u64,
    seed: u64,
    on_tile: &(dyn Fn() + Sync),
    mut on_checkpoint: Option<&mut dyn FnMut(&Checkpoint<'_>)>,
) -> (Rendered, RenderTiming) {
    debug_assert!(spp >= 1);
    let (w, h) = (scene.camera.width, scene.camera.height);
    let tiles = tiles(w, h);
    let batches = batch_count(spp);
    let wave = Wavefront::new(scene, integrator);
    let area = |&(x0, y0, x1, y1): &(u32, u32, u32, u32)| ((x1 - x0) * (y1 - y0)) as usize;
    // The film is the accumulator: each tile's batches are merged into its pixels in place,
    // in batch order, so the film after a pass is the checkpoint's film as it stands, and
    // the last one is the render's. Rays are counted per tile and summed in tile order.
    let mut film = Film::new(w, h);
    let mut tile_rays = vec![0u64; tiles.len()];
    let mut timing = RenderTiming {
        pixels: w as u64 * h as u64,
        ..RenderTiming::default()
    };
    let mut elapsed = 0.0;
    for (i, pass) in passes(batches, tiles.len()).iter().enumerate() {
        let start = std::time::Instant::now();
        // The pass's tiles, one rayon job each: a thread that runs out of work takes any
        // tile not yet started, so the pass waits at its end for at most one tile.
        let jobs: Vec<_> = tile_rows(&mut film.pixels, w, h)
            .into_iter()
            .zip(tile_rays.iter_mut())
            .zip(&tiles)
            .enumerate()
            .filter(|(t, _)| pass.has_tile(*t))
            .map(|(_, job)| job)
            .collect();
        jobs.into_par_iter()
            .with_max_len(1)
            .for_each(|((mut rows, rays), &tile)| {
                let tw = (tile.2 - tile.0) as usize;
                for b in pass.batches.clone() {
                    let (m, r) = match &wave {
                        Some(wf) => wf.tile_batch(scene, spp, seed, tile, b),
                        None => tile_batch_scalar(scene, integrator, spp, seed, tile, b),
                    };
                    for (row, m) in rows.iter_mut().zip(m.chunks_exact(tw)) {
                        for (a, m) in row.iter_mut().zip(m) {
                            a.merge(m);
                        }
                    }
                    *rays += r;
                }
                if pass.batches.end == batches {
                    on_tile();
                }
            });
        let seconds = start.elapsed().as_secs_f64();
        let per_pixel: u64 = pass
            .batches
            .clone()
            .map(|b| (spp - b * SPP_BATCH).min(SPP_BATCH))
            .sum();
        let pixels: u64 = (0..tiles.len())
            .filter(|&t| pass.has_tile(t))
            .map(|t| area(&tiles[t]) as u64)
            .sum();
        timing.pieces.add(i, seconds, per_pixel * pixels);
        elapsed += seconds;
        if pass.ends_checkpoint() {
            let done = (pass.batches.end * SPP_BATCH).min(spp);
            timing.checkpoints.push((done, elapsed));
            if let Some(f) = on_checkpoint.as_mut() {
                f(&Checkpoint {
                    spp: done,
                    seconds: elapsed,
                    film: &film,
                });
            }
        }
    }
    let rays = tile_rays.iter().sum();
    (Rendered { film, rays }, timing)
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
///
/// With the render's `timing` ([`render_timed`]) it also has `seconds_per_spp` (the
/// passes' ratio estimate `pixels·Σsᵢ/Σnᵢ`), `seconds_per_spp_ci` (its 95 % Student t
/// interval from the passes as replicates, Cochran 1977 ch. 6; `null` with fewer than five
/// passes), `pieces` (each pass's `samples` and `seconds`) and `checkpoints` (each
/// checkpoint's `spp` and cumulative `seconds`; the last is the whole render).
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
    timing: Option<&RenderTiming>,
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
    if let Some(t) = timing {
        obj["seconds_per_spp"] = t.seconds_per_spp().into();
        obj["seconds_per_spp_ci"] = t
            .seconds_per_spp_ci(0.95)
            .map(|ci| serde_json::json!([ci.lo, ci.hi]))
            .unwrap_or(serde_json::Value::Null);
        obj["pieces"] = t
            .pieces
            .pieces()
            .map(|(s, n)| serde_json::json!({"samples": n, "seconds": s}))
            .collect();
        obj["checkpoints"] = t
            .checkpoints
            .iter()
            .map(|&(n, s)| serde_json::json!({"spp": n, "seconds": s}))
            .collect();
    }
    obj
}

/// The file of a render's checkpoint images beside `out`: `FILE.checkpoints.EXT`.
pub fn checkpoints_path(out: &Path, format: FloatFormat) -> PathBuf {
    out.with_extension(format!("checkpoints.{}", format.ext()))
}

/// Writes the files of a render to `out` (`FILE.exr` or `FILE.pfm`): the mean image, the
/// tonemapped `FILE.png` and `FILE.variance.EXT` (sample variance / spp), and, when
/// `checkpoints` holds any, `FILE.checkpoints.EXT`: the mean images at the checkpoints
/// before the last (the last is the mean image), stacked top to bottom in checkpoint order
/// (`width × k·height`). All or none. Returns the mean, PNG and variance paths; the error
/// is one line naming the file.
pub fn write_outputs(
    out: &Path,
    format: FloatFormat,
    film: &Film,
    checkpoints: &[Vec<f64>],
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
    let mut group: Vec<(&Path, &[u8])> = vec![
        (&mean_path, &mean_bytes),
        (&png, &png_data),
        (&var_path, &var_bytes),
    ];
    let stack_path = checkpoints_path(out, format);
    let stack_bytes;
    if !checkpoints.is_empty() {
        debug_assert!(checkpoints.iter().all(|c| c.len() == mean.len()));
        let stacked: Vec<f64> = checkpoints.concat();
        let rows = h * checkpoints.len() as u32;
        stack_bytes = encoded(&stack_path, format.encode(w, rows, &stacked))?;
        group.push((&stack_path, &stack_bytes));
    }
    // All or none (`write_group`): a failed write leaves no half result.
    write_group(&group)
        .map_err(|e| format!("--out: must be writable, got {} ({e})", mean_path.display()))?;
    if checkpoints.is_empty() {
        // A stack left by an earlier render to the same path is not this render's.
        let _ = std::fs::remove_file(&stack_path);
    }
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

    /// The pieced render against the unpieced definition, and its checkpoints against
    /// renders at their spp: at 100 spp (7 batches: seven passes of one batch each) and at
    /// 37 spp (3 batches: two tile groups per batch), the film is the fold of its (tile,
    /// batch) units in batch order (the render without passes), the same with 1 and 2
    /// threads, and each checkpoint's film is the same bits as `render` at its spp. Would
    /// catch a pass that skips or repeats a unit, merges a pixel out of batch order, or a
    /// checkpoint taken mid-batch.
    #[test]
    fn pieced_render_is_the_unpieced_one_and_its_checkpoints_are_renders() {
        let (scene, it) = scene();
        let ts = tiles(19, 17);
        for spp in [100, 2 * SPP_BATCH + 5] {
            let mut films: Vec<(u64, Film)> = Vec::new();
            let run = |threads: usize, films: &mut Vec<(u64, Film)>| {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .unwrap();
                pool.install(|| {
                    render_timed(
                        &scene,
                        &it,
                        spp,
                        SEED,
                        &|| {},
                        Some(&mut |c| films.push((c.spp, c.film.clone()))),
                    )
                })
            };
            let (one, timing) = run(1, &mut Vec::new());
            let (two, _) = run(2, &mut films);
            assert_eq!(one, two, "spp {spp}: thread count");
            let mut folded = Film::new(19, 17);
            let mut rays = 0;
            for b in 0..batch_count(spp) {
                for &t in &ts {
                    let (m, n) = tile_batch(&scene, &it, spp, SEED, t, b);
                    folded.merge_tile(t, &m);
                    rays += n;
                }
            }
            assert_eq!(
                (&folded, rays),
                (&two.film, two.rays),
                "spp {spp}: unpieced"
            );
            let want: Vec<u64> = (1..=batch_count(spp))
                .map(|k| (k * SPP_BATCH).min(spp))
                .collect();
            let got: Vec<u64> = films.iter().map(|f| f.0).collect();
            assert_eq!(got, want);
            assert_eq!(
                timing.checkpoints.iter().map(|c| c.0).collect::<Vec<_>>(),
                want
            );
            for (n, film) in &films {
                assert_eq!(film, &render(&scene, &it, *n, SEED, &|| {}).film, "{n} spp");
            }
            // Every sample is in one timed pass; enough passes for a timing interval.
            let samples: u64 = timing.pieces.pieces().map(|p| p.1).sum();
            assert_eq!(samples, 19 * 17 * spp);
            assert!(timing.pieces.len() >= 5, "{} passes", timing.pieces.len());
        }
        // The test can fail: a checkpoint is not the whole render.
        assert_ne!(
            render(&scene, &it, 16, SEED, &|| {}).film,
            render(&scene, &it, 32, SEED, &|| {}).film
        );
    }
}
