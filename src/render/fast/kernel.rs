//! The packet kernels: one image row at a time, `W` pixels per packet.
//!
//! Generic over the packet width `W` and over `FMA`; each kernel is
//! compiled once per CPU level, all with 16 lanes (AVX-512: one register a
//! value, with FMA; AVX2: two, with FMA; baseline: four, without; with 8
//! lanes AVX2 was slower: the work per packet weighs more): for AVX-512 and
//! AVX2 by the level's `generic_geometry_row` and `generic_shade_row`
//! (made by `vector::simd_level!`), for the baseline by `dispatch`, which
//! picks one at run time. Every function here is `#[inline(always)]`, so
//! the whole row loop is compiled with the features of the function that
//! calls it.
//!
//! A packet is branch-free per lane: each object is intersected by every
//! lane and the closest hit kept with masked selects. The only branches are
//! per packet: no lane hits the object (skip it), no lane hits anything
//! (write the background), no lane needs a shadow ray, a rare lane needs the
//! careful path (a point light extremely near or far, a shadow ray starting
//! on another surface). Lanes that are masked off still compute, on
//! sanitised inputs, so that no NaN or infinity is ever formed.

// Lane loops index several arrays at once, on purpose.
#![allow(clippy::needless_range_loop)]

use super::math;
use super::simd::{F, M, U, V3};
use super::{Ctx, LightGeo, RowCounts, ShapeC};
use glam::Vec3;

/// Object id of a pixel that hit nothing.
pub const MISS16: u16 = u16::MAX;
const MISS: u32 = MISS16 as u32;
/// Shadow-ray origins are pushed off the surface by this fraction of the
/// magnitude of the coordinates involved (about 32 ulps).
const OFFSET_REL: f32 = 1.0 / 524_288.0;

/// What one row counted: one counter per lane, a mask added per packet
/// (one vector subtraction: a set lane is -1), summed when the row ends.
/// Counting each packet's mask with a popcount would first have to pack the
/// mask into bits, which compilers do with a chain of shuffles.
pub(crate) struct Tally<const W: usize> {
    hits: U<W>,
    shadow_rays: U<W>,
    diffuse: U<W>,
    specular: U<W>,
    non_finite: U<W>,
}

impl<const W: usize> Default for Tally<W> {
    fn default() -> Self {
        Self {
            hits: U::splat(0),
            shadow_rays: U::splat(0),
            diffuse: U::splat(0),
            specular: U::splat(0),
            non_finite: U::splat(0),
        }
    }
}

impl<const W: usize> Tally<W> {
    #[inline(always)]
    fn add(v: &mut U<W>, m: M<W>) {
        v.count(m);
    }

    #[inline(always)]
    pub(crate) fn finish(self, fs: &Ctx<'_>) -> RowCounts {
        RowCounts::of_hits(
            fs,
            self.hits.sum(),
            self.shadow_rays.sum(),
            [
                self.diffuse.sum(),
                self.specular.sum(),
                self.non_finite.sum(),
            ],
        )
    }
}

impl RowCounts {
    /// A row's counts from its hit pixels, shadow rays and its
    /// `[diffuse, specular, non-finite]` tallies: every hit pixel evaluates
    /// every planned light and has an ambient term when that term is on.
    pub(crate) fn of_hits(
        fs: &Ctx<'_>,
        hits: u64,
        shadow_rays: u64,
        [diffuse, specular, non_finite]: [u64; 3],
    ) -> Self {
        Self {
            hits,
            shadow_rays,
            evals: hits * fs.lights.len() as u64,
            ambient: if fs.ambient { hits } else { 0 },
            diffuse,
            specular,
            non_finite,
        }
    }
}

/// The range of object ids to visit for the hit lanes of a packet: all of
/// them for small scenes (cheaper than reducing), else the lanes' min..=max.
#[inline(always)]
fn object_range<const W: usize>(fs: &Ctx<'_>, obj: U<W>, hit: M<W>) -> (u32, u32) {
    let n = fs.objects.len() as u32;
    if n <= 8 {
        (0, n.saturating_sub(1))
    } else {
        lane_range(obj, hit)
    }
}

/// The smallest and largest id among the lanes of `hit`. Not inlined: the
/// compiler would otherwise compute both reductions for every packet (a
/// chain of scalar compares) and pick the result afterwards, even in scenes
/// of a few objects that never need it.
#[cold]
#[inline(never)]
fn lane_range<const W: usize>(obj: U<W>, hit: M<W>) -> (u32, u32) {
    (obj.min_where(hit), obj.max_where(hit))
}

/// Plane `p` of a row's factor buffer (empty if out of range).
#[inline(always)]
fn plane(fb: &[f32], p: usize, w: usize) -> &[f32] {
    fb.get(p * w..(p + 1) * w).unwrap_or(&[])
}

/// Plane `p` of a row's factor buffer, mutable (empty if out of range).
#[inline(always)]
fn plane_mut(fb: &mut [f32], p: usize, w: usize) -> &mut [f32] {
    fb.get_mut(p * w..(p + 1) * w).unwrap_or(&mut [])
}

/// The camera ray directions of packet `x0` in row `y` (unit vectors),
/// bit for bit those of [`crate::camera::View::ray`]: the same image-plane
/// coordinates (`px` from a per-frame table), the same sums in the same
/// order, no fused multiply-add, and the same `1 / sqrt` normalization.
#[inline(always)]
fn ray_dirs<const W: usize, const FMA: bool>(fs: &Ctx<'_>, y: usize, x0: usize) -> V3<W> {
    let c = &fs.cam;
    let sy = y as f32 + 0.5;
    let py = F::splat((1.0 - 2.0 * sy / c.height) * c.half_h);
    let px = F::load(&fs.px, x0, 0.0);
    // (No closures in the kernels: one that is not inlined would be
    // compiled without the dispatching function's CPU features.)
    let d = V3 {
        x: (F::splat(c.forward[0]) + F::splat(c.right[0]) * px) + F::splat(c.up[0]) * py,
        y: (F::splat(c.forward[1]) + F::splat(c.right[1]) * px) + F::splat(c.up[1]) * py,
        z: (F::splat(c.forward[2]) + F::splat(c.right[2]) * px) + F::splat(c.up[2]) * py,
    };
    let len2 = (d.x * d.x + d.y * d.y) + d.z * d.z;
    let inv = F::splat(1.0) / len2.sqrt();
    d.scale(inv)
}

