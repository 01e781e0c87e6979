//! Criterion benches: ns per sample of every estimator on the default disk case
//! (`center = 0,0,2`, `radius = 0.5`), the whole sample loop included (points, estimator,
//! moments); light-area also on 1 and 2 threads. Budget: light-area ≤ 15 ns per sample on
//! one thread, ≥ 1.8× faster on two. Run:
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

fn benches(c: &mut Criterion) {
    let params = Params::default();
    let case = cases::build("disk", &params).unwrap();
    cpu_table(&case, &params);
    let mut g = c.benchmark_group("disk");
    g.throughput(Throughput::Elements(SAMPLES));
    g.sample_size(10);
    for threads in [1usize, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        for name in estimators::applicable_names(&case) {
            if threads == 2 && name != "light-area" {
                continue;
            }
            let e = estimators::build(&case, name, &params).unwrap();
            g.bench_function(format!("{name}/{threads}t"), |b| {
                b.iter(|| pool.install(|| black_box(run(&e, PointSet::Independent, SAMPLES, SEED))))
            });
        }
    }
    g.finish();
}

criterion_group!(estimator_benches, benches);
criterion_main!(estimator_benches);
