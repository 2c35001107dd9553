//! The build's second half: obvhs' binary tree copied into four-wide nodes in depth-first order, with the
//! triangles gathered into leaf order and packed four to an entry. Imports `simd` only.

use glam::{Vec3, Vec3A};
use obvhs::bvh2::Bvh2;

use super::simd::{Node4, Tri4, NO_CHILD, WIDTH};

/// Subtrees with at most this many triangles become one leaf: collapsing by count in this pass costs
/// almost nothing, where obvhs' own SAH collapse is a large part of the build.
const LEAF_SIZE: u32 = 4;

/// The tree in our layout, with the triangle data in leaf order (so a leaf reads contiguous memory),
/// each leaf starting at a multiple of four slots (the slots after its last triangle repeat it).
pub(super) struct Layout {
    pub(super) nodes: Vec<Node4>,
    pub(super) tris: Vec<Tri4>,
    prim_triangle: Vec<u32>,
    /// Inner nodes on the longest path from the root.
    pub(super) depth: usize,
}

/// Copies an obvhs binary tree into four-wide nodes, depth first so that a walk reads memory mostly
/// forwards. A node's four children are its binary grandchildren, opening the child with the largest
/// box first (the usual collapse of a BVH2 into a BVH4); subtrees of up to `LEAF_SIZE` triangles become
/// leaves whose triangles are laid out contiguously. `nodes[0]` holds the root in slot 0 only.
/// The builder's primitive `i` is triangle `kept[i]` of `triangles` over `positions`.
pub(super) fn layout_nodes(
    bvh: &Bvh2,
    positions: &[Vec3],
    triangles: &[[u32; 3]],
    kept: &[u32],
) -> Layout {
    // `kept` holds only triangles whose indices are in range (`usable_corners`), so the defaults
    // never stand in for a corner.
    let corners_of = |t: u32| -> [Vec3A; 3] {
        let tri = triangles.get(t as usize).copied().unwrap_or_default();
        tri.map(|i| Vec3A::from(positions.get(i as usize).copied().unwrap_or_default()))
    };
    let nodes = &bvh.nodes;
    let mut out = Layout {
        nodes: Vec::new(),
        // Leaves hold about two triangles on average, each padded to four slots. Reserved here,
        // before the temporaries, rather than at the end, so the allocator does not hand the heap back
        // and fault it in again on every build.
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
    // the tree would wait on a cache miss at every node). Should a tree not be laid out so, an
    // explicit post-order walk gives the order.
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