/// Closest hit of the camera rays `d`: (object id or MISS, t).
#[inline(always)]
fn primary<const W: usize, const FMA: bool>(fs: &Ctx<'_>, d: V3<W>) -> (U<W>, F<W>, M<W>) {
    let mut tbest = F::splat(f32::INFINITY);
    let mut obj = U::splat(MISS);
    let zero = F::splat(0.0);
    // Lanes whose answer `f32` cannot be sure of: a ray within rounding of
    // a sphere's silhouette, or two surfaces within rounding of each other.
    let mut unsure = M::splat(false);
    // Each arm updates the closest hit itself: no value of a packet is
    // merged from two arms (such merges defeat the vectorizer).
    for (k, o) in fs.objects.iter().enumerate() {
        let kk = U::splat(k as u32);
        match o.shape {
            ShapeC::Sphere { f, cc, r2, eps, .. } => {
                let f = V3::splat(f);
                let b = f.dot::<FMA>(d);
                let l = f.add_scaled::<FMA>(d, -b);
                let disc = F::splat(r2) - l.dot::<FMA>(l);
                unsure = unsure | disc.abs().lt(F::splat(eps));
                let m = disc.ge(zero);
                if !m.any() {
                    continue;
                }
                let sq = disc.max(zero).sqrt();
                let q = -b - sq.copysign(b);
                let qnz = q.ne(zero);
                let t0 = F::splat(cc) / F::select(qnz, q, F::splat(1.0));
                let tn = t0.min(q);
                let tf = t0.max(q);
                let t = F::select(tn.gt(zero), tn, tf);
                let cand = m & qnz & t.gt(zero);
                unsure = unsure | (cand & (t - tbest).abs().le(t * (1.0 / 65_536.0)));
                let hit = cand & t.lt(tbest);
                tbest = F::select(hit, t, tbest);
                obj = U::select(hit, kk, obj);
            }
            ShapeC::Plane { n, num, .. } => {
                let den = V3::splat(n).dot::<FMA>(d);
                let dnz = den.ne(zero);
                let t = F::splat(num) / F::select(dnz, den, F::splat(1.0));
                let cand = dnz & t.gt(zero);
                unsure = unsure | (cand & (t - tbest).abs().le(t * (1.0 / 65_536.0)));
                let hit = cand & t.lt(tbest);
                tbest = F::select(hit, t, tbest);
                obj = U::select(hit, kk, obj);
            }
        }
    }
    (obj, F::select(obj.eq(MISS), zero, tbest), unsure)
}

/// The closest hits of the lanes of `lanes` as the scalar path finds them
/// (the rays are the same, bit for bit); the other lanes keep theirs.
#[cold]
#[inline(never)]
fn scalar_hits<const W: usize>(
    fs: &Ctx<'_>,
    lanes: M<W>,
    (mut obj, mut t): (U<W>, F<W>),
    y: usize,
    x0: usize,
) -> (U<W>, F<W>) {
    for i in 0..W {
        if lanes.get(i) {
            let (o, ti) = fs.scalar_hit(x0 + i, y);
            obj.0[i] = o;
            t.0[i] = ti;
        }
    }
    (obj, t)
}

/// S, N (facing the viewer), V, N.V, whether N was flipped, and the shadow
/// ray offset, for the hit lanes `hit` of objects `obj` at distances `t`.
struct Surface<const W: usize> {
    s: V3<W>,
    n: V3<W>,
    v: V3<W>,
    nv: F<W>,
    flip: M<W>,
    off: F<W>,
}

#[inline(always)]
fn surface<const W: usize, const FMA: bool>(
    fs: &Ctx<'_>,
    d: V3<W>,
    t: F<W>,
    obj: U<W>,
    hit: M<W>,
) -> Surface<W> {
    let eye = V3::splat(fs.cam.eye);
    let s0 = eye.add_scaled::<FMA>(d, t);
    let mut s = s0;
    let mut n = V3::splat([0.0; 3]);
    let mut scale = F::splat(0.0);
    let (lo, hi) = object_range(fs, obj, hit);
    if lo <= hi && !fs.objects.is_empty() {
        for k in lo..=hi {
            let mk = obj.eq(k) & hit;
            if !mk.any() {
                continue;
            }
            let Some(o) = fs.objects.get(k as usize) else {
                continue;
            };
            match o.shape {
                ShapeC::Sphere {
                    c, f, r, scale: sc, ..
                } => {
                    let radial = V3::splat(f).add_scaled::<FMA>(d, t);
                    let rr = radial.dot::<FMA>(radial).max(F::splat(f32::MIN_POSITIVE));
                    let nk = radial.scale(F::splat(1.0) / rr.sqrt());
                    let sk = V3::splat(c).add_scaled::<FMA>(nk, F::splat(r));
                    s = V3::select(mk, sk, s);
                    n = V3::select(mk, nk, n);
                    scale = F::select(mk, F::splat(sc), scale);
                }
                ShapeC::Plane {
                    n: pn,
                    d: pd,
                    scale: sc,
                    ..
                } => {
                    let pn = V3::splat(pn);
                    let res = pn.dot::<FMA>(s0) + pd;
                    let sk = s0.add_scaled::<FMA>(pn, -res);
                    s = V3::select(mk, sk, s);
                    n = V3::select(mk, pn, n);
                    scale = F::select(mk, F::splat(sc), scale);
                }
            }
        }
    }
    let v = d.neg();
    let nv0 = n.dot::<FMA>(v);
    let flip = nv0.lt(F::splat(0.0));
    let n = V3::select(flip, n.neg(), n);
    let off = (s.norm1() + scale) * OFFSET_REL;
    Surface {
        s,
        n,
        v,
        nv: nv0.abs(),
        flip,
        off,
    }
}

