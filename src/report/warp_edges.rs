//! The warps at the edges of their input, for the report's numerical extremes: every
//! catalog warp (default parameters) sampled at each corner of `[0, 1)^d` — every
//! coordinate of `u` at `0` or at `1 − 2⁻⁵³`, the largest double below 1 — with what the
//! convention asks of it there (docs in `lib.rs`: every warp is valid at `u = 0` and
//! `u = 1 − 2⁻⁵³`): a finite sample, inside the support, and a finite density `> 0` both as
//! returned and as `pdf(x)` evaluated at the sample.
//!
//! "Inside the support" is what the chi-square test asks of a sample: the sampler's
//! chart places it in a cell of its fine binning ([`crate::stats::chi2::bin_samples`]), and
//! the warp's own density there is `> 0` (a warp's `pdf` is `0` outside its support).

use crate::catalog::warps::{self, DynWarp, WARPS};
use crate::math::ONE_MINUS_EPSILON;
use crate::params::Params;
use crate::stats::chi2::bin_samples;
use glam::{DVec2, DVec3};

/// One warp at one corner of its input.
#[derive(Debug, Clone, PartialEq)]
pub struct EdgeSample {
    /// The warp.
    pub warp: String,
    /// The input (`u.y` is 0 and unused for 1D warps).
    pub u: DVec2,
    /// Dimensions of `u`.
    pub u_dims: usize,
    /// The sample.
    pub x: DVec3,
    /// The density returned with it.
    pub pdf: f64,
    /// `pdf(x)` evaluated at the sample.
    pub pdf_at_x: f64,
    /// Whether the chart bins it.
    pub in_chart: bool,
}

impl EdgeSample {
    /// Every component of the sample finite.
    pub fn finite(&self) -> bool {
        self.x.is_finite()
    }

    /// Both densities finite and `> 0`.
    pub fn pdf_positive(&self) -> bool {
        [self.pdf, self.pdf_at_x]
            .iter()
            .all(|p| p.is_finite() && *p > 0.0)
    }

    /// Inside the support: binned by the chart and of positive density.
    pub fn inside(&self) -> bool {
        self.in_chart && self.pdf_at_x > 0.0
    }

    /// All three.
    pub fn ok(&self) -> bool {
        self.finite() && self.pdf_positive() && self.inside()
    }

    /// What fails, `; `-separated (empty when nothing does).
    pub fn problems(&self) -> String {
        let mut out = Vec::new();
        if !self.finite() {
            out.push("sample not finite");
        }
        if !(self.pdf.is_finite() && self.pdf > 0.0) {
            out.push("returned pdf not finite > 0");
        }
        if !(self.pdf_at_x.is_finite() && self.pdf_at_x > 0.0) {
            out.push("pdf(x) not finite > 0");
        }
        if !self.in_chart {
            out.push("outside the chart");
        }
        out.join("; ")
    }
}

/// The corners of `[0, 1)^d`, `d ∈ {1, 2}`, in the order `u₀` slowest.
pub fn corners(u_dims: usize) -> Vec<DVec2> {
    let ends = [0.0, ONE_MINUS_EPSILON];
    if u_dims == 1 {
        ends.iter().map(|&a| DVec2::new(a, 0.0)).collect()
    } else {
        ends.iter()
            .flat_map(|&a| ends.iter().map(move |&b| DVec2::new(a, b)))
            .collect()
    }
}

/// `warp` at each corner of its input.
pub fn edges_of(warp: &dyn DynWarp) -> Vec<EdgeSample> {
    let chart = warp.chart();
    let dims = warp.info().output.u_dims();
    let layouts = chart.layouts(1_000_000);
    let fine = &layouts[0].1;
    corners(dims)
        .into_iter()
        .map(|u| {
            let (x, pdf) = warp.sample(u);
            let in_chart = x.is_finite() && bin_samples(fine, &[chart.to_chart(x)]).is_ok();
            EdgeSample {
                warp: warp.info().name.to_string(),
                u,
                u_dims: dims,
                x,
                pdf,
                pdf_at_x: warp.pdf(x),
                in_chart,
            }
        })
        .collect()
}

/// Every catalog warp at its defaults at each corner of its input.
pub fn measure() -> Result<Vec<EdgeSample>, String> {
    let mut out = Vec::new();
    for info in WARPS {
        let w = warps::build(info.name, &Params::default()).map_err(|e| e.to_string())?;
        out.extend(edges_of(w.as_ref()));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn corners_hold_both_ends_in_each_coordinate() {
        let c = corners(2);
        assert_eq!(c.len(), 4);
        assert_eq!(c[3], DVec2::splat(ONE_MINUS_EPSILON));
        assert_eq!(ONE_MINUS_EPSILON.next_up(), 1.0);
        assert_eq!(corners(1).len(), 2);
    }

    /// A catalog warp whose sample at `u₀ = 1 − 2⁻⁵³` is pushed off its support (× 1.5
    /// from the origin: off a unit disk, off the unit sphere), its returned pdf kept.
    struct OffAtTheTop(Box<dyn DynWarp>);

    impl DynWarp for OffAtTheTop {
        fn info(&self) -> &'static crate::catalog::warps::WarpInfo {
            self.0.info()
        }
        fn sample(&self, u: DVec2) -> (DVec3, f64) {
            let (x, pdf) = self.0.sample(u);
            (if u.x == ONE_MINUS_EPSILON { 1.5 * x } else { x }, pdf)
        }
        fn pdf(&self, x: DVec3) -> f64 {
            self.0.pdf(x)
        }
        fn invert(&self, x: DVec3) -> Option<DVec2> {
            self.0.invert(x)
        }
        fn chart(&self) -> crate::stats::chart::Chi2Chart {
            self.0.chart()
        }
    }

    #[test]
    fn every_catalog_warp_holds_at_its_corners_and_a_warp_off_its_support_does_not() {
        let all = measure().unwrap();
        let bad: Vec<String> = all
            .iter()
            .filter(|e| !e.ok())
            .map(|e| format!("{} at {}: {}", e.warp, e.u, e.problems()))
            .collect();
        assert!(bad.is_empty(), "{bad:?}");
        assert_eq!(all.len(), WARPS.len() * 4 - 2 * one_d_warps(), "{all:?}");
        for name in ["uniform-disk-concentric", "uniform-sphere"] {
            let w = OffAtTheTop(warps::build(name, &Params::default()).unwrap());
            let e = edges_of(&w);
            let caught: Vec<bool> = e.iter().map(|e| !e.ok()).collect();
            // Corners (0,0), (0,1⁻) hold; (1⁻,0), (1⁻,1⁻) are off the support.
            assert_eq!(caught, [false, false, true, true], "{name}: {e:?}");
        }
    }

    fn one_d_warps() -> usize {
        WARPS.iter().filter(|w| w.output.u_dims() == 1).count()
    }

    #[test]
    fn a_sample_outside_or_of_zero_density_is_not_ok() {
        let good = EdgeSample {
            warp: "w".into(),
            u: DVec2::ZERO,
            u_dims: 2,
            x: DVec3::X,
            pdf: 1.0,
            pdf_at_x: 1.0,
            in_chart: true,
        };
        assert!(good.ok() && good.problems().is_empty());
        let zero = EdgeSample {
            pdf_at_x: 0.0,
            ..good.clone()
        };
        assert!(!zero.ok() && !zero.inside(), "{}", zero.problems());
        let nan = EdgeSample {
            x: DVec3::new(f64::NAN, 0.0, 0.0),
            in_chart: false,
            ..good.clone()
        };
        assert_eq!(nan.problems(), "sample not finite; outside the chart");
    }
}
