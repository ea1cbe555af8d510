//! What accuracy costs in time: the error side (timings are never asserted).

use crate::util::{preset, temp_path};
use lightlab::accuracy::{self, Setting, error, measure};
use lightlab::render::{Renderer, reference, supersample};

#[test]
fn the_reference_compared_with_itself_has_zero_error() {
    let scene = preset("default");
    let r = reference::render_linear(&scene, 48, 36, 16);
    let e = error(&r, &r, scene.render.transfer);
    assert_eq!(e.rmse, 0.0);
    assert_eq!(e.max_error, 0.0);
    assert_eq!(e.pct_off, 0.0);
    assert!(e.psnr.is_infinite());
}

#[test]
fn error_decreases_as_samples_grow() {
    for name in ["default", "shiny", "shadows"] {
        let scene = preset(name);
        let (w, h) = (64, 48);
        let reference = reference::render_linear(&scene, w, h, 256);
        let rmse: Vec<f64> = [1, 4, 16, 64]
            .iter()
            .map(|&n| {
                error(
                    &supersample::render_linear(&scene, w, h, n).0,
                    &reference,
                    scene.render.transfer,
                )
                .rmse
            })
            .collect();
        for pair in rmse.windows(2) {
            // Within noise: each step at most 10% worse, and overall much better.
            assert!(pair[1] <= pair[0] * 1.1, "{name}: {rmse:?}");
        }
        assert!(rmse[3] < rmse[0] * 0.3, "{name}: {rmse:?}");
    }
}

#[test]
fn one_sample_supersampling_equals_the_renderer() {
    // One sample per pixel is the pixel centre: the same bytes as the renderer.
    for name in ["default", "mirror", "glass", "shadows"] {
        let scene = preset(name);
        let (w, h) = (80, 60);
        let (lin, _) = supersample::render_linear(&scene, w, h, 1);
        let frame = lightlab::render::render(&scene, w, h);
        for (i, c) in lin.iter().enumerate() {
            let b = lightlab::color::to_rgb8(*c, scene.render.transfer);
            assert_eq!(
                b,
                frame.pixel(i as u32 % w, i as u32 / w),
                "{name} pixel {i}"
            );
        }
    }
}

#[test]
fn the_f64_path_agrees_with_the_f32_renderer_within_a_code() {
    for (name, _) in crate::util::presets() {
        let scene = preset(&name);
        if lightlab::render::Plan::for_scene(&scene).gouraud {
            // The reference is the smooth surface Gouraud shading only
            // approximates (`gouraud_differs_from_the_smooth_reference`).
            continue;
        }
        let (w, h) = (96, 72);
        let r64 = reference::render_linear(&scene, w, h, 1);
        let frame = lightlab::render::render(&scene, w, h);
        let mut worst = 0u8;
        let mut off = 0;
        for (i, c) in r64.iter().enumerate() {
            let b = lightlab::color::to_rgb8(*c, scene.render.transfer);
            let f = frame.pixel(i as u32 % w, i as u32 / w);
            let d = b
                .iter()
                .zip(f)
                .map(|(x, y)| x.abs_diff(y))
                .max()
                .unwrap_or(0);
            worst = worst.max(d);
            off += usize::from(d > 1);
        }
        // Silhouette pixels may fall on either side of an edge in f32 and
        // f64; everywhere else the two paths agree within one code.
        assert!(
            off * 200 <= r64.len(),
            "{name}: {off} pixels differ by more than 1 (worst {worst})"
        );
    }
}

