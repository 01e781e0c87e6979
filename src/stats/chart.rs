//! The chi-square chart of a sampler's domain: how samples are laid out in cells.
//!
//! A [`Chi2Chart`] maps a sample to two coordinates `s` in a rectangle where cells are
//! equal-area (or of known Jacobian) in the sampler's own measure, so that the expected count of a cell is
//! `N·∫_cell pdf(x(s))·J(s) ds`, integrated independently of the sampler.
//!
//! - directions: `(φ, w = 1 − cos θ)` about an axis; `dω = dφ dw`, so `J = 1`; peaky samplers
//!   (small cones, high-exponent lobes, small spherical polygons, spheres seen from afar)
//!   get an axis and a range of `w` of their own, so their cells resolve the support;
//! - points on planar surfaces and in the plane: local `(x, y)` in the surface's plane, `J = 1`;
//! - points on a sphere's surface: `(φ, w)` about its centre, `J = r²`;
//! - the line: `x` itself on a finite interval, or `t = 1 − e^(−(x − a)/s)` on a half-line
//!   (`J = s/(1 − t)`);
//! - discrete: the categories themselves, with the pmf as exact probabilities.
//!
//! Samples are embedded in `DVec3`: a direction or a point in 3D is itself, a plane point is
//! `(x, y, 0)`, a point on the line or a category index is `(x, 0, 0)`.

use crate::math::{
    Frame, INV_TWO_PI, TWO_PI, one_minus_cos_theta, safe_sqrt, sin_cos_2pi, spherical_phi,
};
use crate::stats::chi2::{Layout, uniform_edges};
use glam::{DVec2, DVec3};

/// Cells of each 2D marginal binning (see [`Chi2Chart::layouts`] for how 4 was chosen).
pub const MARGINAL_CELLS: usize = 4;

/// A test of the chi-square family: a binning of a [`Chi2Chart`] ([`Chi2Chart::layouts`]),
/// or a trend test along an axis of its fine binning ([`crate::stats::trend`]). Serialises
/// as its kebab-case name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Binning {
    /// The fine 2D grid.
    Grid,
    /// The coarse marginal along the chart's x axis.
    MarginalX,
    /// The coarse marginal along the chart's y axis.
    MarginalY,
    /// The fine 1D binning.
    Fine,
    /// The coarse 1D binning.
    Coarse,
    /// The categories of a discrete distribution.
    Categories,
    /// The trend of the fine grid along x.
    TrendX,
    /// The trend of the fine grid along y.
    TrendY,
    /// The trend of a fine 1D binning or of categories, scored by position.
    Trend,
}

impl Binning {
    /// Its name: `grid`, `marginal-x`, `marginal-y`, `fine`, `coarse`, `categories`,
    /// `trend-x`, `trend-y`, `trend`.
    pub fn as_str(&self) -> &'static str {
        match self {
            Binning::Grid => "grid",
            Binning::MarginalX => "marginal-x",
            Binning::MarginalY => "marginal-y",
            Binning::Fine => "fine",
            Binning::Coarse => "coarse",
            Binning::Categories => "categories",
            Binning::TrendX => "trend-x",
            Binning::TrendY => "trend-y",
            Binning::Trend => "trend",
        }
    }
}

impl std::fmt::Display for Binning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl serde::Serialize for Binning {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.as_str())
    }
}

impl PartialEq<str> for Binning {
    fn eq(&self, other: &str) -> bool {
        self.as_str() == other
    }
}

impl PartialEq<&str> for Binning {
    fn eq(&self, other: &&str) -> bool {
        self.as_str() == *other
    }
}

