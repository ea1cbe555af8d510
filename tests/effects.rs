//! Effects on demand: shadows, reflection, refraction, attenuation, and the
//! plan that computes only what a scene calls for.

use crate::util::{preset, temp_path};
use glam::Vec3;
use lightlab::geometry::{self, Ray};
use lightlab::pixel::surface;
use lightlab::pixel::trace::{reflect, refract, schlick};
use lightlab::probe::probe;
use lightlab::render::{Plan, Renderer};
use lightlab::scene::{Light, Material, Object, Scene, Shape};
use proptest::prelude::*;

fn render(scene: &Scene, w: u32, h: u32) -> lightlab::render::Frame {
    let mut r = Renderer::new(2);
    r.render(scene, w, h).clone()
}

fn pass_ran(f: &lightlab::render::Frame, name: &str) -> bool {
    f.stats.passes.iter().any(|p| p.name == name && p.ran)
}

#[test]
fn no_effects_means_no_shadow_or_secondary_rays() {
    let f = render(&preset("default"), 160, 120);
    assert_eq!(f.stats.rays.shadow, 0);
    assert_eq!(f.stats.rays.reflection, 0);
    assert_eq!(f.stats.rays.refraction, 0);
    assert!(!pass_ran(&f, "secondary"));
    let plan = Plan::for_scene(&preset("default"));
    assert!(!plan.shadows && !plan.secondary);
    assert_eq!(
        plan.decision("shadows").map(|d| d.why.as_str()),
        Some("[effects] shadows is off")
    );
}

#[test]
fn shadows_cast_one_ray_per_lit_pixel_and_light() {
    // With shadows, a shadow ray is cast for each hit pixel and non-ambient
    // light where N.L > 0 (where N.L <= 0 the light adds nothing anyway).
    let scene = preset("shadows");
    let (w, h) = (96, 72);
    let f = render(&scene, w, h);
    let mut expected = 0u64;
    for y in 0..h {
        for x in 0..w {
            let p = probe(&scene, w, h, x, y);
            expected += p.lights.iter().filter(|l| l.n_dot_l > 0.0).count() as u64;
        }
    }
    assert!(expected > 0);
    assert_eq!(f.stats.rays.shadow, expected);
}

#[test]
fn max_depth_zero_casts_no_secondary_rays_even_with_mirrors() {
    let mut scene = preset("mirror");
    scene.effects.max_depth = 0;
    let f = render(&scene, 96, 72);
    assert_eq!(f.stats.rays.reflection + f.stats.rays.refraction, 0);
    let plan = Plan::for_scene(&scene);
    assert_eq!(
        plan.decision("reflection").map(|d| d.why.as_str()),
        Some("[effects] max_depth = 0")
    );
}

#[test]
fn secondary_rays_only_for_pixels_whose_material_needs_them() {
    // Exactly one mirror ray per pixel that sees the mirror sphere at depth
    // 0, plus the rays of deeper bounces from mirror hits.
    let scene = preset("mirror");
    let (w, h) = (96, 72);
    let f = render(&scene, w, h);
    let mut first = 0u64;
    for y in 0..h {
        for x in 0..w {
            if probe(&scene, w, h, x, y).object == Some(0) {
                first += 1;
            }
        }
    }
    assert!(first > 100);
    assert!(f.stats.rays.reflection >= first);
    // The mirror is convex; deeper bounces are rare (only in between the balls).
    assert!(f.stats.rays.reflection < first * 2);
    assert_eq!(f.stats.rays.refraction, 0);
}

#[test]
fn a_point_in_shadow_gets_ambient_only() {
    // Probe the floor right below the sphere: both lights are blocked.
    let scene = preset("shadows");
    let (w, h) = (320, 240);
    let f = render(&scene, w, h);
    // Search the lowest-row pixel under the sphere's silhouette that hits
    // the floor with every light shadowed.
    let mut found = None;
    'outer: for y in (0..h).rev() {
        for x in 0..w {
            let p = probe(&scene, w, h, x, y);
            if p.object == Some(1) && !p.lights.is_empty() && p.lights.iter().all(|l| l.shadowed) {
                found = Some(p);
                break 'outer;
            }
        }
    }
    let p = found.expect("a floor pixel in both shadows");
    for l in &p.lights {
        assert_eq!(l.diffuse, [0.0; 3]);
        assert_eq!(l.specular, [0.0; 3]);
        assert_eq!(l.occluder, Some(0));
    }
    assert_eq!(p.color, p.ambient.expect("ambient"));
    crate::util::within_one_code(p.display, f.pixel(p.pixel[0], p.pixel[1]), "fast path");
    let s = crate::util::scalar_frame(&scene, w, h);
    assert_eq!(p.display, s.pixel(p.pixel[0], p.pixel[1]));
}

