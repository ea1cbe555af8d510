//! Reading a file a student was sent, safely.
//!
//! `std::fs::read_to_string(path)` trusts the path: given `/dev/zero` it
//! reads forever, given a named pipe (FIFO) it waits forever for a writer,
//! and given a 4 GB file it tries to hold all of it in memory. A scene,
//! lesson, OBJ or PNG can come from anywhere (an e-mail, a USB stick, a
//! shared folder), so every file Light Lab reads goes through this module:
//!
//! 1. **Ask before opening.** [`std::fs::metadata`] follows symbolic links
//!    and says what the path names *without opening it*. Anything but a
//!    regular file (a directory, a device such as `/dev/zero`, a pipe, a
//!    socket) is refused right there, so a pipe never gets the chance to
//!    block.
//! 2. **Refuse what is too large, twice.** The length the file system
//!    reports is checked against a limit; then the read itself is bounded
//!    with [`Read::take`]`(limit + 1)`, because a length can lie (files in
//!    `/proc` report 0, a file can grow while it is read). Reading one byte
//!    more than the limit is how "exactly at the limit" is told apart from
//!    "over it" without reading the rest.
//! 3. **Text is UTF-8, said precisely.** Invalid UTF-8 is reported with the
//!    byte offset (and the line and column) of the first bad byte, and a
//!    UTF-8 byte order mark (which some Windows editors write) is dropped.
//!
//! The limits are public constants so that the messages, the tests and the
//! documentation (`docs/limits.md`) name the same numbers.

use super::LoadError;
use std::fmt;
use std::io::Read;
use std::path::{Path, PathBuf};

/// One mebibyte (2^20 bytes), the unit of every limit here.
pub const MIB: u64 = 1024 * 1024;

/// The largest scene or lesson file Light Lab reads: 8 MiB. The largest
/// scene shipped is a few kilobytes; a file a thousand times larger is
/// surely not a scene (or is one no classroom machine should parse).
pub const MAX_SCENE_BYTES: u64 = 8 * MIB;

/// The largest OBJ file a scene may name: 64 MiB, about a million
/// triangles as text, far more than a teaching scene needs.
pub const MAX_OBJ_BYTES: u64 = 64 * MIB;

/// The largest PNG file read for its embedded scene: 64 MiB (a 8K picture
/// compresses to much less).
pub const MAX_PNG_BYTES: u64 = 64 * MIB;

/// The largest scene embedded in a PNG, counted after it is unpacked
/// (inflated): 8 MiB, the same as a scene file. A few kilobytes of
/// compressed data can inflate to gigabytes (a "zip bomb"); unpacking stops
/// one byte past this bound.
pub const MAX_EMBEDDED_SCENE_BYTES: u64 = 8 * MIB;

/// The UTF-8 byte order mark, dropped from the start of a text file.
pub const BOM: &str = "\u{feff}";

/// Why a file could not be read.
#[derive(Debug)]
pub struct ReadError {
    /// The path as the user gave it.
    pub path: PathBuf,
    /// What went wrong.
    pub kind: ReadErrorKind,
    /// What the file was meant to be, e.g. "scene file" (used in messages).
    pub what: String,
}

/// What went wrong when reading a file.
#[derive(Debug)]
pub enum ReadErrorKind {
    /// The operating system said no (missing file, no permission, a
    /// symbolic link loop...).
    Io(std::io::Error),
    /// The path names a directory.
    Directory,
    /// The path names something that is neither a file nor a directory: a
    /// device, a pipe or a socket. The text says which.
    NotAFile(&'static str),
    /// The file is larger than `limit` bytes. `len` is its size when the
    /// file system knew it (`None`: the read went past the limit).
    TooLarge {
        /// The reported size, if it is above the limit.
        len: Option<u64>,
        /// The limit in bytes.
        limit: u64,
    },
    /// The file is a PNG picture, not text.
    Png,
    /// The bytes are not UTF-8: the first bad byte is at `offset` (0-based),
    /// on `line` and `col` (1-based, col in characters).
    NotUtf8 {
        /// Byte offset in the file of the first invalid byte.
        offset: usize,
        /// Its 1-based line.
        line: usize,
        /// Its 1-based column, in characters.
        col: usize,
    },
}

/// `bytes` as a short size for people: "9.0 MiB", "512 bytes".
#[must_use]
pub fn human_size(bytes: u64) -> String {
    if bytes < 1024 {
        format!("{bytes} bytes")
    } else if bytes < MIB {
        format!("{:.1} KiB", bytes as f64 / 1024.0)
    } else if bytes < 1024 * MIB {
        format!("{:.1} MiB", bytes as f64 / MIB as f64)
    } else {
        format!("{:.1} GiB", bytes as f64 / (1024 * MIB) as f64)
    }
}

/// A limit as people write it: "8 MiB" (whole mebibytes without decimals).
fn limit_text(limit: u64) -> String {
    if limit >= MIB && limit.is_multiple_of(MIB) {
        format!("{} MiB", limit / MIB)
    } else {
        human_size(limit)
    }
}

impl ReadError {
    fn new(path: &Path, what: &str, kind: ReadErrorKind) -> Self {
        Self {
            path: path.to_path_buf(),
            kind,
            what: what.to_string(),
        }
    }

