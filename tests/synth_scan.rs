//! `facefit synth`'s promises (issue 3 items 6 and 8): deterministic per seed, the requested density, truth
//! on the scan surface, landmarks on the face in the image, units and pose as asked.

use std::collections::{BTreeMap, HashMap};

use facefit::geom::bvh::MeshBvh;
use facefit::geom::TriMesh;
use facefit::io::landmarks::{LandmarksFile, LANDMARK_NAMES};
use facefit::synth::reflectance::BACKGROUND;
use facefit::synth::{generate, write_scan, Pose, SynthOptions, SynthScan, Truth, Units};
use glam::{Mat4, Vec3};

fn options(seed: u64) -> SynthOptions {
    SynthOptions {
        seed,
        ..Default::default()
    }
}

/// The truth's named points and correspondences, as points.
fn truth_points(truth: &Truth) -> Vec<Vec3> {
    truth
        .landmarks3d
        .values()
        .chain(truth.evaluation_points.values())
        .chain(&truth.correspondence)
        .map(|&p| Vec3::from_array(p))
        .collect()
}

/// Number of boundary loops (connected pieces of the graph of edges used by one triangle only).
fn boundary_loops(mesh: &TriMesh) -> usize {
    let mut uses: BTreeMap<(u32, u32), u32> = BTreeMap::new();
    for &[a, b, c] in &mesh.triangles {
        for (x, y) in [(a, b), (b, c), (c, a)] {
            *uses.entry((x.min(y), x.max(y))).or_default() += 1;
        }
    }
    let mut parent: HashMap<u32, u32> = HashMap::new();
    fn find(parent: &mut HashMap<u32, u32>, v: u32) -> u32 {
        let p = *parent.entry(v).or_insert(v);
        if p == v {
            return v;
        }
        let r = find(parent, p);
        parent.insert(v, r);
        r
    }
    for (&(a, b), &n) in &uses {
        if n == 1 {
            let (ra, rb) = (find(&mut parent, a), find(&mut parent, b));
            if ra != rb {
                parent.insert(ra, rb);
            }
        }
    }
    let vertices: Vec<u32> = parent.keys().copied().collect();
    let mut roots: Vec<u32> = vertices.into_iter().map(|v| find(&mut parent, v)).collect();
    roots.sort_unstable();
    roots.dedup();
    roots.len()
}

