//! Scene files: TOML, typed with serde (`deny_unknown_fields`), `--set path=value`
//! overrides addressed by shape name, and the scene the integrators trace.
//!
//! The format is documented in `docs/scenes.md`. Every error is one line naming the field
//! (`light.radius: must be finite and > 0, got -1`, `camera: unknown field `fov`, …`).

use super::camera::Camera;
use super::light::{Environment, EnvironmentMap, Light, LightSelector};
use super::material::{Bsdf, Material};
use super::ray::Ray;
use super::sampling::AreaSampler;
use super::shape::{Hit, Shape};
use crate::error::{ParamError, finite_vec3, in_range, positive};
use glam::DVec3;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// The `[camera]` table.
#[derive(Debug, Clone, Deserialize)]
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
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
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
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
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
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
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
#[derive(Debug, Clone, Deserialize)]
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
#[derive(Debug, Clone, Deserialize)]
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
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LightType {
    /// An isotropic point light: `position`, `intensity` (W/sr, one channel).
    Point,
}

/// One `[[light]]` (lights that are not shapes).
#[derive(Debug, Clone, Deserialize)]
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
#[derive(Debug, Clone, Deserialize)]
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

/// The whole file, before the shapes and lights are typed one by one (so that their errors
/// name the shape).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileSpec {
    camera: CameraSpec,
    #[serde(default)]
    integrator: IntegratorSettings,
    #[serde(default)]
    shape: Vec<toml::Value>,
    #[serde(default)]
    light: Vec<toml::Value>,
    environment: Option<EnvironmentSpec>,
}

/// A shape with its material and emission.
#[derive(Debug, Clone, PartialEq)]
pub struct Object {
    /// The shape's name.
    pub name: String,
    /// Geometry.
    pub shape: Shape,
    /// How it reflects.
    pub material: Material,
    /// Emitted radiance along the normal (one-sided).
    pub emission: f64,
}

/// A scene ready to trace.
#[derive(Debug, Clone)]
pub struct Scene {
    /// The camera.
    pub camera: Camera,
    /// Path length and roulette settings.
    pub settings: IntegratorSettings,
    /// Every shape.
    pub objects: Vec<Object>,
    /// Every light: emitting shapes (in object order), then `[[light]]`s, then the
    /// environment.
    pub lights: Vec<Light>,
    /// The environment, if any (also listed in `lights`).
    pub environment: Option<Environment>,
    /// Center and radius of a sphere bounding every shape (for environment power).
    pub bounds: (DVec3, f64),
    /// Chooses lights by power.
    pub selector: LightSelector,
    /// For each object, its index in `lights` if it emits.
    pub light_of_object: Vec<Option<usize>>,
    /// The environment's index in `lights`.
    pub environment_light: Option<usize>,
    /// For each emitting object, its uniform area sampler.
    pub area_samplers: Vec<Option<AreaSampler>>,
    /// Shadow-ray candidates, read through [`Scene::occluders`]: `occluders[r·lights.len() + l]`
    /// lists, in object order, the objects that can block a segment from a point of object
    /// `r` to a point of light `l` (see [`shadow_occluders`]); for scenes too large for that
    /// table, one list per light, `occluders[l]`.
    pub occluders: Vec<Vec<usize>>,
}

/// Why a scene could not be loaded: one line naming the file or field.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SceneError(pub String);

impl std::fmt::Display for SceneError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for SceneError {}

impl From<ParamError> for SceneError {
    fn from(e: ParamError) -> Self {
        SceneError(e.to_string())
    }
}

/// A `toml` deserialisation error as one line: `path: message`.
fn de_error(prefix: &str, e: toml::de::Error) -> SceneError {
    let text = e.to_string();
    let mut lines = text.lines();
    let msg = e.message().to_string();
    let path = lines
        .find_map(|l| l.strip_prefix("in `").and_then(|l| l.strip_suffix('`')))
        .map(str::to_string);
    let full = match (prefix.is_empty(), path) {
        (true, Some(p)) => p,
        (true, None) => String::new(),
        (false, Some(p)) => format!("{prefix}.{p}"),
        (false, None) => prefix.to_string(),
    };
    let mut msg = msg.replace('\n', " ");
    let mut full = full;
    // `unknown field `x`, expected one of …`: name the field itself.
    if let Some(rest) = msg.strip_prefix("unknown field `")
        && let Some((field, tail)) = rest.split_once('`')
    {
        full = if full.is_empty() {
            field.to_string()
        } else {
            format!("{full}.{field}")
        };
        let allowed = tail.trim_start_matches(',').trim();
        msg = format!("unknown field ({allowed})");
    }
    // `missing field `x``: name the field, as every other error does.
    if let Some(field) = msg
        .strip_prefix("missing field `")
        .and_then(|r| r.strip_suffix('`'))
    {
        full = if full.is_empty() {
            field.to_string()
        } else {
            format!("{full}.{field}")
        };
        msg = "must be given, got nothing".to_string();
    }
    if full.is_empty() {
        SceneError(msg)
    } else {
        SceneError(format!("{full}: {msg}"))
    }
}

