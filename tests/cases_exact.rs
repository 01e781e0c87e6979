//! Exact values of the analytic cases against independent closed forms (Howell's catalogue
//! formulas as printed, evaluated where they are accurate), against a double-double
//! evaluation of the printed forms where they cancel, and against a deterministic adaptive
//! quadrature of each case's own integrand `radiance(ω)·max(0, n·ω)` in the light's local
//! coordinates.

use glam::DVec3;
use mclab::case::{CosinePower, DiskLight, LightCase, Line1D, PolygonLight, Sky, SphereLight};
use mclab::math::{Frame, PI, TWO_PI};

/// Relative tolerance for exact values (the task's standard).
const EXACT: f64 = 1e-11;

fn rel(a: f64, b: f64) -> f64 {
    if a == b {
        0.0
    } else {
        (a - b).abs() / b.abs().max(a.abs())
    }
}

fn assert_rel(got: f64, want: f64, tol: f64, what: &str) {
    assert!(got.is_finite(), "{what}: not finite: {got}");
    assert!(
        rel(got, want) <= tol,
        "{what}: got {got:e}, want {want:e}, rel {:e} > {tol:e}",
        rel(got, want)
    );
}

// ---------------------------------------------------------------------------------------
// Adaptive Gauss–Kronrod (7, 15) quadrature, nested for two dimensions.

const XGK: [f64; 8] = [
    0.991_455_371_120_812_6,
    0.949_107_912_342_758_5,
    0.864_864_423_359_769_1,
    0.741_531_185_599_394_4,
    0.586_087_235_467_691_1,
    0.405_845_151_377_397_2,
    0.207_784_955_007_898_5,
    0.0,
];
const WGK: [f64; 8] = [
    0.022_935_322_010_529_22,
    0.063_092_092_629_978_55,
    0.104_790_010_322_250_2,
    0.140_653_259_715_525_9,
    0.169_004_726_639_267_9,
    0.190_350_578_064_785_4,
    0.204_432_940_075_298_9,
    0.209_482_141_084_727_8,
];
const WG: [f64; 4] = [
    0.129_484_966_168_869_7,
    0.279_705_391_489_276_7,
    0.381_830_050_505_118_9,
    0.417_959_183_673_469_4,
];

fn gk15(f: &mut dyn FnMut(f64) -> f64, a: f64, b: f64) -> (f64, f64) {
    let c = 0.5 * (a + b);
    let h = 0.5 * (b - a);
    let fc = f(c);
    let mut k = WGK[7] * fc;
    let mut g = WG[3] * fc;
    for i in 0..7 {
        let x = h * XGK[i];
        let s = f(c - x) + f(c + x);
        k += WGK[i] * s;
        if i % 2 == 1 {
            g += WG[i / 2] * s;
        }
    }
    (k * h, ((k - g) * h).abs())
}

/// `∫ₐᵇ f` to absolute tolerance `tol` (bisection on the Kronrod–Gauss difference).
fn integrate(f: &mut dyn FnMut(f64) -> f64, a: f64, b: f64, tol: f64) -> f64 {
    fn rec(f: &mut dyn FnMut(f64) -> f64, a: f64, b: f64, tol: f64, depth: u32) -> f64 {
        let (k, err) = gk15(f, a, b);
        // Stop at the tolerance, or at rounding level of the piece (which no bisection improves).
        if err <= tol || err <= 1e-15 * k.abs() || depth == 0 {
            return k;
        }
        let m = 0.5 * (a + b);
        rec(f, a, m, tol * 0.5, depth - 1) + rec(f, m, b, tol * 0.5, depth - 1)
    }
    rec(f, a, b, tol, 24)
}

/// `∫ₐᵇ f` split at the `breaks` inside `(a, b)` (where `f` has kinks).
fn integrate_pieces(
    f: &mut dyn FnMut(f64) -> f64,
    a: f64,
    b: f64,
    breaks: &[f64],
    tol: f64,
) -> f64 {
    let mut pts: Vec<f64> = breaks
        .iter()
        .copied()
        .filter(|x| *x > a && *x < b)
        .collect();
    pts.push(a);
    pts.push(b);
    pts.sort_by(f64::total_cmp);
    let k = (pts.len() - 1) as f64;
    pts.windows(2)
        .map(|w| integrate(f, w[0], w[1], tol / k))
        .sum()
}

/// `∫ₐᵇ ∫_c^d f(x, y) dy dx` to absolute tolerance about `tol`; `outer_breaks` are kinks in
/// `x`, `inner_breaks(x)` the kinks in `y` at that `x`.
fn integrate_2d(
    f: &dyn Fn(f64, f64) -> f64,
    (a, b): (f64, f64),
    (c, d): (f64, f64),
    outer_breaks: &[f64],
    inner_breaks: &dyn Fn(f64) -> Vec<f64>,
    tol: f64,
) -> f64 {
    let inner_tol = tol / (4.0 * (b - a));
    integrate_pieces(
        &mut |x| integrate_pieces(&mut |y| f(x, y), c, d, &inner_breaks(x), inner_tol),
        a,
        b,
        outer_breaks,
        tol,
    )
}

fn no_breaks(_: f64) -> Vec<f64> {
    Vec::new()
}

/// Kinks of `max(0, A + ρ B cos(φ − φ₀))` over `φ ∈ [0, 2π]` (and its shifts by `2π`).
fn cosine_kinks(a: f64, rho_b: f64, phi0: f64) -> Vec<f64> {
    if rho_b <= a.abs() {
        return Vec::new();
    }
    let beta = (-a / rho_b).acos();
    let mut out = Vec::new();
    for base in [phi0 - beta, phi0 + beta] {
        for k in -2..=2 {
            out.push(base + k as f64 * TWO_PI);
        }
    }
    out
}

