//! The control panels: model switches, material, lights.
//!
//! Every control has a unique label, so a screen reader can name it and a
//! test can find it ("ks", "Light 2 intensity").

use super::{Gate, Mode};
use crate::lesson::misconception::Misconception;
use crate::probe::Probe;
use crate::render::Stats;
use crate::scene::{Light, LightKind, Material, Model, Scene, Transfer};
use egui::Ui;
use glam::Vec3;

/// What the control panels work on: the scene they change (A's, or B's
/// of the compare view: the panels do not know which) and the few
/// choices of the inspector they also set; the rest is read only. The app
/// builds one for a frame of the panels and takes the choices back
/// afterwards, so the panels edit exactly the part they are given.
pub struct Edit<'a> {
    /// The scene the controls change.
    pub scene: &'a mut Scene,
    /// The material the Material panel shows.
    pub material: usize,
    /// The misconception lens.
    pub lens: Option<Misconception>,
    /// The light the diagrams and the lobe plot follow.
    pub diagram_light: usize,
    /// Whether the normal field is drawn.
    pub normal_field: bool,
    /// A message for the status line, when a control refused something.
    pub notice: Option<String>,
    /// What the lesson step shows, highlights and locks.
    pub gate: &'a Gate,
    /// The app's mode.
    pub mode: Mode,
    /// What the last frame computed.
    pub stats: Option<&'a Stats>,
    /// The numbers at S.
    pub probe: Option<&'a Probe>,
    /// True while an answer is pending (S's numbers would give it away).
    pub hidden: bool,
}

/// Shows `add` when the step shows `name` (or its `group`), disabled when
/// locked, framed when highlighted.
fn gated(ui: &mut Ui, g: &Gate, group: &str, name: &str, add: impl FnOnce(&mut Ui)) {
    let shows = g.show.is_empty() || g.shows(group) || g.shows(name);
    if !shows {
        return;
    }
    let locked = g.locks(group) || g.locks(name);
    let frame = if g.highlights(name) || g.highlights(group) {
        egui::Frame::new()
            .stroke(egui::Stroke::new(
                2.0,
                egui::Color32::from_rgb(240, 228, 66),
            ))
            .inner_margin(4.0)
            .corner_radius(4.0)
    } else {
        egui::Frame::NONE
    };
    frame.show(ui, |ui| {
        ui.add_enabled_ui(!locked, add);
    });
}

/// All control panels, top to bottom, as far as the lesson step shows them.
pub fn controls(app: &mut Edit<'_>, ui: &mut Ui) {
    let g = app.gate.clone();
    let any = |names: &[&str]| g.show.is_empty() || names.iter().any(|n| g.shows(n));
    if any(&["model", "terms", "transfer", "effects", "quality"]) {
        egui::CollapsingHeader::new("Model")
            .default_open(true)
            .show(ui, |ui| model_panel(app, ui, &g));
    }
    if any(&["material", "ka", "kd", "ks", "n", "colors"]) {
        egui::CollapsingHeader::new("Material")
            .default_open(true)
            .show(ui, |ui| material_panel(app, ui, &g));
    }
    let has_surfaces = app.scene.objects.iter().any(|o| {
        !matches!(
            o.shape,
            crate::scene::Shape::Sphere { .. } | crate::scene::Shape::Plane { .. }
        )
    });
    if any(&["shading", "normals", "tessellation"]) {
        egui::CollapsingHeader::new("Surfaces and normals")
            .default_open(has_surfaces)
            .show(ui, |ui| surfaces_panel(app, ui, &g));
    }
    if any(&["lights"]) {
        egui::CollapsingHeader::new("Lights")
            .default_open(true)
            .show(ui, |ui| {
                gated(ui, &g, "lights", "lights", |ui| lights_panel(app, ui))
            });
    }
    if app.mode == Mode::Explore {
        egui::CollapsingHeader::new("Misconception lens")
            .default_open(false)
            .show(ui, |ui| lens_panel(app, ui));
    }
    egui::CollapsingHeader::new("What this frame computed")
        .default_open(false)
        .show(ui, |ui| frame_panel(app, ui));
}

