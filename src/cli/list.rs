//! `mclab list [--json]`: warps, cases, estimators, point sets and integrators, with their
//! parameters and valid ranges.

use super::CliError;
use crate::catalog::param::ParamSpec;
use crate::catalog::warps::WARPS;
use crate::points::PointSet;
use serde_json::{Value, json};

/// The catalog as one JSON object.
pub fn catalog_json() -> Value {
    let warps: Vec<Value> = WARPS
        .iter()
        .map(|w| {
            json!({
                "name": w.name,
                "summary": w.summary,
                "measure": w.measure.name(),
                "csv_columns": w.output.csv_header(),
                "params": w.params.iter().map(|p| p.spec()).collect::<Vec<ParamSpec>>(),
            })
        })
        .collect();
    let point_sets: Vec<Value> = PointSet::ALL
        .iter()
        .map(|p| json!({ "name": p.name() }))
        .collect();
    let cases: Vec<Value> = crate::catalog::cases::CASES
        .iter()
        .map(|c| {
            let params: Vec<ParamSpec> = c.params.iter().map(|p| p.spec()).collect();
            json!({ "name": c.name, "summary": c.summary, "params": params })
        })
        .collect();
    let estimators: Vec<Value> = crate::catalog::estimators::ESTIMATORS
        .iter()
        .map(|e| {
            let params: Vec<ParamSpec> = e.params.iter().map(|p| p.spec()).collect();
            let cases = e.cases_text();
            let mut v = json!({
                "name": e.name,
                "summary": format!("{} [cases: {cases}]", e.summary),
                "cases": cases,
            });
            if !params.is_empty() {
                v["params"] = json!(params);
            }
            v
        })
        .collect();
    let integrators: Vec<Value> = crate::tracer::integrator::IntegratorKind::ALL
        .iter()
        .map(|k| json!({ "name": k.name() }))
        .collect();
    json!({ "warps": warps, "cases": cases, "estimators": estimators, "point_sets": point_sets, "integrators": integrators })
}

/// Runs `mclab list`.
pub fn run(json: bool) -> Result<(), CliError> {
    let catalog = catalog_json();
    if json {
        outln!("{catalog}");
        return Ok(());
    }
    for (section, items) in catalog.as_object().into_iter().flatten() {
        outln!("{}:", section.replace('_', " "));
        for item in items.as_array().into_iter().flatten() {
            let name = item["name"].as_str().unwrap_or_default();
            let summary = item
                .get("summary")
                .and_then(Value::as_str)
                .unwrap_or_default();
            let measure = item
                .get("measure")
                .and_then(Value::as_str)
                .map(|m| format!(" [{m}]"))
                .unwrap_or_default();
            outln!("  {name:<28} {summary}{measure}");
            for p in item
                .get("params")
                .and_then(Value::as_array)
                .into_iter()
                .flatten()
            {
                outln!(
                    "  {:<30} --param {}=… (default {}; {})",
                    "",
                    p["name"].as_str().unwrap_or_default(),
                    p["default"].as_str().unwrap_or_default(),
                    p["allowed"].as_str().unwrap_or_default()
                );
            }
        }
    }
    Ok(())
}
