//! The fast path: the same frame as the scalar passes, computed in packets
//! of 16 pixels with SIMD instructions chosen at run time.
//!
//! The scalar passes in `render/mod.rs` are the readable reference: one
//! pixel at a time, in `f64` where the geometry needs it, through the very
//! functions the probe calls. This module computes the same image within
//! one display code per channel (`tests/fast.rs` checks every preset), at a
//! fraction of the cost (`docs/performance.md` has the figures):
//!
//! * **Packets, not pixels.** A row is cut into packets of `W` lanes
//!   (16: one AVX-512 register, two AVX2 or four SSE2 ones). Every lane
//!   runs the same straight-line code; `if`s become masked selects
//!   ([`simd`]), and only whole packets branch (an object no lane hits is
//!   skipped, a packet that is all background is written at once; in the
//!   hand-written kernels a packet outside every object's reach in its row
//!   is known to be background before its rays are computed: `Reach`).
//! * **`f64` once per frame, `f32` per pixel.** Everything a primary ray
//!   shares with the others (for a sphere `f = Q - C` and `c = |f|^2 - r^2`,
//!   for a plane the numerator of `t`) is computed in `f64` when the frame
//!   starts, so a camera one unit above a sphere of radius 1e6 keeps its
//!   digits; per pixel the arithmetic is `f32`, with the same cancellation-free
//!   formulas as [`crate::geometry`] and the same re-projection of hit points.
//! * **No libm per pixel.** Powers `x^n` are repeated squarings for an
//!   integer `n` (`x^32`: five multiplications) and `exp2(n log2 x)` for
//!   any other, the sRGB curve `exp2(log2(v) / 2.4)`, with short
//!   polynomials ([`math`], [`math::Power`]).
//! * **A cache made for re-shading.** The lighting pass stores, per pixel
//!   and light, `N.L` times the light's weight and the specular base
//!   (`R.V` or `N.H`; and the weight itself for attenuated lights), not S
//!   and N: a material or light-colour edit then costs one multiply-add and
//!   one power per light and pixel. Object ids are `u16`, the primary hit
//!   distance `t` is kept so that moving a light does not recast rays. A
//!   frame that no edit follows (a drag's) keeps the ids and distances but
//!   no factors ([`crate::render::Renderer::set_keep_cache`]).
//! * **Fused passes.** When nothing has to happen between them (no
//!   reflection or refraction), the primary, lighting and shade passes run in
//!   one packet loop, so the factors are read back from L1, not from memory.
//! * **Run-time dispatch** (`dispatch`) picks AVX-512, AVX2 + FMA or the
//!   baseline kernels; the shipped binary stays generic.
//! * **Hand-written kernels for AVX-512 and AVX2**, their packets written
//!   once in `packets.rs`, generic over a lane trait (`vector.rs`) that
//!   `avx512.rs` and `avx2.rs` implement with their instructions, for the
//!   commonest frames (spheres and planes, up to 8 lights, no shadows):
//!   within one display code of the generic kernels, and faster than them
//!   (`lightlab bench speed --generic-kernels` measures the difference; see
//!   `avx512.rs` for why).
//!
//! Reflection and refraction stay on the scalar secondary pass, which the
//! fast shade pass adds in. Scenes the fast path does not take (more than
//! 65534 objects, or magnitudes beyond 1e15 whose squares would overflow
//! `f32`) are rendered by the scalar passes; [`crate::render::Stats::path`]
//! says which path made a frame.

#[cfg(target_arch = "x86_64")]
mod avx2;
#[cfg(target_arch = "x86_64")]
mod avx512;
mod dispatch;
mod kernel;
#[cfg(target_arch = "x86_64")]
mod lanes;
pub mod math;
#[cfg(target_arch = "x86_64")]
mod packets;
mod pages;
pub mod simd;
#[cfg(target_arch = "x86_64")]
mod vector;

pub use dispatch::last_level_cache_bytes;
pub use kernel::MISS16;

/// The most objects a scene may have for the fast path, which asks every
/// object for every packet; a scene with more goes to the scalar path,
/// which finds hits through a BVH ([`crate::geometry::accel`]). (Far below
/// the `u16` object ids' limit.)
pub const MAX_OBJECTS: usize = crate::geometry::accel::MIN_OBJECTS;

use crate::camera::View;
use crate::color;
use crate::pixel::plan::Plan;
use crate::pixel::shading;
use crate::scene::{LightKind, Model, Scene, Shape, Transfer};
use glam::{DVec3, Vec3};
use rayon::prelude::*;

/// Which kernels the fast path runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SimdLevel {
    /// The target's baseline (SSE2 on x86-64): packets of 16 lanes, four
    /// 128-bit registers per value, no FMA.
    Baseline,
    /// AVX2 and FMA: packets of 16 lanes, two 256-bit registers per value.
    Avx2,
    /// AVX-512 (F, BW, DQ, VL): packets of 16 lanes, one 512-bit register
    /// per value.
    Avx512,
}

impl SimdLevel {
    /// The best level this CPU supports.
    #[must_use]
    pub fn detect() -> Self {
        [SimdLevel::Avx512, SimdLevel::Avx2]
            .into_iter()
            .find(|&l| dispatch::available(l))
            .unwrap_or(SimdLevel::Baseline)
    }

    /// Whether this CPU can run the kernels of this level.
    #[must_use]
    pub fn available(self) -> bool {
        dispatch::available(self)
    }

    /// `"avx512"`, `"avx2"` or `"baseline"`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            SimdLevel::Baseline => "baseline",
            SimdLevel::Avx2 => "avx2",
            SimdLevel::Avx512 => "avx512",
        }
    }

    /// Lanes per packet of this level's vectors: the hand-written kernels'
    /// packets, and the most objects their table lookups cover (the generic
    /// kernels run packets of 16 on every level).
    #[must_use]
    pub fn lanes(self) -> usize {
        match self {
            SimdLevel::Avx512 => 16,
            _ => 8,
        }
    }
}

