//! Warnings: scenes that render, but that a teacher should look at. Four of
//! them, each checked through `parse_scene` (`Loaded::warnings`, with the
//! line:col of the value) and through `lightlab check` (printed, exit 0):
//!
//! * kd + ks > 1 (the material reflects more than it receives);
//! * n > 1e4 (the highlight is smaller than a pixel);
//! * a point light inside a sphere (no light gets out);
//! * a sphere much smaller than its coordinates (radius < 1e-4 of its
//!   distance from the origin or the eye: f32 rounding becomes visible).

use super::strategies::render_clean;
use crate::util::{TempFile, presets, root, temp_path};
use lightlab::io::{Severity, parse_scene};
use std::process::Command;

fn default_text() -> String {
    std::fs::read_to_string(root().join("assets/scenes/default.toml")).expect("default scene")
}

/// `text` with `from` (which must occur once) replaced by `to`, and the
/// 1-based line and column where `value` (a part of `to`) now stands.
fn edit(text: &str, from: &str, to: &str, value: &str) -> (String, usize, usize) {
    assert_eq!(text.matches(from).count(), 1, "{from:?} occurs once");
    let start = text.find(from).expect("occurs");
    let out = text.replacen(from, to, 1);
    let at = start + to.find(value).expect("value is part of to");
    let line_start = out[..at].rfind('\n').map_or(0, |i| i + 1);
    let line = out[..at].matches('\n').count() + 1;
    let col = out[line_start..at].chars().count() + 1;
    (out, line, col)
}

struct Case {
    name: &'static str,
    from: &'static str,
    to: &'static str,
    value: &'static str,
    message: &'static str,
}

const CASES: [Case; 4] = [
    Case {
        name: "kd_plus_ks",
        from: "ks = 0.3",
        to: "ks = 0.6",
        value: "0.6",
        message: "kd + ks = 1.3 is more than 1",
    },
    Case {
        name: "huge_exponent",
        from: "n  = 32.0",
        to: "n  = 20000.0",
        value: "20000.0",
        message: "n = 20000 is very large",
    },
    Case {
        name: "light_inside",
        from: "position = [3.0, 4.0, 2.0]",
        to: "position = [0.1, 1.2, 0.0]",
        value: "[0.1",
        message: "this point light is inside object 0 (a sphere)",
    },
    Case {
        // A grain of dust next to the ball: 1e-5 at 4.583 from the eye.
        name: "tiny_sphere",
        from: "plane = { coefficients = [0.0, 1.0, 0.0, 0.0], material = \"floor\" }",
        to: "plane = { coefficients = [0.0, 1.0, 0.0, 0.0], material = \"floor\" }\n\n\
             [[objects]]\nsphere = { center = [2.0, 0.5, 1.0], radius = 1e-5, material = \"red\" }",
        value: "1e-5",
        message: "radius = 0.00001 is much smaller than the sphere's distance 4.583 from the eye",
    },
];

#[test]
fn each_warning_is_reported_at_its_value_and_the_scene_still_renders() {
    let base = default_text();
    for c in &CASES {
        let (text, line, col) = edit(&base, c.from, c.to, c.value);
        let file = format!("{}.toml", c.name);
        let loaded = parse_scene(&text, &file)
            .unwrap_or_else(|e| panic!("{}: a warning is not an error:\n{e}", c.name));
        assert_eq!(
            loaded.warnings.len(),
            1,
            "{}: {:?}",
            c.name,
            loaded.warnings
        );
        let w = &loaded.warnings[0];
        assert_eq!(w.severity, Severity::Warning);
        assert!(w.message.contains(c.message), "{}: {}", c.name, w.message);
        assert!(!w.hint.is_empty(), "{}: a warning says what to do", c.name);
        assert_eq!((w.line, w.col), (line, col), "{}: {w}", c.name);
        assert!(
            w.to_string()
                .starts_with(&format!("{file}:{line}:{col}: warning: ")),
            "{w}"
        );
        render_clean(&loaded.scene, 48, 36, c.name);
    }
}

#[test]
fn lightlab_check_prints_every_warning_and_succeeds() {
    let base = default_text();
    let mut all = base.clone();
    let mut files = Vec::new();
    for c in &CASES {
        let (text, line, col) = edit(&base, c.from, c.to, c.value);
        let f = TempFile(temp_path(c.name, "toml"));
        std::fs::write(&f.0, text).expect("write the scene");
        files.push((f, line, col, c.message));
        all = edit(&all, c.from, c.to, c.value).0;
    }
    let together = TempFile(temp_path("all-four-warnings", "toml"));
    std::fs::write(&together.0, &all).expect("write the scene");
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_lightlab"));
    cmd.arg("check").current_dir(root());
    for (f, ..) in &files {
        cmd.arg(&f.0);
    }
    cmd.arg(&together.0);
    let out = cmd.output().expect("the lightlab binary runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "warnings do not fail check:\n{stdout}\n{stderr}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
    let printed = format!("{stdout}{stderr}");
    for (f, line, col, message) in &files {
        let path = f.0.display();
        let head = format!("{path}:{line}:{col}: warning: ");
        assert!(
            printed
                .lines()
                .any(|l| l.starts_with(&head) && l.contains(message)),
            "expected {head}{message} in:\n{printed}"
        );
        assert!(printed.contains(&format!("{path}: ok")), "{printed}");
    }
    let path = together.0.display().to_string();
    let count = printed
        .lines()
        .filter(|l| l.starts_with(&format!("{path}:")) && l.contains(": warning: "))
        .count();
    assert_eq!(count, 4, "all four warnings for one file:\n{printed}");
}

#[test]
fn the_tiny_feature_warning_needs_a_real_disproportion() {
    let base = default_text();
    // 1e-3 at a distance of about 5 from the eye: a ratio of 2e-4, no warning.
    let (text, ..) = edit(&base, "radius = 1.0", "radius = 1e-3", "1e-3");
    let loaded = parse_scene(&text, "small.toml").expect("valid");
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
    // A unit sphere 1e5 from the origin (and the eye next to it): warned,
    // naming the origin.
    let text = base
        .replace("center = [0.0, 1.0, 0.0]", "center = [1e5, 1.0, 0.0]")
        .replace("eye    = [0.0, 1.5, 5.0]", "eye    = [1e5, 1.5, 5.0]")
        .replace("target = [0.0, 0.8, 0.0]", "target = [1e5, 0.8, 0.0]");
    let loaded = parse_scene(&text, "far.toml").expect("valid");
    assert_eq!(loaded.warnings.len(), 1, "{:?}", loaded.warnings);
    assert!(
        loaded.warnings[0].message.contains("from the origin"),
        "{}",
        loaded.warnings[0]
    );
    // No preset has it.
    for (name, path) in presets() {
        let l = lightlab::io::load_scene(&path).expect("presets load");
        assert!(
            l.warnings
                .iter()
                .all(|w| !w.message.contains("much smaller")),
            "{name}: {:?}",
            l.warnings
        );
    }
}
