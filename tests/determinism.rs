//! Threads, caches and the plan: the same scene always gives the same bytes,
//! the renderer reruns only the passes whose inputs changed, and work that
//! cannot contribute is not done.

use crate::util::{move_point_lights, preset, presets};
use glam::Vec3;
use lightlab::camera::View;
use lightlab::probe::probe;
use lightlab::render::{Frame, Renderer, Stats};
use lightlab::scene::{Light, LightKind, Scene};

fn ran(stats: &Stats, pass: &str) -> bool {
    stats
        .passes
        .iter()
        .find(|p| p.name == pass)
        .unwrap_or_else(|| panic!("no pass {pass} in {:?}", stats.passes))
        .ran
}

/// (primary, lighting, shade) ran?
fn passes(frame: &Frame) -> (bool, bool, bool) {
    (
        ran(&frame.stats, "primary"),
        ran(&frame.stats, "lighting"),
        ran(&frame.stats, "shade"),
    )
}

fn fresh(scene: &Scene, w: u32, h: u32) -> Frame {
    Renderer::new(1).render(scene, w, h).clone()
}

#[test]
fn one_and_two_threads_give_identical_bytes() {
    let mut one = Renderer::new(1);
    let mut two = Renderer::new(2);
    assert_eq!(one.threads(), 1);
    assert_eq!(two.threads(), 2);
    for (name, path) in presets() {
        let scene = crate::util::load(&path);
        let a = one.render(&scene, 160, 120).clone();
        let b = two.render(&scene, 160, 120).clone();
        assert_eq!(a.rgba.len(), 160 * 120 * 4);
        assert!(a.rgba == b.rgba, "{name}: 1 and 2 threads differ");
        assert_eq!(a.stats.terms, b.stats.terms, "{name}");
        assert_eq!(a.stats.rays, b.stats.rays, "{name}");
        assert_eq!(a.stats.hit_pixels, b.stats.hit_pixels, "{name}");
        assert_eq!(a.stats.non_finite, 0, "{name}");
        // The module-level helper agrees too.
        assert!(
            lightlab::render::render(&scene, 160, 120).rgba == a.rgba,
            "{name}"
        );
    }
}

#[test]
fn linear_values_match_the_probe() {
    // The scalar reference path keeps the probe's very floats; the fast path
    // (polynomial powers, f32 geometry) is within a few ulps of them.
    let scene = preset("two-lights");
    let mut r = Renderer::with_path(2, lightlab::render::RenderPath::Scalar);
    r.keep_linear = true;
    let frame = r.render(&scene, 64, 48).clone();
    let mut fast = Renderer::new(2);
    fast.keep_linear = true;
    let fast = fast.render(&scene, 64, 48).clone();
    assert_eq!(frame.linear.len(), 64 * 48);
    assert_eq!(fast.linear.len(), 64 * 48);
    for (x, y) in [(32, 24), (10, 40), (50, 30), (0, 0)] {
        let p = probe(&scene, 64, 48, x, y);
        let i = (y * 64 + x) as usize;
        assert_eq!(frame.linear[i].to_array(), p.color);
        let d = (fast.linear[i] - Vec3::from(p.color)).abs().max_element();
        assert!(
            d < 1e-4,
            "({x}, {y}): fast {} vs probe {:?}",
            fast.linear[i],
            p.color
        );
    }
}

#[test]
fn material_edit_reruns_only_the_shade_pass() {
    for threads in [1, 2] {
        let mut scene = preset("default");
        let mut r = Renderer::new(threads);
        let first = r.render(&scene, 160, 120).clone();
        assert_eq!(passes(&first), (true, true, true));

        scene.materials[0].ks = 0.8;
        let edited = r.render(&scene, 160, 120).clone();
        assert_eq!(
            passes(&edited),
            (false, false, true),
            "{:?}",
            edited.stats.passes
        );
        assert_eq!(edited.stats.rays.primary, 0, "no primary rays were cast");
        assert!(
            edited.rgba == fresh(&scene, 160, 120).rgba,
            "cached != fresh"
        );
        assert!(
            edited.rgba != first.rgba,
            "ks = 0.8 must change the highlight"
        );

        // Colour and intensity edits are shade-only too.
        scene.materials[1].color = Vec3::new(0.2, 0.6, 0.2);
        scene.lights[1].color = Vec3::new(1.0, 0.5, 0.5);
        scene.lights[0].intensity = 0.5;
        let edited = r.render(&scene, 160, 120).clone();
        assert_eq!(passes(&edited), (false, false, true));
        assert!(edited.rgba == fresh(&scene, 160, 120).rgba);

        // Rendering again with nothing changed: shade only, same bytes.
        let again = r.render(&scene, 160, 120).clone();
        assert_eq!(passes(&again), (false, false, true));
        assert!(again.rgba == edited.rgba);
    }
}

