//! The lighting formulas of docs/scene-format.md section 2 against values computed by hand.
//!
//! Every expected number has its hand computation next to it. The geometry
//! is the lecture's: S at the origin on the plane z = 0, seen from the
//! negative-z side, so N = (0, 0, -1) after face-forwarding.

use crate::util::{close, close3, plane_scene, white};
use glam::Vec3;
use lightlab::color::{self, srgb_decode, srgb_encode, to_byte};
use lightlab::pixel::shading::{
    self, Contribution, LightFactors, ambient, ambient_strength, attenuation, contribution,
    incidence, light_geometry, specular_power, strength, sum,
};
use lightlab::probe::{Probe, probe};
use lightlab::render;
use lightlab::scene::{Light, LightKind, Material, Model, Scene, Terms, Transfer};
use std::f32::consts::FRAC_1_SQRT_2 as S45;

const TOL: f32 = 1e-4;
const N: Vec3 = Vec3::new(0.0, 0.0, -1.0);

/// Probes the centre pixel of a 3x3 image (its ray is exactly the camera's
/// forward direction, so it sees S = origin), checks S and N, and checks
/// that the renderer draws the same bytes there.
fn probe_s(scene: &Scene) -> Probe {
    let p = probe(scene, 3, 3, 1, 1);
    assert!(p.hit, "the centre pixel must see the plane");
    close3(p.point.expect("hit point"), Vec3::ZERO, 1e-5);
    close3(p.normal.expect("normal"), N, 1e-6);
    let frame = crate::util::scalar_frame(scene, 3, 3);
    assert_eq!(frame.pixel(1, 1), p.display, "probe and render disagree");
    assert_eq!(frame.stats.non_finite, 0);
    let fast = render::render(scene, 3, 3);
    crate::util::within_one_code(fast.pixel(1, 1), p.display, "fast path");
    assert_eq!(fast.stats.non_finite, 0);
    p
}

/// The classic lecture material: ka = 0.1, kd = 0.9, ks = 0.9, n = 200, white,
/// with one white ambient light (Ia = 1) and one white point light (Is = 1).
fn classic(eye: Vec3, light: Vec3) -> Probe {
    let scene = plane_scene(
        eye,
        white(0.1, 0.9, 0.9, 200.0),
        vec![Light::ambient(1.0), Light::point(light, 1.0)],
    );
    probe_s(&scene)
}

#[test]
fn classic_eye_between_light_and_surface() {
    // Light at P = (0, 0, -5), eye at Q = (0, 0, -2): L = V = N = (0, 0, -1).
    // N.L = 1, R = 2(1)N - L = N, R.V = 1.
    // I = ka Ia + kd Is N.L + ks Is (R.V)^n = 0.1 + 0.9 * 1 + 0.9 * 1^200 = 1.9
    let p = classic(Vec3::new(0.0, 0.0, -2.0), Vec3::new(0.0, 0.0, -5.0));
    close3(p.color, Vec3::splat(1.9), TOL);
    close(p.lights[0].n_dot_l, 1.0, TOL);
    close(p.lights[0].r_dot_v, 1.0, TOL);
    // clamp(1.9) = 1 -> 255
    assert_eq!(p.display, [255; 3]);
}

#[test]
fn classic_eye_offset_45_degrees() {
    // L = N (light straight in front), eye at 45 degrees: V = (1/sqrt2, 0, -1/sqrt2).
    // N.L = 1, R = N, R.V = cos 45 = 0.70711, 0.70711^200 = 2^-100 = 7.9e-31.
    // I = 0.1 + 0.9 * 1 + 0.9 * 7.9e-31 = 1.0
    let p = classic(2.0 * Vec3::new(S45, 0.0, -S45), Vec3::new(0.0, 0.0, -5.0));
    close3(p.color, Vec3::splat(1.0), TOL);
    close(p.lights[0].r_dot_v, S45, TOL);
    close(p.lights[0].cos_phi_n, 0.0, 1e-20);
}

#[test]
fn classic_light_offset_45_degrees() {
    // Light at 45 degrees: L = (1/sqrt2, 0, -1/sqrt2), eye straight in front: V = N.
    // N.L = cos 45 = 0.70711; R = 2(0.70711)N - L = (-0.70711, 0, -0.70711);
    // R.V = 0.70711, ^200 = 7.9e-31 (nothing).
    // I = 0.1 + 0.9 * 0.70711 = 0.1 + 0.63640 = 0.73640
    let p = classic(Vec3::new(0.0, 0.0, -2.0), 5.0 * Vec3::new(S45, 0.0, -S45));
    close3(p.color, Vec3::splat(0.7364), TOL);
    close(p.lights[0].n_dot_l, S45, TOL);
    close3(p.lights[0].r, Vec3::new(-S45, 0.0, -S45), TOL);
    // round(255 * 0.73640) = round(187.78) = 188
    assert_eq!(p.display, [188; 3]);
}

