//! The interactive app (egui/eframe).
//!
//! The app is a library: [`LightLab`] holds the state and draws itself into
//! any `egui::Ui` with [`LightLab::ui`]; the binary only wraps it in an
//! eframe window ([`run`]) and the tests drive it with egui_kittest. Panels
//! and windows live in their own modules:
//!
//! * [`panels`]: the controls on the left: Model, Material (with the
//!   specular lobe plot), Surfaces and normals, Lights, the Misconception
//!   lens and "What this frame computed";
//! * [`computation`]: the lecture's computation at the clicked point S
//!   (the sum, every step, the plane-of-incidence diagram, the small 3-D
//!   view of the vectors), and the presenter column's large numbers;
//! * [`viewport`]: the shaded image, camera orbit and zoom, clicking S,
//!   dragging lights; with Compare A/B, both pictures and |A − B|;
//! * `compare`: the A/B compare view's second scene and the lines in
//!   which it differs from the first;
//! * `lesson_panel`: the lesson player (text, task, check, hints);
//! * `quiz_panel`: the quiz mode;
//! * [`worksheet_panel`]: the lecture's computation at S typed step by
//!   step, each value checked as it is entered;
//! * `accuracy_panel`: the "Accuracy vs time" window;
//! * `files`: the built-in file dialog (open, save, export);
//! * `classroom`: presenter mode, themes, the keyboard shortcuts and
//!   their help window, and the View menu's controls.
//!
//! Around them: `layout` decides where the panels go, `markdown` draws
//! lesson texts, and [`worker`] renders off the UI thread.
//!
//! [`LightLab`] is made of parts: the [`Document`] (scene, file, undo
//! history), the [`Inspector`] (S and the numbers there), [`Teaching`]
//! (lessons, quiz, worksheet), the picture's render view, the [`Windows`]
//! (compare A/B, file dialog, accuracy) and the window's
//! [`classroom::Look`]. The control panels take a [`panels::Edit`] of the
//! scene they change (A's or B's of the compare view), not the whole app.
//!
//! State that survives a restart ([`Persisted`]) is kept apart from runtime
//! caches (textures, the render worker). Rendering happens on a worker
//! thread ([`worker`]); a frame is requested only when the scene, the size
//! or the selection changed, never every frame.

pub mod accuracy_panel;
pub mod classroom;
pub mod compare;
pub mod computation;
pub mod files;
pub mod history;
pub mod layout;
pub mod lesson_panel;
pub mod markdown;
pub mod panels;
pub mod quiz_panel;
pub mod viewport;
pub mod worker;
pub mod worksheet_panel;

use crate::io;
use crate::lesson::Progress;
use crate::lesson::misconception::Misconception;
use crate::probe::Probe;
use crate::render::{Frame, Stats};
use crate::scene::{Camera, Scene};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// What is saved between runs. Every field has a default, so state saved
/// by an older version never breaks start-up.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct Persisted {
    /// The last scene, as scene-file TOML.
    pub scene_toml: Option<String>,
    /// Where it came from.
    pub scene_path: Option<PathBuf>,
    /// The path typed in the file box.
    pub path_input: String,
    /// The student's name (progress is kept per name).
    pub student: String,
    /// Lesson progress per "student/lesson".
    pub progress: BTreeMap<String, Progress>,
    /// The colour theme.
    pub theme: classroom::Theme,
    /// The UI scale (zoom factor), 0.75 to 2.
    pub ui_scale: f32,
    /// Which side panels are open.
    pub panels: layout::PanelPrefs,
}

/// What the left panel is for.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Mode {
    /// Free exploration: every control.
    #[default]
    Explore,
    /// A lesson drives the scene and the controls.
    Lesson,
    /// A quiz.
    Quiz,
    /// The lecture's computation at a point, typed step by step.
    Worksheet,
}

/// Something a button or a key asks the app to do that is more than a
/// change of one scene value; carried out in one place
/// ([`LightLab::ui`]) before the panels draw.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Command {
    /// Undo the last edit.
    Undo,
    /// Redo the last undone edit.
    Redo,
    /// Open or close the A/B compare view.
    ToggleCompare,
}

/// The size of an exported PNG.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ExportSize {
    /// The viewport's image, as on screen.
    #[default]
    Viewport,
    /// Twice the viewport's width and height (for print).
    Double,
    /// 1920 x 1080 (slides), the picture's aspect kept by the camera.
    FullHd,
    /// 1280 x 720.
    Hd,
}

impl ExportSize {
    /// Every choice, with its name in the File menu.
    pub const ALL: [(ExportSize, &'static str); 4] = [
        (ExportSize::Viewport, "as on screen"),
        (ExportSize::Double, "2x the screen"),
        (ExportSize::Hd, "1280 x 720"),
        (ExportSize::FullHd, "1920 x 1080"),
    ];

    /// The size in pixels, for a viewport image of `viewport` pixels.
    #[must_use]
    pub fn pixels(self, viewport: (u32, u32)) -> (u32, u32) {
        match self {
            ExportSize::Viewport => viewport,
            ExportSize::Double => (viewport.0.saturating_mul(2), viewport.1.saturating_mul(2)),
            ExportSize::FullHd => (1920, 1080),
            ExportSize::Hd => (1280, 720),
        }
    }
}

/// Which controls the current lesson step shows, highlights and locks.
pub use crate::lesson::Controls as Gate;

/// The selected surface point S.
///
/// A click gives a position in the image, as a fraction of its width and
/// height; once it has hit a surface, S is kept as a point in 3-D
/// (`anchor`), so that a resized viewport of another shape, or a camera
/// turned by an orbit, still shows the numbers of the same surface point
/// (found again by projecting it, [`crate::lesson::probe_seen`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Selection {
    /// 0 = left edge, 1 = right edge (where S is seen now).
    pub u: f32,
    /// 0 = top edge, 1 = bottom edge.
    pub v: f32,
    /// S in the world, once known.
    pub anchor: Option<[f32; 3]>,
}

impl Selection {
    /// The point seen at fraction (u, v) of the image.
    #[must_use]
    pub fn at(u: f32, v: f32) -> Self {
        Self { u, v, anchor: None }
    }

    /// The surface point `point`, seen at (u, v) when it is not in view.
    #[must_use]
    pub fn at_point(u: f32, v: f32, point: [f32; 3]) -> Self {
        Self {
            u,
            v,
            anchor: Some(point),
        }
    }
}

/// The document part of the app: the scene being edited, the file it came
/// from, the camera it was loaded with, what loading it said, and its undo
/// history.
pub struct Document {
    /// The scene being edited.
    pub scene: Scene,
    /// The file it came from.
    pub scene_path: Option<PathBuf>,
    /// The camera as loaded (for "reset view").
    pub home_camera: Camera,
    /// The last error (a bad file), shown until dismissed.
    pub error: Option<String>,
    /// Warnings about the loaded scene.
    pub warnings: Vec<String>,
    /// The undo history of the scene.
    history: history::History,
}

impl Document {
    /// Shows `scene` (a quiz question's, a worksheet's) in place of the
    /// document's own scene, which is kept in `saved` the first time, for
    /// [`Document::give_back`]. The lent scene is not an edit: undo starts
    /// again, so that Undo cannot swap the student's scene in under a
    /// question.
    pub fn lend(&mut self, scene: Scene, saved: &mut Option<Scene>) {
        let own = std::mem::replace(&mut self.scene, scene);
        saved.get_or_insert(own);
        self.home_camera = self.scene.camera;
        self.history.reset();
    }

