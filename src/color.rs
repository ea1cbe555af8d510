//! From linear intensities to display bytes.
//!
//! The shader computes linear intensities `I` per channel; they may exceed 1
//! (a highlight on a bright diffuse colour). The display step clamps them to
//! `[0, 1]` and encodes them:
//!
//! * `linear` (default): `byte = round(255 * clamp(I, 0, 1))`, so a student
//!   who computes `I = 0.4` by hand finds 102 on screen;
//! * `srgb`: the sRGB transfer curve of `clamp(I, 0, 1)`, which looks right
//!   on a monitor (dark tones get more codes) but hides the hand-computed
//!   number.
//!
//! A NaN never reaches a pixel: [`to_byte`] maps it to 0, and the renderer
//! counts such values so tests can require that there are none.

use crate::scene::Transfer;
use glam::Vec3;

/// Clamps to `[0, 1]`; NaN becomes 0.
#[inline]
#[must_use]
pub fn clamp01(v: f32) -> f32 {
    if v > 0.0 {
        v.min(1.0)
    } else {
        // Also catches NaN, for which every comparison is false.
        0.0
    }
}

/// The sRGB encoding (IEC 61966-2-1) of a linear value in `[0, 1]`.
#[inline]
#[must_use]
pub fn srgb_encode(v: f32) -> f32 {
    let v = clamp01(v);
    if v <= 0.003_130_8 {
        12.92 * v
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    }
}

/// The inverse of [`srgb_encode`].
#[inline]
#[must_use]
pub fn srgb_decode(v: f32) -> f32 {
    let v = clamp01(v);
    if v <= 0.040_45 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

/// One channel's display byte under `transfer`.
#[inline]
#[must_use]
pub fn to_byte(v: f32, transfer: Transfer) -> u8 {
    let e = match transfer {
        Transfer::Linear => clamp01(v),
        Transfer::Srgb => srgb_encode(v),
    };
    // e is in [0, 1], so the product is in [0, 255.5) and the cast is exact.
    (e * 255.0 + 0.5) as u8
}

/// The sRGB encoding by table lookup: 4096 entries over [0, 1], nearest
/// entry (the `[quality] srgb = "table"` knob). Off by at most one code
/// from [`srgb_encode`] except in the darkest tones.
#[must_use]
pub fn srgb_byte_table(v: f32) -> u8 {
    static TABLE: std::sync::OnceLock<Vec<u8>> = std::sync::OnceLock::new();
    let t = TABLE.get_or_init(|| {
        (0..=4095)
            .map(|i| (srgb_encode(i as f32 / 4095.0) * 255.0 + 0.5) as u8)
            .collect()
    });
    let i = (clamp01(v) * 4095.0 + 0.5) as usize;
    t.get(i).copied().unwrap_or(255)
}

/// A linear RGB colour's display bytes, with the sRGB table when `table`.
#[inline]
#[must_use]
pub fn to_rgb8_with(c: Vec3, transfer: Transfer, table: bool) -> [u8; 3] {
    if table && transfer == Transfer::Srgb {
        [
            srgb_byte_table(c.x),
            srgb_byte_table(c.y),
            srgb_byte_table(c.z),
        ]
    } else {
        to_rgb8(c, transfer)
    }
}

/// A linear RGB colour's display bytes.
#[inline]
#[must_use]
pub fn to_rgb8(c: Vec3, transfer: Transfer) -> [u8; 3] {
    [
        to_byte(c.x, transfer),
        to_byte(c.y, transfer),
        to_byte(c.z, transfer),
    ]
}

/// True when every channel is a finite number.
#[inline]
#[must_use]
pub fn is_finite(c: Vec3) -> bool {
    c.is_finite()
}
