//! The fast path (SIMD packets, `render::fast`) against the scalar
//! reference: every preset within one display code per channel, at sizes
//! that leave partial packets, with every kernel level this CPU can run;
//! the caches of the fast path give the same bytes as a fresh frame; and
//! the polynomial `exp2`, `log2`, power and sRGB curve stay within their
//! stated error bounds.

use crate::util::{move_point_lights, preset, presets};
use glam::Vec3;
use lightlab::render::fast::math;
use lightlab::render::{Frame, RenderPath, Renderer, SimdLevel};
use lightlab::scene::{Model, Scene, Shape, Transfer};

const LEVELS: [SimdLevel; 3] = [SimdLevel::Avx512, SimdLevel::Avx2, SimdLevel::Baseline];

fn levels() -> Vec<SimdLevel> {
    LEVELS.into_iter().filter(|l| l.available()).collect()
}

fn scalar(scene: &Scene, w: u32, h: u32) -> Frame {
    Renderer::with_path(2, RenderPath::Scalar)
        .render(scene, w, h)
        .clone()
}

fn fast(scene: &Scene, w: u32, h: u32, level: SimdLevel) -> Frame {
    let mut r = Renderer::with_path(2, RenderPath::Fast);
    assert_eq!(r.set_simd(level), level);
    r.render(scene, w, h).clone()
}

/// (largest difference of a channel, pixels that differ at all).
fn difference(a: &Frame, b: &Frame) -> (u8, usize) {
    assert_eq!(a.rgba.len(), b.rgba.len());
    let mut max = 0;
    let mut pixels = 0;
    for (p, q) in a.rgba.chunks_exact(4).zip(b.rgba.chunks_exact(4)) {
        let d = p
            .iter()
            .zip(q)
            .map(|(x, y)| x.abs_diff(*y))
            .max()
            .unwrap_or(0);
        max = max.max(d);
        pixels += usize::from(d > 0);
    }
    (max, pixels)
}

#[track_caller]
fn assert_close(name: &str, scene: &Scene, w: u32, h: u32) {
    let reference = scalar(scene, w, h);
    assert_eq!(reference.stats.path, "scalar");
    let analytic = scene
        .objects
        .iter()
        .all(|o| matches!(o.shape, Shape::Sphere { .. } | Shape::Plane { .. }));
    if !analytic {
        // Meshes and formula surfaces: the fast path hands the frame to the
        // scalar passes, which must then make the very same bytes.
        let f = fast(scene, w, h, SimdLevel::detect());
        assert_eq!(f.stats.path, "scalar", "{name}");
        assert_eq!(f.rgba, reference.rgba, "{name}");
        return;
    }
    for level in levels() {
        let f = fast(scene, w, h, level);
        assert_eq!(f.stats.path, format!("fast ({})", level.name()), "{name}");
        assert_eq!(f.stats.non_finite, 0, "{name} {w}x{h} {level:?}");
        assert!(f.rgba.chunks_exact(4).all(|p| p[3] == 255), "{name}: alpha");
        let (max, pixels) = difference(&f, &reference);
        assert!(
            max <= 1,
            "{name} {w}x{h} {level:?}: fast and scalar differ by {max} codes ({pixels} pixels)"
        );
        // Differences are rare rounding ties, not a systematic shift.
        assert!(
            pixels * 200 <= (w * h) as usize,
            "{name} {w}x{h} {level:?}: {pixels} pixels differ"
        );
        assert!(
            f.stats.hit_pixels.abs_diff(reference.stats.hit_pixels) <= 2,
            "{name}: hit pixels"
        );
    }
}

#[test]
fn fast_matches_scalar_on_every_preset() {
    for (name, path) in presets() {
        let scene = crate::util::load(&path);
        for (w, h) in [(160, 120), (333, 197)] {
            assert_close(&name, &scene, w, h);
        }
    }
}

#[test]
fn fast_matches_scalar_with_blinn_srgb_and_shadows() {
    for name in [
        "default",
        "two-lights",
        "attenuation",
        "shiny",
        "point-only",
    ] {
        let base = preset(name);
        for (blinn, srgb, shadows) in [
            (true, false, false),
            (false, true, false),
            (false, false, true),
            (true, true, true),
        ] {
            let mut scene = base.clone();
            if blinn {
                scene.render.model = Model::Blinn;
            }
            if srgb {
                scene.render.transfer = Transfer::Srgb;
            }
            scene.effects.shadows = shadows;
            assert_close(
                &format!("{name} blinn={blinn} srgb={srgb} shadows={shadows}"),
                &scene,
                161,
                83,
            );
        }
    }
}

#[test]
fn fast_matches_scalar_with_terms_switched_off() {
    let base = preset("default");
    for (a, d, s) in [
        (true, false, false),
        (false, true, false),
        (false, false, true),
        (true, true, false),
    ] {
        let mut scene = base.clone();
        scene.render.terms.ambient = a;
        scene.render.terms.diffuse = d;
        scene.render.terms.specular = s;
        assert_close(&format!("terms {a} {d} {s}"), &scene, 97, 61);
    }
}

#[test]
fn fast_path_is_the_default_and_counts_like_the_scalar_path() {
    let scene = preset("shadows");
    let r = Renderer::new(2);
    assert_eq!(r.path(), RenderPath::Fast);
    let f = fast(&scene, 160, 120, SimdLevel::detect());
    let s = scalar(&scene, 160, 120);
    assert_eq!(f.stats.rays.primary, s.stats.rays.primary);
    // Counts can differ only where a rounding decides a threshold (the
    // terminator, a shadow's edge).
    let close = |a: u64, b: u64| a.abs_diff(b) <= 1 + b / 200;
    assert!(close(f.stats.hit_pixels, s.stats.hit_pixels));
    assert!(close(f.stats.rays.shadow, s.stats.rays.shadow));
    assert!(close(f.stats.light_evaluations, s.stats.light_evaluations));
    assert!(close(f.stats.terms.ambient, s.stats.terms.ambient));
    assert!(close(f.stats.terms.diffuse, s.stats.terms.diffuse));
    assert!(close(f.stats.terms.specular, s.stats.terms.specular));
}

