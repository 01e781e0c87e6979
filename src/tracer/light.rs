//! Lights: emitting shapes, point lights and the environment.

use super::sampling;
use crate::error::ParamError;
use crate::math::{INV_PI, PI, safe_acos, spherical_phi};
use crate::warp::Warp;
use crate::warp::alias::AliasTable;
use crate::warp::tabulated::Tabulated2D;
use glam::{DVec2, DVec3};

/// A light source.
#[derive(Debug, Clone, PartialEq)]
pub enum Light {
    /// The emitting shape `objects[object]`: uniform radiance along its normal, one-sided.
    Area {
        /// Index into [`crate::tracer::scene::Scene::objects`].
        object: usize,
    },
    /// An isotropic point light of radiant intensity `intensity` (W/sr): the limit of a
    /// shrinking sphere light of fixed power.
    Point {
        /// Position.
        position: DVec3,
        /// Radiant intensity.
        intensity: f64,
    },
    /// The scene's environment ([`crate::tracer::scene::Scene::environment`]).
    Environment,
}

/// A lat-long radiance map, one channel: row `0` looks up (`θ = 0`, `+z`), rows go down to
/// `θ = π`; column `j` covers `φ ∈ [2πj/w, 2π(j+1)/w)` with `φ` measured counter-clockwise
/// from `+x` about `+z`. Piecewise constant over pixels.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct EnvironmentMap {
    /// Width (φ resolution).
    pub width: usize,
    /// Height (θ resolution).
    pub height: usize,
    /// Radiance, row-major, top row first.
    pub data: Vec<f64>,
}

impl EnvironmentMap {
    /// A map from row-major data (top row first), all values finite and `≥ 0`.
    pub fn new(width: usize, height: usize, data: Vec<f64>) -> Result<Self, ParamError> {
        if width == 0 || height == 0 || data.len() != width * height {
            return Err(ParamError::new(
                "map",
                "a non-empty width × height image",
                format!("{width}x{height} with {} values", data.len()),
            ));
        }
        if let Some(bad) = data.iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
            return Err(ParamError::new("map", "finite values >= 0", bad));
        }
        Ok(Self {
            width,
            height,
            data,
        })
    }

    /// A procedural map by name: `sky` (128 × 64) is a sky brightening toward the zenith,
    /// `1 + cos θ` above the horizon, a dim ground `0.1` below it, and a sun of radiance
    /// `2000` filling the pixels whose centers lie within 3° of the direction
    /// `θ = 50°, φ = 30°`.
    pub fn procedural(name: &str) -> Option<Self> {
        match name {
            "sky" => {
                let (w, h) = (128, 64);
                let sun = crate::math::spherical_direction(
                    50f64.to_radians().sin(),
                    50f64.to_radians().cos(),
                    30f64.to_radians(),
                );
                let cos_sun = 3f64.to_radians().cos();
                let mut data = Vec::with_capacity(w * h);
                for row in 0..h {
                    let theta = (row as f64 + 0.5) / h as f64 * PI;
                    for col in 0..w {
                        let phi = (col as f64 + 0.5) / w as f64 * crate::math::TWO_PI;
                        let d = crate::math::spherical_direction(theta.sin(), theta.cos(), phi);
                        let v = if d.dot(sun) >= cos_sun {
                            2000.0
                        } else if d.z > 0.0 {
                            1.0 + d.z
                        } else {
                            0.1
                        };
                        data.push(v);
                    }
                }
                Some(Self::new(w, h, data).expect("procedural map is valid"))
            }
            _ => None,
        }
    }

    /// The pixel `(col, row)` direction `w` falls in.
    #[inline]
    pub fn pixel_of(&self, w: DVec3) -> (usize, usize) {
        let theta = safe_acos(w.z);
        let phi = spherical_phi(w);
        let row = ((theta * INV_PI * self.height as f64) as usize).min(self.height - 1);
        let col =
            ((phi * crate::math::INV_TWO_PI * self.width as f64) as usize).min(self.width - 1);
        (col, row)
    }

    /// Radiance arriving from direction `w` (pointing away from the scene).
    #[inline]
    pub fn lookup(&self, w: DVec3) -> f64 {
        let (c, r) = self.pixel_of(w);
        self.data[r * self.width + c]
    }

    /// `∫ L dω` over the sphere, exactly for the piecewise-constant map:
    /// `Σ L_ij · Δφ · (cos θ_i − cos θ_{i+1})`.
    pub fn integral(&self) -> f64 {
        let dphi = crate::math::TWO_PI / self.width as f64;
        let mut total = crate::math::NeumaierSum::new();
        for row in 0..self.height {
            let t0 = row as f64 / self.height as f64 * PI;
            let t1 = (row + 1) as f64 / self.height as f64 * PI;
            // cos t0 − cos t1 = 2 sin((t0+t1)/2) sin((t1−t0)/2), without cancellation.
            let band = 2.0 * (0.5 * (t0 + t1)).sin() * (0.5 * (t1 - t0)).sin();
            let s: f64 = self.data[row * self.width..(row + 1) * self.width]
                .iter()
                .sum();
            total.add(s * dphi * band);
        }
        total.value()
    }
}