/// `E` of a disk case by quadrature over the disk in its plane's polar coordinates about the
/// centre (`dω = h ρ dρ dφ / |p|³`), split where the receiver's horizon crosses.
fn disk_quadrature(case: &DiskLight, tol: f64) -> f64 {
    let frame = Frame::from_z(case.normal());
    let c = case.center();
    let n = case.receiver_normal();
    let h = case.normal().dot(c).abs();
    let (nc, ne, nf) = (n.dot(c), n.dot(frame.x), n.dot(frame.y));
    let bb = ne.hypot(nf);
    let phi0 = nf.atan2(ne);
    let f = |rho: f64, phi: f64| {
        let (s, co) = phi.sin_cos();
        let p = c + rho * (co * frame.x + s * frame.y);
        let d = p.length();
        case.integrand(p / d) * h * rho / (d * d * d)
    };
    let outer = if bb > 0.0 {
        vec![nc.abs() / bb]
    } else {
        vec![]
    };
    let inner = |rho: f64| cosine_kinks(nc, rho * bb, phi0);
    integrate_2d(&f, (0.0, case.radius()), (0.0, TWO_PI), &outer, &inner, tol)
}

/// `E` of a sphere case by quadrature over its cone in coordinates about the centre, split
/// where the receiver's horizon crosses.
fn sphere_quadrature(case: &SphereLight, tol: f64) -> f64 {
    let w = case.center().normalize();
    let frame = Frame::from_z(w);
    let n = frame.to_local(case.receiver_normal());
    let alpha = (case.radius() / case.center().length()).asin();
    let theta_c = n.z.clamp(-1.0, 1.0).acos();
    let phi0 = n.y.atan2(n.x);
    let f = |psi: f64, phi: f64| {
        let (sp, cp) = phi.sin_cos();
        let (s, c) = psi.sin_cos();
        let wi = frame.from_local(DVec3::new(s * cp, s * sp, c));
        case.integrand(wi) * s
    };
    let outer = [PI / 2.0 - theta_c, theta_c - PI / 2.0];
    let inner = |psi: f64| cosine_kinks(psi.cos() * n.z, psi.sin() * n.x.hypot(n.y), phi0);
    integrate_2d(&f, (0.0, alpha), (0.0, TWO_PI), &outer, &inner, tol)
}

/// `E` of a convex polygon by quadrature over its fan triangles (Duffy coordinates
/// `p = a + s(b − a) + st(c − b)`), split where the receiver's horizon crosses.
fn polygon_quadrature(case: &PolygonLight, tol: f64) -> f64 {
    let v = case.vertices();
    let m = case.normal();
    let n = case.receiver_normal();
    let mut total = 0.0;
    for i in 1..v.len() - 1 {
        let (a, b, c) = (v[0], v[i], v[i + 1]);
        let jac = (b - a).cross(c - b).length();
        let f = |s: f64, t: f64| {
            let p = a + s * (b - a) + s * t * (c - b);
            let d = p.length();
            case.integrand(p / d) * m.dot(p).abs() / (d * d * d) * s * jac
        };
        let (na, nba, ncb, nca) = (n.dot(a), n.dot(b - a), n.dot(c - b), n.dot(c - a));
        let outer = [-na / nba, -na / nca];
        let inner = |s: f64| vec![-(na + s * nba) / (s * ncb)];
        total += integrate_2d(
            &f,
            (0.0, 1.0),
            (0.0, 1.0),
            &outer,
            &inner,
            tol / v.len() as f64,
        );
    }
    total
}

// ---------------------------------------------------------------------------------------
// Double-double arithmetic for references of formulas that cancel in f64.

#[derive(Clone, Copy, Debug)]
struct Dd(f64, f64);

fn two_sum(a: f64, b: f64) -> Dd {
    let s = a + b;
    let bb = s - a;
    Dd(s, (a - (s - bb)) + (b - bb))
}

impl Dd {
    fn from(x: f64) -> Dd {
        Dd(x, 0.0)
    }
    fn add(self, o: Dd) -> Dd {
        let s = two_sum(self.0, o.0);
        let t = two_sum(self.1, o.1);
        let s = two_sum(s.0, s.1 + t.0);
        two_sum(s.0, s.1 + t.1)
    }
    fn neg(self) -> Dd {
        Dd(-self.0, -self.1)
    }
    fn sub(self, o: Dd) -> Dd {
        self.add(o.neg())
    }
    fn mul(self, o: Dd) -> Dd {
        let p = self.0 * o.0;
        let e = self.0.mul_add(o.0, -p);
        two_sum(p, e + self.0 * o.1 + self.1 * o.0)
    }
    fn div(self, o: Dd) -> Dd {
        let q1 = self.0 / o.0;
        let r = self.sub(o.mul(Dd::from(q1)));
        let q2 = r.0 / o.0;
        let r = r.sub(o.mul(Dd::from(q2)));
        let q3 = r.0 / o.0;
        two_sum(q1, q2).add(Dd::from(q3))
    }
    fn sqrt(self) -> Dd {
        let x = self.0.sqrt();
        // One Newton step: x + (a − x²)/(2x).
        let r = self.sub(Dd::from(x).mul(Dd::from(x)));
        two_sum(x, r.0 / (2.0 * x))
    }
    fn value(self) -> f64 {
        self.0 + self.1
    }
}

/// Howell B-14 as printed, `F = ½(1 − (h² + a² − r²)/√((h² + a² + r²)² − 4a²r²))`, in f64.
fn b14_printed(h: f64, a: f64, r: f64) -> f64 {
    let n = h * h + a * a - r * r;
    let z = h * h + a * a + r * r;
    0.5 * (1.0 - n / (z * z - 4.0 * a * a * r * r).sqrt())
}

