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
pub(crate) use light_sampling::{area_light_pdf, toward_area_sample};
pub use object::SceneObject;
pub use occluders::{MAX_OCCLUDER_ENTRIES, Occluders};
pub use overrides::{apply_override, parse_value};
pub use spec::{
    CameraSpec, EnvironmentSpec, IntegratorSettings, LightSpec, LightType, MaterialSpec,
    MaterialType, SceneDescription, ShapeSpec, ShapeType,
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
    /// The typed file everything above was built from.
    description: SceneDescription,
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

    /// The scene as its file describes it (typed, overrides applied, defaults filled in).
    #[inline]
    pub fn description(&self) -> &SceneDescription {
        &self.description
    }

    /// The index of the object named `name`.
    pub fn object_index(&self, name: &str) -> Option<usize> {
        self.objects.iter().position(|o| o.name == name)
    }
}

#[cfg(test)]
mod testing {
    //! Scenes the tests of this module's files load.

    use super::{Scene, SceneError};

    /// `experiments/scenes/shadow.toml`.
    pub(super) const SHADOW: &str = include_str!("../../../experiments/scenes/shadow.toml");

    /// `text` loaded with the `--set` assignments `sets`.
    pub(super) fn load(text: &str, sets: &[&str]) -> Result<Scene, SceneError> {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        Scene::from_toml(text, &sets, std::path::Path::new("."))
    }
}
