//! The values of the command line's options, read and checked before any
//! command runs: an image size `WxH`, a pixel `X,Y`, and the counts whose
//! upper limits live in `scene::limits` (each message names its limit, so a
//! student who asks for too much learns where the number comes from).
//!
//! Each parser is a clap `value_parser`: clap prints the error after
//! `error: invalid value '...' for '--size <SIZE>':`.

use lightlab::scene::limits::{
    MAX_BENCH_RUNS, MAX_IMAGE_PIXELS, MAX_IMAGE_SIDE, MAX_QUIZ_QUESTIONS, MAX_THREADS,
    REFERENCE_SAMPLES,
};

/// A `WxH` image size.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Size(pub u32, pub u32);

pub(crate) fn parse_size(s: &str) -> Result<Size, String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("'{s}' is not a size; write WIDTHxHEIGHT, e.g. 640x480"))?;
    let w: u32 = w
        .trim()
        .parse()
        .map_err(|_| format!("'{w}' is not a width in pixels"))?;
    let h: u32 = h
        .trim()
        .parse()
        .map_err(|_| format!("'{h}' is not a height in pixels"))?;
    if w == 0 || h == 0 || w > MAX_IMAGE_SIDE || h > MAX_IMAGE_SIDE {
        return Err(format!(
            "size {w}x{h} is out of range; each side must be 1 to {MAX_IMAGE_SIDE} pixels \
             (MAX_IMAGE_SIDE, see docs/limits.md)"
        ));
    }
    if u64::from(w) * u64::from(h) > MAX_IMAGE_PIXELS {
        return Err(format!(
            "size {w}x{h} is {} pixels; an image may have at most {MAX_IMAGE_PIXELS} \
             (4096x4096; MAX_IMAGE_PIXELS, see docs/limits.md)",
            u64::from(w) * u64::from(h)
        ));
    }
    Ok(Size(w, h))
}

/// `--threads`: 0 (one per core) to [`MAX_THREADS`].
///
/// [`MAX_THREADS`]: lightlab::scene::limits::MAX_THREADS
pub(crate) fn parse_threads(s: &str) -> Result<usize, String> {
    let n: usize = s
        .trim()
        .parse()
        .map_err(|_| format!("'{s}' is not a number of threads"))?;
    if n > MAX_THREADS {
        return Err(format!(
            "{n} threads is more than the {MAX_THREADS} Light Lab starts \
             (MAX_THREADS, see docs/limits.md); 0 means one per core"
        ));
    }
    Ok(n)
}

/// A whole number from 1 to `most`, or a message that names the limit
/// (`limit`, a constant of `scene::limits`) and what is counted.
fn parse_one_to(s: &str, most: usize, what: &str, limit: &str) -> Result<usize, String> {
    let n: usize = s
        .trim()
        .parse()
        .map_err(|_| format!("'{s}' is not a number of {what}"))?;
    if n == 0 || n > most {
        return Err(format!(
            "give 1 to {most} {what}, not {n} ({limit}, see docs/limits.md)"
        ));
    }
    Ok(n)
}

/// `--count` of a quiz: 1 to [`MAX_QUIZ_QUESTIONS`].
///
/// [`MAX_QUIZ_QUESTIONS`]: lightlab::scene::limits::MAX_QUIZ_QUESTIONS
pub(crate) fn parse_count(s: &str) -> Result<usize, String> {
    parse_one_to(s, MAX_QUIZ_QUESTIONS, "questions", "MAX_QUIZ_QUESTIONS")
}

/// `--runs` of a benchmark: 1 to [`MAX_BENCH_RUNS`].
///
/// [`MAX_BENCH_RUNS`]: lightlab::scene::limits::MAX_BENCH_RUNS
pub(crate) fn parse_runs(s: &str) -> Result<usize, String> {
    parse_one_to(s, MAX_BENCH_RUNS, "timed runs", "MAX_BENCH_RUNS")
}

/// `--reference-samples`: a square number in [`REFERENCE_SAMPLES`].
///
/// [`REFERENCE_SAMPLES`]: lightlab::scene::limits::REFERENCE_SAMPLES
pub(crate) fn parse_reference_samples(s: &str) -> Result<u32, String> {
    let n: u32 = s
        .trim()
        .parse()
        .map_err(|_| format!("'{s}' is not a number of samples"))?;
    let root = f64::from(n).sqrt().round() as u32;
    if !REFERENCE_SAMPLES.contains(&n) || root * root != n {
        let (lo, hi) = (REFERENCE_SAMPLES.start(), REFERENCE_SAMPLES.end());
        return Err(format!(
            "the reference takes a square number of samples per pixel (a grid) from {lo} \
             to {hi}, above the 64 it is compared with: e.g. 100, 256 or 1024, not {n} \
             (REFERENCE_SAMPLES, see docs/limits.md)"
        ));
    }
    Ok(n)
}

pub(crate) fn parse_pixel(s: &str) -> Result<(u32, u32), String> {
    let (x, y) = s
        .split_once(',')
        .ok_or_else(|| format!("'{s}' is not a pixel; write X,Y, e.g. 320,200"))?;
    let x: u32 = x
        .trim()
        .parse()
        .map_err(|_| format!("'{x}' is not a pixel column"))?;
    let y: u32 = y
        .trim()
        .parse()
        .map_err(|_| format!("'{y}' is not a pixel row"))?;
    Ok((x, y))
}
