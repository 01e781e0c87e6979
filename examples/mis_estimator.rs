//! A user's multiple-importance-sampling estimator checked for bias with mclab's verdict.
//!
//! `∫₀¹ 3x² dx = 1` with two techniques, uniform (`p₁ = 1`) and linear (`p₂ = 2x`, `x = √u`),
//! combined by the balance heuristic (Veach 1997, ch. 9): one sample of each,
//! `Y = w₁(x₁) f(x₁)/p₁(x₁) + w₂(x₂) f(x₂)/p₂(x₂)`, `wᵢ = pᵢ/(p₁ + p₂)`. The buggy version
//! mixes heuristics — the power heuristic's `w₁ = p₁²/(p₁² + p₂²)` with the balance
//! heuristic's `w₂` — so the weights no longer sum to 1 and the estimator is biased. The
//! checks run on Sobol points and on independent points; the fixed estimator also agrees
//! with plain uniform sampling run without an exact value.
//!
//! Run with `cargo run --release --example mis_estimator`.

use mclab::harness::{EstimatorCheck, UserEstimator};
use mclab::points::PointSet;

/// Samples per run.
pub const SAMPLES: u64 = 1_000_000;

/// Seed of every run.
pub const SEED: u64 = 77;

/// The integrand.
fn f(x: f64) -> f64 {
    3.0 * x * x
}

/// The MIS estimator; `buggy` mixes the power heuristic into `w₁`.
pub fn mis(buggy: bool) -> UserEstimator {
    UserEstimator::new(
        if buggy {
            "mis-mixed-heuristics"
        } else {
            "mis-balance"
        },
        2,
        move |u: &[f64]| {
            let (x1, x2) = (u[0], u[1].sqrt());
            let (p1, p2) = (|_x: f64| 1.0, |x: f64| 2.0 * x);
            let w1 = if buggy {
                p1(x1) * p1(x1) / (p1(x1) * p1(x1) + p2(x1) * p2(x1))
            } else {
                p1(x1) / (p1(x1) + p2(x1))
            };
            let w2 = p2(x2) / (p1(x2) + p2(x2));
            let t2 = if x2 > 0.0 { w2 * f(x2) / p2(x2) } else { 0.0 };
            w1 * f(x1) / p1(x1) + t2
        },
    )
}

/// Runs the checks and returns what the example prints.
pub fn run() -> String {
    let mut out = String::new();
    let mut checks: Vec<EstimatorCheck> = Vec::new();
    for buggy in [true, false] {
        for points in [PointSet::Sobol, PointSet::Independent] {
            let c = mis(buggy).check(Some(1.0), points, SAMPLES, SEED);
            out += &format!("{c}\n");
            checks.push(c);
        }
    }
    let uniform = UserEstimator::new("uniform", 1, |u: &[f64]| f(u[0])).check(
        None,
        PointSet::Independent,
        SAMPLES,
        SEED + 1,
    );
    out += &format!("{uniform}\n");
    out += &format!(
        "mis-balance agrees with uniform (no exact value): p = {:.3}\n",
        checks[3].agrees_with(&uniform)
    );
    out
}

#[allow(dead_code)]
fn main() {
    print!("{}", run());
}
