//! Golden images: every preset rendered at 96x72 and compared with
//! `tests/golden/<name>.png` (at most 1 code per channel apart).
//!
//! A missing golden file is written (and the test says so); set
//! `LIGHTLAB_BLESS=1` to rewrite all of them after an intended change. On a
//! mismatch the test writes `<name>.actual.png` and `<name>.diff.png` (the
//! absolute difference, amplified) next to the golden file.

use crate::util::{presets, root};
use lightlab::render::Renderer;
use std::path::Path;

const WIDTH: u32 = 96;
const HEIGHT: u32 = 72;
/// Largest allowed difference per channel, in display codes.
const TOLERANCE: u8 = 1;
/// How much the difference image amplifies each difference.
const AMPLIFY: u8 = 32;

fn bless() -> bool {
    std::env::var("LIGHTLAB_BLESS").is_ok_and(|v| v == "1")
}

fn save_rgb(path: &Path, width: u32, height: u32, rgb: Vec<u8>) {
    image::RgbImage::from_raw(width, height, rgb)
        .expect("buffer size matches")
        .save(path)
        .unwrap_or_else(|e| panic!("cannot write {}: {e}", path.display()));
}

/// Renders `scene` as display RGB bytes.
fn render_rgb(name: &str, scene: &lightlab::scene::Scene) -> Vec<u8> {
    let frame = Renderer::new(0).render(scene, WIDTH, HEIGHT).clone();
    assert_eq!(
        frame.stats.non_finite, 0,
        "{name}: NaN or infinity caught in the frame"
    );
    assert_eq!(frame.rgba.len(), (WIDTH * HEIGHT * 4) as usize);
    assert!(frame.rgba.chunks(4).all(|p| p[3] == 255), "alpha is 255");
    frame
        .rgba
        .chunks(4)
        .flat_map(|p| [p[0], p[1], p[2]])
        .collect()
}

/// Compares one preset with its golden image in `dir`; returns a failure
/// message. With `write` (or when the golden file is missing) the golden
/// file is written instead.
fn check_golden(
    name: &str,
    scene: &lightlab::scene::Scene,
    dir: &Path,
    write: bool,
) -> Option<String> {
    let rgb = render_rgb(name, scene);
    let golden = dir.join(format!("{name}.png"));
    if write || !golden.exists() {
        save_rgb(&golden, WIDTH, HEIGHT, rgb);
        println!("golden: wrote {}", golden.display());
        return None;
    }
    let expected = image::open(&golden)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", golden.display()))
        .to_rgb8();
    if expected.dimensions() != (WIDTH, HEIGHT) {
        return Some(format!(
            "{name}: golden image is {:?}, expected {WIDTH}x{HEIGHT}",
            expected.dimensions()
        ));
    }
    let mut differing = 0usize;
    let mut max_diff = 0u8;
    let mut diff = Vec::with_capacity(rgb.len());
    for (px_a, px_e) in rgb.chunks(3).zip(expected.as_raw().chunks(3)) {
        let mut over = false;
        for (&a, &e) in px_a.iter().zip(px_e) {
            let d = a.abs_diff(e);
            max_diff = max_diff.max(d);
            over |= d > TOLERANCE;
            diff.push(d.saturating_mul(AMPLIFY));
        }
        differing += usize::from(over);
    }
    if differing == 0 {
        return None;
    }
    let actual_path = dir.join(format!("{name}.actual.png"));
    let diff_path = dir.join(format!("{name}.diff.png"));
    save_rgb(&actual_path, WIDTH, HEIGHT, rgb);
    save_rgb(&diff_path, WIDTH, HEIGHT, diff);
    Some(format!(
        "{name}: {differing} pixels differ by more than {TOLERANCE} (max difference {max_diff}); \
         see {} and {} (run with LIGHTLAB_BLESS=1 to accept)",
        actual_path.display(),
        diff_path.display()
    ))
}

#[test]
fn golden_images_of_every_preset() {
    let dir = root().join("tests/golden");
    std::fs::create_dir_all(&dir).expect("tests/golden can be created");
    let failures: Vec<String> = presets()
        .into_iter()
        .filter_map(|(name, path)| check_golden(&name, &crate::util::load(&path), &dir, bless()))
        .collect();
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn golden_comparison_detects_a_change() {
    // The comparison itself must be able to fail: with a reference image of
    // the default scene, a darker material differs from it, and the
    // actual and difference images are written.
    let scratch = crate::util::temp_path("golden", "dir");
    std::fs::create_dir_all(&scratch).expect("scratch dir");
    let scene = crate::util::preset("default");
    save_rgb(
        &scratch.join("default.png"),
        WIDTH,
        HEIGHT,
        render_rgb("default", &scene),
    );
    assert_eq!(check_golden("default", &scene, &scratch, false), None);
    let mut darker = scene.clone();
    darker.materials[0].kd = 0.2;
    let failure = check_golden("default", &darker, &scratch, false);
    let wrote_actual = scratch.join("default.actual.png").exists();
    let wrote_diff = scratch.join("default.diff.png").exists();
    let _ = std::fs::remove_dir_all(&scratch);
    let failure = failure.expect("a changed material must not match the reference");
    assert!(failure.contains("pixels differ"), "{failure}");
    assert!(failure.contains("max difference"), "{failure}");
    assert!(wrote_actual && wrote_diff);
}

#[test]
fn golden_images_of_surface_presets_in_each_shading_frequency() {
    // Meshes and tessellations in flat, Gouraud and Phong shading: the
    // three images of each preset must differ from each other, and each
    // must match its golden file.
    use lightlab::scene::ShadingMode;
    let dir = root().join("tests/golden");
    std::fs::create_dir_all(&dir).expect("tests/golden can be created");
    let mut failures = Vec::new();
    for name in ["mesh-coarse", "mesh-fine", "parametric", "surfaces"] {
        let base = crate::util::preset(name);
        let mut images = Vec::new();
        for mode in ShadingMode::ALL {
            let mut scene = base.clone();
            scene.render.shading = mode;
            let tag = format!("{name}-{}", mode.name());
            failures.extend(check_golden(&tag, &scene, &dir, bless()));
            images.push(render_rgb(&tag, &scene));
        }
        assert!(
            images[0] != images[1],
            "{name}: flat and Gouraud look alike"
        );
        assert!(
            images[1] != images[2],
            "{name}: Gouraud and Phong look alike"
        );
        assert!(images[0] != images[2], "{name}: flat and Phong look alike");
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
