//! For the lecture hall: presenter mode, themes, keyboard shortcuts and
//! their help overlay, the A/B compare view, and the one-frame screenshot.

use super::{LightLab, Mode};
use crate::scene::Model;
use egui::{Key, Ui};

/// How the window looks (saved between runs, except presenter mode and
/// the help overlay): the colour theme, the text size, presenter mode and
/// which side panels are open.
#[derive(Clone, Debug)]
pub struct Look {
    /// The colour theme.
    pub theme: Theme,
    /// Text size factor (presenter mode raises it).
    pub ui_scale: f32,
    /// Presenter mode: full screen, large, high contrast.
    pub presenter: bool,
    /// Which side panels are open (saved).
    pub panels: super::layout::PanelPrefs,
    /// The theme and text size to go back to when presenter mode ends.
    pub(super) saved_look: Option<(Theme, f32)>,
    /// The keyboard help overlay is open.
    pub help: bool,
}

impl Default for Look {
    fn default() -> Self {
        Self {
            theme: Theme::Dark,
            ui_scale: 1.0,
            presenter: false,
            panels: super::layout::PanelPrefs::default(),
            saved_look: None,
            help: false,
        }
    }
}

/// The colour theme.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Theme {
    /// Dark background (the default).
    #[default]
    Dark,
    /// Light background.
    Light,
    /// Black and white with thick outlines, for projectors.
    HighContrast,
}

/// A keyboard shortcut: the key, what it does, and (for the tests and the
/// help overlay) its name.
pub struct Shortcut {
    /// The key.
    pub key: Key,
    /// The key as shown in the help overlay.
    pub keys: &'static str,
    /// What it does.
    pub does: &'static str,
}

/// Every shortcut (Ctrl+Z / Ctrl+Shift+Z undo and redo are handled with the
/// other edit commands). Slider values are nudged with the arrow keys once
/// a slider has keyboard focus (Tab moves the focus).
pub const SHORTCUTS: &[Shortcut] = &[
    Shortcut {
        key: Key::Num1,
        keys: "1",
        does: "switch the ambient term on/off",
    },
    Shortcut {
        key: Key::Num2,
        keys: "2",
        does: "switch the diffuse term on/off",
    },
    Shortcut {
        key: Key::Num3,
        keys: "3",
        does: "switch the specular term on/off",
    },
    Shortcut {
        key: Key::B,
        keys: "B",
        does: "toggle Phong / Blinn-Phong",
    },
    Shortcut {
        key: Key::L,
        keys: "L",
        does: "cycle the light shown in the plane-of-incidence diagram",
    },
    Shortcut {
        key: Key::S,
        keys: "S",
        does: "switch shadows on/off",
    },
    Shortcut {
        key: Key::C,
        keys: "C",
        does: "open or close the A/B compare view",
    },
    Shortcut {
        key: Key::R,
        keys: "R or Home",
        does: "reset the camera",
    },
    Shortcut {
        key: Key::F5,
        keys: "F5",
        does: "presenter mode (the picture large, the numbers at S beside it, high contrast)",
    },
    Shortcut {
        key: Key::F6,
        keys: "F6 or [",
        does: "show or hide the left panel (controls, lesson or quiz)",
    },
    Shortcut {
        key: Key::F7,
        keys: "F7 or ]",
        does: "show or hide the computation at S (the numbers, in presenter mode)",
    },
    Shortcut {
        key: Key::F1,
        keys: "F1 or ?",
        does: "show this help",
    },
    Shortcut {
        key: Key::PageDown,
        keys: "PageDown / Right",
        does: "next lesson step",
    },
    Shortcut {
        key: Key::PageUp,
        keys: "PageUp / Left",
        does: "previous lesson step",
    },
];

/// The UI scale presenter mode uses at least.
pub const PRESENTER_SCALE: f32 = 1.25;

impl LightLab {
    /// Applies the theme and the UI scale to the context.
    pub fn apply_look(&self, ctx: &egui::Context) {
        let visuals = match self.look.theme {
            Theme::Dark => egui::Visuals::dark(),
            Theme::Light => egui::Visuals::light(),
            Theme::HighContrast => {
                let mut v = egui::Visuals::dark();
                v.panel_fill = egui::Color32::BLACK;
                v.window_fill = egui::Color32::BLACK;
                v.extreme_bg_color = egui::Color32::BLACK;
                v.override_text_color = Some(egui::Color32::WHITE);
                for w in [
                    &mut v.widgets.noninteractive,
                    &mut v.widgets.inactive,
                    &mut v.widgets.hovered,
                    &mut v.widgets.active,
                ] {
                    w.fg_stroke = egui::Stroke::new(2.0, egui::Color32::WHITE);
                    w.bg_stroke = egui::Stroke::new(1.5, egui::Color32::WHITE);
                }
                v.selection.bg_fill = egui::Color32::from_rgb(0, 90, 160);
                v
            }
        };
        if ctx.global_style().visuals != visuals {
            ctx.set_visuals(visuals);
        }
        let scale = self.look.ui_scale.clamp(0.75, 2.0);
        if (ctx.zoom_factor() - scale).abs() > 1e-3 {
            ctx.set_zoom_factor(scale);
        }
    }

    /// Switches presenter mode on or off.
    pub fn toggle_presenter(&mut self, ctx: &egui::Context) {
        self.look.presenter = !self.look.presenter;
        if self.look.presenter {
            self.look.saved_look = Some((self.look.theme, self.look.ui_scale));
            self.look.theme = Theme::HighContrast;
            // Large enough for the back row, small enough that the picture
            // keeps most of a 1280 x 800 projector (`layout::plan`).
            self.look.ui_scale = self.look.ui_scale.max(PRESENTER_SCALE);
        } else if let Some((t, s)) = self.look.saved_look.take() {
            self.look.theme = t;
            self.look.ui_scale = s;
        }
        ctx.send_viewport_cmd(egui::ViewportCommand::Fullscreen(self.look.presenter));
        self.render.overlay_dirty = true;
    }

