//! The lecture's computation at a surface point, as a worksheet.
//!
//! The lecture works one example by hand: a light at P, a viewer at Q, a
//! surface point S with its normal, and then, in order, the unit vectors
//! L, V and N, the reflected vector R = 2(N·L)N − L, the cosines, the three
//! terms and the intensity I. A [`Sheet`] is that example with numbers: the
//! student is given P, Q, S, the surface and the material and types each
//! step's value; [`Step::check`] grades it on the spot.
//!
//! A wrong value is compared with the values the usual mistakes give (L
//! from the light to S, an unnormalized L, R = 2(N·L)N + L, a missing
//! clamp, the ambient term counted once per light, ...), so the feedback
//! can name the mistake instead of only saying "wrong". After a wrong step
//! the student may try again or take the correct value and go on ([`Run`]):
//! every later step is keyed on the correct values, never on the student's
//! slip, so one early mistake does not spoil the rest of the sheet.
//!
//! **Keys by construction.** Every answer is read from the probe of the
//! sheet's own scene ([`crate::probe`]), the same code that shades the
//! pixel, so a key cannot disagree with what Light Lab draws. The wrong
//! values of the mistakes are computed here from the probe's unit vectors;
//! a mistake whose value happens to equal the answer (no clamp when R·V is
//! positive, no exponent when n = 1) is left out of that step.
//!
//! Each sheet has two lights besides the ambient one: the lecture's point
//! light at P, whose terms the student computes, and a directional light
//! whose two terms are given, so that I is a sum over lights (and the
//! "ambient per light" mistake can be seen). One sheet in four puts the
//! eye where R·V < 0, so that the clamp max(0, R·V) decides the specular
//! term.
//!
//! Pure: no file or terminal I/O. The app ([`crate::app`]) and the
//! command line (`lightlab worksheet`) drive a [`Run`]; the exports are in
//! [`crate::io::worksheet`].

use super::misconception::Misconception;
use super::quiz::{self, Rng, Setting};
use crate::probe::{self, Probe};
use crate::scene::{Light, Scene, Shape};
use glam::{DVec3, Vec3};
use serde::Serialize;

/// The absolute floor of the accepted difference: a student who rounds
/// every intermediate value to 4 decimals drifts by a few 0.0001 by the
/// end of the sheet.
pub const FLOOR: f64 = 0.002;

/// The relative part of the accepted difference (1 %, as in the quiz).
pub const RELATIVE: f64 = 0.01;

/// One step of the lecture's computation, in the lecture's order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StepId {
    /// L = (P − S)/|P − S|.
    L,
    /// V = (Q − S)/|Q − S|.
    V,
    /// N, from the surface.
    N,
    /// R_vec = 2(N·L)N − L.
    RVec,
    /// R = R_vec/|R_vec|.
    R,
    /// cos θ = max(0, N·L).
    CosTheta,
    /// cos^n φ = max(0, R·V)^n.
    CosPhiN,
    /// The ambient term ka·Ia.
    Ambient,
    /// The point light's diffuse term kd·Is·cos θ.
    Diffuse,
    /// The point light's specular term ks·Is·cos^n φ.
    Specular,
    /// I, summed over the lights, before clamping.
    Intensity,
    /// The byte on screen, round(255·min(1, I)).
    Byte,
}

impl StepId {
    /// Every step, in the lecture's order.
    pub const ALL: [StepId; 12] = [
        StepId::L,
        StepId::V,
        StepId::N,
        StepId::RVec,
        StepId::R,
        StepId::CosTheta,
        StepId::CosPhiN,
        StepId::Ambient,
        StepId::Diffuse,
        StepId::Specular,
        StepId::Intensity,
        StepId::Byte,
    ];

    /// The step's symbol, as the lecture writes it.
    #[must_use]
    pub fn symbol(self) -> &'static str {
        match self {
            StepId::L => "L",
            StepId::V => "V",
            StepId::N => "N",
            StepId::RVec => "R_vec",
            StepId::R => "R",
            StepId::CosTheta => "cos θ",
            StepId::CosPhiN => "cos^n φ",
            StepId::Ambient => "ambient term",
            StepId::Diffuse => "diffuse term",
            StepId::Specular => "specular term",
            StepId::Intensity => "I",
            StepId::Byte => "byte",
        }
    }

    /// True for the steps whose value is a vector (three components).
    #[must_use]
    pub fn is_vector(self) -> bool {
        matches!(
            self,
            StepId::L | StepId::V | StepId::N | StepId::RVec | StepId::R
        )
    }
}

/// A step's value: a number or a vector.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Value {
    /// A number.
    Scalar(f64),
    /// A vector (x, y, z).
    Vector([f64; 3]),
}

impl Value {
    /// The value as the sheet prints it: 4 decimals, a byte as a whole
    /// number.
    #[must_use]
    pub fn text(&self, id: StepId) -> String {
        // (`+ 0.0` turns -0.0 into 0.0, which would print as "-0.0000".)
        match *self {
            Value::Scalar(x) if id == StepId::Byte => format!("{:.0}", x + 0.0),
            Value::Scalar(x) => format!("{:.4}", x + 0.0),
            Value::Vector([x, y, z]) => {
                format!("({:.4}, {:.4}, {:.4})", x + 0.0, y + 0.0, z + 0.0)
            }
        }
    }

    fn vector(v: DVec3) -> Value {
        Value::Vector(v.to_array())
    }
}

