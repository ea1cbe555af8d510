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

/// An axis-aligned box in image pixels (labels, arrow heads, glyphs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Box2 {
    /// Top-left corner.
    pub min: Vec2,
    /// Bottom-right corner.
    pub max: Vec2,
}

impl Box2 {
    /// The box of `size` with its top-left corner at `min`.
    #[must_use]
    pub fn at(min: Vec2, size: Vec2) -> Self {
        Self {
            min,
            max: min + size,
        }
    }

    /// The square of half-side `r` around `c`.
    #[must_use]
    pub fn around(c: Vec2, r: f32) -> Self {
        Self {
            min: c - Vec2::splat(r),
            max: c + Vec2::splat(r),
        }
    }

    /// Whether the two boxes overlap (touching edges do not count).
    #[must_use]
    pub fn intersects(&self, o: &Box2) -> bool {
        self.min.x < o.max.x && o.min.x < self.max.x && self.min.y < o.max.y && o.min.y < self.max.y
    }

    /// Whether the box lies inside `outer`.
    #[must_use]
    pub fn inside(&self, outer: &Box2) -> bool {
        self.min.x >= outer.min.x
            && self.min.y >= outer.min.y
            && self.max.x <= outer.max.x
            && self.max.y <= outer.max.y
    }
}

/// The size of `s` drawn by [`text`] at `size` px with line width `lw`
/// (subscript digits included, and the dark outline).
#[must_use]
pub fn label_extent(s: &str, size: f32, lw: f32) -> Vec2 {
    let mut w = 0.0;
    let mut sub = false;
    for (i, c) in s.chars().enumerate() {
        let scale = if i > 0 && c.is_ascii_digit() {
            sub = true;
            0.65
        } else {
            1.0
        };
        w += size * scale * 0.95;
    }
    let h = if sub { size * 1.1 } else { size };
    Vec2::new(w, h) + Vec2::splat(lw * 2.6)
}

/// One vector of the overlay, laid out: where its arrow runs on screen and
/// where its label sits.
#[derive(Clone, Debug, PartialEq)]
pub struct PlacedArrow {
    /// "N", "V", "L1", ...
    pub label: String,
    /// Where the arrow starts (S on screen).
    pub p0: Vec2,
    /// Where it ends.
    pub p1: Vec2,
    /// True when the vector points (almost) at or away from the camera and
    /// is drawn as a ring around S.
    pub ring: bool,
    /// The label's box (top-left corner is where [`text`] draws it).
    pub label_box: Box2,
}

/// The overlay of a probe, laid out in a `width` x `height` image.
#[derive(Clone, Debug, PartialEq)]
pub struct ProbeLayout {
    /// S on screen.
    pub s: Vec2,
    /// Line width, label height (px).
    pub line_width: f32,
    /// The label height in pixels.
    pub label_size: f32,
    /// The arrows.
    pub arrows: Vec<PlacedArrow>,
    /// What labels must not cover: S and its ring, every arrow head, and
    /// the `obstacles` given (the light glyphs and their captions).
    pub keep_clear: Vec<Box2>,
}

