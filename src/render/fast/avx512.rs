//! The hand-written AVX-512 kernels: the same packets as [`super::kernel`],
//! written with the processor's own vector types, for the frames that
//! matter most (spheres and planes lit by directional and point lights,
//! without shadows: every preset of the first lessons, and the app while a
//! slider or the camera is dragged).
//!
//! The packets are written once, in `packets.rs`, generic over the lane
//! operations of [`super::vector::Lanes`]; this module implements them with
//! AVX-512's instructions (the token [`Avx512`], made by
//! [`super::vector::simd_level!`]), as [`super::avx2`] does with AVX2's.
//! What follows holds for both (the AVX2 module lists where it differs).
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
//! * **Streaming stores for the factor planes** (see `store_line` in
//!   `packets.rs`): they are written far more than the caches hold, and a
//!   plain store would first fetch each line only to overwrite it. The hit
//!   distances are streamed only when the frame's image and hits are more
//!   than the last-level cache holds well (`store_hit_line`): while they
//!   fit, a plain store leaves them where the next frame finds them.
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
//! list above never reach this module (`packets::takes`).
//!
//! The module needs `unsafe` only for the memory operations, whose
//! intrinsics take raw pointers (each comes from a reference to exactly
//! the bytes it reads or writes); every other operation is a safe function
//! compiled with AVX-512's features, and the token's methods call them
//! (see [`super::vector`]).

#![allow(unsafe_code)]

use super::lanes::TABLE;
use super::vector::{Lanes, W, simd_level};
use std::arch::x86_64::{
    __m512, __m512i, __mmask16, _CMP_GE_OQ, _CMP_GT_OQ, _CMP_LE_OQ, _CMP_LT_OQ, _CMP_NEQ_UQ,
    _mm_sfence, _mm256_loadu_si256, _mm256_storeu_si256, _mm512_add_epi32, _mm512_add_ps,
    _mm512_and_si512, _mm512_castps_si512, _mm512_castsi512_ps, _mm512_cmp_ps_mask,
    _mm512_cmpeq_epi32_mask, _mm512_cmpneq_epi32_mask, _mm512_cvtepi32_epi16, _mm512_cvtepi32_ps,
    _mm512_cvtepu16_epi32, _mm512_cvttps_epi32, _mm512_div_ps, _mm512_fmadd_ps, _mm512_fnmadd_ps,
    _mm512_loadu_ps, _mm512_mask_blend_epi32, _mm512_mask_blend_ps, _mm512_max_epi32,
    _mm512_max_ps, _mm512_min_ps, _mm512_mul_ps, _mm512_or_si512, _mm512_packus_epi16,
    _mm512_packus_epi32, _mm512_permutexvar_ps, _mm512_rcp14_ps, _mm512_rsqrt14_ps,
    _mm512_set1_epi32, _mm512_set1_ps, _mm512_set4_epi32, _mm512_shuffle_epi8, _mm512_slli_epi32,
    _mm512_sqrt_ps, _mm512_srai_epi32, _mm512_storeu_ps, _mm512_storeu_si512, _mm512_stream_ps,
    _mm512_sub_epi32, _mm512_sub_ps, _mm512_xor_si512,
};

type V = __m512;
type I = __m512i;
/// A mask: bit `i` for lane `i`, in one of the processor's mask registers.
type K = __mmask16;

// One 16-entry table lookup covers every object.
const _: () = assert!(<Avx512 as Lanes>::MAX_OBJECTS <= TABLE && W <= TABLE);

