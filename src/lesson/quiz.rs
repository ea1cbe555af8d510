//! Quizzes on light types and the Phong model, generated from a seed and
//! graded by the same code that shades.
//!
//! Five kinds of question:
//!
//! * **light struct**: a C-like struct definition with shuffled, renamed
//!   fields; which kind of light is it? (Ambient has no direction and no
//!   position; directional has a direction; point has a position.)
//! * **light image**: a picture lit by one light; which kind? (Ambient: a
//!   flat disc; directional: an evenly lit floor; point: a bright spot under
//!   the bulb, darker further out where the rays arrive at a slant.)
//! * **light behaviour**: a description of what happens; which light?
//! * **numeric**: a random configuration (S, N, P, Q, material, light);
//!   compute N·L, max(0, R·V), a term or I. Each item names the probe
//!   quantity it asks for; its key is the probe's value of that name, and
//!   the worked solution is the probe's step-by-step computation.
//! * **spot the bug**: a picture rendered with a typical mistake
//!   ([`super::misconception`]); which mistake?
//!
//! The same seed gives the same quiz, so a whole class can get the same
//! questions.

use super::misconception::Misconception;
use crate::probe::{self, Probe};
use crate::scene::{
    Camera, Effects, Light, LightKind, Material, Model, Object, RenderSettings, Scene, Shape, Terms,
};
use glam::Vec3;
use serde::Serialize;

/// A small deterministic random generator (SplitMix64): the same seed
/// gives the same quiz on every machine.
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    /// A generator from a seed.
    #[must_use]
    pub fn new(seed: u64) -> Self {
        Self(seed ^ 0x9E37_79B9_7F4A_7C15)
    }
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// A uniform number in `[lo, hi)`.
    pub fn range(&mut self, lo: f32, hi: f32) -> f32 {
        let u = (self.next_u64() >> 40) as f32 / (1u64 << 24) as f32;
        lo + (hi - lo) * u
    }
    /// A uniform index below `n` (n > 0).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n.max(1) as u64) as usize
    }
    /// Shuffles a slice (Fisher-Yates).
    pub fn shuffle<T>(&mut self, v: &mut [T]) {
        for i in (1..v.len()).rev() {
            let j = self.below(i + 1);
            v.swap(i, j);
        }
    }
    /// One element of a non-empty slice.
    pub fn pick<'a, T>(&mut self, v: &'a [T]) -> &'a T {
        &v[self.below(v.len())]
    }
}

/// The kinds of question.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Kind {
    /// Identify a light from a struct definition.
    LightStruct,
    /// Identify a light from a rendered image.
    LightImage,
    /// Identify a light from a described behaviour.
    LightBehaviour,
    /// Compute a quantity of the Phong model.
    Numeric,
    /// Name the mistake in a rendered image.
    SpotTheBug,
    /// Click where the highlight will be, then see it (app only: it needs
    /// a click, so the LMS exports leave it out).
    Predict,
}

impl Kind {
    /// Every kind.
    pub const ALL: [Kind; 5] = [
        Kind::LightStruct,
        Kind::LightImage,
        Kind::LightBehaviour,
        Kind::Numeric,
        Kind::SpotTheBug,
    ];

    /// The kind's name as on the command line.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Kind::LightStruct => "light-struct",
            Kind::LightImage => "light-image",
            Kind::LightBehaviour => "light-behaviour",
            Kind::Numeric => "numeric",
            Kind::SpotTheBug => "spot-the-bug",
            Kind::Predict => "predict",
        }
    }

    /// The kind called `name`.
    #[must_use]
    pub fn from_name(name: &str) -> Option<Kind> {
        Kind::ALL
            .into_iter()
            .chain([Kind::Predict])
            .find(|k| k.name() == name)
    }
}

/// The three kinds of light, as quiz answers.
pub const LIGHT_TYPES: [&str; 3] = ["ambient", "directional", "point"];

/// The correct answer of a question.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Answer {
    /// The index of the right choice.
    Choice(usize),
    /// A number, accepted within `tolerance`.
    Number {
        /// The value.
        value: f64,
        /// Accepted absolute difference.
        tolerance: f64,
    },
    /// A point of the picture (fractions of width and height), accepted
    /// when the surface normal there is within `degrees` of the normal at
    /// the right point.
    Point {
        /// The right point, 0..1 from the left.
        u: f32,
        /// The right point, 0..1 from the top.
        v: f32,
        /// Accepted angle between the normals, degrees.
        degrees: f32,
        /// The right point S in 3-D (where the viewport shows it, whatever
        /// its shape, is found by projecting it).
        point: [f32; 3],
        /// The ball's normal at S: a click is graded by the angle between
        /// this normal and the normal at the clicked surface point.
        normal: [f32; 3],
    },
}

/// An image a question shows: a scene rendered correctly, or with a bug.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Picture {
    /// The scene (as data; exported as scene-file TOML).
    #[serde(skip)]
    pub scene: Scene,
    /// The mistake it is rendered with, if any.
    pub bug: Option<Misconception>,
}

/// One question.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Question {
    /// 1-based number in the quiz.
    pub number: usize,
    /// Its kind.
    pub kind: Kind,
    /// The question text.
    pub prompt: String,
    /// Code shown with the question (a struct definition).
    pub code: Option<String>,
    /// Pictures shown with the question (for spot-the-bug: the correct one first).
    pub pictures: Vec<Picture>,
    /// Choices for a multiple-choice question.
    pub choices: Vec<String>,
    /// The correct answer.
    pub answer: Answer,
    /// For numeric questions: the quantity asked for (`n_dot_l`, ...).
    pub asked: Option<String>,
    /// The worked solution, shown after answering.
    pub solution: String,
    /// For numeric questions: the probe the answer comes from.
    #[serde(skip)]
    pub probe: Option<Probe>,
    /// For numeric questions: the scene the answer is computed in (its
    /// 1 x 1 image's only pixel sees S), so that an export can be
    /// recomputed by anyone.
    #[serde(skip)]
    pub scene: Option<Scene>,
}

/// The student's answer.
#[derive(Clone, Debug, PartialEq)]
pub enum Response {
    /// A choice index.
    Choice(usize),
    /// A number.
    Number(f64),
    /// A clicked point (fractions of width and height of a
    /// [`PREDICT_SIZE`] picture).
    Point(f32, f32),
    /// A point clicked in a `width` x `height` view of the question's
    /// scene (the app's viewport): graded at exactly the surface point that
    /// the student saw under the pointer.
    Seen {
        /// Fraction of the width, from the left.
        u: f32,
        /// Fraction of the height, from the top.
        v: f32,
        /// The view's width in pixels.
        width: u32,
        /// The view's height in pixels.
        height: u32,
    },
}

/// Grading.
#[derive(Clone, Debug, PartialEq)]
pub struct Grade {
    /// Right or wrong.
    pub correct: bool,
    /// What the right answer is, in words.
    pub feedback: String,
}

