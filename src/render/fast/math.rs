//! Branch-free approximations of the few transcendental functions the fast
//! shader needs, written per lane so that a loop over a packet of lanes
//! compiles to vector instructions (no libm call, no table, no branch).
//!
//! * [`log2`]: `x = 2^e m` with `m` in `[sqrt(1/2), sqrt(2))`, then a
//!   degree-7 polynomial in `t = m - 1` (`log2(1 + t) = t P(t)`, evaluated
//!   by Estrin's scheme: `log2_poly`), so the result is exactly 0 for
//!   `x = 1` and keeps its relative accuracy near 1, where the specular
//!   power needs it.
//! * [`exp2`]: `y = k + f` with `k` an integer (rounded with the `1.5 * 2^23`
//!   trick) and `f` in `[-1/2, 1/2]`, `2^f = 1 + f Q(f)` with a degree-4 `Q`,
//!   times `2^k` built from its bits. Exactly 1 for `y = 0`; 0 for `y < -126`,
//!   so no denormal is ever produced.
//! * [`pow`]: `x^n = exp2(n log2 x)` for `x` in `[0, 1]`, `n >= 1`: exactly 0
//!   for `x = 0` and exactly 1 for `x = 1`; `n` up to `1e7` (and beyond)
//!   cannot overflow because `n log2 x <= 0`.
//! * [`Power`]: how the kernels raise a specular base to an exponent:
//!   integer exponents by repeated squaring, others by [`pow`].
//! * [`srgb_encode`]: the sRGB curve with `v^(1/2.4) = exp2(log2(v) / 2.4)`.
//!
//! The coefficients are minimax fits (relative error) rounded to `f32`.
//! Measured errors against `f64` references, asserted in `tests/fast.rs`:
//! `exp2` relative error below `3e-7` on `[-126, 0]`; `log2` absolute error
//! below `2.5e-7 * max(1, |log2 x|)` and relative error below `4e-7` near 1;
//! `pow` relative error below `3e-7 * (4 + |n log2 x|)`; `srgb_encode` within
//! `1e-6` of the exact curve (a 4000th of a display code).
//!
//! `FMA` selects fused multiply-adds (for CPUs that have them); results then
//! differ from the unfused ones in the last bit, never by more.

/// [`spec_log`] of a zero specular base: `exp2(n * LS_ZERO)` is 0 for every
/// `n >= 1`.
pub const LS_ZERO: f32 = -1.0e30;

const SQRT_HALF_BITS: u32 = 0x3f35_04f3;
const ROUND_MAGIC: f32 = 12_582_912.0; // 1.5 * 2^23
const ROUND_MAGIC_BITS: i32 = 0x4b40_0000;

/// `log2(1 + t) / t` on `[sqrt(1/2) - 1, sqrt(2) - 1]`, lowest degree first
/// (fitted coefficients, not the constants they resemble).
#[allow(clippy::excessive_precision, clippy::approx_constant)]
pub(crate) const LOG2_P: [f32; 8] = [
    1.442_695_0,
    -0.721_352_8,
    0.480_923_24,
    -0.360_239_6,
    0.287_099_15,
    -0.248_877_91,
    0.234_039_16,
    -0.145_804_21,
];

/// `(2^f - 1) / f` on `[-1/2, 1/2]`, lowest degree first (fitted).
#[allow(clippy::excessive_precision, clippy::approx_constant)]
pub(crate) const EXP2_Q: [f32; 5] = [
    0.693_147,
    0.240_222_42,
    0.055_507_34,
    0.009_671_513,
    0.001_326_472,
];

/// `a * b + c`, fused when `FMA`.
#[inline(always)]
#[must_use]
pub fn fma<const FMA: bool>(a: f32, b: f32, c: f32) -> f32 {
    if FMA { a.mul_add(b, c) } else { a * b + c }
}

/// `a < b ? a : b` (one instruction; `b` when either is NaN).
#[inline(always)]
#[must_use]
pub fn min(a: f32, b: f32) -> f32 {
    if a < b { a } else { b }
}

/// `a` capped at `cap`, NaN kept (one instruction): the saturation of the
/// scalar path's sums.
#[inline(always)]
#[must_use]
pub fn cap(a: f32, cap: f32) -> f32 {
    if cap < a { cap } else { a }
}

/// `a > b ? a : b` (one instruction; `b` when either is NaN).
#[inline(always)]
#[must_use]
pub fn max(a: f32, b: f32) -> f32 {
    if a > b { a } else { b }
}