/// A typical mistake at one step.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Mistake {
    /// L = (S − P)/|S − P|: from the light to S.
    LFromLightToS,
    /// L = P − S, not divided by its length.
    LNotNormalized,
    /// V = (S − Q)/|S − Q|: from the eye to S.
    VFromEyeToS,
    /// V = Q − S, not divided by its length.
    VNotNormalized,
    /// N not divided by its length (S − C, (A, B, C), the raw cross product).
    NNotNormalized,
    /// −N: the normal of the side the eye does not see (for a triangle,
    /// the cross product in the wrong order).
    NReversed,
    /// R = 2(N·L)N + L.
    RPlusL,
    /// R = L − 2(N·L)N: the whole sign reversed.
    RReversed,
    /// R = (N·L)N − L: the 2 left out.
    RWithoutTwo,
    /// R from the unnormalized L = P − S.
    RFromUnnormalizedL,
    /// cos θ or cos φ used without max(0, ·).
    NoClamp,
    /// R·V used without the exponent n.
    NoExponent,
    /// N·L used where R·V belongs.
    NDotLForRDotV,
    /// A term without the light's intensity Is (or Ia).
    IntensityLeftOut,
    /// A term without its coefficient (ka, kd or ks).
    CoefficientLeftOut,
    /// The ambient term added once per light.
    AmbientPerLight,
    /// Only the point light's terms summed, the directional light's left out.
    SecondLightLeftOut,
    /// I clamped to 1 where the value before clamping is asked.
    ClampedTooEarly,
    /// 255·I without min(1, ·).
    ByteNotClamped,
}

impl Mistake {
    /// The mistake's name, short.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Mistake::LFromLightToS => "L points from the light to S",
            Mistake::LNotNormalized => "L is not normalized",
            Mistake::VFromEyeToS => "V points from the eye to S",
            Mistake::VNotNormalized => "V is not normalized",
            Mistake::NNotNormalized => "N is not normalized",
            Mistake::NReversed => "N points to the other side",
            Mistake::RPlusL => "R = 2(N·L)N + L",
            Mistake::RReversed => "R has the wrong sign",
            Mistake::RWithoutTwo => "the 2 of 2(N·L)N is missing",
            Mistake::RFromUnnormalizedL => "R is built from an unnormalized L",
            Mistake::NoClamp => "no clamp",
            Mistake::NoExponent => "the exponent n is missing",
            Mistake::NDotLForRDotV => "N·L instead of R·V",
            Mistake::IntensityLeftOut => "the light's intensity is missing",
            Mistake::CoefficientLeftOut => "the coefficient is missing",
            Mistake::AmbientPerLight => "ambient counted per light",
            Mistake::SecondLightLeftOut => "a light is missing from the sum",
            Mistake::ClampedTooEarly => "clamped too early",
            Mistake::ByteNotClamped => "I is not clamped to 1",
        }
    }

    /// The rendered mistake of the same kind, where the app has one (its
    /// Mistake lens shows what the error does to the whole picture).
    #[must_use]
    pub fn misconception(self) -> Option<Misconception> {
        match self {
            Mistake::LFromLightToS => Some(Misconception::LPointsTheWrongWay),
            Mistake::LNotNormalized => Some(Misconception::UnnormalizedL),
            Mistake::RPlusL => Some(Misconception::RPlusL),
            Mistake::AmbientPerLight => Some(Misconception::AmbientPerLight),
            _ => None,
        }
    }
}

/// A wrong value a mistake gives at a step, and why it is wrong.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Suspect {
    /// The mistake.
    pub mistake: Mistake,
    /// The value it gives.
    pub value: Value,
    /// What went wrong and what the lecture does instead.
    pub why: String,
}

/// One step of a sheet.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Step {
    /// Which step.
    pub id: StepId,
    /// What to compute, in the lecture's words.
    pub prompt: String,
    /// The key (the probe's value).
    pub answer: Value,
    /// The computation with its numbers, for the answer key.
    pub working: String,
    /// What to check when the value is wrong for no known reason.
    pub hint: String,
    /// The wrong values of the usual mistakes, each different from the key.
    pub suspects: Vec<Suspect>,
}

/// The grade of one entered value.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// Within the tolerance of the key.
    Right,
    /// The value a known mistake gives.
    Mistake {
        /// The mistake.
        mistake: Mistake,
        /// What went wrong.
        why: String,
    },
    /// Wrong, for no reason the sheet knows.
    Wrong {
        /// What to check.
        hint: String,
    },
}

impl Verdict {
    /// True for [`Verdict::Right`].
    #[must_use]
    pub fn is_right(&self) -> bool {
        matches!(self, Verdict::Right)
    }

    /// The feedback shown to the student (a wrong value's feedback does not
    /// print the key).
    #[must_use]
    pub fn message(&self, step: &Step) -> String {
        match self {
            Verdict::Right => format!(
                "Right: {} = {}.",
                step.id.symbol(),
                step.answer.text(step.id)
            ),
            Verdict::Mistake { mistake, why } => {
                format!("Not yet ({}): {why}", mistake.name())
            }
            Verdict::Wrong { hint } => format!("Not this value. {hint}"),
        }
    }
}

impl Step {
    /// The accepted difference for a key component `value`: 1 %, at least
    /// [`FLOOR`]; a byte is accepted within one code.
    #[must_use]
    pub fn tolerance(&self, value: f64) -> f64 {
        if self.id == StepId::Byte {
            1.0
        } else {
            (value.abs() * RELATIVE).max(FLOOR)
        }
    }

