//! Names for the values of a scene and of a probe: `materials.red.ks`,
//! `lights[2].position.x`, `probe.specular`.
//!
//! Lessons use these names to set up a step (`set = { "materials.red.ks" =
//! 0.0 }`) and to check a student's work (`quantity = "probe.specular",
//! below = 0.01`). One small grammar serves both: segments separated by
//! dots, a light chosen by its index in brackets.

use crate::probe::Probe;
use crate::scene::{LightKind, Model, Scene, Transfer};
use glam::Vec3;

/// A value found under a name.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// A number.
    Num(f64),
    /// A switch.
    Bool(bool),
    /// A word, e.g. the model "blinn".
    Text(String),
}

impl Value {
    /// The number, if this is one (a switch counts as 0 or 1).
    #[must_use]
    pub fn as_f64(&self) -> Option<f64> {
        match self {
            Value::Num(v) => Some(*v),
            Value::Bool(b) => Some(f64::from(u8::from(*b))),
            Value::Text(_) => None,
        }
    }
}

impl std::fmt::Display for Value {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Value::Num(v) => write!(f, "{v}"),
            Value::Bool(b) => write!(f, "{b}"),
            Value::Text(t) => write!(f, "\"{t}\""),
        }
    }
}

/// A name that does not denote a value: the name, and what is wrong with
/// it. Its `Display` is the message a lesson author (or the lesson checker)
/// sees, which says what the name may be instead.
#[derive(Clone, Debug, PartialEq)]
pub struct PathError {
    /// The name as written.
    pub path: String,
    /// What is wrong with it.
    pub problem: PathProblem,
}

/// What is wrong with a name ([`PathError`]).
#[derive(Clone, Debug, PartialEq)]
pub enum PathProblem {
    /// Two dots in a row, or a dot at an end.
    EmptyPart,
    /// This segment has a `[` without a whole-number index and `]`.
    NeedsIndex(String),
    /// A vector component other than x, y, z (or r, g, b).
    NotAVectorPart,
    /// A term other than ambient, diffuse, specular.
    NotATerm,
    /// No material of this name; the scene's materials follow.
    NoMaterial {
        /// The name asked for.
        name: String,
        /// The materials the scene has.
        known: Vec<String>,
    },
    /// Not a field of a material.
    NotAMaterialField,
    /// `lights` without `[INDEX]`.
    NoLightIndex,
    /// A light index past the scene's lights (there are `count`).
    NoSuchLight(usize),
    /// Not a field of a light (of this kind).
    NotALightField,
    /// Not a name of the scene's values at all.
    NotASceneValue,
    /// A word value outside its words (`render.model` is phong or blinn).
    NotOneOf(&'static [&'static str]),
    /// The value has the wrong kind for this name.
    CannotSet(Value),
    /// A probe vector asked of a pixel that shows no surface.
    NoSurface,
    /// `probe.lights` without `[INDEX]`; what followed it.
    NoProbeLightIndex(String),
    /// The probe lists no light of this index (ambient lights, and lights
    /// that are off, have no row).
    NotAProbeLight(usize),
    /// A channel with l or r, or a component with diffuse or specular.
    ChannelOrComponent,
    /// Not a field of a probe light.
    NotAProbeLightField,
    /// Not a name of the probe's quantities at all.
    NotAProbeQuantity,
    /// A component other than x, y, z.
    NotAnAxis,
    /// A channel other than r, g, b.
    NotAChannel,
    /// `same` on a material neither scene has.
    NoMaterialToCompare(String),
}

impl PathError {
    fn new(path: &str, problem: PathProblem) -> Self {
        Self {
            path: path.to_string(),
            problem,
        }
    }
}

/// `"a", "b" or "c"`.
fn one_of(words: &[&str]) -> String {
    let quoted: Vec<String> = words.iter().map(|w| format!("\"{w}\"")).collect();
    match quoted.split_last() {
        Some((last, [])) => last.clone(),
        Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
        None => String::new(),
    }
}

