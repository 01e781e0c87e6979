//! Multiple importance sampling of two techniques (Veach 1997, ch. 9): multi-sample with the
//! balance or power heuristic, and one-sample with the balance heuristic.

use super::rare_branch::{BranchBound, Coupling};
use super::technique::{DirSample, Technique};
use super::{Estimator, Tally, ratio};
use crate::case::LightCase;
use crate::stats::moments::Moments;
use glam::DVec2;

/// A MIS weighting heuristic.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Heuristic {
    /// `w_s = p_s/(p_s + p_o)` (Veach 1997, §9.2.2).
    Balance,
    /// `w_s = p_s²/(p_s² + p_o²)`, the power heuristic with `β = 2` (Veach 1997, §9.2.4).
    Power,
}

impl Heuristic {
    /// The weight of a sample drawn with density `p_self` against the other technique's
    /// `p_other` at the same point, in a form that neither overflows nor divides `0/0`.
    ///
    /// A select, not a branch (the ratio is formed always), so loops over it vectorise.
    #[inline(always)]
    pub fn weight(self, p_self: f64, p_other: f64) -> f64 {
        let r = p_other / p_self;
        let w = match self {
            Heuristic::Balance => 1.0 / (1.0 + r),
            Heuristic::Power => 1.0 / (1.0 + r * r),
        };
        if p_self <= 0.0 { 0.0 } else { w }
    }

    /// An upper bound on the weighted term `w_s·f/p_s` of a sample drawn by technique `s`,
    /// from `f ≤ f_max` and the density bounds `p_s ∈ [lo_s, hi_s]`, `p_o ≥ lo_o`
    /// ([`Technique::pdf_bounds`]); `None` when it is unbounded.
    ///
    /// # Formula
    ///
    /// Balance: `w_s f/p_s = f/(p_s + p_o) ≤ f_max/(lo_s + lo_o)`. Power (β = 2):
    /// `w_s f/p_s = f·p_s/(p_s² + p_o²) ≤ f_max·g(p_s)` with `g(x) = x/(x² + lo_o²)`, which
    /// rises on `[0, lo_o]` and falls after, so its largest value on `[lo_s, hi_s]` is at
    /// `x = clamp(lo_o, lo_s, hi_s)`; for `lo_o = 0`, `g(x) = 1/x ≤ 1/lo_s` (Veach 1997,
    /// §9.2.2 and §9.2.4 for the weights).
    pub fn term_bound(self, f_max: f64, own: [f64; 2], other: [f64; 2]) -> Option<f64> {
        let ([lo_s, hi_s], lo_o) = (own, other[0]);
        let g = match self {
            Heuristic::Balance => 1.0 / (lo_s + lo_o),
            Heuristic::Power if lo_o > 0.0 => {
                let x = lo_o.clamp(lo_s, hi_s.max(lo_s));
                x / (x * x + lo_o * lo_o)
            }
            Heuristic::Power => 1.0 / lo_s,
        };
        let m = f_max * g;
        (m.is_finite() && m >= 0.0).then_some(m)
    }
}

/// The weighted term `w(p, p_other)·f/p` of a MIS branch's draw `s` whose density under the
/// other technique is `p_other`, `0` where the draw carries nothing (`f = 0`; then `p_other`
/// may be anything, it is not used). A select, not a branch.
#[inline(always)]
pub(crate) fn mis_term(h: Heuristic, s: DirSample, p_other: f64) -> f64 {
    let y = ratio(s.value, s.pdf) * h.weight(s.pdf, p_other);
    if s.value == 0.0 { 0.0 } else { y }
}

/// `ya[i] += yb[i]` (the two branches' terms into `Y`), and how many terms of each branch are
/// non-zero: one pass, vectorised where it is inlined into a vector copy.
#[inline(always)]
fn sum_terms(ya: &mut [f64], yb: &[f64]) -> [u64; 2] {
    let mut hits = [0; 2];
    for (a, &b) in ya.iter_mut().zip(yb) {
        hits[0] += u64::from(*a != 0.0);
        hits[1] += u64::from(b != 0.0);
        *a += b;
    }
    hits
}

