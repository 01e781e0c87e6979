//! Theory curves: exact relative variances per sample, in closed form where one is known
//! (below), by the quadrature of [`super::exact_variance`] for the other light estimators
//! and placements, and for the 1D `uniform` and `ideal` estimators ([`line_rel_variance`]).
//!
//! The relative variance per sample of an estimator `Y` of `E` is `Var[Y]/E²`
//! `= E[Y²]/E² − 1`; it is what a figure of variance against light size shows, free of the
//! light's brightness. Closed forms here cover the configurations of the shipped
//! experiments: a disk of radius `r` facing the receiver on its normal at height `h`
//! (coaxial), and a sphere of radius `r` centred on the receiver's normal at distance `d`.
//! Both subtend a cap of half-angle `θₘ` with `s² = sin²θₘ` and `c = cos θₘ`
//! (`s² = r²/(h²+r²)` for the disk, `s = r/d` for the sphere), and `E = π L s²` (Howell's
//! catalogue B-12 for the disk's view factor `F = r²/(h²+r²)`, B-39 for the sphere's
//! `F = (r/d)²`)[^howell]. Over the cap, `∫cos θ dω = π s²` and `∫cos²θ dω = 2π(1 − c³)/3`.
//!
//! - **uniform hemisphere** (`pdf = 1/2π`, `Y = 2π L cos θ` on a hit):
//!   `E[Y²] = 4π² L² (1 − c³)/3`, so `Var/E² = 4(1 + c + c²)/(3(1 + c) s²) − 1`
//!   (using `1 − c = s²/(1 + c)`; the first term is `≥ 4/3`, so the difference is benign).
//!   As `r → 0` it grows as `2/s² ≈ 4π/Ω`: uniform sampling grows noisier as the light shrinks.
//! - **cosine hemisphere** (`pdf = cos θ/π`, `Y = π L` on a hit): `E[Y²] = π L E`, so
//!   `Var/E² = 1/s² − 1 = c²/s²`: `h²/r²` for the disk, `(d² − r²)/r²` for the sphere.
//! - **light area, disk** (uniform on the disk, `Y = L cos θ cos θ′ A/ρ²` with
//!   `cos θ = cos θ′ = h/ρ`): `E[Y²] = L² A π h⁴ (h⁻⁶ − (h² + r²)⁻³)/3`, which simplifies
//!   without cancellation to `Var/E² = r⁴/(3 h² (h² + r²))`: it vanishes as `r → 0`.
//! - **light solid angle, sphere** (uniform in the cone, `pdf = 1/Ω`, `Ω = 2π(1 − c)`,
//!   `Y = L cos θ Ω`): `Var/E² = (1 − c)²/(3 (1 + c)²)`, also vanishing as `r → 0`.
//!
//! For the integrand `cosⁿθ` over the hemisphere (`E = 2π/(n + 1)`): uniform sampling
//! (`Y = 2π cosⁿθ`, `E[Y²] = 4π²/(2n + 1)`) gives `Var/E² = n²/(2n + 1)`; cosine sampling
//! (`Y = π cosⁿ⁻¹θ`, `E[Y²] = π²/n`) gives `(n − 1)²/(4n)`, infinite at `n = 0`. A uniform
//! sky (`E = πL`) under uniform sampling has `Var/E² = 1/3`.
//!
//! # Example
//!
//! ```
//! use mclab::experiment::param_value::ParamValue;
//! use mclab::experiment::theory::rel_variance;
//! let p = vec![
//!     ("center".to_string(), ParamValue::Text("0,0,1".into())),
//!     ("normal".to_string(), ParamValue::Text("0,0,-1".into())),
//!     ("radius".to_string(), ParamValue::Num(0.5)),
//! ];
//! assert_eq!(rel_variance("disk", &p, "cosine-hemisphere"), Some(4.0));
//! ```
//!
//! [^howell]: J. R. Howell, *A Catalog of Radiation Heat Transfer Configuration Factors*,
//!     cases B-12 (differential element to a coaxial parallel disk) and B-39 (element to a
//!     sphere whose centre lies on the element's normal).

use super::param_value::ParamValue;
use glam::DVec3;