/// Render with a typical student mistake, to show what it looks like.
pub fn lens_panel(app: &mut Edit<'_>, ui: &mut Ui) {
    ui.label("Shade with a typical mistake (for discussion):");
    ui.radio_value(&mut app.lens, None, "none: the correct Phong model");
    for bug in Misconception::ALL {
        ui.radio_value(&mut app.lens, Some(bug), bug.describe());
    }
}

/// Terms, Phong vs Blinn-Phong, linear vs sRGB, effects.
pub fn model_panel(app: &mut Edit<'_>, ui: &mut Ui, g: &Gate) {
    let r = &mut app.scene.render;
    gated(ui, g, "terms", "terms", |ui| {
        ui.horizontal_wrapped(|ui| {
            ui.label("Terms:");
            ui.checkbox(&mut r.terms.ambient, "ambient");
            ui.checkbox(&mut r.terms.diffuse, "diffuse");
            ui.checkbox(&mut r.terms.specular, "specular");
        });
    });
    gated(ui, g, "model", "model", |ui| {
        ui.horizontal_wrapped(|ui| {
            ui.label("Specular:");
            ui.radio_value(&mut r.model, Model::Phong, "Phong (R.V)^n");
            ui.radio_value(&mut r.model, Model::Blinn, "Blinn (N.H)^n");
        });
    });
    gated(ui, g, "transfer", "transfer", |ui| {
        ui.horizontal_wrapped(|ui| {
            ui.label("Display:");
            ui.radio_value(&mut r.transfer, Transfer::Linear, "linear")
                .on_hover_text(
                    "byte = round(255 * clamp(I, 0, 1)): the screen shows the computed number",
                );
            ui.radio_value(&mut r.transfer, Transfer::Srgb, "sRGB")
                .on_hover_text("sRGB encoding: looks right on a monitor");
        });
    });
    let fx = &mut app.scene.effects;
    gated(ui, g, "effects", "effects", |ui| {
        ui.horizontal_wrapped(|ui| {
            ui.label("Effects:");
            ui.checkbox(&mut fx.shadows, "shadows");
            ui.checkbox(&mut fx.fresnel, "Fresnel")
                .on_hover_text("Schlick: glass reflects more at grazing angles");
        });
        ui.add(egui::Slider::new(&mut fx.max_depth, 0..=8).text("max depth"))
            .on_hover_text("bounces of mirror and refraction rays; 0 switches them off");
    });
    let q = &mut app.scene.render.quality;
    gated(ui, g, "quality", "quality", |ui| {
        ui.horizontal_wrapped(|ui| {
            ui.label("Samples per pixel:");
            for n in [1u32, 4, 16, 64] {
                ui.radio_value(&mut q.samples, n, format!("{n} spp"))
                    .on_hover_text("more rays per pixel: smooth edges, more time");
            }
        });
        ui.horizontal_wrapped(|ui| {
            ui.label("Arithmetic:");
            ui.radio_value(&mut q.arithmetic, crate::scene::Arithmetic::F32, "f32");
            ui.radio_value(
                &mut q.arithmetic,
                crate::scene::Arithmetic::F64,
                "f64 reference",
            );
        });
        ui.horizontal_wrapped(|ui| {
            ui.checkbox(&mut q.fast_power, "fast power")
                .on_hover_text("cos^n by exp2(n log2 x) polynomials instead of powf");
            ui.checkbox(&mut q.srgb_table, "sRGB table")
                .on_hover_text("sRGB encoding by a 4096-entry table instead of the exact curve");
        });
    });
}

