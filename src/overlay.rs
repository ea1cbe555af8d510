//! Drawing the lecture's vectors onto an image (tiny-skia).
//!
//! At the probed point S we draw N, V, and for every light L and R (and H
//! with Blinn-Phong) as anti-aliased arrows, projected through the same
//! camera that made the image. The arrows are told apart three ways, so
//! nobody depends on colour alone: a letter label at the tip, a line style
//! (N and L solid, R dashed, H dotted, V dash-dot) and a colour from the
//! Okabe-Ito palette, which stays distinguishable with the common forms of
//! colour-vision deficiency. Each arrow has a dark outline so it reads on
//! any background.
//!
//! Arrow lengths are set in screen space (a fixed share of the image
//! height), so they are readable at any image size. A vector that points
//! almost straight at the camera (V always does) projects to almost
//! nothing; it is drawn as a ring around S with its label.

use crate::camera::View;
use crate::probe::Probe;
use crate::scene::{Model, Scene};
use glam::{Vec2, Vec3};
use tiny_skia::{
    Color, FillRule, LineCap, LineJoin, Paint, PathBuilder, PixmapMut, Stroke, StrokeDash,
    Transform,
};

/// How a vector is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArrowStyle {
    /// Okabe-Ito colour, sRGB bytes.
    pub rgb: [u8; 3],
    /// Dash pattern in multiples of the line width (empty: solid).
    pub dash: &'static [f32],
}

/// The style of each named vector.
#[must_use]
pub fn style_of(name: &str) -> ArrowStyle {
    match name.chars().next() {
        // Okabe-Ito: blue, vermillion, bluish green, orange, reddish purple.
        Some('N') => ArrowStyle {
            rgb: [0, 114, 178],
            dash: &[],
        },
        Some('L') => ArrowStyle {
            rgb: [240, 228, 66],
            dash: &[],
        },
        Some('R') => ArrowStyle {
            rgb: [0, 158, 115],
            dash: &[3.0, 2.0],
        },
        Some('H') => ArrowStyle {
            rgb: [204, 121, 167],
            dash: &[1.0, 1.5],
        },
        // PU, PV: the tangents dP/du and dP/dv of a parametric surface.
        Some('P') => ArrowStyle {
            rgb: [86, 180, 233],
            dash: &[2.0, 1.0],
        },
        _ => ArrowStyle {
            rgb: [230, 159, 0],
            dash: &[4.0, 1.5, 1.0, 1.5],
        },
    }
}

/// Overlay options.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OverlayOptions {
    /// Line width as a share of the image height (a floor of 1.5 px applies).
    pub line_width: f32,
    /// Arrow length as a share of the image height.
    pub arrow_length: f32,
    /// Label height as a share of the image height (a floor of 9 px applies).
    pub label_size: f32,
    /// Also draw the tangents dP/du (PU) and dP/dv (PV) at a probed point
    /// of a parametric surface (goes with [`draw_normal_field`]).
    pub tangents: bool,
}

impl Default for OverlayOptions {
    fn default() -> Self {
        Self {
            line_width: 0.006,
            arrow_length: 0.2,
            label_size: 0.035,
            tangents: false,
        }
    }
}

/// One arrow to draw: its label, where it starts on screen, and its 3-D
/// direction.
#[derive(Clone, Debug, PartialEq)]
pub struct Arrow {
    /// "N", "V", "L1", "R1", "H1", ...
    pub label: String,
    /// The unit vector in the world.
    pub dir: Vec3,
}

/// The arrows for a probe: N, V, and per light L, R (and H for Blinn).
#[must_use]
pub fn arrows(probe: &Probe) -> Vec<Arrow> {
    let mut out = Vec::new();
    let (Some(n), Some(v)) = (probe.normal, probe.view) else {
        return out;
    };
    out.push(Arrow {
        label: "N".into(),
        dir: Vec3::from(n),
    });
    out.push(Arrow {
        label: "V".into(),
        dir: Vec3::from(v),
    });
    let several = probe.lights.len() > 1;
    for l in &probe.lights {
        let suffix = if several {
            l.index.to_string()
        } else {
            String::new()
        };
        out.push(Arrow {
            label: format!("L{suffix}"),
            dir: Vec3::from(l.l),
        });
        if probe.model == Model::Blinn {
            if let Some(h) = l.h {
                out.push(Arrow {
                    label: format!("H{suffix}"),
                    dir: Vec3::from(h),
                });
            }
        } else {
            out.push(Arrow {
                label: format!("R{suffix}"),
                dir: Vec3::from(l.r),
            });
        }
    }
    out
}