/// How a sampler's samples are binned: its domain, in coordinates of known measure.
#[derive(Debug, Clone, PartialEq)]
pub enum Chi2Chart {
    /// Unit directions binned by `(φ, w = 1 − cos θ)` about `frame.z`, `w ∈ [0, w_max]`;
    /// with `w_split`, the fine cells stop at `w_split` and one row covers `[w_split, w_max]`.
    Spherical {
        /// The chart's frame: its z is the axis.
        frame: Frame,
        /// The largest `1 − cos θ` of the support (2 for the sphere, 1 for a hemisphere).
        w_max: f64,
        /// Fine cells end here (a lobe's tail goes in one row).
        w_split: Option<f64>,
    },
    /// Points in a plane through `origin` spanned by `frame.x`, `frame.y`, binned by their
    /// local coordinates in `[lo, hi]`.
    Planar {
        /// The plane's origin.
        origin: DVec3,
        /// The plane's frame (z is the normal).
        frame: Frame,
        /// Lower corner of the chart in local coordinates.
        lo: DVec2,
        /// Upper corner.
        hi: DVec2,
    },
    /// Points on a sphere's surface, `(φ, w)` about its centre's +z; `J = r²`.
    SphereSurface {
        /// Centre.
        center: DVec3,
        /// Radius.
        radius: f64,
    },
    /// The finite interval `[a, b]`.
    Interval {
        /// Lower end.
        a: f64,
        /// Upper end.
        b: f64,
    },
    /// The half-line `[a, ∞)`, charted by `t = 1 − e^(−(x − a)/scale)`.
    HalfLine {
        /// Lower end.
        a: f64,
        /// Scale of the chart.
        scale: f64,
    },
    /// Categories `0..n` with exact probabilities.
    Discrete {
        /// The pmf.
        pmf: Vec<f64>,
    },
}

impl Chi2Chart {
    /// Whether the chart is one-dimensional (interval, half-line, discrete).
    pub fn is_1d(&self) -> bool {
        matches!(
            self,
            Chi2Chart::Interval { .. } | Chi2Chart::HalfLine { .. } | Chi2Chart::Discrete { .. }
        )
    }

    /// The names of the chart's two coordinates, for axis labels: `(φ, 1 − cos θ)` about the
    /// chart's axis for directions and sphere surfaces, local `(x, y)` in the plane, the
    /// line's coordinate (or `t` of the half-line's chart) and the category index (the
    /// second name of a 1D chart is empty).
    pub fn axis_names(&self) -> [&'static str; 2] {
        match self {
            Chi2Chart::Spherical { .. } | Chi2Chart::SphereSurface { .. } => {
                ["φ (rad)", "1 − cos θ"]
            }
            Chi2Chart::Planar { .. } => ["x (local)", "y (local)"],
            Chi2Chart::Interval { .. } => ["x", ""],
            Chi2Chart::HalfLine { .. } => ["t = 1 − exp(−(x − a)/s)", ""],
            Chi2Chart::Discrete { .. } => ["category", ""],
        }
    }

    /// The chart coordinates of sample `x` (1D charts use `.x`; samples are embedded in
    /// `DVec3` as the module documentation says).
    pub fn to_chart(&self, x: DVec3) -> DVec2 {
        match self {
            Chi2Chart::Spherical { frame, .. } => {
                let l = frame.to_local(x);
                DVec2::new(spherical_phi(l), one_minus_cos_theta(l))
            }
            Chi2Chart::Planar { origin, frame, .. } => {
                let d = x - *origin;
                DVec2::new(d.dot(frame.x), d.dot(frame.y))
            }
            Chi2Chart::SphereSurface { center, radius } => {
                let l = (x - *center) / *radius;
                let l = l / l.length();
                DVec2::new(spherical_phi(l), one_minus_cos_theta(l))
            }
            Chi2Chart::Interval { .. } => DVec2::new(x.x, 0.0),
            Chi2Chart::HalfLine { a, scale } => DVec2::new(-(-(x.x - a) / scale).exp_m1(), 0.0),
            Chi2Chart::Discrete { .. } => DVec2::new(x.x, 0.0),
        }
    }