/// What one row (or a whole pass) counted.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RowCounts {
    /// Pixels whose primary ray hit.
    pub hits: u64,
    /// Shadow rays cast.
    pub shadow_rays: u64,
    /// Light evaluations (hit pixels x planned lights).
    pub evals: u64,
    /// Ambient terms.
    pub ambient: u64,
    /// Diffuse terms with a non-zero factor.
    pub diffuse: u64,
    /// Specular powers computed.
    pub specular: u64,
    /// Pixels with a non-finite value (must be 0).
    pub non_finite: u64,
}

impl RowCounts {
    /// The sum of two counts.
    #[must_use]
    pub fn merged(self, o: Self) -> Self {
        Self {
            hits: self.hits + o.hits,
            shadow_rays: self.shadow_rays + o.shadow_rays,
            evals: self.evals + o.evals,
            ambient: self.ambient + o.ambient,
            diffuse: self.diffuse + o.diffuse,
            specular: self.specular + o.specular,
            non_finite: self.non_finite + o.non_finite,
        }
    }
}

/// The camera, prepared for the packets.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct CamC {
    pub eye: [f32; 3],
    pub forward: [f32; 3],
    pub right: [f32; 3],
    pub up: [f32; 3],
    pub half_h: f32,
    pub height: f32,
    pub w: usize,
}

/// One shape with its per-frame constants.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum ShapeC {
    Sphere {
        /// Centre.
        c: [f32; 3],
        /// `Q - C` (rounded from `f64`).
        f: [f32; 3],
        /// `|Q - C|^2 - r^2`, computed in `f64` as `(|f| - r)(|f| + r)`.
        cc: f32,
        r: f32,
        r2: f32,
        /// `|C|_1 + r`, for shadow-ray offsets.
        scale: f32,
        /// A bound on the rounding error of a primary ray's discriminant
        /// `r^2 - |l|^2`: closer to 0 than this, the scalar path decides.
        eps: f32,
        /// The cone of camera rays that can hit the sphere: the unit
        /// direction from the eye to the centre, and the cosine of the
        /// cone's half-angle `asin(r / |Q - C|)` widened by a milliradian
        /// (-2 when the cone is too wide to bother: the eye inside or very
        /// near the sphere). A ray outside the cone has a discriminant far
        /// below its rounding error, so a packet whose rays all lie
        /// outside skips the sphere and gets exactly the same answer.
        cone: [f32; 4],
    },
    Plane {
        /// Unit normal.
        n: [f32; 3],
        /// `D / |(A, B, C)|`.
        d: f32,
        /// `-(n.Q + d)`: a primary ray's `t` is `num / n.dir`.
        num: f32,
        /// `|d|`, for shadow-ray offsets.
        scale: f32,
    },
}

/// One object: its shape and its material's constant terms.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct ObjC {
    pub shape: ShapeC,
    /// `ka Ia Cd` (zero when the ambient term is off).
    pub ambient: [f32; 3],
    /// Whether the material has `ks > 0`.
    pub ks_pos: bool,
    /// The specular exponent (at least 1).
    pub n: f32,
    /// How the kernels raise a specular base to `n`.
    pub pow: math::Power,
}

/// Per object and light: `kd Is Cd` and `ks Is Cs`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Coef {
    pub kd: [f32; 3],
    pub ks: [f32; 3],
}

#[derive(Clone, Copy, Debug)]
pub(crate) enum LightGeo {
    Directional { l: [f32; 3] },
    Point { p: [f32; 3] },
}

/// One planned light and where its factors live in a row of the cache.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LightC {
    pub geo: LightGeo,
    pub att: Option<[f32; 3]>,
    pub shadows: bool,
    /// Plane of `min(N.L, 1) * weight`.
    pub plane_dw: Option<usize>,
    /// Plane of the specular base, `R.V` or `N.H` clamped to `[0, 1]`, 0
    /// without a highlight (only when specular is planned).
    pub plane_base: Option<usize>,
    /// Plane of the weight (attenuated lights with specular only).
    pub plane_w: Option<usize>,
}

/// Everything the packet kernels need about one frame: computed once per
/// frame from the scene, the plan and the view.
#[derive(Clone, Debug, Default)]
pub struct FastScene {
    pub(crate) cam: CamC,
    /// The image-plane x of each column, as [`View::direction_at`] computes it.
    pub(crate) px: Vec<f32>,
    pub(crate) objects: Vec<ObjC>,
    pub(crate) coef: Vec<Coef>,
    pub(crate) lights: Vec<LightC>,
    /// Per point light and object: the side of the plane the light is on
    /// (+1, -1, or 0 when exactly on it), from the plane's own coefficients
    /// in `f64`; 0 for spheres and directional lights. A shadow ray towards
    /// a point light is blocked by a plane only when the light is strictly
    /// on the other side, so a light on a plane is never hidden by it.
    pub(crate) light_side: Vec<f32>,
    /// Factor planes per row.
    pub(crate) planes: usize,
    pub(crate) blinn: bool,
    pub(crate) srgb: bool,
    pub(crate) ambient: bool,
    pub(crate) diffuse: bool,
    pub(crate) background: Vec3,
    pub(crate) background_rgba: u32,
    /// When not 0, the shade pass redoes only the packets that show an
    /// object whose bit is set (the others keep last frame's pixels).
    pub(crate) dirty: u64,
    /// The frame buffer's background pixels already hold this frame's
    /// background (same hits, same colour): packets that show no object
    /// are not written again.
    pub(crate) keep_background: bool,
    /// The hand-written kernels write the hit distances with streaming
    /// stores (straight to memory, without reading each line first)
    /// instead of plain ones: set by the renderer when the frame's image
    /// and hits are more than its last-level cache holds well (see
    /// [`crate::render::Renderer::set_llc_bytes`]). While they fit, a plain
    /// store leaves them in the cache, where the next frame (or the next
    /// light move) finds them; a streaming store would send every line to
    /// memory, to be fetched back by that frame.
    pub(crate) stream_hits: bool,
    /// Run the generic kernels even where a hand-written one takes the
    /// frame (to compare the two; see [`crate::render::Renderer::set_generic_kernels`]).
    pub(crate) generic_only: bool,
    /// The materials as 16-entry tables for the hand-written kernels.
    #[cfg(target_arch = "x86_64")]
    pub(crate) lanes: lanes::LaneTables,
}

