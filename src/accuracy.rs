//! What accuracy costs in time: every knob that trades accuracy for speed,
//! measured on both sides.
//!
//! Each knob is measured on its own: its settings are compared with a
//! **reference** made with the most accurate setting of *that* knob by the
//! independent f64 path ([`crate::render::reference`]), all other knobs left
//! as the scene has them. So the samples knob is compared with an f64
//! image of many samples per pixel (what anti-aliasing converges to), the
//! arithmetic knob with the f64 image at one sample (pure rounding error),
//! and the depth knob with the f64 image at depth 8. Each setting is
//! rendered several times (after a warm-up) and compared with its knob's
//! reference:
//!
//! * time: median, min and max over the timed runs;
//! * error: RMSE and max absolute error of the displayed values (clamped
//!   to [0, 1]), PSNR = 20 log10(1 / RMSE) in dB, and the share of pixels
//!   whose display bytes differ by more than one code.
//!
//! The knobs: samples per pixel (1, 4, 16, 64: anti-aliasing), arithmetic
//! (the f32 renderer or the f64 reference path at one sample), the
//! reflection depth (for scenes with mirrors or glass), the specular power
//! (exact `powf` or `exp2(n log2 x)` polynomials) and the sRGB encoding
//! (exact curve or a 4096-entry table; measured on the displayed bytes) —
//! these two on the scalar path, which implements them — and the render
//! path itself (the SIMD fast path or the scalar reference path).

use crate::geometry::{Mesh, MeshSource};
use crate::render::{RenderPath, Renderer, reference, supersample};
use crate::scene::{NormalMethod, Scene, ShadingMode, Shape, Transfer};
use glam::Vec3;
use serde::Serialize;
use std::sync::Arc;
use std::time::Instant;

/// One setting of a knob.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum Setting {
    /// The f32 renderer with this many samples per pixel.
    Samples(u32),
    /// The f32 renderer (one sample).
    F32,
    /// The f64 reference path (one sample).
    F64,
    /// The f32 renderer with this reflection/refraction depth.
    Depth(u32),
    /// The f32 renderer with the fast (true) or exact (false) power.
    Power(bool),
    /// The f32 renderer with the sRGB table (true) or the exact curve.
    Srgb(bool),
    /// The renderer's fast SIMD path (true) or its scalar reference path.
    Path(bool),
    /// Meshes and parametric surfaces tessellated this many times finer
    /// (or coarser, below 1) than the scene says.
    Tessellation(f32),
    /// The shading frequency of meshes and tessellations.
    Shading(ShadingMode),
    /// Exact (false) or central-difference (true) gradients of implicit
    /// surfaces, with this relative step.
    Central(Option<f64>),
}

impl Setting {
    /// The knob this setting belongs to.
    #[must_use]
    pub fn knob(&self) -> &'static str {
        match self {
            Setting::Samples(_) => "samples",
            Setting::F32 | Setting::F64 => "arithmetic",
            Setting::Depth(_) => "depth",
            Setting::Power(_) => "power",
            Setting::Srgb(_) => "srgb",
            Setting::Path(_) => "path",
            Setting::Tessellation(_) => "tessellation",
            Setting::Shading(_) => "shading",
            Setting::Central(_) => "normals",
        }
    }

    /// A short name: "4 spp", "f64", "depth 2".
    #[must_use]
    pub fn name(&self) -> String {
        match self {
            Setting::Samples(n) => format!("{n} spp"),
            Setting::F32 => "f32".into(),
            Setting::F64 => "f64".into(),
            Setting::Depth(d) => format!("depth {d}"),
            Setting::Power(true) => "fast pow".into(),
            Setting::Power(false) => "exact pow".into(),
            Setting::Srgb(true) => "sRGB table".into(),
            Setting::Srgb(false) => "exact sRGB".into(),
            Setting::Path(true) => "fast path".into(),
            Setting::Path(false) => "scalar path".into(),
            Setting::Tessellation(k) => format!("{k}x finer"),
            Setting::Shading(m) => m.name().into(),
            Setting::Central(None) => "exact gradient".into(),
            Setting::Central(Some(h)) => format!("central h = {h:e}"),
        }
    }
}

