//! The estimator catalog: every estimator by its command-line name, which cases it applies
//! to, and how it is built from the sampler library.

use super::cases::Case;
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

/// An estimator's entry in the catalog.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct EstimatorInfo {
    /// Command-line name.
    pub name: &'static str,
    /// One line.
    pub summary: &'static str,
    /// Cases it applies to, in words (`mclab list`).
    pub cases: &'static str,
}

/// The default number of bins of `tabulated`.
pub const DEFAULT_BINS: usize = 16;
/// The largest number of bins of `tabulated`.
pub const MAX_BINS: usize = 1 << 20;

/// Every estimator, in the order `mclab list` prints them.
pub const ESTIMATORS: &[EstimatorInfo] = &[
    EstimatorInfo {
        name: "uniform-hemisphere",
        summary: "uniform directions on the receiver's hemisphere",
        cases: "disk, sphere, polygon, sky, cosine-power",
    },
    EstimatorInfo {
        name: "cosine-hemisphere",
        summary: "cosine-weighted directions about the receiver normal (Malley)",
        cases: "disk, sphere, polygon, sky, cosine-power",
    },
    EstimatorInfo {
        name: "light-area",
        summary: "uniform by area on the light, pdf_ω = pdf_A·d²/cos θ′",
        cases: "disk, sphere, polygon",
    },
    EstimatorInfo {
        name: "light-solid-angle",
        summary: "uniform by solid angle: the cone (sphere), spherical rectangle or triangles (polygon)",
        cases: "sphere, polygon (not disk: no solid-angle warp for disks)",
    },
    EstimatorInfo {
        name: "mis-balance",
        summary: "multi-sample MIS of cosine-hemisphere and light (solid angle, else area), balance heuristic",
        cases: "disk, sphere, polygon",
    },
    EstimatorInfo {
        name: "mis-power",
        summary: "multi-sample MIS of cosine-hemisphere and light, power heuristic (β = 2)",
        cases: "disk, sphere, polygon",
    },
    EstimatorInfo {
        name: "mis-one-sample",
        summary: "one-sample MIS: cosine-hemisphere or light with probability 1/2, balance heuristic",
        cases: "disk, sphere, polygon",
    },
    EstimatorInfo {
        name: "cosine-power-lobe",
        summary: "pdf ∝ cosⁿθ, the ideal (zero-variance) density",
        cases: "cosine-power",
    },
    EstimatorInfo {
        name: "uniform",
        summary: "uniform on the finite domain",
        cases: "power, sine, bump, step, square (not exp: infinite domain)",
    },
    EstimatorInfo {
        name: "linear",
        summary: "a ramp: p ∝ x for power (a > 0) and square, 1 → 1/4 for step",
        cases: "power (a > 0), square, step",
    },
    EstimatorInfo {
        name: "tent",
        summary: "a tent centred on the domain (p ∝ min(x, π − x) for sine)",
        cases: "sine",
    },
    EstimatorInfo {
        name: "exponential",
        summary: "exponential of rate 1/2 on [0, ∞)",
        cases: "exp",
    },
    EstimatorInfo {
        name: "tabulated",
        summary: "piecewise-constant fit of f, --param bins=K (default 16), f at bin midpoints",
        cases: "power, sine, bump, step, square (not exp: infinite domain)",
    },
    EstimatorInfo {
        name: "ideal",
        summary: "pdf ∝ f exactly (zero variance), closed-form inverse",
        cases: "power, sine, bump, exp, step, square",
    },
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
pub fn param_names(name: &str) -> &'static [&'static str] {
    if name == "tabulated" { &["bins"] } else { &[] }
}

/// Whether estimator `name` applies to `case`; `Err` says why not.
pub fn applicable(case: &Case, name: &str) -> Result<(), ParamError> {
    info(name)?;
    if is_applicable(case, name) {
        return Ok(());
    }
    let why = match (name, case) {
        ("light-solid-angle", Case::Disk(_)) => {
            " (no solid-angle sampler for disks; use light-area)".to_string()
        }
        ("linear", Case::Line(Line1D::Power { .. })) => {
            " (a ramp p ∝ x needs a > 0 for finite variance)".to_string()
        }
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

/// Whether estimator `name` applies to `case`.
pub fn is_applicable(case: &Case, name: &str) -> bool {
    let light = matches!(case, Case::Disk(_) | Case::Sphere(_) | Case::Polygon(_));
    match name {
        "uniform-hemisphere" | "cosine-hemisphere" => !matches!(case, Case::Line(_)),
        "light-area" | "mis-balance" | "mis-power" | "mis-one-sample" => light,
        "light-solid-angle" => matches!(case, Case::Sphere(_) | Case::Polygon(_)),
        "cosine-power-lobe" => matches!(case, Case::CosinePower(_)),
        "uniform" | "tabulated" => {
            matches!(case, Case::Line(l) if !matches!(l, Line1D::Exp))
        }
        "linear" => {
            matches!(
                case,
                Case::Line(Line1D::Square | Line1D::Step) | Case::Line(Line1D::Power { a: _ })
            ) && !matches!(case, Case::Line(Line1D::Power { a }) if *a <= 0.0)
        }
        "tent" => matches!(case, Case::Line(Line1D::Sine)),
        "exponential" => matches!(case, Case::Line(Line1D::Exp)),
        "ideal" => matches!(case, Case::Line(_)),
        _ => false,
    }
}

/// Every estimator applicable to `case`, in catalog order.
pub fn applicable_names(case: &Case) -> Vec<&'static str> {
    ESTIMATORS
        .iter()
        .map(|e| e.name)
        .filter(|n| is_applicable(case, n))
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
            || Technique::polygon_solid_angle(c).map(Some),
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
            let k = params.f64_or("bins", DEFAULT_BINS as f64)?;
            if !(k.fract() == 0.0 && (1.0..=MAX_BINS as f64).contains(&k)) {
                return Err(ParamError::new(
                    "--param bins",
                    format!("an integer in [1, {MAX_BINS}]"),
                    k,
                ));
            }
            Sampler1D::Tabulated(LineEstimator::tabulated_fit(case, k as usize).map_err(pre)?)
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
