//! The generic control model (issue 3 items 3–5 and 8): counts, symmetry, manifoldness, angle bounds,
//! landmarks and evaluation points on the skin, muscles on skull and skin, tissue depths, and the
//! bundled folder (reload, byte-for-byte rebuild, clear errors for broken folders).

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use facefit::geom::bvh::MeshBvh;
use facefit::geom::quality::{topology, triangle_angles_deg};
use facefit::io::landmarks::LANDMARK_NAMES;
use facefit::io::rig::Muscle;
use facefit::model::build::skull::{depth_chart, TISSUE_DEPTHS};
use facefit::model::build::EVALUATION_POINTS;
use facefit::model::shape::{FaceParams, FaceShape};
use facefit::model::{build_generic, load_model, save_model, GenericBuild, ModelError};
use glam::Vec3;

fn generic() -> &'static GenericBuild {
    static BUILD: OnceLock<GenericBuild> = OnceLock::new();
    BUILD.get_or_init(build_generic)
}

fn assets() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/generic")
}

#[test]
fn the_skin_has_the_papers_size() {
    let skin = &generic().model.skin;
    assert!(
        (2500..=3500).contains(&skin.vertex_count()),
        "{} vertices",
        skin.vertex_count()
    );
    assert!(
        (5000..=6500).contains(&skin.triangle_count()),
        "{} triangles",
        skin.triangle_count()
    );
    assert_eq!(generic().model.rig.muscles.len(), 23);
    assert_eq!(generic().skin_chart.len(), skin.vertex_count());
}

#[test]
fn the_skin_is_mirror_symmetric() {
    let m = &generic().model;
    let mut seen = vec![false; m.skin.vertex_count()];
    for &[i, j] in &m.rig.mirror_pairs {
        let (a, b) = (m.skin.positions[i as usize], m.skin.positions[j as usize]);
        assert!(
            (a.x + b.x).abs() < 1e-4 && (a.y - b.y).abs() < 1e-4 && (a.z - b.z).abs() < 1e-4,
            "{i} {a} vs {j} {b}"
        );
        seen[i as usize] = true;
        seen[j as usize] = true;
    }
    assert!(seen.iter().all(|s| *s), "every vertex has a mirror partner");
}

#[test]
fn the_skin_is_a_manifold_facing_outward_with_three_holes() {
    let skin = &generic().model.skin;
    let topo = topology(&skin.triangles, skin.vertex_count());
    assert_eq!(topo.non_manifold_edges, 0);
    assert_eq!(topo.inconsistent_edges, 0);
    // The outer border, two eye openings and the mouth slit.
    assert_eq!(
        topo.boundary_loops.len(),
        4,
        "{:?}",
        topo.boundary_loops.iter().map(Vec::len).collect::<Vec<_>>()
    );
    // Outward: the front of the face (normals of triangles near the nose tip) points toward +z.
    let normals = skin.compute_vertex_normals();
    let tip = generic().model.rig.evaluation_points["pronasale"]
        .position(&skin.positions, &skin.triangles);
    let nearest = (0..skin.vertex_count())
        .min_by(|&a, &b| {
            skin.positions[a]
                .distance(tip)
                .total_cmp(&skin.positions[b].distance(tip))
        })
        .unwrap();
    assert!(normals[nearest].z > 0.5, "{}", normals[nearest]);
}

#[test]
fn every_skin_triangle_has_angles_between_15_and_150_degrees() {
    let skin = &generic().model.skin;
    for t in 0..skin.triangle_count() {
        let [a, b, c] = skin.corners(t);
        for angle in triangle_angles_deg(a, b, c) {
            assert!(
                (15.0..=150.0).contains(&angle),
                "triangle {t}: {angle}° at {a} {b} {c} chart {:?}",
                skin.triangles[t].map(|i| generic().skin_chart[i as usize])
            );
        }
    }
}

#[test]
fn landmarks_and_evaluation_points_sit_on_the_skin_where_farkas_puts_them() {
    let m = &generic().model;
    let at = |name: &str| -> Vec3 {
        let p = m
            .rig
            .landmarks
            .get(name)
            .or_else(|| m.rig.evaluation_points.get(name))
            .unwrap();
        p.position(&m.skin.positions, &m.skin.triangles)
    };
    for name in LANDMARK_NAMES.iter().chain(EVALUATION_POINTS.iter()) {
        let p = at(name);
        let truth =
            FaceShape::new(FaceParams::generic()).point(FaceShape::landmark_chart(name).unwrap());
        // The mesh is a chordal approximation: within a millimetre at the nose tip's curvature.
        assert!(p.distance(truth) < 1.0, "{name}: {p} vs {truth}");
    }
    let en = at("left_eye_inner").distance(at("right_eye_inner"));
    let ex = at("left_eye_outer").distance(at("right_eye_outer"));
    let ch = at("mouth_left").distance(at("mouth_right"));
    assert!(
        (en - 33.0).abs() < 1.0 && (ex - 90.0).abs() < 1.0 && (ch - 50.0).abs() < 1.0,
        "{en} {ex} {ch}"
    );
    let n_gn = at("nasion").y - at("gnathion").y;
    assert!((n_gn - 120.0).abs() < 4.0, "n–gn {n_gn}");
    let protrusion = at("pronasale").z - at("subnasale").z;
    assert!((17.0..=23.0).contains(&protrusion), "sn–prn {protrusion}");
}

