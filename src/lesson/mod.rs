//! Lessons: guided steps that drive the tool itself, with tasks that check
//! what the student did.
//!
//! A [`Lesson`] is a list of [`Step`]s. A step sets up a scene (a preset or
//! a file, plus `set` overrides), says which controls are shown, highlighted
//! or locked, may select a probe point, and may give a [`Task`]: a goal in
//! words and [`Condition`]s on the app state ("`probe.specular` below 0.01",
//! "`lights` unchanged"). The conditions are checked by the same code that
//! shades ([`crate::probe`]), so "the highlight is gone" means exactly that
//! the specular term at the probe point is below the threshold.
//!
//! Everything here is pure: loading the TOML files is [`crate::io::lesson`]'s
//! job; showing them is the app's.

pub mod misconception;
pub mod path;
pub mod quiz;
pub mod worksheet;

use crate::probe::{self, Probe};
use crate::scene::Scene;
use path::Value;

/// The controls a step can show, highlight or lock.
pub const CONTROLS: &[&str] = &[
    "model",
    "terms",
    "transfer",
    "effects",
    "quality",
    "material",
    "ka",
    "kd",
    "ks",
    "n",
    "colors",
    "lights",
    "camera",
    "computation",
    "shading",
    "normals",
    "tessellation",
];

/// Which controls are shown, highlighted and locked (all shown, none
/// locked or highlighted by default: free exploration).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Controls {
    /// Controls shown (empty: all).
    pub show: Vec<String>,
    /// Controls highlighted.
    pub highlight: Vec<String>,
    /// Controls locked (visible but not editable).
    pub lock: Vec<String>,
}

impl Controls {
    /// Whether `control` is shown.
    #[must_use]
    pub fn shows(&self, control: &str) -> bool {
        self.show.is_empty() || self.show.iter().any(|c| c == control)
    }
    /// Whether `control` is locked.
    #[must_use]
    pub fn locks(&self, control: &str) -> bool {
        self.lock.iter().any(|c| c == control)
    }
    /// Whether `control` is highlighted.
    #[must_use]
    pub fn highlights(&self, control: &str) -> bool {
        self.highlight.iter().any(|c| c == control)
    }
}

/// How a condition compares.
#[derive(Clone, Debug, PartialEq)]
pub enum Check {
    /// Equal to a value (numbers within 1e-6).
    Equals(Value),
    /// Strictly below.
    Below(f64),
    /// Strictly above.
    Above(f64),
    /// Different from the value at the start of the step.
    Changed,
}

/// One condition of a task.
#[derive(Clone, Debug, PartialEq)]
pub struct Condition {
    /// A scene value (`materials.red.ks`) or a probe quantity (`probe.specular`).
    pub quantity: String,
    /// The comparison.
    pub check: Check,
}

/// A task with a check on the app state.
#[derive(Clone, Debug, PartialEq)]
pub struct Task {
    /// What to do, in words.
    pub goal: String,
    /// All of these must hold...
    pub all: Vec<Condition>,
    /// ...or, if given, any one of these groups (each a list that must all hold).
    pub any: Vec<Vec<Condition>>,
    /// Parts of the scene that must not change (`lights`, `camera`, ...).
    pub unchanged: Vec<String>,
    /// Hints, shown one more after each wrong try.
    pub hints: Vec<String>,
    /// A worked solution: `set` assignments that achieve the goal (used by
    /// the tests to prove every task is achievable, and by "show me").
    pub solution: Vec<(String, Value)>,
    /// Think first: a number the student commits before the readout and
    /// the controls are shown (see [`Predict`]).
    pub predict: Option<Predict>,
}

/// A prediction asked before a task's controls unlock: the step's numbers
/// at S and the vectors stay hidden, and the controls locked, until the
/// student commits a number; then the tool shows the value it computes
/// and how far the prediction was ("predict the byte, then unlock the
/// slider").
#[derive(Clone, Debug, PartialEq)]
pub struct Predict {
    /// What to predict, in words (e.g. "the diffuse term at S").
    pub question: String,
    /// The probe quantity that is the answer (`probe.lights[1].n_dot_l`,
    /// `probe.display.r`, ...), in the step's starting scene at its S.
    pub quantity: String,
}

/// How close a committed prediction was.
#[derive(Clone, Debug, PartialEq)]
pub struct PredictionCheck {
    /// The number the student committed.
    pub guess: f64,
    /// The value the tool computes.
    pub value: f64,
    /// The accepted difference (1 %, at least 0.0005, as the quiz).
    pub tolerance: f64,
}