impl Question {
    /// Grades a response.
    #[must_use]
    pub fn grade(&self, r: &Response) -> Grade {
        match (&self.answer, r) {
            (Answer::Choice(want), Response::Choice(got)) => Grade {
                correct: want == got,
                feedback: format!(
                    "{}: the answer is {}",
                    if want == got { "right" } else { "wrong" },
                    self.choices.get(*want).map_or("?", String::as_str)
                ),
            },
            (Answer::Number { value, tolerance }, Response::Number(x)) => {
                let ok = x.is_finite() && (x - value).abs() <= *tolerance;
                Grade {
                    correct: ok,
                    feedback: format!(
                        "{}: the answer is {value:.4} (accepted within ±{tolerance:.4})",
                        if ok { "right" } else { "wrong" }
                    ),
                }
            }
            (
                Answer::Point {
                    degrees, normal, ..
                },
                r @ (Response::Point(..) | Response::Seen { .. }),
            ) => {
                let (pu, pv, size) = match *r {
                    Response::Seen {
                        u,
                        v,
                        width,
                        height,
                    } => (u, v, (width, height)),
                    Response::Point(u, v) => (u, v, PREDICT_SIZE),
                    _ => (0.0, 0.0, PREDICT_SIZE),
                };
                let clicked = self
                    .pictures
                    .first()
                    .and_then(|p| ball_normal_at(&p.scene, [pu, pv], size));
                match clicked {
                    Some(n) => {
                        let angle = n
                            .dot(Vec3::from(*normal))
                            .clamp(-1.0, 1.0)
                            .acos()
                            .to_degrees();
                        let ok = angle <= *degrees;
                        Grade {
                            correct: ok,
                            feedback: format!(
                                "{}: the normal where you clicked is {angle:.1}° from the normal at the brightest point (accepted up to {degrees}°)",
                                if ok { "right" } else { "wrong" }
                            ),
                        }
                    }
                    None => Grade {
                        correct: false,
                        feedback: "wrong: that point is not on the ball".into(),
                    },
                }
            }
            _ => Grade {
                correct: false,
                feedback: "this question expects another kind of answer".into(),
            },
        }
    }

    /// The answer in words (for CSV and exports).
    #[must_use]
    pub fn answer_text(&self) -> String {
        match &self.answer {
            Answer::Choice(i) => self.choices.get(*i).cloned().unwrap_or_default(),
            Answer::Number { value, .. } => format!("{value:.4}"),
            Answer::Point { u, v, .. } => format!("({u:.3}, {v:.3})"),
        }
    }
}

fn base_scene() -> Scene {
    let mut ball = Material::new("ball", 0.1, 0.7, 0.4, 40.0);
    ball.color = Vec3::new(0.8, 0.3, 0.2);
    let mut floor = Material::new("floor", 0.2, 0.8, 0.0, 1.0);
    floor.color = Vec3::splat(0.6);
    Scene {
        camera: Camera {
            eye: Vec3::new(0.0, 1.5, 5.0),
            target: Vec3::new(0.0, 0.8, 0.0),
            up: Vec3::Y,
            fov_y: 40.0,
        },
        render: RenderSettings::default(),
        effects: Effects::default(),
        materials: vec![ball, floor],
        lights: Vec::new(),
        objects: vec![
            Object {
                name: Some("ball".into()),
                shape: Shape::Sphere {
                    center: Vec3::new(0.0, 1.0, 0.0),
                    radius: 1.0,
                },
                material: 0,
            },
            Object {
                name: Some("floor".into()),
                shape: Shape::Plane {
                    coefficients: [0.0, 1.0, 0.0, 0.0],
                },
                material: 1,
            },
        ]
        .into(),
    }
}

/// The lecture's own three structs (directional, ambient, point), with the
/// lecture's field order.
pub const LECTURE_STRUCTS: [(&str, usize); 3] = [
    (
        "struct lightA {\n    float intensity;\n    vec3  color;\n    vec3  dir;\n};",
        1,
    ),
    ("struct lightB {\n    float intensity;\n};", 0),
    ("struct lightC {\n    vec3  color;\n    vec3  loc;\n};", 2),
];

/// "Which kind of light does this struct describe?", in the lecture's
/// taxonomy: an ambient light has an intensity (and perhaps a colour), a
/// directional light a direction, a point light a location. A third of the
/// questions show one of the lecture's own structs ([`LECTURE_STRUCTS`]);
/// the others vary the fields so that neither their number nor their order
/// gives the kind away (each kind comes with two or three fields, except an
/// ambient light's one or two).
fn light_struct(rng: &mut Rng, number: usize) -> Question {
    let (code, kind) = if rng.below(3) == 0 {
        let (code, kind) = LECTURE_STRUCTS[rng.below(3)];
        (code.to_string(), kind)
    } else {
        let kind = rng.below(3);
        let type_names = ["Light", "Lamp", "Source", "Emitter", "Illuminant"];
        let colour = *rng.pick(&["color", "colour", "rgb", "tint"]);
        let intensity = *rng.pick(&["intensity", "strength", "power", "brightness"]);
        let dir = *rng.pick(&["dir", "direction", "towards", "heading"]);
        let pos = *rng.pick(&["pos", "position", "loc", "location", "origin"]);
        let i = format!("    float {intensity};");
        let c = format!("    vec3  {colour};");
        let mut fields = match (kind, rng.below(3)) {
            // Ambient: the lecture's intensity alone, or with a colour.
            (0, 0) => vec![i],
            (0, _) => vec![i, c],
            // Directional: a direction with an intensity, a colour or both.
            (1, 0) => vec![c, format!("    vec3  {dir};")],
            (1, 1) => vec![i, format!("    vec3  {dir};")],
            (1, _) => vec![i, c, format!("    vec3  {dir};")],
            // Point: a location with a colour (the lecture's), an
            // intensity, or both.
            (_, 0) => vec![c, format!("    vec3  {pos};")],
            (_, 1) => vec![i, format!("    vec3  {pos};")],
            _ => vec![i, c, format!("    vec3  {pos};")],
        };
        rng.shuffle(&mut fields);
        let name = format!("{}{}", rng.pick(&type_names), rng.below(9) + 1);
        (
            format!("struct {name} {{\n{}\n}};", fields.join("\n")),
            kind,
        )
    };
    let why = match kind {
        0 => {
            "no direction and no location, only how strong it is (and perhaps its colour): light from everywhere"
        }
        1 => "a direction but no location: parallel rays from infinitely far away, like the sun",
        _ => "a location: rays leave that point in all directions",
    };
    Question {
        number,
        kind: Kind::LightStruct,
        prompt: "Which kind of light does this struct describe?".into(),
        code: Some(code),
        pictures: Vec::new(),
        choices: LIGHT_TYPES.iter().map(|s| (*s).to_string()).collect(),
        answer: Answer::Choice(kind),
        asked: None,
        solution: format!(
            "It is {} light: {why}.",
            with_article(LIGHT_TYPES[kind], false)
        ),
        probe: None,
        scene: None,
    }
}

