//! Point location in a triangulated 2D chart: a mesh's UV layout, or the cylindrical (u, v) chart of Eq. 17.
//! Given a point of the chart, which triangles contain it and with what barycentric weights.
//!
//! A uniform grid keyed by triangle bounding boxes: building is two linear passes and a query reads one
//! cell, which suits charts whose triangles have similar sizes (UV layouts and cylindrical projections of
//! scans do). Containment is decided in f64 from edge functions, so a point exactly on an edge or vertex
//! is reported by every triangle that shares it; a small tolerance (in chart units) also accepts points
//! that f32 rounding moved just off an edge.

use glam::{DVec2, Vec2};

/// A triangle of the chart that contains a query point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChartHit {
    /// Index of the triangle in the list the chart was built from.
    pub triangle: u32,
    /// Barycentric weights of the point in the triangle's corner order, each in [0, 1], summing to 1.
    /// For a point within the tolerance outside the triangle, the weights are those of the nearby point
    /// on its edge.
    pub bary: [f32; 3],
}

/// A triangle kept for queries, with what the containment test needs precomputed.
#[derive(Clone, Copy, Debug)]
struct ChartTri {
    /// The corners as given (f32, widened to f64 for each test, which loses nothing): half the memory of
    /// f64 corners, and a query reads several of these from random places.
    corners: [Vec2; 3],
    /// `1 / det` where `det = (b-a)×(c-a)`; its sign is the triangle's orientation.
    inv_det: f64,
    /// For each corner, `tolerance × |opposite edge|`: the edge function of a point `tolerance` outside
    /// that edge, signed to the triangle's orientation.
    slack: [f32; 3],
    triangle: u32,
}

/// Point-location structure over a triangulated 2D chart. Owns what it needs; build once per chart.
#[derive(Clone, Debug)]
pub struct Chart2d {
    tris: Vec<ChartTri>,
    origin: DVec2,
    inv_cell: DVec2,
    nx: usize,
    ny: usize,
    /// Cell `i` holds `cell_items[cell_start[i]..cell_start[i + 1]]` (indices into `tris`).
    cell_start: Vec<u32>,
    cell_items: Vec<u32>,
    tolerance: f64,
    triangle_count: usize,
}

/// How far outside a triangle (relative to the chart's extent) a point still counts as on its edge: a few
/// f32 ulps, enough for an edge midpoint rounded to f32.
const RELATIVE_TOLERANCE: f64 = 1e-6;

/// A triangle whose height is below this fraction of its longest edge is degenerate (collinear corners,
/// up to f32 rounding) and skipped.
const DEGENERATE_SHAPE: f64 = 1e-6;