/// The screen-space segment of an arrow from S: start, end. `None` when S
/// is not in front of the camera.
#[must_use]
pub fn screen_arrow(view: &View, s: Vec3, dir: Vec3, length_px: f32) -> Option<(Vec2, Vec2)> {
    let p0 = view.project(s)?;
    let dist = (s - view.eye).length().max(1e-30);
    // A short step keeps the tip in front of the camera for any direction.
    let step = dist * 0.05;
    let p1 = view.project(s + dir * step)?;
    let d = p1 - p0;
    let len = d.length();
    if !(len.is_finite()) {
        return None;
    }
    // A unit vector perpendicular to the view at this distance would project
    // to `unit_len`; the arrow gets `length_px` times its foreshortening.
    let focal = view.height as f32 / (2.0 * view.half_h);
    let unit_len = focal * step / dist;
    let scaled = (length_px * len / unit_len).min(length_px);
    let end = if len > 0.0 { p0 + d / len * scaled } else { p0 };
    Some((p0, end))
}

/// Draws the probe's vectors onto `rgba` (an image of `scene` at
/// `width` x `height`). Does nothing for a miss.
pub fn draw_probe(
    rgba: &mut [u8],
    width: u32,
    height: u32,
    scene: &Scene,
    probe: &Probe,
    opt: &OverlayOptions,
) {
    let Some(point) = probe.point else {
        return;
    };
    // Drawn in place: the frame is opaque, so its bytes are already the
    // premultiplied RGBA that the rasterizer works on.
    let Some(mut pixmap) = PixmapMut::from_bytes(rgba, width, height) else {
        return;
    };
    let view = View::new(&scene.camera, width, height);
    let h = height as f32;
    let lw = (opt.line_width * h).max(1.5);
    let length = (opt.arrow_length * h).max(20.0);
    let label = (opt.label_size * h).max(9.0);
    let s = Vec3::from(point);
    let Some(s2) = view.project(s) else {
        return;
    };
    let mut placed: Vec<Vec2> = vec![s2];
    let mut all = arrows(probe);
    if opt.tangents
        && let Some(crate::probe::NormalDerivation::Parametric { du, dv, .. }) =
            &probe.normal_derivation
    {
        for (label, t) in [("PU", du), ("PV", dv)] {
            let d = glam::DVec3::from_array(*t).normalize_or_zero().as_vec3();
            if d != Vec3::ZERO {
                all.push(Arrow {
                    label: label.into(),
                    dir: d,
                });
            }
        }
    }
    for a in all {
        let st = style_of(&a.label);
        let Some((p0, p1)) = screen_arrow(&view, s, a.dir, length) else {
            continue;
        };
        let tip = if (p1 - p0).length() < lw * 4.0 {
            // Pointing at (or away from) the camera: a ring around S.
            ring(&mut pixmap, p0, lw * 3.0, lw, st);
            p0 + Vec2::new(lw * 3.5, -lw * 3.5)
        } else {
            arrow(&mut pixmap, p0, p1, lw, st);
            p1
        };
        let dir = (p1 - p0).normalize_or(Vec2::new(1.0, -1.0));
        let mut at = tip + dir * label * 0.6 + Vec2::new(-label * 0.3, -label * 0.5);
        // Labels must not cover each other: slide along the arrow until free.
        for _ in 0..8 {
            if placed.iter().all(|p| (*p - at).length() > label * 1.3) {
                break;
            }
            at += dir * label * 0.8;
        }
        placed.push(at);
        text(&mut pixmap, &a.label, at, label, st.rgb, lw * 0.9);
    }
    dot(&mut pixmap, s2, lw * 1.6);
}

