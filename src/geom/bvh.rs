//! Bounding-volume hierarchy over a mesh's triangles: closest ray hit, all hits along a ray and the closest
//! point on the surface. The one wrapper over obvhs in facefit.
//!
//! obvhs builds the tree (PLOC, one core); we copy `Bvh2::nodes` into a layout of our own and walk it
//! ourselves: four-wide nodes (an obvhs node's grandchildren) whose boxes one SIMD pass measures, laid out
//! depth first, with the children a walk will visit prefetched, because the queries are bound by
//! dependent memory reads (random-order queries take about 2.5 times as long as repeated ones on this
//! tree; `benches/geom.rs`). A leaf's triangles are stored four to an entry as structure of arrays,
//! so the closest-point walk measures a whole leaf in one branch-free SIMD pass (the scalar Voronoi-region
//! test, one triangle at a time, mispredicted about as often as it branched: 15–30 % of the time of
//! 10k near-surface queries; rays, which read a lane at a time, pay 10–40 % for this layout, and
//! facefit casts few of them). The closest-point query has no
//! counterpart in obvhs, and the ray walk is ours too because obvhs' slab test replaces tiny direction
//! components by `±1/ε`, which culls boxes a nearly axis-parallel ray really passes through.

use std::hint::select_unpredictable;

use glam::{DVec3, Vec3, Vec3A, Vec4};
use obvhs::{aabb::Aabb, bvh2::builder::build_bvh2, bvh2::Bvh2, BvhBuildParams};

use super::{SurfacePoint, TriMesh};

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

/// A BVH over the triangles of a mesh. Owns a copy of the positions and triangles, so the mesh may change
/// afterwards (rebuild to see the change).
///
/// Triangles that cannot be hit are left out of the tree and never reported: those with a repeated or
/// out-of-range index, a non-finite corner, or (near) zero area by the same test as
/// [`TriMesh::validate`](super::TriMesh::validate).
#[derive(Clone)]
pub struct MeshBvh {
    positions: Vec<Vec3>,
    triangles: Vec<[u32; 3]>,
    /// The tree; `nodes[0]` holds the root in slot 0 and nothing else. Empty when nothing is queryable.
    nodes: Vec<Node4>,
    /// The triangles in primitive-slot order (leaf order), four slots to an entry, so a leaf reads
    /// contiguous memory and one SIMD pass measures four of its triangles. Each leaf starts a new entry;
    /// the lanes after its last triangle repeat that triangle.
    tris: Vec<Tri4>,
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
const INLINE_STACK: usize = 64;

/// `Node4::index` of a child slot that holds nothing.
const NO_CHILD: u32 = u32::MAX;

/// Children per node. Four boxes fit one SIMD pass (`Vec4`), and a four-wide tree is half as deep as a
/// binary one, which halves the chain of dependent memory reads a query waits on.
const WIDTH: usize = 4;

/// Up to four children of a tree node: their boxes as structure of arrays (one `Vec4` per coordinate, so
/// one pass measures all four), and for each either the node holding its own children (`count == 0`)
/// or the primitive slots `index..index + count` of a leaf. Empty slots have `index == NO_CHILD` and an
/// inverted box. Two cache lines, read together.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
struct Node4 {
    min: [Vec4; 3],
    max: [Vec4; 3],
    index: [u32; WIDTH],
    count: [u32; WIDTH],
}

impl Node4 {
    const EMPTY: Node4 = Node4 {
        min: [Vec4::splat(f32::MAX); 3],
        max: [Vec4::splat(f32::MIN); 3],
        index: [NO_CHILD; WIDTH],
        count: [0; WIDTH],
    };

    fn set_box(&mut self, i: usize, (lo, hi): ([f32; 3], [f32; 3])) {
        for axis in 0..3 {
            self.min[axis][i] = lo[axis];
            self.max[axis][i] = hi[axis];
        }
    }

    #[inline(always)]
    fn child_box(&self, i: usize) -> (Vec3A, Vec3A) {
        let [x0, y0, z0] = self.min;
        let [x1, y1, z1] = self.max;
        (
            Vec3A::new(x0[i], y0[i], z0[i]),
            Vec3A::new(x1[i], y1[i], z1[i]),
        )
    }

    /// Squared distances from `q` (each coordinate splatted) to the four child boxes (zero inside).
    #[inline(always)]
    fn box_distances2(&self, q: &[Vec4; 3]) -> Vec4 {
        let mut d2 = Vec4::ZERO;
        for ((lo, hi), q) in self.min.iter().zip(&self.max).zip(q) {
            let d = (*lo - *q).max(*q - *hi).max(Vec4::ZERO);
            d2 += d * d;
        }
        d2
    }