    /// Restores the scene [`Document::lend`] kept in `saved`; false when
    /// nothing was lent.
    pub fn give_back(&mut self, saved: &mut Option<Scene>) -> bool {
        let Some(own) = saved.take() else {
            return false;
        };
        self.home_camera = own.camera;
        self.scene = own;
        self.history.reset();
        true
    }
}

/// The scene the controls and the scene keys change: B's with the compare
/// view open and `b`, A's otherwise.
fn side<'a>(a: &'a mut Scene, compare: &'a mut Option<compare::Compare>, b: bool) -> &'a mut Scene {
    match (compare, b) {
        (Some(c), true) => &mut c.scene,
        _ => a,
    }
}

/// The inspector part of the app: the selected point S, the numbers at S
/// (the probe), and which material, light and viewpoint the panels show.
pub struct Inspector {
    /// Index of the material shown in the material panel.
    pub material: usize,
    /// The clicked point, if any.
    pub selection: Option<Selection>,
    /// The probe at the selection, for the latest frame size.
    pub probe: Option<Probe>,
    /// Which light the plane-of-incidence diagram shows (index into the
    /// probe's lights).
    pub diagram_light: usize,
    /// The 3-D vector view's viewpoint: (yaw, pitch) in radians.
    pub vector_view: (f32, f32),
}

/// The windows part of the app: the A/B compare view (and which side the
/// controls edit), the file dialog and the "Accuracy vs time" window.
pub struct Windows {
    /// The A/B compare view, when open.
    pub compare: Option<compare::Compare>,
    /// The file dialog, when open.
    pub file_dialog: Option<files::FileDialog>,
    /// The "Accuracy vs time" window.
    pub accuracy: accuracy_panel::AccuracyPanel,
    /// The panels edit B instead of A.
    pub edit_b: bool,
    /// C was pressed: open or close the compare view after the keys.
    compare_toggle_requested: bool,
}

/// The teaching part of the app: what the lesson step shows and locks,
/// the lesson player, the progress per student, the quiz and the
/// worksheet.
pub struct Teaching {
    /// Controls shown and locked by the current lesson step.
    pub gate: Gate,
    /// The lesson player.
    pub player: lesson_panel::LessonPlayer,
    /// Lesson progress per "student/lesson".
    pub progress: BTreeMap<String, Progress>,
    /// The student's name.
    pub student: String,
    /// The quiz.
    pub quiz: quiz_panel::QuizState,
    /// The worksheet in progress.
    pub sheet: worksheet_panel::SheetState,
}

/// The picture part of the app: the render worker, what it was last
/// asked for, the latest frame (with the scene it shows) and the texture
/// the viewport draws it from, with the overlay of the vectors at S.
struct RenderView {
    worker: worker::Worker,
    texture: Option<egui::TextureHandle>,
    /// The last image handed to the texture: once egui has uploaded it
    /// (and let go of its reference), its buffer is filled again for the
    /// next frame instead of allocating one.
    upload: Option<std::sync::Arc<egui::ColorImage>>,
    /// How the texture was last told to be sampled.
    sampled: egui::TextureOptions,
    /// The latest frame received.
    frame: Option<Frame>,
    frame_scene: Option<Scene>,
    received: u64,
    requested: Option<(Scene, u32, u32, Option<Misconception>, bool)>,
    overlay_dirty: bool,
    /// Whether the overlay was last drawn with the vectors hidden.
    overlay_hidden: bool,
}

/// The whole app state.
pub struct LightLab {
    /// The scene being edited, where it came from, and its undo history.
    pub doc: Document,
    /// The point S being inspected and what is shown of it.
    pub inspect: Inspector,
    /// The file path box.
    pub path_input: String,
    /// A short message in the status bar ("saved scene.toml").
    pub notice: String,
    notice_seen: (String, std::time::Instant),
    /// The picture: the render worker, the latest frame and its texture.
    render: RenderView,
    commands: Vec<Command>,
    pointer_down: bool,
    /// Size in pixels the viewport wants.
    pub viewport_px: (u32, u32),
    /// Where the viewport was drawn last frame (screen points).
    pub viewport_rect: egui::Rect,
    view_state: viewport::ViewState,
    /// Explore, lesson or quiz.
    pub mode: Mode,
    /// Lessons, quizzes and worksheets: what the student is doing.
    pub teaching: Teaching,
    /// Render with a typical mistake (the "misconception lens").
    pub lens: Option<Misconception>,
    /// Draw small normals on a grid over the image (and dP/du, dP/dv at
    /// the clicked point of a parametric surface).
    pub normal_field: bool,
    /// The size "Export PNG" writes.
    pub export_size: ExportSize,
    /// How the window looks: theme, text size, presenter mode, panels.
    pub look: classroom::Look,
    /// The windows beside the picture: compare A/B, the file dialog, the
    /// accuracy window.
    pub windows: Windows,
    /// Print every received frame to stderr (`LIGHTLAB_FRAME_LOG=1`), to
    /// measure the frame rate while dragging.
    frame_log: bool,
    started: std::time::Instant,
    /// Where the computation panel was drawn last frame.
    pub computation_rect: egui::Rect,
    /// A pending "export with the computation panel": the file it goes to.
    export_with_panel: Option<PathBuf>,
    export_result: std::sync::Arc<std::sync::Mutex<Option<Result<(), io::WriteError>>>>,
    synchronous: bool,
    ctx: Option<egui::Context>,
    /// Take one screenshot of the window after the first frame and close
    /// (`lightlab open --screenshot`).
    pub screenshot: Option<PathBuf>,
    /// A viewport pixel to select once the first frame has a size.
    pub pending_probe: Option<(u32, u32)>,
    passes_drawn: u32,
    screenshot_state: std::sync::Arc<std::sync::Mutex<ScreenshotState>>,
}

/// Where the one-frame screenshot is.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
enum ScreenshotState {
    /// Not asked yet.
    #[default]
    Waiting,
    /// Asked; the pixels have not arrived.
    Requested,
    /// Written; with the message to print when writing failed.
    Done(Option<String>),
}

impl LightLab {
    /// An app showing `scene`, rendering on a worker thread woken through `ctx`.
    #[must_use]
    pub fn new(scene: Scene, ctx: &egui::Context) -> Self {
        let mut app = Self::with_worker(scene, worker::Worker::spawn(ctx.clone()));
        app.ctx = Some(ctx.clone());
        app
    }

    /// An app that renders synchronously inside `ui` (for tests).
    #[must_use]
    pub fn new_synchronous(scene: Scene) -> Self {
        let mut app = Self::with_worker(scene, worker::Worker::synchronous());
        app.synchronous = true;
        app
    }

    /// The scene the controls and the scene keys change: B's with the
    /// compare view open and "edit B" chosen, A's (`self.doc.scene`) otherwise.
    pub fn edited_scene(&mut self) -> &mut Scene {
        side(
            &mut self.doc.scene,
            &mut self.windows.compare,
            self.windows.edit_b,
        )
    }

