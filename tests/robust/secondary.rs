//! Shadow and secondary rays: a ray leaving a surface through
//! `geometry::leave` never hits that surface again (pbrt-v4's
//! "reintersect" tests), for radii 10^U(-4, 4) and coordinates 10^U(-8, 8);
//! and the whole default scene, scaled from 1e-6 to 1e6, renders the same
//! image within one code per channel.
//!
//! Triangles: there is no triangle (mesh) type yet; when one lands, add a
//! third reintersection property here with the same shape as the two below.

use super::strategies::{config, log_point, log_uniform, render_clean, uniform, unit_dir};
use glam::{DVec3, Vec3};
use lightlab::geometry::{
    Ray, SurfaceHit, face_forward, intersect_plane, intersect_sphere, leave, offset_distance,
};
use lightlab::scene::{LightKind, Scene, Shape};
use proptest::prelude::*;

/// The unit f32 direction from `from` towards `to`, computed in f64.
fn aim(from: Vec3, to: DVec3) -> Option<Vec3> {
    (to - from.as_dvec3())
        .try_normalize()
        .and_then(|d| d.as_vec3().try_normalize())
}

/// Directions leaving a hit: the given ones, and two exactly tangent to
/// the surface (`w . n = 0` up to rounding), where the offset side is
/// decided by a sign that may be +-0.
fn leaving_dirs(n: Vec3, random: &[Vec3]) -> Vec<Vec3> {
    let mut out = random.to_vec();
    let t1 = n.any_orthonormal_vector();
    out.push(t1);
    out.push(n.cross(t1).normalize());
    out.push(n);
    out.push(-n);
    out
}

/// Where the ray leaving `h` (seen along `incoming`) in direction `w` starts.
fn start(h: &SurfaceHit, incoming: Vec3, w: Vec3) -> Vec3 {
    let n = face_forward(h.normal, -incoming);
    let o = leave(h.point, n, offset_distance(h.error, n), w);
    assert!(o.is_finite(), "leave() gave {o}");
    o
}

proptest! {
    #![proptest_config(config(512))]

    /// Spheres of radius 10^U(-4, 4) centred at coordinates 10^U(-8, 8): from
    /// any hit, a ray leaving to the outside never hits the sphere again; a
    /// ray leaving to the inside only hits its far side, never S itself.
    #[test]
    fn rays_leaving_a_sphere_never_hit_it_again(
        r_exp in uniform(-4.0, 4.0),
        c in log_point(-8.0, 8.0),
        from in unit_dir(),
        back in log_uniform(0.2, 3.0),
        off in (unit_dir(), uniform(0.0, 0.9)),
        outgoing in prop::collection::vec(unit_dir(), 8),
    ) {
        let r = 10f64.powf(r_exp) as f32;
        let c = c.as_vec3();
        let origin = (c.as_dvec3() + from.as_dvec3() * f64::from(r) * back).as_vec3();
        let target = c.as_dvec3() + off.0.as_dvec3() * off.1 * f64::from(r);
        let Some(dir) = aim(origin, target) else { return Ok(()) };
        let Some(h) = intersect_sphere(c, r, &Ray { origin, dir }, f32::INFINITY) else {
            return Ok(());
        };
        for w in leaving_dirs(h.normal, &outgoing) {
            let o = start(&h, dir, w);
            let again = intersect_sphere(c, r, &Ray { origin: o, dir: w }, f32::INFINITY);
            let cos = f64::from(w.dot(h.normal));
            if cos >= 0.0 {
                prop_assert!(again.is_none(), "outgoing {w} (w.n = {cos:e}) from {h:?} re-hit: {again:?}");
            } else if let Some(a) = again {
                // Inside the sphere: the far side is a chord 2 r |w.n| away.
                let chord = -2.0 * f64::from(r) * cos;
                let slack = 4.0 * f64::from(offset_distance(h.error, h.normal));
                prop_assert!(
                    f64::from(a.t) >= 0.5 * chord - slack,
                    "inward {w}: t = {} but the chord is {chord} (a self-hit)", a.t
                );
            }
        }
    }

    /// Planes with any normal (axes included), coefficients scaled by
    /// 10^U(-4, 4), through points with coordinates 10^U(-8, 8): a ray
    /// leaving a hit in any direction, on either side, never hits the plane
    /// again.
    #[test]
    fn rays_leaving_a_plane_never_hit_it_again(
        normal in unit_dir(),
        scale in log_uniform(-4.0, 4.0),
        p0 in log_point(-8.0, 8.0),
        from in unit_dir(),
        back in log_uniform(-4.0, 4.0),
        outgoing in prop::collection::vec(unit_dir(), 8),
    ) {
        let kn = (normal.as_dvec3() * scale).as_vec3();
        let k = [kn.x, kn.y, kn.z, (-kn.as_dvec3().dot(p0)) as f32];
        let origin = (p0 + from.as_dvec3() * back).as_vec3();
        let Some(dir) = aim(origin, p0) else { return Ok(()) };
        let Some(h) = intersect_plane(k, &Ray { origin, dir }, f32::INFINITY) else {
            return Ok(());
        };
        let exact_n = kn.as_dvec3().normalize();
        let n = face_forward(h.normal, -dir);
        let offset = offset_distance(h.error, n);
        for w in leaving_dirs(h.normal, &outgoing) {
            let o = start(&h, dir, w);
            let again = intersect_plane(k, &Ray { origin: o, dir: w }, f32::INFINITY);
            if w.as_dvec3().dot(exact_n).abs() > 1e-6 {
                prop_assert!(again.is_none(), "plane {k:?}: {w} from {h:?} re-hit: {again:?}");
            } else if let Some(a) = again {
                // Within 1e-6 of the tangent plane the f32 unit normal and the
                // plane's own coefficients may disagree about which side w
                // points to; the ray may then meet the plane far away, but
                // never near S.
                prop_assert!(
                    a.t > 100.0 * offset,
                    "plane {k:?}: grazing {w} from {h:?} re-hit at t = {} (offset {offset})", a.t
                );
            }
        }
    }
}

