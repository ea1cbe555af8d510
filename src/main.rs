//! The `lightlab` binary: the command line (`cli`, parsed with clap) over
//! the library. Without a command, or with `open`, it opens the app (when
//! built with the `gui` feature); every other command runs headless.

mod cli;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = cli::Cli::parse();
    #[cfg(feature = "gui")]
    {
        cli::run(cli, Some(&lightlab::app::run))
    }
    #[cfg(not(feature = "gui"))]
    {
        cli::run(cli, None)
    }
}