/// The knobs, by name.
pub const KNOBS: &[&str] = &[
    "samples",
    "arithmetic",
    "depth",
    "power",
    "srgb",
    "path",
    "tessellation",
    "shading",
    "normals",
];

/// Whether the scene has a mesh or parametric tessellation that can be
/// made finer (a generated sphere or a parametric surface).
fn has_tessellation(scene: &Scene) -> bool {
    scene.objects.iter().any(|o| match &o.shape {
        Shape::Mesh(m) => matches!(m.source, MeshSource::TessellatedSphere { .. }),
        Shape::Parametric(_) => true,
        _ => false,
    })
}

/// `scene` with every generated sphere and parametric surface tessellated
/// `k` times finer along each parameter (at least 3 x 2 quads; finer only
/// as far as the scene stays within [`MAX_TRIANGLES`], which bounds what
/// one setting of the benchmark may build).
///
/// [`MAX_TRIANGLES`]: crate::scene::limits::MAX_TRIANGLES
#[must_use]
pub fn retessellated(scene: &Scene, k: f32) -> Scene {
    let most = crate::scene::limits::MAX_TRIANGLES as f32 / scene.triangle_count().max(1) as f32;
    let k = if k > 1.0 {
        k.min(most.sqrt().max(1.0))
    } else {
        k
    };
    let mut s = scene.clone();
    let scale = |n: u32, min: u32| ((n as f32 * k).round() as u32).clamp(min, 1024);
    for o in &mut s.objects {
        let new = match &o.shape {
            Shape::Mesh(m) => match m.source {
                MeshSource::TessellatedSphere {
                    center,
                    radius,
                    slices,
                    stacks,
                } => Some(Shape::Mesh(Arc::new(Mesh::tessellated_sphere(
                    center,
                    radius,
                    scale(slices, 3),
                    scale(stacks, 2),
                )))),
                _ => None,
            },
            Shape::Parametric(p) => {
                Some(Shape::Parametric(Arc::new(p.with_resolution([
                    scale(p.resolution[0], 3),
                    scale(p.resolution[1], 2),
                ]))))
            }
            _ => None,
        };
        if let Some(n) = new {
            o.shape = n;
        }
    }
    s
}

/// `scene` with every tessellated sphere replaced by the analytic sphere it
/// approximates, and parametric surfaces tessellated 8 times finer: the
/// surface the meshes stand for.
fn smooth_surfaces(scene: &Scene) -> Scene {
    let mut s = retessellated(scene, 8.0);
    for o in &mut s.objects {
        if let Shape::Mesh(m) = &o.shape
            && let MeshSource::TessellatedSphere { center, radius, .. } = m.source
        {
            o.shape = Shape::Sphere { center, radius };
        }
    }
    s.render.shading = ShadingMode::Phong;
    s
}

/// The settings of a knob for a scene (`depth` only for scenes with kr or kt).
#[must_use]
pub fn settings(knob: &str, scene: &Scene) -> Vec<Setting> {
    match knob {
        "samples" => [1, 4, 16, 64].into_iter().map(Setting::Samples).collect(),
        "arithmetic" => vec![Setting::F32, Setting::F64],
        "power" => vec![Setting::Power(false), Setting::Power(true)],
        "srgb" => vec![Setting::Srgb(false), Setting::Srgb(true)],
        "path" => vec![Setting::Path(true), Setting::Path(false)],
        "tessellation" if has_tessellation(scene) => [0.25, 0.5, 1.0, 2.0, 4.0]
            .into_iter()
            .map(Setting::Tessellation)
            .collect(),
        "shading" if has_tessellation(scene) => {
            ShadingMode::ALL.into_iter().map(Setting::Shading).collect()
        }
        "normals"
            if scene
                .objects
                .iter()
                .any(|o| matches!(o.shape, Shape::Implicit(_))) =>
        {
            vec![
                Setting::Central(None),
                Setting::Central(Some(1e-5)),
                Setting::Central(Some(1e-2)),
                Setting::Central(Some(0.2)),
                Setting::Central(Some(1e-13)),
            ]
        }
        "depth" => {
            let mirrors = (0..scene.objects.len()).any(|i| {
                let m = scene.material_of(i);
                m.kr > 0.0 || m.kt > 0.0
            });
            if mirrors {
                (0..=5).map(Setting::Depth).collect()
            } else {
                Vec::new()
            }
        }
        _ => Vec::new(),
    }
}

