//! Everything at one pixel: the lecture's computation with real numbers.
//!
//! [`probe`] follows one pixel's primary ray to S and evaluates every light
//! there with the same functions the render passes use
//! ([`crate::pixel::surface`], [`crate::pixel::shading`]), keeping every
//! intermediate value: S, N (and whether it was flipped to face the
//! viewer), V, and per light L, R (or H), N.L, R.V, the power, the terms and
//! the sum. Its `display` bytes are the pixel the renderer draws: a test
//! checks that, and the app's computation panel and the overlay arrows are
//! built from this record.

use crate::camera::View;
use crate::color;
use crate::pixel::shading;
use crate::pixel::surface::SurfacePoint;
use crate::pixel::{Plan, PlannedLight, surface};
use crate::scene::{LightKind, Model, NormalMethod, Scene, ShadingMode, Shape, Transfer};
use glam::{DVec3, Vec3};
use serde::Serialize;

/// One light at the probed point (ambient lights are summed into `ambient`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ProbeLight {
    /// Index in the scene's `[[lights]]`, ambient lights included.
    pub index: usize,
    /// "directional" or "point".
    pub kind: &'static str,
    /// The light's name, if it has one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// P, for a point light.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub position: Option<[f32; 3]>,
    /// The direction of travel, for a directional light.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub direction: Option<[f32; 3]>,
    /// `Is = color * intensity`.
    pub strength: [f32; 3],
    /// L, the unit vector from S towards the light.
    #[serde(rename = "L")]
    pub l: [f32; 3],
    /// R = 2(N.L)N - L.
    #[serde(rename = "R")]
    pub r: [f32; 3],
    /// H = normalize(L + V) (null when L = -V).
    #[serde(rename = "H")]
    pub h: Option<[f32; 3]>,
    /// N.L = cos(theta), before clamping.
    pub n_dot_l: f32,
    /// R.V = cos(phi), before clamping.
    pub r_dot_v: f32,
    /// N.H, before clamping.
    pub n_dot_h: f32,
    /// max(0, N.L): the diffuse factor.
    pub cos_theta: f32,
    /// The clamped specular base (R.V, or N.H with Blinn), 0 when N.L <= 0.
    pub cos_phi: f32,
    /// cos(phi)^n.
    pub cos_phi_n: f32,
    /// Distance from S to the light (null for a directional light).
    pub distance: Option<f32>,
    /// The attenuation factor (1 without attenuation).
    pub attenuation: f32,
    /// True when shadows are on and an object blocks this light.
    pub shadowed: bool,
    /// The blocking object's index.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub occluder: Option<usize>,
    /// True when the light is evaluated by the renderer (enabled, non-zero,
    /// and a diffuse or specular term is on).
    pub active: bool,
    /// True when L fell back to N because the light is exactly at S.
    pub l_fallback: bool,
    /// kd Is Cd max(0, N.L) (x attenuation, visibility).
    pub diffuse: [f32; 3],
    /// ks Is Cs max(0, R.V)^n (x attenuation, visibility).
    pub specular: [f32; 3],
}

impl ProbeLight {
    /// theta, the angle between N and L, in degrees (from N.L before
    /// clamping: above 90 when the light is behind the surface).
    #[must_use]
    pub fn theta_degrees(&self) -> f32 {
        self.n_dot_l.clamp(-1.0, 1.0).acos().to_degrees()
    }

    /// The specular model's base before clamping: R.V for Phong, N.H for
    /// Blinn-Phong.
    #[must_use]
    pub fn phi_base(&self, model: Model) -> f32 {
        match model {
            Model::Phong => self.r_dot_v,
            Model::Blinn => self.n_dot_h,
        }
    }

    /// phi in degrees: the angle between R and V (Phong), or between N and
    /// H (Blinn-Phong).
    #[must_use]
    pub fn phi_degrees(&self, model: Model) -> f32 {
        self.phi_base(model).clamp(-1.0, 1.0).acos().to_degrees()
    }
}

/// Everything at one pixel (docs/scene-format.md section 4's probe JSON, plus extra fields).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Probe {
    /// `[x, y]`.
    pub pixel: [u32; 2],
    /// `[width, height]`.
    pub size: [u32; 2],
    /// Whether the pixel's ray hit a surface.
    pub hit: bool,
    /// Index of the object hit.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub object: Option<usize>,
    /// Its kind: "sphere", "plane", "mesh", "implicit" or "parametric".
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kind: Option<&'static str>,
    /// The object's material name.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub material: Option<String>,
    /// Q, the eye.
    pub eye: [f32; 3],
    /// The primary ray's unit direction.
    pub ray: [f32; 3],
    /// Ray parameter t of the hit.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub t: Option<f32>,
    /// S.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub point: Option<[f32; 3]>,
    /// The normal as the surface's formula gives it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub geometric_normal: Option<[f32; 3]>,
    /// N, facing the viewer.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub normal: Option<[f32; 3]>,
    /// True when N is the negated geometric normal (the viewer sees the back side).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub flipped: Option<bool>,
    /// V.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub view: Option<[f32; 3]>,
    /// "phong" or "blinn".
    pub model: Model,
    /// The terms summed.
    pub terms: Vec<&'static str>,
    /// `Ia`, the summed ambient light.
    pub ambient_light: [f32; 3],
    /// ka Ia Cd.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ambient: Option<[f32; 3]>,
    /// The material's coefficients `[ka, kd, ks, n]`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub coefficients: Option<[f32; 4]>,
    /// Cd.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub material_color: Option<[f32; 3]>,
    /// Cs.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub material_specular: Option<[f32; 3]>,
    /// Each non-ambient light.
    pub lights: Vec<ProbeLight>,
    /// Mirror reflection and refraction at S (when the scene has them).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub secondary: Option<crate::pixel::trace::Secondary>,
    /// How the normal at S was computed (`None` for a miss).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub normal_derivation: Option<NormalDerivation>,
    /// The Gouraud blend, for a Gouraud-shaded mesh (the colour then comes
    /// from here, not from the per-pixel lights, which are listed for
    /// comparison).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gouraud: Option<GouraudProbe>,
    /// The linear sum I (the background colour for a miss).
    pub color: [f32; 3],
    /// The display transfer.
    pub transfer: Transfer,
    /// The 8-bit value on screen.
    pub display: [u8; 3],
}

