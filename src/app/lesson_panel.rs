//! The lesson player: progress, the step's text, its task with a check and
//! hints, and navigation (buttons, and PageDown/PageUp or the arrow keys
//! for a lecturer's clicker).

use super::{LightLab, Selection, markdown};
use crate::lesson::{Lesson, Progress, Verdict};
use egui::{Key, Ui};

/// The lesson player's state.
#[derive(Default)]
pub struct LessonPlayer {
    /// The available lessons (built in, plus any opened from disk).
    pub lessons: Vec<Lesson>,
    /// Which lesson is open.
    pub current: Option<usize>,
    /// The last check of the current step.
    pub verdict: Option<Verdict>,
    /// What the student is typing as the step's prediction.
    pub guess: String,
    /// Why the last committed guess was not read as a number.
    pub guess_error: Option<String>,
    /// The committed prediction, compared with the tool's value.
    pub prediction: Option<crate::lesson::PredictionCheck>,
}

impl LessonPlayer {
    /// The open lesson.
    #[must_use]
    pub fn lesson(&self) -> Option<&Lesson> {
        self.current.and_then(|i| self.lessons.get(i))
    }
}

/// The progress key for a student and a lesson.
#[must_use]
pub fn key(student: &str, lesson: &Lesson) -> String {
    format!("{}/{}", student.trim(), lesson.id)
}

impl LightLab {
    /// The current student's progress in the open lesson.
    #[must_use]
    pub fn progress(&self) -> Progress {
        self.teaching
            .player
            .lesson()
            .and_then(|l| {
                self.teaching
                    .progress
                    .get(&key(&self.teaching.student, l))
                    .cloned()
            })
            .unwrap_or_default()
    }

    fn set_progress(&mut self, p: Progress) {
        if let Some(l) = self.teaching.player.lesson() {
            let k = key(&self.teaching.student, l);
            self.teaching.progress.insert(k, p);
        }
    }

    /// Opens lesson `i` at the student's saved step.
    pub fn open_lesson(&mut self, i: usize) {
        if i >= self.teaching.player.lessons.len() {
            return;
        }
        self.teaching.player.current = Some(i);
        let step = self.progress().step;
        self.go_to_step(step);
    }

    /// Adds a lesson (from a file) and opens it.
    pub fn add_lesson(&mut self, lesson: Lesson) {
        let i = match self
            .teaching
            .player
            .lessons
            .iter()
            .position(|l| l.id == lesson.id)
        {
            Some(i) => {
                self.teaching.player.lessons[i] = lesson;
                i
            }
            None => {
                self.teaching.player.lessons.push(lesson);
                self.teaching.player.lessons.len() - 1
            }
        };
        self.mode = super::Mode::Lesson;
        self.open_lesson(i);
    }

    /// Shows step `s` of the open lesson: its scene, probe point and controls.
    pub fn go_to_step(&mut self, s: usize) {
        let Some(lesson) = self.teaching.player.lesson().cloned() else {
            return;
        };
        let mut p = self.progress();
        p.go(s, &lesson);
        let Some(step) = lesson.steps.get(p.step) else {
            return;
        };
        self.doc.scene = step.scene.clone();
        self.doc.history.reset();
        self.doc.home_camera = step.scene.camera;
        self.inspect.material = 0;
        self.teaching.gate = step.controls.clone();
        self.teaching.player.verdict = None;
        self.teaching.player.guess.clear();
        self.teaching.player.guess_error = None;
        self.teaching.player.prediction = None;
        self.set_progress(p);
        self.select_step_point(step);
    }

    /// The current lesson step, if a lesson is open.
    #[must_use]
    pub fn current_step(&self) -> Option<&crate::lesson::Step> {
        let lesson = self.teaching.player.lesson()?;
        lesson.steps.get(self.progress().step)
    }

    /// True while the current step asks for a prediction that has not been
    /// committed: the numbers at S, the vectors and the controls wait.
    #[must_use]
    pub fn awaits_prediction(&self) -> bool {
        self.mode == super::Mode::Lesson
            && self.teaching.player.prediction.is_none()
            && self
                .current_step()
                .and_then(|s| s.task.as_ref())
                .is_some_and(|t| t.predict.is_some())
    }

    /// True while an answer is awaited that the numbers at S, the vectors
    /// or the lobe plot's S would give away: a quiz's predict question or
    /// a lesson step's prediction.
    #[must_use]
    pub fn answer_pending(&self) -> bool {
        (self.mode == super::Mode::Quiz && self.teaching.quiz.awaits_point())
            || self.awaits_prediction()
            || self.sheet_pending()
    }

