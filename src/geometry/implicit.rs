//! Implicit surfaces `f(x, y, z) = 0`, such as `x^2 + y^2/4 + z^2 - 1`.
//!
//! **Normal.** The gradient `grad f = (df/dx, df/dy, df/dz)` is
//! perpendicular to the level set `f = 0`, so `N = +- grad f / |grad f|`
//! (the sign is settled by face-forwarding, as for every surface). It is
//! computed *exactly* with dual numbers ([`super::formula::Dual`]): one
//! evaluation of `f` on `(x + e1, y + e2, z + e3)` returns the three partial
//! derivatives, with no step size to choose. For comparison, the
//! central-difference gradient `(f(S + h ex) - f(S - h ex)) / 2h` (and so
//! on) is offered with a step `h` relative to the surface's size: too large
//! a step blurs the shape (truncation error `~h^2`), too small a step
//! drowns the difference in rounding (error `~eps |f| / h`).
//!
//! **Intersection.** `f` is not assumed to be a distance bound (sphere
//! tracing would need that), so the ray is searched by *interval
//! subdivision*: over a piece of the ray, interval arithmetic bounds every
//! value `f` can take; if the bounds exclude 0, that piece holds no surface
//! and is skipped whole. Pieces that may hold it are halved, nearest half
//! first, down to a small length; there a sign change of `f` between the
//! ends is refined by regula falsi (Illinois). Where the derivative along
//! the ray provably keeps one sign (first-order interval slopes), a piece
//! holds at most one root and is solved at once; elsewhere the centred form
//! `g(m) + g'([a, b])([a, b] - m)` prunes pieces much more tightly than
//! plain intervals. A sign change that is a pole (`1/x`), not a zero, is
//! rejected. The first root found is the closest.
//! Touching the surface without crossing it (a tangent ray) is not a hit.

use super::formula::{Dual, Formula, Interval, Number, Op, Slope};
use super::{Ray, SurfaceHit, gamma};
use glam::{DVec3, Vec3};

/// Pieces of the ray shorter than this share of the box diagonal (or of
/// the distance along the ray, if larger) are not halved further but
/// tested for a sign change: small enough that a surface far smaller than
/// its box is still found.
pub const LEAF_RELATIVE: f64 = 1e-7;

/// Points a leaf piece is sampled at for a sign change.
pub const LEAF_SAMPLES: u32 = 4;

/// The most pieces one ray may examine; a ray that needs more (one that
/// grazes the surface along a long stretch) is counted as a miss rather
/// than stalling the frame.
pub const MAX_PIECES: u32 = 4096;

/// The work one ray may spend on root finding, in formula operations
/// evaluated (a function call or a general power counting 16): each piece
/// evaluates the formula a few times, so a costlier formula gets fewer
/// pieces (see [`Implicit::max_pieces`]). A torus (about 25 operations)
/// keeps 327 pieces, far more than any ray of the built-in scenes needs;
/// `sin(1000x) sin(1000y) sin(1000z) - 0.999` (61), whose surface is a
/// dust of tiny blobs that every ray must search, keeps 134.
pub const RAY_WORK: u32 = 8_192;

/// An implicit surface inside a bounding box.
#[derive(Clone, Debug, PartialEq)]
pub struct Implicit {
    /// `f(x, y, z)`; the surface is `f = 0`.
    pub f: Formula,
    /// The box corners (min, max) the surface is searched in.
    pub bounds: (Vec3, Vec3),
}

/// The gradient at a point, with the values that make it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gradient {
    /// `f` at the point (about 0 on the surface).
    pub value: f64,
    /// `(df/dx, df/dy, df/dz)`.
    pub grad: DVec3,
}

impl Implicit {
    /// The length of the box's diagonal: the surface's scale.
    #[must_use]
    pub fn scale(&self) -> f64 {
        (self.bounds.1 - self.bounds.0).as_dvec3().length()
    }

