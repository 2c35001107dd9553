//! `facefit adapt`: the pipeline, headless; writes the adapted model folder with `report.json`.

use std::path::{Path, PathBuf};

use anyhow::Context as _;

use crate::adapt::report::build_report;
use crate::adapt::{AdaptOptions, Method, TargetLandmarks};
use crate::geom::bvh::MeshBvh;
use crate::io::landmarks::LandmarksFile;
use crate::io::mesh::load_mesh_with_limit;

/// Arguments of `facefit adapt`.
#[derive(Debug, clap::Args)]
#[command(after_help = "\
The paper's pipeline (Zhang, Sim & Tan 2004): the six landmarks located on the scan (§3.1, Eq. 1), \
global adaptation (§3.2, Eqs. 2-16), local adaptation by cylindrical projection (§3.3, Eqs. 17-20) \
and muscle adaptation (§3.4, Eqs. 21-25); `refined` adds closest-point iterations after §3.3.

Examples:
  facefit synth --out person --seed 2
  facefit adapt --scan person/scan.obj --landmarks person/landmarks.json --out adapted
  facefit adapt --scan head.stl --units mm --landmarks head.pp --method refined --out head-adapted
  facefit adapt --scan head.obj --landmarks head.csv --out head-adapted --force --json > report.json")]
pub struct AdaptArgs {
    /// The scan (OBJ, PLY, STL, glTF or GLB).
    #[arg(long)]
    pub scan: PathBuf,
    /// The scan's reflectance/texture image (default: the one the scan file names).
    #[arg(long)]
    pub texture: Option<PathBuf>,
    /// The target landmarks: `facefit-landmarks/1` JSON, MeshLab PickPoints `.pp`, or `.csv`
    /// (`name,x,y,z`, or `name,u,v` pixels on the scan's texture).
    #[arg(long)]
    pub landmarks: PathBuf,
    /// The generic model folder ("bundled": the one built into facefit).
    #[arg(long, env = "FACEFIT_GENERIC", default_value = "bundled", value_parser = parse_generic)]
    pub generic: PathBuf,
    /// `paper` (§3 as published) or `refined` (closest-point refinement beyond the paper).
    #[arg(long, value_enum, default_value_t = Method::Paper)]
    pub method: Method,
    /// The scan's length unit; without it the unit is the one the file states, else estimated from the
    /// IOD against the adult mean (and reported as an estimate).
    #[arg(long, value_enum)]
    pub units: Option<UnitArg>,
    /// Width and height of the baked `albedo.png`, texels.
    #[arg(long, value_name = "N", default_value_t = crate::adapt::bake::DEFAULT_TEXTURE_SIZE,
          value_parser = clap::value_parser!(u32).range(16..=8192))]
    pub texture_size: u32,
    /// Replace an earlier facefit output in `--out` (never a folder of other files, nor an input).
    #[arg(long)]
    pub force: bool,
    /// Also print the report (report.json's content) on stdout.
    #[arg(long)]
    pub json: bool,
    /// The output folder.
    #[arg(long)]
    pub out: PathBuf,
    /// Refuse scans with more triangles than this, before reading them whole (default: the
    /// `FACEFIT_MAX_TRIANGLES` environment variable, else 5 000 000).
    #[arg(long, value_name = "N")]
    pub max_triangles: Option<usize>,
}

/// `--units` values: the length unit of a scan's coordinates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum UnitArg {
    /// Millimetres.
    Mm,
    /// Centimetres.
    Cm,
    /// Metres.
    M,
    /// Inches.
    In,
}

impl UnitArg {
    /// The unit's symbol, as `report.json` and `rig.json` record it.
    pub fn symbol(self) -> &'static str {
        match self {
            UnitArg::Mm => "mm",
            UnitArg::Cm => "cm",
            UnitArg::M => "m",
            UnitArg::In => "in",
        }
    }
}

/// The bundled generic model folder.
pub fn default_generic() -> PathBuf {
    crate::model::bundled::bundled_dir()
}

/// `--generic`'s value: a folder, or "bundled" for the one built into facefit.
pub fn parse_generic(value: &str) -> Result<PathBuf, String> {
    Ok(if value == crate::model::bundled::BUNDLED {
        default_generic()
    } else {
        PathBuf::from(value)
    })
}

