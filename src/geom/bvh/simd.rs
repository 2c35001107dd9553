//! The tree's four-wide packets: `Node4` (four child boxes) and `Tri4` (four triangles), each laid out as
//! structure of arrays so that one SIMD pass measures all four, and the small branch-free helpers the
//! walks share (prefetch, a sorting network). Imports glam only: every other file of the BVH builds on it.

use glam::{Vec3A, Vec4};

/// `Node4::index` of a child slot that holds nothing.
pub(super) const NO_CHILD: u32 = u32::MAX;

/// Children per node. Four boxes fit one SIMD pass (`Vec4`), and a four-wide tree is half as deep as a
/// binary one, which halves the chain of dependent memory reads a query waits on.
pub(super) const WIDTH: usize = 4;

/// Up to four children of a tree node: their boxes as structure of arrays (one `Vec4` per coordinate, so
/// one pass measures all four), and for each either the node holding its own children (`count == 0`)
/// or the primitive slots `index..index + count` of a leaf. Empty slots have `index == NO_CHILD` and an
/// inverted box. Two cache lines, read together.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
pub(super) struct Node4 {
    pub(super) min: [Vec4; 3],
    pub(super) max: [Vec4; 3],
    pub(super) index: [u32; WIDTH],
    pub(super) count: [u32; WIDTH],
}

impl Node4 {
    pub(super) const EMPTY: Node4 = Node4 {
        min: [Vec4::splat(f32::MAX); 3],
        max: [Vec4::splat(f32::MIN); 3],
        index: [NO_CHILD; WIDTH],
        count: [0; WIDTH],
    };

    pub(super) fn set_box(&mut self, i: usize, (lo, hi): ([f32; 3], [f32; 3])) {
        for axis in 0..3 {
            self.min[axis][i] = lo[axis];
            self.max[axis][i] = hi[axis];
        }
    }

    #[inline(always)]
    pub(super) fn child_box(&self, i: usize) -> (Vec3A, Vec3A) {
        let [x0, y0, z0] = self.min;
        let [x1, y1, z1] = self.max;
        (
            Vec3A::new(x0[i], y0[i], z0[i]),
            Vec3A::new(x1[i], y1[i], z1[i]),
        )
    }

    /// Squared distances from `q` (each coordinate splatted) to the four child boxes (zero inside).
    #[inline(always)]
    pub(super) fn box_distances2(&self, q: &[Vec4; 3]) -> Vec4 {
        let mut d2 = Vec4::ZERO;
        for ((lo, hi), q) in self.min.iter().zip(&self.max).zip(q) {
            let d = (*lo - *q).max(*q - *hi).max(Vec4::ZERO);
            d2 += d * d;
        }
        d2
    }

    /// Bit `i` set where child slot `i` holds something.
    #[inline(always)]
    pub(super) fn occupied(&self) -> u32 {
        let mut m = 0;
        for (i, &index) in self.index.iter().enumerate() {
            m |= ((index != NO_CHILD) as u32) << i;
        }
        m
    }

    #[inline(always)]
    pub(super) fn child(&self, i: usize, key: f32) -> Child {
        Child {
            index: self.index[i],
            count: self.count[i],
            key,
        }
    }
}

/// Four triangles as structure of arrays: `corners[k][axis]` holds corner `k`'s coordinate along
/// `axis` for each lane, `triangle` each lane's index in the mesh (in the same cache lines, so the
/// walk settles ties without another read).
#[derive(Clone, Copy, Debug)]
#[repr(C, align(16))]
pub(super) struct Tri4 {
    pub(super) corners: [[Vec4; 3]; 3],
    pub(super) triangle: [u32; WIDTH],
}

/// The points of four triangles nearest to one query point (see [`Tri4::closest`]).
pub(super) struct Closest4 {
    /// Squared distances from the query point.
    pub(super) d2: Vec4,
    /// The nearest points, one `Vec4` per coordinate.
    point: [Vec4; 3],
    /// Their barycentric weights of corners b and c (that of a is `1 - v - w`).
    v: Vec4,
    w: Vec4,
}

impl Closest4 {
    #[inline(always)]
    pub(super) fn lane(&self, i: usize) -> (Vec3A, [f32; 3]) {
        let [x, y, z] = self.point;
        let (v, w) = (self.v[i], self.w[i]);
        (Vec3A::new(x[i], y[i], z[i]), [1.0 - v - w, v, w])
    }
}

impl Tri4 {
    /// The corners of lane `i`.
    #[inline(always)]
    pub(super) fn lane(&self, i: usize) -> [Vec3A; 3] {
        self.corners.map(|[x, y, z]| Vec3A::new(x[i], y[i], z[i]))
    }

    /// Four triangles (mesh index and corners), one to a lane.
    pub(super) fn pack(triangle: [u32; WIDTH], lanes: [[Vec3A; 3]; WIDTH]) -> Self {
        Tri4 {
            corners: std::array::from_fn(|k| {
                std::array::from_fn(|axis| Vec4::from_array(lanes.map(|t| t[k][axis])))
            }),
            triangle,
        }
    }