/// A floor, a ball, a point light above the ball, and `blocker` somewhere.
fn light_scene(light: Vec3, blocker: Vec3) -> Scene {
    let mut scene = preset("default");
    scene.effects.shadows = true;
    scene.lights = vec![Light::ambient(0.2), Light::point(light, 1.0)];
    scene.objects = vec![
        Object {
            name: None,
            shape: Shape::Plane {
                coefficients: [0.0, 1.0, 0.0, 0.0],
            },
            material: 1,
        },
        Object {
            name: None,
            shape: Shape::Sphere {
                center: blocker,
                radius: 0.3,
            },
            material: 0,
        },
    ]
    .into();
    scene
}

#[test]
fn an_occluder_behind_a_point_light_casts_no_shadow() {
    // The light is at height 2 above the floor point seen at the image
    // centre; the blocker is above the light (behind it, seen from S).
    let scene0 = light_scene(Vec3::new(0.0, 2.0, 0.0), Vec3::new(0.0, 3.0, 0.0));
    let mut cam_scene = scene0.clone();
    cam_scene.camera.target = Vec3::ZERO;
    let (w, h) = (64, 48);
    let p = probe(&cam_scene, w, h, w / 2, h / 2);
    assert_eq!(p.object, Some(0));
    let l = &p.lights[0];
    assert!(!l.shadowed, "a blocker beyond the light must not shadow");
    // The same blocker between S and the light does.
    let mut between = light_scene(Vec3::new(0.0, 2.0, 0.0), Vec3::new(0.0, 1.0, 0.0));
    between.camera.target = Vec3::ZERO;
    let q = probe(&between, w, h, w / 2, h / 2);
    assert_eq!(q.object, Some(0));
    assert!(
        q.lights[0].shadowed,
        "a blocker between S and the light shadows"
    );
    assert_eq!(q.lights[0].occluder, Some(1));
}

#[test]
fn reflection_and_refraction_directions_obey_the_laws() {
    let n = Vec3::Y;
    let d = Vec3::new(1.0, -1.0, 0.0).normalize();
    // Mirror: the angle of reflection equals the angle of incidence.
    let r = reflect(d, n);
    assert!((r - Vec3::new(1.0, 1.0, 0.0).normalize()).length() < 1e-6);
    // Snell: sin(theta_t) = sin(theta_i) / 1.5 going into glass.
    let t = refract(d, n, 1.0 / 1.5).expect("no TIR entering glass");
    let sin_i = d.cross(n).length();
    let sin_t = t.cross(n).length();
    assert!(
        (sin_t - sin_i / 1.5).abs() < 1e-6,
        "{sin_t} vs {}",
        sin_i / 1.5
    );
    assert!(t.y < 0.0, "the refracted ray goes into the material");
    // Total internal reflection leaving glass at 45 degrees (critical angle 41.8).
    assert!(refract(d, n, 1.5).is_none());
    // Just below the critical angle it still refracts, almost along the surface.
    let crit = (1.0f32 / 1.5).asin() - 1e-3;
    let d2 = Vec3::new(crit.sin(), -crit.cos(), 0.0);
    let t2 = refract(d2, n, 1.5).expect("below the critical angle");
    assert!(t2.y < 0.0 && t2.y > -0.1);
    // Schlick: F0 = 0.04 for glass at normal incidence, 1 at grazing.
    assert!((schlick(1.0, 1.0, 1.5) - 0.04).abs() < 1e-6);
    assert!((schlick(0.0, 1.0, 1.5) - 1.0).abs() < 1e-6);
    assert_eq!(schlick(0.5, 1.5, 1.0), 1.0, "TIR: everything is reflected");
}

