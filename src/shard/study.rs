//! Sharded experiment specs: a spec's cells cut into units, evaluated in-process, written
//! as parts, and merged into the `results.csv` and figures `mclab run` writes.
//!
//! The units of a spec, numbered in cell order: an estimate cell has one unit per chunk
//! ([`CHUNK`] samples) of each of its estimators (every applicable one for `all`, in
//! catalogue order), estimator-major; a render cell one per (tile, sample batch), tile-major
//! ([`super::image`]). A unit's result is a function of the spec, the size and the unit
//! number alone. The unsharded run ([`evaluator`]) computes each cell in one go — the
//! estimate loop folds its chunks in chunk order, the render folds each pixel's batches in
//! batch order — and a merge ([`merge_evaluator`]) folds the parts' units in the same order,
//! so both give the same moments, bit for bit; they share the code that turns moments into
//! rows ([`estimate_rows`], [`render_rows`]).
//!
//! Timings are not part of that: `seconds` of a merged estimate is the sum of its chunks'
//! seconds (each measured where it ran), and the timing columns (`seconds`,
//! `ns_per_sample`, `efficiency`, `efficiency_ci_lo/hi`, `time_to_1pct`,
//! `samples_per_second`, `rays_per_second`) differ from run to run. Row order is not a
//! timing: an `estimators = "all"` cell's rows are in catalogue order.

use super::Shard;
use super::part::{
    Header, Part, VERSION, debug_hash, expect_field, moments_to_json, unit_error, unit_moments,
    unit_seconds,
};
use crate::ParamError;
use crate::catalog;
use crate::catalog::{cases, estimators};
use crate::estimator::run::{CHUNK, RunResult, chunk_count, chunk_tally, run};
use crate::estimator::{EstimateReport, Estimator, Tally, verdict};
use crate::experiment::evaluate::{finish_render_row, render_stem, resolve_scene};
use crate::experiment::results::Row;
use crate::experiment::runner::{Cell, Size, cells};
use crate::experiment::spec::{CellKind, Spec};
use crate::params::Params;
use crate::tracer::film::Film;
use crate::tracer::image_io::FloatFormat;
use crate::tracer::integrator::{Integrator, IntegratorKind, Mutant};
use crate::tracer::render::{render, summary_json, tile_batch, write_outputs};
use crate::tracer::scene::Scene;
use crate::tracer::tiling::{TILE, batch_count, tiles};
use rayon::prelude::*;
use serde_json::{Value, json};
use std::path::Path;
use std::time::Instant;

/// What a cell evaluates, built once.
pub enum Job {
    /// An estimate cell: its estimators (names and built), the exact value, the params.
    Estimate {
        /// Estimator names, in unit order.
        names: Vec<String>,
        /// The built estimators.
        built: Vec<Box<dyn Estimator>>,
        /// The case's exact value.
        exact: f64,
        /// The case parameters as `key=value` (a [`Params`] is not `Sync`: rebuilt where
        /// needed).
        pairs: Vec<String>,
        /// Chunks per estimator.
        chunks: u64,
    },
    /// A render cell.
    Render {
        /// The scene path as resolved.
        scene_name: String,
        /// The loaded scene.
        scene: Box<Scene>,
        /// The integrator.
        integrator: Integrator,
    },
}

impl Job {
    /// Units of this job.
    fn units(&self, cell: &Cell) -> u64 {
        match self {
            Job::Estimate { names, chunks, .. } => names.len() as u64 * chunks,
            Job::Render { scene, .. } => (tiles(scene.camera.width, scene.camera.height).len()
                as u64)
                .saturating_mul(batch_count(cell.samples)),
        }
    }
}

/// A spec prepared for sharding: its cells, their jobs, where each cell's units start.
pub struct Plan {
    /// The spec.
    pub spec: Spec,
    /// Its text (carried in every part, so a merge needs nothing else for estimate cells).
    pub text: String,
    /// The size run at.
    pub size: Size,
    /// The cells, in cell order.
    pub cells: Vec<Cell>,
    /// One job per cell.
    pub jobs: Vec<Job>,
    /// `first[c]..first[c + 1]` are cell `c`'s units.
    pub first: Vec<u64>,
    /// The hash of the run's description.
    pub identity: String,
}

