//! The viewport: the software-shaded image and what the mouse does to it.
//!
//! * click on a surface: select S (the probe point); click on the
//!   background: clear the selection;
//! * drag starting on S (or with Shift): move S over the surface;
//! * drag starting on a point light's bulb: move the light (parallel to the
//!   image plane);
//! * any other drag: orbit the camera around its target; scroll: zoom;
//!   double-click or the "Reset view" button: back to the scene's camera.
//!
//! The image is rendered at the viewport's size in physical pixels (so it
//! is sharp on HiDPI screens). While the camera is being dragged and the
//! last full frame took long, the frame is rendered at half resolution and
//! refined when the drag ends.

use super::{LightLab, Selection};
use crate::camera::View;
use crate::scene::LightKind;
use egui::{Color32, Pos2, Rect, Sense, Stroke, Ui, Vec2};
use glam::Vec3;

/// What the current drag does.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Drag {
    /// No drag.
    #[default]
    None,
    /// Orbiting the camera.
    Orbit,
    /// Moving the probe point S.
    Probe,
    /// Moving point light `index`, keeping its depth along the view.
    Light(usize),
}

/// Viewport state between frames.
#[derive(Clone, Debug, Default)]
pub struct ViewState {
    /// The drag in progress.
    pub drag: Drag,
    /// Milliseconds per pixel of the latest frames that cast primary rays
    /// (a camera or light move, a new scene).
    pub recast_ms_per_pixel: f64,
    /// Milliseconds per pixel of the latest frames that did not (an edit
    /// of a material or a light's colour: the re-shade).
    pub edit_ms_per_pixel: f64,
    /// The share of the full resolution used while something moves
    /// (one of [`SCALES`]), kept from one frame of a drag to the next so
    /// that the re-shade cache of that size is used again.
    pub scale: f64,
    /// The latest frame received.
    pub last: Option<Measured>,
    /// Frames received so far.
    pub frames: u64,
    /// The frame count when the scale was last decided.
    pub reacted: u64,
    /// A drag is being steered (its first frame has been sized).
    pub steering: bool,
    /// The (pixels, milliseconds) of this drag's frames that recast.
    pub history: Vec<(f64, f64)>,
    /// An edit of this scene casts rays again (reflection and refraction
    /// are traced per frame), set by the app from the scene.
    pub edits_recast: bool,
}

/// The frame time an interaction aims at (about 30 frames per second
/// with the window's own drawing).
pub const FRAME_BUDGET_MS: f64 = 25.0;

/// The resolutions an interaction may use, as shares of the full width
/// and height: a few fixed steps, so that a drag keeps one size (and its
/// re-shade cache) instead of a new size every frame.
pub const SCALES: [f64; 6] = [1.0, 0.75, 0.5, 0.35, 0.25, 0.18];

impl ViewState {
    /// Records a received frame of `pixels` pixels that took `ms`.
    pub fn measured(&mut self, ms: f64, pixels: f64, recast: bool) {
        if !(pixels > 0.0 && ms.is_finite() && ms >= 0.0) {
            return;
        }
        let now = ms / pixels;
        let slot = if recast {
            &mut self.recast_ms_per_pixel
        } else {
            &mut self.edit_ms_per_pixel
        };
        // Mostly the latest frame: a slow first frame must not hold the
        // picture at a low resolution for the rest of the drag.
        *slot = if *slot > 0.0 {
            0.3 * *slot + 0.7 * now
        } else {
            now
        };
        self.last = Some(Measured { ms, recast });
        self.frames += 1;
        if recast && self.steering {
            if self.history.len() == 16 {
                self.history.remove(0);
            }
            self.history.push((pixels, ms));
        }
    }

