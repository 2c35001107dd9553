//! Builds a `Session` from real inputs: the bundled sample (a synthetic scan made in memory, so the
//! editor opens ready to click without any file) or a user's scan, with its reflectance image when it
//! has one and its own offscreen render (`scan_render`) in any case where a GPU is there. Both get
//! the bundled generic's offscreen-rendered landmark image (§3.1, Fig. 4a) with its six preset from
//! the rig, and the `adapt` pipeline.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use glam::{Vec2, Vec3};

use super::adapt_backend::AdaptPipeline;
use super::locate::{ray_locator, reflectance_locator, PaneSource, LANDMARK_IMAGE_SIZE};
use super::scan_render::ScanRender;
use super::session::{Pipeline, SampleTruth, ScanOrigin, Session, SessionMeshes};
use crate::geom::bvh::MeshBvh;
use crate::geom::TriMesh;
use crate::io::landmarks::LANDMARK_NAMES;
use crate::io::mesh::TextureSource;
use crate::model::FaceModel;
use crate::render::landmark_image::render_landmark_image;
use crate::render::GpuContext;
use crate::synth::{Family, GenericCharts, SynthOptions};

/// Triangles of the sample scan: dense enough to look like a scan, small enough to open in well under
/// two seconds.
pub const SAMPLE_TRIANGLES: usize = 60_000;

/// Seed of the sample person.
pub const SAMPLE_SEED: u64 = 1;

/// What the editor opens on.
#[derive(Clone, Debug, PartialEq)]
pub enum SessionSource {
    /// The sample: a synthetic scan, and the generic model folder (normally the bundled one).
    Sample {
        /// The generic model folder.
        generic: PathBuf,
        /// The person's seed (`SAMPLE_SEED` for the bundled sample).
        seed: u64,
        /// About this many triangles (`SAMPLE_TRIANGLES` for the bundled sample).
        triangles: usize,
    },
    /// A user's scan.
    Scan {
        /// The scan mesh (OBJ, PLY, STL, glTF/GLB).
        scan: PathBuf,
        /// Its reflectance image; `None` uses the texture the mesh file names.
        texture: Option<PathBuf>,
        /// The generic model folder.
        generic: PathBuf,
    },
}

/// The bundled generic model folder.
pub fn bundled_generic() -> PathBuf {
    crate::model::bundled::bundled_dir()
}

impl SessionSource {
    /// The sample on the bundled generic.
    pub fn sample() -> Self {
        Self::sample_on(bundled_generic())
    }

    /// The bundled sample on the generic model folder `generic`.
    pub fn sample_on(generic: PathBuf) -> Self {
        Self::Sample {
            generic,
            seed: SAMPLE_SEED,
            triangles: SAMPLE_TRIANGLES,
        }
    }
}