    /// True while a worksheet is on screen and not finished: its answers
    /// are the numbers at S.
    #[must_use]
    pub fn sheet_pending(&self) -> bool {
        self.mode == super::Mode::Worksheet && self.teaching.sheet.in_progress()
    }

    /// True while S and the lights must stay where they are (clicks and
    /// drags that would move them are ignored, and so are the scene's
    /// keys): a lesson's prediction or a worksheet waits for its answers.
    #[must_use]
    pub fn input_locked(&self) -> bool {
        self.awaits_prediction() || self.sheet_pending()
    }

    /// Commits the typed prediction (a number; a comma is read as the
    /// decimal point) and compares it with the tool's value.
    pub fn commit_prediction(&mut self) {
        let text = self.teaching.player.guess.trim().replace(',', ".");
        let Ok(guess) = text.parse::<f64>() else {
            self.teaching.player.guess_error = Some(format!(
                "'{}' is not a number: type your prediction, e.g. 0.42",
                self.teaching.player.guess.trim()
            ));
            return;
        };
        if !guess.is_finite() {
            self.teaching.player.guess_error = Some("type a finite number".into());
            return;
        }
        let size = self.probe_size();
        let Some(step) = self.current_step().cloned() else {
            return;
        };
        match step.check_prediction(guess, size) {
            Ok(c) => {
                self.teaching.player.prediction = Some(c);
                self.teaching.player.guess_error = None;
                // (The vectors at S are drawn again as soon as no answer
                // is pending: see `receive_frame`.)
            }
            Err(e) => self.teaching.player.guess_error = Some(e.to_string()),
        }
    }

    /// Checks the current step's task and records the result.
    pub fn check_step(&mut self) {
        let Some(lesson) = self.teaching.player.lesson() else {
            return;
        };
        let mut p = self.progress();
        let Some(step) = lesson.steps.get(p.step) else {
            return;
        };
        let step = step.clone();
        // Graded where the viewport shows the step's S, and S shown again
        // if the student had clicked elsewhere: the panel's numbers are the
        // graded ones.
        self.select_step_point(&step);
        let size = self.probe_size();
        let verdict = match step.check_in(&self.doc.scene, size) {
            Ok(v) => v,
            Err(e) => Verdict {
                done: false,
                report: vec![e.to_string()],
            },
        };
        p.record(&verdict);
        self.teaching.player.verdict = Some(verdict);
        self.set_progress(p);
    }

    /// Selects the step's surface point S (fixed in 3-D by the step's own
    /// scene), or clears the selection when the step has none.
    fn select_step_point(&mut self, step: &crate::lesson::Step) {
        let sel = step.probe.map(
            |[u, v]| match crate::lesson::anchor_of(&step.scene, [u, v]) {
                Some(p) => Selection::at_point(u, v, p.to_array()),
                None => Selection::at(u, v),
            },
        );
        self.select(sel);
    }

    /// Applies the worked solution of the current step ("show me").
    pub fn show_solution(&mut self) {
        let Some(lesson) = self.teaching.player.lesson() else {
            return;
        };
        let p = self.progress();
        if let Some(step) = lesson.steps.get(p.step)
            && let Ok(s) = step.solved()
        {
            self.doc.scene = s;
            // The last check's "Not yet" no longer describes the scene.
            self.teaching.player.verdict = None;
        }
    }

    /// PageDown / PageUp (and the arrow keys when no text field has focus).
    pub fn lesson_keys(&mut self, ctx: &egui::Context) {
        if self.teaching.player.lesson().is_none() || self.mode != super::Mode::Lesson {
            return;
        }
        let typing = ctx.memory(|m| m.focused().is_some());
        let (next, prev) = ctx.input(|i| {
            let arrows = !typing;
            (
                i.key_pressed(Key::PageDown) || (arrows && i.key_pressed(Key::ArrowRight)),
                i.key_pressed(Key::PageUp) || (arrows && i.key_pressed(Key::ArrowLeft)),
            )
        });
        let step = self.progress().step;
        if next {
            self.go_to_step(step + 1);
        } else if prev {
            self.go_to_step(step.saturating_sub(1));
        }
    }
}

