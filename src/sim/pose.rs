//! Jaw rotation and eyelids: the rigid motions that move the tissue anchors of the skin (paper §2:
//! "muscle contraction or jaw rotation").
//!
//! - The jaw turns about the temporomandibular axis (`rig.jaw`: pivot and unit axis, positive opens)
//!   by an angle clamped to `[0, max_open_deg]`. Skin vertex `i` with jaw weight `w` has its anchor
//!   turned by `w · angle`, so the chin (w = 1) rides on the mandible and the cheeks are dragged
//!   along elastically; the mandible and the lower teeth turn by the full angle.
//! - Eyelids turn about the lateral axis through the eyeball's centre (so they slide over the
//!   eyeball instead of cutting into it). The gap between the two lid margins is measured at
//!   setup as the angle `g` between the mean upper and mean lower margin (the vertices of largest
//!   weight) about that axis; closure `c` turns the upper lid by `0.75 · c · g · w` and the lower by
//!   `0.25 · c · g · w` toward each other, so `c = 1` closes the eye and negative `c` opens it wider
//!   (clamped to `[-0.5, 1]`).

use glam::{DAffine3, DQuat, DVec3, Vec3};

use super::error::SimError;
use crate::io::rig::{Rig, WeightedVertex};

/// Share of the lid gap the upper lid travels on closing (the lower lid travels the rest).
const UPPER_LID_SHARE: f64 = 0.75;
/// The eyelid closure range.
pub const EYELID_RANGE: (f32, f32) = (-0.5, 1.0);

/// The mandible's pose: a rotation of `angle_rad` about `axis` through `pivot` (model coordinates).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JawPose {
    /// A point on the hinge axis.
    pub pivot: DVec3,
    /// Unit hinge axis.
    pub axis: DVec3,
    /// Opening angle, radians.
    pub angle_rad: f64,
}

impl JawPose {
    /// The rotation by `fraction` of the angle, as a model-space transform.
    pub fn transform(&self, fraction: f64) -> DAffine3 {
        rotation_about(self.pivot, self.axis, self.angle_rad * fraction)
    }
}

fn rotation_about(pivot: DVec3, axis: DVec3, angle: f64) -> DAffine3 {
    if angle == 0.0 {
        return DAffine3::IDENTITY;
    }
    DAffine3::from_translation(pivot)
        * DAffine3::from_quat(DQuat::from_axis_angle(axis, angle))
        * DAffine3::from_translation(-pivot)
}

/// One eye's lids.
#[derive(Clone, Debug, PartialEq)]
struct Lids {
    centre: DVec3,
    upper: Vec<(u32, f64)>,
    lower: Vec<(u32, f64)>,
    /// Signed angle (about `PoseRig::lateral`) from the upper margin to the lower margin.
    gap_rad: f64,
}

/// The jaw and eyelid rig of one model, validated against its skin.
#[derive(Clone, Debug, PartialEq)]
pub struct PoseRig {
    pivot: DVec3,
    lateral: DVec3,
    max_open_deg: f32,
    jaw_weights: Vec<(u32, f64)>,
    lids: Vec<Lids>,
    vertex_count: usize,
}

impl PoseRig {
    /// Reads the jaw and eyelid parts of `rig` for a skin with `rest` positions (model units).
    pub fn new(rig: &Rig, rest: &[Vec3]) -> Result<Self, SimError> {
        let n = rest.len();
        let check = |what: &str, list: &[WeightedVertex]| -> Result<Vec<(u32, f64)>, SimError> {
            list.iter()
                .map(|w| {
                    if (w.vertex as usize) < n {
                        Ok((w.vertex, f64::from(w.weight.clamp(0.0, 1.0))))
                    } else {
                        Err(SimError::OutOfRange {
                            what: format!("region {what}"),
                            index: w.vertex,
                            count: n,
                        })
                    }
                })
                .collect()
        };
        let axis = Vec3::from(rig.jaw.axis).as_dvec3();
        let lateral = if axis.length_squared() > 1e-12 {
            axis.normalize()
        } else {
            DVec3::X
        };
        if rig.eyes.len() < 2 {
            return Err(SimError::MissingEyes(rig.eyes.len()));
        }
        let regions = &rig.regions;
        let mut lids = Vec::new();
        for (eye, (upper, lower, name)) in rig.eyes.iter().zip([
            (
                &regions.upper_eyelid_right,
                &regions.lower_eyelid_right,
                "right",
            ),
            (
                &regions.upper_eyelid_left,
                &regions.lower_eyelid_left,
                "left",
            ),
        ]) {
            let upper = check(&format!("upper_eyelid_{name}"), upper)?;
            let lower = check(&format!("lower_eyelid_{name}"), lower)?;
            let centre = Vec3::from(eye.centre).as_dvec3();
            let gap_rad = lid_gap(rest, centre, lateral, &upper, &lower);
            lids.push(Lids {
                centre,
                upper,
                lower,
                gap_rad,
            });
        }
        Ok(Self {
            pivot: Vec3::from(rig.jaw.pivot).as_dvec3(),
            lateral,
            max_open_deg: rig.jaw.max_open_deg.max(0.0),
            jaw_weights: check("jaw", &regions.jaw)?,
            lids,
            vertex_count: n,
        })
    }

