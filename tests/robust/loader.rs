//! The loader's values (issue 28): every value a scene or lesson file can
//! hold is loaded within limits or refused with file:line:col, what is
//! wrong and a hint.
//!
//! * Fixed-length lists: too many values are refused like too few, at the
//!   first extra value, with a hint that says what the list holds; every
//!   list of numbers of every preset and lesson is tried with one value
//!   more and one less.
//! * Numbers positive in `f64` but 0 or subnormal in `f32` (`radius =
//!   1e-46`) are refused; numbers that overflow `f32` too.
//! * The camera's `up = [0, 0, 0]` is called the zero vector; the tiny
//!   sphere warning prints no 34-digit percentage.

use super::bad_input::numbers;
use crate::util::root;
use lightlab::io::lesson::{BuiltIn, parse_lesson};
use lightlab::io::{Diagnostic, LoadError, Severity, parse_scene};

/// `tests/fixtures/good.toml`: valid, without warnings.
fn good() -> String {
    std::fs::read_to_string(root().join("tests/fixtures/good.toml")).expect("good.toml")
}

/// 1-based line and column (in characters) of byte `at` of `text`.
fn line_col(text: &str, at: usize) -> (usize, usize) {
    let before = &text[..at];
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    (
        before.matches('\n').count() + 1,
        before[line_start..].chars().count() + 1,
    )
}

/// `text` with `from` (which must occur once) replaced by `to`, where `to`
/// marks with `|` the place an error must point at; the new text and the
/// line and column of the mark.
fn edit(text: &str, from: &str, to: &str) -> (String, (usize, usize)) {
    assert_eq!(text.matches(from).count(), 1, "{from:?} must occur once");
    let mark = to.find('|').expect("`to` marks the error's place with |");
    let start = text.find(from).expect("occurs");
    let out = text.replacen(from, &to.replacen('|', "", 1), 1);
    let at = line_col(&out, start + mark);
    (out, at)
}

/// The errors of a scene that must not load.
fn scene_errors(text: &str, what: &str) -> Vec<Diagnostic> {
    match parse_scene(text, "case.toml") {
        Ok(_) => panic!("{what}: must be refused, but it loaded"),
        Err(e) => e.errors().cloned().collect(),
    }
}

/// The scene fails with exactly one error, at `at`, whose message contains
/// `message` and whose hint contains `hint`.
fn refused_at(text: &str, at: (usize, usize), message: &str, hint: &str, what: &str) {
    let errors = scene_errors(text, what);
    assert_eq!(
        errors.len(),
        1,
        "{what}: one error expected, got {errors:#?}"
    );
    let e = &errors[0];
    assert_eq!((e.line, e.col), at, "{what}: the error's place:\n{e}");
    assert!(e.message.contains(message), "{what}: message:\n{e}");
    assert!(e.hint.contains(hint), "{what}: hint:\n{e}");
    assert_eq!(e.severity, Severity::Error);
}

/// Objects to add to `good.toml` so that every kind of list occurs.
const MORE_OBJECTS: &str = r#"
[[objects]]
mesh = { vertices = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], triangles = [[0, 1, 2]], material = "red" }

[[objects]]
tessellated_sphere = { center = [2.0, 1.0, 0.0], radius = 0.5, slices = 16, stacks = 8, material = "red" }

[[objects]]
cube = { center = [-2.0, 1.0, 0.0], size = 0.5, material = "red" }

[[objects]]
implicit = { f = "x^2 + y^2 + z^2 - 1", bounds = [[-1.5, -1.5, -1.5], [1.5, 1.5, 1.5]], material = "red" }

[[objects]]
parametric = { x = "u", y = "v", z = "0", u = [0.0, 1.0], v = [0.0, 1.0], resolution = [4, 4], material = "red" }
"#;

fn good_with_everything() -> String {
    let mut s = good();
    s.push_str(MORE_OBJECTS);
    s.replace("[render]\n", "[render]\nbackground = [0.0, 0.0, 0.0]\n")
        .replace(
            "position = [3.0, 4.0, 2.0] }",
            "position = [3.0, 4.0, 2.0], attenuation = [1.0, 0.0, 0.0] }",
        )
}

#[test]
fn the_base_with_every_kind_of_list_is_valid() {
    let text = good_with_everything();
    if let Err(e) = parse_scene(&text, "everything.toml") {
        panic!("{e}");
    }
}