#[test]
fn measurement_rows_and_json_schema_are_stable() {
    let scene = preset("mirror");
    let mut calls = 0;
    let (rep, refs) = measure(
        &scene,
        32,
        24,
        accuracy::KNOBS,
        2,
        16,
        &mut |done, total| {
            calls += 1;
            assert!(done <= total);
            true
        },
    );
    assert_eq!(
        refs.len(),
        6,
        "samples, arithmetic, depth, power, srgb, path"
    );
    assert_eq!(rep.rows.len(), 4 + 2 + 6 + 2 + 2 + 2);
    assert!(calls >= rep.rows.len());
    let json = serde_json::to_value(&rep).expect("json");
    for f in ["size", "reference_samples", "reference_ms", "runs", "rows"] {
        assert!(json.get(f).is_some(), "{f}");
    }
    let row = &json["rows"][0];
    for f in ["knob", "reference", "setting", "ms", "error", "current"] {
        assert!(row.get(f).is_some(), "row.{f}");
    }
    for f in ["median", "min", "max"] {
        assert!(row["ms"].get(f).is_some(), "ms.{f}");
    }
    for f in ["rmse", "max_error", "psnr", "pct_off"] {
        assert!(row["error"].get(f).is_some(), "error.{f}");
    }
    // Exactly one current setting per knob.
    // Exactly one current setting per knob that applies (the surface
    // knobs have no settings for a scene of spheres and planes).
    for k in accuracy::KNOBS {
        let surface = ["tessellation", "shading", "normals"].contains(k);
        assert_eq!(
            rep.rows
                .iter()
                .filter(|r| r.knob == *k && r.current)
                .count(),
            usize::from(!surface),
            "{k}"
        );
    }
    // The f64 setting is its own knob's reference: zero error.
    let f64_row = rep
        .rows
        .iter()
        .find(|r| r.setting == "f64")
        .expect("f64 row");
    assert_eq!(f64_row.error.rmse, 0.0);
    // Mirror depth 0 misses the reflections entirely.
    let d0 = rep
        .rows
        .iter()
        .find(|r| r.setting == "depth 0")
        .expect("depth 0");
    let d4 = rep
        .rows
        .iter()
        .find(|r| r.setting == "depth 4")
        .expect("depth 4");
    assert!(d0.error.rmse > d4.error.rmse * 10.0 && d0.error.pct_off > 1.0);
}

#[test]
fn a_cancelled_measurement_stops_early() {
    let scene = preset("default");
    let (rep, _) = measure(&scene, 16, 12, &["samples"], 1, 4, &mut |done, _| done < 2);
    assert_eq!(rep.rows.len(), 1);
}

#[test]
fn heatmap_and_plot_are_valid_pngs() {
    let scene = preset("default");
    let (rep, refs) = measure(
        &scene,
        40,
        30,
        &["samples", "arithmetic"],
        1,
        16,
        &mut |_, _| true,
    );
    let mut r = Renderer::new(1);
    let img = accuracy::render_setting(&scene, 40, 30, &Setting::Samples(1), &mut r);
    let heat = accuracy::heatmap(&img, &refs[0].1, 0.1);
    assert_eq!(heat.len(), 40 * 30 * 4);
    let p = temp_path("heat", "png");
    lightlab::io::write_png(&p, 40, 30, &heat).expect("write");
    let back = image::open(&p).expect("valid PNG");
    assert_eq!((back.width(), back.height()), (40, 30));
    // Edges have errors, so the heatmap is not uniform.
    let px: std::collections::HashSet<&[u8]> = heat.chunks(4).collect();
    assert!(px.len() > 3);
    let plot = lightlab::plot::accuracy_plot(&rep, 400, 300).expect("plot");
    let q = temp_path("plot", "png");
    lightlab::io::write_png(&q, 400, 300, &plot).expect("write");
    let back = image::open(&q).expect("valid PNG");
    assert_eq!((back.width(), back.height()), (400, 300));
    let _ = std::fs::remove_file(p);
    let _ = std::fs::remove_file(q);
}

#[test]
fn bench_accuracy_cli_prints_the_table_and_json() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_lightlab"))
        .args([
            "bench",
            "accuracy",
            "--size",
            "32x24",
            "--runs",
            "1",
            "--reference-samples",
            "81",
            "--json",
        ])
        .output()
        .expect("run");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    assert!(v["rows"].as_array().is_some_and(|r| r.len() == 12), "{v}");
    let plot = temp_path("cli-plot", "png");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_lightlab"))
        .args([
            "bench",
            "accuracy",
            "--size",
            "32x24",
            "--runs",
            "1",
            "--reference-samples",
            "81",
            "--knobs",
            "samples",
            "--plot",
        ])
        .arg(&plot)
        .output()
        .expect("run");
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("knob") && text.contains("16 spp") && text.contains("RMSE"),
        "{text}"
    );
    assert!(image::open(&plot).is_ok());
    let _ = std::fs::remove_file(plot);
}

