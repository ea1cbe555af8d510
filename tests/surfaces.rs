//! Surfaces and their normals (issue 7): the formula parser, dual numbers
//! and intervals; meshes, implicit and parametric surfaces against the
//! analytic normals; poles, seams, winding, degenerate triangles; flat,
//! Gouraud and Phong shading; the normal derivation of the probe.

use crate::util::{preset, temp_path};
use glam::{DVec3, Vec3};
use lightlab::geometry::formula::{Dual, Formula, Interval, Number};
use lightlab::geometry::{Implicit, Mesh, MeshSource, Parametric, Ray};
use lightlab::io::parse_scene;
use lightlab::pixel::surface;
use lightlab::probe::{NormalDerivation, probe};
use lightlab::render::{Plan, Renderer};
use lightlab::scene::{NormalMethod, Object, Scene, ShadingMode, Shape};
use proptest::prelude::*;
use std::sync::Arc;

fn f(text: &str) -> Formula {
    Formula::parse(text, &["x", "y", "z"]).unwrap_or_else(|e| panic!("{text}: {e}"))
}

fn eval(text: &str, x: f64, y: f64, z: f64) -> f64 {
    f(text).eval(&[x, y, z])
}

/// The angle between two vectors, as atan2(|a x b|, a.b) (accurate for
/// small angles, where acos of the dot product is not).
fn angle_deg(a: DVec3, b: DVec3) -> f64 {
    let (a, b) = (a.normalize(), b.normalize());
    a.cross(b).length().atan2(a.dot(b)).to_degrees()
}

#[test]
fn the_parser_follows_the_usual_precedence() {
    assert_eq!(eval("2 + 3 * 4", 0.0, 0.0, 0.0), 14.0);
    assert_eq!(eval("(2 + 3) * 4", 0.0, 0.0, 0.0), 20.0);
    assert_eq!(eval("-2^2", 0.0, 0.0, 0.0), -4.0);
    assert_eq!(eval("2^3^2", 0.0, 0.0, 0.0), 512.0);
    assert_eq!(eval("2^-1", 0.0, 0.0, 0.0), 0.5);
    assert_eq!(eval("8 / 4 / 2", 0.0, 0.0, 0.0), 1.0);
    assert_eq!(eval("10 - 4 - 3", 0.0, 0.0, 0.0), 3.0);
    assert_eq!(
        eval("x^2 + y^2/4 + z^2 - 1", 1.0, 2.0, 3.0),
        1.0 + 1.0 + 9.0 - 1.0
    );
    assert_eq!(eval("min(x, y) + max(x, z)", 1.0, 2.0, 3.0), 4.0);
    assert_eq!(eval("abs(-x) + sqrt(y)", 1.5, 4.0, 0.0), 3.5);
    assert!((eval("sin(pi/2) + cos(0) + exp(0) + ln(e)", 0.0, 0.0, 0.0) - 4.0).abs() < 1e-15);
    assert_eq!(eval("1e-3 * 2.5E+2", 0.0, 0.0, 0.0), 0.25);
}

#[test]
fn parse_errors_name_the_position() {
    let cases = [
        ("x^^2", 2, "unexpected '^'"),
        ("x + foo(y)", 4, "unknown name \"foo\""),
        ("(x + 1", 6, "expected ')'"),
        ("2x", 1, "unexpected name \"x\""),
        ("x # 2", 2, "unexpected character '#'"),
        ("min(x)", 5, "expected ','"),
        ("", 0, "empty"),
        ("x +", 3, "ends too early"),
    ];
    for (text, pos, msg) in cases {
        let e = Formula::parse(text, &["x", "y", "z"]).expect_err(text);
        assert_eq!(e.position, pos, "{text}: {e}");
        assert!(e.message.contains(msg), "{text}: {}", e.message);
        assert!(!e.hint.is_empty());
    }
}

#[test]
fn a_formula_error_in_a_scene_points_into_the_formula() {
    let text = "[camera]\neye = [0.0, 0.0, 5.0]\ntarget = [0.0, 0.0, 0.0]\n\n[materials.m]\ncolor = [1.0, 1.0, 1.0]\nka = 0.1\nkd = 0.7\nks = 0.2\nn = 8.0\n\n[[objects]]\nimplicit = { f = \"x^2 + y^^2 - 1\", bounds = [[-2.0, -2.0, -2.0], [2.0, 2.0, 2.0]], material = \"m\" }\n";
    let e = parse_scene(text, "demo.toml").expect_err("a bad formula");
    let d = &e.diagnostics[0];
    // Line 13; the string's quote is at column 18, the second '^' is
    // character 9 of the formula: column 18 + 1 + 8 = 27.
    assert_eq!((d.line, d.col), (13, 27), "{d}");
    assert!(d.message.contains("character 9 of the formula"), "{d}");
    assert!(d.to_string().starts_with("demo.toml:13:27: error:"), "{d}");
}

