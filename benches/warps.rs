//! Criterion benches of every warp: ns per sample, random numbers included, one thread,
//! concrete types (no dynamic dispatch). One `sample` at a time draws `u` from one
//! Xoshiro256++ stream; the `batch` group draws a batch of 4096 points from eight streams
//! stepped together ([`StreamLanes::fill_points`]) and warps them with
//! [`Warp::sample_batch`] (one vectorised loop), the way the estimators run. Budget: cosine
//! hemisphere, concentric disk and cone ≤ 10 ns per sample. `rng` alone is the cost of
//! drawing `u`, for reference.
//!
//! Run: `cargo bench --bench warps -- --warm-up-time 1 --measurement-time 2` (results,
//! machine and date in docs/performance.md).

use criterion::{Criterion, criterion_group, criterion_main};
use glam::{DVec2, DVec3};
use mclab::points::lanes::StreamLanes;
use mclab::points::stream::{batch_rng, uniform};
use mclab::warp::Warp;
use mclab::warp::alias::AliasTable;
use mclab::warp::cone::UniformCone;
use mclab::warp::disk::{DiskArea, UniformDiskConcentric, UniformDiskPolar};
use mclab::warp::hemisphere::{CosineHemisphere, CosineHemisphereInversion, UniformHemisphere};
use mclab::warp::interval::{Linear, Tent, TruncatedExponential};
use mclab::warp::lobe::CosinePowerLobe;
use mclab::warp::rectangle::UniformParallelogram;
use mclab::warp::sphere::{SphereArea, SphereSolidAngle, UniformSphere};
use mclab::warp::spherical_rectangle::SphericalRectangle;
use mclab::warp::spherical_triangle::SphericalTriangle;
use mclab::warp::tabulated::{Tabulated1D, Tabulated2D};
use mclab::warp::triangle::UniformTriangle;
use std::hint::black_box;
use std::time::Duration;

/// Seed of the benches' uniform stream.
const SEED: u64 = 0x5eed_be4c;

/// The benched spherical triangle: the catalog's default vertices, seen from the origin.
fn spherical_triangle() -> SphericalTriangle {
    SphericalTriangle::new(
        DVec3::ZERO,
        DVec3::new(-0.5, -0.5, 1.0),
        DVec3::new(0.5, -0.5, 1.0),
        DVec3::new(0.0, 0.5, 1.0),
    )
    .unwrap()
}

/// The benched spherical rectangle: the unit square at height 1, seen from the origin.
fn spherical_rectangle() -> SphericalRectangle {
    SphericalRectangle::new(DVec3::ZERO, DVec3::Z, DVec3::X, DVec3::Y).unwrap()
}

fn bench_2d<W: Warp<U = DVec2>>(c: &mut Criterion, name: &str, w: &W) {
    let mut rng = batch_rng(SEED, 0);
    c.bench_function(name, |b| {
        b.iter(|| {
            let u = DVec2::new(uniform(&mut rng), uniform(&mut rng));
            black_box(w.sample(u))
        })
    });
}

/// A batch of [`BATCH`] points and the samples they warp to.
fn batch_buffers<W: Warp<U = DVec2>>() -> (Vec<DVec2>, Vec<mclab::warp::Sampled<W::X>>)
where
    W::X: Copy + Default,
{
    let empty = mclab::warp::Sampled {
        x: W::X::default(),
        pdf: 0.0,
    };
    (vec![DVec2::ZERO; BATCH], vec![empty; BATCH])
}

/// Criterion's view of [`cpu_batch`]: one iteration draws a batch of [`BATCH`] points and
/// warps them with [`Warp::sample_batch`]; the throughput line gives samples per second.
fn bench_batch<W: Warp<U = DVec2>>(c: &mut Criterion, name: &str, w: &W)
where
    W::X: Copy + Default,
{
    let mut lanes = StreamLanes::batches(SEED, 3);
    let (mut u, mut out) = batch_buffers::<W>();
    let mut g = c.benchmark_group("batch");
    g.throughput(criterion::Throughput::Elements(BATCH as u64));
    g.bench_function(name, |b| {
        b.iter(|| {
            lanes.fill_points(&mut u);
            w.sample_batch(&u, &mut out);
            black_box(&out);
        })
    });
    g.finish();
}

fn bench_1d<W: Warp<U = f64>>(c: &mut Criterion, name: &str, w: &W) {
    let mut rng = batch_rng(SEED, 0);
    c.bench_function(name, |b| b.iter(|| black_box(w.sample(uniform(&mut rng)))));
}