/// `min(1, p_max·Ω)`: the probability that draws of density at most `p_max` land in a set
/// of solid angle `Ω`; `1` when either is unbounded.
fn hit_probability(p_max: f64, omega: f64) -> f64 {
    let p = p_max * omega;
    if p.is_finite() && p >= 0.0 {
        p.min(1.0)
    } else {
        1.0
    }
}

/// Multi-sample MIS: one sample of each technique per sample,
/// `Y = w_a(x_a) f(x_a)/p_a(x_a) + w_b(x_b) f(x_b)/p_b(x_b)`.
///
/// # Density
///
/// Solid angle for both techniques. Unbiased when `w_a + w_b = 1` wherever `f ≠ 0` and each
/// `w_t > 0` only where `p_t > 0` (Veach 1997, Theorem 9.1).
///
/// # Mapping
///
/// `u[0], u[1]` drive technique `a`, `u[2], u[3]` technique `b`.
///
/// # Example
///
/// ```
/// use mclab::case::{DiskLight, LightCase};
/// use mclab::estimator::{Estimator, mis::{Heuristic, MultiSample}, technique::Technique};
/// let disk = DiskLight::coaxial(2.0, 1.0, 1.0, 0.0).unwrap();
/// let a = Technique::cosine_hemisphere(disk.receiver_normal());
/// let b = Technique::disk_area(&disk).unwrap();
/// let est = MultiSample::new(disk, a, b, Heuristic::Balance);
/// assert_eq!(est.dims(), 4);
/// assert!(est.eval(&[0.0, 0.0, 0.0, 0.0]).is_finite());
/// ```
///
/// E. Veach 1997, *Robust Monte Carlo Methods for Light Transport Simulation*, PhD thesis,
/// Stanford University, ch. 9.
#[derive(Debug, Clone)]
pub struct MultiSample<C> {
    /// The case.
    pub light: C,
    /// The first technique (cosine-hemisphere in the catalog).
    pub a: Technique,
    /// The second technique (light sampling in the catalog).
    pub b: Technique,
    /// The weighting heuristic.
    pub heuristic: Heuristic,
}

impl<C> MultiSample<C> {
    /// The estimator of `light` by `a` and `b` weighted by `heuristic`.
    pub fn new(light: C, a: Technique, b: Technique, heuristic: Heuristic) -> Self {
        MultiSample {
            light,
            a,
            b,
            heuristic,
        }
    }
}

impl<C: LightCase + Send + Sync> Estimator for MultiSample<C> {
    fn dims(&self) -> usize {
        4
    }

