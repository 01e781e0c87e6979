//! `mclab merge PARTS... --out PATH [--region x0,y0,x1,y1] [--json]`: combine the parts of
//! a sharded run into exactly what the unsharded run writes (docs/distributed.md).
//!
//! Parts of `mclab run SPEC --shard i/n` merge into the folder `mclab run SPEC --out DIR`
//! writes (`results.csv` and the figures, whole or not at all); parts of `mclab render …
//! --shard i/n` into the image `--out FILE.(exr|pfm)` and its PNG and variance image, with
//! the statistics of `--region` as `mclab render --region` reports them. The parts are read
//! one unit at a time, in unit order ([`crate::shard::set`]): memory is that of the output
//! (the film), not of the parts. A set that is not one complete run — a missing,
//! duplicated or foreign part, another version, an unreadable, truncated or altered file —
//! is refused with one line (exit 2) and nothing is written.

use super::CliError;
use crate::experiment::{RunOptions, run_experiment};
use crate::shard::set::open_set;
use crate::shard::study::{MergeStream, merge_evaluator, plan_of};
use std::path::PathBuf;
use std::sync::Mutex;

/// Arguments of `mclab merge`.
#[derive(Debug, clap::Args)]
pub struct MergeArgs {
    /// The part files (all n of one run, any order).
    #[arg(required = true, value_name = "PARTS")]
    pub parts: Vec<PathBuf>,
    /// Run parts: the output folder (as `mclab run --out`); render parts: the image
    /// FILE.exr or FILE.pfm (as `mclab render --out`).
    #[arg(long)]
    pub out: PathBuf,
    /// Render parts: a pixel rectangle x0,y0,x1,y1 (x0,y0 inclusive, x1,y1 exclusive, y down
    /// from the top) whose statistics are reported, as `mclab render --region`.
    #[arg(long)]
    pub region: Option<String>,
    /// Print one JSON object on stdout (as `mclab run --json` or `mclab render --json`).
    #[arg(long)]
    pub json: bool,
}

/// Refuses an output that is, holds or writes through to one of the parts: a merge
/// never replaces or deletes its own input. `outs` are the files (or the folder) it writes,
/// symbolic links followed.
fn refuse_overlap(parts: &[PathBuf], outs: &[PathBuf]) -> Result<(), CliError> {
    for out in outs {
        let out_real = crate::output::resolve(out)
            .ok()
            .and_then(|p| std::fs::canonicalize(&p).ok().or(Some(p)))
            .unwrap_or_else(|| out.clone());
        for p in parts {
            let Ok(real) = std::fs::canonicalize(p) else {
                continue;
            };
            if real.starts_with(&out_real) {
                return Err(CliError::Input(format!(
                    "--out: must not be or hold an input part, got {} ({} is one of the parts)",
                    out.display(),
                    p.display()
                )));
            }
        }
    }
    Ok(())
}

/// Runs `mclab merge`.
pub fn run(args: MergeArgs) -> Result<(), CliError> {
    let (mut set, others) = open_set(&args.parts).map_err(CliError::Input)?;
    let header = set.header().clone();
    let p0 = set.first_path().display().to_string();
    match header.kind.as_str() {
        "run" => {
            if let Some(r) = &args.region {
                return Err(CliError::Input(format!(
                    "--region: must be given with render parts only, got {r} with run parts \
                     ({p0} is a part of mclab run)"
                )));
            }
            refuse_overlap(&args.parts, std::slice::from_ref(&args.out))?;
            let plan = plan_of(&set, &others).map_err(CliError::Input)?;
            let stream = Mutex::new(MergeStream::new(set));
            let eval = merge_evaluator(&plan, &stream);
            let opts = RunOptions {
                size: plan.size,
                progress: !args.json,
            };
            // The parts are read front to back: cells one after another, in cell order.
            let spec = crate::experiment::spec::Spec {
                parallel: false,
                ..plan.spec.clone()
            };
            let outcome = run_experiment(&spec, &eval, &args.out, &opts);
            drop(eval);
            let stream_error = stream.into_inner().unwrap_or_else(|e| e.into_inner()).error;
            if let Some(e) = stream_error {
                return Err(CliError::Input(e));
            }
            let outcome = outcome.map_err(|e| match e {
                crate::experiment::ExperimentError::Cell(c) => CliError::Input(c.to_string()),
                crate::experiment::ExperimentError::Io(m) => CliError::Input(format!("--out: {m}")),
            })?;
            super::run::print_outcome(&outcome, &args.out, plan.size, args.json)
        }
        "render" => {
            let format = super::render::check_out(&args.out)?;
            let (a, b, c) = crate::tracer::image_io::output_paths(&args.out, format);
            refuse_overlap(&args.parts, &[a, b, c])?;
            let size = crate::shard::image::film_size(&header.run, header.units_total)
                .map_err(|e| CliError::Input(format!("{p0}: {e}")))?;
            let region = args
                .region
                .as_deref()
                .map(|r| super::render::parse_region(r, size.0, size.1))
                .transpose()?;
            let (film, rays, seconds) =
                crate::shard::image::assemble(size, &mut || set.next_unit())
                    .and_then(|done| set.finish().map(|()| done))
                    .map_err(CliError::Input)?;
            let run = &header.run;
            let text = |k: &str| {
                run.get(k)
                    .and_then(|v| v.as_str())
                    .unwrap_or("?")
                    .to_string()
            };
            super::render::report(
                &text("scene"),
                &text("integrator"),
                &film,
                size.2,
                header.seed,
                seconds,
                rays,
                &args.out,
                format,
                region,
                args.json,
                None,
                &[],
            )
        }
        other => Err(CliError::Input(format!(
            "{p0}: kind must be run or render, got {other}"
        ))),
    }
}