/// Which of the lanes `test` have their segment `o + t l`, `0 < t < tmax`,
/// blocked by an object (hard shadows). Convex surfaces cannot shadow
/// themselves from outside, so the object a lane sits on is skipped unless
/// it is a sphere seen from inside.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn occluded<const W: usize, const FMA: bool>(
    fs: &Ctx<'_>,
    sf: &Surface<W>,
    obj: U<W>,
    l: V3<W>,
    tmax: F<W>,
    need: M<W>,
    side: Option<&[f32]>,
    (y, x0, li): (usize, usize, usize),
) -> M<W> {
    let zero = F::splat(0.0);
    let o = sf.s.add_scaled::<FMA>(sf.n, sf.off);
    let mut blocked = M::splat(false);
    for (k, ob) in fs.objects.iter().enumerate() {
        let own = obj.eq(k as u32);
        let skip = match ob.shape {
            ShapeC::Sphere { .. } => own & !sf.flip,
            ShapeC::Plane { .. } => own,
        };
        let test = need & !blocked & !skip;
        if !test.any() {
            continue;
        }
        let hitk = match ob.shape {
            ShapeC::Sphere { c, r, r2, .. } => {
                let f = o.sub(V3::splat(c));
                let b = f.dot::<FMA>(l);
                let lp = f.add_scaled::<FMA>(l, -b);
                let disc = F::splat(r2) - lp.dot::<FMA>(lp);
                let ff = f.dot::<FMA>(f);
                let cc = ff - r2;
                let m = disc.ge(zero);
                let sq = disc.max(zero).sqrt();
                let q = -b - sq.copysign(b);
                let qnz = q.ne(zero);
                let t0 = cc / F::select(qnz, q, F::splat(1.0));
                let tn = t0.min(q);
                let tf = t0.max(q);
                let inside_n = tn.gt(zero) & tn.lt(tmax);
                let inside_f = tf.gt(zero) & tf.lt(tmax);
                let mut h = m & qnz & (inside_n | inside_f);
                // The origin lies on (or very near) this sphere: |f|^2 - r^2
                // lost its digits to cancellation; the scalar path decides.
                // Or the ray grazes the sphere within rounding of its
                // silhouette, or within the distance between this path's
                // pushed-off origin and the scalar path's (a few `off`).
                let graze = disc
                    .abs()
                    .lt((F::splat(6.0 * r2) + ff * 4.0) * (1.0 / 8_388_608.0) + sf.off * (8.0 * r));
                let ill = test & (cc.abs().lt(ff * (1.0 / 262_144.0)) | graze);
                if ill.any() {
                    h = scalar_decides(fs, ill, h, y, x0, li);
                }
                h
            }
            ShapeC::Plane { n, d, .. } => {
                let n = V3::splat(n);
                let so = n.dot::<FMA>(o) + d;
                match side {
                    // A point light: blocked when the light is strictly on
                    // the other side of the plane.
                    Some(side) => {
                        let sp = side.get(k).copied().unwrap_or(0.0);
                        let h = (so * sp).lt(zero);
                        if sp == 0.0 {
                            // The light lies exactly on the plane: whether
                            // the segment touches it is rounding; the scalar
                            // path decides (rare).
                            scalar_decides(fs, test & so.ne(zero), h, y, x0, li)
                        } else {
                            h
                        }
                    }
                    None => {
                        let den = n.dot::<FMA>(l);
                        let dnz = den.ne(zero);
                        let tp = -so / F::select(dnz, den, F::splat(1.0));
                        dnz & tp.gt(zero) & tp.lt(tmax)
                    }
                }
            }
        };
        blocked = blocked | (test & hitk);
        if !(need & !blocked).any() {
            break;
        }
    }
    blocked
}

/// For the lanes of `lanes`, whether the scalar path finds light `li`
/// blocked at pixel (x0 + i, y); the other lanes keep `h`. For the few
/// shadow rays whose answer is decided by rounding, so that both paths
/// agree on them.
#[cold]
#[inline(never)]
fn scalar_decides<const W: usize>(
    fs: &Ctx<'_>,
    lanes: M<W>,
    mut h: M<W>,
    y: usize,
    x0: usize,
    li: usize,
) -> M<W> {
    for i in 0..W {
        if lanes.get(i) {
            h.0[i] = if fs.scalar_occluded(x0 + i, y, li) {
                u32::MAX
            } else {
                0
            };
        }
    }
    h
}

/// L and the distance to a point light, with the careful path for lanes
/// where `|P - S|^2` would leave the normal range of `f32`. `fallback`
/// marks lanes where the light sits on S (L = N, as the scalar path does).
#[inline(always)]
fn point_dir<const W: usize, const FMA: bool>(
    p: [f32; 3],
    sf: &Surface<W>,
    hit: M<W>,
) -> (V3<W>, F<W>, M<W>) {
    let to = V3::splat(p).sub(sf.s);
    let d2 = to.dot::<FMA>(to);
    let ok = d2.ge(F::splat(1e-30)) & d2.le(F::splat(1e30));
    let inv = F::splat(1.0) / F::select(ok, d2, F::splat(1.0)).sqrt();
    let mut l = to.scale(inv);
    let mut dist = d2 * inv;
    let mut fallback = M::splat(false);
    let bad = hit & !ok;
    if bad.any() {
        let m = to.x.abs().max(to.y.abs()).max(to.z.abs());
        let tiny = m.lt(F::splat(1e-30));
        let u = to.scale(F::splat(1.0) / F::select(tiny, F::splat(1.0), m));
        let ul = u.dot::<FMA>(u).max(F::splat(1.0)).sqrt();
        let lr = V3::select(tiny, sf.n, u.scale(F::splat(1.0) / ul));
        let dr = F::select(tiny, F::splat(0.0), m * ul);
        l = V3::select(bad, lr, l);
        dist = F::select(bad, dr, dist);
        fallback = bad & tiny;
    }
    (l, dist, fallback)
}