/// What the last fast shade pass used and counted: a later material edit
/// reshades only the pixels of the objects whose constants changed.
#[derive(Clone, Debug, Default)]
pub struct LastShade {
    objects: Vec<ObjC>,
    coef: Vec<Coef>,
    flags: (bool, bool, bool, bool, u32, usize, usize),
    pub(crate) counts: RowCounts,
}

impl LastShade {
    /// The background's display word in that frame.
    pub(crate) fn background_rgba(&self) -> u32 {
        self.flags.4
    }
}

impl FastScene {
    fn flags(&self) -> (bool, bool, bool, bool, u32, usize, usize) {
        (
            self.blinn,
            self.srgb,
            self.ambient,
            self.diffuse,
            self.background_rgba,
            self.planes,
            self.lights.len(),
        )
    }

    /// Records what a shade pass of this scene used and counted.
    pub(crate) fn remember(&self, last: &mut Option<LastShade>, counts: RowCounts) {
        let l = last.get_or_insert_with(LastShade::default);
        l.objects.clone_from(&self.objects);
        l.coef.clone_from(&self.coef);
        l.flags = self.flags();
        l.counts = counts;
    }

    /// Whether only colours changed since `last`: the same settings,
    /// objects, exponents and specular terms, only their coefficients (light
    /// colours and intensities, material colours and `ka`, `kd`, `ks`
    /// while no `ks` goes to or from 0), and last frame clean. The factors,
    /// the specular powers and the counts then all stand.
    pub(crate) fn colours_only_since(&self, last: &LastShade) -> bool {
        self.flags() == last.flags
            && self.objects.len() == last.objects.len()
            && self.coef.len() == last.coef.len()
            && last.counts.non_finite == 0
            && self
                .objects
                .iter()
                .zip(&last.objects)
                .all(|(o, p)| o.shape == p.shape && o.n == p.n && o.ks_pos == p.ks_pos)
    }

    /// The objects whose shading changed since `last` (a bit each), when a
    /// partial re-shade gives the same frame as a full one: same settings,
    /// at most 64 objects, every constant finite, no object whose `ks` went
    /// to or from 0 (so last frame's counts still hold), and last frame
    /// clean. `None`: shade everything.
    pub(crate) fn changed_since(&self, last: &LastShade) -> Option<u64> {
        if self.flags() != last.flags
            || self.objects.len() != last.objects.len()
            || self.objects.len() > 64
            || self.coef.len() != last.coef.len()
            || last.counts.non_finite != 0
        {
            return None;
        }
        let nl = self.lights.len();
        let mut dirty = 0u64;
        for (k, (o, p)) in self.objects.iter().zip(&last.objects).enumerate() {
            let coef = self.coef.get(k * nl..(k + 1) * nl).unwrap_or(&[]);
            let old = last.coef.get(k * nl..(k + 1) * nl).unwrap_or(&[]);
            if o == p && coef == old {
                continue;
            }
            let finite = o.ambient.iter().all(|v| v.is_finite())
                && o.n.is_finite()
                && coef
                    .iter()
                    .all(|c| c.kd.iter().chain(&c.ks).all(|v| v.is_finite()));
            if o.ks_pos != p.ks_pos || !finite {
                return None;
            }
            dirty |= 1 << k;
        }
        Some(dirty)
    }
}

/// A frame's [`FastScene`] with the scene, plan and view it was made from
/// (for the rare lanes the scalar path decides).
pub struct Ctx<'a> {
    /// The packet constants.
    pub fs: &'a FastScene,
    /// The scene.
    pub scene: &'a Scene,
    /// Its plan.
    pub plan: &'a Plan,
    /// The view.
    pub view: &'a View,
}

impl std::ops::Deref for Ctx<'_> {
    type Target = FastScene;
    fn deref(&self) -> &FastScene {
        self.fs
    }
}

impl Ctx<'_> {
    /// The closest hit of pixel (x, y)'s camera ray as the scalar path
    /// finds it: (object id or [`MISS16`], t).
    pub(crate) fn scalar_hit(&self, x: usize, y: usize) -> (u32, f32) {
        let ray = self.view.ray(x as u32, y as u32);
        match self.scene.objects.intersect(&ray) {
            Some(h) => (h.object as u32, h.surface.t),
            None => (u32::from(MISS16), 0.0),
        }
    }

    /// Whether the scalar path finds planned light `li` blocked at pixel
    /// (x, y), through the very functions the probe uses.
    pub(crate) fn scalar_occluded(&self, x: usize, y: usize, li: usize) -> bool {
        let Some(planned) = self.plan.lights.get(li) else {
            return false;
        };
        let ray = self.view.ray(x as u32, y as u32);
        let Some(sp) = crate::pixel::surface::surface_at(self.scene, self.view.eye, &ray) else {
            return false;
        };
        crate::pixel::surface::evaluate_light(
            self.scene,
            planned,
            self.plan.model,
            sp.point,
            sp.normal,
            sp.view,
            sp.offset,
        )
        .is_some_and(|e| e.occluder.is_some())
    }
}

/// The largest magnitude the fast path takes (squares stay finite in `f32`).
const MAX_MAGNITUDE: f64 = 1e15;
/// The smallest sphere radius it takes (squares stay normal in `f32`).
const MIN_RADIUS: f64 = 1e-15;

