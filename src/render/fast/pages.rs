//! Huge pages for the fast path's cache.
//!
//! The cache's buffers (object ids, distances, factor planes: 46 MB at
//! 1920x1080) are read and written in full by every pass. With the
//! processor's usual 4 KB pages that is a page-table walk every 4 KB of
//! each stream, far more pages than the translation buffer holds (2048
//! entries on Zen 2: 8 MB). Linux can back a range with 2 MB pages
//! instead ("transparent huge pages"); most distributions do that only for
//! ranges that ask for it (`/sys/kernel/mm/transparent_hugepage/enabled`
//! reads `[madvise]`), which is what [`advise_huge`] does. With fewer
//! page-table walks, the re-shade, the full frame and a light move were
//! each faster when this was measured (the figures are in
//! `docs/performance-log.md`).
//!
//! The advice changes how the kernel backs the memory, never its contents
//! or the program's behaviour; elsewhere than on Linux it is a no-op.

#![allow(unsafe_code)]

/// Bytes in a huge page (x86-64, and the usual size elsewhere).
#[cfg(target_os = "linux")]
const HUGE: usize = 2 << 20;

/// Asks the kernel to back the whole 2 MB pages inside `len` bytes from
/// `ptr` (a fresh allocation, not yet written) with huge pages. Ranges
/// smaller than a huge page, and any failure, leave the pages as they are.
pub(crate) fn advise_huge(ptr: *const u8, len: usize) {
    #[cfg(target_os = "linux")]
    {
        let start = ptr as usize;
        let first = start.next_multiple_of(HUGE);
        let last = start.saturating_add(len) / HUGE * HUGE;
        if last > first {
            // SAFETY: `madvise(MADV_HUGEPAGE)` only tells the kernel how to
            // back the range with physical pages; it reads and writes
            // nothing, and [first, last) lies inside the caller's
            // allocation. A failure (an old kernel, huge pages disabled)
            // returns an error code, which changes nothing here.
            unsafe {
                libc::madvise(
                    first as *mut libc::c_void,
                    last - first,
                    libc::MADV_HUGEPAGE,
                );
            }
        }
    }
    #[cfg(not(target_os = "linux"))]
    let _ = (ptr, len);
}
