//! The hand-written kernels for AVX2 and FMA: the packets of `avx512.rs`
//! (see its documentation for what they do differently from the generic
//! kernels, and why), with 8 lanes in the 256-bit registers that most
//! laptops and classroom PCs have.
//!
//! The packets themselves are written once, in `packets.rs`, which this
//! module includes after defining the lane operations with AVX2's
//! instructions. What differs from AVX-512:
//!
//! * **Masks are vectors.** AVX2 has no mask registers: a comparison gives
//!   a lane of all ones or all zeros, a select is a blend by those lanes,
//!   and the per-packet tests (no lane, every lane, how many) read the
//!   lanes' sign bits (`vmovmskps`, `vtestps`).
//! * **12-bit estimates.** `vrsqrtps` and `vrcpps` give 12 bits, not 14;
//!   one Newton step takes them within a few units in the last place, so
//!   a display code differs from the generic kernels' a little more often
//!   (`tests/fast.rs` holds both kernels to the same limits).
//! * **Tables of 8.** A packet that shows several objects looks its
//!   coefficients up with one `vpermps` per table, which covers 8 entries:
//!   these kernels take frames of at most 8 objects.
//! * **Half-line streaming stores.** A packet of the factor planes is 32
//!   bytes, half a cache line; two packets in a row fill one, and the
//!   processor's write-combining buffers join them before they go out.

#![allow(unsafe_code)]
// The intrinsics' names are the processor's; their arguments are few.
#![allow(clippy::many_single_char_names)]
// Lane loops index several arrays by light at once.
#![allow(clippy::needless_range_loop)]

use super::kernel::{self, MISS16, Tally};
use super::lanes::{LaneTables, MAX_LIGHTS, TABLE};
use super::math::LS_ZERO;
use super::{Ctx, LightGeo, RowCounts, ShapeC};
use std::arch::x86_64::{
    __m256, __m256i, _CMP_GE_OQ, _CMP_GT_OQ, _CMP_LE_OQ, _CMP_LT_OQ, _CMP_NEQ_UQ, _mm_loadu_si128,
    _mm_storeu_si128, _mm256_add_epi32, _mm256_add_ps, _mm256_and_ps, _mm256_andnot_ps,
    _mm256_blendv_ps, _mm256_castps_si256, _mm256_castsi256_ps, _mm256_castsi256_si128,
    _mm256_cmp_ps, _mm256_cmpeq_epi32, _mm256_cvtepi32_ps, _mm256_cvtepu16_epi32,
    _mm256_cvttps_epi32, _mm256_div_ps, _mm256_fmadd_ps, _mm256_fnmadd_ps, _mm256_loadu_ps,
    _mm256_max_epi32, _mm256_max_ps, _mm256_min_ps, _mm256_movemask_ps, _mm256_mul_ps,
    _mm256_or_ps, _mm256_or_si256, _mm256_packus_epi32, _mm256_permute4x64_epi64,
    _mm256_permutevar8x32_ps, _mm256_rcp_ps, _mm256_rsqrt_ps, _mm256_set1_epi32, _mm256_set1_ps,
    _mm256_slli_epi32, _mm256_sqrt_ps, _mm256_srai_epi32, _mm256_storeu_ps, _mm256_storeu_si256,
    _mm256_stream_ps, _mm256_sub_epi32, _mm256_sub_ps, _mm256_testz_ps, _mm256_xor_ps,
};
use std::ops::{BitAnd, BitAndAssign, BitOr, BitOrAssign, Not};

/// Lanes per packet.
const W: usize = 8;
/// The most objects: one 8-entry table lookup per coefficient.
const MAX_OBJECTS: usize = 8;
const MISS: i32 = MISS16 as i32;
const _: () = assert!(MAX_OBJECTS <= TABLE && W <= TABLE);

/// The primary, lighting and (with `rgba`) shade passes of row `y`, as
/// [`kernel::geometry_row`] computes them.
///
/// Callers make sure that the CPU has AVX2 and FMA (and BMI1/2, POPCNT,
/// LZCNT), and [`takes`] must hold for `fs`.
#[target_feature(enable = "avx2,fma,bmi1,bmi2,popcnt,lzcnt")]
#[allow(clippy::too_many_arguments)]
pub fn geometry_row(
    fs: &Ctx<'_>,
    y: usize,
    recast: bool,
    obj_row: &mut [u16],
    t_row: &mut [f32],
    fb: &mut [f32],
    rgba: Option<&mut [u32]>,
) -> RowCounts {
    geometry_lanes(fs, y, recast, obj_row, t_row, fb, rgba)
}