    /// True when `got` is within the tolerance of `want` (every component,
    /// for a vector).
    fn accepts(&self, want: &Value, got: &Value) -> bool {
        let close = |w: f64, g: f64| g.is_finite() && (g - w).abs() <= self.tolerance(w);
        match (want, got) {
            (Value::Scalar(w), Value::Scalar(g)) => close(*w, *g),
            (Value::Vector(w), Value::Vector(g)) => w.iter().zip(g).all(|(w, g)| close(*w, *g)),
            _ => false,
        }
    }

    /// Grades an entered value: right, a named mistake, or wrong.
    #[must_use]
    pub fn check(&self, got: &Value) -> Verdict {
        if self.accepts(&self.answer, got) {
            return Verdict::Right;
        }
        match self.suspects.iter().find(|s| self.accepts(&s.value, got)) {
            Some(s) => Verdict::Mistake {
                mistake: s.mistake,
                why: s.why.clone(),
            },
            None => Verdict::Wrong {
                hint: self.hint.clone(),
            },
        }
    }
}

/// Why a typed entry is not a value, in words for the student.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum EntryError {
    /// Nothing was typed.
    Empty,
    /// A vector step with a component left empty (the app's three fields).
    MissingComponent,
    /// The sheet has no step left.
    Finished,
    /// This part is not a number.
    NotANumber(String),
    /// A vector with this many components instead of three.
    Components(usize),
}

impl std::fmt::Display for EntryError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            EntryError::Empty => write!(f, "type a value first"),
            EntryError::MissingComponent => write!(f, "type all three components"),
            EntryError::Finished => write!(f, "the sheet is finished"),
            EntryError::NotANumber(s) => write!(f, "'{s}' is not a number"),
            EntryError::Components(n) => write!(
                f,
                "a vector has three components, like (0.6, 0, 0.8); this has {n}"
            ),
        }
    }
}

impl std::error::Error for EntryError {}

/// Reads a typed value: a number, or for a vector three numbers separated
/// by semicolons, commas or spaces, with or without parentheses. A comma
/// is a decimal point when the components are separated by semicolons or
/// spaces ("0,5; 0,5; 0,7071"), and in a single number.
///
/// # Errors
/// [`EntryError`] (a sentence for the student) when the text is not a
/// number, or not three.
pub fn parse_value(vector: bool, text: &str) -> Result<Value, EntryError> {
    let t = text
        .trim()
        .trim_start_matches(['(', '['])
        .trim_end_matches([')', ']'])
        .trim();
    if t.is_empty() {
        return Err(EntryError::Empty);
    }
    let number = |s: &str| -> Result<f64, EntryError> {
        let s = s.trim().replace(',', ".").replace('−', "-");
        match s.parse::<f64>() {
            Ok(x) if x.is_finite() => Ok(x),
            _ => Err(EntryError::NotANumber(s)),
        }
    };
    if !vector {
        return number(t).map(Value::Scalar);
    }
    let parts: Vec<&str> = if t.contains(';') {
        t.split(';').collect()
    } else if t.matches(',').count() == 2 {
        t.split(',').collect()
    } else {
        t.split_whitespace().collect()
    };
    let parts: Vec<&str> = parts.into_iter().filter(|p| !p.trim().is_empty()).collect();
    if parts.len() != 3 {
        return Err(EntryError::Components(parts.len()));
    }
    Ok(Value::Vector([
        number(parts[0])?,
        number(parts[1])?,
        number(parts[2])?,
    ]))
}

/// A worksheet: the given numbers and the steps to compute.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Sheet {
    /// The seed it was made from (the same seed gives the same sheet).
    pub seed: u64,
    /// The given numbers, one line each (P, Q, S and the surface, the
    /// material, the lights).
    pub given: Vec<String>,
    /// The steps, in the lecture's order.
    pub steps: Vec<Step>,
    /// The scene the keys are computed in: its camera looks from Q at S, so
    /// a 1 x 1 image's only pixel sees S.
    #[serde(skip)]
    pub scene: Scene,
    /// The probe at S, where every key comes from.
    #[serde(skip)]
    pub probe: Probe,
}

impl Sheet {
    /// S, the surface point.
    #[must_use]
    pub fn point(&self) -> Vec3 {
        self.probe
            .point
            .map_or(self.scene.camera.target, Vec3::from)
    }

    /// The step `id`.
    #[must_use]
    pub fn step(&self, id: StepId) -> Option<&Step> {
        self.steps.iter().find(|s| s.id == id)
    }
}

/// The settings a sheet is drawn from: the lecture's sphere, plane and
/// polygon normals.
const SETTINGS: [Setting; 3] = [Setting::Ball, Setting::TiltedPlane, Setting::Triangle];

fn d3(v: [f32; 3]) -> DVec3 {
    Vec3::from(v).as_dvec3()
}

fn t3(v: DVec3) -> String {
    Value::vector(v).text(StepId::L)
}

fn t1(x: f64) -> String {
    Value::Scalar(x).text(StepId::CosTheta)
}

