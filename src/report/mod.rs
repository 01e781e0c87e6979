//! The report: runs the shipped experiments and writes `index.html`, a page read top to
//! bottom, with each experiment's CSV and figures in its own folder beside it.
//!
//! - [`crate::plot`] draws the SVG figures;
//! - [`sections`]: one file per section (`sections/NAME.rs`), each computing its typed
//!   findings before any HTML; [`page`]: the HTML page; [`figures`]: the chi-square
//!   histogram figures;
//! - [`rows`]: the experiments' results read once into typed rows (the one place that
//!   names result columns); [`regions`]: the shadow scene's geometric regions added to
//!   render rows; [`variance_images`]: variance images on one shared scale;
//! - [`quick_views`]: `--quick` renders the large views at half width and height;
//! - measured for the report: [`equal_time`] (the equal-time renders' spp),
//!   [`warp_speed`] (hemisphere warp speeds), [`sampler_health`] (chi-square verdicts and
//!   mutants), [`warp_edges`] (every warp at u = 0 and u = 1 − 2⁻⁵³); [`manifest`]: commit,
//!   machine, seeds, times.
//!
//! The report is whole or not at all: it is built in the output folder's sibling temporary
//! folder and swapped into place by rename ([`crate::experiment::staging`]); it writes only
//! there. Experiments whose subcommand this build lacks (`estimate`, `render`) are shown
//! as "not yet measured", never with made-up numbers.

pub mod against;
pub mod equal_time;
pub mod figures;
pub mod manifest;
pub mod page;
pub mod quick_views;
pub mod references;
pub mod regions;
pub mod rows;
pub mod sampler_health;
pub mod sections;
pub mod traced_theory;
pub mod variance_images;
pub mod warp_edges;
pub mod warp_speed;

use crate::experiment::evaluate::{CliEvaluator, Evaluate};
use crate::experiment::runner::Size;
use crate::experiment::spec::{CellKind, Spec};
use crate::experiment::{Outcome, RunOptions, run_experiment_where, staging::Staging};
use std::path::{Path, PathBuf};

/// The shipped experiment specs, in the order the report runs them.
pub const SHIPPED: [(&str, &str); 8] = [
    (
        "shadow-images",
        include_str!("../../experiments/shadow-images.toml"),
    ),
    (
        "variance-vs-light-size",
        include_str!("../../experiments/variance-vs-light-size.toml"),
    ),
    (
        "importance-1d",
        include_str!("../../experiments/importance-1d.toml"),
    ),
    (
        "hemisphere-sampling",
        include_str!("../../experiments/hemisphere-sampling.toml"),
    ),
    (
        "speed-vs-accuracy",
        include_str!("../../experiments/speed-vs-accuracy.toml"),
    ),
    (
        "convergence",
        include_str!("../../experiments/convergence.toml"),
    ),
    ("extremes", include_str!("../../experiments/extremes.toml")),
    (
        "limitations",
        include_str!("../../experiments/limitations.toml"),
    ),
];

/// What became of one experiment.
#[derive(Debug, Clone)]
pub enum Status {
    /// It ran (possibly only its available sweeps; `missing` says which kinds were left out).
    Done {
        /// The run.
        outcome: Box<Outcome>,
        /// Sweep kinds left out because their subcommand does not exist yet.
        missing: Vec<CellKind>,
        /// The run's rows, typed, or why they could not be read.
        rows: Result<rows::Rows, rows::RowsError>,
    },
    /// Nothing of it could run yet.
    NotMeasured(String),
    /// It failed (the message names the cell and the error).
    Failed(String),
}

/// An experiment's name, spec and status.
#[derive(Debug, Clone)]
pub struct Run {
    /// The name (its folder in the report).
    pub name: String,
    /// The spec as shipped.
    pub spec: Spec,
    /// What happened.
    pub status: Status,
    /// Wall time, seconds.
    pub seconds: f64,
}

impl Run {
    /// The outcome, if it ran.
    pub fn outcome(&self) -> Option<&Outcome> {
        match &self.status {
            Status::Done { outcome, .. } => Some(outcome),
            _ => None,
        }
    }
}