    /// The next scale of a camera or light drag, from the frames of this
    /// drag so far: their times fitted by `ms = a + b * pixels` (a fixed
    /// cost per frame and a cost per pixel), once two sizes have been
    /// measured; before that, over the budget scales down in proportion
    /// and well under it tries one step up. Going up needs a predicted
    /// time within 85 % of the budget, so that the size does not swing
    /// between two neighbours.
    fn steer(&self, full_px: f64) -> f64 {
        let current = if self.scale > 0.0 { self.scale } else { 1.0 };
        let Some(&(_, last_ms)) = self.history.last() else {
            return current;
        };
        let n = self.history.len() as f64;
        let mx = self.history.iter().map(|h| h.0).sum::<f64>() / n;
        let my = self.history.iter().map(|h| h.1).sum::<f64>() / n;
        let var = self.history.iter().map(|h| (h.0 - mx).powi(2)).sum::<f64>();
        let cov = self
            .history
            .iter()
            .map(|h| (h.0 - mx) * (h.1 - my))
            .sum::<f64>();
        let sizes_differ = var > 1e-9 * mx * mx;
        if sizes_differ && cov > 0.0 {
            let b = cov / var;
            let a = (my - b * mx).max(0.0);
            let time = |k: f64| a + b * full_px * k * k;
            let best = largest_scale(|k| {
                let limit = if k > current { 0.85 } else { 1.0 };
                time(k) <= FRAME_BUDGET_MS * limit
            });
            // Up by one step at a time.
            return if best > current {
                step_up(current).min(best)
            } else {
                best
            };
        }
        if last_ms > FRAME_BUDGET_MS {
            let shrink = (FRAME_BUDGET_MS / last_ms).sqrt() * current;
            largest_scale(|s| s <= shrink)
        } else if last_ms < FRAME_BUDGET_MS * 0.5 {
            step_up(current)
        } else {
            current
        }
    }

    /// Forgets the measurements (another scene: another cost).
    pub fn forget(&mut self) {
        self.recast_ms_per_pixel = 0.0;
        self.edit_ms_per_pixel = 0.0;
        self.scale = 1.0;
        self.last = None;
    }

    /// The size to render at while something moves (`moving`: a camera or
    /// light drag recasts every frame; `editing`: a slider drag re-shades),
    /// given the full size. At rest: the full size.
    ///
    /// The first frame of a drag takes the largest of [`SCALES`] whose
    /// predicted time (the measured cost per pixel of that kind of frame,
    /// times its pixels) fits [`FRAME_BUDGET_MS`]: never a full-resolution
    /// first frame that is predicted to be slow. A slider drag keeps that
    /// size (its frames re-shade from the cache of that size). In a camera
    /// or light drag, where every frame recasts, each frame that arrives
    /// steers the next: over the budget, down to the scale predicted to
    /// fit; under 60 % of it, one step up (a frame's cost is not
    /// proportional to its pixels when a fixed cost per frame dominates, so
    /// the prediction alone would stay too low).
    #[must_use]
    pub fn interactive_size(
        &mut self,
        full: (u32, u32),
        moving: bool,
        editing: bool,
    ) -> (u32, u32) {
        if !moving && !editing {
            self.scale = 1.0;
            self.steering = false;
            return full;
        }
        let mpp = if moving {
            self.recast_ms_per_pixel
        } else if self.edit_ms_per_pixel > 0.0 {
            self.edit_ms_per_pixel
        } else if self.edits_recast {
            // No edit measured yet, and the scene's edits trace secondary
            // rays again: as dear as a frame that recasts.
            self.recast_ms_per_pixel
        } else {
            // No edit measured yet: an edit only re-shades the cached hits
            // (try the full size; the measurement follows).
            0.0
        };
        let px = f64::from(full.0) * f64::from(full.1);
        let predicted = largest_scale(|k| mpp * px * k * k <= FRAME_BUDGET_MS);
        let k = if !self.steering {
            // The drag's first frame.
            self.steering = true;
            self.reacted = self.frames;
            self.history.clear();
            predicted
        } else if editing && !moving {
            // A slider drag keeps the size it started with: every frame of
            // one size re-shades from the cache that size's first frame
            // made, while a new size would cast every ray again.
            self.scale
        } else if self.frames != self.reacted {
            // A frame of the drag has arrived since the last decision.
            self.reacted = self.frames;
            self.steer(px)
        } else {
            self.scale
        };
        self.scale = k;
        (
            ((f64::from(full.0) * k).round() as u32).max(1),
            ((f64::from(full.1) * k).round() as u32).max(1),
        )
    }
}

