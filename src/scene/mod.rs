//! The scene: pure, validated data.
//!
//! A [`Scene`] is what a scene file (docs/scene-format.md section 1) describes once it has
//! been read and checked by [`crate::io`]: a camera, render and effect
//! settings, named materials, lights and objects. Nothing in here reads
//! files or knows about pixels; the renderer takes a `&Scene` and the app
//! edits one in place.
//!
//! Invariants (checked once, at the boundary, by [`crate::io::scene`]):
//! every number is finite, colours and intensities are `>= 0`, `ka, kd, ks,
//! kr, kt` are in `[0, 1]`, `n >= 1`, radii are `> 0` (and normal `f32`
//! numbers, not 0 or subnormal), directions and plane normals are non-zero,
//! `eye != target`, `up` is non-zero and not parallel to the view
//! direction, every object's material index is in range, and the scene
//! keeps the work limits of [`limits`]. Code that
//! builds a `Scene` by hand (tests, the app) keeps them too; the renderer
//! still never lets a NaN reach a pixel if they are broken.

pub mod limits;
pub mod rules;

use glam::Vec3;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// A pinhole camera (docs/scene-format.md section 3).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Camera {
    /// Q, the observer's eye.
    pub eye: Vec3,
    /// The point the camera looks at.
    pub target: Vec3,
    /// Which way is up on screen (need not be perpendicular to the view).
    pub up: Vec3,
    /// Full vertical field of view in degrees, `0 < fov_y < 180`.
    pub fov_y: f32,
}

/// Which specular lobe is used.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Model {
    /// Phong: `max(0, R.V)^n` with `R = 2(N.L)N - L`.
    #[default]
    Phong,
    /// Blinn-Phong: `max(0, N.H)^n` with `H = normalize(L + V)`.
    Blinn,
}

/// How linear intensities become 8-bit display values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Transfer {
    /// `round(255 * clamp(I, 0, 1))`: the screen shows the number computed by hand.
    #[default]
    Linear,
    /// The sRGB encoding of `clamp(I, 0, 1)`.
    Srgb,
}

/// Which of the three Phong terms are summed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Terms {
    /// `ka * Ia * Cd`
    pub ambient: bool,
    /// `kd * Is * Cd * max(0, N.L)` per light
    pub diffuse: bool,
    /// `ks * Is * Cs * max(0, R.V)^n` per light
    pub specular: bool,
}

impl Default for Terms {
    fn default() -> Self {
        Self::ALL
    }
}

impl Terms {
    /// All three terms: the full Phong sum.
    pub const ALL: Terms = Terms {
        ambient: true,
        diffuse: true,
        specular: true,
    };

    /// The terms as the names used in `[render] terms`.
    #[must_use]
    pub fn names(&self) -> Vec<&'static str> {
        let mut v = Vec::new();
        if self.ambient {
            v.push("ambient");
        }
        if self.diffuse {
            v.push("diffuse");
        }
        if self.specular {
            v.push("specular");
        }
        v
    }
}

/// The arithmetic a frame is computed in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Arithmetic {
    /// Single precision: the fast renderer.
    #[default]
    F32,
    /// Double precision: the independent reference path (slower).
    F64,
}

/// The `[quality]` table: settings that trade time for accuracy.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Quality {
    /// Rays per pixel: 1, 4, 16, 64 or 256 (a square grid, jittered).
    pub samples: u32,
    /// f32 or the f64 reference path.
    pub arithmetic: Arithmetic,
    /// The specular power: exact `powf`, or `exp2(n log2 x)` with short
    /// polynomials (`power = "fast"`).
    pub fast_power: bool,
    /// The sRGB encoding: exact, or a 4096-entry table (`srgb = "table"`).
    pub srgb_table: bool,
}

impl Default for Quality {
    fn default() -> Self {
        Self {
            samples: 1,
            arithmetic: Arithmetic::F32,
            fast_power: false,
            srgb_table: false,
        }
    }
}

impl Quality {
    /// The sample counts the format accepts.
    pub const SAMPLES: [u32; 5] = [1, 4, 16, 64, 256];

    /// True for the fast default (one f32 sample per pixel).
    #[must_use]
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }
}