#[test]
fn fast_caches_give_the_bytes_of_a_fresh_frame() {
    for level in levels() {
        let mut scene = preset("attenuation");
        scene.effects.shadows = true;
        let mut r = Renderer::with_path(2, RenderPath::Fast);
        r.set_simd(level);
        r.render(&scene, 123, 77);
        // A material edit: shade only, and only the pixels of the objects
        // with that material; the same bytes and counts as a fresh frame.
        scene.materials[0].ks = 0.77;
        scene.materials[0].n = 9.0;
        let f = r.render(&scene, 123, 77).clone();
        assert_eq!(f.stats.passes.iter().filter(|p| p.ran).count(), 1);
        let fresh = fast(&scene, 123, 77, level);
        assert!(f.rgba == fresh.rgba, "{level:?} reshade");
        assert_eq!(f.stats.terms, fresh.stats.terms);
        assert_eq!(f.stats.hit_pixels, fresh.stats.hit_pixels);
        // Nothing changed: the frame stands.
        let f = r.render(&scene, 123, 77).clone();
        assert!(f.rgba == fresh.rgba && f.stats.terms == fresh.stats.terms);
        // ks to 0 (the specular count changes) and a colour: all pixels.
        scene.materials[1].ks = 0.0;
        scene.materials[0].color = Vec3::new(0.1, 0.8, 0.3);
        let f = r.render(&scene, 123, 77).clone();
        let fresh = fast(&scene, 123, 77, level);
        assert!(f.rgba == fresh.rgba, "{level:?} ks = 0");
        assert_eq!(f.stats.terms, fresh.stats.terms);
        scene.materials[1].ks = 0.4;
        let f = r.render(&scene, 123, 77).clone();
        assert!(
            f.rgba == fast(&scene, 123, 77, level).rgba,
            "{level:?} ks back"
        );
        // A light colour edit: shade only.
        scene.lights[1].color = Vec3::new(0.2, 1.0, 0.4);
        let f = r.render(&scene, 123, 77).clone();
        assert!(
            f.rgba == fast(&scene, 123, 77, level).rgba,
            "{level:?} colour"
        );
        // (Shadows: the generic kernels, which keep no powers.)
        scene.lights[1].intensity *= 0.5;
        let f = r.render(&scene, 123, 77).clone();
        assert!(
            f.rgba == fast(&scene, 123, 77, level).rgba && !colour_pass_ran(&f),
            "{level:?} colour again"
        );
        // A light move: lighting (+ fused shade), no primary.
        if let lightlab::scene::LightKind::Point { position, .. } = &mut scene.lights[1].kind {
            *position += Vec3::new(0.5, 0.25, 0.0);
        }
        let f = r.render(&scene, 123, 77).clone();
        let ran = |p: &str| f.stats.passes.iter().any(|s| s.name == p && s.ran);
        assert!(!ran("primary") && ran("lighting") && ran("shade"));
        assert!(
            f.rgba == fast(&scene, 123, 77, level).rgba,
            "{level:?} relight"
        );
        // Linear values kept: the same bytes, and each byte is its value's.
        r.keep_linear = true;
        let f = r.render(&scene, 123, 77).clone();
        assert!(
            f.rgba == fast(&scene, 123, 77, level).rgba,
            "{level:?} linear"
        );
        for (i, v) in f.linear.iter().enumerate() {
            assert!(v.is_finite());
            // The bytes are the linear value's (the fast sRGB curve, if used,
            // may round a tie the other way).
            let px = f.pixel(i as u32 % 123, i as u32 / 123);
            let want = lightlab::color::to_rgb8(*v, scene.render.transfer);
            crate::util::within_one_code(px, want, &format!("pixel {i}"));
        }
    }
}

#[test]
fn fast_frames_are_identical_for_one_and_two_threads() {
    for (name, path) in presets() {
        let scene = crate::util::load(&path);
        let a = Renderer::with_path(1, RenderPath::Fast)
            .render(&scene, 101, 67)
            .clone();
        let b = Renderer::with_path(2, RenderPath::Fast)
            .render(&scene, 101, 67)
            .clone();
        assert!(a.rgba == b.rgba, "{name}");
    }
}

#[test]
fn fast_path_agrees_with_the_probe_within_one_code() {
    for (name, path) in presets() {
        let scene = crate::util::load(&path);
        let (w, h) = (96, 72);
        let f = fast(&scene, w, h, SimdLevel::detect());
        for y in (0..h).step_by(5) {
            for x in (0..w).step_by(3) {
                let p = lightlab::probe::probe(&scene, w, h, x, y);
                let px = f.pixel(x, y);
                for c in 0..3 {
                    assert!(
                        px[c].abs_diff(p.display[c]) <= 1,
                        "{name} ({x}, {y}): fast {px:?}, probe {:?}",
                        p.display
                    );
                }
            }
        }
    }
}

