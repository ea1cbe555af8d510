//! The work limits of a scene: how much a file may ask for.
//!
//! A scene file is text a student may have been sent by anyone. Every
//! quantity that sets how much memory or time loading and rendering take is
//! bounded here, so that any file is either refused with a clear message at
//! load, or rendered within these limits. Each limit is far above what a
//! lecture scene needs (the built-in scenes stay well below all of them) and
//! low enough that a laptop reaches it in seconds, not minutes.
//!
//! The loader ([`crate::io::scene`]) checks every limit *before* it does the
//! work the limit bounds, and names the limit and `docs/limits.md` (the
//! table of all limits, with the reasons) in its message.
//!
//! This is a plain list of constants, one per limit, each with its reason.

/// The most triangles all meshes of a scene may have together: inline and
/// OBJ meshes, tessellated spheres (`2 * slices * (stacks - 1)`), cubes
/// (12) and parametric surfaces (`2 * u * v` for a resolution `[u, v]`).
///
/// Without a limit, 20 tessellated spheres at 1024 x 1024 (42 million
/// triangles, a 3 KB file) took 7 GB and 31 s to load: about 170 bytes and
/// 0.7 microseconds per triangle once its vertices, normals and
/// bounding-volume hierarchy are built. A million triangles is thus under
/// 200 MB and a second, while a lecture scene needs a few thousand (a round
/// tessellated sphere, 64 x 32, has 3 968).
pub const MAX_TRIANGLES: usize = 1_000_000;

/// The most `[[objects]]` entries a scene may have.
///
/// Scenes with more than a few dozen objects are searched through a BVH
/// (`geometry::accel`), so a ray asks about twenty boxes instead of every
/// object; but a shadow ray through a dense cloud still visits many of
/// them. Measured at 640x480 on two cores: 10 000 small spheres with 16
/// shadowed point lights and glass that reflects and refracts every ray
/// (`kr = kt = 1`, `max_depth = 64`) take about 6 s; 100 000 spheres with 64
/// lights took 31 s. A lecture scene has a handful; a file with more than
/// 10 000 objects is generated, not written.
pub const MAX_OBJECTS: usize = 10_000;

/// The most `[[lights]]` entries a scene may have, ambient lights included.
///
/// Every pixel is lit by every light (with a shadow ray each when shadows
/// are on), so the lighting pass costs lights x pixels, and the per-light
/// cache that lets a material edit re-shade without lighting again costs
/// 8 to 12 bytes per pixel and light (`render::LIGHT_CACHE_BYTES` caps it).
/// The Phong sum of a lecture has one to three lights; 16 is room for any
/// demonstration of many lights (1 000 lights took 2.4 GB and 4 s before
/// this limit; 16 at 640x480 take 0.05 s and 40 MB).
pub const MAX_LIGHTS: usize = 16;

/// The longest formula and the most operations it may have once parsed:
/// defined with the formula parser that enforces them
/// ([`crate::geometry::formula`]).
pub use crate::geometry::formula::{MAX_FORMULA_CHARS, MAX_FORMULA_OPS};

/// The most rays cast behind one primary ray: reflection and refraction
/// rays, and the shadow rays from the points they hit
/// (`pixel::trace` explains how the tree is cut).
///
/// Each mirror and glass hit casts up to two rays, so without a budget
/// `kr = kt = 1` at `max_depth = 20` meant a million rays per pixel (six
/// nested glass spheres at depth 64 never finished). The built-in scenes'
/// largest trees stay under it, so their pictures are not changed by it;
/// at the budget, a 640x480 frame of 10 000 glass spheres with 16 shadowed
/// lights takes about 6 s on two cores.
pub const PIXEL_RAY_BUDGET: u32 = 32;

/// The widest or tallest image, in pixels (`--size`, the app's export).
///
/// A frame keeps about 50 bytes per pixel (the hit buffer, the image, the
/// caches); 8192 is an 8K display's width.
pub const MAX_IMAGE_SIDE: u32 = 8192;

/// The most pixels of one image: 16.7 million (4096 x 4096, or 3840 x 2160
/// twice over), under a gigabyte of frame buffers. `--size 16384x16384`
/// needed 4.6 GB before this limit, and `bench speed` at that size aborted.
pub const MAX_IMAGE_PIXELS: u64 = 1 << 24;

/// The most render threads (`--threads`). More threads than cores only add
/// switching; 5 000 threads took 14 s to start, 20 000 more than a minute.
pub const MAX_THREADS: usize = 256;

/// The most questions of one quiz (`quiz --count`, `quiz export --count`).
/// Picture questions render their pictures; a 1 000-question export takes
/// a few seconds, a million took minutes and gigabytes.
pub const MAX_QUIZ_QUESTIONS: usize = 1000;

/// The most timed runs of a benchmark (`bench speed --runs`, `bench
/// accuracy --runs`): a median of 1 000 is as good as it gets.
pub const MAX_BENCH_RUNS: usize = 1000;

/// The samples per pixel a `bench accuracy` reference may take: a square
/// number (the samples are a grid) above the largest count it is compared
/// with (64), so that the reference is better than what it judges, and at
/// most 32 x 32 (at 320x240 that is 79 million rays already).
pub const REFERENCE_SAMPLES: std::ops::RangeInclusive<u32> = 81..=1024;
