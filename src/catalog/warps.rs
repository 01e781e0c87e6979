//! Every warp by its command-line name, one table entry each ([`WARPS`]): parameters with
//! typed defaults and ranges and a builder from `--param` values to a [`DynWarp`]
//! (`catalog::dyn_warp`, re-exported here).

pub use super::dyn_warp::{DynWarp, Embed, EmbedU, Output, WarpBuilder, WarpInfo, custom};
use super::param::{Param, Range};
use crate::error::{ParamError, fmt_number, fmt_vec3};
use crate::math::{Frame, ONE_MINUS_EPSILON};
use crate::params::Params;
use crate::stats::chart::Chi2Chart;
use crate::warp::{self, Measure, Warp};
use glam::{DVec2, DVec3};

const fn num(name: &'static str, default: f64, range: Range) -> Param<f64> {
    Param::new(name, default, range)
}

const fn vector(name: &'static str, default: DVec3, range: Range) -> Param<DVec3> {
    Param::new(name, default, range)
}

/// A radius: positive, and small and large enough that `1/(π r²)` (and `1/(4π r²)`, and a
/// tent's `1/r²`) are finite, positive normal numbers.
const RADIUS_RANGE: Range = Range::Magnitude {
    min: 1e-150,
    max: 1e150,
};
const RADIUS: Param<f64> = num("radius", 1.0, RADIUS_RANGE);
const ORIGIN: DVec3 = DVec3::ZERO;
const CENTER: Param<DVec3> = vector("center", ORIGIN, Range::Vector);
const NORMAL: Param<DVec3> = vector("normal", DVec3::Z, Range::Direction);
const LOBE_EXPONENT: Param<f64> = num(
    "exponent",
    10.0,
    Range::closed(0.0, warp::lobe::MAX_EXPONENT),
);
const LOBE_AXIS: Param<DVec3> = vector("axis", DVec3::Z, Range::Direction);
const COS_THETA_MAX: Param<f64> = num(
    "cos_theta_max",
    0.9,
    Range::closed(-1.0, warp::cone::COS_THETA_MAX_LIMIT),
);
const TRIANGLE: Param<&'static [DVec3]> =
    Param::<&'static [DVec3]>::new("vertices", &[DVec3::ZERO, DVec3::X, DVec3::Y], Range::List)
        .also("three non-collinear points x,y,z;x,y,z;x,y,z");
const EDGE_U: Param<DVec3> = vector("edge_u", DVec3::X, Range::Vector);
const EDGE_V: Param<DVec3> =
    vector("edge_v", DVec3::Y, Range::Vector).also("not parallel to edge_u");
const SPHERE_CENTER: Param<DVec3> = vector("center", DVec3::new(0.0, 0.0, 2.0), Range::Vector);
const SPHERE_RADIUS: Param<f64> =
    num("radius", 0.5, Range::POSITIVE).also("< |center|, with (radius/|center|)² a normal number");
const SPHERICAL_TRIANGLE: Param<&'static [DVec3]> = Param::<&'static [DVec3]>::new(
    "vertices",
    &[
        DVec3::new(-0.5, -0.5, 1.0),
        DVec3::new(0.5, -0.5, 1.0),
        DVec3::new(0.0, 0.5, 1.0),
    ],
    Range::List,
)
.also("three points not collinear with the origin");
const RECTANGLE_CENTER: Param<DVec3> =
    vector("center", DVec3::Z, Range::Vector).also("off the rectangle's plane through the origin");
const RECTANGLE_EDGE_V: Param<DVec3> =
    vector("edge_v", DVec3::Y, Range::Vector).also("orthogonal to edge_u");
