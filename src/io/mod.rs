//! File adapters: scene files in and out, PNG images out.
//!
//! This is the only part of the library that touches the file system. It
//! turns text into validated data ([`scene::parse_scene`]) once, at the
//! boundary, with messages that name file:line:col; everything behind it
//! works on data that is known to be valid.

pub mod diagnostic;
pub mod fixed;
pub mod lesson;
pub mod obj;
pub mod png_scene;
pub mod presets;
pub mod quiz;
pub mod scene;

pub use diagnostic::{Diagnostic, LoadError, Severity};
pub use scene::{Loaded, parse_scene, parse_scene_with, read_next_to, scene_to_toml};

use std::path::Path;

/// Reads and validates a scene file.
///
/// # Errors
/// An unreadable file, or every problem in it (see [`parse_scene`]).
pub fn load_scene(path: &Path) -> Result<Loaded, LoadError> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| {
        LoadError::whole_file(
            &name,
            format!("cannot read the file: {e}"),
            "check the path and that the file is a text file",
        )
    })?;
    parse_scene(&text, &name)
}

/// Writes an RGBA8 image as PNG.
///
/// # Errors
/// When the file cannot be written.
pub fn write_png(path: &Path, width: u32, height: u32, rgba: &[u8]) -> Result<(), String> {
    image::save_buffer(path, rgba, width, height, image::ExtendedColorType::Rgba8)
        .map_err(|e| format!("{}: cannot write PNG: {e}", path.display()))
}
