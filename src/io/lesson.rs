//! Lesson files: TOML text to a checked [`Lesson`].
//!
//! ```toml
//! title = "Ambient light"
//! summary = "Light from everywhere"
//!
//! [[steps]]
//! title = "Light from everywhere"
//! text = """Markdown text ..."""
//! scene = "ambient-only"            # a built-in scene, or a path relative to the lesson
//! set = { "lights[0].intensity" = 0.5 }
//! probe = [0.45, 0.40]              # fractions of the image width and height
//! show = ["material", "lights"]     # controls shown (default: all)
//! highlight = ["ka"]
//! lock = ["lights"]
//!
//! [steps.task]
//! goal = "Make the sphere brighter by changing only the material."
//! all = [ { quantity = "probe.ambient", above = 0.3 } ]
//! unchanged = ["lights"]
//! hints = ["Which coefficient multiplies Ia?"]
//! solution = { "materials.ball.ka" = 0.6 }
//! ```
//!
//! The loader checks everything a lesson player will rely on: every scene
//! resolves and is valid after its `set` overrides, every name in a
//! condition exists, every control is known, and every task's `solution`
//! really solves it. Errors carry file:line:col like scene errors.

use super::diagnostic::{Diagnostic, LoadError, Severity, Source, hint_for_parse_error};
use super::fixed::{Fixed, Probe as ProbeList};
use super::presets;
use crate::lesson::path::{self, Value};
use crate::lesson::{CONTROLS, Check, Condition, Lesson, Step, Task};
use crate::scene::Scene;
use crate::scene::rules;
use indexmap::IndexMap;
use serde::Deserialize;
use std::ops::Range;
use std::path::Path;
use toml::Spanned;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLesson {
    #[serde(default)]
    id: Option<String>,
    title: String,
    #[serde(default)]
    summary: String,
    steps: Spanned<Vec<Spanned<RawStep>>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawStep {
    title: String,
    text: String,
    #[serde(default)]
    scene: Option<Spanned<String>>,
    #[serde(default)]
    set: IndexMap<String, Spanned<toml::Value>>,
    #[serde(default)]
    probe: Option<Spanned<Fixed<f64, 2, ProbeList>>>,
    #[serde(default)]
    show: Vec<Spanned<String>>,
    #[serde(default)]
    highlight: Vec<Spanned<String>>,
    #[serde(default)]
    lock: Vec<Spanned<String>>,
    #[serde(default)]
    task: Option<Spanned<RawTask>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTask {
    goal: String,
    #[serde(default)]
    all: Vec<Spanned<RawCondition>>,
    #[serde(default)]
    any: Vec<Vec<Spanned<RawCondition>>>,
    #[serde(default)]
    unchanged: Vec<Spanned<String>>,
    #[serde(default)]
    hints: Vec<String>,
    solution: Spanned<IndexMap<String, Spanned<toml::Value>>>,
    #[serde(default)]
    predict: Option<Spanned<RawPredict>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPredict {
    question: String,
    quantity: Spanned<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCondition {
    quantity: Spanned<String>,
    #[serde(default)]
    equals: Option<Spanned<toml::Value>>,
    #[serde(default)]
    below: Option<Spanned<f64>>,
    #[serde(default)]
    above: Option<Spanned<f64>>,
    #[serde(default)]
    changed: Option<bool>,
}

fn to_value(v: &toml::Value) -> Option<Value> {
    match v {
        toml::Value::Float(f) => Some(Value::Num(*f)),
        toml::Value::Integer(i) => Some(Value::Num(*i as f64)),
        toml::Value::Boolean(b) => Some(Value::Bool(*b)),
        toml::Value::String(s) => Some(Value::Text(s.clone())),
        _ => None,
    }
}

/// What kind of value `v` is, in a lesson author's words.
fn kind_of(path: &str, v: &Value) -> String {
    match v {
        Value::Num(_) => "a number".into(),
        Value::Bool(_) => "a switch (true or false)".into(),
        Value::Text(_) => match path::words(path) {
            Some(w) => format!("a word ({})", or_list(w)),
            None => "a word".into(),
        },
    }
}

/// `a, b or c`.
fn or_list(words: &[&str]) -> String {
    match words {
        [] => String::new(),
        [one] => (*one).to_string(),
        [init @ .., last] => format!("{} or {last}", init.join(", ")),
    }
}

/// Whether `want` can be compared with a value like `have`: numbers and
/// switches compare with each other (a switch counts as 0 or 1), words with
/// words.
fn same_kind(want: &Value, have: &Value) -> bool {
    matches!(want, Value::Text(_)) == matches!(have, Value::Text(_))
}

struct Ctx<'a> {
    src: Source<'a>,
    out: Vec<Diagnostic>,
}

impl Ctx<'_> {
    fn err(&mut self, span: Range<usize>, message: String, hint: &str) {
        self.out.push(
            self.src
                .at(Severity::Error, span, message, hint.to_string()),
        );
    }
    /// `key = x` must be a finite number (nan and inf compare with nothing:
    /// `below = nan` can never hold, `below = inf` always does).
    fn finite(&mut self, span: Range<usize>, key: &str, x: f64) -> bool {
        if x.is_finite() {
            return true;
        }
        self.err(
            span,
            format!("{key} = {} is not a finite number", rules::show(x)),
            "write an ordinary number, e.g. 0.5",
        );
        false
    }
    /// A value of `set`, `solution` or `equals`: a number, switch or word,
    /// numbers finite.
    fn value(&mut self, key: &str, v: &Spanned<toml::Value>) -> Option<Value> {
        match to_value(v.get_ref()) {
            Some(Value::Num(x)) => self.finite(v.span(), key, x).then_some(Value::Num(x)),
            Some(value) => Some(value),
            None => {
                self.err(
                    v.span(),
                    format!("{key}: a value must be a number, true/false or a word"),
                    "e.g. \"materials.red.ks\" = 0.0, \"lights[0].enabled\" = false or \"render.model\" = \"blinn\"",
                );
                None
            }
        }
    }
}

/// Where a lesson's scenes come from: built-in names, and (for a lesson
/// loaded from disk) files relative to the lesson's folder.
pub trait SceneSource {
    /// The scene called `name`.
    ///
    /// # Errors
    /// When there is no such scene or it does not load.
    fn scene(&self, name: &str) -> Result<Scene, SceneSourceError>;
}

/// Why a lesson's step cannot have the scene it names. Its `Display` is the
/// message, which the lesson's diagnostic puts after the step.
#[derive(Debug)]
pub enum SceneSourceError {
    /// Not one of the built-in scenes (and no folder to look in).
    NoBuiltIn(String),
    /// The scene file does not load: its diagnostics.
    Load(LoadError),
}

impl std::fmt::Display for SceneSourceError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::NoBuiltIn(name) => {
                let names: Vec<&str> = presets::SCENES.iter().map(|s| s.1).collect();
                write!(
                    f,
                    "no built-in scene \"{name}\" (built-in: {})",
                    names.join(", ")
                )
            }
            Self::Load(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for SceneSourceError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::NoBuiltIn(_) => None,
            Self::Load(e) => Some(e),
        }
    }
}

