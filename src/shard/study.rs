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
use super::part::{Header, Part, VERSION, debug_hash, moments_from_json, moments_to_json};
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
use crate::tracer::tiling::{batch_count, tiles};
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
            Job::Render { scene, .. } => {
                tiles(scene.camera.width, scene.camera.height).len() as u64
                    * batch_count(cell.samples)
            }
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
            first.push(first.last().copied().unwrap_or(0) + j.units(c));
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
    std::fs::create_dir_all(&renders)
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

fn bad_unit(u: &Value) -> ParamError {
    ParamError::new(
        "part unit",
        "a well-formed unit",
        u.get("unit").and_then(Value::as_u64).unwrap_or(u64::MAX),
    )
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
                    for u in &mine[e * *chunks as usize..(e + 1) * *chunks as usize] {
                        let m = u.get("moments").and_then(moments_from_json);
                        let hits = u
                            .get("branch_hits")
                            .and_then(|h| Some([h.get(0)?.as_u64()?, h.get(1)?.as_u64()?]));
                        let bm = u.get("batch_means").and_then(moments_from_json);
                        let (Some(moments), Some(branch_hits), Some(batch_means)) = (m, hits, bm)
                        else {
                            return Err(bad_unit(u));
                        };
                        total.merge(&Tally {
                            moments,
                            branch_hits,
                            batch_means,
                        });
                        seconds += u.get("seconds").and_then(Value::as_f64).unwrap_or(0.0);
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
                for u in mine {
                    let tile = u
                        .get("tile")
                        .and_then(Value::as_u64)
                        .and_then(|t| ts.get(t as usize))
                        .ok_or_else(|| bad_unit(u))?;
                    let pixels: Vec<_> = u
                        .get("pixels")
                        .and_then(Value::as_array)
                        .and_then(|a| a.iter().map(moments_from_json).collect::<Option<_>>())
                        .ok_or_else(|| bad_unit(u))?;
                    if pixels.len() != ((tile.2 - tile.0) * (tile.3 - tile.1)) as usize {
                        return Err(bad_unit(u));
                    }
                    film.merge_tile(*tile, &pixels);
                    rays += u.get("rays").and_then(Value::as_u64).unwrap_or(0);
                    seconds += u.get("seconds").and_then(Value::as_f64).unwrap_or(0.0);
                }
                render_rows(cell, job, &film, rays, seconds, dir)
            }
        }
    }
}
