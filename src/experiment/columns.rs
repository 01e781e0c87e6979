//! The columns a spec's `results.csv` can have, so that a figure naming any other column is
//! refused when the spec is loaded rather than drawn as an empty chart.
//!
//! The columns (docs/experiments.md, "Columns of `results.csv`"): every row's cell
//! coordinates (`cell, sweep, case, <params>, estimator, points, samples, repetition,
//! seed`); an estimate row's `estimate --json` keys (two-number arrays as `k_lo, k_hi`)
//! and derived columns; a render row's `render --json` keys, `image`, `variance_image`
//! and each region `R`'s `R_mean, R_sample_variance, R_rel_variance`, plus, in the report,
//! the geometric regions' `lit_`, `penumbra_`, `umbra_` columns; the aggregates of
//! `y = "rmse"` (`repetitions, rmse, rmse_lo, rmse_hi, rel_rmse`). The key lists here are
//! checked against a real estimate's and a real render's JSON by the tests below, so a key
//! added there and not here fails a test instead of refusing valid specs.

/// Every row's cell coordinates (the sweep's parameter names come on top).
pub const CELL: &[&str] = &[
    "cell",
    "sweep",
    "case",
    "estimator",
    "points",
    "samples",
    "repetition",
    "seed",
];

/// The columns of an estimate row from `estimate --json` and the derived columns.
pub const ESTIMATE: &[&str] = &[
    "exact",
    "mean",
    "std_error",
    "rel_error",
    "z",
    "p_value",
    "verdict",
    "reasons",
    "variance",
    "variance_ci_lo",
    "variance_ci_hi",
    "seconds",
    "ns_per_sample",
    "efficiency",
    "efficiency_ci_lo",
    "efficiency_ci_hi",
    "time_to_1pct",
    "sq_error",
    "abs_rel_error",
    "rel_variance",
    "rel_variance_lo",
    "rel_variance_hi",
    "theory_variance",
    "theory_rel_variance",
    "in_fit",
];

/// The columns of a render row from `render --json`, and its image paths.
pub const RENDER: &[&str] = &[
    "scene",
    "integrator",
    "width",
    "height",
    "spp",
    "seconds",
    "samples_per_second",
    "rays_per_second",
    "mean",
    "mean_sample_variance",
    "seconds_per_spp",
    "seconds_per_spp_ci_lo",
    "seconds_per_spp_ci_hi",
    "piece_samples",
    "piece_seconds",
    "checkpoint_spp",
    "checkpoint_seconds",
    "image",
    "variance_image",
];

/// The list columns of a render row: `(column, render --json list, key of its items)`. Each
/// holds the items' values joined by `;`, in order.
pub const RENDER_LISTS: [(&str, &str, &str); 4] = [
    ("piece_samples", "pieces", "samples"),
    ("piece_seconds", "pieces", "seconds"),
    ("checkpoint_spp", "checkpoints", "spp"),
    ("checkpoint_seconds", "checkpoints", "seconds"),
];

/// A hand-written region `R`'s columns are `R` and one of these suffixes.
pub const REGION_SUFFIXES: &[&str] = &["_mean", "_sample_variance", "_rel_variance"];

/// The report's geometric regions of shadow scenes, and their column suffixes.
pub const GEOMETRIC_REGIONS: &[&str] = &["lit", "penumbra", "umbra"];

/// The suffixes of a geometric region's columns.
pub const GEOMETRIC_SUFFIXES: &[&str] = &[
    "_pixels",
    "_mean",
    "_sample_variance",
    "_rel_variance",
    "_rel_variance_lo",
    "_rel_variance_hi",
];

/// The aggregate columns `y = "rmse"` (or `rel_rmse`) computes over repetitions.
pub const AGGREGATE: &[&str] = &[
    "repetitions",
    "rmse",
    "rmse_lo",
    "rmse_hi",
    "rel_rmse",
    "theory_rmse",
];

/// What a spec's rows can hold: its parameters' names, its regions' names, and whether it
/// has estimate and render sweeps.
#[derive(Debug, Clone, Default)]
pub struct Shape<'a> {
    /// The swept parameter names (case parameters, `--set` paths).
    pub params: Vec<&'a str>,
    /// The hand-written regions' names.
    pub regions: Vec<&'a str>,
    /// Some sweep is an estimate sweep.
    pub estimates: bool,
    /// Some sweep is a render sweep.
    pub renders: bool,
}

impl Shape<'_> {
    /// Whether `column` can be a column of the spec's `results.csv`.
    pub fn has(&self, column: &str) -> bool {
        let suffixed = |names: &[&str], suffixes: &[&str]| {
            names.iter().any(|n| {
                column
                    .strip_prefix(n)
                    .is_some_and(|rest| suffixes.contains(&rest))
            })
        };
        CELL.contains(&column)
            || AGGREGATE.contains(&column)
            || self.params.contains(&column)
            || self.params.iter().any(|p| {
                column
                    .strip_prefix(p)
                    .is_some_and(|rest| super::results::COMPONENTS.contains(&rest))
            })
            || (self.estimates && ESTIMATE.contains(&column))
            || (self.renders
                && (RENDER.contains(&column)
                    || suffixed(&self.regions, REGION_SUFFIXES)
                    || suffixed(GEOMETRIC_REGIONS, GEOMETRIC_SUFFIXES)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::results::{Row, derive_columns};

    /// Every column of a real estimate row (every key of `estimate --json` of a
    /// technique with an efficiency interval) is known.
    #[test]
    fn an_estimate_rows_columns_are_known() {
        let params = crate::params::Params::default();
        let r = crate::catalog::estimate(
            "sine",
            &params,
            "uniform",
            crate::points::PointSet::Independent,
            4096,
            1,
        )
        .unwrap();
        let mut row = Row::from_json(&serde_json::to_value(&r).unwrap(), false);
        derive_columns(&mut row);
        let shape = Shape {
            estimates: true,
            ..Shape::default()
        };
        for (c, _) in row.columns() {
            assert!(shape.has(c), "column {c} of an estimate row is not known");
        }
        assert!(!Shape::default().has("variance") && !shape.has("varaince"));
    }

    /// Every key of `render --json` (without a region) is known for a render sweep.
    #[test]
    fn a_render_rows_columns_are_known() {
        let film = crate::tracer::film::Film::new(2, 2);
        let mut timing = crate::tracer::passes::RenderTiming {
            pixels: 4,
            ..Default::default()
        };
        for i in 0..5 {
            timing.pieces.add(i, 1.0 + i as f64, 4);
        }
        timing.checkpoints.push((1, 15.0));
        let v = crate::tracer::render::summary_json(
            "s",
            "mis",
            &film,
            1,
            1,
            1.0,
            1,
            None,
            Some(&timing),
        );
        assert!(v["seconds_per_spp_ci"].is_array());
        let row = Row::from_json(&v, false);
        for (column, list, key) in RENDER_LISTS {
            assert!(RENDER.contains(&column), "{column}");
            assert!(v[list][0].get(key).is_some(), "{list}.{key}");
        }
        let shape = Shape {
            renders: true,
            regions: vec!["corner"],
            ..Shape::default()
        };
        for (c, _) in row.columns() {
            assert!(shape.has(c), "column {c} of a render row is not known");
        }
        assert!(row.columns().any(|(c, _)| c == "seconds_per_spp"));
        assert!(shape.has("corner_rel_variance") && shape.has("penumbra_pixels"));
        assert!(!shape.has("corner_pixels") && !shape.has("exact"));
    }
}
