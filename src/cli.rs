//! The `lightlab` command line (docs/scene-format.md section 4): argument parsing and the
//! headless commands. `main.rs` only calls [`run`].

use crate::io::{self, LoadError};
use crate::lesson::quiz::{self, Kind};
use crate::lesson::worksheet;
use crate::overlay::{self, OverlayOptions};
use crate::probe;
use crate::render::{RenderPath, Renderer, SimdLevel};
use clap::{Parser, Subcommand};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

/// Light Lab: an interactive laboratory for light sources and the Phong model.
#[derive(Parser, Debug)]
#[command(name = "lightlab", version, about)]
pub struct Cli {
    /// What to do; without a command the app opens with the default scene.
    #[command(subcommand)]
    pub command: Option<Command>,
    /// Start the app in presenter mode (the picture large, the numbers at S
    /// beside it, high contrast): for a projector.
    #[arg(long)]
    pub presenter: bool,
}

/// A `WxH` image size.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Size(pub u32, pub u32);

fn parse_size(s: &str) -> Result<Size, String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("'{s}' is not a size; write WIDTHxHEIGHT, e.g. 640x480"))?;
    let w: u32 = w
        .trim()
        .parse()
        .map_err(|_| format!("'{w}' is not a width in pixels"))?;
    let h: u32 = h
        .trim()
        .parse()
        .map_err(|_| format!("'{h}' is not a height in pixels"))?;
    use crate::scene::limits::{MAX_IMAGE_PIXELS, MAX_IMAGE_SIDE};
    if w == 0 || h == 0 || w > MAX_IMAGE_SIDE || h > MAX_IMAGE_SIDE {
        return Err(format!(
            "size {w}x{h} is out of range; each side must be 1 to {MAX_IMAGE_SIDE} pixels \
             (MAX_IMAGE_SIDE, see docs/limits.md)"
        ));
    }
    if u64::from(w) * u64::from(h) > MAX_IMAGE_PIXELS {
        return Err(format!(
            "size {w}x{h} is {} pixels; an image may have at most {MAX_IMAGE_PIXELS} \
             (4096x4096; MAX_IMAGE_PIXELS, see docs/limits.md)",
            u64::from(w) * u64::from(h)
        ));
    }
    Ok(Size(w, h))
}

/// `--threads`: 0 (one per core) to [`MAX_THREADS`].
///
/// [`MAX_THREADS`]: crate::scene::limits::MAX_THREADS
fn parse_threads(s: &str) -> Result<usize, String> {
    use crate::scene::limits::MAX_THREADS;
    let n: usize = s
        .trim()
        .parse()
        .map_err(|_| format!("'{s}' is not a number of threads"))?;
    if n > MAX_THREADS {
        return Err(format!(
            "{n} threads is more than the {MAX_THREADS} Light Lab starts \
             (MAX_THREADS, see docs/limits.md); 0 means one per core"
        ));
    }
    Ok(n)
}

/// A whole number from 1 to `most`, or a message that names the limit
/// (`limit`, a constant of `scene::limits`) and what is counted.
fn parse_one_to(s: &str, most: usize, what: &str, limit: &str) -> Result<usize, String> {
    let n: usize = s
        .trim()
        .parse()
        .map_err(|_| format!("'{s}' is not a number of {what}"))?;
    if n == 0 || n > most {
        return Err(format!(
            "give 1 to {most} {what}, not {n} ({limit}, see docs/limits.md)"
        ));
    }
    Ok(n)
}

/// `--count` of a quiz: 1 to [`MAX_QUIZ_QUESTIONS`].
///
/// [`MAX_QUIZ_QUESTIONS`]: crate::scene::limits::MAX_QUIZ_QUESTIONS
fn parse_count(s: &str) -> Result<usize, String> {
    use crate::scene::limits::MAX_QUIZ_QUESTIONS;
    parse_one_to(s, MAX_QUIZ_QUESTIONS, "questions", "MAX_QUIZ_QUESTIONS")
}

/// `--runs` of a benchmark: 1 to [`MAX_BENCH_RUNS`].
///
/// [`MAX_BENCH_RUNS`]: crate::scene::limits::MAX_BENCH_RUNS
fn parse_runs(s: &str) -> Result<usize, String> {
    use crate::scene::limits::MAX_BENCH_RUNS;
    parse_one_to(s, MAX_BENCH_RUNS, "timed runs", "MAX_BENCH_RUNS")
}

/// `--reference-samples`: a square number in [`REFERENCE_SAMPLES`].
///
/// [`REFERENCE_SAMPLES`]: crate::scene::limits::REFERENCE_SAMPLES
fn parse_reference_samples(s: &str) -> Result<u32, String> {
    use crate::scene::limits::REFERENCE_SAMPLES;
    let n: u32 = s
        .trim()
        .parse()
        .map_err(|_| format!("'{s}' is not a number of samples"))?;
    let root = f64::from(n).sqrt().round() as u32;
    if !REFERENCE_SAMPLES.contains(&n) || root * root != n {
        let (lo, hi) = (REFERENCE_SAMPLES.start(), REFERENCE_SAMPLES.end());
        return Err(format!(
            "the reference takes a square number of samples per pixel (a grid) from {lo} \
             to {hi}, above the 64 it is compared with: e.g. 100, 256 or 1024, not {n} \
             (REFERENCE_SAMPLES, see docs/limits.md)"
        ));
    }
    Ok(n)
}

