//! The mistakes students make, rendered on purpose.
//!
//! Each [`Misconception`] is a plausible wrong version of the Phong
//! formulas. [`render`] shades a scene with one of them, so a quiz can put
//! the wrong picture next to the right one ("which bug is this?") and a
//! lecturer can switch the lens on in the app. The correct shading lives in
//! [`crate::pixel::shading`]; this module reuses its geometry and changes only the
//! one step that the mistake gets wrong.

use crate::camera::View;
use crate::color;
use crate::pixel::shading;
use crate::pixel::surface;
use crate::scene::{LightKind, Model, Scene};
use glam::Vec3;

/// A typical mistake in the lighting computation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Misconception {
    /// `kd Is Cd (N.L)` without `max(0, ...)`: negative light on the dark side.
    NoClampOfNDotL,
    /// `L = S - P`: the vector from the light to the point, not towards the light.
    LPointsTheWrongWay,
    /// `R = 2(N.L)N + L`: a sign error in the mirror formula.
    RPlusL,
    /// A highlight even where `N.L <= 0` (the light is behind the surface).
    SpecularOnUnlitSide,
    /// `ka Ia` added once per light instead of once.
    AmbientPerLight,
    /// `L = P - S` not divided by its length.
    UnnormalizedL,
}

impl Misconception {
    /// Every misconception.
    pub const ALL: [Misconception; 6] = [
        Misconception::NoClampOfNDotL,
        Misconception::LPointsTheWrongWay,
        Misconception::RPlusL,
        Misconception::SpecularOnUnlitSide,
        Misconception::AmbientPerLight,
        Misconception::UnnormalizedL,
    ];

    /// The wrong formula the lens shades with, and the right one, in the
    /// lecture's notation.
    #[must_use]
    pub fn formulas(self) -> (&'static str, &'static str) {
        match self {
            Misconception::NoClampOfNDotL => {
                ("diffuse = kd·Is·Cd·(N·L)", "diffuse = kd·Is·Cd·max(0, N·L)")
            }
            Misconception::LPointsTheWrongWay => ("L = (S − P)/|S − P|", "L = (P − S)/|P − S|"),
            Misconception::RPlusL => ("R = 2(N·L)N + L", "R = 2(N·L)N − L"),
            Misconception::SpecularOnUnlitSide => (
                "specular = ks·Is·Cs·max(0, R·V)^n, also where N·L ≤ 0",
                "specular = 0 where N·L ≤ 0",
            ),
            Misconception::AmbientPerLight => (
                "I = Σ over every light (ka·Ia·Cd + …)",
                "I = ka·Ia·Cd (once) + Σ (diffuse + specular)",
            ),
            Misconception::UnnormalizedL => ("L = P − S", "L = (P − S)/|P − S|"),
        }
    }

    /// The mistake in words.
    #[must_use]
    pub fn describe(self) -> &'static str {
        match self {
            Misconception::NoClampOfNDotL => "N·L is not clamped: max(0, N·L) is missing",
            Misconception::LPointsTheWrongWay => {
                "L points from the light to the surface (S − P instead of P − S)"
            }
            Misconception::RPlusL => "R = 2(N·L)N + L instead of 2(N·L)N − L",
            Misconception::SpecularOnUnlitSide => "specular is added even where N·L ≤ 0",
            Misconception::AmbientPerLight => "the ambient term is added once per light",
            Misconception::UnnormalizedL => "L is not normalized (P − S is used as it is)",
        }
    }
}

fn shade(scene: &Scene, sp: &surface::SurfacePoint, bug: Misconception) -> Vec3 {
    let m = scene.material_of(sp.object);
    let terms = scene.render.terms;
    let ia = shading::ambient_strength(&scene.lights);
    let amb = shading::ambient(m, ia, terms);
    let n = sp.normal;
    let v = sp.view;
    let lights: Vec<_> = scene
        .lights
        .iter()
        .filter(|l| l.enabled && !matches!(l.kind, LightKind::Ambient))
        .collect();
    // The bug sums ka Ia inside the loop over *all* lights.
    let all = scene.lights.iter().filter(|l| l.enabled).count().max(1);
    let mut sum = if bug == Misconception::AmbientPerLight {
        amb * all as f32
    } else {
        amb
    };
    for l in lights {
        let Some(inc) = shading::incidence(l, sp.point, n) else {
            continue;
        };
        let mut lv = inc.l;
        match (bug, l.kind) {
            (Misconception::LPointsTheWrongWay, _) => lv = -lv,
            (Misconception::UnnormalizedL, LightKind::Point { position, .. }) => {
                lv = position - sp.point
            }
            _ => {}
        }
        let ndl = n.dot(lv);
        let r = if bug == Misconception::RPlusL {
            2.0 * ndl * n + lv
        } else {
            2.0 * ndl * n - lv
        };
        let base = match scene.render.model {
            Model::Phong => r.dot(v),
            Model::Blinn => (lv + v).try_normalize().map_or(0.0, |h| n.dot(h)),
        };
        let diffuse_factor =
            if bug == Misconception::NoClampOfNDotL || bug == Misconception::UnnormalizedL {
                ndl
            } else {
                ndl.max(0.0)
            };
        let lit = ndl > 0.0 || bug == Misconception::SpecularOnUnlitSide;
        let spec = if lit {
            shading::specular_power(base.clamp(0.0, 1.0), m.n)
        } else {
            0.0
        };
        let is = inc.strength * inc.attenuation;
        if terms.diffuse {
            sum += is * m.color * (m.kd * diffuse_factor);
        }
        if terms.specular {
            sum += is * m.specular * (m.ks * spec);
        }
    }
    if sum.is_finite() { sum } else { Vec3::ZERO }
}

/// Renders `scene` at `width` x `height` with `bug` (RGBA8).
#[must_use]
pub fn render(scene: &Scene, width: u32, height: u32, bug: Misconception) -> Vec<u8> {
    let view = View::new(&scene.camera, width, height);
    let mut out = Vec::with_capacity((width * height * 4) as usize);
    for y in 0..view.height {
        for x in 0..view.width {
            let ray = view.ray(x, y);
            let c = match surface::surface_at(scene, view.eye, &ray) {
                Some(sp) => shade(scene, &sp, bug),
                None => scene.render.background,
            };
            let b = color::to_rgb8(c, scene.render.transfer);
            out.extend_from_slice(&[b[0], b[1], b[2], 255]);
        }
    }
    out
}
