//! Rays, intersections and surface normals.
//!
//! Two questions are asked of geometry, and they are kept apart (as in
//! pbrt-v4): *where does this ray first hit?* ([`intersect`], which returns
//! a full [`Hit`] record) and *is anything in the way?* ([`occluded`], which
//! stops at the first blocker and builds no record). Shadow rays only ask
//! the second.
//!
//! Every hit point is *re-projected* onto its surface (onto the sphere by
//! scaling from the centre, onto the plane by removing the residual of its
//! equation) and carries a bound on its remaining rounding error. Rays that
//! leave the surface start from a point pushed out along the normal by that
//! bound ([`leave`]), so they never re-hit the surface they leave,
//! at any scene scale: a fixed epsilon would be too big for a scene scaled
//! by 1e-6 and too small for one scaled by 1e6.

pub mod accel;
pub mod formula;
pub mod implicit;
pub mod mesh;
pub mod parametric;
mod plane;
mod shape;
mod sphere;

pub use implicit::Implicit;
pub use mesh::{Mesh, MeshSource};
pub use parametric::Parametric;
pub use plane::intersect_plane;
pub use shape::Shape;
pub use sphere::intersect_sphere;

use glam::{DVec3, Vec3};

/// A ray `origin + t * dir` for `t > 0`. `dir` is a unit vector.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// Where the ray starts.
    pub origin: Vec3,
    /// Unit direction.
    pub dir: Vec3,
}

/// Where a ray meets one surface, before face-forwarding.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceHit {
    /// Ray parameter of the hit, `> 0`.
    pub t: f32,
    /// S, re-projected onto the surface.
    pub point: Vec3,
    /// The geometric unit normal as the formula gives it (sphere: outward
    /// `(S - C)/r`; plane: `normalize([A, B, C])`), not yet face-forwarded.
    pub normal: Vec3,
    /// A bound on the absolute rounding error of `point`, per axis.
    pub error: Vec3,
    /// The length of the normal before it was normalized (sphere: r; plane:
    /// |(A, B, C)|; triangle: |(V1 - V0) x (V2 - V0)|; implicit: |grad f|),
    /// for the "forgot to normalize" mistake.
    pub raw_length: f32,
    /// Which triangle, and where in it, for meshes and tessellations.
    pub patch: Option<Patch>,
}

/// A point inside a mesh triangle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Patch {
    /// Index of the (kept) triangle in [`Mesh::triangles`].
    pub triangle: u32,
    /// Barycentric weights `(b1, b2)` of V1 and V2; V0 has `1 - b1 - b2`.
    pub b: [f32; 2],
}

/// The closest hit of a ray in a scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Index of the object that was hit.
    pub object: usize,
    /// The surface data.
    pub surface: SurfaceHit,
}

/// `gamma(n) = n u / (1 - n u)` with `u` the unit roundoff of `f32`: the
/// standard bound on the relative error of `n` rounded operations.
#[must_use]
pub const fn gamma(n: i32) -> f32 {
    let u = f32::EPSILON * 0.5;
    (n as f32 * u) / (1.0 - n as f32 * u)
}

/// Intersects one shape. `t_max` bounds the search (`f32::INFINITY` for none).
#[must_use]
pub fn intersect_shape(shape: &Shape, ray: &Ray, t_max: f32) -> Option<SurfaceHit> {
    match shape {
        &Shape::Sphere { center, radius } => intersect_sphere(center, radius, ray, t_max),
        &Shape::Plane { coefficients } => intersect_plane(coefficients, ray, t_max),
        Shape::Mesh(m) => m.intersect(ray, t_max, false),
        Shape::Parametric(p) => p.mesh.intersect(ray, t_max, false),
        Shape::Implicit(f) => f.intersect(ray, t_max),
    }
}

/// The closest hit with `t > 0` among `objects` (docs/scene-format.md section 3):
/// anything that has a [`Shape`] (a scene's objects); the hit names the
/// object by its index in the list.
#[must_use]
pub fn intersect<O: AsRef<Shape>>(objects: &[O], ray: &Ray) -> Option<Hit> {
    let mut best: Option<Hit> = None;
    let mut t_max = f32::INFINITY;
    for (i, o) in objects.iter().enumerate() {
        if let Some(s) = intersect_shape(o.as_ref(), ray, t_max) {
            t_max = s.t;
            best = Some(Hit {
                object: i,
                surface: s,
            });
        }
    }
    best
}

