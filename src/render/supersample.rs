//! Supersampling: several rays per pixel, averaged (anti-aliasing).
//!
//! With `samples` = g² rays per pixel, the pixel is cut into a g x g grid
//! and one ray goes through a random point of each cell (stratified
//! sampling: as even as a grid, without its regular patterns). The random
//! point comes from a hash of the pixel and the cell, so the image is the
//! same on every run and for any number of threads. Each sample is clamped
//! to [0, 1] before averaging (a box filter over what the display can
//! show), so a tiny bright highlight cannot brighten a whole pixel.
//!
//! One sample per pixel is the pixel centre, as docs/scene-format.md section 3 says; then
//! the result equals the main renderer's to the bit.

use super::stats::RayCounts;
use crate::camera::View;
use crate::pixel::plan::Plan;
use crate::pixel::shading;
use crate::pixel::{surface, trace};
use crate::scene::Scene;
use glam::Vec3;
use rayon::prelude::*;

/// A hash of four numbers to `[0, 1)` (deterministic jitter).
fn hash01(a: u32, b: u32, c: u32, d: u32) -> f64 {
    let mut h = u64::from(a).wrapping_mul(0x9E37_79B9_7F4A_7C15)
        ^ u64::from(b).wrapping_mul(0xC2B2_AE3D_27D4_EB4F)
        ^ u64::from(c).wrapping_mul(0x1656_67B1_9E37_79F9)
        ^ u64::from(d).wrapping_mul(0x27D4_EB2F_1656_67C5);
    h ^= h >> 33;
    h = h.wrapping_mul(0xFF51_AFD7_ED55_8CCD);
    h ^= h >> 33;
    (h >> 11) as f64 / (1u64 << 53) as f64
}

/// The offset inside pixel (x, y) of sample (i, j) of a g x g grid: the
/// centre for g = 1, a jittered point of cell (i, j) otherwise.
#[must_use]
pub fn offset(x: u32, y: u32, i: u32, j: u32, g: u32) -> (f64, f64) {
    if g <= 1 {
        return (0.5, 0.5);
    }
    let g = f64::from(g);
    (
        (f64::from(i) + hash01(x, y, i, j * 2)) / g,
        (f64::from(j) + hash01(x, y, i, j * 2 + 1)) / g,
    )
}

/// The side of the sample grid for `samples` per pixel (rounded to a square).
#[must_use]
pub fn grid_of(samples: u32) -> u32 {
    f64::from(samples.max(1)).sqrt().round().max(1.0) as u32
}

/// Linear intensities (each sample clamped to [0, 1], then averaged) of
/// the `f32` renderer at `samples` rays per pixel, and the rays cast.
#[must_use]
pub fn render_linear(scene: &Scene, w: u32, h: u32, samples: u32) -> (Vec<Vec3>, RayCounts) {
    let view = View::new(&scene.camera, w, h);
    let plan = Plan::for_scene(scene);
    let g = grid_of(samples);
    let rows: Vec<(Vec<Vec3>, RayCounts)> = (0..view.height)
        .into_par_iter()
        .map(|y| {
            let mut counts = RayCounts::default();
            let row = (0..view.width)
                .map(|x| {
                    let mut acc = Vec3::ZERO;
                    for j in 0..g {
                        for i in 0..g {
                            let (ox, oy) = offset(x, y, i, j, g);
                            let ray = view.ray_at(x as f32 + ox as f32, y as f32 + oy as f32);
                            counts.primary += 1;
                            let c = match surface::surface_at(scene, view.eye, &ray) {
                                Some(sp) => {
                                    let local = trace::local_color(scene, &plan, &sp, &mut counts);
                                    let s = trace::secondary_of_primary(
                                        scene,
                                        &plan,
                                        &sp,
                                        ray.dir,
                                        &mut counts,
                                    );
                                    shading::add_sat(local, Vec3::from(s.color))
                                }
                                None => scene.render.background,
                            };
                            acc += c.clamp(Vec3::ZERO, Vec3::ONE);
                        }
                    }
                    if g == 1 { acc } else { acc / (g * g) as f32 }
                })
                .collect();
            (row, counts)
        })
        .collect();
    let mut counts = RayCounts::default();
    let mut out = Vec::with_capacity((view.width * view.height) as usize);
    for (row, c) in rows {
        out.extend(row);
        counts = counts.merged(c);
    }
    (out, counts)
}
