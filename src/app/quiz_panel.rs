//! Quiz mode: seeded questions on light types and the Phong model, graded
//! on the spot, with the worked solution after each answer, a score at the
//! end and a CSV of the answers.

use super::LightLab;
use crate::lesson::quiz::{self, Question, Response};
use egui::Ui;

/// The quiz in progress.
pub struct QuizState {
    /// The seed (the same seed gives the whole class the same quiz).
    pub seed: u64,
    /// Number of questions.
    pub count: usize,
    /// The questions.
    pub questions: Vec<Question>,
    /// The current question.
    pub index: usize,
    /// One response per question.
    pub responses: Vec<Option<Response>>,
    /// The selected choice of the current question.
    pub choice: Option<usize>,
    /// The typed number of the current question.
    pub number: String,
    /// Whether the current question was answered.
    pub submitted: bool,
    /// Where "Export CSV" writes.
    pub csv_path: String,
    /// The clicked point of a predict question.
    pub point: Option<(f32, f32)>,
    /// The size of the viewport frame it was clicked in.
    pub point_size: (u32, u32),
    /// The question whose scene is in the viewport (predict questions).
    staged: Option<usize>,
    /// The scene the viewport showed before a predict question took it.
    saved_scene: Option<crate::scene::Scene>,
    pictures: Vec<(usize, egui::TextureHandle)>,
}

impl Default for QuizState {
    fn default() -> Self {
        Self {
            seed: 1,
            count: 10,
            questions: Vec::new(),
            index: 0,
            responses: Vec::new(),
            choice: None,
            number: String::new(),
            submitted: false,
            csv_path: "quiz-scores.csv".into(),
            point: None,
            point_size: (1, 1),
            staged: None,
            saved_scene: None,
            pictures: Vec::new(),
        }
    }
}

impl QuizState {
    /// Starts a new quiz from the seed.
    pub fn start(&mut self) {
        // The app adds the predict questions, which need a click.
        let kinds: Vec<quiz::Kind> = quiz::Kind::ALL
            .iter()
            .copied()
            .chain([quiz::Kind::Predict])
            .collect();
        self.questions = quiz::generate(self.seed, self.count.clamp(1, 100), &kinds);
        self.responses = vec![None; self.questions.len()];
        self.index = 0;
        self.reset_answer();
        self.pictures.clear();
    }

    fn reset_answer(&mut self) {
        self.point = None;
        self.choice = None;
        self.number.clear();
        self.submitted = false;
    }

    /// The response typed or chosen so far.
    #[must_use]
    pub fn response(&self) -> Option<Response> {
        let q = self.questions.get(self.index)?;
        if matches!(q.answer, quiz::Answer::Point { .. }) {
            let (width, height) = self.point_size;
            return self.point.map(|(u, v)| Response::Seen {
                u,
                v,
                width,
                height,
            });
        }
        if q.choices.is_empty() {
            self.number
                .trim()
                .replace(',', ".")
                .parse()
                .ok()
                .map(Response::Number)
        } else {
            self.choice.map(Response::Choice)
        }
    }

    /// True while the current question is a predict question that has not
    /// been answered (its numbers at S must stay hidden).
    #[must_use]
    pub fn awaits_point(&self) -> bool {
        !self.submitted
            && self
                .questions
                .get(self.index)
                .is_some_and(|q| q.kind == quiz::Kind::Predict)
    }

    /// Records the current answer.
    pub fn submit(&mut self) {
        if let Some(r) = self.response() {
            if let Some(slot) = self.responses.get_mut(self.index) {
                *slot = Some(r);
            }
            self.submitted = true;
        }
    }

    /// Goes to the next question.
    pub fn next(&mut self) {
        if self.index < self.questions.len() {
            self.index += 1;
            self.reset_answer();
            self.pictures.clear();
        }
    }

    /// Right answers so far.
    #[must_use]
    pub fn score(&self) -> usize {
        self.questions
            .iter()
            .zip(&self.responses)
            .filter(|(q, r)| r.as_ref().is_some_and(|r| q.grade(r).correct))
            .count()
    }
}

/// A predict question shows its scene in the viewport, without the
/// highlight, and takes the clicked point as the answer; other questions
/// give the viewport back.
fn stage_predict(app: &mut LightLab) {
    let current = app
        .teaching
        .quiz
        .questions
        .get(app.teaching.quiz.index)
        .cloned();
    match current {
        Some(question) if question.kind == quiz::Kind::Predict => {
            if app.teaching.quiz.staged != Some(app.teaching.quiz.index) {
                app.teaching.quiz.staged = Some(app.teaching.quiz.index);
                if let Some(p) = question.pictures.first() {
                    let mut s = p.scene.clone();
                    s.render.terms.specular = false;
                    app.doc.lend(s, &mut app.teaching.quiz.saved_scene);
                }
                app.select(None);
            }
            if !app.teaching.quiz.submitted {
                app.teaching.quiz.point = app.inspect.selection.map(|s| (s.u, s.v));
                app.teaching.quiz.point_size =
                    app.frame().map_or(app.viewport_px, |f| (f.width, f.height));
            }
        }
        _ => {
            app.teaching.quiz.staged = None;
            if app.doc.give_back(&mut app.teaching.quiz.saved_scene) {
                app.select(None);
            }
        }
    }
}

/// Reveals a predict question's answer: the highlight, and the probe at its peak.
fn reveal_predict(app: &mut LightLab) {
    let Some(question) = app.teaching.quiz.questions.get(app.teaching.quiz.index) else {
        return;
    };
    if let quiz::Answer::Point { u, v, point, .. } = question.answer {
        app.doc.scene.render.terms.specular = true;
        app.select(Some(super::Selection::at_point(u, v, point)));
    }
}

