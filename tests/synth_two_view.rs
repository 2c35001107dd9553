//! `facefit synth --atlas two-view`: the reflectance image holds two photos side by side (the subject's
//! right half on the left, the left half on the right), each half-face one UV island with per-corner
//! UVs at the midline seam, landmarks on their own island, and `facefit adapt` fits such a scan.

use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;
use std::sync::OnceLock;

use facefit::adapt::landmarks::locate_pixels;
use facefit::geom::TriMesh;
use facefit::io::landmarks::LANDMARK_NAMES;
use facefit::synth::reflectance::BACKGROUND;
use facefit::synth::{generate, Atlas, SynthOptions, SynthScan};
use glam::{Vec2, Vec3};
use image::RgbImage;

const SEED: u64 = 6;

fn scan(atlas: Atlas) -> &'static SynthScan {
    static SINGLE: OnceLock<SynthScan> = OnceLock::new();
    static TWO: OnceLock<SynthScan> = OnceLock::new();
    let cell = match atlas {
        Atlas::Single => &SINGLE,
        Atlas::TwoView => &TWO,
    };
    cell.get_or_init(|| {
        generate(&SynthOptions {
            seed: SEED,
            triangles: 20_000,
            atlas,
            ..SynthOptions::default()
        })
    })
}

/// The pixel of a texture coordinate on an image of `size` (DESIGN §2).
fn pixel(uv: Vec2, size: (u32, u32)) -> Vec2 {
    Vec2::new(uv.x * size.0 as f32, (1.0 - uv.y) * size.1 as f32)
}

/// Nearest-pixel colour at a texture coordinate.
fn colour_at(image: &RgbImage, uv: Vec2) -> [u8; 3] {
    let p = pixel(uv, image.dimensions());
    let x = (p.x.max(0.0) as u32).min(image.width() - 1);
    let y = (p.y.max(0.0) as u32).min(image.height() - 1);
    image.get_pixel(x, y).0
}

/// The largest distance in pixels between two UV corners of triangle `t`.
fn uv_spread_px(mesh: &TriMesh, uvs: &[Vec2], t: usize, size: (u32, u32)) -> f32 {
    let [a, b, c] = mesh.triangles[t].map(|v| pixel(uvs[v as usize], size));
    a.distance(b).max(b.distance(c)).max(c.distance(a))
}

/// Connected pieces of the triangles, joined through shared (UV-split) vertex indices.
fn islands(mesh: &TriMesh) -> Vec<Vec<usize>> {
    let mut parent: Vec<usize> = (0..mesh.positions.len()).collect();
    fn find(parent: &mut [usize], mut v: usize) -> usize {
        while parent[v] != v {
            parent[v] = parent[parent[v]];
            v = parent[v];
        }
        v
    }
    for &[a, b, c] in &mesh.triangles {
        for (x, y) in [(a, b), (b, c)] {
            let (rx, ry) = (find(&mut parent, x as usize), find(&mut parent, y as usize));
            parent[rx] = ry;
        }
    }
    let mut pieces: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
    for (t, tri) in mesh.triangles.iter().enumerate() {
        pieces
            .entry(find(&mut parent, tri[0] as usize))
            .or_default()
            .push(t);
    }
    pieces.into_values().collect()
}

