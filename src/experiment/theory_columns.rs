//! The theory columns of `results.csv` (contract): `theory_variance` and
//! `theory_rel_variance` of every estimate row whose estimator has an exact variance on its
//! case ([`super::theory::rel_variance`]).

use super::param_value::ParamValue;
use super::results::{Row, Table, Value};
use super::spec::{CellKind, Spec};
use super::theory::rel_variance;

/// The case parameters of an estimate row: the sweep's parameter names, with the row's
/// values (numbers where the row holds numbers).
pub fn row_params(spec: &Spec, row: &Row) -> Option<Vec<(String, ParamValue)>> {
    let sweep = spec.sweeps.get(row.num("sweep")? as usize)?;
    Some(
        sweep
            .params
            .iter()
            .filter_map(|p| {
                let v = row.get(&p.name)?;
                Some((
                    p.name.clone(),
                    match v.as_f64() {
                        Some(x) => ParamValue::Num(x),
                        None => ParamValue::Text(v.text()),
                    },
                ))
            })
            .collect(),
    )
}

/// Adds `theory_variance` and `theory_rel_variance` (contract columns of `results.csv`) to
/// every estimate row whose estimator has an exact variance on its case ([`rel_variance`]):
/// `theory_variance = theory_rel_variance · exact²` (`inf` for an infinite variance). Rows
/// without one get no value (an empty CSV field). Theory is computed once per distinct
/// case, parameters and estimator.
pub fn annotate(spec: &Spec, table: &mut Table) {
    let mut cache: Vec<(String, Option<f64>)> = Vec::new();
    for row in &mut table.rows {
        if spec
            .sweeps
            .get(row.num("sweep").unwrap_or(f64::NAN) as usize)
            .is_none_or(|s| s.kind != CellKind::Estimate)
        {
            continue;
        }
        let (Some(exact), Some(params)) = (row.num("exact"), row_params(spec, row)) else {
            continue;
        };
        let (case, estimator) = (row.text("case"), row.text("estimator"));
        let key = format!("{case}|{estimator}|{params:?}");
        let rel = match cache.iter().find(|(k, _)| *k == key) {
            Some((_, v)) => *v,
            None => {
                let v = rel_variance(&case, &params, &estimator);
                cache.push((key, v));
                v
            }
        };
        if let Some(rel) = rel {
            row.set("theory_rel_variance", Value::Num(rel));
            row.set("theory_variance", Value::Num(rel * exact * exact));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Estimate rows get both columns (the variance scaled by `exact²`), render rows and
    /// estimators without theory get none.
    #[test]
    fn estimate_rows_get_theory_and_others_do_not() {
        let spec = Spec::from_toml_str(
            "name = \"t\"\ntitle = \"T\"\nquestion = \"?\"\nseed = 1\n\
             [[sweep]]\ncase = \"disk\"\nestimators = \"all\"\nsamples = 10\n\
             params = { center = \"0,0,1\", normal = \"0,0,-1\", radius = 0.5 }\n",
        )
        .unwrap();
        let mut t = Table::default();
        for e in ["cosine-hemisphere", "mis-power", "no-such-estimator"] {
            let mut r = Row::default();
            r.set("sweep", Value::Num(0.0));
            r.set("case", Value::Text("disk".into()));
            r.set("center", Value::Text("0,0,1".into()));
            r.set("normal", Value::Text("0,0,-1".into()));
            r.set("radius", Value::Num(0.5));
            r.set("estimator", Value::Text(e.into()));
            r.set("exact", Value::Num(2.0));
            t.push(r);
        }
        annotate(&spec, &mut t);
        assert_eq!(t.rows[0].num("theory_rel_variance"), Some(4.0));
        assert_eq!(t.rows[0].num("theory_variance"), Some(16.0));
        assert!(t.rows[1].num("theory_rel_variance").unwrap() > 0.0);
        assert_eq!(t.rows[2].get("theory_rel_variance"), None);
    }
}
