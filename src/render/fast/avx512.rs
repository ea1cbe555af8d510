//! The hand-written AVX-512 kernels: the same packets as [`super::kernel`],
//! written with the processor's own vector types, for the frames that
//! matter most (spheres and planes lit by directional and point lights,
//! without shadows: every preset of the first lessons, and the app while a
//! slider or the camera is dragged).
//!
//! Why a second copy of the arithmetic? The generic kernel is written on
//! arrays of lanes and leaves the vector instructions to the compiler. It
//! is the readable version, and on AVX2 and the baseline it is what runs,
//! but for AVX-512 the compiler keeps its masks as vectors of 32-bit lanes
//! (not in the mask registers that AVX-512 has for them), converts them back
//! and forth, and spills many values of a packet to the stack. Written here
//! with `__m512` and `__mmask16`, and with the changes below, a full
//! 1920x1080 frame of the default scene takes 3.6-4.1 ms instead of
//! 6.4-7.7 ms and a light-colour re-shade 1.2-1.4 ms instead of 2.3-3.8 ms
//! (2 threads; medians of `lightlab bench speed` with and without
//! `--generic-kernels` side by side, the range over a day's runs on a
//! shared machine; `cargo bench --bench render -- kernels` measures the
//! same).
//!
//! What it does differently, each measured:
//!
//! * **Stages over chunks of 256 pixels**: the rays and closest hits of all
//!   16 packets, then their surfaces, lights and shading. A whole packet is
//!   one long chain of dependent square roots, divisions and polynomials;
//!   cut in two, the processor overlaps independent packets (-11 %).
//! * **Terms that are zero in every lane are skipped**: no highlight in the
//!   packet, no `log2` or `exp2` polynomial; an unlit packet adds no
//!   diffuse term (-16 %). Exact: such a term adds exactly 0 (only done when
//!   the coefficients are finite, where `inf * 0` cannot make a NaN).
//! * **A sphere's cone**: a packet whose rays all miss a sphere's cone of
//!   directions (with a milliradian to spare) skips its intersection (no
//!   measurable change on the default scene, where one sphere covers a
//!   fifth of the frame; it saves a square root and a division per packet
//!   and sphere elsewhere).
//! * **Estimates instead of square roots and divisions** (below): -4 to
//!   -5 % for a full frame, measured frame by frame against the exact
//!   operations.
//! * **Streaming stores for the factor planes** (see [`store_line`]):
//!   -2 to -8 % for a full frame; and for the distances, which the second
//!   stage takes from the chunk instead of the row: -1 to -2 % more.
//! * **Per-lane materials**: a packet that shows two objects (a silhouette)
//!   looks each lane's coefficients up in 16-entry tables (`vpermps`, hence
//!   at most 16 objects) and is shaded once; a packet of one object (most)
//!   broadcasts them. The tables are made once per frame.
//!
//! What did not help, measured and left out: software prefetching of the
//! factor planes; a per-packet bit saying which planes are all zero, so
//! that a re-shade skips reading them (it reads about a fifth less and
//! got 2 % faster, but the full frame and the lighting pass got 5-7 %
//! slower); the factor cache in blocks of 16 pixels, every plane of a
//! packet contiguous (this kernel's re-shade 10 % faster, the generic
//! kernels' 30 % slower); splitting the shading into a third stage; not storing the
//! factors in a full frame (6 % faster, but the first material edit after a camera move would then
//! rerun the lighting pass, and "a material edit reruns only the shade
//! pass" is what the app teaches).
//!
//! **The same numbers, to the last bit or two.** Every operation is the
//! one the generic kernel performs with `FMA = true`, in the same order:
//! the same fused multiply-adds and the same polynomials for `log2`, `exp2`
//! and the sRGB curve; but not the same square roots and divisions. Those
//! run on a unit of the CPU that is not pipelined (a 16-lane square root
//! or division occupies it for 10-20 cycles, and a packet needs up to six).
//! Here the unit vectors (the ray, the sphere's normal, L, Blinn's H) use
//! the processor's 14-bit estimate of `1 / sqrt(x)` with one Newton step,
//! and the sphere's division its estimate of `1 / x` with one Newton step
//! and one correction of the quotient (its divisor is never tiny: a lane
//! near the silhouette is unsure; a plane's divisor can be, for a grazing
//! ray, so the plane keeps the exact division): within about 2 units in
//! the last place, not the exact rounding. A display code then changes
//! where a value is within a few units in the last place of a rounding
//! boundary: `tests/fast.rs` compares
//! every analytic preset with the generic kernels' frame: at most one code
//! apart, 45 of 3.6 million pixels differ at all, the same hits, the same
//! counts within a lane at a terminator. The hit decisions cannot change:
//! a lane whose discriminant or distance is within the unsure margins
//! (far wider than these errors) goes to the generic kernel, as before.
//!
//! **What it hands back.** A packet with a lane the generic kernel treats
//! with care (a ray within rounding of a silhouette or of a second surface,
//! a point light extremely near or far from S), and the last packet of a
//! row that is not a multiple of 16 wide, is done by the generic kernel,
//! from the start, so nothing half-computed is kept. Scenes outside the
//! list above never reach this module ([`takes`]).
//!
//! The module needs `unsafe` for two reasons only: the vector loads and
//! stores take raw pointers (each comes from a bounds-checked slice of
//! exactly 16 elements), and the row functions may be called only on a CPU
//! with AVX-512, which `dispatch` checks before calling them.

#![allow(unsafe_code)]
// The intrinsics' names are the processor's; their arguments are few.
#![allow(clippy::many_single_char_names)]
// Table building indexes several arrays by channel and light at once.
#![allow(clippy::needless_range_loop)]

use super::kernel::{self, MISS16, Tally};
use super::math::LS_ZERO;
use super::{Ctx, LightGeo, RowCounts, ShapeC};
use std::arch::x86_64::{
    __m512, __m512i, __mmask16, _CMP_GE_OQ, _CMP_GT_OQ, _CMP_LE_OQ, _CMP_LT_OQ, _CMP_NEQ_UQ,
    _mm_sfence, _mm256_loadu_si256, _mm256_storeu_si256, _mm512_add_epi32, _mm512_add_ps,
    _mm512_and_si512, _mm512_castps_si512, _mm512_castsi512_ps, _mm512_cmp_ps_mask,
    _mm512_cmpeq_epi32_mask, _mm512_cmpneq_epi32_mask, _mm512_cvtepi32_epi16, _mm512_cvtepi32_ps,
    _mm512_cvtepu16_epi32, _mm512_cvttps_epi32, _mm512_div_ps, _mm512_fmadd_ps, _mm512_fnmadd_ps,
    _mm512_loadu_ps, _mm512_mask_blend_epi32, _mm512_mask_blend_ps, _mm512_max_epi32,
    _mm512_max_ps, _mm512_min_ps, _mm512_mul_ps, _mm512_or_si512, _mm512_permutexvar_ps,
    _mm512_rcp14_ps, _mm512_rsqrt14_ps, _mm512_set1_epi32, _mm512_set1_ps, _mm512_slli_epi32,
    _mm512_sqrt_ps, _mm512_srai_epi32, _mm512_storeu_ps, _mm512_storeu_si512, _mm512_stream_ps,
    _mm512_sub_epi32, _mm512_sub_ps, _mm512_xor_si512,
};

