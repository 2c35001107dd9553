//! The skull (cranium without the mandible) and the mandible, as inward offsets of the face family's
//! bony surface (`FaceShape::bone_point`) by published adult soft-tissue depths.
//!
//! Depths: approximate pooled adult (both sexes, normal BMI) means of the craniometric landmarks in
//! De Greef S., Claes P., Vandermeulen D., Mollemans W., Suetens P., Willems G., "Large-scale in-vivo
//! Caucasian facial soft tissue thickness database for craniofacial reconstruction", Forensic Science
//! International 159S (2006) S126–S146, Table 3 — rounded to 0.5 mm (`TISSUE_DEPTHS`). Between the
//! landmarks the depth is a Gaussian-weighted (Shepard) blend of them in the chart.
//!
//! Openings: both orbits (the eyeballs sit in them), the piriform (nasal) aperture, and the gap between
//! the upper and lower alveolar processes, so the mandible can rotate freely about the TMJ.

// Grid code indexes columns and rows by (i, j): the indices are the topology, not incidental.
#![allow(clippy::needless_range_loop)]

use glam::{Vec2, Vec3};

use crate::geom::bvh::MeshBvh;
use crate::geom::TriMesh;
use crate::model::shape::{FaceParams, FaceShape, CHART_RADIUS_MM};

/// A soft-tissue depth landmark: name, frontal position on the generic (x ≥ 0 mm, Y mm) and depth (mm).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TissueDepth {
    /// De Greef et al.'s landmark name.
    pub name: &'static str,
    /// Frontal x (mm, subject's left; mirrored for the right) on the generic.
    pub x_mm: f32,
    /// Height Y (mm) on the generic, or a chart `v` below the jaw line for `menton`.
    pub y_mm: f32,
    /// Skin-to-bone distance along the skin normal, mm.
    pub depth_mm: f32,
}

/// The depth table (De Greef et al. 2006, Table 3, pooled adult means rounded to 0.5 mm), placed at
/// the generic's anatomical positions.
/// (De Greef's occlusal-line and sub-M2 points are left out: they lie over the molars and the alveolar
/// bone beside them, which this skull does not model.)
pub const TISSUE_DEPTHS: [TissueDepth; 15] = [
    TissueDepth {
        name: "mid_supraglabella",
        x_mm: 0.0,
        y_mm: 30.0,
        depth_mm: 5.0,
    },
    TissueDepth {
        name: "glabella",
        x_mm: 0.0,
        y_mm: 16.0,
        depth_mm: 5.5,
    },
    TissueDepth {
        name: "nasion",
        x_mm: 0.0,
        y_mm: 9.0,
        depth_mm: 6.5,
    },
    TissueDepth {
        name: "mid_philtrum",
        x_mm: 0.0,
        y_mm: -50.5,
        depth_mm: 11.5,
    },
    TissueDepth {
        name: "upper_lip_margin",
        x_mm: 0.0,
        y_mm: -56.5,
        depth_mm: 12.0,
    },
    TissueDepth {
        name: "lower_lip_margin",
        x_mm: 0.0,
        y_mm: -74.5,
        depth_mm: 13.0,
    },
    TissueDepth {
        name: "chin_lip_fold",
        x_mm: 0.0,
        y_mm: -84.0,
        depth_mm: 11.0,
    },
    TissueDepth {
        name: "mental_eminence",
        x_mm: 0.0,
        y_mm: -97.9,
        depth_mm: 11.5,
    },
    TissueDepth {
        name: "frontal_eminence",
        x_mm: 25.0,
        y_mm: 40.0,
        depth_mm: 4.5,
    },
    TissueDepth {
        name: "supraorbital",
        x_mm: 31.0,
        y_mm: 19.0,
        depth_mm: 7.0,
    },
    TissueDepth {
        name: "suborbital",
        x_mm: 31.0,
        y_mm: -13.0,
        depth_mm: 7.5,
    },
    TissueDepth {
        name: "inferior_malar",
        x_mm: 45.0,
        y_mm: -33.0,
        depth_mm: 15.5,
    },
    TissueDepth {
        name: "lateral_orbit",
        x_mm: 52.0,
        y_mm: 2.0,
        depth_mm: 9.0,
    },
    TissueDepth {
        name: "zygomatic_arch",
        x_mm: 62.0,
        y_mm: -12.0,
        depth_mm: 8.5,
    },
    TissueDepth {
        name: "supra_m2",
        x_mm: 40.0,
        y_mm: -54.0,
        depth_mm: 22.0,
    },
];