/// What the last frame computed: every pass with its time, greyed out when
/// the scene does not call for it, with the reason.
pub fn frame_panel(app: &Edit<'_>, ui: &mut Ui) {
    let Some(stats) = app.stats else {
        ui.label("nothing rendered yet");
        return;
    };
    egui::Grid::new("passes").striped(true).show(ui, |ui| {
        for p in &stats.passes {
            let text = egui::RichText::new(&p.name);
            if p.ran {
                ui.label(text.strong());
                ui.label(format!("{:.2} ms", p.ms));
            } else {
                ui.label(text.weak());
                ui.label(egui::RichText::new("—").weak());
            }
            ui.label(egui::RichText::new(&p.why).weak());
            ui.end_row();
        }
    });
    ui.label(format!(
        "rays: {} primary, {} shadow, {} reflection, {} refraction",
        stats.rays.primary, stats.rays.shadow, stats.rays.reflection, stats.rays.refraction
    ));
    if stats.rays.budget_cut > 0 {
        ui.label(format!(
            "{} pixels reached the ray budget ({} rays behind one pixel): their mirror and glass trees were cut short",
            stats.rays.budget_cut,
            crate::pixel::trace::PIXEL_RAY_BUDGET
        ));
    }
    ui.label(format!(
        "terms evaluated: {} ambient, {} diffuse, {} specular",
        stats.terms.ambient, stats.terms.diffuse, stats.terms.specular
    ));
    ui.separator();
    for d in &stats.plan {
        let text = format!("{}: {}", d.what, d.why);
        if d.runs {
            ui.label(text);
        } else {
            ui.label(egui::RichText::new(format!("not computed — {text}")).weak());
        }
    }
}

/// Material presets: (name, kd, ks, n, specular colour = white or Cd).
const MATERIAL_PRESETS: &[(&str, f32, f32, f32, bool)] = &[
    ("matte", 0.9, 0.0, 1.0, false),
    ("plastic", 0.6, 0.4, 40.0, false),
    ("shiny", 0.3, 0.7, 400.0, false),
    ("metal-like", 0.2, 0.8, 120.0, true),
];

/// Sliders for ka, kd, ks, n, colour pickers for Cd and Cs, presets.
pub fn material_panel(app: &mut Edit<'_>, ui: &mut Ui, g: &Gate) {
    if app.scene.materials.is_empty() {
        ui.label("This scene has no materials.");
        return;
    }
    app.material = app.material.min(app.scene.materials.len() - 1);
    if app.scene.materials.len() > 1 {
        let names: Vec<String> = app.scene.materials.iter().map(|m| m.name.clone()).collect();
        egui::ComboBox::from_label("Material to edit")
            .width((ui.available_width() - 120.0).max(80.0))
            .truncate()
            .selected_text(names[app.material].clone())
            .show_ui(ui, |ui| {
                for (i, n) in names.iter().enumerate() {
                    ui.selectable_value(&mut app.material, i, n);
                }
            });
    }
    let m: &mut Material = &mut app.scene.materials[app.material];
    gated(ui, g, "material", "ka", |ui| {
        ui.add(egui::Slider::new(&mut m.ka, 0.0..=1.0).text("ka"))
            .on_hover_text("ambient reflection: ka Ia Cd");
    });
    gated(ui, g, "material", "kd", |ui| {
        ui.add(egui::Slider::new(&mut m.kd, 0.0..=1.0).text("kd"))
            .on_hover_text("diffuse reflection: kd Is Cd cos(theta)");
    });
    gated(ui, g, "material", "ks", |ui| {
        ui.add(egui::Slider::new(&mut m.ks, 0.0..=1.0).text("ks"))
            .on_hover_text("specular reflection: ks Is Cs cos^n(phi)");
    });
    gated(ui, g, "material", "n", |ui| {
        ui.add(
            egui::Slider::new(&mut m.n, 1.0..=1000.0)
                .logarithmic(true)
                .text("n"),
        )
        .on_hover_text("specular exponent: larger n, smaller and sharper highlight");
    });
    if g.show.is_empty() || g.shows("n") || g.shows("material") {
        let n = app.scene.materials[app.material].n;
        let model = app.scene.render.model;
        // (Not while a prediction or a quiz answer waits: S's phi and
        // cos^n phi would give it away.)
        let hidden = app.hidden;
        let phi = app.probe.filter(|_| !hidden).and_then(|p| {
            let l = p
                .lights
                .get(app.diagram_light.min(p.lights.len().saturating_sub(1)))?;
            Some(l.phi_degrees(model))
        });
        lobe_plot(ui, n, model, phi);
    }
    let m: &mut Material = &mut app.scene.materials[app.material];
    gated(ui, g, "material", "colors", |ui| {
        linear_color_edit(ui, "Cd", "diffuse colour Cd", &mut m.color, 1.0);
        linear_color_edit(ui, "Cs", "specular colour Cs", &mut m.specular, 1.0);
    });
    if !(g.show.is_empty() || g.shows("material")) {
        return;
    }
    ui.add(egui::Slider::new(&mut m.kr, 0.0..=1.0).text("kr"))
        .on_hover_text("mirror reflection (needs max depth > 0)");
    ui.add(egui::Slider::new(&mut m.kt, 0.0..=1.0).text("kt"))
        .on_hover_text("transmission / refraction (needs max depth > 0)");
    ui.add(egui::Slider::new(&mut m.ior, 1.0..=2.5).text("ior"))
        .on_hover_text("index of refraction: air 1.0, water 1.33, glass 1.5");
    ui.horizontal_wrapped(|ui| {
        ui.label("Presets:");
        for &(name, kd, ks, n, metal) in MATERIAL_PRESETS {
            if ui.button(name).clicked() {
                m.kd = kd;
                m.ks = ks;
                m.n = n;
                m.specular = if metal { m.color } else { Vec3::ONE };
            }
        }
    });
}

