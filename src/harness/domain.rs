//! [`Domain`]: the support of a user's sampler — where its samples must land, in which
//! measure its pdf is a density, and how the chi-square runner charts it.
//!
//! Sample coordinates (contract): `x y z` for directions (`sphere`, `hemisphere`, `cone`),
//! `x y` for the planar domains (`disk`, `square`, `triangle`, in the plane's own
//! coordinates), `x` for the line (`interval`, `half-line`), `k` for `discrete`. In the
//! harness a sample is embedded in `DVec3` as the [`Chi2Chart`] embeds it: a plane point is
//! `(x, y, 0)`, a line point or index `(x, 0, 0)`.
//!
//! # Measures
//! Solid angle for directions (the sphere has `4π`), area for the plane, length for the line,
//! counting for `discrete`: the pdf a user's sampler returns is a density in this measure.

use crate::error::ParamError;
use crate::math::{Frame, TWO_PI};
use crate::params::{Params, parse_number};
use crate::stats::chart::Chi2Chart;
use crate::stats::chi2::Layout;
use glam::{DVec2, DVec3};
use std::f64::consts::PI;

/// The domain names `--domain` accepts (contract).
pub const DOMAIN_NAMES: &[&str] = &[
    "sphere",
    "hemisphere",
    "cone",
    "disk",
    "square",
    "triangle",
    "interval",
    "half-line",
    "discrete",
];

/// The largest `n` of a `discrete` domain.
pub const MAX_CATEGORIES: usize = 1 << 16;

/// The support of a sampler under test.
#[derive(Debug, Clone, PartialEq)]
pub enum Domain {
    /// Unit directions, solid angle measure `4π`.
    Sphere,
    /// Unit directions with `z ≥ 0`, measure `2π`.
    Hemisphere,
    /// Unit directions within `θ_max` of `axis` (`cos θ ≥ cos_theta_max`), measure
    /// `2π(1 − cos θ_max)`.
    Cone {
        /// `cos θ_max ∈ [−1, 1)`.
        cos_theta_max: f64,
        /// The cone's axis (unit).
        axis: DVec3,
    },
    /// The disk of `radius` about the origin of the plane, area `πr²`.
    Disk {
        /// Radius `> 0`.
        radius: f64,
    },
    /// The unit square `[0, 1]²`.
    Square,
    /// A triangle in the plane, counter-clockwise or not.
    Triangle {
        /// Its three vertices.
        vertices: [DVec2; 3],
    },
    /// The interval `[min, max]` of the line.
    Interval {
        /// Lower end.
        min: f64,
        /// Upper end, `> min`.
        max: f64,
    },
    /// The half-line `[min, ∞)`, charted by `t = 1 − e^(−(x − min)/scale)`.
    HalfLine {
        /// Lower end.
        min: f64,
        /// The chart's length scale `> 0` (choose it near the sampler's mean − min).
        scale: f64,
    },
    /// The categories `0, 1, …, n − 1` (counting measure; the pdf is a pmf).
    Discrete {
        /// Number of categories, `1 ≤ n ≤` [`MAX_CATEGORIES`].
        n: usize,
    },
}

/// How precisely the sampler under test computes: the support test's tolerance.
///
/// `F64` accepts samples within `16·2⁻⁵²` (relative to the domain's size) of the support and
/// directions whose length is within `10⁻⁹` of 1; `F32` widens both to float32 rounding
/// (`16·2⁻²³` and `10⁻⁵`), for samplers that compute in single precision (Mitsuba 3, GPU
/// renderers) and land a few float32 ulps outside an exact edge (a cone's rim, a disk's
/// edge). Accepted samples are moved onto the support before charting.
///
/// # Effect on power
/// A sample outside the support by less than the tolerance is accepted, so a sampler that
/// leaks mass just outside an edge — within `~2·10⁻⁶` of the domain's size with `F32` —
/// is not failed by the support test; the chi-square cells are `≥ 1/64` of the domain
/// wide, so such a leak moves at most a sliver of one cell's mass and is invisible to the
/// chi-square family either way. Everything else is tested exactly as in `F64`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Precision {
    /// Double precision (the default).
    #[default]
    F64,
    /// Single precision.
    F32,
}

