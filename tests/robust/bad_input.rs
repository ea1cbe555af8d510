//! Bad input never hurts.
//!
//! * No panic: arbitrary strings, TOML-shaped noise and random edits of the
//!   preset scenes and lessons go into `parse_scene` / `parse_lesson`, which
//!   return `Ok` or `Err`, never panic; a scene that loads renders cleanly.
//! * Mutation sweep: every number of every preset (`assets/scenes/*.toml`)
//!   is replaced in turn by each of nan, inf, -inf, -0.0, 1e-45, 1e39, 0,
//!   -1, 1e300. Each result is either an error whose `line:col` points at
//!   that value (its line; the column inside the value, or inside the array
//!   or inline table that holds it on that line), or a scene that renders
//!   at 48x36 with every value finite and `non_finite == 0`.
//! * A heavier, random multi-number fuzz (`#[ignore]`d; run it with
//!   `LIGHTLAB_FUZZ_ITER=100000 cargo test --release --test main robust --
//!   --ignored`).

use super::strategies::{assert_frame_clean, config, probe_problems};
use crate::util::{presets, root};
use lightlab::io::lesson::{BuiltIn, parse_lesson};
use lightlab::io::{LoadError, Severity, parse_scene};
use lightlab::render::Renderer;
use proptest::prelude::*;
use std::cell::RefCell;
use std::ops::Range;
use std::sync::OnceLock;

/// The hostile values of the issue.
pub const HOSTILE: [&str; 9] = [
    "nan", "inf", "-inf", "-0.0", "1e-45", "1e39", "0", "-1", "1e300",
];

/// A number literal in a scene file.
#[derive(Clone, Debug)]
pub struct Number {
    /// Byte range of the literal.
    pub span: Range<usize>,
    /// 1-based line.
    pub line: usize,
    /// 1-based column (characters) of its first character.
    pub col: usize,
    /// 1-based column of the outermost `[` or `{` still open before it on
    /// its line (its own column when there is none).
    pub open_col: usize,
    /// `table.key`, e.g. `camera.eye`, `lights.point`.
    pub key: String,
}

/// Every number value in TOML text (outside comments and strings): a token
/// of digits, signs, `.`, `e` and `_` right after `=`, `[` or `,`.
pub fn numbers(text: &str) -> Vec<Number> {
    let mut out = Vec::new();
    let mut table = String::new();
    let mut offset = 0;
    for (li, line) in text.split_inclusive('\n').enumerate() {
        let chars: Vec<(usize, char)> = line.char_indices().collect();
        let trimmed = line.trim_start();
        if trimmed.starts_with('[') {
            table = trimmed
                .trim_matches(|c: char| c == '[' || c == ']' || c.is_whitespace())
                .split(']')
                .next()
                .unwrap_or("")
                .to_string();
        }
        let key = trimmed.split('=').next().unwrap_or("").trim().to_string();
        let mut in_string: Option<char> = None;
        let mut prev = '\n';
        let mut opens: Vec<usize> = Vec::new();
        let mut i = 0;
        while i < chars.len() {
            let (b, c) = chars[i];
            if let Some(q) = in_string {
                if c == '\\' && q == '"' {
                    i += 2;
                    continue;
                }
                if c == q {
                    in_string = None;
                }
                i += 1;
                continue;
            }
            match c {
                '#' => break,
                '"' | '\'' => in_string = Some(c),
                '[' | '{' => opens.push(i + 1),
                ']' | '}' => {
                    opens.pop();
                }
                _ => {}
            }
            let starts =
                (c.is_ascii_digit() || c == '-' || c == '+') && matches!(prev, '=' | '[' | ',');
            if starts {
                let mut j = i;
                while j < chars.len()
                    && (chars[j].1.is_ascii_alphanumeric() || "+-._".contains(chars[j].1))
                {
                    j += 1;
                }
                let end = chars.get(j).map_or(line.len(), |&(e, _)| e);
                let token = &line[b..end];
                if token.replace('_', "").parse::<f64>().is_ok() {
                    out.push(Number {
                        span: offset + b..offset + end,
                        line: li + 1,
                        col: i + 1,
                        open_col: opens.first().copied().unwrap_or(i + 1),
                        key: format!("{table}.{key}"),
                    });
                }
                prev = 'x';
                i = j;
                continue;
            }
            if !c.is_whitespace() {
                prev = c;
            }
            i += 1;
        }
        offset += line.len();
    }
    out
}