impl Chart2d {
    /// Builds the chart over `triangles` (indices into `points`). Degenerate triangles (repeated or
    /// out-of-range index, non-finite corner, collinear corners) are skipped and never reported.
    pub fn build(points: &[Vec2], triangles: &[[u32; 3]]) -> Self {
        let mut corners_list = Vec::with_capacity(triangles.len());
        let mut lo = DVec2::splat(f64::INFINITY);
        let mut hi = DVec2::splat(f64::NEG_INFINITY);
        for (t, &tri) in triangles.iter().enumerate() {
            if let Some(corners) = usable_corners(points, tri) {
                for c in corners {
                    lo = lo.min(c);
                    hi = hi.max(c);
                }
                corners_list.push((corners, t as u32));
            }
        }
        let extent = if corners_list.is_empty() {
            0.0
        } else {
            (hi - lo).max_element()
        };
        let tolerance = extent * RELATIVE_TOLERANCE;

        let tris: Vec<ChartTri> = corners_list
            .iter()
            .map(|&(corners, triangle)| {
                let [a, b, c] = corners;
                let det = (b - a).perp_dot(c - a);
                let sign = det.signum();
                ChartTri {
                    corners: corners.map(|p| p.as_vec2()),
                    inv_det: 1.0 / det,
                    slack: [
                        (tolerance * (c - b).length() * sign) as f32,
                        (tolerance * (a - c).length() * sign) as f32,
                        (tolerance * (b - a).length() * sign) as f32,
                    ],
                    triangle,
                }
            })
            .collect();

        // About one cell per triangle, cells shaped like the chart's bounds.
        let size = (hi - lo).max(DVec2::splat(f64::MIN_POSITIVE));
        let n = tris.len().max(1) as f64;
        let nx = ((n * size.x / size.y).sqrt().ceil() as usize).clamp(1, 4096);
        let ny = ((n / nx as f64).ceil() as usize).clamp(1, 4096);
        let origin = if tris.is_empty() {
            DVec2::ZERO
        } else {
            lo - DVec2::splat(tolerance)
        };
        let span = size + DVec2::splat(2.0 * tolerance);
        let inv_cell = DVec2::new(nx as f64 / span.x, ny as f64 / span.y);

        let mut chart = Self {
            tris,
            origin,
            inv_cell,
            nx,
            ny,
            cell_start: vec![0; nx * ny + 1],
            cell_items: Vec::new(),
            tolerance,
            triangle_count: triangles.len(),
        };
        // Two passes over each triangle's cell range: count, then fill, so the cells are one flat array.
        let ranges: Vec<[usize; 4]> = chart.tris.iter().map(|t| chart.cell_range(t)).collect();
        for &[x0, x1, y0, y1] in &ranges {
            for y in y0..=y1 {
                for x in x0..=x1 {
                    chart.cell_start[y * nx + x + 1] += 1;
                }
            }
        }
        for i in 0..nx * ny {
            chart.cell_start[i + 1] += chart.cell_start[i];
        }
        let total = chart.cell_start[nx * ny] as usize;
        chart.cell_items = vec![0; total];
        let mut cursor: Vec<u32> = chart.cell_start[..nx * ny].to_vec();
        for (slot, &[x0, x1, y0, y1]) in ranges.iter().enumerate() {
            for y in y0..=y1 {
                for x in x0..=x1 {
                    let cell = y * nx + x;
                    chart.cell_items[cursor[cell] as usize] = slot as u32;
                    cursor[cell] += 1;
                }
            }
        }
        chart
    }

    /// Number of triangles the chart was built from (including skipped ones).
    pub fn triangle_count(&self) -> usize {
        self.triangle_count
    }

    /// How far outside a triangle, in chart units, a point still counts as on it.
    pub fn tolerance(&self) -> f64 {
        self.tolerance
    }

    /// Every triangle containing `p` (edges and vertices inclusive), in increasing triangle order.
    pub fn locate_all(&self, p: Vec2) -> Vec<ChartHit> {
        let mut hits = Vec::new();
        self.for_each_hit(p, |hit| hits.push(hit));
        hits
    }

    /// One triangle containing `p` (the lowest-numbered), or `None` when `p` is outside the chart.
    pub fn locate(&self, p: Vec2) -> Option<ChartHit> {
        let q = p.as_dvec2();
        self.cell_slots(q)?
            .iter()
            .find_map(|&slot| self.tris[slot as usize].contains(q))
    }

    /// Calls `f` for every triangle containing `p`, in increasing triangle order, without allocating.
    pub fn for_each_hit(&self, p: Vec2, mut f: impl FnMut(ChartHit)) {
        let q = p.as_dvec2();
        let Some(slots) = self.cell_slots(q) else {
            return;
        };
        for &slot in slots {
            if let Some(hit) = self.tris[slot as usize].contains(q) {
                f(hit);
            }
        }
    }

