//! The adapted model's own texture: the scan's colour baked into the generic's UV layout, measured by
//! `texture_fidelity` (DESIGN §5), on the real Lee Perry-Smith scan (skipped with a notice when
//! `../shared/data` is absent), on vertex colours and on a scan without colour.

use std::path::{Path, PathBuf};

use facefit::adapt::bake::{bake_albedo, BAKE_REACH_IOD, DEFAULT_TEXTURE_SIZE};
use facefit::adapt::fidelity::{texture_fidelity, TextureFidelity};
use facefit::adapt::report::{adapted_albedo, build_report};
use facefit::adapt::texture::{ScanColour, Texels};
use facefit::adapt::{self, AdaptOptions, Adapted, Method, TargetLandmarks};
use facefit::geom::bvh::MeshBvh;
use facefit::geom::TriMesh;
use facefit::io::landmarks::{LandmarksFile, LANDMARK_NAMES};
use facefit::model::FaceModel;
use glam::Vec3;

fn generic() -> FaceModel {
    facefit::model::folder::load_model(&facefit::cli::adapt::default_generic())
        .expect("the bundled generic loads")
}

fn fit(generic: &FaceModel, scan: &TriMesh, target: &TargetLandmarks, method: Method) -> Adapted {
    adapt::run(
        generic,
        scan,
        target,
        None,
        &AdaptOptions {
            method,
            ..Default::default()
        },
        &adapt::Control::none(),
    )
    .expect("the fit runs")
}

fn iod(adapted: &Adapted) -> f32 {
    adapt::keypoints::KeyPoints::from_landmarks(&adapted.stages.target_points).iod()
}

/// The figure for the model as facefit writes it (the bake) and as it was before the bake (Eq. 20's
/// per-vertex scan UVs into the scan's own texture).
fn baked_and_eq20(
    adapted: &Adapted,
    scan: &TriMesh,
    bvh: &MeshBvh,
    texture: &image::RgbaImage,
) -> (TextureFidelity, TextureFidelity) {
    let colour = ScanColour::of(scan, Some(texture)).expect("the scan has UVs");
    let iod = iod(adapted);
    let baked = bake_albedo(
        &adapted.model.skin,
        scan,
        bvh,
        &colour,
        DEFAULT_TEXTURE_SIZE,
        BAKE_REACH_IOD * iod,
        &adapt::Control::none(),
    )
    .unwrap();
    let skin = &adapted.model.skin;
    let baked_figure =
        texture_fidelity(skin, Texels::rgb(&baked.image), scan, bvh, &colour, iod).unwrap();
    let mut eq20 = skin.clone();
    eq20.uvs = adapted.stages.scan_uvs.clone();
    let eq20_figure =
        texture_fidelity(&eq20, Texels::rgba(texture), scan, bvh, &colour, iod).unwrap();
    (baked_figure, eq20_figure)
}

fn lee_perry_smith() -> Option<(TriMesh, image::RgbaImage, TargetLandmarks)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data/lee-perry-smith");
    let path = dir.join("head.obj");
    if !path.is_file() {
        println!("skipped: {} is absent", path.display());
        return None;
    }
    let loaded = facefit::io::mesh::load_mesh(&path).unwrap();
    let texture =
        facefit::io::image::load_texture(loaded.texture.as_ref().expect("head.mtl names its map"))
            .unwrap();
    let landmarks_path: PathBuf =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/real/lee-perry-smith.landmarks.json");
    let file = LandmarksFile::load(&landmarks_path).unwrap();
    let target = facefit::cli::adapt::target_landmarks(&file, &landmarks_path).unwrap();
    Some((loaded.mesh, texture, target))
}

