//! Worksheet mode: the lecture's computation at a surface point, typed
//! step by step ([`crate::lesson::worksheet`]).
//!
//! The viewport shows the sheet's scene from the eye Q with S marked; the
//! numbers at S, the vectors and the scene's controls stay hidden or
//! locked until the last step is done ([`LightLab::answer_pending`]), and
//! then the overlay draws L, V, N and R at S and the computation panel
//! shows Light Lab's own numbers beside the student's.

use super::{LightLab, Selection};
use crate::lesson::worksheet::{self, EntryError, Outcome, Run, Value};
use egui::{Color32, RichText, Ui};

/// The green of a right answer and the orange of a wrong one (the
/// colour-blind-safe pair the quiz uses).
const RIGHT: Color32 = Color32::from_rgb(0, 158, 115);
const WRONG: Color32 = Color32::from_rgb(230, 159, 0);

/// The worksheet in progress.
pub struct SheetState {
    /// The seed of the next sheet.
    pub seed: u64,
    /// The sheet being worked, if one is started.
    pub run: Option<Run>,
    /// The typed components of a vector step (x, y, z).
    pub xyz: [String; 3],
    /// The typed value of a number step.
    pub number: String,
    /// The feedback on the last entry: right or not, and the words.
    pub feedback: Option<(bool, String)>,
    /// The scene the viewport showed before the sheet took it.
    saved_scene: Option<crate::scene::Scene>,
    /// The seed of the sheet whose scene is in the viewport.
    staged: Option<u64>,
    /// Put the keyboard focus into the next step's first field (after a
    /// step is done, so that a sheet can be worked from the keyboard:
    /// Tab between components, Enter to check).
    focus_next: bool,
}

impl Default for SheetState {
    fn default() -> Self {
        Self {
            seed: 1,
            run: None,
            xyz: Default::default(),
            number: String::new(),
            feedback: None,
            saved_scene: None,
            staged: None,
            focus_next: false,
        }
    }
}

impl SheetState {
    /// Starts the sheet of `self.seed`.
    pub fn start(&mut self) {
        self.run = Some(Run::new(worksheet::generate(self.seed)));
        self.clear_entry();
        self.feedback = None;
    }

    fn clear_entry(&mut self) {
        self.xyz = Default::default();
        self.number.clear();
        self.focus_next = true;
    }

    /// True while a sheet is started and not finished.
    #[must_use]
    pub fn in_progress(&self) -> bool {
        self.run.as_ref().is_some_and(|r| !r.finished())
    }

    /// The typed entry of the current step, read as a value.
    ///
    /// # Errors
    /// The student-facing reason when it is not a value.
    pub fn entry(&self) -> Result<Value, EntryError> {
        let Some(step) = self.run.as_ref().and_then(Run::current) else {
            return Err(EntryError::Finished);
        };
        if step.id.is_vector() {
            // Three fields: a comma in one of them is a decimal comma.
            let text = self
                .xyz
                .iter()
                .map(|c| c.trim().to_string())
                .collect::<Vec<_>>()
                .join("; ");
            if self.xyz.iter().any(|c| c.trim().is_empty()) {
                return Err(EntryError::MissingComponent);
            }
            worksheet::parse_value(true, &text)
        } else {
            worksheet::parse_value(false, &self.number)
        }
    }

    /// Checks the typed entry; a right one moves on to the next step.
    pub fn check(&mut self) {
        let value = match self.entry() {
            Ok(v) => v,
            Err(why) => {
                self.feedback = Some((false, format!("{why}.")));
                return;
            }
        };
        let Some(run) = self.run.as_mut() else {
            return;
        };
        let Some(step) = run.current().cloned() else {
            return;
        };
        if let Some(verdict) = run.submit(value) {
            let right = verdict.is_right();
            self.feedback = Some((right, verdict.message(&step)));
            if right {
                self.clear_entry();
            } else {
                // Back to the entry, to correct it.
                self.focus_next = true;
            }
        }
    }

    /// Shows the current step's correct value and goes on from it.
    pub fn show(&mut self) {
        let Some(run) = self.run.as_mut() else {
            return;
        };
        let Some(step) = run.current().cloned() else {
            return;
        };
        run.show();
        self.feedback = Some((
            false,
            format!(
                "{} = {}: {}. The next steps go on from this value.",
                step.id.symbol(),
                step.answer.text(step.id),
                step.working
            ),
        ));
        self.clear_entry();
    }
}

/// Puts the sheet's scene into the viewport with S selected (the first
/// time), or gives the viewport its scene back when there is no sheet.
fn stage(app: &mut LightLab) {
    let Some((seed, scene, s)) = app
        .teaching
        .sheet
        .run
        .as_ref()
        .map(|r| (r.sheet.seed, r.sheet.scene.clone(), r.sheet.point()))
    else {
        return;
    };
    if app.teaching.sheet.staged == Some(seed) {
        return;
    }
    app.teaching.sheet.staged = Some(seed);
    app.doc.lend(scene, &mut app.teaching.sheet.saved_scene);
    // The camera looks from Q at S: S is the picture's centre.
    app.select(Some(Selection::at_point(0.5, 0.5, s.to_array())));
}