/// A theory curve a figure may draw beside its data (`theory = "NAME"` in a spec).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Theory {
    /// `rel-variance`: the exact relative variance per sample of each row's estimator on
    /// its case ([`rel_variance`], the `theory_rel_variance` column).
    RelVariance,
    /// `exact`: the exact value of the figure's y column, read from the column
    /// `theory_<y>` (`theory_rel_variance`, `theory_variance`; `theory_rmse`
    /// `= √(theory_variance/N)` of independent points, which
    /// [`super::theory_columns::annotate`] and the rmse aggregation provide).
    Exact,
    /// `slope-minus-half`: `y ∝ x^(−1/2)` through a curve's first point, the Monte Carlo
    /// rate of an error against the sample count ([`slope_minus_half`]).
    SlopeMinusHalf,
}

impl Theory {
    /// Every theory curve, in the order the documentation lists them.
    pub const ALL: [Theory; 3] = [Theory::RelVariance, Theory::Exact, Theory::SlopeMinusHalf];

    /// The spec's name for the curve.
    pub fn name(self) -> &'static str {
        match self {
            Theory::RelVariance => "rel-variance",
            Theory::Exact => "exact",
            Theory::SlopeMinusHalf => "slope-minus-half",
        }
    }

    /// The column holding the exact value of a figure's `y`, for the curves read from a
    /// column.
    pub fn column(self, y: &str) -> Option<String> {
        match self {
            Theory::RelVariance => Some("theory_rel_variance".to_string()),
            Theory::Exact => Some(format!("theory_{y}")),
            Theory::SlopeMinusHalf => None,
        }
    }

    /// The curve a spec names, if any.
    pub fn from_name(name: &str) -> Option<Theory> {
        Theory::ALL.into_iter().find(|t| t.name() == name)
    }

    /// The names, comma-separated (for error messages).
    pub fn names() -> String {
        Theory::ALL.map(Theory::name).join(", ")
    }
}

/// The curve `y = y₀ (x/x₀)^(−1/2)` through the first of `points`, at each point's `x`.
pub fn slope_minus_half(points: &[(f64, f64)]) -> Option<Vec<(f64, f64)>> {
    let &(x0, y0) = points.first()?;
    Some(
        points
            .iter()
            .map(|&(x, _)| (x, y0 * (x / x0).powf(-0.5)))
            .collect(),
    )
}

/// Exact relative variance per sample, `Var[Y]/E²`, of `estimator` on `case` with
/// `params`: the closed form where one is known ([`closed_form_rel_variance`]), else the
/// deterministic quadrature of [`super::exact_variance`] (disk and sphere lights, every
/// light estimator, any placement the case accepts), else the 1D forms of
/// [`line_rel_variance`]; `None` where none applies. `+∞` is an infinite variance.
pub fn rel_variance(case: &str, params: &[(String, ParamValue)], estimator: &str) -> Option<f64> {
    if let Some(v) = closed_form_rel_variance(case, params, estimator) {
        return Some(v);
    }
    let pairs: Vec<String> = params.iter().map(|(k, v)| format!("{k}={v}")).collect();
    let built =
        crate::catalog::cases::build(case, &crate::params::Params::parse(&pairs).ok()?).ok()?;
    match &built {
        crate::catalog::cases::Case::Line(l) => line_rel_variance(l, estimator),
        c => super::exact_variance::light_rel_variance(c, estimator),
    }
}

/// Exact relative variance per sample of the 1D estimators `uniform` and `ideal`:
/// `ideal` (`p ∝ f`) has none; `uniform` on `[a, b]` has
/// `Var/I² = (b − a)∫f²/I² − 1`, in closed form `α²/(2α + 1)` for `xᵅ` (infinite for
/// `α ≤ −½`), `π²/8 − 1` for `sin x` on `[0, π]`, `9/25` for the step, `4/5` for `x²` on
/// `[0, 2]`, and by adaptive Gauss–Kronrod quadrature of `f²` for the bump (elementary
/// integrals; the variance of a uniform estimator, Owen 2013, *Monte Carlo theory, methods
/// and examples*, §2.1). `None` for the other estimators and for `exp` (infinite domain).
pub fn line_rel_variance(line: &crate::case::Line1D, estimator: &str) -> Option<f64> {
    use crate::case::Line1D;
    match estimator {
        "ideal" => Some(0.0),
        "uniform" => Some(match *line {
            Line1D::Power { a } if a <= -0.5 => f64::INFINITY,
            Line1D::Power { a } => a * a / (2.0 * a + 1.0),
            Line1D::Sine => std::f64::consts::PI * std::f64::consts::PI / 8.0 - 1.0,
            Line1D::Step => 9.0 / 25.0,
            Line1D::Square => 0.8,
            Line1D::Exp => return None,
            Line1D::Bump { .. } => {
                let (a, b) = line.domain();
                let q = crate::stats::quadrature::integrate_1d(
                    |x| sqr(line.eval(x)),
                    a,
                    b,
                    crate::stats::quadrature::Tolerance::default(),
                );
                if !q.converged {
                    return None;
                }
                (b - a) * q.value / sqr(line.exact()) - 1.0
            }
        }),
        _ => None,
    }
}