/// Built-in scenes only.
pub struct BuiltIn;

impl SceneSource for BuiltIn {
    fn scene(&self, name: &str) -> Result<Scene, SceneSourceError> {
        let text = presets::scene_text(name)
            .ok_or_else(|| SceneSourceError::NoBuiltIn(name.to_string()))?;
        super::parse_scene(text, name)
            .map(|l| l.scene)
            .map_err(SceneSourceError::Load)
    }
}

/// Built-in scenes, then `.toml` files relative to a folder.
pub struct Folder<'a>(pub &'a Path);

impl SceneSource for Folder<'_> {
    fn scene(&self, name: &str) -> Result<Scene, SceneSourceError> {
        if presets::scene_text(name).is_some() {
            return BuiltIn.scene(name);
        }
        let p = self.0.join(name);
        super::load_scene(&p)
            .map(|l| l.scene)
            .map_err(SceneSourceError::Load)
    }
}

/// Parses and checks a lesson. `file` names it in messages; `id` is used
/// when the file has no `id` key.
///
/// # Errors
/// A syntax error, or every problem found, with file:line:col.
pub fn parse_lesson(
    text: &str,
    file: &str,
    id: &str,
    scenes: &dyn SceneSource,
) -> Result<Lesson, LoadError> {
    let src = Source::new(file, text);
    let raw: RawLesson = toml::from_str(text).map_err(|e| {
        let message = e.message().trim().to_string();
        let hint = hint_for_parse_error(&message);
        LoadError {
            diagnostics: vec![src.at(Severity::Error, e.span().unwrap_or(0..0), message, hint)],
        }
    })?;
    let mut cx = Ctx {
        src,
        out: Vec::new(),
    };
    if raw.steps.get_ref().is_empty() {
        cx.err(
            raw.steps.span(),
            "a lesson needs at least one step".into(),
            "add a [[steps]] table with title and text",
        );
    }
    let mut steps = Vec::new();
    let mut previous: Option<Scene> = None;
    for (i, s) in raw.steps.get_ref().iter().enumerate() {
        if let Some(step) = convert_step(i, s, previous.as_ref(), scenes, &mut cx) {
            previous = Some(step.scene.clone());
            steps.push(step);
        }
    }
    if cx.out.iter().any(|d| d.severity == Severity::Error) {
        return Err(LoadError {
            diagnostics: cx.out,
        });
    }
    Ok(Lesson {
        id: raw.id.unwrap_or_else(|| id.to_string()),
        title: raw.title,
        summary: raw.summary,
        steps,
    })
}