#[test]
fn camera_one_unit_above_a_huge_sphere_stays_accurate() {
    let mut scene = preset("default");
    scene.objects.truncate(1);
    scene.objects[0].shape = lightlab::scene::Shape::Sphere {
        center: Vec3::new(0.0, -1.0e6, 0.0),
        radius: 1.0e6,
    };
    scene.camera.eye = Vec3::new(0.0, 1.0, 5.0);
    scene.camera.target = Vec3::new(0.0, 0.0, 0.0);
    let (w, h) = (120, 90);
    let f = fast(&scene, w, h, SimdLevel::detect());
    assert_eq!(f.stats.non_finite, 0);
    let s = scalar(&scene, w, h);
    // Below the horizon every pixel sees the sphere, as in the scalar path.
    assert!(f.stats.hit_pixels.abs_diff(s.stats.hit_pixels) <= w as u64);
    // The sphere looks like a floor: its lit pixels agree with the scalar
    // path's (whose V is less accurate here, so a few codes are allowed).
    let (max, _) = difference(&f, &s);
    assert!(max <= 3, "{max}");
}

// ---- the polynomials ---------------------------------------------------

fn ulp_steps(lo: f32, hi: f32, n: u32) -> impl Iterator<Item = f32> {
    let (a, b) = (lo.to_bits(), hi.to_bits());
    let step = ((b - a) / n).max(1);
    (a..=b).step_by(step as usize).map(f32::from_bits)
}

#[test]
fn exp2_is_within_3e_7_relative_and_exact_at_0() {
    for fma in [false, true] {
        let e = |y: f32| {
            if fma {
                math::exp2::<true>(y)
            } else {
                math::exp2::<false>(y)
            }
        };
        assert_eq!(e(0.0), 1.0);
        assert_eq!(e(-0.0), 1.0);
        assert_eq!(e(-1.0), 0.5);
        assert_eq!(e(-126.5), 0.0);
        assert_eq!(e(f32::NEG_INFINITY), 0.0);
        assert_eq!(e(f32::NAN), 0.0);
        let mut worst = 0.0f64;
        for i in 0..=400_000 {
            let y = -126.0 * f64::from(i) / 400_000.0;
            let y32 = y as f32;
            let want = 2f64.powf(f64::from(y32));
            let got = e(y32);
            assert!(got >= f32::MIN_POSITIVE, "no denormal at {y32}");
            worst = worst.max(((f64::from(got) - want) / want).abs());
        }
        assert!(worst < 3e-7, "exp2 relative error {worst:e}");
    }
}

#[test]
fn log2_is_within_its_bounds_and_exact_at_1() {
    for fma in [false, true] {
        let l = |x: f32| {
            if fma {
                math::log2::<true>(x)
            } else {
                math::log2::<false>(x)
            }
        };
        assert_eq!(l(1.0), 0.0);
        assert_eq!(l(0.5), -1.0);
        assert_eq!(l(0.25), -2.0);
        let mut worst = 0.0f64;
        for x in ulp_steps(f32::MIN_POSITIVE, 1.0, 2_000_000) {
            let want = f64::from(x).log2();
            let err = (f64::from(l(x)) - want).abs();
            worst = worst.max(err / want.abs().max(1.0));
        }
        assert!(worst < 2.5e-7, "log2 error {worst:e}");
        // Near 1, relative to the value (what large exponents need).
        let mut worst = 0.0f64;
        for x in ulp_steps(0.9, 1.0, 1_000_000) {
            if x == 1.0 {
                continue;
            }
            let want = f64::from(x).log2();
            worst = worst.max(((f64::from(l(x)) - want) / want).abs());
        }
        assert!(worst < 4e-7, "log2 relative error near 1: {worst:e}");
    }
}

#[test]
fn pow_is_exact_at_0_and_1_and_close_elsewhere() {
    for n in [1.0f32, 2.0, 8.0, 32.0, 400.0, 1e4, 1e7, 1e30] {
        assert_eq!(math::pow::<false>(0.0, n), 0.0);
        assert_eq!(math::pow::<true>(0.0, n), 0.0);
        assert_eq!(math::pow::<false>(1.0, n), 1.0);
        assert_eq!(math::pow::<true>(1.0, n), 1.0);
        let mut worst = 0.0f64;
        for x in ulp_steps(1e-6, 1.0, 200_000) {
            for (got, fma) in [
                (math::pow::<false>(x, n), false),
                (math::pow::<true>(x, n), true),
            ] {
                assert!(
                    got.is_finite() && (0.0..=1.0).contains(&got),
                    "{x}^{n} = {got} ({fma})"
                );
                assert!(got == 0.0 || got >= f32::MIN_POSITIVE, "denormal {x}^{n}");
                let want = f64::from(x).powf(f64::from(n));
                let y = f64::from(n) * f64::from(x).log2();
                if want < 1e-36 {
                    // Near the bottom of the normal range: 0 is allowed.
                    assert!(f64::from(got) < 1e-36, "{x}^{n}: {got} vs {want:e}");
                    continue;
                }
                // The error grows with |n log2 x| (the rounding of the
                // product): bounded by 3e-7 (4 + |y|).
                let rel = (f64::from(got) - want).abs() / want / (4.0 + y.abs());
                worst = worst.max(rel);
            }
        }
        assert!(worst < 3e-7, "pow(x, {n}) relative error {worst:e}");
    }
    // The power lib of the scalar path agrees on the hand values.
    assert_eq!(math::pow::<false>(0.5, 2.0), 0.25);
    assert!((math::pow::<false>(0.9, 32.0) - 0.9f32.powf(32.0)).abs() < 1e-7);
}

