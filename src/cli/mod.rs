//! The `lightlab` command line (docs/scene-format.md section 4): the
//! arguments (parsed by clap) and the dispatch to the commands. It lives in
//! the binary, not the library: the library knows nothing of clap, and
//! everything a command does is a library call plus printing.
//!
//! One file per job:
//!
//! * `mod.rs` (this file): the arguments, [`run`], and what the commands
//!   share (loading a scene and reporting its errors, printing).
//! * `args.rs`: the values of options (`640x480`, `320,200`, counts within
//!   the limits of `scene::limits`).
//! * `scenes.rs`: `render`, `probe` and `check`, the commands on scene files.
//! * `teach.rs`: `quiz` and `worksheet`, in the terminal or exported.
//! * `bench.rs`: the benchmark harness, `bench speed` and `bench accuracy`.

mod args;
mod bench;
mod scenes;
mod teach;

use args::{
    Size, parse_count, parse_pixel, parse_reference_samples, parse_runs, parse_size, parse_threads,
};
use bench::{AccuracyArgs, SpeedOptions};
use clap::{Parser, Subcommand};
use lightlab::io::{self, LoadError};
use lightlab::launch::OpenRequest;
use lightlab::scene::Scene;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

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

/// Prints to stdout; a closed pipe (`lightlab probe ... | head`) is not an error.
pub(crate) fn say(s: &str) {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    let _ = writeln!(out, "{s}");
}

/// Prints a load error (it carries its own `file:line:col`) on stderr.
pub(crate) fn report(e: &LoadError) {
    eprintln!("{e}");
}

/// The scene at `path`, or the built-in default scene.
pub(crate) fn scene_or_default(path: Option<&Path>) -> Result<Scene, ExitCode> {
    match path {
        Some(p) => load(p),
        None => io::parse_scene(io::presets::DEFAULT_SCENE, "assets/scenes/default.toml")
            .map(|l| l.scene)
            .map_err(|e| {
                report(&e);
                ExitCode::from(1)
            }),
    }
}

/// The scene at `path`, its warnings printed; on an error, the message is
/// printed and the exit code returned.
pub(crate) fn load(path: &Path) -> Result<Scene, ExitCode> {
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
        }) => scenes::render(&scene, &output, size, probe, stats, threads, normal_field),
        Some(Command::Probe {
            scene,
            pixel,
            size,
            json,
        }) => scenes::probe(&scene, pixel, size, json),
        Some(Command::Check { files }) => scenes::check(&files),
        Some(Command::Worksheet { export, seed }) => match export {
            Some(WorksheetExport::Export {
                format,
                seed,
                count,
                no_key,
                output,
            }) => teach::worksheet_export(&format, seed, count, !no_key, output.as_deref()),
            None => teach::worksheet_terminal(seed),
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
            }) => teach::quiz_export(&format, seed, count, &kinds, output.as_deref()),
            None => teach::quiz_terminal(&teach::TerminalQuiz {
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
            }) => bench::speed(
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
            }) => bench::accuracy(&AccuracyArgs {
                scene,
                size,
                runs,
                reference_samples,
                knobs,
                json: json || j,
                plot,
                heatmaps,
            }),
            None => bench::speed(None, Size(1920, 1080), 15, SpeedOptions::default(), json),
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

/// Writes `text` to `output`, or to standard output.
pub(crate) fn write_out(text: &str, output: Option<&Path>) -> ExitCode {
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

/// The parsing of the arguments, tested on the parser itself: `lightlab
/// --presenter` opens a window, which the integration tests (they run the
/// real binary, `tests/cli.rs`) cannot do.
#[cfg(test)]
mod tests {
    use super::{Cli, Command};
    use clap::Parser;

    #[test]
    fn presenter_mode_can_be_asked_for_on_the_command_line() {
        let top = Cli::try_parse_from(["lightlab", "--presenter"]).expect("parses");
        assert!(top.presenter && top.command.is_none());
        let open =
            Cli::try_parse_from(["lightlab", "open", "scene.toml", "--presenter"]).expect("parses");
        assert!(matches!(
            open.command,
            Some(Command::Open {
                presenter: true,
                ..
            })
        ));
        // Not an option of the commands that open no window.
        assert!(
            Cli::try_parse_from(["lightlab", "render", "s.toml", "-o", "o.png", "--presenter"])
                .is_err()
        );
    }

    #[test]
    fn the_parser_is_well_formed() {
        // clap's own consistency check of the derived parser (conflicting
        // names, bad defaults): a mistake here would otherwise show up
        // only when that option is used.
        use clap::CommandFactory;
        Cli::command().debug_assert();
    }
}