#[test]
fn classic_eye_in_reflection_path() {
    // Light at 45 degrees: L = (1/sqrt2, 0, -1/sqrt2), R = (-1/sqrt2, 0, -1/sqrt2);
    // the eye sits on R: V = R, so R.V = 1.
    // I = 0.1 + 0.9 * 0.70711 + 0.9 * 1^200 = 0.1 + 0.63640 + 0.9 = 1.63640
    let p = classic(
        2.0 * Vec3::new(-S45, 0.0, -S45),
        5.0 * Vec3::new(S45, 0.0, -S45),
    );
    close3(p.color, Vec3::splat(1.6364), TOL);
    close(p.lights[0].r_dot_v, 1.0, TOL);
}

#[test]
fn classic_light_behind_surface() {
    // Light at P = (0, 0, 5), on the other side of the plane: L = (0, 0, 1),
    // N.L = -1 <= 0, so no diffuse and no specular.
    // (R = 2(-1)N - L = (0, 0, 1), R.V = -1; the case where R.V > 0 behind
    // the surface is `guard_no_specular_when_light_is_behind`.)
    // I = ka Ia = 0.1
    let p = classic(Vec3::new(0.0, 0.0, -2.0), Vec3::new(0.0, 0.0, 5.0));
    close3(p.color, Vec3::splat(0.1), TOL);
    close(p.lights[0].n_dot_l, -1.0, TOL);
    close(p.lights[0].r_dot_v, -1.0, TOL);
    assert_eq!(p.lights[0].diffuse, [0.0; 3]);
    assert_eq!(p.lights[0].specular, [0.0; 3]);
    // round(255 * 0.1) = round(25.5) = 26
    assert_eq!(p.display, [26; 3]);
}

#[test]
fn ambient_light_only() {
    // Ia = color * intensity = (1, 0.5, 0.25) * 0.8 = (0.8, 0.4, 0.2), plus a
    // white ambient light of 0.2: Ia = (1.0, 0.6, 0.4).
    // ambient = ka Ia Cd = 0.5 * (1.0, 0.6, 0.4) * (0.5, 1, 1) = (0.25, 0.3, 0.2)
    let mut m = white(0.5, 0.9, 0.9, 10.0);
    m.color = Vec3::new(0.5, 1.0, 1.0);
    let mut a = Light::ambient(0.8);
    a.color = Vec3::new(1.0, 0.5, 0.25);
    let scene = plane_scene(Vec3::new(0.0, 0.0, -2.0), m, vec![a, Light::ambient(0.2)]);
    close3(
        ambient_strength(&scene.lights),
        Vec3::new(1.0, 0.6, 0.4),
        1e-6,
    );
    close3(scene.ambient_intensity(), Vec3::new(1.0, 0.6, 0.4), 1e-6);
    let p = probe_s(&scene);
    assert!(
        p.lights.is_empty(),
        "ambient lights are not listed per light"
    );
    close3(p.ambient.expect("ambient"), Vec3::new(0.25, 0.3, 0.2), 1e-6);
    close3(p.color, Vec3::new(0.25, 0.3, 0.2), 1e-6);
    // round(255 * (0.25, 0.3, 0.2)) = round(63.75, 76.5, 51) = (64, 77, 51)
    assert_eq!(p.display, [64, 77, 51]);
}

#[test]
fn directional_light_only() {
    // direction = (1, 0, 1) (the way the light travels):
    // L = -normalize(direction) = (-0.70711, 0, -0.70711), the same at every S.
    // N.L = 0.70711; R = 2(0.70711)N - L = (0.70711, 0, -0.70711); V = N: R.V = 0.70711
    // diffuse = kd Is N.L = 0.5 * 0.70711 = 0.35355
    // specular = ks Is (R.V)^10 = 0.5 * 0.70711^10 = 0.5 * 2^-5 = 0.015625
    // I = 0.35355 + 0.015625 = 0.36918 (no ambient light)
    let light = Light::directional(Vec3::new(1.0, 0.0, 1.0), 1.0);
    let inc = incidence(&light, Vec3::new(7.0, -3.0, 0.0), N).expect("directional");
    close3(inc.l, Vec3::new(-S45, 0.0, -S45), 1e-6);
    assert_eq!(inc.attenuation, 1.0);
    assert!(inc.distance.is_infinite());
    let scene = plane_scene(
        Vec3::new(0.0, 0.0, -2.0),
        white(0.1, 0.5, 0.5, 10.0),
        vec![light],
    );
    let p = probe_s(&scene);
    assert_eq!(p.lights.len(), 1);
    assert_eq!(p.lights[0].kind, "directional");
    assert_eq!(p.lights[0].index, 0);
    close3(p.lights[0].l, Vec3::new(-S45, 0.0, -S45), 1e-6);
    close3(p.lights[0].diffuse, Vec3::splat(0.35355), TOL);
    close3(p.lights[0].specular, Vec3::splat(0.015625), TOL);
    close3(p.color, Vec3::splat(0.36918), TOL);
    // With no ambient light, ambient is 0 even though ka = 0.1.
    close3(p.ambient.expect("ambient"), Vec3::ZERO, 0.0);
}

