//! The case catalog: every analytic case by its command-line name, one table entry each
//! ([`CASES`]) with its parameters (typed defaults and ranges) and its builder.

use super::param::{Bound, Listed, Param, Range};
use crate::case::{CosinePower, DiskLight, Line1D, PolygonLight, Sky, SphereLight};
use crate::error::ParamError;
use crate::params::Params;
use glam::DVec3;

/// A case's entry in the catalog: its name, its parameters (typed defaults and ranges) and
/// its builder.
#[derive(Debug, Clone, Copy)]
pub struct CaseInfo {
    /// Command-line name.
    pub name: &'static str,
    /// One line.
    pub summary: &'static str,
    /// Parameters, in the order `mclab list` prints them.
    pub params: &'static [&'static dyn Listed],
    /// Builds the case from `--param` values (errors name the parameter as `--param key`).
    pub build: fn(&Params) -> Result<Case, ParamError>,
}

const RADIANCE: Param<f64> = Param::new(
    "radiance",
    1.0,
    Range::closed(0.0, crate::case::MAX_RADIANCE),
);
const RECEIVER: Param<DVec3> = Param::new("receiver_normal", DVec3::Z, Range::Direction);
const LIGHT_CENTER: Param<DVec3> = Param::new("center", DVec3::new(0.0, 0.0, 2.0), Range::Vector);
const DISK_NORMAL: Param<DVec3> =
    Param::new("normal", DVec3::NEG_Z, Range::Direction).also("the emitting side");
const DISK_RADIUS: Param<f64> = Param::new("radius", 0.5, Range::POSITIVE).also(
    "at least 5e-10 of |center| (warp::MIN_RELATIVE_WIDTH); any placement against the horizon",
);
const SPHERE_CENTER: Param<DVec3> =
    Param::new("center", DVec3::new(0.0, 0.0, 2.0), Range::Vector).also("|center| > radius");
/// A sphere's radius: positive, and small and large enough that `1/(4π r²)` is a finite,
/// positive normal number.
const SPHERE_RADIUS: Param<f64> = Param::new(
    "radius",
    0.5,
    Range::Magnitude {
        min: 1e-150,
        max: 1e150,
    },
)
.also("and at least 5e-10 of |center| (warp::MIN_RELATIVE_WIDTH)");
/// Default polygon: a unit square at height 2 facing the origin.
const POLYGON: Param<&'static [DVec3]> = Param::<&'static [DVec3]>::new(
    "vertices",
    &[
        DVec3::new(-0.5, -0.5, 2.0),
        DVec3::new(-0.5, 0.5, 2.0),
        DVec3::new(0.5, 0.5, 2.0),
        DVec3::new(0.5, -0.5, 2.0),
    ],
    Range::List,
)
.also("x,y,z;... a planar simple polygon; emits on the side its counter-clockwise winding faces");
/// The lobe exponent of `cosine-power`: the range of its ideal estimator's lobe, so that
/// every estimator of the case accepts every exponent the case does.
const COSINE_EXPONENT: Param<f64> = Param::new(
    "exponent",
    1.0,
    Range::closed(0.0, crate::warp::lobe::MAX_EXPONENT),
);
const POWER_A: Param<f64> = Param::new(
    "a",
    1.0,
    Range::Number {
        lo: Bound::Open(-1.0),
        hi: Bound::None,
    },
)
.also("uniform variance infinite for a <= -1/2")
.why(" (the integral diverges otherwise)");
const SIGMA: Param<f64> = Param::new("sigma", 0.1, Range::POSITIVE);

