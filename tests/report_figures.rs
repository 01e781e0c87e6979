//! The numbers of the report's figures, not only their presence: the shipped specs' sweeps
//! run through `mclab estimate` and `mclab render` (this build's binary), their figures
//! drawn as the report draws them, and the drawn data checked against theory.
//!
//! - Variance against light size, the disk: every plotted estimate has its exact value
//!   beside it; no point whose verdict is `unreliable` is in a fit (and a figure drawer
//!   that fits every point of the window fails the same check); the fitted slope of
//!   uniform-hemisphere holds the theory's slope on the same points in its 95 % interval.
//! - Convergence, the sine: within one point set the RMSE of stratified points falls at
//!   the jittered rate of a Lipschitz 1D integrand, `N^(−3/2)`, inside the fit's 95 %
//!   interval at the quick and the default size; beyond one batch it is back to
//!   `N^(−1/2)`.
//! - The caustic: in the caustic's pixels `bsdf` and `nee` agree with the full-transport
//!   reference, and `light` (direct only) misses the caustic by many standard errors.
//!
//! Seeds are the specs' own (fixed, named in each spec) and the references'
//! (`references::REFERENCE_SEED`); each interval and test level is stated where it is
//! used. The fits' 95 % intervals are OLS t intervals: each check is a single test at
//! α = 0.05, decided once for the fixed seed.

use mclab::experiment::evaluate::CliEvaluator;
use mclab::experiment::figure::{CurveFit, draw};
use mclab::experiment::results::Row;
use mclab::experiment::runner::Size;
use mclab::experiment::spec::Spec;
use mclab::experiment::{Outcome, RunOptions, run_experiment_where};
use std::path::PathBuf;

mod common;
use common::temp;

fn evaluator() -> CliEvaluator {
    CliEvaluator {
        exe: PathBuf::from(env!("CARGO_BIN_EXE_mclab")),
    }
}

fn shipped(name: &str) -> Spec {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("experiments")
        .join(format!("{name}.toml"));
    Spec::from_path(&path).unwrap()
}

fn run(spec: &Spec, size: Size, tag: &str) -> Outcome {
    let ev = evaluator();
    let out = temp(tag);
    let eval = |c: &mclab::experiment::runner::Cell, d: &std::path::Path| ev.evaluate(c, d);
    let opts = RunOptions {
        size,
        progress: false,
    };
    let o = run_experiment_where(spec, &eval, &out, &opts, &|_| true).unwrap();
    let _ = std::fs::remove_dir_all(&out);
    o
}

/// The fitted rows that have the verdict `unreliable` (the check every figure must pass).
fn unreliable_in(fitted: &[Row]) -> Vec<String> {
    fitted
        .iter()
        .filter(|r| r.text("verdict") == "unreliable")
        .map(|r| format!("{} at {}", r.text("estimator"), r.text("radius")))
        .collect()
}

fn fit_of<'a>(fits: &'a [CurveFit], group: &str, regime: &str) -> &'a CurveFit {
    fits.iter()
        .find(|f| f.group == group && f.regime.name == regime)
        .unwrap_or_else(|| panic!("no fit of {group} in {regime:?}"))
}

#[test]
fn light_size_disk_figure_holds_theory_and_fits_no_unreliable_point() {
    let mut spec = shipped("variance-vs-light-size");
    // The disk sweep alone, at its shipped counts (10⁷ samples a cell).
    spec.sweeps.truncate(1);
    spec.figures.retain(|f| f.name == "disk");
    spec.sweeps[0].estimators = vec!["uniform-hemisphere".into(), "mis-balance".into()];
    let o = run(&spec, Size::Default, "figures-disk");
    let d = draw(&spec, &spec.figures[0], &o.table);

    // Every plotted estimate has its exact value beside it.
    for r in &d.table.rows {
        assert!(
            r.num("theory_rel_variance").is_some_and(|t| t > 0.0),
            "{} at {} has no theory",
            r.text("estimator"),
            r.text("radius")
        );
    }
    let theory_series = d
        .chart
        .series
        .iter()
        .filter(|s| s.style == mclab::plot::Style::Theory)
        .count();
    assert_eq!(theory_series, 2, "a dashed exact curve per estimator");

    // No unreliable point is fitted; some are in the window, so a drawer that fitted
    // every point of the window would fail this check.
    assert_eq!(unreliable_in(&d.fitted), Vec::<String>::new());
    let window = &spec.figures[0].regimes()[0];
    let everything: Vec<Row> = d
        .table
        .rows
        .iter()
        .filter(|r| r.num("radius").is_some_and(|x| window.contains(x)))
        .cloned()
        .collect();
    assert!(
        !unreliable_in(&everything).is_empty(),
        "the mutant that fits every point of the window is caught"
    );
    // The in_fit column says the same.
    for r in &o.table.rows {
        if r.text("verdict") == "unreliable" {
            assert_eq!(r.text("in_fit"), "false");
        }
    }
    assert!(o.table.rows.iter().any(|r| r.text("in_fit") == "true"));

    // uniform-hemisphere: the measured slope's 95 % interval holds the theory's slope on
    // the same points (the window r ≤ 0.1; points with fewer than 1000 hits left out).
    let f = fit_of(&d.fits, "uniform-hemisphere", "");
    let fit = f.fit.expect("uniform-hemisphere is fitted");
    let (lo, hi) = fit.slope_ci.expect("three or more points");
    let theory = f.theory.expect("theory on the same points").slope;
    assert!(
        lo <= theory && theory <= hi,
        "slope {} [{lo}, {hi}] vs theory {theory} on {:?}",
        fit.slope,
        f.used
    );
    assert!(
        (theory + 2.0).abs() < 0.05,
        "small lights: slope near −2, {theory}"
    );
    assert!(
        !f.left_out.is_empty(),
        "the rare-hit points are left out, {f:?}"
    );
}