    /// Draws the control panels for the edited scene (A's, or B's when
    /// `b`), and takes back what they changed besides the scene (the
    /// material shown, the lens, the diagram's light, the normal field, a
    /// notice).
    fn edit_controls(&mut self, ui: &mut egui::Ui, b: bool) {
        let hidden = self.answer_pending();
        let mut e = panels::Edit {
            scene: side(&mut self.doc.scene, &mut self.windows.compare, b),
            material: self.inspect.material,
            lens: self.lens,
            diagram_light: self.inspect.diagram_light,
            normal_field: self.normal_field,
            notice: None,
            gate: &self.teaching.gate,
            mode: self.mode,
            stats: self.render.frame.as_ref().map(|f| &f.stats),
            probe: self.inspect.probe.as_ref(),
            hidden,
        };
        panels::controls(&mut e, ui);
        self.inspect.material = e.material;
        self.lens = e.lens;
        self.inspect.diagram_light = e.diagram_light;
        self.normal_field = e.normal_field;
        if let Some(n) = e.notice {
            self.notice = n;
        }
    }

    /// A render worker like the app's own (for the compare view).
    fn new_worker(&self) -> worker::Worker {
        match (&self.ctx, self.synchronous) {
            (Some(ctx), false) => worker::Worker::spawn(ctx.clone()),
            _ => worker::Worker::synchronous(),
        }
    }

    fn with_worker(scene: Scene, worker: worker::Worker) -> Self {
        Self {
            doc: Document {
                home_camera: scene.camera,
                scene,
                scene_path: None,
                error: None,
                warnings: Vec::new(),
                history: history::History::default(),
            },
            inspect: Inspector {
                material: 0,
                selection: None,
                probe: None,
                diagram_light: 0,
                vector_view: (0.6, 0.35),
            },
            path_input: String::new(),
            notice: String::new(),
            notice_seen: (String::new(), std::time::Instant::now()),
            render: RenderView {
                worker,
                texture: None,
                upload: None,
                sampled: egui::TextureOptions::LINEAR,
                frame: None,
                frame_scene: None,
                received: 0,
                requested: None,
                overlay_dirty: true,
                overlay_hidden: false,
            },
            commands: Vec::new(),
            pointer_down: false,
            viewport_px: (640, 480),
            viewport_rect: egui::Rect::NOTHING,
            view_state: viewport::ViewState::default(),
            mode: Mode::Explore,
            teaching: Teaching {
                gate: Gate::default(),
                player: lesson_panel::LessonPlayer {
                    lessons: io::lesson::builtin_lessons().unwrap_or_default(),
                    current: None,
                    verdict: None,
                    ..Default::default()
                },
                progress: BTreeMap::new(),
                student: "student".into(),
                quiz: quiz_panel::QuizState::default(),
                sheet: worksheet_panel::SheetState::default(),
            },
            lens: None,
            normal_field: false,
            export_size: ExportSize::Viewport,
            look: classroom::Look::default(),
            windows: Windows {
                compare: None,
                edit_b: false,
                compare_toggle_requested: false,
                file_dialog: None,
                accuracy: accuracy_panel::AccuracyPanel::default(),
            },
            computation_rect: egui::Rect::NOTHING,
            export_with_panel: None,
            export_result: std::sync::Arc::default(),
            frame_log: std::env::var_os("LIGHTLAB_FRAME_LOG").is_some(),
            started: std::time::Instant::now(),
            synchronous: false,
            ctx: None,
            screenshot: None,
            pending_probe: None,
            passes_drawn: 0,
            screenshot_state: std::sync::Arc::default(),
        }
    }

    /// The built-in default scene.
    #[must_use]
    pub fn default_scene() -> Scene {
        match io::parse_scene(io::presets::SCENES[0].2, "assets/scenes/default.toml") {
            Ok(l) => l.scene,
            Err(e) => panic!("the built-in default scene is invalid: {e}"),
        }
    }

    /// Replaces the scene (keeps undo history: loading is undoable).
    pub fn set_scene(&mut self, scene: Scene, path: Option<PathBuf>, warnings: Vec<String>) {
        self.doc.history.record(self.doc.scene.clone());
        self.doc.home_camera = scene.camera;
        self.doc.scene = scene;
        self.view_state.forget();
        self.doc.scene_path = path;
        self.inspect.material = 0;
        self.inspect.selection = None;
        self.inspect.probe = None;
        self.doc.warnings = warnings;
        self.doc.error = None;
    }

    /// Loads a scene file. A bad file shows its file:line:col message and
    /// keeps the current scene.
    pub fn open_path(&mut self, path: &Path) {
        if io::png_scene::is_png(path) {
            match io::png_scene::read(path) {
                Ok(Some(text)) => self.open_text(&text, &path.display().to_string()),
                Ok(None) => {
                    self.doc.error = Some(format!(
                        "{}: this PNG carries no scene (only images exported by Light Lab do)",
                        path.display()
                    ));
                }
                Err(e) => self.doc.error = Some(e.to_string()),
            }
            return;
        }
        let text =
            match io::read::read_text(path, io::read::MAX_SCENE_BYTES, "scene or lesson file") {
                Ok(t) => t,
                Err(e) => {
                    self.doc.error = Some(io::LoadError::from(e).to_string());
                    return;
                }
            };
        if io::lesson::is_lesson(&text) {
            match io::lesson::parse_lesson_file(&text, path) {
                Ok(l) => {
                    self.notice = format!("opened lesson {}", path.display());
                    self.add_lesson(l);
                }
                Err(e) => self.doc.error = Some(e.to_string()),
            }
            return;
        }
        match io::parse_scene(&text, &path.display().to_string()) {
            Ok(l) => {
                let w = l.warnings.iter().map(ToString::to_string).collect();
                self.set_scene(l.scene, Some(path.to_path_buf()), w);
                self.notice = format!("opened {}", path.display());
            }
            Err(e) => self.doc.error = Some(e.to_string()),
        }
    }

    /// Loads scene text (a preset, or dropped bytes) named `name`.
    pub fn open_text(&mut self, text: &str, name: &str) {
        match io::parse_scene(text, name) {
            Ok(l) => {
                let w = l.warnings.iter().map(ToString::to_string).collect();
                self.set_scene(l.scene, None, w);
                self.notice = format!("opened {name}");
            }
            Err(e) => self.doc.error = Some(e.to_string()),
        }
    }

    /// Saves the scene as TOML.
    pub fn save_to(&mut self, path: &Path) {
        match std::fs::write(path, io::scene_to_toml(&self.doc.scene)) {
            Ok(()) => {
                self.doc.scene_path = Some(path.to_path_buf());
                self.notice = format!("saved {}", path.display());
            }
            Err(e) => self.doc.error = Some(format!("{}: cannot save: {e}", path.display())),
        }
    }

    /// Writes the picture with the overlay as PNG, at the size chosen in
    /// the File menu ([`LightLab::export_size`]): the viewport's own size
    /// (the pixels on screen, the same as `lightlab render --probe` at this
    /// size), or a size of its own, rendered afresh, with S found again by
    /// its 3-D point and the overlay scaled to the image.
    pub fn export_png(&mut self, path: &Path) {
        let Some(frame) = &self.render.frame else {
            self.doc.error = Some("nothing rendered yet".into());
            return;
        };
        let size = self.export_size.pixels((frame.width, frame.height));
        let toml = io::scene_to_toml(&self.doc.scene);
        let result = if size == (frame.width, frame.height) {
            let rgba = self.composed_rgba(frame);
            io::png_scene::write(path, frame.width, frame.height, &rgba, &toml)
        } else {
            let (w, h) = size;
            let mut renderer = crate::render::Renderer::new(0);
            let big = crate::render::quality::render_frame(&mut renderer, &self.doc.scene, w, h);
            let mut rgba = big.rgba.clone();
            if self.normal_field {
                let spacing = (h / 16).max(12);
                crate::overlay::draw_normal_field(&mut rgba, w, h, &self.doc.scene, spacing);
            }
            if let Some(sel) = self.inspect.selection {
                let p = crate::lesson::probe_seen(
                    &self.doc.scene,
                    (w, h),
                    sel.anchor.map(glam::Vec3::from),
                    [sel.u, sel.v],
                );
                crate::overlay::draw_probe(
                    &mut rgba,
                    w,
                    h,
                    &self.doc.scene,
                    &p,
                    &self.overlay_options(),
                );
            }
            io::png_scene::write(path, w, h, &rgba, &toml)
        };
        match result {
            Ok(()) => {
                self.notice = format!("exported {} ({}x{})", path.display(), size.0, size.1);
            }
            Err(e) => self.doc.error = Some(e.to_string()),
        }
    }

