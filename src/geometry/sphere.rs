//! Ray-sphere intersection, the numerically robust way.
//!
//! The textbook solves `|O + tD - C|^2 = r^2` with `t = (-b +- sqrt(b^2 -
//! 4ac)) / 2a`. That loses most of its digits in two cases a lecture scene
//! can hit: a small sphere far away (`b^2` and `4ac` nearly equal) and a
//! root near zero (`-b` and the square root nearly equal). Ray Tracing Gems
//! chapter 7 (and pbrt-v4) fix both:
//!
//! * the discriminant is computed as `r^2 - |f - (f.d) d|^2` with `f = O -
//!   C`: the squared distance from the centre to the ray's line, which has
//!   no cancellation;
//! * the two roots come from `q = -(f.d) - sign(f.d) sqrt(disc)` as `t0 =
//!   c/q` and `t1 = q` (with `c = f.f - r^2`), so no root is a difference of
//!   two nearly equal numbers.
//!
//! The arithmetic runs in `f64`: `f.f - r^2` for a camera one unit above a
//! sphere of radius 1e6 needs about 40 bits, more than `f32` has. The hit
//! point is then re-projected onto the sphere, `C + (P - C) r / |P - C|`.

use super::{Ray, SurfaceHit, gamma};
use glam::{DVec3, Vec3};

/// The first hit with `0 < t < t_max` of `ray` with the sphere
/// (`center`, `radius`), or `None`. A ray starting inside the sphere hits
/// the far side (the caller face-forwards the normal).
#[must_use]
pub fn intersect_sphere(center: Vec3, radius: f32, ray: &Ray, t_max: f32) -> Option<SurfaceHit> {
    let c = center.as_dvec3();
    let r = f64::from(radius);
    let o = ray.origin.as_dvec3();
    let d = ray.dir.as_dvec3();
    let f = o - c;
    let a = d.length_squared();
    if !(a > 0.0) {
        return None;
    }
    // b' = f.d (the half "b" of the quadratic), l = f - (f.d / a) d.
    let b = f.dot(d);
    let l = f - d * (b / a);
    let disc = r * r - l.length_squared();
    if !(disc >= 0.0) {
        return None;
    }
    // c = |f|^2 - r^2, as (|f| - r)(|f| + r) to keep digits near the surface.
    let fl = f.length();
    let cc = (fl - r) * (fl + r);
    let q = -b - (a * disc).sqrt().copysign(b);
    if q == 0.0 {
        // b = 0 and disc = 0: the origin is the tangent point itself.
        return None;
    }
    let (mut t0, mut t1) = (cc / q, q / a);
    if t0 > t1 {
        std::mem::swap(&mut t0, &mut t1);
    }
    let t_max = f64::from(t_max);
    let t = [t0, t1]
        .into_iter()
        .find(|&t| t > 0.0 && (t as f32) > 0.0 && (t as f32).is_finite() && t < t_max)?;
    let p = o + d * t;
    let radial = p - c;
    let len = radial.length();
    let n = if len > 0.0 { radial / len } else { DVec3::Y };
    let point = c + n * r;
    let point32 = point.as_vec3();
    if !point32.is_finite() {
        return None;
    }
    let error = point32.abs() * gamma(3)
        + Vec3::splat((point.abs().max_element() * 16.0 * f64::EPSILON) as f32)
        + center.abs() * gamma(1);
    // Rounding moves S along the surface too, and over a distance e the
    // sphere curves away from its tangent plane by e^2 / 2r. That is
    // negligible unless the sphere is tiny next to its coordinates, where it
    // exceeds the error along the normal; it is added to every axis (so
    // `offset_distance` includes it), capped at the diameter.
    let curve = (error.as_dvec3().length_squared() / (2.0 * r)).min(2.0 * r) as f32;
    Some(SurfaceHit {
        t: t as f32,
        point: point32,
        normal: n.as_vec3().try_normalize().unwrap_or(Vec3::Y),
        error: error + Vec3::splat(curve),
        raw_length: radius,
        patch: None,
    })
}