/// Every case, in the order `mclab list` prints them.
pub const CASES: &[CaseInfo] = &[
    CaseInfo {
        name: "disk",
        summary: "irradiance from a one-sided disk light, any placement (Howell B-12/B-13/B-14, Lambert's contour where the horizon cuts it)",
        params: &[
            &LIGHT_CENTER,
            &DISK_NORMAL,
            &DISK_RADIUS,
            &RADIANCE,
            &RECEIVER,
        ],
        build: |p| {
            let (c, n, r) = (
                LIGHT_CENTER.get(p)?,
                DISK_NORMAL.get(p)?,
                DISK_RADIUS.get(p)?,
            );
            let (l, m) = (RADIANCE.get(p)?, RECEIVER.get(p)?);
            Ok(Case::Disk(DiskLight::new(c, n, r, l, m).map_err(pre)?))
        },
    },
    CaseInfo {
        name: "sphere",
        summary: "irradiance from a sphere light, any position (Howell B-39/B-43)",
        params: &[&SPHERE_CENTER, &SPHERE_RADIUS, &RADIANCE, &RECEIVER],
        build: |p| {
            let (c, r) = (SPHERE_CENTER.get(p)?, SPHERE_RADIUS.get(p)?);
            let (l, m) = (RADIANCE.get(p)?, RECEIVER.get(p)?);
            Ok(Case::Sphere(SphereLight::new(c, r, l, m).map_err(pre)?))
        },
    },
    CaseInfo {
        name: "polygon",
        summary: "irradiance from a planar polygon light, clipped to the horizon (Lambert)",
        params: &[&POLYGON, &RADIANCE, &RECEIVER],
        build: |p| {
            let v = POLYGON.get(p)?;
            let (l, m) = (RADIANCE.get(p)?, RECEIVER.get(p)?);
            Ok(Case::Polygon(PolygonLight::new(v, l, m).map_err(pre)?))
        },
    },
    CaseInfo {
        name: "sky",
        summary: "irradiance from a uniform sky: E = πL",
        params: &[&RADIANCE, &RECEIVER],
        build: |p| {
            let (l, m) = (RADIANCE.get(p)?, RECEIVER.get(p)?);
            Ok(Case::Sky(Sky::new(l, m).map_err(pre)?))
        },
    },
    CaseInfo {
        name: "cosine-power",
        summary: "∫ cosⁿθ dω over the hemisphere = 2π/(n+1)",
        params: &[&COSINE_EXPONENT],
        build: |p| {
            let n = COSINE_EXPONENT.get(p)?;
            Ok(Case::CosinePower(CosinePower::new(n).map_err(pre)?))
        },
    },
    CaseInfo {
        name: "power",
        summary: "∫₀¹ xᵃ dx = 1/(a+1)",
        params: &[&POWER_A],
        build: |p| Ok(Case::Line(Line1D::power(POWER_A.get(p)?).map_err(pre)?)),
    },
    CaseInfo {
        name: "sine",
        summary: "∫₀^π sin x dx = 2",
        params: &[],
        build: |_| Ok(Case::Line(Line1D::Sine)),
    },
    CaseInfo {
        name: "bump",
        summary: "a Gaussian bump on [0, 1] centred at 1/2: σ√(2π)·erf(1/(2√2σ))",
        params: &[&SIGMA],
        build: |p| Ok(Case::Line(Line1D::bump(SIGMA.get(p)?).map_err(pre)?)),
    },
    CaseInfo {
        name: "exp",
        summary: "∫₀^∞ e⁻ˣ dx = 1",
        params: &[],
        build: |_| Ok(Case::Line(Line1D::Exp)),
    },
    CaseInfo {
        name: "step",
        summary: "1 on [0, 1/2), 1/4 on [1/2, 1]: 5/8",
        params: &[],
        build: |_| Ok(Case::Line(Line1D::Step)),
    },
    CaseInfo {
        name: "square",
        summary: "∫₀² x² dx = 8/3",
        params: &[],
        build: |_| Ok(Case::Line(Line1D::Square)),
    },
];

/// A constructor's error with its parameter named as on the command line.
fn pre(e: ParamError) -> ParamError {
    e.within("--param ")
}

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
        .map(|i| i.params.iter().map(|p| p.name()).collect())
        .unwrap_or_default()
}

/// Builds case `name` from `params` (unknown keys are left to the caller, since estimators
/// take parameters too). Errors name the parameter as `--param key`.
pub fn build(name: &str, params: &Params) -> Result<Case, ParamError> {
    (info(name)?.build)(params)
}
