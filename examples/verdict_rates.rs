//! The verdict's error rates in both directions over the analytic cells of the shipped
//! experiments, against the exact values and the theory variances.
//!
//! Every estimate cell of `experiments/*.toml` on independent points is run at the
//! default size with its own seed (the seed `mclab run` gives it), and each estimator's
//! report is compared with what is known exactly:
//!
//! - the mean *matches* when `|mean − exact| ≤ 2.576·std_error` (the z test's interval at
//!   `α = 0.01`), or to `10⁻¹²` relative for a spread at rounding level;
//! - the variance *matches* when the theory variance (`theory_variance` of `results.csv`)
//!   lies in the report's 95% interval; rows without theory are judged on the mean alone.
//!
//! A *false unreliable* is a row flagged `unreliable` whose mean and variance both match; a
//! *false consistent* is a row judged `consistent` whose mean or variance does not. A
//! correct estimator with a perfect verdict still misses its intervals by chance (1% for
//! the mean, 5% for the variance). Each row is judged twice: by the verdict as it is, and
//! by the rule that flags every MIS branch with fewer than 1000 hits (the estimator's
//! branch bounds withheld), so the two rules' rates sit side by side.
//!
//! ```text
//! cargo run --release --example verdict_rates [SPEC.toml ...]
//! ```

use mclab::catalog::{cases, estimators};
use mclab::estimator::Estimator;
use mclab::estimator::run::run;
use mclab::estimator::verdict::{EstimateReport, report_from_run};
use mclab::experiment::runner::{Size, cells};
use mclab::experiment::spec::{CellKind, Spec};
use mclab::experiment::theory::rel_variance;
use mclab::params::Params;
use mclab::points::PointSet;
use mclab::stats::mean_test::{Verdict, ZERO_VARIANCE_REL};
use std::collections::BTreeMap;

/// The two-sided normal quantile of `α = 0.01`.
const Z_99: f64 = 2.575_829_303_548_901;

/// What is known of one report: whether its mean and its variance match the truth.
fn matches(r: &EstimateReport, theory_variance: Option<f64>) -> (bool, Option<bool>) {
    let diff = (r.mean - r.exact).abs();
    let scale = r.exact.abs().max(r.mean.abs());
    // A spread at rounding level (`mean_verdict`'s zero-variance rule) is judged to rounding.
    let rounding = ZERO_VARIANCE_REL * scale;
    let mean_ok = if r.variance.sqrt() > rounding {
        diff <= Z_99 * r.std_error
    } else {
        diff <= rounding
    };
    let var_ok = theory_variance.map(|t| {
        let lo = r.variance_ci[0].unwrap_or(0.0);
        let hi = r.variance_ci[1].unwrap_or(f64::INFINITY);
        // A zero-variance estimator's spread is rounding: its interval is about 0.
        let rounding = 1e-24 * r.exact * r.exact;
        t.is_finite() && t >= lo - rounding && t <= hi + rounding
    });
    (mean_ok, var_ok)
}

#[derive(Default, Clone, Copy)]
struct Counts {
    rows: u64,
    unreliable: u64,
    biased: u64,
    false_unreliable: u64,
    false_consistent: u64,
    /// Rows whose mean and (where known) variance match.
    truthful: u64,
}

impl Counts {
    fn add(&mut self, v: Verdict, ok: bool) {
        self.rows += 1;
        self.truthful += u64::from(ok);
        match v {
            Verdict::Unreliable => {
                self.unreliable += 1;
                self.false_unreliable += u64::from(ok);
            }
            Verdict::Biased => self.biased += 1,
            Verdict::Consistent => self.false_consistent += u64::from(!ok),
        }
    }
}

