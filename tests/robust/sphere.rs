//! Ray-sphere hard cases: a small sphere far away, a camera one unit above a
//! sphere of radius 1e6, rays within a few ulp of the silhouette, and a
//! camera inside the sphere.
//!
//! Each result is compared with [`reference_t`], an independent `f64`
//! solution (the geometric form: closest approach, then half-chord) of the
//! same `f32` inputs, so the only difference measured is the production
//! code's own rounding.

use super::strategies::{
    assert_frame_clean, assert_probe_finite, basis, config, ulps, uniform, unit_dir,
};
use glam::{DVec3, Vec3};
use lightlab::geometry::{Ray, SurfaceHit, intersect_sphere};
use lightlab::probe::probe;
use lightlab::render::Renderer;
use lightlab::scene::{Camera, Effects, Light, Material, Object, RenderSettings, Scene, Shape};
use proptest::prelude::*;

/// The first root `t > 0` of `|o + t d - c| = r` in `f64` (d as given, not
/// renormalized), and the relative discriminant `(r^2 - dist^2) / r^2`,
/// where `dist` is the distance from the centre to the ray's line: positive
/// for a hit, negative for a miss, near 0 at the silhouette.
pub fn reference_t(c: DVec3, r: f64, o: DVec3, d: DVec3) -> (Option<f64>, f64) {
    let a = d.length_squared();
    let oc = c - o;
    let tca = oc.dot(d) / a;
    let closest = oc - d * tca;
    let h2 = r * r - closest.length_squared();
    let margin = h2 / (r * r);
    if h2 < 0.0 {
        return (None, margin);
    }
    let thc = (h2 / a).sqrt();
    let t = [tca - thc, tca + thc].into_iter().find(|&t| t > 0.0);
    (t, margin)
}

fn d3(v: Vec3) -> DVec3 {
    v.as_dvec3()
}

/// Every field of a hit is finite, `t > 0`, and the normal is a unit vector.
#[track_caller]
fn assert_hit_sane(h: &SurfaceHit) {
    assert!(h.t.is_finite() && h.t > 0.0, "t = {}", h.t);
    assert!(h.point.is_finite(), "point = {}", h.point);
    assert!(h.error.is_finite(), "error = {}", h.error);
    assert!(
        h.normal.is_finite() && (h.normal.length() - 1.0).abs() < 1e-5,
        "normal = {}",
        h.normal
    );
}

fn shoot(c: Vec3, r: f32, origin: Vec3, dir: Vec3) -> Option<SurfaceHit> {
    let h = intersect_sphere(c, r, &Ray { origin, dir }, f32::INFINITY);
    if let Some(h) = &h {
        assert_hit_sane(h);
    }
    h
}

/// The unit `f32` direction from `from` towards `to` (computed in `f64`).
fn aim(from: Vec3, to: DVec3) -> Vec3 {
    (to - d3(from)).normalize().as_vec3().normalize()
}

