//! `adapt::run`: the four steps of §3 (plus the refined mode) as one pure function that returns every
//! stage's result, so the editor can show each one, with timings.

use std::sync::Arc;
use std::time::Instant;

use glam::{DAffine3, Mat3, Vec2, Vec3};

use super::control::{Cancelled, Control};
use super::fill::{harmonic_fill, HarmonicFill};
use super::global::{global_fit, try_inverse, GlobalFit, TransformF32 as _};
use super::keypoints::{check_landmarks, KeyPoints, LandmarkError, Landmarks};
use super::landmarks::{
    check_targets, locate_pixels, snap_points, source_from_rig, LocateError, Located,
};
use super::local::{
    drop_inconsistent_matches, match_vertices, LayerRule, ScanMatch, VertexMatch,
    CONSISTENCY_ROUNDS,
};
use super::muscles::{adapt_muscles, transform_muscles};
use super::place::{follow_skin, lid_clearance, loop_centre_and_width, place_behind_loop};
use super::refine::{refine, RefineControl, RefineInput, RefineMemo, RefineOptions};
use super::refine_normal::PatternCache;
use super::report::Timings;
use super::warm::WarmStart;
use crate::geom::bvh::MeshBvh;
use crate::geom::{SurfacePoint, TriMesh};
use crate::io::landmarks::{LandmarksFile, LANDMARK_NAMES};
use crate::model::bindings::SkinBindings;
use crate::model::{FaceModel, FaceParts};

pub use crate::io::method::Method;

/// Options of one adaptation.
#[derive(Clone, Debug, PartialEq)]
pub struct AdaptOptions {
    /// Paper or refined.
    pub method: Method,
    /// Cylinder axis depth behind the eye centre, × IOD (see `adapt::global`).
    pub axis_depth_iod: f32,
    /// Which scan layer a vertex takes where the radial ray crosses several (see `adapt::local`).
    pub layer_rule: LayerRule,
    /// Refined-mode parameters.
    pub refine: RefineOptions,
}

impl Default for AdaptOptions {
    fn default() -> Self {
        Self {
            method: Method::Paper,
            axis_depth_iod: 1.35,
            layer_rule: LayerRule::default(),
            refine: RefineOptions::default(),
        }
    }
}

/// The target landmarks as the user gave them.
#[derive(Clone, Debug, PartialEq)]
pub enum TargetLandmarks {
    /// Pixels on the scan's reflectance image, in `LANDMARK_NAMES` order.
    Pixels {
        /// Pixel positions.
        pixels: [Vec2; 6],
        /// The image's size.
        image_size: (u32, u32),
    },
    /// Surface points in the scan's coordinates.
    Points3d([Vec3; 6]),
    /// Already on the scan (the editor's clicks, each located as it was placed).
    Located([Located; 6]),
}

impl TargetLandmarks {
    /// The targets a landmarks file gives (DESIGN §4): its `points3d` when all six are there, else its
    /// six `pixels` on its `image`. The flag is true when both were given (the points win; callers
    /// warn). The error says what is missing.
    pub fn from_file(file: &LandmarksFile) -> Result<(Self, bool), String> {
        if LANDMARK_NAMES
            .iter()
            .all(|n| file.points3d.contains_key(*n))
        {
            let points = LANDMARK_NAMES.map(|n| Vec3::from_array(file.points3d[n]));
            return Ok((Self::Points3d(points), !file.pixels.is_empty()));
        }
        let image = file
            .image
            .as_ref()
            .ok_or("pixel landmarks need an \"image\"")?;
        let mut pixels = [Vec2::ZERO; 6];
        for (slot, name) in pixels.iter_mut().zip(LANDMARK_NAMES) {
            let p = file
                .pixels
                .get(name)
                .ok_or_else(|| format!("landmark {name} is in neither pixels nor points3d"))?;
            *slot = Vec2::from_array(*p);
        }
        let targets = Self::Pixels {
            pixels,
            image_size: (image.width, image.height),
        };
        Ok((targets, false))
    }
}