#[test]
fn point_light_only() {
    // P = (3, 0, -4), S = (0, 0, 0): P - S = (3, 0, -4), |P - S| = 5,
    // L = (0.6, 0, -0.8). N.L = 0.8; R = 2(0.8)N - L = (-0.6, 0, -0.8); V = N: R.V = 0.8
    // diffuse = 0.5 * 0.8 = 0.4; specular = 0.5 * 0.8^2 = 0.32; I = 0.72
    let light = Light::point(Vec3::new(3.0, 0.0, -4.0), 1.0);
    let inc = incidence(&light, Vec3::ZERO, N).expect("point");
    close3(inc.l, Vec3::new(0.6, 0.0, -0.8), 1e-6);
    close(inc.distance, 5.0, 1e-6);
    assert_eq!(inc.attenuation, 1.0, "no attenuation unless asked for");
    assert!(!inc.l_fallback);
    // L depends on S: from S = (3, 0, 0) the light is straight ahead.
    let inc2 = incidence(&light, Vec3::new(3.0, 0.0, 0.0), N).expect("point");
    close3(inc2.l, N, 1e-6);

    let scene = plane_scene(
        Vec3::new(0.0, 0.0, -2.0),
        white(0.1, 0.5, 0.5, 2.0),
        vec![light],
    );
    let p = probe_s(&scene);
    assert_eq!(p.lights[0].kind, "point");
    close3(p.lights[0].l, Vec3::new(0.6, 0.0, -0.8), 1e-5);
    close3(p.lights[0].r, Vec3::new(-0.6, 0.0, -0.8), 1e-5);
    close(p.lights[0].n_dot_l, 0.8, 1e-5);
    close(p.lights[0].r_dot_v, 0.8, 1e-5);
    close(p.lights[0].distance.expect("distance"), 5.0, 1e-5);
    close3(p.color, Vec3::splat(0.72), TOL);
    // round(255 * 0.72) = round(183.6) = 184
    assert_eq!(p.display, [184; 3]);
}

#[test]
fn blinn_half_vector() {
    // N = V = (0, 0, 1), L = (1/sqrt2, 0, 1/sqrt2) (45 degrees).
    // H = normalize(L + V) = (sin 22.5, 0, cos 22.5), N.H = cos 22.5 = 0.92388
    // (N.H)^4 = cos^4(22.5) = ((1 + cos 45)/2)^2 = 0.853553^2 = 0.728553
    // Phong instead: R = (-0.70711, 0, 0.70711), R.V = 0.70711, ^4 = 0.25
    let n = Vec3::Z;
    let l = Vec3::new(S45, 0.0, S45);
    let g = light_geometry(n, n, l, Model::Blinn, 1.0);
    let h = g.h.expect("H is defined");
    close3(
        h,
        Vec3::new(22.5f32.to_radians().sin(), 0.0, 22.5f32.to_radians().cos()),
        1e-6,
    );
    close(g.n_dot_h, 0.92388, 1e-5);
    close(g.factors.spec_base, 0.92388, 1e-5);
    close(specular_power(g.factors.spec_base, 4.0), 0.728553, 1e-5);
    // ks Is (N.H)^n = 0.5 * 1 * 0.728553 = 0.364277
    let m = white(0.0, 0.0, 0.5, 4.0);
    let c = contribution(&m, Vec3::ONE, g.factors, Terms::ALL);
    close3(c.specular, Vec3::splat(0.364277), 1e-5);

    let p = light_geometry(n, n, l, Model::Phong, 1.0);
    close(p.factors.spec_base, S45, 1e-6);
    let c = contribution(&m, Vec3::ONE, p.factors, Terms::ALL);
    // 0.5 * 0.70711^4 = 0.5 * 0.25 = 0.125
    close3(c.specular, Vec3::splat(0.125), 1e-6);

    // Through a scene: the point-light case above with model = "blinn".
    // L = (0.6, 0, -0.8), V = (0, 0, -1): L + V = (0.6, 0, -1.8),
    // H = (0.31623, 0, -0.94868), N.H = 0.94868, (N.H)^2 = 0.9.
    // I = 0.5 * 0.8 + 0.5 * 0.9 = 0.85
    let mut scene = plane_scene(
        Vec3::new(0.0, 0.0, -2.0),
        white(0.1, 0.5, 0.5, 2.0),
        vec![Light::point(Vec3::new(3.0, 0.0, -4.0), 1.0)],
    );
    scene.render.model = Model::Blinn;
    let p = probe_s(&scene);
    close3(
        p.lights[0].h.expect("H"),
        Vec3::new(0.31623, 0.0, -0.94868),
        1e-5,
    );
    close(p.lights[0].n_dot_h, 0.94868, 1e-5);
    close3(p.lights[0].specular, Vec3::splat(0.45), TOL);
    close3(p.color, Vec3::splat(0.85), TOL);
}

