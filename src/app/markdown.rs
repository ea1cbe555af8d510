//! A small Markdown renderer for lesson texts: `#` headings, `-` lists,
//! paragraphs, `**bold**`, `*italics*` and `` `code` ``. That is all a lesson needs, and
//! it keeps the formulas (written in Unicode: θ, φ, ·, ², −) readable.

use egui::text::LayoutJob;
use egui::{Color32, FontId, TextFormat, Ui};

/// Lays out one line of inline Markdown (bold and code spans).
fn inline(ui: &Ui, text: &str, size: f32, strong: bool) -> LayoutJob {
    let mut job = LayoutJob::default();
    let base = ui.visuals().text_color();
    let bright = ui.visuals().strong_text_color();
    let mut bold = strong;
    let mut code = false;
    let mut italics = false;
    let mut buf = String::new();
    let flush = |job: &mut LayoutJob, buf: &mut String, bold: bool, code: bool, italics: bool| {
        if buf.is_empty() {
            return;
        }
        let fmt = TextFormat {
            font_id: if code {
                FontId::monospace(size * 0.95)
            } else {
                FontId::proportional(size)
            },
            color: if bold || code { bright } else { base },
            background: if code {
                Color32::from_black_alpha(60)
            } else {
                Color32::TRANSPARENT
            },
            italics,
            ..Default::default()
        };
        job.append(buf, 0.0, fmt);
        buf.clear();
    };
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        if c == '`' {
            flush(&mut job, &mut buf, bold, code, italics);
            code = !code;
        } else if c == '*' && chars.peek() == Some(&'*') && !code {
            chars.next();
            flush(&mut job, &mut buf, bold, code, italics);
            bold = !bold;
        } else if c == '*' && !code {
            // A single star: *italics* (a lone star between spaces, as in
            // "2 * 3", is kept as it is).
            let opens = !italics && chars.peek().is_some_and(|n| !n.is_whitespace());
            let closes = italics && !buf.ends_with(char::is_whitespace);
            if opens || closes {
                flush(&mut job, &mut buf, bold, code, italics);
                italics = !italics;
            } else {
                buf.push(c);
            }
        } else {
            buf.push(c);
        }
    }
    flush(&mut job, &mut buf, bold, code, italics);
    job.wrap.max_width = ui.available_width();
    job
}

/// Shows `text` as Markdown.
pub fn show(ui: &mut Ui, text: &str, scale: f32) {
    let body = 14.0 * scale;
    let mut para = String::new();
    let end_para = |ui: &mut Ui, para: &mut String| {
        if !para.trim().is_empty() {
            let job = inline(ui, para.trim(), body, false);
            ui.label(job);
            ui.add_space(4.0);
        }
        para.clear();
    };
    for line in text.lines() {
        let t = line.trim_end();
        if let Some(h) = t.strip_prefix("# ") {
            end_para(ui, &mut para);
            let job = inline(ui, h, body * 1.35, true);
            ui.label(job);
            ui.add_space(4.0);
        } else if let Some(h) = t.strip_prefix("## ") {
            end_para(ui, &mut para);
            let job = inline(ui, h, body * 1.15, true);
            ui.label(job);
        } else if let Some(item) = t.trim_start().strip_prefix("- ") {
            end_para(ui, &mut para);
            ui.horizontal_wrapped(|ui| {
                ui.label("•");
                let job = inline(ui, item, body, false);
                ui.label(job);
            });
        } else if t.trim().is_empty() {
            end_para(ui, &mut para);
        } else {
            if !para.is_empty() {
                para.push(' ');
            }
            para.push_str(t.trim());
        }
    }
    end_para(ui, &mut para);
}
