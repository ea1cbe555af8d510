//! An independent `f64` reference of docs/scene-format.md sections 2 and 3, compared with
//! the probe (and the shading functions) over random scenes and vectors.
//!
//! The reference is written from docs/scene-format.md, separately from the
//! production code (which stays `f32`, not generic): its own camera, its own
//! intersection (the geometric form), its own shadow test, its own terms.
//! Values are compared with an absolute plus a relative tolerance; where the
//! formulas are discontinuous (`N.L` at 0 switches specular on and off, a
//! shadow edge, a silhouette, a near-tie of two surfaces) a case within a
//! small band of the discontinuity is not compared.

use super::secondary::scaled;
use super::sphere::reference_t;
use super::strategies::{assert_probe_finite, config, log_uniform, uniform32, unit_dir};
use glam::{DVec3, Vec3};
use lightlab::pixel::shading::{contribution, incidence, light_geometry};
use lightlab::probe::{Probe, probe};
use lightlab::scene::{
    Camera, Effects, Light, LightKind, Material, Model, Object, RenderSettings, Scene, Shape,
    Terms, Transfer,
};
use proptest::prelude::*;

fn d(v: Vec3) -> DVec3 {
    v.as_dvec3()
}

/// docs/scene-format.md section 3: the unit direction through the centre of pixel (x, y).
fn reference_ray(c: &Camera, w: u32, h: u32, x: u32, y: u32) -> DVec3 {
    let forward = (d(c.target) - d(c.eye)).normalize();
    let right = forward.cross(d(c.up)).normalize();
    let up = right.cross(forward);
    let half_h = (f64::from(c.fov_y).to_radians() / 2.0).tan();
    let half_w = half_h * f64::from(w) / f64::from(h);
    let px = (2.0 * (f64::from(x) + 0.5) / f64::from(w) - 1.0) * half_w;
    let py = (1.0 - 2.0 * (f64::from(y) + 0.5) / f64::from(h)) * half_h;
    (forward + right * px + up * py).normalize()
}

/// The roots t of a ray with one shape (both of a sphere's, possibly
/// negative), and the ray parameter where the ray grazes the shape, if it
/// does (within a band of a sphere's silhouette, or nearly parallel to a
/// plane): there a hit or a miss are both right.
fn roots(shape: &Shape, o: DVec3, dir: DVec3) -> (Vec<f64>, Option<f64>) {
    match *shape {
        Shape::Sphere { center, radius } => {
            let (_, margin) = reference_t(d(center), f64::from(radius), o, dir);
            let oc = d(center) - o;
            let tca = oc.dot(dir) / dir.length_squared();
            let edge = (margin.abs() < 1e-5).then_some(tca);
            if margin < 0.0 {
                return (vec![], edge);
            }
            let thc = (margin * f64::from(radius).powi(2) / dir.length_squared()).sqrt();
            (vec![tca - thc, tca + thc], edge)
        }
        // Only spheres and planes are generated here.
        Shape::Mesh(_) | Shape::Implicit(_) | Shape::Parametric(_) => (vec![], None),
        Shape::Plane { coefficients: k } => {
            let n = DVec3::new(f64::from(k[0]), f64::from(k[1]), f64::from(k[2]));
            let denom = n.dot(dir);
            let t = -(n.dot(o) + f64::from(k[3])) / denom;
            if denom.abs() < 1e-6 * n.length() * dir.length() {
                return (vec![], Some(if t.is_finite() { t } else { 0.0 }));
            }
            (vec![t], None)
        }
    }
}

/// The closest hit (object, t) with t > 0 of the ray from the eye; `Err`
/// when the answer is ambiguous (a silhouette, a near tie of two objects, a
/// surface through the eye).
fn reference_hit(
    objects: &[Object],
    o: DVec3,
    dir: DVec3,
    scale: f64,
) -> Result<Option<(usize, f64)>, ()> {
    let mut all: Vec<(f64, usize)> = Vec::new();
    for (i, obj) in objects.iter().enumerate() {
        let (ts, edge) = roots(&obj.shape, o, dir);
        if edge.is_some_and(|t| t > -1e-9) {
            return Err(());
        }
        all.extend(ts.into_iter().map(|t| (t, i)));
    }
    all.retain(|&(t, _)| t > -1e-9);
    all.sort_by(|a, b| a.0.total_cmp(&b.0));
    let Some(&(t0, i0)) = all.first() else {
        return Ok(None);
    };
    if t0 < 1e-4 * scale {
        return Err(());
    }
    if all
        .iter()
        .any(|&(t, i)| i != i0 && (t - t0).abs() <= 1e-5 * t0)
    {
        return Err(());
    }
    Ok(Some((i0, t0)))
}

