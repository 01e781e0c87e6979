//! Experiment specs: TOML → typed, validated, with one-line errors naming the field path.
//!
//! The format is documented in `docs/experiments.md`. Structure is checked by serde with
//! `deny_unknown_fields` (an unknown key is an error); values are then validated here, each
//! error naming its field path (`sweep[1].params.radius.points`) and what is allowed.
//!
//! # Example
//!
//! ```
//! use mclab::experiment::spec::Spec;
//! let spec = Spec::from_toml_str(r#"
//!     name = "demo"
//!     title = "A demo"
//!     question = "Does it run?"
//!     seed = 1
//!     [[sweep]]
//!     case = "disk"
//!     estimators = ["light-area"]
//!     samples = [1000, 10000]
//!     params = { radius = { log_from = 0.01, log_to = 1.0, points = 3 } }
//! "#).unwrap();
//! assert_eq!(spec.sweeps[0].params[0].values.len(), 3);
//! ```

use crate::ParamError;
use crate::points::PointSet;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::fmt;

/// One parameter value: a number or a text (vectors are texts: `"0,0,1"`).
#[derive(Debug, Clone, PartialEq)]
pub enum Scalar {
    /// A number.
    Num(f64),
    /// A text, passed through as written.
    Text(String),
}

impl fmt::Display for Scalar {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Scalar::Num(x) => write!(f, "{x}"),
            Scalar::Text(s) => f.write_str(s),
        }
    }
}

impl Scalar {
    /// The number, if this is one.
    pub fn as_f64(&self) -> Option<f64> {
        match self {
            Scalar::Num(x) => Some(*x),
            Scalar::Text(s) => s.trim().parse().ok(),
        }
    }
}

/// What a sweep's cells evaluate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum CellKind {
    /// An estimate of an analytic case (`mclab estimate`).
    Estimate,
    /// A render of a scene (`mclab render`).
    Render,
}

impl CellKind {
    /// The spec's name for the kind.
    pub fn name(self) -> &'static str {
        match self {
            CellKind::Estimate => "estimate",
            CellKind::Render => "render",
        }
    }
}

/// A swept (or fixed) parameter: its name and the values it takes, in order.
#[derive(Debug, Clone, PartialEq)]
pub struct SweptParam {
    /// The name (`radius`, or a scene path such as `light.radius` for renders).
    pub name: String,
    /// The values, in sweep order (one value for a fixed parameter).
    pub values: Vec<Scalar>,
}

/// A named pixel rectangle of a render: `x0,y0` inclusive, `x1,y1` exclusive, y down.
#[derive(Debug, Clone, PartialEq)]
pub struct Region {
    /// The region's name (`lit`, `penumbra`).
    pub name: String,
    /// `[x0, y0, x1, y1]`.
    pub rect: [u32; 4],
}

/// One sweep: a case (or scene), its parameters, and the methods, point sets and sizes.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    /// Estimate or render.
    pub kind: CellKind,
    /// The case name (estimates) or the scene path (renders).
    pub case: String,
    /// Parameters in name order; the grid is their Cartesian product.
    pub params: Vec<SweptParam>,
    /// Estimator names (or integrator names for renders); `["all"]` means every one.
    pub estimators: Vec<String>,
    /// Point sets (estimates only; renders use `independent`).
    pub points: Vec<PointSet>,
    /// Sample counts (samples per pixel for renders).
    pub samples: Vec<u64>,
    /// Pixel regions whose statistics a render reports (renders only).
    pub regions: Vec<Region>,
}

