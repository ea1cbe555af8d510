//! The computation panel: the lecture's calculation at the clicked point S,
//! with the real numbers from [`crate::probe`], and the plane-of-incidence
//! diagram (the lecture's figure of N, L, R, V with the angles theta and
//! phi, made live).

use super::LightLab;
use crate::probe::Probe;
use crate::scene::Model;
use egui::{Color32, Pos2, Stroke, Ui, Vec2};
use glam::Vec3;

/// The panel (beside the picture: one column).
pub fn ui(app: &mut LightLab, ui: &mut Ui) {
    let Some(p) = header(app, ui) else {
        return;
    };
    if !p.lights.is_empty() {
        ui.separator();
        incidence(app, ui, &p);
    }
    ui.separator();
    substituted(ui, &p);
    ui.separator();
    ui.add(egui::Label::new(egui::RichText::new(p.explain()).monospace().size(12.0)).wrap());
}

/// The panel under the picture (a narrow window): the figure on the left,
/// the sum and the whole computation on the right.
pub fn ui_wide(app: &mut LightLab, ui: &mut Ui) {
    let Some(p) = header(app, ui) else {
        return;
    };
    ui.columns(2, |cols| {
        if !p.lights.is_empty() {
            incidence(app, &mut cols[0], &p);
        }
        substituted(&mut cols[1], &p);
        cols[1].separator();
        cols[1]
            .add(egui::Label::new(egui::RichText::new(p.explain()).monospace().size(12.0)).wrap());
    });
}

/// The heading and the copy buttons; the probe, when there is a hit to
/// explain.
fn header(app: &mut LightLab, ui: &mut Ui) -> Option<Probe> {
    ui.heading("The computation at S");
    if let Some(bug) = app.lens {
        let (wrong, right) = bug.formulas();
        egui::Frame::new()
            .fill(egui::Color32::from_rgb(110, 25, 15))
            .inner_margin(6.0)
            .corner_radius(4.0)
            .show(ui, |ui| {
                ui.add(
                    egui::Label::new(
                        egui::RichText::new(format!(
                            "The picture uses a mistake: {wrong}. The numbers below are the correct model: {right}."
                        ))
                        .color(egui::Color32::WHITE),
                    )
                    .wrap(),
                );
            });
    }
    if app.answer_pending() {
        ui.label("The numbers at S appear once your answer is submitted.");
        return None;
    }
    let Some(p) = app.inspect.probe.clone() else {
        ui.label("Click a point on a surface to see how its normal and its colour are computed.");
        return None;
    };
    if !p.hit {
        ui.label("No surface here.");
        return None;
    }
    ui.horizontal_wrapped(|ui| {
        if ui.button("Copy computation").clicked() {
            ui.ctx().copy_text(p.explain());
        }
        if ui.button("Copy as Markdown").clicked() {
            ui.ctx().copy_text(p.explain_markdown());
        }
        if ui.button("Copy as LaTeX").clicked() {
            ui.ctx().copy_text(p.explain_latex());
        }
        if ui.button("Clear selection").clicked() {
            app.select(None);
        }
    });
    Some(p)
}