#[test]
fn refraction_through_the_glass_sphere_matches_snell_at_a_probed_pixel() {
    let scene = preset("glass");
    let (w, h) = (160, 120);
    let f = crate::util::scalar_frame(&scene, w, h);
    let fast = render(&scene, w, h);
    // A pixel off the sphere's centre, so the incidence angle is large.
    let mut checked = 0;
    for (x, y) in [(70u32, 45u32), (90, 50), (80, 60), (65, 65)] {
        let p = probe(&scene, w, h, x, y);
        if p.object != Some(0) {
            continue;
        }
        let n = Vec3::from(p.normal.expect("normal"));
        let d = Vec3::from(p.ray);
        let sec = p.secondary.expect("the glass sphere has secondary rays");
        let t = Vec3::from(sec.refraction.expect("refracted ray").dir);
        let sin_i = d.cross(n).length();
        let sin_t = t.cross(n).length();
        assert!(
            (sin_i - 1.5 * sin_t).abs() < 1e-4,
            "Snell: {sin_i} = 1.5 x {sin_t}"
        );
        // Fresnel is on: weights split kt = 0.9 into F and 1 - F.
        let fres = sec.fresnel.expect("fresnel on");
        let refl = sec.reflection.expect("reflected ray").weight;
        assert!((refl - 0.9 * fres).abs() < 1e-6);
        assert!((sec.refraction.expect("refracted").weight - 0.9 * (1.0 - fres)).abs() < 1e-6);
        assert_eq!(p.display, f.pixel(x, y), "probe and render agree on glass");
        crate::util::within_one_code(p.display, fast.pixel(x, y), "fast path on glass");
        checked += 1;
    }
    assert!(checked >= 2);
    assert!(f.stats.rays.refraction > 0 && f.stats.rays.reflection > 0);
}

#[test]
fn total_internal_reflection_inside_a_glass_sphere() {
    // The camera inside a glass sphere looks at the wall at a grazing angle:
    // leaving glass beyond the critical angle there is no refracted ray.
    let mut scene = preset("glass");
    scene.effects.fresnel = false;
    scene.objects.truncate(1);
    scene.camera.eye = Vec3::new(0.0, 1.0, 0.0);
    scene.camera.target = Vec3::new(0.0, 1.0, -1.0);
    scene.camera.fov_y = 170.0;
    let (w, h) = (64, 48);
    let mut tir = 0;
    let mut refracted = 0;
    // Near the centre the ray meets the wall head-on and leaves; the camera
    // is at the centre, so every ray meets the wall at normal incidence.
    for x in 0..w {
        let p = probe(&scene, w, h, x, h / 2);
        let sec = p.secondary.expect("glass");
        assert!(sec.leaving, "the ray travels inside the glass");
        if sec.total_internal_reflection {
            tir += 1;
        } else {
            refracted += 1;
        }
    }
    assert_eq!(tir, 0, "from the centre every ray leaves along the normal");
    assert!(refracted > 0);
    // Off centre, near the wall, rays graze it: total internal reflection.
    scene.camera.eye = Vec3::new(0.0, 1.0, 0.95);
    scene.camera.target = Vec3::new(1.0, 1.0, 0.95);
    let p = probe(&scene, w, h, w / 2, h / 2);
    let sec = p.secondary.expect("glass");
    assert!(sec.total_internal_reflection);
    assert!(sec.refraction.is_none());
    assert!((sec.reflection.expect("TIR reflects").weight - 0.9).abs() < 1e-6);
}

#[test]
fn attenuation_halves_the_light_at_the_right_distance() {
    // 1/(kc + kl d + kq d^2) with kc = 1, kl = 0, kq = 1 at d = 1: 1/2.
    let scene = preset("attenuation");
    let p = probe(&scene, 160, 120, 80, 100);
    for l in &p.lights {
        let d = l.distance.expect("point light");
        let expected = 1.0 / (1.0 + 0.22 * d + 0.2 * d * d);
        assert!((l.attenuation - expected).abs() < 1e-5);
    }
    assert_eq!(
        lightlab::pixel::shading::attenuation([1.0, 0.0, 1.0], 1.0),
        0.5
    );
}

#[test]
fn probe_and_render_agree_on_every_effect_preset() {
    for name in ["shadows", "mirror", "glass", "attenuation", "all-effects"] {
        let scene = preset(name);
        let (w, h) = (80, 60);
        let f = crate::util::scalar_frame(&scene, w, h);
        let fast = render(&scene, w, h);
        assert_eq!(f.stats.non_finite, 0);
        assert_eq!(fast.stats.non_finite, 0);
        for y in (0..h).step_by(5) {
            for x in (0..w).step_by(5) {
                let p = probe(&scene, w, h, x, y);
                assert_eq!(p.display, f.pixel(x, y), "{name} at {x},{y}");
                crate::util::within_one_code(p.display, fast.pixel(x, y), name);
            }
        }
    }
}

#[test]
fn effects_render_identically_on_one_and_two_threads() {
    for name in ["mirror", "glass", "all-effects"] {
        let scene = preset(name);
        let a = Renderer::new(1).render(&scene, 96, 72).rgba.clone();
        let b = Renderer::new(2).render(&scene, 96, 72).rgba.clone();
        assert_eq!(a, b, "{name}");
    }
}

