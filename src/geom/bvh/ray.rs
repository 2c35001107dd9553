//! Ray queries: the nearest hit and every hit along a ray, by a depth-first walk of our own in f64.
//! Ours rather than obvhs' because its slab test replaces tiny direction components by `±1/ε`, which
//! culls boxes a nearly axis-parallel ray really passes through.

use glam::{DVec3, Vec3, Vec3A};

use super::simd::{Child, NO_CHILD, WIDTH};
use super::tree::{MeshBvh, INLINE_STACK};

/// Where a ray meets a triangle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RayHit {
    /// Index of the triangle in the mesh the BVH was built from.
    pub triangle: u32,
    /// Barycentric weights of the hit point, in the triangle's corner order.
    pub bary: [f32; 3],
    /// Ray parameter: the hit is at `origin + t * dir`, so `t` is in units of `|dir|` (a distance only when
    /// `dir` is unit length).
    pub t: f32,
    /// The hit point on the triangle.
    pub point: Vec3,
    /// True when the ray meets the triangle's counter-clockwise (outward) side: `dir · (b-a)×(c-a) < 0`.
    pub front_facing: bool,
}

impl MeshBvh {
    /// The nearest hit of the ray `origin + t * dir` with `t` in `[0, t_max]` (`t` in units of `|dir|`;
    /// pass `f32::INFINITY` for an unbounded ray). `None` on a miss, a zero or non-finite `dir`, or a
    /// non-finite origin. Ties in `t` go to the lower triangle index, so results are deterministic.
    pub fn ray_hit(&self, origin: Vec3, dir: Vec3, t_max: f32) -> Option<RayHit> {
        let ray = RayQuery::new(origin, dir, t_max)?;
        let mut best: Option<(f64, usize, [f64; 3])> = None;
        // Shrinks as hits are found; shared between the walk (pruning) and the visitor (updating).
        let limit = std::cell::Cell::new(ray.t_max);
        self.walk_ray(
            &ray,
            || limit.get(),
            |slot, corners| {
                if let Some((t, bary)) = ray.intersect(corners) {
                    let better = match best {
                        None => true,
                        Some((bt, bslot, _)) => {
                            t < bt || (t == bt && self.triangle_of(slot) < self.triangle_of(bslot))
                        }
                    };
                    if better {
                        best = Some((t, slot, bary));
                        limit.set(t);
                    }
                }
            },
        );
        best.map(|(t, slot, bary)| self.make_hit(&ray, slot, t, bary))
    }

    /// Every hit of the ray `origin + t * dir` with `t` in `[0, t_max]`, sorted by `t` (then by triangle).
    /// A ray through an edge or vertex shared by several triangles may report each of them.
    pub fn ray_hits(&self, origin: Vec3, dir: Vec3, t_max: f32) -> Vec<RayHit> {
        let Some(ray) = RayQuery::new(origin, dir, t_max) else {
            return Vec::new();
        };
        let mut hits = Vec::new();
        self.walk_ray(
            &ray,
            || ray.t_max,
            |slot, corners| {
                if let Some((t, bary)) = ray.intersect(corners) {
                    hits.push(self.make_hit(&ray, slot, t, bary));
                }
            },
        );
        hits.sort_by(|a, b| a.t.total_cmp(&b.t).then(a.triangle.cmp(&b.triangle)));
        hits
    }
    /// Depth-first walk of the boxes the ray passes through within `[0, limit()]`, nearer child first,
    /// calling `visit` for each primitive of each leaf reached. `limit` is re-read so that a closest-hit
    /// search prunes as it finds hits.
    fn walk_ray(
        &self,
        ray: &RayQuery,
        limit: impl Fn() -> f64,
        mut visit: impl FnMut(usize, &[Vec3A; 3]),
    ) {
        if self.nodes.is_empty() {
            return;
        }
        let (mut inline, mut heap) = ([Child::default(); INLINE_STACK], Vec::new());
        let stack = self.walk_stack(&mut inline, &mut heap);
        stack[0] = Child {
            index: 0,
            count: 0,
            key: 0.0,
        };
        let mut len = 1;
        while len > 0 {
            len -= 1;
            let child = stack[len];
            // Entry parameters are kept in f32 rounded down, so pruning against the limit stays
            // conservative.
            if (child.key as f64) > limit() {
                continue;
            }
            if child.count > 0 {
                let start = child.index as usize;
                for slot in start..start + child.count as usize {
                    visit(slot, &self.corners(slot));
                }
                continue;
            }
            let Some(node) = self.nodes.get(child.index as usize) else {
                continue;
            };
            let mut entry = [0.0f32; WIDTH];
            let mut pass = 0;
            for (i, entry) in entry.iter_mut().enumerate() {
                if node.index[i] == NO_CHILD {
                    continue;
                }
                let (lo, hi) = node.child_box(i);
                if let Some(t) = ray.box_entry(lo, hi, limit()) {
                    *entry = (t as f32).next_down().max(0.0);
                    pass |= 1 << i;
                }
            }
            len = self.push_children(stack, len, node, pass, entry);
        }
    }

