//! `mclab run SPEC.toml [--out DIR] [--shard i/n]`: one experiment into `reports/NAME/` (or
//! `DIR`), or one shard of it into a part file (docs/distributed.md).

use super::CliError;
use crate::experiment::runner::Size;
use crate::experiment::{Outcome, RunOptions, run_experiment};
use crate::shard::Shard;
use crate::shard::part::{Existing, existing_part, write_part};
use crate::shard::study::{Plan, evaluator};
use std::path::{Path, PathBuf};

/// Arguments of `mclab run`.
#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// The experiment spec (TOML; see docs/experiments.md).
    pub spec: PathBuf,
    /// Output folder (default: reports/NAME/); with --shard, the folder of the part files
    /// (default: reports/NAME.parts/).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Small counts (sample counts ÷ 8, repetitions ÷ 4).
    #[arg(long, conflicts_with = "full")]
    pub quick: bool,
    /// Publication counts (sample counts × 10, repetitions × 4).
    #[arg(long)]
    pub full: bool,
    /// Compute only shard i of n (1 <= i <= n) and write OUT/part-I-of-N.json; skipped when
    /// that part already exists (resume). Combine the parts with `mclab merge`.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// Print a JSON summary on stdout.
    #[arg(long)]
    pub json: bool,
}

/// The part file of shard `shard` in the folder `dir`: `dir/part-I-of-N.json`.
pub fn part_path(dir: &Path, shard: Shard) -> PathBuf {
    dir.join(format!("part-{}-of-{}.json", shard.index, shard.count))
}

/// Reads and plans the spec at `path`; errors name the file.
fn plan(path: &Path, size: Size) -> Result<Plan, CliError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| CliError::Input(format!("{file}: must be a readable TOML file, got {e}")))?;
    Plan::new(&text, size).map_err(|e| CliError::Input(format!("{file}: {e}")))
}

/// Runs `mclab run`.
pub fn run(args: RunArgs) -> Result<(), CliError> {
    let shard = args.shard.as_deref().map(Shard::parse).transpose()?;
    let size = if args.quick {
        Size::Quick
    } else if args.full {
        Size::Full
    } else {
        Size::Default
    };
    let plan = plan(&args.spec, size)?;
    let spec = &plan.spec;
    if let Some(shard) = shard {
        return run_shard(&args, &plan, shard);
    }
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| Path::new("reports").join(&spec.name));
    let eval = evaluator(&plan);
    let opts = RunOptions {
        size,
        progress: !args.json,
    };
    let outcome = run_experiment(spec, &eval, &out, &opts).map_err(|e| match e {
        crate::experiment::ExperimentError::Cell(c) => CliError::Input(c.to_string()),
        crate::experiment::ExperimentError::Io(m) => CliError::Input(format!("--out: {m}")),
    })?;
    print_outcome(&outcome, &out, size, args.json)
}

/// Prints what `mclab run` and `mclab merge` print for a finished experiment.
pub fn print_outcome(
    outcome: &Outcome,
    out: &Path,
    size: Size,
    json: bool,
) -> Result<(), CliError> {
    if json {
        let v = serde_json::json!({
            "name": outcome.spec.name,
            "out": out.display().to_string(),
            "size": size.name(),
            "cells": outcome.cells,
            "rows": outcome.table.rows.len(),
            "seconds": outcome.seconds,
            "figures": outcome.figures.iter().map(|f| f.file.clone()).collect::<Vec<_>>(),
        });
        outln!("{v}");
    } else {
        outln!(
            "{}: {} cells in {:.2} s → {}",
            outcome.spec.name,
            outcome.cells,
            outcome.seconds,
            out.join("results.csv").display()
        );
    }
    Ok(())
}

fn run_shard(args: &RunArgs, plan: &Plan, shard: Shard) -> Result<(), CliError> {
    crate::shard::check_part_size(
        &args.spec.display().to_string(),
        shard,
        plan.part_bytes(shard),
    )?;
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| Path::new("reports").join(format!("{}.parts", plan.spec.name)));
    std::fs::create_dir_all(&dir).map_err(|e| {
        CliError::Input(format!(
            "--out: must be a writable folder, got {} ({e})",
            dir.display()
        ))
    })?;
    let path = part_path(&dir, shard);
    let header = plan.header(shard);
    let start = std::time::Instant::now();
    let skipped = resume_check(&path, &header)?;
    if !skipped {
        write_part(&path, &header, |part| plan.write_units(shard, part))
            .map_err(CliError::Input)?;
    }
    let units = header.unit_count();
    let seconds = start.elapsed().as_secs_f64();
    if args.json {
        let v = serde_json::json!({
            "name": plan.spec.name,
            "shard": shard.to_string(),
            "part": path.display().to_string(),
            "units": units,
            "units_total": header.units_total,
            "skipped": skipped,
            "seconds": seconds,
        });
        outln!("{v}");
    } else if skipped {
        outln!(
            "{} shard {shard}: {} exists (complete), skipped",
            plan.spec.name,
            path.display()
        );
    } else {
        outln!(
            "{} shard {shard}: {units} of {} units in {seconds:.2} s → {}",
            plan.spec.name,
            header.units_total,
            path.display()
        );
    }
    Ok(())
}

/// Whether the part at `path` already exists, complete and intact, as this shard of this
/// run (then the shard is skipped: resume). This shard's part left incomplete (empty, cut
/// short, altered) is computed again, with a note on stderr; anything else there — another
/// run's part, a part of another format version, a file that is not a part — is refused
/// rather than overwritten.
pub fn resume_check(path: &Path, header: &crate::shard::part::Header) -> Result<bool, CliError> {
    match existing_part(path, header).map_err(CliError::Input)? {
        Existing::Missing => Ok(false),
        Existing::Complete => Ok(true),
        Existing::Incomplete(why) => {
            use std::io::Write;
            let _ = writeln!(
                std::io::stderr(),
                "mclab: {why}: computing shard {} again",
                header.shard
            );
            Ok(false)
        }
    }
}
