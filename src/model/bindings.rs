//! What adapting a generic model needs from the generic alone, whatever the scan: the skin's vertex
//! neighbours (for the fill of unmatched vertices and the refinement) and each skull and mandible vertex
//! bound to its nearest skin point (so the bones follow the skin's local displacement, as Eq. 26 does for
//! muscle attachments).
//!
//! Binding the ~4.8k bone vertices costs a skin BVH and as many closest-point queries: more than the
//! whole paper-mode fit of a 120k-triangle scan once the rest is fast. It never looks at the scan, so a
//! `FaceModel` keeps it in a `BindingCache`, built on first use and kept while the meshes it came from
//! are unchanged (checked by a fingerprint of their vertices and triangles, so a model edited through
//! its public fields never sees a stale binding).

use std::sync::{Arc, Mutex};

use glam::Vec3;

use crate::geom::bvh::MeshBvh;
use crate::geom::{SurfacePoint, TriMesh};

/// The generic-only inputs of the adaptation, computed once per model.
#[derive(Clone, Debug, PartialEq)]
pub struct SkinBindings {
    /// Skin vertex neighbours (`TriMesh::vertex_neighbours`).
    pub neighbours: Vec<Vec<u32>>,
    /// Each skull vertex's nearest skin point.
    pub skull: Vec<SurfacePoint>,
    /// Each mandible vertex's nearest skin point.
    pub jaw: Vec<SurfacePoint>,
    /// The jaw pivot's nearest skin point.
    pub pivot: SurfacePoint,
    /// Each skin vertex's closest skull point, the tissue anchor the generic animates with; an
    /// adapted model keeps it on its own skull (`Rig::tissue_anchors`). `None` when the skull has
    /// no usable triangle.
    pub tissue: Option<Vec<SurfacePoint>>,
}

impl SkinBindings {
    /// Computes the bindings of `skull`, `jaw` and `pivot` to `skin`.
    pub fn compute(skin: &TriMesh, skull: &TriMesh, jaw: &TriMesh, pivot: Vec3) -> Self {
        let skin_bvh = MeshBvh::from_mesh(skin);
        Self {
            neighbours: skin.vertex_neighbours(),
            skull: bind_to_skin(&skin_bvh, &skull.positions),
            jaw: bind_to_skin(&skin_bvh, &jaw.positions),
            pivot: bind_to_skin(&skin_bvh, &[pivot])[0],
            tissue: bind_to_skull(skull, &skin.positions),
        }
    }
}

/// For each point, the nearest point of the skin (the first corner of triangle 0 for an empty skin,
/// which `adapt` never sees: it needs the skin's landmarks first).
pub fn bind_to_skin(skin_bvh: &MeshBvh, points: &[Vec3]) -> Vec<SurfacePoint> {
    skin_bvh
        .closest_points(points)
        .into_iter()
        .map(|hit| {
            hit.map_or(
                SurfacePoint {
                    triangle: 0,
                    bary: [1.0, 0.0, 0.0],
                },
                |c| c.surface_point(),
            )
        })
        .collect()
}

/// For each skin vertex, its closest point on `skull` (the generic's tissue anchors, `sim::anchor`);
/// `None` when the skull has no usable triangle.
pub fn bind_to_skull(skull: &TriMesh, skin: &[Vec3]) -> Option<Vec<SurfacePoint>> {
    MeshBvh::from_mesh(skull)
        .closest_points(skin)
        .into_iter()
        .map(|hit| hit.map(|c| c.surface_point()))
        .collect()
}

/// A model's `SkinBindings`, kept between adaptations. Cloning shares the cached value; two caches always
/// compare equal (the cache is not part of what a model is).
#[derive(Default)]
pub struct BindingCache {
    slot: Mutex<Option<(u64, Arc<SkinBindings>)>>,
}