/// Target landmarks from a landmarks file (`points3d` win over `pixels`, with a warning).
pub fn target_landmarks(file: &LandmarksFile, path: &Path) -> anyhow::Result<TargetLandmarks> {
    let (targets, both) =
        TargetLandmarks::from_file(file).map_err(|m| anyhow::anyhow!("{}: {m}", path.display()))?;
    if both {
        log::warn!(
            "{}: both points3d and pixels are given; using points3d",
            path.display()
        );
    }
    Ok(targets)
}

/// Runs `facefit adapt`.
pub fn run(args: &AdaptArgs, quiet: bool) -> anyhow::Result<()> {
    use crate::io::guard::{check_output_folder, Input, OutputKind};
    let mut inputs = vec![
        Input::new("the scan", &args.scan),
        Input::new("the landmarks", &args.landmarks),
        Input::new("the generic model", &args.generic),
    ];
    if let Some(texture) = &args.texture {
        inputs.push(Input::new("the texture", texture));
    }
    check_output_folder(&args.out, OutputKind::Adapted, &inputs, args.force)
        .map_err(anyhow::Error::msg)?;
    let generic = crate::model::folder::load_model(&args.generic)
        .with_context(|| format!("cannot load the generic model {}", args.generic.display()))?;
    let limit = crate::cli::limits::scan_triangle_limit(args.max_triangles)?;
    let loaded = load_mesh_with_limit(&args.scan, limit)?;
    for w in &loaded.warnings {
        log::warn!("{}: {w}", args.scan.display());
    }
    let texture = match (&args.texture, &loaded.texture) {
        (Some(t), _) => Some(crate::io::image::load_image(t)?),
        (None, Some(source)) => Some(crate::io::image::load_texture(source)?),
        (None, None) => None,
    };
    let mut landmarks = LandmarksFile::load(&args.landmarks)?;
    // Pixels from a CSV do not name their image: they are on the scan's texture.
    if landmarks.image.is_none() && !landmarks.pixels.is_empty() {
        let image = texture.as_ref().with_context(|| {
            format!(
                "{}: its pixels need the scan's texture to lie on, and {} has none",
                args.landmarks.display(),
                args.scan.display()
            )
        })?;
        landmarks.image = Some(crate::io::landmarks::LandmarkImage {
            path: String::new(),
            width: image.width(),
            height: image.height(),
        });
    }
    let target = target_landmarks(&landmarks, &args.landmarks)?;
    let options = AdaptOptions {
        method: args.method,
        ..Default::default()
    };
    // The bar follows the stages (and the refinement's iterations); nothing cancels a CLI run.
    let bar = super::progress::bar(100, "adapt", quiet);
    let show = |p: crate::adapt::Progress| {
        bar.set_message(p.stage);
        bar.set_position((p.fraction * 100.0).round() as u64);
    };
    let never = std::sync::atomic::AtomicBool::new(false);
    let adapted = crate::adapt::run(
        &generic,
        &loaded.mesh,
        &target,
        None,
        &options,
        &crate::adapt::Control::new(&never, &show),
    )
    .with_context(|| format!("cannot adapt to {}", args.scan.display()))?;
    bar.finish_and_clear();
    let bvh = MeshBvh::from_mesh(&loaded.mesh);
    let units = args
        .units
        .map(|u| u.symbol().to_owned())
        .or(loaded.units.clone());
    let mut report = build_report(&adapted, options.method, &bvh, units.as_deref());
    let albedo = crate::adapt::report::adapted_albedo(
        &adapted,
        &mut report,
        &loaded.mesh,
        &bvh,
        texture.as_ref(),
        &generic,
        args.texture_size,
        &crate::adapt::Control::none(),
    )
    .with_context(|| format!("cannot bake the texture of {}", args.scan.display()))?;
    crate::adapt::report::write_adapted_folder(&args.out, &adapted, &report, &albedo)?;
    for w in &report.warnings {
        log::warn!("{w}");
    }
    if !quiet {
        // What was assumed about the scan's unit, on the line the user reads.
        let units = if report.mm_per_unit_estimated {
            format!(
                "unit unknown, taken as {:.4} mm from the IOD",
                report.mm_per_unit
            )
        } else {
            format!("unit {} ({} mm)", report.units, report.mm_per_unit)
        };
        eprintln!(
            "adapted {} ({} mode) in {:.1} ms: surface rms {:.4} × IOD, {} unmatched, {} flipped, {units} → {}",
            args.scan.display(),
            report.method,
            report.timings_ms.total,
            report.surface_distance_iod.rms,
            report.unmatched_vertices,
            report.flipped_triangles,
            args.out.display()
        );
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    }
    Ok(())
}