#[test]
fn attenuation_factor() {
    // 1/(kc + kl d + kq d^2) with [1, 0.5, 0.25], d = 2: 1/(1 + 1 + 1) = 1/3
    close(attenuation([1.0, 0.5, 0.25], 2.0), 1.0 / 3.0, 1e-7);
    // Constant only: 1/0.5 = 2 at any distance.
    close(attenuation([0.5, 0.0, 0.0], 123.0), 2.0, 1e-7);
    // Quadratic only: 1/(1 * 4^2) = 0.0625
    close(attenuation([0.0, 0.0, 1.0], 4.0), 0.0625, 1e-7);

    // A point light at distance 5 with [1, 0.1, 0.02]:
    // 1/(1 + 0.1 * 5 + 0.02 * 25) = 1/(1 + 0.5 + 0.5) = 0.5,
    // which halves diffuse (0.4 -> 0.2) and specular (0.32 -> 0.16): I = 0.36
    let mut light = Light::point(Vec3::new(3.0, 0.0, -4.0), 1.0);
    light.kind = LightKind::Point {
        position: Vec3::new(3.0, 0.0, -4.0),
        attenuation: Some([1.0, 0.1, 0.02]),
    };
    let inc = incidence(&light, Vec3::ZERO, N).expect("point");
    close(inc.attenuation, 0.5, 1e-6);
    let scene = plane_scene(
        Vec3::new(0.0, 0.0, -2.0),
        white(0.1, 0.5, 0.5, 2.0),
        vec![Light::ambient(0.0), light],
    );
    let p = probe_s(&scene);
    close(p.lights[0].attenuation, 0.5, 1e-6);
    close3(p.lights[0].diffuse, Vec3::splat(0.2), 1e-5);
    close3(p.lights[0].specular, Vec3::splat(0.16), 1e-5);
    close3(p.color, Vec3::splat(0.36), 1e-5);
}

/// Every subset of the three terms.
fn all_term_sets() -> Vec<Terms> {
    (0..8)
        .map(|b| Terms {
            ambient: b & 1 != 0,
            diffuse: b & 2 != 0,
            specular: b & 4 != 0,
        })
        .collect()
}

#[test]
fn terms_selection_in_the_functions() {
    // N = V = (0, 0, 1), L = (0.8, 0, 0.6): N.L = 0.6, R = (-0.8, 0, 0.6), R.V = 0.6
    // ambient  = ka Ia = 0.1 * 1          = 0.1
    // diffuse  = kd Is N.L = 0.5 * 0.6    = 0.3
    // specular = ks Is (R.V)^2 = 0.5 * 0.36 = 0.18
    let n = Vec3::Z;
    let g = light_geometry(n, n, Vec3::new(0.8, 0.0, 0.6), Model::Phong, 1.0);
    close(g.n_dot_l, 0.6, 1e-6);
    close(g.r_dot_v, 0.6, 1e-6);
    let m = white(0.1, 0.5, 0.5, 2.0);
    for t in all_term_sets() {
        let c = contribution(&m, Vec3::ONE, g.factors, t);
        let a = ambient(&m, Vec3::ONE, t);
        let expected = if t.ambient { 0.1 } else { 0.0 }
            + if t.diffuse { 0.3 } else { 0.0 }
            + if t.specular { 0.18 } else { 0.0 };
        close3(sum(a, [c]), Vec3::splat(expected), 1e-6);
        // A term that is off is exactly zero, not just small.
        if !t.ambient {
            assert_eq!(a, Vec3::ZERO);
        }
        if !t.diffuse {
            assert_eq!(c.diffuse, Vec3::ZERO);
        }
        if !t.specular {
            assert_eq!(c.specular, Vec3::ZERO);
        }
    }
}

#[test]
fn terms_selection_in_a_scene() {
    // The point-light case (ambient 0.1, diffuse 0.4, specular 0.32) with a
    // white ambient light of 1; [render] terms picks what is summed.
    for t in all_term_sets() {
        let mut scene = plane_scene(
            Vec3::new(0.0, 0.0, -2.0),
            white(0.1, 0.5, 0.5, 2.0),
            vec![
                Light::ambient(1.0),
                Light::point(Vec3::new(3.0, 0.0, -4.0), 1.0),
            ],
        );
        scene.render.terms = t;
        let expected = if t.ambient { 0.1 } else { 0.0 }
            + if t.diffuse { 0.4 } else { 0.0 }
            + if t.specular { 0.32 } else { 0.0 };
        let p = probe_s(&scene);
        close3(p.color, Vec3::splat(expected), 1e-5);
        assert_eq!(p.terms, t.names(), "probe reports the summed terms");
    }
}

