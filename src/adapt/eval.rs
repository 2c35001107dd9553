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
}

/// The figures `facefit eval` prints (keys fixed by DESIGN §5).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    /// RMS distance of adapted skin vertices to their true correspondences / IOD.
    pub correspondence_rms_iod: f64,
    /// Largest such distance / IOD.
    pub correspondence_max_iod: f64,
    /// RMS distance from truth-surface points inside the skin's region to the adapted skin / IOD.
    pub surface_rms_iod: f64,
    /// Largest such distance / IOD.
    pub surface_max_iod: f64,
    /// How many truth-surface points were inside the skin's region.
    pub surface_samples: usize,
    /// Error of each evaluation point / IOD.
    pub evaluation_points_iod: BTreeMap<String, f64>,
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

    let surface = surface_distances(skin, &truth.surface.positions);
    Ok(Evaluation {
        correspondence_rms_iod: rms(&d) / iod,
        correspondence_max_iod: max(&d) / iod,
        surface_rms_iod: rms(&surface) / iod,
        surface_max_iod: max(&surface) / iod,
        surface_samples: surface.len(),
        evaluation_points_iod,
        landmarks_iod,
        iod,
    })
}

/// Distances from `points` to `skin`, for the points whose closest skin point is not on the skin's
/// boundary (those lie outside the region the skin covers: beyond its border, in the eye openings or the
/// mouth slit).
pub fn surface_distances(skin: &TriMesh, points: &[Vec3]) -> Vec<f64> {
    let bvh = MeshBvh::from_mesh(skin);
    let boundary = boundary_edges(&skin.triangles);
    bvh.closest_points(points)
        .into_iter()
        .flatten()
        .filter(|hit| !on_boundary(skin.triangles[hit.triangle as usize], hit.bary, &boundary))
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
        let d = surface_distances(&skin, &[Vec3::new(0.5, 0.4, 0.1), Vec3::new(2.0, 0.5, 0.0)]);
        assert_eq!(d.len(), 1);
        assert!((d[0] - 0.1).abs() < 1e-6);
    }
}
