//! The renderer: a plan, three passes, and a cache between them.
//!
//! ```text
//! primary pass   camera rays -> G-buffer (object, S, N, ray offset)      camera / objects / size changed
//! lighting pass  per planned light: L, N.L, R.V, shadow ray -> factors   lights' geometry / model changed
//! shade pass     material x light colour x factors -> linear I -> RGBA8  always (cheap)
//! ```
//!
//! Each pass reruns only when its inputs changed: moving a slider for `ks`
//! or a light's colour reruns only the shade pass; moving a point light
//! reruns the lighting and shade passes; orbiting the camera reruns all
//! three. [`Renderer`] keeps the buffers between frames (and allocates
//! nothing per frame once their size is settled).
//!
//! Every pixel is a pure function of the scene and the image size: rows
//! are shared among threads, but no value depends on which thread computed
//! it, so the output is identical for any thread count.
//!
//! The buffers are structures of arrays (one `Vec<f32>` per component).
//!
//! Two implementations of these passes exist, chosen with
//! [`Renderer::set_path`]:
//!
//! * [`RenderPath::Scalar`], the functions below: one pixel at a time,
//!   through the same [`surface`] and [`crate::pixel::shading`] functions the probe
//!   calls. This is the readable reference, and the probe's numbers are its
//!   numbers, bit for bit.
//! * [`RenderPath::Fast`] (the default), in [`fast`]: the same passes on
//!   packets of 16 pixels with SIMD instructions picked at run time. Its
//!   display bytes are within one code per channel of the scalar path's
//!   (`tests/fast.rs` checks every preset), at a fraction of the cost.

pub mod fast;
pub mod quality;
pub mod reference;
mod stats;
pub mod supersample;

pub use crate::pixel::plan::{Decision, Plan, PlannedLight};
pub use fast::SimdLevel;
pub use stats::{PassStats, RayCounts, Stats, TermCounts};

use crate::camera::View;
use crate::color;
use crate::pixel::shading::{self, LightFactors};
use crate::pixel::{gouraud, surface, trace};
use crate::scene::{Camera, Object, Scene};
use glam::Vec3;
use rayon::prelude::*;
use std::time::Instant;

/// Marks a G-buffer pixel whose ray hit nothing.
pub const MISS: u32 = u32::MAX;

/// The most memory the per-light cache of a frame may take: the lighting
/// pass keeps each light's factors per pixel (12 bytes on the scalar path,
/// about 8 on the fast path) so that a material edit re-shades without
/// lighting again. Past this size the lights are evaluated inside the shade
/// pass instead, one pixel at a time, and nothing per light is kept: memory
/// then no longer grows with the number of lights, and every frame lights
/// again. (At 640x480 the cache holds far more than the 16 lights a scene
/// may have; at 4096x2160 the fast path's holds 7.)
pub const LIGHT_CACHE_BYTES: usize = 512 << 20;

/// Bytes per pixel and light of the scalar path's cache ([`FactorBuffer`]).
const SCALAR_FACTOR_BYTES: usize = 12;
/// Bytes per pixel and light of the fast path's cache.
const FAST_FACTOR_BYTES: usize = 8;

/// Whether `lights` lights' factors for `pixels` pixels fit in `limit`
/// bytes at `per_light` bytes each.
fn cache_fits(lights: usize, pixels: usize, per_light: usize, limit: usize) -> bool {
    lights.saturating_mul(pixels).saturating_mul(per_light) <= limit
}

/// The primary pass's output, one entry per pixel, as structure of arrays.
#[derive(Clone, Debug, Default)]
pub struct GBuffer {
    /// Object index per pixel, [`MISS`] for background.
    pub object: Vec<u32>,
    /// S, x component.
    pub px: Vec<f32>,
    /// S, y component.
    pub py: Vec<f32>,
    /// S, z component.
    pub pz: Vec<f32>,
    /// N (facing the viewer), x component.
    pub nx: Vec<f32>,
    /// N, y component.
    pub ny: Vec<f32>,
    /// N, z component.
    pub nz: Vec<f32>,
    /// Offset for rays leaving S (see [`crate::geometry::leave`]).
    pub offset: Vec<f32>,
}

impl GBuffer {
    fn resize(&mut self, n: usize) {
        self.object.resize(n, MISS);
        for v in [
            &mut self.px,
            &mut self.py,
            &mut self.pz,
            &mut self.nx,
            &mut self.ny,
            &mut self.nz,
            &mut self.offset,
        ] {
            v.resize(n, 0.0);
        }
    }
}

/// Cached [`LightFactors`] of one planned light, per pixel.
#[derive(Clone, Debug, Default)]
pub struct FactorBuffer {
    /// `max(0, N.L)`.
    pub diffuse: Vec<f32>,
    /// `clamp(R.V, 0, 1)` (or N.H), 0 where N.L <= 0.
    pub spec_base: Vec<f32>,
    /// Attenuation times visibility.
    pub weight: Vec<f32>,
}

/// A rendered frame.
#[derive(Debug, Default)]
pub struct Frame {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// RGBA8, row by row from the top, alpha always 255.
    pub rgba: Vec<u8>,
    /// Linear intensities per pixel (only when [`Renderer::keep_linear`] is set).
    pub linear: Vec<Vec3>,
    /// What this frame computed.
    pub stats: Stats,
}

