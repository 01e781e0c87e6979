//! Every warp by its command-line name: parameters with defaults and valid ranges, a
//! builder from `--param` values, and a type-erased [`DynWarp`] the command line and the
//! chi-square suite use.

use super::chart::Chart;
use crate::error::ParamError;
use crate::math::{Frame, ONE_MINUS_EPSILON};
use crate::params::Params;
use crate::warp::{self, Measure, Warp};
use glam::{DVec2, DVec3};

/// What a warp's samples are.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Output {
    /// Unit directions (`x,y,z`), density in solid angle.
    Direction,
    /// Points on a surface in 3D (`x,y,z`), density in area.
    Point3,
    /// Points in the plane (`x,y`), density in area.
    Plane,
    /// Points on the line (`x`), density in length.
    Line,
    /// Indices (`x`), a pmf.
    Discrete,
}

impl Output {
    /// The CSV header of `mclab sample` (contract).
    pub fn csv_header(self) -> &'static str {
        match self {
            Output::Direction | Output::Point3 => "u0,u1,x,y,z,pdf",
            Output::Plane => "u0,u1,x,y,pdf",
            Output::Line | Output::Discrete => "u0,x,pdf",
        }
    }

    /// Dimensions of `u`.
    pub fn u_dims(self) -> usize {
        match self {
            Output::Line | Output::Discrete => 1,
            _ => 2,
        }
    }
}

/// One parameter of a warp.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct ParamSpec {
    /// Name, as given to `--param`.
    pub name: &'static str,
    /// Default value, as text.
    pub default: &'static str,
    /// Valid range, in words.
    pub allowed: &'static str,
}

