//! Accuracy of an adapted model against ground truth (`facefit eval`, DESIGN §5). Every figure is
//! recomputed from the adapted skin and rig, and divided by the truth's IOD.

use std::collections::BTreeMap;

use glam::Vec3;
use serde::{Deserialize, Serialize};

use super::keypoints::KeyPoints;
use crate::geom::bvh::MeshBvh;
use crate::geom::quality::{boundary_edges, on_boundary};
use crate::geom::TriMesh;
use crate::io::landmarks::LANDMARK_NAMES;
use crate::io::rig::Rig;

/// The ground truth `eval` needs (read from `truth.json` and its `truth_surface.obj` by the caller).
pub struct GroundTruth<'a> {
    /// The six landmarks' true positions.
    pub landmarks3d: &'a BTreeMap<String, [f32; 3]>,
    /// Where each generic skin vertex truly belongs.
    pub correspondence: &'a [[f32; 3]],
    /// True evaluation points.
    pub evaluation_points: &'a BTreeMap<String, [f32; 3]>,
    /// The noise-free truth surface.
    pub surface: &'a TriMesh,
    /// The scan itself (holes, border), when at hand: decides which vertices' truth it covers.
    pub scan: Option<&'a TriMesh>,
}

/// A vertex's truth lies on the scan when the scan passes within this fraction of the IOD of it (about
/// 0.6 mm on an adult: well over the capture noise, well under a hole's width).
pub const COVERED_IOD: f64 = 0.01;

/// The figures `facefit eval` prints (keys fixed by DESIGN §5).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    /// RMS distance of adapted skin vertices to their true correspondences / IOD.
    pub correspondence_rms_iod: f64,
    /// Largest such distance / IOD.
    pub correspondence_max_iod: f64,
    /// RMS distance of the vertices whose truth the scan covers (`COVERED_IOD`) / IOD; absent without the
    /// scan.
    pub correspondence_rms_iod_covered: Option<f64>,
    /// How many vertices that is.
    pub covered_vertices: Option<usize>,
    /// RMS distance from the truth-surface points of the region (those the skin covers with every vertex
    /// on its true correspondence: one region per scan, for every fit) to the adapted skin / IOD.
    pub surface_rms_iod: f64,
    /// Largest such distance / IOD.
    pub surface_max_iod: f64,
    /// How many truth-surface points the region holds.
    pub surface_samples: usize,
    /// `surface_rms_iod` of the skin with every vertex on its true correspondence: the floor this skin's
    /// resolution allows, which no fit reaches.
    pub surface_floor_rms_iod: f64,
    /// `surface_rms_iod / surface_floor_rms_iod`.
    pub surface_over_floor: f64,
    /// Error of each evaluation point / IOD.
    pub evaluation_points_iod: BTreeMap<String, f64>,
    /// Their mean and largest error / IOD.
    pub evaluation_points_mean_iod: f64,
    /// See `evaluation_points_mean_iod`.
    pub evaluation_points_max_iod: f64,
    /// Error of each of the six landmarks on the adapted skin / IOD.
    pub landmarks_iod: BTreeMap<String, f64>,
    /// The truth's IOD (scan units).
    pub iod: f64,
}

/// Why an evaluation could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EvalError {
    /// The truth does not fit the model.
    #[error("{0}")]
    Mismatch(String),
}

