//! The two eyeballs: latitude–longitude spheres whose pole looks along +z, coloured by vertex
//! (pupil, iris, sclera) with rings placed exactly on the colour borders so the discs stay round.

use glam::Vec3;

use crate::geom::TriMesh;

/// Iris radius on the eyeball's front, mm (the visible iris is about 12 mm across).
pub const IRIS_RADIUS_MM: f32 = 6.0;
/// Pupil radius at rest, mm.
pub const PUPIL_RADIUS_MM: f32 = 2.0;

/// Linear-RGB colours of the eye.
const PUPIL: Vec3 = Vec3::new(0.01, 0.01, 0.012);
const IRIS: Vec3 = Vec3::new(0.08, 0.16, 0.30);
const SCLERA: Vec3 = Vec3::new(0.80, 0.78, 0.74);

/// Both eyeballs in one mesh, the right eye's vertices first. `left_centre` is the left eye's centre;
/// the right eye is its mirror image. Returns the mesh and the right eye's vertex count.
pub fn build_eyes(left_centre: Vec3, radius: f32) -> (TriMesh, u32) {
    let segments = 24usize;
    let pupil = (PUPIL_RADIUS_MM / radius).asin();
    let iris = (IRIS_RADIUS_MM / radius).asin();
    // Polar angles from the front pole: dense over the cornea, coarse behind.
    let mut polar = vec![0.0f32, pupil * 0.5, pupil, (pupil + iris) / 2.0, iris];
    let rest = 8usize;
    for k in 1..=rest {
        polar.push(iris + (std::f32::consts::PI - iris) * k as f32 / rest as f32);
    }
    let mut mesh = TriMesh::default();
    let mut colors = Vec::new();
    let right_centre = Vec3::new(-left_centre.x, left_centre.y, left_centre.z);
    for centre in [right_centre, left_centre] {
        let base = mesh.positions.len() as u32;
        let rings = polar.len();
        // Vertex 0 is the front pole, the last the back pole; rings in between.
        for (r, &theta) in polar.iter().enumerate() {
            let count = if r == 0 || r == rings - 1 {
                1
            } else {
                segments
            };
            for s in 0..count {
                let phi = std::f32::consts::TAU * s as f32 / segments as f32;
                let dir = Vec3::new(
                    theta.sin() * phi.cos(),
                    theta.sin() * phi.sin(),
                    theta.cos(),
                );
                mesh.positions.push(centre + dir * radius);
                let colour = if theta <= pupil + 1e-4 {
                    PUPIL
                } else if theta <= iris + 1e-4 {
                    IRIS
                } else {
                    SCLERA
                };
                colors.push(colour);
            }
        }
        let ring_start = |r: usize| -> u32 {
            if r == 0 {
                base
            } else {
                base + 1 + ((r - 1) * segments) as u32
            }
        };
        let back = ring_start(rings - 1);
        for s in 0..segments as u32 {
            let s1 = (s + 1) % segments as u32;
            let first = ring_start(1);
            // Outward (CCW seen from outside): around the +z pole, φ increases counter-clockwise.
            mesh.triangles.push([base, first + s, first + s1]);
            for r in 1..rings - 2 {
                let (a, b) = (ring_start(r), ring_start(r + 1));
                mesh.triangles.push([a + s, b + s, b + s1]);
                mesh.triangles.push([a + s, b + s1, a + s1]);
            }
            let last = ring_start(rings - 2);
            mesh.triangles.push([last + s, back, last + s1]);
        }
    }
    let right_count = (mesh.positions.len() / 2) as u32;
    mesh.colors = Some(colors);
    (mesh, right_count)
}