/// Probes pixel (x, y) of a `width` x `height` image of `scene`.
#[must_use]
pub fn probe(scene: &Scene, width: u32, height: u32, x: u32, y: u32) -> Probe {
    let view = View::new(&scene.camera, width, height);
    probe_ray(scene, &view, x, y, view.ray(x, y))
}

/// Probes image position `(sx, sy)` in pixel units (sub-pixel, for the app's
/// drag); the pixel reported is the one containing it.
#[must_use]
pub fn probe_at(scene: &Scene, width: u32, height: u32, sx: f32, sy: f32) -> Probe {
    let view = View::new(&scene.camera, width, height);
    let x = (sx.max(0.0) as u32).min(view.width - 1);
    let y = (sy.max(0.0) as u32).min(view.height - 1);
    probe_ray(scene, &view, x, y, view.ray_at(sx, sy))
}

/// The pixel of a `width` x `height` image of `scene` in which the surface
/// point `point` is seen: its projection, floored to the pixel that
/// contains it. `None` when the point is behind the camera or outside the
/// image.
///
/// This is how a point fixed in 3-D (a lesson's S, a clicked S after the
/// camera has turned) is found again in a viewport of another size or
/// shape: the same fraction of the width and height would land on another
/// surface point as soon as the aspect ratio changes.
#[must_use]
pub fn pixel_of(scene: &Scene, width: u32, height: u32, point: glam::Vec3) -> Option<(u32, u32)> {
    if width == 0 || height == 0 {
        return None;
    }
    let view = View::new(&scene.camera, width, height);
    let s = view.project(point)?;
    let inside = s.x.is_finite()
        && s.y.is_finite()
        && s.x >= 0.0
        && s.y >= 0.0
        && s.x < width as f32
        && s.y < height as f32;
    inside.then(|| ((s.x as u32).min(width - 1), (s.y as u32).min(height - 1)))
}

/// Probes along the ray from the eye through `point` exactly (not through
/// the centre of the pixel that contains it): the numbers at a given
/// surface point, such as a worksheet's S, reported for that pixel. `None`
/// when the point is behind the camera or outside the image.
#[must_use]
pub fn probe_through(scene: &Scene, width: u32, height: u32, point: glam::Vec3) -> Option<Probe> {
    pixel_of(scene, width, height, point)?;
    let view = View::new(&scene.camera, width, height);
    let s = view.project(point)?;
    Some(probe_at(scene, width, height, s.x, s.y))
}

fn probe_ray(scene: &Scene, view: &View, x: u32, y: u32, ray: crate::geometry::Ray) -> Probe {
    let plan = Plan::for_scene(scene);
    let transfer = scene.render.transfer;
    let ia = shading::ambient_strength(&scene.lights);
    let mut p = Probe {
        pixel: [x, y],
        size: [view.width, view.height],
        hit: false,
        object: None,
        kind: None,
        material: None,
        eye: view.eye.to_array(),
        ray: ray.dir.to_array(),
        t: None,
        point: None,
        geometric_normal: None,
        normal: None,
        flipped: None,
        view: None,
        model: plan.model,
        terms: plan.terms.names(),
        ambient_light: ia.to_array(),
        ambient: None,
        coefficients: None,
        material_color: None,
        material_specular: None,
        lights: Vec::new(),
        secondary: None,
        normal_derivation: None,
        gouraud: None,
        color: scene.render.background.to_array(),
        transfer,
        display: color::to_rgb8(scene.render.background, transfer),
    };
    let Some(sp) = surface::surface_at(scene, view.eye, &ray) else {
        return p;
    };
    let m = scene.material_of(sp.object);
    p.hit = true;
    p.object = Some(sp.object);
    p.kind = scene.objects.get(sp.object).map(|o| o.shape.kind_name());
    p.material = Some(m.name.clone());
    p.t = Some(sp.t);
    p.point = Some(sp.point.to_array());
    p.geometric_normal = Some(sp.geometric_normal.to_array());
    p.normal = Some(sp.normal.to_array());
    p.flipped = Some(sp.flipped);
    p.view = Some(sp.view.to_array());
    p.coefficients = Some([m.ka, m.kd, m.ks, m.n]);
    p.material_color = Some(m.color.to_array());
    p.material_specular = Some(m.specular.to_array());
    let amb = shading::ambient(m, ia, plan.terms);
    p.ambient = Some(amb.to_array());

    let mut sum = amb;
    for (index, light) in scene.lights.iter().enumerate() {
        if !light.enabled || matches!(light.kind, LightKind::Ambient) {
            continue;
        }
        let planned = plan.lights.iter().find(|l| l.index == index).copied();
        let active = planned.is_some();
        let planned = planned.unwrap_or(PlannedLight {
            index,
            kind: light.kind,
            shadows: scene.effects.shadows && light.casts_shadows,
            attenuation: false,
        });
        let Some(e) = surface::evaluate_light(
            scene, &planned, plan.model, sp.point, sp.normal, sp.view, sp.offset,
        ) else {
            continue;
        };
        let mut f = e.geometry.factors;
        if !plan.terms.specular {
            f.spec_base = 0.0;
        }
        let c = if active {
            shading::contribution(m, e.incidence.strength, f, plan.terms)
        } else {
            shading::Contribution::default()
        };
        sum = shading::accumulate(sum, c);
        let (position, direction) = match light.kind {
            LightKind::Point { position, .. } => (Some(position.to_array()), None),
            LightKind::Directional { direction } => (None, Some(direction.to_array())),
            LightKind::Ambient => (None, None),
        };
        p.lights.push(ProbeLight {
            index,
            kind: light.kind.name(),
            name: light.name.clone(),
            position,
            direction,
            strength: e.incidence.strength.to_array(),
            l: e.incidence.l.to_array(),
            r: e.geometry.r.to_array(),
            h: e.geometry.h.map(|h| h.to_array()),
            n_dot_l: e.geometry.n_dot_l,
            r_dot_v: e.geometry.r_dot_v,
            n_dot_h: e.geometry.n_dot_h,
            cos_theta: f.diffuse,
            cos_phi: f.spec_base,
            cos_phi_n: shading::specular_power(f.spec_base, m.n),
            distance: e
                .incidence
                .distance
                .is_finite()
                .then_some(e.incidence.distance),
            attenuation: e.incidence.attenuation,
            shadowed: e.occluder.is_some(),
            occluder: e.occluder,
            active,
            l_fallback: e.incidence.l_fallback,
            diffuse: c.diffuse.to_array(),
            specular: c.specular.to_array(),
        });
    }
    p.normal_derivation = normal_derivation(scene, &sp);
    if plan.gouraud
        && let Some(g) = crate::pixel::gouraud::shade_point(scene, &plan, &sp, view.eye)
    {
        sum = g.color;
        p.gouraud = Some(GouraudProbe {
            weights: g.weights,
            corners: g
                .corners
                .iter()
                .map(|c| GouraudCorner {
                    position: c.position.to_array(),
                    normal: c.normal.to_array(),
                    view: c.view.to_array(),
                    color: c.color.to_array(),
                })
                .collect(),
            blended: g.color.to_array(),
        });
    }
    if plan.secondary && (m.kr > 0.0 || m.kt > 0.0) {
        let mut counts = crate::render::RayCounts::default();
        let s = crate::pixel::trace::secondary_of_primary(scene, &plan, &sp, ray.dir, &mut counts);
        sum = shading::add_sat(sum, Vec3::from(s.color));
        p.secondary = Some(s);
    }
    p.color = sum.to_array();
    p.display = color::to_rgb8(sum, transfer);
    p
}