/// Howell B-14 as printed, in double-double (exact inputs; ~10⁻³² relative before the
/// final subtraction, so ≥ 10⁻¹⁸ relative after it for every case tested here).
fn b14_dd(h: f64, a: f64, r: f64) -> f64 {
    let (h, a, r) = (Dd::from(h), Dd::from(a), Dd::from(r));
    let (h2, a2, r2) = (h.mul(h), a.mul(a), r.mul(r));
    let n = h2.add(a2).sub(r2);
    let z = h2.add(a2).add(r2);
    let s = z.mul(z).sub(Dd::from(4.0).mul(a2).mul(r2)).sqrt();
    Dd::from(0.5).mul(Dd::from(1.0).sub(n.div(s))).value()
}

/// The element perpendicular to the disk's plane, facing the offset (H = h/a, R = r/a):
/// `F = (H/2)((1 + H² + R²)/√((1 + H² + R²)² − 4R²) − 1)`, in double-double.
fn perpendicular_dd(h: f64, a: f64, r: f64) -> f64 {
    let (h, a, r) = (Dd::from(h), Dd::from(a), Dd::from(r));
    let (hh, rr) = (h.div(a), r.div(a));
    let z = Dd::from(1.0).add(hh.mul(hh)).add(rr.mul(rr));
    let s = z.mul(z).sub(Dd::from(4.0).mul(rr).mul(rr)).sqrt();
    Dd::from(0.5)
        .mul(hh)
        .mul(z.div(s).sub(Dd::from(1.0)))
        .value()
}

/// A disk in the plane `z = h` facing the origin, centre offset `a` along +x.
fn offset_disk(h: f64, a: f64, r: f64, n: DVec3) -> DiskLight {
    DiskLight::new(DVec3::new(a, 0.0, h), -DVec3::Z, r, 1.0, n).unwrap()
}

// ---------------------------------------------------------------------------------------
// Disk.

#[test]
fn disk_coaxial_b12() {
    // Howell B-12 (coaxial differential element): F = r²/(h² + r²).
    for (h, r) in [
        (1.0, 1.0),
        (2.0, 0.5),
        (0.3, 7.0),
        (1.0, 1e-7),
        (1.0, 1e4),
        (1e6, 1.0),
    ] {
        let d = DiskLight::coaxial(h, r, 1.5, 0.0).unwrap();
        assert_rel(
            d.exact_irradiance(),
            1.5 * PI * r * r / (h * h + r * r),
            1e-14,
            "B-12",
        );
    }
}

#[test]
fn disk_offset_b14_as_printed_at_moderate_sizes() {
    for (h, a, r) in [
        (1.0, 0.5, 1.0),
        (2.0, 3.0, 1.0),
        (0.5, 0.1, 2.0),
        (1.0, 1.0, 1.0),
        (3.0, 0.0, 1.0),
    ] {
        let d = offset_disk(h, a, r, DVec3::Z);
        assert_rel(
            d.exact_irradiance() / PI,
            b14_printed(h, a, r),
            EXACT,
            "B-14 printed",
        );
    }
}

#[test]
fn disk_b14_small_and_distant_against_double_double() {
    let mut worst: f64 = 0.0;
    for h in [1.0, 1e3, 1e6] {
        for ratio in [1e-7, 1e-5, 1e-4, 1e-2, 1.0, 1e2] {
            for offset in [0.0, 0.3, 1.0, 10.0] {
                let (r, a) = (ratio * h, offset * h);
                let d = offset_disk(h, a, r, DVec3::Z);
                let e = d.exact_irradiance() / PI;
                assert!(e > 0.0);
                worst = worst.max(rel(e, b14_dd(h, a, r)));
            }
        }
    }
    assert!(worst <= EXACT, "worst relative error {worst:e}");
    // The printed form in f64 loses digits where the rewrite does not (the reason for it).
    let naive = rel(b14_printed(1.0, 0.3, 1e-4), b14_dd(1.0, 0.3, 1e-4));
    assert!(
        naive > 1e-11,
        "printed B-14 unexpectedly accurate: {naive:e}"
    );
}

#[test]
fn disk_perpendicular_component_against_double_double() {
    // Receiver normal along the offset (+x); the disk lies wholly in x > 0 when a > r.
    for (h, a, r) in [
        (1.0, 2.0, 1.0),
        (0.5, 1.0, 1e-7),
        (1e6, 1e6, 1.0),
        (1.0, 1e3, 1.0),
        (2.0, 1.1, 1.0),
    ] {
        let d = offset_disk(h, a, r, DVec3::X);
        assert_rel(
            d.exact_irradiance() / PI,
            perpendicular_dd(h, a, r),
            EXACT,
            "perpendicular",
        );
    }
}

#[test]
fn disk_matches_quadrature() {
    let cases = [
        offset_disk(1.0, 0.7, 0.8, DVec3::Z),
        offset_disk(1.0, 0.7, 0.8, DVec3::new(0.3, -0.2, 1.0)),
        DiskLight::new(
            DVec3::new(0.4, -0.3, 2.0),
            DVec3::new(0.2, 0.5, -1.0),
            0.9,
            2.0,
            DVec3::new(-0.1, 0.2, 1.0),
        )
        .unwrap(),
        DiskLight::coaxial(1.0, 0.5, 1.0, 1.2).unwrap(), // clipped (B-13)
        DiskLight::coaxial(2.0, 1.0, 1.0, 89.99f64.to_radians()).unwrap(),
    ];
    for d in &cases {
        let e = d.exact_irradiance();
        let q = disk_quadrature(d, 1e-14 * e);
        assert_rel(e, q, EXACT, "disk quadrature");
    }
}

#[test]
fn disk_is_linear_in_the_receiver_normal() {
    // E(n) = n·Φ while unclipped: three normals and their normalised combination.
    let c = DVec3::new(0.3, 0.2, 2.0);
    let m = DVec3::new(0.1, -0.2, -1.0);
    let make = |n: DVec3| DiskLight::new(c, m, 0.5, 1.0, n).unwrap();
    let (n1, n2) = (
        DVec3::new(0.2, 0.1, 1.0).normalize(),
        DVec3::new(-0.3, 0.4, 1.0).normalize(),
    );
    let (e1, e2) = (make(n1).exact_irradiance(), make(n2).exact_irradiance());
    let comb = 0.3 * n1 + 0.7 * n2;
    let e = make(comb).exact_irradiance();
    assert_rel(e, (0.3 * e1 + 0.7 * e2) / comb.length(), 1e-14, "linearity");
    let phi = make(n1).vector_irradiance();
    assert_rel(n2.dot(phi), e2, 1e-14, "n·Φ");
}

