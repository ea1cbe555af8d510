//! What the app is asked to do when it starts. The command line (in the
//! binary) fills an [`OpenRequest`] and `app::run` opens the window with
//! it; the type lives here, outside `app`, so the command line of a build
//! without the `gui` feature still compiles against it.

use std::path::PathBuf;

/// What `lightlab open` (or `lightlab` alone) asks the app for.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct OpenRequest {
    /// The file to open (None: the last scene, or the default).
    pub file: Option<PathBuf>,
    /// Write one frame of the window here and exit.
    pub screenshot: Option<PathBuf>,
    /// A viewport pixel to probe.
    pub probe: Option<(u32, u32)>,
    /// Start in presenter mode.
    pub presenter: bool,
}
