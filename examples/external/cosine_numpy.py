#!/usr/bin/env python3
"""Cosine-weighted hemisphere sampler for `mclab warp-test --external` (NumPy, one batch per request).

mclab warp-test --external 'python3 examples/external/cosine_numpy.py' --domain hemisphere
"""
import sys
import numpy as np

inp, out = sys.stdin.buffer, sys.stdout
f32 = "--float32" in sys.argv                       # compute as a float32 renderer would
while header := inp.readline().split():
    n = int(header[-1])
    data = np.fromstring(b" ".join(inp.readline() for _ in range(n)).decode(), sep=" ")
    if header[0] == b"sample":                      # sample 2 N: u0 u1 -> x y z pdf
        u = data.reshape(n, 2)
        r, phi = np.sqrt(u[:, 0]), 2 * np.pi * u[:, 1]
        z = np.sqrt(np.maximum(0.0, 1 - u[:, 0]))
        rows = np.column_stack([r * np.cos(phi), r * np.sin(phi), z, z / np.pi])
        rows = rows.astype(np.float32).astype(float) if f32 else rows
    else:                                           # pdf N: x y z -> pdf
        rows = np.maximum(data.reshape(n, 3)[:, 2], 0.0)[:, None] / np.pi
    # %.17g reads back to the same double; one C-level format call for the whole batch.
    out.write(("%.17g " * (rows.shape[1] - 1) + "%.17g\n") * n % tuple(rows.ravel()))
    out.flush()
