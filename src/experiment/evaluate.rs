//! Cell evaluation through the command-line contract: `mclab estimate … --json` for
//! estimate cells, `mclab render … --json` for render cells (ARCHITECTURE.md, "Command
//! line — contract").
//!
//! Going through the contract rather than a library call keeps the experiments bound to
//! what users run, and to nothing else: the JSON keys become result columns as they are
//! (`variance_ci` becomes `variance_ci_lo`, `variance_ci_hi`). `seconds` and
//! `ns_per_sample` are what the subcommand measured inside itself; process start-up is not
//! included. Whether a subcommand exists is probed once ([`CliEvaluator::available`]); a
//! report shows "not yet measured" for experiments whose subcommand does not exist yet.
//!
//! Render cells are run with `--checkpoints` (the mean images after the timed passes, which
//! the report compares with references) and turn the JSON's `pieces` and `checkpoints`
//! lists into columns ([`RENDER_LISTS`]). They also read the mean image and the variance
//! image (PFM) back and add, for
//! each named region `R`: `R_mean` (mean radiance), `R_sample_variance` (mean over the
//! region's pixels of the per-sample variance, `variance image × spp`) and
//! `R_rel_variance = R_sample_variance / R_mean²`.

use super::columns::RENDER_LISTS;
use super::results::{Row, Value};
use super::runner::Cell;
use super::spec::CellKind;
use crate::ParamError;
use std::path::{Path, PathBuf};
use std::process::Command;

/// A source of cell evaluations: which kinds it can evaluate, and the evaluation.
pub trait Evaluate: Sync {
    /// Whether cells of `kind` can be evaluated (the subcommand exists).
    fn available(&self, kind: CellKind) -> bool;
    /// Evaluates one cell; files (renders) go under `dir`.
    fn evaluate(&self, cell: &Cell, dir: &Path) -> Result<Vec<Row>, ParamError>;
    /// What identifies the code that evaluates (a cache of results made by other code must
    /// not be reused): empty when unknown.
    fn code_id(&self) -> String {
        String::new()
    }
}

impl Evaluate for CliEvaluator {
    fn available(&self, kind: CellKind) -> bool {
        CliEvaluator::available(self, kind)
    }
    /// The FNV-1a hash of the executable's bytes, in hex (empty if it cannot be read).
    fn code_id(&self) -> String {
        std::fs::read(&self.exe)
            .map(|bytes| {
                let mut h: u64 = 0xcbf2_9ce4_8422_2325;
                for b in bytes {
                    h ^= b as u64;
                    h = h.wrapping_mul(0x0000_0100_0000_01b3);
                }
                format!("{h:016x}")
            })
            .unwrap_or_default()
    }
    fn evaluate(&self, cell: &Cell, dir: &Path) -> Result<Vec<Row>, ParamError> {
        CliEvaluator::evaluate(self, cell, dir)
    }
}

/// Evaluates cells by running `exe` (the `mclab` binary).
#[derive(Debug, Clone)]
pub struct CliEvaluator {
    /// The `mclab` executable.
    pub exe: PathBuf,
}

impl CliEvaluator {
    /// The evaluator running this process's own executable.
    pub fn current() -> Result<CliEvaluator, ParamError> {
        std::env::current_exe()
            .map(|exe| CliEvaluator { exe })
            .map_err(|e| ParamError::new("mclab executable", "locatable", e.to_string()))
    }

    /// Whether `mclab SUBCOMMAND --help` succeeds, i.e. the subcommand exists.
    pub fn available(&self, kind: CellKind) -> bool {
        crate::output::children::output(Command::new(&self.exe).args([kind.name(), "--help"]))
            .map(|o| o.status.success())
            .unwrap_or(false)
    }

    /// Evaluates one cell; render outputs are written under `dir/renders/`.
    pub fn evaluate(&self, cell: &Cell, dir: &Path) -> Result<Vec<Row>, ParamError> {
        match cell.kind {
            CellKind::Estimate => self.estimate(cell),
            CellKind::Render => self.render(cell, dir),
        }
    }

