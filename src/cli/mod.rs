//! The command line of DESIGN §5. `main.rs` parses it and calls `run`; each subcommand lives in its own
//! file with its own `Args`. Every command exits 0 on success and non-zero with one clear line on stderr.

use clap::{Parser, Subcommand};

pub mod model;
pub mod progress;
#[cfg(feature = "gui")]
pub mod render;

/// facefit: turn a dense 3D face scan into an animatable face (Zhang, Sim & Tan 2004).
#[derive(Debug, Parser)]
#[command(name = "facefit", version, about, long_about = None)]
pub struct Cli {
    /// No progress bars or informational logging.
    #[arg(long, global = true)]
    pub quiet: bool,
    /// Open the editor on the sample, run the pipeline to the muscles stage, save a screenshot of the
    /// whole window to this PNG and exit.
    #[arg(long, value_name = "F.png")]
    pub smoke_test: Option<std::path::PathBuf>,
    /// The subcommand; none opens the editor on the bundled sample.
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// The generic control model: `model build --out DIR`.
    Model(model::ModelArgs),
    /// Offscreen render of a model or a scan (front: orthographic; three-quarter, side: perspective).
    #[cfg(feature = "gui")]
    Render(render::RenderArgs),
}

/// Runs a headless subcommand.
pub fn run(command: Command, quiet: bool) -> anyhow::Result<()> {
    match command {
        Command::Model(args) => model::run(args, quiet),
        #[cfg(feature = "gui")]
        Command::Render(args) => render::run(&args),
    }
}