fn convert_step(
    i: usize,
    s: &Spanned<RawStep>,
    previous: Option<&Scene>,
    scenes: &dyn SceneSource,
    cx: &mut Ctx<'_>,
) -> Option<Step> {
    let r = s.get_ref();
    let mut scene = match (&r.scene, previous) {
        (Some(name), _) => match scenes.scene(name.get_ref()) {
            Ok(sc) => sc,
            Err(e) => {
                cx.err(name.span(), format!("step {}: scene \"{}\" cannot be used: {e}", i + 1, name.get_ref()), "use a built-in scene name such as \"default\" or a .toml path next to the lesson");
                return None;
            }
        },
        (None, Some(p)) => p.clone(),
        (None, None) => match scenes.scene("default") {
            Ok(sc) => sc,
            Err(e) => {
                cx.err(s.span(), e.to_string(), "give the first step a scene");
                return None;
            }
        },
    };
    for (key, v) in &r.set {
        let Some(value) = cx.value(&format!("set \"{key}\""), v) else {
            continue;
        };
        if let Err(e) = path::set(&mut scene, key, &value) {
            cx.err(
                v.span(),
                format!("set: {e}"),
                "names look like materials.red.ks, lights[1].intensity, render.model",
            );
        }
    }
    for p in scene.problems() {
        cx.err(
            s.span(),
            format!("step {}: after `set` the scene is invalid: {p}", i + 1),
            "keep every value in its allowed range",
        );
    }
    for list in [&r.show, &r.highlight, &r.lock] {
        for c in list {
            if !CONTROLS.contains(&c.get_ref().as_str()) {
                cx.err(
                    c.span(),
                    format!("\"{}\" is not a control", c.get_ref()),
                    &format!("controls: {}", CONTROLS.join(", ")),
                );
            }
        }
    }
    let probe = r.probe.as_ref().and_then(|p| {
        let [u, v] = **p.get_ref();
        if !(cx.finite(p.span(), "probe[0]", u) && cx.finite(p.span(), "probe[1]", v)) {
            None
        } else if (0.0..=1.0).contains(&u) && (0.0..=1.0).contains(&v) {
            Some([u as f32, v as f32])
        } else {
            cx.err(p.span(), format!("probe = [{u}, {v}] is outside the image"), "the probe point is [fraction of the width, fraction of the height], each in [0, 1]");
            None
        }
    });
    let names =
        |v: &Vec<Spanned<String>>| v.iter().map(|c| c.get_ref().clone()).collect::<Vec<_>>();
    let mut step = Step {
        title: r.title.clone(),
        text: r.text.clone(),
        scene,
        controls: crate::lesson::Controls {
            show: names(&r.show),
            highlight: names(&r.highlight),
            lock: names(&r.lock),
        },
        probe,
        task: None,
    };
    if let Some(t) = &r.task {
        step.task = convert_task(i, t, &step, cx);
    }
    Some(step)
}