/// Computes the figures of `Evaluation`.
pub fn evaluate(
    skin: &TriMesh,
    rig: &Rig,
    truth: &GroundTruth<'_>,
) -> Result<Evaluation, EvalError> {
    if truth.correspondence.len() != skin.positions.len() {
        return Err(EvalError::Mismatch(format!(
            "truth.json has {} correspondences but the adapted skin has {} vertices (a different generic?)",
            truth.correspondence.len(),
            skin.positions.len()
        )));
    }
    let mut lm = [Vec3::ZERO; 6];
    for (slot, name) in lm.iter_mut().zip(LANDMARK_NAMES) {
        let p = truth
            .landmarks3d
            .get(name)
            .ok_or_else(|| EvalError::Mismatch(format!("truth.json lacks landmark {name}")))?;
        *slot = Vec3::from_array(*p);
    }
    let iod = KeyPoints::from_landmarks(&lm).iod() as f64;
    if iod <= 0.0 || !iod.is_finite() {
        return Err(EvalError::Mismatch(
            "the truth's eye centres coincide".into(),
        ));
    }
    let d: Vec<f64> = skin
        .positions
        .iter()
        .zip(truth.correspondence)
        .map(|(p, c)| p.distance(Vec3::from_array(*c)) as f64)
        .collect();
    let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len().max(1) as f64).sqrt();
    let max = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);

    let point_error = |sp: &crate::geom::SurfacePoint, truth: &[f32; 3]| -> Option<f64> {
        if sp.triangle as usize >= skin.triangles.len() {
            return None;
        }
        Some(
            sp.position(&skin.positions, &skin.triangles)
                .distance(Vec3::from_array(*truth)) as f64
                / iod,
        )
    };
    let mut evaluation_points_iod = BTreeMap::new();
    for (name, sp) in &rig.evaluation_points {
        if let Some(e) = truth
            .evaluation_points
            .get(name)
            .and_then(|t| point_error(sp, t))
        {
            evaluation_points_iod.insert(name.clone(), e);
        }
    }
    let mut landmarks_iod = BTreeMap::new();
    for (name, sp) in &rig.landmarks {
        if let Some(e) = truth.landmarks3d.get(name).and_then(|t| point_error(sp, t)) {
            landmarks_iod.insert(name.clone(), e);
        }
    }

    let truths: Vec<Vec3> = truth
        .correspondence
        .iter()
        .map(|c| Vec3::from_array(*c))
        .collect();
    let covered: Option<Vec<f64>> = truth.scan.map(|scan| {
        MeshBvh::from_mesh(scan)
            .closest_points(&truths)
            .into_iter()
            .zip(&d)
            .filter(|(hit, _)| hit.is_some_and(|h| (h.distance as f64) <= COVERED_IOD * iod))
            .map(|(_, e)| *e)
            .collect()
    });

    let floor_skin = TriMesh::new(truths, skin.triangles.clone());
    let region: Vec<Vec3> = covered_region(&floor_skin, &truth.surface.positions);
    let surface = distances_to(skin, &region);
    let floor = distances_to(&floor_skin, &region);
    let points: Vec<f64> = evaluation_points_iod.values().copied().collect();
    Ok(Evaluation {
        correspondence_rms_iod: rms(&d) / iod,
        correspondence_max_iod: max(&d) / iod,
        correspondence_rms_iod_covered: covered.as_ref().map(|c| rms(c) / iod),
        covered_vertices: covered.as_ref().map(Vec::len),
        surface_rms_iod: rms(&surface) / iod,
        surface_max_iod: max(&surface) / iod,
        surface_samples: surface.len(),
        surface_floor_rms_iod: rms(&floor) / iod,
        surface_over_floor: rms(&surface) / rms(&floor),
        evaluation_points_mean_iod: points.iter().sum::<f64>() / points.len().max(1) as f64,
        evaluation_points_max_iod: max(&points),
        evaluation_points_iod,
        landmarks_iod,
        iod,
    })
}

/// The `points` inside the region `skin` covers: those whose closest skin point is not on the skin's
/// boundary (the rest lie beyond its border, in the eye openings or the mouth slit).
pub fn covered_region(skin: &TriMesh, points: &[Vec3]) -> Vec<Vec3> {
    let bvh = MeshBvh::from_mesh(skin);
    let boundary = boundary_edges(&skin.triangles);
    bvh.closest_points(points)
        .into_iter()
        .zip(points)
        .filter_map(|(hit, p)| {
            let hit = hit?;
            (!on_boundary(skin.triangles[hit.triangle as usize], hit.bary, &boundary)).then_some(*p)
        })
        .collect()
}

/// The distance from each of `points` to `skin`'s surface.
pub fn distances_to(skin: &TriMesh, points: &[Vec3]) -> Vec<f64> {
    MeshBvh::from_mesh(skin)
        .closest_points(points)
        .into_iter()
        .flatten()
        .map(|hit| hit.distance as f64)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_beyond_the_border_do_not_count_as_surface_error() {
        // A unit square skin; one point hovers above its middle (counted), one lies beyond its edge.
        let skin = TriMesh::new(
            vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y],
            vec![[0, 1, 2], [0, 2, 3]],
        );
        let inside = covered_region(&skin, &[Vec3::new(0.5, 0.4, 0.1), Vec3::new(2.0, 0.5, 0.0)]);
        assert_eq!(inside, vec![Vec3::new(0.5, 0.4, 0.1)]);
        let d = distances_to(&skin, &inside);
        assert!((d[0] - 0.1).abs() < 1e-6);
    }
}