/// Lanes per packet.
const W: usize = 16;
/// The most lights whose per-lane coefficient tables a row keeps.
const MAX_LIGHTS: usize = 8;
/// The most objects: one 16-entry table lookup per coefficient.
const MAX_OBJECTS: usize = 16;
const MISS: i32 = MISS16 as i32;

/// Whether these kernels take the frame: at most 16 objects (spheres and
/// planes: the fast path takes nothing else) and 8 lights, none casting
/// shadows.
#[must_use]
pub fn takes(fs: &Ctx<'_>) -> bool {
    !fs.generic_only
        && fs.objects.len() <= MAX_OBJECTS
        && fs.lights.len() <= MAX_LIGHTS
        && fs.lights.iter().all(|l| !l.shadows)
}

type V = __m512;
type I = __m512i;
type K = __mmask16;

/// A 3-vector of lanes.
#[derive(Clone, Copy)]
struct V3 {
    x: V,
    y: V,
    z: V,
}

/// The first 16 elements of `s[x0..]`, if there are 16.
#[inline(always)]
fn chunk<T>(s: &[T], x0: usize) -> Option<&[T; W]> {
    s.get(x0..x0 + W)?.try_into().ok()
}

/// The first 16 elements of `s[x0..]`, mutable, if there are 16.
#[inline(always)]
fn chunk_mut<T>(s: &mut [T], x0: usize) -> Option<&mut [T; W]> {
    s.get_mut(x0..x0 + W)?.try_into().ok()
}

// The lane operations, each the generic kernel's operation of the same
// name (see `simd.rs` and `math.rs`).

#[inline]
#[target_feature(enable = "avx512f")]
fn splat(v: f32) -> V {
    _mm512_set1_ps(v)
}
#[inline]
#[target_feature(enable = "avx512f")]
fn add(a: V, b: V) -> V {
    _mm512_add_ps(a, b)
}
#[inline]
#[target_feature(enable = "avx512f")]
fn sub(a: V, b: V) -> V {
    _mm512_sub_ps(a, b)
}
#[inline]
#[target_feature(enable = "avx512f")]
fn mul(a: V, b: V) -> V {
    _mm512_mul_ps(a, b)
}
#[inline]
#[target_feature(enable = "avx512f")]
fn div(a: V, b: V) -> V {
    _mm512_div_ps(a, b)
}
/// `a * b + c`, fused.
#[inline]
#[target_feature(enable = "avx512f")]
fn fma(a: V, b: V, c: V) -> V {
    _mm512_fmadd_ps(a, b, c)
}
/// `a < b ? a : b` (`b` when either is NaN), as `math::min`.
#[inline]
#[target_feature(enable = "avx512f")]
fn min(a: V, b: V) -> V {
    _mm512_min_ps(a, b)
}
/// `a > b ? a : b` (`b` when either is NaN), as `math::max`.
#[inline]
#[target_feature(enable = "avx512f")]
fn max(a: V, b: V) -> V {
    _mm512_max_ps(a, b)
}
/// `a` capped at `c`, NaN kept, as `math::cap`.
#[inline]
#[target_feature(enable = "avx512f")]
fn cap(a: V, c: f32) -> V {
    _mm512_min_ps(splat(c), a)
}
#[inline]
#[target_feature(enable = "avx512f")]
fn sqrt(a: V) -> V {
    _mm512_sqrt_ps(a)
}
/// `1 / sqrt(a)` for a normal, positive, finite `a`: the processor's
/// 14-bit estimate and one Newton step, `y (3 - a y^2) / 2`, within about
/// 2 units in the last place of the exact value (a square root and a
/// division, which the generic kernel does, take one unit of the CPU
/// that neither pipelines nor shares: 20-odd cycles a packet each).
#[inline]
#[target_feature(enable = "avx512f")]
fn rsqrt(a: V) -> V {
    let y = _mm512_rsqrt14_ps(a);
    let e = _mm512_fnmadd_ps(mul(a, y), y, splat(3.0));
    mul(mul(splat(0.5), y), e)
}
/// `a / b` for a normal `b` with `a / b` finite (callers make sure): the
/// 14-bit estimate of `1 / b`, one Newton step, and the quotient corrected
/// once with its remainder (`q + (a - b q) / b`); the result is then the rounded quotient
/// or its neighbour.
#[inline]
#[target_feature(enable = "avx512f")]
fn quotient(a: V, b: V) -> V {
    let y = _mm512_rcp14_ps(b);
    let y = fma(y, _mm512_fnmadd_ps(b, y, splat(1.0)), y);
    let q = mul(a, y);
    fma(_mm512_fnmadd_ps(b, q, a), y, q)
}
#[inline]
#[target_feature(enable = "avx512f")]
fn bits(a: V) -> I {
    _mm512_castps_si512(a)
}
#[inline]
#[target_feature(enable = "avx512f")]
fn float(a: I) -> V {
    _mm512_castsi512_ps(a)
}
#[inline]
#[target_feature(enable = "avx512f")]
fn neg(a: V) -> V {
    float(_mm512_xor_si512(bits(a), _mm512_set1_epi32(i32::MIN)))
}
#[inline]
#[target_feature(enable = "avx512f")]
fn abs(a: V) -> V {
    float(_mm512_and_si512(bits(a), _mm512_set1_epi32(i32::MAX)))
}
/// `|a|` with the sign of `s`.
#[inline]
#[target_feature(enable = "avx512f")]
fn copysign(a: V, s: V) -> V {
    float(_mm512_or_si512(
        _mm512_and_si512(bits(a), _mm512_set1_epi32(i32::MAX)),
        _mm512_and_si512(bits(s), _mm512_set1_epi32(i32::MIN)),
    ))
}
/// `m ? a : b` per lane.
#[inline]
#[target_feature(enable = "avx512f")]
fn select(m: K, a: V, b: V) -> V {
    _mm512_mask_blend_ps(m, b, a)
}
#[inline]
#[target_feature(enable = "avx512f")]
fn lt(a: V, b: V) -> K {
    _mm512_cmp_ps_mask::<_CMP_LT_OQ>(a, b)
}
#[inline]
#[target_feature(enable = "avx512f")]
fn le(a: V, b: V) -> K {
    _mm512_cmp_ps_mask::<_CMP_LE_OQ>(a, b)
}
#[inline]
#[target_feature(enable = "avx512f")]
fn gt(a: V, b: V) -> K {
    _mm512_cmp_ps_mask::<_CMP_GT_OQ>(a, b)
}
#[inline]
#[target_feature(enable = "avx512f")]
fn ge(a: V, b: V) -> K {
    _mm512_cmp_ps_mask::<_CMP_GE_OQ>(a, b)
}
/// `a != b` (true when either is NaN, as Rust's `!=`).
#[inline]
#[target_feature(enable = "avx512f")]
fn ne(a: V, b: V) -> K {
    _mm512_cmp_ps_mask::<_CMP_NEQ_UQ>(a, b)
}
#[inline]
#[target_feature(enable = "avx512f")]
fn load(s: &[f32; W]) -> V {
    // SAFETY: `s` is 16 readable floats; the load has no alignment need.
    unsafe { _mm512_loadu_ps(s.as_ptr()) }
}
#[inline]
#[target_feature(enable = "avx512f")]
fn store(v: V, s: &mut [f32; W]) {
    // SAFETY: `s` is 16 writable floats; the store has no alignment need.
    unsafe { _mm512_storeu_ps(s.as_mut_ptr(), v) }
}
/// 16 object ids, widened to 32 bits.
#[inline]
#[target_feature(enable = "avx512f,avx512bw")]
fn load_ids(s: &[u16; W]) -> I {
    // SAFETY: `s` is 32 readable bytes; the load has no alignment need.
    _mm512_cvtepu16_epi32(unsafe { _mm256_loadu_si256(s.as_ptr().cast()) })
}
/// Stores the low 16 bits of each lane.
#[inline]
#[target_feature(enable = "avx512f,avx512bw")]
fn store_ids(v: I, s: &mut [u16; W]) {
    // SAFETY: `s` is 32 writable bytes; the store has no alignment need.
    unsafe { _mm256_storeu_si256(s.as_mut_ptr().cast(), _mm512_cvtepi32_epi16(v)) }
}
/// The 16 lanes of a table of 16 floats, lane `i` showing entry `idx[i] % 16`.
#[inline]
#[target_feature(enable = "avx512f")]
fn lookup(table: V, idx: I) -> V {
    _mm512_permutexvar_ps(idx, table)
}