/// How the normal at S was obtained, with every intermediate value: the
/// lecture's five ways of computing a normal (`probe --json` prints it as
/// `normal_derivation`, tagged by `kind`).
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum NormalDerivation {
    /// `N = (S - C) / r`.
    Sphere {
        /// C
        center: [f32; 3],
        /// r
        radius: f32,
        /// `S - C` (length r).
        s_minus_c: [f32; 3],
        /// The unit normal.
        normal: [f32; 3],
    },
    /// `N = (A, B, C) / |(A, B, C)|`.
    Plane {
        /// `(A, B, C)`
        abc: [f32; 3],
        /// `|(A, B, C)|`, in `f64` (a coefficient past about 1e19 would
        /// overflow its square in `f32`)
        length: f64,
        /// The unit normal.
        normal: [f32; 3],
    },
    /// A mesh triangle: `N = normalize((V1 - V0) x (V2 - V0))`, and for
    /// Gouraud or Phong shading the blend of the vertex normals.
    Triangle {
        /// Index among the mesh's kept triangles.
        triangle: u32,
        /// Index in the input (the file's `triangles` list or the OBJ).
        input_index: u32,
        /// V0, V1, V2 in winding order.
        vertices: [[f32; 3]; 3],
        /// `V1 - V0`
        edge1: [f32; 3],
        /// `V2 - V0`
        edge2: [f32; 3],
        /// `(V1 - V0) x (V2 - V0)` (length: twice the area), in `f64`
        /// (the products of edges longer than about 1e19 overflow `f32`).
        cross: [f64; 3],
        /// `|cross|`
        cross_length: f64,
        /// The unit face normal.
        face_normal: [f32; 3],
        /// Barycentric weights `(w0, w1, w2)` of S.
        barycentric: [f32; 3],
        /// The corner normals (vertex normals of a smooth mesh, or the face
        /// normal of a faceted one).
        vertex_normals: [[f32; 3]; 3],
        /// `w0 N0 + w1 N1 + w2 N2` before renormalizing.
        blended: [f32; 3],
        /// Its length (< 1 inside the triangle unless the normals agree).
        blended_length: f32,
        /// The shading frequency, which decides the normal used.
        shading: &'static str,
        /// The normal the lighting used (before face-forwarding).
        used: [f32; 3],
    },
    /// An implicit surface: `N = grad f / |grad f|`.
    Implicit {
        /// `f(x, y, z)` as written.
        formula: String,
        /// `f(S)` (about 0).
        value: f64,
        /// `(df/dx, df/dy, df/dz)` at S, exact (dual numbers).
        gradient: [f64; 3],
        /// `|grad f|`
        gradient_length: f64,
        /// The exact unit normal.
        normal: [f64; 3],
        /// The central-difference step `h` (relative step times the box
        /// diagonal).
        step: f64,
        /// The central-difference gradient with that step.
        central_gradient: [f64; 3],
        /// The angle between the exact and the central-difference normal,
        /// in degrees.
        central_error_degrees: f64,
        /// `"exact"` or `"central"`: which one the lighting used.
        method: &'static str,
    },
    /// A parametric surface: `N = normalize(dP/du x dP/dv)`.
    Parametric {
        /// `x(u, v)`, `y(u, v)`, `z(u, v)` as written.
        formulas: [String; 3],
        /// `(u, v)` at S: interpolated from the triangle's vertices, then
        /// refined so that `P(u, v)` is the point of the exact surface
        /// nearest to S.
        uv: [f64; 2],
        /// `P(u, v)` on the exact surface.
        point: [f64; 3],
        /// `dP/du`, exact.
        du: [f64; 3],
        /// `dP/dv`, exact.
        dv: [f64; 3],
        /// `dP/du x dP/dv`.
        cross: [f64; 3],
        /// `|dP/du x dP/dv|`
        cross_length: f64,
        /// The exact unit normal (the limit where the cross product is 0).
        normal: [f64; 3],
        /// True at a pole or fold, where the cross product vanishes.
        degenerate: bool,
        /// The tessellation's triangle and the normal the lighting used.
        triangle: Box<NormalDerivation>,
    },
}