fn v3(a: [f64; 3]) -> DVec3 {
    DVec3::from_array(a)
}

/// Parses a `--set` value: a TOML value (`0.05`, `64`, `true`, `"x"`, `[0, 0, 1]`), else
/// comma-separated numbers (`0,0,3`), else a bare string.
pub fn parse_value(text: &str) -> toml::Value {
    let text = text.trim();
    if let Ok(t) = toml::from_str::<toml::Table>(&format!("v = {text}"))
        && let Some(v) = t.get("v")
    {
        return v.clone();
    }
    let parts: Vec<&str> = text.split(',').collect();
    if parts.len() > 1 {
        let nums: Option<Vec<toml::Value>> = parts
            .iter()
            .map(|p| p.trim().parse::<f64>().ok().map(toml::Value::Float))
            .collect();
        if let Some(nums) = nums {
            return toml::Value::Array(nums);
        }
    }
    toml::Value::String(text.to_string())
}

/// Applies `path=value` to the raw scene table. The first segment names a table
/// (`camera`, `integrator`, `environment`), a shape or a `[[light]]` by name; the rest is
/// the key within it (`light.radius`, `light.material.albedo`, `camera.width`).
pub fn apply_override(table: &mut toml::Table, assignment: &str) -> Result<(), SceneError> {
    let (path, value) = assignment.split_once('=').ok_or_else(|| {
        SceneError(format!(
            "--set: must be path=value (e.g. light.radius=0.05), got {assignment}"
        ))
    })?;
    let path = path.trim();
    let segments: Vec<&str> = path.split('.').collect();
    if segments.len() < 2 || segments.iter().any(|s| s.is_empty()) {
        return Err(SceneError(format!(
            "--set: path must be name.key (e.g. light.radius), got {path}"
        )));
    }
    let value = parse_value(value);
    let head = segments[0];
    let target: &mut toml::Table = match head {
        "camera" | "integrator" | "environment" => table
            .entry(head)
            .or_insert_with(|| toml::Value::Table(toml::Table::new()))
            .as_table_mut()
            .ok_or_else(|| SceneError(format!("{head}: must be a table")))?,
        _ => {
            let names = object_names(table);
            let mut location: Option<(&str, usize)> = None;
            for key in ["shape", "light"] {
                if location.is_none()
                    && let Some(toml::Value::Array(items)) = table.get(key)
                {
                    location = items
                        .iter()
                        .position(|t| t.get("name").and_then(|n| n.as_str()) == Some(head))
                        .map(|i| (key, i));
                }
            }
            let found = location.and_then(|(key, i)| {
                table
                    .get_mut(key)
                    .and_then(|v| v.as_array_mut())
                    .and_then(|a| a.get_mut(i))
                    .and_then(|v| v.as_table_mut())
            });
            found.ok_or_else(|| {
                SceneError(format!(
                    "--set {path}: must start with camera, integrator, environment or a shape or light name ({}), got {head}",
                    names.join(", ")
                ))
            })?
        }
    };
    let mut t = target;
    for seg in &segments[1..segments.len() - 1] {
        t = t
            .entry(*seg)
            .or_insert_with(|| toml::Value::Table(toml::Table::new()))
            .as_table_mut()
            .ok_or_else(|| SceneError(format!("--set {path}: {seg} is not a table")))?;
    }
    t.insert(segments[segments.len() - 1].to_string(), value);
    Ok(())
}

fn object_names(table: &toml::Table) -> Vec<String> {
    let mut names = Vec::new();
    for key in ["shape", "light"] {
        if let Some(toml::Value::Array(items)) = table.get(key) {
            for item in items {
                if let Some(n) = item.get("name").and_then(|n| n.as_str()) {
                    names.push(n.to_string());
                }
            }
        }
    }
    names
}