proptest! {
    #![proptest_config(config(256))]

    /// A sphere of radius r seen from 1e2 r to 1e5 r away (the sphere near
    /// the origin, the camera far out): the hit point lies within 1e-3 r of
    /// the surface, and t agrees with the f64 reference to 1e-5 (relative)
    /// up to a distance of 1e3 r, and to 1e-4 beyond.
    #[test]
    fn small_sphere_far_away(
        ratio_exp in uniform(2.0, 5.0),
        r_exp in uniform(-4.0, 4.0),
        offset in (uniform(-1.0, 1.0), uniform(-1.0, 1.0), uniform(-1.0, 1.0)),
        view in unit_dir(),
        spot in (uniform(0.0, 0.9), uniform(0.0, std::f64::consts::TAU)),
    ) {
        let r = 10f64.powf(r_exp);
        let ratio = 10f64.powf(ratio_exp);
        let c = (DVec3::new(offset.0, offset.1, offset.2) * r).as_vec3();
        let r32 = r as f32;
        let eye = (d3(c) + d3(view) * ratio * r).as_vec3();
        let (u, v) = basis(d3(view));
        let target = d3(c) + (u * spot.1.cos() + v * spot.1.sin()) * spot.0 * r;
        let dir = aim(eye, target);
        let hit = shoot(c, r32, eye, dir).expect("the ray aims inside the disc: it must hit");
        let r64 = f64::from(r32);
        let off = ((d3(hit.point) - d3(c)).length() - r64).abs();
        prop_assert!(off <= 1e-3 * r64, "hit point {} from the surface (r = {r64})", off);
        let (t_ref, _) = reference_t(d3(c), r64, d3(eye), d3(dir));
        let t_ref = t_ref.expect("the reference hits too");
        let rel = (f64::from(hit.t) - t_ref).abs() / t_ref;
        let tol = if ratio <= 1e3 { 1e-5 } else { 1e-4 };
        prop_assert!(rel <= tol, "t = {}, reference {t_ref}, relative error {rel:e}", hit.t);
    }

    /// The same sphere far from the origin, seen from near the origin. The
    /// hit point must be within 1e-3 r of the surface plus what storing S in
    /// f32 costs (half an ulp of its largest coordinate per axis); that part
    /// grows with the coordinates, which is what the "features much smaller
    /// than coordinates" warning tells the teacher.
    #[test]
    fn small_sphere_far_from_the_origin(
        ratio_exp in uniform(2.0, 5.0),
        r_exp in uniform(-4.0, 4.0),
        eye in (uniform(-1.0, 1.0), uniform(-1.0, 1.0), uniform(-1.0, 1.0)),
        view in unit_dir(),
        spot in (uniform(0.0, 0.9), uniform(0.0, std::f64::consts::TAU)),
    ) {
        let r = 10f64.powf(r_exp);
        let ratio = 10f64.powf(ratio_exp);
        let eye = (DVec3::new(eye.0, eye.1, eye.2) * r).as_vec3();
        let c = (d3(eye) + d3(view) * ratio * r).as_vec3();
        let r32 = r as f32;
        let (u, v) = basis(d3(view));
        let target = d3(c) + (u * spot.1.cos() + v * spot.1.sin()) * spot.0 * r;
        let dir = aim(eye, target);
        let hit = shoot(c, r32, eye, dir).expect("the ray aims inside the disc: it must hit");
        let r64 = f64::from(r32);
        let storage = 3f64.sqrt() * f64::from(hit.point.abs().max_element()) * 2f64.powi(-24);
        let off = ((d3(hit.point) - d3(c)).length() - r64).abs();
        prop_assert!(off <= 1e-3 * r64 + storage, "hit point {off} from the surface (r = {r64})");
        let (t_ref, _) = reference_t(d3(c), r64, d3(eye), d3(dir));
        let t_ref = t_ref.expect("the reference hits too");
        let rel = (f64::from(hit.t) - t_ref).abs() / t_ref;
        let tol = if ratio <= 1e3 { 1e-5 } else { 1e-4 };
        prop_assert!(rel <= tol, "t = {}, reference {t_ref}, relative error {rel:e}", hit.t);
    }

    /// A camera one unit above a sphere of radius 1e6 (the lecture's "flat
    /// Earth"): `|f|^2 - r^2` needs about 40 bits. Every ray the reference
    /// sees hitting (outside a 1e-6 band at the horizon) hits with t within
    /// 1e-4 relative; every ray it sees missing misses.
    #[test]
    fn camera_one_unit_above_a_huge_sphere(
        dir in unit_dir(),
        centred_at_origin in any::<bool>(),
    ) {
        let r = 1e6f32;
        let (c, eye) = if centred_at_origin {
            (Vec3::ZERO, Vec3::new(0.0, 1e6 + 1.0, 0.0))
        } else {
            (Vec3::new(0.0, -1e6, 0.0), Vec3::new(0.0, 1.0, 0.0))
        };
        let hit = shoot(c, r, eye, dir);
        let (t_ref, margin) = reference_t(d3(c), f64::from(r), d3(eye), d3(dir));
        match t_ref {
            Some(t_ref) if margin > 1e-6 => {
                let hit = hit.expect("the reference hits: production must hit");
                let rel = (f64::from(hit.t) - t_ref).abs() / t_ref;
                prop_assert!(rel <= 1e-4, "t = {}, reference {t_ref}, relative error {rel:e}", hit.t);
            }
            None if margin < -1e-6 => prop_assert!(hit.is_none(), "reference misses, got {hit:?}"),
            _ => {} // inside the band at the horizon: either answer is right
        }
    }

    /// Rays within a few ulp of the silhouette, in any orientation and at
    /// distances of 3 to 1e3 radii: never NaN; outside a band of 1e-9
    /// (relative discriminant, from the f64 reference on the very same f32
    /// inputs) the answer is the reference's.
    #[test]
    fn tangent_rays_in_any_orientation(
        c in (uniform(-1e3, 1e3), uniform(-1e3, 1e3), uniform(-1e3, 1e3)),
        r_exp in uniform(-3.0, 3.0),
        dir in unit_dir(),
        angle in uniform(0.0, std::f64::consts::TAU),
        k in -8i32..=8,
        dist_exp in uniform(0.5, 3.0),
    ) {
        let r = 10f64.powf(r_exp) as f32;
        let c = DVec3::new(c.0, c.1, c.2).as_vec3();
        let d = d3(dir);
        let (u, v) = basis(d);
        let b = f64::from(ulps(r, k));
        let origin = (d3(c) + (u * angle.cos() + v * angle.sin()) * b
            - d * f64::from(r) * 10f64.powf(dist_exp))
        .as_vec3();
        let hit = shoot(c, r, origin, dir);
        let (_, margin) = reference_t(d3(c), f64::from(r), d3(origin), d);
        if margin > 1e-9 {
            prop_assert!(hit.is_some(), "margin {margin:e}: must hit");
        } else if margin < -1e-9 {
            prop_assert!(hit.is_none(), "margin {margin:e}: must miss, got {hit:?}");
        }
    }

    /// A ray starting inside the sphere (at any scale, the centre up to 1e3
    /// radii from the origin) hits the far side: t > 0 and at most the
    /// diameter, the point on the surface, t as the reference's.
    #[test]
    fn camera_inside_the_sphere(
        r_exp in uniform(-4.0, 4.0),
        c in (uniform(-1e3, 1e3), uniform(-1e3, 1e3), uniform(-1e3, 1e3)),
        where_inside in unit_dir(),
        depth in uniform(0.0, 0.99),
        dir in unit_dir(),
    ) {
        let r = 10f64.powf(r_exp);
        let c = (DVec3::new(c.0, c.1, c.2) * r).as_vec3();
        let r32 = r as f32;
        let r = f64::from(r32);
        let origin = (d3(c) + d3(where_inside) * depth * r).as_vec3();
        prop_assert!((d3(origin) - d3(c)).length() < r * 0.995, "the origin is inside");
        let hit = shoot(c, r32, origin, dir).expect("from inside, a ray always hits");
        prop_assert!(f64::from(hit.t) <= 2.0 * r * (1.0 + 1e-5), "t = {} > diameter", hit.t);
        let storage = 3f64.sqrt() * f64::from(hit.point.abs().max_element()) * 2f64.powi(-23);
        let off = ((d3(hit.point) - d3(c)).length() - r).abs();
        prop_assert!(off <= 1e-5 * r + storage, "hit point {off} from the surface");
        let (t_ref, _) = reference_t(d3(c), r, d3(origin), d3(dir));
        let t_ref = t_ref.expect("the reference hits from inside");
        let err = (f64::from(hit.t) - t_ref).abs();
        prop_assert!(err <= 1e-5 * t_ref + 1e-5 * r, "t = {}, reference {t_ref}", hit.t);
    }
}