impl BindingCache {
    /// The bindings for these meshes: the cached ones when they were computed from the same vertices and
    /// triangles, otherwise computed now and kept.
    pub fn get(
        &self,
        skin: &TriMesh,
        skull: &TriMesh,
        jaw: &TriMesh,
        pivot: Vec3,
    ) -> Arc<SkinBindings> {
        let key = fingerprint(skin, skull, jaw, pivot);
        // A panic while holding the lock cannot leave the slot half-written (it is replaced whole).
        let mut slot = self.slot.lock().unwrap_or_else(|e| e.into_inner());
        if let Some((k, b)) = slot.as_ref() {
            if *k == key {
                return Arc::clone(b);
            }
        }
        let bindings = Arc::new(SkinBindings::compute(skin, skull, jaw, pivot));
        *slot = Some((key, Arc::clone(&bindings)));
        bindings
    }
}

impl Clone for BindingCache {
    fn clone(&self) -> Self {
        let slot = self.slot.lock().unwrap_or_else(|e| e.into_inner()).clone();
        Self {
            slot: Mutex::new(slot),
        }
    }
}

impl PartialEq for BindingCache {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl std::fmt::Debug for BindingCache {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let filled = self.slot.lock().map(|s| s.is_some()).unwrap_or(false);
        f.debug_struct("BindingCache")
            .field("filled", &filled)
            .finish()
    }
}

/// A 64-bit hash of every bit the bindings depend on (FNV-style mixing of 32-bit words: ~20k words for
/// the bundled generic, tens of microseconds).
fn fingerprint(skin: &TriMesh, skull: &TriMesh, jaw: &TriMesh, pivot: Vec3) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut mix = |w: u32| {
        h = (h ^ u64::from(w)).wrapping_mul(0x0000_0100_0000_01b3);
    };
    for mesh in [skin, skull, jaw] {
        mix(mesh.positions.len() as u32);
        for p in &mesh.positions {
            for c in p.to_array() {
                mix(c.to_bits());
            }
        }
    }
    mix(skin.triangles.len() as u32);
    for t in &skin.triangles {
        for &i in t {
            mix(i);
        }
    }
    for c in pivot.to_array() {
        mix(c.to_bits());
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square() -> TriMesh {
        TriMesh::new(
            vec![
                Vec3::ZERO,
                Vec3::new(10.0, 0.0, 0.0),
                Vec3::new(10.0, 10.0, 0.0),
                Vec3::new(0.0, 10.0, 0.0),
            ],
            vec![[0, 1, 2], [0, 2, 3]],
        )
    }

    #[test]
    fn bone_vertices_bind_to_the_skin_point_above_them() {
        let skin = square();
        let bone = TriMesh::new(vec![Vec3::new(8.0, 2.0, -5.0)], vec![]);
        let b = SkinBindings::compute(&skin, &bone, &TriMesh::default(), Vec3::new(2.0, 8.0, -3.0));
        let at = |sp: SurfacePoint| sp.position(&skin.positions, &skin.triangles);
        assert!(at(b.skull[0]).distance(Vec3::new(8.0, 2.0, 0.0)) < 1e-5);
        assert!(at(b.pivot).distance(Vec3::new(2.0, 8.0, 0.0)) < 1e-5);
        assert_eq!(b.neighbours[0].len(), 3);
    }

    #[test]
    fn the_cache_follows_an_edited_skin() {
        let mut skin = square();
        let bone = TriMesh::new(vec![Vec3::new(8.0, 2.0, -5.0)], vec![]);
        let cache = BindingCache::default();
        let none = TriMesh::default();
        let first = cache.get(&skin, &bone, &none, Vec3::ZERO);
        assert!(Arc::ptr_eq(
            &first,
            &cache.get(&skin, &bone, &none, Vec3::ZERO)
        ));
        // Move the skin sideways: the bone vertex now lies beyond its edge x = 5.
        for p in &mut skin.positions {
            p.x -= 5.0;
        }
        let moved = cache.get(&skin, &bone, &none, Vec3::ZERO);
        assert!(!Arc::ptr_eq(&first, &moved));
        let at = moved.skull[0].position(&skin.positions, &skin.triangles);
        assert!(at.distance(Vec3::new(5.0, 2.0, 0.0)) < 1e-5, "{at}");
        assert_eq!(cache.clone().get(&skin, &bone, &none, Vec3::ZERO), moved);
    }
}