fn parse_pixel(s: &str) -> Result<(u32, u32), String> {
    let (x, y) = s
        .split_once(',')
        .ok_or_else(|| format!("'{s}' is not a pixel; write X,Y, e.g. 320,200"))?;
    let x: u32 = x
        .trim()
        .parse()
        .map_err(|_| format!("'{x}' is not a pixel column"))?;
    let y: u32 = y
        .trim()
        .parse()
        .map_err(|_| format!("'{y}' is not a pixel row"))?;
    Ok((x, y))
}

/// The subcommands.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// Open the app with a scene, a lesson, or a PNG exported by Light Lab.
    Open {
        /// A scene or a lesson (.toml), or a PNG that carries its scene.
        file: PathBuf,
        /// Render one frame of the whole window to this PNG and exit.
        #[arg(long)]
        screenshot: Option<PathBuf>,
        /// Select this pixel of the viewport image (X,Y) as the probe point.
        #[arg(long, value_parser = parse_pixel)]
        probe: Option<(u32, u32)>,
        /// Start in presenter mode (the picture large, the numbers at S
        /// beside it, high contrast): for a projector.
        #[arg(long)]
        presenter: bool,
    },
    /// Render a scene to a PNG file.
    Render {
        /// The scene file.
        scene: PathBuf,
        /// Output PNG.
        #[arg(short = 'o', long = "output")]
        output: PathBuf,
        /// Image size.
        #[arg(long, value_parser = parse_size, default_value = "640x480")]
        size: Size,
        /// Draw N, V, L, R at this pixel.
        #[arg(long, value_parser = parse_pixel)]
        probe: Option<(u32, u32)>,
        /// Print what the frame computed as JSON on stdout.
        #[arg(long)]
        stats: bool,
        /// Render threads (0: one per core).
        #[arg(long, default_value_t = 0, value_parser = parse_threads)]
        threads: usize,
        /// Draw the normal field (short normals on a grid), and dP/du, dP/dv
        /// at the probed point of a parametric surface.
        #[arg(long)]
        normal_field: bool,
    },
    /// Print every intermediate value of the lighting at one pixel.
    Probe {
        /// The scene file.
        scene: PathBuf,
        /// The pixel X,Y (from the top-left corner).
        #[arg(long, value_parser = parse_pixel)]
        pixel: (u32, u32),
        /// Image size.
        #[arg(long, value_parser = parse_size, default_value = "640x480")]
        size: Size,
        /// Print JSON instead of the step-by-step text.
        #[arg(long)]
        json: bool,
    },
    /// Validate scene files (and directories of them); exit 1 on any error,
    /// 2 when no file is found.
    Check {
        /// Files or directories; a PNG exported by Light Lab: its scene.
        #[arg(required = true)]
        files: Vec<PathBuf>,
    },
    /// Quizzes on light types and the Phong model: answer in the terminal,
    /// or export for a learning platform.
    Quiz {
        /// `export` writes the quiz for an LMS instead of asking it here.
        #[command(subcommand)]
        export: Option<QuizExport>,
        /// The seed: the same seed gives the same quiz.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Number of questions.
        #[arg(long, default_value_t = 10, value_parser = parse_count)]
        count: usize,
        /// Question kinds, comma separated: light-struct, light-image,
        /// light-behaviour, numeric, spot-the-bug (default: all).
        #[arg(long, value_delimiter = ',')]
        kinds: Vec<String>,
        /// Write the scores as CSV to this file at the end.
        #[arg(long)]
        csv: Option<PathBuf>,
        /// The student's name, written into the CSV.
        #[arg(long, default_value = "student")]
        student: String,
        /// Where the pictures of picture questions are written as PNG
        /// (default: a folder in the system's temporary directory).
        #[arg(long)]
        pictures: Option<PathBuf>,
    },
    /// The lecture's computation at a surface point, by hand: given P, Q, S
    /// and the surface, type L, V, N, R_vec, R, cos θ, cos^n φ, the terms
    /// and I, each checked as it is entered; or export printable sheets.
    Worksheet {
        /// `export` writes sheets with their answer key instead of asking
        /// one here.
        #[command(subcommand)]
        export: Option<WorksheetExport>,
        /// The seed: the same seed gives the same sheet.
        #[arg(long, default_value_t = 1)]
        seed: u64,
    },
    /// Measure speed (and, later, what accuracy costs in time).
    Bench {
        /// What to measure.
        #[command(subcommand)]
        what: Option<BenchWhat>,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
}

