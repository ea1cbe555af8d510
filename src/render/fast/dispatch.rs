//! Run-time CPU dispatch: each generic kernel compiled three times, for
//! AVX-512 (FMA), AVX2 + FMA and the baseline of the target (no FMA; SSE2 on
//! x86-64, NEON or scalar elsewhere), all with packets of 16 lanes; and the
//! hand-written kernels of AVX-512 and AVX2 (16 lanes too) for the
//! frames they take.
//!
//! The shipped build stays generic (no `-C target-cpu`): the AVX code
//! lives in `#[target_feature]` functions, which may only be called once
//! the CPU is known to have those features. Each level is a token type
//! (`avx512::Avx512`, `avx2::Avx2`, made by `vector::simd_level!`) whose
//! constructor checks the CPU, and whose methods are the level's entry
//! points: holding a token is the proof, so this module calls them without
//! `unsafe`. It needs `unsafe` once, for a view of a frame's bytes as `u32`
//! words (`pixels_mut`). (The crate denies `unsafe` everywhere else but in
//! the lane operations of `avx512.rs` and `avx2.rs`, the macro of
//! `vector.rs` that calls them, one load of `packets.rs`, and `pages.rs`.)

#![allow(unsafe_code)]

#[cfg(target_arch = "x86_64")]
use super::avx2::Avx2;
#[cfg(target_arch = "x86_64")]
use super::avx512::Avx512;
use super::kernel;
#[cfg(target_arch = "x86_64")]
use super::packets::takes;
use super::{Ctx, RowCounts, RowScratch, SimdLevel};
use glam::Vec3;

/// Whether the CPU can run the kernels of `level`.
#[must_use]
pub fn available(level: SimdLevel) -> bool {
    match level {
        SimdLevel::Baseline => true,
        #[cfg(target_arch = "x86_64")]
        SimdLevel::Avx2 => Avx2::new().is_some(),
        #[cfg(target_arch = "x86_64")]
        SimdLevel::Avx512 => Avx512::new().is_some(),
        #[cfg(not(target_arch = "x86_64"))]
        _ => false,
    }
}

/// The size in bytes of the CPU's last-level cache (the largest one, which
/// the cores share), as the processor itself reports it (`cpuid`), or
/// `None` where it does not say (or on another architecture).
///
/// Why the renderer asks: a buffer that the next frame reads again is best
/// written with plain stores while the frame's buffers fit in this cache
/// (the next frame finds them there), and with streaming stores once they
/// do not (which skip reading each line from memory before overwriting it);
/// see `FastScene::stream_hits`. Called once, when a renderer is made (in a
/// virtual machine each `cpuid` can cost microseconds).
#[must_use]
pub fn last_level_cache_bytes() -> Option<usize> {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::__cpuid_count;
        // The cache parameters, one sub-leaf per cache: leaf 0x8000_001D on
        // AMD (with its topology extensions), leaf 4 on Intel, in the same
        // layout. The sub-leaves end with a cache of type 0.
        let largest = |leaf: u32| {
            let mut best: Option<(u32, usize)> = None;
            for sub in 0..16 {
                let r = __cpuid_count(leaf, sub);
                if r.eax & 0x1f == 0 {
                    break;
                }
                let level = (r.eax >> 5) & 0x7;
                let ways = ((r.ebx >> 22) & 0x3ff) as usize + 1;
                let partitions = ((r.ebx >> 12) & 0x3ff) as usize + 1;
                let line = (r.ebx & 0xfff) as usize + 1;
                let sets = r.ecx as usize + 1;
                // (Checked: a hypervisor may report anything.)
                let bytes = ways
                    .checked_mul(partitions)
                    .and_then(|b| b.checked_mul(line))
                    .and_then(|b| b.checked_mul(sets));
                if let Some(bytes) = bytes
                    && best.is_none_or(|(l, _)| level > l)
                {
                    best = Some((level, bytes));
                }
            }
            best.map(|(_, bytes)| bytes)
        };
        let max_basic = __cpuid_count(0, 0).eax;
        let max_extended = __cpuid_count(0x8000_0000, 0).eax;
        let topology =
            max_extended >= 0x8000_0001 && __cpuid_count(0x8000_0001, 0).ecx & (1 << 22) != 0;
        let from_leaves = if topology && max_extended >= 0x8000_001d {
            largest(0x8000_001d)
        } else if max_basic >= 4 {
            largest(4)
        } else {
            None
        };
        // Older AMD processors: the L3 size in units of 512 KB (or the L2's
        // in KB, where there is no L3).
        from_leaves
            .or_else(|| {
                (max_extended >= 0x8000_0006).then(|| {
                    let r = __cpuid_count(0x8000_0006, 0);
                    // (At most 2^14 x 2^19 and 2^16 x 2^10: no overflow.)
                    let l3 = (r.edx >> 18) as usize * 512 * 1024;
                    let l2 = (r.ecx >> 16) as usize * 1024;
                    l3.max(l2)
                })
            })
            .filter(|&b| b > 0)
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        None
    }
}