/// Draws the normal field: the shading normal N (face-forwarded, as the
/// lighting uses it) at surface points on a grid `spacing` pixels apart,
/// as short arrows. On a mesh in flat mode the arrows of one triangle are
/// parallel; in Phong mode they turn smoothly; a flipped normal points into
/// the surface.
pub fn draw_normal_field(rgba: &mut [u8], width: u32, height: u32, scene: &Scene, spacing: u32) {
    let Some(mut pixmap) = PixmapMut::from_bytes(rgba, width, height) else {
        return;
    };
    let view = View::new(&scene.camera, width, height);
    let spacing = spacing.max(8);
    let h = height as f32;
    let lw = (0.0025 * h).max(1.0);
    let length = spacing as f32 * 0.8;
    let st = style_of("N");
    let mut y = spacing / 2;
    while y < height {
        let mut x = spacing / 2;
        while x < width {
            let ray = view.ray(x, y);
            if let Some(sp) = crate::render::surface::surface_at(scene, view.eye, &ray) {
                let n = sp.normal.normalize_or_zero();
                if let Some((p0, p1)) = screen_arrow(&view, sp.point, n, length) {
                    if (p1 - p0).length() < lw * 3.0 {
                        dot(&mut pixmap, p0, lw);
                    } else {
                        arrow(&mut pixmap, p0, p1, lw, st);
                    }
                }
            }
            x += spacing;
        }
        y += spacing;
    }
}

fn paint(rgb: [u8; 3]) -> Paint<'static> {
    let mut p = Paint::default();
    p.set_color(Color::from_rgba8(rgb[0], rgb[1], rgb[2], 255));
    p.anti_alias = true;
    p
}

fn stroke(width: f32, dash: &[f32]) -> Stroke {
    let mut s = Stroke {
        width,
        line_cap: LineCap::Round,
        line_join: LineJoin::Round,
        ..Stroke::default()
    };
    if !dash.is_empty() {
        let mut d: Vec<f32> = dash.iter().map(|x| x * width * 1.5).collect();
        if d.len() % 2 == 1 {
            d.extend_from_within(..);
        }
        s.dash = StrokeDash::new(d, 0.0);
    }
    s
}

fn arrow(pm: &mut PixmapMut<'_>, a: Vec2, b: Vec2, lw: f32, st: ArrowStyle) {
    let d = (b - a).normalize_or_zero();
    let head = (lw * 4.5).min((b - a).length() * 0.5);
    let base = b - d * head;
    let perp = Vec2::new(-d.y, d.x) * head * 0.55;
    let mut shaft = PathBuilder::new();
    shaft.move_to(a.x, a.y);
    shaft.line_to(base.x, base.y);
    let mut tri = PathBuilder::new();
    tri.move_to(b.x, b.y);
    tri.line_to(base.x + perp.x, base.y + perp.y);
    tri.line_to(base.x - perp.x, base.y - perp.y);
    tri.close();
    let (Some(shaft), Some(tri)) = (shaft.finish(), tri.finish()) else {
        return;
    };
    let dark = paint([0, 0, 0]);
    pm.stroke_path(
        &shaft,
        &dark,
        &stroke(lw * 2.2, &[]),
        Transform::identity(),
        None,
    );
    pm.stroke_path(
        &tri,
        &dark,
        &stroke(lw * 1.2, &[]),
        Transform::identity(),
        None,
    );
    let c = paint(st.rgb);
    pm.stroke_path(
        &shaft,
        &c,
        &stroke(lw, st.dash),
        Transform::identity(),
        None,
    );
    pm.fill_path(&tri, &c, FillRule::Winding, Transform::identity(), None);
}

fn ring(pm: &mut PixmapMut<'_>, c: Vec2, r: f32, lw: f32, st: ArrowStyle) {
    let Some(path) = PathBuilder::from_circle(c.x, c.y, r) else {
        return;
    };
    pm.stroke_path(
        &path,
        &paint([0, 0, 0]),
        &stroke(lw * 2.2, &[]),
        Transform::identity(),
        None,
    );
    pm.stroke_path(
        &path,
        &paint(st.rgb),
        &stroke(lw, st.dash),
        Transform::identity(),
        None,
    );
}

