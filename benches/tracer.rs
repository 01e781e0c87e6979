//! The tracer's speed.
//!
//! `tracer/shadow-256` and `tracer/shadow-256-cpu`: samples per second of each integrator on
//! `shadow.toml` at 256 × 256, 4 spp, on all threads (`nee` and `mis` with `max_depth = 5`,
//! i.e. five bounces); `tracer/shadow-256` is criterion's wall clock, `-cpu` the process's
//! CPU time (`CLOCK_PROCESS_CPUTIME_ID`, every thread), so its throughput is samples per
//! CPU-second and does not depend on what else the machine runs; twice it is the rate of two
//! fully busy threads. The side-by-side peer is `benches/peers/mitsuba_shadow.py`.
//!
//! `tracer/rays/SCENE`: rays per second (camera, continuation and shadow rays, as
//! `mclab render --json` counts them) of each integrator on each shipped scene at 128 × 128,
//! 4 spp, `max_depth = 5`, on all threads; the throughput is the render's ray count, which
//! depends on the seed alone. Comparing each row with its `shadow` row is the bench table of
//! docs/performance.md.
//!
//! Run: `cargo bench --bench tracer -- --warm-up-time 1 --measurement-time 3`.

use criterion::measurement::{Measurement, ValueFormatter};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use mclab::tracer::integrator::{Integrator, IntegratorKind, Mutant};
use mclab::tracer::render::render;
use mclab::tracer::scene::Scene;
use std::hint::black_box;
use std::path::Path;

const SPP: u64 = 4;

fn bench<M: Measurement>(c: &mut Criterion<M>, group: &str) {
    let scene = Scene::load(
        Path::new("experiments/scenes/shadow.toml"),
        &["integrator.max_depth=5".to_string()],
    )
    .unwrap();
    let pixels = scene.camera.width as u64 * scene.camera.height as u64;
    let mut g = c.benchmark_group(group);
    g.sample_size(10);
    g.throughput(Throughput::Elements(pixels * SPP));
    for kind in IntegratorKind::ALL {
        let it = Integrator {
            kind,
            settings: scene.settings,
            mutant: Mutant::None,
        };
        g.bench_function(kind.name(), |b| {
            b.iter(|| black_box(render(&scene, &it, SPP, 1, &|| {})))
        });
    }
    g.finish();
}

fn wall(c: &mut Criterion) {
    bench(c, "tracer/shadow-256");
}

/// The shipped scenes of `experiments/scenes/`.
const SCENES: [&str; 6] = [
    "shadow",
    "cornell",
    "veach-mis",
    "caustic",
    "environment",
    "point-light",
];

/// Rays per second of every integrator on every shipped scene (module documentation).
fn rays(c: &mut Criterion) {
    const RAYS_SPP: u64 = 4;
    for name in SCENES {
        let path = format!("experiments/scenes/{name}.toml");
        let sets = [
            "camera.width=128".to_string(),
            "camera.height=128".to_string(),
            "integrator.max_depth=5".to_string(),
        ];
        let scene = Scene::load(Path::new(&path), &sets).unwrap();
        let mut g = c.benchmark_group(format!("tracer/rays/{name}"));
        g.sample_size(10);
        for kind in IntegratorKind::ALL {
            let it = Integrator {
                kind,
                settings: scene.settings,
                mutant: Mutant::None,
            };
            let n = render(&scene, &it, RAYS_SPP, 1, &|| {}).rays;
            g.throughput(Throughput::Elements(n));
            g.bench_function(kind.name(), |b| {
                b.iter(|| black_box(render(&scene, &it, RAYS_SPP, 1, &|| {})))
            });
        }
        g.finish();
    }
}

fn cpu(c: &mut Criterion<CpuTime>) {
    bench(c, "tracer/shadow-256-cpu");
}

/// CPU time of the whole process (all threads), in nanoseconds.
pub struct CpuTime;

#[repr(C)]
struct Timespec {
    tv_sec: i64,
    tv_nsec: i64,
}

unsafe extern "C" {
    fn clock_gettime(clock: i32, tp: *mut Timespec) -> i32;
}

/// Linux's `CLOCK_PROCESS_CPUTIME_ID`.
const CLOCK_PROCESS_CPUTIME_ID: i32 = 2;

fn process_cpu_ns() -> f64 {
    let mut t = Timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `t` is a valid, writable timespec; the call only writes it.
    let rc = unsafe { clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &mut t) };
    assert_eq!(rc, 0, "clock_gettime(CLOCK_PROCESS_CPUTIME_ID) failed");
    t.tv_sec as f64 * 1e9 + t.tv_nsec as f64
}

impl Measurement for CpuTime {
    type Intermediate = f64;
    type Value = f64;

    fn start(&self) -> f64 {
        process_cpu_ns()
    }

    fn end(&self, start: f64) -> f64 {
        process_cpu_ns() - start
    }

    fn add(&self, a: &f64, b: &f64) -> f64 {
        a + b
    }

    fn zero(&self) -> f64 {
        0.0
    }

    fn to_f64(&self, v: &f64) -> f64 {
        *v
    }

    fn formatter(&self) -> &dyn ValueFormatter {
        &CpuFormatter
    }
}

/// Formats CPU nanoseconds, and throughput per CPU-second.
struct CpuFormatter;

impl ValueFormatter for CpuFormatter {
    fn scale_values(&self, typical: f64, values: &mut [f64]) -> &'static str {
        let (factor, unit) = if typical < 1e3 {
            (1.0, "cpu-ns")
        } else if typical < 1e6 {
            (1e-3, "cpu-µs")
        } else if typical < 1e9 {
            (1e-6, "cpu-ms")
        } else {
            (1e-9, "cpu-s")
        };
        for v in values {
            *v *= factor;
        }
        unit
    }

    fn scale_throughputs(
        &self,
        _typical: f64,
        throughput: &Throughput,
        values: &mut [f64],
    ) -> &'static str {
        let n = match *throughput {
            Throughput::Elements(n)
            | Throughput::Bytes(n)
            | Throughput::BytesDecimal(n)
            | Throughput::Bits(n)
            | Throughput::ElementsAndBytes { elements: n, .. } => n,
        } as f64;
        for v in values {
            *v = n * 1e9 / *v / 1e6;
        }
        "M/cpu-s"
    }

    fn scale_for_machines(&self, _values: &mut [f64]) -> &'static str {
        "cpu-ns"
    }
}

criterion_group!(wall_clock, wall, rays);
criterion_group! {
    name = cpu_time;
    config = Criterion::default().with_measurement(CpuTime);
    targets = cpu
}
criterion_main!(wall_clock, cpu_time);
