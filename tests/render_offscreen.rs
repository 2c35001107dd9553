//! Offscreen rendering on whatever adapter exists (lavapipe here). Each test skips with a notice when
//! there is no adapter and FACEFIT_REQUIRE_GPU is unset, and fails when it is set.
#![cfg(feature = "gui")]

use std::sync::Arc;

use facefit::geom::TriMesh;
use facefit::render::{
    gpu_available_or_skip, render_to_image, Camera, Depth, GpuContext, MeshStyle, OffscreenTarget,
    PointSet, Projection, Scene, SceneMesh, SceneRenderer, Surface, ViewPreset,
};
use glam::{Vec2, Vec3};
use image::RgbaImage;

fn gpu(test: &str) -> Option<GpuContext> {
    gpu_available_or_skip(test).expect("FACEFIT_REQUIRE_GPU is set but no GPU adapter exists")
}

/// A UV sphere of `radius` about `centre`, outward-facing.
fn sphere(centre: Vec3, radius: f32, rings: u32, segments: u32) -> TriMesh {
    let mut positions = Vec::new();
    for r in 0..=rings {
        let theta = std::f32::consts::PI * r as f32 / rings as f32;
        for s in 0..=segments {
            let phi = std::f32::consts::TAU * s as f32 / segments as f32;
            let dir = Vec3::new(
                theta.sin() * phi.sin(),
                theta.cos(),
                theta.sin() * phi.cos(),
            );
            positions.push(centre + dir * radius);
        }
    }
    let row = segments + 1;
    let mut triangles = Vec::new();
    for r in 0..rings {
        for s in 0..segments {
            let a = r * row + s;
            let b = a + row;
            triangles.push([a, b, b + 1]);
            triangles.push([a, b + 1, a + 1]);
        }
    }
    TriMesh::new(positions, triangles)
}