    fn branches(&self) -> &'static [&'static str] {
        &["first technique (cosine)", "second technique (light)"]
    }

    #[inline]
    fn eval(&self, u: &[f64]) -> f64 {
        self.eval_counting(u, &mut [0; 2])
    }

    #[inline]
    fn eval_counting(&self, u: &[f64], hits: &mut [u64; 2]) -> f64 {
        let sa = self.a.sample(&self.light, DVec2::new(u[0], u[1]));
        let ya = if sa.value == 0.0 {
            0.0
        } else {
            mis_term(self.heuristic, sa, self.b.pdf(&self.light, sa.wi))
        };
        let sb = self.b.sample(&self.light, DVec2::new(u[2], u[3]));
        let yb = if sb.value == 0.0 {
            0.0
        } else {
            mis_term(self.heuristic, sb, self.a.pdf(&self.light, sb.wi))
        };
        hits[0] += u64::from(ya != 0.0);
        hits[1] += u64::from(yb != 0.0);
        ya + yb
    }

    /// As the default, with both branches' terms of the batch from one loop each
    /// ([`super::kernel`], vectorised) where the techniques have kernels: `Y = y_a + y_b`
    /// and the hit counts summed from the two arrays, the same bits and counts as
    /// [`Estimator::eval_counting`] point by point.
    fn accumulate(&self, points: &[f64], t: &mut Tally) {
        thread_local! {
            /// The batch's two branch terms, kept per thread between batches.
            static TERMS: std::cell::RefCell<(Vec<f64>, Vec<f64>)> =
                const { std::cell::RefCell::new((Vec::new(), Vec::new())) };
        }
        TERMS.with_borrow_mut(|(ya, yb)| {
            let n = points.len() / 4;
            ya.resize(n, 0.0);
            yb.resize(n, 0.0);
            let h = self.heuristic;
            let batched = super::kernel::mis_batch(
                crate::math::simd::Width::widest(),
                (&self.a, &self.b),
                &self.light,
                #[inline(always)]
                move |s, p| mis_term(h, s, p),
                points,
                (ya, yb),
            );
            if !batched {
                let mut hits = [0; 2];
                for (y, u) in ya.iter_mut().zip(points.chunks_exact(4)) {
                    *y = self.eval_counting(u, &mut hits);
                }
                t.branch_hits[0] += hits[0];
                t.branch_hits[1] += hits[1];
                t.moments.merge(&Moments::from_batch(ya));
                return;
            }
            let hits = crate::math::simd::widest(
                #[inline(always)]
                || sum_terms(ya, yb),
            );
            t.branch_hits[0] += hits[0];
            t.branch_hits[1] += hits[1];
            t.moments.merge(&Moments::from_batch(ya));
        });
    }

    /// Each branch's term `w_t f/p_t` is at most [`Heuristic::term_bound`] with
    /// `f ≤ L` (the integrand `L·max(0, n·ω)`) and the techniques' density bounds, and is
    /// non-zero with probability at most `sup p_t·Ω` (`Ω` the light's solid angle); the two
    /// terms come from separate uniform numbers, so they are independent.
    fn branch_bounds(&self) -> [Option<BranchBound>; 2] {
        let l = self.light.radiance_value();
        let omega = self.light.solid_angle();
        let (pa, pb) = (
            self.a.pdf_bounds(&self.light),
            self.b.pdf_bounds(&self.light),
        );
        [(pa, pb), (pb, pa)].map(|(own, other)| {
            self.heuristic
                .term_bound(l, own, other)
                .map(|max_term| BranchBound {
                    max_term,
                    hit_probability: hit_probability(own[1], omega),
                    coupling: Coupling::Independent,
                })
        })
    }
}

/// One-sample MIS with the balance heuristic: pick technique `a` or `b` with probability ½,
/// draw `x` from it, `Y = f(x)/(½ p_a(x) + ½ p_b(x))` (Veach 1997, §9.2.4).
///
/// # Density
///
/// The mixture `½ p_a + ½ p_b`, solid angle.
///
/// # Mapping
///
/// `u[0] < ½` picks `a`, otherwise `b`; `u[1], u[2]` drive the chosen technique.
///
/// # Example
///
/// ```
/// use mclab::case::{SphereLight, LightCase};
/// use mclab::estimator::{Estimator, mis::OneSample, technique::Technique};
/// use glam::DVec3;
/// let s = SphereLight::new(DVec3::new(0.0, 0.0, 3.0), 1.0, 1.0, DVec3::Z).unwrap();
/// let a = Technique::cosine_hemisphere(DVec3::Z);
/// let b = Technique::sphere_cone(&s).unwrap();
/// let est = OneSample::new(s, a, b);
/// assert_eq!(est.dims(), 3);
/// assert!(est.eval(&[0.7, 0.1, 0.2]) > 0.0);
/// ```
#[derive(Debug, Clone)]
pub struct OneSample<C> {
    /// The case.
    pub light: C,
    /// Technique chosen when `u[0] < ½`.
    pub a: Technique,
    /// Technique chosen otherwise.
    pub b: Technique,
}

impl<C> OneSample<C> {
    /// The one-sample estimator of `light` by `a` and `b`.
    pub fn new(light: C, a: Technique, b: Technique) -> Self {
        OneSample { light, a, b }
    }
}

