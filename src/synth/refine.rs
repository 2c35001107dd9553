//! Conforming refinement of a chart triangulation where the chart is stretched: the face family's chart
//! is not isometric (under the nose and the chin a chart millimetre spans several on the surface), so a
//! uniform chart grid leaves long triangles there, whose chords cut through the true surface. Edges
//! longer than a limit on the surface (or curving away from their chord) are split at their chart midpoint (red–green refinement: a
//! triangle with one, two or three split edges becomes two, three or four), pass after pass, until none
//! is left; the split points are evaluated on the surface, so every vertex stays exact.

use std::collections::{HashMap, HashSet};

use glam::{Vec2, Vec3};
use rayon::prelude::*;

/// At most this many passes (each halves the longest edges).
const MAX_PASSES: usize = 6;

/// A triangulation of a chart together with its surface positions.
#[derive(Clone, Debug, PartialEq)]
pub struct ChartMesh {
    /// Chart coordinate of each vertex.
    pub chart: Vec<Vec2>,
    /// Surface position of each vertex.
    pub positions: Vec<Vec3>,
    /// Triangles; the winding of each is kept by refinement.
    pub triangles: Vec<[u32; 3]>,
}

/// Splits every edge longer than `max_edge` (surface units), and every edge longer than `min_edge` whose
/// chord strays more than `max_chord_error` from the surface, until none is left (or `MAX_PASSES` passes
/// are done). New vertices are appended in a deterministic order.
///
/// The chord's error is estimated from the angle θ between the vertex normals at its ends: an arc of
/// length L turning by θ lies L·θ/8 from its chord (the sagitta L²/8R with R = L/θ).
pub fn refine_long_edges(
    mesh: &mut ChartMesh,
    max_edge: f32,
    min_edge: f32,
    max_chord_error: f32,
    point: &(impl Fn(Vec2) -> Vec3 + Sync),
) {
    let key = |a: u32, b: u32| (a.min(b), a.max(b));
    for _ in 0..MAX_PASSES {
        let normals = crate::geom::TriMesh::new(mesh.positions.clone(), mesh.triangles.clone())
            .compute_vertex_normals();
        let length =
            |a: u32, b: u32| mesh.positions[a as usize].distance(mesh.positions[b as usize]);
        let mut marked: HashSet<(u32, u32)> = HashSet::new();
        for tri in &mesh.triangles {
            for k in 0..3 {
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                let turn = normals[a as usize]
                    .dot(normals[b as usize])
                    .clamp(-1.0, 1.0)
                    .acos();
                let l = length(a, b);
                if l > max_edge || (l > min_edge && l * turn / 8.0 > max_chord_error) {
                    marked.insert(key(a, b));
                }
            }
        }
        if marked.is_empty() {
            return;
        }
        // Closure: a triangle that is split at all is split through its longest edge (longest-edge
        // bisection, Rivara 1984), so repeated refinement along a crease never makes slivers.
        loop {
            let mut changed = false;
            for tri in &mesh.triangles {
                let edges = [(tri[0], tri[1]), (tri[1], tri[2]), (tri[2], tri[0])];
                if !edges.iter().any(|&(a, b)| marked.contains(&key(a, b))) {
                    continue;
                }
                let (a, b) = longest_edge(*tri, &length);
                changed |= marked.insert(key(a, b));
            }
            if !changed {
                break;
            }
        }
        // Midpoints numbered in triangle order, so the result does not depend on hashing.
        let first_new = mesh.chart.len() as u32;
        let mut midpoint: HashMap<(u32, u32), u32> = HashMap::with_capacity(marked.len());
        let mut new_chart = Vec::with_capacity(marked.len());
        for tri in &mesh.triangles {
            for k in 0..3 {
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                if marked.contains(&key(a, b)) && !midpoint.contains_key(&key(a, b)) {
                    midpoint.insert(key(a, b), first_new + new_chart.len() as u32);
                    new_chart.push((mesh.chart[a as usize] + mesh.chart[b as usize]) * 0.5);
                }
            }
        }
        let new_positions: Vec<Vec3> = new_chart.par_iter().map(|&c| point(c)).collect();
        mesh.chart.extend(new_chart);
        mesh.positions.extend(new_positions);
        let positions = &mesh.positions;
        let mid = |a: u32, b: u32| midpoint.get(&key(a, b)).copied();
        let mut out = Vec::with_capacity(mesh.triangles.len() * 2);
        for &tri in &mesh.triangles {
            split(tri, &mid, positions, &mut out);
        }
        mesh.triangles = out;
    }
}

/// The longest edge of a triangle, as it appears in the triangle's winding.
fn longest_edge(tri: [u32; 3], length: &impl Fn(u32, u32) -> f32) -> (u32, u32) {
    let edges = [(tri[0], tri[1]), (tri[1], tri[2]), (tri[2], tri[0])];
    let mut best = edges[0];
    for &e in &edges[1..] {
        if length(e.0, e.1) > length(best.0, best.1) {
            best = e;
        }
    }
    best
}