#[test]
fn every_kind_of_list_refuses_extra_values_at_the_first_one() {
    // (edit, the kind named in the message, what the hint says).
    let position = ("(a position)", "a position has 3 numbers: x, y, z");
    let direction = ("(a direction)", "a direction has 3 numbers: x, y, z");
    let colour = ("(a colour)", "a colour has 3 numbers: r, g, b");
    let cases: &[(&str, &str, (&str, &str))] = &[
        (
            "eye    = [0.0, 1.5, 5.0]",
            "eye    = [0.0, 1.5, 5.0, |nan]",
            position,
        ),
        (
            "target = [0.0, 0.8, 0.0]",
            "target = [0.0, 0.8, 0.0, |\"junk\", true, [1, 2]]",
            position,
        ),
        (
            "up     = [0.0, 1.0, 0.0]",
            "up     = [0.0, 1.0, 0.0, |0.0]",
            direction,
        ),
        (
            "background = [0.0, 0.0, 0.0]",
            "background = [0.0, 0.0, 0.0, |1.0]",
            colour,
        ),
        (
            "color    = [0.9, 0.2, 0.2]",
            "color    = [0.9, 0.2, 0.2, |1.0]",
            colour,
        ),
        (
            "specular = [1.0, 1.0, 1.0]",
            "specular = [1.0, 1.0, 1.0, |{ a = 1 }]",
            colour,
        ),
        (
            "ambient = { color = [1.0, 1.0, 1.0]",
            "ambient = { color = [1.0, 1.0, 1.0, |0.5]",
            colour,
        ),
        (
            "direction = [-1.0, -1.0, -1.0]",
            "direction = [-1.0, -1.0, -1.0, |1979-05-27]",
            direction,
        ),
        (
            "position = [3.0, 4.0, 2.0]",
            "position = [3.0, 4.0, 2.0, |1.0]",
            position,
        ),
        (
            "attenuation = [1.0, 0.0, 0.0]",
            "attenuation = [1.0, 0.0, 0.0, |0.0]",
            ("(attenuation)", "attenuation has 3 numbers: kc, kl, kq"),
        ),
        (
            "sphere = { center = [0.0, 1.0, 0.0]",
            "sphere = { center = [0.0, 1.0, 0.0, |0.0]",
            position,
        ),
        (
            "coefficients = [0.0, 1.0, 0.0, 0.0]",
            "coefficients = [0.0, 1.0, 0.0, 0.0, |-1.0]",
            (
                "(plane coefficients)",
                "plane coefficients are 4 numbers: A, B, C, D",
            ),
        ),
        (
            "[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]",
            "[1.0, 0.0, 0.0, |7.0], [0.0, 1.0, 0.0]]",
            position,
        ),
        (
            "triangles = [[0, 1, 2]]",
            "triangles = [[0, 1, 2, |3]]",
            (
                "(a triangle)",
                "split a quad [0, 1, 2, 3] into two triangles [0, 1, 2] and [0, 2, 3]",
            ),
        ),
        (
            "center = [2.0, 1.0, 0.0]",
            "center = [2.0, 1.0, 0.0, |2.0]",
            position,
        ),
        (
            "center = [-2.0, 1.0, 0.0]",
            "center = [-2.0, 1.0, 0.0, |2.0]",
            position,
        ),
        (
            "bounds = [[-1.5, -1.5, -1.5], [1.5, 1.5, 1.5]]",
            "bounds = [[-1.5, -1.5, -1.5], [1.5, 1.5, 1.5], |[3.0, 3.0, 3.0]]",
            ("(bounds)", "bounds are 2 corners of 3 numbers each"),
        ),
        (
            "bounds = [[-1.5, -1.5, -1.5], [1.5, 1.5, 1.5]]",
            "bounds = [[-1.5, -1.5, -1.5, |0.0], [1.5, 1.5, 1.5]]",
            position,
        ),
        (
            "u = [0.0, 1.0]",
            "u = [0.0, 1.0, |2.0]",
            (
                "(a parameter range)",
                "a parameter range has 2 numbers: [min, max]",
            ),
        ),
        (
            "v = [0.0, 1.0]",
            "v = [0.0, 1.0, |2.0]",
            (
                "(a parameter range)",
                "a parameter range has 2 numbers: [min, max]",
            ),
        ),
        (
            "resolution = [4, 4]",
            "resolution = [4, 4, |4]",
            ("(a resolution)", "resolution has 2 whole numbers"),
        ),
    ];
    let base = good_with_everything();
    for (from, to, (kind, hint)) in cases {
        let (text, at) = edit(&base, from, to);
        refused_at(&text, at, kind, hint, to);
        refused_at(&text, at, "the extra values start here", hint, to);
    }
}

#[test]
fn too_few_values_get_the_same_message_and_hint_at_the_list() {
    let base = good_with_everything();
    let cases: &[(&str, &str, &str, &str)] = &[
        (
            "color    = [0.9, 0.2, 0.2]",
            "color    = |[0.9, 0.2]",
            "invalid length 2, expected an array of length 3 (a colour)",
            "r, g, b",
        ),
        (
            "triangles = [[0, 1, 2]]",
            "triangles = [|[0, 1]]",
            "invalid length 2, expected an array of length 3 (a triangle)",
            "split a quad",
        ),
        (
            "bounds = [[-1.5, -1.5, -1.5], [1.5, 1.5, 1.5]]",
            "bounds = |[[-1.5, -1.5, -1.5]]",
            "invalid length 1, expected an array of length 2 (bounds)",
            "[[x_min, y_min, z_min], [x_max, y_max, z_max]]",
        ),
        (
            "coefficients = [0.0, 1.0, 0.0, 0.0]",
            "coefficients = |[0.0, 1.0, 0.0]",
            "(plane coefficients)",
            "A, B, C, D",
        ),
        (
            "resolution = [4, 4]",
            "resolution = |[]",
            "invalid length 0, expected an array of length 2 (a resolution)",
            "[48, 24]",
        ),
    ];
    for (from, to, message, hint) in cases {
        let (text, at) = edit(&base, from, to);
        refused_at(&text, at, message, hint, to);
    }
}

#[test]
fn the_issues_examples_of_extra_values() {
    let base = good();
    let (text, at) = edit(
        &base,
        "eye    = [0.0, 1.5, 5.0]",
        "eye    = [0, 1.5, 5, |nan]",
    );
    refused_at(
        &text,
        at,
        "invalid length 4, expected an array of length 3 (a position); the extra values start here",
        "a position has 3 numbers: x, y, z",
        "eye",
    );
    let (text, at) = edit(
        &base,
        "target = [0.0, 0.8, 0.0]",
        "target = [0, 1, 0, |\"junk\", true, [1, 2]]",
    );
    refused_at(&text, at, "invalid length 6", "x, y, z", "center");
    // A quad is not a triangle.
    let mut text = good();
    text.push_str(
        "\n[[objects]]\nmesh = { vertices = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]], triangles = [[0, 1, 2, 3]], material = \"red\" }\n",
    );
    let at = line_col(&text, text.find("3]]").expect("the quad"));
    refused_at(&text, at, "(a triangle)", "split a quad", "quad");
}

