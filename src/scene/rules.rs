//! The validation rules of docs/scene-format.md section 1, one function per rule.
//!
//! Each rule takes a value (as read from a file, in `f64`) and either
//! accepts it or returns a [`Problem`]: a message that says what is wrong
//! and a hint that says how to fix it. The file loader attaches
//! file:line:col to a problem; [`scene_problems`] applies the same rules to
//! a scene built in code. Keeping the rules here, in one place, means the
//! scene file and the app can never disagree about what is valid.

use super::limits::{MAX_LIGHTS, MAX_OBJECTS, MAX_TRIANGLES};
use super::{LightKind, Scene, Shape};

/// A broken rule: what is wrong, and how to fix it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Problem {
    /// What is wrong, e.g. "ka = 1.4 is out of range; ka must be in [0, 1]".
    pub message: String,
    /// How to fix it, e.g. "use a value such as 0.1".
    pub hint: String,
}

impl Problem {
    /// A problem from a message and a hint.
    #[must_use]
    pub fn new(message: impl Into<String>, hint: impl Into<String>) -> Self {
        Self {
            message: message.into(),
            hint: hint.into(),
        }
    }
}

/// Shortest readable form of a number for messages (`1.4`, `1e39`, `nan`).
#[must_use]
pub fn show(v: f64) -> String {
    if v.is_nan() {
        "nan".into()
    } else if v.is_infinite() {
        if v > 0.0 { "inf".into() } else { "-inf".into() }
    } else if v != 0.0 && !(1e-5..1e16).contains(&v.abs()) {
        // Plain `{v}` would print 1e39 with 40 digits.
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// Every number must be finite, also after conversion to the `f32` the
/// renderer computes in (so `1e39`, which overflows `f32`, is rejected too).
pub fn finite(name: &str, v: f64) -> Result<(), Problem> {
    if v.is_finite() && (v as f32).is_finite() {
        Ok(())
    } else {
        Err(Problem::new(
            format!("{name} = {} is not a finite number", show(v)),
            format!("write an ordinary number for {name}, between -3.4e38 and 3.4e38"),
        ))
    }
}

/// The smallest positive normal `f32`, about `1.18e-38`. A positive
/// number below it is *subnormal* in `f32` (it has lost precision) or, below
/// about `1.4e-45`, rounds to 0; a radius, size or field of view that small
/// would make the renderer divide by zero or square it to 0.
pub const F32_SMALLEST_NORMAL: f64 = f32::MIN_POSITIVE as f64;

/// A value that must be `> 0` must also stay positive and normal as the
/// `f32` the renderer computes in: `radius = 1e-46` is positive in `f64`
/// (where the file is read) but 0 in `f32`. `hint` says what to write.
pub fn normal_in_f32(name: &str, v: f64, hint: &str) -> Result<(), Problem> {
    let f = v as f32;
    if v > 0.0 && !f.is_normal() {
        let becomes = if f == 0.0 {
            "would round it to 0"
        } else {
            "would keep it only as a subnormal number, without its precision"
        };
        Err(Problem::new(
            format!(
                "{name} = {} is too small for single-precision floats: the renderer computes in f32, \
                 whose smallest normal number is about 1.18e-38, and {becomes}",
                show(v)
            ),
            hint,
        ))
    } else {
        Ok(())
    }
}

/// `ka`, `kd`, `ks`, `kr`, `kt` are fractions of the incoming light: `[0, 1]`.
pub fn unit_interval(name: &str, v: f64) -> Result<(), Problem> {
    finite(name, v)?;
    if (0.0..=1.0).contains(&v) {
        Ok(())
    } else {
        Err(Problem::new(
            format!(
                "{name} = {} is out of range; {name} must be in [0, 1]",
                show(v)
            ),
            format!(
                "a reflection coefficient is a fraction of the incoming light; try {}",
                show(v.clamp(0.0, 1.0))
            ),
        ))
    }
}

/// Colours and intensities are `>= 0`.
pub fn non_negative(name: &str, v: f64) -> Result<(), Problem> {
    finite(name, v)?;
    if v >= 0.0 {
        Ok(())
    } else {
        Err(Problem::new(
            format!("{name} = {} is negative; {name} must be >= 0", show(v)),
            "light cannot be negative: use 0 for none",
        ))
    }
}

/// The specular exponent `n >= 1`.
pub fn exponent(v: f64) -> Result<(), Problem> {
    finite("n", v)?;
    if v >= 1.0 {
        Ok(())
    } else {
        Err(Problem::new(
            format!("n = {} is out of range; n must be >= 1", show(v)),
            "n is the specular exponent: 1 gives a broad highlight, 100 a small sharp one",
        ))
    }
}

/// Sizes such as a radius are `> 0` (and normal in `f32`, see
/// [`normal_in_f32`]).
pub fn positive(name: &str, v: f64) -> Result<(), Problem> {
    finite(name, v)?;
    if v > 0.0 {
        normal_in_f32(
            name,
            v,
            &format!(
                "give {name} a value of at least 1e-30, better near 1: to show something tiny, \
                 scale the whole scene up instead"
            ),
        )
    } else {
        Err(Problem::new(
            format!("{name} = {} must be > 0", show(v)),
            format!("give {name} a positive value such as 1.0"),
        ))
    }
}

/// The index of refraction `ior > 0` (and normal in `f32`).
pub fn ior(v: f64) -> Result<(), Problem> {
    finite("ior", v)?;
    if v > 0.0 {
        normal_in_f32("ior", v, "glass is about 1.5, water 1.33, air 1.0")
    } else {
        Err(Problem::new(
            format!("ior = {} must be > 0", show(v)),
            "glass is about 1.5, water 1.33, air 1.0",
        ))
    }
}

/// `0 < fov_y < 180` degrees (and normal in `f32`).
pub fn fov(v: f64) -> Result<(), Problem> {
    finite("fov_y", v)?;
    if v > 0.0 && v < 180.0 {
        normal_in_f32("fov_y", v, "a typical field of view is 40 to 60 degrees")
    } else {
        Err(Problem::new(
            format!(
                "fov_y = {} is out of range; fov_y must be in (0, 180) degrees",
                show(v)
            ),
            "a typical field of view is 40 to 60 degrees",
        ))
    }
}

/// Directions and plane normals must be non-zero, as the `f32` vector the
/// renderer uses (which normalizes any non-zero length, see
/// [`crate::geometry::unit_vector`]).
pub fn non_zero(name: &str, v: [f64; 3]) -> Result<(), Problem> {
    // The f32 vector the renderer will use must be non-zero; its length is
    // measured in f64, where neither 1e-30 nor 1e30 under- or overflows.
    let f = glam::Vec3::new(v[0] as f32, v[1] as f32, v[2] as f32);
    if f.is_finite() && f.as_dvec3().length_squared() > 0.0 {
        Ok(())
    } else {
        Err(Problem::new(
            format!(
                "{name} = [{}, {}, {}] has length zero",
                show(v[0]),
                show(v[1]),
                show(v[2])
            ),
            format!("{name} gives a direction, so at least one component must be non-zero"),
        ))
    }
}

/// `eye != target`, `up` not the zero vector, and `up` not parallel to the
/// view direction.
pub fn camera(eye: [f64; 3], target: [f64; 3], up: [f64; 3]) -> Result<(), Problem> {
    // Checked on the f32 values the camera will hold, in f64 arithmetic so
    // that very long or very short vectors neither overflow nor underflow.
    let as_f32 = |v: [f64; 3]| glam::DVec3::from(v).as_vec3().as_dvec3();
    let (e, t, u) = (as_f32(eye), as_f32(target), as_f32(up));
    let Some(forward) = (t - e).try_normalize() else {
        return Err(Problem::new(
            "camera eye and target are the same point, so there is no view direction",
            "move target to the point the camera should look at",
        ));
    };
    let Some(u) = u.try_normalize() else {
        let in_f32 = if up.iter().any(|&x| x != 0.0) {
            " in the f32 the camera holds"
        } else {
            ""
        };
        return Err(Problem::new(
            format!(
                "camera up = [{}, {}, {}] is the zero vector{in_f32}, so 'up' on screen is undefined",
                show(up[0]),
                show(up[1]),
                show(up[2])
            ),
            "up says which way is up on screen: use up = [0.0, 1.0, 0.0], or leave it out (that is the default)",
        ));
    };
    let sin = forward.cross(u).length();
    if !(sin >= 1e-6) {
        return Err(Problem::new(
            "camera up is parallel to the view direction (target - eye), so 'up' on screen is undefined",
            "use up = [0.0, 1.0, 0.0] unless the camera looks straight up or down; then use [0.0, 0.0, -1.0]",
        ));
    }
    Ok(())
}

/// The same rules applied to a scene built in code (a path names the value).
#[must_use]
pub fn scene_problems(scene: &Scene) -> Vec<String> {
    let mut out = Vec::new();
    let mut push = |path: String, r: Result<(), Problem>| {
        if let Err(p) = r {
            out.push(format!("{path}: {} ({})", p.message, p.hint));
        }
    };
    let c = &scene.camera;
    push(
        "camera".into(),
        camera(
            c.eye.as_dvec3().into(),
            c.target.as_dvec3().into(),
            c.up.as_dvec3().into(),
        ),
    );
    push("camera.fov_y".into(), fov(f64::from(c.fov_y)));
    let samples = scene.render.quality.samples;
    if !super::Quality::SAMPLES.contains(&samples) {
        push(
            "quality.samples".into(),
            Err(Problem::new(
                format!("samples = {samples} is not a supported sample count"),
                "use 1, 4, 16, 64 or 256 rays per pixel",
            )),
        );
    }
    for m in &scene.materials {
        let p = format!("materials.{}", m.name);
        for (k, v) in [
            ("ka", m.ka),
            ("kd", m.kd),
            ("ks", m.ks),
            ("kr", m.kr),
            ("kt", m.kt),
        ] {
            push(format!("{p}.{k}"), unit_interval(k, f64::from(v)));
        }
        push(format!("{p}.n"), exponent(f64::from(m.n)));
        push(format!("{p}.ior"), ior(f64::from(m.ior)));
        for v in m.color.to_array().into_iter().chain(m.specular.to_array()) {
            push(format!("{p} colour"), non_negative("colour", f64::from(v)));
        }
    }
    for (i, l) in scene.lights.iter().enumerate() {
        let p = format!("lights[{i}]");
        push(
            format!("{p}.intensity"),
            non_negative("intensity", f64::from(l.intensity)),
        );
        for v in l.color.to_array() {
            push(format!("{p}.color"), non_negative("color", f64::from(v)));
        }
        match l.kind {
            LightKind::Ambient => {}
            LightKind::Directional { direction } => {
                push(
                    format!("{p}.direction"),
                    non_zero("direction", direction.as_dvec3().into()),
                );
            }
            LightKind::Point {
                position,
                attenuation,
            } => {
                for v in position.to_array() {
                    push(format!("{p}.position"), finite("position", f64::from(v)));
                }
                if let Some(a) = attenuation {
                    push(
                        format!("{p}.attenuation"),
                        attenuation_rule(a.map(f64::from)),
                    );
                }
            }
        }
    }
    let counts = [
        ("lights", scene.lights.len(), MAX_LIGHTS, "MAX_LIGHTS"),
        ("objects", scene.objects.len(), MAX_OBJECTS, "MAX_OBJECTS"),
        (
            "triangles",
            scene.triangle_count(),
            MAX_TRIANGLES,
            "MAX_TRIANGLES",
        ),
    ];
    for (what, n, max, name) in counts {
        if n > max {
            push(
                what.into(),
                Err(Problem::new(
                    format!("the scene has {n} {what}, more than the limit of {max}"),
                    format!("see {name} in docs/limits.md"),
                )),
            );
        }
    }
    for (i, o) in scene.objects.iter().enumerate() {
        let p = format!("objects[{i}]");
        if o.material >= scene.materials.len() {
            push(
                p.clone(),
                Err(Problem::new(
                    format!("material index {} does not exist", o.material),
                    "add the material or choose an existing one",
                )),
            );
        }
        match o.shape {
            Shape::Sphere { center, radius } => {
                for v in center.to_array() {
                    push(format!("{p}.center"), finite("center", f64::from(v)));
                }
                push(format!("{p}.radius"), positive("radius", f64::from(radius)));
            }
            Shape::Plane { coefficients: k } => {
                push(
                    format!("{p}.coefficients"),
                    non_zero("plane normal (A, B, C)", [k[0], k[1], k[2]].map(f64::from)),
                );
                push(format!("{p}.coefficients"), finite("D", f64::from(k[3])));
            }
            Shape::Mesh(ref m) => {
                if m.triangles.is_empty() {
                    push(
                        format!("{p}.triangles"),
                        Err(Problem::new(
                            "the mesh has no usable triangle",
                            "give at least one triangle of three distinct, non-collinear vertices",
                        )),
                    );
                }
                if m.vertices.iter().any(|v| !v.is_finite()) {
                    push(
                        format!("{p}.vertices"),
                        Err(Problem::new(
                            "a vertex is not finite",
                            "use finite coordinates",
                        )),
                    );
                }
            }
            // Checked when the formulas were parsed.
            Shape::Implicit(_) | Shape::Parametric(_) => {}
        }
    }
    out
}

/// `[kc, kl, kq]`: each `>= 0` and not all zero (the factor is
/// `1/(kc + kl d + kq d^2)`, which must never divide by zero). Not all zero
/// *in `f32`* either: `[1e-46, 0, 0]` is `[0, 0, 0]` there. (Subnormal
/// coefficients such as `1e-45` are not zero and are allowed: the renderer
/// keeps the denominator at least `1e-6`.)
pub fn attenuation_rule(a: [f64; 3]) -> Result<(), Problem> {
    for (name, v) in ["kc", "kl", "kq"].into_iter().zip(a) {
        non_negative(name, v)?;
    }
    let hint = "use [1.0, 0.0, 0.0] for no fall-off, or e.g. [1.0, 0.09, 0.032]";
    if a.iter().all(|&v| v == 0.0) {
        return Err(Problem::new(
            "attenuation = [0, 0, 0] would divide by zero",
            hint,
        ));
    }
    if a.iter().all(|&v| v as f32 == 0.0) {
        return Err(Problem::new(
            format!(
                "attenuation = [{}, {}, {}] is too small for single-precision floats: in the f32 \
                 the renderer computes in (whose smallest normal number is about 1.18e-38) it is \
                 [0, 0, 0], which would divide by zero",
                show(a[0]),
                show(a[1]),
                show(a[2])
            ),
            "make at least one coefficient 1e-30 or more, e.g. [1.0, 0.09, 0.032] (or [1.0, 0.0, 0.0] for no fall-off)",
        ));
    }
    Ok(())
}