fn arr(v: DVec3) -> [f32; 3] {
    v.as_vec3().to_array()
}

/// [`ShapeC::Sphere`]'s `cone` for a sphere of radius `r` whose centre is
/// `-f` from the eye (`fl = |f|`).
fn ray_cone(f: DVec3, fl: f64, r: f64) -> [f32; 4] {
    const NEVER: [f32; 4] = [0.0, 0.0, 0.0, -2.0];
    if !(fl > r * (1.0 + 1e-6)) {
        return NEVER;
    }
    let half = (r / fl).asin() + 1e-3;
    // Near a right angle the margin in the discriminant (which scales with
    // the cosine) gets thin: test every ray then.
    if half > std::f64::consts::FRAC_PI_2 - 0.01 {
        return NEVER;
    }
    let dir = -f / fl;
    [dir.x as f32, dir.y as f32, dir.z as f32, half.cos() as f32]
}

/// Most objects a [`Reach`] covers (the hand-written kernels take at most
/// 16).
pub(crate) const REACH: usize = 16;

/// For one image row: per object, an interval of the image-plane `x`
/// (the `px` of [`FastScene::px`]) outside which no camera ray of the row
/// can hit the object, widened by a few pixels. A packet of rays all outside
/// an object's interval skips the object; a packet outside all of them is
/// background, known before its rays are computed (a sky is often a quarter
/// of the frame).
///
/// Why the intervals are safe, object by object (the rays are `D(x) = b + x
/// r`, unnormalized, with `b = forward + py up` for the row):
///
/// * **Plane** `n.P + d = 0`: a ray hits where `t = num / n.D > 0`, so only
///   where `num (n.b + x n.r) > 0`: an affine function of `x`, positive on a
///   half-line (the horizon of the row is its end). Rounding moves the sign
///   of `n.D` only within `1e-4 |D|` of the end, which the width covers.
/// * **Sphere**: only rays inside its `cone` (axis `a`, cosine `c`, see
///   [`ShapeC::Sphere`]) can hit, where `a.D >= c |D|`, which implies the
///   quadratic `(a.D)^2 - c^2 |D|^2 >= 0`. When its leading coefficient is
///   negative (the cone does not open along the row) that holds between the
///   two roots: an interval; otherwise the whole row is kept. The cone was
///   widened by a milliradian for the rounding of the kernels' rays.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Reach {
    /// Per object, the first and last column of the row whose ray may reach
    /// it; `(usize::MAX, 0)` for none (an empty range written `(1, 0)`
    /// would still meet the packet at column 0).
    cols: [(usize, usize); REACH],
    /// The objects with an interval.
    n: usize,
    /// The objects past those (they meet every packet): bits `n..`.
    rest: u32,
}

impl Reach {
    /// The intervals of row `py` (an empty interval: no ray reaches).
    pub(crate) fn of_row(fs: &FastScene, py: f32) -> Self {
        let w = fs.px.len();
        let mut out = Self {
            cols: [(0, w); REACH],
            n: fs.objects.len().min(REACH),
            rest: if fs.objects.len() > REACH {
                u32::MAX << REACH
            } else {
                0
            },
        };
        let c = &fs.cam;
        let v = |a: [f32; 3]| DVec3::from(a.map(f64::from));
        let (f, r, u) = (v(c.forward), v(c.right), v(c.up));
        let b = f + u * f64::from(py);
        // Four pixels' widths, in `px`, beyond each end.
        let step = match fs.px.as_slice() {
            [a, b, ..] => f64::from(b - a).abs(),
            _ => 1.0,
        };
        // (`px` grows along the row: its ends are its largest magnitudes.)
        let end = |x: Option<&f32>| x.map_or(0.0, |x| f64::from(*x).abs());
        let x_max = end(fs.px.first()).max(end(fs.px.last()));
        let x0 = fs.px.first().map_or(0.0, |x| f64::from(*x));
        // The column of image-plane x `x` (`px` steps evenly), clamped to
        // the row (an infinite end: the row's end).
        let col = |x: f32| ((f64::from(x) - x0) / step).clamp(0.0, w as f64) as usize;
        let wide = |lo: f64, hi: f64| {
            let m = 4.0 * step + 1e-6 * (lo.abs().max(hi.abs()));
            ((lo - m) as f32, (hi + m) as f32)
        };
        let none = (f32::INFINITY, f32::NEG_INFINITY);
        let whole = (f32::NEG_INFINITY, f32::INFINITY);
        for (cols, o) in out.cols.iter_mut().zip(&fs.objects) {
            let (l, h) = match o.shape {
                ShapeC::Plane { n, num, .. } => {
                    let (n, num) = (v(n), f64::from(num));
                    if num == 0.0 {
                        // The eye on the plane: t = 0 for every ray, no hit.
                        none
                    } else {
                        // Hit only where p + q x > 0; rounding blurs the
                        // sign within `tol` of 0.
                        let (p, q) = (num.signum() * n.dot(b), num.signum() * n.dot(r));
                        let tol = 1e-4 * (b.length() + r.length() * x_max);
                        if q == 0.0 {
                            if p > -tol { whole } else { none }
                        } else if q > 0.0 {
                            let x = (-tol - p) / q;
                            (wide(x, x).0, f32::INFINITY)
                        } else {
                            let x = (-tol - p) / q;
                            (f32::NEG_INFINITY, wide(x, x).1)
                        }
                    }
                }
                ShapeC::Sphere { cone, .. } if cone[3] > 0.0 => {
                    let a = v([cone[0], cone[1], cone[2]]);
                    let c2 = f64::from(cone[3]).powi(2);
                    let (al, be) = (a.dot(b), a.dot(r));
                    let qa = be * be - c2 * r.dot(r);
                    let qb = al * be - c2 * b.dot(r);
                    let qc = al * al - c2 * b.dot(b);
                    if !(qa < -1e-9) {
                        whole
                    } else {
                        let disc = qb * qb - qa * qc;
                        if disc < 0.0 {
                            none
                        } else {
                            let s = disc.sqrt();
                            let (x1, x2) = ((-qb + s) / qa, (-qb - s) / qa);
                            wide(x1.min(x2), x1.max(x2))
                        }
                    }
                }
                ShapeC::Sphere { .. } => whole,
            };
            // (NaN from a degenerate camera: the whole row.)
            if l.is_nan() || h.is_nan() {
                continue;
            }
            *cols = if l > h {
                (usize::MAX, 0)
            } else {
                // The columns whose x lies in [l, h], one more each side.
                (col(l).saturating_sub(1), col(h).saturating_add(1))
            };
        }
        out
    }