/// Quiz export.
#[derive(Subcommand, Debug)]
pub enum QuizExport {
    /// Write the quiz as Moodle XML, GIFT or JSON.
    Export {
        /// moodle, gift or json.
        #[arg(long, default_value = "moodle")]
        format: String,
        /// The seed.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Number of questions.
        #[arg(long, default_value_t = 10, value_parser = parse_count)]
        count: usize,
        /// Question kinds, comma separated (default: all).
        #[arg(long, value_delimiter = ',')]
        kinds: Vec<String>,
        /// Output file (default: standard output).
        #[arg(short = 'o', long = "output")]
        output: Option<PathBuf>,
    },
}

/// Worksheet export.
#[derive(Subcommand, Debug)]
pub enum WorksheetExport {
    /// Write worksheets (seeds SEED, SEED + 1, ...) as Markdown or HTML with
    /// an answer key, or as GIFT items for Moodle.
    Export {
        /// markdown, html or gift.
        #[arg(long, default_value = "html")]
        format: String,
        /// The first sheet's seed.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Number of sheets.
        #[arg(long, default_value_t = 1, value_parser = parse_count)]
        count: usize,
        /// Leave out the answer key (Markdown and HTML).
        #[arg(long)]
        no_key: bool,
        /// Output file (default: standard output).
        #[arg(short = 'o', long = "output")]
        output: Option<PathBuf>,
    },
}

/// Benchmarks.
#[derive(Subcommand, Debug)]
pub enum BenchWhat {
    /// What accuracy costs in time: each knob's settings, timed and
    /// compared with an f64, many-samples reference.
    Accuracy {
        /// The scene (default: the built-in default scene).
        scene: Option<PathBuf>,
        /// Image size.
        #[arg(long, value_parser = parse_size, default_value = "320x240")]
        size: Size,
        /// Timed runs per setting (after one warm-up).
        #[arg(long, default_value_t = 5, value_parser = parse_runs)]
        runs: usize,
        /// Samples per pixel of the reference (a square number, 81 to 1024).
        #[arg(long, default_value_t = 256, value_parser = parse_reference_samples)]
        reference_samples: u32,
        /// Knobs, comma separated: samples, arithmetic, depth, power, srgb, path,
        /// tessellation, shading, normals (default: all that apply to the scene).
        #[arg(long, value_delimiter = ',')]
        knobs: Vec<String>,
        /// Print JSON instead of the table.
        #[arg(long)]
        json: bool,
        /// Draw the error-versus-time plot to this PNG.
        #[arg(long)]
        plot: Option<PathBuf>,
        /// Write the error heatmap of each setting into this folder.
        #[arg(long)]
        heatmaps: Option<PathBuf>,
    },
    /// Median time of a full frame and of a lighting-only re-shade.
    Speed {
        /// The scene (default: assets/scenes/default.toml, built in).
        scene: Option<PathBuf>,
        /// Image size.
        #[arg(long, value_parser = parse_size, default_value = "1920x1080")]
        size: Size,
        /// Timed runs of each (after one warm-up).
        #[arg(long, default_value_t = 15, value_parser = parse_runs)]
        runs: usize,
        /// Render threads (0: one per core).
        #[arg(long, default_value_t = 0, value_parser = parse_threads)]
        threads: usize,
        /// Which implementation of the passes: the SIMD fast path or the
        /// scalar reference.
        #[arg(long, value_enum, default_value = "fast")]
        path: PathArg,
        /// The fast path's kernels (default: the best this CPU has).
        #[arg(long, value_enum)]
        simd: Option<SimdArg>,
        /// Run the generic packet kernels even where a hand-written
        /// kernel (AVX-512, AVX2) applies (to see what it gains).
        #[arg(long)]
        generic_kernels: bool,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
}

/// `--path` of `bench speed`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum PathArg {
    /// SIMD packets with run-time CPU dispatch (the default renderer).
    Fast,
    /// One pixel at a time: the readable reference.
    Scalar,
}

/// `--simd` of `bench speed`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum SimdArg {
    /// AVX-512: one 512-bit register per 16-lane value.
    Avx512,
    /// AVX2 and FMA: two 256-bit registers per 16-lane value.
    Avx2,
    /// The target's baseline instructions (SSE2 on x86-64), no FMA.
    Baseline,
}

/// The built-in default scene (also `assets/scenes/default.toml`).
pub const DEFAULT_SCENE: &str = include_str!("../assets/scenes/default.toml");

/// Prints to stdout; a closed pipe (`lightlab probe ... | head`) is not an error.
fn say(s: &str) {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    let _ = writeln!(out, "{s}");
}

fn report(e: &LoadError) {
    eprintln!("{e}");
}

/// The scene at `path`, or the built-in default scene.
fn scene_or_default(path: Option<&Path>) -> Result<crate::scene::Scene, ExitCode> {
    match path {
        Some(p) => load(p),
        None => io::parse_scene(DEFAULT_SCENE, "assets/scenes/default.toml")
            .map(|l| l.scene)
            .map_err(|e| {
                report(&e);
                ExitCode::from(1)
            }),
    }
}

