//! A user's cosine-weighted hemisphere sampler tested with mclab's chi-square family: a buggy
//! version (the radius `u₀` instead of `√u₀`, so the samples crowd the pole while the pdf
//! still claims `cos θ / π`) is caught, the fixed one passes, and its pointwise properties
//! hold.
//!
//! Run with `cargo run --release --example cosine_sampler`.

use glam::{DVec2, DVec3};
use mclab::harness::properties::{check_inverse_pdf_mean, check_normalization, check_point};
use mclab::harness::{Domain, UserSampler};
use std::f64::consts::PI;

/// Samples per check.
pub const SAMPLES: u64 = 200_000;

/// Seed of every check.
pub const SEED: u64 = 2024;

/// Malley's method: a uniform point of the unit disk lifted to the hemisphere. With
/// `buggy`, the disk radius is `u₀` (the missing square root).
pub fn cosine(buggy: bool) -> UserSampler<DVec2, DVec3> {
    UserSampler::new(
        if buggy {
            "cosine-missing-sqrt"
        } else {
            "cosine"
        },
        Domain::Hemisphere,
        move |u: DVec2| {
            let r = if buggy { u.x } else { u.x.sqrt() };
            let (s, c) = (2.0 * PI * u.y).sin_cos();
            let z = (1.0 - r * r).max(0.0).sqrt();
            let w = DVec3::new(r * c, r * s, z);
            (w, z / PI)
        },
        |w: DVec3| w.z.max(0.0) / PI,
    )
    .expect("a 2D sampler onto directions")
    .with_invert(|w: DVec3| {
        let phi = w.y.atan2(w.x);
        let phi = if phi < 0.0 { phi + 2.0 * PI } else { phi };
        DVec2::new(w.x * w.x + w.y * w.y, phi / (2.0 * PI))
    })
}

/// Runs both samplers and returns what the example prints.
pub fn run() -> String {
    let mut out = String::new();
    for buggy in [true, false] {
        let s = cosine(buggy);
        let check = s.check_with(SAMPLES, SEED);
        out += &format!("{check}\n");
    }
    let fixed = cosine(false);
    // Away from the pole u₀ = 0, where the azimuth (and so `invert`'s u₁) is undefined.
    let points = [0.01, 0.3, 0.7, 1.0 - 1e-9];
    let pointwise = points
        .iter()
        .flat_map(|&a| points.iter().map(move |&b| DVec2::new(a, b)))
        .try_for_each(|u| check_point(&fixed, u));
    out += &format!(
        "fixed: pointwise properties {:?}\n",
        pointwise.map(|_| "ok")
    );
    out += &format!(
        "fixed: ∫pdf = {:?}\n",
        check_normalization(&fixed).map(|v| format!("{v:.9}"))
    );
    out += &format!(
        "fixed: E[1/pdf] = 2π: {:?}\n",
        check_inverse_pdf_mean(&fixed, SAMPLES, SEED).map(|p| p.map(|p| format!("p = {p:.3}")))
    );
    out
}

#[allow(dead_code)]
fn main() {
    print!("{}", run());
}
