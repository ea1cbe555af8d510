//! The materials of a frame as small tables, one entry per object, for the
//! hand-written kernels ([`super::avx512`], [`super::avx2`]): a packet that
//! shows several objects (a silhouette) looks each lane's coefficients up
//! with one shuffle instruction per table, which is why those kernels take
//! at most as many objects as a vector has lanes.

// Table building indexes several arrays by channel and light at once.
#![allow(clippy::needless_range_loop)]

use super::FastScene;
use super::math::Power;

/// Entries per table (the lanes of the widest kernel, AVX-512's).
pub(crate) const TABLE: usize = 16;
/// The most lights whose coefficients the tables keep.
pub(crate) const MAX_LIGHTS: usize = 8;

/// The largest weight of an attenuated light (`1 / max(den, 1e-6)`).
pub(crate) const MAX_WEIGHT: f32 = 1e6;

/// The numbers behind the kernels' tables, made once per frame (when the frame is
/// prepared), so that a row only loads them.
#[derive(Clone, Debug, Default)]
pub(crate) struct LaneTables {
    pub(crate) amb: [[f32; TABLE]; 3],
    /// How each object's exponent is raised.
    pub(crate) pow: [Power; TABLE],
    /// Bit `k`: object `k` has a specular term.
    pub(crate) shiny: u32,
    /// Per light: `kd Is Cd`, and `ks Is Cs` (zero for objects without a
    /// specular term, so that they add exactly nothing). A packet that
    /// shows one object (the common case) broadcasts its numbers instead
    /// of looking them up on the shuffle unit.
    pub(crate) kd: [[[f32; TABLE]; 3]; MAX_LIGHTS],
    pub(crate) ks: [[[f32; TABLE]; 3]; MAX_LIGHTS],
    /// Per light: every object's `kd Is Cd` (`ks Is Cs`) is finite, so a
    /// term whose factor is 0 in every lane adds exactly 0 and can be
    /// skipped (an infinite coefficient would make it NaN instead).
    pub(crate) kd_finite: [bool; MAX_LIGHTS],
    pub(crate) ks_finite: [bool; MAX_LIGHTS],
    /// No sum of terms can reach `f32::MAX` (every coefficient finite,
    /// and their sum with the factors' bounds far below it): the caps of
    /// the running sums then change nothing and are skipped.
    pub(crate) bounded: bool,
    /// Every coefficient finite and `bounded`: no sum can be NaN or
    /// infinite (the factors are finite by construction), so no lane is
    /// counted as non-finite and the check is skipped.
    pub(crate) finite: bool,
}

impl LaneTables {
    /// The tables of `fs`'s objects and lights (the first 16 and 8: the
    /// kernel takes no frame with more).
    pub(crate) fn new(fs: &FastScene) -> Self {
        let mut amb = [[0.0f32; TABLE]; 3];
        let mut pow = [Power::of(1.0); TABLE];
        let mut kd = [[[0.0f32; TABLE]; 3]; MAX_LIGHTS];
        let mut ks = [[[0.0f32; TABLE]; 3]; MAX_LIGHTS];
        let mut shiny = 0;
        let nl = fs.lights.len();
        let mut kd_finite = [true; MAX_LIGHTS];
        let mut ks_finite = [true; MAX_LIGHTS];
        for (k, o) in fs.objects.iter().enumerate().take(TABLE) {
            for c in 0..3 {
                amb[c][k] = o.ambient[c];
            }
            pow[k] = o.pow;
            if o.ks_pos {
                shiny |= 1 << k;
            }
            for li in 0..nl.min(MAX_LIGHTS) {
                if let Some(cf) = fs.coef.get(k * nl + li) {
                    kd_finite[li] &= cf.kd.iter().all(|v| v.is_finite());
                    ks_finite[li] &= !o.ks_pos || cf.ks.iter().all(|v| v.is_finite());
                    for c in 0..3 {
                        kd[li][c][k] = cf.kd[c];
                        ks[li][c][k] = if o.ks_pos { cf.ks[c] } else { 0.0 };
                    }
                }
            }
        }
        // The largest colour any lane can sum to: the ambient term plus,
        // per light, its coefficients times the factors' bounds (N.L w and
        // the power times w are at most the weight).
        let mut bound = 0.0f32;
        for k in 0..fs.objects.len().min(TABLE) {
            let mut b = amb.iter().map(|a| a[k].abs()).fold(0.0, f32::max);
            for (li, lt) in fs.lights.iter().enumerate().take(MAX_LIGHTS) {
                let wmax = if lt.att.is_some() { MAX_WEIGHT } else { 1.0 };
                let c = (0..3).map(|c| kd[li][c][k].abs() + ks[li][c][k].abs());
                b += c.fold(0.0, f32::max) * wmax;
            }
            bound = bound.max(b);
        }
        Self {
            amb,
            pow,
            shiny,
            kd,
            ks,
            kd_finite,
            ks_finite,
            // (A NaN coefficient adds nothing to the bound: its sums are NaN,
            // which a cap leaves as it is.)
            bounded: bound < 1e36,
            finite: bound < 1e36
                && kd_finite.iter().chain(&ks_finite).all(|&f| f)
                && amb.iter().flatten().all(|v| v.is_finite())
                && fs.objects.iter().take(TABLE).all(|o| o.n.is_finite()),
        }
    }
}