/// The geometric normal of docs/scene-format.md section 2 at S.
fn reference_normal(shape: &Shape, s: DVec3) -> DVec3 {
    match *shape {
        Shape::Sphere { center, .. } => (s - d(center)).normalize(),
        Shape::Plane { coefficients: k } => {
            DVec3::new(f64::from(k[0]), f64::from(k[1]), f64::from(k[2])).normalize()
        }
        Shape::Mesh(_) | Shape::Implicit(_) | Shape::Parametric(_) => DVec3::Y,
    }
}

/// One light at S, per docs/scene-format.md section 2.
#[derive(Debug)]
struct RefLight {
    index: usize,
    n_dot_l: f64,
    r_dot_v: f64,
    n_dot_h: Option<f64>,
    attenuation: f64,
    shadowed: bool,
    diffuse: DVec3,
    specular: DVec3,
    /// The tolerance of `diffuse`, from an error of 5e-5 in N.L.
    diffuse_tol: f64,
    /// The tolerance of `specular`, from the sensitivity of `base^n`.
    specular_tol: f64,
}

/// Is the segment from S towards a light blocked? `Err` when a surface is
/// within a band of the segment's ends or grazed by it (a shadow edge).
fn reference_blocked(
    scene: &Scene,
    hit_object: usize,
    s: DVec3,
    l: DVec3,
    dist: f64,
    scale: f64,
) -> Result<bool, ()> {
    let tol = 1e-4 * (scale + s.abs().max_element());
    let mut blocked = false;
    for (i, obj) in scene.objects.iter().enumerate() {
        let (mut ts, edge) = roots(&obj.shape, s, l);
        if edge.is_some_and(|t| t > -tol && t < dist + tol) {
            return Err(());
        }
        if i == hit_object {
            // The root closest to 0 is S itself.
            if let Some(k) = (0..ts.len()).min_by(|&a, &b| ts[a].abs().total_cmp(&ts[b].abs())) {
                if ts[k].abs() > tol {
                    return Err(()); // S is not on its own surface?
                }
                ts.remove(k);
            }
        }
        for t in ts {
            if t.abs() <= tol || (t - dist).abs() <= tol {
                return Err(());
            }
            if t > tol && t < dist - tol {
                blocked = true;
            }
        }
    }
    Ok(blocked)
}

