//! Nori-style views of a sampler, drawn beside its chi-square histograms: the warped point
//! cloud (the first samples of the run) and the warped grid (lines of constant `u₀` and of
//! constant `u₁` in `[0,1)²`, each mapped through the sampler as a polyline).
//!
//! Samples are placed in the plane of the figure by their chart ([`Chi2Chart`]):
//! - directions and sphere surfaces by the Lambert azimuthal equal-area projection about
//!   the chart's axis, `r = √(2w) = 2 sin(θ/2)` at azimuth `φ` (`w = 1 − cos θ`), so equal
//!   solid angles cover equal areas of the figure and a uniform density looks uniform; the
//!   support `w ≤ w_max` is the disk of radius `√(2·w_max)` (Snyder 1987, "Map projections:
//!   a working manual", USGS Professional Paper 1395, §24);
//! - planar samples by their local coordinates in the chart's rectangle;
//! - samples on the line (1D inputs) as the graph `u ↦ x` of the map, `x` in the chart's
//!   coordinate (the half-line's `t`), and the grid as that graph drawn as one line.
//!
//! A grid line is broken where two consecutive mapped points lie farther apart than a
//! quarter of the figure's extent: a seam of the map (a jump in the output for a step in
//! `u` of 1/64) shows as a gap rather than as a chord across the figure.

use super::sampler::Sampler;
use crate::math::ONE_MINUS_EPSILON;
use crate::points::stream::{batch_rng, uniform};
use crate::stats::chart::Chi2Chart;
use glam::{DVec2, DVec3};

/// Points of the warped cloud: the run's first samples.
pub const CLOUD_POINTS: usize = 2000;

/// Grid lines per family: `u = k/10` for `k = 0..=10` (`u = 1` drawn at `1 − 2⁻⁵³`).
pub const GRID_LINES: usize = 11;

/// Segments of each grid line.
pub const GRID_STEPS: usize = 64;

/// How samples are placed in the figure's plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Projection {
    /// Lambert azimuthal equal-area about the chart's axis; the support is the disk of
    /// this radius, `√(2·w_max)`.
    EqualArea {
        /// The support's radius in the figure.
        radius: f64,
    },
    /// Local coordinates in the chart's rectangle.
    Plane {
        /// Lower corner.
        lo: DVec2,
        /// Upper corner.
        hi: DVec2,
    },
    /// The graph `u ↦ x` of a 1D sampler, `x` in `[lo, hi]`.
    Graph {
        /// The chart coordinate's lower end.
        lo: f64,
        /// Its upper end.
        hi: f64,
    },
}

impl Projection {
    /// The projection of `chart`.
    pub fn of(chart: &Chi2Chart) -> Projection {
        match chart {
            Chi2Chart::Spherical { w_max, .. } => Projection::EqualArea {
                radius: (2.0 * w_max).sqrt(),
            },
            Chi2Chart::SphereSurface { .. } => Projection::EqualArea { radius: 2.0 },
            Chi2Chart::Planar { lo, hi, .. } => Projection::Plane { lo: *lo, hi: *hi },
            Chi2Chart::Interval { a, b } => Projection::Graph { lo: *a, hi: *b },
            Chi2Chart::HalfLine { .. } => Projection::Graph { lo: 0.0, hi: 1.0 },
            Chi2Chart::Discrete { pmf } => Projection::Graph {
                lo: 0.0,
                hi: pmf.len() as f64,
            },
        }
    }

    /// The figure's rectangle `(lo, hi)`.
    pub fn bounds(&self) -> (DVec2, DVec2) {
        match *self {
            Projection::EqualArea { radius } => (DVec2::splat(-radius), DVec2::splat(radius)),
            Projection::Plane { lo, hi } => (lo, hi),
            Projection::Graph { lo, hi } => (DVec2::new(0.0, lo), DVec2::new(1.0, hi)),
        }
    }

    /// The axis names of the figure.
    pub fn axis_names(&self, chart: &Chi2Chart) -> [&'static str; 2] {
        match self {
            Projection::EqualArea { .. } => ["√(2w)·cos φ", "√(2w)·sin φ"],
            Projection::Plane { .. } => chart.axis_names(),
            Projection::Graph { .. } => ["u", chart.axis_names()[0]],
        }
    }