/// A scene lit by one light of `kind` (0 ambient, 1 directional, 2 point).
fn one_light_scene(rng: &mut Rng, kind: usize) -> Scene {
    let mut s = base_scene();
    let colour = Vec3::new(
        rng.range(0.8, 1.0),
        rng.range(0.8, 1.0),
        rng.range(0.8, 1.0),
    );
    let mut l = match kind {
        0 => Light::ambient(rng.range(0.8, 1.2)),
        1 => Light::directional(
            Vec3::new(rng.range(-1.0, 1.0), -1.0, rng.range(-1.0, 0.5)),
            rng.range(0.8, 1.0),
        ),
        _ => Light::point(
            Vec3::new(
                rng.range(-2.0, 2.0),
                rng.range(0.8, 1.4),
                rng.range(1.5, 2.5),
            ),
            rng.range(1.2, 1.6),
        ),
    };
    if let LightKind::Point { attenuation, .. } = &mut l.kind {
        *attenuation = Some([0.3, 0.2, 0.3]);
    }
    l.color = colour;
    if kind == 0 {
        s.materials[0].ka = 0.8;
        s.materials[1].ka = 0.6;
    }
    s.lights.push(l);
    s
}

/// "an ambient", "a point" (capitalised at the start of a sentence).
fn with_article(word: &str, capital: bool) -> String {
    let an = word.starts_with(['a', 'e', 'i', 'o', 'u']);
    match (an, capital) {
        (true, true) => format!("An {word}"),
        (true, false) => format!("an {word}"),
        (false, true) => format!("A {word}"),
        (false, false) => format!("a {word}"),
    }
}

fn light_image(rng: &mut Rng, number: usize) -> Question {
    let kind = rng.below(3);
    let scene = one_light_scene(rng, kind);
    let why = match kind {
        0 => "the ball is a flat disc and the floor is even: the same light reaches every point",
        1 => {
            "the floor is lit evenly (N·L is the same everywhere on a plane) but the ball is shaded"
        }
        _ => {
            "the floor has a bright spot under the bulb and is darker further out, where the rays arrive at a slant: L changes from point to point"
        }
    };
    Question {
        number,
        kind: Kind::LightImage,
        prompt: "This picture is lit by a single light. Which kind?".into(),
        code: None,
        pictures: vec![Picture { scene, bug: None }],
        choices: LIGHT_TYPES.iter().map(|s| (*s).to_string()).collect(),
        answer: Answer::Choice(kind),
        asked: None,
        solution: format!("{} light: {why}.", with_article(LIGHT_TYPES[kind], true)),
        probe: None,
        scene: None,
    }
}

fn light_behaviour(rng: &mut Rng, number: usize) -> Question {
    let cases: [(usize, &str); 8] = [
        (
            1,
            "When the light was turned, the highlight on the ball moved, but the floor stayed evenly lit everywhere.",
        ),
        (
            1,
            "All the shadows in the scene are parallel to each other.",
        ),
        (
            2,
            "The floor is brightest right under the light and gets darker further away from it.",
        ),
        (
            2,
            "The shadows of two balls point away from one spot between them.",
        ),
        (
            0,
            "Moving the light changes nothing in the picture, and the ball looks like a flat disc.",
        ),
        (
            0,
            "Switching this light on makes every pixel of an object brighter by the same amount.",
        ),
        (
            2,
            "Bringing the light closer to the ball makes the lit part of the ball smaller than half of it.",
        ),
        (
            1,
            "Every point of the scene sees the light from exactly the same direction.",
        ),
    ];
    let (kind, text) = *rng.pick(&cases);
    let why = match kind {
        0 => "ambient light has no direction and no position",
        1 => "a directional light's rays are parallel, so L is the same at every point",
        _ => "a point light's rays start at P, so L = (P − S)/|P − S| changes with S",
    };
    Question {
        number,
        kind: Kind::LightBehaviour,
        prompt: format!("{text} Which kind of light is it?"),
        code: None,
        pictures: Vec::new(),
        choices: LIGHT_TYPES.iter().map(|s| (*s).to_string()).collect(),
        answer: Answer::Choice(kind),
        asked: None,
        solution: format!("{} light: {why}.", with_article(LIGHT_TYPES[kind], true)),
        probe: None,
        scene: None,
    }
}

/// The quantities a numeric question can ask for: the probe quantity (its
/// name as lessons write it, so the key is the probe's value of exactly
/// that, [`crate::lesson::path::probe_value`]) and the request in the
/// lecture's words, saying whether the value is clamped.
pub const NUMERIC: &[(&str, &str)] = &[
    (
        "probe.lights[1].n_dot_l",
        "N·L, the cosine of θ before clamping",
    ),
    (
        "probe.lights[1].cos_phi",
        "cos φ as the specular term uses it: max(0, R·V), clamped at 0",
    ),
    (
        "probe.lights[1].diffuse",
        "the diffuse term kd·Is·max(0, N·L)",
    ),
    (
        "probe.lights[1].specular",
        "the specular term ks·Is·max(0, R·V)^n",
    ),
    (
        "probe.color",
        "the total intensity I = ka·Ia + kd·Is·max(0, N·L) + ks·Is·max(0, R·V)^n, before clamping to 1",
    ),
    (
        "probe.lights[1].l.x",
        "the x component of L, the unit vector from S towards the light",
    ),
    ("probe.view.z", "the z component of V = (Q − S)/|Q − S|"),
];

/// The accepted difference for a numeric answer `value`: 1 % of it, at
/// least 0.0005 (the answer is asked to 4 decimals).
#[must_use]
pub fn numeric_tolerance(value: f64) -> f64 {
    (value.abs() * 0.01).max(0.0005)
}

/// True when a guess that needs no computation (0 or 1) would be accepted
/// for `value`.
#[must_use]
pub fn trivially_guessed(value: f64) -> bool {
    let tol = numeric_tolerance(value);
    [0.0, 1.0].iter().any(|g| (value - g).abs() <= tol)
}

pub(crate) fn round2(x: f32) -> f32 {
    (x * 100.0).round() / 100.0
}

/// The quantities asked in configurations with two lights (a point light
/// 1 and a directional light 2): the sum over both, or one light's term.
pub const NUMERIC_TWO_LIGHTS: &[(&str, &str)] = &[
    (
        "probe.color",
        "the total intensity I = ka·Ia + Σ kd·Is·max(0, N·L) + Σ ks·Is·max(0, R·V)^n summed over both lights, before clamping to 1",
    ),
    (
        "probe.lights[2].diffuse",
        "the diffuse term kd·Is·max(0, N·L) of light 2 (the directional light)",
    ),
];

/// The quantities asked with a coloured light and a coloured material:
/// one channel of a term, of I, or the byte on screen.
pub const NUMERIC_COLOURED: &[(&str, &str)] = &[
    (
        "probe.lights[1].diffuse.r",
        "the red channel of the diffuse term kd·Is·Cd·max(0, N·L)",
    ),
    (
        "probe.color.g",
        "the green channel of I = ka·Ia·Cd + kd·Is·Cd·max(0, N·L) + ks·Is·Cs·max(0, R·V)^n, before clamping",
    ),
    (
        "probe.display.b",
        "the blue byte on screen, round(255·min(1, I)) (a whole number)",
    ),
];