/// The innermost lists of numbers of a TOML text (outside comments and
/// strings): the byte range of each list's content, between its brackets.
fn number_lists(text: &str) -> Vec<std::ops::Range<usize>> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut open: Option<usize> = None;
    let mut i = 0;
    while i < b.len() {
        let rest = &text[i..];
        if rest.starts_with("\"\"\"") || rest.starts_with("'''") {
            let quote = &rest[..3];
            let end = text[i + 3..].find(quote).map_or(b.len(), |e| i + 3 + e + 3);
            i = end;
            open = None;
            continue;
        }
        match b[i] {
            b'#' => {
                i = text[i..].find('\n').map_or(b.len(), |e| i + e);
                continue;
            }
            b'"' | b'\'' => {
                let q = b[i];
                i += 1;
                while i < b.len() && b[i] != q && b[i] != b'\n' {
                    i += if b[i] == b'\\' && q == b'"' { 2 } else { 1 };
                }
                open = None;
            }
            b'[' => open = Some(i + 1),
            b']' => {
                if let Some(start) = open.take() {
                    let inner = &text[start..i];
                    let numeric = !inner.trim().is_empty()
                        && inner
                            .split(',')
                            .all(|x| x.trim().replace('_', "").parse::<f64>().is_ok());
                    if numeric {
                        out.push(start..i);
                    }
                }
            }
            b'{' | b'}' | b'=' => open = None,
            _ => {}
        }
        i += 1;
    }
    out
}

/// Whether `hint` is the hint of a kind of list (what the list holds).
fn kind_hint(hint: &str) -> bool {
    lightlab::io::fixed::KINDS.iter().any(|k| k.hint == hint)
}

/// One value more and one value less in every list of numbers of `text`:
/// each is refused by `load` with one error, "invalid length", at the
/// extra value (or at the list).
fn every_list_one_longer_and_one_shorter(
    name: &str,
    text: &str,
    load: &dyn Fn(&str) -> Result<(), LoadError>,
) -> usize {
    let lists = number_lists(text);
    for list in &lists {
        let inner = &text[list.clone()];
        let what = format!("{name}: [{inner}] at {:?}", line_col(text, list.start));
        // One more: ", 7" after the last value.
        let end = list.start + inner.trim_end().trim_end_matches(',').len();
        let longer = format!("{}, 7{}", &text[..end], &text[end..]);
        let at = line_col(&longer, end + 2);
        let err = load(&longer).expect_err(&format!("{what} with a value more must be refused"));
        let e: Vec<&Diagnostic> = err.errors().collect();
        assert_eq!(e.len(), 1, "{what}: {err}");
        assert_eq!((e[0].line, e[0].col), at, "{what}: {}", e[0]);
        assert!(
            e[0].message.starts_with("invalid length"),
            "{what}: {}",
            e[0]
        );
        assert!(kind_hint(&e[0].hint), "{what}: {}", e[0]);
        // One less: the last value removed.
        let last_comma = inner.trim_end().trim_end_matches(',').rfind(',');
        let shorter = match last_comma {
            Some(c) => format!("{}{}", &text[..list.start + c], &text[list.end..]),
            None => format!("{}{}", &text[..list.start], &text[list.end..]),
        };
        let err = load(&shorter).expect_err(&format!("{what} with a value less must be refused"));
        let e: Vec<&Diagnostic> = err.errors().collect();
        assert_eq!(e.len(), 1, "{what}: {err}");
        assert!(
            e[0].message.starts_with("invalid length"),
            "{what}: {}",
            e[0]
        );
        assert!(kind_hint(&e[0].hint), "{what}: {}", e[0]);
    }
    lists.len()
}

#[test]
fn every_list_of_every_preset_and_lesson_has_its_exact_length() {
    let mut lists = 0;
    for (name, path) in crate::util::presets() {
        let text = std::fs::read_to_string(&path).expect("preset");
        let file = path.display().to_string();
        lists += every_list_one_longer_and_one_shorter(&name, &text, &|t| {
            parse_scene(t, &file).map(|_| ())
        });
    }
    let dir = root().join("lessons");
    let mut probes = 0;
    for entry in std::fs::read_dir(&dir).expect("lessons") {
        let path = entry.expect("entry").path();
        if path.extension().is_none_or(|e| e != "toml") {
            continue;
        }
        let text = std::fs::read_to_string(&path).expect("lesson");
        let name = path.display().to_string();
        probes += every_list_one_longer_and_one_shorter(&name, &text, &|t| {
            parse_lesson(t, &name, "l", &BuiltIn).map(|_| ())
        });
    }
    // The presets hold lists of every kind; the lessons their probe points.
    assert!(lists > 100, "only {lists} lists found in the presets");
    assert!(probes > 10, "only {probes} lists found in the lessons");
}

#[test]
fn a_lesson_probe_has_two_numbers() {
    let lesson =
        "title = \"t\"\n\n[[steps]]\ntitle = \"s\"\ntext = \"x\"\nprobe = [0.5, 0.5, 0.5]\n";
    let err = parse_lesson(lesson, "l.toml", "l", &BuiltIn).expect_err("three numbers");
    let e = err.errors().next().expect("an error");
    assert_eq!((e.line, e.col), (6, 20), "{e}");
    assert!(e.message.contains("(a probe point)"), "{e}");
    assert!(e.hint.contains("probe has 2 numbers: [u, v]"), "{e}");
}