/// Evaluates every planned light for the hit lanes and stores the factors
/// of packet `x0` into the row buffer `fb`; the first
/// [`MAX_LANES_LIGHTS`] lights' factors are also returned, for the fused
/// shading.
#[inline(always)]
fn lighting<const W: usize, const FMA: bool>(
    fs: &Ctx<'_>,
    sf: &Surface<W>,
    obj: U<W>,
    hit: M<W>,
    fb: &mut [f32],
    (y, x0): (usize, usize),
    counts: &mut Tally<W>,
) -> PacketLights<W> {
    let mut pl = PacketLights::new(fs.lights.len());
    for (li, lt) in fs.lights.iter().enumerate() {
        // The rest of the evaluation is called from each arm, so that no
        // vector value is merged from the two (see `primary`).
        let lanes = match lt.geo {
            LightGeo::Directional { l } => light_factors::<W, FMA>(
                fs,
                li,
                lt,
                sf,
                obj,
                hit,
                (V3::splat(l), F::splat(f32::INFINITY), M::splat(false)),
                fb,
                (y, x0),
                counts,
            ),
            LightGeo::Point { p } => {
                let ldf = point_dir::<W, FMA>(p, sf, hit);
                light_factors::<W, FMA>(fs, li, lt, sf, obj, hit, ldf, fb, (y, x0), counts)
            }
        };
        if let Some(slot) = pl.l.get_mut(li) {
            *slot = lanes;
        }
    }
    pl
}

/// One light's factors for a packet, as the cache keeps them: `N.L` times
/// the weight, the specular base (`R.V` or `N.H` in `[0, 1]`, 0 where there
/// is no highlight) and the weight (1 where the light is not attenuated, or
/// no specular is planned).
#[derive(Clone, Copy)]
struct LightLanes<const W: usize> {
    dw: F<W>,
    base: F<W>,
    wt: F<W>,
}

impl<const W: usize> LightLanes<W> {
    #[inline(always)]
    fn none() -> Self {
        Self {
            dw: F::splat(0.0),
            base: F::splat(0.0),
            wt: F::splat(1.0),
        }
    }
}

/// Runs `$body` once for each light slot `$i` = 0, 1, 2, 3 (a constant in
/// each copy), so that the factors of a packet are named by constant
/// indices and stay in registers: a loop, even of constant bound, may be
/// left rolled by the compiler, and then every access goes through memory.
macro_rules! each_light_slot {
    ($i:ident => $body:block) => {{
        {
            const $i: usize = 0;
            $body
        }
        {
            const $i: usize = 1;
            $body
        }
        {
            const $i: usize = 2;
            $body
        }
        {
            const $i: usize = 3;
            $body
        }
    }};
}

/// The most lights whose factors a packet carries in registers from the
/// lighting to the shading (and loads once per packet when re-shading):
/// with a constant bound the compiler unrolls the light loop and keeps the
/// sums in registers. Scenes with more lights take [`shade_packet`], which
/// reads the factors from the cache light by light.
pub(crate) const MAX_LANES_LIGHTS: usize = 4;
// `each_light_slot!` writes out one copy per slot.
const _: () = assert!(MAX_LANES_LIGHTS == 4);

/// The factors of every light (up to [`MAX_LANES_LIGHTS`]) for one packet.
struct PacketLights<const W: usize> {
    n: usize,
    l: [LightLanes<W>; MAX_LANES_LIGHTS],
}

impl<const W: usize> PacketLights<W> {
    #[inline(always)]
    fn new(n: usize) -> Self {
        Self {
            n: n.min(MAX_LANES_LIGHTS),
            l: [LightLanes::none(); MAX_LANES_LIGHTS],
        }
    }
}

/// One light's factors for the hit lanes, given L, the distance to the
/// light and the lanes where L fell back to N; stored in the row buffer
/// `fb` and returned.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn light_factors<const W: usize, const FMA: bool>(
    fs: &Ctx<'_>,
    li: usize,
    lt: &super::LightC,
    sf: &Surface<W>,
    obj: U<W>,
    hit: M<W>,
    (l, dist, fallback): (V3<W>, F<W>, M<W>),
    fb: &mut [f32],
    (y, x0): (usize, usize),
    counts: &mut Tally<W>,
) -> LightLanes<W> {
    let w = fs.cam.w;
    let zero = F::splat(0.0);
    let nl = sf.n.dot::<FMA>(l);
    let lit = nl.gt(zero) & hit;
    let mut wt = match lt.att {
        Some([kc, kl, kq]) => {
            let den = F::fma::<FMA>(
                F::splat(kq) * dist,
                dist,
                F::fma::<FMA>(F::splat(kl), dist, F::splat(kc)),
            );
            let fin = den.le(F::splat(f32::MAX));
            F::select(fin, F::splat(1.0) / den.max(F::splat(1e-6)), zero)
        }
        None => F::splat(1.0),
    };
    if lt.shadows {
        let need = lit & !fallback;
        if need.any() {
            Tally::add(&mut counts.shadow_rays, need);
            // The segment ends just short of the light, measured from the
            // pushed-off origin (|P - o| >= |P - S| - off), so a surface
            // through the light itself does not block it.
            let tmax = (dist - sf.off) * (1.0 - 1e-6);
            let side = match lt.geo {
                LightGeo::Point { .. } => {
                    let n = fs.objects.len();
                    fs.light_side.get(li * n..(li + 1) * n)
                }
                LightGeo::Directional { .. } => None,
            };
            let blocked = occluded::<W, FMA>(fs, sf, obj, l, tmax, need, side, (y, x0, li));
            wt = F::select(blocked, zero, wt);
        }
    }
    let mut out = LightLanes::none();
    if let Some(p) = lt.plane_dw {
        let dw = F::select(lit, nl.min(F::splat(1.0)) * wt, zero);
        dw.store(plane_mut(fb, p, w), x0);
        out.dw = dw;
    }
    if let Some(p) = lt.plane_base {
        let base = if fs.blinn {
            let h = l.add(sf.v);
            let h2 = h.dot::<FMA>(h);
            let ok = h2.gt(F::splat(1e-30));
            let nh = sf.n.dot::<FMA>(h) / F::select(ok, h2, F::splat(1.0)).sqrt();
            F::select(ok, nh, zero)
        } else {
            let lv = l.dot::<FMA>(sf.v);
            F::fma::<FMA>(nl + nl, sf.nv, -lv)
        };
        let s = base.max(zero).min(F::splat(1.0));
        let valid = lit & s.gt(zero) & wt.gt(zero);
        let base = F::select(valid, s, zero);
        base.store(plane_mut(fb, p, w), x0);
        out.base = base;
        if let Some(pw) = lt.plane_w {
            let wl = F::select(lit, wt, zero);
            wl.store(plane_mut(fb, pw, w), x0);
            out.wt = wl;
        }
    }
    out
}