/// Howell B-13 in the catalogue's variables: element on the axis at `H = h/r`, tilted by
/// `θ`; clipped when `θ > π/2 − atan(1/H)`:
/// `F = (1/π)[atan(sinθ√(1−y²)/x)... ]` written with `x = H`, `y = −x cot θ`:
/// `πF = (cos θ acos y − x sin θ √(1 − y²))/(1 + x²) + atan(sin θ √(1 − y²)/x)`.
fn b13_printed(h_over_r: f64, theta: f64) -> f64 {
    let x = h_over_r;
    let s2 = 1.0 / (1.0 + x * x);
    if theta <= PI / 2.0 - (1.0 / x).atan() {
        return theta.cos() * s2;
    }
    if theta >= PI / 2.0 + (1.0 / x).atan() {
        return 0.0;
    }
    let y = -x * theta.cos() / theta.sin();
    let k = theta.sin() * (1.0 - y * y).sqrt();
    ((theta.cos() * y.acos() - x * k) * s2 + (k / x).atan()) / PI
}

#[test]
fn disk_coaxial_b13_clipped() {
    for h in [0.5, 1.0, 3.0] {
        for theta_deg in [10.0, 60.0, 75.0, 85.0, 89.99, 95.0, 100.0, 110.0] {
            let theta: f64 = f64::to_radians(theta_deg);
            let d = DiskLight::coaxial(h, 1.0, 1.0, theta).unwrap();
            let want = b13_printed(h, theta);
            let got = d.exact_irradiance() / PI;
            if want.abs() < 1e-15 {
                assert!(got.abs() < 1e-15, "{got}");
            } else {
                assert_rel(got, want, EXACT, "B-13");
            }
        }
    }
}

#[test]
fn disk_solid_angle() {
    // Coaxial: 2π(1 − h/√(h² + r²)); offset: quadrature of dω; tiny: πr²h/d³.
    let d = DiskLight::coaxial(2.0, 1.5, 1.0, 0.0).unwrap();
    assert_rel(
        d.solid_angle(),
        TWO_PI * (1.0 - 2.0 / 2.5),
        1e-14,
        "coaxial Ω",
    );
    for (h, a, r) in [
        (1.0, 0.5, 1.0),
        (1.0, 3.0, 1.0),
        (0.2, 1.0, 0.9),
        (1.0, 0.99, 1.0),
    ] {
        let disk = offset_disk(h, a, r, DVec3::Z);
        let f = |rho: f64, phi: f64| {
            let p = DVec3::new(a + rho * phi.cos(), rho * phi.sin(), h);
            h * rho / p.length().powi(3)
        };
        let q = integrate_2d(&f, (0.0, r), (0.0, TWO_PI), &[], &no_breaks, 1e-15);
        assert_rel(disk.solid_angle(), q, EXACT, "offset Ω");
    }
    let tiny = offset_disk(1.0, 0.5, 1e-7, DVec3::Z);
    let d2: f64 = 1.25;
    assert_rel(
        tiny.solid_angle(),
        PI * 1e-14 / d2.powf(1.5),
        1e-11,
        "tiny Ω",
    );
}

#[test]
fn disk_extremes_are_finite_positive_and_asymptotic() {
    // Small or distant disks against L·A·cos θ·cos θ′/d² (next order is (r/d)² ≤ 1e-14).
    for (c, r) in [
        (DVec3::new(0.3, 0.4, 1.0), 1e-7),
        (DVec3::new(3e5, -2e5, 1e6), 1e-1),
        (DVec3::new(0.0, 0.0, 1e6), 1e-2),
    ] {
        let m = DVec3::new(0.2, 0.1, -1.0).normalize();
        let n = DVec3::new(0.1, 0.0, 1.0).normalize();
        let d = DiskLight::new(c, m, r, 1.0, n).unwrap();
        let e = d.exact_irradiance();
        let dist = c.length();
        let wi = c / dist;
        let asym = PI * r * r * n.dot(wi) * (-m.dot(wi)) / (dist * dist);
        assert!(e > 0.0 && e.is_finite());
        assert_rel(e, asym, EXACT, "small disk asymptote");
        assert!(d.solid_angle() > 0.0 && d.solid_angle().is_finite());
    }
    // Huge disk: E → πL (1 − h²/r²).
    let big = DiskLight::coaxial(1.0, 1e4, 1.0, 0.0).unwrap();
    assert_rel(
        big.exact_irradiance(),
        PI * 1e8 / (1e8 + 1.0),
        1e-15,
        "huge disk",
    );
    // Grazing receiver (89.99°) on an unclipped offset disk.
    let graze = 89.99f64.to_radians();
    let n = DVec3::new(graze.sin(), 0.0, graze.cos());
    let d = offset_disk(1.0, 5.0, 0.5, n);
    let e = d.exact_irradiance();
    assert!(e > 0.0 && e.is_finite());
    assert_rel(e, disk_quadrature(&d, 1e-14 * e), EXACT, "grazing receiver");
}

