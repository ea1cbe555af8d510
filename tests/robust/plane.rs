//! Ray-plane hard cases: rays parallel to the plane (also from a point on
//! it, also with a `-0.0` denominator), nearly parallel rays whose hit lies
//! beyond the range of `f32`, grazing hits a million units away, and a
//! camera standing on the plane.

use super::strategies::{
    assert_probe_finite, basis, config, log_point, log_uniform, render_clean, uniform, unit_dir,
};
use glam::{DVec3, Vec3};
use lightlab::geometry::{Ray, SurfaceHit, intersect_plane};
use lightlab::probe::probe;
use lightlab::scene::{Camera, Effects, Light, Material, Object, RenderSettings, Scene, Shape};
use proptest::prelude::*;

fn shoot(k: [f32; 4], origin: Vec3, dir: Vec3) -> Option<SurfaceHit> {
    intersect_plane(k, &Ray { origin, dir }, f32::INFINITY)
}

/// `|A x + B y + C z + D|` at `p`, and the scale it is measured against:
/// `|A||x| + |B||y| + |C||z| + |D|` (what rounding the terms can cost).
fn residual(k: [f32; 4], p: Vec3) -> (f64, f64) {
    let n = DVec3::new(f64::from(k[0]), f64::from(k[1]), f64::from(k[2]));
    let p = p.as_dvec3();
    let d = f64::from(k[3]);
    ((n.dot(p) + d).abs(), n.abs().dot(p.abs()) + d.abs())
}

/// A hit of a ray from `origin` is finite everywhere, has t > 0, and lies
/// on the plane to a relative 1e-6 of the size of the equation's terms, at
/// S and at the origin (where the equation was evaluated: when S is at the
/// plane's origin its terms cancel to nothing, but not those at the ray's).
#[track_caller]
fn assert_on_plane(k: [f32; 4], origin: Vec3, h: &SurfaceHit) {
    assert!(h.t.is_finite() && h.t > 0.0, "t = {}", h.t);
    assert!(
        h.point.is_finite() && h.error.is_finite() && h.normal.is_finite(),
        "{h:?}"
    );
    let (res, scale) = residual(k, h.point);
    let scale = scale + residual(k, origin).1;
    assert!(
        res <= 1e-6 * scale,
        "plane {k:?}: residual {res:e} at {} (scale {scale:e})",
        h.point
    );
}

#[test]
fn ray_parallel_to_the_plane_misses() {
    // Planes, and directions lying exactly in them (every product in N.D
    // is an exact zero).
    let cases: [([f32; 4], [Vec3; 4]); 3] = [
        (
            [0.0, 1.0, 0.0, 0.0],
            [
                Vec3::X,
                Vec3::NEG_Z,
                Vec3::new(0.6, 0.0, 0.8),
                Vec3::new(-0.8, 0.0, 0.6),
            ],
        ),
        (
            [0.0, 0.0, 3.0, -2.0],
            [
                Vec3::X,
                Vec3::NEG_Y,
                Vec3::new(0.6, -0.8, 0.0),
                Vec3::new(0.0, 1.0, 0.0),
            ],
        ),
        (
            [-5.0, 0.0, 0.0, 1e30],
            [Vec3::Y, Vec3::Z, Vec3::new(0.0, 0.6, 0.8), Vec3::NEG_Z],
        ),
    ];
    for (k, dirs) in cases {
        let n = Vec3::new(k[0], k[1], k[2]);
        // A point on the plane: -D N / |N|^2.
        let on = -n * (k[3] / n.length_squared());
        for origin in [on, on + n, on - n * 1e-3, on + Vec3::ONE * 7.0, Vec3::ZERO] {
            for d in dirs {
                assert_eq!(n.dot(d), 0.0, "the test direction lies in the plane");
                assert_eq!(
                    shoot(k, origin, d),
                    None,
                    "plane {k:?}, origin {origin}, dir {d}"
                );
            }
        }
    }
}

