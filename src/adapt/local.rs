//! Local adaptation (§3.3, Eqs. 17–20): both meshes are projected onto the cylinder of Eq. 17; each
//! generic vertex is located in the projected scan (Eq. 18) and moved onto the scan triangle it falls in
//! (Eq. 19), taking that point's texture coordinates (Eq. 20).
//!
//! Where the radial ray crosses several scan layers, `LayerRule` picks one. The inflation picture of §3.3
//! suggests the outermost, but that sends every vertex the cylinder's rays reach only through another
//! part of the face (the nose base under the tip, the skin under the chin behind the chin) onto the
//! occluder: the generic fitted to its own subdivision moves such vertices by 23 mm. So the default is
//! the layer nearest to the vertex's globally adapted position along the ray, which is the outermost
//! wherever nothing occludes the face, and the exact answer for the generic's own surface; `Outermost`
//! stays available. Vertices with no scan under them are *unmatched*; `fill` gives them a smooth
//! displacement from their matched neighbours.
//!
//! Point location streams the scan once. There are a few thousand generic vertices and up to millions
//! of scan triangles, so the generic vertices' chart positions are binned in a grid, each scan vertex
//! is given its cell, and each scan triangle reads the cells its corners span (mostly empty ones) and tests
//! the few vertices listed there for containment: no
//! structure over the scan is built (a grid over 120k scan triangles cost more than the rest of the paper
//! mode), and the only buffer the size of the scan is its projected vertices. Containment follows
//! `geom::chart2d` exactly (f64 edge functions with a tolerance of 1e-6 × the chart's extent, collinear
//! triangles skipped), so a vertex on a shared edge sees every triangle that shares it, and ties go to
//! the lowest-numbered triangle.

use glam::{DAffine3, DVec2, Vec2, Vec3};

use super::global::TransformF32 as _;
use crate::geom::bary::{interpolate2, interpolate3};
use crate::geom::cylinder::Cylinder;
use crate::geom::{SurfacePoint, TriMesh};

/// With `LayerRule::Nearest`, a vertex whose nearest scan layer is radially farther than this × the
/// chart's reference radius (`axis_depth_iod` × IOD, so 0.2 is about 0.27 IOD) from its globally adapted
/// position stays unmatched.
pub const MAX_LAYER_GAP: f32 = 0.2;

/// A triangle whose three matches give it a quality (`geom::quality::triangle_quality`) below this,
/// while the global stage left it at twice this or more, spans two scan layers or a fold: one of its
/// matches is inconsistent with its neighbours (`drop_inconsistent_matches`).
pub const SLIVER_QUALITY: f32 = 0.2;

/// Rounds of `drop_inconsistent_matches` (each followed by a refill) at most.
pub const CONSISTENCY_ROUNDS: usize = 4;

/// Which scan layer a generic vertex takes when its radial ray crosses several.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LayerRule {
    /// The layer whose radius is nearest to the vertex's own after the global step (module docs).
    #[default]
    Nearest,
    /// The layer farthest from the axis.
    Outermost,
}

/// Where one generic vertex landed on the scan.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScanMatch {
    /// The scan triangle and barycentrics β of Eq. 18.
    pub surface: SurfacePoint,
    /// Eq. 19, aligned frame.
    pub position: Vec3,
    /// Eq. 20 (when the scan has UVs).
    pub uv: Option<Vec2>,
    /// Which of the layers the radial ray crossed it took, 0 the outermost.
    pub layer: u8,
    /// How many scan layers the radial ray crossed (counted up to `MAX_COUNTED_LAYERS`).
    pub layers: u8,
}

/// Why a generic vertex found no place on the scan along its radial ray.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Miss {
    /// The ray meets no scan triangle: a hole, or past the scan's border.
    NoScan,
    /// The ray meets `layers` layers, none within `MAX_LAYER_GAP` of the vertex (another part of the
    /// face, such as the neck under the jaw).
    FarLayers {
        /// How many layers it met.
        layers: u8,
    },
}

/// What the local stage made of one generic vertex, for the report and the Cylindrical tab.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VertexMatch {
    /// Moved onto scan triangle `triangle` by Eq. 19, on layer `layer` (0 the outermost) of `layers`.
    Matched {
        /// The scan triangle.
        triangle: u32,
        /// Which layer, 0 the outermost.
        layer: u8,
        /// How many layers the ray crossed.
        layers: u8,
    },
    /// No scan under it; filled.
    NoScan,
    /// Only layers far from it; filled.
    FarLayers {
        /// How many layers the ray crossed.
        layers: u8,
    },
    /// Matched, but its match folded a triangle its neighbours kept sound
    /// (`drop_inconsistent_matches`); filled.
    Inconsistent,
}