/// `text` with the number `n` replaced by `value`.
fn replace(text: &str, n: &Number, value: &str) -> String {
    format!("{}{value}{}", &text[..n.span.start], &text[n.span.end..])
}

/// The lines of the camera's `eye`, `target` and `up`: rules that relate
/// these three values (`eye != target`, `up` not parallel to `target -
/// eye`) report at one of them, whichever was changed.
fn camera_lines(numbers: &[Number]) -> Vec<usize> {
    numbers
        .iter()
        .filter(|n| matches!(n.key.as_str(), "camera.eye" | "camera.target" | "camera.up"))
        .map(|n| n.line)
        .collect()
}

/// Checks one mutation's outcome (`Ok(true)`: it rendered, `Ok(false)`: a
/// well-located error); returns a description of a failure. With
/// `strict_cols` false only the line is checked (several values changed on
/// one line shift each other's columns).
#[allow(clippy::too_many_arguments)]
fn judge(
    name: &str,
    text: &str,
    mutated: &[&Number],
    camera: &[usize],
    renderer: &mut Renderer,
    width: u32,
    height: u32,
    strict_cols: bool,
) -> Result<bool, String> {
    let what = || {
        let m: Vec<String> = mutated
            .iter()
            .map(|n| format!("line {} col {} ({})", n.line, n.col, n.key))
            .collect();
        format!("{name}, mutated {}", m.join(", "))
    };
    match parse_scene(text, name) {
        Ok(loaded) => {
            renderer.keep_linear = true;
            let frame = renderer.render(&loaded.scene, width, height);
            let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                assert_frame_clean(frame, &what());
            }));
            r.map_err(|_| format!("{}: the scene loads but its frame is not clean", what()))?;
            // What a student reads at the centre and near the corners.
            for (x, y) in [(width / 2, height / 2), (1, 1), (width - 2, height - 2)] {
                let p = lightlab::probe::probe(&loaded.scene, width, height, x, y);
                if let Some(bad) = probe_problems(&p) {
                    return Err(format!("{}: the probe at ({x}, {y}): {bad}", what()));
                }
            }
            Ok(true)
        }
        Err(LoadError { diagnostics }) => {
            let errors: Vec<_> = diagnostics
                .iter()
                .filter(|d| d.severity == Severity::Error)
                .collect();
            if errors.is_empty() {
                return Err(format!("{}: Err without an error", what()));
            }
            for e in errors {
                let at_value = mutated.iter().any(|n| {
                    (e.line == n.line
                        && (!strict_cols
                            || (e.col >= n.open_col.min(n.col) && e.col <= n.col + n.span.len())))
                        || (n.key.starts_with("camera.")
                            && camera.contains(&n.line)
                            && camera.contains(&e.line)
                            && e.message.contains("camera"))
                });
                if !at_value {
                    return Err(format!("{}: the error is elsewhere:\n{e}", what()));
                }
                if e.file != name {
                    return Err(format!("{}: wrong file name in {e}", what()));
                }
            }
            Ok(false)
        }
    }
}

