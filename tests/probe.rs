//! The probe and the renderer agree byte for byte (the scalar reference
//! path; the fast path, the default, within one display code), and the
//! probe's JSON has every field of docs/scene-format.md section 4.

use crate::util::{preset, presets};
use lightlab::color;
use lightlab::probe::probe;
use lightlab::render::{RenderPath, Renderer};
use serde_json::Value;

/// A grid of pixels covering the image, corners and edges included.
fn grid(width: u32, height: u32) -> Vec<(u32, u32)> {
    let mut out = Vec::new();
    let (nx, ny) = (12u32, 10u32);
    for j in 0..ny {
        for i in 0..nx {
            out.push((i * (width - 1) / (nx - 1), j * (height - 1) / (ny - 1)));
        }
    }
    // The centre and its neighbours (the sphere's silhouette region).
    for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
        out.push((width / 2 + dx, height / 2 + dy));
    }
    out
}

#[test]
fn probe_matches_render_on_every_preset() {
    let mut renderer = Renderer::with_path(2, RenderPath::Scalar);
    let mut fast = Renderer::new(2);
    let mut all_misses = 0;
    for (name, path) in presets() {
        let scene = crate::util::load(&path);
        for (w, h) in [(96, 72), (160, 120)] {
            let frame = renderer.render(&scene, w, h).clone();
            let fast_frame = fast.render(&scene, w, h).clone();
            assert_eq!(frame.stats.non_finite, 0, "{name} {w}x{h}");
            assert_eq!(fast_frame.stats.non_finite, 0, "{name} {w}x{h}");
            let pixels = grid(w, h);
            assert!(pixels.len() >= 50);
            let (mut hits, mut misses) = (0, 0);
            for &(x, y) in &pixels {
                let p = probe(&scene, w, h, x, y);
                assert_eq!(p.pixel, [x, y]);
                assert_eq!(p.size, [w, h]);
                assert_eq!(
                    p.display,
                    frame.pixel(x, y),
                    "{name} {w}x{h}: probe and render differ at ({x}, {y}): {:?}",
                    p.color
                );
                crate::util::within_one_code(
                    p.display,
                    fast_frame.pixel(x, y),
                    &format!("{name} {w}x{h} fast path at ({x}, {y})"),
                );
                if p.hit {
                    hits += 1;
                } else {
                    misses += 1;
                }
            }
            assert!(hits > 10, "{name}: too few hit pixels sampled ({hits})");
            all_misses += misses;
        }
    }
    assert!(
        all_misses > 50,
        "the background was sampled too ({all_misses})"
    );
}

#[test]
fn probe_matches_every_pixel_of_a_small_image() {
    // Denser than the grid: every pixel of a 40x30 image of the default scene.
    let scene = preset("default");
    let frame = Renderer::with_path(1, RenderPath::Scalar)
        .render(&scene, 40, 30)
        .clone();
    let fast = Renderer::new(1).render(&scene, 40, 30).clone();
    for y in 0..30 {
        for x in 0..40 {
            let p = probe(&scene, 40, 30, x, y);
            assert_eq!(p.display, frame.pixel(x, y), "({x}, {y})");
            crate::util::within_one_code(p.display, fast.pixel(x, y), "fast path");
        }
    }
}

fn array_of_numbers(v: &Value, len: usize, what: &str) {
    let a = v
        .as_array()
        .unwrap_or_else(|| panic!("{what} is not an array: {v}"));
    assert_eq!(a.len(), len, "{what}");
    assert!(a.iter().all(Value::is_number), "{what}: {v}");
}

/// Checks a probe JSON object of a hit against docs/scene-format.md section 4.
pub fn assert_hit_fields(j: &Value) {
    for key in [
        "pixel", "size", "hit", "object", "kind", "point", "normal", "view", "ambient", "lights",
        "color", "display",
    ] {
        assert!(j.get(key).is_some(), "probe JSON lacks {key}: {j}");
    }
    assert_eq!(j["hit"], Value::Bool(true));
    array_of_numbers(&j["pixel"], 2, "pixel");
    array_of_numbers(&j["size"], 2, "size");
    assert!(j["object"].is_u64());
    assert!(j["kind"].is_string());
    for key in ["point", "normal", "view", "ambient", "color"] {
        array_of_numbers(&j[key], 3, key);
    }
    array_of_numbers(&j["display"], 3, "display");
    assert!(
        j["display"]
            .as_array()
            .expect("array")
            .iter()
            .all(|b| b.as_u64().is_some_and(|b| b <= 255))
    );
    let lights = j["lights"].as_array().expect("lights is an array");
    for l in lights {
        for key in [
            "index", "kind", "L", "R", "n_dot_l", "r_dot_v", "shadowed", "diffuse", "specular",
        ] {
            assert!(l.get(key).is_some(), "light lacks {key}: {l}");
        }
        assert!(l["index"].is_u64());
        assert!(l["kind"].is_string());
        for key in ["L", "R", "diffuse", "specular"] {
            array_of_numbers(&l[key], 3, key);
        }
        assert!(l["n_dot_l"].is_number());
        assert!(l["r_dot_v"].is_number());
        assert!(l["shadowed"].is_boolean());
    }
}

