//! A merge holds its output, not its parts (docs/distributed.md, "Memory"): the peak of live
//! heap bytes while a render's parts are opened, read unit by unit and folded into the film
//! is the same for parts 8 times larger (8 times the spp, the same image), and grows with
//! the number of parts by at most a read buffer and a reader's state per part.
//!
//! Measured honestly: a counting global allocator records the peak of live heap bytes
//! during `open_set`, `assemble` and `finish`. A merge that held the parts (their lines, or
//! their units as JSON values) would grow by megabytes with the spp and fail. This file
//! holds one test so no other test allocates while it measures.

use mclab::shard::Shard;
use mclab::shard::image::{RenderJob, assemble, film_size};
use mclab::shard::set::{READ_BUFFER, open_set};
use mclab::tracer::integrator::{Integrator, IntegratorKind, Mutant};
use mclab::tracer::scene::Scene;
use std::path::{Path, PathBuf};
use std::sync::atomic::Ordering;

mod common;

#[path = "common/counting_alloc.rs"]
mod counting_alloc;
use counting_alloc::{LIVE, PEAK};

const SEED: u64 = 0x5eed_4e40;

/// Writes the `n` parts of a 32x32 render of the shadow scene at `spp` into `dir`; returns
/// their paths and total size.
fn write_parts(dir: &Path, spp: u64, n: u64) -> (Vec<PathBuf>, u64) {
    let sets = [
        "camera.width=32".to_string(),
        "camera.height=32".to_string(),
    ];
    let scene = Scene::load("experiments/scenes/shadow.toml".as_ref(), &sets).unwrap();
    let it = Integrator {
        kind: IntegratorKind::Nee,
        settings: scene.settings,
        mutant: Mutant::None,
    };
    let job = RenderJob {
        scene_name: "shadow",
        scene: &scene,
        integrator: &it,
        spp,
        seed: SEED,
    };
    let mut paths = Vec::new();
    let mut bytes = 0;
    for i in 1..=n {
        let p = dir.join(format!("p{spp}-{i}-of-{n}.json"));
        let f = std::io::BufWriter::new(std::fs::File::create(&p).unwrap());
        job.write_part_to(Shard { index: i, count: n }, f).unwrap();
        bytes += std::fs::metadata(&p).unwrap().len();
        paths.push(p);
    }
    (paths, bytes)
}

/// Peak live heap bytes above those at the start, while `paths` are merged into a film.
fn peak_merging(paths: &[PathBuf]) -> usize {
    let base = LIVE.load(Ordering::Relaxed);
    PEAK.store(base, Ordering::Relaxed);
    let (mut set, _) = open_set(paths).unwrap();
    let h = set.header().clone();
    let size = film_size(&h.run, h.units_total).unwrap();
    let (film, _, _) = assemble(size, &mut || set.next_unit()).unwrap();
    set.finish().unwrap();
    assert_eq!((film.width, film.height), (32, 32));
    drop((film, set));
    PEAK.load(Ordering::Relaxed) - base
}

#[test]
fn a_merge_holds_its_output_not_its_parts() {
    std::env::set_current_dir(env!("CARGO_MANIFEST_DIR")).unwrap();
    let dir = common::temp("parts");
    let (small, small_bytes) = write_parts(&dir, 64, 4);
    let (large, large_bytes) = write_parts(&dir, 512, 4);
    let (many, _) = write_parts(&dir, 64, 32);
    assert!(
        large_bytes >= 7 * small_bytes,
        "{small_bytes} B vs {large_bytes} B"
    );
    peak_merging(&small); // warm up
    let p_small = peak_merging(&small);
    let p_large = peak_merging(&large);
    let p_many = peak_merging(&many);
    println!(
        "peak live heap: {p_small} B merging {small_bytes} B of parts (64 spp, 4 parts), \
         {p_large} B merging {large_bytes} B (512 spp, 4 parts), {p_many} B (64 spp, 32 parts)"
    );
    assert!(
        p_large <= p_small + 64 * 1024,
        "the merge's peak heap grew from {p_small} B to {p_large} B with 8x the spp"
    );
    let per_part = READ_BUFFER + 4096;
    assert!(
        p_many <= p_small + 28 * per_part,
        "the merge's peak heap grew from {p_small} B to {p_many} B with 28 more parts"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
