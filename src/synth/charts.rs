//! The generic model's skin vertices and named points as chart coordinates of the face family
//! (`model::shape`): the same chart coordinate is the same anatomical point on every person, so a
//! person's surface at these coordinates is the generic's exact ground-truth correspondence.

use std::collections::BTreeMap;

use glam::Vec2;

use crate::geom::bary::interpolate2;
use crate::geom::SurfacePoint;
use crate::io::landmarks::LANDMARK_NAMES;
use crate::model::build::EVALUATION_POINTS;
use crate::model::shape::FaceShape;
use crate::model::FaceModel;

/// Chart coordinates of the generic's skin vertices, landmarks and evaluation points.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct GenericCharts {
    /// Chart coordinate of each generic skin vertex, in the generic's vertex order.
    pub skin: Vec<Vec2>,
    /// Chart coordinates of the six landmarks (DESIGN §3).
    pub landmarks: BTreeMap<String, Vec2>,
    /// Chart coordinates of the evaluation points (DESIGN §3).
    pub evaluation_points: BTreeMap<String, Vec2>,
}

impl GenericCharts {
    /// The face family's own definitions of the six landmarks and the evaluation points
    /// (`FaceShape::landmark_chart`), without skin vertices.
    pub fn of_family() -> Self {
        let named = |names: &[&str]| -> BTreeMap<String, Vec2> {
            names
                .iter()
                .filter_map(|n| Some((n.to_string(), FaceShape::landmark_chart(n)?)))
                .collect()
        };
        Self {
            skin: Vec::new(),
            landmarks: named(&LANDMARK_NAMES),
            evaluation_points: named(&EVALUATION_POINTS),
        }
    }

    /// The charts of the bundled generic (`model::build::build_generic`, the same model as
    /// `assets/generic/`): truth correspondences for every one of its skin vertices.
    pub fn of_bundled_generic() -> Self {
        let build = crate::model::build::build_generic();
        Self::of_model(&build.model, &build.skin_chart)
    }

    /// The charts of a generic model whose skin vertex `i` sits at chart coordinate `skin_chart[i]`:
    /// the rig's landmarks and evaluation points are barycentric combinations of their triangle's
    /// corners' chart coordinates. Points whose triangle does not exist are left out.
    pub fn of_model(model: &FaceModel, skin_chart: &[Vec2]) -> Self {
        let triangles = &model.skin.triangles;
        let locate = |points: &BTreeMap<String, SurfacePoint>| -> BTreeMap<String, Vec2> {
            points
                .iter()
                .filter_map(|(name, sp)| {
                    let [a, b, c] = *triangles.get(sp.triangle as usize)?;
                    let corner = |v: u32| skin_chart.get(v as usize).copied();
                    Some((
                        name.clone(),
                        interpolate2(sp.bary, corner(a)?, corner(b)?, corner(c)?),
                    ))
                })
                .collect()
        };
        Self {
            skin: skin_chart.to_vec(),
            landmarks: locate(&model.rig.landmarks),
            evaluation_points: locate(&model.rig.evaluation_points),
        }
    }
}