impl Precision {
    /// Parses `f64` or `f32`.
    pub fn parse(s: &str) -> Result<Precision, ParamError> {
        match s {
            "f64" => Ok(Precision::F64),
            "f32" => Ok(Precision::F32),
            _ => Err(ParamError::new("--precision", "one of: f64, f32", s)),
        }
    }

    /// Relative tolerance of an edge.
    pub fn edge_tolerance(self) -> f64 {
        match self {
            Precision::F64 => 16.0 * f64::EPSILON,
            Precision::F32 => 16.0 * f32::EPSILON as f64,
        }
    }

    /// Tolerance of a direction's length.
    pub fn norm_tolerance(self) -> f64 {
        match self {
            Precision::F64 => 1e-9,
            Precision::F32 => 1e-5,
        }
    }
}

impl Domain {
    /// The domain `name` with `params` (the `--param` pairs of its parameters; unknown keys
    /// are errors).
    ///
    /// Parameters: `cone`: `cos_theta_max` (default 0.5, in `[−1, 1)`), `axis` (default
    /// `0,0,1`, non-zero; normalised); `disk`: `radius` (default 1); `triangle`: `vertices`
    /// `x,y;x,y;x,y` (default `0,0;1,0;0,1`, non-degenerate); `interval`: `min`, `max`
    /// (default 0, 1); `half-line`: `min` (default 0), `scale` (default 1); `discrete`: `n`
    /// (required).
    pub fn parse(name: &str, params: &Params) -> Result<Domain, ParamError> {
        let positive = |k: &str, d: f64| -> Result<f64, ParamError> {
            let v = params.f64_or(k, d)?;
            if v > 0.0 {
                Ok(v)
            } else {
                Err(ParamError::new(k, "finite and > 0", v))
            }
        };
        let (domain, keys): (Domain, &[&str]) = match name {
            "sphere" => (Domain::Sphere, &[]),
            "hemisphere" => (Domain::Hemisphere, &[]),
            "cone" => {
                let c = params.f64_or("cos_theta_max", 0.5)?;
                if !(-1.0..1.0).contains(&c) {
                    return Err(ParamError::new("cos_theta_max", "in [-1, 1)", c));
                }
                let axis = params.vec3_or("axis", DVec3::Z)?;
                let len = axis.length();
                if !(len.is_finite() && len > 1e-12) {
                    return Err(ParamError::new("axis", "a non-zero vector x,y,z", axis));
                }
                (
                    Domain::Cone {
                        cos_theta_max: c,
                        axis: axis / len,
                    },
                    &["cos_theta_max", "axis"],
                )
            }
            "disk" => (
                Domain::Disk {
                    radius: positive("radius", 1.0)?,
                },
                &["radius"],
            ),
            "square" => (Domain::Square, &[]),
            "triangle" => {
                let vertices = match params.pairs().get("vertices") {
                    None => [DVec2::ZERO, DVec2::X, DVec2::Y],
                    Some(s) => parse_triangle(s)?,
                };
                let [a, b, c] = vertices;
                let area2 = (b - a).perp_dot(c - a);
                let scale = (b - a).length_squared().max((c - a).length_squared());
                if !(area2.abs() > 1e-12 * scale && scale.is_finite()) {
                    return Err(ParamError::new(
                        "vertices",
                        "three points x,y;x,y;x,y of a non-degenerate triangle",
                        s_or(params, "vertices"),
                    ));
                }
                (Domain::Triangle { vertices }, &["vertices"])
            }
            "interval" => {
                let min = params.f64_or("min", 0.0)?;
                let max = params.f64_or("max", 1.0)?;
                if !(max > min && (max - min).is_finite()) {
                    return Err(ParamError::new(
                        "max",
                        format!("finite and > min = {}", crate::error::fmt_number(min)),
                        max,
                    ));
                }
                (Domain::Interval { min, max }, &["min", "max"])
            }
            "half-line" => (
                Domain::HalfLine {
                    min: params.f64_or("min", 0.0)?,
                    scale: positive("scale", 1.0)?,
                },
                &["min", "scale"],
            ),
            "discrete" => {
                let Some(raw) = params.pairs().get("n") else {
                    return Err(ParamError::new(
                        "--param n",
                        format!("given for discrete: an integer in [1, {MAX_CATEGORIES}]"),
                        "nothing",
                    ));
                };
                let n = raw
                    .trim()
                    .parse::<usize>()
                    .ok()
                    .filter(|n| (1..=MAX_CATEGORIES).contains(n))
                    .ok_or_else(|| {
                        ParamError::new(
                            "n",
                            format!("an integer in [1, {MAX_CATEGORIES}]"),
                            format!("'{raw}'"),
                        )
                    })?;
                (Domain::Discrete { n }, &["n"])
            }
            _ => {
                return Err(ParamError::new(
                    "--domain",
                    format!("one of: {}", DOMAIN_NAMES.join(", ")),
                    format!("'{name}'"),
                ));
            }
        };
        params.reject_unknown(keys)?;
        Ok(domain)
    }

