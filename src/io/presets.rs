//! The built-in scenes and lessons, compiled into the binary, so the app
//! and the lessons work without the repository next to them.

/// The built-in default scene (also `assets/scenes/default.toml`): what the
/// app opens first and what `lightlab bench` measures without a scene.
pub const DEFAULT_SCENE: &str = include_str!("../../assets/scenes/default.toml");

/// The built-in scenes: (name, file stem in `assets/scenes/`, TOML text).
pub const SCENES: &[(&str, &str, &str)] = &[
    ("default", "default", DEFAULT_SCENE),
    (
        "ambient only",
        "ambient-only",
        include_str!("../../assets/scenes/ambient-only.toml"),
    ),
    (
        "directional only",
        "directional-only",
        include_str!("../../assets/scenes/directional-only.toml"),
    ),
    (
        "point only",
        "point-only",
        include_str!("../../assets/scenes/point-only.toml"),
    ),
    (
        "matte",
        "matte",
        include_str!("../../assets/scenes/matte.toml"),
    ),
    (
        "plastic",
        "plastic",
        include_str!("../../assets/scenes/plastic.toml"),
    ),
    (
        "shiny",
        "shiny",
        include_str!("../../assets/scenes/shiny.toml"),
    ),
    (
        "two lights",
        "two-lights",
        include_str!("../../assets/scenes/two-lights.toml"),
    ),
    (
        "shadows",
        "shadows",
        include_str!("../../assets/scenes/shadows.toml"),
    ),
    (
        "mirror sphere",
        "mirror",
        include_str!("../../assets/scenes/mirror.toml"),
    ),
    (
        "glass sphere",
        "glass",
        include_str!("../../assets/scenes/glass.toml"),
    ),
    (
        "attenuation",
        "attenuation",
        include_str!("../../assets/scenes/attenuation.toml"),
    ),
    (
        "all effects",
        "all-effects",
        include_str!("../../assets/scenes/all-effects.toml"),
    ),
    (
        "mesh sphere, coarse",
        "mesh-coarse",
        include_str!("../../assets/scenes/mesh-coarse.toml"),
    ),
    (
        "mesh sphere, fine",
        "mesh-fine",
        include_str!("../../assets/scenes/mesh-fine.toml"),
    ),
    (
        "implicit surfaces",
        "implicit",
        include_str!("../../assets/scenes/implicit.toml"),
    ),
    (
        "parametric surfaces",
        "parametric",
        include_str!("../../assets/scenes/parametric.toml"),
    ),
    (
        "all surfaces",
        "surfaces",
        include_str!("../../assets/scenes/surfaces.toml"),
    ),
];

/// The built-in lessons: (file stem in `lessons/`, TOML text), in teaching order.
pub const LESSONS: &[(&str, &str)] = &[
    (
        "01-illumination-model",
        include_str!("../../lessons/01-illumination-model.toml"),
    ),
    (
        "02-ambient-light",
        include_str!("../../lessons/02-ambient-light.toml"),
    ),
    (
        "03-directional-light",
        include_str!("../../lessons/03-directional-light.toml"),
    ),
    (
        "04-point-light",
        include_str!("../../lessons/04-point-light.toml"),
    ),
    (
        "05-ambient-reflection",
        include_str!("../../lessons/05-ambient-reflection.toml"),
    ),
    (
        "06-diffuse-reflection",
        include_str!("../../lessons/06-diffuse-reflection.toml"),
    ),
    (
        "07-specular-reflection",
        include_str!("../../lessons/07-specular-reflection.toml"),
    ),
    (
        "08-phong-sum",
        include_str!("../../lessons/08-phong-sum.toml"),
    ),
    (
        "09-vectors-at-a-point",
        include_str!("../../lessons/09-vectors-at-a-point.toml"),
    ),
    ("10-normals", include_str!("../../lessons/10-normals.toml")),
    (
        "11-phong-vs-blinn",
        include_str!("../../lessons/11-phong-vs-blinn.toml"),
    ),
    (
        "12-shadows-reflection-refraction",
        include_str!("../../lessons/12-shadows-reflection-refraction.toml"),
    ),
    (
        "13-accuracy-costs-time",
        include_str!("../../lessons/13-accuracy-costs-time.toml"),
    ),
];

/// The TOML text of the built-in scene with file stem or display name `name`.
#[must_use]
pub fn scene_text(name: &str) -> Option<&'static str> {
    SCENES
        .iter()
        .find(|(display, stem, _)| *stem == name || *display == name)
        .map(|(_, _, text)| *text)
}