#[test]
fn integer_exponents_are_squared_exactly_at_0_and_1_and_never_denormal() {
    use math::Power;
    // Which exponents are squared: integers from 1 to MAX_SQUARES_N.
    for n in [1.0f32, 2.0, 8.0, 32.0, 1000.0, 1024.0] {
        assert!(
            matches!(Power::of(n), Power::Squares { n: k, .. } if k as f32 == n),
            "{n}"
        );
    }
    for n in [1.5f32, 31.7, 1025.0, 1e7, f32::INFINITY] {
        assert_eq!(Power::of(n), Power::Exp { n }, "{n}");
    }
    // Hand values: powers of two are exact; 0.9^8 = 0.43046721 (0.9 as an
    // f32 is 0.9 - 2.4e-8, whose 8th power is 1.8e-7 lower).
    let p32 = Power::of(32.0);
    assert_eq!(p32.apply::<true>(0.5), 2f32.powi(-32));
    assert_eq!(p32.apply::<false>(0.25), 2f32.powi(-64));
    assert!((f64::from(Power::of(8.0).apply::<true>(0.9)) - 0.430_467_21).abs() < 3e-7);
    assert_eq!(Power::of(1.0).apply::<true>(0.3), 0.3);
    // 5 = 101b: s * s^4, three multiplications.
    let s = 0.7f32;
    assert_eq!(Power::of(5.0).apply::<true>(s), s * ((s * s) * (s * s)));
    for n in [1u32, 2, 3, 5, 8, 17, 32, 100, 255, 512, 1000, 1023, 1024] {
        let p = Power::of(n as f32);
        let Power::Squares { min_base, .. } = p else {
            panic!("{n} is squared");
        };
        assert_eq!(p.apply::<true>(0.0), 0.0);
        assert_eq!(p.apply::<true>(1.0), 1.0);
        assert_eq!(
            p.apply::<true>(f32::MIN_POSITIVE / 2.0),
            0.0,
            "denormal base"
        );
        // The smallest base kept gives a normal power, the one below 0.
        assert!(p.apply::<true>(min_base) >= f32::MIN_POSITIVE, "{n}");
        assert_eq!(p.apply::<true>(f32::from_bits(min_base.to_bits() - 1)), 0.0);
        let mut worst = 0.0f64;
        for x in ulp_steps(1e-6, 1.0, 100_000) {
            let got = p.apply::<true>(x);
            assert!(
                got == 0.0 || (f32::MIN_POSITIVE..=1.0).contains(&got),
                "{x}^{n}"
            );
            let want = f64::from(x).powi(n as i32);
            if x < min_base {
                assert!(got == 0.0 && want < 2f64.powi(-124), "{x}^{n}: {got}");
                continue;
            }
            // Each squaring doubles the relative error: below n 2^-24.
            worst = worst.max((f64::from(got) - want).abs() / want / f64::from(n));
        }
        assert!(worst < 2f64.powi(-24), "{n}: {worst:e}");
        // Close to the polynomials' power where both are well above 0.
        for x in [0.5f32, 0.9, 0.99, 0.999_9] {
            let (a, b) = (p.apply::<true>(x), math::pow::<true>(x, n as f32));
            if b > 1e-30 {
                assert!(((a - b) / b).abs() < 1e-4, "{x}^{n}: {a} vs {b}");
            }
        }
    }
    // Other exponents: the polynomials' power, bit for bit.
    let p = Power::of(31.7);
    for x in [0.0f32, 0.3, 0.9, 1.0] {
        assert_eq!(p.apply::<true>(x), math::pow::<true>(x, 31.7));
    }
}

#[test]
fn srgb_is_within_1e_6_of_the_curve() {
    for fma in [false, true] {
        let s = |v: f32| {
            if fma {
                math::srgb_encode::<true>(v)
            } else {
                math::srgb_encode::<false>(v)
            }
        };
        assert_eq!(s(0.0), 0.0);
        assert_eq!(s(-1.0), 0.0);
        assert_eq!(s(f32::NAN), 0.0);
        assert!((s(1.0) - 1.0).abs() < 1e-7);
        assert!((s(2.0) - 1.0).abs() < 1e-7);
        let mut worst = 0.0f64;
        let mut codes = 0;
        for v in ulp_steps(1e-9, 1.0, 2_000_000) {
            let exact = lightlab::color::srgb_encode(v);
            let want = if f64::from(v) <= 0.003_130_8 {
                12.92 * f64::from(v)
            } else {
                1.055 * f64::from(v).powf(1.0 / 2.4) - 0.055
            };
            worst = worst.max((f64::from(s(v)) - want).abs());
            let a = (s(v) * 255.0 + 0.5) as u8;
            let b = (exact * 255.0 + 0.5) as u8;
            assert!(a.abs_diff(b) <= 1);
            codes += usize::from(a != b);
        }
        assert!(worst < 1e-6, "sRGB error {worst:e}");
        assert!(
            codes < 50,
            "{codes} display codes differ from the scalar curve"
        );
    }
}

/// The levels with hand-written kernels that this CPU can run.
fn hand_levels() -> Vec<SimdLevel> {
    [SimdLevel::Avx512, SimdLevel::Avx2]
        .into_iter()
        .filter(|l| l.available())
        .collect()
}

/// A frame of the fast path at `level`, with the generic kernels only or
/// the best ones (the hand-written kernel where it applies).
fn kernels(level: SimdLevel, scene: &Scene, w: u32, h: u32, generic: bool) -> (Frame, bool) {
    let mut r = Renderer::with_path(2, RenderPath::Fast);
    assert_eq!(r.set_simd(level), level);
    r.set_generic_kernels(generic);
    let f = r.render(scene, w, h).clone();
    (f, r.hand_written())
}

