//! Packets of `W` lanes as plain fixed-size arrays.
//!
//! Every operation is a loop over the lanes with straight-line code, so
//! that, once inlined into a function compiled for AVX-512 or AVX2 (see
//! `vector::simd_level!`), LLVM turns each loop into one or two vector
//! instructions and each `if` into a masked select. Nothing here branches
//! per lane. The types are deliberately small: lanes of `f32` ([`F`]), of
//! `u32` ([`U`]), masks ([`M`]) and 3-vectors of lanes ([`V3`]).

// Lane loops index several arrays at once, on purpose.
#![allow(clippy::needless_range_loop)]

use super::math;
use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

/// `W` lanes of `f32`.
#[derive(Clone, Copy, Debug)]
pub struct F<const W: usize>(pub [f32; W]);

/// `W` lanes of `u32`.
#[derive(Clone, Copy, Debug)]
pub struct U<const W: usize>(pub [u32; W]);

/// `W` lanes of a mask: each lane all ones (set) or all zeros, as SIMD
/// comparisons produce them, so that combining masks and selecting with
/// them are plain bitwise instructions.
#[derive(Clone, Copy, Debug)]
pub struct M<const W: usize>(pub [u32; W]);

/// The mask lane for `b`.
#[inline(always)]
fn lane(b: bool) -> u32 {
    if b { u32::MAX } else { 0 }
}

/// A 3-vector of lanes (structure of arrays).
#[derive(Clone, Copy, Debug)]
pub struct V3<const W: usize> {
    /// x components.
    pub x: F<W>,
    /// y components.
    pub y: F<W>,
    /// z components.
    pub z: F<W>,
}

impl<const W: usize> F<W> {
    /// Every lane `v`.
    #[inline(always)]
    pub fn splat(v: f32) -> Self {
        F([v; W])
    }

    /// Lane `i` is `f(self[i])`.
    #[inline(always)]
    pub fn map(self, f: impl Fn(f32) -> f32) -> Self {
        let mut o = self;
        for i in 0..W {
            o.0[i] = f(self.0[i]);
        }
        o
    }

    /// Lane `i` is `f(self[i], b[i])`.
    #[inline(always)]
    pub fn zip(self, b: Self, f: impl Fn(f32, f32) -> f32) -> Self {
        let mut o = self;
        for i in 0..W {
            o.0[i] = f(self.0[i], b.0[i]);
        }
        o
    }

    /// Lane-wise comparison.
    #[inline(always)]
    pub fn cmp(self, b: Self, f: impl Fn(f32, f32) -> bool) -> M<W> {
        let mut m = M([0; W]);
        for i in 0..W {
            m.0[i] = lane(f(self.0[i], b.0[i]));
        }
        m
    }

    /// `self < b`.
    #[inline(always)]
    pub fn lt(self, b: Self) -> M<W> {
        self.cmp(b, |x, y| x < y)
    }
    /// `self <= b`.
    #[inline(always)]
    pub fn le(self, b: Self) -> M<W> {
        self.cmp(b, |x, y| x <= y)
    }
    /// `self > b`.
    #[inline(always)]
    pub fn gt(self, b: Self) -> M<W> {
        self.cmp(b, |x, y| x > y)
    }
    /// `self >= b`.
    #[inline(always)]
    pub fn ge(self, b: Self) -> M<W> {
        self.cmp(b, |x, y| x >= y)
    }
    /// `self != b`.
    #[inline(always)]
    pub fn ne(self, b: Self) -> M<W> {
        self.cmp(b, |x, y| x != y)
    }

    /// `a * b + self`, fused when `FMA`.
    #[inline(always)]
    pub fn fma<const FMA: bool>(a: Self, b: Self, c: Self) -> Self {
        let mut o = c;
        for i in 0..W {
            o.0[i] = math::fma::<FMA>(a.0[i], b.0[i], c.0[i]);
        }
        o
    }

