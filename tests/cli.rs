//! The command line of docs/scene-format.md section 4, run as a real process.

use crate::util::{TempFile, root, temp_path};
use serde_json::Value;
use std::process::{Command, Output};

fn lightlab(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lightlab"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("the lightlab binary runs")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A failure: non-zero exit, a message on stderr, and no panic.
#[track_caller]
fn assert_clean_failure(o: &Output, expect_in_stderr: &str) {
    let err = stderr(o);
    assert!(
        !o.status.success(),
        "expected a non-zero exit; stdout:\n{}",
        stdout(o)
    );
    assert!(o.status.code().is_some(), "killed by a signal: {err}");
    assert!(!err.contains("panicked"), "the binary panicked:\n{err}");
    assert!(
        err.contains(expect_in_stderr),
        "stderr should contain {expect_in_stderr:?}:\n{err}"
    );
}

const DEFAULT: &str = "assets/scenes/default.toml";

#[test]
fn render_writes_a_png_of_the_requested_size() {
    let out = TempFile(temp_path("render", "png"));
    let o = lightlab(&[
        "render",
        DEFAULT,
        "-o",
        out.0.to_str().expect("utf-8 path"),
        "--size",
        "200x100",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let img = image::open(&out.0).expect("a valid PNG").to_rgba8();
    assert_eq!(img.dimensions(), (200, 100));
    // Not a blank image: the sphere and the background differ.
    let first = img.get_pixel(0, 0);
    assert!(img.pixels().any(|p| p != first));
    // The PNG holds exactly what the library renders.
    let scene = crate::util::preset("default");
    let frame = lightlab::render::render(&scene, 200, 100);
    assert_eq!(img.as_raw(), &frame.rgba);
}

#[test]
fn render_with_probe_and_stats_prints_json() {
    let out = TempFile(temp_path("render-stats", "png"));
    let o = lightlab(&[
        "render",
        DEFAULT,
        "-o",
        out.0.to_str().expect("utf-8 path"),
        "--size",
        "200x100",
        "--probe",
        "100,50",
        "--stats",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let j: Value = serde_json::from_str(&stdout(&o)).expect("stdout is JSON");
    assert_eq!(j["size"], serde_json::json!([200, 100]));
    let passes = j["passes"].as_array().expect("passes");
    // The three passes run in order on a first frame (other passes, such
    // as reflection, may be listed too).
    let ran: Vec<&str> = passes
        .iter()
        .filter(|p| p["ran"] == Value::Bool(true))
        .filter_map(|p| p["name"].as_str())
        .collect();
    assert_eq!(ran.first(), Some(&"primary"), "{ran:?}");
    let pos = |n: &str| ran.iter().position(|r| *r == n);
    assert!(
        pos("primary") < pos("lighting") && pos("lighting") < pos("shade"),
        "{ran:?}"
    );
    assert!(pos("shade").is_some(), "{ran:?}");
    assert_eq!(j["rays"]["primary"], 200 * 100);
    assert_eq!(
        j["rays"]["shadow"], 0,
        "shadows are off in the default scene"
    );
    for key in ["ambient", "diffuse", "specular"] {
        assert!(
            j["terms"][key].as_u64().is_some_and(|n| n > 0),
            "terms.{key}: {}",
            j["terms"]
        );
    }
    assert_eq!(j["non_finite"], 0);
    // The probe overlay drew arrows: the image differs from a plain render.
    let img = image::open(&out.0).expect("PNG").to_rgba8();
    assert_eq!(img.dimensions(), (200, 100));
    let plain = lightlab::render::render(&crate::util::preset("default"), 200, 100);
    assert_ne!(img.as_raw(), &plain.rgba, "the overlay is drawn");
}

#[test]
fn probe_json_has_the_spec_fields() {
    let o = lightlab(&[
        "probe", DEFAULT, "--pixel", "320,240", "--size", "640x480", "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let j: Value = serde_json::from_str(&stdout(&o)).expect("stdout is JSON");
    crate::probe::assert_hit_fields(&j);
    assert_eq!(j["pixel"], serde_json::json!([320, 240]));
    assert_eq!(j["size"], serde_json::json!([640, 480]));
    assert_eq!(j["kind"], "sphere");
    let indices: Vec<u64> = j["lights"]
        .as_array()
        .expect("lights")
        .iter()
        .filter_map(|l| l["index"].as_u64())
        .collect();
    assert_eq!(indices, [1, 2]);
    // The same numbers as the library's probe.
    let p = lightlab::probe::probe(&crate::util::preset("default"), 640, 480, 320, 240);
    assert_eq!(j["display"], serde_json::json!(p.display));
    // Default size is 640x480.
    let o = lightlab(&["probe", DEFAULT, "--pixel", "0,0", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let j: Value = serde_json::from_str(&stdout(&o)).expect("stdout is JSON");
    assert_eq!(j["size"], serde_json::json!([640, 480]));
    assert_eq!(j["hit"], Value::Bool(false));
}

#[test]
fn probe_text_explains_the_computation() {
    let o = lightlab(&["probe", DEFAULT, "--pixel", "320,240"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(text.contains("R_vec = 2(N.L)N - L"), "{text}");
    assert!(text.contains("R = R_vec/|R_vec|"), "{text}");
    assert!(
        text.contains("theta = ") && text.contains("phi = "),
        "{text}"
    );
    // The lecture's order: P, Q, S, then L, V, N, R.
    let at = |needle: &str| {
        text.find(needle)
            .unwrap_or_else(|| panic!("{needle}: {text}"))
    };
    assert!(at("P (light 2)") < at("Q (eye)") && at("Q (eye)") < at("S (point)"));
    assert!(at("L (light 1)") < at("V = (Q - S)") && at("V = (Q - S)") < at("N = (S - C)/r"));
    assert!(at("N = (S - C)/r") < at("R (light 1)"));
    assert!(text.contains("V = (Q - S)/|Q - S|"), "{text}");
    assert!(
        text.contains("L (light 1) = -normalize(direction)"),
        "{text}"
    );
    assert!(text.contains("L (light 2) = (P - S)/|P - S|"), "{text}");
    assert!(
        serde_json::from_str::<Value>(&text).is_err(),
        "text, not JSON"
    );
}

#[test]
fn check_accepts_the_presets_directory() {
    let o = lightlab(&["check", "assets/scenes/"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = stdout(&o);
    for (name, _) in crate::util::presets() {
        assert!(out.contains(&format!("{name}.toml: ok")), "{name}: {out}");
    }
}

#[test]
fn check_rejects_a_bad_fixture() {
    let file = "tests/fixtures/bad/ka_out_of_range.toml";
    let o = lightlab(&["check", file]);
    assert_eq!(o.status.code(), Some(1));
    assert_clean_failure(
        &o,
        &format!("{file}:21:6: error: ka = 1.4 is out of range; ka must be in [0, 1]"),
    );
    assert!(stderr(&o).contains("hint: "));
    // A good file next to a bad one: still exit 1, and the good one is ok.
    let o = lightlab(&["check", DEFAULT, "tests/fixtures/bad/three_errors.toml"]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(stderr(&o).matches(": error: ").count(), 3, "{}", stderr(&o));
    assert!(stdout(&o).contains("default.toml: ok"));
}

#[test]
fn bad_input_fails_cleanly() {
    let out = TempFile(temp_path("bad-input", "png"));
    let out_s = out.0.to_str().expect("utf-8 path");
    // A missing scene file.
    let o = lightlab(&["render", "no/such/scene.toml", "-o", out_s]);
    assert_clean_failure(&o, "no/such/scene.toml:1:1: error: cannot read the file");
    assert!(!out.0.exists(), "nothing is written on failure");
    let o = lightlab(&["probe", "no/such/scene.toml", "--pixel", "1,1"]);
    assert_clean_failure(&o, "cannot read the file");
    let o = lightlab(&["check", "no/such/scene.toml"]);
    assert_clean_failure(&o, "cannot read the file");
    // A bad --size.
    for size in ["200", "0x100", "axb", "20000x10", "-5x5"] {
        let arg = format!("--size={size}");
        let o = lightlab(&["render", DEFAULT, "-o", out_s, &arg]);
        assert_clean_failure(&o, "size");
    }
    // A pixel outside the image.
    let o = lightlab(&["probe", DEFAULT, "--pixel", "200,50", "--size", "200x100"]);
    assert_clean_failure(&o, "outside the 200x100 image");
    let o = lightlab(&[
        "render", DEFAULT, "-o", out_s, "--size", "200x100", "--probe", "10,100",
    ]);
    assert_clean_failure(&o, "outside the 200x100 image");
    // A malformed pixel.
    let o = lightlab(&["probe", DEFAULT, "--pixel", "12"]);
    assert_clean_failure(&o, "not a pixel");
    // A bad scene for render and probe.
    let o = lightlab(&[
        "render",
        "tests/fixtures/bad/syntax_error.toml",
        "-o",
        out_s,
    ]);
    assert_clean_failure(&o, "tests/fixtures/bad/syntax_error.toml:5:1: error:");
    // An output that cannot be written.
    let o = lightlab(&[
        "render",
        DEFAULT,
        "-o",
        "no/such/dir/out.png",
        "--size",
        "8x8",
    ]);
    assert_clean_failure(&o, "cannot write PNG");
}

/// `--presenter` is an option of the app (`lightlab --presenter`, `lightlab
/// open FILE --presenter`, parsed in the binary's unit tests, as they open a
/// window), not of the commands that open none.
#[test]
fn presenter_is_refused_by_the_headless_commands() {
    let out = TempFile(temp_path("presenter", "png"));
    let out_s = out.0.to_str().expect("utf-8 path");
    let o = lightlab(&["render", DEFAULT, "-o", out_s, "--presenter"]);
    assert_clean_failure(&o, "--presenter");
    assert!(!out.0.exists(), "nothing is written on failure");
}

/// `bench speed --json` prints the contract's keys (`size`, `threads`,
/// `full_frame_ms` and `reshade_ms` with median, min and max) and the ones it
/// adds, each a summary of positive milliseconds.
#[test]
fn bench_speed_prints_the_json_of_the_contract() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_lightlab"))
        .args([
            "bench",
            "speed",
            "--size",
            "64x48",
            "--runs",
            "3",
            "--threads",
            "2",
            "--json",
        ])
        .output()
        .expect("run");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    assert_eq!(v["size"], serde_json::json!([64, 48]), "{v}");
    assert_eq!(v["threads"], 2, "{v}");
    for key in [
        "full_frame_ms",
        "full_frame_cached_ms",
        "reshade_first_ms",
        "reshade_ms",
        "reshade_light_ms",
        "reshade_light_first_ms",
        "relight_ms",
    ] {
        let s = &v[key];
        let (lo, mid, hi) = (
            s["min"].as_f64().unwrap_or(-1.0),
            s["median"].as_f64().unwrap_or(-1.0),
            s["max"].as_f64().unwrap_or(-1.0),
        );
        assert!(0.0 < lo && lo <= mid && mid <= hi, "{key}: {s}");
    }
}
