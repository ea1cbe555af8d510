//! # Light Lab
//!
//! A laboratory for teaching illumination: ambient, directional and point
//! lights, and the Phong model `I = ka Ia + sum kd Is cos(theta) + sum ks Is
//! cos^n(phi)`, computed by a CPU software shader whose every number can be
//! inspected.
//!
//! ## Architecture
//!
//! ```text
//! scene.toml --io::parse_scene--> Scene (validated, pure data)
//!                                   |
//!                 pixel::Plan::for_scene: which passes, terms and lights exist at all
//!                                   |
//!     primary pass: rays -> G-buffer (object, S, N)        <- camera/objects changed
//!     lighting pass: per light N.L, R.V, shadows           <- a light moved
//!     shade pass: material x light colour -> RGBA8         <- always (cheap)
//!                                   |
//!     probe(scene, pixel): the same functions at one pixel -> every intermediate value
//!                                   |
//!     overlay (tiny-skia arrows) | PNG (io) | app (egui texture)
//! ```
//!
//! The pure core ([`scene`], [`geometry`], [`camera`], [`pixel`],
//! [`color`], [`render`], [`probe`], and `lesson` and `accuracy`) knows
//! nothing of files, egui or screens. Adapters around it read files and
//! write pictures ([`io`]), draw the vector overlay and plots ([`overlay`],
//! `plot`) and run the user interface (`app`, behind the `gui` feature,
//! which also saves scenes; [`launch`] holds what it is asked to open).
//! The command line (`src/cli/`, which also writes quiz exports and holds
//! the benchmark harness) belongs to the binary, not the library: the
//! library does not use clap. `docs/architecture.md` describes the layers.
//!
//! Where is the Phong sum computed? Its scalar truth is
//! [`pixel::shading::contribution`] (with `shading::ambient` and
//! `shading::accumulate`), in [`pixel`], the module of the per-pixel truth
//! (with `pixel/trace.rs` and `pixel/gouraud.rs`): the scalar render passes
//! (`render/mod.rs`) and the probe call it, so the
//! probe's numbers are the scalar path's pixel, bit for bit
//! (`tests/probe.rs`). The sum is written again, on purpose, in four more
//! places: the fast path's generic packet kernel (`render/fast/kernel.rs`)
//! and its hand-written kernels (`render/fast/packets.rs`, compiled once
//! for AVX2 and once for AVX-512), which `tests/fast.rs` holds within one
//! display code of the scalar path and of each other; the independent
//! `f64` reference (`render/reference.rs`), which `tests/accuracy.rs` holds
//! within one display code of the `f32` renderer on all but at most 0.5 %
//! of a preset's pixels (silhouettes);
//! and the deliberate mistakes of `lesson/misconception.rs`, which reuse
//! `shading::incidence` and `shading::specular_power` but add up the terms
//! themselves (`tests/lessons.rs` checks only that each mistake changes the
//! picture).

pub mod accuracy;
pub mod camera;
pub mod color;
pub mod geometry;
pub mod io;
pub mod launch;
pub mod lesson;
pub mod overlay;
pub mod pixel;
pub mod plot;
pub mod probe;
pub mod render;
pub mod scene;

#[cfg(feature = "gui")]
pub mod app;
