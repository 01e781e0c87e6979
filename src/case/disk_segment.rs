//! The irradiance of a disk light cut by the receiver's horizon: the contour integral of
//! Lambert's formula over the visible arc and the horizon chord, with a slice integral of
//! positive terms where the contour's terms cancel.

use crate::math::sqr;
use glam::DVec3;

/// The contour form is used while its terms' absolute sum is at most this multiple of the
/// result: its rounding error is a few ulps of that sum, so `10²` keeps about `10⁻¹³`
/// relative. Beyond it (tiny disks, thin slivers above the horizon) the slice integral is.
const MAX_CANCELLATION: f64 = 1e2;

/// `E/L` for the part above the receiver's horizon `n·x = 0` of a one-sided disk (centre
/// `c`, unit emitting normal `m` facing the origin, `h = −m·c > 0`, radius `r`) that the
/// horizon plane cuts (`|n·c| < r·|n × m|`), seen from a receiver at the origin with unit
/// normal `n`.
///
/// # Measure
///
/// `E/L = ∫_seg cos θ cos θ′/d² dA = h ∫_seg (n·p)/|p|⁴ dA` over the circular segment of the
/// disk above the horizon (area measure on the disk's plane; `cos θ′ = h/|p|`).
///
/// # Contour form
///
/// Lambert's formula¹ in Arvo's contour form² makes `E/L = −½ ∮ n·(p × dp)/|p|²` around the
/// segment's boundary, counter-clockwise about `m`: the rim's arc above the horizon and the
/// chord where the horizon plane cuts the disk.
///
/// - The arc, in a frame `(e₁, e₂, m)` with `e₁` along the centre's offset in the plane
///   (`c = −h m + a e₁`) and `p(ψ) = c + r(cos ψ e₁ + sin ψ e₂)`, is
///   `∫ (A + B cos ψ + C sin ψ)/(Z + K cos ψ) dψ` over `ψ ∈ [ψ↑ − β, ψ↑ + β]` (`ψ↑` the
///   direction of steepest ascent of `n·p` in the plane, `cos β = −n·c/(r|n × m|)`), with
///   `A = r² n·m`, `B = r(h n·e₁ + a n·m)`, `C = r h n·e₂`, `Z = |c|² + r²`, `K = 2ar`. Its
///   three parts are the standard integrals
///   `∫dψ/(Z + K cos ψ) = (2/S) atan(ρ tan(ψ/2))` (`S = √(Z² − K²)`, `ρ = √((Z − K)/(Z + K))`),
///   `∫cos ψ dψ/(Z + K cos ψ) = (ψ − Z∫dψ/(Z + K cos ψ))/K` and
///   `∫sin ψ dψ/(Z + K cos ψ) = −ln(Z + K cos ψ)/K`³. They are evaluated without
///   cancellation: the difference of the `atan`s over the arc as one `atan2` (no branch of
///   `tan(ψ/2)` is crossed), `ψ − Z∫…` from `1 − ρ = 2K/(√(Z+K)(√(Z+K) + √(Z−K)))` and
///   `Z/S − 1 = K²/(S(Z + S))` so that it is formed as a multiple of `K`, and the logarithm
///   as `ln1p`; `Z ± K = h² + (a ± r)²`.
/// - The chord lies in the horizon plane, so Lambert's edge term (the angle the edge subtends
///   times the cosine between `n` and the normal of the plane through the origin and the
///   edge) is the signed angle it subtends, `atan2(n·(q₁ × q₀), q₁·q₀)`.
///
/// # Slice form
///
/// For a disk much smaller than its distance, or a thin sliver above the horizon, the arc
/// and chord terms are `O(r/d)` while `E/L` is `O((r/d)³)`: where the terms' absolute sum
/// exceeds [`MAX_CANCELLATION`] times the result, `E/L` is instead integrated over slices of
/// the segment parallel to the chord, every term positive. With `e_u` the unit projection of
/// `n` on the disk's plane, `e_v = m × e_u` (so `n·p = n·c + |n × m| u` does not depend on
/// `v`), `p = c + u e_u + v e_v`, `u = r cos τ` (`τ ∈ [0, β]`) and `v ∈ [−r sin τ, r sin τ]`:
/// `E/L = h ∫₀^β |n × m| r (cos τ − cos β) V(τ) r sin τ dτ`, where the slice integral
/// `V = ∫ dv/((v + c_v)² + D)²` (`D = h² + (c_u + u)²`) is, with `x = v + c_v = √D tan θ`,
/// `V = ((Δθ − sin Δθ) + (1 + cos(θ₀ + θ₁)) sin Δθ)/(2D^{3/2})`, both terms non-negative
/// and each formed without cancellation. The outer integral of an analytic function on a
/// closed interval is adaptive Gauss–Legendre (16 points a panel, a panel halved until its
/// halves agree with it to `10⁻¹⁵` of the estimate in proportion to its width): the rule
/// converges geometrically, so that difference bounds the whole panel's error, and the
/// halves' sum, which is kept, is far more accurate.
///
/// ¹ J. H. Lambert 1760, *Photometria*. ² J. Arvo 1995, "Applications of irradiance tensors
/// to the simulation of non-Lambertian phenomena" (SIGGRAPH), the irradiance of a polygon as
/// a boundary integral. ³ I. S. Gradshteyn, I. M. Ryzhik, *Table of Integrals, Series, and
/// Products*, 2.553.3 and 2.551.
pub(crate) fn cut_disk_irradiance(c: DVec3, m: DVec3, r: f64, n: DVec3) -> f64 {
    let terms = contour_terms(c, m, r, n);
    let sum: f64 = terms.iter().sum();
    let scale: f64 = terms.iter().map(|t| t.abs()).sum();
    if sum.abs() * MAX_CANCELLATION >= scale {
        return (-0.5 * sum).max(0.0);
    }
    slice_integral(c, m, r, n)
}