    fn estimate(&self, cell: &Cell) -> Result<Vec<Row>, ParamError> {
        let mut cmd = Command::new(&self.exe);
        cmd.arg("estimate")
            .arg(&cell.case)
            .args(["--estimator", &cell.estimator])
            .args(["--points", cell.points.name()]);
        for (k, v) in &cell.params {
            cmd.arg("--param").arg(format!("{k}={v}"));
        }
        cmd.args(["--samples", &cell.samples.to_string()])
            .args(["--seed", &cell.seed.to_string()])
            .arg("--json");
        let json = run_json(cmd, "estimate")?;
        Ok(match json {
            serde_json::Value::Array(items) => {
                items.iter().map(|v| Row::from_json(v, false)).collect()
            }
            v => vec![Row::from_json(&v, false)],
        })
    }

    fn render(&self, cell: &Cell, dir: &Path) -> Result<Vec<Row>, ParamError> {
        let renders = dir.join("renders");
        crate::output::interrupt::create_dir_all(&renders)
            .map_err(|e| ParamError::new("--out", "a writable folder", e.to_string()))?;
        let stem = render_stem(cell);
        let out = renders.join(format!("{stem}.pfm"));
        let mut cmd = Command::new(&self.exe);
        cmd.arg("render")
            .arg(resolve_scene(&cell.case))
            .args(["--integrator", &cell.estimator])
            .args(["--spp", &cell.samples.to_string()])
            .args(["--seed", &cell.seed.to_string()]);
        for (k, v) in &cell.params {
            cmd.arg("--set").arg(format!("{k}={v}"));
        }
        cmd.arg("--out")
            .arg(&out)
            .arg("--checkpoints")
            .arg("--json");
        let json = run_json(cmd, "render")?;
        finish_render_row(cell, &json, dir, &stem)
    }
}

/// The file stem of a render cell's outputs under `renders/`: `cellNNNN-INTEGRATOR`.
pub fn render_stem(cell: &Cell) -> String {
    format!("cell{:04}-{}", cell.index, cell.estimator)
}

/// The row of a `render --json` object: its keys as [`Row::from_json`] takes them, and the
/// list columns [`RENDER_LISTS`] where the object has those lists.
pub fn render_json_row(json: &serde_json::Value) -> Row {
    let mut row = Row::from_json(json, false);
    for (column, list, key) in RENDER_LISTS {
        if let Some(items) = json.get(list).and_then(|v| v.as_array()) {
            let parts: Vec<String> = items
                .iter()
                .map(|item| item.get(key).map(|v| v.to_string()).unwrap_or_default())
                .collect();
            row.set(column, Value::Text(parts.join(";")));
        }
    }
    row
}

/// A render cell's row from its `render --json` object, once its images are written as
/// `dir/renders/STEM.pfm` (and `.variance.pfm`): the JSON keys, `image`, the variance PNG
/// and `variance_image`, and each region's `R_mean`, `R_sample_variance`,
/// `R_rel_variance` read back from the PFM files, and the timed passes' lists
/// ([`RENDER_LISTS`]) where the JSON has them (what `mclab run` and `mclab merge` both
/// use, whichever way the film was computed).
pub fn finish_render_row(
    cell: &Cell,
    json: &serde_json::Value,
    dir: &Path,
    stem: &str,
) -> Result<Vec<Row>, ParamError> {
    let renders = dir.join("renders");
    let out = renders.join(format!("{stem}.pfm"));
    let mut row = render_json_row(json);
    row.set("image", Value::Text(format!("renders/{stem}.png")));
    let var_path = out.with_extension("variance.pfm");
    if let Ok(var) = read_pfm(&var_path) {
        let png = renders.join(format!("{stem}.variance.png"));
        write_variance_png(&var, &png)?;
        row.set(
            "variance_image",
            Value::Text(format!("renders/{stem}.variance.png")),
        );
    }
    if !cell.regions.is_empty() {
        let mean = read_pfm(&out)?;
        let var = read_pfm(&var_path)?;
        for r in &cell.regions {
            let (m, v) = region_stats(&mean, &var, r.rect, cell.samples);
            row.set(&format!("{}_mean", r.name), Value::Num(m));
            row.set(&format!("{}_sample_variance", r.name), Value::Num(v));
            if m != 0.0 {
                row.set(&format!("{}_rel_variance", r.name), Value::Num(v / (m * m)));
            }
        }
    }
    Ok(vec![row])
}

