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
//! seconds (each measured where it ran, and each chunk a timing piece of the efficiency
//! interval), and the timing columns (`seconds`,
//! `ns_per_sample`, `efficiency`, `efficiency_ci_lo/hi`, `time_to_1pct`,
//! `samples_per_second`, `rays_per_second`) differ from run to run. Row order is not a
//! timing: an `estimators = "all"` cell's rows are in catalogue order.

use super::Shard;
use super::canonical::CANONICAL_VERSION;
use super::image::{RenderIdentity, window};
use super::part::{
    Header, PartWriter, VERSION, expect_field, identity, moments_to_json, unit_error, unit_moments,
    unit_seconds,
};
use super::set::PartSet;
use crate::ParamError;
use crate::catalog;
use crate::catalog::{cases, estimators};
use crate::estimator::run::{
    CHUNK, ESTIMATOR_BATCH, GROUP, RunResult, chunk_count, chunk_tally, run,
};
use crate::estimator::{EstimateReport, Estimator, Tally, verdict};
use crate::experiment::evaluate::{finish_render_row, render_stem, resolve_scene};
use crate::experiment::results::Row;
use crate::experiment::runner::{Cell, Size, cells};
use crate::experiment::spec::{CellKind, Spec};
use crate::params::Params;
use crate::stats::efficiency::{TIME_PIECES, TimePieces};
use crate::tracer::film::Film;
use crate::tracer::image_io::FloatFormat;
use crate::tracer::integrator::{Integrator, IntegratorKind, Mutant};
use crate::tracer::render::{render, summary_json, tile_batch, write_outputs};
use crate::tracer::scene::Scene;
use crate::tracer::tiling::{TILE, batch_count, tiles};
use rayon::prelude::*;
use serde_json::{Value, json};
use std::io::{self, Write};
use std::path::Path;
use std::sync::Mutex;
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
                .map_err(|e| ParamError::new("scene", "a loadable scene", e.to_string()))?;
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
        let renders: Vec<RenderIdentity> = cells
            .iter()
            .zip(&jobs)
            .filter_map(|(c, j)| match j {
                Job::Render {
                    scene, integrator, ..
                } => Some(RenderIdentity::parts(scene, integrator, c.samples, c.seed)),
                Job::Estimate { .. } => None,
            })
            .collect();
        let identity = identity(&RunIdentity {
            canonical: CANONICAL_VERSION,
            part_format: VERSION,
            kind: "run",
            spec: &spec,
            size: size.name(),
            estimator_batch: ESTIMATOR_BATCH,
            group: GROUP,
            renders,
        })?;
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

    /// The cell that unit `u` belongs to.
    fn cell_of(&self, u: u64) -> usize {
        self.first.partition_point(|&f| f <= u).saturating_sub(1)
    }

    /// Unit `u` of the spec: an estimate chunk (its moments, batch means and branch hits)
    /// or a render (tile, batch) with its pixels' moments.
    pub fn unit(&self, u: u64) -> Value {
        let c = self.cell_of(u);
        let cell = &self.cells[c];
        let j = u - self.first[c];
        let start = Instant::now();
        match &self.jobs[c] {
            Job::Estimate {
                names,
                built,
                chunks,
                ..
            } => {
                let (e, chunk) = ((j / chunks) as usize, j % chunks);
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
            }
            Job::Render {
                scene, integrator, ..
            } => {
                let nb = batch_count(cell.samples);
                let (t, b) = (j / nb, j % nb);
                let tile = tiles(scene.camera.width, scene.camera.height)[t as usize];
                let (pixels, rays) =
                    tile_batch(scene, integrator, cell.samples, cell.seed, tile, b);
                json!({
                    "unit": u,
                    "cell": cell.index,
                    "tile": t,
                    "batch": b,
                    "rays": rays,
                    "seconds": start.elapsed().as_secs_f64(),
                    "pixels": pixels.iter().map(moments_to_json).collect::<Vec<_>>(),
                })
            }
        }
    }

    /// Computes shard `shard`'s units and writes them in unit order into `part`, a window
    /// of units at a time ([`window`]): the units of a window in parallel when the spec
    /// says `parallel`, else estimate cells one unit after another (as `mclab run` times
    /// them: each chunk is itself parallel over its batches) and a render cell's units in
    /// parallel. Memory is that of a window, whatever the shard's size.
    pub fn write_units<W: Write>(&self, shard: Shard, part: &mut PartWriter<W>) -> io::Result<()> {
        let mut us = shard.units(self.units_total()).peekable();
        while let Some(&u0) = us.peek() {
            let c = self.cell_of(u0);
            let parallel = self.spec.parallel || matches!(self.jobs[c], Job::Render { .. });
            let end = if self.spec.parallel {
                u64::MAX
            } else {
                self.first[c + 1]
            };
            let mut win = Vec::new();
            while win.len() < window() {
                match us.next_if(|&u| u < end) {
                    Some(u) => win.push(u),
                    None => break,
                }
            }
            let units: Vec<Value> = if parallel {
                win.par_iter().map(|&u| self.unit(u)).collect()
            } else {
                win.iter().map(|&u| self.unit(u)).collect()
            };
            for unit in &units {
                part.unit(unit)?;
            }
        }
        Ok(())
    }
}