    /// Exports the viewport and the computation panel beside it, as seen
    /// on screen (a window capture, cropped), with the scene embedded.
    pub fn export_with_computation(&mut self, path: &Path, ctx: &egui::Context) {
        let area = self.viewport_rect.union(self.computation_rect);
        let ppp = ctx.pixels_per_point();
        let toml = io::scene_to_toml(&self.doc.scene);
        let path = path.to_path_buf();
        let shared = self.export_result.clone();
        self.export_with_panel = Some(path.clone());
        ctx.request_screenshot(move |img| {
            let [w, h] = img.size;
            let x0 = ((area.min.x * ppp).max(0.0) as usize).min(w);
            let y0 = ((area.min.y * ppp).max(0.0) as usize).min(h);
            let x1 = ((area.max.x * ppp) as usize).clamp(x0, w);
            let y1 = ((area.max.y * ppp) as usize).clamp(y0, h);
            let mut rgba = Vec::with_capacity((x1 - x0) * (y1 - y0) * 4);
            for y in y0..y1 {
                for x in x0..x1 {
                    rgba.extend_from_slice(&img.pixels[y * w + x].to_array());
                }
            }
            let r = io::png_scene::write(&path, (x1 - x0) as u32, (y1 - y0) as u32, &rgba, &toml);
            if let Ok(mut s) = shared.lock() {
                *s = Some(r);
            }
        });
    }

    /// The frame's pixels with the probe overlay drawn on.
    fn composed_rgba(&self, frame: &Frame) -> Vec<u8> {
        let mut rgba = frame.rgba.clone();
        self.draw_overlays(&mut rgba, frame);
        rgba
    }

    /// Sends the last image again with other sampling if `rect` (where the
    /// viewport draws it now) calls for it ([`viewport::sampling`]): the
    /// options were chosen when the frame arrived, for the rectangle of
    /// that moment. No copy: the image is the one kept for reuse.
    fn resample_texture(&mut self, rect: egui::Rect, ppp: f32) {
        if let (Some(t), Some(img)) = (&mut self.render.texture, &self.render.upload) {
            let want = viewport::sampling(rect, ppp, (img.size[0] as u32, img.size[1] as u32));
            if want != self.render.sampled && t.size() == img.size {
                t.set_partial([0, 0], img.clone(), want);
                self.render.sampled = want;
            }
        }
    }

    /// The viewport's texture: the frame's pixels, copied once, with the
    /// overlay drawn on them in place (no second copy of a full-HD frame
    /// on every redraw). `spare` is the buffer of an earlier image, filled
    /// again if given.
    fn viewport_image(&self, frame: &Frame, spare: Option<Vec<egui::Color32>>) -> egui::ColorImage {
        // One copy of the bytes: the renderer's frames are opaque (alpha
        // 255), so their RGBA bytes are already egui's premultiplied
        // `Color32`s (converting pixel by pixel took a quarter of the UI
        // thread's time while dragging).
        let mut pixels = spare.unwrap_or_default();
        pixels.clear();
        pixels.extend_from_slice(bytemuck::cast_slice(&frame.rgba));
        self.draw_overlays(bytemuck::cast_slice_mut(&mut pixels), frame);
        egui::ColorImage::new([frame.width as usize, frame.height as usize], pixels)
    }

    /// Draws the normal field and the probe's vectors onto `rgba`, an
    /// image the size of `frame`.
    fn draw_overlays(&self, rgba: &mut [u8], frame: &Frame) {
        if self.normal_field
            && let Some(s) = &self.render.frame_scene
        {
            let spacing = (frame.height / 16).max(12);
            crate::overlay::draw_normal_field(rgba, frame.width, frame.height, s, spacing);
        }
        // While a predict question waits for its answer, the arrows (R
        // above all) would give it away: the viewport marks the click alone.
        let hidden = self.answer_pending();
        if let (false, Some(p), Some(s)) = (hidden, &self.inspect.probe, &self.render.frame_scene) {
            // The labels keep clear of the light glyphs the viewport draws
            // over the picture.
            let scale = if self.viewport_rect.width() > 0.0 {
                frame.width as f32 / self.viewport_rect.width()
            } else {
                1.0
            };
            let obstacles: Vec<crate::overlay::Box2> =
                crate::overlay::light_marks(s, frame.width, frame.height, scale)
                    .iter()
                    .flat_map(|m| [m.glyph_box(), m.caption_box])
                    .collect();
            crate::overlay::draw_probe_avoiding(
                rgba,
                frame.width,
                frame.height,
                s,
                p,
                &self.overlay_options(),
                &obstacles,
            );
        }
    }

    /// Arrow and label sizes: larger in presenter mode.
    #[must_use]
    pub fn overlay_options(&self) -> crate::overlay::OverlayOptions {
        let d = crate::overlay::OverlayOptions::default();
        if self.look.presenter {
            crate::overlay::OverlayOptions {
                line_width: d.line_width * 2.0,
                arrow_length: d.arrow_length * 1.2,
                label_size: d.label_size * 1.8,
                tangents: self.normal_field,
            }
        } else {
            crate::overlay::OverlayOptions {
                tangents: self.normal_field,
                ..d
            }
        }
    }

    /// The pixels of the picture as last handed to the screen (the frame
    /// with the overlay drawn on), as RGBA bytes; for tests.
    #[must_use]
    pub fn viewport_pixels(&self) -> Option<Vec<u8>> {
        self.render
            .upload
            .as_ref()
            .map(|img| bytemuck::cast_slice::<egui::Color32, u8>(&img.pixels).to_vec())
    }

    /// The stats of the latest frame.
    #[must_use]
    pub fn stats(&self) -> Option<&Stats> {
        self.render.frame.as_ref().map(|f| &f.stats)
    }

    /// The latest frame.
    #[must_use]
    pub fn frame(&self) -> Option<&Frame> {
        self.render.frame.as_ref()
    }

    /// Selects the surface point at image position (u, v) in [0, 1]^2
    /// (None clears the selection). A selection without a 3-D point takes
    /// the one it hits, and the material panel follows the object clicked.
    pub fn select(&mut self, sel: Option<Selection>) {
        self.inspect.selection = sel;
        self.update_probe();
        if let (Some(s), Some(p)) = (&mut self.inspect.selection, &self.inspect.probe)
            && s.anchor.is_none()
        {
            s.anchor = p.point;
            if let Some(m) = p.material.as_ref().and_then(|name| {
                self.doc
                    .scene
                    .materials
                    .iter()
                    .position(|m| &m.name == name)
            }) {
                self.inspect.material = m;
            }
        }
    }

