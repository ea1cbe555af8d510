//! Renderer benchmarks (criterion): the fast SIMD path and the scalar
//! reference path side by side, on the default scene, at 640x480, 1280x720
//! and 1920x1080, with the renderer's threads (one per core).
//!
//! * `full_frame/{fast,scalar}/WxH`: every pass runs (`invalidate()` before
//!   each iteration).
//! * `reshade/{fast,scalar}/WxH`: a material's ks alternates between two
//!   values, so only the shade pass runs on the cached factors.
//! * `reshade_light/{fast,scalar}/WxH`: a light's colour alternates, shade
//!   pass only.
//! * `relight/{fast,scalar}/1280x720`: a point light moves, so the lighting
//!   and shade passes run (the app's light drag).
//! * `orbit/{fast,scalar}/1280x720`: the eye alternates between two
//!   positions, so every pass runs (the app's camera drag).
//! * `kernels/{full_frame,reshade_light}/{avx512,avx2}/{hand-written,generic}/1920x1080`:
//!   each hand-written kernel against the generic packet kernels of its
//!   level (within a display code of the same bytes), for the levels the
//!   CPU has.
//!
//! Sample sizes are small so `cargo bench --bench render` finishes in a few
//! minutes on two cores; `cargo bench --bench render -- fast` runs the fast
//! path only. `lightlab bench speed` measures the same frames from the
//! command line (the form in which they are compared with the same scenes
//! drawn by OpenGL on Mesa's llvmpipe software rasterizer).

use criterion::{
    BenchmarkGroup, Criterion, criterion_group, criterion_main, measurement::WallTime,
};
use glam::Vec3;
use lightlab::render::{Frame, RenderPath, Renderer, SimdLevel};
use lightlab::scene::{LightKind, Scene};
use std::hint::black_box;
use std::time::Duration;

const SIZES: [(u32, u32); 3] = [(640, 480), (1280, 720), (1920, 1080)];
const PATHS: [RenderPath; 2] = [RenderPath::Fast, RenderPath::Scalar];

fn default_scene() -> Scene {
    match lightlab::io::parse_scene(
        lightlab::io::presets::DEFAULT_SCENE,
        "assets/scenes/default.toml",
    ) {
        Ok(l) => l.scene,
        Err(e) => panic!("{e}"),
    }
}

/// Which passes ran: (primary, lighting, shade).
fn passes(frame: &Frame) -> [bool; 3] {
    ["primary", "lighting", "shade"]
        .map(|name| frame.stats.passes.iter().any(|p| p.name == name && p.ran))
}

/// Benchmarks `edit` (which changes the scene) followed by a render, for
/// both paths at `sizes`, and checks which passes such a frame runs.
fn edits(
    group: &mut BenchmarkGroup<'_, WallTime>,
    sizes: &[(u32, u32)],
    expect: [bool; 3],
    edit: fn(&mut Scene, bool),
) {
    for path in PATHS {
        for &(w, h) in sizes {
            let mut scene = default_scene();
            let mut r = Renderer::with_path(0, path);
            r.render(&scene, w, h);
            let mut flip = false;
            group.bench_function(format!("{}/{w}x{h}", path.name()), |b| {
                b.iter(|| {
                    flip = !flip;
                    edit(&mut scene, flip);
                    let f = r.render(black_box(&scene), w, h);
                    black_box(f.rgba.len())
                });
            });
            flip = !flip;
            edit(&mut scene, flip);
            assert_eq!(passes(r.render(&scene, w, h)), expect, "{path:?} {w}x{h}");
        }
    }
}

fn full_frame(c: &mut Criterion) {
    let scene = default_scene();
    let mut group = c.benchmark_group("full_frame");
    for path in PATHS {
        for (w, h) in SIZES {
            let mut r = Renderer::with_path(0, path);
            r.render(&scene, w, h);
            group.bench_function(format!("{}/{w}x{h}", path.name()), |b| {
                b.iter(|| {
                    r.invalidate();
                    let f = r.render(black_box(&scene), w, h);
                    black_box(f.rgba.len())
                });
            });
            r.invalidate();
            assert_eq!(passes(r.render(&scene, w, h)), [true, true, true]);
        }
    }
    group.finish();
}

/// The bulb's colour between two values: a light-colour edit.
fn light_colour(s: &mut Scene, flip: bool) {
    s.lights[2].color = if flip {
        Vec3::new(1.0, 0.95, 0.9)
    } else {
        Vec3::new(0.9, 0.95, 1.0)
    };
}

fn reshade(c: &mut Criterion) {
    let mut group = c.benchmark_group("reshade");
    edits(&mut group, &SIZES, [false, false, true], |s, flip| {
        s.materials[0].ks = if flip { 0.31 } else { 0.29 };
    });
    group.finish();
    let mut group = c.benchmark_group("reshade_light");
    edits(&mut group, &SIZES, [false, false, true], light_colour);
    group.finish();
}

fn interactive(c: &mut Criterion) {
    let mut group = c.benchmark_group("relight");
    edits(
        &mut group,
        &[(1280, 720)],
        [false, true, true],
        |s, flip| {
            if let LightKind::Point { position, .. } = &mut s.lights[2].kind {
                position.x = if flip { 3.05 } else { 3.0 };
            }
        },
    );
    group.finish();
    let mut group = c.benchmark_group("orbit");
    edits(&mut group, &[(1280, 720)], [true, true, true], |s, flip| {
        s.camera.eye.x = if flip { 0.05 } else { 0.0 };
    });
    group.finish();
}

/// Each hand-written kernel (AVX-512, AVX2) against the generic packet
/// kernels of its level (within a display code of the same bytes), on the
/// same frames, side by side: a full frame and a light-colour re-shade at
/// 1920x1080. Levels the CPU lacks are skipped.
fn kernels(c: &mut Criterion) {
    let (w, h) = (1920, 1080);
    let mut group = c.benchmark_group("kernels");
    for level in [SimdLevel::Avx512, SimdLevel::Avx2] {
        if !level.available() {
            eprintln!("kernels: this CPU has no {}; skipped", level.name());
            continue;
        }
        for (name, generic) in [("hand-written", false), ("generic", true)] {
            let scene = default_scene();
            let mut r = Renderer::with_path(0, RenderPath::Fast);
            r.set_simd(level);
            r.set_generic_kernels(generic);
            r.render(&scene, w, h);
            assert_eq!(r.hand_written(), !generic);
            let l = level.name();
            group.bench_function(format!("full_frame/{l}/{name}/{w}x{h}"), |b| {
                b.iter(|| {
                    r.invalidate();
                    black_box(r.render(black_box(&scene), w, h).rgba.len())
                });
            });
            let mut scene = scene.clone();
            let mut flip = false;
            group.bench_function(format!("reshade_light/{l}/{name}/{w}x{h}"), |b| {
                b.iter(|| {
                    flip = !flip;
                    light_colour(&mut scene, flip);
                    black_box(r.render(black_box(&scene), w, h).rgba.len())
                });
            });
        }
    }
    group.finish();
}

fn config() -> Criterion {
    Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3))
}

criterion_group! {
    name = benches;
    config = config();
    targets = full_frame, reshade, interactive, kernels
}
criterion_main!(benches);
