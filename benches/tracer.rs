//! Samples per second of each integrator on `shadow.toml` at 256 × 256, 4 spp, on all
//! threads (`nee` and `mis` with `max_depth = 5`, i.e. five bounces). Budget (issue 4), both
//! threads of this 2-core machine: `light` ≥ 15 M samples/s, `nee` ≥ 6 M samples/s.
//!
//! Two groups: `tracer/shadow-256` is criterion's wall clock; `tracer/shadow-256-cpu`
//! measures the process's CPU time (`CLOCK_PROCESS_CPUTIME_ID`, every thread), so its
//! throughput is samples per CPU-second and does not depend on what else the machine runs;
//! twice it is the rate of two fully busy threads. Run:
//! `cargo bench --bench tracer -- --warm-up-time 1 --measurement-time 3`.
//!
//! Measured 2026-12-13 on this 2-core Xeon VM at 2.1 GHz while it was shared (load ≈ 7):
//! two-thread equivalents of CPU time, `2 × samples / CPU-s` of `mclab render shadow.toml
//! --spp 32 --set integrator.max_depth=5` under `perf stat -e task-clock`, best of 5,
//! builds interleaved; instructions per sample by callgrind (64² × 16 spp, whole process).
//! Wall clock at that load was meaningless (criterion: `light` 1.4 M/s, `nee` 1.0 M/s).
//!
//! | integrator | before (M/s, instr) | after (M/s, instr) |
//! |---|---:|---:|
//! | `hemisphere` | 5.6, 1464 | 7.4, 1299 |
//! | `bsdf` | 5.9, 1558 | 7.8, 1352 |
//! | `light` | 6.0, 1378 | 7.6, 1205 |
//! | `nee` (5 bounces) | 3.7, 2136 | 4.8, 1934 |
//! | `mis` (5 bounces) | 3.2, 2218 | 4.4, 1950 |
//!
//! On a quieter machine the "before" build gave 9.4 M (`light`) and 5.8 M (`nee`) by the
//! same method. Where `light`'s ~1200 instructions go (callgrind, per sample): the nearest-
//! hit loop over the three shapes and the shadow test (plane tests, inside tests, hit
//! record) ≈ 450; `math::sin_cos_2pi` for the light point's azimuth ≈ 80 (two 9-term
//! polynomials); the light sample's geometry ≈ 80; `Moments::push` ≈ 75; the render loop,
//! camera ray and five uniforms ≈ 140; bounds checks ≈ 45. No libm call or allocation
//! executes on this path (callgrind: `light::li` calls nothing); what remains is scalar
//! `DVec3` arithmetic on SSE2 (IPC ≈ 3), so the next factor needs fewer instructions, not
//! fewer stalls.
//!
//! Measured again at 13:45 UTC with the machine idle (load ≈ 1.4), this bench: wall clock,
//! 2 threads, `light` 6.0 M, `nee` 4.1 M, `hemisphere` 6.1 M, `bsdf` 6.2 M, `mis` 3.8 M
//! samples/s; CPU group `light` 4.1 M and `nee` 2.6 M samples per CPU-second. Both budgets
//! missed (`light` by 2.5×, `nee` by 1.5×).
//!
//! Session 3, 15:42–15:46 UTC, this bench under the lock but at load ≈ 5 (other builds), after
//! the wavefront path (`src/tracer/wavefront.rs`; `light` and `nee` on `shadow.toml`):
//! CPU-time group `light` 5.7 M (was 4.1), `nee` 2.6 M (was 2.6), `hemisphere` 3.8 M, `bsdf`
//! 3.9 M, `mis` 2.5 M samples per CPU-second; wall clock at that load meaningless (`light`
//! 3.5 M, `hemisphere` 2.5 M). Callgrind, render work per sample (64² × 16 spp): `light`
//! 1176 → 688 instructions, `nee` 1872 → 1524. Budgets still missed.
//!
//! Later in session 3, 16:12–16:15 UTC, this bench under the lock at load ≈ 2.5, after the wavefront
//! stages became kernels compiled per width with their arrays as separate arguments (they
//! vectorise; AVX-512 copy on this CPU): CPU-time group `light` 12.1 M (was 5.7), `nee` 6.1 M
//! (was 2.6), `hemisphere` 4.0 M, `bsdf` 4.0 M, `mis` 2.6 M samples per CPU-second; wall
//! clock (2 threads) `light` 18.1 M, `nee` 10.3 M samples/s. Callgrind (AVX2 copy: valgrind
//! has no AVX-512), work per sample (64² × 16 spp): `light` 681 → 409 instructions; `nee`
//! not measurable (valgrind 3.19 stops on a VEX `vmovq xmm, xmm` it does not decode).
//! Both budgets met.
//!
//! Idle (16:29–16:31 UTC, nothing else running), this bench: wall clock, 2 threads, `light`
//! 16.0 M (15.9–16.2), `nee` 10.0 M, `hemisphere` 6.8 M, `bsdf` 5.2 M, `mis` 4.4 M samples/s;
//! CPU-time group `light` 10.1 M, `nee` 5.4 M, `hemisphere` 3.6 M, `bsdf` 3.5 M, `mis` 2.4 M
//! samples per CPU-second. `mclab render … --spp 64 --set integrator.max_depth=5 --json`:
//! `light` 22.1 M, `nee` 9.4 M samples/s. Both budgets met.
//!
//! For scale, Mitsuba 3 on this machine: 2.7 M (direct, emitter sampling) and 1.7 M (path,
//! depth 5) with its scalar CPU build, 15–16 M and 5.8 M with its LLVM vectorised build.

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

criterion_group!(wall_clock, wall);
criterion_group! {
    name = cpu_time;
    config = Criterion::default().with_measurement(CpuTime);
    targets = cpu
}
criterion_main!(wall_clock, cpu_time);