#[test]
fn positive_values_that_are_zero_or_subnormal_in_f32_are_refused() {
    let base = good_with_everything();
    let sites: &[(&str, &str)] = &[
        ("radius = 1.0", "radius = |{}"),
        ("radius = 0.5", "radius = |{}"),
        ("size = 0.5", "size = |{}"),
        ("fov_y  = 40.0", "fov_y  = |{}"),
        ("n  = 32.0\n", "n  = 32.0\nior = |{}\n"),
    ];
    for value in ["1e-46", "1e-320", "1e-40", "1.1e-38"] {
        for (from, to) in sites {
            let to = to.replace("{}", value);
            let (text, at) = edit(&base, from, &to);
            refused_at(
                &text,
                at,
                "is too small for single-precision floats",
                "",
                &to,
            );
            let e = &scene_errors(&text, &to)[0];
            assert!(e.message.contains("1.18e-38"), "{e}");
            assert!(e.message.contains(value), "{e}");
        }
    }
    // Attenuation: all zero in f32 divides by zero (subnormal is not zero,
    // and the renderer keeps the denominator >= 1e-6).
    for (to, name) in [
        (
            "attenuation = [|1e-46, 0.0, 0.0]",
            "attenuation = [1e-46, 0, 0] is too small for single-precision floats",
        ),
        (
            "attenuation = [|0.0, 1e-46, 1e-320]",
            "attenuation = [0, 1e-46, 1e-320] is too small",
        ),
    ] {
        let (text, at) = edit(&base, "attenuation = [1.0, 0.0, 0.0]", to);
        let at = (at.0, at.1 - 1); // at the list
        refused_at(&text, at, name, "1e-30", to);
    }
    // The smallest normal f32 and a little more are fine.
    for value in ["1.2e-38", "1e-30"] {
        let text = base.replace("radius = 1.0", &format!("radius = {value}"));
        assert!(parse_scene(&text, "ok.toml").is_ok(), "radius = {value}");
    }
    for a in ["[1e-46, 1.0, 0.0]", "[1e-45, 0.0, 1e-40]"] {
        let text = base.replace(
            "attenuation = [1.0, 0.0, 0.0]",
            &format!("attenuation = {a}"),
        );
        assert!(parse_scene(&text, "ok.toml").is_ok(), "attenuation = {a}");
    }
}

#[test]
fn values_that_overflow_f32_are_refused_at_every_number() {
    let text = good();
    let all = numbers(&text);
    assert!(all.len() > 40, "{} numbers", all.len());
    for n in &all {
        for value in ["1e39", "-1e39", "3.5e38"] {
            let changed = format!("{}{value}{}", &text[..n.span.start], &text[n.span.end..]);
            let what = format!("{} = {value} at {}:{}", n.key, n.line, n.col);
            let errors = scene_errors(&changed, &what);
            assert!(
                errors.iter().all(|e| e.line == n.line),
                "{what}: every error on its line: {errors:#?}"
            );
        }
    }
}

#[test]
fn up_zero_is_the_zero_vector() {
    let (text, at) = edit(&good(), "up     = [0.0, 1.0, 0.0]", "up     = |[0, 0, 0]");
    refused_at(
        &text,
        at,
        "camera up = [0, 0, 0] is the zero vector",
        "up = [0.0, 1.0, 0.0]",
        "up",
    );
    // Zero only in f32.
    let (text, at) = edit(
        &good(),
        "up     = [0.0, 1.0, 0.0]",
        "up     = |[1e-46, 0, 0]",
    );
    refused_at(&text, at, "is the zero vector in the f32", "", "tiny up");
    // Parallel is still parallel.
    let (text, at) = edit(
        &good(),
        "up     = [0.0, 1.0, 0.0]",
        "up     = |[0.0, -0.7, -5.0]",
    );
    refused_at(
        &text,
        at,
        "parallel to the view direction",
        "",
        "parallel up",
    );
}

#[test]
fn the_tiny_sphere_warning_prints_a_readable_percentage() {
    for (radius, expect) in [
        ("1e-30", "by more than 1000% of the radius"),
        ("1e-37", "by more than 1000% of the radius"),
        ("1e-6", "by up to 51.88% of the radius"),
    ] {
        let text = good().replace("radius = 1.0", &format!("radius = {radius}"));
        let loaded = parse_scene(&text, "tiny.toml").unwrap_or_else(|e| panic!("{e}"));
        let w = &loaded.warnings;
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(w[0].message.contains(expect), "{}", w[0]);
        // No number of more than 8 digits.
        let longest = w[0]
            .message
            .split(|c: char| !c.is_ascii_digit())
            .map(str::len)
            .max()
            .unwrap_or(0);
        assert!(longest <= 8, "{}", w[0]);
    }
}

/// `good.toml` with one more object, written `object` (a line or a table).
fn with_object(object: &str) -> String {
    format!("{}\n[[objects]]\n{object}\n", good())
}

/// `with_object(object)` where `object` marks with `|` the place the one
/// error must point at; the text and the place.
fn marked_object(object: &str) -> (String, (usize, usize)) {
    let text = with_object(object);
    let at = text.find('|').expect("a mark");
    let pos = line_col(&text, at);
    (text.replacen('|', "", 1), pos)
}

