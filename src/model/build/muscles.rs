//! The 23 muscles of the paper (§2, §3.4): 10 mirror pairs of linear muscles attached to the skull
//! (or, for the lower face, the mandible) and inserted in the skin, and three sphincters (orbicularis
//! oris, left and right orbicularis oculi) as the parametric ellipses of Eqs. 27–30.
//!
//! Origins and insertions follow the standard anatomy (Gray's Anatomy, 41st ed., facial muscles),
//! placed at frontal positions (mm) of the generic and carried to the chart.

use glam::{Vec2, Vec3};

use crate::geom::bvh::MeshBvh;
use crate::geom::{SurfacePoint, TriMesh};
use crate::io::rig::{LinearMuscle, Muscle, SphincterMuscle};
use crate::model::shape::FaceShape;

use super::locate::{locate_on_mesh, SkinLocator};

/// One linear muscle of the subject's left side: name, region, origin and insertion (frontal x, Y in
/// mm on the generic), the bone it arises from, and Waters' parameters.
struct LinearSpec {
    name: &'static str,
    region: &'static str,
    origin: (f32, f32),
    insertion: (f32, f32),
    on_mandible: bool,
    angle_deg: f32,
    strength: f32,
}

/// The ten pairs (left side; the right is the mirror image).
const LINEAR: [LinearSpec; 10] = [
    // Frontalis: from the galea aponeurotica high on the forehead into the brow skin (the inner belly
    // stronger, see the corrugator below).
    LinearSpec {
        name: "frontalis_inner",
        region: "brow",
        origin: (14.0, 55.0),
        insertion: (14.0, 21.0),
        on_mandible: false,
        angle_deg: 30.0,
        strength: 2.0,
    },
    LinearSpec {
        name: "frontalis_outer",
        region: "brow",
        origin: (38.0, 52.0),
        insertion: (40.0, 20.0),
        on_mandible: false,
        angle_deg: 30.0,
        strength: 1.0,
    },
    // Corrugator supercilii: from the medial supraorbital margin into the mid-brow skin. It and the
    // inner frontalis pull on the forehead's thin tissue, which holds hardest (its tissue springs are
    // per unit of thickness): at the strength of the cheek muscles they moved the brows under 1 mm,
    // too little for anger's knitted brows or sadness's raised inner brows to read.
    LinearSpec {
        name: "corrugator_supercilii",
        region: "brow",
        origin: (7.0, 12.0),
        insertion: (24.0, 22.0),
        on_mandible: false,
        angle_deg: 25.0,
        strength: 2.4,
    },
    // Levator labii superioris alaeque nasi: frontal process of the maxilla to the ala and upper lip.
    LinearSpec {
        name: "levator_labii_superioris_alaeque_nasi",
        region: "nose",
        origin: (10.0, -4.0),
        insertion: (15.0, -47.0),
        on_mandible: false,
        angle_deg: 25.0,
        strength: 0.8,
    },
    // Levator labii superioris: infraorbital margin to the upper lip.
    LinearSpec {
        name: "levator_labii_superioris",
        region: "mouth",
        origin: (25.0, -13.0),
        insertion: (11.0, -57.0),
        on_mandible: false,
        angle_deg: 25.0,
        strength: 0.8,
    },
    // Zygomaticus minor: zygomatic bone to the lateral upper lip.
    LinearSpec {
        name: "zygomaticus_minor",
        region: "cheek",
        origin: (42.0, -20.0),
        insertion: (18.0, -58.0),
        on_mandible: false,
        angle_deg: 25.0,
        strength: 0.8,
    },
    // Zygomaticus major: zygomatic bone (near the zygomaticotemporal suture) to the mouth corner.
    LinearSpec {
        name: "zygomaticus_major",
        region: "cheek",
        origin: (56.0, -24.0),
        insertion: (26.0, -64.0),
        on_mandible: false,
        angle_deg: 30.0,
        strength: 1.2,
    },
    // Risorius: from over the masseter (parotid fascia) horizontally to the mouth corner.
    LinearSpec {
        name: "risorius",
        region: "mouth",
        origin: (58.0, -70.0),
        insertion: (26.5, -66.0),
        on_mandible: true,
        angle_deg: 20.0,
        strength: 0.7,
    },
    // Depressor anguli oris: oblique line of the mandible up to the mouth corner.
    LinearSpec {
        name: "depressor_anguli_oris",
        region: "mouth",
        origin: (33.0, -100.0),
        insertion: (25.0, -67.0),
        on_mandible: true,
        angle_deg: 25.0,
        strength: 0.9,
    },
    // Depressor labii inferioris: mandible between symphysis and mental foramen into the lower lip.
    LinearSpec {
        name: "depressor_labii_inferioris",
        region: "chin",
        origin: (17.0, -98.0),
        insertion: (10.0, -74.0),
        on_mandible: true,
        angle_deg: 25.0,
        strength: 0.8,
    },
];

