//! `report.json` of an adapted model (DESIGN §5): timings, counts and fit quality.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::bake::{bake_albedo, BAKE_REACH_IOD};
use super::fidelity::{texture_fidelity, TextureFidelity};
use super::texture::{ScanColour, Texels};

/// Per-stage wall-clock times, milliseconds. `total` = prepare + landmarks + global + local + muscles
/// in paper mode; in refined mode the local stage runs beside the refinement, so `total` counts the
/// longer of the two (their wall time together) instead of both. File I/O and the quality metrics
/// below are outside it.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Timings {
    /// Acceleration structures for this scan (the generic's own bindings are cached with the model).
    pub prepare: f64,
    /// §3.1.
    pub landmarks: f64,
    /// §3.2.
    pub global: f64,
    /// §3.3.
    pub local: f64,
    /// The refined mode's iterations (0 in paper mode).
    pub refine: f64,
    /// §3.4, plus the skull, jaw, eyes and teeth.
    pub muscles: f64,
    /// The wall time of all of the above.
    pub total: f64,
}

/// Mean / RMS / max of a set of distances.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct DistanceStats {
    /// Mean.
    pub mean: f64,
    /// Root mean square.
    pub rms: f64,
    /// Maximum.
    pub max: f64,
}

impl DistanceStats {
    /// Statistics of `values` (zeros for an empty set).
    pub fn of(values: impl IntoIterator<Item = f64>) -> Self {
        let (mut n, mut sum, mut sq, mut max) = (0usize, 0.0, 0.0, 0.0f64);
        for v in values {
            n += 1;
            sum += v;
            sq += v * v;
            max = max.max(v);
        }
        if n == 0 {
            return Self::default();
        }
        Self {
            mean: sum / n as f64,
            rms: (sq / n as f64).sqrt(),
            max,
        }
    }

    /// The same statistics divided by `iod`.
    pub fn scaled(&self, iod: f64) -> Self {
        Self {
            mean: self.mean / iod,
            rms: self.rms / iod,
            max: self.max / iod,
        }
    }
}

/// The report of one adaptation (DESIGN §5 names its keys; other tools read them).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Report {
    /// `paper` or `refined`.
    pub method: String,
    /// Stage timings.
    pub timings_ms: Timings,
    /// Number of skin vertices.
    pub skin_vertices: usize,
    /// Skin vertices with no scan under them, filled from their neighbours.
    pub unmatched_vertices: usize,
    /// Of those, the ones that met the scan on a layer or fold their neighbours did not: filled, because
    /// their match would have folded the skin.
    #[serde(default)]
    pub inconsistent_matches: usize,
    /// Triangles whose normal turned more than 90° from the global stage.
    pub flipped_triangles: usize,
    /// The adapted skin's lowest triangle quality (`geom::quality::triangle_quality`: 1 equilateral,
    /// 0 degenerate); slivers are what slow the explicit simulation.
    #[serde(default)]
    pub min_triangle_quality: f64,
    /// Target inter-ocular distance, scan units.
    pub iod: f64,
    /// The scan's unit (`"unknown"` when the file does not say).
    pub units: String,
    /// Millimetres per scan unit, and whether it is an estimate from the IOD.
    pub mm_per_unit: f64,
    /// True when `mm_per_unit` was estimated from the IOD (adult mean 63 mm).
    pub mm_per_unit_estimated: bool,
    /// Adapted skin vertices to the scan surface, scan units.
    pub surface_distance: DistanceStats,
    /// The same / IOD.
    pub surface_distance_iod: DistanceStats,
    /// Distance of each adapted landmark to its target, scan units.
    pub landmark_residuals: BTreeMap<String, f64>,
    /// The same / IOD.
    pub landmark_residuals_iod: BTreeMap<String, f64>,
    /// The baked albedo's colour against the scan's own (`adapt::fidelity`); `None` for a scan
    /// without colour.
    #[serde(default)]
    pub texture_fidelity: Option<TextureFidelity>,
    /// How the albedo was made; `None` for a scan without colour (the generic's albedo is kept).
    #[serde(default)]
    pub texture_bake: Option<BakeSummary>,
    /// Anything assumed or unusual (units estimated, overlapping UV charts, filled holes).
    pub warnings: Vec<String>,
}