/// Why an adaptation could not run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AdaptError {
    /// A target landmark could not be located on the scan.
    #[error("target landmarks: {0}")]
    Target(LocateError),
    /// The target landmarks are degenerate.
    #[error("target landmarks: {0}")]
    TargetShape(LandmarkError),
    /// The generic's landmarks are degenerate or missing.
    #[error("generic model landmarks: {0}")]
    Source(String),
    /// The scan is unusable.
    #[error("scan: {0}")]
    Scan(String),
    /// The caller's cancel flag stopped the run.
    #[error("cancelled")]
    Cancelled,
    /// A fault of facefit's own, not of the inputs.
    #[error("internal error: {0}")]
    Internal(String),
}

impl From<Cancelled> for AdaptError {
    fn from(_: Cancelled) -> Self {
        AdaptError::Cancelled
    }
}

/// What does not depend on the landmarks: computed once per generic and scan, reused while the user drags.
pub struct Prepared {
    /// The generic's skin neighbours and bone bindings (cached with the generic: `FaceModel::skin_bindings`).
    pub bindings: Arc<SkinBindings>,
    /// The scan's BVH (for `points3d` snapping and the refined mode); `None` when not needed.
    pub scan_bvh: Option<MeshBvh>,
    /// The refined mode's normal-equation pattern and its symbolic factorisation, built on the first
    /// refined fit (they depend only on the generic and its six landmarks).
    pub refine_pattern: PatternCache,
    /// Tells this `Prepared` from others, so a `WarmStart` is replayed only on the scan it came from.
    id: u64,
}

impl Prepared {
    /// Builds what `run` needs. `need_scan_bvh`: for `points3d` landmarks or the refined mode. The
    /// generic's part comes from its cache (computed here on the model's first adaptation).
    pub fn new(generic: &FaceModel, scan: &TriMesh, need_scan_bvh: bool) -> Self {
        static NEXT_ID: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
        Self {
            bindings: generic.skin_bindings(),
            scan_bvh: need_scan_bvh.then(|| MeshBvh::from_mesh(scan)),
            refine_pattern: PatternCache::default(),
            id: NEXT_ID.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
        }
    }

    /// This `Prepared`'s identity (for `WarmStart`).
    pub(super) fn id(&self) -> u64 {
        self.id
    }
}

/// The skin after each stage, all in the scan's coordinates (for the editor's stage selector).
#[derive(Clone, Debug, PartialEq)]
pub struct Stages {
    /// The generic's six landmarks on its own skin.
    pub source_landmarks: [SurfacePoint; 6],
    /// Their 3D positions, generic coordinates.
    pub source_points: Landmarks,
    /// The located target landmarks, scan coordinates.
    pub target_points: Landmarks,
    /// How many UV-chart candidates each pixel landmark had (1 for points3d).
    pub target_candidates: [usize; 6],
    /// The global adaptation.
    pub global: GlobalFit,
    /// `scan_from_aligned` (the inverse of Eq. 4).
    pub scan_from_aligned: DAffine3,
    /// Skin after global adaptation.
    pub global_skin: Vec<Vec3>,
    /// Skin after local adaptation (unmatched vertices filled).
    pub local_skin: Vec<Vec3>,
    /// Skin after refinement (refined mode).
    pub refined_skin: Option<Vec<Vec3>>,
    /// Whether the scan was found under each skin vertex (§3.3).
    pub matched: Vec<bool>,
    /// What the local stage made of each skin vertex: the scan triangle and layer it took, or why it
    /// is unmatched.
    pub vertex_matches: Vec<VertexMatch>,
    /// How many of the unmatched vertices met the scan, but on a layer or fold their neighbours did not
    /// (`local::drop_inconsistent_matches`), and were filled instead.
    pub inconsistent_matches: usize,
    /// Eq. 20: the scan's texture coordinate under each skin vertex after the local stage (filled where
    /// unmatched), when the scan has UVs. Bookkeeping only: the adapted skin keeps the generic's UVs and
    /// gets its texture from the bake (`adapt::bake`), which an atlas seam cannot tear.
    pub scan_uvs: Option<Vec<Vec2>>,
}

/// The result of `run`.
#[derive(Clone, Debug, PartialEq)]
pub struct Adapted {
    /// The adapted control model, in the scan's coordinates and units.
    pub model: FaceModel,
    /// Every stage's result.
    pub stages: Stages,
    /// Stage timings.
    pub timings: Timings,
    /// What was assumed or unusual.
    pub warnings: Vec<String>,
}