/// The quantities asked where N has to be computed from the surface's
/// geometry (a plane's (A, B, C), a triangle's cross product, an implicit
/// surface's gradient): a component of N, N·L, or a component of R.
pub const NUMERIC_NORMALS: &[(&str, &str)] = &[
    (
        "probe.normal.x",
        "the x component of the unit normal N at S",
    ),
    (
        "probe.normal.y",
        "the y component of the unit normal N at S",
    ),
    (
        "probe.normal.z",
        "the z component of the unit normal N at S",
    ),
    (
        "probe.lights[1].n_dot_l",
        "N·L, the cosine of θ before clamping",
    ),
    (
        "probe.lights[1].r.x",
        "the x component of the reflected vector R = 2(N·L)N − L",
    ),
    (
        "probe.lights[1].r.y",
        "the y component of the reflected vector R = 2(N·L)N − L",
    ),
    (
        "probe.lights[1].r.z",
        "the z component of the reflected vector R = 2(N·L)N − L",
    ),
];

/// The quantities asked on a parametric surface, where N is the
/// normalized cross product of the tangents at (u, v).
pub const NUMERIC_PARAMETRIC: &[(&str, &str)] = &[
    (
        "probe.exact_normal.x",
        "the x component of the unit normal N = (dP/du × dP/dv)/|dP/du × dP/dv| at S",
    ),
    (
        "probe.exact_normal.z",
        "the z component of the unit normal N = (dP/du × dP/dv)/|dP/du × dP/dv| at S",
    ),
];

/// The quantities asked with the light behind the surface (N·L < 0): N·L
/// itself, and the specular term, which is 0 however R·V comes out (the
/// prompt says that the light is behind, so 0 is the answer to a stated
/// situation, not a guess).
pub const NUMERIC_BEHIND: &[(&str, &str)] = &[
    (
        "probe.lights[1].n_dot_l",
        "N·L, the cosine of θ before clamping",
    ),
    (
        "probe.lights[1].r_dot_v",
        "R·V before clamping (R = 2(N·L)N − L as written, although the light is behind)",
    ),
    (
        "probe.lights[1].specular",
        "the specular term ks·Is·max(0, R·V)^n as the lecture's model gives it when the light is behind the surface",
    ),
];

/// Every quantity a numeric question may ask for.
#[must_use]
pub fn numeric_quantities() -> Vec<&'static str> {
    let mut all: Vec<&str> = NUMERIC
        .iter()
        .chain(NUMERIC_TWO_LIGHTS)
        .chain(NUMERIC_COLOURED)
        .chain(NUMERIC_NORMALS)
        .chain(NUMERIC_PARAMETRIC)
        .chain(NUMERIC_BEHIND)
        .map(|(q, _)| *q)
        .collect();
    all.sort_unstable();
    all.dedup();
    all
}

/// The surfaces and lights of the lecture a numeric question is set in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Setting {
    /// S on the floor, one white point light.
    FloorPoint,
    /// S on the floor, one white directional light.
    FloorSun,
    /// S on a sphere (N = (S − C)/r), one white point light.
    Ball,
    /// S on the floor, a point light and a directional light.
    TwoLights,
    /// S on the floor, a coloured point light and a coloured material.
    Coloured,
    /// S on a tilted plane Ax + By + Cz + D = 0 with |(A, B, C)| != 1
    /// (N = (A, B, C)/|(A, B, C)|), one white point light.
    TiltedPlane,
    /// S in a triangle V0 V1 V2 (N = normalize((V1 − V0) × (V2 − V0)), the
    /// right-hand rule), one white point light.
    Triangle,
    /// S on the ellipsoid x²/a + (y − 1)²/b + z²/c − 1 = 0 (N = grad f/|grad f|),
    /// one white point light.
    Ellipsoid,
    /// S on the parametric surface P(u, v) = (v, h(u, v), u) at a stated
    /// (u, v) (N from dP/du × dP/dv), one white point light.
    Parametric,
    /// S on the floor with a point light below it (N·L < 0).
    Behind,
}

impl Setting {
    /// True for the settings where N is computed from the geometry.
    fn derives_normal(self) -> bool {
        matches!(
            self,
            Setting::TiltedPlane | Setting::Triangle | Setting::Ellipsoid | Setting::Parametric
        )
    }
}

/// A random configuration in one of the lecture's settings (a surface, its
/// lights, an eye Q, a material); the camera looks from Q at S, so a 1x1
/// image's only pixel sees S. Configurations whose answer a guess of 0 or
/// 1 would pass are drawn again.
fn numeric(rng: &mut Rng, number: usize) -> Question {
    let setting = *rng.pick(&[
        Setting::FloorPoint,
        Setting::FloorSun,
        Setting::Ball,
        Setting::TwoLights,
        Setting::Coloured,
        Setting::TiltedPlane,
        Setting::Triangle,
        Setting::Ellipsoid,
        Setting::Parametric,
        Setting::Behind,
    ]);
    let (asked, what) = match setting {
        Setting::TwoLights => *rng.pick(NUMERIC_TWO_LIGHTS),
        Setting::Coloured => *rng.pick(NUMERIC_COLOURED),
        Setting::Parametric => *rng.pick(NUMERIC_PARAMETRIC),
        Setting::Behind => *rng.pick(NUMERIC_BEHIND),
        s if s.derives_normal() => *rng.pick(NUMERIC_NORMALS),
        _ => *rng.pick(NUMERIC),
    };
    let mut tries = 0;
    loop {
        tries += 1;
        let (scene, pr) = numeric_configuration(rng, setting);
        let value = crate::lesson::path::probe_value(&pr, asked)
            .ok()
            .and_then(|v| v.as_f64())
            .unwrap_or(0.0);
        // Lit from the front, or (the stated situation) clearly from behind.
        let lit = if setting == Setting::Behind {
            pr.lights
                .iter()
                .all(|l| l.n_dot_l < -0.05 && l.r_dot_v.abs() > 0.05)
        } else {
            pr.lights.iter().all(|l| l.n_dot_l > 0.05)
        };
        // Only the specular term of a light behind may be 0, and the
        // prompt says that the light is behind.
        let zero_stated = setting == Setting::Behind && asked.ends_with("specular");
        let guessed = trivially_guessed(value) && !zero_stated;
        // The pixel must show the stated S from the side N points to (a
        // ray that met the ellipsoid's far side first, or a flipped
        // normal, would make the stated N wrong).
        let seen = pr
            .point
            .is_some_and(|p| Vec3::from(p).distance(scene.camera.target) < 1e-3)
            && pr.flipped != Some(true);
        if (guessed || !pr.hit || !lit || !seen) && tries < 300 {
            continue;
        }
        return numeric_question(number, asked, what, scene, pr, value);
    }
}

