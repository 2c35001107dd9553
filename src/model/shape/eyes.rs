//! The eyes: the eyeball's place and visible front, the lid margins and the palpebral opening between
//! them.

use glam::Vec3;

use super::chart::FaceShape;
use super::curves::{bell, gauss, smoothstep};

/// Eyeball radius (axial length ≈ 24 mm).
pub const EYEBALL_RADIUS_MM: f32 = 12.0;

impl FaceShape {
    /// The left eyeball's centre and radius (mm, in the same frame as `point`); mirror x for the right.
    pub fn eyeball(&self) -> (Vec3, f32) {
        (
            Vec3::new(
                self.eye_x,
                0.0,
                self.eye_apex_z - EYEBALL_RADIUS_MM + self.z_shift,
            ),
            EYEBALL_RADIUS_MM,
        )
    }

    /// Weight of the eye region (lids on the eyeball) at (x, Y): 1 around the opening, 0 away from it.
    pub(super) fn eye_region_weight(&self, x: f32, y: f32) -> f32 {
        let a = (self.ex_x - self.en_x) / 2.0 + 5.0;
        let b = self.params.eye_fissure_height_mm / 2.0 + 7.0;
        let d = ((x - self.eye_x) / a).hypot(y / b);
        1.0 - smoothstep(0.75, 1.45, d)
    }

    /// The eyeball's visible front as a height field (a paraboloid of the eyeball's curvature, tilted
    /// so the medial canthus sits forward of the lateral one), before the z shift.
    pub(super) fn eyeball_front(&self, x: f32, y: f32) -> f32 {
        let dx = x - self.eye_x;
        self.eye_apex_z - (dx * dx + y * y) / (2.0 * EYEBALL_RADIUS_MM) - 0.22 * dx
    }

    /// A shallow supratarsal crease above the upper lid.
    pub(super) fn lid_crease(&self, x: f32, y: f32) -> f32 {
        let t = (x - self.en_x) / (self.ex_x - self.en_x);
        if !(-0.2..=1.2).contains(&t) {
            return 0.0;
        }
        let y_upper = self.upper_lid(t.clamp(0.0, 1.0));
        -0.9 * gauss((y - (y_upper + 3.5)) / 1.4) * bell((t - 0.5) / 0.7)
    }

    /// Upper lid margin height at t ∈ [0, 1] from en to ex (highest a little lateral of centre).
    fn upper_lid(&self, t: f32) -> f32 {
        let h = self.params.eye_fissure_height_mm;
        let q = (4.0 * t * (1.0 - t)).max(0.0);
        0.62 * h * q.powf(0.6) * (1.0 + 0.15 * (t - 0.5))
    }

    /// Lower lid margin height (negative) at t ∈ [0, 1].
    fn lower_lid(&self, t: f32) -> f32 {
        let h = self.params.eye_fissure_height_mm;
        let q = (4.0 * t * (1.0 - t)).max(0.0);
        -0.38 * h * q.powf(0.8) * (1.0 - 0.2 * (t - 0.5))
    }

    /// The opening's boundary at parameter t ∈ [0, 1): upper lid from en (0) to ex (0.5), then the
    /// lower lid back.
    pub(super) fn eye_opening_boundary(&self, t: f32) -> (f32, f32) {
        let t = t.rem_euclid(1.0);
        if t <= 0.5 {
            let s = t * 2.0;
            (self.en_x + (self.ex_x - self.en_x) * s, self.upper_lid(s))
        } else {
            let s = 2.0 - t * 2.0;
            (self.en_x + (self.ex_x - self.en_x) * s, self.lower_lid(s))
        }
    }

    /// 1 well inside the palpebral fissure, 0 on and outside the lid margins (soft over ~1.2 mm).
    pub(super) fn eye_opening_mask(&self, x: f32, y: f32) -> f32 {
        let t = (x - self.en_x) / (self.ex_x - self.en_x);
        if !(0.0..=1.0).contains(&t) {
            return 0.0;
        }
        let inside = (self.upper_lid(t) - y).min(y - self.lower_lid(t));
        let len = self.ex_x - self.en_x;
        let inside = inside.min(t * len).min((1.0 - t) * len);
        smoothstep(0.0, 1.2, inside)
    }
}
