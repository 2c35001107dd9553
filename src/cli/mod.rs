//! The command line of DESIGN §5. `main.rs` parses it and calls `run`; each subcommand lives in its own
//! file with its own `Args`. Every command exits 0 on success and non-zero with one clear line on stderr.

use clap::{Parser, Subcommand};

pub mod adapt;
pub mod animate;
pub mod bench;
pub mod edit;
pub mod eval;
pub mod export;
pub mod landmarks;
pub mod limits;
pub mod model;
pub mod progress;
#[cfg(feature = "gui")]
pub mod render;
pub mod synth;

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
    /// The editor on a scan (`--scan F [--texture IMG]`), or on the bundled sample.
    Edit(edit::EditArgs),
    /// A synthetic scan with ground truth (scan.obj, reflectance.png, landmarks.json, truth.json, ...).
    Synth(synth::SynthArgs),
    /// The generic control model: `model build --out DIR`.
    Model(model::ModelArgs),
    /// Offscreen render of a model or a scan (front: orthographic; three-quarter, side: perspective).
    #[cfg(feature = "gui")]
    Render(render::RenderArgs),
    /// The adaptation pipeline, headless: writes the adapted model folder with report.json.
    Adapt(adapt::AdaptArgs),
    /// Figures of an adapted model (JSON on stdout): how its expressions follow the generic's, and its
    /// accuracy against a synthetic scan's truth.json.
    Eval(eval::EvalArgs),
    /// Per-stage timings on synthetic scans of several sizes.
    Bench(bench::BenchArgs),
    /// An expression, simulated to equilibrium, written as OBJ.
    Animate(animate::AnimateArgs),
    /// The model as binary glTF 2.0 with baked morph targets, or as the model folder format.
    Export(export::ExportArgs),
    /// Landmark files: `landmarks convert IN OUT` between .json, .pp (MeshLab) and .csv.
    Landmarks(landmarks::LandmarksArgs),
}

/// Runs a headless subcommand.
pub fn run(command: Command, quiet: bool) -> anyhow::Result<()> {
    match command {
        // The binary opens the editor itself; `cli` stays free of the GUI.
        Command::Edit(_) => {
            anyhow::bail!("`facefit edit` opens the editor, which this caller does not have")
        }
        Command::Synth(args) => synth::run(&args, quiet),
        Command::Model(args) => model::run(args, quiet),
        #[cfg(feature = "gui")]
        Command::Render(args) => render::run(&args),
        Command::Adapt(args) => adapt::run(&args, quiet),
        Command::Eval(args) => eval::run(&args),
        Command::Bench(args) => bench::run(&args, quiet),
        Command::Animate(args) => animate::run(&args, quiet),
        Command::Export(args) => export::run(&args, quiet),
        Command::Landmarks(args) => landmarks::run(&args, quiet),
    }
}
