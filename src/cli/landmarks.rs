//! `facefit landmarks convert IN OUT`: between `facefit-landmarks/1` (`.json`), MeshLab PickPoints
//! (`.pp`) and CSV (`.csv`), by extension.

use std::path::PathBuf;

use clap::{Args, Subcommand};

use crate::io::guard::{check_output_file, Input};
use crate::io::landmarks::LandmarksFile;

/// `facefit landmarks ...`
#[derive(Debug, Args)]
#[command(after_help = "\
Examples:
  facefit landmarks convert picked.pp picked.json
  facefit landmarks convert landmarks.json landmarks.csv")]
pub struct LandmarksArgs {
    /// What to do with the landmarks.
    #[command(subcommand)]
    pub command: LandmarksCommand,
}

/// The `landmarks` subcommands.
#[derive(Debug, Subcommand)]
pub enum LandmarksCommand {
    /// Convert a landmarks file to another format; each file's format is its extension's.
    Convert {
        /// The file to read (`.json`, `.pp` or `.csv`).
        input: PathBuf,
        /// The file to write (`.json`, `.pp` or `.csv`; PickPoints holds 3D points only).
        output: PathBuf,
    },
}

/// Runs `facefit landmarks`.
pub fn run(args: &LandmarksArgs, quiet: bool) -> anyhow::Result<()> {
    match &args.command {
        LandmarksCommand::Convert { input, output } => {
            check_output_file(output, &[Input::new("the input landmarks", input)])
                .map_err(anyhow::Error::msg)?;
            let file = LandmarksFile::load(input)?;
            file.save(output)?;
            if !quiet {
                eprintln!("wrote {}", output.display());
            }
            Ok(())
        }
    }
}
