//! The per-pixel steps shared by the renderer and the probe.
//!
//! [`surface_at`] turns a primary ray into S, N and V; [`evaluate_light`]
//! turns one light into L, the angles and the shadow test. The render
//! passes call these for every pixel and the probe calls them for one, so
//! the numbers a student reads are the numbers that made the pixel.

use super::plan::PlannedLight;
use crate::geometry::Mesh;
use crate::geometry::{self, Ray};
use crate::pixel::shading::{self, Incidence, LightGeometry};
use crate::scene::{LightKind, Model, NormalMethod, NormalSettings, Scene, ShadingMode, Shape};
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
    /// The triangle and barycentric weights, on a mesh or tessellation.
    pub patch: Option<geometry::Patch>,
}

/// The longest normal the "forgot to normalize" mistake
/// (`[normals] normalize = false`) lights with. A raw normal is as long as
/// its formula makes it (|grad f| of `1e30 (x^2 + y^2 + z^2 - 1)` is 2e30),
/// and `R = 2(N.L)N - L` grows with its square: past about 1e19 it
/// overflows `f32` and R.V becomes NaN. Any length past a thousand already
/// saturates every lit pixel, so a longer one is shortened to this, and
/// the probe says so.
pub const MAX_RAW_NORMAL: f32 = 1e6;

/// V = (Q - S)/|Q - S|. If S rounds onto the eye, the reversed ray
/// direction is the only meaningful fallback.
#[inline]
#[must_use]
pub fn view_vector(eye: Vec3, s: Vec3, ray_dir: impl FnOnce() -> Vec3) -> Vec3 {
    (eye - s).try_normalize().unwrap_or_else(|| -ray_dir())
}

/// S, N and V for the ray `ray` seen from `eye` (the camera's eye for a
/// primary ray, the ray's origin for a reflected one).
#[must_use]
pub fn surface_at(scene: &Scene, eye: Vec3, ray: &Ray) -> Option<SurfacePoint> {
    let hit = scene.objects.intersect(ray)?;
    let s = hit.surface;
    let view = view_vector(eye, s.point, || ray.dir);
    let shape = &scene.objects.get(hit.object)?.shape;
    let settings = &scene.render;
    let sn = shading_normal(shape, &s, settings.shading, &settings.normals);
    let ns = settings.normals;
    // Which side faces the viewer is decided by the geometric normal (for
    // a mesh, the face's); the shading normal follows it.
    // (With the flip mistake, N is reversed and never turned back.)
    let (normal, flipped) = if ns.flip || s.normal.dot(view) < 0.0 {
        (-sn.unit, true)
    } else {
        (sn.unit, false)
    };
    let offset = geometry::offset_distance(s.error, normal);
    let (normal, offset) = if ns.normalize || !(sn.length > 0.0) {
        (normal, offset)
    } else {
        // The "forgot to normalize" mistake: N keeps its raw length (up
        // to MAX_RAW_NORMAL). Rays leaving S are still pushed off by the
        // same distance.
        let length = sn.length.min(MAX_RAW_NORMAL);
        (normal * length, offset / length)
    };
    Some(SurfacePoint {
        object: hit.object,
        t: s.t,
        point: s.point,
        geometric_normal: s.normal,
        normal,
        flipped,
        view,
        offset,
        patch: s.patch,
    })
}

/// The normal the lighting uses, before face-forwarding, and the length
/// it had before normalizing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShadingNormal {
    /// Unit normal.
    pub unit: Vec3,
    /// Length of the raw normal (1 for a normal that is unit by nature).
    pub length: f32,
}

/// The shading normal at a hit: the formula's normal for spheres, planes
/// and implicit surfaces (exact or central-difference gradient); for a
/// mesh or tessellation, the face normal (flat) or the barycentric blend of
/// the corner normals, renormalized (Gouraud and Phong), on the face's side.
#[must_use]
pub fn shading_normal(
    shape: &Shape,
    s: &geometry::SurfaceHit,
    mode: ShadingMode,
    ns: &NormalSettings,
) -> ShadingNormal {
    let exact = ShadingNormal {
        unit: s.normal,
        length: s.raw_length,
    };
    match shape {
        Shape::Implicit(f) if ns.method == NormalMethod::Central => {
            let g = f.central_gradient(s.point.as_dvec3(), ns.step).grad;
            match g.try_normalize().and_then(|n| n.as_vec3().try_normalize()) {
                Some(unit) => ShadingNormal {
                    unit,
                    length: g.length() as f32,
                },
                None => exact,
            }
        }
        Shape::Mesh(m) => mesh_normal(m, s, mode).unwrap_or(exact),
        Shape::Parametric(p) => mesh_normal(&p.mesh, s, mode).unwrap_or(exact),
        _ => exact,
    }
}

fn mesh_normal(m: &Mesh, s: &geometry::SurfaceHit, mode: ShadingMode) -> Option<ShadingNormal> {
    let patch = s.patch?;
    if mode == ShadingMode::Flat {
        return None;
    }
    let (blend, unit) = m.blended_normal(patch)?;
    Some(ShadingNormal {
        unit: unit?,
        length: blend.length(),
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
        (scene.objects.occluded(&ray, t_max), true)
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
