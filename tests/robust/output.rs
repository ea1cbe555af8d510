//! Output: sums far above 1 and inputs at the limits validation allows give
//! finite pixels in range; the display encoders never see (or give) NaN or
//! a negative; the non-finite counter counts, and is 0 for every preset.

use super::strategies::{config, render_clean};
use crate::util::presets;
use glam::Vec3;
use lightlab::color::{clamp01, srgb_decode, srgb_encode, to_byte, to_rgb8};
use lightlab::io::parse_scene;
use lightlab::probe::probe;
use lightlab::render::Renderer;
use lightlab::scene::{Light, Material, Transfer};
use proptest::prelude::*;

/// Special values: NaN, signed zeros, -1, infinities, subnormals, limits.
const SPECIAL: [f32; 14] = [
    f32::NAN,
    -f32::NAN,
    0.0,
    -0.0,
    -1.0,
    f32::INFINITY,
    f32::NEG_INFINITY,
    1e-45,
    -1e-45,
    1e-40,
    f32::MIN_POSITIVE,
    f32::MAX,
    f32::MIN,
    1.0 + f32::EPSILON,
];

#[test]
fn the_display_encoders_never_see_or_give_nan_or_a_negative() {
    for v in SPECIAL {
        for (name, e) in [
            ("clamp01", clamp01(v)),
            ("srgb_encode", srgb_encode(v)),
            ("srgb_decode", srgb_decode(v)),
        ] {
            assert!(
                (0.0..=1.0).contains(&e) && e.is_sign_positive(),
                "{name}({v:?}) = {e:?}"
            );
        }
        let expected_linear = if v > 0.0 {
            (f64::from(v.min(1.0)) * 255.0).round() as u8
        } else {
            0 // NaN, -0.0 and negatives are black
        };
        assert_eq!(
            to_byte(v, Transfer::Linear),
            expected_linear,
            "linear {v:?}"
        );
        let srgb = to_byte(v, Transfer::Srgb);
        assert_eq!(srgb, if v >= 1.0 { 255 } else { 0 }, "srgb {v:?}");
    }
    // The hand values of docs/scene-format.md section 2.
    assert_eq!(to_byte(0.4, Transfer::Linear), 102);
    assert_eq!(to_byte(0.5, Transfer::Linear), 128, "round(127.5) = 128");
    assert_eq!(to_byte(1.9, Transfer::Linear), 255);
    assert_eq!(
        to_rgb8(Vec3::new(f32::NAN, -0.0, 3e38), Transfer::Srgb),
        [0, 0, 255]
    );
}

/// The f64 sRGB curve of IEC 61966-2-1.
fn srgb_reference(v: f64) -> f64 {
    if v <= 0.003_130_8 {
        12.92 * v
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    }
}

proptest! {
    #![proptest_config(config(2048))]

    /// Every f32 bit pattern (NaN payloads, subnormals, infinities included)
    /// gives byte = round(255 * clamp(v, 0, 1)) (linear) and round(255 *
    /// srgb(clamp(v, 0, 1))) (sRGB), except within 1e-3 of a half code,
    /// where f32 rounding may go either way.
    #[test]
    fn to_byte_is_round_255_clamp_for_every_bit_pattern(bits in any::<u32>()) {
        let v = f32::from_bits(bits);
        let c = if v > 0.0 { f64::from(v.min(1.0)) } else { 0.0 };
        for (transfer, exact) in [
            (Transfer::Linear, 255.0 * c),
            (Transfer::Srgb, 255.0 * srgb_reference(c)),
        ] {
            let got = to_byte(v, transfer);
            let frac = exact - exact.floor();
            if (frac - 0.5).abs() > 1e-3 {
                prop_assert_eq!(got, exact.round() as u8, "{:?}({:?}): exact {}", transfer, v, exact);
            } else {
                prop_assert!(got == exact.floor() as u8 || got == exact.ceil() as u8);
            }
        }
    }
}

#[test]
fn sums_far_above_one_are_clamped_to_255() {
    // ka = kd = ks = 1 and eight bright lights: I is far above 1 wherever a
    // light reaches, and every such pixel is full white.
    let mut scene = crate::util::preset("default");
    for m in &mut scene.materials {
        *m = Material::new(&m.name, 1.0, 1.0, 1.0, 1.0);
    }
    scene.lights = vec![Light::ambient(50.0)];
    for i in 0..8 {
        let a = i as f32 * 0.8;
        scene.lights.push(Light::point(
            Vec3::new(4.0 * a.cos(), 3.0, 4.0 * a.sin()),
            1e3,
        ));
        scene
            .lights
            .push(Light::directional(Vec3::new(a.cos(), -1.0, a.sin()), 1e3));
    }
    for shadows in [false, true] {
        scene.effects.shadows = shadows;
        let frame = render_clean(&scene, 48, 36, "sums above 1");
        let mut hits = 0;
        for (i, px) in frame.rgba.chunks_exact(4).enumerate() {
            let lin = frame.linear[i];
            if probe(&scene, 48, 36, i as u32 % 48, i as u32 / 48).hit {
                hits += 1;
                assert!(lin.min_element() > 1.0, "I = {lin} (ambient alone is 50)");
                assert_eq!(&px[..3], &[255, 255, 255]);
            }
        }
        assert!(hits > 0);
    }
}