impl V3 {
    #[inline]
    #[target_feature(enable = "avx512f")]
    fn splat(v: [f32; 3]) -> Self {
        Self {
            x: splat(v[0]),
            y: splat(v[1]),
            z: splat(v[2]),
        }
    }
    /// `z bz + (y by + x bx)`, fused as `V3::dot`.
    #[inline]
    #[target_feature(enable = "avx512f")]
    fn dot(self, b: Self) -> V {
        fma(self.z, b.z, fma(self.y, b.y, mul(self.x, b.x)))
    }
    /// `a * s + self`, fused.
    #[inline]
    #[target_feature(enable = "avx512f")]
    fn add_scaled(self, a: Self, s: V) -> Self {
        Self {
            x: fma(a.x, s, self.x),
            y: fma(a.y, s, self.y),
            z: fma(a.z, s, self.z),
        }
    }
    #[inline]
    #[target_feature(enable = "avx512f")]
    fn scale(self, s: V) -> Self {
        Self {
            x: mul(self.x, s),
            y: mul(self.y, s),
            z: mul(self.z, s),
        }
    }
    #[inline]
    #[target_feature(enable = "avx512f")]
    fn add(self, b: Self) -> Self {
        Self {
            x: add(self.x, b.x),
            y: add(self.y, b.y),
            z: add(self.z, b.z),
        }
    }
    #[inline]
    #[target_feature(enable = "avx512f")]
    fn sub(self, b: Self) -> Self {
        Self {
            x: sub(self.x, b.x),
            y: sub(self.y, b.y),
            z: sub(self.z, b.z),
        }
    }
    #[inline]
    #[target_feature(enable = "avx512f")]
    fn neg(self) -> Self {
        Self {
            x: neg(self.x),
            y: neg(self.y),
            z: neg(self.z),
        }
    }
    #[inline]
    #[target_feature(enable = "avx512f")]
    fn select(m: K, a: Self, b: Self) -> Self {
        Self {
            x: select(m, a.x, b.x),
            y: select(m, a.y, b.y),
            z: select(m, a.z, b.z),
        }
    }
}

// `math.rs`, lane by lane the same operations.

const SQRT_HALF_BITS: i32 = 0x3f35_04f3;
const ROUND_MAGIC: f32 = 12_582_912.0;
const ROUND_MAGIC_BITS: i32 = 0x4b40_0000;

/// `math::log2`.
#[inline]
#[target_feature(enable = "avx512f")]
fn log2(x: V) -> V {
    let b = bits(x);
    let e = _mm512_srai_epi32::<23>(_mm512_sub_epi32(b, _mm512_set1_epi32(SQRT_HALF_BITS)));
    let m = float(_mm512_sub_epi32(b, _mm512_slli_epi32::<23>(e)));
    let t = sub(m, splat(1.0));
    let c = super::math::LOG2_P;
    let mut p = splat(c[7]);
    for &k in c[..7].iter().rev() {
        p = fma(p, t, splat(k));
    }
    fma(t, p, _mm512_cvtepi32_ps(e))
}

/// `math::exp2`.
#[inline]
#[target_feature(enable = "avx512f")]
fn exp2(y: V) -> V {
    let yc = select(ge(y, splat(-126.0)), min(y, splat(0.0)), splat(-127.0));
    let r = add(yc, splat(ROUND_MAGIC));
    let k = sub(r, splat(ROUND_MAGIC));
    let f = sub(yc, k);
    let c = super::math::EXP2_Q;
    let mut q = splat(c[4]);
    for &k in c[..4].iter().rev() {
        q = fma(q, f, splat(k));
    }
    let p = fma(f, q, splat(1.0));
    let ki = _mm512_sub_epi32(bits(r), _mm512_set1_epi32(ROUND_MAGIC_BITS));
    let e = _mm512_max_epi32(
        _mm512_add_epi32(ki, _mm512_set1_epi32(127)),
        _mm512_set1_epi32(0),
    );
    mul(p, float(_mm512_slli_epi32::<23>(e)))
}

/// `math::spec_log`.
#[inline]
#[target_feature(enable = "avx512f")]
fn spec_log(s: V) -> V {
    let zero = select(ge(s, splat(f32::MIN_POSITIVE)), splat(0.0), splat(LS_ZERO));
    add(
        log2(min(max(s, splat(f32::MIN_POSITIVE)), splat(1.0))),
        zero,
    )
}

/// `math::srgb_encode`: the blend there is exact, so a select gives the
/// same value.
#[inline]
#[target_feature(enable = "avx512f")]
fn srgb_encode(v: V) -> V {
    let v = min(max(v, splat(0.0)), splat(1.0));
    let lin = mul(splat(12.92), v);
    let g = exp2(mul(log2(max(v, splat(0.003))), splat(1.0 / 2.4)));
    let gam = fma(splat(1.055), g, splat(-0.055));
    let lin_side = le(v, splat(0.003_130_8));
    let a = select(lin_side, splat(1.0), splat(0.0));
    let b = select(lin_side, splat(0.0), splat(1.0));
    fma(lin, a, mul(gam, b))
}