fn main() {
    let mut files: Vec<String> = std::env::args().skip(1).collect();
    if files.is_empty() {
        let mut all: Vec<String> = std::fs::read_dir("experiments")
            .expect("run from the repository root")
            .filter_map(|e| e.ok())
            .map(|e| e.path().display().to_string())
            .filter(|p| p.ends_with(".toml"))
            .collect();
        all.sort();
        files = all;
    }
    let mut totals: BTreeMap<String, [Counts; 2]> = BTreeMap::new();
    let mut changed = Vec::new();
    let mut wrong = Vec::new();
    for file in &files {
        let text = std::fs::read_to_string(file).expect("a readable spec");
        let spec = Spec::from_toml_str(&text).expect("a valid spec");
        for cell in cells(&spec, Size::Default) {
            if cell.kind != CellKind::Estimate || cell.points != PointSet::Independent {
                continue;
            }
            let pairs: Vec<String> = cell
                .params
                .iter()
                .map(|(k, v)| format!("{k}={v}"))
                .collect();
            let params = Params::parse(&pairs).expect("the spec's parameters");
            let case = cases::build(&cell.case, &params).expect("the spec's case");
            let names: Vec<String> = if cell.estimator == "all" {
                estimators::applicable_names(&case)
                    .into_iter()
                    .map(str::to_string)
                    .collect()
            } else {
                vec![cell.estimator.clone()]
            };
            let key = format!("{} sweep {} ({})", spec.name, cell.sweep, cell.case);
            for name in names {
                let est: Box<dyn Estimator> =
                    estimators::build(&case, &name, &params).expect("an applicable estimator");
                let mut r = run(&est, PointSet::Independent, cell.samples, cell.seed);
                let report = |r: &mclab::estimator::run::RunResult| {
                    report_from_run(
                        &cell.case,
                        &params,
                        &name,
                        PointSet::Independent,
                        cell.seed,
                        case.exact(),
                        r,
                    )
                };
                let new = report(&r);
                r.branch_bounds = [None, None];
                let old = report(&r);
                let exact = case.exact();
                let theory =
                    rel_variance(&cell.case, &cell.params, &name).map(|v| v * exact * exact);
                let (mean_ok, var_ok) = matches(&new, theory);
                let ok = mean_ok && var_ok.unwrap_or(true);
                let t = totals.entry(key.clone()).or_default();
                t[0].add(new.verdict, ok);
                t[1].add(old.verdict, ok);
                let line = format!(
                    "{key} {} {name} n={} seed={:#x}: mean {} variance {} (theory {}); \
                     verdict {} (branch-count rule: {}) {:?}",
                    pairs.join(" "),
                    cell.samples,
                    cell.seed,
                    if mean_ok { "matches" } else { "OFF" },
                    match var_ok {
                        Some(true) => "matches",
                        Some(false) => "OFF",
                        None => "unknown",
                    },
                    theory.map_or("none".to_string(), |t| format!("{t:.4e}")),
                    new.verdict,
                    old.verdict,
                    new.reasons
                );
                if new.verdict != old.verdict {
                    changed.push(line.clone());
                }
                let false_unreliable = new.verdict == Verdict::Unreliable && ok;
                let false_consistent = new.verdict == Verdict::Consistent && !ok;
                if false_unreliable || false_consistent {
                    wrong.push(line);
                }
            }
        }
    }
    println!(
        "| sweep | rows | matching | unreliable | false unreliable | false consistent | biased |"
    );
    println!("|---|---|---|---|---|---|---|");
    let mut sum = [Counts::default(); 2];
    for (key, [new, old]) in &totals {
        println!(
            "| {key} | {} | {} | {} ({}) | {} ({}) | {} ({}) | {} ({}) |",
            new.rows,
            new.truthful,
            new.unreliable,
            old.unreliable,
            new.false_unreliable,
            old.false_unreliable,
            new.false_consistent,
            old.false_consistent,
            new.biased,
            old.biased
        );
        for (s, c) in sum.iter_mut().zip([new, old]) {
            s.rows += c.rows;
            s.truthful += c.truthful;
            s.unreliable += c.unreliable;
            s.false_unreliable += c.false_unreliable;
            s.false_consistent += c.false_consistent;
            s.biased += c.biased;
        }
    }
    let [new, old] = sum;
    println!(
        "| all | {} | {} | {} ({}) | {} ({}) | {} ({}) | {} ({}) |",
        new.rows,
        new.truthful,
        new.unreliable,
        old.unreliable,
        new.false_unreliable,
        old.false_unreliable,
        new.false_consistent,
        old.false_consistent,
        new.biased,
        old.biased
    );
    println!("\n(in parentheses: the rule that flags every MIS branch with fewer than 1000 hits)");
    println!("\nverdicts the branch bound changes:");
    for l in &changed {
        println!("  {l}");
    }
    println!("\nfalse unreliable and false consistent rows:");
    for l in &wrong {
        println!("  {l}");
    }
}