/// Cloned by hand for [`Clone::clone_from`]: the derived one would make a
/// new frame and drop the old, where this copies into the buffers the
/// target already has. The app copies every frame out of the renderer; a
/// fresh 4-8 MB buffer each time is an allocation and, whenever the
/// allocator maps new memory for it, a page fault per 4 KiB (when it
/// mapped every large block anew, a quarter of the CPU while the camera
/// was dragged).
impl Clone for Frame {
    fn clone(&self) -> Self {
        Self {
            width: self.width,
            height: self.height,
            rgba: self.rgba.clone(),
            linear: self.linear.clone(),
            stats: self.stats.clone(),
        }
    }

    fn clone_from(&mut self, source: &Self) {
        // Taken apart, so that a new field cannot be forgotten here.
        let Frame {
            width,
            height,
            rgba,
            linear,
            stats,
        } = source;
        self.width = *width;
        self.height = *height;
        self.rgba.clone_from(rgba);
        // Most frames keep no linear values: a big buffer left over from
        // one that did is let go, not kept for nothing.
        if linear.is_empty() {
            self.linear = Vec::new();
        } else {
            self.linear.clone_from(linear);
        }
        self.stats.clone_from(stats);
    }
}

impl Frame {
    /// The display bytes of pixel (x, y).
    #[must_use]
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 3] {
        let i = ((y * self.width + x) * 4) as usize;
        match self.rgba.get(i..i + 3) {
            Some(p) => [p[0], p[1], p[2]],
            None => [0, 0, 0],
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
struct GeometryKey {
    camera: Camera,
    objects: Vec<Object>,
    size: (u32, u32),
}

#[derive(Clone, Debug, PartialEq)]
struct LightingKey {
    lights: Vec<PlannedLight>,
    model: crate::scene::Model,
    specular: bool,
}

/// Which implementation of the passes a [`Renderer`] runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RenderPath {
    /// One pixel at a time through the probe's functions: the reference.
    Scalar,
    /// SIMD packets ([`fast`]): within one display code of the reference.
    #[default]
    Fast,
}

impl RenderPath {
    /// `"scalar"` or `"fast"`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            RenderPath::Scalar => "scalar",
            RenderPath::Fast => "fast",
        }
    }
}

/// A renderer with its caches and its own thread pool.
pub struct Renderer {
    pool: Option<rayon::ThreadPool>,
    threads: usize,
    /// Also keep the linear (unclamped) intensities in [`Frame::linear`].
    pub keep_linear: bool,
    path: RenderPath,
    simd: SimdLevel,
    /// Whether the last fast frame ran the hand-written kernel.
    hand_written: bool,
    gbuffer: GBuffer,
    factors: Vec<FactorBuffer>,
    fast_scene: fast::FastScene,
    fast: fast::FastBuffers,
    /// What the fast path's last shade pass used (for partial re-shades).
    fast_last: Option<fast::LastShade>,
    secondary: Vec<Vec3>,
    geometry_key: Option<GeometryKey>,
    lighting_key: Option<LightingKey>,
    /// The path whose buffers hold the cached passes.
    cached_path: Option<RenderPath>,
    /// Keep the re-shade cache (the light factors) with every frame; see
    /// [`Renderer::set_keep_cache`].
    keep_cache: bool,
    /// The last-level cache's size in bytes (see
    /// [`Renderer::set_llc_bytes`]).
    llc_bytes: usize,
    /// See [`Renderer::set_light_cache_bytes`].
    light_cache_bytes: usize,
    frame: Frame,
}

/// Where the secondary pass finds each pixel's object.
#[derive(Clone, Copy)]
enum ObjectIds<'a> {
    Scalar(&'a [u32]),
    Fast(&'a [u16]),
}

impl ObjectIds<'_> {
    fn get(&self, i: usize) -> Option<usize> {
        match *self {
            ObjectIds::Scalar(v) => v.get(i).filter(|&&o| o != MISS).map(|&o| o as usize),
            ObjectIds::Fast(v) => v
                .get(i)
                .filter(|&&o| o != fast::MISS16)
                .map(|&o| usize::from(o)),
        }
    }
}

type Run<'a> = &'a dyn Fn(&mut (dyn FnMut() + Send));

impl Default for Renderer {
    fn default() -> Self {
        Self::new(0)
    }
}

impl Renderer {
    /// A renderer using `threads` threads (0: one per core).
    #[must_use]
    pub fn new(threads: usize) -> Self {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .thread_name(|i| format!("lightlab-render-{i}"))
            .build()
            .ok();
        let threads = pool
            .as_ref()
            .map_or(1, rayon::ThreadPool::current_num_threads);
        Self {
            pool,
            threads,
            keep_linear: false,
            path: RenderPath::default(),
            simd: SimdLevel::detect(),
            hand_written: false,
            gbuffer: GBuffer::default(),
            factors: Vec::new(),
            fast_scene: fast::FastScene::default(),
            fast: fast::FastBuffers::default(),
            fast_last: None,
            secondary: Vec::new(),
            geometry_key: None,
            lighting_key: None,
            cached_path: None,
            keep_cache: true,
            llc_bytes: fast::last_level_cache_bytes().unwrap_or(0),
            light_cache_bytes: LIGHT_CACHE_BYTES,
            frame: Frame::default(),
        }
    }

    /// A renderer using `threads` threads and the given path.
    #[must_use]
    pub fn with_path(threads: usize, path: RenderPath) -> Self {
        let mut r = Self::new(threads);
        r.set_path(path);
        r
    }

    /// Chooses the implementation of the passes (the caches of the other
    /// one are dropped at the next frame).
    pub fn set_path(&mut self, path: RenderPath) {
        self.path = path;
    }