/// The first object that blocks the segment `origin + t dir`, `0 < t < t_max`
/// (a shadow ray). Returns its index; no hit record is built.
#[must_use]
pub fn occluded<O: AsRef<Shape>>(objects: &[O], ray: &Ray, t_max: f32) -> Option<usize> {
    objects.iter().position(|o| blocks(o.as_ref(), ray, t_max))
}

/// Whether `shape` blocks the segment `origin + t dir`, `0 < t < t_max`.
#[must_use]
pub fn blocks(shape: &Shape, ray: &Ray, t_max: f32) -> bool {
    match shape {
        // Any triangle in the way will do: no search for the closest.
        Shape::Mesh(m) => m.intersect(ray, t_max, true).is_some(),
        Shape::Parametric(p) => p.mesh.intersect(ray, t_max, true).is_some(),
        s => intersect_shape(s, ray, t_max).is_some(),
    }
}

/// The unit vector along `v`, where `wide` is the same vector computed in
/// `f64` (typically the difference of two `f32` points, which can overflow
/// in `f32`). While `v`'s squared length is a normal `f32` (every ordinary
/// case) this is exactly `v.try_normalize()`; beyond that, for vectors
/// longer than about 1.8e19 or shorter than about 1e-19, `wide` is
/// normalized in `f64`, so they keep their direction instead of falling
/// back. `None` only for the zero vector (or a non-finite one).
#[must_use]
pub fn unit_vector(v: Vec3, wide: DVec3) -> Option<Vec3> {
    if v.length_squared().is_normal() {
        v.try_normalize()
    } else {
        wide.try_normalize()
            .and_then(|u| u.as_vec3().try_normalize())
    }
}

/// Face-forwarding (the lecture's "+-"): the normal of the side that faces
/// the viewer, i.e. `n` negated when `n . v < 0`.
#[must_use]
pub fn face_forward(n: Vec3, v: Vec3) -> Vec3 {
    if n.dot(v) < 0.0 { -n } else { n }
}

/// The distance a ray leaving a surface point is pushed off along the unit
/// normal `n`: twice the reach of the point's error box `error` along `n`
/// (pbrt-v4's `OffsetRayOrigin`), plus the smallest normal float so it is
/// never zero.
#[inline]
#[must_use]
pub fn offset_distance(error: Vec3, n: Vec3) -> f32 {
    n.abs().dot(error) * 2.0 + f32::MIN_POSITIVE
}

/// The start of a ray leaving `point` in direction `dir`: pushed `offset`
/// along `n` to the side `dir` points to, then one ulp further away per
/// coordinate so that rounding the sum cannot undo the push. Such a ray
/// never re-hits the surface it leaves, at any scene scale.
#[inline]
#[must_use]
pub fn leave(point: Vec3, n: Vec3, offset: f32, dir: Vec3) -> Vec3 {
    let o = if dir.dot(n) < 0.0 {
        -n * offset
    } else {
        n * offset
    };
    let p = point + o;
    Vec3::new(
        next_away(p.x, o.x),
        next_away(p.y, o.y),
        next_away(p.z, o.z),
    )
}

/// One ulp further in the direction of `sign`.
fn next_away(v: f32, sign: f32) -> f32 {
    if sign > 0.0 {
        next_up(v)
    } else if sign < 0.0 {
        -next_up(-v)
    } else {
        v
    }
}

/// The smallest `f32` greater than `v` (for finite `v`).
#[must_use]
pub fn next_up(v: f32) -> f32 {
    if v.is_nan() || v == f32::INFINITY {
        return v;
    }
    if v == 0.0 {
        return f32::from_bits(1);
    }
    let bits = v.to_bits();
    if v > 0.0 {
        f32::from_bits(bits + 1)
    } else {
        f32::from_bits(bits - 1)
    }
}
