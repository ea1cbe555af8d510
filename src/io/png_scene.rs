//! PNG images that carry their scene.
//!
//! An exported picture stores the scene file it was rendered from in an
//! `iTXt` chunk with the keyword `lightlab-scene`. Opening such a PNG in Light
//! Lab (drag-and-drop, or `lightlab open picture.png`) restores the scene, so
//! a handout's picture is also its source.
//!
//! Reading does not decode the picture: [`scene_in`] walks the file's
//! chunks, checks the scene chunk's checksum and unpacks it with a bound,
//! so a damaged or hostile PNG is refused with a message that says why.

use super::WriteError;
use super::read::{
    BOM, MAX_EMBEDDED_SCENE_BYTES, MAX_PNG_BYTES, MIB, PNG_SIGNATURE, human_size, read_bytes,
};
use std::io::Read;
use std::path::Path;

/// The keyword of the text chunk that holds the scene.
pub const KEYWORD: &str = "lightlab-scene";

/// Writes RGBA8 pixels as PNG with `scene_toml` embedded.
///
/// # Errors
/// [`WriteError::Failed`] when the file cannot be created or written, or
/// the encoder refuses the pixels or the text.
pub fn write(
    path: &Path,
    width: u32,
    height: u32,
    rgba: &[u8],
    scene_toml: &str,
) -> Result<(), WriteError> {
    let fail = |e: png::EncodingError| WriteError::failed(path, e);
    let file = std::fs::File::create(path).map_err(|e| WriteError::failed(path, e))?;
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), width, height);
    enc.set_color(png::ColorType::Rgba);
    enc.set_depth(png::BitDepth::Eight);
    enc.add_itxt_chunk(KEYWORD.to_string(), scene_toml.to_string())
        .map_err(fail)?;
    let mut w = enc.write_header().map_err(fail)?;
    w.write_image_data(rgba).map_err(fail)?;
    w.finish().map_err(fail)
}

/// The scene text embedded in a PNG file, if there is one.
///
/// The file is read whole, safely (see [`super::read::read_bytes`]: at most
/// [`MAX_PNG_BYTES`], regular files only), and then walked chunk by chunk
/// (see [`scene_in`]); the picture itself is never decoded.
///
/// # Errors
/// A [`ReadSceneError`]: the file cannot be read, or it is not a PNG, is
/// damaged before its scene, or its scene is damaged or too large (a
/// [`ChunkError`]). Each message starts with the path.
pub fn read(path: &Path) -> Result<Option<String>, ReadSceneError> {
    let bytes = read_bytes(path, MAX_PNG_BYTES, "PNG file").map_err(ReadSceneError::Read)?;
    scene_in(&bytes).map_err(|e| ReadSceneError::Chunk(path.to_path_buf(), e))
}

/// Why the scene of a PNG file could not be read.
#[derive(Debug)]
pub enum ReadSceneError {
    /// The file itself could not be read (with the hint of what to give
    /// instead).
    Read(super::read::ReadError),
    /// The file at this path is not a PNG, or its chunks or its scene are
    /// damaged.
    Chunk(std::path::PathBuf, ChunkError),
}

impl std::fmt::Display for ReadSceneError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ReadSceneError::Read(e) => write!(f, "{e}\n  hint: {}", e.hint()),
            ReadSceneError::Chunk(path, e) => write!(f, "{}: {e}", path.display()),
        }
    }
}

impl std::error::Error for ReadSceneError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            ReadSceneError::Read(e) => Some(e),
            ReadSceneError::Chunk(_, e) => Some(e),
        }
    }
}

