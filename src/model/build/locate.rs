//! Placing chart points on the built meshes: on the skin as `SurfacePoint`s (landmarks, evaluation
//! points, insertions), and on the skull or mandible as exact surface positions (attachments).

use glam::{Vec2, Vec3};

use crate::geom::bary::interpolate3;
use crate::geom::chart2d::Chart2d;
use crate::geom::{SurfacePoint, TriMesh};

/// Point location in the skin's chart.
pub struct SkinLocator {
    chart: Chart2d,
    points: Vec<Vec2>,
    triangles: Vec<[u32; 3]>,
}

impl SkinLocator {
    /// Over the skin's triangles with each vertex at its chart point.
    pub fn new(skin_chart: &[Vec2], triangles: &[[u32; 3]]) -> Self {
        Self {
            chart: Chart2d::build(skin_chart, triangles),
            points: skin_chart.to_vec(),
            triangles: triangles.to_vec(),
        }
    }

    /// The skin point at chart point `c`; a point in a hole (eye opening, mouth slit) or outside goes to
    /// the nearest vertex's best triangle.
    pub fn locate(&self, c: Vec2) -> SurfacePoint {
        if let Some(hit) = self.chart.locate(c) {
            return SurfacePoint {
                triangle: hit.triangle,
                bary: hit.bary,
            };
        }
        nearest_in_chart(&self.points, &self.triangles, c)
    }
}

/// The triangle corner nearest to `c` in the chart, as a surface point on one of its triangles.
fn nearest_in_chart(points: &[Vec2], triangles: &[[u32; 3]], c: Vec2) -> SurfacePoint {
    let mut best = (f32::INFINITY, 0u32, [1.0, 0.0, 0.0]);
    for (t, tri) in triangles.iter().enumerate() {
        for (k, &v) in tri.iter().enumerate() {
            let d = points[v as usize].distance_squared(c);
            if d < best.0 {
                let mut bary = [0.0; 3];
                bary[k] = 1.0;
                best = (d, t as u32, bary);
            }
        }
    }
    SurfacePoint {
        triangle: best.1,
        bary: best.2,
    }
}

/// The point of `mesh` at chart point `c` (each vertex at `chart[i]`) and the mesh's outward unit
/// normal there: exactly on a triangle, so it lies on the surface to rounding.
pub fn locate_on_mesh(mesh: &TriMesh, chart: &[Vec2], c: Vec2) -> (Vec3, Vec3) {
    let located = Chart2d::build(chart, &mesh.triangles)
        .locate(c)
        .map(|hit| SurfacePoint {
            triangle: hit.triangle,
            bary: hit.bary,
        })
        .unwrap_or_else(|| nearest_in_chart(chart, &mesh.triangles, c));
    let [a, b, d] = mesh.corners(located.triangle as usize);
    let normal = (b - a).cross(d - a).normalize_or_zero();
    (interpolate3(located.bary, a, b, d), normal)
}
