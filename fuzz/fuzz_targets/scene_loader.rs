//! Fuzz target: scene text -> `lightlab::io::parse_scene`.
//!
//! Any input must give `Ok` or `Err`, never a panic; a scene that loads
//! must render (a tiny frame) with every value finite.

#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(loaded) = lightlab::io::parse_scene(text, "fuzz.toml") else {
        return;
    };
    let mut renderer = lightlab::render::Renderer::new(1);
    renderer.keep_linear = true;
    let frame = renderer.render(&loaded.scene, 8, 6);
    assert_eq!(
        frame.stats.non_finite, 0,
        "non-finite values in a valid scene"
    );
    assert!(frame.linear.iter().all(|v| v.is_finite()));
});