fn load(path: &Path) -> Result<crate::scene::Scene, ExitCode> {
    match io::load_scene(path) {
        Ok(l) => {
            for w in &l.warnings {
                eprintln!("{w}");
            }
            Ok(l.scene)
        }
        Err(e) => {
            report(&e);
            Err(ExitCode::from(1))
        }
    }
}

/// What `lightlab open` (or `lightlab` alone) asks the app for.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct OpenRequest {
    /// The file to open (None: the last scene, or the default).
    pub file: Option<PathBuf>,
    /// Write one frame of the window here and exit.
    pub screenshot: Option<PathBuf>,
    /// A viewport pixel to probe.
    pub probe: Option<(u32, u32)>,
    /// Start in presenter mode.
    pub presenter: bool,
}

/// Runs a parsed command line. `open_app` opens the GUI (None when built
/// without it).
pub fn run(cli: Cli, open_app: Option<&dyn Fn(OpenRequest) -> ExitCode>) -> ExitCode {
    match cli.command {
        None => match open_app {
            Some(f) => f(OpenRequest {
                presenter: cli.presenter,
                ..OpenRequest::default()
            }),
            None => no_gui(),
        },
        Some(Command::Open {
            file,
            screenshot,
            probe,
            presenter,
        }) => match open_app {
            Some(f) => f(OpenRequest {
                file: Some(file),
                screenshot,
                probe,
                presenter: presenter || cli.presenter,
            }),
            None => no_gui(),
        },
        Some(Command::Render {
            scene,
            output,
            size,
            probe,
            stats,
            threads,
            normal_field,
        }) => render(&scene, &output, size, probe, stats, threads, normal_field),
        Some(Command::Probe {
            scene,
            pixel,
            size,
            json,
        }) => probe_cmd(&scene, pixel, size, json),
        Some(Command::Check { files }) => check(&files),
        Some(Command::Worksheet { export, seed }) => match export {
            Some(WorksheetExport::Export {
                format,
                seed,
                count,
                no_key,
                output,
            }) => worksheet_export(&format, seed, count, !no_key, output.as_deref()),
            None => worksheet_terminal(seed),
        },
        Some(Command::Quiz {
            export,
            seed,
            count,
            kinds,
            csv,
            student,
            pictures,
        }) => match export {
            Some(QuizExport::Export {
                format,
                seed,
                count,
                kinds,
                output,
            }) => quiz_export(&format, seed, count, &kinds, output.as_deref()),
            None => quiz_terminal(&TerminalQuiz {
                seed,
                count,
                kinds: &kinds,
                csv: csv.as_deref(),
                student: &student,
                pictures: pictures.as_deref(),
            }),
        },
        Some(Command::Bench { what, json }) => match what {
            Some(BenchWhat::Speed {
                scene,
                size,
                runs,
                threads,
                path,
                simd,
                generic_kernels,
                json: j,
            }) => bench_speed(
                scene.as_deref(),
                size,
                runs,
                SpeedOptions {
                    threads,
                    path,
                    simd,
                    generic_kernels,
                },
                json || j,
            ),
            Some(BenchWhat::Accuracy {
                scene,
                size,
                runs,
                reference_samples,
                knobs,
                json: j,
                plot,
                heatmaps,
            }) => bench_accuracy(&AccuracyArgs {
                scene,
                size,
                runs,
                reference_samples,
                knobs,
                json: json || j,
                plot,
                heatmaps,
            }),
            None => bench_speed(None, Size(1920, 1080), 15, SpeedOptions::default(), json),
        },
    }
}

fn no_gui() -> ExitCode {
    eprintln!(
        "lightlab: this build has no app (built without the `gui` feature); \
         use `lightlab render`, `probe` or `check`, or rebuild with default features"
    );
    ExitCode::from(2)
}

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

