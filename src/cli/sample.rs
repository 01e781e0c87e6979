//! `mclab sample WARP [--param k=v]... -n N --seed S [--out FILE.csv]`: the samples with
//! their `u` and pdf, as CSV (columns per ARCHITECTURE.md), so people can test mclab's
//! warps in their own tools.

use super::CliError;
use crate::catalog::warps::{self, Output};
use crate::params::Params;
use crate::points::stream::{batch_rng, uniform};
use glam::DVec2;
use std::io::{self, Write};
use std::path::PathBuf;

/// The largest `-n` accepted (a CSV of 10⁸ rows is already ~6 GB).
pub const MAX_SAMPLES: u64 = 100_000_000;

/// Arguments of `mclab sample`.
#[derive(Debug, clap::Args)]
pub struct SampleArgs {
    /// The warp (see `mclab list`).
    pub warp: String,
    /// A warp parameter `key=value` (repeatable).
    #[arg(long = "param", value_name = "KEY=VALUE")]
    pub params: Vec<String>,
    /// Number of samples.
    #[arg(short = 'n', value_name = "N")]
    pub n: u64,
    /// Seed of the run.
    #[arg(long)]
    pub seed: u64,
    /// Write the CSV here (atomically) instead of stdout.
    #[arg(long, value_name = "FILE.csv")]
    pub out: Option<PathBuf>,
}

/// Runs `mclab sample`.
pub fn run(args: SampleArgs) -> Result<(), CliError> {
    let params = Params::parse(&args.params)?;
    let warp = warps::build(&args.warp, &params)?;
    if args.n == 0 || args.n > MAX_SAMPLES {
        return Err(CliError::Input(format!(
            "-n: must be an integer in [1, {MAX_SAMPLES}], got {}",
            args.n
        )));
    }
    let output = warp.info().output;
    let write = |w: &mut dyn Write| -> io::Result<()> {
        writeln!(w, "{}", output.csv_header())?;
        let batch = crate::harness::warp_test::SAMPLER_BATCH;
        for k in 0..args.n.div_ceil(batch) {
            let mut rng = batch_rng(args.seed, k);
            for _ in 0..batch.min(args.n - k * batch) {
                let u0 = uniform(&mut rng);
                let u = if output.u_dims() == 2 {
                    DVec2::new(u0, uniform(&mut rng))
                } else {
                    DVec2::new(u0, 0.0)
                };
                let (x, pdf) = warp.sample(u);
                match output {
                    Output::Direction | Output::Point3 => writeln!(
                        w,
                        "{:e},{:e},{:e},{:e},{:e},{:e}",
                        u.x, u.y, x.x, x.y, x.z, pdf
                    )?,
                    Output::Plane => {
                        writeln!(w, "{:e},{:e},{:e},{:e},{:e}", u.x, u.y, x.x, x.y, pdf)?
                    }
                    Output::Line => writeln!(w, "{:e},{:e},{:e}", u.x, x.x, pdf)?,
                    Output::Discrete => writeln!(w, "{:e},{},{:e}", u.x, x.x as u64, pdf)?,
                }
            }
        }
        Ok(())
    };
    match &args.out {
        Some(path) => crate::output::write_atomic_with(path, |w| write(w))
            .map_err(|e| CliError::Input(format!("--out {}: cannot write ({e})", path.display()))),
        None => super::stdout::with(|w| write(w)),
    }
}
