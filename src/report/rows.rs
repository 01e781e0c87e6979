//! The experiments' results as the report reads them: one typed row per result row, read
//! once from a run's table by [`Rows::read`]. A missing required column, or a value of the
//! wrong type, is a [`RowsError`], never a panic.
//!
//! This file is the one place in the report that names result columns: the readers below,
//! [`region_column`] for the columns [`super::regions`] adds, and [`render_image`] for the
//! image a render row points to. Sections work on [`EstimateRow`] and [`RenderRow`] fields.
//!
//! A row is a render when it has an `image` column (the render contract's PNG), an
//! estimate otherwise. Every row has the cell columns `case`, `estimator` and `samples`
//! (the runner writes them first); the rest are optional, as in `results.csv`.
//!
//! # Example
//!
//! ```
//! use mclab::experiment::results::{Row, Table, Value};
//! use mclab::report::rows::{Rows, RowsError};
//! let mut r = Row::default();
//! r.set("case", Value::Text("disk".into()));
//! r.set("estimator", Value::Text("light-area".into()));
//! r.set("samples", Value::Num(1000.0));
//! r.set("rel_variance", Value::Num(0.25));
//! let t = Table { rows: vec![r.clone()] };
//! let rows = Rows::read(&t, &[]).unwrap();
//! assert_eq!(rows.estimates().next().unwrap().rel_variance, Some(0.25));
//! let mut bad = Row::default();
//! bad.set("case", Value::Text("disk".into()));
//! let t = Table { rows: vec![bad] };
//! assert_eq!(
//!     Rows::read(&t, &[]).unwrap_err(),
//!     RowsError::MissingColumn { row: 0, column: "estimator".into() }
//! );
//! ```

use crate::experiment::results::{Row, Table, Value};
use crate::stats::efficiency::TimePieces;
use crate::stats::mean_test::Verdict;
use crate::stats::variance_ci::Interval;
use std::fmt;

/// Why a table could not be read into typed rows.
#[derive(Debug, Clone, PartialEq)]
pub enum RowsError {
    /// Row `row` (0-based, in cell order) lacks a column every such row has.
    MissingColumn {
        /// The row.
        row: usize,
        /// The column.
        column: String,
    },
    /// A column that holds numbers holds a text.
    NotANumber {
        /// The row.
        row: usize,
        /// The column.
        column: String,
        /// The text found.
        value: String,
    },
    /// A count (samples, pixels) that is not a non-negative integer.
    NotACount {
        /// The row.
        row: usize,
        /// The column.
        column: String,
        /// The number found.
        value: f64,
    },
    /// A `verdict` that is none of `consistent`, `biased`, `unreliable`.
    UnknownVerdict {
        /// The row.
        row: usize,
        /// The text found.
        value: String,
    },
}

impl fmt::Display for RowsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RowsError::MissingColumn { row, column } => {
                write!(f, "row {row} has no column `{column}`")
            }
            RowsError::NotANumber { row, column, value } => {
                write!(f, "row {row}: `{column}` is “{value}”, not a number")
            }
            RowsError::NotACount { row, column, value } => {
                write!(f, "row {row}: `{column}` is {value}, not a count")
            }
            RowsError::UnknownVerdict { row, value } => write!(
                f,
                "row {row}: verdict “{value}” is none of consistent, biased, unreliable"
            ),
        }
    }
}

impl std::error::Error for RowsError {}

/// The swept case parameters the report shows, as the spec gave them (number or text).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CaseParams {
    /// `a` (the `power` case's exponent).
    pub a: Option<Value>,
    /// `exponent` (the `cosine-power` case).
    pub exponent: Option<Value>,
    /// `radius` (disk and sphere lights).
    pub radius: Option<Value>,
    /// `center` (disk and sphere lights).
    pub center: Option<Value>,
    /// `receiver_normal`.
    pub receiver_normal: Option<Value>,
}