/// Everything at the probed point, in f64, from the probe's S. `Err` when
/// the case is within a band of a discontinuity.
fn reference_lights(scene: &Scene, p: &Probe, scale: f64) -> Result<(DVec3, Vec<RefLight>), ()> {
    let object = p.object.ok_or(())?;
    let s = d(Vec3::from(p.point.ok_or(())?));
    let q = d(scene.camera.eye);
    let shape = &scene.objects[object].shape;
    let m = scene.material_of(object);
    let terms = scene.render.terms;
    let v = (q - s).normalize();
    let g = reference_normal(shape, s);
    if g.dot(v).abs() < 1e-4 {
        return Err(()); // seen edge-on: which side faces the viewer is a coin toss
    }
    let n = if g.dot(v) < 0.0 { -g } else { g };
    let cd = d(m.color);
    let cs = d(m.specular);
    let ia: DVec3 = scene
        .lights
        .iter()
        .filter(|l| l.enabled && matches!(l.kind, LightKind::Ambient))
        .map(|l| d(l.color) * f64::from(l.intensity))
        .sum();
    let ambient = if terms.ambient {
        ia * cd * f64::from(m.ka)
    } else {
        DVec3::ZERO
    };
    let mut out = Vec::new();
    for (index, light) in scene.lights.iter().enumerate() {
        if !light.enabled {
            continue;
        }
        let is = d(light.color) * f64::from(light.intensity);
        let (l, dist, attenuation) = match light.kind {
            LightKind::Ambient => continue,
            LightKind::Directional { direction } => (-d(direction).normalize(), f64::INFINITY, 1.0),
            LightKind::Point {
                position,
                attenuation,
            } => {
                let to = d(position) - s;
                let dist = to.length();
                if dist < 1e-3 * scale {
                    return Err(());
                }
                let att = attenuation.map_or(1.0, |[kc, kl, kq]| {
                    1.0 / (f64::from(kc) + f64::from(kl) * dist + f64::from(kq) * dist * dist)
                });
                (to / dist, dist, att)
            }
        };
        let n_dot_l = n.dot(l);
        if n_dot_l.abs() < 1e-4 {
            return Err(()); // the terminator: specular switches on or off here
        }
        let r = 2.0 * n_dot_l * n - l;
        let r_dot_v = r.dot(v);
        let h = (l + v).try_normalize();
        if (l + v).length() < 1e-4 {
            return Err(());
        }
        let n_dot_h = h.map(|h| n.dot(h));
        let shadowed = scene.effects.shadows
            && light.casts_shadows
            && n_dot_l > 0.0
            && reference_blocked(scene, object, s, l, dist, scale)?;
        let vis = if shadowed { 0.0 } else { 1.0 };
        let diffuse = if terms.diffuse {
            f64::from(m.kd) * is * cd * n_dot_l.max(0.0) * attenuation * vis
        } else {
            DVec3::ZERO
        };
        let base = match scene.render.model {
            Model::Phong => r_dot_v,
            Model::Blinn => n_dot_h.unwrap_or(0.0),
        }
        .clamp(0.0, 1.0);
        let exponent = f64::from(m.n);
        let scale = f64::from(m.ks) * is.max_element() * cs.max_element() * attenuation * vis;
        let (specular, specular_tol) = if terms.specular && n_dot_l > 0.0 {
            let slope = exponent * (base + 5e-5).min(1.0).powf(exponent - 1.0);
            (
                f64::from(m.ks) * is * cs * base.powf(exponent) * attenuation * vis,
                scale * (slope * 5e-5 + 1e-6) + 1e-6,
            )
        } else {
            (DVec3::ZERO, 0.0)
        };
        out.push(RefLight {
            index,
            n_dot_l,
            r_dot_v,
            n_dot_h,
            attenuation,
            shadowed,
            diffuse,
            specular,
            diffuse_tol: f64::from(m.kd) * is.max_element() * cd.max_element() * attenuation * 5e-5
                + 1e-6,
            specular_tol,
        });
    }
    Ok((ambient, out))
}

#[track_caller]
fn close(what: &str, got: f64, want: f64, abs: f64, rel: f64) -> Result<(), TestCaseError> {
    let tol = abs + rel * want.abs();
    prop_assert!(
        (got - want).abs() <= tol,
        "{what}: probe {got}, reference {want} (tolerance {tol:e})"
    );
    Ok(())
}

fn close3(what: &str, got: [f32; 3], want: DVec3, abs: f64, rel: f64) -> Result<(), TestCaseError> {
    for (i, (g, w)) in got.iter().zip(want.to_array()).enumerate() {
        close(&format!("{what}[{i}]"), f64::from(*g), w, abs, rel)?;
    }
    Ok(())
}

