//! Global adaptation (§3.2, Eqs. 4–16): the target is rotated so the eye line is the x-axis and the
//! eye–mouth plane faces +z (Eq. 4); the source is rotated the same way, scaled anisotropically and moved
//! onto the target (Eq. 11). Both then live in the *aligned frame*, where §3.3's cylinder stands.
//!
//! Departures from the printed equations (DESIGN §2b), each marked where it is implemented:
//! - Eqs. 6, 8, 9: the rotation signs come from the direction that brings the eye line onto +x and the
//!   eye–mouth plane normal onto +z, applied in the order r_y, r_z, r_x (each measured after the previous).
//! - Eq. 14: the source centre goes to the target's centre in the aligned frame (the text's intent), not
//!   to its own position.
//! - Eq. 15: `s_x` is the ratio of the eye distances (the printed `p_z^c` factors cancel): with both centres
//!   at the same point, the eye centres then coincide in 3D, hence after the cylindrical projection too.
//! - The cylinder axis (implicit in the paper): vertical, in the sagittal plane, `axis_depth_iod × IOD`
//!   behind the target's eye centre (default 1.35: about 85 mm for an adult IOD of 63 mm, near the axis
//!   of the skull's horizontal cross-section, so the rays of §3.3 meet the face roughly along its normal).

use glam::{DAffine3, DMat3, DVec3, Vec3};

use super::keypoints::KeyPoints;
use crate::geom::cylinder::Cylinder;

/// `f32` points and vectors through an f64 transform (`aligned_from_scan` and the like): widened,
/// transformed, narrowed.
pub trait TransformF32 {
    /// Applies the transform to a point.
    fn point(&self, p: Vec3) -> Vec3;
    /// Applies the linear part to a vector.
    fn vector(&self, v: Vec3) -> Vec3;
}

impl TransformF32 for DAffine3 {
    #[inline]
    fn point(&self, p: Vec3) -> Vec3 {
        self.transform_point3(p.as_dvec3()).as_vec3()
    }

    #[inline]
    fn vector(&self, v: Vec3) -> Vec3 {
        self.transform_vector3(v.as_dvec3()).as_vec3()
    }
}

/// The inverse of `f`, or `None` when its linear part is singular (`DAffine3::inverse` would give
/// non-finite values).
pub fn try_inverse(f: &DAffine3) -> Option<DAffine3> {
    let det = f.matrix3.determinant();
    if det.abs() < 1e-300 || !det.is_finite() {
        return None;
    }
    Some(f.inverse())
}

/// The three angles of Eqs. 6–9, radians.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Angles {
    /// Face rotation about y (Eq. 6).
    pub r_y: f64,
    /// Face inclination about z (Eqs. 7–8).
    pub r_z: f64,
    /// Face tilt about x (Eq. 9).
    pub r_x: f64,
}

/// The rotation of Eqs. 6–9 for a face with key points `k`: `R = R_x(r_x) R_z(r_z) R_y(r_y)`.
pub fn alignment_rotation(k: &KeyPoints) -> (DMat3, Angles) {
    let eye = (k.left_eye - k.right_eye).as_dvec3();
    // Eq. 6: the angle of the eye line's x–z projection; rotating by it about y zeroes its z component
    // (sign from the rotation direction, DESIGN §2b).
    let r_y = eye.z.atan2(eye.x);
    let rot_y = DMat3::from_rotation_y(r_y);
    let eye_y = rot_y * eye;
    // Eqs. 7–8: |r_z| is the angle between the eye line and its x–z projection; the sign brings it onto +x.
    let r_z = -eye_y.y.atan2(eye_y.x);
    let rot_zy = DMat3::from_rotation_z(r_z) * rot_y;
    // Eq. 9: the eye–mouth plane normal, after the two rotations above, is brought onto +z about x.
    let normal = eye
        .cross((k.centre - k.mouth).as_dvec3())
        .normalize_or_zero();
    let n = rot_zy * normal;
    let r_x = n.y.atan2(n.z);
    let rotation = DMat3::from_rotation_x(r_x) * rot_zy;
    (rotation, Angles { r_y, r_z, r_x })
}