/// A unit quad in the z = 0 plane from (-1, -1) to (1, 1), facing +Z, UVs over [0, 1]².
fn textured_quad() -> TriMesh {
    let mut quad = TriMesh::new(
        vec![
            Vec3::new(-1.0, -1.0, 0.0),
            Vec3::new(1.0, -1.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(-1.0, 1.0, 0.0),
        ],
        vec![[0, 1, 2], [0, 2, 3]],
    );
    quad.uvs = Some(vec![
        Vec2::new(0.0, 0.0),
        Vec2::new(1.0, 0.0),
        Vec2::new(1.0, 1.0),
        Vec2::new(0.0, 1.0),
    ]);
    quad
}

fn scene_of(mesh: TriMesh, style: MeshStyle) -> Scene {
    Scene {
        meshes: vec![SceneMesh::new("mesh", Arc::new(mesh), style)],
        ..Default::default()
    }
}

/// Pixels that differ from the background colour (top-left pixel) by more than `tol` in any channel.
fn foreground(image: &RgbaImage, tol: u8) -> Vec<(u32, u32)> {
    let bg = *image.get_pixel(0, 0);
    image
        .enumerate_pixels()
        .filter(|(_, _, p)| (0..3).any(|c| p[c].abs_diff(bg[c]) > tol))
        .map(|(x, y, _)| (x, y))
        .collect()
}

fn centroid(pixels: &[(u32, u32)]) -> Vec2 {
    let sum = pixels.iter().fold(Vec2::ZERO, |acc, &(x, y)| {
        acc + Vec2::new(x as f32 + 0.5, y as f32 + 0.5)
    });
    sum / pixels.len() as f32
}

fn save_for_inspection(image: &RgbaImage, name: &str) {
    if let Some(dir) = std::env::var_os("FACEFIT_TEST_IMAGES") {
        let _ = image.save(std::path::Path::new(&dir).join(name));
    }
}

#[test]
fn sphere_render_shows_a_centred_lit_object() {
    let Some(ctx) = gpu("sphere_render_shows_a_centred_lit_object") else {
        return;
    };
    let mesh = sphere(Vec3::new(10.0, -5.0, 3.0), 20.0, 32, 48);
    let camera = Camera::three_quarter(mesh.bounds().unwrap());
    let scene = scene_of(mesh, MeshStyle::default());
    let image = render_to_image(&ctx, &scene, &camera, (256, 256)).unwrap();
    save_for_inspection(&image, "sphere.png");
    let fg = foreground(&image, 8);
    let share = fg.len() as f32 / (256.0 * 256.0);
    assert!(
        share > 0.15 && share < 0.9,
        "sphere covers {share} of the image"
    );
    let c = centroid(&fg);
    assert!(
        (c - Vec2::splat(128.0)).length() < 4.0,
        "sphere centroid {c} is off-centre"
    );
    // Key light from the upper left: that side is brighter than the lower right.
    let luma = |x: u32, y: u32| {
        let p = image.get_pixel(x, y);
        u32::from(p[0]) + u32::from(p[1]) + u32::from(p[2])
    };
    assert!(luma(100, 100) > luma(170, 170) + 30);
}

#[test]
fn projected_point_lands_on_its_pixel_and_that_pixels_ray_hits_it() {
    let Some(ctx) = gpu("projected_point_lands_on_its_pixel_and_that_pixels_ray_hits_it") else {
        return;
    };
    let centre = Vec3::ZERO;
    let radius = 30.0;
    let mesh = sphere(centre, radius, 48, 64);
    let size = (300, 200);
    for projection in [Projection::Perspective, Projection::Orthographic] {
        let camera = Camera::preset(ViewPreset::ThreeQuarter, mesh.bounds().unwrap(), projection);
        // A surface point facing the camera, marked in red on top of everything.
        let marked = centre + Vec3::new(0.3, 0.4, 0.866).normalize() * radius;
        let mut scene = scene_of(mesh.clone(), MeshStyle::default());
        scene.points.push(PointSet {
            positions: vec![marked],
            color: [1.0, 0.0, 0.0, 1.0],
            size_px: 7.0,
            depth: Depth::OnTop,
        });
        let image = render_to_image(&ctx, &scene, &camera, size).unwrap();
        let px = camera.project(marked, size).unwrap();
        let p = image.get_pixel(px.x as u32, px.y as u32);
        assert!(
            p[0] > 200 && p[1] < 60 && p[2] < 60,
            "{projection:?}: pixel {px} under the marker is {p:?}"
        );
        // The ray through that pixel meets the sphere at the marked point.
        let (origin, dir) = camera.ray_through_pixel(px, size);
        let oc = origin - centre;
        let b = oc.dot(dir);
        let disc = b * b - (oc.length_squared() - radius * radius);
        assert!(disc > 0.0, "{projection:?}: the ray misses the sphere");
        let hit = origin + dir * (-b - disc.sqrt());
        assert!(
            (hit - marked).length() < 1e-2,
            "{projection:?}: ray hits {hit}, marker at {marked}"
        );
    }
}

#[test]
fn textured_quad_samples_its_texture_the_right_way_up() {
    let Some(ctx) = gpu("textured_quad_samples_its_texture_the_right_way_up") else {
        return;
    };
    // Quadrants (image coordinates, y down): red top-left, green top-right, blue bottom-left,
    // white bottom-right.
    let texture = RgbaImage::from_fn(64, 64, |x, y| match (x < 32, y < 32) {
        (true, true) => image::Rgba([255, 0, 0, 255]),
        (false, true) => image::Rgba([0, 255, 0, 255]),
        (true, false) => image::Rgba([0, 0, 255, 255]),
        (false, false) => image::Rgba([255, 255, 255, 255]),
    });
    let quad = textured_quad();
    let camera = Camera::preset(
        ViewPreset::Front,
        quad.bounds().unwrap(),
        Projection::Orthographic,
    );
    let style = MeshStyle {
        surface: Surface::Textured,
        ..Default::default()
    };
    let scene = Scene {
        meshes: vec![SceneMesh::new("quad", Arc::new(quad), style).with_texture(Arc::new(texture))],
        ..Default::default()
    };
    let image = render_to_image(&ctx, &scene, &camera, (200, 200)).unwrap();
    save_for_inspection(&image, "textured-quad.png");
    let dominant = |x: u32, y: u32| {
        let p = image.get_pixel(x, y);
        [p[0] > 100, p[1] > 100, p[2] > 100]
    };
    assert_eq!(dominant(70, 70), [true, false, false], "top-left is red");
    assert_eq!(
        dominant(130, 70),
        [false, true, false],
        "top-right is green"
    );
    assert_eq!(
        dominant(70, 130),
        [false, false, true],
        "bottom-left is blue"
    );
    assert_eq!(
        dominant(130, 130),
        [true, true, true],
        "bottom-right is white"
    );
}

#[test]
fn read_back_of_an_odd_width_keeps_rows_straight() {
    let Some(ctx) = gpu("read_back_of_an_odd_width_keeps_rows_straight") else {
        return;
    };
    let mesh = sphere(Vec3::ZERO, 10.0, 32, 48);
    let camera = Camera::preset(
        ViewPreset::Front,
        mesh.bounds().unwrap(),
        Projection::Orthographic,
    );
    let scene = scene_of(mesh, MeshStyle::default());
    // 333 * 4 = 1332 bytes a row: not a multiple of 256, so the copy is padded.
    let image = render_to_image(&ctx, &scene, &camera, (333, 97)).unwrap();
    assert_eq!(image.dimensions(), (333, 97));
    // A front orthographic sphere is a disc centred in every row: a wrong row pitch would shear it.
    for y in [20, 48, 75] {
        let row: Vec<u32> = foreground(&image, 8)
            .into_iter()
            .filter(|&(_, py)| py == y)
            .map(|(x, _)| x)
            .collect();
        let (lo, hi) = (row[0], row[row.len() - 1]);
        let mid = (lo + hi + 1) as f32 / 2.0;
        assert!((mid - 166.5).abs() <= 1.0, "row {y} spans {lo}..{hi}");
    }
}

#[test]
fn open_surface_is_lit_from_behind_too() {
    let Some(ctx) = gpu("open_surface_is_lit_from_behind_too") else {
        return;
    };
    let quad = textured_quad();
    let bounds = quad.bounds().unwrap();
    let scene = scene_of(quad, MeshStyle::default());
    let mut front = Camera::front(bounds);
    front.pitch_rad = 0.2;
    let mut back = front;
    back.yaw_rad = std::f32::consts::PI;
    let a = render_to_image(&ctx, &scene, &front, (64, 64)).unwrap();
    let b = render_to_image(&ctx, &scene, &back, (64, 64)).unwrap();
    let (pa, pb) = (a.get_pixel(32, 32), b.get_pixel(32, 32));
    for c in 0..3 {
        assert!(pa[c].abs_diff(pb[c]) <= 3, "front {pa:?} vs back {pb:?}");
    }
    assert!(pb[0] > 120, "the back side is lit, not black: {pb:?}");
}

#[test]
fn update_positions_moves_the_mesh_without_a_new_upload() {
    let Some(ctx) = gpu("update_positions_moves_the_mesh_without_a_new_upload") else {
        return;
    };
    let mesh = sphere(Vec3::ZERO, 10.0, 24, 32);
    let camera = Camera::preset(
        ViewPreset::Front,
        (Vec3::splat(-30.0), Vec3::splat(30.0)),
        Projection::Orthographic,
    );
    let scene = scene_of(mesh.clone(), MeshStyle::default());
    let target = OffscreenTarget::new(&ctx.device, (128, 128), ctx.msaa_samples()).unwrap();
    let mut renderer = SceneRenderer::new(&ctx.device, target.sample_count());
    let frame = |renderer: &mut SceneRenderer| {
        let mut encoder = ctx.device.create_command_encoder(&Default::default());
        renderer
            .draw(
                &ctx.device,
                &ctx.queue,
                &mut encoder,
                &target,
                &scene,
                &camera,
            )
            .unwrap();
        ctx.queue.submit([encoder.finish()]);
        target.read_rgba(&ctx.device, &ctx.queue).unwrap()
    };
    let before = centroid(&foreground(&frame(&mut renderer), 8));
    let moved: Vec<Vec3> = mesh.positions.iter().map(|p| *p + Vec3::X * 15.0).collect();
    renderer
        .update_positions(&ctx.queue, "mesh", &moved)
        .unwrap();
    let after = centroid(&foreground(&frame(&mut renderer), 8));
    // 15 world units in a view 30 * 1.08 units wide at 128 px: about 30 px to the right.
    let shift = after - before;
    assert!(
        (shift.x - 29.6).abs() < 2.0 && shift.y.abs() < 1.0,
        "shift {shift}"
    );
    assert!(renderer
        .update_positions(&ctx.queue, "mesh", &moved[1..])
        .is_err());
    assert!(renderer
        .update_positions(&ctx.queue, "nope", &moved)
        .is_err());
}

#[test]
fn vertex_colours_and_translucency_show() {
    let Some(ctx) = gpu("vertex_colours_and_translucency_show") else {
        return;
    };
    let mut coloured = sphere(Vec3::ZERO, 10.0, 24, 32);
    coloured.colors = Some(vec![Vec3::new(0.0, 0.0, 1.0); coloured.vertex_count()]);
    let bounds = coloured.bounds().unwrap();
    let camera = Camera::preset(ViewPreset::Front, bounds, Projection::Orthographic);
    let style = MeshStyle {
        surface: Surface::VertexColored,
        ..Default::default()
    };
    let mut scene = scene_of(coloured, style);
    let image = render_to_image(&ctx, &scene, &camera, (64, 64)).unwrap();
    let p = image.get_pixel(32, 32);
    assert!(p[2] > 150 && p[0] < 40 && p[1] < 40, "blue sphere: {p:?}");
    // A red translucent plane in front lets the blue through.
    let mut plane = textured_quad();
    plane.map_positions(|p| p * 20.0 + Vec3::Z * 15.0);
    scene.meshes.push(SceneMesh::new(
        "plane",
        Arc::new(plane),
        MeshStyle {
            surface: Surface::Shaded([1.0, 0.0, 0.0, 1.0]),
            alpha: 0.5,
            wireframe: None,
        },
    ));
    let image = render_to_image(&ctx, &scene, &camera, (64, 64)).unwrap();
    let p = image.get_pixel(32, 32);
    assert!(p[0] > 100 && p[2] > 100, "red over blue blends: {p:?}");
}

#[test]
fn overlays_hide_behind_surfaces_unless_drawn_on_top() {
    let Some(ctx) = gpu("overlays_hide_behind_surfaces_unless_drawn_on_top") else {
        return;
    };
    let mesh = sphere(Vec3::ZERO, 10.0, 32, 48);
    let camera = Camera::preset(
        ViewPreset::Front,
        (Vec3::splat(-12.0), Vec3::splat(12.0)),
        Projection::Orthographic,
    );
    let size = (160, 160);
    let behind_hidden = Vec3::new(-4.0, -4.0, -11.0);
    let behind_shown = Vec3::new(4.0, -4.0, -11.0);
    let line_y = 5.0;
    let mut scene = scene_of(mesh, MeshStyle::default());
    scene.points.push(PointSet {
        positions: vec![behind_hidden],
        color: [1.0, 0.0, 0.0, 1.0],
        size_px: 9.0,
        depth: Depth::Occluded,
    });
    scene.points.push(PointSet {
        positions: vec![behind_shown],
        color: [0.0, 1.0, 0.0, 1.0],
        size_px: 9.0,
        depth: Depth::OnTop,
    });
    scene.lines.push(facefit::render::LineSet {
        segments: vec![[
            Vec3::new(-11.0, line_y, -11.0),
            Vec3::new(11.0, line_y, -11.0),
        ]],
        color: [1.0, 1.0, 0.0, 1.0],
        width_px: 4.0,
        depth: Depth::OnTop,
    });
    let image = render_to_image(&ctx, &scene, &camera, size).unwrap();
    save_for_inspection(&image, "overlays.png");
    let at = |p: Vec3| {
        let px = camera.project(p, size).unwrap();
        *image.get_pixel(px.x as u32, px.y as u32)
    };
    let hidden = at(behind_hidden);
    assert!(
        hidden[0].abs_diff(hidden[1]) < 40,
        "the occluded red marker must not show through the sphere: {hidden:?}"
    );
    let shown = at(behind_shown);
    assert!(shown[1] > 200 && shown[0] < 60, "on-top marker: {shown:?}");
    let line = at(Vec3::new(0.0, line_y, -11.0));
    assert!(
        line[0] > 200 && line[1] > 200 && line[2] < 60,
        "on-top line: {line:?}"
    );
    // The line is about 4 px thick: 4 px above it is sphere, not line.
    let px = camera.project(Vec3::new(0.0, line_y, -11.0), size).unwrap();
    let off = image.get_pixel(px.x as u32, px.y as u32 - 5);
    assert!(off[2] > 100, "4 px line is not much wider: {off:?}");
}

#[test]
fn wireframe_overlay_draws_the_edges_over_the_surface() {
    let Some(ctx) = gpu("wireframe_overlay_draws_the_edges_over_the_surface") else {
        return;
    };
    let mesh = sphere(Vec3::ZERO, 10.0, 12, 16);
    let camera = Camera::three_quarter(mesh.bounds().unwrap());
    let plain = scene_of(mesh.clone(), MeshStyle::default());
    let wired = scene_of(
        mesh,
        MeshStyle {
            wireframe: Some([0.0, 0.0, 0.0, 1.0]),
            ..Default::default()
        },
    );
    let dark = |image: &RgbaImage| image.pixels().filter(|p| p[0] < 40).count();
    let a = render_to_image(&ctx, &plain, &camera, (128, 128)).unwrap();
    let b = render_to_image(&ctx, &wired, &camera, (128, 128)).unwrap();
    save_for_inspection(&b, "wireframe.png");
    assert_eq!(dark(&a), 0);
    assert!(dark(&b) > 300, "only {} wire pixels", dark(&b));
}

#[test]
fn bad_meshes_and_sizes_are_errors_not_panics() {
    let Some(ctx) = gpu("bad_meshes_and_sizes_are_errors_not_panics") else {
        return;
    };
    let mut broken = textured_quad();
    broken.triangles.push([0, 1, 99]);
    let scene = scene_of(broken, MeshStyle::default());
    let camera = Camera::front((Vec3::splat(-1.0), Vec3::splat(1.0)));
    let err = render_to_image(&ctx, &scene, &camera, (32, 32)).unwrap_err();
    assert!(
        err.to_string().contains("mesh `mesh`") && err.to_string().contains("99"),
        "{err}"
    );
    let fine = scene_of(textured_quad(), MeshStyle::default());
    let err = render_to_image(&ctx, &fine, &camera, (0, 32)).unwrap_err();
    assert!(err.to_string().contains("0x32"), "{err}");
    let err = render_to_image(&ctx, &fine, &camera, (1 << 20, 4)).unwrap_err();
    assert!(err.to_string().contains("1 to"), "{err}");
}
