//! `mclab report [--out DIR] [--quick | --full]`: the shipped experiments and index.html.

use super::CliError;
use crate::experiment::runner::Size;
use crate::report::{ReportOptions, Status, build_report};
use std::path::PathBuf;

/// Arguments of `mclab report`.
#[derive(Debug, clap::Args)]
pub struct ReportArgs {
    /// Output folder.
    #[arg(long, default_value = "reports")]
    pub out: PathBuf,
    /// Small sizes, same sections (under a minute).
    #[arg(long, conflicts_with = "full")]
    pub quick: bool,
    /// Publication counts.
    #[arg(long)]
    pub full: bool,
    /// Print a JSON summary on stdout.
    #[arg(long)]
    pub json: bool,
}

/// Runs `mclab report`.
pub fn run(args: ReportArgs) -> Result<(), CliError> {
    let size = if args.quick {
        Size::Quick
    } else if args.full {
        Size::Full
    } else {
        Size::Default
    };
    let opts = ReportOptions {
        out: args.out.clone(),
        size,
        progress: !args.json,
    };
    let summary = build_report(&opts).map_err(CliError::Input)?;
    let status = |s: &Status| match s {
        Status::Done { missing, .. } if missing.is_empty() => "ran".to_string(),
        Status::Done { .. } => "ran in part".to_string(),
        Status::NotMeasured(_) => "not yet measured".to_string(),
        Status::Failed(_) => "failed".to_string(),
    };
    if args.json {
        let v = serde_json::json!({
            "index": summary.index.display().to_string(),
            "size": size.name(),
            "seconds": summary.runs.seconds,
            "experiments": summary.runs.runs.iter().map(|r| serde_json::json!({
                "name": r.name, "status": status(&r.status), "seconds": r.seconds,
            })).collect::<Vec<_>>(),
        });
        outln!("{v}");
    } else {
        for r in &summary.runs.runs {
            outln!(
                "{:<24} {:<18} {:>7.2} s",
                r.name,
                status(&r.status),
                r.seconds
            );
        }
        outln!("report: {}", summary.index.display());
    }
    Ok(())
}
