//! A small stand-in face for the animation tests and benchmark: a curved skin sheet (a patch of a
//! sphere of radius 110 mm) over a concentric "skull" 10 mm beneath it, two eyes 63 mm apart, a jaw
//! hinge, eyelid and jaw regions, a symmetric pair of zygomatici and of frontales, and an orbicularis
//! oris. Mirror-symmetric about x = 0 by construction, including the triangulation.

#![allow(dead_code)]

use std::collections::BTreeMap;

use facefit::geom::{SurfacePoint, TriMesh};
use facefit::io::rig::{
    EyeRig, JawRig, LinearMuscle, Muscle, Regions, Rig, SphincterMuscle, WeightedVertex, RIG_FORMAT,
};
use facefit::model::FaceModel;
use glam::Vec3;

/// Grid size of the test sheet (vertices per side, odd so there is a midline column).
pub const N: usize = 41;
/// Grid size of the benchmark sheet: 53² = 2,809 vertices, the paper's 2,848 skin vertices.
pub const BENCH_N: usize = 53;
const SKIN_RADIUS: f32 = 110.0;
const SKULL_RADIUS: f32 = 100.0;
const CENTRE: Vec3 = Vec3::new(0.0, 0.0, -10.0);

/// The point of the sphere of `radius` above (x, y) of the face plane.
fn on_sphere(x: f32, y: f32, radius: f32) -> Vec3 {
    let z = (radius * radius - x * x - y * y).max(0.0).sqrt();
    CENTRE + Vec3::new(x, y, z)
}

/// Face-plane coordinates (mm) of grid vertex (row, col): x ∈ [−64, 64], y ∈ [−76, 76].
fn plane(n: usize, row: usize, col: usize) -> (f32, f32) {
    let u = col as f32 / (n - 1) as f32 * 2.0 - 1.0;
    let v = row as f32 / (n - 1) as f32 * 2.0 - 1.0;
    (64.0 * u, 76.0 * v)
}

fn index(n: usize, row: usize, col: usize) -> u32 {
    (row * n + col) as u32
}

fn sheet(n: usize, radius: f32) -> TriMesh {
    let mut positions = Vec::with_capacity(n * n);
    for row in 0..n {
        for col in 0..n {
            let (x, y) = plane(n, row, col);
            positions.push(on_sphere(x, y, radius));
        }
    }
    let mut triangles = Vec::new();
    let mid = (n - 1) / 2;
    for row in 0..n - 1 {
        for col in 0..n - 1 {
            let (a, b, c, d) = (
                index(n, row, col),
                index(n, row, col + 1),
                index(n, row + 1, col + 1),
                index(n, row + 1, col),
            );
            // Diagonals mirrored about the midline so the mesh is symmetric; CCW seen from +z.
            if col < mid {
                triangles.push([a, b, c]);
                triangles.push([a, c, d]);
            } else {
                triangles.push([a, b, d]);
                triangles.push([b, c, d]);
            }
        }
    }
    TriMesh::new(positions, triangles)
}

/// The grid vertex nearest to face-plane point (x, y).
fn nearest_vertex(n: usize, x: f32, y: f32) -> u32 {
    // Rounded symmetrically about the midline column, so (x, y) and (−x, y) are mirror vertices.
    let half = ((n - 1) / 2) as f32;
    let col = (half + (x / 64.0 * half).abs().round().copysign(x)) as usize;
    let row = (((y / 76.0) + 1.0) * 0.5 * (n - 1) as f32).round() as usize;
    index(n, row.min(n - 1), col.min(n - 1))
}

/// A surface point exactly at a vertex: a triangle holding it, with all weight on that corner.
fn at_vertex(mesh: &TriMesh, v: u32) -> SurfacePoint {
    let (t, tri) = mesh
        .triangles
        .iter()
        .enumerate()
        .find(|(_, tri)| tri.contains(&v))
        .expect("every fixture vertex is in a triangle");
    let mut bary = [0.0; 3];
    bary[tri.iter().position(|&c| c == v).unwrap()] = 1.0;
    SurfacePoint {
        triangle: t as u32,
        bary,
    }
}

fn linear(
    n: usize,
    skin: &TriMesh,
    name: &str,
    mirror: &str,
    attachment: (f32, f32),
    insertion: (f32, f32),
) -> Muscle {
    Muscle::Linear(LinearMuscle {
        name: name.to_string(),
        region: "cheek".to_string(),
        mirror: Some(mirror.to_string()),
        attachment: on_sphere(attachment.0, attachment.1, SKULL_RADIUS).to_array(),
        attachment_skin: at_vertex(skin, nearest_vertex(n, attachment.0, attachment.1)),
        insertion: at_vertex(skin, nearest_vertex(n, insertion.0, insertion.1)),
        influence_angle_deg: 35.0,
        falloff_start: 0.8,
        falloff_end: 1.4,
        strength: 1.0,
    })
}

fn weights_around(n: usize, x: f32, y: f32, radius: f32) -> Vec<WeightedVertex> {
    let mut out = Vec::new();
    for row in 0..n {
        for col in 0..n {
            let (px, py) = plane(n, row, col);
            let d = ((px - x).powi(2) + (py - y).powi(2)).sqrt();
            if d < radius {
                out.push(WeightedVertex {
                    vertex: index(n, row, col),
                    weight: (1.0 - d / radius).clamp(0.0, 1.0),
                });
            }
        }
    }
    out
}

/// The fixture face in millimetres.
pub fn face() -> FaceModel {
    face_n(N)
}