    /// The implementation chosen with [`Renderer::set_path`].
    #[must_use]
    pub fn path(&self) -> RenderPath {
        self.path
    }

    /// Chooses the fast path's kernels; a level this CPU cannot run falls
    /// back to the best one it can. Returns the level in use.
    pub fn set_simd(&mut self, level: SimdLevel) -> SimdLevel {
        self.simd = if level.available() {
            level
        } else {
            SimdLevel::detect()
        };
        self.simd
    }

    /// Whether frames keep the re-shade cache (`true`, the default).
    ///
    /// A frame of the fast path can store, per pixel and light, the factors
    /// that a material or light-colour edit re-shades from
    /// ([`fast::FastBuffers`]): with them, such an edit reruns only the
    /// shade pass. Storing them is a third of a full frame's memory traffic
    /// (at 1080p with two lights, 33 of 54 MB), and a frame that no edit
    /// follows does not need them: a frame of a camera or light drag, whose
    /// next frame moves again, or the one frame of `lightlab render`. With
    /// `false`, a frame shaded in the same pass as its lighting (no
    /// reflection or refraction; a hand-written kernel; at most 4 lights)
    /// stores no factors, only the image, the object ids and the hit
    /// distances (which a light move needs).
    ///
    /// The cache is then made when it is first needed: the next frame that
    /// could re-shade (an edit, or the same scene again, with `true`) reruns
    /// the lighting pass from the cached hits, and says so in its stats.
    /// The image is the same either way, byte for byte.
    pub fn set_keep_cache(&mut self, keep: bool) {
        self.keep_cache = keep;
    }

    /// Sets the most memory the per-light cache may take (default
    /// [`LIGHT_CACHE_BYTES`]); past it, lights are evaluated in the shade
    /// pass. The image is the same either way, byte for byte.
    pub fn set_light_cache_bytes(&mut self, bytes: usize) {
        self.light_cache_bytes = bytes;
    }

    /// Sets the size of the processor's last-level cache, in bytes, which
    /// decides how a frame writes its hit distances (read again by the next
    /// frame from the same hits: a light move, a first edit): with plain
    /// stores while the frame's image, object ids and distances take at most
    /// three quarters of it (the next frame then finds them in the cache),
    /// with streaming stores otherwise (which skip reading each line from
    /// memory first). Detected when the renderer is made (0 where the
    /// processor does not say: every frame streams); the image is the same
    /// either way, byte for byte.
    pub fn set_llc_bytes(&mut self, bytes: usize) {
        self.llc_bytes = bytes;
    }

    /// The last-level cache's size that [`Renderer::set_llc_bytes`] set
    /// or the processor reported (0: unknown).
    #[must_use]
    pub fn llc_bytes(&self) -> usize {
        self.llc_bytes
    }

    /// Makes the fast path run its generic packet kernels everywhere, even
    /// for the frames a hand-written kernel (AVX-512, AVX2) takes (`false`, the
    /// default: the hand-written one where it applies). Their frames are
    /// within one display code of each other (the hand-written kernel's
    /// square roots and divisions are estimates); this is for tests and for
    /// measuring what the hand-written kernel gains (`lightlab bench speed
    /// --generic-kernels`).
    pub fn set_generic_kernels(&mut self, on: bool) {
        self.fast_scene.generic_only = on;
    }

    /// Whether the last frame's fast passes ran a hand-written kernel
    /// (AVX-512 or AVX2; false after a scalar frame or one of the generic kernels).
    #[must_use]
    pub fn hand_written(&self) -> bool {
        self.hand_written && self.cached_path == Some(RenderPath::Fast)
    }

    /// The fast path's kernels (detected at construction).
    #[must_use]
    pub fn simd(&self) -> SimdLevel {
        self.simd
    }

    /// Bytes held by the caches and the frame (for memory budgets).
    #[must_use]
    pub fn cache_bytes(&self) -> usize {
        let g = &self.gbuffer;
        let gb = g.object.capacity() * 4
            + (g.px.capacity()
                + g.py.capacity()
                + g.pz.capacity()
                + g.nx.capacity()
                + g.ny.capacity()
                + g.nz.capacity()
                + g.offset.capacity())
                * 4;
        let fac: usize = self
            .factors
            .iter()
            .map(|f| (f.diffuse.capacity() + f.spec_base.capacity() + f.weight.capacity()) * 4)
            .sum();
        gb + fac
            + self.fast.bytes()
            + self.secondary.capacity() * 12
            + self.frame.rgba.capacity()
            + self.frame.linear.capacity() * 12
    }

    /// The number of threads rendering uses.
    #[must_use]
    pub fn threads(&self) -> usize {
        self.threads
    }

    /// Forgets every cache, so the next frame runs every pass.
    pub fn invalidate(&mut self) {
        self.geometry_key = None;
        self.lighting_key = None;
        self.fast_last = None;
    }

    /// The G-buffer of the last frame (scalar path only; empty after a
    /// frame of the fast path, which keeps [`fast::FastBuffers`] instead).
    #[must_use]
    pub fn gbuffer(&self) -> &GBuffer {
        &self.gbuffer
    }

    /// The last frame.
    #[must_use]
    pub fn frame(&self) -> &Frame {
        &self.frame
    }

