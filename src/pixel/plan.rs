//! The plan: which passes, terms and lights a frame needs at all.
//!
//! "Simulate only the effects a scene calls for" is decided here, once per
//! frame, from the scene alone. A pass or term that is not in the plan is
//! not made cheap; it is not run. Each decision carries a reason in words,
//! so the CLI's `--stats` and the app can tell a student *why* something
//! was skipped ("no specular: every material has ks = 0").

use crate::scene::{LightKind, Model, Scene, Terms};
use serde::Serialize;

/// One light the lighting pass evaluates.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PlannedLight {
    /// Index in `scene.lights` (file order, ambient lights included).
    pub index: usize,
    /// The light's geometry (direction or position, attenuation).
    #[serde(skip)]
    pub kind: LightKind,
    /// Whether shadow rays are cast for this light.
    pub shadows: bool,
    /// Whether the attenuation factor is computed for this light.
    pub attenuation: bool,
}

/// A decision of the plan, for reporting.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Decision {
    /// What was decided about ("specular", "shadows", "light 2").
    pub what: String,
    /// Whether it runs.
    pub runs: bool,
    /// Why, in words a student understands.
    pub why: String,
}

/// Everything a frame will compute.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Plan {
    /// The terms actually evaluated (the scene's terms, minus those no
    /// material or light can produce).
    pub terms: Terms,
    /// Phong or Blinn-Phong.
    pub model: Model,
    /// The lights the lighting pass evaluates, in file order.
    pub lights: Vec<PlannedLight>,
    /// Whether any shadow ray is cast.
    pub shadows: bool,
    /// Whether the secondary pass (mirror reflection, refraction) runs: only
    /// with `max_depth > 0` and a material with `kr > 0` or `kt > 0`.
    pub secondary: bool,
    /// Whether some mesh is Gouraud-shaded (its pixels blend the colours
    /// lit at the triangle's corners).
    pub gouraud: bool,
    /// Every decision with its reason.
    pub decisions: Vec<Decision>,
}

impl Plan {
    /// Decides what a frame of `scene` computes.
    #[must_use]
    pub fn for_scene(scene: &Scene) -> Self {
        let mut decisions = Vec::new();
        let mut decide = |what: &str, runs: bool, why: String| {
            decisions.push(Decision {
                what: what.to_string(),
                runs,
                why,
            });
            runs
        };
        let used: Vec<&crate::scene::Material> = (0..scene.objects.len())
            .map(|i| scene.material_of(i))
            .collect();
        let want = scene.render.terms;
        let ia = crate::pixel::shading::ambient_strength(&scene.lights);

        let ambient = if !want.ambient {
            decide(
                "ambient",
                false,
                "the ambient term is switched off ([render] terms)".into(),
            )
        } else if used.iter().all(|m| m.ka == 0.0) {
            decide("ambient", false, "every material has ka = 0".into())
        } else if ia == glam::Vec3::ZERO {
            decide(
                "ambient",
                false,
                "there is no ambient light (Ia = 0)".into(),
            )
        } else {
            decide(
                "ambient",
                true,
                format!("Ia = ({:.3}, {:.3}, {:.3})", ia.x, ia.y, ia.z),
            )
        };
        let diffuse = if !want.diffuse {
            decide(
                "diffuse",
                false,
                "the diffuse term is switched off ([render] terms)".into(),
            )
        } else if used.iter().all(|m| m.kd == 0.0) {
            decide("diffuse", false, "every material has kd = 0".into())
        } else {
            decide("diffuse", true, "some material has kd > 0".into())
        };
        let specular = if !want.specular {
            decide(
                "specular",
                false,
                "the specular term is switched off ([render] terms)".into(),
            )
        } else if used.iter().all(|m| m.ks == 0.0) {
            decide("specular", false, "every material has ks = 0".into())
        } else {
            decide("specular", true, "some material has ks > 0".into())
        };

        let mut lights = Vec::new();
        for (index, l) in scene.lights.iter().enumerate() {
            if matches!(l.kind, LightKind::Ambient) {
                continue;
            }
            let what = format!("light {index} ({})", l.kind.name());
            let runs = if !l.enabled {
                decide(&what, false, "switched off".into())
            } else if !(diffuse || specular) {
                decide(
                    &what,
                    false,
                    "neither diffuse nor specular is evaluated".into(),
                )
            } else if crate::pixel::shading::strength(l) == glam::Vec3::ZERO {
                decide(&what, false, "its colour * intensity is 0".into())
            } else {
                decide(&what, true, "lights the scene".into())
            };
            if runs {
                let attenuation = matches!(
                    l.kind,
                    LightKind::Point {
                        attenuation: Some(_),
                        ..
                    }
                );
                lights.push(PlannedLight {
                    index,
                    kind: l.kind,
                    shadows: scene.effects.shadows && l.casts_shadows,
                    attenuation,
                });
            }
        }
        let shadows = lights.iter().any(|l| l.shadows);
        if !scene.effects.shadows {
            decide("shadows", false, "[effects] shadows is off".into());
        } else if lights.is_empty() {
            decide("shadows", false, "no light that could cast a shadow".into());
        } else if !shadows {
            decide("shadows", false, "every light has shadows = false".into());
        } else {
            decide("shadows", true, "[effects] shadows = true".into());
        }
        let attenuation = lights.iter().any(|l| l.attenuation);
        decide(
            "attenuation",
            attenuation,
            if attenuation {
                "a point light has attenuation".into()
            } else {
                "no point light has attenuation".into()
            },
        );
        let depth = scene.effects.max_depth;
        let mirror = used.iter().any(|m| m.kr > 0.0);
        let glass = used.iter().any(|m| m.kt > 0.0);
        for (what, any, key) in [("reflection", mirror, "kr"), ("refraction", glass, "kt")] {
            if depth == 0 {
                decide(what, false, "[effects] max_depth = 0".into());
            } else if !any {
                decide(what, false, format!("no material has {key} > 0"));
            } else {
                decide(
                    what,
                    true,
                    format!("a material has {key} > 0, max_depth = {depth}"),
                );
            }
        }
        let secondary = depth > 0 && (mirror || glass);
        let meshes = scene.objects.iter().any(|o| {
            matches!(
                o.shape,
                crate::scene::Shape::Mesh(_) | crate::scene::Shape::Parametric(_)
            )
        });
        let gouraud = scene.has_gouraud();
        decide(
            "gouraud",
            gouraud,
            if gouraud {
                "[render] shading = \"gouraud\": mesh pixels blend the colours lit at their triangle's corners".into()
            } else if meshes {
                format!("[render] shading = \"{}\"", scene.render.shading.name())
            } else {
                "no mesh or parametric surface in the scene".into()
            },
        );
        Plan {
            secondary,
            gouraud,
            terms: Terms {
                ambient,
                diffuse,
                specular,
            },
            model: scene.render.model,
            lights,
            shadows,
            decisions,
        }
    }

    /// True when the lighting pass has any work.
    #[must_use]
    pub fn has_lighting(&self) -> bool {
        !self.lights.is_empty()
    }

    /// The decision about `what`, if any.
    #[must_use]
    pub fn decision(&self, what: &str) -> Option<&Decision> {
        self.decisions.iter().find(|d| d.what == what)
    }
}