    /// The size of the image the probe point is taken in: the frame on
    /// screen (or, before the first one, the size asked for).
    #[must_use]
    pub fn probe_size(&self) -> (u32, u32) {
        self.render
            .frame
            .as_ref()
            .map_or(self.viewport_px, |f| (f.width, f.height))
    }

    fn update_probe(&mut self) {
        let (w, h) = self.probe_size();
        let (w, h) = (w.max(1), h.max(1));
        // A worksheet's S is a given point, not a clicked pixel: its
        // numbers are those at S exactly, as the sheet's keys are.
        let exact = self.mode == Mode::Worksheet && self.teaching.sheet.run.is_some();
        self.inspect.probe = self.inspect.selection.map(|s| {
            let anchor = s.anchor.map(glam::Vec3::from);
            anchor
                .filter(|_| exact)
                .and_then(|a| crate::probe::probe_through(&self.doc.scene, w, h, a))
                .unwrap_or_else(|| {
                    crate::lesson::probe_seen(&self.doc.scene, (w, h), anchor, [s.u, s.v])
                })
        });
        // (u, v) follow where S is seen now.
        if let (Some(s), Some(p)) = (&mut self.inspect.selection, &self.inspect.probe) {
            s.u = (p.pixel[0] as f32 + 0.5) / w as f32;
            s.v = (p.pixel[1] as f32 + 0.5) / h as f32;
        }
        self.render.overlay_dirty = true;
    }

    /// True while a continuous edit is under way (a slider held down):
    /// the viewport then renders at the resolution its budget allows.
    #[must_use]
    pub fn editing(&self) -> bool {
        self.doc.history.dragging() && self.pointer_down
    }

    /// Undo the last edit.
    pub fn undo(&mut self) {
        if self.doc.history.undo(&mut self.doc.scene) {
            self.after_history_step();
        }
    }

    /// Redo the last undone edit.
    pub fn redo(&mut self) {
        if self.doc.history.redo(&mut self.doc.scene) {
            self.after_history_step();
        }
    }

    /// After an undo or redo: the material shown still exists, and the
    /// numbers at S are those of the scene now.
    fn after_history_step(&mut self) {
        self.inspect.material = self
            .inspect
            .material
            .min(self.doc.scene.materials.len().saturating_sub(1));
        self.update_probe();
    }

    /// What is saved between runs.
    #[must_use]
    pub fn persisted(&self) -> Persisted {
        Persisted {
            scene_toml: Some(io::scene_to_toml(&self.doc.scene)),
            scene_path: self.doc.scene_path.clone(),
            path_input: self.path_input.clone(),
            student: self.teaching.student.clone(),
            progress: self.teaching.progress.clone(),
            theme: self.look.saved_look.map_or(self.look.theme, |(t, _)| t),
            ui_scale: self.look.saved_look.map_or(self.look.ui_scale, |(_, s)| s),
            panels: self.look.panels,
        }
    }

    /// Asks for `c` to be carried out at the start of the next UI pass,
    /// before anything is drawn (see [`LightLab::ui`]).
    pub fn command(&mut self, c: Command) {
        self.commands.push(c);
    }

    fn run_commands(&mut self) {
        for c in std::mem::take(&mut self.commands) {
            match c {
                Command::Undo => self.undo(),
                Command::Redo => self.redo(),
                Command::ToggleCompare => self.toggle_compare(),
            }
        }
    }

    /// The one place where a change of the scene takes effect: whatever
    /// made it (a slider, a checkbox, a key, a lesson's *Show me*, a quiz,
    /// the camera), the probe, the arrows and the computation panel are
    /// brought up to date here, and the undo history records it. A
    /// `discrete` change (a key press, a button) is an undo step of its
    /// own at once; a continuous one (a slider or camera drag) becomes one
    /// step when the pointer is released.
    fn settle_edit(&mut self, before: Scene, discrete: bool, pointer_down: bool) {
        if self
            .doc
            .history
            .settle(before, &self.doc.scene, discrete, pointer_down)
        {
            self.update_probe();
        }
    }

    /// Draws the whole app into `ui` and handles its input.
    ///
    /// The order is the edit path: commands (undo, redo, compare) first,
    /// then the keys, each key's change settled as its own undo step, then
    /// the panels and the viewport, whose changes are settled at the end;
    /// only then is a frame requested. So the picture, the arrows, the
    /// computation panel and the undo history always describe one scene.
    pub fn ui(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();
        self.apply_look(&ctx);
        self.run_commands();
        self.shortcuts(&ctx);
        self.lesson_keys(&ctx);
        let pointer_down = ctx.input(|i| i.pointer.any_down());
        self.pointer_down = pointer_down;
        // With the compare view, the scene keys act on the side being
        // edited (`edited_scene`).
        let before_keys = self.doc.scene.clone();
        self.classroom_keys(&ctx);
        self.settle_edit(before_keys, true, pointer_down);
        if std::mem::take(&mut self.windows.compare_toggle_requested) {
            self.toggle_compare();
        }
        self.dropped_files(&ctx);
        let before = self.doc.scene.clone();

        // The panels draw no fill of their own: the window is cleared to
        // the panel colour (`clear_color`). Under a software GL (a machine
        // without a usable GPU) every layer of pixels the window draws
        // costs time, about as much per pixel as our whole shader; without
        // the fills a frame of the window is drawn in a fifth less time.
        let side = egui::Frame::side_top_panel(ui.style()).fill(egui::Color32::TRANSPARENT);
        let central = egui::Frame::central_panel(ui.style()).fill(egui::Color32::TRANSPARENT);
        let plan = layout::plan(
            ui.max_rect().size(),
            self.look.panels,
            self.look.presenter,
            self.mode == Mode::Explore,
        );
        egui::Panel::top("menu")
            .frame(side)
            .show(ui, |ui| self.top_bar(ui));
        egui::Panel::bottom("status")
            .frame(side)
            .show(ui, |ui| self.status_bar(ui));
        // Exact sizes from the window alone (`layout::plan`): what a panel
        // shows never moves the picture.
        if let Some(w) = plan.controls {
            egui::Panel::left("controls")
                .frame(side)
                .resizable(false)
                .exact_size(w)
                .show(ui, |ui| {
                    egui::ScrollArea::both().show(ui, |ui| self.left_panel(ui));
                });
        }
        let computation_shown =
            self.teaching.gate.shows("computation") || self.mode != Mode::Lesson;
        self.computation_rect = egui::Rect::NOTHING;
        if computation_shown {
            let panel = match plan.numbers {
                layout::Numbers::Right(w) => Some(egui::Panel::right("computation").exact_size(w)),
                layout::Numbers::Bottom(h) => {
                    Some(egui::Panel::bottom("computation-below").exact_size(h))
                }
                layout::Numbers::Hidden => None,
            };
            if let Some(panel) = panel {
                let presenter = self.look.presenter;
                let below = matches!(plan.numbers, layout::Numbers::Bottom(_));
                let r = panel.frame(side).resizable(false).show(ui, |ui| {
                    // Both ways: a line wider than the panel scrolls inside
                    // it instead of widening it over the picture.
                    egui::ScrollArea::both().show(ui, |ui| {
                        if presenter {
                            computation::presenter_ui(self, ui);
                        } else if below {
                            computation::ui_wide(self, ui);
                        } else {
                            computation::ui(self, ui);
                        }
                    });
                });
                self.computation_rect = r.response.rect;
            }
        }
        egui::CentralPanel::default()
            .frame(central)
            .show(ui, |ui| viewport::ui(self, ui));

        // Undo: one step per gesture (a whole slider drag is one step).
        self.settle_edit(before, false, pointer_down);
        self.request_frame();
        self.receive_frame(&ctx);
        if let Some(c) = &mut self.windows.compare {
            c.update(
                &ctx,
                &self.doc.scene,
                self.render.frame.as_ref(),
                self.render.received,
                self.viewport_px,
            );
        }
        classroom::help_window(self, &ctx);
        accuracy_panel::window(self, &ctx);
        files::window(self, &ctx);
        self.screenshot_step(&ctx);
    }