fn render(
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
    let frame = crate::render::quality::render_frame(&mut r, &scene, size.0, size.1);
    let mut rgba = frame.rgba.clone();
    if normal_field {
        overlay::draw_normal_field(&mut rgba, size.0, size.1, &scene, (size.1 / 16).max(12));
    }
    if let Some((x, y)) = probe_px {
        let p = probe::probe(&scene, size.0, size.1, x, y);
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
            crate::pixel::trace::PIXEL_RAY_BUDGET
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

fn probe_cmd(scene: &Path, pixel: (u32, u32), size: Size, json: bool) -> ExitCode {
    let scene = match load(scene) {
        Ok(s) => s,
        Err(c) => return c,
    };
    if let Err(c) = in_bounds(pixel, size) {
        return c;
    }
    let p = probe::probe(&scene, size.0, size.1, pixel.0, pixel.1);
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

fn check(files: &[PathBuf]) -> ExitCode {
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

fn parse_kinds(kinds: &[String]) -> Result<Vec<Kind>, ExitCode> {
    kinds
        .iter()
        .map(|k| {
            Kind::from_name(k.trim()).ok_or_else(|| {
                let all: Vec<&str> = Kind::ALL.iter().map(|k| k.name()).collect();
                eprintln!(
                    "lightlab: '{k}' is not a question kind; kinds: {}",
                    all.join(", ")
                );
                ExitCode::from(2)
            })
        })
        .collect()
}

fn quiz_export(
    format: &str,
    seed: u64,
    count: usize,
    kinds: &[String],
    output: Option<&Path>,
) -> ExitCode {
    let kinds = match parse_kinds(kinds) {
        Ok(k) => k,
        Err(c) => return c,
    };
    let questions = quiz::generate(seed, count, &kinds);
    let text = match format {
        "moodle" | "xml" => io::quiz::moodle_xml(&questions),
        "gift" => io::quiz::gift(&questions),
        "json" => io::quiz::json(&questions, seed),
        other => {
            eprintln!("lightlab: '{other}' is not an export format; use moodle, gift or json");
            return ExitCode::from(2);
        }
    };
    let text = match text {
        Ok(t) => t,
        Err(e) => {
            eprintln!("lightlab: {e}");
            return ExitCode::from(1);
        }
    };
    match output {
        Some(p) => match std::fs::write(p, text) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("lightlab: {}: cannot write: {e}", p.display());
                ExitCode::from(1)
            }
        },
        None => {
            say(text.trim_end());
            ExitCode::SUCCESS
        }
    }
}

/// Writes `text` to `output`, or to standard output.
fn write_out(text: &str, output: Option<&Path>) -> ExitCode {
    match output {
        Some(p) => match std::fs::write(p, text) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("lightlab: {}: cannot write: {e}", p.display());
                ExitCode::from(1)
            }
        },
        None => {
            say(text.trim_end());
            ExitCode::SUCCESS
        }
    }
}

fn worksheet_export(
    format: &str,
    seed: u64,
    count: usize,
    key: bool,
    output: Option<&Path>,
) -> ExitCode {
    let sheets: Vec<worksheet::Sheet> = (0..count as u64)
        .map(|i| worksheet::generate(seed.wrapping_add(i)))
        .collect();
    let text = match format {
        "markdown" | "md" => io::worksheet::markdown(&sheets, key),
        "html" => io::worksheet::html(&sheets, key),
        "gift" => io::worksheet::gift(&sheets),
        other => {
            eprintln!("lightlab: '{other}' is not a worksheet format; use markdown, html or gift");
            return ExitCode::from(2);
        }
    };
    write_out(&text, output)
}

/// Works through one sheet on the terminal: each step is asked until it is
/// right or the student types `show` for the correct value (the next steps
/// go on from it); an entry that is not a value is asked again.
fn worksheet_terminal(seed: u64) -> ExitCode {
    use std::io::BufRead;
    let mut run = worksheet::Run::new(worksheet::generate(seed));
    say(&format!(
        "Light Lab worksheet {seed}: the lecture's computation at a surface point S.\nGiven:"
    ));
    for g in &run.sheet.given {
        say(&format!("  {g}"));
    }
    say(
        "Type each value to 4 decimals (a vector as three numbers, e.g. 0.6, 0, 0.8); \
         'show' gives the correct value and goes on, 'quit' stops.",
    );
    let stdin = std::io::stdin();
    let mut lines = stdin.lock().lines();
    let total = run.sheet.steps.len();
    'steps: while let Some(step) = run.current().cloned() {
        say(&format!(
            "\nStep {} of {total}: {}",
            run.index + 1,
            step.prompt
        ));
        loop {
            let Some(Ok(line)) = lines.next() else {
                break 'steps;
            };
            let word = line.trim().to_lowercase();
            if word == "quit" || word == "q" {
                break 'steps;
            }
            if word == "show" || word == "?" {
                say(&format!(
                    "{} = {}. {}.",
                    step.id.symbol(),
                    step.answer.text(step.id),
                    step.working
                ));
                run.show();
                continue 'steps;
            }
            match worksheet::parse_value(step.id.is_vector(), &line) {
                Ok(v) => {
                    let verdict = run.submit(v);
                    if let Some(verdict) = verdict {
                        say(&verdict.message(&step));
                        if verdict.is_right() {
                            continue 'steps;
                        }
                        say("Try again, or type 'show' for the correct value:");
                    }
                }
                Err(why) => say(&format!("{why}. Try again:")),
            }
        }
    }
    say(&format!("\n{}.", run.summary()));
    ExitCode::SUCCESS
}

/// What `lightlab quiz` asks for.
struct TerminalQuiz<'a> {
    seed: u64,
    count: usize,
    kinds: &'a [String],
    csv: Option<&'a Path>,
    student: &'a str,
    pictures: Option<&'a Path>,
}