/// What a spec run's identity is computed from ([`super::part::identity`]): the parsed
/// spec (every field, defaults filled in), the size, the cutting of estimate cells into
/// units (batch size, batches per chunk), the scene of every render cell as its file
/// describes it (overrides applied) with its integrator, spp and seed, and the versions of
/// the canonical form and of the part format.
#[derive(Debug, serde::Serialize)]
pub struct RunIdentity<'a> {
    /// The canonical form's version.
    pub canonical: u64,
    /// The part format version.
    pub part_format: u64,
    /// `run`.
    pub kind: &'static str,
    /// The parsed spec.
    pub spec: &'a Spec,
    /// `quick`, `default` or `full`.
    pub size: &'static str,
    /// Samples per estimator batch.
    pub estimator_batch: u64,
    /// Batches per chunk (a chunk is one unit).
    pub group: u64,
    /// Every render cell's render, in cell order.
    pub renders: Vec<RenderIdentity<'a>>,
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
        .map_err(|e| ParamError::new("--out", "a writable folder", e.to_string()))?;
    let stem = render_stem(cell);
    write_outputs(
        &renders.join(format!("{stem}.pfm")),
        FloatFormat::Pfm,
        film,
        &[],
    )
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

/// The spec text and size of a run part's header `run` (from the part at `p`).
fn spec_of(run: &Value, p: &str) -> Result<(String, Size), String> {
    let text = run
        .get("spec")
        .and_then(Value::as_str)
        .ok_or_else(|| format!("{p}: no spec text in its run header"))?;
    let size = match run.get("size").and_then(Value::as_str) {
        Some("quick") => Size::Quick,
        Some("default") => Size::Default,
        Some("full") => Size::Full,
        _ => return Err(format!("{p}: no size in its run header")),
    };
    Ok((text.to_string(), size))
}