    fn make_hit(&self, ray: &RayQuery, slot: usize, t: f64, bary: [f64; 3]) -> RayHit {
        let [a, b, c] = self.corners(slot);
        let normal = DVec3::from(Vec3::from(b - a)).cross(DVec3::from(Vec3::from(c - a)));
        RayHit {
            triangle: self.triangle_of(slot),
            bary: [bary[0] as f32, bary[1] as f32, bary[2] as f32],
            t: t as f32,
            point: (ray.origin + ray.dir * t).as_vec3(),
            front_facing: ray.dir.dot(normal) < 0.0,
        }
    }
}

/// A validated ray in f64, the precision the triangle test runs in (so rays through shared edges do not
/// slip between the two triangles).
struct RayQuery {
    origin: DVec3,
    dir: DVec3,
    t_max: f64,
}

impl RayQuery {
    fn new(origin: Vec3, dir: Vec3, t_max: f32) -> Option<Self> {
        if !origin.is_finite() || !dir.is_finite() || dir == Vec3::ZERO || t_max.is_nan() {
            return None;
        }
        if t_max < 0.0 {
            return None;
        }
        Some(Self {
            origin: origin.as_dvec3(),
            dir: dir.as_dvec3(),
            t_max: t_max as f64,
        })
    }

    /// Entry parameter of the ray into `aabb` clipped to `[0, limit]`, `None` when it misses. Axes along
    /// which the ray does not move are tested by containment, never by dividing by a tiny number.
    fn box_entry(&self, min: Vec3A, max: Vec3A, limit: f64) -> Option<f64> {
        let (mut lo, mut hi) = (0.0f64, limit);
        let min = min.as_dvec3();
        let max = max.as_dvec3();
        for axis in 0..3 {
            let (o, d) = (self.origin[axis], self.dir[axis]);
            if d == 0.0 {
                if o < min[axis] || o > max[axis] {
                    return None;
                }
                continue;
            }
            let inv = 1.0 / d;
            let t1 = (min[axis] - o) * inv;
            let t2 = (max[axis] - o) * inv;
            lo = lo.max(t1.min(t2));
            hi = hi.min(t1.max(t2));
            if lo > hi {
                return None;
            }
        }
        Some(lo)
    }