    /// `--screenshot`: once the first frame is on screen, capture the
    /// window, write it as PNG (with the scene embedded) and close.
    fn screenshot_step(&mut self, ctx: &egui::Context) {
        let exported = self.export_result.lock().ok().and_then(|mut s| s.take());
        if let Some(r) = exported {
            let path = self.export_with_panel.take().unwrap_or_default();
            match r {
                Ok(()) => self.notice = format!("exported {}", path.display()),
                Err(e) => self.doc.error = Some(e.to_string()),
            }
        }
        if self.export_with_panel.is_some() {
            ctx.request_repaint();
        }
        let Some(path) = self.screenshot.clone() else {
            return;
        };
        let state = self
            .screenshot_state
            .lock()
            .map(|s| s.clone())
            .unwrap_or_default();
        match state {
            ScreenshotState::Waiting => {
                self.passes_drawn += 1;
                let settled = self
                    .render
                    .frame
                    .as_ref()
                    .is_some_and(|f| (f.width, f.height) == self.viewport_px);
                if settled
                    && self.passes_drawn > 3
                    && !self.render.worker.busy(self.render.received)
                    && !self.render.overlay_dirty
                {
                    if let Ok(mut s) = self.screenshot_state.lock() {
                        *s = ScreenshotState::Requested;
                    }
                    let shared = self.screenshot_state.clone();
                    let toml = io::scene_to_toml(&self.doc.scene);
                    let ctx2 = ctx.clone();
                    ctx.request_screenshot(move |img| {
                        let rgba: Vec<u8> = img.pixels.iter().flat_map(|c| c.to_array()).collect();
                        let r = io::png_scene::write(
                            &path,
                            img.size[0] as u32,
                            img.size[1] as u32,
                            &rgba,
                            &toml,
                        );
                        if let Ok(mut s) = shared.lock() {
                            *s = ScreenshotState::Done(r.err().map(|e| e.to_string()));
                        }
                        ctx2.request_repaint();
                    });
                }
                ctx.request_repaint();
            }
            ScreenshotState::Requested => ctx.request_repaint(),
            ScreenshotState::Done(failed) => {
                if let Some(e) = failed {
                    eprintln!("lightlab: {e}");
                }
                ctx.send_viewport_cmd(egui::ViewportCommand::Close);
            }
        }
    }

    fn request_frame(&mut self) {
        let (w, h) = self.viewport_px;
        let (w, h) = (w.max(1), h.max(1));
        // A camera or light drag's frames are followed by another move, not
        // by an edit: they keep no re-shade cache. The drag's release asks
        // for the same frame again, which makes the cache (an edit then
        // reruns only the shade pass).
        let keep = !matches!(
            self.view_state.drag,
            viewport::Drag::Orbit | viewport::Drag::Light(_)
        );
        let wanted = (self.doc.scene.clone(), w, h, self.lens, keep);
        if self.render.requested.as_ref() != Some(&wanted) {
            self.render.worker.set_keep_cache(keep);
            self.render.worker.submit(&self.doc.scene, w, h, self.lens);
            self.render.requested = Some(wanted);
        }
    }

    fn receive_frame(&mut self, ctx: &egui::Context) {
        if let Some(done) = self.render.worker.poll() {
            self.render.received = done.id;
            {
                let st = &done.frame.stats;
                let recast = st
                    .passes
                    .iter()
                    .any(|p| (p.name == "primary" || p.name == "lighting") && p.ran);
                let px = f64::from(done.frame.width) * f64::from(done.frame.height);
                self.view_state.measured(st.total_ms, px, recast);
            }
            if self.frame_log {
                let s = &done.frame.stats;
                eprintln!(
                    "frame {:.3} s {}x{} {}",
                    self.started.elapsed().as_secs_f64(),
                    done.frame.width,
                    done.frame.height,
                    s.summary()
                );
            }
            let size_changed = self
                .render
                .frame
                .as_ref()
                .is_none_or(|f| (f.width, f.height) != (done.frame.width, done.frame.height));
            if let Some(old) = self.render.frame.replace(done.frame) {
                self.render.worker.recycle(old);
            }
            self.render.frame_scene = Some(done.scene);
            if size_changed {
                self.update_probe();
            }
            self.render.overlay_dirty = true;
        }
        // `open --probe X,Y` names a pixel of the settled viewport
        // image: wait for a frame of that size (the first frames may be
        // of the window's size before it was laid out).
        let settled = self
            .render
            .frame
            .as_ref()
            .is_some_and(|f| (f.width, f.height) == self.viewport_px);
        if settled && let (Some((x, y)), Some(f)) = (self.pending_probe, &self.render.frame) {
            self.pending_probe = None;
            let (w, h) = (f.width, f.height);
            self.select(Some(Selection::at(
                (x.min(w - 1) as f32 + 0.5) / w as f32,
                (y.min(h - 1) as f32 + 0.5) / h as f32,
            )));
        }
        // The vectors at S are drawn over the picture unless an answer is
        // pending: when that changes (a prediction committed, a quiz's
        // point submitted, a worksheet finished) the overlay is redrawn.
        let hidden = self.answer_pending();
        if hidden != self.render.overlay_hidden {
            self.render.overlay_hidden = hidden;
            self.render.overlay_dirty = true;
        }
        if self.render.overlay_dirty
            && let Some(frame) = &self.render.frame
        {
            let spare = self
                .render
                .upload
                .take()
                .and_then(|a| std::sync::Arc::try_unwrap(a).ok())
                .map(|img| img.pixels);
            let image = std::sync::Arc::new(self.viewport_image(frame, spare));
            self.render.upload = Some(image.clone());
            let options = viewport::sampling(
                self.viewport_rect,
                ctx.pixels_per_point(),
                (frame.width, frame.height),
            );
            self.render.sampled = options;
            // (With the glow backend a partial update also sets the
            // sampling; wgpu's would keep the texture's first sampler.)
            match &mut self.render.texture {
                // The same size: the GL texture is updated in place
                // (`glTexSubImage2D`), not made anew.
                Some(t) if t.size() == image.size => t.set_partial([0, 0], image, options),
                Some(t) => t.set(image, options),
                None => {
                    self.render.texture = Some(ctx.load_texture("viewport", image, options));
                }
            }
            self.render.overlay_dirty = false;
        }
    }

    fn shortcuts(&mut self, ctx: &egui::Context) {
        use egui::{Key, KeyboardShortcut, Modifiers};
        let redo = ctx.input_mut(|i| {
            i.consume_shortcut(&KeyboardShortcut::new(
                Modifiers::COMMAND | Modifiers::SHIFT,
                Key::Z,
            ))
        });
        let undo = ctx
            .input_mut(|i| i.consume_shortcut(&KeyboardShortcut::new(Modifiers::COMMAND, Key::Z)));
        if redo {
            self.redo();
        } else if undo {
            self.undo();
        }
    }