/// One display byte per lane from an encoded value `e` in `[0, 1]`:
/// `trunc(e * 255 + 0.5)` (the conversion truncates, as the generic
/// kernel's bit trick does).
#[inline]
#[target_feature(enable = "avx512f")]
fn byte(e: V) -> I {
    _mm512_cvttps_epi32(add(mul(e, splat(255.0)), splat(0.5)))
}

/// The sRGB encoding of a colour. Out of line: sRGB frames are rare, and
/// inlined, its polynomials would make the packet function too large for
/// the compiler to inline the rest.
#[inline(never)]
#[target_feature(enable = "avx512f")]
fn srgb3(c: &V3) -> V3 {
    V3 {
        x: srgb_encode(c.x),
        y: srgb_encode(c.y),
        z: srgb_encode(c.z),
    }
}

/// The RGBA words of a packet (background where `!hit`).
#[inline]
#[target_feature(enable = "avx512f")]
fn rgba_words(fs: &Ctx<'_>, c: V3, hit: K) -> I {
    let e = if fs.srgb {
        srgb3(&c)
    } else {
        let (zero, one) = (splat(0.0), splat(1.0));
        V3 {
            x: min(max(c.x, zero), one),
            y: min(max(c.y, zero), one),
            z: min(max(c.z, zero), one),
        }
    };
    let r = byte(e.x);
    let g = _mm512_slli_epi32::<8>(byte(e.y));
    let b = _mm512_slli_epi32::<16>(byte(e.z));
    let px = _mm512_or_si512(
        _mm512_or_si512(r, g),
        _mm512_or_si512(b, _mm512_set1_epi32(0xff00_0000_u32 as i32)),
    );
    _mm512_mask_blend_epi32(hit, _mm512_set1_epi32(fs.background_rgba as i32), px)
}

#[inline]
#[target_feature(enable = "avx512f")]
fn store_words(v: I, s: &mut [u32; W]) {
    // SAFETY: `s` is 64 writable bytes; the store has no alignment need.
    unsafe { _mm512_storeu_si512(s.as_mut_ptr().cast(), v) }
}

/// The materials of a row, one 16-entry table per coefficient, indexed
/// by object id, in vector registers (loaded from the frame's
/// [`LaneTables`], which also give the numbers themselves).
struct Tables<'a> {
    amb: [V; 3],
    n: V,
    kd: [[V; 3]; MAX_LIGHTS],
    ks: [[V; 3]; MAX_LIGHTS],
    nums: &'a LaneTables,
}

/// The largest weight of an attenuated light (`1 / max(den, 1e-6)`).
const MAX_WEIGHT: f32 = 1e6;

/// The numbers behind [`Tables`], made once per frame (when the frame is
/// prepared), so that a row only loads them.
#[derive(Clone, Debug, Default)]
pub(crate) struct LaneTables {
    amb: [[f32; W]; 3],
    n: [f32; W],
    /// Bit `k`: object `k` has a specular term.
    shiny: u32,
    /// Per light: `kd Is Cd`, and `ks Is Cs` (zero for objects without a
    /// specular term, so that they add exactly nothing). A packet that
    /// shows one object (the common case) broadcasts its numbers instead
    /// of looking them up on the shuffle unit.
    kd: [[[f32; W]; 3]; MAX_LIGHTS],
    ks: [[[f32; W]; 3]; MAX_LIGHTS],
    /// Per light: every object's `kd Is Cd` (`ks Is Cs`) is finite, so a
    /// term whose factor is 0 in every lane adds exactly 0 and can be
    /// skipped (an infinite coefficient would make it NaN instead).
    kd_finite: [bool; MAX_LIGHTS],
    ks_finite: [bool; MAX_LIGHTS],
    /// No sum of terms can reach `f32::MAX` (every coefficient finite,
    /// and their sum with the factors' bounds far below it): the caps of
    /// the running sums then change nothing and are skipped.
    bounded: bool,
    /// Every coefficient finite and `bounded`: no sum can be NaN or
    /// infinite (the factors are finite by construction), so no lane is
    /// counted as non-finite and the check is skipped.
    finite: bool,
}

impl LaneTables {
    /// The tables of `fs`'s objects and lights (the first 16 and 8: the
    /// kernel takes no frame with more).
    pub(crate) fn new(fs: &super::FastScene) -> Self {
        let mut amb = [[0.0f32; W]; 3];
        let mut n = [1.0f32; W];
        let mut kd = [[[0.0f32; W]; 3]; MAX_LIGHTS];
        let mut ks = [[[0.0f32; W]; 3]; MAX_LIGHTS];
        let mut shiny = 0;
        let nl = fs.lights.len();
        let mut kd_finite = [true; MAX_LIGHTS];
        let mut ks_finite = [true; MAX_LIGHTS];
        for (k, o) in fs.objects.iter().enumerate().take(W) {
            for c in 0..3 {
                amb[c][k] = o.ambient[c];
            }
            n[k] = o.n;
            if o.ks_pos {
                shiny |= 1 << k;
            }
            for li in 0..nl.min(MAX_LIGHTS) {
                if let Some(cf) = fs.coef.get(k * nl + li) {
                    kd_finite[li] &= cf.kd.iter().all(|v| v.is_finite());
                    ks_finite[li] &= !o.ks_pos || cf.ks.iter().all(|v| v.is_finite());
                    for c in 0..3 {
                        kd[li][c][k] = cf.kd[c];
                        ks[li][c][k] = if o.ks_pos { cf.ks[c] } else { 0.0 };
                    }
                }
            }
        }
        // The largest colour any lane can sum to: the ambient term plus,
        // per light, its coefficients times the factors' bounds (N.L w and
        // the power times w are at most the weight).
        let mut bound = 0.0f32;
        for k in 0..fs.objects.len().min(W) {
            let mut b = amb.iter().map(|a| a[k].abs()).fold(0.0, f32::max);
            for (li, lt) in fs.lights.iter().enumerate().take(MAX_LIGHTS) {
                let wmax = if lt.att.is_some() { MAX_WEIGHT } else { 1.0 };
                let c = (0..3).map(|c| kd[li][c][k].abs() + ks[li][c][k].abs());
                b += c.fold(0.0, f32::max) * wmax;
            }
            bound = bound.max(b);
        }
        Self {
            amb,
            n,
            shiny,
            kd,
            ks,
            kd_finite,
            ks_finite,
            // (A NaN coefficient adds nothing to the bound: its sums are NaN,
            // which a cap leaves as it is.)
            bounded: bound < 1e36,
            finite: bound < 1e36
                && kd_finite.iter().chain(&ks_finite).all(|&f| f)
                && amb.iter().flatten().all(|v| v.is_finite())
                && n.iter().all(|v| v.is_finite()),
        }
    }
}

