//! Gouraud shading: light the three corners of the triangle, blend the
//! colours.
//!
//! Gouraud (1971) computed the lighting only at the vertices of a polygon
//! mesh, with the vertex normals, and interpolated the resulting colours
//! across each triangle with the barycentric weights `(w0, w1, w2)`:
//!
//! ```text
//! I(S) = w0 I(V0) + w1 I(V1) + w2 I(V2)
//! ```
//!
//! It is cheap, but a highlight that falls inside a triangle (no vertex
//! near it) is lost, and one that falls on a vertex is smeared over every
//! triangle around it. Phong shading fixes this by interpolating the
//! *normals* and lighting every pixel ([`super::surface::shading_normal`]).
//!
//! Each corner is lit exactly as a pixel is (the same
//! [`super::surface::evaluate_light`], shadow rays included), with `V`
//! from the corner to the eye. The normals are taken on the side of the
//! triangle that faces the viewer at S, so a corner shared with a triangle
//! seen from the other side is lit from the right side for each.

use super::plan::Plan;
use super::surface::{self, SurfacePoint};
use crate::geometry::Patch;
use crate::pixel::shading;
use crate::scene::Scene;
use glam::Vec3;

/// One lit corner of the triangle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Corner {
    /// The vertex position.
    pub position: Vec3,
    /// Its normal (on the viewer's side).
    pub normal: Vec3,
    /// V at the vertex.
    pub view: Vec3,
    /// The Phong colour computed there.
    pub color: Vec3,
}

/// A Gouraud-shaded point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GouraudPoint {
    /// The three corners.
    pub corners: [Corner; 3],
    /// The barycentric weights `(w0, w1, w2)`, summing to 1.
    pub weights: [f32; 3],
    /// The blended colour `w0 I0 + w1 I1 + w2 I2`.
    pub color: Vec3,
    /// Shadow rays cast from the corners.
    pub shadow_rays: u64,
}

/// The Gouraud colour at a surface point of object `object`, inside
/// triangle `patch`; `back` when the viewer sees the triangle's back
/// (the normals are negated). `eye` is where V points to.
#[must_use]
pub fn shade(
    scene: &Scene,
    plan: &Plan,
    object: usize,
    patch: Patch,
    back: bool,
    eye: Vec3,
) -> Option<GouraudPoint> {
    let mesh = scene.gouraud_mesh(object)?;
    let tri = patch.triangle as usize;
    let positions = mesh.corners(tri)?;
    let face = *mesh.face_normals.get(tri)?;
    let normals = mesh.corner_normals(tri);
    let m = scene.material_of(object);
    let ia = shading::ambient_strength(&scene.lights);
    let fast_power = scene.render.quality.fast_power;
    let mut shadow_rays = 0;
    let corners = [0, 1, 2].map(|k| {
        let p = positions[k];
        let n = if normals[k].dot(face) < 0.0 {
            -normals[k]
        } else {
            normals[k]
        };
        let n = if back { -n } else { n };
        let v = surface::view_vector(eye, p, || n);
        // A vertex is exact data: its error is the rounding of a few
        // operations on its coordinates.
        let offset = crate::geometry::offset_distance(p.abs() * crate::geometry::gamma(4), n);
        let mut color = shading::ambient(m, ia, plan.terms);
        for planned in &plan.lights {
            if let Some(e) = surface::evaluate_light(scene, planned, plan.model, p, n, v, offset) {
                shadow_rays += u64::from(e.shadow_ray);
                let c = shading::contribution_with(
                    m,
                    e.incidence.strength,
                    e.geometry.factors,
                    plan.terms,
                    fast_power,
                );
                color = shading::accumulate(color, c);
            }
        }
        Corner {
            position: p,
            normal: n,
            view: v,
            color,
        }
    });
    let [b1, b2] = patch.b;
    let weights = [1.0 - b1 - b2, b1, b2];
    let color = corners[0].color * weights[0]
        + corners[1].color * weights[1]
        + corners[2].color * weights[2];
    Some(GouraudPoint {
        corners,
        weights,
        // Not cleaned here: the shade pass counts a non-finite value (there
        // must be none) before the display encoding maps it to a safe byte.
        color,
        shadow_rays,
    })
}

/// [`shade`] at a surface point found by [`surface::surface_at`].
#[must_use]
pub fn shade_point(
    scene: &Scene,
    plan: &Plan,
    sp: &SurfacePoint,
    eye: Vec3,
) -> Option<GouraudPoint> {
    shade(scene, plan, sp.object, sp.patch?, sp.flipped, eye)
}