/// This thread's CPU time (user + system) in seconds, from `/proc/thread-self/stat`
/// (fields 14 and 15, in clock ticks of 10 ms); `None` off Linux.
fn thread_cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/thread-self/stat").ok()?;
    let rest = &stat[stat.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

/// ns of CPU time per sample over `n` samples: unlike criterion's wall-clock medians, not
/// inflated when other processes share the cores.
fn cpu_ns<F: FnMut() -> f64>(name: &str, n: u64, mut f: F) {
    let Some(t0) = thread_cpu_seconds() else {
        return;
    };
    let mut acc = 0.0;
    for _ in 0..n {
        acc += f();
    }
    let t1 = thread_cpu_seconds().unwrap_or(t0);
    black_box(acc);
    println!(
        "cpu-time {name:<32} {:>8.2} ns/sample",
        (t1 - t0) * 1e9 / n as f64
    );
}

fn cpu_2d<W: Warp<U = DVec2>>(name: &str, w: &W, pdf_of: fn(&W, DVec2) -> f64) {
    let mut rng = batch_rng(SEED, 1);
    cpu_ns(name, CPU_SAMPLES, || {
        pdf_of(w, DVec2::new(uniform(&mut rng), uniform(&mut rng)))
    });
}

/// ns of CPU time per sample of `w` in batches of [`BATCH`]: the batch's points are drawn
/// first (from eight streams stepped together, [`StreamLanes::fill_points`], included in
/// the time), then warped in one loop by [`Warp::sample_batch`], the way the estimators run
/// (`estimator::run`).
fn cpu_batch<W: Warp<U = DVec2>>(name: &str, w: &W, x0: fn(&W::X) -> f64)
where
    W::X: Copy + Default,
{
    let mut lanes = StreamLanes::batches(SEED, 2);
    let (mut u, mut out) = batch_buffers::<W>();
    cpu_batches(&format!("{name} (batch)"), || {
        lanes.fill_points(&mut u);
        w.sample_batch(&u, &mut out);
        out.iter().map(|s| s.pdf + x0(&s.x)).sum::<f64>()
    });
}

/// Prints the CPU ns per sample of `CPU_SAMPLES / BATCH` calls of `batch`, each handling
/// [`BATCH`] samples (its result is accumulated so that nothing is optimised away).
fn cpu_batches<F: FnMut() -> f64>(name: &str, mut batch: F) {
    let batches = CPU_SAMPLES / BATCH as u64;
    let Some(t0) = thread_cpu_seconds() else {
        return;
    };
    let mut acc = 0.0;
    for _ in 0..batches {
        acc += batch();
    }
    let t1 = thread_cpu_seconds().unwrap_or(t0);
    black_box(acc);
    println!(
        "cpu-time {name:<32} {:>8.2} ns/sample",
        (t1 - t0) * 1e9 / (batches * BATCH as u64) as f64
    );
}

/// Points per batch of [`cpu_batch`].
const BATCH: usize = 4096;

/// Samples per CPU-time measurement (about 0.2–2 s of CPU for the slowest warps).
const CPU_SAMPLES: u64 = 20_000_000;

/// The budget warps (and the Malley/inversion pair, the lobe and the spherical polygons) by
/// CPU time; the sample's density is accumulated so that nothing is optimised away.
fn cpu_table() {
    let mut rng = batch_rng(SEED, 1);
    cpu_ns("rng (two uniforms)", CPU_SAMPLES, || {
        uniform(&mut rng) + uniform(&mut rng)
    });
    {
        let mut lanes = StreamLanes::batches(SEED, 4);
        let mut u = vec![DVec2::ZERO; BATCH];
        cpu_batches("rng lanes (two uniforms, batch)", || {
            lanes.fill_points(&mut u);
            u[BATCH - 1].x
        });
    }
    fn pdf_plus_x<W: Warp<U = DVec2, X = DVec3>>(w: &W, u: DVec2) -> f64 {
        let s = w.sample(u);
        s.pdf + s.x.x
    }
    fn pdf_plus_x2<W: Warp<U = DVec2, X = DVec2>>(w: &W, u: DVec2) -> f64 {
        let s = w.sample(u);
        s.pdf + s.x.x
    }
    cpu_2d(
        "uniform-disk-polar",
        &UniformDiskPolar::new(1.0).unwrap(),
        pdf_plus_x2,
    );
    cpu_2d(
        "uniform-disk-concentric",
        &UniformDiskConcentric::new(1.0).unwrap(),
        pdf_plus_x2,
    );
    cpu_2d("uniform-hemisphere", &UniformHemisphere, pdf_plus_x);
    cpu_2d("cosine-hemisphere (Malley)", &CosineHemisphere, pdf_plus_x);
    cpu_2d(
        "cosine-hemisphere-inversion",
        &CosineHemisphereInversion,
        pdf_plus_x,
    );
    cpu_2d(
        "uniform-cone 0.9",
        &UniformCone::new(0.9).unwrap(),
        pdf_plus_x,
    );
    cpu_2d(
        "cosine-power-lobe n=10",
        &CosinePowerLobe::new(10.0, DVec3::new(0.3, -0.2, 1.0)).unwrap(),
        pdf_plus_x,
    );
    cpu_2d("uniform-sphere", &UniformSphere, pdf_plus_x);
    cpu_2d("spherical-triangle", &spherical_triangle(), pdf_plus_x);
    cpu_2d("spherical-rectangle", &spherical_rectangle(), pdf_plus_x);
    let x3 = |x: &DVec3| x.x;
    let x2 = |x: &DVec2| x.x;
    cpu_batch(
        "uniform-disk-concentric",
        &UniformDiskConcentric::new(1.0).unwrap(),
        x2,
    );
    cpu_batch("cosine-hemisphere (Malley)", &CosineHemisphere, x3);
    cpu_batch(
        "cosine-hemisphere-inversion",
        &CosineHemisphereInversion,
        x3,
    );
    cpu_batch("uniform-cone 0.9", &UniformCone::new(0.9).unwrap(), x3);
    cpu_batch(
        "uniform-disk-polar",
        &UniformDiskPolar::new(1.0).unwrap(),
        x2,
    );
    cpu_batch("uniform-hemisphere", &UniformHemisphere, x3);
    cpu_batch("uniform-sphere", &UniformSphere, x3);
}

fn benches(c: &mut Criterion) {
    cpu_table();
    bench_batch(
        c,
        "uniform-disk-concentric",
        &UniformDiskConcentric::new(1.0).unwrap(),
    );
    bench_batch(c, "cosine-hemisphere (Malley)", &CosineHemisphere);
    bench_batch(c, "cosine-hemisphere-inversion", &CosineHemisphereInversion);
    bench_batch(c, "uniform-cone 0.9", &UniformCone::new(0.9).unwrap());
    let mut rng = batch_rng(SEED, 0);
    c.bench_function("rng (two uniforms)", |b| {
        b.iter(|| black_box(DVec2::new(uniform(&mut rng), uniform(&mut rng))))
    });
    {
        let mut lanes = StreamLanes::batches(SEED, 5);
        let mut u = vec![DVec2::ZERO; BATCH];
        let mut g = c.benchmark_group("batch");
        g.throughput(criterion::Throughput::Elements(BATCH as u64));
        g.bench_function("rng lanes (two uniforms)", |b| {
            b.iter(|| {
                lanes.fill_points(&mut u);
                black_box(&u);
            })
        });
        g.finish();
    }
    bench_2d(
        c,
        "uniform-disk-polar",
        &UniformDiskPolar::new(1.0).unwrap(),
    );
    bench_2d(
        c,
        "uniform-disk-concentric",
        &UniformDiskConcentric::new(1.0).unwrap(),
    );
    bench_2d(
        c,
        "uniform-disk-area",
        &DiskArea::new(DVec3::new(1.0, 2.0, 3.0), DVec3::new(0.3, -0.2, 1.0), 0.5).unwrap(),
    );
    bench_2d(c, "uniform-sphere", &UniformSphere);
    bench_2d(
        c,
        "uniform-sphere-area",
        &SphereArea::new(DVec3::new(1.0, 2.0, 3.0), 0.5).unwrap(),
    );
    bench_2d(c, "uniform-hemisphere", &UniformHemisphere);
    bench_2d(c, "cosine-hemisphere (Malley)", &CosineHemisphere);
    bench_2d(c, "cosine-hemisphere-inversion", &CosineHemisphereInversion);
    bench_2d(
        c,
        "cosine-power-lobe n=10",
        &CosinePowerLobe::new(10.0, DVec3::new(0.3, -0.2, 1.0)).unwrap(),
    );
    bench_2d(c, "uniform-cone 0.9", &UniformCone::new(0.9).unwrap());
    bench_2d(
        c,
        "uniform-triangle",
        &UniformTriangle::new(DVec3::ZERO, DVec3::X, DVec3::new(0.2, 1.0, 0.5)).unwrap(),
    );
    bench_2d(
        c,
        "uniform-rectangle",
        &UniformParallelogram::new(DVec3::ZERO, DVec3::X, DVec3::new(0.2, 1.0, 0.5)).unwrap(),
    );
    bench_2d(
        c,
        "sphere-solid-angle",
        &SphereSolidAngle::new(DVec3::ZERO, DVec3::new(0.0, 0.0, 2.0), 0.5).unwrap(),
    );
    bench_2d(c, "spherical-triangle", &spherical_triangle());
    bench_2d(c, "spherical-rectangle", &spherical_rectangle());
    bench_1d(c, "linear", &Linear::new(1.0, 3.0).unwrap());
    bench_1d(c, "tent", &Tent::new(1.0).unwrap());
    bench_1d(
        c,
        "exponential x_max=2",
        &TruncatedExponential::new(1.0, 2.0).unwrap(),
    );
    let table: Vec<f64> = (0..256).map(|i| 1.0 + (i as f64 * 0.37).sin()).collect();
    let table_2d: Vec<f64> = (0..2048).map(|i| 1.0 + (i as f64 * 0.37).sin()).collect();
    bench_1d(
        c,
        "tabulated-1d (256)",
        &Tabulated1D::new(&table, 0.0, 1.0).unwrap(),
    );
    bench_2d(
        c,
        "tabulated-2d (64x32)",
        &Tabulated2D::new(&table_2d, 64, 32).unwrap(),
    );
    bench_1d(c, "alias (256)", &AliasTable::new(&table).unwrap());
}

criterion_group! {
    name = warps;
    config = Criterion::default()
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(1))
        .sample_size(20);
    targets = benches
}
criterion_main!(warps);
