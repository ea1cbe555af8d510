//! The scalar per-pixel truth: the functions that define the number on
//! screen.
//!
//! Everything that shows a number about one pixel calls these and nothing
//! else: the renderer's scalar passes ([`crate::render`]), the probe
//! ([`crate::probe`]), the vector overlay ([`crate::overlay`]), and the
//! lessons and quizzes ([`crate::lesson`]). That is why the probe's numbers
//! are the pixel's, bit for bit (`tests/probe.rs`).
//!
//! In the order a pixel is computed:
//!
//! * [`plan`]: what a scene calls for at all (which terms, lights, shadows
//!   and secondary rays exist), decided once per frame, so nothing is
//!   computed that the scene does not use;
//! * [`surface`]: the surface point S seen along a ray, its normal N (face
//!   forwarded, interpolated for meshes) and V, and one light's L and
//!   incidence at S (with its shadow ray);
//! * [`shading`]: the lecture's formulas: the ambient term, Lambert's
//!   cosine law, the specular term, the sum;
//! * [`trace`]: the mirror and glass rays behind a pixel, under the
//!   per-pixel ray budget;
//! * [`gouraud`]: a Gouraud-shaded mesh's colour, lit at its triangle's
//!   corners and blended.
//!
//! The fast packet kernels (`render/fast/`) compute the same numbers in
//! bulk; `tests/fast.rs` holds them within one display code of these.

pub mod gouraud;
pub mod plan;
pub mod shading;
pub mod surface;
pub mod trace;

pub use plan::{Decision, Plan, PlannedLight};