/// The scene text embedded in the bytes of a PNG file, if there is one.
///
/// A PNG file is an 8-byte signature followed by *chunks*, each
///
/// ```text
/// length (4 bytes, big-endian) | type (4 ASCII letters) | data (length bytes) | CRC-32 (4 bytes)
/// ```
///
/// up to the `IEND` chunk. The walk reads each chunk's length and type,
/// skips what it does not need (`IHDR`, `IDAT`, ...) and looks into every
/// `iTXt` chunk, so the scene is found wherever it is: Light Lab writes it
/// before the picture data, other programs may move it after. The first
/// `iTXt` chunk whose keyword is [`KEYWORD`] is the scene: its CRC must
/// match (the CRC-32 of its type and data), and its text is inflated when
/// it is compressed, at most [`MAX_EMBEDDED_SCENE_BYTES`] of it. The walk
/// ends there (the rest of the file is not needed: a scene whose checksum
/// matches is whole), or at `IEND` with no scene. Only the scene chunk's
/// CRC is checked: the other chunks are the picture's, which is not read.
///
/// # Errors
/// Not a PNG; a chunk running past the end of the bytes, or no `IEND`
/// (a truncated file) before the scene; a damaged scene chunk; a scene over
/// the bound.
pub fn scene_in(bytes: &[u8]) -> Result<Option<String>, ChunkError> {
    let Some(mut rest) = bytes.strip_prefix(&PNG_SIGNATURE) else {
        return Err(ChunkError::NotPng);
    };
    loop {
        let Some((header, after)) = rest.split_first_chunk::<8>() else {
            return Err(ChunkError::NoEnd);
        };
        let [l0, l1, l2, l3, t0, t1, t2, t3] = *header;
        let kind = [t0, t1, t2, t3];
        let name = chunk_name(kind);
        // A chunk is at most 2^31 - 1 bytes (PNG specification, 5.3).
        let len = u32::from_be_bytes([l0, l1, l2, l3]);
        let Some((data, after)) = usize::try_from(len)
            .ok()
            .filter(|&n| len <= 0x7fff_ffff && n.saturating_add(4) <= after.len())
            .map(|n| after.split_at(n))
        else {
            return Err(ChunkError::PastTheEnd(name));
        };
        let Some((crc, after)) = after.split_first_chunk::<4>() else {
            return Err(ChunkError::PastTheEnd(name));
        };
        rest = after;
        match &kind {
            b"IEND" => return Ok(None),
            b"iTXt" => {
                // The keyword and its terminating zero byte.
                let Some(after_keyword) = data
                    .strip_prefix(KEYWORD.as_bytes())
                    .and_then(|d| d.strip_prefix(&[0]))
                else {
                    continue;
                };
                let mut h = crc32fast::Hasher::new();
                h.update(&kind);
                h.update(data);
                if h.finalize() != u32::from_be_bytes(*crc) {
                    return Err(ChunkError::Checksum);
                }
                return itxt_text(after_keyword).map(Some);
            }
            _ => {}
        }
    }
}

/// Why the scene embedded in a PNG's bytes cannot be read ([`scene_in`]).
/// Its `Display` is the message the user sees (after the file's path).
#[derive(Debug)]
pub enum ChunkError {
    /// The bytes do not start with the PNG signature.
    NotPng,
    /// The file ends before its `IEND` chunk: it was cut short.
    NoEnd,
    /// This chunk (its type, see `chunk_name`) runs past the end of the
    /// file.
    PastTheEnd(String),
    /// The scene chunk's CRC does not match its bytes.
    Checksum,
    /// The scene chunk is too short to hold its header fields.
    TooShort,
    /// The scene is larger than [`MAX_EMBEDDED_SCENE_BYTES`].
    TooLarge(SceneSize),
    /// The compressed scene cannot be inflated.
    Inflate(std::io::Error),
    /// A compression method other than 0 (zlib).
    UnknownMethod(u8),
    /// A compression flag other than 0 (plain) or 1 (compressed).
    UnknownFlag(u8),
    /// The scene is not UTF-8 text; this byte is the first invalid one.
    NotUtf8 {
        /// The offset of the first byte that is not valid UTF-8.
        byte: usize,
    },
}

/// How large an embedded scene over the bound is, for its message.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SceneSize {
    /// Stored uncompressed: its size in bytes.
    Stored(u64),
    /// Compressed: more than the bound once inflated (inflating stops
    /// there).
    InflatesPastTheBound,
}