/// The sheet of `seed`.
///
/// A configuration is drawn again (up to 500 times) until it teaches what
/// it should: S seen from the side N points to, both lights in front of the
/// surface (N·L > 0.15), and either a visible highlight (cos^n φ > 0.05) or,
/// on the sheets that test the clamp, R·V < −0.1.
#[must_use]
pub fn generate(seed: u64) -> Sheet {
    let mut rng = Rng::new(seed ^ 0x5EE7_0000_0000_0004);
    let setting = *rng.pick(&SETTINGS);
    let clamp_sheet = rng.below(4) == 0;
    let mut best = None;
    for _ in 0..500 {
        let (mut scene, _) = quiz::numeric_configuration(&mut rng, setting);
        // n = 1 would make "the exponent is missing" invisible.
        let exponent = *rng.pick(&[2.0f32, 4.0, 5.0, 8.0, 10.0, 20.0]);
        for m in &mut scene.materials {
            m.n = exponent;
        }
        let direction = quiz::v3r(&mut rng, [-1.0, -1.0, -1.0], [1.0, -0.4, 1.0]);
        let sun = Light::directional(direction, quiz::round2(rng.range(0.3, 0.6)));
        scene.lights.push(sun);
        let pr = probe::probe(&scene, 1, 1, 0, 0);
        let seen = pr.hit
            && pr
                .point
                .is_some_and(|p| Vec3::from(p).distance(scene.camera.target) < 1e-3)
            && pr.flipped != Some(true);
        let (Some(point_light), Some(sun_light)) = (pr.lights.first(), pr.lights.get(1)) else {
            continue;
        };
        let lit = point_light.n_dot_l > 0.15 && sun_light.n_dot_l > 0.15;
        let highlight = if clamp_sheet {
            point_light.r_dot_v < -0.1
        } else {
            point_light.cos_phi_n > 0.05
        };
        if !(seen && lit) {
            continue;
        }
        let sheet = build(seed, scene, pr);
        if highlight && !guessable(&sheet) {
            return sheet;
        }
        best.get_or_insert(sheet);
    }
    best.unwrap_or_else(|| {
        let (scene, pr) = quiz::numeric_configuration(&mut rng, setting);
        build(seed, scene, pr)
    })
}

/// True when a number step's key would pass for a guess of 0 or 1 that
/// needs no computation (a specular factor of 0 is a computed clamp, not
/// a guess, when R·V < 0: those sheets test it).
fn guessable(sheet: &Sheet) -> bool {
    let clamped = sheet.probe.lights.first().is_some_and(|l| l.r_dot_v < 0.0);
    sheet.steps.iter().any(|step| {
        if step.id.is_vector() || step.id == StepId::Byte {
            return false;
        }
        let zero_is_computed = clamped && matches!(step.id, StepId::CosPhiN | StepId::Specular);
        (step.check(&Value::Scalar(0.0)).is_right() && !zero_is_computed)
            || step.check(&Value::Scalar(1.0)).is_right()
    })
}

/// The numbers of a sheet, in f64, from its scene and probe.
struct Numbers {
    p: DVec3,
    q: DVec3,
    s: DVec3,
    l: DVec3,
    v: DVec3,
    n: DVec3,
    r: DVec3,
    kd: f64,
    ks: f64,
    exponent: f64,
    ia: f64,
    is: f64,
    n_dot_l: f64,
    r_dot_v: f64,
    cos_theta: f64,
    cos_phi_n: f64,
    ambient: f64,
    diffuse: f64,
    specular: f64,
    sun_diffuse: f64,
    sun_specular: f64,
    intensity: f64,
    byte: f64,
}

fn numbers(scene: &Scene, pr: &Probe) -> Numbers {
    let zero = [0.0; 3];
    let light = pr.lights.first();
    let sun = pr.lights.get(1);
    let c = pr.coefficients.unwrap_or([0.0; 4]);
    // The sun's terms are given to 4 decimals; the sum is keyed on the
    // probe's own sum, which differs from the rounded one by < 0.0001.
    let round4 = |x: f32| (f64::from(x) * 1e4).round() / 1e4;
    Numbers {
        p: d3(light.and_then(|l| l.position).unwrap_or(zero)),
        q: d3(pr.eye),
        s: d3(pr.point.unwrap_or(zero)),
        l: d3(light.map_or(zero, |l| l.l)),
        v: d3(pr.view.unwrap_or(zero)),
        n: d3(pr.normal.unwrap_or(zero)),
        r: d3(light.map_or(zero, |l| l.r)),
        kd: f64::from(c[1]),
        ks: f64::from(c[2]),
        exponent: f64::from(c[3]),
        ia: f64::from(scene.lights.first().map_or(0.0, |l| l.intensity)),
        is: f64::from(light.map_or(0.0, |l| l.strength[0])),
        n_dot_l: f64::from(light.map_or(0.0, |l| l.n_dot_l)),
        r_dot_v: f64::from(light.map_or(0.0, |l| l.r_dot_v)),
        cos_theta: f64::from(light.map_or(0.0, |l| l.cos_theta)),
        cos_phi_n: f64::from(light.map_or(0.0, |l| l.cos_phi_n)),
        ambient: f64::from(pr.ambient.unwrap_or(zero)[0]),
        diffuse: f64::from(light.map_or(0.0, |l| l.diffuse[0])),
        specular: f64::from(light.map_or(0.0, |l| l.specular[0])),
        sun_diffuse: sun.map_or(0.0, |l| round4(l.diffuse[0])),
        sun_specular: sun.map_or(0.0, |l| round4(l.specular[0])),
        intensity: f64::from(pr.color[0]),
        byte: f64::from(pr.display[0]),
    }
}

