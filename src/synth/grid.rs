//! Sampling a 2D chart into a dense, irregular triangulation: a jittered grid whose cells are split
//! along their Delaunay diagonal, so the scan's topology has nothing in common with the generic's
//! concentric rings (a fit cannot succeed by matching vertex order or edge directions).

use glam::{Vec2, Vec3};

use super::rng::hash_unit;

/// Largest jitter of a grid vertex, as a fraction of the cell size. Below 0.25 every cell stays convex,
/// so one of its two diagonals always gives two positively oriented triangles.
const JITTER: f32 = 0.22;

/// A triangulated chart: vertex chart coordinates and triangles, in grid order.
#[derive(Clone, Debug, PartialEq)]
pub struct ChartGrid {
    /// Chart coordinate of each vertex, row by row (x fastest).
    pub chart: Vec<Vec2>,
    /// Triangles, counter-clockwise in the chart unless the grid was built with `flip`.
    pub triangles: Vec<[u32; 3]>,
    /// Vertices per row.
    pub columns: usize,
    /// Rows.
    pub rows: usize,
}

/// Millimetres per chart unit along x and y, averaged over the chart: how anisotropic the chart is, so a
/// grid can be chosen whose triangles are about equilateral on the surface.
pub fn chart_metric(lo: Vec2, hi: Vec2, point: &(impl Fn(Vec2) -> Vec3 + ?Sized)) -> Vec2 {
    const N: usize = 12;
    let size = hi - lo;
    let eps = size * 1e-3;
    let (mut sx, mut sy) = (0.0f32, 0.0f32);
    for j in 0..N {
        for i in 0..N {
            let c = lo + size * Vec2::new((i as f32 + 0.5) / N as f32, (j as f32 + 0.5) / N as f32);
            let p = point(c);
            sx += (point(c + Vec2::new(eps.x, 0.0)) - p).length() / eps.x;
            sy += (point(c + Vec2::new(0.0, eps.y)) - p).length() / eps.y;
        }
    }
    let n = (N * N) as f32;
    let metric = Vec2::new(sx / n, sy / n);
    if metric.is_finite() && metric.x > 0.0 && metric.y > 0.0 {
        metric
    } else {
        Vec2::ONE
    }
}

/// True when the chart's orientation (x right, y up) maps to an inward-facing surface at the chart's
/// centre, i.e. when counter-clockwise chart triangles must be flipped to face outward (+Z there, as
/// the face looks toward +Z).
pub fn chart_is_mirrored(lo: Vec2, hi: Vec2, point: &(impl Fn(Vec2) -> Vec3 + ?Sized)) -> bool {
    let c = (lo + hi) * 0.5;
    let eps = (hi - lo) * 1e-3;
    let p = point(c);
    let n = (point(c + Vec2::new(eps.x, 0.0)) - p).cross(point(c + Vec2::new(0.0, eps.y)) - p);
    n.z < 0.0
}

/// Grid size `(columns, rows)` in vertices whose `2 (columns − 1)(rows − 1)` triangles come closest to
/// `triangles`, with cells about square on a surface whose chart is `extent_mm` millimetres wide and high,
/// and an odd number of columns (one on the chart's middle line).
pub fn grid_dims(triangles: usize, extent_mm: Vec2) -> (usize, usize) {
    let cells = (triangles as f64 / 2.0).max(1.0);
    let aspect = (extent_mm.x as f64 / extent_mm.y as f64).clamp(1e-3, 1e3);
    // An even number of cells across puts a column of vertices on the chart's middle line, the face's
    // midline, where the profile (nasion, nose tip, lips, chin) would otherwise be cut by chords.
    let cx = ((cells * aspect).sqrt() / 2.0).round().max(1.0) * 2.0;
    let cy = (cells / cx).round().max(1.0);
    (cx as usize + 1, cy as usize + 1)
}

/// A `columns × rows` jittered grid over `[lo, hi]` (the border and, for an odd `columns`, the middle
/// column stay on their lines), each cell split
/// along its Delaunay diagonal measured in millimetres (`metric`, from `chart_metric`). With `flip` the
/// triangles are wound clockwise in the chart. Deterministic in `seed`.
pub fn jittered_grid(
    lo: Vec2,
    hi: Vec2,
    (columns, rows): (usize, usize),
    metric: Vec2,
    seed: u64,
    flip: bool,
) -> ChartGrid {
    let (columns, rows) = (columns.max(2), rows.max(2));
    let cell = (hi - lo) / Vec2::new((columns - 1) as f32, (rows - 1) as f32);
    let mut chart = Vec::with_capacity(columns * rows);
    for j in 0..rows {
        for i in 0..columns {
            let index = (j * columns + i) as u64;
            let middle = columns % 2 == 1 && 2 * i == columns - 1;
            let jx = if i == 0 || i == columns - 1 || middle {
                0.0
            } else {
                (2.0 * hash_unit(seed, 11, index) as f32 - 1.0) * JITTER
            };
            let jy = if j == 0 || j == rows - 1 {
                0.0
            } else {
                (2.0 * hash_unit(seed, 12, index) as f32 - 1.0) * JITTER
            };
            let mut c = lo + cell * Vec2::new(i as f32 + jx, j as f32 + jy);
            if middle {
                c.x = (lo.x + hi.x) * 0.5;
            }
            chart.push(c);
        }
    }
    let mut triangles = Vec::with_capacity(2 * (columns - 1) * (rows - 1));
    for j in 0..rows - 1 {
        for i in 0..columns - 1 {
            let a = (j * columns + i) as u32;
            let (b, c, d) = (a + 1, a + 1 + columns as u32, a + columns as u32);
            let mm = |v: u32| chart[v as usize] * metric;
            // Split along a–c unless d lies inside the circumcircle of a, b, c (the Delaunay test).
            let cells = if in_circumcircle(mm(a), mm(b), mm(c), mm(d)) {
                [[a, b, d], [b, c, d]]
            } else {
                [[a, b, c], [a, c, d]]
            };
            for [p, q, r] in cells {
                triangles.push(if flip { [p, r, q] } else { [p, q, r] });
            }
        }
    }
    ChartGrid {
        chart,
        triangles,
        columns,
        rows,
    }
}