/// The smooth 1D integrand under one jittered grid spanning the run: the RMSE's fitted
/// slope over every N (64 to 2²² at the default size, to 2¹⁹ at --quick) holds the jittered
/// rate −3/2 in its interval at both sizes; the same points cut into independent grids of
/// 4096 (the per-batch `stratified`, planted as the wrong construction for this figure)
/// fall back to −1/2 past one batch, and the fit over every N then misses −3/2.
#[test]
fn stratified_run_sine_converges_at_the_jittered_rate_over_the_whole_run() {
    let mut spec = shipped("convergence");
    spec.sweeps.truncate(1);
    spec.figures.retain(|f| f.name == "sine");
    for (points, holds) in [
        (mclab::points::PointSet::StratifiedRun, true),
        (mclab::points::PointSet::Stratified, false),
    ] {
        spec.sweeps[0].points = vec![points];
        for (size, tag) in [
            (Size::Quick, "figures-conv-quick"),
            (Size::Default, "figures-conv"),
        ] {
            let o = run(&spec, size, tag);
            let d = draw(&spec, &spec.figures[0], &o.table);
            let fit = fit_of(&d.fits, points.name(), "one point set of N")
                .fit
                .unwrap();
            let (lo, hi) = fit.slope_ci.unwrap();
            assert_eq!(
                lo <= -1.5 && -1.5 <= hi,
                holds,
                "{points:?} {size:?}: slope {} [{lo}, {hi}] against −3/2",
                fit.slope
            );
        }
    }
}

#[test]
fn caustic_region_is_found_by_bsdf_and_nee_and_missed_by_light() {
    use mclab::experiment::evaluate::read_pfm;
    use mclab::report::against::region_mean;
    use mclab::stats::mean_test::two_sided_p;
    use mclab::stats::sidak::sidak_alpha;
    let spec = shipped("limitations");
    let sweep = &spec.sweeps[0];
    assert!(sweep.case.ends_with("caustic.toml"));
    let rect = sweep.regions[0].rect;
    let dir = temp("figures-caustic");
    let render = |integrator: &str, spp: u64| {
        let out = dir.join(format!("{integrator}.pfm"));
        let o = common::mclab(&[
            "render",
            &sweep.case,
            "--integrator",
            integrator,
            "--spp",
            &spp.to_string(),
            "--seed",
            &mclab::report::references::REFERENCE_SEED.to_string(),
            "--set",
            "camera.width=256",
            "--set",
            "camera.height=256",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", common::stderr(&o));
        let mean = read_pfm(&out).unwrap();
        let var = read_pfm(&out.with_extension("variance.pfm")).unwrap();
        region_mean(&mean, &var, rect).unwrap()
    };
    // The full-transport reference (mis, 128 spp) and the tests at stated spp, at the
    // spec's 256 × 256 (the region's 384 pixels).
    let reference = render("mis", 128);
    // The caustic is there: the reference's region mean is above zero at α = 0.01.
    assert!(
        reference.mean / reference.se > 2.576,
        "the caustic is there: {reference:?}"
    );
    // Two consistency tests at family-wise α = 0.01 (Šidák), one miss test at α = 0.01.
    let level = sidak_alpha(0.01, 2);
    for (integrator, spp) in [("bsdf", 64), ("nee", 16)] {
        let t = render(integrator, spp);
        let z = t.z_against(&reference);
        assert!(
            two_sided_p(z) >= level,
            "{integrator} at {spp} spp: {t:?} vs {reference:?}, z = {z}"
        );
    }
    let light = render("light", 8);
    let z = light.z_against(&reference);
    assert!(
        two_sided_p(z) < 0.01 && light.mean < 0.05 * reference.mean,
        "light misses the caustic: {light:?} vs {reference:?}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
