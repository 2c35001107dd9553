//! The six landmarks in a fixed order, the key points of Eqs. 2–3 and the inter-ocular distance (IOD,
//! DESIGN §2) that every stage measures lengths in. Here, below `synth`, `adapt` and `sim`, so they all
//! compute it one way.

use glam::Vec3;

/// The six landmarks in `LANDMARK_NAMES` order: right eye outer, right eye inner, left eye inner,
/// left eye outer, mouth right, mouth left (subject's sides).
pub type Landmarks = [Vec3; 6];

/// The key points of Eqs. 2–3.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KeyPoints {
    /// `p^re`, centre of the right eye (Eq. 2).
    pub right_eye: Vec3,
    /// `p^le`, centre of the left eye (Eq. 2).
    pub left_eye: Vec3,
    /// `p^c`, the centre between the eyes (Eq. 3).
    pub centre: Vec3,
    /// `p^m`, the centre of the mouth (Eq. 3).
    pub mouth: Vec3,
}

impl KeyPoints {
    /// Eqs. 2–3.
    pub fn from_landmarks(l: &Landmarks) -> Self {
        let right_eye = (l[0] + l[1]) * 0.5;
        let left_eye = (l[2] + l[3]) * 0.5;
        Self {
            right_eye,
            left_eye,
            centre: (right_eye + left_eye) * 0.5,
            mouth: (l[4] + l[5]) * 0.5,
        }
    }

    /// The inter-ocular distance `|p^le - p^re|` (DESIGN §2).
    pub fn iod(&self) -> f32 {
        iod(self.right_eye, self.left_eye)
    }
}

/// The inter-ocular distance (DESIGN §2): the distance between the two eye centres. `KeyPoints::iod`
/// takes them from the landmarks (Eq. 2); the simulation, which has no landmarks to hand, from the
/// eyeballs' centres.
pub fn iod(right_eye: Vec3, left_eye: Vec3) -> f32 {
    left_eye.distance(right_eye)
}

/// `KeyPoints::from_landmarks(l).iod()` in f64, for landmarks so far out (1e20 and beyond) that the f32
/// sums overflow to infinity.
pub fn iod_f64(l: &Landmarks) -> f64 {
    let right_eye = (l[0].as_dvec3() + l[1].as_dvec3()) * 0.5;
    let left_eye = (l[2].as_dvec3() + l[3].as_dvec3()) * 0.5;
    right_eye.distance(left_eye)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn key_points_are_the_means_of_eqs_2_and_3() {
        let l = [
            Vec3::new(-45.0, 0.0, -5.0),
            Vec3::new(-17.0, 0.0, -3.0),
            Vec3::new(17.0, 0.0, -3.0),
            Vec3::new(45.0, 0.0, -5.0),
            Vec3::new(-25.0, -70.0, 5.0),
            Vec3::new(25.0, -70.0, 5.0),
        ];
        let k = KeyPoints::from_landmarks(&l);
        assert_eq!(k.right_eye, Vec3::new(-31.0, 0.0, -4.0));
        assert_eq!(k.left_eye, Vec3::new(31.0, 0.0, -4.0));
        assert_eq!(k.centre, Vec3::new(0.0, 0.0, -4.0));
        assert_eq!(k.mouth, Vec3::new(0.0, -70.0, 5.0));
        assert_eq!(k.iod(), 62.0);
        assert_eq!(iod_f64(&l), 62.0);
    }
}