impl<'a> Tables<'a> {
    #[inline]
    #[target_feature(enable = "avx512f")]
    fn new(fs: &'a Ctx<'_>) -> Self {
        let t = &fs.lanes;
        let v3 = |c: &[[f32; W]; 3]| [load(&c[0]), load(&c[1]), load(&c[2])];
        Self {
            amb: v3(&t.amb),
            n: load(&t.n),
            kd: std::array::from_fn(|li| v3(&t.kd[li])),
            ks: std::array::from_fn(|li| v3(&t.ks[li])),
            nums: t,
        }
    }
}

/// Lane `i` of each component is entry `ids[i] % 16` of its table.
#[inline]
#[target_feature(enable = "avx512f")]
fn lookup3(table: &[V; 3], ids: I) -> V3 {
    V3 {
        x: lookup(table[0], ids),
        y: lookup(table[1], ids),
        z: lookup(table[2], ids),
    }
}

/// Every lane of each component is entry `k` of its table.
#[inline]
#[target_feature(enable = "avx512f")]
fn splat3(numbers: &[[f32; W]; 3], k: usize) -> V3 {
    V3 {
        x: splat(numbers[0][k]),
        y: splat(numbers[1][k]),
        z: splat(numbers[2][k]),
    }
}

/// What a row's packets counted (the generic kernel's packets count in
/// their own tally).
#[derive(Default)]
struct Counts {
    hits: u64,
    diffuse: u64,
    specular: u64,
    non_finite: u64,
}

#[inline]
fn pop(m: K) -> u64 {
    u64::from(m.count_ones())
}

/// One light's factors for a packet, as the cache keeps them.
#[derive(Clone, Copy)]
struct Factors {
    dw: V,
    ls: V,
    wt: V,
}

/// The colour of a packet, summed light by light.
struct Shade {
    acc: V3,
    n: V,
    /// The lanes whose object has a specular term.
    shiny: K,
    /// The object of every hit lane, when the packet shows one.
    single: Option<usize>,
}

impl Shade {
    #[inline]
    #[target_feature(enable = "avx512f")]
    fn new(fs: &Ctx<'_>, tb: &Tables, ids: I, hit: K) -> Self {
        // The object of the first hit lane: if it is every hit lane's, the
        // packet shows one object.
        let mut single = None;
        for k in 0..fs.objects.len().min(W) {
            let mk = _mm512_cmpeq_epi32_mask(ids, _mm512_set1_epi32(k as i32)) & hit;
            if mk != 0 {
                if mk == hit {
                    single = Some(k);
                }
                break;
            }
        }
        if let Some(k) = single {
            return Self {
                acc: splat3(&tb.nums.amb, k),
                n: splat(tb.nums.n[k]),
                shiny: if tb.nums.shiny & (1 << k) != 0 {
                    hit
                } else {
                    0
                },
                single,
            };
        }
        let mut shiny: K = 0;
        let mut rest = tb.nums.shiny;
        while rest != 0 {
            let k = rest.trailing_zeros();
            shiny |= _mm512_cmpeq_epi32_mask(ids, _mm512_set1_epi32(k as i32));
            rest &= rest - 1;
        }
        Self {
            acc: lookup3(&tb.amb, ids),
            n: lookup(tb.n, ids),
            shiny: shiny & hit,
            single,
        }
    }

    /// A coefficient per lane: broadcast for a packet of one object, else
    /// looked up by each lane's object.
    #[inline]
    #[target_feature(enable = "avx512f")]
    fn coef(&self, table: &[V; 3], numbers: &[[f32; W]; 3], ids: I) -> V3 {
        match self.single {
            Some(k) => splat3(numbers, k),
            None => lookup3(table, ids),
        }
    }

    /// Adds light `li`'s terms, in the order of the generic kernel's
    /// `shade_lanes`, and counts them.
    #[inline]
    #[target_feature(enable = "avx512f")]
    #[allow(clippy::too_many_arguments)]
    fn add(
        &mut self,
        fs: &Ctx<'_>,
        tb: &Tables,
        li: usize,
        lt: &super::LightC,
        f: Factors,
        ids: I,
        hit: K,
        counts: &mut Counts,
    ) {
        let zero = splat(0.0);
        // A term whose factor is 0 in every hit lane (an unlit packet, no
        // highlight) adds exactly 0: skipped when its coefficients are
        // finite. A fifth of the frame's work, on the default scene.
        let unlit = hit & ne(f.dw, zero) == 0 && tb.nums.kd_finite[li];
        if lt.plane_dw.is_some() && fs.diffuse && !unlit {
            let kd = self.coef(&tb.kd[li], &tb.nums.kd[li], ids);
            self.acc = self.acc.add_scaled(kd, f.dw);
            counts.diffuse += pop(hit & gt(f.dw, zero));
        }
        let dark = self.shiny & gt(f.ls, splat(LS_ZERO)) == 0 && tb.nums.ks_finite[li];
        if lt.plane_ls.is_some() && self.shiny != 0 && !dark {
            let ks = self.coef(&tb.ks[li], &tb.nums.ks[li], ids);
            let sp = mul(exp2(mul(f.ls, self.n)), f.wt);
            self.acc = self.acc.add_scaled(ks, sp);
            let mut lit = gt(f.ls, splat(LS_ZERO));
            if lt.plane_w.is_some() {
                lit &= gt(f.wt, zero);
            }
            counts.specular += pop(self.shiny & lit);
        }
        if !tb.nums.bounded {
            self.acc = V3 {
                x: cap(self.acc.x, f32::MAX),
                y: cap(self.acc.y, f32::MAX),
                z: cap(self.acc.z, f32::MAX),
            };
        }
    }

    /// The packet's RGBA words; non-finite lanes counted.
    #[inline]
    #[target_feature(enable = "avx512f")]
    fn finish(self, fs: &Ctx<'_>, tb: &Tables, hit: K, counts: &mut Counts) -> I {
        // (The lanes without a hit get the background in `rgba_words`.)
        let c = self.acc;
        if !tb.nums.finite {
            let m = splat(f32::MAX);
            let fin = le(c.x, m) & le(c.y, m) & le(c.z, m);
            counts.non_finite += pop(hit & !fin);
        }
        rgba_words(fs, c, hit)
    }
}

/// The camera ray directions of packet `x0` in row `y`: the generic
/// kernel's `ray_dirs` (no fused multiply-add there, on purpose).
#[inline]
#[target_feature(enable = "avx512f")]
fn ray_dirs(fs: &Ctx<'_>, py: f32, px: &[f32; W]) -> V3 {
    let c = &fs.cam;
    let py = splat(py);
    let px = load(px);
    let d = V3 {
        x: add(
            add(splat(c.forward[0]), mul(splat(c.right[0]), px)),
            mul(splat(c.up[0]), py),
        ),
        y: add(
            add(splat(c.forward[1]), mul(splat(c.right[1]), px)),
            mul(splat(c.up[1]), py),
        ),
        z: add(
            add(splat(c.forward[2]), mul(splat(c.right[2]), px)),
            mul(splat(c.up[2]), py),
        ),
    };
    let len2 = add(add(mul(d.x, d.x), mul(d.y, d.y)), mul(d.z, d.z));
    d.scale(rsqrt(len2))
}

