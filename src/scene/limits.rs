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

/// The longest formula (implicit `f`, parametric `x`, `y`, `z`), in
/// characters.
///
/// A formula is evaluated for every step of every ray that meets its
/// surface, so its length is multiplied by millions. The formulas of a
/// lecture are one line (`x^2 + y^2 + z^2 - 1`); 4096 characters is a page.
pub const MAX_FORMULA_CHARS: usize = 4096;

/// The most operations a formula may have once parsed (numbers, variables,
/// `+ - * / ^`, function calls: the nodes of its expression tree).
///
/// The same reason as [`MAX_FORMULA_CHARS`], counted in work instead of
/// text: `x^2 + y^2 + z^2 - 1` is 10 operations, a torus about 20.
pub const MAX_FORMULA_OPS: usize = 512;