/// What the texture bake did, for `report.json`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct BakeSummary {
    /// Width and height of `albedo.png`, texels.
    pub size: u32,
    /// The share of the skin's texels filled from their neighbours (no scan within reach: holes,
    /// beyond the border).
    pub filled_fraction: f64,
    /// `texture` (the scan's image through its own UVs) or `vertex_colors`.
    pub source: String,
    /// Wall time of the bake, milliseconds (outside `timings_ms`).
    pub ms: f64,
}

/// The adult mean inter-ocular distance (eye centre to eye centre), mm, used to estimate the unit of a
/// scan whose file does not say (DESIGN §2). Farkas (1994) gives ex–ex ≈ 90 mm and en–en ≈ 33 mm, whose
/// mean puts the eye centres about 61–63 mm apart.
pub const ADULT_IOD_MM: f64 = 63.0;

/// Millimetres per unit for a named unit, or `None` for an unknown one.
pub fn mm_per_named_unit(units: &str) -> Option<f64> {
    match units.to_ascii_lowercase().as_str() {
        "mm" | "millimetre" | "millimeter" | "millimetres" | "millimeters" => Some(1.0),
        "cm" | "centimetre" | "centimeter" => Some(10.0),
        "m" | "metre" | "meter" | "metres" | "meters" => Some(1000.0),
        "um" | "µm" | "micrometre" | "micrometer" => Some(1e-3),
        "in" | "inch" | "inches" => Some(25.4),
        _ => None,
    }
}

/// `(units, mm_per_unit, estimated)` for a scan: from its unit when known, else estimated from `iod`.
pub fn scan_units(units: Option<&str>, iod: f64) -> (String, f64, bool) {
    match units.and_then(|u| mm_per_named_unit(u).map(|mm| (u, mm))) {
        Some((u, mm)) => (u.to_string(), mm, false),
        None => (
            "unknown".to_string(),
            ADULT_IOD_MM / iod.max(f64::MIN_POSITIVE),
            true,
        ),
    }
}

/// Builds the report of an adaptation. The quality metrics need the scan's BVH (built by the caller
/// when the pipeline did not); their cost is not in `timings_ms`.
pub fn build_report(
    adapted: &super::Adapted,
    method: super::Method,
    scan_bvh: &crate::geom::bvh::MeshBvh,
    units: Option<&str>,
) -> Report {
    use crate::io::landmarks::LANDMARK_NAMES;
    let skin = &adapted.model.skin;
    let stages = &adapted.stages;
    let iod = super::keypoints::KeyPoints::from_landmarks(&stages.target_points).iod() as f64;
    let (units, mm_per_unit, estimated) = scan_units(units, iod);
    let surface = DistanceStats::of(
        scan_bvh
            .closest_points(&skin.positions)
            .into_iter()
            .flatten()
            .map(|c| c.distance as f64),
    );
    let mut landmark_residuals = BTreeMap::new();
    let mut landmark_residuals_iod = BTreeMap::new();
    for (i, name) in LANDMARK_NAMES.iter().enumerate() {
        let p = stages.source_landmarks[i].position(&skin.positions, &skin.triangles);
        let r = p.distance(stages.target_points[i]) as f64;
        landmark_residuals.insert(name.to_string(), r);
        landmark_residuals_iod.insert(name.to_string(), r / iod);
    }
    let mut warnings = adapted.warnings.clone();
    if estimated {
        warnings.push(format!(
            "the scan's unit is unknown; estimated {mm_per_unit:.4} mm per unit from its IOD of {iod:.4} against the adult mean of {ADULT_IOD_MM} mm"
        ));
    }
    let final_skin = stages.refined_skin.as_ref().unwrap_or(&stages.local_skin);
    Report {
        method: method.name().to_string(),
        timings_ms: adapted.timings.clone(),
        skin_vertices: skin.positions.len(),
        unmatched_vertices: stages.matched.iter().filter(|m| !**m).count(),
        inconsistent_matches: stages.inconsistent_matches,
        flipped_triangles: crate::geom::quality::flipped_triangles(
            &skin.triangles,
            &stages.global_skin,
            final_skin,
        ),
        min_triangle_quality: f64::from(crate::geom::quality::min_triangle_quality(
            &skin.triangles,
            &skin.positions,
        )),
        iod,
        units,
        mm_per_unit,
        mm_per_unit_estimated: estimated,
        surface_distance_iod: surface.scaled(iod),
        surface_distance: surface,
        landmark_residuals,
        landmark_residuals_iod,
        texture_fidelity: None,
        texture_bake: None,
        warnings,
    }
}
/// `adapted.model` as facefit writes it: its rig records the scan's unit from `report` (DESIGN §2).
pub fn model_with_units(adapted: &super::Adapted, report: &Report) -> crate::model::FaceModel {
    let mut model = adapted.model.clone();
    model.rig.units = report.units.clone();
    model.rig.mm_per_unit = report.mm_per_unit as f32;
    model.rig.mm_per_unit_estimated = report.mm_per_unit_estimated;
    model
}

