//! The hand-written kernels for AVX2 and FMA: the packets of `avx512.rs`
//! (see its documentation for what they do differently from the generic
//! kernels, and why), in the 256-bit registers that most laptops and
//! classroom PCs have.
//!
//! The packets themselves are written once, in `packets.rs`, which this
//! module includes after defining the lane operations with AVX2's
//! instructions. What differs from AVX-512:
//!
//! * **Two registers per value.** A packet is 16 lanes, as with AVX-512,
//!   held as two 8-lane registers that every operation treats alike. The
//!   halves are independent chains of work that the processor interleaves,
//!   which hides the latency of each operation; and the per-packet work is
//!   shared by twice the pixels of a packet of 8 lanes (see [`R`]).
//! * **Masks are vectors.** AVX2 has no mask registers: a comparison gives
//!   a lane of all ones or all zeros, a select is a blend by those lanes,
//!   and the per-packet tests (no lane, every lane, how many) read the
//!   lanes' sign bits (`vmovmskps`, `vtestps`).
//! * **12-bit estimates.** `vrsqrtps` and `vrcpps` give 12 bits, not 14;
//!   one Newton step takes them within a few units in the last place, so
//!   a display code differs from the generic kernels' a little more often
//!   (`tests/fast.rs` holds both kernels to the same limits).
//! * **Tables of 8.** A packet that shows several objects looks its
//!   coefficients up with one `vpermps` per register, which covers 8
//!   entries: these kernels take frames of at most 8 objects.

#![allow(unsafe_code)]
// The intrinsics' names are the processor's; their arguments are few.
#![allow(clippy::many_single_char_names)]
// Lane loops index several arrays by light at once.
#![allow(clippy::needless_range_loop)]

use super::kernel::{self, MISS16, Tally};
use super::lanes::{LaneTables, MAX_LIGHTS, TABLE};
use super::math::{LS_ZERO, Power};
use super::{Ctx, LightGeo, RowCounts, RowScratch, ShapeC};
use std::arch::x86_64::{
    __m256, __m256i, _CMP_GE_OQ, _CMP_GT_OQ, _CMP_LE_OQ, _CMP_LT_OQ, _CMP_NEQ_UQ, _mm_loadu_si128,
    _mm256_add_epi32, _mm256_add_ps, _mm256_and_ps, _mm256_andnot_ps, _mm256_blendv_ps,
    _mm256_castps_si256, _mm256_castsi256_ps, _mm256_cmp_ps, _mm256_cmpeq_epi32,
    _mm256_cvtepi32_ps, _mm256_cvtepu16_epi32, _mm256_cvttps_epi32, _mm256_div_ps, _mm256_fmadd_ps,
    _mm256_fnmadd_ps, _mm256_loadu_ps, _mm256_max_epi32, _mm256_max_ps, _mm256_min_ps,
    _mm256_movemask_ps, _mm256_mul_ps, _mm256_or_ps, _mm256_packus_epi32, _mm256_permute4x64_epi64,
    _mm256_permutevar8x32_ps, _mm256_rcp_ps, _mm256_rsqrt_ps, _mm256_set1_epi32, _mm256_set1_ps,
    _mm256_slli_epi32, _mm256_sqrt_ps, _mm256_srai_epi32, _mm256_storeu_ps, _mm256_storeu_si256,
    _mm256_stream_ps, _mm256_sub_epi32, _mm256_sub_ps, _mm256_testc_ps, _mm256_testz_ps,
    _mm256_xor_ps,
};
use std::ops::{BitAnd, BitAndAssign, BitOr, BitOrAssign, Not};