/// The largest of [`SCALES`] that `fits`, or the smallest when none does.
fn largest_scale(fits: impl Fn(f64) -> bool) -> f64 {
    SCALES
        .iter()
        .copied()
        .find(|&k| fits(k))
        .unwrap_or(SCALES[SCALES.len() - 1])
}

/// The next of [`SCALES`] above `current` (the full size stays full).
fn step_up(current: f64) -> f64 {
    SCALES
        .iter()
        .copied()
        .filter(|&s| s > current)
        .fold(f64::INFINITY, f64::min)
        .min(1.0)
}

/// The latest frame's cost, for steering the resolution of a drag.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measured {
    /// Its render time.
    pub ms: f64,
    /// Whether it cast primary rays.
    pub recast: bool,
}

/// Draws the viewport and handles its input.
pub fn ui(app: &mut LightLab, ui: &mut Ui) {
    if !app.look.presenter {
        ui.horizontal(|ui| {
            if ui.button("Reset view").clicked() {
                app.doc.scene.camera = app.doc.home_camera;
            }
            // Cut with "…" where the viewport is narrow (the whole hint shows
            // on hover), rather than running under the computation panel.
            ui.add(
                egui::Label::new(
                    "drag: orbit · scroll: zoom · click: pick S · Shift+drag: move S · drag a bulb: move the light",
                )
                .truncate(),
            );
        });
    }
    let whole = ui.available_rect_before_wrap();
    let response = ui.allocate_rect(whole, Sense::click_and_drag());
    // With the compare view: A and B side by side, |A - B| under A, and
    // the difference's numbers under B.
    let half = Vec2::new(whole.width() / 2.0 - 2.0, whole.height() / 2.0 - 2.0);
    let cells: Vec<Rect> = if app.windows.compare.is_some() {
        [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0)]
            .iter()
            .map(|&(i, j)| {
                Rect::from_min_size(
                    whole.min + Vec2::new((half.x + 4.0) * i, (half.y + 4.0) * j),
                    half,
                )
            })
            .collect()
    } else {
        vec![whole]
    };
    // The picture is landscape (`layout::image_aspect`): the space's own
    // shape between 4:3 and 16:9, never a portrait strip.
    let space = cells[0].size();
    let aspect = super::layout::image_aspect(space);
    let ppp = ui.ctx().pixels_per_point();
    let target = fit(cells[0], aspect);
    let full_wanted = (
        ((target.width() * ppp).round() as u32).max(1),
        ((target.height() * ppp).round() as u32).max(1),
    );
    // The image keeps its own aspect ratio: while a new size is being
    // rendered the old frame is shown letterboxed, never stretched.
    // Corners on the pixel grid, so that an image shown pixel for pixel
    // maps each texel to one pixel (see `sampling`).
    let frame_aspect = app.frame().map(|f| f.width as f32 / f.height as f32);
    let parts: Vec<Rect> = cells
        .into_iter()
        .map(|r| {
            let r = fit(r, aspect);
            match frame_aspect {
                Some(a) if a.is_finite() && a > 0.0 => fit(r, a),
                _ => r,
            }
        })
        .map(|r| snap(r, ppp))
        .collect();
    let rect = parts[0];
    app.viewport_rect = rect;
    // The texture's sampling follows the rectangle it is drawn in now
    // (a resize, the compare view, another UI scale), not only the one
    // it had when the frame arrived.
    app.resample_texture(rect, ppp);
    let full = (
        ((rect.width() * ppp).round() as u32).max(1),
        ((rect.height() * ppp).round() as u32).max(1),
    );
    // While the camera (or a light) is dragged every frame recasts rays;
    // while a slider is dragged every frame re-shades. From the measured
    // cost per pixel of that kind of frame, pick the largest resolution
    // that keeps the frame within budget; at rest, the full size.
    let moving = matches!(app.view_state.drag, Drag::Orbit | Drag::Light(_));
    let editing = app.editing();
    if (moving || editing) && !app.view_state.steering {
        app.view_state.edits_recast = crate::render::Plan::for_scene(&app.doc.scene).secondary;
    }
    app.viewport_px = app
        .view_state
        .interactive_size(full_wanted, moving, editing);

    let painter = ui.painter_at(whole);
    // Dark bars around the image, not a dark rectangle under it: on a
    // software GL every pixel drawn twice costs (about 18 ms per million
    // window pixels under llvmpipe).
    // (Only images that are there: before the first frame, the whole.)
    let mut shown: Vec<Rect> = Vec::with_capacity(3);
    if app.render.texture.is_some() {
        shown.push(rect);
    }
    if app
        .windows
        .compare
        .as_ref()
        .is_some_and(|c| c.textures.is_some())
    {
        shown.extend(parts.iter().skip(1).copied());
    }
    for bar in uncovered(whole, &shown) {
        painter.rect_filled(bar, 0.0, Color32::from_gray(20));
    }
    let uv = Rect::from_min_max(Pos2::ZERO, Pos2::new(1.0, 1.0));
    if let Some(tex) = &app.render.texture {
        painter.image(tex.id(), rect, uv, Color32::WHITE);
    }
    if let Some(c) = &app.windows.compare {
        if let Some((tb, td)) = &c.textures {
            painter.image(tb.id(), parts[1], uv, Color32::WHITE);
            painter.image(td.id(), parts[2], uv, Color32::WHITE);
        }
        let font = egui::FontId::proportional(16.0);
        for (i, label) in ["A", "B", "|A − B| × 4"].iter().enumerate() {
            painter.text(
                parts[i].min + Vec2::new(8.0, 6.0),
                egui::Align2::LEFT_TOP,
                *label,
                font.clone(),
                Color32::WHITE,
            );
        }
        painter.text(
            parts[2].min + Vec2::new(8.0, 28.0),
            egui::Align2::LEFT_TOP,
            format!("largest difference: {} codes", c.max_difference),
            egui::FontId::proportional(13.0),
            Color32::WHITE,
        );
        // The fourth quarter: what B changes, in words and numbers.
        let q = Rect::from_min_max(
            Pos2::new(parts[1].min.x, parts[2].min.y),
            Pos2::new(parts[1].max.x, parts[2].max.y),
        );
        let mut lines = vec!["B differs from A in:".to_string()];
        let diff = c.differences(&app.doc.scene, 12);
        if diff.is_empty() {
            lines.push("  nothing yet: choose \"B (right)\" and edit".into());
        } else {
            lines.extend(diff.into_iter().map(|l| format!("  {l}")));
        }
        lines.push(String::new());
        lines.push(format!(
            "{:.1} % of the pixels differ; largest difference {} of 255",
            c.changed_share * 100.0,
            c.max_difference
        ));
        painter.text(
            q.min + Vec2::new(8.0, 6.0),
            egui::Align2::LEFT_TOP,
            lines.join("\n"),
            egui::FontId::monospace(12.0),
            Color32::WHITE,
        );
    }
    let view = View::new(&app.doc.scene.camera, full.0, full.1);
    let to_screen = |p: Vec3| -> Option<Pos2> {
        view.project(p)
            .map(|s| rect.min + Vec2::new(s.x / ppp, s.y / ppp))
    };
    draw_light_glyphs(app, &painter, rect, full, ppp);
    if app.answer_pending()
        && let Some(sel) = app.inspect.selection
    {
        // The student's click (or the step's S), without the vectors that
        // would answer the question.
        let at = rect.min + Vec2::new(sel.u * rect.width(), sel.v * rect.height());
        painter.circle(at, 6.0, Color32::WHITE, Stroke::new(2.0, Color32::BLACK));
    }
    if let Some(bug) = app.lens {
        // The picture says that it is wrong, on the picture itself.
        let text = format!("misconception: {}", bug.describe());
        let galley = painter.layout(
            text,
            egui::FontId::proportional(16.0),
            Color32::from_rgb(255, 210, 200),
            rect.width() - 16.0,
        );
        let at = rect.left_bottom() + Vec2::new(8.0, -galley.size().y - 10.0);
        painter.rect_filled(
            Rect::from_min_size(at - Vec2::splat(4.0), galley.size() + Vec2::splat(8.0)),
            4.0,
            Color32::from_rgba_unmultiplied(120, 20, 10, 220),
        );
        painter.galley(at, galley, Color32::WHITE);
    }

    // A point in any of the images selects the same (u, v) in all of them.
    let to_uv = |p: Pos2| {
        let r = parts
            .iter()
            .find(|r| r.contains(p))
            .copied()
            .unwrap_or(rect);
        Selection::at(
            ((p.x - r.min.x) / r.width()).clamp(0.0, 1.0),
            ((p.y - r.min.y) / r.height()).clamp(0.0, 1.0),
        )
    };

    // While a lesson step waits for a prediction, S stays the step's and
    // the lights stay where they are (the camera may still turn).
    let waiting = app.input_locked();
    if response.double_clicked() {
        app.doc.scene.camera = app.doc.home_camera;
    } else if response.clicked()
        && !waiting
        && let Some(p) = response.interact_pointer_pos()
    {
        let sel = to_uv(p);
        app.select(Some(sel));
        if app.inspect.probe.as_ref().is_some_and(|p| !p.hit) {
            app.notice = "no surface here".into();
            app.select(None);
        } else {
            app.notice.clear();
        }
    }

    if response.drag_started() {
        let start = response.interact_pointer_pos().unwrap_or(rect.center());
        let shift = ui.input(|i| i.modifiers.shift);
        app.view_state.drag = pick_drag(app, &to_screen, start, shift);
    }
    if response.dragged() {
        let delta = response.drag_delta();
        let pos = response.interact_pointer_pos();
        match app.view_state.drag {
            Drag::Orbit if !app.teaching.gate.locks("camera") => {
                orbit(&mut app.doc.scene.camera, delta)
            }
            Drag::Probe if !waiting => {
                if let Some(p) = pos {
                    app.select(Some(to_uv(p)));
                }
            }
            Drag::Light(i) if !waiting => {
                if let Some(p) = pos {
                    let s = (p - rect.min) * ppp;
                    move_light(app, i, &view, s.x, s.y);
                }
            }
            Drag::Orbit | Drag::Probe | Drag::Light(_) | Drag::None => {}
        }
    }
    if response.drag_stopped() {
        app.view_state.drag = Drag::None;
    }
    if response.hovered() {
        let scroll = ui.input(|i| i.smooth_scroll_delta.y);
        if scroll != 0.0 && !app.teaching.gate.locks("camera") {
            zoom(&mut app.doc.scene.camera, scroll);
        }
    }
}