    /// What is wrong, without the file name (it is printed before it).
    #[must_use]
    pub fn message(&self) -> String {
        match &self.kind {
            ReadErrorKind::Io(_) | ReadErrorKind::Directory | ReadErrorKind::NotAFile(_) => {
                format!("cannot read the file: {}", self.reason())
            }
            ReadErrorKind::Png => format!(
                "this is a PNG picture; open it with `lightlab open {}`",
                self.path.display()
            ),
            ReadErrorKind::TooLarge { .. } | ReadErrorKind::NotUtf8 { .. } => self.reason(),
        }
    }

    /// Why, in a few words that fit after "cannot read FILE: " (for a
    /// message about a file another file names, such as a scene's OBJ).
    #[must_use]
    pub fn reason(&self) -> String {
        let what = &self.what;
        match &self.kind {
            ReadErrorKind::Io(e) => e.to_string(),
            ReadErrorKind::Directory => "it is a directory".into(),
            ReadErrorKind::NotAFile(kind) => {
                format!("it is a device or pipe, not a file ({kind})")
            }
            ReadErrorKind::TooLarge { len, limit } => {
                let size =
                    len.map_or_else(|| format!("more than {}", limit_text(*limit)), human_size);
                format!(
                    "the file is {size}; Light Lab reads {what}s up to {} (docs/limits.md)",
                    limit_text(*limit)
                )
            }
            ReadErrorKind::Png => "it is a PNG picture, not text".into(),
            ReadErrorKind::NotUtf8 { offset, .. } => format!(
                "the file is not UTF-8 text: byte {offset} (counting from 0) is not valid UTF-8"
            ),
        }
    }

    /// How to fix it.
    #[must_use]
    pub fn hint(&self) -> String {
        let what = &self.what;
        match &self.kind {
            ReadErrorKind::Io(e) => match e.kind() {
                std::io::ErrorKind::NotFound => {
                    "check the path (a relative path starts in the folder Light Lab was started from)"
                        .into()
                }
                std::io::ErrorKind::PermissionDenied => {
                    "you are not allowed to read this file; copy it somewhere of your own".into()
                }
                _ => "check the path and that the file is a text file".into(),
            },
            ReadErrorKind::Directory => format!("give the path of a {what} inside it"),
            ReadErrorKind::NotAFile(_) => format!(
                "give the path of a {what} saved on disk; Light Lab does not read devices, pipes or sockets"
            ),
            ReadErrorKind::TooLarge { .. } => {
                format!("check that this is the right file; a {what} is much smaller")
            }
            ReadErrorKind::Png => {
                "a PNG exported by Light Lab carries its scene; `lightlab check` checks it".into()
            }
            ReadErrorKind::NotUtf8 { .. } => format!(
                "a {what} is plain text: save it as UTF-8 from a text editor (not a word processor)"
            ),
        }
    }
}

impl fmt::Display for ReadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.path.display(), self.message())
    }
}

impl std::error::Error for ReadError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match &self.kind {
            ReadErrorKind::Io(e) => Some(e),
            _ => None,
        }
    }
}

impl From<ReadError> for LoadError {
    /// One error for the whole file at 1:1, or at the first bad byte when
    /// the file is not UTF-8 (so an editor jumps to it).
    fn from(e: ReadError) -> Self {
        let mut err = LoadError::whole_file(&e.path.display().to_string(), e.message(), &e.hint());
        if let ReadErrorKind::NotUtf8 { line, col, .. } = e.kind
            && let Some(d) = err.diagnostics.first_mut()
        {
            (d.line, d.col) = (line, col);
        }
        err
    }
}

/// What `meta` names, in words, when it is not a regular file or a
/// directory.
fn not_a_file(meta: &std::fs::Metadata) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        let t = meta.file_type();
        if t.is_char_device() {
            return "a character device";
        } else if t.is_block_device() {
            return "a block device";
        } else if t.is_fifo() {
            return "a named pipe";
        } else if t.is_socket() {
            return "a socket";
        }
    }
    let _ = meta;
    "not a regular file"
}

