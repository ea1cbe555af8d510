//! Worksheets out: a printable sheet with its answer key (Markdown or a
//! self-contained HTML page that prints on A4 or Letter), and GIFT items
//! for Moodle with feedback that names the usual mistakes.
//!
//! Only text is produced here; the command line writes it to a file or to
//! standard output.

use super::quiz::{gift_escape, xml_escape};
use crate::lesson::worksheet::{Sheet, Step, StepId, Value};

/// The rule for accepted answers, as the sheets state it.
const ACCEPTED: &str = "Answers within 1 % (at least 0.002; the byte within 1) are accepted.";

/// How to enter a step: "3 components" or "a number".
fn entry(step: &Step) -> &'static str {
    if step.id.is_vector() {
        "3 components"
    } else if step.id == StepId::Byte {
        "a whole number"
    } else {
        "a number"
    }
}

/// The sheets as Markdown: for each, the given numbers and a table to fill
/// in; with `key`, an answer key after all the sheets (each step's value,
/// its working, and the values the usual mistakes give).
#[must_use]
pub fn markdown(sheets: &[Sheet], key: bool) -> String {
    let mut s = String::new();
    for sheet in sheets {
        s += &format!("# Light Lab worksheet {}\n\n", sheet.seed);
        s += "The lecture's computation at a surface point S, by hand. Given:\n\n";
        for g in &sheet.given {
            s += &format!("- {g}\n");
        }
        s += "\nCompute, in this order, to 4 decimals (a vector as its three components). ";
        s += ACCEPTED;
        s += "\n\n| # | Compute | Answer |\n|---|---|---|\n";
        for (i, step) in sheet.steps.iter().enumerate() {
            // (A bar inside a cell would end it: |P − S| is escaped.)
            s += &format!(
                "| {} | {} ({}) | |\n",
                i + 1,
                step.prompt.replace('|', "\\|"),
                entry(step)
            );
        }
        s += "\n";
    }
    if key {
        for sheet in sheets {
            s += &format!("# Answer key, worksheet {}\n\n", sheet.seed);
            for (i, step) in sheet.steps.iter().enumerate() {
                s += &format!(
                    "{}. **{} = {}**. {}.\n",
                    i + 1,
                    step.id.symbol(),
                    step.answer.text(step.id),
                    step.working
                );
                for sus in &step.suspects {
                    s += &format!(
                        "   - {} gives {}.\n",
                        sus.mistake.name(),
                        sus.value.text(step.id)
                    );
                }
            }
            s += "\n";
        }
    }
    s
}