    /// The objects (bit `k`: object `k`) that a ray of each of the `N`
    /// packets of `w` columns from column `c0` on may reach (packet `p`:
    /// columns `c0 + p w ..= c0 + p w + w - 1`); the objects past [`REACH`]
    /// always.
    ///
    /// Why a chunk at once: asked packet by packet, every object was tested
    /// for every packet (3.5 % of a 1080p frame's instructions, counted with
    /// callgrind); here each object sets its bit in the packets of its range
    /// only, and a packet reads one word.
    #[inline(always)]
    pub(crate) fn meets_chunk<const N: usize>(&self, c0: usize, w: usize) -> [u32; N] {
        let mut out = [self.rest; N];
        let w = w.max(1);
        for k in 0..self.n.min(REACH) {
            let (lo, hi) = self.cols[k];
            if lo > hi {
                continue;
            }
            // Packet `p` meets `[lo, hi]` when `c0 + p w <= hi` and
            // `lo <= c0 + p w + w - 1`.
            let first = lo
                .saturating_sub(c0)
                .saturating_add(1)
                .saturating_sub(w)
                .div_ceil(w);
            let Some(last) = hi.checked_sub(c0).map(|d| d / w) else {
                continue;
            };
            for m in out.iter_mut().take(last.saturating_add(1)).skip(first) {
                *m |= 1 << k;
            }
        }
        out
    }
}

/// `a * b * c`, saturated at `f32::MAX` with NaN kept (as the scalar path's
/// [`shading::mul_sat`]: a broken input is counted, not hidden).
fn sat3(a: Vec3, b: Vec3, c: f32) -> [f32; 3] {
    shading::mul_sat(a, shading::mul_sat(b, Vec3::splat(c))).to_array()
}

impl FastScene {
    /// Prepares `scene` for the kernels; false when the fast path does not
    /// take it (the frame is then rendered by the scalar passes).
    pub fn prepare(&mut self, scene: &Scene, plan: &Plan, view: &View) -> bool {
        self.objects.clear();
        self.coef.clear();
        self.lights.clear();
        self.light_side.clear();
        self.dirty = 0;
        self.keep_background = false;
        // Every packet asks every object (and every shadow ray too): past
        // a few dozen objects the scalar path's BVH asks far fewer.
        if scene.objects.len() > MAX_OBJECTS {
            return false;
        }
        let eye = view.eye.as_dvec3();
        if !(eye.abs().max_element() <= MAX_MAGNITUDE) {
            return false;
        }
        self.cam = CamC {
            eye: view.eye.to_array(),
            forward: view.forward.to_array(),
            right: view.right.to_array(),
            up: view.up.to_array(),
            half_h: view.half_h,
            height: view.height as f32,
            w: view.width as usize,
        };
        self.px.clear();
        self.px.extend((0..view.width).map(|x| {
            let sx = x as f32 + 0.5;
            (2.0 * sx / view.width as f32 - 1.0) * view.half_w
        }));
        let terms = plan.terms;
        self.blinn = plan.model == Model::Blinn;
        self.srgb = scene.render.transfer == Transfer::Srgb;
        self.ambient = terms.ambient;
        self.diffuse = terms.diffuse;
        self.background = scene.render.background;
        let [r, g, b] = color::to_rgb8(scene.render.background, scene.render.transfer);
        self.background_rgba = u32::from_le_bytes([r, g, b, 255]).to_le();

        // The normal mistakes of `[normals]` live in the scalar passes only.
        if !scene.render.normals.is_default() {
            return false;
        }
        for o in &scene.objects {
            let shape = match o.shape {
                // Meshes and formula surfaces are rendered by the scalar
                // passes only.
                Shape::Mesh(_) | Shape::Implicit(_) | Shape::Parametric(_) => return false,
                Shape::Sphere { center, radius } => {
                    let c = center.as_dvec3();
                    let r = f64::from(radius);
                    let f = eye - c;
                    let fl = f.length();
                    if !(c.abs().max_element() <= MAX_MAGNITUDE
                        && (MIN_RADIUS..=MAX_MAGNITUDE).contains(&r)
                        && fl <= MAX_MAGNITUDE)
                    {
                        return false;
                    }
                    ShapeC::Sphere {
                        c: center.to_array(),
                        f: arr(f),
                        cc: ((fl - r) * (fl + r)) as f32,
                        r: radius,
                        r2: (r * r) as f32,
                        scale: (c.abs().element_sum() + r) as f32,
                        eps: ((8.0 * r * fl + 4.0 * r * r) / 8_388_608.0) as f32,
                        cone: ray_cone(f, fl, r),
                    }
                }
                Shape::Plane { coefficients: k } => {
                    let n = DVec3::new(f64::from(k[0]), f64::from(k[1]), f64::from(k[2]));
                    let len = n.length();
                    let d = f64::from(k[3]) / len;
                    if !(len > 0.0 && d.abs() <= MAX_MAGNITUDE) {
                        return false;
                    }
                    let nu = n / len;
                    ShapeC::Plane {
                        n: arr(nu),
                        d: d as f32,
                        // As the scalar path: N.Q + D with the plane's own
                        // coefficients, so an eye exactly on the plane gives
                        // exactly t = 0 (no hit), then scaled to the unit normal.
                        num: (-(n.dot(eye) + f64::from(k[3])) / len) as f32,
                        scale: d.abs() as f32,
                    }
                }
            };
            self.objects.push(ObjC {
                shape,
                ambient: [0.0; 3],
                ks_pos: false,
                n: 1.0,
                pow: math::Power::of(1.0),
            });
        }

        let mut planes = 0;
        for pl in &plan.lights {
            let geo = match pl.kind {
                LightKind::Directional { direction } => {
                    let l = (-direction.as_dvec3()).normalize_or_zero();
                    if l == DVec3::ZERO {
                        return false;
                    }
                    LightGeo::Directional { l: arr(l) }
                }
                LightKind::Point { position, .. } => {
                    if !(position.as_dvec3().abs().max_element() <= MAX_MAGNITUDE) {
                        return false;
                    }
                    LightGeo::Point {
                        p: position.to_array(),
                    }
                }
                LightKind::Ambient => return false,
            };
            let att = match pl.kind {
                LightKind::Point {
                    attenuation: Some(a),
                    ..
                } => Some(a),
                _ => None,
            };
            let plane_dw = Some(planes);
            planes += 1;
            let plane_base = terms.specular.then(|| {
                planes += 1;
                planes - 1
            });
            let plane_w = (terms.specular && att.is_some()).then(|| {
                planes += 1;
                planes - 1
            });
            self.lights.push(LightC {
                geo,
                att,
                shadows: pl.shadows,
                plane_dw,
                plane_base,
                plane_w,
            });
        }
        self.planes = planes;
        for pl in &plan.lights {
            for o in &scene.objects {
                let side = match (pl.kind, &o.shape) {
                    (LightKind::Point { position, .. }, &Shape::Plane { coefficients: k }) => {
                        let n = DVec3::new(f64::from(k[0]), f64::from(k[1]), f64::from(k[2]));
                        let v = n.dot(position.as_dvec3()) + f64::from(k[3]);
                        if v > 0.0 {
                            1.0
                        } else if v < 0.0 {
                            -1.0
                        } else {
                            0.0
                        }
                    }
                    _ => 0.0,
                };
                self.light_side.push(side);
            }
        }

        let ia = shading::ambient_strength(&scene.lights);
        for (i, o) in self.objects.iter_mut().enumerate() {
            let m = scene.material_of(i);
            o.ambient = shading::ambient(m, ia, terms).to_array();
            o.ks_pos = m.ks > 0.0;
            o.n = m.n.max(1.0);
            o.pow = math::Power::of(o.n);
            for pl in &plan.lights {
                let is = scene
                    .lights
                    .get(pl.index)
                    .map_or(Vec3::ZERO, shading::strength);
                self.coef.push(Coef {
                    kd: sat3(is, m.color, m.kd),
                    ks: sat3(is, m.specular, m.ks),
                });
            }
        }
        #[cfg(target_arch = "x86_64")]
        {
            self.lanes = lanes::LaneTables::new(self);
        }
        true
    }
}