const LINEAR_A: Param<f64> = num("a", 1.0, Range::NON_NEGATIVE);
const LINEAR_B: Param<f64> = num("b", 3.0, Range::NON_NEGATIVE).also("a + b > 0");
/// An exponential's rate: positive, and large enough that the largest sample, about
/// `37/rate` on `[0, ∞)`, is finite.
const RATE: Param<f64> = num(
    "rate",
    1.0,
    Range::Magnitude {
        min: 1e-300,
        max: f64::MAX,
    },
);
const X_MAX: Param<f64> = num("x_max", f64::INFINITY, Range::POSITIVE).also("or omitted for ∞");
const TABLE_1D: Param<&'static [f64]> =
    Param::<&[f64]>::new("values", &[1.0, 2.0, 0.0, 4.0, 3.0], Range::List)
        .also("comma-separated numbers >= 0");
const TABLE_MIN: Param<f64> = num("min", 0.0, Range::FINITE);
const TABLE_MAX: Param<f64> = num("max", 1.0, Range::FINITE).also("> min");
const TABLE_2D: Param<&'static [f64]> = Param::<&[f64]>::new(
    "values",
    &[1.0, 2.0, 0.0, 4.0, 3.0, 1.0, 0.5, 2.0, 2.0, 0.0, 1.0, 6.0],
    Range::List,
)
.also("nu·nv numbers >= 0, row-major");
/// Cells along one axis of a 2D table.
const CELLS: Range = Range::Count {
    lo: 1,
    hi: 1_000_000,
};
const NU: Param<u64> = Param::new("nu", 4, CELLS);
const NV: Param<u64> = Param::new("nv", 3, CELLS);
const WEIGHTS: Param<&'static [f64]> =
    Param::<&[f64]>::new("weights", &[1.0, 2.0, 3.0, 0.0, 4.0], Range::List)
        .also("comma-separated numbers >= 0, sum > 0");