/// A scene path as given, or else relative to the crate's folder (for tests run elsewhere).
pub fn resolve_scene(scene: &str) -> PathBuf {
    let p = PathBuf::from(scene);
    if p.exists() {
        return p;
    }
    let q = Path::new(env!("CARGO_MANIFEST_DIR")).join(scene);
    if q.exists() { q } else { p }
}

/// Runs `cmd`, accepting exit 0 and 1 (a failed verdict still reports), and parses stdout
/// as JSON; exit 2 is the subcommand's one-line input error.
fn run_json(mut cmd: Command, what: &str) -> Result<serde_json::Value, ParamError> {
    let out = crate::output::children::output(&mut cmd)
        .map_err(|e| ParamError::new(format!("mclab {what}"), "runnable", e.to_string()))?;
    let code = out.status.code();
    if !matches!(code, Some(0) | Some(1)) {
        let line = String::from_utf8_lossy(&out.stderr)
            .lines()
            .find(|l| !l.trim().is_empty())
            .unwrap_or("no message")
            .to_string();
        return Err(match line.split_once(": must be ") {
            Some((name, rest)) => match rest.rsplit_once(", got ") {
                Some((allowed, got)) => ParamError::new(name, allowed, got),
                None => ParamError::new(name, rest, "?"),
            },
            None => ParamError::new(
                format!("mclab {what}"),
                "a successful run",
                format!("exit {code:?}: {line}"),
            ),
        });
    }
    serde_json::from_slice(&out.stdout).map_err(|e| {
        ParamError::new(
            format!("mclab {what} --json"),
            "one JSON value on stdout",
            e.to_string(),
        )
    })
}

/// A single-channel float image, rows from the top.
#[derive(Debug, Clone, PartialEq)]
pub struct Image {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// `width × height` values, row-major from the top row.
    pub data: Vec<f32>,
}

/// Reads a greyscale PFM (`Pf`; a negative scale means little-endian; rows are stored from
/// the bottom, as the format defines, and returned from the top).
pub fn read_pfm(path: &Path) -> Result<Image, ParamError> {
    let bad = |why: &str| ParamError::new(path.display().to_string(), "a greyscale PFM", why);
    let bytes = std::fs::read(path).map_err(|e| bad(&e.to_string()))?;
    let mut fields = Vec::new();
    let mut pos = 0;
    while fields.len() < 4 {
        while pos < bytes.len() && bytes[pos].is_ascii_whitespace() {
            pos += 1;
        }
        let start = pos;
        while pos < bytes.len() && !bytes[pos].is_ascii_whitespace() {
            pos += 1;
        }
        if start == pos {
            return Err(bad("truncated header"));
        }
        fields.push(String::from_utf8_lossy(&bytes[start..pos]).to_string());
    }
    pos += 1; // the single whitespace byte before the data
    if fields[0] != "Pf" {
        return Err(bad("not a Pf file"));
    }
    let width: usize = fields[1].parse().map_err(|_| bad("bad width"))?;
    let height: usize = fields[2].parse().map_err(|_| bad("bad height"))?;
    let scale: f32 = fields[3].parse().map_err(|_| bad("bad scale"))?;
    let n = width * height;
    if bytes.len() < pos + 4 * n {
        return Err(bad("truncated data"));
    }
    let mut data = vec![0f32; n];
    for row in 0..height {
        for x in 0..width {
            let i = pos + 4 * (row * width + x);
            let b = [bytes[i], bytes[i + 1], bytes[i + 2], bytes[i + 3]];
            let v = if scale < 0.0 {
                f32::from_le_bytes(b)
            } else {
                f32::from_be_bytes(b)
            };
            data[(height - 1 - row) * width + x] = v;
        }
    }
    Ok(Image {
        width,
        height,
        data,
    })
}

