//! Scene files (docs/scene-format.md section 1): TOML text to a validated [`Scene`], and back.
//!
//! Loading happens in two stages. First the TOML is parsed into *raw*
//! structs that mirror the file exactly and remember where every value
//! stood (`toml::Spanned`); serde rejects unknown keys, wrong types and
//! wrong list lengths here, pointing at the offending key or value (a list
//! with too many values at its first extra value, see [`super::fixed`]).
//! Then
//! every value is checked against the rules in [`crate::scene::rules`];
//! this stage collects *all* problems of the file instead of stopping at
//! the first. Only a file without errors becomes a `Scene`, so a scene is
//! never half-loaded. The work a file may ask for is bounded by
//! [`crate::scene::limits`], each limit checked before the work is done.

use super::diagnostic::{Diagnostic, LoadError, Severity, Source, hint_for_parse_error};
use super::fixed::{
    Attenuation, Bounds, Colour, Direction, Fixed, PlaneCoefficients, Position, Range as UvRange,
    Resolution, Triangle,
};
use crate::geometry::formula::{self, Formula};
use crate::geometry::{Implicit, Mesh, MeshSource, Parametric};
use crate::scene::limits::{MAX_LIGHTS, MAX_OBJECTS, MAX_TRIANGLES};
use crate::scene::rules::{self, Problem};
use crate::scene::{
    Arithmetic, Camera, Effects, Light, LightKind, Material, Model, NormalMethod, Object, Quality,
    RenderSettings, Scene, ShadingMode, Shape, Terms, Transfer,
};
use glam::Vec3;
use indexmap::IndexMap;
use serde::Deserialize;
use std::fmt::Write as _;
use std::ops::Range;
use std::sync::Arc;
use toml::Spanned;