    /// Renders `scene` at `width` x `height`, rerunning only the passes whose
    /// inputs changed since the last call.
    ///
    /// This is the pass engine: one f32 sample per pixel on this renderer's
    /// path, whatever the scene's `[quality]` says. For the frame the scene
    /// asks for, call [`quality::render_frame`] with this renderer (or
    /// [`render`] for a one-off frame).
    pub fn render(&mut self, scene: &Scene, width: u32, height: u32) -> &Frame {
        let width = width.max(1);
        let height = height.max(1);
        let plan = Plan::for_scene(scene);
        let mut stats = Stats::new(width, height, self.threads, &plan);
        let n = (width as usize) * (height as usize);
        let view = View::new(&scene.camera, width, height);

        let gkey = GeometryKey {
            camera: scene.camera,
            objects: scene.objects.to_vec(),
            size: (width, height),
        };
        let lkey = LightingKey {
            lights: plan.lights.clone(),
            model: plan.model,
            specular: plan.terms.specular,
        };
        // The fast path keeps its per-light cache whenever more than the
        // four lights its fused kernel holds in registers are planned.
        let fast_fits = plan.lights.len() <= 4
            || cache_fits(
                plan.lights.len(),
                n,
                FAST_FACTOR_BYTES,
                self.light_cache_bytes,
            );
        let fast = self.path == RenderPath::Fast
            && fast_fits
            && self.fast_scene.prepare(scene, &plan, &view);
        let used = if fast {
            RenderPath::Fast
        } else {
            RenderPath::Scalar
        };
        stats.path = if fast {
            format!("fast ({})", self.simd.name())
        } else if !cache_fits(
            plan.lights.len(),
            n,
            SCALAR_FACTOR_BYTES,
            self.light_cache_bytes,
        ) {
            format!(
                "scalar (lights evaluated in the shade pass: {} lights x {n} pixels would \
                 need more than the {} KiB light cache)",
                plan.lights.len(),
                self.light_cache_bytes >> 10
            )
        } else if self.path == RenderPath::Fast && scene.objects.len() > fast::MAX_OBJECTS {
            format!(
                "scalar ({} objects: past {}, the scalar path's BVH asks fewer of them per ray)",
                scene.objects.len(),
                fast::MAX_OBJECTS
            )
        } else if self.path == RenderPath::Fast && !fast_fits {
            format!(
                "scalar ({} lights x {n} pixels do not fit the fast path's {} KiB light cache)",
                plan.lights.len(),
                self.light_cache_bytes >> 10
            )
        } else {
            "scalar".to_string()
        };
        let recast = self.geometry_key.as_ref() != Some(&gkey) || self.cached_path != Some(used);
        let relight = recast || self.lighting_key.as_ref() != Some(&lkey);
        if recast {
            // Only one path's caches are kept.
            if fast {
                self.gbuffer = GBuffer::default();
                self.factors = Vec::new();
            } else {
                self.fast.release();
                self.fast_last = None;
            }
        }

        self.frame.width = width;
        self.frame.height = height;
        // (A larger frame's pixels are all drawn anew: its buffer is made
        // afresh, on huge pages, as the cache's are.)
        fast::fit(&mut self.frame.rgba, n * 4, 255);
        if self.keep_linear {
            self.frame.linear.resize(n, Vec3::ZERO);
        } else {
            self.frame.linear = Vec::new();
        }

        let pool = self.pool.take();
        let run = |f: &mut (dyn FnMut() + Send)| match &pool {
            Some(p) => p.install(f),
            None => f(),
        };
        if fast {
            self.fast_passes(scene, &plan, &view, &mut stats, recast, relight, &run);
        } else {
            self.scalar_passes(scene, &plan, &view, &mut stats, recast, relight, &run);
        }
        self.pool = pool;
        if recast {
            self.geometry_key = Some(gkey);
            self.cached_path = Some(used);
        }
        if relight {
            self.lighting_key = Some(lkey);
        }
        self.frame.stats = stats;
        &self.frame
    }

    /// The reference passes, one pixel at a time.
    #[allow(clippy::too_many_arguments)]
    fn scalar_passes(
        &mut self,
        scene: &Scene,
        plan: &Plan,
        view: &View,
        stats: &mut Stats,
        recast: bool,
        relight: bool,
        run: Run<'_>,
    ) {
        let n = (view.width as usize) * (view.height as usize);
        if recast {
            let t0 = Instant::now();
            self.gbuffer.resize(n);
            let mut hits = 0u64;
            run(&mut || hits = primary_pass(&mut self.gbuffer, scene, view));
            stats.rays.primary = n as u64;
            stats.hit_pixels = hits;
            stats.pass("primary", true, t0, "camera, objects or size changed");
        } else {
            stats.hit_pixels = self.gbuffer.object.iter().filter(|&&o| o != MISS).count() as u64;
            stats.skip("primary", "cached: camera, objects and size unchanged");
        }

        // Too many lights for the cache: they are evaluated in the shade
        // pass (below), and nothing per light is kept.
        let streamed = !cache_fits(
            plan.lights.len(),
            n,
            SCALAR_FACTOR_BYTES,
            self.light_cache_bytes,
        );
        if streamed {
            self.factors = Vec::new();
            stats.skip(
                "lighting",
                "fused into the shade pass: too many lights x pixels for the light cache",
            );
        } else if relight {
            let t0 = Instant::now();
            self.factors
                .resize_with(plan.lights.len(), FactorBuffer::default);
            let mut counts = (0u64, 0u64);
            for (buf, planned) in self.factors.iter_mut().zip(&plan.lights) {
                let gb = &self.gbuffer;
                let c = &mut counts;
                run(&mut || {
                    let r = lighting_pass(buf, gb, scene, planned, plan, view);
                    c.0 += r.0;
                    c.1 += r.1;
                });
            }
            stats.rays.shadow = counts.0;
            stats.light_evaluations = counts.1;
            stats.pass(
                "lighting",
                !plan.lights.is_empty(),
                t0,
                lighting_why(plan, recast),
            );
        } else {
            stats.skip("lighting", "cached: no light moved");
        }

        Self::secondary_step(
            &mut self.secondary,
            scene,
            plan,
            view,
            stats,
            ObjectIds::Scalar(&self.gbuffer.object),
            run,
        );

        let t0 = Instant::now();
        let mut counts = TermCounts::default();
        {
            let frame = &mut self.frame;
            let gb = &self.gbuffer;
            let factors = if streamed {
                Factors::Live
            } else {
                Factors::Cached(&self.factors)
            };
            let secondary = &self.secondary;
            let c = &mut counts;
            run(&mut || *c = shade_pass(frame, gb, factors, secondary, scene, plan, view));
        }
        if streamed {
            stats.light_evaluations = counts.light_evaluations;
        }
        stats.non_finite = counts.non_finite;
        stats.rays.shadow += counts.shadow_rays;
        stats.terms = counts;
        stats.pass("shade", true, t0, "material and light colours applied");
    }