#[test]
fn moving_a_light_reruns_lighting_but_not_primary() {
    let mut scene = preset("default");
    let mut r = Renderer::new(2);
    r.render(&scene, 160, 120);
    let LightKind::Point { attenuation, .. } = scene.lights[2].kind else {
        panic!("light 2 of default.toml is the point light");
    };
    scene.lights[2].kind = LightKind::Point {
        position: Vec3::new(-3.0, 4.0, 2.0),
        attenuation,
    };
    let moved = r.render(&scene, 160, 120).clone();
    assert_eq!(
        passes(&moved),
        (false, true, true),
        "{:?}",
        moved.stats.passes
    );
    assert!(moved.rgba == fresh(&scene, 160, 120).rgba);
    // A new directional light direction, and switching to Blinn, also relight.
    scene.lights[1].kind = LightKind::Directional {
        direction: Vec3::new(1.0, -1.0, -0.5),
    };
    let f = r.render(&scene, 160, 120).clone();
    assert_eq!(passes(&f), (false, true, true));
    assert!(f.rgba == fresh(&scene, 160, 120).rgba);
    scene.render.model = lightlab::scene::Model::Blinn;
    let f = r.render(&scene, 160, 120).clone();
    assert_eq!(passes(&f), (false, true, true));
    assert!(f.rgba == fresh(&scene, 160, 120).rgba);
    // Adding a light changes the set of lights.
    scene
        .lights
        .push(Light::point(Vec3::new(0.0, 5.0, 3.0), 0.4));
    let f = r.render(&scene, 160, 120).clone();
    assert_eq!(passes(&f), (false, true, true));
    assert!(f.rgba == fresh(&scene, 160, 120).rgba);
    // Switching a light off.
    scene.lights[3].enabled = false;
    let f = r.render(&scene, 160, 120).clone();
    assert!(f.rgba == fresh(&scene, 160, 120).rgba);
}

#[test]
fn moving_the_camera_reruns_everything() {
    let mut scene = preset("default");
    let mut r = Renderer::new(2);
    r.render(&scene, 160, 120);
    scene.camera.eye = Vec3::new(1.0, 2.0, 4.0);
    let f = r.render(&scene, 160, 120).clone();
    assert_eq!(passes(&f), (true, true, true));
    assert_eq!(f.stats.rays.primary, 160 * 120);
    assert!(f.rgba == fresh(&scene, 160, 120).rgba);
    // Moving an object or resizing the image also recasts.
    scene.objects[0].shape = lightlab::scene::Shape::Sphere {
        center: Vec3::new(0.3, 1.0, 0.0),
        radius: 0.8,
    };
    let f = r.render(&scene, 160, 120).clone();
    assert_eq!(passes(&f), (true, true, true));
    assert!(f.rgba == fresh(&scene, 160, 120).rgba);
    let f = r.render(&scene, 96, 72).clone();
    assert_eq!(passes(&f), (true, true, true));
    assert!(f.rgba == fresh(&scene, 96, 72).rgba);
    // invalidate() forgets every cache.
    r.invalidate();
    let f = r.render(&scene, 96, 72).clone();
    assert_eq!(passes(&f), (true, true, true));
}

#[test]
fn turning_specular_on_and_off_through_ks_stays_correct() {
    // ks = 0 everywhere removes specular from the plan (and from the cached
    // factors); turning it back on must not reuse stale factors.
    let mut scene = preset("default");
    let mut r = Renderer::new(2);
    let original = r.render(&scene, 96, 72).clone();
    let ks: Vec<f32> = scene.materials.iter().map(|m| m.ks).collect();
    for m in &mut scene.materials {
        m.ks = 0.0;
    }
    let matte = r.render(&scene, 96, 72).clone();
    assert_eq!(matte.stats.terms.specular, 0);
    assert!(matte.rgba == fresh(&scene, 96, 72).rgba);
    for (m, k) in scene.materials.iter_mut().zip(ks) {
        m.ks = k;
    }
    let back = r.render(&scene, 96, 72).clone();
    assert!(back.rgba == original.rgba, "specular came back wrong");
    // The same with [render] terms.
    scene.render.terms.specular = false;
    let f = r.render(&scene, 96, 72).clone();
    assert!(
        f.rgba == matte.rgba,
        "terms without specular == every ks = 0"
    );
    scene.render.terms.specular = true;
    let f = r.render(&scene, 96, 72).clone();
    assert!(f.rgba == original.rgba);
}