fn f3(v: DVec3) -> [f64; 3] {
    v.to_array()
}

/// The derivation of the normal at `sp`.
#[must_use]
pub fn normal_derivation(scene: &Scene, sp: &SurfacePoint) -> Option<NormalDerivation> {
    let shape = &scene.objects.get(sp.object)?.shape;
    let settings = &scene.render;
    Some(match shape {
        &Shape::Sphere { center, radius } => NormalDerivation::Sphere {
            center: center.to_array(),
            radius,
            s_minus_c: (sp.point - center).to_array(),
            normal: sp.geometric_normal.to_array(),
        },
        &Shape::Plane { coefficients: k } => {
            let abc = Vec3::new(k[0], k[1], k[2]);
            NormalDerivation::Plane {
                abc: abc.to_array(),
                length: abc.as_dvec3().length(),
                normal: sp.geometric_normal.to_array(),
            }
        }
        Shape::Mesh(m) => triangle_derivation(m, sp, settings.shading)?,
        Shape::Implicit(f) => {
            let p = sp.point.as_dvec3();
            let g = f.gradient(p);
            let (n, _) = f.unit_normal(p);
            let n = n.as_dvec3();
            let c = f.central_gradient(p, settings.normals.step);
            // The angle as atan2(|a x b|, a.b): acos of a dot product near 1
            // would lose every digit of a small angle.
            let exact = g.grad.try_normalize().unwrap_or(n);
            let cn = c.grad.try_normalize().unwrap_or(DVec3::ZERO);
            let angle = exact.cross(cn).length().atan2(exact.dot(cn)).to_degrees();
            NormalDerivation::Implicit {
                formula: f.f.text.clone(),
                value: g.value,
                gradient: f3(g.grad),
                gradient_length: g.grad.length(),
                normal: f3(n),
                step: settings.normals.step * f.scale(),
                central_gradient: f3(c.grad),
                // A zero central gradient has no direction: the angle is
                // reported as 180 degrees, and the lighting (which cannot
                // use it) falls back to the exact gradient.
                central_error_degrees: if cn != DVec3::ZERO && angle.is_finite() {
                    angle
                } else {
                    180.0
                },
                method: match settings.normals.method {
                    NormalMethod::Exact => "exact",
                    NormalMethod::Central if cn == DVec3::ZERO => {
                        "exact (the central difference is zero at this step, so it has no direction)"
                    }
                    NormalMethod::Central => "central",
                },
            }
        }
        Shape::Parametric(ps) => {
            let tri = triangle_derivation(&ps.mesh, sp, settings.shading)?;
            let patch = sp.patch?;
            let guess = ps.uv_at(patch.triangle as usize, patch.b)?;
            let [u, v] = ps.project(sp.point.as_dvec3(), guess);
            let t = ps.tangents(u, v);
            NormalDerivation::Parametric {
                formulas: [ps.x.text.clone(), ps.y.text.clone(), ps.z.text.clone()],
                uv: [u, v],
                point: f3(t.point),
                du: f3(t.du),
                dv: f3(t.dv),
                cross: f3(t.cross),
                cross_length: t.cross.length(),
                normal: f3(t.normal),
                degenerate: t.degenerate,
                triangle: Box::new(tri),
            }
        }
    })
}

fn triangle_derivation(
    m: &crate::geometry::Mesh,
    sp: &SurfacePoint,
    mode: ShadingMode,
) -> Option<NormalDerivation> {
    let patch = sp.patch?;
    let i = patch.triangle as usize;
    let [v0, v1, v2] = m.corners(i)?;
    let (e1, e2) = (v1 - v0, v2 - v0);
    let cross = e1.as_dvec3().cross(e2.as_dvec3());
    let face = *m.face_normals.get(i)?;
    let [b1, b2] = patch.b;
    let w = [1.0 - b1 - b2, b1, b2];
    let ns = m.corner_normals(i);
    let (blended, unit) = m.blended_normal(patch)?;
    let used = match mode {
        ShadingMode::Flat => face,
        _ => unit.unwrap_or(face),
    };
    Some(NormalDerivation::Triangle {
        triangle: patch.triangle,
        input_index: m.input_index.get(i).copied().unwrap_or(0),
        vertices: [v0.to_array(), v1.to_array(), v2.to_array()],
        edge1: e1.to_array(),
        edge2: e2.to_array(),
        cross: f3(cross),
        cross_length: cross.length(),
        face_normal: face.to_array(),
        barycentric: w,
        vertex_normals: ns.map(|n| n.to_array()),
        blended: blended.to_array(),
        blended_length: blended.length(),
        shading: mode.name(),
        used: used.to_array(),
    })
}

/// The Gouraud computation at S: the three lit corners and the blend.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GouraudProbe {
    /// Barycentric weights `(w0, w1, w2)`.
    pub weights: [f32; 3],
    /// Per corner: position, normal, V and the colour lit there.
    pub corners: Vec<GouraudCorner>,
    /// `w0 I0 + w1 I1 + w2 I2`.
    pub blended: [f32; 3],
}

/// One corner of a Gouraud-shaded triangle.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GouraudCorner {
    /// The vertex.
    pub position: [f32; 3],
    /// Its normal (viewer's side).
    pub normal: [f32; 3],
    /// V at the vertex.
    pub view: [f32; 3],
    /// The Phong colour there.
    pub color: [f32; 3],
}