    /// Reflection and refraction (scalar on both paths): they depend on every
    /// material and light, so this pass reruns every frame, but only when the
    /// plan has it and only for pixels whose material has kr or kt.
    fn secondary_step(
        secondary: &mut Vec<Vec3>,
        scene: &Scene,
        plan: &Plan,
        view: &View,
        stats: &mut Stats,
        ids: ObjectIds<'_>,
        run: Run<'_>,
    ) {
        let n = (view.width as usize) * (view.height as usize);
        if plan.secondary {
            let t0 = Instant::now();
            secondary.resize(n, Vec3::ZERO);
            let mut rays = RayCounts::default();
            {
                let buf = &mut *secondary;
                let r = &mut rays;
                run(&mut || *r = secondary_pass(buf, ids, scene, plan, view));
            }
            stats.rays.reflection = rays.reflection;
            stats.rays.refraction = rays.refraction;
            stats.rays.budget_cut = rays.budget_cut;
            stats.rays.shadow += rays.shadow;
            stats.pass(
                "secondary",
                true,
                t0,
                "a material has kr or kt, max_depth > 0",
            );
        } else {
            *secondary = Vec::new();
            stats.skip(
                "secondary",
                if scene.effects.max_depth == 0 {
                    "[effects] max_depth = 0"
                } else {
                    "no material has kr or kt > 0"
                },
            );
        }
    }

    /// The colour re-shade ([`fast::colour_pass`], which checks that the
    /// stored specular powers hold; the caller checked that only colours
    /// changed since the last frame): the last frame's counts, or `None`
    /// (the frame is to be shaded in full).
    fn colour_pass(
        &mut self,
        scene: &Scene,
        plan: &Plan,
        view: &View,
        fuse: bool,
        run: Run<'_>,
    ) -> Option<fast::RowCounts> {
        let last = self.fast_last.as_ref()?;
        if !fuse {
            return None;
        }
        let counts = last.counts;
        let fs = &fast::Ctx {
            fs: &self.fast_scene,
            scene,
            plan,
            view,
        };
        let (level, bufs, frame) = (self.simd, &self.fast, &mut self.frame);
        let mut done = false;
        run(&mut || done = fast::colour_pass(level, fs, bufs, &mut frame.rgba));
        done.then_some(counts)
    }