#[test]
fn dual_numbers_give_exact_derivatives() {
    // d/dx of x^3 sin(x) / (1 + x^2) at x = 0.7, by hand:
    // (3x^2 sin x + x^3 cos x)(1 + x^2) - x^3 sin x * 2x, over (1 + x^2)^2.
    let x = 0.7f64;
    let g = f("x^3 * sin(x) / (1 + x^2)");
    let r: Dual<3> = g.eval(&[Dual::var(x, 0), Dual::var(0.0, 1), Dual::var(0.0, 2)]);
    let num = (3.0 * x * x * x.sin() + x.powi(3) * x.cos()) * (1.0 + x * x)
        - x.powi(3) * x.sin() * 2.0 * x;
    let expected = num / (1.0 + x * x).powi(2);
    assert!(
        (r.d[0] - expected).abs() < 1e-14,
        "{} vs {expected}",
        r.d[0]
    );
    assert_eq!(r.d[1], 0.0);
    // sqrt, exp, ln, cos, general power.
    let h = f("sqrt(x) + exp(y) + ln(z) + cos(x*y) + x^y");
    let (x, y, z) = (2.0f64, 0.5f64, 3.0f64);
    let r: Dual<3> = h.eval(&[Dual::var(x, 0), Dual::var(y, 1), Dual::var(z, 2)]);
    let dx = 0.5 / x.sqrt() - y * (x * y).sin() + y * x.powf(y - 1.0);
    let dy = y.exp() - x * (x * y).sin() + x.powf(y) * x.ln();
    let dz = 1.0 / z;
    for (a, b) in r.d.iter().zip([dx, dy, dz]) {
        assert!((a - b).abs() < 1e-13, "{a} vs {b}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    /// Interval arithmetic is sound: the value at any point of a box lies
    /// in the range computed for the box (which is what lets the
    /// intersector skip a piece of a ray safely).
    #[test]
    fn intervals_contain_every_value(
        which in 0usize..6,
        lo in prop::array::uniform3(-3.0f64..3.0),
        size in prop::array::uniform3(0.0f64..2.0),
        t in prop::array::uniform3(0.0f64..=1.0),
    ) {
        let formulas = [
            "((x+1.1)^2 + (y-0.6)^2 + z^2 + 1 - 0.1225)^2 - 4*((x+1.1)^2 + z^2)",
            "x^2 + y^2/4 + z^2 - 1",
            "sin(3*x) * cos(2*y) + z^3 - x*y*z",
            "sqrt(abs(x) + 1) - exp(-y^2) + tan(z/4)",
            "min(x^2 - 1, y^2 - z) + max(abs(z), x/ (2 + y^2))",
            "(x - y)^4 - 2^x + x^-2",
        ];
        let g = f(formulas[which]);
        let box_ = [0, 1, 2].map(|i| Interval::new(lo[i], lo[i] + size[i]));
        let range = g.eval(&box_);
        let p = [0, 1, 2].map(|i| lo[i] + size[i] * t[i]);
        let v = g.eval(&p);
        if v.is_finite() {
            let pad = 1e-9 * (1.0 + v.abs());
            prop_assert!(range.lo - pad <= v && v <= range.hi + pad,
                "{}: f{:?} = {v} outside [{}, {}]", formulas[which], p, range.lo, range.hi);
        }
    }
}

fn sphere_implicit(r: f64) -> Implicit {
    let text = format!("x^2 + y^2 + z^2 - {r:e}^2");
    let b = (1.5 * r) as f32;
    Implicit {
        f: f(&text),
        bounds: (Vec3::splat(-b), Vec3::splat(b)),
    }
}

#[test]
fn the_implicit_sphere_has_the_analytic_normal() {
    // The exact gradient of x^2 + y^2 + z^2 - r^2 is 2S, so N = S/r, to 1e-6
    // (at 1e-6 relative the f32 point's own rounding starts to show).
    let imp = sphere_implicit(1.0);
    for k in 0..200 {
        let a = f64::from(k) * 0.731;
        let b = f64::from(k) * 0.377;
        let s = DVec3::new(a.sin() * b.cos(), a.cos(), a.sin() * b.sin());
        let n = imp.gradient(s).grad.normalize();
        assert!((n - s).length() < 1e-6, "{s} -> {n}");
    }
    // And through a real ray hit, from the camera.
    let ray = Ray {
        origin: Vec3::new(0.3, 0.2, 5.0),
        dir: Vec3::new(-0.05, -0.03, -1.0).normalize(),
    };
    let hit = imp.intersect(&ray, f32::INFINITY).expect("the ray hits");
    let s = hit.point.as_dvec3();
    assert!(
        (s.length() - 1.0).abs() < 1e-6,
        "S on the sphere: |S| = {}",
        s.length()
    );
    assert!((hit.normal.as_dvec3() - s.normalize()).length() < 1e-6);
}

/// The quartic "superellipsoid" x^4 + y^4 + z^4 = R^4 at scale R: central
/// differences are not exact for it (unlike for a sphere, where f is
/// quadratic and any step gives the exact gradient).
fn quartic(scale: f64) -> Implicit {
    let text = format!("x^4 + y^4 + z^4 - {:e}", scale.powi(4));
    let b = (1.5 * scale) as f32;
    Implicit {
        f: f(&text),
        bounds: (Vec3::splat(-b), Vec3::splat(b)),
    }
}

/// A point of the quartic at scale R, in direction (a, b).
fn quartic_point(scale: f64, a: f64, b: f64) -> DVec3 {
    let d = DVec3::new(a.sin() * b.cos(), a.cos(), a.sin() * b.sin());
    let r4 = d.x.powi(4) + d.y.powi(4) + d.z.powi(4);
    d / r4.powf(0.25) * scale
}

#[test]
fn central_differences_are_within_a_hundredth_of_a_degree_at_every_scale() {
    // With the step relative to the surface's size, the error is the same
    // at every scale and below 0.01 degrees; a fixed absolute step fails at
    // one end or the other (too coarse for the tiny surface, drowned in
    // rounding for the huge one).
    let mut absolute_worst: Vec<f64> = Vec::new();
    for scale in [1e-3, 1.0, 1e3] {
        let imp = quartic(scale);
        let mut worst_abs = 0.0f64;
        for k in 0..50 {
            let s = quartic_point(scale, 0.3 + f64::from(k) * 0.11, f64::from(k) * 0.7);
            let exact = imp.gradient(s).grad;
            let central = imp.central_gradient(s, 1e-5).grad;
            let err = angle_deg(exact, central);
            assert!(err < 0.01, "scale {scale}: {err} degrees");
            // A fixed absolute step of 1e-4 (relative = 1e-4 / size).
            let abs = imp.central_gradient(s, 1e-4 / imp.scale()).grad;
            worst_abs = worst_abs.max(angle_deg(exact, abs));
        }
        absolute_worst.push(worst_abs);
    }
    assert!(
        absolute_worst.iter().any(|&e| e > 0.01),
        "a fixed absolute step should fail at some scale: {absolute_worst:?}"
    );
    // Too large and too small relative steps are visibly wrong.
    let q = quartic(1.0);
    let p = quartic_point(1.0, 0.9, 0.4);
    let exact = q.gradient(p).grad;
    let good = angle_deg(exact, q.central_gradient(p, 1e-5).grad);
    let large = angle_deg(exact, q.central_gradient(p, 0.2).grad);
    let tiny = angle_deg(exact, q.central_gradient(p, 1e-14).grad);
    assert!(large > 1.0, "step 0.2: {large} degrees");
    assert!(
        good < 0.001 && tiny > 10.0 * good,
        "good {good}, tiny {tiny}"
    );
}

/// A scene with one object and the default everything else.
fn one_object(shape: Shape) -> Scene {
    let mut scene = preset("default");
    scene.objects = vec![Object {
        name: None,
        shape,
        material: 0,
    }]
    .into();
    scene
}

/// The worst angle (degrees) between the shading normal and the analytic
/// sphere normal over a fan of rays at a unit sphere at the origin.
fn worst_normal_error(scene: &Scene) -> f64 {
    let eye = Vec3::new(0.0, 0.0, 5.0);
    let mut worst = 0.0f64;
    for i in 0..40 {
        for j in 0..40 {
            let target = Vec3::new(-0.6 + 0.03 * i as f32, -0.6 + 0.03 * j as f32, 0.0);
            let ray = Ray {
                origin: eye,
                dir: (target - eye).normalize(),
            };
            if let Some(sp) = surface::surface_at(scene, eye, &ray) {
                let exact = sp.point.as_dvec3().normalize();
                worst = worst.max(angle_deg(sp.normal.as_dvec3(), exact));
            }
        }
    }
    worst
}

#[test]
fn the_tessellated_sphere_converges_to_the_analytic_one() {
    let mut last = f64::INFINITY;
    for (slices, stacks) in [(8, 4), (16, 8), (32, 16), (64, 32), (128, 64)] {
        let mesh = Mesh::tessellated_sphere(Vec3::ZERO, 1.0, slices, stacks);
        let mut scene = one_object(Shape::Mesh(Arc::new(mesh)));
        scene.render.shading = ShadingMode::Phong;
        let phong = worst_normal_error(&scene);
        scene.render.shading = ShadingMode::Flat;
        let flat = worst_normal_error(&scene);
        assert!(phong < last, "{slices}x{stacks}: {phong} not below {last}");
        assert!(
            phong < flat,
            "{slices}x{stacks}: Phong {phong} vs flat {flat}"
        );
        last = phong;
    }
    assert!(last < 0.5, "128 x 64 is within half a degree: {last}");
}

#[test]
fn reversing_the_winding_flips_the_face_normal() {
    let v = vec![Vec3::ZERO, Vec3::X, Vec3::Y];
    let ccw = Mesh::new(MeshSource::Inline, v.clone(), &[[0, 1, 2]], false);
    let cw = Mesh::new(MeshSource::Inline, v, &[[0, 2, 1]], false);
    assert_eq!(ccw.face_normals[0], Vec3::Z);
    assert_eq!(cw.face_normals[0], -Vec3::Z);
    assert_eq!(ccw.face_cross[0], Vec3::Z); // |e1 x e2| = 2 x area = 1
    // The cube is wound counter-clockwise seen from outside: every face
    // normal points away from the centre.
    let cube = Mesh::cube(Vec3::new(1.0, 2.0, 3.0), 2.0);
    for (i, n) in cube.face_normals.iter().enumerate() {
        let [a, b, c] = cube.corners(i).expect("triangle");
        let centroid = (a + b + c) / 3.0 - Vec3::new(1.0, 2.0, 3.0);
        assert!(n.dot(centroid) > 0.0, "triangle {i} faces inwards");
    }
}

#[test]
fn the_flip_mistake_reverses_n_and_stops_face_forwarding() {
    let mut scene = preset("default");
    let eye = scene.camera.eye;
    let ray = lightlab::camera::View::new(&scene.camera, 640, 480).ray(320, 200);
    let right = surface::surface_at(&scene, eye, &ray).expect("the ball");
    scene.render.normals.flip = true;
    let wrong = surface::surface_at(&scene, eye, &ray).expect("the ball");
    assert_eq!(wrong.normal, -right.normal);
    assert!(
        wrong.normal.dot(wrong.view) < 0.0,
        "N now points away from the viewer"
    );
    // The picture changes: the lit side goes dark.
    let a = Renderer::new(2)
        .render(&preset("default"), 64, 48)
        .rgba
        .clone();
    let b = Renderer::new(2).render(&scene, 64, 48).rgba.clone();
    assert!(a != b, "the flipped normal changes the picture");
}

#[test]
fn the_unnormalized_mistake_keeps_the_raw_length() {
    // A sphere of radius 2: S - C has length 2, so N.L doubles.
    let mut scene = one_object(Shape::Sphere {
        center: Vec3::ZERO,
        radius: 2.0,
    });
    let eye = Vec3::new(0.0, 0.0, 6.0);
    let ray = Ray {
        origin: eye,
        dir: Vec3::new(0.1, 0.1, -1.0).normalize(),
    };
    let right = surface::surface_at(&scene, eye, &ray).expect("hit");
    scene.render.normals.normalize = false;
    let wrong = surface::surface_at(&scene, eye, &ray).expect("hit");
    assert!((wrong.normal.length() - 2.0).abs() < 1e-6);
    assert!((wrong.normal / 2.0 - right.normal).length() < 1e-6);
    let p = probe(&scene, 64, 48, 32, 24);
    assert!(p.color.iter().all(|c| c.is_finite()));
}

#[test]
fn degenerate_triangles_are_skipped_with_a_warning_naming_them() {
    let text = "[camera]\neye = [0.0, 0.0, 5.0]\ntarget = [0.0, 0.0, 0.0]\n\n[materials.m]\ncolor = [1.0, 1.0, 1.0]\nka = 0.1\nkd = 0.7\nks = 0.2\nn = 8.0\n\n[[objects]]\nmesh = { vertices = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [2.0, 0.0, 0.0]], triangles = [[0, 1, 2], [0, 1, 3], [2, 2, 1]], material = \"m\" }\n";
    let loaded = parse_scene(text, "demo.toml").expect("loads with warnings");
    let w: Vec<String> = loaded.warnings.iter().map(ToString::to_string).collect();
    assert_eq!(w.len(), 2, "{w:?}");
    assert!(w[0].contains("triangle 1 is degenerate"), "{}", w[0]);
    assert!(w[1].contains("triangle 2 is degenerate"), "{}", w[1]);
    assert!(w[0].starts_with("demo.toml:13:"), "{}", w[0]);
    let Shape::Mesh(m) = &loaded.scene.objects[0].shape else {
        panic!("a mesh");
    };
    assert_eq!(m.triangles.len(), 1);
    assert_eq!(m.degenerate, vec![1, 2]);
    // Only degenerate triangles: an error, not an empty object.
    let bad = text.replace("[[0, 1, 2], [0, 1, 3], [2, 2, 1]]", "[[0, 1, 3]]");
    let e = parse_scene(&bad, "demo.toml").expect_err("no usable triangle");
    assert!(e.to_string().contains("no usable triangle"), "{e}");
    // An index out of range is an error at that index.
    let bad = text.replace("[[0, 1, 2], [0, 1, 3], [2, 2, 1]]", "[[0, 1, 9]]");
    let e = parse_scene(&bad, "demo.toml").expect_err("vertex 9");
    assert!(
        e.to_string()
            .contains("names vertex 9, but there are 4 vertices"),
        "{e}"
    );
}

fn parametric_sphere(res: [u32; 2]) -> Parametric {
    let p = |s: &str| Formula::parse(s, &["u", "v"]).unwrap_or_else(|e| panic!("{s}: {e}"));
    Parametric::new(
        p("sin(v)*cos(u)"),
        p("cos(v)"),
        p("sin(v)*sin(u)"),
        [0.0, std::f64::consts::TAU],
        [0.0, std::f64::consts::PI],
        res,
    )
}

#[test]
fn the_parametric_sphere_has_exact_normals_poles_and_seams() {
    let s = parametric_sphere([16, 8]);
    for i in 0..=20 {
        for j in 0..=20 {
            let u = std::f64::consts::TAU * f64::from(i) / 20.0;
            let v = std::f64::consts::PI * f64::from(j) / 20.0;
            let t = s.tangents(u, v);
            assert!(t.normal.is_finite(), "({u}, {v})");
            // Outward everywhere, up to the domain's ends.
            let radial = t.point.normalize();
            assert!(
                (t.normal - radial).length() < 1e-6,
                "({u}, {v}): {} vs {radial}",
                t.normal
            );
        }
    }
    // The poles: dP/du vanishes, the limit is +-y whatever u.
    for u in [0.0, 1.0, 4.0, std::f64::consts::TAU] {
        let north = s.tangents(u, 0.0);
        assert!(north.degenerate);
        assert!(
            (north.normal - DVec3::Y).length() < 1e-6,
            "{}",
            north.normal
        );
        let south = s.tangents(u, std::f64::consts::PI);
        assert!(
            (south.normal + DVec3::Y).length() < 1e-6,
            "{}",
            south.normal
        );
    }
    // The seam: u = 0 and u = 2 pi give the same point and normal.
    let a = s.tangents(0.0, 1.0);
    let b = s.tangents(std::f64::consts::TAU, 1.0);
    assert!((a.point - b.point).length() < 1e-12);
    assert!((a.normal - b.normal).length() < 1e-12);
    // Every vertex normal of the tessellation is finite and unit.
    let vn = s.mesh.vertex_normals.as_ref().expect("vertex normals");
    assert!(
        vn.iter()
            .all(|n| n.is_finite() && (n.length() - 1.0).abs() < 1e-5)
    );
    // The degenerate triangles at the poles are dropped: 16 x 8 quads make
    // 256 triangles, 16 at each pole collapse.
    assert_eq!(s.mesh.triangles.len(), 256 - 32);
    // Every face normal agrees with dP/du x dP/dv (the winding is right).
    for (i, n) in s.mesh.face_normals.iter().enumerate() {
        let [a, b, c] = s.mesh.corners(i).expect("triangle");
        let centroid = ((a + b + c) / 3.0).normalize();
        assert!(n.dot(centroid) > 0.9, "triangle {i}");
    }
    // Central differences agree with the exact tangents.
    let (du, dv) = s.central_tangents(1.0, 1.0, 1e-5);
    let t = s.tangents(1.0, 1.0);
    assert!((du - t.du).length() < 1e-7 && (dv - t.dv).length() < 1e-7);
}

#[test]
fn gouraud_loses_the_highlight_of_a_coarse_sphere() {
    // The coarse preset's highlight falls between vertices: Gouraud's
    // brightest pixel on the ball is well below Phong's.
    let mut scene = preset("mesh-coarse");
    let brightest = |scene: &Scene| {
        let f = Renderer::new(2).render(scene, 160, 120).clone();
        let mut best = 0u8;
        for y in 0..120 {
            for x in 0..160 {
                let p = probe_ids(scene, &f, x, y);
                if p {
                    best = best.max(f.pixel(x, y)[1]);
                }
            }
        }
        best
    };
    scene.render.shading = ShadingMode::Phong;
    let phong = brightest(&scene);
    scene.render.shading = ShadingMode::Gouraud;
    let gouraud = brightest(&scene);
    assert!(
        f32::from(phong) > f32::from(gouraud) * 1.3,
        "Phong highlight {phong}, Gouraud {gouraud}"
    );
    assert!(Plan::for_scene(&scene).gouraud);
}

/// Whether pixel (x, y) shows object 0 (the ball).
fn probe_ids(scene: &Scene, f: &lightlab::render::Frame, x: u32, y: u32) -> bool {
    let view = lightlab::camera::View::new(&scene.camera, f.width, f.height);
    lightlab::geometry::intersect(&scene.objects, &view.ray(x, y)).is_some_and(|h| h.object == 0)
}

#[test]
fn every_surface_preset_is_finite_in_every_mode_and_mistake() {
    for name in [
        "mesh-coarse",
        "mesh-fine",
        "implicit",
        "parametric",
        "surfaces",
    ] {
        let base = preset(name);
        for mode in ShadingMode::ALL {
            for (normalize, flip, method, step) in [
                (true, false, NormalMethod::Exact, 1e-4),
                (false, false, NormalMethod::Exact, 1e-4),
                (true, true, NormalMethod::Exact, 1e-4),
                (true, false, NormalMethod::Central, 0.3),
                (true, false, NormalMethod::Central, 1e-15),
            ] {
                let mut scene = base.clone();
                scene.render.shading = mode;
                scene.render.normals.normalize = normalize;
                scene.render.normals.flip = flip;
                scene.render.normals.method = method;
                scene.render.normals.step = step;
                scene.effects.shadows = true;
                let f = Renderer::new(2).render(&scene, 48, 36).clone();
                assert_eq!(
                    f.stats.non_finite, 0,
                    "{name} {mode:?} {normalize} {flip} {method:?}"
                );
            }
        }
    }
}

#[test]
fn the_probe_derives_the_normal_for_every_kind() {
    let scene = preset("surfaces");
    let (w, h) = (640u32, 480u32);
    let view = lightlab::camera::View::new(&scene.camera, w, h);
    let mut seen = std::collections::BTreeSet::new();
    for y in (0..h).step_by(7) {
        for x in (0..w).step_by(7) {
            let Some(hit) = lightlab::geometry::intersect(&scene.objects, &view.ray(x, y)) else {
                continue;
            };
            let p = probe(&scene, w, h, x, y);
            let d = p.normal_derivation.as_ref().expect("a derivation");
            let kind = match d {
                NormalDerivation::Sphere {
                    s_minus_c,
                    radius,
                    normal,
                    ..
                } => {
                    let n = Vec3::from(*s_minus_c) / *radius;
                    assert!((n - Vec3::from(*normal)).length() < 1e-5);
                    "sphere"
                }
                NormalDerivation::Plane { abc, normal, .. } => {
                    assert_eq!(Vec3::from(*normal), Vec3::from(*abc).normalize());
                    "plane"
                }
                NormalDerivation::Triangle {
                    edge1,
                    edge2,
                    cross,
                    face_normal,
                    ..
                } => {
                    let c = Vec3::from(*edge1).cross(Vec3::from(*edge2));
                    let cross = &glam::DVec3::from(*cross).as_vec3();
                    assert!((c - *cross).length() < 1e-5);
                    assert!((c.normalize() - Vec3::from(*face_normal)).length() < 1e-5);
                    if hit.object == 5 {
                        // The inline triangle, by hand: e1 = (1.6, 0, 0),
                        // e2 = (0.8, 1.4, 0), e1 x e2 = (0, 0, 2.24).
                        assert!((*cross - Vec3::new(0.0, 0.0, 2.24)).length() < 1e-5);
                    }
                    "mesh"
                }
                NormalDerivation::Implicit {
                    gradient,
                    normal,
                    central_error_degrees,
                    ..
                } => {
                    let g = DVec3::from_array(*gradient);
                    assert!((g.normalize() - DVec3::from_array(*normal)).length() < 1e-6);
                    assert!(
                        *central_error_degrees < 0.01,
                        "{central_error_degrees} at ({x}, {y}): {d:?}"
                    );
                    "implicit"
                }
                NormalDerivation::Parametric {
                    du,
                    dv,
                    cross,
                    normal,
                    ..
                } => {
                    let c = DVec3::from_array(*du).cross(DVec3::from_array(*dv));
                    assert!((c - DVec3::from_array(*cross)).length() < 1e-9);
                    assert!((c.normalize() - DVec3::from_array(*normal)).length() < 1e-6);
                    "parametric"
                }
            };
            assert_eq!(p.kind, Some(kind));
            seen.insert(kind);
        }
    }
    assert_eq!(seen.len(), 5, "{seen:?}");
}

#[test]
fn probe_json_has_the_normal_derivation() {
    let scene = preset("mesh-coarse");
    let p = probe(&scene, 640, 480, 320, 200);
    let v = serde_json::to_value(&p).expect("json");
    assert_eq!(v["normal_derivation"]["kind"], "triangle");
    assert!(v["normal_derivation"]["cross"].is_array());
    assert_eq!(v["normal_derivation"]["shading"], "gouraud");
    assert_eq!(v["gouraud"]["corners"].as_array().map(Vec::len), Some(3));
    let text = p.explain();
    assert!(text.contains("(V1 - V0) x (V2 - V0)"), "{text}");
}

#[test]
fn an_obj_file_next_to_the_scene_is_loaded() {
    let dir = temp_path("obj", "dir");
    std::fs::create_dir_all(&dir).expect("dir");
    std::fs::write(
        dir.join("tri.obj"),
        "# a quad as a polygon\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n",
    )
    .expect("obj");
    let scene_text = "[camera]\neye = [0.5, 0.5, 3.0]\ntarget = [0.5, 0.5, 0.0]\n\n[materials.m]\ncolor = [1.0, 1.0, 1.0]\nka = 0.1\nkd = 0.7\nks = 0.2\nn = 8.0\n\n[[lights]]\npoint = { color = [1.0, 1.0, 1.0], intensity = 1.0, position = [0.0, 0.0, 3.0] }\n\n[[objects]]\nmesh = { obj = \"tri.obj\", material = \"m\" }\n";
    std::fs::write(dir.join("scene.toml"), scene_text).expect("scene");
    let loaded = lightlab::io::load_scene(&dir.join("scene.toml")).expect("loads");
    let Shape::Mesh(m) = &loaded.scene.objects[0].shape else {
        panic!("a mesh");
    };
    assert_eq!(m.vertices.len(), 4);
    assert_eq!(m.triangles.len(), 2, "the quad is split into two triangles");
    assert!(m.face_normals.iter().all(|n| *n == Vec3::Z));
    // It renders, and the saved scene names the file so it loads again.
    let f = Renderer::new(2).render(&loaded.scene, 32, 32).clone();
    assert!(f.pixel(16, 16)[0] > 30, "the quad is lit");
    let toml = lightlab::io::scene_to_toml(&loaded.scene);
    std::fs::write(dir.join("saved.toml"), &toml).expect("saved");
    assert!(
        lightlab::io::load_scene(&dir.join("saved.toml")).is_ok(),
        "{toml}"
    );
    // A missing file is an error at the obj key, with a hint.
    std::fs::write(
        dir.join("bad.toml"),
        scene_text.replace("tri.obj", "nope.obj"),
    )
    .expect("bad");
    let e = lightlab::io::load_scene(&dir.join("bad.toml")).expect_err("missing obj");
    let msg = e.to_string();
    assert!(msg.contains(":16:") && msg.contains("nope.obj"), "{msg}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_camera_inside_an_implicit_surface_sees_its_inside() {
    let imp = sphere_implicit(2.0);
    let ray = Ray {
        origin: Vec3::new(0.1, 0.2, 0.3),
        dir: Vec3::new(0.3, -0.2, 1.0).normalize(),
    };
    let hit = imp.intersect(&ray, f32::INFINITY).expect("the far wall");
    assert!((hit.point.length() - 2.0).abs() < 1e-5);
    // A ray that misses the box, and one that grazes the box's edge.
    let miss = Ray {
        origin: Vec3::new(10.0, 10.0, 10.0),
        dir: Vec3::X,
    };
    assert!(imp.intersect(&miss, f32::INFINITY).is_none());
    let mut scene = one_object(Shape::Implicit(Arc::new(sphere_implicit(2.0))));
    scene.camera.eye = Vec3::new(0.1, 0.2, 0.3);
    scene.camera.target = Vec3::new(0.1, 0.2, -1.0);
    let f = Renderer::new(2).render(&scene, 32, 24).clone();
    assert_eq!(f.stats.non_finite, 0);
    assert_eq!(f.stats.hit_pixels, 32 * 24, "every ray meets the inside");
}

#[test]
fn every_formula_helper_evaluates_on_all_number_types() {
    // The same formula gives the same value as f64, dual and degenerate
    // interval.
    let g = f("sqrt(x^2 + 1) * sin(y) - exp(z) / (2 + abs(x)) + min(x, y) ^ 2");
    let (x, y, z) = (0.3, -1.2, 0.4);
    let a: f64 = g.eval(&[x, y, z]);
    let b: Dual<3> = g.eval(&[Dual::var(x, 0), Dual::var(y, 1), Dual::var(z, 2)]);
    let c: Interval = g.eval(&[
        Interval::constant(x),
        Interval::constant(y),
        Interval::constant(z),
    ]);
    assert!((a - b.v).abs() < 1e-15);
    assert!(c.lo <= a + 1e-12 && a - 1e-12 <= c.hi);
}

#[test]
fn implicit_surfaces_render_the_same_at_tiny_and_huge_scales() {
    // The same ellipsoid scene scaled by 1e-3 and 1e3: the same pixels hit
    // (up to a few silhouette pixels), nothing non-finite.
    let hits = |s: f32| {
        let text = format!("x^2 + (y/2)^2 + z^2 - {:e}^2", f64::from(s));
        let imp = Implicit {
            f: f(&text),
            bounds: (Vec3::splat(-2.5 * s), Vec3::splat(2.5 * s)),
        };
        let mut scene = one_object(Shape::Implicit(Arc::new(imp)));
        scene.camera.eye = Vec3::new(0.0, 0.5, 6.0) * s;
        scene.camera.target = Vec3::ZERO;
        if let lightlab::scene::LightKind::Point { position, .. } = &mut scene.lights[2].kind {
            *position *= s;
        }
        let f = Renderer::new(2).render(&scene, 64, 48).clone();
        assert_eq!(f.stats.non_finite, 0, "scale {s}");
        (f.stats.hit_pixels, f.rgba)
    };
    let (h1, img1) = hits(1.0);
    for s in [1e-3, 1e3] {
        let (h, img) = hits(s);
        assert!(h.abs_diff(h1) <= 4, "scale {s}: {h} hit pixels vs {h1}");
        let off = img
            .chunks(4)
            .zip(img1.chunks(4))
            .filter(|(a, b)| a.iter().zip(b.iter()).any(|(x, y)| x.abs_diff(*y) > 2))
            .count();
        assert!(off <= 8, "scale {s}: {off} pixels differ");
    }
}

#[test]
fn bad_surface_entries_are_reported_where_they_are() {
    let head = "[camera]\neye = [0.0, 0.0, 5.0]\ntarget = [0.0, 0.0, 0.0]\n\n[materials.m]\ncolor = [1.0, 1.0, 1.0]\nka = 0.1\nkd = 0.7\nks = 0.2\nn = 8.0\n\n[[objects]]\n";
    let cases = [
        (
            "implicit = { f = \"x^2 + y^2 + z^2 - 1\", bounds = [[1.0, -1.0, -1.0], [-1.0, 1.0, 1.0]], material = \"m\" }",
            "every min below its max",
            "[[1.0, -1.0",
        ),
        (
            "parametric = { x = \"u\", y = \"v\", z = \"w\", u = [0.0, 1.0], v = [0.0, 1.0], material = \"m\" }",
            "unknown name \"w\"",
            "w\", u",
        ),
        (
            "parametric = { x = \"u\", y = \"v\", z = \"0\", u = [1.0, 0.0], v = [0.0, 1.0], material = \"m\" }",
            "is not a range",
            "[1.0, 0.0]",
        ),
        (
            "tessellated_sphere = { center = [0.0, 0.0, 0.0], radius = 1.0, slices = 2, stacks = 8, material = \"m\" }",
            "slices = 2 is out of range",
            "2, stacks",
        ),
        (
            "mesh = { vertices = [[0.0, 0.0, 0.0]], material = \"m\" }",
            "either vertices and triangles, or obj",
            "{ vertices",
        ),
        (
            "cube = { center = [0.0, 0.0, 0.0], size = -1.0, material = \"m\" }",
            "size",
            "-1.0",
        ),
    ];
    for (entry, needle, at) in cases {
        // The column of the first character of `at` in the entry's line.
        let col = entry.find(at).expect("marker in the entry") + 1;
        let text = format!("{head}{entry}\n");
        let e = parse_scene(&text, "t.toml").expect_err(entry);
        let d = &e.diagnostics[0];
        assert!(d.message.contains(needle), "{entry}: {d}");
        assert_eq!((d.line, d.col), (13, col), "{entry}: {d}");
        assert!(!d.hint.is_empty());
    }
}

#[test]
fn the_obj_preset_is_a_closed_solid_wound_outwards() {
    let scene = preset("obj-mesh");
    let Shape::Mesh(m) = &scene.objects[0].shape else {
        panic!("a mesh");
    };
    assert_eq!((m.vertices.len(), m.triangles.len()), (12, 20));
    let centre = Vec3::new(0.0, 1.0, 0.0);
    for (i, n) in m.face_normals.iter().enumerate() {
        let [a, b, c] = m.corners(i).expect("triangle");
        assert!(
            n.dot((a + b + c) / 3.0 - centre) > 0.0,
            "face {i} is wound inwards"
        );
    }
    // A closed mesh: every edge is shared by exactly two triangles, once
    // in each direction (consistent winding).
    let mut edges = std::collections::BTreeMap::new();
    for t in &m.triangles {
        for k in 0..3 {
            *edges.entry((t[k], t[(k + 1) % 3])).or_insert(0) += 1;
        }
    }
    for (&(a, b), &count) in &edges {
        assert_eq!(count, 1, "edge {a}-{b} twice in one direction");
        assert_eq!(edges.get(&(b, a)), Some(&1), "edge {a}-{b} has no twin");
    }
}

#[test]
fn the_reviewed_hard_cases_of_implicit_surfaces() {
    // A unit sphere in a box 2000 wide is still found.
    let big = Implicit {
        f: f("x^2 + y^2 + z^2 - 1"),
        bounds: (Vec3::splat(-1000.0), Vec3::splat(1000.0)),
    };
    let ray = Ray {
        origin: Vec3::new(0.0, 0.0, 5.0),
        dir: Vec3::new(0.01, 0.02, -1.0).normalize(),
    };
    let hit = big
        .intersect(&ray, f32::INFINITY)
        .expect("the small sphere");
    assert!((hit.point.length() - 1.0).abs() < 1e-5);
    // A pole is not a surface: 1/x changes sign at x = 0 but is never 0.
    let pole = Implicit {
        f: f("1/x"),
        bounds: (Vec3::splat(-2.0), Vec3::splat(2.0)),
    };
    let across = Ray {
        origin: Vec3::new(5.0, 0.1, 0.2),
        dir: -Vec3::X,
    };
    assert!(pole.intersect(&across, f32::INFINITY).is_none());
    let tan = Implicit {
        f: f("tan(x) - 100"),
        bounds: (Vec3::splat(-1.0), Vec3::new(2.0, 1.0, 1.0)),
    };
    // tan(x) = 100 at x = 1.5608; the pole at pi/2 = 1.5708 is rejected.
    let h = tan.intersect(&across, f32::INFINITY).expect("the root");
    assert!(
        (f64::from(h.point.x) - 100f64.atan()).abs() < 1e-5,
        "{}",
        h.point.x
    );
    // A large whole exponent on a negative base: both sheets of x^66 = 0.5.
    let even = Implicit {
        f: f("x^66 - 0.5"),
        bounds: (Vec3::splat(-2.0), Vec3::new(0.5, 2.0, 2.0)),
    };
    let h = even
        .intersect(&across, f32::INFINITY)
        .expect("the sheet at x < 0");
    assert!((f64::from(h.point.x) + 0.5f64.powf(1.0 / 66.0)).abs() < 1e-5);
    let g = even.gradient(h.point.as_dvec3());
    assert!(g.grad.is_finite() && g.grad.x < 0.0);
}

#[test]
fn pathological_formulas_get_messages_not_crashes() {
    for n in [1000, 100_000] {
        for text in [
            "(".repeat(n) + "x" + &")".repeat(n),
            "-".repeat(n) + "x",
            "x^".repeat(n) + "x",
        ] {
            let e = Formula::parse(&text, &["x", "y", "z"]).expect_err("too deep");
            // Too deep, or (before that is even looked at) too long.
            let expect = if n == 1000 {
                "nested"
            } else {
                "docs/limits.md"
            };
            assert!(e.message.contains(expect), "{}", e.message);
        }
    }
    let e = Formula::parse("1e400 * x", &["x"]).expect_err("not finite");
    assert_eq!(e.position, 0);
    assert!(e.message.contains("not a finite number"), "{}", e.message);
}

#[test]
fn load_warnings_for_surfaces_that_cannot_be_seen() {
    let head = "[camera]\neye = [0.0, 0.0, 5.0]\ntarget = [0.0, 0.0, 0.0]\n\n[materials.m]\ncolor = [1.0, 1.0, 1.0]\nka = 0.1\nkd = 0.7\nks = 0.2\nn = 8.0\n\n[[objects]]\n";
    // A box that misses the surface.
    let text = format!(
        "{head}implicit = {{ f = \"x^2 + y^2 + z^2 - 1\", bounds = [[3.0, 3.0, 3.0], [4.0, 4.0, 4.0]], material = \"m\" }}\n"
    );
    let l = parse_scene(&text, "t.toml").expect("loads");
    assert!(
        l.warnings
            .iter()
            .any(|w| w.message.contains("does not change sign")),
        "{:?}",
        l.warnings
    );
    // P(u, v) infinite along an edge of the domain: those triangles go, with
    // a warning; no triangle is stretched to a stand-in point.
    let text = format!(
        "{head}parametric = {{ x = \"u\", y = \"1/v\", z = \"0\", u = [0.0, 1.0], v = [0.0, 1.0], resolution = [4, 4], material = \"m\" }}\n"
    );
    let l = parse_scene(&text, "t.toml").expect("loads");
    assert!(
        l.warnings
            .iter()
            .any(|w| w.message.contains("not finite at 5 grid points")),
        "{:?}",
        l.warnings
    );
    let Shape::Parametric(p) = &l.scene.objects[0].shape else {
        panic!("parametric");
    };
    assert_eq!(
        p.mesh.triangles.len(),
        4 * 3 * 2,
        "the v = 0 row is dropped"
    );
    assert!(
        p.mesh
            .triangles
            .iter()
            .flatten()
            .all(|&k| p.mesh.vertices[k as usize].is_finite())
    );
    // A bad triangle index is one error, with no extra warning.
    let text = format!(
        "{head}mesh = {{ vertices = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], triangles = [[0, 1, 2], [0, 1, 5]], material = \"m\" }}\n"
    );
    let e = parse_scene(&text, "t.toml").expect_err("index 5");
    assert_eq!(e.diagnostics.len(), 1, "{e}");
}

#[test]
fn obj_files_with_non_finite_vertices_are_rejected() {
    let e =
        lightlab::io::obj::parse_obj("v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n").expect_err("nan");
    assert!(
        e.to_string().contains("vertex 1 (v line 2) is not finite"),
        "{e}"
    );
}

#[test]
fn the_probe_finds_u_v_at_s_even_next_to_a_pole() {
    // Points of the parametric sphere near its north pole and elsewhere:
    // P(u, v) reported by the probe is S itself (to the tessellation's
    // distance from the exact surface).
    let scene = preset("parametric");
    let (w, h) = (640u32, 480u32);
    let view = lightlab::camera::View::new(&scene.camera, w, h);
    let mut checked = 0;
    for y in (100..330).step_by(9) {
        for x in (60..330).step_by(9) {
            match lightlab::geometry::intersect(&scene.objects, &view.ray(x, y)) {
                Some(hit) if hit.object == 0 => {}
                _ => continue,
            }
            let p = probe(&scene, w, h, x, y);
            let Some(NormalDerivation::Parametric { point, .. }) = &p.normal_derivation else {
                panic!("a parametric derivation");
            };
            let s = Vec3::from(p.point.expect("S")).as_dvec3();
            // The 32 x 16 tessellation lies within about 0.02 of the unit sphere.
            let d = (DVec3::from_array(*point) - s).length();
            assert!(d < 0.03, "({x}, {y}): P(u, v) is {d} from S");
            checked += 1;
        }
    }
    assert!(checked > 100, "{checked} points");
}

#[test]
fn projection_onto_the_parametric_sphere_is_exact_near_the_pole() {
    let s = parametric_sphere([16, 8]);
    // A point at longitude 0.785, 3 degrees from the north pole, and a
    // guess with the wrong longitude (what interpolation gives there).
    let (u, v) = (0.785f64, 3f64.to_radians());
    let target = s.point(u, v);
    let [pu, pv] = s.project(target, [0.397, 0.02]);
    assert!((s.point(pu, pv) - target).length() < 1e-9, "({pu}, {pv})");
    assert!(
        (pu - u).abs() < 1e-6 && (pv - v).abs() < 1e-6,
        "({pu}, {pv})"
    );
}