impl VertexMatch {
    /// The record of a vertex whose first match (or miss) was `found` and whose final match is
    /// `kept` (`None` once `drop_inconsistent_matches` took it).
    pub fn of(found: &Result<ScanMatch, Miss>, kept: Option<&ScanMatch>) -> Self {
        match (found, kept) {
            (_, Some(m)) => VertexMatch::Matched {
                triangle: m.surface.triangle,
                layer: m.layer,
                layers: m.layers,
            },
            (Ok(_), None) => VertexMatch::Inconsistent,
            (Err(Miss::NoScan), None) => VertexMatch::NoScan,
            (Err(Miss::FarLayers { layers }), None) => VertexMatch::FarLayers { layers: *layers },
        }
    }
}

/// Layers counted per ray (a face has at most a few along one ray; more are counted as this many).
pub const MAX_COUNTED_LAYERS: usize = 8;

/// Chart position of a point (Eq. 17), `u` scaled by `radius` so both chart axes are lengths.
#[inline]
fn project_scaled(cylinder: &Cylinder, radius: f32, p: Vec3) -> Vec2 {
    let uv = cylinder.project(p);
    Vec2::new(uv.x * radius, uv.y)
}

/// How far outside a triangle, relative to the chart's extent, a point still counts as on its edge
/// (`geom::chart2d`'s value: a few f32 ulps, enough for an edge midpoint rounded to f32).
const RELATIVE_TOLERANCE: f64 = 1e-6;

/// A triangle whose height is below this fraction of its longest edge is degenerate and never matched
/// (`geom::chart2d`'s value).
const DEGENERATE_SHAPE: f64 = 1e-6;