    /// The same passes on SIMD packets ([`fast`]). Without reflection or
    /// refraction (and without [`Renderer::keep_linear`]) the shading is
    /// fused into the packet loop of the primary or lighting pass.
    #[allow(clippy::too_many_arguments)]
    fn fast_passes(
        &mut self,
        scene: &Scene,
        plan: &Plan,
        view: &View,
        stats: &mut Stats,
        recast: bool,
        relight: bool,
        run: Run<'_>,
    ) {
        let n = (view.width as usize) * (view.height as usize);
        let fuse = !plan.secondary && !self.keep_linear;
        // Same hits and the last frame's background colour: its background
        // pixels stand, and the passes below write only packets that show
        // an object (a sky is often half the frame).
        let keep_background = !recast
            && fuse
            && self
                .fast_last
                .as_ref()
                .is_some_and(|l| l.background_rgba() == self.fast_scene.background_rgba);
        self.fast_scene.keep_background = keep_background;
        // The image (4 bytes a pixel), the ids (2) and the distances (4).
        self.fast_scene.stream_hits = n.saturating_mul(10) > self.llc_bytes / 4 * 3;
        let kept = if keep_background {
            "; background pixels kept"
        } else {
            ""
        };
        let fs = &fast::Ctx {
            fs: &self.fast_scene,
            scene,
            plan,
            view,
        };
        let level = self.simd;
        self.hand_written = fast::hand_written(level, fs);
        // The light factors the last frame did not keep (see
        // `set_keep_cache`): this frame lights the cached hits again.
        let unkept = !recast && !self.fast.factors_kept();
        let moved = relight;
        let relight = relight || unkept;
        // Whether this frame keeps them: always, unless it is shaded in the
        // lighting pass by a kernel that then needs no factor from memory.
        let store =
            self.keep_cache || !(fuse && self.hand_written && fast::shades_without_cache(fs));
        let mut shaded = None;
        if relight {
            let t0 = Instant::now();
            let bufs = &mut self.fast;
            bufs.fit(n, fs.planes.max(1), recast, store);
            let rgba = &mut self.frame.rgba;
            let mut counts = fast::RowCounts::default();
            {
                let c = &mut counts;
                run(&mut || {
                    *c = fast::geometry_pass(
                        level,
                        fs,
                        bufs,
                        (recast, store),
                        fuse.then_some(&mut rgba[..]),
                    );
                });
            }
            if recast {
                bufs.hits = counts.hits;
                stats.rays.primary = n as u64;
            }
            stats.hit_pixels = bufs.hits;
            stats.rays.shadow = counts.shadow_rays;
            stats.light_evaluations = counts.evals;
            let fused = match (fuse, store) {
                (true, true) => " (lighting and shade fused in)",
                (true, false) => " (lighting and shade fused in; no re-shade cache kept)",
                _ => " (lighting fused in)",
            };
            if recast {
                stats.pass(
                    "primary",
                    true,
                    t0,
                    &format!("camera, objects or size changed{fused}"),
                );
                stats.pass(
                    "lighting",
                    !plan.lights.is_empty(),
                    Instant::now(),
                    "fused into the primary pass",
                );
            } else {
                stats.skip("primary", "cached: camera, objects and size unchanged");
                let why = if moved {
                    lighting_why(plan, recast)
                } else {
                    "the re-shade cache, which the last frame did not keep"
                };
                let why = match (fuse, store) {
                    (true, true) => format!("{why} (shade fused in)"),
                    (true, false) => format!("{why} (shade fused in; no re-shade cache kept)"),
                    _ => why.to_string(),
                };
                stats.pass(
                    "lighting",
                    !plan.lights.is_empty(),
                    t0,
                    &format!("{why}{kept}"),
                );
            }
            if fuse {
                shaded = Some(counts);
            }
        } else {
            stats.hit_pixels = self.fast.hits;
            stats.skip("primary", "cached: camera, objects and size unchanged");
            stats.skip("lighting", "cached: no light moved");
        }

        Self::secondary_step(
            &mut self.secondary,
            scene,
            plan,
            view,
            stats,
            ObjectIds::Fast(&self.fast.obj),
            run,
        );

        // A material edit with nothing else changed: only the packets that
        // show an edited object are shaded again; the counts stay.
        let partial = match (&self.fast_last, shaded.is_none() && fuse) {
            (Some(last), true) => self
                .fast_scene
                .changed_since(last)
                .map(|d| (d, last.counts)),
            _ => None,
        };
        let all = if self.fast_scene.objects.len() >= 64 {
            u64::MAX
        } else {
            (1u64 << self.fast_scene.objects.len()) - 1
        };
        // The stored specular powers hold while only colours change.
        let colours_only = self
            .fast_last
            .as_ref()
            .is_some_and(|l| self.fast_scene.colours_only_since(l));
        if !colours_only {
            self.fast.forget_powers();
        }
        let t0_shade = Instant::now();
        let counts = if let Some(c) = shaded {
            stats.pass(
                "shade",
                true,
                Instant::now(),
                "fused into the previous pass",
            );
            c
        } else if let Some((dirty, last_counts)) = partial.filter(|&(d, _)| d != all) {
            let t0 = Instant::now();
            if dirty != 0 {
                self.fast_scene.dirty = dirty;
                let fs = &fast::Ctx {
                    fs: &self.fast_scene,
                    scene,
                    plan,
                    view,
                };
                let bufs = &mut self.fast;
                let frame = &mut self.frame;
                run(&mut || {
                    // (Without the powers: this pass leaves the other
                    // objects' pixels, and so their powers, alone.)
                    fast::shade_pass(level, fs, bufs, &[], &mut frame.rgba, &mut [], false);
                });
                self.fast_scene.dirty = 0;
            }
            stats.pass(
                "shade",
                true,
                t0,
                if dirty == 0 {
                    "nothing changed: the last frame's pixels stand"
                } else {
                    "only the pixels of the edited materials"
                },
            );
            last_counts
        } else if let Some(last_counts) = colours_only
            .then(|| self.colour_pass(scene, plan, view, fuse, run))
            .flatten()
        {
            stats.pass(
                "shade",
                true,
                t0_shade,
                &format!("only colours changed: applied to the stored factors and powers{kept}"),
            );
            last_counts
        } else {
            let t0 = Instant::now();
            let mut counts = fast::RowCounts::default();
            {
                let fs = &fast::Ctx {
                    fs: &self.fast_scene,
                    scene,
                    plan,
                    view,
                };
                // A hand-written kernel keeps the specular powers for the
                // colour edits that usually follow (a light's slider).
                let keep_powers = fuse && self.hand_written;
                let bufs = &mut self.fast;
                let secondary = &self.secondary;
                let frame = &mut self.frame;
                let c = &mut counts;
                run(&mut || {
                    *c = fast::shade_pass(
                        level,
                        fs,
                        bufs,
                        secondary,
                        &mut frame.rgba,
                        &mut frame.linear,
                        keep_powers,
                    );
                });
            }
            stats.pass(
                "shade",
                true,
                t0,
                &format!("material and light colours applied{kept}"),
            );
            counts
        };
        self.fast_scene.keep_background = false;
        if fuse {
            self.fast_scene.remember(&mut self.fast_last, counts);
        } else {
            self.fast_last = None;
        }
        stats.terms = TermCounts {
            ambient: counts.ambient,
            diffuse: counts.diffuse,
            specular: counts.specular,
            non_finite: counts.non_finite,
            shadow_rays: 0,
            light_evaluations: 0,
        };
        stats.non_finite = counts.non_finite;
    }
}