simd_level! {
    /// The AVX-512 level (F, BW, DQ and VL, with AVX2, FMA, BMI1/2, POPCNT
    /// and LZCNT): one 512-bit register per value, masks in mask registers.
    token Avx512 = [
        "avx512f", "avx512bw", "avx512dq", "avx512vl", "avx2", "fma", "bmi1", "bmi2", "popcnt",
        "lzcnt"
    ];
    V = V;
    I = I;
    K = K;
    // One 16-entry table lookup per coefficient.
    MAX_OBJECTS = 16;
    // A whole cache line.
    STREAM_BYTES = 64;

    fn splat(v: f32) -> V {
        _mm512_set1_ps(v)
    }
    fn add(a: V, b: V) -> V {
        _mm512_add_ps(a, b)
    }
    fn sub(a: V, b: V) -> V {
        _mm512_sub_ps(a, b)
    }
    fn mul(a: V, b: V) -> V {
        _mm512_mul_ps(a, b)
    }
    fn div(a: V, b: V) -> V {
        _mm512_div_ps(a, b)
    }
    fn fma(a: V, b: V, c: V) -> V {
        _mm512_fmadd_ps(a, b, c)
    }
    fn fnma(a: V, b: V, c: V) -> V {
        _mm512_fnmadd_ps(a, b, c)
    }
    fn min(a: V, b: V) -> V {
        _mm512_min_ps(a, b)
    }
    fn max(a: V, b: V) -> V {
        _mm512_max_ps(a, b)
    }
    fn sqrt(a: V) -> V {
        _mm512_sqrt_ps(a)
    }
    /// Within `2^-14` (relative).
    fn rsqrt_estimate(a: V) -> V {
        _mm512_rsqrt14_ps(a)
    }
    /// Within `2^-14` (relative).
    fn rcp_estimate(b: V) -> V {
        _mm512_rcp14_ps(b)
    }
    fn bits(a: V) -> I {
        _mm512_castps_si512(a)
    }
    fn float(a: I) -> V {
        _mm512_castsi512_ps(a)
    }
    fn neg(a: V) -> V {
        float(_mm512_xor_si512(bits(a), isplat(i32::MIN)))
    }
    fn abs(a: V) -> V {
        float(_mm512_and_si512(bits(a), isplat(i32::MAX)))
    }
    fn copysign(a: V, s: V) -> V {
        float(_mm512_or_si512(
            _mm512_and_si512(bits(a), isplat(i32::MAX)),
            _mm512_and_si512(bits(s), isplat(i32::MIN)),
        ))
    }
    fn select(m: K, a: V, b: V) -> V {
        _mm512_mask_blend_ps(m, b, a)
    }
    fn lt(a: V, b: V) -> K {
        _mm512_cmp_ps_mask::<_CMP_LT_OQ>(a, b)
    }
    fn le(a: V, b: V) -> K {
        _mm512_cmp_ps_mask::<_CMP_LE_OQ>(a, b)
    }
    fn gt(a: V, b: V) -> K {
        _mm512_cmp_ps_mask::<_CMP_GT_OQ>(a, b)
    }
    fn ge(a: V, b: V) -> K {
        _mm512_cmp_ps_mask::<_CMP_GE_OQ>(a, b)
    }
    fn ne(a: V, b: V) -> K {
        _mm512_cmp_ps_mask::<_CMP_NEQ_UQ>(a, b)
    }

    fn no_lanes() -> K {
        0
    }
    fn none(m: K) -> bool {
        m == 0
    }
    fn all(m: K) -> bool {
        m == K::MAX
    }
    fn same(a: K, b: K) -> bool {
        a == b
    }
    fn pop32(m: K) -> u32 {
        m.count_ones()
    }
    fn pop(m: K) -> u64 {
        u64::from(pop32(m))
    }

    fn isplat(v: i32) -> I {
        _mm512_set1_epi32(v)
    }
    fn iadd(a: I, b: I) -> I {
        _mm512_add_epi32(a, b)
    }
    fn isub(a: I, b: I) -> I {
        _mm512_sub_epi32(a, b)
    }
    fn imax(a: I, b: I) -> I {
        _mm512_max_epi32(a, b)
    }
    fn shl23(a: I) -> I {
        _mm512_slli_epi32::<23>(a)
    }
    fn sra23(a: I) -> I {
        _mm512_srai_epi32::<23>(a)
    }
    fn ieq(a: I, b: I) -> K {
        _mm512_cmpeq_epi32_mask(a, b)
    }
    fn ine(a: I, b: I) -> K {
        _mm512_cmpneq_epi32_mask(a, b)
    }
    fn iselect(m: K, a: I, b: I) -> I {
        _mm512_mask_blend_epi32(m, b, a)
    }
    fn itof(a: I) -> V {
        _mm512_cvtepi32_ps(a)
    }
    fn ftoi(a: V) -> I {
        _mm512_cvttps_epi32(a)
    }
    /// Entry `idx[i] % 16` of a table of 16 floats.
    fn lookup(table: V, idx: I) -> V {
        _mm512_permutexvar_ps(idx, table)
    }

    fn load(s: &[f32; W]) -> V {
        // SAFETY: `s` is 16 readable floats; the load has no alignment need.
        unsafe { _mm512_loadu_ps(s.as_ptr()) }
    }
    /// The first 16 entries.
    fn load_table(s: &[f32; TABLE]) -> V {
        // SAFETY: the table has at least 16 floats (`TABLE`, asserted
        // above); the load has no alignment need.
        unsafe { _mm512_loadu_ps(s.as_ptr()) }
    }
    fn store(v: V, s: &mut [f32; W]) {
        // SAFETY: `s` is 16 writable floats; the store has no alignment need.
        unsafe { _mm512_storeu_ps(s.as_mut_ptr(), v) }
    }
    fn store_words(v: I, s: &mut [u32; W]) {
        // SAFETY: `s` is 64 writable bytes; the store has no alignment need.
        unsafe { _mm512_storeu_si512(s.as_mut_ptr().cast(), v) }
    }
    fn load_ids(s: &[u16; W]) -> I {
        // SAFETY: `s` is 32 readable bytes; the load has no alignment need.
        _mm512_cvtepu16_epi32(unsafe { _mm256_loadu_si256(s.as_ptr().cast()) })
    }
    fn store_ids(v: I, s: &mut [u16; W]) {
        let ids = _mm512_cvtepi32_epi16(v);
        // SAFETY: `s` is 32 writable bytes; the store has no alignment need.
        unsafe { _mm256_storeu_si256(s.as_mut_ptr().cast(), ids) }
    }
    /// `avx2.rs`'s `pack_rgba`, whose instructions work within each
    /// 128-bit quarter here too.
    fn pack_rgba(r: I, g: I, b: I) -> I {
        // Bytes 0, 4, 8, 12, 1, 5, ... of each quarter (little-endian words).
        let order = _mm512_set4_epi32(0x0f0b_0703, 0x0e0a_0602, 0x0d09_0501, 0x0c08_0400);
        let alpha = _mm512_set1_epi32(255);
        let rg = _mm512_packus_epi32(r, g);
        let ba = _mm512_packus_epi32(b, alpha);
        _mm512_shuffle_epi8(_mm512_packus_epi16(rg, ba), order)
    }
    /// Without reading its line first (see `store_line` in `packets.rs`).
    fn stream(v: V, s: &mut [f32; W]) {
        // SAFETY: `s` is 16 writable floats, on a 64-byte boundary (the
        // caller checked it: `Lanes::stream`).
        unsafe { _mm512_stream_ps(s.as_mut_ptr(), v) }
    }
    fn fence() {
        _mm_sfence();
    }
}
