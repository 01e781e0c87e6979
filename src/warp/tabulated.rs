//! Piecewise-constant densities from tables: 1D on an interval, 2D on a rectangle.

use super::{Measure, Sampled, Warp};
use crate::error::ParamError;
use crate::math::{NeumaierSum, ONE_MINUS_EPSILON};
use glam::DVec2;

/// A piecewise-constant density on `[min, max]` from `n` non-negative values.
///
/// # Density
/// `p(x) = f_i / ∫f` on bin `i = ⌊n (x − min)/(max − min)⌋` (length measure), with
/// `∫f = Σ f_i (max − min)/n`; `0` outside `[min, max]`. [`Tabulated1D::new`] refuses an
/// all-zero table (as [`super::alias::AliasTable`] does); an all-zero row of a
/// [`Tabulated2D`] (never chosen) is uniform, `p = 1/(max − min)`.
///
/// # Mapping
/// The CDF at the bin edges, `cdf_i = Σ_{k<i} f_k / Σ f` (compensated sums, `cdf_n = 1`
/// exactly, zero bins of zero width); bin `i` is the last with `cdf_i ≤ u` (binary search),
/// so a zero-valued bin is never chosen; within it, `x` is linear in `u` (pbrt-v4 §A.4.1,
/// PiecewiseConstant1D[^pbrt]). Samples lie in `[min, max)`; `x` is nudged by an ulp if
/// rounding moved it across a bin edge, so `pdf(x)` is the density it was drawn with.
///
/// # Inverse
/// `u = cdf_i + (cdf_{i+1} − cdf_i)·(n (x − min)/(max − min) − i)`.
///
/// # Example
/// ```
/// use mclab::warp::{Warp, tabulated::Tabulated1D};
/// let t = Tabulated1D::new(&[1.0, 0.0, 3.0], 0.0, 3.0).unwrap();
/// let s = t.sample(0.5); // the CDF at bin edges is 0, ¼, ¼, 1
/// assert!((s.x - 2.0 - 1.0 / 3.0).abs() < 1e-15);
/// assert!((s.pdf - 0.75).abs() < 1e-15);
/// assert_eq!(t.integral(), 4.0);
/// ```
///
/// [^pbrt]: Pharr, Jakob, Humphreys 2023, *Physically Based Rendering*, 4th ed., §A.4.1.
#[derive(Debug, Clone, PartialEq)]
pub struct Tabulated1D {
    func: Vec<f64>,
    cdf: Vec<f64>,
    min: f64,
    max: f64,
    /// `∫f` over `[min, max]` as given (`0` for an all-zero table).
    integral: f64,
}

/// Checks one table entry: finite and `≥ 0`.
fn check_value(i: usize, f: f64) -> Result<(), ParamError> {
    if f.is_finite() && f >= 0.0 {
        Ok(())
    } else {
        Err(ParamError::new(
            format!("values[{i}]"),
            "finite and >= 0",
            f,
        ))
    }
}

impl Tabulated1D {
    /// A table of `values` (non-empty; each finite, `≥ 0`; not all zero) over
    /// `[min, max]`, `min < max` finite.
    pub fn new(values: &[f64], min: f64, max: f64) -> Result<Self, ParamError> {
        for (i, &f) in values.iter().enumerate() {
            check_value(i, f)?;
        }
        if !values.is_empty() && values.iter().all(|&f| f == 0.0) {
            return Err(ParamError::new(
                "values",
                "not all zero (an all-zero table is no density)",
                format!("{} zeros", values.len()),
            ));
        }
        Self::checked(values.to_vec(), min, max)
    }

