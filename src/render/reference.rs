//! The f64 reference path: the same model computed again, independently,
//! in double precision.
//!
//! Nothing here calls the `f32` renderer's functions: the camera, the
//! intersections, the Phong terms, the shadows and the Whitted recursion are
//! written again with `glam::DVec3`. It is slower and it is the yardstick:
//! "what accuracy costs in time" compares the fast `f32` images with it, and
//! tests check that the two agree to within a display code.

use crate::geometry::{Implicit, Mesh};
use crate::scene::{LightKind, Model, Object, Scene, ShadingMode, Shape};
use glam::{DVec3, Vec3};
use rayon::prelude::*;

struct Hit {
    t: f64,
    p: DVec3,
    n: DVec3,
    object: usize,
}

fn hit_sphere(
    c: DVec3,
    r: f64,
    o: DVec3,
    d: DVec3,
    t_min: f64,
    t_max: f64,
) -> Option<(f64, DVec3, DVec3)> {
    let f = o - c;
    let b = f.dot(d);
    let l = f - d * b;
    let disc = r * r - l.length_squared();
    if disc < 0.0 {
        return None;
    }
    let fl = f.length();
    let cc = (fl - r) * (fl + r);
    let q = -b - disc.sqrt().copysign(b);
    if q == 0.0 {
        return None;
    }
    let (t0, t1) = {
        let (a, b) = (cc / q, q);
        if a < b { (a, b) } else { (b, a) }
    };
    let t = [t0, t1].into_iter().find(|&t| t > t_min && t < t_max)?;
    let n = ((o + d * t) - c).normalize();
    Some((t, c + n * r, n))
}

fn hit_plane(
    k: [f32; 4],
    o: DVec3,
    d: DVec3,
    t_min: f64,
    t_max: f64,
) -> Option<(f64, DVec3, DVec3)> {
    let n = DVec3::new(f64::from(k[0]), f64::from(k[1]), f64::from(k[2]));
    let d0 = f64::from(k[3]);
    let den = n.dot(d);
    if den == 0.0 {
        return None;
    }
    let t = -(n.dot(o) + d0) / den;
    if !(t > t_min && t < t_max) {
        return None;
    }
    let p = o + d * t;
    let p = p - n * ((n.dot(p) + d0) / n.length_squared());
    Some((t, p, n.normalize()))
}

/// Every triangle tested in turn (no BVH), Möller-Trumbore in f64; the
/// normal is the face normal (flat) or the interpolated vertex normals
/// (Gouraud and Phong: the reference is the smooth surface that Gouraud
/// shading approximates).
fn hit_mesh(
    m: &Mesh,
    shading: ShadingMode,
    o: DVec3,
    d: DVec3,
    t_min: f64,
    t_max: f64,
) -> Option<(f64, DVec3, DVec3)> {
    let mut best: Option<(f64, usize, f64, f64)> = None;
    let mut limit = t_max;
    for (i, tri) in m.triangles.iter().enumerate() {
        let [v0, v1, v2] = tri.map(|k| m.vertices[k as usize].as_dvec3());
        let (e1, e2) = (v1 - v0, v2 - v0);
        let p = d.cross(e2);
        let det = e1.dot(p);
        if det == 0.0 {
            continue;
        }
        let s = o - v0;
        let b1 = s.dot(p) / det;
        let q = s.cross(e1);
        let b2 = d.dot(q) / det;
        let t = e2.dot(q) / det;
        if b1 >= 0.0 && b2 >= 0.0 && b1 + b2 <= 1.0 && t > t_min && t < limit {
            limit = t;
            best = Some((t, i, b1, b2));
        }
    }
    let (t, i, b1, b2) = best?;
    let tri = m.triangles[i];
    let [v0, v1, v2] = tri.map(|k| m.vertices[k as usize].as_dvec3());
    let face = (v1 - v0).cross(v2 - v0).normalize();
    let n = match (&m.vertex_normals, shading) {
        (Some(vn), ShadingMode::Gouraud | ShadingMode::Phong) => {
            let [n0, n1, n2] = tri.map(|k| vn[k as usize].as_dvec3());
            let n = n0 * (1.0 - b1 - b2) + n1 * b1 + n2 * b2;
            let n = n.try_normalize().unwrap_or(face);
            // The interpolated normal on the side of the face normal.
            if n.dot(face) < 0.0 { -n } else { n }
        }
        _ => face,
    };
    Some((t, v0 * (1.0 - b1 - b2) + v1 * b1 + v2 * b2, n))
}