#[test]
fn the_number_finder_finds_the_numbers_of_the_default_scene() {
    let text = std::fs::read_to_string(root().join("assets/scenes/default.toml")).expect("read");
    let found = numbers(&text);
    let literals: Vec<&str> = found.iter().map(|n| &text[n.span.clone()]).collect();
    // camera 3+3+3+1, background 3, red 3+3+4, floor 3+4, ambient 3+1,
    // directional 3+1+3, point 3+1+3, sphere 3+1, plane 4.
    assert_eq!(
        found.len(),
        10 + 3 + 10 + 7 + 4 + 7 + 7 + 4 + 4,
        "{literals:?}"
    );
    assert_eq!(literals[0], "0.0");
    assert_eq!(literals[9], "40.0");
    let fov = &found[9];
    assert_eq!((fov.key.as_str(), fov.line), ("camera.fov_y", 8));
    assert!(
        found
            .iter()
            .all(|n| text[n.span.clone()].parse::<f64>().is_ok())
    );
}

#[test]
fn every_number_of_every_preset_replaced_by_a_hostile_value() {
    // Every (preset, number, value) triple, shared among a few threads.
    let mut jobs = Vec::new();
    for (name, path) in presets() {
        let text = std::fs::read_to_string(&path).expect("read the preset");
        let found = numbers(&text);
        assert!(found.len() > 10, "{name}: numbers found {}", found.len());
        let camera = camera_lines(&found);
        let file = format!("assets/scenes/{name}.toml");
        jobs.push((file, text, found, camera));
    }
    let triples: Vec<(usize, usize, &str)> = jobs
        .iter()
        .enumerate()
        .flat_map(|(j, job)| (0..job.2.len()).flat_map(move |k| HOSTILE.map(|v| (j, k, v))))
        .collect();
    let threads = std::thread::available_parallelism().map_or(2, |n| n.get().clamp(1, 4));
    let chunk = triples.len().div_ceil(threads);
    let results: Vec<(usize, Vec<String>)> = std::thread::scope(|scope| {
        let handles: Vec<_> = triples
            .chunks(chunk)
            .map(|part| {
                let jobs = &jobs;
                scope.spawn(move || {
                    let mut renderer = Renderer::new(1);
                    let (mut rendered, mut failures) = (0usize, Vec::new());
                    for &(j, k, v) in part {
                        let (file, text, found, camera) = &jobs[j];
                        let n = &found[k];
                        let mutated = replace(text, n, v);
                        match judge(file, &mutated, &[n], camera, &mut renderer, 48, 36, true) {
                            Ok(r) => rendered += usize::from(r),
                            Err(e) => failures.push(format!("{e}\n  (value {v})")),
                        }
                    }
                    (rendered, failures)
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("a sweep thread panicked"))
            .collect()
    });
    let total = triples.len();
    let rendered: usize = results.iter().map(|r| r.0).sum();
    let failures: Vec<&String> = results.iter().flat_map(|r| &r.1).collect();
    assert!(
        failures.is_empty(),
        "{} of {total} mutations failed:\n{}",
        failures.len(),
        failures
            .iter()
            .map(|s| s.as_str())
            .collect::<Vec<_>>()
            .join("\n")
    );
    assert!(total > 1000, "only {total} mutations");
    // Both outcomes happen: some values are accepted (and render), some not.
    assert!(
        rendered > 0 && rendered < total,
        "{rendered} of {total} rendered"
    );
}

/// Random multi-number mutations with hostile and random values: many more
/// than the sweep. Opt-in (`--ignored`); `LIGHTLAB_FUZZ_ITER` sets the count.
#[test]
#[ignore = "heavy: run with LIGHTLAB_FUZZ_ITER=100000 cargo test --release --test main robust -- --ignored"]
fn heavy_random_mutations_of_the_presets() {
    let iterations: usize = std::env::var("LIGHTLAB_FUZZ_ITER")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(100_000);
    let presets: Vec<(String, String)> = presets()
        .into_iter()
        .map(|(name, path)| {
            (
                format!("assets/scenes/{name}.toml"),
                std::fs::read_to_string(&path).expect("read"),
            )
        })
        .collect();
    let mut renderer = Renderer::new(1);
    let mut rng = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = move || {
        // xorshift64*
        rng ^= rng >> 12;
        rng ^= rng << 25;
        rng ^= rng >> 27;
        rng.wrapping_mul(0x2545_f491_4f6c_dd1d)
    };
    let mut failures = Vec::new();
    for _ in 0..iterations {
        let (name, text) = &presets[(next() % presets.len() as u64) as usize];
        let found = numbers(text);
        let camera = camera_lines(&found);
        let count = 1 + (next() % 4) as usize;
        let mut picks: Vec<&Number> = (0..count)
            .map(|_| &found[(next() % found.len() as u64) as usize])
            .collect();
        picks.sort_by_key(|n| std::cmp::Reverse(n.span.start));
        picks.dedup_by_key(|n| n.span.start);
        let mut mutated = text.clone();
        for n in &picks {
            let value = match next() % 3 {
                0 => HOSTILE[(next() % HOSTILE.len() as u64) as usize].to_string(),
                1 => {
                    let e = (next() % 80) as i32 - 40;
                    let sign = if next() % 2 == 0 { "-" } else { "" };
                    format!("{sign}{}e{e}", 1 + next() % 9)
                }
                _ => format!("{}", (next() % 2000) as f64 / 1000.0),
            };
            mutated = replace(&mutated, n, &value);
        }
        if let Err(e) = judge(
            name,
            &mutated,
            &picks,
            &camera,
            &mut renderer,
            24,
            18,
            false,
        ) {
            failures.push(e);
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {iterations} failed:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

/// Keys, headers and values that occur in scene and lesson files.
const KEYS: [&str; 30] = [
    "eye",
    "target",
    "up",
    "fov_y",
    "background",
    "model",
    "transfer",
    "terms",
    "shadows",
    "max_depth",
    "color",
    "specular",
    "ka",
    "kd",
    "ks",
    "n",
    "kr",
    "kt",
    "ior",
    "ambient",
    "directional",
    "point",
    "intensity",
    "direction",
    "position",
    "attenuation",
    "sphere",
    "plane",
    "center",
    "radius",
];
const HEADERS: [&str; 9] = [
    "[camera]",
    "[render]",
    "[effects]",
    "[materials.red]",
    "[materials.\"x y\"]",
    "[[lights]]",
    "[[objects]]",
    "[[steps]]",
    "[camera.eye]",
];
const VALUES: [&str; 22] = [
    "0.0",
    "1",
    "-1",
    "nan",
    "-inf",
    "1e39",
    "1e-45",
    "[0.0, 1.0, 0.0]",
    "[1.0, 2.0]",
    "[0.0, 0.0, 0.0, 0.0]",
    "[]",
    "\"red\"",
    "\"phong\"",
    "\"blinn\"",
    "true",
    "{ color = [1.0, 1.0, 1.0], intensity = 0.3 }",
    "{ center = [0.0, 1.0, 0.0], radius = 1.0, material = \"red\" }",
    "{ coefficients = [0.0, 1.0, 0.0, 0.0], material = \"red\" }",
    "{ intensity = 1.0, position = [0.0, 1.0, 0.0], attenuation = [0.0, 0.0, 0.0] }",
    "1979-05-27",
    "'''x'''",
    "[\"ambient\", \"diffuse\"]",
];

/// TOML-shaped noise: headers and `key = value` lines from the scene
/// vocabulary, in random order.
fn toml_noise() -> impl Strategy<Value = String> {
    let line = prop_oneof![
        1 => prop::sample::select(HEADERS.to_vec()).prop_map(String::from),
        4 => (prop::sample::select(KEYS.to_vec()), prop::sample::select(VALUES.to_vec()))
            .prop_map(|(k, v)| format!("{k} = {v}")),
        1 => "[ -~]{0,20}",
    ];
    prop::collection::vec(line, 0..40).prop_map(|lines| lines.join("\n"))
}

/// One random edit of a text, at a char boundary.
#[derive(Clone, Debug)]
enum Edit {
    Delete(usize, usize),
    Insert(usize, String),
    DuplicateLine(usize),
    SwapLines(usize, usize),
    Truncate(usize),
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (any::<usize>(), 0usize..40).prop_map(|(a, n)| Edit::Delete(a, n)),
        (
            any::<usize>(),
            prop_oneof![
                prop::sample::select(VALUES.to_vec()).prop_map(String::from),
                prop::sample::select(KEYS.to_vec()).prop_map(String::from),
                prop::sample::select(HEADERS.to_vec()).prop_map(|h| format!("\n{h}\n")),
                "[\\[\\]{}=,\"'#\\n.0-9a-z-]{1,6}",
                any::<String>(),
            ]
        )
            .prop_map(|(a, s)| Edit::Insert(a, s)),
        any::<usize>().prop_map(Edit::DuplicateLine),
        (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Edit::SwapLines(a, b)),
        any::<usize>().prop_map(Edit::Truncate),
    ]
}

fn boundary(text: &str, at: usize) -> usize {
    let mut i = at % (text.len() + 1);
    while !text.is_char_boundary(i) {
        i -= 1;
    }
    i
}

fn apply(text: &str, e: &Edit) -> String {
    match e {
        Edit::Delete(a, n) => {
            let a = boundary(text, *a);
            let b = boundary(text, (a + n).min(text.len()));
            format!("{}{}", &text[..a], &text[b.max(a)..])
        }
        Edit::Insert(a, s) => {
            let a = boundary(text, *a);
            format!("{}{s}{}", &text[..a], &text[a..])
        }
        Edit::DuplicateLine(i) | Edit::SwapLines(i, _) => {
            let mut lines: Vec<&str> = text.lines().collect();
            if lines.is_empty() {
                return text.to_string();
            }
            let i = i % lines.len();
            if let Edit::SwapLines(_, j) = e {
                let j = j % lines.len();
                lines.swap(i, j);
            } else {
                lines.insert(i, lines[i]);
            }
            lines.join("\n")
        }
        Edit::Truncate(a) => text[..boundary(text, *a)].to_string(),
    }
}

/// The preset scenes and the lessons, read once.
fn valid_texts() -> &'static [String] {
    static TEXTS: OnceLock<Vec<String>> = OnceLock::new();
    TEXTS.get_or_init(|| {
        let mut out: Vec<String> = presets()
            .into_iter()
            .map(|(_, p)| std::fs::read_to_string(p).expect("read"))
            .collect();
        let mut lessons: Vec<std::path::PathBuf> = std::fs::read_dir(root().join("lessons"))
            .map(|d| d.flatten().map(|e| e.path()).collect())
            .unwrap_or_default();
        lessons.retain(|p| p.extension().is_some_and(|x| x == "toml"));
        lessons.sort();
        out.extend(
            lessons
                .iter()
                .filter_map(|p| std::fs::read_to_string(p).ok()),
        );
        out
    })
}

thread_local! {
    static RENDERER: RefCell<Renderer> = RefCell::new(Renderer::new(1));
}

/// Parses `text` as a scene (and renders it when it loads) and as a lesson.
fn load_everything(text: &str) -> Result<(), TestCaseError> {
    if let Ok(loaded) = parse_scene(text, "fuzz.toml") {
        RENDERER.with_borrow_mut(|r| {
            r.keep_linear = true;
            let frame = r.render(&loaded.scene, 12, 9);
            prop_assert_eq!(frame.stats.non_finite, 0);
            prop_assert!(frame.linear.iter().all(|v| v.is_finite()));
            Ok(())
        })?;
        for (x, y) in [(6, 4), (0, 0), (11, 8)] {
            let p = lightlab::probe::probe(&loaded.scene, 12, 9, x, y);
            let bad = probe_problems(&p);
            prop_assert!(bad.is_none(), "probe at ({}, {}): {:?}", x, y, bad);
        }
    }
    let _ = parse_lesson(text, "fuzz.toml", "fuzz", &BuiltIn);
    Ok(())
}

proptest! {
    #![proptest_config(config(512))]

    /// Arbitrary strings (any Unicode) never panic the loaders.
    #[test]
    fn arbitrary_strings_never_panic_the_loaders(text in any::<String>()) {
        load_everything(&text)?;
    }

    /// TOML-shaped noise from the scene vocabulary never panics the loaders.
    #[test]
    fn toml_shaped_noise_never_panics_the_loaders(text in toml_noise()) {
        load_everything(&text)?;
    }

    /// One to four random edits of a preset scene or a lesson never panic
    /// the loaders; a scene that still loads renders cleanly.
    #[test]
    fn random_edits_of_valid_files_never_panic_the_loaders(
        pick in any::<usize>(),
        edits in prop::collection::vec(edit(), 1..5),
    ) {
        let all = valid_texts();
        let mut text = all[pick % all.len()].clone();
        for e in &edits {
            text = apply(&text, e);
        }
        load_everything(&text)?;
    }

    /// Arbitrary text and random edits of a small OBJ never panic the OBJ
    /// reader; what it accepts has in-range, finite triangles.
    #[test]
    fn obj_text_never_panics_the_obj_reader(
        noise in "(v|f|l|p|vn|vt|#|-?[0-9]{1,3}(\\.[0-9])?|/|/ | |\n){0,60}",
        edits in prop::collection::vec(edit(), 0..4),
    ) {
        let mut text = format!("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n{noise}");
        for e in &edits {
            text = apply(&text, e);
        }
        if let Ok((vertices, triangles)) = lightlab::io::obj::parse_obj(&text) {
            prop_assert!(vertices.iter().all(|v| v.is_finite()));
            prop_assert!(!triangles.is_empty());
            prop_assert!(triangles.iter().flatten().all(|&i| (i as usize) < vertices.len()));
        }
    }

    /// Random bytes, and random byte edits of a PNG that carries a scene,
    /// never panic the PNG reader; it finds the scene, or says why not.
    #[test]
    fn png_bytes_never_panic_the_scene_chunk_reader(
        flips in prop::collection::vec((any::<usize>(), any::<u8>()), 0..8),
        cut in any::<usize>(),
        noise in prop::collection::vec(any::<u8>(), 0..64),
    ) {
        let png = carrier_png();
        let mut bytes = png.to_vec();
        for (at, b) in &flips {
            let i = at % bytes.len();
            bytes[i] ^= b;
        }
        bytes.truncate(bytes.len() - cut % 32);
        bytes.extend_from_slice(&noise);
        match lightlab::io::png_scene::scene_in(&bytes) {
            Ok(Some(text)) => {
                // An intact scene chunk: the loader judges the text.
                let _ = parse_scene(&text, "fuzz.png");
            }
            Ok(None) => {}
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
        let _ = lightlab::io::png_scene::scene_in(&noise);
    }
}

/// A small PNG with the default scene in its scene chunk, written once.
fn carrier_png() -> &'static [u8] {
    static PNG: OnceLock<Vec<u8>> = OnceLock::new();
    PNG.get_or_init(|| {
        let dir = std::env::temp_dir().join(format!("lightlab-fuzz-png-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        let path = dir.join("carrier.png");
        let text = std::fs::read_to_string(root().join("assets/scenes/default.toml"))
            .expect("read the default scene");
        lightlab::io::png_scene::write(&path, 4, 3, &[200u8; 4 * 4 * 3], &text)
            .expect("write the PNG");
        let bytes = std::fs::read(&path).expect("read the PNG back");
        let _ = std::fs::remove_dir_all(&dir);
        bytes
    })
}