fn pairs_of(cell: &Cell) -> Vec<String> {
    cell.params
        .iter()
        .map(|(k, v)| format!("{k}={v}"))
        .collect()
}

fn build_job(cell: &Cell) -> Result<Job, ParamError> {
    match cell.kind {
        CellKind::Estimate => {
            verdict::check_samples(cell.samples)?;
            let pairs = pairs_of(cell);
            let params = Params::parse(&pairs)?;
            let (exact, names, built) = if cell.estimator == "all" {
                // As `estimate_all`: every applicable estimator, every key accounted for.
                let c = cases::build(&cell.case, &params)?;
                let names = estimators::applicable_names(&c);
                let mut allowed = cases::param_names(&cell.case);
                for n in &names {
                    allowed.extend(estimators::param_names(n));
                }
                params.reject_unknown(&allowed)?;
                let built = names
                    .iter()
                    .map(|n| estimators::build(&c, n, &params))
                    .collect::<Result<Vec<_>, _>>()?;
                (
                    c.exact(),
                    names.iter().map(|n| n.to_string()).collect(),
                    built,
                )
            } else {
                let (c, e) = catalog::build(&cell.case, &params, &cell.estimator)?;
                (c.exact(), vec![cell.estimator.clone()], vec![e])
            };
            Ok(Job::Estimate {
                names,
                built,
                exact,
                pairs,
                chunks: chunk_count(cell.samples),
            })
        }
        CellKind::Render => {
            let kind = IntegratorKind::from_name(&cell.estimator).ok_or_else(|| {
                ParamError::new(
                    "--integrator",
                    "one of hemisphere, bsdf, light, nee, mis",
                    &cell.estimator,
                )
            })?;
            if cell.samples == 0 {
                return Err(ParamError::new("--spp", "an integer >= 1", 0));
            }
            let path = resolve_scene(&cell.case);
            let sets = pairs_of(cell);
            let scene = Scene::load(&path, &sets)
                .map_err(|e| ParamError::new("scene", "a loadable scene", e))?;
            // As `render --region`: a region must lie inside the image it is measured on.
            let (w, h) = (scene.camera.width, scene.camera.height);
            crate::tracer::image_io::check_image_size(w, h)?;
            for r in &cell.regions {
                let [x0, y0, x1, y1] = r.rect;
                if !(x0 < x1 && x1 <= w && y0 < y1 && y1 <= h) {
                    return Err(ParamError::new(
                        format!("regions.{}", r.name),
                        format!(
                            "[x0, y0, x1, y1] with 0 <= x0 < x1 <= {w} and 0 <= y0 < y1 <= {h} (inside the {w}x{h} image)"
                        ),
                        format!("{:?}", r.rect),
                    ));
                }
            }
            let integrator = Integrator {
                kind,
                settings: scene.settings,
                mutant: Mutant::None,
            };
            Ok(Job::Render {
                scene_name: path.display().to_string(),
                scene: Box::new(scene),
                integrator,
            })
        }
    }
}

impl Plan {
    /// Prepares `spec` (parsed from `text`) at `size`: builds every cell's job (the first
    /// cell that cannot be built is the error, as `cell 3 (…): radius: must be …`).
    pub fn new(text: &str, size: Size) -> Result<Plan, String> {
        let spec = Spec::from_toml_str(text).map_err(|e| e.to_string())?;
        let cells = cells(&spec, size);
        let jobs: Vec<Job> = cells
            .par_iter()
            .map(|c| build_job(c).map_err(|e| format!("{c}: {e}")))
            .collect::<Result<_, _>>()?;
        let mut first = vec![0u64];
        for (c, j) in cells.iter().zip(&jobs) {
            first.push(
                first
                    .last()
                    .copied()
                    .unwrap_or(0)
                    .saturating_add(j.units(c)),
            );
        }
        let mut scenes = Vec::new();
        for j in &jobs {
            if let Job::Render {
                scene, integrator, ..
            } = j
            {
                scenes.push(debug_hash(&(scene, integrator)));
            }
        }
        let identity = debug_hash(&(VERSION, "run", &spec, size.name(), CHUNK, &scenes));
        Ok(Plan {
            spec,
            text: text.to_string(),
            size,
            cells,
            jobs,
            first,
            identity,
        })
    }