/// Writes a variance image as a greyscale PNG: `√variance` (the standard deviation)
/// scaled so the image's 99th percentile is white, so one hot pixel does not hide the rest.
pub fn write_variance_png(var: &Image, path: &Path) -> Result<(), ParamError> {
    let sd: Vec<f32> = var.data.iter().map(|v| v.max(0.0).sqrt()).collect();
    let mut sorted: Vec<f32> = sd.iter().copied().filter(|v| v.is_finite()).collect();
    sorted.sort_by(f32::total_cmp);
    let top = sorted
        .get((sorted.len() as f64 * 0.99) as usize)
        .or(sorted.last())
        .copied()
        .unwrap_or(1.0);
    let scale = if top > 0.0 { 255.0 / top } else { 0.0 };
    let pixels: Vec<u8> = sd
        .iter()
        .map(|v| {
            if v.is_finite() {
                (v * scale).clamp(0.0, 255.0) as u8
            } else {
                255
            }
        })
        .collect();
    let img = image::GrayImage::from_raw(var.width as u32, var.height as u32, pixels)
        .ok_or_else(|| ParamError::new("variance image", "width × height pixels", "a mismatch"))?;
    crate::output::interrupt::while_running(|| img.save(path).map_err(std::io::Error::other))
        .map_err(|e| {
            ParamError::new(
                path.display().to_string(),
                "a writable PNG path",
                e.to_string(),
            )
        })
}

/// The sums of `mean` and of `var × scale` over the pixel rectangle `[x0, y0, x1, y1)`
/// (clipped to the image), and the number of pixels in it (a missing variance counts as
/// NaN).
pub fn region_sums(mean: &Image, var: &Image, rect: [u32; 4], scale: f64) -> (f64, f64, usize) {
    let x1 = (rect[2] as usize).min(mean.width);
    let y1 = (rect[3] as usize).min(mean.height);
    let (mut m, mut v, mut n) = (0.0, 0.0, 0usize);
    for y in (rect[1] as usize)..y1 {
        for x in (rect[0] as usize)..x1 {
            let i = y * mean.width + x;
            m += mean.data[i] as f64;
            v += var.data.get(i).copied().unwrap_or(f32::NAN) as f64 * scale;
            n += 1;
        }
    }
    (m, v, n)
}

/// The mean of `mean` and of `var × spp` over the pixel rectangle (clipped to the image).
pub fn region_stats(mean: &Image, var: &Image, rect: [u32; 4], spp: u64) -> (f64, f64) {
    let (m, v, n) = region_sums(mean, var, rect, spp as f64);
    if n == 0 {
        (f64::NAN, f64::NAN)
    } else {
        (m / n as f64, v / n as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pfm_rows_come_back_from_the_top() {
        let dir = std::env::temp_dir().join(format!("mclab-pfm-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("a.pfm");
        let mut bytes = b"Pf\n2 2\n-1.0\n".to_vec();
        // bottom row 3, 4; top row 1, 2
        for v in [3f32, 4.0, 1.0, 2.0] {
            bytes.extend(v.to_le_bytes());
        }
        std::fs::write(&p, bytes).unwrap();
        let img = read_pfm(&p).unwrap();
        assert_eq!(img.data, vec![1.0, 2.0, 3.0, 4.0]);
        let (m, v) = region_stats(&img, &img, [0, 0, 2, 1], 10);
        assert_eq!((m, v), (1.5, 15.0));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