/// The factor planes of one row of the cache, per light (up to
/// [`MAX_LANES_LIGHTS`]), resolved once per row: `None` where the light has
/// no such plane (or the term is off).
struct RowPlanes<'a> {
    dw: [Option<&'a [f32]>; MAX_LANES_LIGHTS],
    base: [Option<&'a [f32]>; MAX_LANES_LIGHTS],
    wt: [Option<&'a [f32]>; MAX_LANES_LIGHTS],
}

impl<'a> RowPlanes<'a> {
    #[inline(always)]
    fn new(fs: &Ctx<'_>, fb: &'a [f32]) -> Self {
        let w = fs.cam.w;
        let mut r = Self {
            dw: [None; MAX_LANES_LIGHTS],
            base: [None; MAX_LANES_LIGHTS],
            wt: [None; MAX_LANES_LIGHTS],
        };
        let at = |p: Option<usize>| p.and_then(|p| fb.get(p * w..(p + 1) * w));
        for (i, lt) in fs.lights.iter().take(MAX_LANES_LIGHTS).enumerate() {
            r.dw[i] = at(lt.plane_dw);
            r.base[i] = at(lt.plane_base);
            r.wt[i] = at(lt.plane_w);
        }
        r
    }

    /// The factors of packet `x0`, each loaded once.
    #[inline(always)]
    fn load<const W: usize>(&self, n: usize, x0: usize) -> PacketLights<W> {
        let mut pl = PacketLights::new(n);
        each_light_slot!(I => {
            if I < pl.n {
                if let Some(p) = self.dw[I] {
                    pl.l[I].dw = F::load(p, x0, 0.0);
                }
                if let Some(p) = self.base[I] {
                    pl.l[I].base = F::load(p, x0, 0.0);
                }
                if let Some(p) = self.wt[I] {
                    pl.l[I].wt = F::load(p, x0, 0.0);
                }
            }
        });
        pl
    }
}

/// The linear colour of the hit lanes of a packet from its lights' factors
/// `pl` (at most [`MAX_LANES_LIGHTS`] lights, already in registers): per
/// object that a lane shows, its ambient term plus, per light, `kd Is Cd`
/// times `N.L w` and `ks Is Cs` times `base^n w` ([`power`]). The light loop
/// has a constant bound, so it is unrolled and the sums stay in registers.
#[inline(always)]
fn shade_lanes<const W: usize, const FMA: bool>(
    fs: &Ctx<'_>,
    obj: U<W>,
    hit: M<W>,
    pl: &PacketLights<W>,
    counts: &mut Tally<W>,
) -> V3<W> {
    let zero = F::splat(0.0);
    let nl = fs.lights.len();
    let mut out = V3::splat([0.0; 3]);
    // The lanes whose object has a specular term.
    let mut shiny = M::splat(false);
    let (lo, hi) = object_range(fs, obj, hit);
    if lo <= hi && !fs.objects.is_empty() {
        for k in lo..hi + 1 {
            let mk = obj.eq(k) & hit;
            if !mk.any() {
                continue;
            }
            let Some(o) = fs.objects.get(k as usize) else {
                continue;
            };
            let coefs = fs
                .coef
                .get(k as usize * nl..(k as usize + 1) * nl)
                .unwrap_or(&[]);
            if o.ks_pos {
                shiny = shiny | mk;
            }
            let mut acc = V3::splat(o.ambient);
            each_light_slot!(I => {
                if let (true, Some(c), Some(lt)) = (I < pl.n, coefs.get(I), fs.lights.get(I)) {
                    let f = &pl.l[I];
                    if lt.plane_dw.is_some() && fs.diffuse {
                        acc = acc.add_scaled::<FMA>(V3::splat(c.kd), f.dw);
                    }
                    if lt.plane_base.is_some() && o.ks_pos {
                        let sp = power::<W, FMA>(o.pow, f.base) * f.wt;
                        acc = acc.add_scaled::<FMA>(V3::splat(c.ks), sp);
                    }
                    acc = acc.cap(f32::MAX);
                }
            });
            out = V3::select(mk, acc, out);
        }
    }
    // The counts, per light rather than per object: each hit lane shows
    // exactly one object.
    each_light_slot!(I => {
        if let (true, Some(lt)) = (I < pl.n, fs.lights.get(I)) {
            let f = &pl.l[I];
            if lt.plane_dw.is_some() && fs.diffuse {
                Tally::add(&mut counts.diffuse, hit & f.dw.gt(zero));
            }
            if lt.plane_base.is_some() {
                let mut lit = has_power(f.base);
                if lt.plane_w.is_some() {
                    lit = lit & f.wt.gt(zero);
                }
                Tally::add(&mut counts.specular, shiny & lit);
            }
        }
    });
    let max = F::splat(f32::MAX);
    let fin = out.x.le(max) & out.y.le(max) & out.z.le(max);
    Tally::add(&mut counts.non_finite, hit & !fin);
    out
}

/// The linear colour of the hit lanes of packet `x0` from the factors in
/// the row buffer `fb` (plus the reflection/refraction colours, if any):
/// any number of lights, read from the cache light by light.
#[inline(always)]
fn shade_packet<const W: usize, const FMA: bool>(
    fs: &Ctx<'_>,
    obj: U<W>,
    hit: M<W>,
    fb: &[f32],
    x0: usize,
    secondary: Option<&[Vec3]>,
    counts: &mut Tally<W>,
) -> V3<W> {
    let w = fs.cam.w;
    let zero = F::splat(0.0);
    let max = F::splat(f32::MAX);
    let mut out = V3::splat([0.0; 3]);
    let (lo, hi) = object_range(fs, obj, hit);
    if lo <= hi && !fs.objects.is_empty() {
        for k in lo..hi + 1 {
            let mk = obj.eq(k) & hit;
            if !mk.any() {
                continue;
            }
            let Some(o) = fs.objects.get(k as usize) else {
                continue;
            };
            let mut acc = V3::splat(o.ambient);
            for (li, lt) in fs.lights.iter().enumerate() {
                let coef = &fs.coef[k as usize * fs.lights.len() + li];
                if let (Some(p), true) = (lt.plane_dw, fs.diffuse) {
                    let dw = F::load(plane(fb, p, w), x0, 0.0);
                    Tally::add(&mut counts.diffuse, mk & dw.gt(zero));
                    acc = acc.add_scaled::<FMA>(V3::splat(coef.kd), dw);
                }
                if let (Some(p), true) = (lt.plane_base, o.ks_pos) {
                    let base = F::load(plane(fb, p, w), x0, 0.0);
                    let mut sp = power::<W, FMA>(o.pow, base);
                    let mut lit = has_power(base);
                    if let Some(pw) = lt.plane_w {
                        let wt = F::load(plane(fb, pw, w), x0, 0.0);
                        sp = sp * wt;
                        lit = lit & wt.gt(zero);
                    }
                    Tally::add(&mut counts.specular, mk & lit);
                    acc = acc.add_scaled::<FMA>(V3::splat(coef.ks), sp);
                }
                acc = acc.cap(f32::MAX);
            }
            out = V3::select(mk, acc, out);
        }
    }
    if let Some(sec) = secondary {
        let mut s = V3::splat([0.0; 3]);
        for i in 0..W {
            if let Some(v) = sec.get(x0 + i) {
                s.x.0[i] = v.x;
                s.y.0[i] = v.y;
                s.z.0[i] = v.z;
            }
        }
        out = out.add(s).cap(f32::MAX);
    }
    let fin = out.x.le(max) & out.y.le(max) & out.z.le(max);
    Tally::add(&mut counts.non_finite, hit & !fin);
    out
}

/// `base^n` per lane for an object's [`math::Power`]: the operations of
/// [`math::Power::apply`], in the same order (so each lane is its number,
/// bit for bit, as in the hand-written kernels).
#[inline(always)]
fn power<const W: usize, const FMA: bool>(p: math::Power, base: F<W>) -> F<W> {
    match p {
        math::Power::Squares { n, min_base } => {
            let m = F::splat(min_base);
            let c = math::squares(base.max(m), n, |a, b| a * b);
            F::select(base.ge(m), c, F::splat(0.0))
        }
        math::Power::Exp { n } => (base.map(math::spec_log::<FMA>) * n).map(math::exp2::<FMA>),
    }
}

/// The lanes whose specular term is counted: a normal base (a denormal's
/// power is 0 for every exponent, as is 0's).
#[inline(always)]
fn has_power<const W: usize>(base: F<W>) -> M<W> {
    base.ge(F::splat(f32::MIN_POSITIVE))
}

/// One display byte per lane (truncating `e * 255 + 0.5`, as the scalar
/// path does).
#[inline(always)]
fn bytes<const W: usize, const FMA: bool>(fs: &Ctx<'_>, v: F<W>) -> U<W> {
    let e = if fs.srgb {
        v.map(math::srgb_encode::<FMA>)
    } else {
        v.max(F::splat(0.0)).min(F::splat(1.0))
    };
    let x = e * 255.0 + 0.5;
    // trunc(x) for x in [0, 2^22) without a conversion instruction: adding
    // 2^23 rounds to an integer (to nearest), one less if that rounded up;
    // the integer is then in the low mantissa bits.
    let mut o = [0u32; W];
    for i in 0..W {
        let r = x.0[i] + 8_388_608.0;
        let r = if r - 8_388_608.0 > x.0[i] { r - 1.0 } else { r };
        o[i] = r.to_bits().wrapping_sub(0x4b00_0000);
    }
    U(o)
}

/// Writes the RGBA pixels of packet `x0` (background where `!hit`), each
/// as one little-endian `u32`.
#[inline(always)]
fn store_rgba<const W: usize, const FMA: bool>(
    fs: &Ctx<'_>,
    c: V3<W>,
    hit: M<W>,
    rgba: &mut [u32],
    x0: usize,
) {
    let r = bytes::<W, FMA>(fs, c.x);
    let g = bytes::<W, FMA>(fs, c.y);
    let b = bytes::<W, FMA>(fs, c.z);
    let bg = fs.background_rgba;
    let mut packed = [0u32; W];
    for i in 0..W {
        let p = (r.0[i] | (g.0[i] << 8) | (b.0[i] << 16) | 0xff00_0000).to_le();
        packed[i] = (p & hit.0[i]) | (bg & !hit.0[i]);
    }
    U(packed).store(rgba, x0);
}

#[inline(always)]
fn store_linear<const W: usize>(fs: &Ctx<'_>, c: V3<W>, hit: M<W>, lin: &mut [Vec3], x0: usize) {
    for i in 0..W {
        if let Some(p) = lin.get_mut(x0 + i) {
            *p = if hit.get(i) {
                Vec3::new(c.x.0[i], c.y.0[i], c.z.0[i])
            } else {
                fs.background
            };
        }
    }
}

/// Pixels per chunk of a row: the row is processed in stages over chunks
/// (ray directions, then hits, then surface, lighting and shading), so that
/// each stage's packets are independent and the processor overlaps their
/// long-latency square roots and divisions instead of waiting on one
/// packet's chain. A chunk's scratch data (ray directions) stays in L1.
const CHUNK: usize = 256;

/// The ray directions of a chunk.
struct Dirs {
    x: [f32; CHUNK],
    y: [f32; CHUNK],
    z: [f32; CHUNK],
}

impl Dirs {
    #[inline(always)]
    fn load<const W: usize>(&self, i: usize) -> V3<W> {
        V3 {
            x: F::load(&self.x, i, 0.0),
            y: F::load(&self.y, i, 0.0),
            z: F::load(&self.z, i, 0.0),
        }
    }
}

/// The packets of `c0..c1` in row `w` wide: `(x0, valid)` for each, the
/// last one masked if the row ends inside it.
#[inline(always)]
fn packet_valid<const W: usize>(x0: usize, w: usize) -> M<W> {
    if x0 + W <= w {
        M::splat(true)
    } else {
        M::first(w - x0)
    }
}

/// Stage 3 of [`geometry_row`] for one packet: surface, lighting and (with
/// `rgba`) shading, from the chunk's directions and the row's hits.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn geometry_packet<const W: usize, const FMA: bool>(
    fs: &Ctx<'_>,
    y: usize,
    x0: usize,
    valid: M<W>,
    d: V3<W>,
    obj_row: &[u16],
    t_row: &[f32],
    fb: &mut [f32],
    rgba: Option<&mut [u32]>,
    counts: &mut Tally<W>,
) {
    let obj = U::load_u16(obj_row, x0, MISS16);
    let t = F::load(t_row, x0, 0.0);
    let hit = !obj.eq(MISS) & valid;
    Tally::add(&mut counts.hits, hit);
    if !hit.any() {
        if let Some(rgba) = rgba
            && !fs.keep_background
        {
            store_rgba::<W, FMA>(fs, V3::splat([0.0; 3]), hit, rgba, x0);
        }
        return;
    }
    let pl = if fs.lights.is_empty() {
        PacketLights::new(0)
    } else {
        let sf = surface::<W, FMA>(fs, d, t, obj, hit);
        lighting::<W, FMA>(fs, &sf, obj, hit, fb, (y, x0), counts)
    };
    if let Some(rgba) = rgba {
        // The factors are still in registers: shade from them (from the
        // cache row only when there are more lights than registers hold).
        let c = if fs.lights.len() <= MAX_LANES_LIGHTS {
            shade_lanes::<W, FMA>(fs, obj, hit, &pl, counts)
        } else {
            shade_packet::<W, FMA>(fs, obj, hit, fb, x0, None, counts)
        };
        store_rgba::<W, FMA>(fs, c, hit, rgba, x0);
    }
}

/// The closest hits of packet `x0`'s rays `d` (the scalar path decides
/// the unsure lanes), stored in the row: object ids ([`MISS16`] outside
/// `valid`) and distances.
#[inline(always)]
fn closest_hits<const W: usize, const FMA: bool>(
    fs: &Ctx<'_>,
    d: V3<W>,
    valid: M<W>,
    (y, x0): (usize, usize),
    obj_row: &mut [u16],
    t_row: &mut [f32],
) {
    let (obj, t, unsure) = primary::<W, FMA>(fs, d);
    let unsure = unsure & valid;
    let (obj, t) = if unsure.any() {
        scalar_hits(fs, unsure, (obj, t), y, x0)
    } else {
        (obj, t)
    };
    let obj = U::select(valid, obj, U::splat(MISS));
    obj.store_u16(obj_row, x0);
    t.store(t_row, x0);
}

/// One packet of [`geometry_row`] on its own, every stage: the camera rays,
/// the closest hits (when `recast`, with the careful path for unsure
/// lanes), surface, lights and (with `rgba`) shading. For the packets the
/// hand-written kernels hand back (a rare lane, the row's end).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn geometry_one<const W: usize, const FMA: bool>(
    fs: &Ctx<'_>,
    y: usize,
    x0: usize,
    recast: bool,
    obj_row: &mut [u16],
    t_row: &mut [f32],
    fb: &mut [f32],
    rgba: Option<&mut [u32]>,
    counts: &mut Tally<W>,
) {
    let valid = packet_valid::<W>(x0, fs.cam.w);
    let d = ray_dirs::<W, FMA>(fs, y, x0);
    if recast {
        closest_hits::<W, FMA>(fs, d, valid, (y, x0), obj_row, t_row);
    }
    geometry_packet::<W, FMA>(fs, y, x0, valid, d, obj_row, t_row, fb, rgba, counts);
}