/// The vectors at S in 3-D: the tangent plane, N, L, V and R (or H),
/// drawn from a viewpoint of their own that the student turns by dragging
/// (independent of the scene's camera, so V is not a dot), with theta and
/// phi written beside.
pub fn vector_view(app: &mut LightLab, ui: &mut Ui, p: &Probe, k: usize) {
    let (Some(n), Some(v)) = (p.normal, p.view) else {
        return;
    };
    let Some(l) = p.lights.get(k) else {
        return;
    };
    let n = Vec3::from(n);
    let size = Vec2::new(ui.available_width().min(360.0), 200.0);
    let (resp, painter) = ui.allocate_painter(size, egui::Sense::drag());
    let rect = resp.rect;
    if resp.dragged() {
        let d = resp.drag_delta();
        app.inspect.vector_view.0 += d.x * 0.01;
        app.inspect.vector_view.1 = (app.inspect.vector_view.1 + d.y * 0.01).clamp(-1.4, 1.4);
    }
    let (yaw, pitch) = app.inspect.vector_view;
    painter.rect_filled(rect, 4.0, Color32::from_gray(24));
    // A frame at S: N up, t along L's tangential part, b = N x t.
    let lv = Vec3::from(l.l);
    let t = tangent_towards(n, lv);
    let b = n.cross(t);
    // Local coordinates (t, n, b), turned by yaw about N and tilted by
    // pitch, projected orthographically.
    let local = |a: Vec3| Vec3::new(a.dot(t), a.dot(n), a.dot(b));
    let turn = glam::Quat::from_rotation_x(pitch) * glam::Quat::from_rotation_y(yaw);
    let o = Pos2::new(rect.center().x, rect.max.y - 60.0);
    let len = (rect.height() - 80.0).min(rect.width() * 0.4);
    let to2 = |a: Vec3| {
        let r = turn * local(a);
        o + Vec2::new(r.x, -r.y) * len
    };
    // The tangent plane: a square around S.
    let corners = [t + b, t - b, -t - b, -t + b].map(|c| to2(c * 0.9));
    painter.add(egui::Shape::convex_polygon(
        corners.to_vec(),
        Color32::from_rgba_unmultiplied(120, 120, 120, 60),
        Stroke::new(1.0, Color32::from_gray(140)),
    ));
    let blinn = p.model == Model::Blinn;
    let second = if blinn {
        ("H", l.h.map_or(n, Vec3::from))
    } else {
        ("R", Vec3::from(l.r))
    };
    let items = [
        ("N", n, Color32::from_rgb(86, 180, 233)),
        ("L", lv, Color32::from_rgb(240, 228, 66)),
        (second.0, second.1, Color32::from_rgb(0, 158, 115)),
        ("V", Vec3::from(v), Color32::from_rgb(230, 159, 0)),
    ];
    let mut labels: Vec<Pos2> = Vec::new();
    for (name, a, c) in items {
        let end = to2(a);
        painter.arrow(o, end - o, Stroke::new(2.5, c));
        let d = (end - o).normalized();
        let d = if d.is_finite() {
            d
        } else {
            Vec2::new(0.0, -1.0)
        };
        let at = apart(&labels, end, d);
        labels.push(at);
        painter.text(
            at,
            egui::Align2::CENTER_CENTER,
            name,
            egui::FontId::proportional(15.0),
            c,
        );
    }
    let theta = l.theta_degrees();
    let phi = l.phi_degrees(p.model);
    painter.text(
        rect.min + Vec2::new(6.0, 4.0),
        egui::Align2::LEFT_TOP,
        format!(
            "θ (N to L) = {theta:.1}°   φ ({} to {}) = {phi:.1}°   drag to turn",
            if blinn { "N" } else { "R" },
            if blinn { "H" } else { "V" }
        ),
        egui::FontId::proportional(11.0),
        Color32::LIGHT_GRAY,
    );
}

/// The plane-of-incidence figure, with the choice of light.
fn incidence(app: &mut LightLab, ui: &mut Ui, p: &Probe) {
    ui.label("Plane of incidence");
    if p.lights.len() > 1 {
        ui.horizontal_wrapped(|ui| {
            for (k, l) in p.lights.iter().enumerate() {
                ui.radio_value(
                    &mut app.inspect.diagram_light,
                    k,
                    format!("light {}", l.index),
                );
            }
        });
    }
    let k = app.inspect.diagram_light.min(p.lights.len() - 1);
    diagram(ui, p, k);
    ui.label("The vectors at S in 3-D");
    vector_view(app, ui, p, k);
}

/// One term of the printed sum: what it is, the lecture's product with the
/// numbers substituted, and its value per channel.
#[derive(Clone, Debug, PartialEq)]
pub struct Part {
    /// "ambient", "diffuse, light 2", "specular, light 2", "reflection +
    /// refraction".
    pub what: String,
    /// The product with the numbers put in.
    pub expr: String,
    /// Its value, red, green, blue.
    pub value: [f32; 3],
}