/// Depth used far from every landmark (the sides of the head, the neck).
const DEFAULT_DEPTH_MM: f32 = 9.0;
/// Gaussian radius of each landmark's influence in the chart.
const DEPTH_RADIUS_MM: f32 = 14.0;

/// The generic's chart point of a depth landmark.
pub fn depth_chart(d: &TissueDepth) -> Vec2 {
    FaceShape::generic_chart_of(d.x_mm, d.y_mm)
}

/// Skin-to-bone depth at chart point `c` (mm), the blend of `TISSUE_DEPTHS` (mirrored).
pub fn tissue_depth_mm(c: Vec2) -> f32 {
    blended_depth(c, &[0.0; TISSUE_DEPTHS.len()])
}

/// The blend of the table's depths, each plus its calibration `extra_mm` (see `build_bones`).
fn blended_depth(c: Vec2, extra_mm: &[f32; TISSUE_DEPTHS.len()]) -> f32 {
    let c = Vec2::new(c.x.abs(), c.y);
    let mut sum = 0.05 * DEFAULT_DEPTH_MM;
    let mut weight = 0.05;
    for (d, extra) in TISSUE_DEPTHS.iter().zip(extra_mm) {
        let r = (c - depth_chart(d)).length() / DEPTH_RADIUS_MM;
        let w = (-r * r).exp();
        sum += w * (d.depth_mm + extra);
        weight += w;
    }
    sum / weight
}

/// Which bone a skull-grid cell belongs to.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Bone {
    Cranium,
    Mandible,
    Opening,
}

/// The skull and mandible meshes and the chart of each vertex (for placing muscle attachments).
pub struct Bones {
    /// Cranium without the mandible.
    pub skull: TriMesh,
    /// Chart point of each skull vertex.
    pub skull_chart: Vec<Vec2>,
    /// The mandible.
    pub jaw: TriMesh,
    /// Chart point of each jaw vertex.
    pub jaw_chart: Vec<Vec2>,
}

/// Builds the skull and the mandible of the generic. The offset is along the bone's normal while
/// tissue depth is the shortest skin-to-bone distance, so five calibration passes adjust each table
/// point's offset until the built bones reproduce the table there.
pub fn build_bones() -> Bones {
    let shape = FaceShape::new(FaceParams::generic());
    let mut extra = [0.0f32; TISSUE_DEPTHS.len()];
    for _ in 0..5 {
        let bones = build_bones_with(&shape, &extra);
        let skull = MeshBvh::from_mesh(&bones.skull);
        let jaw = MeshBvh::from_mesh(&bones.jaw);
        for (d, e) in TISSUE_DEPTHS.iter().zip(extra.iter_mut()) {
            let p = shape.point(depth_chart(d));
            let measured = [&skull, &jaw]
                .iter()
                .filter_map(|b| b.closest_point(p))
                .map(|h| h.distance)
                .fold(f32::INFINITY, f32::min);
            if measured.is_finite() {
                *e += d.depth_mm - measured;
            }
        }
    }
    build_bones_with(&shape, &extra)
}

