//! `texture_fidelity` (DESIGN §5): how far the colour an adapted model shows is from the scan's own
//! colour at the same place, computed without rendering.
//!
//! Points are spread area-uniformly over the adapted skin; at each, the colour the model shows (its
//! texture through its UVs) is compared with the scan's colour at the closest scan point (through that
//! scan triangle's own corner UVs, or its vertex colours). Points farther than `FIDELITY_REACH_IOD` from
//! the scan have no scan colour to compare with and are skipped.

use glam::Vec3;
use serde::{Deserialize, Serialize};

use super::texture::{ScanColour, Texels};
use crate::geom::bvh::MeshBvh;
use crate::geom::TriMesh;

/// How many points are compared.
pub const FIDELITY_SAMPLES: usize = 20_000;
/// Points farther than this × IOD from the scan are skipped.
pub const FIDELITY_REACH_IOD: f32 = 0.02;
/// A point is *bad* when its colours differ by more than this (RGB Euclidean, 0–255).
pub const BAD_DIFFERENCE: f32 = 60.0;

/// The figure.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TextureFidelity {
    /// The share of compared points whose colours differ by more than `BAD_DIFFERENCE`.
    pub bad_fraction: f64,
    /// The median difference (RGB Euclidean, 0–255).
    pub median: f64,
    /// How many points were compared (those within reach of the scan).
    pub compared: usize,
}

/// `texture_fidelity` of `skin` (with its UVs) showing `skin_texture`, against `scan` read through
/// `scan_colour`; `iod` in scan units. `None` when the skin has no UVs or no point lies within reach.
pub fn texture_fidelity(
    skin: &TriMesh,
    skin_texture: Texels<'_>,
    scan: &TriMesh,
    scan_bvh: &MeshBvh,
    scan_colour: &ScanColour<'_>,
    iod: f32,
) -> Option<TextureFidelity> {
    let uvs = skin.uvs.as_deref()?;
    let samples = area_uniform_samples(skin, FIDELITY_SAMPLES);
    let points: Vec<Vec3> = samples
        .iter()
        .map(|&(t, b)| {
            let [p, q, r] = skin.corners(t as usize);
            p * b[0] + q * b[1] + r * b[2]
        })
        .collect();
    let reach = FIDELITY_REACH_IOD * iod;
    let closest = scan_bvh.closest_points_within(&points, |_| reach);
    let mut differences: Vec<f32> = samples
        .iter()
        .zip(&closest)
        .filter_map(|(&(t, b), c)| {
            let c = c.as_ref()?;
            let [i, j, k] = skin.triangles[t as usize].map(|v| v as usize);
            let uv = uvs[i] * b[0] + uvs[j] * b[1] + uvs[k] * b[2];
            let shown = skin_texture.sample(uv);
            let truth = scan_colour.at(scan.triangles[c.triangle as usize], c.bary);
            Some(shown.distance(truth))
        })
        .collect();
    if differences.is_empty() {
        return None;
    }
    let bad = differences.iter().filter(|&&d| d > BAD_DIFFERENCE).count();
    let compared = differences.len();
    let (_, median, _) = differences.select_nth_unstable_by(compared / 2, f32::total_cmp);
    Some(TextureFidelity {
        bad_fraction: bad as f64 / compared as f64,
        median: *median as f64,
        compared,
    })
}