impl Scene {
    /// Loads the scene file at `path` and applies `overrides` (`path=value`, in order).
    pub fn load(path: &Path, overrides: &[String]) -> Result<Scene, SceneError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| SceneError(format!("{}: cannot read: {e}", path.display())))?;
        let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        Scene::from_toml(&text, overrides, &dir).map_err(|e| {
            if e.0.starts_with("line ") {
                SceneError(format!("{}: {}", path.display(), e.0))
            } else {
                e
            }
        })
    }

    /// Parses scene text; relative file names (environment maps) resolve against `dir`;
    /// `overrides` are `path=value` assignments applied in order ([`apply_override`]).
    ///
    /// # Example
    ///
    /// ```
    /// use mclab::tracer::scene::Scene;
    /// let text = r#"
    /// [camera]
    /// eye = [0.0, -3.0, 1.0]
    /// look_at = [0.0, 0.0, 0.0]
    /// fov_deg = 40.0
    /// width = 4
    /// height = 4
    ///
    /// [[shape]]
    /// name = "lamp"
    /// type = "sphere"
    /// center = [0.0, 0.0, 2.0]
    /// radius = 0.5
    /// emission = 3.0
    /// "#;
    /// let s = Scene::from_toml(text, &["lamp.radius=0.25".into()], ".".as_ref()).unwrap();
    /// assert_eq!(s.objects[0].shape.area(), std::f64::consts::PI * 0.25);
    /// let e = Scene::from_toml(text, &["lamp.radius=-1".into()], ".".as_ref()).unwrap_err();
    /// assert_eq!(e.to_string(), "lamp.radius: must be finite and > 0, got -1");
    /// ```
    pub fn from_toml(text: &str, overrides: &[String], dir: &Path) -> Result<Scene, SceneError> {
        // Errors echo what was given (names, `--set` paths), which may hold line breaks.
        Scene::from_toml_lines(text, overrides, dir)
            .map_err(|e| SceneError(e.0.split_whitespace().collect::<Vec<_>>().join(" ")))
    }

    fn from_toml_lines(text: &str, overrides: &[String], dir: &Path) -> Result<Scene, SceneError> {
        let mut table: toml::Table = toml::from_str(text).map_err(|e| {
            let line = e
                .span()
                .map(|s| text[..s.start.min(text.len())].lines().count().max(1))
                .unwrap_or(0);
            SceneError(format!("line {line}: {}", e.message().replace('\n', " ")))
        })?;
        for o in overrides {
            apply_override(&mut table, o)?;
        }
        let spec: FileSpec = toml::Value::Table(table)
            .try_into()
            .map_err(|e| de_error("", e))?;
        Scene::from_spec(spec, dir)
    }

    fn from_spec(spec: FileSpec, dir: &Path) -> Result<Scene, SceneError> {
        let c = &spec.camera;
        let camera = Camera::look_at(
            v3(c.eye),
            v3(c.look_at),
            v3(c.up),
            c.fov_deg,
            c.width,
            c.height,
        )
        .map_err(|e| e.within("camera."))?;
        let settings = spec.integrator;
        in_range("integrator.max_depth", settings.max_depth as f64, 1.0, 1e6)?;
        let mut objects = Vec::new();
        for (i, raw) in spec.shape.into_iter().enumerate() {
            let label = raw
                .get("name")
                .and_then(|n| n.as_str())
                .map(str::to_string)
                .unwrap_or_else(|| format!("shape[{i}]"));
            let s: ShapeSpec = raw.try_into().map_err(|e| de_error(&label, e))?;
            if objects.iter().any(|o: &Object| o.name == s.name) {
                return Err(SceneError(format!(
                    "{label}.name: must be unique, got {} twice",
                    s.name
                )));
            }
            objects.push(object(&s).map_err(|e| e.within(&format!("{label}.")))?);
        }
        let mut lights = Vec::new();
        for (i, o) in objects.iter().enumerate() {
            if o.emission > 0.0 {
                lights.push(Light::Area { object: i });
            }
        }
        for (i, raw) in spec.light.into_iter().enumerate() {
            let label = raw
                .get("name")
                .and_then(|n| n.as_str())
                .map(str::to_string)
                .unwrap_or_else(|| format!("light[{i}]"));
            let l: LightSpec = raw.try_into().map_err(|e| de_error(&label, e))?;
            let prefix = format!("{label}.");
            match l.kind {
                LightType::Point => lights.push(Light::Point {
                    position: finite_vec3("position", v3(l.position))
                        .map_err(|e| e.within(&prefix))?,
                    intensity: emitted("intensity", l.intensity).map_err(|e| e.within(&prefix))?,
                }),
            }
        }
        let bounds = bounding_sphere(&objects);
        let environment = match spec.environment {
            None => None,
            Some(e) => Some(environment(&e, dir)?),
        };
        let environment_light = environment.as_ref().map(|_| {
            lights.push(Light::Environment);
            lights.len() - 1
        });
        let mut light_of_object = vec![None; objects.len()];
        for (i, l) in lights.iter().enumerate() {
            if let Light::Area { object } = l {
                light_of_object[*object] = Some(i);
            }
        }
        let mut area_samplers = vec![None; objects.len()];
        for (i, o) in objects.iter().enumerate() {
            if o.emission > 0.0 {
                area_samplers[i] = Some(
                    AreaSampler::new(&o.shape).map_err(|e| e.within(&format!("{}.", o.name)))?,
                );
            }
        }
        let mut scene = Scene {
            camera,
            settings,
            objects,
            lights,
            environment,
            bounds,
            selector: LightSelector::new(&[]),
            light_of_object,
            environment_light,
            area_samplers,
            occluders: Vec::new(),
        };
        scene.occluders = shadow_occluders(&scene.objects, &scene.lights);
        let powers: Vec<f64> = scene.lights.iter().map(|l| scene.light_power(l)).collect();
        scene.selector = LightSelector::new(&powers);
        Ok(scene)
    }

    /// The nearest intersection along `ray` with `t < t_max`, and the object hit.
    #[inline]
    pub fn intersect(&self, ray: &Ray, t_max: f64) -> Option<(Hit, usize)> {
        let mut best: Option<(f64, usize)> = None;
        let mut t_max = t_max;
        for (i, o) in self.objects.iter().enumerate() {
            if let Some(t) = o.shape.intersect_t(ray, t_max) {
                t_max = t;
                best = Some((t, i));
            }
        }
        let (t, i) = best?;
        // The full hit record only for the nearest shape.
        Some((self.objects[i].shape.hit_at(ray, t), i))
    }

    /// Whether anything blocks `ray` before `t_max`.
    #[inline]
    pub fn occluded(&self, ray: &Ray, t_max: f64) -> bool {
        self.objects
            .iter()
            .any(|o| o.shape.intersect_t(ray, t_max).is_some())
    }

    /// The objects a shadow ray from a point of object `receiver` toward light `light` must
    /// be tested against (see [`shadow_occluders`]).
    #[inline]
    pub fn occluders(&self, receiver: usize, light: usize) -> &[usize] {
        // One object: both layouts coincide (receiver 0).
        let per_receiver = self.occluders.len() > self.lights.len();
        let k = if per_receiver {
            receiver * self.lights.len() + light
        } else {
            light
        };
        &self.occluders[k]
    }

    /// Whether anything but object `skip` blocks `ray` before `t_max`.
    #[inline]
    pub fn occluded_except(&self, ray: &Ray, t_max: f64, skip: Option<usize>) -> bool {
        self.objects
            .iter()
            .enumerate()
            .any(|(i, o)| Some(i) != skip && o.shape.intersect_t(ray, t_max).is_some())
    }

    /// The index of the object named `name`.
    pub fn object_index(&self, name: &str) -> Option<usize> {
        self.objects.iter().position(|o| o.name == name)
    }
}