    /// Lane-wise minimum (`b` where either is NaN).
    #[inline(always)]
    pub fn min(self, b: Self) -> Self {
        self.zip(b, math::min)
    }
    /// Each lane capped at `c` (NaN kept).
    #[inline(always)]
    pub fn cap(self, c: f32) -> Self {
        self.map(|x| math::cap(x, c))
    }
    /// Lane-wise maximum (`b` where either is NaN).
    #[inline(always)]
    pub fn max(self, b: Self) -> Self {
        self.zip(b, math::max)
    }
    /// Square root.
    #[inline(always)]
    pub fn sqrt(self) -> Self {
        self.map(f32::sqrt)
    }
    /// Absolute value.
    #[inline(always)]
    pub fn abs(self) -> Self {
        self.map(f32::abs)
    }
    /// `|self|` with the sign of `s`.
    #[inline(always)]
    pub fn copysign(self, s: Self) -> Self {
        self.zip(s, f32::copysign)
    }

    /// `m ? a : b` per lane (bitwise).
    #[inline(always)]
    pub fn select(m: M<W>, a: Self, b: Self) -> Self {
        let mut o = b;
        for i in 0..W {
            o.0[i] = f32::from_bits((a.0[i].to_bits() & m.0[i]) | (b.0[i].to_bits() & !m.0[i]));
        }
        o
    }

    /// Lanes `x0..x0 + W` of `s`; lanes past its end are `fill`.
    #[inline(always)]
    pub fn load(s: &[f32], x0: usize, fill: f32) -> Self {
        match s.get(x0..x0 + W) {
            Some(c) => {
                let mut o = [0.0; W];
                o.copy_from_slice(c);
                F(o)
            }
            None => F(load_partial(s, x0, fill)),
        }
    }

    /// Stores the lanes to `s[x0..]`, as many as fit.
    #[inline(always)]
    pub fn store(self, s: &mut [f32], x0: usize) {
        match s.get_mut(x0..x0 + W) {
            Some(c) => c.copy_from_slice(&self.0),
            None => store_partial(&self.0, s, x0),
        }
    }
}

/// The lanes of a packet that ends past the end of `s`.
#[cold]
#[inline(never)]
fn load_partial<T: Copy, const W: usize>(s: &[T], x0: usize, fill: T) -> [T; W] {
    let mut o = [fill; W];
    if let Some(c) = s.get(x0..) {
        let n = c.len().min(W);
        o[..n].copy_from_slice(&c[..n]);
    }
    o
}

/// Stores the lanes of a packet that ends past the end of `s`.
#[cold]
#[inline(never)]
fn store_partial<T: Copy, const W: usize>(v: &[T; W], s: &mut [T], x0: usize) {
    if let Some(c) = s.get_mut(x0..) {
        let n = c.len().min(W);
        c[..n].copy_from_slice(&v[..n]);
    }
}

macro_rules! binop {
    ($tr:ident, $f:ident, $op:tt) => {
        impl<const W: usize> $tr for F<W> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, b: Self) -> Self {
                self.zip(b, |x, y| x $op y)
            }
        }
        impl<const W: usize> $tr<f32> for F<W> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, b: f32) -> Self {
                self.map(|x| x $op b)
            }
        }
    };
}
binop!(Add, add, +);
binop!(Sub, sub, -);
binop!(Mul, mul, *);
binop!(Div, div, /);

impl<const W: usize> Neg for F<W> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        self.map(|x| -x)
    }
}

