//! One warp's `sample` called `N` times in a loop, random numbers included, for instruction
//! counts: run it under callgrind at two `N` and divide the difference by the difference
//! of `N` (docs/performance.md), which cancels start-up and leaves the cost of one call.
//! The warps and their parameters are those of `benches/warps.rs`; `rng` draws the two
//! uniforms alone.
//!
//! ```text
//! cargo build --release --example warp_calls
//! valgrind --tool=callgrind target/release/examples/warp_calls spherical-rectangle 100000
//! ```

use glam::{DVec2, DVec3};
use mclab::points::stream::{batch_rng, uniform};
use mclab::warp::Warp;
use mclab::warp::cone::UniformCone;
use mclab::warp::disk::{UniformDiskConcentric, UniformDiskPolar};
use mclab::warp::hemisphere::{CosineHemisphere, UniformHemisphere};
use mclab::warp::sphere::UniformSphere;
use mclab::warp::spherical_rectangle::SphericalRectangle;
use mclab::warp::spherical_triangle::SphericalTriangle;
use std::hint::black_box;

/// Seed of the uniform stream (the benches').
const SEED: u64 = 0x5eed_be4c;

fn run<W: Warp<U = DVec2>>(w: &W, n: u64) {
    let mut rng = batch_rng(SEED, 0);
    for _ in 0..n {
        let u = DVec2::new(uniform(&mut rng), uniform(&mut rng));
        black_box(w.sample(black_box(u)));
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let usage = "usage: warp_calls WARP N (WARP: rng, uniform-disk-polar, \
                 uniform-disk-concentric, uniform-sphere, uniform-hemisphere, \
                 cosine-hemisphere, uniform-cone, spherical-triangle, spherical-rectangle)";
    let (Some(name), Some(Ok(n))) = (args.get(1), args.get(2).map(|n| n.parse::<u64>())) else {
        eprintln!("{usage}");
        std::process::exit(2);
    };
    match name.as_str() {
        "rng" => {
            let mut rng = batch_rng(SEED, 0);
            for _ in 0..n {
                black_box(DVec2::new(uniform(&mut rng), uniform(&mut rng)));
            }
        }
        "uniform-disk-polar" => run(&UniformDiskPolar::new(1.0).unwrap(), n),
        "uniform-disk-concentric" => run(&UniformDiskConcentric::new(1.0).unwrap(), n),
        "uniform-sphere" => run(&UniformSphere, n),
        "uniform-hemisphere" => run(&UniformHemisphere, n),
        "cosine-hemisphere" => run(&CosineHemisphere, n),
        "uniform-cone" => run(&UniformCone::new(0.9).unwrap(), n),
        "spherical-triangle" => {
            let t = SphericalTriangle::new(
                DVec3::ZERO,
                DVec3::new(-0.5, -0.5, 1.0),
                DVec3::new(0.5, -0.5, 1.0),
                DVec3::new(0.0, 0.5, 1.0),
            )
            .unwrap();
            run(&t, n)
        }
        "spherical-rectangle" => {
            let r = SphericalRectangle::new(DVec3::ZERO, DVec3::Z, DVec3::X, DVec3::Y).unwrap();
            run(&r, n)
        }
        _ => {
            eprintln!("{usage}");
            std::process::exit(2);
        }
    }
}
