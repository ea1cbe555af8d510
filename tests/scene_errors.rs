//! Scene validation (docs/scene-format.md section 1): one bad fixture per rule, each with
//! the exact `FILE:LINE:COL: error: ...` it must produce; warnings; and the
//! round trip scene -> TOML -> scene.

use crate::util::{presets, root};
use lightlab::io::{self, LoadError, Loaded, Severity, parse_scene, scene_to_toml};
use std::path::PathBuf;

fn fixture(dir: &str, name: &str) -> PathBuf {
    root()
        .join("tests/fixtures")
        .join(dir)
        .join(format!("{name}.toml"))
}

fn load_bad(name: &str) -> (PathBuf, LoadError) {
    let path = fixture("bad", name);
    assert!(path.exists(), "missing fixture {}", path.display());
    match io::load_scene(&path) {
        Ok(l) => panic!(
            "{} must not load (it loaded with {} warnings)",
            path.display(),
            l.warnings.len()
        ),
        Err(e) => (path, e),
    }
}

/// The fixture `bad/<name>.toml` fails with exactly one error, at
/// `line:col`, whose message contains `message`.
fn check_bad(name: &str, line: usize, col: usize, message: &str) {
    let (path, err) = load_bad(name);
    let errors: Vec<_> = err.errors().collect();
    assert_eq!(
        errors.len(),
        1,
        "{name}: expected exactly one error, got:\n{err}"
    );
    let e = errors[0];
    let prefix = format!("{}:{line}:{col}: error: ", path.display());
    let text = e.to_string();
    assert!(
        text.starts_with(&prefix),
        "{name}: expected the error at {line}:{col}, got:\n{text}"
    );
    assert!(
        e.message.contains(message),
        "{name}: expected the message to contain {message:?}, got:\n{text}"
    );
    assert_eq!((e.line, e.col), (line, col));
    assert_eq!(e.severity, Severity::Error);
    assert_eq!(e.file, path.display().to_string());
    assert!(!e.hint.is_empty(), "{name}: every error says how to fix it");
    // The whole report (what the CLI prints) has the same first line.
    assert!(err.to_string().starts_with(&prefix));
}

macro_rules! bad_fixtures {
    ($($name:ident: $line:literal : $col:literal, $msg:literal;)*) => {
        /// Every fixture the table covers.
        const BAD_FIXTURES: &[&str] = &[$(stringify!($name)),*];
        $(
            #[test]
            fn $name() {
                check_bad(stringify!($name), $line, $col, $msg);
            }
        )*
    };
}

bad_fixtures! {
    // Unknown keys: serde points at the key itself.
    unknown_key_top: 9:2, "unknown field `rendering`";
    unknown_key_material: 25:1, "unknown field `shininess`";
    unknown_key_light: 33:53, "unknown field `radius`";
    // Types and shapes.
    wrong_type: 21:6, "invalid type: string \"0.1\", expected f64";
    wrong_length: 4:10, "invalid length 2, expected an array of length 3";
    // Too many values: refused like too few, at the first extra value.
    too_long_eye: 4:26, "invalid length 4, expected an array of length 3 (a position); the extra values start here";
    too_long_mixed: 5:26, "invalid length 6, expected an array of length 3 (a position)";
    rgba_colour: 19:28, "invalid length 4, expected an array of length 3 (a colour)";
    plane_five_coefficients: 39:47, "invalid length 5, expected an array of length 4 (plane coefficients)";
    missing_key: 18:1, "missing field `kd`";
    // Non-finite numbers (1e39 is finite in f64 but overflows f32).
    nan_number: 22:6, "kd = nan is not a finite number";
    inf_number: 30:54, "intensity = inf is not a finite number";
    overflow_f32: 36:47, "radius = 1e39 is not a finite number";
    // Positive in f64 but 0 in f32 (whose smallest normal number is 1.18e-38).
    radius_underflow_f32: 36:47, "radius = 1e-46 is too small for single-precision floats";
    fov_underflow_f32: 7:10, "fov_y = 1e-46 is too small for single-precision floats";
    // Signs and ranges.
    negative_colour: 19:18, "color[1] = -0.2 is negative; color[1] must be >= 0";
    negative_intensity: 33:48, "intensity = -0.8 is negative; intensity must be >= 0";
    ka_out_of_range: 21:6, "ka = 1.4 is out of range; ka must be in [0, 1]";
    kd_out_of_range: 22:6, "kd = -0.1 is out of range; kd must be in [0, 1]";
    ks_out_of_range: 23:6, "ks = 1.5 is out of range; ks must be in [0, 1]";
    kr_out_of_range: 25:6, "kr = 2 is out of range; kr must be in [0, 1]";
    kt_out_of_range: 25:6, "kt = -0.5 is out of range; kt must be in [0, 1]";
    n_below_one: 24:6, "n = 0.5 is out of range; n must be >= 1";
    ior_not_positive: 25:7, "ior = 0 must be > 0";
    radius_zero: 36:47, "radius = 0 must be > 0";
    fov_out_of_range: 7:10, "fov_y = 180 is out of range; fov_y must be in (0, 180) degrees";
    max_depth_out_of_range: 16:13, "max_depth = 65 is out of range; max_depth must be in [0, 64]";
    // Directions.
    zero_direction: 30:71, "direction = [0, 0, 0] has length zero";
    zero_plane_normal: 39:26, "plane normal (A, B, C) = [0, 0, 0] has length zero";
    eye_is_target: 5:10, "camera eye and target are the same point";
    up_parallel: 6:10, "camera up is parallel to the view direction";
    up_zero: 6:10, "camera up = [0, 0, 0] is the zero vector, so 'up' on screen is undefined";
    // References and light entries.
    undefined_material: 36:63, "material \"blue\" is not defined";
    light_no_kind: 26:1, "exactly one of ambient, directional, point (found 0)";
    light_two_kinds: 26:1, "exactly one of ambient, directional, point (found 2)";
    directional_no_direction: 30:15, "a directional light needs a direction";
    point_no_position: 33:9, "a point light needs a position";
    attenuation_zero: 33:95, "attenuation = [0, 0, 0] would divide by zero";
    // Names.
    bad_model: 10:12, "model = \"cook-torrance\" is not a lighting model";
    bad_transfer: 11:12, "transfer = \"gamma\" is not a display transfer";
    bad_term: 12:24, "\"glossy\" is not a term of the Phong model";
}

