//! Sharded renders: the units of one render are (tile, sample batch) pairs; a part holds
//! their per-pixel moments; the merge folds them per pixel in batch order into the film
//! [`render`](crate::tracer::render::render) computes in one go.
//!
//! Unit `u = t·B + b` is batch `b` (of `B =` [`batch_count`]`(spp)`, each
//! [`SPP_BATCH`] samples per pixel) of tile `t` (of
//! [`tiles`], in tile order). Pixel `p`'s batch `b` draws from its own stream
//! `(seed, p, b)`, so a unit is a function of the scene, integrator, spp, seed and `u`
//! alone.
//!
//! # Example
//!
//! ```
//! use mclab::shard::{Shard, image};
//! use mclab::tracer::integrator::{Integrator, IntegratorKind, Mutant};
//! use mclab::tracer::render::render;
//! use mclab::tracer::scene::Scene;
//! let sets = ["camera.width=8".to_string(), "camera.height=8".to_string()];
//! let scene = Scene::load("experiments/scenes/shadow.toml".as_ref(), &sets).unwrap();
//! let it = Integrator { kind: IntegratorKind::Nee, settings: scene.settings, mutant: Mutant::None };
//! let job = image::RenderJob { scene_name: "shadow".into(), scene: &scene, integrator: &it, spp: 20, seed: 3 };
//! let parts: Vec<_> = (1..=2).map(|i| job.part(Shard { index: i, count: 2 })).collect();
//! let (film, rays, _) = image::assemble(&job.header(Shard::WHOLE).run, &parts.iter().collect::<Vec<_>>()).unwrap();
//! let whole = render(&scene, &it, 20, 3, &|| {});
//! assert_eq!((film, rays), (whole.film, whole.rays));
//! ```

use super::Shard;
use super::part::{
    Header, VERSION, checked_moments, debug_hash, expect_field, moments_to_json, unit_count_field,
    unit_error, unit_field, unit_seconds,
};
use crate::tracer::film::Film;
use crate::tracer::integrator::Integrator;
use crate::tracer::render::tile_batch;
use crate::tracer::scene::Scene;
use crate::tracer::tiling::{SPP_BATCH, TILE, batch_count, tiles};
use rayon::prelude::*;
use serde_json::{Value, json};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// One render, as a sharded run sees it.
#[derive(Debug, Clone, Copy)]
pub struct RenderJob<'a> {
    /// The scene path as given (the summary's `scene`).
    pub scene_name: &'a str,
    /// The loaded scene (overrides applied).
    pub scene: &'a Scene,
    /// The integrator.
    pub integrator: &'a Integrator,
    /// Samples per pixel.
    pub spp: u64,
    /// The render's seed.
    pub seed: u64,
}

/// A render part's units, each `{unit, tile, batch, rays, seconds, pixels}`.
pub type Units = Vec<Value>;

impl RenderJob<'_> {
    /// How many units the render has: tiles × batches (saturating at `u64::MAX`, which
    /// [`RenderJob::check_size`] refuses).
    pub fn units_total(&self) -> u64 {
        let (w, h) = (self.scene.camera.width, self.scene.camera.height);
        (tiles(w, h).len() as u64).saturating_mul(batch_count(self.spp))
    }

    /// Refuses a shard whose part would not fit ([`super::check_part_size`]): its units
    /// times the pixels of a tile times [`super::MOMENTS_BYTES`], before anything is
    /// computed or allocated.
    pub fn check_size(&self, shard: Shard) -> Result<(), crate::ParamError> {
        let (w, h) = (self.scene.camera.width, self.scene.camera.height);
        let total = (tiles(w, h).len() as u64).checked_mul(batch_count(self.spp));
        let per_unit = u64::from(w.min(TILE)) * u64::from(h.min(TILE)) * super::MOMENTS_BYTES;
        let bytes = total.and_then(|t| shard.unit_count(t).checked_mul(per_unit));
        super::check_part_size("--spp", shard, bytes)
    }

    /// The hash of what the render is: the loaded scene (its `Debug` form, overrides
    /// applied), the integrator, spp, seed, batch size and part format version.
    pub fn identity(&self) -> String {
        debug_hash(&(
            VERSION,
            "render",
            self.scene,
            self.integrator,
            self.spp,
            self.seed,
            SPP_BATCH,
        ))
    }

    /// The header of shard `shard`'s part.
    pub fn header(&self, shard: Shard) -> Header {
        Header {
            kind: "render".to_string(),
            identity: self.identity(),
            name: self.scene_name.to_string(),
            seed: self.seed,
            shard,
            units_total: self.units_total(),
            run: json!({
                "scene": self.scene_name,
                "integrator": self.integrator.kind.name(),
                "width": self.scene.camera.width,
                "height": self.scene.camera.height,
                "spp": self.spp,
                "spp_batch": SPP_BATCH,
            }),
        }
    }

    /// Computes shard `shard`'s units (in parallel, gathered in unit order).
    pub fn units(&self, shard: Shard) -> Units {
        let (w, h) = (self.scene.camera.width, self.scene.camera.height);
        let ts = tiles(w, h);
        let nb = batch_count(self.spp);
        let us: Vec<u64> = shard.units(self.units_total()).collect();
        us.par_iter()
            .map(|&u| {
                let (t, b) = (u / nb, u % nb);
                let start = Instant::now();
                let (pixels, rays) = tile_batch(
                    self.scene,
                    self.integrator,
                    self.spp,
                    self.seed,
                    ts[t as usize],
                    b,
                );
                json!({
                    "unit": u,
                    "tile": t,
                    "batch": b,
                    "rays": rays,
                    "seconds": start.elapsed().as_secs_f64(),
                    "pixels": pixels.iter().map(moments_to_json).collect::<Vec<_>>(),
                })
            })
            .collect()
    }

    /// Shard `shard`'s part, in memory (header and units), as [`super::part::read_part`]
    /// would return it.
    pub fn part(&self, shard: Shard) -> super::part::Part {
        super::part::Part {
            path: PathBuf::from(format!("<shard {shard}>")),
            header: self.header(shard),
            units: self.units(shard),
        }
    }
}