/// One packet of [`shade_row`] on its own (see [`geometry_one`]).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn shade_one<const W: usize, const FMA: bool>(
    fs: &Ctx<'_>,
    x0: usize,
    obj_row: &[u16],
    fb: &[f32],
    secondary: Option<&[Vec3]>,
    rgba: &mut [u32],
    lin: Option<&mut [Vec3]>,
    counts: &mut Tally<W>,
) {
    let planes = RowPlanes::new(fs, fb);
    let valid = packet_valid::<W>(x0, fs.cam.w);
    shade_row_packet::<W, FMA>(
        fs,
        x0,
        valid,
        obj_row,
        (fb, &planes),
        secondary,
        rgba,
        lin,
        counts,
    );
}

/// Primary (when `recast`; otherwise the cached object ids and distances
/// are read back) and lighting for row `y`; with `rgba`, also the shading.
/// The row is processed in chunks, in stages: all ray directions of the
/// chunk, then all its closest hits, then surface, lights and shading
/// packet by packet.
#[inline(always)]
pub fn geometry_row<const W: usize, const FMA: bool>(
    fs: &Ctx<'_>,
    y: usize,
    recast: bool,
    obj_row: &mut [u16],
    t_row: &mut [f32],
    fb: &mut [f32],
    mut rgba: Option<&mut [u32]>,
) -> RowCounts {
    let w = fs.cam.w;
    let mut counts = Tally::default();
    let mut dirs = Dirs {
        x: [0.0; CHUNK],
        y: [0.0; CHUNK],
        z: [0.0; CHUNK],
    };
    let mut c0 = 0;
    while c0 < w {
        let c1 = (c0 + CHUNK).min(w);
        // Stage 1: the camera rays.
        let mut x0 = c0;
        while x0 < c1 {
            let d = ray_dirs::<W, FMA>(fs, y, x0);
            d.x.store(&mut dirs.x, x0 - c0);
            d.y.store(&mut dirs.y, x0 - c0);
            d.z.store(&mut dirs.z, x0 - c0);
            x0 += W;
        }
        // Stage 2: the closest hits.
        if recast {
            let mut x0 = c0;
            while x0 < c1 {
                let valid = packet_valid::<W>(x0, w);
                closest_hits::<W, FMA>(fs, dirs.load(x0 - c0), valid, (y, x0), obj_row, t_row);
                x0 += W;
            }
        }
        // Stage 3: surface, lights, shading.
        let mut x0 = c0;
        while x0 + W <= c1 {
            geometry_packet::<W, FMA>(
                fs,
                y,
                x0,
                M::splat(true),
                dirs.load(x0 - c0),
                obj_row,
                t_row,
                fb,
                rgba.as_deref_mut(),
                &mut counts,
            );
            x0 += W;
        }
        if x0 < c1 {
            geometry_packet::<W, FMA>(
                fs,
                y,
                x0,
                M::first(c1 - x0),
                dirs.load(x0 - c0),
                obj_row,
                t_row,
                fb,
                rgba.as_deref_mut(),
                &mut counts,
            );
        }
        c0 = c1;
    }
    counts.finish(fs)
}

