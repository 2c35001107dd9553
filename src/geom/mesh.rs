//! `TriMesh`: the one triangle-mesh type of facefit, with validation and per-vertex normals.

use glam::{Vec2, Vec3};

/// An indexed triangle mesh. Optional attributes, when present, have one entry per position.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriMesh {
    /// Vertex positions in the mesh's own units.
    pub positions: Vec<Vec3>,
    /// Triangles as 0-based indices into `positions`, counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
    /// Texture coordinates (OBJ convention, v up), one per vertex.
    pub uvs: Option<Vec<Vec2>>,
    /// Unit normals, one per vertex.
    pub normals: Option<Vec<Vec3>>,
    /// Linear RGB colours in [0, 1], one per vertex (PLY colours, eye iris/pupil).
    pub colors: Option<Vec<Vec3>>,
    /// For meshes whose loader split positions at UV seams: the index of the original file vertex each
    /// vertex came from. `None` when vertices map one to one onto the file's.
    pub source_vertex: Option<Vec<u32>>,
}

/// What `TriMesh::validate` found wrong, or worth reporting.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MeshError {
    /// A triangle refers to a vertex that does not exist.
    #[error(
        "triangle {triangle} refers to vertex {index}, but the mesh has {vertex_count} vertices"
    )]
    IndexOutOfRange {
        /// The offending triangle.
        triangle: usize,
        /// The index it holds.
        index: u32,
        /// How many vertices there are.
        vertex_count: usize,
    },
    /// A coordinate is NaN or infinite.
    #[error("vertex {vertex} has a non-finite coordinate {value:?}")]
    NonFinite {
        /// The offending vertex.
        vertex: usize,
        /// Its position.
        value: [f32; 3],
    },
    /// An attribute array has the wrong length.
    #[error("{attribute} has {len} entries but the mesh has {vertex_count} vertices")]
    AttributeLength {
        /// `uvs`, `normals`, `colors` or `source_vertex`.
        attribute: &'static str,
        /// Its length.
        len: usize,
        /// How many vertices there are.
        vertex_count: usize,
    },
    /// The mesh has no triangles.
    #[error("the mesh has no triangles")]
    Empty,
}

/// Facts `TriMesh::validate` reports about a valid mesh.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct MeshStats {
    /// Triangles with (near) zero area or a repeated index. They are kept; queries skip them.
    pub degenerate_triangles: usize,
    /// Vertices no triangle uses.
    pub unused_vertices: usize,
}

impl TriMesh {
    /// A mesh from positions and triangles, no attributes.
    pub fn new(positions: Vec<Vec3>, triangles: Vec<[u32; 3]>) -> Self {
        Self {
            positions,
            triangles,
            ..Default::default()
        }
    }

    /// Number of vertices.
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// The three corner positions of triangle `t`.
    #[inline]
    pub fn corners(&self, t: usize) -> [Vec3; 3] {
        let [a, b, c] = self.triangles[t];
        [
            self.positions[a as usize],
            self.positions[b as usize],
            self.positions[c as usize],
        ]
    }