/// The specular lobe: cos^n(phi) against phi from 0 to 90 degrees for the
/// material's n (the Phong curve), with Blinn-Phong's (N·H)^n drawn against
/// the same phi (for a viewer in the plane of incidence the angle between N
/// and H is phi/2, so its lobe is wider); the current model's curve is
/// solid, the other dashed, and the current phi at S is marked. "The
/// bigger the n, the faster the highlight falls off", seen.
pub fn lobe_plot(ui: &mut Ui, n: f32, model: Model, phi_at_s: Option<f32>) {
    use egui::{Color32, Pos2, Stroke};
    let size = egui::vec2(ui.available_width().min(300.0), 110.0);
    let (resp, painter) = ui.allocate_painter(size, egui::Sense::hover());
    let r = resp.rect.shrink2(egui::vec2(28.0, 14.0));
    painter.rect_filled(resp.rect, 4.0, Color32::from_gray(26));
    let to = |phi: f32, y: f32| {
        Pos2::new(
            r.left() + phi / 90.0 * r.width(),
            r.bottom() - y * r.height(),
        )
    };
    painter.line_segment(
        [to(0.0, 0.0), to(90.0, 0.0)],
        Stroke::new(1.0, Color32::GRAY),
    );
    painter.line_segment(
        [to(0.0, 0.0), to(0.0, 1.0)],
        Stroke::new(1.0, Color32::GRAY),
    );
    let curve = |f: &dyn Fn(f32) -> f32| -> Vec<Pos2> {
        (0..=90)
            .map(|d| {
                let phi = d as f32;
                let y = f(phi.to_radians()).clamp(0.0, 1.0);
                to(phi, if y.is_finite() { y } else { 0.0 })
            })
            .collect()
    };
    let phong = curve(&|p| p.cos().max(0.0).powf(n));
    let blinn = curve(&|p| (p * 0.5).cos().max(0.0).powf(n));
    let green = Color32::from_rgb(0, 158, 115);
    let pink = Color32::from_rgb(204, 121, 167);
    let (solid, dashed, sc, dc) = if model == Model::Blinn {
        (blinn, phong, pink, green)
    } else {
        (phong, blinn, green, pink)
    };
    painter.extend(egui::Shape::dashed_line(
        &dashed,
        Stroke::new(1.5, dc),
        5.0,
        4.0,
    ));
    painter.add(egui::Shape::line(solid, Stroke::new(2.5, sc)));
    let font = egui::FontId::proportional(11.0);
    painter.text(
        r.left_top() + egui::vec2(4.0, -12.0),
        egui::Align2::LEFT_TOP,
        if model == Model::Blinn {
            format!("n = {n:.0}: Blinn (N·H)^n solid, Phong cos^n φ dashed")
        } else {
            format!("n = {n:.0}: Phong cos^n φ solid, Blinn (N·H)^n dashed")
        },
        font.clone(),
        Color32::LIGHT_GRAY,
    );
    painter.text(
        to(90.0, 0.0) + egui::vec2(0.0, 2.0),
        egui::Align2::RIGHT_TOP,
        "φ = 90°",
        font.clone(),
        Color32::GRAY,
    );
    painter.text(
        to(0.0, 1.0) + egui::vec2(-4.0, 0.0),
        egui::Align2::RIGHT_CENTER,
        "1",
        font.clone(),
        Color32::GRAY,
    );
    if let Some(phi) = phi_at_s.filter(|p| p.is_finite()) {
        let x = phi.clamp(0.0, 90.0);
        // (With Blinn, `phi_at_s` is the angle between N and H, drawn at
        // twice that on the phi axis.)
        let y = x.to_radians().cos().max(0.0).powf(n);
        let at = to(
            if model == Model::Blinn {
                (2.0 * x).min(90.0)
            } else {
                x
            },
            y.clamp(0.0, 1.0),
        );
        painter.circle_filled(at, 4.0, Color32::WHITE);
        // Above the point, unless that would run into the title: then
        // below it; and to its left near the right end of the axis.
        let below = at.y - 18.0 < r.top();
        let left = at.x > r.center().x;
        let (dx, align_x) = if left {
            (-6.0, egui::Align::Max)
        } else {
            (6.0, egui::Align::Min)
        };
        let (dy, align_y) = if below {
            (6.0, egui::Align::Min)
        } else {
            (-6.0, egui::Align::Max)
        };
        painter.text(
            at + egui::vec2(dx, dy),
            egui::Align2([align_x, align_y]),
            format!(
                "S: φ = {:.0}°, {:.3}",
                if model == Model::Blinn { 2.0 * x } else { x },
                y
            ),
            font,
            Color32::WHITE,
        );
    }
}

