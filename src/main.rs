//! The `facefit` binary: parses the command line and hands over to the editor (`app`) or a headless
//! subcommand (`cli`).

use clap::Parser as _;
use facefit::cli::{Cli, Command};

fn main() -> std::process::ExitCode {
    let started = std::time::Instant::now();
    let cli = Cli::parse();
    let level = if cli.quiet { "warn" } else { "info" };
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or(level))
        .format_timestamp(None)
        .init();
    let result = match cli.command {
        Some(Command::Edit(args)) => run_editor(Some(args), cli.smoke_test, started),
        Some(command) => facefit::cli::run(command, cli.quiet),
        None => run_editor(None, cli.smoke_test, started),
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
fn run_editor(
    edit: Option<facefit::cli::edit::EditArgs>,
    smoke_test: Option<std::path::PathBuf>,
    started: std::time::Instant,
) -> anyhow::Result<()> {
    use facefit::app::SessionSource;
    let project = edit.as_ref().and_then(|e| e.project.clone());
    let landmarks = edit.as_ref().and_then(|e| e.landmarks.clone());
    let units = edit.as_ref().and_then(|e| e.units.clone());
    // `facefit --smoke-test F` and `facefit edit ... --smoke-test F` alike.
    let smoke_test = edit
        .as_ref()
        .and_then(|e| e.smoke_test.clone())
        .or(smoke_test);
    let source = match edit {
        Some(facefit::cli::edit::EditArgs {
            scan: Some(scan),
            texture,
            generic,
            ..
        }) => SessionSource::Scan {
            scan,
            texture,
            generic,
        },
        Some(facefit::cli::edit::EditArgs { generic, .. }) => SessionSource::sample_on(generic),
        None => SessionSource::sample(),
    };
    facefit::app::run(
        source,
        facefit::app::EditorOptions {
            smoke_test,
            // Where `--smoke-test` also saves the Landmarks tab (the docs' screenshot).
            smoke_landmarks: std::env::var_os("FACEFIT_SMOKE_LANDMARKS").map(Into::into),
            // Where it also saves the part-2 views (muscles, an expression, a tuned eye, the heatmap).
            smoke_docs: std::env::var_os("FACEFIT_SMOKE_DOCS").map(Into::into),
            started: Some(started),
            project,
            landmarks,
            units,
        },
    )
}

#[cfg(not(feature = "gui"))]
fn run_editor(
    _edit: Option<facefit::cli::edit::EditArgs>,
    _smoke_test: Option<std::path::PathBuf>,
    _started: std::time::Instant,
) -> anyhow::Result<()> {
    anyhow::bail!("this facefit was built without the `gui` feature; use a subcommand (see --help)")
}