/// The sum at S as the lecture writes it: only the terms that are on, each
/// once, and a list of what was left out and why.
#[derive(Clone, Debug, PartialEq)]
pub struct Sum {
    /// The formula of the terms that are summed.
    pub formula: String,
    /// The terms, in the lecture's order (ambient, then per light diffuse
    /// and specular, then reflection and refraction).
    pub parts: Vec<Part>,
    /// What adds nothing here, and why ("specular: switched off").
    pub omitted: Vec<String>,
    /// The printed total: the sum of the parts (the probe's colour I,
    /// except for a Gouraud-shaded mesh, whose pixel is a blend of its
    /// corners).
    pub total: [f32; 3],
    /// The bytes on screen for `total`.
    pub display: [u8; 3],
}

fn v3(v: [f32; 3]) -> String {
    format!("({:.3}, {:.3}, {:.3})", v[0], v[1], v[2])
}

/// The number as the panel prints it (4 decimals).
#[must_use]
pub fn printed(x: f32) -> String {
    format!("{x:.4}")
}

/// Builds the printed sum for a probe (a hit).
#[must_use]
pub fn sum(p: &Probe) -> Sum {
    let on = |t: &str| p.terms.contains(&t);
    let [ka, kd, ks, n] = p.coefficients.unwrap_or([0.0; 4]);
    let cd = p.material_color.unwrap_or([1.0; 3]);
    let cs = p.material_specular.unwrap_or([1.0; 3]);
    let blinn = p.model == Model::Blinn;
    let base = if blinn { "N·H" } else { "R·V" };
    let mut formula: Vec<String> = Vec::new();
    let mut parts = Vec::new();
    let mut omitted = Vec::new();
    if on("ambient") {
        formula.push("ka·Ia·Cd".into());
        parts.push(Part {
            what: "ambient".into(),
            expr: format!("ka·Ia·Cd = {ka}·{}·{}", v3(p.ambient_light), v3(cd)),
            value: p.ambient.unwrap_or([0.0; 3]),
        });
    } else {
        omitted.push("ambient: switched off (key 1)".into());
    }
    if on("diffuse") {
        formula.push("Σ kd·Is·Cd·max(0, N·L)".into());
    } else {
        omitted.push("diffuse: switched off (key 2)".into());
    }
    if on("specular") {
        formula.push(format!("Σ ks·Is·Cs·max(0, {base})^n"));
    } else {
        omitted.push("specular: switched off (key 3)".into());
    }
    for l in &p.lights {
        let name = format!("light {}", l.index);
        if !l.active {
            omitted.push(format!(
                "{name}: adds nothing (no diffuse or specular term is on)"
            ));
            continue;
        }
        if l.shadowed {
            omitted.push(format!(
                "{name}: in shadow{}, adds neither diffuse nor specular",
                l.occluder
                    .map_or(String::new(), |o| format!(" of object {o}"))
            ));
            continue;
        }
        let att = if l.attenuation == 1.0 {
            String::new()
        } else {
            format!("·{:.3} (attenuation)", l.attenuation)
        };
        if on("diffuse") {
            parts.push(Part {
                what: format!("diffuse, {name}"),
                expr: format!(
                    "kd·Is·Cd·max(0, N·L) = {kd}·{}·{}·{:.4}{att}",
                    v3(l.strength),
                    v3(cd),
                    l.cos_theta
                ),
                value: l.diffuse,
            });
        }
        if on("specular") {
            if l.n_dot_l <= 0.0 {
                omitted.push(format!("specular, {name}: 0, because N·L = {:.4} ≤ 0 (the light is behind the surface)", l.n_dot_l));
            } else {
                parts.push(Part {
                    what: format!("specular, {name}"),
                    expr: format!(
                        "ks·Is·Cs·max(0, {base})^n = {ks}·{}·{}·{:.4}^{n} (= {:.4}){att}",
                        v3(l.strength),
                        v3(cs),
                        l.cos_phi,
                        l.cos_phi_n
                    ),
                    value: l.specular,
                });
            }
        }
    }
    if let Some(sec) = &p.secondary {
        formula.push("kr·I_reflected + kt·I_refracted".into());
        parts.push(Part {
            what: "reflection + refraction".into(),
            expr: "kr·I_reflected + kt·I_refracted".into(),
            value: sec.color,
        });
    }
    let mut total = [0.0f32; 3];
    for part in &parts {
        for (t, v) in total.iter_mut().zip(part.value) {
            *t += v;
        }
    }
    let display = if p.gouraud.is_some() {
        crate::color::to_rgb8(glam::Vec3::from(total), p.transfer)
    } else {
        total = p.color;
        p.display
    };
    let formula = if formula.is_empty() {
        "I = 0 (every term is switched off)".into()
    } else {
        format!("I = {}", formula.join(" + "))
    };
    Sum {
        formula,
        parts,
        omitted,
        total,
        display,
    }
}