impl PredictionCheck {
    /// True when the guess is within the tolerance.
    #[must_use]
    pub fn right(&self) -> bool {
        (self.guess - self.value).abs() <= self.tolerance
    }

    /// One line for the student: the value, and right or how far off.
    #[must_use]
    pub fn said(&self) -> String {
        if self.right() {
            format!(
                "You predicted {}; Light Lab computes {:.4}: right.",
                self.guess, self.value
            )
        } else {
            format!(
                "You predicted {}; Light Lab computes {:.4} (off by {:.4}). Open the computation to see where the difference comes from.",
                self.guess,
                self.value,
                (self.guess - self.value).abs()
            )
        }
    }
}

/// One step of a lesson.
#[derive(Clone, Debug, PartialEq)]
pub struct Step {
    /// The step's title.
    pub title: String,
    /// Markdown text (headings, lists, **bold**, `code`).
    pub text: String,
    /// The scene the step starts from (overrides applied).
    pub scene: Scene,
    /// Which controls the step shows, highlights and locks.
    pub controls: Controls,
    /// A probe point as fractions of the image (0..1 from the left, from the top).
    pub probe: Option<[f32; 2]>,
    /// An optional task.
    pub task: Option<Task>,
}

/// A lesson.
#[derive(Clone, Debug, PartialEq)]
pub struct Lesson {
    /// A stable identifier (the file stem), used for saved progress.
    pub id: String,
    /// The title.
    pub title: String,
    /// One line about the lesson.
    pub summary: String,
    /// The steps.
    pub steps: Vec<Step>,
}

/// The image size a step's probe point is authored at: `probe = [u, v]`
/// names the surface point seen at that fraction of a 640 x 480 image of
/// the step's own scene. From then on the point is fixed in 3-D
/// ([`anchor_of`]), so a viewport of another shape, or a camera the
/// student has turned, still looks at the same S.
pub const TASK_PROBE_SIZE: (u32, u32) = (640, 480);

/// The pixel at fraction `at` of a `size` image (clamped inside it).
#[must_use]
pub fn pixel_at(at: [f32; 2], size: (u32, u32)) -> (u32, u32) {
    let (w, h) = (size.0.max(1), size.1.max(1));
    let x = ((at[0].clamp(0.0, 1.0) * w as f32) as u32).min(w - 1);
    let y = ((at[1].clamp(0.0, 1.0) * h as f32) as u32).min(h - 1);
    (x, y)
}

/// The probe of `scene` at the fractional point `at` of a
/// [`TASK_PROBE_SIZE`] image.
#[must_use]
pub fn probe_at(scene: &Scene, at: [f32; 2]) -> Probe {
    let (w, h) = TASK_PROBE_SIZE;
    let (x, y) = pixel_at(at, TASK_PROBE_SIZE);
    probe::probe(scene, w, h, x, y)
}

/// The surface point S that a step's `probe = [u, v]` names in `scene`
/// (the step's starting scene), or `None` when that pixel sees no surface.
#[must_use]
pub fn anchor_of(scene: &Scene, at: [f32; 2]) -> Option<glam::Vec3> {
    probe_at(scene, at).point.map(glam::Vec3::from)
}

/// The probe at the pixel of a `size` image of `scene` where the 3-D
/// point `anchor` is seen; where it is not seen (behind the camera, out of
/// the picture, or no anchor at all), at the fraction `at` instead.
///
/// The app's computation panel and a task's grader both call this with
/// the viewport's size, so the number the student reads and the number
/// that is graded come from the same pixel.
#[must_use]
pub fn probe_seen(
    scene: &Scene,
    size: (u32, u32),
    anchor: Option<glam::Vec3>,
    at: [f32; 2],
) -> Probe {
    let (w, h) = (size.0.max(1), size.1.max(1));
    let (x, y) = anchor
        .and_then(|a| probe::pixel_of(scene, w, h, a))
        .unwrap_or_else(|| pixel_at(at, (w, h)));
    probe::probe(scene, w, h, x, y)
}

/// The result of checking a task.
#[derive(Clone, Debug, PartialEq)]
pub struct Verdict {
    /// True when the task is done.
    pub done: bool,
    /// One line per condition: what was checked and what was found.
    pub report: Vec<String>,
}