    fn checked(func: Vec<f64>, min: f64, max: f64) -> Result<Self, ParamError> {
        let n = func.len();
        if n == 0 {
            return Err(ParamError::new("values", "a non-empty list", "[]"));
        }
        if !min.is_finite() {
            return Err(ParamError::new("min", "a finite number", min));
        }
        if !(max.is_finite() && max > min && (max - min).is_finite()) {
            return Err(ParamError::new(
                "max",
                format!("finite and > min = {}", crate::error::fmt_number(min)),
                max,
            ));
        }
        let mut sum = NeumaierSum::new();
        let mut cdf = Vec::with_capacity(n + 1);
        cdf.push(0.0);
        for &f in &func {
            sum.add(f);
            cdf.push(sum.value());
        }
        let total = sum.value();
        if !total.is_finite() {
            return Err(ParamError::new("values", "of finite sum", total));
        }
        let integral = total * ((max - min) / n as f64);
        if !(1.0 / (max - min)).is_finite() {
            return Err(ParamError::new("max", "with 1/(max − min) finite", max));
        }
        let peak = func.iter().copied().fold(0.0, f64::max);
        if total > 0.0 && !(peak / integral).is_finite() {
            return Err(ParamError::new(
                "values",
                "with a finite peak density max(f)/∫f",
                peak / integral,
            ));
        }
        if total == 0.0 {
            cdf.iter_mut()
                .enumerate()
                .for_each(|(i, c)| *c = i as f64 / n as f64);
        } else {
            for i in 1..=n {
                cdf[i] = if func[i - 1] == 0.0 {
                    cdf[i - 1]
                } else {
                    (cdf[i] / total).max(cdf[i - 1])
                };
            }
            cdf[n] = 1.0;
        }
        Ok(Self {
            func,
            cdf,
            min,
            max,
            integral,
        })
    }

    /// `∫f` over `[min, max]` of the table as given: `Σ f_i (max − min)/n`.
    pub fn integral(&self) -> f64 {
        self.integral
    }

    /// The number of bins `n`.
    pub fn len(&self) -> usize {
        self.func.len()
    }

    /// Always `false`: a table has at least one bin.
    pub fn is_empty(&self) -> bool {
        self.func.is_empty()
    }

    /// The CDF at the `n + 1` bin edges, from `0` to `1`.
    pub fn cdf(&self) -> &[f64] {
        &self.cdf
    }

    /// The table values `f_i`.
    pub fn func(&self) -> &[f64] {
        &self.func
    }

    /// The support `[min, max]`.
    pub fn support(&self) -> (f64, f64) {
        (self.min, self.max)
    }

    /// The bin holding `x ∈ [min, max]`.
    #[inline]
    fn bin(&self, x: f64) -> usize {
        let n = self.func.len();
        let c = (x - self.min) / (self.max - self.min) * n as f64;
        (c.max(0.0) as usize).min(n - 1)
    }

    /// The density of bin `i`.
    #[inline]
    fn bin_pdf(&self, i: usize) -> f64 {
        if self.integral > 0.0 {
            self.func[i] / self.integral
        } else {
            1.0 / (self.max - self.min)
        }
    }

    /// The sample for `u`, its density and its bin.
    fn sample_bin(&self, u: f64) -> (f64, f64, usize) {
        debug_assert!((0.0..1.0).contains(&u));
        let n = self.func.len();
        let i = self.cdf[1..n].partition_point(|&c| c <= u);
        let width = self.cdf[i + 1] - self.cdf[i];
        let du = if width > 0.0 {
            ((u - self.cdf[i]) / width).clamp(0.0, ONE_MINUS_EPSILON)
        } else {
            0.0
        };
        let t = (i as f64 + du) / n as f64;
        let mut x = (self.min + t * (self.max - self.min)).clamp(self.min, self.max.next_down());
        for _ in 0..64 {
            match self.bin(x).cmp(&i) {
                std::cmp::Ordering::Greater => x = x.next_down(),
                std::cmp::Ordering::Less => x = x.next_up(),
                std::cmp::Ordering::Equal => break,
            }
        }
        (x, self.bin_pdf(i), i)
    }
}

impl Warp for Tabulated1D {
    type U = f64;
    type X = f64;
    const MEASURE: Measure = Measure::Length;

    fn sample(&self, u: f64) -> Sampled<f64> {
        let (x, pdf, _) = self.sample_bin(u);
        Sampled { x, pdf }
    }

    fn pdf(&self, x: f64) -> f64 {
        if (self.min..=self.max).contains(&x) {
            self.bin_pdf(self.bin(x))
        } else {
            0.0
        }
    }

    fn invert(&self, x: f64) -> Option<f64> {
        if !(self.min..=self.max).contains(&x) {
            return None;
        }
        let n = self.func.len();
        let i = self.bin(x);
        let c = (x - self.min) / (self.max - self.min) * n as f64;
        let delta = (c - i as f64).clamp(0.0, 1.0);
        let u = self.cdf[i] + delta * (self.cdf[i + 1] - self.cdf[i]);
        Some(u.clamp(0.0, ONE_MINUS_EPSILON))
    }
}

