//! The "Accuracy vs time" window: pick a knob, measure every setting in the
//! background (with a progress bar and Cancel), and see time against error
//! on log scales with the current setting highlighted, the error heatmap of
//! the chosen setting, and a one-line lesson.

use super::LightLab;
use crate::accuracy::{self, Report};
use crate::scene::Scene;
use egui::Ui;
use egui_plot::{Line, Plot, Points};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, mpsc};

/// A finished measurement: the report and each setting's heatmap (RGBA8).
struct Measured {
    report: Report,
    heatmaps: Vec<Vec<u8>>,
    size: (u32, u32),
}

/// A measurement in progress: its result channel, progress (done, total)
/// and cancel flag.
type Running = (
    mpsc::Receiver<Measured>,
    Arc<AtomicUsize>,
    Arc<AtomicUsize>,
    Arc<AtomicBool>,
);

/// The window's state.
pub struct AccuracyPanel {
    /// Whether the window is open.
    pub open: bool,
    /// The knob to measure.
    pub knob: String,
    /// Image size of the measurement.
    pub size: (u32, u32),
    /// The chosen row (for the heatmap and the lesson line).
    pub selected: usize,
    report: Option<Measured>,
    running: Option<Running>,
    heat_texture: Option<(usize, egui::TextureHandle)>,
}

impl Default for AccuracyPanel {
    fn default() -> Self {
        Self {
            open: false,
            knob: "samples".into(),
            size: (160, 120),
            selected: 0,
            report: None,
            running: None,
            heat_texture: None,
        }
    }
}

impl AccuracyPanel {
    /// Starts measuring `knob` for `scene` on a background thread.
    pub fn start(&mut self, scene: &Scene, synchronous: bool) {
        let (tx, rx) = mpsc::channel();
        let done = Arc::new(AtomicUsize::new(0));
        let total = Arc::new(AtomicUsize::new(1));
        let cancel = Arc::new(AtomicBool::new(false));
        let (scene, knob, size) = (scene.clone(), self.knob.clone(), self.size);
        let job = {
            let (done, total, cancel) = (done.clone(), total.clone(), cancel.clone());
            move || {
                let knobs = [knob.as_str()];
                let (report, refs) =
                    accuracy::measure(&scene, size.0, size.1, &knobs, 5, 256, &mut |d, t| {
                        done.store(d, Ordering::Relaxed);
                        total.store(t, Ordering::Relaxed);
                        !cancel.load(Ordering::Relaxed)
                    });
                let mut renderer = crate::render::Renderer::new(0);
                let heatmaps = accuracy::settings(&knob, &scene)
                    .iter()
                    .take(report.rows.len())
                    .map(|s| {
                        let img =
                            accuracy::render_setting(&scene, size.0, size.1, s, &mut renderer);
                        refs.first()
                            .map_or_else(Vec::new, |(_, r)| accuracy::heatmap(&img, r, 0.1))
                    })
                    .collect();
                let _ = tx.send(Measured {
                    report,
                    heatmaps,
                    size,
                });
            }
        };
        if synchronous {
            job();
        } else if std::thread::Builder::new()
            .name("lightlab-accuracy".into())
            .spawn(job)
            .is_err()
        {
            return;
        }
        self.running = Some((rx, done, total, cancel));
        self.selected = 0;
        self.heat_texture = None;
    }

    fn poll(&mut self) {
        if let Some((rx, ..)) = &self.running
            && let Ok(m) = rx.try_recv()
        {
            self.selected = m.report.rows.iter().position(|r| !r.current).unwrap_or(0);
            self.report = Some(m);
            self.running = None;
        }
    }

    /// The last report, if any.
    #[must_use]
    pub fn report(&self) -> Option<&Report> {
        self.report.as_ref().map(|m| &m.report)
    }

    /// True while a measurement runs.
    #[must_use]
    pub fn is_running(&self) -> bool {
        self.running.is_some()
    }
}

/// The window.
pub fn window(app: &mut LightLab, ctx: &egui::Context) {
    if !app.windows.accuracy.open {
        return;
    }
    let mut open = true;
    let scene = app.doc.scene.clone();
    let synchronous = app.synchronous;
    egui::Window::new("Accuracy vs time")
        .open(&mut open)
        .default_width(560.0)
        .show(ctx, |ui| {
            panel(&mut app.windows.accuracy, ui, &scene, synchronous)
        });
    app.windows.accuracy.open = open;
}

