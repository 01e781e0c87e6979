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
//! use mclab::shard::{Shard, image, part::PartReader};
//! use mclab::tracer::integrator::{Integrator, IntegratorKind, Mutant};
//! use mclab::tracer::render::render;
//! use mclab::tracer::scene::Scene;
//! let sets = ["camera.width=8".to_string(), "camera.height=8".to_string()];
//! let scene = Scene::load("experiments/scenes/shadow.toml".as_ref(), &sets).unwrap();
//! let it = Integrator { kind: IntegratorKind::Nee, settings: scene.settings, mutant: Mutant::None };
//! let job = image::RenderJob { scene_name: "shadow".into(), scene: &scene, integrator: &it, spp: 20, seed: 3 };
//! let mut bytes = Vec::new();
//! job.write_part_to(Shard::WHOLE, &mut bytes).unwrap();
//! let mut part = PartReader::new("part", bytes.as_slice()).unwrap();
//! let run = part.header().run.clone();
//! let size = image::film_size(&run, part.header().units_total).unwrap();
//! let (film, rays, _) = image::assemble(size, &mut || part.next_unit()?.ok_or("short".into())).unwrap();
//! let whole = render(&scene, &it, 20, 3, &|| {});
//! assert_eq!((film, rays), (whole.film, whole.rays));
//! assert_eq!(part.next_unit(), Ok(None), "the end line checks out");
//! ```

use super::Shard;
use super::canonical::CANONICAL_VERSION;
use super::part::{
    Header, PartWriter, VERSION, checked_moments, expect_field, identity, moments_to_json,
    unit_count_field, unit_error, unit_field, unit_seconds,
};
use crate::tracer::film::Film;
use crate::tracer::integrator::Integrator;
use crate::tracer::render::tile_batch;
use crate::tracer::scene::Scene;
use crate::tracer::tiling::{SPP_BATCH, TILE, batch_count, tiles};
use rayon::prelude::*;
use serde_json::{Value, json};
use std::io::{self, Write};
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

    /// The hash of what the render is ([`super::part::identity`] of a [`RenderIdentity`]):
    /// the scene as its file describes it (overrides applied, defaults filled in) with its
    /// environment map's pixels, the integrator, spp, seed, the cutting of the work (tile
    /// size, batch size) and the part format version. (Its types derive `Serialize` with
    /// no map keys that are maps, so the canonical form exists; were it to fail, the
    /// identity would be the error's text, which matches no part.)
    pub fn identity(&self) -> String {
        identity(&RenderIdentity::of(self)).unwrap_or_else(|e| format!("none ({e})"))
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

    /// Unit `u`: tile `u / B`, batch `u mod B` (`B` batches per pixel), with its pixels'
    /// moments, rays and seconds.
    pub fn unit(&self, u: u64) -> Value {
        let (w, h) = (self.scene.camera.width, self.scene.camera.height);
        let nb = batch_count(self.spp);
        let (t, b) = (u / nb, u % nb);
        let start = Instant::now();
        let tile = tiles(w, h)[t as usize];
        let (pixels, rays) = tile_batch(self.scene, self.integrator, self.spp, self.seed, tile, b);
        json!({
            "unit": u,
            "tile": t,
            "batch": b,
            "rays": rays,
            "seconds": start.elapsed().as_secs_f64(),
            "pixels": pixels.iter().map(moments_to_json).collect::<Vec<_>>(),
        })
    }

    /// Computes shard `shard`'s units and writes them in unit order into `part`: a window of
    /// units at a time in parallel ([`window`]), so memory stays that of a window.
    pub fn write_units<W: Write>(&self, shard: Shard, part: &mut PartWriter<W>) -> io::Result<()> {
        let mut us = shard.units(self.units_total());
        loop {
            let win: Vec<u64> = us.by_ref().take(window()).collect();
            if win.is_empty() {
                return Ok(());
            }
            let units: Vec<Value> = win.par_iter().map(|&u| self.unit(u)).collect();
            for unit in &units {
                part.unit(unit)?;
            }
        }
    }

    /// Writes shard `shard`'s whole part (header, units, end line) to `w`.
    pub fn write_part_to<W: Write>(&self, shard: Shard, w: W) -> io::Result<W> {
        let mut part = PartWriter::new(w, &self.header(shard))?;
        self.write_units(shard, &mut part)?;
        part.finish()
    }
}

/// How many units a shard computes at once before writing them: enough to keep every
/// core busy, few enough that their moments stay small in memory.
pub fn window() -> usize {
    (8 * rayon::current_num_threads()).clamp(16, 512)
}