/// Lanes per packet.
const W: usize = 16;
/// The most objects: one 8-entry table lookup per coefficient.
const MAX_OBJECTS: usize = 8;
const MISS: i32 = MISS16 as i32;
const _: () = assert!(MAX_OBJECTS <= TABLE);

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
    scratch: &mut RowScratch,
) -> RowCounts {
    geometry_lanes(fs, y, recast, obj_row, t_row, fb, rgba, &mut scratch.rays)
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

/// 256-bit registers per value: a packet of [`W`] lanes is this many
/// independent 8-lane halves.
///
/// Why two and not one: a packet's work is one long chain of dependent
/// operations (a square root waits for the discriminant, the normal waits
/// for the square root, the power waits for the normal...), and an 8-lane
/// packet alone leaves the processor waiting on each link's latency (4-5
/// cycles for an FMA, 13+ for a square root). Two halves give it two
/// chains that it interleaves, which the out-of-order core does by itself
/// once they are in the same instruction stream. Four halves gained
/// nothing more on Zen 2: 16 registers no longer hold a packet's live
/// values and the kernel spills to the stack.
const R: usize = W / 8;
const _: () = assert!(R * 8 == W && R.is_multiple_of(2));

/// A packet of floats: `R` registers of 8 lanes, lane `i` in register
/// `i / 8`.
#[derive(Clone, Copy)]
struct V([__m256; R]);

/// A packet of 32-bit integers, laid out as [`V`].
#[derive(Clone, Copy)]
struct I([__m256i; R]);

/// A mask: each lane all ones (set) or all zeros, as AVX2's comparisons
/// make them.
#[derive(Clone, Copy)]
struct K([__m256; R]);

/// `$T` of `$f` applied to register `i` of every argument, for each `i`:
/// one instruction per register, the registers independent of each other.
///
/// The arguments are names, so that the `unsafe` block holds the
/// intrinsic alone (an argument computed in it would escape the compiler's
/// checks).
///
/// SAFETY (every use, and every other `unsafe` block of the lane
/// operations below): the intrinsics need AVX2 and FMA. These functions are
/// private and called only from `geometry_row`, `shade_row`, `colour_row`
/// and `srgb3`, which enable those features and which `dispatch` calls only
/// on a CPU that has them. The memory operations' further needs are stated
/// where they are.
macro_rules! each {
    ($T:ident, $f:expr, $($a:ident),*) => {
        $T(std::array::from_fn(|i| unsafe { ($f)($($a.0[i]),*) }))
    };
}

impl BitAnd for K {
    type Output = K;
    #[inline(always)]
    fn bitand(self, b: K) -> K {
        each!(K, _mm256_and_ps, self, b)
    }
}

impl BitOr for K {
    type Output = K;
    #[inline(always)]
    fn bitor(self, b: K) -> K {
        each!(K, _mm256_or_ps, self, b)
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
        let ones = K([unsafe { _mm256_castsi256_ps(_mm256_set1_epi32(-1)) }; R]);
        each!(K, _mm256_xor_ps, self, ones)
    }
}

// The lane operations, each the generic kernel's operation of the same
// name (see `simd.rs` and `math.rs`).

#[inline(always)]
fn splat(v: f32) -> V {
    V([unsafe { _mm256_set1_ps(v) }; R])
}
#[inline(always)]
fn add(a: V, b: V) -> V {
    each!(V, _mm256_add_ps, a, b)
}
#[inline(always)]
fn sub(a: V, b: V) -> V {
    each!(V, _mm256_sub_ps, a, b)
}
#[inline(always)]
fn mul(a: V, b: V) -> V {
    each!(V, _mm256_mul_ps, a, b)
}
#[inline(always)]
fn div(a: V, b: V) -> V {
    each!(V, _mm256_div_ps, a, b)
}
/// `a * b + c`, fused.
#[inline(always)]
fn fma(a: V, b: V, c: V) -> V {
    each!(V, _mm256_fmadd_ps, a, b, c)
}
/// `c - a * b`, fused.
#[inline(always)]
fn fnma(a: V, b: V, c: V) -> V {
    each!(V, _mm256_fnmadd_ps, a, b, c)
}
/// `a < b ? a : b` (`b` when either is NaN), as `math::min`.
#[inline(always)]
fn min(a: V, b: V) -> V {
    each!(V, _mm256_min_ps, a, b)
}
/// `a > b ? a : b` (`b` when either is NaN), as `math::max`.
#[inline(always)]
fn max(a: V, b: V) -> V {
    each!(V, _mm256_max_ps, a, b)
}
#[inline(always)]
fn sqrt(a: V) -> V {
    each!(V, _mm256_sqrt_ps, a)
}
/// The processor's estimate of `1 / sqrt(a)`, within `1.5 * 2^-12`
/// (relative).
#[inline(always)]
fn rsqrt_estimate(a: V) -> V {
    each!(V, _mm256_rsqrt_ps, a)
}
/// The processor's estimate of `1 / b`, within `1.5 * 2^-12` (relative).
#[inline(always)]
fn rcp_estimate(b: V) -> V {
    each!(V, _mm256_rcp_ps, b)
}
#[inline(always)]
fn bits(a: V) -> I {
    each!(I, _mm256_castps_si256, a)
}
#[inline(always)]
fn float(a: I) -> V {
    each!(V, _mm256_castsi256_ps, a)
}
#[inline(always)]
fn neg(a: V) -> V {
    let sign_bit = splat(-0.0);
    each!(V, _mm256_xor_ps, a, sign_bit)
}
#[inline(always)]
fn abs(a: V) -> V {
    let sign_bit = splat(-0.0);
    each!(V, _mm256_andnot_ps, sign_bit, a)
}
/// `|a|` with the sign of `s`.
#[inline(always)]
fn copysign(a: V, s: V) -> V {
    let sign_bit = splat(-0.0);
    let magnitude = each!(V, _mm256_andnot_ps, sign_bit, a);
    let sign = each!(V, _mm256_and_ps, sign_bit, s);
    each!(V, _mm256_or_ps, magnitude, sign)
}
/// `m ? a : b` per lane.
#[inline(always)]
fn select(m: K, a: V, b: V) -> V {
    each!(V, _mm256_blendv_ps, b, a, m)
}
#[inline(always)]
fn lt(a: V, b: V) -> K {
    each!(K, _mm256_cmp_ps::<_CMP_LT_OQ>, a, b)
}
#[inline(always)]
fn le(a: V, b: V) -> K {
    each!(K, _mm256_cmp_ps::<_CMP_LE_OQ>, a, b)
}
#[inline(always)]
fn gt(a: V, b: V) -> K {
    each!(K, _mm256_cmp_ps::<_CMP_GT_OQ>, a, b)
}
#[inline(always)]
fn ge(a: V, b: V) -> K {
    each!(K, _mm256_cmp_ps::<_CMP_GE_OQ>, a, b)
}
/// `a != b` (true when either is NaN, as Rust's `!=`).
#[inline(always)]
fn ne(a: V, b: V) -> K {
    each!(K, _mm256_cmp_ps::<_CMP_NEQ_UQ>, a, b)
}

// Masks.

/// No lane.
#[inline(always)]
fn no_lanes() -> K {
    K(splat(0.0).0)
}
/// Whether no lane of `m` is set (no sign bit in any register).
#[inline(always)]
fn none(m: K) -> bool {
    let mut any = m.0[0];
    for r in &m.0[1..] {
        any = unsafe { _mm256_or_ps(any, *r) };
    }
    unsafe { _mm256_testz_ps(any, any) != 0 }
}
/// The lanes of `m` as the bits of an integer, lane `i` bit `i`.
#[inline(always)]
fn bitmask(m: K) -> u32 {
    let mut b = 0;
    for (i, r) in m.0.iter().enumerate() {
        // (`vmovmskps` sets the low 8 bits only: the cast keeps them.)
        b |= (unsafe { _mm256_movemask_ps(*r) } as u32) << (8 * i);
    }
    b
}
/// Whether every lane of `m` is set (every sign bit of the registers'
/// `and`: `vtestps` sets its carry when no sign bit of the operand's
/// complement is).
#[inline(always)]
fn all(m: K) -> bool {
    let mut every = m.0[0];
    for r in &m.0[1..] {
        every = unsafe { _mm256_and_ps(every, *r) };
    }
    let ones = unsafe { _mm256_castsi256_ps(_mm256_set1_epi32(-1)) };
    unsafe { _mm256_testc_ps(every, ones) != 0 }
}
/// Whether `a` and `b` set the same lanes (no lane of `a ^ b`).
#[inline(always)]
fn same(a: K, b: K) -> bool {
    none(each!(K, _mm256_xor_ps, a, b))
}
/// The lanes set, as a `u32` (see `Counts::hits`).
#[inline(always)]
fn pop32(m: K) -> u32 {
    bitmask(m).count_ones()
}
/// The lanes set.
#[inline(always)]
fn pop(m: K) -> u64 {
    u64::from(pop32(m))
}

// Integer lanes.

#[inline(always)]
fn isplat(v: i32) -> I {
    I([unsafe { _mm256_set1_epi32(v) }; R])
}
#[inline(always)]
fn iadd(a: I, b: I) -> I {
    each!(I, _mm256_add_epi32, a, b)
}
#[inline(always)]
fn isub(a: I, b: I) -> I {
    each!(I, _mm256_sub_epi32, a, b)
}
#[inline(always)]
fn imax(a: I, b: I) -> I {
    each!(I, _mm256_max_epi32, a, b)
}
/// `a << N`.
#[inline(always)]
fn shl<const N: i32>(a: I) -> I {
    each!(I, _mm256_slli_epi32::<N>, a)
}
/// `a >> N`, the sign bit shifted in.
#[inline(always)]
fn sra<const N: i32>(a: I) -> I {
    each!(I, _mm256_srai_epi32::<N>, a)
}
#[inline(always)]
fn ieq(a: I, b: I) -> K {
    let equal = each!(I, _mm256_cmpeq_epi32, a, b);
    each!(K, _mm256_castsi256_ps, equal)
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
    each!(V, _mm256_cvtepi32_ps, a)
}
/// The float lanes as integers, truncated.
#[inline(always)]
fn ftoi(a: V) -> I {
    each!(I, _mm256_cvttps_epi32, a)
}
/// Lane `i` shows entry `idx[i] % 8` of a table of 8 floats (the table's
/// first register: [`load_table`] puts the same 8 entries in each).
#[inline(always)]
fn lookup(table: V, idx: I) -> V {
    V(std::array::from_fn(|i| unsafe {
        _mm256_permutevar8x32_ps(table.0[0], idx.0[i])
    }))
}

// Memory. (And for each: the pointer offsets stay inside the array, whose
// length the type fixes; the loads and stores have no alignment need.)

#[inline(always)]
fn load(s: &[f32; W]) -> V {
    V(std::array::from_fn(|i| unsafe {
        _mm256_loadu_ps(s.as_ptr().add(8 * i))
    }))
}
/// The first 8 entries of a table, in every register.
#[inline(always)]
fn load_table(s: &[f32; TABLE]) -> V {
    // (And: the table has at least 8 floats.)
    V([unsafe { _mm256_loadu_ps(s.as_ptr()) }; R])
}
#[inline(always)]
fn store(v: V, s: &mut [f32; W]) {
    for (i, r) in v.0.iter().enumerate() {
        unsafe { _mm256_storeu_ps(s.as_mut_ptr().add(8 * i), *r) }
    }
}
#[inline(always)]
fn store_words(v: I, s: &mut [u32; W]) {
    for (i, r) in v.0.iter().enumerate() {
        unsafe { _mm256_storeu_si256(s.as_mut_ptr().add(8 * i).cast(), *r) }
    }
}
/// `W` object ids, widened to 32 bits.
#[inline(always)]
fn load_ids(s: &[u16; W]) -> I {
    I(std::array::from_fn(|i| unsafe {
        _mm256_cvtepu16_epi32(_mm_loadu_si128(s.as_ptr().add(8 * i).cast()))
    }))
}
/// Stores the low 16 bits of each lane (ids are at most 65535, which the
/// unsigned saturation of `vpackusdw` keeps).
#[inline(always)]
fn store_ids(v: I, s: &mut [u16; W]) {
    for i in 0..R / 2 {
        unsafe {
            // Packs two registers within each 128-bit half: the result's
            // 64-bit quarters are lanes 0-3, 8-11, 4-7, 12-15, which the
            // permute puts in order.
            let p = _mm256_packus_epi32(v.0[2 * i], v.0[2 * i + 1]);
            let p = _mm256_permute4x64_epi64::<0b1101_1000>(p);
            _mm256_storeu_si256(s.as_mut_ptr().add(16 * i).cast(), p);
        }
    }
}
/// RGBA words (alpha 255) from one channel per argument, each lane's
/// value saturated to `[0, 255]`: packed to 16 and then 8 bits (with
/// unsigned saturation, within each 128-bit half), then the bytes of each
/// 4-pixel group reordered from `r0 r1 r2 r3 g0 ...` to `r0 g0 b0 a0 r1 ...`.
/// Four instructions a register, where shifting and or-ing the channels
/// took five and a clamp below 0 two more.
#[inline(always)]
fn pack_rgba(r: I, g: I, b: I) -> I {
    use std::arch::x86_64::{_mm256_packus_epi16, _mm256_setr_epi8, _mm256_shuffle_epi8};
    let order = unsafe {
        _mm256_setr_epi8(
            0, 4, 8, 12, 1, 5, 9, 13, 2, 6, 10, 14, 3, 7, 11, 15, 0, 4, 8, 12, 1, 5, 9, 13, 2, 6,
            10, 14, 3, 7, 11, 15,
        )
    };
    let alpha = unsafe { _mm256_set1_epi32(255) };
    I(std::array::from_fn(|i| unsafe {
        let rg = _mm256_packus_epi32(r.0[i], g.0[i]);
        let ba = _mm256_packus_epi32(b.0[i], alpha);
        _mm256_shuffle_epi8(_mm256_packus_epi16(rg, ba), order)
    }))
}
/// The alignment that [`stream`] needs: one register.
const STREAM_BYTES: usize = 32;
/// Stores `v` to `s`, which starts on a multiple of [`STREAM_BYTES`],
/// past the caches (see `store_line` in `packets.rs`).
#[inline(always)]
fn stream(v: V, s: &mut [f32; W]) {
    // (And: `s` starts on a multiple of 32 bytes, as the caller checked,
    // so each register's 32 bytes from it do too.)
    for (i, r) in v.0.iter().enumerate() {
        unsafe { _mm256_stream_ps(s.as_mut_ptr().add(8 * i), *r) }
    }
}

include!("packets.rs");
