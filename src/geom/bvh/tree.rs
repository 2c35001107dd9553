//! `MeshBvh`: the tree over a mesh's triangles, its build (obvhs' PLOC, then `layout`) and what both
//! walks share: slot look-ups, the walk stack and the branch-free push of a node's children. The
//! queries are in `closest` and `ray`; this file imports neither.

use glam::{Vec3, Vec3A};
use obvhs::{aabb::Aabb, bvh2::builder::build_bvh2, BvhBuildParams};

use super::layout::layout_nodes;
use super::simd::{prefetch_lines, sort4_descending, Child, Node4, Tri4, WIDTH};
use crate::geom::TriMesh;

/// A BVH over the triangles of a mesh. Owns a copy of the positions and triangles, so the mesh may change
/// afterwards (rebuild to see the change).
///
/// Triangles that cannot be hit are left out of the tree and never reported: those with a repeated or
/// out-of-range index, a non-finite corner, or (near) zero area by the same test as
/// [`TriMesh::validate`].
#[derive(Clone)]
pub struct MeshBvh {
    positions: Vec<Vec3>,
    triangles: Vec<[u32; 3]>,
    /// The tree; `nodes[0]` holds the root in slot 0 and nothing else. Empty when nothing is queryable.
    pub(super) nodes: Vec<Node4>,
    /// The triangles in primitive-slot order (leaf order), four slots to an entry, so a leaf reads
    /// contiguous memory and one SIMD pass measures four of its triangles. Each leaf starts a new entry;
    /// the lanes after its last triangle repeat that triangle.
    pub(super) tris: Vec<Tri4>,
    /// How many triangles the tree holds (the slots include the repeats that pad each leaf).
    queryable: usize,
    /// Entries a walk's stack needs (closest point or ray): each node opened on the way down leaves at most
    /// three siblings behind, and a node writes all four of its slots above the top.
    walk_stack_len: usize,
}

impl std::fmt::Debug for MeshBvh {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MeshBvh")
            .field("triangles", &self.triangles.len())
            .field("queryable_triangles", &self.queryable)
            .field("nodes", &self.nodes.len())
            .finish()
    }
}

/// The longest walk stack kept on the caller's stack; deeper trees get one on the heap
/// (`MeshBvh::walk_stack_len` says how long).
pub(super) const INLINE_STACK: usize = 64;

impl MeshBvh {
    /// Builds the tree over `triangles` (indices into `positions`). Never panics: unusable triangles are
    /// skipped (see the type's documentation).
    pub fn build(positions: &[Vec3], triangles: &[[u32; 3]]) -> Self {
        let diagonal = finite_bounds(positions)
            .map(|(lo, hi)| (hi - lo).length())
            .unwrap_or(0.0);
        // The degenerate test of `TriMesh::validate`, so "queries skip them" means the same triangles.
        let area_eps = (diagonal.max(f32::MIN_POSITIVE) * 1e-7).powi(2);
        // Boxes are padded a little so that a ray through a triangle's extreme vertex is not culled by
        // rounding in the slab test.
        let pad = Vec3A::splat(diagonal * 1e-6 + f32::MIN_POSITIVE);

        let mut kept_triangle = Vec::with_capacity(triangles.len());
        let mut aabbs = Vec::with_capacity(triangles.len());
        for (t, tri) in triangles.iter().enumerate() {
            let Some(corners) = usable_corners(positions, *tri, area_eps) else {
                continue;
            };
            let [a, b, c] = corners;
            aabbs.push(Aabb::new(a.min(b).min(c) - pad, a.max(b).max(c) + pad));
            kept_triangle.push(t as u32);
        }

        let (nodes, tris, depth) = if aabbs.is_empty() {
            (Vec::new(), Vec::new(), 0)
        } else {
            // PLOC with the shortest search and no reinsertion or collapse: the fastest build obvhs
            // offers; `layout_nodes` collapses small subtrees itself (benches/geom.rs compares).
            let bvh = build_bvh2(
                &aabbs,
                BvhBuildParams::fastest_build(),
                &mut std::time::Duration::default(),
            );
            let layout = layout_nodes(&bvh, positions, triangles, &kept_triangle);
            (layout.nodes, layout.tris, layout.depth)
        };
        Self {
            positions: positions.to_vec(),
            triangles: triangles.to_vec(),
            nodes,
            tris,
            queryable: kept_triangle.len(),
            walk_stack_len: 1 + 3 * depth + WIDTH,
        }
    }

    /// Builds the tree over a mesh's triangles.
    pub fn from_mesh(mesh: &TriMesh) -> Self {
        Self::build(&mesh.positions, &mesh.triangles)
    }

    /// Number of triangles of the mesh the tree was built from (including skipped ones, so that triangle
    /// indices in results are indices into the original list).
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// The positions the tree was built from.
    pub fn positions(&self) -> &[Vec3] {
        &self.positions
    }

    /// The triangles the tree was built from.
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// The mesh index of the triangle in primitive slot `slot`.
    #[inline(always)]
    pub(super) fn triangle_of(&self, slot: usize) -> u32 {
        self.tris[slot / WIDTH].triangle[slot % WIDTH]
    }

