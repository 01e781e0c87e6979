//! The command line: one file per subcommand, argument validation, JSON/CSV output.
//!
//! Exit codes (contract): `0` success, `1` a statistical verdict failed, `2` bad input
//! (one line on stderr naming the argument and what is allowed) or output that cannot be
//! written (one line). A reader that closes stdout early (`| head`) ends the output
//! quietly with the command's own exit code ([`stdout`]). Help and version (`--help`,
//! `--version`) follow the same rules: exit 0 when written, 2 when stdout cannot be
//! written.

/// `println!` for the subcommands ([`stdout::line`]): a closed pipe ends the output quietly,
/// another write error returns [`CliError::Runtime`] from the enclosing function (exit 2).
macro_rules! outln {
    ($($arg:tt)*) => {
        $crate::cli::stdout::line(format_args!($($arg)*))?
    };
}

pub mod check_samples;
pub mod check_values;
pub mod compare;
pub mod estimate;
pub mod list;
pub mod merge;
pub mod render;
pub mod report;
pub mod run;
pub mod sample;
pub mod stdout;
pub mod warp_test;

use clap::{Parser, Subcommand};
use std::ffi::OsString;
use std::process::ExitCode;

/// mclab: a Monte Carlo estimator test harness and variance lab.
#[derive(Debug, Parser)]
#[command(name = "mclab", version, about, long_about = None)]
pub struct Cli {
    /// The subcommand.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// List warps, cases, estimators, point sets and integrators with their parameters.
    List {
        /// Print one JSON object.
        #[arg(long)]
        json: bool,
    },
    /// Draw samples of a warp, with their u and pdf, as CSV.
    Sample(sample::SampleArgs),
    /// The chi-square goodness-of-fit verdict of a warp, or of every warp.
    WarpTest(warp_test::WarpTestArgs),
    /// Render a scene: mean image, tonemapped PNG and variance image.
    Render(render::RenderArgs),
    /// Run an experiment spec: results.csv and figures into reports/NAME/ (or --out DIR).
    Run(run::RunArgs),
    /// Run the shipped experiments and write reports/index.html (or --out DIR).
    Report(report::ReportArgs),
    /// Run an estimator (or every applicable one) on an analytic case: verdict, variance, cost.
    Estimate(estimate::EstimateArgs),
    /// Combine the parts of a sharded run or render (--shard i/n) into its unsharded output.
    Merge(merge::MergeArgs),
    /// The verdict of `estimate` on a stream of your own estimates (a file of values).
    CheckValues(check_values::CheckValuesArgs),
    /// Whether two renders have the same expected value, block by block (exit 0 same, 1 not).
    Compare(compare::CompareArgs),
    /// Test a CSV dump of samples and their pdf values on a domain (Horvitz–Thompson).
    CheckSamples(check_samples::CheckSamplesArgs),
}

/// How a command ended, short of success.
#[derive(Debug)]
pub enum CliError {
    /// Bad input: one line, exit 2.
    Input(String),
    /// A statistical verdict failed (results already printed): exit 1.
    Verdict,
    /// Something else went wrong while running (output that cannot be written, I/O after
    /// validation): one line, exit 2 (exit 1 is the verdict's alone).
    Runtime(String),
}

impl From<crate::ParamError> for CliError {
    fn from(e: crate::ParamError) -> Self {
        CliError::Input(e.to_string())
    }
}

/// Parses `args` and runs the command; returns the process exit code.
pub fn main_with<I, T>(args: I) -> ExitCode
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    crate::output::temps::clean_up_on_signals();
    let cli = match Cli::try_parse_from(args) {
        Ok(cli) => cli,
        Err(e) => return clap_exit(e),
    };
    let result = run(cli);
    if crate::output::interrupt::interrupted() {
        crate::output::interrupt::wait_for_signal_end();
    }
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(CliError::Verdict) => ExitCode::from(1),
        Err(CliError::Runtime(msg) | CliError::Input(msg)) => {
            stdout::error_line(&format!("mclab: {}", one_line(&msg)));
            ExitCode::from(2)
        }
    }
}

/// Help and version go to stdout with exit 0 (2 when stdout cannot be written, as for
/// every subcommand's output); every other clap error becomes one line, exit 2.
fn clap_exit(e: clap::Error) -> ExitCode {
    use clap::error::ErrorKind;
    match e.kind() {
        ErrorKind::DisplayHelp | ErrorKind::DisplayVersion => {
            let text = e.render().to_string();
            match stdout::with(|w| w.write_all(text.as_bytes())) {
                Ok(()) => ExitCode::SUCCESS,
                Err(CliError::Runtime(msg)) => {
                    stdout::error_line(&format!("mclab: {msg}"));
                    ExitCode::from(2)
                }
                Err(_) => ExitCode::from(2),
            }
        }
        _ => {
            stdout::error_line(&format!("mclab: {}", clap_error_line(&e)));
            ExitCode::from(2)
        }
    }
}

/// A clap error as the one line printed after `mclab: `: clap's first line, the lines
/// that continue it (the missing arguments, the possible values) and its tips.
pub fn clap_error_line(e: &clap::Error) -> String {
    use clap::error::ErrorKind;
    if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
        let names: Vec<String> = <Cli as clap::CommandFactory>::command()
            .get_subcommands()
            .map(|c| c.get_name().to_string())
            .collect();
        return format!(
            "a subcommand is required: one of {} (see mclab --help)",
            names.join(", ")
        );
    }
    let text = e.render().to_string();
    let mut lines = text.lines().map(str::trim);
    let first = lines
        .by_ref()
        .find(|l| !l.is_empty())
        .unwrap_or("invalid arguments")
        .trim_start_matches("error: ")
        .to_string();
    // The block right after the first line continues it (`<WARP|--all>`, `-n <N>`).
    let mut parts = vec![first];
    parts.extend(
        lines
            .by_ref()
            .take_while(|l| !l.is_empty())
            .map(str::to_string),
    );
    parts.extend(
        lines
            .filter(|l| l.starts_with('[') || l.starts_with("tip:"))
            .map(str::to_string),
    );
    let msg = one_line(&parts.join(" "));
    if msg.is_empty() {
        "invalid arguments".to_string()
    } else {
        msg
    }
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// Runs a parsed command.
pub fn run(cli: Cli) -> Result<(), CliError> {
    match cli.command {
        Command::List { json } => list::run(json),
        Command::Sample(args) => sample::run(args),
        Command::WarpTest(args) => warp_test::run(args),
        Command::Render(args) => render::run(&args),
        Command::Run(args) => run::run(args),
        Command::Report(args) => report::run(args),
        Command::Estimate(args) => estimate::run(args),
        Command::Merge(args) => merge::run(args),
        Command::CheckValues(args) => check_values::run(args),
        Command::Compare(args) => compare::run(args),
        Command::CheckSamples(args) => check_samples::run(args),
    }
}