/// Everything the global adaptation computed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GlobalFit {
    /// `aligned_from_scan`, Eq. 4: `R*(x* - C*0) + T*`.
    pub aligned_from_scan: DAffine3,
    /// `aligned_from_generic`, Eq. 11: `S R (x - C0) + T`.
    pub aligned_from_generic: DAffine3,
    /// The target's angles (Eqs. 6–9).
    pub target_angles: Angles,
    /// The source's angles.
    pub source_angles: Angles,
    /// `(s_x, s_y, s_z)` of Eqs. 13, 15, 16.
    pub scale: DVec3,
    /// The cylinder of §3.3 in the aligned frame.
    pub cylinder: Cylinder,
    /// The target's IOD (scan units).
    pub target_iod: f32,
}

/// Eqs. 4–16 for target key points `target` (scan coordinates) and source key points `source` (generic
/// coordinates). `axis_depth_iod` places the cylinder axis (module docs).
pub fn global_fit(target: &KeyPoints, source: &KeyPoints, axis_depth_iod: f32) -> GlobalFit {
    // Eqs. 4, 5, 10.
    let (target_rotation, target_angles) = alignment_rotation(target);
    let c_star = target.centre.as_dvec3();
    let t_star = DVec3::new(0.0, c_star.y, c_star.z);
    let aligned_from_scan =
        DAffine3::from_mat3_translation(target_rotation, t_star - target_rotation * c_star);
    // Eqs. 11–13: the same rotation construction for the source.
    let (source_rotation, source_angles) = alignment_rotation(source);
    // Eq. 15 (intent, DESIGN §2b): ratio of the eye-centre distances.
    let s_x = (target.iod() / source.iod()) as f64;
    // Eq. 16.
    let s_y = (target.centre.distance(target.mouth) / source.centre.distance(source.mouth)) as f64;
    let s_z = 0.5 * (s_x + s_y);
    let scale = DVec3::new(s_x, s_y, s_z);
    let linear = DMat3::from_diagonal(scale) * source_rotation;
    // Eq. 14 (intent, DESIGN §2b): the source centre lands on the target's aligned centre T*.
    let c0 = source.centre.as_dvec3();
    let aligned_from_generic = DAffine3::from_mat3_translation(linear, t_star - linear * c0);
    let target_iod = target.iod();
    let cylinder = Cylinder {
        axis_point: Vec3::new(
            0.0,
            t_star.y as f32,
            t_star.z as f32 - axis_depth_iod * target_iod,
        ),
    };
    GlobalFit {
        aligned_from_scan,
        aligned_from_generic,
        target_angles,
        source_angles,
        scale,
        cylinder,
        target_iod,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::adapt::keypoints::Landmarks;

    fn generic_landmarks() -> Landmarks {
        [
            Vec3::new(-45.0, 0.0, 75.0),
            Vec3::new(-17.0, 0.5, 78.0),
            Vec3::new(17.0, 0.5, 78.0),
            Vec3::new(45.0, 0.0, 75.0),
            Vec3::new(-25.0, -68.0, 88.0),
            Vec3::new(25.0, -68.0, 88.0),
        ]
    }

    fn transform_all(l: &Landmarks, f: &DAffine3) -> Landmarks {
        l.map(|p| f.point(p))
    }

    /// A rotation, an anisotropic scale of Eq. 16's kind (s_z = (s_x + s_y) / 2, applied in the generic's
    /// eye–mouth frame, DESIGN §2b) and a translation.
    fn scan_from_generic(s_x: f64, s_y: f64) -> DAffine3 {
        let (frame, _) = alignment_rotation(&KeyPoints::from_landmarks(&generic_landmarks()));
        let scale = frame.transpose()
            * DMat3::from_diagonal(DVec3::new(s_x, s_y, 0.5 * (s_x + s_y)))
            * frame;
        let rotation = DMat3::from_rotation_y(0.4)
            * DMat3::from_rotation_x(-0.3)
            * DMat3::from_rotation_z(0.2);
        DAffine3::from_mat3_translation(rotation * scale, DVec3::new(120.0, -40.0, 300.0))
    }

    #[test]
    fn a_frontal_face_needs_no_rotation() {
        let k = KeyPoints::from_landmarks(&generic_landmarks());
        let (r, _) = alignment_rotation(&k);
        let eye = r * (k.left_eye - k.right_eye).as_dvec3();
        assert!(eye.y.abs() < 1e-9 && eye.z.abs() < 1e-9 && eye.x > 0.0);
    }

    #[test]
    fn the_rotation_puts_the_eye_line_on_x_and_the_plane_normal_on_z() {
        let l = transform_all(&generic_landmarks(), &scan_from_generic(0.001, 0.0012));
        let k = KeyPoints::from_landmarks(&l);
        let (r, _) = alignment_rotation(&k);
        let eye = (r * (k.left_eye - k.right_eye).as_dvec3()).normalize();
        assert!((eye - DVec3::X).length() < 1e-9, "{eye}");
        let n = (r * (k.left_eye - k.right_eye).as_dvec3())
            .cross(r * (k.centre - k.mouth).as_dvec3())
            .normalize();
        assert!((n - DVec3::Z).length() < 1e-9, "{n}");
    }

    #[test]
    fn global_adaptation_recovers_a_rotated_scaled_moved_copy_exactly() {
        // The target is the generic under a similarity of Eq. 16's kind: after Eq. 4 and Eq. 11 every
        // generic point must land exactly on its image in the aligned frame.
        let generic = generic_landmarks();
        let scan_from_generic = scan_from_generic(1.1, 0.9);
        let target = transform_all(&generic, &scan_from_generic);
        let fit = global_fit(
            &KeyPoints::from_landmarks(&target),
            &KeyPoints::from_landmarks(&generic),
            1.35,
        );
        assert!(
            (fit.scale - DVec3::new(1.1, 0.9, 1.0)).length() < 1e-5,
            "{}",
            fit.scale
        );
        for p in [
            Vec3::new(0.0, 30.0, 90.0),
            Vec3::new(-60.0, -90.0, 20.0),
            generic[4],
        ] {
            let via_fit = fit.aligned_from_generic.point(p);
            let via_scan = fit.aligned_from_scan.point(scan_from_generic.point(p));
            assert!(via_fit.distance(via_scan) < 1e-3, "{via_fit} vs {via_scan}");
        }
    }

    #[test]
    fn key_points_coincide_in_the_cylindrical_chart_after_global_adaptation() {
        // DESIGN §2b's property of the whole global step, on a target that is not a similarity of the
        // source: a different person (wider eyes, longer face), in metres, rotated.
        let generic = generic_landmarks();
        let mut person = generic;
        for (p, g) in person.iter_mut().zip(generic) {
            *p = Vec3::new(g.x * 1.12, g.y * 1.2 + 3.0, g.z * 0.9);
        }
        let scan = DAffine3::from_mat3_translation(
            DMat3::from_rotation_y(-0.5) * DMat3::from_rotation_x(0.35) * 0.001,
            DVec3::new(0.2, 1.5, -0.3),
        );
        let target = transform_all(&person, &scan);
        let (tk, sk) = (
            KeyPoints::from_landmarks(&target),
            KeyPoints::from_landmarks(&generic),
        );
        let fit = global_fit(&tk, &sk, 1.35);
        let iod = tk.iod();
        let project = |p: Vec3| {
            let uv = fit.cylinder.project(p);
            glam::Vec2::new(uv.x * 1.35 * iod, uv.y)
        };
        let pairs = [
            (tk.right_eye, sk.right_eye),
            (tk.left_eye, sk.left_eye),
            (tk.centre, sk.centre),
            (tk.mouth, sk.mouth),
        ];
        for (t, s) in pairs {
            let a = project(fit.aligned_from_scan.point(t));
            let b = project(fit.aligned_from_generic.point(s));
            assert!(a.distance(b) < 1e-3 * iod, "{a} vs {b}");
        }
    }
}