/// Why a task cannot be checked, or a prediction compared: a name that
/// denotes nothing, or a quantity the step cannot give. The lesson checker
/// (`io::lesson`) refuses lessons with such tasks, so a student meets
/// these only in a lesson that was not checked. `Display` is the message.
#[derive(Clone, Debug, PartialEq)]
pub enum TaskError {
    /// A name that denotes no value.
    Path(path::PathError),
    /// A condition on a probe quantity in a step without a probe point.
    ConditionNeedsProbe(String),
    /// A prediction of a probe quantity in a step without a probe point.
    PredictionNeedsProbe(String),
    /// `changed` on a probe quantity (it compares scene values).
    ChangedOfProbe,
    /// A prediction of a quantity that is not a number.
    NotANumber(String),
    /// A prediction asked of a step that asks for none.
    NoPrediction,
}

impl From<path::PathError> for TaskError {
    fn from(e: path::PathError) -> Self {
        Self::Path(e)
    }
}

impl std::fmt::Display for TaskError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Path(e) => e.fmt(f),
            Self::ConditionNeedsProbe(q) => write!(f, "'{q}' needs a probe point in this step"),
            Self::PredictionNeedsProbe(q) => write!(f, "{q} needs a probe point in this step"),
            Self::ChangedOfProbe => {
                f.write_str("'changed' applies to scene values, not probe quantities")
            }
            Self::NotANumber(q) => write!(f, "{q} is not a number"),
            Self::NoPrediction => f.write_str("this step asks for no prediction"),
        }
    }
}

impl std::error::Error for TaskError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Path(e) => Some(e),
            _ => None,
        }
    }
}

fn value_of(q: &str, scene: &Scene, probe: Option<&Probe>) -> Result<Value, TaskError> {
    if q.starts_with("probe.") || q == "probe" {
        let p = probe.ok_or_else(|| TaskError::ConditionNeedsProbe(q.to_string()))?;
        Ok(path::probe_value(p, q)?)
    } else {
        Ok(path::get(scene, q)?)
    }
}

/// Checks one condition.
///
/// # Errors
/// When the quantity does not exist in this scene.
pub fn holds(
    c: &Condition,
    start: &Scene,
    now: &Scene,
    probe: Option<&Probe>,
) -> Result<(bool, String), TaskError> {
    let v = value_of(&c.quantity, now, probe)?;
    let ok = match &c.check {
        Check::Equals(want) => match (want.as_f64(), v.as_f64()) {
            (Some(a), Some(b)) => (a - b).abs() <= 1e-6 * a.abs().max(1.0),
            _ => *want == v,
        },
        Check::Below(x) => v.as_f64().is_some_and(|b| b < *x),
        Check::Above(x) => v.as_f64().is_some_and(|b| b > *x),
        Check::Changed => {
            if c.quantity.starts_with("probe.") {
                return Err(TaskError::ChangedOfProbe);
            }
            path::get(start, &c.quantity)? != v
        }
    };
    let words = |v: &Value| match v {
        Value::Num(x) => format!("{x:.4}"),
        Value::Bool(true) => "yes".into(),
        Value::Bool(false) => "no".into(),
        Value::Text(t) => t.clone(),
    };
    let want = match &c.check {
        Check::Equals(w) => format!("should be {}", words(w)),
        Check::Below(x) => format!("should be below {x}"),
        Check::Above(x) => format!("should be above {x}"),
        Check::Changed => "should change".into(),
    };
    Ok((
        ok,
        format!(
            "{} {want}: now {} {}",
            path::describe(&c.quantity),
            words(&v),
            if ok { "- yes" } else { "- not yet" }
        ),
    ))
}

impl Step {
    /// The probe of the current scene at this step's probe point, in an
    /// image of [`TASK_PROBE_SIZE`].
    #[must_use]
    pub fn probe_of(&self, scene: &Scene) -> Option<Probe> {
        self.probe_in(scene, TASK_PROBE_SIZE)
    }

    /// The probe of the current scene at this step's surface point S, seen
    /// in an image of `size` (the viewport's): S is fixed in 3-D by the
    /// step's own scene ([`anchor_of`]) and projected through the current
    /// camera.
    #[must_use]
    pub fn probe_in(&self, scene: &Scene, size: (u32, u32)) -> Option<Probe> {
        self.probe
            .map(|at| probe_seen(scene, size, anchor_of(&self.scene, at), at))
    }

