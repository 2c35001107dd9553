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

use glam::{Vec2, Vec3};

use crate::geom::bary::{interpolate2, interpolate3};
use crate::geom::chart2d::Chart2d;
use crate::geom::cylinder::Cylinder;
use crate::geom::SurfacePoint;

/// With `LayerRule::Nearest`, a vertex whose nearest scan layer is radially farther than this × the
/// chart's reference radius (`axis_depth_iod` × IOD, so 0.2 is about 0.27 IOD) from its globally adapted
/// position stays unmatched.
pub const MAX_LAYER_GAP: f32 = 0.2;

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
}

/// The cylindrical chart of a scan in the aligned frame: Eq. 17 for every scan vertex, with `u` scaled
/// by a reference radius so the chart's two axes are both lengths (isotropic cells for point location).
pub struct CylindricalChart {
    /// The cylinder.
    pub cylinder: Cylinder,
    /// Multiplies `u` (radians) into a length.
    pub radius: f32,
    /// The projected scan vertices.
    pub points: Vec<Vec2>,
    /// Scan triangles kept in the chart (those not spanning the seam behind the head).
    pub triangle_ids: Vec<u32>,
    /// Point location over `points` / kept triangles.
    pub locator: Chart2d,
}

impl CylindricalChart {
    /// Projects `scan_aligned` and builds the point locator.
    pub fn build(
        cylinder: Cylinder,
        radius: f32,
        scan_aligned: &[Vec3],
        triangles: &[[u32; 3]],
    ) -> Self {
        let points: Vec<Vec2> = scan_aligned
            .iter()
            .map(|&p| project_scaled(&cylinder, radius, p))
            .collect();
        // A triangle whose corners straddle u = ±π (behind the head) would span the whole chart.
        let seam = std::f32::consts::PI * radius;
        let mut kept = Vec::with_capacity(triangles.len());
        let mut triangle_ids = Vec::with_capacity(triangles.len());
        for (t, tri) in triangles.iter().enumerate() {
            let us = tri.map(|i| points[i as usize].x);
            let span = us.iter().copied().fold(f32::MIN, f32::max)
                - us.iter().copied().fold(f32::MAX, f32::min);
            if span < seam {
                kept.push(*tri);
                triangle_ids.push(t as u32);
            }
        }
        let locator = Chart2d::build(&points, &kept);
        Self {
            cylinder,
            radius,
            points,
            triangle_ids,
            locator,
        }
    }

    /// The chart position of a point (Eq. 17, `u` scaled by `radius`).
    pub fn project(&self, p: Vec3) -> Vec2 {
        project_scaled(&self.cylinder, self.radius, p)
    }
}

#[inline]
fn project_scaled(cylinder: &Cylinder, radius: f32, p: Vec3) -> Vec2 {
    let uv = cylinder.project(p);
    Vec2::new(uv.x * radius, uv.y)
}

/// Eqs. 17–20 for every generic vertex (positions in the aligned frame). `None` = unmatched.
pub fn match_vertices(
    chart: &CylindricalChart,
    generic_aligned: &[Vec3],
    scan_aligned: &[Vec3],
    scan_triangles: &[[u32; 3]],
    scan_uvs: Option<&[Vec2]>,
    rule: LayerRule,
) -> Vec<Option<ScanMatch>> {
    let axis = chart.cylinder.axis_point;
    let radius_of = |p: Vec3| {
        let d = p - axis;
        (d.x * d.x + d.z * d.z).sqrt()
    };
    generic_aligned
        .iter()
        .map(|&p| {
            let q = chart.project(p);
            let own = radius_of(p);
            let mut best: Option<(f32, ScanMatch)> = None;
            chart.locator.for_each_hit(q, |hit| {
                let t = chart.triangle_ids[hit.triangle as usize];
                let [a, b, c] = scan_triangles[t as usize];
                // Eq. 19.
                let position = interpolate3(
                    hit.bary,
                    scan_aligned[a as usize],
                    scan_aligned[b as usize],
                    scan_aligned[c as usize],
                );
                // A score to maximise: the radius itself, or closeness to the vertex's own radius.
                let score = match rule {
                    LayerRule::Outermost => radius_of(position),
                    LayerRule::Nearest => -(radius_of(position) - own).abs(),
                };
                if best.is_none_or(|(r, _)| score > r) {
                    // Eq. 20.
                    let uv = scan_uvs.map(|uvs| {
                        interpolate2(hit.bary, uvs[a as usize], uvs[b as usize], uvs[c as usize])
                    });
                    best = Some((
                        score,
                        ScanMatch {
                            surface: SurfacePoint {
                                triangle: t,
                                bary: hit.bary,
                            },
                            position,
                            uv,
                        },
                    ));
                }
            });
            match rule {
                // No layer near the vertex: the ray's layers are all another part of the face (the
                // neck under the jaw), and which of them is "nearest" flips with the slightest change
                // of the landmarks. Such a vertex is left to the fill, which is continuous.
                LayerRule::Nearest => best
                    .filter(|(score, _)| -*score <= MAX_LAYER_GAP * chart.radius)
                    .map(|(_, m)| m),
                LayerRule::Outermost => best.map(|(_, m)| m),
            }
        })
        .collect()
}