#[test]
fn muscles_attach_to_bone_and_insert_in_the_skin() {
    let m = &generic().model;
    let skull = MeshBvh::from_mesh(&m.skull);
    let jaw = MeshBvh::from_mesh(&m.jaw);
    let on_bone = |p: [f32; 3]| {
        let p = Vec3::from_array(p);
        let d = |b: &MeshBvh| {
            b.closest_point(p)
                .map(|c| c.distance)
                .unwrap_or(f32::INFINITY)
        };
        d(&skull).min(d(&jaw))
    };
    let mut linear = 0;
    for muscle in &m.rig.muscles {
        if let Muscle::Linear(l) = muscle {
            linear += 1;
            assert!(
                on_bone(l.attachment) <= 0.01,
                "{}: {}",
                l.name,
                on_bone(l.attachment)
            );
            let skin_point = l
                .attachment_skin
                .position(&m.skin.positions, &m.skin.triangles);
            let depth = skin_point.distance(Vec3::from_array(l.attachment));
            assert!(
                (1.0..=40.0).contains(&depth),
                "{}: attachment {depth} mm under the skin",
                l.name
            );
            let insertion = l.insertion.position(&m.skin.positions, &m.skin.triangles);
            assert!(
                insertion.distance(Vec3::from_array(l.attachment)) > 8.0,
                "{}",
                l.name
            );
        }
    }
    assert_eq!(linear, 20);
    // Zygomaticus major runs from the cheekbone down to the mouth corner.
    let zyg = m
        .rig
        .muscles
        .iter()
        .find(|x| x.name() == "zygomaticus_major_left")
        .unwrap();
    let Muscle::Linear(zyg) = zyg else { panic!() };
    let corner = m.rig.landmarks["mouth_left"].position(&m.skin.positions, &m.skin.triangles);
    let insertion = zyg.insertion.position(&m.skin.positions, &m.skin.triangles);
    assert!(insertion.distance(corner) < 4.0);
    assert!(zyg.attachment[1] > corner.y + 25.0 && zyg.attachment[0] > corner.x + 15.0);
}

#[test]
fn tissue_depths_match_the_table() {
    let m = &generic().model;
    let shape = FaceShape::new(FaceParams::generic());
    let bones: Vec<MeshBvh> = vec![MeshBvh::from_mesh(&m.skull), MeshBvh::from_mesh(&m.jaw)];
    for d in &TISSUE_DEPTHS {
        let c = depth_chart(d);
        let p = shape.point(c);
        // Soft-tissue thickness: the shortest distance from the skin point to bone.
        let depth = bones
            .iter()
            .filter_map(|b| b.closest_point(p))
            .map(|h| h.distance)
            .fold(f32::INFINITY, f32::min);
        assert!(
            (depth - d.depth_mm).abs() <= 1.5,
            "{}: {depth} mm, table {}",
            d.name,
            d.depth_mm
        );
    }
}

#[test]
fn the_bundled_folder_reloads_and_rebuilds_byte_for_byte() {
    let dir = tempfile::tempdir().unwrap();
    let g = generic();
    save_model(dir.path(), &g.model, &g.albedo).unwrap();
    for name in facefit::model::folder::MODEL_FILES
        .iter()
        .chain(["skin.mtl"].iter())
    {
        let built = std::fs::read(dir.path().join(name)).unwrap();
        let bundled = std::fs::read(assets().join(name)).unwrap_or_default();
        assert!(
            built == bundled,
            "{name} differs from assets/generic (run `facefit model build --out assets/generic`)"
        );
    }
    let loaded = load_model(&assets()).unwrap();
    // A loaded generic is its own reference (`Rig::reference`), which is never written.
    let reference = loaded
        .rig
        .reference
        .clone()
        .expect("a loaded generic refers to itself");
    assert_eq!(reference.muscles, loaded.rig.muscles);
    assert_eq!(reference.skin.len(), loaded.skin.positions.len());
    assert_eq!(
        facefit::io::rig::Rig {
            reference: None,
            ..loaded.rig.clone()
        },
        g.model.rig
    );
    assert_eq!(loaded.skin.triangles, g.model.skin.triangles);
    assert_eq!(loaded.right_eye_vertices, g.model.right_eye_vertices);
    assert_eq!(loaded.teeth_lower.triangles, g.model.teeth_lower.triangles);
    for (a, b) in loaded.skin.positions.iter().zip(&g.model.skin.positions) {
        assert!(a.distance(*b) < 1e-4);
    }
}