    /// Where sample `x` of input `u` lies in the figure.
    pub fn place(&self, chart: &Chi2Chart, u: DVec2, x: DVec3) -> DVec2 {
        let s = chart.to_chart(x);
        match self {
            Projection::EqualArea { .. } => {
                let r = (2.0 * s.y.max(0.0)).sqrt();
                let (sp, cp) = s.x.sin_cos();
                DVec2::new(r * cp, r * sp)
            }
            Projection::Plane { .. } => s,
            Projection::Graph { .. } => DVec2::new(u.x, s.x),
        }
    }
}

/// The views of one sampler.
#[derive(Debug, Clone, PartialEq)]
pub struct WarpViews {
    /// How samples are placed.
    pub projection: Projection,
    /// The figure's axis names.
    pub axes: [&'static str; 2],
    /// The warped cloud (finite points only).
    pub cloud: Vec<DVec2>,
    /// The warped grid: polylines, each tagged with the input coordinate held constant
    /// (`0`: `u₀`, `1`: `u₁`); a line broken at a seam is two polylines.
    pub grid: Vec<(usize, Vec<DVec2>)>,
}

/// The inputs of the grid: [`GRID_LINES`] lines of constant `u₀` then as many of constant
/// `u₁`, each of `GRID_STEPS + 1` points (one line `u ↦ x` for a 1D sampler).
pub fn grid_inputs(u_dims: usize) -> Vec<(usize, Vec<DVec2>)> {
    let at = |k: usize, n: usize| (k as f64 / n as f64).min(ONE_MINUS_EPSILON);
    if u_dims == 1 {
        let n = 4 * GRID_STEPS;
        return vec![(0, (0..=n).map(|j| DVec2::new(at(j, n), 0.0)).collect())];
    }
    let mut lines = Vec::new();
    for family in 0..2 {
        for i in 0..GRID_LINES {
            let a = at(i, GRID_LINES - 1);
            let line = (0..=GRID_STEPS)
                .map(|j| {
                    let b = at(j, GRID_STEPS);
                    if family == 0 {
                        DVec2::new(a, b)
                    } else {
                        DVec2::new(b, a)
                    }
                })
                .collect();
            lines.push((family, line));
        }
    }
    lines
}

/// The views of `sampler` for a run seeded `seed`: the first [`CLOUD_POINTS`] inputs of the
/// run's stream (batch 0, drawn as the chi-square runner draws them) and the grid, mapped
/// in one [`Sampler::sample_batch`] call.
pub fn warp_views<S: Sampler + ?Sized>(sampler: &S, seed: u64) -> WarpViews {
    let chart = sampler.chart();
    let projection = Projection::of(&chart);
    let dims = sampler.u_dims();
    let mut rng = batch_rng(seed, 0);
    let mut u: Vec<DVec2> = (0..CLOUD_POINTS)
        .map(|_| {
            let u0 = uniform(&mut rng);
            if dims == 2 {
                DVec2::new(u0, uniform(&mut rng))
            } else {
                DVec2::new(u0, 0.0)
            }
        })
        .collect();
    let lines = grid_inputs(dims);
    for (_, l) in &lines {
        u.extend_from_slice(l);
    }
    let mut x = vec![DVec3::ZERO; u.len()];
    let mut pdf = vec![0.0; u.len()];
    sampler.sample_batch(&u, &mut x, &mut pdf);
    let placed: Vec<Option<DVec2>> = u
        .iter()
        .zip(&x)
        .map(|(u, x)| {
            let p = projection.place(&chart, *u, *x);
            p.is_finite().then_some(p)
        })
        .collect();
    let cloud = placed[..CLOUD_POINTS].iter().flatten().copied().collect();
    let (lo, hi) = projection.bounds();
    let jump = 0.25 * (hi - lo).max_element();
    let mut grid = Vec::new();
    let mut next = CLOUD_POINTS;
    for (family, l) in &lines {
        let mut run: Vec<DVec2> = Vec::new();
        for p in &placed[next..next + l.len()] {
            match p {
                Some(p) if run.last().is_none_or(|q| q.distance(*p) <= jump) => run.push(*p),
                _ => {
                    if run.len() > 1 {
                        grid.push((*family, std::mem::take(&mut run)));
                    }
                    run.clear();
                    if let Some(p) = p {
                        run.push(*p);
                    }
                }
            }
        }
        if run.len() > 1 {
            grid.push((*family, run));
        }
        next += l.len();
    }
    WarpViews {
        projection,
        axes: projection.axis_names(&chart),
        cloud,
        grid,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Frame;

    /// Uniform directions on the upper hemisphere by inversion: `cos θ = 1 − u₀`,
    /// `φ = 2π·u₁`.
    struct Hemi;

    impl Sampler for Hemi {
        fn name(&self) -> &str {
            "hemi"
        }
        fn u_dims(&self) -> usize {
            2
        }
        fn sample_batch(&self, u: &[DVec2], points: &mut [DVec3], pdfs: &mut [f64]) {
            for ((u, x), p) in u.iter().zip(points).zip(pdfs) {
                let z = 1.0 - u.x;
                let s = (1.0 - z * z).max(0.0).sqrt();
                let (sp, cp) = (crate::math::TWO_PI * u.y).sin_cos();
                (*x, *p) = (DVec3::new(s * cp, s * sp, z), 1.0 / crate::math::TWO_PI);
            }
        }
        fn pdf(&self, x: DVec3) -> f64 {
            if x.z >= 0.0 {
                1.0 / crate::math::TWO_PI
            } else {
                0.0
            }
        }
        fn chart(&self) -> Chi2Chart {
            Chi2Chart::Spherical {
                frame: Frame::IDENTITY,
                w_max: 1.0,
                w_split: None,
            }
        }
    }

    #[test]
    fn the_equal_area_view_puts_w_at_radius_sqrt_2w_and_keeps_the_support_inside() {
        let v = warp_views(&Hemi, 1);
        assert_eq!(v.cloud.len(), CLOUD_POINTS);
        let r = 2f64.sqrt();
        assert_eq!(v.projection, Projection::EqualArea { radius: r });
        assert!(v.cloud.iter().all(|p| p.length() <= r * (1.0 + 1e-12)));
        // Constant-u₀ lines are circles of radius √(2u₀) (w = u₀): the line u₀ = 0.5 at
        // radius 1 exactly (to rounding).
        let (_, half) = v
            .grid
            .iter()
            .filter(|(f, _)| *f == 0)
            .nth(5)
            .expect("eleven constant-u₀ lines");
        for p in half {
            assert!((p.length() - 1.0).abs() < 1e-12, "{p}");
        }
        // φ runs once round: no seam, so every line is one polyline.
        assert_eq!(v.grid.len(), 2 * GRID_LINES);
    }

    #[test]
    fn a_seam_breaks_the_grid_line_and_a_continuous_map_does_not() {
        // A planar map with a jump at u₀ = ½ (the two halves of the square swapped).
        struct Swap;
        impl Sampler for Swap {
            fn name(&self) -> &str {
                "swap"
            }
            fn u_dims(&self) -> usize {
                2
            }
            fn sample_batch(&self, u: &[DVec2], points: &mut [DVec3], pdfs: &mut [f64]) {
                for ((u, x), p) in u.iter().zip(points).zip(pdfs) {
                    let a = if u.x < 0.5 { u.x + 0.5 } else { u.x - 0.5 };
                    (*x, *p) = (DVec3::new(a, u.y, 0.0), 1.0);
                }
            }
            fn pdf(&self, _: DVec3) -> f64 {
                1.0
            }
            fn chart(&self) -> Chi2Chart {
                Chi2Chart::Planar {
                    origin: DVec3::ZERO,
                    frame: Frame::IDENTITY,
                    lo: DVec2::ZERO,
                    hi: DVec2::ONE,
                }
            }
        }
        let v = warp_views(&Swap, 1);
        // Lines of constant u₁ cross the seam: each is two polylines; those of constant u₀
        // do not.
        let family = |f: usize| v.grid.iter().filter(|(g, _)| *g == f).count();
        assert_eq!((family(0), family(1)), (GRID_LINES, 2 * GRID_LINES));
    }
}
