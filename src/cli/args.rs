//! The values of the command line's options, read and checked before any
//! command runs: an image size `WxH`, a pixel `X,Y`, and the counts whose
//! upper limits live in `scene::limits` (each message names its limit, so a
//! student who asks for too much learns where the number comes from).
//!
//! Each parser is a clap `value_parser`: clap prints the [`ArgError`] after
//! `error: invalid value '...' for '--size <SIZE>':`.

use lightlab::scene::limits::{
    MAX_BENCH_RUNS, MAX_IMAGE_PIXELS, MAX_IMAGE_SIDE, MAX_QUIZ_QUESTIONS, MAX_THREADS,
    REFERENCE_SAMPLES,
};

/// A `WxH` image size.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Size(pub u32, pub u32);

/// Why an option's value is refused. Its `Display` is the message clap
/// prints; the texts are the contract of `tests/cli.rs`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) enum ArgError {
    /// Not `WIDTHxHEIGHT`.
    NotASize(String),
    /// The width is not a whole number.
    NotAWidth(String),
    /// The height is not a whole number.
    NotAHeight(String),
    /// A side is 0 or above `MAX_IMAGE_SIDE`.
    SideOutOfRange(u32, u32),
    /// More pixels than `MAX_IMAGE_PIXELS`.
    TooManyPixels(u32, u32),
    /// Not a whole number of `what` (threads, questions, timed runs,
    /// samples).
    NotANumber {
        /// The text given.
        text: String,
        /// What is counted.
        what: &'static str,
    },
    /// More threads than `MAX_THREADS`.
    TooManyThreads(usize),
    /// A count outside 1 to `most` (named by the constant `limit`).
    OutOfRange {
        /// The count given.
        n: usize,
        /// The largest count allowed.
        most: usize,
        /// What is counted.
        what: &'static str,
        /// The constant of `scene::limits` that sets `most`.
        limit: &'static str,
    },
    /// Reference samples that are not a square number in
    /// `REFERENCE_SAMPLES`.
    NotASquare(u32),
    /// Not `X,Y`.
    NotAPixel(String),
    /// The column is not a whole number.
    NotAColumn(String),
    /// The row is not a whole number.
    NotARow(String),
}

impl std::fmt::Display for ArgError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::NotASize(s) => {
                write!(f, "'{s}' is not a size; write WIDTHxHEIGHT, e.g. 640x480")
            }
            Self::NotAWidth(w) => write!(f, "'{w}' is not a width in pixels"),
            Self::NotAHeight(h) => write!(f, "'{h}' is not a height in pixels"),
            Self::SideOutOfRange(w, h) => write!(
                f,
                "size {w}x{h} is out of range; each side must be 1 to {MAX_IMAGE_SIDE} pixels \
                 (MAX_IMAGE_SIDE, see docs/limits.md)"
            ),
            Self::TooManyPixels(w, h) => write!(
                f,
                "size {w}x{h} is {} pixels; an image may have at most {MAX_IMAGE_PIXELS} \
                 (4096x4096; MAX_IMAGE_PIXELS, see docs/limits.md)",
                u64::from(*w) * u64::from(*h)
            ),
            Self::NotANumber { text, what } => write!(f, "'{text}' is not a number of {what}"),
            Self::TooManyThreads(n) => write!(
                f,
                "{n} threads is more than the {MAX_THREADS} Light Lab starts \
                 (MAX_THREADS, see docs/limits.md); 0 means one per core"
            ),
            Self::OutOfRange {
                n,
                most,
                what,
                limit,
            } => write!(
                f,
                "give 1 to {most} {what}, not {n} ({limit}, see docs/limits.md)"
            ),
            Self::NotASquare(n) => {
                let (lo, hi) = (REFERENCE_SAMPLES.start(), REFERENCE_SAMPLES.end());
                write!(
                    f,
                    "the reference takes a square number of samples per pixel (a grid) from \
                     {lo} to {hi}, above the 64 it is compared with: e.g. 100, 256 or 1024, \
                     not {n} (REFERENCE_SAMPLES, see docs/limits.md)"
                )
            }
            Self::NotAPixel(s) => write!(f, "'{s}' is not a pixel; write X,Y, e.g. 320,200"),
            Self::NotAColumn(x) => write!(f, "'{x}' is not a pixel column"),
            Self::NotARow(y) => write!(f, "'{y}' is not a pixel row"),
        }
    }
}

impl std::error::Error for ArgError {}

