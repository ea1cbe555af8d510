//! Fuzz target: lesson text -> `lightlab::io::lesson::parse_lesson` (with
//! the built-in scenes). Any input must give `Ok` or `Err`, never a panic.

#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = lightlab::io::lesson::parse_lesson(
            text,
            "fuzz.toml",
            "fuzz",
            &lightlab::io::lesson::BuiltIn,
        );
    }
});
