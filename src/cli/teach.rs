//! The teaching commands: `quiz` (asked in the terminal, scores as CSV, or
//! exported as Moodle XML, GIFT or JSON) and `worksheet` (the lecture's
//! computation typed step by step, or printable sheets with their key).

use super::{say, write_out};
use lightlab::io;
use lightlab::lesson::quiz::{self, Kind};
use lightlab::lesson::worksheet;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The question kinds named by `--kinds`; an unknown name is reported
/// with the list of kinds.
fn parse_kinds(kinds: &[String]) -> Result<Vec<Kind>, ExitCode> {
    kinds
        .iter()
        .map(|k| {
            Kind::from_name(k.trim()).ok_or_else(|| {
                let all: Vec<&str> = Kind::ALL.iter().map(|k| k.name()).collect();
                eprintln!(
                    "lightlab: '{k}' is not a question kind; kinds: {}",
                    all.join(", ")
                );
                ExitCode::from(2)
            })
        })
        .collect()
}

/// `lightlab quiz export`: the quiz as Moodle XML, GIFT or JSON.
pub(crate) fn quiz_export(
    format: &str,
    seed: u64,
    count: usize,
    kinds: &[String],
    output: Option<&Path>,
) -> ExitCode {
    let kinds = match parse_kinds(kinds) {
        Ok(k) => k,
        Err(c) => return c,
    };
    let questions = quiz::generate(seed, count, &kinds);
    let text = match format {
        "moodle" | "xml" => io::quiz::moodle_xml(&questions),
        "gift" => io::quiz::gift(&questions),
        "json" => io::quiz::json(&questions, seed),
        other => {
            eprintln!("lightlab: '{other}' is not an export format; use moodle, gift or json");
            return ExitCode::from(2);
        }
    };
    let text = match text {
        Ok(t) => t,
        Err(e) => {
            eprintln!("lightlab: {e}");
            return ExitCode::from(1);
        }
    };
    write_out(&text, output)
}

/// `lightlab worksheet export`: sheets as Markdown, HTML or GIFT.
pub(crate) fn worksheet_export(
    format: &str,
    seed: u64,
    count: usize,
    key: bool,
    output: Option<&Path>,
) -> ExitCode {
    let sheets: Vec<worksheet::Sheet> = (0..count as u64)
        .map(|i| worksheet::generate(seed.wrapping_add(i)))
        .collect();
    let text = match format {
        "markdown" | "md" => io::worksheet::markdown(&sheets, key),
        "html" => io::worksheet::html(&sheets, key),
        "gift" => io::worksheet::gift(&sheets),
        other => {
            eprintln!("lightlab: '{other}' is not a worksheet format; use markdown, html or gift");
            return ExitCode::from(2);
        }
    };
    write_out(&text, output)
}

/// Works through one sheet on the terminal: each step is asked until it is
/// right or the student types `show` for the correct value (the next steps
/// go on from it); an entry that is not a value is asked again.
pub(crate) fn worksheet_terminal(seed: u64) -> ExitCode {
    use std::io::BufRead;
    let mut run = worksheet::Run::new(worksheet::generate(seed));
    say(&format!(
        "Light Lab worksheet {seed}: the lecture's computation at a surface point S.\nGiven:"
    ));
    for g in &run.sheet.given {
        say(&format!("  {g}"));
    }
    say(
        "Type each value to 4 decimals (a vector as three numbers, e.g. 0.6, 0, 0.8); \
         'show' gives the correct value and goes on, 'quit' stops.",
    );
    let stdin = std::io::stdin();
    let mut lines = stdin.lock().lines();
    let total = run.sheet.steps.len();
    'steps: while let Some(step) = run.current().cloned() {
        say(&format!(
            "\nStep {} of {total}: {}",
            run.index + 1,
            step.prompt
        ));
        loop {
            let Some(Ok(line)) = lines.next() else {
                break 'steps;
            };
            let word = line.trim().to_lowercase();
            if word == "quit" || word == "q" {
                break 'steps;
            }
            if word == "show" || word == "?" {
                say(&format!(
                    "{} = {}. {}.",
                    step.id.symbol(),
                    step.answer.text(step.id),
                    step.working
                ));
                run.show();
                continue 'steps;
            }
            match worksheet::parse_value(step.id.is_vector(), &line) {
                Ok(v) => {
                    let verdict = run.submit(v);
                    if let Some(verdict) = verdict {
                        say(&verdict.message(&step));
                        if verdict.is_right() {
                            continue 'steps;
                        }
                        say("Try again, or type 'show' for the correct value:");
                    }
                }
                Err(why) => say(&format!("{why}. Try again:")),
            }
        }
    }
    say(&format!("\n{}.", run.summary()));
    ExitCode::SUCCESS
}