impl std::fmt::Display for ChunkError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let limit_mib = MAX_EMBEDDED_SCENE_BYTES / MIB;
        match self {
            Self::NotPng => f.write_str(
                "not a PNG file (it does not start with the PNG signature)\n  \
                 hint: only PNG pictures exported by Light Lab carry a scene",
            ),
            Self::NoEnd => f.write_str(
                "damaged PNG: the file ends before its last chunk (IEND); it was probably cut short",
            ),
            Self::PastTheEnd(name) => write!(
                f,
                "damaged PNG: chunk {name} runs past the end of the file; it was probably cut short"
            ),
            Self::Checksum => f.write_str(
                "the embedded scene is damaged (its checksum does not match); \
                 the file was changed after Light Lab wrote it; export the picture again",
            ),
            Self::TooShort => {
                f.write_str("the embedded scene is damaged (its text chunk is too short)")
            }
            Self::TooLarge(size) => {
                let size = match size {
                    SceneSize::Stored(bytes) => human_size(*bytes),
                    SceneSize::InflatesPastTheBound => {
                        format!("more than {limit_mib} MiB when unpacked")
                    }
                };
                write!(
                    f,
                    "the embedded scene is {size}; Light Lab reads embedded scenes up to \
                     {limit_mib} MiB (docs/limits.md)"
                )
            }
            Self::Inflate(e) => write!(
                f,
                "the embedded scene is damaged (its compressed text cannot be unpacked: {e})"
            ),
            Self::UnknownMethod(m) => write!(
                f,
                "the embedded scene is damaged (unknown compression method {m})"
            ),
            Self::UnknownFlag(flag) => write!(
                f,
                "the embedded scene is damaged (unknown compression flag {flag})"
            ),
            Self::NotUtf8 { byte } => write!(
                f,
                "the embedded scene is damaged (it is not UTF-8 text: byte {byte} is not \
                 valid UTF-8)"
            ),
        }
    }
}

impl std::error::Error for ChunkError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Inflate(e) => Some(e),
            _ => None,
        }
    }
}

/// A chunk type for a message: its four letters, or hex when they are not
/// ASCII letters (a damaged file).
fn chunk_name(kind: [u8; 4]) -> String {
    if kind.iter().all(u8::is_ascii_alphabetic) {
        kind.iter().map(|&b| char::from(b)).collect()
    } else {
        format!("0x{:08x}", u32::from_be_bytes(kind))
    }
}

/// The text of an `iTXt` chunk's data after `keyword\0`:
///
/// ```text
/// compression flag (0 or 1) | method (0: zlib) | language\0 | translated keyword\0 | text
/// ```
fn itxt_text(data: &[u8]) -> Result<String, ChunkError> {
    let [flag, method, rest @ ..] = data else {
        return Err(ChunkError::TooShort);
    };
    let mut fields = rest.splitn(3, |&b| b == 0);
    let (Some(_language), Some(_translated), Some(text)) =
        (fields.next(), fields.next(), fields.next())
    else {
        return Err(ChunkError::TooShort);
    };
    let limit = MAX_EMBEDDED_SCENE_BYTES;
    let bytes = match (flag, method) {
        (0, _) => {
            if text.len() as u64 > limit {
                return Err(ChunkError::TooLarge(SceneSize::Stored(text.len() as u64)));
            }
            text.to_vec()
        }
        (1, 0) => {
            // Inflate at most one byte more than the bound: a "zip bomb"
            // stops there instead of filling the memory.
            let mut out = Vec::new();
            flate2::read::ZlibDecoder::new(text)
                .take(limit + 1)
                .read_to_end(&mut out)
                .map_err(ChunkError::Inflate)?;
            if out.len() as u64 > limit {
                return Err(ChunkError::TooLarge(SceneSize::InflatesPastTheBound));
            }
            out
        }
        (1, m) => return Err(ChunkError::UnknownMethod(*m)),
        (f, _) => return Err(ChunkError::UnknownFlag(*f)),
    };
    let mut text = String::from_utf8(bytes).map_err(|e| ChunkError::NotUtf8 {
        byte: e.utf8_error().valid_up_to(),
    })?;
    if text.starts_with(BOM) {
        text.drain(..BOM.len());
    }
    Ok(text)
}

/// True when `path` looks like a PNG file (by its extension).
#[must_use]
pub fn is_png(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("png"))
}
