//! Mesh quality measures for the adaptation report and the tests: triangle angles, triangles that flipped
//! between two poses of the same mesh, and topology (non-manifold edges, inconsistent orientation,
//! boundary loops).

use glam::Vec3;

/// Interior angles in degrees at corners `a`, `b` and `c`. They sum to 180 for any triangle with three
/// distinct corners; a corner touching a zero-length edge gets 0.
pub fn triangle_angles_deg(a: Vec3, b: Vec3, c: Vec3) -> [f32; 3] {
    // atan2(|u×v|, u·v) stays accurate for angles near 0 and 180, where acos of a dot product does not.
    let angle = |u: Vec3, v: Vec3| -> f32 {
        let (u, v) = (u.as_dvec3(), v.as_dvec3());
        u.cross(v).length().atan2(u.dot(v)).to_degrees() as f32
    };
    [
        angle(b - a, c - a),
        angle(c - b, a - b),
        angle(a - c, b - c),
    ]
}

/// Shape quality of a triangle, `4√3 A / (a² + b² + c²)`: 1 for an equilateral triangle, 0 for a
/// degenerate one (a sliver tends to 0 whichever edge collapses).
pub fn triangle_quality(a: Vec3, b: Vec3, c: Vec3) -> f32 {
    let (a, b, c) = (a.as_dvec3(), b.as_dvec3(), c.as_dvec3());
    let squares = (b - a).length_squared() + (c - b).length_squared() + (a - c).length_squared();
    if squares <= 0.0 {
        return 0.0;
    }
    let area = 0.5 * (b - a).cross(c - a).length();
    (4.0 * 3f64.sqrt() * area / squares) as f32
}

/// The lowest `triangle_quality` of a mesh (1 for a mesh without triangles); triangles referring to a
/// missing vertex are skipped.
pub fn min_triangle_quality(triangles: &[[u32; 3]], positions: &[Vec3]) -> f32 {
    triangles
        .iter()
        .filter_map(|t| {
            let p = |i: u32| positions.get(i as usize).copied();
            Some(triangle_quality(p(t[0])?, p(t[1])?, p(t[2])?))
        })
        .fold(1.0, f32::min)
}

/// How many triangles turned over between `before` and `after` (two position sets of the same mesh): their
/// normals are more than 90° apart. Triangles that are degenerate in either pose, or refer to a vertex
/// missing from either set, are not counted.
pub fn flipped_triangles(triangles: &[[u32; 3]], before: &[Vec3], after: &[Vec3]) -> usize {
    flipped_triangle_ids(triangles, before, after).count()
}

/// The indices of the triangles `flipped_triangles` counts.
pub fn flipped_triangle_ids<'a>(
    triangles: &'a [[u32; 3]],
    before: &'a [Vec3],
    after: &'a [Vec3],
) -> impl Iterator<Item = usize> + 'a {
    let normal = |positions: &[Vec3], [i, j, k]: [u32; 3]| -> Option<Vec3> {
        let a = *positions.get(i as usize)?;
        let b = *positions.get(j as usize)?;
        let c = *positions.get(k as usize)?;
        Some((b - a).cross(c - a))
    };
    triangles
        .iter()
        .enumerate()
        .filter(
            move |&(_, &tri)| match (normal(before, tri), normal(after, tri)) {
                (Some(n0), Some(n1)) => n0.as_dvec3().dot(n1.as_dvec3()) < 0.0,
                _ => false,
            },
        )
        .map(|(t, _)| t)
}

/// Topological facts about a triangle mesh.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Topology {
    /// Undirected edges used by more than two triangles.
    pub non_manifold_edges: usize,
    /// Edges shared by exactly two triangles that run along it in the same direction, so the two
    /// triangles' orientations (and normals) disagree.
    pub inconsistent_edges: usize,
    /// Boundary loops (edges used by one triangle), each as its vertices in order along the boundary in
    /// the direction the triangles traverse it. A boundary that does not close (possible next to
    /// non-manifold vertices) is listed as the open chain it is. Loops are ordered by their first edge.
    pub boundary_loops: Vec<Vec<u32>>,
}