/// Median, min and max of timings in milliseconds.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Timing {
    /// The median.
    pub median: f64,
    /// The fastest run.
    pub min: f64,
    /// The slowest run.
    pub max: f64,
}

impl Timing {
    /// Summarizes timings (ms).
    #[must_use]
    pub fn of(mut v: Vec<f64>) -> Self {
        if v.is_empty() {
            return Self::default();
        }
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let median = if n % 2 == 1 {
            v[n / 2]
        } else {
            (v[n / 2 - 1] + v[n / 2]) / 2.0
        };
        Self {
            median,
            min: v[0],
            max: v[n - 1],
        }
    }
}

/// The error of an image against the reference.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Error {
    /// Root mean square error over all channels.
    pub rmse: f64,
    /// Largest absolute error of any channel.
    pub max_error: f64,
    /// 20 log10(1 / RMSE) in dB (infinite for a perfect match).
    pub psnr: f64,
    /// Percentage of pixels whose display bytes differ by more than 1 code.
    pub pct_off: f64,
}

/// Compares `img` with `reference` (both linear, compared after clamping).
#[must_use]
pub fn error(img: &[Vec3], reference: &[Vec3], transfer: Transfer) -> Error {
    let n = img.len().min(reference.len());
    if n == 0 {
        return Error::default();
    }
    let mut sum = 0.0f64;
    let mut max = 0.0f64;
    let mut off = 0usize;
    for (a, b) in img.iter().zip(reference) {
        let (a, b) = (
            a.clamp(Vec3::ZERO, Vec3::ONE),
            b.clamp(Vec3::ZERO, Vec3::ONE),
        );
        let d = (a - b).abs();
        sum += f64::from(d.dot(d));
        max = max.max(f64::from(d.max_element()));
        let (ba, bb) = (
            crate::color::to_rgb8(a, transfer),
            crate::color::to_rgb8(b, transfer),
        );
        if ba.iter().zip(&bb).any(|(x, y)| x.abs_diff(*y) > 1) {
            off += 1;
        }
    }
    let rmse = (sum / (3 * n) as f64).sqrt();
    Error {
        rmse,
        max_error: max,
        psnr: if rmse > 0.0 {
            20.0 * (1.0 / rmse).log10()
        } else {
            f64::INFINITY
        },
        pct_off: 100.0 * off as f64 / n as f64,
    }
}

/// One measured setting.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Row {
    /// The knob ("samples", "arithmetic", "depth").
    pub knob: &'static str,
    /// What this knob's settings are compared with.
    pub reference: String,
    /// The setting ("4 spp").
    pub setting: String,
    /// Frame time.
    pub ms: Timing,
    /// Error against the reference.
    pub error: Error,
    /// True for the setting the scene uses (1 spp, f32, its own depth).
    pub current: bool,
}

/// A whole measurement.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Report {
    /// `[width, height]`.
    pub size: [u32; 2],
    /// Samples per pixel of the samples knob's reference.
    pub reference_samples: u32,
    /// Time of all reference renders, ms.
    pub reference_ms: f64,
    /// Timed runs per setting.
    pub runs: usize,
    /// The rows, knob by knob.
    pub rows: Vec<Row>,
}

