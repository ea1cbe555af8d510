//! Small inputs that ask for large work stay within the limits (issue 28).
//!
//! The time and memory a hostile scene costs is measured with the release
//! binary (`/usr/bin/time -f "%e s %M KB" lightlab render ...`), not here:
//! these tests check the *counts* that bound them, which are exact and the
//! same on every machine.
//!
//! * Ray trees: `kr = kt = 1` at `max_depth = 64` casts at most
//!   `PIXEL_RAY_BUDGET` rays behind a pixel, in the renderer and in the
//!   probe (which says where the tree was cut); the presets never reach it.
//! * Lights: past the light cache, lights are evaluated in the shade pass,
//!   the image is byte-identical and the cache holds nothing per light.
//! * Objects: a scene of thousands of spheres is searched through a BVH,
//!   gives the same hits as the linear search, and says why it took the
//!   scalar path.
//! * Implicit surfaces: root finding per ray is bounded by the formula's
//!   cost.
//! * The command line: `--count`, `--threads`, `--size`, `--runs` and
//!   `--reference-samples` past their limits are refused with the limit's
//!   name, without a panic.

#[cfg(unix)]
use super::files::{assert_fails, lightlab};
use super::strategies::probe_problems;
use crate::util::{preset, presets, root};
use lightlab::io::parse_scene;
use lightlab::pixel::trace::PIXEL_RAY_BUDGET;
use lightlab::render::Renderer;
use lightlab::scene::Scene;
use lightlab::scene::limits::MAX_LIGHTS;

/// Six nested glass spheres that mirror and transmit everything
/// (`kr = kt = 1`), at the deepest recursion the format allows: without a
/// budget, about 2^64 rays per pixel.
pub(super) fn ray_tree_scene(shadows: bool) -> String {
    let mut s = format!(
        "[camera]\neye = [0.0, 0.0, 8.0]\ntarget = [0.0, 0.0, 0.0]\nup = [0.0, 1.0, 0.0]\n\
         fov_y = 40.0\n\n[effects]\nmax_depth = 64\nshadows = {shadows}\n\n\
         [materials.glass]\ncolor = [1.0, 1.0, 1.0]\nka = 0.1\nkd = 0.5\nks = 0.5\nn = 30.0\n\
         kr = 1.0\nkt = 1.0\nior = 1.5\n\n\
         [[lights]]\nambient = {{ color = [1.0, 1.0, 1.0], intensity = 0.3 }}\n\n\
         [[lights]]\npoint = {{ color = [1.0, 1.0, 1.0], intensity = 0.8, position = [3.0, 4.0, 2.0] }}\n"
    );
    for i in 0..6 {
        s.push_str(&format!(
            "\n[[objects]]\nsphere = {{ center = [0.0, 0.0, 0.0], radius = {}, material = \"glass\" }}\n",
            1.0 + 0.5 * f64::from(i)
        ));
    }
    s
}

fn load(text: &str, name: &str) -> Scene {
    match parse_scene(text, name) {
        Ok(l) => l.scene,
        Err(e) => panic!("{e}"),
    }
}

#[test]
fn a_tree_of_rays_that_never_dims_is_cut_by_the_ray_budget() {
    for shadows in [false, true] {
        let loaded = parse_scene(&ray_tree_scene(shadows), "tree.toml").expect("loads");
        // The loader says the material creates light.
        assert!(
            loaded
                .warnings
                .iter()
                .any(|w| w.message.contains("kr + kt = 2 is more than 1")),
            "{:#?}",
            loaded.warnings
        );
        let scene = loaded.scene;
        let mut r = Renderer::with_path(2, lightlab::render::RenderPath::Scalar);
        let frame = r.render(&scene, 64, 48);
        let rays = frame.stats.rays;
        let primary = rays.primary;
        // Every pixel of the picture's centre sees the glass, and each of
        // them reaches the budget.
        assert!(rays.budget_cut > 64 * 48 / 4, "{rays:?}");
        // The budget counts the secondary rays and their shadow rays.
        let behind = rays.reflection + rays.refraction + if shadows { rays.shadow } else { 0 };
        assert!(
            behind <= primary * u64::from(PIXEL_RAY_BUDGET) + if shadows { primary } else { 0 },
            "{rays:?}"
        );
        assert_eq!(frame.stats.non_finite, 0);
        // The probe walks the same tree and says where it was cut.
        let p = lightlab::probe::probe(&scene, 64, 48, 32, 24);
        let sec = p.secondary.expect("the centre pixel sees glass");
        assert!(sec.cut_by_budget);
        assert!(
            p.explain()
                .contains("the ray budget (32 rays behind one pixel)")
        );
        assert_eq!(probe_problems(&p), None);
        // The probe's sum is the pixel's.
        assert_eq!(p.display, frame.pixel(32, 24));
    }
}