/// For every receiving object `r` and light `l`, the objects a shadow ray from `r` to `l`
/// must be tested against, in object order (`result[r·lights.len() + l]`); when that table
/// would exceed [`MAX_OCCLUDER_ENTRIES`] (`objects² · lights`), one list per light
/// (`result[l]`), culling only the light's own shape.
///
/// An object is left out only when it provably cannot block such a segment:
/// - the emitting shape of `l` itself (the shadow ray stops at it);
/// - a planar `r` itself (a ray spawned off a plane by
///   [`crate::tracer::ray::offset_ray_origin`] moves away from it);
/// - a planar shape whose plane has the bounding spheres of `r` and of `l` (a point light's
///   position) strictly on the same side, by a margin of `10⁻⁶` of the scene's scale, far
///   above the rounding of spawned origins and of `t_max`: a segment between two points on
///   one side of a plane does not meet it. The environment is never culled this way.
pub fn shadow_occluders(objects: &[Object], lights: &[Light]) -> Vec<Vec<usize>> {
    let entries = (objects.len() as u128).pow(2) * lights.len() as u128;
    if entries > MAX_OCCLUDER_ENTRIES as u128 {
        return lights
            .iter()
            .map(|l| {
                let emitter = match *l {
                    Light::Area { object } => Some(object),
                    _ => None,
                };
                (0..objects.len()).filter(|&s| Some(s) != emitter).collect()
            })
            .collect();
    }
    let scale = objects
        .iter()
        .map(|o| {
            let (c, r) = o.shape.bounding_sphere();
            c.abs().max_element() + r
        })
        .fold(1.0, f64::max);
    let margin = 1e-6 * scale;
    let mut out = Vec::with_capacity(objects.len() * lights.len());
    for (r, receiver) in objects.iter().enumerate() {
        let rs = receiver.shape.bounding_sphere();
        for light in lights {
            let (ls, emitter) = match *light {
                Light::Area { object } => {
                    (Some(objects[object].shape.bounding_sphere()), Some(object))
                }
                Light::Point { position, .. } => (Some((position, 0.0)), None),
                Light::Environment => (None, None),
            };
            let list = (0..objects.len())
                .filter(|&s| {
                    if Some(s) == emitter {
                        return false;
                    }
                    let Some((c, n)) = objects[s].shape.plane() else {
                        return true;
                    };
                    if s == r {
                        return false;
                    }
                    let Some(ls) = ls else {
                        return true;
                    };
                    let side = |(p, rad): (DVec3, f64)| {
                        let d = (p - c).dot(n);
                        if d > rad + margin {
                            1
                        } else if d < -(rad + margin) {
                            -1
                        } else {
                            0
                        }
                    };
                    let (a, b) = (side(rs), side(ls));
                    !(a != 0 && a == b)
                })
                .collect();
            out.push(list);
        }
    }
    out
}

