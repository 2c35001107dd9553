//! Muscle layer adaptation (§3.4, Eqs. 21–30), in the aligned frame.
//!
//! Insertion points are surface points of the skin and simply ride on the adapted triangles (Eqs. 21–22).
//! Attachment points and the sphincters' axis points keep their offset `d` to the skin point above them
//! (Eqs. 23–28); `d` is measured after the global step, so it carries the global scale (the paper's
//! "unadapted source" is, at this point, the globally adapted one). Eq. 29 is axis-aligned: it holds in
//! the generic's own frame, where the rig's sphincters lie along x and y (`m^a` level with the
//! epicentre, `m^b` above it). The aligned frame is turned from that by Eq. 11's rotation (the
//! generic's eye–mouth plane leans back, so `R` pitches it by several degrees), and Eq. 29 taken
//! there moved the orbicularis oculi's epicentre 1.5 mm and shortened its `b` by 16 % even when the
//! scan was the generic itself; so Eqs. 29–30 are evaluated with Eq. 11's linear part undone, and
//! the results carried forward (exact for a global-only adaptation).

use glam::{DAffine3, Vec3};

use super::global::TransformF32 as _;
use crate::io::rig::{LinearMuscle, Muscle, SphincterMuscle};

/// Adapts every muscle. `skin_global` / `skin_adapted` are the skin after the global step and after the
/// local (or refined) step, both in the aligned frame; `aligned_from_generic` is Eq. 11's transform.
pub fn adapt_muscles(
    muscles: &[Muscle],
    aligned_from_generic: &DAffine3,
    triangles: &[[u32; 3]],
    skin_global: &[Vec3],
    skin_adapted: &[Vec3],
) -> Vec<Muscle> {
    muscles
        .iter()
        .map(|m| match m {
            Muscle::Linear(l) => Muscle::Linear(adapt_linear(
                l,
                aligned_from_generic,
                triangles,
                skin_global,
                skin_adapted,
            )),
            Muscle::Sphincter(s) => Muscle::Sphincter(adapt_sphincter(
                s,
                aligned_from_generic,
                triangles,
                skin_global,
                skin_adapted,
            )),
        })
        .collect()
}

/// Eqs. 23–26 for one point under the skin: its globally transformed position offset from the skin point
/// `skin` by `d`, carried onto the adapted skin.
fn follow_skin(
    point_generic: [f32; 3],
    skin: &crate::geom::SurfacePoint,
    aligned_from_generic: &DAffine3,
    triangles: &[[u32; 3]],
    skin_global: &[Vec3],
    skin_adapted: &[Vec3],
) -> Vec3 {
    let point_global = aligned_from_generic.point(Vec3::from_array(point_generic));
    // Eq. 24 / Eq. 27.
    let d = skin.position(skin_global, triangles) - point_global;
    // Eq. 25, then Eq. 26 / Eq. 28.
    skin.position(skin_adapted, triangles) - d
}

fn adapt_linear(
    m: &LinearMuscle,
    aligned_from_generic: &DAffine3,
    triangles: &[[u32; 3]],
    skin_global: &[Vec3],
    skin_adapted: &[Vec3],
) -> LinearMuscle {
    let attachment = follow_skin(
        m.attachment,
        &m.attachment_skin,
        aligned_from_generic,
        triangles,
        skin_global,
        skin_adapted,
    );
    // Eq. 22: the insertion's surface point is unchanged; its position follows the adapted skin.
    LinearMuscle {
        attachment: attachment.to_array(),
        ..m.clone()
    }
}

fn adapt_sphincter(
    m: &SphincterMuscle,
    aligned_from_generic: &DAffine3,
    triangles: &[[u32; 3]],
    skin_global: &[Vec3],
    skin_adapted: &[Vec3],
) -> SphincterMuscle {
    let follow = |p, sp| {
        follow_skin(
            p,
            sp,
            aligned_from_generic,
            triangles,
            skin_global,
            skin_adapted,
        )
    };
    // Eqs. 27–28.
    let ma = follow(m.axis_point_a, &m.axis_point_a_skin);
    let mb = follow(m.axis_point_b, &m.axis_point_b_skin);
    // Eqs. 29–30 in the generic's frame: the adapted axis points taken back through Eq. 11's linear
    // part `L`, the epicentre found there and carried forward, each semi-axis measured there and
    // scaled as `L` scales its axis.
    let l = aligned_from_generic.matrix3;
    let back = l.inverse();
    let (ma_g, mb_g) = (back * ma.as_dvec3(), back * mb.as_dvec3());
    let centre_g = glam::DVec3::new(mb_g.x, ma_g.y, 0.5 * (ma_g.z + mb_g.z));
    SphincterMuscle {
        centre: (l * centre_g).as_vec3().to_array(),
        semi_axis_a: ((ma_g.x - centre_g.x).abs() * l.x_axis.length()) as f32,
        semi_axis_b: ((mb_g.y - centre_g.y).abs() * l.y_axis.length()) as f32,
        axis_point_a: ma.to_array(),
        axis_point_b: mb.to_array(),
        ..m.clone()
    }
}