#[test]
fn colour_modulation_per_channel() {
    // Cd = (1, 0.5, 0.25) on ambient and diffuse, Cs = (0.2, 0.4, 0.8) on specular.
    // Is = (1, 1, 0.5) * 2 = (2, 2, 1); Ia = (0.5, 1, 1) * 0.4 = (0.2, 0.4, 0.4).
    // Geometry as above: N.L = 0.6, (R.V)^2 = 0.36; ka = 0.1, kd = ks = 0.5.
    // ambient  = 0.1 * (0.2, 0.4, 0.4) * (1, 0.5, 0.25)        = (0.02, 0.02, 0.01)
    // diffuse  = 0.5 * 0.6 * (2, 2, 1) * (1, 0.5, 0.25)        = (0.6, 0.3, 0.075)
    // specular = 0.5 * 0.36 * (2, 2, 1) * (0.2, 0.4, 0.8)      = (0.072, 0.144, 0.144)
    // I = (0.692, 0.464, 0.229)
    let mut m = white(0.1, 0.5, 0.5, 2.0);
    m.color = Vec3::new(1.0, 0.5, 0.25);
    m.specular = Vec3::new(0.2, 0.4, 0.8);
    let mut amb = Light::ambient(0.4);
    amb.color = Vec3::new(0.5, 1.0, 1.0);
    let mut pt = Light::point(Vec3::new(0.8, 0.0, 0.6), 2.0);
    pt.color = Vec3::new(1.0, 1.0, 0.5);
    let lights = vec![amb, pt];
    close3(strength(&lights[1]), Vec3::new(2.0, 2.0, 1.0), 1e-6);
    let ia = ambient_strength(&lights);
    close3(ia, Vec3::new(0.2, 0.4, 0.4), 1e-6);

    let n = Vec3::Z;
    let inc = incidence(&lights[1], Vec3::ZERO, n).expect("point");
    let g = light_geometry(n, n, inc.l, Model::Phong, inc.attenuation);
    let a = ambient(&m, ia, Terms::ALL);
    let c = contribution(&m, inc.strength, g.factors, Terms::ALL);
    close3(a, Vec3::new(0.02, 0.02, 0.01), 1e-6);
    close3(c.diffuse, Vec3::new(0.6, 0.3, 0.075), 1e-6);
    close3(c.specular, Vec3::new(0.072, 0.144, 0.144), 1e-6);
    let i = sum(a, [c]);
    close3(i, Vec3::new(0.692, 0.464, 0.229), 1e-6);
    // round(255 * (0.692, 0.464, 0.229)) = round(176.46, 118.32, 58.395) = (176, 118, 58)
    assert_eq!(color::to_rgb8(i, Transfer::Linear), [176, 118, 58]);
}

#[test]
fn linear_transfer() {
    // byte = round(255 * clamp(I, 0, 1))
    assert_eq!(to_byte(0.0, Transfer::Linear), 0);
    assert_eq!(to_byte(1.0, Transfer::Linear), 255);
    // 255 * 0.5 = 127.5 -> 128 (halves round up)
    assert_eq!(to_byte(0.5, Transfer::Linear), 128);
    // 255 * 0.4 = 102.0 -> 102
    assert_eq!(to_byte(0.4, Transfer::Linear), 102);
    // 255 * 0.2 = 51.0 -> 51
    assert_eq!(to_byte(0.2, Transfer::Linear), 51);
    // 255 * 0.7364 = 187.78 -> 188
    assert_eq!(to_byte(0.7364, Transfer::Linear), 188);
    // 255 * 0.001 = 0.255 -> 0; 255 * 0.002 = 0.51 -> 1
    assert_eq!(to_byte(0.001, Transfer::Linear), 0);
    assert_eq!(to_byte(0.002, Transfer::Linear), 1);
    // clamped: 1.9 -> 1 -> 255, -0.3 -> 0 -> 0
    assert_eq!(to_byte(1.9, Transfer::Linear), 255);
    assert_eq!(to_byte(-0.3, Transfer::Linear), 0);
    // NaN never reaches a pixel as garbage: it shows as 0; infinity clamps to 1.
    assert_eq!(to_byte(f32::NAN, Transfer::Linear), 0);
    assert_eq!(to_byte(f32::INFINITY, Transfer::Linear), 255);
    assert_eq!(to_byte(f32::NEG_INFINITY, Transfer::Linear), 0);
    // Every code 0..=255 is reachable from k/255.
    for k in 0..=255u8 {
        assert_eq!(to_byte(f32::from(k) / 255.0, Transfer::Linear), k);
    }
}