/// Rebuilds the plan of a checked, complete set of run parts and checks it is theirs: the
/// first part's spec rebuilds to the set's identity (the spec's scene files on this host
/// must be the ones the parts were rendered from), and so does every other spec text among
/// the parts (`others`, from [`super::set::open_set`]: the same spec, formatted otherwise).
pub fn plan_of(set: &PartSet, others: &[(std::path::PathBuf, Value)]) -> Result<Plan, String> {
    let h = set.header();
    let p0 = set.first_path().display().to_string();
    let (text, size) = spec_of(&h.run, &p0)?;
    let plan = Plan::new(&text, size).map_err(|e| format!("{p0}: its spec: {e}"))?;
    if plan.identity == h.identity && plan.units_total() != h.units_total {
        return Err(format!(
            "{p0}: units_total: must be {}, the units of its spec, got {}",
            plan.units_total(),
            h.units_total
        ));
    }
    if plan.identity != h.identity {
        return Err(format!(
            "{p0}: its run header (spec text, size) rebuilds as run {} here, not its identity \
             {}: a part edited by hand, or the spec's scene files differ on this host",
            plan.identity, h.identity
        ));
    }
    for (path, run) in others {
        let p = path.display().to_string();
        let (text, size) = spec_of(run, &p)?;
        let other = Plan::new(&text, size).map_err(|e| format!("{p}: its spec: {e}"))?;
        if other.identity != h.identity {
            return Err(format!(
                "{p}: its run header (spec text, size) rebuilds as run {}, not its identity {}: \
                 parts of different runs, or a part edited by hand",
                other.identity, h.identity
            ));
        }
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

/// A run merge's parts being read: the set, and the first error reading it (a part cut
/// short or changed), which the merge reports as it is rather than as a cell's failure.
#[derive(Debug)]
pub struct MergeStream {
    /// The parts, read in unit order.
    pub set: PartSet,
    /// The first error the set gave.
    pub error: Option<String>,
    /// Whether a cell has failed: the cells after it read nothing (the first failure in
    /// cell order is the one reported).
    pub failed: bool,
}

impl MergeStream {
    /// A stream over `set`, at its first unit.
    pub fn new(set: PartSet) -> MergeStream {
        MergeStream {
            set,
            error: None,
            failed: false,
        }
    }
}

impl MergeStream {
    fn next(&mut self) -> Result<Value, ParamError> {
        self.set.next_unit().map_err(|e| self.fail(e))
    }

    fn fail(&mut self, e: String) -> ParamError {
        let err = ParamError::new("PARTS", "complete, intact parts", &e);
        self.error.get_or_insert(e);
        err
    }
}

/// The merging evaluator: each cell's rows from its units, read from the parts in unit
/// order and folded in unit order. Cells must be evaluated one after another in cell order
/// (the parts are read once, front to back): a merge runs the spec with `parallel = false`.
/// After the last unit, every part's end line is checked (unit count, hash) before the
/// last cell's rows are returned, so nothing is written from a part that is not intact.
pub fn merge_evaluator<'a>(
    plan: &'a Plan,
    stream: &'a Mutex<MergeStream>,
) -> impl Fn(&Cell, &Path) -> Result<Vec<Row>, ParamError> + Sync + 'a {
    move |cell: &Cell, dir: &Path| {
        let mut guard = stream.lock().unwrap_or_else(|e| e.into_inner());
        let st = &mut *guard;
        if st.failed {
            return Err(ParamError::new(
                "PARTS",
                "merged cell by cell",
                "an earlier cell that failed",
            ));
        }
        let rows = merge_cell(plan, cell, st, dir);
        st.failed = rows.is_err();
        rows
    }
}

/// Cell `cell`'s rows from its units, the next ones in `st` (see [`merge_evaluator`]).
fn merge_cell(
    plan: &Plan,
    cell: &Cell,
    st: &mut MergeStream,
    dir: &Path,
) -> Result<Vec<Row>, ParamError> {
    let c = cell.index as usize;
    let job = &plan.jobs[c];
    if st.set.position() != plan.first[c] {
        let e = format!(
            "PARTS: cell {c}'s units start at unit {}, but the merge is at unit {}",
            plan.first[c],
            st.set.position()
        );
        return Err(st.fail(e));
    }
    let rows = match job {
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
                // Each chunk is a timing piece; more chunks than pieces share them evenly.
                let mut pieces = TimePieces::default();
                for chunk in 0..*chunks {
                    let u = st.next()?;
                    let (tally, s) = estimate_unit(&u, cell, &names[e], chunk)?;
                    total.merge(&tally);
                    seconds += s;
                    let piece = (chunk * TIME_PIECES as u64 / (*chunks).max(1)) as usize;
                    pieces.add(piece, s, tally.moments.count());
                }
                results.push(RunResult {
                    moments: total.moments,
                    branches: est.branches(),
                    branch_hits: total.branch_hits,
                    branch_bounds: est.branch_bounds(),
                    batch_means: total.batch_means,
                    dims: est.dims(),
                    seconds,
                    pieces,
                });
            }
            estimate_rows(cell, job, &results)
        }
        Job::Render { scene, .. } => {
            let ts = tiles(scene.camera.width, scene.camera.height);
            let mut film = Film::new(scene.camera.width, scene.camera.height);
            let (mut rays, mut seconds) = (0u64, 0.0);
            let nb = batch_count(cell.samples);
            for (t, &tile) in ts.iter().enumerate() {
                for b in 0..nb {
                    let u = st.next()?;
                    let (pixels, r, s) = super::image::render_unit(
                        &u,
                        Some(cell.index),
                        (t as u64, tile),
                        b,
                        cell.samples,
                    )?;
                    film.merge_tile(tile, &pixels);
                    rays = rays.saturating_add(r);
                    seconds += s;
                }
            }
            render_rows(cell, job, &film, rays, seconds, dir)?
        }
    };
    if st.set.position() == st.set.units_total()
        && let Err(e) = st.set.finish()
    {
        return Err(st.fail(e));
    }
    Ok(rows)
}