/// The reference of `knob` for `scene`: (description, linear image).
#[must_use]
pub fn knob_reference(
    scene: &Scene,
    w: u32,
    h: u32,
    knob: &str,
    samples: u32,
) -> (String, Vec<Vec3>) {
    match knob {
        "samples" => {
            let n = supersample::grid_of(samples).pow(2);
            (
                format!("f64 path, {n} spp"),
                reference::render_linear(scene, w, h, n),
            )
        }
        "depth" => {
            let mut s = scene.clone();
            s.effects.max_depth = 8;
            (
                "f64 path, 1 spp, depth 8".into(),
                reference::render_linear(&s, w, h, 1),
            )
        }
        "tessellation" | "shading" => (
            "f64 path, 1 spp, the smooth surfaces (analytic spheres, 8x finer parametric tessellations)".into(),
            reference::render_linear(&smooth_surfaces(scene), w, h, 1),
        ),
        "srgb" => {
            // This knob changes only the bytes: compare what is displayed.
            let lin = reference::render_linear(scene, w, h, 1);
            (
                "f64 path, 1 spp, exact sRGB bytes".into(),
                encoded(&lin, Transfer::Srgb, false),
            )
        }
        _ => (
            "f64 path, 1 spp".into(),
            reference::render_linear(scene, w, h, 1),
        ),
    }
}

/// Display bytes / 255 (for the srgb knob, which changes only the bytes).
fn encoded(lin: &[Vec3], transfer: Transfer, table: bool) -> Vec<Vec3> {
    lin.iter()
        .map(|c| {
            let b = crate::color::to_rgb8_with(*c, transfer, table);
            Vec3::new(f32::from(b[0]), f32::from(b[1]), f32::from(b[2])) / 255.0
        })
        .collect()
}

/// Renders `scene` with one setting; returns linear intensities.
#[must_use]
pub fn render_setting(
    scene: &Scene,
    w: u32,
    h: u32,
    setting: &Setting,
    renderer: &mut Renderer,
) -> Vec<Vec3> {
    // A frame from scratch with the shared renderer, keeping intensities.
    let mut fresh = |s: &Scene| -> Vec<Vec3> {
        renderer.keep_linear = true;
        renderer.invalidate();
        renderer.render(s, w, h).linear.clone()
    };
    match setting {
        // Every sample count on the same (scalar) path, so that the time
        // column compares the samples and nothing else: 1 spp on the
        // packet path would make 4 spp look 90 times dearer instead of 4.
        Setting::Samples(n) => supersample::render_linear(scene, w, h, *n).0,
        // f32 against f64 likewise: both the scalar per-pixel code.
        Setting::F32 => {
            let mut scalar = Renderer::with_path(0, RenderPath::Scalar);
            scalar.keep_linear = true;
            scalar.render(scene, w, h).linear.clone()
        }
        Setting::F64 => reference::render_linear(scene, w, h, 1),
        Setting::Depth(d) => {
            let mut s = scene.clone();
            s.effects.max_depth = *d;
            fresh(&s)
        }
        Setting::Power(fast) => {
            // The knob belongs to the scalar path (the fast path always
            // uses its own polynomials).
            let mut s = scene.clone();
            s.render.quality.fast_power = *fast;
            let mut scalar = Renderer::with_path(0, RenderPath::Scalar);
            scalar.keep_linear = true;
            scalar.render(&s, w, h).linear.clone()
        }
        Setting::Path(fast) => {
            let mut r = Renderer::with_path(
                0,
                if *fast {
                    RenderPath::Fast
                } else {
                    RenderPath::Scalar
                },
            );
            r.keep_linear = true;
            // A warm render first: the path's buffers are allocated once.
            r.render(scene, w, h);
            r.invalidate();
            r.render(scene, w, h).linear.clone()
        }
        Setting::Tessellation(k) => {
            // Building the finer mesh (and its BVH) is part of the cost.
            let s = retessellated(scene, *k);
            fresh(&s)
        }
        Setting::Shading(m) => {
            let mut s = scene.clone();
            s.render.shading = *m;
            fresh(&s)
        }
        Setting::Central(step) => {
            let mut s = scene.clone();
            match step {
                None => s.render.normals.method = NormalMethod::Exact,
                Some(h) => {
                    s.render.normals.method = NormalMethod::Central;
                    s.render.normals.step = *h;
                }
            }
            fresh(&s)
        }
        Setting::Srgb(table) => {
            let mut s = scene.clone();
            s.render.transfer = Transfer::Srgb;
            s.render.quality.srgb_table = *table;
            let mut renderer = Renderer::with_path(0, RenderPath::Scalar);
            renderer.keep_linear = true;
            renderer.invalidate();
            let f = renderer.render(&s, w, h);
            f.rgba
                .chunks(4)
                .map(|p| Vec3::new(f32::from(p[0]), f32::from(p[1]), f32::from(p[2])) / 255.0)
                .collect()
        }
    }
}