/// The normal's working and its unnormalized form, from the surface.
fn normal_working(scene: &Scene, x: &Numbers) -> (String, String, DVec3) {
    let n = x.n;
    match scene.objects.first().map(|o| &o.shape) {
        Some(&Shape::Sphere { center, radius }) => {
            let c = center.as_dvec3();
            let raw = x.s - c;
            (
                format!(
                    "S − C = {}; dividing by r = {radius}: N = {}",
                    t3(raw),
                    t3(n)
                ),
                "N = (S − C)/r: the radius from the centre C to S, divided by r".into(),
                raw,
            )
        }
        Some(Shape::Plane { coefficients: k }) => {
            let raw = DVec3::new(f64::from(k[0]), f64::from(k[1]), f64::from(k[2]));
            (
                format!(
                    "(A, B, C) = {}, |(A, B, C)| = {}; N = (A, B, C)/|(A, B, C)| = {}",
                    t3(raw),
                    t1(raw.length()),
                    t3(n)
                ),
                "N = (A, B, C)/|(A, B, C)|, from the plane's coefficients".into(),
                raw,
            )
        }
        Some(Shape::Mesh(m)) => match m.corners(0) {
            Some([v0, v1, v2]) => {
                let (a, b) = ((v1 - v0).as_dvec3(), (v2 - v0).as_dvec3());
                let raw = a.cross(b);
                (
                    format!(
                        "V1 − V0 = {}, V2 − V0 = {}; (V1 − V0) × (V2 − V0) = {}, of length {}; N = {}",
                        t3(a),
                        t3(b),
                        t3(raw),
                        t1(raw.length()),
                        t3(n)
                    ),
                    "N = (V1 − V0) × (V2 − V0), normalized; the cross product's components are \
                     (a_y b_z − a_z b_y, a_z b_x − a_x b_z, a_x b_y − a_y b_x)"
                        .into(),
                    raw,
                )
            }
            None => (format!("N = {}", t3(n)), "N is the unit normal".into(), n),
        },
        _ => (format!("N = {}", t3(n)), "N is the unit normal".into(), n),
    }
}

/// A step with the suspects that differ from the key.
fn step(
    id: StepId,
    prompt: String,
    answer: Value,
    working: String,
    hint: &str,
    suspects: Vec<(Mistake, Value, String)>,
) -> Step {
    let mut s = Step {
        id,
        prompt,
        answer,
        working,
        hint: hint.to_string(),
        suspects: Vec::new(),
    };
    for (mistake, value, why) in suspects {
        let distinct = !s.accepts(&answer, &value)
            && !s
                .suspects
                .iter()
                .any(|t: &Suspect| s.accepts(&t.value, &value));
        let finite = match value {
            Value::Scalar(x) => x.is_finite(),
            Value::Vector(v) => v.iter().all(|x| x.is_finite()),
        };
        if distinct && finite {
            s.suspects.push(Suspect {
                mistake,
                value,
                why,
            });
        }
    }
    s
}