fn pick_drag(
    app: &LightLab,
    to_screen: &dyn Fn(Vec3) -> Option<Pos2>,
    start: Pos2,
    shift: bool,
) -> Drag {
    // Every glyph can be dragged, also one at the border for a light out
    // of the picture.
    let rect = app.viewport_rect;
    let full = app.frame().map_or(app.viewport_px, |f| (f.width, f.height));
    let ppp = if rect.width() > 0.0 {
        full.0 as f32 / rect.width()
    } else {
        1.0
    };
    for m in crate::overlay::light_marks(&app.doc.scene, full.0, full.1, ppp) {
        let c = rect.min + Vec2::new(m.center.x / ppp, m.center.y / ppp);
        if c.distance(start) < 14.0 {
            return Drag::Light(m.index);
        }
    }
    let near_s = app
        .inspect
        .probe
        .as_ref()
        .and_then(|p| p.point)
        .and_then(|s| to_screen(Vec3::from(s)))
        .is_some_and(|p| p.distance(start) < 14.0);
    if shift || near_s {
        Drag::Probe
    } else {
        Drag::Orbit
    }
}

/// Orbits the camera around its target: horizontal drag turns around the
/// up axis, vertical drag tilts (never past the poles).
pub fn orbit(cam: &mut crate::scene::Camera, delta: Vec2) {
    let up = cam.up.try_normalize().unwrap_or(Vec3::Y);
    let offset = cam.eye - cam.target;
    let yaw = glam::Quat::from_axis_angle(up, -delta.x * 0.008);
    let mut o = yaw * offset;
    if let Some(right) = o.cross(up).try_normalize() {
        let pitched = glam::Quat::from_axis_angle(right, -delta.y * 0.008) * o;
        let angle = pitched.angle_between(up);
        if angle.is_finite() && angle > 0.03 && angle < std::f32::consts::PI - 0.03 {
            o = pitched;
        }
    }
    if o.is_finite() && o.length() > 0.0 {
        cam.eye = cam.target + o;
    }
}