/// The largest per-receiver shadow-candidate table [`shadow_occluders`] builds
/// (`objects² · lights` entries; 8 MB of indices).
pub const MAX_OCCLUDER_ENTRIES: usize = 1 << 20;

fn bounding_sphere(objects: &[Object]) -> (DVec3, f64) {
    if objects.is_empty() {
        return (DVec3::ZERO, 1.0);
    }
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for o in objects {
        let (c, r) = o.shape.bounding_sphere();
        lo = lo.min(c - DVec3::splat(r));
        hi = hi.max(c + DVec3::splat(r));
    }
    let c = 0.5 * (lo + hi);
    (c, (0.5 * (hi - lo).length()).max(1e-9))
}

/// The largest emission, intensity, environment radiance or scale accepted (and the
/// largest environment radiance after scaling): far above any physical source (the sun's
/// radiance is about `2·10⁷ W/(sr·m²)`), and small enough that the images hold the answer.
/// The variance image is float32 (largest `3.4·10³⁸`) and a pixel's sample variance is at
/// most `(L·g)²` for per-sample estimates `L·g`: `L ≤ 10¹²` leaves `g` up to `1.8·10⁷`
/// (a cosine-weighted or uniform hemisphere estimate has `g ≤ 2`, light sampling `g` of
/// the light's area over its squared distance). At `10³⁰` the variance of a lit pixel is
/// `inf`.
pub const MAX_EMITTED: f64 = 1e12;

/// Checks an emitted quantity: finite, `≥ 0` and `≤` [`MAX_EMITTED`].
fn emitted(name: &str, v: f64) -> Result<f64, ParamError> {
    if v.is_finite() && (0.0..=MAX_EMITTED).contains(&v) {
        Ok(v)
    } else {
        let got = if v.abs() >= 1e16 {
            format!("{v:e}")
        } else {
            v.to_string()
        };
        Err(ParamError::new(name, "finite, >= 0 and <= 1e12", got))
    }
}

fn require<T: Copy>(name: &str, kind: &str, v: Option<T>) -> Result<T, ParamError> {
    v.ok_or_else(|| ParamError::new(name, format!("given for a {kind}"), "nothing"))
}

fn forbid<T>(name: &str, kind: &str, v: &Option<T>) -> Result<(), ParamError> {
    if v.is_some() {
        Err(ParamError::new(
            name,
            format!("absent for a {kind}"),
            "a value",
        ))
    } else {
        Ok(())
    }
}

