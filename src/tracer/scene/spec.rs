//! The scene file's format as serde types (`deny_unknown_fields`), documented in
//! `docs/scenes.md`, and serde's errors on it as one line naming the field.

use super::error::SceneError;
use crate::error::serde_prose::{Complaint, complaint, join, value_path};
use serde::{Deserialize, Serialize};

/// The `[camera]` table.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CameraSpec {
    /// Eye position.
    pub eye: [f64; 3],
    /// The point looked at.
    pub look_at: [f64; 3],
    /// The image's up direction (default `+z`).
    #[serde(default = "default_up")]
    pub up: [f64; 3],
    /// Vertical field of view, degrees, in `(0, 180)`.
    pub fov_deg: f64,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
}

fn default_up() -> [f64; 3] {
    [0.0, 0.0, 1.0]
}

/// The `[integrator]` table: path length and Russian roulette.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct IntegratorSettings {
    /// The largest number of scattering vertices on a path (`1` = direct lighting only).
    #[serde(default = "default_max_depth")]
    pub max_depth: u32,
    /// Russian roulette starts at this vertex (vertices `< rr_start` always continue).
    #[serde(default = "default_rr_start")]
    pub rr_start: u32,
}

impl Default for IntegratorSettings {
    fn default() -> Self {
        Self {
            max_depth: default_max_depth(),
            rr_start: default_rr_start(),
        }
    }
}

fn default_max_depth() -> u32 {
    64
}
fn default_rr_start() -> u32 {
    3
}

/// The kind of a shape.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ShapeType {
    /// `center`, `radius`.
    Sphere,
    /// `center`, `normal`, `radius`.
    Disk,
    /// `center`, `edge_u`, `edge_v` (a parallelogram; normal `normalize(edge_u × edge_v)`).
    Rectangle,
    /// `vertices` (three points; normal by their counter-clockwise winding).
    Triangle,
}

/// The kind of a material.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum MaterialType {
    /// Lambertian, `albedo`.
    Diffuse,
    /// Normalised Phong, `albedo`, `exponent`.
    Phong,
    /// Perfect mirror, `albedo` (default 1).
    Mirror,
    /// Smooth dielectric, `ior`.
    Dielectric,
}

/// A shape's `material` table.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    /// Which material.
    #[serde(rename = "type")]
    pub kind: MaterialType,
    /// Reflectance in `[0, 1]`.
    pub albedo: Option<f64>,
    /// Phong exponent, `≥ 0`.
    pub exponent: Option<f64>,
    /// Index of refraction (inside over outside), `> 0`.
    pub ior: Option<f64>,
    /// Reflect on both sides (default: only on the side the normal points to).
    #[serde(default)]
    pub two_sided: bool,
}

/// One `[[shape]]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ShapeSpec {
    /// Unique name (addressed by `--set name.field=value`).
    pub name: String,
    /// Which shape.
    #[serde(rename = "type")]
    pub kind: ShapeType,
    /// Center (sphere, disk, rectangle).
    pub center: Option<[f64; 3]>,
    /// Radius (sphere, disk).
    pub radius: Option<f64>,
    /// Normal (disk).
    pub normal: Option<[f64; 3]>,
    /// First edge (rectangle).
    pub edge_u: Option<[f64; 3]>,
    /// Second edge (rectangle).
    pub edge_v: Option<[f64; 3]>,
    /// Vertices (triangle).
    pub vertices: Option<[[f64; 3]; 3]>,
    /// Emitted radiance along the normal (one-sided; default 0).
    #[serde(default)]
    pub emission: f64,
    /// Flip the normal (spheres then face inward).
    #[serde(default)]
    pub reverse_orientation: bool,
    /// Material (default: black diffuse).
    pub material: Option<MaterialSpec>,
}

/// The kind of a `[[light]]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum LightType {
    /// An isotropic point light: `position`, `intensity` (W/sr, one channel).
    Point,
}

/// One `[[light]]` (lights that are not shapes).
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct LightSpec {
    /// Name (addressed by `--set`).
    pub name: Option<String>,
    /// Which light.
    #[serde(rename = "type")]
    pub kind: LightType,
    /// Position.
    pub position: [f64; 3],
    /// Radiant intensity, `≥ 0`.
    pub intensity: f64,
}

/// The `[environment]` table: radiance arriving from infinitely far away.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct EnvironmentSpec {
    /// Constant radiance.
    pub radiance: Option<f64>,
    /// A lat-long map: a PFM file (path relative to the scene file), or `procedural:sky`.
    pub map: Option<String>,
    /// Scale applied to the map.
    #[serde(default = "one")]
    pub scale: f64,
}

fn one() -> f64 {
    1.0
}

/// A scene as its file describes it: typed, `--set` overrides applied, every default the
/// format defines filled in, shapes and lights in file order. It is what the scene *is*
/// (the runtime [`super::Scene`] is built from it), so a run's identity is computed from
/// it (`shard::canonical`), never from how the file was written.
#[derive(Debug, Clone, Serialize)]
pub struct SceneDescription {
    /// The camera.
    pub camera: CameraSpec,
    /// Path length and roulette.
    pub integrator: IntegratorSettings,
    /// Every `[[shape]]`.
    pub shapes: Vec<ShapeSpec>,
    /// Every `[[light]]`.
    pub lights: Vec<LightSpec>,
    /// The `[environment]`, if any (a map file by its name as written; its pixels are in
    /// the runtime scene's [`super::Scene::environment`]).
    pub environment: Option<EnvironmentSpec>,
}

/// The whole file, before the shapes and lights are typed one by one (so that their errors
/// name the shape).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct FileSpec {
    pub(super) camera: CameraSpec,
    #[serde(default)]
    pub(super) integrator: IntegratorSettings,
    #[serde(default)]
    pub(super) shape: Vec<toml::Value>,
    #[serde(default)]
    pub(super) light: Vec<toml::Value>,
    pub(super) environment: Option<EnvironmentSpec>,
}

/// A `toml` deserialisation error (of a `toml::Value`, whose errors have no span) as one
/// line: `path: message`, the path prefixed by `prefix` (the shape's or light's label).
pub(super) fn de_error(prefix: &str, e: toml::de::Error) -> SceneError {
    let msg = e.message().replace('\n', " ");
    let full = join(prefix, &value_path(&e).unwrap_or_default());
    match complaint(&msg) {
        // Name the field itself, as every other error does.
        Complaint::Unknown { field, expected } => SceneError(format!(
            "{}: unknown field ({expected})",
            join(&full, &field)
        )),
        Complaint::Missing(field) => SceneError(format!(
            "{}: must be given, got nothing",
            join(&full, &field)
        )),
        _ if full.is_empty() => SceneError(msg),
        _ => SceneError(format!("{full}: {msg}")),
    }
}