#[test]
fn the_bake_shows_the_real_scans_own_colour_in_both_modes() {
    let Some((scan, texture, target)) = lee_perry_smith() else {
        return;
    };
    let generic = generic();
    let bvh = MeshBvh::from_mesh(&scan);
    for method in [Method::Paper, Method::Refined] {
        let adapted = fit(&generic, &scan, &target, method);
        assert_eq!(
            adapted.model.skin.uvs, generic.skin.uvs,
            "the adapted skin keeps the generic's one-island layout"
        );
        let (baked, eq20) = baked_and_eq20(&adapted, &scan, &bvh, &texture);
        println!("{method:?}: baked {baked:?}, Eq. 20 UVs {eq20:?}");
        assert!(baked.compared > 15_000, "{baked:?}");
        assert!(baked.bad_fraction <= 0.005, "{method:?}: {baked:?}");
        assert!(baked.median <= 4.0, "{method:?}: {baked:?}");
        // The figure can fail: the per-vertex scan UVs of Eq. 20 tear at the atlas's seams.
        assert!(
            eq20.bad_fraction > baked.bad_fraction && eq20.median > baked.median,
            "{method:?}: Eq. 20 {eq20:?} vs bake {baked:?}"
        );
    }
}

/// A small synthetic scan with its six true landmarks as 3D points.
fn synthetic(seed: u64) -> (facefit::synth::SynthScan, TargetLandmarks) {
    synthetic_of(seed, facefit::synth::Family::default())
}

/// `synthetic` with the person drawn from `family`.
fn synthetic_of(
    seed: u64,
    family: facefit::synth::Family,
) -> (facefit::synth::SynthScan, TargetLandmarks) {
    let synth = facefit::synth::generate(&facefit::synth::SynthOptions {
        seed,
        triangles: 30_000,
        noise_mm: 0.05,
        holes: true,
        family,
        ..Default::default()
    });
    let points = LANDMARK_NAMES.map(|n| Vec3::from_array(synth.truth.landmarks3d[n]));
    (synth, TargetLandmarks::Points3d(points))
}

#[test]
fn vertex_colours_bake_like_the_texture_they_were_read_from() {
    let (synth, target) = synthetic(4);
    let texture = image::DynamicImage::ImageRgb8(synth.reflectance.clone()).to_rgba8();
    let mut coloured = synth.scan.clone();
    let by_texture = ScanColour::of(&synth.scan, Some(&texture)).unwrap();
    let colors: Vec<Vec3> = (0..coloured.positions.len() as u32)
        .map(|v| by_texture.at([v, v, v], [1.0, 0.0, 0.0]) / 255.0)
        .collect();
    coloured.colors = Some(colors);
    coloured.uvs = None;
    let generic = generic();
    let adapted = fit(&generic, &coloured, &target, Method::Refined);
    let bvh = MeshBvh::from_mesh(&coloured);
    let mut report = build_report(&adapted, Method::Refined, &bvh, Some("mm"));
    let albedo = adapted_albedo(
        &adapted,
        &mut report,
        &coloured,
        &bvh,
        None,
        &generic,
        1024,
        &adapt::Control::none(),
    )
    .unwrap();
    let bake = report.texture_bake.as_ref().expect("a bake");
    assert_eq!(bake.source, "vertex_colors");
    let fidelity = report.texture_fidelity.as_ref().expect("a figure");
    println!("vertex colours: {bake:?} {fidelity:?}");
    assert!(
        fidelity.bad_fraction <= 0.005 && fidelity.median <= 4.0,
        "{fidelity:?}"
    );
    // The same fit baked from the texture the colours came from looks the same.
    let mut textured = synth.scan.clone();
    textured.colors = None;
    let by_texture = ScanColour::of(&textured, Some(&texture)).unwrap();
    let from_texture = bake_albedo(
        &adapted.model.skin,
        &textured,
        &MeshBvh::from_mesh(&textured),
        &by_texture,
        1024,
        BAKE_REACH_IOD * report.iod as f32,
        &adapt::Control::none(),
    )
    .unwrap();
    let mean_difference = albedo
        .pixels()
        .zip(from_texture.image.pixels())
        .map(|(a, b)| {
            (0..3)
                .map(|k| (a[k] as f64 - b[k] as f64).abs())
                .sum::<f64>()
                / 3.0
        })
        .sum::<f64>()
        / (1024.0 * 1024.0);
    assert!(mean_difference < 4.0, "mean difference {mean_difference}");
}