/// Compares a probe with the reference. Returns whether the case was compared.
/// `scale` is the size of the scene (1 for the generated one).
fn compare(
    scene: &Scene,
    scale: f64,
    (w, h): (u32, u32),
    (x, y): (u32, u32),
) -> Result<bool, TestCaseError> {
    let p = probe(scene, w, h, x, y);
    assert_probe_finite(&p, "random scene");
    // docs/scene-format.md section 3: the camera ray.
    let dir = reference_ray(&scene.camera, w, h, x, y);
    close3("ray", p.ray, dir, 2e-6, 0.0)?;
    // The closest hit, from the f32 ray the renderer used.
    let Ok(hit) = reference_hit(
        &scene.objects,
        d(scene.camera.eye),
        d(Vec3::from(p.ray)),
        scale,
    ) else {
        return Ok(false);
    };
    let Some((object, t)) = hit else {
        prop_assert!(
            !p.hit,
            "the reference misses, the probe hits {:?}",
            p.object
        );
        close3("background", p.color, d(scene.render.background), 0.0, 0.0)?;
        return Ok(true);
    };
    prop_assert_eq!(p.object, Some(object), "closest object");
    close("t", f64::from(p.t.expect("t")), t, 1e-6 * scale, 1e-5)?;
    let s = d(scene.camera.eye) + d(Vec3::from(p.ray)) * t;
    close3("S", p.point.expect("S"), s, 1e-5 * scale, 1e-5)?;
    let Ok((ambient, lights)) = reference_lights(scene, &p, scale) else {
        return Ok(false);
    };
    let ps = d(Vec3::from(p.point.expect("S")));
    close3(
        "geometric N",
        p.geometric_normal.expect("N"),
        reference_normal(&scene.objects[object].shape, ps),
        1e-5,
        0.0,
    )?;
    close3(
        "V",
        p.view.expect("V"),
        (d(scene.camera.eye) - ps).normalize(),
        1e-5,
        0.0,
    )?;
    close3("ambient", p.ambient.expect("ambient"), ambient, 1e-6, 1e-5)?;
    let mut sum = ambient;
    let mut tol = 1e-6 + 1e-5 * ambient.max_element();
    prop_assert_eq!(p.lights.len(), lights.len(), "lights evaluated");
    for (pl, rl) in p.lights.iter().zip(&lights) {
        let what = format!("light {}", rl.index);
        prop_assert_eq!(pl.index, rl.index);
        close(
            &format!("{what} N.L"),
            f64::from(pl.n_dot_l),
            rl.n_dot_l,
            5e-5,
            0.0,
        )?;
        close(
            &format!("{what} R.V"),
            f64::from(pl.r_dot_v),
            rl.r_dot_v,
            1e-4,
            0.0,
        )?;
        if let Some(nh) = rl.n_dot_h {
            close(&format!("{what} N.H"), f64::from(pl.n_dot_h), nh, 5e-5, 0.0)?;
        }
        close(
            &format!("{what} attenuation"),
            f64::from(pl.attenuation),
            rl.attenuation,
            0.0,
            1e-4,
        )?;
        prop_assert_eq!(pl.shadowed, rl.shadowed, "{} shadowed", what);
        let dtol = rl.diffuse_tol;
        close3(
            &format!("{what} diffuse"),
            pl.diffuse,
            rl.diffuse,
            dtol,
            1e-4,
        )?;
        close3(
            &format!("{what} specular"),
            pl.specular,
            rl.specular,
            rl.specular_tol,
            1e-4,
        )?;
        sum += rl.diffuse + rl.specular;
        tol += dtol
            + 1e-4 * rl.diffuse.max_element()
            + rl.specular_tol
            + 1e-4 * rl.specular.max_element();
    }
    close3("I", p.color, sum, tol, 1e-4)?;
    Ok(true)
}

fn colour() -> impl Strategy<Value = Vec3> {
    (
        uniform32(0.0, 1.0),
        uniform32(0.0, 1.0),
        uniform32(0.0, 1.0),
    )
        .prop_map(|(r, g, b)| Vec3::new(r, g, b))
}

fn coefficient() -> impl Strategy<Value = f32> {
    prop_oneof![4 => uniform32(0.0, 1.0), 1 => Just(0.0), 1 => Just(1.0)]
}

fn material() -> impl Strategy<Value = Material> {
    (
        colour(),
        colour(),
        coefficient(),
        coefficient(),
        coefficient(),
        log_uniform(0.0, 3.0),
    )
        .prop_map(|(c, s, ka, kd, ks, n)| {
            let mut m = Material::new("m", ka, kd, ks, n as f32);
            m.color = c;
            m.specular = s;
            m
        })
}