/// Eqs. 17–20 for every generic vertex. `generic_aligned` and the cylinder are in the aligned frame of
/// §3.2, the scan in its own (`aligned_from_scan` maps it); `radius` scales the chart's `u` into a
/// length. Unmatched vertices say why.
pub fn match_vertices(
    cylinder: &Cylinder,
    radius: f32,
    aligned_from_scan: &DAffine3,
    scan: &TriMesh,
    generic_aligned: &[Vec3],
    rule: LayerRule,
) -> Vec<Result<ScanMatch, Miss>> {
    let axis = cylinder.axis_point;
    let radius_of = |p: Vec3| {
        let d = p - axis;
        (d.x * d.x + d.z * d.z).sqrt()
    };
    // Eq. 17 for the scan: its vertices in the chart, and the chart's extent for the tolerance.
    let points: Vec<Vec2> = scan
        .positions
        .iter()
        .map(|&p| project_scaled(cylinder, radius, aligned_from_scan.point(p)))
        .collect();
    let tolerance = chart_extent(&points) * RELATIVE_TOLERANCE;
    let queries: Vec<Vec2> = generic_aligned
        .iter()
        .map(|&p| project_scaled(cylinder, radius, p))
        .collect();
    let grid = QueryGrid::new(&queries, tolerance);
    // Each scan vertex's grid cell, so a triangle finds the cells its box covers from three loads.
    let cells: Vec<[i32; 2]> = points.iter().map(|&p| grid.cell_of(p)).collect();
    let own: Vec<f32> = generic_aligned.iter().map(|&p| radius_of(p)).collect();

    // A triangle whose corners straddle u = ±π (behind the head) would span the whole chart.
    let seam = std::f32::consts::PI * radius;
    let mut best: Vec<Option<Best>> = vec![None; queries.len()];
    // The radii of the layers each ray crosses, for the layer a vertex took.
    let mut crossed: Vec<Layers> = vec![Layers::default(); queries.len()];
    for (t, &tri) in scan.triangles.iter().enumerate() {
        let [Some(&ca), Some(&cb), Some(&cc)] = tri.map(|i| cells.get(i as usize)) else {
            continue;
        };
        // The cells of the corners bound the cells of the box: queries within the tolerance of a
        // cell's border are listed in the neighbouring cell too (`QueryGrid::new`).
        let x0 = ca[0].min(cb[0]).min(cc[0]).max(0);
        let x1 = ca[0].max(cb[0]).max(cc[0]).min(grid.nx as i32 - 1);
        let y0 = ca[1].min(cb[1]).min(cc[1]).max(0);
        let y1 = ca[1].max(cb[1]).max(cc[1]).min(grid.ny as i32 - 1);
        if x0 > x1 || y0 > y1 {
            continue;
        }
        let (x0, x1, y0, y1) = (x0 as usize, x1 as usize, y0 as usize, y1 as usize);
        if (y0..=y1).all(|y| grid.row_is_empty(y, x0, x1)) {
            continue;
        }
        let [a, b, c] = tri.map(|i| points[i as usize]);
        let span = a.x.max(b.x).max(c.x) - a.x.min(b.x).min(c.x);
        // Non-finite corners make the span NaN, which skips the triangle too.
        if span.is_nan() || span >= seam {
            continue;
        }
        let (lo, hi) = (a.min(b).min(c).as_dvec2(), a.max(b).max(c).as_dvec2());
        // Built on the first query in the box: most triangles have none.
        let mut shape: Option<Option<ChartTri>> = None;
        for y in y0..=y1 {
            for x in x0..=x1 {
                for &(q, slot) in grid.cell(x, y) {
                    let qd = q.as_dvec2();
                    if qd.x < lo.x - tolerance
                        || qd.y < lo.y - tolerance
                        || qd.x > hi.x + tolerance
                        || qd.y > hi.y + tolerance
                    {
                        continue;
                    }
                    let Some(ct) = shape
                        .get_or_insert_with(|| ChartTri::new([a, b, c], tri, tolerance))
                        .as_ref()
                    else {
                        break;
                    };
                    let Some(bary) = ct.contains(qd) else {
                        continue;
                    };
                    let i = slot as usize;
                    // Eq. 19.
                    let position = interpolate3(
                        bary,
                        aligned_from_scan.point(scan.positions[tri[0] as usize]),
                        aligned_from_scan.point(scan.positions[tri[1] as usize]),
                        aligned_from_scan.point(scan.positions[tri[2] as usize]),
                    );
                    // A score to maximise: the radius itself, or closeness to the vertex's own radius.
                    let r = radius_of(position);
                    crossed[i].add(r);
                    let score = match rule {
                        LayerRule::Outermost => r,
                        LayerRule::Nearest => -(r - own[i]).abs(),
                    };
                    if best[i].is_none_or(|b| score > b.score) {
                        best[i] = Some(Best {
                            score,
                            surface: SurfacePoint {
                                triangle: t as u32,
                                bary,
                            },
                            position,
                        });
                    }
                }
            }
        }
    }
    best.into_iter()
        .zip(&crossed)
        .map(|(b, crossed)| {
            let Some(b) = b else {
                return Err(Miss::NoScan);
            };
            // No layer near the vertex: the ray's layers are all another part of the face (the neck
            // under the jaw), and which of them is "nearest" flips with the slightest change of the
            // landmarks. Such a vertex is left to the fill, which is continuous.
            if rule == LayerRule::Nearest && -b.score > MAX_LAYER_GAP * radius {
                return Err(Miss::FarLayers {
                    layers: crossed.count,
                });
            }
            // Eq. 20.
            let uv = scan.uvs.as_deref().map(|uvs| {
                let [i, j, k] = scan.triangles[b.surface.triangle as usize];
                let at = |v: u32| uvs.get(v as usize).copied().unwrap_or(Vec2::ZERO);
                interpolate2(b.surface.bary, at(i), at(j), at(k))
            });
            Ok(ScanMatch {
                surface: b.surface,
                position: b.position,
                uv,
                layer: crossed.outside_of(radius_of(b.position)),
                layers: crossed.count,
            })
        })
        .collect()
}