/// Everything the muscles are placed against.
pub struct MuscleContext<'a> {
    /// The generic face (for normals).
    pub shape: &'a FaceShape,
    /// The skin mesh and its chart locator.
    pub skin: &'a TriMesh,
    /// Locates chart points on the skin.
    pub skin_locator: &'a SkinLocator,
    /// Skull mesh and the chart of its vertices.
    pub skull: (&'a TriMesh, &'a [Vec2]),
    /// Mandible mesh and the chart of its vertices.
    pub jaw: (&'a TriMesh, &'a [Vec2]),
}

/// Builds the 23 muscles: for each linear pair left then right, then the sphincters.
pub fn build_muscles(ctx: &MuscleContext<'_>) -> Vec<Muscle> {
    let skin_bvh = MeshBvh::from_mesh(ctx.skin);
    let mut muscles = Vec::new();
    for spec in &LINEAR {
        for side in [1.0f32, -1.0] {
            let suffix = if side > 0.0 { "left" } else { "right" };
            let other = if side > 0.0 { "right" } else { "left" };
            let (bone, bone_chart) = if spec.on_mandible { ctx.jaw } else { ctx.skull };
            let origin_chart = FaceShape::generic_chart_of(side * spec.origin.0, spec.origin.1);
            let (attachment, bone_normal) = locate_on_mesh(bone, bone_chart, origin_chart);
            // Eq. 23: the ray from m^A along the skull's normal, outward to the skin.
            let attachment_skin = skin_hit(&skin_bvh, attachment, bone_normal)
                .unwrap_or_else(|| ctx.skin_locator.locate(origin_chart));
            let insertion_chart =
                FaceShape::generic_chart_of(side * spec.insertion.0, spec.insertion.1);
            let insertion = ctx.skin_locator.locate(insertion_chart);
            muscles.push(Muscle::Linear(LinearMuscle {
                name: format!("{}_{suffix}", spec.name),
                region: spec.region.to_string(),
                mirror: Some(format!("{}_{other}", spec.name)),
                attachment: attachment.to_array(),
                attachment_skin,
                insertion,
                influence_angle_deg: spec.angle_deg,
                falloff_start: 0.45,
                falloff_end: 1.15,
                strength: spec.strength,
            }));
        }
    }
    let stomion = FaceShape::landmark_chart("stomion")
        .map(|c| c.y)
        .unwrap_or(-65.0);
    let mouth_half = FaceShape::landmark_chart("mouth_left")
        .map(|c| c.x)
        .unwrap_or(25.0);
    muscles.push(sphincter(
        ctx,
        "orbicularis_oris",
        "mouth",
        None,
        Vec2::new(mouth_half + 5.0, stomion),
        Vec2::new(0.0, stomion + 15.0),
        6.0,
    ));
    let eye_u = FaceShape::landmark_chart("left_brow_mid")
        .map(|c| c.x)
        .unwrap_or(30.0);
    for side in [-1.0f32, 1.0] {
        let (suffix, other) = if side > 0.0 {
            ("left", "right")
        } else {
            ("right", "left")
        };
        muscles.push(sphincter(
            ctx,
            &format!("orbicularis_oculi_{suffix}"),
            "eye",
            Some(format!("orbicularis_oculi_{other}")),
            Vec2::new(side * (eye_u + 24.0), 0.0),
            Vec2::new(side * eye_u, 16.0),
            3.0,
        ));
    }
    muscles
}

/// Where the ray `origin + t · dir` (t > 0) first meets the skin.
fn skin_hit(bvh: &MeshBvh, origin: Vec3, dir: Vec3) -> Option<SurfacePoint> {
    let hit = bvh.ray_hit(origin, dir, 200.0)?;
    Some(SurfacePoint {
        triangle: hit.triangle,
        bary: hit.bary,
    })
}

/// A sphincter whose axis ends `m^a`, `m^b` lie `depth_mm` beneath the skin at chart points `a_chart`
/// (on the x semi-axis) and `b_chart` (on the y semi-axis); the centre and semi-axes follow Eqs. 29–30.
fn sphincter(
    ctx: &MuscleContext<'_>,
    name: &str,
    region: &str,
    mirror: Option<String>,
    a_chart: Vec2,
    b_chart: Vec2,
    depth_mm: f32,
) -> Muscle {
    let a_skin = ctx.skin_locator.locate(a_chart);
    let b_skin = ctx.skin_locator.locate(b_chart);
    let pa = a_skin.position(&ctx.skin.positions, &ctx.skin.triangles);
    let pb = b_skin.position(&ctx.skin.positions, &ctx.skin.triangles);
    // Eq. 27: d = m(skin) − m, along the skin normal.
    let ma = pa - ctx.shape.normal(a_chart) * depth_mm;
    let mb = pb - ctx.shape.normal(b_chart) * depth_mm;
    // Eq. 29 and Eq. 30.
    let centre = Vec3::new(mb.x, ma.y, 0.5 * (ma.z + mb.z));
    Muscle::Sphincter(SphincterMuscle {
        name: name.to_string(),
        region: region.to_string(),
        mirror,
        centre: centre.to_array(),
        semi_axis_a: (ma.x - centre.x).abs(),
        semi_axis_b: (mb.y - centre.y).abs(),
        axis_point_a: ma.to_array(),
        axis_point_b: mb.to_array(),
        axis_point_a_skin: a_skin,
        axis_point_b_skin: b_skin,
        strength: 1.0,
    })
}