/// The warnings of a fit about the skin vertices that the fill placed, one per reason (the editor
/// offers to show them): no scan under them, only scan layers far from them, or a match that would
/// have folded the skin.
pub fn filled_warnings(matches: &[VertexMatch]) -> Vec<String> {
    let count = |is: fn(&VertexMatch) -> bool| matches.iter().filter(|m| is(m)).count();
    let no_scan = count(|m| matches!(m, VertexMatch::NoScan));
    let far = count(|m| matches!(m, VertexMatch::FarLayers { .. }));
    let inconsistent = count(|m| matches!(m, VertexMatch::Inconsistent));
    [
        (no_scan, format!(
            "{no_scan} skin vertices had no scan under them (holes or beyond the scan's border); their displacement was filled smoothly from their neighbours"
        )),
        (far, format!(
            "{far} skin vertices met the scan only far from them (another part of the head along their ray: an ear, the neck, hair); their displacement was filled smoothly from their neighbours"
        )),
        (inconsistent, format!(
            "{inconsistent} skin vertices met the scan on a layer or fold their neighbours did not (they would have made slivers); the fill placed them"
        )),
    ]
    .into_iter()
    .filter(|(n, _)| *n > 0)
    .map(|(_, text)| text)
    .collect()
}

fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

/// Prepares and runs the pipeline: the convenience form of `run_prepared`.
pub fn run(
    generic: &FaceModel,
    scan: &TriMesh,
    target: &TargetLandmarks,
    source: Option<[SurfacePoint; 6]>,
    options: &AdaptOptions,
    control: &Control<'_>,
) -> Result<Adapted, AdaptError> {
    // The generic's own bindings belong to the loaded generic, not to this scan (DESIGN §5's `prepare`
    // is the scan's acceleration structures): fill its cache before the clock starts.
    generic.skin_bindings();
    let t = Instant::now();
    control.report(0.0, "prepare");
    let need_bvh =
        options.method == Method::Refined || matches!(target, TargetLandmarks::Points3d(_));
    let prepared = Prepared::new(generic, scan, need_bvh);
    let prepare_ms = ms(t);
    control.check()?;
    let mut adapted = run_prepared(&prepared, generic, scan, target, source, options, control)?;
    adapted.timings.prepare = prepare_ms;
    adapted.timings.total += prepare_ms;
    Ok(adapted)
}

/// The pipeline on prepared structures (`timings.prepare` is left 0: the caller owns that cost).
/// `control` receives progress and can cancel between stages and refinement iterations. For repeated
/// refined fits of one scan, `warm::run_prepared_warm` gives the same result faster.
pub fn run_prepared(
    prepared: &Prepared,
    generic: &FaceModel,
    scan: &TriMesh,
    target: &TargetLandmarks,
    source: Option<[SurfacePoint; 6]>,
    options: &AdaptOptions,
    control: &Control<'_>,
) -> Result<Adapted, AdaptError> {
    run_stages(
        prepared, generic, scan, target, source, options, control, None, false,
    )
    .map(|(adapted, _)| adapted)
}

