//! The lane abstraction of the hand-written kernels: what a packet of
//! [`W`] lanes can do, written once as a trait ([`Lanes`]) that each
//! instruction set implements with its own registers (`avx512.rs`: one
//! 512-bit register a value and masks in mask registers; `avx2.rs`: two
//! 256-bit registers a value and masks as vectors), and one macro
//! ([`simd_level!`]) that makes a level out of its CPU features and its
//! operations. The kernel itself (`packets.rs`) is generic over `L: Lanes`
//! and is written in safe code.
//!
//! **Tokens.** A level is a zero-sized type (`Avx2`, `Avx512`) whose one
//! constructor, `new`, asks the CPU at run time whether it has every feature
//! the level's instructions need. Every lane operation takes that token by
//! value, so holding one is the proof that the instructions may run: code
//! that has no token cannot call them, and code generic over `L: Lanes`
//! (the kernel) needs no `unsafe` at all. (The token pattern of the
//! `fearless_simd` and `pulp` crates.)
//!
//! **Safe `#[target_feature]` operations.** Each operation is a safe
//! function compiled with the level's features, in which (since Rust 1.87)
//! the `core::arch` intrinsics are safe to call; only the loads and stores,
//! which take raw pointers, need an `unsafe` block, each with its reason.
//! Calling such a function from code compiled without those features is
//! `unsafe`: the trait's method does it, in the one `unsafe` block of the
//! macro whose reason is the token.
//!
//! **Where the features take effect.** The compiler inlines a
//! `#[target_feature]` function only into a caller compiled with those
//! features. The row functions that the macro makes (`geometry_row`,
//! `shade_row`, `colour_row` and the generic kernel's two) are compiled with
//! them, and every function of the kernel and every trait method is
//! `#[inline(always)]`: the whole packet loop becomes one function of the
//! level's instructions, with the operations inlined as single instructions
//! (or, for AVX2, one per register). The one function kept out of line is
//! the sRGB curve ([`Lanes::srgb3`]), compiled with the same features.

use std::ops::{BitAnd, BitAndAssign, BitOr, BitOrAssign, Not};

/// Lanes per packet of every level (one AVX-512 register, two AVX2 ones).
pub(crate) const W: usize = 16;

/// The lane operations of one instruction set, on packets of [`W`] lanes:
/// floats ([`Lanes::V`]), 32-bit integers ([`Lanes::I`]) and masks
/// ([`Lanes::K`], one bit of truth per lane). `self` is the level's token
/// (see the module documentation).
///
/// Each operation is the generic kernel's operation of the same name (see
/// `simd.rs` and `math.rs`), lane by lane the same IEEE arithmetic: the
/// same fused multiply-adds, the same comparisons (ordered, false for NaN,
/// but `ne`), the same `min` and `max` (the second operand where either is
/// NaN). The two estimates are the only operations whose numbers differ
/// between levels (14 bits with AVX-512, 12 with AVX2).
pub(crate) trait Lanes: Copy {
    /// A packet of floats.
    type V: Copy;
    /// A packet of 32-bit integers.
    type I: Copy;
    /// A mask: whether each lane is set. Combined with `&`, `|` and `!`.
    type K: Copy
        + BitAnd<Output = Self::K>
        + BitOr<Output = Self::K>
        + Not<Output = Self::K>
        + BitAndAssign
        + BitOrAssign;

    /// The most objects a frame may have for this level's kernel: the
    /// entries of one table lookup ([`Lanes::lookup`]).
    const MAX_OBJECTS: usize;
    /// The alignment in bytes that a streaming store ([`Lanes::stream`])
    /// needs: one register.
    const STREAM_BYTES: usize;

