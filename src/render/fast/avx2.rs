//! The hand-written kernels for AVX2 and FMA: the packets of `avx512.rs`
//! (see its documentation for what they do differently from the generic
//! kernels, and why), in the 256-bit registers that most laptops and
//! classroom PCs have.
//!
//! The packets themselves are written once, in `packets.rs`, generic over
//! the lane operations of [`super::vector::Lanes`], which this module
//! implements with AVX2's instructions (the token [`Avx2`]). What differs
//! from AVX-512:
//!
//! * **Two registers per value.** A packet is 16 lanes, as with AVX-512,
//!   held as two 8-lane registers that every operation treats alike. The
//!   halves are independent chains of work that the processor interleaves,
//!   which hides the latency of each operation; and the per-packet work is
//!   shared by twice the pixels of a packet of 8 lanes (see `R`).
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

//!
//! `unsafe` here: the memory operations, whose intrinsics take raw
//! pointers, and the three operators of the masks ([`K`]), which call the
//! lane operations from code compiled without AVX2 (a mask is made only by
//! those operations).

#![allow(unsafe_code)]

use super::lanes::TABLE;
use super::vector::{Lanes, W, simd_level};
use std::arch::x86_64::{
    __m256, __m256i, _CMP_GE_OQ, _CMP_GT_OQ, _CMP_LE_OQ, _CMP_LT_OQ, _CMP_NEQ_UQ, _mm_loadu_si128,
    _mm_sfence, _mm256_add_epi32, _mm256_add_ps, _mm256_and_ps, _mm256_andnot_ps, _mm256_blendv_ps,
    _mm256_castps_si256, _mm256_castsi256_ps, _mm256_cmp_ps, _mm256_cmpeq_epi32,
    _mm256_cvtepi32_ps, _mm256_cvtepu16_epi32, _mm256_cvttps_epi32, _mm256_div_ps, _mm256_fmadd_ps,
    _mm256_fnmadd_ps, _mm256_loadu_ps, _mm256_max_epi32, _mm256_max_ps, _mm256_min_ps,
    _mm256_movemask_ps, _mm256_mul_ps, _mm256_or_ps, _mm256_packus_epi16, _mm256_packus_epi32,
    _mm256_permute4x64_epi64, _mm256_permutevar8x32_ps, _mm256_rcp_ps, _mm256_rsqrt_ps,
    _mm256_set1_epi32, _mm256_set1_ps, _mm256_setr_epi8, _mm256_shuffle_epi8, _mm256_slli_epi32,
    _mm256_sqrt_ps, _mm256_srai_epi32, _mm256_storeu_ps, _mm256_storeu_si256, _mm256_stream_ps,
    _mm256_sub_epi32, _mm256_sub_ps, _mm256_testc_ps, _mm256_testz_ps, _mm256_xor_ps,
};
use std::ops::{BitAnd, BitAndAssign, BitOr, BitOrAssign, Not};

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
// One 8-entry table lookup per coefficient.
const _: () = assert!(<Avx2 as Lanes>::MAX_OBJECTS <= TABLE);

/// A packet of floats: `R` registers of 8 lanes, lane `i` in register
/// `i / 8`.
#[derive(Clone, Copy)]
pub(crate) struct V([__m256; R]);

/// A packet of 32-bit integers, laid out as [`V`].
#[derive(Clone, Copy)]
pub(crate) struct I([__m256i; R]);

/// A mask: each lane all ones (set) or all zeros, as AVX2's comparisons
/// make them. Made only by this module's lane operations.
#[derive(Clone, Copy)]
pub(crate) struct K([__m256; R]);

/// `$T` of `$f` applied to register `i` of every argument, for each `i`:
/// one instruction per register, the registers independent of each other.
macro_rules! each {
    ($T:ident, $f:expr, $($a:ident),*) => {
        $T(std::array::from_fn(|i| ($f)($($a.0[i]),*)))
    };
}