/// `run_prepared`, replaying `warm` in the refinement when it belongs to this fit and, with `record`,
/// returning this fit's `WarmStart` (refined mode).
#[allow(clippy::too_many_arguments)]
pub(super) fn run_stages(
    prepared: &Prepared,
    generic: &FaceModel,
    scan: &TriMesh,
    target: &TargetLandmarks,
    source: Option<[SurfacePoint; 6]>,
    options: &AdaptOptions,
    control: &Control<'_>,
    warm: Option<&WarmStart>,
    record: bool,
) -> Result<(Adapted, Option<WarmStart>), AdaptError> {
    // Fractions of the run at each stage's start: the refinement dominates a refined run, the local
    // stage a paper one.
    let (local_end, refine_end) = match options.method {
        Method::Paper => (0.7, 0.7),
        Method::Refined => (0.15, 0.9),
    };
    let mut timings = Timings::default();
    let mut warnings = Vec::new();
    if scan.triangles.is_empty() {
        return Err(AdaptError::Scan("the scan has no triangles".into()));
    }

    // §3.1: landmark location (Eqs. 1–3).
    control.check()?;
    control.report(0.0, "landmarks");
    let t = Instant::now();
    let landmarks = locate_landmarks(prepared, generic, scan, target, source, &mut warnings)?;
    timings.landmarks = ms(t);

    // §3.2: global adaptation (Eqs. 4–16).
    control.check()?;
    control.report(0.02, "global");
    let t = Instant::now();
    let global = adapt_global(generic, &landmarks, options.axis_depth_iod)?;
    timings.global = ms(t);

    // §3.3: local adaptation (Eqs. 17–20), then the fill of unmatched vertices. In refined mode the
    // refinement starts from the global stage, not from this, so the two run side by side; the local
    // skin is the refined mode's answer only where its normal equations cannot be solved.
    control.check()?;
    control.report(0.05, "local");
    let local_stage = || {
        let t = Instant::now();
        let mut local_warnings = Vec::new();
        let local = adapt_local(
            prepared,
            generic,
            scan,
            &landmarks,
            &global,
            options,
            &mut local_warnings,
        );
        (local, local_warnings, ms(t))
    };
    let mut next_warm = None;
    let t = Instant::now();
    let (local, refined_aligned) = match (options.method, prepared.scan_bvh.as_ref()) {
        (Method::Paper, _) => (local_stage(), None),
        (Method::Refined, None) => {
            return Err(AdaptError::Internal(
                "the refined mode needs the scan's BVH".into(),
            ))
        }
        (Method::Refined, Some(bvh)) => std::thread::scope(|threads| {
            let local = threads.spawn(local_stage);
            let source_landmarks = &landmarks.source_landmarks;
            let targets = landmarks
                .target_points
                .map(|p| global.fit.aligned_from_scan.point(p));
            let started = Instant::now();
            let refined = refine(
                &RefineControl {
                    control,
                    from: local_end,
                    to: refine_end,
                },
                &options.refine,
                &RefineInput {
                    scan,
                    bvh,
                    scan_from_aligned: &global.scan_from_aligned,
                    triangles: &generic.skin.triangles,
                    neighbours: &prepared.bindings.neighbours,
                    global: &global.skin,
                    regions: &generic.rig.regions,
                    landmarks: source_landmarks,
                    targets: &targets,
                },
                RefineMemo {
                    pattern: &prepared.refine_pattern,
                    previous: warm.and_then(|w| w.trace_for(prepared, options, source_landmarks)),
                    record,
                },
            );
            let refine_ms = ms(started);
            let local = local
                .join()
                .map_err(|_| AdaptError::Internal("the local stage's thread panicked".into()))?;
            let refined = refined?;
            next_warm = refined
                .trace
                .map(|trace| WarmStart::new(prepared, options, source_landmarks, trace));
            Ok::<_, AdaptError>((local, Some((refined.skin, refine_ms))))
        })?,
    };
    let (local, local_warnings, local_ms) = local;
    warnings.extend(local_warnings);
    timings.local = local_ms;
    // The local stage and the refinement side by side: together they took this long.
    let side_by_side_ms = ms(t);
    let refined_aligned = refined_aligned.and_then(|(skin, refine_ms)| {
        timings.refine = refine_ms;
        skin
    });
    let final_aligned = refined_aligned.as_ref().unwrap_or(&local.skin);

    // §3.4: muscle layer adaptation (Eqs. 21–30), then the parts that ride along.
    control.check()?;
    control.report(refine_end, "muscles");
    let t = Instant::now();
    let model = adapt_layers(prepared, generic, &global, final_aligned, &mut warnings);
    timings.muscles = ms(t);
    // Wall time: in refined mode the local stage and the refinement overlap, and count once.
    timings.total = timings.landmarks + timings.global + side_by_side_ms + timings.muscles;

    let to_scan = |skin: &[Vec3]| -> Vec<Vec3> {
        skin.iter()
            .map(|&p| global.scan_from_aligned.point(p))
            .collect()
    };
    let stages = Stages {
        source_landmarks: landmarks.source_landmarks,
        source_points: landmarks.source_points,
        target_points: landmarks.target_points,
        target_candidates: landmarks.target_candidates,
        global: global.fit,
        scan_from_aligned: global.scan_from_aligned,
        global_skin: to_scan(&global.skin),
        local_skin: to_scan(&local.skin),
        refined_skin: refined_aligned.as_deref().map(to_scan),
        matched: local.matched,
        vertex_matches: local.vertex_matches,
        inconsistent_matches: local.inconsistent,
        scan_uvs: local.scan_uvs,
    };
    control.report(1.0, "done");
    let adapted = Adapted {
        model,
        stages,
        timings,
        warnings,
    };
    Ok((adapted, next_warm))
}