type Num = Spanned<f64>;
/// Three numbers of kind `K` (a position, a direction, a colour, ...).
type V3<K> = Spanned<Fixed<Num, 3, K>>;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawScene {
    camera: Spanned<RawCamera>,
    #[serde(default)]
    render: Option<RawRender>,
    #[serde(default)]
    effects: Option<RawEffects>,
    #[serde(default)]
    quality: Option<RawQuality>,
    #[serde(default)]
    normals: Option<RawNormals>,
    #[serde(default)]
    materials: IndexMap<String, Spanned<RawMaterial>>,
    #[serde(default)]
    lights: Vec<Spanned<RawLightEntry>>,
    #[serde(default)]
    objects: Vec<Spanned<RawObjectEntry>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCamera {
    eye: V3<Position>,
    target: V3<Position>,
    #[serde(default)]
    up: Option<V3<Direction>>,
    #[serde(default)]
    fov_y: Option<Num>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRender {
    #[serde(default)]
    background: Option<V3<Colour>>,
    #[serde(default)]
    model: Option<Spanned<String>>,
    #[serde(default)]
    transfer: Option<Spanned<String>>,
    #[serde(default)]
    terms: Option<Spanned<Vec<Spanned<String>>>>,
    #[serde(default)]
    shading: Option<Spanned<String>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawNormals {
    #[serde(default)]
    method: Option<Spanned<String>>,
    #[serde(default)]
    step: Option<Num>,
    #[serde(default)]
    normalize: Option<bool>,
    #[serde(default)]
    flip: Option<bool>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawEffects {
    #[serde(default)]
    shadows: Option<bool>,
    #[serde(default)]
    max_depth: Option<Spanned<i64>>,
    #[serde(default)]
    fresnel: Option<bool>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawQuality {
    #[serde(default)]
    samples: Option<Spanned<i64>>,
    #[serde(default)]
    arithmetic: Option<Spanned<String>>,
    #[serde(default)]
    power: Option<Spanned<String>>,
    #[serde(default)]
    srgb: Option<Spanned<String>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMaterial {
    color: V3<Colour>,
    #[serde(default)]
    specular: Option<V3<Colour>>,
    ka: Num,
    kd: Num,
    ks: Num,
    n: Num,
    #[serde(default)]
    kr: Option<Num>,
    #[serde(default)]
    kt: Option<Num>,
    #[serde(default)]
    ior: Option<Num>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLightEntry {
    #[serde(default)]
    name: Option<String>,
    #[serde(default)]
    ambient: Option<Spanned<RawLight>>,
    #[serde(default)]
    directional: Option<Spanned<RawLight>>,
    #[serde(default)]
    point: Option<Spanned<RawLight>>,
}

/// The keys of all three light kinds; which are allowed is checked per kind,
/// so that a misplaced key gets a message that names the light kind.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLight {
    #[serde(default)]
    name: Option<String>,
    #[serde(default)]
    color: Option<V3<Colour>>,
    intensity: Num,
    #[serde(default)]
    direction: Option<V3<Direction>>,
    #[serde(default)]
    position: Option<V3<Position>>,
    #[serde(default)]
    attenuation: Option<V3<Attenuation>>,
    #[serde(default)]
    enabled: Option<bool>,
    #[serde(default)]
    shadows: Option<Spanned<bool>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawObjectEntry {
    #[serde(default)]
    name: Option<String>,
    #[serde(default)]
    sphere: Option<Spanned<RawSphere>>,
    #[serde(default)]
    plane: Option<Spanned<RawPlane>>,
    #[serde(default)]
    mesh: Option<Spanned<RawMesh>>,
    #[serde(default)]
    tessellated_sphere: Option<Spanned<RawTessellatedSphere>>,
    #[serde(default)]
    cube: Option<Spanned<RawCube>>,
    #[serde(default)]
    implicit: Option<Spanned<RawImplicit>>,
    #[serde(default)]
    parametric: Option<Spanned<RawParametric>>,
}

type Index3 = Spanned<Fixed<Spanned<i64>, 3, Triangle>>;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMesh {
    #[serde(default)]
    name: Option<String>,
    #[serde(default)]
    vertices: Option<Spanned<Vec<V3<Position>>>>,
    #[serde(default)]
    triangles: Option<Spanned<Vec<Index3>>>,
    #[serde(default)]
    obj: Option<Spanned<String>>,
    #[serde(default)]
    smooth: Option<bool>,
    material: Spanned<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTessellatedSphere {
    #[serde(default)]
    name: Option<String>,
    center: V3<Position>,
    radius: Num,
    slices: Spanned<i64>,
    stacks: Spanned<i64>,
    material: Spanned<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCube {
    #[serde(default)]
    name: Option<String>,
    center: V3<Position>,
    size: Num,
    material: Spanned<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawImplicit {
    #[serde(default)]
    name: Option<String>,
    f: Spanned<String>,
    bounds: Spanned<Fixed<V3<Position>, 2, Bounds>>,
    material: Spanned<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawParametric {
    #[serde(default)]
    name: Option<String>,
    x: Spanned<String>,
    y: Spanned<String>,
    z: Spanned<String>,
    u: Spanned<Fixed<Num, 2, UvRange>>,
    v: Spanned<Fixed<Num, 2, UvRange>>,
    #[serde(default)]
    resolution: Option<Spanned<Fixed<Spanned<i64>, 2, Resolution>>>,
    material: Spanned<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSphere {
    #[serde(default)]
    name: Option<String>,
    center: V3<Position>,
    radius: Num,
    material: Spanned<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPlane {
    #[serde(default)]
    name: Option<String>,
    coefficients: Spanned<Fixed<Num, 4, PlaneCoefficients>>,
    material: Spanned<String>,
}

/// A loaded scene and the warnings about it.
#[derive(Clone, Debug)]
pub struct Loaded {
    /// The validated scene.
    pub scene: Scene,
    /// Things that render but that a teacher should look at.
    pub warnings: Vec<Diagnostic>,
}

/// A file a scene names (a mesh's `obj`) could not be read. Its `Display`
/// is the message of the scene's diagnostic at the name:
/// `cannot read "PATH": REASON`.
#[derive(Debug)]
pub struct NamedFileError(pub super::read::ReadError);

impl std::fmt::Display for NamedFileError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "cannot read \"{}\": {}",
            self.0.path.display(),
            self.0.reason()
        )
    }
}

impl std::error::Error for NamedFileError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        Some(&self.0)
    }
}

/// Reads a file a scene names (a mesh's `obj`): its text and the full path
/// it was read from, or why it could not be read.
pub type FileReader<'a> = &'a dyn Fn(&str) -> Result<(String, String), NamedFileError>;

/// Collects diagnostics while converting raw values.
struct Checker<'a> {
    src: Source<'a>,
    out: Vec<Diagnostic>,
    files: FileReader<'a>,
    /// The triangles of the meshes converted so far (see [`MAX_TRIANGLES`]).
    triangles: usize,
    /// Whether an object has passed [`MAX_TRIANGLES`] (reported once).
    over_budget: bool,
    /// Errors and warnings past [`MAX_DIAGNOSTICS`], counted, not kept.
    dropped: (usize, usize),
}

/// The most problems one file reports one by one: a generated file with a
/// mistake repeated a hundred thousand times gets the first ones and a
/// count of the rest, not a hundred thousand lines.
const MAX_DIAGNOSTICS: usize = 100;

impl Checker<'_> {
    fn error(&mut self, span: Range<usize>, p: Problem) {
        if self.out.len() >= MAX_DIAGNOSTICS {
            self.dropped.0 += 1;
            return;
        }
        self.out
            .push(self.src.at(Severity::Error, span, p.message, p.hint));
    }
    fn warn(&mut self, span: Range<usize>, message: String, hint: &str) {
        if self.out.len() >= MAX_DIAGNOSTICS {
            self.dropped.1 += 1;
            return;
        }
        self.out.push(
            self.src
                .at(Severity::Warning, span, message, hint.to_string()),
        );
    }

    /// The summary of what [`MAX_DIAGNOSTICS`] left out, as one last
    /// diagnostic (an error when an error was left out, so that the file
    /// is still refused).
    fn summarize_dropped(&mut self) {
        let (errors, warnings) = self.dropped;
        if errors + warnings == 0 {
            return;
        }
        let severity = if errors > 0 {
            Severity::Error
        } else {
            Severity::Warning
        };
        self.out.push(self.src.at(
            severity,
            self.src.text.len()..self.src.text.len(),
            format!(
                "and {errors} more errors and {warnings} more warnings, not listed \
                 (the first {MAX_DIAGNOSTICS} problems are)"
            ),
            "fix the problems listed first; the rest are often the same mistake".to_string(),
        ));
    }
    fn check(&mut self, span: Range<usize>, r: Result<(), Problem>) -> bool {
        match r {
            Ok(()) => true,
            Err(p) => {
                self.error(span, p);
                false
            }
        }
    }
    /// A number that must be finite; returns it as f32 (0 when invalid).
    fn num(&mut self, name: &str, v: &Num) -> f32 {
        let x = *v.get_ref();
        if self.check(v.span(), rules::finite(name, x)) {
            x as f32
        } else {
            0.0
        }
    }
    fn num_rule(&mut self, v: &Num, rule: impl FnOnce(f64) -> Result<(), Problem>) -> f32 {
        let x = *v.get_ref();
        if self.check(v.span(), rule(x)) {
            x as f32
        } else {
            0.0
        }
    }
    fn vec3<K>(&mut self, name: &str, v: &V3<K>) -> Vec3 {
        let a = v.get_ref();
        Vec3::new(
            self.num(&format!("{name}[0]"), &a[0]),
            self.num(&format!("{name}[1]"), &a[1]),
            self.num(&format!("{name}[2]"), &a[2]),
        )
    }
    fn raw3<K>(v: &V3<K>) -> [f64; 3] {
        let a = v.get_ref();
        [*a[0].get_ref(), *a[1].get_ref(), *a[2].get_ref()]
    }
    fn colour(&mut self, name: &str, v: &V3<Colour>) -> Vec3 {
        let a = v.get_ref();
        let mut out = [0.0f32; 3];
        for (i, c) in a.iter().enumerate() {
            out[i] = self.num_rule(c, |x| rules::non_negative(&format!("{name}[{i}]"), x));
        }
        Vec3::from_array(out)
    }
    /// A formula in the variables `vars`; a syntax error points at the
    /// character inside the string where it was found.
    fn formula(&mut self, key: &str, v: &Spanned<String>, vars: &[&str]) -> Option<Formula> {
        match Formula::parse(v.get_ref(), vars) {
            Ok(f) => Some(f),
            Err(e) => {
                let span = formula_span(&self.src, v, e.position);
                self.error(
                    span,
                    Problem::new(
                        format!(
                            "in {key} = \"{}\": {} (character {} of the formula)",
                            formula::excerpt(v.get_ref(), e.position),
                            e.message,
                            e.position + 1
                        ),
                        e.hint,
                    ),
                );
                None
            }
        }
    }
    /// A whole number in `range`.
    fn count(
        &mut self,
        name: &str,
        v: &Spanned<i64>,
        range: std::ops::RangeInclusive<i64>,
        hint: &str,
    ) -> u32 {
        let x = *v.get_ref();
        if range.contains(&x) {
            x as u32
        } else {
            self.error(
                v.span(),
                Problem::new(
                    format!(
                        "{name} = {x} is out of range; {name} must be in [{}, {}]",
                        range.start(),
                        range.end()
                    ),
                    hint,
                ),
            );
            *range.start() as u32
        }
    }
    /// Takes `n` triangles of the scene's budget of [`MAX_TRIANGLES`] for
    /// the object `what` at `span`, *before* they are built: false (and an
    /// error, for the first object past the limit) when they do not fit.
    fn triangles(&mut self, span: Range<usize>, what: &str, n: usize, hint: &str) -> bool {
        let total = self.triangles.saturating_add(n);
        if total <= MAX_TRIANGLES {
            self.triangles = total;
            return true;
        }
        if !self.over_budget {
            self.over_budget = true;
            let before = self.triangles;
            self.error(
                span,
                Problem::new(
                    format!(
                        "this {what} has {n} triangles, which brings the scene to {total} \
                         ({before} before it), more than the limit of {MAX_TRIANGLES} \
                         (MAX_TRIANGLES, see docs/limits.md)"
                    ),
                    hint,
                ),
            );
        }
        false
    }
    fn direction(&mut self, name: &str, v: &V3<Direction>) -> Vec3 {
        let d = self.vec3(name, v);
        let raw = Self::raw3(v);
        if raw.iter().all(|&x| rules::finite(name, x).is_ok()) {
            self.check(v.span(), rules::non_zero(name, raw));
        }
        d
    }
}

/// Parses and validates a scene. `file` names the file in messages, and
/// its folder is where a mesh's `obj` file is looked for.
///
/// # Errors
/// Every syntax error (the first one; TOML cannot be read past it) or every
/// rule broken (all of them), each with file:line:col and a hint.
pub fn parse_scene(text: &str, file: &str) -> Result<Loaded, LoadError> {
    parse_scene_with(text, file, &|name| read_next_to(file, name))
}

/// Reads the file `name` names from a scene called `scene`: relative to the
/// folder of `scene` (when `scene` is a path), or as given when absolute.
/// Returns the text and the full path. The file is read safely (see
/// [`super::read::read_text`]): at most [`super::read::MAX_OBJ_BYTES`],
/// regular files only, so `obj = "/dev/zero"` is refused, not read forever.
///
/// # Errors
/// Why the file cannot be read.
pub fn read_next_to(scene: &str, name: &str) -> Result<(String, String), NamedFileError> {
    let dir = std::path::Path::new(scene)
        .parent()
        .map(std::path::Path::to_path_buf)
        .unwrap_or_default();
    let p = dir.join(name);
    let text = super::read::read_text(&p, super::read::MAX_OBJ_BYTES, "OBJ file")
        .map_err(NamedFileError)?;
    let full = std::fs::canonicalize(&p).unwrap_or_else(|_| p.clone());
    Ok((text, full.display().to_string()))
}

/// [`parse_scene`] for a scene that may name other files (a mesh's `obj`):
/// `files(name)` returns the named file's text and the full path it was
/// read from, or why it could not be read.
///
/// # Errors
/// As [`parse_scene`].
pub fn parse_scene_with(
    text: &str,
    file: &str,
    files: FileReader<'_>,
) -> Result<Loaded, LoadError> {
    let src = Source::new(file, text);
    let raw: RawScene = match toml::from_str(text) {
        Ok(r) => r,
        Err(e) => {
            let span = e.span().unwrap_or(0..0);
            let message = e.message().trim().to_string();
            let hint = hint_for_parse_error(&message);
            return Err(LoadError {
                diagnostics: vec![src.at(Severity::Error, span, message, hint)],
            });
        }
    };
    let mut ck = Checker {
        src,
        out: Vec::new(),
        files,
        triangles: 0,
        over_budget: false,
        dropped: (0, 0),
    };
    let scene = convert(&raw, &mut ck);
    ck.summarize_dropped();
    let errors: Vec<Diagnostic> = ck
        .out
        .iter()
        .filter(|d| d.severity == Severity::Error)
        .cloned()
        .collect();
    if errors.is_empty() {
        let warnings = ck.out;
        Ok(Loaded { scene, warnings })
    } else {
        Err(LoadError {
            diagnostics: ck.out,
        })
    }
}

/// The second stage of loading: every value of the raw tables checked
/// against `scene::rules` and turned into scene data, one table after
/// another (so the messages come in the file's usual order). Problems go
/// into `ck`; the scene returned is used only when there are none.
fn convert(raw: &RawScene, ck: &mut Checker<'_>) -> Scene {
    let camera = convert_camera(raw, ck);
    let mut render = convert_render(raw, ck);
    let effects = convert_effects(raw, ck);
    convert_quality(raw, &mut render.quality, ck);
    let materials = convert_materials(raw, ck);
    let lights = convert_lights(raw, ck);
    let objects = convert_objects(raw, &materials, camera.eye, ck);
    let scene = Scene {
        camera,
        render,
        effects,
        materials,
        lights,
        objects: objects.into(),
    };
    warn_lights_inside(&scene, raw, ck);
    scene
}

/// `[camera]`: the eye Q, the target, up and the field of view, with the
/// check that they make a view (eye and target apart, up not along the
/// line of sight).
fn convert_camera(raw: &RawScene, ck: &mut Checker<'_>) -> Camera {
    let cam = raw.camera.get_ref();
    let eye = ck.vec3("eye", &cam.eye);
    let target = ck.vec3("target", &cam.target);
    let up = cam.up.as_ref().map_or(Vec3::Y, |u| ck.vec3("up", u));
    let fov_y = cam
        .fov_y
        .as_ref()
        .map_or(40.0, |f| ck.num_rule(f, rules::fov));
    let (eye_raw, target_raw) = (Checker::raw3(&cam.eye), Checker::raw3(&cam.target));
    let up_raw = cam.up.as_ref().map_or([0.0, 1.0, 0.0], Checker::raw3);
    // Only when every number is finite (in f32 too; the others have their
    // own error already), so that eye = [1e39, ...] is not also called
    // "the same point as target".
    if eye_raw
        .iter()
        .chain(&target_raw)
        .chain(&up_raw)
        .all(|&x| rules::finite("", x).is_ok())
    {
        let span = if eye_raw == target_raw {
            cam.target.span()
        } else {
            cam.up.as_ref().map_or(raw.camera.span(), Spanned::span)
        };
        ck.check(span, rules::camera(eye_raw, target_raw, up_raw));
    }
    Camera {
        eye,
        target,
        up,
        fov_y,
    }
}

/// `[render]` and `[normals]`: the model, the transfer, the terms, the
/// shading frequency and the normals' method (`[quality]` is read by
/// [`convert_quality`], after `[effects]`, in the order of the messages).
fn convert_render(raw: &RawScene, ck: &mut Checker<'_>) -> RenderSettings {
    let mut render = RenderSettings::default();
    if let Some(r) = &raw.render {
        if let Some(b) = &r.background {
            render.background = ck.colour("background", b);
        }
        if let Some(m) = &r.model {
            match m.get_ref().as_str() {
                "phong" => render.model = Model::Phong,
                "blinn" => render.model = Model::Blinn,
                other => ck.error(
                    m.span(),
                    Problem::new(
                        format!("model = \"{other}\" is not a lighting model"),
                        "use model = \"phong\" (R.V)^n or model = \"blinn\" (N.H)^n",
                    ),
                ),
            }
        }
        if let Some(t) = &r.transfer {
            match t.get_ref().as_str() {
                "linear" => render.transfer = Transfer::Linear,
                "srgb" => render.transfer = Transfer::Srgb,
                other => ck.error(
                    t.span(),
                    Problem::new(
                        format!("transfer = \"{other}\" is not a display transfer"),
                        "use transfer = \"linear\" (shows the computed numbers) or \"srgb\"",
                    ),
                ),
            }
        }
        if let Some(terms) = &r.terms {
            let mut t = Terms {
                ambient: false,
                diffuse: false,
                specular: false,
            };
            for name in terms.get_ref() {
                match name.get_ref().as_str() {
                    "ambient" => t.ambient = true,
                    "diffuse" => t.diffuse = true,
                    "specular" => t.specular = true,
                    other => ck.error(
                        name.span(),
                        Problem::new(
                            format!("\"{other}\" is not a term of the Phong model"),
                            "terms may contain \"ambient\", \"diffuse\" and \"specular\"",
                        ),
                    ),
                }
            }
            render.terms = t;
        }
        if let Some(sh) = &r.shading {
            match ShadingMode::ALL.iter().find(|m| m.name() == sh.get_ref()) {
                Some(&m) => render.shading = m,
                None => ck.error(
                    sh.span(),
                    Problem::new(
                        format!("shading = \"{}\" is not a shading frequency", sh.get_ref()),
                        "use shading = \"flat\" (a normal per face), \"gouraud\" (light the vertices, blend colours) or \"phong\" (blend normals, light every pixel)",
                    ),
                ),
            }
        }
    }
    if let Some(nm) = &raw.normals {
        let n = &mut render.normals;
        if let Some(m) = &nm.method {
            match m.get_ref().as_str() {
                "exact" => n.method = NormalMethod::Exact,
                "central" => n.method = NormalMethod::Central,
                other => ck.error(
                    m.span(),
                    Problem::new(
                        format!("method = \"{other}\" is not a way to compute a gradient"),
                        "use method = \"exact\" (dual numbers) or \"central\" (central differences with step)",
                    ),
                ),
            }
        }
        if let Some(st) = &nm.step {
            let x = *st.get_ref();
            if x.is_finite() && x > 0.0 && x <= 1.0 {
                n.step = x;
            } else {
                ck.error(
                    st.span(),
                    Problem::new(
                        format!(
                            "step = {} is out of range; step must be in (0, 1]",
                            rules::show(x)
                        ),
                        "the step is relative to the surface's size: 1e-5 is accurate, 0.2 too large, 1e-14 too small",
                    ),
                );
            }
        }
        n.normalize = nm.normalize.unwrap_or(true);
        n.flip = nm.flip.unwrap_or(false);
    }
    render
}

/// `[effects]`: shadows, Fresnel and the depth of mirror and glass rays.
fn convert_effects(raw: &RawScene, ck: &mut Checker<'_>) -> Effects {
    let mut effects = Effects::default();
    if let Some(e) = &raw.effects {
        effects.shadows = e.shadows.unwrap_or(false);
        effects.fresnel = e.fresnel.unwrap_or(false);
        if let Some(d) = &e.max_depth {
            let v = *d.get_ref();
            if (0..=64).contains(&v) {
                effects.max_depth = v as u32;
            } else {
                ck.error(
                    d.span(),
                    Problem::new(
                        format!("max_depth = {v} is out of range; max_depth must be in [0, 64]"),
                        "0 turns reflection and refraction off; 1 to 8 is plenty for a lecture scene",
                    ),
                );
            }
        }
    }
    effects
}

/// `[quality]`: samples per pixel, arithmetic, the specular power and the
/// sRGB encoding, into `quality`.
fn convert_quality(raw: &RawScene, quality: &mut Quality, ck: &mut Checker<'_>) {
    if let Some(q) = &raw.quality {
        if let Some(n) = &q.samples {
            let v = *n.get_ref();
            match u32::try_from(v)
                .ok()
                .filter(|v| Quality::SAMPLES.contains(v))
            {
                Some(v) => {
                    quality.samples = v;
                    if v >= 64 {
                        ck.warn(
                            n.span(),
                            format!(
                                "samples = {v}: every pixel casts {v} rays, so each frame \
                                 takes {v} times as long (seconds per frame in the app)"
                            ),
                            "keep 1 while exploring; use 16 or more for a final picture",
                        );
                    }
                }
                None => ck.error(
                    n.span(),
                    Problem::new(
                        format!("samples = {v} is not a supported sample count"),
                        "use 1, 4, 16, 64 or 256 rays per pixel (a square grid)",
                    ),
                ),
            }
        }
        if let Some(a) = &q.arithmetic {
            match a.get_ref().as_str() {
                "f32" => quality.arithmetic = Arithmetic::F32,
                "f64" => quality.arithmetic = Arithmetic::F64,
                other => ck.error(
                    a.span(),
                    Problem::new(
                        format!("arithmetic = \"{other}\" is not a precision"),
                        "use arithmetic = \"f32\" (fast) or \"f64\" (the reference path)",
                    ),
                ),
            }
        }
    }

    if let Some(q) = &raw.quality {
        if let Some(p) = &q.power {
            match p.get_ref().as_str() {
                "exact" => quality.fast_power = false,
                "fast" => quality.fast_power = true,
                other => ck.error(
                    p.span(),
                    Problem::new(
                        format!("power = \"{other}\" is not a way to compute the specular power"),
                        "use power = \"exact\" (powf) or \"fast\" (exp2/log2 polynomials)",
                    ),
                ),
            }
        }
        if let Some(t) = &q.srgb {
            match t.get_ref().as_str() {
                "exact" => quality.srgb_table = false,
                "table" => quality.srgb_table = true,
                other => ck.error(
                    t.span(),
                    Problem::new(
                        format!("srgb = \"{other}\" is not a way to encode sRGB"),
                        "use srgb = \"exact\" or \"table\" (a 4096-entry lookup table)",
                    ),
                ),
            }
        }
    }
}

/// `[materials.NAME]`: each material's colours and coefficients, with
/// warnings for values that render but are not physical.
fn convert_materials(raw: &RawScene, ck: &mut Checker<'_>) -> Vec<Material> {
    let mut materials = Vec::new();
    for (name, m) in &raw.materials {
        let r = m.get_ref();
        let color = ck.colour("color", &r.color);
        let specular = r
            .specular
            .as_ref()
            .map_or(Vec3::ONE, |s| ck.colour("specular", s));
        let ka = ck.num_rule(&r.ka, |x| rules::unit_interval("ka", x));
        let kd = ck.num_rule(&r.kd, |x| rules::unit_interval("kd", x));
        let ks = ck.num_rule(&r.ks, |x| rules::unit_interval("ks", x));
        let n = ck.num_rule(&r.n, rules::exponent);
        let kr =
            r.kr.as_ref()
                .map_or(0.0, |v| ck.num_rule(v, |x| rules::unit_interval("kr", x)));
        let kt =
            r.kt.as_ref()
                .map_or(0.0, |v| ck.num_rule(v, |x| rules::unit_interval("kt", x)));
        let ior = r.ior.as_ref().map_or(1.5, |v| ck.num_rule(v, rules::ior));
        if kd + ks > 1.0 {
            ck.warn(
                r.ks.span(),
                format!("kd + ks = {} is more than 1: this material reflects more light than it receives", kd + ks),
                "physically plausible materials keep kd + ks <= 1; fine for a demonstration",
            );
        }
        if kr + kt > 1.0
            && let Some(v) = r.kt.as_ref().or(r.kr.as_ref())
        {
            ck.warn(
                v.span(),
                format!(
                    "kr + kt = {} is more than 1: each mirror or glass hit sends on more light \
                     than reached it, so reflections grow brighter with every bounce",
                    kr + kt
                ),
                &format!(
                    "keep kr + kt <= 1 (glass: kr = 0.1, kt = 0.9); past it the tree of rays \
                     behind a pixel is cut at {} rays",
                    crate::scene::limits::PIXEL_RAY_BUDGET
                ),
            );
        }
        if n > 1e4 {
            ck.warn(
                r.n.span(),
                format!(
                    "n = {n} is very large: the highlight is smaller than a pixel and may vanish"
                ),
                "values from 1 to 1000 show a visible highlight",
            );
        }
        materials.push(Material {
            name: name.clone(),
            color,
            specular,
            ka,
            kd,
            ks,
            n,
            kr,
            kt,
            ior,
        });
    }
    materials
}

/// `[[lights]]`: each entry's one kind (ambient, directional or point),
/// up to [`MAX_LIGHTS`].
fn convert_lights(raw: &RawScene, ck: &mut Checker<'_>) -> Vec<Light> {
    let mut lights = Vec::new();
    for (i, entry) in raw.lights.iter().enumerate() {
        if i == MAX_LIGHTS {
            ck.error(
                entry.span(),
                Problem::new(
                    format!(
                        "this is light {} of {}, more than the limit of {MAX_LIGHTS} lights, \
                         ambient lights included (MAX_LIGHTS, see docs/limits.md)",
                        i + 1,
                        raw.lights.len()
                    ),
                    "every pixel is lit by every light: a lecture scene has one to three; \
                     remove lights, or merge lights that shine from about the same place",
                ),
            );
            break;
        }
        let e = entry.get_ref();
        let kinds: Vec<(&str, &Spanned<RawLight>)> = [
            ("ambient", e.ambient.as_ref()),
            ("directional", e.directional.as_ref()),
            ("point", e.point.as_ref()),
        ]
        .into_iter()
        .filter_map(|(k, v)| v.map(|v| (k, v)))
        .collect();
        let [(kind, l)] = kinds.as_slice() else {
            ck.error(
                entry.span(),
                Problem::new(
                    format!(
                        "a [[lights]] entry must have exactly one of ambient, directional, point (found {})",
                        kinds.len()
                    ),
                    "write e.g. point = { color = [1.0, 1.0, 1.0], intensity = 0.8, position = [3.0, 4.0, 2.0] }",
                ),
            );
            continue;
        };
        if let Some(light) = convert_light(kind, l, e.name.clone(), ck) {
            lights.push(light);
        }
    }
    lights
}

/// `[[objects]]`: each entry's shape and the index of its material among
/// `materials`, up to [`MAX_OBJECTS`]; `eye` is the camera's, for the
/// warnings about shapes too small to see.
fn convert_objects(
    raw: &RawScene,
    materials: &[Material],
    eye: Vec3,
    ck: &mut Checker<'_>,
) -> Vec<Object> {
    let mut objects = Vec::new();
    for (i, entry) in raw.objects.iter().enumerate() {
        if i == MAX_OBJECTS {
            ck.error(
                entry.span(),
                Problem::new(
                    format!(
                        "this is object {} of {}, more than the limit of {MAX_OBJECTS} objects \
                         (MAX_OBJECTS, see docs/limits.md)",
                        i + 1,
                        raw.objects.len()
                    ),
                    "a lecture scene has a handful of objects: merge many small ones into one mesh, \
                     or split the scene",
                ),
            );
            break;
        }
        let e = entry.get_ref();
        let Some((shape, material, name)) = convert_shape(entry, ck, eye) else {
            continue;
        };
        let material_index = match materials.iter().position(|m| &m.name == material.get_ref()) {
            Some(i) => i,
            None => {
                let known: Vec<&str> = materials.iter().map(|m| m.name.as_str()).collect();
                ck.error(
                    material.span(),
                    Problem::new(
                        format!("material \"{}\" is not defined", material.get_ref()),
                        if known.is_empty() {
                            format!(
                                "add a [materials.{}] table with color, ka, kd, ks and n",
                                material.get_ref()
                            )
                        } else {
                            format!("defined materials: {}", known.join(", "))
                        },
                    ),
                );
                0
            }
        };
        objects.push(Object {
            name: e.name.clone().or(name),
            shape,
            material: material_index,
        });
    }
    objects
}

/// The object kinds, as keys of an `[[objects]]` entry.
const OBJECT_KINDS: &str = "sphere, plane, mesh, tessellated_sphere, cube, implicit, parametric";

/// The shape of one `[[objects]]` entry, its material name and its name.
fn convert_shape<'r>(
    entry: &'r Spanned<RawObjectEntry>,
    ck: &mut Checker<'_>,
    eye: Vec3,
) -> Option<(Shape, &'r Spanned<String>, Option<String>)> {
    let e = entry.get_ref();
    let count = [
        e.sphere.is_some(),
        e.plane.is_some(),
        e.mesh.is_some(),
        e.tessellated_sphere.is_some(),
        e.cube.is_some(),
        e.implicit.is_some(),
        e.parametric.is_some(),
    ]
    .iter()
    .filter(|&&b| b)
    .count();
    if count != 1 {
        ck.error(
            entry.span(),
            Problem::new(
                format!("an [[objects]] entry must have exactly one of {OBJECT_KINDS} (found {count})"),
                "write e.g. sphere = { center = [0.0, 1.0, 0.0], radius = 1.0, material = \"red\" }",
            ),
        );
        return None;
    }
    if let Some(s) = &e.sphere {
        let r = s.get_ref();
        let center = ck.vec3("center", &r.center);
        let radius = ck.num_rule(&r.radius, |x| rules::positive("radius", x));
        warn_tiny_sphere(ck, &r.radius, center, radius, eye);
        return Some((
            Shape::Sphere { center, radius },
            &r.material,
            r.name.clone(),
        ));
    }
    if let Some(p) = &e.plane {
        let r = p.get_ref();
        let k = r.coefficients.get_ref();
        let mut c = [0.0f32; 4];
        for (i, v) in k.iter().enumerate() {
            c[i] = ck.num(["A", "B", "C", "D"][i], v);
        }
        let abc = [*k[0].get_ref(), *k[1].get_ref(), *k[2].get_ref()];
        if abc.iter().all(|&x| rules::finite("", x).is_ok()) {
            ck.check(
                r.coefficients.span(),
                rules::non_zero("plane normal (A, B, C)", abc),
            );
        }
        return Some((
            Shape::Plane { coefficients: c },
            &r.material,
            r.name.clone(),
        ));
    }
    if let Some(m) = &e.mesh {
        let r = m.get_ref();
        let mesh = convert_mesh(m, ck)?;
        return Some((Shape::Mesh(Arc::new(mesh)), &r.material, r.name.clone()));
    }
    if let Some(t) = &e.tessellated_sphere {
        let r = t.get_ref();
        let center = ck.vec3("center", &r.center);
        let radius = ck.num_rule(&r.radius, |x| rules::positive("radius", x));
        let slices = ck.count(
            "slices",
            &r.slices,
            3..=1024,
            "slices divide the sphere around its axis: 3 is a prism, 64 looks round",
        );
        let stacks = ck.count(
            "stacks",
            &r.stacks,
            2..=1024,
            "stacks divide it from pole to pole: 2 is a double pyramid, 32 looks round",
        );
        // 2 * slices at the poles, 2 * slices per band between them.
        let n = 2 * slices as usize * (stacks as usize - 1);
        let hint = "use fewer slices and stacks (64 x 32 looks round and has 3968 triangles), \
                    or sphere = { ... }, which is exact and has no triangles";
        if !ck.triangles(t.span(), "tessellated_sphere", n, hint) {
            return None;
        }
        let mesh = Mesh::tessellated_sphere(center, radius, slices, stacks);
        return Some((Shape::Mesh(Arc::new(mesh)), &r.material, r.name.clone()));
    }
    if let Some(c) = &e.cube {
        let r = c.get_ref();
        let center = ck.vec3("center", &r.center);
        let size = ck.num_rule(&r.size, |x| rules::positive("size", x));
        if !ck.triangles(
            c.span(),
            "cube",
            12,
            "a cube has 12 triangles; use fewer triangles elsewhere",
        ) {
            return None;
        }
        let mesh = Mesh::cube(center, size);
        return Some((Shape::Mesh(Arc::new(mesh)), &r.material, r.name.clone()));
    }
    if let Some(i) = &e.implicit {
        let r = i.get_ref();
        let f = ck.formula("f", &r.f, &["x", "y", "z"]);
        let [a, b] = &**r.bounds.get_ref();
        let (lo, hi) = (ck.vec3("bounds[0]", a), ck.vec3("bounds[1]", b));
        if !(lo.cmplt(hi).all()) {
            ck.error(
                r.bounds.span(),
                Problem::new(
                    "bounds must be [[x_min, y_min, z_min], [x_max, y_max, z_max]] with every min below its max",
                    "the box is where the surface is searched for; make it enclose the whole surface, e.g. [[-2.0, -2.0, -2.0], [2.0, 2.0, 2.0]]",
                ),
            );
            return None;
        }
        let f = f?;
        let imp = Implicit {
            f,
            bounds: (lo, hi),
        };
        if imp.zero_everywhere() {
            ck.error(
                r.f.span(),
                Problem::new(
                    format!(
                        "f = \"{}\" is 0 everywhere, so every point of the bounds is on the surface \
                         (it would draw the box, not a surface)",
                        formula::excerpt(&imp.f.text, 0)
                    ),
                    "the surface is where f changes sign: f must depend on x, y or z, \
                     e.g. f = \"x^2 + y^2 + z^2 - 1\" (a sphere of radius 1)",
                ),
            );
            return None;
        }
        if !imp.changes_sign() {
            ck.warn(
                i.span(),
                format!(
                    "f = \"{}\" does not change sign anywhere on a 17 x 17 x 17 grid of its bounds: the surface may lie outside the box, be too thin to see, or not exist",
                    formula::excerpt(&imp.f.text, 0)
                ),
                "make the bounds enclose the surface (f < 0 on one side of it, f > 0 on the other)",
            );
        }
        let shape = Shape::Implicit(Arc::new(imp));
        return Some((shape, &r.material, r.name.clone()));
    }
    if let Some(p) = &e.parametric {
        let r = p.get_ref();
        let vars = ["u", "v"];
        let fx = ck.formula("x", &r.x, &vars);
        let fy = ck.formula("y", &r.y, &vars);
        let fz = ck.formula("z", &r.z, &vars);
        let u = param_range(ck, "u", &r.u);
        let v = param_range(ck, "v", &r.v);
        let res = match &r.resolution {
            Some(res) => {
                let [a, b] = &**res.get_ref();
                let hint = "quads along u and v: 8 looks faceted, 64 looks smooth";
                [
                    ck.count("resolution[0]", a, 1..=1024, hint),
                    ck.count("resolution[1]", b, 1..=1024, hint),
                ]
            }
            None => [48, 24],
        };
        let (fx, fy, fz, u, v) = (fx?, fy?, fz?, u?, v?);
        let n = 2 * res[0] as usize * res[1] as usize;
        let hint = "use a lower resolution: [48, 24] (the default, 2304 triangles) looks smooth";
        if !ck.triangles(p.span(), "parametric surface", n, hint) {
            return None;
        }
        let surface = Parametric::new(fx, fy, fz, u, v, res);
        let bad = surface.non_finite_points();
        if surface.mesh.triangles.is_empty() {
            let hint = match bad.first() {
                None => "x, y and z must depend on both u and v".to_string(),
                Some(b) => format!(
                    "P(u, v) is not finite at {} of the grid points (e.g. at (u, v) = ({}, {})); check the formulas and the ranges",
                    bad.len(),
                    b[0],
                    b[1]
                ),
            };
            ck.error(
                p.span(),
                Problem::new(
                    "the surface has no area: every triangle of its tessellation is degenerate",
                    hint,
                ),
            );
            return None;
        }
        if let Some(first) = bad.first() {
            ck.warn(
                p.span(),
                format!(
                    "P(u, v) is not finite at {} grid points (e.g. at (u, v) = ({}, {})); the triangles there are left out",
                    bad.len(),
                    first[0],
                    first[1]
                ),
                "a division by zero or a logarithm of 0 at the edge of the range? Shrink the range slightly",
            );
        }
        let shape = Shape::Parametric(Arc::new(surface));
        return Some((shape, &r.material, r.name.clone()));
    }
    None
}

/// `u = [lo, hi]` with `lo < hi`, both finite.
fn param_range(
    ck: &mut Checker<'_>,
    name: &str,
    v: &Spanned<Fixed<Num, 2, UvRange>>,
) -> Option<[f64; 2]> {
    let a = v.get_ref();
    let (lo, hi) = (*a[0].get_ref(), *a[1].get_ref());
    let ok_lo = ck.check(a[0].span(), rules::finite(&format!("{name}[0]"), lo));
    let ok_hi = ck.check(a[1].span(), rules::finite(&format!("{name}[1]"), hi));
    if !(ok_lo && ok_hi) {
        return None;
    }
    if lo < hi {
        Some([lo, hi])
    } else {
        ck.error(
            v.span(),
            Problem::new(
                format!(
                    "{name} = [{lo}, {hi}] is not a range; the first number must be the smaller"
                ),
                format!("e.g. {name} = [0.0, 6.283185] for a full turn"),
            ),
        );
        None
    }
}

/// `mesh = { vertices, triangles }` or `mesh = { obj = "file.obj" }`.
fn convert_mesh(m: &Spanned<RawMesh>, ck: &mut Checker<'_>) -> Option<Mesh> {
    let r = m.get_ref();
    let smooth = r.smooth.unwrap_or(false);
    let (source, vertices, triangles, spans) = match (&r.obj, &r.vertices, &r.triangles) {
        (Some(obj), None, None) => {
            let (text, resolved) = match (ck.files)(obj.get_ref()) {
                Ok(t) => t,
                Err(why) => {
                    ck.error(
                        obj.span(),
                        Problem::new(
                            why.to_string(),
                            "the OBJ file is looked for next to the scene file; check its name",
                        ),
                    );
                    return None;
                }
            };
            let (v, t) = match super::obj::parse_obj(&text) {
                Ok(vt) => vt,
                Err(why) => {
                    ck.error(
                        obj.span(),
                        Problem::new(
                            format!("{}: {why}", obj.get_ref()),
                            "the file must be a Wavefront OBJ with v and f lines",
                        ),
                    );
                    return None;
                }
            };
            (MeshSource::Obj { file: resolved }, v, t, None)
        }
        (None, Some(vs), Some(ts)) => {
            let v: Vec<Vec3> = vs
                .get_ref()
                .iter()
                .enumerate()
                .map(|(i, p)| ck.vec3(&format!("vertices[{i}]"), p))
                .collect();
            let mut t = Vec::new();
            let mut spans = Vec::new();
            for (i, tri) in ts.get_ref().iter().enumerate() {
                let mut idx = [0u32; 3];
                let mut valid = true;
                for (k, x) in tri.get_ref().iter().enumerate() {
                    let n = *x.get_ref();
                    if n < 0 || n as usize >= v.len() {
                        ck.error(
                            x.span(),
                            Problem::new(
                                format!(
                                    "triangles[{i}] names vertex {n}, but there are {} vertices (0 to {})",
                                    v.len(),
                                    v.len().saturating_sub(1)
                                ),
                                "vertices count from 0 in the order of the vertices list",
                            ),
                        );
                        valid = false;
                    } else {
                        idx[k] = n as u32;
                    }
                }
                // A triangle with a bad index is an error already; it is
                // not kept (so it raises no second, misleading warning).
                if valid {
                    t.push(idx);
                    spans.push(tri.span());
                }
            }
            (MeshSource::Inline, v, t, Some(spans))
        }
        _ => {
            ck.error(
                m.span(),
                Problem::new(
                    "a mesh needs either vertices and triangles, or obj (and not both)",
                    "write mesh = { vertices = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], triangles = [[0, 1, 2]], material = \"m\" } or mesh = { obj = \"model.obj\", material = \"m\" }",
                ),
            );
            return None;
        }
    };
    let hint = "simplify the mesh (fewer, larger triangles) or split the scene; \
                a lecture mesh has hundreds to a few thousand triangles";
    if !ck.triangles(m.span(), "mesh", triangles.len(), hint) {
        return None;
    }
    let mesh = Mesh::new(source, vertices, &triangles, smooth);
    // The first few degenerate triangles each get a warning at their
    // place; the rest one summary (a generated mesh may have thousands).
    const LISTED: usize = 10;
    if mesh.degenerate.len() > LISTED {
        ck.warn(
            m.span(),
            format!(
                "{} of the mesh's {} triangles are degenerate and skipped (the first {LISTED} are listed)",
                mesh.degenerate.len(),
                triangles.len()
            ),
            "a triangle needs three distinct vertices that are not on one line",
        );
    }
    for &d in mesh.degenerate.iter().take(LISTED) {
        let span = spans
            .as_ref()
            .and_then(|s| s.get(d as usize).cloned())
            .unwrap_or_else(|| r.obj.as_ref().map_or_else(|| m.span(), Spanned::span));
        ck.warn(
            span,
            format!(
                "triangle {d} is degenerate (its vertices are collinear or repeated) and is skipped"
            ),
            "a triangle needs three distinct vertices that are not on one line; its cross product is zero, so it has no normal",
        );
    }
    if mesh.triangles.is_empty() {
        ck.error(
            m.span(),
            Problem::new(
                "the mesh has no usable triangle",
                "give at least one triangle of three distinct, non-collinear vertices",
            ),
        );
        return None;
    }
    Some(mesh)
}

/// Where character `position` of a formula string stands in the file (see
/// [`Source::string_char_offset`]: escapes in the string are accounted for).
fn formula_span(src: &Source<'_>, v: &Spanned<String>, position: usize) -> Range<usize> {
    let span = v.span();
    let start = src
        .string_char_offset(span.clone(), v.get_ref(), position)
        .min(span.end);
    start..(start + 1).min(span.end)
}

fn convert_light(
    kind: &str,
    l: &Spanned<RawLight>,
    outer_name: Option<String>,
    ck: &mut Checker<'_>,
) -> Option<Light> {
    let r = l.get_ref();
    let color = r
        .color
        .as_ref()
        .map_or(Vec3::ONE, |c| ck.colour("color", c));
    let intensity = ck.num_rule(&r.intensity, |x| rules::non_negative("intensity", x));
    let misplaced = |ck: &mut Checker<'_>, key: &str, span: Option<Range<usize>>, allowed: &str| {
        if let Some(span) = span {
            ck.error(
                span,
                Problem::new(
                    format!("a {kind} light has no {key}"),
                    format!(
                        "a {kind} light takes {allowed}; remove {key} or change the light kind"
                    ),
                ),
            );
        }
    };
    let lk = match kind {
        "ambient" => {
            let allowed = "color and intensity";
            for (key, span) in [
                ("direction", r.direction.as_ref().map(Spanned::span)),
                ("position", r.position.as_ref().map(Spanned::span)),
                ("attenuation", r.attenuation.as_ref().map(Spanned::span)),
            ] {
                misplaced(ck, key, span, allowed);
            }
            LightKind::Ambient
        }
        "directional" => {
            let allowed = "color, intensity and direction";
            for (key, span) in [
                ("position", r.position.as_ref().map(Spanned::span)),
                ("attenuation", r.attenuation.as_ref().map(Spanned::span)),
            ] {
                misplaced(ck, key, span, allowed);
            }
            let Some(d) = &r.direction else {
                ck.error(
                    l.span(),
                    Problem::new(
                        "a directional light needs a direction",
                        "add direction = [-1.0, -1.0, -1.0] (the way the light travels)",
                    ),
                );
                return None;
            };
            LightKind::Directional {
                direction: ck.direction("direction", d),
            }
        }
        _ => {
            misplaced(
                ck,
                "direction",
                r.direction.as_ref().map(Spanned::span),
                "color, intensity, position and attenuation",
            );
            let Some(p) = &r.position else {
                ck.error(
                    l.span(),
                    Problem::new(
                        "a point light needs a position",
                        "add position = [3.0, 4.0, 2.0]",
                    ),
                );
                return None;
            };
            let position = ck.vec3("position", p);
            let attenuation = r.attenuation.as_ref().and_then(|a| {
                let raw = Checker::raw3(a);
                ck.check(a.span(), rules::attenuation_rule(raw))
                    .then(|| raw.map(|x| x as f32))
            });
            LightKind::Point {
                position,
                attenuation,
            }
        }
    };
    if kind == "ambient"
        && let Some(s) = &r.shadows
    {
        ck.error(
            s.span(),
            Problem::new(
                "an ambient light casts no shadows",
                "remove shadows = ... from the ambient light",
            ),
        );
    }
    Some(Light {
        name: outer_name.or_else(|| r.name.clone()),
        color,
        intensity,
        kind: lk,
        enabled: r.enabled.unwrap_or(true),
        casts_shadows: r.shadows.as_ref().is_none_or(|s| *s.get_ref()),
    })
}

/// Warns about a sphere much smaller than its coordinates: a radius below
/// 1e-4 of the centre's distance from the origin or from the eye. An `f32`
/// keeps about 7 significant digits, so S, N and the shadow-ray offsets of
/// such a sphere are rounded by a visible fraction of its size.
fn warn_tiny_sphere(ck: &mut Checker<'_>, raw: &Num, center: Vec3, radius: f32, eye: Vec3) {
    let c = center.as_dvec3();
    let (from_origin, from_eye) = (c.length(), c.distance(eye.as_dvec3()));
    let (far, what) = if from_origin >= from_eye {
        (from_origin, "the origin")
    } else {
        (from_eye, "the eye")
    };
    let r = f64::from(radius);
    if r > 0.0 && r < 1e-4 * far {
        // Half an ulp per axis of coordinates of size `far`, relative to r.
        let rounding = far * 3f64.sqrt() * 2f64.powi(-24) / r;
        let far = if (1e-3..1e6).contains(&far) {
            format!("{far:.3}")
        } else {
            format!("{far:.3e}")
        };
        // A percentage of many digits says nothing more than "larger than
        // the sphere": above 1000% the message says so instead.
        let by = if 100.0 * rounding <= 1000.0 {
            format!("by up to {:.2}% of the radius", 100.0 * rounding)
        } else {
            "by more than 1000% of the radius (the sphere is smaller than the rounding step)"
                .to_string()
        };
        ck.warn(
            raw.span(),
            format!(
                "radius = {} is much smaller than the sphere's distance {far} from {what}: \
                 f32 coordinates there are rounded {by}, \
                 which may show as jagged edges, speckled shadows or a missing sphere",
                rules::show(*raw.get_ref()),
            ),
            "keep features at least 1e-4 times their coordinates: scale the scene up, \
             or move it (with the camera) near the origin",
        );
    }
}

/// Warns about a point light inside a sphere: it lights only the inside.
fn warn_lights_inside(scene: &Scene, raw: &RawScene, ck: &mut Checker<'_>) {
    let mut li = 0;
    for entry in &raw.lights {
        let e = entry.get_ref();
        let Some(p) = &e.point else {
            if e.ambient.is_some() || e.directional.is_some() {
                li += 1;
            }
            continue;
        };
        if let Some(Light {
            kind: LightKind::Point { position, .. },
            ..
        }) = scene.lights.get(li)
        {
            for (oi, o) in scene.objects.iter().enumerate() {
                if let Shape::Sphere { center, radius } = o.shape
                    && position.distance(center) < radius
                {
                    ck.warn(
                        p.get_ref()
                            .position
                            .as_ref()
                            .map_or(p.span(), Spanned::span),
                        format!(
                            "this point light is inside object {oi} (a sphere): no light gets out"
                        ),
                        "move the light outside the sphere, or make that intended",
                    );
                }
            }
        }
        li += 1;
    }
}

/// Writes `scene` as a scene file that [`parse_scene`] reads back to an equal
/// scene (docs/scene-format.md section 1 layout, inline light and object tables).
#[must_use]
pub fn scene_to_toml(scene: &Scene) -> String {
    fn f(v: f32) -> String {
        format!("{v:?}")
    }
    fn v(a: Vec3) -> String {
        format!("[{}, {}, {}]", f(a.x), f(a.y), f(a.z))
    }
    fn q(s: &str) -> String {
        toml::Value::String(s.to_string()).to_string()
    }
    let mut s = String::new();
    let c = &scene.camera;
    let _ = writeln!(s, "[camera]");
    let _ = writeln!(s, "eye    = {}", v(c.eye));
    let _ = writeln!(s, "target = {}", v(c.target));
    let _ = writeln!(s, "up     = {}", v(c.up));
    let _ = writeln!(s, "fov_y  = {}", f(c.fov_y));
    let r = &scene.render;
    let _ = writeln!(s, "\n[render]");
    let _ = writeln!(s, "background = {}", v(r.background));
    let _ = writeln!(
        s,
        "model      = \"{}\"",
        match r.model {
            Model::Phong => "phong",
            Model::Blinn => "blinn",
        }
    );
    let _ = writeln!(
        s,
        "transfer   = \"{}\"",
        match r.transfer {
            Transfer::Linear => "linear",
            Transfer::Srgb => "srgb",
        }
    );
    let terms: Vec<String> = r.terms.names().iter().map(|t| format!("\"{t}\"")).collect();
    let _ = writeln!(s, "terms      = [{}]", terms.join(", "));
    if r.shading != ShadingMode::Phong {
        let _ = writeln!(s, "shading    = \"{}\"", r.shading.name());
    }
    if !r.normals.is_default() {
        let n = r.normals;
        let _ = writeln!(s, "\n[normals]");
        let method = match n.method {
            NormalMethod::Exact => "exact",
            NormalMethod::Central => "central",
        };
        let _ = writeln!(s, "method    = \"{method}\"");
        let _ = writeln!(s, "step      = {:?}", n.step);
        let _ = writeln!(s, "normalize = {}", n.normalize);
        let _ = writeln!(s, "flip      = {}", n.flip);
    }
    let quality = r.quality;
    if !quality.is_default() {
        let _ = writeln!(s, "\n[quality]");
        let _ = writeln!(s, "samples    = {}", quality.samples);
        let a = match quality.arithmetic {
            Arithmetic::F32 => "f32",
            Arithmetic::F64 => "f64",
        };
        let _ = writeln!(s, "arithmetic = \"{a}\"");
        let _ = writeln!(
            s,
            "power      = \"{}\"",
            if quality.fast_power { "fast" } else { "exact" }
        );
        let _ = writeln!(
            s,
            "srgb       = \"{}\"",
            if quality.srgb_table { "table" } else { "exact" }
        );
    }
    let _ = writeln!(s, "\n[effects]");
    let _ = writeln!(s, "shadows   = {}", scene.effects.shadows);
    let _ = writeln!(s, "max_depth = {}", scene.effects.max_depth);
    if scene.effects.fresnel {
        let _ = writeln!(s, "fresnel   = true");
    }
    for m in &scene.materials {
        let key = if m
            .name
            .chars()
            .all(|ch| ch.is_ascii_alphanumeric() || ch == '_' || ch == '-')
            && !m.name.is_empty()
        {
            m.name.clone()
        } else {
            q(&m.name)
        };
        let _ = writeln!(s, "\n[materials.{key}]");
        let _ = writeln!(s, "color    = {}", v(m.color));
        let _ = writeln!(s, "specular = {}", v(m.specular));
        let _ = writeln!(s, "ka = {}", f(m.ka));
        let _ = writeln!(s, "kd = {}", f(m.kd));
        let _ = writeln!(s, "ks = {}", f(m.ks));
        let _ = writeln!(s, "n  = {}", f(m.n));
        if m.kr != 0.0 || m.kt != 0.0 || m.ior != 1.5 {
            let _ = writeln!(s, "kr = {}", f(m.kr));
            let _ = writeln!(s, "kt = {}", f(m.kt));
            let _ = writeln!(s, "ior = {}", f(m.ior));
        }
    }
    for l in &scene.lights {
        let mut fields = vec![
            format!("color = {}", v(l.color)),
            format!("intensity = {}", f(l.intensity)),
        ];
        match l.kind {
            LightKind::Ambient => {}
            LightKind::Directional { direction } => {
                fields.push(format!("direction = {}", v(direction)))
            }
            LightKind::Point {
                position,
                attenuation,
            } => {
                fields.push(format!("position = {}", v(position)));
                if let Some(a) = attenuation {
                    fields.push(format!(
                        "attenuation = [{}, {}, {}]",
                        f(a[0]),
                        f(a[1]),
                        f(a[2])
                    ));
                }
            }
        }
        if !l.enabled {
            fields.push("enabled = false".into());
        }
        if !l.casts_shadows && !matches!(l.kind, LightKind::Ambient) {
            fields.push("shadows = false".into());
        }
        let _ = writeln!(s, "\n[[lights]]");
        if let Some(n) = &l.name {
            let _ = writeln!(s, "name = {}", q(n));
        }
        let _ = writeln!(s, "{} = {{ {} }}", l.kind.name(), fields.join(", "));
    }
    for o in &scene.objects {
        let mat = scene
            .materials
            .get(o.material)
            .map_or_else(|| q("missing"), |m| q(&m.name));
        let _ = writeln!(s, "\n[[objects]]");
        if let Some(n) = &o.name {
            let _ = writeln!(s, "name = {}", q(n));
        }
        match o.shape {
            Shape::Sphere { center, radius } => {
                let _ = writeln!(
                    s,
                    "sphere = {{ center = {}, radius = {}, material = {mat} }}",
                    v(center),
                    f(radius)
                );
            }
            Shape::Plane { coefficients: k } => {
                let _ = writeln!(
                    s,
                    "plane = {{ coefficients = [{}, {}, {}, {}], material = {mat} }}",
                    f(k[0]),
                    f(k[1]),
                    f(k[2]),
                    f(k[3])
                );
            }
            Shape::Mesh(ref m) => {
                let _ = writeln!(s, "{}", mesh_toml(m, &mat));
            }
            Shape::Implicit(ref i) => {
                let (lo, hi) = i.bounds;
                let _ = writeln!(
                    s,
                    "implicit = {{ f = {}, bounds = [{}, {}], material = {mat} }}",
                    q(&i.f.text),
                    v(lo),
                    v(hi)
                );
            }
            Shape::Parametric(ref p) => {
                let _ = writeln!(
                    s,
                    "parametric = {{ x = {}, y = {}, z = {}, u = [{:?}, {:?}], v = [{:?}, {:?}], resolution = [{}, {}], material = {mat} }}",
                    q(&p.x.text),
                    q(&p.y.text),
                    q(&p.z.text),
                    p.u[0],
                    p.u[1],
                    p.v[0],
                    p.v[1],
                    p.resolution[0],
                    p.resolution[1]
                );
            }
        }
    }
    s
}

/// One mesh object as a scene-file line.
fn mesh_toml(m: &Mesh, mat: &str) -> String {
    let f = |x: f32| format!("{x:?}");
    let v = |a: Vec3| format!("[{}, {}, {}]", f(a.x), f(a.y), f(a.z));
    match &m.source {
        MeshSource::TessellatedSphere {
            center,
            radius,
            slices,
            stacks,
        } => format!(
            "tessellated_sphere = {{ center = {}, radius = {}, slices = {slices}, stacks = {stacks}, material = {mat} }}",
            v(*center),
            f(*radius)
        ),
        MeshSource::Cube { center, size } => format!(
            "cube = {{ center = {}, size = {}, material = {mat} }}",
            v(*center),
            f(*size)
        ),
        MeshSource::Obj { file } => format!(
            "mesh = {{ obj = {}, smooth = {}, material = {mat} }}",
            toml::Value::String(file.clone()),
            m.vertex_normals.is_some()
        ),
        MeshSource::Inline | MeshSource::Parametric => {
            let vs: Vec<String> = m.vertices.iter().map(|&p| v(p)).collect();
            // Every input triangle, degenerate ones included, so that the
            // file says what the teacher wrote.
            let ts: Vec<String> = m
                .input_triangles()
                .iter()
                .map(|t| format!("[{}, {}, {}]", t[0], t[1], t[2]))
                .collect();
            format!(
                "mesh = {{ vertices = [{}], triangles = [{}], smooth = {}, material = {mat} }}",
                vs.join(", "),
                ts.join(", "),
                m.vertex_normals.is_some()
            )
        }
    }
}