fn object(s: &ShapeSpec) -> Result<Object, ParamError> {
    let rev = s.reverse_orientation;
    let shape = match s.kind {
        ShapeType::Sphere => {
            let k = "sphere";
            forbid("normal", k, &s.normal)?;
            forbid("edge_u", k, &s.edge_u)?;
            forbid("edge_v", k, &s.edge_v)?;
            forbid("vertices", k, &s.vertices)?;
            Shape::sphere(
                v3(require("center", k, s.center)?),
                require("radius", k, s.radius)?,
                rev,
            )?
        }
        ShapeType::Disk => {
            let k = "disk";
            forbid("edge_u", k, &s.edge_u)?;
            forbid("edge_v", k, &s.edge_v)?;
            forbid("vertices", k, &s.vertices)?;
            Shape::disk(
                v3(require("center", k, s.center)?),
                v3(require("normal", k, s.normal)?),
                require("radius", k, s.radius)?,
                rev,
            )?
        }
        ShapeType::Rectangle => {
            let k = "rectangle";
            forbid("radius", k, &s.radius)?;
            forbid("normal", k, &s.normal)?;
            forbid("vertices", k, &s.vertices)?;
            Shape::rectangle(
                v3(require("center", k, s.center)?),
                v3(require("edge_u", k, s.edge_u)?),
                v3(require("edge_v", k, s.edge_v)?),
                rev,
            )?
        }
        ShapeType::Triangle => {
            let k = "triangle";
            forbid("center", k, &s.center)?;
            forbid("radius", k, &s.radius)?;
            forbid("normal", k, &s.normal)?;
            forbid("edge_u", k, &s.edge_u)?;
            forbid("edge_v", k, &s.edge_v)?;
            let v = require("vertices", k, s.vertices)?;
            Shape::triangle([v3(v[0]), v3(v[1]), v3(v[2])], rev)?
        }
    };
    let emission = emitted("emission", s.emission)?;
    let material = match &s.material {
        None => Material {
            bsdf: Bsdf::Diffuse { albedo: 0.0 },
            two_sided: false,
        },
        Some(m) => material(m).map_err(|e| e.within("material."))?,
    };
    Ok(Object {
        name: s.name.clone(),
        shape,
        material,
        emission,
    })
}

fn material(m: &MaterialSpec) -> Result<Material, ParamError> {
    let albedo = |default: Option<f64>| -> Result<f64, ParamError> {
        let a = m
            .albedo
            .or(default)
            .ok_or_else(|| ParamError::new("albedo", "given, in [0, 1]", "nothing"))?;
        in_range("albedo", a, 0.0, 1.0)
    };
    let bsdf = match m.kind {
        MaterialType::Diffuse => {
            forbid("exponent", "diffuse material", &m.exponent)?;
            forbid("ior", "diffuse material", &m.ior)?;
            Bsdf::Diffuse {
                albedo: albedo(None)?,
            }
        }
        MaterialType::Phong => {
            forbid("ior", "phong material", &m.ior)?;
            let exponent = m
                .exponent
                .ok_or_else(|| ParamError::new("exponent", "given, >= 0", "nothing"))?;
            Bsdf::Phong {
                albedo: albedo(Some(1.0))?,
                exponent: in_range("exponent", exponent, 0.0, crate::warp::lobe::MAX_EXPONENT)?,
            }
        }
        MaterialType::Mirror => {
            forbid("exponent", "mirror material", &m.exponent)?;
            forbid("ior", "mirror material", &m.ior)?;
            Bsdf::Mirror {
                albedo: albedo(Some(1.0))?,
            }
        }
        MaterialType::Dielectric => {
            forbid("exponent", "dielectric material", &m.exponent)?;
            forbid("albedo", "dielectric material", &m.albedo)?;
            let ior = m
                .ior
                .ok_or_else(|| ParamError::new("ior", "given, > 0", "nothing"))?;
            Bsdf::Dielectric {
                ior: in_range("ior", positive("ior", ior)?, 1e-3, 1e3)?,
            }
        }
    };
    Ok(Material {
        bsdf,
        two_sided: m.two_sided,
    })
}

