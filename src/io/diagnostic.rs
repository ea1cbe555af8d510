//! Messages about a file, with file:line:col and a hint.
//!
//! Every problem in a scene or lesson file is reported as
//!
//! ```text
//! scenes/demo.toml:14:16: error: ka = 1.4 is out of range; ka must be in [0, 1]
//!   hint: a reflection coefficient is a fraction of the incoming light; try 1
//! ```
//!
//! so that an editor can jump to it and a teacher knows what to type instead.

use std::fmt;
use std::ops::Range;

/// Error or warning.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Severity {
    /// The file is rejected.
    Error,
    /// The file loads, but the teacher should look.
    Warning,
}

/// One message about a place in a file.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Diagnostic {
    /// Error or warning.
    pub severity: Severity,
    /// The file's name as given by the user.
    pub file: String,
    /// 1-based line.
    pub line: usize,
    /// 1-based column, in characters.
    pub col: usize,
    /// What is wrong.
    pub message: String,
    /// How to fix it.
    pub hint: String,
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let sev = match self.severity {
            Severity::Error => "error",
            Severity::Warning => "warning",
        };
        write!(
            f,
            "{}:{}:{}: {sev}: {}",
            self.file, self.line, self.col, self.message
        )?;
        if !self.hint.is_empty() {
            write!(f, "\n  hint: {}", self.hint)?;
        }
        Ok(())
    }
}

/// Maps byte offsets of a text to line and column.
#[derive(Clone, Debug)]
pub struct Source<'a> {
    /// The file's name as given by the user.
    pub file: &'a str,
    /// Its text.
    pub text: &'a str,
    /// Where each line starts, and whether the text is ASCII (then a
    /// column is a byte count), made when the first position is asked for.
    /// A file with many problems (a generated mesh with thousands of
    /// degenerate triangles) would otherwise rescan the text from its start
    /// for each one.
    index: std::sync::OnceLock<(Vec<usize>, bool)>,
}

impl<'a> Source<'a> {
    /// A source named `file` with contents `text`.
    #[must_use]
    pub fn new(file: &'a str, text: &'a str) -> Self {
        Self {
            file,
            text,
            index: std::sync::OnceLock::new(),
        }
    }

    /// 1-based (line, column) of byte `offset` (clamped into the text);
    /// the column counts characters.
    #[must_use]
    pub fn line_col(&self, offset: usize) -> (usize, usize) {
        let mut offset = offset.min(self.text.len());
        while !self.text.is_char_boundary(offset) {
            offset -= 1;
        }
        let (starts, ascii) = self.index.get_or_init(|| {
            let mut starts = vec![0];
            starts.extend(self.text.match_indices('\n').map(|(i, _)| i + 1));
            (starts, self.text.is_ascii())
        });
        // The last line start at or before `offset`.
        let line = starts.partition_point(|&s| s <= offset).max(1);
        let line_start = starts.get(line - 1).copied().unwrap_or(0);
        let col = if *ascii {
            offset - line_start
        } else {
            self.text[line_start..offset].chars().count()
        } + 1;
        (line, col)
    }

    /// The byte offset in the file of character `index` (0-based) of the
    /// string value `value` written at `span` (its quotes included), or of
    /// the closing quote when `index` is past its end.
    ///
    /// Escapes are undone character by character, so that a formula
    /// written `"\"x\" \t+ y"` points at the `+` in the *file*, not four
    /// columns early: character `i` of the value is mapped to where its
    /// character, or the escape that wrote it (`\t`, `\u00e9`, a line-ending
    /// backslash), begins. Literal strings (`'...'`), multi-line strings
    /// and their first newline are handled; when the text at `span` does
    /// not decode to `value` (which a TOML reader never gives), the start of
    /// the string is returned.
    #[must_use]
    pub fn string_char_offset(&self, span: Range<usize>, value: &str, index: usize) -> usize {
        let raw = self.text.get(span.clone()).unwrap_or("");
        match decode_string(raw) {
            Some((decoded, offsets)) if decoded == value => offsets
                .get(index)
                .or(offsets.last())
                .map_or(span.start, |o| span.start + o),
            _ => span.start,
        }
    }

    /// A diagnostic at the start of `span`.
    #[must_use]
    pub fn at(
        &self,
        severity: Severity,
        span: Range<usize>,
        message: String,
        hint: String,
    ) -> Diagnostic {
        let (line, col) = self.line_col(span.start);
        Diagnostic {
            severity,
            file: self.file.to_string(),
            line,
            col,
            message,
            hint,
        }
    }
}