    /// The triangles listed in the cell of `q`; `None` outside the grid or for a non-finite point.
    #[inline]
    fn cell_slots(&self, q: DVec2) -> Option<&[u32]> {
        if self.tris.is_empty() || !q.is_finite() {
            return None;
        }
        let g = (q - self.origin) * self.inv_cell;
        if g.x < 0.0 || g.y < 0.0 || g.x > self.nx as f64 || g.y > self.ny as f64 {
            return None;
        }
        let x = (g.x as usize).min(self.nx - 1);
        let y = (g.y as usize).min(self.ny - 1);
        let cell = y * self.nx + x;
        let (start, end) = (self.cell_start[cell], self.cell_start[cell + 1]);
        Some(&self.cell_items[start as usize..end as usize])
    }

    /// Inclusive cell range `[x0, x1, y0, y1]` of a triangle's bounding box grown by the tolerance.
    fn cell_range(&self, t: &ChartTri) -> [usize; 4] {
        let [a, b, c] = t.corners.map(|p| p.as_dvec2());
        let lo = a.min(b).min(c) - DVec2::splat(self.tolerance);
        let hi = a.max(b).max(c) + DVec2::splat(self.tolerance);
        let cell = |v: f64, o: f64, inv: f64, n: usize| -> usize {
            (((v - o) * inv).max(0.0) as usize).min(n - 1)
        };
        [
            cell(lo.x, self.origin.x, self.inv_cell.x, self.nx),
            cell(hi.x, self.origin.x, self.inv_cell.x, self.nx),
            cell(lo.y, self.origin.y, self.inv_cell.y, self.ny),
            cell(hi.y, self.origin.y, self.inv_cell.y, self.ny),
        ]
    }
}

impl ChartTri {
    /// The hit if `q` is inside or within `tolerance` of the triangle.
    #[inline]
    fn contains(&self, q: DVec2) -> Option<ChartHit> {
        let [a, b, c] = self.corners.map(|p| p.as_dvec2());
        let slack = self.slack.map(f64::from);
        // Edge functions: twice the signed area of the sub-triangle opposite each corner, so that
        // `e_i / det` is the barycentric weight of corner i.
        let e0 = (c - b).perp_dot(q - b);
        let e1 = (a - c).perp_dot(q - c);
        let e2 = (b - a).perp_dot(q - a);
        let positive = self.inv_det > 0.0;
        let outside = |e: f64, slack: f64| {
            if positive {
                e < -slack
            } else {
                e > -slack
            }
        };
        if outside(e0, slack[0]) || outside(e1, slack[1]) || outside(e2, slack[2]) {
            return None;
        }
        let w = [
            (e0 * self.inv_det).max(0.0),
            (e1 * self.inv_det).max(0.0),
            (e2 * self.inv_det).max(0.0),
        ];
        let sum = w[0] + w[1] + w[2];
        let bary = if sum > 0.0 {
            [
                (w[0] / sum) as f32,
                (w[1] / sum) as f32,
                (w[2] / sum) as f32,
            ]
        } else {
            [1.0 / 3.0; 3]
        };
        Some(ChartHit {
            triangle: self.triangle,
            bary,
        })
    }
}

