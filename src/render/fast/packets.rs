//! The packets of the hand-written kernels, written once for every
//! instruction set that has one, generic over its lane operations
//! ([`Lanes`]): `avx512.rs` and `avx2.rs` each implement them with their
//! processor's instructions (`V`: floats, `I`: integers, `K`: a mask, in
//! packets of [`W`] lanes), and their row functions run the functions
//! here. Every function here is `#[inline(always)]` and takes the level's
//! token `l`: it becomes part of that level's `geometry_row`,
//! `shade_row` or `colour_row`, which are compiled with the CPU's
//! features (see [`super::vector`]). One block needs `unsafe`: a colour
//! re-shade's loads, whose bounds are checked once per row
//! ([`colour_packet`]).
//!
//! The module documentation of `avx512.rs` explains what the kernels do
//! differently from the generic ones and why.

#![allow(unsafe_code)]
// Lane loops index several arrays by light at once.
#![allow(clippy::needless_range_loop)]

use super::kernel::{self, MISS16, Tally};
use super::lanes::{LaneTables, MAX_LIGHTS, TABLE};
use super::math::{LS_ZERO, Power};
use super::vector::{Lanes, W};
use super::{Ctx, LightGeo, RowCounts, ShapeC};

const MISS: i32 = MISS16 as i32;

/// Whether the kernels of level `L` take the frame: at most
/// [`Lanes::MAX_OBJECTS`] objects (spheres and planes: the fast path takes
/// nothing else; one table lookup covers them) and 8 lights, none casting
/// shadows.
#[must_use]
pub(crate) fn takes<L: Lanes>(fs: &Ctx<'_>) -> bool {
    !fs.generic_only
        && fs.objects.len() <= L::MAX_OBJECTS
        && fs.lights.len() <= MAX_LIGHTS
        && fs.lights.iter().all(|l| !l.shadows)
}

/// Whether a lane of `m` is set.
#[inline(always)]
fn any<L: Lanes>(l: L, m: L::K) -> bool {
    !l.none(m)
}

/// The sRGB encoding of a colour, channel by channel ([`srgb_encode`]):
/// the body of [`Lanes::srgb3`], which each level compiles out of line
/// with its CPU features.
#[inline(always)]
pub(crate) fn srgb3<L: Lanes>(l: L, c: &[L::V; 3]) -> [L::V; 3] {
    [
        srgb_encode(l, c[0]),
        srgb_encode(l, c[1]),
        srgb_encode(l, c[2]),
    ]
}

/// `a` capped at `c`, NaN kept, as `math::cap`.
#[inline(always)]
fn cap<L: Lanes>(l: L, a: L::V, c: f32) -> L::V {
    l.min(l.splat(c), a)
}

/// `1 / sqrt(a)` for a normal, positive, finite `a`: the processor's
/// estimate (14 bits with AVX-512, 12 with AVX2) and one Newton step,
/// `y (3 - a y^2) / 2`, within a few units in the last place of the exact
/// value (a square root and a division, which the generic kernel does, take
/// one unit of the CPU that neither pipelines nor shares: 10-20 cycles a
/// vector each).
#[inline(always)]
fn rsqrt<L: Lanes>(l: L, a: L::V) -> L::V {
    let y = l.rsqrt_estimate(a);
    let e = l.fnma(l.mul(a, y), y, l.splat(3.0));
    l.mul(l.mul(l.splat(0.5), y), e)
}

/// `a / b` for a normal `b` with `a / b` finite (callers make sure): the
/// estimate of `1 / b`, one Newton step, and the quotient corrected once
/// with its remainder (`q + (a - b q) / b`); the result is then the rounded
/// quotient or its neighbour.
#[inline(always)]
fn quotient<L: Lanes>(l: L, a: L::V, b: L::V) -> L::V {
    let y = l.rcp_estimate(b);
    let y = l.fma(y, l.fnma(b, y, l.splat(1.0)), y);
    let q = l.mul(a, y);
    l.fma(l.fnma(b, q, a), y, q)
}

/// Stores `v` to `s` without reading its line first when `s` starts on a
/// multiple of [`Lanes::STREAM_BYTES`] (a streaming store): the factor
/// planes are written far more than the caches hold, and a plain store
/// would first fetch each line from memory only to overwrite all of it.
/// Any other `s`: a plain store. [`geometry_lanes`] ends with a fence
/// ([`Lanes::fence`]), so the row's lines are in memory before another
/// thread is told that the row is done.
#[inline(always)]
fn store_line<L: Lanes>(l: L, v: L::V, s: &mut [f32; W]) {
    if s.as_ptr().align_offset(L::STREAM_BYTES) == 0 {
        // The line is not read or written again before a `fence`:
        // `geometry_lanes` fences before it hands a packet to the generic
        // kernel, and at its end.
        l.stream(v, s);
    } else {
        l.store(v, s);
    }
}

/// Stores hit distances `v` to `s`: streamed ([`store_line`]) when the
/// frame's buffers are more than the last-level cache holds
/// (`fs.stream_hits`), else a plain store, which leaves the line in the
/// cache for the next frame (streamed, every line goes to memory, and the
/// next frame has to fetch it back).
#[inline(always)]
fn store_hit_line<L: Lanes>(l: L, fs: &Ctx<'_>, v: L::V, s: &mut [f32; W]) {
    if fs.stream_hits {
        store_line(l, v, s);
    } else {
        l.store(v, s);
    }
}

/// A 3-vector of lanes, with the level's token (which takes no room).
#[derive(Clone, Copy)]
struct V3<L: Lanes> {
    l: L,
    x: L::V,
    y: L::V,
    z: L::V,
}

/// The first `W` elements of `s[x0..]`, if there are `W`.
#[inline(always)]
fn chunk<T>(s: &[T], x0: usize) -> Option<&[T; W]> {
    s.get(x0..x0 + W)?.try_into().ok()
}

/// The first `W` elements of `s[x0..]`, mutable, if there are `W`.
#[inline(always)]
fn chunk_mut<T>(s: &mut [T], x0: usize) -> Option<&mut [T; W]> {
    s.get_mut(x0..x0 + W)?.try_into().ok()
}

impl<L: Lanes> V3<L> {
    #[inline(always)]
    fn splat(l: L, v: [f32; 3]) -> Self {
        Self {
            l,
            x: l.splat(v[0]),
            y: l.splat(v[1]),
            z: l.splat(v[2]),
        }
    }
    /// `z bz + (y by + x bx)`, fused as `V3::dot`.
    #[inline(always)]
    fn dot(self, b: Self) -> L::V {
        let l = self.l;
        l.fma(self.z, b.z, l.fma(self.y, b.y, l.mul(self.x, b.x)))
    }
    /// `a * s + self`, fused.
    #[inline(always)]
    fn add_scaled(self, a: Self, s: L::V) -> Self {
        let l = self.l;
        Self {
            l,
            x: l.fma(a.x, s, self.x),
            y: l.fma(a.y, s, self.y),
            z: l.fma(a.z, s, self.z),
        }
    }
    #[inline(always)]
    fn scale(self, s: L::V) -> Self {
        let l = self.l;
        Self {
            l,
            x: l.mul(self.x, s),
            y: l.mul(self.y, s),
            z: l.mul(self.z, s),
        }
    }
    #[inline(always)]
    fn sub(self, b: Self) -> Self {
        let l = self.l;
        Self {
            l,
            x: l.sub(self.x, b.x),
            y: l.sub(self.y, b.y),
            z: l.sub(self.z, b.z),
        }
    }
    #[inline(always)]
    fn neg(self) -> Self {
        let l = self.l;
        Self {
            l,
            x: l.neg(self.x),
            y: l.neg(self.y),
            z: l.neg(self.z),
        }
    }
    #[inline(always)]
    fn select(m: L::K, a: Self, b: Self) -> Self {
        let l = a.l;
        Self {
            l,
            x: l.select(m, a.x, b.x),
            y: l.select(m, a.y, b.y),
            z: l.select(m, a.z, b.z),
        }
    }
}