fn convert_condition(
    c: &Spanned<RawCondition>,
    step: &Step,
    cx: &mut Ctx<'_>,
) -> Option<Condition> {
    let r = c.get_ref();
    let q = r.quantity.get_ref().clone();
    let errors_before = cx.out.len();
    // Each check with the place of its value, for the kind check below.
    let mut checks = Vec::new();
    if let Some(v) = &r.equals
        && let Some(value) = cx.value("equals", v)
    {
        checks.push((Check::Equals(value), v.span()));
    }
    for (key, bound) in [("below", &r.below), ("above", &r.above)] {
        if let Some(x) = bound
            && cx.finite(x.span(), key, *x.get_ref())
        {
            let check = if key == "below" {
                Check::Below(*x.get_ref())
            } else {
                Check::Above(*x.get_ref())
            };
            checks.push((check, x.span()));
        }
    }
    if r.changed == Some(true) {
        checks.push((Check::Changed, c.span()));
    }
    if cx.out.len() > errors_before {
        return None;
    }
    if checks.len() != 1 {
        cx.err(c.span(), format!("a condition on {q} needs exactly one of equals, below, above, changed = true (found {})", checks.len()), "e.g. { quantity = \"probe.specular\", below = 0.01 }");
        return None;
    }
    let (check, value_span) = checks.remove(0);
    let cond = Condition {
        quantity: q.clone(),
        check,
    };
    let probe = step.probe_of(&step.scene);
    if q.starts_with("probe") && probe.is_none() {
        cx.err(
            r.quantity.span(),
            format!("{q} needs a probe point in this step"),
            "add probe = [0.5, 0.5] to the step",
        );
        return None;
    }
    if let Err(e) = crate::lesson::holds(&cond, &step.scene, &step.scene, probe.as_ref()) {
        cx.err(
            r.quantity.span(),
            e.to_string(),
            "see the list of names in lessons/README.md",
        );
        return None;
    }
    check_kind(&cond, value_span, step, probe.as_ref(), cx).then_some(cond)
}

/// The value a condition compares with is of the quantity's kind: a
/// number for a number, a word (one the quantity can be) for a word. A
/// condition that could never hold is an error where its value is written,
/// not an unsolved task.
fn check_kind(
    cond: &Condition,
    span: Range<usize>,
    step: &Step,
    probe: Option<&crate::probe::Probe>,
    cx: &mut Ctx<'_>,
) -> bool {
    let q = cond.quantity.as_str();
    let have = match probe {
        Some(p) if q.starts_with("probe") => path::probe_value(p, q),
        _ => path::get(&step.scene, q),
    };
    let Ok(have) = have else {
        // The quantity was found by `holds`; nothing more to compare.
        return true;
    };
    let is = kind_of(q, &have);
    match &cond.check {
        Check::Equals(want) if !same_kind(want, &have) => {
            let hint = match &have {
                Value::Text(_) => format!(
                    "write the word in quotes, e.g. equals = \"{}\"",
                    path::words(q).and_then(|w| w.last()).unwrap_or(&"...")
                ),
                Value::Bool(_) => "write equals = true or equals = false".to_string(),
                Value::Num(_) => {
                    "write a number, e.g. equals = 0.5, or use below or above".to_string()
                }
            };
            let not = match want {
                Value::Text(_) => "a word",
                Value::Bool(_) => "true or false",
                Value::Num(_) => "a number",
            };
            cx.err(span, format!("{q} is {is}, not {not}"), &hint);
            false
        }
        Check::Equals(Value::Text(word)) => match path::words(q) {
            Some(words) if !words.contains(&word.as_str()) => {
                cx.err(
                    span,
                    format!("\"{word}\" is not a value of {q}, which is {is}"),
                    &format!("write one of: {}", or_list(words)),
                );
                false
            }
            _ => true,
        },
        Check::Below(_) | Check::Above(_) if matches!(have, Value::Text(_)) => {
            cx.err(
                span,
                format!("{q} is {is}, not a number: below and above compare numbers"),
                "compare a word with equals, e.g. equals = \"blinn\"",
            );
            false
        }
        _ => true,
    }
}

