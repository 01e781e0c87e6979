//! Uniform points on a parallelogram (a rectangle when its edges are orthogonal) in 3D.

use crate::error::{ParamError, finite_vec3};
use crate::math::ONE_MINUS_EPSILON;
use crate::warp::triangle::spanning_cross;
use crate::warp::{Measure, Sampled, Warp};
use glam::{DVec2, DVec3};

/// Uniform points on the parallelogram `center + s·edge_u + t·edge_v`, `s, t ∈ [−½, ½]`
/// (CLI name `uniform-rectangle`).
///
/// # Density
///
/// `pdf(p) = 1/|edge_u × edge_v|` in area on the parallelogram, `0` off it: farther than
/// `δ = 1e-9·(longest edge) + 16ε·|center|` from its plane, or outside it by more than `δ`.
///
/// # Mapping
///
/// The affine map `p = center + (u.x − ½)·edge_u + (u.y − ½)·edge_v` (its Jacobian is the
/// constant `|edge_u × edge_v|`): `u.x` runs along `edge_u`, `u.y` along `edge_v`; `u = 0` is
/// the corner `center − (edge_u + edge_v)/2`.
///
/// # Inverse
///
/// `u = (s + ½, t + ½)` with `s = ((d × edge_v)·c)/|c|²`, `t = ((edge_u × d)·c)/|c|²`,
/// `d = p − center`, `c = edge_u × edge_v`.
///
/// # Example
///
/// ```
/// use mclab::warp::{Warp, rectangle::UniformParallelogram};
/// use glam::{DVec2, DVec3};
/// let r = UniformParallelogram::new(DVec3::ZERO, DVec3::new(2.0, 0.0, 0.0), DVec3::Y).unwrap();
/// let s = r.sample(DVec2::new(0.0, 0.5));
/// assert_eq!(s.x, DVec3::new(-1.0, 0.0, 0.0));
/// assert_eq!(s.pdf, 0.5);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UniformParallelogram {
    center: DVec3,
    edge_u: DVec3,
    edge_v: DVec3,
    cross: DVec3,
    inv_cross2: f64,
    normal: DVec3,
    area: f64,
    pdf: f64,
    tolerance: f64,
    /// Tolerance on `s, t` (the distance tolerance over the smallest width).
    param_tolerance: f64,
}

impl UniformParallelogram {
    /// The parallelogram of finite `center` and finite, non-parallel, non-zero edges.
    pub fn new(center: DVec3, edge_u: DVec3, edge_v: DVec3) -> Result<Self, ParamError> {
        let center = finite_vec3("center", center)?;
        let edge_u = finite_vec3("edge_u", edge_u)?;
        let edge_v = finite_vec3("edge_v", edge_v)?;
        let cross = spanning_cross("edge_u, edge_v", edge_u, edge_v)?;
        let area = cross.length();
        let pdf = 1.0 / area;
        let inv_cross2 = 1.0 / (area * area);
        if !(pdf.is_finite() && inv_cross2.is_finite() && inv_cross2 > 0.0) {
            return Err(ParamError::new(
                "edge_u, edge_v",
                "edges spanning a finite, representable area",
                format!("area {}", crate::error::fmt_number(area)),
            ));
        }
        let longest = edge_u.length().max(edge_v.length());
        let far = (center.abs() + 0.5 * (edge_u.abs() + edge_v.abs())).length();
        let height = area / longest;
        super::resolvable("edge_u, edge_v", height, far)?;
        let tolerance = 1e-9 * longest + 16.0 * f64::EPSILON * far;
        Ok(Self {
            center,
            edge_u,
            edge_v,
            cross,
            inv_cross2,
            normal: cross / area,
            area,
            pdf,
            tolerance,
            param_tolerance: super::triangle::bary_tolerance(tolerance, height, far),
        })
    }

    /// The center.
    pub fn center(&self) -> DVec3 {
        self.center
    }

    /// The first edge (driven by `u.x`).
    pub fn edge_u(&self) -> DVec3 {
        self.edge_u
    }

    /// The second edge (driven by `u.y`).
    pub fn edge_v(&self) -> DVec3 {
        self.edge_v
    }

    /// The unit normal `edge_u × edge_v / |edge_u × edge_v|`.
    pub fn normal(&self) -> DVec3 {
        self.normal
    }

    /// The area `|edge_u × edge_v|`.
    pub fn area(&self) -> f64 {
        self.area
    }

