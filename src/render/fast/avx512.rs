//! The hand-written AVX-512 kernels: the same packets as [`super::kernel`],
//! written with the processor's own vector types, for the frames that
//! matter most (spheres and planes lit by directional and point lights,
//! without shadows: every preset of the first lessons, and the app while a
//! slider or the camera is dragged).
//!
//! The packets are written once, in `packets.rs`, for this module and
//! [`super::avx2`]: each defines its lane types and operations with its
//! own instructions and includes that file. What follows holds for both
//! (the AVX2 module lists where it differs).
//!
//! Why a second copy of the arithmetic? The generic kernel is written on
//! arrays of lanes and leaves the vector instructions to the compiler. It
//! is the readable version, and on AVX2 and the baseline it is what runs,
//! but for AVX-512 the compiler keeps its masks as vectors of 32-bit lanes
//! (not in the mask registers that AVX-512 has for them), converts them back
//! and forth, and spills many values of a packet to the stack. Written here
//! with `__m512` and `__mmask16`, and with the changes below, the frames it
//! takes (a full frame, a re-shade) run faster than the generic kernels'.
//! `lightlab bench speed` with and without `--generic-kernels`, and
//! `cargo bench --bench render -- kernels`, measure both;
//! `docs/performance.md` has the figures.
//!
//! What it does differently, and why:
//!
//! * **Stages over chunks of 256 pixels**: the rays and closest hits of all
//!   16 packets, then their surfaces, lights and shading. A whole packet is
//!   one long chain of dependent square roots, divisions and polynomials;
//!   cut in two, the processor overlaps independent packets.
//! * **Terms that are zero in every lane are skipped**: no highlight in the
//!   packet, no power raised; an unlit packet adds no
//!   diffuse term. Exact: such a term adds exactly 0 (only done when
//!   the coefficients are finite, where `inf * 0` cannot make a NaN).
//! * **A sphere's cone**: a packet whose rays all miss a sphere's cone of
//!   directions (with a milliradian to spare) skips its intersection (no
//!   measurable change on the default scene, where one sphere covers a
//!   fifth of the frame; it saves a square root and a division per packet
//!   and sphere elsewhere).
//! * **Estimates instead of square roots and divisions** (below, with
//!   why): the exact operations wait on a unit of the CPU that is not
//!   pipelined.
//! * **Streaming stores for the factor planes** (see [`store_line`]): they
//!   are written far more than the caches hold, and a plain store would
//!   first fetch each line only to overwrite it. The hit distances are
//!   streamed only when the frame's image and hits are more than the
//!   last-level cache holds well (`store_hit_line`): while they fit, a
//!   plain store leaves them where the next frame finds them.
//! * **Per-lane materials**: a packet that shows two objects (a silhouette)
//!   looks each lane's coefficients up in 16-entry tables (`vpermps`, hence
//!   at most 16 objects) and is shaded once; a packet of one object (most)
//!   broadcasts them, and computes its surface (S and N) for that object
//!   alone, without a select per object (fewer instructions for most
//!   packets). The tables are made once per frame.
//! * **Colour re-shades from stored powers**: a full re-shade also stores
//!   each light's specular power (`w * base^n`, one plane per light), and
//!   an edit of light colours or intensities only (a light's slider: the
//!   factors, the exponents and the counts all stand) is then one
//!   multiply-add per term and channel (`colour_lanes`), bit for bit the
//!   re-shade's words: no power is raised and nothing is tested. The first
//!   colour edit after new factors pays for the stores (and, the first time
//!   at a size, for the plane's fresh pages); memory: 4 bytes per pixel and
//!   light more, from that edit on.
//!
//! What did not help, and was left out: software prefetching of the
//! factor planes; a per-packet bit saying which planes are all zero, so
//! that a re-shade skips reading them (the re-shade read less, but the
//! full frame and the lighting pass got slower); the factor cache in blocks
//! of 16 pixels, every plane of a packet contiguous (this kernel's re-shade
//! got faster, the generic kernels' slower); splitting the shading into a
//! third stage. (A frame that no edit follows, such as a camera drag's,
//! stores no factors at all: `Renderer::set_keep_cache(false)`. A frame
//! that an edit may follow keeps them, so that a material edit reruns only
//! the shade pass, as the app teaches.)
//!
//! **The same numbers, to the last bit or two.** Every operation is the
//! one the generic kernel performs with `FMA = true`, in the same order:
//! the same fused multiply-adds, the same squarings for an integer exponent
//! and the same polynomials for `log2`, `exp2` and the sRGB curve; but not
//! the same square roots and divisions. Those run on a unit of the CPU that
//! is not pipelined (a 16-lane square root or division occupies it for
//! 10-20 cycles, and a packet needs up to six).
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
//! The module needs `unsafe` for three reasons only: the vector loads and
//! stores take raw pointers (each comes from a bounds-checked slice of
//! exactly 16 elements); the lane operations are plain functions (so that
//! `packets.rs` can be shared with AVX2) that use AVX-512 instructions,
//! which is sound because they are private and inlined only into the row
//! functions, which enable those features; and the row functions may be
//! called only on a CPU with AVX-512, which `dispatch` checks before
//! calling them.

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
    __m512, __m512i, __mmask16, _CMP_GE_OQ, _CMP_GT_OQ, _CMP_LE_OQ, _CMP_LT_OQ, _CMP_NEQ_UQ,
    _mm256_loadu_si256, _mm256_storeu_si256, _mm512_add_epi32, _mm512_add_ps, _mm512_and_si512,
    _mm512_castps_si512, _mm512_castsi512_ps, _mm512_cmp_ps_mask, _mm512_cmpeq_epi32_mask,
    _mm512_cmpneq_epi32_mask, _mm512_cvtepi32_epi16, _mm512_cvtepi32_ps, _mm512_cvtepu16_epi32,
    _mm512_cvttps_epi32, _mm512_div_ps, _mm512_fmadd_ps, _mm512_fnmadd_ps, _mm512_loadu_ps,
    _mm512_mask_blend_epi32, _mm512_mask_blend_ps, _mm512_max_epi32, _mm512_max_ps, _mm512_min_ps,
    _mm512_mul_ps, _mm512_or_si512, _mm512_permutexvar_ps, _mm512_rcp14_ps, _mm512_rsqrt14_ps,
    _mm512_set1_epi32, _mm512_set1_ps, _mm512_slli_epi32, _mm512_sqrt_ps, _mm512_srai_epi32,
    _mm512_storeu_ps, _mm512_storeu_si512, _mm512_stream_ps, _mm512_sub_epi32, _mm512_sub_ps,
    _mm512_xor_si512,
};

