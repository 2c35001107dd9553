//! The surface of a `FaceShape`: the base section plus the relief over the face, turned under the chin
//! and down the neck below the jaw line; the bony surface; normals.

use glam::{Vec2, Vec3};

use super::chart::FaceShape;
use super::head::{front_fade, section_point};

/// Radius of the turn under the chin and the mandible's lower border.
const JAW_TURN_RADIUS_MM: f32 = 10.0;

impl FaceShape {
    /// The surface point (mm) at chart point `c`; defined and smooth over the whole chart, including the
    /// eye openings (the eyeball's front) and the mouth (closed lips). Exactly mirror-symmetric:
    /// `point((-u, v))` is `point((u, v))` with x negated.
    pub fn point(&self, c: Vec2) -> Vec3 {
        let (phi, y) = self.warp(Vec2::new(c.x.abs(), c.y));
        let mut p = self.point_unshifted((phi, y));
        p.z += self.z_shift;
        if c.x < 0.0 {
            p.x = -p.x;
        }
        p
    }

    /// The outward unit normal of the surface at chart point `c` (central differences in the chart).
    pub fn normal(&self, c: Vec2) -> Vec3 {
        let h = 0.05;
        let du = self.point(c + Vec2::new(h, 0.0)) - self.point(c - Vec2::new(h, 0.0));
        let dv = self.point(c + Vec2::new(0.0, h)) - self.point(c - Vec2::new(0.0, h));
        du.cross(dv).normalize_or_zero()
    }

    /// The outward unit normal of the bony surface (`bone_point`) at chart point `c`.
    pub fn normal_bone(&self, c: Vec2) -> Vec3 {
        let h = 0.05;
        let du = self.bone_point(c + Vec2::new(h, 0.0)) - self.bone_point(c - Vec2::new(h, 0.0));
        let dv = self.bone_point(c + Vec2::new(0.0, h)) - self.bone_point(c - Vec2::new(0.0, h));
        du.cross(dv).normalize_or_zero()
    }

    /// The surface at (φ ≥ 0, Y) before the z shift.
    pub(super) fn point_unshifted(&self, at: (f32, f32)) -> Vec3 {
        self.surface(at, true)
    }

    /// The bony relief only (no nose, lips or lids; the eye openings smoothed over): what the skull's
    /// outer surface parallels, for chart point `c`.
    pub fn bone_point(&self, c: Vec2) -> Vec3 {
        let (phi, y) = self.warp(Vec2::new(c.x.abs(), c.y));
        let mut p = self.surface((phi, y), false);
        p.z += self.z_shift;
        if c.x < 0.0 {
            p.x = -p.x;
        }
        p
    }

    /// The surface at (φ ≥ 0, Y) before the z shift; `soft` adds the soft-tissue features.
    fn surface(&self, (phi, y_lin): (f32, f32), soft: bool) -> Vec3 {
        let jaw_y = self.jaw_line(phi);
        if y_lin >= jaw_y {
            let (x, z) = self.section(phi, y_lin);
            let fade = front_fade(phi);
            Vec3::new(x, y_lin, z + fade * self.relief(x, y_lin, z, soft))
        } else {
            // Below the jaw line: turn under (radius R), run back along the shelf, turn down the neck.
            let t = jaw_y - y_lin;
            let (x, z) = self.section(phi, jaw_y);
            let fade = front_fade(phi);
            let top = Vec3::new(x, jaw_y, z + fade * self.relief(x, jaw_y, z, soft));
            let inward = {
                // Along increasing φ the section runs from the front (+z) toward +x; turning its
                // tangent (tx, tz) to (tz, −tx) points toward the axis.
                // Central difference, mirrored across φ = 0, so the midline's normal has no x part.
                let h = 1e-3;
                let (x1, z1) = self.section(phi + h, jaw_y);
                let (x0, z0) = self.section((phi - h).abs(), jaw_y);
                let x0 = if phi < h { -x0 } else { x0 };
                let tangent = Vec2::new(x1 - x0, z1 - z0).normalize_or_zero();
                Vec2::new(tangent.y, -tangent.x)
            };
            let r = JAW_TURN_RADIUS_MM;
            let arc = std::f32::consts::FRAC_PI_2 * r;
            let shelf = 8.0 + 30.0 * phi.cos().max(0.0).powi(2);
            let r2 = 8.0;
            let arc2 = std::f32::consts::FRAC_PI_2 * r2;
            let (down, back) = if t <= arc {
                let a = t / r;
                (r * a.sin(), r * (1.0 - a.cos()))
            } else if t <= arc + shelf {
                let s = t - arc;
                (r + 0.25 * s, r + s)
            } else if t <= arc + shelf + arc2 {
                let b = (t - arc - shelf) / r2;
                (
                    r + 0.25 * shelf + r2 * (1.0 - b.cos()) + 0.25 * r2 * b.sin(),
                    r + shelf + r2 * b.sin(),
                )
            } else {
                let s = t - arc - shelf - arc2;
                (r + 0.25 * shelf + r2 * 1.25 + s, r + shelf + r2)
            };
            Vec3::new(
                top.x + inward.x * back,
                jaw_y - down,
                top.z + inward.y * back,
            )
        }
    }