/// The `[render]` table.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RenderSettings {
    /// Linear RGB of pixels whose ray hits nothing.
    pub background: Vec3,
    /// Phong or Blinn-Phong.
    pub model: Model,
    /// Linear or sRGB display encoding.
    pub transfer: Transfer,
    /// Which terms are summed.
    pub terms: Terms,
    /// The `[quality]` table (kept here with the other render settings).
    pub quality: Quality,
    /// `[render] shading`: how meshes and tessellations are shaded.
    pub shading: ShadingMode,
    /// The `[normals]` table: how normals are computed, and the mistakes a
    /// lesson may switch on on purpose.
    pub normals: NormalSettings,
}

/// Shading frequency for polygon meshes and parametric tessellations
/// (spheres, planes and implicit surfaces always get their exact normal
/// at every pixel).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ShadingMode {
    /// One normal per face: every triangle is one flat colour (with a
    /// point light, V and L still vary a little across it).
    Flat,
    /// Lighting computed at the three vertices with their normals, the
    /// colours interpolated across the triangle (Gouraud 1971). A highlight
    /// that falls inside a triangle is lost or smeared.
    Gouraud,
    /// The vertex normals interpolated across the triangle and renormalized,
    /// lighting per pixel (Phong 1975).
    #[default]
    Phong,
}

impl ShadingMode {
    /// Every mode, in the order the app lists them.
    pub const ALL: [ShadingMode; 3] = [ShadingMode::Flat, ShadingMode::Gouraud, ShadingMode::Phong];

    /// The name used in the scene file.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            ShadingMode::Flat => "flat",
            ShadingMode::Gouraud => "gouraud",
            ShadingMode::Phong => "phong",
        }
    }
}

/// How the gradient of an implicit surface is computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NormalMethod {
    /// Exactly, by automatic differentiation (dual numbers).
    #[default]
    Exact,
    /// By central differences with the step [`NormalSettings::step`].
    Central,
}

/// The `[normals]` table.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct NormalSettings {
    /// Exact or central-difference gradients (implicit surfaces).
    pub method: NormalMethod,
    /// The central-difference step, relative to the surface's size
    /// (its bounding box diagonal). Default `1e-5`.
    pub step: f64,
    /// Normalize N (default). Off shows the mistake of lighting with the
    /// raw normal: a sphere's `S - C`, a triangle's cross product, `grad f`,
    /// or an interpolated normal that was not renormalized.
    pub normalize: bool,
    /// Reverse the winding (negate every normal) and stop face-forwarding,
    /// as a renderer that trusts the normal's sign does: the mistake of a
    /// mesh listed clockwise.
    pub flip: bool,
}

impl Default for NormalSettings {
    fn default() -> Self {
        Self {
            method: NormalMethod::Exact,
            step: 1e-5,
            normalize: true,
            flip: false,
        }
    }
}

impl NormalSettings {
    /// True when nothing is changed from the correct computation.
    #[must_use]
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }
}

impl Default for RenderSettings {
    fn default() -> Self {
        Self {
            background: Vec3::new(0.05, 0.05, 0.08),
            model: Model::Phong,
            transfer: Transfer::Linear,
            terms: Terms::ALL,
            quality: Quality::default(),
            shading: ShadingMode::Phong,
            normals: NormalSettings::default(),
        }
    }
}

/// The `[effects]` table: every effect is off unless the scene asks for it.
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct Effects {
    /// Hard shadows from directional and point lights.
    pub shadows: bool,
    /// Greater than 0 enables mirror reflection / refraction rays: the
    /// number of bounces a ray may make after the primary hit.
    pub max_depth: u32,
    /// Schlick's Fresnel approximation for transmissive materials
    /// (extension key `fresnel = true`): the share `kt` of light is split into
    /// a reflected part `F` and a transmitted part `1 - F` by the angle of
    /// incidence, `F = F0 + (1 - F0)(1 - cos theta)^5`,
    /// `F0 = ((ior - 1)/(ior + 1))^2`.
    pub fresnel: bool,
}

