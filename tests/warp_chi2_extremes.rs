//! The chi-square family at the extremes the warps' parameters accept: slivers, grazing
//! spherical triangles and rectangles, the shortest exponential support. Each accepted case passes the
//! chi-square of `warp-test` (its density integrates to one over the chart and its samples
//! follow it); each case past an extreme is refused by the warp's constructor with a typed
//! error naming the parameter, rather than sampled wrongly.
//!
//! The seed is fixed and named; α is fixed here, before any run.

use mclab::catalog::warps;
use mclab::harness::warp_test::{FAMILY_ALPHA, tests_per_warp, warp_test};
use mclab::params::Params;
use mclab::stats::sidak::sidak_alpha;

/// Seed of the family; case `i` runs with seed `SEED + i`.
const SEED: u64 = 0x5eed_e7e5;

/// Samples per case.
const SAMPLES: u64 = 1_000_000;

/// Accepted extremes: each must pass.
const ACCEPTED: &[(&str, &[&str])] = &[
    // Slivers: heights 10⁻³ and 10⁻⁹ of the base (a tolerance of 10⁻⁹ of the longest edge
    // would be the sliver's whole width and double its support).
    ("uniform-triangle", &["vertices=0,0,0;1,0,0;1,0.001,0"]),
    ("uniform-triangle", &["vertices=0,0,0;1,0,0;1,1e-9,0"]),
    (
        "uniform-rectangle",
        &["center=0,0,0", "edge_u=1,0,0", "edge_v=0,1e-9,0"],
    ),
    // Twice the narrowest surface accepted far out (5·10⁻¹⁰ of its distance).
    ("uniform-disk-area", &["center=1e6,0,0", "radius=1e-3"]),
    // A spherical triangle around the foot of the reference point, 10⁻⁶ off its plane:
    // nearly a hemisphere, every angle within 3·10⁻⁶ of π.
    (
        "spherical-triangle",
        &["vertices=1,0,1e-6;0,1,1e-6;-1,-1,1e-6"],
    ),
    // The shortest exponential support accepted.
    ("exponential", &["rate=1", "x_max=1e-290"]),
    // Spherical rectangles covering all but a sliver of the hemisphere: 10⁻⁶ off their
    // plane, and edges of 10⁶ at distance 1 (the chart's top row holds the sliver).
    ("spherical-rectangle", &["center=0,0,1e-6"]),
    (
        "spherical-rectangle",
        &["center=0,0,1", "edge_u=1e6,0,0", "edge_v=0,1e6,0"],
    ),
];

/// Past the extremes: each must be refused with an error naming the parameter.
const REFUSED: &[(&str, &[&str], &str)] = &[
    (
        "spherical-triangle",
        &["vertices=1,0,1e-9;0,1,1e-9;-1,-1,1e-9"],
        "--param vertices",
    ),
    (
        "uniform-rectangle",
        &["center=1e17,0,0"],
        "--param edge_u, edge_v",
    ),
    (
        "uniform-triangle",
        &["vertices=1e17,0,0;1e17,1,0;1e17,0,1"],
        "--param vertices",
    ),
    ("uniform-disk-area", &["center=1e17,0,0"], "--param radius"),
    (
        "uniform-sphere-area",
        &["center=1e17,0,0"],
        "--param radius",
    ),
    ("exponential", &["rate=1", "x_max=1e-308"], "--param x_max"),
    ("tabulated-1d", &["values=0,0"], "--param values"),
    // A sliver of height 10⁻¹⁰ at distance 1: its rounding band would be 10⁻⁶ of it.
    (
        "uniform-triangle",
        &["vertices=0,0,0;1,0,0;1,1e-10,0"],
        "--param vertices",
    ),
];

fn params_of(kv: &[&str]) -> Params {
    Params::parse(kv).expect("well-formed test parameters")
}

#[test]
fn accepted_extremes_pass_the_chi_square() {
    let built: Vec<_> = ACCEPTED
        .iter()
        .map(|(name, kv)| {
            let w = warps::build(name, &params_of(kv))
                .unwrap_or_else(|e| panic!("{name} {kv:?} must build: {e}"));
            (name, kv, w)
        })
        .collect();
    let tests: usize = built
        .iter()
        .map(|(_, _, w)| tests_per_warp(w.as_ref(), SAMPLES))
        .sum();
    // α = FAMILY_ALPHA over every test of the family (Šidák), fixed before the run.
    let alpha = sidak_alpha(FAMILY_ALPHA, tests);
    let mut failures = Vec::new();
    for (i, (name, kv, w)) in built.iter().enumerate() {
        let params = params_of(kv).pairs().clone();
        let r = warp_test(w.as_ref(), params, SAMPLES, SEED + i as u64, alpha);
        if !r.passed {
            let why: Vec<String> = r
                .binnings
                .iter()
                .filter(|b| !b.passed)
                .map(|b| format!("{}: p {:e} {:?}", b.binning, b.p_value, b.failure))
                .collect();
            failures.push(format!("{name} {kv:?}: {:?} {why:?}", r.failure));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn past_the_extremes_the_constructor_refuses() {
    for (name, kv, param) in REFUSED {
        match warps::build(name, &params_of(kv)) {
            Ok(_) => panic!("{name} {kv:?} must be refused"),
            Err(e) => {
                let line = e.to_string();
                assert!(
                    line.starts_with(param) && !line.contains('\n'),
                    "{name} {kv:?}: {line}"
                );
            }
        }
    }
}