/// What `lightlab quiz` asks for.
pub(crate) struct TerminalQuiz<'a> {
    /// The same seed gives the same quiz.
    pub seed: u64,
    /// Number of questions.
    pub count: usize,
    /// Question kinds by name (empty: all).
    pub kinds: &'a [String],
    /// Where the scores are written as CSV at the end.
    pub csv: Option<&'a Path>,
    /// The student's name, written into the CSV.
    pub student: &'a str,
    /// Where the pictures go (None: a folder in the temporary directory).
    pub pictures: Option<&'a Path>,
}

/// Asks the quiz on the terminal: one answer per line (a letter or the
/// words of a choice, or a number). An entry it cannot read is asked again
/// (it costs no point); pictures are written as PNG files it names.
pub(crate) fn quiz_terminal(t: &TerminalQuiz<'_>) -> ExitCode {
    use std::io::BufRead;
    let kinds = match parse_kinds(t.kinds) {
        Ok(k) => k,
        Err(c) => return c,
    };
    let questions = quiz::generate(t.seed, t.count, &kinds);
    let dir = t.pictures.map_or_else(
        || std::env::temp_dir().join(format!("lightlab-quiz-{}", t.seed)),
        Path::to_path_buf,
    );
    let stdin = std::io::stdin();
    let mut lines = stdin.lock().lines();
    let mut responses = Vec::new();
    let mut right = 0;
    'questions: for q in &questions {
        say(&format!(
            "\nQuestion {} of {} ({})",
            q.number,
            questions.len(),
            q.kind.name()
        ));
        say(&q.prompt);
        if let Some(c) = &q.code {
            say(c);
        }
        if !q.pictures.is_empty() {
            match write_pictures(&dir, q) {
                Ok(files) => {
                    for (name, file) in files {
                        say(&format!("  picture {name}: {}", file.display()));
                    }
                }
                Err(e) => say(&format!(
                    "(the pictures could not be written: {e}; this question is skipped)"
                )),
            }
        }
        for (i, c) in q.choices.iter().enumerate() {
            say(&format!("  {}) {c}", (b'a' + i as u8) as char));
        }
        let r = loop {
            let Some(Ok(line)) = lines.next() else {
                responses.push(None);
                break 'questions;
            };
            match quiz::parse_response(q, &line) {
                Ok(r) => break r,
                Err(why) => say(&format!("{why}. Try again:")),
            }
        };
        let g = q.grade(&r);
        right += usize::from(g.correct);
        say(&g.feedback);
        say(&q.solution);
        responses.push(Some(r));
    }
    say(&format!("\nScore: {right} of {}", questions.len()));
    if let Some(p) = t.csv {
        responses.resize(questions.len(), None);
        let csv = quiz::scores_csv(t.student, t.seed, &questions, &responses);
        if let Err(e) = std::fs::write(p, csv) {
            eprintln!("lightlab: {}: cannot write: {e}", p.display());
            return ExitCode::from(1);
        }
    }
    ExitCode::SUCCESS
}

/// Why a question's pictures could not be written: the folder, a
/// picture's encoding, or a file. Its `Display` is the message.
#[derive(Debug)]
enum PictureError {
    /// The folder could not be made.
    Folder(PathBuf, std::io::Error),
    /// A picture could not be encoded.
    Encode(io::quiz::EncodeError),
    /// A picture's file could not be written.
    File(PathBuf, std::io::Error),
}

impl std::fmt::Display for PictureError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Folder(path, e) | Self::File(path, e) => write!(f, "{}: {e}", path.display()),
            Self::Encode(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for PictureError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Folder(_, e) | Self::File(_, e) => Some(e),
            Self::Encode(e) => Some(e),
        }
    }
}

/// Writes a question's pictures as `question-N-A.png`, ... into `dir`;
/// returns each picture's letter and file.
fn write_pictures(dir: &Path, q: &quiz::Question) -> Result<Vec<(char, PathBuf)>, PictureError> {
    std::fs::create_dir_all(dir).map_err(|e| PictureError::Folder(dir.to_path_buf(), e))?;
    let (w, h) = io::quiz::PICTURE_SIZE;
    let mut out = Vec::new();
    for (i, p) in q.pictures.iter().enumerate() {
        let letter = char::from(b'A' + i as u8);
        let file = dir.join(format!("question-{}-{letter}.png", q.number));
        let png =
            io::quiz::png_bytes(w, h, &io::quiz::picture_rgba(p)).map_err(PictureError::Encode)?;
        std::fs::write(&file, png).map_err(|e| PictureError::File(file.clone(), e))?;
        out.push((letter, file));
    }
    Ok(out)
}
