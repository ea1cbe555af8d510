//! The shapes a scene is made of, as geometry sees them.

use super::{Implicit, Mesh, Parametric};
use glam::Vec3;
use std::sync::Arc;

/// The geometry of an object.
///
/// Spheres and planes are a few numbers; meshes and the surfaces given by
/// formulas carry their data (triangles, BVH, parsed formulas) behind an
/// `Arc`, so cloning a scene (the app does, for every edit) stays cheap.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// A sphere with centre C and radius r > 0. Normal `(S - C)/r`.
    Sphere {
        /// C
        center: Vec3,
        /// r
        radius: f32,
    },
    /// The plane `A x + B y + C z + D = 0`. Normal `normalize([A, B, C])`.
    Plane {
        /// `[A, B, C, D]`; `(A, B, C)` is non-zero.
        coefficients: [f32; 4],
    },
    /// A triangle mesh (inline, from an OBJ file, or generated). Face normal
    /// `normalize((V1 - V0) x (V2 - V0))`.
    Mesh(Arc<Mesh>),
    /// An implicit surface `f(x, y, z) = 0`. Normal `grad f / |grad f|`.
    Implicit(Arc<Implicit>),
    /// A parametric surface `P(u, v)`. Normal `normalize(dP/du x dP/dv)`.
    Parametric(Arc<Parametric>),
}

impl Shape {
    /// `"sphere"`, `"plane"`, `"mesh"`, `"implicit"` or `"parametric"`, as
    /// in the probe JSON (generated meshes, `tessellated_sphere` and `cube`
    /// in the file, are `"mesh"`).
    #[must_use]
    pub fn kind_name(&self) -> &'static str {
        match self {
            Shape::Sphere { .. } => "sphere",
            Shape::Plane { .. } => "plane",
            Shape::Mesh(_) => "mesh",
            Shape::Implicit(_) => "implicit",
            Shape::Parametric(_) => "parametric",
        }
    }
}

impl AsRef<Shape> for Shape {
    fn as_ref(&self) -> &Shape {
        self
    }
}