/// The lesson panel.
pub fn ui(app: &mut LightLab, ui: &mut Ui) {
    ui.horizontal_wrapped(|ui| {
        ui.label("Student:");
        ui.add(egui::TextEdit::singleline(&mut app.teaching.student).desired_width(120.0))
            .on_hover_text("Progress is saved per student name");
    });
    let names: Vec<String> = app
        .teaching
        .player
        .lessons
        .iter()
        .map(|l| l.title.clone())
        .collect();
    let current = app.teaching.player.current;
    let label = ui.label("Lesson:");
    egui::ComboBox::from_id_salt("lesson-choice")
        .selected_text(
            current
                .and_then(|i| names.get(i).cloned())
                .unwrap_or_else(|| "choose a lesson".into()),
        )
        .width((ui.available_width() - 30.0).max(100.0))
        .truncate()
        .show_ui(ui, |ui| {
            for (i, n) in names.iter().enumerate() {
                if ui.selectable_label(current == Some(i), n).clicked() {
                    app.open_lesson(i);
                }
            }
        })
        .response
        .labelled_by(label.id);
    let Some(lesson) = app.teaching.player.lesson().cloned() else {
        ui.label("Choose a lesson above, or open a lesson file (lightlab open lessons/02-ambient-light.toml).");
        return;
    };
    let p = app.progress();
    let n = lesson.steps.len();
    ui.horizontal_wrapped(|ui| {
        if ui
            .add_enabled(p.step > 0, egui::Button::new("Previous"))
            .on_hover_text("PageUp or Left arrow")
            .clicked()
        {
            app.go_to_step(p.step.saturating_sub(1));
        }
        ui.label(format!("Step {} of {n}", p.step + 1));
        if ui
            .add_enabled(p.step + 1 < n, egui::Button::new("Next"))
            .on_hover_text("PageDown or Right arrow")
            .clicked()
        {
            app.go_to_step(p.step + 1);
        }
        if ui.button("Restart").clicked() {
            app.set_progress(Progress::default());
            app.go_to_step(0);
        }
    });
    ui.add(
        egui::ProgressBar::new((p.step + 1) as f32 / n.max(1) as f32).text(format!(
            "{} of {} tasks done",
            p.done.len(),
            lesson.steps.iter().filter(|s| s.task.is_some()).count()
        )),
    );
    let Some(step) = lesson.steps.get(p.step) else {
        return;
    };
    ui.separator();
    ui.heading(&step.title);
    markdown::show(ui, &step.text, app.look.ui_scale.max(1.0));
    if let Some(task) = &step.task {
        ui.separator();
        let done = p.done.contains(&p.step);
        let waiting = app.awaits_prediction();
        if let Some(pr) = &task.predict {
            ui.label(egui::RichText::new(format!("Think first: {}", pr.question)).strong());
            if waiting {
                ui.label("The numbers at S and the controls wait until you commit a number.");
                ui.horizontal_wrapped(|ui| {
                    let label = ui.label("My prediction:");
                    let edit = ui
                        .add(
                            egui::TextEdit::singleline(&mut app.teaching.player.guess)
                                .desired_width(90.0),
                        )
                        .labelled_by(label.id);
                    let enter = edit.lost_focus() && ui.input(|i| i.key_pressed(Key::Enter));
                    if ui.button("Commit").clicked() || enter {
                        app.commit_prediction();
                    }
                });
                if let Some(e) = &app.teaching.player.guess_error {
                    ui.colored_label(egui::Color32::from_rgb(230, 159, 0), e);
                }
            } else if let Some(c) = &app.teaching.player.prediction {
                let colour = if c.right() {
                    egui::Color32::from_rgb(0, 158, 115)
                } else {
                    egui::Color32::from_rgb(230, 159, 0)
                };
                ui.colored_label(colour, c.said());
            }
        }
        ui.label(egui::RichText::new(format!("Task: {}", task.goal)).strong());
        ui.add_enabled_ui(!waiting, |ui| {
            ui.horizontal_wrapped(|ui| {
                if ui.button("Check my answer").clicked() {
                    app.check_step();
                }
                if ui
                    .button("Show me")
                    .on_hover_text("Apply a worked solution")
                    .clicked()
                {
                    app.show_solution();
                }
            });
        });
        if done {
            ui.colored_label(egui::Color32::from_rgb(0, 158, 115), "Task done.");
        }
        if let Some(v) = &app.teaching.player.verdict {
            if v.done {
                ui.colored_label(
                    egui::Color32::from_rgb(0, 158, 115),
                    "Well done: every condition holds.",
                );
            } else {
                ui.colored_label(egui::Color32::from_rgb(230, 159, 0), "Not yet:");
            }
            for line in &v.report {
                ui.monospace(line);
            }
        }
        for (i, h) in p.hints(step).iter().enumerate() {
            ui.label(format!("Hint {}: {h}", i + 1));
        }
    }
}