fn build(seed: u64, scene: Scene, pr: Probe) -> Sheet {
    let x = numbers(&scene, &pr);
    let surface = quiz::describe_surface(&scene, &pr);
    let sun_direction = scene.lights.get(2).and_then(|l| match l.kind {
        crate::scene::LightKind::Directional { direction } => Some(direction),
        _ => None,
    });
    let sun_intensity = scene.lights.get(2).map_or(0.0, |l| l.intensity);
    // The coefficients print as typed (f32's shortest form: 0.64, not
    // 0.6399999856948853).
    let (ka, kd, ks, n) = scene
        .materials
        .first()
        .map_or((0.0, 0.0, 0.0, 0.0), |m| (m.ka, m.kd, m.ks, m.n));
    let ia = scene.lights.first().map_or(0.0, |l| l.intensity);
    let is = scene.lights.get(1).map_or(0.0, |l| l.intensity);
    let given = vec![
        format!(
            "P = {}, light 1: a white point light of intensity Is = {is}.",
            quiz::p3(x.p.as_vec3())
        ),
        format!("Q = {}, the eye.", quiz::p3(x.q.as_vec3())),
        format!("S = {}, the surface point; it {surface}.", t3(x.s)),
        format!(
            "Light 2: a white directional light (rays along d = {}) of intensity {sun_intensity}; \
             at S it adds the diffuse term {} and the specular term {} (computed for you).",
            sun_direction.map_or_else(|| "?".into(), quiz::p3),
            t1(x.sun_diffuse),
            t1(x.sun_specular)
        ),
        format!("The ambient light: Ia = {ia}."),
        format!(
            "The material is white (Cd = Cs = 1) with ka = {ka}, kd = {kd}, ks = {ks}, n = {n}."
        ),
    ];

    let to_light = x.p - x.s;
    let to_eye = x.q - x.s;
    let (n_working, n_hint, n_raw) = normal_working(&scene, &x);
    let r_plus = 2.0 * x.n_dot_l * x.n + x.l;
    let n_dot_lu = x.n.dot(to_light);
    let r_from_lu = 2.0 * n_dot_lu * x.n - to_light;
    let r_len = x.r.length();
    let r_unit = if r_len > 0.0 { x.r / r_len } else { x.r };
    let rv = x.r_dot_v;
    let n = x.exponent;
    let no_clamp_power = rv.powf(n);
    let sum_without_sun = x.ambient + x.diffuse + x.specular;
    let unclamped_byte = (255.0 * x.intensity).round();

    let steps = vec![
        step(
            StepId::L,
            "L, the unit vector from S towards the light: L = (P − S)/|P − S|".into(),
            Value::vector(x.l),
            format!(
                "P − S = {}, |P − S| = {}; L = {}",
                t3(to_light),
                t1(to_light.length()),
                t3(x.l)
            ),
            "L = (P − S)/|P − S|: subtract S from P, then divide each component by the length.",
            vec![
                (
                    Mistake::LFromLightToS,
                    Value::vector(-x.l),
                    "the lecture's L points from S towards the light: L = (P − S)/|P − S|.".into(),
                ),
                (
                    Mistake::LNotNormalized,
                    Value::vector(to_light),
                    "this is P − S; divide it by its length |P − S| to get a unit vector.".into(),
                ),
                (
                    Mistake::LNotNormalized,
                    Value::vector(x.s - x.p),
                    "this is S − P: it points the wrong way (from the light to S) and is not \
                     normalized. L = (P − S)/|P − S|."
                        .into(),
                ),
            ],
        ),
        step(
            StepId::V,
            "V, the unit vector from S towards the eye: V = (Q − S)/|Q − S|".into(),
            Value::vector(x.v),
            format!(
                "Q − S = {}, |Q − S| = {}; V = {}",
                t3(to_eye),
                t1(to_eye.length()),
                t3(x.v)
            ),
            "V = (Q − S)/|Q − S|: from S to the eye, divided by its length.",
            vec![
                (
                    Mistake::VFromEyeToS,
                    Value::vector(-x.v),
                    "V points from S towards the eye: V = (Q − S)/|Q − S|.".into(),
                ),
                (
                    Mistake::VNotNormalized,
                    Value::vector(to_eye),
                    "this is Q − S; divide it by its length |Q − S|.".into(),
                ),
            ],
        ),
        step(
            StepId::N,
            "N, the unit normal of the surface at S (on the side the eye sees)".into(),
            Value::vector(x.n),
            n_working,
            &n_hint,
            vec![
                (
                    Mistake::NNotNormalized,
                    Value::vector(n_raw),
                    format!(
                        "this is the normal's direction, of length {}; N must be a unit \
                         vector, so divide by that length.",
                        t1(n_raw.length())
                    ),
                ),
                (
                    Mistake::NReversed,
                    Value::vector(-x.n),
                    "this normal points away from the eye, to the side of the surface the eye \
                     does not see (for a triangle: the cross product taken in the other order, \
                     against the right-hand rule)."
                        .into(),
                ),
                (
                    Mistake::NReversed,
                    Value::vector(-n_raw),
                    "this points to the other side of the surface, and is not normalized.".into(),
                ),
            ],
        ),
        step(
            StepId::RVec,
            "R_vec = 2(N·L)N − L, the light's direction mirrored about N".into(),
            Value::vector(x.r),
            format!(
                "N·L = {}; 2(N·L)N = {}; R_vec = 2(N·L)N − L = {}",
                t1(x.n_dot_l),
                t3(2.0 * x.n_dot_l * x.n),
                t3(x.r)
            ),
            "First N·L (a number), then 2(N·L) times each component of N, then subtract L.",
            vec![
                (
                    Mistake::RPlusL,
                    Value::vector(r_plus),
                    "this is 2(N·L)N + L. The mirror formula subtracts L: R = 2(N·L)N − L.".into(),
                ),
                (
                    Mistake::RReversed,
                    Value::vector(-x.r),
                    "this is L − 2(N·L)N, the negative of R: R = 2(N·L)N − L points away from \
                     the surface, on the far side of N from L."
                        .into(),
                ),
                (
                    Mistake::RWithoutTwo,
                    Value::vector(x.n_dot_l * x.n - x.l),
                    "the factor 2 is missing: R = 2(N·L)N − L.".into(),
                ),
                (
                    Mistake::RFromUnnormalizedL,
                    Value::vector(r_from_lu),
                    "this R is built from P − S before it was normalized; use the unit L.".into(),
                ),
            ],
        ),
        step(
            StepId::R,
            "R = R_vec/|R_vec|, the unit reflected vector".into(),
            Value::vector(r_unit),
            format!(
                "|R_vec| = {} (N and L are unit vectors, so R_vec is one already, up to rounding); R = {}",
                t1(r_len),
                t3(r_unit)
            ),
            "Divide R_vec by its length.",
            vec![
                (
                    Mistake::RPlusL,
                    Value::vector(r_plus.normalize_or_zero()),
                    "this is 2(N·L)N + L normalized. The mirror formula subtracts L.".into(),
                ),
                (
                    Mistake::RReversed,
                    Value::vector(-r_unit),
                    "this is −R: it points to the other side of N.".into(),
                ),
            ],
        ),
        step(
            StepId::CosTheta,
            "cos θ = max(0, N·L), the diffuse factor (Lambert's cosine law)".into(),
            Value::Scalar(x.cos_theta),
            format!(
                "N·L = {} (θ = {:.1}°); max(0, N·L) = {}",
                t1(x.n_dot_l),
                x.n_dot_l.clamp(-1.0, 1.0).acos().to_degrees(),
                t1(x.cos_theta)
            ),
            "N·L = N_x L_x + N_y L_y + N_z L_z, then max(0, ·).",
            vec![
                (
                    Mistake::LFromLightToS,
                    Value::Scalar(-x.n_dot_l),
                    "this is N·L with L pointing from the light to S; L points towards the \
                     light."
                        .into(),
                ),
                (
                    Mistake::LNotNormalized,
                    Value::Scalar(n_dot_lu),
                    "this is N·(P − S): L must be the unit vector.".into(),
                ),
            ],
        ),
        step(
            StepId::CosPhiN,
            format!("cos^n φ = max(0, R·V)^n with n = {n}, the specular factor"),
            Value::Scalar(x.cos_phi_n),
            format!(
                "R·V = {} (φ = {:.1}°); max(0, R·V) = {}; to the power n = {n}: {}",
                t1(rv),
                rv.clamp(-1.0, 1.0).acos().to_degrees(),
                t1(rv.max(0.0)),
                t1(x.cos_phi_n)
            ),
            "R·V first, then clamp it at 0, then raise it to the power n.",
            vec![
                (
                    Mistake::NoClamp,
                    Value::Scalar(no_clamp_power),
                    format!(
                        "R·V = {} is negative here: the viewer is outside the highlight, and \
                         the lecture's model clamps first, max(0, R·V)^n.",
                        t1(rv)
                    ),
                ),
                (
                    Mistake::NoExponent,
                    Value::Scalar(rv.max(0.0)),
                    format!("this is cos φ = max(0, R·V) itself; raise it to the power n = {n}."),
                ),
                (
                    Mistake::NoClamp,
                    // (Only a negative R·V is a missing clamp.)
                    Value::Scalar(if rv < 0.0 { rv } else { f64::NAN }),
                    "this is R·V, negative, without the clamp and without the exponent.".into(),
                ),
                (
                    Mistake::NDotLForRDotV,
                    Value::Scalar(x.cos_theta.powf(n)),
                    "this is (N·L)^n: the specular factor uses φ, the angle between R and V."
                        .into(),
                ),
            ],
        ),
        step(
            StepId::Ambient,
            "the ambient term ka·Ia".into(),
            Value::Scalar(x.ambient),
            format!("ka·Ia = {ka} · {ia} = {}", t1(x.ambient)),
            "Multiply the material's ka by the ambient light's Ia.",
            vec![
                (
                    Mistake::AmbientPerLight,
                    Value::Scalar(2.0 * x.ambient),
                    "this is ka·Ia once per light (twice). The ambient term is added once, \
                     whatever the number of lights."
                        .into(),
                ),
                (
                    Mistake::CoefficientLeftOut,
                    Value::Scalar(x.ia),
                    "this is Ia alone; the material reflects the fraction ka of it.".into(),
                ),
            ],
        ),
        step(
            StepId::Diffuse,
            "the diffuse term of light 1, kd·Is·cos θ".into(),
            Value::Scalar(x.diffuse),
            format!(
                "kd·Is·cos θ = {kd} · {is} · {} = {}",
                t1(x.cos_theta),
                t1(x.diffuse)
            ),
            "Multiply kd, the light's Is and your cos θ.",
            vec![
                (
                    Mistake::IntensityLeftOut,
                    Value::Scalar(x.kd * x.cos_theta),
                    "the light's intensity Is is missing: kd·Is·cos θ.".into(),
                ),
                (
                    Mistake::CoefficientLeftOut,
                    Value::Scalar(x.is * x.cos_theta),
                    "the coefficient kd is missing: kd·Is·cos θ.".into(),
                ),
            ],
        ),
        step(
            StepId::Specular,
            "the specular term of light 1, ks·Is·cos^n φ".into(),
            Value::Scalar(x.specular),
            format!(
                "ks·Is·cos^n φ = {ks} · {is} · {} = {}",
                t1(x.cos_phi_n),
                t1(x.specular)
            ),
            "Multiply ks, the light's Is and your cos^n φ.",
            vec![
                (
                    Mistake::NoClamp,
                    Value::Scalar(x.ks * x.is * no_clamp_power),
                    "this uses (R·V)^n without the clamp; R·V < 0 here, so the specular term is 0."
                        .into(),
                ),
                (
                    Mistake::NoExponent,
                    Value::Scalar(x.ks * x.is * rv.max(0.0)),
                    format!("this uses cos φ without the exponent n = {n}."),
                ),
                (
                    Mistake::IntensityLeftOut,
                    Value::Scalar(x.ks * x.cos_phi_n),
                    "the light's intensity Is is missing: ks·Is·cos^n φ.".into(),
                ),
            ],
        ),
        step(
            StepId::Intensity,
            "I = ka·Ia + Σ kd·Is·cos θ + Σ ks·Is·cos^n φ, summed over both lights, before \
             clamping to 1"
                .into(),
            Value::Scalar(x.intensity),
            format!(
                "{} + ({} + {}) + ({} + {}) = {}",
                t1(x.ambient),
                t1(x.diffuse),
                t1(x.sun_diffuse),
                t1(x.specular),
                t1(x.sun_specular),
                t1(x.intensity)
            ),
            "Add the ambient term once, and the diffuse and specular terms of both lights.",
            vec![
                (
                    Mistake::AmbientPerLight,
                    Value::Scalar(x.intensity + x.ambient),
                    "the ambient term is counted twice (once per light); it is added once.".into(),
                ),
                (
                    Mistake::SecondLightLeftOut,
                    Value::Scalar(sum_without_sun),
                    "light 2's terms are missing: the sums Σ run over every light.".into(),
                ),
                (
                    Mistake::ClampedTooEarly,
                    Value::Scalar(x.intensity.min(1.0)),
                    "this is min(1, I); the value before clamping is asked.".into(),
                ),
            ],
        ),
        step(
            StepId::Byte,
            "the byte on screen, round(255·min(1, I))".into(),
            Value::Scalar(x.byte),
            format!(
                "min(1, I) = {}; 255 · {} = {:.2}; rounded: {}",
                t1(x.intensity.min(1.0)),
                t1(x.intensity.min(1.0)),
                255.0 * x.intensity.min(1.0),
                x.byte
            ),
            "Clamp I to 1, multiply by 255 and round.",
            vec![(
                Mistake::ByteNotClamped,
                Value::Scalar(unclamped_byte),
                "I is above 1, and a screen byte stops at 255: round(255·min(1, I)).".into(),
            )],
        ),
    ];
    Sheet {
        seed,
        given,
        steps,
        scene,
        probe: pr,
    }
}