/// Asks the quiz on the terminal: one answer per line (a letter or the
/// words of a choice, or a number). An entry it cannot read is asked again
/// (it costs no point); pictures are written as PNG files it names.
fn quiz_terminal(t: &TerminalQuiz<'_>) -> ExitCode {
    use std::io::BufRead;
    let kinds = match parse_kinds(t.kinds) {
        Ok(k) => k,
        Err(c) => return c,
    };
    let questions = quiz::generate(t.seed, t.count, &kinds);
    let dir = t.pictures.map_or_else(
        || std::env::temp_dir().join(format!("lightlab-quiz-{}", t.seed)),
        Path::to_path_buf,
    );
    let stdin = std::io::stdin();
    let mut lines = stdin.lock().lines();
    let mut responses = Vec::new();
    let mut right = 0;
    'questions: for q in &questions {
        say(&format!(
            "\nQuestion {} of {} ({})",
            q.number,
            questions.len(),
            q.kind.name()
        ));
        say(&q.prompt);
        if let Some(c) = &q.code {
            say(c);
        }
        if !q.pictures.is_empty() {
            match write_pictures(&dir, q) {
                Ok(files) => {
                    for (name, file) in files {
                        say(&format!("  picture {name}: {}", file.display()));
                    }
                }
                Err(e) => say(&format!(
                    "(the pictures could not be written: {e}; this question is skipped)"
                )),
            }
        }
        for (i, c) in q.choices.iter().enumerate() {
            say(&format!("  {}) {c}", (b'a' + i as u8) as char));
        }
        let r = loop {
            let Some(Ok(line)) = lines.next() else {
                responses.push(None);
                break 'questions;
            };
            match quiz::parse_response(q, &line) {
                Ok(r) => break r,
                Err(why) => say(&format!("{why}. Try again:")),
            }
        };
        let g = q.grade(&r);
        right += usize::from(g.correct);
        say(&g.feedback);
        say(&q.solution);
        responses.push(Some(r));
    }
    say(&format!("\nScore: {right} of {}", questions.len()));
    if let Some(p) = t.csv {
        responses.resize(questions.len(), None);
        let csv = quiz::scores_csv(t.student, t.seed, &questions, &responses);
        if let Err(e) = std::fs::write(p, csv) {
            eprintln!("lightlab: {}: cannot write: {e}", p.display());
            return ExitCode::from(1);
        }
    }
    ExitCode::SUCCESS
}

/// Writes a question's pictures as `question-N-A.png`, ... into `dir`;
/// returns each picture's letter and file.
fn write_pictures(dir: &Path, q: &quiz::Question) -> Result<Vec<(char, PathBuf)>, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let (w, h) = io::quiz::PICTURE_SIZE;
    let mut out = Vec::new();
    for (i, p) in q.pictures.iter().enumerate() {
        let letter = char::from(b'A' + i as u8);
        let file = dir.join(format!("question-{}-{letter}.png", q.number));
        let png = io::quiz::png_bytes(w, h, &io::quiz::picture_rgba(p))?;
        std::fs::write(&file, png).map_err(|e| format!("{}: {e}", file.display()))?;
        out.push((letter, file));
    }
    Ok(out)
}

struct AccuracyArgs {
    scene: Option<PathBuf>,
    size: Size,
    runs: usize,
    reference_samples: u32,
    knobs: Vec<String>,
    json: bool,
    plot: Option<PathBuf>,
    heatmaps: Option<PathBuf>,
}

