//! Building a scene: the file's text, overrides applied, typed ([`super::spec`]) and
//! validated into the runtime [`Scene`].

use super::Scene;
use super::error::SceneError;
use super::object::SceneObject;
use super::occluders::Occluders;
use super::overrides::apply_override;
use super::spec::{
    EnvironmentSpec, FileSpec, LightSpec, LightType, MaterialSpec, MaterialType, SceneDescription,
    ShapeSpec, ShapeType, de_error,
};
use crate::error::{ParamError, finite_vec3, in_range, positive};
use crate::tracer::camera::Camera;
use crate::tracer::light::{Environment, EnvironmentMap, Light, LightSelector};
use crate::tracer::material::{Bsdf, Material};
use crate::tracer::sampling::AreaSampler;
use crate::tracer::shape::Shape;
use glam::DVec3;
use std::path::{Path, PathBuf};

/// The first segments of `--set` paths that name a table, which no shape or light may take.
const TABLES: [&str; 3] = ["camera", "integrator", "environment"];

/// Whether `name` can name a shape or light: `--set NAME.key=value` addresses it (a
/// non-empty run of letters, digits, `-` and `_`: no `.`, `=` or space, which the path
/// syntax splits at or trims) and it is not one of the [`TABLES`].
fn addressable(name: &str) -> bool {
    !name.is_empty()
        && name
            .chars()
            .all(|c| c.is_alphanumeric() || c == '-' || c == '_')
        && !TABLES.contains(&name)
}

/// How errors in a raw `[[shape]]` or `[[light]]` name it: by its name where that is
/// addressable, else by `index()` (`shape[2]`).
fn label(raw: &toml::Value, index: impl Fn() -> String) -> String {
    raw.get("name")
        .and_then(|n| n.as_str())
        .filter(|n| addressable(n))
        .map_or_else(index, str::to_string)
}

/// The names of a scene's shapes and lights, one namespace: `--set NAME.key` must find
/// exactly one of them.
#[derive(Default)]
struct Names(std::collections::BTreeSet<String>);

impl Names {
    /// Adds the name of the shape or light labelled `label`: refused when `--set` cannot
    /// address it or another shape or light has it.
    fn add(&mut self, label: &str, name: &str) -> Result<(), SceneError> {
        if !addressable(name) {
            return Err(ParamError::new(
                format!("{label}.name"),
                "a non-empty name of letters, digits, '-' and '_', not camera, integrator or environment",
                format!("{name:?}"),
            )
            .into());
        }
        if !self.0.insert(name.to_string()) {
            return Err(SceneError(format!(
                "{label}.name: must be unique, got {name} twice"
            )));
        }
        Ok(())
    }
}

fn v3(a: [f64; 3]) -> DVec3 {
    DVec3::from_array(a)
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
    /// assert_eq!(s.objects()[0].shape.area(), std::f64::consts::PI * 0.25);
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
        let mut names = Names::default();
        let mut objects = Vec::new();
        let mut shape_specs = Vec::new();
        for (i, raw) in spec.shape.into_iter().enumerate() {
            let label = label(&raw, || format!("shape[{i}]"));
            let s: ShapeSpec = raw.try_into().map_err(|e| de_error(&label, e))?;
            names.add(&label, &s.name)?;
            objects.push(object(&s).map_err(|e| e.within(&format!("{label}.")))?);
            shape_specs.push(s);
        }
        let mut lights = Vec::new();
        for (i, o) in objects.iter().enumerate() {
            if o.emission > 0.0 {
                lights.push(Light::Area { object: i });
            }
        }
        let mut light_specs = Vec::new();
        for (i, raw) in spec.light.into_iter().enumerate() {
            let label = label(&raw, || format!("light[{i}]"));
            let l: LightSpec = raw.try_into().map_err(|e| de_error(&label, e))?;
            light_specs.push(l.clone());
            if let Some(name) = &l.name {
                names.add(&label, name)?;
            }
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
        let environment = match &spec.environment {
            None => None,
            Some(e) => Some(environment(e, dir)?),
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
        let occluders = Occluders::new(&objects, &lights);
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
            occluders,
            description: SceneDescription {
                camera: spec.camera,
                integrator: settings,
                shapes: shape_specs,
                lights: light_specs,
                environment: spec.environment,
            },
        };
        let powers: Vec<f64> = scene.lights.iter().map(|l| scene.light_power(l)).collect();
        scene.selector = LightSelector::new(&powers);
        Ok(scene)
    }
}

fn bounding_sphere(objects: &[SceneObject]) -> (DVec3, f64) {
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

fn object(s: &ShapeSpec) -> Result<SceneObject, ParamError> {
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
    Ok(SceneObject {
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
                let (w, h, data) = crate::tracer::image_io::read_pfm(&path).map_err(|err| {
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
    use super::super::testing::{SHADOW, load};
    use super::*;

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
            crate::tracer::image_io::pfm_bytes(4, 2, &[1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0]);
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
}
