#!/usr/bin/env python3
"""NumPy peer of `mclab estimate disk --param radius=0.5 --param center=0,0,1`.

The five disk estimators of benches/estimators.rs, written as whole-array NumPy code on the
same case: irradiance at the origin (receiver normal +z) from a one-sided Lambertian disk of
radius 0.5, radiance 1, centred at (0, 0, 1) and facing the origin (normal -z). The exact
value is E = pi * r^2 / (h^2 + r^2) = pi/5 (Howell B-12). Each estimator draws its uniform
numbers with NumPy's default generator (PCG64) inside the timed region, as mclab draws its
points inside `mclab estimate`, and reduces to the mean and the sum of squares.

Prints one line per estimator: the name, ns per sample (the best of `--repeat` runs), the
mean and its standard error. One thread: NumPy's element-wise kernels are single-threaded;
the BLAS thread variables are pinned to 1 anyway.

    python3 benches/peers/numpy_estimators.py [--samples 4000000] [--repeat 3] [--seed 1]
"""

import argparse
import os

for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(var, "1")

import time  # noqa: E402

import numpy as np  # noqa: E402

RADIUS = 0.5
HEIGHT = 1.0
RADIANCE = 1.0
AREA = np.pi * RADIUS * RADIUS
PDF_AREA = 1.0 / AREA
EXACT = np.pi * RADIUS**2 / (HEIGHT**2 + RADIUS**2)


def cosine_directions(u0, u1):
    """Malley's method: a uniform disk point (polar map) lifted to the hemisphere."""
    r = np.sqrt(u0)
    phi = 2.0 * np.pi * u1
    x = r * np.cos(phi)
    y = r * np.sin(phi)
    z = np.sqrt(np.maximum(0.0, 1.0 - u0))
    return x, y, z


def uniform_directions(u0, u1):
    """Uniform on the hemisphere: z = u0, azimuth 2 pi u1."""
    z = u0
    s = np.sqrt(np.maximum(0.0, 1.0 - z * z))
    phi = 2.0 * np.pi * u1
    return s * np.cos(phi), s * np.sin(phi), z


def disk_hit(x, y, z):
    """Distance along (x, y, z) to the disk's plane z = HEIGHT, and whether the disk is hit
    (the emitting side faces the origin, so every hit is on it)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        t = HEIGHT / z
    hit = (z > 0.0) & ((t * x) ** 2 + (t * y) ** 2 <= RADIUS * RADIUS)
    return t, hit


def light_points(u0, u1):
    """Uniform points on the disk (polar map) and their direction cosines from the origin."""
    r = RADIUS * np.sqrt(u0)
    phi = 2.0 * np.pi * u1
    px = r * np.cos(phi)
    py = r * np.sin(phi)
    d2 = px * px + py * py + HEIGHT * HEIGHT
    return d2, HEIGHT / np.sqrt(d2)


def light_area(rng, n):
    u = rng.random((2, n))
    d2, cos = light_points(u[0], u[1])
    # L cos(theta) cos(theta') / (pdf_A d^2), both cosines h/d.
    return RADIANCE * cos * cos / (PDF_AREA * d2)


def cosine_hemisphere(rng, n):
    u = rng.random((2, n))
    x, y, z = cosine_directions(u[0], u[1])
    _, hit = disk_hit(x, y, z)
    return np.where(hit, RADIANCE * np.pi, 0.0)


def uniform_hemisphere(rng, n):
    u = rng.random((2, n))
    x, y, z = uniform_directions(u[0], u[1])
    _, hit = disk_hit(x, y, z)
    return np.where(hit, RADIANCE * z * 2.0 * np.pi, 0.0)


def mis(rng, n, power):
    u = rng.random((4, n))
    # Cosine branch: f = L z, p_cos = z/pi, p_light = pdf_A t^2 / cos(theta'), cos = z.
    x, y, z = cosine_directions(u[0], u[1])
    t, hit = disk_hit(x, y, z)
    p_cos = z / np.pi
    with np.errstate(divide="ignore", invalid="ignore"):
        p_light = np.where(hit, PDF_AREA * t * t / z, 0.0)
        f = np.where(hit, RADIANCE * z, 0.0)
        if power:
            w = p_cos * p_cos / (p_cos * p_cos + p_light * p_light)
        else:
            w = p_cos / (p_cos + p_light)
        ya = np.where(hit, f / p_cos * w, 0.0)
    # Light branch: a point on the disk, p_light = pdf_A d^2 / cos(theta'), p_cos = cos/pi.
    d2, cos = light_points(u[2], u[3])
    p_light = PDF_AREA * d2 / cos
    p_cos = cos / np.pi
    f = RADIANCE * cos
    if power:
        w = p_light * p_light / (p_light * p_light + p_cos * p_cos)
    else:
        w = p_light / (p_light + p_cos)
    yb = f / p_light * w
    return ya + yb


ESTIMATORS = {
    "light-area": light_area,
    "cosine-hemisphere": cosine_hemisphere,
    "uniform-hemisphere": uniform_hemisphere,
    "mis-balance": lambda rng, n: mis(rng, n, power=False),
    "mis-power": lambda rng, n: mis(rng, n, power=True),
}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=4_000_000)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    n = args.samples
    print(f"numpy {np.__version__}, {n} samples, best of {args.repeat}; exact {EXACT:.12f}")
    for name, f in ESTIMATORS.items():
        best = float("inf")
        for r in range(args.repeat):
            rng = np.random.default_rng([args.seed, r])
            t0 = time.perf_counter()
            y = f(rng, n)
            mean = y.mean()
            second = np.dot(y, y) / n
            best = min(best, time.perf_counter() - t0)
        se = np.sqrt(max(second - mean * mean, 0.0) / (n - 1))
        print(f"{name:<20} {best * 1e9 / n:8.2f} ns/sample   mean {mean:.6f} ± {se:.6f}")


if __name__ == "__main__":
    main()