/// The implicit surface's own root finder (there is no second one), with
/// the exact gradient normal.
fn hit_implicit(
    f: &Implicit,
    o: DVec3,
    d: DVec3,
    t_min: f64,
    t_max: f64,
) -> Option<(f64, DVec3, DVec3)> {
    let start = o + d * t_min;
    let ray = crate::geometry::Ray {
        origin: start.as_vec3(),
        dir: d.as_vec3(),
    };
    let limit = if t_max.is_finite() {
        (t_max - t_min) as f32
    } else {
        f32::INFINITY
    };
    let h = f.intersect(&ray, limit)?;
    let p = h.point.as_dvec3();
    let n = f
        .gradient(p)
        .grad
        .try_normalize()
        .unwrap_or(h.normal.as_dvec3());
    Some((t_min + f64::from(h.t), p, n))
}

fn closest(
    objects: &[Object],
    shading: ShadingMode,
    o: DVec3,
    d: DVec3,
    t_min: f64,
    t_max: f64,
) -> Option<Hit> {
    let mut best: Option<Hit> = None;
    let mut limit = t_max;
    for (i, obj) in objects.iter().enumerate() {
        let h = match obj.shape {
            Shape::Sphere { center, radius } => {
                hit_sphere(center.as_dvec3(), f64::from(radius), o, d, t_min, limit)
            }
            Shape::Plane { coefficients } => hit_plane(coefficients, o, d, t_min, limit),
            Shape::Mesh(ref m) => hit_mesh(m, shading, o, d, t_min, limit),
            Shape::Parametric(ref p) => hit_mesh(&p.mesh, shading, o, d, t_min, limit),
            Shape::Implicit(ref f) => hit_implicit(f, o, d, t_min, limit),
        };
        if let Some((t, p, n)) = h {
            limit = t;
            best = Some(Hit { t, p, n, object: i });
        }
    }
    best
}

/// A relative epsilon for leaving a surface: f64 has digits to spare.
fn eps(p: DVec3) -> f64 {
    1e-9 * p.abs().max_element().max(1.0)
}