#[test]
fn a_scan_without_colour_keeps_the_generics_albedo_not_black() {
    let (synth, target) = synthetic(2);
    let mut bare = synth.scan.clone();
    bare.uvs = None;
    bare.colors = None;
    let generic = generic();
    let adapted = fit(&generic, &bare, &target, Method::Paper);
    let bvh = MeshBvh::from_mesh(&bare);
    let mut report = build_report(&adapted, Method::Paper, &bvh, None);
    let albedo = adapted_albedo(
        &adapted,
        &mut report,
        &bare,
        &bvh,
        None,
        &generic,
        DEFAULT_TEXTURE_SIZE,
        &adapt::Control::none(),
    )
    .unwrap();
    let own = facefit::io::image::load_image(generic.texture.as_ref().unwrap()).unwrap();
    assert_eq!(albedo, image::DynamicImage::ImageRgba8(own).to_rgb8());
    assert!(report.texture_fidelity.is_none() && report.texture_bake.is_none());
    assert!(
        report.warnings.iter().any(|w| w.contains("no colour")),
        "{:?}",
        report.warnings
    );
    // Skin-toned: far from black on average.
    let mean: f64 =
        albedo.pixels().map(|p| p[0] as f64).sum::<f64>() / albedo.pixels().len() as f64;
    assert!(mean > 100.0, "mean red {mean}");
}

#[test]
fn holes_are_filled_and_reported() {
    // The uniform family's person 3, on which the dark-texel bound was measured: on the realistic
    // person 3 the frontal photo grazes more of the sides of the head, and 569 texels there read its
    // dark silhouette (not the fill, which this checks).
    let (synth, target) = synthetic_of(3, facefit::synth::Family::Uniform);
    let texture = image::DynamicImage::ImageRgb8(synth.reflectance.clone()).to_rgba8();
    let generic = generic();
    let adapted = fit(&generic, &synth.scan, &target, Method::Paper);
    let bvh = MeshBvh::from_mesh(&synth.scan);
    let colour = ScanColour::of(&synth.scan, Some(&texture)).unwrap();
    let baked = bake_albedo(
        &adapted.model.skin,
        &synth.scan,
        &bvh,
        &colour,
        512,
        BAKE_REACH_IOD * iod(&adapted),
        &adapt::Control::none(),
    )
    .unwrap();
    // The skin reaches past the scan's ragged border and over its holes; a few per cent is filled.
    assert!(
        baked.filled_fraction > 0.005 && baked.filled_fraction < 0.4,
        "{}",
        baked.filled_fraction
    );
    // No texel is left at the background or black: filled ones take their neighbours' skin colours.
    let dark = baked
        .image
        .pixels()
        .filter(|p| p[0] < 40 && p[1] < 40 && p[2] < 40)
        .count();
    assert!(
        (dark as f64) < 0.002 * (512.0 * 512.0),
        "{dark} near-black texels"
    );
}

/// The stereo-rig case the bake exists for: a `--atlas two-view` scan, each half-face in its own
/// photo, seam down the midline. Eq. 20's per-vertex UVs interpolate across the gap between the
/// photos along the seam; the bake reads every texel through its own scan triangle's UVs.
#[test]
fn the_two_view_seam_is_gone_from_the_bake_in_both_modes() {
    let synth = facefit::synth::generate(&facefit::synth::SynthOptions {
        seed: 4,
        triangles: 60_000,
        atlas: facefit::synth::Atlas::TwoView,
        ..Default::default()
    });
    let points = LANDMARK_NAMES.map(|n| Vec3::from_array(synth.truth.landmarks3d[n]));
    let target = TargetLandmarks::Points3d(points);
    let texture = image::DynamicImage::ImageRgb8(synth.reflectance.clone()).to_rgba8();
    let generic = generic();
    let bvh = MeshBvh::from_mesh(&synth.scan);
    for method in [Method::Paper, Method::Refined] {
        let adapted = fit(&generic, &synth.scan, &target, method);
        let (baked, eq20) = baked_and_eq20(&adapted, &synth.scan, &bvh, &texture);
        println!("two-view {method:?}: baked {baked:?}, Eq. 20 UVs {eq20:?}");
        assert!(baked.compared > 15_000, "{baked:?}");
        assert!(baked.bad_fraction <= 0.005, "{method:?}: {baked:?}");
        assert!(baked.median <= 4.0, "{method:?}: {baked:?}");
        assert!(
            eq20.bad_fraction > 2.0 * baked.bad_fraction.max(0.001),
            "{method:?}: the seam should show in Eq. 20's UVs: {eq20:?} vs bake {baked:?}"
        );
    }
}