#[test]
fn disk_area_sampling_second_moment() {
    // E[Y²] = (1/A)∫ (L cos θ cos θ′ A/d²)² dA by quadrature.
    let (h, r, l) = (1.5, 0.8, 2.0);
    let d = DiskLight::coaxial(h, r, l, 0.0).unwrap();
    let area = PI * r * r;
    let f = |rho: f64| {
        let d2 = h * h + rho * rho;
        let y = l * h * h / (d2 * d2) * area;
        y * y / area * TWO_PI * rho
    };
    let q = integrate(&mut |x| f(x), 0.0, r, 1e-16);
    assert_rel(
        d.area_sampling_second_moment().unwrap(),
        q,
        EXACT,
        "disk E[Y²]",
    );
    let tiny = DiskLight::coaxial(1.0, 1e-7, 1.0, 0.0).unwrap();
    // Y ≈ L π r² (constant) for a tiny disk: E[Y²] ≈ (πr²)².
    assert_rel(
        tiny.area_sampling_second_moment().unwrap(),
        (PI * 1e-14f64).powi(2),
        1e-11,
        "tiny E[Y²]",
    );
    assert!(
        offset_disk(1.0, 0.5, 0.5, DVec3::Z)
            .area_sampling_second_moment()
            .is_none()
    );
}

// ---------------------------------------------------------------------------------------
// Sphere.

/// Howell B-43 in the catalogue's acos form (sphere partly below the horizon): with
/// `sin α = R/d`, `x = cot α`, `y = −x cot θ`,
/// `E/L = sin²α (cos θ acos y − x sin θ √(1 − y²)) + atan(sin θ √(1 − y²)/x)`.
fn b43_printed(d: f64, r: f64, theta: f64) -> f64 {
    let s = r / d;
    if theta.cos() >= s {
        return PI * s * s * theta.cos(); // B-39
    }
    if theta.cos() <= -s {
        return 0.0;
    }
    let x = (1.0 - s * s).sqrt() / s;
    let y = -x * theta.cos() / theta.sin();
    let k = theta.sin() * (1.0 - y * y).sqrt();
    s * s * (theta.cos() * y.acos() - x * k) + (k / x).atan()
}

fn sphere_at(d: f64, r: f64, theta: f64) -> SphereLight {
    let c = d * DVec3::new(theta.sin(), 0.0, theta.cos());
    SphereLight::new(c, r, 1.0, DVec3::Z).unwrap()
}

#[test]
fn sphere_b39_and_b43_as_printed() {
    for (d, r) in [(2.0, 1.0), (5.0, 1.0), (1.1, 1.0)] {
        for theta_deg in [0.0, 30.0, 60.0, 80.0, 89.99, 95.0, 100.0, 120.0] {
            let theta: f64 = f64::to_radians(theta_deg);
            let s = sphere_at(d, r, theta);
            let want = b43_printed(d, r, theta);
            if want.abs() < 1e-15 {
                // At the lower transition (θ = π/2 + α) both are rounding-level zeros.
                assert!(
                    s.exact_irradiance().abs() < 1e-15,
                    "{}",
                    s.exact_irradiance()
                );
            } else {
                assert_rel(s.exact_irradiance(), want, 1e-11, "B-43");
            }
        }
    }
}

#[test]
fn sphere_matches_quadrature() {
    for (d, r, theta_deg) in [
        (2.0, 1.0, 20.0),
        (3.0, 1.0, 80.0),
        (2.0, 1.0, 89.99),
        (1.5, 1.0, 110.0),
        (10.0, 3.0, 95.0),
    ] {
        let s = sphere_at(d, r, f64::to_radians(theta_deg));
        let e = s.exact_irradiance();
        assert_rel(
            e,
            sphere_quadrature(&s, 1e-14 * e),
            EXACT,
            "sphere quadrature",
        );
    }
}

#[test]
fn sphere_is_continuous_across_the_horizon_transitions() {
    let (d, r): (f64, f64) = (3.0, 1.0);
    let alpha = (r / d).asin();
    let eps = 1e-9;
    // Upper transition θ = π/2 − α: E ≈ π sin²α cos θ on both sides.
    let t = PI / 2.0 - alpha;
    let (lo, hi) = (
        sphere_at(d, r, t - eps).exact_irradiance(),
        sphere_at(d, r, t + eps).exact_irradiance(),
    );
    assert!(rel(lo, hi) < 1e-8, "upper transition jumps: {lo} {hi}");
    // Lower transition θ = π/2 + α: E → 0 from above, and stays monotone.
    let t = PI / 2.0 + alpha;
    let below = sphere_at(d, r, t + eps).exact_irradiance();
    let above = sphere_at(d, r, t - 1e-3).exact_irradiance();
    assert_eq!(below, 0.0);
    assert!(above > 0.0 && above < 1e-6, "{above}");
    // Monotone decrease in θ through the straddling range.
    let mut prev = f64::INFINITY;
    for k in 0..=1000 {
        let th = (PI / 2.0 - alpha - 0.01) + k as f64 * (2.0 * alpha + 0.02) / 1000.0;
        let e = sphere_at(d, r, th).exact_irradiance();
        assert!(
            e.is_finite() && e >= 0.0 && e <= prev,
            "not monotone at θ = {th}"
        );
        prev = e;
    }
}

#[test]
fn sphere_extremes() {
    for (d, r, theta_deg) in [
        (1.0, 1e-7, 30.0),
        (1e6, 1.0, 45.0),
        (1e6, 1e-1, 89.99),
        (1.0 + 1e-12, 1.0, 0.0),
    ] {
        let s = sphere_at(d, r, f64::to_radians(theta_deg));
        let e = s.exact_irradiance();
        assert!(e > 0.0 && e.is_finite(), "{d} {r} {theta_deg}: {e}");
        let cos_t: f64 = f64::to_radians(theta_deg).cos();
        if r / d < 1e-3 {
            assert_rel(e, PI * (r / d).powi(2) * cos_t, 1e-12, "B-39 asymptote");
        }
        assert!(s.solid_angle() > 0.0 && s.solid_angle() <= TWO_PI);
    }
    // Small sphere: Ω = 2π(1 − cos α) ≈ π(R/d)²(1 + (R/d)²/4).
    let s = sphere_at(1.0, 1e-7, 0.0);
    assert_rel(s.solid_angle(), PI * 1e-14, 1e-13, "small Ω");
}

