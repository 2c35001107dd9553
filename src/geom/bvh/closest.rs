//! The closest-point query: a best-first walk of our own over the four-wide tree (obvhs has none), one
//! point at a time or many in Morton order, each walk seeded by the previous answer.

use std::hint::select_unpredictable;

use glam::{Vec3, Vec3A, Vec4};

use super::simd::{splat, Child, WIDTH};
use super::tree::{finite_bounds, MeshBvh, INLINE_STACK};
use crate::geom::SurfacePoint;

/// The point of a mesh surface nearest to a query point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClosestPoint {
    /// Index of the triangle in the mesh the BVH was built from.
    pub triangle: u32,
    /// Barycentric weights of `point`, in the triangle's corner order (each in [0, 1], summing to 1).
    pub bary: [f32; 3],
    /// The nearest point on the surface.
    pub point: Vec3,
    /// Euclidean distance from the query point to `point`.
    pub distance: f32,
}

impl ClosestPoint {
    /// Where it lies on the mesh, as a rig stores it (triangle and barycentrics).
    pub fn surface_point(&self) -> SurfacePoint {
        SurfacePoint {
            triangle: self.triangle,
            bary: self.bary,
        }
    }
}

impl MeshBvh {
    /// The nearest point of the surface to `p`; `None` when the tree is empty or `p` is not finite.
    pub fn closest_point(&self, p: Vec3) -> Option<ClosestPoint> {
        self.closest_point_within(p, f32::INFINITY)
    }

    /// The nearest point of the surface to `p` if it lies within `max_distance` (inclusive); `None`
    /// otherwise. A small `max_distance` prunes most of the tree, so this is the fast way to ask "is
    /// there surface near here". Ties in distance go to the lower triangle index.
    pub fn closest_point_within(&self, p: Vec3, max_distance: f32) -> Option<ClosestPoint> {
        let q = Vec3A::from(p);
        let bound = Self::bound_d2(p, max_distance)?;
        if self.nodes.is_empty() {
            return None;
        }
        let (mut inline, mut heap) = ([Child::default(); INLINE_STACK], Vec::new());
        let stack = self.walk_stack(&mut inline, &mut heap);
        let best = self.closest_walk(q, bound, None, stack);
        best.map(|slot| self.closest_result(q, slot))
    }

    /// [`closest_point`](Self::closest_point) for many points at once, in the caller's order; the same
    /// answers, exactly (ties included), and faster for many points.
    pub fn closest_points(&self, points: &[Vec3]) -> Vec<Option<ClosestPoint>> {
        self.closest_points_within(points, |_| f32::INFINITY)
    }

    /// [`closest_point_within`](Self::closest_point_within) for many points at once: `points[i]` with
    /// the bound `max_distance(i)`, answers in the caller's order and exactly those of the one-point
    /// call (ties included).
    ///
    /// Why it is faster: a single query over a large tree waits on memory. Here the points are visited in Morton (Z-curve)
    /// order of their positions, so consecutive walks read the nodes and triangles the walk before left
    /// in the cache, and each walk starts with the distance to the previous point's triangle as its
    /// bound: an exact upper bound (that triangle is on the surface) that is usually the answer or close
    /// to it, so the walk prunes from its first node instead of after it has found a near triangle.
    pub fn closest_points_within(
        &self,
        points: &[Vec3],
        max_distance: impl Fn(usize) -> f32,
    ) -> Vec<Option<ClosestPoint>> {
        let mut out = vec![None; points.len()];
        if self.nodes.is_empty() {
            return out;
        }
        let (mut inline, mut heap) = ([Child::default(); INLINE_STACK], Vec::new());
        let stack = self.walk_stack(&mut inline, &mut heap);
        // The previous walk's best candidate (a primitive slot).
        let mut previous: Option<usize> = None;
        for i in morton_order(points) {
            let p = points[i];
            let Some(bound) = Self::bound_d2(p, max_distance(i)) else {
                continue;
            };
            let q = Vec3A::from(p);
            // Seeding with a real triangle keeps the answer exact: the walk returns the least
            // (distance, triangle index) whatever candidate it starts from, as long as the seed's
            // distance is measured as the walk would measure it.
            let seed = previous.and_then(|slot| {
                let d2 = self.tris[slot / WIDTH].closest(&splat(q)).d2[slot % WIDTH];
                (d2 < bound).then_some((slot, d2))
            });
            let best = match seed {
                Some((slot, d2)) => self.closest_walk(q, d2, Some(slot), stack),
                None => self.closest_walk(q, bound, None, stack),
            };
            if let Some(slot) = best {
                previous = Some(slot);
                out[i] = Some(self.closest_result(q, slot));
            }
        }
        out
    }