pub(crate) fn v3r(rng: &mut Rng, lo: [f32; 3], hi: [f32; 3]) -> Vec3 {
    Vec3::new(
        round2(rng.range(lo[0], hi[0])),
        round2(rng.range(lo[1], hi[1])),
        round2(rng.range(lo[2], hi[2])),
    )
}

pub(crate) fn numeric_configuration(rng: &mut Rng, setting: Setting) -> (Scene, Probe) {
    let q = v3r(rng, [-3.0, 1.0, 2.0], [3.0, 4.0, 5.0]);
    let p = v3r(rng, [-3.0, 1.0, -3.0], [3.0, 4.0, 3.0]);
    let ka = round2(rng.range(0.05, 0.3));
    let kd = round2(rng.range(0.3, 0.8));
    let ks = round2(rng.range(0.2, 0.8));
    let n = *rng.pick(&[1.0f32, 2.0, 4.0, 8.0, 10.0, 20.0]);
    let ia = round2(rng.range(0.1, 0.4));
    let is = round2(rng.range(0.5, 1.0));
    let mut m = Material::new("surface", ka, kd, ks, n);
    m.color = Vec3::ONE;
    let (s_point, shape) = if setting.derives_normal() {
        derived_surface(rng, setting, q)
    } else if setting == Setting::Ball {
        let c = v3r(rng, [-0.5, 0.8, -0.5], [0.5, 1.2, 0.5]);
        let r = round2(rng.range(0.6, 1.2));
        // A point of the half facing the eye, given to 2 decimals and put
        // back on the sphere (so that N = (S − C)/r holds exactly as stated).
        let toward = (q - c).normalize_or(Vec3::Z);
        let side = toward.any_orthonormal_vector();
        let d = (toward + side * rng.range(-0.5, 0.5)).normalize_or(toward);
        (
            c + d * r,
            Shape::Sphere {
                center: c,
                radius: r,
            },
        )
    } else {
        (
            Vec3::new(
                round2(rng.range(-1.0, 1.0)),
                0.0,
                round2(rng.range(-1.0, 1.0)),
            ),
            Shape::Plane {
                coefficients: [0.0, 1.0, 0.0, 0.0],
            },
        )
    };
    let sun = || Light::directional(Vec3::new(0.0, -1.0, 0.0), is);
    let mut lights = vec![Light::ambient(ia)];
    match setting {
        Setting::FloorSun => {
            let mut l = sun();
            l.kind = LightKind::Directional {
                direction: v3r(rng, [-1.0, -1.0, -1.0], [1.0, -0.3, 1.0]),
            };
            lights.push(l);
        }
        Setting::TwoLights => {
            lights.push(Light::point(p, is));
            let mut l = sun();
            l.intensity = round2(rng.range(0.3, 0.7));
            l.kind = LightKind::Directional {
                direction: v3r(rng, [-1.0, -1.0, -1.0], [1.0, -0.3, 1.0]),
            };
            lights.push(l);
        }
        Setting::Coloured => {
            let mut l = Light::point(p, is);
            l.color = v3r(rng, [0.3, 0.3, 0.3], [1.0, 1.0, 1.0]);
            lights.push(l);
            m.color = v3r(rng, [0.2, 0.2, 0.2], [1.0, 1.0, 1.0]);
        }
        Setting::Behind => {
            let below = Vec3::new(p.x, -p.y, p.z);
            lights.push(Light::point(below, is));
        }
        Setting::FloorPoint
        | Setting::Ball
        | Setting::TiltedPlane
        | Setting::Triangle
        | Setting::Ellipsoid
        | Setting::Parametric => lights.push(Light::point(p, is)),
    }
    let scene = Scene {
        camera: Camera {
            eye: q,
            target: s_point,
            up: Vec3::Y,
            fov_y: 30.0,
        },
        render: RenderSettings {
            terms: Terms::ALL,
            model: Model::Phong,
            ..RenderSettings::default()
        },
        effects: Effects::default(),
        materials: vec![m],
        lights,
        objects: vec![Object {
            name: Some("surface".into()),
            shape,
            material: 0,
        }]
        .into(),
    };
    let pr = probe::probe(&scene, 1, 1, 0, 0);
    (scene, pr)
}

/// S and a surface whose normal at S the student derives, oriented so
/// that the eye `q` sees the side the stated N points to.
fn derived_surface(rng: &mut Rng, setting: Setting, q: Vec3) -> (Vec3, Shape) {
    match setting {
        Setting::TiltedPlane => {
            let whole = |rng: &mut Rng, lo: f32, hi: f32| rng.range(lo, hi).round();
            let (a, b, c) = (
                whole(rng, -2.0, 2.0),
                whole(rng, 1.0, 3.0),
                whole(rng, -2.0, 2.0),
            );
            let s = v3r(rng, [-1.0, 0.0, -1.0], [1.0, 1.0, 1.0]);
            let abc = Vec3::new(a, b, c);
            let mut k = [a, b, c, round2(-abc.dot(s))];
            // S is on the plane to 2 decimals: D is chosen for it.
            if abc.dot(q) + k[3] < 0.0 {
                k = k.map(|x| -x);
            }
            (s, Shape::Plane { coefficients: k })
        }
        Setting::Triangle => {
            let r1 = |rng: &mut Rng, lo: [f32; 3], hi: [f32; 3]| {
                let v = v3r(rng, lo, hi);
                (v * 10.0).round() / 10.0
            };
            let v0 = r1(rng, [-1.5, 0.0, -1.0], [-0.5, 0.5, 0.0]);
            let mut v1 = r1(rng, [0.5, 0.0, -1.0], [1.5, 0.5, 0.0]);
            let mut v2 = r1(rng, [-0.5, 1.0, -0.5], [0.5, 2.0, 0.5]);
            // The right-hand rule: seen from the eye, V0 V1 V2 run
            // counter-clockwise, so the cross product points at the eye.
            let centre = (v0 + v1 + v2) / 3.0;
            if (v1 - v0).cross(v2 - v0).dot(q - centre) < 0.0 {
                std::mem::swap(&mut v1, &mut v2);
            }
            // S at barycentric weights given to 2 decimals.
            let (w1, w2) = (round2(rng.range(0.15, 0.45)), round2(rng.range(0.15, 0.45)));
            let s = v0 + (v1 - v0) * w1 + (v2 - v0) * w2;
            let mesh = crate::geometry::Mesh::new(
                crate::geometry::MeshSource::Inline,
                vec![v0, v1, v2],
                &[[0, 1, 2]],
                false,
            );
            (s, Shape::Mesh(std::sync::Arc::new(mesh)))
        }
        Setting::Parametric => {
            // P(u, v) = (v, h, u) with h = 0.5 + a u^2 + b v^2: the tangents
            // are (0, 2au, 1) and (1, 2bv, 0), their cross product
            // (-2bv, 1, -2au) points up, to the eye.
            let (a, b) = (
                *rng.pick(&[0.2f32, 0.3, 0.5]),
                *rng.pick(&[-0.3f32, 0.2, 0.4]),
            );
            let (u, v) = (round2(rng.range(-0.8, 0.8)), round2(rng.range(-0.8, 0.8)));
            let h = |u: f32, v: f32| 0.5 + a * u * u + b * v * v;
            let s = Vec3::new(v, h(u, v), u);
            let parse = |t: &str| crate::geometry::formula::Formula::parse(t, &["u", "v"]);
            match (
                parse("v"),
                parse(&format!("0.5 + {a}*u^2 + {b}*v^2")),
                parse("u"),
            ) {
                (Ok(x), Ok(y), Ok(z)) => (
                    s,
                    Shape::Parametric(std::sync::Arc::new(crate::geometry::Parametric::new(
                        x,
                        y,
                        z,
                        [-1.0, 1.0],
                        [-1.0, 1.0],
                        [96, 96],
                    ))),
                ),
                // (Fixed text; were it ever refused, a flat floor.)
                _ => (
                    Vec3::new(v, 0.0, u),
                    Shape::Plane {
                        coefficients: [0.0, 1.0, 0.0, 0.0],
                    },
                ),
            }
        }
        _ => {
            let (a, b, c) = (
                *rng.pick(&[1.0f32, 2.0, 4.0]),
                *rng.pick(&[1.0f32, 2.0, 4.0]),
                *rng.pick(&[1.0f32, 2.0, 4.0]),
            );
            let text = format!("x^2/{a} + (y - 1)^2/{b} + z^2/{c} - 1");
            let f = crate::geometry::formula::Formula::parse(&text, &["x", "y", "z"]);
            // A point of the half facing the eye, scaled onto the surface.
            let toward = (q - Vec3::Y).normalize_or(Vec3::Z);
            let side = toward.any_orthonormal_vector();
            let d = (toward + side * rng.range(-0.6, 0.6)).normalize_or(toward);
            let scale = 1.0 / (d.x * d.x / a + d.y * d.y / b + d.z * d.z / c).sqrt();
            let s = Vec3::Y + d * scale;
            let half = Vec3::new(a.sqrt(), b.sqrt(), c.sqrt()) + 0.1;
            match f {
                Ok(f) => (
                    s,
                    Shape::Implicit(std::sync::Arc::new(crate::geometry::Implicit {
                        f,
                        bounds: (Vec3::Y - half, Vec3::Y + half),
                    })),
                ),
                // (The formula is fixed text; were it ever refused, the
                // question falls back to the unit sphere.)
                Err(_) => (
                    Vec3::Y + d,
                    Shape::Sphere {
                        center: Vec3::Y,
                        radius: 1.0,
                    },
                ),
            }
        }
    }
}