/// A warp's entry in the catalog.
#[derive(Debug, Clone, Copy)]
pub struct WarpInfo {
    /// Command-line name.
    pub name: &'static str,
    /// One line.
    pub summary: &'static str,
    /// Measure of the density.
    pub measure: Measure,
    /// What the samples are.
    pub output: Output,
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

const RADIUS: ParamSpec = p("radius", "1", "finite and > 0");

/// Every warp, in the order `mclab list` prints them.
pub const WARPS: &[WarpInfo] = &[
    WarpInfo {
        name: "uniform-disk-polar",
        summary: "uniform on a disk, r = R·√u0 (polar map)",
        measure: Measure::Area,
        output: Output::Plane,
        params: &[RADIUS],
    },
    WarpInfo {
        name: "uniform-disk-concentric",
        summary: "uniform on a disk, Shirley–Chiu concentric map",
        measure: Measure::Area,
        output: Output::Plane,
        params: &[RADIUS],
    },
    WarpInfo {
        name: "uniform-disk-area",
        summary: "uniform by area on a disk in 3D",
        measure: Measure::Area,
        output: Output::Point3,
        params: &[
            p("center", "0,0,0", "finite x,y,z"),
            p("normal", "0,0,1", "non-zero x,y,z"),
            RADIUS,
        ],
    },
    WarpInfo {
        name: "uniform-sphere",
        summary: "uniform directions on the sphere",
        measure: Measure::SolidAngle,
        output: Output::Direction,
        params: &[],
    },
    WarpInfo {
        name: "uniform-sphere-area",
        summary: "uniform by area on a sphere's surface",
        measure: Measure::Area,
        output: Output::Point3,
        params: &[p("center", "0,0,0", "finite x,y,z"), RADIUS],
    },
    WarpInfo {
        name: "uniform-hemisphere",
        summary: "uniform directions on the hemisphere about +z",
        measure: Measure::SolidAngle,
        output: Output::Direction,
        params: &[],
    },
    WarpInfo {
        name: "cosine-hemisphere",
        summary: "cos θ/π by Malley's method (concentric disk lifted)",
        measure: Measure::SolidAngle,
        output: Output::Direction,
        params: &[],
    },
    WarpInfo {
        name: "cosine-hemisphere-inversion",
        summary: "cos θ/π by inverting the CDF of θ",
        measure: Measure::SolidAngle,
        output: Output::Direction,
        params: &[],
    },
    WarpInfo {
        name: "cosine-power-lobe",
        summary: "(n+1)/(2π)·cosⁿθ about an axis (Phong lobe)",
        measure: Measure::SolidAngle,
        output: Output::Direction,
        params: &[
            p("exponent", "10", "in [0, 10000]"),
            p("axis", "0,0,1", "non-zero x,y,z"),
        ],
    },
    WarpInfo {
        name: "uniform-cone",
        summary: "uniform in a spherical cap about +z",
        measure: Measure::SolidAngle,
        output: Output::Direction,
        params: &[p("cos_theta_max", "0.9", "in [-1, 1 - 1e-14]")],
    },
    WarpInfo {
        name: "uniform-triangle",
        summary: "uniform by area on a triangle in 3D",
        measure: Measure::Area,
        output: Output::Point3,
        params: &[p(
            "vertices",
            "0,0,0;1,0,0;0,1,0",
            "three non-collinear points x,y,z;x,y,z;x,y,z",
        )],
    },
    WarpInfo {
        name: "uniform-rectangle",
        summary: "uniform by area on a parallelogram in 3D",
        measure: Measure::Area,
        output: Output::Point3,
        params: &[
            p("center", "0,0,0", "finite x,y,z"),
            p("edge_u", "1,0,0", "finite x,y,z"),
            p("edge_v", "0,1,0", "finite x,y,z, not parallel to edge_u"),
        ],
    },
    WarpInfo {
        name: "sphere-solid-angle",
        summary: "uniform in the cone of directions toward a sphere, seen from the origin",
        measure: Measure::SolidAngle,
        output: Output::Direction,
        params: &[
            p("center", "0,0,2", "finite x,y,z"),
            p("radius", "0.5", "finite, > 0, < |center|"),
        ],
    },
    WarpInfo {
        name: "spherical-triangle",
        summary: "uniform in solid angle over a triangle seen from the origin (Arvo 1995)",
        measure: Measure::SolidAngle,
        output: Output::Direction,
        params: &[p(
            "vertices",
            "-0.5,-0.5,1;0.5,-0.5,1;0,0.5,1",
            "three points not collinear with the origin",
        )],
    },
    WarpInfo {
        name: "spherical-rectangle",
        summary: "uniform in solid angle over a rectangle seen from the origin (Ureña et al. 2013)",
        measure: Measure::SolidAngle,
        output: Output::Direction,
        params: &[
            p(
                "center",
                "0,0,1",
                "finite x,y,z off the rectangle's plane through the origin",
            ),
            p("edge_u", "1,0,0", "finite x,y,z"),
            p("edge_v", "0,1,0", "finite x,y,z, orthogonal to edge_u"),
        ],
    },
    WarpInfo {
        name: "linear",
        summary: "density ∝ (1−x)·a + x·b on [0, 1]",
        measure: Measure::Length,
        output: Output::Line,
        params: &[p("a", "1", ">= 0"), p("b", "3", ">= 0, a + b > 0")],
    },
    WarpInfo {
        name: "tent",
        summary: "tent density on [−r, r]",
        measure: Measure::Length,
        output: Output::Line,
        params: &[RADIUS],
    },
    WarpInfo {
        name: "exponential",
        summary: "rate·e^(−rate·x), truncated to [0, x_max] (omit x_max for [0, ∞))",
        measure: Measure::Length,
        output: Output::Line,
        params: &[
            p("rate", "1", "finite and > 0"),
            p("x_max", "inf", "finite and > 0, or omitted for ∞"),
        ],
    },
    WarpInfo {
        name: "tabulated-1d",
        summary: "piecewise-constant density from a table",
        measure: Measure::Length,
        output: Output::Line,
        params: &[
            p("values", "1,2,0,4,3", "comma-separated numbers >= 0"),
            p("min", "0", "finite"),
            p("max", "1", "finite, > min"),
        ],
    },
    WarpInfo {
        name: "tabulated-2d",
        summary: "piecewise-constant density on [0,1]² from a table (marginal and conditional)",
        measure: Measure::Area,
        output: Output::Plane,
        params: &[
            p(
                "values",
                "1,2,0,4,3,1,0.5,2,2,0,1,6",
                "nu·nv numbers >= 0, row-major",
            ),
            p("nu", "4", "integer >= 1"),
            p("nv", "3", "integer >= 1"),
        ],
    },
    WarpInfo {
        name: "alias",
        summary: "discrete distribution by Walker/Vose alias table",
        measure: Measure::Counting,
        output: Output::Discrete,
        params: &[p(
            "weights",
            "1,2,3,0,4",
            "comma-separated numbers >= 0, sum > 0",
        )],
    },
];

/// The catalog entry of warp `name`; an unknown name is an error listing the valid ones.
pub fn info(name: &str) -> Result<&'static WarpInfo, ParamError> {
    WARPS.iter().find(|w| w.name == name).ok_or_else(|| {
        let names: Vec<&str> = WARPS.iter().map(|w| w.name).collect();
        ParamError::new(
            "WARP",
            format!("one of: {}", names.join(", ")),
            format!("'{name}'"),
        )
    })
}