/// Lays out the probe's arrows and labels (no drawing): labels never
/// overlap each other, an arrow head, S, or any of `obstacles` (boxes in
/// image pixels, e.g. the light glyphs), and stay inside the image.
///
/// Each label tries positions around its arrow's tip, nearest first (on
/// from the tip along the arrow, then to either side, then further out);
/// when none is free, it goes to the first free slot of a column along the
/// image's left or right edge (the arrow's colour and letter still tie it
/// to its arrow).
#[must_use]
pub fn layout_probe(
    width: u32,
    height: u32,
    scene: &Scene,
    probe: &Probe,
    opt: &OverlayOptions,
    obstacles: &[Box2],
) -> Option<ProbeLayout> {
    let point = probe.point?;
    let view = View::new(&scene.camera, width, height);
    let h = height as f32;
    let lw = (opt.line_width * h).max(1.5);
    let length = (opt.arrow_length * h).max(20.0);
    let label = (opt.label_size * h).max(9.0);
    let s = Vec3::from(point);
    let s2 = view.project(s)?;
    let mut all = arrows(probe);
    if opt.tangents
        && let Some(crate::probe::NormalDerivation::Parametric { du, dv, .. }) =
            &probe.normal_derivation
    {
        for (name, t) in [("PU", du), ("PV", dv)] {
            let d = glam::DVec3::from_array(*t).normalize_or_zero().as_vec3();
            if d != Vec3::ZERO {
                all.push(Arrow {
                    label: name.into(),
                    dir: d,
                });
            }
        }
    }
    let bounds = Box2 {
        min: Vec2::ZERO,
        max: Vec2::new(width as f32, h),
    };
    let mut geometry = Vec::new();
    let mut keep_clear: Vec<Box2> = obstacles.to_vec();
    keep_clear.push(Box2::around(s2, lw * 4.5));
    for a in all {
        let Some((p0, p1)) = screen_arrow(&view, s, a.dir, length) else {
            continue;
        };
        let ring = (p1 - p0).length() < lw * 4.0;
        if !ring {
            keep_clear.push(Box2::around(p1, lw * 3.0));
        }
        geometry.push((a.label, p0, p1, ring));
    }
    let mut placed: Vec<Box2> = Vec::new();
    let mut out = Vec::new();
    // A column along each side for labels that find no room at their tip.
    let mut column = [lw * 2.0; 2];
    for (name, p0, p1, ring) in geometry {
        let size = label_extent(&name, label, lw * 0.9);
        let tip = if ring {
            p0 + Vec2::new(lw * 3.5, -lw * 3.5)
        } else {
            p1
        };
        let dir = (p1 - p0).normalize_or(Vec2::new(1.0, -1.0).normalize());
        let side = Vec2::new(-dir.y, dir.x);
        let free = |b: &Box2| {
            b.inside(&bounds)
                && placed.iter().all(|o| !o.intersects(b))
                && keep_clear.iter().all(|o| !o.intersects(b))
        };
        let mut chosen = None;
        'search: for reach in [0.7f32, 1.3, 2.0, 3.0] {
            let r = reach * label.max(size.x * 0.6);
            for off in [
                dir,
                dir + side,
                dir - side,
                side,
                -side,
                -dir + side,
                -dir - side,
                -dir,
            ] {
                let c = tip + off.normalize_or_zero() * r;
                let b = Box2::at(c - size * 0.5, size);
                if free(&b) {
                    chosen = Some(b);
                    break 'search;
                }
            }
        }
        let chosen = chosen.unwrap_or_else(|| {
            // The edge column on the tip's side, then the other one.
            let right = tip.x > bounds.max.x * 0.5;
            let mut found = None;
            for k in [usize::from(right), usize::from(!right)] {
                while column[k] + size.y < bounds.max.y {
                    let x = if k == 1 {
                        bounds.max.x - size.x - lw * 2.0
                    } else {
                        lw * 2.0
                    };
                    let b = Box2::at(Vec2::new(x, column[k]), size);
                    column[k] += size.y * 0.5;
                    if free(&b) {
                        found = Some(b);
                        break;
                    }
                }
                if found.is_some() {
                    break;
                }
            }
            // No room at all (an image smaller than its labels): the
            // top-left corner, clamped into the picture.
            found.unwrap_or(Box2::at(Vec2::ZERO, size))
        });
        placed.push(chosen);
        out.push(PlacedArrow {
            label: name,
            p0,
            p1,
            ring,
            label_box: chosen,
        });
    }
    Some(ProbeLayout {
        s: s2,
        line_width: lw,
        label_size: label,
        arrows: out,
        keep_clear,
    })
}

/// A light's glyph over the picture: a bulb where a point light is, a sun
/// where a directional light comes from, at the border (pointing the way)
/// when it is off screen; and its caption.
#[derive(Clone, Debug, PartialEq)]
pub struct LightMark {
    /// The light's index in the scene.
    pub index: usize,
    /// True for a directional light (a sun), false for a point light.
    pub sun: bool,
    /// The glyph's centre, image pixels.
    pub center: Vec2,
    /// True when the light itself is outside the picture.
    pub off_screen: bool,
    /// "bulb 2", "sun 1", "bulb 2 (off screen)".
    pub caption: String,
    /// Where the caption goes (top-left corner = where it is drawn).
    pub caption_box: Box2,
    /// The glyph's radius (a sun's rays included), pixels.
    pub radius: f32,
}

impl LightMark {
    /// The glyph's box.
    #[must_use]
    pub fn glyph_box(&self) -> Box2 {
        Box2::around(self.center, self.radius)
    }
}