/// Measures every setting of `knobs` for `scene` at `w` x `h`: `runs`
/// timed renders after one warm-up each, errors against each knob's f64
/// reference (`reference_samples` per pixel for the samples knob).
/// `progress(done, total)` is called after each setting; when it returns
/// false the measurement stops (what is measured so far is returned).
/// Also returns each knob's reference image, for heatmaps.
pub fn measure(
    scene: &Scene,
    w: u32,
    h: u32,
    knobs: &[&str],
    runs: usize,
    reference_samples: u32,
    progress: &mut dyn FnMut(usize, usize) -> bool,
) -> (Report, Vec<(String, Vec<Vec3>)>) {
    let runs = runs.max(1);
    let plan: Vec<(&str, Vec<Setting>)> = knobs
        .iter()
        .map(|k| (*k, settings(k, scene)))
        .filter(|(_, s)| !s.is_empty())
        .collect();
    let total: usize = plan.iter().map(|(_, s)| s.len() + 1).sum();
    let mut report = Report {
        size: [w, h],
        reference_samples: supersample::grid_of(reference_samples).pow(2),
        reference_ms: 0.0,
        runs,
        rows: Vec::new(),
    };
    let mut references = Vec::new();
    let mut renderer = Renderer::new(0);
    let mut done = 0;
    for (knob, all) in &plan {
        let t0 = Instant::now();
        let (desc, reference_img) = knob_reference(scene, w, h, knob, reference_samples);
        report.reference_ms += t0.elapsed().as_secs_f64() * 1e3;
        done += 1;
        if !progress(done, total) {
            references.push(((*knob).to_string(), reference_img));
            return (report, references);
        }
        for s in all {
            let img = render_setting(scene, w, h, s, &mut renderer);
            let mut times = Vec::with_capacity(runs);
            for _ in 0..runs {
                let t = Instant::now();
                let again = render_setting(scene, w, h, s, &mut renderer);
                times.push(t.elapsed().as_secs_f64() * 1e3);
                debug_assert_eq!(again.len(), img.len());
            }
            let current = match s {
                Setting::Samples(n) => *n == 1,
                Setting::F32 => true,
                Setting::F64 => false,
                Setting::Depth(d) => *d == scene.effects.max_depth,
                Setting::Power(fast) => *fast == scene.render.quality.fast_power,
                Setting::Srgb(table) => *table == scene.render.quality.srgb_table,
                Setting::Path(fast) => *fast,
                Setting::Tessellation(k) => *k == 1.0,
                Setting::Shading(m) => *m == scene.render.shading,
                Setting::Central(step) => match step {
                    None => scene.render.normals.method == NormalMethod::Exact,
                    Some(h) => {
                        scene.render.normals.method == NormalMethod::Central
                            && *h == scene.render.normals.step
                    }
                },
            };
            // The srgb knob's images are display bytes already.
            let transfer = if *knob == "srgb" {
                Transfer::Linear
            } else {
                scene.render.transfer
            };
            report.rows.push(Row {
                knob: s.knob(),
                reference: desc.clone(),
                setting: s.name(),
                ms: Timing::of(times),
                error: error(&img, &reference_img, transfer),
                current,
            });
            done += 1;
            if !progress(done, total) {
                references.push(((*knob).to_string(), reference_img));
                return (report, references);
            }
        }
        references.push(((*knob).to_string(), reference_img));
    }
    (report, references)
}