    /// Its name (one of [`DOMAIN_NAMES`]).
    pub fn name(&self) -> &'static str {
        match self {
            Domain::Sphere => "sphere",
            Domain::Hemisphere => "hemisphere",
            Domain::Cone { .. } => "cone",
            Domain::Disk { .. } => "disk",
            Domain::Square => "square",
            Domain::Triangle { .. } => "triangle",
            Domain::Interval { .. } => "interval",
            Domain::HalfLine { .. } => "half-line",
            Domain::Discrete { .. } => "discrete",
        }
    }

    /// How many uniform numbers a sample reads (the `D` of the `sample D N` request): 2 for
    /// directions and the plane, 1 for the line and `discrete`.
    pub fn u_dims(&self) -> usize {
        match self {
            Domain::Interval { .. } | Domain::HalfLine { .. } | Domain::Discrete { .. } => 1,
            _ => 2,
        }
    }

    /// How many coordinates a sample has: 3 for directions, 2 for the plane, 1 otherwise.
    pub fn coords(&self) -> usize {
        match self {
            Domain::Sphere | Domain::Hemisphere | Domain::Cone { .. } => 3,
            Domain::Disk { .. } | Domain::Square | Domain::Triangle { .. } => 2,
            _ => 1,
        }
    }

    /// The CSV header of a sample dump on this domain (`x,y,z,pdf`, `x,y,pdf`, `x,pdf`,
    /// `k,pdf`).
    pub fn header(&self) -> &'static str {
        match (self.coords(), self) {
            (3, _) => "x,y,z,pdf",
            (2, _) => "x,y,pdf",
            (_, Domain::Discrete { .. }) => "k,pdf",
            _ => "x,pdf",
        }
    }

    /// The measure of the support (`∞` for the half-line).
    pub fn measure(&self) -> f64 {
        match self {
            Domain::Sphere => 4.0 * PI,
            Domain::Hemisphere => TWO_PI,
            Domain::Cone { cos_theta_max, .. } => TWO_PI * (1.0 - cos_theta_max),
            Domain::Disk { radius } => PI * radius * radius,
            Domain::Square => 1.0,
            Domain::Triangle {
                vertices: [a, b, c],
            } => 0.5 * (*b - *a).perp_dot(*c - *a).abs(),
            Domain::Interval { min, max } => max - min,
            Domain::HalfLine { .. } => f64::INFINITY,
            Domain::Discrete { n } => *n as f64,
        }
    }

    /// The chi-square chart of the domain; `pdf` gives a discrete domain's pmf (the other
    /// domains do not call it).
    pub fn chart(&self, pdf: &dyn Fn(DVec3) -> f64) -> Chi2Chart {
        match self {
            Domain::Sphere => Chi2Chart::Spherical {
                frame: Frame::IDENTITY,
                w_max: 2.0,
                w_split: None,
            },
            Domain::Hemisphere => Chi2Chart::Spherical {
                frame: Frame::IDENTITY,
                w_max: 1.0,
                w_split: None,
            },
            Domain::Cone {
                cos_theta_max,
                axis,
            } => Chi2Chart::Spherical {
                frame: Frame::from_z(*axis),
                w_max: 1.0 - cos_theta_max,
                w_split: None,
            },
            Domain::Disk { radius } => planar(DVec2::splat(-radius), DVec2::splat(*radius)),
            Domain::Square => planar(DVec2::ZERO, DVec2::ONE),
            Domain::Triangle { vertices } => {
                let lo = vertices[0].min(vertices[1]).min(vertices[2]);
                let hi = vertices[0].max(vertices[1]).max(vertices[2]);
                planar(lo, hi)
            }
            Domain::Interval { min, max } => Chi2Chart::Interval { a: *min, b: *max },
            Domain::HalfLine { min, scale } => Chi2Chart::HalfLine {
                a: *min,
                scale: *scale,
            },
            Domain::Discrete { n } => Chi2Chart::Discrete {
                pmf: (0..*n)
                    .map(|k| pdf(DVec3::new(k as f64, 0.0, 0.0)))
                    .collect(),
            },
        }
    }

    /// Sample `x` moved onto the support if it lies within `precision`'s tolerance of it
    /// (a direction normalised, a point clamped to the edge it is beyond), or `None` when it
    /// is outside (or not finite).
    pub fn snap(&self, x: DVec3, precision: Precision) -> Option<DVec3> {
        if !x.is_finite() {
            return None;
        }
        let eps = precision.edge_tolerance();
        let direction = |x: DVec3| {
            let len = x.length();
            ((len - 1.0).abs() <= precision.norm_tolerance()).then(|| x / len)
        };
        match self {
            Domain::Sphere => direction(x),
            Domain::Hemisphere => {
                let w = direction(x)?;
                (w.z >= -eps).then(|| {
                    if w.z < 0.0 {
                        DVec3::new(w.x, w.y, 0.0).normalize()
                    } else {
                        w
                    }
                })
            }
            Domain::Cone {
                cos_theta_max,
                axis,
            } => {
                let w = direction(x)?;
                let c = w.dot(*axis);
                if c >= *cos_theta_max {
                    return Some(w);
                }
                if c < cos_theta_max - eps {
                    return None;
                }
                // Onto the rim: keep the azimuth, set cos θ = cos θ_max.
                let perp = w - c * *axis;
                let s = (1.0 - cos_theta_max * cos_theta_max).max(0.0).sqrt();
                let p = perp.length();
                Some(if p > 0.0 {
                    *cos_theta_max * *axis + perp * (s / p)
                } else {
                    w
                })
            }
            Domain::Disk { radius } => {
                let p = x.truncate();
                let r = p.length();
                if r <= *radius {
                    Some(p.extend(0.0))
                } else if r <= radius * (1.0 + eps) {
                    Some((p * (radius / r)).extend(0.0))
                } else {
                    None
                }
            }
            Domain::Square => {
                let p = x.truncate();
                let inside =
                    p.cmpge(DVec2::splat(-eps)).all() && p.cmple(DVec2::splat(1.0 + eps)).all();
                inside.then(|| p.clamp(DVec2::ZERO, DVec2::ONE).extend(0.0))
            }
            Domain::Triangle {
                vertices: [a, b, c],
            } => {
                let p = x.truncate();
                let det = (*b - *a).perp_dot(*c - *a);
                let l1 = (p - *a).perp_dot(*c - *a) / det;
                let l2 = (*b - *a).perp_dot(p - *a) / det;
                let l0 = 1.0 - l1 - l2;
                if l0 < -eps || l1 < -eps || l2 < -eps {
                    return None;
                }
                if l0 >= 0.0 && l1 >= 0.0 && l2 >= 0.0 {
                    return Some(p.extend(0.0));
                }
                let (l0, l1, l2) = (l0.max(0.0), l1.max(0.0), l2.max(0.0));
                let s = l0 + l1 + l2;
                Some(((*a * l0 + *b * l1 + *c * l2) / s).extend(0.0))
            }
            Domain::Interval { min, max } => {
                let slack = eps * (max - min).max(min.abs()).max(max.abs());
                (x.x >= min - slack && x.x <= max + slack)
                    .then(|| DVec3::new(x.x.clamp(*min, *max), 0.0, 0.0))
            }
            Domain::HalfLine { min, scale } => {
                let slack = eps * scale.max(min.abs());
                (x.x >= min - slack).then(|| DVec3::new(x.x.max(*min), 0.0, 0.0))
            }
            Domain::Discrete { n } => (x.x >= 0.0 && x.x < *n as f64 && x.x.fract() == 0.0)
                .then(|| DVec3::new(x.x, 0.0, 0.0)),
        }
    }

    /// The measure of every cell of `layout` (a layout of this domain's chart) inside the
    /// support: `μ(A ∩ D)` for each cell `A`, in cell order.
    ///
    /// # Mapping
    /// Directions: `Δφ·Δw` (the chart `(φ, w = 1 − cos θ)` preserves solid angle, and its
    /// cells lie inside the support). Interval and discrete: the widths, and 1 per category.
    /// Half-line: `s·ln((1 − t₀)/(1 − t₁))` (`∞` for the last cell). Square: the rectangles
    /// clipped to `[0, 1]²`. Disk: `∫ |[y₀, y₁] ∩ [−h(x), h(x)]| dx` with
    /// `h = √(r² − x²)`, exact from the antiderivative of `h` between the points where the
    /// integrand changes form. Triangle: the area of the triangle clipped to the rectangle
    /// (Sutherland and Hodgman 1974, "Reentrant polygon clipping").
    pub fn cell_measures(&self, layout: &Layout) -> Vec<f64> {
        match (self, layout) {
            (Domain::Discrete { n }, _) => vec![1.0; *n],
            (Domain::HalfLine { scale, .. }, Layout::OneD { edges }) => edges
                .windows(2)
                .map(|w| scale * ((-w[0]).ln_1p() - (-w[1]).ln_1p()))
                .collect(),
            (_, Layout::OneD { edges }) => edges.windows(2).map(|w| w[1] - w[0]).collect(),
            (_, Layout::TwoD { x_edges, y_edges }) => {
                let nx = x_edges.len() - 1;
                (0..layout.cells())
                    .map(|k| {
                        let (i, j) = (k % nx, k / nx);
                        let lo = DVec2::new(x_edges[i], y_edges[j]);
                        let hi = DVec2::new(x_edges[i + 1], y_edges[j + 1]);
                        self.rect_measure(lo, hi)
                    })
                    .collect()
            }
            (_, Layout::Discrete { n }) => vec![1.0; *n],
        }
    }

    /// `μ([lo, hi] ∩ D)` for a chart rectangle (2D charts).
    fn rect_measure(&self, lo: DVec2, hi: DVec2) -> f64 {
        match self {
            Domain::Disk { radius } => disk_rect_area(*radius, lo, hi),
            Domain::Square => {
                let a = lo.max(DVec2::ZERO);
                let b = hi.min(DVec2::ONE);
                ((b.x - a.x).max(0.0)) * ((b.y - a.y).max(0.0))
            }
            Domain::Triangle { vertices } => polygon_area(&clip_to_rect(vertices, lo, hi)),
            _ => (hi.x - lo.x) * (hi.y - lo.y),
        }
    }
}