/// Whether a hit lane of the packet shows an object of the bit set `dirty`.
#[inline(always)]
fn shows_dirty<const W: usize>(dirty: u64, obj: U<W>, hit: M<W>) -> bool {
    let mut d = dirty;
    while d != 0 {
        let k = d.trailing_zeros();
        if (obj.eq(k) & hit).any() {
            return true;
        }
        d &= d - 1;
    }
    false
}

/// One packet of [`shade_row`].
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn shade_row_packet<const W: usize, const FMA: bool>(
    fs: &Ctx<'_>,
    x0: usize,
    valid: M<W>,
    obj_row: &[u16],
    (fb, planes): (&[f32], &RowPlanes<'_>),
    secondary: Option<&[Vec3]>,
    rgba: &mut [u32],
    lin: Option<&mut [Vec3]>,
    counts: &mut Tally<W>,
) {
    let obj = U::load_u16(obj_row, x0, MISS16);
    let hit = !obj.eq(MISS) & valid;
    if fs.dirty != 0 && !shows_dirty(fs.dirty, obj, hit) {
        // A partial re-shade: nothing on this packet changed.
        return;
    }
    Tally::add(&mut counts.hits, hit);
    if !hit.any() && fs.keep_background && secondary.is_none() && lin.is_none() {
        // The background is already there.
        return;
    }
    let c = if !hit.any() {
        V3::splat([0.0; 3])
    } else if secondary.is_none() && fs.lights.len() <= MAX_LANES_LIGHTS {
        // Each light's factors loaded once for all the packet's objects.
        let pl = planes.load::<W>(fs.lights.len(), x0);
        shade_lanes::<W, FMA>(fs, obj, hit, &pl, counts)
    } else {
        shade_packet::<W, FMA>(fs, obj, hit, fb, x0, secondary, counts)
    };
    store_rgba::<W, FMA>(fs, c, hit, rgba, x0);
    if let Some(l) = lin {
        store_linear(fs, c, hit, l, x0);
    }
}

/// The shade pass for row `y` from the cached object ids and factors.
#[inline(always)]
pub fn shade_row<const W: usize, const FMA: bool>(
    fs: &Ctx<'_>,
    obj_row: &[u16],
    fb: &[f32],
    secondary: Option<&[Vec3]>,
    rgba: &mut [u32],
    mut lin: Option<&mut [Vec3]>,
) -> RowCounts {
    let w = fs.cam.w;
    let mut counts = Tally::default();
    let planes = RowPlanes::new(fs, fb);
    let mut x0 = 0;
    while x0 + W <= w {
        shade_row_packet::<W, FMA>(
            fs,
            x0,
            M::splat(true),
            obj_row,
            (fb, &planes),
            secondary,
            rgba,
            lin.as_deref_mut(),
            &mut counts,
        );
        x0 += W;
    }
    if x0 < w {
        shade_row_packet::<W, FMA>(
            fs,
            x0,
            M::first(w - x0),
            obj_row,
            (fb, &planes),
            secondary,
            rgba,
            lin,
            &mut counts,
        );
    }
    let mut c = counts.finish(fs);
    c.evals = 0;
    c
}
