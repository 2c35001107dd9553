//! Putting a synthetic scan together: sample the person's chart densely, render the reflectance image,
//! apply the scanner's artefacts and pose, and record the ground truth.

use std::collections::BTreeMap;

use glam::{Affine3A, Vec2, Vec3};
use image::RgbImage;
use rayon::prelude::*;

use crate::geom::TriMesh;
use crate::io::landmarks::{LandmarkImage, LandmarksFile, LANDMARKS_FORMAT};

use super::artefacts::{add_normal_noise, compact, HolePlan};
use super::charts::GenericCharts;
use super::grid::{chart_is_mirrored, chart_metric, grid_dims, jittered_grid, ChartGrid};
use super::options::SynthOptions;
use super::person::Person;
use super::pose::scan_from_person;
use super::reflectance::{rasterize, shade, FrontalCamera};
use super::truth::{Truth, TRUTH_FORMAT};
use crate::model::shape::FaceParams;

/// File name of the reflectance image beside scan.obj.
pub const REFLECTANCE_FILE: &str = "reflectance.png";
/// File name of the noise-free truth surface beside truth.json.
pub const TRUTH_SURFACE_FILE: &str = "truth_surface.obj";

/// Triangles of the coarse trial sampling that measures how much of the chart the holes remove.
const PROBE_TRIANGLES: usize = 30_000;

/// A synthetic scan with its ground truth; `write_scan` writes it as a folder.
#[derive(Clone, Debug)]
pub struct SynthScan {
    /// The scan as a scanner delivers it: posed, in its units, with artefacts, UVs into `reflectance`.
    pub scan: TriMesh,
    /// The frontal reflectance image.
    pub reflectance: RgbImage,
    /// The six landmarks' pixels on `reflectance` (format `facefit-landmarks/1`).
    pub landmarks: LandmarksFile,
    /// The exact answer.
    pub truth: Truth,
    /// The same sampling without noise or holes, posed and in the scan's units.
    pub truth_surface: TriMesh,
    /// The pose and unit change from the person's (the generic's) frame to the scan's.
    pub scan_from_person: Affine3A,
    /// The person's face parameters.
    pub person: FaceParams,
}