    /// Height of the mandible's lower border (where the surface turns under) at angle φ: 45° below
    /// the turn's start is gnathion at the front; it rises to the angle of the jaw near φ ≈ 75°.
    pub(super) fn jaw_line(&self, phi: f32) -> f32 {
        let front = self.levels.gnathion + JAW_TURN_RADIUS_MM * std::f32::consts::FRAC_PI_4;
        let gonion = self.levels.stomion - 0.35 * self.params.lower_face_height_mm;
        let t = (phi.abs() / 1.3).min(1.0);
        let rise = t * t * (3.0 - 2.0 * t);
        front + (gonion - front) * rise + 25.0 * (phi.abs() - 1.3).max(0.0)
    }

    /// Base cross-section point (x, z) at angle φ ≥ 0 and height Y.
    pub(super) fn section(&self, phi: f32, y: f32) -> (f32, f32) {
        section_point(&self.params, &self.levels, phi, y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::shape::FaceParams;

    #[test]
    fn the_generic_has_farkas_proportions_at_its_landmarks() {
        let shape = FaceShape::new(FaceParams::generic());
        let at = |n: &str| shape.point(FaceShape::landmark_chart(n).unwrap());
        let en = at("left_eye_inner").distance(at("right_eye_inner"));
        let ex = at("left_eye_outer").distance(at("right_eye_outer"));
        let ch = at("mouth_left").distance(at("mouth_right"));
        assert!((en - 33.0).abs() < 0.5, "en–en {en}");
        assert!((ex - 90.0).abs() < 0.5, "ex–ex {ex}");
        assert!((ch - 50.0).abs() < 0.5, "ch–ch {ch}");
        let prn = at("pronasale");
        let sn = at("subnasale");
        assert!(
            (prn.z - sn.z - 20.0).abs() < 3.0,
            "tip protrusion {}",
            prn.z - sn.z
        );
        let mid = (at("left_eye_inner")
            + at("left_eye_outer")
            + at("right_eye_inner")
            + at("right_eye_outer"))
            / 4.0;
        assert!(mid.length() < 1e-3, "mid-eye {mid}");
    }

    #[test]
    fn a_person_is_deterministic_and_different() {
        assert_eq!(FaceParams::person(7), FaceParams::person(7));
        assert_ne!(FaceParams::person(7), FaceParams::person(8));
        let g = FaceParams::generic();
        let p = FaceParams::person(7);
        let ratio = p.mouth_width_mm / g.mouth_width_mm;
        assert!((0.8..=1.2).contains(&ratio));
        // The landmarks land on the person's own measurements.
        let shape = FaceShape::new(p.clone());
        let at = |n: &str| shape.point(FaceShape::landmark_chart(n).unwrap());
        let ch = at("mouth_left").distance(at("mouth_right"));
        assert!(
            (ch - p.mouth_width_mm).abs() < 0.5,
            "{ch} vs {}",
            p.mouth_width_mm
        );
    }

    #[test]
    fn the_surface_is_mirror_symmetric_and_finite_over_the_chart() {
        for seed in 1..=8 {
            let shape = FaceShape::new(FaceParams::person(seed));
            check_symmetric_and_finite(&shape);
        }
        check_symmetric_and_finite(&FaceShape::new(FaceParams::generic()));
    }

    fn check_symmetric_and_finite(shape: &FaceShape) {
        let (lo, hi) = FaceShape::chart_bounds();
        for i in 0..=40 {
            for j in 0..=40 {
                let c = lo + (hi - lo) * Vec2::new(i as f32 / 40.0, j as f32 / 40.0);
                let p = shape.point(c);
                let q = shape.point(Vec2::new(-c.x, c.y));
                assert!(p.is_finite());
                assert!(
                    (p.x + q.x).abs() < 1e-5
                        && (p.y - q.y).abs() < 1e-5
                        && (p.z - q.z).abs() < 1e-5,
                    "{c} {p} {q}"
                );
            }
        }
    }
}