#[test]
fn sphere_cone_sampling_second_moment() {
    let (d, r, theta) = (3.0, 1.0, 0.4);
    let s = sphere_at(d, r, theta);
    let omega = s.solid_angle();
    let w = s.center().normalize();
    let frame = Frame::from_z(w);
    let alpha = (r / d).asin();
    let f = |psi: f64, phi: f64| {
        let (sp, cp) = phi.sin_cos();
        let wi = frame.from_local(DVec3::new(psi.sin() * cp, psi.sin() * sp, psi.cos()));
        wi.z * wi.z * psi.sin()
    };
    let q = omega * integrate_2d(&f, (0.0, alpha), (0.0, TWO_PI), &[], &no_breaks, 1e-16);
    assert_rel(
        s.cone_sampling_second_moment().unwrap(),
        q,
        EXACT,
        "sphere E[Y²]",
    );
    assert!(sphere_at(d, r, 1.4).cone_sampling_second_moment().is_none());
}

// ---------------------------------------------------------------------------------------
// Polygon.

/// Rectangle `[x0, x1] × [y0, y1]` at height `h`, wound to face the origin (−z).
fn rect(x0: f64, x1: f64, y0: f64, y1: f64, h: f64) -> Vec<DVec3> {
    vec![
        DVec3::new(x0, y0, h),
        DVec3::new(x0, y1, h),
        DVec3::new(x1, y1, h),
        DVec3::new(x1, y0, h),
    ]
}

#[test]
fn polygon_b3_parallel_rectangle_over_a_corner() {
    // Howell B-3: F = (1/2π)(A/√(1+A²) atan(B/√(1+A²)) + B/√(1+B²) atan(A/√(1+B²))).
    for (a, b, c) in [
        (1.0f64, 1.0f64, 1.0f64),
        (2.0, 0.5, 1.0),
        (0.1, 3.0, 2.0),
        (5.0, 5.0, 0.1),
    ] {
        let (aa, bb) = (a / c, b / c);
        let f: f64 = (aa / (1.0 + aa * aa).sqrt() * (bb / (1.0 + aa * aa).sqrt()).atan()
            + bb / (1.0 + bb * bb).sqrt() * (aa / (1.0 + bb * bb).sqrt()).atan())
            / TWO_PI;
        let p = PolygonLight::new(rect(0.0, a, 0.0, b, c), 1.0, DVec3::Z).unwrap();
        assert_rel(p.exact_irradiance() / PI, f, EXACT, "B-3");
    }
}

#[test]
fn polygon_b4_perpendicular_rectangle_on_the_edge_line() {
    // Howell B-4: rectangle in the plane x = c, y ∈ [0, a], z ∈ [0, b]; element at the
    // origin with normal +z: F = (1/2π)(atan(a/c) − c/√(b² + c²)·atan(a/√(b² + c²))).
    for (a, b, c) in [(1.0f64, 1.0f64, 1.0f64), (2.0, 0.5, 1.0), (0.3, 3.0, 2.0)] {
        let v = vec![
            DVec3::new(c, 0.0, 0.0),
            DVec3::new(c, 0.0, b),
            DVec3::new(c, a, b),
            DVec3::new(c, a, 0.0),
        ];
        let f: f64 = ((a / c).atan()
            - c / (b * b + c * c).sqrt() * (a / (b * b + c * c).sqrt()).atan())
            / TWO_PI;
        let p = PolygonLight::new(v.clone(), 1.0, DVec3::Z).unwrap();
        assert_rel(p.exact_irradiance() / PI, f, EXACT, "B-4");
        // The same rectangle extended below the horizon is clipped back to B-4.
        let mut w = v;
        w[0].z = -b;
        w[3].z = -b;
        let p = PolygonLight::new(w, 1.0, DVec3::Z).unwrap();
        assert_rel(p.exact_irradiance() / PI, f, EXACT, "B-4 clipped");
    }
}

#[test]
fn polygon_small_rectangles_match_the_point_source_limit() {
    // A centred s×s square at height h: E = L(s²/h²)(1 − s²/(3h²) + O(s⁴/h⁴)).
    for (s, h) in [(1e-7, 1.0), (1e-3, 1.0), (1.0, 1e6)] {
        let p = PolygonLight::new(rect(-s / 2.0, s / 2.0, -s / 2.0, s / 2.0, h), 1.0, DVec3::Z)
            .unwrap();
        let x = (s / h) * (s / h);
        assert_rel(
            p.exact_irradiance(),
            x * (1.0 - x / 3.0),
            1e-12,
            "small square",
        );
    }
    // Off-axis and tilted: area·cos θ·cos θ′/d² (next order (s/d)² = 1e-14). Lambert's
    // sum cancels here: its terms are O(s/d) and the result O((s/d)²), so rounding bounds
    // the relative accuracy by about 16ε·perimeter·d/area (≈ 2e-8 at s/d = 1e-7), fixed
    // before the run from that analysis; at s/d = 1e-3 the same bound is 2e-12.
    for s in [1e-7, 1e-3] {
        let bound = 16.0 * f64::EPSILON * 4.0 * s * 1.3 / (s * s);
        let p = PolygonLight::new(
            rect(0.5, 0.5 + s, 0.3, 0.3 + s, 1.0),
            1.0,
            DVec3::new(0.2, 0.3, 1.0),
        )
        .unwrap();
        let c = DVec3::new(0.5 + s / 2.0, 0.3 + s / 2.0, 1.0);
        let wi = c.normalize();
        let want = s * s * p.receiver_normal().dot(wi) * wi.z / c.length_squared();
        let next_order = 10.0 * s * s;
        assert_rel(
            p.exact_irradiance(),
            want,
            bound + next_order,
            "off-axis small rectangle",
        );
    }
}