/// Everything the sections are a function of.
#[derive(Debug, Clone)]
pub struct Runs {
    /// The experiments, in order.
    pub runs: Vec<Run>,
    /// The size they ran at.
    pub size: Size,
    /// The machine.
    pub machine: manifest::Machine,
    /// The code that produced the report (commit, and changes not in it).
    pub provenance: manifest::Provenance,
    /// When the report started (UTC).
    pub started: String,
    /// Total wall time, seconds (filled in before the manifest is written).
    pub seconds: f64,
    /// Speeds and density checks of the hemisphere warps (measured in process).
    pub warp_speeds: Vec<warp_speed::WarpSpeed>,
    /// The seed of the warp-speed measurement.
    pub warp_speed_seed: u64,
    /// The equal-time plan (spp from measured speeds), if the equal-samples renders ran.
    pub equal_time: Option<equal_time::Plan>,
    /// Chi-square verdicts of every warp and the mutants (or why they could not run).
    pub health: Result<sampler_health::SamplerHealth, String>,
    /// Every catalog warp at the corners of its input, `u ∈ {0, 1 − 2⁻⁵³}` per coordinate
    /// (measured in process).
    pub warp_edges: Result<Vec<warp_edges::EdgeSample>, String>,
    /// The reference renders, by view key ([`rows::RenderRow::view_key`]).
    pub references: Vec<(String, Result<references::Reference, String>)>,
}

/// The seed of the sampler-health section.
pub const HEALTH_SEED: u64 = 0x5eed_000a;

/// The seed of the in-process warp-speed measurement.
pub const WARP_SPEED_SEED: u64 = 0x5eed_0009;

impl Runs {
    /// The run named `name`.
    pub fn get(&self, name: &str) -> Option<&Run> {
        self.runs.iter().find(|r| r.name == name)
    }

    /// The reference of view `view_key`: the direct-only one, or the full-transport one.
    pub fn reference(&self, view_key: &str, direct_only: bool) -> Option<&references::Reference> {
        self.references.iter().find_map(|(k, r)| match r {
            Ok(r) if k == view_key && r.direct_only() == direct_only => Some(r),
            _ => None,
        })
    }
}

/// The experiments whose renders are compared with references, and which of their renders
/// (the light-size sweep's whole view only: its zoomed views are for the curves).
const REFERENCED: [&str; 4] = [
    "shadow-images",
    "variance-vs-light-size",
    "limitations",
    equal_time::NAME,
];

/// The references the finished `runs` need: one full-transport and one direct-only render
/// per distinct view of their renders, at [`references::reference_spp`].
fn wanted_references(runs: &[Run]) -> Vec<(String, references::Wanted)> {
    let mut views: Vec<(String, rows::RenderRow, u64)> = Vec::new();
    for run in runs
        .iter()
        .filter(|r| REFERENCED.contains(&r.name.as_str()))
    {
        let Status::Done { rows: Ok(rows), .. } = &run.status else {
            continue;
        };
        for r in rows.renders() {
            if r.overrides.iter().any(|(k, _)| k == "camera.fov_deg") {
                continue;
            }
            let k = r.view_key();
            match views.iter_mut().find(|v| v.0 == k) {
                Some(v) => v.2 = v.2.max(r.spp),
                None => views.push((k, r.clone(), r.spp)),
            }
        }
    }
    let mut out = Vec::new();
    for (k, r, spp) in views {
        let spp = references::reference_spp(spp, r.pixels.unwrap_or(1 << 14));
        for integrator in [references::FULL, references::DIRECT] {
            out.push((
                k.clone(),
                references::Wanted {
                    scene: r.scene.clone(),
                    params: r.overrides.clone(),
                    integrator: integrator.to_string(),
                    spp,
                    seed: references::REFERENCE_SEED,
                },
            ));
        }
    }
    out
}

/// Report options.
#[derive(Debug, Clone, PartialEq)]
pub struct ReportOptions {
    /// The output folder (default `reports/`).
    pub out: PathBuf,
    /// Quick, default or full.
    pub size: Size,
    /// Progress bars on a terminal.
    pub progress: bool,
}

/// A report that was written.
#[derive(Debug, Clone)]
pub struct ReportSummary {
    /// `index.html`'s path.
    pub index: PathBuf,
    /// The data the page was built from.
    pub runs: Runs,
}

