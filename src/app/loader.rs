//! Builds a `Session` from real inputs: the bundled sample (a synthetic scan made in memory, so the
//! editor opens ready to click without any file) or a user's scan with its reflectance image. Both get
//! the bundled generic's offscreen-rendered landmark image (§3.1, Fig. 4a) with its six preset from
//! the rig, and the `adapt` pipeline.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use glam::{Vec2, Vec3};

use super::adapt_backend::{ray_locator, reflectance_locator, AdaptPipeline};
use super::session::{PaneSource, SampleTruth, Session, SessionMeshes};
use crate::geom::TriMesh;
use crate::io::landmarks::LANDMARK_NAMES;
use crate::io::mesh::TextureSource;
use crate::model::FaceModel;
use crate::render::landmark_image::render_landmark_image;
use crate::render::GpuContext;
use crate::synth::{GenericCharts, SynthOptions};

/// Size of the generic's landmark image: portrait, like a face.
pub const LANDMARK_IMAGE_SIZE: (u32, u32) = (600, 720);

/// Triangles of the sample scan: dense enough to look like a scan, small enough to open in well under
/// two seconds.
pub const SAMPLE_TRIANGLES: usize = 60_000;

/// Seed of the sample person.
pub const SAMPLE_SEED: u64 = 1;

/// What the editor opens on.
#[derive(Clone, Debug, PartialEq)]
pub enum SessionSource {
    /// The sample: a synthetic scan of seed 1, and the generic model folder (normally the bundled one).
    Sample {
        /// The generic model folder.
        generic: PathBuf,
    },
    /// A user's scan.
    Scan {
        /// The scan mesh (OBJ, PLY, glTF/GLB).
        scan: PathBuf,
        /// Its reflectance image; `None` uses the texture the mesh file names.
        texture: Option<PathBuf>,
        /// The generic model folder.
        generic: PathBuf,
    },
}

/// The bundled generic model folder.
pub fn bundled_generic() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/generic"))
}

impl SessionSource {
    /// The sample on the bundled generic.
    pub fn sample() -> Self {
        Self::Sample {
            generic: bundled_generic(),
        }
    }
}

/// Builds the session `source` names; `gpu` renders the generic's landmark image.
pub fn build_session(gpu: &GpuContext, source: &SessionSource) -> Result<Session, String> {
    let started = Instant::now();
    let session = match source {
        SessionSource::Sample { generic } => sample_session(gpu, generic),
        SessionSource::Scan {
            scan,
            texture,
            generic,
        } => scan_session(gpu, scan, texture.as_deref(), generic),
    }?;
    log::info!(
        "session ready in {:.0} ms",
        started.elapsed().as_secs_f64() * 1000.0
    );
    Ok(session)
}

/// The generic model and its albedo, loaded from `dir`.
fn load_generic(dir: &Path) -> Result<(FaceModel, Option<Arc<image::RgbaImage>>), String> {
    let model = crate::model::folder::load_model(dir)
        .map_err(|e| format!("cannot load the generic model {}: {e}", dir.display()))?;
    let albedo = match &model.texture {
        Some(path) => Some(Arc::new(
            image::open(path)
                .map_err(|e| format!("{}: cannot read the albedo: {e}", path.display()))?
                .to_rgba8(),
        )),
        None => None,
    };
    Ok((model, albedo))
}

/// The sample: the bundled generic (from `generic_dir`) and a synthetic scan of seed 1, made at the
/// same time on two threads.
pub fn sample_session(gpu: &GpuContext, generic_dir: &Path) -> Result<Session, String> {
    let options = SynthOptions {
        seed: SAMPLE_SEED,
        triangles: SAMPLE_TRIANGLES,
        ..SynthOptions::default()
    };
    let (generic, synth) = std::thread::scope(|s| {
        let synth = s.spawn(|| crate::synth::generate_with(&GenericCharts::of_family(), &options));
        let generic = load_generic(generic_dir);
        (
            generic,
            synth
                .join()
                .map_err(|_| "the sample scan could not be made".to_owned()),
        )
    });
    let (generic, albedo) = generic?;
    let synth = synth?;
    let reflectance = image::DynamicImage::ImageRgb8(synth.reflectance).to_rgba8();
    let truth = &synth.truth;
    let mut pixels = [Vec2::ZERO; 6];
    let mut points = [Vec3::ZERO; 6];
    for (i, name) in LANDMARK_NAMES.iter().enumerate() {
        let px = truth
            .landmarks_px
            .get(*name)
            .ok_or_else(|| format!("the sample's truth has no pixel for {name}"))?;
        pixels[i] = Vec2::from_array(*px);
        points[i] = truth
            .landmark(name)
            .ok_or_else(|| format!("the sample's truth has no 3D point for {name}"))?;
    }
    let sample_truth = SampleTruth {
        pixels,
        points,
        iod: truth.iod().unwrap_or(0.0),
    };
    let mut session = assemble(
        gpu,
        generic,
        albedo,
        synth.scan,
        reflectance,
        format!("sample (synthetic, seed {SAMPLE_SEED})"),
    )?;
    session.truth = Some(sample_truth);
    Ok(session)
}