/// Where a new point light goes: in front of the camera, up and to the
/// left of the centre of the picture, so that its bulb is seen (and can be
/// dragged) at once.
#[must_use]
pub fn in_view(camera: &crate::scene::Camera) -> Vec3 {
    let view = crate::camera::View::new(camera, 4, 3);
    let dist = (camera.target - camera.eye).length();
    let depth = dist * 0.7;
    let p = view.eye + view.forward * depth + view.up * (depth * view.half_h * 0.55)
        - view.right * (depth * view.half_w * 0.4);
    if p.is_finite() {
        p
    } else {
        camera.target + Vec3::Y
    }
}

/// Spherical angles of a light's direction of travel: azimuth around +y
/// from +z towards +x, and elevation of the *incoming* light above the
/// horizon, both in degrees (the light comes from `-direction`).
#[must_use]
pub fn angles_of(direction: Vec3) -> (f32, f32) {
    let l = (-direction).try_normalize().unwrap_or(Vec3::Y);
    let azimuth = l.x.atan2(l.z).to_degrees();
    let elevation = l.y.clamp(-1.0, 1.0).asin().to_degrees();
    (azimuth, elevation)
}

/// The direction of travel for light coming from azimuth/elevation (degrees).
#[must_use]
pub fn direction_from(azimuth: f32, elevation: f32) -> Vec3 {
    let (a, e) = (azimuth.to_radians(), elevation.to_radians());
    -Vec3::new(e.cos() * a.sin(), e.sin(), e.cos() * a.cos())
}

