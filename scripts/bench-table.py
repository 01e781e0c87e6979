#!/usr/bin/env python3
"""The criterion figures of the last `cargo bench` as docs/performance.md table rows.

Reads every `target/criterion/**/new/{benchmark,estimates}.json` that criterion wrote and
prints one Markdown row per benchmark: its id, the median time per iteration with
criterion's 95 % bootstrap interval of the median, the median per element where the bench
declares a throughput (`Throughput::Elements`), the machine (the CPU model from
/proc/cpuinfo and the vector width `mclab` would run at), the date the estimate was written,
and the command that reproduces it.

    python3 scripts/bench-table.py                      # print the table
    python3 scripts/bench-table.py --filter disk/       # only ids containing `disk/`
    python3 scripts/bench-table.py --update docs/performance.md

Criterion keeps the last estimate of every benchmark it ever ran: clear `target/criterion`
before a run to table only that run.

`--update` replaces the text between `<!-- bench-table:begin -->` and
`<!-- bench-table:end -->` in the given file (written to a temporary file in the same
folder, then renamed over it, so a failed run leaves the old file whole).
"""

import argparse
import datetime
import json
import os
import pathlib
import sys
import tempfile

BEGIN = "<!-- bench-table:begin -->"
END = "<!-- bench-table:end -->"


def machine() -> str:
    """`<cores> vCPU "<model>"`, with AVX-512 or AVX2 as `math::simd` would pick."""
    model, flags, cores = "unknown CPU", set(), 0
    try:
        for line in pathlib.Path("/proc/cpuinfo").read_text().splitlines():
            key, _, value = line.partition(":")
            key = key.strip()
            if key == "model name":
                model = value.strip()
                cores += 1
            elif key == "flags" and not flags:
                flags = set(value.split())
    except OSError:
        pass
    width = "AVX-512" if {"avx512f", "avx512dq"} <= flags else "AVX2" if "avx2" in flags else "SSE2"
    return f'{cores} vCPU "{model}", {width}'


def human_time(ns: float) -> str:
    for unit, scale in (("s", 1e9), ("ms", 1e6), ("µs", 1e3)):
        if ns >= scale:
            return f"{ns / scale:.3g} {unit}"
    return f"{ns:.3g} ns"


def rows(root: pathlib.Path, needle: str):
    for bench in sorted(root.glob("**/new/benchmark.json")):
        est_path = bench.with_name("estimates.json")
        try:
            meta = json.loads(bench.read_text())
            est = json.loads(est_path.read_text())
        except (OSError, ValueError):
            continue
        full_id = meta.get("full_id", "")
        if needle not in full_id:
            continue
        median = est["median"]
        lo = median["confidence_interval"]["lower_bound"]
        hi = median["confidence_interval"]["upper_bound"]
        per = "—"
        throughput = meta.get("throughput") or {}
        elements = throughput.get("Elements")
        if elements:
            per = f"{median['point_estimate'] / elements:.3g} ns"
        date = datetime.date.fromtimestamp(est_path.stat().st_mtime).isoformat()
        yield (
            f"| `{full_id}` | {human_time(median['point_estimate'])} "
            f"[{human_time(lo)}, {human_time(hi)}] | {per} | {date} | "
            f"`cargo bench -- '{full_id}'` |"
        )


def table(root: pathlib.Path, needle: str) -> str:
    body = list(rows(root, needle))
    head = [
        f"Machine: {machine()}. Median of criterion's samples, its 95 % interval of the "
        "median, and the median per element where the bench declares a throughput.",
        "",
        "| benchmark | median per iteration [95 %] | per element | date | command |",
        "|---|---:|---:|---|---|",
    ]
    return "\n".join(head + body) + "\n"


def update(path: pathlib.Path, text: str) -> None:
    old = path.read_text()
    start, end = old.find(BEGIN), old.find(END)
    if start < 0 or end < start:
        sys.exit(f"bench-table: {path} has no {BEGIN} … {END} block")
    new = old[: start + len(BEGIN)] + "\n" + text + old[end:]
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.")
    try:
        with os.fdopen(fd, "w") as f:
            f.write(new)
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--criterion", default="target/criterion", type=pathlib.Path)
    ap.add_argument("--filter", default="", help="only benchmark ids containing this text")
    ap.add_argument("--update", type=pathlib.Path, help="file whose bench-table block to replace")
    args = ap.parse_args()
    if not args.criterion.is_dir():
        sys.exit(f"bench-table: --criterion: no folder {args.criterion} (run `cargo bench` first)")
    text = table(args.criterion, args.filter)
    if args.update:
        update(args.update, text)
    else:
        sys.stdout.write(text)


if __name__ == "__main__":
    main()