fn d3(a: [f64; 3]) -> String {
    format!("({}, {}, {})", num(a[0]), num(a[1]), num(a[2]))
}

impl NormalDerivation {
    /// The derivation as lines of text for the computation panel.
    #[must_use]
    pub fn explain(&self) -> Vec<String> {
        match self {
            NormalDerivation::Sphere {
                center,
                radius,
                s_minus_c,
                normal,
            } => vec![
                format!("   sphere: C = {}, r = {radius}", v3(*center)),
                format!("   S - C = {}", v3(*s_minus_c)),
                format!("   N = (S - C)/r = {}", v3(*normal)),
            ],
            NormalDerivation::Plane {
                abc,
                length,
                normal,
            } => vec![
                format!(
                    "   plane: (A, B, C) = {}, |(A, B, C)| = {}",
                    v3(*abc),
                    num(*length)
                ),
                format!("   N = (A, B, C)/|(A, B, C)| = {}", v3(*normal)),
            ],
            NormalDerivation::Triangle {
                triangle,
                input_index,
                vertices,
                edge1,
                edge2,
                cross,
                cross_length,
                face_normal,
                barycentric,
                vertex_normals,
                blended,
                blended_length,
                shading,
                used,
            } => {
                let mut v = vec![
                    format!(
                        "   triangle {input_index} (kept triangle {triangle}), vertices in winding order:"
                    ),
                    format!(
                        "   V0 = {}, V1 = {}, V2 = {}",
                        v3(vertices[0]),
                        v3(vertices[1]),
                        v3(vertices[2])
                    ),
                    format!("   V1 - V0 = {}, V2 - V0 = {}", v3(*edge1), v3(*edge2)),
                    format!(
                        "   (V1 - V0) x (V2 - V0) = {} (length {} = 2 x area)",
                        d3(*cross),
                        num(*cross_length)
                    ),
                    format!("   face normal = cross/|cross| = {}", v3(*face_normal)),
                ];
                if *shading != "flat" {
                    v.push(format!(
                        "   S = {:.3} V0 + {:.3} V1 + {:.3} V2 (barycentric weights)",
                        barycentric[0], barycentric[1], barycentric[2]
                    ));
                    v.push(format!(
                        "   corner normals N0 = {}, N1 = {}, N2 = {}",
                        v3(vertex_normals[0]),
                        v3(vertex_normals[1]),
                        v3(vertex_normals[2])
                    ));
                    v.push(format!(
                        "   w0 N0 + w1 N1 + w2 N2 = {} (length {blended_length:.4}), renormalized = {}",
                        v3(*blended),
                        v3(*used)
                    ));
                }
                v.push(format!("   shading = {shading}: N = {}", v3(*used)));
                v
            }
            NormalDerivation::Implicit {
                formula,
                value,
                gradient,
                gradient_length,
                normal,
                step,
                central_gradient,
                central_error_degrees,
                method,
            } => vec![
                format!("   implicit: f(x, y, z) = {formula}, f(S) = {value:.3e}"),
                format!(
                    "   df/dx = {:.4}, df/dy = {:.4}, df/dz = {:.4} (exact, dual numbers)",
                    gradient[0], gradient[1], gradient[2]
                ),
                format!(
                    "   |grad f| = {}, N = grad f/|grad f| = {}",
                    num(*gradient_length),
                    d3(*normal)
                ),
                format!(
                    "   central differences, h = {step:.3e}: grad f ~ {} ({central_error_degrees:.2e} degrees off)",
                    d3(*central_gradient)
                ),
                format!("   the lighting uses the {method} gradient"),
            ],
            NormalDerivation::Parametric {
                formulas,
                uv,
                point,
                du,
                dv,
                cross,
                cross_length,
                normal,
                degenerate,
                triangle,
            } => {
                let mut v = vec![
                    format!(
                        "   parametric: x = {}, y = {}, z = {}",
                        formulas[0], formulas[1], formulas[2]
                    ),
                    format!(
                        "   (u, v) at S = ({:.4}, {:.4}), P(u, v) = {}",
                        uv[0],
                        uv[1],
                        d3(*point)
                    ),
                    format!(
                        "   dP/du = {}, dP/dv = {} (exact, dual numbers)",
                        d3(*du),
                        d3(*dv)
                    ),
                    format!(
                        "   dP/du x dP/dv = {} (length {})",
                        d3(*cross),
                        num(*cross_length)
                    ),
                ];
                if *degenerate {
                    v.push(format!(
                        "   the cross product vanishes here (a pole): N is its limit from inside the domain, {}",
                        d3(*normal)
                    ));
                } else {
                    v.push(format!("   N = normalize(dP/du x dP/dv) = {}", d3(*normal)));
                }
                v.push("   rendered as a tessellation:".into());
                v.extend(triangle.explain());
                v
            }
        }
    }
}

/// A number as the probe prints it: four decimals, or four significant
/// digits in scientific notation from a million up (so that a coefficient
/// of 3e23 is not printed as 24 digits), and words for a value that is not
/// finite (which nothing the probe prints should be; this is the last
/// guard).
fn num(x: f64) -> String {
    if !x.is_finite() {
        "(too large for single precision)".to_string()
    } else if x.abs() >= 1e6 {
        format!("{x:.4e}")
    } else {
        format!("{x:.4}")
    }
}

fn v3(a: [f32; 3]) -> String {
    format!(
        "({}, {}, {})",
        num(f64::from(a[0])),
        num(f64::from(a[1])),
        num(f64::from(a[2]))
    )
}