/// A material: how a surface reflects light.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Material {
    /// The name used by objects (`material = "red"`).
    pub name: String,
    /// Cd: modulates the ambient and diffuse terms.
    pub color: Vec3,
    /// Cs: modulates the specular term (default white).
    pub specular: Vec3,
    /// Ambient reflection coefficient, `[0, 1]`.
    pub ka: f32,
    /// Diffuse reflection coefficient, `[0, 1]`.
    pub kd: f32,
    /// Specular reflection coefficient, `[0, 1]`.
    pub ks: f32,
    /// Specular exponent, `>= 1`: large n, small sharp highlight.
    pub n: f32,
    /// Mirror reflectance, `[0, 1]` (used only when `max_depth > 0`).
    pub kr: f32,
    /// Transmission, `[0, 1]` (used only when `max_depth > 0`).
    pub kt: f32,
    /// Index of refraction, `> 0`.
    pub ior: f32,
}

impl Material {
    /// A plain white material with the given coefficients (tests, the app's
    /// "add material").
    #[must_use]
    pub fn new(name: &str, ka: f32, kd: f32, ks: f32, n: f32) -> Self {
        Self {
            name: name.to_string(),
            color: Vec3::ONE,
            specular: Vec3::ONE,
            ka,
            kd,
            ks,
            n,
            kr: 0.0,
            kt: 0.0,
            ior: 1.5,
        }
    }
}

/// What kind of light, with the data that kind needs.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum LightKind {
    /// Light that comes from everywhere equally: no direction, no position.
    Ambient,
    /// Parallel rays, like the sun. `direction` is the way the light
    /// *travels*; at every surface point `L = -normalize(direction)`.
    Directional {
        /// Direction of travel (non-zero).
        direction: Vec3,
    },
    /// Rays in all directions from `position`. `L = (P - S)/|P - S|`.
    Point {
        /// P, the light's position.
        position: Vec3,
        /// `[kc, kl, kq]`: the light is scaled by `1/(kc + kl d + kq d^2)`.
        attenuation: Option<[f32; 3]>,
    },
}

impl LightKind {
    /// `"ambient"`, `"directional"` or `"point"`, as in the scene file.
    #[must_use]
    pub fn name(&self) -> &'static str {
        match self {
            LightKind::Ambient => "ambient",
            LightKind::Directional { .. } => "directional",
            LightKind::Point { .. } => "point",
        }
    }
}

/// One `[[lights]]` entry.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Light {
    /// Optional display name.
    pub name: Option<String>,
    /// Linear RGB colour, each `>= 0`.
    pub color: Vec3,
    /// Scalar intensity `>= 0`; `Is = color * intensity`.
    pub intensity: f32,
    /// Ambient, directional or point.
    pub kind: LightKind,
    /// A switched-off light contributes nothing (the app's enable box; saved
    /// as `enabled = false`, an extension key).
    pub enabled: bool,
    /// Per-light shadow switch (extension key `shadows = false`); only
    /// matters when `[effects] shadows` is on.
    pub casts_shadows: bool,
}

impl Light {
    /// A white ambient light.
    #[must_use]
    pub fn ambient(intensity: f32) -> Self {
        Self::with_kind(LightKind::Ambient, intensity)
    }
    /// A white directional light travelling along `direction`.
    #[must_use]
    pub fn directional(direction: Vec3, intensity: f32) -> Self {
        Self::with_kind(LightKind::Directional { direction }, intensity)
    }
    /// A white point light at `position`, without attenuation.
    #[must_use]
    pub fn point(position: Vec3, intensity: f32) -> Self {
        Self::with_kind(
            LightKind::Point {
                position,
                attenuation: None,
            },
            intensity,
        )
    }
    fn with_kind(kind: LightKind, intensity: f32) -> Self {
        Self {
            name: None,
            color: Vec3::ONE,
            intensity,
            kind,
            enabled: true,
            casts_shadows: true,
        }
    }
    /// `Is = color * intensity`, the light's strength per RGB channel.
    #[must_use]
    pub fn strength(&self) -> Vec3 {
        self.color * self.intensity
    }
}

/// The geometry of an object (defined with the intersection code it
/// feeds, in [`crate::geometry`]).
pub use crate::geometry::Shape;