fn panel(p: &mut AccuracyPanel, ui: &mut Ui, scene: &Scene, synchronous: bool) {
    p.poll();
    ui.horizontal(|ui| {
        ui.label("Knob:");
        for k in accuracy::KNOBS {
            let available = !accuracy::settings(k, scene).is_empty();
            ui.add_enabled_ui(available, |ui| {
                ui.radio_value(&mut p.knob, (*k).to_string(), *k)
                    .on_disabled_hover_text("this scene has no mirror or glass");
            });
        }
    });
    ui.horizontal(|ui| {
        if p.is_running() {
            if ui.button("Cancel").clicked()
                && let Some((.., cancel)) = &p.running
            {
                cancel.store(true, Ordering::Relaxed);
            }
        } else if ui.button("Measure").clicked() {
            p.start(scene, synchronous);
            p.poll();
        }
        ui.label(format!(
            "at {}x{} px, 5 timed runs per setting, reference 256 spp",
            p.size.0, p.size.1
        ));
    });
    if let Some((_, done, total, _)) = &p.running {
        let (d, t) = (
            done.load(Ordering::Relaxed),
            total.load(Ordering::Relaxed).max(1),
        );
        ui.add(egui::ProgressBar::new(d as f32 / t as f32).text(format!("{d} of {t}")));
        ui.ctx()
            .request_repaint_after(std::time::Duration::from_millis(50));
    }
    let Some(m) = &p.report else {
        ui.label("Press Measure: each setting of the knob is rendered and timed, and compared with an f64 reference.");
        return;
    };
    let rows = &m.report.rows;
    if rows.is_empty() {
        ui.label("Nothing measured (cancelled).");
        return;
    }
    let floor = 1e-7f64;
    let pts: Vec<[f64; 2]> = rows
        .iter()
        .map(|r| {
            [
                r.ms.median.max(1e-3).log10(),
                r.error.rmse.max(floor).log10(),
            ]
        })
        .collect();
    let mut front: Vec<[f64; 2]> = (0..rows.len())
        .filter(|&i| accuracy::on_pareto_front(rows, i))
        .map(|i| pts[i])
        .collect();
    front.sort_by(|a, b| a[0].total_cmp(&b[0]));
    let current: Vec<[f64; 2]> = rows
        .iter()
        .zip(&pts)
        .filter(|(r, _)| r.current)
        .map(|(_, p)| *p)
        .collect();
    let chosen = pts.get(p.selected).copied();
    let exp = |v: f64| {
        let x = 10f64.powf(v);
        if x >= 1.0 {
            format!("{x:.0}")
        } else {
            format!("{x:.0e}")
        }
    };
    Plot::new("accuracy-plot")
        .height(220.0)
        .x_axis_label("time per frame (ms, log)")
        .y_axis_label("RMSE (log)")
        .x_axis_formatter(move |m, _| exp(m.value))
        .y_axis_formatter(move |m, _| exp(m.value))
        .allow_drag(false)
        .allow_zoom(false)
        .show(ui, |plot| {
            plot.line(Line::new("Pareto front", front));
            plot.points(Points::new("settings", pts.clone()).radius(4.0));
            plot.points(
                Points::new("current setting", current)
                    .radius(8.0)
                    .filled(false),
            );
            if let Some(c) = chosen {
                plot.points(
                    Points::new("chosen", vec![c])
                        .radius(6.0)
                        .color(egui::Color32::from_rgb(230, 159, 0)),
                );
            }
        });
    egui::Grid::new("accuracy-rows")
        .striped(true)
        .show(ui, |ui| {
            for h in ["setting", "ms", "RMSE", "max err", "PSNR", "% off"] {
                ui.strong(h);
            }
            ui.end_row();
            for (i, r) in rows.iter().enumerate() {
                let name = if r.current {
                    format!("{} (current)", r.setting)
                } else {
                    r.setting.clone()
                };
                ui.radio_value(&mut p.selected, i, name);
                ui.label(format!("{:.2}", r.ms.median));
                ui.label(format!("{:.5}", r.error.rmse));
                ui.label(format!("{:.4}", r.error.max_error));
                ui.label(if r.error.psnr.is_finite() {
                    format!("{:.1} dB", r.error.psnr)
                } else {
                    "exact".into()
                });
                ui.label(format!("{:.2}", r.error.pct_off));
                ui.end_row();
            }
        });
    let i = p.selected.min(rows.len() - 1);
    ui.strong(accuracy::lesson_line(rows, i));
    ui.label(format!("compared with: {}", rows[i].reference));
    if let Some(heat) = m.heatmaps.get(i).filter(|h| !h.is_empty()) {
        if p.heat_texture.as_ref().is_none_or(|(k, _)| *k != i) {
            let img = egui::ColorImage::from_rgba_unmultiplied(
                [m.size.0 as usize, m.size.1 as usize],
                heat,
            );
            p.heat_texture = Some((
                i,
                ui.ctx()
                    .load_texture("accuracy-heat", img, egui::TextureOptions::NEAREST),
            ));
        }
        if let Some((_, t)) = &p.heat_texture {
            ui.label("Error heatmap (black: none; yellow: 0.1 or more):");
            ui.image((t.id(), egui::vec2(320.0, 240.0)));
        }
    }
}
