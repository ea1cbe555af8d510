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
pub use scene::{
    Loaded, NamedFileError, parse_scene, parse_scene_with, read_next_to, scene_to_toml,
};

use std::path::{Path, PathBuf};

/// Reads and validates a scene file (read safely, see [`read::read_text`]:
/// at most [`read::MAX_SCENE_BYTES`], regular files only).
///
/// # Errors
/// An unreadable file, or every problem in it (see [`parse_scene`]).
pub fn load_scene(path: &Path) -> Result<Loaded, LoadError> {
    let text = read::read_text(path, read::MAX_SCENE_BYTES, "scene file")?;
    parse_scene(&text, &path.display().to_string())
}

/// Why a PNG picture could not be written. Its `Display` is the message the
/// user sees; it starts with the path.
#[derive(Debug)]
pub enum WriteError {
    /// The path is a directory: a picture needs a file name.
    IsDirectory(PathBuf),
    /// The folder the file would go in does not exist.
    NoFolder {
        /// The file asked for.
        path: PathBuf,
        /// Its folder, which is missing.
        folder: PathBuf,
        /// What the system said.
        source: std::io::Error,
    },
    /// The file could not be created, encoded or written (no permission, no
    /// space left, a device that refuses writes...).
    Failed {
        /// The file asked for.
        path: PathBuf,
        /// What the system or the PNG encoder said.
        source: Box<dyn std::error::Error + Send + Sync>,
    },
}

impl WriteError {
    /// A failure writing `path`, from any error the system or an encoder
    /// gives.
    pub(crate) fn failed(
        path: &Path,
        source: impl Into<Box<dyn std::error::Error + Send + Sync>>,
    ) -> Self {
        Self::Failed {
            path: path.to_path_buf(),
            source: source.into(),
        }
    }
}

impl std::fmt::Display for WriteError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::IsDirectory(path) => write!(
                f,
                "{}: is a directory: give a file name ending in .png (e.g. {})",
                path.display(),
                path.join("picture.png").display()
            ),
            Self::NoFolder {
                path,
                folder,
                source,
            } => write!(
                f,
                "{}: cannot write PNG: {source}\n  hint: the folder {} does not exist; \
                 create it first",
                path.display(),
                folder.display()
            ),
            Self::Failed { path, source } => {
                write!(f, "{}: cannot write PNG: {source}", path.display())
            }
        }
    }
}

impl std::error::Error for WriteError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::IsDirectory(_) => None,
            Self::NoFolder { source, .. } => Some(source),
            Self::Failed { source, .. } => Some(source.as_ref()),
        }
    }
}

/// Checks that a picture can be written at `path` before any work is done
/// for it: a directory (or a device other than a file) cannot be written
/// as a PNG picture.
///
/// # Errors
/// [`WriteError::IsDirectory`], whose message says what to give instead.
pub fn check_output(path: &Path) -> Result<(), WriteError> {
    if path.is_dir() {
        return Err(WriteError::IsDirectory(path.to_path_buf()));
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
pub fn write_png(path: &Path, width: u32, height: u32, rgba: &[u8]) -> Result<(), WriteError> {
    use image::ImageEncoder;
    use std::io::Write;
    check_output(path)?;
    let file = std::fs::File::create(path).map_err(|e| match path.parent() {
        Some(dir) if e.kind() == std::io::ErrorKind::NotFound && !dir.as_os_str().is_empty() => {
            WriteError::NoFolder {
                path: path.to_path_buf(),
                folder: dir.to_path_buf(),
                source: e,
            }
        }
        _ => WriteError::failed(path, e),
    })?;
    let mut out = std::io::BufWriter::new(file);
    image::codecs::png::PngEncoder::new(&mut out)
        .write_image(rgba, width, height, image::ExtendedColorType::Rgba8)
        .map_err(|e| WriteError::failed(path, e))?;
    out.flush().map_err(|e| WriteError::failed(path, e))
}
