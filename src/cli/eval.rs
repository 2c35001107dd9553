//! `facefit eval`: accuracy of an adapted model folder against a synthetic scan's `truth.json`, as one
//! JSON document on stdout.

use std::path::PathBuf;

use anyhow::Context as _;

use crate::adapt::eval::{evaluate, GroundTruth};

/// Arguments of `facefit eval`.
#[derive(Debug, clap::Args)]
pub struct EvalArgs {
    /// The adapted model folder (`facefit adapt --out`).
    #[arg(long)]
    pub adapted: PathBuf,
    /// The `truth.json` written by `facefit synth`.
    #[arg(long)]
    pub truth: PathBuf,
}

/// Runs `facefit eval`.
pub fn run(args: &EvalArgs) -> anyhow::Result<()> {
    let model = crate::model::folder::load_model(&args.adapted)
        .with_context(|| format!("cannot load the adapted model {}", args.adapted.display()))?;
    let truth = crate::synth::truth::Truth::load(&args.truth)?;
    let surface_path = args
        .truth
        .parent()
        .unwrap_or(std::path::Path::new("."))
        .join(&truth.truth_surface);
    let surface = crate::io::mesh::load_mesh(&surface_path)?.mesh;
    let evaluation = evaluate(
        &model.skin,
        &model.rig,
        &GroundTruth {
            landmarks3d: &truth.landmarks3d,
            correspondence: &truth.correspondence,
            evaluation_points: &truth.evaluation_points,
            surface: &surface,
        },
    )
    .with_context(|| {
        format!(
            "{} does not fit {}",
            args.truth.display(),
            args.adapted.display()
        )
    })?;
    println!("{}", serde_json::to_string_pretty(&evaluation)?);
    Ok(())
}