#[test]
fn srgb_transfer() {
    // sRGB: 12.92 v for v <= 0.0031308, else 1.055 v^(1/2.4) - 0.055
    // 0.5: 1.055 * 0.5^(0.416667) - 0.055 = 1.055 * 0.749154 - 0.055 = 0.735357;
    //      255 * 0.735357 = 187.52 -> 188
    close(srgb_encode(0.5), 0.735357, 1e-5);
    assert_eq!(to_byte(0.5, Transfer::Srgb), 188);
    // The boundary 0.0031308: 12.92 * 0.0031308 = 0.0404499; the curve gives
    // 1.055 * 0.0031308^(1/2.4) - 0.055 = 0.0404500 too (continuous), 255 * 0.04045 = 10.31 -> 10
    close(srgb_encode(0.003_130_8), 0.040_449_9, 1e-6);
    close(srgb_encode(0.003_131), 0.040_452, 1e-5);
    assert_eq!(to_byte(0.003_130_8, Transfer::Srgb), 10);
    // Linear segment: 12.92 * 0.001 = 0.01292; 255 * 0.01292 = 3.29 -> 3
    close(srgb_encode(0.001), 0.01292, 1e-7);
    assert_eq!(to_byte(0.001, Transfer::Srgb), 3);
    // 0.2140: 1.055 * 0.2140^(1/2.4) - 0.055 = 1.055 * 0.526018 - 0.055 = 0.499956;
    //         255 * 0.499956 = 127.489 -> 127 (128 needs 0.214041 or more)
    close(srgb_encode(0.2140), 0.499956, 1e-5);
    assert_eq!(to_byte(0.2140, Transfer::Srgb), 127);
    // 0.2141: 255 * 0.500064 = 127.516 -> 128
    assert_eq!(to_byte(0.2141, Transfer::Srgb), 128);
    // 0.18 (middle grey): 255 * 0.461356 = 117.65 -> 118
    assert_eq!(to_byte(0.18, Transfer::Srgb), 118);
    // Ends and clamping.
    assert_eq!(to_byte(0.0, Transfer::Srgb), 0);
    assert_eq!(to_byte(1.0, Transfer::Srgb), 255);
    assert_eq!(to_byte(3.0, Transfer::Srgb), 255);
    assert_eq!(to_byte(-1.0, Transfer::Srgb), 0);
    assert_eq!(to_byte(f32::NAN, Transfer::Srgb), 0);
    // decode inverts encode.
    for v in [0.0, 0.001, 0.003_130_8, 0.05, 0.2140, 0.5, 0.9, 1.0] {
        close(srgb_decode(srgb_encode(v)), v, 1e-5);
    }
    // Dark tones get more codes than with linear: 0.05 -> 63 instead of 13.
    assert_eq!(to_byte(0.05, Transfer::Srgb), 63);
    assert_eq!(to_byte(0.05, Transfer::Linear), 13);
}

#[test]
fn srgb_scene_display() {
    // The scene's transfer chooses the encoding of the same linear value:
    // point-light case with kd = 0.625, ks = 0: I = 0.625 * 0.8 = 0.5
    // linear: 128; srgb: 188.
    let mut scene = plane_scene(
        Vec3::new(0.0, 0.0, -2.0),
        white(0.0, 0.625, 0.0, 1.0),
        vec![Light::point(Vec3::new(3.0, 0.0, -4.0), 1.0)],
    );
    let p = probe_s(&scene);
    close3(p.color, Vec3::splat(0.5), 1e-5);
    assert_eq!(p.display, [128; 3]);
    scene.render.transfer = Transfer::Srgb;
    let p = probe_s(&scene);
    close3(p.color, Vec3::splat(0.5), 1e-5);
    assert_eq!(p.display, [188; 3]);
}

#[test]
fn guard_no_specular_when_light_is_behind() {
    let n = Vec3::Z;
    // L = (0.6, 0, -0.8): N.L = -0.8 < 0. R = 2(-0.8)N - L = (-0.6, 0, -0.8).
    // V = normalize(-0.99, 0, 0.141) is in front of the surface, and
    // R.V = 0.594 - 0.113 = 0.48 > 0: without the guard a highlight would appear.
    let v = Vec3::new(-0.99, 0.0, 0.141).normalize();
    let g = light_geometry(n, v, Vec3::new(0.6, 0.0, -0.8), Model::Phong, 1.0);
    assert!(g.n_dot_l < 0.0);
    assert!(g.r_dot_v > 0.4, "R.V = {}", g.r_dot_v);
    assert_eq!(g.factors.diffuse, 0.0);
    assert_eq!(g.factors.spec_base, 0.0);
    let m = white(0.1, 0.9, 0.9, 1.0);
    assert_eq!(
        contribution(&m, Vec3::ONE, g.factors, Terms::ALL),
        Contribution::default()
    );
    // Blinn too: N.H > 0 here, but the light is behind.
    let b = light_geometry(n, v, Vec3::new(0.6, 0.0, -0.8), Model::Blinn, 1.0);
    assert_eq!(b.factors.spec_base, 0.0);

    // Exactly along the surface: N.L = 0, R = -L = (-1, 0, 0) = V so R.V = 1,
    // still no light at all.
    let g = light_geometry(n, Vec3::NEG_X, Vec3::X, Model::Phong, 1.0);
    assert_eq!(g.n_dot_l, 0.0);
    close(g.r_dot_v, 1.0, 1e-6);
    assert_eq!(
        g.factors,
        LightFactors {
            diffuse: 0.0,
            spec_base: 0.0,
            weight: 1.0
        }
    );
}