    /// Every lane `v`.
    fn splat(self, v: f32) -> Self::V;
    /// `a + b`.
    fn add(self, a: Self::V, b: Self::V) -> Self::V;
    /// `a - b`.
    fn sub(self, a: Self::V, b: Self::V) -> Self::V;
    /// `a * b`.
    fn mul(self, a: Self::V, b: Self::V) -> Self::V;
    /// `a / b`, correctly rounded.
    fn div(self, a: Self::V, b: Self::V) -> Self::V;
    /// `a * b + c`, fused (one rounding).
    fn fma(self, a: Self::V, b: Self::V, c: Self::V) -> Self::V;
    /// `c - a * b`, fused.
    fn fnma(self, a: Self::V, b: Self::V, c: Self::V) -> Self::V;
    /// `a < b ? a : b` (`b` when either is NaN), as `math::min`.
    fn min(self, a: Self::V, b: Self::V) -> Self::V;
    /// `a > b ? a : b` (`b` when either is NaN), as `math::max`.
    fn max(self, a: Self::V, b: Self::V) -> Self::V;
    /// The square root, correctly rounded.
    fn sqrt(self, a: Self::V) -> Self::V;
    /// The processor's estimate of `1 / sqrt(a)` (relative error within
    /// `2^-14` with AVX-512, `1.5 * 2^-12` with AVX2).
    fn rsqrt_estimate(self, a: Self::V) -> Self::V;
    /// The processor's estimate of `1 / b` (as [`Lanes::rsqrt_estimate`]).
    fn rcp_estimate(self, b: Self::V) -> Self::V;
    /// The lanes' bits as integers.
    fn bits(self, a: Self::V) -> Self::I;
    /// Integer lanes' bits as floats.
    fn float(self, a: Self::I) -> Self::V;
    /// `-a` (the sign bit flipped).
    fn neg(self, a: Self::V) -> Self::V;
    /// `|a|` (the sign bit cleared).
    fn abs(self, a: Self::V) -> Self::V;
    /// `|a|` with the sign of `s`.
    fn copysign(self, a: Self::V, s: Self::V) -> Self::V;
    /// `m ? a : b` per lane.
    fn select(self, m: Self::K, a: Self::V, b: Self::V) -> Self::V;
    /// `a < b`.
    fn lt(self, a: Self::V, b: Self::V) -> Self::K;
    /// `a <= b`.
    fn le(self, a: Self::V, b: Self::V) -> Self::K;
    /// `a > b`.
    fn gt(self, a: Self::V, b: Self::V) -> Self::K;
    /// `a >= b`.
    fn ge(self, a: Self::V, b: Self::V) -> Self::K;
    /// `a != b` (true when either is NaN, as Rust's `!=`).
    fn ne(self, a: Self::V, b: Self::V) -> Self::K;

    /// No lane.
    fn no_lanes(self) -> Self::K;
    /// Whether no lane of `m` is set.
    fn none(self, m: Self::K) -> bool;
    /// Whether every lane of `m` is set.
    fn all(self, m: Self::K) -> bool;
    /// Whether `a` and `b` set the same lanes.
    fn same(self, a: Self::K, b: Self::K) -> bool;
    /// The lanes set, as a `u32`.
    fn pop32(self, m: Self::K) -> u32;
    /// The lanes set.
    fn pop(self, m: Self::K) -> u64;

    /// Every lane `v`.
    fn isplat(self, v: i32) -> Self::I;
    /// `a + b` (wrapping).
    fn iadd(self, a: Self::I, b: Self::I) -> Self::I;
    /// `a - b` (wrapping).
    fn isub(self, a: Self::I, b: Self::I) -> Self::I;
    /// The larger of `a` and `b` (signed).
    fn imax(self, a: Self::I, b: Self::I) -> Self::I;
    /// `a << 23` (into a float's exponent field).
    fn shl23(self, a: Self::I) -> Self::I;
    /// `a >> 23`, the sign bit shifted in (a float's exponent).
    fn sra23(self, a: Self::I) -> Self::I;
    /// `a == b`.
    fn ieq(self, a: Self::I, b: Self::I) -> Self::K;
    /// `a != b`.
    fn ine(self, a: Self::I, b: Self::I) -> Self::K;
    /// `m ? a : b` per lane.
    fn iselect(self, m: Self::K, a: Self::I, b: Self::I) -> Self::I;
    /// The integer lanes as floats.
    fn itof(self, a: Self::I) -> Self::V;
    /// The float lanes as integers, truncated.
    fn ftoi(self, a: Self::V) -> Self::I;
    /// Lane `i` shows entry `idx[i]` of a table loaded with
    /// [`Lanes::load_table`] (modulo the table's [`Lanes::MAX_OBJECTS`]
    /// entries).
    fn lookup(self, table: Self::V, idx: Self::I) -> Self::V;