/// One `[[objects]]` entry.
#[derive(Clone, Debug, PartialEq)]
pub struct Object {
    /// Optional display name.
    pub name: Option<String>,
    /// The geometry.
    pub shape: Shape,
    /// Index into [`Scene::materials`].
    pub material: usize,
}

impl AsRef<Shape> for Object {
    /// The object's geometry: what [`crate::geometry`]'s searches over a
    /// list of objects look at (they know nothing else of an object).
    fn as_ref(&self) -> &Shape {
        &self.shape
    }
}

/// A whole validated scene.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// The observer.
    pub camera: Camera,
    /// `[render]`
    pub render: RenderSettings,
    /// `[effects]`
    pub effects: Effects,
    /// Materials in file order.
    pub materials: Vec<Material>,
    /// Lights in file order (ambient ones included).
    pub lights: Vec<Light>,
    /// Objects in file order.
    pub objects: ObjectList,
}

/// A scene's objects in file order, with the search structure that finds a
/// ray's hit among them.
///
/// It reads and writes as the `Vec<Object>` it holds (through `Deref` and
/// `DerefMut`). With more than [`geometry::accel::MIN_OBJECTS`] bounded
/// objects, the first ray asked about builds a BVH
/// ([`geometry::accel::Bvh`]); any change to the list (every change goes
/// through `DerefMut`) drops it, so it can never describe objects that are
/// no longer there.
///
/// [`geometry::accel::MIN_OBJECTS`]: crate::geometry::accel::MIN_OBJECTS
/// [`geometry::accel::Bvh`]: crate::geometry::accel::Bvh
#[derive(Default)]
pub struct ObjectList {
    items: Vec<Object>,
    accel: std::sync::OnceLock<Option<Arc<crate::geometry::accel::Bvh>>>,
}

impl ObjectList {
    /// The list with no search structure yet.
    #[must_use]
    pub fn new(items: Vec<Object>) -> Self {
        Self {
            items,
            accel: std::sync::OnceLock::new(),
        }
    }

    /// The BVH, when the list has enough bounded objects to want one.
    fn accel(&self) -> Option<&crate::geometry::accel::Bvh> {
        self.accel
            .get_or_init(|| {
                let bounded = self
                    .items
                    .iter()
                    .filter(|o| !matches!(o.shape, Shape::Plane { .. }))
                    .count();
                (bounded > crate::geometry::accel::MIN_OBJECTS)
                    .then(|| Arc::new(crate::geometry::accel::Bvh::build(&self.items)))
            })
            .as_deref()
    }

    /// The closest hit with `t > 0` (docs/scene-format.md section 3): the same answer as
    /// [`crate::geometry::intersect`], found through the BVH when there is
    /// one.
    #[must_use]
    pub fn intersect(&self, ray: &crate::geometry::Ray) -> Option<crate::geometry::Hit> {
        match self.accel() {
            Some(b) => b.intersect(&self.items, ray),
            None => crate::geometry::intersect(&self.items, ray),
        }
    }

    /// An object blocking `origin + t dir`, `0 < t < t_max` (a shadow ray),
    /// as [`crate::geometry::occluded`].
    #[must_use]
    pub fn occluded(&self, ray: &crate::geometry::Ray, t_max: f32) -> Option<usize> {
        match self.accel() {
            Some(b) => b.occluded(&self.items, ray, t_max),
            None => crate::geometry::occluded(&self.items, ray, t_max),
        }
    }
}

impl From<Vec<Object>> for ObjectList {
    fn from(items: Vec<Object>) -> Self {
        Self::new(items)
    }
}

impl FromIterator<Object> for ObjectList {
    fn from_iter<I: IntoIterator<Item = Object>>(iter: I) -> Self {
        Self::new(iter.into_iter().collect())
    }
}

impl std::ops::Deref for ObjectList {
    type Target = Vec<Object>;
    fn deref(&self) -> &Vec<Object> {
        &self.items
    }
}

impl std::ops::DerefMut for ObjectList {
    fn deref_mut(&mut self) -> &mut Vec<Object> {
        // The caller may change anything: the BVH is rebuilt when next asked.
        self.accel = std::sync::OnceLock::new();
        &mut self.items
    }
}