#[test]
fn the_atlas_has_two_islands_split_at_the_midline_with_per_corner_uvs() {
    let two = scan(Atlas::TwoView);
    let single = scan(Atlas::Single);
    let size = two.reflectance.dimensions();
    assert_eq!(size, single.reflectance.dimensions(), "same image size");
    let mesh = &two.scan;
    let uvs = mesh.uvs.as_ref().unwrap();
    let source = mesh
        .source_vertex
        .as_ref()
        .expect("seam vertices are split");
    // The same triangles as the single atlas once split vertices map back.
    let remapped: Vec<[u32; 3]> = mesh
        .triangles
        .iter()
        .map(|t| t.map(|v| source[v as usize]))
        .collect();
    assert_eq!(remapped, single.scan.triangles);
    let file_vertices = single.scan.positions.len();
    let seam = mesh.positions.len() - file_vertices;
    assert!(seam > 20, "{seam} seam vertices");

    // Two islands: the subject's right in the left half of the image, the left in the right half.
    let pieces = islands(mesh);
    assert_eq!(
        pieces.len(),
        2,
        "{:?}",
        pieces.iter().map(Vec::len).collect::<Vec<_>>()
    );
    let half = |t: usize| uvs[mesh.triangles[t][0] as usize].x < 0.5;
    for piece in &pieces {
        let left_of_image = half(piece[0]);
        assert!(piece.iter().all(|&t| half(t) == left_of_image));
        assert!(piece.len() > mesh.triangles.len() / 3, "{}", piece.len());
    }

    // Per-corner UVs keep every triangle compact in the image, as compact as in the single atlas…
    let worst = |m: &TriMesh, uvs: &[Vec2]| {
        (0..m.triangles.len())
            .map(|t| uv_spread_px(m, uvs, t, size))
            .fold(0.0f32, f32::max)
    };
    let worst_single = worst(&single.scan, single.scan.uvs.as_ref().unwrap());
    let worst_two = worst(mesh, uvs);
    assert!(
        worst_two < 1.5 * worst_single + 2.0 && worst_two < 15.0,
        "{worst_two} px vs {worst_single} px in the single atlas"
    );
    // …while one UV per position (the first each vertex got) stretches the seam's triangles across
    // the gap between the photos, where a naive interpolation samples the background: a dark band.
    let naive: Vec<Vec2> = (0..mesh.positions.len())
        .map(|v| uvs[source[v] as usize])
        .collect();
    let mut across = 0;
    let mut dark = 0;
    for (t, tri) in mesh.triangles.iter().enumerate() {
        if tri.iter().any(|&v| v as usize >= file_vertices) {
            across += 1;
            assert!(uv_spread_px(mesh, &naive, t, size) > 20.0);
            let centre = tri.iter().map(|&v| naive[v as usize]).sum::<Vec2>() / 3.0;
            if colour_at(&two.reflectance, centre) == BACKGROUND {
                dark += 1;
            }
        }
    }
    assert!(across >= seam, "{across} triangles use split corners");
    assert!(
        dark * 2 > across,
        "{dark} of {across} naive seam triangles on background"
    );
}

#[test]
fn the_landmarks_lie_on_their_own_island_and_on_the_face() {
    let two = scan(Atlas::TwoView);
    let (w, h) = two.reflectance.dimensions();
    let image = two.landmarks.image.as_ref().unwrap();
    assert_eq!((image.width, image.height), (w, h));
    assert_eq!(two.truth.landmarks_px, two.landmarks.pixels);
    let mut pixels = [Vec2::ZERO; 6];
    for (i, name) in LANDMARK_NAMES.iter().enumerate() {
        let p = Vec2::from_array(two.landmarks.pixels[*name]);
        pixels[i] = p;
        // The subject's right side is photographed from the right: the image's left half.
        let on_left_photo = name.starts_with("right") || *name == "mouth_right";
        assert_eq!(p.x < w as f32 / 2.0, on_left_photo, "{name} at {p}");
        assert_ne!(
            two.reflectance.get_pixel(p.x as u32, p.y as u32).0,
            BACKGROUND,
            "{name} at {p} is on the background"
        );
    }
    // Through the scan's UV chart each pixel comes back to its 3D landmark.
    let located = locate_pixels(&two.scan, &pixels, (w, h), Vec3::Z).unwrap();
    for (i, name) in LANDMARK_NAMES.iter().enumerate() {
        let truth = Vec3::from_array(two.truth.landmarks3d[*name]);
        let d = located[i].position.distance(truth);
        assert!(d < 0.5, "{name}: {d} mm from the truth");
        assert_eq!(located[i].candidates, 1, "{name}");
    }
}

