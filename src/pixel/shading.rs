//! The Phong illumination model, term by term (docs/scene-format.md section 2).
//!
//! ```text
//! I = ka Ia Cd  +  sum over lights  kd Is Cd max(0, N.L)
//!               +  sum over lights  ks Is Cs max(0, R.V)^n      (0 when N.L <= 0)
//! ```
//!
//! All vectors at the surface point S are unit vectors pointing *away*
//! from S: `L` towards the light, `V` towards the eye Q, `N` the normal of
//! the side facing the viewer, and `R = 2(N.L)N - L` the mirror image of
//! `L` about `N`. For a white material (`Cd = Cs = 1`) this is exactly the
//! lecture's `I = ka Ia + sum kd Is cos(theta) + sum ks Is cos^n(phi)`,
//! with `cos(theta) = N.L` and `cos(phi) = R.V`. With Blinn-Phong, `R.V` is
//! replaced by `N.H`, `H = normalize(L + V)` (the half-way vector).
//!
//! The work is split in three steps so that the renderer can cache the
//! expensive middle one and the probe can show every number:
//!
//! 1. [`incidence`]: what one light delivers at S: `L`, `Is`, attenuation.
//! 2. [`light_geometry`]: the angles: `N.L`, `R` (or `H`), `R.V` (or `N.H`),
//!    condensed into [`LightFactors`], which depend on geometry and light
//!    position but not on the material or the light's colour.
//! 3. [`contribution`] and [`ambient`]: the material and the light's colour
//!    applied to the factors. This is all a material or colour edit re-runs.
//!
//! # Guards (the hard cases)
//!
//! * `N.L <= 0` (light behind the surface or exactly along it): no diffuse
//!   *and* no specular. Without the second rule a highlight would appear on
//!   the unlit side.
//! * `R.V` (and `N.L`) are clamped to `[0, 1]` before use: with unit vectors
//!   rounding can give `1.0000001`, and `1.0000001^1e7` is 3: a highlight
//!   brighter than `ks Is`.
//! * A zero vector is never normalized: a point light exactly at S has no
//!   direction, so `L` falls back to `N` (the light is "right on" the
//!   surface: full diffuse). Blinn's `H` is undefined when `L = -V`; then
//!   there is no specular.
//! * Every product of the non-negative quantities here saturates at
//!   `f32::MAX` instead of overflowing, so extreme but valid inputs give
//!   large finite values (which the display clamps), never `inf * 0 = NaN`.
//!   A NaN that comes from a broken input (a scene built in code) is *not*
//!   saturated away: it reaches the renderer's non-finite count, and the
//!   display shows it as 0.
//! * Vectors too long or too short for `f32` squares (a light 1e20 away, a
//!   direction of length 1e-30) are normalized in `f64`
//!   ([`crate::geometry::unit_vector`]): they keep their direction.

use crate::geometry::unit_vector;
use crate::scene::{Light, LightKind, Material, Model, Terms};
use glam::Vec3;

/// What one (non-ambient) light delivers at a surface point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Incidence {
    /// Unit vector from S towards the light.
    pub l: Vec3,
    /// `Is = color * intensity`, per RGB channel (saturated, finite).
    pub strength: Vec3,
    /// Distance attenuation `1/(kc + kl d + kq d^2)`; 1 without attenuation.
    pub attenuation: f32,
    /// Distance from S to the light (`f32::INFINITY` for a directional light).
    pub distance: f32,
    /// True when `L` had to fall back to `N` (a point light exactly at S).
    pub l_fallback: bool,
}

/// The angle-dependent part of one light's shading at S: everything except
/// the material and the light's colour. These are the per-pixel, per-light
/// values the renderer caches so that a material edit does not recompute
/// any vector.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LightFactors {
    /// `max(0, N.L)`, clamped to `[0, 1]`: Lambert's `cos(theta)`.
    pub diffuse: f32,
    /// `clamp(R.V, 0, 1)` (Blinn: `clamp(N.H, 0, 1)`), and 0 when `N.L <= 0`:
    /// the base of the specular power, `cos(phi)`.
    pub spec_base: f32,
    /// Attenuation times visibility (0 in shadow, 1 when fully lit).
    pub weight: f32,
}

/// Every intermediate value of [`light_geometry`], for the probe.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightGeometry {
    /// `R = 2(N.L)N - L`.
    pub r: Vec3,
    /// `H = normalize(L + V)`, or `None` when `L = -V`.
    pub h: Option<Vec3>,
    /// `N.L` before clamping (negative: the light is behind the surface).
    pub n_dot_l: f32,
    /// `R.V` before clamping.
    pub r_dot_v: f32,
    /// `N.H` before clamping (0 when H is undefined).
    pub n_dot_h: f32,
    /// The clamped factors the shading uses.
    pub factors: LightFactors,
}

/// `a * b`, saturated at `f32::MAX` (inputs non-negative and finite). A NaN
/// stays NaN (`min` would turn it into `f32::MAX`, a white pixel that hides
/// a broken input from the renderer's non-finite count).
#[inline]
#[must_use]
pub fn mul_sat(a: Vec3, b: Vec3) -> Vec3 {
    saturate(a * b)
}