impl std::fmt::Display for PathError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        use PathProblem as P;
        let path = &self.path;
        match &self.problem {
            P::EmptyPart => write!(f, "'{path}' has an empty part"),
            P::NeedsIndex(seg) => write!(f, "'{seg}' in '{path}' needs an index like lights[2]"),
            P::NotAVectorPart => write!(f, "'{path}': use .x, .y, .z (or .r, .g, .b)"),
            P::NotATerm => write!(f, "'{path}': terms are ambient, diffuse, specular"),
            P::NoMaterial { name, known } => write!(
                f,
                "'{path}': no material '{name}' (materials: {})",
                known.join(", ")
            ),
            P::NotAMaterialField => write!(
                f,
                "'{path}': a material has ka, kd, ks, n, kr, kt, ior, color.r/g/b, specular.r/g/b"
            ),
            P::NoLightIndex => write!(f, "'{path}': write lights[INDEX]"),
            P::NoSuchLight(count) => write!(
                f,
                "'{path}': there are {count} lights (0 to {})",
                count.saturating_sub(1)
            ),
            P::NotALightField => write!(
                f,
                "'{path}': a light has intensity, enabled, color.r/g/b, and position.x/y/z (point) or direction.x/y/z (directional)"
            ),
            P::NotASceneValue => write!(
                f,
                "'{path}' is not a scene value; names start with camera, render, effects, quality, materials.NAME or lights[I]"
            ),
            P::NotOneOf(words) => write!(f, "'{path}' is {}", one_of(words)),
            P::CannotSet(v) => write!(f, "'{path}' cannot be set to {v}"),
            P::NoSurface => write!(f, "'{path}': the pixel shows no surface"),
            P::NoProbeLightIndex(rest) => write!(f, "'{path}': write probe.lights[INDEX].{rest}"),
            P::NotAProbeLight(i) => write!(
                f,
                "'{path}': light {i} is not a directional or point light of this scene"
            ),
            P::ChannelOrComponent => write!(
                f,
                "'{path}': a channel (.r, .g, .b) goes with diffuse or specular, \
                 a component (.x, .y, .z) with l or r"
            ),
            P::NotAProbeLightField => write!(
                f,
                "'{path}': a probe light has n_dot_l, r_dot_v, cos_theta, cos_phi, diffuse, specular, shadowed"
            ),
            P::NotAProbeQuantity => write!(
                f,
                "'{path}' is not a probe quantity; use probe.hit, ambient, diffuse, specular, color, display or probe.lights[I].n_dot_l ..."
            ),
            P::NotAnAxis => write!(f, "'{path}': the component is x, y or z"),
            P::NotAChannel => write!(f, "'{path}': the channel is r, g or b"),
            P::NoMaterialToCompare(name) => write!(f, "'{path}': no material '{name}'"),
        }
    }
}

impl std::error::Error for PathError {}

/// A parsed name: segments, each with an optional `[index]`.
fn segments(path: &str) -> Result<Vec<(String, Option<usize>)>, PathError> {
    let mut out = Vec::new();
    for seg in path.split('.') {
        if seg.is_empty() {
            return Err(PathError::new(path, PathProblem::EmptyPart));
        }
        match seg.split_once('[') {
            Some((name, rest)) => {
                let idx = rest
                    .strip_suffix(']')
                    .and_then(|i| i.parse::<usize>().ok())
                    .ok_or_else(|| {
                        PathError::new(path, PathProblem::NeedsIndex(seg.to_string()))
                    })?;
                out.push((name.to_string(), Some(idx)));
            }
            None => out.push((seg.to_string(), None)),
        }
    }
    Ok(out)
}

