//! The error-versus-time plot of `lightlab bench accuracy --plot`, drawn
//! with tiny-skia: time (ms) across, RMSE up, both on log scales, one point
//! per setting, each knob's Pareto front joined by a line.

use crate::accuracy::{Report, on_pareto_front};
use crate::overlay::plain_text;
use glam::Vec2;
use tiny_skia::{Color, FillRule, Paint, PathBuilder, Pixmap, Stroke, Transform};

/// Colours per knob (Okabe-Ito).
const KNOB_COLOURS: [[u8; 3]; 4] = [[0, 114, 178], [230, 159, 0], [0, 158, 115], [204, 121, 167]];

fn paint(rgb: [u8; 3]) -> Paint<'static> {
    let mut p = Paint::default();
    p.set_color(Color::from_rgba8(rgb[0], rgb[1], rgb[2], 255));
    p.anti_alias = true;
    p
}

fn line(pm: &mut Pixmap, a: Vec2, b: Vec2, rgb: [u8; 3], w: f32) {
    let mut pb = PathBuilder::new();
    pb.move_to(a.x, a.y);
    pb.line_to(b.x, b.y);
    if let Some(p) = pb.finish() {
        let s = Stroke {
            width: w,
            ..Stroke::default()
        };
        pm.stroke_path(&p, &paint(rgb), &s, Transform::identity(), None);
    }
}

/// Draws the plot of `report` as an RGBA8 image of `w` x `h`.
#[must_use]
pub fn accuracy_plot(report: &Report, w: u32, h: u32) -> Option<Vec<u8>> {
    let mut pm = Pixmap::new(w, h)?;
    pm.fill(Color::from_rgba8(255, 255, 255, 255));
    let (wf, hf) = (w as f32, h as f32);
    let (left, right, top, bottom) = (80.0, wf - 30.0, 40.0, hf - 60.0);
    let rows = &report.rows;
    // Log ranges; a zero error is drawn at the bottom edge.
    let floor = 1e-5f64;
    let xs: Vec<f64> = rows.iter().map(|r| r.ms.median.max(1e-3).log10()).collect();
    let ys: Vec<f64> = rows
        .iter()
        .map(|r| r.error.rmse.max(floor).log10())
        .collect();
    let (x0, x1) = bounds(&xs);
    let (y0, y1) = bounds(&ys);
    let to = |x: f64, y: f64| {
        Vec2::new(
            left + ((x - x0) / (x1 - x0)) as f32 * (right - left),
            bottom - ((y - y0) / (y1 - y0)) as f32 * (bottom - top),
        )
    };
    let grey = [90, 90, 90];
    // Axes and decade ticks.
    line(
        &mut pm,
        Vec2::new(left, bottom),
        Vec2::new(right, bottom),
        grey,
        1.5,
    );
    line(
        &mut pm,
        Vec2::new(left, bottom),
        Vec2::new(left, top),
        grey,
        1.5,
    );
    for d in (x0.floor() as i32)..=(x1.ceil() as i32) {
        let x = f64::from(d);
        if x < x0 || x > x1 {
            continue;
        }
        let p = to(x, y0);
        line(&mut pm, p, p + Vec2::new(0.0, 6.0), grey, 1.0);
        plain_text(
            &mut pm.as_mut(),
            &decade(d),
            p + Vec2::new(-12.0, 10.0),
            11.0,
            grey,
            1.2,
        );
    }
    for d in (y0.floor() as i32)..=(y1.ceil() as i32) {
        let y = f64::from(d);
        if y < y0 || y > y1 {
            continue;
        }
        let p = to(x0, y);
        line(&mut pm, p, p - Vec2::new(6.0, 0.0), grey, 1.0);
        plain_text(
            &mut pm.as_mut(),
            &decade(d),
            p - Vec2::new(58.0, 6.0),
            11.0,
            grey,
            1.2,
        );
    }
    plain_text(
        &mut pm.as_mut(),
        "TIME PER FRAME (MS)",
        Vec2::new(wf / 2.0 - 90.0, hf - 28.0),
        13.0,
        [0, 0, 0],
        1.4,
    );
    plain_text(
        &mut pm.as_mut(),
        "RMSE",
        Vec2::new(10.0, top - 28.0),
        13.0,
        [0, 0, 0],
        1.4,
    );
    // Points, labels, and the Pareto front of each knob.
    let mut knobs: Vec<&str> = Vec::new();
    for r in rows {
        if !knobs.contains(&r.knob) {
            knobs.push(r.knob);
        }
    }
    for (k, knob) in knobs.iter().enumerate() {
        let rgb = KNOB_COLOURS[k % KNOB_COLOURS.len()];
        let mut front: Vec<(f64, Vec2)> = Vec::new();
        for (i, r) in rows.iter().enumerate().filter(|(_, r)| r.knob == *knob) {
            let p = to(xs[i], ys[i]);
            if on_pareto_front(rows, i) {
                front.push((xs[i], p));
            }
            if let Some(c) = PathBuilder::from_circle(p.x, p.y, if r.current { 7.0 } else { 5.0 }) {
                pm.fill_path(
                    &c,
                    &paint(rgb),
                    FillRule::Winding,
                    Transform::identity(),
                    None,
                );
            }
            plain_text(
                &mut pm.as_mut(),
                &r.setting,
                p + Vec2::new(8.0, -16.0),
                11.0,
                rgb,
                1.3,
            );
        }
        front.sort_by(|a, b| a.0.total_cmp(&b.0));
        for pair in front.windows(2) {
            line(&mut pm, pair[0].1, pair[1].1, rgb, 2.0);
        }
        plain_text(
            &mut pm.as_mut(),
            knob,
            Vec2::new(right - 130.0, top + 18.0 * k as f32),
            12.0,
            rgb,
            1.4,
        );
    }
    Some(pm.data().to_vec())
}

fn bounds(v: &[f64]) -> (f64, f64) {
    let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if !lo.is_finite() || !hi.is_finite() {
        return (0.0, 1.0);
    }
    let pad = ((hi - lo) * 0.1).max(0.1);
    (lo - pad, hi + pad)
}

fn decade(d: i32) -> String {
    if (-2..=3).contains(&d) {
        let v = 10f64.powi(d);
        if d < 0 {
            format!("{v}")
        } else {
            format!("{}", v as i64)
        }
    } else {
        format!("1E{d}")
    }
}