/// Lays out the light glyphs of `scene` over a `width` x `height` image,
/// `scale` pixels to the UI point (glyphs 7 points in radius, captions 14
/// points high): each caption beside its glyph, towards the inside of the
/// picture, and off every glyph and every caption placed before it.
#[must_use]
pub fn light_marks(scene: &Scene, width: u32, height: u32, scale: f32) -> Vec<LightMark> {
    let view = View::new(&scene.camera, width, height);
    let (w, h) = (width as f32, height as f32);
    let bounds = Box2 {
        min: Vec2::ZERO,
        max: Vec2::new(w, h),
    };
    let inset = 16.0 * scale;
    let mut out: Vec<LightMark> = Vec::new();
    for (i, l) in scene.lights.iter().enumerate() {
        if !l.enabled {
            continue;
        }
        let (at, toward, sun) = match l.kind {
            crate::scene::LightKind::Point { position, .. } => {
                (position, position - scene.camera.target, false)
            }
            crate::scene::LightKind::Directional { direction } => {
                let toward = -direction.normalize_or_zero();
                (scene.camera.target + toward * 1e4, toward, true)
            }
            crate::scene::LightKind::Ambient => continue,
        };
        let projected = view.project(at).filter(|p| {
            p.x >= 8.0 * scale
                && p.y >= 8.0 * scale
                && p.x <= w - 8.0 * scale
                && p.y <= h - 8.0 * scale
        });
        let (center, off) = match projected {
            Some(p) => (p, false),
            None => {
                let d = Vec2::new(toward.dot(view.right), -toward.dot(view.up)).normalize_or_zero();
                if d == Vec2::ZERO {
                    continue;
                }
                let half = Vec2::new((w * 0.5 - inset).max(1.0), (h * 0.5 - inset).max(1.0));
                let k = (half.x / d.x.abs().max(1e-6)).min(half.y / d.y.abs().max(1e-6));
                (Vec2::new(w * 0.5, h * 0.5) + d * k, true)
            }
        };
        let radius = if sun { 14.0 * scale } else { 8.0 * scale };
        let name = if sun { "sun" } else { "bulb" };
        let caption = if off && !sun {
            format!("{name} {i} (off screen)")
        } else {
            format!("{name} {i}")
        };
        out.push(LightMark {
            index: i,
            sun,
            center,
            off_screen: off,
            caption,
            caption_box: Box2::around(center, 0.0),
            radius,
        });
    }
    // The captions, once every glyph is known: off all glyphs and off the
    // captions placed before.
    let glyphs: Vec<Box2> = out.iter().map(LightMark::glyph_box).collect();
    let mut captions: Vec<Box2> = Vec::new();
    for m in &mut out {
        let center = m.center;
        let size = Vec2::new(m.caption.chars().count() as f32 * 7.4 * scale, 16.0 * scale);
        let inward = Vec2::new(
            if center.x > w * 0.5 { -1.0 } else { 1.0 },
            if center.y > h * 0.5 { -1.0 } else { 1.0 },
        );
        let gap = m.radius + 3.0 * scale;
        let near_x = if inward.x > 0.0 { gap } else { -gap - size.x };
        let far_x = if inward.x > 0.0 { -gap - size.x } else { gap };
        let near_y = if inward.y > 0.0 { gap } else { -gap - size.y };
        let far_y = if inward.y > 0.0 { -gap - size.y } else { gap };
        let candidates = [
            // beside, towards the inside; then under or over; then the other side
            Vec2::new(near_x, -size.y * 0.5),
            Vec2::new(-size.x * 0.5, near_y),
            Vec2::new(near_x, near_y),
            Vec2::new(-size.x * 0.5, far_y),
            Vec2::new(far_x, -size.y * 0.5),
        ];
        let free = |b: &Box2| {
            b.inside(&bounds)
                && glyphs.iter().all(|t| !t.intersects(b))
                && captions.iter().all(|t| !t.intersects(b))
        };
        let mut chosen = Box2::at(center + candidates[0], size);
        'search: for push in [0.0f32, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0] {
            for c in candidates {
                let b = Box2::at(center + c + Vec2::new(0.0, push * size.y * inward.y), size);
                if free(&b) {
                    chosen = b;
                    break 'search;
                }
            }
        }
        m.caption_box = chosen;
        captions.push(chosen);
    }
    out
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
    draw_probe_avoiding(rgba, width, height, scene, probe, opt, &[]);
}

/// [`draw_probe`], with labels kept off `obstacles` (the light glyphs the
/// app draws over the picture).
pub fn draw_probe_avoiding(
    rgba: &mut [u8],
    width: u32,
    height: u32,
    scene: &Scene,
    probe: &Probe,
    opt: &OverlayOptions,
    obstacles: &[Box2],
) {
    let Some(layout) = layout_probe(width, height, scene, probe, opt, obstacles) else {
        return;
    };
    // Drawn in place: the frame is opaque, so its bytes are already the
    // premultiplied RGBA that the rasterizer works on.
    let Some(mut pixmap) = PixmapMut::from_bytes(rgba, width, height) else {
        return;
    };
    let lw = layout.line_width;
    for a in &layout.arrows {
        let st = style_of(&a.label);
        if a.ring {
            // Pointing at (or away from) the camera: a ring around S, the
            // drawing convention for a vector coming out of the page.
            ring(&mut pixmap, a.p0, lw * 3.0, lw, st);
        } else {
            arrow(&mut pixmap, a.p0, a.p1, lw, st);
        }
    }
    for a in &layout.arrows {
        let st = style_of(&a.label);
        let at = a.label_box.min + Vec2::splat(lw * 0.9 * 1.3);
        text(
            &mut pixmap,
            &a.label,
            at,
            layout.label_size,
            st.rgb,
            lw * 0.9,
        );
    }
    dot(&mut pixmap, layout.s, lw * 1.6);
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
            if let Some(sp) = crate::pixel::surface::surface_at(scene, view.eye, &ray) {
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