/// Exact relative variance per sample, `Var[Y]/E²`, of `estimator` on `case` with
/// `params`, where a closed form is known (see the module documentation); `None` otherwise.
pub fn closed_form_rel_variance(
    case: &str,
    params: &[(String, ParamValue)],
    estimator: &str,
) -> Option<f64> {
    let get = |k: &str| params.iter().find(|(n, _)| n == k).map(|(_, v)| v);
    match (case, estimator) {
        ("cosine-power", "uniform-hemisphere") => {
            let n = get("exponent")?.as_f64()?;
            return (n >= 0.0).then(|| n * n / (2.0 * n + 1.0));
        }
        ("cosine-power", "cosine-hemisphere") => {
            let n = get("exponent")?.as_f64()?;
            return (n > 0.0).then(|| (n - 1.0) * (n - 1.0) / (4.0 * n));
        }
        ("sky", "uniform-hemisphere") => return Some(1.0 / 3.0),
        _ => {}
    }
    let vec3 = |k: &str, default: DVec3| -> Option<DVec3> {
        match get(k) {
            None => Some(default),
            Some(v) => parse_vec3(&v.to_string()),
        }
    };
    let n = vec3("receiver_normal", DVec3::Z)?.try_normalize()?;
    let center = vec3("center", DVec3::Z)?;
    let radius = get("radius")?.as_f64()?;
    if !(radius.is_finite() && radius > 0.0) {
        return None;
    }
    let dist = center.length();
    // On the receiver's normal, in front of it.
    if !dist.is_finite() || dist <= 0.0 || (center / dist - n).length() > 1e-12 {
        return None;
    }
    match case {
        "disk" => {
            let m = vec3("normal", -DVec3::Z)?.try_normalize()?;
            if (m + n).length() > 1e-12 {
                return None;
            }
            let (h, r) = (dist, radius);
            let s2 = r * r / (h * h + r * r);
            let c = h / h.hypot(r);
            match estimator {
                "uniform-hemisphere" => Some(uniform_hemisphere(s2, c)),
                "cosine-hemisphere" => Some(sqr(h / r)),
                "light-area" => Some(r * r * r * r / (3.0 * h * h * (h * h + r * r))),
                _ => None,
            }
        }
        "sphere" => {
            let (d, r) = (dist, radius);
            if r >= d {
                return None;
            }
            let s = r / d;
            let c = crate::math::safe_sqrt((d - r) * (d + r)) / d;
            match estimator {
                "uniform-hemisphere" => Some(uniform_hemisphere(s * s, c)),
                "cosine-hemisphere" => Some((d - r) * (d + r) / (r * r)),
                "light-solid-angle" => Some(sqr((1.0 - c) / (1.0 + c)) / 3.0),
                _ => None,
            }
        }
        _ => None,
    }
}

fn uniform_hemisphere(s2: f64, c: f64) -> f64 {
    4.0 * (1.0 + c + c * c) / (3.0 * (1.0 + c) * s2) - 1.0
}

fn sqr(x: f64) -> f64 {
    x * x
}