/// `log2(x)` for a normal, positive, finite `x` (other inputs give a finite
/// but meaningless value).
#[inline(always)]
#[must_use]
pub fn log2<const FMA: bool>(x: f32) -> f32 {
    let bits = x.to_bits();
    // Subtracting the bits of sqrt(1/2) moves the exponent boundary there:
    // the exponent of the difference is e, and m = x / 2^e is in
    // [sqrt(1/2), sqrt(2)).
    let e = (bits.wrapping_sub(SQRT_HALF_BITS) as i32) >> 23;
    let m = f32::from_bits((bits as i32).wrapping_sub(e << 23) as u32);
    let t = m - 1.0;
    fma::<FMA>(t, log2_poly::<FMA>(t), e as f32)
}

/// `P(t)` of [`log2`] by Estrin's scheme: four independent pairs
/// `c0 + c1 t`, `c2 + c3 t`, ..., joined with `t^2`, then with `t^4`. That
/// is 3 multiply-adds deep where Horner's rule (`c0 + t (c1 + t (c2 + ...))`)
/// is 7 deep: the processor overlaps the independent ones, and the packet
/// kernels wait for results more than they run out of arithmetic units.
/// One extra multiplication (`t^4`), the same accuracy (the bounds in the
/// module documentation hold).
#[inline(always)]
#[must_use]
pub(crate) fn log2_poly<const FMA: bool>(t: f32) -> f32 {
    let c = LOG2_P;
    let t2 = t * t;
    let t4 = t2 * t2;
    let p01 = fma::<FMA>(c[1], t, c[0]);
    let p23 = fma::<FMA>(c[3], t, c[2]);
    let p45 = fma::<FMA>(c[5], t, c[4]);
    let p67 = fma::<FMA>(c[7], t, c[6]);
    let p03 = fma::<FMA>(p23, t2, p01);
    let p47 = fma::<FMA>(p67, t2, p45);
    fma::<FMA>(p47, t4, p03)
}

/// `Q(f)` of [`exp2`] by Estrin's scheme, as [`log2_poly`]: 3 deep instead
/// of 4.
#[inline(always)]
#[must_use]
pub(crate) fn exp2_poly<const FMA: bool>(f: f32) -> f32 {
    let c = EXP2_Q;
    let f2 = f * f;
    let q01 = fma::<FMA>(c[1], f, c[0]);
    let q23 = fma::<FMA>(c[3], f, c[2]);
    let q24 = fma::<FMA>(c[4], f2, q23);
    fma::<FMA>(q24, f2, q01)
}

/// `2^y` for `y <= 0` (larger `y` are treated as 0): exactly 1 at 0, 0 below
/// -126, never a denormal, never NaN (NaN gives 0).
///
/// There is no select on the result (a compiler may turn such a select
/// into a branch per lane and give up vectorizing): inputs below -126 are
/// moved to -127, whose power of two is built as the bit pattern 0.
#[inline(always)]
#[must_use]
pub fn exp2<const FMA: bool>(y: f32) -> f32 {
    let yc = if y >= -126.0 { min(y, 0.0) } else { -127.0 };
    let r = yc + ROUND_MAGIC;
    let k = r - ROUND_MAGIC;
    let f = yc - k;
    let p = fma::<FMA>(f, exp2_poly::<FMA>(f), 1.0);
    let ki = (r.to_bits() as i32).wrapping_sub(ROUND_MAGIC_BITS);
    let scale = f32::from_bits((ki.wrapping_add(127).max(0) << 23) as u32);
    p * scale
}

/// `log2` of a specular base `s` in `[0, 1]` for [`pow`]: `log2(s)`, or
/// [`LS_ZERO`] for `s = 0` (and for denormal `s`, whose powers are below
/// every display code).
#[inline(always)]
#[must_use]
pub fn spec_log<const FMA: bool>(s: f32) -> f32 {
    // log2(max(s, MIN_POSITIVE)) >= -126, so adding LS_ZERO for the zero
    // (or denormal) bases gives exactly LS_ZERO, without a select on the
    // logarithm.
    let zero = if s >= f32::MIN_POSITIVE { 0.0 } else { LS_ZERO };
    log2::<FMA>(min(max(s, f32::MIN_POSITIVE), 1.0)) + zero
}

/// `s^n` from `ls = spec_log(s)`: `exp2(n * ls)`.
#[inline(always)]
#[must_use]
pub fn pow_from_log<const FMA: bool>(ls: f32, n: f32) -> f32 {
    exp2::<FMA>(n * ls)
}

/// The largest exponent that [`Power::of`] raises by multiplications.
pub const MAX_SQUARES_N: u32 = 1024;