/// The Phong sum with the numbers substituted.
fn substituted(ui: &mut Ui, p: &Probe) {
    if let Some(g) = &p.gouraud {
        // Gouraud: the pixel is a blend of three lit corners, not the sum
        // below (which is what Phong shading would compute here).
        ui.label(
            egui::RichText::new("Gouraud: I = w0·I0 + w1·I1 + w2·I2 (the corners' colours)")
                .strong(),
        );
        let [w0, w1, w2] = g.weights;
        for (c, name) in ["red", "green", "blue"].iter().enumerate() {
            let i = |k: usize| g.corners.get(k).map_or(0.0, |x| x.color[c]);
            ui.add(
                egui::Label::new(
                    egui::RichText::new(format!(
                        "{name}: {w0:.3}·{:.4} + {w1:.3}·{:.4} + {w2:.3}·{:.4} = {:.4} → {}",
                        i(0),
                        i(1),
                        i(2),
                        p.color[c],
                        p.display[c]
                    ))
                    .monospace(),
                )
                .wrap(),
            );
        }
        ui.label("What Phong shading would compute at S instead:");
    }
    let s = sum(p);
    ui.add(egui::Label::new(egui::RichText::new(&s.formula).strong()).wrap());
    for part in &s.parts {
        ui.add(
            egui::Label::new(
                egui::RichText::new(format!("{}: {} = {}", part.what, part.expr, v3(part.value)))
                    .monospace(),
            )
            .wrap(),
        );
    }
    for o in &s.omitted {
        ui.add(egui::Label::new(egui::RichText::new(format!("left out: {o}")).weak()).wrap());
    }
    for (c, name) in ["red", "green", "blue"].iter().enumerate() {
        let terms: Vec<String> = s.parts.iter().map(|x| printed(x.value[c])).collect();
        let line = if terms.is_empty() {
            format!("{name}: I = 0 → {}", s.display[c])
        } else {
            format!(
                "{name}: I = {} = {} → {}",
                terms.join(" + "),
                printed(s.total[c]),
                s.display[c]
            )
        };
        ui.add(egui::Label::new(egui::RichText::new(line).monospace().strong()).wrap());
    }
}

