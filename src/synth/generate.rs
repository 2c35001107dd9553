//! Putting a synthetic scan together: sample the person's chart densely, render the reflectance image,
//! apply the scanner's artefacts and pose, and record the ground truth.

use std::collections::BTreeMap;

use glam::{Affine3A, Vec2, Vec3};
use image::RgbImage;
use rayon::prelude::*;

use crate::geom::TriMesh;
use crate::io::landmarks::{LandmarkImage, LandmarksFile, LANDMARKS_FORMAT};

use super::artefacts::{add_normal_noise, compact, HolePlan};
use super::atlas::{Island, TwoView};
use super::charts::GenericCharts;
use super::grid::{chart_is_mirrored, chart_metric, grid_dims, jittered_grid};
use super::options::{Atlas, SynthOptions};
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

/// How much refinement typically multiplies the face family's base grid: the first guess of the
/// density correction (the corrections below make it exact).
const TYPICAL_GROWTH: f32 = 1.6;
/// At most this many corrections of the base grid's density toward the requested count.
const DENSITY_STEPS: usize = 4;
/// Longest edge on the surface, in base-grid cells, before `refine_long_edges` splits it.
const MAX_EDGE_CELLS: f32 = 1.8;
/// Edges whose chord strays from the surface by more than this times the squared base-grid cell side
/// (mm) are split, down to `MIN_CREASE_EDGE_CELLS`: creases (eyelid folds, the canthi, the nasal
/// ridge, the lips) and tight curves. A chord's error grows with the square of its length, so the same
/// regions are refined at every density; at the default density (cells of about 1 mm) the limit is
/// 0.01 mm, which keeps the truth within 1e-3 × IOD of the noise-free scan.
const MAX_CHORD_ERROR_PER_MM: f32 = 0.01;
/// See `MAX_CHORD_ERROR_PER_MM`: base-grid cells.
const MIN_CREASE_EDGE_CELLS: f32 = 0.05;

/// A synthetic scan with its ground truth; `write_scan` writes it as a folder.
#[derive(Clone, Debug)]
pub struct SynthScan {
    /// The scan as a scanner delivers it: posed, in its units, with artefacts, UVs into `reflectance`.
    pub scan: TriMesh,
    /// The reflectance image: one frontal photo, or the two-view atlas (`synth::atlas`).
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
    /// The layout of `reflectance` and of the scan's UVs.
    pub atlas: Atlas,
}

/// A synthetic scan of the person of `options.seed` with ground truth for the generic's skin vertices.
pub fn generate(options: &SynthOptions) -> SynthScan {
    generate_with(&GenericCharts::of_bundled_generic(), options)
}

/// A synthetic scan of the person of `options.seed` in `options.family` with ground truth at
/// `generic`'s chart coordinates (build them once with `GenericCharts::of_model` to generate many scans).
pub fn generate_with(generic: &GenericCharts, options: &SynthOptions) -> SynthScan {
    generate_from(
        &Person::of_family(options.seed, options.family),
        generic,
        options,
    )
}

/// Scans `surface` as `options` asks (its `family` is not used: `surface` is the person);
/// `generic` supplies the chart coordinates the truth is given at.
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

    // Refinement limits are in base-grid cells and scale-free (a chord's error grows with the square of
    // its length, so the chord limit does too): the share refinement adds, and the share holes remove,
    // hardly change with density, and a few proportional corrections of the base grid's density bring
    // the scan within 2 % of the requested count.
    let target = options.target_triangles();
    let sampled = |triangles: usize| -> (ChartMesh, Vec<bool>) {
        let dims = grid_dims(triangles, extent_mm);
        let grid = jittered_grid(lo, hi, dims, metric, seed, flip);
        let mut mesh = ChartMesh {
            positions: grid.chart.par_iter().map(|&c| surface.point(c)).collect(),
            chart: grid.chart,
            triangles: grid.triangles,
        };
        let cell_mm = extent_mm.x / (dims.0 - 1) as f32;
        refine_long_edges(
            &mut mesh,
            MAX_EDGE_CELLS * cell_mm,
            MIN_CREASE_EDGE_CELLS * cell_mm,
            MAX_CHORD_ERROR_PER_MM * cell_mm * cell_mm,
            &point,
        );
        let keep = match &plan {
            Some(plan) => keeps(surface, &mesh, plan),
            None => vec![true; mesh.triangles.len()],
        };
        (mesh, keep)
    };
    let count = |keep: &[bool]| keep.iter().filter(|k| **k).count().max(1);
    let mut density = (target as f32 / TYPICAL_GROWTH) as usize;
    let (mut sampled_mesh, mut keep) = sampled(density);
    let mut got = count(&keep);
    for _ in 0..DENSITY_STEPS {
        if (got as f64 / target as f64 - 1.0).abs() <= 0.02 {
            break;
        }
        density = ((density as f64 * target as f64 / got as f64) as usize).max(2);
        let (next_mesh, next_keep) = sampled(density);
        let next_got = count(&next_keep);
        // Keep the closer of the two, should a step overshoot.
        if next_got.abs_diff(target) <= got.abs_diff(target) {
            (sampled_mesh, keep, got) = (next_mesh, next_keep, next_got);
        }
    }
    let chart = &sampled_mesh.chart;
    let person = TriMesh::new(
        sampled_mesh.positions.clone(),
        sampled_mesh.triangles.clone(),
    );
    let normals = person.compute_vertex_normals();

    // The reflectance image sees the person as they are, before any artefact or pose.
    let size = options.effective_image_size();
    let (reflectance, projection) = match options.atlas {
        Atlas::Single => {
            let (lo, hi) = person.bounds().unwrap_or((Vec3::splat(-1.0), Vec3::ONE));
            let camera = FrontalCamera::framing(lo, hi, size);
            let raster = rasterize(
                &camera,
                &person.positions,
                &normals,
                chart,
                &person.triangles,
            );
            (
                shade(&raster, &|c| surface.albedo(c)),
                Projection::Single(camera),
            )
        }
        Atlas::TwoView => {
            let two = TwoView::framing(&person.positions, &person.triangles, size);
            let image = two.render(
                &person.positions,
                &normals,
                chart,
                &person.triangles,
                &|c| surface.albedo(c),
            );
            (image, Projection::TwoView(two))
        }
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
    let true_position = |v: usize| person.positions[scan_source[v] as usize];
    match &projection {
        Projection::Single(camera) => {
            scan.uvs = Some(
                (0..scan.positions.len())
                    .map(|v| camera.uv(true_position(v)))
                    .collect(),
            );
        }
        Projection::TwoView(two) => {
            let chart_u = |v: usize| chart[scan_source[v] as usize].x;
            assign_island_uvs(&mut scan, two, &true_position, &chart_u)
        }
    }
    let truth_surface = TriMesh::new(
        person.positions.iter().map(|&p| to_scan(p)).collect(),
        person.triangles.clone(),
    );

    let (width, height) = size;
    let landmarks_px: BTreeMap<String, [f32; 2]> = generic
        .landmarks
        .iter()
        .map(|(name, &c)| (name.clone(), projection.pixel(surface.point(c)).to_array()))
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
        atlas: options.atlas,
    }
}