    /// `(s, t) ∈ [−½, ½]²` of `p`, if `p` is on the parallelogram.
    #[inline]
    fn coordinates(&self, p: DVec3) -> Option<DVec2> {
        let d = p - self.center;
        if d.dot(self.normal).abs() > self.tolerance {
            return None;
        }
        let s = d.cross(self.edge_v).dot(self.cross) * self.inv_cross2;
        let t = self.edge_u.cross(d).dot(self.cross) * self.inv_cross2;
        let lim = 0.5 + self.param_tolerance;
        (s.abs() <= lim && t.abs() <= lim).then_some(DVec2::new(s, t))
    }
}

impl Warp for UniformParallelogram {
    type U = DVec2;
    type X = DVec3;
    const MEASURE: Measure = Measure::Area;

    #[inline]
    fn sample(&self, u: DVec2) -> Sampled<DVec3> {
        debug_assert!((0.0..1.0).contains(&u.x) && (0.0..1.0).contains(&u.y));
        Sampled {
            x: self.center + (u.x - 0.5) * self.edge_u + (u.y - 0.5) * self.edge_v,
            pdf: self.pdf,
        }
    }

    #[inline]
    fn pdf(&self, p: DVec3) -> f64 {
        if self.coordinates(p).is_some() {
            self.pdf
        } else {
            0.0
        }
    }

