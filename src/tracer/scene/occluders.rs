//! Occluder culling: for each receiving object and light, the objects a shadow ray between
//! them must be tested against.

use super::object::SceneObject;
use crate::tracer::light::Light;
use glam::DVec3;

/// How the candidate lists are indexed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Layout {
    /// One list per receiving object and light: `lists[receiver·lights + light]`.
    PerReceiver {
        /// The number of lights.
        lights: usize,
    },
    /// One list per light, whatever the receiver (tables too large for
    /// [`MAX_OCCLUDER_ENTRIES`]): `lists[light]`.
    PerLight,
}

/// Shadow-ray candidates: for a receiving object and a light, the objects (in object order)
/// that can block a segment from a point of the receiver to a point of the light.
///
/// An object is left out only when it provably cannot block such a segment:
/// - the emitting shape of the light itself (the shadow ray stops at it);
/// - a planar receiver itself (a ray spawned off a plane by
///   [`crate::tracer::ray::offset_ray_origin`] moves away from it);
/// - a planar shape whose plane has the bounding spheres of the receiver and of the light (a
///   point light's position) strictly on the same side, by a margin of `10⁻⁶` of the
///   scene's scale, far above the rounding of spawned origins and of `t_max`: a segment
///   between two points on one side of a plane does not meet it. The environment is never
///   culled this way.
///
/// When the per-receiver table would exceed [`MAX_OCCLUDER_ENTRIES`] (`objects² · lights`),
/// there is one list per light, culling only the light's own shape.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Occluders {
    layout: Layout,
    lists: Vec<Vec<usize>>,
}

impl Occluders {
    /// The candidates of every receiver and light of a scene.
    pub fn new(objects: &[SceneObject], lights: &[Light]) -> Occluders {
        let entries = (objects.len() as u128).pow(2) * lights.len() as u128;
        if entries > MAX_OCCLUDER_ENTRIES as u128 {
            Occluders {
                layout: Layout::PerLight,
                lists: per_light(objects, lights),
            }
        } else {
            Occluders {
                layout: Layout::PerReceiver {
                    lights: lights.len(),
                },
                lists: per_receiver(objects, lights),
            }
        }
    }

    /// The objects a shadow ray from a point of object `receiver` toward light `light` must
    /// be tested against, in object order.
    #[inline]
    pub fn get(&self, receiver: usize, light: usize) -> &[usize] {
        let k = match self.layout {
            Layout::PerReceiver { lights } => receiver * lights + light,
            Layout::PerLight => light,
        };
        &self.lists[k]
    }
}

/// One list per light: every object but the light's own shape.
fn per_light(objects: &[SceneObject], lights: &[Light]) -> Vec<Vec<usize>> {
    lights
        .iter()
        .map(|l| {
            let emitter = match *l {
                Light::Area { object } => Some(object),
                _ => None,
            };
            (0..objects.len()).filter(|&s| Some(s) != emitter).collect()
        })
        .collect()
}

/// One list per receiver and light, `[r·lights.len() + l]`, culled as [`Occluders`] says.
fn per_receiver(objects: &[SceneObject], lights: &[Light]) -> Vec<Vec<usize>> {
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

/// The largest per-receiver shadow-candidate table [`Occluders::new`] builds
/// (`objects² · lights` entries; 8 MB of indices).
pub const MAX_OCCLUDER_ENTRIES: usize = 1 << 20;