/// The quiz panel.
pub fn ui(app: &mut LightLab, ui: &mut Ui) {
    stage_predict(app);
    let mut revealed = false;
    let q = &mut app.teaching.quiz;
    ui.horizontal_wrapped(|ui| {
        let l = ui.label("Seed");
        ui.add(egui::DragValue::new(&mut q.seed).range(0..=u64::MAX))
            .labelled_by(l.id);
        let l = ui.label("Questions");
        ui.add(egui::DragValue::new(&mut q.count).range(1..=100))
            .labelled_by(l.id);
        if ui.button("Start quiz").clicked() {
            q.start();
        }
    });
    if q.questions.is_empty() {
        ui.label(
            "Choose a seed and press Start. Everyone with the same seed gets the same questions.",
        );
        return;
    }
    if q.index >= q.questions.len() {
        ui.heading(format!("Score: {} of {}", q.score(), q.questions.len()));
        for (qq, r) in q.questions.iter().zip(&q.responses) {
            let g = r.as_ref().map(|r| qq.grade(r));
            ui.label(format!(
                "{}. {} — {}",
                qq.number,
                qq.kind.name(),
                g.map_or("not answered".into(), |g| g.feedback)
            ));
        }
        ui.horizontal_wrapped(|ui| {
            let l = ui.label("CSV file:");
            ui.add(egui::TextEdit::singleline(&mut q.csv_path).desired_width(180.0))
                .labelled_by(l.id);
            if ui.button("Export CSV").clicked() {
                let csv =
                    quiz::scores_csv(&app.teaching.student, q.seed, &q.questions, &q.responses);
                app.notice = match std::fs::write(q.csv_path.trim(), csv) {
                    Ok(()) => format!("wrote {}", q.csv_path.trim()),
                    Err(e) => format!("cannot write {}: {e}", q.csv_path.trim()),
                };
            }
        });
        return;
    }
    let question = q.questions[q.index].clone();
    ui.label(format!(
        "Question {} of {} ({})",
        q.index + 1,
        q.questions.len(),
        question.kind.name()
    ));
    ui.label(egui::RichText::new(&question.prompt).strong());
    if let Some(code) = &question.code {
        ui.add(egui::Label::new(egui::RichText::new(code).monospace()));
    }
    // A predict question's picture is the viewport itself (without the
    // highlight); showing the finished picture would give the answer away.
    if !question.pictures.is_empty() && question.kind != quiz::Kind::Predict {
        if q.pictures.len() != question.pictures.len() {
            q.pictures = question
                .pictures
                .iter()
                .enumerate()
                .map(|(i, p)| {
                    let (w, h) = crate::io::quiz::PICTURE_SIZE;
                    let rgba = crate::io::quiz::picture_rgba(p);
                    let img =
                        egui::ColorImage::from_rgba_unmultiplied([w as usize, h as usize], &rgba);
                    (
                        i,
                        ui.ctx().load_texture(
                            format!("quiz-{}-{i}", question.number),
                            img,
                            egui::TextureOptions::LINEAR,
                        ),
                    )
                })
                .collect();
        }
        let w = ((ui.available_width() - 8.0) / q.pictures.len() as f32).clamp(80.0, 320.0);
        ui.horizontal_wrapped(|ui| {
            for (i, t) in &q.pictures {
                ui.vertical(|ui| {
                    ui.image((t.id(), egui::vec2(w, w * 0.75)));
                    ui.strong(format!("Picture {}", char::from(b'A' + *i as u8)));
                });
            }
        });
    }
    if question.kind == quiz::Kind::Predict && !q.submitted {
        ui.label(match q.point {
            Some((u, v)) => {
                format!("Your point: ({u:.2}, {v:.2}). Click again to change it, then Submit.")
            }
            None => "Click the ball in the picture.".into(),
        });
    }
    ui.add_enabled_ui(!q.submitted, |ui| {
        if question.kind == quiz::Kind::Predict {
            // The answer is the point clicked in the viewport.
        } else if question.choices.is_empty() {
            ui.horizontal_wrapped(|ui| {
                let l = ui.label("Your answer:");
                ui.add(egui::TextEdit::singleline(&mut q.number).desired_width(100.0))
                    .labelled_by(l.id);
            });
        } else {
            for (i, c) in question.choices.iter().enumerate() {
                ui.radio_value(&mut q.choice, Some(i), c);
            }
        }
    });
    if q.submitted {
        if let Some(Some(r)) = q.responses.get(q.index) {
            let g = question.grade(r);
            let colour = if g.correct {
                egui::Color32::from_rgb(0, 158, 115)
            } else {
                egui::Color32::from_rgb(230, 159, 0)
            };
            ui.colored_label(colour, &g.feedback);
        }
        egui::CollapsingHeader::new("Worked solution")
            .default_open(true)
            .show(ui, |ui| {
                ui.add(egui::Label::new(
                    egui::RichText::new(&question.solution)
                        .monospace()
                        .size(11.0),
                ));
            });
        if ui.button("Next question").clicked() {
            q.next();
        }
    } else if ui
        .add_enabled(q.response().is_some(), egui::Button::new("Submit"))
        .clicked()
    {
        q.submit();
        revealed = true;
    }
    if revealed && question.kind == quiz::Kind::Predict {
        reveal_predict(app);
    }
}