/// Moves the eye towards (positive scroll) or away from the target.
pub fn zoom(cam: &mut crate::scene::Camera, scroll: f32) {
    let offset = cam.eye - cam.target;
    let f = (-scroll * 0.002).exp();
    let o = offset * f;
    if o.is_finite() && o.length() > 1e-3 * offset.length().max(1e-3) && o.length() > 1e-4 {
        cam.eye = cam.target + o;
    }
}

fn move_light(app: &mut LightLab, i: usize, view: &View, sx: f32, sy: f32) {
    let Some(light) = app.doc.scene.lights.get_mut(i) else {
        return;
    };
    match &mut light.kind {
        LightKind::Point { position, .. } => {
            // Keep the depth along the view; a light behind the camera is
            // brought to the target's depth.
            let depth = (*position - view.eye).dot(view.forward);
            let depth = if depth > 0.0 {
                depth
            } else {
                (app.doc.scene.camera.target - view.eye).dot(view.forward)
            };
            let dir = view.direction_at(sx, sy);
            let p = view.eye + dir * (depth / dir.dot(view.forward));
            if p.is_finite() {
                *position = p;
            }
        }
        LightKind::Directional { direction } => {
            // The sun goes where the pointer is: its light comes from the
            // direction of the pointer's ray.
            let d = -view.direction_at(sx, sy);
            if d.is_finite() && d != Vec3::ZERO {
                *direction = d;
            }
        }
        LightKind::Ambient => {}
    }
}