    /// The value the step's prediction asks for (in the step's starting
    /// scene, at S seen in an image of `size`), if it has one.
    ///
    /// # Errors
    /// When the quantity is not a number of the probe (the lesson checker
    /// rejects such lessons).
    pub fn predicted_value(&self, size: (u32, u32)) -> Result<Option<f64>, TaskError> {
        let Some(pr) = self.task.as_ref().and_then(|t| t.predict.as_ref()) else {
            return Ok(None);
        };
        let probe = self
            .probe_in(&self.scene, size)
            .ok_or_else(|| TaskError::PredictionNeedsProbe(pr.quantity.clone()))?;
        path::probe_value(&probe, &pr.quantity)?
            .as_f64()
            .map(Some)
            .ok_or_else(|| TaskError::NotANumber(pr.quantity.clone()))
    }

    /// Compares a committed `guess` with [`Step::predicted_value`].
    ///
    /// # Errors
    /// As [`Step::predicted_value`], and [`TaskError::NoPrediction`] when
    /// the step predicts nothing.
    pub fn check_prediction(
        &self,
        guess: f64,
        size: (u32, u32),
    ) -> Result<PredictionCheck, TaskError> {
        let value = self
            .predicted_value(size)
            .and_then(|v| v.ok_or(TaskError::NoPrediction))?;
        Ok(PredictionCheck {
            guess,
            value,
            tolerance: quiz::numeric_tolerance(value),
        })
    }

    /// Checks the task against the current scene (`now`) in an image of
    /// [`TASK_PROBE_SIZE`]; the step's own scene is the "before".
    ///
    /// # Errors
    /// When a condition names something the scene does not have (the lesson
    /// checker rejects such lessons before they are shown).
    pub fn check(&self, now: &Scene) -> Result<Verdict, TaskError> {
        self.verdict(now, TASK_PROBE_SIZE)
    }

    /// Checks the task with its probe quantities taken where the viewport
    /// of `size` shows S ([`Step::probe_in`]): the values the student sees.
    ///
    /// # Errors
    /// As [`Step::check`].
    pub fn check_in(&self, now: &Scene, size: (u32, u32)) -> Result<Verdict, TaskError> {
        self.verdict(now, size)
    }

    /// [`Step::check_in`] with the typed error.
    fn verdict(&self, now: &Scene, size: (u32, u32)) -> Result<Verdict, TaskError> {
        let Some(task) = &self.task else {
            return Ok(Verdict {
                done: true,
                report: Vec::new(),
            });
        };
        let probe = self.probe_in(now, size);
        let mut report = Vec::new();
        let mut done = true;
        for c in &task.all {
            let (ok, line) = holds(c, &self.scene, now, probe.as_ref())?;
            done &= ok;
            report.push(line);
        }
        if !task.any.is_empty() {
            let mut any_ok = false;
            for group in &task.any {
                let mut group_ok = true;
                for c in group {
                    let (ok, line) = holds(c, &self.scene, now, probe.as_ref())?;
                    group_ok &= ok;
                    report.push(format!("(one way) {line}"));
                }
                any_ok |= group_ok;
            }
            done &= any_ok;
        }
        for u in &task.unchanged {
            let ok = path::same(&self.scene, now, u)?;
            done &= ok;
            report.push(format!(
                "{} unchanged: {}",
                path::describe(u),
                if ok { "yes" } else { "no (put it back)" }
            ));
        }
        Ok(Verdict { done, report })
    }

    /// The scene with the task's worked solution applied.
    ///
    /// # Errors
    /// When a solution assignment is invalid.
    pub fn solved(&self) -> Result<Scene, path::PathError> {
        let mut s = self.scene.clone();
        if let Some(t) = &self.task {
            for (p, v) in &t.solution {
                path::set(&mut s, p, v)?;
            }
        }
        Ok(s)
    }
}

/// Where a student is in a lesson.
#[derive(Clone, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct Progress {
    /// The current step.
    pub step: usize,
    /// Steps whose task was completed.
    pub done: Vec<usize>,
    /// Wrong tries on the current step (one more hint after each).
    pub tries: usize,
}

impl Progress {
    /// Moves to `step` (clamped), resetting the tries.
    pub fn go(&mut self, step: usize, lesson: &Lesson) {
        self.step = step.min(lesson.steps.len().saturating_sub(1));
        self.tries = 0;
    }

    /// Records a check: a success marks the step done; a failure counts a try.
    pub fn record(&mut self, verdict: &Verdict) {
        if verdict.done {
            if !self.done.contains(&self.step) {
                self.done.push(self.step);
            }
        } else {
            self.tries += 1;
        }
    }

    /// The hints to show now: one per wrong try so far.
    #[must_use]
    pub fn hints<'a>(&self, step: &'a Step) -> &'a [String] {
        step.task
            .as_ref()
            .map_or(&[], |t| &t.hints[..self.tries.min(t.hints.len())])
    }
}