/// Builds the session `source` names; `gpu` renders the generic's landmark image.
pub fn build_session(gpu: &GpuContext, source: &SessionSource) -> Result<Session, String> {
    let started = Instant::now();
    let session = match source {
        SessionSource::Sample {
            generic,
            seed,
            triangles,
        } => sample_session_seeded(gpu, generic, *seed, *triangles),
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
    sample_session_with(gpu, generic_dir, SAMPLE_TRIANGLES)
}

/// The sample with a scan of about `triangles` triangles (the editor bench's 120k-triangle scan).
pub fn sample_session_with(
    gpu: &GpuContext,
    generic_dir: &Path,
    triangles: usize,
) -> Result<Session, String> {
    sample_session_seeded(gpu, generic_dir, SAMPLE_SEED, triangles)
}

/// A synthetic scan of person `seed` with about `triangles` triangles on the generic in `generic_dir`
/// (what a project on the sample reopens).
pub fn sample_session_seeded(
    gpu: &GpuContext,
    generic_dir: &Path,
    seed: u64,
    triangles: usize,
) -> Result<Session, String> {
    // The sample person of the uniform family, as projects that name the sample were made on.
    let options = SynthOptions {
        seed,
        triangles,
        family: Family::Uniform,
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
    let generic = generic_part(
        gpu,
        generic,
        albedo,
        "bundled generic".to_owned(),
        generic_dir,
    )?;
    let mut scan = scan_part(
        Some(gpu),
        synth.scan,
        Some(reflectance),
        format!("sample (synthetic, seed {seed})"),
    );
    scan.units = Some(options.units.symbol().to_owned());
    let mut session = assemble_parts(generic, scan);
    session.truth = Some(sample_truth);
    session.scan_origin = Some(ScanOrigin::Sample { seed, triangles });
    Ok(session)
}

/// A user's scan `scan_path` with its reflectance image (`texture`, else the one the mesh file names).
pub fn scan_session(
    gpu: &GpuContext,
    scan_path: &Path,
    texture: Option<&Path>,
    generic_dir: &Path,
) -> Result<Session, String> {
    let scan = load_scan(Some(gpu), scan_path, texture)?;
    let generic = load_generic_part(gpu, generic_dir)?;
    let mut session = assemble_parts(generic, scan);
    session.scan_origin = Some(ScanOrigin::File {
        path: scan_path.to_path_buf(),
        texture: texture.map(Path::to_path_buf),
    });
    Ok(session)
}

/// The scan side of a session, read from files (a GPU context is all it needs of the window, so it can
/// load on a worker thread).
#[derive(Clone)]
pub struct ScanPart {
    /// The reflectance-image pane and its pixel -> scan point locator, when the scan has a texture.
    pub pane: Option<PaneSource>,
    /// The scan mesh.
    pub mesh: Arc<TriMesh>,
    /// The reflectance image, for the 3D view's textured scan.
    pub texture: Option<Arc<image::RgbaImage>>,
    /// The scan's own render for its pane (made where a GPU is given).
    pub render: Option<ScanRender>,
    /// The unit the scan file names, if any.
    pub units: Option<String>,
    /// What was odd but not fatal (a texture that could not be read, so the render stands in).
    pub warnings: Vec<String>,
}

/// The generic side of a session: the model, its albedo, its rendered landmark image with the rig's
/// six preset on it.
#[derive(Clone)]
pub struct GenericPart {
    /// The generic control model.
    pub model: Arc<FaceModel>,
    /// Its albedo texture.
    pub albedo: Option<Arc<image::RgbaImage>>,
    /// The left landmark pane.
    pub pane: PaneSource,
    /// The rig's six, as pixels on the landmark image.
    pub preset: [Option<Vec2>; 6],
    /// The folder it was loaded from.
    pub dir: PathBuf,
}

/// Reads the scan `scan_path` (any mesh `io::mesh::load_mesh` reads) with its reflectance image:
/// `texture`, else the image the mesh file names or embeds. A scan without texture coordinates or a
/// texture is landmarked on its own render, made on `gpu`; without a GPU such a scan is refused.
/// Errors name the file and the problem.
pub fn load_scan(
    gpu: Option<&GpuContext>,
    scan_path: &Path,
    texture: Option<&Path>,
) -> Result<ScanPart, String> {
    let loaded = crate::io::mesh::load_mesh(scan_path).map_err(|e| e.to_string())?;
    for warning in &loaded.warnings {
        log::warn!("{}: {warning}", scan_path.display());
    }
    let mut warnings = Vec::new();
    let has_uvs = loaded.mesh.uvs.is_some();
    if texture.is_some() && !has_uvs {
        return Err(format!(
            "{}: the scan has no texture coordinates, so the image given cannot be mapped onto it;              open it without a texture to landmark it on its render",
            scan_path.display()
        ));
    }
    let image = match (texture, &loaded.texture) {
        (Some(path), _) => Some(
            image::open(path)
                .map_err(|e| format!("{}: cannot read the image: {e}", path.display()))?,
        ),
        (None, _) if !has_uvs => None,
        (None, Some(TextureSource::File(path))) => match image::open(path) {
            Ok(image) => Some(image),
            Err(e) => {
                warnings.push(format!(
                    "{}: cannot read the texture it names ({}: {e}); showing its render",
                    scan_path.display(),
                    path.display()
                ));
                None
            }
        },
        (None, Some(TextureSource::Embedded { bytes, .. })) => {
            match image::load_from_memory(bytes) {
                Ok(image) => Some(image),
                Err(e) => {
                    warnings.push(format!(
                        "{}: cannot decode the embedded texture ({e}); showing its render",
                        scan_path.display()
                    ));
                    None
                }
            }
        }
        (None, None) => None,
    };
    if image.is_none() && gpu.is_none() {
        return Err(format!(
            "{}: the scan has no texture, and rendering it for its landmarks needs the window's GPU",
            scan_path.display()
        ));
    }
    let name = file_name(scan_path);
    let mut part = scan_part(gpu, loaded.mesh, image.map(|i| i.to_rgba8()), name);
    part.units = loaded.units;
    part.warnings.extend(warnings);
    if part.pane.is_none() && part.render.is_none() {
        let why = part.warnings.join("; ");
        return Err(format!("{}: {why}", scan_path.display()));
    }
    Ok(part)
}

/// The scan side from a mesh and its reflectance image (if any); with `gpu`, also its render.
fn scan_part(
    gpu: Option<&GpuContext>,
    scan: TriMesh,
    reflectance: Option<image::RgbaImage>,
    name: String,
) -> ScanPart {
    let mesh = Arc::new(scan);
    let texture = reflectance.map(Arc::new);
    let pane = texture.as_ref().map(|t| reflectance_pane(&mesh, t, name));
    let mut warnings = Vec::new();
    let render = gpu.and_then(|gpu| {
        let bvh = Arc::new(MeshBvh::from_mesh(&mesh));
        ScanRender::new(gpu, mesh.clone(), bvh)
            .map_err(|e| warnings.push(e))
            .ok()
    });
    ScanPart {
        pane,
        mesh,
        texture,
        render,
        units: None,
        warnings,
    }
}

/// The pane of the reflectance image `texture` over `mesh`'s UVs.
fn reflectance_pane(mesh: &Arc<TriMesh>, texture: &image::RgbaImage, name: String) -> PaneSource {
    PaneSource {
        name,
        image: Arc::new(to_color_image(texture)),
        locate: reflectance_locator(mesh.clone(), (texture.width(), texture.height())),
    }
}

/// The scan pane with a new reflectance image `path` over the same scan mesh (its render, if any, is
/// kept by the caller).
pub fn load_reflectance(scan: &Arc<TriMesh>, path: &Path) -> Result<ScanPart, String> {
    if scan.uvs.is_none() {
        return Err(format!(
            "{}: the scan has no texture coordinates, so an image cannot be mapped onto it",
            path.display()
        ));
    }
    let image = image::open(path)
        .map_err(|e| format!("{}: cannot read the image: {e}", path.display()))?
        .to_rgba8();
    let texture = Arc::new(image);
    Ok(ScanPart {
        pane: Some(reflectance_pane(scan, &texture, file_name(path))),
        mesh: scan.clone(),
        texture: Some(texture),
        render: None,
        units: None,
        warnings: Vec::new(),
    })
}

/// Loads the generic model folder `dir` and renders its landmark image on `gpu`.
pub fn load_generic_part(gpu: &GpuContext, dir: &Path) -> Result<GenericPart, String> {
    let (model, albedo) = load_generic(dir)?;
    let name = if dir == bundled_generic() {
        "bundled generic".to_owned()
    } else {
        file_name(dir)
    };
    generic_part(gpu, model, albedo, name, dir)
}

/// The generic side: renders the landmark image and places the rig's six on it.
fn generic_part(
    gpu: &GpuContext,
    generic: FaceModel,
    albedo: Option<Arc<image::RgbaImage>>,
    name: String,
    dir: &Path,
) -> Result<GenericPart, String> {
    let generic = Arc::new(generic);
    let (generic_image, camera) =
        render_landmark_image(gpu, &generic, albedo.clone(), LANDMARK_IMAGE_SIZE)
            .map_err(|e| format!("cannot render the generic's landmark image: {e}"))?;
    let skin = Arc::new(generic.skin.clone());
    let bvh = Arc::new(MeshBvh::from_mesh(&skin));
    let ray_camera = camera;
    let pane = PaneSource {
        name,
        image: Arc::new(to_color_image(&generic_image)),
        locate: ray_locator(
            skin,
            bvh,
            Arc::new(move |px| ray_camera.ray_through_pixel(px, LANDMARK_IMAGE_SIZE)),
        ),
    };
    // The rig's six, where the landmark image shows them.
    let preset = LANDMARK_NAMES.map(|name| {
        let sp = generic.rig.landmarks.get(name)?;
        let [a, b, c] = *generic.skin.triangles.get(sp.triangle as usize)?;
        let corner = |v: u32| generic.skin.positions.get(v as usize).copied();
        let p = crate::geom::bary::interpolate3(sp.bary, corner(a)?, corner(b)?, corner(c)?);
        camera.project(p, LANDMARK_IMAGE_SIZE)
    });
    Ok(GenericPart {
        model: generic,
        albedo,
        pane,
        preset,
        dir: dir.to_path_buf(),
    })
}

/// The pipeline on `generic` and `scan`, with the scan's acceleration structures built (a worker's job
/// for a large scan).
pub fn prepare_pipeline(generic: &Arc<FaceModel>, scan: &Arc<TriMesh>) -> Arc<dyn Pipeline> {
    Arc::new(AdaptPipeline::new(generic.clone(), scan.clone()))
}

/// A whole session from its two sides.
pub fn assemble_parts(generic: GenericPart, scan: ScanPart) -> Session {
    let pipeline = prepare_pipeline(&generic.model, &scan.mesh);
    Session {
        generic: Some(generic.pane),
        scan: scan.pane,
        scan_render: scan.render,
        generic_preset: generic.preset,
        scan_triangles: scan.mesh.triangles.len(),
        pipeline: Some(pipeline),
        meshes: Some(SessionMeshes {
            generic: generic.model,
            generic_albedo: generic.albedo,
            scan: scan.mesh,
            scan_texture: scan.texture,
        }),
        truth: None,
        scan_origin: None,
        generic_dir: Some(generic.dir),
        scan_units: scan.units,
        warnings: scan.warnings,
    }
}

/// The last component of `path`, for pane headers.
fn file_name(path: &Path) -> String {
    path.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| path.display().to_string())
}

/// An `image` RGBA buffer as an egui image.
fn to_color_image(image: &image::RgbaImage) -> egui::ColorImage {
    egui::ColorImage::from_rgba_unmultiplied(
        [image.width() as usize, image.height() as usize],
        image.as_raw(),
    )
}