/// The shade pass of row `y` from the cached ids and factors, as
/// [`kernel::shade_row`] computes it (without reflection, refraction or a
/// linear copy: those rows go to the generic kernel).
///
/// With `powers`, the row's planes of specular powers (one per light),
/// stored for a later [`colour_row`].
///
/// Callers make sure of what [`geometry_row`] needs.
#[target_feature(enable = "avx2,fma,bmi1,bmi2,popcnt,lzcnt")]
pub fn shade_row(
    fs: &Ctx<'_>,
    obj_row: &[u16],
    fb: &[f32],
    rgba: &mut [u32],
    powers: Option<&mut [f32]>,
) -> RowCounts {
    shade_lanes(fs, obj_row, fb, rgba, powers)
}

/// The pixels of [`shade_row`] after an edit of light colours only, from
/// the powers that a [`shade_row`] of the same factors stored (see
/// `colour_lanes`).
///
/// Callers make sure of what [`geometry_row`] needs, and that every
/// coefficient of the frame is finite. False, with nothing done, if the row
/// buffers do not fit the frame.
#[target_feature(enable = "avx2,fma,bmi1,bmi2,popcnt,lzcnt")]
pub fn colour_row(
    fs: &Ctx<'_>,
    obj_row: &[u16],
    fb: &[f32],
    powers: &[f32],
    rgba: &mut [u32],
) -> bool {
    colour_lanes(fs, obj_row, fb, powers, rgba)
}

/// The sRGB encoding of a colour, out of line (sRGB frames are rare).
#[inline(never)]
#[target_feature(enable = "avx2,fma")]
fn srgb3(c: &V3) -> V3 {
    V3 {
        x: srgb_encode(c.x),
        y: srgb_encode(c.y),
        z: srgb_encode(c.z),
    }
}

type V = __m256;
type I = __m256i;

/// A mask: each lane all ones (set) or all zeros, as AVX2's comparisons
/// make them.
#[derive(Clone, Copy)]
struct K(__m256);

impl BitAnd for K {
    type Output = K;
    #[inline(always)]
    fn bitand(self, b: K) -> K {
        K(unsafe { _mm256_and_ps(self.0, b.0) })
    }
}

impl BitOr for K {
    type Output = K;
    #[inline(always)]
    fn bitor(self, b: K) -> K {
        K(unsafe { _mm256_or_ps(self.0, b.0) })
    }
}

impl BitAndAssign for K {
    #[inline(always)]
    fn bitand_assign(&mut self, b: K) {
        *self = *self & b;
    }
}

impl BitOrAssign for K {
    #[inline(always)]
    fn bitor_assign(&mut self, b: K) {
        *self = *self | b;
    }
}

impl Not for K {
    type Output = K;
    #[inline(always)]
    fn not(self) -> K {
        K(unsafe { _mm256_xor_ps(self.0, _mm256_castsi256_ps(_mm256_set1_epi32(-1))) })
    }
}

// The lane operations, each the generic kernel's operation of the same
// name (see `simd.rs` and `math.rs`).
//
// SAFETY (every `unsafe` block of these operations): the intrinsics need
// AVX2 and FMA. These functions are private and inlined into
// `geometry_row`, `shade_row` and `srgb3` only, which enable those
// features and which `dispatch` calls on a CPU that has them.

