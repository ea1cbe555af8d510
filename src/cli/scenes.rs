//! The commands on scene files: `render` (a PNG, with the probe's arrows
//! and the normal field if asked), `probe` (every intermediate value at one
//! pixel, as text or JSON) and `check` (validate files and folders of them).

use super::args::Size;
use super::{load, report, say};
use lightlab::io::{self, LoadError};
use lightlab::overlay::{self, OverlayOptions};
use lightlab::probe as probing;
use lightlab::render::Renderer;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

fn in_bounds(pixel: (u32, u32), size: Size) -> Result<(), ExitCode> {
    if pixel.0 >= size.0 || pixel.1 >= size.1 {
        eprintln!(
            "lightlab: pixel {},{} is outside the {}x{} image; x must be < {} and y < {}",
            pixel.0, pixel.1, size.0, size.1, size.0, size.1
        );
        return Err(ExitCode::from(2));
    }
    Ok(())
}

/// `lightlab render`: one frame of the scene, as its `[quality]` asks, to a
/// PNG.
pub(crate) fn render(
    scene: &Path,
    output: &Path,
    size: Size,
    probe_px: Option<(u32, u32)>,
    stats: bool,
    threads: usize,
    normal_field: bool,
) -> ExitCode {
    // A bad output path is reported before any time is spent rendering.
    if let Err(e) = io::check_output(output) {
        eprintln!("lightlab: {e}");
        return ExitCode::from(2);
    }
    let scene = match load(scene) {
        Ok(s) => s,
        Err(c) => return c,
    };
    if let Some(p) = probe_px
        && let Err(c) = in_bounds(p, size)
    {
        return c;
    }
    let mut r = Renderer::new(threads);
    // One frame, no edit after it: no re-shade cache.
    r.set_keep_cache(false);
    let frame = lightlab::render::quality::render_frame(&mut r, &scene, size.0, size.1);
    let mut rgba = frame.rgba.clone();
    if normal_field {
        overlay::draw_normal_field(&mut rgba, size.0, size.1, &scene, (size.1 / 16).max(12));
    }
    if let Some((x, y)) = probe_px {
        let p = probing::probe(&scene, size.0, size.1, x, y);
        overlay::draw_probe(
            &mut rgba,
            size.0,
            size.1,
            &scene,
            &p,
            &OverlayOptions {
                tangents: normal_field,
                ..OverlayOptions::default()
            },
        );
    }
    if let Err(e) = io::write_png(output, size.0, size.1, &rgba) {
        eprintln!("lightlab: {e}");
        return ExitCode::from(1);
    }
    if frame.stats.rays.budget_cut > 0 {
        eprintln!(
            "lightlab: note: {} pixels reached the ray budget ({} rays behind one pixel); \
             their mirror and glass reflections were cut short (lower kr, kt or max_depth)",
            frame.stats.rays.budget_cut,
            lightlab::pixel::trace::PIXEL_RAY_BUDGET
        );
    }
    if stats {
        match serde_json::to_string_pretty(&frame.stats) {
            Ok(s) => say(&s),
            Err(e) => {
                eprintln!("lightlab: {e}");
                return ExitCode::from(1);
            }
        }
    }
    ExitCode::SUCCESS
}

/// `lightlab probe`: the lighting at one pixel, step by step or as JSON.
pub(crate) fn probe(scene: &Path, pixel: (u32, u32), size: Size, json: bool) -> ExitCode {
    let scene = match load(scene) {
        Ok(s) => s,
        Err(c) => return c,
    };
    if let Err(c) = in_bounds(pixel, size) {
        return c;
    }
    let p = probing::probe(&scene, size.0, size.1, pixel.0, pixel.1);
    if json {
        match serde_json::to_string_pretty(&p) {
            Ok(s) => say(&s),
            Err(e) => {
                eprintln!("lightlab: {e}");
                return ExitCode::from(1);
            }
        }
    } else {
        say(p.explain().trim_end());
    }
    ExitCode::SUCCESS
}

/// Every file named, and every `.toml` file inside a directory named
/// (sorted, sub-directories included), plus a message for each directory
/// that cannot be listed.
///
/// Directories are walked once each, by their canonical path: a symbolic
/// link back to a folder already walked (`ln -s . loop`) is skipped, so a
/// cycle cannot make the walk go on forever.
fn collect(
    files: &[PathBuf],
    seen: &mut std::collections::HashSet<PathBuf>,
    out: &mut Vec<PathBuf>,
    problems: &mut Vec<String>,
) {
    for f in files {
        if !f.is_dir() {
            out.push(f.clone());
            continue;
        }
        let canonical = std::fs::canonicalize(f).unwrap_or_else(|_| f.clone());
        if !seen.insert(canonical) {
            continue;
        }
        let entries = match std::fs::read_dir(f) {
            Ok(rd) => rd,
            Err(e) => {
                problems.push(format!("{}: cannot read the folder: {e}", f.display()));
                continue;
            }
        };
        let mut inner: Vec<PathBuf> = entries
            .flatten()
            .map(|e| e.path())
            .filter(|p| p.is_dir() || p.extension().is_some_and(|e| e == "toml"))
            .collect();
        inner.sort();
        collect(&inner, seen, out, problems);
    }
}

/// Checks one file: a scene, a lesson (it has `[[steps]]`), or a PNG
/// exported by Light Lab (its embedded scene is checked). Prints `ok` or
/// the diagnostics; true when it has no error.
fn check_one(f: &Path) -> bool {
    let name = f.display().to_string();
    let text = if io::png_scene::is_png(f) {
        match io::png_scene::read(f) {
            Ok(Some(t)) => t,
            Ok(None) => {
                eprintln!(
                    "{name}: this PNG carries no scene (only images exported by Light Lab do)"
                );
                return false;
            }
            Err(e) => {
                eprintln!("{e}");
                return false;
            }
        }
    } else {
        let what = "scene or lesson file";
        match io::read::read_text(f, io::read::MAX_SCENE_BYTES, what) {
            Ok(t) => t,
            Err(e) => {
                report(&LoadError::from(e));
                return false;
            }
        }
    };
    if io::lesson::is_lesson(&text) {
        return match io::lesson::parse_lesson_file(&text, f) {
            Ok(l) => {
                say(&format!("{name}: ok (lesson, {} steps)", l.steps.len()));
                true
            }
            Err(e) => {
                report(&e);
                false
            }
        };
    }
    match io::parse_scene(&text, &name) {
        Ok(l) => {
            for w in &l.warnings {
                say(&w.to_string());
            }
            say(&format!("{name}: ok"));
            true
        }
        Err(e) => {
            report(&e);
            false
        }
    }
}

/// `lightlab check`: every file named and every `.toml` in the folders
/// named; exit 1 if any has an error, 2 if none is found.
pub(crate) fn check(files: &[PathBuf]) -> ExitCode {
    let (mut found, mut problems) = (Vec::new(), Vec::new());
    collect(
        files,
        &mut std::collections::HashSet::new(),
        &mut found,
        &mut problems,
    );
    for p in &problems {
        eprintln!("lightlab: {p}");
    }
    if found.is_empty() {
        let names: Vec<String> = files.iter().map(|f| f.display().to_string()).collect();
        eprintln!(
            "lightlab: no scene or lesson files (.toml) in {}\n  \
             hint: give scene files, lesson files or folders that hold them",
            names.join(", ")
        );
        return ExitCode::from(2);
    }
    let bad = found.iter().filter(|f| !check_one(f)).count() + problems.len();
    if bad > 0 {
        eprintln!(
            "{bad} of {} files have errors",
            found.len() + problems.len()
        );
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    }
}