/// Unmatches the vertices whose Eq. 19 position makes a sliver of a triangle the global stage left
/// sound: in each such triangle of `local` (Eq. 19 where matched, the fill elsewhere), the matched
/// corner whose displacement from `global` departs most from the mean of its neighbours'. Those
/// vertices took a layer their neighbours did not (the chin's front against the neck below it) or a
/// fold; the fill then places them smoothly, as it does holes. Eq. 19 stays for every other match, and
/// a scan whose matches agree loses none. Returns how many were unmatched.
pub fn drop_inconsistent_matches(
    matches: &mut [Option<ScanMatch>],
    local: &[Vec3],
    global: &[Vec3],
    triangles: &[[u32; 3]],
    neighbours: &[Vec<u32>],
) -> usize {
    use crate::geom::quality::triangle_quality;
    let quality = |p: &[Vec3], t: &[u32; 3]| {
        triangle_quality(p[t[0] as usize], p[t[1] as usize], p[t[2] as usize])
    };
    let departure = |v: usize| {
        let ring = &neighbours[v];
        if ring.is_empty() {
            return 0.0;
        }
        let mean = ring
            .iter()
            .map(|&w| local[w as usize] - global[w as usize])
            .sum::<Vec3>()
            / ring.len() as f32;
        (local[v] - global[v]).distance(mean)
    };
    let normal = |p: &[Vec3], t: &[u32; 3]| {
        let [a, b, c] = t.map(|v| p[v as usize]);
        (b - a).cross(c - a)
    };
    let mut drop = Vec::new();
    for t in triangles {
        let squeezed = quality(local, t) < SLIVER_QUALITY;
        let flipped = normal(local, t).dot(normal(global, t)) < 0.0;
        if !(squeezed || flipped) || quality(global, t) < 2.0 * SLIVER_QUALITY {
            continue;
        }
        let worst = t
            .iter()
            .map(|&v| v as usize)
            .filter(|&v| matches[v].is_some())
            .max_by(|&x, &y| departure(x).total_cmp(&departure(y)));
        drop.extend(worst);
    }
    drop.into_iter()
        .filter(|&v| matches[v].take().is_some())
        .count()
}

/// The radii of the scan layers one radial ray crosses (the first `MAX_COUNTED_LAYERS`).
#[derive(Clone, Copy, Default)]
struct Layers {
    count: u8,
    radii: [f32; MAX_COUNTED_LAYERS],
}

impl Layers {
    /// Records a crossing at radius `r`; a vertex on an edge or corner shared by several triangles
    /// meets them all at one radius, which is one layer.
    fn add(&mut self, r: f32) {
        let n = self.count as usize;
        if self.radii[..n].iter().any(|&other| same_layer(other, r)) {
            return;
        }
        if let Some(slot) = self.radii.get_mut(n) {
            *slot = r;
            self.count += 1;
        }
    }

    /// How many of the layers lie outside radius `r` (its layer's index, 0 the outermost).
    fn outside_of(&self, r: f32) -> u8 {
        self.radii[..self.count as usize]
            .iter()
            .filter(|&&other| other > r && !same_layer(other, r))
            .count() as u8
    }
}

/// Two crossings of one ray at radii this close (relative) are the same layer.
fn same_layer(a: f32, b: f32) -> bool {
    (a - b).abs() <= 1e-4 * a.abs().max(b.abs()).max(1.0)
}

/// The best layer found so far for one generic vertex.
#[derive(Clone, Copy)]
struct Best {
    score: f32,
    surface: SurfacePoint,
    position: Vec3,
}

