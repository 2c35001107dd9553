//! `facefit model build --out DIR`: writes the generic control model (reproduces `assets/generic/`
//! byte for byte).

use std::path::PathBuf;

use anyhow::Context as _;
use clap::{Args, Subcommand};

/// `facefit model ...`
#[derive(Debug, Args)]
pub struct ModelArgs {
    /// What to do with the model.
    #[command(subcommand)]
    pub command: ModelCommand,
}

/// The `model` subcommands.
#[derive(Debug, Subcommand)]
pub enum ModelCommand {
    /// Build the generic control model procedurally and write its folder.
    Build {
        /// The folder to write (created if needed; existing model files are replaced).
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
    },
}

/// Runs `facefit model`.
pub fn run(args: ModelArgs, quiet: bool) -> anyhow::Result<()> {
    match args.command {
        ModelCommand::Build { out } => {
            let build = crate::model::build_generic();
            crate::model::save_model(&out, &build.model, &build.albedo)
                .with_context(|| format!("cannot write the model to {}", out.display()))?;
            if !quiet {
                let m = &build.model;
                eprintln!(
                    "wrote {}: skin {} vertices, {} triangles; {} muscles",
                    out.display(),
                    m.skin.vertex_count(),
                    m.skin.triangle_count(),
                    m.rig.muscles.len()
                );
            }
            Ok(())
        }
    }
}