/// A piecewise-constant density on a rectangle from an `nu × nv` table.
///
/// # Density
/// `p(x, y) = f_{j,i} / ∫f` on cell `(i, j)` (area measure on `[min, max]`, by default
/// `[0,1]²`), `i` along x (`nu` columns), `j` along y (`nv` rows); `0` outside. A
/// row-major table: `values[j·nu + i]`. An all-zero table is uniform.
///
/// # Mapping
/// `u.y` picks `y` from the marginal over rows (row integrals), then `u.x` picks `x` from
/// the chosen row's conditional (pbrt-v4 §A.4.2, PiecewiseConstant2D[^pbrt]); each step is
/// a [`Tabulated1D`]. Axis convention: `u.x` drives `x`, `u.y` drives `y`.
///
/// # Inverse
/// `u.y` from the marginal's inverse at `y`, `u.x` from the row's conditional at `x`.
///
/// # Example
/// ```
/// use glam::DVec2;
/// use mclab::warp::{Warp, tabulated::Tabulated2D};
/// // Row 0 (y < ½) is empty, row 1 holds 1 and 3.
/// let t = Tabulated2D::new(&[0.0, 0.0, 1.0, 3.0], 2, 2).unwrap();
/// let s = t.sample(DVec2::new(0.5, 0.5));
/// assert!(s.x.y >= 0.5 && s.x.x >= 0.5);
/// assert!((s.pdf - 3.0).abs() < 1e-15);
/// ```
///
/// [^pbrt]: Pharr, Jakob, Humphreys 2023, *Physically Based Rendering*, 4th ed., §A.4.2.
#[derive(Debug, Clone, PartialEq)]
pub struct Tabulated2D {
    conditional: Vec<Tabulated1D>,
    marginal: Tabulated1D,
    /// `pdf_y(j)·pdf_x(i | j)` of cell `(i, j)`, row-major: the product [`Warp::pdf`] returns
    /// (the same product of the same two factors the sample carries), looked up instead of
    /// recomputed from two tables per call.
    cell_pdf: Vec<f64>,
    min: DVec2,
    max: DVec2,
}

impl Tabulated2D {
    /// A table of `nu × nv` values (row-major, `nv` rows of `nu`) on `[0,1]²`.
    pub fn new(values: &[f64], nu: usize, nv: usize) -> Result<Self, ParamError> {
        Self::on_domain(values, nu, nv, DVec2::ZERO, DVec2::ONE)
    }

    /// A table of `nu × nv` values (row-major, `nv` rows of `nu`) on `[min, max]`.
    pub fn on_domain(
        values: &[f64],
        nu: usize,
        nv: usize,
        min: DVec2,
        max: DVec2,
    ) -> Result<Self, ParamError> {
        if nu == 0 {
            return Err(ParamError::new("nu", ">= 1", nu));
        }
        if nv == 0 {
            return Err(ParamError::new("nv", ">= 1", nv));
        }
        if nu.checked_mul(nv) != Some(values.len()) {
            return Err(ParamError::new(
                "values",
                format!("nu·nv = {nu}·{nv} values"),
                format!("{} values", values.len()),
            ));
        }
        for (i, &f) in values.iter().enumerate() {
            check_value(i, f)?;
        }
        let conditional = values
            .chunks_exact(nu)
            .map(|row| Tabulated1D::checked(row.to_vec(), min.x, max.x))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| e.within("x "))?;
        let rows = conditional.iter().map(|c| c.integral()).collect();
        let marginal = Tabulated1D::checked(rows, min.y, max.y).map_err(|e| e.within("y "))?;
        let cell_pdf = conditional
            .iter()
            .enumerate()
            .flat_map(|(j, row)| {
                let pdf_y = marginal.bin_pdf(j);
                (0..nu).map(move |i| pdf_y * row.bin_pdf(i))
            })
            .collect();
        Ok(Self {
            conditional,
            marginal,
            cell_pdf,
            min,
            max,
        })
    }

    /// `∫f` over the domain of the table as given.
    pub fn integral(&self) -> f64 {
        self.marginal.integral()
    }

    /// The marginal over rows (`y`).
    pub fn marginal(&self) -> &Tabulated1D {
        &self.marginal
    }

    /// The domain `(min, max)`.
    pub fn support(&self) -> (DVec2, DVec2) {
        (self.min, self.max)
    }
}