fn regular_polygon(k: usize, center: DVec3, r: f64) -> Vec<DVec3> {
    // Counter-clockwise about −z: clockwise seen from +z.
    (0..k)
        .map(|i| {
            let phi = -TWO_PI * i as f64 / k as f64;
            center + r * DVec3::new(phi.cos(), phi.sin(), 0.0)
        })
        .collect()
}

#[test]
fn polygon_equals_the_disk_limit() {
    // A regular 4096-gon (inscribed; area deficit ≈ (2π/k)²/6 ≈ 4e-7) against the disk.
    let c = DVec3::new(0.6, -0.2, 1.5);
    let n = DVec3::new(0.1, 0.2, 1.0).normalize();
    let p = PolygonLight::new(regular_polygon(4096, c, 0.7), 1.0, n).unwrap();
    let d = DiskLight::new(c, -DVec3::Z, 0.7, 1.0, n).unwrap();
    assert_rel(
        p.exact_irradiance(),
        d.exact_irradiance(),
        1e-6,
        "4096-gon E",
    );
    assert_rel(p.solid_angle(), d.solid_angle(), 1e-6, "4096-gon Ω");
}

#[test]
fn polygon_lambert_sums_over_a_split() {
    let n = DVec3::new(0.4, -0.1, 1.0).normalize();
    let whole = PolygonLight::new(rect(-1.0, 2.0, -0.5, 1.5, 1.0), 1.0, n).unwrap();
    let left = PolygonLight::new(rect(-1.0, 0.3, -0.5, 1.5, 1.0), 1.0, n).unwrap();
    let right = PolygonLight::new(rect(0.3, 2.0, -0.5, 1.5, 1.0), 1.0, n).unwrap();
    assert_rel(
        left.exact_irradiance() + right.exact_irradiance(),
        whole.exact_irradiance(),
        1e-14,
        "split E",
    );
    assert_rel(
        left.solid_angle() + right.solid_angle(),
        whole.solid_angle(),
        1e-14,
        "split Ω",
    );
    // A triangle split into two triangles, clipped by a tilted receiver.
    let n = DVec3::new(1.0, 0.0, 0.3).normalize();
    let (a, b, c) = (
        DVec3::new(-1.0, 0.0, 1.0),
        DVec3::new(1.0, 1.0, 1.0),
        DVec3::new(1.0, -1.0, 1.0),
    );
    let mid = 0.5 * (b + c);
    let t = |v: Vec<DVec3>| PolygonLight::new(v, 1.0, n).unwrap().exact_irradiance();
    assert_rel(
        t(vec![a, mid, b]) + t(vec![a, c, mid]),
        t(vec![a, c, b]),
        1e-14,
        "split clipped",
    );
}

#[test]
fn polygon_matches_quadrature() {
    let cases = [
        PolygonLight::new(
            rect(-0.5, 1.0, -0.2, 0.7, 1.0),
            1.0,
            DVec3::new(0.3, 0.1, 1.0),
        )
        .unwrap(),
        PolygonLight::new(
            rect(-0.5, 1.0, -0.2, 0.7, 1.0),
            1.0,
            DVec3::new(1.0, 0.0, 0.2),
        )
        .unwrap(), // clipped
        PolygonLight::new(
            regular_polygon(7, DVec3::new(0.2, 0.1, 0.8), 0.6),
            2.0,
            DVec3::Z,
        )
        .unwrap(),
    ];
    for p in &cases {
        let e = p.exact_irradiance();
        assert_rel(
            e,
            polygon_quadrature(p, 1e-14 * e),
            EXACT,
            "polygon quadrature",
        );
    }
}

#[test]
fn polygon_solid_angle() {
    // Centred 2a×2b rectangle at height h: Ω = 4 asin(ab/√((a² + h²)(b² + h²))).
    for (a, b, h) in [(1.0, 1.0, 1.0), (0.5, 2.0, 0.3), (1e-4, 1e-4, 1.0)] {
        let p = PolygonLight::new(rect(-a, a, -b, b, h), 1.0, DVec3::Z).unwrap();
        let want = 4.0 * (a * b / ((a * a + h * h) * (b * b + h * h)).sqrt()).asin();
        assert_rel(p.solid_angle(), want, 1e-13, "rectangle Ω");
    }
}

// ---------------------------------------------------------------------------------------
// Sky, lobe, 1D.

#[test]
fn sky_and_cosine_power_against_quadrature() {
    let sky = Sky::new(1.7, DVec3::new(0.3, -0.4, 0.5)).unwrap();
    let frame = Frame::from_z(sky.receiver_normal());
    let f = |t: f64, phi: f64| {
        let wi = frame.from_local(DVec3::new(
            t.sin() * phi.cos(),
            t.sin() * phi.sin(),
            t.cos(),
        ));
        sky.integrand(wi) * t.sin()
    };
    // Over the whole sphere: the lower hemisphere must contribute nothing.
    let q = integrate_2d(&f, (0.0, PI), (0.0, TWO_PI), &[PI / 2.0], &no_breaks, 1e-14);
    assert_rel(sky.exact_irradiance(), q, EXACT, "sky");
    assert_rel(
        sky.uniform_hemisphere_variance(),
        PI * PI * 1.7 * 1.7 / 3.0,
        1e-15,
        "sky var",
    );
    for n in [0.0, 0.5, 1.0, 7.0, 100.0] {
        let lobe = CosinePower::new(n).unwrap();
        let g = |t: f64, phi: f64| {
            lobe.eval(DVec3::new(
                t.sin() * phi.cos(),
                t.sin() * phi.sin(),
                t.cos(),
            )) * t.sin()
        };
        let q = integrate_2d(&g, (0.0, PI), (0.0, TWO_PI), &[PI / 2.0], &no_breaks, 1e-14);
        assert_rel(lobe.exact(), q, EXACT, "cosine power");
    }
}