/// One estimate (`mclab estimate`) with its cell's coordinates.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct EstimateRow {
    /// The case.
    pub case: String,
    /// The estimator.
    pub estimator: String,
    /// Samples.
    pub samples: u64,
    /// The swept parameters.
    pub params: CaseParams,
    /// The exact value.
    pub exact: Option<f64>,
    /// The estimate.
    pub mean: Option<f64>,
    /// `(mean − exact)/exact`.
    pub rel_error: Option<f64>,
    /// The z statistic.
    pub z: Option<f64>,
    /// The verdict.
    pub verdict: Option<Verdict>,
    /// Why the verdict is not a plain z test (`; `-separated), where it says.
    pub reasons: Option<String>,
    /// The per-sample variance.
    pub variance: Option<f64>,
    /// `variance/exact²`.
    pub rel_variance: Option<f64>,
    /// The exact `Var[Y]/E²` (`theory_rel_variance`), where theory has one.
    pub theory_rel_variance: Option<f64>,
    /// Whether the row entered a figure's fit (`in_fit`).
    pub in_fit: Option<bool>,
    /// Standard error of the mean.
    pub std_error: Option<f64>,
    /// Wall-clock seconds of the estimate.
    pub seconds: Option<f64>,
    /// Cost, nanoseconds per sample.
    pub ns_per_sample: Option<f64>,
    /// `1/(variance · seconds per sample)`.
    pub efficiency: Option<f64>,
    /// The efficiency's interval, low end.
    pub efficiency_lo: Option<f64>,
    /// The efficiency's interval, high end.
    pub efficiency_hi: Option<f64>,
}

/// The swept scene parameters the report shows (`--set` overrides), as the spec gave them.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct View {
    /// `light.radius`.
    pub light_radius: Option<Value>,
    /// `camera.fov_deg` (a zoomed view).
    pub fov_deg: Option<Value>,
    /// `camera.look_at`.
    pub look_at: Option<Value>,
    /// `camera.width`.
    pub width: Option<Value>,
    /// `camera.height`.
    pub height: Option<Value>,
}

/// Pixel counts of the shadow scene's geometric regions ([`super::regions`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ShadowPixels {
    /// Fully lit pixels.
    pub lit: u64,
    /// Penumbra pixels.
    pub penumbra: u64,
    /// Umbra pixels.
    pub umbra: u64,
}

/// One of a spec's pixel rectangles of a render (`[sweep.regions]`).
#[derive(Debug, Clone, PartialEq)]
pub struct RectRegion {
    /// The region's name.
    pub name: String,
    /// Mean radiance over it.
    pub mean: Option<f64>,
    /// Its mean per-sample variance / mean².
    pub rel_variance: Option<f64>,
}

/// One render (`mclab render`) with its cell's coordinates.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RenderRow {
    /// The scene file.
    pub scene: String,
    /// The integrator.
    pub integrator: String,
    /// Samples per pixel.
    pub spp: u64,
    /// The swept scene parameters.
    pub view: View,
    /// Render time, seconds.
    pub seconds: Option<f64>,
    /// Mean over the image.
    pub mean: Option<f64>,
    /// Mean over pixels of the per-sample variance.
    pub mean_sample_variance: Option<f64>,
    /// The tonemapped image, relative to the experiment's folder.
    pub image: String,
    /// The variance image, relative to the experiment's folder.
    pub variance_image: Option<String>,
    /// The shadow scene's region counts, for renders of it.
    pub shadow: Option<ShadowPixels>,
    /// The spec's pixel rectangles, in the spec's order.
    pub regions: Vec<RectRegion>,
    /// The cell's scene overrides (`--set`: the columns whose name holds a `.`), by name.
    pub overrides: Vec<(String, String)>,
    /// `width × height` of the render.
    pub pixels: Option<u64>,
    /// The timed passes as `(samples, seconds)` (`piece_samples`, `piece_seconds`): the
    /// render's timing replicates; empty for a render without them (a merged one).
    pub pieces: Vec<(u64, f64)>,
    /// The checkpoints as `(spp, cumulative seconds)` (`checkpoint_spp`,
    /// `checkpoint_seconds`); the last is the whole render.
    pub checkpoints: Vec<(u64, f64)>,
}