/// §3.1's result: both landmark sets and their key points (Eqs. 2–3).
struct LocatedLandmarks {
    source_landmarks: [SurfacePoint; 6],
    source_points: Landmarks,
    source_keys: KeyPoints,
    target_points: Landmarks,
    target_candidates: [usize; 6],
    target_keys: KeyPoints,
}

/// §3.1 (Eqs. 1–3): the generic's landmarks on its skin (the rig's unless `source` gives them) and the
/// targets located on the scan, both checked for a face's shape.
fn locate_landmarks(
    prepared: &Prepared,
    generic: &FaceModel,
    scan: &TriMesh,
    target: &TargetLandmarks,
    source: Option<[SurfacePoint; 6]>,
    warnings: &mut Vec<String>,
) -> Result<LocatedLandmarks, AdaptError> {
    let source_landmarks = match source {
        Some(s) => s,
        None => source_from_rig(&generic.skin, &generic.rig.landmarks).ok_or_else(|| {
            AdaptError::Source(format!(
                "the rig must define all six landmarks ({}) on the skin",
                LANDMARK_NAMES.join(", ")
            ))
        })?,
    };
    let source_points: Landmarks =
        source_landmarks.map(|sp| sp.position(&generic.skin.positions, &generic.skin.triangles));
    let source_keys =
        check_landmarks(&source_points).map_err(|e| AdaptError::Source(e.to_string()))?;
    let located = match target {
        TargetLandmarks::Pixels { pixels, image_size } => {
            locate_pixels(scan, pixels, *image_size, Vec3::Z).map_err(AdaptError::Target)?
        }
        TargetLandmarks::Points3d(points) => {
            let bvh = prepared.scan_bvh.as_ref().ok_or_else(|| {
                AdaptError::Internal("points3d landmarks need the scan's BVH".into())
            })?;
            snap_points(bvh, points).map_err(AdaptError::Target)?
        }
        TargetLandmarks::Located(located) => *located,
    };
    check_targets(scan, &located, Vec3::Z, warnings).map_err(AdaptError::Target)?;
    let (target_points, target_candidates) =
        (located.map(|l| l.position), located.map(|l| l.candidates));
    let target_keys = check_landmarks(&target_points).map_err(AdaptError::TargetShape)?;
    Ok(LocatedLandmarks {
        source_landmarks,
        source_points,
        source_keys,
        target_points,
        target_candidates,
        target_keys,
    })
}

/// §3.2's result and the frames the later stages work in.
struct Global {
    /// Eqs. 4–16.
    fit: GlobalFit,
    /// The inverse of Eq. 4.
    scan_from_aligned: DAffine3,
    /// The generic's skin after Eq. 11, aligned frame.
    skin: Vec<Vec3>,
}

/// §3.2 (Eqs. 4–16): the global fit and the generic's skin under it.
fn adapt_global(
    generic: &FaceModel,
    landmarks: &LocatedLandmarks,
    axis_depth_iod: f32,
) -> Result<Global, AdaptError> {
    let fit = global_fit(
        &landmarks.target_keys,
        &landmarks.source_keys,
        axis_depth_iod,
    );
    let scan_from_aligned = try_inverse(&fit.aligned_from_scan)
        .ok_or_else(|| AdaptError::Scan("the landmarks give a singular alignment".into()))?;
    let skin = generic
        .skin
        .positions
        .iter()
        .map(|&p| fit.aligned_from_generic.point(p))
        .collect();
    Ok(Global {
        fit,
        scan_from_aligned,
        skin,
    })
}