impl Probe {
    /// The computation as plain text, laid out like the lecture's steps.
    #[must_use]
    pub fn explain(&self) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        let _ = writeln!(
            s,
            "Pixel ({}, {}) of a {}x{} image",
            self.pixel[0], self.pixel[1], self.size[0], self.size[1]
        );
        let (Some(point), Some(normal), Some(view)) = (self.point, self.normal, self.view) else {
            let _ = writeln!(s, "The ray misses every object: no surface here.");
            let _ = writeln!(
                s,
                "Background I = {}  ->  display {:?}",
                v3(self.color),
                self.display
            );
            return s;
        };
        let kind = self.kind.unwrap_or("surface");
        let _ = writeln!(
            s,
            "Hit object {} ({kind}, material {}) at t = {:.4}",
            self.object.unwrap_or(0),
            self.material.as_deref().unwrap_or("?"),
            self.t.unwrap_or(0.0)
        );
        // The lecture's order: the points P, Q, S; then the unit vectors
        // L, V, N, R.
        let _ = writeln!(s, "\n1. Points");
        for l in &self.lights {
            match (l.position, l.direction) {
                (Some(p), _) => {
                    let _ = writeln!(s, "   P (light {}) = {}", l.index, v3(p));
                }
                (_, Some(d)) => {
                    let _ = writeln!(
                        s,
                        "   light {} is directional: no P, its rays travel along {}",
                        l.index,
                        v3(d)
                    );
                }
                _ => {}
            }
        }
        let _ = writeln!(s, "   Q (eye)   = {}", v3(self.eye));
        let _ = writeln!(s, "   S (point) = {}", v3(point));
        let _ = writeln!(s, "\n2. Unit vectors at S (all point away from S)");
        for l in &self.lights {
            match (l.position, l.direction) {
                (Some(_), _) => {
                    let _ = writeln!(
                        s,
                        "   L (light {}) = (P - S)/|P - S| = {}, |P - S| = {:.4}",
                        l.index,
                        v3(l.l),
                        l.distance.unwrap_or(0.0)
                    );
                }
                (_, Some(_)) => {
                    let _ = writeln!(
                        s,
                        "   L (light {}) = -normalize(direction) = {}",
                        l.index,
                        v3(l.l)
                    );
                }
                _ => {}
            }
        }
        let _ = writeln!(s, "   V = (Q - S)/|Q - S| = {}", v3(view));
        if let Some(d) = &self.normal_derivation {
            let _ = writeln!(s, "   How N is computed here:");
            for line in d.explain() {
                let _ = writeln!(s, "{line}");
            }
        }
        // The derivation ends with the N it computes; a second "N = ..."
        // line would repeat it (or, for a mesh, show the face normal the
        // lighting does not use). What follows it is only the flip.
        if self.normal_derivation.is_none() {
            let how = match kind {
                "sphere" => "(S - C)/r",
                "plane" => "normalize(A, B, C)",
                "implicit" => "grad f/|grad f|",
                "parametric" => "the tessellation's normal",
                "mesh" => "the triangle's normal",
                _ => "the surface normal",
            };
            let _ = writeln!(
                s,
                "   N = {how} = {}",
                v3(self.geometric_normal.unwrap_or(normal))
            );
        }
        if self.flipped == Some(true) {
            let _ = writeln!(
                s,
                "   N.V < 0 (the viewer sees the other side): N is negated, N = {}",
                v3(normal)
            );
        }
        let nn = glam::Vec3::from(normal);
        let length = nn.length();
        if (length - 1.0).abs() > 1e-3 {
            let _ = writeln!(
                s,
                "   N is not normalized ([normals] normalize = false, a mistake): |N| = {}",
                num(f64::from(length))
            );
            if length >= crate::pixel::surface::MAX_RAW_NORMAL * (1.0 - 1e-6) {
                let _ = writeln!(
                    s,
                    "   (the raw normal is longer still; it is kept only up to {}: longer, \
                     R = 2(N.L)N - L would overflow single precision)",
                    num(f64::from(crate::pixel::surface::MAX_RAW_NORMAL))
                );
            }
        }
        for l in &self.lights {
            let lv = glam::Vec3::from(l.l);
            let r_vec = 2.0 * nn.dot(lv) * nn - lv;
            let len = r_vec.length();
            let _ = writeln!(
                s,
                "   R (light {}): R_vec = 2(N.L)N - L = {}, |R_vec| = {len:.4}, R = R_vec/|R_vec| = {}",
                l.index,
                v3(r_vec.to_array()),
                v3(l.r)
            );
            if let Some(h) = l.h
                && self.model == Model::Blinn
            {
                let _ = writeln!(s, "   H (light {}) = normalize(L + V) = {}", l.index, v3(h));
            }
        }
        let [ka, kd, ks, n] = self.coefficients.unwrap_or([0.0; 4]);
        let _ = writeln!(s, "\n3. Material: ka = {ka}, kd = {kd}, ks = {ks}, n = {n}");
        let _ = writeln!(
            s,
            "   Cd = {}, Cs = {}",
            v3(self.material_color.unwrap_or([1.0; 3])),
            v3(self.material_specular.unwrap_or([1.0; 3]))
        );
        let _ = writeln!(s, "\n4. Ambient: Ia = {}", v3(self.ambient_light));
        let _ = writeln!(s, "   ka Ia Cd = {}", v3(self.ambient.unwrap_or([0.0; 3])));
        let on = |t: &str| self.terms.contains(&t);
        let mut section = 0;
        for l in &self.lights {
            section += 1;
            let _ = writeln!(
                s,
                "\n5.{section} Light {} ({}){}",
                l.index,
                l.kind,
                if l.active {
                    ""
                } else {
                    " (not evaluated by the renderer)"
                }
            );
            let _ = writeln!(s, "   Is = color * intensity = {}", v3(l.strength));
            let theta = l.theta_degrees();
            let _ = writeln!(
                s,
                "   cos(theta) = N.L = {:.4} (theta = {theta:.1} degrees)  ->  max(0, N.L) = {:.4}",
                l.n_dot_l, l.cos_theta
            );
            let base = match self.model {
                Model::Phong => format!(
                    "cos(phi) = R.V = {:.4} (phi = {:.1} degrees)",
                    l.r_dot_v,
                    l.phi_degrees(Model::Phong)
                ),
                Model::Blinn => format!(
                    "N.H = {:.4} (the angle between N and H: {:.1} degrees)",
                    l.n_dot_h,
                    l.phi_degrees(Model::Blinn)
                ),
            };
            if !on("specular") {
                let _ = writeln!(s, "   {base} (the specular term is off: not used)");
            } else if l.n_dot_l <= 0.0 {
                let _ = writeln!(
                    s,
                    "   {base}, but N.L <= 0: the light is behind the surface, so the specular term is 0"
                );
            } else {
                let _ = writeln!(s, "   {base}  ->  max(0, .) = {:.4}", l.cos_phi);
                let _ = writeln!(
                    s,
                    "   cos^n(phi) = {:.4}^{n} = {:.6}",
                    l.cos_phi, l.cos_phi_n
                );
            }
            if l.attenuation != 1.0 {
                let _ = writeln!(s, "   attenuation = {:.4}", l.attenuation);
            }
            if l.shadowed {
                let _ = writeln!(
                    s,
                    "   in shadow: object {} blocks the light (no diffuse, no specular)",
                    l.occluder.unwrap_or(0)
                );
            }
            if on("diffuse") {
                let _ = writeln!(s, "   diffuse  = kd Is Cd max(0, N.L) = {}", v3(l.diffuse));
            }
            if on("specular") {
                let _ = writeln!(s, "   specular = ks Is Cs cos^n(phi) = {}", v3(l.specular));
            }
        }
        if let Some(sec) = &self.secondary {
            section += 1;
            let _ = writeln!(s, "\n5.{section} Reflection and refraction");
            if let Some(f) = sec.fresnel {
                let _ = writeln!(s, "   Schlick Fresnel F = {f:.4}");
            }
            if let Some(b) = &sec.reflection {
                let _ = writeln!(
                    s,
                    "   reflected ray D - 2(D.N)N = {}, sees {}, weight {:.4}",
                    v3(b.dir),
                    v3(b.color),
                    b.weight
                );
            }
            if sec.total_internal_reflection {
                let _ = writeln!(s, "   total internal reflection: no refracted ray");
            }
            if let Some(b) = &sec.refraction {
                let _ = writeln!(
                    s,
                    "   refracted ray (Snell) = {}, sees {}, weight {:.4}",
                    v3(b.dir),
                    v3(b.color),
                    b.weight
                );
            }
            if sec.cut_by_budget {
                let _ = writeln!(
                    s,
                    "   the ray budget ({} rays behind one pixel) ended the tree of rays here",
                    crate::pixel::trace::PIXEL_RAY_BUDGET
                );
            }
            let _ = writeln!(s, "   added: {}", v3(sec.color));
        }
        if let Some(g) = &self.gouraud {
            section += 1;
            let _ = writeln!(
                s,
                "\n5.{section} Gouraud shading: the values above are what Phong shading would compute at S;"
            );
            let _ = writeln!(
                s,
                "   the pixel instead blends the colours lit at the triangle's corners:"
            );
            for (k, c) in g.corners.iter().enumerate() {
                let _ = writeln!(
                    s,
                    "   V{k} = {}, N{k} = {}: I{k} = {}",
                    v3(c.position),
                    v3(c.normal),
                    v3(c.color)
                );
            }
            let [w0, w1, w2] = g.weights;
            let _ = writeln!(
                s,
                "   I = {w0:.3} I0 + {w1:.3} I1 + {w2:.3} I2 = {}",
                v3(g.blended)
            );
        }
        let mut summed: Vec<&str> = Vec::new();
        if on("ambient") {
            summed.push("ka Ia Cd");
        }
        if on("diffuse") {
            summed.push("sum of the diffuse terms");
        }
        if on("specular") {
            summed.push("sum of the specular terms");
        }
        if self.secondary.is_some() {
            summed.push("reflection and refraction");
        }
        let _ = writeln!(
            s,
            "\n6. Sum: I = {}",
            if summed.is_empty() {
                "0 (every term is off)".to_string()
            } else {
                summed.join(" + ")
            }
        );
        let _ = writeln!(s, "   I = {}", v3(self.color));
        let clamped = self.color.map(color::clamp01);
        let _ = writeln!(s, "   clamp(I, 0, 1) = {}", v3(clamped));
        let how = match self.transfer {
            Transfer::Linear => "round(255 * clamp(I, 0, 1))",
            Transfer::Srgb => "sRGB-encode(clamp(I, 0, 1)) * 255, rounded",
        };
        let _ = writeln!(s, "   display = {how} = {:?}", self.display);
        s
    }
}