/// Scans `surface` as `options` asks; `generic` supplies the chart coordinates the truth is given at.
/// Deterministic: the same inputs give the same scan, bit for bit.
pub fn generate_from(
    surface: &Person,
    generic: &GenericCharts,
    options: &SynthOptions,
) -> SynthScan {
    let (lo, hi) = surface.chart_bounds();
    let point = |c: Vec2| surface.point(c);
    let metric = chart_metric(lo, hi, &point);
    let flip = chart_is_mirrored(lo, hi, &point);
    let extent_mm = (hi - lo) * metric;
    let seed = options.seed;

    // Random holes stay clear of the landmarks (a person must be able to click them) and of the
    // evaluation points (so their error measures the fit, not a missing patch).
    let keep_visible: Vec<Vec2> = generic
        .landmarks
        .values()
        .chain(generic.evaluation_points.values())
        .copied()
        .collect();
    let mouth_y_mm = ["mouth_left", "mouth_right"]
        .iter()
        .filter_map(|n| generic.landmarks.get(*n))
        .map(|&c| surface.point(c).y)
        .sum::<f32>()
        / 2.0;
    let plan = options
        .holes
        .then(|| HolePlan::new(lo, hi, metric, seed, &keep_visible, mouth_y_mm));

    // Holes remove a share of the chart that does not depend on density: measure it on a coarse
    // sampling and sample the real one denser by that much, so the scan still has the requested count.
    let target = options.target_triangles();
    let density = match &plan {
        Some(plan) => {
            let dims = grid_dims(target.min(PROBE_TRIANGLES), extent_mm);
            let probe = sample(surface, jittered_grid(lo, hi, dims, metric, seed, flip));
            let keep = keeps(surface, &probe.0, &probe.1, plan);
            let kept = keep.iter().filter(|k| **k).count().max(1);
            (target as f64 * probe.1.triangles.len() as f64 / kept as f64) as usize
        }
        None => target,
    };
    let (grid, person) = sample(
        surface,
        jittered_grid(lo, hi, grid_dims(density, extent_mm), metric, seed, flip),
    );
    let normals = person.compute_vertex_normals();

    // The reflectance image sees the person as they are, before any artefact or pose.
    let (bounds_lo, bounds_hi) = person.bounds().unwrap_or((Vec3::splat(-1.0), Vec3::ONE));
    let camera = FrontalCamera::framing(bounds_lo, bounds_hi, options.effective_image_size());
    let raster = rasterize(
        &camera,
        &person.positions,
        &normals,
        &grid.chart,
        &person.triangles,
    );
    let reflectance = shade(&raster, &|c| surface.albedo(c));

    let keep = match &plan {
        Some(plan) => keeps(surface, &grid, &person, plan),
        None => vec![true; person.triangles.len()],
    };
    let (scan_triangles, scan_source) = compact(person.positions.len(), &person.triangles, &keep);
    let mut measured = person.positions.clone();
    add_normal_noise(&mut measured, &normals, options.effective_noise_mm(), seed);

    let scan_from_person = scan_from_person(options);
    let to_scan = |p: Vec3| scan_from_person.transform_point3(p);
    let mut scan = TriMesh::new(
        scan_source
            .iter()
            .map(|&i| to_scan(measured[i as usize]))
            .collect(),
        scan_triangles,
    );
    // A scanner's texture coordinates come from the camera that took the image: the projection of the
    // true surface point into it.
    scan.uvs = Some(
        scan_source
            .iter()
            .map(|&i| camera.uv(person.positions[i as usize]))
            .collect(),
    );
    let truth_surface = TriMesh::new(
        person.positions.iter().map(|&p| to_scan(p)).collect(),
        person.triangles.clone(),
    );

    let (width, height) = camera.size;
    let landmarks_px: BTreeMap<String, [f32; 2]> = generic
        .landmarks
        .iter()
        .map(|(name, &c)| (name.clone(), camera.pixel(surface.point(c)).to_array()))
        .collect();
    let on_person = |charts: &BTreeMap<String, Vec2>| -> BTreeMap<String, [f32; 3]> {
        charts
            .iter()
            .map(|(name, &c)| (name.clone(), to_scan(surface.point(c)).to_array()))
            .collect()
    };
    let truth = Truth {
        format: TRUTH_FORMAT.into(),
        units: options.units.symbol().into(),
        seed,
        landmarks3d: on_person(&generic.landmarks),
        landmarks_px: landmarks_px.clone(),
        correspondence: generic
            .skin
            .par_iter()
            .map(|&c| to_scan(surface.point(c)).to_array())
            .collect(),
        evaluation_points: on_person(&generic.evaluation_points),
        truth_surface: TRUTH_SURFACE_FILE.into(),
        scan_from_generic: glam::Mat4::from(scan_from_person).to_cols_array(),
    };
    let landmarks = LandmarksFile {
        format: LANDMARKS_FORMAT.into(),
        image: Some(LandmarkImage {
            path: REFLECTANCE_FILE.into(),
            width,
            height,
        }),
        pixels: landmarks_px,
        points3d: BTreeMap::new(),
    };
    SynthScan {
        scan,
        reflectance,
        landmarks,
        truth,
        truth_surface,
        scan_from_person,
        person: surface.shape.params.clone(),
    }
}

/// The surface at every vertex of a chart grid, in millimetres in the person's frame.
fn sample(surface: &Person, grid: ChartGrid) -> (ChartGrid, TriMesh) {
    let positions: Vec<Vec3> = grid.chart.par_iter().map(|&c| surface.point(c)).collect();
    let mesh = TriMesh::new(positions, grid.triangles.clone());
    (grid, mesh)
}

/// Which triangles of a sampled grid the scanner keeps under `plan`.
fn keeps(surface: &Person, grid: &ChartGrid, mesh: &TriMesh, plan: &HolePlan) -> Vec<bool> {
    mesh.triangles
        .par_iter()
        .enumerate()
        .map(|(t, &[a, b, c])| {
            let chart =
                (grid.chart[a as usize] + grid.chart[b as usize] + grid.chart[c as usize]) / 3.0;
            let [pa, pb, pc] = mesh.corners(t);
            let normal = (pb - pa).cross(pc - pa).normalize_or_zero();
            plan.keeps(chart, (pa + pb + pc) / 3.0, normal, surface.nostril(chart))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::landmarks::LANDMARK_NAMES;
    use crate::model::shape::FaceShape;

    /// The face family's named points, with the named points also standing in for skin vertices.
    fn charts() -> GenericCharts {
        let named = |names: &[&str]| -> BTreeMap<String, Vec2> {
            names
                .iter()
                .filter_map(|n| Some((n.to_string(), FaceShape::landmark_chart(n)?)))
                .collect()
        };
        let landmarks = named(&LANDMARK_NAMES);
        GenericCharts {
            skin: landmarks.values().copied().collect(),
            landmarks,
            evaluation_points: named(&["pronasale", "pogonion", "nasion"]),
        }
    }
}