#[test]
fn the_built_in_scenes_never_reach_the_ray_budget() {
    for (name, path) in presets() {
        let scene = crate::util::load(&path);
        let frame = lightlab::render::render(&scene, 160, 120);
        assert_eq!(frame.stats.rays.budget_cut, 0, "{name}");
    }
}

#[test]
fn past_the_light_cache_lights_are_evaluated_without_one_and_the_image_is_the_same() {
    // The most lights a scene may have, with shadows.
    let mut scene = preset("shadows");
    let point = scene
        .lights
        .iter()
        .find(|l| matches!(l.kind, lightlab::scene::LightKind::Point { .. }))
        .cloned()
        .expect("a point light");
    while scene.lights.len() < MAX_LIGHTS {
        let mut l = point.clone();
        l.intensity = 0.05;
        if let lightlab::scene::LightKind::Point { position, .. } = &mut l.kind {
            position.x += scene.lights.len() as f32 * 0.3 - 2.0;
        }
        scene.lights.push(l);
    }
    assert!(scene.problems().is_empty(), "{:?}", scene.problems());
    for path in [
        lightlab::render::RenderPath::Scalar,
        lightlab::render::RenderPath::Fast,
    ] {
        let mut cached = Renderer::with_path(2, path);
        let a = cached.render(&scene, 80, 60).rgba.clone();
        let mut streamed = Renderer::with_path(2, path);
        // Room for one light's factors only.
        streamed.set_light_cache_bytes(80 * 60 * 12);
        let frame = streamed.render(&scene, 80, 60);
        assert!(
            frame
                .stats
                .path
                .contains("lights evaluated in the shade pass"),
            "{}",
            frame.stats.path
        );
        assert_eq!(frame.rgba, a, "{path:?}");
        assert_eq!(frame.stats.non_finite, 0);
        // Nothing per light is kept: the G-buffer, the image and no factors.
        let bytes = streamed.cache_bytes();
        assert!(bytes <= 80 * 60 * (8 * 4 + 4) + 4096, "{bytes}");
        assert!(cached.cache_bytes() > bytes, "{}", cached.cache_bytes());
    }
}

/// `n` small spheres scattered over a floor (deterministic).
fn cloud(n: usize, shadows: bool) -> String {
    let mut s = format!(
        "[camera]\neye = [0.0, 1.5, 5.0]\ntarget = [0.0, 0.8, 0.0]\nup = [0.0, 1.0, 0.0]\n\
         fov_y = 40.0\n\n[effects]\nshadows = {shadows}\n\n\
         [materials.m]\ncolor = [1.0, 1.0, 1.0]\nka = 0.1\nkd = 0.5\nks = 0.5\nn = 30.0\n\n\
         [[lights]]\nambient = {{ color = [1.0, 1.0, 1.0], intensity = 0.2 }}\n\n\
         [[lights]]\npoint = {{ color = [1.0, 1.0, 1.0], intensity = 0.8, position = [3.0, 4.0, 2.0] }}\n\n\
         [[objects]]\nplane = {{ coefficients = [0.0, 1.0, 0.0, 0.0], material = \"m\" }}\n"
    );
    let mut x = 7u32;
    let mut next = move || {
        x ^= x << 13;
        x ^= x >> 17;
        x ^= x << 5;
        f64::from(x) / f64::from(u32::MAX)
    };
    for _ in 0..n {
        s.push_str(&format!(
            "\n[[objects]]\nsphere = {{ center = [{:.3}, {:.3}, {:.3}], radius = 0.05, material = \"m\" }}\n",
            next() * 6.0 - 3.0,
            next() * 2.0,
            next() * 4.0 - 3.0
        ));
    }
    s
}