/// Checks every field of a render unit (tile `t`, batch `b` of a render at `spp`; `cell`
/// when it is a spec's): the tile and batch it claims, one moments array of the batch's
/// sample count per pixel of the tile, the rays and seconds. Returns the pixels, rays and
/// seconds.
pub fn render_unit(
    u: &Value,
    cell: Option<u64>,
    tile: (u64, (u32, u32, u32, u32)),
    b: u64,
    spp: u64,
) -> Result<(Vec<crate::stats::moments::Moments>, u64, f64), crate::ParamError> {
    if let Some(c) = cell {
        expect_field(u, "cell", &json!(c))?;
    }
    let (t, (x0, y0, x1, y1)) = tile;
    expect_field(u, "tile", &json!(t))?;
    expect_field(u, "batch", &json!(b))?;
    let per_pixel = (spp - b * SPP_BATCH).min(SPP_BATCH);
    let count = ((x1 - x0) * (y1 - y0)) as usize;
    let pixels = u
        .get("pixels")
        .and_then(Value::as_array)
        .filter(|a| a.len() == count)
        .ok_or_else(|| {
            unit_error(
                u,
                "pixels",
                &format!("an array of {count} moments"),
                Some(&json!("another value")),
            )
        })?
        .iter()
        .enumerate()
        .map(|(i, p)| checked_moments(&unit_field(u, &format!("pixels[{i}]")), Some(p), per_pixel))
        .collect::<Result<Vec<_>, _>>()?;
    let rays = unit_count_field(u, "rays")?;
    let seconds = unit_seconds(u)?;
    Ok((pixels, rays, seconds))
}

/// The part file of shard `shard` of a render whose image is `out`: `FILE.part-I-of-N.json`
/// beside `FILE.EXT`.
pub fn part_path(out: &Path, shard: Shard) -> PathBuf {
    out.with_extension(format!("part-{}-of-{}.json", shard.index, shard.count))
}

/// Folds the units of a checked, complete set of render parts (any order) into the film, in
/// unit order (each pixel's batches in batch order): the film, the rays traced and the
/// summed seconds of the units. `run` is the parts' `run` header.
pub fn assemble(run: &Value, parts: &[&super::part::Part]) -> Result<(Film, u64, f64), String> {
    let dim = |k: &str| {
        run.get(k)
            .and_then(Value::as_u64)
            .and_then(|x| u32::try_from(x).ok())
            .ok_or_else(|| format!("render part: no \"{k}\" in its run header"))
    };
    let (w, h) = (dim("width")?, dim("height")?);
    let max = crate::tracer::camera::MAX_RESOLUTION;
    if !(1..=max).contains(&w) || !(1..=max).contains(&h) {
        return Err(format!(
            "render part: width and height must be in [1, {max}], got {w}x{h}"
        ));
    }
    crate::tracer::image_io::check_image_size(w, h).map_err(|e| format!("render part: {e}"))?;
    if run.get("spp_batch").and_then(Value::as_u64) != Some(SPP_BATCH) {
        return Err(format!(
            "render part: made with another spp_batch than this mclab's {SPP_BATCH}"
        ));
    }
    let spp = run
        .get("spp")
        .and_then(Value::as_u64)
        .filter(|&s| s >= 1)
        .ok_or("render part: no \"spp\" >= 1 in its run header")?;
    // The header's sizes against the units the parts hold (every one of them is there:
    // `read_set` checked), before the film is allocated from them.
    let nb = batch_count(spp);
    let total = parts.first().map_or(0, |p| p.header.units_total);
    let tile_count = u64::from(w.div_ceil(TILE)) * u64::from(h.div_ceil(TILE));
    if tile_count.checked_mul(nb) != Some(total) {
        return Err(format!(
            "render part: {w}x{h} pixels at {spp} spp are {tile_count} tiles x {nb} batches, \
             but its parts hold {total} units"
        ));
    }
    let ts = tiles(w, h);
    let mut sorted: Vec<&super::part::Part> = parts.to_vec();
    sorted.sort_by_key(|p| p.header.shard.index);
    let mut film = Film::new(w, h);
    let (mut rays, mut seconds) = (0u64, 0.0f64);
    for (u, unit) in super::part::units_in_order(&sorted).into_iter().enumerate() {
        let (t, b) = (u as u64 / nb, u as u64 % nb);
        let tile = ts[t as usize];
        let (pixels, r, s) =
            render_unit(unit, None, (t, tile), b, spp).map_err(|e| e.to_string())?;
        film.merge_tile(tile, &pixels);
        rays = rays.saturating_add(r);
        seconds += s;
    }
    Ok((film, rays, seconds))
}
