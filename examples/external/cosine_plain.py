#!/usr/bin/env python3
"""Cosine-weighted hemisphere sampler for `mclab warp-test --external`, in plain Python.

mclab warp-test --external 'python3 examples/external/cosine_plain.py' --domain hemisphere
"""
import math
import sys

for header in sys.stdin:
    words = header.split()
    if not words:
        continue
    n = int(words[-1])
    answer = []
    for _ in range(n):
        v = [float(t) for t in sys.stdin.readline().split()]
        if words[0] == "sample":  # u0 u1 -> x y z pdf (Malley: r = sqrt(u0), phi = 2 pi u1)
            r, phi = math.sqrt(v[0]), 2 * math.pi * v[1]
            z = math.sqrt(max(0.0, 1 - v[0]))
            answer.append(f"{r * math.cos(phi)!r} {r * math.sin(phi)!r} {z!r} {z / math.pi!r}")
        else:  # x y z -> pdf
            answer.append(repr(max(v[2], 0.0) / math.pi))
    sys.stdout.write("\n".join(answer) + "\n")
    sys.stdout.flush()