    /// The sample at chart coordinates `s`.
    pub fn from_chart(&self, s: DVec2) -> DVec3 {
        match self {
            Chi2Chart::Spherical { frame, .. } => frame.from_local(direction_from_phi_w(s.x, s.y)),
            Chi2Chart::Planar { origin, frame, .. } => *origin + frame.x * s.x + frame.y * s.y,
            Chi2Chart::SphereSurface { center, radius } => {
                *center + *radius * direction_from_phi_w(s.x, s.y)
            }
            Chi2Chart::Interval { .. } => DVec3::new(s.x, 0.0, 0.0),
            Chi2Chart::HalfLine { a, scale } => DVec3::new(a - scale * (-s.x).ln_1p(), 0.0, 0.0),
            Chi2Chart::Discrete { .. } => DVec3::new(s.x, 0.0, 0.0),
        }
    }

    /// The Jacobian `d(measure)/d(chart)` at `s`.
    pub fn jacobian(&self, s: DVec2) -> f64 {
        match self {
            Chi2Chart::SphereSurface { radius, .. } => radius * radius,
            Chi2Chart::HalfLine { scale, .. } => scale / (1.0 - s.x),
            _ => 1.0,
        }
    }

    /// Runs `visitor` with the chart's map `s ↦ (from_chart(s), jacobian(s))` as a closure of
    /// its own type per kind of chart: the kind is matched once, not at every point, so a
    /// caller generic in the map (the expected counts' quadrature, millions of points) gets
    /// it inlined. The same arithmetic as [`Chi2Chart::from_chart`] and
    /// [`Chi2Chart::jacobian`], so the same values bit for bit.
    pub fn with_map<V: ChartVisitor>(&self, visitor: V) -> V::Output {
        match self {
            Chi2Chart::Spherical { frame, .. } => {
                let frame = *frame;
                visitor
                    .visit(move |s: DVec2| (frame.from_local(direction_from_phi_w(s.x, s.y)), 1.0))
            }
            Chi2Chart::Planar { origin, frame, .. } => {
                let (origin, frame) = (*origin, *frame);
                visitor.visit(move |s: DVec2| (origin + frame.x * s.x + frame.y * s.y, 1.0))
            }
            Chi2Chart::SphereSurface { center, radius } => {
                let (center, radius) = (*center, *radius);
                visitor.visit(move |s: DVec2| {
                    (
                        center + radius * direction_from_phi_w(s.x, s.y),
                        radius * radius,
                    )
                })
            }
            _ => visitor.visit(|s: DVec2| (self.from_chart(s), self.jacobian(s))),
        }
    }