#[test]
fn every_bad_fixture_is_tested() {
    let dir = root().join("tests/fixtures/bad");
    let mut on_disk: Vec<String> = std::fs::read_dir(&dir)
        .expect("fixtures dir")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .map(|p| p.file_stem().expect("stem").to_string_lossy().into_owned())
        .collect();
    on_disk.sort();
    let mut covered: Vec<String> = BAD_FIXTURES.iter().map(|s| (*s).to_string()).collect();
    covered.extend(["three_errors".to_string(), "syntax_error".to_string()]);
    covered.sort();
    assert_eq!(on_disk, covered);
}

#[test]
fn the_base_fixture_is_valid_without_warnings() {
    // Every bad fixture is this file with one change, so the change is the
    // only thing that can cause its error.
    let path = root().join("tests/fixtures/good.toml");
    let loaded = io::load_scene(&path).unwrap_or_else(|e| panic!("{e}"));
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
    assert!(loaded.scene.problems().is_empty());
    assert_eq!(loaded.scene.lights.len(), 3);
    assert_eq!(loaded.scene.objects.len(), 2);
}

#[test]
fn three_errors_are_all_reported() {
    let (path, err) = load_bad("three_errors");
    let errors: Vec<String> = err.errors().map(ToString::to_string).collect();
    assert_eq!(errors.len(), 3, "{err}");
    let f = path.display().to_string();
    // In file order: the material, then the sphere's radius and material.
    assert!(
        errors[0].starts_with(&format!("{f}:21:6: error: ka = 1.4 is out of range")),
        "{}",
        errors[0]
    );
    assert!(
        errors[1].starts_with(&format!("{f}:36:47: error: radius = -1 must be > 0")),
        "{}",
        errors[1]
    );
    assert!(
        errors[2].starts_with(&format!(
            "{f}:36:64: error: material \"blue\" is not defined"
        )),
        "{}",
        errors[2]
    );
    // Each message is followed by its hint in the printed report.
    assert_eq!(err.to_string().matches("\n  hint: ").count(), 3);
}

#[test]
fn syntax_error_has_line_and_column() {
    // eye = [0.0, 1.5, 5.0 (no closing bracket): the parser notices at the
    // start of the next line, where a `,` or `]` was expected.
    let (path, err) = load_bad("syntax_error");
    let errors: Vec<_> = err.errors().collect();
    assert_eq!(errors.len(), 1, "{err}");
    let text = errors[0].to_string();
    assert!(
        text.starts_with(&format!("{}:5:1: error: ", path.display())),
        "{text}"
    );
    assert!(text.contains("expected `,`"), "{text}");
}

#[test]
fn syntax_errors_in_text() {
    // Also straight from a string: a table header without its bracket.
    let text = "[camera\neye = [0.0, 0.0, 1.0]\ntarget = [0.0, 0.0, 0.0]\n";
    let err = parse_scene(text, "inline.toml").expect_err("syntax error");
    let d = err.errors().next().expect("one error");
    assert_eq!((d.file.as_str(), d.line), ("inline.toml", 1));
    assert!(d.col > 1, "{d}");
    // An unreadable file is an error too, not a panic.
    let missing = root().join("tests/fixtures/does-not-exist.toml");
    let err = io::load_scene(&missing).expect_err("missing file");
    let d = err.errors().next().expect("one error");
    assert!(d.message.contains("cannot read the file"), "{d}");
    assert_eq!((d.line, d.col), (1, 1));
}