/// The geometry of a cut disk shared by both forms.
struct Cut {
    h: f64,
    /// `|n × m|`.
    s: f64,
    /// `n·m`.
    nm: f64,
    /// `e_u`, `e_v`.
    eu: DVec3,
    ev: DVec3,
    cos_beta: f64,
    sin_beta: f64,
    beta: f64,
}

impl Cut {
    fn new(c: DVec3, m: DVec3, r: f64, n: DVec3) -> Cut {
        let h = -m.dot(c);
        let nm = n.dot(m);
        let nt = n - nm * m;
        let s = nt.length();
        let eu = nt / s;
        let ev = m.cross(eu);
        let nc = n.dot(c);
        let rs = r * s;
        // 1 ± cos β from the heights of the disk's top (n·c + rs) and bottom (n·c − rs)
        // above the horizon, so that a thin sliver keeps its digits.
        let one_minus = ((rs + nc) / rs).clamp(0.0, 2.0);
        let one_plus = ((rs - nc) / rs).clamp(0.0, 2.0);
        let cos_beta = (-nc / rs).clamp(-1.0, 1.0);
        let sin_beta = (one_minus * one_plus).sqrt().min(1.0);
        Cut {
            h,
            s,
            nm,
            eu,
            ev,
            cos_beta,
            sin_beta,
            beta: sin_beta.atan2(cos_beta),
        }
    }
}