// SAFETY (the three operators): a `K` is made only by the lane operations
// below, which run only where an `Avx2` token was made, on a CPU with every
// feature they are compiled with; so the CPU has them here too.

impl BitAnd for K {
    type Output = K;
    #[inline(always)]
    fn bitand(self, b: K) -> K {
        // SAFETY: see above.
        unsafe { ops::kand(self, b) }
    }
}

impl BitOr for K {
    type Output = K;
    #[inline(always)]
    fn bitor(self, b: K) -> K {
        // SAFETY: see above.
        unsafe { ops::kor(self, b) }
    }
}

impl Not for K {
    type Output = K;
    #[inline(always)]
    fn not(self) -> K {
        // SAFETY: see above.
        unsafe { ops::knot(self) }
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

simd_level! {
    /// The AVX2 level (with FMA, BMI1/2, POPCNT and LZCNT): two 256-bit
    /// registers per value, masks as vectors.
    token Avx2 = ["avx2", "fma", "bmi1", "bmi2", "popcnt", "lzcnt"];
    V = V;
    I = I;
    K = K;
    // One 8-entry table lookup per coefficient (`vpermps`).
    MAX_OBJECTS = 8;
    // One register.
    STREAM_BYTES = 32;
    helpers {
        /// `a & b`, the body of the mask's `&`.
        fn kand(a: K, b: K) -> K {
            each!(K, _mm256_and_ps, a, b)
        }
        /// `a | b`, the body of the mask's `|`.
        fn kor(a: K, b: K) -> K {
            each!(K, _mm256_or_ps, a, b)
        }
        /// `!m`, the body of the mask's `!`.
        fn knot(m: K) -> K {
            let ones = K([_mm256_castsi256_ps(_mm256_set1_epi32(-1)); R]);
            each!(K, _mm256_xor_ps, m, ones)
        }
    }

    fn splat(v: f32) -> V {
        V([_mm256_set1_ps(v); R])
    }
    fn add(a: V, b: V) -> V {
        each!(V, _mm256_add_ps, a, b)
    }
    fn sub(a: V, b: V) -> V {
        each!(V, _mm256_sub_ps, a, b)
    }
    fn mul(a: V, b: V) -> V {
        each!(V, _mm256_mul_ps, a, b)
    }
    fn div(a: V, b: V) -> V {
        each!(V, _mm256_div_ps, a, b)
    }
    fn fma(a: V, b: V, c: V) -> V {
        each!(V, _mm256_fmadd_ps, a, b, c)
    }
    fn fnma(a: V, b: V, c: V) -> V {
        each!(V, _mm256_fnmadd_ps, a, b, c)
    }
    fn min(a: V, b: V) -> V {
        each!(V, _mm256_min_ps, a, b)
    }
    fn max(a: V, b: V) -> V {
        each!(V, _mm256_max_ps, a, b)
    }
    fn sqrt(a: V) -> V {
        each!(V, _mm256_sqrt_ps, a)
    }
    /// Within `1.5 * 2^-12` (relative).
    fn rsqrt_estimate(a: V) -> V {
        each!(V, _mm256_rsqrt_ps, a)
    }
    /// Within `1.5 * 2^-12` (relative).
    fn rcp_estimate(b: V) -> V {
        each!(V, _mm256_rcp_ps, b)
    }
    fn bits(a: V) -> I {
        each!(I, _mm256_castps_si256, a)
    }
    fn float(a: I) -> V {
        each!(V, _mm256_castsi256_ps, a)
    }
    fn neg(a: V) -> V {
        let sign_bit = splat(-0.0);
        each!(V, _mm256_xor_ps, a, sign_bit)
    }
    fn abs(a: V) -> V {
        let sign_bit = splat(-0.0);
        each!(V, _mm256_andnot_ps, sign_bit, a)
    }
    fn copysign(a: V, s: V) -> V {
        let sign_bit = splat(-0.0);
        let magnitude = each!(V, _mm256_andnot_ps, sign_bit, a);
        let sign = each!(V, _mm256_and_ps, sign_bit, s);
        each!(V, _mm256_or_ps, magnitude, sign)
    }
    fn select(m: K, a: V, b: V) -> V {
        each!(V, _mm256_blendv_ps, b, a, m)
    }
    fn lt(a: V, b: V) -> K {
        each!(K, _mm256_cmp_ps::<_CMP_LT_OQ>, a, b)
    }
    fn le(a: V, b: V) -> K {
        each!(K, _mm256_cmp_ps::<_CMP_LE_OQ>, a, b)
    }
    fn gt(a: V, b: V) -> K {
        each!(K, _mm256_cmp_ps::<_CMP_GT_OQ>, a, b)
    }
    fn ge(a: V, b: V) -> K {
        each!(K, _mm256_cmp_ps::<_CMP_GE_OQ>, a, b)
    }
    fn ne(a: V, b: V) -> K {
        each!(K, _mm256_cmp_ps::<_CMP_NEQ_UQ>, a, b)
    }

    fn no_lanes() -> K {
        K(splat(0.0).0)
    }
    /// No sign bit in any register.
    fn none(m: K) -> bool {
        let mut any = m.0[0];
        for r in &m.0[1..] {
            any = _mm256_or_ps(any, *r);
        }
        _mm256_testz_ps(any, any) != 0
    }
    /// Every sign bit of the registers' `and`: `vtestps` sets its carry
    /// when no sign bit of the operand's complement is.
    fn all(m: K) -> bool {
        let mut every = m.0[0];
        for r in &m.0[1..] {
            every = _mm256_and_ps(every, *r);
        }
        let ones = _mm256_castsi256_ps(_mm256_set1_epi32(-1));
        _mm256_testc_ps(every, ones) != 0
    }
    /// No lane of `a ^ b`.
    fn same(a: K, b: K) -> bool {
        none(each!(K, _mm256_xor_ps, a, b))
    }
    fn pop32(m: K) -> u32 {
        // The lanes as the bits of an integer, lane `i` bit `i`
        // (`vmovmskps` sets the low 8 bits only: the cast keeps them).
        let mut b = 0;
        for (i, r) in m.0.iter().enumerate() {
            b |= (_mm256_movemask_ps(*r) as u32) << (8 * i);
        }
        b.count_ones()
    }
    fn pop(m: K) -> u64 {
        u64::from(pop32(m))
    }

    fn isplat(v: i32) -> I {
        I([_mm256_set1_epi32(v); R])
    }
    fn iadd(a: I, b: I) -> I {
        each!(I, _mm256_add_epi32, a, b)
    }
    fn isub(a: I, b: I) -> I {
        each!(I, _mm256_sub_epi32, a, b)
    }
    fn imax(a: I, b: I) -> I {
        each!(I, _mm256_max_epi32, a, b)
    }
    fn shl23(a: I) -> I {
        each!(I, _mm256_slli_epi32::<23>, a)
    }
    fn sra23(a: I) -> I {
        each!(I, _mm256_srai_epi32::<23>, a)
    }
    fn ieq(a: I, b: I) -> K {
        let equal = each!(I, _mm256_cmpeq_epi32, a, b);
        each!(K, _mm256_castsi256_ps, equal)
    }
    fn ine(a: I, b: I) -> K {
        knot(ieq(a, b))
    }
    fn iselect(m: K, a: I, b: I) -> I {
        bits(select(m, float(a), float(b)))
    }
    fn itof(a: I) -> V {
        each!(V, _mm256_cvtepi32_ps, a)
    }
    fn ftoi(a: V) -> I {
        each!(I, _mm256_cvttps_epi32, a)
    }
    /// Entry `idx[i] % 8` of a table of 8 floats (the table's first
    /// register: [`Lanes::load_table`] puts the same 8 entries in each).
    fn lookup(table: V, idx: I) -> V {
        V(std::array::from_fn(|i| _mm256_permutevar8x32_ps(table.0[0], idx.0[i])))
    }

    fn load(s: &[f32; W]) -> V {
        // SAFETY: register `i` reads floats `8 i..8 i + 8` of `s`, which
        // has `W = 8 R`; the load has no alignment need.
        V(std::array::from_fn(|i| unsafe { _mm256_loadu_ps(s.as_ptr().add(8 * i)) }))
    }
    /// The first 8 entries, in every register.
    fn load_table(s: &[f32; TABLE]) -> V {
        // SAFETY: the table has at least 8 floats; no alignment need.
        V([unsafe { _mm256_loadu_ps(s.as_ptr()) }; R])
    }
    fn store(v: V, s: &mut [f32; W]) {
        for (i, r) in v.0.iter().enumerate() {
            // SAFETY: as in `load`, written.
            unsafe { _mm256_storeu_ps(s.as_mut_ptr().add(8 * i), *r) }
        }
    }
    fn store_words(v: I, s: &mut [u32; W]) {
        for (i, r) in v.0.iter().enumerate() {
            // SAFETY: as in `load`: words `8 i..8 i + 8` of `s`.
            unsafe { _mm256_storeu_si256(s.as_mut_ptr().add(8 * i).cast(), *r) }
        }
    }
    fn load_ids(s: &[u16; W]) -> I {
        I(std::array::from_fn(|i| {
            // SAFETY: ids `8 i..8 i + 8` of `s` (16 bytes); no alignment
            // need.
            let ids = unsafe { _mm_loadu_si128(s.as_ptr().add(8 * i).cast()) };
            _mm256_cvtepu16_epi32(ids)
        }))
    }
    /// The unsigned saturation of `vpackusdw` keeps ids up to 65535.
    fn store_ids(v: I, s: &mut [u16; W]) {
        for i in 0..R / 2 {
            // Packs two registers within each 128-bit half: the result's
            // 64-bit quarters are lanes 0-3, 8-11, 4-7, 12-15, which the
            // permute puts in order.
            let p = _mm256_packus_epi32(v.0[2 * i], v.0[2 * i + 1]);
            let p = _mm256_permute4x64_epi64::<0b1101_1000>(p);
            // SAFETY: ids `16 i..16 i + 16` of `s` (32 bytes), `i < R / 2`;
            // no alignment need.
            unsafe { _mm256_storeu_si256(s.as_mut_ptr().add(16 * i).cast(), p) }
        }
    }
    /// Packed to 16 and then 8 bits (with unsigned saturation, within each
    /// 128-bit half), then the bytes of each 4-pixel group reordered from
    /// `r0 r1 r2 r3 g0 ...` to `r0 g0 b0 a0 r1 ...`. Four instructions a
    /// register, where shifting and or-ing the channels took five and a
    /// clamp below 0 two more.
    fn pack_rgba(r: I, g: I, b: I) -> I {
        let order = _mm256_setr_epi8(
            0, 4, 8, 12, 1, 5, 9, 13, 2, 6, 10, 14, 3, 7, 11, 15, 0, 4, 8, 12, 1, 5, 9, 13, 2, 6,
            10, 14, 3, 7, 11, 15,
        );
        let alpha = _mm256_set1_epi32(255);
        I(std::array::from_fn(|i| {
            let rg = _mm256_packus_epi32(r.0[i], g.0[i]);
            let ba = _mm256_packus_epi32(b.0[i], alpha);
            _mm256_shuffle_epi8(_mm256_packus_epi16(rg, ba), order)
        }))
    }
    /// Past the caches (see `store_line` in `packets.rs`).
    fn stream(v: V, s: &mut [f32; W]) {
        for (i, r) in v.0.iter().enumerate() {
            // SAFETY: floats `8 i..8 i + 8` of `s`, which starts on a
            // multiple of 32 bytes (the caller checked: `Lanes::stream`),
            // so each register's 32 bytes do too.
            unsafe { _mm256_stream_ps(s.as_mut_ptr().add(8 * i), *r) }
        }
    }
    fn fence() {
        _mm_sfence();
    }
}