/// A small deterministic generator of unit vectors.
fn unit_vectors(count: usize) -> Vec<Vec3> {
    let mut state = 0x2545_f491_4f6c_dd1d_u64;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 40) as f32 / (1u64 << 24) as f32 * 2.0 - 1.0
    };
    let mut out = Vec::with_capacity(count);
    while out.len() < count {
        let v = Vec3::new(next(), next(), next());
        if let Some(u) = v.try_normalize() {
            out.push(u);
        }
    }
    out
}

#[test]
fn guard_r_dot_v_is_clamped() {
    // With V = R/|R| (the eye on the reflection path), rounding makes R.V =
    // |R| a little above 1 for some L; 1.0000001^1e7 would be about 3, a
    // highlight brighter than ks Is. The clamp keeps it at most ks Is = 1.
    let m = white(0.0, 0.0, 1.0, 1e7);
    let mut above_one = 0;
    let dirs = unit_vectors(4000);
    for pair in dirs.chunks(2) {
        let (n, l) = (pair[0], pair[1]);
        let n_dot_l = n.dot(l);
        let (n, l) = if n_dot_l > 0.0 { (n, l) } else { (n, -l) };
        let r = 2.0 * n.dot(l) * n - l;
        let Some(v) = r.try_normalize() else {
            continue;
        };
        let v = if n.dot(v) < 0.0 { -v } else { v };
        for model in [Model::Phong, Model::Blinn] {
            let g = light_geometry(n, v, l, model, 1.0);
            if model == Model::Phong && g.r_dot_v > 1.0 {
                above_one += 1;
            }
            assert!(g.factors.spec_base <= 1.0 && g.factors.spec_base >= 0.0);
            assert!(g.factors.diffuse <= 1.0 && g.factors.diffuse >= 0.0);
            let c = contribution(&m, Vec3::ONE, g.factors, Terms::ALL);
            assert!(
                c.specular.max_element() <= 1.0,
                "specular {} > ks Is for R.V = {}",
                c.specular,
                g.r_dot_v
            );
            assert!(c.specular.is_finite() && c.diffuse.is_finite());
        }
    }
    assert!(
        above_one > 0,
        "the test should meet R.V > 1 from rounding at least once"
    );
    // The power itself: a base of 1 (or above) gives exactly 1 for any n.
    assert_eq!(specular_power(1.0, 1e30), 1.0);
    assert_eq!(specular_power(1.000_000_1, 1e7), 1.0);
    assert_eq!(specular_power(0.0, 1.0), 0.0);
    // 0.5^3 = 0.125
    close(specular_power(0.5, 3.0), 0.125, 1e-7);
}

#[test]
fn guard_point_light_exactly_at_s() {
    // A point light at S has no direction: L falls back to N (full diffuse),
    // and attenuation [0, 0, 1] at d = 0 would divide by zero: the
    // denominator is kept at >= 1e-6, so the factor is 1e6 (finite).
    let mut light = Light::point(Vec3::ZERO, 1.0);
    let inc = incidence(&light, Vec3::ZERO, N).expect("point");
    assert!(inc.l_fallback);
    assert_eq!(inc.l, N);
    assert_eq!(inc.distance, 0.0);
    light.kind = LightKind::Point {
        position: Vec3::ZERO,
        attenuation: Some([0.0, 0.0, 1.0]),
    };
    let inc = incidence(&light, Vec3::ZERO, N).expect("point");
    close(inc.attenuation, 1e6, 1.0);
    let g = light_geometry(N, N, inc.l, Model::Phong, inc.attenuation);
    let m = white(0.1, 0.9, 0.9, 200.0);
    let c = contribution(&m, inc.strength, g.factors, Terms::ALL);
    assert!(c.diffuse.is_finite() && c.specular.is_finite());
    assert!(c.diffuse.x > 1.0, "the light is right on the surface");

    // Through the renderer and the probe: a light sitting on the plane at S.
    for att in [None, Some([0.0, 0.0, 1.0])] {
        let mut l = Light::point(Vec3::ZERO, 1.0);
        l.kind = LightKind::Point {
            position: Vec3::ZERO,
            attenuation: att,
        };
        let scene = plane_scene(Vec3::new(0.0, 0.0, -2.0), m.clone(), vec![l]);
        let p = probe_s(&scene);
        assert!(p.color.iter().all(|c| c.is_finite()), "{:?}", p.color);
        assert!(p.lights[0].l.iter().all(|c| c.is_finite()));
        let frame = render::render(&scene, 32, 24);
        assert_eq!(frame.stats.non_finite, 0);
    }
}