pub(crate) fn p3(v: Vec3) -> String {
    // (`+ 0.0` turns a -0.0 into 0.0, which would print as "-0.00".)
    format!("({:.2}, {:.2}, {:.2})", v.x + 0.0, v.y + 0.0, v.z + 0.0)
}

/// How the prompt of a numeric question (and a worksheet) states where S
/// lies and how its normal is found: "lies on the sphere with centre C = ..."
pub(crate) fn describe_surface(scene: &Scene, pr: &Probe) -> String {
    let Some(object) = scene.objects.first() else {
        return "lies on no surface".to_string();
    };
    match &object.shape {
        &Shape::Sphere { center, radius } => format!(
            "lies on the sphere with centre C = {} and radius r = {radius} (N = (S − C)/r)",
            p3(center)
        ),
        &Shape::Plane { coefficients: k } if k != [0.0, 1.0, 0.0, 0.0] => format!(
            "lies on the plane Ax + By + Cz + D = 0 with (A, B, C, D) = ({}, {}, {}, {}); \
             its unit normal is N = (A, B, C)/|(A, B, C)|, on the side the eye is",
            k[0], k[1], k[2], k[3]
        ),
        Shape::Mesh(m) => match m.corners(0) {
            Some([v0, v1, v2]) => format!(
                "lies in the triangle V0 = {}, V1 = {}, V2 = {}; its unit normal is \
                 N = (V1 − V0) × (V2 − V0) normalized (the right-hand rule: the eye sees \
                 V0, V1, V2 counter-clockwise)",
                p3(v0),
                p3(v1),
                p3(v2)
            ),
            None => "lies in a triangle".to_string(),
        },
        Shape::Parametric(ps) => {
            let uv = pr
                .normal_derivation
                .as_ref()
                .and_then(|d| match d {
                    crate::probe::NormalDerivation::Parametric { uv, .. } => Some(*uv),
                    _ => None,
                })
                .unwrap_or([0.0, 0.0]);
            format!(
                "lies on the parametric surface P(u, v) = ({}, {}, {}), at (u, v) = ({:.4}, {:.4}); \
                 its unit normal is N = (dP/du × dP/dv)/|dP/du × dP/dv| there",
                ps.x.text, ps.y.text, ps.z.text, uv[0], uv[1]
            )
        }
        Shape::Implicit(f) => format!(
            "lies on the implicit surface f(x, y, z) = {} = 0; its unit normal is \
             N = grad f/|grad f| (the gradient of f at S, normalized)",
            f.f.text
        ),
        _ => "lies on the floor y = 0 (N = (0, 1, 0))".to_string(),
    }
}

fn numeric_question(
    number: usize,
    asked: &str,
    what: &str,
    scene: Scene,
    pr: Probe,
    value: f64,
) -> Question {
    let m = &scene.materials[0];
    let s_point = pr.point.map_or(scene.camera.target, Vec3::from);
    let surface = describe_surface(&scene, &pr);
    let colour = |c: Vec3| {
        if c == Vec3::ONE {
            "white".to_string()
        } else {
            format!("colour {}", p3(c))
        }
    };
    let mut lights = Vec::new();
    for (i, l) in scene.lights.iter().enumerate() {
        match l.kind {
            LightKind::Point { position, .. } => lights.push(format!(
                "a {} point light (light {i}) of intensity Is = {} is at P = {}",
                colour(l.color),
                l.intensity,
                p3(position)
            )),
            LightKind::Directional { direction } => lights.push(format!(
                "a {} directional light (light {i}) of intensity Is = {} has rays travelling along d = {} (L = −d/|d|)",
                colour(l.color),
                l.intensity,
                p3(direction)
            )),
            LightKind::Ambient => {}
        }
    }
    let material = if m.color == Vec3::ONE {
        "white".to_string()
    } else {
        format!("of colour Cd = {} (Cs white)", p3(m.color))
    };
    let mut lights = lights.join("; ");
    if let Some(first) = lights.get(..1) {
        lights = first.to_uppercase() + &lights[1..];
    }
    let decimals = if asked.contains("display") {
        ""
    } else {
        " (4 decimals)"
    };
    let prompt = format!(
        "A surface point S = ({:.4}, {:.4}, {:.4}) {surface}. {lights}; the eye is at Q = {}; the ambient light is Ia = {}. \
         The material is {material} with ka = {}, kd = {}, ks = {}, n = {}. With L pointing from S \
         towards the light, V = (Q − S)/|Q − S| and R = 2(N·L)N − L, compute {what}{decimals}.",
        s_point.x,
        s_point.y,
        s_point.z,
        p3(scene.camera.eye),
        scene.lights[0].intensity,
        m.ka,
        m.kd,
        m.ks,
        m.n
    );
    Question {
        number,
        kind: Kind::Numeric,
        prompt,
        code: None,
        pictures: Vec::new(),
        choices: Vec::new(),
        answer: Answer::Number {
            value,
            tolerance: numeric_tolerance(value),
        },
        asked: Some(asked.to_string()),
        solution: pr.explain(),
        probe: Some(pr),
        scene: Some(scene),
    }
}

