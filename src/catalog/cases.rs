//! The case catalog: every analytic case by its command-line name, with its parameters.

use super::warps::ParamSpec;
use crate::case::{CosinePower, DiskLight, Line1D, PolygonLight, Sky, SphereLight};
use crate::error::ParamError;
use crate::params::Params;
use glam::DVec3;

/// A case's entry in the catalog.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct CaseInfo {
    /// Command-line name.
    pub name: &'static str,
    /// One line.
    pub summary: &'static str,
    /// Parameters.
    pub params: &'static [ParamSpec],
}

const fn p(name: &'static str, default: &'static str, allowed: &'static str) -> ParamSpec {
    ParamSpec {
        name,
        default,
        allowed,
    }
}

const RADIANCE: ParamSpec = p("radiance", "1", "finite and >= 0");
const RECEIVER: ParamSpec = p("receiver_normal", "0,0,1", "a non-zero vector");

/// Default polygon: a unit square at height 2 facing the origin.
pub const DEFAULT_POLYGON: &str = "-0.5,-0.5,2;-0.5,0.5,2;0.5,0.5,2;0.5,-0.5,2";

/// Every case, in the order `mclab list` prints them.
pub const CASES: &[CaseInfo] = &[
    CaseInfo {
        name: "disk",
        summary: "irradiance from a one-sided disk light (Howell B-12/B-13/B-14, light vector)",
        params: &[
            p("center", "0,0,2", "a finite vector"),
            p("normal", "0,0,-1", "a non-zero vector (the emitting side)"),
            p(
                "radius",
                "0.5",
                "finite and > 0; the disk wholly above the horizon unless coaxial",
            ),
            RADIANCE,
            RECEIVER,
        ],
    },
    CaseInfo {
        name: "sphere",
        summary: "irradiance from a sphere light, any position (Howell B-39/B-43)",
        params: &[
            p("center", "0,0,2", "a finite vector, |center| > radius"),
            p("radius", "0.5", "finite and > 0"),
            RADIANCE,
            RECEIVER,
        ],
    },
    CaseInfo {
        name: "polygon",
        summary: "irradiance from a planar polygon light, clipped to the horizon (Lambert)",
        params: &[
            p(
                "vertices",
                DEFAULT_POLYGON,
                "x,y,z;... a planar simple polygon; emits on the side its counter-clockwise winding faces",
            ),
            RADIANCE,
            RECEIVER,
        ],
    },
    CaseInfo {
        name: "sky",
        summary: "irradiance from a uniform sky: E = πL",
        params: &[RADIANCE, RECEIVER],
    },
    CaseInfo {
        name: "cosine-power",
        summary: "∫ cosⁿθ dω over the hemisphere = 2π/(n+1)",
        params: &[p("exponent", "1", "finite and >= 0")],
    },
    CaseInfo {
        name: "power",
        summary: "∫₀¹ xᵃ dx = 1/(a+1)",
        params: &[p(
            "a",
            "1",
            "finite and > -1 (uniform variance infinite for a <= -1/2)",
        )],
    },
    CaseInfo {
        name: "sine",
        summary: "∫₀^π sin x dx = 2",
        params: &[],
    },
    CaseInfo {
        name: "bump",
        summary: "a Gaussian bump on [0, 1] centred at 1/2: σ√(2π)·erf(1/(2√2σ))",
        params: &[p("sigma", "0.1", "finite and > 0")],
    },
    CaseInfo {
        name: "exp",
        summary: "∫₀^∞ e⁻ˣ dx = 1",
        params: &[],
    },
    CaseInfo {
        name: "step",
        summary: "1 on [0, 1/2), 1/4 on [1/2, 1]: 5/8",
        params: &[],
    },
    CaseInfo {
        name: "square",
        summary: "∫₀² x² dx = 8/3",
        params: &[],
    },
];

/// A built case.
#[derive(Debug, Clone)]
pub enum Case {
    /// `disk`.
    Disk(DiskLight),
    /// `sphere`.
    Sphere(SphereLight),
    /// `polygon`.
    Polygon(PolygonLight),
    /// `sky`.
    Sky(Sky),
    /// `cosine-power`.
    CosinePower(CosinePower),
    /// The 1D cases.
    Line(Line1D),
}

impl Case {
    /// The exact value (irradiance `E` for the light cases).
    pub fn exact(&self) -> f64 {
        match self {
            Case::Disk(c) => c.exact_irradiance(),
            Case::Sphere(c) => c.exact_irradiance(),
            Case::Polygon(c) => c.exact_irradiance(),
            Case::Sky(c) => c.exact_irradiance(),
            Case::CosinePower(c) => c.exact(),
            Case::Line(c) => c.exact(),
        }
    }

    /// The command-line name.
    pub fn name(&self) -> &'static str {
        match self {
            Case::Disk(_) => "disk",
            Case::Sphere(_) => "sphere",
            Case::Polygon(_) => "polygon",
            Case::Sky(_) => "sky",
            Case::CosinePower(_) => "cosine-power",
            Case::Line(c) => c.name(),
        }
    }
}

/// The catalog entry of case `name` (the error lists the valid names).
pub fn info(name: &str) -> Result<&'static CaseInfo, ParamError> {
    CASES.iter().find(|c| c.name == name).ok_or_else(|| {
        let names: Vec<&str> = CASES.iter().map(|c| c.name).collect();
        ParamError::new(
            "CASE",
            format!("one of: {}", names.join(", ")),
            format!("'{name}'"),
        )
    })
}

/// The names of case `name`'s parameters.
pub fn param_names(name: &str) -> Vec<&'static str> {
    info(name)
        .map(|i| i.params.iter().map(|p| p.name).collect())
        .unwrap_or_default()
}

/// Builds case `name` from `params` (unknown keys are left to the caller, since estimators
/// take parameters too). Errors name the parameter as `--param key`.
pub fn build(name: &str, params: &Params) -> Result<Case, ParamError> {
    info(name)?;
    let pre = |e: ParamError| e.within("--param ");
    let radiance = params.f64_or("radiance", 1.0)?;
    let n = params.vec3_or("receiver_normal", DVec3::Z)?;
    let z2 = DVec3::new(0.0, 0.0, 2.0);
    Ok(match name {
        "disk" => Case::Disk(
            DiskLight::new(
                params.vec3_or("center", z2)?,
                params.vec3_or("normal", -DVec3::Z)?,
                params.f64_or("radius", 0.5)?,
                radiance,
                n,
            )
            .map_err(pre)?,
        ),
        "sphere" => Case::Sphere(
            SphereLight::new(
                params.vec3_or("center", z2)?,
                params.f64_or("radius", 0.5)?,
                radiance,
                n,
            )
            .map_err(pre)?,
        ),
        "polygon" => {
            let default: Vec<DVec3> = DEFAULT_POLYGON
                .split(';')
                .map(|s| crate::params::parse_vec3("vertices", s))
                .collect::<Result<_, _>>()?;
            Case::Polygon(
                PolygonLight::new(params.vertices_or("vertices", &default)?, radiance, n)
                    .map_err(pre)?,
            )
        }
        "sky" => Case::Sky(Sky::new(radiance, n).map_err(pre)?),
        "cosine-power" => {
            Case::CosinePower(CosinePower::new(params.f64_or("exponent", 1.0)?).map_err(pre)?)
        }
        "power" => Case::Line(Line1D::power(params.f64_or("a", 1.0)?).map_err(pre)?),
        "bump" => Case::Line(Line1D::bump(params.f64_or("sigma", 0.1)?).map_err(pre)?),
        other => Case::Line(Line1D::from_name(other)?),
    })
}