/// `WIDTHxHEIGHT` (or `X`), each side 1 to [`MAX_IMAGE_SIDE`] and at most
/// [`MAX_IMAGE_PIXELS`] in all.
pub(crate) fn parse_size(s: &str) -> Result<Size, ArgError> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| ArgError::NotASize(s.to_string()))?;
    let w: u32 = w
        .trim()
        .parse()
        .map_err(|_| ArgError::NotAWidth(w.to_string()))?;
    let h: u32 = h
        .trim()
        .parse()
        .map_err(|_| ArgError::NotAHeight(h.to_string()))?;
    if w == 0 || h == 0 || w > MAX_IMAGE_SIDE || h > MAX_IMAGE_SIDE {
        return Err(ArgError::SideOutOfRange(w, h));
    }
    if u64::from(w) * u64::from(h) > MAX_IMAGE_PIXELS {
        return Err(ArgError::TooManyPixels(w, h));
    }
    Ok(Size(w, h))
}

/// A whole number of `what`, or [`ArgError::NotANumber`].
fn number<T: std::str::FromStr>(s: &str, what: &'static str) -> Result<T, ArgError> {
    s.trim().parse().map_err(|_| ArgError::NotANumber {
        text: s.to_string(),
        what,
    })
}

/// `--threads`: 0 (one per core) to [`MAX_THREADS`].
pub(crate) fn parse_threads(s: &str) -> Result<usize, ArgError> {
    let n: usize = number(s, "threads")?;
    if n > MAX_THREADS {
        return Err(ArgError::TooManyThreads(n));
    }
    Ok(n)
}

/// A whole number from 1 to `most`, or an error that names the limit
/// (`limit`, a constant of `scene::limits`) and what is counted.
fn parse_one_to(
    s: &str,
    most: usize,
    what: &'static str,
    limit: &'static str,
) -> Result<usize, ArgError> {
    let n: usize = number(s, what)?;
    if n == 0 || n > most {
        return Err(ArgError::OutOfRange {
            n,
            most,
            what,
            limit,
        });
    }
    Ok(n)
}

/// `--count` of a quiz: 1 to [`MAX_QUIZ_QUESTIONS`].
pub(crate) fn parse_count(s: &str) -> Result<usize, ArgError> {
    parse_one_to(s, MAX_QUIZ_QUESTIONS, "questions", "MAX_QUIZ_QUESTIONS")
}

/// `--runs` of a benchmark: 1 to [`MAX_BENCH_RUNS`].
pub(crate) fn parse_runs(s: &str) -> Result<usize, ArgError> {
    parse_one_to(s, MAX_BENCH_RUNS, "timed runs", "MAX_BENCH_RUNS")
}

/// `--reference-samples`: a square number in [`REFERENCE_SAMPLES`].
pub(crate) fn parse_reference_samples(s: &str) -> Result<u32, ArgError> {
    let n: u32 = number(s, "samples")?;
    let root = f64::from(n).sqrt().round() as u32;
    if !REFERENCE_SAMPLES.contains(&n) || root * root != n {
        return Err(ArgError::NotASquare(n));
    }
    Ok(n)
}

/// `X,Y`: a pixel from the top-left corner (checked against the image size
/// by the command, which knows it).
pub(crate) fn parse_pixel(s: &str) -> Result<(u32, u32), ArgError> {
    let (x, y) = s
        .split_once(',')
        .ok_or_else(|| ArgError::NotAPixel(s.to_string()))?;
    let x: u32 = x
        .trim()
        .parse()
        .map_err(|_| ArgError::NotAColumn(x.to_string()))?;
    let y: u32 = y
        .trim()
        .parse()
        .map_err(|_| ArgError::NotARow(y.to_string()))?;
    Ok((x, y))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The messages clap prints are today's texts, word for word.
    #[test]
    fn the_messages_name_the_value_and_the_limit() {
        let msg = |r: Result<usize, ArgError>| r.map_err(|e| e.to_string()).err();
        assert_eq!(
            parse_size("200")
                .map_err(|e| e.to_string())
                .err()
                .as_deref(),
            Some("'200' is not a size; write WIDTHxHEIGHT, e.g. 640x480")
        );
        assert_eq!(
            msg(parse_count("0")).as_deref(),
            Some(
                format!(
                    "give 1 to {MAX_QUIZ_QUESTIONS} questions, not 0 \
                     (MAX_QUIZ_QUESTIONS, see docs/limits.md)"
                )
                .as_str()
            )
        );
        assert_eq!(
            msg(parse_threads("many")).as_deref(),
            Some("'many' is not a number of threads")
        );
        assert_eq!(
            parse_pixel("3,b")
                .map_err(|e| e.to_string())
                .err()
                .as_deref(),
            Some("'b' is not a pixel row")
        );
        assert_eq!(parse_size("640x480"), Ok(Size(640, 480)));
        assert_eq!(parse_pixel(" 3, 4"), Ok((3, 4)));
    }
}
