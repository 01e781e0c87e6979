//! A scene's shape with its material and emission.

use crate::tracer::material::Material;
use crate::tracer::shape::Shape;

/// A shape with its material and emission.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneObject {
    /// The shape's name.
    pub name: String,
    /// Geometry.
    pub shape: Shape,
    /// How it reflects.
    pub material: Material,
    /// Emitted radiance along the normal (one-sided).
    pub emission: f64,
}
