//! The checks that refuse landmark sets no face has (eye corners on one point, the mouth on the eye
//! line). The landmarks' order and the key points of Eqs. 2–3 are `model::keypoints`'s, re-exported here.

use crate::io::landmarks::LANDMARK_NAMES;
pub use crate::model::keypoints::{KeyPoints, Landmarks};

/// Why a landmark set cannot drive the global adaptation.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LandmarkError {
    /// A coordinate is NaN or infinite.
    #[error("landmark {0} has a non-finite position")]
    NonFinite(&'static str),
    /// Two landmarks that must be apart coincide (or nearly).
    #[error("landmarks {0} and {1} are on top of each other; place each on its own corner")]
    Coincident(&'static str, &'static str),
    /// The mouth lies (almost) on the line through the eyes.
    #[error("the mouth corners lie on the line through the eyes; place them on the mouth")]
    MouthOnEyeLine,
    /// Left and right are swapped.
    #[error("the subject's left eye is on the image's left: left and right landmarks look swapped (\"left\" is the subject's side)")]
    Swapped,
}

/// Refuses landmark sets that are degenerate: coincident corners (closer than 5 % of the IOD, or the
/// eyes themselves closer than 1e-6 of the set's extent) or a mouth within 20 % of the IOD of the eye line.
pub fn check_landmarks(l: &Landmarks) -> Result<KeyPoints, LandmarkError> {
    for (i, p) in l.iter().enumerate() {
        if !p.is_finite() {
            return Err(LandmarkError::NonFinite(LANDMARK_NAMES[i]));
        }
    }
    let k = KeyPoints::from_landmarks(l);
    let extent = l
        .iter()
        .map(|p| p.distance(k.centre))
        .fold(0.0f32, f32::max);
    let iod = k.iod();
    if iod <= extent * 1e-6 || iod == 0.0 {
        return Err(LandmarkError::Coincident("right eye", "left eye"));
    }
    for i in 0..6 {
        for j in (i + 1)..6 {
            if l[i].distance(l[j]) < 0.05 * iod {
                return Err(LandmarkError::Coincident(
                    LANDMARK_NAMES[i],
                    LANDMARK_NAMES[j],
                ));
            }
        }
    }
    let eye_dir = (k.left_eye - k.right_eye) / iod;
    let to_mouth = k.mouth - k.centre;
    let off_line = (to_mouth - eye_dir * to_mouth.dot(eye_dir)).length();
    if off_line < 0.2 * iod {
        return Err(LandmarkError::MouthOnEyeLine);
    }
    Ok(k)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    pub(crate) fn frontal() -> Landmarks {
        [
            Vec3::new(-45.0, 0.0, -5.0),
            Vec3::new(-17.0, 0.0, -3.0),
            Vec3::new(17.0, 0.0, -3.0),
            Vec3::new(45.0, 0.0, -5.0),
            Vec3::new(-25.0, -70.0, 5.0),
            Vec3::new(25.0, -70.0, 5.0),
        ]
    }

    #[test]
    fn degenerate_sets_are_refused_with_a_reason() {
        let mut l = frontal();
        l[1] = l[0];
        assert!(matches!(
            check_landmarks(&l),
            Err(LandmarkError::Coincident(
                "right_eye_outer",
                "right_eye_inner"
            ))
        ));
        let mut l = frontal();
        l[4].y = 0.0;
        l[5].y = 0.0;
        l[4].x = -60.0;
        l[5].x = 60.0;
        assert_eq!(check_landmarks(&l), Err(LandmarkError::MouthOnEyeLine));
        let mut l = frontal();
        l[2].x = f32::NAN;
        assert!(check_landmarks(&l).is_err());
        assert!(check_landmarks(&frontal()).is_ok());
    }
}