    /// Möller–Trumbore in f64, edges and vertices inclusive; `(t, bary)` for `t` in `[0, t_max]`.
    fn intersect(&self, corners: &[Vec3A; 3]) -> Option<(f64, [f64; 3])> {
        let a = Vec3::from(corners[0]).as_dvec3();
        let b = Vec3::from(corners[1]).as_dvec3();
        let c = Vec3::from(corners[2]).as_dvec3();
        let e1 = b - a;
        let e2 = c - a;
        let pvec = self.dir.cross(e2);
        let det = e1.dot(pvec);
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        let inv_det = 1.0 / det;
        let tvec = self.origin - a;
        let u = tvec.dot(pvec) * inv_det;
        if !(0.0..=1.0).contains(&u) {
            return None;
        }
        let qvec = tvec.cross(e1);
        let v = self.dir.dot(qvec) * inv_det;
        if v < 0.0 || u + v > 1.0 {
            return None;
        }
        let t = e2.dot(qvec) * inv_det;
        if !(0.0..=self.t_max).contains(&t) {
            return None;
        }
        Some((t, [1.0 - u - v, u, v]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::bary;
    use crate::geom::bvh::tree::tests::square;

    #[test]
    fn a_ray_down_the_z_axis_hits_the_square_from_the_front() {
        let (p, t) = square();
        let bvh = MeshBvh::build(&p, &t);
        assert_eq!(bvh.triangle_count(), 3);
        let hit = bvh
            .ray_hit(Vec3::new(0.75, 0.25, 2.0), Vec3::new(0.0, 0.0, -2.0), 10.0)
            .unwrap();
        assert_eq!(hit.triangle, 0);
        // dir has length 2, so the plane 2 units away is at t = 1.
        assert!((hit.t - 1.0).abs() < 1e-6);
        assert!(hit.front_facing);
        assert!((hit.point - Vec3::new(0.75, 0.25, 0.0)).length() < 1e-6);
        let recon = bary::interpolate3(hit.bary, p[0], p[1], p[2]);
        assert!((recon - hit.point).length() < 1e-6);
        // From below the ray sees the back; beyond t_max it sees nothing.
        let back = bvh
            .ray_hit(Vec3::new(0.25, 0.75, -1.0), Vec3::Z, 5.0)
            .unwrap();
        assert_eq!(back.triangle, 1);
        assert!(!back.front_facing);
        assert!(bvh
            .ray_hit(Vec3::new(0.25, 0.75, -1.0), Vec3::Z, 0.5)
            .is_none());
        // t_max is inclusive.
        assert!(bvh
            .ray_hit(Vec3::new(0.25, 0.75, -1.0), Vec3::Z, 1.0)
            .is_some());
    }

    #[test]
    fn all_hits_through_a_stack_of_squares_come_sorted() {
        let (p, t) = square();
        let mut positions = Vec::new();
        let mut triangles = Vec::new();
        for layer in [2.0f32, 0.0, 1.0] {
            let base = positions.len() as u32;
            positions.extend(p.iter().map(|v| *v + Vec3::Z * layer));
            triangles.extend(t[..2].iter().map(|tri| tri.map(|i| i + base)));
        }
        let bvh = MeshBvh::build(&positions, &triangles);
        let hits = bvh.ray_hits(Vec3::new(0.3, 0.6, 5.0), -Vec3::Z, f32::INFINITY);
        let ts: Vec<f32> = hits.iter().map(|h| h.t).collect();
        assert_eq!(ts.len(), 3);
        for (got, want) in ts.iter().zip([3.0, 4.0, 5.0]) {
            assert!((got - want).abs() < 1e-5, "{ts:?}");
        }
        assert!(bvh
            .ray_hits(Vec3::new(3.0, 0.6, 5.0), -Vec3::Z, 10.0)
            .is_empty());
    }

    #[test]
    fn a_nearly_axis_parallel_ray_is_not_culled() {
        // obvhs' own slab test turns a component below f32::EPSILON into ±1/ε, which would cull this box.
        let (p, t) = square();
        let bvh = MeshBvh::build(&p, &t);
        let dir = Vec3::new(1e-9, 0.0, -1.0);
        assert!(bvh.ray_hit(Vec3::new(0.5, 0.5, 1.0), dir, 2.0).is_some());
    }
}
