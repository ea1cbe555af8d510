//! Quiz exports: Moodle XML, GIFT and JSON, with pictures embedded as PNG.
//!
//! * Moodle XML: `multichoice` questions (single answer) and `numerical`
//!   questions with a tolerance; pictures are attached as base64 files and
//!   referenced with `@@PLUGINFILE@@`, which is how Moodle embeds images.
//! * GIFT: `{=right ~wrong}` and `{#value:tolerance}`; pictures as HTML
//!   images with `data:` URLs.
//! * JSON: every question's structured data (kind, prompt, choices, the
//!   asked quantity, the correct answer and tolerance, the scene as scene
//!   TOML and, for numeric questions, the probed point).

use crate::lesson::misconception;
use crate::lesson::quiz::{Answer, Question};
use crate::render;

/// A picture could not be encoded as PNG. Its `Display` is the message.
#[derive(Debug)]
pub struct EncodeError(pub image::ImageError);

impl std::fmt::Display for EncodeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "cannot encode PNG: {}", self.0)
    }
}

impl std::error::Error for EncodeError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        Some(&self.0)
    }
}

/// Why a quiz export failed: a picture, or the JSON writer.
#[derive(Debug)]
pub enum ExportError {
    /// A question's picture could not be encoded.
    Picture(EncodeError),
    /// The JSON could not be written.
    Json(serde_json::Error),
}

impl From<EncodeError> for ExportError {
    fn from(e: EncodeError) -> Self {
        Self::Picture(e)
    }
}

impl std::fmt::Display for ExportError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Picture(e) => e.fmt(f),
            Self::Json(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for ExportError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Picture(e) => Some(e),
            Self::Json(e) => Some(e),
        }
    }
}

/// Picture size in exports.
pub const PICTURE_SIZE: (u32, u32) = (320, 240);

/// The pixels of a question's picture (RGBA8 at [`PICTURE_SIZE`]): the
/// scene as [`render::render`] draws it, `[quality]` and all (the picture a
/// student would see in the app), or with the deliberate mistake of
/// `lesson::misconception`, whose renderer takes one sample at each pixel
/// centre on purpose (it shows one formula changed, nothing else).
#[must_use]
pub fn picture_rgba(p: &crate::lesson::quiz::Picture) -> Vec<u8> {
    let (w, h) = PICTURE_SIZE;
    match p.bug {
        Some(bug) => misconception::render(&p.scene, w, h, bug),
        None => render::render(&p.scene, w, h).rgba,
    }
}

/// PNG bytes of RGBA8 pixels.
///
/// # Errors
/// When encoding fails.
pub fn png_bytes(width: u32, height: u32, rgba: &[u8]) -> Result<Vec<u8>, EncodeError> {
    let mut out = std::io::Cursor::new(Vec::new());
    image::write_buffer_with_format(
        &mut out,
        rgba,
        width,
        height,
        image::ExtendedColorType::Rgba8,
        image::ImageFormat::Png,
    )
    .map_err(EncodeError)?;
    Ok(out.into_inner())
}

/// Standard base64 (RFC 4648, with padding).
#[must_use]
pub fn base64(data: &[u8]) -> String {
    const T: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::with_capacity(data.len().div_ceil(3) * 4);
    for chunk in data.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for i in 0..4 {
            if i <= chunk.len() {
                s.push(T[((n >> (18 - 6 * i)) & 63) as usize] as char);
            } else {
                s.push('=');
            }
        }
    }
    s
}

fn pictures_png(q: &Question) -> Result<Vec<Vec<u8>>, EncodeError> {
    let (w, h) = PICTURE_SIZE;
    q.pictures
        .iter()
        .map(|p| png_bytes(w, h, &picture_rgba(p)))
        .collect()
}

pub(crate) fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn html_body(q: &Question, img: &dyn Fn(usize) -> String) -> String {
    let mut h = format!("<p>{}</p>", xml_escape(&q.prompt));
    if let Some(c) = &q.code {
        h += &format!("<pre>{}</pre>", xml_escape(c));
    }
    for i in 0..q.pictures.len() {
        // Named as the prompt names them, in whatever layout the
        // platform gives the pictures.
        h += &format!("<p><b>Picture {}</b></p>", char::from(b'A' + i as u8));
        h += &img(i);
    }
    h
}