#[inline(always)]
fn splat(v: f32) -> V {
    unsafe { _mm256_set1_ps(v) }
}
#[inline(always)]
fn add(a: V, b: V) -> V {
    unsafe { _mm256_add_ps(a, b) }
}
#[inline(always)]
fn sub(a: V, b: V) -> V {
    unsafe { _mm256_sub_ps(a, b) }
}
#[inline(always)]
fn mul(a: V, b: V) -> V {
    unsafe { _mm256_mul_ps(a, b) }
}
#[inline(always)]
fn div(a: V, b: V) -> V {
    unsafe { _mm256_div_ps(a, b) }
}
/// `a * b + c`, fused.
#[inline(always)]
fn fma(a: V, b: V, c: V) -> V {
    unsafe { _mm256_fmadd_ps(a, b, c) }
}
/// `c - a * b`, fused.
#[inline(always)]
fn fnma(a: V, b: V, c: V) -> V {
    unsafe { _mm256_fnmadd_ps(a, b, c) }
}
/// `a < b ? a : b` (`b` when either is NaN), as `math::min`.
#[inline(always)]
fn min(a: V, b: V) -> V {
    unsafe { _mm256_min_ps(a, b) }
}
/// `a > b ? a : b` (`b` when either is NaN), as `math::max`.
#[inline(always)]
fn max(a: V, b: V) -> V {
    unsafe { _mm256_max_ps(a, b) }
}
#[inline(always)]
fn sqrt(a: V) -> V {
    unsafe { _mm256_sqrt_ps(a) }
}
/// The processor's estimate of `1 / sqrt(a)`, within `1.5 * 2^-12`
/// (relative).
#[inline(always)]
fn rsqrt_estimate(a: V) -> V {
    unsafe { _mm256_rsqrt_ps(a) }
}
/// The processor's estimate of `1 / b`, within `1.5 * 2^-12` (relative).
#[inline(always)]
fn rcp_estimate(b: V) -> V {
    unsafe { _mm256_rcp_ps(b) }
}
#[inline(always)]
fn bits(a: V) -> I {
    unsafe { _mm256_castps_si256(a) }
}
#[inline(always)]
fn float(a: I) -> V {
    unsafe { _mm256_castsi256_ps(a) }
}
#[inline(always)]
fn neg(a: V) -> V {
    unsafe { _mm256_xor_ps(a, splat(-0.0)) }
}
#[inline(always)]
fn abs(a: V) -> V {
    unsafe { _mm256_andnot_ps(splat(-0.0), a) }
}
/// `|a|` with the sign of `s`.
#[inline(always)]
fn copysign(a: V, s: V) -> V {
    unsafe {
        _mm256_or_ps(
            _mm256_andnot_ps(splat(-0.0), a),
            _mm256_and_ps(splat(-0.0), s),
        )
    }
}
/// `m ? a : b` per lane.
#[inline(always)]
fn select(m: K, a: V, b: V) -> V {
    unsafe { _mm256_blendv_ps(b, a, m.0) }
}
#[inline(always)]
fn lt(a: V, b: V) -> K {
    K(unsafe { _mm256_cmp_ps::<_CMP_LT_OQ>(a, b) })
}
#[inline(always)]
fn le(a: V, b: V) -> K {
    K(unsafe { _mm256_cmp_ps::<_CMP_LE_OQ>(a, b) })
}
#[inline(always)]
fn gt(a: V, b: V) -> K {
    K(unsafe { _mm256_cmp_ps::<_CMP_GT_OQ>(a, b) })
}
#[inline(always)]
fn ge(a: V, b: V) -> K {
    K(unsafe { _mm256_cmp_ps::<_CMP_GE_OQ>(a, b) })
}
/// `a != b` (true when either is NaN, as Rust's `!=`).
#[inline(always)]
fn ne(a: V, b: V) -> K {
    K(unsafe { _mm256_cmp_ps::<_CMP_NEQ_UQ>(a, b) })
}

// Masks.

/// No lane.
#[inline(always)]
fn no_lanes() -> K {
    K(splat(0.0))
}
/// Whether no lane of `m` is set (no sign bit).
#[inline(always)]
fn none(m: K) -> bool {
    unsafe { _mm256_testz_ps(m.0, m.0) != 0 }
}
/// The lanes of `m` as the bits of an integer.
#[inline(always)]
fn bitmask(m: K) -> u32 {
    unsafe { _mm256_movemask_ps(m.0) as u32 }
}
/// Whether every lane of `m` is set.
#[inline(always)]
fn all(m: K) -> bool {
    bitmask(m) == 0xff
}
/// Whether `a` and `b` set the same lanes.
#[inline(always)]
fn same(a: K, b: K) -> bool {
    bitmask(a) == bitmask(b)
}
/// The lanes set.
#[inline(always)]
fn pop(m: K) -> u64 {
    u64::from(bitmask(m).count_ones())
}

// Integer lanes.