    /// `W` floats.
    fn load(self, s: &[f32; W]) -> Self::V;
    /// The first [`Lanes::MAX_OBJECTS`] entries of a table, as
    /// [`Lanes::lookup`] wants them.
    fn load_table(self, s: &[f32; super::lanes::TABLE]) -> Self::V;
    /// Stores `W` floats.
    fn store(self, v: Self::V, s: &mut [f32; W]);
    /// Stores `W` words.
    fn store_words(self, v: Self::I, s: &mut [u32; W]);
    /// `W` object ids, widened to 32 bits.
    fn load_ids(self, s: &[u16; W]) -> Self::I;
    /// Stores the low 16 bits of each lane (ids are at most 65535).
    fn store_ids(self, v: Self::I, s: &mut [u16; W]);
    /// RGBA words (alpha 255) from one channel per argument, each lane's
    /// value saturated to `[0, 255]`.
    fn pack_rgba(self, r: Self::I, g: Self::I, b: Self::I) -> Self::I;
    /// Stores `v` to `s` past the caches (a streaming store); `s` must
    /// start on a multiple of [`Lanes::STREAM_BYTES`] (the caller checks:
    /// see `store_line` in `packets.rs`).
    fn stream(self, v: Self::V, s: &mut [f32; W]);
    /// Orders the streaming stores before every later store (`sfence`).
    fn fence(self);

    /// The sRGB encoding of a colour (`packets::srgb3`), compiled out of
    /// line with the level's features: sRGB frames are rare, and inlined,
    /// its polynomials would make the packet function too large for the
    /// compiler to inline the rest.
    fn srgb3(self, c: &[Self::V; 3]) -> [Self::V; 3];
}