fn lighting_why(plan: &Plan, recast: bool) -> &'static str {
    if plan.lights.is_empty() {
        "no light to evaluate"
    } else if recast {
        "new G-buffer"
    } else {
        "a light's position, direction or set changed"
    }
}

/// The picture of `scene`: one frame from scratch, honouring everything
/// the scene asks for, its `[quality]` table included (`samples`,
/// `arithmetic`, `fast_power`, `srgb_table`). This is the entry point for
/// a picture rendered once (a quiz's pictures, a test's frame).
///
/// It is [`quality::render_frame`] with a fresh renderer (one thread per
/// core). Code that renders frame after frame (the app's worker, `lightlab
/// render`) keeps a [`Renderer`] and calls `quality::render_frame` (or
/// `render_frame_into`) itself, so the passes' caches carry over; the
/// frames are the same.
///
/// [`Renderer::render`] is the engine underneath, not an entry point: the
/// cached passes at one f32 sample per pixel, on the path the renderer is
/// set to. It does not look at `samples` or `arithmetic`, and on the fast
/// path not at `fast_power` or `srgb_table`; `quality::render_frame`
/// honours them by picking the path or the supersampling or f64 renderer.
#[must_use]
pub fn render(scene: &Scene, width: u32, height: u32) -> Frame {
    quality::render_frame(&mut Renderer::new(0), scene, width, height)
}

/// Casts one ray per pixel; returns the number of hit pixels.
fn primary_pass(gb: &mut GBuffer, scene: &Scene, view: &View) -> u64 {
    let w = view.width as usize;
    let rows = gb
        .object
        .par_chunks_mut(w)
        .zip(gb.px.par_chunks_mut(w))
        .zip(gb.py.par_chunks_mut(w))
        .zip(gb.pz.par_chunks_mut(w))
        .zip(gb.nx.par_chunks_mut(w))
        .zip(gb.ny.par_chunks_mut(w))
        .zip(gb.nz.par_chunks_mut(w))
        .zip(gb.offset.par_chunks_mut(w))
        .enumerate();
    rows.map(|(y, (((((((obj, px), py), pz), nx), ny), nz), off))| {
        let mut hits = 0u64;
        for x in 0..w {
            let ray = view.ray(x as u32, y as u32);
            match surface::surface_at(scene, view.eye, &ray) {
                Some(sp) => {
                    obj[x] = sp.object as u32;
                    px[x] = sp.point.x;
                    py[x] = sp.point.y;
                    pz[x] = sp.point.z;
                    nx[x] = sp.normal.x;
                    ny[x] = sp.normal.y;
                    nz[x] = sp.normal.z;
                    off[x] = sp.offset;
                    hits += 1;
                }
                None => obj[x] = MISS,
            }
        }
        hits
    })
    .sum()
}

/// Evaluates one light at every hit pixel; returns (shadow rays, evaluations).
fn lighting_pass(
    buf: &mut FactorBuffer,
    gb: &GBuffer,
    scene: &Scene,
    planned: &PlannedLight,
    plan: &Plan,
    view: &View,
) -> (u64, u64) {
    let n = gb.object.len();
    let w = view.width as usize;
    buf.diffuse.resize(n, 0.0);
    buf.spec_base.resize(n, 0.0);
    buf.weight.resize(n, 0.0);
    buf.diffuse
        .par_chunks_mut(w)
        .zip(buf.spec_base.par_chunks_mut(w))
        .zip(buf.weight.par_chunks_mut(w))
        .enumerate()
        .map(|(y, ((dif, spec), wt))| {
            let mut shadow_rays = 0u64;
            let mut evals = 0u64;
            for x in 0..w {
                let i = y * w + x;
                if gb.object[i] == MISS {
                    continue;
                }
                let (f, shadow, eval) = factors_at(gb, i, (x, y), scene, planned, plan, view);
                shadow_rays += u64::from(shadow);
                evals += u64::from(eval);
                dif[x] = f.diffuse;
                spec[x] = f.spec_base;
                wt[x] = f.weight;
            }
            (shadow_rays, evals)
        })
        .reduce(|| (0, 0), |a, b| (a.0 + b.0, a.1 + b.1))
}

/// One light's factors at G-buffer pixel `i` (at `(x, y)`), as the
/// lighting pass caches them (the specular base is 0 when the specular term
/// is not planned), with whether a shadow ray was cast and whether the
/// light was evaluated.
fn factors_at(
    gb: &GBuffer,
    i: usize,
    (x, y): (usize, usize),
    scene: &Scene,
    planned: &PlannedLight,
    plan: &Plan,
    view: &View,
) -> (LightFactors, bool, bool) {
    let point = Vec3::new(gb.px[i], gb.py[i], gb.pz[i]);
    let normal = Vec3::new(gb.nx[i], gb.ny[i], gb.nz[i]);
    let v = surface::view_vector(view.eye, point, || view.ray(x as u32, y as u32).dir);
    match surface::evaluate_light(scene, planned, plan.model, point, normal, v, gb.offset[i]) {
        Some(e) => {
            let mut f = e.geometry.factors;
            if !plan.terms.specular {
                f.spec_base = 0.0;
            }
            (f, e.shadow_ray, true)
        }
        None => (LightFactors::default(), false, false),
    }
}

/// Where the shade pass finds each light's factors.
#[derive(Clone, Copy)]
enum Factors<'a> {
    /// In the lighting pass's cache, one buffer per planned light.
    Cached(&'a [FactorBuffer]),
    /// Nowhere: each pixel evaluates every light itself (too many lights
    /// for [`LIGHT_CACHE_BYTES`]).
    Live,
}