    /// The family of binnings tested for `samples` samples: a fine 2D grid with about 500
    /// expected per cell (a power of two per axis, at most 64 × 32) and coarse marginals of
    /// [`MARGINAL_CELLS`] cells along each axis (the fine grid resolves shape; the marginals
    /// have the power to tell slight changes of a 1D profile, such as cos^1.01 from cos^1).
    /// 1D charts get a fine binning and a coarse one of 16 cells.
    /// The first layout is the fine one; every other layout's edges are a subset of its
    /// edges, so their cell probabilities are sums of the fine cells' ([`aggregate`]).
    ///
    /// # Marginal cell count, chosen by computation
    /// For the alternative cos^1.01 declared as cos^1 (the lobe's chart, `w = 1 − cos θ`,
    /// fine rows of `w` up to the tail split), Pearson's statistic on a marginal of `k`
    /// cells is noncentral `χ²(k − 1, λ)` with `λ = N·Σ(p₁ − p₀)²/p₀` from the exact cell
    /// probabilities `(1 − a)^(n+1) − (1 − b)^(n+1)`. At `N = 10⁶` and the Šidák level of
    /// one `warp-test` (5 tests: these 3 binnings and the 2 trend tests of
    /// `trend_axes` of the chi-square runner (`harness::warp_test`), `α = 2.01e−3`), decimating the 32 fine
    /// rows gives (power from the Poisson mixture of central χ² survival functions):
    /// 2 cells λ = 15.9, power 0.816; **4 cells λ = 21.9, power 0.857**; 8 cells λ = 23.9,
    /// 0.776; 16 cells λ = 24.5, 0.606; 32 cells λ = 24.7, 0.386. Hence 4. No binning
    /// reaches 0.95 at this `N`: `λ ≤ N·δ²/(n + 1)² = 25` (Fisher information) caps every
    /// test with 2 or more degrees of freedom below it. The 1-dof trend test of the fine
    /// rows (`trend-y`) puts nearly all of that information in one direction: power 0.946
    /// (`tests/warp_chi2.rs`, `trend_test_power_against_cos_1_01`, and docs/warps.md).
    pub fn layouts(&self, samples: u64) -> Vec<(Binning, Layout)> {
        let fine =
            (1usize << ((samples as f64 / 1000.0).sqrt().log2().round().max(1.0) as u32)).min(32);
        match self {
            Chi2Chart::Discrete { pmf } => {
                vec![(Binning::Categories, Layout::Discrete { n: pmf.len() })]
            }
            Chi2Chart::Interval { .. } | Chi2Chart::HalfLine { .. } => {
                let (a, b) = match self {
                    Chi2Chart::Interval { a, b } => (*a, *b),
                    _ => (0.0, 1.0),
                };
                let edges = uniform_edges(a, b, 4 * fine);
                let coarse = decimate(&edges, 16);
                vec![
                    (Binning::Fine, Layout::OneD { edges }),
                    (Binning::Coarse, Layout::OneD { edges: coarse }),
                ]
            }
            _ => {
                let (x, y) = self.axes(2 * fine, fine);
                let (lx, hx) = (x[0], x[x.len() - 1]);
                let (ly, hy) = (y[0], y[y.len() - 1]);
                let (cx, cy) = (decimate(&x, MARGINAL_CELLS), decimate(&y, MARGINAL_CELLS));
                vec![
                    (
                        Binning::Grid,
                        Layout::TwoD {
                            x_edges: x,
                            y_edges: y,
                        },
                    ),
                    (
                        Binning::MarginalX,
                        Layout::TwoD {
                            x_edges: cx,
                            y_edges: vec![ly, hy],
                        },
                    ),
                    (
                        Binning::MarginalY,
                        Layout::TwoD {
                            x_edges: vec![lx, hx],
                            y_edges: cy,
                        },
                    ),
                ]
            }
        }
    }

    /// Cell edges along both chart axes with `nx` and `ny` cells.
    fn axes(&self, nx: usize, ny: usize) -> (Vec<f64>, Vec<f64>) {
        match self {
            Chi2Chart::Spherical { w_max, w_split, .. } => {
                let y = match w_split {
                    Some(split) if *split < *w_max => {
                        // At least two rows below the split: with one, a small run pools the tail row
                        // into it and the marginal is left with a single cell.
                        let mut e = uniform_edges(0.0, *split, (ny - 1).max(2));
                        e.push(*w_max);
                        e
                    }
                    _ => uniform_edges(0.0, *w_max, ny),
                };
                (uniform_edges(0.0, TWO_PI, nx), y)
            }
            Chi2Chart::Planar { lo, hi, .. } => {
                let n = nx.max(ny);
                (uniform_edges(lo.x, hi.x, n), uniform_edges(lo.y, hi.y, n))
            }
            Chi2Chart::SphereSurface { .. } => {
                (uniform_edges(0.0, TWO_PI, nx), uniform_edges(0.0, 2.0, ny))
            }
            _ => (uniform_edges(0.0, 1.0, nx), uniform_edges(0.0, 1.0, ny)),
        }
    }
}

/// What [`Chi2Chart::with_map`] runs: a computation generic in the chart's map
/// `s ↦ (x(s), J(s))`.
pub trait ChartVisitor {
    /// What the computation returns.
    type Output;
    /// The computation on `map`.
    fn visit<M: Fn(DVec2) -> (DVec3, f64) + Sync>(self, map: M) -> Self::Output;
}

