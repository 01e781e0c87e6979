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
use super::part::{Header, VERSION, debug_hash, moments_from_json, moments_to_json};
use crate::tracer::film::Film;
use crate::tracer::integrator::Integrator;
use crate::tracer::render::tile_batch;
use crate::tracer::scene::Scene;
use crate::tracer::tiling::{SPP_BATCH, batch_count, tiles};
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
    /// How many units the render has: tiles × batches.
    pub fn units_total(&self) -> u64 {
        let (w, h) = (self.scene.camera.width, self.scene.camera.height);
        tiles(w, h).len() as u64 * batch_count(self.spp)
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
    if run.get("spp_batch").and_then(Value::as_u64) != Some(SPP_BATCH) {
        return Err(format!(
            "render part: made with another spp_batch than this mclab's {SPP_BATCH}"
        ));
    }
    let ts = tiles(w, h);
    let mut sorted: Vec<&super::part::Part> = parts.to_vec();
    sorted.sort_by_key(|p| p.header.shard.index);
    let mut film = Film::new(w, h);
    let (mut rays, mut seconds) = (0u64, 0.0f64);
    for unit in super::part::units_in_order(&sorted) {
        let uid = unit.get("unit").and_then(Value::as_u64).unwrap_or(u64::MAX);
        let bad = || format!("render part: unit {uid} is malformed");
        let t = unit.get("tile").and_then(Value::as_u64).ok_or_else(bad)? as usize;
        let tile = *ts.get(t).ok_or_else(bad)?;
        let pixels: Vec<_> = unit
            .get("pixels")
            .and_then(Value::as_array)
            .ok_or_else(bad)?
            .iter()
            .map(moments_from_json)
            .collect::<Option<_>>()
            .ok_or_else(bad)?;
        if pixels.len() != ((tile.2 - tile.0) * (tile.3 - tile.1)) as usize {
            return Err(bad());
        }
        film.merge_tile(tile, &pixels);
        rays += unit.get("rays").and_then(Value::as_u64).ok_or_else(bad)?;
        seconds += unit.get("seconds").and_then(Value::as_f64).unwrap_or(0.0);
    }
    Ok((film, rays, seconds))
}
