//! `mclab merge PARTS... --out PATH [--json]`: combine the parts of a sharded run into
//! exactly what the unsharded run writes (docs/distributed.md).
//!
//! Parts of `mclab run SPEC --shard i/n` merge into the folder `mclab run SPEC --out DIR`
//! writes (`results.csv` and the figures, whole or not at all); parts of `mclab render …
//! --shard i/n` into the image `--out FILE.(exr|pfm)` and its PNG and variance image. A set
//! that is not one complete run — a missing, duplicated or foreign part, another version,
//! an unreadable or truncated file — is refused with one line (exit 2) and nothing is
//! written.

use super::CliError;
use crate::experiment::{RunOptions, run_experiment};
use crate::shard::part::{read_set, units_in_order};
use crate::shard::study::{merge_evaluator, plan_of};
use std::path::PathBuf;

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
    let parts = read_set(&args.parts).map_err(CliError::Input)?;
    let refs: Vec<&crate::shard::part::Part> = parts.iter().collect();
    let header = parts[0].header.clone();
    match header.kind.as_str() {
        "run" => {
            refuse_overlap(&args.parts, std::slice::from_ref(&args.out))?;
            let plan = plan_of(&parts).map_err(CliError::Input)?;
            let units = units_in_order(&refs);
            let eval = merge_evaluator(&plan, &units);
            let opts = RunOptions {
                size: plan.size,
                progress: !args.json,
            };
            let outcome =
                run_experiment(&plan.spec, &eval, &args.out, &opts).map_err(|e| match e {
                    crate::experiment::ExperimentError::Cell(c) => CliError::Input(c.to_string()),
                    crate::experiment::ExperimentError::Io(m) => {
                        CliError::Input(format!("--out: {m}"))
                    }
                })?;
            super::run::print_outcome(&outcome, &args.out, plan.size, args.json)
        }
        "render" => {
            let format = super::render::check_out(&args.out)?;
            let (a, b, c) = crate::tracer::image_io::output_paths(&args.out, format);
            refuse_overlap(&args.parts, &[a, b, c])?;
            let (film, rays, seconds) =
                crate::shard::image::assemble(&header.run, &refs).map_err(CliError::Input)?;
            let run = &header.run;
            let text = |k: &str| {
                run.get(k)
                    .and_then(|v| v.as_str())
                    .unwrap_or("?")
                    .to_string()
            };
            let spp = run.get("spp").and_then(|v| v.as_u64()).unwrap_or(0);
            super::render::report(
                &text("scene"),
                &text("integrator"),
                &film,
                spp,
                header.seed,
                seconds,
                rays,
                &args.out,
                format,
                None,
                args.json,
            )
        }
        other => Err(CliError::Input(format!(
            "{}: kind must be run or render, got {other}",
            parts[0].path.display()
        ))),
    }
}
