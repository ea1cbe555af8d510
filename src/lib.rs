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
//!                 render::Plan::for_scene: which passes, terms and lights exist at all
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
//! The pure core ([`scene`], [`geometry`], [`camera`], [`shading`],
//! [`color`], [`render`], [`probe`]) knows nothing of files, egui or
//! screens. Adapters around it read and write files ([`io`]), draw the
//! vector overlay ([`overlay`]) and run the user interface (`app`, behind
//! the `gui` feature). Where is the specular term computed? In
//! [`shading::contribution`], and nowhere else.

pub mod accuracy;
pub mod camera;
pub mod cli;
pub mod color;
pub mod geometry;
pub mod io;
pub mod lesson;
pub mod overlay;
pub mod plot;
pub mod probe;
pub mod render;
pub mod scene;
pub mod shading;

#[cfg(feature = "gui")]
pub mod app;
