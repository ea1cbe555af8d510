//! Shared strategies and helpers of the robustness suite.
//!
//! * Unit directions: uniform on the sphere, exact axes (`+-X`, `+-Y`,
//!   `+-Z`, where many products are exactly 0 or -0), and near-axes (an
//!   axis tilted by 10^U(-8, -2)), because exact and nearly exact zeros are
//!   where `0/0` and sign mistakes hide.
//! * Magnitudes: log-uniform 10^U(a, b), usually 10^U(-8, 8), with both signs.
//! * [`config`]: proptest settings; the number of cases can be raised with
//!   `PROPTEST_CASES`, and failures are saved next to the test's source file.

use glam::{DVec3, Vec3};
use lightlab::probe::Probe;
use lightlab::render::{Frame, Renderer};
use lightlab::scene::Scene;
use proptest::prelude::*;
use proptest::test_runner::{Config, FileFailurePersistence};

/// Proptest settings with `cases` cases (or `PROPTEST_CASES` when set), and
/// failures persisted to `<source file>.proptest-regressions`, which works
/// for modules of the single test binary (`tests/robust/x.rs` ->
/// `tests/robust/x.proptest-regressions`).
pub fn config(cases: u32) -> Config {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(cases);
    Config {
        cases,
        failure_persistence: Some(Box::new(FileFailurePersistence::WithSource(
            "proptest-regressions",
        ))),
        ..Config::default()
    }
}

/// The six axis directions.
pub const AXES: [Vec3; 6] = [
    Vec3::X,
    Vec3::NEG_X,
    Vec3::Y,
    Vec3::NEG_Y,
    Vec3::Z,
    Vec3::NEG_Z,
];

/// A uniformly distributed unit vector (z uniform in [-1, 1], longitude uniform).
pub fn uniform_dir() -> impl Strategy<Value = Vec3> {
    (uniform(-1.0, 1.0), uniform(0.0, std::f64::consts::TAU)).prop_map(|(z, phi)| {
        let s = (1.0 - z * z).max(0.0).sqrt();
        DVec3::new(s * phi.cos(), s * phi.sin(), z)
            .normalize()
            .as_vec3()
            .normalize()
    })
}

/// An exact axis direction.
pub fn axis_dir() -> impl Strategy<Value = Vec3> {
    prop::sample::select(AXES.to_vec())
}

/// An axis tilted by a tiny angle 10^U(-8, -2) towards a random direction.
pub fn near_axis_dir() -> impl Strategy<Value = Vec3> {
    (axis_dir(), uniform_dir(), uniform(-8.0, -2.0)).prop_map(|(a, b, e)| {
        let tilt = 10f64.powf(e);
        (a.as_dvec3() + b.as_dvec3() * tilt)
            .normalize()
            .as_vec3()
            .normalize()
    })
}

/// Unit directions: mostly uniform, with exact axes and near-axes mixed in.
pub fn unit_dir() -> impl Strategy<Value = Vec3> {
    prop_oneof![
        6 => uniform_dir(),
        1 => axis_dir(),
        2 => near_axis_dir(),
    ]
}

/// A uniform `f64` in `[lo, hi]`, made from a 53-bit integer. (Not
/// proptest's own float ranges: in proptest 1.x they trip a debug assertion
/// in `float_samplers.rs` on rare seeds; integers cannot.)
pub fn uniform(lo: f64, hi: f64) -> impl Strategy<Value = f64> + Clone {
    const STEPS: u64 = 1 << 53;
    (0..=STEPS).prop_map(move |i| lo + (hi - lo) * (i as f64 / STEPS as f64))
}

/// A uniform `f32` in `[lo, hi]` (see [`uniform`]).
pub fn uniform32(lo: f32, hi: f32) -> impl Strategy<Value = f32> + Clone {
    uniform(f64::from(lo), f64::from(hi)).prop_map(|x| x as f32)
}

/// A log-uniform magnitude 10^U(lo, hi).
pub fn log_uniform(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    uniform(lo, hi).prop_map(|e| 10f64.powf(e))
}

/// A log-uniform magnitude 10^U(lo, hi) with a random sign.
pub fn signed_log_uniform(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (log_uniform(lo, hi), any::<bool>()).prop_map(|(m, neg)| if neg { -m } else { m })
}

/// A point whose coordinates are each +-10^U(lo, hi) (or exactly 0).
pub fn log_point(lo: f64, hi: f64) -> impl Strategy<Value = DVec3> {
    let coord = prop_oneof![
        8 => signed_log_uniform(lo, hi),
        1 => Just(0.0),
    ];
    (coord.clone(), coord.clone(), coord).prop_map(|(x, y, z)| DVec3::new(x, y, z))
}