/// About `target` cells from `edges` by keeping every k-th edge (and the last).
fn decimate(edges: &[f64], target: usize) -> Vec<f64> {
    let cells = edges.len() - 1;
    let step = (cells / target.max(1)).max(1);
    let mut out: Vec<f64> = edges.iter().step_by(step).copied().collect();
    if *out.last().unwrap_or(&f64::NAN) != edges[cells] {
        if out.len() > 1 && (cells % step) * 2 < step {
            out.pop();
        }
        out.push(edges[cells]);
    }
    out
}

/// Cell probabilities of `coarse` as sums over the cells of `fine`, whose edges include
/// every edge of `coarse` (as [`Chi2Chart::layouts`] builds them).
pub fn aggregate(fine: &Layout, p_fine: &[f64], coarse: &Layout) -> Vec<f64> {
    let locate = |edges: &[f64], lo: f64, hi: f64| {
        let mid = 0.5 * (lo + hi);
        edges
            .partition_point(|e| *e <= mid)
            .saturating_sub(1)
            .min(edges.len() - 2)
    };
    let mut out = vec![0.0; coarse.cells()];
    match (fine, coarse) {
        (Layout::OneD { edges: f }, Layout::OneD { edges: c }) => {
            for (i, p) in p_fine.iter().enumerate() {
                out[locate(c, f[i], f[i + 1])] += p;
            }
        }
        (
            Layout::TwoD {
                x_edges: fx,
                y_edges: fy,
            },
            Layout::TwoD {
                x_edges: cx,
                y_edges: cy,
            },
        ) => {
            let (nfx, ncx) = (fx.len() - 1, cx.len() - 1);
            for (k, p) in p_fine.iter().enumerate() {
                let (i, j) = (k % nfx, k / nfx);
                out[locate(cx, fx[i], fx[i + 1]) + ncx * locate(cy, fy[j], fy[j + 1])] += p;
            }
        }
        _ => panic!("aggregate needs two 1D or two 2D layouts"),
    }
    out
}

