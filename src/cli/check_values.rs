//! `mclab check-values FILE [--exact X] [--json]`: the verdict of `mclab estimate` on a
//! stream of a user's estimates (one per line, or a CSV `value` column; `-` reads stdin).
//!
//! Exit codes: with `--exact`, `0` when the verdict is `consistent`, `1` when it is
//! `biased` or `unreliable` (a check of someone's code passes only on evidence: an
//! `unreliable` verdict is none either way, and its reasons say why); without `--exact`,
//! `0` (there is no test); `2` on bad input.

use super::CliError;
use crate::estimator::ALPHA;
use crate::harness::values::{ValuesReport, check_values, read_values};
use std::io::BufReader;
use std::path::PathBuf;

/// Arguments of `mclab check-values`.
#[derive(Debug, clap::Args)]
pub struct CheckValuesArgs {
    /// The values: one number per line, or a CSV with a `value` column; `-` reads stdin.
    pub file: PathBuf,
    /// The exact value the estimates' mean is tested against (a finite number).
    #[arg(long, allow_hyphen_values = true)]
    pub exact: Option<String>,
    /// Print one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
}

fn num(x: Option<f64>) -> String {
    x.map_or("-".to_string(), |v| format!("{v:.4e}"))
}

/// Runs `mclab check-values`.
pub fn run(args: CheckValuesArgs) -> Result<(), CliError> {
    let exact = args
        .exact
        .as_deref()
        .map(|text| {
            text.trim()
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| {
                    CliError::Input(format!("--exact: must be a finite number, got {text}"))
                })
        })
        .transpose()?;
    let stdin = args.file.as_os_str() == "-";
    let name = if stdin {
        "stdin".to_string()
    } else {
        args.file.display().to_string()
    };
    let moments = if stdin {
        read_values(std::io::stdin().lock(), &name)?
    } else {
        let file = std::fs::File::open(&args.file)
            .map_err(|e| CliError::Input(format!("{name}: must be a readable file, got {e}")))?;
        read_values(BufReader::new(file), &name)?
    };
    let report = check_values(&moments, exact);
    if args.json {
        let text = serde_json::to_string(&report).map_err(|e| CliError::Runtime(e.to_string()))?;
        println!("{text}");
    } else {
        print_human(&name, &report);
    }
    match exact {
        Some(_) if !report.passed() => Err(CliError::Verdict),
        _ => Ok(()),
    }
}

fn print_human(name: &str, r: &ValuesReport) {
    println!(
        "{name}: {} values, mean {:.8e} ± {:.3e} (95% [{:.6e}, {:.6e}]), variance {:.4e} \
         (95% [{}, {}])",
        r.samples,
        r.mean,
        r.std_error,
        r.mean_ci[0],
        r.mean_ci[1],
        r.variance,
        num(r.variance_ci[0]),
        num(r.variance_ci[1]),
    );
    match (r.exact, r.verdict) {
        (Some(exact), Some(verdict)) => println!(
            "exact {exact:.12e}: z {:.3}, p {:.4}, {verdict} (two-sided z test, α = {ALPHA})",
            r.z.unwrap_or(0.0),
            r.p_value.unwrap_or(1.0),
        ),
        _ => println!("no --exact: mean and intervals only, no test"),
    }
    for reason in &r.reasons {
        println!("    {reason}");
    }
}