/// `a + b`, saturated at `f32::MAX` (inputs non-negative and finite). A NaN
/// stays NaN, as in [`mul_sat`].
#[inline]
#[must_use]
pub fn add_sat(a: Vec3, b: Vec3) -> Vec3 {
    saturate(a + b)
}

/// `+inf` (and anything above `f32::MAX`) becomes `f32::MAX`; NaN is kept.
#[inline]
fn saturate(v: Vec3) -> Vec3 {
    let max = Vec3::splat(f32::MAX);
    Vec3::select(v.cmpgt(max), max, v)
}

/// A light's `Is = color * intensity`, saturated so it is always finite.
#[must_use]
pub fn strength(light: &Light) -> Vec3 {
    mul_sat(
        light.color.max(Vec3::ZERO),
        Vec3::splat(light.intensity.max(0.0)),
    )
}

/// `Ia`: the sum of the enabled ambient lights' strengths (saturated).
#[must_use]
pub fn ambient_strength(lights: &[Light]) -> Vec3 {
    lights
        .iter()
        .filter(|l| l.enabled && matches!(l.kind, LightKind::Ambient))
        .fold(Vec3::ZERO, |acc, l| add_sat(acc, strength(l)))
}

/// The distance attenuation factor `1/(kc + kl d + kq d^2)`. The
/// denominator is kept at or above `1e-6`, so a light exactly at S with
/// `kc = 0` gives a large but finite factor instead of a division by zero.
#[must_use]
pub fn attenuation(coeffs: [f32; 3], d: f32) -> f32 {
    let [kc, kl, kq] = coeffs;
    let denom = kc + kl * d + kq * d * d;
    if denom.is_finite() {
        1.0 / denom.max(1e-6)
    } else {
        0.0
    }
}

/// What `light` delivers at S (with geometric normal `n`, used only as the
/// fallback direction). `None` for ambient or disabled lights.
#[must_use]
pub fn incidence(light: &Light, s: Vec3, n: Vec3) -> Option<Incidence> {
    if !light.enabled {
        return None;
    }
    match light.kind {
        LightKind::Ambient => None,
        LightKind::Directional { direction } => Some(Incidence {
            l: unit_vector(-direction, -direction.as_dvec3()).unwrap_or(n),
            strength: strength(light),
            attenuation: 1.0,
            distance: f32::INFINITY,
            l_fallback: false,
        }),
        LightKind::Point {
            position,
            attenuation: att,
        } => {
            let to_light = position - s;
            let wide = position.as_dvec3() - s.as_dvec3();
            // Beyond the range where f32 squares are exact enough (|P - S|
            // above ~1.8e19 or below ~1e-19), measure in f64.
            let distance = if to_light.length_squared().is_normal() {
                to_light.length()
            } else {
                wide.length() as f32
            };
            let (l, l_fallback) = match unit_vector(to_light, wide) {
                Some(l) => (l, false),
                None => (n, true),
            };
            let distance = if distance.is_finite() {
                distance
            } else {
                f32::MAX
            };
            Some(Incidence {
                l,
                strength: strength(light),
                attenuation: att.map_or(1.0, |a| attenuation(a, distance)),
                distance,
                l_fallback,
            })
        }
    }
}

/// The angles at S for one light: `n`, `v`, `l` unit vectors pointing away
/// from S, `n` already facing the viewer. `weight` is attenuation times
/// visibility.
#[must_use]
pub fn light_geometry(n: Vec3, v: Vec3, l: Vec3, model: Model, weight: f32) -> LightGeometry {
    let n_dot_l = n.dot(l);
    let r = 2.0 * n_dot_l * n - l;
    let r_dot_v = r.dot(v);
    let h = (l + v).try_normalize();
    let n_dot_h = h.map_or(0.0, |h| n.dot(h));
    let lit = n_dot_l > 0.0;
    let spec_base = if !lit {
        0.0
    } else {
        match model {
            Model::Phong => r_dot_v.clamp(0.0, 1.0),
            Model::Blinn => n_dot_h.clamp(0.0, 1.0),
        }
    };
    LightGeometry {
        r,
        h,
        n_dot_l,
        r_dot_v,
        n_dot_h,
        factors: LightFactors {
            diffuse: if lit { n_dot_l.min(1.0) } else { 0.0 },
            spec_base,
            weight: if weight.is_finite() {
                weight.max(0.0)
            } else {
                0.0
            },
        },
    }
}

/// `cos^n(phi)`: the specular power of a clamped base in `[0, 1]`. Exactly
/// 0 for a base of 0 and 1 for a base of 1, for every `n >= 1`.
#[inline]
#[must_use]
pub fn specular_power(base: f32, n: f32) -> f32 {
    if base <= 0.0 {
        0.0
    } else if base >= 1.0 {
        1.0
    } else {
        base.powf(n.max(1.0))
    }
}