/// How a step ended.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// Not finished.
    #[default]
    Open,
    /// Right at the first try.
    RightFirst,
    /// Right after one or more wrong tries.
    RightLater,
    /// The student asked for the correct value.
    Shown,
}

/// A student's record of one step.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Record {
    /// Values entered so far.
    pub tries: u32,
    /// How the step ended.
    pub outcome: Outcome,
    /// The last value entered and its verdict.
    pub last: Option<(Value, Verdict)>,
}

/// A sheet being worked through, one step at a time.
#[derive(Clone, Debug, PartialEq)]
pub struct Run {
    /// The sheet.
    pub sheet: Sheet,
    /// The current step (= the number of steps finished).
    pub index: usize,
    /// One record per step.
    pub records: Vec<Record>,
}

impl Run {
    /// Starts `sheet` at its first step.
    #[must_use]
    pub fn new(sheet: Sheet) -> Self {
        let records = vec![Record::default(); sheet.steps.len()];
        Self {
            sheet,
            index: 0,
            records,
        }
    }

    /// The step to work on, `None` when the sheet is done.
    #[must_use]
    pub fn current(&self) -> Option<&Step> {
        self.sheet.steps.get(self.index)
    }

    /// True when every step is finished.
    #[must_use]
    pub fn finished(&self) -> bool {
        self.index >= self.sheet.steps.len()
    }