#[test]
fn the_two_view_colours_are_the_single_atlas_colours() {
    let two = scan(Atlas::TwoView);
    let single = scan(Atlas::Single);
    let two_uvs = two.scan.uvs.as_ref().unwrap();
    let single_uvs = single.scan.uvs.as_ref().unwrap();
    let source = two.scan.source_vertex.as_ref().unwrap();
    let normals = two.scan.compute_vertex_normals();
    let mut differences: Vec<f32> = Vec::new();
    // Every vertex (seam copies included) that both photos see well (within about 50° of the frontal
    // camera, so within about 80° of its own) against the same surface point in the frontal photo.
    for v in (0..two.scan.positions.len()).step_by(3) {
        if normals[v].z < 0.65 {
            continue;
        }
        let a = colour_at(&two.reflectance, two_uvs[v]);
        let b = colour_at(&single.reflectance, single_uvs[source[v] as usize]);
        if a == BACKGROUND || b == BACKGROUND {
            continue;
        }
        let d = (0..3)
            .map(|k| (f32::from(a[k]) - f32::from(b[k])).powi(2))
            .sum::<f32>()
            .sqrt();
        differences.push(d);
    }
    differences.sort_by(f32::total_cmp);
    let median = differences[differences.len() / 2];
    let p90 = differences[differences.len() * 9 / 10];
    assert!(differences.len() > 1000, "{}", differences.len());
    assert!(
        median < 6.0 && p90 < 25.0,
        "median {median}, 90th percentile {p90}"
    );
}

fn facefit(args: &[&str], extra: &[&Path]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_facefit"))
        .arg("--quiet")
        .args(args)
        .args(extra)
        .env_remove("FACEFIT_MAX_TRIANGLES")
        .output()
        .unwrap()
}

fn ok(run: &std::process::Output) {
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
}

#[test]
fn facefit_adapt_fits_a_two_view_scan_as_well_as_a_single_view_one() {
    let dir = tempfile::tempdir().unwrap();
    let mut errors = Vec::new();
    let mut albedo = Vec::new();
    for atlas in ["single", "two-view"] {
        let folder = dir.path().join(atlas);
        let seed = SEED.to_string();
        ok(&facefit(
            &[
                "synth",
                "--seed",
                &seed,
                "--triangles",
                "20000",
                "--atlas",
                atlas,
                // The person the mean bound was measured on (below).
                "--family",
                "uniform",
                "--out",
            ],
            &[&folder],
        ));
        let adapted = folder.join("adapted");
        let run = Command::new(env!("CARGO_BIN_EXE_facefit"))
            .args(["--quiet", "adapt", "--scan"])
            .arg(folder.join("scan.obj"))
            .arg("--landmarks")
            .arg(folder.join("landmarks.json"))
            .arg("--out")
            .arg(&adapted)
            .output()
            .unwrap();
        ok(&run);
        let eval = facefit(
            &["eval", "--adapted"],
            &[&adapted, Path::new("--truth"), &folder.join("truth.json")],
        );
        ok(&eval);
        let figures: serde_json::Value = serde_json::from_slice(&eval.stdout).unwrap();
        errors.push(figures["correspondence_rms_iod"].as_f64().unwrap());
        albedo.push(image::open(adapted.join("albedo.png")).unwrap().to_rgb8());
    }
    let (single, two) = (errors[0], errors[1]);
    assert!(
        two < single * 1.2 + 0.005,
        "two-view {two}, single {single}"
    );
    // Baked into the generic's seam-free layout, the two atlases give the same texture.
    assert_eq!(albedo[0].dimensions(), albedo[1].dimensions());
    // The photos disagree only where a camera sees the surface at a grazing angle (the sides of
    // the head), so most texels match and the mean stays small (6.0 of 255 on this seed of the
    // uniform family; the realistic person 6 shows more of its sides at a graze: median 0.3, mean
    // 13.9).
    let mut differences: Vec<f64> = albedo[0]
        .pixels()
        .zip(albedo[1].pixels())
        .map(|(a, b)| {
            (0..3)
                .map(|k| (f64::from(a[k]) - f64::from(b[k])).abs())
                .sum::<f64>()
                / 3.0
        })
        .collect();
    let mean = differences.iter().sum::<f64>() / differences.len() as f64;
    differences.sort_by(f64::total_cmp);
    let median = differences[differences.len() / 2];
    println!("albedo difference: median {median}, mean {mean} of 255");
    assert!(
        median < 2.0 && mean < 7.0,
        "albedo difference: median {median}, mean {mean} of 255"
    );
}