#[test]
fn line_cases_against_quadrature() {
    let cases = [
        Line1D::power(2.5).unwrap(),
        Line1D::power(0.0).unwrap(),
        Line1D::Sine,
        Line1D::bump(0.1).unwrap(),
        Line1D::bump(0.01).unwrap(),
        Line1D::Step,
        Line1D::Square,
    ];
    for c in cases {
        let (a, b) = c.domain();
        let mid = 0.5 * (a + b); // the step's jump lies on a bisection point
        let q = integrate(&mut |x| c.eval(x), a, mid, 1e-16)
            + integrate(&mut |x| c.eval(x), mid, b, 1e-16);
        assert_rel(c.exact(), q, EXACT, c.name());
    }
    // exp on [0, ∞) via x = t/(1 − t).
    let q = integrate(
        &mut |t| Line1D::Exp.eval(t / (1.0 - t)) / ((1.0 - t) * (1.0 - t)),
        0.0,
        1.0,
        1e-15,
    );
    assert_rel(Line1D::Exp.exact(), q, EXACT, "exp");
    // A singular power via x = t⁸: ∫₀¹ xᵃ dx = ∫₀¹ 8t^{8a+7} dt (= 8t for a = −¾).
    let a = -0.75;
    let p = Line1D::power(a).unwrap();
    let q = integrate(
        &mut |t| 8.0 * t.powi(7) * p.eval(t.powi(8)),
        0.0,
        1.0,
        1e-15,
    );
    assert_rel(p.exact(), q, 1e-10, "singular power");
    assert!(!p.uniform_variance_is_finite());
    assert!(Line1D::power(-0.49).unwrap().uniform_variance_is_finite());
}

#[test]
fn every_invalid_parameter_is_a_one_line_error() {
    let errs = [
        DiskLight::new(DVec3::Z, -DVec3::Z, -1.0, 1.0, DVec3::Z).unwrap_err(),
        DiskLight::new(DVec3::Z, DVec3::ZERO, 1.0, 1.0, DVec3::Z).unwrap_err(),
        // The origin in the plane of a disk reaching the horizon.
        DiskLight::new(DVec3::new(0.0, 0.0, 0.2), DVec3::X, 1.0, 1.0, DVec3::Z).unwrap_err(),
        DiskLight::coaxial(1.0, 1.0, 1.0, -0.1).unwrap_err(),
        SphereLight::new(DVec3::Z * 0.5, 1.0, 1.0, DVec3::Z).unwrap_err(),
        SphereLight::new(DVec3::Z * 5.0, 1.0, 1.0, DVec3::new(f64::NAN, 0.0, 1.0)).unwrap_err(),
        PolygonLight::new(vec![DVec3::Z, DVec3::X], 1.0, DVec3::Z).unwrap_err(),
        PolygonLight::new(
            vec![DVec3::Z, DVec3::Z * 2.0, DVec3::Z * 3.0],
            1.0,
            DVec3::Z,
        )
        .unwrap_err(),
        Sky::new(f64::NAN, DVec3::Z).unwrap_err(),
        CosinePower::new(-1.0).unwrap_err(),
        Line1D::power(-1.5).unwrap_err(),
        Line1D::bump(f64::INFINITY).unwrap_err(),
    ];
    for e in errs {
        let s = e.to_string();
        assert!(
            !s.contains('\n') && s.contains(&e.name) && s.contains("must be"),
            "{s}"
        );
    }
}

#[test]
fn radiance_is_one_ray_intersection_on_the_emitting_side() {
    let d = offset_disk(1.0, 0.5, 0.4, DVec3::Z);
    let hit = d.intersect(DVec3::new(0.5, 0.0, 1.0).normalize()).unwrap();
    assert_rel(hit.distance, 1.25f64.sqrt(), 1e-15, "disk distance");
    assert!(hit.cos_light > 0.0);
    assert_eq!(d.radiance(DVec3::new(0.95, 0.0, 1.0).normalize()), 0.0);
    let s = SphereLight::new(DVec3::new(0.0, 0.0, 3.0), 1.0, 1.0, DVec3::Z).unwrap();
    let hit = s.intersect(DVec3::Z).unwrap();
    assert_rel(hit.distance, 2.0, 1e-15, "sphere distance");
    assert_rel(hit.cos_light, 1.0, 1e-15, "sphere cos");
    // Extreme directions never give NaN.
    for wi in [DVec3::X, -DVec3::Z, DVec3::new(1.0, 1e-300, 0.0)] {
        assert!(d.radiance(wi).is_finite() && s.radiance(wi).is_finite());
    }
}

#[test]
fn sphere_near_the_lower_transition_keeps_relative_accuracy() {
    // θ = π/2 + α − ε: E = O(ε^{5/2}), by the series branch close to the transition.
    let (d, r): (f64, f64) = (3.0, 1.0);
    let alpha = (r / d).asin();
    // At ε = 0.05 the printed acos form still holds ~1e-16/ε² ≈ 4e-14 relative.
    for eps in [0.05, 0.1] {
        let th = PI / 2.0 + alpha - eps;
        let e = sphere_at(d, r, th).exact_irradiance();
        assert!(e > 0.0, "ε = {eps}: {e}");
        assert_rel(e, b43_printed(d, r, th), 1e-10, "near lower transition");
    }
    // Deeper in, E > 0 and it scales as ε^{5/2}.
    let e4 = sphere_at(d, r, PI / 2.0 + alpha - 1e-4).exact_irradiance();
    let e6 = sphere_at(d, r, PI / 2.0 + alpha - 1e-6).exact_irradiance();
    assert!(
        e6 > 0.0 && (e4 / e6 / 1e5 - 1.0).abs() < 0.01,
        "{e4:e} {e6:e}"
    );
    // Both branches agree where they meet (k = 0.1·cos α·|cos θ|): scan across it.
    let mut prev = 0.0;
    for j in 0..2000 {
        let th = PI / 2.0 + alpha - 0.3 * j as f64 / 2000.0;
        let e = sphere_at(d, r, th).exact_irradiance();
        assert!(e >= prev, "not monotone at θ = {th}");
        prev = e;
    }
}
