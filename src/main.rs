//! The `lightlab` binary: glue between the command line and the library.

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = lightlab::cli::Cli::parse();
    #[cfg(feature = "gui")]
    {
        lightlab::cli::run(cli, Some(&lightlab::app::run))
    }
    #[cfg(not(feature = "gui"))]
    {
        lightlab::cli::run(cli, None)
    }
}