    /// The bytes of shard `shard`'s part, bounded above (`None` beyond `u64`): per cell,
    /// the shard's units in it times a unit's size (an estimate unit: two moments arrays
    /// and its keys; a render unit: a tile's pixels' moments).
    pub fn part_bytes(&self, shard: Shard) -> Option<u64> {
        if self.first.last() == Some(&u64::MAX) {
            return None;
        }
        let mut bytes = 0u64;
        for (c, job) in self.jobs.iter().enumerate() {
            let mine = shard.unit_count(self.first[c + 1]) - shard.unit_count(self.first[c]);
            let per_unit = match job {
                Job::Estimate { .. } => 4 * super::MOMENTS_BYTES,
                Job::Render { scene, .. } => {
                    let (w, h) = (scene.camera.width, scene.camera.height);
                    u64::from(w.min(TILE)) * u64::from(h.min(TILE)) * super::MOMENTS_BYTES
                }
            };
            bytes = bytes.checked_add(mine.checked_mul(per_unit)?)?;
        }
        Some(bytes)
    }

    /// All units of the spec.
    pub fn units_total(&self) -> u64 {
        self.first.last().copied().unwrap_or(0)
    }

    /// The header of shard `shard`'s part.
    pub fn header(&self, shard: Shard) -> Header {
        Header {
            kind: "run".to_string(),
            identity: self.identity.clone(),
            name: self.spec.name.clone(),
            seed: self.spec.seed,
            shard,
            units_total: self.units_total(),
            run: json!({ "spec": self.text, "size": self.size.name() }),
        }
    }

    /// Computes shard `shard`'s units, in unit order: cells in parallel when the spec says
    /// `parallel` (else one after another, as `mclab run` times them), each estimate chunk
    /// parallel over its batches, each render cell's units in parallel.
    pub fn units(&self, shard: Shard) -> Vec<Value> {
        let one = |c: usize| -> Vec<Value> {
            let (lo, hi) = (self.first[c], self.first[c + 1]);
            let cell = &self.cells[c];
            let mine: Vec<u64> = (lo..hi).filter(|&u| shard.holds(u)).collect();
            match &self.jobs[c] {
                Job::Estimate {
                    names,
                    built,
                    chunks,
                    ..
                } => mine
                    .iter()
                    .map(|&u| {
                        let j = u - lo;
                        let (e, chunk) = ((j / chunks) as usize, j % chunks);
                        let start = Instant::now();
                        let t = chunk_tally(&built[e], cell.points, cell.samples, cell.seed, chunk);
                        json!({
                            "unit": u,
                            "cell": cell.index,
                            "estimator": names[e],
                            "chunk": chunk,
                            "seconds": start.elapsed().as_secs_f64(),
                            "moments": moments_to_json(&t.moments),
                            "branch_hits": t.branch_hits,
                            "batch_means": moments_to_json(&t.batch_means),
                        })
                    })
                    .collect(),
                Job::Render {
                    scene, integrator, ..
                } => {
                    let ts = tiles(scene.camera.width, scene.camera.height);
                    let nb = batch_count(cell.samples);
                    mine.par_iter()
                        .map(|&u| {
                            let j = u - lo;
                            let (t, b) = (j / nb, j % nb);
                            let start = Instant::now();
                            let (pixels, rays) = tile_batch(
                                scene,
                                integrator,
                                cell.samples,
                                cell.seed,
                                ts[t as usize],
                                b,
                            );
                            json!({
                                "unit": u,
                                "cell": cell.index,
                                "tile": t,
                                "batch": b,
                                "rays": rays,
                                "seconds": start.elapsed().as_secs_f64(),
                                "pixels": pixels.iter().map(moments_to_json).collect::<Vec<_>>(),
                            })
                        })
                        .collect()
                }
            }
        };
        let idx: Vec<usize> = (0..self.cells.len())
            .filter(|&c| (self.first[c]..self.first[c + 1]).any(|u| shard.holds(u)))
            .collect();
        let per_cell: Vec<Vec<Value>> = if self.spec.parallel {
            idx.par_iter().map(|&c| one(c)).collect()
        } else {
            idx.iter().map(|&c| one(c)).collect()
        };
        per_cell.into_iter().flatten().collect()
    }
}