/// Moves every muscle point by `f` (a rigid transform, e.g. back to the scan's frame); lengths keep.
pub fn transform_muscles(muscles: &mut [Muscle], f: &DAffine3) {
    let t = |p: &mut [f32; 3]| *p = f.point(Vec3::from_array(*p)).to_array();
    for m in muscles {
        match m {
            Muscle::Linear(l) => t(&mut l.attachment),
            Muscle::Sphincter(s) => {
                t(&mut s.centre);
                t(&mut s.axis_point_a);
                t(&mut s.axis_point_b);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::SurfacePoint;
    use glam::{DMat3, DVec3};

    fn sp(t: u32) -> SurfacePoint {
        SurfacePoint {
            triangle: t,
            bary: [1.0 / 3.0; 3],
        }
    }

    #[test]
    fn attachment_keeps_its_offset_to_the_skin_point_above_it() {
        // Eqs. 24–26 by hand: skin triangle at z = 10, attachment at z = 0 below its centroid; the skin
        // moves up by 5 and sideways by 2: the attachment moves by the same.
        let tris = [[0u32, 1, 2]];
        let global = [
            Vec3::new(0., 0., 10.),
            Vec3::new(3., 0., 10.),
            Vec3::new(0., 3., 10.),
        ];
        let adapted: Vec<Vec3> = global.iter().map(|p| *p + Vec3::new(2., 0., 5.)).collect();
        let m = LinearMuscle {
            name: "zygomaticus_major_left".into(),
            region: "mouth".into(),
            mirror: None,
            attachment: [1.0, 1.0, 0.0],
            attachment_skin: sp(0),
            insertion: sp(0),
            influence_angle_deg: 30.0,
            falloff_start: 0.5,
            falloff_end: 1.0,
            strength: 1.0,
        };
        let out = adapt_linear(&m, &DAffine3::IDENTITY, &tris, &global, &adapted);
        assert!(Vec3::from_array(out.attachment).distance(Vec3::new(3.0, 1.0, 5.0)) < 1e-5);
        assert_eq!(out.insertion, m.insertion);
    }

    /// Two skin triangles, each collapsed onto one point: `m^a(skin)` at (30, 0, 10) and `m^b(skin)`
    /// at (0, 15, 12), and a sphincter whose axis points sit under them.
    fn sphincter_fixture(
        centre: [f32; 3],
        axis_point_a: [f32; 3],
        axis_point_b: [f32; 3],
    ) -> ([[u32; 3]; 2], Vec<Vec3>, SphincterMuscle) {
        let skin = [Vec3::new(30., 0., 10.), Vec3::new(0., 15., 12.)]
            .into_iter()
            .flat_map(|p| [p; 3])
            .collect();
        let s = SphincterMuscle {
            name: "orbicularis_oris".into(),
            region: "mouth".into(),
            mirror: None,
            centre,
            semi_axis_a: 30.0,
            semi_axis_b: 15.0,
            axis_point_a,
            axis_point_b,
            axis_point_a_skin: sp(0),
            axis_point_b_skin: sp(1),
            strength: 1.0,
        };
        ([[0, 1, 2], [3, 4, 5]], skin, s)
    }

    #[test]
    fn sphincter_parameters_follow_eqs_29_and_30() {
        let (tris, skin, s) =
            sphincter_fixture([0.0, 0.0, 0.0], [30.0, 0.0, 0.0], [0.0, 15.0, 2.0]);
        // A global scale of 2 in x about the origin, no local change: a doubles, b keeps.
        let f = DAffine3 {
            matrix3: DMat3::from_diagonal(DVec3::new(2.0, 1.0, 1.0)),
            translation: DVec3::ZERO,
        };
        let global: Vec<Vec3> = skin.iter().map(|p| f.point(*p)).collect();
        let out = adapt_sphincter(&s, &f, &tris, &global, &global);
        assert_eq!(out.centre, [0.0, 0.0, 1.0]);
        assert_eq!((out.semi_axis_a, out.semi_axis_b), (60.0, 15.0));
    }

    #[test]
    fn a_pitched_generic_keeps_its_sphincters() {
        // The aligned frame leans the generic back by 12° (Eq. 11's rotation) and scales it by 1.1
        // along the aligned y: with no local change, the ellipse is the generic's, carried along;
        // Eq. 29 taken in the aligned frame's own axes moved the epicentre and changed `b`.
        let (tris, skin, s) =
            sphincter_fixture([0.0, 0.0, 1.0], [30.0, 0.0, -10.0], [0.0, 15.0, 12.0]);
        let f = DAffine3 {
            matrix3: DMat3::from_diagonal(DVec3::new(1.0, 1.1, 1.0))
                * DMat3::from_rotation_x(12f64.to_radians()),
            translation: DVec3::new(1.0, -2.0, 3.0),
        };
        let global: Vec<Vec3> = skin.iter().map(|p| f.point(*p)).collect();
        let out = adapt_sphincter(&s, &f, &tris, &global, &global);
        let carried = f.point(Vec3::from_array(s.centre));
        assert!(
            Vec3::from_array(out.centre).distance(carried) < 1e-4,
            "{:?} vs {carried}",
            out.centre
        );
        assert!((out.semi_axis_a - 30.0).abs() < 1e-3, "{}", out.semi_axis_a);
        // `b` lies along the generic's y, which the aligned scale stretches by |S R e_y|.
        let stretch = f.vector(Vec3::Y).length();
        assert!(
            (out.semi_axis_b - 15.0 * stretch).abs() < 1e-3,
            "{}",
            out.semi_axis_b
        );
    }
}
