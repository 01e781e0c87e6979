//! `mclab compare TEST REFERENCE [--test-variance FILE] [--reference-variance FILE]
//! [--test-replicates FILE,...] [--reference-replicates FILE,...] [--alpha A] [--block K]
//! [--channel C] [--out MAP.png] [--json]`: whether two renders have the same expected
//! value, block by block (see `mclab::harness::compare`).
//!
//! Exit codes: `0` same, `1` different, `2` bad input.

use super::CliError;
use crate::harness::compare::{ALPHA, BLOCK, Comparison, Options, Side, compare};
use crate::harness::compare_map::{critical_z, map_png};
use crate::harness::images::{Channel, Holds, read_plane};
use std::path::{Path, PathBuf};

/// Arguments of `mclab compare`.
#[derive(Debug, clap::Args)]
pub struct CompareArgs {
    /// The test image (OpenEXR or PFM).
    pub test: PathBuf,
    /// The reference image (OpenEXR or PFM).
    pub reference: PathBuf,
    /// The variance of each test pixel's mean (as `mclab render` writes FILE.variance.exr);
    /// without it (and without --test-replicates) the test image is taken as exact.
    #[arg(long, value_name = "FILE")]
    pub test_variance: Option<PathBuf>,
    /// The variance image of the reference (without it the reference is taken as exact).
    #[arg(long, value_name = "FILE")]
    pub reference_variance: Option<PathBuf>,
    /// Further independent renders of the test side (comma-separated or repeated): TEST and
    /// these are averaged and their spread gives the variance.
    #[arg(long, value_name = "FILE,...", value_delimiter = ',')]
    pub test_replicates: Vec<PathBuf>,
    /// Further independent renders of the reference side.
    #[arg(long, value_name = "FILE,...", value_delimiter = ',')]
    pub reference_replicates: Vec<PathBuf>,
    /// Family-wise level, in (0, 1).
    #[arg(long, default_value_t = ALPHA.to_string())]
    pub alpha: String,
    /// Block edge in pixels (blocks of K x K), an integer >= 1.
    #[arg(long, default_value_t = BLOCK.to_string())]
    pub block: String,
    /// The channel compared: `luminance` (Rec. 709 from R, G, B, else Y, else the only
    /// channel) or a channel name (R, G, B, A, Y, ...).
    #[arg(long, default_value = "luminance")]
    pub channel: String,
    /// Write a PNG: test | reference | map of per-block z with its legend.
    #[arg(long, value_name = "MAP.png")]
    pub out: Option<PathBuf>,
    /// Print one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
}

fn check_png(out: &Path) -> Result<(), CliError> {
    let png = out
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("png"));
    let dir = match out.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if !png || !dir.is_dir() {
        return Err(CliError::Input(format!(
            "--out: must be a .png file in an existing directory, got {}",
            out.display()
        )));
    }
    Ok(())
}

/// One side from its image, its variance image or its replicates.
fn side(
    which: &str,
    image: &Path,
    variance: Option<&Path>,
    replicates: &[PathBuf],
    channel: &Channel,
) -> Result<Side, CliError> {
    let name = |p: &Path| p.display().to_string();
    let mean = read_plane(image, channel, Holds::Values)?;
    Ok(match (variance, replicates.is_empty()) {
        (Some(_), false) => {
            return Err(CliError::Input(format!(
                "--{which}-replicates: cannot be combined with --{which}-variance"
            )));
        }
        (Some(v), true) => Side::with_variance(
            &name(image),
            mean,
            &name(v),
            read_plane(v, channel, Holds::Variances)?,
        )?,
        (None, true) => Side::exact(&name(image), mean)?,
        (None, false) => {
            let mut names = vec![name(image)];
            let mut planes = vec![mean];
            for r in replicates {
                names.push(name(r));
                planes.push(read_plane(r, channel, Holds::Values)?);
            }
            Side::from_replicates(&names, planes)?
        }
    })
}

/// Runs `mclab compare`.
pub fn run(args: CompareArgs) -> Result<(), CliError> {
    let alpha: f64 = args
        .alpha
        .trim()
        .parse()
        .ok()
        .filter(|a: &f64| a.is_finite() && *a > 0.0 && *a < 1.0)
        .ok_or_else(|| {
            CliError::Input(format!("--alpha: must be in (0, 1), got {}", args.alpha))
        })?;
    let block: usize = args
        .block
        .trim()
        .parse()
        .ok()
        .filter(|&k| k >= 1)
        .ok_or_else(|| {
            CliError::Input(format!(
                "--block: must be an integer >= 1, got {}",
                args.block
            ))
        })?;
    if let Some(out) = &args.out {
        check_png(out)?;
    }
    let channel = match args.channel.as_str() {
        "luminance" => Channel::Luminance,
        c if !c.is_empty() => Channel::Named(c.to_string()),
        _ => {
            return Err(CliError::Input(
                "--channel: must be luminance or a channel name, got an empty name".into(),
            ));
        }
    };
    let test = side(
        "test",
        &args.test,
        args.test_variance.as_deref(),
        &args.test_replicates,
        &channel,
    )?;
    let reference = side(
        "reference",
        &args.reference,
        args.reference_variance.as_deref(),
        &args.reference_replicates,
        &channel,
    )?;
    if (test.width, test.height) != (reference.width, reference.height) {
        return Err(CliError::Input(format!(
            "{}: must be the size of {}, {} x {}, got {} x {}",
            args.reference.display(),
            args.test.display(),
            test.width,
            test.height,
            reference.width,
            reference.height
        )));
    }
    let c = compare(&test, &reference, Options { alpha, block })?;
    if let Some(out) = &args.out {
        let png = map_png(&test, &reference, &c).map_err(CliError::Runtime)?;
        crate::output::write_atomic(out, &png)
            .map_err(|e| CliError::Runtime(format!("{}: {e}", out.display())))?;
    }
    if args.json {
        let text = serde_json::to_string(&c).map_err(|e| CliError::Runtime(e.to_string()))?;
        println!("{text}");
    } else {
        print_human(&args, &channel, &c);
    }
    if c.same {
        Ok(())
    } else {
        Err(CliError::Verdict)
    }
}

fn print_human(args: &CompareArgs, channel: &Channel, c: &Comparison) {
    println!(
        "{} vs {} ({}, {} x {}, {} blocks of {} x {}): {} at α = {} (Šidák per block {:.3e}, |z| > {:.2})",
        args.test.display(),
        args.reference.display(),
        channel.name(),
        c.width,
        c.height,
        c.blocks,
        c.block,
        c.block,
        if c.same { "same" } else { "different" },
        c.alpha,
        c.block_alpha,
        critical_z(c),
    );
    let b = &c.worst_block;
    println!(
        "  p {:.4e}, {} of {} blocks rejected, rel MSE {:.4e}; worst block [{}, {}) x [{}, {}): z {:.3}, p {:.3e}",
        c.p_value, c.rejected_blocks, c.blocks, c.rel_mse, b.x0, b.x1, b.y0, b.y1, b.z, b.p_value
    );
    println!(
        "  mean test {:.6e} ± {:.3e}, reference {:.6e} ± {:.3e}",
        c.mean_test, c.mean_test_std_error, c.mean_reference, c.mean_reference_std_error
    );
    if let Some(out) = &args.out {
        println!(
            "  wrote {} (test | reference | z, blue darker to red brighter, ends ±{:.2})",
            out.display(),
            2.0 * critical_z(c)
        );
    }
}