/// Builds the report into `opts.out`, whole or not at all, running the experiments
/// through this process's own executable (`mclab estimate`, `mclab render`).
pub fn build_report(opts: &ReportOptions) -> Result<ReportSummary, String> {
    let evaluator = CliEvaluator::current().map_err(|e| e.to_string())?;
    build_report_with(opts, &evaluator)
}

/// [`build_report`] with another evaluator (tests use a toy one).
pub fn build_report_with(
    opts: &ReportOptions,
    evaluator: &dyn Evaluate,
) -> Result<ReportSummary, String> {
    let start = std::time::Instant::now();
    let started = manifest::utc_now();
    let available: Vec<CellKind> = [CellKind::Estimate, CellKind::Render]
        .into_iter()
        .filter(|k| evaluator.available(*k))
        .collect();
    let staging = Staging::new(&opts.out).map_err(|e| format!("{}: {e}", opts.out.display()))?;
    let mut runs = Vec::new();
    let mut equal_plan = None;
    for (name, text) in SHIPPED {
        let spec =
            Spec::from_toml_str(text).map_err(|e| format!("experiments/{name}.toml: {e}"))?;
        let spec = match opts.size {
            Size::Quick => quick_views::halve_views(&spec),
            _ => spec,
        };
        let t0 = std::time::Instant::now();
        let status = run_one(&spec, evaluator, &available, staging.path(), opts);
        if let Status::Failed(msg) = &status {
            report_line(&format!("mclab report: experiment {name} failed: {msg}"));
        }
        let seconds = t0.elapsed().as_secs_f64();
        // Right after the equal-samples renders: the equal-time renders, their spp chosen
        // from the speeds just measured (see `equal_time`).
        let equal = match (&status, name) {
            (Status::Done { rows: Ok(rows), .. }, sections::shadow_images::EQUAL_SAMPLES) => {
                equal_time::plan(rows.renders())
                    .and_then(|p| equal_time::spec(&p, &spec).map(|s| (p, s)))
            }
            _ => None,
        };
        runs.push(Run {
            name: name.to_string(),
            spec,
            status,
            seconds,
        });
        if let Some((p, spec)) = equal {
            let t0 = std::time::Instant::now();
            let final_spp = ReportOptions {
                size: Size::Default,
                ..opts.clone()
            };
            let status = run_one(&spec, evaluator, &available, staging.path(), &final_spp);
            if let Status::Failed(msg) = &status {
                report_line(&format!(
                    "mclab report: experiment {} failed: {msg}",
                    spec.name
                ));
            }
            let csv = staging.path().join(&spec.name).join("plan.csv");
            if matches!(status, Status::Done { .. }) {
                crate::output::interrupt::write(&csv, equal_time::plan_csv(&p))
                    .map_err(|e| format!("{}: {e}", csv.display()))?;
            }
            runs.push(Run {
                name: spec.name.clone(),
                spec,
                status,
                seconds: t0.elapsed().as_secs_f64(),
            });
            equal_plan = Some(p);
        }
    }
    let wanted = wanted_references(&runs);
    let wanted_only: Vec<references::Wanted> = wanted.iter().map(|(_, w)| w.clone()).collect();
    let made = references::render_all(&wanted_only, evaluator, &opts.out, staging.path());
    for (w, r) in wanted_only.iter().zip(&made) {
        if let Err(e) = r {
            eprintln!(
                "mclab report: reference {} ({}) failed: {e}",
                w.scene, w.integrator
            );
        }
    }
    let references: Vec<(String, Result<references::Reference, String>)> =
        wanted.into_iter().map(|(k, _)| k).zip(made).collect();
    let mut data = Runs {
        references,
        runs,
        size: opts.size,
        machine: manifest::Machine::detect(),
        provenance: manifest::Provenance::detect(&opts.out),
        started,
        seconds: 0.0,
        warp_speeds: warp_speed::measure(
            match opts.size {
                Size::Quick => 100_000,
                Size::Default => 1_000_000,
                Size::Full => 10_000_000,
            },
            5,
            WARP_SPEED_SEED,
        ),
        warp_speed_seed: WARP_SPEED_SEED,
        equal_time: equal_plan,
        warp_edges: warp_edges::measure(),
        health: {
            let (n, mutant_n): (u64, &[u64]) = match opts.size {
                Size::Quick => (100_000, &[1_000, 10_000, 100_000]),
                Size::Default => (1_000_000, &[1_000, 10_000, 100_000, 1_000_000]),
                Size::Full => (10_000_000, &[1_000, 10_000, 100_000, 1_000_000, 10_000_000]),
            };
            sampler_health::measure(staging.path(), n, mutant_n, HEALTH_SEED)
        },
    };
    data.seconds = start.elapsed().as_secs_f64();
    let html = sections::render_page(&data, staging.path())?;
    remove_checkpoint_stacks(staging.path());
    let json = serde_json::to_string_pretty(&manifest::to_json(&data))
        .map_err(|e| format!("manifest.json: {e}"))?;
    crate::output::interrupt::write(&staging.path().join("manifest.json"), json + "\n")
        .map_err(|e| format!("{}: {e}", opts.out.display()))?;
    crate::output::interrupt::write(&staging.path().join("index.html"), html)
        .map_err(|e| format!("{}: {e}", opts.out.display()))?;
    staging
        .commit()
        .map_err(|e| format!("{}: {e}", opts.out.display()))?;
    Ok(ReportSummary {
        index: opts.out.join("index.html"),
        runs: data,
    })
}