/// A figure to draw from the results.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// File stem of the SVG (`variance` → `variance.svg`).
    pub name: String,
    /// The figure's title.
    pub title: String,
    /// The x column.
    pub x: String,
    /// The y column (`rmse` aggregates `sq_error` over repetitions).
    pub y: String,
    /// Axis labels with units (default: the column names).
    pub x_label: String,
    /// See `x_label`.
    pub y_label: String,
    /// Logarithmic x axis.
    pub x_log: bool,
    /// Logarithmic y axis.
    pub y_log: bool,
    /// Columns whose values split the rows into curves.
    pub group: Vec<String>,
    /// Draw `{y}_lo`–`{y}_hi` error bars where those columns exist.
    pub error_bars: bool,
    /// A named theory curve (see `experiment::theory`).
    pub theory: Option<String>,
    /// Fit `y = C·x^slope` per curve and print the slope with its 95 % interval.
    pub fit: bool,
    /// Keep only rows whose column equals the value (`case = "disk"`).
    pub filter: Vec<(String, String)>,
    /// Fit only points with `fit_x_min ≤ x ≤ fit_x_max` (the asymptotic regime).
    pub fit_x_min: Option<f64>,
    /// See `fit_x_min`.
    pub fit_x_max: Option<f64>,
}

/// A validated experiment spec.
#[derive(Debug, Clone, PartialEq)]
pub struct Spec {
    /// Short name: the output folder (`reports/NAME/`).
    pub name: String,
    /// Human title.
    pub title: String,
    /// The question the experiment answers.
    pub question: String,
    /// The run's seed; each cell's seed derives from it and the cell index.
    pub seed: u64,
    /// Independent repetitions of every cell.
    pub repetitions: u64,
    /// Run cells in parallel (set `false` where cells are timed against each other).
    pub parallel: bool,
    /// The sweeps, whose grids are concatenated in order.
    pub sweeps: Vec<Sweep>,
    /// The figures to draw.
    pub figures: Vec<Figure>,
}