/// The share of the pixels of two RGBA8 images of one size where some
/// channel differs by at least `codes`.
#[must_use]
pub fn visible_share(a: &[u8], b: &[u8], codes: u8) -> f32 {
    let n = a.len().min(b.len()) / 4;
    if n == 0 {
        return 0.0;
    }
    let differ = a
        .chunks(4)
        .zip(b.chunks(4))
        .filter(|(p, q)| (0..3).any(|c| p[c].abs_diff(q[c]) >= codes))
        .count();
    differ as f32 / n as f32
}

/// A spot-the-bug scene for `bug`, made plainer by `strength` (0, 1, 2,
/// ...): the mistakes that only shift a dark region by a few codes (no
/// clamp of N·L, ambient counted per light) need a strong ambient term,
/// and the second one several lights, to show.
fn spot_the_bug_scene(rng: &mut Rng, bug: Misconception, strength: f32) -> Scene {
    let mut scene = base_scene();
    // A highlight on the unlit side only shows with light from behind.
    let position = if bug == Misconception::SpecularOnUnlitSide {
        scene.materials[0].n = 6.0;
        Vec3::new(
            rng.range(-1.0, 1.0),
            rng.range(1.5, 2.5),
            rng.range(-4.0, -3.0),
        )
    } else {
        Vec3::new(
            rng.range(1.5, 3.0),
            rng.range(2.5, 4.0),
            rng.range(1.0, 2.5),
        )
    };
    scene.lights = vec![Light::ambient(0.25), Light::point(position, 0.9)];
    match bug {
        Misconception::NoClampOfNDotL => {
            // The unclamped (negative) diffuse eats the ambient glow of the
            // ball's dark side: make that glow bright.
            scene.lights[0].intensity = 0.5 + 0.15 * strength;
            scene.materials[0].ka = 0.5 + 0.1 * strength;
            scene.materials[0].kd = 0.8;
            scene.materials[1].ka = 0.5;
        }
        Misconception::AmbientPerLight => {
            scene.lights[0].intensity = 0.35 + 0.1 * strength;
            scene.materials[0].ka = 0.35 + 0.1 * strength;
            scene.materials[1].ka = 0.35;
            for k in 0..(1 + strength as usize) {
                scene.lights.push(Light::directional(
                    Vec3::new(-1.0 + k as f32 * 0.3, -1.0, -0.5),
                    0.15,
                ));
            }
        }
        Misconception::SpecularOnUnlitSide => {
            // A broad, strong highlight where N·L <= 0.
            scene.materials[0].n = (6.0 - 1.5 * strength).max(1.0);
            scene.materials[0].ks = (0.5 + 0.1 * strength).min(1.0);
            scene.lights[1].intensity = 0.9 + 0.3 * strength;
        }
        _ => {
            scene.lights[1].intensity = 0.9 + 0.2 * strength;
        }
    }
    scene
}

/// "Picture A is correct, picture B has one mistake: which?" The scene
/// is made plainer until B differs from A by at least 40 codes on 3 % of
/// its pixels (checked on a small image), so the mistake can be seen.
fn spot_the_bug(rng: &mut Rng, number: usize) -> Question {
    let bug_index = rng.below(Misconception::ALL.len());
    let bug = Misconception::ALL[bug_index];
    let mut scene = spot_the_bug_scene(rng, bug, 0.0);
    for strength in 1..6 {
        let (w, h) = (80, 60);
        let right = crate::render::render(&scene, w, h).rgba;
        let wrong = crate::lesson::misconception::render(&scene, w, h, bug);
        if visible_share(&right, &wrong, 40) >= 0.03 {
            break;
        }
        scene = spot_the_bug_scene(rng, bug, strength as f32);
    }
    // Choices: the right bug and three others, shuffled.
    let mut others: Vec<usize> = (0..Misconception::ALL.len())
        .filter(|&i| i != bug_index)
        .collect();
    rng.shuffle(&mut others);
    let mut choice_bugs = vec![bug_index];
    choice_bugs.extend(others.into_iter().take(3));
    rng.shuffle(&mut choice_bugs);
    let answer = choice_bugs
        .iter()
        .position(|&i| i == bug_index)
        .unwrap_or(0);
    Question {
        number,
        kind: Kind::SpotTheBug,
        prompt: "Picture A is correct. Picture B was rendered by a shader with one mistake. Which?"
            .into(),
        code: None,
        pictures: vec![
            Picture {
                scene: scene.clone(),
                bug: None,
            },
            Picture {
                scene,
                bug: Some(bug),
            },
        ],
        choices: choice_bugs
            .iter()
            .map(|&i| Misconception::ALL[i].describe().to_string())
            .collect(),
        answer: Answer::Choice(answer),
        asked: None,
        solution: format!("The mistake: {}.", bug.describe()),
        probe: None,
        scene: None,
    }
}

/// The size the predict questions are computed at.
pub const PREDICT_SIZE: (u32, u32) = (160, 120);

/// The pixel (as fractions) where the specular term of object 0 (the ball)
/// is largest: the highlight's peak.
#[must_use]
pub fn highlight_peak(scene: &Scene) -> Option<[f32; 2]> {
    let (w, h) = PREDICT_SIZE;
    let mut best: Option<(f32, u32, u32)> = None;
    for y in 0..h {
        for x in 0..w {
            let p = probe::probe(scene, w, h, x, y);
            if p.object != Some(0) {
                continue;
            }
            let s: f32 = p
                .lights
                .iter()
                .map(|l| l.specular.iter().copied().fold(0.0, f32::max))
                .sum();
            if best.is_none_or(|b| s > b.0) {
                best = Some((s, x, y));
            }
        }
    }
    best.filter(|b| b.0 > 0.0)
        .map(|(_, x, y)| [(x as f32 + 0.5) / w as f32, (y as f32 + 0.5) / h as f32])
}

/// The ball's (object 0's) normal N at fraction `at` of a `size` image of
/// `scene`, or None when that pixel does not see the ball.
#[must_use]
pub fn ball_normal_at(scene: &Scene, at: [f32; 2], size: (u32, u32)) -> Option<Vec3> {
    let (w, h) = (size.0.max(1), size.1.max(1));
    let (x, y) = crate::lesson::pixel_at(at, (w, h));
    let pr = probe::probe(scene, w, h, x, y);
    (pr.object == Some(0))
        .then_some(pr.normal)
        .flatten()
        .map(Vec3::from)
}

