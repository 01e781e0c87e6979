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
}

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
) -> EstimatorInfo {
    EstimatorInfo {
        name,
        summary,
        cases,
        condition: None,
        not: None,
        params: &[],
    }
}

/// Every estimator, in the order `mclab list` prints them.
pub const ESTIMATORS: &[EstimatorInfo] = &[
    entry(
        "uniform-hemisphere",
        "uniform directions on the receiver's hemisphere",
        DIRECTIONAL,
    ),
    entry(
        "cosine-hemisphere",
        "cosine-weighted directions about the receiver normal (Malley)",
        DIRECTIONAL,
    ),
    entry(
        "light-area",
        "uniform by area on the light, pdf_ω = pdf_A·d²/cos θ′",
        LIGHTS,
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
        )
    },
    entry(
        "mis-balance",
        "multi-sample MIS of cosine-hemisphere and light (solid angle, else area), balance heuristic",
        LIGHTS,
    ),
    entry(
        "mis-power",
        "multi-sample MIS of cosine-hemisphere and light, power heuristic (β = 2)",
        LIGHTS,
    ),
    entry(
        "mis-one-sample",
        "one-sample MIS: cosine-hemisphere or light with probability 1/2, balance heuristic",
        LIGHTS,
    ),
    entry(
        "cosine-power-lobe",
        "pdf ∝ cosⁿθ, the ideal (zero-variance) density",
        &["cosine-power"],
    ),
    EstimatorInfo {
        not: NOT_EXP,
        ..entry("uniform", "uniform on the finite domain", FINITE_1D)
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
        )
    },
    entry(
        "tent",
        "a tent centred on the domain (p ∝ min(x, π − x) for sine)",
        &["sine"],
    ),
    entry("exponential", "exponential of rate 1/2 on [0, ∞)", &["exp"]),
    EstimatorInfo {
        not: NOT_EXP,
        params: &[&BINS],
        ..entry(
            "tabulated",
            "piecewise-constant fit of f, --param bins=K (default 16), f at bin midpoints",
            FINITE_1D,
        )
    },
    entry(
        "ideal",
        "pdf ∝ f exactly (zero variance), closed-form inverse",
        &["power", "sine", "bump", "exp", "step", "square"],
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
    let pre = |e: ParamError| e.within("--param ");
    Ok(match case {
        Case::Disk(c) => light_estimator(c.clone(), name, || Technique::disk_area(c), || Ok(None))?,
        Case::Sphere(c) => light_estimator(
            c.clone(),
            name,
            || Technique::sphere_area(c),
            || Technique::sphere_cone(c).map(Some),
        )?,
        Case::Polygon(c) => light_estimator(
            c.clone(),
            name,
            || Technique::polygon_area(c),
            || polygon_solid_angle(c).map(Some),
        )?,
        Case::Sky(c) => light_estimator(c.clone(), name, unreachable_light, || Ok(None))?,
        Case::CosinePower(c) => {
            let t = LobeTarget(*c);
            if name == "cosine-power-lobe" {
                let lobe = CosinePowerLobe::local(c.exponent()).map_err(pre)?;
                Box::new(Single::new(t, Technique::Lobe(lobe)))
            } else {
                light_estimator(t, name, unreachable_light, || Ok(None))?
            }
        }
        Case::Line(l) => Box::new(LineEstimator::new(*l, line_sampler(l, name, params)?)),
    })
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
    name: &str,
    area: impl Fn() -> Result<Technique, ParamError>,
    solid: impl Fn() -> Result<Option<Technique>, ParamError>,
) -> Result<Box<dyn Estimator>, ParamError> {
    let pre = |e: ParamError| e.within("--param ");
    let n = light.receiver_normal();
    let light_technique = || -> Result<Technique, ParamError> {
        match solid().map_err(pre)? {
            Some(t) => Ok(t),
            None => area().map_err(pre),
        }
    };
    Ok(match name {
        "uniform-hemisphere" => Box::new(Single::new(light, Technique::uniform_hemisphere(n))),
        "cosine-hemisphere" => Box::new(Single::new(light, Technique::cosine_hemisphere(n))),
        "light-area" => Box::new(Single::new(light, area().map_err(pre)?)),
        "light-solid-angle" => Box::new(Single::new(
            light,
            solid()
                .map_err(pre)?
                .ok_or_else(|| ParamError::new("--estimator", "a sphere or polygon", name))?,
        )),
        "mis-balance" | "mis-power" => {
            let h = if name == "mis-balance" {
                Heuristic::Balance
            } else {
                Heuristic::Power
            };
            let b = light_technique()?;
            Box::new(MultiSample::new(
                light,
                Technique::cosine_hemisphere(n),
                b,
                h,
            ))
        }
        "mis-one-sample" => {
            let b = light_technique()?;
            Box::new(OneSample::new(light, Technique::cosine_hemisphere(n), b))
        }
        _ => return Err(ParamError::new("--estimator", "a light estimator", name)),
    })
}

/// The 1D sampler of estimator `name` for `case` (documented in [`ESTIMATORS`]).
fn line_sampler(case: &Line1D, name: &str, params: &Params) -> Result<Sampler1D, ParamError> {
    let pre = |e: ParamError| e.within("--param ");
    let (lo, hi) = case.domain();
    Ok(match name {
        "uniform" => Sampler1D::Uniform { lo, width: hi - lo },
        "linear" => match case {
            Line1D::Step => Sampler1D::Linear(Linear::new(1.0, 0.25)?, 1.0),
            _ => Sampler1D::Linear(Linear::new(0.0, 1.0)?, hi - lo),
        },
        "tent" => Sampler1D::Tent(Tent::new(0.5 * PI)?, 0.5 * PI),
        "exponential" => Sampler1D::Exponential(TruncatedExponential::new(0.5, f64::INFINITY)?),
        "tabulated" => {
            let k = BINS.get(params)? as usize;
            Sampler1D::Tabulated(LineEstimator::tabulated_fit(case, k).map_err(pre)?)
        }
        "ideal" => match *case {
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
        _ => return Err(ParamError::new("--estimator", "a 1D estimator", name)),
    })
}