// ---- the file format (serde) ----

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SpecFile {
    name: String,
    title: String,
    question: String,
    seed: u64,
    #[serde(default)]
    repetitions: Option<u64>,
    #[serde(default)]
    parallel: Option<bool>,
    sweep: Vec<SweepFile>,
    #[serde(default)]
    figure: Vec<FigureFile>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SweepFile {
    #[serde(default)]
    kind: Option<String>,
    #[serde(default)]
    case: Option<String>,
    #[serde(default)]
    scene: Option<String>,
    #[serde(default)]
    params: BTreeMap<String, ParamFile>,
    #[serde(default)]
    estimators: Option<OneOrMany<String>>,
    #[serde(default)]
    integrators: Option<OneOrMany<String>>,
    #[serde(default)]
    points: Option<OneOrMany<String>>,
    #[serde(default)]
    samples: Option<OneOrMany<u64>>,
    #[serde(default)]
    spp: Option<OneOrMany<u64>>,
    #[serde(default)]
    regions: BTreeMap<String, [u32; 4]>,
}

#[derive(Deserialize)]
#[serde(untagged)]
enum OneOrMany<T> {
    One(T),
    Many(Vec<T>),
}

impl<T> OneOrMany<T> {
    fn into_vec(self) -> Vec<T> {
        match self {
            OneOrMany::One(x) => vec![x],
            OneOrMany::Many(v) => v,
        }
    }
}

#[derive(Deserialize)]
#[serde(untagged)]
enum ScalarFile {
    Int(i64),
    Float(f64),
    Text(String),
}

impl From<ScalarFile> for Scalar {
    fn from(s: ScalarFile) -> Self {
        match s {
            ScalarFile::Int(i) => Scalar::Num(i as f64),
            ScalarFile::Float(x) => Scalar::Num(x),
            ScalarFile::Text(t) => Scalar::Text(t),
        }
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LogSweep {
    log_from: f64,
    log_to: f64,
    points: u64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LinSweep {
    from: f64,
    to: f64,
    points: u64,
}

#[derive(Deserialize)]
#[serde(untagged)]
enum ParamFile {
    One(ScalarFile),
    Many(Vec<ScalarFile>),
    Log(LogSweep),
    Lin(LinSweep),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FigureFile {
    name: String,
    #[serde(default)]
    title: Option<String>,
    x: String,
    y: String,
    #[serde(default)]
    x_label: Option<String>,
    #[serde(default)]
    y_label: Option<String>,
    #[serde(default)]
    x_log: bool,
    #[serde(default)]
    y_log: bool,
    #[serde(default)]
    group: Option<OneOrMany<String>>,
    #[serde(default)]
    error_bars: bool,
    #[serde(default)]
    theory: Option<String>,
    #[serde(default)]
    fit: bool,
    #[serde(default)]
    filter: BTreeMap<String, ScalarFile>,
    #[serde(default)]
    fit_x_min: Option<f64>,
    #[serde(default)]
    fit_x_max: Option<f64>,
}

/// The most cells one spec may expand to (a guard against typos such as `points = 1e6`).
pub const MAX_CELLS: u64 = 1_000_000;

/// The most values one log or linear sweep may have.
pub const MAX_SWEEP_POINTS: u64 = 10_000;

impl Spec {
    /// Parses and validates a spec; errors are one line naming the field path.
    pub fn from_toml_str(text: &str) -> Result<Spec, ParamError> {
        let file: SpecFile = toml::from_str(text).map_err(|e| toml_error(text, &e))?;
        Spec::validate(file)
    }

    /// Reads, parses and validates the spec at `path`.
    pub fn from_path(path: &std::path::Path) -> Result<Spec, ParamError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| ParamError::new(path.display().to_string(), "a readable TOML file", e))?;
        Spec::from_toml_str(&text)
    }

    /// The number of cells the spec expands to.
    pub fn cell_count(&self) -> u64 {
        self.sweeps
            .iter()
            .map(|s| sweep_cells(s).saturating_mul(self.repetitions))
            .fold(0u64, |a, b| a.saturating_add(b))
    }

    fn validate(f: SpecFile) -> Result<Spec, ParamError> {
        if !is_name(&f.name) {
            return Err(ParamError::new(
                "name",
                "a non-empty name of lowercase letters, digits and '-'",
                format!("{:?}", f.name),
            ));
        }
        let repetitions = f.repetitions.unwrap_or(1);
        if repetitions == 0 {
            return Err(ParamError::new("repetitions", ">= 1", 0));
        }
        if f.sweep.is_empty() {
            return Err(ParamError::new("sweep", "at least one [[sweep]]", "none"));
        }
        let sweeps = f
            .sweep
            .into_iter()
            .enumerate()
            .map(|(i, s)| validate_sweep(s).map_err(|e| e.within(&format!("sweep[{i}]."))))
            .collect::<Result<Vec<_>, _>>()?;
        let figures = f
            .figure
            .into_iter()
            .enumerate()
            .map(|(i, g)| validate_figure(g).map_err(|e| e.within(&format!("figure[{i}]."))))
            .collect::<Result<Vec<_>, _>>()?;
        for (i, g) in figures.iter().enumerate() {
            if figures[..i].iter().any(|h| h.name == g.name) {
                return Err(ParamError::new(
                    format!("figure[{i}].name"),
                    "unique among the figures",
                    &g.name,
                ));
            }
        }
        let spec = Spec {
            name: f.name,
            title: f.title,
            question: f.question,
            seed: f.seed,
            repetitions,
            parallel: f.parallel.unwrap_or(true),
            sweeps,
            figures,
        };
        check_figure_columns(&spec)?;
        let n = spec.cell_count();
        if n > MAX_CELLS {
            return Err(ParamError::new(
                "sweep",
                format!("at most {MAX_CELLS} cells in all"),
                format!("{n} cells"),
            ));
        }
        Ok(spec)
    }
}

/// Refuses a figure naming a column the spec's results cannot have
/// ([`super::columns::Shape`]): its `x`, its `y` (`sq_error` for `rmse`/`rel_rmse`), its
/// `group` and `filter` columns. `figure[2].y: must be a column of results.csv (see
/// docs/experiments.md), got "varaince"`.
fn check_figure_columns(spec: &Spec) -> Result<(), ParamError> {
    let shape = super::columns::Shape {
        params: spec
            .sweeps
            .iter()
            .flat_map(|s| s.params.iter().map(|p| p.name.as_str()))
            .collect(),
        regions: spec
            .sweeps
            .iter()
            .flat_map(|s| s.regions.iter().map(|r| r.name.as_str()))
            .collect(),
        estimates: spec.sweeps.iter().any(|s| s.kind == CellKind::Estimate),
        renders: spec.sweeps.iter().any(|s| s.kind == CellKind::Render),
    };
    for (i, g) in spec.figures.iter().enumerate() {
        let y = match g.y.as_str() {
            "rmse" | "rel_rmse" => "sq_error",
            y => y,
        };
        let mut named = vec![("x".to_string(), g.x.as_str()), ("y".to_string(), y)];
        named.extend(
            g.group
                .iter()
                .enumerate()
                .map(|(k, c)| (format!("group[{k}]"), c.as_str())),
        );
        named.extend(
            g.filter
                .iter()
                .map(|(c, _)| (format!("filter.{c}"), c.as_str())),
        );
        for (key, column) in named {
            if !shape.has(column) {
                return Err(ParamError::new(
                    format!("figure[{i}] ({}).{key}", g.name),
                    "a column of results.csv (see docs/experiments.md)",
                    format!("{column:?}"),
                ));
            }
        }
    }
    Ok(())
}

fn sweep_cells(s: &Sweep) -> u64 {
    let params = s
        .params
        .iter()
        .map(|p| p.values.len() as u64)
        .fold(1u64, |a, b| a.saturating_mul(b));
    params
        .saturating_mul(s.estimators.len() as u64)
        .saturating_mul(s.points.len() as u64)
        .saturating_mul(s.samples.len() as u64)
}

fn is_name(s: &str) -> bool {
    !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-' || c == '_')
}

fn validate_sweep(s: SweepFile) -> Result<Sweep, ParamError> {
    let kind = match s.kind.as_deref().unwrap_or("estimate") {
        "estimate" => CellKind::Estimate,
        "render" => CellKind::Render,
        other => return Err(ParamError::new("kind", "one of: estimate, render", other)),
    };
    let (case, methods, sizes, method_key, size_key) = match kind {
        CellKind::Estimate => {
            for (given, key) in [
                (s.scene.is_some(), "scene"),
                (s.integrators.is_some(), "integrators"),
                (s.spp.is_some(), "spp"),
                (!s.regions.is_empty(), "regions"),
            ] {
                if given {
                    return Err(ParamError::new(
                        key,
                        "absent in an estimate sweep",
                        "a value",
                    ));
                }
            }
            let case = s
                .case
                .ok_or_else(|| ParamError::new("case", "a case name", "nothing"))?;
            (case, s.estimators, s.samples, "estimators", "samples")
        }
        CellKind::Render => {
            for (given, key) in [
                (s.case.is_some(), "case"),
                (s.estimators.is_some(), "estimators"),
                (s.samples.is_some(), "samples"),
                (s.points.is_some(), "points"),
            ] {
                if given {
                    return Err(ParamError::new(key, "absent in a render sweep", "a value"));
                }
            }
            let scene = s
                .scene
                .ok_or_else(|| ParamError::new("scene", "a scene file path", "nothing"))?;
            (scene, s.integrators, s.spp, "integrators", "spp")
        }
    };
    if case.trim().is_empty() {
        return Err(ParamError::new(
            if kind == CellKind::Render {
                "scene"
            } else {
                "case"
            },
            "a non-empty name",
            "\"\"",
        ));
    }
    let estimators = methods.map(OneOrMany::into_vec).ok_or_else(|| {
        ParamError::new(method_key, "a name, a list of names, or \"all\"", "nothing")
    })?;
    if estimators.is_empty() {
        return Err(ParamError::new(method_key, "a non-empty list", "[]"));
    }
    for (i, e) in estimators.iter().enumerate() {
        if e.trim().is_empty() || (e == "all" && estimators.len() > 1) {
            return Err(ParamError::new(
                format!("{method_key}[{i}]"),
                "a non-empty name (\"all\" only on its own)",
                format!("{e:?}"),
            ));
        }
    }
    let points = match s.points {
        None => vec![PointSet::Independent],
        Some(p) => {
            let names = p.into_vec();
            if names.is_empty() {
                return Err(ParamError::new("points", "a non-empty list", "[]"));
            }
            names
                .iter()
                .enumerate()
                .map(|(i, n)| {
                    PointSet::from_name(n).ok_or_else(|| {
                        ParamError::new(
                            format!("points[{i}]"),
                            "one of: independent, stratified, sobol",
                            n,
                        )
                    })
                })
                .collect::<Result<Vec<_>, _>>()?
        }
    };
    let samples = sizes
        .map(OneOrMany::into_vec)
        .ok_or_else(|| ParamError::new(size_key, "a count >= 1 or a list of counts", "nothing"))?;
    if samples.is_empty() {
        return Err(ParamError::new(size_key, "a non-empty list", "[]"));
    }
    for (i, &n) in samples.iter().enumerate() {
        if n == 0 {
            return Err(ParamError::new(format!("{size_key}[{i}]"), ">= 1", 0));
        }
    }
    let params = s
        .params
        .into_iter()
        .map(|(name, p)| {
            let values = param_values(p).map_err(|e| e.within(&format!("params.{name}.")))?;
            Ok(SweptParam { name, values })
        })
        .collect::<Result<Vec<_>, ParamError>>()?;
    let regions = s
        .regions
        .into_iter()
        .map(|(name, rect)| {
            if rect[0] >= rect[2] || rect[1] >= rect[3] {
                Err(ParamError::new(
                    format!("regions.{name}"),
                    "[x0, y0, x1, y1] with x0 < x1 and y0 < y1",
                    format!("{rect:?}"),
                ))
            } else {
                Ok(Region { name, rect })
            }
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Sweep {
        kind,
        case,
        params,
        estimators,
        points,
        samples,
        regions,
    })
}

/// The values of a parameter sweep; errors name the sub-field (`log_from`, `points`).
fn param_values(p: ParamFile) -> Result<Vec<Scalar>, ParamError> {
    let check_num = |name: &str, s: &Scalar| match s {
        Scalar::Num(x) if !x.is_finite() => Err(ParamError::new(name, "a finite number", x)),
        _ => Ok(()),
    };
    match p {
        ParamFile::One(s) => {
            let s = Scalar::from(s);
            check_num("value", &s)?;
            Ok(vec![s])
        }
        ParamFile::Many(v) => {
            if v.is_empty() {
                return Err(ParamError::new("values", "a non-empty list", "[]"));
            }
            let v: Vec<Scalar> = v.into_iter().map(Scalar::from).collect();
            for (i, s) in v.iter().enumerate() {
                check_num(&format!("[{i}]"), s)?;
            }
            Ok(v)
        }
        ParamFile::Log(l) => {
            crate::error::positive("log_from", l.log_from)?;
            crate::error::positive("log_to", l.log_to)?;
            check_points(l.points)?;
            Ok(log_space(l.log_from, l.log_to, l.points as usize)
                .into_iter()
                .map(Scalar::Num)
                .collect())
        }
        ParamFile::Lin(l) => {
            crate::error::finite("from", l.from)?;
            crate::error::finite("to", l.to)?;
            check_points(l.points)?;
            Ok(lin_space(l.from, l.to, l.points as usize)
                .into_iter()
                .map(Scalar::Num)
                .collect())
        }
    }
}

fn check_points(points: u64) -> Result<(), ParamError> {
    if (1..=MAX_SWEEP_POINTS).contains(&points) {
        Ok(())
    } else {
        Err(ParamError::new(
            "points",
            format!("in [1, {MAX_SWEEP_POINTS}]"),
            points,
        ))
    }
}

/// `points` values from `from` to `to` (both included), equally spaced in `ln x`; the ends
/// are exact.
pub fn log_space(from: f64, to: f64, points: usize) -> Vec<f64> {
    if points == 1 {
        return vec![from];
    }
    let (a, b) = (from.ln(), to.ln());
    (0..points)
        .map(|i| match i {
            0 => from,
            i if i + 1 == points => to,
            i => (a + (b - a) * i as f64 / (points - 1) as f64).exp(),
        })
        .collect()
}

/// `points` values from `from` to `to` (both included), equally spaced; the ends are exact.
pub fn lin_space(from: f64, to: f64, points: usize) -> Vec<f64> {
    if points == 1 {
        return vec![from];
    }
    (0..points)
        .map(|i| match i {
            0 => from,
            i if i + 1 == points => to,
            i => crate::math::lerp(i as f64 / (points - 1) as f64, from, to),
        })
        .collect()
}

fn validate_figure(g: FigureFile) -> Result<Figure, ParamError> {
    if !is_name(&g.name) {
        return Err(ParamError::new(
            "name",
            "a file stem of lowercase letters, digits and '-'",
            format!("{:?}", g.name),
        ));
    }
    for (key, v) in [("x", &g.x), ("y", &g.y)] {
        if v.trim().is_empty() {
            return Err(ParamError::new(key, "a column name", "\"\""));
        }
    }
    if let Some(t) = &g.theory
        && !super::theory::NAMES.contains(&t.as_str())
    {
        return Err(ParamError::new(
            "theory",
            format!("one of: {}", super::theory::NAMES.join(", ")),
            t,
        ));
    }
    for (key, v) in [("fit_x_min", g.fit_x_min), ("fit_x_max", g.fit_x_max)] {
        if let Some(v) = v {
            crate::error::finite(key, v)?;
        }
    }
    Ok(Figure {
        fit_x_min: g.fit_x_min,
        fit_x_max: g.fit_x_max,
        title: g.title.unwrap_or_else(|| format!("{} vs {}", g.y, g.x)),
        x_label: g.x_label.unwrap_or_else(|| g.x.clone()),
        y_label: g.y_label.unwrap_or_else(|| g.y.clone()),
        name: g.name,
        x: g.x,
        y: g.y,
        x_log: g.x_log,
        y_log: g.y_log,
        group: g
            .group
            .map(OneOrMany::into_vec)
            .unwrap_or_else(|| vec!["estimator".to_string()]),
        error_bars: g.error_bars,
        theory: g.theory,
        fit: g.fit,
        filter: g
            .filter
            .into_iter()
            .map(|(k, v)| (k, Scalar::from(v).to_string()))
            .collect(),
    })
}

/// Turns a TOML/serde error into one line: the field path (from the error's position in
/// the text: the enclosing `[table]` or `[[array]]` header and the key on that line) and
/// serde's message.
fn toml_error(text: &str, e: &toml::de::Error) -> ParamError {
    let mut message = e.message().replace('\n', " ");
    let mut allowed = "of the documented form (docs/experiments.md)";
    if message.contains("untagged enum ParamFile") {
        allowed = "a number, a text, a list, { log_from, log_to, points } or { from, to, points }";
        message = "something else".to_string();
    } else if message.contains("untagged enum OneOrMany") {
        allowed = "a value or a list of values of the documented type";
        message = "something else".to_string();
    } else if message.contains("untagged enum ScalarFile") {
        allowed = "a number or a text";
        message = "something else".to_string();
    }
    let Some(span) = e.span() else {
        return ParamError::new("spec", allowed, message);
    };
    let upto = &text[..span.start.min(text.len())];
    let line_no = upto.matches('\n').count() + 1;
    let line_start = upto.rfind('\n').map_or(0, |i| i + 1);
    let line_end = text[line_start..]
        .find('\n')
        .map_or(text.len(), |i| line_start + i);
    let line = &text[line_start..line_end];
    // The enclosing header, counting repeated array-of-tables headers.
    // A missing field is reported at its table, whose header may be the span's own line.
    let missing = message
        .strip_prefix("missing field `")
        .and_then(|r| r.strip_suffix('`'))
        .map(str::to_string);
    let scanned = if missing.is_some() {
        line_end
    } else {
        line_start
    };
    let mut header = String::new();
    let mut counts: BTreeMap<String, usize> = BTreeMap::new();
    for l in text[..scanned].lines() {
        let t = l.trim();
        if let Some(h) = t.strip_prefix("[[").and_then(|r| r.split("]]").next()) {
            let h = h.trim().to_string();
            let c = counts.entry(h.clone()).or_insert(0);
            header = format!("{h}[{c}]");
            *c += 1;
        } else if let Some(h) = t.strip_prefix('[').and_then(|r| r.split(']').next()) {
            header = h.trim().to_string();
        }
    }
    if let Some(field) = missing {
        let path = if header.is_empty() {
            field
        } else {
            format!("{header}.{field}")
        };
        return ParamError::new(path, "given (docs/experiments.md)", "nothing");
    }
    let key = line
        .split_once('=')
        .map(|(k, _)| k.trim().to_string())
        .filter(|k| !k.starts_with('['))
        .unwrap_or_default();
    let mut path = match (header.is_empty(), key.is_empty()) {
        (true, true) => String::new(),
        (true, false) => key,
        (false, true) => header,
        (false, false) => format!("{header}.{key}"),
    };
    if path.is_empty() {
        path = "spec".to_string();
    }
    ParamError::new(format!("{path} (line {line_no})"), allowed, message)
}

#[cfg(test)]
mod tests {
    use super::*;

    const MINIMAL: &str = r#"
        name = "t"
        title = "T"
        question = "Q?"
        seed = 7
        [[sweep]]
        case = "power"
        estimators = "all"
        samples = 100
    "#;

    #[test]
    fn minimal_spec_has_defaults() {
        let s = Spec::from_toml_str(MINIMAL).unwrap();
        assert_eq!(s.repetitions, 1);
        assert!(s.parallel);
        assert_eq!(s.sweeps[0].points, vec![PointSet::Independent]);
        assert_eq!(s.sweeps[0].estimators, vec!["all".to_string()]);
        assert_eq!(s.cell_count(), 1);
    }

    #[test]
    fn log_space_ends_are_exact_and_ratios_equal() {
        let v = log_space(1e-4, 10.0, 11);
        assert_eq!(v[0], 1e-4);
        assert_eq!(v[10], 10.0);
        for w in v.windows(2) {
            assert!((w[1] / w[0] / 10f64.powf(0.5) - 1.0).abs() < 1e-12);
        }
        assert_eq!(lin_space(0.0, 1.0, 3), vec![0.0, 0.5, 1.0]);
    }

    #[test]
    fn unknown_key_names_its_path_on_one_line() {
        let text = MINIMAL.replace("samples = 100", "samples = 100\n        sampels = 3");
        let e = Spec::from_toml_str(&text).unwrap_err().to_string();
        assert!(e.starts_with("sweep[0].sampels (line"), "{e}");
        assert!(!e.contains('\n'));
    }

    #[test]
    fn bad_log_sweep_names_the_sub_field() {
        let text = MINIMAL.replace(
            "samples = 100",
            "samples = 100\n        params = { a = { log_from = -1, log_to = 2, points = 3 } }",
        );
        let e = Spec::from_toml_str(&text).unwrap_err().to_string();
        assert_eq!(
            e,
            "sweep[0].params.a.log_from: must be finite and > 0, got -1"
        );
    }
}