/// Radiance from infinitely far away: a constant or a lat-long map.
///
/// # Density
///
/// [`Environment::pdf`] is per unit solid angle: `1/(4π)` for a constant; for a map,
/// `pdf_xy(x, y)/(2π² sin θ)` with `pdf_xy` the [`Tabulated2D`] density of `L·sin θ` on
/// `[0,1]²`.
///
/// # Mapping
///
/// Constant: [`crate::warp::sphere::UniformSphere`]. Map: `(x, y)` from the table
/// (pbrt-v4 §A.4.2), `φ = 2πx`, `θ = πy` (pbrt-v4 §12.5.2).
///
/// # Example
///
/// ```
/// use glam::DVec2;
/// use mclab::tracer::light::{Environment, EnvironmentMap};
/// let env = Environment::map(EnvironmentMap::procedural("sky").unwrap(), 1.0).unwrap();
/// let (w, pdf) = env.sample(DVec2::new(0.3, 0.6)).unwrap();
/// assert!((env.pdf(w) - pdf).abs() < 1e-9 * pdf);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub enum Environment {
    /// The same radiance from every direction.
    Constant {
        /// Radiance.
        radiance: f64,
    },
    /// A scaled lat-long map.
    Map {
        /// The map.
        map: EnvironmentMap,
        /// Scale.
        scale: f64,
        /// The sampling table of `L·sin θ`.
        table: Tabulated2D,
    },
}

impl Environment {
    /// A constant environment.
    pub fn constant(radiance: f64) -> Environment {
        Environment::Constant { radiance }
    }

    /// A map environment scaled by `scale`.
    pub fn map(map: EnvironmentMap, scale: f64) -> Result<Environment, ParamError> {
        let mut weights = map.data.clone();
        for row in 0..map.height {
            let s = ((row as f64 + 0.5) / map.height as f64 * PI).sin();
            for v in &mut weights[row * map.width..(row + 1) * map.width] {
                *v *= s;
            }
        }
        let table =
            Tabulated2D::new(&weights, map.width, map.height).map_err(|e| e.within("map "))?;
        Ok(Environment::Map { map, scale, table })
    }

    /// Radiance arriving along `-w` from direction `w`.
    #[inline]
    pub fn radiance(&self, w: DVec3) -> f64 {
        match self {
            Environment::Constant { radiance } => *radiance,
            Environment::Map { map, scale, .. } => scale * map.lookup(w),
        }
    }

    /// `∫ L dω` over the sphere.
    pub fn integral(&self) -> f64 {
        match self {
            Environment::Constant { radiance } => 4.0 * PI * radiance,
            Environment::Map { map, scale, .. } => scale * map.integral(),
        }
    }
}

/// A light sample seen from a receiving point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LightSample {
    /// Unit direction from the receiver toward the light.
    pub wi: DVec3,
    /// Incident radiance (for a point light, `I/d²`).
    pub li: f64,
    /// Density per unit solid angle, times the light's selection probability (for delta
    /// lights: the selection probability alone).
    pub pdf: f64,
    /// Distance to the sampled point (`∞` for the environment).
    pub t_max: f64,
    /// The emitting object, which the shadow ray ignores.
    pub object: Option<usize>,
    /// The light's index in [`crate::tracer::scene::Scene::lights`].
    pub light: usize,
    /// Whether the light is a delta light (point light).
    pub delta: bool,
}

/// Chooses a light with probability proportional to an estimate of its power, by an
/// [`AliasTable`] (`None` when no light has power).
#[derive(Debug, Clone, PartialEq)]
pub struct LightSelector {
    table: Option<AliasTable>,
    /// The number of lights in the table (kept here: a lone light needs no table lookup).
    len: usize,
}

impl LightSelector {
    /// A selector for lights of the given (finite, ≥ 0) powers.
    pub fn new(powers: &[f64]) -> LightSelector {
        let table = AliasTable::new(powers).ok();
        LightSelector {
            len: table.as_ref().map_or(0, AliasTable::len),
            table,
        }
    }

    /// The light chosen by `u ∈ [0,1)` and its probability (`None` without lights).
    #[inline]
    pub fn sample(&self, u: f64) -> Option<(usize, f64)> {
        let t = self.table.as_ref()?;
        if self.len == 1 {
            return Some((0, 1.0));
        }
        let s = t.sample(u);
        Some((s.x, s.pdf))
    }

    /// The probability of choosing light `i`.
    #[inline]
    pub fn pmf(&self, i: usize) -> f64 {
        self.table.as_ref().map_or(0.0, |t| t.pdf(i))
    }
}

impl Environment {
    /// A direction sampled for light sampling and its solid-angle density: uniform on the
    /// sphere for a constant environment; for a map, `(x, y) ∈ [0,1)²` from the
    /// [`Tabulated2D`] of `L·sin θ` (θ at row centers), `φ = 2πx`, `θ = πy`, density
    /// `pdf(x, y)/(2π² sin θ)` (pbrt-v4 §12.5.2).
    #[inline]
    pub fn sample(&self, u: DVec2) -> Option<(DVec3, f64)> {
        match self {
            Environment::Constant { .. } => Some(sampling::uniform_sphere(u)),
            Environment::Map { table, .. } => {
                let s = table.sample(u);
                let theta = PI * s.x.y;
                let (sin_t, cos_t) = theta.sin_cos();
                if sin_t <= 0.0 || s.pdf <= 0.0 {
                    return None;
                }
                let phi = crate::math::TWO_PI * s.x.x;
                let w = crate::math::spherical_direction(sin_t, cos_t, phi);
                Some((w, s.pdf / (2.0 * PI * PI * sin_t)))
            }
        }
    }

    /// The density of [`Environment::sample`] at `w`.
    #[inline]
    pub fn pdf(&self, w: DVec3) -> f64 {
        match self {
            Environment::Constant { .. } => crate::math::INV_FOUR_PI,
            Environment::Map { table, .. } => {
                let sin_t = crate::math::sin_theta(w);
                if sin_t <= 0.0 {
                    return 0.0;
                }
                let x = spherical_phi(w) * crate::math::INV_TWO_PI;
                let y = (safe_acos(w.z) * INV_PI).min(crate::math::ONE_MINUS_EPSILON);
                table.pdf(DVec2::new(x, y)) / (2.0 * PI * PI * sin_t)
            }
        }
    }
}