impl<const W: usize> U<W> {
    /// Every lane `v`.
    #[inline(always)]
    pub fn splat(v: u32) -> Self {
        U([v; W])
    }
    /// `self == v` per lane.
    #[inline(always)]
    pub fn eq(self, v: u32) -> M<W> {
        let mut m = M([0; W]);
        for i in 0..W {
            m.0[i] = lane(self.0[i] == v);
        }
        m
    }
    /// `m ? a : b` per lane (bitwise).
    #[inline(always)]
    pub fn select(m: M<W>, a: Self, b: Self) -> Self {
        let mut o = b;
        for i in 0..W {
            o.0[i] = (a.0[i] & m.0[i]) | (b.0[i] & !m.0[i]);
        }
        o
    }
    /// The smallest lane value among the lanes of `m` (`u32::MAX` if none).
    #[inline(always)]
    pub fn min_where(self, m: M<W>) -> u32 {
        let mut r = u32::MAX;
        for i in 0..W {
            let v = self.0[i] | !m.0[i];
            r = r.min(v);
        }
        r
    }
    /// The largest lane value among the lanes of `m` (0 if none).
    #[inline(always)]
    pub fn max_where(self, m: M<W>) -> u32 {
        let mut r = 0;
        for i in 0..W {
            let v = self.0[i] & m.0[i];
            r = r.max(v);
        }
        r
    }
    /// Lanes `x0..` of a `u16` slice (past its end: `fill`).
    #[inline(always)]
    pub fn load_u16(s: &[u16], x0: usize, fill: u16) -> Self {
        let o: [u16; W] = match s.get(x0..x0 + W) {
            Some(c) => {
                let mut o = [0; W];
                o.copy_from_slice(c);
                o
            }
            None => load_partial(s, x0, fill),
        };
        let mut u = [0u32; W];
        for i in 0..W {
            u[i] = u32::from(o[i]);
        }
        U(u)
    }

    /// Stores the low 16 bits of the lanes to `s[x0..]`, as many as fit.
    #[inline(always)]
    pub fn store_u16(self, s: &mut [u16], x0: usize) {
        let mut o = [0u16; W];
        for i in 0..W {
            o[i] = self.0[i] as u16;
        }
        match s.get_mut(x0..x0 + W) {
            Some(c) => c.copy_from_slice(&o),
            None => store_partial(&o, s, x0),
        }
    }

    /// Stores the lanes to `s[x0..]`, as many as fit.
    #[inline(always)]
    pub fn store(self, s: &mut [u32], x0: usize) {
        match s.get_mut(x0..x0 + W) {
            Some(c) => c.copy_from_slice(&self.0),
            None => store_partial(&self.0, s, x0),
        }
    }

    /// Adds 1 to the lanes of `m`.
    #[inline(always)]
    pub fn count(&mut self, m: M<W>) {
        for i in 0..W {
            self.0[i] = self.0[i].wrapping_sub(m.0[i]);
        }
    }

    /// The sum of the lanes.
    #[inline(always)]
    pub fn sum(self) -> u64 {
        self.0.iter().map(|&v| u64::from(v)).sum()
    }
}

impl<const W: usize> M<W> {
    /// Every lane `v`.
    #[inline(always)]
    pub fn splat(v: bool) -> Self {
        M([lane(v); W])
    }
    /// The first `n` lanes.
    #[inline(always)]
    pub fn first(n: usize) -> Self {
        let mut m = [0; W];
        for (i, l) in m.iter_mut().enumerate() {
            *l = lane(i < n);
        }
        M(m)
    }
    /// Whether lane `i` is set.
    #[inline(always)]
    pub fn get(self, i: usize) -> bool {
        self.0[i] != 0
    }
    /// One bit per lane (lane `i` is bit `i`; `W <= 32`). Compilers build
    /// this with a chain of shuffles, not one `movmsk` / `kmov`: keep it out
    /// of the packet loops (use [`M::any`], and [`U::count`] for tallies).
    #[inline(always)]
    pub fn bits(self) -> u32 {
        let mut b = 0;
        for i in 0..W {
            b |= u32::from((self.0[i] as i32) < 0) << i;
        }
        b
    }
    /// The number of lanes set.
    #[inline(always)]
    pub fn count(self) -> u32 {
        self.bits().count_ones()
    }
    /// Whether any lane is set: an OR of the lanes, which compiles to one
    /// test of the comparison's mask (`kortest`, `vtestps`).
    #[inline(always)]
    pub fn any(self) -> bool {
        let mut r = 0;
        for i in 0..W {
            r |= self.0[i];
        }
        r != 0
    }
    /// Whether every lane is set.
    #[inline(always)]
    pub fn all(self) -> bool {
        let mut r = u32::MAX;
        for i in 0..W {
            r &= self.0[i];
        }
        r != 0
    }
}