/// Whether the hand-written kernels of `level` take the frame of `fs`
/// (AVX-512 or AVX2, on a CPU that has it, for the frames [`avx512`] and
/// [`avx2`] list).
#[must_use]
pub(crate) fn hand_written(level: SimdLevel, fs: &Ctx<'_>) -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        level.available()
            && match level {
                SimdLevel::Avx512 => packets::takes::<avx512::Avx512>(fs),
                SimdLevel::Avx2 => packets::takes::<avx2::Avx2>(fs),
                SimdLevel::Baseline => false,
            }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        let _ = (level, fs);
        false
    }
}

/// Floats that start on a cache line (64 bytes): a `Vec` with up to 15
/// floats to spare in front. With rows a multiple of 16 pixels wide, each
/// packet of a row is then one whole line, which a kernel may store
/// without reading it first (a streaming store).
#[derive(Debug, Default)]
pub struct Lines {
    store: Vec<f32>,
    /// Where the floats start in `store`.
    at: usize,
    len: usize,
}

impl Clone for Lines {
    /// A copy that starts on a cache line of its own.
    fn clone(&self) -> Self {
        let mut c = Self::default();
        c.fit(self.len);
        c.get_mut().copy_from_slice(self.get());
        c
    }
}

impl Lines {
    /// Sizes the buffer for `len` floats (see [`fit`]: the contents are
    /// about to be recomputed).
    fn fit(&mut self, len: usize) {
        fit(&mut self.store, len + LINE - 1, 0.0);
        self.at = self.store.as_ptr().align_offset(LINE * 4).min(LINE - 1);
        self.len = len;
    }

    /// The floats.
    #[must_use]
    pub fn get(&self) -> &[f32] {
        self.store.get(self.at..self.at + self.len).unwrap_or(&[])
    }

    fn get_mut(&mut self) -> &mut [f32] {
        self.store
            .get_mut(self.at..self.at + self.len)
            .unwrap_or(&mut [])
    }

    fn bytes(&self) -> usize {
        self.store.capacity() * 4
    }
}

/// The fast path's cache: object id and `t` per pixel, and the light
/// factors, row by row (`planes` planes of `width` floats per row).
#[derive(Clone, Debug, Default)]
pub struct FastBuffers {
    /// Object id per pixel, [`MISS16`] for background.
    pub obj: Vec<u16>,
    /// Primary hit distance per pixel.
    t: Lines,
    /// The factor planes, row-interleaved.
    factors: Lines,
    /// The specular power of each light (`w * base^n`, one plane per light,
    /// row-interleaved) as the last full re-shade by a hand-written kernel
    /// stored them, for a colour re-shade ([`colour_pass`]); empty until
    /// one is needed.
    powers: Lines,
    /// Whether `powers` are those of the cached factors and of the last
    /// frame's exponents (the renderer forgets them when an exponent
    /// changes; new factors forget them in [`FastBuffers::fit`]).
    powers_valid: bool,
    /// Whether `factors` are those of the cached hits and of the last
    /// frame's lights: false after a pass that did not store them (see
    /// [`crate::render::Renderer::set_keep_cache`]).
    factors_kept: bool,
    /// Pixels whose primary ray hit (from the last primary pass).
    pub hits: u64,
}