fn bench_accuracy(a: &AccuracyArgs) -> ExitCode {
    use crate::accuracy;
    let scene = match scene_or_default(a.scene.as_deref()) {
        Ok(s) => s,
        Err(c) => return c,
    };
    let knobs: Vec<&str> = if a.knobs.is_empty() {
        accuracy::KNOBS.to_vec()
    } else {
        a.knobs.iter().map(|k| k.trim()).collect()
    };
    if let Some(bad) = knobs.iter().find(|k| !accuracy::KNOBS.contains(k)) {
        eprintln!(
            "lightlab: '{bad}' is not a knob; knobs: {}",
            accuracy::KNOBS.join(", ")
        );
        return ExitCode::from(2);
    }
    let (w, h) = (a.size.0, a.size.1);
    let (rep, references) = accuracy::measure(
        &scene,
        w,
        h,
        &knobs,
        a.runs,
        a.reference_samples,
        &mut |_, _| true,
    );
    if let Some(dir) = &a.heatmaps {
        if let Err(e) = std::fs::create_dir_all(dir) {
            eprintln!("lightlab: {}: {e}", dir.display());
            return ExitCode::from(1);
        }
        let mut r = Renderer::new(0);
        for knob in &knobs {
            for s in accuracy::settings(knob, &scene) {
                let img = accuracy::render_setting(&scene, w, h, &s, &mut r);
                let Some((_, reference)) = references.iter().find(|(k, _)| k == knob) else {
                    continue;
                };
                let heat = accuracy::heatmap(&img, reference, 0.1);
                let name = s.name().replace(' ', "-");
                if let Err(e) = io::write_png(&dir.join(format!("{knob}-{name}.png")), w, h, &heat)
                {
                    eprintln!("lightlab: {e}");
                    return ExitCode::from(1);
                }
            }
        }
    }
    if let Some(p) = &a.plot {
        let (pw, ph) = (800, 560);
        match crate::plot::accuracy_plot(&rep, pw, ph) {
            Some(px) => {
                if let Err(e) = io::write_png(p, pw, ph, &px) {
                    eprintln!("lightlab: {e}");
                    return ExitCode::from(1);
                }
            }
            None => {
                eprintln!("lightlab: cannot draw the plot");
                return ExitCode::from(1);
            }
        }
    }
    if a.json {
        match serde_json::to_string_pretty(&rep) {
            Ok(s) => say(&s),
            Err(e) => {
                eprintln!("lightlab: {e}");
                return ExitCode::from(1);
            }
        }
        return ExitCode::SUCCESS;
    }
    say(&format!(
        "{w}x{h}, {} timed runs per setting; each knob is compared with its own f64 reference ({:.0} ms in all)",
        rep.runs, rep.reference_ms
    ));
    say(&format!(
        "{:<11} {:<9} {:>10} {:>9} {:>9} {:>8} {:>9}",
        "knob", "setting", "ms", "RMSE", "max err", "PSNR", "% off"
    ));
    for (i, r) in rep.rows.iter().enumerate() {
        let psnr = if r.error.psnr.is_finite() {
            format!("{:.1}", r.error.psnr)
        } else {
            "inf".into()
        };
        say(&format!(
            "{:<11} {:<9} {:>10.2} {:>9.5} {:>9.4} {:>8} {:>8.2}%{}",
            r.knob,
            r.setting,
            r.ms.median,
            r.error.rmse,
            r.error.max_error,
            psnr,
            r.error.pct_off,
            if accuracy::on_pareto_front(&rep.rows, i) {
                "  *"
            } else {
                ""
            }
        ));
    }
    let mut refs: Vec<(&str, &str)> = rep
        .rows
        .iter()
        .map(|r| (r.knob, r.reference.as_str()))
        .collect();
    refs.dedup();
    for (k, r) in refs {
        say(&format!("reference of {k}: {r}"));
    }
    say("* = on the knob's Pareto front (nothing else is both faster and more accurate)");
    for i in 0..rep.rows.len() {
        if !rep.rows[i].current {
            say(&format!("  {}", accuracy::lesson_line(&rep.rows, i)));
        }
    }
    ExitCode::SUCCESS
}

/// min, median, max of a set of timings in ms.
fn summary(mut v: Vec<f64>) -> serde_json::Value {
    v.sort_by(f64::total_cmp);
    let median = if v.is_empty() {
        0.0
    } else if v.len() % 2 == 1 {
        v[v.len() / 2]
    } else {
        (v[v.len() / 2 - 1] + v[v.len() / 2]) / 2.0
    };
    serde_json::json!({
        "median": median,
        "min": v.first().copied().unwrap_or(0.0),
        "max": v.last().copied().unwrap_or(0.0),
    })
}

/// `bench speed` options besides the scene and size.
#[derive(Clone, Copy, Debug)]
pub struct SpeedOptions {
    /// Render threads (0: one per core).
    pub threads: usize,
    /// Fast or scalar passes.
    pub path: PathArg,
    /// The fast path's kernels (None: the best available).
    pub simd: Option<SimdArg>,
    /// The generic packet kernels only (no hand-written one).
    pub generic_kernels: bool,
}

impl Default for SpeedOptions {
    fn default() -> Self {
        Self {
            threads: 0,
            path: PathArg::Fast,
            simd: None,
            generic_kernels: false,
        }
    }
}

/// Times `f` once per run, in milliseconds.
fn time_runs(runs: usize, mut f: impl FnMut(usize)) -> Vec<f64> {
    (0..runs)
        .map(|i| {
            let t0 = Instant::now();
            f(i);
            t0.elapsed().as_secs_f64() * 1e3
        })
        .collect()
}