/// Lanes per packet.
const W: usize = 16;
/// The most objects: one 16-entry table lookup per coefficient.
const MAX_OBJECTS: usize = 16;
const MISS: i32 = MISS16 as i32;
const _: () = assert!(MAX_OBJECTS <= TABLE && W <= TABLE);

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
#[target_feature(enable = "avx512f,avx512bw,avx512dq,avx512vl,avx2,fma,bmi1,bmi2,popcnt,lzcnt")]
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
#[target_feature(enable = "avx512f,avx512bw,avx512dq,avx512vl,avx2,fma,bmi1,bmi2,popcnt,lzcnt")]
pub fn colour_row(
    fs: &Ctx<'_>,
    obj_row: &[u16],
    fb: &[f32],
    powers: &[f32],
    rgba: &mut [u32],
) -> bool {
    colour_lanes(fs, obj_row, fb, powers, rgba)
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

type V = __m512;
type I = __m512i;
/// A mask: bit `i` for lane `i`, in one of the processor's mask registers.
type K = __mmask16;

// The lane operations, each the generic kernel's operation of the same
// name (see `simd.rs` and `math.rs`).
//
// SAFETY (every `unsafe` block of these operations): the intrinsics need
// AVX-512 F, BW and DQ. These functions are private and inlined into
// `geometry_row`, `shade_row` and `srgb3` only, which enable those
// features and which `dispatch` calls on a CPU that has them.

#[inline(always)]
fn splat(v: f32) -> V {
    unsafe { _mm512_set1_ps(v) }
}
#[inline(always)]
fn add(a: V, b: V) -> V {
    unsafe { _mm512_add_ps(a, b) }
}
#[inline(always)]
fn sub(a: V, b: V) -> V {
    unsafe { _mm512_sub_ps(a, b) }
}
#[inline(always)]
fn mul(a: V, b: V) -> V {
    unsafe { _mm512_mul_ps(a, b) }
}
#[inline(always)]
fn div(a: V, b: V) -> V {
    unsafe { _mm512_div_ps(a, b) }
}
/// `a * b + c`, fused.
#[inline(always)]
fn fma(a: V, b: V, c: V) -> V {
    unsafe { _mm512_fmadd_ps(a, b, c) }
}
/// `c - a * b`, fused.
#[inline(always)]
fn fnma(a: V, b: V, c: V) -> V {
    unsafe { _mm512_fnmadd_ps(a, b, c) }
}
/// `a < b ? a : b` (`b` when either is NaN), as `math::min`.
#[inline(always)]
fn min(a: V, b: V) -> V {
    unsafe { _mm512_min_ps(a, b) }
}
/// `a > b ? a : b` (`b` when either is NaN), as `math::max`.
#[inline(always)]
fn max(a: V, b: V) -> V {
    unsafe { _mm512_max_ps(a, b) }
}
#[inline(always)]
fn sqrt(a: V) -> V {
    unsafe { _mm512_sqrt_ps(a) }
}
/// The processor's estimate of `1 / sqrt(a)`, within `2^-14` (relative).
#[inline(always)]
fn rsqrt_estimate(a: V) -> V {
    unsafe { _mm512_rsqrt14_ps(a) }
}
/// The processor's estimate of `1 / b`, within `2^-14` (relative).
#[inline(always)]
fn rcp_estimate(b: V) -> V {
    unsafe { _mm512_rcp14_ps(b) }
}
#[inline(always)]
fn bits(a: V) -> I {
    unsafe { _mm512_castps_si512(a) }
}
#[inline(always)]
fn float(a: I) -> V {
    unsafe { _mm512_castsi512_ps(a) }
}
#[inline(always)]
fn neg(a: V) -> V {
    float(unsafe { _mm512_xor_si512(bits(a), isplat(i32::MIN)) })
}
#[inline(always)]
fn abs(a: V) -> V {
    float(unsafe { _mm512_and_si512(bits(a), isplat(i32::MAX)) })
}
/// `|a|` with the sign of `s`.
#[inline(always)]
fn copysign(a: V, s: V) -> V {
    unsafe {
        float(_mm512_or_si512(
            _mm512_and_si512(bits(a), isplat(i32::MAX)),
            _mm512_and_si512(bits(s), isplat(i32::MIN)),
        ))
    }
}
/// `m ? a : b` per lane.
#[inline(always)]
fn select(m: K, a: V, b: V) -> V {
    unsafe { _mm512_mask_blend_ps(m, b, a) }
}
#[inline(always)]
fn lt(a: V, b: V) -> K {
    unsafe { _mm512_cmp_ps_mask::<_CMP_LT_OQ>(a, b) }
}
#[inline(always)]
fn le(a: V, b: V) -> K {
    unsafe { _mm512_cmp_ps_mask::<_CMP_LE_OQ>(a, b) }
}
#[inline(always)]
fn gt(a: V, b: V) -> K {
    unsafe { _mm512_cmp_ps_mask::<_CMP_GT_OQ>(a, b) }
}
#[inline(always)]
fn ge(a: V, b: V) -> K {
    unsafe { _mm512_cmp_ps_mask::<_CMP_GE_OQ>(a, b) }
}
/// `a != b` (true when either is NaN, as Rust's `!=`).
#[inline(always)]
fn ne(a: V, b: V) -> K {
    unsafe { _mm512_cmp_ps_mask::<_CMP_NEQ_UQ>(a, b) }
}

// Masks.

/// No lane.
#[inline(always)]
fn no_lanes() -> K {
    0
}
/// Whether no lane of `m` is set.
#[inline(always)]
fn none(m: K) -> bool {
    m == 0
}
/// Whether every lane of `m` is set.
#[inline(always)]
fn all(m: K) -> bool {
    m == K::MAX
}
/// Whether `a` and `b` set the same lanes.
#[inline(always)]
fn same(a: K, b: K) -> bool {
    a == b
}
/// The lanes set, as a `u32` (see `Counts::hits`).
#[inline(always)]
fn pop32(m: K) -> u32 {
    m.count_ones()
}
/// The lanes set.
#[inline(always)]
fn pop(m: K) -> u64 {
    u64::from(pop32(m))
}

// Integer lanes.

#[inline(always)]
fn isplat(v: i32) -> I {
    unsafe { _mm512_set1_epi32(v) }
}
#[inline(always)]
fn iadd(a: I, b: I) -> I {
    unsafe { _mm512_add_epi32(a, b) }
}
#[inline(always)]
fn isub(a: I, b: I) -> I {
    unsafe { _mm512_sub_epi32(a, b) }
}
#[inline(always)]
fn imax(a: I, b: I) -> I {
    unsafe { _mm512_max_epi32(a, b) }
}
/// `a << N`.
#[inline(always)]
fn shl<const N: u32>(a: I) -> I {
    unsafe { _mm512_slli_epi32::<N>(a) }
}
/// `a >> N`, the sign bit shifted in.
#[inline(always)]
fn sra<const N: u32>(a: I) -> I {
    unsafe { _mm512_srai_epi32::<N>(a) }
}
#[inline(always)]
fn ieq(a: I, b: I) -> K {
    unsafe { _mm512_cmpeq_epi32_mask(a, b) }
}
#[inline(always)]
fn ine(a: I, b: I) -> K {
    unsafe { _mm512_cmpneq_epi32_mask(a, b) }
}
/// `m ? a : b` per lane.
#[inline(always)]
fn iselect(m: K, a: I, b: I) -> I {
    unsafe { _mm512_mask_blend_epi32(m, b, a) }
}
/// The integer lanes as floats.
#[inline(always)]
fn itof(a: I) -> V {
    unsafe { _mm512_cvtepi32_ps(a) }
}
/// The float lanes as integers, truncated.
#[inline(always)]
fn ftoi(a: V) -> I {
    unsafe { _mm512_cvttps_epi32(a) }
}
/// Lane `i` shows entry `idx[i] % 16` of a table of 16 floats.
#[inline(always)]
fn lookup(table: V, idx: I) -> V {
    unsafe { _mm512_permutexvar_ps(idx, table) }
}

// Memory.

#[inline(always)]
fn load(s: &[f32; W]) -> V {
    // (And: `s` is 16 readable floats; the load has no alignment need.)
    unsafe { _mm512_loadu_ps(s.as_ptr()) }
}
/// The first 16 entries of a table.
#[inline(always)]
fn load_table(s: &[f32; TABLE]) -> V {
    // (And: the table has at least 16 floats.)
    unsafe { _mm512_loadu_ps(s.as_ptr()) }
}
#[inline(always)]
fn store(v: V, s: &mut [f32; W]) {
    // (And: `s` is 16 writable floats; the store has no alignment need.)
    unsafe { _mm512_storeu_ps(s.as_mut_ptr(), v) }
}
#[inline(always)]
fn store_words(v: I, s: &mut [u32; W]) {
    // (And: `s` is 64 writable bytes; the store has no alignment need.)
    unsafe { _mm512_storeu_si512(s.as_mut_ptr().cast(), v) }
}
/// 16 object ids, widened to 32 bits.
#[inline(always)]
fn load_ids(s: &[u16; W]) -> I {
    // (And: `s` is 32 readable bytes; the load has no alignment need.)
    unsafe { _mm512_cvtepu16_epi32(_mm256_loadu_si256(s.as_ptr().cast())) }
}
/// Stores the low 16 bits of each lane.
#[inline(always)]
fn store_ids(v: I, s: &mut [u16; W]) {
    // (And: `s` is 32 writable bytes; the store has no alignment need.)
    unsafe { _mm256_storeu_si256(s.as_mut_ptr().cast(), _mm512_cvtepi32_epi16(v)) }
}
/// RGBA words (alpha 255) from one channel per argument, saturated to
/// `[0, 255]`: `avx2.rs`'s `pack_rgba`, whose instructions work within each
/// 128-bit quarter here too.
#[inline(always)]
fn pack_rgba(r: I, g: I, b: I) -> I {
    use std::arch::x86_64::{
        _mm512_packus_epi16, _mm512_packus_epi32, _mm512_set4_epi32, _mm512_shuffle_epi8,
    };
    unsafe {
        // Bytes 0, 4, 8, 12, 1, 5, ... of each quarter (little-endian words).
        let order = _mm512_set4_epi32(0x0f0b_0703, 0x0e0a_0602, 0x0d09_0501, 0x0c08_0400);
        let alpha = _mm512_set1_epi32(255);
        let rg = _mm512_packus_epi32(r, g);
        let ba = _mm512_packus_epi32(b, alpha);
        _mm512_shuffle_epi8(_mm512_packus_epi16(rg, ba), order)
    }
}
/// Bytes of a packet of floats: the alignment a streaming store needs (a
/// whole cache line here).
const STREAM_BYTES: usize = 64;
/// Stores `v` to `s`, which starts on a multiple of [`STREAM_BYTES`],
/// without reading its line first (see `store_line`).
#[inline(always)]
fn stream(v: V, s: &mut [f32; W]) {
    // (And: `s` is 16 writable floats on a 64-byte boundary.)
    unsafe { _mm512_stream_ps(s.as_mut_ptr(), v) }
}

include!("packets.rs");
