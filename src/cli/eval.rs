//! `facefit eval`: figures of an adapted model folder as one JSON document on stdout: accuracy against a
//! synthetic scan's `truth.json` when given, `texture_fidelity` against the scan when given, and
//! `expression_transfer` against the generic always.

use std::path::{Path, PathBuf};

use anyhow::Context as _;

use crate::adapt::eval::{evaluate, GroundTruth};

/// Arguments of `facefit eval`.
#[derive(Debug, clap::Args)]
pub struct EvalArgs {
    /// The adapted model folder (`facefit adapt --out`).
    #[arg(long)]
    pub adapted: PathBuf,
    /// The `truth.json` written by `facefit synth`: adds the accuracy figures.
    #[arg(long)]
    pub truth: Option<PathBuf>,
    /// The scan the model was adapted to: adds `texture_fidelity`, and with `--truth` decides which
    /// vertices' truth it covers (default there: the `scan.obj` beside truth.json).
    #[arg(long)]
    pub scan: Option<PathBuf>,
    /// The scan's texture (default: the one the scan file names).
    #[arg(long, requires = "scan")]
    pub texture: Option<PathBuf>,
    /// The generic the model was adapted from, for `expression_transfer` ("bundled": the one built
    /// into facefit).
    #[arg(long, env = "FACEFIT_GENERIC", default_value = "bundled", value_parser = super::adapt::parse_generic)]
    pub generic: PathBuf,
}

/// Runs `facefit eval`.
pub fn run(args: &EvalArgs) -> anyhow::Result<()> {
    let model = crate::model::folder::load_model(&args.adapted)
        .with_context(|| format!("cannot load the adapted model {}", args.adapted.display()))?;
    let scan_path = args.scan.clone().or_else(|| {
        let beside = args.truth.as_ref()?.parent()?.join("scan.obj");
        beside.is_file().then_some(beside)
    });
    let scan = scan_path
        .as_deref()
        .map(crate::io::mesh::load_mesh)
        .transpose()?;
    let mut figures = serde_json::Map::new();
    if let Some(truth_path) = &args.truth {
        let evaluation = truth_figures(
            &model,
            truth_path,
            scan.as_ref().map(|s| &s.mesh),
            &args.adapted,
        )?;
        if let serde_json::Value::Object(map) = serde_json::to_value(&evaluation)? {
            figures.extend(map);
        }
    }
    if let (Some(path), Some(loaded)) = (&args.scan, &scan) {
        let fidelity = scan_texture_fidelity(&model, path, loaded, args.texture.as_deref())?;
        figures.insert("texture_fidelity".into(), serde_json::to_value(fidelity)?);
    }
    let generic = crate::model::folder::load_model(&args.generic)
        .with_context(|| format!("cannot load the generic model {}", args.generic.display()))?;
    let transfer =
        crate::sim::compare::expression_transfer(&generic, &model).with_context(|| {
            format!(
                "cannot compare the expressions of {} with the generic's",
                args.adapted.display()
            )
        })?;
    figures.insert(
        "expression_transfer".into(),
        serde_json::to_value(transfer)?,
    );
    println!("{}", serde_json::to_string_pretty(&figures)?);
    Ok(())
}

/// The figures against `truth.json`.
fn truth_figures(
    model: &crate::model::FaceModel,
    truth_path: &Path,
    scan: Option<&crate::geom::TriMesh>,
    adapted: &Path,
) -> anyhow::Result<crate::adapt::eval::Evaluation> {
    let truth = crate::synth::truth::Truth::load(truth_path)?;
    let surface_path = truth_path
        .parent()
        .unwrap_or(Path::new("."))
        .join(&truth.truth_surface);
    let surface = crate::io::mesh::load_mesh(&surface_path)?.mesh;
    evaluate(
        &model.skin,
        &model.rig,
        &GroundTruth {
            landmarks3d: &truth.landmarks3d,
            correspondence: &truth.correspondence,
            evaluation_points: &truth.evaluation_points,
            surface: &surface,
            scan,
        },
    )
    .with_context(|| {
        format!(
            "{} does not fit {}",
            truth_path.display(),
            adapted.display()
        )
    })
}

/// `texture_fidelity` of the model's skin and albedo against `scan_path`'s colour (`null` when the
/// scan has none, or no point of the skin is within reach of it).
fn scan_texture_fidelity(
    model: &crate::model::FaceModel,
    scan_path: &Path,
    loaded: &crate::io::mesh::LoadedMesh,
    texture: Option<&Path>,
) -> anyhow::Result<Option<crate::adapt::fidelity::TextureFidelity>> {
    use crate::adapt::texture::{ScanColour, Texels};
    let scan_texture = match (texture, &loaded.texture) {
        (Some(t), _) => Some(crate::io::image::load_image(t)?),
        (None, Some(source)) => Some(crate::io::image::load_texture(source)?),
        (None, None) => None,
    };
    let Some(colour) = ScanColour::of(&loaded.mesh, scan_texture.as_ref()) else {
        log::warn!(
            "{}: the scan has no colour; texture_fidelity is null",
            scan_path.display()
        );
        return Ok(None);
    };
    let albedo_path = model
        .texture
        .as_ref()
        .context("the adapted model has no albedo to compare")?;
    let albedo = crate::io::image::load_image(albedo_path)?;
    let landmarks = crate::adapt::landmarks::source_from_rig(&model.skin, &model.rig.landmarks)
        .context("the adapted model's rig does not define its six landmarks")?;
    let points = landmarks.map(|sp| sp.position(&model.skin.positions, &model.skin.triangles));
    let iod = crate::adapt::keypoints::KeyPoints::from_landmarks(&points).iod();
    let bvh = crate::geom::bvh::MeshBvh::from_mesh(&loaded.mesh);
    Ok(crate::adapt::fidelity::texture_fidelity(
        &model.skin,
        Texels::rgba(&albedo),
        &loaded.mesh,
        &bvh,
        &colour,
        iod,
    ))
}