// `math.rs`, lane by lane the same operations.

const SQRT_HALF_BITS: i32 = 0x3f35_04f3;
const ROUND_MAGIC: f32 = 12_582_912.0;
const ROUND_MAGIC_BITS: i32 = 0x4b40_0000;

/// `math::log2`.
#[inline(always)]
fn log2<L: Lanes>(l: L, x: L::V) -> L::V {
    let b = l.bits(x);
    let e = l.sra23(l.isub(b, l.isplat(SQRT_HALF_BITS)));
    let m = l.float(l.isub(b, l.shl23(e)));
    let t = l.sub(m, l.splat(1.0));
    l.fma(t, log2_poly(l, t), l.itof(e))
}

/// `math::log2_poly` (Estrin's scheme), the same operations.
#[inline(always)]
fn log2_poly<L: Lanes>(l: L, t: L::V) -> L::V {
    let c = super::math::LOG2_P;
    let t2 = l.mul(t, t);
    let t4 = l.mul(t2, t2);
    let p01 = l.fma(l.splat(c[1]), t, l.splat(c[0]));
    let p23 = l.fma(l.splat(c[3]), t, l.splat(c[2]));
    let p45 = l.fma(l.splat(c[5]), t, l.splat(c[4]));
    let p67 = l.fma(l.splat(c[7]), t, l.splat(c[6]));
    let p03 = l.fma(p23, t2, p01);
    let p47 = l.fma(p67, t2, p45);
    l.fma(p47, t4, p03)
}

/// `math::exp2_poly` (Estrin's scheme), the same operations.
#[inline(always)]
fn exp2_poly<L: Lanes>(l: L, f: L::V) -> L::V {
    let c = super::math::EXP2_Q;
    let f2 = l.mul(f, f);
    let q01 = l.fma(l.splat(c[1]), f, l.splat(c[0]));
    let q23 = l.fma(l.splat(c[3]), f, l.splat(c[2]));
    let q24 = l.fma(l.splat(c[4]), f2, q23);
    l.fma(q24, f2, q01)
}

/// `math::exp2`.
#[inline(always)]
fn exp2<L: Lanes>(l: L, y: L::V) -> L::V {
    let yc = l.select(
        l.ge(y, l.splat(-126.0)),
        l.min(y, l.splat(0.0)),
        l.splat(-127.0),
    );
    let r = l.add(yc, l.splat(ROUND_MAGIC));
    let k = l.sub(r, l.splat(ROUND_MAGIC));
    let f = l.sub(yc, k);
    let p = l.fma(f, exp2_poly(l, f), l.splat(1.0));
    let ki = l.isub(l.bits(r), l.isplat(ROUND_MAGIC_BITS));
    let e = l.imax(l.iadd(ki, l.isplat(127)), l.isplat(0));
    l.mul(p, l.float(l.shl23(e)))
}

/// `math::spec_log`.
#[inline(always)]
fn spec_log<L: Lanes>(l: L, s: L::V) -> L::V {
    let zero = l.select(
        l.ge(s, l.splat(f32::MIN_POSITIVE)),
        l.splat(0.0),
        l.splat(LS_ZERO),
    );
    l.add(
        log2(l, l.min(l.max(s, l.splat(f32::MIN_POSITIVE)), l.splat(1.0))),
        zero,
    )
}

/// `base^n` per lane: the operations of `math::Power::apply`, in its
/// order (each lane the generic kernel's number, bit for bit).
#[inline(always)]
fn power<L: Lanes>(l: L, p: Power, base: L::V) -> L::V {
    match p {
        Power::Squares { n, min_base } => {
            let m = l.splat(min_base);
            let c = super::math::squares(l.max(base, m), n, |a, b| l.mul(a, b));
            l.select(l.ge(base, m), c, l.splat(0.0))
        }
        Power::Exp { n } => exp2(l, l.mul(spec_log(l, base), l.splat(n))),
    }
}

/// `math::srgb_encode`: the blend there is exact, so a select gives the
/// same value.
#[inline(always)]
fn srgb_encode<L: Lanes>(l: L, v: L::V) -> L::V {
    let v = l.min(l.max(v, l.splat(0.0)), l.splat(1.0));
    let lin = l.mul(l.splat(12.92), v);
    let g = exp2(
        l,
        l.mul(log2(l, l.max(v, l.splat(0.003))), l.splat(1.0 / 2.4)),
    );
    let gam = l.fma(l.splat(1.055), g, l.splat(-0.055));
    let lin_side = l.le(v, l.splat(0.003_130_8));
    let a = l.select(lin_side, l.splat(1.0), l.splat(0.0));
    let b = l.select(lin_side, l.splat(0.0), l.splat(1.0));
    l.fma(lin, a, l.mul(gam, b))
}

/// One display byte per lane from an encoded value `e` in `[0, 1]`:
/// `trunc(e * 255 + 0.5)` (the conversion truncates, as the generic
/// kernel's bit trick does).
#[inline(always)]
fn byte<L: Lanes>(l: L, e: L::V) -> L::I {
    l.ftoi(l.add(l.mul(e, l.splat(255.0)), l.splat(0.5)))
}

/// The RGBA words of a packet (background where `!hit`).
#[inline(always)]
fn rgba_words<L: Lanes>(l: L, fs: &Ctx<'_>, c: V3<L>, hit: L::K) -> L::I {
    let e = if fs.srgb {
        // (A copy made here: with the address of `c` itself taken, the
        // compiler stored every packet's colour for this rare branch, nine
        // instructions a packet.)
        let [x, y, z] = l.srgb3(&[c.x, c.y, c.z]);
        V3 { l, x, y, z }
    } else {
        // Capped at 1 only (NaN kept: `min(1, NaN)` is NaN): below 0 (and
        // NaN, whose conversion is `i32::MIN`), `byte` is 0 or negative,
        // which the packing saturates to 0, the byte of the clamped value.
        let one = l.splat(1.0);
        V3 {
            l,
            x: l.min(one, c.x),
            y: l.min(one, c.y),
            z: l.min(one, c.z),
        }
    };
    let px = l.pack_rgba(byte(l, e.x), byte(l, e.y), byte(l, e.z));
    l.iselect(hit, px, l.isplat(fs.background_rgba as i32))
}

/// The materials of a row, one table per coefficient (an entry per lane),
/// indexed by object id, in vector registers (loaded from the frame's
/// [`LaneTables`], which also give the numbers themselves).
struct Tables<'a, L: Lanes> {
    l: L,
    amb: [L::V; 3],
    kd: [[L::V; 3]; MAX_LIGHTS],
    ks: [[L::V; 3]; MAX_LIGHTS],
    nums: &'a LaneTables,
}

impl<'a, L: Lanes> Tables<'a, L> {
    #[inline(always)]
    fn new(l: L, fs: &'a Ctx<'_>) -> Self {
        let t = &fs.lanes;
        let mut kd = [[l.splat(0.0); 3]; MAX_LIGHTS];
        let mut ks = kd;
        for li in 0..MAX_LIGHTS {
            kd[li] = load3(l, &t.kd[li]);
            ks[li] = load3(l, &t.ks[li]);
        }
        Self {
            l,
            amb: load3(l, &t.amb),
            kd,
            ks,
            nums: t,
        }
    }
}

/// The entries of each of three tables that one lookup covers (8 with
/// AVX2, 16 with AVX-512).
#[inline(always)]
fn load3<L: Lanes>(l: L, c: &[[f32; TABLE]; 3]) -> [L::V; 3] {
    [
        l.load_table(&c[0]),
        l.load_table(&c[1]),
        l.load_table(&c[2]),
    ]
}