/// How the viewport's texture is sampled when `frame` (its size in pixels)
/// is drawn into `rect` (in points, `ppp` pixels to the point).
///
/// Shown pixel for pixel (the usual case), with the nearest texel: the
/// same picture, and a software GL (llvmpipe, on a classroom PC without a
/// GPU) fetches one texel a pixel instead of four. Scaled (a smaller frame
/// while the camera is dragged, an old frame after a resize), bilinear.
///
/// Pixel for pixel means: as many pixels as the frame has, and the
/// rectangle's corner on the pixel grid (half a pixel off, each pixel's
/// centre would fall between two texels, and which is nearest would be a
/// matter of rounding).
#[must_use]
pub fn sampling(rect: Rect, ppp: f32, frame: (u32, u32)) -> egui::TextureOptions {
    let drawn = ((rect.width() * ppp).round(), (rect.height() * ppp).round());
    let on_grid = |v: f32| (v * ppp - (v * ppp).round()).abs() < 1e-3;
    if drawn == (frame.0 as f32, frame.1 as f32) && on_grid(rect.min.x) && on_grid(rect.min.y) {
        egui::TextureOptions::NEAREST
    } else {
        egui::TextureOptions::LINEAR
    }
}

/// The parts of `whole` that none of the `images` cover, as rectangles
/// (the letterbox bars, and the gaps of the compare view), drawn with the
/// background colour. Cut row band by row band: the images' top and bottom
/// edges split `whole` into bands, and in each band the images' left and
/// right edges split it into cells.
#[must_use]
pub fn uncovered(whole: Rect, images: &[Rect]) -> Vec<Rect> {
    let mut ys: Vec<f32> = vec![whole.top(), whole.bottom()];
    let mut xs: Vec<f32> = vec![whole.left(), whole.right()];
    for r in images {
        ys.extend([r.top(), r.bottom()]);
        xs.extend([r.left(), r.right()]);
    }
    let clean = |v: &mut Vec<f32>, lo: f32, hi: f32| {
        v.retain(|c| c.is_finite());
        for c in v.iter_mut() {
            *c = c.clamp(lo, hi);
        }
        v.sort_by(f32::total_cmp);
        v.dedup();
    };
    clean(&mut ys, whole.top(), whole.bottom());
    clean(&mut xs, whole.left(), whole.right());
    let mut out = Vec::new();
    for y in ys.windows(2) {
        for x in xs.windows(2) {
            let cell = Rect::from_min_max(Pos2::new(x[0], y[0]), Pos2::new(x[1], y[1]));
            let centre = cell.center();
            if cell.width() > 0.0
                && cell.height() > 0.0
                && !images.iter().any(|r| r.contains(centre))
            {
                out.push(cell);
            }
        }
    }
    out
}