/// A TOML string literal (with its quotes) decoded: its value, and for each
/// character of the value the byte offset in `raw` where it was written,
/// followed by the offset of the closing quote. `None` when `raw` is not a
/// well-formed string literal.
fn decode_string(raw: &str) -> Option<(String, Vec<usize>)> {
    let (delim, basic) = if raw.starts_with("\"\"\"") {
        ("\"\"\"", true)
    } else if raw.starts_with("'''") {
        ("'''", false)
    } else if raw.starts_with('"') {
        ("\"", true)
    } else if raw.starts_with('\'') {
        ("'", false)
    } else {
        return None;
    };
    let multi = delim.len() == 3;
    if raw.len() < 2 * delim.len() || !raw.ends_with(delim) {
        return None;
    }
    let end = raw.len() - delim.len();
    let mut i = delim.len();
    // A newline right after the opening delimiter is not part of the value.
    if multi {
        if raw[i..].starts_with('\n') {
            i += 1;
        } else if raw[i..].starts_with("\r\n") {
            i += 2;
        }
    }
    let (mut value, mut offsets) = (String::new(), Vec::new());
    while i < end {
        let c = raw[i..].chars().next()?;
        if !(basic && c == '\\') {
            value.push(c);
            offsets.push(i);
            i += c.len_utf8();
            continue;
        }
        let e = raw[i + 1..].chars().next()?;
        let simple = match e {
            'b' => Some('\u{8}'),
            't' => Some('\t'),
            'n' => Some('\n'),
            'f' => Some('\u{c}'),
            'r' => Some('\r'),
            'e' => Some('\u{1b}'),
            '"' => Some('"'),
            '\\' => Some('\\'),
            _ => None,
        };
        if let Some(ch) = simple {
            value.push(ch);
            offsets.push(i);
            i += 2;
            continue;
        }
        let digits = match e {
            'x' => 2,
            'u' => 4,
            'U' => 8,
            _ => 0,
        };
        if digits > 0 {
            let hex = raw.get(i + 2..i + 2 + digits)?;
            let ch = u32::from_str_radix(hex, 16).ok().and_then(char::from_u32)?;
            value.push(ch);
            offsets.push(i);
            i += 2 + digits;
        } else if multi && e.is_whitespace() {
            // A line-ending backslash: the whitespace and newlines after
            // it are not part of the value.
            i += 1;
            while i < end {
                match raw[i..].chars().next() {
                    Some(w) if w.is_whitespace() => i += w.len_utf8(),
                    _ => break,
                }
            }
        } else {
            return None;
        }
    }
    offsets.push(end);
    Some((value, offsets))
}

/// A file that could not be loaded: at least one error, plus any warnings.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LoadError {
    /// Every message, errors first, in file order.
    pub diagnostics: Vec<Diagnostic>,
}

impl LoadError {
    /// A single error not tied to a place (an unreadable file).
    #[must_use]
    pub fn whole_file(file: &str, message: String, hint: &str) -> Self {
        Self {
            diagnostics: vec![Diagnostic {
                severity: Severity::Error,
                file: file.to_string(),
                line: 1,
                col: 1,
                message,
                hint: hint.to_string(),
            }],
        }
    }

    /// The errors (not the warnings).
    pub fn errors(&self) -> impl Iterator<Item = &Diagnostic> {
        self.diagnostics
            .iter()
            .filter(|d| d.severity == Severity::Error)
    }
}

impl fmt::Display for LoadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, d) in self.diagnostics.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            write!(f, "{d}")?;
        }
        Ok(())
    }
}

impl std::error::Error for LoadError {}

/// A hint for a message from the TOML parser or serde.
#[must_use]
pub fn hint_for_parse_error(message: &str) -> String {
    if let Some(hint) = super::fixed::hint_for_length(message) {
        hint.into()
    } else if message.contains("unknown field") {
        "check the spelling of the key; the keys allowed here are listed above".into()
    } else if message.contains("missing field") {
        "add the missing key to this table (see assets/scenes/example.toml for every key)".into()
    } else if message.contains("invalid length") {
        "points, directions and colours take exactly 3 numbers, e.g. [0.0, 1.0, 0.0]; plane coefficients take 4".into()
    } else if message.contains("invalid type") {
        "numbers are written like 0.5, lists like [1.0, 2.0, 3.0], names in quotes like \"red\""
            .into()
    } else if message.contains("duplicate key") {
        "each key may appear once per table; remove or rename the second one".into()
    } else {
        "check the TOML syntax at this point (quotes, brackets, commas, one key = value per line)"
            .into()
    }
}