#[test]
fn no_specular_work_when_every_ks_is_zero() {
    let scene = preset("matte");
    assert!(scene.materials.iter().all(|m| m.ks == 0.0));
    let f = fresh(&scene, 96, 72);
    assert_eq!(f.stats.terms.specular, 0);
    assert!(f.stats.terms.diffuse > 0);
    let d = f
        .stats
        .plan
        .iter()
        .find(|d| d.what == "specular")
        .expect("a specular decision");
    assert!(!d.runs);
    assert!(d.why.contains("ks = 0"), "{}", d.why);
    // Whereas a shiny scene evaluates specular powers.
    assert!(fresh(&preset("shiny"), 96, 72).stats.terms.specular > 0);
    // Ambient-only: no light is evaluated at all.
    let a = fresh(&preset("ambient-only"), 96, 72);
    assert_eq!(a.stats.light_evaluations, 0);
    assert_eq!(a.stats.terms.diffuse + a.stats.terms.specular, 0);
    assert_eq!(a.stats.terms.ambient, a.stats.hit_pixels);
    assert!(!ran(&a.stats, "lighting"));
}

#[test]
fn no_shadow_rays_when_shadows_are_off() {
    for (name, path) in presets() {
        let mut scene = crate::util::load(&path);
        if scene.effects.shadows {
            // A preset that asks for shadows casts shadow rays.
            let f = fresh(&scene, 96, 72);
            if lightlab::render::Plan::for_scene(&scene).shadows {
                assert!(f.stats.rays.shadow > 0, "{name}");
            }
            scene.effects.shadows = false;
        }
        let f = fresh(&scene, 96, 72);
        assert_eq!(f.stats.rays.shadow, 0, "{name}");
        let d = f
            .stats
            .plan
            .iter()
            .find(|d| d.what == "shadows")
            .expect("a shadows decision");
        assert!(!d.runs, "{name}");
    }
}

/// The default scene's materials with lights straight above the sphere, so
/// its shadow on the floor is centred below it.
fn shadow_scene(shadows: bool) -> Scene {
    let mut scene = preset("default");
    // Directional straight down: a shadow disc of radius 1 around the origin.
    scene.lights[1].kind = LightKind::Directional {
        direction: Vec3::new(0.0, -1.0, 0.0),
    };
    // A point light at (0, 5, 0): the shadow is a disc of radius
    // 5 tan(asin(1/4)) = 1.29 around the origin.
    scene.lights[2].kind = LightKind::Point {
        position: Vec3::new(0.0, 5.0, 0.0),
        attenuation: None,
    };
    scene.effects.shadows = shadows;
    scene
}