impl<'a> IntoIterator for &'a ObjectList {
    type Item = &'a Object;
    type IntoIter = std::slice::Iter<'a, Object>;
    fn into_iter(self) -> Self::IntoIter {
        self.items.iter()
    }
}

impl<'a> IntoIterator for &'a mut ObjectList {
    type Item = &'a mut Object;
    type IntoIter = std::slice::IterMut<'a, Object>;
    fn into_iter(self) -> Self::IntoIter {
        // Through `DerefMut`, which drops the BVH.
        let items: &'a mut Vec<Object> = self;
        items.iter_mut()
    }
}

impl Clone for ObjectList {
    fn clone(&self) -> Self {
        Self {
            items: self.items.clone(),
            // The same objects: the same hierarchy (shared, not rebuilt).
            accel: self.accel.clone(),
        }
    }
}

impl PartialEq for ObjectList {
    fn eq(&self, other: &Self) -> bool {
        self.items == other.items
    }
}

impl std::fmt::Debug for ObjectList {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.items.fmt(f)
    }
}

impl Scene {
    /// The mesh of object `o` when the scene shades it with Gouraud's
    /// method (a mesh or a parametric surface's tessellation, with
    /// `[render] shading = "gouraud"`).
    #[must_use]
    pub fn gouraud_mesh(&self, o: usize) -> Option<&crate::geometry::Mesh> {
        if self.render.shading != ShadingMode::Gouraud {
            return None;
        }
        match &self.objects.get(o)?.shape {
            Shape::Mesh(m) => Some(m),
            Shape::Parametric(p) => Some(&p.mesh),
            _ => None,
        }
    }

    /// Whether any object of the scene is Gouraud-shaded.
    #[must_use]
    pub fn has_gouraud(&self) -> bool {
        (0..self.objects.len()).any(|o| self.gouraud_mesh(o).is_some())
    }

    /// `Ia`: the sum of the enabled ambient lights' `color * intensity`.
    /// Ambient is added once per pixel, never per light.
    #[must_use]
    pub fn ambient_intensity(&self) -> Vec3 {
        self.lights
            .iter()
            .filter(|l| l.enabled && matches!(l.kind, LightKind::Ambient))
            .map(Light::strength)
            .sum()
    }

    /// The material of object `i`. Falls back to the first material (and
    /// then to a grey default) if an index is out of range, so a scene
    /// edited by hand can never make the renderer panic.
    #[must_use]
    pub fn material_of(&self, object: usize) -> &Material {
        static FALLBACK: std::sync::OnceLock<Material> = std::sync::OnceLock::new();
        self.objects
            .get(object)
            .and_then(|o| self.materials.get(o.material))
            .or_else(|| self.materials.first())
            .unwrap_or_else(|| {
                FALLBACK.get_or_init(|| Material::new("fallback", 0.1, 0.7, 0.0, 1.0))
            })
    }

    /// The triangles of all meshes (inline, OBJ, tessellated spheres,
    /// cubes, parametric surfaces), as built: what
    /// [`limits::MAX_TRIANGLES`] bounds.
    #[must_use]
    pub fn triangle_count(&self) -> usize {
        self.objects
            .iter()
            .map(|o| match &o.shape {
                Shape::Mesh(m) => m.triangles.len(),
                Shape::Parametric(p) => p.mesh.triangles.len(),
                Shape::Sphere { .. } | Shape::Plane { .. } | Shape::Implicit(_) => 0,
            })
            .sum()
    }

    /// The index of the material called `name`.
    #[must_use]
    pub fn material_index(&self, name: &str) -> Option<usize> {
        self.materials.iter().position(|m| m.name == name)
    }

    /// Every rule of docs/scene-format.md section 1 that a scene built in code could break,
    /// as human-readable problems (empty = valid). The file loader reports
    /// the same rules with file:line:col; this is for scenes edited in the
    /// app or built by generators.
    #[must_use]
    pub fn problems(&self) -> Vec<String> {
        rules::scene_problems(self)
    }
}