/// The closest hit of the rays `d`: object ids (MISS for none), `t` (0 for
/// none), or `None` when a lane is unsure (the generic kernel decides).
#[inline]
#[target_feature(enable = "avx512f")]
fn primary(fs: &Ctx<'_>, d: V3) -> Option<(I, V)> {
    let zero = splat(0.0);
    let one = splat(1.0);
    let mut tbest = splat(f32::INFINITY);
    let mut obj = _mm512_set1_epi32(MISS);
    let mut unsure: K = 0;
    for (k, o) in fs.objects.iter().enumerate() {
        let kk = _mm512_set1_epi32(k as i32);
        match o.shape {
            ShapeC::Sphere {
                f,
                cc,
                r2,
                eps,
                cone,
                ..
            } => {
                // Every ray outside the sphere's cone: it cannot be hit
                // (and no ray is near its silhouette).
                let axis = V3::splat([cone[0], cone[1], cone[2]]);
                if lt(axis.dot(d), splat(cone[3])) == K::MAX {
                    continue;
                }
                let f = V3::splat(f);
                let b = f.dot(d);
                let l = f.add_scaled(d, neg(b));
                let disc = sub(splat(r2), l.dot(l));
                unsure |= lt(abs(disc), splat(eps));
                let m = ge(disc, zero);
                if m == 0 {
                    continue;
                }
                let sq = sqrt(max(disc, zero));
                let q = sub(neg(b), copysign(sq, b));
                let qnz = ne(q, zero);
                let t0 = quotient(splat(cc), select(qnz, q, one));
                let tn = min(t0, q);
                let tf = max(t0, q);
                let t = select(gt(tn, zero), tn, tf);
                let cand = m & qnz & gt(t, zero);
                unsure |= cand & le(abs(sub(t, tbest)), mul(t, splat(1.0 / 65_536.0)));
                let hit = cand & lt(t, tbest);
                tbest = select(hit, t, tbest);
                obj = _mm512_mask_blend_epi32(hit, obj, kk);
            }
            ShapeC::Plane { n, num, .. } => {
                let den = V3::splat(n).dot(d);
                let dnz = ne(den, zero);
                // The exact division: a grazing ray's `den` can be tiny (below
                // 3e-39), where the estimate of `1 / den` would overflow.
                let t = div(splat(num), select(dnz, den, one));
                let cand = dnz & gt(t, zero);
                unsure |= cand & le(abs(sub(t, tbest)), mul(t, splat(1.0 / 65_536.0)));
                let hit = cand & lt(t, tbest);
                tbest = select(hit, t, tbest);
                obj = _mm512_mask_blend_epi32(hit, obj, kk);
            }
        }
    }
    if unsure != 0 {
        return None;
    }
    let miss = _mm512_cmpeq_epi32_mask(obj, _mm512_set1_epi32(MISS));
    Some((obj, select(miss, zero, tbest)))
}

/// S, N (facing the viewer), V and |N.V| of the hit lanes: the generic
/// kernel's `surface`.
struct Surface {
    s: V3,
    n: V3,
    v: V3,
    nv: V,
}

#[inline]
#[target_feature(enable = "avx512f")]
fn surface(fs: &Ctx<'_>, d: V3, t: V, ids: I, hit: K) -> Surface {
    let s0 = V3::splat(fs.cam.eye).add_scaled(d, t);
    let mut s = s0;
    let mut n = V3::splat([0.0; 3]);
    for (k, o) in fs.objects.iter().enumerate() {
        let mk = _mm512_cmpeq_epi32_mask(ids, _mm512_set1_epi32(k as i32)) & hit;
        if mk == 0 {
            continue;
        }
        match o.shape {
            ShapeC::Sphere { c, f, r, .. } => {
                let radial = V3::splat(f).add_scaled(d, t);
                let rr = max(radial.dot(radial), splat(f32::MIN_POSITIVE));
                let nk = radial.scale(rsqrt(rr));
                let sk = V3::splat(c).add_scaled(nk, splat(r));
                s = V3::select(mk, sk, s);
                n = V3::select(mk, nk, n);
            }
            ShapeC::Plane { n: pn, d: pd, .. } => {
                let pn = V3::splat(pn);
                let res = add(pn.dot(s0), splat(pd));
                let sk = s0.add_scaled(pn, neg(res));
                s = V3::select(mk, sk, s);
                n = V3::select(mk, pn, n);
            }
        }
    }
    let v = d.neg();
    let nv0 = n.dot(v);
    let flip = lt(nv0, splat(0.0));
    let n = V3::select(flip, n.neg(), n);
    Surface {
        s,
        n,
        v,
        nv: abs(nv0),
    }
}

/// Light `lt`'s factors at the hit lanes (no shadows here), or `None` when
/// a lane's point light is extremely near or far (the generic kernel's
/// careful path).
#[inline]
#[target_feature(enable = "avx512f")]
fn light_factors(fs: &Ctx<'_>, lt: &super::LightC, sf: &Surface, hit: K) -> Option<Factors> {
    let zero = splat(0.0);
    let one = splat(1.0);
    let (l, dist) = match lt.geo {
        LightGeo::Directional { l } => (V3::splat(l), splat(f32::INFINITY)),
        LightGeo::Point { p } => {
            let to = V3::splat(p).sub(sf.s);
            let d2 = to.dot(to);
            let ok = ge(d2, splat(1e-30)) & le(d2, splat(1e30));
            if hit & !ok != 0 {
                return None;
            }
            let inv = rsqrt(select(ok, d2, one));
            (to.scale(inv), mul(d2, inv))
        }
    };
    let nl = sf.n.dot(l);
    let lit = gt(nl, zero) & hit;
    let wt = match lt.att {
        Some([kc, kl, kq]) => {
            let den = fma(mul(splat(kq), dist), dist, fma(splat(kl), dist, splat(kc)));
            let fin = le(den, splat(f32::MAX));
            select(fin, div(one, max(den, splat(1e-6))), zero)
        }
        None => one,
    };
    let dw = select(lit, mul(min(nl, one), wt), zero);
    let mut f = Factors {
        dw,
        ls: splat(LS_ZERO),
        wt: one,
    };
    if lt.plane_ls.is_some() {
        let base = if fs.blinn {
            let h = l.add(sf.v);
            let h2 = h.dot(h);
            let ok = gt(h2, splat(1e-30));
            let nh = mul(sf.n.dot(h), rsqrt(select(ok, h2, one)));
            select(ok, nh, zero)
        } else {
            let lv = l.dot(sf.v);
            fma(add(nl, nl), sf.nv, neg(lv))
        };
        let s = min(max(base, zero), one);
        let valid = lit & gt(s, zero) & gt(wt, zero);
        // No lane with a highlight: every lane's `spec_log(0)` is exactly
        // `LS_ZERO`, without the polynomial.
        f.ls = if valid == 0 {
            splat(LS_ZERO)
        } else {
            spec_log(select(valid, s, zero))
        };
        if lt.plane_w.is_some() {
            f.wt = select(lit, wt, zero);
        }
    }
    Some(f)
}