/// §3.3's result, aligned frame.
struct Local {
    /// Whether the scan was found under each skin vertex.
    matched: Vec<bool>,
    /// What became of each skin vertex.
    vertex_matches: Vec<VertexMatch>,
    /// How many matches `drop_inconsistent_matches` gave to the fill.
    inconsistent: usize,
    /// The skin, unmatched vertices filled.
    skin: Vec<Vec3>,
    /// Eq. 20's texture coordinates, when the scan has UVs.
    scan_uvs: Option<Vec<Vec2>>,
}

/// §3.3 (Eqs. 17–20): each skin vertex matched along its radial ray, the rest filled harmonically.
fn adapt_local(
    prepared: &Prepared,
    generic: &FaceModel,
    scan: &TriMesh,
    landmarks: &LocatedLandmarks,
    global: &Global,
    options: &AdaptOptions,
    warnings: &mut Vec<String>,
) -> Local {
    let global_aligned = &global.skin;
    let radius = options.axis_depth_iod * landmarks.target_keys.iod();
    // The scan enters the aligned frame inside the matching, which reads each scan vertex once.
    let found = match_vertices(
        &global.fit.cylinder,
        radius,
        &global.fit.aligned_from_scan,
        scan,
        global_aligned,
        options.layer_rule,
    );
    let mut matches: Vec<Option<ScanMatch>> = found.iter().map(|f| f.ok()).collect();
    let neighbours = &prepared.bindings.neighbours;
    // Eq. 19 and the fill, then the matches that make slivers go to the fill too (a few rounds: a
    // refill can squeeze the next triangle).
    let mut inconsistent = 0;
    let mut fill_rounds = 0;
    let (matched, fill, local_aligned) = loop {
        let matched: Vec<bool> = matches.iter().map(Option::is_some).collect();
        let mut displacement: Vec<Vec3> = matches
            .iter()
            .zip(global_aligned)
            .map(|(m, g)| m.map_or(Vec3::ZERO, |m| m.position - *g))
            .collect();
        let fill = HarmonicFill::new(neighbours, &matched);
        fill.apply(neighbours, &mut displacement);
        let local: Vec<Vec3> = global_aligned
            .iter()
            .zip(&displacement)
            .map(|(g, d)| *g + *d)
            .collect();
        fill_rounds += 1;
        let dropped = if fill_rounds <= CONSISTENCY_ROUNDS {
            drop_inconsistent_matches(
                &mut matches,
                &local,
                global_aligned,
                &generic.skin.triangles,
                neighbours,
            )
        } else {
            0
        };
        if dropped == 0 {
            break (matched, fill, local);
        }
        inconsistent += dropped;
    };
    let unmatched = fill.unknown_count();
    let scan_uvs = scan
        .uvs
        .as_ref()
        .map(|_| fill_uvs(&matches, neighbours, &matched, &fill));
    let vertex_matches: Vec<VertexMatch> = found
        .iter()
        .zip(&matches)
        .map(|(f, kept)| VertexMatch::of(f, kept.as_ref()))
        .collect();
    debug_assert_eq!(
        unmatched,
        vertex_matches
            .iter()
            .filter(|m| !matches!(m, VertexMatch::Matched { .. }))
            .count()
    );
    warnings.extend(filled_warnings(&vertex_matches));
    Local {
        matched,
        vertex_matches,
        inconsistent,
        skin: local_aligned,
        scan_uvs,
    }
}