/// Moodle XML for `questions`.
///
/// # Errors
/// When a picture cannot be encoded.
pub fn moodle_xml(questions: &[Question]) -> Result<String, ExportError> {
    let mut s = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<quiz>\n");
    for q in questions {
        let qtype = match q.answer {
            Answer::Choice(_) => "multichoice",
            Answer::Number { .. } => "numerical",
            // Clicking a point needs the app; LMS exports leave it out.
            Answer::Point { .. } => continue,
        };
        let pngs = pictures_png(q)?;
        let file = |i: usize| format!("lightlab-q{}-{}.png", q.number, i + 1);
        let body = html_body(q, &|i| {
            format!(
                "<p><img src=\"@@PLUGINFILE@@/{}\" alt=\"picture {}\"/></p>",
                file(i),
                i + 1
            )
        });
        s += &format!("  <question type=\"{qtype}\">\n");
        s += &format!(
            "    <name><text>Light Lab {} {}</text></name>\n",
            q.kind.name(),
            q.number
        );
        s +=
            &format!("    <questiontext format=\"html\">\n      <text><![CDATA[{body}]]></text>\n");
        for (i, png) in pngs.iter().enumerate() {
            s += &format!(
                "      <file name=\"{}\" path=\"/\" encoding=\"base64\">{}</file>\n",
                file(i),
                base64(png)
            );
        }
        s += "    </questiontext>\n";
        s += &format!(
            "    <generalfeedback format=\"html\"><text><![CDATA[<pre>{}</pre>]]></text></generalfeedback>\n",
            xml_escape(&q.solution)
        );
        match &q.answer {
            Answer::Choice(right) => {
                s += "    <single>true</single>\n    <shuffleanswers>true</shuffleanswers>\n    <answernumbering>abc</answernumbering>\n";
                for (i, c) in q.choices.iter().enumerate() {
                    let fraction = if i == *right { 100 } else { 0 };
                    s += &format!(
                        "    <answer fraction=\"{fraction}\" format=\"html\"><text>{}</text></answer>\n",
                        xml_escape(c)
                    );
                }
            }
            Answer::Number { value, tolerance } => {
                s += &format!(
                    "    <answer fraction=\"100\"><text>{value:.4}</text><tolerance>{tolerance}</tolerance></answer>\n"
                );
            }
            Answer::Point { .. } => {}
        }
        s += "  </question>\n";
    }
    s += "</quiz>\n";
    Ok(s)
}

pub(crate) fn gift_escape(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        if matches!(c, '~' | '=' | '#' | '{' | '}' | ':') {
            o.push('\\');
        }
        o.push(c);
    }
    o
}

/// GIFT for `questions`.
///
/// # Errors
/// When a picture cannot be encoded.
pub fn gift(questions: &[Question]) -> Result<String, ExportError> {
    let mut s = String::new();
    for q in questions {
        if matches!(q.answer, Answer::Point { .. }) {
            continue;
        }
        let pngs = pictures_png(q)?;
        let body = html_body(q, &|i| {
            pngs.get(i).map_or(String::new(), |png| {
                format!(
                    "<p><img src=\"data:image/png;base64,{}\" alt=\"picture {}\"/></p>",
                    base64(png),
                    char::from(b'A' + i as u8)
                )
            })
        });
        s += &format!(
            "::Light Lab {} {}::[html]{} {{\n",
            q.kind.name(),
            q.number,
            gift_escape(&body)
        );
        // Feedback: each answer's own line after `#`, and the worked
        // solution as the general feedback (`####`).
        match &q.answer {
            Answer::Choice(right) => {
                let right_text = q.choices.get(*right).cloned().unwrap_or_default();
                for (i, c) in q.choices.iter().enumerate() {
                    let (mark, fb) = if i == *right {
                        ('=', "Right.".to_string())
                    } else {
                        ('~', format!("No: it is {right_text}."))
                    };
                    s += &format!("  {mark}{}#{}\n", gift_escape(c), gift_escape(&fb));
                }
            }
            Answer::Number { value, tolerance } => {
                s += &format!(
                    "  #{value:.4}:{tolerance:.4}#{}\n",
                    gift_escape(&format!("Right: {value:.4}."))
                );
            }
            Answer::Point { .. } => {}
        }
        s += &format!(
            "  ####{}\n",
            gift_escape(&xml_escape(&q.solution).replace('\n', "<br>"))
        );
        s += "}\n\n";
    }
    Ok(s)
}

/// JSON with every question's structured data.
///
/// # Errors
/// When serialization fails.
pub fn json(questions: &[Question], seed: u64) -> Result<String, ExportError> {
    let items: Vec<serde_json::Value> = questions
        .iter()
        .map(|q| {
            let mut v = serde_json::to_value(q).unwrap_or(serde_json::Value::Null);
            if let Some(o) = v.as_object_mut() {
                let mut scenes: Vec<String> = q
                    .pictures
                    .iter()
                    .map(|p| super::scene_to_toml(&p.scene))
                    .collect();
                // A numeric item carries the scene its key is computed in,
                // and the pixel and image size it is probed at.
                if let Some(sc) = &q.scene {
                    scenes.push(super::scene_to_toml(sc));
                }
                o.insert("scenes".into(), serde_json::json!(scenes));
                if let Some(p) = &q.probe {
                    o.insert("point".into(), serde_json::json!(p.point));
                    o.insert("normal".into(), serde_json::json!(p.normal));
                    o.insert("pixel".into(), serde_json::json!(p.pixel));
                    o.insert("size".into(), serde_json::json!(p.size));
                }
            }
            v
        })
        .collect();
    serde_json::to_string_pretty(&serde_json::json!({ "seed": seed, "questions": items }))
        .map_err(ExportError::Json)
}
