//! The estimator catalog: every estimator by its command-line name, which cases it applies
//! to, and how it is built from the sampler library.

use super::cases::Case;
use super::param::{Listed, Param, Range};
use crate::case::{LightCase, Line1D};
use crate::error::ParamError;
use crate::estimator::Estimator;
use crate::estimator::line::{LineEstimator, Sampler1D};
use crate::estimator::lobe::LobeTarget;
use crate::estimator::mis::{Heuristic, MultiSample, OneSample};
use crate::estimator::single::Single;
use crate::estimator::technique::Technique;
use crate::math::PI;
use crate::params::Params;
use crate::warp::interval::{Linear, Tent, TruncatedExponential};
use crate::warp::lobe::CosinePowerLobe;
use crate::warp::tabulated::Tabulated1D;

/// An estimator's entry in the catalog: its name, the cases it applies to (the one
/// statement of applicability: [`is_applicable`] tests it and `mclab list` prints it) and
/// its parameters.
#[derive(Debug, Clone, Copy)]
pub struct EstimatorInfo {
    /// Command-line name.
    pub name: &'static str,
    /// One line.
    pub summary: &'static str,
    /// The cases it applies to, by name.
    pub cases: &'static [&'static str],
    /// A further condition on one of those cases' parameters.
    pub condition: Option<Condition>,
    /// A case it does not apply to, and why (in the list, and in the error).
    pub not: Option<Exclusion>,
    /// Its own parameters (besides the case's).
    pub params: &'static [&'static dyn Listed],
    /// Builds it on a case it applies to.
    pub build: EstimatorBuilder,
}

/// A builder of an estimator entry: the case and the `--param` values.
pub type EstimatorBuilder = fn(&Case, &Params) -> Result<Box<dyn Estimator>, ParamError>;

/// A condition on a case's parameters for an estimator to apply.
#[derive(Debug, Clone, Copy)]
pub struct Condition {
    /// The case it concerns.
    pub case: &'static str,
    /// The condition in words (`a > 0`).
    pub words: &'static str,
    /// Why, for the error when it fails.
    pub why: &'static str,
    /// The test.
    pub holds: fn(&Case) -> bool,
}

/// A case an estimator does not apply to, with the reason.
#[derive(Debug, Clone, Copy)]
pub struct Exclusion {
    /// The case.
    pub case: &'static str,
    /// The reason, as `mclab list` prints it.
    pub listed: &'static str,
    /// The reason, as the error for that pairing says it.
    pub error: &'static str,
}

impl EstimatorInfo {
    /// The cases it applies to, in words (`mclab list`): `power (a > 0), square, step`.
    pub fn cases_text(&self) -> String {
        let mut s = self
            .cases
            .iter()
            .map(|c| match self.condition {
                Some(k) if k.case == *c => format!("{c} ({})", k.words),
                _ => c.to_string(),
            })
            .collect::<Vec<_>>()
            .join(", ");
        if let Some(n) = self.not {
            s += &format!(" ({})", n.listed);
        }
        s
    }
}

/// The default number of bins of `tabulated`.
pub const DEFAULT_BINS: usize = 16;
/// The largest number of bins of `tabulated`.
pub const MAX_BINS: usize = 1 << 20;

const BINS: Param<u64> = Param::new(
    "bins",
    DEFAULT_BINS as u64,
    Range::Count {
        lo: 1,
        hi: MAX_BINS as u64,
    },
);

const LIGHTS: &[&str] = &["disk", "sphere", "polygon"];
const DIRECTIONAL: &[&str] = &["disk", "sphere", "polygon", "sky", "cosine-power"];
const FINITE_1D: &[&str] = &["power", "sine", "bump", "step", "square"];
const NOT_EXP: Option<Exclusion> = Some(Exclusion {
    case: "exp",
    listed: "not exp: infinite domain",
    error: "",
});

const fn entry(
    name: &'static str,
    summary: &'static str,
    cases: &'static [&'static str],
    build: EstimatorBuilder,
) -> EstimatorInfo {
    EstimatorInfo {
        name,
        summary,
        cases,
        condition: None,
        not: None,
        params: &[],
        build,
    }
}

