//! The batch loops (`Estimator::accumulate`: one loop per technique, MIS branch or 1D
//! sampler, vectorised where its kernels are branch-free, point by point where a pair has no
//! kernels) give the bits of
//! `eval_counting` point by point, for every estimator of every case on independent,
//! stratified and Sobol points; and a run's result depends on its seed, not on the number of
//! threads, for the five disk estimators of the speed budget.

use mclab::catalog::{cases, estimators};
use mclab::estimator::run::run;
use mclab::estimator::{Estimator, Tally};
use mclab::math::ONE_MINUS_EPSILON;
use mclab::params::Params;
use mclab::points::PointSet;
use mclab::points::stream::batch_rng;
use mclab::stats::moments::Moments;

const SEED: u64 = 0x5eed_ba7d;

/// Every case the catalog builds, with a placement that reaches the horizon where one exists,
/// and polygons below and above the most vertices the polygon's kernel holds.
const CONFIGS: [(&str, &[&str]); 18] = [
    ("disk", &[]),
    ("disk", &["radius=0.5", "center=0,0,1"]),
    (
        "disk",
        &["center=1,0,0.2", "normal=-1,0,-0.3", "radius=0.8"],
    ),
    ("sphere", &[]),
    ("sphere", &["center=2,0,0.3", "radius=0.8"]),
    ("polygon", &[]),
    ("polygon", &["vertices=-1,-1,2;1,-1,2;0,1,2.5"]),
    // Concave, seven vertices: the polygon's kernel and ear-clipped triangles.
    (
        "polygon",
        &[
            "vertices=-0.8,1.1,1.5;-0.1,1.1,1.5;0.2,-0.1,1.5;0.5,1.1,1.5;1.2,1.1,1.5;1.2,-0.9,1.5;-0.8,-0.9,1.5",
        ],
    ),
    // Nine vertices: more than the polygon's branch-free kernel holds, so its ray test walks
    // the edges in the batch loop.
    (
        "polygon",
        &[
            "vertices=1,0,2;0.766,-0.643,2;0.174,-0.985,2;-0.5,-0.866,2;-0.94,-0.342,2;-0.94,0.342,2;-0.5,0.866,2;0.174,0.985,2;0.766,0.643,2",
        ],
    ),
    ("sky", &[]),
    ("cosine-power", &["exponent=7.5"]),
    ("power", &["a=0.5"]),
    ("sine", &[]),
    ("bump", &[]),
    ("exp", &[]),
    ("step", &[]),
    ("square", &[]),
    ("power", &["a=-0.5"]),
];

/// `(moments, hits)` of `pts` summarised point by point through `eval_counting`.
fn point_by_point(est: &dyn Estimator, pts: &[f64]) -> (Moments, [u64; 2]) {
    let mut hits = [0; 2];
    let ys: Vec<f64> = pts
        .chunks_exact(est.dims())
        .map(|u| est.eval_counting(u, &mut hits))
        .collect();
    (Moments::from_batch(&ys), hits)
}

/// 4096 points of every point set plus the corners `0`, `1 − 2⁻⁵³` of the unit cube: the
/// batch's moments and branch hits are bit for bit those of the point-by-point loop.
///
/// The moments are sums, so this comparison does not see one ulp in one value (it is
/// absorbed); it does see the largest value off by `2⁻⁴⁰` relative, which the test checks for
/// every pair (a mutant batch). The per-point bit identity, one ulp included, is the unit
/// tests' of `estimator::kernel`, which compare every value.
#[test]
fn every_batch_loop_is_the_point_by_point_bits() {
    let e = ONE_MINUS_EPSILON;
    let mut checked = 0;
    for (case, kv) in CONFIGS {
        let params = Params::parse(kv).unwrap();
        let c = cases::build(case, &params).unwrap();
        for name in estimators::applicable_names(&c) {
            let est = estimators::build(&c, name, &params).unwrap();
            let d = est.dims();
            for p in PointSet::ALL {
                let mut pts = Vec::new();
                for corner in 0..(1usize << d) {
                    pts.extend((0..d).map(|j| if corner >> j & 1 == 1 { e } else { 0.0 }));
                }
                let mut fill = Vec::new();
                p.fill(&mut batch_rng(SEED, 9), 4096, d, &mut fill);
                pts.extend(fill);
                let mut t = Tally::default();
                est.accumulate(&pts, &mut t);
                let (want, hits) = point_by_point(est.as_ref(), &pts);
                assert_eq!(t.moments, want, "{case} {kv:?} {name} {p:?}");
                assert_eq!(t.branch_hits, hits, "{case} {kv:?} {name} {p:?}");
                checked += 1;
                // The comparison sees the largest value off by 2⁻⁴⁰ relative.
                let mut ys: Vec<f64> = pts.chunks_exact(d).map(|u| est.eval(u)).collect();
                let largest = ys.iter_mut().max_by(|a, b| a.abs().total_cmp(&b.abs()));
                if let Some(y) = largest.filter(|y| **y != 0.0) {
                    *y *= 1.0 + 2f64.powi(-40);
                    assert_ne!(Moments::from_batch(&ys), want, "{case} {name} {p:?} mutant");
                }
            }
        }
    }
    assert!(checked >= 150, "{checked} estimator × point-set pairs");
}

/// The five budget estimators on the disk `r = 0.5`, distance 1, at 300 000 samples (74
/// batches, the last one partial): the run's moments and branch hits are the same bits on 1
/// and 2 threads for every point set, and differ for another seed (the comparison can fail).
#[test]
fn budget_estimators_do_not_depend_on_the_thread_count() {
    let params = Params::parse(&["radius=0.5", "center=0,0,1"]).unwrap();
    let c = cases::build("disk", &params).unwrap();
    for name in [
        "light-area",
        "cosine-hemisphere",
        "uniform-hemisphere",
        "mis-balance",
        "mis-power",
    ] {
        let est = estimators::build(&c, name, &params).unwrap();
        for p in PointSet::ALL {
            let go = |threads: usize, seed: u64| {
                let r = rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .unwrap()
                    .install(|| run(&est, p, 300_000, seed));
                (r.moments, r.branch_hits, r.batch_means)
            };
            let one = go(1, SEED);
            assert_eq!(one, go(2, SEED), "{name} {p:?}");
            assert_ne!(one.0, go(2, SEED + 1).0, "{name} {p:?}: another seed");
        }
    }
}
