//! PNG images that carry their scene.
//!
//! An exported picture stores the scene file it was rendered from in an
//! `iTXt` chunk with the keyword `lightlab-scene`. Opening such a PNG in Light
//! Lab (drag-and-drop, or `lightlab open picture.png`) restores the scene, so
//! a handout's picture is also its source.

use std::path::Path;

/// The keyword of the text chunk that holds the scene.
pub const KEYWORD: &str = "lightlab-scene";

/// Writes RGBA8 pixels as PNG with `scene_toml` embedded.
///
/// # Errors
/// When the file cannot be written.
pub fn write(
    path: &Path,
    width: u32,
    height: u32,
    rgba: &[u8],
    scene_toml: &str,
) -> Result<(), String> {
    let fail = |e: &dyn std::fmt::Display| format!("{}: cannot write PNG: {e}", path.display());
    let file = std::fs::File::create(path).map_err(|e| fail(&e))?;
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), width, height);
    enc.set_color(png::ColorType::Rgba);
    enc.set_depth(png::BitDepth::Eight);
    enc.add_itxt_chunk(KEYWORD.to_string(), scene_toml.to_string())
        .map_err(|e| fail(&e))?;
    let mut w = enc.write_header().map_err(|e| fail(&e))?;
    w.write_image_data(rgba).map_err(|e| fail(&e))?;
    w.finish().map_err(|e| fail(&e))
}

/// The scene text embedded in a PNG file, if there is one.
///
/// # Errors
/// When the file cannot be read or is not a PNG.
pub fn read(path: &Path) -> Result<Option<String>, String> {
    let file = std::fs::File::open(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let dec = png::Decoder::new(std::io::BufReader::new(file));
    let reader = dec
        .read_info()
        .map_err(|e| format!("{}: not a readable PNG: {e}", path.display()))?;
    let info = reader.info();
    for t in &info.utf8_text {
        if t.keyword == KEYWORD {
            return t
                .get_text()
                .map(Some)
                .map_err(|e| format!("{}: the embedded scene is damaged: {e}", path.display()));
        }
    }
    Ok(None)
}

/// True when `path` looks like a PNG file (by its extension).
#[must_use]
pub fn is_png(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("png"))
}
