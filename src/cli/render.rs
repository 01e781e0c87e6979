//! `mclab render`: render a scene file with one integrator (or one shard of the render).

use super::CliError;
use crate::tracer::film::{Film, Region};
use crate::tracer::image_io::FloatFormat;
use crate::tracer::integrator::{Integrator, IntegratorKind, Mutant};
use crate::tracer::passes::RenderTiming;
use crate::tracer::render::{Checkpoint, render_timed, summary_json, tile_count, write_outputs};
use crate::tracer::scene::Scene;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

/// Arguments of `mclab render`.
#[derive(Debug, Clone, clap::Args)]
pub struct RenderArgs {
    /// The scene file (TOML; see docs/scenes.md).
    pub scene: PathBuf,
    /// The integrator: hemisphere, bsdf, light, nee, mis.
    #[arg(long)]
    pub integrator: String,
    /// Samples per pixel (≥ 1).
    #[arg(long)]
    pub spp: String,
    /// The seed of the run.
    #[arg(long, default_value = "0")]
    pub seed: String,
    /// Override a scene value: `name.key=value` (`light.radius=0.05`, `camera.width=64`,
    /// `integrator.max_depth=5`); repeatable.
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub set: Vec<String>,
    /// The mean image: FILE.exr or FILE.pfm (FILE.png and FILE.variance.EXT beside it).
    #[arg(long)]
    pub out: PathBuf,
    /// A pixel rectangle x0,y0,x1,y1 (x0,y0 inclusive, x1,y1 exclusive, y down from the top)
    /// whose statistics --json reports.
    #[arg(long)]
    pub region: Option<String>,
    /// Compute only shard i of n (1 <= i <= n) of the render's (tile, sample batch) units
    /// and write FILE.part-I-of-N.json beside --out; skipped when that part already exists
    /// (resume). `mclab merge` writes the images from the parts.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// Also write FILE.checkpoints.EXT: the mean images after the timed passes before the
    /// last (renders at the checkpoints' spp, listed in --json's `checkpoints`), stacked
    /// top to bottom.
    #[arg(long)]
    pub checkpoints: bool,
    /// Print one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
}

/// Parses `x0,y0,x1,y1` and checks it against a `width × height` image.
pub fn parse_region(text: &str, width: u32, height: u32) -> Result<Region, CliError> {
    let bad = || {
        CliError::Input(format!(
            "--region: must be x0,y0,x1,y1 with 0 <= x0 < x1 <= {width} and 0 <= y0 < y1 <= {height}, got {text}"
        ))
    };
    let v: Vec<u32> = text
        .split(',')
        .map(|s| s.trim().parse::<u32>())
        .collect::<Result<_, _>>()
        .map_err(|_| bad())?;
    let [x0, y0, x1, y1] = v[..] else {
        return Err(bad());
    };
    if x0 < x1 && x1 <= width && y0 < y1 && y1 <= height {
        Ok(Region { x0, y0, x1, y1 })
    } else {
        Err(bad())
    }
}

/// Checks an image path for `--out`: `.exr` or `.pfm`, in an existing folder.
pub fn check_out(out: &Path) -> Result<FloatFormat, CliError> {
    let format = FloatFormat::of(out).ok_or_else(|| {
        CliError::Input(format!(
            "--out: must end in .exr or .pfm, got {}",
            out.display()
        ))
    })?;
    let dir = match out.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if !dir.is_dir() {
        return Err(CliError::Input(format!(
            "--out: must be in an existing directory, got {}",
            out.display()
        )));
    }
    Ok(format)
}

/// The most samples per pixel: `2⁵³`, the largest count every smaller one of which is
/// exact in the `f64` arithmetic of a pixel's mean and variance.
pub const MAX_SPP: u64 = 1 << 53;

