//! File adapters: scene files in and out, PNG images out.
//!
//! Every file Light Lab reads (scenes, lessons, OBJ meshes, the scene
//! inside an exported PNG) is read here, through the size and file-kind
//! checks of `read`, and PNG pictures are written here. The pure core
//! never touches the file system. Two other adapters do, for what they
//! own: the command line (the binary's `src/cli/`) walks the folders given to `check` and
//! writes quiz exports, CSV scores and quiz pictures; the app (`app`)
//! saves scenes, writes a quiz's CSV scores and lists folders in its file
//! dialog (and eframe stores the persisted state). This module turns text
//! into validated data ([`scene::parse_scene`]) once, at the boundary, with
//! messages that name file:line:col; everything behind it works on data
//! that is known to be valid.

pub mod diagnostic;
pub mod fixed;
pub mod lesson;
pub mod obj;
pub mod png_scene;
pub mod presets;
pub mod quiz;
pub mod read;
pub mod scene;
pub mod worksheet;

pub use diagnostic::{Diagnostic, LoadError, Severity};
pub use scene::{Loaded, parse_scene, parse_scene_with, read_next_to, scene_to_toml};

use std::path::Path;

/// Reads and validates a scene file (read safely, see [`read::read_text`]:
/// at most [`read::MAX_SCENE_BYTES`], regular files only).
///
/// # Errors
/// An unreadable file, or every problem in it (see [`parse_scene`]).
pub fn load_scene(path: &Path) -> Result<Loaded, LoadError> {
    let text = read::read_text(path, read::MAX_SCENE_BYTES, "scene file")?;
    parse_scene(&text, &path.display().to_string())
}

/// Checks that a picture can be written at `path` before any work is done
/// for it: a directory (or a device other than a file) cannot be written
/// as a PNG picture.
///
/// # Errors
/// What is wrong with the path, and what to give instead.
pub fn check_output(path: &Path) -> Result<(), String> {
    if path.is_dir() {
        return Err(format!(
            "{}: is a directory: give a file name ending in .png (e.g. {})",
            path.display(),
            path.join("picture.png").display()
        ));
    }
    Ok(())
}

/// Writes an RGBA8 image as PNG (whatever the file name's extension).
///
/// The file is written through a buffer that is flushed explicitly, so a
/// full disk (or `/dev/full`) is reported rather than lost when the buffer
/// is dropped.
///
/// # Errors
/// When the file cannot be written: a directory, a missing folder, no
/// permission, no space left.
pub fn write_png(path: &Path, width: u32, height: u32, rgba: &[u8]) -> Result<(), String> {
    use image::ImageEncoder;
    use std::io::Write;
    check_output(path)?;
    let fail = |e: &dyn std::fmt::Display| format!("{}: cannot write PNG: {e}", path.display());
    let file = std::fs::File::create(path).map_err(|e| match path.parent() {
        Some(dir) if e.kind() == std::io::ErrorKind::NotFound && !dir.as_os_str().is_empty() => {
            format!(
                "{}\n  hint: the folder {} does not exist; create it first",
                fail(&e),
                dir.display()
            )
        }
        _ => fail(&e),
    })?;
    let mut out = std::io::BufWriter::new(file);
    image::codecs::png::PngEncoder::new(&mut out)
        .write_image(rgba, width, height, image::ExtendedColorType::Rgba8)
        .map_err(|e| fail(&e))?;
    out.flush().map_err(|e| fail(&e))
}