/// The unit vector at azimuth `φ` and `w = 1 − cos θ` about +z.
///
/// `sin φ` and `cos φ` come from the turn fraction `φ/(2π)` ([`sin_cos_2pi`], a few units
/// in the last place, as libm's `sin_cos`): the quadrature of the expected counts calls this
/// at every node, and libm's general `sin_cos` is a call with its own argument reduction.
/// The product `φ·(1/2π)` rounds once, which moves the direction by at most an ulp of `φ`.
#[inline]
fn direction_from_phi_w(phi: f64, w: f64) -> DVec3 {
    let w = w.clamp(0.0, 2.0);
    let sin_theta = safe_sqrt(w * (2.0 - w));
    let (sp, cp) = sin_cos_2pi(phi * INV_TWO_PI);
    DVec3::new(sin_theta * cp, sin_theta * sp, 1.0 - w)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spherical_chart_round_trips() {
        let frame = Frame::from_z(DVec3::new(0.3, -0.2, 0.9).normalize());
        let c = Chi2Chart::Spherical {
            frame,
            w_max: 2.0,
            w_split: None,
        };
        for s in [
            DVec2::new(0.1, 1e-12),
            DVec2::new(3.0, 0.5),
            DVec2::new(6.0, 1.9),
        ] {
            // φ is ill-conditioned at the pole: a rounding error δ ≈ ε in the rotated
            // direction moves φ by δ/sin θ ≈ ε/√(2w), and w = sin²θ/(1 + cos θ) by the same
            // relative amount.
            let back = c.to_chart(c.from_chart(s));
            let tol = 8.0 * f64::EPSILON / (2.0 * s.y).sqrt();
            assert!((back.x - s.x).abs() <= tol, "{s} -> {back}");
            assert!((back.y - s.y).abs() <= 2.0 * tol * s.y, "{s} -> {back}");
        }
    }

    /// What `with_map` hands its visitor: the chart's map at each point.
    struct Points(Vec<DVec2>);
    impl ChartVisitor for Points {
        type Output = Vec<(DVec3, f64)>;
        fn visit<M: Fn(DVec2) -> (DVec3, f64) + Sync>(self, map: M) -> Self::Output {
            self.0.iter().map(|&s| map(s)).collect()
        }
    }

    /// `with_map` is `from_chart` and `jacobian` bit for bit on every kind of chart; the
    /// comparison tells a map that is one rounding off (the plane's origin added last).
    #[test]
    fn with_map_is_from_chart_bit_for_bit() {
        let frame = Frame::from_z(DVec3::new(0.3, -0.2, 0.9).normalize());
        let charts = [
            Chi2Chart::Spherical {
                frame,
                w_max: 2.0,
                w_split: Some(1.5),
            },
            Chi2Chart::Planar {
                origin: DVec3::new(1000.1, -3.7, 0.3),
                frame,
                lo: DVec2::splat(-1.0),
                hi: DVec2::ONE,
            },
            Chi2Chart::SphereSurface {
                center: DVec3::new(3.0, -2.0, 1.0),
                radius: 0.7,
            },
            Chi2Chart::Interval { a: -1.0, b: 2.0 },
            Chi2Chart::HalfLine { a: 0.5, scale: 2.0 },
        ];
        let points: Vec<DVec2> = (0..257)
            .map(|k| {
                let t = k as f64 / 256.0;
                DVec2::new(0.1 + 5.9 * t, (0.37 * k as f64).fract() * 1.99)
            })
            .collect();
        let bits = |v: &[(DVec3, f64)]| -> Vec<[u64; 4]> {
            v.iter()
                .map(|(x, j)| [x.x.to_bits(), x.y.to_bits(), x.z.to_bits(), j.to_bits()])
                .collect()
        };
        for chart in &charts {
            let direct: Vec<(DVec3, f64)> = points
                .iter()
                .map(|&s| (chart.from_chart(s), chart.jacobian(s)))
                .collect();
            let mapped = chart.with_map(Points(points.clone()));
            assert_eq!(bits(&mapped), bits(&direct), "{chart:?}");
        }
        let Chi2Chart::Planar { origin, frame, .. } = &charts[1] else {
            unreachable!()
        };
        let reordered: Vec<(DVec3, f64)> = points
            .iter()
            .map(|&s| (frame.x * s.x + frame.y * s.y + *origin, 1.0))
            .collect();
        assert_ne!(
            bits(&charts[1].with_map(Points(points.clone()))),
            bits(&reordered)
        );
    }

    #[test]
    fn coarse_layouts_aggregate_the_fine_one() {
        let c = Chi2Chart::Spherical {
            frame: Frame::IDENTITY,
            w_max: 1.0,
            w_split: Some(0.3),
        };
        let layouts = c.layouts(1_000_000);
        let fine = &layouts[0].1;
        let p: Vec<f64> = (0..fine.cells()).map(|i| i as f64).collect();
        for (_, coarse) in &layouts[1..] {
            let q = aggregate(fine, &p, coarse);
            assert_eq!(q.len(), MARGINAL_CELLS);
            assert_eq!(q.iter().sum::<f64>(), p.iter().sum::<f64>());
        }
        let line = Chi2Chart::Interval { a: 0.0, b: 1.0 }.layouts(1_000_000);
        let p = vec![1.0; line[0].1.cells()];
        let q = aggregate(&line[0].1, &p, &line[1].1);
        assert!(q.iter().all(|x| *x == 8.0), "{q:?}");
    }

    #[test]
    fn half_line_chart_round_trips() {
        // x = −s·ln(1 − t): an ulp of t near 1 is a relative ε/(1 − t) of 1 − t, so the
        // round trip holds to about s·ε·e^(x/s) absolutely.
        let c = Chi2Chart::HalfLine { a: 0.0, scale: 2.0 };
        for x in [0.0, 1e-9, 1.0, 50.0] {
            let s = c.to_chart(DVec3::new(x, 0.0, 0.0));
            let tol = 4.0 * 2.0 * f64::EPSILON * (x / 2.0).exp() + 4.0 * f64::EPSILON * x;
            assert!((c.from_chart(s).x - x).abs() <= tol, "{x}");
        }
    }
}