/// The fixture face on an `n`×`n` grid (`n` odd).
pub fn face_n(n: usize) -> FaceModel {
    let skin = sheet(n, SKIN_RADIUS);
    let skull = sheet(n, SKULL_RADIUS);
    let muscles = vec![
        linear(
            n,
            &skin,
            "zygomaticus_major_left",
            "zygomaticus_major_right",
            (52.0, 22.0),
            (24.0, -40.0),
        ),
        linear(
            n,
            &skin,
            "zygomaticus_major_right",
            "zygomaticus_major_left",
            (-52.0, 22.0),
            (-24.0, -40.0),
        ),
        linear(
            n,
            &skin,
            "frontalis_inner_left",
            "frontalis_inner_right",
            (14.0, 72.0),
            (14.0, 24.0),
        ),
        linear(
            n,
            &skin,
            "frontalis_inner_right",
            "frontalis_inner_left",
            (-14.0, 72.0),
            (-14.0, 24.0),
        ),
        Muscle::Sphincter(SphincterMuscle {
            name: "orbicularis_oris".to_string(),
            region: "mouth".to_string(),
            mirror: None,
            centre: on_sphere(0.0, -40.0, SKULL_RADIUS).to_array(),
            semi_axis_a: 28.0,
            semi_axis_b: 14.0,
            axis_point_a: on_sphere(28.0, -40.0, SKULL_RADIUS).to_array(),
            axis_point_b: on_sphere(0.0, -26.0, SKULL_RADIUS).to_array(),
            axis_point_a_skin: at_vertex(&skin, nearest_vertex(n, 28.0, -40.0)),
            axis_point_b_skin: at_vertex(&skin, nearest_vertex(n, 0.0, -26.0)),
            strength: 1.0,
        }),
    ];
    let eye = |name: &str, x: f32| EyeRig {
        name: name.to_string(),
        centre: [x, 0.0, 80.0],
        radius: 12.0,
    };
    let mut jaw_weights = Vec::new();
    for row in 0..n {
        for col in 0..n {
            let (_, y) = plane(n, row, col);
            let w = ((-45.0 - y) / 20.0).clamp(0.0, 1.0);
            if w > 0.0 {
                jaw_weights.push(WeightedVertex {
                    vertex: index(n, row, col),
                    weight: w,
                });
            }
        }
    }
    let regions = Regions {
        jaw: jaw_weights,
        upper_eyelid_right: weights_around(n, -31.5, 8.0, 9.0),
        lower_eyelid_right: weights_around(n, -31.5, -8.0, 9.0),
        upper_eyelid_left: weights_around(n, 31.5, 8.0, 9.0),
        lower_eyelid_left: weights_around(n, 31.5, -8.0, 9.0),
        ..Default::default()
    };
    let mirror_pairs = (0..n)
        .flat_map(|row| (0..n).map(move |col| [index(n, row, col), index(n, row, n - 1 - col)]))
        .collect();
    let tri = |y: f32| {
        TriMesh::new(
            vec![
                Vec3::new(-20.0, y, 70.0),
                Vec3::new(20.0, y, 70.0),
                Vec3::new(0.0, y - 5.0, 75.0),
            ],
            vec![[0, 1, 2]],
        )
    };
    let rig = Rig {
        format: RIG_FORMAT.to_string(),
        units: "mm".to_string(),
        mm_per_unit: 1.0,
        mm_per_unit_estimated: false,
        skin_vertices: skin.positions.len() as u32,
        skin_triangles: skin.triangles.len() as u32,
        muscles,
        landmarks: BTreeMap::new(),
        evaluation_points: BTreeMap::new(),
        jaw: JawRig {
            pivot: [0.0, -10.0, -40.0],
            axis: [1.0, 0.0, 0.0],
            max_open_deg: 25.0,
        },
        eyes: vec![eye("right", -31.5), eye("left", 31.5)],
        regions,
        mirror_pairs,
        tissue_anchors: None,
        reference: None,
    };
    let jaw = tri(-60.0);
    FaceModel {
        skin,
        skull,
        jaw,
        eyes: tri(0.0),
        right_eye_vertices: 3,
        teeth_upper: tri(-35.0),
        teeth_lower: tri(-45.0),
        rig,
        texture: None,
        bindings: Default::default(),
    }
}

/// `face()` with every length multiplied by `scale` (e.g. 1e-3: the same face in metres).
pub fn scaled_face(scale: f32) -> FaceModel {
    let mut m = face();
    for mesh in [
        &mut m.skin,
        &mut m.skull,
        &mut m.jaw,
        &mut m.eyes,
        &mut m.teeth_upper,
        &mut m.teeth_lower,
    ] {
        mesh.map_positions(|p| p * scale);
    }
    let s = |p: [f32; 3]| (Vec3::from(p) * scale).to_array();
    for muscle in &mut m.rig.muscles {
        match muscle {
            Muscle::Linear(l) => l.attachment = s(l.attachment),
            Muscle::Sphincter(sp) => {
                sp.centre = s(sp.centre);
                sp.axis_point_a = s(sp.axis_point_a);
                sp.axis_point_b = s(sp.axis_point_b);
                sp.semi_axis_a *= scale;
                sp.semi_axis_b *= scale;
            }
        }
    }
    for eye in &mut m.rig.eyes {
        eye.centre = s(eye.centre);
        eye.radius *= scale;
    }
    m.rig.jaw.pivot = s(m.rig.jaw.pivot);
    m.rig.units = "m".to_string();
    m.rig.mm_per_unit = 1.0 / scale;
    m
}

/// Rest positions of the fixture's skin vertex nearest to face-plane point (x, y) in mm.
pub fn vertex_at(x: f32, y: f32) -> usize {
    nearest_vertex(N, x, y) as usize
}