/// Lane `i` of each component is entry `ids[i]` of its table (the kernel
/// takes no frame with more objects than a lookup covers).
#[inline(always)]
fn lookup3<L: Lanes>(l: L, table: &[L::V; 3], ids: L::I) -> V3<L> {
    V3 {
        l,
        x: l.lookup(table[0], ids),
        y: l.lookup(table[1], ids),
        z: l.lookup(table[2], ids),
    }
}

/// Every lane of each component is entry `k` of its table.
#[inline(always)]
fn splat3<L: Lanes>(l: L, numbers: &[[f32; TABLE]; 3], k: usize) -> V3<L> {
    V3 {
        l,
        x: l.splat(numbers[0][k]),
        y: l.splat(numbers[1][k]),
        z: l.splat(numbers[2][k]),
    }
}

/// What a row's packets counted (the generic kernel's packets count in
/// their own tally).
#[derive(Default)]
struct Counts {
    /// (A `u32`, unlike the others: four counts of one type, added in a
    /// row per packet, the compiler packed into one vector register, which
    /// took more instructions to build than it saved: 0.5 % of a 1080p
    /// frame's, counted with callgrind. A row has far fewer pixels than
    /// `u32::MAX`.)
    hits: u32,
    diffuse: u64,
    specular: u64,
    non_finite: u64,
}

/// One light's factors for a packet, as the cache keeps them.
#[derive(Clone, Copy)]
struct Factors<L: Lanes> {
    dw: L::V,
    /// The specular base in `[0, 1]` (0 without a highlight).
    base: L::V,
    wt: L::V,
}

/// The object of every hit lane, if one object is: that of the first hit
/// lane, if it is every hit lane's. A packet of one object (most) then
/// broadcasts its coefficients instead of looking them up.
#[inline(always)]
fn single_object<L: Lanes>(l: L, fs: &Ctx<'_>, ids: L::I, hit: L::K) -> Option<usize> {
    let mut single = None;
    for k in 0..fs.objects.len().min(W) {
        let mk = l.ieq(ids, l.isplat(k as i32)) & hit;
        if any(l, mk) {
            if l.same(mk, hit) {
                single = Some(k);
            }
            break;
        }
    }
    single
}

/// A coefficient per lane: broadcast for a packet of one object (`single`,
/// see [`single_object`]), else looked up by each lane's object.
#[inline(always)]
fn coef<L: Lanes>(
    l: L,
    single: Option<usize>,
    table: &[L::V; 3],
    numbers: &[[f32; TABLE]; 3],
    ids: L::I,
) -> V3<L> {
    match single {
        Some(k) => splat3(l, numbers, k),
        None => lookup3(l, table, ids),
    }
}

/// The colour of a packet, summed light by light.
struct Shade<L: Lanes> {
    acc: V3<L>,
    /// The lanes whose object has a specular term.
    shiny: L::K,
    /// The object of every hit lane, when the packet shows one.
    single: Option<usize>,
}

impl<L: Lanes> Shade<L> {
    /// `only`: the one object that the packet's rays can reach, if there
    /// is one (see [`packet`]): then every hit lane shows it.
    #[inline(always)]
    fn new(fs: &Ctx<'_>, tb: &Tables<L>, ids: L::I, hit: L::K, only: Option<usize>) -> Self {
        let l = tb.l;
        // Else the object of the first hit lane, if it is every hit lane's.
        // (Written out here in earlier builds, where calling
        // `single_object` cost 0.7 % of a full frame's instructions; now
        // the same count, and 0.5 % fewer in a re-shade.)
        let single = match only {
            Some(k) => Some(k),
            None => single_object(l, fs, ids, hit),
        };
        if let Some(k) = single {
            return Self {
                acc: splat3(l, &tb.nums.amb, k),
                shiny: if tb.nums.shiny & (1 << k) != 0 {
                    hit
                } else {
                    l.no_lanes()
                },
                single,
            };
        }
        let mut shiny = l.no_lanes();
        let mut rest = tb.nums.shiny;
        while rest != 0 {
            let k = rest.trailing_zeros();
            shiny |= l.ieq(ids, l.isplat(k as i32));
            rest &= rest - 1;
        }
        Self {
            acc: lookup3(l, &tb.amb, ids),
            shiny: shiny & hit,
            single,
        }
    }

    /// A coefficient per lane ([`coef`]).
    #[inline(always)]
    fn coef(&self, table: &[L::V; 3], numbers: &[[f32; TABLE]; 3], ids: L::I) -> V3<L> {
        coef(self.acc.l, self.single, table, numbers, ids)
    }

    /// Adds light `li`'s terms, in the order of the generic kernel's
    /// `shade_lanes`, and counts them; the light's specular power
    /// (`wt * base^n`, what the term multiplies `ks Is Cs` by) if the
    /// specular term was added, `None` if it adds exactly 0 here.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn add(
        &mut self,
        fs: &Ctx<'_>,
        tb: &Tables<L>,
        li: usize,
        lt: &super::LightC,
        f: Factors<L>,
        ids: L::I,
        hit: L::K,
        counts: &mut Counts,
    ) -> Option<L::V> {
        let l = tb.l;
        if lt.plane_dw.is_some() && fs.diffuse {
            self.diffuse(tb, li, f.dw, (ids, hit), tb.nums.kd_finite[li], counts);
        }
        let mut power = None;
        if lt.plane_base.is_some() && any(l, self.shiny) {
            let wt = lt.plane_w.is_some().then_some(f.wt);
            let finite = tb.nums.ks_finite[li];
            power = self.specular(tb, li, (f.base, wt), ids, finite, counts);
        }
        if !tb.nums.bounded {
            self.acc = V3 {
                l,
                x: cap(l, self.acc.x, f32::MAX),
                y: cap(l, self.acc.y, f32::MAX),
                z: cap(l, self.acc.z, f32::MAX),
            };
        }
        power
    }

    /// Adds light `li`'s diffuse term (factor `dw`) and counts it. A term
    /// whose factor is 0 in every hit lane (an unlit packet) adds exactly 0:
    /// skipped when the light's coefficients are `finite`. (With the
    /// specular one below, a fifth of the frame's work on the default
    /// scene.)
    #[inline(always)]
    fn diffuse(
        &mut self,
        tb: &Tables<L>,
        li: usize,
        dw: L::V,
        (ids, hit): (L::I, L::K),
        finite: bool,
        counts: &mut Counts,
    ) {
        let l = tb.l;
        // The lanes the term lights. (A factor is never negative or NaN:
        // `light_factors` makes it `min(N.L, 1)` times a positive weight
        // where `N.L > 0`, and 0 elsewhere; so "not 0" is "above 0", and
        // the one mask serves the test and the count.)
        let lit = hit & l.gt(dw, l.splat(0.0));
        if finite && l.none(lit) {
            return;
        }
        let kd = self.coef(&tb.kd[li], &tb.nums.kd[li], ids);
        self.acc = self.acc.add_scaled(kd, dw);
        counts.diffuse += l.pop(lit);
    }

    /// Adds light `li`'s specular term and counts it: `base` is the
    /// specular base, `wt` the light's weight if it keeps one (a weight of
    /// 1 otherwise). Skipped, as [`Shade::diffuse`], when no shiny lane has
    /// a highlight and the coefficients are `finite`; the power it added
    /// otherwise.
    #[inline(always)]
    fn specular(
        &mut self,
        tb: &Tables<L>,
        li: usize,
        (base, wt): (L::V, Option<L::V>),
        ids: L::I,
        finite: bool,
        counts: &mut Counts,
    ) -> Option<L::V> {
        let l = tb.l;
        // (A denormal base's power is 0, as the generic kernel counts it.)
        let mut lit = l.ge(base, l.splat(f32::MIN_POSITIVE));
        if finite && l.none(self.shiny & lit) {
            return None;
        }
        let ks = self.coef(&tb.ks[li], &tb.nums.ks[li], ids);
        let w = match wt {
            Some(w) => {
                lit &= l.gt(w, l.splat(0.0));
                w
            }
            None => l.splat(1.0),
        };
        let sp = l.mul(self.power(tb, base, ids), w);
        self.acc = self.acc.add_scaled(ks, sp);
        counts.specular += l.pop(self.shiny & lit);
        Some(sp)
    }

    /// `base^n` in the shiny lanes, each with its object's exponent (0 in
    /// the others, whose coefficient is 0).
    #[inline(always)]
    fn power(&self, tb: &Tables<L>, base: L::V, ids: L::I) -> L::V {
        let l = tb.l;
        if let Some(&p) = self.single.and_then(|k| tb.nums.pow.get(k)) {
            return power(l, p, base);
        }
        // Several objects (a silhouette): each shiny one's lanes.
        let mut out = l.splat(0.0);
        let mut rest = tb.nums.shiny;
        while rest != 0 {
            let k = rest.trailing_zeros() as usize;
            rest &= rest - 1;
            let mk = l.ieq(ids, l.isplat(k as i32)) & self.shiny;
            if let (true, Some(&p)) = (any(l, mk), tb.nums.pow.get(k)) {
                out = l.select(mk, power(l, p, base), out);
            }
        }
        out
    }

    /// The packet's RGBA words; non-finite lanes counted.
    #[inline(always)]
    fn finish(self, fs: &Ctx<'_>, tb: &Tables<L>, hit: L::K, counts: &mut Counts) -> L::I {
        let l = tb.l;
        // (The lanes without a hit get the background in `rgba_words`.)
        let c = self.acc;
        if !tb.nums.finite {
            let m = l.splat(f32::MAX);
            let fin = l.le(c.x, m) & l.le(c.y, m) & l.le(c.z, m);
            counts.non_finite += l.pop(hit & !fin);
        }
        rgba_words(l, fs, c, hit)
    }
}