/// The bones with each table depth raised by `extra` mm.
fn build_bones_with(shape: &FaceShape, extra: &[f32; TISSUE_DEPTHS.len()]) -> Bones {
    let (lo, hi) = FaceShape::chart_bounds();
    let stomion = FaceShape::landmark_chart("stomion")
        .map(|c| c.y)
        .unwrap_or(-65.0);
    let (nu, nv) = (72usize, 66usize);
    let u_max = hi.x - 6.0;
    let v_lo = lo.y + 12.0;
    let chart_at = |i: usize, j: usize| {
        Vec2::new(
            -u_max + 2.0 * u_max * i as f32 / nu as f32,
            v_lo + (hi.y - v_lo) * j as f32 / nv as f32,
        )
    };
    // Bone offset below the bony surface so that skin-to-bone along the skin normal is the table's.
    let offset = |c: Vec2| {
        let skin = shape.point(c);
        let bone = shape.bone_point(c);
        // Signed: where the lids or the lips' corners sit behind the bony surface the offset grows.
        let soft = (skin - bone).dot(shape.normal(c));
        (blended_depth(c, extra) - soft).max(1.5)
    };
    let eye = FaceShape::landmark_chart("left_brow_mid").unwrap_or_default();
    let classify = |c: Vec2| -> Bone {
        let a = Vec2::new(c.x.abs(), c.y);
        let phi = a.x / CHART_RADIUS_MM;
        // Orbits: about 40 × 35 mm openings round the eyes.
        let orbit = Vec2::new((a.x - eye.x) / 21.0, (a.y - 1.0) / 17.0);
        if orbit.length() < 1.0 {
            return Bone::Opening;
        }
        // Piriform aperture: beside the midline from below the nasal bones to the nasal floor.
        if a.x < 11.0 && a.y > stomion + 24.0 && a.y < -12.0 {
            return Bone::Opening;
        }
        // Condyle-to-coronoid notch and the gap between the alveolar processes.
        let split = if phi < 0.95 {
            stomion
        } else if phi < 1.1 {
            stomion + (phi - 0.95) / 0.15 * (stomion.abs() - 22.0)
        } else {
            -22.0
        };
        // Between the incisors and premolars the processes part; behind them the bones abut.
        if (a.y - split).abs() < 1.2 && a.x < 30.0 {
            Bone::Opening
        } else if a.y < split {
            Bone::Mandible
        } else {
            Bone::Cranium
        }
    };
    let mut cell = vec![vec![Bone::Opening; nv]; nu];
    for (i, col) in cell.iter_mut().enumerate() {
        for (j, b) in col.iter_mut().enumerate() {
            let c = (chart_at(i, j) + chart_at(i + 1, j + 1)) / 2.0;
            *b = classify(c);
        }
    }
    let mesh_of = |which: Bone| -> (TriMesh, Vec<Vec2>) {
        let mut index = vec![vec![u32::MAX; nv + 1]; nu + 1];
        let mut positions = Vec::new();
        let mut charts = Vec::new();
        let mut triangles = Vec::new();
        let mut vertex = |i: usize, j: usize, positions: &mut Vec<Vec3>, charts: &mut Vec<Vec2>| {
            if index[i][j] == u32::MAX {
                let c = chart_at(i, j);
                let p = shape.bone_point(c) - shape.normal_bone(c) * offset(c);
                index[i][j] = positions.len() as u32;
                positions.push(p);
                charts.push(c);
            }
            index[i][j]
        };
        for i in 0..nu {
            for j in 0..nv {
                if cell[i][j] != which {
                    continue;
                }
                let a = vertex(i, j, &mut positions, &mut charts);
                let b = vertex(i + 1, j, &mut positions, &mut charts);
                let c = vertex(i + 1, j + 1, &mut positions, &mut charts);
                let d = vertex(i, j + 1, &mut positions, &mut charts);
                // Split symmetrically about the midline: the diagonal leans away from u = 0.
                if (i < nu / 2) == (j % 2 == 0) {
                    triangles.push([a, b, c]);
                    triangles.push([a, c, d]);
                } else {
                    triangles.push([a, b, d]);
                    triangles.push([b, c, d]);
                }
            }
        }
        (TriMesh::new(positions, triangles), charts)
    };
    let (skull, skull_chart) = mesh_of(Bone::Cranium);
    let (jaw, jaw_chart) = mesh_of(Bone::Mandible);
    Bones {
        skull,
        skull_chart,
        jaw,
        jaw_chart,
    }
}