impl RenderRow {
    /// The passes as timing replicates ([`TimePieces`]).
    pub fn time_pieces(&self) -> TimePieces {
        let mut p = TimePieces::default();
        for (i, &(n, s)) in self.pieces.iter().enumerate() {
            p.add(i, s, n);
        }
        p
    }

    /// Seconds per spp over the image from the passes, `pixels·Σsᵢ/Σnᵢ`; else the render's
    /// time over its spp.
    pub fn seconds_per_spp(&self) -> Option<f64> {
        let (s, n) = self
            .pieces
            .iter()
            .fold((0.0, 0u64), |(s, n), &(ni, si)| (s + si, n + ni));
        match (self.pixels, n) {
            (Some(px), n) if n > 0 => Some(px as f64 * s / n as f64),
            _ => self
                .seconds
                .filter(|_| self.spp > 0)
                .map(|t| t / self.spp as f64),
        }
        .filter(|t| t.is_finite() && *t > 0.0)
    }

    /// The interval at `level` of seconds per spp: the passes' ratio-estimate interval
    /// ([`TimePieces::seconds_per_sample_ci`], Cochran 1977 ch. 6) times the pixels;
    /// `None` with fewer than five passes or no pixel count.
    pub fn seconds_per_spp_ci(&self, level: f64) -> Option<Interval> {
        let px = self.pixels? as f64;
        let ci = self.time_pieces().seconds_per_sample_ci(level)?;
        Some(Interval {
            lo: ci.lo * px,
            hi: ci.hi * px,
        })
    }

    /// What identifies the view rendered (scene and overrides), whatever the integrator and
    /// spp: renders with one view key share a reference.
    pub fn view_key(&self) -> String {
        let mut k = self.scene.clone();
        for (n, v) in &self.overrides {
            k.push_str(&format!(" {n}={v}"));
        }
        k
    }

    /// The mean pixel variance: mean per-sample variance / spp.
    pub fn pixel_variance(&self) -> Option<f64> {
        match self.mean_sample_variance {
            Some(v) if self.spp > 0 => Some(v / self.spp as f64),
            _ => None,
        }
    }
}

/// One result row.
#[derive(Debug, Clone, PartialEq)]
pub enum ResultRow {
    /// An estimate.
    Estimate(EstimateRow),
    /// A render.
    Render(RenderRow),
}

impl ResultRow {
    /// The sample count (samples per pixel for a render).
    pub fn samples(&self) -> u64 {
        match self {
            ResultRow::Estimate(e) => e.samples,
            ResultRow::Render(r) => r.spp,
        }
    }
}

/// A run's rows, typed, in cell order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Rows {
    /// The rows.
    pub rows: Vec<ResultRow>,
    /// Non-finite numbers anywhere in the table (any column).
    pub non_finite: usize,
}

impl Rows {
    /// Reads `table`; `regions` are the names of the spec's pixel rectangles (their
    /// `NAME_mean` and `NAME_rel_variance` columns are read into [`RenderRow::regions`]).
    pub fn read(table: &Table, regions: &[String]) -> Result<Rows, RowsError> {
        let rows = table
            .rows
            .iter()
            .enumerate()
            .map(|(i, r)| read_row(&Cols { row: r, index: i }, regions))
            .collect::<Result<_, _>>()?;
        Ok(Rows {
            rows,
            non_finite: table.non_finite(),
        })
    }