#[test]
fn a_point_in_the_shadow_gets_ambient_only() {
    let (w, h) = (160, 120);
    let scene = shadow_scene(true);
    // Q = (0, 0, 0.9) on the floor: inside both shadow discs (0.9 < 1 and
    // 0.9 < 1.29), and visible from the eye (0, 1.5, 5) past the sphere.
    let q = Vec3::new(0.0, 0.0, 0.9);
    let s = View::new(&scene.camera, w, h)
        .project(q)
        .expect("Q is in front of the camera");
    let (x, y) = (s.x as u32, s.y as u32);
    let p = probe(&scene, w, h, x, y);
    assert!(p.hit);
    assert_eq!(p.object, Some(1), "the floor");
    let point = Vec3::from(p.point.expect("point"));
    assert!(point.distance(q) < 0.05, "probed {point}, wanted near {q}");
    assert_eq!(p.lights.len(), 2);
    for l in &p.lights {
        assert!(l.shadowed, "light {} should be blocked", l.index);
        assert_eq!(l.occluder, Some(0), "by the sphere");
        assert!(l.n_dot_l > 0.9, "the light is in front of the floor");
        assert_eq!(l.diffuse, [0.0; 3]);
        assert_eq!(l.specular, [0.0; 3]);
    }
    // ambient = ka Ia Cd = 0.2 * 0.3 * 0.6 = 0.036 per channel, and that is all.
    let ambient = p.ambient.expect("ambient");
    for a in ambient {
        assert!((a - 0.036).abs() < 1e-6, "{ambient:?}");
    }
    assert_eq!(p.color, ambient);
    // round(255 * 0.036) = round(9.18) = 9
    assert_eq!(p.display, [9, 9, 9]);
    let f = crate::util::scalar_frame(&scene, w, h);
    assert_eq!(f.pixel(x, y), p.display, "the renderer agrees");
    assert!(f.stats.rays.shadow > 0);
    let f = fresh(&scene, w, h);
    crate::util::within_one_code(f.pixel(x, y), p.display, "the fast path");
    assert!(f.stats.rays.shadow > 0);

    // Without shadows the same point is lit by both lights.
    let lit = shadow_scene(false);
    let p = probe(&lit, w, h, x, y);
    assert!(p.lights.iter().all(|l| !l.shadowed));
    assert!(p.color[0] > 0.5, "{:?}", p.color);
    let f = fresh(&lit, w, h);
    assert_eq!(f.stats.rays.shadow, 0);
    crate::util::within_one_code(f.pixel(x, y), p.display, "the fast path");
    assert_eq!(crate::util::scalar_frame(&lit, w, h).pixel(x, y), p.display);

    // A point on the floor far from the sphere is not in shadow.
    let far = View::new(&scene.camera, w, h)
        .project(Vec3::new(2.0, 0.0, 2.5))
        .expect("visible");
    let p = probe(&scene, w, h, far.x as u32, far.y as u32);
    assert_eq!(p.object, Some(1));
    assert!(p.lights.iter().all(|l| !l.shadowed));
}

#[test]
fn shadows_are_deterministic_and_cached_correctly() {
    let mut scene = shadow_scene(true);
    let one = Renderer::new(1).render(&scene, 96, 72).clone();
    let two = Renderer::new(2).render(&scene, 96, 72).clone();
    assert!(one.rgba == two.rgba);
    assert_eq!(one.stats.rays.shadow, two.stats.rays.shadow);
    // Turning shadows off relights (and casts no shadow rays).
    let mut r = Renderer::new(2);
    r.render(&scene, 96, 72);
    scene.effects.shadows = false;
    let f = r.render(&scene, 96, 72).clone();
    assert_eq!(passes(&f), (false, true, true));
    assert_eq!(f.stats.rays.shadow, 0);
    assert!(f.rgba == fresh(&scene, 96, 72).rgba);
}

#[test]
fn shadows_have_no_acne_on_lit_surfaces() {
    // With shadows on, a lit point of the sphere is never in shadow (a
    // convex surface cannot block its own light where N.L > 0, and both
    // lights are above the floor), and the floor is only ever shadowed by
    // the sphere, never by itself. Shadow rays that re-hit the surface
    // they leave would show up here as speckles.
    for name in ["default", "two-lights", "shiny"] {
        let mut scene = preset(name);
        scene.effects.shadows = true;
        let (w, h) = (96, 72);
        let mut shadowed_floor = 0;
        for y in 0..h {
            for x in 0..w {
                let p = probe(&scene, w, h, x, y);
                for l in p.lights.iter().filter(|l| l.shadowed) {
                    assert_eq!(
                        p.object,
                        Some(1),
                        "{name} ({x}, {y}): the sphere shadows itself"
                    );
                    assert_eq!(
                        l.occluder,
                        Some(0),
                        "{name} ({x}, {y}): self-shadowed floor"
                    );
                    shadowed_floor += 1;
                }
            }
        }
        assert!(shadowed_floor > 20, "{name}: the sphere casts a shadow");
    }
}

/// `scene` with every position and size multiplied by `s` (no attenuation,
/// so the lighting does not depend on distances).
fn scaled(mut scene: Scene, s: f32) -> Scene {
    scene.camera.eye *= s;
    scene.camera.target *= s;
    for l in &mut scene.lights {
        if let LightKind::Point { position, .. } = &mut l.kind {
            *position *= s;
        }
    }
    for o in &mut scene.objects {
        match &mut o.shape {
            lightlab::scene::Shape::Sphere { center, radius } => {
                *center *= s;
                *radius *= s;
            }
            lightlab::scene::Shape::Plane { coefficients } => coefficients[3] *= s,
            _ => {}
        }
    }
    scene
}