fn shade(scene: &Scene, o: DVec3, d: DVec3, depth: u32, throughput: f64) -> DVec3 {
    let Some(h) = closest(
        &scene.objects,
        scene.render.shading,
        o,
        d,
        0.0,
        f64::INFINITY,
    ) else {
        return scene.render.background.as_dvec3();
    };
    let _ = h.t;
    let m = scene.material_of(h.object);
    let v = (o - h.p).normalize();
    let inside = h.n.dot(v) < 0.0;
    let n = if inside { -h.n } else { h.n };
    let cd = m.color.as_dvec3();
    let cs = m.specular.as_dvec3();
    let terms = scene.render.terms;
    let mut ia = DVec3::ZERO;
    for l in &scene.lights {
        if l.enabled && matches!(l.kind, LightKind::Ambient) {
            ia += l.color.as_dvec3() * f64::from(l.intensity);
        }
    }
    let mut sum = if terms.ambient {
        ia * cd * f64::from(m.ka)
    } else {
        DVec3::ZERO
    };
    for l in &scene.lights {
        if !l.enabled {
            continue;
        }
        let is = l.color.as_dvec3() * f64::from(l.intensity);
        let (lv, dist, att) = match l.kind {
            LightKind::Ambient => continue,
            LightKind::Directional { direction } => {
                ((-direction.as_dvec3()).normalize(), f64::INFINITY, 1.0)
            }
            LightKind::Point {
                position,
                attenuation,
            } => {
                let to = position.as_dvec3() - h.p;
                let dist = to.length();
                let lv = if dist > 0.0 { to / dist } else { n };
                let att = attenuation.map_or(1.0, |[kc, kl, kq]| {
                    1.0 / (f64::from(kc) + f64::from(kl) * dist + f64::from(kq) * dist * dist)
                        .max(1e-6)
                });
                (lv, dist, att)
            }
        };
        let ndl = n.dot(lv);
        if ndl <= 0.0 {
            continue;
        }
        if scene.effects.shadows && l.casts_shadows {
            let start = h.p + n * eps(h.p);
            let limit = if dist.is_finite() {
                dist * (1.0 - 1e-9)
            } else {
                f64::INFINITY
            };
            if closest(&scene.objects, scene.render.shading, start, lv, 0.0, limit).is_some() {
                continue;
            }
        }
        if terms.diffuse {
            sum += is * cd * (f64::from(m.kd) * ndl.min(1.0) * att);
        }
        if terms.specular && m.ks > 0.0 {
            let base = match scene.render.model {
                Model::Phong => (2.0 * ndl * n - lv).dot(v),
                Model::Blinn => {
                    let h2 = lv + v;
                    if h2.length_squared() > 0.0 {
                        n.dot(h2.normalize())
                    } else {
                        0.0
                    }
                }
            };
            let base = base.clamp(0.0, 1.0);
            sum += is * cs * (f64::from(m.ks) * base.powf(f64::from(m.n)) * att);
        }
    }
    if depth < scene.effects.max_depth && (m.kr > 0.0 || m.kt > 0.0) {
        let ior = f64::from(m.ior).max(1e-3);
        let (n1, n2) = if inside { (ior, 1.0) } else { (1.0, ior) };
        let cos_i = (-d.dot(n)).clamp(0.0, 1.0);
        let mut kr = f64::from(m.kr);
        let mut kt = f64::from(m.kt);
        let eta = n1 / n2;
        let sin2_t = eta * eta * (1.0 - cos_i * cos_i);
        if kt > 0.0 && scene.effects.fresnel {
            let f0 = ((n1 - n2) / (n1 + n2)).powi(2);
            let f = if n1 > n2 && sin2_t > 1.0 {
                1.0
            } else {
                let c = if n1 > n2 {
                    (1.0 - sin2_t).sqrt()
                } else {
                    cos_i
                };
                f0 + (1.0 - f0) * (1.0 - c).powi(5)
            };
            kr += kt * f;
            kt *= 1.0 - f;
        }
        if kt > 0.0 && sin2_t > 1.0 {
            kr += kt;
            kt = 0.0;
        }
        let min = f64::from(crate::pixel::trace::MIN_THROUGHPUT);
        if kr > 0.0 && throughput * kr >= min {
            let r = (d - 2.0 * d.dot(n) * n).normalize();
            sum += kr * shade(scene, h.p + n * eps(h.p), r, depth + 1, throughput * kr);
        }
        if kt > 0.0 && throughput * kt >= min {
            let t = (d * eta + n * (eta * cos_i - (1.0 - sin2_t).max(0.0).sqrt())).normalize();
            sum += kt * shade(scene, h.p - n * eps(h.p), t, depth + 1, throughput * kt);
        }
    }
    sum
}

/// The camera ray direction through image position `(sx, sy)`, in f64.
fn direction(scene: &Scene, w: u32, h: u32, sx: f64, sy: f64) -> (DVec3, DVec3) {
    let c = &scene.camera;
    let eye = c.eye.as_dvec3();
    let forward = (c.target.as_dvec3() - eye).normalize();
    let right = forward.cross(c.up.as_dvec3()).normalize();
    let up = right.cross(forward);
    let half_h = (f64::from(c.fov_y).to_radians() * 0.5).tan();
    let half_w = half_h * f64::from(w) / f64::from(h);
    let px = (2.0 * sx / f64::from(w) - 1.0) * half_w;
    let py = (1.0 - 2.0 * sy / f64::from(h)) * half_h;
    (eye, (forward + right * px + up * py).normalize())
}

/// Linear intensities of the f64 path at `samples` stratified samples per
/// pixel (1: the pixel centre, as docs/scene-format.md section 3), averaged with a box filter.
#[must_use]
pub fn render_linear(scene: &Scene, w: u32, h: u32, samples: u32) -> Vec<Vec3> {
    let grid = f64::from(samples.max(1)).sqrt().round().max(1.0) as u32;
    (0..h)
        .into_par_iter()
        .flat_map_iter(|y| {
            (0..w).map(move |x| {
                let mut acc = DVec3::ZERO;
                for j in 0..grid {
                    for i in 0..grid {
                        let (ox, oy) = super::supersample::offset(x, y, i, j, grid);
                        let (eye, d) = direction(scene, w, h, f64::from(x) + ox, f64::from(y) + oy);
                        let c = shade(scene, eye, d, 0, 1.0);
                        acc += c.clamp(DVec3::ZERO, DVec3::ONE);
                    }
                }
                (acc / f64::from(grid * grid)).as_vec3()
            })
        })
        .collect()
}
