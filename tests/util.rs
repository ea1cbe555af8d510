//! Helpers shared by the test modules: paths, presets, scenes built in code.

use glam::Vec3;
use lightlab::scene::{Camera, Effects, Light, Material, Object, RenderSettings, Scene, Shape};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

/// The crate's root directory.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Every preset in `assets/scenes/*.toml`, as (file stem, path), sorted.
pub fn presets() -> Vec<(String, PathBuf)> {
    let dir = root().join("assets/scenes");
    let mut out: Vec<(String, PathBuf)> = std::fs::read_dir(&dir)
        .expect("assets/scenes exists")
        .map(|e| e.expect("directory entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .map(|p| {
            let stem = p
                .file_stem()
                .expect("file stem")
                .to_string_lossy()
                .into_owned();
            (stem, p)
        })
        .collect();
    out.sort();
    assert!(
        out.len() >= 5,
        "expected the preset scenes in {}",
        dir.display()
    );
    out
}

/// Loads a scene file that must be valid.
pub fn load(path: &Path) -> Scene {
    match lightlab::io::load_scene(path) {
        Ok(l) => l.scene,
        Err(e) => panic!("{} should load:\n{e}", path.display()),
    }
}

/// `assets/scenes/<name>.toml`, loaded.
pub fn preset(name: &str) -> Scene {
    load(&root().join("assets/scenes").join(format!("{name}.toml")))
}

/// A unique path in the system's temporary directory.
pub fn temp_path(tag: &str, ext: &str) -> PathBuf {
    static COUNTER: AtomicUsize = AtomicUsize::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.subsec_nanos());
    std::env::temp_dir().join(format!(
        "lightlab-test-{}-{tag}-{n}-{nanos}.{ext}",
        std::process::id()
    ))
}

/// Removes a file when dropped (so a failing test leaves no litter).
pub struct TempFile(pub PathBuf);

impl Drop for TempFile {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

/// A white material (`color = specular = [1, 1, 1]`).
pub fn white(ka: f32, kd: f32, ks: f32, n: f32) -> Material {
    Material::new("white", ka, kd, ks, n)
}

/// The plane z = 0 (coefficients `[0, 0, 1, 0]`, geometric normal +z)
/// seen from `eye` (at negative z, so the face-forwarded N is (0, 0, -1)),
/// the camera looking at the origin S.
pub fn plane_scene(eye: Vec3, material: Material, lights: Vec<Light>) -> Scene {
    Scene {
        camera: Camera {
            eye,
            target: Vec3::ZERO,
            up: Vec3::Y,
            fov_y: 40.0,
        },
        render: RenderSettings::default(),
        effects: Effects::default(),
        materials: vec![material],
        lights,
        objects: vec![Object {
            name: None,
            shape: Shape::Plane {
                coefficients: [0.0, 0.0, 1.0, 0.0],
            },
            material: 0,
        }]
        .into(),
    }
}

/// Moves every point light of `scene` by `by` (a light's drag).
pub fn move_point_lights(scene: &mut Scene, by: Vec3) {
    for l in &mut scene.lights {
        if let lightlab::scene::LightKind::Point { position, .. } = &mut l.kind {
            *position += by;
        }
    }
}

/// Asserts two floats agree within `tol`.
#[track_caller]
pub fn close(actual: f32, expected: f32, tol: f32) {
    assert!(
        (actual - expected).abs() <= tol,
        "expected {expected}, got {actual} (tolerance {tol})"
    );
}

/// Asserts two vectors agree within `tol` per component.
#[track_caller]
pub fn close3(actual: impl Into<Vec3>, expected: impl Into<Vec3>, tol: f32) {
    let (a, e) = (actual.into(), expected.into());
    assert!(
        (a - e).abs().max_element() <= tol,
        "expected {e}, got {a} (tolerance {tol})"
    );
}

/// A frame of the scalar reference path, whose bytes are the probe's bit
/// for bit (the fast path, the default, is within one code of them).
pub fn scalar_frame(scene: &Scene, width: u32, height: u32) -> lightlab::render::Frame {
    lightlab::render::Renderer::with_path(2, lightlab::render::RenderPath::Scalar)
        .render(scene, width, height)
        .clone()
}

/// Asserts that two display colours are at most one code apart per channel.
#[track_caller]
pub fn within_one_code(a: [u8; 3], b: [u8; 3], what: &str) {
    assert!(
        a.iter().zip(&b).all(|(x, y)| x.abs_diff(*y) <= 1),
        "{what}: {a:?} and {b:?} differ by more than one code"
    );
}

/// Runs the `lightlab` binary with `args`, types `input` on its standard
/// input, and returns its exit status and standard output (a terminal
/// session: the quiz, the worksheet).
pub fn run_typed(args: &[&std::ffi::OsStr], input: &str) -> (std::process::ExitStatus, String) {
    use std::io::Write;
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_lightlab"))
        .args(args)
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .spawn()
        .expect("runs");
    child
        .stdin
        .take()
        .expect("stdin")
        .write_all(input.as_bytes())
        .expect("write");
    let out = child.wait_with_output().expect("finishes");
    (
        out.status,
        String::from_utf8_lossy(&out.stdout).into_owned(),
    )
}