impl Warp for Tabulated2D {
    type U = DVec2;
    type X = DVec2;
    const MEASURE: Measure = Measure::Area;

    fn sample(&self, u: DVec2) -> Sampled<DVec2> {
        let (y, pdf_y, j) = self.marginal.sample_bin(u.y);
        let (x, pdf_x, _) = self.conditional[j].sample_bin(u.x);
        Sampled {
            x: DVec2::new(x, y),
            pdf: pdf_x * pdf_y,
        }
    }

    // Inlined into the chi-square's quadrature, which evaluates it at every node.
    #[inline]
    fn pdf(&self, p: DVec2) -> f64 {
        // Every row shares the x support and bin count, so row 0 locates the column.
        let column = &self.conditional[0];
        if !(self.marginal.min..=self.marginal.max).contains(&p.y)
            || !(column.min..=column.max).contains(&p.x)
        {
            return 0.0;
        }
        self.cell_pdf[self.marginal.bin(p.y) * column.len() + column.bin(p.x)]
    }

    fn invert(&self, p: DVec2) -> Option<DVec2> {
        let uy = self.marginal.invert(p.y)?;
        let ux = self.conditional[self.marginal.bin(p.y)].invert(p.x)?;
        Some(DVec2::new(ux, uy))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const EDGES: [f64; 3] = [0.0, 0.5, ONE_MINUS_EPSILON];

    #[test]
    fn fixed_points_1d() {
        let t = Tabulated1D::new(&[0.0, 2.0, 0.0, 2.0, 0.0], -1.0, 4.0).unwrap();
        // u = 0 skips the leading zero bin; u = ½ is the edge into bin 3; the top stays in 3.
        assert_eq!(t.sample(0.0).x, 0.0);
        assert_eq!(t.sample(0.5).x, 2.0);
        let top = t.sample(ONE_MINUS_EPSILON);
        assert!(top.x < 3.0 && top.x > 3.0 - 1e-14 && top.pdf == 0.5);
        assert_eq!(t.cdf(), &[0.0, 0.0, 0.5, 0.5, 1.0, 1.0]);
        assert_eq!(t.integral(), 4.0);
        assert_eq!(t.len(), 5);
        assert_eq!(t.func()[1], 2.0);
        assert_eq!(t.pdf(4.5), 0.0);
        assert_eq!(t.pdf(-0.5), 0.0);
    }

    #[test]
    fn all_zero_is_refused_and_errors_name_the_index() {
        let e = Tabulated1D::new(&[0.0; 4], 0.0, 2.0).unwrap_err();
        assert_eq!(e.name, "values");
        // An all-zero row of a 2D table is never chosen; it stays a uniform conditional.
        let t = Tabulated1D::checked(vec![0.0; 4], 0.0, 2.0).unwrap();
        assert_eq!(t.integral(), 0.0);
        assert_eq!(t.sample(0.3).x, 0.6);
        assert_eq!(t.sample(0.3).pdf, 0.5);
        let e = Tabulated1D::new(&[1.0, f64::NAN], 0.0, 1.0).unwrap_err();
        assert_eq!(e.name, "values[1]");
        assert_eq!(
            Tabulated1D::new(&[1.0, 2.0, -1.0], 0.0, 1.0)
                .unwrap_err()
                .name,
            "values[2]"
        );
        assert!(Tabulated1D::new(&[f64::INFINITY], 0.0, 1.0).is_err());
        assert!(Tabulated1D::new(&[], 0.0, 1.0).is_err());
        assert!(Tabulated1D::new(&[1.0], 1.0, 1.0).is_err());
        assert!(Tabulated1D::new(&[1e308, 1e308], 0.0, 1.0).is_err());
        assert!(Tabulated1D::new(&[1.0, 0.0], 0.0, 1e-310).is_err());
        assert!(Tabulated1D::new(&[1e-300, 0.0], 0.0, 1e-10).is_ok());
        assert!(Tabulated2D::new(&[1.0; 5], 2, 2).is_err());
        assert!(Tabulated2D::new(&[], 0, 2).is_err());
        assert_eq!(
            Tabulated2D::new(&[1.0, 1.0, 1.0, -2.0], 2, 2)
                .unwrap_err()
                .name,
            "values[3]"
        );
    }

    #[test]
    fn zero_bins_are_never_sampled_and_round_trips_hold() {
        let f = [0.0, 1e-9, 0.0, 0.0, 5.0, 1.0, 0.0, 3.0, 0.0];
        let t = Tabulated1D::new(&f, 0.25, 9.25).unwrap();
        for k in 0..=9000 {
            let u = (k as f64 / 9000.0).min(ONE_MINUS_EPSILON);
            let s = t.sample(u);
            let bin = t.bin(s.x);
            assert!(f[bin] > 0.0 && s.pdf > 0.0, "u={u} x={}", s.x);
            assert_eq!(s.pdf, t.pdf(s.x));
            let back = t.invert(s.x).unwrap();
            assert!((back - u).abs() <= 1e-9, "u={u} back={back}");
        }
    }

    #[test]
    fn density_integrates_to_one_1d() {
        let f = [0.5, 0.0, 2.0, 7.0, 0.25];
        let t = Tabulated1D::new(&f, -2.0, 3.0).unwrap();
        // Midpoint rule on 1000 cells per bin is exact for a piecewise constant.
        let mut s = NeumaierSum::new();
        let m = 5000;
        for k in 0..m {
            s.add(t.pdf(-2.0 + (k as f64 + 0.5) * 5.0 / m as f64) * 5.0 / m as f64);
        }
        assert!((s.value() - 1.0).abs() < 1e-13);
    }

    #[test]
    fn two_d_fixed_points_pdf_and_round_trip() {
        // 3 × 2, row 0 = (1, 0, 1), row 1 = (0, 0, 2).
        let v = [1.0, 0.0, 1.0, 0.0, 0.0, 2.0];
        let t = Tabulated2D::new(&v, 3, 2).unwrap();
        assert!((t.integral() - 4.0 / 6.0).abs() < 1e-15);
        let s = t.sample(DVec2::ZERO);
        assert_eq!(s.x, DVec2::ZERO);
        assert!((s.pdf - 1.5).abs() < 1e-15);
        let s = t.sample(DVec2::splat(ONE_MINUS_EPSILON));
        assert!(s.x.x < 1.0 && s.x.y < 1.0 && (s.pdf - 3.0).abs() < 1e-15);
        // u.y = ½ is the edge to row 1, whose only mass is in column 2.
        let s = t.sample(DVec2::new(0.0, 0.5));
        assert!((s.x - DVec2::new(2.0 / 3.0, 0.5)).abs().max_element() < 1e-15);
        assert_eq!(s.pdf, 3.0);
        let mut sum = NeumaierSum::new();
        let m = 600;
        for a in 0..m {
            for b in 0..m {
                let p = DVec2::new((a as f64 + 0.5) / m as f64, (b as f64 + 0.5) / m as f64);
                sum.add(t.pdf(p) / (m * m) as f64);
            }
        }
        assert!((sum.value() - 1.0).abs() < 1e-12);
        for a in 0..=40 {
            for b in EDGES.iter().chain(&[0.3, 0.7]) {
                let u = DVec2::new((a as f64 / 40.0).min(ONE_MINUS_EPSILON), *b);
                let s = t.sample(u);
                assert!(s.pdf > 0.0);
                assert!((s.pdf - t.pdf(s.x)).abs() <= 1e-12 * s.pdf);
                let back = t.invert(s.x).unwrap();
                assert!((back - u).abs().max_element() <= 1e-9, "u={u} back={back}");
            }
        }
    }

    #[test]
    fn two_d_on_domain_scales_the_density() {
        let t = Tabulated2D::on_domain(
            &[1.0, 3.0],
            2,
            1,
            DVec2::new(-1.0, 2.0),
            DVec2::new(1.0, 6.0),
        )
        .unwrap();
        let s = t.sample(DVec2::new(0.5, 0.5));
        // The CDF over x is 0, ¼, 1: u.x = ½ falls in column 1 at x = ⅓ of its width.
        assert!((s.x.x - 1.0 / 3.0).abs() < 1e-15 && (s.x.y - 4.0).abs() < 1e-15);
        assert!((s.pdf - 0.75 / 4.0).abs() < 1e-15);
        assert_eq!(t.pdf(DVec2::new(0.0, 7.0)), 0.0);
    }
}