/// `v` moved by `k` ulps (positive: up).
pub fn ulps(v: f32, k: i32) -> f32 {
    let mut x = v;
    for _ in 0..k.unsigned_abs() {
        x = if k > 0 {
            lightlab::geometry::next_up(x)
        } else {
            -lightlab::geometry::next_up(-x)
        };
    }
    x
}

/// Two unit vectors perpendicular to `d` (and to each other), in `f64`.
pub fn basis(d: DVec3) -> (DVec3, DVec3) {
    let helper = if d.x.abs() < 0.6 { DVec3::X } else { DVec3::Y };
    let u = d.cross(helper).normalize();
    let v = d.cross(u).normalize();
    (u, v)
}

/// Renders `scene` with a one-thread renderer that keeps the linear values,
/// and asserts the frame is clean: no non-finite value was counted, every
/// linear value is finite, and every alpha byte is 255.
#[track_caller]
pub fn render_clean(scene: &Scene, width: u32, height: u32, what: &str) -> Frame {
    let mut r = Renderer::new(1);
    r.keep_linear = true;
    let frame = r.render(scene, width, height).clone();
    assert_frame_clean(&frame, what);
    frame
}

/// Asserts that a frame kept its linear values and that all are finite.
#[track_caller]
pub fn assert_frame_clean(frame: &Frame, what: &str) {
    assert_eq!(
        frame.stats.non_finite, 0,
        "{what}: non-finite values counted"
    );
    let n = (frame.width * frame.height) as usize;
    assert_eq!(frame.rgba.len(), n * 4, "{what}: RGBA size");
    assert!(
        frame.rgba.chunks_exact(4).all(|p| p[3] == 255),
        "{what}: alpha"
    );
    assert_eq!(frame.linear.len(), n, "{what}: linear values kept");
    if let Some((i, v)) = frame
        .linear
        .iter()
        .enumerate()
        .find(|(_, v)| !v.is_finite())
    {
        panic!(
            "{what}: pixel ({}, {}) has the linear value {v}",
            i as u32 % frame.width,
            i as u32 / frame.width
        );
    }
}

/// Every number a probe reports is finite (`None` fields are fine).
#[track_caller]
pub fn assert_probe_finite(p: &Probe, what: &str) {
    let mut all: Vec<f32> = Vec::new();
    all.extend(p.ray);
    all.extend(p.color);
    all.extend(p.ambient_light);
    for v in [
        p.point,
        p.normal,
        p.geometric_normal,
        p.view,
        p.ambient,
        p.material_color,
        p.material_specular,
    ]
    .into_iter()
    .flatten()
    {
        all.extend(v);
    }
    all.extend(p.t);
    for l in &p.lights {
        all.extend(l.strength);
        all.extend(l.l);
        all.extend(l.r);
        all.extend(l.h.into_iter().flatten());
        all.extend([
            l.n_dot_l,
            l.r_dot_v,
            l.n_dot_h,
            l.cos_theta,
            l.cos_phi,
            l.cos_phi_n,
            l.attenuation,
        ]);
        all.extend(l.distance);
        all.extend(l.diffuse);
        all.extend(l.specular);
    }
    assert!(
        all.iter().all(|v| v.is_finite()),
        "{what}: a probe value is not finite:\n{p:#?}"
    );
}

/// Every number of `probe` (walked through its serialized form, where a
/// non-finite `f32` stays a float rather than becoming JSON's `null`) is
/// finite, and its text shows no `NaN` or `inf`: a student never reads
/// one. Returns what is wrong.
pub fn probe_problems(probe: &Probe) -> Option<String> {
    fn walk(v: &toml::Value, path: &str, bad: &mut Vec<String>) {
        match v {
            toml::Value::Float(f) if !f.is_finite() => bad.push(format!("{path} = {f}")),
            toml::Value::Array(a) => {
                for (i, x) in a.iter().enumerate() {
                    walk(x, &format!("{path}[{i}]"), bad);
                }
            }
            toml::Value::Table(t) => {
                for (k, x) in t {
                    walk(x, &format!("{path}.{k}"), bad);
                }
            }
            _ => {}
        }
    }
    let value = match toml::Value::try_from(probe) {
        Ok(v) => v,
        Err(e) => return Some(format!("the probe does not serialize: {e}")),
    };
    let mut bad = Vec::new();
    walk(&value, "probe", &mut bad);
    let text = probe.explain();
    for word in text.split(|c: char| !c.is_ascii_alphanumeric()) {
        if word.eq_ignore_ascii_case("nan") || word.eq_ignore_ascii_case("inf") {
            bad.push(format!("the text shows {word}:\n{text}"));
            break;
        }
    }
    (!bad.is_empty()).then(|| bad.join("\n"))
}
