//! Renderer benchmarks (criterion): what a full frame costs, and what the
//! cached passes save when only a material changes.
//!
//! * `full_frame/640x480`, `full_frame/1920x1080`: every pass runs
//!   (`invalidate()` before each iteration).
//! * `reshade/1920x1080`: a material's ks alternates between two values, so
//!   only the shade pass runs on the cached G-buffer and light factors.
//! * `interactive_1280x720/reshade_material` and `.../full_recast`: the
//!   app's two common cases, a slider edit and an orbiting camera.
//!
//! Sample sizes are small so `cargo bench --bench render` finishes in a few
//! minutes on two cores.

use criterion::{Criterion, criterion_group, criterion_main};
use glam::Vec3;
use lightlab::render::{Frame, Renderer};
use lightlab::scene::Scene;
use std::hint::black_box;
use std::time::Duration;

fn default_scene() -> Scene {
    match lightlab::io::parse_scene(lightlab::cli::DEFAULT_SCENE, "assets/scenes/default.toml") {
        Ok(l) => l.scene,
        Err(e) => panic!("{e}"),
    }
}

/// Which passes ran: (primary, lighting, shade).
fn passes(frame: &Frame) -> [bool; 3] {
    ["primary", "lighting", "shade"]
        .map(|name| frame.stats.passes.iter().any(|p| p.name == name && p.ran))
}

fn full_frame(c: &mut Criterion) {
    let scene = default_scene();
    let mut group = c.benchmark_group("full_frame");
    for (w, h) in [(640u32, 480u32), (1920, 1080)] {
        let mut r = Renderer::new(0);
        r.render(&scene, w, h);
        group.bench_function(format!("{w}x{h}"), |b| {
            b.iter(|| {
                r.invalidate();
                let f = r.render(black_box(&scene), w, h);
                black_box(f.rgba.len())
            });
        });
        r.invalidate();
        assert_eq!(passes(r.render(&scene, w, h)), [true, true, true]);
    }
    group.finish();
}

/// Renders `scene` with material 0's ks toggled, so only the shade pass runs.
fn reshade_iter(r: &mut Renderer, scene: &mut Scene, w: u32, h: u32, flip: &mut bool) -> usize {
    *flip = !*flip;
    scene.materials[0].ks = if *flip { 0.31 } else { 0.29 };
    let f = r.render(black_box(scene), w, h);
    black_box(f.rgba.len())
}

fn reshade(c: &mut Criterion) {
    let mut scene = default_scene();
    let (w, h) = (1920, 1080);
    let mut r = Renderer::new(0);
    r.render(&scene, w, h);
    let mut flip = false;
    reshade_iter(&mut r, &mut scene, w, h, &mut flip);
    assert_eq!(passes(r.frame()), [false, false, true], "only shade reruns");
    let mut group = c.benchmark_group("reshade");
    group.bench_function(format!("{w}x{h}"), |b| {
        b.iter(|| reshade_iter(&mut r, &mut scene, w, h, &mut flip));
    });
    group.finish();
}

fn interactive(c: &mut Criterion) {
    let (w, h) = (1280, 720);
    let mut group = c.benchmark_group("interactive_1280x720");

    let mut scene = default_scene();
    let mut r = Renderer::new(0);
    r.render(&scene, w, h);
    let mut flip = false;
    group.bench_function("reshade_material", |b| {
        b.iter(|| reshade_iter(&mut r, &mut scene, w, h, &mut flip));
    });

    // Orbiting: the eye alternates between two positions, so the primary,
    // lighting and shade passes all rerun.
    let mut scene = default_scene();
    let eyes = [
        scene.camera.eye,
        scene.camera.eye + Vec3::new(0.05, 0.0, 0.0),
    ];
    let mut r = Renderer::new(0);
    r.render(&scene, w, h);
    let mut i = 0usize;
    group.bench_function("full_recast", |b| {
        b.iter(|| {
            i += 1;
            scene.camera.eye = eyes[i % 2];
            let f = r.render(black_box(&scene), w, h);
            black_box(f.rgba.len())
        });
    });
    scene.camera.eye = eyes[(i + 1) % 2];
    assert_eq!(passes(r.render(&scene, w, h)), [true, true, true]);
    group.finish();
}

fn config() -> Criterion {
    Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(5))
}

criterion_group! {
    name = benches;
    config = config();
    targets = full_frame, reshade, interactive
}
criterion_main!(benches);