#[test]
fn negative_zero_denominator_misses() {
    // N.D = -0.0 when every product is -0.0: N = (-0, -1, -1) with D = X,
    // and N = (0, 1, 1) with D = (-1, -0, -0). (0 / -0.0 would be NaN, and
    // x / -0.0 an infinity of the wrong sign.)
    let cases = [
        ([-0.0f32, -1.0, -1.0, 0.0], Vec3::X),
        ([0.0, 1.0, 1.0, 0.0], Vec3::new(-1.0, -0.0, -0.0)),
        ([0.0, 2.0, 4.0, -3.0], Vec3::new(-1.0, -0.0, -0.0)),
    ];
    for (k, d) in cases {
        let n = DVec3::new(f64::from(k[0]), f64::from(k[1]), f64::from(k[2]));
        let denom = n.dot(d.as_dvec3());
        assert!(
            denom == 0.0 && denom.is_sign_negative(),
            "the case needs N.D = -0.0, got {denom}"
        );
        let nf = Vec3::new(k[0], k[1], k[2]);
        let on = -nf * (k[3] / nf.length_squared());
        for origin in [
            on,                             // on the plane: 0 / -0.0
            on + Vec3::new(5.0, 1.0, -0.5), // on the plane, elsewhere
            on + nf,                        // above it
            on - nf * 2.0,                  // below it
        ] {
            assert_eq!(
                shoot(k, origin, d),
                None,
                "plane {k:?}, origin {origin}, dir {d}"
            );
        }
    }
}

#[test]
fn nearly_parallel_ray_beyond_the_range_of_f32() {
    // The plane y = 0, rays with a subnormal y component: N.D = 1e-45, so
    // t = 1 / 1e-45 = 7e44, which no f32 can hold. Such a hit is beyond
    // the representable world: a miss, never an infinite t or S.
    let k = [0.0f32, 1.0, 0.0, 0.0];
    for tiny in [f32::from_bits(1), f32::from_bits(1000), 1e-39] {
        let down = Vec3::new(1.0, -tiny, 0.0);
        assert_eq!(down.length(), 1.0, "a unit direction");
        for origin in [Vec3::new(0.0, 1.0, 0.0), Vec3::new(-5.0, 1e3, 2.0)] {
            let h = shoot(k, origin, down);
            if let Some(h) = h {
                assert_on_plane(k, origin, &h);
            }
            // The same from below, going up.
            let h = shoot(k, -origin, -down);
            if let Some(h) = h {
                assert_on_plane(k, -origin, &h);
            }
        }
    }
    // Within range (t = 1e-3 / 1e-40 = 1e37) it is a real, finite hit.
    let origin = Vec3::new(0.0, 1e-3, 0.0);
    let h = shoot(k, origin, Vec3::new(1.0, -1e-40, 0.0)).expect("t = 1e37 is a finite f32");
    assert_on_plane(k, origin, &h);
    assert!((h.t / 1e37 - 1.0).abs() < 1e-3, "t = {}", h.t);
}

proptest! {
    #![proptest_config(config(256))]

    /// A ray skimming a plane hits it about 1e6 units away: the hit (when
    /// the f64 reference, on the same f32 inputs, says there is one) is
    /// finite, has the reference's t, and satisfies the plane equation.
    #[test]
    fn grazing_hit_far_away_is_on_the_plane(
        normal in unit_dir(),
        scale in log_uniform(-3.0, 3.0),
        p0 in log_point(-8.0, 3.0),
        height in log_uniform(-1.0, 1.0),
        reach in log_uniform(5.5, 6.5),
        angle in uniform(0.0, std::f64::consts::TAU),
    ) {
        let n = normal.as_dvec3();
        let kn = (n * scale).as_vec3();
        let k = [kn.x, kn.y, kn.z, (-(kn.as_dvec3()).dot(p0)) as f32];
        let (u, v) = basis(n);
        let along = u * angle.cos() + v * angle.sin();
        let origin = (p0 + n * height).as_vec3();
        let dir = (along - n * (height / reach)).normalize().as_vec3().normalize();
        let hit = shoot(k, origin, dir);
        // The reference: t = -(N.O + D) / (N.D) on the f32 inputs, in f64.
        let kn = kn.as_dvec3();
        let t_ref = -(kn.dot(origin.as_dvec3()) + f64::from(k[3])) / kn.dot(dir.as_dvec3());
        if t_ref > 0.0 && t_ref < 1e30 {
            let h = hit.expect("the reference hits");
            assert_on_plane(k, origin, &h);
            let rel = (f64::from(h.t) - t_ref).abs() / t_ref;
            prop_assert!(rel < 1e-6, "t = {}, reference {t_ref}", h.t);
        } else if t_ref < 0.0 {
            prop_assert!(hit.is_none(), "reference t = {t_ref}, got {hit:?}");
        }
    }
}