/// A warp behind a uniform interface: points and `u` embedded in `DVec3` and `DVec2`
/// (a plane point is `(x, y, 0)`, a line point or index `(x, 0, 0)`, 1D `u` is `u.x`).
pub trait DynWarp: Send + Sync {
    /// The catalog entry.
    fn info(&self) -> &'static WarpInfo;
    /// Sample and its density.
    fn sample(&self, u: DVec2) -> (DVec3, f64);
    /// Density at `x`.
    fn pdf(&self, x: DVec3) -> f64;
    /// Inverse, where one exists.
    fn invert(&self, x: DVec3) -> Option<DVec2>;
    /// How its samples are binned for the chi-square test.
    fn chart(&self) -> Chart;
}

/// Values a warp's samples can be embedded in `DVec3` from.
pub trait Embed: Copy {
    /// Into `DVec3`.
    fn embed(self) -> DVec3;
    /// Back from `DVec3`.
    fn extract(x: DVec3) -> Self;
}
impl Embed for f64 {
    fn embed(self) -> DVec3 {
        DVec3::new(self, 0.0, 0.0)
    }
    fn extract(x: DVec3) -> Self {
        x.x
    }
}
impl Embed for DVec2 {
    fn embed(self) -> DVec3 {
        self.extend(0.0)
    }
    fn extract(x: DVec3) -> Self {
        x.truncate()
    }
}
impl Embed for DVec3 {
    fn embed(self) -> DVec3 {
        self
    }
    fn extract(x: DVec3) -> Self {
        x
    }
}
impl Embed for usize {
    fn embed(self) -> DVec3 {
        DVec3::new(self as f64, 0.0, 0.0)
    }
    fn extract(x: DVec3) -> Self {
        if x.x >= 0.0 && x.x.fract() == 0.0 {
            x.x as usize
        } else {
            usize::MAX
        }
    }
}

/// Uniform inputs embedded in `DVec2`.
pub trait EmbedU: Copy {
    /// From `DVec2`.
    fn from_u(u: DVec2) -> Self;
    /// Into `DVec2`.
    fn into_u(self) -> DVec2;
}
impl EmbedU for f64 {
    fn from_u(u: DVec2) -> Self {
        u.x
    }
    fn into_u(self) -> DVec2 {
        DVec2::new(self, 0.0)
    }
}
impl EmbedU for DVec2 {
    fn from_u(u: DVec2) -> Self {
        u
    }
    fn into_u(self) -> DVec2 {
        self
    }
}

struct Adapter<W> {
    warp: W,
    info: &'static WarpInfo,
    chart: Chart,
}

impl<W> DynWarp for Adapter<W>
where
    W: Warp + Send + Sync,
    W::U: EmbedU,
    W::X: Embed,
{
    fn info(&self) -> &'static WarpInfo {
        self.info
    }
    fn sample(&self, u: DVec2) -> (DVec3, f64) {
        let s = self.warp.sample(W::U::from_u(u));
        (s.x.embed(), s.pdf)
    }
    fn pdf(&self, x: DVec3) -> f64 {
        self.warp.pdf(W::X::extract(x))
    }
    fn invert(&self, x: DVec3) -> Option<DVec2> {
        self.warp.invert(W::X::extract(x)).map(EmbedU::into_u)
    }
    fn chart(&self) -> Chart {
        self.chart.clone()
    }
}