/// `r` with its corners moved to the nearest pixel boundaries (`ppp`
/// pixels to the point).
fn snap(r: Rect, ppp: f32) -> Rect {
    let s = |v: f32| (v * ppp).round() / ppp;
    Rect::from_min_max(
        Pos2::new(s(r.min.x), s(r.min.y)),
        Pos2::new(s(r.max.x), s(r.max.y)),
    )
}

/// The largest rectangle of aspect ratio `aspect` centred in `r`.
fn fit(r: Rect, aspect: f32) -> Rect {
    let (w, h) = if r.width() / r.height().max(1e-3) > aspect {
        (r.height() * aspect, r.height())
    } else {
        (r.width(), r.width() / aspect)
    };
    Rect::from_center_size(r.center(), Vec2::new(w, h))
}

/// Small glyphs where the lights are: a bulb at a point light's position, a
/// sun where a directional light comes from; at the border, pointing the
/// way, when the light is off screen. Laid out by
/// [`crate::overlay::light_marks`] (the same boxes the overlay's labels
/// keep clear of).
fn draw_light_glyphs(
    app: &LightLab,
    painter: &egui::Painter,
    rect: Rect,
    full: (u32, u32),
    ppp: f32,
) {
    let yellow = Color32::from_rgb(240, 228, 66);
    let dark = Stroke::new(3.0, Color32::BLACK);
    let font = egui::FontId::proportional(14.0);
    let to_pt = |p: glam::Vec2| rect.min + Vec2::new(p.x / ppp, p.y / ppp);
    for m in crate::overlay::light_marks(&app.doc.scene, full.0, full.1, ppp) {
        let c = to_pt(m.center);
        if m.sun {
            for k in 0..8 {
                let a = k as f32 * std::f32::consts::TAU / 8.0;
                let d = Vec2::angled(a);
                painter.line_segment([c + d * 9.0, c + d * 14.0], Stroke::new(2.0, yellow));
            }
            painter.circle(c, 7.0, yellow, dark);
        } else {
            painter.circle(c, 7.0, yellow, dark);
            painter.circle_stroke(c, 7.0, Stroke::new(1.0, Color32::WHITE));
        }
        let at = to_pt(m.caption_box.min);
        // A dark backing keeps the caption readable on a bright floor.
        let size = Vec2::new(
            (m.caption_box.max.x - m.caption_box.min.x) / ppp,
            (m.caption_box.max.y - m.caption_box.min.y) / ppp,
        );
        painter.rect_filled(
            Rect::from_min_size(at, size),
            3.0,
            Color32::from_black_alpha(150),
        );
        painter.text(
            at + Vec2::new(2.0, 0.0),
            egui::Align2::LEFT_TOP,
            m.caption,
            font.clone(),
            yellow,
        );
    }
}
