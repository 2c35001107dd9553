//! Midpoint subdivision: each triangle split into four at its edge midpoints. The surface does not move
//! (every new vertex lies on an old edge), so a denser mesh for fitting or simulation keeps the shape.

use std::collections::HashMap;

use glam::{Vec2, Vec3};

use super::TriMesh;

/// Splits every triangle 1→4 at its edge midpoints. Neighbouring triangles share the midpoint of their
/// common edge, so the result has no cracks. The original vertices keep their indices; midpoints follow
/// in order of first use.
///
/// Attributes carry over: UVs and colours are interpolated, normals are interpolated and renormalised.
/// `source_vertex` is extended so that it still groups vertices that are one point of the surface:
/// midpoints of edges whose ends share sources (the two sides of a UV seam) get the same new source
/// index, numbered after the largest old one. Triangles with an index out of range are dropped; an
/// attribute whose length does not match the positions is dropped too.
pub fn subdivide_midpoint(mesh: &TriMesh) -> TriMesh {
    let n = mesh.positions.len();
    let mut uvs: Option<Vec<Vec2>> = matching(&mesh.uvs, n);
    let mut normals: Option<Vec<Vec3>> = matching(&mesh.normals, n);
    let mut colors: Option<Vec<Vec3>> = matching(&mesh.colors, n);
    let mut source: Option<Vec<u32>> = matching(&mesh.source_vertex, n);
    let mut next_source = source
        .as_ref()
        .and_then(|s| s.iter().max())
        .map_or(0, |m| m + 1);
    let mut source_midpoints: HashMap<(u32, u32), u32> = HashMap::new();

    let mut positions = mesh.positions.clone();
    let mut triangles = Vec::with_capacity(mesh.triangles.len() * 4);
    let mut midpoints: HashMap<(u32, u32), u32> = HashMap::with_capacity(mesh.triangles.len() * 2);

    for &[a, b, c] in &mesh.triangles {
        if [a, b, c].iter().any(|&i| i as usize >= n) {
            continue;
        }
        let mut midpoint = |i: u32, j: u32| -> u32 {
            let key = (i.min(j), i.max(j));
            *midpoints.entry(key).or_insert_with(|| {
                let (i, j) = (i as usize, j as usize);
                positions.push((positions[i] + positions[j]) * 0.5);
                if let Some(uvs) = uvs.as_mut() {
                    uvs.push((uvs[i] + uvs[j]) * 0.5);
                }
                if let Some(normals) = normals.as_mut() {
                    normals.push((normals[i] + normals[j]).normalize_or_zero());
                }
                if let Some(colors) = colors.as_mut() {
                    colors.push((colors[i] + colors[j]) * 0.5);
                }
                if let Some(source) = source.as_mut() {
                    let (si, sj) = (source[i], source[j]);
                    let id = *source_midpoints
                        .entry((si.min(sj), si.max(sj)))
                        .or_insert_with(|| {
                            next_source += 1;
                            next_source - 1
                        });
                    source.push(id);
                }
                (positions.len() - 1) as u32
            })
        };
        let ab = midpoint(a, b);
        let bc = midpoint(b, c);
        let ca = midpoint(c, a);
        // Corner triangles first, then the middle one; all keep the parent's orientation.
        triangles.push([a, ab, ca]);
        triangles.push([ab, b, bc]);
        triangles.push([ca, bc, c]);
        triangles.push([ab, bc, ca]);
    }

    TriMesh {
        positions,
        triangles,
        uvs,
        normals,
        colors,
        source_vertex: source,
    }
}

/// A copy of the attribute when it has one entry per vertex.
fn matching<T: Clone>(attribute: &Option<Vec<T>>, vertex_count: usize) -> Option<Vec<T>> {
    attribute
        .as_ref()
        .filter(|a| a.len() == vertex_count)
        .cloned()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quad() -> TriMesh {
        let mut m = TriMesh::new(
            vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y],
            vec![[0, 1, 2], [0, 2, 3]],
        );
        m.uvs = Some(vec![Vec2::ZERO, Vec2::X, Vec2::ONE, Vec2::Y]);
        m.colors = Some(vec![Vec3::ZERO, Vec3::X, Vec3::ONE, Vec3::Y]);
        m
    }

    #[test]
    fn a_quad_gets_shared_midpoints_and_keeps_its_area_and_orientation() {
        let m = quad();
        let s = subdivide_midpoint(&m);
        // 4 corners + 5 edge midpoints (the diagonal is shared), 8 triangles.
        assert_eq!(s.vertex_count(), 9);
        assert_eq!(s.triangle_count(), 8);
        assert!(s.validate().is_ok());
        let area = |m: &TriMesh| -> f32 {
            (0..m.triangle_count())
                .map(|t| m.triangle_normal_scaled(t).z * 0.5)
                .sum()
        };
        // Every triangle still faces +z (positive signed area), and the total area is unchanged.
        assert!((0..s.triangle_count()).all(|t| s.triangle_normal_scaled(t).z > 0.0));
        assert!((area(&s) - area(&m)).abs() < 1e-6);
        // The diagonal's midpoint is at the quad's centre, with the mean UV and colour of its ends.
        let centre = s
            .positions
            .iter()
            .position(|p| (*p - Vec3::new(0.5, 0.5, 0.0)).length() < 1e-6)
            .unwrap();
        assert_eq!(s.uvs.as_ref().unwrap()[centre], Vec2::splat(0.5));
        assert_eq!(s.colors.as_ref().unwrap()[centre], Vec3::splat(0.5));
    }

    #[test]
    fn a_uv_seam_keeps_one_source_per_surface_point() {
        // Two triangles that share edge 1–2 in space but not in UV: vertices 3 and 4 duplicate 1 and 2.
        let mut m = TriMesh::new(
            vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::X, Vec3::Y, Vec3::ONE],
            vec![[0, 1, 2], [3, 5, 4]],
        );
        m.source_vertex = Some(vec![0, 1, 2, 1, 2, 3]);
        let s = subdivide_midpoint(&m);
        let source = s.source_vertex.as_ref().unwrap();
        let seam: Vec<usize> = (0..s.vertex_count())
            .filter(|&v| (s.positions[v] - Vec3::new(0.5, 0.5, 0.0)).length() < 1e-6)
            .collect();
        assert_eq!(seam.len(), 2, "each side has its own seam midpoint");
        assert_eq!(source[seam[0]], source[seam[1]]);
        assert!(source[seam[0]] > 3);
    }

    #[test]
    fn bad_indices_and_attribute_lengths_are_dropped_not_a_panic() {
        let mut m = quad();
        m.triangles.push([0, 1, 99]);
        m.normals = Some(vec![Vec3::Z]);
        let s = subdivide_midpoint(&m);
        assert_eq!(s.triangle_count(), 8);
        assert!(s.normals.is_none());
        assert!(s.validate().is_ok());
    }
}