fn dot(pm: &mut PixmapMut<'_>, c: Vec2, r: f32) {
    let Some(path) = PathBuilder::from_circle(c.x, c.y, r) else {
        return;
    };
    pm.fill_path(
        &path,
        &paint([255, 255, 255]),
        FillRule::Winding,
        Transform::identity(),
        None,
    );
    pm.stroke_path(
        &path,
        &paint([0, 0, 0]),
        &stroke((r * 0.35).max(1.0), &[]),
        Transform::identity(),
        None,
    );
}

/// Strokes of the few glyphs the overlay needs, on a 0..1 (x) by 0..1 (y,
/// down) cell: polylines of points.
fn glyph(c: char) -> &'static [&'static [(f32, f32)]] {
    match c {
        'N' => &[&[(0.0, 1.0), (0.0, 0.0), (0.7, 1.0), (0.7, 0.0)]],
        'V' => &[&[(0.0, 0.0), (0.35, 1.0), (0.7, 0.0)]],
        'L' => &[&[(0.0, 0.0), (0.0, 1.0), (0.6, 1.0)]],
        'R' => &[
            &[
                (0.0, 1.0),
                (0.0, 0.0),
                (0.45, 0.0),
                (0.65, 0.12),
                (0.65, 0.38),
                (0.45, 0.5),
                (0.0, 0.5),
            ],
            &[(0.3, 0.5), (0.7, 1.0)],
        ],
        'H' => &[
            &[(0.0, 0.0), (0.0, 1.0)],
            &[(0.65, 0.0), (0.65, 1.0)],
            &[(0.0, 0.5), (0.65, 0.5)],
        ],
        'S' => &[&[
            (0.65, 0.1),
            (0.5, 0.0),
            (0.15, 0.0),
            (0.0, 0.15),
            (0.0, 0.35),
            (0.15, 0.5),
            (0.5, 0.5),
            (0.65, 0.65),
            (0.65, 0.85),
            (0.5, 1.0),
            (0.15, 1.0),
            (0.0, 0.9),
        ]],
        '0' => &[&[
            (0.12, 0.0),
            (0.43, 0.0),
            (0.55, 0.15),
            (0.55, 0.85),
            (0.43, 1.0),
            (0.12, 1.0),
            (0.0, 0.85),
            (0.0, 0.15),
            (0.12, 0.0),
        ]],
        '1' => &[
            &[(0.1, 0.2), (0.3, 0.0), (0.3, 1.0)],
            &[(0.05, 1.0), (0.55, 1.0)],
        ],
        '2' => &[&[
            (0.0, 0.15),
            (0.15, 0.0),
            (0.45, 0.0),
            (0.6, 0.15),
            (0.6, 0.35),
            (0.0, 1.0),
            (0.6, 1.0),
        ]],
        '3' => &[&[
            (0.0, 0.0),
            (0.6, 0.0),
            (0.25, 0.45),
            (0.6, 0.6),
            (0.6, 0.9),
            (0.5, 1.0),
            (0.0, 1.0),
        ]],
        '4' => &[&[(0.45, 1.0), (0.45, 0.0), (0.0, 0.65), (0.65, 0.65)]],
        '5' => &[&[
            (0.6, 0.0),
            (0.0, 0.0),
            (0.0, 0.45),
            (0.45, 0.45),
            (0.6, 0.6),
            (0.6, 0.85),
            (0.45, 1.0),
            (0.0, 1.0),
        ]],
        '6' => &[&[
            (0.55, 0.0),
            (0.1, 0.3),
            (0.0, 0.7),
            (0.15, 1.0),
            (0.45, 1.0),
            (0.6, 0.8),
            (0.45, 0.5),
            (0.0, 0.6),
        ]],
        '7' => &[&[(0.0, 0.0), (0.6, 0.0), (0.2, 1.0)]],
        '8' => &[&[
            (0.3, 0.5),
            (0.0, 0.3),
            (0.0, 0.1),
            (0.15, 0.0),
            (0.45, 0.0),
            (0.6, 0.1),
            (0.6, 0.3),
            (0.3, 0.5),
            (0.0, 0.7),
            (0.0, 0.9),
            (0.15, 1.0),
            (0.45, 1.0),
            (0.6, 0.9),
            (0.6, 0.7),
            (0.3, 0.5),
        ]],
        '9' => &[&[
            (0.6, 0.4),
            (0.15, 0.5),
            (0.0, 0.3),
            (0.1, 0.0),
            (0.5, 0.0),
            (0.6, 0.3),
            (0.5, 0.7),
            (0.05, 1.0),
        ]],
        'A' => &[
            &[(0.0, 1.0), (0.35, 0.0), (0.7, 1.0)],
            &[(0.12, 0.62), (0.58, 0.62)],
        ],
        'B' => &[
            &[
                (0.0, 0.0),
                (0.0, 1.0),
                (0.5, 1.0),
                (0.65, 0.85),
                (0.65, 0.65),
                (0.5, 0.5),
                (0.0, 0.5),
            ],
            &[
                (0.0, 0.0),
                (0.45, 0.0),
                (0.6, 0.12),
                (0.6, 0.38),
                (0.45, 0.5),
            ],
        ],
        'C' => &[&[
            (0.65, 0.1),
            (0.5, 0.0),
            (0.15, 0.0),
            (0.0, 0.15),
            (0.0, 0.85),
            (0.15, 1.0),
            (0.5, 1.0),
            (0.65, 0.9),
        ]],
        'D' => &[&[
            (0.0, 0.0),
            (0.0, 1.0),
            (0.4, 1.0),
            (0.65, 0.75),
            (0.65, 0.25),
            (0.4, 0.0),
            (0.0, 0.0),
        ]],
        'E' => &[
            &[(0.6, 0.0), (0.0, 0.0), (0.0, 1.0), (0.6, 1.0)],
            &[(0.0, 0.5), (0.45, 0.5)],
        ],
        'F' => &[
            &[(0.6, 0.0), (0.0, 0.0), (0.0, 1.0)],
            &[(0.0, 0.5), (0.45, 0.5)],
        ],
        'G' => &[&[
            (0.65, 0.1),
            (0.5, 0.0),
            (0.15, 0.0),
            (0.0, 0.15),
            (0.0, 0.85),
            (0.15, 1.0),
            (0.5, 1.0),
            (0.65, 0.85),
            (0.65, 0.55),
            (0.35, 0.55),
        ]],
        'I' => &[
            &[(0.3, 0.0), (0.3, 1.0)],
            &[(0.1, 0.0), (0.5, 0.0)],
            &[(0.1, 1.0), (0.5, 1.0)],
        ],
        'J' => &[&[
            (0.6, 0.0),
            (0.6, 0.85),
            (0.45, 1.0),
            (0.15, 1.0),
            (0.0, 0.85),
        ]],
        'K' => &[
            &[(0.0, 0.0), (0.0, 1.0)],
            &[(0.65, 0.0), (0.0, 0.6)],
            &[(0.2, 0.45), (0.65, 1.0)],
        ],
        'M' => &[&[(0.0, 1.0), (0.0, 0.0), (0.4, 0.6), (0.8, 0.0), (0.8, 1.0)]],
        'O' => &[&[
            (0.15, 0.0),
            (0.55, 0.0),
            (0.7, 0.15),
            (0.7, 0.85),
            (0.55, 1.0),
            (0.15, 1.0),
            (0.0, 0.85),
            (0.0, 0.15),
            (0.15, 0.0),
        ]],
        'P' => &[&[
            (0.0, 1.0),
            (0.0, 0.0),
            (0.45, 0.0),
            (0.65, 0.12),
            (0.65, 0.38),
            (0.45, 0.5),
            (0.0, 0.5),
        ]],
        'Q' => &[
            &[
                (0.15, 0.0),
                (0.55, 0.0),
                (0.7, 0.15),
                (0.7, 0.85),
                (0.55, 1.0),
                (0.15, 1.0),
                (0.0, 0.85),
                (0.0, 0.15),
                (0.15, 0.0),
            ],
            &[(0.45, 0.75), (0.75, 1.05)],
        ],
        'T' => &[&[(0.0, 0.0), (0.7, 0.0)], &[(0.35, 0.0), (0.35, 1.0)]],
        'U' => &[&[
            (0.0, 0.0),
            (0.0, 0.85),
            (0.15, 1.0),
            (0.5, 1.0),
            (0.65, 0.85),
            (0.65, 0.0),
        ]],
        'W' => &[&[(0.0, 0.0), (0.2, 1.0), (0.4, 0.4), (0.6, 1.0), (0.8, 0.0)]],
        'X' => &[&[(0.0, 0.0), (0.65, 1.0)], &[(0.65, 0.0), (0.0, 1.0)]],
        'Y' => &[
            &[(0.0, 0.0), (0.35, 0.5), (0.7, 0.0)],
            &[(0.35, 0.5), (0.35, 1.0)],
        ],
        'Z' => &[&[(0.0, 0.0), (0.65, 0.0), (0.0, 1.0), (0.65, 1.0)]],
        '.' => &[&[(0.25, 0.92), (0.25, 1.0)]],
        '-' => &[&[(0.1, 0.55), (0.5, 0.55)]],
        '=' => &[&[(0.1, 0.4), (0.55, 0.4)], &[(0.1, 0.7), (0.55, 0.7)]],
        '/' => &[&[(0.6, 0.0), (0.0, 1.0)]],
        ':' => &[&[(0.25, 0.3), (0.25, 0.38)], &[(0.25, 0.82), (0.25, 0.9)]],
        '(' => &[&[(0.4, 0.0), (0.2, 0.3), (0.2, 0.7), (0.4, 1.0)]],
        ')' => &[&[(0.1, 0.0), (0.3, 0.3), (0.3, 0.7), (0.1, 1.0)]],
        '%' => &[
            &[(0.65, 0.0), (0.0, 1.0)],
            &[(0.1, 0.1), (0.2, 0.1), (0.2, 0.2), (0.1, 0.2), (0.1, 0.1)],
            &[
                (0.45, 0.8),
                (0.55, 0.8),
                (0.55, 0.9),
                (0.45, 0.9),
                (0.45, 0.8),
            ],
        ],
        _ => &[],
    }
}