    /// Checks indices, finiteness and attribute lengths; counts degenerate triangles.
    pub fn validate(&self) -> Result<MeshStats, MeshError> {
        let n = self.positions.len();
        if self.triangles.is_empty() {
            return Err(MeshError::Empty);
        }
        for (vertex, p) in self.positions.iter().enumerate() {
            if !p.is_finite() {
                return Err(MeshError::NonFinite {
                    vertex,
                    value: p.to_array(),
                });
            }
        }
        let lengths = [
            ("uvs", self.uvs.as_ref().map(Vec::len)),
            ("normals", self.normals.as_ref().map(Vec::len)),
            ("colors", self.colors.as_ref().map(Vec::len)),
            ("source_vertex", self.source_vertex.as_ref().map(Vec::len)),
        ];
        for (attribute, len) in lengths {
            if let Some(len) = len {
                if len != n {
                    return Err(MeshError::AttributeLength {
                        attribute,
                        len,
                        vertex_count: n,
                    });
                }
            }
        }
        let mut used = vec![false; n];
        let mut stats = MeshStats::default();
        let scale = self
            .bounds()
            .map(|(lo, hi)| (hi - lo).length())
            .unwrap_or(1.0);
        // |(b - a) × (c - a)| is twice an area: compare it with an area scaled to the mesh, so the
        // test means the same in millimetres and in metres.
        let area_eps = (scale * scale * 1e-12).powi(2);
        for (triangle, tri) in self.triangles.iter().enumerate() {
            for &index in tri {
                if index as usize >= n {
                    return Err(MeshError::IndexOutOfRange {
                        triangle,
                        index,
                        vertex_count: n,
                    });
                }
                used[index as usize] = true;
            }
            let [a, b, c] = self.corners(triangle);
            let repeated = tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2];
            if repeated || (b - a).cross(c - a).length_squared() <= area_eps {
                stats.degenerate_triangles += 1;
            }
        }
        stats.unused_vertices = used.iter().filter(|u| !**u).count();
        Ok(stats)
    }

    /// Axis-aligned bounds `(min, max)`, `None` when there are no vertices.
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        let first = *self.positions.first()?;
        Some(
            self.positions
                .iter()
                .fold((first, first), |(lo, hi), &p| (lo.min(p), hi.max(p))),
        )
    }

    /// Unnormalised normal of triangle `t` (length = twice its area).
    #[inline]
    pub fn triangle_normal_scaled(&self, t: usize) -> Vec3 {
        let [a, b, c] = self.corners(t);
        (b - a).cross(c - a)
    }

    /// Area-weighted vertex normals, unit length (zero for isolated vertices).
    pub fn compute_vertex_normals(&self) -> Vec<Vec3> {
        let mut normals = vec![Vec3::ZERO; self.positions.len()];
        for (t, tri) in self.triangles.iter().enumerate() {
            let n = self.triangle_normal_scaled(t);
            for &i in tri {
                normals[i as usize] += n;
            }
        }
        for n in &mut normals {
            *n = n.normalize_or_zero();
        }
        normals
    }

    /// Applies `f` to every position and recomputes normals if the mesh had them.
    pub fn map_positions(&mut self, f: impl Fn(Vec3) -> Vec3) {
        for p in &mut self.positions {
            *p = f(*p);
        }
        if self.normals.is_some() {
            self.normals = Some(self.compute_vertex_normals());
        }
    }

    /// Undirected edges, each once, as `(lo, hi)` vertex pairs, sorted.
    pub fn edges(&self) -> Vec<(u32, u32)> {
        let mut edges: Vec<(u32, u32)> = self
            .triangles
            .iter()
            .flat_map(|&[a, b, c]| [(a, b), (b, c), (c, a)])
            .map(|(a, b)| (a.min(b), a.max(b)))
            .collect();
        edges.sort_unstable();
        edges.dedup();
        edges
    }

    /// For each vertex, its neighbours along edges.
    pub fn vertex_neighbours(&self) -> Vec<Vec<u32>> {
        let mut adj = vec![Vec::new(); self.positions.len()];
        for (a, b) in self.edges() {
            adj[a as usize].push(b);
            adj[b as usize].push(a);
        }
        adj
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quad() -> TriMesh {
        TriMesh::new(
            vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y],
            vec![[0, 1, 2], [0, 2, 3]],
        )
    }

    #[test]
    fn validate_accepts_a_good_mesh_and_counts_degenerates() {
        let mut m = quad();
        assert_eq!(m.validate().unwrap().degenerate_triangles, 0);
        m.triangles.push([0, 0, 1]);
        assert_eq!(m.validate().unwrap().degenerate_triangles, 1);
    }

    #[test]
    fn validate_rejects_bad_indices_and_nan() {
        let mut m = quad();
        m.triangles.push([0, 1, 9]);
        assert!(matches!(
            m.validate(),
            Err(MeshError::IndexOutOfRange { index: 9, .. })
        ));
        let mut m = quad();
        m.positions[1].x = f32::NAN;
        assert!(matches!(
            m.validate(),
            Err(MeshError::NonFinite { vertex: 1, .. })
        ));
    }

    #[test]
    fn normals_of_a_ccw_quad_face_plus_z() {
        let n = quad().compute_vertex_normals();
        assert!(n.iter().all(|n| (n.z - 1.0).abs() < 1e-6));
        assert_eq!(quad().edges().len(), 5);
    }
}