    /// Whether `f` takes both signs at the points of a 17 x 17 x 17 grid
    /// over the box (a cheap test that the box holds a surface at all).
    #[must_use]
    pub fn changes_sign(&self) -> bool {
        let (lo, hi) = (self.bounds.0.as_dvec3(), self.bounds.1.as_dvec3());
        let (mut neg, mut pos) = (false, false);
        for i in 0..=16 {
            for j in 0..=16 {
                for k in 0..=16 {
                    let t = DVec3::new(f64::from(i), f64::from(j), f64::from(k)) / 16.0;
                    let v = self.value(lo + (hi - lo) * t);
                    neg |= v < 0.0;
                    pos |= v > 0.0;
                    if v == 0.0 || (neg && pos) {
                        return true;
                    }
                }
            }
        }
        false
    }

    /// Whether `f` is 0 at every point of the box where it is defined: a
    /// formula such as `0`, `x - x` or `0 * y` (or `max(x, 0)` in a box where
    /// x < 0) puts *every* point of the box on the surface, and would draw
    /// the box itself. The loader refuses such a formula.
    ///
    /// The test is numerical, not symbolic: `f` is evaluated at the 17 x 17
    /// x 17 grid of [`Implicit::changes_sign`] and at 64 points between the
    /// grid points (a Halton sequence, so that a formula cannot vanish on
    /// the grid by accident); it is "0 everywhere" when every value is 0 or
    /// undefined (NaN) and at least one is 0. Algebra would miss `2*x - x -
    /// x` unless it simplified polynomials, and would still not know about
    /// the box; the values cannot be fooled that way. It stops at the first
    /// non-zero value, so for an ordinary formula it costs one evaluation.
    #[must_use]
    pub fn zero_everywhere(&self) -> bool {
        let (lo, hi) = (self.bounds.0.as_dvec3(), self.bounds.1.as_dvec3());
        let grid = (0..17u32).flat_map(|i| {
            (0..17u32).flat_map(move |j| {
                (0..17u32).map(move |k| DVec3::new(f64::from(i), f64::from(j), f64::from(k)) / 16.0)
            })
        });
        let halton = |mut i: u32, base: u32| {
            let (mut f, mut r) = (1.0, 0.0);
            while i > 0 {
                f /= f64::from(base);
                r += f * f64::from(i % base);
                i /= base;
            }
            r
        };
        let between = (1..=64u32).map(|i| DVec3::new(halton(i, 2), halton(i, 3), halton(i, 5)));
        let mut zero = false;
        for t in grid.chain(between) {
            let v = self.value(lo + (hi - lo) * t);
            if v == 0.0 {
                zero = true;
            } else if !v.is_nan() {
                return false;
            }
        }
        zero
    }

    /// `f` at `p`.
    #[must_use]
    pub fn value(&self, p: DVec3) -> f64 {
        self.f.eval(&[p.x, p.y, p.z])
    }

    /// The exact gradient at `p` by forward-mode automatic differentiation.
    #[must_use]
    pub fn gradient(&self, p: DVec3) -> Gradient {
        let r: Dual<3> = self
            .f
            .eval(&[Dual::var(p.x, 0), Dual::var(p.y, 1), Dual::var(p.z, 2)]);
        Gradient {
            value: r.v,
            grad: DVec3::from_array(r.d),
        }
    }

    /// The central-difference gradient at `p` with step `h = relative *
    /// scale` (six evaluations of `f`).
    #[must_use]
    pub fn central_gradient(&self, p: DVec3, relative: f64) -> Gradient {
        let h = relative * self.scale();
        let g = DVec3::new(
            self.value(p + DVec3::X * h) - self.value(p - DVec3::X * h),
            self.value(p + DVec3::Y * h) - self.value(p - DVec3::Y * h),
            self.value(p + DVec3::Z * h) - self.value(p - DVec3::Z * h),
        ) / (2.0 * h);
        Gradient {
            value: self.value(p),
            grad: g,
        }
    }

    /// Bounds on `g(t) = f(P(t))` and on `g'(t)` for the piece of the ray
    /// from `a` to `b` (points), direction `d`.
    fn slope(&self, a: DVec3, b: DVec3, d: DVec3) -> Slope {
        self.f.eval(&[
            Slope::var(Interval::new(a.x, b.x), d.x),
            Slope::var(Interval::new(a.y, b.y), d.y),
            Slope::var(Interval::new(a.z, b.z), d.z),
        ])
    }