#[test]
fn formula_errors_point_into_the_file_through_escapes() {
    let bounds = "bounds = [[-2.0, -2.0, -2.0], [2.0, 2.0, 2.0]], material = \"red\"";
    for f in [
        // No escape: the plain case.
        r#""x^2 + y^|^2 - 1""#,
        // A tab, a quote, a \u escape before the error.
        r#""x^2 +\ty^|^2 - 1""#,
        r#""x^2 + \u0079^2 + |\"z\"""#,
        r#""x + \u0079 + z^|^2""#,
        r#""\U00000078\x20+ y^|^2""#,
        // The error is an escaped character: at its backslash.
        r#""x + |\u00e9""#,
        r#""x + |\"y\"""#,
        // A literal string has no escapes: the backslash is a character.
        r#"'x + |\t'"#,
        // The end of the formula: at the closing quote.
        r#""x +\t\t|""#,
    ] {
        let (text, at) = marked_object(&format!("implicit = {{ f = {f}, {bounds} }}"));
        let errors = scene_errors(&text, f);
        assert_eq!(errors.len(), 1, "{f}: {errors:#?}");
        assert_eq!((errors[0].line, errors[0].col), at, "{f}: {}", errors[0]);
        assert!(
            errors[0].message.contains("of the formula"),
            "{}",
            errors[0]
        );
    }
    // Multi-line strings, in a table: the first newline and a line-ending
    // backslash are not part of the formula.
    for f in [
        "\"\"\"\nx^2 + \\\n    y^|^2\"\"\"",
        "\"\"\"x^2 + \\u0079^2\n + z^|^2\"\"\"",
        "'''\nx^2 +\n y^|^2'''",
        "\"\"\"\r\nx^2 + \\\r\n    y^|^2\"\"\"",
    ] {
        let (text, at) = marked_object(&format!(
            "[objects.implicit]\nf = {f}\nbounds = [[-2.0, -2.0, -2.0], [2.0, 2.0, 2.0]]\nmaterial = \"red\""
        ));
        let errors = scene_errors(&text, f);
        assert_eq!(errors.len(), 1, "{f}: {errors:#?}");
        assert_eq!((errors[0].line, errors[0].col), at, "{f:?}: {}", errors[0]);
    }
    // Parametric formulas too.
    let (text, at) = marked_object(
        r#"parametric = { x = "u", y = "\tv +\t|)", z = "0", u = [0.0, 1.0], v = [0.0, 1.0], material = "red" }"#,
    );
    let errors = scene_errors(&text, "parametric");
    assert_eq!((errors[0].line, errors[0].col), at, "{}", errors[0]);
}

#[test]
fn a_long_formula_is_quoted_in_part() {
    // 20 KB with an unknown name in the middle.
    let half = "x*".repeat(50) + "1 + ";
    let f = half.repeat(24) + "bogus + " + &half.repeat(24) + "1";
    assert!(f.len() > 4096 && f.len() < 20_000, "{}", f.len());
    let short = half.repeat(3) + "bogus + " + &half.repeat(3) + "1";
    for (f, expect) in [
        (&short, "unknown name \"bogus\""),
        (&f, "MAX_FORMULA_CHARS"),
    ] {
        let text = with_object(&format!(
            "implicit = {{ f = \"{f}\", bounds = [[-2.0, -2.0, -2.0], [2.0, 2.0, 2.0]], material = \"red\" }}"
        ));
        let errors = scene_errors(&text, "long");
        assert_eq!(errors.len(), 1, "{errors:#?}");
        let e = &errors[0];
        assert!(e.message.contains(expect), "{e}");
        assert!(e.message.len() < 300, "{} characters: {e}", e.message.len());
        assert!(e.message.contains("..."), "{e}");
    }
    // The quote is around the problem.
    let text = with_object(&format!(
        "implicit = {{ f = \"{short}\", bounds = [[-2.0, -2.0, -2.0], [2.0, 2.0, 2.0]], material = \"red\" }}"
    ));
    let e = &scene_errors(&text, "short")[0];
    assert!(e.message.contains("1 + bogus + x*x"), "{e}");
    // A long name or number is cut too.
    let name = "q".repeat(5000);
    let e = lightlab::geometry::formula::Formula::parse(&format!("x + {}", &name[..4000]), &["x"])
        .expect_err("unknown");
    assert!(e.message.len() < 100, "{}", e.message);
}

#[test]
fn formulas_have_a_length_and_an_operation_limit() {
    use lightlab::geometry::formula::{Formula, MAX_FORMULA_CHARS, MAX_FORMULA_OPS};
    use lightlab::scene::limits;
    assert_eq!(
        (MAX_FORMULA_CHARS, MAX_FORMULA_OPS),
        (limits::MAX_FORMULA_CHARS, limits::MAX_FORMULA_OPS)
    );
    let vars = ["x", "y", "z"];
    // At the limits: accepted.
    let longest = format!("x{}", " ".repeat(MAX_FORMULA_CHARS - 1));
    assert!(Formula::parse(&longest, &vars).is_ok());
    let sum = |n: usize| vec!["x"; n].join("+");
    let f = Formula::parse(&sum(256), &vars).expect("511 operations");
    assert_eq!(f.ops().len(), 511);
    assert!(f.ops().len() <= MAX_FORMULA_OPS);
    // One past: refused, with the limit and where to read about it.
    let e = Formula::parse(&format!("{longest} "), &vars).expect_err("too long");
    assert!(
        e.message.contains("more than the limit of 4096"),
        "{}",
        e.message
    );
    assert!(e.message.contains("docs/limits.md"), "{}", e.message);
    assert_eq!(e.position, MAX_FORMULA_CHARS);
    let e = Formula::parse(&sum(257), &vars).expect_err("513 operations");
    assert!(
        e.message.contains("more than 512 operations"),
        "{}",
        e.message
    );
    assert!(e.message.contains("docs/limits.md"), "{}", e.message);
    // An 80 KB formula in a scene: refused at load, at once.
    let f = "x*".repeat(40_000) + "1";
    let text = with_object(&format!(
        "implicit = {{ f = \"{f}\", bounds = [[-2.0, -2.0, -2.0], [2.0, 2.0, 2.0]], material = \"red\" }}"
    ));
    let start = std::time::Instant::now();
    let errors = scene_errors(&text, "80 KB");
    assert!(start.elapsed().as_secs_f64() < 2.0, "{:?}", start.elapsed());
    assert_eq!(errors.len(), 1, "{errors:#?}");
    assert!(
        errors[0].message.contains("80001 characters"),
        "{}",
        errors[0]
    );
    assert!(
        errors[0]
            .message
            .contains("MAX_FORMULA_CHARS, see docs/limits.md"),
        "{}",
        errors[0]
    );
    // In a parametric surface too.
    let text = with_object(&format!(
        "parametric = {{ x = \"u\", y = \"v\", z = \"{}\", u = [0.0, 1.0], v = [0.0, 1.0], material = \"red\" }}",
        sum(300).replace('x', "u")
    ));
    let errors = scene_errors(&text, "parametric");
    assert!(
        errors[0].message.contains("MAX_FORMULA_OPS"),
        "{}",
        errors[0]
    );
}