/// Axis-aligned rays at ulp steps around the silhouette, where the exact
/// answer is known: the ray (h, 0, 0) + t (0, 0, -1) touches a sphere of
/// radius r at (0, 0, -D) exactly when |h| <= r. The production code's
/// discriminant is exact here, so it must answer exactly, for every step.
#[test]
fn tangent_rays_at_ulp_steps_of_the_silhouette() {
    for r in [1.0f32, 0.7, 1e-3, 1e3, 3.3e4] {
        for dist in [3.0f32, 1e2, 1e4] {
            let c = Vec3::new(0.0, 0.0, -dist * r);
            for k in -8..=8 {
                let h = ulps(r, k);
                for origin in [
                    Vec3::new(h, 0.0, 0.0),
                    Vec3::new(-h, 0.0, 0.0),
                    Vec3::new(0.0, h, 0.0),
                    Vec3::new(0.0, -h, 0.0),
                ] {
                    let hit = shoot(c, r, origin, Vec3::NEG_Z);
                    assert_eq!(
                        hit.is_some(),
                        h <= r,
                        "r = {r}, h = r {k:+} ulp, origin {origin}: {hit:?}"
                    );
                }
            }
        }
    }
}

/// Straight down from one unit above a sphere of radius 1e6: t = 1.
#[test]
fn camera_one_unit_above_a_huge_sphere_looking_down() {
    for (c, eye) in [
        (Vec3::ZERO, Vec3::new(0.0, 1e6 + 1.0, 0.0)),
        (Vec3::new(0.0, -1e6, 0.0), Vec3::new(0.0, 1.0, 0.0)),
    ] {
        let hit = shoot(c, 1e6, eye, Vec3::NEG_Y).expect("straight down hits");
        assert!((hit.t - 1.0).abs() <= 1e-4, "t = {}", hit.t);
        assert!((hit.point - (c + Vec3::Y * 1e6)).abs().max_element() <= 0.07);
    }
}