/// A user's scan `scan_path` with its reflectance image (`texture`, else the one the mesh file names).
pub fn scan_session(
    gpu: &GpuContext,
    scan_path: &Path,
    texture: Option<&Path>,
    generic_dir: &Path,
) -> Result<Session, String> {
    let loaded = crate::io::mesh::load_mesh(scan_path).map_err(|e| e.to_string())?;
    for warning in &loaded.warnings {
        log::warn!("{}: {warning}", scan_path.display());
    }
    if loaded.mesh.uvs.is_none() {
        return Err(format!(
            "{}: the scan has no texture coordinates, so its landmarks cannot be clicked on a \
             reflectance image",
            scan_path.display()
        ));
    }
    let named = match &loaded.texture {
        Some(TextureSource::File(path)) => Some(path.as_path()),
        _ => None,
    };
    let image = match (texture.or(named), &loaded.texture) {
        (Some(path), _) => image::open(path)
            .map_err(|e| format!("{}: cannot read the image: {e}", path.display()))?,
        (None, Some(TextureSource::Embedded { bytes, .. })) => image::load_from_memory(bytes)
            .map_err(|e| {
                format!(
                    "{}: cannot decode the embedded texture: {e}",
                    scan_path.display()
                )
            })?,
        (None, _) => {
            return Err(format!(
                "{}: the scan names no texture; give its reflectance image with --texture",
                scan_path.display()
            ))
        }
    };
    let (generic, albedo) = load_generic(generic_dir)?;
    let name = scan_path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    assemble(gpu, generic, albedo, loaded.mesh, image.to_rgba8(), name)
}

/// Puts the panes, the generic's preset and the pipeline together.
fn assemble(
    gpu: &GpuContext,
    generic: FaceModel,
    albedo: Option<Arc<image::RgbaImage>>,
    scan: TriMesh,
    reflectance: image::RgbaImage,
    scan_name: String,
) -> Result<Session, String> {
    let generic = Arc::new(generic);
    let scan = Arc::new(scan);
    let (generic_image, camera) =
        render_landmark_image(gpu, &generic, albedo.clone(), LANDMARK_IMAGE_SIZE)
            .map_err(|e| format!("cannot render the generic's landmark image: {e}"))?;
    let skin = Arc::new(generic.skin.clone());
    let ray_camera = camera;
    let generic_pane = PaneSource {
        name: "bundled generic".into(),
        image: Arc::new(to_color_image(&generic_image)),
        locate: ray_locator(
            skin.clone(),
            Arc::new(move |px| ray_camera.ray_through_pixel(px, LANDMARK_IMAGE_SIZE)),
        ),
    };
    let size = (reflectance.width(), reflectance.height());
    let reflectance = Arc::new(reflectance);
    let scan_pane = PaneSource {
        name: scan_name,
        image: Arc::new(to_color_image(&reflectance)),
        locate: reflectance_locator(scan.clone(), size),
    };
    // The rig's six, where the landmark image shows them.
    let generic_preset = LANDMARK_NAMES.map(|name| {
        let sp = generic.rig.landmarks.get(name)?;
        let [a, b, c] = *generic.skin.triangles.get(sp.triangle as usize)?;
        let corner = |v: u32| generic.skin.positions.get(v as usize).copied();
        let p = crate::geom::bary::interpolate3(sp.bary, corner(a)?, corner(b)?, corner(c)?);
        camera.project(p, LANDMARK_IMAGE_SIZE)
    });
    let pipeline = Arc::new(AdaptPipeline::new(generic.clone(), scan.clone()));
    Ok(Session {
        generic: Some(generic_pane),
        scan: Some(scan_pane),
        generic_preset,
        scan_triangles: scan.triangles.len(),
        pipeline: Some(pipeline),
        meshes: Some(SessionMeshes {
            generic,
            generic_albedo: albedo,
            scan,
            scan_texture: Some(reflectance),
        }),
        truth: None,
    })
}

/// An `image` RGBA buffer as an egui image.
fn to_color_image(image: &image::RgbaImage) -> egui::ColorImage {
    egui::ColorImage::from_rgba_unmultiplied(
        [image.width() as usize, image.height() as usize],
        image.as_raw(),
    )
}