/// Traces mirror and refraction rays from the pixels whose material needs
/// them; returns the rays cast.
fn secondary_pass(
    buf: &mut [Vec3],
    ids: ObjectIds<'_>,
    scene: &Scene,
    plan: &Plan,
    view: &View,
) -> RayCounts {
    let w = view.width as usize;
    let needs: Vec<bool> = (0..scene.objects.len())
        .map(|i| {
            let m = scene.material_of(i);
            m.kr > 0.0 || m.kt > 0.0
        })
        .collect();
    buf.par_chunks_mut(w)
        .enumerate()
        .map(|(y, row)| {
            let mut counts = RayCounts::default();
            for (x, out) in row.iter_mut().enumerate() {
                *out = Vec3::ZERO;
                let Some(o) = ids.get(y * w + x) else {
                    continue;
                };
                if !needs.get(o).copied().unwrap_or(false) {
                    continue;
                }
                // The same primary ray as the G-buffer's, re-cast for the
                // few pixels that need the full hit record.
                let ray = view.ray(x as u32, y as u32);
                if let Some(sp) = surface::surface_at(scene, view.eye, &ray) {
                    let s = trace::secondary_of_primary(scene, plan, &sp, ray.dir, &mut counts);
                    *out = Vec3::from(s.color);
                }
            }
            counts
        })
        .reduce(RayCounts::default, RayCounts::merged)
}

/// Applies materials and light colours to the cached factors.
fn shade_pass(
    frame: &mut Frame,
    gb: &GBuffer,
    factors: Factors<'_>,
    secondary: &[Vec3],
    scene: &Scene,
    plan: &Plan,
    view: &View,
) -> TermCounts {
    let w = frame.width as usize;
    let transfer = scene.render.transfer;
    let ia = shading::ambient_strength(&scene.lights);
    let background = color::to_rgb8(scene.render.background, transfer);
    let bg_linear = scene.render.background;
    let materials: Vec<&crate::scene::Material> = (0..scene.objects.len())
        .map(|i| scene.material_of(i))
        .collect();
    let strengths: Vec<Vec3> = plan
        .lights
        .iter()
        .map(|p| {
            scene
                .lights
                .get(p.index)
                .map_or(Vec3::ZERO, shading::strength)
        })
        .collect();
    let terms = plan.terms;
    let fast_power = scene.render.quality.fast_power;
    let srgb_table = scene.render.quality.srgb_table;
    let shade_row = |y: usize, row: &mut [u8], mut lin: Option<&mut [Vec3]>| {
        let mut c = TermCounts::default();
        for x in 0..w {
            let i = y * w + x;
            let o = gb.object[i];
            let (rgb, value) = if o == MISS {
                (background, bg_linear)
            } else {
                let gouraud = if plan.gouraud && scene.gouraud_mesh(o as usize).is_some() {
                    // Gouraud pixels blend the colours lit at their
                    // triangle's corners; the ray is cast again for the
                    // triangle and the barycentric weights (the G-buffer
                    // keeps neither).
                    let ray = view.ray(x as u32, y as u32);
                    surface::surface_at(scene, view.eye, &ray)
                        .and_then(|sp| gouraud::shade_point(scene, plan, &sp, view.eye))
                } else {
                    None
                };
                let mut value = if let Some(g) = gouraud {
                    c.shadow_rays += g.shadow_rays;
                    c.ambient += u64::from(terms.ambient) * 3;
                    g.color
                } else {
                    let m = materials
                        .get(o as usize)
                        .copied()
                        .unwrap_or_else(|| scene.material_of(0));
                    let mut value = shading::ambient(m, ia, terms);
                    c.ambient += u64::from(terms.ambient);
                    for (k, (planned, &s)) in plan.lights.iter().zip(&strengths).enumerate() {
                        let f = match factors {
                            Factors::Cached(bufs) => {
                                let Some(fb) = bufs.get(k) else {
                                    break;
                                };
                                LightFactors {
                                    diffuse: fb.diffuse[i],
                                    spec_base: fb.spec_base[i],
                                    weight: fb.weight[i],
                                }
                            }
                            Factors::Live => {
                                let (f, shadow, eval) =
                                    factors_at(gb, i, (x, y), scene, planned, plan, view);
                                c.shadow_rays += u64::from(shadow);
                                c.light_evaluations += u64::from(eval);
                                f
                            }
                        };
                        c.count(m, f, terms);
                        value = shading::accumulate(
                            value,
                            shading::contribution_with(m, s, f, terms, fast_power),
                        );
                    }
                    value
                };
                if let Some(&s) = secondary.get(i) {
                    value = shading::add_sat(value, s);
                }
                if !value.is_finite() {
                    c.non_finite += 1;
                }
                (color::to_rgb8_with(value, transfer, srgb_table), value)
            };
            row[x * 4..x * 4 + 3].copy_from_slice(&rgb);
            row[x * 4 + 3] = 255;
            if let Some(l) = lin.as_deref_mut() {
                l[x] = value;
            }
        }
        c
    };
    if frame.linear.is_empty() {
        frame
            .rgba
            .par_chunks_mut(w * 4)
            .enumerate()
            .map(|(y, row)| shade_row(y, row, None))
            .reduce(TermCounts::default, TermCounts::merged)
    } else {
        frame
            .rgba
            .par_chunks_mut(w * 4)
            .zip(frame.linear.par_chunks_mut(w))
            .enumerate()
            .map(|(y, (row, lin))| shade_row(y, row, Some(lin)))
            .reduce(TermCounts::default, TermCounts::merged)
    }
}