fn copy_assets() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    for entry in std::fs::read_dir(assets()).unwrap() {
        let entry = entry.unwrap();
        std::fs::copy(entry.path(), dir.path().join(entry.file_name())).unwrap();
    }
    dir
}

#[test]
fn an_edited_skin_with_the_same_topology_reloads() {
    let dir = copy_assets();
    let path = dir.path().join("skin.obj");
    let text = std::fs::read_to_string(&path).unwrap();
    // An artist pulls every vertex 1 mm forward.
    let edited: String = text
        .lines()
        .map(|l| match l.strip_prefix("v ") {
            Some(rest) => {
                let v: Vec<f32> = rest
                    .split_whitespace()
                    .map(|x| x.parse().unwrap())
                    .collect();
                format!("v {} {} {}\n", v[0], v[1], v[2] + 1.0)
            }
            None => format!("{l}\n"),
        })
        .collect();
    std::fs::write(&path, edited).unwrap();
    let loaded = load_model(dir.path()).unwrap();
    let g = &generic().model.skin;
    assert!((loaded.skin.positions[10].z - g.positions[10].z - 1.0).abs() < 1e-4);
}

#[test]
fn a_different_topology_or_a_broken_rig_is_a_clear_error() {
    let dir = copy_assets();
    let path = dir.path().join("skin.obj");
    let text = std::fs::read_to_string(&path).unwrap();
    let last_face = text
        .lines()
        .rfind(|l| l.starts_with("f "))
        .unwrap()
        .to_string();
    std::fs::write(&path, text.replace(&format!("{last_face}\n"), "")).unwrap();
    let err = load_model(dir.path()).unwrap_err().to_string();
    assert!(
        err.contains("skin.obj") && err.contains("topology"),
        "{err}"
    );

    let dir = copy_assets();
    let rig = dir.path().join("rig.json");
    let text = std::fs::read_to_string(&rig).unwrap();
    std::fs::write(&rig, text.replacen("\"units\"", "\"units\" ::", 1)).unwrap();
    let err = load_model(dir.path()).unwrap_err();
    assert!(matches!(err, ModelError::File(_)));
    let err = err.to_string();
    assert!(err.contains("rig.json: line "), "{err}");

    let dir = copy_assets();
    let rig = dir.path().join("rig.json");
    let text = std::fs::read_to_string(&rig).unwrap();
    std::fs::write(&rig, text.replacen("facefit-rig/1", "facefit-rig/9", 1)).unwrap();
    let err = load_model(dir.path()).unwrap_err().to_string();
    assert!(
        err.contains("rig.json") && err.contains("facefit-rig/9"),
        "{err}"
    );

    let dir = copy_assets();
    std::fs::remove_file(dir.path().join("eyes.obj")).unwrap();
    let err = load_model(dir.path()).unwrap_err().to_string();
    assert!(err.contains("eyes.obj") && err.contains("missing"), "{err}");

    let dir = copy_assets();
    let rig = dir.path().join("rig.json");
    let mut parsed: facefit::io::rig::Rig =
        serde_json::from_str(&std::fs::read_to_string(&rig).unwrap()).unwrap();
    parsed.landmarks.get_mut("mouth_left").unwrap().triangle = 99_999;
    std::fs::write(&rig, serde_json::to_string(&parsed).unwrap()).unwrap();
    let err = load_model(dir.path()).unwrap_err().to_string();
    assert!(
        err.contains("mouth_left") && err.contains("out of range"),
        "{err}"
    );
}

#[test]
fn facefit_model_build_reproduces_the_bundled_folder() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("generic");
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_facefit"))
        .args(["model", "build", "--quiet", "--out"])
        .arg(&out)
        .status()
        .unwrap();
    assert!(status.success());
    for entry in std::fs::read_dir(assets()).unwrap() {
        let name = entry.unwrap().file_name();
        let built = std::fs::read(out.join(&name)).unwrap_or_default();
        let bundled = std::fs::read(assets().join(&name)).unwrap();
        assert!(built == bundled, "{name:?} differs from assets/generic");
    }
}