impl<C: LightCase + Send + Sync> Estimator for OneSample<C> {
    fn dims(&self) -> usize {
        3
    }

    fn branches(&self) -> &'static [&'static str] {
        &["first technique (cosine)", "second technique (light)"]
    }

    #[inline]
    fn eval(&self, u: &[f64]) -> f64 {
        self.eval_counting(u, &mut [0; 2])
    }

    #[inline]
    fn eval_counting(&self, u: &[f64], hits: &mut [u64; 2]) -> f64 {
        let v = DVec2::new(u[1], u[2]);
        let branch = usize::from(u[0] >= 0.5);
        let (s, other) = if u[0] < 0.5 {
            let s = self.a.sample(&self.light, v);
            (
                s,
                if s.value == 0.0 {
                    0.0
                } else {
                    self.b.pdf(&self.light, s.wi)
                },
            )
        } else {
            let s = self.b.sample(&self.light, v);
            (
                s,
                if s.value == 0.0 {
                    0.0
                } else {
                    self.a.pdf(&self.light, s.wi)
                },
            )
        };
        if s.pdf <= 0.0 {
            return 0.0;
        }
        let y = ratio(s.value, 0.5 * (s.pdf + other));
        hits[branch] += u64::from(y != 0.0);
        y
    }

    /// As the default, with the batch's values from one loop ([`super::kernel`],
    /// vectorised: both techniques' draws formed, the one `u₀` picks kept) where the
    /// techniques have kernels, else point by point; the hits are counted from the values
    /// and `u₀`. The same bits and counts as [`Estimator::eval_counting`] point by point.
    fn accumulate(&self, points: &[f64], t: &mut Tally) {
        thread_local! {
            /// The batch's values, kept per thread between batches.
            static YS: std::cell::RefCell<Vec<f64>> = const { std::cell::RefCell::new(Vec::new()) };
        }
        YS.with_borrow_mut(|ys| {
            ys.resize(points.len() / 3, 0.0);
            let batched = super::kernel::one_sample_batch(
                crate::math::simd::Width::widest(),
                (&self.a, &self.b),
                &self.light,
                points,
                ys,
            );
            if batched {
                for (&y, u) in ys.iter().zip(points.chunks_exact(3)) {
                    t.branch_hits[usize::from(u[0] >= 0.5)] += u64::from(y != 0.0);
                }
            } else {
                for (y, u) in ys.iter_mut().zip(points.chunks_exact(3)) {
                    *y = self.eval_counting(u, &mut t.branch_hits);
                }
            }
            t.moments.merge(&Moments::from_batch(ys));
        });
    }

    /// Either branch's value is `f/(½p_a + ½p_b) ≤ 2L/(lo_a + lo_b)` (`f ≤ L`, the
    /// techniques' density bounds), non-zero with probability at most `½ sup p_t·Ω`; only one
    /// branch is drawn per sample, so the terms are exclusive.
    fn branch_bounds(&self) -> [Option<BranchBound>; 2] {
        let l = self.light.radiance_value();
        let (pa, pb) = (
            self.a.pdf_bounds(&self.light),
            self.b.pdf_bounds(&self.light),
        );
        let m = 2.0 * l / (pa[0] + pb[0]);
        let omega = self.light.solid_angle();
        [pa, pb].map(|own| {
            (m.is_finite() && m >= 0.0).then_some(BranchBound {
                max_term: m,
                hit_probability: hit_probability(0.5 * own[1], omega),
                coupling: Coupling::Exclusive,
            })
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::estimator::kernel::tests::{disks, large_polygons, point_sets, polygons, spheres};
    use crate::estimator::kernel::{mis_batch, one_sample_batch};
    use crate::math::simd::Width;

    /// Points whose `y_a + y_b` or branch hits differ from `eval_counting` at `width`.
    fn mis_mismatches<C: LightCase + Send + Sync + Clone>(
        w: Width,
        e: &MultiSample<C>,
        pts: &[f64],
    ) -> usize {
        let n = pts.len() / 4;
        let (mut ya, mut yb) = (vec![0.0; n], vec![0.0; n]);
        let (ya, yb): (&mut [f64], &mut [f64]) = (&mut ya, &mut yb);
        assert!(mis_batch(
            w,
            (&e.a, &e.b),
            &e.light,
            move |s, p| mis_term(e.heuristic, s, p),
            pts,
            (ya, yb)
        ));
        (0..n)
            .filter(|&i| {
                let mut hits = [0; 2];
                let y = e.eval_counting(&pts[4 * i..4 * i + 4], &mut hits);
                let got = [u64::from(ya[i] != 0.0), u64::from(yb[i] != 0.0)];
                (ya[i] + yb[i]).to_bits() != y.to_bits() || got != hits
            })
            .count()
    }

    /// Both MIS branches' kernels give `eval_counting`'s value and hits at every point, for
    /// both heuristics, on every width and point set (disks, spheres, and the polygons of
    /// `kernel::tests::polygons` with area and solid-angle sampling); a MIS run with the other heuristic is
    /// caught at these 4096 points.
    #[test]
    fn mis_kernels_are_the_scalar_bits() {
        let sets = point_sets(4);
        for w in Width::ALL.into_iter().filter(|w| w.available()) {
            for (p, pts) in &sets {
                for h in [Heuristic::Balance, Heuristic::Power] {
                    for d in disks() {
                        let n = d.receiver_normal();
                        for a in [
                            Technique::cosine_hemisphere(n),
                            Technique::uniform_hemisphere(n),
                        ] {
                            let e = MultiSample::new(
                                d.clone(),
                                a,
                                Technique::disk_area(&d).unwrap(),
                                h,
                            );
                            assert_eq!(mis_mismatches(w, &e, pts), 0, "{w:?} {p:?} {h:?}");
                        }
                    }
                    for s in spheres() {
                        let n = s.receiver_normal();
                        for b in [
                            Technique::sphere_area(&s).unwrap(),
                            Technique::sphere_cone(&s).unwrap(),
                        ] {
                            let e =
                                MultiSample::new(s.clone(), Technique::cosine_hemisphere(n), b, h);
                            assert_eq!(mis_mismatches(w, &e, pts), 0, "{w:?} {p:?} {h:?}");
                        }
                    }
                    for poly in polygons().into_iter().chain(large_polygons()) {
                        let n = poly.receiver_normal();
                        for b in polygon_techniques(&poly) {
                            let a = Technique::cosine_hemisphere(n);
                            let e = MultiSample::new(poly.clone(), a, b, h);
                            assert_eq!(mis_mismatches(w, &e, pts), 0, "{w:?} {p:?} {h:?} {poly:?}");
                        }
                    }
                }
                // Mutant: the batch computed with the power heuristic, checked against balance.
                let d = &disks()[0];
                let a = Technique::cosine_hemisphere(d.receiver_normal());
                let b = Technique::disk_area(d).unwrap();
                let n = pts.len() / 4;
                let (mut ya, mut yb) = (vec![0.0; n], vec![0.0; n]);
                let power = MultiSample::new(d.clone(), a.clone(), b.clone(), Heuristic::Power);
                mis_batch(
                    w,
                    (&power.a, &power.b),
                    d,
                    move |s, p| mis_term(Heuristic::Power, s, p),
                    pts,
                    (&mut ya, &mut yb),
                );
                let balance = MultiSample::new(d.clone(), a, b, Heuristic::Balance);
                let off = (0..n)
                    .filter(|&i| {
                        (ya[i] + yb[i]).to_bits() != balance.eval(&pts[4 * i..4 * i + 4]).to_bits()
                    })
                    .count();
                assert!(off > 1000, "{w:?} {p:?} other heuristic: {off}");
            }
        }
    }

    /// The light techniques of a polygon: area sampling, and solid-angle sampling where the
    /// polygon's plane misses the origin.
    fn polygon_techniques(poly: &crate::case::PolygonLight) -> Vec<Technique> {
        let mut ts = vec![Technique::polygon_area(poly).unwrap()];
        ts.extend(Technique::polygon_solid_angle(poly).ok());
        ts
    }

    /// The polygons whose ray test a planted fault changes: the catalog's square (spherical
    /// rectangle), the heptagon (spherical triangles), the 9-gon and the 10-vertex star
    /// (spherical triangles, walking their edges).
    fn fault_polygons() -> Vec<crate::case::PolygonLight> {
        let (small, large) = (polygons(), large_polygons());
        vec![
            small[0].clone(),
            small[2].clone(),
            large[0].clone(),
            large[2].clone(),
        ]
    }

    /// The polygon's case kernel with an off-by-one count: the padded kernel of one vertex
    /// fewer for at most `KERNEL_MAX_VERTICES` vertices, the walk that drops the last edge
    /// for more.
    fn fewer(poly: &crate::case::PolygonLight) -> crate::case::Kernel<'_> {
        let k = poly.vertices().len() - 1;
        match poly.kernel() {
            Some(crate::case::Kernel::Polygon(_)) => {
                crate::case::Kernel::Polygon(poly.kernel_of_vertices(k))
            }
            _ => crate::case::Kernel::Edges(poly.edges_walking(k)),
        }
    }

    /// Both MIS kernels on [`fault_polygons`] give `eval_counting`'s bits with the
    /// polygon's ray test of its kernel in the second technique's density; the same
    /// comparison rejects the kernel with an off-by-one count ([`fewer`]) at these 4113
    /// points.
    #[test]
    fn polygon_mis_rejects_a_vertex_fewer() {
        let sets = point_sets(4);
        for w in Width::ALL.into_iter().filter(|w| w.available()) {
            for (p, pts) in &sets {
                for (i, poly) in fault_polygons().iter().enumerate() {
                    let e = MultiSample::new(
                        poly.clone(),
                        Technique::cosine_hemisphere(poly.receiver_normal()),
                        Technique::polygon_solid_angle(poly).unwrap(),
                        Heuristic::Balance,
                    );
                    assert_eq!(mis_mismatches(w, &e, pts), 0, "{w:?} {p:?} {i}");
                    let n = pts.len() / 4;
                    let (mut ya, mut yb) = (vec![0.0; n], vec![0.0; n]);
                    let term = move |s, p| mis_term(Heuristic::Balance, s, p);
                    assert!(crate::estimator::kernel::tests::polygon_mis_with(
                        w,
                        (&e.a, &e.b),
                        poly,
                        fewer(poly),
                        term,
                        pts,
                        (&mut ya, &mut yb),
                    ));
                    let off = (0..n)
                        .filter(|&j| {
                            (ya[j] + yb[j]).to_bits() != e.eval(&pts[4 * j..4 * j + 4]).to_bits()
                        })
                        .count();
                    assert!(off > 10, "{w:?} {p:?} {i} one vertex fewer: {off}");
                }
            }
        }
    }

    /// One-sample MIS on [`fault_polygons`] with their solid-angle and area techniques: the
    /// loop walks the polygon's own edges (the padded kernel's first `count`, or the large
    /// polygon's all), and the kernel with an off-by-one count ([`fewer`]) in its place is
    /// rejected by the comparison with `eval` at these 4105 points.
    #[test]
    fn polygon_one_sample_rejects_a_vertex_fewer() {
        let sets = point_sets(3);
        for w in Width::ALL.into_iter().filter(|w| w.available()) {
            for (p, pts) in &sets {
                for (i, poly) in fault_polygons().iter().enumerate() {
                    for b in polygon_techniques(poly) {
                        let e = OneSample::new(
                            poly.clone(),
                            Technique::cosine_hemisphere(poly.receiver_normal()),
                            b,
                        );
                        assert_eq!(one_sample_mismatches(w, &e, &e, pts), 0, "{w:?} {p:?} {i}");
                        let mut ys = vec![0.0; pts.len() / 3];
                        assert!(crate::estimator::kernel::tests::polygon_one_sample_with(
                            w,
                            (&e.a, &e.b),
                            poly,
                            fewer(poly),
                            pts,
                            &mut ys,
                        ));
                        let off = ys
                            .iter()
                            .zip(pts.chunks_exact(3))
                            .filter(|(y, u)| y.to_bits() != e.eval(u).to_bits())
                            .count();
                        assert!(
                            off > 10,
                            "{w:?} {p:?} {i} {:?} one vertex fewer: {off}",
                            e.b
                        );
                    }
                }
            }
        }
    }

    /// Values of one-sample MIS `e`'s batch at `width`, and the points where they or their
    /// branch hits differ from `reference`'s `eval_counting` (`e` itself, or a correct
    /// estimator beside a planted fault).
    fn one_sample_mismatches<C: LightCase + Send + Sync + Clone>(
        w: Width,
        e: &OneSample<C>,
        reference: &OneSample<C>,
        pts: &[f64],
    ) -> usize {
        let mut ys = vec![0.0; pts.len() / 3];
        assert!(one_sample_batch(w, (&e.a, &e.b), &e.light, pts, &mut ys));
        ys.iter()
            .zip(pts.chunks_exact(3))
            .filter(|(y, u)| {
                let mut hits = [0; 2];
                let want = reference.eval_counting(u, &mut hits);
                let mut got = [0; 2];
                got[usize::from(u[0] >= 0.5)] += u64::from(**y != 0.0);
                y.to_bits() != want.to_bits() || got != hits
            })
            .count()
    }

    /// The one-sample kernels give `eval_counting`'s value and hits at every point, on every
    /// width and point set (disks with their area, spheres with area and cone, the polygons
    /// of `kernel::tests::polygons` with area and solid-angle sampling). Planted
    /// faults the same comparison rejects at these 4096 points: uniform-hemisphere sampling
    /// run where cosine is asked, and the light technique's radiance one ulp high.
    #[test]
    fn one_sample_kernels_are_the_scalar_bits() {
        let sets = point_sets(3);
        for w in Width::ALL.into_iter().filter(|w| w.available()) {
            for (p, pts) in &sets {
                for d in disks() {
                    let n = d.receiver_normal();
                    let e = OneSample::new(
                        d.clone(),
                        Technique::cosine_hemisphere(n),
                        Technique::disk_area(&d).unwrap(),
                    );
                    assert_eq!(one_sample_mismatches(w, &e, &e, pts), 0, "{w:?} {p:?}");
                    let swapped =
                        OneSample::new(d.clone(), Technique::uniform_hemisphere(n), e.b.clone());
                    let off = one_sample_mismatches(w, &swapped, &e, pts);
                    assert!(off > 1000, "{w:?} {p:?} swapped technique: {off}");
                    let Technique::Area { surface, radiance } = e.b.clone() else {
                        unreachable!()
                    };
                    let ulp = OneSample::new(
                        d.clone(),
                        e.a.clone(),
                        Technique::Area {
                            surface,
                            radiance: f64::from_bits(radiance.to_bits() + 1),
                        },
                    );
                    let off = one_sample_mismatches(w, &ulp, &e, pts);
                    assert!(off > 100, "{w:?} {p:?} one ulp of radiance: {off}");
                }
                for s in spheres() {
                    let n = s.receiver_normal();
                    for b in [
                        Technique::sphere_area(&s).unwrap(),
                        Technique::sphere_cone(&s).unwrap(),
                    ] {
                        let e = OneSample::new(s.clone(), Technique::cosine_hemisphere(n), b);
                        assert_eq!(one_sample_mismatches(w, &e, &e, pts), 0, "{w:?} {p:?}");
                    }
                }
                for poly in polygons().into_iter().chain(large_polygons()) {
                    let n = poly.receiver_normal();
                    for b in polygon_techniques(&poly) {
                        let e = OneSample::new(poly.clone(), Technique::cosine_hemisphere(n), b);
                        assert_eq!(one_sample_mismatches(w, &e, &e, pts), 0, "{w:?} {p:?}");
                    }
                }
            }
        }
    }
}