/// The hand-written kernel's frame against the generic kernels': at most
/// one display code apart, the same hits and counts (within rounding at a
/// terminator). Whether the hand-written kernel took the frame, and how
/// many pixels differ at all.
#[track_caller]
fn assert_same_kernels(
    level: SimdLevel,
    name: &str,
    scene: &Scene,
    w: u32,
    h: u32,
) -> (bool, usize) {
    let (g, g_hand) = kernels(level, scene, w, h, true);
    let (b, b_hand) = kernels(level, scene, w, h, false);
    assert!(!g_hand, "{name}: the generic kernels were asked for");
    let (max, n) = difference(&g, &b);
    assert!(
        max <= 1,
        "{name} {w}x{h}: the kernels differ by {max} codes"
    );
    // Which lanes are lit or have a highlight can flip where N.L or R.V is
    // within rounding of 0.
    let close = |a: u64, b: u64| a.abs_diff(b) <= 1 + b / 10_000;
    let (gt, bt) = (g.stats.terms, b.stats.terms);
    assert_eq!(gt.ambient, bt.ambient, "{name}: ambient count");
    assert!(close(gt.diffuse, bt.diffuse), "{name}: diffuse count");
    assert!(close(gt.specular, bt.specular), "{name}: specular count");
    assert_eq!(g.stats.hit_pixels, b.stats.hit_pixels, "{name}: hits");
    assert_eq!(
        g.stats.light_evaluations, b.stats.light_evaluations,
        "{name}"
    );
    assert_eq!(g.stats.non_finite, b.stats.non_finite, "{name}");
    (b_hand, n)
}

#[test]
fn hand_written_kernels_give_the_generic_kernels_frames() {
    let levels = hand_levels();
    if levels.is_empty() {
        eprintln!("this CPU has neither AVX-512 nor AVX2: no hand-written kernel runs here");
    }
    for level in levels {
        hand_written_kernel_gives_the_generic_kernels_frames(level);
    }
}

/// Whether the frame's shade pass was a colour re-shade (from the stored
/// specular powers).
fn colour_pass_ran(f: &Frame) -> bool {
    f.stats
        .passes
        .iter()
        .any(|p| p.name == "shade" && p.ran && p.why.starts_with("only colours changed"))
}

/// The hand-written kernels' colour re-shade (an edit of light colours
/// only, from the powers the re-shade before stored) gives the bytes and
/// counts of a fresh frame, and is used only while the powers hold: not
/// after an exponent changed, a light moved or a material edit of one
/// object, and not for a frame whose coefficients are not all finite.
#[test]
fn colour_re_shades_give_the_bytes_of_a_fresh_frame() {
    for level in hand_levels() {
        for name in ["default", "attenuation"] {
            let mut scene = preset(name);
            scene.effects.shadows = false;
            let (w, h) = (131, 75);
            let mut r = Renderer::with_path(2, RenderPath::Fast);
            r.set_simd(level);
            r.render(&scene, w, h);
            assert!(r.hand_written(), "{level:?} {name}");
            let mut step = |scene: &Scene, label: &str, colour: bool| {
                let f = r.render(scene, w, h).clone();
                let fresh = fast(scene, w, h, level);
                assert!(f.rgba == fresh.rgba, "{level:?} {name}: {label}");
                assert_eq!(
                    f.stats.terms, fresh.stats.terms,
                    "{level:?} {name}: {label}"
                );
                assert_eq!(f.stats.hit_pixels, fresh.stats.hit_pixels, "{label}");
                assert_eq!(colour_pass_ran(&f), colour, "{level:?} {name}: {label}");
            };
            // The first colour edit stores the powers, the next ones use them.
            let last = scene.lights.len() - 1;
            scene.lights[last].color = Vec3::new(0.2, 1.0, 0.4);
            step(&scene, "first colour edit", false);
            scene.lights[last].intensity *= 0.5;
            step(&scene, "intensity", true);
            for l in &mut scene.lights {
                l.color *= 0.8;
            }
            step(&scene, "every light's colour", true);
            // One material's colour and kd: a partial re-shade (its objects
            // only), which keeps the powers.
            scene.materials[0].color = Vec3::new(0.1, 0.3, 0.9);
            scene.materials[0].kd *= 0.5;
            step(&scene, "a material's colour and kd", false);
            scene.lights[last].intensity *= 1.25;
            step(&scene, "intensity after a colour", true);
            // An exponent: the powers change.
            scene.materials[0].n += 3.0;
            step(&scene, "n", false);
            scene.lights[0].color = Vec3::new(1.0, 0.5, 0.5);
            step(&scene, "colour after n (stores again)", false);
            scene.lights[0].color = Vec3::new(0.5, 1.0, 0.5);
            step(&scene, "colour after n", true);
            // An exponent between integers (a slider's): raised the other
            // way, the same bytes as a fresh frame.
            scene.materials[0].n += 0.25;
            step(&scene, "a fractional n", false);
            scene.lights[0].color = Vec3::new(0.6, 1.0, 0.5);
            step(&scene, "colour after a fractional n (stores again)", false);
            scene.lights[0].color = Vec3::new(0.5, 1.0, 0.6);
            step(&scene, "colour after a fractional n", true);
            scene.materials[0].n -= 0.25;
            step(&scene, "an integer n again", false);
            // A light move: new factors.
            move_point_lights(&mut scene, Vec3::new(0.3, -0.2, 0.1));
            step(&scene, "light move", false);
            scene.lights[0].color = Vec3::new(0.9, 0.9, 0.5);
            step(&scene, "colour after a move (stores again)", false);
            scene.lights[0].intensity *= 1.5;
            step(&scene, "intensity after a move", true);
            // An exponent in a partial re-shade (one material): the next
            // colour edit stores the powers again.
            scene.materials[0].n += 2.0;
            step(&scene, "one material's n", false);
            scene.lights[0].color = Vec3::new(0.4, 0.9, 0.9);
            step(&scene, "colour after a partial re-shade of n", false);
            scene.lights[0].color = Vec3::new(0.5, 0.8, 0.9);
            step(&scene, "colour again", true);
            // A specular term switched off: a setting, no powers.
            scene.render.terms.specular = false;
            step(&scene, "specular off", false);
            // A coefficient that is not finite: no colour re-shade.
            scene.lights[0].intensity = f32::MAX;
            scene.materials[0].specular = Vec3::splat(f32::MAX);
            step(&scene, "saturated", false);
        }
    }
}