/// An estimate cell's rows from its estimators' run results (in the job's order): the
/// `estimate --json` objects as rows, as the command-line evaluator reads them. An `all`
/// cell's rows are in catalogue order (`mclab estimate --estimator all` sorts by
/// efficiency, a timing; a results table must not depend on one).
pub fn estimate_rows(cell: &Cell, job: &Job, results: &[RunResult]) -> Vec<Row> {
    let Job::Estimate {
        names,
        exact,
        pairs,
        ..
    } = job
    else {
        return Vec::new();
    };
    let params = Params::parse(pairs).unwrap_or_default();
    let reports: Vec<EstimateReport> = names
        .iter()
        .zip(results)
        .map(|(name, r)| {
            verdict::report_from_run(&cell.case, &params, name, cell.points, cell.seed, *exact, r)
        })
        .collect();
    reports
        .iter()
        .map(|r| Row::from_json(&serde_json::to_value(r).unwrap_or(Value::Null), false))
        .collect()
}

/// A render cell's row from its film: the images written under `dir/renders/` as `mclab
/// render` writes them, then the row as the command-line evaluator builds it.
pub fn render_rows(
    cell: &Cell,
    job: &Job,
    film: &Film,
    rays: u64,
    seconds: f64,
    dir: &Path,
) -> Result<Vec<Row>, ParamError> {
    let Job::Render {
        scene_name,
        integrator,
        ..
    } = job
    else {
        return Ok(Vec::new());
    };
    let renders = dir.join("renders");
    crate::output::interrupt::create_dir_all(&renders)
        .map_err(|e| ParamError::new("--out", "a writable folder", e))?;
    let stem = render_stem(cell);
    write_outputs(&renders.join(format!("{stem}.pfm")), FloatFormat::Pfm, film)
        .map_err(|e| ParamError::new("--out", "writable", e))?;
    let json = summary_json(
        scene_name,
        integrator.kind.name(),
        film,
        cell.samples,
        cell.seed,
        seconds,
        rays,
        None,
    );
    finish_render_row(cell, &json, dir, &stem)
}

/// The unsharded evaluator of a plan (what `mclab run SPEC` uses): each cell in one go,
/// in-process — the estimate loop [`run`], the tracer's [`render`].
pub fn evaluator(plan: &Plan) -> impl Fn(&Cell, &Path) -> Result<Vec<Row>, ParamError> + Sync + '_ {
    move |cell: &Cell, dir: &Path| {
        let c = cell.index as usize;
        let job = &plan.jobs[c];
        match job {
            Job::Estimate { built, .. } => {
                let results: Vec<RunResult> = built
                    .iter()
                    .map(|e| run(e, cell.points, cell.samples, cell.seed))
                    .collect();
                Ok(estimate_rows(cell, job, &results))
            }
            Job::Render {
                scene, integrator, ..
            } => {
                let start = Instant::now();
                let r = render(scene, integrator, cell.samples, cell.seed, &|| {});
                let seconds = start.elapsed().as_secs_f64();
                render_rows(cell, job, &r.film, r.rays, seconds, dir)
            }
        }
    }
}

/// Rebuilds the plan of a checked, complete set of run parts and checks it is theirs (the
/// spec's scene files on this host must be the ones the parts were rendered from).
pub fn plan_of(parts: &[Part]) -> Result<Plan, String> {
    let h = &parts[0].header;
    let p0 = parts[0].path.display();
    let text = h
        .run
        .get("spec")
        .and_then(Value::as_str)
        .ok_or_else(|| format!("{p0}: no spec text in its run header"))?;
    let size = match h.run.get("size").and_then(Value::as_str) {
        Some("quick") => Size::Quick,
        Some("default") => Size::Default,
        Some("full") => Size::Full,
        _ => return Err(format!("{p0}: no size in its run header")),
    };
    let plan = Plan::new(text, size).map_err(|e| format!("{p0}: its spec: {e}"))?;
    if plan.identity != h.identity || plan.units_total() != h.units_total {
        return Err(format!(
            "{p0}: its spec rebuilds as run {} here, not {} (scene files differ on this host?)",
            plan.identity, h.identity
        ));
    }
    Ok(plan)
}