    /// The classroom shortcuts (not while typing in a text field). C only
    /// *requests* the compare toggle: the caller applies it once A and B are
    /// in their places.
    pub fn classroom_keys(&mut self, ctx: &egui::Context) {
        if ctx.egui_wants_keyboard_input() {
            return;
        }
        let pressed = |k: Key| ctx.input(|i| i.key_pressed(k) && i.modifiers.is_none());
        if pressed(Key::F5) {
            self.toggle_presenter(ctx);
        }
        if pressed(Key::F1)
            || ctx.input(|i| {
                i.events
                    .iter()
                    .any(|e| matches!(e, egui::Event::Text(t) if t == "?"))
            })
        {
            self.look.help = !self.look.help;
        }
        if pressed(Key::Escape) {
            self.look.help = false;
        }
        if pressed(Key::F6) || pressed(Key::OpenBracket) {
            self.toggle_controls();
        }
        if pressed(Key::F7) || pressed(Key::CloseBracket) {
            self.toggle_computation();
        }
        // In a quiz, while a lesson step waits for a prediction and while
        // a worksheet is worked, the scene's keys are off (the controls are
        // locked or hidden then too).
        if self.mode == Mode::Quiz || self.input_locked() {
            return;
        }
        let locked =
            |app: &LightLab, c: &str| app.teaching.gate.locks(c) || !app.teaching.gate.shows(c);
        let (terms, model, effects) = (
            self.teaching.gate.locks("terms"),
            locked(self, "model"),
            locked(self, "effects"),
        );
        // The scene keys act on the side being edited (B, with the
        // compare view on B).
        let scene = self.edited_scene();
        let t = &mut scene.render.terms;
        if pressed(Key::Num1) && !terms {
            t.ambient = !t.ambient;
        }
        if pressed(Key::Num2) && !terms {
            t.diffuse = !t.diffuse;
        }
        if pressed(Key::Num3) && !terms {
            t.specular = !t.specular;
        }
        if pressed(Key::B) && !model {
            scene.render.model = match scene.render.model {
                Model::Phong => Model::Blinn,
                Model::Blinn => Model::Phong,
            };
        }
        if pressed(Key::S) && !effects {
            scene.effects.shadows = !scene.effects.shadows;
        }
        if pressed(Key::L) {
            let n = self.inspect.probe.as_ref().map_or(0, |p| p.lights.len());
            self.inspect.diagram_light = if n == 0 {
                0
            } else {
                (self.inspect.diagram_light + 1) % n
            };
        }
        if (pressed(Key::R) || pressed(Key::Home)) && !self.teaching.gate.locks("camera") {
            self.doc.scene.camera = self.doc.home_camera;
        }
        if pressed(Key::C) {
            self.windows.compare_toggle_requested = true;
        }
    }

    /// Opens the A/B compare view (B starts as a copy of A) or closes it.
    pub fn toggle_compare(&mut self) {
        self.windows.compare = match self.windows.compare.take() {
            Some(_) => None,
            None => Some(super::compare::Compare::new(
                self.doc.scene.clone(),
                self.new_worker(),
            )),
        };
        self.windows.edit_b = false;
    }
}

/// The help overlay.
pub fn help_window(app: &mut LightLab, ctx: &egui::Context) {
    let mut open = app.look.help;
    egui::Window::new("Keyboard shortcuts")
        .open(&mut open)
        .collapsible(false)
        .resizable(false)
        .anchor(egui::Align2::CENTER_CENTER, egui::Vec2::ZERO)
        .show(ctx, |ui| {
            egui::Grid::new("shortcuts").striped(true).show(ui, |ui| {
                for s in SHORTCUTS {
                    ui.strong(s.keys);
                    ui.label(s.does);
                    ui.end_row();
                }
                ui.strong("Ctrl+Z / Ctrl+Shift+Z");
                ui.label("undo / redo");
                ui.end_row();
                ui.strong("Tab, then arrows");
                ui.label("focus a slider, then nudge its value");
                ui.end_row();
            });
        });
    app.look.help = open;
}

/// Theme, UI scale, the compare view and the accuracy window (the View
/// menu).
pub fn look_controls(app: &mut LightLab, ui: &mut Ui) {
    egui::ComboBox::from_label("Theme")
        .selected_text(match app.look.theme {
            Theme::Dark => "dark",
            Theme::Light => "light",
            Theme::HighContrast => "high contrast",
        })
        .show_ui(ui, |ui| {
            ui.selectable_value(&mut app.look.theme, Theme::Dark, "dark");
            ui.selectable_value(&mut app.look.theme, Theme::Light, "light");
            ui.selectable_value(&mut app.look.theme, Theme::HighContrast, "high contrast");
        });
    ui.add(
        egui::Slider::new(&mut app.look.ui_scale, 0.75..=2.0)
            .text("UI scale")
            .step_by(0.05),
    );
    if ui
        .selectable_label(app.windows.compare.is_some(), "Compare A/B (C)")
        .clicked()
    {
        app.command(super::Command::ToggleCompare);
    }
    if ui
        .selectable_label(app.windows.accuracy.open, "Accuracy vs time")
        .clicked()
    {
        app.windows.accuracy.open = !app.windows.accuracy.open;
    }
}