/// Stores light factors into their planes of the row buffer.
#[inline]
#[target_feature(enable = "avx512f")]
fn store_factors(lt: &super::LightC, f: Factors, fb: &mut [f32], w: usize, x0: usize) {
    for (plane, v) in [(lt.plane_dw, f.dw), (lt.plane_ls, f.ls), (lt.plane_w, f.wt)] {
        if let Some(p) = plane
            && let Some(c) = chunk_mut(fb, p * w + x0)
        {
            store_line(v, c);
        }
    }
}

/// Stores `v` to `s` without reading the line first when `s` is a whole
/// cache line (a streaming store): the factor planes are written far more
/// than the caches hold, and a plain store would first fetch each line
/// from memory only to overwrite all of it (-2 to -8 % for a full frame,
/// measured frame by frame against plain stores). Any other `s`: a plain
/// store. [`geometry_row`] ends with a fence, so the row's lines are in
/// memory before another thread is told that the row is done.
#[inline]
#[target_feature(enable = "avx512f")]
fn store_line(v: V, s: &mut [f32; W]) {
    if s.as_ptr().align_offset(64) == 0 {
        // SAFETY: `s` is 16 writable floats starting on a 64-byte boundary;
        // the line is not read or written again before an `_mm_sfence`
        // (`geometry_row` fences before it hands a packet to the generic
        // kernel, and at its end).
        unsafe { _mm512_stream_ps(s.as_mut_ptr(), v) }
    } else {
        store(v, s);
    }
}

/// The primary, lighting and (with `rgba`) shade passes of row `y`, as
/// [`kernel::geometry_row`] computes them.
///
/// Callers make sure that the CPU has AVX-512 F, BW, DQ and VL (and AVX2, FMA, BMI1/2,
/// POPCNT, LZCNT), and [`takes`] must hold for `fs`.
#[target_feature(enable = "avx512f,avx512bw,avx512dq,avx512vl,avx2,fma,bmi1,bmi2,popcnt,lzcnt")]
#[allow(clippy::too_many_arguments)]
pub fn geometry_row(
    fs: &Ctx<'_>,
    y: usize,
    recast: bool,
    obj_row: &mut [u16],
    t_row: &mut [f32],
    fb: &mut [f32],
    mut rgba: Option<&mut [u32]>,
) -> RowCounts {
    let w = fs.cam.w;
    let tb = Tables::new(fs);
    let mut counts = Counts::default();
    let mut generic = Tally::<W>::default();
    let c = &fs.cam;
    let sy = y as f32 + 0.5;
    let py = (1.0 - 2.0 * sy / c.height) * c.half_h;
    // In chunks, in two stages: the rays and closest hits of all the
    // chunk's packets, then their surfaces, lights and shading. Each stage
    // is a shorter chain of dependent operations than a whole packet, and
    // its packets are independent, so the processor overlaps one packet's
    // square roots and divisions with the next packet's work.
    let mut dirs: Chunk = [[0.0f32; CHUNK]; 4];
    let mut ok = [false; CHUNK / W];
    let mut c0 = 0;
    while c0 < w {
        let c1 = (c0 + CHUNK).min(w);
        let mut x0 = c0;
        while x0 < c1 {
            let p = (x0 - c0) / W;
            ok[p] = rays_and_hits(fs, (py, x0, recast), obj_row, t_row, &mut dirs, x0 - c0);
            x0 += W;
        }
        let mut x0 = c0;
        while x0 < c1 {
            let p = (x0 - c0) / W;
            let done = ok[p]
                && packet(
                    fs,
                    &tb,
                    (x0, load_dirs(&dirs, x0 - c0)),
                    obj_row,
                    fb,
                    rgba.as_deref_mut(),
                    &mut counts,
                );
            if !done {
                // The generic kernel reads and rewrites this packet's lines,
                // which may have been streamed: the fence comes first.
                _mm_sfence();
                kernel::geometry_one::<W, true>(
                    fs,
                    y,
                    x0,
                    recast,
                    obj_row,
                    t_row,
                    fb,
                    rgba.as_deref_mut(),
                    &mut generic,
                );
            }
            x0 += W;
        }
        c0 = c1;
    }
    // The streaming stores are weakly ordered: the fence puts them before
    // whatever tells another thread (the shade pass) that the row is done.
    _mm_sfence();
    merge(fs, counts, generic)
}

/// Pixels per chunk of [`geometry_row`]'s stages (its ray directions stay
/// in the first-level cache).
const CHUNK: usize = 256;

/// A chunk's rays between the stages of [`geometry_row`]: their
/// directions (x, y, z) and distances `t`, in the first-level cache.
type Chunk = [[f32; CHUNK]; 4];

/// Stage 1 of [`geometry_row`] for packet `x0`: the camera rays (kept in
/// `dirs` at `at`) and, when `recast`, the closest hits, stored in the row.
/// False when the generic kernel has to do the packet (an unsure lane, the
/// row's end).
#[inline]
#[target_feature(enable = "avx512f,avx512bw,avx512dq,avx512vl,avx2,fma,bmi1,bmi2,popcnt,lzcnt")]
fn rays_and_hits(
    fs: &Ctx<'_>,
    (py, x0, recast): (f32, usize, bool),
    obj_row: &mut [u16],
    t_row: &mut [f32],
    dirs: &mut Chunk,
    at: usize,
) -> bool {
    let Some(px) = chunk(&fs.px, x0) else {
        return false;
    };
    let d = ray_dirs(fs, py, px);
    let [dx, dy, dz, dt] = dirs;
    let (Some(x), Some(y), Some(z), Some(tc)) = (
        chunk_mut(dx, at),
        chunk_mut(dy, at),
        chunk_mut(dz, at),
        chunk_mut(dt, at),
    ) else {
        return false;
    };
    store(d.x, x);
    store(d.y, y);
    store(d.z, z);
    if !recast {
        // The distances of the cached hits, for the second stage.
        return match (chunk(obj_row, x0), chunk(t_row, x0)) {
            (Some(_), Some(tr)) => {
                store(load(tr), tc);
                true
            }
            _ => false,
        };
    }
    let Some((ids, t)) = primary(fs, d) else {
        return false;
    };
    match (chunk_mut(obj_row, x0), chunk_mut(t_row, x0)) {
        (Some(o), Some(tr)) => {
            store_ids(ids, o);
            // The second stage reads `t` from the chunk; the row's copy is
            // for later frames (a light move) and is streamed out.
            store(t, tc);
            store_line(t, tr);
            true
        }
        _ => false,
    }
}