    /// The most pieces one ray examines: [`RAY_WORK`] divided by the
    /// formula's cost in operations, between 64 and [`MAX_PIECES`].
    #[must_use]
    pub fn max_pieces(&self) -> u32 {
        // A function call (sin, sqrt, ...) or a general power costs about as
        // much as sixteen additions, on numbers as on intervals.
        let ops: u32 = self
            .f
            .ops()
            .iter()
            .map(|op| match op {
                Op::Call(_) | Op::Pow => 16u32,
                _ => 1,
            })
            .fold(0u32, u32::saturating_add)
            .max(1);
        (RAY_WORK / ops).clamp(64, MAX_PIECES)
    }

    /// The first crossing of `f = 0` with `0 < t < t_max`.
    #[must_use]
    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<SurfaceHit> {
        let o = ray.origin.as_dvec3();
        let d = ray.dir.as_dvec3();
        let (lo, hi) = (self.bounds.0.as_dvec3(), self.bounds.1.as_dvec3());
        let (mut t0, mut t1) = (0.0f64, f64::from(t_max).min(f64::MAX));
        let inv = d.recip();
        for a in 0..3 {
            let (n, f) = ((lo[a] - o[a]) * inv[a], (hi[a] - o[a]) * inv[a]);
            let (n, f) = if n > f { (f, n) } else { (n, f) };
            if n.is_nan() || f.is_nan() {
                // The ray lies in a face plane: keep the range when inside.
                if o[a] < lo[a] || o[a] > hi[a] {
                    return None;
                }
                continue;
            }
            t0 = t0.max(n);
            t1 = t1.min(f);
        }
        if !(t0 < t1) {
            return None;
        }
        let scale = self.scale();
        let at = |t: f64| o + d * t;
        let mut pieces = 0u32;
        let max_pieces = self.max_pieces();
        // Depth-first, nearest piece first: the first root found is the
        // closest one.
        let mut stack = [(0.0f64, 0.0f64); 64];
        stack[0] = (t0, t1);
        let mut sp = 1usize;
        while sp > 0 {
            sp -= 1;
            pieces += 1;
            if pieces > max_pieces {
                return None;
            }
            let (a, b) = stack[sp];
            let (pa, pb) = (at(a), at(b));
            let g = self.slope(pa, pb, d);
            if !g.v.contains_zero() {
                continue;
            }
            if g.d.excludes_zero() {
                // g is monotone on [a, b]: one root at most, there exactly
                // when the ends differ in sign. No subdivision needed.
                let (fa, fb) = (self.value(pa), self.value(pb));
                if fa == 0.0 && a > 0.0 {
                    return self.hit(o, d, a, scale);
                }
                if sign_change(fa, fb)
                    && let Some(t) = root(&|t| self.value(at(t)), a, fa, b, fb)
                    && t > 0.0
                    && (t as f32) > 0.0
                {
                    return self.hit(o, d, t, scale);
                }
                continue;
            }
            // The centred form g(m) + g'([a, b]) ([a, b] - m).
            let m = 0.5 * (a + b);
            let centred = Interval::constant(self.value(at(m))) + g.d * Interval::new(a - m, b - m);
            if !centred.contains_zero() {
                continue;
            }
            let leaf = LEAF_RELATIVE * scale.max(b.abs());
            if b - a > leaf && sp + 2 <= stack.len() {
                let m = 0.5 * (a + b);
                stack[sp] = (m, b);
                stack[sp + 1] = (a, m);
                sp += 2;
                continue;
            }
            if let Some(t) = self.crossing(o, d, a, b)
                && t > 0.0
                && (t as f32) > 0.0
            {
                return self.hit(o, d, t, scale);
            }
        }
        None
    }

