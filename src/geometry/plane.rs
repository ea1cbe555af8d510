//! Ray-plane intersection for `A x + B y + C z + D = 0`.
//!
//! With `N = (A, B, C)`, a point `O + tD` is on the plane when `N.(O + tD) +
//! D = 0`, so `t = -(N.O + D) / (N.D)`. A ray parallel to the plane has
//! `N.D = 0` (possibly `-0.0`): it never hits, and we return before the
//! division so no infinity or NaN is ever made; a nearly parallel ray whose
//! hit lies beyond the range of `f32` misses too. The hit point is
//! re-projected onto the plane by removing the residual of the equation.

use super::{Ray, SurfaceHit, gamma};
use glam::{DVec3, Vec3};

/// The hit with `0 < t < t_max` of `ray` with the plane `k = [A, B, C, D]`.
#[must_use]
pub fn intersect_plane(k: [f32; 4], ray: &Ray, t_max: f32) -> Option<SurfaceHit> {
    let n = DVec3::new(f64::from(k[0]), f64::from(k[1]), f64::from(k[2]));
    let d0 = f64::from(k[3]);
    let o = ray.origin.as_dvec3();
    let d = ray.dir.as_dvec3();
    let denom = n.dot(d);
    let n2 = n.length_squared();
    if denom == 0.0 || !denom.is_finite() || !(n2 > 0.0) {
        return None;
    }
    let t = -(n.dot(o) + d0) / denom;
    // A hit beyond the range of f32 (a nearly parallel ray: N.D of 1e-45
    // gives t = 1e45) is beyond the representable world: a miss.
    if !(t > 0.0 && (t as f32) > 0.0 && (t as f32).is_finite() && t < f64::from(t_max)) {
        return None;
    }
    let p = o + d * t;
    let point = p - n * ((n.dot(p) + d0) / n2);
    let point32 = point.as_vec3();
    if !point32.is_finite() {
        return None;
    }
    let unit = (n / n2.sqrt()).as_vec3().try_normalize().unwrap_or(Vec3::Y);
    Some(SurfaceHit {
        t: t as f32,
        point: point32,
        normal: unit,
        error: point32.abs() * gamma(3)
            + Vec3::splat((point.abs().max_element() * 16.0 * f64::EPSILON) as f32)
            + Vec3::splat((d0.abs() / n2.sqrt()) as f32 * gamma(2)),
        raw_length: n2.sqrt() as f32,
        patch: None,
    })
}