/// How the fast kernels raise a specular base `s` (in `[0, 1]`) to an
/// object's exponent `n`, the same way in every kernel (so that a pixel's
/// power is the same number whichever kernel shades it).
///
/// * `Squares`: an integer `n` from 1 to [`MAX_SQUARES_N`] (every preset's,
///   and the lecture's `cos^n`) by repeated squaring: `s^32` is five
///   multiplications, `s^8` three, where `exp2(n log2 s)` is some 40
///   operations. Each squaring doubles the relative error it is given, so
///   the result is within about `n 2^-24` of `s^n` (2e-6 for `n = 32`,
///   6e-5 at most: a 60th of a display code for a power of 1). A base
///   below `min_base` gives 0: its power is below `2^-125`, far below a
///   display code, and the products would become denormal (which `exp2`
///   never produces either), so every product of the chain is a normal
///   number.
/// * `Exp`: any other `n` (a slider between integers): `exp2(n log2 s)`
///   ([`pow`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Power {
    /// `s^n` by squaring, 0 below `min_base`.
    Squares {
        /// The exponent.
        n: u32,
        /// The smallest base whose power is kept (at least `2^-125`).
        min_base: f32,
    },
    /// `exp2(n log2 s)`.
    Exp {
        /// The exponent.
        n: f32,
    },
}

impl Default for Power {
    fn default() -> Self {
        Self::of(1.0)
    }
}

impl Power {
    /// The way to raise a base to `n` (at least 1, as the fast scene makes
    /// it).
    #[must_use]
    pub fn of(n: f32) -> Self {
        if n.fract() == 0.0 && (1.0..=MAX_SQUARES_N as f32).contains(&n) {
            let n = n as u32;
            // The smallest f32 whose n-th power is at least 2^-125 (in
            // exact arithmetic; the chain's error, below n 2^-24 <= 2^-14
            // relative, keeps it above 2^-126, the smallest normal number).
            let b = 2f64.powf(-125.0 / f64::from(n));
            let mut min_base = b as f32;
            if f64::from(min_base) < b {
                min_base = f32::from_bits(min_base.to_bits() + 1);
            }
            Self::Squares { n, min_base }
        } else {
            Self::Exp { n }
        }
    }

    /// `s^n` for a base `s` in `[0, 1]` (0 and denormals give 0, 1 gives
    /// exactly 1): what each lane of the kernels' powers is, bit for bit
    /// (the multiplications in the same order; `FMA` as in [`pow`]).
    #[must_use]
    pub fn apply<const FMA: bool>(self, s: f32) -> f32 {
        match self {
            Self::Squares { n, min_base } => {
                // (The chain runs on a base of at least `min_base`, so
                // that no product is denormal, and is then dropped.)
                let p = squares(max(s, min_base), n, |a, b| a * b);
                if s >= min_base { p } else { 0.0 }
            }
            Self::Exp { n } => pow::<FMA>(s, n),
        }
    }
}

/// `s^n` (`n >= 1`) by repeated squaring with the multiplication `mul`:
/// from the lowest bit of `n` up, the running product times each square
/// whose bit is set. Every kernel calls this with its own lanes, so the
/// products are the same, in the same order.
#[inline(always)]
pub(crate) fn squares<T: Copy>(s: T, n: u32, mul: impl Fn(T, T) -> T) -> T {
    let mut square = s;
    let mut e = n.max(1);
    // The lowest set bit starts the product (no multiplication by 1).
    while e & 1 == 0 {
        square = mul(square, square);
        e >>= 1;
    }
    let mut p = square;
    e >>= 1;
    while e != 0 {
        square = mul(square, square);
        if e & 1 != 0 {
            p = mul(p, square);
        }
        e >>= 1;
    }
    p
}

/// `x^n` for `x` in `[0, 1]` and `n >= 1`: exactly 0 for `x = 0`, exactly 1
/// for `x = 1`.
#[inline(always)]
#[must_use]
pub fn pow<const FMA: bool>(x: f32, n: f32) -> f32 {
    pow_from_log::<FMA>(spec_log::<FMA>(x), n)
}

/// The sRGB encoding of `clamp(v, 0, 1)` (NaN gives 0).
#[inline(always)]
#[must_use]
pub fn srgb_encode<const FMA: bool>(v: f32) -> f32 {
    let v = min(max(v, 0.0), 1.0);
    let lin = 12.92 * v;
    let g = exp2::<FMA>(log2::<FMA>(max(v, 0.003)) * (1.0 / 2.4));
    let gam = fma::<FMA>(1.055, g, -0.055);
    // An exact blend (1 * x + 0 * y = x for finite x, y) instead of a
    // select, which could become a branch per lane.
    let (a, b) = if v <= 0.003_130_8 {
        (1.0, 0.0)
    } else {
        (0.0, 1.0)
    };
    fma::<FMA>(lin, a, gam * b)
}