#[test]
fn a_failed_load_never_returns_a_scene() {
    // Every bad fixture is rejected as a whole: load_scene gives only
    // diagnostics, never a partly converted scene, and at least one error.
    for name in BAD_FIXTURES.iter().chain(&["three_errors", "syntax_error"]) {
        let r: Result<Loaded, LoadError> = io::load_scene(&fixture("bad", name));
        let err = r.expect_err(name);
        assert!(err.errors().count() >= 1, "{name}");
    }
    // Errors and warnings together: still an error, the warning is kept.
    let text = std::fs::read_to_string(fixture("warn", "kd_plus_ks"))
        .expect("fixture")
        .replace("ka = 0.1", "ka = 1.4");
    let err = parse_scene(&text, "mixed.toml").expect_err("ka = 1.4");
    assert_eq!(err.errors().count(), 1);
    assert!(
        err.diagnostics
            .iter()
            .any(|d| d.severity == Severity::Warning && d.message.contains("kd + ks"))
    );
}

fn check_warning(name: &str, line: usize, col: usize, message: &str) {
    let path = fixture("warn", name);
    let loaded = io::load_scene(&path)
        .unwrap_or_else(|e| panic!("{} must load despite its warning:\n{e}", path.display()));
    assert_eq!(loaded.warnings.len(), 1, "{name}: {:?}", loaded.warnings);
    let w = &loaded.warnings[0];
    assert_eq!(w.severity, Severity::Warning);
    let text = w.to_string();
    assert!(
        text.starts_with(&format!("{}:{line}:{col}: warning: ", path.display())),
        "{text}"
    );
    assert!(w.message.contains(message), "{text}");
}

#[test]
fn warning_kd_plus_ks_above_one() {
    // kd = 0.6, ks = 0.6: kd + ks = 1.2
    check_warning("kd_plus_ks", 23, 6, "kd + ks = 1.2 is more than 1");
}

#[test]
fn warning_huge_exponent() {
    check_warning("huge_exponent", 24, 6, "n = 20000 is very large");
}

#[test]
fn warning_point_light_inside_sphere() {
    // position = [0, 1.2, 0] is 0.2 from the centre of a sphere of radius 1.
    check_warning(
        "light_inside_sphere",
        33,
        64,
        "this point light is inside object 0 (a sphere)",
    );
}

#[test]
fn presets_round_trip_through_toml() {
    for (name, path) in presets() {
        let scene = crate::util::load(&path);
        let text = scene_to_toml(&scene);
        let back = parse_scene(&text, &format!("{name} (written)"))
            .unwrap_or_else(|e| panic!("{name}: the written scene does not load:\n{e}\n{text}"));
        assert_eq!(back.scene, scene, "{name}:\n{text}");
        // And writing it again gives the same text.
        assert_eq!(scene_to_toml(&back.scene), text, "{name}");
    }
}

#[test]
fn every_setting_round_trips_through_toml() {
    // A scene that uses every key with a non-default value.
    let text = r#"
[camera]
eye    = [0.1, 2.5, -5.0]
target = [0.0, 0.3, 0.7]
up     = [0.0, 0.0, 1.0]
fov_y  = 63.5

[render]
background = [0.0, 0.25, 1.0]
model      = "blinn"
transfer   = "srgb"
terms      = ["specular", "ambient"]

[effects]
shadows   = true
max_depth = 3

[materials."glass ball"]
color    = [0.9, 0.2, 0.2]
specular = [0.5, 0.6, 0.7]
ka = 0.0
kd = 0.3
ks = 1.0
n  = 1.0
kr = 0.25
kt = 0.5
ior = 1.33

[materials.floor]
color = [0.6, 0.6, 0.6]
ka = 0.2
kd = 0.8
ks = 0.1
n  = 8.0

[[lights]]
name = "room"
ambient = { color = [1.0, 1.0, 1.0], intensity = 0.3 }

[[lights]]
directional = { intensity = 0.6, direction = [-1.0, -1.0, -1.0], enabled = false }

[[lights]]
point = { name = "bulb", color = [1.0, 0.95, 0.9], intensity = 0.8, position = [3.0, 4.0, 2.0], attenuation = [1.0, 0.0, 0.02], shadows = false }

[[objects]]
name = "ball"
sphere = { center = [0.0, 1.0, 0.0], radius = 0.1, material = "glass ball" }

[[objects]]
plane = { name = "ground", coefficients = [0.0, 2.0, 0.0, 0.5], material = "floor" }
"#;
    let scene = parse_scene(text, "all.toml")
        .unwrap_or_else(|e| panic!("{e}"))
        .scene;
    assert!(!scene.lights[1].enabled);
    assert!(!scene.lights[2].casts_shadows);
    assert_eq!(scene.lights[2].name.as_deref(), Some("bulb"));
    assert_eq!(scene.objects[1].name.as_deref(), Some("ground"));
    let written = scene_to_toml(&scene);
    let back = parse_scene(&written, "written.toml")
        .unwrap_or_else(|e| panic!("{e}\n{written}"))
        .scene;
    assert_eq!(back, scene, "{written}");
}