#[test]
fn many_objects_are_searched_through_a_bvh_with_the_same_hits() {
    let scene = load(&cloud(3000, true), "cloud.toml");
    let view = lightlab::camera::View::new(&scene.camera, 64, 48);
    let mut hits = 0;
    for y in 0..48 {
        for x in 0..64 {
            let ray = view.ray(x, y);
            let linear = lightlab::geometry::intersect(&scene.objects, &ray);
            assert_eq!(scene.objects.intersect(&ray), linear, "pixel ({x}, {y})");
            hits += usize::from(linear.is_some_and(|h| h.object > 0));
        }
    }
    assert!(hits > 100, "{hits} rays hit a sphere");
    let frame = lightlab::render::render(&scene, 64, 48);
    assert!(frame.stats.path.contains("BVH"), "{}", frame.stats.path);
    assert_eq!(frame.stats.non_finite, 0);
    // Editing the list drops the hierarchy: the moved sphere is found.
    let mut moved = scene.clone();
    if let Some(o) = moved.objects.get_mut(1) {
        o.shape = lightlab::scene::Shape::Sphere {
            center: view.eye + view.forward * 2.0,
            radius: 0.5,
        };
    }
    let hit = moved.objects.intersect(&view.ray(32, 24)).expect("a hit");
    assert_eq!(hit.object, 1);
}

#[test]
fn implicit_root_finding_per_ray_is_bounded_by_the_formulas_cost() {
    use lightlab::geometry::implicit::{MAX_PIECES, RAY_WORK};
    let bounds = "bounds = [[-1.5, 0.0, -1.5], [1.5, 2.0, 1.5]]";
    let shape = |f: &str| {
        let text = format!(
            "[camera]\neye = [0.0, 2.6, 5.5]\ntarget = [0.0, 0.7, 0.0]\nup = [0.0, 1.0, 0.0]\n\
             fov_y = 40.0\n\n[materials.m]\ncolor = [1.0, 1.0, 1.0]\nka = 0.1\nkd = 0.5\nks = 0.5\n\
             n = 30.0\n\n[[lights]]\nambient = {{ color = [1.0, 1.0, 1.0], intensity = 0.3 }}\n\n\
             [[objects]]\nimplicit = {{ f = \"{f}\", {bounds}, material = \"m\" }}\n"
        );
        let scene = load(&text, "implicit.toml");
        match &scene.objects[0].shape {
            lightlab::scene::Shape::Implicit(i) => i.as_ref().clone(),
            other => panic!("{other:?}"),
        }
    };
    // A plane, one operation: the full allowance.
    assert_eq!(shape("y - 1").max_pieces(), RAY_WORK / 3);
    assert_eq!(shape("x").max_pieces(), MAX_PIECES);
    // A sphere: 12 cheap operations (variables and numbers count).
    assert_eq!(shape("x^2 + (y-1)^2 + z^2 - 1").max_pieces(), RAY_WORK / 12);
    // The dust of tiny blobs: 3 calls (16 each) and 13 cheap operations.
    let dust = shape("sin(1000*x)*sin(1000*y)*sin(1000*z) - 0.999");
    assert_eq!(dust.max_pieces(), RAY_WORK / 61);
    // A long formula keeps the floor of 64 pieces.
    let long: Vec<String> = (0..60).map(|i| format!("sin(x + {i})")).collect();
    assert_eq!(shape(&long.join(" + ")).max_pieces(), 64);
    // The dust renders, finite, and its probe is clean.
    let text = std::fs::read_to_string(root().join("assets/scenes/implicit.toml")).expect("read");
    let text = text.replace(
        "\"((x+1.1)^2 + (y-0.6)^2 + z^2 + 1 - 0.1225)^2 - 4*((x+1.1)^2 + z^2)\"",
        "\"sin(1000*x)*sin(1000*y)*sin(1000*z) - 0.999\"",
    );
    let scene = load(&text, "dust.toml");
    let frame = lightlab::render::render(&scene, 32, 24);
    assert_eq!(frame.stats.non_finite, 0);
    let p = lightlab::probe::probe(&scene, 32, 24, 10, 12);
    assert_eq!(probe_problems(&p), None);
}

#[cfg(unix)]
#[test]
fn command_line_counts_past_their_limits_are_refused() {
    let default = "assets/scenes/default.toml";
    let out = std::env::temp_dir().join(format!("lightlab-limits-{}.png", std::process::id()));
    let out = out.to_string_lossy().to_string();
    for (args, expect) in [
        (
            vec!["quiz", "export", "--count", "18446744073709551615"],
            "MAX_QUIZ_QUESTIONS",
        ),
        (
            vec!["quiz", "export", "--count", "1000000"],
            "give 1 to 1000 questions",
        ),
        (vec!["quiz", "--count", "0"], "MAX_QUIZ_QUESTIONS"),
        (
            vec!["render", default, "-o", &out, "--threads", "5000"],
            "MAX_THREADS",
        ),
        (
            vec!["render", default, "-o", &out, "--size", "16384x16384"],
            "MAX_IMAGE_SIDE",
        ),
        (
            vec!["render", default, "-o", &out, "--size", "8192x8192"],
            "MAX_IMAGE_PIXELS",
        ),
        (
            vec!["bench", "speed", "--size", "16384x16384"],
            "MAX_IMAGE_SIDE",
        ),
        (
            vec!["bench", "speed", "--runs", "100000000"],
            "MAX_BENCH_RUNS",
        ),
        (
            vec!["bench", "accuracy", "--reference-samples", "0"],
            "REFERENCE_SAMPLES",
        ),
        (
            vec!["bench", "accuracy", "--reference-samples", "3"],
            "REFERENCE_SAMPLES",
        ),
        (
            vec!["bench", "accuracy", "--reference-samples", "200"],
            "square number",
        ),
    ] {
        let r = lightlab(&args);
        assert_fails(&r, 2, expect);
    }
    let _ = std::fs::remove_file(&out);
}