    /// The squared search bound for a closest-point query at `p` within `max_distance` (inclusive);
    /// `None` for a query that has no answer (non-finite `p`, NaN or negative `max_distance`).
    fn bound_d2(p: Vec3, max_distance: f32) -> Option<f32> {
        if !p.is_finite() || max_distance.is_nan() || max_distance < 0.0 {
            return None;
        }
        Some(if max_distance.is_finite() {
            // Inclusive bound; squaring may round below the true square, so step one ulp up.
            (max_distance * max_distance).next_up()
        } else {
            f32::INFINITY
        })
    }

    /// The answer for `q` whose nearest triangle is in primitive slot `slot`, measured as the walk
    /// measured it.
    fn closest_result(&self, q: Vec3A, slot: usize) -> ClosestPoint {
        let (point, bary) = self.tris[slot / WIDTH]
            .closest(&splat(q))
            .lane(slot % WIDTH);
        ClosestPoint {
            triangle: self.triangle_of(slot),
            bary,
            point: point.into(),
            distance: (point - q).length(),
        }
    }

    /// Depth-first search for the triangle nearest to `q`, nearer boxes first, pruning boxes farther
    /// than the best so far. Starts from primitive slot `best` at squared distance `best_d2` (or from
    /// nothing closer than `best_d2`) and returns the slot of the least (squared distance, triangle
    /// index) found below that bound, so a seed only speeds the search up and never changes its answer.
    /// `stack` comes from [`walk_stack`](Self::walk_stack).
    ///
    /// The walk is written to branch as little as possible, because which children pass and which
    /// triangle of a leaf is nearest are close to random: children are pushed by
    /// [`push_children`](Self::push_children), and a leaf's nearest lane is found by a horizontal
    /// minimum.
    #[inline(always)]
    fn closest_walk(
        &self,
        q: Vec3A,
        mut best_d2: f32,
        best: Option<usize>,
        stack: &mut [Child],
    ) -> Option<usize> {
        let qs = splat(q);
        let nodes = &self.nodes;
        // The best slot so far (usize::MAX while there is none) and its triangle index, for ties
        // (u32::MAX, above every index, while there is none).
        let mut best_slot = best.unwrap_or(usize::MAX);
        let mut best_triangle = best.map_or(u32::MAX, |slot| self.triangle_of(slot));
        stack[0] = Child {
            index: 0,
            count: 0,
            key: 0.0,
        };
        let mut len = 1;
        while len > 0 {
            len -= 1;
            let child = stack[len];
            if child.key > best_d2 {
                continue;
            }
            if child.count > 0 {
                // A leaf starts a group of four slots; its triangles fill `count` slots from there,
                // in increasing triangle index, and the lanes after the last repeat it. So the first
                // lane at the group's least distance is the group's answer, ties included.
                let start = child.index as usize;
                let end = start + child.count as usize;
                for group in start / WIDTH..end.div_ceil(WIDTH) {
                    let Some(tris) = self.tris.get(group) else {
                        break;
                    };
                    let d2 = tris.closest(&qs).d2;
                    let least = d2.min_element();
                    let lanes = d2.cmpeq(Vec4::splat(least)).bitmask();
                    if lanes == 0 {
                        // Only NaN distances (an overflowing query): nothing to take.
                        continue;
                    }
                    let lane = lanes.trailing_zeros() as usize;
                    let triangle = tris.triangle[lane];
                    // Without a branch: whether a leaf improves on the best is close to random too.
                    let better =
                        (least < best_d2) | ((least == best_d2) & (triangle < best_triangle));
                    best_d2 = select_unpredictable(better, least, best_d2);
                    best_slot = select_unpredictable(better, group * WIDTH + lane, best_slot);
                    best_triangle = select_unpredictable(better, triangle, best_triangle);
                }
                continue;
            }
            let Some(node) = nodes.get(child.index as usize) else {
                continue;
            };
            let d2v = node.box_distances2(&qs);
            let pass = d2v.cmple(Vec4::splat(best_d2)).bitmask() & node.occupied();
            len = self.push_children(stack, len, node, pass, d2v.to_array());
        }
        (best_slot != usize::MAX).then_some(best_slot)
    }
}