#[test]
fn the_quality_table_is_read_checked_saved_and_rendered() {
    let base = lightlab::io::presets::DEFAULT_SCENE;
    let text = format!("{base}\n[quality]\nsamples = 16\narithmetic = \"f32\"\n");
    let scene = lightlab::io::parse_scene(&text, "q.toml")
        .expect("valid")
        .scene;
    assert_eq!(scene.render.quality.samples, 16);
    // Saved and read back.
    let again = lightlab::io::parse_scene(&lightlab::io::scene_to_toml(&scene), "again.toml")
        .expect("round trip")
        .scene;
    assert_eq!(again, scene);
    // Rendered with 16 samples: the same as the supersampling path, and
    // different from one sample at the silhouette.
    let mut r = Renderer::new(2);
    let f = lightlab::render::quality::render_frame(&mut r, &scene, 48, 36);
    let (lin, rays) = supersample::render_linear(&scene, 48, 36, 16);
    assert_eq!(rays.primary, 48 * 36 * 16);
    assert_eq!(f.stats.rays.primary, 48 * 36 * 16);
    for (i, c) in lin.iter().enumerate() {
        let b = lightlab::color::to_rgb8(*c, scene.render.transfer);
        assert_eq!(&f.rgba[i * 4..i * 4 + 3], &b);
    }
    let mut one = scene.clone();
    one.render.quality.samples = 1;
    assert_ne!(
        lightlab::render::quality::render_frame(&mut r, &one, 48, 36).rgba,
        f.rgba
    );
    // Bad values are reported at the value.
    for (bad, msg, col) in [
        ("samples = 5", "samples = 5 is not a supported", 11),
        ("arithmetic = \"f16\"", "not a precision", 14),
    ] {
        let text = format!("{base}\n[quality]\n{bad}\n");
        let e = lightlab::io::parse_scene(&text, "bad.toml")
            .expect_err("rejected")
            .to_string();
        let line = text.lines().position(|l| l == bad).expect("line") + 1;
        assert!(
            e.contains(&format!("bad.toml:{line}:{col}: error:")) && e.contains(msg),
            "{e}"
        );
    }
}

#[test]
fn fast_power_and_its_polynomials_are_accurate() {
    use lightlab::pixel::shading::{fast_exp2, fast_log2, fast_power, specular_power};
    let mut worst_log = 0.0f64;
    let mut x = 1e-30f32;
    while x < 1e30 {
        // Absolute error, less the half ulp of rounding the result to f32.
        let exact = f64::from(x).log2();
        let e =
            (f64::from(fast_log2(x)) - exact).abs() - 0.6 * f64::from(f32::EPSILON) * exact.abs();
        worst_log = worst_log.max(e);
        x *= 1.37;
    }
    assert!(worst_log < 2e-6, "log2 error {worst_log}");
    let mut worst_exp = 0.0f64;
    for i in 0..12590 {
        let x = -f64::from(i) * 0.01;
        let exact = 2f64.powf(x);
        let rel = ((f64::from(fast_exp2(x as f32)) - exact) / exact).abs();
        worst_exp = worst_exp.max(rel);
    }
    assert!(worst_exp < 1e-5, "exp2 relative error {worst_exp}");
    assert_eq!(fast_exp2(-130.0), 0.0, "no denormals");
    // The power: exact at 0 and 1, close elsewhere, never above 1, n up to 1e7.
    for n in [1.0f32, 2.0, 32.0, 200.0, 1e4, 1e7] {
        assert_eq!(fast_power(0.0, n), 0.0);
        assert_eq!(fast_power(1.0, n), 1.0);
        for b in [1e-6f32, 0.1, 0.5, 0.9, 0.99, 0.999_999] {
            let (f, e) = (fast_power(b, n), specular_power(b, n));
            assert!(f.is_finite() && (0.0..=1.0).contains(&f));
            assert!(
                (f - e).abs() <= 1e-4 * e.max(1e-3) + 1e-6,
                "{b}^{n}: {f} vs {e}"
            );
        }
    }
}

#[test]
fn the_srgb_table_is_within_one_code_of_the_curve() {
    use lightlab::color::{srgb_byte_table, to_byte};
    use lightlab::scene::Transfer;
    let mut worst = 0u8;
    for i in 0..=100_000 {
        let v = i as f32 / 100_000.0;
        worst = worst.max(srgb_byte_table(v).abs_diff(to_byte(v, Transfer::Srgb)));
    }
    assert!(worst <= 1, "worst difference {worst} codes");
    assert_eq!(srgb_byte_table(f32::NAN), 0);
    assert_eq!(srgb_byte_table(2.0), 255);
}