/// Gives the viewport back the scene it had before the sheet (leaving
/// Worksheet mode).
pub fn unstage(app: &mut LightLab) {
    app.teaching.sheet.staged = None;
    if app.doc.give_back(&mut app.teaching.sheet.saved_scene) {
        app.select(None);
    }
}

/// The worksheet panel.
pub fn ui(app: &mut LightLab, ui: &mut Ui) {
    stage(app);
    let st = &mut app.teaching.sheet;
    ui.horizontal_wrapped(|ui| {
        let l = ui.label("Seed");
        ui.add(egui::DragValue::new(&mut st.seed).range(0..=u64::MAX))
            .labelled_by(l.id);
        if ui.button("New sheet").clicked() {
            st.start();
        }
    });
    let Some(run) = st.run.as_ref() else {
        ui.label(
            "The lecture's computation at a surface point S, by hand: given P, Q, S and the \
             surface, compute L, V, N, R, the cosines, the three terms and I, one step at a \
             time. Each value is checked as you enter it. Choose a seed and press New sheet \
             (the same seed gives everyone the same sheet).",
        );
        return;
    };
    ui.strong(format!("Worksheet {}", run.sheet.seed));
    ui.label("Given:");
    for g in &run.sheet.given {
        ui.label(format!("• {g}"));
    }
    ui.separator();
    let total = run.sheet.steps.len();
    let current = run.current().cloned();
    let index = run.index;
    let summary = run.summary();
    // The current step first, its feedback under its buttons, and the
    // steps done below: what the student types into stays where it is
    // when feedback appears.
    match current {
        Some(step) => {
            ui.label(
                RichText::new(format!("Step {} of {total}: {}", index + 1, step.prompt)).strong(),
            );
            let mut enter = false;
            if step.id.is_vector() {
                // One row per component, wide enough for "-0.1234" in a
                // narrow panel.
                for (i, axis) in ["x", "y", "z"].iter().enumerate() {
                    ui.horizontal(|ui| {
                        let l = ui.label(format!("{} {axis}", step.id.symbol()));
                        let r = ui
                            .add(egui::TextEdit::singleline(&mut st.xyz[i]).desired_width(96.0))
                            .labelled_by(l.id);
                        if i == 0 && std::mem::take(&mut st.focus_next) {
                            r.request_focus();
                        }
                        enter |= r.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
                    });
                }
            }
            ui.horizontal_wrapped(|ui| {
                if !step.id.is_vector() {
                    let l = ui.label(format!("{} =", step.id.symbol()));
                    let r = ui
                        .add(egui::TextEdit::singleline(&mut st.number).desired_width(96.0))
                        .labelled_by(l.id);
                    if std::mem::take(&mut st.focus_next) {
                        r.request_focus();
                    }
                    enter |= r.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
                }
            });
            ui.horizontal_wrapped(|ui| {
                if ui.button("Check").clicked() || enter {
                    st.check();
                }
                let tried = st
                    .run
                    .as_ref()
                    .and_then(|r| r.records.get(r.index))
                    .is_some_and(|r| r.tries > 0);
                if ui
                    .add_enabled(tried, egui::Button::new("Show the correct value"))
                    .on_disabled_hover_text("try once first")
                    .clicked()
                {
                    st.show();
                }
            });
            ui.label(
                RichText::new(
                    "4 decimals; accepted within 1 % (at least 0.002; the byte within 1).",
                )
                .small(),
            );
        }
        None => {
            ui.strong(format!("Done: {summary}."));
            ui.label(
                "The picture now shows L, V, N and R at S, and the panel on the right Light \
                 Lab's own numbers: compare them with yours.",
            );
        }
    }
    if let Some((right, text)) = &st.feedback {
        ui.colored_label(if *right { RIGHT } else { WRONG }, text);
    }
    let Some(run) = st.run.as_ref() else {
        return;
    };
    if run.index > 0 {
        ui.separator();
        // The steps done so far, with how each ended.
        for (step, record) in run.sheet.steps.iter().zip(&run.records).take(run.index) {
            let (text, colour) = match record.outcome {
                Outcome::RightFirst => ("right".to_string(), RIGHT),
                Outcome::RightLater => (format!("right at try {}", record.tries), RIGHT),
                Outcome::Shown => ("shown".to_string(), WRONG),
                Outcome::Open => (String::new(), RIGHT),
            };
            ui.horizontal_wrapped(|ui| {
                ui.label(format!(
                    "{} = {}",
                    step.id.symbol(),
                    step.answer.text(step.id)
                ));
                ui.colored_label(colour, text);
            });
        }
    }
}
