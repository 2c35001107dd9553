//! The `facefit` binary: parses the command line and hands over to the editor (`app`) or a headless
//! subcommand (`cli`).

use clap::Parser as _;
use facefit::cli::Cli;

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    let level = if cli.quiet { "warn" } else { "info" };
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or(level))
        .format_timestamp(None)
        .init();
    let result = match cli.command {
        Some(command) => facefit::cli::run(command, cli.quiet),
        None => run_editor(cli.smoke_test),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            // One clear line: the error and its causes, joined.
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}

#[cfg(feature = "gui")]
fn run_editor(smoke_test: Option<std::path::PathBuf>) -> anyhow::Result<()> {
    let session = facefit::app::Session::default();
    facefit::app::run(session, facefit::app::EditorOptions { smoke_test })
}

#[cfg(not(feature = "gui"))]
fn run_editor(_smoke_test: Option<std::path::PathBuf>) -> anyhow::Result<()> {
    anyhow::bail!("this facefit was built without the `gui` feature; use a subcommand (see --help)")
}