    /// The point of each triangle nearest to `q` (each coordinate splatted), by the Voronoi regions of
    /// Ericson, Real-Time Collision Detection, 5.1.5, evaluated for all four lanes without a branch:
    /// each region's barycentrics are worked out and the region that holds `q` picked by mask (the
    /// lanes of a region that does not apply may divide by zero; those values are never picked).
    #[inline(always)]
    pub(super) fn closest(&self, q: &[Vec4; 3]) -> Closest4 {
        let [a, b, c] = self.corners;
        let sub = |u: &[Vec4; 3], v: &[Vec4; 3]| [u[0] - v[0], u[1] - v[1], u[2] - v[2]];
        let dot = |u: &[Vec4; 3], v: &[Vec4; 3]| u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
        let (ab, ac) = (sub(&b, &a), sub(&c, &a));
        let (ap, bp, cp) = (sub(q, &a), sub(q, &b), sub(q, &c));
        let (d1, d2) = (dot(&ab, &ap), dot(&ac, &ap));
        let (d3, d4) = (dot(&ab, &bp), dot(&ac, &bp));
        let (d5, d6) = (dot(&ab, &cp), dot(&ac, &cp));
        let va = d3 * d6 - d5 * d4;
        let vb = d5 * d2 - d1 * d6;
        let vc = d1 * d4 - d3 * d2;
        let zero = Vec4::ZERO;
        let one = Vec4::ONE;
        // Inside the face.
        let denom = one / (va + vb + vc);
        let (mut v, mut w) = (vb * denom, vc * denom);
        // Then the regions of Ericson's early returns, last first, so that the first that applies wins.
        let (e, f) = (d4 - d3, d5 - d6);
        let on_bc = va.cmple(zero) & e.cmpge(zero) & f.cmpge(zero);
        let t = e / (e + f);
        (v, w) = (Vec4::select(on_bc, one - t, v), Vec4::select(on_bc, t, w));
        let on_ac = vb.cmple(zero) & d2.cmpge(zero) & d6.cmple(zero);
        let t = d2 / (d2 - d6);
        (v, w) = (Vec4::select(on_ac, zero, v), Vec4::select(on_ac, t, w));
        let at_c = d6.cmpge(zero) & d5.cmple(d6);
        (v, w) = (Vec4::select(at_c, zero, v), Vec4::select(at_c, one, w));
        let on_ab = vc.cmple(zero) & d1.cmpge(zero) & d3.cmple(zero);
        let t = d1 / (d1 - d3);
        (v, w) = (Vec4::select(on_ab, t, v), Vec4::select(on_ab, zero, w));
        let at_b = d3.cmpge(zero) & d4.cmple(d3);
        (v, w) = (Vec4::select(at_b, one, v), Vec4::select(at_b, zero, w));
        let at_a = d1.cmple(zero) & d2.cmple(zero);
        (v, w) = (Vec4::select(at_a, zero, v), Vec4::select(at_a, zero, w));
        let point = [0, 1, 2].map(|i| a[i] + ab[i] * v + ac[i] * w);
        let diff = sub(&point, q);
        Closest4 {
            d2: dot(&diff, &diff),
            point,
            v,
            w,
        }
    }
}

/// A child reached by a walk: where it points and how near it is (squared distance or ray entry).
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Child {
    pub(super) index: u32,
    pub(super) count: u32,
    pub(super) key: f32,
}

/// Asks the cache for the three cache lines from `p` (a leaf's `Tri4` or a `Node4`) ahead of their
/// use: a walk's reads are dependent, so overlapping the misses of the children it will visit next is
/// where the time goes. `p` need not point into anything.
#[inline(always)]
pub(super) fn prefetch_lines(p: *const u8) {
    prefetch_bytes(p, 3 * 64);
}

#[inline(always)]
fn prefetch_bytes(p: *const u8, len: usize) {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
        // SAFETY: a prefetch never dereferences its address (any address is allowed) and SSE is part of
        // the x86_64 baseline.
        unsafe {
            for offset in (0..len).step_by(64) {
                _mm_prefetch::<_MM_HINT_T0>(p.wrapping_add(offset).cast::<i8>());
            }
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (p, len);
}

/// Sorts four keys largest first with the five compare-exchanges of the optimal network (no branch:
/// each is a `max`/`min` pair).
#[inline(always)]
pub(super) fn sort4_descending(k: &mut [u32; WIDTH]) {
    for (i, j) in [(0, 1), (2, 3), (0, 2), (1, 3), (1, 2)] {
        let (a, b) = (k[i], k[j]);
        k[i] = a.max(b);
        k[j] = a.min(b);
    }
}

/// A point with each coordinate splatted across four lanes.
#[inline(always)]
pub(super) fn splat(q: Vec3A) -> [Vec4; 3] {
    [Vec4::splat(q.x), Vec4::splat(q.y), Vec4::splat(q.z)]
}