/// The list of lights with their parameters; add and remove.
pub fn lights_panel(app: &mut Edit<'_>, ui: &mut Ui) {
    ui.horizontal_wrapped(|ui| {
        if ui.button("+ ambient").clicked() {
            app.scene.lights.push(Light::ambient(0.2));
        }
        if ui.button("+ directional").clicked() {
            app.scene
                .lights
                .push(Light::directional(Vec3::new(1.0, -1.0, -1.0), 0.5));
        }
        if ui.button("+ point").clicked() {
            let at = in_view(&app.scene.camera);
            app.scene.lights.push(Light::point(at, 0.6));
        }
    });
    let mut remove = None;
    for (i, light) in app.scene.lights.iter_mut().enumerate() {
        let title = match &light.name {
            Some(n) => format!("Light {i}: {} ({n})", light.kind.name()),
            None => format!("Light {i}: {}", light.kind.name()),
        };
        egui::CollapsingHeader::new(title)
            .id_salt(("light", i))
            .default_open(true)
            .show(ui, |ui| {
                ui.horizontal_wrapped(|ui| {
                    ui.checkbox(&mut light.enabled, format!("Light {i} on"));
                    if ui.button(format!("Remove light {i}")).clicked() {
                        remove = Some(i);
                    }
                });
                linear_color_edit(
                    ui,
                    &format!("Light {i} colour"),
                    &format!("Light {i} colour"),
                    &mut light.color,
                    1.0,
                );
                ui.add(
                    egui::Slider::new(&mut light.intensity, 0.0..=2.0)
                        .text(format!("Light {i} intensity")),
                );
                match &mut light.kind {
                    LightKind::Ambient => {}
                    LightKind::Directional { direction } => {
                        // The angles the slider set last, while the direction
                        // is still the one they made: recomputing them from the
                        // direction would jump from -180 to +180, and lose the
                        // azimuth altogether straight overhead.
                        let id = ui.make_persistent_id(("azimuth-elevation", i));
                        let kept: Option<(f32, f32, [f32; 3])> = ui.data(|d| d.get_temp(id));
                        let (mut az, mut el) = match kept {
                            Some((a, e, d)) if d == direction.to_array() => (a, e),
                            _ => angles_of(*direction),
                        };
                        let a = ui.add(
                            egui::Slider::new(&mut az, -180.0..=180.0)
                                .text(format!("Light {i} azimuth °")),
                        );
                        let e = ui.add(
                            egui::Slider::new(&mut el, -90.0..=90.0)
                                .text(format!("Light {i} elevation °")),
                        );
                        if a.changed() || e.changed() {
                            *direction = direction_from(az, el);
                            let d = direction.to_array();
                            ui.data_mut(|m| m.insert_temp(id, (az, el, d)));
                        }
                        vec3_edit(ui, &format!("Light {i} direction"), direction, true);
                    }
                    LightKind::Point {
                        position,
                        attenuation,
                    } => {
                        vec3_edit(ui, &format!("Light {i} position"), position, false);
                        let mut on = attenuation.is_some();
                        if ui
                            .checkbox(&mut on, format!("Light {i} attenuation"))
                            .on_hover_text("1/(kc + kl d + kq d^2)")
                            .changed()
                        {
                            *attenuation = on.then_some([1.0, 0.09, 0.032]);
                        }
                        if let Some(a) = attenuation {
                            ui.horizontal_wrapped(|ui| {
                                for (k, name) in a.iter_mut().zip(["kc", "kl", "kq"]) {
                                    ui.label(name);
                                    named_drag(
                                        ui,
                                        k,
                                        format!("Light {i} {name}"),
                                        0.01,
                                        Some(100.0),
                                    );
                                }
                            });
                            if a.iter().all(|&v| v == 0.0) {
                                a[0] = 1.0;
                            }
                        }
                    }
                }
            });
    }
    if let Some(i) = remove {
        app.scene.lights.remove(i);
        app.diagram_light = 0;
    }
}

