//! The landmark image (paper §3.1, Fig. 4a) of a small stand-in control model: frontal, orthographic,
//! textured skin with vertex-coloured eyes, and a camera that maps clicked pixels back to the skin.
#![cfg(feature = "gui")]

use std::collections::BTreeMap;
use std::sync::Arc;

use facefit::geom::TriMesh;
use facefit::io::rig::{EyeRig, JawRig, Regions, Rig, RIG_FORMAT};
use facefit::model::FaceModel;
use facefit::render::landmark_image::render_landmark_image;
use facefit::render::{gpu_available_or_skip, Projection};
use glam::{Vec2, Vec3};

/// A face-sized sheet: a grid over x ∈ [-70, 70], y ∈ [-90, 70] mm bulging toward +Z, with UVs over
/// its extent.
fn skin() -> TriMesh {
    let n = 33u32;
    let mut positions = Vec::new();
    let mut uvs = Vec::new();
    for row in 0..n {
        for col in 0..n {
            let u = col as f32 / (n - 1) as f32;
            let v = row as f32 / (n - 1) as f32;
            let x = -70.0 + 140.0 * u;
            let y = -90.0 + 160.0 * v;
            let z = 40.0 * (1.0 - (x / 90.0).powi(2) - (y / 110.0).powi(2));
            positions.push(Vec3::new(x, y, z));
            uvs.push(Vec2::new(u, v));
        }
    }
    let mut triangles = Vec::new();
    for row in 0..n - 1 {
        for col in 0..n - 1 {
            let a = row * n + col;
            triangles.push([a, a + 1, a + n + 1]);
            triangles.push([a, a + n + 1, a + n]);
        }
    }
    let mut mesh = TriMesh::new(positions, triangles);
    mesh.uvs = Some(uvs);
    mesh
}

/// A small blue-coloured octahedron in front of the sheet at `centre` (a stand-in eyeball).
fn eye(centre: Vec3) -> TriMesh {
    let r = 8.0;
    let positions = vec![
        centre + Vec3::X * r,
        centre - Vec3::X * r,
        centre + Vec3::Y * r,
        centre - Vec3::Y * r,
        centre + Vec3::Z * r,
        centre - Vec3::Z * r,
    ];
    let triangles = vec![
        [0, 2, 4],
        [2, 1, 4],
        [1, 3, 4],
        [3, 0, 4],
        [2, 0, 5],
        [1, 2, 5],
        [3, 1, 5],
        [0, 3, 5],
    ];
    let mut mesh = TriMesh::new(positions, triangles);
    mesh.colors = Some(vec![Vec3::new(0.0, 0.1, 0.9); 6]);
    mesh
}

fn model() -> FaceModel {
    let skin = skin();
    let mut eyes = eye(Vec3::new(-32.0, 0.0, 45.0));
    let left = eye(Vec3::new(32.0, 0.0, 45.0));
    let offset = eyes.positions.len() as u32;
    eyes.positions.extend(left.positions);
    eyes.triangles
        .extend(left.triangles.iter().map(|t| t.map(|i| i + offset)));
    if let (Some(c), Some(l)) = (eyes.colors.as_mut(), left.colors) {
        c.extend(l);
    }
    let rig = Rig {
        format: RIG_FORMAT.to_string(),
        units: "mm".to_string(),
        mm_per_unit: 1.0,
        mm_per_unit_estimated: false,
        skin_vertices: skin.positions.len() as u32,
        skin_triangles: skin.triangles.len() as u32,
        muscles: Vec::new(),
        landmarks: BTreeMap::new(),
        evaluation_points: BTreeMap::new(),
        jaw: JawRig {
            pivot: [0.0, -10.0, -40.0],
            axis: [1.0, 0.0, 0.0],
            max_open_deg: 25.0,
        },
        eyes: vec![
            EyeRig {
                name: "right".into(),
                centre: [-32.0, 0.0, 45.0],
                radius: 8.0,
            },
            EyeRig {
                name: "left".into(),
                centre: [32.0, 0.0, 45.0],
                radius: 8.0,
            },
        ],
        regions: Regions::default(),
        mirror_pairs: Vec::new(),
        tissue_anchors: None,
        reference: None,
    };
    FaceModel {
        skin,
        skull: TriMesh::default(),
        jaw: TriMesh::default(),
        eyes,
        right_eye_vertices: offset,
        teeth_upper: TriMesh::default(),
        teeth_lower: TriMesh::default(),
        rig,
        texture: None,
        bindings: Default::default(),
    }
}