impl FastBuffers {
    /// Bytes held.
    #[must_use]
    pub fn bytes(&self) -> usize {
        self.obj.capacity() * 2 + self.t.bytes() + self.factors.bytes() + self.powers.bytes()
    }

    /// Forgets the specular powers: an exponent, a specular term or a
    /// setting changed (new factors forget them by themselves).
    pub fn forget_powers(&mut self) {
        self.powers_valid = false;
    }

    /// The factor planes, row-interleaved (`planes` planes of `width`
    /// floats per row), starting on a cache line.
    #[must_use]
    pub fn factors(&self) -> &[f32] {
        self.factors.get()
    }

    /// The ids, distances and factor planes, mutable, for a pass to write.
    fn parts_mut(&mut self) -> (&mut [u16], &mut [f32], &mut [f32]) {
        (&mut self.obj, self.t.get_mut(), self.factors.get_mut())
    }

    /// Frees everything.
    pub fn release(&mut self) {
        *self = Self::default();
    }

    /// Sizes the buffers for `n` pixels and `planes` factor planes (the ids
    /// and distances only when `recast`: otherwise they hold the frame's;
    /// the factor planes only when the pass will `store` them: otherwise
    /// they are left as they are and no longer count as kept). What the
    /// passes recompute is not kept: see `fit`.
    pub fn fit(&mut self, n: usize, planes: usize, recast: bool, store: bool) {
        if recast {
            fit(&mut self.obj, n, MISS16);
            self.t.fit(n);
        }
        if store {
            self.factors.fit(planes * n);
        }
        self.factors_kept = store;
        // New factors: the powers are stale.
        self.powers_valid = false;
    }

    /// Whether the factor planes hold the last frame's factors (false
    /// before the first frame, and after a frame that did not keep them).
    #[must_use]
    pub fn factors_kept(&self) -> bool {
        self.factors_kept
    }
}

/// Floats in a cache line.
const LINE: usize = 16;

/// `v.resize(n, fill)`, except that a buffer too small is dropped before
/// the new one is allocated, with exactly `n` elements. Growing it in place
/// would copy contents that are about to be recomputed, hold the old and the
/// new buffer at once (a peak of both in the process's memory), and round
/// the capacity up to twice the old one; the app's adaptive resolution
/// changes the size of every drag's first frames.
///
/// A new buffer asks for huge pages before it is first written
/// ([`pages::advise_huge`]).
pub(crate) fn fit<T: Clone>(v: &mut Vec<T>, n: usize, fill: T) {
    if v.capacity() < n {
        *v = Vec::new();
        v.reserve_exact(n);
        pages::advise_huge(v.as_ptr().cast(), v.capacity() * size_of::<T>());
    }
    v.resize(n, fill);
}

/// Runs `f` on the frame's bytes viewed as one `u32` per pixel.
fn with_pixels<R>(rgba: &mut [u8], f: impl FnOnce(&mut [u32]) -> R) -> R {
    if let Some(px) = dispatch::pixels_mut(rgba) {
        return f(px);
    }
    // The passes may leave pixels as they are (a partial re-shade, kept
    // background): the copy starts from the frame's bytes.
    let mut tmp: Vec<u32> = rgba
        .chunks_exact(4)
        .map(|p| u32::from_ne_bytes([p[0], p[1], p[2], p[3]]))
        .collect();
    let r = f(&mut tmp);
    for (d, p) in rgba.chunks_exact_mut(4).zip(&tmp) {
        d.copy_from_slice(&p.to_ne_bytes());
    }
    r
}

/// Whether a frame shaded in its lighting pass ([`geometry_pass`] with
/// `rgba`) can do without the factor planes in memory: each packet's
/// factors stay in registers (the generic kernels read them back from the
/// planes for more than 4 lights, and take the packets that the
/// hand-written kernels hand back).
pub(crate) fn shades_without_cache(fs: &Ctx<'_>) -> bool {
    fs.lights.len() <= kernel::MAX_LANES_LIGHTS
}

/// Runs the primary (when `recast`) and lighting passes over every row,
/// with the shading fused in when `rgba` is given; with `store`, the light
/// factors are stored in the cache's planes (without, the kernels get no
/// planes: see [`shades_without_cache`]).
pub(crate) fn geometry_pass(
    level: SimdLevel,
    fs: &Ctx<'_>,
    bufs: &mut FastBuffers,
    (recast, store): (bool, bool),
    rgba: Option<&mut [u8]>,
) -> RowCounts {
    let w = fs.cam.w;
    let stride = fs.planes.max(1) * w;
    let (obj, t, planes) = bufs.parts_mut();
    let hits = obj.par_chunks_mut(w).zip(t.par_chunks_mut(w));
    if store {
        let rows = hits.zip(planes.par_chunks_mut(stride)).enumerate();
        geometry_rows(level, fs, recast, rows, rgba)
    } else {
        let rows = hits.map(|hits| (hits, <&mut [f32]>::default())).enumerate();
        geometry_rows(level, fs, recast, rows, rgba)
    }
}

/// Pixels per chunk of a hand-written kernel's row (see `geometry_lanes`
/// in `packets.rs`): the chunk's rays stay in the first-level cache between
/// its two stages.
pub(crate) const RAY_CHUNK: usize = 256;