fn environment(e: &EnvironmentSpec, dir: &Path) -> Result<Environment, SceneError> {
    let scale = emitted("environment.scale", e.scale)?;
    match (&e.radiance, &e.map) {
        (Some(r), None) => Ok(Environment::constant(emitted(
            "environment.radiance·scale",
            emitted("environment.radiance", *r)? * scale,
        )?)),
        (None, Some(m)) => {
            let map = if let Some(name) = m.strip_prefix("procedural:") {
                EnvironmentMap::procedural(name).ok_or_else(|| {
                    SceneError(format!(
                        "environment.map: must be a PFM file or procedural:sky, got {m}"
                    ))
                })?
            } else {
                let path: PathBuf = dir.join(m);
                let (w, h, data) = super::image_io::read_pfm(&path).map_err(|err| {
                    SceneError(format!(
                        "environment.map: must be a readable PFM file, got {m} ({err})"
                    ))
                })?;
                EnvironmentMap::new(w, h, data).map_err(|e| e.within("environment."))?
            };
            let peak = map.data.iter().copied().fold(0.0, f64::max);
            emitted("environment.map·scale (its largest value)", peak * scale)?;
            Environment::map(map, scale).map_err(|e| SceneError(e.to_string()))
        }
        (Some(_), Some(_)) => Err(SceneError(
            "environment: must have one of radiance or map, got both".into(),
        )),
        (None, None) => Err(SceneError(
            "environment: must have one of radiance or map, got neither".into(),
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SHADOW: &str = include_str!("../../experiments/scenes/shadow.toml");

    fn load(text: &str, sets: &[&str]) -> Result<Scene, SceneError> {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        Scene::from_toml(text, &sets, Path::new("."))
    }

    #[test]
    fn shadow_scene_is_as_specified() {
        let s = load(SHADOW, &[]).unwrap();
        assert_eq!(s.objects.len(), 3);
        let names: Vec<&str> = s.objects.iter().map(|o| o.name.as_str()).collect();
        assert_eq!(names, ["ground", "blocker", "light"]);
        assert_eq!(s.objects[0].shape.area(), 1600.0);
        assert_eq!(s.objects[1].shape.area(), 1.0);
        assert!(s.objects[1].material.two_sided);
        assert_eq!(
            s.objects[2].shape,
            Shape::disk(DVec3::new(0.0, 0.0, 3.0), -DVec3::Z, 0.5, false).unwrap()
        );
        assert_eq!(s.objects[2].emission, 10.0);
        assert_eq!(s.lights, vec![Light::Area { object: 2 }]);
        assert_eq!((s.camera.width, s.camera.height), (256, 256));
    }

    /// Shadow rays in `shadow.toml`: from the ground only the blocker can occlude; from the
    /// blocker (its plane and the ground's have the blocker and the light on one side)
    /// nothing can.
    #[test]
    fn shadow_candidates_of_the_shadow_scene() {
        let s = load(SHADOW, &[]).unwrap();
        assert_eq!(s.occluders(0, 0), [1]);
        assert_eq!(s.occluders(1, 0), [] as [usize; 0]);
        assert_eq!(s.occluders(2, 0), [] as [usize; 0]);
    }

    /// Culling is conservative: every segment between random points of a receiver and of a
    /// light that an object blocks has that object among the candidates — for area and
    /// point lights, with spheres, disks, parallelograms and triangles in every pose.
    #[test]
    fn culled_objects_never_block() {
        use crate::points::stream::{batch_rng, uniform};
        use glam::DVec2;
        let text = r#"
            [camera]
            eye = [0.0, -4.0, 2.6]
            look_at = [0.0, 0.0, 0.0]
            fov_deg = 45.0
            width = 8
            height = 8
            [[shape]]
            name = "ground"
            type = "rectangle"
            center = [0.0, 0.0, 0.0]
            edge_u = [4.0, 0.0, 0.0]
            edge_v = [0.0, 4.0, 0.0]
            [[shape]]
            name = "wall"
            type = "triangle"
            vertices = [[-1.0, 1.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.2, 2.0]]
            [[shape]]
            name = "ball"
            type = "sphere"
            center = [0.5, -0.5, 0.6]
            radius = 0.3
            [[shape]]
            name = "lamp"
            type = "disk"
            center = [0.0, 0.0, 3.0]
            normal = [0.2, 0.1, -1.0]
            radius = 0.5
            emission = 5.0
            [[shape]]
            name = "panel"
            type = "rectangle"
            center = [-1.5, 0.0, 1.0]
            edge_u = [0.0, 1.0, 0.0]
            edge_v = [0.0, 0.0, 1.0]
            emission = 2.0
            [[light]]
            type = "point"
            position = [1.0, -1.0, 1.5]
            intensity = 3.0
        "#;
        let s = load(text, &[]).unwrap();
        let mut rng = batch_rng(0x5eed_0cc1, 0);
        let mut u2 = || DVec2::new(uniform(&mut rng), uniform(&mut rng));
        let mut blocked = 0;
        for (r, o) in s.objects.iter().enumerate() {
            let on_r = AreaSampler::new(&o.shape).unwrap();
            for (l, light) in s.lights.iter().enumerate() {
                let cands = s.occluders(r, l);
                for _ in 0..2000 {
                    let p = on_r.sample(u2()).0;
                    let (q, emitter) = match *light {
                        Light::Area { object } => (
                            s.area_samplers[object].unwrap().sample(u2()).0,
                            Some(object),
                        ),
                        Light::Point { position, .. } => (position, None),
                        Light::Environment => unreachable!(),
                    };
                    let d = q - p;
                    let dist = d.length();
                    if dist == 0.0 {
                        continue;
                    }
                    let ray = Ray::new(p, d / dist);
                    for (k, b) in s.objects.iter().enumerate() {
                        if k == r || Some(k) == emitter {
                            continue;
                        }
                        if b.shape.intersect_t(&ray, dist * (1.0 - 1e-9)).is_some() {
                            blocked += 1;
                            assert!(
                                cands.contains(&k),
                                "{} blocks {} → light {l}",
                                b.name,
                                o.name
                            );
                        }
                    }
                }
            }
        }
        assert!(
            blocked > 1000,
            "too few blocked segments to be a test: {blocked}"
        );
    }

    #[test]
    fn overrides_address_shapes_by_name() {
        let s = load(
            SHADOW,
            &[
                "light.radius=0.05",
                "camera.width=64",
                "blocker.material.albedo=0.25",
                "light.center=0,0,2",
            ],
        )
        .unwrap();
        assert_eq!(s.camera.width, 64);
        assert_eq!(
            s.objects[2].shape,
            Shape::disk(DVec3::new(0.0, 0.0, 2.0), -DVec3::Z, 0.05, false).unwrap()
        );
        assert_eq!(s.objects[1].material.bsdf, Bsdf::Diffuse { albedo: 0.25 });
    }

    /// Every error is one line naming the field.
    #[test]
    fn errors_are_one_line_and_name_the_field() {
        let cases: &[(&[&str], &str)] = &[
            (&["light.radius=-1"], "light.radius: must be finite and > 0"),
            (
                &["light.radius=nan"],
                "light.radius: must be finite and > 0",
            ),
            (&["light.colour=1"], "light.colour"),
            (&["camera.fov=3"], "camera"),
            (&["camera.width=0"], "camera.width"),
            (&["nothing.radius=1"], "--set nothing.radius"),
            (&["light.radius"], "--set"),
            (&["light.radius=\"big\""], "light.radius"),
            (&["ground.radius=1"], "ground.radius: must be absent"),
            (
                &["blocker.material.type=\"velvet\""],
                "blocker.material.type",
            ),
            (&["blocker.material.albedo=1.5"], "blocker.material.albedo"),
            (&["ground.edge_v=40,0,0"], "ground.edge_v"),
            (&["environment.radiance=-1"], "environment.radiance"),
            (&["integrator.depth=3"], "integrator"),
        ];
        for (sets, expected) in cases {
            let e = load(SHADOW, sets).unwrap_err().0;
            assert!(!e.contains('\n'), "{sets:?}: multi-line {e:?}");
            assert!(e.contains(expected), "{sets:?}: {e:?} lacks {expected:?}");
        }
        let e = load("[camera]\nfoo = 1\n", &[]).unwrap_err().0;
        assert!(e.contains("camera") && !e.contains('\n'), "{e}");
        let e = load("[camera\n", &[]).unwrap_err().0;
        assert!(e.starts_with("line 1") && !e.contains('\n'), "{e}");
    }

    #[test]
    fn environment_map_from_a_pfm_file() {
        let dir = std::env::temp_dir().join(format!("mclab-scene-pfm-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        // 4 × 2: the upper row 1, the lower row 0 (a sky over a black ground).
        let bytes =
            super::super::image_io::pfm_bytes(4, 2, &[1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0]);
        std::fs::write(dir.join("sky.pfm"), bytes).unwrap();
        let text = format!(
            "{}\n[environment]\nmap = \"sky.pfm\"\nscale = 2.0\n",
            SHADOW
        );
        let s = Scene::from_toml(&text, &[], &dir).unwrap();
        let env = s.environment.as_ref().unwrap();
        assert_eq!(env.radiance(DVec3::Z), 2.0);
        assert_eq!(env.radiance(-DVec3::Z), 0.0);
        // ∫L dω = 2 · 2π (the upper hemisphere).
        assert!((env.integral() - 4.0 * std::f64::consts::PI).abs() < 1e-12);
        assert_eq!(s.lights.len(), 2);
        let e = Scene::from_toml(&text.replace("sky.pfm", "missing.pfm"), &[], &dir).unwrap_err();
        assert!(
            e.0.starts_with("environment.map: must be a readable PFM file"),
            "{e}"
        );
        assert!(!e.0.contains('\n'));
    }

    #[test]
    fn value_parsing() {
        assert_eq!(parse_value("64"), toml::Value::Integer(64));
        assert_eq!(parse_value("0.05"), toml::Value::Float(0.05));
        assert_eq!(
            parse_value("0,0,3"),
            toml::Value::Array(vec![0.0.into(), 0.0.into(), 3.0.into()])
        );
        assert_eq!(parse_value("sky"), toml::Value::String("sky".into()));
    }
}