#[test]
fn probe_json_has_the_spec_fields_for_a_hit() {
    let scene = preset("default");
    // The centre of a 640x480 image sees the sphere.
    let p = probe(&scene, 640, 480, 320, 240);
    let j = serde_json::to_value(&p).expect("serializes");
    assert_hit_fields(&j);
    assert_eq!(j["pixel"], serde_json::json!([320, 240]));
    assert_eq!(j["size"], serde_json::json!([640, 480]));
    assert_eq!(j["object"], 0);
    assert_eq!(j["kind"], "sphere");
    // Light indices count the ambient light too: room = 0 (ambient, not
    // listed), sun = 1 (directional), bulb = 2 (point).
    let lights = j["lights"].as_array().expect("lights");
    assert_eq!(lights.len(), 2);
    assert_eq!(lights[0]["index"], 1);
    assert_eq!(lights[0]["kind"], "directional");
    assert_eq!(lights[1]["index"], 2);
    assert_eq!(lights[1]["kind"], "point");
    // Unit vectors are unit vectors.
    for key in ["normal", "view"] {
        let v: Vec<f64> = j[key]
            .as_array()
            .expect("array")
            .iter()
            .map(|x| x.as_f64().expect("number"))
            .collect();
        let len = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        assert!((len - 1.0).abs() < 1e-5, "{key} has length {len}");
    }
    // The floor, lower in the image.
    let floor = probe(&scene, 640, 480, 320, 470);
    let j = serde_json::to_value(&floor).expect("serializes");
    assert_hit_fields(&j);
    assert_eq!(j["object"], 1);
    assert_eq!(j["kind"], "plane");
}

#[test]
fn probe_json_for_a_miss_is_the_background() {
    let scene = preset("default");
    // The top-left corner looks above the floor's horizon: nothing there.
    let p = probe(&scene, 640, 480, 0, 0);
    let j = serde_json::to_value(&p).expect("serializes");
    assert_eq!(j["hit"], Value::Bool(false));
    assert!(j.get("object").is_none_or(Value::is_null));
    assert!(j.get("point").is_none_or(Value::is_null));
    let bg = scene.render.background;
    assert_eq!(p.color, bg.to_array());
    assert_eq!(p.display, color::to_rgb8(bg, scene.render.transfer));
    // background [0.05, 0.05, 0.08]: round(12.75, 12.75, 20.4) = (13, 13, 20)
    assert_eq!(j["display"], serde_json::json!([13, 13, 20]));
    array_of_numbers(&j["color"], 3, "color");
    assert_eq!(j["lights"], serde_json::json!([]));
}

#[test]
fn probe_sum_is_ambient_plus_lights() {
    // I = ambient + sum (diffuse + specular), exactly as listed (in scenes
    // without mirror reflection or refraction, which would add more).
    for (name, path) in presets() {
        let scene = crate::util::load(&path);
        if scene.effects.max_depth > 0 && scene.materials.iter().any(|m| m.kr > 0.0 || m.kt > 0.0) {
            continue;
        }
        let p = probe(&scene, 96, 72, 48, 36);
        assert!(p.hit, "{name}: the centre sees the sphere");
        if let Some(g) = &p.gouraud {
            // Gouraud: the blend of the corners' colours, which are each the
            // Phong sum at a vertex.
            let mut i = glam::Vec3::ZERO;
            for (c, w) in g.corners.iter().zip(g.weights) {
                i += glam::Vec3::from(c.color) * w;
            }
            crate::util::close3(i, p.color, 1e-6);
            continue;
        }
        let mut i = glam::Vec3::from(p.ambient.expect("ambient"));
        for l in &p.lights {
            i += glam::Vec3::from(l.diffuse) + glam::Vec3::from(l.specular);
        }
        crate::util::close3(i, p.color, 1e-6);
    }
}

mod properties {
    use crate::util::preset;
    use glam::Vec3;
    use lightlab::probe::probe;
    use lightlab::render::{RenderPath, Renderer};
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

        /// From any camera position around the scene, with either model and
        /// transfer and shadows on or off, the probe and the renderer agree.
        #[test]
        fn probe_matches_render_from_any_camera(
            azimuth in 0.0f32..std::f32::consts::TAU,
            height in -0.5f32..4.0,
            distance in 2.5f32..12.0,
            blinn: bool,
            srgb: bool,
            shadows: bool,
            px in 0u32..48,
            py in 0u32..36,
        ) {
            let mut scene = preset("default");
            scene.camera.eye = Vec3::new(
                distance * azimuth.sin(),
                height,
                distance * azimuth.cos(),
            );
            if blinn {
                scene.render.model = lightlab::scene::Model::Blinn;
            }
            if srgb {
                scene.render.transfer = lightlab::scene::Transfer::Srgb;
            }
            scene.effects.shadows = shadows;
            prop_assume!(scene.problems().is_empty());
            let frame = Renderer::with_path(2, RenderPath::Scalar).render(&scene, 48, 36).clone();
            let fast = Renderer::new(2).render(&scene, 48, 36).clone();
            prop_assert_eq!(frame.stats.non_finite, 0);
            prop_assert_eq!(fast.stats.non_finite, 0);
            for (x, y) in [(px, py), (24, 18), (0, 35), (47, 0)] {
                let p = probe(&scene, 48, 36, x, y);
                prop_assert_eq!(p.display, frame.pixel(x, y));
                let f = fast.pixel(x, y);
                prop_assert!(
                    p.display.iter().zip(&f).all(|(a, b)| a.abs_diff(*b) <= 1),
                    "fast path {:?} vs probe {:?}", f, p.display
                );
            }
        }
    }
}