    /// The first sign change of `f` on `[a, b]`, looked for at
    /// [`LEAF_SAMPLES`] steps (a surface may enter and leave inside one
    /// piece), then refined by the Illinois variant of regula falsi: each
    /// step cuts where the straight line through the bracket's ends meets
    /// 0, and halves the weight of an end that stays, so it converges in a
    /// few steps even where f is curved; it keeps a bracket, so it cannot
    /// leave the piece.
    fn crossing(&self, o: DVec3, d: DVec3, a: f64, b: f64) -> Option<f64> {
        let f = |t: f64| self.value(o + d * t);
        let mut t0 = a;
        let mut f0 = f(a);
        if f0 == 0.0 {
            return Some(a);
        }
        for k in 1..=LEAF_SAMPLES {
            let t1 = if k == LEAF_SAMPLES {
                b
            } else {
                a + (b - a) * f64::from(k) / f64::from(LEAF_SAMPLES)
            };
            let f1 = f(t1);
            if sign_change(f0, f1)
                && let Some(t) = root(&f, t0, f0, t1, f1)
            {
                return Some(t);
            }
            t0 = t1;
            f0 = f1;
        }
        None
    }

    fn hit(&self, o: DVec3, d: DVec3, t: f64, scale: f64) -> Option<SurfaceHit> {
        let p = o + d * t;
        let point = p.as_vec3();
        if !point.is_finite() {
            return None;
        }
        let (normal, raw) = self.unit_normal(p);
        // Bisection stops within a few ulps of t; the point's error is that
        // times the direction, plus the rounding of o + d t.
        let error = point.abs() * gamma(4)
            + Vec3::splat((t.abs() * 4.0 * f64::EPSILON + scale * 1e-12) as f32);
        Some(SurfaceHit {
            t: t as f32,
            point,
            normal,
            error,
            raw_length: raw as f32,
            patch: None,
        })
    }

    /// The unit gradient normal at `p` and the gradient's length. Where the
    /// gradient vanishes (a singular point, such as a cone's apex), the
    /// central-difference gradient with a coarse step stands in, and +y as
    /// the last resort: never NaN.
    #[must_use]
    pub fn unit_normal(&self, p: DVec3) -> (Vec3, f64) {
        let g = self.gradient(p).grad;
        if let Some(n) = g.try_normalize().and_then(|n| n.as_vec3().try_normalize()) {
            return (n, g.length());
        }
        let c = self.central_gradient(p, 1e-3).grad;
        let n = c
            .try_normalize()
            .and_then(|n| n.as_vec3().try_normalize())
            .unwrap_or(Vec3::Y);
        (n, c.length())
    }
}

/// The root in a bracket with a sign change, or `None` when the sign
/// change is a pole (as `1/x` or `tan` have), not a zero: at a true root
/// the refined `|f|` is no larger than at either end of the bracket; across
/// a pole it grows without bound.
fn root(f: &impl Fn(f64) -> f64, lo: f64, flo: f64, hi: f64, fhi: f64) -> Option<f64> {
    let t = refine(f, lo, flo, hi, fhi);
    let ft = f(t);
    (ft.abs() <= flo.abs().min(fhi.abs())).then_some(t)
}

/// Illinois regula falsi on a bracket `[lo, hi]` with `f(lo) = flo` and
/// `f(hi) = fhi` of opposite signs.
fn refine(f: &impl Fn(f64) -> f64, mut lo: f64, mut flo: f64, mut hi: f64, mut fhi: f64) -> f64 {
    let mut side = 0i8;
    for _ in 0..60 {
        let t = if flo == fhi {
            0.5 * (lo + hi)
        } else {
            (lo * fhi - hi * flo) / (fhi - flo)
        };
        let t = if t > lo && t < hi { t } else { 0.5 * (lo + hi) };
        if !(t > lo && t < hi) {
            break; // the bracket is two adjacent floats
        }
        let ft = f(t);
        if ft == 0.0 {
            return t;
        }
        if sign_change(flo, ft) {
            hi = t;
            fhi = ft;
            if side == -1 {
                flo *= 0.5;
            }
            side = -1;
        } else {
            lo = t;
            flo = ft;
            if side == 1 {
                fhi *= 0.5;
            }
            side = 1;
        }
        if (hi - lo) <= 4.0 * f64::EPSILON * hi.abs().max(lo.abs()) {
            break;
        }
    }
    0.5 * (lo + hi)
}

fn sign_change(a: f64, b: f64) -> bool {
    (a < 0.0 && b >= 0.0) || (a > 0.0 && b <= 0.0)
}