#[test]
fn the_image_does_not_depend_on_the_scene_scale() {
    // Directions, and so every N.L and R.V, are the same at any scale: the
    // image is the same up to rounding, with shadows too.
    for shadows in [false, true] {
        let mut base = preset("default");
        base.effects.shadows = shadows;
        let reference = fresh(&base, 96, 72);
        for s in [1e-3, 1e3, 1e5] {
            let scene = scaled(base.clone(), s);
            assert!(scene.problems().is_empty(), "{:?}", scene.problems());
            let f = fresh(&scene, 96, 72);
            assert_eq!(f.stats.non_finite, 0);
            let off = f
                .rgba
                .chunks(4)
                .zip(reference.rgba.chunks(4))
                .filter(|(a, b)| a.iter().zip(*b).any(|(x, y)| x.abs_diff(*y) > 1))
                .count();
            assert!(
                off <= 96 * 72 / 100,
                "scale {s} (shadows {shadows}): {off} pixels differ by more than 1"
            );
            if shadows {
                assert!(f.stats.rays.shadow > 0);
            }
        }
    }
}

#[test]
fn an_empty_scene_is_all_background() {
    // No objects, no lights, no materials: every pixel is the background,
    // and no pass fails or produces NaN.
    let mut scene = preset("default");
    scene.objects.clear();
    scene.lights.clear();
    scene.materials.clear();
    let f = fresh(&scene, 16, 12);
    assert_eq!(f.stats.hit_pixels, 0);
    assert_eq!(f.stats.non_finite, 0);
    assert_eq!(f.stats.light_evaluations, 0);
    // background [0.05, 0.05, 0.08] -> (13, 13, 20)
    for y in 0..12 {
        for x in 0..16 {
            assert_eq!(f.pixel(x, y), [13, 13, 20]);
        }
    }
    let p = probe(&scene, 16, 12, 8, 6);
    assert!(!p.hit);
    assert_eq!(p.display, [13, 13, 20]);
}

/// A frame rendered into the buffers of an earlier one is the frame a fresh
/// render gives, in the same buffers (the app hands its old frames back to
/// the render thread so that a drag allocates none); a big linear buffer
/// left over from a supersampled frame is let go.
#[test]
fn frames_rendered_into_old_buffers_are_fresh_frames_in_the_same_memory() {
    use lightlab::render::quality::{render_frame, render_frame_into};
    let scene = preset("default");
    let mut r = Renderer::new(2);
    let mut out = Frame::default();
    render_frame_into(&mut r, &scene, 96, 64, &mut out);
    let buffer = out.rgba.as_ptr();
    let mut moved = scene.clone();
    moved.camera.eye += Vec3::new(0.3, 0.1, 0.0);
    for s in [&moved, &scene, &moved] {
        render_frame_into(&mut r, s, 96, 64, &mut out);
        assert_eq!(out.rgba.as_ptr(), buffer, "a new buffer was allocated");
        let want = render_frame(&mut Renderer::new(2), s, 96, 64);
        assert_eq!((out.width, out.height), (96, 64));
        assert!(out.rgba == want.rgba, "not the fresh frame's bytes");
        assert_eq!(out.stats.hit_pixels, want.stats.hit_pixels);
    }
    // Smaller frames fit in the same buffer.
    render_frame_into(&mut r, &scene, 48, 32, &mut out);
    assert_eq!(out.rgba.as_ptr(), buffer);
    assert_eq!(out.rgba.len(), 48 * 32 * 4);

    // A supersampled frame keeps linear values; the next plain frame into
    // the same buffers does not keep them around.
    let mut ss = scene.clone();
    ss.render.quality.samples = 4;
    render_frame_into(&mut r, &ss, 48, 32, &mut out);
    assert_eq!(out.linear.len(), 48 * 32);
    assert_eq!(out.rgba.as_ptr(), buffer, "the supersampled frame's bytes");
    assert!(out.rgba == render_frame(&mut Renderer::new(2), &ss, 48, 32).rgba);
    render_frame_into(&mut r, &scene, 48, 32, &mut out);
    assert!(out.linear.is_empty() && out.linear.capacity() == 0);
    assert!(out.rgba == render_frame(&mut Renderer::new(2), &scene, 48, 32).rgba);
}