    /// The corners of the triangle in primitive slot `slot`.
    #[inline(always)]
    pub(super) fn corners(&self, slot: usize) -> [Vec3A; 3] {
        self.tris[slot / WIDTH].lane(slot % WIDTH)
    }

    /// Pushes the children of `node` whose bit is set in `pass` onto `stack[..len]`, nearest (least
    /// `keys`, each non-negative) on top, and asks the cache for them; returns the new length.
    /// Without a branch per child (which children pass is close to random, so such branches are
    /// mispredicted often): the children are ordered by a sorting network, all four slots
    /// are written whatever passed, and the length grows by the number that did. `stack` must hold
    /// `len + WIDTH` entries, which a stack from [`walk_stack`](Self::walk_stack) does.
    #[inline(always)]
    pub(super) fn push_children(
        &self,
        stack: &mut [Child],
        len: usize,
        node: &Node4,
        pass: u32,
        keys: [f32; WIDTH],
    ) -> usize {
        // Sort keys: a passing child's key bits (which order like the keys, all being non-negative)
        // with its slot in the two low bits, lifted above 0, the sort key of a child that does not
        // pass. Sorted largest first, the passing children come first, farthest first.
        let mut order: [u32; WIDTH] = std::array::from_fn(|i| {
            let key = (keys[i].to_bits() & !3) + 4 + i as u32;
            if pass & (1 << i) != 0 {
                key
            } else {
                0
            }
        });
        sort4_descending(&mut order);
        for (entry, key) in stack[len..len + WIDTH].iter_mut().zip(order) {
            // A sort key of 0 stands for slot 0 (always occupied); its entry lies above the new top.
            let slot = (key & 3) as usize;
            *entry = node.child(slot, keys[slot]);
            // Without a branch on leaf or node (that too is close to random).
            let index = entry.index as usize;
            let leaf = self.tris.as_ptr().wrapping_add(index / WIDTH).cast::<u8>();
            let inner = self.nodes.as_ptr().wrapping_add(index).cast::<u8>();
            prefetch_lines(if entry.count > 0 { leaf } else { inner });
        }
        len + pass.count_ones() as usize
    }

    /// A walk's stack: on the caller's stack (`inline`) unless the tree is too deep for it.
    pub(super) fn walk_stack<'a>(
        &self,
        inline: &'a mut [Child; INLINE_STACK],
        heap: &'a mut Vec<Child>,
    ) -> &'a mut [Child] {
        if self.walk_stack_len <= INLINE_STACK {
            &mut inline[..]
        } else {
            heap.resize(self.walk_stack_len, Child::default());
            &mut heap[..]
        }
    }
}

/// The corners of a triangle the queries can use, or `None` for one to skip.
fn usable_corners(positions: &[Vec3], tri: [u32; 3], area_eps: f32) -> Option<[Vec3A; 3]> {
    let [i, j, k] = tri;
    if i == j || j == k || i == k {
        return None;
    }
    let a = *positions.get(i as usize)?;
    let b = *positions.get(j as usize)?;
    let c = *positions.get(k as usize)?;
    if !(a.is_finite() && b.is_finite() && c.is_finite()) {
        return None;
    }
    if (b - a).cross(c - a).length_squared() <= area_eps {
        return None;
    }
    Some([a.into(), b.into(), c.into()])
}

/// Bounds of the finite positions, as `TriMesh::bounds` would give for a valid mesh.
pub(super) fn finite_bounds(positions: &[Vec3]) -> Option<(Vec3, Vec3)> {
    positions
        .iter()
        .filter(|p| p.is_finite())
        .fold(None, |acc, &p| match acc {
            None => Some((p, p)),
            Some((lo, hi)) => Some((lo.min(p), hi.max(p))),
        })
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;

    /// The unit square in z = 0 as two counter-clockwise triangles (normal +z), and a degenerate one.
    pub(in crate::geom::bvh) fn square() -> (Vec<Vec3>, Vec<[u32; 3]>) {
        (
            vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y],
            vec![[0, 1, 2], [0, 2, 3], [0, 0, 1]],
        )
    }

    #[test]
    fn empty_degenerate_and_non_finite_input_give_none_not_a_panic() {
        let empty = MeshBvh::build(&[], &[]);
        assert!(empty.closest_point(Vec3::ZERO).is_none());
        assert!(empty.ray_hit(Vec3::ZERO, Vec3::Z, 1.0).is_none());
        let bad = MeshBvh::build(
            &[Vec3::ZERO, Vec3::X, Vec3::new(f32::NAN, 0.0, 0.0)],
            &[[0, 1, 2], [0, 1, 9], [0, 1, 1]],
        );
        assert!(bad.closest_point(Vec3::ZERO).is_none());
        let (p, t) = square();
        let bvh = MeshBvh::build(&p, &t);
        assert!(bvh.closest_point(Vec3::splat(f32::NAN)).is_none());
        assert!(bvh.ray_hit(Vec3::Z, Vec3::ZERO, 1.0).is_none());
        assert!(bvh
            .ray_hit(Vec3::Z, Vec3::splat(f32::INFINITY), 1.0)
            .is_none());
    }
}