    fn dropped_files(&mut self, ctx: &egui::Context) {
        let dropped = ctx.input(|i| i.raw.dropped_files.clone());
        for f in dropped {
            let path = f.path().to_path_buf();
            if path.exists() {
                self.open_path(&path);
            } else {
                let name = path.display().to_string();
                match f.bytes() {
                    Ok(bytes) => match std::str::from_utf8(&bytes) {
                        Ok(text) => self.open_text(text, &name),
                        Err(_) => self.doc.error = Some(format!("{name}: not a text file")),
                    },
                    Err(e) => self.doc.error = Some(format!("{name}: cannot read: {e}")),
                }
            }
        }
    }

    fn top_bar(&mut self, ui: &mut egui::Ui) {
        // One row at 1024 points: the file and view commands live in two
        // menus, the panel toggles and undo stay in sight.
        ui.horizontal_wrapped(|ui| {
            ui.strong("Light Lab");
            ui.separator();
            let before = self.mode;
            ui.selectable_value(&mut self.mode, Mode::Explore, "Explore");
            ui.selectable_value(&mut self.mode, Mode::Lesson, "Lessons");
            ui.selectable_value(&mut self.mode, Mode::Quiz, "Quiz");
            ui.selectable_value(&mut self.mode, Mode::Worksheet, "Worksheet");
            if self.mode != before {
                if before == Mode::Worksheet {
                    worksheet_panel::unstage(self);
                }
                if self.mode == Mode::Lesson
                    && self.teaching.player.current.is_none()
                    && !self.teaching.player.lessons.is_empty()
                {
                    self.open_lesson(0);
                } else if self.mode != Mode::Lesson {
                    self.teaching.gate = Gate::default();
                }
            }
            ui.separator();
            ui.menu_button("File", |ui| self.file_menu(ui));
            ui.menu_button("Built-in scenes", |ui| {
                for (name, _, text) in io::presets::SCENES {
                    if ui.button(*name).clicked() {
                        self.open_text(text, &format!("{name} (built in)"));
                        ui.close();
                    }
                }
            });
            ui.menu_button("View", |ui| classroom::look_controls(self, ui));
            ui.separator();
            let (left, right) = self.panels_open();
            let left_name = match self.mode {
                Mode::Explore => "Controls",
                Mode::Lesson => "Lesson",
                Mode::Quiz => "Quiz",
                Mode::Worksheet => "Sheet",
            };
            if ui
                .selectable_label(left, left_name)
                .on_hover_text("show or hide the left panel (F6 or [)")
                .clicked()
            {
                self.toggle_controls();
            }
            let right_name = if self.look.presenter {
                "Numbers"
            } else {
                "Computation"
            };
            if ui
                .selectable_label(right, right_name)
                .on_hover_text("show or hide the numbers at S (F7 or ])")
                .clicked()
            {
                self.toggle_computation();
            }
            let ctx = ui.ctx().clone();
            if ui
                .selectable_label(self.look.presenter, "Presenter")
                .on_hover_text("F5: the picture large, the numbers at S beside it")
                .clicked()
            {
                self.toggle_presenter(&ctx);
            }
            ui.separator();
            if ui
                .add_enabled(self.doc.history.can_undo(), egui::Button::new("Undo"))
                .on_hover_text("Ctrl+Z")
                .clicked()
            {
                self.command(Command::Undo);
            }
            if ui
                .add_enabled(self.doc.history.can_redo(), egui::Button::new("Redo"))
                .on_hover_text("Ctrl+Shift+Z")
                .clicked()
            {
                self.command(Command::Redo);
            }
            if ui
                .button("Help")
                .on_hover_text("F1: the keyboard shortcuts")
                .clicked()
            {
                self.look.help = !self.look.help;
            }
        });
        if let Some(e) = self.doc.error.clone() {
            ui.horizontal(|ui| {
                ui.colored_label(egui::Color32::from_rgb(230, 90, 70), "Error:");
                ui.monospace(&e);
                if ui.button("Dismiss").clicked() {
                    self.doc.error = None;
                }
            });
            ui.label("The current scene is kept.");
        }
        for w in &self.doc.warnings {
            ui.colored_label(egui::Color32::from_rgb(230, 180, 60), w);
        }
    }

    /// The File menu: dialogs, and a typed path for Open, Save and Export.
    fn file_menu(&mut self, ui: &mut egui::Ui) {
        let current = self.doc.scene_path.clone();
        for (label, purpose) in [
            ("Open…", files::Purpose::Open),
            ("Save…", files::Purpose::Save),
            ("Export…", files::Purpose::Export),
            (
                "Export with computation…",
                files::Purpose::ExportWithComputation,
            ),
        ] {
            if ui.button(label).clicked() {
                self.windows.file_dialog =
                    Some(files::FileDialog::new(purpose, current.as_deref()));
                ui.close();
            }
        }
        ui.separator();
        ui.horizontal(|ui| {
            ui.label("Path:");
            ui.add(
                egui::TextEdit::singleline(&mut self.path_input)
                    .hint_text("path/to/scene.toml")
                    .desired_width(220.0),
            )
            .on_hover_text("A scene file path for Open, Save and Export (you can also drop a .toml file on the window)");
        });
        let path = PathBuf::from(self.path_input.trim());
        let has_path = !self.path_input.trim().is_empty();
        ui.horizontal(|ui| {
            if ui
                .add_enabled(has_path, egui::Button::new("Open"))
                .clicked()
            {
                self.open_path(&path);
            }
            if ui
                .add_enabled(has_path, egui::Button::new("Save scene"))
                .clicked()
            {
                self.save_to(&path);
            }
            egui::ComboBox::from_label("PNG size")
                .selected_text(
                    ExportSize::ALL
                        .iter()
                        .find(|(s, _)| *s == self.export_size)
                        .map_or("as on screen", |(_, n)| n),
                )
                .show_ui(ui, |ui| {
                    for (s, name) in ExportSize::ALL {
                        ui.selectable_value(&mut self.export_size, s, name);
                    }
                });
            if ui
                .add_enabled(has_path, egui::Button::new("Export PNG"))
                .on_hover_text("The viewport image with the vectors, as PNG (use a .png path)")
                .clicked()
            {
                let p = files::png_path(path);
                self.export_png(&p);
            }
        });
    }

    /// The left panel: the controls, the lesson or the quiz.
    fn left_panel(&mut self, ui: &mut egui::Ui) {
        match self.mode {
            Mode::Explore if self.windows.compare.is_some() => {
                ui.horizontal(|ui| {
                    ui.label("Compare: edit");
                    ui.selectable_value(&mut self.windows.edit_b, false, "A (left)");
                    ui.selectable_value(&mut self.windows.edit_b, true, "B (right)");
                });
                let b = self.windows.edit_b;
                self.edit_controls(ui, b);
            }
            Mode::Explore => self.edit_controls(ui, false),
            Mode::Lesson => {
                lesson_panel::ui(self, ui);
                ui.separator();
                // A prediction comes before the controls.
                let locked = self.awaits_prediction();
                ui.add_enabled_ui(!locked, |ui| self.edit_controls(ui, false));
            }
            Mode::Quiz => quiz_panel::ui(self, ui),
            Mode::Worksheet => worksheet_panel::ui(self, ui),
        }
    }

    /// Collapses or restores the left panel (in the current mode's layout).
    pub fn toggle_controls(&mut self) {
        let (left, _) = self
            .look
            .panels
            .switches(self.look.presenter, self.mode == Mode::Explore);
        *left = !*left;
    }