/// The lighting pass's reason in `frame`'s stats.
fn lighting_why(frame: &Frame) -> &str {
    frame
        .stats
        .passes
        .iter()
        .find(|p| p.name == "lighting")
        .map_or("", |p| p.why.as_str())
}

/// A frame that keeps no re-shade cache (a drag's) has the bytes of one that
/// does; the next frame that could re-shade makes the cache from the cached
/// hits (lighting and shade, no primary rays), and only the frames after it
/// re-shade alone. Where the frame needs its factors from memory (a
/// reflection's separate shade pass; the generic kernels' frames), they are
/// kept anyway.
#[test]
fn frames_without_the_reshade_cache_are_the_same_and_make_it_when_needed() {
    let (w, h) = (160, 120);
    for name in ["default", "two-lights", "mirror"] {
        let mut scene = preset(name);
        let mut r = Renderer::new(2);
        r.set_keep_cache(false);
        let drag = r.render(&scene, w, h).clone();
        assert!(drag.rgba == fresh(&scene, w, h).rgba, "{name}: drag frame");
        assert_eq!(passes(&drag), (true, true, true), "{name}");
        let deferred = r.hand_written() && !lightlab::render::Plan::for_scene(&scene).secondary;
        let kept_none = drag
            .stats
            .passes
            .iter()
            .any(|p| p.why.contains("no re-shade cache kept"));
        assert_eq!(kept_none, deferred, "{name}: {:?}", drag.stats.passes);

        // A light moves during the drag: lighting and shade, still no cache.
        move_point_lights(&mut scene, Vec3::new(0.25, 0.0, 0.0));
        let moved = r.render(&scene, w, h).clone();
        assert_eq!(passes(&moved), (false, true, true), "{name}");
        assert!(
            moved.rgba == fresh(&scene, w, h).rgba,
            "{name}: moved light"
        );

        // The drag ends: the same frame again, which makes the cache.
        r.set_keep_cache(true);
        let settled = r.render(&scene, w, h).clone();
        assert!(settled.rgba == moved.rgba, "{name}: settled");
        if deferred {
            assert_eq!(passes(&settled), (false, true, true), "{name}");
            assert!(
                lighting_why(&settled).starts_with("the re-shade cache"),
                "{name}: {:?}",
                settled.stats.passes
            );
        } else {
            assert_eq!(passes(&settled), (false, false, true), "{name}");
        }

        // Then a material edit re-shades alone, from the cache just made.
        scene.materials[0].ks = 0.8;
        let edited = r.render(&scene, w, h).clone();
        assert_eq!(passes(&edited), (false, false, true), "{name}");
        assert!(edited.rgba == fresh(&scene, w, h).rgba, "{name}: edited");
    }
}

/// A frame writes its hit distances with plain stores while its image and
/// hits fit in the processor's last-level cache, and streams them when they
/// do not (`Renderer::set_llc_bytes`; the hand-written kernels): the frames
/// that read them again (a light move, the first edit after a drag) have a
/// fresh frame's bytes either way, and the same bytes as each other.
#[test]
fn streamed_and_plain_hit_distances_give_the_same_frames() {
    let (w, h) = (160, 120);
    for name in ["default", "two-lights", "shiny"] {
        let mut seen = Vec::new();
        // 0: the cache's size is unknown, every frame streams; 1 GiB: the
        // frame fits, none does.
        for llc in [0, 1 << 30] {
            let mut scene = preset(name);
            let mut r = Renderer::new(2);
            r.set_llc_bytes(llc);
            assert_eq!(r.llc_bytes(), llc);
            r.set_keep_cache(false);
            let first = r.render(&scene, w, h).clone();
            assert!(first.rgba == fresh(&scene, w, h).rgba, "{name} {llc}");
            move_point_lights(&mut scene, Vec3::new(0.0, 0.5, 0.0));
            let moved = r.render(&scene, w, h).clone();
            assert_eq!(passes(&moved), (false, true, true), "{name} {llc}");
            assert!(
                moved.rgba == fresh(&scene, w, h).rgba,
                "{name} {llc}: moved"
            );
            r.set_keep_cache(true);
            scene.materials[0].kd = 0.35;
            let edited = r.render(&scene, w, h).clone();
            assert!(
                edited.rgba == fresh(&scene, w, h).rgba,
                "{name} {llc}: edited"
            );
            seen.push((first.rgba, moved.rgba, edited.rgba));
        }
        assert!(seen[0] == seen[1], "{name}: streamed and plain differ");
    }
}