#[test]
fn a_formula_that_is_zero_everywhere_is_refused() {
    let implicit = |f: &str, lo: &str, hi: &str| {
        format!("implicit = {{ f = \"{f}\", bounds = [{lo}, {hi}], material = \"red\" }}")
    };
    let (lo, hi) = ("[-2.0, -2.0, -2.0]", "[2.0, 2.0, 2.0]");
    for (f, lo) in [
        ("0", lo),
        ("x - x", lo),
        ("0*y", lo),
        ("x*0 + y - y", lo),
        ("2*x - x - x", lo),
        ("(x + 1)^2 - (x^2 + 2*x + 1)", "[0.0, 0.0, 0.0]"),
        ("sqrt(x) - sqrt(x)", lo),
        // Zero only in the box: still the whole box.
        ("max(x, 0)", "[-3.0, -2.0, -2.0]"),
    ] {
        let hi = if f.starts_with("max") {
            "[-1.0, 2.0, 2.0]"
        } else {
            hi
        };
        let text = with_object(&implicit(f, lo, hi));
        let errors = scene_errors(&text, f);
        assert_eq!(errors.len(), 1, "{f}: {errors:#?}");
        let e = &errors[0];
        assert!(
            e.message
                .contains("is 0 everywhere, so every point of the bounds is on the surface"),
            "{f}: {e}"
        );
        assert!(e.hint.contains("x^2 + y^2 + z^2 - 1"), "{e}");
        // At the formula.
        let at = line_col(&text, text.rfind("f = \"").expect("f") + 4);
        assert_eq!((e.line, e.col), at, "{e}");
    }
    // A non-zero constant draws nothing: it loads, with the warning.
    for f in ["2", "y - y + 1"] {
        let loaded = parse_scene(&with_object(&implicit(f, lo, hi)), "c.toml")
            .unwrap_or_else(|e| panic!("{f}: {e}"));
        assert!(
            loaded
                .warnings
                .iter()
                .any(|w| w.message.contains("does not change sign")),
            "{f}: {:?}",
            loaded.warnings
        );
    }
    // Zero on planes, or at the grid points, is not zero everywhere.
    for f in ["x*y*z", "sin(pi*x)", "x^2 + y^2 + z^2 - 1"] {
        let text = with_object(&implicit(f, "[-8.0, -8.0, -8.0]", "[8.0, 8.0, 8.0]"));
        if let Err(e) = parse_scene(&text, "ok.toml") {
            panic!("{f}: {e}");
        }
    }
}

/// A lesson of one step with a task; the task's condition and solution
/// are `condition` and `solution`.
fn lesson(condition: &str, solution: &str) -> String {
    format!(
        "title = \"T\"\n\n[[steps]]\ntitle = \"S\"\ntext = \"t\"\nscene = \"default\"\nprobe = [0.45, 0.35]\n\n\
         [steps.task]\ngoal = \"g\"\nall = [ {{ {condition} }} ]\nhints = [\"h\"]\nsolution = {{ {solution} }}\n"
    )
}

/// The one error of a lesson that must not load, which must stand at the
/// place marked `|` in the lesson.
fn lesson_refused_at(text: &str, message: &str, hint: &str) {
    let at = line_col(text, text.find('|').expect("a mark"));
    let text = text.replacen('|', "", 1);
    let err = match parse_lesson(&text, "l.toml", "l", &BuiltIn) {
        Ok(_) => panic!("must be refused:\n{text}"),
        Err(e) => e,
    };
    let errors: Vec<&Diagnostic> = err.errors().collect();
    assert_eq!(errors.len(), 1, "{text}\n{err}");
    let e = errors[0];
    assert_eq!((e.line, e.col), at, "{text}\n{e}");
    assert!(e.message.contains(message), "{e}");
    assert!(e.hint.contains(hint), "{e}");
}

#[test]
fn the_base_lessons_load() {
    for (c, s) in [
        (
            "quantity = \"materials.red.ks\", below = 0.01",
            "\"materials.red.ks\" = 0.0",
        ),
        (
            "quantity = \"render.model\", equals = \"blinn\"",
            "\"render.model\" = \"blinn\"",
        ),
    ] {
        if let Err(e) = parse_lesson(&lesson(c, s), "l.toml", "l", &BuiltIn) {
            panic!("{c}: {e}");
        }
    }
}