fn planar(lo: DVec2, hi: DVec2) -> Chi2Chart {
    Chi2Chart::Planar {
        origin: DVec3::ZERO,
        frame: Frame::IDENTITY,
        lo,
        hi,
    }
}

fn s_or(params: &Params, key: &str) -> String {
    params.pairs().get(key).cloned().unwrap_or_default()
}

/// Parses `x,y;x,y;x,y`.
fn parse_triangle(s: &str) -> Result<[DVec2; 3], ParamError> {
    let bad = || {
        ParamError::new(
            "vertices",
            "three points x,y;x,y;x,y in the plane",
            format!("'{s}'"),
        )
    };
    let points: Vec<&str> = s.split(';').filter(|p| !p.trim().is_empty()).collect();
    if points.len() != 3 {
        return Err(bad());
    }
    let mut out = [DVec2::ZERO; 3];
    for (o, p) in out.iter_mut().zip(points) {
        let xy: Vec<&str> = p.split(',').collect();
        if xy.len() != 2 {
            return Err(bad());
        }
        *o = DVec2::new(
            parse_number("vertices", xy[0])?,
            parse_number("vertices", xy[1])?,
        );
    }
    Ok(out)
}

/// The area of the disk of radius `r` about the origin inside `[lo, hi]`.
fn disk_rect_area(r: f64, lo: DVec2, hi: DVec2) -> f64 {
    // ∫ h, h(x) = √(r² − x²): G(x) = (x·h(x) + r²·asin(x/r))/2.
    let h = |x: f64| (r * r - x * x).max(0.0).sqrt();
    let g = |x: f64| 0.5 * (x * h(x) + r * r * (x / r).clamp(-1.0, 1.0).asin());
    let (x0, x1) = (lo.x.max(-r), hi.x.min(r));
    if x1 <= x0 || lo.y >= r || hi.y <= -r {
        return 0.0;
    }
    let mut cuts = vec![x0, x1];
    for y in [lo.y, hi.y] {
        if y.abs() < r {
            let c = (r * r - y * y).sqrt();
            cuts.extend([-c, c]);
        }
    }
    cuts.retain(|c| *c >= x0 && *c <= x1);
    cuts.sort_by(f64::total_cmp);
    let mut area = 0.0;
    for w in cuts.windows(2) {
        let (a, b) = (w[0], w[1]);
        if b <= a {
            continue;
        }
        // On (a, b) the integrand is one of: y₁ − y₀, h − y₀, y₁ + h, 2h, 0; which one is
        // decided at the midpoint, where neither end of [−h, h] crosses y₀ or y₁.
        let m = 0.5 * (a + b);
        let hm = h(m);
        if hm.min(hi.y) <= (-hm).max(lo.y) {
            continue;
        }
        let top = if hm < hi.y {
            g(b) - g(a)
        } else {
            hi.y * (b - a)
        };
        let bottom = if -hm > lo.y {
            -(g(b) - g(a))
        } else {
            lo.y * (b - a)
        };
        area += (top - bottom).max(0.0);
    }
    area
}