/// Checks what `meta` describes: a regular file of at most `limit` bytes.
fn check_kind(meta: &std::fs::Metadata, limit: u64) -> Result<(), ReadErrorKind> {
    if meta.is_dir() {
        Err(ReadErrorKind::Directory)
    } else if !meta.is_file() {
        Err(ReadErrorKind::NotAFile(not_a_file(meta)))
    } else if meta.len() > limit {
        Err(ReadErrorKind::TooLarge {
            len: Some(meta.len()),
            limit,
        })
    } else {
        Ok(())
    }
}

/// The bytes of the regular file at `path`, at most `limit` of them.
/// `what` names the file in messages ("scene file", "OBJ file"); write it
/// in the singular, the limit message adds the "s".
///
/// The path is checked with [`std::fs::metadata`] *before* it is opened
/// (symbolic links are followed), and the opened file is checked again
/// (the path could have been replaced in between). The read stops at
/// `limit + 1` bytes whatever the file system said its length was.
///
/// # Errors
/// A [`ReadError`] saying what the path is, or how large the file is, or
/// what the operating system said.
pub fn read_bytes(path: &Path, limit: u64, what: &str) -> Result<Vec<u8>, ReadError> {
    let fail = |kind| ReadError::new(path, what, kind);
    let meta = std::fs::metadata(path).map_err(|e| fail(ReadErrorKind::Io(e)))?;
    check_kind(&meta, limit).map_err(fail)?;
    let file = std::fs::File::open(path).map_err(|e| fail(ReadErrorKind::Io(e)))?;
    let meta = file.metadata().map_err(|e| fail(ReadErrorKind::Io(e)))?;
    check_kind(&meta, limit).map_err(fail)?;
    // The reported length is only a first guess for the buffer (capped, so
    // a wrong length cannot reserve much).
    let guess = usize::try_from(meta.len().min(limit)).unwrap_or(0);
    let mut bytes = Vec::with_capacity(guess);
    file.take(limit.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(|e| fail(ReadErrorKind::Io(e)))?;
    if bytes.len() as u64 > limit {
        return Err(fail(ReadErrorKind::TooLarge { len: None, limit }));
    }
    Ok(bytes)
}

/// The eight bytes every PNG file starts with.
pub const PNG_SIGNATURE: [u8; 8] = *b"\x89PNG\r\n\x1a\n";

/// `bytes` as text: UTF-8 with any byte order mark dropped. `path` and
/// `what` are for the message (see [`read_text`]); a PNG picture is named
/// as such rather than as "not UTF-8".
///
/// # Errors
/// A PNG, or bytes that are not UTF-8 (with the offset, line and column of
/// the first bad one).
pub fn text_from_bytes(path: &Path, bytes: Vec<u8>, what: &str) -> Result<String, ReadError> {
    match String::from_utf8(bytes) {
        Ok(mut text) => {
            if text.starts_with(BOM) {
                text.drain(..BOM.len());
            }
            Ok(text)
        }
        Err(e) => {
            let bytes = e.as_bytes();
            let kind = if bytes.starts_with(&PNG_SIGNATURE) {
                ReadErrorKind::Png
            } else {
                let offset = e.utf8_error().valid_up_to();
                // The prefix before the bad byte is valid UTF-8 by definition.
                let before = std::str::from_utf8(&bytes[..offset]).unwrap_or_default();
                let before = before.strip_prefix(BOM).unwrap_or(before);
                let line = before.matches('\n').count() + 1;
                let line_start = before.rfind('\n').map_or(0, |i| i + 1);
                let col = before[line_start..].chars().count() + 1;
                ReadErrorKind::NotUtf8 { offset, line, col }
            };
            Err(ReadError::new(path, what, kind))
        }
    }
}

/// The text of the regular file at `path`, at most `limit` bytes, as UTF-8
/// without a leading byte order mark. See [`read_bytes`] for what is
/// checked before and while reading.
///
/// ```
/// use lightlab::io::read::{read_text, MAX_SCENE_BYTES};
/// use std::path::Path;
///
/// let e = read_text(Path::new("/"), MAX_SCENE_BYTES, "scene file").unwrap_err();
/// assert!(e.to_string().contains("is a directory"));
/// ```
///
/// # Errors
/// As [`read_bytes`], and text that is not UTF-8 (see [`text_from_bytes`]).
pub fn read_text(path: &Path, limit: u64, what: &str) -> Result<String, ReadError> {
    text_from_bytes(path, read_bytes(path, limit, what)?, what)
}
