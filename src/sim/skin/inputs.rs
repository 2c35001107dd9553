//! What drives a built `Skin` between steps: the tissue pose (jaw, eyelids), the eyeballs it
//! slides over, the muscle pulls, and resetting or setting its positions.

use glam::{DAffine3, DVec3, Vec3};

use super::params::Pull;
use super::state::{EyeContact, Skin};

/// Skin this much farther than the eyeball's radius from its centre (as a fraction of the radius) is
/// the nearest it may come: the lid's own thickness, and room for a skin triangle's chord.
const EYE_CONTACT_MARGIN: f64 = 0.02;

/// Vertices within this many eyeball radii of an eye's centre at rest are the ones held.
const EYE_CONTACT_REACH: f64 = 1.8;

impl Skin {
    /// Moves the tissue anchors: vertex `i`'s anchor and rest target follow `pose[i]` (model
    /// coordinates, e.g. the jaw's rotation scaled by the vertex's jaw weight). An empty slice is the
    /// rest pose. Positions and velocities are not touched: the dynamics catches up.
    pub fn set_tissue_pose(&mut self, pose: &[DAffine3]) {
        if pose.len() != self.rest.len() {
            self.target.clone_from(&self.rest);
            self.tissue_normal.clone_from(&self.tissue_normal_rest);
            return;
        }
        let frame = self.frame;
        for (k, m) in pose.iter().enumerate() {
            let p_model = frame.origin + self.rest[k] * frame.length;
            self.target[k] = (m.transform_point3(p_model) - frame.origin) / frame.length;
            self.tissue_normal[k] = m
                .transform_vector3(self.tissue_normal_rest[k])
                .normalize_or(self.tissue_normal_rest[k]);
        }
    }

    /// The eyeballs, as spheres `(centre, radius)` in model coordinates: the skin near each may slide
    /// over it but not sink into it. A vertex nearer than the eyeball's radius (plus a margin for the
    /// lid's thickness) at rest may come no nearer than it is, so the rest shape stays at rest.
    pub fn set_eyeballs(&mut self, eyeballs: &[(Vec3, f32)]) {
        self.eye_contacts.clear();
        for &(centre, radius) in eyeballs {
            let centre = self.frame.to_sim(centre);
            let radius = f64::from(radius) / self.frame.length;
            if !(centre.is_finite() && radius.is_finite() && radius > 0.0) {
                continue;
            }
            for (k, p) in self.rest.iter().enumerate() {
                let d = p.distance(centre);
                if d < EYE_CONTACT_REACH * radius {
                    self.eye_contacts.push(EyeContact {
                        vertex: k as u32,
                        centre,
                        radius: (radius * (1.0 + EYE_CONTACT_MARGIN)).min(d),
                    });
                }
            }
        }
    }

    /// Replaces the muscle forces.
    pub fn set_pulls(&mut self, pulls: Vec<Pull>) {
        let n = self.x.len() as u32;
        self.pulls = pulls
            .into_iter()
            .filter(|p| p.vertex < n && p.magnitude.is_finite() && p.magnitude > 0.0)
            .collect();
    }

    /// Puts the skin back at rest (positions and velocities; pose and pulls are kept).
    pub fn reset(&mut self) {
        self.x.clone_from(&self.rest);
        self.v.iter_mut().for_each(|v| *v = DVec3::ZERO);
    }

    /// Sets positions (model coordinates) and zeroes velocities; a wrong length is ignored.
    pub fn set_positions(&mut self, positions: &[Vec3]) {
        if positions.len() == self.x.len() {
            for (x, p) in self.x.iter_mut().zip(positions) {
                *x = self.frame.to_sim(*p);
            }
            self.v.iter_mut().for_each(|v| *v = DVec3::ZERO);
        }
    }
}