/// The albedo an adapted folder carries (DESIGN §4): the scan's colour (`texture` through its UVs, else
/// its vertex colours) baked into the generic's UV layout at `size`², or, for a scan without colour,
/// the generic's own albedo. Records the bake and its `texture_fidelity` in `report`. `adapted`'s skin
/// must have the generic's UVs (as `adapt::run` leaves it).
#[allow(clippy::too_many_arguments)]
pub fn adapted_albedo(
    adapted: &super::Adapted,
    report: &mut Report,
    scan: &crate::geom::TriMesh,
    scan_bvh: &crate::geom::bvh::MeshBvh,
    texture: Option<&image::RgbaImage>,
    generic: &crate::model::FaceModel,
    size: u32,
    control: &super::Control<'_>,
) -> anyhow::Result<image::RgbImage> {
    use anyhow::Context as _;
    let Some(colour) = ScanColour::of(scan, texture) else {
        if texture.is_some() {
            report.warnings.push(
                "the scan has a texture but no texture coordinates to read it by; the generic's albedo was kept".into(),
            );
        } else {
            report
                .warnings
                .push("the scan has no colour; the generic's neutral albedo was kept".into());
        }
        let path = generic
            .texture
            .as_ref()
            .context("the scan has no colour and the generic model has no albedo to use instead")?;
        return Ok(image::DynamicImage::ImageRgba8(crate::io::image::load_image(path)?).to_rgb8());
    };
    let t = std::time::Instant::now();
    let skin = &adapted.model.skin;
    let baked = bake_albedo(
        skin,
        scan,
        scan_bvh,
        &colour,
        size,
        BAKE_REACH_IOD * report.iod as f32,
        control,
    )?;
    let ms = t.elapsed().as_secs_f64() * 1e3;
    if baked.filled_fraction > 0.01 {
        report.warnings.push(format!(
            "{:.1} % of the skin's texture had no scan within reach (holes or beyond the border) and was filled from its neighbours",
            100.0 * baked.filled_fraction
        ));
    }
    report.texture_fidelity = texture_fidelity(
        skin,
        Texels::rgb(&baked.image),
        scan,
        scan_bvh,
        &colour,
        report.iod as f32,
    );
    report.texture_bake = Some(BakeSummary {
        size,
        filled_fraction: baked.filled_fraction,
        source: match colour {
            ScanColour::Texture { .. } => "texture",
            ScanColour::Vertex(_) => "vertex_colors",
        }
        .into(),
        ms,
    });
    Ok(baked.image)
}

/// Writes the adapted model folder (DESIGN §4) with its `report.json`, `albedo` (from
/// `adapted_albedo`) and output manifest, as a whole (`io::atomic::write_folder_atomic`): the output
/// of `facefit adapt` and of the editor's File > Export. The caller checks `out` first
/// (`io::guard::check_output_folder`).
pub fn write_adapted_folder(
    out: &std::path::Path,
    adapted: &super::Adapted,
    report: &Report,
    albedo: &image::RgbImage,
) -> anyhow::Result<Vec<std::path::PathBuf>> {
    use crate::io::guard::{OutputKind, MANIFEST};
    use anyhow::Context as _;
    let model = model_with_units(adapted, report);
    crate::io::atomic::write_folder_atomic(out, |dir| {
        let mut written = crate::model::folder::save_model(dir, &model, albedo)
            .with_context(|| format!("cannot write {}", out.display()))?;
        for (name, text) in [
            ("report.json", serde_json::to_string_pretty(report)?),
            (MANIFEST, OutputKind::Adapted.manifest()),
        ] {
            let path = dir.join(name);
            crate::io::atomic::write_atomic_bytes(&path, text.as_bytes())
                .with_context(|| format!("cannot write {}", out.join(name).display()))?;
            written.push(path);
        }
        Ok(written)
    })
}