/// The default scene with every colour and intensity at 3.4e38 (f32::MAX
/// is 3.4028235e38: these are finite f32, so validation accepts them), a
/// point light with an attenuation whose factor is 1e6, and n at 1e7.
const AT_THE_LIMITS: &str = r#"
[camera]
eye    = [0.0, 1.5, 5.0]
target = [0.0, 0.8, 0.0]

[render]
background = [3.4e38, 0.0, 3.4e38]

[effects]
shadows = true

[materials.red]
color    = [3.4e38, 3.4e38, 0.0]
specular = [3.4e38, 0.0, 3.4e38]
ka = 1.0
kd = 1.0
ks = 1.0
n  = 1e7

[materials.floor]
color = [3.4e38, 1e-45, 3.4e38]
ka = 1.0
kd = 1.0
ks = 1.0
n  = 1.0

[[lights]]
ambient = { color = [3.4e38, 3.4e38, 3.4e38], intensity = 3.4e38 }

[[lights]]
ambient = { color = [3.4e38, 3.4e38, 3.4e38], intensity = 3.4e38 }

[[lights]]
directional = { color = [3.4e38, 3.4e38, 3.4e38], intensity = 3.4e38, direction = [-1.0, -1.0, -1.0] }

[[lights]]
point = { color = [3.4e38, 3.4e38, 3.4e38], intensity = 3.4e38, position = [3.0, 4.0, 2.0], attenuation = [1e-45, 0.0, 1e-45] }

[[objects]]
sphere = { center = [0.0, 1.0, 0.0], radius = 1.0, material = "red" }

[[objects]]
plane = { coefficients = [0.0, 1.0, 0.0, 0.0], material = "floor" }
"#;

#[test]
fn colours_and_intensities_at_the_limits_give_finite_pixels() {
    let loaded = parse_scene(AT_THE_LIMITS, "limits.toml")
        .unwrap_or_else(|e| panic!("the limits are valid:\n{e}"));
    let mut scene = loaded.scene;
    for transfer in [Transfer::Linear, Transfer::Srgb] {
        for shadows in [false, true] {
            scene.render.transfer = transfer;
            scene.effects.shadows = shadows;
            let frame = render_clean(&scene, 48, 36, "at the limits");
            for (i, px) in frame.rgba.chunks_exact(4).enumerate() {
                let (x, y) = (i as u32 % 48, i as u32 / 48);
                let p = probe(&scene, 48, 36, x, y);
                assert_eq!(&px[..3], &p.display, "probe = render at ({x}, {y})");
                assert!(p.color.iter().all(|c| c.is_finite() && *c >= 0.0));
                // Where a channel's colour is 3.4e38 it saturates to white;
                // the background's middle channel is 0.
                if !p.hit {
                    assert_eq!(p.display, [255, 0, 255]);
                }
            }
        }
    }
}

#[test]
fn the_non_finite_counter_is_zero_for_every_preset() {
    for (name, path) in presets() {
        let mut scene = crate::util::load(&path);
        for shadows in [scene.effects.shadows, true] {
            scene.effects.shadows = shadows;
            render_clean(&scene, 48, 36, &format!("{name}, shadows {shadows}"));
        }
    }
}

#[test]
fn a_non_finite_value_is_counted_and_never_reaches_a_pixel() {
    // A scene built in code may break the invariants validation keeps: a
    // NaN in a material colour. The renderer must count every such pixel
    // (so a test can fail on it) and display it as 0, never as NaN or as a
    // saturated 255 that hides the problem.
    let mut scene = crate::util::preset("default");
    scene.materials[0].color = Vec3::new(f32::NAN, 0.2, 0.2);
    let mut r = Renderer::new(1);
    r.keep_linear = true;
    let frame = r.render(&scene, 48, 36).clone();
    let ball = (0..48 * 36)
        .filter(|&i| {
            let p = probe(&scene, 48, 36, i % 48, i / 48);
            p.object == Some(0)
        })
        .collect::<Vec<_>>();
    assert!(!ball.is_empty());
    assert_eq!(
        frame.stats.non_finite,
        ball.len() as u64,
        "every pixel of the NaN-coloured ball is counted"
    );
    for &i in &ball {
        let px = &frame.rgba[i as usize * 4..i as usize * 4 + 3];
        assert_eq!(px[0], 0, "a NaN channel is displayed as 0: {px:?}");
        assert!(frame.linear[i as usize].x.is_nan());
    }
}
