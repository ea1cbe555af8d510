//! Lights and vectors: a point light exactly at S or on the surface, inside
//! an opaque sphere, along or behind the surface; `R.V` rounding above 1
//! with a huge exponent; Blinn's H when `L = -V`; the power at hand-checked
//! values; zero-length and huge vectors through every normalization.

use super::strategies::{
    assert_frame_clean, assert_probe_finite, config, log_uniform, render_clean, uniform32, unit_dir,
};
use crate::util::{plane_scene, white};
use glam::{DVec3, Vec3};
use lightlab::camera::View;
use lightlab::pixel::shading::{contribution, incidence, light_geometry, specular_power};
use lightlab::probe::{Probe, probe};
use lightlab::render::Renderer;
use lightlab::scene::{
    Camera, Effects, Light, LightKind, Material, Model, Object, RenderSettings, Scene, Shape, Terms,
};
use proptest::prelude::*;

/// The probe of the centre pixel of a 3x3 image (whose ray is the camera's
/// forward direction), which must be a hit, with every number finite, and
/// equal to what the renderer draws there.
#[track_caller]
fn centre(scene: &Scene) -> Probe {
    let p = probe(scene, 3, 3, 1, 1);
    assert!(p.hit, "the centre pixel must see a surface");
    assert_probe_finite(&p, "centre probe");
    let frame = render_clean(scene, 3, 3, "centre probe");
    assert_eq!(frame.pixel(1, 1), p.display, "probe = render");
    p
}

fn point_light(position: Vec3, attenuation: Option<[f32; 3]>) -> Light {
    let mut l = Light::point(position, 1.0);
    l.kind = LightKind::Point {
        position,
        attenuation,
    };
    l
}

