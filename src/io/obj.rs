//! Wavefront OBJ files, read with the `tobj` crate: only the geometry
//! (`v` and `f` lines; polygons are split into triangles as a fan).
//! Materials (`mtllib`) are ignored: the scene file gives the material.

use glam::Vec3;

/// The vertices and triangles of every model in an OBJ text, merged.
///
/// # Errors
/// A line `tobj` cannot read, or a file without any face.
pub fn parse_obj(text: &str) -> Result<(Vec<Vec3>, Vec<[u32; 3]>), String> {
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: false,
        ..Default::default()
    };
    let mut reader = std::io::BufReader::new(text.as_bytes());
    let (models, _) = tobj::load_obj_buf(&mut reader, &options, |_| {
        Err(tobj::LoadError::OpenFileFailed)
    })
    .map_err(|e| format!("not a readable OBJ file ({e})"))?;
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    for m in &models {
        let base = vertices.len() as u32;
        for p in m.mesh.positions.chunks_exact(3) {
            let v = Vec3::new(p[0], p[1], p[2]);
            if !v.is_finite() {
                return Err(format!(
                    "vertex {} (v line {}) is not finite: {:?}",
                    vertices.len(),
                    vertices.len() + 1,
                    p
                ));
            }
            vertices.push(v);
        }
        for t in m.mesh.indices.chunks_exact(3) {
            triangles.push([base + t[0], base + t[1], base + t[2]]);
        }
    }
    if triangles.is_empty() {
        return Err("the file has no faces (f lines)".into());
    }
    Ok((vertices, triangles))
}