/// The camera ray directions of packet `x0` in a row whose rays are
/// `base + px right` (`base = forward + py up`, the row's: see
/// [`row_base`]): one fused multiply-add per component, where the generic
/// kernel's `ray_dirs` (bit for bit the scalar path's rays) sums
/// `(forward + px right) + py up` in four operations. The two differ by
/// rounding (an ulp or so of a component, as their normalizations do), and
/// a lane whose hit that could change (near a silhouette, or two surfaces
/// within rounding) is unsure and handed to the generic kernel anyway; the
/// row base took 1.4 % off a 1080p frame's instructions (callgrind), with
/// the same image.
#[inline(always)]
fn ray_dirs<L: Lanes>(l: L, fs: &Ctx<'_>, base: [f32; 3], px: &[f32; W]) -> V3<L> {
    let c = &fs.cam;
    let px = l.load(px);
    let d = V3::splat(l, base).add_scaled(V3::splat(l, c.right), px);
    let len2 = l.add(l.add(l.mul(d.x, d.x), l.mul(d.y, d.y)), l.mul(d.z, d.z));
    d.scale(rsqrt(l, len2))
}

/// `forward + py up`, the unnormalized direction of row `py`'s ray at the
/// image plane's `x = 0`.
#[inline(always)]
fn row_base(fs: &Ctx<'_>, py: f32) -> [f32; 3] {
    let c = &fs.cam;
    std::array::from_fn(|i| c.forward[i] + c.up[i] * py)
}

/// The closest hit of the rays `d` among the objects `meets` (bit `k`:
/// object `k`): object ids (MISS for none), `t` (0 for none), or `None`
/// when a lane is unsure (the generic kernel decides).
#[inline(always)]
fn primary<L: Lanes>(l: L, fs: &Ctx<'_>, d: V3<L>, meets: u32) -> Option<(L::I, L::V)> {
    let zero = l.splat(0.0);
    let one = l.splat(1.0);
    let mut tbest = l.splat(f32::INFINITY);
    let mut obj = l.isplat(MISS);
    let mut unsure = l.no_lanes();
    // The objects whose row interval the packet meets (see `Reach`): no
    // ray of the packet reaches the others.
    let mut rest = meets;
    while rest != 0 {
        let k = rest.trailing_zeros() as usize;
        // The first object met: every `tbest` is still infinite, so no
        // lane is within rounding of an earlier hit.
        let first = rest == meets;
        rest &= rest - 1;
        let Some(o) = fs.objects.get(k) else {
            break;
        };
        let kk = l.isplat(k as i32);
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
                let axis = V3::splat(l, [cone[0], cone[1], cone[2]]);
                if l.all(l.lt(axis.dot(d), l.splat(cone[3]))) {
                    continue;
                }
                let f = V3::splat(l, f);
                let b = f.dot(d);
                let lv = f.add_scaled(d, l.neg(b));
                let disc = l.sub(l.splat(r2), lv.dot(lv));
                unsure |= l.lt(l.abs(disc), l.splat(eps));
                let m = l.ge(disc, zero);
                if l.none(m) {
                    continue;
                }
                let sq = l.sqrt(l.max(disc, zero));
                let q = l.sub(l.neg(b), l.copysign(sq, b));
                let qnz = l.ne(q, zero);
                let t0 = quotient(l, l.splat(cc), l.select(qnz, q, one));
                let tn = l.min(t0, q);
                let tf = l.max(t0, q);
                let t = l.select(l.gt(tn, zero), tn, tf);
                let cand = m & qnz & l.gt(t, zero);
                if !first {
                    unsure |=
                        cand & l.le(l.abs(l.sub(t, tbest)), l.mul(t, l.splat(1.0 / 65_536.0)));
                }
                let hit = cand & l.lt(t, tbest);
                tbest = l.select(hit, t, tbest);
                obj = l.iselect(hit, kk, obj);
            }
            ShapeC::Plane { n, num, .. } => {
                let den = V3::splat(l, n).dot(d);
                let dnz = l.ne(den, zero);
                // The exact division: a grazing ray's `den` can be tiny (below
                // 3e-39), where the estimate of `1 / den` would overflow.
                let t = l.div(l.splat(num), l.select(dnz, den, one));
                let cand = dnz & l.gt(t, zero);
                if !first {
                    unsure |=
                        cand & l.le(l.abs(l.sub(t, tbest)), l.mul(t, l.splat(1.0 / 65_536.0)));
                }
                let hit = cand & l.lt(t, tbest);
                tbest = l.select(hit, t, tbest);
                obj = l.iselect(hit, kk, obj);
            }
        }
    }
    if any(l, unsure) {
        return None;
    }
    let miss = l.ieq(obj, l.isplat(MISS));
    Some((obj, l.select(miss, zero, tbest)))
}

/// S, N (facing the viewer), the ray `d` (V is `-d`) and |N.V| of the hit
/// lanes: the generic kernel's `surface`.
///
/// Why `d` and not V: V's products are `d`'s negated, exactly (rounding is
/// symmetric), so each formula takes `d` with its sign folded in (`N.V =
/// -N.d`, `L.V = -L.d`, `L + V = L - d`), bit for bit the same numbers.
/// Kept as V, its six registers were negated (and stored: there are not
/// registers enough to keep it) for every packet: 0.4 % more of a 1080p
/// frame's instructions (callgrind).
struct Surface<L: Lanes> {
    s: V3<L>,
    n: V3<L>,
    d: V3<L>,
    nv: L::V,
}