#[test]
fn landmark_image_is_frontal_orthographic_textured_and_invertible() {
    let Some(ctx) =
        gpu_available_or_skip("landmark_image_is_frontal_orthographic_textured_and_invertible")
            .expect("FACEFIT_REQUIRE_GPU is set but no GPU adapter exists")
    else {
        return;
    };
    let model = model();
    // Albedo: green on the image's upper half (v > 0.5: the sheet's top), red below.
    let albedo = image::RgbaImage::from_fn(32, 32, |_, y| {
        if y < 16 {
            image::Rgba([40, 200, 40, 255])
        } else {
            image::Rgba([200, 40, 40, 255])
        }
    });
    let size = (320, 400);
    let (image, camera) =
        render_landmark_image(&ctx, &model, Some(Arc::new(albedo)), size).unwrap();
    if let Some(dir) = std::env::var_os("FACEFIT_TEST_IMAGES") {
        let _ = image.save(std::path::Path::new(&dir).join("landmark-image.png"));
    }
    assert_eq!(image.dimensions(), size);
    assert_eq!(camera.projection, Projection::Orthographic);
    assert!(camera.forward().abs_diff_eq(Vec3::NEG_Z, 1e-6));

    // Texture the right way up: forehead green, chin red.
    let top = camera.project(Vec3::new(0.0, 55.0, 10.0), size).unwrap();
    let bottom = camera.project(Vec3::new(0.0, -75.0, 10.0), size).unwrap();
    let (pt, pb) = (
        image.get_pixel(top.x as u32, top.y as u32),
        image.get_pixel(bottom.x as u32, bottom.y as u32),
    );
    assert!(pt[1] > pt[0] + 40, "forehead should be green: {pt:?}");
    assert!(pb[0] > pb[1] + 40, "chin should be red: {pb:?}");

    // The subject's right eye (at -x) appears on the image's left, in its vertex colour.
    let right_eye = camera.project(Vec3::new(-32.0, 0.0, 53.0), size).unwrap();
    assert!(right_eye.x < size.0 as f32 / 2.0);
    let pe = image.get_pixel(right_eye.x as u32, right_eye.y as u32);
    assert!(pe[2] > 120 && pe[0] < 60, "eye should be blue: {pe:?}");

    // A skin vertex's pixel casts a ray back through that vertex (how a click becomes a landmark).
    for &vertex in &[100usize, 500, 777] {
        let p = model.skin.positions[vertex];
        let px = camera.project(p, size).unwrap();
        let (origin, dir) = camera.ray_through_pixel(px, size);
        let t = (p - origin).dot(dir);
        assert!((origin + dir * t - p).length() < 1e-3);
    }

    // The skin fills the image: its left and right edges are near the image borders.
    let left = camera.project(Vec3::new(-70.0, 0.0, 0.0), size).unwrap();
    let right = camera.project(Vec3::new(70.0, 0.0, 0.0), size).unwrap();
    assert!(left.x > 0.0 && right.x < size.0 as f32);
    assert!(
        right.x - left.x > 0.8 * size.0 as f32,
        "skin spans {left}..{right}"
    );
}

#[test]
fn generic_landmark_image_shows_the_six_landmarks_and_maps_them_back() {
    let Some(ctx) =
        gpu_available_or_skip("generic_landmark_image_shows_the_six_landmarks_and_maps_them_back")
            .expect("FACEFIT_REQUIRE_GPU is set but no GPU adapter exists")
    else {
        return;
    };
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/generic");
    let model = facefit::model::folder::load_model(&dir).unwrap();
    let albedo = facefit::io::image::load_image(model.texture.as_ref().unwrap()).unwrap();
    let size = (640, 640);
    let (image, camera) =
        render_landmark_image(&ctx, &model, Some(Arc::new(albedo)), size).unwrap();
    if let Some(dir) = std::env::var_os("FACEFIT_TEST_IMAGES") {
        let _ = image.save(std::path::Path::new(&dir).join("generic-landmark-image.png"));
    }
    let background = *image.get_pixel(0, 0);
    assert_eq!(model.rig.landmarks.len(), 6);
    let mut xs = Vec::new();
    for (name, point) in &model.rig.landmarks {
        let p = point.position(&model.skin.positions, &model.skin.triangles);
        let px = camera.project(p, size).unwrap();
        assert!(
            px.x > 0.0 && px.y > 0.0 && px.x < size.0 as f32 && px.y < size.1 as f32,
            "{name} at {px} is outside the image"
        );
        let under = image.get_pixel(px.x as u32, px.y as u32);
        assert_ne!(*under, background, "{name}: the skin is drawn under it");
        let (origin, dir) = camera.ray_through_pixel(px, size);
        let t = (p - origin).dot(dir);
        assert!((origin + dir * t - p).length() < 1e-3, "{name}: ray misses");
        xs.push((name.clone(), px.x));
    }
    // The subject's right eye corners appear left of the left eye's (DESIGN §2).
    let x = |n: &str| {
        xs.iter()
            .find(|(name, _)| name == n)
            .map(|(_, x)| *x)
            .unwrap()
    };
    assert!(x("right_eye_outer") < x("right_eye_inner"));
    assert!(x("right_eye_inner") < x("left_eye_inner"));
    assert!(x("left_eye_inner") < x("left_eye_outer"));
    assert!(x("mouth_right") < x("mouth_left"));
}