/// Presenter mode's column: the few numbers at S a class reads from the
/// back row, large.
pub fn presenter_ui(app: &mut LightLab, ui: &mut Ui) {
    let big = |t: String| egui::RichText::new(t).size(20.0);
    // The sum's rows are about 32 monospace characters wide (a term's
    // name and three channels): the monospace size is what fits the
    // column (at most 14 points; a 1024-px-wide window cut the blue
    // channel off at 14).
    let mono = (ui.available_width() / (32.0 * 0.62)).clamp(8.0, 14.0);
    let mid = |t: String| egui::RichText::new(t).size(mono).monospace();
    if app.answer_pending() {
        ui.label(big("The numbers at S appear once the answer is in.".into()));
        return;
    }
    let Some(p) = app.inspect.probe.clone() else {
        ui.label(big("Click a surface point S.".into()));
        return;
    };
    if !p.hit {
        ui.label(big("No surface here.".into()));
        return;
    }
    ui.label(big(format!(
        "S on {} {}",
        p.kind.unwrap_or("object"),
        p.object.map_or(String::new(), |o| o.to_string())
    )));
    for l in p.lights.iter().filter(|l| l.active) {
        let spec = if p.model == Model::Blinn {
            format!("N·H = {:.3}", l.n_dot_h)
        } else {
            format!("R·V = {:.3}", l.r_dot_v)
        };
        ui.label(mid(format!("light {}: N·L = {:.3}", l.index, l.n_dot_l)));
        ui.label(mid(format!("         {spec}")));
    }
    ui.separator();
    let s = sum(&p);
    ui.label(
        egui::RichText::new("          red   green blue")
            .size(mono)
            .monospace()
            .weak(),
    );
    egui::Grid::new("presenter-sum")
        .num_columns(2)
        .show(ui, |ui| {
            for part in &s.parts {
                ui.label(mid(short(&part.what)));
                ui.label(mid(format!(
                    "{:.3} {:.3} {:.3}",
                    part.value[0], part.value[1], part.value[2]
                )));
                ui.end_row();
            }
            ui.label(big("I".into()).strong());
            // The sum and the byte in bold monospace, aligned with the
            // terms above (a larger size would not fit the column).
            let sum_font = |t: String| egui::RichText::new(t).size(mono).monospace().strong();
            ui.label(sum_font(format!(
                "{:.3} {:.3} {:.3}",
                s.total[0], s.total[1], s.total[2]
            )));
            ui.end_row();
            ui.label(big("byte".into()).strong());
            ui.label(sum_font(format!(
                "{:>5} {:>5} {:>5}",
                s.display[0], s.display[1], s.display[2]
            )));
            ui.end_row();
        });
    for o in &s.omitted {
        ui.add(
            egui::Label::new(
                egui::RichText::new(format!("left out: {o}"))
                    .size(13.0)
                    .weak(),
            )
            .wrap(),
        );
    }
}

/// "diffuse, light 2" as "diffuse 2"; "reflection + refraction" as
/// "kr+kt".
fn short(what: &str) -> String {
    if what.starts_with("reflection") {
        return "kr·Ir+kt·It".into();
    }
    what.replace(", light ", " ")
}