/// A thread's scratch memory for the rows of [`geometry_pass`]: the ray
/// directions and distances of a chunk (x, y, z, t) between the stages of
/// a hand-written kernel. Made once per batch of rows a thread takes, not
/// per row: zeroed per row, its 4 KB were 4 % of a 1080p frame's
/// instructions as callgrind counts them (`rep stosb` byte by byte; in
/// time a few hundred cycles a row).
pub(crate) struct RowScratch {
    pub(crate) rays: [[f32; RAY_CHUNK]; 4],
}

impl RowScratch {
    fn new() -> Self {
        Self {
            rays: [[0.0; RAY_CHUNK]; 4],
        }
    }
}

/// [`geometry_pass`] over `rows`: each row's index, ids, distances and
/// factor planes.
fn geometry_rows<'a>(
    level: SimdLevel,
    fs: &Ctx<'_>,
    recast: bool,
    rows: impl IndexedParallelIterator<Item = (usize, ((&'a mut [u16], &'a mut [f32]), &'a mut [f32]))>,
    rgba: Option<&mut [u8]>,
) -> RowCounts {
    let w = fs.cam.w;
    match rgba {
        Some(rgba) => with_pixels(rgba, |px| {
            rows.zip(px.par_chunks_mut(w))
                .map_init(RowScratch::new, |scratch, ((y, ((obj, t), fb)), px)| {
                    dispatch::geometry_row(level, fs, y, recast, obj, t, fb, Some(px), scratch)
                })
                .reduce(RowCounts::default, RowCounts::merged)
        }),
        None => rows
            .map_init(RowScratch::new, |scratch, (y, ((obj, t), fb))| {
                dispatch::geometry_row(level, fs, y, recast, obj, t, fb, None, scratch)
            })
            .reduce(RowCounts::default, RowCounts::merged),
    }
}

/// The ids and the factor planes of row `y`.
fn row_buffers<'a>(
    fs: &Ctx<'_>,
    obj: &'a [u16],
    factors: &'a [f32],
    y: usize,
) -> (&'a [u16], &'a [f32]) {
    let w = fs.cam.w;
    let stride = fs.planes.max(1) * w;
    (
        obj.get(y * w..(y + 1) * w).unwrap_or(&[]),
        factors.get(y * stride..(y + 1) * stride).unwrap_or(&[]),
    )
}

/// Runs the shade pass over every row. With `keep_powers` (the caller: a
/// hand-written kernel takes the frame), and nothing secondary and no
/// linear copy, the specular powers are stored too, for a [`colour_pass`]
/// to come.
pub(crate) fn shade_pass(
    level: SimdLevel,
    fs: &Ctx<'_>,
    bufs: &mut FastBuffers,
    secondary: &[Vec3],
    rgba: &mut [u8],
    linear: &mut [Vec3],
    keep_powers: bool,
) -> RowCounts {
    let w = fs.cam.w;
    let lights = fs.lights.len();
    let keep_powers = keep_powers && lights > 0 && linear.is_empty() && secondary.is_empty();
    if keep_powers {
        bufs.powers_valid = false;
        bufs.powers.fit(lights * bufs.obj.len());
    }
    let FastBuffers {
        obj,
        factors,
        powers,
        ..
    } = &mut *bufs;
    let (obj, factors) = (&obj[..], factors.get());
    let sec = |y: usize| secondary.get(y * w..(y + 1) * w);
    let row = |y: usize| row_buffers(fs, obj, factors, y);
    let counts = with_pixels(rgba, |px| {
        if !linear.is_empty() {
            px.par_chunks_mut(w)
                .zip(linear.par_chunks_mut(w))
                .enumerate()
                .map(|(y, (px, lin))| {
                    let (obj, fb) = row(y);
                    dispatch::shade_row(level, fs, obj, fb, sec(y), px, Some(lin), None)
                })
                .reduce(RowCounts::default, RowCounts::merged)
        } else if keep_powers {
            px.par_chunks_mut(w)
                .zip(powers.get_mut().par_chunks_mut(lights * w))
                .enumerate()
                .map(|(y, (px, pw))| {
                    let (obj, fb) = row(y);
                    dispatch::shade_row(level, fs, obj, fb, sec(y), px, None, Some(pw))
                })
                .reduce(RowCounts::default, RowCounts::merged)
        } else {
            px.par_chunks_mut(w)
                .enumerate()
                .map(|(y, px)| {
                    let (obj, fb) = row(y);
                    dispatch::shade_row(level, fs, obj, fb, sec(y), px, None, None)
                })
                .reduce(RowCounts::default, RowCounts::merged)
        }
    });
    if keep_powers {
        bufs.powers_valid = true;
    }
    counts
}

/// The colour re-shade: every row's pixels after an edit of light colours
/// and intensities only (nothing moved, no exponent changed), from the
/// diffuse factors and the specular powers the last [`shade_pass`] kept.
/// False when there are no such powers or no hand-written kernel takes the
/// frame (nothing done), or when a row could not be done
/// ([`dispatch::colour_row`]: a coefficient not finite); the caller then runs
/// [`shade_pass`]. The counts are those of that last pass: a light's colour
/// changes no factor.
pub(crate) fn colour_pass(
    level: SimdLevel,
    fs: &Ctx<'_>,
    bufs: &FastBuffers,
    rgba: &mut [u8],
) -> bool {
    let w = fs.cam.w;
    let lights = fs.lights.len();
    if !bufs.powers_valid || lights == 0 || !hand_written(level, fs) {
        return false;
    }
    let (obj, factors, powers) = (&bufs.obj[..], bufs.factors(), bufs.powers.get());
    with_pixels(rgba, |px| {
        px.par_chunks_mut(w)
            .zip(powers.par_chunks(lights * w))
            .enumerate()
            .map(|(y, (px, pw))| {
                let (obj, fb) = row_buffers(fs, obj, factors, y);
                dispatch::colour_row(level, fs, obj, fb, pw, px)
            })
            // (Every row, even after one that could not: the caller then
            // shades the whole frame again.)
            .reduce(|| true, |a, b| a && b)
    })
}