    /// Grades `value` for the current step; a right value finishes the
    /// step, a wrong one leaves it open for another try (or
    /// [`Run::show`]).
    pub fn submit(&mut self, value: Value) -> Option<Verdict> {
        let step = self.sheet.steps.get(self.index)?;
        let verdict = step.check(&value);
        let record = self.records.get_mut(self.index)?;
        record.tries += 1;
        record.last = Some((value, verdict.clone()));
        if verdict.is_right() {
            record.outcome = if record.tries == 1 {
                Outcome::RightFirst
            } else {
                Outcome::RightLater
            };
            self.index += 1;
        }
        Some(verdict)
    }

    /// Gives the current step's correct value and goes on from it.
    pub fn show(&mut self) -> Option<Value> {
        let answer = self.sheet.steps.get(self.index)?.answer;
        let record = self.records.get_mut(self.index)?;
        record.outcome = Outcome::Shown;
        self.index += 1;
        Some(answer)
    }

    /// The number of steps that ended with `outcome`.
    #[must_use]
    pub fn count(&self, outcome: Outcome) -> usize {
        self.records.iter().filter(|r| r.outcome == outcome).count()
    }

    /// The score line: steps right at the first try, after retrying, shown.
    #[must_use]
    pub fn summary(&self) -> String {
        format!(
            "{} of {} steps right at the first try, {} after another try, {} shown",
            self.count(Outcome::RightFirst),
            self.sheet.steps.len(),
            self.count(Outcome::RightLater),
            self.count(Outcome::Shown)
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vectors_parse_with_any_separator_and_decimal_commas() {
        let want = Value::Vector([0.6, -0.0, 0.8]);
        for text in [
            "(0.6, -0, 0.8)",
            "0.6 -0 0.8",
            "0,6; -0; 0,8",
            "[0.6; −0; 0.8]",
        ] {
            assert_eq!(parse_value(true, text), Ok(want), "{text}");
        }
        assert_eq!(parse_value(false, " 0,25 "), Ok(Value::Scalar(0.25)));
        assert!(parse_value(true, "0.6, 0.8").is_err());
        assert!(parse_value(false, "about a half").is_err());
        assert!(parse_value(false, "").is_err());
        assert!(parse_value(false, "inf").is_err());
    }

    #[test]
    fn a_right_value_finishes_the_step_and_a_mistake_is_named() {
        let mut run = Run::new(generate(3));
        let Some(l) = run.current().cloned() else {
            panic!("a sheet has steps");
        };
        let Value::Vector(v) = l.answer else {
            panic!("L is a vector");
        };
        let wrong = Value::Vector(v.map(|c| -c));
        match run.submit(wrong) {
            Some(Verdict::Mistake { mistake, .. }) => assert_eq!(mistake, Mistake::LFromLightToS),
            other => panic!("{other:?}"),
        }
        assert_eq!(run.index, 0, "a wrong value leaves the step open");
        assert_eq!(run.submit(l.answer), Some(Verdict::Right));
        assert_eq!(run.records[0].outcome, Outcome::RightLater);
        assert_eq!(run.show(), run.sheet.steps.get(1).map(|s| s.answer));
        assert_eq!(run.records[1].outcome, Outcome::Shown);
        assert_eq!(run.index, 2);
    }
}