impl<const W: usize> BitAnd for M<W> {
    type Output = Self;
    #[inline(always)]
    fn bitand(self, b: Self) -> Self {
        let mut o = self;
        for i in 0..W {
            o.0[i] = self.0[i] & b.0[i];
        }
        o
    }
}
impl<const W: usize> BitOr for M<W> {
    type Output = Self;
    #[inline(always)]
    fn bitor(self, b: Self) -> Self {
        let mut o = self;
        for i in 0..W {
            o.0[i] = self.0[i] | b.0[i];
        }
        o
    }
}
impl<const W: usize> Not for M<W> {
    type Output = Self;
    #[inline(always)]
    fn not(self) -> Self {
        let mut o = self;
        for i in 0..W {
            o.0[i] = !self.0[i];
        }
        o
    }
}

impl<const W: usize> V3<W> {
    /// Every lane `v`.
    #[inline(always)]
    pub fn splat(v: [f32; 3]) -> Self {
        V3 {
            x: F::splat(v[0]),
            y: F::splat(v[1]),
            z: F::splat(v[2]),
        }
    }
    /// The dot product per lane.
    #[inline(always)]
    pub fn dot<const FMA: bool>(self, b: Self) -> F<W> {
        F::fma::<FMA>(self.z, b.z, F::fma::<FMA>(self.y, b.y, self.x * b.x))
    }
    /// `a * s + self` per component.
    #[inline(always)]
    pub fn add_scaled<const FMA: bool>(self, a: Self, s: F<W>) -> Self {
        V3 {
            x: F::fma::<FMA>(a.x, s, self.x),
            y: F::fma::<FMA>(a.y, s, self.y),
            z: F::fma::<FMA>(a.z, s, self.z),
        }
    }
    /// Every component times `s`.
    #[inline(always)]
    pub fn scale(self, s: F<W>) -> Self {
        V3 {
            x: self.x * s,
            y: self.y * s,
            z: self.z * s,
        }
    }
    /// `m ? a : b` per lane.
    #[inline(always)]
    pub fn select(m: M<W>, a: Self, b: Self) -> Self {
        V3 {
            x: F::select(m, a.x, b.x),
            y: F::select(m, a.y, b.y),
            z: F::select(m, a.z, b.z),
        }
    }
    /// Component-wise sum.
    #[inline(always)]
    #[allow(clippy::should_implement_trait)]
    pub fn add(self, b: Self) -> Self {
        V3 {
            x: self.x + b.x,
            y: self.y + b.y,
            z: self.z + b.z,
        }
    }
    /// Component-wise difference.
    #[inline(always)]
    #[allow(clippy::should_implement_trait)]
    pub fn sub(self, b: Self) -> Self {
        V3 {
            x: self.x - b.x,
            y: self.y - b.y,
            z: self.z - b.z,
        }
    }
    /// Negation.
    #[inline(always)]
    #[allow(clippy::should_implement_trait)]
    pub fn neg(self) -> Self {
        V3 {
            x: -self.x,
            y: -self.y,
            z: -self.z,
        }
    }
    /// Each component capped at `c` (NaN kept), as the scalar path
    /// saturates its sums.
    #[inline(always)]
    pub fn cap(self, c: f32) -> Self {
        V3 {
            x: self.x.cap(c),
            y: self.y.cap(c),
            z: self.z.cap(c),
        }
    }
    /// `|x| + |y| + |z|` per lane.
    #[inline(always)]
    pub fn norm1(self) -> F<W> {
        self.x.abs() + self.y.abs() + self.z.abs()
    }
}