/// `log2(x)` for a normal `x > 0`, to about 1e-7: the exponent bits give
/// the integer part; for the mantissa m (moved into [0.71, 1.41)),
/// `ln m = 2 atanh(s)` with `s = (m - 1)/(m + 1)`, `|s| < 0.18`, summed to
/// the s^7 term. No library call, so it vectorizes.
#[inline]
#[must_use]
pub fn fast_log2(x: f32) -> f32 {
    let bits = x.to_bits();
    let mut exponent = ((bits >> 23) & 0xff) as i32 - 127;
    let mut m = f32::from_bits((bits & 0x007f_ffff) | 0x3f80_0000);
    if m > std::f32::consts::SQRT_2 {
        m *= 0.5;
        exponent += 1;
    }
    let s = (m - 1.0) / (m + 1.0);
    let s2 = s * s;
    let ln = 2.0 * s * (1.0 + s2 * (1.0 / 3.0 + s2 * (1.0 / 5.0 + s2 * (1.0 / 7.0))));
    exponent as f32 + ln * std::f32::consts::LOG2_E
}

/// `2^x` for `x <= 0`, to about 3e-6 relative: the nearest integer goes
/// into the exponent bits, the rest (in [-0.5, 0.5]) through the Taylor
/// polynomial of `e^(f ln 2)`. Below -126 it returns exactly 0 (never a
/// denormal).
#[inline]
#[must_use]
pub fn fast_exp2(x: f32) -> f32 {
    if !(x > -126.0) {
        return 0.0;
    }
    let x = x.min(0.0);
    let i = x.round();
    let f = x - i;
    let p = 1.0
        + f * (std::f32::consts::LN_2
            + f * (0.240_226_5 + f * (0.055_504_11 + f * (0.009_618_13 + f * 0.001_333_36))));
    f32::from_bits((((i as i32) + 127) as u32) << 23) * p
}

/// `cos^n(phi)` the fast way: `exp2(n log2(base))` with short polynomials
/// (the `[quality] power = "fast"` knob). Like [`specular_power`] it is
/// exactly 0 for a base of 0 and exactly 1 for a base of 1.
#[inline]
#[must_use]
pub fn fast_power(base: f32, n: f32) -> f32 {
    if base < f32::MIN_POSITIVE {
        0.0
    } else if base >= 1.0 {
        1.0
    } else {
        fast_exp2(n.max(1.0) * fast_log2(base))
    }
}

/// One light's diffuse and specular terms.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Contribution {
    /// `kd * Is * Cd * max(0, N.L)` (times attenuation and visibility).
    pub diffuse: Vec3,
    /// `ks * Is * Cs * max(0, R.V)^n` (times attenuation and visibility).
    pub specular: Vec3,
}

/// One light's terms from its cached factors, its strength `Is` and the
/// material. Terms switched off in `terms` are exactly zero and not computed.
#[inline]
#[must_use]
pub fn contribution(m: &Material, strength: Vec3, f: LightFactors, terms: Terms) -> Contribution {
    contribution_with(m, strength, f, terms, false)
}

/// [`contribution`] with a choice of power: `fast` uses [`fast_power`]
/// (the `[quality] power = "fast"` knob), otherwise the exact `powf`.
#[inline]
#[must_use]
pub fn contribution_with(
    m: &Material,
    strength: Vec3,
    f: LightFactors,
    terms: Terms,
    fast: bool,
) -> Contribution {
    let diffuse = if terms.diffuse && f.diffuse > 0.0 && f.weight > 0.0 {
        let s = (m.kd * f.diffuse).min(1.0) * f.weight;
        mul_sat(strength, mul_sat(m.color, Vec3::splat(s)))
    } else {
        Vec3::ZERO
    };
    let specular = if terms.specular && f.spec_base > 0.0 && f.weight > 0.0 && m.ks > 0.0 {
        let power = if fast {
            fast_power(f.spec_base, m.n)
        } else {
            specular_power(f.spec_base, m.n)
        };
        let s = (m.ks * power) * f.weight;
        mul_sat(strength, mul_sat(m.specular, Vec3::splat(s)))
    } else {
        Vec3::ZERO
    };
    Contribution { diffuse, specular }
}

/// The ambient term `ka * Ia * Cd` (zero when switched off).
#[inline]
#[must_use]
pub fn ambient(m: &Material, ia: Vec3, terms: Terms) -> Vec3 {
    if terms.ambient {
        mul_sat(ia, m.color * m.ka)
    } else {
        Vec3::ZERO
    }
}

/// Adds one light's contribution to the running sum (saturating).
#[inline]
#[must_use]
pub fn accumulate(acc: Vec3, c: Contribution) -> Vec3 {
    add_sat(acc, add_sat(c.diffuse, c.specular))
}

/// The sum `I = ambient + sum (diffuse + specular)`, in light order. The
/// renderer (through [`accumulate`]) and the probe both sum this way, so the
/// pixel on screen and the number in the computation panel are the same
/// float.
#[must_use]
pub fn sum(ambient: Vec3, contributions: impl IntoIterator<Item = Contribution>) -> Vec3 {
    contributions.into_iter().fold(ambient, accumulate)
}
