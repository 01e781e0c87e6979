//! A spec read: TOML → the serde format ([`super::file`]) → a validated [`Spec`], each
//! error one line naming its field path and what is allowed.

use super::file::{FigureFile, OneOrMany, ParamFile, SpecFile, SweepFile};
use super::spacing::{lin_space, log_space};
use super::{CellKind, Figure, MAX_CELLS, MAX_SWEEP_POINTS, NamedRegion, Spec, Sweep, SweptParam};
use crate::ParamError;
use crate::error::serde_prose::{Complaint, complaint, join, text_place};
use crate::experiment::param_value::ParamValue;
use crate::experiment::theory::Theory;
use crate::points::PointSet;

impl Spec {
    /// Parses and validates a spec; errors are one line naming the field path.
    pub fn from_toml_str(text: &str) -> Result<Spec, ParamError> {
        let file: SpecFile = toml::from_str(text).map_err(|e| toml_error(text, &e))?;
        validate(file)
    }

    /// Reads, parses and validates the spec at `path`.
    pub fn from_path(path: &std::path::Path) -> Result<Spec, ParamError> {
        let text = std::fs::read_to_string(path).map_err(|e| {
            ParamError::new(
                path.display().to_string(),
                "a readable TOML file",
                e.to_string(),
            )
        })?;
        Spec::from_toml_str(&text)
    }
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
                        let names: Vec<&str> = PointSet::ALL.iter().map(|p| p.name()).collect();
                        ParamError::new(
                            format!("points[{i}]"),
                            format!("one of: {}", names.join(", ")),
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
                Ok(NamedRegion { name, rect })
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
fn param_values(p: ParamFile) -> Result<Vec<ParamValue>, ParamError> {
    let check_num = |name: &str, s: &ParamValue| match s {
        ParamValue::Num(x) if !x.is_finite() => Err(ParamError::new(name, "a finite number", x)),
        _ => Ok(()),
    };
    match p {
        ParamFile::One(s) => {
            let s = ParamValue::from(s);
            check_num("value", &s)?;
            Ok(vec![s])
        }
        ParamFile::Many(v) => {
            if v.is_empty() {
                return Err(ParamError::new("values", "a non-empty list", "[]"));
            }
            let v: Vec<ParamValue> = v.into_iter().map(ParamValue::from).collect();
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
                .map(ParamValue::Num)
                .collect())
        }
        ParamFile::Lin(l) => {
            crate::error::finite("from", l.from)?;
            crate::error::finite("to", l.to)?;
            check_points(l.points)?;
            Ok(lin_space(l.from, l.to, l.points as usize)
                .into_iter()
                .map(ParamValue::Num)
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
    let theory =
        match &g.theory {
            None => None,
            Some(t) => Some(Theory::from_name(t).ok_or_else(|| {
                ParamError::new("theory", format!("one of: {}", Theory::names()), t)
            })?),
        };
    for (key, v) in [("fit_x_min", g.fit_x_min), ("fit_x_max", g.fit_x_max)] {
        if let Some(v) = v {
            crate::error::finite(key, v)?;
        }
    }
    if !g.fit_regimes.is_empty() && (g.fit_x_min.is_some() || g.fit_x_max.is_some()) {
        return Err(ParamError::new(
            "fit_regimes",
            "either fit_regimes or fit_x_min/fit_x_max, not both",
            "both",
        ));
    }
    let mut fit_regimes = Vec::new();
    for (i, r) in g.fit_regimes.into_iter().enumerate() {
        let at = |e: ParamError| e.within(&format!("fit_regimes[{i}]."));
        for (key, v) in [("x_min", r.x_min), ("x_max", r.x_max)] {
            if let Some(v) = v {
                crate::error::finite(key, v).map_err(at)?;
            }
        }
        if r.name.trim().is_empty() {
            return Err(at(ParamError::new("name", "a non-empty text", "\"\"")));
        }
        fit_regimes.push(super::Regime {
            name: r.name,
            x_min: r.x_min,
            x_max: r.x_max,
        });
    }
    Ok(Figure {
        fit_regimes,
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
        theory,
        fit: g.fit,
        filter: g
            .filter
            .into_iter()
            .map(|(k, v)| (k, ParamValue::from(v).to_string()))
            .collect(),
    })
}

/// Turns a TOML/serde error into one line: the field path (from the error's position in
/// the text: the enclosing `[table]` or `[[array]]` header and the key on that line) and
/// serde's message.
fn toml_error(text: &str, e: &toml::de::Error) -> ParamError {
    let message = e.message().replace('\n', " ");
    let said = complaint(&message);
    let (allowed, got) = match &said {
        Complaint::NoVariant(t) if t == "ParamFile" => (
            "a number, a text, a list, { log_from, log_to, points } or { from, to, points }",
            "something else".to_string(),
        ),
        Complaint::NoVariant(t) if t == "OneOrMany" => (
            "a value or a list of values of the documented type",
            "something else".to_string(),
        ),
        Complaint::NoVariant(t) if t == "ScalarFile" => {
            ("a number or a text", "something else".to_string())
        }
        _ => ("of the documented form (docs/experiments.md)", message),
    };
    let Some(place) = text_place(text, e) else {
        return ParamError::new("spec", allowed, got);
    };
    if let Complaint::Missing(field) = said {
        return ParamError::new(
            join(&place.header, &field),
            "given (docs/experiments.md)",
            "nothing",
        );
    }
    let mut path = join(&place.header, &place.key);
    if path.is_empty() {
        path = "spec".to_string();
    }
    ParamError::new(format!("{path} (line {})", place.line), allowed, got)
}

/// Refuses a figure naming a column the spec's results cannot have
/// ([`crate::experiment::columns::Shape`]): its `x`, its `y` (`sq_error` for `rmse`/`rel_rmse`), its
/// `group` and `filter` columns. `figure[2].y: must be a column of results.csv (see
/// docs/experiments.md), got "varaince"`.
fn check_figure_columns(spec: &Spec) -> Result<(), ParamError> {
    let shape = crate::experiment::columns::Shape {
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