/// The counts of chunk `c` of an estimate of `samples` samples: its values, and its full
/// batches (the values of its `batch_means`).
fn chunk_counts(samples: u64, c: u64) -> (u64, u64) {
    use crate::estimator::run::{ESTIMATOR_BATCH as BATCH, GROUP};
    let values = (samples - c * CHUNK).min(CHUNK);
    let first = c * GROUP;
    let last = (first + GROUP).min(samples.div_ceil(BATCH));
    let full = last.min(samples / BATCH).saturating_sub(first);
    (values, full)
}

/// Checks every field of an estimate unit against what the plan fixes (cell, estimator,
/// chunk, the counts of its moments, its hits and seconds) and returns its tally and
/// seconds.
fn estimate_unit(
    u: &Value,
    cell: &Cell,
    name: &str,
    chunk: u64,
) -> Result<(Tally, f64), ParamError> {
    expect_field(u, "cell", &json!(cell.index))?;
    expect_field(u, "estimator", &json!(name))?;
    expect_field(u, "chunk", &json!(chunk))?;
    let (values, full) = chunk_counts(cell.samples, chunk);
    let moments = unit_moments(u, "moments", values)?;
    let batch_means = unit_moments(u, "batch_means", full)?;
    let hits = u
        .get("branch_hits")
        .and_then(|h| Some([h.get(0)?.as_u64()?, h.get(1)?.as_u64()?]))
        .filter(|h| {
            h.iter().all(|&k| k <= values) && u["branch_hits"].as_array().map(Vec::len) == Some(2)
        })
        .ok_or_else(|| {
            unit_error(
                u,
                "branch_hits",
                &format!("two counts <= {values}"),
                u.get("branch_hits"),
            )
        })?;
    let seconds = unit_seconds(u)?;
    Ok((
        Tally {
            moments,
            branch_hits: hits,
            batch_means,
        },
        seconds,
    ))
}

/// The merging evaluator: each cell's rows from its units in `units` (all units of the run,
/// in unit order), folded in unit order.
pub fn merge_evaluator<'a>(
    plan: &'a Plan,
    units: &'a [&'a Value],
) -> impl Fn(&Cell, &Path) -> Result<Vec<Row>, ParamError> + Sync + 'a {
    move |cell: &Cell, dir: &Path| {
        let c = cell.index as usize;
        let job = &plan.jobs[c];
        let mine = &units[plan.first[c] as usize..plan.first[c + 1] as usize];
        match job {
            Job::Estimate {
                names,
                built,
                chunks,
                ..
            } => {
                let mut results = Vec::with_capacity(names.len());
                for (e, est) in built.iter().enumerate() {
                    let mut total = Tally::default();
                    let mut seconds = 0.0;
                    let units = &mine[e * *chunks as usize..(e + 1) * *chunks as usize];
                    for (chunk, u) in units.iter().enumerate() {
                        let (tally, s) = estimate_unit(u, cell, &names[e], chunk as u64)?;
                        total.merge(&tally);
                        seconds += s;
                    }
                    results.push(RunResult {
                        moments: total.moments,
                        branches: est.branches(),
                        branch_hits: total.branch_hits,
                        batch_means: total.batch_means,
                        seconds,
                    });
                }
                Ok(estimate_rows(cell, job, &results))
            }
            Job::Render { scene, .. } => {
                let ts = tiles(scene.camera.width, scene.camera.height);
                let mut film = Film::new(scene.camera.width, scene.camera.height);
                let (mut rays, mut seconds) = (0u64, 0.0);
                let nb = batch_count(cell.samples);
                for (j, u) in mine.iter().enumerate() {
                    let (t, b) = (j as u64 / nb, j as u64 % nb);
                    let (pixels, r, s) = super::image::render_unit(
                        u,
                        Some(cell.index),
                        (t, ts[t as usize]),
                        b,
                        cell.samples,
                    )?;
                    film.merge_tile(ts[t as usize], &pixels);
                    rays += r;
                    seconds += s;
                }
                render_rows(cell, job, &film, rays, seconds, dir)
            }
        }
    }
}