/// The angle in degrees between the ball's normals at two image points of
/// a [`PREDICT_SIZE`] picture, or None when a point misses the ball.
#[must_use]
pub fn angle_between_points(scene: &Scene, a: [f32; 2], b: [f32; 2]) -> Option<f32> {
    let (na, nb) = (
        ball_normal_at(scene, a, PREDICT_SIZE)?,
        ball_normal_at(scene, b, PREDICT_SIZE)?,
    );
    Some(na.dot(nb).clamp(-1.0, 1.0).acos().to_degrees())
}

/// "Click where the highlight will be": the picture is shown without its
/// specular term; the answer is the highlight's peak.
fn predict(rng: &mut Rng, number: usize) -> Question {
    let mut scene = base_scene();
    scene.materials[0].n = 60.0;
    scene.materials[0].ks = 0.8;
    let p = Vec3::new(
        rng.range(-3.0, 3.0),
        rng.range(1.5, 4.0),
        rng.range(1.0, 4.0),
    );
    scene.lights = vec![Light::ambient(0.2), Light::point(p, 0.9)];
    let (u, v) = highlight_peak(&scene).map_or((0.5, 0.4), |[u, v]| (u, v));
    let (w, h) = PREDICT_SIZE;
    let (x, y) = crate::lesson::pixel_at([u, v], PREDICT_SIZE);
    let peak = probe::probe(&scene, w, h, x, y);
    let point = peak.point.unwrap_or([0.0, 1.0, 1.0]);
    let normal = peak.normal.unwrap_or([0.0, 0.0, 1.0]);
    Question {
        number,
        kind: Kind::Predict,
        prompt: format!(
            "The bulb is at P = ({:.1}, {:.1}, {:.1}); the eye looks from (0, 1.5, 5). The picture shows the \
             ball without its highlight. Click where the highlight's brightest point will be.",
            p.x, p.y, p.z
        ),
        code: None,
        pictures: vec![Picture { scene, bug: None }],
        choices: Vec::new(),
        answer: Answer::Point {
            u,
            v,
            degrees: 10.0,
            point,
            normal,
        },
        asked: None,
        solution: "The highlight is where R = 2(N·L)N − L points at the eye, i.e. where N is half-way between L and V, so N is parallel to L + V.".into(),
        probe: None,
        scene: None,
    }
}

/// Generates `count` questions of the given kinds (all kinds if empty),
/// cycling through them, from `seed`.
#[must_use]
pub fn generate(seed: u64, count: usize, kinds: &[Kind]) -> Vec<Question> {
    let kinds: &[Kind] = if kinds.is_empty() { &Kind::ALL } else { kinds };
    let mut rng = Rng::new(seed);
    (0..count)
        .map(|i| {
            let number = i + 1;
            match kinds[i % kinds.len()] {
                Kind::LightStruct => light_struct(&mut rng, number),
                Kind::LightImage => light_image(&mut rng, number),
                Kind::LightBehaviour => light_behaviour(&mut rng, number),
                Kind::Numeric => numeric(&mut rng, number),
                Kind::SpotTheBug => spot_the_bug(&mut rng, number),
                Kind::Predict => predict(&mut rng, number),
            }
        })
        .collect()
}

/// Why a typed answer cannot be read ([`parse_response`]). Its `Display`
/// is what the student is told before being asked again.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ResponseError {
    /// Nothing was typed.
    Empty,
    /// A numeric question's answer that is not a finite number.
    NotANumber(String),
    /// Neither a choice's letter nor a word only one choice starts with.
    NotAChoice {
        /// What was typed (trimmed).
        text: String,
        /// The letters of the choices, in order (`"abcd"`).
        letters: String,
    },
}

impl std::fmt::Display for ResponseError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Empty => f.write_str("type an answer"),
            Self::NotANumber(t) => write!(f, "'{t}' is not a number; type e.g. 0.4321"),
            Self::NotAChoice { text, letters } => write!(
                f,
                "'{text}' is not one of the choices; type a letter ({}) or the choice's word",
                letters
                    .chars()
                    .map(String::from)
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        }
    }
}

impl std::error::Error for ResponseError {}

/// Reads a typed answer to `q`: for a choice, its letter alone ("b") or
/// its words ("point", "Point light", "direc": a word that starts one
/// choice only); for a number, a decimal with a point or a comma.
///
/// # Errors
/// What was not understood, and what to type instead (the terminal quiz
/// asks again: an entry it cannot read costs no point).
pub fn parse_response(q: &Question, line: &str) -> Result<Response, ResponseError> {
    let t = line.trim();
    if t.is_empty() {
        return Err(ResponseError::Empty);
    }
    if q.choices.is_empty() {
        return t
            .replace(',', ".")
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .map(Response::Number)
            .ok_or_else(|| ResponseError::NotANumber(t.to_string()));
    }
    let letters: String = (0..q.choices.len())
        .map(|i| char::from(b'a' + i as u8))
        .collect();
    let lower = t.to_lowercase();
    let mut chars = lower.chars();
    if let (Some(c), None) = (chars.next(), chars.next())
        && let Some(i) = letters.find(c)
    {
        return Ok(Response::Choice(i));
    }
    // Words: the whole choice, or a start of it (at least 3 letters) that
    // only one choice has.
    let word = lower.trim_end_matches(" light").trim();
    if let Some(i) = q.choices.iter().position(|c| c.to_lowercase() == word) {
        return Ok(Response::Choice(i));
    }
    let starts: Vec<usize> = q
        .choices
        .iter()
        .enumerate()
        .filter(|(_, c)| word.chars().count() >= 3 && c.to_lowercase().starts_with(word))
        .map(|(i, _)| i)
        .collect();
    match starts.as_slice() {
        [i] => Ok(Response::Choice(*i)),
        _ => Err(ResponseError::NotAChoice {
            text: t.to_string(),
            letters,
        }),
    }
}

/// Scores of a finished quiz as CSV: one row per question, with the
/// student's name and the seed (so a lecturer can tell the files apart and
/// regenerate the questions).
#[must_use]
pub fn scores_csv(
    student: &str,
    seed: u64,
    questions: &[Question],
    responses: &[Option<Response>],
) -> String {
    let esc = |t: &str| format!("\"{}\"", t.replace('"', "\"\""));
    let mut s = String::from("student,seed,number,kind,your_answer,correct_answer,correct\n");
    for (q, r) in questions.iter().zip(responses) {
        let yours = match r {
            Some(Response::Choice(i)) => q.choices.get(*i).cloned().unwrap_or_default(),
            Some(Response::Number(x)) => format!("{x}"),
            Some(Response::Point(u, v) | Response::Seen { u, v, .. }) => {
                format!("({u:.3}, {v:.3})")
            }
            None => String::new(),
        };
        s += &format!("{},{seed},", esc(student.trim()));
        let ok = r.as_ref().is_some_and(|r| q.grade(r).correct);
        s += &format!(
            "{},{},{},{},{}\n",
            q.number,
            q.kind.name(),
            esc(&yours),
            esc(&q.answer_text()),
            ok
        );
    }
    s
}