/// A colour edited as the lecture writes it: three linear values (what
/// the formulas multiply), each a drag value named "`name` r/g/b", with a
/// swatch of the colour as the screen shows it and, on hover, its sRGB
/// bytes (secondary: a monitor's encoding, not a number of the model).
fn linear_color_edit(ui: &mut Ui, name: &str, caption: &str, c: &mut Vec3, max: f32) {
    ui.horizontal_wrapped(|ui| {
        let shown = crate::color::to_rgb8(*c, crate::scene::Transfer::Srgb);
        let (rect, resp) = ui.allocate_exact_size(egui::vec2(22.0, 16.0), egui::Sense::hover());
        ui.painter().rect_filled(
            rect,
            3.0,
            egui::Color32::from_rgb(shown[0], shown[1], shown[2]),
        );
        resp.on_hover_text(format!(
            "linear ({:.3}, {:.3}, {:.3}); on a monitor (sRGB bytes) ({}, {}, {})",
            c.x, c.y, c.z, shown[0], shown[1], shown[2]
        ));
        let mut a = c.to_array();
        for (k, ch) in a.iter_mut().zip(["r", "g", "b"]) {
            named_drag(ui, k, format!("{name} {ch}"), 0.005, Some(max));
        }
        ui.label(caption);
        if a != c.to_array() {
            *c = Vec3::from_array(a);
        }
    });
}

/// A drag value with an accessible name (screen readers, tests).
fn named_drag(ui: &mut Ui, v: &mut f32, name: String, speed: f64, max: Option<f32>) {
    let mut d = egui::DragValue::new(v).speed(speed).max_decimals(3);
    if let Some(m) = max {
        d = d.range(0.0..=m);
    }
    let r = ui.add(d);
    let value = f64::from(*v);
    r.widget_info(|| {
        let mut info = egui::WidgetInfo::drag_value(true, value);
        info.label = Some(name.clone());
        info
    });
}

/// x, y, z drag values; a direction is kept non-zero.
fn vec3_edit(ui: &mut Ui, label: &str, v: &mut Vec3, direction: bool) {
    ui.horizontal_wrapped(|ui| {
        ui.label(label);
        let before = *v;
        for (c, axis) in [(&mut v.x, "x"), (&mut v.y, "y"), (&mut v.z, "z")] {
            named_drag(ui, c, format!("{label} {axis}"), 0.02, None);
        }
        if direction && crate::geometry::unit_vector(*v, v.as_dvec3()).is_none() {
            *v = before;
        }
        if !v.is_finite() {
            *v = before;
        }
    });
}