/// A hand-picked witness that the properties above are not vacuous: rays
/// aimed at tiny spheres far from the origin and at planes through far
/// points do hit, and then do not re-hit.
#[test]
fn reintersection_witnesses_hit_at_extreme_scales() {
    for (c, r) in [
        (Vec3::new(1e8, -1e8, 1e8), 1e4f32),
        (Vec3::new(1e-8, 1e-8, -1e-8), 1e-4),
        (Vec3::new(3e4, 0.0, -2e4), 1e-4),
    ] {
        let origin = c + Vec3::new(0.0, 0.0, 10.0 * r);
        let dir = aim(origin, c.as_dvec3()).expect("distinct points");
        let h = intersect_sphere(c, r, &Ray { origin, dir }, f32::INFINITY)
            .unwrap_or_else(|| panic!("aimed at the centre of ({c}, {r})"));
        for w in leaving_dirs(h.normal, &[Vec3::new(0.6, 0.0, 0.8)]) {
            if w.dot(h.normal) >= 0.0 {
                let o = start(&h, dir, w);
                assert_eq!(
                    intersect_sphere(c, r, &Ray { origin: o, dir: w }, f32::INFINITY),
                    None
                );
            }
        }
    }
}

/// Regression (found by the property above): a unit sphere 2.4e6 from the
/// origin, where f32 coordinates are 0.25 apart. Rounding S sideways put it
/// outside the curved surface by more than the error bound along the
/// normal, so the ray leaving inwards (-N) re-entered the near side at
/// t = 0.03 instead of reaching the far side 2 away. The error bound now
/// includes the curvature term.
#[test]
fn regression_inward_ray_from_a_tiny_sphere_far_away_re_hit_its_near_side() {
    let c = DVec3::new(2_365_180.609_517_897, 1.0, 1.0).as_vec3();
    let r = 1.0f32;
    let from = Vec3::new(-0.671_889_7, -0.740_651_2, 0.0);
    let origin = (c.as_dvec3() + from.as_dvec3() * 159.430_918_436_517_83).as_vec3();
    let target = c.as_dvec3() + Vec3::new(0.251_290_26, -0.967_911_8, 0.0).as_dvec3() * 0.805_146_3;
    let dir = aim(origin, target).expect("distinct points");
    let h = intersect_sphere(c, r, &Ray { origin, dir }, f32::INFINITY).expect("aimed at the disc");
    for w in [-h.normal, h.normal] {
        let o = start(&h, dir, w);
        let again = intersect_sphere(c, r, &Ray { origin: o, dir: w }, f32::INFINITY);
        if w.dot(h.normal) > 0.0 {
            assert_eq!(again, None, "outwards: no hit");
        } else if let Some(a) = again {
            assert!(
                a.t > 1.0,
                "inwards: the far side (2 away), not S: t = {}",
                a.t
            );
        }
    }
}

/// `scene` with every position and size multiplied by `s` (directions, the
/// plane normal and `up` unchanged).
pub fn scaled(scene: &Scene, s: f32) -> Scene {
    let mut out = scene.clone();
    out.camera.eye *= s;
    out.camera.target *= s;
    for o in &mut out.objects {
        match &mut o.shape {
            Shape::Sphere { center, radius } => {
                *center *= s;
                *radius *= s;
            }
            Shape::Plane { coefficients } => coefficients[3] *= s,
            _ => {}
        }
    }
    for l in &mut out.lights {
        if let LightKind::Point { position, .. } = &mut l.kind {
            *position *= s;
        }
    }
    out
}

#[test]
fn the_default_scene_scaled_from_1e_minus_6_to_1e6_renders_the_same_image() {
    let (w, h) = (96, 72);
    for shadows in [false, true] {
        let mut base = crate::util::preset("default");
        base.effects.shadows = shadows;
        let reference = render_clean(&base, w, h, "scale 1");
        for s in [1e-6f32, 1e-3, 1.0, 1e3, 1e6] {
            let what = format!("scale {s:e}, shadows {shadows}");
            let frame = render_clean(&scaled(&base, s), w, h, &what);
            let mut worst = (0u8, 0usize);
            for (i, (a, b)) in frame.rgba.iter().zip(&reference.rgba).enumerate() {
                let d = a.abs_diff(*b);
                if d > worst.0 {
                    worst = (d, i / 4);
                }
            }
            assert!(
                worst.0 <= 1,
                "{what}: pixel ({}, {}) differs by {} codes",
                worst.1 as u32 % w,
                worst.1 as u32 / w,
                worst.0
            );
        }
    }
}