/// Removes the renders' checkpoint images (`NAME/renders/*.checkpoints.pfm`) under `dir`
/// once the page is built: the sections read them for the checkpoints' relative MSE, which
/// the page's tables (and their CSVs) keep; kept, they would add up to seven images to
/// each render's two. A file that cannot be removed stays.
fn remove_checkpoint_stacks(dir: &Path) {
    let Ok(experiments) = std::fs::read_dir(dir) else {
        return;
    };
    for e in experiments.flatten() {
        let Ok(files) = std::fs::read_dir(e.path().join("renders")) else {
            continue;
        };
        for f in files.flatten() {
            if f.file_name()
                .to_string_lossy()
                .ends_with(".checkpoints.pfm")
            {
                let _ = std::fs::remove_file(f.path());
            }
        }
    }
}

fn run_one(
    spec: &Spec,
    evaluator: &dyn Evaluate,
    available: &[CellKind],
    dir: &Path,
    opts: &ReportOptions,
) -> Status {
    let mut missing: Vec<CellKind> = spec
        .sweeps
        .iter()
        .map(|s| s.kind)
        .filter(|k| !available.contains(k))
        .collect();
    missing.dedup();
    if spec.sweeps.iter().all(|s| !available.contains(&s.kind)) {
        let names: Vec<String> = missing
            .iter()
            .map(|k| format!("`mclab {}`", k.name()))
            .collect();
        return Status::NotMeasured(format!(
            "needs {}, which this build does not have yet",
            names.join(" and ")
        ));
    }
    // Render cells of the shadow scene also get their geometric regions (lit, penumbra,
    // umbra; see `regions`).
    let eval = |c: &crate::experiment::runner::Cell, d: &Path| {
        let mut rows = evaluator.evaluate(c, d)?;
        regions::annotate(c, d, &mut rows)?;
        Ok(rows)
    };
    let run_opts = RunOptions {
        size: opts.size,
        progress: opts.progress,
    };
    let keep = |c: &crate::experiment::runner::Cell| available.contains(&c.kind);
    match run_experiment_where(spec, &eval, &dir.join(&spec.name), &run_opts, &keep) {
        Ok(outcome) => {
            let mut regions: Vec<String> = Vec::new();
            for r in spec.sweeps.iter().flat_map(|s| &s.regions) {
                if !regions.contains(&r.name) {
                    regions.push(r.name.clone());
                }
            }
            Status::Done {
                rows: rows::Rows::read(&outcome.table, &regions),
                outcome: Box::new(outcome),
                missing,
            }
        }
        Err(e) => Status::Failed(e.to_string()),
    }
}

/// Writes one line to stderr; a stderr that cannot be written (a closed pipe, a full disk)
/// loses the line rather than ending the report.
fn report_line(text: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stderr().lock(), "{text}");
}