/// Every estimator, in the order `mclab list` prints them.
pub const ESTIMATORS: &[EstimatorInfo] = &[
    entry(
        "uniform-hemisphere",
        "uniform directions on the receiver's hemisphere",
        DIRECTIONAL,
        |c, _| directional(c, Directional::UniformHemisphere),
    ),
    entry(
        "cosine-hemisphere",
        "cosine-weighted directions about the receiver normal (Malley)",
        DIRECTIONAL,
        |c, _| directional(c, Directional::CosineHemisphere),
    ),
    entry(
        "light-area",
        "uniform by area on the light, pdf_ω = pdf_A·d²/cos θ′",
        LIGHTS,
        |c, _| directional(c, Directional::LightArea),
    ),
    EstimatorInfo {
        not: Some(Exclusion {
            case: "disk",
            listed: "not disk: no solid-angle warp for disks",
            error: "no solid-angle sampler for disks; use light-area",
        }),
        ..entry(
            "light-solid-angle",
            "uniform by solid angle: the cone (sphere), spherical rectangle or triangles (polygon)",
            &["sphere", "polygon"],
            |c, _| directional(c, Directional::LightSolidAngle),
        )
    },
    entry(
        "mis-balance",
        "multi-sample MIS of cosine-hemisphere and light (solid angle, else area), balance heuristic",
        LIGHTS,
        |c, _| directional(c, Directional::Mis(Heuristic::Balance)),
    ),
    entry(
        "mis-power",
        "multi-sample MIS of cosine-hemisphere and light, power heuristic (β = 2)",
        LIGHTS,
        |c, _| directional(c, Directional::Mis(Heuristic::Power)),
    ),
    entry(
        "mis-one-sample",
        "one-sample MIS: cosine-hemisphere or light with probability 1/2, balance heuristic",
        LIGHTS,
        |c, _| directional(c, Directional::OneSample),
    ),
    entry(
        "cosine-power-lobe",
        "pdf ∝ cosⁿθ, the ideal (zero-variance) density",
        &["cosine-power"],
        |c, _| cosine_power_lobe(c),
    ),
    EstimatorInfo {
        not: NOT_EXP,
        ..entry(
            "uniform",
            "uniform on the finite domain",
            FINITE_1D,
            |c, p| line(c, Line::Uniform, p),
        )
    },
    EstimatorInfo {
        condition: Some(Condition {
            case: "power",
            words: "a > 0",
            why: "a ramp p ∝ x needs a > 0 for finite variance",
            holds: |c| matches!(c, Case::Line(Line1D::Power { a }) if *a > 0.0),
        }),
        ..entry(
            "linear",
            "a ramp: p ∝ x for power (a > 0) and square, 1 → 1/4 for step",
            &["power", "square", "step"],
            |c, p| line(c, Line::Linear, p),
        )
    },
    entry(
        "tent",
        "a tent centred on the domain (p ∝ min(x, π − x) for sine)",
        &["sine"],
        |c, p| line(c, Line::Tent, p),
    ),
    entry(
        "exponential",
        "exponential of rate 1/2 on [0, ∞)",
        &["exp"],
        |c, p| line(c, Line::Exponential, p),
    ),
    EstimatorInfo {
        not: NOT_EXP,
        params: &[&BINS],
        ..entry(
            "tabulated",
            "piecewise-constant fit of f on --param bins=K bins, f at bin midpoints",
            FINITE_1D,
            |c, p| line(c, Line::Tabulated, p),
        )
    },
    entry(
        "ideal",
        "pdf ∝ f exactly (zero variance), closed-form inverse",
        &["power", "sine", "bump", "exp", "step", "square"],
        |c, p| line(c, Line::Ideal, p),
    ),
];

/// The catalog entry of estimator `name` (the error lists the valid names).
pub fn info(name: &str) -> Result<&'static EstimatorInfo, ParamError> {
    ESTIMATORS.iter().find(|e| e.name == name).ok_or_else(|| {
        let names: Vec<&str> = ESTIMATORS.iter().map(|e| e.name).collect();
        ParamError::new(
            "--estimator",
            format!("one of: {}, all", names.join(", ")),
            format!("'{name}'"),
        )
    })
}

/// The parameters an estimator takes besides the case's.
pub fn param_names(name: &str) -> Vec<&'static str> {
    info(name)
        .map(|e| e.params.iter().map(|p| p.name()).collect())
        .unwrap_or_default()
}

/// Whether estimator `name` applies to `case`; `Err` says why not.
pub fn applicable(case: &Case, name: &str) -> Result<(), ParamError> {
    let e = info(name)?;
    if applies(e, case) {
        return Ok(());
    }
    let why = match (e.condition, e.not) {
        (Some(k), _) if k.case == case.name() => format!(" ({})", k.why),
        (_, Some(n)) if n.case == case.name() && !n.error.is_empty() => format!(" ({})", n.error),
        _ => String::new(),
    };
    Err(ParamError::new(
        "--estimator",
        format!(
            "an estimator applicable to case {}: one of {}{why}",
            case.name(),
            applicable_names(case).join(", ")
        ),
        format!("'{name}'"),
    ))
}