fn hand_written_kernel_gives_the_generic_kernels_frames(level: SimdLevel) {
    let (mut taken, mut pixels, mut differ) = (0, 0, 0);
    for (name, path) in presets() {
        let base = crate::util::load(&path);
        if !base
            .objects
            .iter()
            .all(|o| matches!(o.shape, Shape::Sphere { .. } | Shape::Plane { .. }))
        {
            continue;
        }
        for (blinn, srgb) in [(false, false), (true, false), (false, true)] {
            let mut scene = base.clone();
            scene.effects.shadows = false;
            if blinn {
                scene.render.model = Model::Blinn;
            }
            if srgb {
                scene.render.transfer = Transfer::Srgb;
            }
            // 333 is not a multiple of 16: the last packet of each row is
            // handed back to the generic kernel.
            for (w, h) in [(160, 120), (333, 197)] {
                let label = format!("{name} blinn={blinn} srgb={srgb}");
                let (hand, n) = assert_same_kernels(level, &label, &scene, w, h);
                taken += usize::from(hand);
                pixels += (w * h) as usize;
                differ += n;
            }
        }
    }
    assert!(
        taken > 20,
        "the hand-written {level:?} kernel took only {taken} frames"
    );
    // Its square roots and divisions are within a few units in the last
    // place, not exact: a display code changes in a few pixels of a million.
    eprintln!(
        "hand-written {level:?} against generic kernels: {differ} of {pixels} pixels differ by one code"
    );
    assert!(
        differ * 10_000 <= pixels,
        "{level:?}: {differ} of {pixels} pixels differ"
    );

    // Terms switched off, and broken inputs that saturate: the same
    // non-finite counts, frames within a code.
    let base = preset("default");
    for (a, d, s) in [
        (true, false, false),
        (false, true, false),
        (false, false, true),
    ] {
        let mut scene = base.clone();
        scene.render.terms.ambient = a;
        scene.render.terms.diffuse = d;
        scene.render.terms.specular = s;
        assert!(assert_same_kernels(level, "terms", &scene, 97, 61).0);
    }
    let mut scene = base.clone();
    scene.lights[1].intensity = f32::MAX;
    scene.materials[0].ks = 1.0;
    scene.materials[0].specular = Vec3::splat(f32::MAX);
    assert!(assert_same_kernels(level, "saturated", &scene, 97, 61).0);
    // A NaN coefficient (a scene built in code, past the file checks): its
    // pixels must be the generic kernels' (0, the clamp of NaN), counted.
    let mut scene = base.clone();
    scene.materials[0].specular = Vec3::new(0.5, f32::NAN, 0.5);
    let (hand, _) = kernels(level, &scene, 97, 61, false);
    assert!(hand.stats.non_finite > 0, "NaN made");
    assert!(assert_same_kernels(level, "NaN", &scene, 97, 61).0);
    // A camera inside the sphere (every ray starts inside: no cone to skip).
    let mut scene = base.clone();
    scene.camera.eye = Vec3::new(0.0, 1.2, 0.1);
    assert!(assert_same_kernels(level, "inside", &scene, 97, 61).0);
    // Exponents between integers (raised by the polynomials, not by
    // squaring), one of each kind on the two objects, in Phong and Blinn.
    for model in [Model::Phong, Model::Blinn] {
        let mut scene = base.clone();
        scene.render.model = model;
        scene.materials[0].n = 31.7;
        scene.materials[1].n = 1500.0;
        assert!(assert_same_kernels(level, "fractional n", &scene, 97, 61).0);
        scene.materials[0].n = 2.5;
        scene.materials[1].n = 3.0;
        assert!(assert_same_kernels(level, "mixed n", &scene, 97, 61).0);
    }
    // A plane seen exactly edge-on by the middle row (odd height, the eye
    // in the plane's height, a normal with a denormal component): N.d is
    // tiny there, where an estimate of 1 / (N.d) would overflow; the hits
    // must be the generic kernels' (a miss here would be 50 codes off).
    let mut scene = base.clone();
    scene
        .objects
        .retain(|o| matches!(o.shape, Shape::Plane { .. }));
    for o in &mut scene.objects {
        o.shape = Shape::Plane {
            coefficients: [1e-39, 1.0, 0.0, 0.0],
        };
    }
    scene.camera.eye = Vec3::new(0.0, 1e-6, 5.0);
    scene.camera.target = Vec3::new(0.0, 1e-6, 0.0);
    assert!(assert_same_kernels(level, "edge-on plane", &scene, 64, 33).0);

    // The caches: edits on one renderer give a fresh generic frame's bytes.
    let mut scene = preset("attenuation");
    scene.effects.shadows = false;
    let mut r = Renderer::with_path(2, RenderPath::Fast);
    r.set_simd(level);
    r.render(&scene, 160, 90);
    assert!(r.hand_written());
    let steps: [fn(&mut Scene); 4] = [
        |s| s.materials[0].ks = 0.6,
        |s| s.lights[1].color = Vec3::new(0.3, 1.0, 0.5),
        // (The second colour edit: the colour re-shade.)
        |s| s.lights[1].intensity *= 0.7,
        |s| {
            if let lightlab::scene::LightKind::Point { position, .. } = &mut s.lights[1].kind {
                *position += Vec3::new(0.5, 0.25, 0.0);
            }
        },
    ];
    for (i, step) in steps.iter().enumerate() {
        step(&mut scene);
        let f = r.render(&scene, 160, 90).clone();
        // The same bytes as a fresh frame of the same kernel, and within a
        // code of the generic kernels'.
        let (b, hand) = kernels(level, &scene, 160, 90, false);
        assert!(hand && f.rgba == b.rgba, "edit {i}");
        assert_eq!(f.stats.terms, b.stats.terms, "edit {i}");
        let (g, _) = kernels(level, &scene, 160, 90, true);
        assert!(difference(&f, &g).0 <= 1, "edit {i}");
    }
}