/// `count` points spread area-uniformly over `mesh` as (triangle, barycentrics), from a
/// low-discrepancy sequence (Roberts' R3), so the figure is deterministic and its sampling noise small.
fn area_uniform_samples(mesh: &TriMesh, count: usize) -> Vec<(u32, [f32; 3])> {
    let mut cumulative = Vec::with_capacity(mesh.triangles.len());
    let mut total = 0.0f64;
    for t in 0..mesh.triangles.len() {
        let [a, b, c] = mesh.corners(t);
        total += 0.5 * (b - a).cross(c - a).length() as f64;
        cumulative.push(total);
    }
    if total.is_nan() || total <= 0.0 {
        return Vec::new();
    }
    // The plastic number's 3D generalisation: x³ = x + 1.
    const G: f64 = 1.220_744_084_605_759_5;
    let alpha = [1.0 / G, 1.0 / (G * G), 1.0 / (G * G * G)];
    (0..count)
        .map(|k| {
            let r = alpha.map(|a| (0.5 + a * (k + 1) as f64).fract());
            let target = r[0] * total;
            let t = cumulative
                .partition_point(|&c| c <= target)
                .min(mesh.triangles.len() - 1);
            let s = r[1].sqrt() as f32;
            let r2 = r[2] as f32;
            (t as u32, [1.0 - s, s * (1.0 - r2), s * r2])
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec2;

    fn grid(n: usize) -> TriMesh {
        let mut positions = Vec::new();
        let mut uvs = Vec::new();
        for j in 0..=n {
            for i in 0..=n {
                let (u, v) = (i as f32 / n as f32, j as f32 / n as f32);
                positions.push(Vec3::new(u, v, 0.0));
                uvs.push(Vec2::new(u, v));
            }
        }
        let mut triangles = Vec::new();
        let w = n as u32 + 1;
        for j in 0..n as u32 {
            for i in 0..n as u32 {
                let a = j * w + i;
                triangles.push([a, a + 1, a + w + 1]);
                triangles.push([a, a + w + 1, a + w]);
            }
        }
        let mut m = TriMesh::new(positions, triangles);
        m.uvs = Some(uvs);
        m
    }

    fn stripes() -> image::RgbaImage {
        image::RgbaImage::from_fn(64, 64, |x, _| {
            if (x / 8) % 2 == 0 {
                image::Rgba([250, 30, 30, 255])
            } else {
                image::Rgba([30, 30, 250, 255])
            }
        })
    }

    #[test]
    fn a_model_compared_with_itself_gives_zero() {
        let mesh = grid(8);
        let texture = stripes();
        let bvh = MeshBvh::from_mesh(&mesh);
        let colour = ScanColour::of(&mesh, Some(&texture)).unwrap();
        let f = texture_fidelity(&mesh, Texels::rgba(&texture), &mesh, &bvh, &colour, 1.0).unwrap();
        assert_eq!(f.compared, FIDELITY_SAMPLES);
        assert!(f.bad_fraction == 0.0 && f.median < 1e-3, "{f:?}");
    }

    #[test]
    fn uvs_shifted_by_a_stripe_are_all_bad() {
        let mesh = grid(8);
        let texture = stripes();
        let bvh = MeshBvh::from_mesh(&mesh);
        let colour = ScanColour::of(&mesh, Some(&texture)).unwrap();
        let mut shifted = mesh.clone();
        for uv in shifted.uvs.as_mut().unwrap() {
            uv.x += 8.0 / 64.0;
        }
        let f =
            texture_fidelity(&shifted, Texels::rgba(&texture), &mesh, &bvh, &colour, 1.0).unwrap();
        // Everything but the blended texels at stripe edges and the clamped right border.
        assert!(f.bad_fraction > 0.6, "{f:?}");
        assert!(f.median > 200.0, "{f:?}");
    }

    #[test]
    fn points_off_the_scan_are_skipped() {
        let mesh = grid(4);
        let texture = stripes();
        let bvh = MeshBvh::from_mesh(&mesh);
        let colour = ScanColour::of(&mesh, Some(&texture)).unwrap();
        let mut lifted = mesh.clone();
        for p in &mut lifted.positions {
            p.z = 0.5;
        }
        assert!(
            texture_fidelity(&lifted, Texels::rgba(&texture), &mesh, &bvh, &colour, 1.0).is_none()
        );
    }

    #[test]
    fn samples_are_area_uniform() {
        // Left half made of 2 big triangles, right half of 32 small ones: each half gets half the points.
        let mut mesh = grid(4);
        mesh.positions = mesh
            .positions
            .iter()
            .map(|p| Vec3::new(p.x * p.x, p.y, 0.0))
            .collect();
        let samples = area_uniform_samples(&mesh, 10_000);
        let left = samples
            .iter()
            .filter(|&&(t, b)| {
                let [p, q, r] = mesh.corners(t as usize);
                (p * b[0] + q * b[1] + r * b[2]).x < 0.5
            })
            .count();
        assert!((left as f32 / 10_000.0 - 0.5).abs() < 0.02, "{left}");
    }
}