fn applies(e: &EstimatorInfo, case: &Case) -> bool {
    let name = case.name();
    e.cases.contains(&name)
        && match e.condition {
            Some(k) if k.case == name => (k.holds)(case),
            _ => true,
        }
}

/// Whether estimator `name` applies to `case`.
pub fn is_applicable(case: &Case, name: &str) -> bool {
    info(name).is_ok_and(|e| applies(e, case))
}

/// Every estimator applicable to `case`, in catalog order.
pub fn applicable_names(case: &Case) -> Vec<&'static str> {
    ESTIMATORS
        .iter()
        .filter(|e| applies(e, case))
        .map(|e| e.name)
        .collect()
}

/// Builds estimator `name` on `case` (`params` supplies `bins` for `tabulated`).
pub fn build(case: &Case, name: &str, params: &Params) -> Result<Box<dyn Estimator>, ParamError> {
    applicable(case, name)?;
    (info(name)?.build)(case, params)
}

/// A directional estimator of the light cases, `sky` and `cosine-power`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Directional {
    /// Uniform directions on the receiver's hemisphere.
    UniformHemisphere,
    /// Cosine-weighted directions about the receiver normal.
    CosineHemisphere,
    /// Uniform by area on the light.
    LightArea,
    /// Uniform by solid angle over the light.
    LightSolidAngle,
    /// Multi-sample MIS of cosine-hemisphere and the light technique.
    Mis(Heuristic),
    /// One-sample MIS of cosine-hemisphere and the light technique.
    OneSample,
}

/// Estimator `kind` on a directional `case`, with the case's own techniques.
fn directional(case: &Case, kind: Directional) -> Result<Box<dyn Estimator>, ParamError> {
    match case {
        Case::Disk(c) => light_estimator(c.clone(), kind, || Technique::disk_area(c), || Ok(None)),
        Case::Sphere(c) => light_estimator(
            c.clone(),
            kind,
            || Technique::sphere_area(c),
            || Technique::sphere_cone(c).map(Some),
        ),
        Case::Polygon(c) => light_estimator(
            c.clone(),
            kind,
            || Technique::polygon_area(c),
            || polygon_solid_angle(c).map(Some),
        ),
        Case::Sky(c) => light_estimator(c.clone(), kind, unreachable_light, || Ok(None)),
        Case::CosinePower(c) => {
            light_estimator(LobeTarget(*c), kind, unreachable_light, || Ok(None))
        }
        Case::Line(_) => Err(ParamError::new(
            "--estimator",
            "a directional case",
            case.name(),
        )),
    }
}

/// The ideal lobe of `cosine-power`.
fn cosine_power_lobe(case: &Case) -> Result<Box<dyn Estimator>, ParamError> {
    match case {
        Case::CosinePower(c) => {
            let lobe = CosinePowerLobe::local(c.exponent()).map_err(pre)?;
            Ok(Box::new(Single::new(LobeTarget(*c), Technique::Lobe(lobe))))
        }
        _ => Err(ParamError::new(
            "--estimator",
            "case cosine-power",
            case.name(),
        )),
    }
}

/// A sampler of the 1D cases.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Line {
    /// Uniform on the domain.
    Uniform,
    /// A ramp.
    Linear,
    /// A tent centred on the domain.
    Tent,
    /// Exponential of rate 1/2.
    Exponential,
    /// A piecewise-constant fit with `bins` bins.
    Tabulated,
    /// `pdf ∝ f`.
    Ideal,
}

/// Estimator `kind` on a 1D `case`.
fn line(case: &Case, kind: Line, params: &Params) -> Result<Box<dyn Estimator>, ParamError> {
    match case {
        Case::Line(l) => Ok(Box::new(LineEstimator::new(
            *l,
            line_sampler(l, kind, params)?,
        ))),
        _ => Err(ParamError::new("--estimator", "a 1D case", case.name())),
    }
}

/// A constructor's error with its parameter named as on the command line.
fn pre(e: ParamError) -> ParamError {
    e.within("--param ")
}

/// The solid-angle technique of a polygon light. Its spherical polygons are seen from the
/// origin, which must lie off the polygon's plane (the test the spherical triangle and
/// rectangle make of their reference point, relative `10⁻¹²`); every error it can give is
/// about the polygon's `vertices`.
fn polygon_solid_angle(c: &crate::case::PolygonLight) -> Result<Technique, ParamError> {
    let vertices = |e: ParamError| ParamError {
        name: "vertices".into(),
        ..e
    };
    let v0 = c.vertices()[0];
    if c.normal().dot(v0).abs() <= 1e-12 * v0.length() {
        return Err(ParamError::new(
            "vertices",
            "a polygon whose plane misses the origin (solid-angle sampling sees it edge-on)",
            "a polygon in a plane through the origin",
        ));
    }
    Technique::polygon_solid_angle(c).map_err(vertices)
}