#[cfg(unix)]
#[test]
fn a_png_handout_carrying_an_endless_tree_opens_and_probes_within_the_budget() {
    let dir = std::env::temp_dir().join(format!("lightlab-tree-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let png = dir.join("handout.png");
    lightlab::io::png_scene::write(&png, 2, 2, &[90u8; 16], &ray_tree_scene(true)).expect("write");
    let text = lightlab::io::png_scene::read(&png)
        .expect("readable")
        .expect("carries a scene");
    let scene = load(&text, "handout.png");
    let p = lightlab::probe::probe(&scene, 640, 480, 320, 240);
    assert!(p.secondary.is_some_and(|s| s.cut_by_budget));
    // The command line renders it too (a small size: a debug build).
    let out = dir.join("out.png");
    let scene_file = dir.join("tree.toml");
    std::fs::write(&scene_file, ray_tree_scene(true)).expect("write the scene");
    let r = lightlab(&[
        "render",
        &scene_file.to_string_lossy(),
        "-o",
        &out.to_string_lossy(),
        "--size",
        "64x48",
    ]);
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    assert!(r.stderr.contains("reached the ray budget"), "{}", r.stderr);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn overflowing_normals_and_lengths_reach_the_student_as_numbers() {
    let head = "[camera]\neye = [0.0, 0.0, 5.0]\ntarget = [0.0, 0.0, 0.0]\nup = [0.0, 1.0, 0.0]\n\
                fov_y = 40.0\n\n[normals]\nnormalize = NORMALIZE\n\n[materials.m]\n\
                color = [1.0, 1.0, 1.0]\nka = 0.1\nkd = 0.5\nks = 0.5\nn = 30.0\n\n\
                [[lights]]\npoint = { color = [1.0, 1.0, 1.0], intensity = 0.8, position = [3.0, 4.0, 2.0] }\n\n\
                [[objects]]\n";
    let cases = [
        // A steep gradient: |grad f| = 2e30 with the normalize mistake
        // made R = (inf, -inf, inf) and R.V = NaN.
        (
            "implicit = { f = \"1e30*(x^2 + y^2 + z^2 - 1)\", bounds = [[-1.5, -1.5, -1.5], [1.5, 1.5, 1.5]], material = \"m\" }",
            "kept only up to 1.0000e6",
        ),
        // A valid plane whose |(A, B, C)| overflows f32.
        (
            "plane = { coefficients = [0.0, 3e23, 1e23, 0.0], material = \"m\" }",
            "|(A, B, C)| = 3.1623e23",
        ),
        // A parametric surface whose cross products overflow f32.
        (
            "parametric = { x = \"1e30*u\", y = \"1e30*v\", z = \"0\", u = [-1.0, 1.0], v = [-1.0, 1.0], material = \"m\" }",
            "(length 1.0000e60)",
        ),
    ];
    for (object, expect) in cases {
        for normalize in ["false", "true"] {
            let text = head.replace("NORMALIZE", normalize) + object + "\n";
            let scene = load(&text, "overflow.toml");
            let frame = lightlab::render::render(&scene, 64, 48);
            assert_eq!(frame.stats.non_finite, 0, "{object}");
            let p = lightlab::probe::probe(&scene, 64, 48, 32, 24);
            assert!(p.hit, "{object}");
            assert_eq!(
                probe_problems(&p),
                None,
                "{object}, normalize = {normalize}"
            );
            let explained = p.explain();
            if normalize == "false" || !expect.starts_with("kept") {
                assert!(explained.contains(expect), "{expect:?} in\n{explained}");
            }
            assert_eq!(p.display, frame.pixel(32, 24), "{object}");
        }
    }
}
