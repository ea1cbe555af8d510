//! Wavefront OBJ files, read with the `tobj` crate: only the geometry
//! (`v` and `f` lines; polygons are split into triangles as a fan).
//! Materials (`mtllib`) are ignored: the scene file gives the material.
//!
//! Two things are done before `tobj` sees the text:
//!
//! * A UTF-8 byte order mark is dropped. `tobj` splits lines at white
//!   space, and U+FEFF is not white space, so the first line would start
//!   with the word `\u{feff}v` and the first vertex would be lost.
//! * Polyline (`l`) lines are dropped. `tobj` reads `l` lines as faces, so
//!   `l 1 2 3` would become a triangle, and with `triangulate` it "blows up"
//!   points and two-vertex lines into zero-area triangles. Light Lab shades
//!   surfaces only: a file of points and lines has nothing to shade and is
//!   refused ("the file has no faces").

use glam::Vec3;

/// Why an OBJ text gives no mesh ([`parse_obj`]). Its `Display` is the
/// message, which the scene loader puts after the OBJ file's name.
#[derive(Debug)]
pub enum ObjError {
    /// `tobj` could not read the text (a malformed line, a bad index...).
    Unreadable(tobj::LoadError),
    /// A vertex with a coordinate that is NaN or infinite.
    NotFinite {
        /// The vertex's index, from 0 (its `v` line is `index + 1`).
        index: usize,
        /// Its coordinates as read.
        position: [f32; 3],
    },
    /// No `f` line: nothing to shade.
    NoFaces,
}

impl std::fmt::Display for ObjError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Unreadable(e) => write!(f, "not a readable OBJ file ({e})"),
            Self::NotFinite { index, position } => write!(
                f,
                "vertex {index} (v line {}) is not finite: {position:?}",
                index + 1
            ),
            Self::NoFaces => f.write_str("the file has no faces (f lines)"),
        }
    }
}

impl std::error::Error for ObjError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Unreadable(e) => Some(e),
            _ => None,
        }
    }
}

/// `text` without a byte order mark and with every `l` line blanked (kept
/// as an empty line, so the line count stays the same).
fn faces_only(text: &str) -> String {
    let text = text.strip_prefix(super::read::BOM).unwrap_or(text);
    let mut out = String::with_capacity(text.len());
    for line in text.split_inclusive('\n') {
        if line.split_whitespace().next() == Some("l") {
            if line.ends_with('\n') {
                out.push('\n');
            }
        } else {
            out.push_str(line);
        }
    }
    out
}

/// The vertices and triangles of every model in an OBJ text, merged.
///
/// # Errors
/// A line `tobj` cannot read, or a file without any face (`f` line with at
/// least three vertices).
pub fn parse_obj(text: &str) -> Result<(Vec<Vec3>, Vec<[u32; 3]>), ObjError> {
    // Every field is given today; `..Default::default()` keeps this
    // compiling when a `tobj` feature adds one.
    #[allow(clippy::needless_update)]
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: false,
        // Points and two-vertex faces are not surfaces: skip them rather
        // than turning them into zero-area triangles.
        ignore_points: true,
        ignore_lines: true,
        ..Default::default()
    };
    let text = faces_only(text);
    let mut reader = std::io::BufReader::new(text.as_bytes());
    let (models, _) = tobj::load_obj_buf(&mut reader, &options, |_| {
        Err(tobj::LoadError::OpenFileFailed)
    })
    .map_err(ObjError::Unreadable)?;
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    for m in &models {
        let base = vertices.len() as u32;
        for p in m.mesh.positions.chunks_exact(3) {
            let v = Vec3::new(p[0], p[1], p[2]);
            if !v.is_finite() {
                return Err(ObjError::NotFinite {
                    index: vertices.len(),
                    position: [p[0], p[1], p[2]],
                });
            }
            vertices.push(v);
        }
        for t in m.mesh.indices.chunks_exact(3) {
            triangles.push([base + t[0], base + t[1], base + t[2]]);
        }
    }
    if triangles.is_empty() {
        return Err(ObjError::NoFaces);
    }
    Ok((vertices, triangles))
}