/// A mutable handle on a scene value, for `set`.
enum Slot<'a> {
    F32(&'a mut f32),
    Bool(&'a mut bool),
    U32(&'a mut u32),
    Model(&'a mut Model),
    Transfer(&'a mut Transfer),
    Arithmetic(&'a mut crate::scene::Arithmetic),
    Shading(&'a mut crate::scene::ShadingMode),
}

fn slot<'a>(scene: &'a mut Scene, path: &str) -> Result<Slot<'a>, PathError> {
    let err = |problem| PathError::new(path, problem);
    let segs = segments(path)?;
    let names: Vec<&str> = segs.iter().map(|(n, _)| n.as_str()).collect();
    let vec_slot = |v: &'a mut Vec3, c: &str| -> Result<Slot<'a>, PathError> {
        Ok(Slot::F32(match c {
            "x" | "r" => &mut v.x,
            "y" | "g" => &mut v.y,
            "z" | "b" => &mut v.z,
            _ => return Err(err(PathProblem::NotAVectorPart)),
        }))
    };
    match names.as_slice() {
        ["camera", "fov_y"] => Ok(Slot::F32(&mut scene.camera.fov_y)),
        ["camera", "eye", c] => vec_slot(&mut scene.camera.eye, c),
        ["camera", "target", c] => vec_slot(&mut scene.camera.target, c),
        ["render", "model"] => Ok(Slot::Model(&mut scene.render.model)),
        ["render", "transfer"] => Ok(Slot::Transfer(&mut scene.render.transfer)),
        ["render", "shading"] => Ok(Slot::Shading(&mut scene.render.shading)),
        ["normals", "normalize"] => Ok(Slot::Bool(&mut scene.render.normals.normalize)),
        ["normals", "flip"] => Ok(Slot::Bool(&mut scene.render.normals.flip)),
        ["render", "terms", t] => Ok(Slot::Bool(match *t {
            "ambient" => &mut scene.render.terms.ambient,
            "diffuse" => &mut scene.render.terms.diffuse,
            "specular" => &mut scene.render.terms.specular,
            _ => return Err(err(PathProblem::NotATerm)),
        })),
        ["effects", "shadows"] => Ok(Slot::Bool(&mut scene.effects.shadows)),
        ["effects", "fresnel"] => Ok(Slot::Bool(&mut scene.effects.fresnel)),
        ["effects", "max_depth"] => Ok(Slot::U32(&mut scene.effects.max_depth)),
        ["quality", "samples"] => Ok(Slot::U32(&mut scene.render.quality.samples)),
        ["quality", "arithmetic"] => Ok(Slot::Arithmetic(&mut scene.render.quality.arithmetic)),
        ["materials", name, rest @ ..] => {
            let known: Vec<String> = scene.materials.iter().map(|m| m.name.clone()).collect();
            let m = scene
                .materials
                .iter_mut()
                .find(|m| m.name == *name)
                .ok_or_else(|| {
                    err(PathProblem::NoMaterial {
                        name: (*name).to_string(),
                        known,
                    })
                })?;
            match rest {
                ["ka"] => Ok(Slot::F32(&mut m.ka)),
                ["kd"] => Ok(Slot::F32(&mut m.kd)),
                ["ks"] => Ok(Slot::F32(&mut m.ks)),
                ["n"] => Ok(Slot::F32(&mut m.n)),
                ["kr"] => Ok(Slot::F32(&mut m.kr)),
                ["kt"] => Ok(Slot::F32(&mut m.kt)),
                ["ior"] => Ok(Slot::F32(&mut m.ior)),
                ["color", c] => vec_slot(&mut m.color, c),
                ["specular", c] => vec_slot(&mut m.specular, c),
                _ => Err(err(PathProblem::NotAMaterialField)),
            }
        }
        ["lights", rest @ ..] => {
            let i = segs[0].1.ok_or_else(|| err(PathProblem::NoLightIndex))?;
            let count = scene.lights.len();
            let l = scene
                .lights
                .get_mut(i)
                .ok_or_else(|| err(PathProblem::NoSuchLight(count)))?;
            match (rest, &mut l.kind) {
                (["intensity"], _) => Ok(Slot::F32(&mut l.intensity)),
                (["enabled"], _) => Ok(Slot::Bool(&mut l.enabled)),
                (["color", c], _) => vec_slot(&mut l.color, c),
                (["position", c], LightKind::Point { position, .. }) => vec_slot(position, c),
                (["direction", c], LightKind::Directional { direction }) => vec_slot(direction, c),
                _ => Err(err(PathProblem::NotALightField)),
            }
        }
        _ => Err(err(PathProblem::NotASceneValue)),
    }
}

/// The words a value that is a word may be: `render.model` is `phong` or
/// `blinn`. `None` when `path` does not name a word (a number, a switch, or
/// nothing). For messages that say what a lesson should have written.
#[must_use]
pub fn words(path: &str) -> Option<&'static [&'static str]> {
    match path {
        "render.model" => Some(&["phong", "blinn"]),
        "render.transfer" => Some(&["linear", "srgb"]),
        "render.shading" => Some(&["flat", "gouraud", "phong"]),
        "quality.arithmetic" => Some(&["f32", "f64"]),
        _ => None,
    }
}

/// The value of `path` in `scene`.
///
/// # Errors
/// When the name does not denote a value of this scene.
pub fn get(scene: &Scene, path: &str) -> Result<Value, PathError> {
    let mut copy = scene.clone();
    Ok(match slot(&mut copy, path)? {
        Slot::F32(v) => Value::Num(f64::from(*v)),
        Slot::Bool(b) => Value::Bool(*b),
        Slot::U32(u) => Value::Num(f64::from(*u)),
        Slot::Model(m) => Value::Text(match m {
            Model::Phong => "phong".into(),
            Model::Blinn => "blinn".into(),
        }),
        Slot::Transfer(t) => Value::Text(match t {
            Transfer::Linear => "linear".into(),
            Transfer::Srgb => "srgb".into(),
        }),
        Slot::Arithmetic(a) => Value::Text(match a {
            crate::scene::Arithmetic::F32 => "f32".into(),
            crate::scene::Arithmetic::F64 => "f64".into(),
        }),
        Slot::Shading(m) => Value::Text(m.name().into()),
    })
}

/// Sets `path` in `scene` to `value`.
///
/// # Errors
/// When the name is unknown or the value has the wrong kind.
pub fn set(scene: &mut Scene, path: &str, value: &Value) -> Result<(), PathError> {
    let err = |problem| PathError::new(path, problem);
    match (slot(scene, path)?, value) {
        (Slot::F32(v), Value::Num(x)) => *v = *x as f32,
        (Slot::U32(v), Value::Num(x)) if *x >= 0.0 && x.fract() == 0.0 => *v = *x as u32,
        (Slot::Bool(v), Value::Bool(b)) => *v = *b,
        (Slot::Model(m), Value::Text(t)) => {
            *m = match t.as_str() {
                "phong" => Model::Phong,
                "blinn" => Model::Blinn,
                _ => return Err(err(PathProblem::NotOneOf(&["phong", "blinn"]))),
            }
        }
        (Slot::Transfer(m), Value::Text(t)) => {
            *m = match t.as_str() {
                "linear" => Transfer::Linear,
                "srgb" => Transfer::Srgb,
                _ => return Err(err(PathProblem::NotOneOf(&["linear", "srgb"]))),
            }
        }
        (Slot::Arithmetic(a), Value::Text(t)) => {
            *a = match t.as_str() {
                "f32" => crate::scene::Arithmetic::F32,
                "f64" => crate::scene::Arithmetic::F64,
                _ => return Err(err(PathProblem::NotOneOf(&["f32", "f64"]))),
            }
        }
        (Slot::Shading(m), Value::Text(t)) => {
            *m = crate::scene::ShadingMode::ALL
                .into_iter()
                .find(|s| s.name() == t)
                .ok_or_else(|| err(PathProblem::NotOneOf(&["flat", "gouraud", "phong"])))?;
        }
        (_, v) => return Err(err(PathProblem::CannotSet(v.clone()))),
    }
    Ok(())
}

/// The probe quantities a task can check: `probe.hit`, `probe.ambient`,
/// `probe.diffuse`, `probe.specular`, `probe.color`, `probe.display` (the
/// largest channel, summed over lights), and per light
/// `probe.lights[I].n_dot_l`, `.r_dot_v`, `.cos_theta`, `.cos_phi`,
/// `.diffuse`, `.specular`, `.shadowed` (I = the light's index in the scene).
///
/// # Errors
/// When the name is not a probe quantity, or names a light the probe does
/// not list.
pub fn probe_value(p: &Probe, path: &str) -> Result<Value, PathError> {
    let err = |problem| PathError::new(path, problem);
    let segs = segments(path)?;
    let names: Vec<&str> = segs.iter().map(|(n, _)| n.as_str()).collect();
    let max3 = |a: [f32; 3]| f64::from(a[0].max(a[1]).max(a[2]));
    let sum_lights = |f: &dyn Fn(&crate::probe::ProbeLight) -> [f32; 3]| {
        p.lights.iter().map(|l| max3(f(l))).sum::<f64>()
    };
    match names.as_slice() {
        ["probe", "hit"] => Ok(Value::Bool(p.hit)),
        ["probe", "ambient"] => Ok(Value::Num(p.ambient.map_or(0.0, max3))),
        ["probe", "diffuse"] => Ok(Value::Num(sum_lights(&|l| l.diffuse))),
        ["probe", "specular"] => Ok(Value::Num(sum_lights(&|l| l.specular))),
        ["probe", "color"] => Ok(Value::Num(max3(p.color))),
        ["probe", "color", ch] => Ok(Value::Num(f64::from(p.color[channel(ch, path)?]))),
        ["probe", "display", ch] => Ok(Value::Num(f64::from(p.display[channel(ch, path)?]))),
        ["probe", "display"] => Ok(Value::Num(f64::from(*p.display.iter().max().unwrap_or(&0)))),
        // The exact normal the derivation computes (the gradient, or
        // dP/du x dP/dv at the (u, v) of S), not the tessellation's
        // interpolated one; for other surfaces the normal used.
        ["probe", "exact_normal", ax] => {
            use crate::probe::NormalDerivation;
            let i = axis(ax, path)?;
            let v = match &p.normal_derivation {
                Some(NormalDerivation::Parametric { normal, .. })
                | Some(NormalDerivation::Implicit { normal, .. }) => normal[i],
                _ => f64::from(p.normal.ok_or_else(|| err(PathProblem::NoSurface))?[i]),
            };
            Ok(Value::Num(v))
        }
        ["probe", vector @ ("normal" | "view" | "point"), ax] => {
            let v = match *vector {
                "normal" => p.normal,
                "view" => p.view,
                _ => p.point,
            };
            let v = v.ok_or_else(|| err(PathProblem::NoSurface))?;
            Ok(Value::Num(f64::from(v[axis(ax, path)?])))
        }
        ["probe", "lights", field, ch] => {
            let i = segs[1]
                .1
                .ok_or_else(|| err(PathProblem::NoProbeLightIndex(format!("{field}.{ch}"))))?;
            let l = p
                .lights
                .iter()
                .find(|l| l.index == i)
                .ok_or_else(|| err(PathProblem::NotAProbeLight(i)))?;
            match *field {
                "diffuse" => Ok(Value::Num(f64::from(l.diffuse[channel(ch, path)?]))),
                "specular" => Ok(Value::Num(f64::from(l.specular[channel(ch, path)?]))),
                // The unit vectors of the lecture's section 4, by component.
                "l" => Ok(Value::Num(f64::from(l.l[axis(ch, path)?]))),
                "r" => Ok(Value::Num(f64::from(l.r[axis(ch, path)?]))),
                _ => Err(err(PathProblem::ChannelOrComponent)),
            }
        }
        ["probe", "lights", field] => {
            let i = segs[1]
                .1
                .ok_or_else(|| err(PathProblem::NoProbeLightIndex((*field).to_string())))?;
            let l = p
                .lights
                .iter()
                .find(|l| l.index == i)
                .ok_or_else(|| err(PathProblem::NotAProbeLight(i)))?;
            Ok(match *field {
                "n_dot_l" => Value::Num(f64::from(l.n_dot_l)),
                "r_dot_v" => Value::Num(f64::from(l.r_dot_v)),
                "cos_theta" => Value::Num(f64::from(l.cos_theta)),
                "cos_phi" => Value::Num(f64::from(l.cos_phi)),
                "diffuse" => Value::Num(max3(l.diffuse)),
                "specular" => Value::Num(max3(l.specular)),
                "shadowed" => Value::Bool(l.shadowed),
                _ => return Err(err(PathProblem::NotAProbeLightField)),
            })
        }
        _ => Err(err(PathProblem::NotAProbeQuantity)),
    }
}

/// "red" for `r`, and so on.
fn channel_name(c: &str) -> &'static str {
    match c {
        "r" => "red",
        "g" => "green",
        "b" => "blue",
        _ => "?",
    }
}

/// The component index of `.x`, `.y`, `.z`.
fn axis(ax: &str, path: &str) -> Result<usize, PathError> {
    match ax {
        "x" => Ok(0),
        "y" => Ok(1),
        "z" => Ok(2),
        _ => Err(PathError::new(path, PathProblem::NotAnAxis)),
    }
}

/// The channel index of `.r`, `.g`, `.b`.
fn channel(ch: &str, path: &str) -> Result<usize, PathError> {
    match ch {
        "r" => Ok(0),
        "g" => Ok(1),
        "b" => Ok(2),
        _ => Err(PathError::new(path, PathProblem::NotAChannel)),
    }
}

/// A value's name in the lecture's words, for task feedback:
/// `probe.color` is "I at S (its largest channel)", `lights[1].enabled`
/// "light 1 is on", `materials.red.ks` "ks of the material red". Names it
/// does not know are returned as they are.
#[must_use]
pub fn describe(path: &str) -> String {
    let Ok(segs) = segments(path) else {
        return path.to_string();
    };
    let names: Vec<&str> = segs.iter().map(|(n, _)| n.as_str()).collect();
    let light = |k: usize| {
        segs.get(k)
            .and_then(|s| s.1)
            .map_or(String::new(), |i| i.to_string())
    };
    let channel = |c: &str| match c {
        "r" | "x" => "red",
        "g" | "y" => "green",
        "b" | "z" => "blue",
        _ => "",
    };
    let coord = |c: &str| match c {
        "x" | "y" | "z" => c.to_string(),
        other => other.to_string(),
    };
    match names.as_slice() {
        ["probe", "hit"] => "S is on a surface".into(),
        ["probe", "ambient"] => "the ambient term ka·Ia·Cd at S".into(),
        ["probe", "diffuse"] => "the diffuse term at S (summed over the lights)".into(),
        ["probe", "specular"] => "the specular term at S (summed over the lights)".into(),
        ["probe", "color"] => "I at S (its largest channel)".into(),
        ["probe", "color", c] => format!("the {} channel of I at S", channel_name(c)),
        ["probe", "display", c] => format!("the {} byte on screen at S", channel_name(c)),
        ["probe", "display"] => "the byte on screen at S (its largest channel)".into(),
        ["probe", "lights", field] => {
            let i = light(1);
            match *field {
                "n_dot_l" => format!("N·L for light {i} (before clamping)"),
                "r_dot_v" => format!("R·V for light {i} (before clamping)"),
                "cos_theta" => format!("cos θ = max(0, N·L) for light {i}"),
                "cos_phi" => format!("cos φ = max(0, R·V) for light {i}"),
                "diffuse" => format!("the diffuse term of light {i}"),
                "specular" => format!("the specular term of light {i}"),
                "shadowed" => format!("S is in the shadow of light {i}"),
                other => format!("{other} of light {i}"),
            }
        }
        ["probe", "lights", field, c] => {
            let i = light(1);
            match *field {
                "diffuse" | "specular" => {
                    format!(
                        "the {} channel of the {field} term of light {i}",
                        channel_name(c)
                    )
                }
                "l" => format!("the {c} component of L for light {i}"),
                "r" => format!("the {c} component of R for light {i}"),
                other => format!("{other}.{c} of light {i}"),
            }
        }
        ["probe", "normal", c] => format!("the {c} component of N at S"),
        ["probe", "view", c] => format!("the {c} component of V at S"),
        ["lights", "enabled"] => format!("light {} is on", light(0)),
        ["lights", "intensity"] => format!("the intensity of light {}", light(0)),
        ["lights", "color", c] => format!("the {} of light {}'s colour", channel(c), light(0)),
        ["lights", "position", c] => format!("the {} of light {}'s position P", coord(c), light(0)),
        ["lights", "direction", c] => format!("the {} of light {}'s direction", coord(c), light(0)),
        ["lights", field] => format!("the {field} of light {}", light(0)),
        ["materials", m, "color", c] => format!("the {} of Cd of the material {m}", channel(c)),
        ["materials", m, "specular", c] => format!("the {} of Cs of the material {m}", channel(c)),
        ["materials", m, field] => format!("{field} of the material {m}"),
        ["render", "terms", t] => format!("the {t} term is on"),
        ["render", "model"] => "the specular model".into(),
        ["render", "shading"] => "the shading (flat, Gouraud or Phong)".into(),
        ["quality", "samples"] => "samples per pixel".into(),
        ["quality", "arithmetic"] => "the arithmetic (f32 or f64)".into(),
        ["effects", "max_depth"] => "the reflection/refraction depth".into(),
        ["effects", "shadows"] => "shadows are on".into(),
        ["camera", "eye", c] => format!("the {} of the eye Q", coord(c)),
        ["normals", "flip"] => "the normals are flipped".into(),
        _ => path.to_string(),
    }
}

/// True when the part of the scene named by `prefix` (e.g. `lights`,
/// `lights[1]`, `camera`, `materials`, `materials.red`, or any value name)
/// is the same in `a` and `b`.
///
/// # Errors
/// When `prefix` names nothing.
pub fn same(a: &Scene, b: &Scene, prefix: &str) -> Result<bool, PathError> {
    let segs = segments(prefix)?;
    let names: Vec<&str> = segs.iter().map(|(n, _)| n.as_str()).collect();
    match names.as_slice() {
        ["camera"] => Ok(a.camera == b.camera),
        ["render"] => Ok(a.render == b.render),
        ["effects"] => Ok(a.effects == b.effects),
        ["materials"] => Ok(a.materials == b.materials),
        ["lights"] if segs[0].1.is_none() => Ok(a.lights == b.lights),
        ["lights"] => {
            let i = segs[0].1.unwrap_or(0);
            Ok(a.lights.get(i) == b.lights.get(i))
        }
        ["materials", name] => {
            let find = |s: &Scene| s.materials.iter().find(|m| m.name == *name).cloned();
            match (find(a), find(b)) {
                (Some(x), Some(y)) => Ok(x == y),
                _ => Err(PathError::new(
                    prefix,
                    PathProblem::NoMaterialToCompare((*name).to_string()),
                )),
            }
        }
        _ => Ok(get(a, prefix)? == get(b, prefix)?),
    }
}