/// Runs `mclab render`.
pub fn run(args: &RenderArgs) -> Result<(), CliError> {
    let kind = IntegratorKind::from_name(&args.integrator).ok_or_else(|| {
        CliError::Input(format!(
            "--integrator: must be one of hemisphere, bsdf, light, nee, mis, got {}",
            args.integrator
        ))
    })?;
    let spp: u64 = args
        .spp
        .parse()
        .ok()
        .filter(|&n| (1..=MAX_SPP).contains(&n))
        .ok_or_else(|| {
            CliError::Input(format!(
                "--spp: must be an integer in [1, 2^53], got {}",
                args.spp
            ))
        })?;
    let seed: u64 = args.seed.parse().map_err(|_| {
        CliError::Input(format!(
            "--seed: must be an integer in [0, 2^64), got {}",
            args.seed
        ))
    })?;
    let format = check_out(&args.out)?;
    let scene = Scene::load(&args.scene, &args.set).map_err(|e| CliError::Input(e.0))?;
    let (w, h) = (scene.camera.width, scene.camera.height);
    crate::tracer::image_io::check_image_size(w, h)?;
    let region = args
        .region
        .as_deref()
        .map(|r| parse_region(r, w, h))
        .transpose()?;
    let integrator = Integrator {
        kind,
        settings: scene.settings,
        mutant: Mutant::None,
    };
    if let Some(text) = &args.shard {
        let shard = crate::shard::Shard::parse(text)?;
        return render_shard(args, &scene, &integrator, spp, seed, shard);
    }
    let show = !args.json && std::io::stderr().is_terminal();
    let bar = if show {
        indicatif::ProgressBar::new(tile_count(&scene))
    } else {
        indicatif::ProgressBar::hidden()
    };
    // With --checkpoints, the mean image at each checkpoint; the last is the film's own.
    let mut checkpoints: Vec<Vec<f64>> = Vec::new();
    let mut keep = |c: &Checkpoint<'_>| checkpoints.push(c.film.mean_image());
    let start = std::time::Instant::now();
    let (rendered, timing) = render_timed(
        &scene,
        &integrator,
        spp,
        seed,
        &|| bar.inc(1),
        if args.checkpoints {
            Some(&mut keep)
        } else {
            None
        },
    );
    let seconds = start.elapsed().as_secs_f64();
    bar.finish_and_clear();
    checkpoints.pop();
    let scene_name = args.scene.display().to_string();
    report(
        &scene_name,
        kind.name(),
        &rendered.film,
        spp,
        seed,
        seconds,
        rendered.rays,
        &args.out,
        format,
        region,
        args.json,
        Some(&timing),
        &checkpoints,
    )
}

/// Writes a film's files to `out` and prints what `mclab render` prints (`mclab merge` of
/// render parts prints the same, without `timing` and `checkpoints`: the mean images at
/// the checkpoints before the last, see [`write_outputs`]).
#[allow(clippy::too_many_arguments)]
pub fn report(
    scene_name: &str,
    integrator: &str,
    film: &Film,
    spp: u64,
    seed: u64,
    seconds: f64,
    rays: u64,
    out: &Path,
    format: FloatFormat,
    region: Option<Region>,
    json: bool,
    timing: Option<&RenderTiming>,
    checkpoints: &[Vec<f64>],
) -> Result<(), CliError> {
    let (out, png, var_path) =
        write_outputs(out, format, film, checkpoints).map_err(CliError::Input)?;
    let obj = summary_json(
        scene_name, integrator, film, spp, seed, seconds, rays, region, timing,
    );
    if json {
        outln!("{obj}");
    } else {
        let all = film.stats();
        let samples = film.width as f64 * film.height as f64 * spp as f64;
        outln!(
            "{}: {} {}x{} spp {} seed {}: mean {:.6}, mean sample variance {:.6}, {:.2} s, {:.3} M samples/s; wrote {}, {}, {}",
            scene_name,
            integrator,
            film.width,
            film.height,
            spp,
            seed,
            all.mean,
            all.mean_sample_variance,
            seconds,
            samples / seconds.max(1e-9) * 1e-6,
            out.display(),
            png.display(),
            var_path.display()
        );
        if let Some(r) = region {
            let s = film.region_stats(r);
            outln!(
                "region {},{},{},{}: mean {:.6}, mean sample variance {:.6}",
                r.x0,
                r.y0,
                r.x1,
                r.y1,
                s.mean,
                s.mean_sample_variance
            );
        }
    }
    Ok(())
}

fn render_shard(
    args: &RenderArgs,
    scene: &Scene,
    integrator: &Integrator,
    spp: u64,
    seed: u64,
    shard: crate::shard::Shard,
) -> Result<(), CliError> {
    use crate::shard::image::{RenderJob, part_path};
    let scene_name = args.scene.display().to_string();
    let job = RenderJob {
        scene_name: &scene_name,
        scene,
        integrator,
        spp,
        seed,
    };
    job.check_size(shard)?;
    let path = part_path(&args.out, shard);
    let header = job.header(shard);
    let start = std::time::Instant::now();
    let skipped = super::run::resume_check(&path, &header)?;
    if !skipped {
        crate::shard::part::write_part(&path, &header, |part| job.write_units(shard, part))
            .map_err(CliError::Input)?;
    }
    let units = header.unit_count();
    let seconds = start.elapsed().as_secs_f64();
    if args.json {
        let v = serde_json::json!({
            "scene": scene_name,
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
            "{scene_name} shard {shard}: {} exists (complete), skipped",
            path.display()
        );
    } else {
        outln!(
            "{scene_name} shard {shard}: {units} of {} units in {seconds:.2} s → {}",
            header.units_total,
            path.display()
        );
    }
    Ok(())
}