#[test]
fn guard_blinn_without_half_vector() {
    // L = -V: L + V = 0 has no direction, so H is undefined and there is no
    // specular (rather than NaN from normalizing a zero vector).
    let n = Vec3::Z;
    let l = Vec3::new(0.6, 0.0, 0.8);
    let g = light_geometry(n, -l, l, Model::Blinn, 1.0);
    assert!(g.h.is_none());
    assert_eq!(g.n_dot_h, 0.0);
    assert_eq!(g.factors.spec_base, 0.0);
    // N.L = 0.8 > 0: the diffuse term is unaffected.
    close(g.factors.diffuse, 0.8, 1e-6);
    let c = contribution(&white(0.0, 0.5, 1.0, 1.0), Vec3::ONE, g.factors, Terms::ALL);
    assert_eq!(c.specular, Vec3::ZERO);
    close3(c.diffuse, Vec3::splat(0.4), 1e-6);
    // The realistic case (V in front, L = -V behind): no specular either.
    let g = light_geometry(n, l, -l, Model::Blinn, 1.0);
    assert!(g.h.is_none());
    assert_eq!(
        g.factors,
        LightFactors {
            diffuse: 0.0,
            spec_base: 0.0,
            weight: 1.0
        }
    );
}

#[test]
fn guard_extreme_values_saturate() {
    // Is = 10 * f32::MAX overflows: strength saturates at f32::MAX, and
    // every product stays finite (the display clamps to 255).
    let mut l = Light::directional(Vec3::new(0.0, 0.0, 1.0), f32::MAX);
    l.color = Vec3::splat(10.0);
    assert_eq!(strength(&l), Vec3::splat(f32::MAX));
    let scene = plane_scene(
        Vec3::new(0.0, 0.0, -2.0),
        white(1.0, 1.0, 1.0, 1.0),
        vec![l.clone(), l.clone(), {
            let mut a = Light::ambient(f32::MAX);
            a.color = Vec3::splat(10.0);
            a
        }],
    );
    let p = probe_s(&scene);
    assert!(p.color.iter().all(|c| c.is_finite()));
    assert_eq!(p.display, [255; 3]);
    let frame = render::render(&scene, 16, 12);
    assert_eq!(frame.stats.non_finite, 0);
    // A material that is all zeros gives exactly black.
    let m = Material::new("black", 0.0, 0.0, 0.0, 1.0);
    let f = LightFactors {
        diffuse: 1.0,
        spec_base: 1.0,
        weight: 1.0,
    };
    assert_eq!(
        shading::accumulate(Vec3::ZERO, contribution(&m, Vec3::ONE, f, Terms::ALL)),
        Vec3::ZERO
    );
}

mod properties {
    use glam::Vec3;
    use lightlab::pixel::shading::{contribution, light_geometry};
    use lightlab::scene::{Material, Model, Terms};
    use proptest::prelude::*;

    fn unit() -> impl Strategy<Value = Vec3> {
        (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0)
            .prop_filter_map("non-zero", |(x, y, z)| Vec3::new(x, y, z).try_normalize())
    }

    proptest! {
        /// For any unit N, V (facing each other), L and valid material:
        /// 0 <= diffuse <= kd Is Cd and 0 <= specular <= ks Is Cs, all finite.
        #[test]
        fn terms_are_bounded(
            n in unit(), v in unit(), l in unit(),
            kd in 0.0f32..=1.0, ks in 0.0f32..=1.0, exp in 1.0f32..1e6,
            is in 0.0f32..10.0, blinn: bool,
        ) {
            let v = if n.dot(v) < 0.0 { -v } else { v };
            let model = if blinn { Model::Blinn } else { Model::Phong };
            let g = light_geometry(n, v, l, model, 1.0);
            let m = Material::new("m", 0.0, kd, ks, exp);
            let c = contribution(&m, Vec3::splat(is), g.factors, Terms::ALL);
            prop_assert!(c.diffuse.is_finite() && c.specular.is_finite());
            prop_assert!(c.diffuse.min_element() >= 0.0 && c.specular.min_element() >= 0.0);
            prop_assert!(c.diffuse.max_element() <= kd * is * (1.0 + 1e-6));
            prop_assert!(c.specular.max_element() <= ks * is * (1.0 + 1e-6));
            if g.n_dot_l <= 0.0 {
                prop_assert_eq!(c.diffuse + c.specular, Vec3::ZERO);
            }
        }
    }
}
