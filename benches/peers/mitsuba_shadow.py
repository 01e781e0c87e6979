#!/usr/bin/env python3
"""Samples per second of Mitsuba 3 (LLVM variant) on mclab's shadow scene, for the side-by-side
comparison with `mclab render experiments/scenes/shadow.toml` (docs/scenes.md).

The scene is experiments/scenes/shadow.toml built with Mitsuba's dict API: a 40 × 40 diffuse
ground (albedo 0.5, one-sided) at z = 0, a 1 × 1 two-sided diffuse blocker (albedo 0.5) at
z = 1, a one-sided disk emitter of radiance 10 facing down at z = 3 (radius `--radius`,
default 0.2, as `--set light.radius=0.2`), a pinhole camera at (0, -4, 2.6) looking at the
origin, 45° field of view, a box filter, an independent sampler.

Each mclab integrator is paired with the nearest Mitsuba integrator:

  mclab `light`           Mitsuba `direct`, emitter_samples = 1, bsdf_samples = 0
  mclab `bsdf`, depth 1   Mitsuba `direct`, emitter_samples = 0, bsdf_samples = 1
  mclab `nee`,  depth D   Mitsuba `path`, max_depth = D + 1 (see below)
  mclab `mis`,  depth D   Mitsuba `path`, max_depth = D + 1

Where they differ: mclab traces one channel in f64, Mitsuba three (RGB) in f32. mclab's
`max_depth` counts scattering vertices, Mitsuba's counts path segments, hence D + 1. Mitsuba's
`path` always combines light and BSDF sampling by MIS, so it is mclab's `mis`; mclab's `nee`
traces the same rays with no MIS weights (the same work less the two densities per vertex).
Mitsuba has no BSDF-only path tracer, so `bsdf` is compared at one bounce only. Mitsuba's
roulette starts at `rr_depth` (set to 3, mclab's `rr_start`) with survival probability
`min(max(β)·η², 0.95)` of the path throughput; mclab's is `clamp(w, 0.05, 0.95)` of the
vertex's own weight. Mitsuba's `direct` traces its emitter and BSDF samples once per
camera sample as mclab does.

Timing: each configuration is rendered once untimed (it compiles and caches the kernel), then
`--repeats` times timed; the best rate is printed. Wall-clock, on all threads Mitsuba uses
(`--threads`, default all). Prints one line per configuration: name, samples/s, seconds.

Usage: python3 benches/peers/mitsuba_shadow.py [--spp 64] [--size 256] [--radius 0.2]
       [--depth 5] [--repeats 3] [--threads N] [--json]
"""

import argparse
import json
import time

import mitsuba as mi


def shadow_scene(size, radius, integrator):
    """The shadow scene (see the module docstring) with `integrator` (a dict)."""
    import drjit as dr  # noqa: F401  (imported after set_variant)

    T = mi.ScalarTransform4f
    return mi.load_dict(
        {
            "type": "scene",
            "integrator": integrator,
            "sensor": {
                "type": "perspective",
                "fov": 45.0,
                "fov_axis": "y",
                "to_world": T().look_at(origin=[0, -4, 2.6], target=[0, 0, 0], up=[0, 0, 1]),
                "film": {
                    "type": "hdrfilm",
                    "width": size,
                    "height": size,
                    "rfilter": {"type": "box"},
                    "pixel_format": "rgb",
                },
                "sampler": {"type": "independent", "sample_count": 1},
            },
            # Mitsuba's rectangle is [-1, 1]² in z = 0 facing +z: scaled by half the edge.
            "ground": {
                "type": "rectangle",
                "to_world": T().scale([20.0, 20.0, 1.0]),
                "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": 0.5}},
            },
            "blocker": {
                "type": "rectangle",
                "to_world": T().translate([0, 0, 1.0]) @ T().scale([0.5, 0.5, 1.0]),
                "bsdf": {
                    "type": "twosided",
                    "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": 0.5}},
                },
            },
            # Mitsuba's disk is the unit disk in z = 0 facing +z: turned to face -z.
            "light": {
                "type": "disk",
                "to_world": T().translate([0, 0, 3.0])
                @ T().rotate(axis=[1, 0, 0], angle=180.0)
                @ T().scale([radius, radius, 1.0]),
                "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": 0.0}},
                "emitter": {"type": "area", "radiance": {"type": "rgb", "value": 10.0}},
            },
        }
    )


def configurations(depth):
    """(name, Mitsuba integrator dict) for each mclab integrator (module docstring)."""
    return [
        ("light", {"type": "direct", "emitter_samples": 1, "bsdf_samples": 0}),
        ("bsdf-depth1", {"type": "direct", "emitter_samples": 0, "bsdf_samples": 1}),
        (
            f"path-depth{depth}",
            {"type": "path", "max_depth": depth + 1, "rr_depth": 3},
        ),
    ]


def rate(scene, spp, size, repeats):
    """The best samples/s of `repeats` timed renders after one untimed one."""
    import drjit as dr

    dr.eval(mi.render(scene, spp=spp, seed=0))
    dr.sync_thread()
    best = None
    for r in range(repeats):
        t0 = time.perf_counter()
        img = mi.render(scene, spp=spp, seed=r + 1)
        dr.eval(img)
        dr.sync_thread()
        dt = time.perf_counter() - t0
        best = dt if best is None else min(best, dt)
    return size * size * spp / best, best


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--spp", type=int, default=64)
    ap.add_argument("--size", type=int, default=256)
    ap.add_argument("--radius", type=float, default=0.2)
    ap.add_argument("--depth", type=int, default=5, help="mclab's max_depth")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--threads", type=int, default=0, help="0: all")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    for name, value in [("--spp", a.spp), ("--size", a.size), ("--depth", a.depth),
                        ("--repeats", a.repeats)]:
        if value < 1:
            ap.error(f"{name}: must be an integer >= 1, got {value}")
    if not (a.radius > 0.0):
        ap.error(f"--radius: must be > 0, got {a.radius}")
    mi.set_variant("llvm_ad_rgb")
    import drjit as dr

    if a.threads > 0:
        dr.set_thread_count(a.threads)
    rows = []
    for name, integ in configurations(a.depth):
        scene = shadow_scene(a.size, a.radius, integ)
        sps, secs = rate(scene, a.spp, a.size, a.repeats)
        rows.append({"integrator": name, "samples_per_second": sps, "seconds": secs})
        if not a.json:
            print(f"{name:16s} {sps / 1e6:8.2f} M samples/s  ({secs:.3f} s, {a.spp} spp)")
    if a.json:
        print(json.dumps({"peer": f"mitsuba {mi.__version__} llvm_ad_rgb", "size": a.size,
                          "spp": a.spp, "radius": a.radius, "rows": rows}))


if __name__ == "__main__":
    main()