/// Largest side of the bounding box of the finite chart points (0 for none).
fn chart_extent(points: &[Vec2]) -> f64 {
    let mut lo = Vec2::splat(f32::INFINITY);
    let mut hi = Vec2::splat(f32::NEG_INFINITY);
    for p in points.iter().filter(|p| p.is_finite()) {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    if lo.x > hi.x {
        0.0
    } else {
        (hi - lo).as_dvec2().max_element()
    }
}

/// The generic vertices' chart positions binned in a uniform grid over their bounding box, a few cells
/// per vertex so most scan triangles find their cells empty; each entry is `(position, vertex index)`,
/// sorted by cell. A vertex within the tolerance of a cell's border is listed in the cells across it as
/// well, so a triangle need only look at the cells its corners fall in.
struct QueryGrid {
    origin: DVec2,
    inv_cell: DVec2,
    nx: usize,
    ny: usize,
    cell_start: Vec<u32>,
    entries: Vec<(Vec2, u32)>,
}

/// Grid cells per generic vertex.
const CELLS_PER_QUERY: f64 = 4.0;

impl QueryGrid {
    fn new(queries: &[Vec2], tolerance: f64) -> Self {
        let finite: Vec<(Vec2, u32)> = queries
            .iter()
            .enumerate()
            .filter(|(_, q)| q.is_finite())
            .map(|(i, &q)| (q, i as u32))
            .collect();
        let mut lo = DVec2::splat(f64::INFINITY);
        let mut hi = DVec2::splat(f64::NEG_INFINITY);
        for (q, _) in &finite {
            lo = lo.min(q.as_dvec2());
            hi = hi.max(q.as_dvec2());
        }
        if finite.is_empty() {
            (lo, hi) = (DVec2::ZERO, DVec2::ZERO);
        }
        // Grown by the tolerance, so every point within it of a vertex has a cell of its own.
        let (lo, hi) = (lo - tolerance, hi + tolerance);
        let size = (hi - lo).max(DVec2::splat(1e-9));
        let n = finite.len().max(1) as f64 * CELLS_PER_QUERY;
        let nx = ((n * size.x / size.y).sqrt().ceil() as usize).clamp(1, 2048);
        let ny = ((n / nx as f64).ceil() as usize).clamp(1, 2048);
        // The last row and column end exactly at `hi`; a point there falls in them (clamped below).
        let inv_cell = DVec2::new(nx as f64 / size.x, ny as f64 / size.y);
        let mut grid = Self {
            origin: lo,
            inv_cell,
            nx,
            ny,
            cell_start: vec![0; nx * ny + 1],
            entries: Vec::new(),
        };
        // Every cell within the tolerance of each vertex: usually one, two or four.
        let listed: Vec<(usize, (Vec2, u32))> = finite
            .iter()
            .flat_map(|&(q, i)| {
                let g0 = (q.as_dvec2() - tolerance - grid.origin) * grid.inv_cell;
                let g1 = (q.as_dvec2() + tolerance - grid.origin) * grid.inv_cell;
                let (x0, x1) = (grid.clamp_x(g0.x), grid.clamp_x(g1.x));
                let (y0, y1) = (grid.clamp_y(g0.y), grid.clamp_y(g1.y));
                (y0..=y1).flat_map(move |y| (x0..=x1).map(move |x| (y * nx + x, (q, i))))
            })
            .collect();
        for &(c, _) in &listed {
            grid.cell_start[c + 1] += 1;
        }
        for i in 0..nx * ny {
            grid.cell_start[i + 1] += grid.cell_start[i];
        }
        let mut cursor: Vec<u32> = grid.cell_start[..nx * ny].to_vec();
        grid.entries = vec![(Vec2::ZERO, 0); listed.len()];
        for &(c, e) in &listed {
            grid.entries[cursor[c] as usize] = e;
            cursor[c] += 1;
        }
        grid
    }

    fn clamp_x(&self, g: f64) -> usize {
        (g.max(0.0) as usize).min(self.nx - 1)
    }

    fn clamp_y(&self, g: f64) -> usize {
        (g.max(0.0) as usize).min(self.ny - 1)
    }

    /// The cell of a point as `[x, y]`, each clamped to `-1..=n` (−1 and n: beyond that side of the
    /// grid); a non-finite point gets `[-1, -1]`.
    #[inline]
    fn cell_of(&self, p: Vec2) -> [i32; 2] {
        if !p.is_finite() {
            return [-1, -1];
        }
        let g = (p.as_dvec2() - self.origin) * self.inv_cell;
        let c = |g: f64, n: usize| g.floor().clamp(-1.0, n as f64) as i32;
        [c(g.x, self.nx), c(g.y, self.ny)]
    }

    /// Whether cells `x0..=x1` of row `y` are all empty.
    #[inline]
    fn row_is_empty(&self, y: usize, x0: usize, x1: usize) -> bool {
        self.cell_start[y * self.nx + x0] == self.cell_start[y * self.nx + x1 + 1]
    }

    #[inline]
    fn cell(&self, x: usize, y: usize) -> &[(Vec2, u32)] {
        let c = y * self.nx + x;
        &self.entries[self.cell_start[c] as usize..self.cell_start[c + 1] as usize]
    }
}

/// One scan triangle in the chart, set up for `geom::chart2d`'s containment test.
struct ChartTri {
    corners: [DVec2; 3],
    /// `1 / det` where `det = (b-a)×(c-a)`; its sign is the triangle's orientation.
    inv_det: f64,
    /// For each corner, `tolerance × |opposite edge|`, signed to the orientation.
    slack: [f64; 3],
}

impl ChartTri {
    /// `None` for a triangle the chart skips (repeated index, non-finite or collinear corners).
    fn new(corners: [Vec2; 3], tri: [u32; 3], tolerance: f64) -> Option<Self> {
        let [i, j, k] = tri;
        if i == j || j == k || i == k || !corners.iter().all(|c| c.is_finite()) {
            return None;
        }
        let [a, b, c] = corners.map(|p| p.as_dvec2());
        let det = (b - a).perp_dot(c - a);
        let longest2 = (b - a)
            .length_squared()
            .max((c - b).length_squared())
            .max((a - c).length_squared());
        // det = longest edge × height, so this compares height / longest edge with DEGENERATE_SHAPE.
        if det == 0.0 || det.abs() <= DEGENERATE_SHAPE * longest2 {
            return None;
        }
        let sign = det.signum();
        // Rounded through f32 as `geom::chart2d` stores it, so both give the same answers.
        let slack = |e: f64| f64::from((tolerance * e * sign) as f32);
        Some(Self {
            corners: [a, b, c],
            inv_det: 1.0 / det,
            slack: [
                slack((c - b).length()),
                slack((a - c).length()),
                slack((b - a).length()),
            ],
        })
    }

    /// Barycentric weights of `q` if it is inside or within the tolerance of the triangle (clamped onto
    /// it, summing to 1).
    #[inline]
    fn contains(&self, q: DVec2) -> Option<[f32; 3]> {
        let [a, b, c] = self.corners;
        // Edge functions: twice the signed area of the sub-triangle opposite each corner, so that
        // `e_i / det` is the barycentric weight of corner i.
        let e = [
            (c - b).perp_dot(q - b),
            (a - c).perp_dot(q - c),
            (b - a).perp_dot(q - a),
        ];
        let positive = self.inv_det > 0.0;
        let outside = |e: f64, slack: f64| if positive { e < -slack } else { e > -slack };
        if (0..3).any(|i| outside(e[i], self.slack[i])) {
            return None;
        }
        let w = e.map(|e| (e * self.inv_det).max(0.0));
        let sum = w[0] + w[1] + w[2];
        Some(if sum > 0.0 {
            w.map(|w| (w / sum) as f32)
        } else {
            [1.0 / 3.0; 3]
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::chart2d::Chart2d;

    /// Two closed tubes about the y axis (radii about 100 and 60 mm), 48 × 20 quads each, wound to face
    /// out: a scan with a seam behind the head and two layers under every chart point.
    fn tubes() -> TriMesh {
        let (nu, nv) = (48u32, 20u32);
        let mut positions = Vec::new();
        let mut triangles = Vec::new();
        for r0 in [100.0f32, 60.0] {
            let base = positions.len() as u32;
            for j in 0..=nv {
                for i in 0..nu {
                    let u = i as f32 / nu as f32 * std::f32::consts::TAU;
                    let y = j as f32 * 6.0 - 60.0;
                    let r = r0 + 5.0 * (3.0 * u).sin() + 3.0 * (y / 10.0).cos();
                    positions.push(Vec3::new(r * u.sin(), y, r * u.cos()));
                }
            }
            for j in 0..nv {
                for i in 0..nu {
                    let a = base + j * nu + i;
                    let b = base + j * nu + (i + 1) % nu;
                    triangles.push([a, b, a + nu]);
                    triangles.push([b, b + nu, a + nu]);
                }
            }
        }
        TriMesh::new(positions, triangles)
    }

    #[test]
    fn each_vertex_says_which_layer_it_took_or_why_it_has_none() {
        let scan = tubes();
        let cylinder = Cylinder {
            axis_point: Vec3::ZERO,
        };
        let at = |r: f32, y: f32| Vec3::new(r * 0.3f32.sin(), y, r * 0.3f32.cos());
        // Near the outer tube, near the inner one, above both, far outside both.
        let generic = [
            at(98.0, 3.0),
            at(62.0, 3.0),
            at(80.0, 200.0),
            at(300.0, 3.0),
        ];
        let got = match_vertices(
            &cylinder,
            90.0,
            &DAffine3::IDENTITY,
            &scan,
            &generic,
            LayerRule::Nearest,
        );
        let told: Vec<VertexMatch> = got
            .iter()
            .map(|g| VertexMatch::of(g, g.as_ref().ok()))
            .collect();
        assert!(
            matches!(
                told[0],
                VertexMatch::Matched {
                    layer: 0,
                    layers: 2,
                    ..
                }
            ),
            "{:?}",
            told[0]
        );
        assert!(
            matches!(
                told[1],
                VertexMatch::Matched {
                    layer: 1,
                    layers: 2,
                    ..
                }
            ),
            "{:?}",
            told[1]
        );
        assert_eq!(told[2], VertexMatch::NoScan);
        assert_eq!(told[3], VertexMatch::FarLayers { layers: 2 });
        // A match the consistency pass took back is told as such.
        assert_eq!(VertexMatch::of(&got[0], None), VertexMatch::Inconsistent);
    }

    /// The matching as it was with a `Chart2d` over the whole projected scan (the reference).
    fn reference(
        cylinder: &Cylinder,
        radius: f32,
        scan: &TriMesh,
        generic: &[Vec3],
        rule: LayerRule,
    ) -> Vec<Option<(u32, [f32; 3])>> {
        let points: Vec<Vec2> = scan
            .positions
            .iter()
            .map(|&p| project_scaled(cylinder, radius, p))
            .collect();
        let seam = std::f32::consts::PI * radius;
        let (mut kept, mut ids) = (Vec::new(), Vec::new());
        for (t, tri) in scan.triangles.iter().enumerate() {
            let us = tri.map(|i| points[i as usize].x);
            let span = us.iter().copied().fold(f32::MIN, f32::max)
                - us.iter().copied().fold(f32::MAX, f32::min);
            if span < seam {
                kept.push(*tri);
                ids.push(t as u32);
            }
        }
        let chart = Chart2d::build(&points, &kept);
        let radius_of = |p: Vec3| {
            let d = p - cylinder.axis_point;
            (d.x * d.x + d.z * d.z).sqrt()
        };
        generic
            .iter()
            .map(|&p| {
                let own = radius_of(p);
                let mut best: Option<(f32, u32, [f32; 3])> = None;
                chart.for_each_hit(project_scaled(cylinder, radius, p), |hit| {
                    let t = ids[hit.triangle as usize];
                    let [a, b, c] = scan.triangles[t as usize].map(|i| scan.positions[i as usize]);
                    let r = radius_of(interpolate3(hit.bary, a, b, c));
                    let score = match rule {
                        LayerRule::Outermost => r,
                        LayerRule::Nearest => -(r - own).abs(),
                    };
                    if best.is_none_or(|(s, _, _)| score > s) {
                        best = Some((score, t, hit.bary));
                    }
                });
                best.filter(|(s, _, _)| {
                    rule == LayerRule::Outermost || -s <= MAX_LAYER_GAP * radius
                })
                .map(|(_, t, b)| (t, b))
            })
            .collect()
    }

    #[test]
    fn streaming_the_scan_finds_what_a_chart_over_the_scan_finds() {
        let scan = tubes();
        let cylinder = Cylinder {
            axis_point: Vec3::ZERO,
        };
        let radius = 90.0;
        // Random points between and beyond the layers, the scan's own vertices (on six triangles each)
        // and edge midpoints (on two), and points above and below the scan (on none).
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut unit = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 40) as f32 / (1u64 << 24) as f32
        };
        let mut generic = Vec::new();
        for _ in 0..400 {
            let u = unit() * std::f32::consts::TAU;
            let r = 40.0 + 80.0 * unit();
            generic.push(Vec3::new(r * u.sin(), unit() * 140.0 - 70.0, r * u.cos()));
        }
        generic.extend(scan.positions.iter().step_by(7).copied());
        for t in scan.triangles.iter().step_by(11) {
            generic.push((scan.positions[t[0] as usize] + scan.positions[t[1] as usize]) * 0.5);
        }
        for rule in [LayerRule::Nearest, LayerRule::Outermost] {
            let got = match_vertices(
                &cylinder,
                radius,
                &DAffine3::IDENTITY,
                &scan,
                &generic,
                rule,
            );
            let want = reference(&cylinder, radius, &scan, &generic, rule);
            let mut matched = 0;
            for (i, (g, w)) in got.iter().zip(&want).enumerate() {
                assert_eq!(
                    g.as_ref()
                        .ok()
                        .map(|m| (m.surface.triangle, m.surface.bary)),
                    *w,
                    "{rule:?} vertex {i}"
                );
                if let Ok(m) = g {
                    let [a, b, c] = scan.corners(m.surface.triangle as usize);
                    assert!(m.position.distance(interpolate3(m.surface.bary, a, b, c)) < 1e-4);
                    matched += 1;
                }
            }
            // Most points are matched (all but those beyond the scan's height or, for the nearest
            // rule, too far from either layer).
            assert!(matched > generic.len() / 2, "{rule:?}: {matched}");
        }
    }

    #[test]
    fn a_scan_in_metres_and_turned_matches_like_the_aligned_one() {
        let aligned = tubes();
        // The scan as delivered: in metres and turned; `aligned_from_scan` undoes both.
        let turn = glam::DQuat::from_axis_angle(glam::DVec3::new(1.0, 2.0, 3.0).normalize(), 0.7);
        let aligned_from_scan = DAffine3 {
            matrix3: glam::DMat3::from_quat(turn.inverse()) * 1000.0,
            translation: glam::DVec3::ZERO,
        };
        let mut scan = aligned.clone();
        for p in &mut scan.positions {
            *p = (glam::DMat3::from_quat(turn) * p.as_dvec3() * 1e-3).as_vec3();
        }
        // Texture coordinates that say where on the aligned scan they are.
        scan.uvs = Some(
            aligned
                .positions
                .iter()
                .map(|p| Vec2::new(p.x, p.y))
                .collect(),
        );
        let cylinder = Cylinder {
            axis_point: Vec3::ZERO,
        };
        // Each scan vertex pushed 1 % out from the axis: the radial ray leads back to it.
        let generic: Vec<Vec3> = aligned
            .positions
            .iter()
            .map(|p| Vec3::new(p.x * 1.01, p.y, p.z * 1.01))
            .collect();
        let got = match_vertices(
            &cylinder,
            90.0,
            &aligned_from_scan,
            &scan,
            &generic,
            LayerRule::Nearest,
        );
        for ((g, m), want) in generic.iter().zip(&got).zip(&aligned.positions) {
            let m = m
                .as_ref()
                .unwrap_or_else(|miss| panic!("{g} unmatched: {miss:?}"));
            assert!(
                m.position.distance(*want) < 1e-3,
                "{} vs {want}",
                m.position
            );
            let uv = m.uv.unwrap();
            assert!(
                (uv - Vec2::new(want.x, want.y)).length() < 1e-3,
                "{uv} vs {want}"
            );
        }
    }

    /// A 9 × 9 vertex grid in z = 0 (the global stage), its triangles, and the ring of each vertex.
    fn flat_grid() -> (Vec<Vec3>, Vec<[u32; 3]>, Vec<Vec<u32>>) {
        let n = 9u32;
        let positions: Vec<Vec3> = (0..n * n)
            .map(|i| Vec3::new((i % n) as f32, (i / n) as f32, 0.0))
            .collect();
        let mut triangles = Vec::new();
        for y in 0..n - 1 {
            for x in 0..n - 1 {
                let v = y * n + x;
                triangles.push([v, v + 1, v + n + 1]);
                triangles.push([v, v + n + 1, v + n]);
            }
        }
        let mesh = TriMesh::new(positions.clone(), triangles.clone());
        (positions, triangles, mesh.vertex_neighbours())
    }

    fn matched_at(local: &[Vec3]) -> Vec<Option<ScanMatch>> {
        local
            .iter()
            .map(|&position| {
                Some(ScanMatch {
                    surface: SurfacePoint {
                        triangle: 0,
                        bary: [1.0, 0.0, 0.0],
                    },
                    position,
                    uv: None,
                    layer: 0,
                    layers: 1,
                })
            })
            .collect()
    }

    #[test]
    fn a_match_on_another_layer_goes_to_the_fill_and_consistent_ones_stay() {
        let (global, triangles, neighbours) = flat_grid();
        // A smooth bulge: every match agrees with its neighbours, none is dropped.
        let bulge: Vec<Vec3> = global
            .iter()
            .map(|p| *p + Vec3::Z * 0.3 * ((p.x - 4.0).powi(2) + (p.y - 4.0).powi(2)).sqrt())
            .collect();
        let mut matches = matched_at(&bulge);
        let dropped =
            drop_inconsistent_matches(&mut matches, &bulge, &global, &triangles, &neighbours);
        assert_eq!(dropped, 0);
        assert!(matches.iter().all(Option::is_some));

        // One vertex met a layer far behind the rest and sideways: its triangles are slivers or folds.
        let mut layered = global.clone();
        let odd = 4 * 9 + 4;
        layered[odd] += Vec3::new(1.6, 0.0, -6.0);
        let mut matches = matched_at(&layered);
        let dropped =
            drop_inconsistent_matches(&mut matches, &layered, &global, &triangles, &neighbours);
        assert_eq!(dropped, 1, "only the odd vertex goes");
        assert!(matches[odd].is_none());
    }
}
