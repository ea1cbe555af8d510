//! The computation panel: the lecture's calculation at the clicked point S,
//! with the real numbers from [`crate::probe`], and the plane-of-incidence
//! diagram (the lecture's figure of N, L, R, V with the angles theta and
//! phi, made live).

use super::LightLab;
use crate::probe::Probe;
use crate::scene::Model;
use egui::{Color32, Pos2, Stroke, Ui, Vec2};
use glam::Vec3;

/// The panel.
pub fn ui(app: &mut LightLab, ui: &mut Ui) {
    ui.heading("The computation at S");
    let Some(p) = app.probe.clone() else {
        ui.label("Click a point on a surface to see how its normal and its colour are computed.");
        return;
    };
    if !p.hit {
        ui.label("No surface here.");
        return;
    }
    ui.horizontal(|ui| {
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
    if !p.lights.is_empty() {
        ui.separator();
        ui.label("Plane of incidence");
        if p.lights.len() > 1 {
            ui.horizontal_wrapped(|ui| {
                for (k, l) in p.lights.iter().enumerate() {
                    ui.radio_value(&mut app.diagram_light, k, format!("light {}", l.index));
                }
            });
        }
        let k = app.diagram_light.min(p.lights.len() - 1);
        diagram(ui, &p, k);
    }
    ui.separator();
    substituted(ui, &p);
    ui.separator();
    ui.add(egui::Label::new(egui::RichText::new(p.explain()).monospace().size(12.0)).wrap());
}

/// The Phong sum with the numbers substituted, per channel.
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
            ui.monospace(format!(
                "{name}: {w0:.3}·{:.4} + {w1:.3}·{:.4} + {w2:.3}·{:.4} = {:.4} → {}",
                i(0),
                i(1),
                i(2),
                p.color[c],
                p.display[c]
            ));
        }
        ui.label("What Phong shading would compute at S instead:");
    }
    let [ka, kd, ks, n] = p.coefficients.unwrap_or([0.0; 4]);
    let cd = p.material_color.unwrap_or([1.0; 3]);
    let cs = p.material_specular.unwrap_or([1.0; 3]);
    ui.label(egui::RichText::new("I = ka·Ia·Cd + Σ kd·Is·Cd·cos θ + Σ ks·Is·Cs·cos^n φ").strong());
    for (c, name) in ["red", "green", "blue"].iter().enumerate() {
        let mut s = format!("{name}: {ka}·{:.3}·{:.3}", p.ambient_light[c], cd[c]);
        for l in &p.lights {
            s += &format!(
                " + {kd}·{:.3}·{:.3}·{:.4}",
                l.strength[c], cd[c], l.cos_theta
            );
            s += &format!(
                " + {ks}·{:.3}·{:.3}·{:.4}^{n}",
                l.strength[c], cs[c], l.cos_phi
            );
            if l.attenuation != 1.0 || l.shadowed {
                s += " (×att/shadow)";
            }
        }
        if let Some(sec) = &p.secondary {
            s += &format!(" + {:.4} (kr·I_reflected + kt·I_refracted)", sec.color[c]);
        }
        if p.gouraud.is_none() {
            s += &format!(" = {:.4} → {}", p.color[c], p.display[c]);
        }
        ui.monospace(s);
    }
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
    // In-plane axes: N up, t along L's tangential part (any if L is along N).
    let t = (lv - n * n.dot(lv))
        .try_normalize()
        .or_else(|| n.any_orthonormal_vector().try_normalize())
        .unwrap_or(Vec3::X);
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
    let theta = l.n_dot_l.clamp(-1.0, 1.0).acos().to_degrees();
    let phi_dot = if p.model == Model::Blinn {
        l.n_dot_h
    } else {
        l.r_dot_v
    };
    let phi = phi_dot.clamp(-1.0, 1.0).acos().to_degrees();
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
    for (name, a, c) in arrows {
        let d = flat(a);
        let end = o + d * len;
        let style = if name == "R" || name == "H" { 2.0 } else { 3.0 };
        painter.arrow(o, end - o, Stroke::new(style, c));
        painter.text(
            end + d * 12.0,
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
