//! Skull anchors of the tissue layer: for each skin vertex, a point of the skull its tissue spring
//! is tied to. On a generic it is the closest skull point, found once at setup with the skull's
//! BVH (the skull "is used only while constructing … the initialization of the animation system,
//! not during the runtime", paper §2). An adapted model carries its generic's anchors as points on
//! its own skull's triangles (`Rig::tissue_anchors`, from `model::bindings`), so the tissue layer adapts with the model the
//! way Eq. 26 carries the muscle attachments: recomputed closest points jump wherever the skull is
//! far and curved (at the mouth corners the anchor direction turned by 45–60° between the generic
//! and an adapted face), and the same muscles then moved the two faces differently.

use glam::DVec3;

use crate::geom::bvh::MeshBvh;
use crate::geom::TriMesh;

/// For each of `points`, the closest point on `skull`; a point gets itself back when the skull has
/// no usable triangle (the caller then falls back to the skin normal).
pub fn closest_skull_points(points: &[DVec3], skull: &TriMesh) -> Vec<DVec3> {
    let bvh = MeshBvh::from_mesh(skull);
    let queries: Vec<_> = points.iter().map(|p| p.as_vec3()).collect();
    bvh.closest_points(&queries)
        .into_iter()
        .zip(points)
        .map(|(hit, &p)| hit.map(|hit| hit.point.as_dvec3()).unwrap_or(p))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    #[test]
    fn finds_the_point_inside_a_triangle_not_just_the_nearest_vertex() {
        let skull = TriMesh::new(
            vec![
                Vec3::new(-10.0, -10.0, 0.0),
                Vec3::new(10.0, -10.0, 0.0),
                Vec3::new(0.0, 10.0, 0.0),
            ],
            vec![[0, 1, 2]],
        );
        let anchors = closest_skull_points(&[DVec3::new(0.5, 0.2, 4.0)], &skull);
        assert!((anchors[0] - DVec3::new(0.5, 0.2, 0.0)).length() < 1e-5);
    }
}