/// The camera (or cameras) of the reflectance image.
enum Projection {
    Single(FrontalCamera),
    TwoView(TwoView),
}

impl Projection {
    /// The image pixel of a point in the person's frame; in a two-view atlas, in its island's photo.
    fn pixel(&self, p_in_person: Vec3) -> Vec2 {
        match self {
            Projection::Single(camera) => camera.pixel(p_in_person),
            Projection::TwoView(two) => two.view(Island::of_x(p_in_person.x)).pixel(p_in_person),
        }
    }
}

/// Gives every scan triangle the UVs of its island's camera, per corner. A triangle's island is its
/// side of the chart's midline (`chart_u`: the anatomical midline, where a deviated nose may stray a
/// little from x = 0; on a mirror-symmetric face the side of its true centroid): a vertex used by triangles of both islands is split, the copy appended after the scan's
/// vertices with `source_vertex` pointing back, as the OBJ loader splits `f v/vt` seams.
fn assign_island_uvs(
    scan: &mut TriMesh,
    two: &TwoView,
    true_position: &impl Fn(usize) -> Vec3,
    chart_u: &impl Fn(usize) -> f32,
) {
    let vertices = scan.positions.len();
    let mut island_of: Vec<Option<Island>> = vec![None; vertices];
    let mut copy_of = vec![u32::MAX; vertices];
    let mut uvs = vec![Vec2::ZERO; vertices];
    let mut source: Vec<u32> = (0..vertices as u32).collect();
    for tri in &mut scan.triangles {
        let u = tri.iter().map(|&v| chart_u(v as usize)).sum::<f32>() / 3.0;
        let island = Island::of_x(u);
        for slot in tri.iter_mut() {
            let v = *slot as usize;
            match island_of[v] {
                None => {
                    island_of[v] = Some(island);
                    uvs[v] = two.view(island).uv(true_position(v));
                }
                Some(first) if first == island => {}
                Some(_) => {
                    if copy_of[v] == u32::MAX {
                        copy_of[v] = scan.positions.len() as u32;
                        scan.positions.push(scan.positions[v]);
                        uvs.push(two.view(island).uv(true_position(v)));
                        source.push(v as u32);
                    }
                    *slot = copy_of[v];
                }
            }
        }
    }
    scan.uvs = Some(uvs);
    if scan.positions.len() > vertices {
        scan.source_vertex = Some(source);
    }
}

/// Which triangles of a sampled chart the scanner keeps under `plan`.
fn keeps(surface: &Person, mesh: &ChartMesh, plan: &HolePlan) -> Vec<bool> {
    mesh.triangles
        .par_iter()
        .map(|&[a, b, c]| {
            let (a, b, c) = (a as usize, b as usize, c as usize);
            let (pa, pb, pc) = (mesh.positions[a], mesh.positions[b], mesh.positions[c]);
            let normal = (pb - pa).cross(pc - pa).normalize_or_zero();
            let chart = (mesh.chart[a] + mesh.chart[b] + mesh.chart[c]) / 3.0;
            plan.keeps(chart, (pa + pb + pc) / 3.0, normal, surface.nostril(chart))
        })
        .collect()
}