/// A unit sphere at the origin seen from (0, 0, 5): the centre pixel sees
/// S = (0, 0, 1) with N = (0, 0, 1).
fn sphere_scene(material: Material, lights: Vec<Light>) -> Scene {
    Scene {
        camera: Camera {
            eye: Vec3::new(0.0, 0.0, 5.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
            fov_y: 40.0,
        },
        render: RenderSettings::default(),
        effects: Effects::default(),
        materials: vec![material],
        lights,
        objects: vec![Object {
            name: None,
            shape: Shape::Sphere {
                center: Vec3::ZERO,
                radius: 1.0,
            },
            material: 0,
        }]
        .into(),
    }
}

#[test]
fn point_light_exactly_at_s() {
    let m = white(0.1, 0.7, 0.5, 20.0);
    let scenes = [
        plane_scene(Vec3::new(0.0, 0.0, -2.0), m.clone(), vec![]),
        sphere_scene(m, vec![]),
    ];
    for base in scenes {
        // Where is S? Put the light exactly there.
        let s = Vec3::from(centre(&base).point.expect("S"));
        for att in [None, Some([1.0, 0.0, 0.0]), Some([0.0, 1.0, 0.0])] {
            for shadows in [false, true] {
                let mut scene = base.clone();
                scene.effects.shadows = shadows;
                scene.lights = vec![Light::ambient(0.2), point_light(s, att)];
                let p = centre(&scene);
                let l = &p.lights[0];
                assert_eq!(p.point, Some(s.to_array()), "S is where the light is");
                // The documented fallback: L = N, the light is "right on" S.
                assert!(l.l_fallback, "L has no direction here");
                assert_eq!(l.l, p.normal.expect("N"), "L falls back to N");
                assert_eq!(l.distance, Some(0.0));
                assert!(!l.shadowed, "nothing is between S and S");
                // Full diffuse and, with R = N = V, full specular: finite.
                assert!(l.cos_theta > 0.999 && l.attenuation.is_finite());
                assert!(l.diffuse.iter().all(|&d| d > 0.0));
            }
        }
    }
    // And incidence() itself, for any normal.
    for n in [Vec3::X, Vec3::NEG_Z, Vec3::new(0.6, 0.0, 0.8)] {
        let s = Vec3::new(1e-3, -7.0, 3e5);
        let inc = incidence(&point_light(s, Some([0.0, 0.0, 1.0])), s, n).expect("a point light");
        assert!(inc.l_fallback);
        assert_eq!(inc.l, n);
        assert_eq!(inc.distance, 0.0);
        assert!(inc.attenuation.is_finite() && inc.attenuation > 0.0);
    }
}

#[test]
fn point_light_on_the_surface() {
    // On the plane z = 0 next to S, and on the unit sphere next to S: the
    // light lies in (plane) or below (sphere) the tangent plane at S, so
    // N.L <= 0: no diffuse, no specular, and nothing non-finite.
    let m = white(0.1, 0.7, 0.5, 20.0);
    let plane = [Vec3::new(1.0, 0.0, 0.0), Vec3::new(0.0, -3.0, 0.0)];
    let sphere = [Vec3::new(0.6, 0.0, 0.8), Vec3::new(0.0, -1.0, 0.0)];
    for shadows in [false, true] {
        for (scene, positions) in [
            (
                plane_scene(Vec3::new(0.0, 0.0, -2.0), m.clone(), vec![]),
                plane,
            ),
            (sphere_scene(m.clone(), vec![]), sphere),
        ] {
            for pos in positions {
                let mut scene = scene.clone();
                scene.effects.shadows = shadows;
                scene.lights = vec![Light::ambient(0.2), point_light(pos, None)];
                let p = centre(&scene);
                let l = &p.lights[0];
                assert!(l.n_dot_l <= 1e-7, "N.L = {}", l.n_dot_l);
                assert_eq!(l.diffuse, [0.0; 3], "light at {pos}");
                assert_eq!(l.specular, [0.0; 3], "light at {pos}");
                render_clean(&scene, 48, 36, "light on the surface");
            }
        }
    }
}

#[test]
fn light_inside_an_opaque_sphere_leaves_the_outside_ambient_only() {
    for inside in [Vec3::new(0.0, 1.0, 0.0), Vec3::new(0.2, 1.1, -0.3)] {
        let mut scene = crate::util::preset("default");
        scene.effects.shadows = true;
        scene.lights = vec![Light::ambient(0.3), point_light(inside, None)];
        let (w, h) = (64, 48);
        let frame = render_clean(&scene, w, h, "light inside a sphere");
        let mut dark = scene.clone();
        dark.lights[1].enabled = false;
        let ambient_only = render_clean(&dark, w, h, "ambient only");
        assert_eq!(
            frame.rgba, ambient_only.rgba,
            "with the light inside the sphere, the image is the ambient-only image"
        );
        let mut hits = 0;
        for y in (0..h).step_by(3) {
            for x in (0..w).step_by(3) {
                let p = probe(&scene, w, h, x, y);
                if !p.hit {
                    continue;
                }
                hits += 1;
                let l = &p.lights[0];
                assert_eq!(l.diffuse, [0.0; 3], "({x}, {y}) {l:?}");
                assert_eq!(l.specular, [0.0; 3], "({x}, {y}) {l:?}");
                assert_eq!(Some(p.color), p.ambient, "({x}, {y}): I = ambient");
            }
        }
        assert!(hits > 100, "the probe grid sees the scene ({hits} hits)");
    }
}

#[test]
fn directional_light_along_the_surface() {
    let m = white(0.1, 0.7, 0.5, 1.0);
    // Plane z = 0, N = (0, 0, -1): light travelling within the plane.
    for dir in [Vec3::X, Vec3::new(0.6, -0.8, 0.0), Vec3::NEG_Y] {
        for model in [Model::Phong, Model::Blinn] {
            let mut scene = plane_scene(
                Vec3::new(0.0, 0.0, -2.0),
                m.clone(),
                vec![Light::ambient(0.2), Light::directional(dir, 1.0)],
            );
            scene.render.model = model;
            let p = centre(&scene);
            let l = &p.lights[0];
            assert_eq!(l.n_dot_l, 0.0, "the light grazes the surface exactly");
            assert_eq!((l.cos_theta, l.cos_phi), (0.0, 0.0));
            assert_eq!(l.diffuse, [0.0; 3]);
            assert_eq!(l.specular, [0.0; 3]);
        }
    }
    // Unit sphere, S = (0, 0, 1), N = (0, 0, 1): light travelling along +-X.
    for dir in [Vec3::X, Vec3::NEG_X, Vec3::Y] {
        let scene = sphere_scene(m.clone(), vec![Light::directional(dir, 1.0)]);
        let p = centre(&scene);
        assert_eq!(p.normal, Some([0.0, 0.0, 1.0]));
        assert_eq!(p.lights[0].n_dot_l, 0.0);
        assert_eq!(p.lights[0].diffuse, [0.0; 3]);
        assert_eq!(p.lights[0].specular, [0.0; 3]);
    }
    // And the shading functions on exact axes: N.L = 0 -> both factors 0,
    // even when V is exactly along R (so R.V = 1).
    for (n, l) in [
        (Vec3::Z, Vec3::X),
        (Vec3::NEG_Y, Vec3::Z),
        (Vec3::X, Vec3::NEG_Y),
    ] {
        let r = -l; // R = 2(N.L)N - L = -L when N.L = 0
        for model in [Model::Phong, Model::Blinn] {
            let g = light_geometry(n, r, l, model, 1.0);
            assert_eq!(g.n_dot_l, 0.0);
            assert_eq!(g.factors.diffuse, 0.0, "{n} {l} {model:?}");
            assert_eq!(g.factors.spec_base, 0.0, "{n} {l} {model:?}");
        }
    }
}

#[test]
fn light_behind_the_surface() {
    // Plane z = 0 seen from z < 0 (N = (0, 0, -1)), a point light at
    // (1, 0, 1) on the other side: N.L = -0.707. The eyes are placed so that
    // the ignored lobe would be bright: R.V = 0.55 (Phong), N.H = 0.65
    // (Blinn). Both terms must still be 0.
    let m = white(0.1, 0.7, 0.9, 1.0);
    for (model, eye) in [
        (Model::Phong, Vec3::new(-1.0, 0.0, -0.2)),
        (Model::Blinn, Vec3::new(-1.2, 0.0, -1.6)),
    ] {
        for shadows in [false, true] {
            let mut scene = plane_scene(
                eye,
                m.clone(),
                vec![
                    Light::ambient(0.2),
                    Light::point(Vec3::new(1.0, 0.0, 1.0), 1.0),
                ],
            );
            scene.render.model = model;
            scene.effects.shadows = shadows;
            let p = centre(&scene);
            let l = &p.lights[0];
            assert!(l.n_dot_l < -0.7, "N.L = {}", l.n_dot_l);
            match model {
                Model::Phong => assert!(l.r_dot_v > 0.5, "R.V = {}", l.r_dot_v),
                Model::Blinn => assert!(l.n_dot_h > 0.6, "N.H = {}", l.n_dot_h),
            }
            assert_eq!(l.diffuse, [0.0; 3]);
            assert_eq!(l.specular, [0.0; 3]);
            assert_eq!(l.cos_phi, 0.0);
            assert_eq!(Some(p.color), p.ambient);
        }
    }
}

/// `(N, L)` with `N.L > 0` and the exact `f32` R of the production formula.
fn lit_pair(n: Vec3, l: Vec3) -> (Vec3, Vec3, Vec3) {
    let l = if n.dot(l) > 0.0 {
        l
    } else if n.dot(l) < 0.0 {
        -l
    } else {
        n
    };
    let r = 2.0 * n.dot(l) * n - l;
    (n, l, r)
}

proptest! {
    #![proptest_config(config(512))]

    /// V exactly along R (R normalized, or R itself): R.V may round above
    /// 1, and `1.0000001^1e7` is 3. The power is clamped: the specular term
    /// never exceeds `ks Is Cs`, for n from 1e5 to 1e7, Phong and Blinn.
    #[test]
    fn huge_exponent_with_r_dot_v_rounding_above_one(
        n in unit_dir(),
        l in unit_dir(),
        exact_r in any::<bool>(),
        exponent in log_uniform(5.0, 7.0),
        ks in uniform32(0.01, 1.0),
        is in log_uniform(-2.0, 3.0),
        cs in (uniform32(0.0, 1.0), uniform32(0.0, 1.0), uniform32(0.0, 1.0)),
    ) {
        let (n, l, r) = lit_pair(n, l);
        let v = if exact_r { r } else { r.normalize() };
        let mut m = Material::new("shiny", 0.0, 0.0, ks, exponent as f32);
        m.specular = Vec3::new(cs.0, cs.1, cs.2);
        let is = Vec3::splat(is as f32);
        for model in [Model::Phong, Model::Blinn] {
            let g = light_geometry(n, v, l, model, 1.0);
            let f = g.factors;
            prop_assert!((0.0..=1.0).contains(&f.spec_base), "{model:?}: base {}", f.spec_base);
            prop_assert!((0.0..=1.0).contains(&f.diffuse));
            let pow = specular_power(f.spec_base, m.n);
            prop_assert!((0.0..=1.0).contains(&pow), "power {pow}");
            let c = contribution(&m, is, f, Terms::ALL);
            // ks Is Cs, plus the rounding of the three products (2 ulp).
            let cap = is * m.specular * m.ks * (1.0 + 2.0 * f32::EPSILON);
            prop_assert!(
                c.specular.cmple(cap).all() && c.specular.is_finite(),
                "{model:?}: R.V = {}, specular {} > ks Is Cs = {cap}", g.r_dot_v, c.specular
            );
        }
    }

    /// Blinn's H = normalize(L + V) is undefined when L = -V: no H, no
    /// specular, no NaN, whatever N is (also N = L, where N.L = 1).
    #[test]
    fn blinn_with_l_equal_minus_v(v in unit_dir(), n in unit_dir(), n_is_l in any::<bool>()) {
        let l = -v;
        let n = if n_is_l { l } else { n };
        let g = light_geometry(n, v, l, Model::Blinn, 1.0);
        prop_assert_eq!(g.h, None);
        prop_assert_eq!(g.n_dot_h, 0.0);
        prop_assert_eq!(g.factors.spec_base, 0.0);
        prop_assert!(g.r.is_finite() && g.r_dot_v.is_finite() && g.n_dot_l.is_finite());
        let c = contribution(&Material::new("m", 0.0, 1.0, 1.0, 50.0), Vec3::ONE, g.factors, Terms::ALL);
        prop_assert_eq!(c.specular, Vec3::ZERO);
    }
}

/// The targeted configuration of the property above really happens: some
/// unit N and L give an `f32` R.V above 1 with V = R, and then the factor
/// is exactly 1 and the term exactly `ks Is Cs`.
#[test]
fn r_dot_v_above_one_is_clamped_to_exactly_one() {
    let mut found = 0;
    for i in 0..20_000u32 {
        let a = i as f32 * 0.618_034;
        let b = i as f32 * 0.414_213_57;
        let n = Vec3::new(a.cos() * b.sin(), a.sin() * b.sin(), b.cos()).normalize();
        let l = Vec3::new(b.cos(), a.cos(), a.sin() + 0.3).normalize();
        let (n, l, r) = lit_pair(n, l);
        let g = light_geometry(n, r, l, Model::Phong, 1.0);
        if g.r_dot_v > 1.0 {
            found += 1;
            assert_eq!(g.factors.spec_base, 1.0);
            let m = Material::new("m", 0.0, 0.0, 0.5, 1e7);
            let c = contribution(&m, Vec3::splat(2.0), g.factors, Terms::ALL);
            assert_eq!(c.specular, Vec3::splat(1.0), "ks Is Cs = 0.5 * 2 * 1");
        }
    }
    assert!(found > 0, "no configuration with R.V > 1 found");
}

#[test]
fn blinn_with_l_equal_minus_v_in_a_scene() {
    // Eye at (0, 0, -2) looking at S = 0 on the plane z = 0: V = (0, 0, -1).
    // A directional light travelling along -z: L = (0, 0, 1) = -V.
    let mut scene = plane_scene(
        Vec3::new(0.0, 0.0, -2.0),
        white(0.1, 0.7, 0.9, 10.0),
        vec![Light::directional(Vec3::NEG_Z, 1.0)],
    );
    scene.render.model = Model::Blinn;
    let p = centre(&scene);
    assert_eq!(p.lights[0].h, None);
    assert_eq!(p.lights[0].specular, [0.0; 3]);
}

#[test]
fn specular_power_at_hand_values() {
    // N = L = Z, so R = 2(1)Z - Z = Z exactly. V at R.V = 0, 0.5, 1 exactly.
    // With ks = 1, Is = Cs = 1 the specular term is (R.V)^n:
    //   n = 1:   0, 0.5, 1
    //   n = 1e4: 0, 0.5^10000 = 2^-10000 (0 in f32), 1
    let n = Vec3::Z;
    let cases = [
        (Vec3::X, 0.0f32, [0.0f32, 0.0]),
        (Vec3::new(0.75f32.sqrt(), 0.0, 0.5), 0.5, [0.5, 0.0]),
        (Vec3::Z, 1.0, [1.0, 1.0]),
    ];
    for (v, r_dot_v, expected) in cases {
        let g = light_geometry(n, v, n, Model::Phong, 1.0);
        assert_eq!(g.r_dot_v, r_dot_v);
        for (exponent, want) in [1.0f32, 1e4].into_iter().zip(expected) {
            assert_eq!(specular_power(g.factors.spec_base, exponent), want);
            let m = Material::new("m", 0.0, 0.0, 1.0, exponent);
            let c = contribution(&m, Vec3::ONE, g.factors, Terms::ALL);
            assert!(
                (c.specular - Vec3::splat(want)).abs().max_element() <= 1e-7,
                "R.V = {r_dot_v}, n = {exponent}: {} != {want}",
                c.specular
            );
        }
    }
    // The same through a scene and the probe: light straight in front
    // (L = N), eye 60 degrees off R, so R.V = cos 60 = 0.5.
    for (exponent, want) in [(1.0f32, 0.5f32), (1e4, 0.0)] {
        let eye = Vec3::new(0.75f32.sqrt(), 0.0, -0.5) * 2.0;
        let scene = plane_scene(
            eye,
            white(0.0, 0.0, 1.0, exponent),
            vec![Light::point(Vec3::new(0.0, 0.0, -5.0), 1.0)],
        );
        let p = centre(&scene);
        let l = &p.lights[0];
        assert!((l.r_dot_v - 0.5).abs() < 1e-5, "R.V = {}", l.r_dot_v);
        assert!(
            (l.cos_phi_n - want).abs() < 1e-4,
            "n = {exponent}: {}",
            l.cos_phi_n
        );
        assert!((l.specular[0] - want).abs() < 1e-4);
    }
}

/// An orthonormal, finite camera basis with finite unit rays.
#[track_caller]
fn assert_view_sane(v: &View, what: &str) {
    for (name, b) in [("forward", v.forward), ("right", v.right), ("up", v.up)] {
        assert!(
            b.is_finite() && (b.length() - 1.0).abs() < 1e-5,
            "{what}: {name} = {b}"
        );
    }
    assert!(v.forward.dot(v.right).abs() < 1e-5, "{what}");
    assert!(v.forward.dot(v.up).abs() < 1e-5, "{what}");
    assert!(v.right.dot(v.up).abs() < 1e-5, "{what}");
    for (x, y) in [(0, 0), (v.width - 1, v.height - 1), (v.width / 2, 0)] {
        let r = v.ray(x, y);
        assert!(
            r.dir.is_finite() && (r.dir.length() - 1.0).abs() < 1e-5,
            "{what}"
        );
    }
}

fn camera(eye: Vec3, target: Vec3, up: Vec3) -> Camera {
    Camera {
        eye,
        target,
        up,
        fov_y: 40.0,
    }
}

#[test]
fn degenerate_cameras_fall_back_without_nan() {
    // Cameras validation rejects (a scene built in code may still hold
    // them): a finite, orthonormal fallback, never NaN.
    let e = Vec3::new(1.0, 2.0, 3.0);
    let degenerate = [
        ("eye = target", camera(e, e, Vec3::Y)),
        ("up = 0", camera(e, Vec3::ZERO, Vec3::ZERO)),
        (
            "up along the view",
            camera(Vec3::ZERO, Vec3::Y * 5.0, Vec3::Y),
        ),
        (
            "up against the view",
            camera(Vec3::ZERO, Vec3::Y, Vec3::NEG_Y * 1e19),
        ),
        ("up = 1e-30", camera(e, Vec3::ZERO, Vec3::splat(1e-30))),
        ("everything 0", camera(Vec3::ZERO, Vec3::ZERO, Vec3::ZERO)),
    ];
    for (what, cam) in degenerate {
        assert_view_sane(&View::new(&cam, 32, 24), what);
    }
    let v = View::new(&camera(e, e, Vec3::Y), 8, 8);
    assert_eq!(v.forward, Vec3::NEG_Z, "eye = target looks down -z");
}

#[test]
fn huge_and_tiny_camera_vectors_keep_their_direction() {
    // Valid cameras with long or short vectors: the basis is the true one.
    let cases = [
        (Vec3::ZERO, Vec3::new(0.0, 0.0, -1e19), Vec3::Y),
        (Vec3::ZERO, Vec3::new(1e19, 1e19, -1e19), Vec3::Y),
        (Vec3::ZERO, Vec3::new(0.0, 0.0, -1e30), Vec3::Y),
        (Vec3::splat(-3e38), Vec3::new(3e38, 3e38, -3e38), Vec3::Y),
        (Vec3::ZERO, Vec3::new(0.0, 0.0, -1e-30), Vec3::Y),
        (Vec3::ZERO, Vec3::new(1e-30, 0.0, -1e-30), Vec3::Y),
        (Vec3::ZERO, Vec3::NEG_Z, Vec3::new(0.0, 1e19, 0.0)),
        (Vec3::ZERO, Vec3::NEG_Z, Vec3::new(1e30, 1e30, 0.0)),
        (Vec3::ZERO, Vec3::NEG_Z, Vec3::new(1e-30, 1e-30, 0.0)),
    ];
    for (eye, target, up) in cases {
        let cam = camera(eye, target, up);
        let what = format!("{cam:?}");
        let v = View::new(&cam, 32, 24);
        assert_view_sane(&v, &what);
        let want = (target.as_dvec3() - eye.as_dvec3()).normalize().as_vec3();
        assert!(
            (v.forward - want).abs().max_element() < 1e-6,
            "{what}: forward {} != {want}",
            v.forward
        );
        let want_right = want.as_dvec3().cross(up.as_dvec3()).normalize().as_vec3();
        assert!(
            (v.right - want_right).abs().max_element() < 1e-6,
            "{what}: right {} != {want_right}",
            v.right
        );
        // And validation accepts it, with the eye and target it was given.
        assert!(
            lightlab::scene::rules::camera(
                eye.as_dvec3().into(),
                target.as_dvec3().into(),
                up.as_dvec3().into()
            )
            .is_ok(),
            "{what}: a valid camera"
        );
    }
}

#[test]
fn light_vectors_of_any_length_normalize_or_fall_back() {
    let n = Vec3::Z;
    let s = Vec3::new(0.5, -0.25, 2.0);
    // A point light at S: the documented fallback L = N.
    let at_s = incidence(&point_light(s, None), s, n).expect("point light");
    assert!(at_s.l_fallback && at_s.l == n);
    // Directional lights travelling along d, and point lights at S + off:
    // the true unit vector, whatever the length.
    for len in [1e-30f64, 1e-19, 1e-6, 1.0, 1e6, 1e19, 1e30, 3e38] {
        for dir in [
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(-1.0, 2.0, -2.0) / 3.0,
            DVec3::new(0.0, 0.6, 0.8),
        ] {
            let want = dir.as_vec3();
            let v = (dir * len).as_vec3();
            let d = incidence(&Light::directional(-v, 1.0), s, n).expect("directional");
            assert!(
                (d.l - want).abs().max_element() < 1e-6 && !d.l_fallback,
                "directional light travelling along {}: L = {}",
                -v,
                d.l
            );
            let origin = Vec3::ZERO; // S at the origin: P - S = v exactly
            let p = incidence(&point_light(v, None), origin, n).expect("point");
            assert!(
                (p.l - want).abs().max_element() < 1e-6 && !p.l_fallback,
                "point light at {v}: L = {}",
                p.l
            );
            assert!(
                p.distance.is_finite() && p.distance > 0.0,
                "distance {}",
                p.distance
            );
            let true_distance = v.as_dvec3().length();
            let rel = (f64::from(p.distance) - true_distance).abs() / true_distance;
            assert!(rel < 1e-6, "point light at {v}: distance {}", p.distance);
        }
    }
    // The largest distance validation allows: S and P at opposite corners.
    let far =
        incidence(&point_light(Vec3::splat(3e38), None), Vec3::splat(-3e38), n).expect("point");
    assert!(!far.l_fallback, "P != S: L has a direction");
    assert!((far.l - Vec3::splat(1.0 / 3f32.sqrt())).abs().max_element() < 1e-6);
    assert!(far.distance.is_finite() && far.attenuation.is_finite());
    // light_geometry normalizes only H = (L + V)/|L + V|: with L = -V it is
    // undefined (None); with L + V tiny but not zero it is a unit vector.
    for (l, v) in [
        (Vec3::X, Vec3::NEG_X),
        (Vec3::X, Vec3::new(-1.0, 1e-7, 0.0).normalize()),
        (Vec3::ZERO, Vec3::ZERO),
        (Vec3::ZERO, Vec3::Y),
    ] {
        let g = light_geometry(n, v, l, Model::Blinn, 1.0);
        if let Some(h) = g.h {
            assert!((h.length() - 1.0).abs() < 1e-5, "H = {h}");
        }
        assert!(g.r.is_finite() && g.n_dot_h.is_finite() && g.r_dot_v.is_finite());
        assert!((0.0..=1.0).contains(&g.factors.spec_base));
        assert!((0.0..=1.0).contains(&g.factors.diffuse));
    }
    // The frame of a scene whose lights are at such distances is clean.
    let mut scene = crate::util::preset("default");
    scene.effects.shadows = true;
    scene
        .lights
        .push(point_light(Vec3::new(3e38, 3e38, 3e38), None));
    scene
        .lights
        .push(Light::directional(Vec3::new(-1e30, -1e30, 0.0), 0.5));
    let mut r = Renderer::new(1);
    r.keep_linear = true;
    assert_frame_clean(r.render(&scene, 48, 36), "lights far away");
}