fn convert_task(i: usize, t: &Spanned<RawTask>, step: &Step, cx: &mut Ctx<'_>) -> Option<Task> {
    let r = t.get_ref();
    let errors_before = cx.out.len();
    let all: Vec<Condition> = r
        .all
        .iter()
        .filter_map(|c| convert_condition(c, step, cx))
        .collect();
    let any: Vec<Vec<Condition>> = r
        .any
        .iter()
        .map(|g| {
            g.iter()
                .filter_map(|c| convert_condition(c, step, cx))
                .collect()
        })
        .collect();
    if r.all.is_empty() && r.any.is_empty() {
        cx.err(
            t.span(),
            format!("step {}: the task has no condition", i + 1),
            "add all = [ { quantity = \"...\", below = ... } ]",
        );
    }
    for u in &r.unchanged {
        if let Err(e) = path::same(&step.scene, &step.scene, u.get_ref()) {
            cx.err(u.span(), e.to_string(), "unchanged takes camera, lights, lights[I], materials, materials.NAME or a value name");
        }
    }
    let mut solution = Vec::new();
    for (k, v) in r.solution.get_ref() {
        if let Some(val) = cx.value(&format!("solution \"{k}\""), v) {
            solution.push((k.clone(), val));
        }
    }
    let predict = r.predict.as_ref().map(|p| crate::lesson::Predict {
        question: p.get_ref().question.clone(),
        quantity: p.get_ref().quantity.get_ref().clone(),
    });
    let task = Task {
        goal: r.goal.clone(),
        all,
        any,
        unchanged: r.unchanged.iter().map(|u| u.get_ref().clone()).collect(),
        hints: r.hints.clone(),
        solution,
        predict,
    };
    // A prediction is a number of the probe at the step's S.
    if let Some(p) = &r.predict {
        let mut with = step.clone();
        with.task = Some(task.clone());
        if let Err(e) = with.predicted_value(crate::lesson::TASK_PROBE_SIZE) {
            cx.err(
                p.get_ref().quantity.span(),
                format!("step {}: predict: {e}", i + 1),
                "predict a number of the probe, e.g. quantity = \"probe.lights[1].n_dot_l\", in a step with a probe = [u, v]",
            );
        }
    }
    if cx.out.len() > errors_before {
        return None;
    }
    // The task must be achievable: its solution must pass its own check,
    // and the step must not already be solved before the student acts.
    let mut with = step.clone();
    with.task = Some(task.clone());
    // The solved scene's verdict, or why there is none: the solution does
    // not apply, the scene it makes is not valid, or the task cannot be
    // checked in it (each a message for the lesson's author).
    let outcome = match with.solved() {
        Err(e) => Err(e.to_string()),
        Ok(s) => {
            let problems = s.problems();
            if problems.is_empty() {
                with.check(&s).map_err(|e| e.to_string())
            } else {
                Err(problems.join("; "))
            }
        }
    };
    match outcome {
        Ok(v) if v.done => {}
        Ok(v) => cx.err(
            r.solution.span(),
            format!(
                "step {}: the solution does not solve the task: {}",
                i + 1,
                v.report.join("; ")
            ),
            "fix the solution or the conditions",
        ),
        Err(e) => cx.err(
            r.solution.span(),
            format!("step {}: the solution cannot be applied: {e}", i + 1),
            "solution names look like materials.red.ks",
        ),
    }
    if let Ok(v) = with.check(&step.scene)
        && v.done
    {
        cx.err(
            t.span(),
            format!(
                "step {}: the task is already solved before the student does anything",
                i + 1
            ),
            "change the step's scene or the conditions",
        );
    }
    Some(task)
}

/// Reads and checks a lesson file (scenes: built-in names or files next to it).
/// The file is read safely (see [`super::read::read_text`]): at most
/// [`super::read::MAX_SCENE_BYTES`], regular files only.
///
/// # Errors
/// An unreadable file, or every problem in it.
pub fn load_lesson(path: &Path) -> Result<Lesson, LoadError> {
    let text = super::read::read_text(path, super::read::MAX_SCENE_BYTES, "lesson file")?;
    parse_lesson_file(&text, path)
}

/// Checks the text of the lesson file at `path`, already read (by a caller
/// that looked at it first, see [`is_lesson`]). Its id defaults to the
/// file's stem, its scene files are looked for in its folder.
///
/// # Errors
/// Every problem in it.
pub fn parse_lesson_file(text: &str, path: &Path) -> Result<Lesson, LoadError> {
    let name = path.display().to_string();
    let id = path.file_stem().map_or_else(
        || "lesson".to_string(),
        |s| s.to_string_lossy().into_owned(),
    );
    let dir = path.parent().unwrap_or(Path::new("."));
    parse_lesson(text, &name, &id, &Folder(dir))
}

/// Every built-in lesson, in order.
///
/// # Errors
/// When a built-in lesson is broken (the test suite makes sure none is).
pub fn builtin_lessons() -> Result<Vec<Lesson>, LoadError> {
    presets::LESSONS
        .iter()
        .map(|(stem, text)| parse_lesson(text, &format!("lessons/{stem}.toml"), stem, &BuiltIn))
        .collect()
}

/// True when `text` looks like a lesson (it has `[[steps]]`) rather than a scene.
#[must_use]
pub fn is_lesson(text: &str) -> bool {
    toml::from_str::<toml::Table>(text).is_ok_and(|t| t.contains_key("steps"))
}