fn tex3(a: [f32; 3]) -> String {
    format!("({:.4},\\ {:.4},\\ {:.4})", a[0], a[1], a[2])
}

impl Probe {
    /// The computation as Markdown, for handouts.
    #[must_use]
    pub fn explain_markdown(&self) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        let _ = writeln!(
            s,
            "### The lighting at pixel ({}, {})\n",
            self.pixel[0], self.pixel[1]
        );
        let (Some(point), Some(normal), Some(view)) = (self.point, self.normal, self.view) else {
            let _ = writeln!(
                s,
                "The ray misses every object; the pixel shows the background {}.",
                v3(self.color)
            );
            return s;
        };
        let [ka, kd, ks, n] = self.coefficients.unwrap_or([0.0; 4]);
        // The lecture's order: P, Q, S; L, V, N, R; then the terms.
        let _ = writeln!(s, "| quantity | value |\n|---|---|");
        for l in &self.lights {
            if let Some(p) = l.position {
                let _ = writeln!(s, "| P (light {}) | {} |", l.index, v3(p));
            }
        }
        let _ = writeln!(s, "| Q (eye) | {} |", v3(self.eye));
        let _ = writeln!(
            s,
            "| S (point on {}) | {} |",
            self.kind.unwrap_or("surface"),
            v3(point)
        );
        for l in &self.lights {
            let how = if l.position.is_some() {
                "(P − S)/\\|P − S\\|"
            } else {
                "−normalize(direction)"
            };
            let _ = writeln!(s, "| L (light {}) = {how} | {} |", l.index, v3(l.l));
        }
        let _ = writeln!(s, "| V = (Q − S)/\\|Q − S\\| | {} |", v3(view));
        let _ = writeln!(s, "| N | {} |", v3(normal));
        for l in &self.lights {
            let _ = writeln!(s, "| R (light {}) = 2(N·L)N − L | {} |", l.index, v3(l.r));
        }
        let _ = writeln!(s, "| ka, kd, ks, n | {ka}, {kd}, {ks}, {n} |");
        let _ = writeln!(
            s,
            "| ambient ka·Ia·Cd | {} |",
            v3(self.ambient.unwrap_or([0.0; 3]))
        );
        for l in &self.lights {
            let _ = writeln!(
                s,
                "| light {}: N·L, max(0, N·L) | {:.4}, {:.4} |",
                l.index, l.n_dot_l, l.cos_theta
            );
            let _ = writeln!(
                s,
                "| light {}: R·V, cos φ as used | {:.4}, {:.4} |",
                l.index, l.r_dot_v, l.cos_phi
            );
            let _ = writeln!(
                s,
                "| light {}: diffuse, specular | {}, {} |",
                l.index,
                v3(l.diffuse),
                v3(l.specular)
            );
        }
        let _ = writeln!(s, "| I | {} |", v3(self.color));
        let _ = writeln!(s, "| display | {:?} |", self.display);
        s
    }

    /// The computation as LaTeX (an `align*` environment), for handouts.
    #[must_use]
    pub fn explain_latex(&self) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        let (Some(point), Some(normal), Some(view)) = (self.point, self.normal, self.view) else {
            let _ = writeln!(
                s,
                "% pixel ({}, {}): no surface; background {}",
                self.pixel[0],
                self.pixel[1],
                tex3(self.color)
            );
            return s;
        };
        let [ka, kd, ks, n] = self.coefficients.unwrap_or([0.0; 4]);
        let _ = writeln!(
            s,
            "% Light Lab, pixel ({}, {})",
            self.pixel[0], self.pixel[1]
        );
        let _ = writeln!(s, "\\begin{{align*}}");
        // The lecture's order: the light at P, the viewer at Q, the point
        // S; then L, V, N and R (R_vec, its length, R normalized).
        for l in &self.lights {
            let i = l.index;
            match (l.position, l.direction) {
                (Some(p), _) => {
                    let _ = writeln!(s, "P_{i} &= {} \\\\", tex3(p));
                }
                (None, Some(d)) => {
                    let _ = writeln!(s, "d_{i} &= {} \\quad\\text{{(directional)}} \\\\", tex3(d));
                }
                (None, None) => {}
            }
        }
        let _ = writeln!(s, "Q &= {} & S &= {} \\\\", tex3(self.eye), tex3(point));
        for l in &self.lights {
            let i = l.index;
            let how = if l.position.is_some() {
                format!("\\frac{{P_{i} - S}}{{\\lVert P_{i} - S \\rVert}}")
            } else {
                format!("-\\frac{{d_{i}}}{{\\lVert d_{i} \\rVert}}")
            };
            let _ = writeln!(s, "L_{i} &= {how} = {} \\\\", tex3(l.l));
        }
        let _ = writeln!(
            s,
            "V &= \\frac{{Q - S}}{{\\lVert Q - S \\rVert}} = {} & N &= {} \\\\",
            tex3(view),
            tex3(normal)
        );
        let nn = glam::Vec3::from(normal);
        for l in &self.lights {
            let i = l.index;
            let lv = glam::Vec3::from(l.l);
            let r_vec = 2.0 * nn.dot(lv) * nn - lv;
            let _ = writeln!(
                s,
                "\\vec R_{i} &= 2(N\\cdot L_{i})N - L_{i} = {} & \\lVert \\vec R_{i} \\rVert &= {:.4} \\\\",
                tex3(r_vec.to_array()),
                r_vec.length()
            );
            let _ = writeln!(
                s,
                "R_{i} &= \\frac{{\\vec R_{i}}}{{\\lVert \\vec R_{i} \\rVert}} = {} \\\\",
                tex3(l.r)
            );
            let _ = writeln!(
                s,
                "\\cos\\theta_{i} &= N\\cdot L_{i} = {:.4}\\ ({:.1}^\\circ) & \\cos\\phi_{i} &= R_{i}\\cdot V = {:.4}\\ ({:.1}^\\circ) \\\\",
                l.n_dot_l,
                l.theta_degrees(),
                l.r_dot_v,
                l.phi_degrees(self.model)
            );
        }
        let _ = write!(s, "I &= k_a I_a");
        for l in &self.lights {
            let i = l.index;
            let _ = write!(
                s,
                " + k_d I_{{s,{i}}} \\max(0, \\cos\\theta_{i}) + k_s I_{{s,{i}}} \\max(0,\\cos\\phi_{i})^{{n}}"
            );
        }
        let _ = writeln!(s, " \\\\");
        let _ = writeln!(
            s,
            "&\\text{{with }} k_a = {ka},\\ k_d = {kd},\\ k_s = {ks},\\ n = {n}: \\quad I = {} \\\\",
            tex3(self.color)
        );
        let _ = writeln!(
            s,
            "\\text{{display}} &= ({}, {}, {})",
            self.display[0], self.display[1], self.display[2]
        );
        let _ = writeln!(s, "\\end{{align*}}");
        s
    }
}