#[inline(always)]
fn isplat(v: i32) -> I {
    unsafe { _mm256_set1_epi32(v) }
}
#[inline(always)]
fn iadd(a: I, b: I) -> I {
    unsafe { _mm256_add_epi32(a, b) }
}
#[inline(always)]
fn isub(a: I, b: I) -> I {
    unsafe { _mm256_sub_epi32(a, b) }
}
#[inline(always)]
fn imax(a: I, b: I) -> I {
    unsafe { _mm256_max_epi32(a, b) }
}
#[inline(always)]
fn ior(a: I, b: I) -> I {
    unsafe { _mm256_or_si256(a, b) }
}
/// `a << N`.
#[inline(always)]
fn shl<const N: i32>(a: I) -> I {
    unsafe { _mm256_slli_epi32::<N>(a) }
}
/// `a >> N`, the sign bit shifted in.
#[inline(always)]
fn sra<const N: i32>(a: I) -> I {
    unsafe { _mm256_srai_epi32::<N>(a) }
}
#[inline(always)]
fn ieq(a: I, b: I) -> K {
    K(float(unsafe { _mm256_cmpeq_epi32(a, b) }))
}
#[inline(always)]
fn ine(a: I, b: I) -> K {
    !ieq(a, b)
}
/// `m ? a : b` per lane.
#[inline(always)]
fn iselect(m: K, a: I, b: I) -> I {
    bits(select(m, float(a), float(b)))
}
/// The integer lanes as floats.
#[inline(always)]
fn itof(a: I) -> V {
    unsafe { _mm256_cvtepi32_ps(a) }
}
/// The float lanes as integers, truncated.
#[inline(always)]
fn ftoi(a: V) -> I {
    unsafe { _mm256_cvttps_epi32(a) }
}
/// Lane `i` shows entry `idx[i] % 8` of a table of 8 floats.
#[inline(always)]
fn lookup(table: V, idx: I) -> V {
    unsafe { _mm256_permutevar8x32_ps(table, idx) }
}

// Memory.

#[inline(always)]
fn load(s: &[f32; W]) -> V {
    // (And: `s` is 8 readable floats; the load has no alignment need.)
    unsafe { _mm256_loadu_ps(s.as_ptr()) }
}
/// The first 8 entries of a table.
#[inline(always)]
fn load_table(s: &[f32; TABLE]) -> V {
    // (And: the table has at least 8 floats.)
    unsafe { _mm256_loadu_ps(s.as_ptr()) }
}
#[inline(always)]
fn store(v: V, s: &mut [f32; W]) {
    // (And: `s` is 8 writable floats; the store has no alignment need.)
    unsafe { _mm256_storeu_ps(s.as_mut_ptr(), v) }
}
#[inline(always)]
fn store_words(v: I, s: &mut [u32; W]) {
    // (And: `s` is 32 writable bytes; the store has no alignment need.)
    unsafe { _mm256_storeu_si256(s.as_mut_ptr().cast(), v) }
}
/// 8 object ids, widened to 32 bits.
#[inline(always)]
fn load_ids(s: &[u16; W]) -> I {
    // (And: `s` is 16 readable bytes; the load has no alignment need.)
    unsafe { _mm256_cvtepu16_epi32(_mm_loadu_si128(s.as_ptr().cast())) }
}
/// Stores the low 16 bits of each lane (ids are at most 65535, which the
/// unsigned saturation of `vpackusdw` keeps).
#[inline(always)]
fn store_ids(v: I, s: &mut [u16; W]) {
    // (And: `s` is 16 writable bytes; the store has no alignment need.)
    unsafe {
        // Packs within each 128-bit half: lanes 0-3 and 4-7 land in the
        // first 64 bits of each half, which the permute puts side by side.
        let p = _mm256_packus_epi32(v, v);
        let p = _mm256_permute4x64_epi64::<0b1000>(p);
        _mm_storeu_si128(s.as_mut_ptr().cast(), _mm256_castsi256_si128(p));
    }
}
/// Bytes of a packet of floats: the alignment a streaming store needs
/// (half a cache line here: two packets in a row fill one, and the
/// write-combining buffers join them before they go out).
const STREAM_BYTES: usize = 32;
/// Stores `v` to `s`, which starts on a multiple of [`STREAM_BYTES`],
/// without reading its line first (see `store_line`).
#[inline(always)]
fn stream(v: V, s: &mut [f32; W]) {
    // (And: `s` is 8 writable floats on a 32-byte boundary.)
    unsafe { _mm256_stream_ps(s.as_mut_ptr(), v) }
}

include!("packets.rs");