/// §3.4 (Eqs. 21–30) and the parts that ride along: the muscles, the bones bound to the skin, the eyes
/// and teeth placed behind their openings, and the skin itself, all taken to the scan's frame.
/// `final_aligned` is the skin after the last stage (local or refined), aligned frame.
fn adapt_layers(
    prepared: &Prepared,
    generic: &FaceModel,
    global: &Global,
    final_aligned: &[Vec3],
    warnings: &mut Vec<String>,
) -> FaceModel {
    let fit = &global.fit;
    let scan_from_aligned = &global.scan_from_aligned;
    let global_aligned = &global.skin;
    let tris = &generic.skin.triangles;
    let mut muscles = adapt_muscles(
        &generic.rig.muscles,
        &fit.aligned_from_generic,
        tris,
        global_aligned,
        final_aligned,
    );
    transform_muscles(&mut muscles, scan_from_aligned);
    let to_scan = |points: &mut Vec<Vec3>| {
        for p in points.iter_mut() {
            *p = scan_from_aligned.point(*p);
        }
    };
    let follow = |mesh: &TriMesh, bindings: &[SurfacePoint]| {
        let mut out = mesh.clone();
        let mut pts: Vec<Vec3> = mesh
            .positions
            .iter()
            .map(|&p| fit.aligned_from_generic.point(p))
            .collect();
        follow_skin(&mut pts, bindings, tris, global_aligned, final_aligned);
        to_scan(&mut pts);
        out.positions = pts;
        if out.normals.is_some() {
            out.normals = Some(out.compute_vertex_normals());
        }
        out
    };
    let skull = follow(&generic.skull, &prepared.bindings.skull);
    let jaw = follow(&generic.jaw, &prepared.bindings.jaw);
    let mut pivot = vec![fit
        .aligned_from_generic
        .point(Vec3::from_array(generic.rig.jaw.pivot))];
    follow_skin(
        &mut pivot,
        &[prepared.bindings.pivot],
        tris,
        global_aligned,
        final_aligned,
    );
    to_scan(&mut pivot);

    let rot_generic_to_aligned = rotation_part(fit);
    let scan_rot = scan_from_aligned.matrix3.as_mat3();
    let (eyes, rig_eyes, right_eye_vertices) = place_eyes(
        generic,
        final_aligned,
        rot_generic_to_aligned,
        scan_from_aligned,
        warnings,
    );
    let (teeth_upper, teeth_lower) =
        place_teeth(generic, global, final_aligned, rot_generic_to_aligned);

    let mut skin = generic.skin.clone();
    skin.positions = final_aligned
        .iter()
        .map(|&p| scan_from_aligned.point(p))
        .collect();
    if skin.normals.is_some() {
        skin.normals = Some(skin.compute_vertex_normals());
    }
    let mut rig = generic.rig.clone();
    rig.muscles = muscles;
    rig.eyes = rig_eyes;
    // The tissue layer rides on the skull the way the muscles do (Eq. 26): the generic's anchors, on
    // the same skull triangles, which moved with the skin.
    if rig.tissue_anchors.is_none() {
        rig.tissue_anchors = prepared.bindings.tissue.clone();
    }
    rig.jaw.pivot = pivot[0].to_array();
    rig.jaw.axis = (scan_rot * (rot_generic_to_aligned * Vec3::from_array(generic.rig.jaw.axis)))
        .normalize_or_zero()
        .to_array();
    FaceModel::new(FaceParts {
        skin,
        skull,
        jaw,
        eyes,
        right_eye_vertices,
        teeth_upper,
        teeth_lower,
        rig,
        texture: None,
    })
}

/// Both teeth rows, scan frame: they keep their offset from the mouth loop's centre (the one
/// `place_behind_loop` measures), or follow Eq. 11 alone when the rig has no mouth loop.
fn place_teeth(
    generic: &FaceModel,
    global: &Global,
    skin_aligned: &[Vec3],
    rotation: Mat3,
) -> (TriMesh, TriMesh) {
    let mouth = &generic.rig.regions.mouth_loop;
    let placement =
        loop_centre_and_width(&generic.skin.positions, mouth).and_then(|(centre, _)| {
            place_behind_loop(
                mouth,
                centre,
                &generic.skin.positions,
                skin_aligned,
                rotation,
            )
        });
    let scan_rot = global.scan_from_aligned.matrix3.as_mat3();
    let place_in_scan = |mesh: &TriMesh| {
        let mut out = mesh.clone();
        match placement {
            Some(p) => p.apply(&mut out),
            None => {
                out.positions = mesh
                    .positions
                    .iter()
                    .map(|&q| global.fit.aligned_from_generic.point(q))
                    .collect()
            }
        }
        for q in &mut out.positions {
            *q = global.scan_from_aligned.point(*q);
        }
        if let Some(normals) = &mut out.normals {
            for n in normals {
                *n = (scan_rot * *n).normalize_or_zero();
            }
        }
        out
    };
    (
        place_in_scan(&generic.teeth_upper),
        place_in_scan(&generic.teeth_lower),
    )
}

/// The rotation `R` of Eq. 11 (its linear part is `S R`).
fn rotation_part(fit: &GlobalFit) -> Mat3 {
    (glam::DMat3::from_diagonal(fit.scale.recip()) * fit.aligned_from_generic.matrix3).as_mat3()
}