/// S and N of object `o` for the rays `d` at `t` (`s0 = eye + t d`), as
/// the generic kernel's `surface`: S put back on the sphere along its
/// normal, or projected onto the plane.
#[inline(always)]
fn object_surface<L: Lanes>(l: L, o: &super::ObjC, d: V3<L>, t: L::V, s0: V3<L>) -> (V3<L>, V3<L>) {
    match o.shape {
        ShapeC::Sphere { c, f, r, .. } => {
            let radial = V3::splat(l, f).add_scaled(d, t);
            let rr = l.max(radial.dot(radial), l.splat(f32::MIN_POSITIVE));
            let nk = radial.scale(rsqrt(l, rr));
            (V3::splat(l, c).add_scaled(nk, l.splat(r)), nk)
        }
        ShapeC::Plane { n: pn, d: pd, .. } => {
            let pn = V3::splat(l, pn);
            let res = l.add(pn.dot(s0), l.splat(pd));
            (s0.add_scaled(pn, l.neg(res)), pn)
        }
    }
}

/// `single`: the object of every hit lane, if one is (see
/// [`single_object`]): its surface alone, without a select per object.
#[inline(always)]
fn surface<L: Lanes>(
    l: L,
    fs: &Ctx<'_>,
    d: V3<L>,
    t: L::V,
    ids: L::I,
    hit: L::K,
    single: Option<usize>,
) -> Surface<L> {
    let s0 = V3::splat(l, fs.cam.eye).add_scaled(d, t);
    let (s, n) = match single.and_then(|k| fs.objects.get(k)) {
        Some(o) => object_surface(l, o, d, t, s0),
        None => {
            let mut s = s0;
            let mut n = V3::splat(l, [0.0; 3]);
            for (k, o) in fs.objects.iter().enumerate() {
                let mk = l.ieq(ids, l.isplat(k as i32)) & hit;
                if l.none(mk) {
                    continue;
                }
                let (sk, nk) = object_surface(l, o, d, t, s0);
                s = V3::select(mk, sk, s);
                n = V3::select(mk, nk, n);
            }
            (s, n)
        }
    };
    // N.V = -(N.d), exactly: flipped where N.d > 0, |N.V| = |N.d|.
    let nd = n.dot(d);
    let flip = l.gt(nd, l.splat(0.0));
    // Every lane seen from the side its normal points to (most packets):
    // nothing to flip.
    let n = if l.none(flip) {
        n
    } else {
        V3::select(flip, n.neg(), n)
    };
    Surface {
        s,
        n,
        d,
        nv: l.abs(nd),
    }
}

/// Light `lt`'s factors at the hit lanes (no shadows here), or `None` when
/// a lane's point light is extremely near or far (the generic kernel's
/// careful path).
#[inline(always)]
fn light_factors<L: Lanes>(
    l: L,
    fs: &Ctx<'_>,
    lt: &super::LightC,
    sf: &Surface<L>,
    hit: L::K,
) -> Option<Factors<L>> {
    let zero = l.splat(0.0);
    let one = l.splat(1.0);
    // (`ld`: the unit vector L; `l` is the level's token.)
    let (ld, dist) = match lt.geo {
        LightGeo::Directional { l: dir } => (V3::splat(l, dir), l.splat(f32::INFINITY)),
        LightGeo::Point { p } => {
            let to = V3::splat(l, p).sub(sf.s);
            let d2 = to.dot(to);
            let ok = l.ge(d2, l.splat(1e-30)) & l.le(d2, l.splat(1e30));
            if any(l, hit & !ok) {
                return None;
            }
            // (A lane outside `ok` has no hit: whatever its `inv`, the
            // masks by `hit` below give its factors 0, as the generic
            // kernel's.)
            let inv = rsqrt(l, d2);
            (to.scale(inv), l.mul(d2, inv))
        }
    };
    let nl = sf.n.dot(ld);
    let lit = l.gt(nl, zero) & hit;
    let wt = match lt.att {
        Some([kc, kl, kq]) => {
            let den = l.fma(
                l.mul(l.splat(kq), dist),
                dist,
                l.fma(l.splat(kl), dist, l.splat(kc)),
            );
            let fin = l.le(den, l.splat(f32::MAX));
            l.select(fin, l.div(one, l.max(den, l.splat(1e-6))), zero)
        }
        None => one,
    };
    let dw = l.select(lit, l.mul(l.min(nl, one), wt), zero);
    let mut f = Factors {
        dw,
        base: l.splat(0.0),
        wt: one,
    };
    if lt.plane_base.is_some() {
        let base = if fs.blinn {
            // L + V.
            let h = ld.sub(sf.d);
            let h2 = h.dot(h);
            let ok = l.gt(h2, l.splat(1e-30));
            let nh = l.mul(sf.n.dot(h), rsqrt(l, l.select(ok, h2, one)));
            l.select(ok, nh, zero)
        } else {
            // R.V = 2 (N.L) (N.V) - L.V, with -L.V = L.d.
            l.fma(l.add(nl, nl), sf.nv, ld.dot(sf.d))
        };
        let s = l.min(l.max(base, zero), one);
        // The generic kernel's `lit & (s > 0) & (wt > 0)`, the same lanes'
        // `s`: a lane with `s = 0` gives 0 either way (`s` is never NaN:
        // `max` gives 0 for it), and without attenuation `wt` is 1.
        let valid = if lt.att.is_some() {
            lit & l.gt(wt, zero)
        } else {
            lit
        };
        f.base = l.select(valid, s, zero);
        if lt.plane_w.is_some() {
            f.wt = l.select(lit, wt, zero);
        }
    }
    Some(f)
}

/// Stores light factors into their planes of the row.
#[inline(always)]
fn store_factors<L: Lanes>(l: L, f: Factors<L>, planes: &mut [Option<&mut [f32]>; 3], x0: usize) {
    for (plane, v) in planes.iter_mut().zip([f.dw, f.base, f.wt]) {
        if let Some(c) = plane.as_deref_mut().and_then(|s| chunk_mut(s, x0)) {
            store_line(l, v, c);
        }
    }
}