/// Shading frequency, how normals are computed, the tessellation of
/// generated meshes, and the normal mistakes a teacher can show on purpose.
pub fn surfaces_panel(app: &mut Edit<'_>, ui: &mut Ui, g: &Gate) {
    use crate::scene::{NormalMethod, ShadingMode, Shape};
    let r = &mut app.scene.render;
    gated(ui, g, "shading", "shading", |ui| {
        ui.horizontal_wrapped(|ui| {
            ui.label("Shading:");
            for m in ShadingMode::ALL {
                let tip = match m {
                    ShadingMode::Flat => "one normal per triangle: facets",
                    ShadingMode::Gouraud => {
                        "light the vertices, blend the colours: a highlight inside a triangle is lost"
                    }
                    ShadingMode::Phong => "blend the normals, light every pixel",
                };
                ui.radio_value(&mut r.shading, m, m.name()).on_hover_text(tip);
            }
        });
    });
    gated(ui, g, "normals", "normals", |ui| {
        let n = &mut r.normals;
        ui.horizontal_wrapped(|ui| {
            ui.label("Gradient:");
            ui.radio_value(&mut n.method, NormalMethod::Exact, "exact (dual numbers)");
            ui.radio_value(&mut n.method, NormalMethod::Central, "central differences");
        });
        if n.method == NormalMethod::Central {
            ui.add(
                egui::Slider::new(&mut n.step, 1e-15..=1.0)
                    .clamping(egui::SliderClamping::Edits)
                    .logarithmic(true)
                    .text("step h (relative)"),
            )
            .on_hover_text(
                "h = step x the surface's size; too large blurs, too small drowns in rounding",
            );
            ui.horizontal_wrapped(|ui| {
                if ui.button("step too large").clicked() {
                    n.step = 0.2;
                }
                if ui.button("good step").clicked() {
                    n.step = 1e-5;
                }
                if ui.button("step too small").clicked() {
                    n.step = 1e-13;
                }
            });
        }
        ui.horizontal_wrapped(|ui| {
            ui.label("Mistakes:");
            let mut raw = !n.normalize;
            ui.checkbox(&mut raw, "unnormalized N")
                .on_hover_text("light with S - C, (A, B, C), the raw cross product or grad f");
            n.normalize = !raw;
            ui.checkbox(&mut n.flip, "flipped N (reversed winding)")
                .on_hover_text("negate N and trust its sign (no face-forwarding)");
        });
    });
    gated(ui, g, "tessellation", "tessellation", |ui| {
        for i in 0..app.scene.objects.len() {
            let name = app.scene.objects[i]
                .name
                .clone()
                .unwrap_or_else(|| format!("object {i}"));
            // The scene's other triangles: a new tessellation may bring the
            // total up to MAX_TRIANGLES, not past it (it is counted before
            // it is built, as the loader does).
            let others = app.scene.triangle_count()
                - match &app.scene.objects[i].shape {
                    Shape::Mesh(m) => m.triangles.len(),
                    Shape::Parametric(p) => p.mesh.triangles.len(),
                    _ => 0,
                };
            let fits = |n: usize| others + n <= crate::scene::limits::MAX_TRIANGLES;
            let mut refused = None;
            let rebuilt = match &app.scene.objects[i].shape {
                Shape::Mesh(m) => match m.source {
                    crate::geometry::MeshSource::TessellatedSphere {
                        center,
                        radius,
                        mut slices,
                        mut stacks,
                    } => {
                        let (s0, t0) = (slices, stacks);
                        ui.add(
                            egui::Slider::new(&mut slices, 3..=1024)
                                .logarithmic(true)
                                .clamping(egui::SliderClamping::Edits)
                                .text(format!("{name} slices")),
                        );
                        ui.add(
                            egui::Slider::new(&mut stacks, 2..=1024)
                                .logarithmic(true)
                                .clamping(egui::SliderClamping::Edits)
                                .text(format!("{name} stacks")),
                        );
                        let n = 2 * slices as usize * (stacks as usize).saturating_sub(1);
                        if (slices, stacks) != (s0, t0) && !fits(n) {
                            refused = Some(n);
                        }
                        ((slices, stacks) != (s0, t0) && fits(n)).then(|| {
                            Shape::Mesh(std::sync::Arc::new(
                                crate::geometry::Mesh::tessellated_sphere(
                                    center, radius, slices, stacks,
                                ),
                            ))
                        })
                    }
                    _ => None,
                },
                Shape::Parametric(p) => {
                    let [mut nu, mut nv] = p.resolution;
                    let old = [nu, nv];
                    ui.add(
                        egui::Slider::new(&mut nu, 1..=1024)
                            .logarithmic(true)
                            .clamping(egui::SliderClamping::Edits)
                            .text(format!("{name} u quads")),
                    );
                    ui.add(
                        egui::Slider::new(&mut nv, 1..=1024)
                            .logarithmic(true)
                            .clamping(egui::SliderClamping::Edits)
                            .text(format!("{name} v quads")),
                    );
                    let n = 2 * nu as usize * nv as usize;
                    if [nu, nv] != old && !fits(n) {
                        refused = Some(n);
                    }
                    ([nu, nv] != old && fits(n)).then(|| {
                        Shape::Parametric(std::sync::Arc::new(p.with_resolution([nu, nv])))
                    })
                }
                _ => None,
            };
            if let Some(s) = rebuilt {
                app.scene.objects[i].shape = s;
            }
            if let Some(n) = refused {
                app.notice = Some(format!(
                    "{name}: {n} triangles would bring the scene past {} \
                     (the limit of docs/limits.md); kept the tessellation it has",
                    crate::scene::limits::MAX_TRIANGLES
                ));
            }
        }
    });
    ui.checkbox(&mut app.normal_field, "draw the normal field")
        .on_hover_text("small normals on a grid of surface points; on a parametric surface, dP/du and dP/dv at the clicked point");
}