fn on_plane_scene(k: [f32; 4], eye: Vec3, target: Vec3, light: Vec3) -> Scene {
    Scene {
        camera: Camera {
            eye,
            target,
            up: Vec3::Y,
            fov_y: 50.0,
        },
        render: RenderSettings::default(),
        effects: Effects::default(),
        materials: vec![
            Material::new("floor", 0.2, 0.7, 0.3, 16.0),
            Material::new("ball", 0.1, 0.7, 0.5, 64.0),
        ],
        lights: vec![
            Light::ambient(0.3),
            Light::directional(Vec3::new(-1.0, -1.0, -1.0), 0.6),
            Light::point(light, 0.8),
        ],
        objects: vec![
            Object {
                name: None,
                shape: Shape::Plane { coefficients: k },
                material: 0,
            },
            Object {
                name: None,
                shape: Shape::Sphere {
                    center: target + Vec3::new(0.5, 0.5, 0.0),
                    radius: 1.0,
                },
                material: 1,
            },
        ]
        .into(),
    }
}

#[test]
fn camera_on_the_plane_renders_a_clean_frame() {
    // The eye exactly on the plane (N.Q + D = 0 exactly), looking along it
    // and slightly up; a point light on the plane too.
    let scenes = [
        on_plane_scene(
            [0.0, 1.0, 0.0, 0.0],
            Vec3::new(0.0, 0.0, 5.0),
            Vec3::ZERO,
            Vec3::new(2.0, 0.0, 1.0),
        ),
        on_plane_scene(
            [0.0, 1.0, 0.0, 0.0],
            Vec3::new(0.0, 0.0, 5.0),
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(2.0, 3.0, 1.0),
        ),
        on_plane_scene(
            [1.0, 1.0, 1.0, -3.0],
            Vec3::new(1.0, 1.0, 1.0),
            Vec3::new(-2.0, 0.5, -3.0),
            Vec3::new(3.0, 0.0, 0.0),
        ),
    ];
    for (i, mut scene) in scenes.into_iter().enumerate() {
        let k = match scene.objects[0].shape {
            Shape::Plane { coefficients } => coefficients,
            _ => unreachable!(),
        };
        let eye = scene.camera.eye;
        assert_eq!(
            residual(k, eye).0,
            0.0,
            "scene {i}: the eye is on the plane"
        );
        for shadows in [false, true] {
            scene.effects.shadows = shadows;
            let what = format!("camera on the plane, scene {i}, shadows {shadows}");
            let frame = render_clean(&scene, 96, 72, &what);
            for y in (0..72).step_by(7) {
                for x in (0..96).step_by(7) {
                    let p = probe(&scene, 96, 72, x, y);
                    assert_probe_finite(&p, &what);
                    // From a point on the plane every ray has t = 0 with
                    // it: the plane, seen exactly edge-on, covers no pixel.
                    assert_ne!(p.object, Some(0), "{what}: ({x}, {y}) sees the plane");
                    assert_eq!(frame.pixel(x, y), p.display, "{what}: probe = render");
                }
            }
        }
    }
}