#[test]
fn the_secondary_pass_reruns_on_material_edits() {
    // Mirror images depend on the materials they show, so a material edit
    // must change the reflection too: compare with a fresh renderer.
    let mut scene = preset("mirror");
    let mut r = Renderer::new(2);
    r.render(&scene, 96, 72);
    scene.materials[1].color = Vec3::new(0.1, 0.9, 0.1);
    let incremental = r.render(&scene, 96, 72).rgba.clone();
    let fresh = Renderer::new(2).render(&scene, 96, 72).rgba.clone();
    assert_eq!(incremental, fresh);
}

#[test]
fn a_mirror_preset_saves_and_loads_its_effects() {
    for name in ["glass", "all-effects"] {
        let scene = preset(name);
        let text = lightlab::io::scene_to_toml(&scene);
        let path = temp_path(name, "toml");
        std::fs::write(&path, &text).expect("write");
        let back = lightlab::io::load_scene(&path).expect("reload").scene;
        assert_eq!(back, scene);
        let _ = std::fs::remove_file(path);
    }
}

fn unit_dir() -> impl Strategy<Value = Vec3> {
    (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0)
        .prop_filter_map("non-zero", |(x, y, z)| Vec3::new(x, y, z).try_normalize())
}

fn log_uniform(lo: f32, hi: f32) -> impl Strategy<Value = f32> {
    (lo..hi).prop_map(|e| 10f32.powf(e))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    /// Mirror and refraction rays leaving a sphere never hit it again at
    /// their start, at any scale (radius 1e-4..1e4, centre up to 1e4 away).
    #[test]
    fn secondary_rays_never_reintersect_their_sphere(
        radius in log_uniform(-4.0, 4.0),
        offset in log_uniform(-4.0, 4.0),
        cdir in unit_dir(),
        hit_dir in unit_dir(),
        incoming in unit_dir(),
        ior in 1.01f32..2.5,
    ) {
        let center = cdir * offset;
        let shape = Shape::Sphere { center, radius };
        // A ray towards the sphere from outside, through a random point.
        let target = center + hit_dir * radius;
        let origin = target - incoming * radius * 3.0;
        let ray = Ray { origin, dir: incoming };
        let scene = Scene {
            objects: vec![Object { name: None, shape: shape.clone(), material: 0 }].into(),
            ..lightlab::io::parse_scene(lightlab::io::presets::SCENES[0].2, "default").map(|l| l.scene).unwrap_or_else(|e| panic!("{e}"))
        };
        let Some(sp) = surface::surface_at(&scene, origin, &ray) else {
            return Ok(());
        };
        let n = sp.normal;
        let r = reflect(ray.dir, n).normalize();
        let leave_r = Ray { origin: geometry::leave(sp.point, n, sp.offset, r), dir: r };
        // Leaving outward from a convex sphere: the mirror ray never hits it.
        prop_assert!(geometry::intersect_shape(&shape, &leave_r, f32::INFINITY).is_none());
        if let Some(t) = refract(ray.dir, n, 1.0 / ior) {
            let leave_t = Ray { origin: geometry::leave(sp.point, n, sp.offset, t), dir: t };
            // The refracted ray goes inside and meets the far wall, never the
            // entry point again: its first hit is well past the start. The
            // far wall is a chord 2 r cos(theta_t) away, which is short for
            // a ray refracted almost along the surface.
            if let Some(h) = geometry::intersect_shape(&shape, &leave_t, f32::INFINITY) {
                let chord = 2.0 * radius * (-t.dot(n)).max(0.0);
                prop_assert!(
                    h.t > 0.5 * chord.min(radius * 1e-3),
                    "t = {} for radius {}, chord {}", h.t, radius, chord
                );
            }
        }
    }
}

#[test]
fn materials_with_kr_only_on_hidden_objects_cost_no_secondary_rays() {
    // A mirror material that no visible pixel shows: the plan has the
    // secondary pass, but no pixel needs it, so no ray is cast.
    let mut scene = preset("default");
    scene.effects.max_depth = 3;
    let mut m = Material::new("hidden-mirror", 0.1, 0.1, 0.1, 10.0);
    m.kr = 1.0;
    scene.materials.push(m);
    scene.objects.push(Object {
        name: None,
        shape: Shape::Sphere {
            center: Vec3::new(0.0, 1.0, 50.0),
            radius: 0.5,
        },
        material: scene.materials.len() - 1,
    });
    let f = render(&scene, 96, 72);
    assert_eq!(f.stats.rays.reflection, 0);
}