/// The ray directions and distances of the packet at `at` of a chunk.
#[inline]
#[target_feature(enable = "avx512f")]
fn load_dirs(dirs: &Chunk, at: usize) -> Option<(V3, V)> {
    match (
        chunk(&dirs[0], at),
        chunk(&dirs[1], at),
        chunk(&dirs[2], at),
        chunk(&dirs[3], at),
    ) {
        (Some(x), Some(y), Some(z), Some(t)) => Some((
            V3 {
                x: load(x),
                y: load(y),
                z: load(z),
            },
            load(t),
        )),
        _ => None,
    }
}

/// Stage 2 of [`geometry_row`] for packet `x0` with ray directions `d`:
/// surface, lights and (with `rgba`) shading; false (the generic kernel
/// then does the packet) when a lane needs the careful path.
#[inline]
#[target_feature(enable = "avx512f,avx512bw,avx512dq,avx512vl,avx2,fma,bmi1,bmi2,popcnt,lzcnt")]
#[allow(clippy::too_many_arguments)]
fn packet(
    fs: &Ctx<'_>,
    tb: &Tables,
    (x0, dt): (usize, Option<(V3, V)>),
    obj_row: &[u16],
    fb: &mut [f32],
    rgba: Option<&mut [u32]>,
    counts: &mut Counts,
) -> bool {
    let w = fs.cam.w;
    let (Some((d, t)), Some(o)) = (dt, chunk(obj_row, x0)) else {
        return false;
    };
    let ids = load_ids(o);
    let hit = _mm512_cmpneq_epi32_mask(ids, _mm512_set1_epi32(MISS));
    let mut local = Counts::default();
    let mut words = _mm512_set1_epi32(fs.background_rgba as i32);
    if hit != 0 {
        let sf = surface(fs, d, t, ids, hit);
        let mut sh = Shade::new(fs, tb, ids, hit);
        for (li, lt) in fs.lights.iter().enumerate().take(MAX_LIGHTS) {
            // A lane that needs the careful path hands the packet back;
            // the factors stored so far are then stored again, the same.
            let Some(f) = light_factors(fs, lt, &sf, hit) else {
                return false;
            };
            store_factors(lt, f, fb, w, x0);
            if rgba.is_some() {
                sh.add(fs, tb, li, lt, f, ids, hit, &mut local);
            }
        }
        if rgba.is_some() {
            words = sh.finish(fs, tb, hit, &mut local);
        }
    }
    if let Some(rgba) = rgba
        && (hit != 0 || !fs.keep_background)
    {
        match chunk_mut(rgba, x0) {
            Some(c) => store_words(words, c),
            None => return false,
        }
    }
    counts.hits += pop(hit);
    counts.diffuse += local.diffuse;
    counts.specular += local.specular;
    counts.non_finite += local.non_finite;
    true
}

/// The shade pass of row `y` from the cached ids and factors, as
/// [`kernel::shade_row`] computes it (without reflection, refraction or a
/// linear copy: those rows go to the generic kernel).
///
/// Callers make sure of what [`geometry_row`] needs.
#[target_feature(enable = "avx512f,avx512bw,avx512dq,avx512vl,avx2,fma,bmi1,bmi2,popcnt,lzcnt")]
pub fn shade_row(fs: &Ctx<'_>, obj_row: &[u16], fb: &[f32], rgba: &mut [u32]) -> RowCounts {
    let w = fs.cam.w;
    let tb = Tables::new(fs);
    let mut counts = Counts::default();
    let mut generic = Tally::<W>::default();
    let mut x0 = 0;
    while x0 < w {
        let done = match (chunk(obj_row, x0), chunk_mut(rgba, x0)) {
            (Some(o), Some(px)) => {
                shade_packet(fs, &tb, load_ids(o), fb, x0, px, &mut counts);
                true
            }
            _ => false,
        };
        if !done {
            kernel::shade_one::<W, true>(fs, x0, obj_row, fb, None, rgba, None, &mut generic);
        }
        x0 += W;
    }
    let mut c = merge(fs, counts, generic);
    c.evals = 0;
    c
}

/// One packet of [`shade_row`].
#[inline]
#[target_feature(enable = "avx512f,avx512bw,avx512dq,avx512vl,avx2,fma,bmi1,bmi2,popcnt,lzcnt")]
fn shade_packet(
    fs: &Ctx<'_>,
    tb: &Tables,
    ids: I,
    fb: &[f32],
    x0: usize,
    px: &mut [u32; W],
    counts: &mut Counts,
) {
    let w = fs.cam.w;
    let hit = _mm512_cmpneq_epi32_mask(ids, _mm512_set1_epi32(MISS));
    if fs.dirty != 0 {
        // A partial re-shade: only packets showing an edited object.
        let mut d = fs.dirty;
        let mut shows = false;
        while d != 0 && !shows {
            let k = d.trailing_zeros();
            shows = _mm512_cmpeq_epi32_mask(ids, _mm512_set1_epi32(k as i32)) & hit != 0;
            d &= d - 1;
        }
        if !shows {
            return;
        }
    }
    counts.hits += pop(hit);
    if hit == 0 {
        if !fs.keep_background {
            store_words(_mm512_set1_epi32(fs.background_rgba as i32), px);
        }
        return;
    }
    let mut sh = Shade::new(fs, tb, ids, hit);
    for (li, lt) in fs.lights.iter().enumerate().take(MAX_LIGHTS) {
        let f = Factors {
            dw: load_plane(fb, lt.plane_dw, w, x0, 0.0),
            ls: load_plane(fb, lt.plane_ls, w, x0, LS_ZERO),
            wt: load_plane(fb, lt.plane_w, w, x0, 1.0),
        };
        sh.add(fs, tb, li, lt, f, ids, hit, counts);
    }
    store_words(sh.finish(fs, tb, hit, counts), px);
}

/// Plane `p`'s lanes of packet `x0` (`none` in every lane without a plane).
#[inline]
#[target_feature(enable = "avx512f")]
fn load_plane(fb: &[f32], p: Option<usize>, w: usize, x0: usize, none: f32) -> V {
    match p {
        Some(p) => match chunk(fb, p * w + x0) {
            Some(c) => load(c),
            None => splat(none),
        },
        None => splat(none),
    }
}

/// This kernel's counts plus those of the packets the generic kernel did
/// (no shadow rays: this kernel takes no frame with shadows).
fn merge(fs: &Ctx<'_>, c: Counts, generic: Tally<W>) -> RowCounts {
    RowCounts::of_hits(fs, c.hits, 0, [c.diffuse, c.specular, c.non_finite])
        .merged(generic.finish(fs))
}