/// The corners of a triangle the chart can use, or `None` for one to skip.
fn usable_corners(points: &[Vec2], tri: [u32; 3]) -> Option<[DVec2; 3]> {
    let [i, j, k] = tri;
    if i == j || j == k || i == k {
        return None;
    }
    let a = points.get(i as usize)?.as_dvec2();
    let b = points.get(j as usize)?.as_dvec2();
    let c = points.get(k as usize)?.as_dvec2();
    if !(a.is_finite() && b.is_finite() && c.is_finite()) {
        return None;
    }
    let det = (b - a).perp_dot(c - a).abs();
    let longest2 = (b - a)
        .length_squared()
        .max((c - b).length_squared())
        .max((a - c).length_squared());
    // det = longest edge × height, so this compares height / longest edge with DEGENERATE_SHAPE.
    if det == 0.0 || det <= DEGENERATE_SHAPE * longest2 {
        return None;
    }
    Some([a, b, c])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::bary::interpolate2;

    /// A 4×4-vertex grid over [0, 3]², two counter-clockwise triangles per cell, plus one
    /// clockwise triangle far to the right and one collinear triangle.
    fn chart() -> (Vec<Vec2>, Vec<[u32; 3]>) {
        let mut points = Vec::new();
        for y in 0..4 {
            for x in 0..4 {
                points.push(Vec2::new(x as f32, y as f32));
            }
        }
        let mut triangles = Vec::new();
        for y in 0..3u32 {
            for x in 0..3u32 {
                let i = y * 4 + x;
                triangles.push([i, i + 1, i + 5]);
                triangles.push([i, i + 5, i + 4]);
            }
        }
        let base = points.len() as u32;
        points.extend([
            Vec2::new(10.0, 0.0),
            Vec2::new(10.0, 1.0),
            Vec2::new(11.0, 0.0),
        ]);
        triangles.push([base, base + 1, base + 2]);
        points.extend([
            Vec2::new(0.0, 5.0),
            Vec2::new(1.0, 5.0),
            Vec2::new(2.0, 5.0),
        ]);
        triangles.push([base + 3, base + 4, base + 5]);
        (points, triangles)
    }

    #[test]
    fn an_interior_point_is_in_one_triangle_with_reproducing_weights() {
        let (points, triangles) = chart();
        let chart = Chart2d::build(&points, &triangles);
        let p = Vec2::new(1.7, 1.2);
        let hits = chart.locate_all(p);
        assert_eq!(hits.len(), 1);
        let [a, b, c] = triangles[hits[0].triangle as usize].map(|i| points[i as usize]);
        assert!((interpolate2(hits[0].bary, a, b, c) - p).length() < 1e-6);
        assert_eq!(chart.locate(p), Some(hits[0]));
    }

    #[test]
    fn points_on_edges_and_vertices_are_in_every_triangle_sharing_them() {
        let (points, triangles) = chart();
        let chart = Chart2d::build(&points, &triangles);
        // An interior grid vertex touches six triangles of this diagonal pattern.
        assert_eq!(chart.locate_all(Vec2::new(1.0, 1.0)).len(), 6);
        // The midpoint of a diagonal, and of a horizontal edge.
        assert_eq!(chart.locate_all(Vec2::new(1.5, 1.5)).len(), 2);
        assert_eq!(chart.locate_all(Vec2::new(2.5, 2.0)).len(), 2);
        // A corner of the chart, and a point on its outer edge.
        assert_eq!(chart.locate_all(Vec2::new(0.0, 0.0)).len(), 2);
        assert_eq!(chart.locate_all(Vec2::new(3.0, 1.3)).len(), 1);
        // Just outside by much more than the tolerance.
        assert!(chart.locate_all(Vec2::new(3.001, 1.3)).is_empty());
    }

    #[test]
    fn clockwise_triangles_work_and_degenerate_ones_are_skipped() {
        let (points, triangles) = chart();
        let chart = Chart2d::build(&points, &triangles);
        assert_eq!(chart.triangle_count(), triangles.len());
        let hit = chart.locate(Vec2::new(10.2, 0.3)).unwrap();
        assert_eq!(hit.triangle, 18);
        assert!(chart.locate(Vec2::new(1.0, 5.0)).is_none());
        assert!(chart.locate(Vec2::new(f32::NAN, 0.0)).is_none());
        let mut count = 0;
        chart.for_each_hit(Vec2::new(0.5, 0.2), |_| count += 1);
        assert_eq!(count, 1);
    }

    #[test]
    fn an_empty_or_all_degenerate_chart_locates_nothing() {
        let empty = Chart2d::build(&[], &[]);
        assert!(empty.locate_all(Vec2::ZERO).is_empty());
        let bad = Chart2d::build(&[Vec2::ZERO, Vec2::X], &[[0, 1, 5], [0, 0, 1]]);
        assert!(bad.locate(Vec2::new(0.5, 0.0)).is_none());
    }
}