#[test]
fn hand_written_kernel_stays_out_of_what_it_does_not_cover() {
    for level in hand_levels() {
        // Shadows are left to the generic kernels.
        let scene = preset("shadows");
        let (_, hand) = kernels(level, &scene, 64, 48, false);
        assert!(!hand, "{level:?}");
        // As many objects as a table lookup covers (a vector's lanes), and
        // one more.
        let most = level.lanes();
        let mut scene = preset("default");
        let ball = scene.objects[0].clone();
        for i in 0..most + 1 - scene.objects.len() {
            let mut o = ball.clone();
            if let Shape::Sphere { center, radius } = &mut o.shape {
                *center += Vec3::new(i as f32 * 0.3 - 2.5, 0.0, -3.0);
                *radius = 0.1;
            }
            scene.objects.push(o);
            let label = format!("{level:?} with {} objects", scene.objects.len());
            let taken = assert_same_kernels(level, &label, &scene, 80, 60).0;
            assert_eq!(taken, scene.objects.len() <= most, "{label}");
        }
    }
}

/// Whether pass `name` of `f` ran with the background pixels kept.
fn kept(f: &Frame, name: &str) -> bool {
    f.stats
        .passes
        .iter()
        .any(|p| p.name == name && p.ran && p.why.contains("background pixels kept"))
}

#[test]
fn re_shades_keep_the_background_only_while_it_is_the_same() {
    for level in levels() {
        for generic in [false, true] {
            let fast = |scene: &Scene, w: u32, h: u32, level: SimdLevel| {
                let mut r = Renderer::with_path(2, RenderPath::Fast);
                r.set_simd(level);
                r.set_generic_kernels(generic);
                r.render(scene, w, h).clone()
            };
            let mut scene = preset("default");
            let mut r = Renderer::with_path(2, RenderPath::Fast);
            r.set_simd(level);
            r.set_generic_kernels(generic);
            let label = format!("{level:?} generic={generic}");
            // 333 wide: rows end in a partial packet.
            let (w, h) = (333, 197);
            r.render(&scene, w, h);
            // A light's colour: the sky stands, the rest is shaded again.
            scene.lights[1].color = Vec3::new(0.3, 0.9, 1.0);
            let f = r.render(&scene, w, h).clone();
            assert!(kept(&f, "shade"), "{label} colour");
            assert!(f.rgba == fast(&scene, w, h, level).rgba, "{label} colour");
            // The background's colour: every sky pixel is written again.
            scene.render.background = Vec3::new(0.4, 0.1, 0.0);
            let f = r.render(&scene, w, h).clone();
            assert!(!kept(&f, "shade"), "{label} background");
            assert!(
                f.rgba == fast(&scene, w, h, level).rgba,
                "{label} background"
            );
            // A light move: the fused lighting pass keeps the sky too.
            if let lightlab::scene::LightKind::Point { position, .. } = &mut scene.lights[2].kind {
                *position += Vec3::new(-0.5, 0.25, 0.0);
            }
            let f = r.render(&scene, w, h).clone();
            assert!(kept(&f, "lighting"), "{label} relight");
            assert!(f.rgba == fast(&scene, w, h, level).rgba, "{label} relight");
            // The camera moves (the sky moves with it), then a colour edit.
            scene.camera.eye += Vec3::new(0.7, 0.4, 0.0);
            r.render(&scene, w, h);
            scene.lights[1].color = Vec3::new(1.0, 0.2, 0.2);
            let f = r.render(&scene, w, h).clone();
            assert!(
                f.rgba == fast(&scene, w, h, level).rgba,
                "{label} camera, colour"
            );
            // A frame of the scalar path with another background in between:
            // the fast frames after it must not keep its sky.
            let bg = scene.render.background;
            scene.render.background = Vec3::new(0.0, 0.3, 0.6);
            r.set_path(RenderPath::Scalar);
            r.render(&scene, w, h);
            r.set_path(RenderPath::Fast);
            scene.render.background = bg;
            r.render(&scene, w, h);
            scene.lights[1].color = Vec3::new(0.5, 0.5, 1.0);
            let f = r.render(&scene, w, h).clone();
            assert!(kept(&f, "shade"), "{label} after scalar");
            assert!(
                f.rgba == fast(&scene, w, h, level).rgba,
                "{label} after scalar"
            );
            // A mirror floor (a secondary pass: nothing kept) under another
            // background, then the mirror and the background back.
            scene.effects.max_depth = 1;
            scene.materials[1].kr = 0.5;
            scene.render.background = Vec3::new(0.2, 0.6, 0.1);
            let f = r.render(&scene, w, h).clone();
            assert!(!kept(&f, "shade"), "{label} mirror");
            assert!(f.rgba == fast(&scene, w, h, level).rgba, "{label} mirror");
            scene.materials[1].kr = 0.0;
            scene.render.background = bg;
            let f = r.render(&scene, w, h).clone();
            assert!(
                f.rgba == fast(&scene, w, h, level).rgba,
                "{label} mirror off"
            );
            scene.effects.max_depth = 0;
            // The other kernels for one colour edit, then these again.
            r.set_generic_kernels(!generic);
            scene.lights[1].color = Vec3::new(0.7, 0.5, 1.0);
            let f = r.render(&scene, w, h).clone();
            r.set_generic_kernels(generic);
            let fresh = fast(&scene, w, h, level);
            assert!(difference(&f, &fresh).0 <= 1, "{label} other kernels");
            scene.lights[1].color = Vec3::new(0.6, 0.5, 1.0);
            let f = r.render(&scene, w, h).clone();
            assert!(
                f.rgba == fast(&scene, w, h, level).rgba,
                "{label} kernels back"
            );
            // Linear values kept (every pixel written, the linear buffer too).
            r.keep_linear = true;
            scene.lights[1].color = Vec3::new(0.9, 0.9, 0.2);
            let f = r.render(&scene, w, h).clone();
            assert!(!kept(&f, "shade"), "{label} linear");
            assert!(f.rgba == fast(&scene, w, h, level).rgba, "{label} linear");
            r.keep_linear = false;
            // Forgetting the caches forgets the background too.
            r.invalidate();
            let f = r.render(&scene, w, h).clone();
            assert!(
                f.rgba == fast(&scene, w, h, level).rgba,
                "{label} invalidate"
            );
        }
    }
}