    /// The largest jaw opening, degrees.
    pub fn max_open_deg(&self) -> f32 {
        self.max_open_deg
    }

    /// The jaw pose for an opening of `jaw_deg` (clamped to `[0, max_open_deg]`).
    pub fn jaw(&self, jaw_deg: f32) -> JawPose {
        let deg = if jaw_deg.is_finite() {
            jaw_deg.clamp(0.0, self.max_open_deg)
        } else {
            0.0
        };
        JawPose {
            pivot: self.pivot,
            axis: self.lateral,
            angle_rad: f64::from(deg).to_radians(),
        }
    }

    /// Per-vertex anchor transforms (model coordinates) for the jaw at `jaw` and the eyelids at
    /// closure `eyelids` (the subject's right eye, then the left); the identity where neither acts.
    pub fn tissue_pose(&self, jaw: &JawPose, eyelids: [f32; 2]) -> Vec<DAffine3> {
        let mut pose = vec![DAffine3::IDENTITY; self.vertex_count];
        for &(v, w) in &self.jaw_weights {
            pose[v as usize] = jaw.transform(w);
        }
        for (lids, closure) in self.lids.iter().zip(eyelids) {
            let c = if closure.is_finite() {
                f64::from(closure.clamp(EYELID_RANGE.0, EYELID_RANGE.1))
            } else {
                0.0
            };
            if c == 0.0 {
                continue;
            }
            let upper = c * UPPER_LID_SHARE * lids.gap_rad;
            let lower = -c * (1.0 - UPPER_LID_SHARE) * lids.gap_rad;
            for (list, angle) in [(&lids.upper, upper), (&lids.lower, lower)] {
                for &(v, w) in list {
                    let lid = rotation_about(lids.centre, self.lateral, angle * w);
                    pose[v as usize] = lid * pose[v as usize];
                }
            }
        }
        pose
    }
}

/// Signed angle about `axis` from the upper lid margin to the lower one, seen from `centre`.
fn lid_gap(
    rest: &[Vec3],
    centre: DVec3,
    axis: DVec3,
    upper: &[(u32, f64)],
    lower: &[(u32, f64)],
) -> f64 {
    let margin = |list: &[(u32, f64)]| -> Option<DVec3> {
        let top = list.iter().map(|(_, w)| *w).fold(0.0, f64::max);
        if top <= 0.0 {
            return None;
        }
        let mut sum = DVec3::ZERO;
        for &(v, w) in list {
            if w >= 0.99 * top {
                let r = rest[v as usize].as_dvec3() - centre;
                sum += (r - axis * r.dot(axis)).normalize_or_zero();
            }
        }
        (sum.length_squared() > 0.0).then(|| sum.normalize())
    };
    match (margin(upper), margin(lower)) {
        (Some(u), Some(l)) => u.cross(l).dot(axis).atan2(u.dot(l)),
        _ => 0.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jaw_opening_moves_the_chin_down() {
        let jaw = JawPose {
            pivot: DVec3::new(0.0, -10.0, -80.0),
            axis: DVec3::X,
            angle_rad: 20f64.to_radians(),
        };
        let chin = DVec3::new(0.0, -70.0, 20.0);
        let moved = jaw.transform(1.0).transform_point3(chin);
        assert!(moved.y < chin.y - 10.0, "chin went to {moved:?}");
        let half = jaw.transform(0.5).transform_point3(chin);
        assert!(half.y < chin.y && half.y > moved.y);
    }
}