/// The sheets as one HTML page: each sheet on its own printed page, the
/// answer key (with `key`) after them, starting on a new page.
#[must_use]
pub fn html(sheets: &[Sheet], key: bool) -> String {
    let mut s = String::from(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <title>Light Lab worksheets</title>\n<style>\n\
         body { font-family: sans-serif; max-width: 48em; margin: 2em auto; line-height: 1.4; }\n\
         table { border-collapse: collapse; width: 100%; }\n\
         td, th { border: 1px solid #888; padding: 0.4em; text-align: left; vertical-align: top; }\n\
         td.answer { width: 14em; height: 2.2em; }\n\
         section { break-after: page; }\n\
         .mistakes { color: #555; font-size: 0.9em; }\n\
         @media print { body { margin: 0; } }\n\
         </style>\n</head>\n<body>\n",
    );
    for sheet in sheets {
        s += &format!(
            "<section>\n<h1>Light Lab worksheet {}</h1>\n\
             <p>The lecture's computation at a surface point S, by hand. Given:</p>\n<ul>\n",
            sheet.seed
        );
        for g in &sheet.given {
            s += &format!("<li>{}</li>\n", xml_escape(g));
        }
        s += &format!(
            "</ul>\n<p>Compute, in this order, to 4 decimals (a vector as its three \
             components). {}</p>\n<table>\n<tr><th>#</th><th>Compute</th><th>Answer</th></tr>\n",
            xml_escape(ACCEPTED)
        );
        for (i, step) in sheet.steps.iter().enumerate() {
            s += &format!(
                "<tr><td>{}</td><td>{} ({})</td><td class=\"answer\"></td></tr>\n",
                i + 1,
                xml_escape(&step.prompt),
                entry(step)
            );
        }
        s += "</table>\n</section>\n";
    }
    if key {
        for sheet in sheets {
            s += &format!(
                "<section>\n<h1>Answer key, worksheet {}</h1>\n<ol>\n",
                sheet.seed
            );
            for step in &sheet.steps {
                s += &format!(
                    "<li><b>{} = {}</b>. {}.",
                    xml_escape(step.id.symbol()),
                    step.answer.text(step.id),
                    xml_escape(&step.working)
                );
                if !step.suspects.is_empty() {
                    s += "\n<ul class=\"mistakes\">\n";
                    for sus in &step.suspects {
                        s += &format!(
                            "<li>{} gives {}.</li>\n",
                            xml_escape(sus.mistake.name()),
                            sus.value.text(step.id)
                        );
                    }
                    s += "</ul>";
                }
                s += "</li>\n";
            }
            s += "</ol>\n</section>\n";
        }
    }
    s += "</body>\n</html>\n";
    s
}

/// One number of a step: the whole value for a number, one component for
/// a vector (`component` 0, 1, 2).
fn part(value: &Value, component: usize) -> f64 {
    match value {
        Value::Scalar(x) => *x,
        Value::Vector(v) => v.get(component).copied().unwrap_or(f64::NAN),
    }
}

/// The sheets as GIFT: one numerical item per number (a vector step gives
/// three, x, y and z), each with the given numbers, the key within its
/// tolerance, the values of the usual mistakes as 0 % answers whose
/// feedback names the mistake, and the working as general feedback.
#[must_use]
pub fn gift(sheets: &[Sheet]) -> String {
    let mut s = String::new();
    for sheet in sheets {
        // One question category per sheet, so that a quiz can draw its
        // steps in order.
        s += &format!(
            "$CATEGORY: Light Lab worksheets/worksheet {}\n\n",
            sheet.seed
        );
        let given: String = sheet
            .given
            .iter()
            .map(|g| format!("<li>{}</li>", xml_escape(g)))
            .collect();
        for (i, step) in sheet.steps.iter().enumerate() {
            let components: &[(usize, &str)] = if step.id.is_vector() {
                &[(0, "x"), (1, "y"), (2, "z")]
            } else {
                &[(0, "")]
            };
            for &(c, axis) in components {
                let want = part(&step.answer, c);
                let tolerance = step.tolerance(want);
                let (title, ask) = if axis.is_empty() {
                    (
                        format!(
                            "worksheet {} step {} {}",
                            sheet.seed,
                            i + 1,
                            step.id.symbol()
                        ),
                        format!("Compute {}.", step.prompt),
                    )
                } else {
                    (
                        format!(
                            "worksheet {} step {} {}.{axis}",
                            sheet.seed,
                            i + 1,
                            step.id.symbol()
                        ),
                        format!("Compute {}; give its {axis} component.", step.prompt),
                    )
                };
                let body = format!(
                    "<p>The lecture's computation at a surface point S. Given:</p><ul>{given}</ul><p>{}</p>",
                    xml_escape(&ask)
                );
                s += &format!(
                    "::Light Lab {}::[html]{} {{#\n",
                    gift_escape(&title),
                    gift_escape(&body)
                );
                s += &format!("  ={want:.4}:{tolerance:.4}#Right.\n");
                let mut seen: Vec<f64> = vec![want];
                for sus in &step.suspects {
                    let wrong = part(&sus.value, c);
                    // A mistake that leaves this component right is not
                    // a wrong answer for it.
                    if !wrong.is_finite() || seen.iter().any(|v| (v - wrong).abs() <= tolerance) {
                        continue;
                    }
                    seen.push(wrong);
                    s += &format!(
                        "  =%0%{wrong:.4}:{tolerance:.4}#{}\n",
                        gift_escape(&format!("{}: {}", sus.mistake.name(), sus.why))
                    );
                }
                s += &format!("  ####{}\n}}\n\n", gift_escape(&xml_escape(&step.working)));
            }
        }
    }
    s
}