#[test]
fn lesson_numbers_must_be_finite() {
    let ks = "\"materials.red.ks\" = 0.0";
    for (condition, message) in [
        (
            "quantity = \"materials.red.ks\", below = |nan",
            "below = nan is not a finite number",
        ),
        (
            "quantity = \"materials.red.ks\", above = |-inf",
            "above = -inf is not a finite number",
        ),
        (
            "quantity = \"materials.red.ks\", equals = |nan",
            "equals = nan is not a finite number",
        ),
    ] {
        lesson_refused_at(&lesson(condition, ks), message, "an ordinary number");
    }
    let below = "quantity = \"materials.red.ks\", below = 0.01";
    lesson_refused_at(
        &lesson(below, "\"materials.red.ks\" = |nan"),
        "solution \"materials.red.ks\" = nan is not a finite number",
        "",
    );
    let text = lesson(below, ks).replace(
        "probe = [0.45, 0.35]",
        "probe = [0.45, 0.35]\nset = { \"materials.red.kd\" = |inf }",
    );
    lesson_refused_at(
        &text,
        "set \"materials.red.kd\" = inf is not a finite number",
        "",
    );
    let text = lesson(below, ks).replace("probe = [0.45, 0.35]", "probe = |[nan, 0.35]");
    lesson_refused_at(&text, "probe[0] = nan is not a finite number", "");
}

#[test]
fn lesson_conditions_compare_values_of_the_quantitys_kind() {
    let model = "\"render.model\" = \"blinn\"";
    let ks = "\"materials.red.ks\" = 0.0";
    lesson_refused_at(
        &lesson("quantity = \"render.model\", equals = |3.0", model),
        "render.model is a word (phong or blinn), not a number",
        "equals = \"blinn\"",
    );
    lesson_refused_at(
        &lesson("quantity = \"render.model\", equals = |true", model),
        "render.model is a word (phong or blinn), not true or false",
        "in quotes",
    );
    lesson_refused_at(
        &lesson("quantity = \"render.model\", below = |0.5", model),
        "render.model is a word (phong or blinn), not a number: below and above compare numbers",
        "equals",
    );
    lesson_refused_at(
        &lesson(
            "quantity = \"render.model\", equals = |\"cook-torrance\"",
            model,
        ),
        "\"cook-torrance\" is not a value of render.model",
        "phong or blinn",
    );
    lesson_refused_at(
        &lesson(
            "quantity = \"render.shading\", equals = |1",
            "\"render.shading\" = \"flat\"",
        ),
        "render.shading is a word (flat, gouraud or phong), not a number",
        "",
    );
    lesson_refused_at(
        &lesson("quantity = \"materials.red.ks\", equals = |\"low\"", ks),
        "materials.red.ks is a number, not a word",
        "equals = 0.5",
    );
    lesson_refused_at(
        &lesson("quantity = \"probe.hit\", equals = |\"yes\"", ks),
        "probe.hit is a switch (true or false), not a word",
        "equals = true or equals = false",
    );
}

#[test]
fn the_words_of_word_values_are_the_words_they_take() {
    use lightlab::lesson::path::{self, Value};
    let scene = crate::util::preset("default");
    for q in [
        "render.model",
        "render.transfer",
        "render.shading",
        "quality.arithmetic",
    ] {
        let words = path::words(q).expect("a word value");
        assert!(matches!(path::get(&scene, q), Ok(Value::Text(_))), "{q}");
        for w in words {
            let mut s = scene.clone();
            path::set(&mut s, q, &Value::Text((*w).to_string())).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(path::get(&s, q), Ok(Value::Text((*w).to_string())));
        }
        let mut s = scene.clone();
        assert!(
            path::set(&mut s, q, &Value::Text("nonsense".into())).is_err(),
            "{q}"
        );
    }
    assert!(path::words("materials.red.ks").is_none());
}

/// `good.toml` with `n` more `[[objects]]` entries, entry `i` written by
/// `object(i)`; and the line of each added entry's `[[objects]]` header.
fn with_objects(n: usize, object: impl Fn(usize) -> String) -> (String, Vec<usize>) {
    let mut text = good();
    let mut lines = Vec::with_capacity(n);
    let mut line = text.matches('\n').count() + 1;
    for i in 0..n {
        let entry = format!("\n[[objects]]\n{}\n", object(i));
        lines.push(line + 1);
        line += entry.matches('\n').count();
        text.push_str(&entry);
    }
    (text, lines)
}