fn unreachable_light() -> Result<Technique, ParamError> {
    Err(ParamError::new("--estimator", "a light case", "no light"))
}

/// The light-case estimators: `area` builds the area technique, `solid` is the solid-angle
/// technique where one exists (MIS uses it in preference to area sampling).
fn light_estimator<C: LightCase + Clone + Send + Sync + 'static>(
    light: C,
    kind: Directional,
    area: impl Fn() -> Result<Technique, ParamError>,
    solid: impl Fn() -> Result<Option<Technique>, ParamError>,
) -> Result<Box<dyn Estimator>, ParamError> {
    let n = light.receiver_normal();
    let light_technique = || -> Result<Technique, ParamError> {
        match solid().map_err(pre)? {
            Some(t) => Ok(t),
            None => area().map_err(pre),
        }
    };
    Ok(match kind {
        Directional::UniformHemisphere => {
            Box::new(Single::new(light, Technique::uniform_hemisphere(n)))
        }
        Directional::CosineHemisphere => {
            Box::new(Single::new(light, Technique::cosine_hemisphere(n)))
        }
        Directional::LightArea => Box::new(Single::new(light, area().map_err(pre)?)),
        Directional::LightSolidAngle => Box::new(Single::new(
            light,
            solid().map_err(pre)?.ok_or_else(|| {
                ParamError::new("--estimator", "a sphere or polygon", "light-solid-angle")
            })?,
        )),
        Directional::Mis(h) => {
            let b = light_technique()?;
            Box::new(MultiSample::new(
                light,
                Technique::cosine_hemisphere(n),
                b,
                h,
            ))
        }
        Directional::OneSample => {
            let b = light_technique()?;
            Box::new(OneSample::new(light, Technique::cosine_hemisphere(n), b))
        }
    })
}

/// The 1D sampler `kind` for `case` (documented in [`ESTIMATORS`]).
fn line_sampler(case: &Line1D, kind: Line, params: &Params) -> Result<Sampler1D, ParamError> {
    let (lo, hi) = case.domain();
    Ok(match kind {
        Line::Uniform => Sampler1D::Uniform { lo, width: hi - lo },
        Line::Linear => match case {
            Line1D::Step => Sampler1D::Linear(Linear::new(1.0, 0.25)?, 1.0),
            _ => Sampler1D::Linear(Linear::new(0.0, 1.0)?, hi - lo),
        },
        Line::Tent => Sampler1D::Tent(Tent::new(0.5 * PI)?, 0.5 * PI),
        Line::Exponential => Sampler1D::Exponential(TruncatedExponential::new(0.5, f64::INFINITY)?),
        Line::Tabulated => {
            let k = BINS.get(params)? as usize;
            Sampler1D::Tabulated(LineEstimator::tabulated_fit(case, k).map_err(pre)?)
        }
        Line::Ideal => match *case {
            Line1D::Power { a } => Sampler1D::PowerIdeal(a),
            Line1D::Square => Sampler1D::SquareIdeal,
            Line1D::Sine => Sampler1D::SineIdeal,
            Line1D::Exp => Sampler1D::Exponential(TruncatedExponential::new(1.0, f64::INFINITY)?),
            Line1D::Step => Sampler1D::Tabulated(Tabulated1D::new(&[1.0, 0.25], 0.0, 1.0)?),
            Line1D::Bump { sigma } => Sampler1D::BumpIdeal(
                sigma,
                statrs::function::erf::erf(1.0 / (2.0 * std::f64::consts::SQRT_2 * sigma)),
                case.exact(),
            ),
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::catalog::cases::{CASES, build as build_case};

    #[test]
    fn every_named_case_exists_and_every_applicable_pair_builds() {
        for e in ESTIMATORS {
            let named = e.cases.iter().chain(e.condition.iter().map(|k| &k.case));
            for c in named.chain(e.not.iter().map(|n| &n.case)) {
                assert!(CASES.iter().any(|k| k.name == *c), "{}: case {c}", e.name);
            }
        }
        for c in CASES {
            let case = build_case(c.name, &Params::default()).unwrap();
            for name in applicable_names(&case) {
                build(&case, name, &Params::default())
                    .unwrap_or_else(|err| panic!("{name} on {}: {err}", c.name));
            }
        }
    }
}
