//! Frames with the `[quality]` settings: more samples per pixel, or the
//! f64 reference path.
//!
//! The default (one f32 sample per pixel) goes through the cached passes of
//! [`Renderer`]. More samples or f64 arithmetic need a ray per sample and
//! no cache can help, so they take the supersampling or reference path and
//! cost what they cost: the status bar and `--stats` say how much.

use super::{Frame, PassStats, Plan, Renderer, Stats, reference, supersample};
use crate::color;
use crate::scene::{Arithmetic, Scene};
use std::time::Instant;

/// Renders `scene` honouring its `[quality]` table, with `renderer` (whose
/// caches carry over to the next frame at one sample per pixel). Every
/// picture Light Lab shows or writes comes from here: the app's viewport
/// and exports, `lightlab render`, and through [`super::render`] the quiz
/// pictures.
pub fn render_frame(renderer: &mut Renderer, scene: &Scene, width: u32, height: u32) -> Frame {
    let mut frame = Frame::default();
    render_frame_into(renderer, scene, width, height, &mut frame);
    frame
}

/// [`render_frame`] into `out`, whose display buffer is reused where it is
/// big enough (and, at one sample per pixel, its linear one too): the app
/// hands each frame it is done with back to the render thread, so that a
/// drag allocates no frame buffers. (A supersampled or f64 frame's linear
/// values are made anew: such frames take far longer than an allocation.)
pub fn render_frame_into(
    renderer: &mut Renderer,
    scene: &Scene,
    width: u32,
    height: u32,
    out: &mut Frame,
) {
    let q = scene.render.quality;
    // One f32 sample per pixel (with or without the fast power and the
    // sRGB table) is the cached renderer's job.
    if q.samples == 1 && q.arithmetic == Arithmetic::F32 {
        // The fast power and the sRGB table are knobs of the scalar path (the
        // fast path always uses its own polynomials): asking for either
        // renders with the scalar path, so the knob shows what it does.
        let wanted = if q.fast_power || q.srgb_table {
            super::RenderPath::Scalar
        } else {
            super::RenderPath::Fast
        };
        if renderer.path() != wanted {
            renderer.set_path(wanted);
        }
        out.clone_from(renderer.render(scene, width, height));
        return;
    }
    let (w, h) = (width.max(1), height.max(1));
    let t0 = Instant::now();
    let n = supersample::grid_of(q.samples).pow(2);
    let (linear, name, rays) = match q.arithmetic {
        Arithmetic::F64 => (
            reference::render_linear(scene, w, h, n),
            "f64 reference",
            None,
        ),
        Arithmetic::F32 => {
            let (lin, rays) = supersample::render_linear(scene, w, h, n);
            (lin, "supersample", Some(rays))
        }
    };
    let ms = t0.elapsed().as_secs_f64() * 1e3;
    let transfer = scene.render.transfer;
    // The display bytes go into `out`'s buffer.
    let mut rgba = std::mem::take(&mut out.rgba);
    rgba.clear();
    rgba.reserve(linear.len() * 4);
    let mut non_finite = 0;
    for c in &linear {
        if !c.is_finite() {
            non_finite += 1;
        }
        let b = color::to_rgb8(*c, transfer);
        rgba.extend_from_slice(&[b[0], b[1], b[2], 255]);
    }
    let plan = Plan::for_scene(scene);
    let mut stats = Stats {
        size: [w, h],
        threads: renderer.threads(),
        passes: vec![PassStats {
            name: name.into(),
            ran: true,
            ms,
            why: format!("[quality] samples = {n}, arithmetic = {:?}", q.arithmetic).to_lowercase(),
        }],
        non_finite,
        plan: plan.decisions,
        total_ms: ms,
        ..Stats::default()
    };
    stats.rays = rays.unwrap_or_default();
    if rays.is_none() {
        stats.rays.primary = u64::from(w) * u64::from(h) * u64::from(n);
    }
    stats.hit_pixels = 0;
    *out = Frame {
        width: w,
        height: h,
        rgba,
        linear,
        stats,
    };
}