#[test]
fn the_fast_knobs_change_the_renderer_by_at_most_a_code() {
    // The knobs select the scalar path with the fast power / the table.
    let frame = |s: &lightlab::scene::Scene| {
        let mut r = Renderer::new(2);
        lightlab::render::quality::render_frame(&mut r, s, 96, 72)
    };
    for name in ["default", "shiny", "two-lights"] {
        let mut scene = preset(name);
        let exact = frame(&scene).rgba;
        scene.render.quality.fast_power = true;
        let f = frame(&scene);
        assert_eq!(
            f.stats.path, "scalar",
            "the knob renders on the scalar path"
        );
        let worst = exact
            .iter()
            .zip(&f.rgba)
            .map(|(a, b)| a.abs_diff(*b))
            .max()
            .unwrap_or(0);
        assert!(worst <= 1, "{name}: fast power differs by {worst}");
        scene.render.quality.fast_power = false;
        scene.render.transfer = lightlab::scene::Transfer::Srgb;
        let curve = frame(&scene).rgba;
        scene.render.quality.srgb_table = true;
        let table = frame(&scene).rgba;
        let worst = curve
            .iter()
            .zip(&table)
            .map(|(a, b)| a.abs_diff(*b))
            .max()
            .unwrap_or(0);
        assert!(worst <= 1, "{name}: sRGB table differs by {worst}");
        assert_ne!(
            curve, table,
            "{name}: the table rounds some values differently"
        );
    }
    // Saved and read back with the knobs set.
    let mut scene = preset("default");
    scene.render.quality.fast_power = true;
    scene.render.quality.srgb_table = true;
    let back = lightlab::io::parse_scene(&lightlab::io::scene_to_toml(&scene), "k.toml")
        .expect("loads")
        .scene;
    assert_eq!(back, scene);
}

#[test]
fn finer_tessellation_costs_time_and_buys_accuracy() {
    // The tessellation knob against the analytic sphere the mesh stands
    // for: the error falls with every refinement; the exact gradient of an
    // implicit surface beats central differences with a too-large step.
    let scene = preset("mesh-coarse");
    let (report, _) = lightlab::accuracy::measure(
        &scene,
        64,
        48,
        &["tessellation", "shading"],
        1,
        1,
        &mut |_, _| true,
    );
    let rmse: Vec<f64> = report
        .rows
        .iter()
        .filter(|r| r.knob == "tessellation")
        .map(|r| r.error.rmse)
        .collect();
    assert_eq!(rmse.len(), 5);
    assert!(rmse.windows(2).all(|w| w[1] < w[0]), "{rmse:?}");
    let shading: Vec<&str> = report
        .rows
        .iter()
        .filter(|r| r.knob == "shading")
        .map(|r| r.setting.as_str())
        .collect();
    assert_eq!(shading, ["flat", "gouraud", "phong"]);
    let scene = preset("implicit");
    let (report, _) =
        lightlab::accuracy::measure(&scene, 48, 36, &["normals"], 1, 1, &mut |_, _| true);
    let err = |name: &str| {
        report
            .rows
            .iter()
            .find(|r| r.setting == name)
            .map(|r| r.error.rmse)
            .unwrap_or_else(|| panic!("{name} measured"))
    };
    assert!(err("exact gradient") < 1e-3, "{}", err("exact gradient"));
    assert!(err("central h = 2e-1") > 10.0 * err("central h = 1e-5").max(1e-6));
}

/// One entry point: `render::render` (which the quiz pictures use) is the
/// frame `quality::render_frame` makes (what the app and `lightlab render`
/// show) for every `[quality]` knob, so the three agree. The pass engine
/// alone (`Renderer::render`) stays at one f32 sample: with `samples = 4`
/// its frame is not the scene's.
#[test]
fn the_one_call_render_honours_every_quality_knob() {
    use lightlab::render::{self, Renderer, quality::render_frame};
    use lightlab::scene::{Arithmetic, Transfer};
    let base = crate::util::preset("default");
    type Set = fn(&mut lightlab::scene::Scene);
    let knobs: [(&str, Set); 4] = [
        ("samples", |s| s.render.quality.samples = 4),
        ("arithmetic", |s| {
            s.render.quality.arithmetic = Arithmetic::F64
        }),
        ("fast_power", |s| s.render.quality.fast_power = true),
        ("srgb_table", |s| {
            s.render.transfer = Transfer::Srgb;
            s.render.quality.srgb_table = true;
        }),
    ];
    let (w, h) = (64, 48);
    for (name, set) in knobs {
        let mut scene = base.clone();
        set(&mut scene);
        let one_call = render::render(&scene, w, h).rgba;
        let app = render_frame(&mut Renderer::new(0), &scene, w, h).rgba;
        assert!(
            one_call == app,
            "{name}: render::render differs from render_frame"
        );
        let picture = lightlab::io::quiz::picture_rgba(&lightlab::lesson::quiz::Picture {
            scene: scene.clone(),
            bug: None,
        });
        let (pw, ph) = lightlab::io::quiz::PICTURE_SIZE;
        let expected = render_frame(&mut Renderer::new(0), &scene, pw, ph).rgba;
        assert!(
            picture == expected,
            "{name}: the quiz picture differs from render_frame"
        );
    }
    let mut four = base.clone();
    four.render.quality.samples = 4;
    let engine = Renderer::new(0).render(&four, w, h).rgba.clone();
    assert!(
        engine != render::render(&four, w, h).rgba,
        "four samples per pixel change the default scene's silhouette"
    );
}