/// Whether row `i` is on the Pareto front of its knob: no other setting
/// of the same knob is both faster and more accurate.
#[must_use]
pub fn on_pareto_front(rows: &[Row], i: usize) -> bool {
    let r = &rows[i];
    !rows.iter().enumerate().any(|(j, o)| {
        j != i
            && o.knob == r.knob
            && o.ms.median <= r.ms.median
            && o.error.rmse <= r.error.rmse
            && (o.ms.median < r.ms.median || o.error.rmse < r.error.rmse)
    })
}

/// One line about a setting compared with the knob's current setting:
/// "4 spp: 3.8x the time, RMSE down 71%".
#[must_use]
pub fn lesson_line(rows: &[Row], i: usize) -> String {
    let r = &rows[i];
    let Some(base) = rows.iter().find(|o| o.knob == r.knob && o.current) else {
        return r.setting.clone();
    };
    if std::ptr::eq(base, r) {
        return format!(
            "{}: the current setting, RMSE {:.4}",
            r.setting, r.error.rmse
        );
    }
    let time = r.ms.median / base.ms.median.max(1e-9);
    // A relative change means nothing next to an (almost) exact setting.
    if base.error.rmse < 1e-6 || r.error.rmse < 1e-6 {
        return format!(
            "{}: {time:.1}x the time, RMSE {:.2e} (the current {}: {:.2e})",
            r.setting, r.error.rmse, base.setting, base.error.rmse
        );
    }
    let change = 100.0 * (r.error.rmse - base.error.rmse) / base.error.rmse;
    let dir = if change <= 0.0 { "down" } else { "up" };
    format!(
        "{}: {time:.1}x the time, RMSE {dir} {:.0}%",
        r.setting,
        change.abs()
    )
}

/// A false-colour image of the per-pixel error (largest channel), scaled so
/// that `scale` (or more) is the brightest colour; RGBA8.
#[must_use]
pub fn heatmap(img: &[Vec3], reference: &[Vec3], scale: f32) -> Vec<u8> {
    let scale = if scale > 0.0 { scale } else { 1.0 };
    let mut out = Vec::with_capacity(img.len() * 4);
    for (a, b) in img.iter().zip(reference) {
        let e = (a.clamp(Vec3::ZERO, Vec3::ONE) - b.clamp(Vec3::ZERO, Vec3::ONE))
            .abs()
            .max_element();
        let t = (e / scale).clamp(0.0, 1.0);
        // A dark-blue -> magenta -> orange -> yellow ramp (like "inferno"),
        // readable with colour-vision deficiency because brightness rises.
        let c = ramp(t);
        out.extend_from_slice(&[c[0], c[1], c[2], 255]);
    }
    out
}

fn ramp(t: f32) -> [u8; 3] {
    const STOPS: [[f32; 3]; 5] = [
        [0.0, 0.0, 0.02],
        [0.26, 0.04, 0.41],
        [0.73, 0.21, 0.33],
        [0.98, 0.55, 0.04],
        [0.99, 1.0, 0.64],
    ];
    let x = t * 4.0;
    let i = (x as usize).min(3);
    let f = x - i as f32;
    let c: Vec<u8> = (0..3)
        .map(|k| ((STOPS[i][k] * (1.0 - f) + STOPS[i + 1][k] * f) * 255.0 + 0.5) as u8)
        .collect();
    [c[0], c[1], c[2]]
}
