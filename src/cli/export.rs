//! `facefit export`: a model folder as one binary glTF 2.0 file for engines and DCC tools, with the
//! muscle system baked into morph targets (`sim::gltf_export`, shared with the editor's File > Export);
//! or (`--format obj`) as the folder format of DESIGN §4.
//!
//! The GLB's layout is described in `sim::gltf_export`.

use std::path::PathBuf;

use anyhow::{bail, Context as _};

use crate::sim::bake::ShapeSet;
use crate::sim::gltf_export::{export_glb, texture_image};
use crate::sim::Script;

/// Arguments of `facefit export`.
#[derive(Debug, clap::Args)]
#[command(after_help = "\
Examples:
  facefit export --model adapted --out face.glb
  facefit export --model adapted --out face-muscles.glb --morph-targets muscles
  facefit export --model adapted --out talk.glb --animation talk.json
  facefit export --model adapted --out copy --format obj")]
pub struct ExportArgs {
    /// The model folder (generic or adapted).
    #[arg(long, value_name = "DIR")]
    pub model: PathBuf,
    /// The output: a `.glb` file, or a folder with `--format obj`.
    #[arg(long, value_name = "F.glb")]
    pub out: PathBuf,
    /// Which morph targets to bake on the skin.
    #[arg(long, value_enum, default_value_t = TargetsArg::Expressions)]
    pub morph_targets: TargetsArg,
    /// `glb` (binary glTF 2.0) or `obj` (the model folder format).
    #[arg(long, value_enum, default_value_t = FormatArg::Glb)]
    pub format: FormatArg,
    /// An animation script (`facefit-animation/1`) to include as a clip (GLB only).
    #[arg(long, value_name = "SCRIPT.json")]
    pub animation: Option<PathBuf>,
    /// With `--format obj`: replace an earlier facefit export in `--out` (never other files).
    #[arg(long)]
    pub force: bool,
}

/// `--morph-targets` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum TargetsArg {
    /// One per expression: happiness, anger, surprise, sadness, disgust, shouting, fear.
    Expressions,
    /// One per muscle at full contraction, plus jaw_open and eyelids_closed.
    Muscles,
    /// ARKit's blendshapes by their exact names (eyeBlinkLeft ... noseSneerRight), made by the
    /// muscle model as assets/arkit.json sets them (the README lists which are approximate).
    Arkit,
}

/// `--format` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum FormatArg {
    /// Binary glTF 2.0.
    Glb,
    /// The model folder format (skin.obj, eyes.obj, teeth.obj, ..., rig.json).
    Obj,
}

/// Runs `facefit export`.
pub fn run(args: &ExportArgs, quiet: bool) -> anyhow::Result<()> {
    use crate::io::guard::{check_output_file, check_output_folder, Input, OutputKind, MANIFEST};
    let mut inputs = vec![Input::new("the model", &args.model)];
    if let Some(animation) = &args.animation {
        inputs.push(Input::new("the animation script", animation));
    }
    match args.format {
        FormatArg::Obj => check_output_folder(&args.out, OutputKind::Model, &inputs, args.force),
        FormatArg::Glb => check_output_file(&args.out, &inputs),
    }
    .map_err(anyhow::Error::msg)?;
    let model = crate::model::load_model(&args.model)
        .with_context(|| format!("cannot load the model {}", args.model.display()))?;
    match args.format {
        FormatArg::Obj => {
            if args.animation.is_some() {
                bail!("--animation needs --format glb: the folder format holds no animation");
            }
            let texture = model
                .texture
                .as_ref()
                .context("the model has no texture to write as albedo.png")?;
            let albedo =
                image::DynamicImage::ImageRgba8(crate::io::image::load_image(texture)?).to_rgb8();
            let written = crate::io::atomic::write_folder_atomic(&args.out, |dir| {
                let mut written = crate::model::save_model(dir, &model, &albedo)?;
                let manifest = dir.join(MANIFEST);
                crate::io::atomic::write_atomic_bytes(
                    &manifest,
                    OutputKind::Model.manifest().as_bytes(),
                )?;
                written.push(manifest);
                Ok(written)
            })
            .with_context(|| format!("cannot write the model to {}", args.out.display()))?;
            if !quiet {
                eprintln!("wrote {} files to {}", written.len(), args.out.display());
            }
        }
        FormatArg::Glb => {
            if args.out.is_dir() {
                bail!(
                    "{} is a folder; --format glb writes one file (e.g. --out face.glb)",
                    args.out.display()
                );
            }
            let script = match &args.animation {
                Some(path) => {
                    let text = std::fs::read_to_string(path)
                        .with_context(|| format!("cannot read {}", path.display()))?;
                    let name = path
                        .file_stem()
                        .map_or("animation".into(), |n| n.to_string_lossy().into_owned());
                    Some((name, Script::parse(&text, &path.display().to_string())?))
                }
                None => None,
            };
            let set = match args.morph_targets {
                TargetsArg::Expressions => ShapeSet::Expressions,
                TargetsArg::Muscles => ShapeSet::Muscles,
                TargetsArg::Arkit => ShapeSet::Arkit,
            };
            let bar = crate::cli::progress::bar(0, "baking", quiet);
            let texture = texture_image(&model)?;
            let clip = script.as_ref().map(|(n, s)| (n.as_str(), s));
            let summary = export_glb(&args.out, &model, set, texture, clip, &|total| {
                bar.set_length(total as u64);
                bar.inc(1);
            })?;
            bar.finish_and_clear();
            if !quiet {
                eprintln!(
                    "wrote {}: skin {} vertices with {} morph targets{}",
                    args.out.display(),
                    summary.skin_vertices,
                    summary.targets,
                    if script.is_some() {
                        ", one animation"
                    } else {
                        ""
                    }
                );
            }
        }
    }
    Ok(())
}