fn point3(lo: f32, hi: f32) -> impl Strategy<Value = Vec3> {
    (lo..hi, lo..hi, lo..hi).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

fn shape() -> impl Strategy<Value = Shape> {
    prop_oneof![
        3 => (point3(-3.0, 3.0), uniform32(0.2, 1.5))
            .prop_map(|(center, radius)| Shape::Sphere { center, radius }),
        1 => (unit_dir(), log_uniform(-1.0, 1.0), uniform32(-2.0, 2.0)).prop_map(|(n, s, dd)| {
            let n = n * s as f32;
            Shape::Plane { coefficients: [n.x, n.y, n.z, dd] }
        }),
    ]
}

fn light() -> impl Strategy<Value = Light> {
    let kind = prop_oneof![
        1 => Just(LightKind::Ambient),
        2 => (unit_dir(), log_uniform(-3.0, 3.0))
            .prop_map(|(d, m)| LightKind::Directional { direction: d * m as f32 }),
        2 => (
            point3(-5.0, 5.0),
            prop::option::of((uniform32(0.1, 1.0), uniform32(0.0, 0.5), uniform32(0.0, 0.2))),
        )
            .prop_map(|(position, a)| LightKind::Point {
                position,
                attenuation: a.map(|(kc, kl, kq)| [kc, kl, kq]),
            }),
    ];
    (
        kind,
        colour(),
        uniform32(0.0, 2.0),
        prop::bool::weighted(0.9),
        prop::bool::weighted(0.8),
    )
        .prop_map(|(kind, color, intensity, enabled, casts_shadows)| {
            let mut l = Light::ambient(intensity);
            l.kind = kind;
            l.color = color;
            l.enabled = enabled;
            l.casts_shadows = casts_shadows;
            l
        })
}

fn scene() -> impl Strategy<Value = Scene> {
    let camera = (
        unit_dir(),
        uniform32(4.0, 10.0),
        point3(-1.0, 1.0),
        uniform32(20.0, 90.0),
    )
        .prop_map(|(from, dist, target, fov_y)| {
            let eye = target + from * dist;
            let up = if from.y.abs() > 0.9 { Vec3::Z } else { Vec3::Y };
            Camera {
                eye,
                target,
                up,
                fov_y,
            }
        });
    let render = (
        any::<bool>(),
        any::<bool>(),
        (any::<bool>(), any::<bool>(), any::<bool>()),
        colour(),
    )
        .prop_map(|(blinn, srgb, (a, di, sp), background)| RenderSettings {
            background,
            model: if blinn { Model::Blinn } else { Model::Phong },
            transfer: if srgb {
                Transfer::Srgb
            } else {
                Transfer::Linear
            },
            terms: Terms {
                ambient: a,
                diffuse: di,
                specular: sp,
            },
            quality: lightlab::scene::Quality::default(),
            ..RenderSettings::default()
        });
    (
        camera,
        render,
        any::<bool>(),
        prop::collection::vec(material(), 1..4),
        prop::collection::vec((shape(), any::<usize>()), 1..5),
        prop::collection::vec(light(), 1..5),
    )
        .prop_map(|(camera, render, shadows, materials, objects, lights)| {
            let count = materials.len();
            let effects = Effects {
                shadows,
                ..Effects::default()
            };
            Scene {
                camera,
                render,
                effects,
                materials,
                lights,
                objects: objects
                    .into_iter()
                    .map(|(shape, m)| Object {
                        name: None,
                        shape,
                        material: m % count,
                    })
                    .collect(),
            }
        })
}

proptest! {
    #![proptest_config(config(512))]

    /// Random scenes (1 to 4 spheres and planes, 1 to 4 lights of every
    /// kind, attenuation, shadows, Phong and Blinn, any terms), scaled as a
    /// whole by 10^U(-6, 6), four random pixels each: the probe's camera
    /// ray, hit, S, N, V, and per light N.L, R.V, N.H, attenuation, shadow,
    /// diffuse, specular and the sum agree with the f64 reference.
    #[test]
    fn the_probe_agrees_with_an_f64_reference_of_the_spec(
        scene in scene(),
        scale in prop_oneof![1 => Just(1.0), 2 => log_uniform(-6.0, 6.0)],
        pixels in prop::collection::vec((0u32..32, 0u32..24), 4),
    ) {
        let scene = scaled(&scene, scale as f32);
        for pixel in pixels {
            compare(&scene, scale, (32, 24), pixel)?;
        }
    }

    /// The shading functions on random unit vectors, and on targeted
    /// configurations (V exactly along R, V = N, L = N, exact axes), against
    /// the f64 formulas of docs/scene-format.md section 2.
    #[test]
    fn the_shading_functions_agree_with_an_f64_reference(
        n in unit_dir(),
        l in unit_dir(),
        v in unit_dir(),
        target in 0u8..4,
        blinn in any::<bool>(),
        m in material(),
        strength in colour(),
        weight in uniform32(0.0, 1.0),
    ) {
        let model = if blinn { Model::Blinn } else { Model::Phong };
        let r32 = 2.0 * n.dot(l) * n - l;
        let (l, v) = match target {
            0 => (l, v),
            1 => (l, r32.try_normalize().unwrap_or(v)), // V exactly along R
            2 => (l, n),                                // V = N
            _ => (n, v),                                // L = N
        };
        let (nd, ld, vd) = (d(n), d(l), d(v));
        let n_dot_l = nd.dot(ld);
        let r = 2.0 * n_dot_l * nd - ld;
        let r_dot_v = r.dot(vd);
        let hd = (ld + vd).try_normalize();
        let n_dot_h = hd.map_or(0.0, |h| nd.dot(h));
        let g = light_geometry(n, v, l, model, weight);
        prop_assert!(g.r.is_finite() && g.r_dot_v.is_finite() && g.n_dot_h.is_finite());
        prop_assert!((0.0..=1.0).contains(&g.factors.diffuse));
        prop_assert!((0.0..=1.0).contains(&g.factors.spec_base));
        if (ld + vd).length() <= 1e-4 || n_dot_l.abs() <= 1e-5 {
            // H (nearly) undefined, or the terminator where specular
            // switches: only the bounds above hold.
            return Ok(());
        }
        close("N.L", f64::from(g.n_dot_l), n_dot_l, 1e-6, 0.0)?;
        close("R.V", f64::from(g.r_dot_v), r_dot_v, 2e-6, 0.0)?;
        close("N.H", f64::from(g.n_dot_h), n_dot_h, 2e-6, 0.0)?;
        for (i, (a, b)) in g.r.to_array().iter().zip(r.to_array()).enumerate() {
            close(&format!("R[{i}]"), f64::from(*a), b, 2e-6, 0.0)?;
        }
        let base = match model {
            Model::Phong => r_dot_v,
            Model::Blinn => n_dot_h,
        }
        .clamp(0.0, 1.0);
        let lit = n_dot_l > 0.0;
        let c = contribution(&m, strength, g.factors, Terms::ALL);
        let w = f64::from(weight);
        let is = d(strength);
        let want_d = if lit { f64::from(m.kd) * is * d(m.color) * n_dot_l * w } else { DVec3::ZERO };
        let exponent = f64::from(m.n);
        let want_s = if lit {
            f64::from(m.ks) * is * d(m.specular) * base.powf(exponent) * w
        } else {
            DVec3::ZERO
        };
        let slope = exponent * (base + 4e-6).min(1.0).powf(exponent - 1.0);
        close3("diffuse", c.diffuse.to_array(), want_d, 2e-6, 1e-5)?;
        close3("specular", c.specular.to_array(), want_s, slope * 4e-6 + 1e-6, 1e-4)?;
    }

    /// incidence(): L, the distance and the attenuation of point and
    /// directional lights at any S, against f64.
    #[test]
    fn incidence_agrees_with_an_f64_reference(
        s in point3(-100.0, 100.0),
        to in unit_dir(),
        dist in log_uniform(-3.0, 3.0),
        att in (uniform32(0.1, 1.0), uniform32(0.0, 1.0), uniform32(0.0, 1.0)),
        n in unit_dir(),
    ) {
        let position = (d(s) + d(to) * dist).as_vec3();
        let mut light = Light::point(position, 1.0);
        light.kind = LightKind::Point { position, attenuation: Some([att.0, att.1, att.2]) };
        let inc = incidence(&light, s, n).expect("a point light");
        let to_light = d(position) - d(s);
        let dd = to_light.length();
        prop_assume!(dd > 0.0);
        for (i, (a, b)) in inc.l.to_array().iter().zip((to_light / dd).to_array()).enumerate() {
            close(&format!("L[{i}]"), f64::from(*a), b, 1e-6, 0.0)?;
        }
        close("distance", f64::from(inc.distance), dd, 0.0, 1e-6)?;
        let want = 1.0 / (f64::from(att.0) + f64::from(att.1) * dd + f64::from(att.2) * dd * dd);
        close("attenuation", f64::from(inc.attenuation), want, 0.0, 1e-5)?;
        let dir = Light::directional(-to * dist as f32, 1.0);
        let inc = incidence(&dir, s, n).expect("a directional light");
        for (i, (a, b)) in inc.l.to_array().iter().zip(d(to).to_array()).enumerate() {
            close(&format!("directional L[{i}]"), f64::from(*a), b, 1e-6, 0.0)?;
        }
    }
}
