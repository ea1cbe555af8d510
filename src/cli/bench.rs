//! The benchmark harness: `bench speed` (the median time of a full frame and
//! of each kind of re-shade an edit triggers) and `bench accuracy` (each
//! accuracy knob's settings, timed and compared with an f64 reference; the
//! measuring itself is `lightlab::accuracy`, this file prints it).

use super::args::Size;
use super::{PathArg, SimdArg, say, scene_or_default};
use lightlab::io;
use lightlab::render::{RenderPath, Renderer, SimdLevel};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

/// What `bench accuracy` was asked (see `BenchWhat::Accuracy`).
pub(crate) struct AccuracyArgs {
    /// The scene (None: the built-in default scene).
    pub scene: Option<PathBuf>,
    /// Image size.
    pub size: Size,
    /// Timed runs per setting.
    pub runs: usize,
    /// Samples per pixel of the reference.
    pub reference_samples: u32,
    /// Knobs by name (empty: all).
    pub knobs: Vec<String>,
    /// JSON instead of the table.
    pub json: bool,
    /// Where to draw the error-versus-time plot.
    pub plot: Option<PathBuf>,
    /// Where to write each setting's error heatmap.
    pub heatmaps: Option<PathBuf>,
}

/// `lightlab bench accuracy`: the table (or JSON) of each knob's settings,
/// their time and their error against the reference.
pub(crate) fn accuracy(a: &AccuracyArgs) -> ExitCode {
    use lightlab::accuracy;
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
        match lightlab::plot::accuracy_plot(&rep, pw, ph) {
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
pub(crate) struct SpeedOptions {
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

/// `lightlab bench speed`: a full frame and each kind of re-shade, timed
/// `runs` times after one warm-up.
pub(crate) fn speed(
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
            if let lightlab::scene::LightKind::Point { position, .. } = &mut l.kind {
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
