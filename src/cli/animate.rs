//! `facefit animate`: an expression on a model folder, simulated to equilibrium and written as OBJ
//! (`o skin`, `o eyes`, `o teeth_upper`, `o teeth_lower`; DESIGN §4, §5).

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context as _;

use crate::io::obj_write::{write_obj, ObjMaterial, ObjPart};
use crate::sim::expression::{self, Expression, EXPRESSION_NAMES};
use crate::sim::Animator;

/// Arguments of `facefit animate`.
#[derive(Debug, clap::Args)]
#[command(group(clap::ArgGroup::new("what").required(true).args(["expression", "muscles", "arkit"])))]
#[command(after_help = "\
Examples:
  facefit animate --model adapted --expression happiness --out happy.obj
  facefit animate --model adapted --arkit eyeBlinkLeft --out blink.obj")]
pub struct AnimateArgs {
    /// The model folder (the generic or an adapted model).
    #[arg(long, value_name = "DIR")]
    pub model: PathBuf,
    /// A built-in expression: neutral, happiness, anger, surprise, sadness, disgust, shouting, fear.
    #[arg(long, value_name = "NAME")]
    pub expression: Option<String>,
    /// Muscle contractions in [0, 1], e.g. `zygomaticus_major=0.8,frontalis_inner_left=0.3` (a bare
    /// name sets both sides).
    #[arg(long, value_name = "NAME=A,...")]
    pub muscles: Option<String>,
    /// One of ARKit's blendshapes as `--morph-targets arkit` bakes it (e.g. `mouthSmileLeft`).
    #[arg(long, value_name = "NAME", conflicts_with_all = ["jaw", "eyelids"])]
    pub arkit: Option<String>,
    /// Jaw opening in degrees (overrides the expression's; clamped to the rig's limit).
    #[arg(long, value_name = "DEG", allow_negative_numbers = true)]
    pub jaw: Option<f32>,
    /// Eyelid closure: 0 as modelled, 1 closed, down to −0.5 wide open (overrides the expression's).
    #[arg(long, value_name = "C", allow_negative_numbers = true)]
    pub eyelids: Option<f32>,
    /// The OBJ to write (its .mtl and the texture go beside it).
    #[arg(long, value_name = "F.obj")]
    pub out: PathBuf,
}

/// The controls the arguments ask for.
pub fn requested_expression(args: &AnimateArgs) -> anyhow::Result<Expression> {
    let mut e = match (&args.expression, &args.muscles) {
        (None, None) if args.arkit.is_some() => Expression::default(),
        (Some(name), _) => expression::require(name)?,
        (None, Some(list)) => Expression {
            muscles: expression::parse_muscle_list(list)?,
            ..Default::default()
        },
        (None, None) => anyhow::bail!(
            "give --expression NAME ({}) or --muscles NAME=A,...",
            EXPRESSION_NAMES.join(", ")
        ),
    };
    if let Some(jaw) = args.jaw {
        anyhow::ensure!(jaw.is_finite(), "--jaw must be a number of degrees");
        e.jaw_deg = jaw;
    }
    if let Some(lids) = args.eyelids {
        anyhow::ensure!(lids.is_finite(), "--eyelids must be a number");
        e.eyelids = lids;
    }
    Ok(e)
}

/// Runs `facefit animate`.
pub fn run(args: &AnimateArgs, quiet: bool) -> anyhow::Result<()> {
    use crate::io::guard::{check_output_file, Input};
    check_output_file(&args.out, &[Input::new("the model", &args.model)])
        .map_err(anyhow::Error::msg)?;
    let expression = requested_expression(args)?;
    let model = crate::model::folder::load_model(&args.model)
        .with_context(|| format!("cannot load the model {}", args.model.display()))?;
    let mut animator = Animator::new(&model)
        .with_context(|| format!("cannot animate the model {}", args.model.display()))?;
    match &args.arkit {
        Some(name) => {
            let shapes = crate::sim::arkit::ArkitShapes::bundled()?;
            let shape = shapes.made().find(|s| s.name == *name).with_context(|| {
                let made: Vec<&str> = shapes.made().map(|s| s.name.as_str()).collect();
                format!(
                    "--arkit {name}: not one of the ARKit shapes facefit makes ({})",
                    made.join(", ")
                )
            })?;
            let controls = shape
                .controls(&animator)
                .with_context(|| format!("{}", args.model.display()))?;
            animator.set_controls(controls);
        }
        None => animator
            .set_expression(&expression)
            .with_context(|| format!("{}", args.model.display()))?,
    }
    let start = Instant::now();
    let report = animator.solve_equilibrium_from_rest();
    let elapsed_ms = start.elapsed().as_secs_f64() * 1e3;
    if !report.converged {
        log::warn!(
            "the skin did not reach equilibrium within {} iterations (last step {:.3e} model units)",
            report.iterations,
            report.last_step
        );
    }
    let posed = animator.posed();
    let material = model.texture.as_ref().map(|texture| ObjMaterial {
        name: "skin".to_string(),
        diffuse: [1.0, 1.0, 1.0],
        texture: Some(texture.clone()),
    });
    write_obj(
        &args.out,
        &[
            ObjPart {
                name: "skin",
                mesh: &posed.skin,
            },
            ObjPart {
                name: "eyes",
                mesh: &posed.eyes,
            },
            ObjPart {
                name: "teeth_upper",
                mesh: &posed.teeth_upper,
            },
            ObjPart {
                name: "teeth_lower",
                mesh: &posed.teeth_lower,
            },
        ],
        material.as_ref(),
    )?;
    if !quiet {
        let moved = posed
            .skin
            .positions
            .iter()
            .zip(&model.skin.positions)
            .map(|(a, b)| a.distance(*b))
            .fold(0.0f32, f32::max);
        eprintln!(
            "{} at equilibrium in {elapsed_ms:.1} ms ({} Newton iterations): skin moved up to {:.3} × IOD → {}",
            args.expression
                .as_deref()
                .or(args.arkit.as_deref())
                .unwrap_or("muscles"),
            report.iterations,
            moved / animator.iod(),
            args.out.display()
        );
    }
    Ok(())
}