/// The summands of `∮ n·(p × dp)/|p|²` (see [`cut_disk_irradiance`]): the arc's
/// `A∫1/(Z + K cos ψ)`, its `B∫cos ψ/(Z + K cos ψ)` in two parts, its
/// `C∫sin ψ/(Z + K cos ψ)`, and the chord's signed angle; `E/L = −½·Σ`.
pub(crate) fn contour_terms(c: DVec3, m: DVec3, r: f64, n: DVec3) -> [f64; 5] {
    let g = Cut::new(c, m, r, n);
    let h = g.h;
    let c_perp = c + h * m;
    let a = c_perp.length();
    let e1 = if a > 0.0 { c_perp / a } else { g.eu };
    let e2 = m.cross(e1);
    let (n1, n2) = (n.dot(e1), n.dot(e2));
    let psi_up = g.eu.dot(e2).atan2(g.eu.dot(e1));
    let coef_a = r * r * g.nm;
    let coef_b = r * (h * n1 + a * g.nm);
    let coef_c = r * h * n2;
    let z_minus = sqr(h) + sqr(a - r);
    let z_plus = sqr(h) + sqr(a + r);
    let z = sqr(h) + sqr(a) + sqr(r);
    let k = 2.0 * a * r;
    let s_big = (z_minus * z_plus).sqrt();
    let rho = (z_minus / z_plus).sqrt();
    let (sb, cb, beta) = (g.sin_beta, g.cos_beta, g.beta);
    let phi0 = psi_up - beta;
    let (s0, c0) = (0.5 * phi0).sin_cos();
    let (s1, c1) = (0.5 * (psi_up + beta)).sin_cos();
    // Half the change of 2·atan(ρ tan(ψ/2)) over the arc (in [0, π]).
    let den = c0 * c1 + rho * rho * s0 * s1;
    let dpsi = 2.0 * (rho * sb).atan2(den);
    let j = dpsi / s_big;
    let (d1, d2) = if k == 0.0 {
        (2.0 * psi_up.cos() * sb / z, 0.0)
    } else {
        // (Δψ − ΔΨ)/K: the angle between e^{iβ} and den + iρ sin β, whose imaginary part
        // carries the factor 1 − ρ = Kσ.
        let sz_plus = z_plus.sqrt();
        let sigma = 2.0 / (sz_plus * (sz_plus + z_minus.sqrt()));
        let y = k * sigma * sb * (c0 * c1 - rho * s0 * s1);
        let x = cb * den + rho * sb * sb;
        (2.0 * y.atan2(x) / k, k * dpsi / (s_big * (z + s_big)))
    };
    // ∫ sin ψ/(Z + K cos ψ) = −ln(|q₁|²/|q₀|²)/K, |q₁|² − |q₀|² = −2K sin ψ↑ sin β.
    let (sp0, cp0) = phi0.sin_cos();
    let q0_sq = sqr(h) + sqr(a + r * cp0) + sqr(r * sp0);
    let xx = -2.0 * psi_up.sin() * sb / q0_sq;
    let yy = k * xx;
    let ratio = if yy == 0.0 { 1.0 } else { yy.ln_1p() / yy };
    let lg = -xx * ratio;
    // The chord from q₁ (end of the arc) back to q₀.
    let q0 = c + r * (cb * g.eu - sb * g.ev);
    let q1 = c + r * (cb * g.eu + sb * g.ev);
    let dq = 2.0 * r * sb * g.ev;
    let chord = n.dot(dq.cross(q0)).atan2(q1.dot(q0));
    [coef_a * j, coef_b * d1, -coef_b * d2, coef_c * lg, chord]
}

/// `E/L` by the slice form (see [`cut_disk_irradiance`]).
pub(crate) fn slice_integral(c: DVec3, m: DVec3, r: f64, n: DVec3) -> f64 {
    let g = Cut::new(c, m, r, n);
    let (cu, cv) = (c.dot(g.eu), c.dot(g.ev));
    let h = g.h;
    let beta = g.beta;
    let f = |tau: f64| -> f64 {
        let (st, ct) = tau.sin_cos();
        let (u, w) = (r * ct, r * st);
        // cos τ − cos β = 2 sin((β + τ)/2) sin((β − τ)/2).
        let height = 2.0 * (0.5 * (beta + tau)).sin() * (0.5 * (beta - tau)).sin();
        g.s * r * height * slice(cv - w, cv + w, sqr(h) + sqr(cu + u)) * w
    };
    h * gauss_legendre(f, 0.0, beta)
}

/// `∫_{x₀}^{x₁} dx/(x² + D)²` for `x₀ ≤ x₁`, `D > 0`, as a sum of non-negative terms.
fn slice(x0: f64, x1: f64, d: f64) -> f64 {
    let sd = d.sqrt();
    let dtheta = (sd * (x1 - x0)).atan2(d + x0 * x1);
    let (r0, r1) = ((x0 * x0 + d).sqrt(), (x1 * x1 + d).sqrt());
    let rr = r0 * r1;
    // 1 + cos(θ₀ + θ₁) = (R₀R₁ + D − x₀x₁)/(R₀R₁), with R₀R₁ − x₀x₁ rationalised when
    // x₀x₁ > 0.
    let p = x0 * x1;
    let one_plus_cos = if p > 0.0 {
        (d + d * (x0 * x0 + x1 * x1 + d) / (rr + p)) / rr
    } else {
        (rr + d - p) / rr
    };
    let (sin_d, _) = dtheta.sin_cos();
    (theta_minus_sin(dtheta) + one_plus_cos * sin_d) / (2.0 * d * sd)
}