/// Whether a surface point (barycentrics `bary` on `triangle`) lies on one of the `boundary` edges
/// (from `boundary_edges`), within 1e-4 of the barycentric range: where a closest-point query lands
/// when the query lies beyond the mesh's border or over one of its holes.
pub fn on_boundary(
    triangle: [u32; 3],
    bary: [f32; 3],
    boundary: &std::collections::HashSet<(u32, u32)>,
) -> bool {
    const EPS: f32 = 1e-4;
    (0..3).any(|k| {
        // The edge opposite corner k is where bary[k] vanishes.
        let (a, b) = (triangle[(k + 1) % 3], triangle[(k + 2) % 3]);
        bary[k] <= EPS && boundary.contains(&(a.min(b), a.max(b)))
    })
}

/// Edges used by exactly one triangle, as `(min, max)` vertex pairs.
pub fn boundary_edges(triangles: &[[u32; 3]]) -> std::collections::HashSet<(u32, u32)> {
    let mut count: std::collections::HashMap<(u32, u32), u32> = Default::default();
    for &[a, b, c] in triangles {
        for (x, y) in [(a, b), (b, c), (c, a)] {
            *count.entry((x.min(y), x.max(y))).or_default() += 1;
        }
    }
    count
        .into_iter()
        .filter(|&(_, n)| n == 1)
        .map(|(e, _)| e)
        .collect()
}

/// The topology of `triangles` over `vertex_count` vertices. Triangles with an index out of range are
/// ignored, as are the zero-length edges of triangles with a repeated index.
pub fn topology(triangles: &[[u32; 3]], vertex_count: usize) -> Topology {
    // Directed half-edges keyed by their undirected edge; sorting groups each edge's uses together and
    // makes the result independent of hashing.
    let mut half_edges: Vec<(u32, u32, bool)> = Vec::with_capacity(triangles.len() * 3);
    for &[a, b, c] in triangles {
        if [a, b, c].iter().any(|&i| i as usize >= vertex_count) {
            continue;
        }
        for (from, to) in [(a, b), (b, c), (c, a)] {
            if from != to {
                half_edges.push((from.min(to), from.max(to), from < to));
            }
        }
    }
    half_edges.sort_unstable();

    let mut topo = Topology::default();
    let mut boundary: Vec<(u32, u32)> = Vec::new();
    let mut i = 0;
    while i < half_edges.len() {
        let (lo, hi, _) = half_edges[i];
        let mut j = i;
        while j < half_edges.len() && half_edges[j].0 == lo && half_edges[j].1 == hi {
            j += 1;
        }
        match j - i {
            1 => {
                let forward = half_edges[i].2;
                boundary.push(if forward { (lo, hi) } else { (hi, lo) });
            }
            2 => {
                if half_edges[i].2 == half_edges[i + 1].2 {
                    topo.inconsistent_edges += 1;
                }
            }
            _ => topo.non_manifold_edges += 1,
        }
        i = j;
    }
    topo.boundary_loops = chain_boundary(boundary, vertex_count);
    topo
}