/// [`LightRows`], mutable: the factor planes of a row, per light, split
/// off the row buffer once per chunk. Found per packet, storing the factors
/// was 7 % of a full frame's instructions; split once, the frame runs 3.4 %
/// fewer (counted with callgrind).
struct LightRowsMut<'a> {
    planes: [[Option<&'a mut [f32]>; 3]; MAX_LIGHTS],
    /// Whether any plane is kept (none in a frame without the re-shade
    /// cache, whose packets then skip the stores' checks: 1.5 % of that
    /// frame's instructions).
    kept: bool,
}

impl<'a> LightRowsMut<'a> {
    #[inline(always)]
    fn new(fs: &Ctx<'_>, fb: &'a mut [f32]) -> Self {
        if fb.is_empty() {
            // No plane kept (a frame without the re-shade cache): nothing
            // to split, per chunk (building the empty table the long way
            // was 2 % of such a 1080p frame's instructions, callgrind).
            return Self {
                planes: Default::default(),
                kept: false,
            };
        }
        let mut all: [Option<&'a mut [f32]>; 3 * MAX_LIGHTS] = Default::default();
        for (slot, plane) in all.iter_mut().zip(fb.chunks_exact_mut(fs.cam.w.max(1))) {
            *slot = Some(plane);
        }
        let mut take = |p: Option<usize>| p.and_then(|p| all.get_mut(p)?.take());
        let mut rows: [[Option<&'a mut [f32]>; 3]; MAX_LIGHTS] = Default::default();
        for (r, lt) in rows.iter_mut().zip(&fs.lights) {
            *r = [take(lt.plane_dw), take(lt.plane_base), take(lt.plane_w)];
        }
        let kept = rows.iter().flatten().any(Option::is_some);
        Self { planes: rows, kept }
    }
}

/// The primary, lighting and (with `rgba`) shade passes of row `y`, as
/// [`kernel::geometry_row`] computes them: the body of each level's
/// `geometry_row` (made by `vector::simd_level!`), which is compiled with
/// the CPU features.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn geometry_lanes<L: Lanes>(
    l: L,
    fs: &Ctx<'_>,
    y: usize,
    recast: bool,
    obj_row: &mut [u16],
    t_row: &mut [f32],
    fb: &mut [f32],
    mut rgba: Option<&mut [u32]>,
    dirs: &mut Chunk,
) -> RowCounts {
    let w = fs.cam.w;
    let tb = Tables::new(l, fs);
    let mut counts = Counts::default();
    let mut generic = Tally::<W>::default();
    let c = &fs.cam;
    let sy = y as f32 + 0.5;
    let py = (1.0 - 2.0 * sy / c.height) * c.half_h;
    // Which objects each packet's rays can reach (only for new hits).
    let reach = recast.then(|| super::Reach::of_row(fs, py));
    let base = row_base(fs, py);
    // In chunks, in two stages: the rays and closest hits of all the
    // chunk's packets, then their surfaces, lights and shading. Each stage
    // is a shorter chain of dependent operations than a whole packet, and
    // its packets are independent, so the processor overlaps one packet's
    // square roots and divisions with the next packet's work.
    let mut c0 = 0;
    while c0 < w {
        let c1 = (c0 + CHUNK).min(w);
        // The chunk's packets this kernel does, a bit each (packet `p` is
        // bit `p`): set by stage 1, cleared by stage 2 for a packet it
        // hands back; and those of them that show only background.
        let mut done = 0u32;
        let mut sky = 0u32;
        let meets = reach
            .as_ref()
            .map(|r| r.meets_chunk::<{ CHUNK / W }>(c0, W));
        let mut x0 = c0;
        while x0 < c1 {
            let p = (x0 - c0) / W;
            match rays_and_hits(
                l,
                fs,
                // (`p < CHUNK / W`, the words' count, by the loop's bound.)
                (base, x0, meets.as_ref().map(|m| m[p])),
                obj_row,
                t_row,
                dirs,
                x0 - c0,
            ) {
                Rays::Hits => done |= 1 << p,
                Rays::Sky => sky |= 1 << p,
                Rays::Back => {}
            }
            x0 += W;
        }
        // The background packets have no stage 2: their pixels, here.
        if let Some(px) = rgba.as_deref_mut()
            && !fs.keep_background
        {
            let mut rest = sky;
            while rest != 0 {
                let p = rest.trailing_zeros() as usize;
                rest &= rest - 1;
                match chunk_mut(px, c0 + p * W) {
                    Some(c) => l.store_words(l.isplat(fs.background_rgba as i32), c),
                    None => sky &= !(1 << p),
                }
            }
        }
        let mut rows = LightRowsMut::new(fs, fb);
        let mut todo = done;
        done |= sky;
        while todo != 0 {
            let p = todo.trailing_zeros() as usize;
            todo &= todo - 1;
            let x0 = c0 + p * W;
            // (`p < CHUNK / W`, as above.)
            let only = meets.as_ref().and_then(|m| one_object(m[p]));
            let at = (x0, load_dirs(l, dirs, x0 - c0), only);
            if !packet(
                fs,
                &tb,
                at,
                obj_row,
                &mut rows,
                rgba.as_deref_mut(),
                &mut counts,
            ) {
                done &= !(1 << p);
            }
        }
        // The packets handed back, done by the generic kernel (which needs
        // the whole row buffer, so they wait until the planes' rows are
        // given back). Usually none.
        let packets = (c1 - c0).div_ceil(W);
        let mut back = !done & (u32::MAX >> (32 - packets));
        if back != 0 {
            // The generic kernel reads and rewrites these packets' lines,
            // which may have been streamed (it streams nothing itself):
            // one fence before them.
            l.fence();
        }
        while back != 0 {
            let x0 = c0 + back.trailing_zeros() as usize * W;
            back &= back - 1;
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
        c0 = c1;
    }
    // The streaming stores are weakly ordered: the fence puts them before
    // whatever tells another thread (the shade pass) that the row is done.
    l.fence();
    merge(fs, counts, generic)
}

/// The object of `meets` (a packet's reach, see [`super::Reach`]) if it
/// holds exactly one: the packet's hits are all of it (`primary` looks for
/// no other), so the packet needs no search for its single object (most
/// packets of a floor: 1.2 % of a 1080p frame's instructions, callgrind).
#[inline(always)]
fn one_object(meets: u32) -> Option<usize> {
    meets
        .is_power_of_two()
        .then_some(meets.trailing_zeros() as usize)
}

/// Pixels per chunk of [`geometry_lanes`]'s stages (its ray directions stay
/// in the first-level cache).
const CHUNK: usize = super::RAY_CHUNK;
// A chunk's packets are the bits of a `u32` (and a chunk has at least one).
const _: () = assert!(CHUNK / W <= 32 && CHUNK >= W);

/// A chunk's rays between the stages of [`geometry_lanes`]: their
/// directions (x, y, z) and distances `t`, in the first-level cache (the
/// thread's [`RowScratch`]: what stage 2 uses of it, stage 1 wrote for
/// the same chunk; a packet without a hit loads the directions that an
/// earlier row left and uses none of them).
type Chunk = [[f32; CHUNK]; 4];

/// What stage 1 of [`geometry_lanes`] leaves for a packet.
enum Rays {
    /// The generic kernel does the packet (an unsure lane, the row's end).
    Back,
    /// Rays and hits for stage 2.
    Hits,
    /// No object: background, written by stage 1 (stage 2 loaded the
    /// sky's rays only to find no hit: 1.2 % of a 1080p frame's
    /// instructions, callgrind).
    Sky,
}

/// Stage 1 of [`geometry_lanes`] for packet `x0`: the camera rays (kept in
/// `dirs` at `at`) and, with `meets` (a new frame's hits: the objects that
/// the packet's rays may reach, from the row's [`super::Reach`]), the
/// closest hits, stored in the row. A packet that shows no object (all
/// background: outside every object's reach, or, in a frame from cached
/// hits, all misses) computes no rays: [`Rays::Sky`].
#[inline(always)]
fn rays_and_hits<L: Lanes>(
    l: L,
    fs: &Ctx<'_>,
    (base, x0, meets): ([f32; 3], usize, Option<u32>),
    obj_row: &mut [u16],
    t_row: &mut [f32],
    dirs: &mut Chunk,
    at: usize,
) -> Rays {
    let Some(px) = chunk(&fs.px, x0) else {
        return Rays::Back;
    };
    let recast = meets.is_some();
    let meets = meets.unwrap_or(u32::MAX);
    if meets == 0 {
        // Background: the hits' row, no rays.
        return match (chunk_mut(obj_row, x0), chunk_mut(t_row, x0)) {
            (Some(o), Some(tr)) => {
                l.store_ids(l.isplat(MISS), o);
                store_hit_line(l, fs, l.splat(0.0), tr);
                Rays::Sky
            }
            _ => Rays::Back,
        };
    }
    if !recast
        && let Some(o) = chunk(obj_row, x0)
        && l.none(l.ine(l.load_ids(o), l.isplat(MISS)))
    {
        // Cached misses.
        return Rays::Sky;
    }
    let d = ray_dirs(l, fs, base, px);
    let [dx, dy, dz, dt] = dirs;
    let (Some(x), Some(y), Some(z), Some(tc)) = (
        chunk_mut(dx, at),
        chunk_mut(dy, at),
        chunk_mut(dz, at),
        chunk_mut(dt, at),
    ) else {
        return Rays::Back;
    };
    l.store(d.x, x);
    l.store(d.y, y);
    l.store(d.z, z);
    if !recast {
        // The distances of the cached hits, for the second stage.
        return match (chunk(obj_row, x0), chunk(t_row, x0)) {
            (Some(_), Some(tr)) => {
                l.store(l.load(tr), tc);
                Rays::Hits
            }
            _ => Rays::Back,
        };
    }
    let Some(hits) = primary(l, fs, d, meets) else {
        return Rays::Back;
    };
    if store_hits(l, fs, hits, tc, (obj_row, t_row), x0) {
        Rays::Hits
    } else {
        Rays::Back
    }
}

/// Stores packet `x0`'s closest hits (ids and `t`): `t` into the chunk's
/// distances `tc`, which the second stage reads, and both into the row,
/// whose copy of `t` is for later frames (a light move; see
/// [`store_hit_line`]). False when the row has no such packet.
#[inline(always)]
fn store_hits<L: Lanes>(
    l: L,
    fs: &Ctx<'_>,
    (ids, t): (L::I, L::V),
    tc: &mut [f32; W],
    (obj_row, t_row): (&mut [u16], &mut [f32]),
    x0: usize,
) -> bool {
    match (chunk_mut(obj_row, x0), chunk_mut(t_row, x0)) {
        (Some(o), Some(tr)) => {
            l.store_ids(ids, o);
            l.store(t, tc);
            store_hit_line(l, fs, t, tr);
            true
        }
        _ => false,
    }
}

/// A packet's ray directions and hit distances, from stage 1 for stage 2.
type PacketRays<L> = (V3<L>, <L as Lanes>::V);

/// The ray directions and distances of the packet at `at` of a chunk.
#[inline(always)]
fn load_dirs<L: Lanes>(l: L, dirs: &Chunk, at: usize) -> Option<PacketRays<L>> {
    match (
        chunk(&dirs[0], at),
        chunk(&dirs[1], at),
        chunk(&dirs[2], at),
        chunk(&dirs[3], at),
    ) {
        (Some(x), Some(y), Some(z), Some(t)) => Some((
            V3 {
                l,
                x: l.load(x),
                y: l.load(y),
                z: l.load(z),
            },
            l.load(t),
        )),
        _ => None,
    }
}

/// Stage 2 of [`geometry_lanes`] for packet `x0` with ray directions `d`
/// (and `only`, the one object its rays can reach, if stage 1 knows it:
/// [`one_object`]): surface, lights and (with `rgba`) shading; false (the
/// generic kernel then does the packet) when a lane needs the careful path.
#[inline(always)]
fn packet<L: Lanes>(
    fs: &Ctx<'_>,
    tb: &Tables<L>,
    (x0, dt, only): (usize, Option<PacketRays<L>>, Option<usize>),
    obj_row: &[u16],
    rows: &mut LightRowsMut,
    rgba: Option<&mut [u32]>,
    counts: &mut Counts,
) -> bool {
    let l = tb.l;
    let (Some((d, t)), Some(o)) = (dt, chunk(obj_row, x0)) else {
        return false;
    };
    let ids = l.load_ids(o);
    let hit = l.ine(ids, l.isplat(MISS));
    let mut local = Counts::default();
    let mut words = l.isplat(fs.background_rgba as i32);
    if any(l, hit) {
        let mut sh = Shade::new(fs, tb, ids, hit, only);
        let sf = surface(l, fs, d, t, ids, hit, sh.single);
        for (li, (lt, planes)) in fs.lights.iter().zip(&mut rows.planes).enumerate() {
            // A lane that needs the careful path hands the packet back;
            // the factors stored so far are then stored again, the same.
            let Some(f) = light_factors(l, fs, lt, &sf, hit) else {
                return false;
            };
            if rows.kept {
                store_factors(l, f, planes, x0);
            }
            if rgba.is_some() {
                let _ = sh.add(fs, tb, li, lt, f, ids, hit, &mut local);
            }
        }
        if rgba.is_some() {
            words = sh.finish(fs, tb, hit, &mut local);
        }
    }
    if let Some(rgba) = rgba
        && (any(l, hit) || !fs.keep_background)
    {
        match chunk_mut(rgba, x0) {
            Some(c) => l.store_words(words, c),
            None => return false,
        }
    }
    counts.hits += l.pop32(hit);
    counts.diffuse += local.diffuse;
    counts.specular += local.specular;
    counts.non_finite += local.non_finite;
    true
}

/// The shade pass of row `y` from the cached ids and factors, as
/// [`kernel::shade_row`] computes it (without reflection, refraction or a
/// linear copy: those rows go to the generic kernel): the body of each
/// level's `shade_row`. With `powers` (the row's planes of specular
/// powers, one per light: see [`colour_lanes`]), each light's power is
/// stored there too, 0 where its term adds nothing.
#[inline(always)]
pub(crate) fn shade_lanes<L: Lanes>(
    l: L,
    fs: &Ctx<'_>,
    obj_row: &[u16],
    fb: &[f32],
    rgba: &mut [u32],
    powers: Option<&mut [f32]>,
) -> RowCounts {
    let w = fs.cam.w;
    let tb = Tables::new(l, fs);
    let mut counts = Counts::default();
    let mut generic = Tally::<W>::default();
    let rows = LightRows::new(fs, fb);
    let mut out = PowerRows::new(fs, powers);
    let mut x0 = 0;
    while x0 < w {
        let done = match (chunk(obj_row, x0), chunk_mut(rgba, x0)) {
            (Some(o), Some(px)) => {
                let at = (&rows, x0);
                shade_packet(fs, &tb, l.load_ids(o), at, px, &mut out, &mut counts);
                true
            }
            _ => false,
        };
        if !done {
            // (No powers here: `colour_lanes` hands these packets to the
            // generic kernel too.)
            kernel::shade_one::<W, true>(fs, x0, obj_row, fb, None, rgba, None, &mut generic);
        }
        x0 += W;
    }
    if out.any {
        // The powers may have been streamed: ordered before the row is
        // reported done.
        l.fence();
    }
    let mut c = merge(fs, counts, generic);
    c.evals = 0;
    c
}

/// The rows of the specular powers' planes a re-shade writes, per light
/// (`None` for none).
struct PowerRows<'a> {
    rows: [Option<&'a mut [f32]>; MAX_LIGHTS],
    any: bool,
}

impl<'a> PowerRows<'a> {
    #[inline(always)]
    fn new(fs: &Ctx<'_>, powers: Option<&'a mut [f32]>) -> Self {
        let mut rows: [Option<&'a mut [f32]>; MAX_LIGHTS] = Default::default();
        let mut any = false;
        if let Some(p) = powers {
            for (slot, plane) in rows.iter_mut().zip(p.chunks_exact_mut(fs.cam.w.max(1))) {
                *slot = Some(plane);
                any = true;
            }
        }
        Self { rows, any }
    }

    /// Stores light `li`'s powers of packet `x0` (0 for `None`).
    #[inline(always)]
    fn store<L: Lanes>(&mut self, l: L, li: usize, x0: usize, power: Option<L::V>) {
        if let Some(c) = self
            .rows
            .get_mut(li)
            .and_then(|r| r.as_deref_mut())
            .and_then(|r| chunk_mut(r, x0))
        {
            store_line(l, power.unwrap_or(l.splat(0.0)), c);
        }
    }
}

/// One packet of [`shade_lanes`].
#[inline(always)]
fn shade_packet<L: Lanes>(
    fs: &Ctx<'_>,
    tb: &Tables<L>,
    ids: L::I,
    (rows, x0): (&LightRows, usize),
    px: &mut [u32; W],
    powers: &mut PowerRows,
    counts: &mut Counts,
) {
    let l = tb.l;
    let hit = l.ine(ids, l.isplat(MISS));
    // A partial re-shade: only packets showing an edited object.
    if fs.dirty != 0 && !shows_dirty(l, fs, ids, hit) {
        return;
    }
    counts.hits += l.pop32(hit);
    if l.none(hit) {
        if !fs.keep_background {
            l.store_words(l.isplat(fs.background_rgba as i32), px);
        }
        return;
    }
    let mut sh = Shade::new(fs, tb, ids, hit, None);
    for (li, (lt, planes)) in fs.lights.iter().zip(&rows.0).enumerate() {
        let f = Factors {
            dw: load_plane(l, planes[0], x0, 0.0),
            base: load_plane(l, planes[1], x0, 0.0),
            wt: load_plane(l, planes[2], x0, 1.0),
        };
        let power = sh.add(fs, tb, li, lt, f, ids, hit, counts);
        if powers.any {
            powers.store(l, li, x0, power);
        }
    }
    l.store_words(sh.finish(fs, tb, hit, counts), px);
}

/// Whether a packet shows an object of a partial re-shade (`fs.dirty`).
#[inline(always)]
fn shows_dirty<L: Lanes>(l: L, fs: &Ctx<'_>, ids: L::I, hit: L::K) -> bool {
    let mut d = fs.dirty;
    while d != 0 {
        let k = d.trailing_zeros();
        if any(l, l.ieq(ids, l.isplat(k as i32)) & hit) {
            return true;
        }
        d &= d - 1;
    }
    false
}

/// A colour re-shade of row `y`: the pixels of [`shade_lanes`] after an
/// edit of light colours and intensities only, from the ids, the diffuse
/// factors and the specular powers that the re-shade before stored
/// (`powers`, see [`shade_lanes`]). Such an edit changes only the
/// coefficients (`kd Is Cd`, `ks Is Cs`, the ambient term), so each term
/// is one multiply-add per channel: no power to raise, no test, no count
/// (the caller keeps the counts, which do not depend on the colours).
///
/// The words are [`shade_lanes`]' own, bit for bit, for a frame whose
/// coefficients are all finite (`LaneTables::finite`, which the caller
/// checks): a term it skips adds `c * 0`, exactly 0, here, and the others
/// are the same multiply-adds in the same order of the same numbers.
/// False, with nothing done, if a term has no plane in the row buffers
/// (they do not fit the frame).
#[inline(always)]
pub(crate) fn colour_lanes<L: Lanes>(
    l: L,
    fs: &Ctx<'_>,
    obj_row: &[u16],
    fb: &[f32],
    powers: &[f32],
    rgba: &mut [u32],
) -> bool {
    let w = fs.cam.w;
    let tb = Tables::new(l, fs);
    let rows = LightRows::new(fs, fb);
    // The row's terms in the re-shade's order (per light: diffuse, then
    // specular), each a coefficient table and its plane of `w` factors.
    let mut terms = ColourTerms {
        w,
        terms: [None; 2 * MAX_LIGHTS],
    };
    let mut slots = terms.terms.iter_mut();
    let mut power_rows = powers.chunks_exact(w.max(1));
    for (li, (lt, planes)) in fs.lights.iter().zip(&rows.0).enumerate() {
        let power = power_rows.next();
        let (Some(kd), Some(ks)) = (tb.kd.get(li), tb.ks.get(li)) else {
            break;
        };
        let (kd_nums, ks_nums) = (&tb.nums.kd[li], &tb.nums.ks[li]);
        let diffuse = (lt.plane_dw.is_some() && fs.diffuse).then_some((kd, kd_nums, planes[0]));
        let specular = lt.plane_base.is_some().then_some((ks, ks_nums, power));
        for (table, numbers, plane) in [diffuse, specular].into_iter().flatten() {
            match (plane.filter(|p| p.len() == w), slots.next()) {
                (Some(p), Some(slot)) => *slot = Some((table, numbers, p)),
                _ => return false,
            }
        }
    }
    let mut generic = Tally::<W>::default();
    let mut x0 = 0;
    while x0 < w {
        let done = match (chunk(obj_row, x0), chunk_mut(rgba, x0)) {
            (Some(o), Some(px)) => colour_packet(l, fs, &tb, l.load_ids(o), (&terms, x0), px),
            _ => false,
        };
        if !done {
            kernel::shade_one::<W, true>(fs, x0, obj_row, fb, None, rgba, None, &mut generic);
        }
        x0 += W;
    }
    true
}

/// A coefficient table (in registers and as numbers) and its row of
/// factors (`w` of them).
type ColourTerm<'a, L> = (&'a [<L as Lanes>::V; 3], &'a [[f32; TABLE]; 3], &'a [f32]);

/// The terms of a colour re-shade's row, in their order; every plane has
/// exactly `w` factors.
struct ColourTerms<'a, L: Lanes> {
    w: usize,
    terms: [Option<ColourTerm<'a, L>>; 2 * MAX_LIGHTS],
}

/// One packet of [`colour_lanes`]; false (nothing done) if the row has not
/// the packet's `W` pixels.
#[inline(always)]
fn colour_packet<L: Lanes>(
    l: L,
    fs: &Ctx<'_>,
    tb: &Tables<L>,
    ids: L::I,
    (terms, x0): (&ColourTerms<L>, usize),
    px: &mut [u32; W],
) -> bool {
    if x0 > terms.w || W > terms.w - x0 {
        return false;
    }
    let hit = l.ine(ids, l.isplat(MISS));
    if l.none(hit) {
        if !fs.keep_background {
            l.store_words(l.isplat(fs.background_rgba as i32), px);
        }
        return true;
    }
    // (Only the ambient term and the coefficients of `Shade::new`: no
    // exponent, no specular lanes.)
    let single = single_object(l, fs, ids, hit);
    let mut acc = coef(l, single, &tb.amb, &tb.nums.amb, ids);
    for &(table, numbers, plane) in terms.terms.iter().map_while(Option::as_ref) {
        let c = coef(l, single, table, numbers, ids);
        debug_assert!(x0 + W <= plane.len());
        // SAFETY: `plane` has `w` factors (`ColourTerms`) and
        // `x0 + W <= w` (above): the `W` floats from `x0` are in it.
        let f = l.load(unsafe { &*plane.as_ptr().add(x0).cast::<[f32; W]>() });
        acc = acc.add_scaled(c, f);
    }
    l.store_words(rgba_words(l, fs, acc, hit), px);
    true
}

/// The factor planes of a row, per light (`dw`, `ls`, `wt`; `None` where
/// the frame does not keep that factor), each sliced once per row: asked
/// per packet, finding a plane in the row buffer took a tenth of a
/// re-shade's instructions (counted with callgrind).
struct LightRows<'a>([[Option<&'a [f32]>; 3]; MAX_LIGHTS]);

impl<'a> LightRows<'a> {
    #[inline(always)]
    fn new(fs: &Ctx<'_>, fb: &'a [f32]) -> Self {
        let w = fs.cam.w;
        let at = |p: Option<usize>| p.and_then(|p| fb.get(p * w..p * w + w));
        let mut rows = [[None; 3]; MAX_LIGHTS];
        for (r, lt) in rows.iter_mut().zip(&fs.lights) {
            *r = [at(lt.plane_dw), at(lt.plane_base), at(lt.plane_w)];
        }
        Self(rows)
    }
}

/// A plane's lanes of packet `x0` (`none` in every lane without a plane).
#[inline(always)]
fn load_plane<L: Lanes>(l: L, plane: Option<&[f32]>, x0: usize, none: f32) -> L::V {
    match plane.and_then(|s| chunk(s, x0)) {
        Some(c) => l.load(c),
        None => l.splat(none),
    }
}

/// This kernel's counts plus those of the packets the generic kernel did
/// (no shadow rays: this kernel takes no frame with shadows).
fn merge(fs: &Ctx<'_>, c: Counts, generic: Tally<W>) -> RowCounts {
    RowCounts::of_hits(
        fs,
        u64::from(c.hits),
        0,
        [c.diffuse, c.specular, c.non_finite],
    )
    .merged(generic.finish(fs))
}