/// The 2-D figure: the surface at S, N up, L to one side, R mirrored, V
/// (projected into the plane of N and L), with arcs for theta and phi.
fn diagram(ui: &mut Ui, p: &Probe, k: usize) {
    let (Some(n), Some(v)) = (p.normal, p.view) else {
        return;
    };
    let l = &p.lights[k];
    let n = Vec3::from(n);
    let lv = Vec3::from(l.l);
    let rv = Vec3::from(l.r);
    let vv = Vec3::from(v);
    // In-plane axes: N up, t along L's tangential part.
    let t = tangent_towards(n, lv);
    // Screen y grows downwards, so N maps to (0, -1): up.
    let flat = |a: Vec3| Vec2::new(a.dot(t), -a.dot(n));
    let size = Vec2::new(ui.available_width().min(360.0), 190.0);
    let (resp, painter) = ui.allocate_painter(size, egui::Sense::hover());
    let rect = resp.rect;
    painter.rect_filled(rect, 4.0, Color32::from_gray(28));
    let o = Pos2::new(rect.center().x, rect.max.y - 30.0);
    let len = 130.0f32.min(rect.height() - 45.0);
    // The surface.
    painter.line_segment(
        [
            Pos2::new(rect.min.x + 10.0, o.y),
            Pos2::new(rect.max.x - 10.0, o.y),
        ],
        Stroke::new(3.0, Color32::from_gray(150)),
    );
    let theta = l.theta_degrees();
    let phi_dot = l.phi_base(p.model);
    let phi = l.phi_degrees(p.model);
    let out_of_plane = vv.dot(t.cross(n)).clamp(-1.0, 1.0).asin().to_degrees();
    let arrows: [(&str, Vec3, Color32); 4] = [
        ("N", n, Color32::from_rgb(86, 180, 233)),
        ("L", lv, Color32::from_rgb(240, 228, 66)),
        (
            if p.model == Model::Blinn { "H" } else { "R" },
            if p.model == Model::Blinn {
                l.h.map_or(n, Vec3::from)
            } else {
                rv
            },
            Color32::from_rgb(0, 158, 115),
        ),
        ("V", vv, Color32::from_rgb(230, 159, 0)),
    ];
    let mut labels: Vec<Pos2> = Vec::new();
    for (name, a, c) in arrows {
        let d = flat(a);
        let end = o + d * len;
        let style = if name == "R" || name == "H" { 2.0 } else { 3.0 };
        if name == "V" {
            // V is projected into the plane: dashed, and shorter by its
            // out-of-plane part (so it never lies on top of N).
            let shapes = egui::Shape::dashed_line(&[o, end], Stroke::new(2.0, c), 6.0, 4.0);
            painter.extend(shapes);
            painter.arrow(end - d * 10.0, d * 10.0, Stroke::new(2.0, c));
        } else {
            painter.arrow(o, end - o, Stroke::new(style, c));
        }
        // Labels kept apart: one that would sit on an earlier one moves
        // sideways until it is free.
        let at = apart(&labels, end, d);
        labels.push(at);
        painter.text(
            at,
            egui::Align2::CENTER_CENTER,
            name,
            egui::FontId::proportional(16.0),
            c,
        );
    }
    // Arcs: theta from N to L, phi from R (or N for Blinn's H) to V.
    let n2 = flat(n);
    let l2 = flat(lv);
    arc(&painter, o, n2, l2, 40.0, Color32::from_rgb(240, 228, 66));
    painter.text(
        o + (n2 + l2).normalized() * 52.0,
        egui::Align2::CENTER_CENTER,
        format!("θ = {theta:.1}°"),
        egui::FontId::proportional(13.0),
        Color32::WHITE,
    );
    let (a3, b3) = if p.model == Model::Blinn {
        (n, l.h.map_or(n, Vec3::from))
    } else {
        (rv, vv)
    };
    let a2 = flat(a3);
    let b2 = flat(b3);
    arc(&painter, o, a2, b2, 65.0, Color32::from_rgb(0, 158, 115));
    painter.text(
        o + (a2 + b2).normalized() * 80.0,
        egui::Align2::CENTER_CENTER,
        format!("φ = {phi:.1}°"),
        egui::FontId::proportional(13.0),
        Color32::WHITE,
    );
    painter.text(
        rect.min + Vec2::new(6.0, 4.0),
        egui::Align2::LEFT_TOP,
        format!(
            "cos θ = N·L = {:.3}   cos φ = {:.3}   V is {out_of_plane:.0}° out of this plane",
            l.n_dot_l, phi_dot
        ),
        egui::FontId::proportional(11.0),
        Color32::LIGHT_GRAY,
    );
}

/// The unit tangent at S towards L: L's part along the surface (any
/// tangent when L is along N). With N it spans the plane of incidence.
fn tangent_towards(n: Vec3, l: Vec3) -> Vec3 {
    (l - n * n.dot(l))
        .try_normalize()
        .or_else(|| n.any_orthonormal_vector().try_normalize())
        .unwrap_or(Vec3::X)
}

/// Where a label goes beyond an arrow's `end` (direction `d`): just past
/// the tip, or, when an earlier label sits there, moved sideways (either
/// way, further each time) until it is free.
fn apart(labels: &[Pos2], end: Pos2, d: Vec2) -> Pos2 {
    let side = Vec2::new(-d.y, d.x);
    let mut at = end + d * 12.0;
    for k in 1u32..8 {
        if labels.iter().all(|q| q.distance(at) > 16.0) {
            break;
        }
        let sign = if k % 2 == 0 { -1.0 } else { 1.0 };
        at = end + d * 12.0 + side * (sign * 9.0 * k.div_ceil(2) as f32);
    }
    at
}

fn arc(painter: &egui::Painter, o: Pos2, a: Vec2, b: Vec2, r: f32, c: Color32) {
    let (aa, ab) = (a.y.atan2(a.x), b.y.atan2(b.x));
    let mut d = ab - aa;
    while d > std::f32::consts::PI {
        d -= std::f32::consts::TAU;
    }
    while d < -std::f32::consts::PI {
        d += std::f32::consts::TAU;
    }
    let pts: Vec<Pos2> = (0..=24)
        .map(|i| {
            let t = aa + d * i as f32 / 24.0;
            o + Vec2::new(t.cos(), t.sin()) * r
        })
        .collect();
    painter.add(egui::Shape::line(pts, Stroke::new(1.5, c)));
}