/// The red–green pattern for one triangle, given which of its edges have a midpoint.
fn split(
    tri: [u32; 3],
    mid: &impl Fn(u32, u32) -> Option<u32>,
    positions: &[Vec3],
    out: &mut Vec<[u32; 3]>,
) {
    let m = [
        mid(tri[0], tri[1]),
        mid(tri[1], tri[2]),
        mid(tri[2], tri[0]),
    ];
    let count = m.iter().filter(|m| m.is_some()).count();
    // Rotate so the split edges come first: edge 0 is (a, b), edge 1 is (b, c), edge 2 is (c, a).
    let rotation = match count {
        1 => m.iter().position(Option::is_some).unwrap_or(0),
        2 => m
            .iter()
            .position(Option::is_none)
            .map_or(0, |k| (k + 1) % 3),
        _ => 0,
    };
    let [a, b, c] = [
        tri[rotation],
        tri[(rotation + 1) % 3],
        tri[(rotation + 2) % 3],
    ];
    let [m0, m1, m2] = [m[rotation], m[(rotation + 1) % 3], m[(rotation + 2) % 3]];
    match (m0, m1, m2) {
        (None, None, None) => out.push([a, b, c]),
        (Some(ab), None, None) => {
            out.push([a, ab, c]);
            out.push([ab, b, c]);
        }
        (Some(ab), Some(bc), None) => {
            out.push([ab, b, bc]);
            // The quad a, ab, bc, c: cut from the longer split edge's midpoint to the opposite corner,
            // which is the longest-edge bisection followed by the other split.
            let p = |v: u32| positions[v as usize];
            if p(b).distance_squared(p(c)) >= p(a).distance_squared(p(b)) {
                out.push([a, ab, bc]);
                out.push([a, bc, c]);
            } else {
                out.push([a, ab, c]);
                out.push([ab, bc, c]);
            }
        }
        (Some(ab), Some(bc), Some(ca)) => {
            out.push([a, ab, ca]);
            out.push([ab, b, bc]);
            out.push([ca, bc, c]);
            out.push([ab, bc, ca]);
        }
        // The rotation above puts split edges first, so no other pattern occurs; keep the triangle.
        _ => out.push([a, b, c]),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A chart stretched 8× along y near y = 0.5: a uniform grid's edges are long there.
    fn stretched(c: Vec2) -> Vec3 {
        let y = c.y + 7.0 * 0.05 * ((c.y - 0.5) / 0.05).tanh();
        Vec3::new(c.x, y, 0.0)
    }

    #[test]
    fn long_edges_are_split_conformingly_and_windings_kept() {
        let n = 10u32;
        let mut chart = Vec::new();
        for j in 0..=n {
            for i in 0..=n {
                chart.push(Vec2::new(i as f32, j as f32) / n as f32);
            }
        }
        let mut triangles = Vec::new();
        for j in 0..n {
            for i in 0..n {
                let a = j * (n + 1) + i;
                triangles.push([a, a + 1, a + n + 2]);
                triangles.push([a, a + n + 2, a + n + 1]);
            }
        }
        let positions = chart.iter().map(|&c| stretched(c)).collect();
        let mut mesh = ChartMesh {
            chart,
            positions,
            triangles,
        };
        refine_long_edges(&mut mesh, 0.15, 0.0, f32::INFINITY, &stretched);
        let area = |t: &[u32; 3]| {
            let [a, b, c] = t.map(|v| mesh.chart[v as usize]);
            (b - a).perp_dot(c - a)
        };
        assert!(
            mesh.triangles.iter().all(|t| area(t) > 0.0),
            "windings kept"
        );
        let total: f32 = mesh.triangles.iter().map(area).sum::<f32>() * 0.5;
        assert!(
            (total - 1.0).abs() < 1e-4,
            "the chart is still tiled: {total}"
        );
        // Conforming: every interior edge is shared by exactly two triangles.
        let mut uses: HashMap<(u32, u32), u32> = HashMap::new();
        for t in &mesh.triangles {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                *uses.entry((a.min(b), a.max(b))).or_default() += 1;
            }
        }
        let boundary = uses.values().filter(|&&u| u == 1).count();
        assert!(uses.values().all(|&u| u <= 2));
        let boundary_length: f32 = uses
            .iter()
            .filter(|(_, &u)| u == 1)
            .map(|(&(a, b), _)| mesh.chart[a as usize].distance(mesh.chart[b as usize]))
            .sum();
        assert!(
            (boundary_length - 4.0).abs() < 1e-4,
            "no cracks: {boundary} edges"
        );
        let longest = mesh
            .triangles
            .iter()
            .flat_map(|t| (0..3).map(move |k| (t[k], t[(k + 1) % 3])))
            .map(|(a, b)| mesh.positions[a as usize].distance(mesh.positions[b as usize]))
            .fold(0.0f32, f32::max);
        assert!(longest <= 0.15, "{longest}");
        assert!(mesh
            .positions
            .iter()
            .zip(&mesh.chart)
            .all(|(p, &c)| *p == stretched(c)));
    }
}