/// The hand-written kernels skip, before computing its rays, a packet that
/// lies outside the image-row interval where an object can be hit (a
/// plane's half-row up to its horizon, a sphere's cone). Views that put
/// those intervals' ends where rounding decides: the sphere at the image's
/// edge and corner, a wide and a narrow field of view, the eye just outside
/// the sphere (its cone near a right angle), a level view with the horizon
/// along a row, a rolled camera (the horizon across the rows), looking
/// straight down and straight up, a tilted plane. Each within one display
/// code of the scalar path, with the same hits.
#[test]
fn skipping_what_a_row_cannot_reach_keeps_every_hit() {
    let base = preset("default");
    // (name, eye, target, up, fov_y)
    type View = (&'static str, [f32; 3], [f32; 3], [f32; 3], f32);
    let views: [View; 10] = [
        (
            "edge",
            [0.0, 1.5, 5.0],
            [1.9, 0.8, 0.0],
            [0.0, 1.0, 0.0],
            40.0,
        ),
        (
            "corner",
            [0.0, 1.5, 5.0],
            [1.8, -0.6, 0.0],
            [0.0, 1.0, 0.0],
            40.0,
        ),
        (
            "wide",
            [0.0, 1.5, 5.0],
            [0.0, 0.8, 0.0],
            [0.0, 1.0, 0.0],
            150.0,
        ),
        (
            "narrow",
            [0.0, 1.5, 5.0],
            [0.3, 1.6, 0.0],
            [0.0, 1.0, 0.0],
            4.0,
        ),
        (
            "near",
            [0.0, 1.0, 1.02],
            [0.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
            90.0,
        ),
        (
            "level",
            [0.0, 1.5, 5.0],
            [0.0, 1.5, 0.0],
            [0.0, 1.0, 0.0],
            60.0,
        ),
        (
            "rolled",
            [0.0, 1.5, 5.0],
            [0.0, 1.0, 0.0],
            [0.6, 1.0, 0.0],
            60.0,
        ),
        (
            "down",
            [0.0, 6.0, 0.01],
            [0.0, 0.0, 0.0],
            [0.0, 0.0, -1.0],
            60.0,
        ),
        (
            "up",
            [0.0, 0.5, 4.0],
            [0.0, 30.0, 3.0],
            [0.0, 0.0, -1.0],
            60.0,
        ),
        (
            "grazing",
            [0.0, 0.02, 6.0],
            [0.0, 0.02, 0.0],
            [0.0, 1.0, 0.0],
            50.0,
        ),
    ];
    for (name, eye, target, up, fov) in views {
        let mut scene = base.clone();
        scene.camera.eye = Vec3::from(eye);
        scene.camera.target = Vec3::from(target);
        scene.camera.up = Vec3::from(up);
        scene.camera.fov_y = fov;
        for (w, h) in [(97, 61), (160, 120)] {
            assert_close(name, &scene, w, h);
        }
        // A tilted plane under the same view.
        for o in &mut scene.objects {
            if let Shape::Plane { coefficients } = &mut o.shape {
                *coefficients = [0.3, 1.0, -0.2, 0.4];
            }
        }
        assert_close(&format!("{name}, tilted plane"), &scene, 97, 61);
    }
}

/// The last-level cache that the processor reports (where it reports one;
/// it decides whether a frame streams its hit distances) has a plausible
/// size: whole 64-byte lines, at least 256 KiB (no x86-64 processor's last
/// level is smaller) and at most 4 GiB; a renderer starts with it.
#[test]
fn the_last_level_cache_size_is_plausible() {
    let Some(bytes) = lightlab::render::fast::last_level_cache_bytes() else {
        assert_eq!(Renderer::new(1).llc_bytes(), 0);
        return;
    };
    assert_eq!(bytes % 64, 0, "{bytes}");
    assert!((256 << 10..=4 << 30).contains(&bytes), "{bytes}");
    assert_eq!(Renderer::new(1).llc_bytes(), bytes);
}