/// Indices of `points` in Morton (Z-curve) order of their positions over the finite points' bounding
/// box, 10 bits per axis; non-finite points go last. Points close in the order are close in space, so
/// walks taken in this order share the tree nodes they read.
fn morton_order(points: &[Vec3]) -> Vec<usize> {
    let Some((lo, hi)) = finite_bounds(points) else {
        return (0..points.len()).collect();
    };
    let scale = Vec3::splat(1023.0) / (hi - lo).max(Vec3::splat(f32::MIN_POSITIVE));
    let mut keys: Vec<u64> = points
        .iter()
        .enumerate()
        .map(|(i, &p)| {
            let code = if p.is_finite() {
                let c = ((p - lo) * scale).clamp(Vec3::ZERO, Vec3::splat(1023.0));
                spread_bits(c.x as u32)
                    | spread_bits(c.y as u32) << 1
                    | spread_bits(c.z as u32) << 2
            } else {
                u32::MAX
            };
            (code as u64) << 32 | i as u64
        })
        .collect();
    keys.sort_unstable();
    keys.into_iter().map(|k| k as u32 as usize).collect()
}

/// The low 10 bits of `v` spread to every third bit (bit `k` to bit `3k`), for a 30-bit Morton code.
fn spread_bits(v: u32) -> u32 {
    let mut x = v & 0x3ff;
    x = (x | x << 16) & 0x0300_00ff;
    x = (x | x << 8) & 0x0300_f00f;
    x = (x | x << 4) & 0x030c_30c3;
    x = (x | x << 2) & 0x0924_9249;
    x
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::bvh::tree::tests::square;

    #[test]
    fn closest_point_lands_on_faces_edges_and_corners() {
        let (p, t) = square();
        let bvh = MeshBvh::build(&p, &t);
        let above = bvh.closest_point(Vec3::new(0.2, 0.7, 3.0)).unwrap();
        assert_eq!(above.triangle, 1);
        assert!((above.distance - 3.0).abs() < 1e-6);
        assert!((above.point - Vec3::new(0.2, 0.7, 0.0)).length() < 1e-6);
        let beside = bvh.closest_point(Vec3::new(2.0, 0.5, 0.0)).unwrap();
        assert!((beside.point - Vec3::new(1.0, 0.5, 0.0)).length() < 1e-6);
        let corner = bvh.closest_point(Vec3::new(-1.0, -1.0, 1.0)).unwrap();
        assert!(corner.point.length() < 1e-6);
        assert!((corner.distance - 3f32.sqrt()).abs() < 1e-6);
        assert!(bvh
            .closest_point_within(Vec3::new(0.5, 0.5, 3.0), 2.9)
            .is_none());
        assert!(bvh
            .closest_point_within(Vec3::new(0.5, 0.5, 3.0), 3.0)
            .is_some());
    }
}