    /// The estimates, in order.
    pub fn estimates(&self) -> impl Iterator<Item = &EstimateRow> {
        self.rows.iter().filter_map(|r| match r {
            ResultRow::Estimate(e) => Some(e),
            ResultRow::Render(_) => None,
        })
    }

    /// The renders, in order.
    pub fn renders(&self) -> impl Iterator<Item = &RenderRow> {
        self.rows.iter().filter_map(|r| match r {
            ResultRow::Render(r) => Some(r),
            ResultRow::Estimate(_) => None,
        })
    }

    /// The distinct sample counts, in first-seen order, as `results.csv` writes them.
    pub fn sample_counts(&self) -> Vec<String> {
        let mut out: Vec<String> = Vec::new();
        for r in &self.rows {
            let t = Value::Num(r.samples() as f64).text();
            if !out.contains(&t) {
                out.push(t);
            }
        }
        out
    }
}

/// The column of region `region`'s `quantity` (`lit_pixels`, `caustic_mean`).
pub fn region_column(region: &str, quantity: RegionColumn) -> String {
    format!("{region}_{}", quantity.suffix())
}

/// The quantities a region of a render has a column for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RegionColumn {
    /// `_pixels`: how many pixels it has.
    Pixels,
    /// `_mean`: mean radiance over it.
    Mean,
    /// `_sample_variance`: mean per-sample variance over it.
    SampleVariance,
    /// `_rel_variance`: sample variance / mean².
    RelVariance,
    /// `_rel_variance_lo`: the interval's low end.
    RelVarianceLo,
    /// `_rel_variance_hi`: the interval's high end.
    RelVarianceHi,
}

impl RegionColumn {
    fn suffix(self) -> &'static str {
        match self {
            RegionColumn::Pixels => "pixels",
            RegionColumn::Mean => "mean",
            RegionColumn::SampleVariance => "sample_variance",
            RegionColumn::RelVariance => "rel_variance",
            RegionColumn::RelVarianceLo => "rel_variance_lo",
            RegionColumn::RelVarianceHi => "rel_variance_hi",
        }
    }
}

/// The `image` of an evaluator's render row (`renders/STEM.png`), if it has one.
pub fn render_image(row: &Row) -> Option<String> {
    row.get(IMAGE).map(Value::text)
}

const IMAGE: &str = "image";

/// One table row, with its index for errors.
struct Cols<'a> {
    row: &'a Row,
    index: usize,
}

impl Cols<'_> {
    fn value(&self, column: &str) -> Option<Value> {
        self.row.get(column).cloned()
    }

    fn text(&self, column: &str) -> Option<String> {
        self.row.get(column).map(Value::text)
    }

    fn required_text(&self, column: &str) -> Result<String, RowsError> {
        self.text(column).ok_or_else(|| RowsError::MissingColumn {
            row: self.index,
            column: column.to_string(),
        })
    }

    fn num(&self, column: &str) -> Result<Option<f64>, RowsError> {
        match self.row.get(column) {
            None => Ok(None),
            Some(Value::Num(x)) => Ok(Some(*x)),
            Some(Value::Text(t)) => Err(RowsError::NotANumber {
                row: self.index,
                column: column.to_string(),
                value: t.clone(),
            }),
        }
    }

    fn count(&self, column: &str) -> Result<Option<u64>, RowsError> {
        match self.num(column)? {
            None => Ok(None),
            Some(x) if x >= 0.0 && x.fract() == 0.0 && x < 2f64.powi(53) => Ok(Some(x as u64)),
            Some(x) => Err(RowsError::NotACount {
                row: self.index,
                column: column.to_string(),
                value: x,
            }),
        }
    }

    fn required_count(&self, column: &str) -> Result<u64, RowsError> {
        self.count(column)?.ok_or_else(|| RowsError::MissingColumn {
            row: self.index,
            column: column.to_string(),
        })
    }

    /// The `;`-separated list column `column` (a single value may have been read back as a
    /// number); empty when absent.
    fn list<T: std::str::FromStr>(&self, column: &str) -> Result<Vec<T>, RowsError> {
        let Some(text) = self.text(column) else {
            return Ok(Vec::new());
        };
        text.split(';')
            .filter(|p| !p.is_empty())
            .map(|p| {
                p.trim().parse::<T>().map_err(|_| RowsError::NotANumber {
                    row: self.index,
                    column: column.to_string(),
                    value: text.clone(),
                })
            })
            .collect()
    }

    /// Two list columns read as pairs: a count and seconds (unequal lengths are an error
    /// of the shorter column).
    fn pairs(&self, counts: &str, seconds: &str) -> Result<Vec<(u64, f64)>, RowsError> {
        let (n, s): (Vec<u64>, Vec<f64>) = (self.list(counts)?, self.list(seconds)?);
        if n.len() != s.len() {
            return Err(RowsError::MissingColumn {
                row: self.index,
                column: if n.len() < s.len() { counts } else { seconds }.to_string(),
            });
        }
        Ok(n.into_iter().zip(s).collect())
    }

    fn verdict(&self) -> Result<Option<Verdict>, RowsError> {
        let Some(t) = self.text("verdict") else {
            return Ok(None);
        };
        [Verdict::Consistent, Verdict::Biased, Verdict::Unreliable]
            .into_iter()
            .find(|v| v.name() == t)
            .map(Some)
            .ok_or(RowsError::UnknownVerdict {
                row: self.index,
                value: t,
            })
    }
}