    /// Collapses or restores the computation (or presenter numbers) panel.
    pub fn toggle_computation(&mut self) {
        let (_, right) = self
            .look
            .panels
            .switches(self.look.presenter, self.mode == Mode::Explore);
        *right = !*right;
    }

    /// Whether the left and the computation panel are open now.
    #[must_use]
    pub fn panels_open(&self) -> (bool, bool) {
        self.look
            .panels
            .open(self.look.presenter, self.mode == Mode::Explore)
    }

    fn status_bar(&mut self, ui: &mut egui::Ui) {
        // A notice is news: it fades after a while instead of describing a
        // state long gone.
        if self.notice != self.notice_seen.0 {
            self.notice_seen = (self.notice.clone(), std::time::Instant::now());
        } else if !self.notice.is_empty() && self.notice_seen.1.elapsed().as_secs_f32() > 8.0 {
            self.notice.clear();
            self.notice_seen.0.clear();
        }
        ui.horizontal(|ui| {
            match &self.render.frame {
                Some(f) => {
                    let r = &f.stats.rays;
                    let recast = r.primary + r.shadow + r.reflection + r.refraction > 0;
                    let rays = if recast {
                        format!(
                            "rays: {} primary, {} shadow, {} reflection, {} refraction",
                            f.stats.rays.primary,
                            f.stats.rays.shadow,
                            f.stats.rays.reflection,
                            f.stats.rays.refraction
                        )
                    } else {
                        "re-shaded from the cached hits: no rays cast".to_string()
                    };
                    ui.label(format!(
                        "{}  |  {}x{} px  |  {} threads  |  {rays}",
                        f.stats.summary(),
                        f.width,
                        f.height,
                        f.stats.threads,
                    ));
                }
                None => {
                    ui.label("rendering…");
                }
            }
            if self.render.worker.busy(self.render.received) {
                ui.spinner();
            }
            if !self.notice.is_empty() {
                ui.separator();
                ui.label(&self.notice);
            }
        });
    }
}

/// The eframe wrapper: persistence and the window.
struct EframeApp {
    app: LightLab,
}

impl eframe::App for EframeApp {
    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        if self.app.frame_log {
            // One line per frame the window draws: when it began, and the
            // CPU time eframe measured for the previous one (the app's
            // `ui`, egui's tessellation and the GL calls, not the wait for
            // the display).
            eprintln!(
                "ui {:.3} s, previous frame {:.1} ms",
                self.app.started.elapsed().as_secs_f64(),
                frame.info().cpu_usage.unwrap_or(0.0) * 1e3
            );
        }
        self.app.ui(ui);
    }

    fn clear_color(&self, visuals: &egui::Visuals) -> [f32; 4] {
        visuals.panel_fill.to_normalized_gamma_f32()
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        eframe::set_value(storage, eframe::APP_KEY, &self.app.persisted());
    }
}

/// Opens the app window with the requested file (or the last scene, or
/// the default scene).
pub fn run(req: crate::launch::OpenRequest) -> ExitCode {
    let path = req.file.clone();
    // A PNG exported by Light Lab carries its scene.
    let png_scene = match &path {
        Some(p) if io::png_scene::is_png(p) => match io::png_scene::read(p) {
            Ok(Some(t)) => match io::parse_scene(&t, &p.display().to_string()) {
                Ok(l) => Some(l.scene),
                Err(e) => {
                    eprintln!("{e}");
                    return ExitCode::from(1);
                }
            },
            Ok(None) => {
                eprintln!(
                    "{}: this PNG carries no scene (only images exported by Light Lab do)",
                    p.display()
                );
                return ExitCode::from(1);
            }
            Err(e) => {
                eprintln!("lightlab: {e}");
                return ExitCode::from(1);
            }
        },
        _ => None,
    };
    // A bad file on the command line is reported before any window opens.
    // It is read once, safely (a directory, a device or a pipe is refused).
    let lesson_text = match &path {
        Some(p) if png_scene.is_none() => {
            match io::read::read_text(p, io::read::MAX_SCENE_BYTES, "scene or lesson file") {
                Ok(t) => t,
                Err(e) => {
                    eprintln!("{}", io::LoadError::from(e));
                    return ExitCode::from(1);
                }
            }
        }
        _ => String::new(),
    };
    let lesson = match &path {
        Some(p) if io::lesson::is_lesson(&lesson_text) => {
            match io::lesson::parse_lesson_file(&lesson_text, p) {
                Ok(l) => Some(l),
                Err(e) => {
                    eprintln!("{e}");
                    return ExitCode::from(1);
                }
            }
        }
        _ => None,
    };
    let initial = match &path {
        Some(_) if png_scene.is_some() => png_scene,
        Some(_) if lesson.is_some() => None,
        Some(p) => match io::parse_scene(&lesson_text, &p.display().to_string()) {
            Ok(l) => {
                for w in &l.warnings {
                    eprintln!("{w}");
                }
                Some(l.scene)
            }
            Err(e) => {
                eprintln!("{e}");
                return ExitCode::from(1);
            }
        },
        None => None,
    };
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("Light Lab")
            .with_app_id("lightlab")
            .with_inner_size([1400.0, 860.0])
            .with_drag_and_drop(true),
        // Dithering adds noise to every pixel the GL draws, to hide banding
        // in gradients; the UI has none, the viewport image is already in
        // display codes, and under a software GL the noise costs time.
        dithering: false,
        ..Default::default()
    };
    let result = eframe::run_native(
        "Light Lab",
        options,
        Box::new(move |cc| {
            let saved: Option<Persisted> = cc
                .storage
                .and_then(|s| eframe::get_value(s, eframe::APP_KEY));
            let (scene, scene_path) = match (initial, &saved) {
                (Some(s), _) => (s, path.clone()),
                (None, _) if lesson.is_some() => (LightLab::default_scene(), None),
                (
                    None,
                    Some(Persisted {
                        scene_toml: Some(t),
                        scene_path,
                        ..
                    }),
                ) => match io::parse_scene(t, "saved state") {
                    Ok(l) => (l.scene, scene_path.clone()),
                    Err(_) => (LightLab::default_scene(), None),
                },
                _ => (LightLab::default_scene(), None),
            };
            let mut app = LightLab::new(scene, &cc.egui_ctx);
            if let Some(s) = &saved {
                app.teaching.student = if s.student.is_empty() {
                    "student".into()
                } else {
                    s.student.clone()
                };
                app.teaching.progress = s.progress.clone();
                app.look.theme = s.theme;
                if s.ui_scale.is_finite() && s.ui_scale > 0.0 {
                    app.look.ui_scale = s.ui_scale.clamp(0.75, 2.0);
                }
                app.look.panels = s.panels;
            }
            if req.presenter {
                app.toggle_presenter(&cc.egui_ctx);
            }
            if let Some(l) = lesson.clone() {
                app.add_lesson(l);
            }
            app.screenshot = req.screenshot.clone();
            app.pending_probe = req.probe;
            app.doc.scene_path = scene_path.clone();
            app.path_input = scene_path
                .map(|p| p.display().to_string())
                .or_else(|| saved.map(|s| s.path_input))
                .unwrap_or_default();
            Ok(Box::new(EframeApp { app }))
        }),
    );
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("lightlab: cannot open the window: {e}");
            eprintln!(
                "  hint: the app needs a display (X11 or Wayland) with OpenGL; the commands render, probe and check work without one"
            );
            ExitCode::from(1)
        }
    }
}
