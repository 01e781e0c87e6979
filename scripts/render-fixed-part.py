#!/usr/bin/env python3
"""A render's fixed part: `mclab render --json` at several spp, its cost split into a part
per spp and a part per render.

For each integrator and spp it runs the render `--repeats` times (binaries interleaved when
several are given, so they share the machine's load alike) and prints the medians of:
`seconds` (the render as `--json` reports it), the sum of the timed passes' seconds
(`pieces`), the process's CPU time (user + system, `getrusage` of the child) and its minor
page faults. Then, per binary, the straight line through the medians at the lowest and the
highest spp: its slope (seconds per spp) and its intercept (the fixed part per render, in
seconds and CPU seconds).

    python3 scripts/render-fixed-part.py target/release/mclab
    python3 scripts/render-fixed-part.py OLD,NEW --spp 16,64,256 --integrators light,bsdf \\
        --repeats 5 --threads 1

`--set light.radius=0.2` and `integrator.max_depth` 1 for `light` and `bsdf`, 5 for `nee`
and `mis` (the pairing with Mitsuba 3 of benches/peers/mitsuba_shadow.py) are always set;
the scene is experiments/scenes/shadow.toml. Wall-clock figures on a shared machine are
rough: CPU time and minor faults are steadier.
"""

import argparse
import json
import os
import pathlib
import resource
import statistics
import subprocess
import tempfile

ROOT = pathlib.Path(__file__).resolve().parent.parent


def run(binary, integrator, spp, threads, out):
    env = dict(os.environ)
    if threads:
        env["RAYON_NUM_THREADS"] = str(threads)
    depth = 5 if integrator in ("nee", "mis") else 1
    args = [binary, "render", str(ROOT / "experiments/scenes/shadow.toml"),
            "--integrator", integrator, "--spp", str(spp), "--set", "light.radius=0.2",
            "--set", f"integrator.max_depth={depth}", "--out", out, "--json"]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    done = subprocess.run(args, env=env, capture_output=True, text=True, check=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    j = json.loads(done.stdout)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    passes = sum(p["seconds"] for p in j["pieces"])
    return j["seconds"], passes, cpu, after.ru_minflt - before.ru_minflt


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("binaries", help="comma-separated mclab binaries")
    ap.add_argument("--spp", default="16,64,256")
    ap.add_argument("--integrators", default="light,bsdf,nee,mis")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--threads", type=int, default=0, help="RAYON_NUM_THREADS (0: all)")
    a = ap.parse_args()
    binaries = a.binaries.split(",")
    spps = sorted(int(s) for s in a.spp.split(","))
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "render.pfm")
        for it in a.integrators.split(","):
            med = {}
            for spp in spps:
                runs = {b: [] for b in binaries}
                for _ in range(a.repeats):
                    for b in binaries:
                        runs[b].append(run(b, it, spp, a.threads, out))
                for b in binaries:
                    m = [statistics.median(r[k] for r in runs[b]) for k in range(4)]
                    med[(b, spp)] = m
                    print(f"{it} {spp:5d} spp {b}: seconds {m[0]:.4f} passes {m[1]:.4f} "
                          f"cpu {m[2]:.4f} minflt {m[3]:.0f}", flush=True)
            lo, hi = spps[0], spps[-1]
            for b in binaries:
                if hi == lo:
                    break
                (s0, _, c0, _), (s1, _, c1, _) = med[(b, lo)], med[(b, hi)]
                slope, cslope = (s1 - s0) / (hi - lo), (c1 - c0) / (hi - lo)
                print(f"{it} {b}: {slope * 1e3:.3f} ms a spp, fixed {(s0 - slope * lo) * 1e3:.1f} ms; "
                      f"CPU {cslope * 1e3:.3f} ms a spp, fixed {(c0 - cslope * lo) * 1e3:.1f} ms",
                      flush=True)


if __name__ == "__main__":
    main()