fn read_row(c: &Cols<'_>, regions: &[String]) -> Result<ResultRow, RowsError> {
    let case = c.required_text("case")?;
    let estimator = c.required_text("estimator")?;
    let samples = c.required_count("samples")?;
    let Some(image) = c.text(IMAGE) else {
        return Ok(ResultRow::Estimate(EstimateRow {
            case,
            estimator,
            samples,
            params: CaseParams {
                a: c.value("a"),
                exponent: c.value("exponent"),
                radius: c.value("radius"),
                center: c.value("center"),
                receiver_normal: c.value("receiver_normal"),
            },
            exact: c.num("exact")?,
            mean: c.num("mean")?,
            rel_error: c.num("rel_error")?,
            z: c.num("z")?,
            verdict: c.verdict()?,
            reasons: c.text("reasons"),
            variance: c.num("variance")?,
            rel_variance: c.num("rel_variance")?,
            theory_rel_variance: c.num("theory_rel_variance")?,
            in_fit: c.text("in_fit").map(|t| t == "true"),
            std_error: c.num("std_error")?,
            seconds: c.num("seconds")?,
            ns_per_sample: c.num("ns_per_sample")?,
            efficiency: c.num("efficiency")?,
            efficiency_lo: c.num("efficiency_ci_lo")?,
            efficiency_hi: c.num("efficiency_ci_hi")?,
        }));
    };
    let pixels = |class: &str| c.count(&region_column(class, RegionColumn::Pixels));
    let shadow = match pixels("lit")? {
        None => None,
        Some(lit) => {
            let need = |class: &str| {
                pixels(class)?.ok_or_else(|| RowsError::MissingColumn {
                    row: c.index,
                    column: region_column(class, RegionColumn::Pixels),
                })
            };
            Some(ShadowPixels {
                lit,
                penumbra: need("penumbra")?,
                umbra: need("umbra")?,
            })
        }
    };
    let regions = regions
        .iter()
        .map(|name| {
            Ok(RectRegion {
                name: name.clone(),
                mean: c.num(&region_column(name, RegionColumn::Mean))?,
                rel_variance: c.num(&region_column(name, RegionColumn::RelVariance))?,
            })
        })
        .collect::<Result<_, RowsError>>()?;
    Ok(ResultRow::Render(RenderRow {
        scene: case,
        integrator: estimator,
        spp: samples,
        view: View {
            light_radius: c.value("light.radius"),
            fov_deg: c.value("camera.fov_deg"),
            look_at: c.value("camera.look_at"),
            width: c.value("camera.width"),
            height: c.value("camera.height"),
        },
        seconds: c.num("seconds")?,
        mean: c.num("mean")?,
        mean_sample_variance: c.num("mean_sample_variance")?,
        image,
        variance_image: c.text("variance_image"),
        shadow,
        regions,
        overrides: {
            let mut o: Vec<(String, String)> = c
                .row
                .columns()
                .filter(|(n, _)| n.contains('.'))
                .map(|(n, v)| (n.clone(), v.text()))
                .collect();
            o.sort();
            o
        },
        pixels: match (c.count("width")?, c.count("height")?) {
            (Some(w), Some(h)) => Some(w * h),
            _ => None,
        },
        pieces: c.pairs("piece_samples", "piece_seconds")?,
        checkpoints: c.pairs("checkpoint_spp", "checkpoint_seconds")?,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(cols: &[(&str, Value)]) -> Row {
        let mut r = Row::default();
        for (k, v) in cols {
            r.set(k, v.clone());
        }
        r
    }

    fn cell(extra: &[(&str, Value)]) -> Row {
        let mut r = row(&[
            ("case", Value::Text("experiments/scenes/shadow.toml".into())),
            ("estimator", Value::Text("mis".into())),
            ("samples", Value::Num(16.0)),
        ]);
        for (k, v) in extra {
            r.set(k, v.clone());
        }
        r
    }

    #[test]
    fn renders_are_the_rows_with_an_image_and_carry_their_regions() {
        let t = Table {
            rows: vec![
                cell(&[
                    ("image", Value::Text("renders/a.png".into())),
                    ("mean_sample_variance", Value::Num(3.2)),
                    ("lit_pixels", Value::Num(10.0)),
                    ("penumbra_pixels", Value::Num(2.0)),
                    ("umbra_pixels", Value::Num(0.0)),
                    ("caustic_mean", Value::Num(0.5)),
                    ("camera.width", Value::Num(64.0)),
                ]),
                cell(&[("verdict", Value::Text("biased".into()))]),
            ],
        };
        let rows = Rows::read(&t, &["caustic".to_string()]).unwrap();
        let r = rows.renders().next().unwrap();
        assert_eq!(r.pixel_variance(), Some(0.2));
        assert_eq!(
            r.shadow,
            Some(ShadowPixels {
                lit: 10,
                penumbra: 2,
                umbra: 0
            })
        );
        assert_eq!(r.regions[0].mean, Some(0.5));
        assert_eq!(r.regions[0].rel_variance, None);
        assert_eq!(r.view.width, Some(Value::Num(64.0)));
        let e = rows.estimates().next().unwrap();
        assert_eq!(e.verdict, Some(Verdict::Biased));
        assert_eq!(rows.sample_counts(), vec!["16".to_string()]);
    }

    #[test]
    fn missing_and_mistyped_columns_are_typed_errors() {
        let read = |r: Row| Rows::read(&Table { rows: vec![r] }, &[]).unwrap_err();
        assert_eq!(
            read(cell(&[
                ("image", Value::Text("x.png".into())),
                ("lit_pixels", Value::Num(1.0)),
                ("umbra_pixels", Value::Num(1.0)),
            ])),
            RowsError::MissingColumn {
                row: 0,
                column: "penumbra_pixels".into()
            }
        );
        assert!(matches!(
            read(cell(&[("mean", Value::Text("high".into()))])),
            RowsError::NotANumber { .. }
        ));
        assert!(matches!(
            read(cell(&[("samples", Value::Num(1.5))])),
            RowsError::NotACount { .. }
        ));
        let e = read(cell(&[("verdict", Value::Text("fine".into()))]));
        assert!(e.to_string().contains("“fine”"), "{e}");
    }
}