/// Draws `s` with the stroke font (upper-case letters, digits and a few
/// signs; other characters leave a space), top-left corner at `at`, `size`
/// px high, without subscripts.
pub fn plain_text(pm: &mut PixmapMut<'_>, s: &str, at: Vec2, size: f32, rgb: [u8; 3], lw: f32) {
    let mut pb = PathBuilder::new();
    let mut x = at.x;
    for c in s.chars().map(|c| c.to_ascii_uppercase()) {
        for line in glyph(c) {
            for (j, &(gx, gy)) in line.iter().enumerate() {
                let (px, py) = (x + gx * size, at.y + gy * size);
                if j == 0 {
                    pb.move_to(px, py);
                } else {
                    pb.line_to(px, py);
                }
            }
        }
        x += size
            * if matches!(c, 'M' | 'W') {
                1.05
            } else if matches!(c, '.' | ':' | 'I' | '1') {
                0.6
            } else {
                0.9
            };
    }
    let Some(path) = pb.finish() else {
        return;
    };
    pm.stroke_path(
        &path,
        &paint(rgb),
        &stroke(lw, &[]),
        Transform::identity(),
        None,
    );
}

/// Draws `s` with the stroke font, top-left corner at `at`, `size` px high.
pub fn text(pm: &mut PixmapMut<'_>, s: &str, at: Vec2, size: f32, rgb: [u8; 3], lw: f32) {
    let mut pb = PathBuilder::new();
    let mut x = at.x;
    for (i, c) in s.chars().enumerate() {
        // Subscript digits after the letter.
        let (scale, dy) = if i > 0 && c.is_ascii_digit() {
            (0.65, size * 0.45)
        } else {
            (1.0, 0.0)
        };
        let sz = size * scale;
        for line in glyph(c) {
            for (j, &(gx, gy)) in line.iter().enumerate() {
                let (px, py) = (x + gx * sz, at.y + dy + gy * sz);
                if j == 0 {
                    pb.move_to(px, py);
                } else {
                    pb.line_to(px, py);
                }
            }
        }
        x += sz * 0.95;
    }
    let Some(path) = pb.finish() else {
        return;
    };
    pm.stroke_path(
        &path,
        &paint([0, 0, 0]),
        &stroke(lw * 2.6, &[]),
        Transform::identity(),
        None,
    );
    pm.stroke_path(
        &path,
        &paint(rgb),
        &stroke(lw, &[]),
        Transform::identity(),
        None,
    );
}
