//! `mclab check-samples FILE.csv --domain DOMAIN [--param k=v]... [--json]`: a dump of
//! samples and their pdf values tested by what the pairs alone determine
//! ([`crate::harness::check_samples`]).

use super::CliError;
use crate::harness::check_samples::{CheckSamplesReport, check_samples, parse_dump};
use crate::harness::{Domain, Precision};
use crate::params::Params;
use std::io::BufReader;

/// Arguments of `mclab check-samples`.
#[derive(Debug, clap::Args)]
pub struct CheckSamplesArgs {
    /// The CSV dump (`x,y,z,pdf`, `x,y,pdf`, `x,pdf` or `k,pdf`); `-` reads stdin.
    pub file: String,
    /// The samples' domain: sphere, hemisphere, cone, disk, square, triangle, interval,
    /// half-line, discrete (its parameters by --param).
    #[arg(long, value_name = "DOMAIN")]
    pub domain: String,
    /// A domain parameter `key=value` (repeatable).
    #[arg(long = "param", value_name = "KEY=VALUE")]
    pub params: Vec<String>,
    /// The dump's precision: f64, or f32 to widen the support test to float32 rounding.
    #[arg(long, value_name = "f64|f32", default_value = "f64")]
    pub precision: String,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

/// Runs `mclab check-samples`.
pub fn run(args: CheckSamplesArgs) -> Result<(), CliError> {
    let params = Params::parse(&args.params)?;
    let domain = Domain::parse(&args.domain, &params)?;
    let precision = Precision::parse(&args.precision)?;
    let samples = if args.file == "-" {
        parse_dump(std::io::stdin().lock(), &domain)
    } else {
        let f = std::fs::File::open(&args.file)
            .map_err(|e| CliError::Input(format!("{}: cannot open ({e})", args.file)))?;
        parse_dump(BufReader::new(f), &domain)
    }
    .map_err(|e| CliError::Input(format!("{}: {e}", args.file)))?;
    let report = check_samples(&samples, &domain, params.pairs().clone(), precision);
    print(&report, args.json)?;
    if report.passed {
        Ok(())
    } else {
        Err(CliError::Verdict)
    }
}

fn print(r: &CheckSamplesReport, json: bool) -> Result<(), CliError> {
    if json {
        let text = serde_json::to_string(r).map_err(|e| CliError::Runtime(e.to_string()))?;
        println!("{text}");
        return Ok(());
    }
    println!(
        "Horvitz–Thompson check of {} samples on {}: mean of 1_A/pdf = measure of A over {} cells",
        r.samples, r.domain, r.cells
    );
    println!(
        "T² = {:.2} on {} dof, p = {:.4}, α = {}: {}",
        r.statistic,
        r.dof,
        r.p_value,
        r.alpha,
        if r.passed { "pass" } else { "FAIL" }
    );
    match r.measure {
        Some(m) => println!(
            "E[1/pdf] = {:.6} (domain measure {m:.6})",
            r.measure_estimate
        ),
        None => println!("E[1/pdf] = {:.6} (infinite domain)", r.measure_estimate),
    }
    if let Some(f) = &r.failure {
        println!("    {f}");
    }
    Ok(())
}