#[test]
fn the_triangle_budget_is_checked_before_the_triangles_are_built() {
    use lightlab::scene::limits::MAX_TRIANGLES;
    assert_eq!(MAX_TRIANGLES, 1_000_000);
    // The issue's file: 3 KB, 20 spheres of 2 * 1024 * 1023 triangles each.
    // It took 7 GB and 31 s; it is refused at the first sphere, at once.
    let sphere = |i: usize| {
        format!(
            "tessellated_sphere = {{ center = [{i}.0, 1.0, 0.0], radius = 0.5, slices = 1024, stacks = 1024, material = \"red\" }}"
        )
    };
    let (text, lines) = with_objects(20, sphere);
    assert!(text.len() < 4000, "{}", text.len());
    let start = std::time::Instant::now();
    let errors = scene_errors(&text, "20 spheres");
    assert!(start.elapsed().as_secs_f64() < 1.0, "{:?}", start.elapsed());
    assert_eq!(errors.len(), 1, "{errors:#?}");
    let e = &errors[0];
    assert_eq!(e.line, lines[0] + 1, "{e}");
    assert!(
        e.message.contains(
            "this tessellated_sphere has 2095104 triangles, which brings the scene to 2095104 (0 before it), \
             more than the limit of 1000000 (MAX_TRIANGLES, see docs/limits.md)"
        ),
        "{e}"
    );
    assert!(e.hint.contains("fewer slices and stacks"), "{e}");

    // The total counts every kind of mesh, in file order: a cube (12) and
    // an inline mesh (4) leave 999 984 triangles for the rest, so a
    // parametric surface or a tessellated sphere of exactly 1 000 000 (which
    // alone would fit) passes the limit. Nothing that large is built.
    let small = [
        "cube = { center = [-2.0, 1.0, 0.0], size = 0.5, material = \"red\" }",
        "mesh = { vertices = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]], \
         triangles = [[0, 1, 2], [1, 3, 2], [0, 2, 1], [1, 2, 3]], material = \"red\" }",
    ];
    let million = [
        (
            "parametric = { x = \"u\", y = \"v\", z = \"0\", u = [0.0, 1.0], v = [0.0, 1.0], resolution = [1000, 500], material = \"red\" }",
            "this parametric surface has 1000000 triangles",
            "lower resolution",
        ),
        (
            "tessellated_sphere = { center = [2.0, 1.0, 0.0], radius = 0.5, slices = 1000, stacks = 501, material = \"red\" }",
            "this tessellated_sphere has 1000000 triangles",
            "fewer slices and stacks",
        ),
    ];
    for (big, message, hint) in million {
        let (text, lines) = with_objects(3, |i| small.get(i).map_or(big, |s| *s).to_string());
        let errors = scene_errors(&text, big);
        assert_eq!(errors.len(), 1, "{errors:#?}");
        let e = &errors[0];
        assert_eq!(e.line, lines[2] + 1, "{e}");
        assert!(e.message.contains(message), "{e}");
        assert!(
            e.message
                .contains("which brings the scene to 1000016 (16 before it)"),
            "{e}"
        );
        assert!(e.hint.contains(hint), "{e}");
    }
    // A mesh from an OBJ file of more triangles than the limit: refused
    // after the file is read, before the mesh is built. (An inline mesh is
    // counted the same way, from its list of triangles.)
    let obj = format!(
        "v 0 0 0\nv 1 0 0\nv 0 1 0\n{}",
        "f 1 2 3\n".repeat(MAX_TRIANGLES + 1)
    );
    let text = format!(
        "{}\n[[objects]]\nmesh = {{ obj = \"big.obj\", material = \"red\" }}\n",
        good()
    );
    let err = lightlab::io::parse_scene_with(&text, "obj.toml", &|_| {
        Ok((obj.clone(), "big.obj".to_string()))
    })
    .expect_err("too many triangles");
    let e = err.errors().next().expect("an error");
    assert_eq!(e.line, text.matches('\n').count(), "{e}");
    assert!(e.message.contains("this mesh has 1000001 triangles"), "{e}");
    assert!(e.hint.contains("simplify the mesh"), "{e}");
}

#[test]
fn objects_and_lights_have_a_limit() {
    use lightlab::scene::limits::{MAX_LIGHTS, MAX_OBJECTS};
    assert_eq!((MAX_OBJECTS, MAX_LIGHTS), (10_000, 16));
    let plane =
        |_| "plane = { coefficients = [0.0, 1.0, 0.0, -1.0], material = \"red\" }".to_string();
    // good.toml has 2 objects: MAX_OBJECTS - 2 more are fine, one more not.
    let (text, _) = with_objects(MAX_OBJECTS - 2, plane);
    let loaded = parse_scene(&text, "many.toml").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(loaded.scene.objects.len(), MAX_OBJECTS);
    let (text, lines) = with_objects(MAX_OBJECTS + 1, plane);
    let errors = scene_errors(&text, "too many objects");
    assert_eq!(errors.len(), 1, "{errors:#?}");
    let e = &errors[0];
    assert_eq!(e.line, lines[MAX_OBJECTS - 2], "{e}");
    assert!(
        e.message.contains(
            "this is object 10001 of 10003, more than the limit of 10000 objects (MAX_OBJECTS, see docs/limits.md)"
        ),
        "{e}"
    );
    // Lights: good.toml has 3 (one ambient).
    let lights = |n: usize| {
        let mut text = good();
        for i in 0..n {
            text.push_str(&format!(
                "\n[[lights]]\npoint = {{ intensity = 0.01, position = [3.0, 4.0, {i}.0] }}\n"
            ));
        }
        text
    };
    let loaded =
        parse_scene(&lights(MAX_LIGHTS - 3), "lights.toml").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(loaded.scene.lights.len(), MAX_LIGHTS);
    let text = lights(MAX_LIGHTS);
    let errors = scene_errors(&text, "too many lights");
    assert_eq!(errors.len(), 1, "{errors:#?}");
    let e = &errors[0];
    let header = text
        .match_indices("[[lights]]")
        .nth(MAX_LIGHTS)
        .expect("light 17")
        .0;
    assert_eq!((e.line, e.col), line_col(&text, header), "{e}");
    assert!(
        e.message.contains("this is light 17 of 19, more than the limit of 16 lights, ambient lights included (MAX_LIGHTS, see docs/limits.md)"),
        "{e}"
    );
}

#[test]
fn scenes_built_in_code_keep_the_limits_too() {
    let mut scene = crate::util::preset("default");
    assert!(scene.problems().is_empty());
    let light = scene.lights[0].clone();
    scene.lights = vec![light; 17];
    let problems = scene.problems();
    assert!(
        problems
            .iter()
            .any(|p| p.contains("the scene has 17 lights, more than the limit of 16")),
        "{problems:?}"
    );
}