/// Any [`Warp`] behind the [`DynWarp`] interface, with a catalog entry and a chart: how
/// users' own warps (and the test suite's deliberately wrong ones) reach
/// [`warp_test`](super::warp_test::warp_test).
pub fn custom<W>(warp: W, info: &'static WarpInfo, chart: Chart) -> Box<dyn DynWarp>
where
    W: Warp + Send + Sync + 'static,
    W::U: EmbedU,
    W::X: Embed,
{
    Box::new(Adapter { warp, info, chart })
}

fn boxed<W>(warp: W, info: &'static WarpInfo, chart: Chart) -> Box<dyn DynWarp>
where
    W: Warp + Send + Sync + 'static,
    W::U: EmbedU,
    W::X: Embed,
{
    custom(warp, info, chart)
}

fn hemisphere_chart() -> Chart {
    Chart::Spherical {
        frame: Frame::IDENTITY,
        w_max: 1.0,
        w_split: None,
    }
}

fn square_chart(half: f64) -> Chart {
    Chart::Planar {
        origin: DVec3::ZERO,
        frame: Frame::IDENTITY,
        lo: DVec2::splat(-half),
        hi: DVec2::splat(half),
    }
}

/// A planar chart over points `pts` lying in a plane with unit normal `n`, the local x axis
/// along `x_dir`.
fn plane_chart(origin: DVec3, n: DVec3, x_dir: DVec3, pts: &[DVec3]) -> Chart {
    let x = (x_dir - n * x_dir.dot(n)).normalize();
    let frame = Frame {
        x,
        y: n.cross(x),
        z: n,
    };
    let local: Vec<DVec2> = pts
        .iter()
        .map(|p| DVec2::new((*p - origin).dot(frame.x), (*p - origin).dot(frame.y)))
        .collect();
    let lo = local
        .iter()
        .fold(DVec2::splat(f64::INFINITY), |a, b| a.min(*b));
    let hi = local
        .iter()
        .fold(DVec2::splat(f64::NEG_INFINITY), |a, b| a.max(*b));
    Chart::Planar {
        origin,
        frame,
        lo,
        hi,
    }
}

/// A spherical chart about the mean direction of `dirs` reaching the farthest of them.
fn polygon_direction_chart(dirs: &[DVec3]) -> Chart {
    let axis = dirs
        .iter()
        .map(|d| d.normalize())
        .sum::<DVec3>()
        .normalize();
    let frame = Frame::from_z(axis);
    let w_max = dirs
        .iter()
        .map(|d| crate::math::one_minus_cos_theta(frame.to_local(d.normalize())))
        .fold(0.0, f64::max);
    Chart::Spherical {
        frame,
        w_max: (w_max * (1.0 + 1e-6)).min(2.0),
        w_split: None,
    }
}

/// Builds warp `name` from `params` (unknown keys rejected).
pub fn build(name: &str, params: &Params) -> Result<Box<dyn DynWarp>, ParamError> {
    let info = info(name)?;
    let allowed: Vec<&str> = info.params.iter().map(|p| p.name).collect();
    let pre = |e: ParamError| e.within("--param ");
    let w: Box<dyn DynWarp> = match name {
        "uniform-disk-polar" => {
            let r = params.f64_or("radius", 1.0)?;
            boxed(
                warp::disk::UniformDiskPolar::new(r).map_err(pre)?,
                info,
                square_chart(r),
            )
        }
        "uniform-disk-concentric" => {
            let r = params.f64_or("radius", 1.0)?;
            boxed(
                warp::disk::UniformDiskConcentric::new(r).map_err(pre)?,
                info,
                square_chart(r),
            )
        }
        "uniform-disk-area" => {
            let c = params.vec3_or("center", DVec3::ZERO)?;
            let n = params.vec3_or("normal", DVec3::Z)?;
            let r = params.f64_or("radius", 1.0)?;
            let w = warp::disk::DiskArea::new(c, n, r).map_err(pre)?;
            let frame = Frame::from_z(w.normal());
            let chart = Chart::Planar {
                origin: c,
                frame,
                lo: DVec2::splat(-r),
                hi: DVec2::splat(r),
            };
            boxed(w, info, chart)
        }
        "uniform-sphere" => boxed(
            warp::sphere::UniformSphere,
            info,
            Chart::Spherical {
                frame: Frame::IDENTITY,
                w_max: 2.0,
                w_split: None,
            },
        ),
        "uniform-sphere-area" => {
            let c = params.vec3_or("center", DVec3::ZERO)?;
            let r = params.f64_or("radius", 1.0)?;
            boxed(
                warp::sphere::SphereArea::new(c, r).map_err(pre)?,
                info,
                Chart::SphereSurface {
                    center: c,
                    radius: r,
                },
            )
        }
        "uniform-hemisphere" => boxed(
            warp::hemisphere::UniformHemisphere,
            info,
            hemisphere_chart(),
        ),
        "cosine-hemisphere" => boxed(warp::hemisphere::CosineHemisphere, info, hemisphere_chart()),
        "cosine-hemisphere-inversion" => boxed(
            warp::hemisphere::CosineHemisphereInversion,
            info,
            hemisphere_chart(),
        ),
        "cosine-power-lobe" => {
            let n = params.f64_or("exponent", 10.0)?;
            let axis = params.vec3_or("axis", DVec3::Z)?;
            let w = warp::lobe::CosinePowerLobe::new(n, axis).map_err(pre)?;
            let axis = crate::error::direction("axis", axis)?;
            // Fine cells up to where the tail (1 − w)^(n+1) holds 10⁻³ of the mass.
            let split = -(1e-3f64.ln() / (n + 1.0)).exp_m1();
            let chart = Chart::Spherical {
                frame: Frame::from_z(axis),
                w_max: 1.0,
                w_split: Some(split),
            };
            boxed(w, info, chart)
        }
        "uniform-cone" => {
            let c = params.f64_or("cos_theta_max", 0.9)?;
            let w = warp::cone::UniformCone::new(c).map_err(pre)?;
            boxed(
                w,
                info,
                Chart::Spherical {
                    frame: Frame::IDENTITY,
                    w_max: 1.0 - c,
                    w_split: None,
                },
            )
        }
        "uniform-triangle" => {
            let v = params.vertices_or("vertices", &[DVec3::ZERO, DVec3::X, DVec3::Y])?;
            three_points(&v)?;
            let w = warp::triangle::UniformTriangle::new(v[0], v[1], v[2]).map_err(pre)?;
            let chart = plane_chart(v[0], w.normal(), v[1] - v[0], &v);
            boxed(w, info, chart)
        }
        "uniform-rectangle" => {
            let c = params.vec3_or("center", DVec3::ZERO)?;
            let eu = params.vec3_or("edge_u", DVec3::X)?;
            let ev = params.vec3_or("edge_v", DVec3::Y)?;
            let w = warp::rectangle::UniformParallelogram::new(c, eu, ev).map_err(pre)?;
            let n = eu.cross(ev).normalize();
            let corners = parallelogram_corners(c, eu, ev);
            boxed(w, info, plane_chart(c, n, eu, &corners))
        }
        "sphere-solid-angle" => {
            let c = params.vec3_or("center", DVec3::new(0.0, 0.0, 2.0))?;
            let r = params.f64_or("radius", 0.5)?;
            // The reference point is the origin, which no parameter sets: name the radius.
            let w = warp::sphere::SphereSolidAngle::new(DVec3::ZERO, c, r).map_err(|e| {
                if e.name == "reference" && !c.length().is_finite() {
                    ParamError::new(
                        "--param center",
                        "of finite length",
                        format!("{},{},{}", c.x, c.y, c.z),
                    )
                } else if e.name == "reference" {
                    ParamError::new(
                        "--param radius",
                        format!(
                            "< |center| = {} (the origin outside the sphere)",
                            c.length()
                        ),
                        r,
                    )
                } else {
                    pre(e)
                }
            })?;
            let chart = Chart::Spherical {
                frame: Frame::from_z(w.axis()),
                w_max: w.one_minus_cos_theta_max(),
                w_split: None,
            };
            boxed(w, info, chart)
        }
        "spherical-triangle" => {
            let v = params.vertices_or(
                "vertices",
                &[
                    DVec3::new(-0.5, -0.5, 1.0),
                    DVec3::new(0.5, -0.5, 1.0),
                    DVec3::new(0.0, 0.5, 1.0),
                ],
            )?;
            three_points(&v)?;
            let w = warp::spherical_triangle::SphericalTriangle::new(DVec3::ZERO, v[0], v[1], v[2])
                .map_err(|e| match e.name.as_str() {
                    "a, b, c" => ParamError {
                        name: "--param vertices".into(),
                        ..e
                    },
                    "reference" => ParamError::new(
                        "--param vertices",
                        "three points whose plane misses the origin",
                        format!("{} points in a plane through it", v.len()),
                    ),
                    _ => pre(e),
                })?;
            boxed(w, info, polygon_direction_chart(&v))
        }
        "spherical-rectangle" => {
            let c = params.vec3_or("center", DVec3::Z)?;
            let eu = params.vec3_or("edge_u", DVec3::X)?;
            let ev = params.vec3_or("edge_v", DVec3::Y)?;
            let w = warp::spherical_rectangle::SphericalRectangle::new(DVec3::ZERO, c, eu, ev)
                .map_err(|e| match e.name.as_str() {
                    "reference" => ParamError::new(
                        "--param center",
                        "off the plane through the origin spanned by edge_u and edge_v",
                        format!("{},{},{}", c.x, c.y, c.z),
                    ),
                    _ => pre(e),
                })?;
            let corners = parallelogram_corners(c, eu, ev);
            boxed(w, info, polygon_direction_chart(&corners))
        }
        "linear" => {
            let a = params.f64_or("a", 1.0)?;
            let b = params.f64_or("b", 3.0)?;
            boxed(
                warp::interval::Linear::new(a, b).map_err(pre)?,
                info,
                Chart::Interval { a: 0.0, b: 1.0 },
            )
        }
        "tent" => {
            let r = params.f64_or("radius", 1.0)?;
            boxed(
                warp::interval::Tent::new(r).map_err(pre)?,
                info,
                Chart::Interval { a: -r, b: r },
            )
        }
        "exponential" => {
            let rate = params.f64_or("rate", 1.0)?;
            let x_max = if params.has("x_max") {
                params.f64_or("x_max", f64::INFINITY)?
            } else {
                f64::INFINITY
            };
            let w = warp::interval::TruncatedExponential::new(rate, x_max).map_err(pre)?;
            let chart = if x_max.is_finite() {
                Chart::Interval { a: 0.0, b: x_max }
            } else {
                Chart::HalfLine {
                    a: 0.0,
                    scale: 2.0 / rate,
                }
            };
            boxed(w, info, chart)
        }
        "tabulated-1d" => {
            let values = params.list_or("values", &[1.0, 2.0, 0.0, 4.0, 3.0])?;
            let min = params.f64_or("min", 0.0)?;
            let max = params.f64_or("max", 1.0)?;
            let w = warp::tabulated::Tabulated1D::new(&values, min, max).map_err(pre)?;
            boxed(w, info, Chart::Interval { a: min, b: max })
        }
        "tabulated-2d" => {
            let values = params.list_or(
                "values",
                &[1.0, 2.0, 0.0, 4.0, 3.0, 1.0, 0.5, 2.0, 2.0, 0.0, 1.0, 6.0],
            )?;
            let nu = count_param(params, "nu", 4)?;
            let nv = count_param(params, "nv", 3)?;
            let w = warp::tabulated::Tabulated2D::new(&values, nu, nv).map_err(pre)?;
            let chart = Chart::Planar {
                origin: DVec3::ZERO,
                frame: Frame::IDENTITY,
                lo: DVec2::ZERO,
                hi: DVec2::ONE,
            };
            boxed(w, info, chart)
        }
        "alias" => {
            let weights = params.list_or("weights", &[1.0, 2.0, 3.0, 0.0, 4.0])?;
            let w = warp::alias::AliasTable::new(&weights).map_err(pre)?;
            let pmf = (0..weights.len()).map(|i| w.pdf(i)).collect();
            boxed(w, info, Chart::Discrete { pmf })
        }
        _ => unreachable!("every catalog name has a builder"),
    };
    params.reject_unknown(&allowed)?;
    Ok(w)
}

/// Errors unless `v` holds exactly three points (the `vertices` of a triangle).
fn three_points(v: &[DVec3]) -> Result<(), ParamError> {
    if v.len() == 3 {
        Ok(())
    } else {
        Err(ParamError::new(
            "--param vertices",
            "exactly three points x,y,z;x,y,z;x,y,z",
            format!("{} points", v.len()),
        ))
    }
}

/// The corners of the parallelogram `center ± edge_u/2 ± edge_v/2`, counter-clockwise.
fn parallelogram_corners(c: DVec3, eu: DVec3, ev: DVec3) -> [DVec3; 4] {
    [
        c - 0.5 * eu - 0.5 * ev,
        c + 0.5 * eu - 0.5 * ev,
        c + 0.5 * eu + 0.5 * ev,
        c - 0.5 * eu + 0.5 * ev,
    ]
}

fn count_param(params: &Params, name: &str, default: usize) -> Result<usize, ParamError> {
    let v = params.f64_or(name, default as f64)?;
    if v >= 1.0 && v.fract() == 0.0 && v <= 1e6 {
        Ok(v as usize)
    } else {
        Err(ParamError::new(
            format!("--param {name}"),
            "an integer in [1, 1000000]",
            v,
        ))
    }
}

/// The uniform input at the top corner, `(1 − 2⁻⁵³, 1 − 2⁻⁵³)`.
pub const U_MAX: DVec2 = DVec2::splat(ONE_MINUS_EPSILON);
