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

#[cfg(test)]
mod tests {
    use super::super::testing::{SHADOW, load};
    use super::*;
    use crate::tracer::ray::Ray;
    use crate::tracer::sampling::AreaSampler;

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

    /// Past [`MAX_OCCLUDER_ENTRIES`] there is one list per light, the same for every
    /// receiver: every object but the light's own.
    #[test]
    fn large_scenes_have_one_list_per_light() {
        use super::super::object::SceneObject;
        use crate::tracer::material::{Bsdf, Material};
        use crate::tracer::shape::Shape;
        let n = 1100;
        let objects: Vec<SceneObject> = (0..n)
            .map(|i| SceneObject {
                name: format!("s{i}"),
                shape: Shape::sphere(glam::DVec3::new(i as f64, 0.0, 0.0), 0.1, false).unwrap(),
                material: Material {
                    bsdf: Bsdf::Diffuse { albedo: 0.5 },
                    two_sided: false,
                },
                emission: if i == 3 { 1.0 } else { 0.0 },
            })
            .collect();
        let lights = [Light::Area { object: 3 }];
        assert!(n * n > MAX_OCCLUDER_ENTRIES);
        let occ = Occluders::new(&objects, &lights);
        let want: Vec<usize> = (0..n).filter(|&i| i != 3).collect();
        for r in [0, 3, n - 1] {
            assert_eq!(occ.get(r, 0), want.as_slice());
        }
    }
}