/// `$item` (a function) compiled with each CPU feature of `[$feature, ...]`.
macro_rules! with_features {
    ([$($feature:tt),+] $(#[$meta:meta])* $vis:vis fn $($rest:tt)*) => {
        $(#[$meta])* $(#[target_feature(enable = $feature)])+ $vis fn $($rest)*
    };
}
pub(crate) use with_features;

/// One SIMD level: its token type, its CPU features (named once, here),
/// its lane types and constants, and its lane operations. Makes
///
/// * the token `$Token`, whose `new` checks every feature at run time;
/// * a module `ops` with each operation (and each of the `helpers`, which
///   are not lane operations of the trait) as a safe function compiled
///   with the features (`#[target_feature]`), where the intrinsics are
///   safe;
/// * the [`Lanes`] implementation of the token, each method calling its
///   operation (the one `unsafe` block: the token proves the features);
/// * the level's entry points, as methods of the token: the hand-written
///   kernel's `geometry_row`, `shade_row` and `colour_row` (`packets.rs`),
///   the generic kernel's `generic_geometry_row` and `generic_shade_row`
///   (`kernel.rs`, with FMA), and `srgb3`, each a function compiled with the
///   features and called through the token.
macro_rules! simd_level {
    (
        $(#[$token_meta:meta])*
        token $Token:ident = $features:tt;
        V = $V:ty;
        I = $I:ty;
        K = $K:ty;
        MAX_OBJECTS = $max_objects:expr;
        STREAM_BYTES = $stream_bytes:expr;
        $(helpers {
            $(
                $(#[$helper_meta:meta])*
                fn $helper:ident($($helper_arg:ident: $helper_arg_ty:ty),*) -> $helper_ret:ty
                $helper_body:block
            )*
        })?
        $(
            $(#[$op_meta:meta])*
            fn $op:ident($($arg:ident: $arg_ty:ty),*) $(-> $ret:ty)? $body:block
        )*
    ) => {
        $(#[$token_meta])*
        #[derive(Clone, Copy, Debug)]
        pub(crate) struct $Token(());

        /// The lane operations: safe functions compiled with the level's
        /// features, which [`Lanes`](super::vector::Lanes) calls.
        mod ops {
            use super::*;
            $(
                $crate::render::fast::vector::with_features! {
                    $features
                    $(#[$op_meta])*
                    #[inline]
                    pub(super) fn $op($($arg: $arg_ty),*) $(-> $ret)? $body
                }
            )*
            $($(
                $crate::render::fast::vector::with_features! {
                    $features
                    $(#[$helper_meta])*
                    #[inline]
                    pub(super) fn $helper($($helper_arg: $helper_arg_ty),*) -> $helper_ret
                    $helper_body
                }
            )*)?
        }

        impl $crate::render::fast::vector::Lanes for $Token {
            type V = $V;
            type I = $I;
            type K = $K;
            const MAX_OBJECTS: usize = $max_objects;
            const STREAM_BYTES: usize = $stream_bytes;
            $(
                #[inline(always)]
                fn $op(self, $($arg: $arg_ty),*) $(-> $ret)? {
                    // SAFETY: `self` is this level's token, which `new`
                    // makes only on a CPU with every feature that the
                    // operation is compiled with.
                    unsafe { ops::$op($($arg),*) }
                }
            )*
            #[inline(always)]
            fn srgb3(self, c: &[$V; 3]) -> [$V; 3] {
                $crate::render::fast::vector::with_features! {
                    $features
                    #[inline(never)]
                    fn run(l: $Token, c: &[$V; 3]) -> [$V; 3] {
                        $crate::render::fast::packets::srgb3(l, c)
                    }
                }
                // SAFETY: as for the operations: the token proves the
                // features `run` is compiled with.
                unsafe { run(self, c) }
            }
        }

        impl $Token {
            /// The level's token, if this CPU has every feature its
            /// instructions need.
            #[must_use]
            pub(crate) fn new() -> Option<Self> {
                $crate::render::fast::vector::simd_level!(@detect $features).then_some(Self(()))
            }

            /// The primary, lighting and (with `rgba`) shade passes of row
            /// `y` by the hand-written kernel (`packets::geometry_lanes`);
            /// `packets::takes` must hold for `fs`.
            #[allow(clippy::too_many_arguments)]
            pub(crate) fn geometry_row(
                self,
                fs: &$crate::render::fast::Ctx<'_>,
                y: usize,
                recast: bool,
                obj_row: &mut [u16],
                t_row: &mut [f32],
                fb: &mut [f32],
                rgba: Option<&mut [u32]>,
                scratch: &mut $crate::render::fast::RowScratch,
            ) -> $crate::render::fast::RowCounts {
                $crate::render::fast::vector::with_features! {
                    $features
                    #[allow(clippy::too_many_arguments)]
                    fn run(
                        l: $Token,
                        fs: &$crate::render::fast::Ctx<'_>,
                        y: usize,
                        recast: bool,
                        obj_row: &mut [u16],
                        t_row: &mut [f32],
                        fb: &mut [f32],
                        rgba: Option<&mut [u32]>,
                        scratch: &mut $crate::render::fast::RowScratch,
                    ) -> $crate::render::fast::RowCounts {
                        $crate::render::fast::packets::geometry_lanes(
                            l, fs, y, recast, obj_row, t_row, fb, rgba, &mut scratch.rays,
                        )
                    }
                }
                // SAFETY: `self` is this level's token, which `new` makes
                // only on a CPU with every feature `run` is compiled with.
                unsafe { run(self, fs, y, recast, obj_row, t_row, fb, rgba, scratch) }
            }

            /// The shade pass of a row by the hand-written kernel
            /// (`packets::shade_lanes`); `packets::takes` must hold.
            pub(crate) fn shade_row(
                self,
                fs: &$crate::render::fast::Ctx<'_>,
                obj_row: &[u16],
                fb: &[f32],
                rgba: &mut [u32],
                powers: Option<&mut [f32]>,
            ) -> $crate::render::fast::RowCounts {
                $crate::render::fast::vector::with_features! {
                    $features
                    fn run(
                        l: $Token,
                        fs: &$crate::render::fast::Ctx<'_>,
                        obj_row: &[u16],
                        fb: &[f32],
                        rgba: &mut [u32],
                        powers: Option<&mut [f32]>,
                    ) -> $crate::render::fast::RowCounts {
                        $crate::render::fast::packets::shade_lanes(l, fs, obj_row, fb, rgba, powers)
                    }
                }
                // SAFETY: as in `geometry_row`.
                unsafe { run(self, fs, obj_row, fb, rgba, powers) }
            }

            /// The colour re-shade of a row by the hand-written kernel
            /// (`packets::colour_lanes`); `packets::takes` must hold and
            /// every coefficient of the frame be finite.
            pub(crate) fn colour_row(
                self,
                fs: &$crate::render::fast::Ctx<'_>,
                obj_row: &[u16],
                fb: &[f32],
                powers: &[f32],
                rgba: &mut [u32],
            ) -> bool {
                $crate::render::fast::vector::with_features! {
                    $features
                    fn run(
                        l: $Token,
                        fs: &$crate::render::fast::Ctx<'_>,
                        obj_row: &[u16],
                        fb: &[f32],
                        powers: &[f32],
                        rgba: &mut [u32],
                    ) -> bool {
                        $crate::render::fast::packets::colour_lanes(
                            l, fs, obj_row, fb, powers, rgba,
                        )
                    }
                }
                // SAFETY: as in `geometry_row`.
                unsafe { run(self, fs, obj_row, fb, powers, rgba) }
            }

            /// The generic kernel's primary, lighting and (with `rgba`)
            /// shade passes of row `y` (`kernel::geometry_row`, 16 lanes,
            /// with FMA), compiled with the level's features.
            #[allow(clippy::too_many_arguments)]
            pub(crate) fn generic_geometry_row(
                self,
                fs: &$crate::render::fast::Ctx<'_>,
                y: usize,
                recast: bool,
                obj: &mut [u16],
                t: &mut [f32],
                fb: &mut [f32],
                rgba: Option<&mut [u32]>,
            ) -> $crate::render::fast::RowCounts {
                $crate::render::fast::vector::with_features! {
                    $features
                    fn run(
                        fs: &$crate::render::fast::Ctx<'_>,
                        y: usize,
                        recast: bool,
                        obj: &mut [u16],
                        t: &mut [f32],
                        fb: &mut [f32],
                        rgba: Option<&mut [u32]>,
                    ) -> $crate::render::fast::RowCounts {
                        $crate::render::fast::kernel::geometry_row::<16, true>(
                            fs, y, recast, obj, t, fb, rgba,
                        )
                    }
                }
                // SAFETY: as in `geometry_row`.
                unsafe { run(fs, y, recast, obj, t, fb, rgba) }
            }

            /// The generic kernel's shade pass of a row
            /// (`kernel::shade_row`, 16 lanes, with FMA), compiled with the
            /// level's features.
            pub(crate) fn generic_shade_row(
                self,
                fs: &$crate::render::fast::Ctx<'_>,
                obj: &[u16],
                fb: &[f32],
                secondary: Option<&[glam::Vec3]>,
                rgba: &mut [u32],
                lin: Option<&mut [glam::Vec3]>,
            ) -> $crate::render::fast::RowCounts {
                $crate::render::fast::vector::with_features! {
                    $features
                    fn run(
                        fs: &$crate::render::fast::Ctx<'_>,
                        obj: &[u16],
                        fb: &[f32],
                        secondary: Option<&[glam::Vec3]>,
                        rgba: &mut [u32],
                        lin: Option<&mut [glam::Vec3]>,
                    ) -> $crate::render::fast::RowCounts {
                        $crate::render::fast::kernel::shade_row::<16, true>(
                            fs, obj, fb, secondary, rgba, lin,
                        )
                    }
                }
                // SAFETY: as in `geometry_row`.
                unsafe { run(fs, obj, fb, secondary, rgba, lin) }
            }
        }
    };
    (@detect [$($feature:tt),+]) => {
        true $(&& std::arch::is_x86_feature_detected!($feature))+
    };
}
pub(crate) use simd_level;