/// Eq. 20's texture coordinates for matched vertices, harmonically filled for the rest (with the
/// displacement's factored system when the same vertices are known, as they are for a scan with UVs).
fn fill_uvs(
    matches: &[Option<super::local::ScanMatch>],
    neighbours: &[Vec<u32>],
    matched: &[bool],
    matched_fill: &HarmonicFill,
) -> Vec<Vec2> {
    let known: Vec<bool> = matches
        .iter()
        .map(|m| m.and_then(|m| m.uv).is_some())
        .collect();
    let mut uv3: Vec<Vec3> = matches
        .iter()
        .map(|m| m.and_then(|m| m.uv).map_or(Vec3::ZERO, |uv| uv.extend(0.0)))
        .collect();
    if known == matched {
        matched_fill.apply(neighbours, &mut uv3);
    } else {
        harmonic_fill(neighbours, &known, &mut uv3);
    }
    uv3.iter().map(|p| p.truncate()).collect()
}

/// Moving an eyeball back by less than this fraction of its radius to clear the lids is not reported.
const LID_CLEARANCE_REPORTED: f32 = 0.05;

/// The gap, as a fraction of the eyeball's radius, that auto-placement leaves between the eyeball and the
/// skin in front of it, so the lids' triangles (not only their vertices) cover it. The generic's own lids
/// clear its eyeballs by 5.7 %, so the generic fitted to itself keeps its eyes where they are.
const LID_MARGIN: f32 = 0.02;

/// Places both eyeballs behind the adapted eye openings, then back until the lids cover them; returns the eyes mesh (scan frame), the rig's
/// eyes and the right eye's vertex count.
fn place_eyes(
    generic: &FaceModel,
    skin_aligned: &[Vec3],
    rotation: Mat3,
    scan_from_aligned: &DAffine3,
    warnings: &mut Vec<String>,
) -> (TriMesh, Vec<crate::io::rig::EyeRig>, u32) {
    let mut eyes = generic.eyes.clone();
    let mut rig_eyes = generic.rig.eyes.clone();
    let split = (generic.right_eye_vertices as usize).min(eyes.positions.len());
    let regions = &generic.rig.regions;
    for eye in &mut rig_eyes {
        let (loop_vertices, range) = match eye.name.as_str() {
            "right" => (&regions.eye_loop_right, 0..split),
            _ => (&regions.eye_loop_left, split..eyes.positions.len()),
        };
        let centre = Vec3::from_array(eye.centre);
        let Some(mut p) = place_behind_loop(
            loop_vertices,
            centre,
            &generic.skin.positions,
            skin_aligned,
            rotation,
        ) else {
            warnings.push(format!(
                "the {} eye opening loop is missing from the rig; the eyeball was not placed",
                eye.name
            ));
            continue;
        };
        // The lids were fitted to the scan, the eyeball only to the opening: move it back until the
        // skin in front of it (the lids, over a closed or hooded eye) covers it with a small margin
        // (`lid_clearance`), at most by its radius.
        let radius = eye.radius * p.scale;
        let back = (rotation * Vec3::NEG_Z).normalize_or_zero();
        let shift = lid_clearance(
            p.point(centre),
            radius * (1.0 + LID_MARGIN),
            back,
            skin_aligned,
        );
        if shift > 0.0 {
            let shift = shift.min(radius);
            p.centre_new += back * shift;
            if shift > LID_CLEARANCE_REPORTED * radius {
                warnings.push(format!(
                    "the {} eyeball was moved back by {:.2} x its radius so that the eyelids cover it",
                    eye.name,
                    shift / radius
                ));
            }
        }
        for q in &mut eyes.positions[range.clone()] {
            *q = scan_from_aligned.point(p.point(*q));
        }
        if let Some(normals) = &mut eyes.normals {
            let r = scan_from_aligned.matrix3.as_mat3() * rotation;
            for n in &mut normals[range] {
                *n = (r * *n).normalize_or_zero();
            }
        }
        eye.centre = scan_from_aligned.point(p.point(centre)).to_array();
        eye.radius *= p.scale;
    }
    (eyes, rig_eyes, split as u32)
}