/// A scene seen from inside a sphere: every pixel hits it at t > 0, the
/// probe's normal faces the viewer (N.V >= 0) and is reported as flipped,
/// and the frame is clean (with and without shadows).
#[test]
fn camera_inside_the_sphere_sees_a_face_forwarded_normal() {
    let mut scene = Scene {
        camera: Camera {
            eye: Vec3::new(1.0, 2.0, 3.0),
            target: Vec3::new(0.0, 0.0, -5.0),
            up: Vec3::Y,
            fov_y: 60.0,
        },
        render: RenderSettings::default(),
        effects: Effects::default(),
        materials: vec![Material::new("inside", 0.1, 0.6, 0.3, 20.0)],
        lights: vec![
            Light::ambient(0.2),
            Light::point(Vec3::new(2.0, 3.0, -1.0), 0.8),
            Light::directional(Vec3::new(-1.0, -1.0, -1.0), 0.5),
        ],
        objects: vec![Object {
            name: None,
            shape: Shape::Sphere {
                center: Vec3::ZERO,
                radius: 10.0,
            },
            material: 0,
        }]
        .into(),
    };
    for shadows in [false, true] {
        scene.effects.shadows = shadows;
        let (w, h) = (32, 24);
        let mut r = Renderer::new(1);
        r.keep_linear = true;
        let frame = r.render(&scene, w, h).clone();
        assert_frame_clean(&frame, "camera inside a sphere");
        assert_eq!(frame.stats.hit_pixels, u64::from(w * h));
        for y in (0..h).step_by(3) {
            for x in (0..w).step_by(3) {
                let p = probe(&scene, w, h, x, y);
                assert_probe_finite(&p, "camera inside a sphere");
                assert!(p.hit, "({x}, {y}) must hit the sphere around the eye");
                assert!(p.t.expect("t") > 0.0);
                assert_eq!(p.flipped, Some(true), "({x}, {y})");
                let n = Vec3::from(p.normal.expect("N"));
                let v = Vec3::from(p.view.expect("V"));
                let g = Vec3::from(p.geometric_normal.expect("geometric N"));
                assert!(n.dot(v) >= 0.0, "({x}, {y}): N.V = {}", n.dot(v));
                assert_eq!(n, -g, "({x}, {y}): N is the negated outward normal");
                assert_eq!(frame.pixel(x, y), p.display, "probe = render at ({x}, {y})");
            }
        }
    }
}