/// Parses `x,y,z`.
pub fn parse_vec3(s: &str) -> Option<DVec3> {
    let v: Vec<f64> = s
        .split(',')
        .map(|t| t.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .ok()?;
    (v.len() == 3 && v.iter().all(|x| x.is_finite())).then(|| DVec3::new(v[0], v[1], v[2]))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn disk(r: f64) -> Vec<(String, ParamValue)> {
        vec![
            ("center".into(), ParamValue::Text("0,0,2".into())),
            ("normal".into(), ParamValue::Text("0,0,-1".into())),
            ("radius".into(), ParamValue::Num(r)),
        ]
    }

    /// `E[Y²]/E² − 1` by direct numerical integration over the cap (midpoint rule in
    /// `cos θ`, fine enough for 1e-9), an independent check of the closed forms.
    fn numeric(s2: f64, weight: impl Fn(f64) -> f64, pdf: impl Fn(f64) -> f64) -> f64 {
        let c_max = (1.0 - s2).sqrt();
        let m = 200_000;
        let (mut e, mut e2) = (0.0, 0.0);
        for i in 0..m {
            let c = c_max + (1.0 - c_max) * (i as f64 + 0.5) / m as f64;
            let dw = 2.0 * std::f64::consts::PI * (1.0 - c_max) / m as f64;
            let f = weight(c);
            e += f * dw;
            e2 += f * f / pdf(c) * dw;
        }
        e2 / (e * e) - 1.0
    }

    #[test]
    fn hemisphere_forms_match_direct_integration() {
        let r = 1.3;
        let s2 = r * r / (4.0 + r * r);
        let pi = std::f64::consts::PI;
        let uni = rel_variance("disk", &disk(r), "uniform-hemisphere").unwrap();
        let num = numeric(s2, |c| c, |_| 1.0 / (2.0 * pi));
        assert!((uni / num - 1.0).abs() < 1e-8, "{uni} {num}");
        let cos = rel_variance("disk", &disk(r), "cosine-hemisphere").unwrap();
        let num = numeric(s2, |c| c, |c| c / pi);
        assert!((cos / num - 1.0).abs() < 1e-8, "{cos} {num}");
    }

    #[test]
    fn light_area_form_matches_its_unsimplified_form() {
        // E[Y²]/E² from the unsimplified expression, at a moderate size where it is accurate.
        let (h, r): (f64, f64) = (2.0, 1.3);
        let a = std::f64::consts::PI * r * r;
        let e2 =
            a * std::f64::consts::PI * h.powi(4) * (h.powi(-6) - (h * h + r * r).powi(-3)) / 3.0;
        let e = std::f64::consts::PI * r * r / (h * h + r * r);
        let want = e2 / (e * e) - 1.0;
        let got = rel_variance("disk", &disk(r), "light-area").unwrap();
        assert!((got / want - 1.0).abs() < 1e-12, "{got} {want}");
    }

    #[test]
    fn cosine_power_forms_match_direct_integration() {
        let pi = std::f64::consts::PI;
        for n in [0.5f64, 1.0, 3.0, 10.0] {
            let p = vec![("exponent".to_string(), ParamValue::Num(n))];
            let uni = rel_variance("cosine-power", &p, "uniform-hemisphere").unwrap();
            let num = numeric(1.0, |c| c.powf(n), |_| 1.0 / (2.0 * pi));
            assert!((uni - num).abs() < 1e-8 * (1.0 + num), "{n}: {uni} {num}");
            let cos = rel_variance("cosine-power", &p, "cosine-hemisphere").unwrap();
            let num = numeric(1.0, |c| c.powf(n), |c| c / pi);
            assert!((cos - num).abs() < 1e-6 * (1.0 + num), "{n}: {cos} {num}");
        }
    }

    #[test]
    fn tiny_lights_stay_finite_and_off_axis_has_no_theory() {
        for r in [1e-7, 1e-4, 1e4] {
            for e in ["uniform-hemisphere", "cosine-hemisphere", "light-area"] {
                let v = rel_variance("disk", &disk(r), e).unwrap();
                assert!(v.is_finite() && v >= 0.0, "{e} {r} {v}");
            }
        }
        let mut p = disk(0.1);
        p[0].1 = ParamValue::Text("0.5,0,2".into());
        assert_eq!(
            closed_form_rel_variance("disk", &p, "cosine-hemisphere"),
            None
        );
        let sphere = vec![
            ("center".into(), ParamValue::Text("0,0,1e6".into())),
            ("radius".into(), ParamValue::Num(1e-1)),
        ];
        let v = rel_variance("sphere", &sphere, "light-solid-angle").unwrap();
        assert!(v > 0.0 && v < 1e-20);
    }

    /// The closed forms (Howell B-12, B-39 and their second moments) against the quadrature
    /// of `exact_variance`, coaxial disks and on-axis spheres from tiny to huge: `10⁻¹¹`
    /// relative, `10⁻⁹` for the nearly perfect light techniques at radius `10⁻³`.
    #[test]
    fn quadrature_matches_the_closed_forms() {
        use crate::catalog::cases::build;
        use crate::experiment::exact_variance::light_rel_variance;
        use crate::params::Params;
        let case =
            |name: &str, pairs: &[&str]| build(name, &Params::parse(pairs).unwrap()).unwrap();
        for r in [1e-3, 0.01, 0.1, 0.5, 1.0, 3.0, 10.0] {
            let rs = format!("radius={r}");
            let disk = case("disk", &["center=0,0,1", "normal=0,0,-1", &rs]);
            let p = vec![
                ("center".to_string(), ParamValue::Text("0,0,1".into())),
                ("normal".to_string(), ParamValue::Text("0,0,-1".into())),
                ("radius".to_string(), ParamValue::Num(r)),
            ];
            for e in ["uniform-hemisphere", "cosine-hemisphere", "light-area"] {
                let want = closed_form_rel_variance("disk", &p, e).unwrap();
                let got = light_rel_variance(&disk, e).unwrap();
                // light-area at r = 1e-3: Var/E² = 3e-13 from Z − μ ~ 1e-6 (rounding 2e-10).
                let tol = if e == "light-area" && r <= 1e-3 {
                    1e-9
                } else {
                    1e-11
                };
                assert!(
                    (got / want - 1.0).abs() < tol,
                    "disk {r} {e}: {got} vs {want}"
                );
            }
            if r < 1.0 {
                let sphere = case("sphere", &["center=0,0,1", &rs]);
                let p = vec![
                    ("center".to_string(), ParamValue::Text("0,0,1".into())),
                    ("radius".to_string(), ParamValue::Num(r)),
                ];
                for e in [
                    "uniform-hemisphere",
                    "cosine-hemisphere",
                    "light-solid-angle",
                ] {
                    let want = closed_form_rel_variance("sphere", &p, e).unwrap();
                    let got = light_rel_variance(&sphere, e).unwrap();
                    let tol = if e == "light-solid-angle" && r <= 1e-3 {
                        1e-9
                    } else {
                        1e-11
                    };
                    assert!(
                        (got / want - 1.0).abs() < tol,
                        "sphere {r} {e}: {got} vs {want}"
                    );
                }
            }
        }
    }

    /// The 1D closed forms against the quadrature of `(b − a)∫f²/I² − 1`.
    #[test]
    fn line_forms_match_quadrature() {
        use crate::case::Line1D;
        use crate::stats::quadrature::{Tolerance, integrate_1d};
        let lines = [
            Line1D::power(0.5).unwrap(),
            Line1D::power(-0.4).unwrap(),
            Line1D::power(2.0).unwrap(),
            Line1D::Sine,
            Line1D::Step,
            Line1D::Square,
        ];
        for l in lines {
            let (a, b) = l.domain();
            let q = integrate_1d(|x| sqr(l.eval(x)), a, b, Tolerance::default());
            let want = (b - a) * q.value / sqr(l.exact()) - 1.0;
            let got = line_rel_variance(&l, "uniform").unwrap();
            assert!((got / want - 1.0).abs() < 1e-11, "{l:?}: {got} vs {want}");
        }
        assert_eq!(
            line_rel_variance(&Line1D::power(-0.75).unwrap(), "uniform"),
            Some(f64::INFINITY)
        );
        assert_eq!(line_rel_variance(&Line1D::Sine, "ideal"), Some(0.0));
        assert_eq!(line_rel_variance(&Line1D::Sine, "tent"), None);
    }

    /// Where no closed form exists the quadrature answers: MIS on the coaxial disk, and an
    /// off-axis disk for every estimator.
    #[test]
    fn rel_variance_falls_back_to_quadrature() {
        assert_eq!(
            closed_form_rel_variance("disk", &disk(0.5), "mis-balance"),
            None
        );
        let v = rel_variance("disk", &disk(0.5), "mis-balance").unwrap();
        let cos = rel_variance("disk", &disk(0.5), "cosine-hemisphere").unwrap();
        assert!(v > 0.0 && v < cos, "{v} {cos}");
        let mut p = disk(0.1);
        p[0].1 = ParamValue::Text("0.5,0,2".into());
        assert!(rel_variance("disk", &p, "cosine-hemisphere").unwrap() > 0.0);
        assert_eq!(rel_variance("disk", &p, "tent"), None);
    }
}
