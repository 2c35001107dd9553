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
use super::grid::{chart_is_mirrored, chart_metric, grid_dims, jittered_grid};
use super::options::SynthOptions;
use super::person::Person;
use super::pose::scan_from_person;
use super::refine::{refine_long_edges, ChartMesh};
use super::reflectance::{rasterize, shade, FrontalCamera};
use super::truth::{Truth, TRUTH_FORMAT};
use crate::model::shape::FaceParams;

/// File name of the reflectance image beside scan.obj.
pub const REFLECTANCE_FILE: &str = "reflectance.png";
/// File name of the noise-free truth surface beside truth.json.
pub const TRUTH_SURFACE_FILE: &str = "truth_surface.obj";

/// Triangles of the coarse trial sampling that measures how much refinement adds and holes remove.
const PROBE_TRIANGLES: usize = 30_000;
/// Longest edge on the surface, in grid cells, before `refine_long_edges` splits it.
const MAX_EDGE_CELLS: f32 = 1.8;
/// Edges whose end normals turn by more than this (radians) cross a crease (eyelid folds, the canthi,
/// the nasal ridge) and are split down to `MIN_CREASE_EDGE_CELLS`, so the truth stays within
/// 1e-3 × IOD of the noise-free scan there too.
const MAX_TURN_RAD: f32 = 0.35;
/// See `MAX_TURN_RAD`: grid cells.
const MIN_CREASE_EDGE_CELLS: f32 = 0.3;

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

/// A synthetic scan of the person of `options.seed` with ground truth for the generic's skin vertices.
pub fn generate(options: &SynthOptions) -> SynthScan {
    generate_with(&GenericCharts::of_family(), options)
}

/// A synthetic scan of the person of `options.seed` with ground truth at `generic`'s chart coordinates
/// (build them once with `GenericCharts::of_model` to generate many scans).
pub fn generate_with(generic: &GenericCharts, options: &SynthOptions) -> SynthScan {
    generate_from(&Person::new(options.seed), generic, options)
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

    // Refinement adds triangles where the chart is stretched or creased and holes remove some; measure
    // how much on two coarse samplings and sample the real one denser or sparser by that much, so the
    // scan has the requested count.
    let target = options.target_triangles();
    let sampled = |triangles: usize| -> (ChartMesh, Vec<bool>) {
        let dims = grid_dims(triangles, extent_mm);
        let grid = jittered_grid(lo, hi, dims, metric, seed, flip);
        let mut mesh = ChartMesh {
            positions: grid.chart.par_iter().map(|&c| surface.point(c)).collect(),
            chart: grid.chart,
            triangles: grid.triangles,
        };
        // Edges up to this long occur in a well-shaped grid (the cell diagonals with jitter).
        let cell_mm = extent_mm.x / (dims.0 - 1) as f32;
        refine_long_edges(
            &mut mesh,
            MAX_EDGE_CELLS * cell_mm,
            MIN_CREASE_EDGE_CELLS * cell_mm,
            MAX_TURN_RAD,
            &point,
        );
        let keep = match &plan {
            Some(plan) => keeps(surface, &mesh, plan),
            None => vec![true; mesh.triangles.len()],
        };
        (mesh, keep)
    };
    let density = density_for(target, &|d| {
        let (_, keep) = sampled(d);
        keep.iter().filter(|k| **k).count()
    });
    let (mut sampled_mesh, mut keep) = sampled(density);
    // The model is an estimate: correct the density from the real count while it is off by over 2 %.
    let mut density = density;
    for _ in 0..3 {
        let got = keep.iter().filter(|k| **k).count().max(1);
        if (got as f64 / target as f64 - 1.0).abs() <= 0.02 {
            break;
        }
        density = (density as f64 * target as f64 / got as f64) as usize;
        (sampled_mesh, keep) = sampled(density);
    }
    let chart = &sampled_mesh.chart;
    let person = TriMesh::new(
        sampled_mesh.positions.clone(),
        sampled_mesh.triangles.clone(),
    );
    let normals = person.compute_vertex_normals();

    // The reflectance image sees the person as they are, before any artefact or pose.
    let (bounds_lo, bounds_hi) = person.bounds().unwrap_or((Vec3::splat(-1.0), Vec3::ONE));
    let camera = FrontalCamera::framing(bounds_lo, bounds_hi, options.effective_image_size());
    let raster = rasterize(
        &camera,
        &person.positions,
        &normals,
        chart,
        &person.triangles,
    );
    let reflectance = shade(&raster, &|c| surface.albedo(c));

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

/// The grid density (triangles before refinement and holes) whose scan has about `target` triangles,
/// given `count(density)`, the scan's triangle count at a density. The ratio `count(d) / d` is modelled as
/// `α + β / √d` — refinement along creases adds a share that falls like the edge length, 1/√d — and
/// fitted on two coarse samplings.
fn density_for(target: usize, count: &dyn Fn(usize) -> usize) -> usize {
    let d2 = target.min(PROBE_TRIANGLES);
    let d1 = d2 / 2;
    let (r1, r2) = (
        count(d1).max(1) as f64 / d1 as f64,
        count(d2).max(1) as f64 / d2 as f64,
    );
    let (s1, s2) = (1.0 / (d1 as f64).sqrt(), 1.0 / (d2 as f64).sqrt());
    let beta = (r1 - r2) / (s1 - s2);
    let alpha = r2 - beta * s2;
    let t = target as f64;
    let root = if alpha > 1e-3 {
        let disc = beta * beta + 4.0 * alpha * t;
        ((-beta + disc.max(0.0).sqrt()) / (2.0 * alpha)).powi(2)
    } else {
        t / r2
    };
    if root.is_finite() && root > 0.0 {
        root as usize
    } else {
        (t / r2) as usize
    }
}

/// Which triangles of a sampled chart the scanner keeps under `plan`.
fn keeps(surface: &Person, mesh: &ChartMesh, plan: &HolePlan) -> Vec<bool> {
    mesh.triangles
        .par_iter()
        .map(|&[a, b, c]| {
            let (a, b, c) = (a as usize, b as usize, c as usize);
            let chart = (mesh.chart[a] + mesh.chart[b] + mesh.chart[c]) / 3.0;
            let (pa, pb, pc) = (mesh.positions[a], mesh.positions[b], mesh.positions[c]);
            let normal = (pb - pa).cross(pc - pa).normalize_or_zero();
            plan.keeps(chart, (pa + pb + pc) / 3.0, normal, surface.nostril(chart))
        })
        .collect()
}