    fn invert(&self, p: DVec3) -> Option<DVec2> {
        let st = self.coordinates(p)?;
        Some((st + 0.5).clamp(DVec2::ZERO, DVec2::splat(ONE_MINUS_EPSILON)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::NeumaierSum;
    use crate::points::stream::{batch_rng, uniform};

    const SEED: u64 = 0x5eed_4ec7;
    const E: f64 = ONE_MINUS_EPSILON;

    fn us(seed: u64, n: usize) -> Vec<DVec2> {
        let mut rng = batch_rng(seed, 0);
        let mut v: Vec<DVec2> = (0..n)
            .map(|_| DVec2::new(uniform(&mut rng), uniform(&mut rng)))
            .collect();
        v.extend([
            DVec2::ZERO,
            DVec2::new(0.5, 0.25),
            DVec2::new(E, E),
            DVec2::new(E, 0.0),
        ]);
        v
    }

    /// Mean and 4σ half-width (α ≈ 6.3e-5, two-sided normal) of the values.
    fn mean_band(xs: impl Iterator<Item = f64>) -> (f64, f64) {
        let (mut n, mut s1, mut s2) = (0.0, NeumaierSum::new(), NeumaierSum::new());
        for x in xs {
            n += 1.0;
            s1.add(x);
            s2.add(x * x);
        }
        let m = s1.value() / n;
        (m, 4.0 * ((s2.value() / n - m * m).max(0.0) / n).sqrt())
    }

    fn shapes() -> Vec<UniformParallelogram> {
        vec![
            UniformParallelogram::new(
                DVec3::ZERO,
                DVec3::new(40.0, 0.0, 0.0),
                DVec3::new(0.0, 40.0, 0.0),
            )
            .unwrap(),
            UniformParallelogram::new(
                DVec3::new(0.7, 0.2, 2.0),
                DVec3::new(1.0, 0.5, -0.2),
                DVec3::new(-0.3, 1.0, 0.4),
            )
            .unwrap(),
            UniformParallelogram::new(
                DVec3::splat(1e6),
                DVec3::new(1.0, 0.0, 0.0),
                DVec3::new(1.0, 1.0, 1.0),
            )
            .unwrap(),
            UniformParallelogram::new(
                DVec3::ONE,
                DVec3::new(1e-7, 0.0, 0.0),
                DVec3::new(0.0, 1e-7, 0.0),
            )
            .unwrap(),
        ]
    }

    #[test]
    fn fixed_points_pin_the_axis_convention() {
        let r = UniformParallelogram::new(
            DVec3::new(1.0, 2.0, 3.0),
            DVec3::new(2.0, 0.0, 0.0),
            DVec3::new(0.0, 4.0, 0.0),
        )
        .unwrap();
        assert_eq!(r.sample(DVec2::ZERO).x, DVec3::new(0.0, 0.0, 3.0));
        assert_eq!(r.sample(DVec2::new(0.5, 0.25)).x, DVec3::new(1.0, 1.0, 3.0));
        assert!((r.sample(DVec2::new(E, E)).x - DVec3::new(2.0, 4.0, 3.0)).length() < 1e-14);
        assert_eq!(r.area(), 8.0);
        assert_eq!(r.normal(), DVec3::Z);
        assert_eq!(
            (r.center(), r.edge_u(), r.edge_v()),
            (
                DVec3::new(1.0, 2.0, 3.0),
                DVec3::new(2.0, 0.0, 0.0),
                DVec3::new(0.0, 4.0, 0.0)
            )
        );
    }

    #[test]
    fn constructor_errors() {
        let c = DVec3::ZERO;
        assert!(UniformParallelogram::new(c, DVec3::X, 3.0 * DVec3::X).is_err());
        assert!(UniformParallelogram::new(c, DVec3::ZERO, DVec3::Y).is_err());
        assert!(UniformParallelogram::new(c, DVec3::X, DVec3::ZERO).is_err());
        assert!(UniformParallelogram::new(c, DVec3::X, DVec3::new(1.0, 1e-14, 0.0)).is_err());
        assert!(UniformParallelogram::new(DVec3::splat(f64::NAN), DVec3::X, DVec3::Y).is_err());
        assert!(
            UniformParallelogram::new(c, DVec3::new(f64::INFINITY, 0.0, 0.0), DVec3::Y).is_err()
        );
        let e = UniformParallelogram::new(c, DVec3::X, DVec3::X)
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("edge_u, edge_v: must be non-degenerate") && !e.contains('\n'),
            "{e}"
        );
    }

    /// Midpoint rule over `center + s·edge_u + t·edge_v`, `(s, t) ∈ [−0.55, 0.55]²`, Jacobian
    /// `A`: the boundary cuts `4n` of `n²` cells, error below `4/n` relative to the
    /// enlarged domain (`1.21`); stated tolerance `5/n = 2.5e-3`.
    #[test]
    fn pdf_integrates_to_one() {
        for r in shapes() {
            let n = 2000;
            let h = 1.1 / n as f64;
            let mut sum = 0.0;
            for i in 0..n {
                for j in 0..n {
                    let (s, t) = (-0.55 + (i as f64 + 0.5) * h, -0.55 + (j as f64 + 0.5) * h);
                    sum += r.pdf(r.center() + s * r.edge_u() + t * r.edge_v()) * r.area() * h * h;
                }
            }
            assert!((sum - 1.0).abs() < 5.0 / n as f64, "{sum}");
        }
    }

    /// `E[1/pdf] = A` (zero variance), `E[(p − center)/pdf] = 0` and
    /// `E[((p − c)·n_u)²/pdf]` = `A·|edge_u|²/12` for `n_u ⟂ edge_v` (4σ bands).
    #[test]
    fn unbiased_moments() {
        let u = us(SEED, 100_000);
        for r in shapes() {
            for k in 0..3 {
                let (m, h) = mean_band(u.iter().map(|&u| {
                    let s = r.sample(u);
                    assert!((1.0 / s.pdf - r.area()).abs() <= 1e-15 * r.area());
                    (s.x - r.center())[k] / s.pdf
                }));
                assert!(
                    m.abs() <= h + 1e-12 * r.area() * r.center().length().max(1.0),
                    "{k}: {m} ± {h}"
                );
            }
            let nu = r.edge_v().cross(r.normal()).normalize();
            let (m, h) = mean_band(u.iter().map(|&u| {
                let s = r.sample(u);
                (s.x - r.center()).dot(nu).powi(2) / s.pdf
            }));
            let exact = r.area() * r.edge_u().dot(nu).powi(2) / 12.0;
            assert!(
                (m - exact).abs() <= h + 1e-9 * exact,
                "{m} vs {exact} ± {h}"
            );
        }
    }

    #[test]
    fn sample_pdf_and_inverse_agree() {
        for r in shapes() {
            // Coordinates of size |center| are resolved to ~ε|center|, i.e. ε|center|/edge in u.
            let tol = 1e-9f64.max(8.0 * f64::EPSILON * r.center().length() / r.area().sqrt());
            for u in us(SEED + 1, 5000) {
                let s = r.sample(u);
                assert!(s.x.is_finite());
                assert_eq!(r.pdf(s.x), s.pdf, "{u}");
                let back = r.invert(s.x).unwrap();
                assert!((back - u).abs().max_element() < tol, "{u} {back}");
            }
        }
    }

    #[test]
    fn pdf_is_zero_outside() {
        let r = UniformParallelogram::new(DVec3::ZERO, DVec3::X, DVec3::Y).unwrap();
        assert_eq!(r.pdf(DVec3::new(0.51, 0.0, 0.0)), 0.0);
        assert_eq!(r.pdf(DVec3::new(0.0, -0.51, 0.0)), 0.0);
        assert_eq!(r.pdf(DVec3::new(0.1, 0.1, 1e-6)), 0.0);
        assert!(r.pdf(DVec3::new(0.5, 0.5, 1e-12)) > 0.0);
        assert!(r.invert(DVec3::new(2.0, 0.0, 0.0)).is_none());
    }
}