/// The polygon `poly` clipped to the rectangle `[lo, hi]`.
fn clip_to_rect(poly: &[DVec2], lo: DVec2, hi: DVec2) -> Vec<DVec2> {
    let mut out: Vec<DVec2> = poly.to_vec();
    // Each half-plane as (axis, bound, keep-below).
    for (axis, bound, below) in [
        (0, lo.x, false),
        (0, hi.x, true),
        (1, lo.y, false),
        (1, hi.y, true),
    ] {
        if out.is_empty() {
            break;
        }
        let inside = |p: DVec2| {
            let v = if axis == 0 { p.x } else { p.y };
            if below { v <= bound } else { v >= bound }
        };
        let cross = |p: DVec2, q: DVec2| {
            let (vp, vq) = if axis == 0 { (p.x, q.x) } else { (p.y, q.y) };
            let t = (bound - vp) / (vq - vp);
            p + (q - p) * t
        };
        let input = std::mem::take(&mut out);
        for i in 0..input.len() {
            let (p, q) = (input[i], input[(i + 1) % input.len()]);
            match (inside(p), inside(q)) {
                (true, true) => out.push(q),
                (true, false) => out.push(cross(p, q)),
                (false, true) => {
                    out.push(cross(p, q));
                    out.push(q);
                }
                (false, false) => {}
            }
        }
    }
    out
}