/// The RGBA8 bytes of a frame as one `u32` per pixel (in memory order, so
/// a pixel is `u32::from_le_bytes([r, g, b, a])`), or `None` if the buffer is
/// not aligned for `u32` (the caller then renders into a temporary).
pub fn pixels_mut(rgba: &mut [u8]) -> Option<&mut [u32]> {
    // SAFETY: every bit pattern is a valid `u32` and a valid `u8`, so
    // viewing the bytes as `u32`s (and writing any `u32`) is sound;
    // `align_to_mut` itself only yields the correctly aligned middle part.
    let (head, mid, tail) = unsafe { rgba.align_to_mut::<u32>() };
    (head.is_empty() && tail.is_empty()).then_some(mid)
}

/// The primary and lighting passes (and optionally the shading) of one row;
/// `scratch` is the thread's, for the hand-written kernels.
#[allow(clippy::too_many_arguments)]
pub fn geometry_row(
    level: SimdLevel,
    fs: &Ctx<'_>,
    y: usize,
    recast: bool,
    obj: &mut [u16],
    t: &mut [f32],
    fb: &mut [f32],
    rgba: Option<&mut [u32]>,
    scratch: &mut RowScratch,
) -> RowCounts {
    #[cfg(target_arch = "x86_64")]
    {
        if level == SimdLevel::Avx512
            && let Some(l) = Avx512::new()
        {
            if takes::<Avx512>(fs) {
                return l.geometry_row(fs, y, recast, obj, t, fb, rgba, scratch);
            }
            return l.generic_geometry_row(fs, y, recast, obj, t, fb, rgba);
        }
        if level != SimdLevel::Baseline
            && let Some(l) = Avx2::new()
        {
            if takes::<Avx2>(fs) {
                return l.geometry_row(fs, y, recast, obj, t, fb, rgba, scratch);
            }
            return l.generic_geometry_row(fs, y, recast, obj, t, fb, rgba);
        }
    }
    let _ = (level, scratch);
    kernel::geometry_row::<16, false>(fs, y, recast, obj, t, fb, rgba)
}

/// The shade pass of one row; a hand-written kernel also stores the
/// specular powers in `powers` (see [`colour_row`]), the generic kernels
/// leave it alone.
#[allow(clippy::too_many_arguments)]
pub fn shade_row(
    level: SimdLevel,
    fs: &Ctx<'_>,
    obj: &[u16],
    fb: &[f32],
    secondary: Option<&[Vec3]>,
    rgba: &mut [u32],
    lin: Option<&mut [Vec3]>,
    powers: Option<&mut [f32]>,
) -> RowCounts {
    #[cfg(target_arch = "x86_64")]
    {
        let plain = secondary.is_none() && lin.is_none();
        if level == SimdLevel::Avx512
            && let Some(l) = Avx512::new()
        {
            if plain && takes::<Avx512>(fs) {
                return l.shade_row(fs, obj, fb, rgba, powers);
            }
            return l.generic_shade_row(fs, obj, fb, secondary, rgba, lin);
        }
        if level != SimdLevel::Baseline
            && let Some(l) = Avx2::new()
        {
            if plain && takes::<Avx2>(fs) {
                return l.shade_row(fs, obj, fb, rgba, powers);
            }
            return l.generic_shade_row(fs, obj, fb, secondary, rgba, lin);
        }
    }
    let _ = (level, powers);
    kernel::shade_row::<16, false>(fs, obj, fb, secondary, rgba, lin)
}

/// The colour re-shade of one row (an edit of light colours only) from the
/// specular powers that the hand-written kernel's [`shade_row`] stored;
/// false, with nothing done, when no hand-written kernel takes the frame,
/// one of its coefficients is not finite or the row's buffers do not fit
/// it.
pub fn colour_row(
    level: SimdLevel,
    fs: &Ctx<'_>,
    obj: &[u16],
    fb: &[f32],
    powers: &[f32],
    rgba: &mut [u32],
) -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        if !fs.lanes.finite {
            return false;
        }
        if level == SimdLevel::Avx512
            && let Some(l) = Avx512::new()
        {
            return takes::<Avx512>(fs) && l.colour_row(fs, obj, fb, powers, rgba);
        }
        if level != SimdLevel::Baseline
            && let Some(l) = Avx2::new()
            && takes::<Avx2>(fs)
        {
            return l.colour_row(fs, obj, fb, powers, rgba);
        }
    }
    let _ = (level, fs, obj, fb, powers, rgba);
    false
}
