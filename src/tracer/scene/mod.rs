//! Scenes: the scene the integrators trace, read from a TOML file with `--set path=value`
//! overrides addressed by shape name.
//!
//! The format is documented in `docs/scenes.md`. Every error is one line naming the field
//! (`light.radius: must be finite and > 0, got -1`, `camera: unknown field `fov`, …`).
//!
//! - `spec.rs`: the file's format as serde types;
//! - `overrides.rs`: `--set` applied to the file's table;
//! - `build.rs`: the typed file validated into a [`Scene`] ([`Scene::load`],
//!   [`Scene::from_toml`]);
//! - `object.rs`: a shape with its material and emission ([`SceneObject`]);
//! - `occluders.rs`: which objects a shadow ray must be tested against ([`Occluders`]);
//! - `light_sampling.rs`: choosing and sampling the scene's lights, and their densities;
//! - this file: the runtime [`Scene`], its invariants kept by its constructor.

mod build;
mod error;
mod light_sampling;
mod object;
mod occluders;
mod overrides;
mod spec;

pub use build::MAX_EMITTED;
pub use error::SceneError;
pub use object::SceneObject;
pub use occluders::{MAX_OCCLUDER_ENTRIES, Occluders};
pub use overrides::{apply_override, parse_value};
pub use spec::{
    CameraSpec, EnvironmentSpec, IntegratorSettings, LightSpec, LightType, MaterialSpec,
    MaterialType, ShapeSpec, ShapeType,
};

use super::camera::Camera;
use super::light::{Environment, Light, LightSelector};
use super::ray::Ray;
use super::sampling::AreaSampler;
use super::shape::Hit;
use glam::DVec3;

/// A scene ready to trace.
///
/// The camera and the integrator settings constrain nothing else and are public; the
/// objects, the lights and the tables built from them (light of each object, area
/// samplers, occluders, light selection) index each other and are read through accessors,
/// so that they stay consistent with the objects and lights they were built from.
#[derive(Debug, Clone)]
pub struct Scene {
    /// The camera.
    pub camera: Camera,
    /// Path length and roulette settings.
    pub settings: IntegratorSettings,
    /// Every shape.
    objects: Vec<SceneObject>,
    /// Every light: emitting shapes (in object order), then `[[light]]`s, then the
    /// environment.
    lights: Vec<Light>,
    /// The environment, if any (also listed in `lights`).
    environment: Option<Environment>,
    /// Center and radius of a sphere bounding every shape (for environment power).
    bounds: (DVec3, f64),
    /// Chooses lights by power.
    selector: LightSelector,
    /// For each object, its index in `lights` if it emits.
    light_of_object: Vec<Option<usize>>,
    /// The environment's index in `lights`.
    environment_light: Option<usize>,
    /// For each emitting object, its uniform area sampler.
    area_samplers: Vec<Option<AreaSampler>>,
    /// Shadow-ray candidates for each receiving object and light.
    occluders: Occluders,
}

impl Scene {
    /// Every shape, in file order.
    #[inline]
    pub fn objects(&self) -> &[SceneObject] {
        &self.objects
    }

    /// Every light: emitting shapes (in object order), then `[[light]]`s, then the
    /// environment.
    #[inline]
    pub fn lights(&self) -> &[Light] {
        &self.lights
    }

    /// The environment, if any (also listed in [`Scene::lights`]).
    #[inline]
    pub fn environment(&self) -> Option<&Environment> {
        self.environment.as_ref()
    }

    /// The light selection by power.
    #[inline]
    pub fn selector(&self) -> &LightSelector {
        &self.selector
    }

    /// The uniform area sampler of object `object`, if it emits.
    #[inline]
    pub fn area_sampler(&self, object: usize) -> Option<&AreaSampler> {
        self.area_samplers[object].as_ref()
    }

    /// The nearest intersection along `ray` with `t < t_max`, and the object hit.
    #[inline(always)]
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

    /// The objects a shadow ray from a point of object `receiver` toward light `light` must
    /// be tested against, in object order (see [`Occluders`]).
    #[inline]
    pub fn occluders(&self, receiver: usize, light: usize) -> &[usize] {
        self.occluders.get(receiver, light)
    }

    /// The index of the object named `name`.
    pub fn object_index(&self, name: &str) -> Option<usize> {
        self.objects.iter().position(|o| o.name == name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tracer::material::Bsdf;
    use crate::tracer::shape::Shape;
    use std::path::Path;

    const SHADOW: &str = include_str!("../../../experiments/scenes/shadow.toml");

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
