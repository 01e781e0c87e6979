//! Criterion benches: ns per sample of the five disk estimators of the budget table
//! (light-area, cosine-hemisphere, uniform-hemisphere, mis-balance, mis-power) on the disk
//! `radius = 0.5`, `center = 0,0,1` (`mclab estimate disk --param radius=0.5 --param
//! center=0,0,1`), the whole sample loop included (points, estimator, moments), each on 1 and
//! 2 threads: one group row per estimator and thread count. The peer is
//! `benches/peers/numpy_estimators.py` (the same five in NumPy). Before the groups, every
//! estimator's CPU time per sample on a one-thread pool. Beside them, one thread each: the
//! groups `line-square` (1D estimators) and `polygon-9` (a polygon of more vertices than the
//! branch-free polygon kernel holds). Run:
//! `cargo bench --bench estimators -- --warm-up-time 1 --measurement-time 3`
//! (results, machine and date in docs/performance.md).
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use mclab::catalog::cases::{self, Case};
use mclab::catalog::estimators;
use mclab::estimator::run::run;
use mclab::params::Params;
use mclab::points::PointSet;
use std::hint::black_box;

const SAMPLES: u64 = 1 << 20;
const SEED: u64 = 0x5eed_be9c;

/// This process's CPU time (user + system, all threads) in seconds, from `/proc/self/stat`
/// (fields 14 and 15, clock ticks of 10 ms); `None` off Linux.
fn process_cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    let rest = &stat[stat.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

/// CPU ns per sample of every estimator on one thread, over `CPU_SAMPLES` samples: unlike
/// criterion's wall-clock medians, not inflated when other processes share the cores.
fn cpu_table(case: &Case, params: &Params) {
    const CPU_SAMPLES: u64 = 1 << 24;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    for name in estimators::applicable_names(case) {
        let e = estimators::build(case, name, params).unwrap();
        let Some(t0) = process_cpu_seconds() else {
            return;
        };
        black_box(pool.install(|| run(&e, PointSet::Independent, CPU_SAMPLES, SEED)));
        let t1 = process_cpu_seconds().unwrap_or(t0);
        println!(
            "cpu-time disk/{name:<20} {:>8.2} ns/sample (1 thread)",
            (t1 - t0) * 1e9 / CPU_SAMPLES as f64
        );
    }
}

/// The budget's disk: `mclab estimate disk --param radius=0.5 --param center=0,0,1`.
const BUDGET_DISK: [(&str, &str); 2] = [("radius", "0.5"), ("center", "0,0,1")];

/// The five estimators of the budget table, each on 1 and 2 threads.
const BUDGET_ESTIMATORS: [&str; 5] = [
    "light-area",
    "cosine-hemisphere",
    "uniform-hemisphere",
    "mis-balance",
    "mis-power",
];

fn benches(c: &mut Criterion) {
    let params = Params::from_pairs(BUDGET_DISK);
    let case = cases::build("disk", &params).unwrap();
    cpu_table(&case, &params);
    let mut g = c.benchmark_group("disk-r0.5-d1");
    g.throughput(Throughput::Elements(SAMPLES));
    g.sample_size(10);
    for name in BUDGET_ESTIMATORS {
        let e = estimators::build(&case, name, &params).unwrap();
        for threads in [1usize, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            g.bench_function(format!("{name}/{threads}t"), |b| {
                b.iter(|| pool.install(|| black_box(run(&e, PointSet::Independent, SAMPLES, SEED))))
            });
        }
    }
    g.finish();
}

/// The 9-gon of `tests/estimator_batch.rs` (more vertices than the polygon's branch-free
/// kernel holds: its case kernel walks the edges).
const NONAGON: &str = "1,0,2;0.766,-0.643,2;0.174,-0.985,2;-0.5,-0.866,2;-0.94,-0.342,2;\
                       -0.94,0.342,2;-0.5,0.866,2;0.174,0.985,2;0.766,0.643,2";

/// Batch loops beside the disk's, one thread: a 1D estimator (`uniform` on `square`, a
/// loop that vectorises; `ideal` on `square`, one calling `cbrt`) and two estimators on the
/// 9-gon (`cosine-hemisphere`, `mis-one-sample`).
fn batch_loop_benches(c: &mut Criterion) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let mut bench = |group: &str, case: &str, pairs: &[(&str, &str)], names: &[&str]| {
        let params = Params::from_pairs(pairs.iter().copied());
        let case = cases::build(case, &params).unwrap();
        let mut g = c.benchmark_group(group);
        g.throughput(Throughput::Elements(SAMPLES));
        g.sample_size(10);
        for name in names {
            let e = estimators::build(&case, name, &params).unwrap();
            g.bench_function(format!("{name}/1t"), |b| {
                b.iter(|| pool.install(|| black_box(run(&e, PointSet::Independent, SAMPLES, SEED))))
            });
        }
        g.finish();
    };
    bench("line-square", "square", &[], &["uniform", "ideal"]);
    bench(
        "polygon-9",
        "polygon",
        &[("vertices", NONAGON)],
        &["cosine-hemisphere", "mis-one-sample"],
    );
}

criterion_group!(estimator_benches, benches, batch_loop_benches);
criterion_main!(estimator_benches);
