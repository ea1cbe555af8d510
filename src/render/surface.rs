//! The per-pixel steps shared by the renderer and the probe.
//!
//! [`surface_at`] turns a primary ray into S, N and V; [`evaluate_light`]
//! turns one light into L, the angles and the shadow test. The render
//! passes call these for every pixel and the probe calls them for one, so
//! the numbers a student reads are the numbers that made the pixel.

use super::plan::PlannedLight;
use crate::geometry::{self, Ray};
use crate::scene::{LightKind, Model, Object, Scene};
use crate::shading::{self, Incidence, LightGeometry};
use glam::Vec3;

/// A visible surface point and its unit vectors.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfacePoint {
    /// Index of the object hit.
    pub object: usize,
    /// Ray parameter of the hit.
    pub t: f32,
    /// S, on the surface.
    pub point: Vec3,
    /// The surface normal as its formula gives it, before face-forwarding.
    pub geometric_normal: Vec3,
    /// N: the unit normal of the side facing the viewer.
    pub normal: Vec3,
    /// True when the geometric normal was negated to face the viewer.
    pub flipped: bool,
    /// V = (Q - S)/|Q - S|.
    pub view: Vec3,
    /// How far a ray leaving S must start from it to clear S's rounding
    /// error (see [`geometry::leave`]).
    pub offset: f32,
}

/// V = (Q - S)/|Q - S|. If S rounds onto the eye, the reversed ray
/// direction is the only meaningful fallback.
#[inline]
#[must_use]
pub fn view_vector(eye: Vec3, s: Vec3, ray_dir: impl FnOnce() -> Vec3) -> Vec3 {
    (eye - s).try_normalize().unwrap_or_else(|| -ray_dir())
}

/// S, N and V for the primary ray `ray` from `eye`.
#[must_use]
pub fn surface_at(objects: &[Object], eye: Vec3, ray: &Ray) -> Option<SurfacePoint> {
    let hit = geometry::intersect(objects, ray)?;
    let s = hit.surface;
    let view = view_vector(eye, s.point, || ray.dir);
    let normal = geometry::face_forward(s.normal, view);
    Some(SurfacePoint {
        object: hit.object,
        t: s.t,
        point: s.point,
        geometric_normal: s.normal,
        normal,
        flipped: normal != s.normal,
        view,
        offset: geometry::offset_distance(s.error, normal),
    })
}

/// One light evaluated at S.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightEval {
    /// L, Is, attenuation, distance.
    pub incidence: Incidence,
    /// N.L, R, R.V, H, and the cached factors.
    pub geometry: LightGeometry,
    /// The object that blocks the light, when shadows are on and it is blocked.
    pub occluder: Option<usize>,
    /// Whether a shadow ray was cast.
    pub shadow_ray: bool,
}

/// Evaluates `planned` (a light of `scene`) at a surface point given by
/// `point`, unit normal `n` (facing the viewer), `view` and `offset`.
#[must_use]
pub fn evaluate_light(
    scene: &Scene,
    planned: &PlannedLight,
    model: Model,
    point: Vec3,
    n: Vec3,
    view: Vec3,
    offset: f32,
) -> Option<LightEval> {
    let light = scene.lights.get(planned.index)?;
    let inc = shading::incidence(light, point, n)?;
    // A shadow ray is only worth casting where the light could shine: with
    // N.L <= 0 the light adds nothing anyway.
    let n_dot_l = n.dot(inc.l);
    let (occluder, shadow_ray) = if planned.shadows && n_dot_l > 0.0 && !inc.l_fallback {
        let origin = geometry::leave(point, n, offset, inc.l);
        let t_max = match planned.kind {
            // In f64: a light more than ~1.8e19 away would overflow f32 here
            // and let objects beyond the light block it.
            LightKind::Point { position, .. } => {
                ((position.as_dvec3() - origin.as_dvec3()).length() * (1.0 - 1e-6)) as f32
            }
            _ => f32::INFINITY,
        };
        let ray = Ray { origin, dir: inc.l };
        (geometry::occluded(&scene.objects, &ray, t_max), true)
    } else {
        (None, false)
    };
    let visibility = if occluder.is_some() { 0.0 } else { 1.0 };
    let geometry = shading::light_geometry(n, view, inc.l, model, inc.attenuation * visibility);
    Some(LightEval {
        incidence: inc,
        geometry,
        occluder,
        shadow_ray,
    })
}