/// Links directed boundary edges into loops, following each edge by an unused one leaving its end.
fn chain_boundary(mut edges: Vec<(u32, u32)>, vertex_count: usize) -> Vec<Vec<u32>> {
    edges.sort_unstable();
    // Outgoing boundary edges per vertex as a CSR list over the sorted edges.
    let mut start = vec![0usize; vertex_count + 1];
    for &(from, _) in &edges {
        start[from as usize + 1] += 1;
    }
    for v in 0..vertex_count {
        start[v + 1] += start[v];
    }
    let mut next_unused = start.clone();
    let mut used = vec![false; edges.len()];
    let mut take = |v: u32, used: &mut [bool]| -> Option<u32> {
        let v = v as usize;
        while next_unused[v] < start[v + 1] {
            let e = next_unused[v];
            next_unused[v] += 1;
            if !used[e] {
                used[e] = true;
                return Some(edges[e].1);
            }
        }
        None
    };

    let mut loops = Vec::new();
    for e in 0..edges.len() {
        if used[e] {
            continue;
        }
        let (first, _) = edges[e];
        let mut chain = vec![first];
        let mut current = first;
        while let Some(next) = take(current, &mut used) {
            if next == first {
                break;
            }
            chain.push(next);
            current = next;
        }
        loops.push(chain);
    }
    loops
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 3×3-vertex grid of 8 triangles in the z = 0 plane, counter-clockwise seen from +z.
    fn grid() -> (Vec<Vec3>, Vec<[u32; 3]>) {
        let mut positions = Vec::new();
        for y in 0..3 {
            for x in 0..3 {
                positions.push(Vec3::new(x as f32, y as f32, 0.0));
            }
        }
        let mut triangles = Vec::new();
        for y in 0..2u32 {
            for x in 0..2u32 {
                let i = y * 3 + x;
                triangles.push([i, i + 1, i + 4]);
                triangles.push([i, i + 4, i + 3]);
            }
        }
        (positions, triangles)
    }

    #[test]
    fn quality_is_one_for_equilateral_and_falls_to_zero_for_slivers() {
        let h = 3f32.sqrt() / 2.0;
        let equilateral = triangle_quality(Vec3::ZERO, Vec3::X, Vec3::new(0.5, h, 0.0));
        assert!((equilateral - 1.0).abs() < 1e-6, "{equilateral}");
        let right = triangle_quality(Vec3::ZERO, Vec3::X, Vec3::Y);
        assert!((right - 0.866).abs() < 1e-3, "{right}");
        let sliver = triangle_quality(Vec3::ZERO, Vec3::X, Vec3::new(0.5, 0.01, 0.0));
        assert!(sliver < 0.03, "{sliver}");
        assert_eq!(triangle_quality(Vec3::ONE, Vec3::ONE, Vec3::ONE), 0.0);
        let (positions, triangles) = grid();
        assert!((min_triangle_quality(&triangles, &positions) - right).abs() < 1e-6);
    }

    #[test]
    fn angles_of_a_right_isosceles_triangle() {
        let got = triangle_angles_deg(Vec3::ZERO, Vec3::X, Vec3::Y);
        let want = [90.0, 45.0, 45.0];
        for i in 0..3 {
            assert!((got[i] - want[i]).abs() < 1e-4, "{got:?}");
        }
        let flat = triangle_angles_deg(Vec3::ZERO, Vec3::X, Vec3::X * 2.0);
        assert!(
            (flat[1] - 180.0).abs() < 1e-4 && flat[0].abs() < 1e-4,
            "{flat:?}"
        );
    }

    #[test]
    fn pulling_one_vertex_across_its_neighbours_flips_its_triangles() {
        let (before, triangles) = grid();
        assert_eq!(flipped_triangles(&triangles, &before, &before), 0);
        // Pull vertex 0 across the diagonal 1–3: the two triangles using it turn over.
        let mut after = before.clone();
        after[0] = Vec3::new(1.5, 1.5, 0.0);
        assert_eq!(flipped_triangles(&triangles, &before, &after), 2);
        // A half turn about z moves every vertex but keeps every normal on +z.
        let rotated: Vec<Vec3> = before.iter().map(|p| Vec3::new(-p.x, -p.y, p.z)).collect();
        assert_eq!(flipped_triangles(&triangles, &before, &rotated), 0);
    }

    #[test]
    fn a_grid_has_one_boundary_loop_in_triangle_order() {
        let (_, triangles) = grid();
        let topo = topology(&triangles, 9);
        assert_eq!(topo.non_manifold_edges, 0);
        assert_eq!(topo.inconsistent_edges, 0);
        assert_eq!(topo.boundary_loops, vec![vec![0, 1, 2, 5, 8, 7, 6, 3]]);
    }

    #[test]
    fn a_closed_tetrahedron_has_no_boundary_and_consistent_orientation() {
        let tetra = [[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]];
        assert_eq!(topology(&tetra, 4), Topology::default());
        // Removing a face opens one three-vertex loop, in the order the remaining faces run along it.
        let topo = topology(&tetra[1..], 4);
        assert_eq!(topo.boundary_loops, vec![vec![0, 1, 2]]);
    }

    #[test]
    fn a_reversed_triangle_and_a_fin_are_reported() {
        let (_, mut triangles) = grid();
        triangles[0] = [0, 4, 1];
        let topo = topology(&triangles, 9);
        // Triangle 0 now runs along edge 0–4 like triangle 1 and along 1–4 like triangle 3.
        assert_eq!(topo.inconsistent_edges, 2);

        let (_, mut triangles) = grid();
        triangles.push([0, 4, 9]);
        let topo = topology(&triangles, 10);
        assert_eq!(topo.non_manifold_edges, 1);
    }

    #[test]
    fn out_of_range_triangles_are_ignored_not_a_panic() {
        let topo = topology(&[[0, 1, 7]], 3);
        assert_eq!(topo, Topology::default());
        assert_eq!(flipped_triangles(&[[0, 1, 7]], &[Vec3::ZERO; 3], &[]), 0);
    }
}