/// `θ − sin θ`, by its series below `½` (no cancellation).
fn theta_minus_sin(t: f64) -> f64 {
    if t >= 0.5 {
        return t - t.sin();
    }
    let t2 = t * t;
    let mut term = t * t2 / 6.0;
    let mut sum = term;
    for k in 2..12 {
        let k = k as f64;
        term *= -t2 / ((2.0 * k) * (2.0 * k + 1.0));
        sum += term;
    }
    sum
}

/// Nodes and weights of the 16-point Gauss–Legendre rule on `[−1, 1]`
/// ([`crate::math::legendre::legendre_nodes`]).
fn legendre_nodes() -> Vec<(f64, f64)> {
    crate::math::legendre::legendre_nodes(16)
}

/// `∫_a^b f` by adaptive 16-point Gauss–Legendre: starting from 64 equal panels, a panel
/// is accepted when the rule on its two halves agrees with the rule on the whole to
/// `10⁻¹⁵·|estimate|·width/(b − a)` or to a few ulps of the halves (rounding), else it is
/// halved (at most 2¹⁶ panels); the halves' sum is kept. The rule converges geometrically on an analytic integrand, so the
/// difference bounds the whole panel's error and the halves' is far below it.
fn gauss_legendre(f: impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    let nodes = legendre_nodes();
    let rule = |lo: f64, hi: f64| -> f64 {
        let (mid, half) = (0.5 * (lo + hi), 0.5 * (hi - lo));
        let mut sum = crate::math::NeumaierSum::new();
        for &(x, wt) in &nodes {
            sum.add(wt * f(mid + half * x));
        }
        half * sum.value()
    };
    const START: usize = 64;
    let width = b - a;
    let mut stack: Vec<(f64, f64, f64)> = (0..START)
        .map(|k| {
            let lo = a + width * (k as f64 / START as f64);
            let hi = if k + 1 == START {
                b
            } else {
                a + width * ((k + 1) as f64 / START as f64)
            };
            (lo, hi, rule(lo, hi))
        })
        .collect();
    let estimate: f64 = stack.iter().map(|p| p.2).sum::<f64>().abs();
    let mut total = crate::math::NeumaierSum::new();
    let mut panels = START;
    while let Some((lo, hi, whole)) = stack.pop() {
        let mid = 0.5 * (lo + hi);
        let (left, right) = (rule(lo, mid), rule(mid, hi));
        // The share of the goal, or a few ulps of the panel's own terms (rounding).
        let goal = (1e-15 * estimate * (hi - lo) / width).max(4e-16 * (left.abs() + right.abs()));
        if (left + right - whole).abs() <= goal || panels >= 1 << 16 || mid <= lo || mid >= hi {
            total.add(left);
            total.add(right);
        } else {
            panels += 1;
            stack.push((lo, mid, left));
            stack.push((mid, hi, right));
        }
    }
    total.value()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::case::DiskLight;
    use crate::math::{Frame, TWO_PI};
    use crate::stats::quadrature::{Tolerance, integrate_1d};

    /// The reference: `h ∫ (n·p)⁺/|p|⁴ dA` over the disk in polar coordinates about its
    /// centre (a frame of its own, `Frame::from_z(m)`), the radial integral over the part of
    /// each radius above the horizon, the angular one split where the rim meets the horizon;
    /// nested adaptive Gauss–Kronrod, `10⁻¹³` relative each. Shares no code with the forms
    /// under test.
    fn reference(c: DVec3, m: DVec3, r: f64, n: DVec3) -> f64 {
        let f = Frame::from_z(m);
        let h = -m.dot(c);
        let nc = n.dot(c);
        let tol = Tolerance {
            abs: 0.0,
            rel: 1e-13,
            max_evals: 100_000,
        };
        let radial = |psi: f64| -> f64 {
            let dir = f.x * psi.cos() + f.y * psi.sin();
            let g = n.dot(dir);
            // n·p = nc + t g ≥ 0 on [lo, hi].
            let (lo, hi) = if g > 0.0 {
                ((-nc / g).max(0.0), r)
            } else if g < 0.0 {
                (0.0, (-nc / g).min(r))
            } else if nc > 0.0 {
                (0.0, r)
            } else {
                (0.0, 0.0)
            };
            if hi <= lo {
                return 0.0;
            }
            let q = integrate_1d(
                |t| {
                    let p = c + t * dir;
                    let d2 = p.length_squared();
                    h * n.dot(p).max(0.0) * t / (d2 * d2)
                },
                lo,
                hi,
                tol,
            );
            q.value
        };
        // The rim meets the horizon where g(ψ) = −nc/r: g = s cos(ψ − ψg).
        let (gx, gy) = (n.dot(f.x), n.dot(f.y));
        let s = gx.hypot(gy);
        let psi_g = gy.atan2(gx);
        let mut cuts = vec![0.0, TWO_PI];
        let cb = -nc / (r * s);
        if cb.abs() < 1.0 {
            for k in [-1.0, 1.0] {
                let a = (psi_g + k * cb.acos()).rem_euclid(TWO_PI);
                cuts.push(a);
            }
        }
        cuts.sort_by(f64::total_cmp);
        let mut sum = 0.0;
        for w in cuts.windows(2) {
            sum += integrate_1d(radial, w[0], w[1], tol).value;
        }
        sum
    }

    fn disk(c: [f64; 3], m: [f64; 3], r: f64, n: [f64; 3]) -> (DVec3, DVec3, f64, DVec3) {
        (
            DVec3::from(c),
            DVec3::from(m).normalize(),
            r,
            DVec3::from(n).normalize(),
        )
    }

    /// Cut placements: a vertical disk (normal −x, radius 0.5, at x = 1) at several depths,
    /// tilted disks and receivers, one far to the side (the slices' `x ≫ √D`), a tiny and a
    /// huge one, and slivers just above and just below the horizon.
    fn placements() -> Vec<(DVec3, DVec3, f64, DVec3)> {
        let mut v = Vec::new();
        for z in [0.45, 0.3, 0.1, 0.01, -0.01, -0.1, -0.3, -0.45, -0.499] {
            v.push(disk([1.0, 0.0, z], [-1.0, 0.0, 0.0], 0.5, [0.0, 0.0, 1.0]));
        }
        v.push(disk(
            [0.8, 0.3, 0.1],
            [-1.0, -0.2, 0.4],
            0.6,
            [0.0, 0.0, 1.0],
        ));
        v.push(disk(
            [1.0, 0.5, 0.2],
            [-1.0, -0.3, -0.2],
            0.7,
            [0.3, -0.2, 1.0],
        ));
        v.push(disk(
            [0.5, -0.2, -0.1],
            [-0.2, 0.3, -1.0],
            1.5,
            [0.1, 0.9, 0.4],
        ));
        v.push(disk(
            [1.0, 3.0, 0.1],
            [-1.0, 0.0, 0.0],
            0.3,
            [0.0, 0.0, 1.0],
        ));
        v.push(disk(
            [1.0, 0.0, 3e-8],
            [-1.0, 0.0, 0.0],
            1e-7,
            [0.0, 0.0, 1.0],
        ));
        v.push(disk(
            [1.0, 0.2, -4e-8],
            [-1.0, 0.3, 0.5],
            1e-7,
            [0.0, 0.0, 1.0],
        ));
        v.push(disk(
            [1.0, 0.0, 0.5],
            [-1.0, 0.0, 0.1],
            1e4,
            [0.0, 0.0, 1.0],
        ));
        v.push(disk(
            [0.0, 0.0, 1.0],
            [0.1, 0.0, -1.0],
            1e3,
            [0.0, 0.0, 1.0],
        ));
        v.push(disk(
            [1.0, 0.0, -0.5 + 1e-3],
            [-1.0, 0.0, 0.0],
            0.5,
            [0.0, 0.0, 1.0],
        ));
        v.push(disk(
            [1.0, 0.0, -0.5 + 1e-6],
            [-1.0, 0.0, 0.0],
            0.5,
            [0.0, 0.0, 1.0],
        ));
        v.push(disk(
            [1.0, 0.0, 0.5 - 1e-6],
            [-1.0, 0.0, 0.0],
            0.5,
            [0.0, 0.0, 1.0],
        ));
        v
    }

    /// A placement `(c, m, r, n)`.
    type Placement = (DVec3, DVec3, f64, DVec3);

    /// The placements with their reference values, computed once for all the tests.
    fn cases() -> &'static [(Placement, f64)] {
        static CASES: std::sync::OnceLock<Vec<(Placement, f64)>> = std::sync::OnceLock::new();
        CASES.get_or_init(|| {
            placements()
                .into_iter()
                .map(|(c, m, r, n)| ((c, m, r, n), reference(c, m, r, n)))
                .collect()
        })
    }

    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    /// Every placement against the reference to `10⁻¹¹` relative.
    #[test]
    fn cut_disks_match_the_area_quadrature() {
        for &((c, m, r, n), want) in cases() {
            let got = cut_disk_irradiance(c, m, r, n);
            assert!(want > 0.0, "{c} {m} {r}: {want}");
            assert!(
                rel(got, want) < 1e-11,
                "{c} {m} {r} {n}: {got:e} vs {want:e}"
            );
            let d = DiskLight::new(c, m, r, 1.0, n).unwrap();
            assert!(d.is_clipped());
            let (dc, dm, dn) = (d.center(), d.normal(), d.receiver_normal());
            assert_eq!(d.exact_irradiance(), cut_disk_irradiance(dc, dm, r, dn));
        }
    }

    /// The slice form alone is right everywhere; the contour form alone wherever its terms
    /// do not cancel (it is what most placements use).
    #[test]
    fn each_form_alone() {
        let mut contour_used = 0;
        for &((c, m, r, n), want) in cases() {
            let slices = slice_integral(c, m, r, n);
            assert!(
                rel(slices, want) < 1e-11,
                "slices {c} {r}: {slices:e} vs {want:e}"
            );
            let t = contour_terms(c, m, r, n);
            let sum: f64 = t.iter().sum();
            let scale: f64 = t.iter().map(|x| x.abs()).sum();
            if sum.abs() * MAX_CANCELLATION >= scale {
                contour_used += 1;
                let e = -0.5 * sum;
                assert!(rel(e, want) < 1e-11, "contour {c} {r}: {e:e} vs {want:e}");
            }
        }
        assert!(contour_used >= 12, "{contour_used}");
    }

    /// Deliberately wrong contours, which the same comparison must reject: the chord left
    /// out, the chord's sign flipped, the `C sin ψ` term left out. Each is caught at every
    /// placement where the contour form is used.
    #[test]
    fn wrong_contours_are_rejected() {
        for &((c, m, r, n), want) in cases() {
            let t = contour_terms(c, m, r, n);
            let sum: f64 = t.iter().sum();
            let scale: f64 = t.iter().map(|x| x.abs()).sum();
            if sum.abs() * MAX_CANCELLATION < scale {
                continue;
            }
            let no_chord = -0.5 * (sum - t[4]);
            let flipped = -0.5 * (sum - 2.0 * t[4]);
            assert!(rel(no_chord, want) > 1e-3, "{c}: no chord {no_chord:e}");
            assert!(rel(flipped, want) > 1e-3, "{c}: flipped {flipped:e}");
            if t[3].abs() > 1e-6 * want {
                let no_sin = -0.5 * (sum - t[3]);
                assert!(rel(no_sin, want) > 1e-6, "{c}: no sin term {no_sin:e}");
            }
        }
    }

    /// A coaxial disk cut by a tilted receiver: the contour (here `K = 0`) and the slices
    /// against Howell B-13's clipped cone.
    #[test]
    fn coaxial_cut_agrees_with_b13() {
        for tilt in [1.0f64, 1.3, 1.6, 2.0] {
            let d = DiskLight::coaxial(1.0, 0.8, 1.0, tilt).unwrap();
            let want = d.exact_irradiance();
            let (c, m, n) = (d.center(), d.normal(), d.receiver_normal());
            let t = contour_terms(c, m, 0.8, n);
            let e = -0.5 * t.iter().sum::<f64>();
            assert!(rel(e, want) < 1e-12, "{tilt}: contour {e} vs {want}");
            let s = slice_integral(c, m, 0.8, n);
            assert!(rel(s, want) < 1e-12, "{tilt}: slices {s} vs {want}");
        }
    }

    /// At the transition the two formulas agree: a disk whose rim touches the horizon from
    /// above, by the cut forms and by the wholly-above light vector `n·Φ` (Howell B-14); and
    /// the value is continuous across it.
    #[test]
    fn continuous_where_the_rim_touches_the_horizon() {
        let (c, m, r, n) = disk([1.0, 0.2, 0.5], [-1.0, 0.0, 0.0], 0.5, [0.0, 0.0, 1.0]);
        let above = DiskLight::new(c, m, r, 1.0, n).unwrap();
        let b14 = n.dot(above.vector_irradiance()) / PI_L;
        let cut = cut_disk_irradiance(c, m, r, n);
        assert!(rel(cut, b14) < 1e-13, "{cut} vs {b14}");
        assert!(rel(slice_integral(c, m, r, n), b14) < 1e-12);
        for dz in [1e-6, 1e-9] {
            let hi = DiskLight::new(c + DVec3::Z * dz, m, r, 1.0, n).unwrap();
            let lo = DiskLight::new(c - DVec3::Z * dz, m, r, 1.0, n).unwrap();
            assert!(!hi.is_clipped() && lo.is_clipped());
            let (a, b) = (hi.exact_irradiance(), lo.exact_irradiance());
            assert!(rel(a, b) < 10.0 * dz, "{dz}: {a} vs {b}");
        }
        // Touching from below: nothing above the horizon.
        let below = DiskLight::new(-c, m, r, 1.0, n).unwrap();
        assert_eq!(below.exact_irradiance(), 0.0);
    }

    const PI_L: f64 = 1.0;

    /// Mirror and rotation symmetry: the value depends on the placement relative to the
    /// receiver alone. A mirror is exact in floating point; a rotation moves the inputs by
    /// about `ε|c|`, which moves the value by about that over `r` relative (the disk's
    /// placement against the horizon, in radii), so the rotated value must agree to
    /// `10⁻¹² + 50ε|c|/r`.
    #[test]
    fn symmetric_under_mirror_and_rotation() {
        let rot = glam::DQuat::from_axis_angle(DVec3::new(0.3, -0.5, 0.8).normalize(), 0.7);
        let mirror = |v: DVec3| DVec3::new(v.x, -v.y, v.z);
        for (c, m, r, n) in placements() {
            let e = cut_disk_irradiance(c, m, r, n);
            let em = cut_disk_irradiance(mirror(c), mirror(m), r, mirror(n));
            let er = cut_disk_irradiance(rot * c, (rot * m).normalize(), r, (rot * n).normalize());
            assert!(rel(em, e) < 1e-12, "mirror {c}: {em} vs {e}");
            let tol = 1e-12 + 50.0 * f64::EPSILON * c.length() / r;
            assert!(rel(er, e) < tol, "rotation {c}: {er} vs {e}");
        }
    }

    #[test]
    fn legendre_rule_is_exact_for_degree_31() {
        let nodes = legendre_nodes();
        let q: f64 = nodes
            .iter()
            .map(|&(x, w)| w * (x.powi(30) + x.powi(31)))
            .sum();
        assert!(rel(q, 2.0 / 31.0) < 1e-14, "{q}");
        let q = gauss_legendre(|x| 1.0 / (1e-8 + x * x), -1.0, 1.0);
        assert!(rel(q, 2e4 * 1e4f64.atan()) < 1e-13, "{q}");
        assert!(rel(theta_minus_sin(0.3), 0.3 - 0.3f64.sin()) < 1e-14);
    }
}