/// Every warp, in the order `mclab list` prints them.
pub const WARPS: &[WarpInfo] = &[
    WarpInfo {
        name: "uniform-disk-polar",
        summary: "uniform on a disk, r = R·√u0 (polar map)",
        measure: Measure::Area,
        output: Output::Plane,
        params: &[&RADIUS],
        build: |info, p| {
            let r = RADIUS.get(p)?;
            let w = warp::disk::UniformDiskPolar::new(r).map_err(pre)?;
            Ok(custom(w, info, square_chart(r)))
        },
    },
    WarpInfo {
        name: "uniform-disk-concentric",
        summary: "uniform on a disk, Shirley–Chiu concentric map",
        measure: Measure::Area,
        output: Output::Plane,
        params: &[&RADIUS],
        build: |info, p| {
            let r = RADIUS.get(p)?;
            let w = warp::disk::UniformDiskConcentric::new(r).map_err(pre)?;
            Ok(custom(w, info, square_chart(r)))
        },
    },
    WarpInfo {
        name: "uniform-disk-area",
        summary: "uniform by area on a disk in 3D",
        measure: Measure::Area,
        output: Output::Point3,
        params: &[&CENTER, &NORMAL, &RADIUS],
        build: |info, p| {
            let (c, n, r) = (CENTER.get(p)?, NORMAL.get(p)?, RADIUS.get(p)?);
            let w = warp::disk::DiskArea::new(c, n, r).map_err(pre)?;
            let chart = Chi2Chart::Planar {
                origin: c,
                frame: Frame::from_z(w.normal()),
                lo: DVec2::splat(-r),
                hi: DVec2::splat(r),
            };
            Ok(custom(w, info, chart))
        },
    },
    WarpInfo {
        name: "uniform-sphere",
        summary: "uniform directions on the sphere",
        measure: Measure::SolidAngle,
        output: Output::Direction,
        params: &[],
        build: |info, _| {
            let chart = Chi2Chart::Spherical {
                frame: Frame::IDENTITY,
                w_max: 2.0,
                w_split: None,
            };
            Ok(custom(warp::sphere::UniformSphere, info, chart))
        },
    },
    WarpInfo {
        name: "uniform-sphere-area",
        summary: "uniform by area on a sphere's surface",
        measure: Measure::Area,
        output: Output::Point3,
        params: &[&CENTER, &RADIUS],
        build: |info, p| {
            let (c, r) = (CENTER.get(p)?, RADIUS.get(p)?);
            let w = warp::sphere::SphereArea::new(c, r).map_err(pre)?;
            let chart = Chi2Chart::SphereSurface {
                center: c,
                radius: r,
            };
            Ok(custom(w, info, chart))
        },
    },
    WarpInfo {
        name: "uniform-hemisphere",
        summary: "uniform directions on the hemisphere about +z",
        measure: Measure::SolidAngle,
        output: Output::Direction,
        params: &[],
        build: |info, _| {
            let w = warp::hemisphere::UniformHemisphere;
            Ok(custom(w, info, hemisphere_chart()))
        },
    },
    WarpInfo {
        name: "cosine-hemisphere",
        summary: "cos θ/π by Malley's method (concentric disk lifted)",
        measure: Measure::SolidAngle,
        output: Output::Direction,
        params: &[],
        build: |info, _| {
            let w = warp::hemisphere::CosineHemisphere;
            Ok(custom(w, info, hemisphere_chart()))
        },
    },
    WarpInfo {
        name: "cosine-hemisphere-inversion",
        summary: "cos θ/π by inverting the CDF of θ",
        measure: Measure::SolidAngle,
        output: Output::Direction,
        params: &[],
        build: |info, _| {
            let w = warp::hemisphere::CosineHemisphereInversion;
            Ok(custom(w, info, hemisphere_chart()))
        },
    },
    WarpInfo {
        name: "cosine-power-lobe",
        summary: "(n+1)/(2π)·cosⁿθ about an axis (Phong lobe)",
        measure: Measure::SolidAngle,
        output: Output::Direction,
        params: &[&LOBE_EXPONENT, &LOBE_AXIS],
        build: |info, p| {
            let (n, axis) = (LOBE_EXPONENT.get(p)?, LOBE_AXIS.get(p)?);
            let w = warp::lobe::CosinePowerLobe::new(n, axis).map_err(pre)?;
            let axis = crate::error::direction("axis", axis)?;
            // Fine cells up to where the tail (1 − w)^(n+1) holds 10⁻³ of the mass.
            let split = -(1e-3f64.ln() / (n + 1.0)).exp_m1();
            let chart = Chi2Chart::Spherical {
                frame: Frame::from_z(axis),
                w_max: 1.0,
                w_split: Some(split),
            };
            Ok(custom(w, info, chart))
        },
    },
    WarpInfo {
        name: "uniform-cone",
        summary: "uniform in a spherical cap about +z",
        measure: Measure::SolidAngle,
        output: Output::Direction,
        params: &[&COS_THETA_MAX],
        build: |info, p| {
            let c = COS_THETA_MAX.get(p)?;
            let w = warp::cone::UniformCone::new(c).map_err(pre)?;
            let chart = Chi2Chart::Spherical {
                frame: Frame::IDENTITY,
                w_max: 1.0 - c,
                w_split: None,
            };
            Ok(custom(w, info, chart))
        },
    },
    WarpInfo {
        name: "uniform-triangle",
        summary: "uniform by area on a triangle in 3D",
        measure: Measure::Area,
        output: Output::Point3,
        params: &[&TRIANGLE],
        build: |info, p| {
            let v = three_points(TRIANGLE.get(p)?)?;
            let w = warp::triangle::UniformTriangle::new(v[0], v[1], v[2]).map_err(pre)?;
            let chart = plane_chart(v[0], w.normal(), v[1] - v[0], &v);
            Ok(custom(w, info, chart))
        },
    },
    WarpInfo {
        name: "uniform-rectangle",
        summary: "uniform by area on a parallelogram in 3D",
        measure: Measure::Area,
        output: Output::Point3,
        params: &[&CENTER, &EDGE_U, &EDGE_V],
        build: |info, p| {
            let (c, eu, ev) = (CENTER.get(p)?, EDGE_U.get(p)?, EDGE_V.get(p)?);
            let w = warp::rectangle::UniformParallelogram::new(c, eu, ev).map_err(pre)?;
            let n = eu.cross(ev).normalize();
            let corners = parallelogram_corners(c, eu, ev);
            Ok(custom(w, info, plane_chart(c, n, eu, &corners)))
        },
    },
    WarpInfo {
        name: "sphere-solid-angle",
        summary: "uniform in the cone of directions toward a sphere, seen from the origin",
        measure: Measure::SolidAngle,
        output: Output::Direction,
        params: &[&SPHERE_CENTER, &SPHERE_RADIUS],
        build: |info, p| {
            let (c, r) = (SPHERE_CENTER.get(p)?, SPHERE_RADIUS.get(p)?);
            // The origin, which no parameter sets, must lie outside the sphere: the test of
            // `SphereSolidAngle::new` on its reference point, stated for the parameters.
            let d = c.length();
            if !d.is_finite() {
                return Err(ParamError::new(
                    "--param center",
                    "of finite length",
                    fmt_vec3(c),
                ));
            }
            // `d` is finite and `r` a finite positive number here.
            if d <= r {
                return Err(ParamError::new(
                    "--param radius",
                    format!(
                        "< |center| = {} (the origin outside the sphere)",
                        fmt_number(d)
                    ),
                    r,
                ));
            }
            let w = warp::sphere::SphereSolidAngle::new(ORIGIN, c, r).map_err(pre)?;
            let chart = Chi2Chart::Spherical {
                frame: Frame::from_z(w.axis()),
                w_max: w.one_minus_cos_theta_max(),
                w_split: None,
            };
            Ok(custom(w, info, chart))
        },
    },
    WarpInfo {
        name: "spherical-triangle",
        summary: "uniform in solid angle over a triangle seen from the origin (Arvo 1995)",
        measure: Measure::SolidAngle,
        output: Output::Direction,
        params: &[&SPHERICAL_TRIANGLE],
        build: |info, p| {
            let v = three_points(SPHERICAL_TRIANGLE.get(p)?)?;
            let w = spherical_triangle(v[0], v[1], v[2])?;
            Ok(custom(w, info, polygon_direction_chart(&v)))
        },
    },
    WarpInfo {
        name: "spherical-rectangle",
        summary: "uniform in solid angle over a rectangle seen from the origin (Ureña et al. 2013)",
        measure: Measure::SolidAngle,
        output: Output::Direction,
        params: &[&RECTANGLE_CENTER, &EDGE_U, &RECTANGLE_EDGE_V],
        build: |info, p| {
            let c = RECTANGLE_CENTER.get(p)?;
            let (eu, ev) = (EDGE_U.get(p)?, RECTANGLE_EDGE_V.get(p)?);
            let w = spherical_rectangle(c, eu, ev)?;
            let corners = parallelogram_corners(c, eu, ev);
            Ok(custom(w, info, polygon_direction_chart(&corners)))
        },
    },
    WarpInfo {
        name: "linear",
        summary: "density ∝ (1−x)·a + x·b on [0, 1]",
        measure: Measure::Length,
        output: Output::Line,
        params: &[&LINEAR_A, &LINEAR_B],
        build: |info, p| {
            let w = warp::interval::Linear::new(LINEAR_A.get(p)?, LINEAR_B.get(p)?).map_err(pre)?;
            Ok(custom(w, info, Chi2Chart::Interval { a: 0.0, b: 1.0 }))
        },
    },
    WarpInfo {
        name: "tent",
        summary: "tent density on [−r, r]",
        measure: Measure::Length,
        output: Output::Line,
        params: &[&RADIUS],
        build: |info, p| {
            let r = RADIUS.get(p)?;
            let w = warp::interval::Tent::new(r).map_err(pre)?;
            Ok(custom(w, info, Chi2Chart::Interval { a: -r, b: r }))
        },
    },
    WarpInfo {
        name: "exponential",
        summary: "rate·e^(−rate·x), truncated to [0, x_max] (omit x_max for [0, ∞))",
        measure: Measure::Length,
        output: Output::Line,
        params: &[&RATE, &X_MAX],
        build: |info, p| {
            let (rate, x_max) = (RATE.get(p)?, X_MAX.get(p)?);
            let w = warp::interval::TruncatedExponential::new(rate, x_max).map_err(pre)?;
            let chart = if x_max.is_finite() {
                Chi2Chart::Interval { a: 0.0, b: x_max }
            } else {
                Chi2Chart::HalfLine {
                    a: 0.0,
                    scale: 2.0 / rate,
                }
            };
            Ok(custom(w, info, chart))
        },
    },
    WarpInfo {
        name: "tabulated-1d",
        summary: "piecewise-constant density from a table",
        measure: Measure::Length,
        output: Output::Line,
        params: &[&TABLE_1D, &TABLE_MIN, &TABLE_MAX],
        build: |info, p| {
            let values = TABLE_1D.get(p)?;
            let (min, max) = (TABLE_MIN.get(p)?, TABLE_MAX.get(p)?);
            let w = warp::tabulated::Tabulated1D::new(&values, min, max).map_err(pre)?;
            Ok(custom(w, info, Chi2Chart::Interval { a: min, b: max }))
        },
    },
    WarpInfo {
        name: "tabulated-2d",
        summary: "piecewise-constant density on [0,1]² from a table (marginal and conditional)",
        measure: Measure::Area,
        output: Output::Plane,
        params: &[&TABLE_2D, &NU, &NV],
        build: |info, p| {
            let values = TABLE_2D.get(p)?;
            let (nu, nv) = (NU.get(p)? as usize, NV.get(p)? as usize);
            let w = warp::tabulated::Tabulated2D::new(&values, nu, nv).map_err(pre)?;
            let chart = Chi2Chart::Planar {
                origin: DVec3::ZERO,
                frame: Frame::IDENTITY,
                lo: DVec2::ZERO,
                hi: DVec2::ONE,
            };
            Ok(custom(w, info, chart))
        },
    },
    WarpInfo {
        name: "alias",
        summary: "discrete distribution by Walker/Vose alias table",
        measure: Measure::Counting,
        output: Output::Discrete,
        params: &[&WEIGHTS],
        build: |info, p| {
            let weights = WEIGHTS.get(p)?;
            let w = warp::alias::AliasTable::new(&weights).map_err(pre)?;
            let pmf = (0..weights.len()).map(|i| w.pdf(i)).collect();
            Ok(custom(w, info, Chi2Chart::Discrete { pmf }))
        },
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

/// A constructor's error with its parameter named as on the command line.
fn pre(e: ParamError) -> ParamError {
    e.within("--param ")
}

fn hemisphere_chart() -> Chi2Chart {
    Chi2Chart::Spherical {
        frame: Frame::IDENTITY,
        w_max: 1.0,
        w_split: None,
    }
}

fn square_chart(half: f64) -> Chi2Chart {
    Chi2Chart::Planar {
        origin: DVec3::ZERO,
        frame: Frame::IDENTITY,
        lo: DVec2::splat(-half),
        hi: DVec2::splat(half),
    }
}

/// A planar chart over points `pts` lying in a plane with unit normal `n`, the local x axis
/// along `x_dir`.
fn plane_chart(origin: DVec3, n: DVec3, x_dir: DVec3, pts: &[DVec3]) -> Chi2Chart {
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
    Chi2Chart::Planar {
        origin,
        frame,
        lo,
        hi,
    }
}

/// A spherical chart about the mean direction of `dirs` reaching the farthest of them.
fn polygon_direction_chart(dirs: &[DVec3]) -> Chi2Chart {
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
    Chi2Chart::Spherical {
        frame,
        w_max: (w_max * (1.0 + 1e-6)).min(2.0),
        w_split: None,
    }
}

/// Builds warp `name` from `params` (unknown keys rejected).
pub fn build(name: &str, params: &Params) -> Result<Box<dyn DynWarp>, ParamError> {
    let info = info(name)?;
    let w = (info.build)(info, params)?;
    let allowed: Vec<&str> = info.params.iter().map(|p| p.name()).collect();
    params.reject_unknown(&allowed)?;
    Ok(w)
}

/// The spherical triangle `a, b, c` seen from the origin. The origin must lie off the
/// triangle's plane — the test `SphericalTriangle::new` makes of its reference point,
/// stated here for the vertices, which are the only parameters.
fn spherical_triangle(
    a: DVec3,
    b: DVec3,
    c: DVec3,
) -> Result<warp::spherical_triangle::SphericalTriangle, ParamError> {
    let vertices = |e: ParamError| ParamError {
        name: "--param vertices".into(),
        ..e
    };
    if a.is_finite() && b.is_finite() && c.is_finite() {
        let n = (b - a).cross(c - a);
        let det = a.dot(n);
        let degenerate =
            !n.is_finite() || n.length() <= 1e-12 * (b - a).length() * (c - a).length();
        if !degenerate && (det.is_nan() || det.abs() <= 1e-12 * a.length() * n.length()) {
            return Err(ParamError::new(
                "--param vertices",
                "three points whose plane misses the origin",
                "3 points in a plane through it",
            ));
        }
    }
    warp::spherical_triangle::SphericalTriangle::new(ORIGIN, a, b, c).map_err(vertices)
}

/// The spherical rectangle of `center`, `edge_u`, `edge_v` seen from the origin. The origin
/// must lie off the rectangle's plane — the test `SphericalRectangle::new` makes of its
/// reference point (distance from the plane `> 10⁻¹²` of the rectangle's extent), stated
/// here for the centre.
fn spherical_rectangle(
    c: DVec3,
    eu: DVec3,
    ev: DVec3,
) -> Result<warp::spherical_rectangle::SphericalRectangle, ParamError> {
    let (lu, lv) = (eu.length(), ev.length());
    if c.is_finite() && lu > 0.0 && lu.is_finite() && lv > 0.0 && lv.is_finite() {
        let ex = eu / lu;
        let ey = (ev - ev.dot(ex) * ex).normalize();
        let (xc, yc, z0) = (c.dot(ex), c.dot(ey), c.dot(ex.cross(ey)));
        let scale = xc.abs().max(yc.abs()).max(lu).max(lv);
        if ev.dot(eu).abs() <= 1e-9 * lu * lv && (z0.is_nan() || z0.abs() <= 1e-12 * scale) {
            return Err(ParamError::new(
                "--param center",
                "off the plane through the origin spanned by edge_u and edge_v",
                fmt_vec3(c),
            ));
        }
    }
    warp::spherical_rectangle::SphericalRectangle::new(ORIGIN, c, eu, ev).map_err(pre)
}

/// `v` if it holds exactly three points (the `vertices` of a triangle).
fn three_points(v: Vec<DVec3>) -> Result<Vec<DVec3>, ParamError> {
    if v.len() == 3 {
        Ok(v)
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

/// The uniform input at the top corner, `(1 − 2⁻⁵³, 1 − 2⁻⁵³)`.
pub const U_MAX: DVec2 = DVec2::splat(ONE_MINUS_EPSILON);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_entry_builds_from_its_defaults_and_lists_each_parameter_once() {
        for w in WARPS {
            let built =
                build(w.name, &Params::default()).unwrap_or_else(|e| panic!("{}: {e}", w.name));
            assert_eq!(built.info().name, w.name);
            let mut names: Vec<&str> = w.params.iter().map(|p| p.name()).collect();
            names.sort_unstable();
            names.dedup();
            assert_eq!(names.len(), w.params.len(), "{}", w.name);
        }
    }
}