/// The area of a simple polygon (shoelace formula).
fn polygon_area(poly: &[DVec2]) -> f64 {
    if poly.len() < 3 {
        return 0.0;
    }
    let mut s = 0.0;
    for i in 0..poly.len() {
        s += poly[i].perp_dot(poly[(i + 1) % poly.len()]);
    }
    0.5 * s.abs()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cell_measures_sum_to_the_measure() {
        for d in [
            Domain::Disk { radius: 0.7 },
            Domain::Square,
            Domain::Triangle {
                vertices: [
                    DVec2::new(0.1, 0.2),
                    DVec2::new(2.0, 0.0),
                    DVec2::new(0.5, 1.3),
                ],
            },
            Domain::Hemisphere,
            Domain::Cone {
                cos_theta_max: 0.3,
                axis: DVec3::X,
            },
            Domain::Interval {
                min: -1.0,
                max: 3.0,
            },
        ] {
            let chart = d.chart(&|_| 0.0);
            let layout = &chart.layouts(100_000)[0].1;
            let m: f64 = d.cell_measures(layout).iter().sum();
            assert!((m - d.measure()).abs() <= 1e-12 * d.measure(), "{d:?}: {m}");
        }
    }

    #[test]
    fn disk_quadrant_is_a_quarter() {
        let a = disk_rect_area(1.0, DVec2::ZERO, DVec2::ONE);
        assert!((a - PI / 4.0).abs() < 1e-15, "{a}");
        let b = disk_rect_area(1.0, DVec2::new(0.5, 0.5), DVec2::new(0.6, 0.6));
        assert!((b - 0.01).abs() < 1e-15, "{b}");
    }

    #[test]
    fn snap_accepts_float32_rounding_only_when_asked() {
        let d = Domain::Disk { radius: 1.0 };
        let x = DVec3::new(1.0 + 1e-7, 0.0, 0.0);
        assert_eq!(d.snap(x, Precision::F64), None);
        assert_eq!(d.snap(x, Precision::F32), Some(DVec3::X));
        assert_eq!(d.snap(DVec3::new(1.001, 0.0, 0.0), Precision::F32), None);
    }
}