fn read_all(dir: &std::path::Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            (
                e.file_name().to_string_lossy().into_owned(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect()
}

#[test]
fn the_same_seed_writes_the_same_bytes_and_another_seed_another_person() {
    let opts = SynthOptions {
        seed: 3,
        triangles: 20_000,
        noise_mm: 0.3,
        holes: true,
        pose: Pose::Random,
        ..Default::default()
    };
    let (d1, d2) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    write_scan(d1.path(), &generate(&opts)).unwrap();
    write_scan(d2.path(), &generate(&opts)).unwrap();
    let (f1, f2) = (read_all(d1.path()), read_all(d2.path()));
    let names: Vec<&str> = f1.keys().map(String::as_str).collect();
    assert_eq!(
        names,
        [
            "landmarks.json",
            "reflectance.png",
            "scan.mtl",
            "scan.obj",
            "truth.json",
            "truth_surface.obj"
        ]
    );
    assert!(f1 == f2, "two runs with seed 3 wrote different bytes");

    let other = generate(&SynthOptions {
        seed: 4,
        ..opts.clone()
    });
    let same = generate(&opts);
    assert_ne!(other.person, same.person);
    assert_ne!(other.truth.landmarks3d, same.truth.landmarks3d);
    assert_ne!(other.reflectance, same.reflectance);
}

#[test]
fn the_triangle_count_is_the_requested_one_within_five_percent() {
    for (triangles, holes) in [
        (10_000, false),
        (10_000, true),
        (120_000, true),
        (250_000, false),
    ] {
        let scan = generate(&SynthOptions {
            seed: 8,
            triangles,
            holes,
            ..Default::default()
        });
        let got = scan.scan.triangle_count() as f64;
        assert!(
            (got / triangles as f64 - 1.0).abs() <= 0.05,
            "{got} triangles for {triangles} requested (holes {holes})"
        );
        let stats = scan.scan.validate().unwrap();
        assert_eq!(stats.unused_vertices, 0);
        // The face family's chart folds on the neck below the chin, where a few sampled triangles have
        // (near) zero area; they are kept (the scan stays watertight there) and are rare.
        assert!(
            stats.degenerate_triangles * 2_000 <= scan.scan.triangle_count(),
            "{} degenerate triangles",
            stats.degenerate_triangles
        );
    }
}

#[test]
fn truth_points_lie_on_the_noise_free_scan() {
    let t: usize = std::env::var("TRIS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(120_000);
    let scan = generate(&SynthOptions {
        triangles: t,
        ..options(1)
    });
    let iod = scan.truth.iod().unwrap();
    assert!((50.0..80.0).contains(&iod), "IOD {iod} mm");
    let bvh = MeshBvh::from_mesh(&scan.scan);
    let points = truth_points(&scan.truth);
    assert!(points.len() >= 6 + 9);
    let worst = points
        .iter()
        .map(|&p| bvh.closest_point(p).map_or(f32::INFINITY, |c| c.distance))
        .fold(0.0f32, f32::max);
    assert!(
        worst <= 1e-3 * iod,
        "a truth point is {worst} mm off the scan (IOD {iod} mm)"
    );
}

#[test]
fn noise_moves_the_scan_off_the_truth_surface_by_about_sigma() {
    let scan = generate(&SynthOptions {
        seed: 2,
        noise_mm: 0.5,
        ..Default::default()
    });
    let bvh = MeshBvh::from_mesh(&scan.truth_surface);
    let d: Vec<f32> = scan
        .scan
        .positions
        .iter()
        .step_by(7)
        .map(|&p| bvh.closest_point(p).unwrap().distance)
        .collect();
    let rms = (d.iter().map(|d| d * d).sum::<f32>() / d.len() as f32).sqrt();
    assert!(
        (0.4..0.55).contains(&rms),
        "RMS distance {rms} mm for σ 0.5 mm"
    );
}

#[test]
fn landmark_pixels_land_on_the_face_in_the_image_in_order() {
    let scan = generate(&options(5));
    let image = &scan.reflectance;
    assert_eq!(image.dimensions(), (640, 480));
    let px = |name: &str| scan.landmarks.pixels[name];
    for name in LANDMARK_NAMES {
        let [x, y] = px(name);
        assert!(
            x >= 0.0 && y >= 0.0 && x < 640.0 && y < 480.0,
            "{name} at {x}, {y}"
        );
        assert_ne!(
            image.get_pixel(x as u32, y as u32).0,
            BACKGROUND,
            "{name} is on the background"
        );
        assert_eq!(scan.truth.landmarks_px[name], px(name));
    }
    // The subject's right eye appears on the left of a frontal image (DESIGN §2).
    let xs: Vec<f32> = LANDMARK_NAMES[..4].iter().map(|n| px(n)[0]).collect();
    assert!(xs.windows(2).all(|w| w[0] < w[1]), "{xs:?}");
    assert!(px("mouth_right")[0] < px("mouth_left")[0]);
    assert!(
        px("mouth_left")[1] > px("left_eye_outer")[1],
        "the mouth is below the eyes"
    );
    // The image's corners are background: the face is framed.
    assert_eq!(image.get_pixel(0, 0).0, BACKGROUND);
    // The UVs are the vertices' projections into the image: all inside it.
    let uvs = scan.scan.uvs.as_ref().unwrap();
    assert!(uvs
        .iter()
        .all(|uv| (0.0..=1.0).contains(&uv.x) && (0.0..=1.0).contains(&uv.y)));
}

#[test]
fn metres_are_millimetres_over_a_thousand() {
    let mm = generate(&SynthOptions {
        seed: 6,
        triangles: 10_000,
        ..Default::default()
    });
    let m = generate(&SynthOptions {
        seed: 6,
        triangles: 10_000,
        units: Units::M,
        ..Default::default()
    });
    assert_eq!(mm.scan.triangles, m.scan.triangles);
    for (a, b) in mm.scan.positions.iter().zip(&m.scan.positions) {
        assert!((*a / 1000.0 - *b).length() < 1e-6, "{a} mm vs {b} m");
    }
    assert!((mm.truth.iod().unwrap() / 1000.0 - m.truth.iod().unwrap()).abs() < 1e-6);
    assert_eq!(m.truth.units, "m");
    let dir = tempfile::tempdir().unwrap();
    write_scan(dir.path(), &m).unwrap();
    let obj = std::fs::read_to_string(dir.path().join("scan.obj")).unwrap();
    let header: Vec<&str> = obj.lines().take_while(|l| l.starts_with('#')).collect();
    assert!(header.contains(&"# units: m"), "{header:?}");
}

#[test]
fn a_random_pose_is_a_rigid_motion_of_the_frontal_scan() {
    let frontal = generate(&SynthOptions {
        seed: 7,
        triangles: 10_000,
        holes: true,
        noise_mm: 0.2,
        ..Default::default()
    });
    let posed = generate(&SynthOptions {
        seed: 7,
        triangles: 10_000,
        holes: true,
        noise_mm: 0.2,
        pose: Pose::Random,
        ..Default::default()
    });
    assert_eq!(frontal.scan.triangles, posed.scan.triangles);
    assert_eq!(frontal.scan.uvs, posed.scan.uvs);
    assert_eq!(frontal.reflectance, posed.reflectance);
    let m: Mat4 = posed.truth.scan_from_generic();
    // Rigid: an orthonormal rotation part and a visible motion.
    let r = glam::Mat3::from_mat4(m);
    assert!(r.abs_diff_eq(r.inverse().transpose(), 1e-5));
    assert!((r.determinant() - 1.0).abs() < 1e-5);
    assert!(m.w_axis.truncate().length() > 1.0 || (r.x_axis - Vec3::X).length() > 1e-2);
    for (a, b) in frontal.scan.positions.iter().zip(&posed.scan.positions) {
        assert!((m.transform_point3(*a) - *b).length() < 1e-3);
    }
    for (name, p) in &frontal.truth.landmarks3d {
        let q = Vec3::from_array(posed.truth.landmarks3d[name]);
        assert!((m.transform_point3(Vec3::from_array(*p)) - q).length() < 1e-3);
    }
}

#[test]
fn holes_open_the_nostrils_the_chin_and_a_few_random_spots() {
    let whole = generate(&SynthOptions {
        seed: 9,
        triangles: 40_000,
        ..Default::default()
    });
    let holed = generate(&SynthOptions {
        seed: 9,
        triangles: 40_000,
        holes: true,
        ..Default::default()
    });
    assert_eq!(
        boundary_loops(&whole.scan),
        1,
        "a hole-free scan has its border only"
    );
    // The border (with the chin cut), two nostrils, and at least three random holes.
    let loops = boundary_loops(&holed.scan);
    assert!(loops >= 6, "{loops} boundary loops");
    // Under the chin: the skin that faces down below the mouth is gone.
    let mouth_y = holed.truth.landmarks3d["mouth_left"][1];
    let under_chin = |scan: &SynthScan| {
        let m = &scan.scan;
        (0..m.triangle_count())
            .filter(|&t| {
                let [a, b, c] = m.corners(t);
                m.triangle_normal_scaled(t).normalize().y < -0.7
                    && (a.y + b.y + c.y) / 3.0 < mouth_y - 25.0
            })
            .count()
    };
    assert!(under_chin(&whole) > 200, "{}", under_chin(&whole));
    assert_eq!(under_chin(&holed), 0);
}

#[test]
fn the_written_files_load_back() {
    let scan = generate(&SynthOptions {
        seed: 11,
        triangles: 10_000,
        ..Default::default()
    });
    let dir = tempfile::tempdir().unwrap();
    write_scan(dir.path(), &scan).unwrap();
    let truth = Truth::load(&dir.path().join("truth.json")).unwrap();
    assert_eq!(truth, scan.truth);
    assert_eq!(truth.truth_surface, "truth_surface.obj");
    let landmarks = LandmarksFile::load(&dir.path().join("landmarks.json")).unwrap();
    assert_eq!(landmarks, scan.landmarks);
    assert!(landmarks.points3d.is_empty());
    let image = landmarks.image.unwrap();
    assert_eq!(
        (image.path.as_str(), image.width, image.height),
        ("reflectance.png", 640, 480)
    );
    let png = image::open(dir.path().join("reflectance.png"))
        .unwrap()
        .to_rgb8();
    assert_eq!(png, scan.reflectance);
    let mtl = std::fs::read_to_string(dir.path().join("scan.mtl")).unwrap();
    assert!(mtl.contains("map_Kd reflectance.png"));
}