/// What a render's identity is computed from (see [`RenderJob::identity`]).
#[derive(Debug, serde::Serialize)]
pub struct RenderIdentity<'a> {
    /// The canonical form's version.
    pub canonical: u64,
    /// The part format version.
    pub part_format: u64,
    /// `render`.
    pub kind: &'static str,
    /// The scene as its file describes it.
    pub scene: &'a crate::tracer::scene::SceneDescription,
    /// The environment map's pixels, if the scene has a map.
    pub environment_map: Option<&'a crate::tracer::light::EnvironmentMap>,
    /// The integrator (kind, settings, mutant).
    pub integrator: &'a Integrator,
    /// Samples per pixel.
    pub spp: u64,
    /// The seed.
    pub seed: u64,
    /// Samples per pixel per batch.
    pub spp_batch: u64,
    /// Tile side, pixels.
    pub tile: u32,
}

impl<'a> RenderIdentity<'a> {
    /// The identity description of the render `job`.
    pub fn of(job: &RenderJob<'a>) -> RenderIdentity<'a> {
        Self::parts(job.scene, job.integrator, job.spp, job.seed)
    }

    /// The identity description of a render of `scene` with `integrator` at `spp`, `seed`.
    pub fn parts(
        scene: &'a Scene,
        integrator: &'a Integrator,
        spp: u64,
        seed: u64,
    ) -> RenderIdentity<'a> {
        let environment_map = match scene.environment() {
            Some(crate::tracer::light::Environment::Map { map, .. }) => Some(map),
            _ => None,
        };
        RenderIdentity {
            canonical: CANONICAL_VERSION,
            part_format: VERSION,
            kind: "render",
            scene: scene.description(),
            environment_map,
            integrator,
            spp,
            seed,
            spp_batch: SPP_BATCH,
            tile: TILE,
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

/// The size of the film of a render whose parts have the run header `run` and
/// `units_total` units: width, height and spp, checked against each other and against the
/// unit count before anything is allocated from them.
pub fn film_size(run: &Value, units_total: u64) -> Result<(u32, u32, u64), String> {
    let got = |k: &str| run.get(k).map_or("nothing".to_string(), Value::to_string);
    let dim = |k: &str| {
        run.get(k)
            .and_then(Value::as_u64)
            .and_then(|x| u32::try_from(x).ok())
            .ok_or_else(|| format!("run.{k}: must be an integer in [1, 2^32), got {}", got(k)))
    };
    let (w, h) = (dim("width")?, dim("height")?);
    let max = crate::tracer::camera::MAX_RESOLUTION;
    if !(1..=max).contains(&w) || !(1..=max).contains(&h) {
        return Err(format!(
            "run.width x run.height: must be in [1, {max}] each, got {w}x{h}"
        ));
    }
    crate::tracer::image_io::check_image_size(w, h).map_err(|e| format!("run: {e}"))?;
    if run.get("spp_batch").and_then(Value::as_u64) != Some(SPP_BATCH) {
        return Err(format!(
            "run.spp_batch: must be {SPP_BATCH} (this mclab's), got {}",
            got("spp_batch")
        ));
    }
    let spp = run
        .get("spp")
        .and_then(Value::as_u64)
        .filter(|&s| s >= 1)
        .ok_or_else(|| format!("run.spp: must be an integer >= 1, got {}", got("spp")))?;
    let nb = batch_count(spp);
    let tile_count = u64::from(w.div_ceil(TILE)) * u64::from(h.div_ceil(TILE));
    if tile_count.checked_mul(nb) != Some(units_total) {
        return Err(format!(
            "units_total: must be the units of {w}x{h} pixels at {spp} spp ({tile_count} tiles \
             x {nb} batches), got {units_total}"
        ));
    }
    Ok((w, h, spp))
}

/// Folds a render's units, read one at a time in unit order from `next` (a part set, or
/// one part), into the film of `size` ([`film_size`]): each pixel's batches in batch order,
/// as [`render`](crate::tracer::render::render) folds them. Returns the film, the rays
/// traced and the summed seconds of the units; every unit is checked before it is merged.
pub fn assemble(
    size: (u32, u32, u64),
    next: &mut dyn FnMut() -> Result<Value, String>,
) -> Result<(Film, u64, f64), String> {
    let (w, h, spp) = size;
    let nb = batch_count(spp);
    let ts = tiles(w, h);
    let mut film = Film::new(w, h);
    let (mut rays, mut seconds) = (0u64, 0.0f64);
    for (t, &tile) in ts.iter().enumerate() {
        for b in 0..nb {
            let unit = next()?;
            let (pixels, r, s) =
                render_unit(&unit, None, (t as u64, tile), b, spp).map_err(|e| e.to_string())?;
            film.merge_tile(tile, &pixels);
            rays = rays.saturating_add(r);
            seconds += s;
        }
    }
    Ok((film, rays, seconds))
}