fn bench_speed(
    scene: Option<&Path>,
    size: Size,
    runs: usize,
    opts: SpeedOptions,
    json: bool,
) -> ExitCode {
    let scene = match scene_or_default(scene) {
        Ok(s) => s,
        Err(c) => return c,
    };
    let runs = runs.max(1);
    let mut r = Renderer::new(opts.threads);
    r.set_path(match opts.path {
        PathArg::Fast => RenderPath::Fast,
        PathArg::Scalar => RenderPath::Scalar,
    });
    if let Some(level) = opts.simd {
        let want = match level {
            SimdArg::Avx512 => SimdLevel::Avx512,
            SimdArg::Avx2 => SimdLevel::Avx2,
            SimdArg::Baseline => SimdLevel::Baseline,
        };
        if r.set_simd(want) != want {
            eprintln!(
                "lightlab: this CPU cannot run the {} kernels; using {}",
                want.name(),
                r.simd().name()
            );
        }
    }
    r.set_generic_kernels(opts.generic_kernels);
    let (w, h) = (size.0, size.1);
    // Warm-up: allocates the buffers once.
    r.render(&scene, w, h);
    let path = r.frame().stats.path.clone();

    // Every pass: invalidate() forgets the caches. A full frame as a camera
    // drag (or `lightlab render`) renders it: the image, without the
    // re-shade cache; side by side with one that keeps the cache, as a
    // frame before an edit does.
    let mut full = Vec::with_capacity(runs);
    let mut full_cached = Vec::with_capacity(runs);
    for _ in 0..runs {
        for (keep, times) in [(false, &mut full), (true, &mut full_cached)] {
            r.set_keep_cache(keep);
            r.invalidate();
            let t0 = Instant::now();
            r.render(&scene, w, h);
            times.push(t0.elapsed().as_secs_f64() * 1e3);
        }
    }
    // The first material edit after a drag's frames: the lighting pass
    // makes the cache from the cached hits. Untimed: the drag's frame.
    let mut edited = scene.clone();
    let first_edit: Vec<f64> = (0..runs)
        .map(|i| {
            r.set_keep_cache(false);
            r.invalidate();
            r.render(&edited, w, h);
            r.set_keep_cache(true);
            if let Some(m) = edited.materials.first_mut() {
                m.ks = if i % 2 == 0 { 0.31 } else { 0.29 };
            }
            let t0 = Instant::now();
            r.render(&edited, w, h);
            t0.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    // A material edit (the first material's ks): only the shade pass reruns.
    let mut edited = scene.clone();
    r.render(&edited, w, h);
    let reshade = time_runs(runs, |i| {
        if let Some(m) = edited.materials.first_mut() {
            m.ks = if i % 2 == 0 { 0.31 } else { 0.29 };
        }
        r.render(&edited, w, h);
    });
    // A light-colour edit (every light's colour): only the shade pass.
    let mut edited = scene.clone();
    let reshade_light = time_runs(runs, |i| {
        let k = if i % 2 == 0 { 0.9 } else { 1.0 / 0.9 };
        for l in &mut edited.lights {
            l.color *= k;
        }
        r.render(&edited, w, h);
    });
    // The first light-colour edit after an exponent changed (the start of a
    // light's drag): a full re-shade that also stores the specular powers
    // for the colour re-shades that follow. Untimed: the exponent's edit.
    let mut edited = scene.clone();
    let reshade_light_first: Vec<f64> = (0..runs)
        .map(|i| {
            if let Some(m) = edited.materials.first_mut() {
                m.n += if i % 2 == 0 { 1.0 } else { -1.0 };
            }
            r.render(&edited, w, h);
            let k = if i % 2 == 0 { 0.9 } else { 1.0 / 0.9 };
            for l in &mut edited.lights {
                l.color *= k;
            }
            let t0 = Instant::now();
            r.render(&edited, w, h);
            t0.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    // A light move (every point light, sideways), as a light's drag renders
    // it (no re-shade cache): lighting and shade.
    r.set_keep_cache(false);
    let mut edited = scene.clone();
    let relight = time_runs(runs, |i| {
        let dx = if i % 2 == 0 { 0.05 } else { -0.05 };
        for l in &mut edited.lights {
            if let crate::scene::LightKind::Point { position, .. } = &mut l.kind {
                position.x += dx;
            }
        }
        r.render(&edited, w, h);
    });
    let out = serde_json::json!({
        "size": [w, h],
        "threads": r.threads(),
        "runs": runs,
        "path": path,
        "kernels": if r.hand_written() { "hand-written" } else { "generic" },
        "full_frame_ms": summary(full),
        "full_frame_cached_ms": summary(full_cached),
        "reshade_first_ms": summary(first_edit),
        "reshade_ms": summary(reshade),
        "reshade_light_ms": summary(reshade_light),
        "reshade_light_first_ms": summary(reshade_light_first),
        "relight_ms": summary(relight),
        "cache_mb": r.cache_bytes() as f64 / 1e6,
        "last_level_cache_mb": r.llc_bytes() as f64 / 1e6,
    });
    if json {
        say(&out.to_string());
    } else {
        say(&format!(
            "{w}x{h} on {} threads, {runs} runs, {path} path, {} kernels",
            r.threads(),
            out["kernels"].as_str().unwrap_or("")
        ));
        for (key, what) in [
            ("full_frame_ms", "full frame        "),
            ("full_frame_cached_ms", "  (keeping cache) "),
            ("reshade_ms", "re-shade material "),
            ("reshade_first_ms", "  (first of a drag)"),
            ("reshade_light_ms", "re-shade lights   "),
            ("reshade_light_first_ms", "  (first of a drag)"),
            ("relight_ms", "move a light      "),
        ] {
            let v = &out[key];
            say(&format!(
                "{what} median {:8.2} ms   (min {:.2}, max {:.2})",
                v["median"].as_f64().unwrap_or(0.0),
                v["min"].as_f64().unwrap_or(0.0),
                v["max"].as_f64().unwrap_or(0.0)
            ));
        }
        say(&format!(
            "caches and frame: {:.1} MB (last-level cache: {})",
            r.cache_bytes() as f64 / 1e6,
            match r.llc_bytes() {
                0 => "unknown".to_string(),
                b => format!("{:.1} MB", b as f64 / 1e6),
            }
        ));
    }
    ExitCode::SUCCESS
}