/// Whether `d` lies strictly inside the circumcircle of the counter-clockwise triangle `(a, b, c)`.
fn in_circumcircle(a: Vec2, b: Vec2, c: Vec2, d: Vec2) -> bool {
    let (a, b, c) = ((a - d).as_dvec2(), (b - d).as_dvec2(), (c - d).as_dvec2());
    let det = (a.length_squared()) * (b.x * c.y - c.x * b.y)
        - (b.length_squared()) * (a.x * c.y - c.x * a.y)
        + (c.length_squared()) * (a.x * b.y - b.x * a.y);
    det > 0.0
}

#[cfg(test)]
mod tests {
    use super::*;

    fn area(chart: &[Vec2], [a, b, c]: [u32; 3]) -> f32 {
        let (a, b, c) = (chart[a as usize], chart[b as usize], chart[c as usize]);
        (b - a).perp_dot(c - a)
    }

    #[test]
    fn every_cell_splits_into_two_positive_triangles_covering_the_rectangle() {
        let (lo, hi) = (Vec2::new(-1.0, -2.0), Vec2::new(1.0, 2.0));
        let grid = jittered_grid(lo, hi, (31, 57), Vec2::new(80.0, 40.0), 5, false);
        assert_eq!(grid.triangles.len(), 2 * 30 * 56);
        let total: f32 = grid.triangles.iter().map(|&t| area(&grid.chart, t)).sum();
        assert!(grid.triangles.iter().all(|&t| area(&grid.chart, t) > 0.0));
        // The triangles tile the rectangle: their areas add up to its area.
        assert!((total * 0.5 - 8.0).abs() < 1e-3, "{total}");
        let flipped = jittered_grid(lo, hi, (31, 57), Vec2::ONE, 5, true);
        assert!(flipped
            .triangles
            .iter()
            .all(|&t| area(&flipped.chart, t) < 0.0));
    }

    #[test]
    fn the_triangulation_is_irregular_and_seeded() {
        let g1 = jittered_grid(Vec2::ZERO, Vec2::ONE, (20, 20), Vec2::ONE, 1, false);
        let g2 = jittered_grid(Vec2::ZERO, Vec2::ONE, (20, 20), Vec2::ONE, 2, false);
        assert_ne!(g1.chart, g2.chart);
        // Both diagonal directions occur (a regular grid would use one).
        let ac = g1
            .triangles
            .chunks(2)
            .filter(|pair| pair[0][2] == pair[1][1])
            .count();
        assert!(ac > 40 && ac < 320, "{ac} of 361 cells split along a–c");
    }

    #[test]
    fn grid_dims_hit_the_requested_count_with_square_cells() {
        for (t, extent) in [
            (120_000, Vec2::new(200.0, 180.0)),
            (10_000, Vec2::new(300.0, 100.0)),
        ] {
            let (cx, cy) = grid_dims(t, extent);
            let got = 2 * (cx - 1) * (cy - 1);
            assert!((got as f32 / t as f32 - 1.0).abs() < 0.01, "{got} for {t}");
            let cell = Vec2::new(extent.x / (cx - 1) as f32, extent.y / (cy - 1) as f32);
            assert!((cell.x / cell.y - 1.0).abs() < 0.05, "{cell}");
        }
    }

    #[test]
    fn a_plane_seen_from_minus_z_is_mirrored() {
        let front = |c: Vec2| Vec3::new(c.x, c.y, 0.0);
        let back = |c: Vec2| Vec3::new(-c.x, c.y, 0.0);
        assert!(!chart_is_mirrored(Vec2::ZERO, Vec2::ONE, &front));
        assert!(chart_is_mirrored(Vec2::ZERO, Vec2::ONE, &back));
        let m = chart_metric(Vec2::ZERO, Vec2::ONE, &|c: Vec2| {
            Vec3::new(3.0 * c.x, c.y, 0.0)
        });
        assert!((m - Vec2::new(3.0, 1.0)).length() < 1e-3, "{m}");
    }
}
