//! The teeth rows: each a closed band swept along a parabolic dental arch behind the lips, the upper
//! row fixed to the skull and the lower one riding on the mandible.

use glam::{Vec2, Vec3};

use crate::geom::TriMesh;

/// Arch half-width at the second molars, mm (inter-molar width ≈ 50 mm).
const ARCH_HALF_WIDTH_MM: f32 = 25.0;
/// Depth of the arch from the incisors back to the molars, mm.
const ARCH_DEPTH_MM: f32 = 38.0;
/// Labio-lingual thickness of the band, mm.
const THICKNESS_MM: f32 = 7.0;

/// One row: the incisal edge at height `edge_y`, the gum line at `gum_y`, the incisors' labial face
/// at depth `front_z`.
pub fn build_row(front_z: f32, edge_y: f32, gum_y: f32) -> TriMesh {
    let samples = 25usize;
    // Arch: z = front − depth · (x / half)^2 for x across the arch.
    let arch = |t: f32| -> (Vec2, Vec2) {
        let x = ARCH_HALF_WIDTH_MM * (2.0 * t - 1.0);
        let q = x / ARCH_HALF_WIDTH_MM;
        let point = Vec2::new(x, front_z - ARCH_DEPTH_MM * q * q);
        let tangent = Vec2::new(1.0, -2.0 * ARCH_DEPTH_MM * q / ARCH_HALF_WIDTH_MM).normalize();
        // Outward (labial) normal in the x–z plane.
        (point, Vec2::new(-tangent.y, tangent.x))
    };
    let mut positions = Vec::new();
    for k in 0..samples {
        let (p, n) = arch(k as f32 / (samples - 1) as f32);
        let outer = p;
        let inner = p - n * THICKNESS_MM;
        for (xz, y) in [
            (outer, edge_y),
            (outer, gum_y),
            (inner, gum_y),
            (inner, edge_y),
        ] {
            positions.push(Vec3::new(xz.x, y, xz.y));
        }
    }
    let mut triangles = Vec::new();
    let centre_of = |k: usize, positions: &[Vec3]| -> Vec3 {
        (0..4).map(|c| positions[4 * k + c]).sum::<Vec3>() / 4.0
    };
    let mut push_oriented = |tri: [u32; 3], inside: Vec3, positions: &[Vec3]| {
        let [a, b, c] = tri.map(|i| positions[i as usize]);
        let n = (b - a).cross(c - a);
        if n.dot((a + b + c) / 3.0 - inside) >= 0.0 {
            triangles.push(tri);
        } else {
            triangles.push([tri[0], tri[2], tri[1]]);
        }
    };
    for k in 0..samples - 1 {
        let inside = (centre_of(k, &positions) + centre_of(k + 1, &positions)) / 2.0;
        for side in 0..4u32 {
            let a = 4 * k as u32 + side;
            let b = 4 * k as u32 + (side + 1) % 4;
            let (c, d) = (b + 4, a + 4);
            push_oriented([a, b, c], inside, &positions);
            push_oriented([a, c, d], inside, &positions);
        }
    }
    // End caps.
    for k in [0usize, samples - 1] {
        let base = 4 * k as u32;
        let inside = if k == 0 {
            centre_of(1, &positions)
        } else {
            centre_of(samples - 2, &positions)
        };
        push_oriented([base, base + 1, base + 2], inside, &positions);
        push_oriented([base, base + 2, base + 3], inside, &positions);
    }
    TriMesh::new(positions, triangles)
}