    /// Bit `i` set where child slot `i` holds something.
    #[inline(always)]
    fn occupied(&self) -> u32 {
        let mut m = 0;
        for (i, &index) in self.index.iter().enumerate() {
            m |= ((index != NO_CHILD) as u32) << i;
        }
        m
    }

    #[inline(always)]
    fn child(&self, i: usize, key: f32) -> Child {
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
struct Tri4 {
    corners: [[Vec4; 3]; 3],
    triangle: [u32; WIDTH],
}

/// The points of four triangles nearest to one query point (see [`Tri4::closest`]).
struct Closest4 {
    /// Squared distances from the query point.
    d2: Vec4,
    /// The nearest points, one `Vec4` per coordinate.
    point: [Vec4; 3],
    /// Their barycentric weights of corners b and c (that of a is `1 - v - w`).
    v: Vec4,
    w: Vec4,
}

impl Closest4 {
    #[inline(always)]
    fn lane(&self, i: usize) -> (Vec3A, [f32; 3]) {
        let [x, y, z] = self.point;
        let (v, w) = (self.v[i], self.w[i]);
        (Vec3A::new(x[i], y[i], z[i]), [1.0 - v - w, v, w])
    }
}

impl Tri4 {
    /// The corners of lane `i`.
    #[inline(always)]
    fn lane(&self, i: usize) -> [Vec3A; 3] {
        self.corners.map(|[x, y, z]| Vec3A::new(x[i], y[i], z[i]))
    }

    /// Four triangles (mesh index and corners), one to a lane.
    fn pack(triangle: [u32; WIDTH], lanes: [[Vec3A; 3]; WIDTH]) -> Self {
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
    fn closest(&self, q: &[Vec4; 3]) -> Closest4 {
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
struct Child {
    index: u32,
    count: u32,
    key: f32,
}

/// Asks the cache for the three cache lines from `p` (a leaf's `Tri4` or a `Node4`) ahead of their
/// use: a walk's reads are dependent, so overlapping the misses of the children it will visit next is
/// where the time goes. `p` need not point into anything.
#[inline(always)]
fn prefetch_lines(p: *const u8) {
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
fn sort4_descending(k: &mut [u32; WIDTH]) {
    for (i, j) in [(0, 1), (2, 3), (0, 2), (1, 3), (1, 2)] {
        let (a, b) = (k[i], k[j]);
        k[i] = a.max(b);
        k[j] = a.min(b);
    }
}

/// Subtrees with at most this many triangles become one leaf. obvhs' own SAH collapse would take 40% of
/// the build time; collapsing by count in our layout pass is nearly free and the queries are as fast.
const LEAF_SIZE: u32 = 4;

/// The tree in our layout, with the triangle data in leaf order (so a leaf reads contiguous memory),
/// each leaf starting at a multiple of four slots (the slots after its last triangle repeat it).
struct Layout {
    nodes: Vec<Node4>,
    tris: Vec<Tri4>,
    prim_triangle: Vec<u32>,
    /// Inner nodes on the longest path from the root.
    depth: usize,
}

/// Copies an obvhs binary tree into four-wide nodes, depth first so that a walk reads memory mostly
/// forwards. A node's four children are its binary grandchildren, opening the child with the largest
/// box first (the usual collapse of a BVH2 into a BVH4); subtrees of up to `LEAF_SIZE` triangles become
/// leaves whose triangles are laid out contiguously. `nodes[0]` holds the root in slot 0 only.
/// The builder's primitive `i` is triangle `kept[i]` of `triangles` over `positions`.
fn layout_nodes(bvh: &Bvh2, positions: &[Vec3], triangles: &[[u32; 3]], kept: &[u32]) -> Layout {
    // `kept` holds only triangles whose indices are in range (`usable_corners`), so the defaults
    // never stand in for a corner.
    let corners_of = |t: u32| -> [Vec3A; 3] {
        let tri = triangles.get(t as usize).copied().unwrap_or_default();
        tri.map(|i| Vec3A::from(positions.get(i as usize).copied().unwrap_or_default()))
    };
    let nodes = &bvh.nodes;
    let mut out = Layout {
        nodes: Vec::new(),
        // Leaves hold about two triangles on average (120k-triangle sphere and face scan), each
        // padded to four slots. Reserved here, before the temporaries, rather than at the end: the
        // other order made glibc return and refault the heap on every build (5× the page faults).
        tris: Vec::with_capacity(kept.len() / 2 + 1),
        prim_triangle: Vec::with_capacity(2 * kept.len() + WIDTH),
        depth: 0,
    };
    if nodes.is_empty() {
        return out;
    }
    let children = |n: usize| -> Option<(usize, usize)> {
        let node = &nodes[n];
        let first = node.first_index as usize;
        (node.prim_count == 0 && first + 1 < nodes.len()).then_some((first, first + 1))
    };
    // Triangles under each node, children before parents. obvhs writes a node's children after it,
    // so one pass backwards over the array is such an order and reads memory in sequence (a walk down
    // the tree waits on a cache miss at every node: 3.5–3.8 ms of a 120k-triangle build, against
    // 1.3 ms for the pass). Should a tree not be laid out so, an explicit post-order walk gives the
    // order.
    let mut under = vec![0u32; nodes.len()];
    let count_under = |n: usize, under: &[u32]| match children(n) {
        Some((l, r)) => under[l].saturating_add(under[r]),
        None => nodes[n].prim_count,
    };
    let mut backwards = true;
    for n in (0..nodes.len()).rev() {
        if children(n).is_some_and(|(l, _)| l <= n) {
            backwards = false;
            break;
        }
        under[n] = count_under(n, &under);
    }
    if !backwards {
        let mut walk = vec![(0usize, false)];
        while let Some((n, expanded)) = walk.pop() {
            match children(n) {
                Some((l, r)) if !expanded => {
                    walk.push((n, true));
                    walk.push((l, false));
                    walk.push((r, false));
                }
                _ => under[n] = count_under(n, &under),
            }
        }
    }
    // An obvhs node that becomes one of our inner nodes (rather than a leaf).
    let is_inner = |n: usize| under[n] > LEAF_SIZE && children(n).is_some();
    // Appends every triangle of the subtree at `n` to the leaf-ordered slots, padded to a multiple of
    // four; returns (start, count).
    let gather = |n: usize, out: &mut Layout, stack: &mut Vec<usize>| {
        let start = out.prim_triangle.len() as u32;
        stack.clear();
        stack.push(n);
        while let Some(m) = stack.pop() {
            if let Some((l, r)) = children(m) {
                stack.push(r);
                stack.push(l);
                continue;
            }
            let node = &nodes[m];
            let first = node.first_index as usize;
            for slot in first..first + node.prim_count as usize {
                let p = bvh.primitive_indices.get(slot);
                if let Some(&t) = p.and_then(|&p| kept.get(p as usize)) {
                    out.prim_triangle.push(t);
                }
            }
        }
        let count = out.prim_triangle.len() as u32 - start;
        // In increasing triangle index, which lets the closest-point walk settle ties by lane.
        out.prim_triangle[start as usize..].sort_unstable();
        while !out.prim_triangle.len().is_multiple_of(WIDTH) {
            let last = out.prim_triangle[out.prim_triangle.len() - 1];
            out.prim_triangle.push(last);
        }
        (start, count)
    };
    let aabb_of = |n: usize| {
        let a = nodes[n].aabb();
        (a.min.to_array(), a.max.to_array())
    };
    let half_area = |n: usize| {
        let a = nodes[n].aabb();
        let e = a.max - a.min;
        e.x * e.y + e.y * e.z + e.z * e.x
    };

    let mut root = Node4::EMPTY;
    root.set_box(0, aabb_of(0));
    out.nodes.push(root);
    let mut gather_stack = Vec::new();
    // (node, child slot, obvhs node, level of `node`: 1 for `nodes[0]`) still to be filled in.
    let mut pending = vec![(0usize, 0usize, 0usize, 1usize)];
    while let Some((node, slot, n, depth)) = pending.pop() {
        out.depth = out.depth.max(depth);
        if !is_inner(n) {
            let (start, count) = gather(n, &mut out, &mut gather_stack);
            out.nodes[node].index[slot] = if count > 0 { start } else { NO_CHILD };
            out.nodes[node].count[slot] = count;
            continue;
        }
        // Open the largest inner member until there are four (or nothing left to open).
        let mut members = [n; WIDTH];
        let mut len = 1;
        while len < WIDTH {
            let mut open = None;
            let mut largest = f32::NEG_INFINITY;
            for (i, &m) in members[..len].iter().enumerate() {
                if is_inner(m) && half_area(m) > largest {
                    largest = half_area(m);
                    open = Some(i);
                }
            }
            let Some((i, (l, r))) = open.and_then(|i| Some((i, children(members[i])?))) else {
                break;
            };
            members.copy_within(i + 1..len, i + 2);
            members[i] = l;
            members[i + 1] = r;
            len += 1;
        }
        let members = &members[..len];
        let new = out.nodes.len();
        out.nodes[node].index[slot] = new as u32;
        out.nodes[node].count[slot] = 0;
        let mut inner = Node4::EMPTY;
        for (i, &m) in members.iter().enumerate() {
            inner.set_box(i, aabb_of(m));
        }
        out.nodes.push(inner);
        // Pushed in reverse so the first member's subtree is laid out right after this node.
        for (i, &m) in members.iter().enumerate().rev() {
            pending.push((new, i, m, depth + 1));
        }
    }
    // The corners, in a pass of their own over the slots: here the reads of one triangle's corners do
    // not wait on the tree walk or on the triangle before, so the memory system overlaps them.
    // `gather` pads every leaf to whole groups of four, so the chunks are whole too.
    let slots = out.prim_triangle.chunks_exact(WIDTH);
    out.tris.extend(slots.map(|slots| {
        let triangle: [u32; WIDTH] = std::array::from_fn(|i| slots[i]);
        Tri4::pack(triangle, triangle.map(corners_of))
    }));
    out
}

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
    /// Why it is faster: a single query over a large tree waits on memory (a random query costs about
    /// 2.5 times a repeated one; `benches/geom.rs`). Here the points are visited in Morton (Z-curve)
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

    /// The mesh index of the triangle in primitive slot `slot`.
    #[inline(always)]
    fn triangle_of(&self, slot: usize) -> u32 {
        self.tris[slot / WIDTH].triangle[slot % WIDTH]
    }

    /// The corners of the triangle in primitive slot `slot`.
    #[inline(always)]
    fn corners(&self, slot: usize) -> [Vec3A; 3] {
        self.tris[slot / WIDTH].lane(slot % WIDTH)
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

    /// Pushes the children of `node` whose bit is set in `pass` onto `stack[..len]`, nearest (least
    /// `keys`, each non-negative) on top, and asks the cache for them; returns the new length.
    /// Without a branch per child (which children pass is close to random, and mispredicted branches
    /// were most of a walk's time): the children are ordered by a sorting network, all four slots
    /// are written whatever passed, and the length grows by the number that did. `stack` must hold
    /// `len + WIDTH` entries, which a stack from [`walk_stack`](Self::walk_stack) does.
    #[inline(always)]
    fn push_children(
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
    fn walk_stack<'a>(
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

    /// Depth-first search for the triangle nearest to `q`, nearer boxes first, pruning boxes farther
    /// than the best so far. Starts from primitive slot `best` at squared distance `best_d2` (or from
    /// nothing closer than `best_d2`) and returns the slot of the least (squared distance, triangle
    /// index) found below that bound, so a seed only speeds the search up and never changes its answer.
    /// `stack` comes from [`walk_stack`](Self::walk_stack).
    ///
    /// The walk is written to branch as little as possible: which children pass and which triangle of
    /// a leaf is nearest are close to random, and mispredicted branches were most of a query's time
    /// (a 10k-query batch cost 1.3–1.9 µs a query with every byte it read in the cache): children
    /// are pushed by [`push_children`](Self::push_children), and a leaf's nearest lane is found by a
    /// horizontal minimum.
    ///
    /// What is left is the number of boxes a query opens, and that is the boxes', not the seed's:
    /// seeded with its exact answer, a query 0–5 mm off the 120k-triangle sphere still opens 18 nodes
    /// and 8 leaves (31 pops; 26 nodes and 14 leaves on the face scan), against 13 and 4 on the
    /// surface, because the axis-aligned boxes of patches tilted to the axes are thick and the ball
    /// around an off-surface point reaches them. Boxes in each node's own frame (turned to its
    /// patch's normal) halved the leaves opened but not the nodes, and cost more per node and in the
    /// build than they saved; a better-seeded start, obvhs' reinsertion or a wider PLOC search, and
    /// leaves of 8 triangles changed the times by 5 % or less. Wider nodes are untried.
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
fn finite_bounds(positions: &[Vec3]) -> Option<(Vec3, Vec3)> {
    positions
        .iter()
        .filter(|p| p.is_finite())
        .fold(None, |acc, &p| match acc {
            None => Some((p, p)),
            Some((lo, hi)) => Some((lo.min(p), hi.max(p))),
        })
}

/// A point with each coordinate splatted across four lanes.
#[inline(always)]
fn splat(q: Vec3A) -> [Vec4; 3] {
    [Vec4::splat(q.x), Vec4::splat(q.y), Vec4::splat(q.z)]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::bary;

    /// The unit square in z = 0 as two counter-clockwise triangles (normal +z), and a degenerate one.
    fn square() -> (Vec<Vec3>, Vec<[u32; 3]>) {
        (
            vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y],
            vec![[0, 1, 2], [0, 2, 3], [0, 0, 1]],
        )
    }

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

    #[test]
    fn a_nearly_axis_parallel_ray_is_not_culled() {
        // obvhs' own slab test turns a component below f32::EPSILON into ±1/ε, which would cull this box.
        let (p, t) = square();
        let bvh = MeshBvh::build(&p, &t);
        let dir = Vec3::new(1e-9, 0.0, -1.0);
        assert!(bvh.ray_hit(Vec3::new(0.5, 0.5, 1.0), dir, 2.0).is_some());
    }
}
