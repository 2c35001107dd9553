//! `FaceParams`: the parameters of one face, every one tied to an anthropometric figure, the generic's
//! values and the random persons drawn around it.

use crate::model::rng::Rng;

/// The parameters of one face, in millimetres unless named otherwise.
///
/// Generic values are adult means (sexes pooled, rounded) from L. G. Farkas, *Anthropometry of the Head
/// and Face*, 2nd ed., Raven Press 1994 (North American Caucasian norms), where the measurement exists
/// there; the rest (lip fullness, chin and cheekbone prominence, eye recess, forehead slope) are shape
/// amplitudes chosen so that the profile matches the soft-tissue profile norms of the same source
/// (nasal tip protrusion, lip positions) and named as such.
#[derive(Clone, Debug, PartialEq)]
pub struct FaceParams {
    /// en–en, intercanthal width (Farkas: 33.3 male, 31.8 female).
    pub intercanthal_width_mm: f32,
    /// ex–ex, biocular width (Farkas: 91.2 male, 87.8 female).
    pub biocular_width_mm: f32,
    /// ps–pi, height of the palpebral fissure (Farkas: 10.8 male, 10.4 female).
    pub eye_fissure_height_mm: f32,
    /// Height of the nasion above the line through the eye corners.
    pub nasion_height_mm: f32,
    /// n–sn, nose height (Farkas: 54.8 male, 50.6 female).
    pub nose_height_mm: f32,
    /// al–al, nose width (Farkas: 34.9 male, 31.4 female).
    pub nose_width_mm: f32,
    /// sn–prn, nasal tip protrusion (Farkas: 21.0 male, 19.4 female).
    pub nose_protrusion_mm: f32,
    /// sn–sto, upper lip height (Farkas: 22.3 male, 19.9 female).
    pub upper_lip_height_mm: f32,
    /// ch–ch, mouth width (Farkas: 54.5 male, 50.2 female; DESIGN's 50).
    pub mouth_width_mm: f32,
    /// ls–sto, upper vermilion height (Farkas: 8.9 male, 8.4 female).
    pub upper_vermilion_mm: f32,
    /// sto–li, lower vermilion height (Farkas: 9.7 male, 9.4 female).
    pub lower_vermilion_mm: f32,
    /// How far the vermilion lobes stand out from the lip skin (shape amplitude).
    pub lip_fullness_mm: f32,
    /// sto–gn, lower face height (Farkas: 49.8 male, 45.6 female); with n–sn and sn–sto this gives
    /// n–gn ≈ 120 (Farkas: 121.3 male, 112.8 female).
    pub lower_face_height_mm: f32,
    /// Forward prominence of the soft-tissue chin (pogonion) over the face plane (shape amplitude).
    pub chin_projection_mm: f32,
    /// Forward prominence of the cheekbones over the cheek (shape amplitude).
    pub cheekbone_prominence_mm: f32,
    /// Forward prominence of the brow ridge and glabella (shape amplitude).
    pub brow_ridge_mm: f32,
    /// How far the corneal apex sits behind the smooth face surface at the eye centre (shape amplitude).
    pub eye_recess_mm: f32,
    /// zy–zy, face width at the cheekbones (Farkas: 139.1 male, 130.0 female).
    pub face_width_mm: f32,
    /// go–go, mandible width (Farkas: 97.4 male, 90.0 female; here over soft tissue).
    pub jaw_width_mm: f32,
    /// eu–eu, head width (Farkas: 151.1 male, 144.1 female).
    pub head_width_mm: f32,
    /// Depth from the face front to the head's vertical axis: half of g–op, head length (Farkas: 196.8
    /// male, 185.1 female).
    pub head_depth_mm: f32,
    /// Backward inclination of the forehead from the vertical, degrees.
    pub forehead_slope_deg: f32,
}

impl FaceParams {
    /// The generic adult face: Farkas 1994 means (see the field docs).
    pub fn generic() -> Self {
        Self {
            intercanthal_width_mm: 33.0,
            biocular_width_mm: 90.0,
            eye_fissure_height_mm: 10.6,
            nasion_height_mm: 9.0,
            nose_height_mm: 53.0,
            nose_width_mm: 34.0,
            nose_protrusion_mm: 20.0,
            upper_lip_height_mm: 21.0,
            mouth_width_mm: 50.0,
            upper_vermilion_mm: 8.6,
            lower_vermilion_mm: 9.5,
            lip_fullness_mm: 4.0,
            lower_face_height_mm: 47.0,
            chin_projection_mm: 6.0,
            cheekbone_prominence_mm: 4.0,
            brow_ridge_mm: 3.5,
            eye_recess_mm: 4.0,
            face_width_mm: 136.0,
            jaw_width_mm: 100.0,
            head_width_mm: 150.0,
            head_depth_mm: 95.0,
            forehead_slope_deg: 12.0,
        }
    }

    /// A different person: every parameter of the generic scaled by its own factor, uniform in
    /// [0.8, 1.2] (±20 %), deterministic per seed (SplitMix64, no global state).
    pub fn person(seed: u64) -> Self {
        let mut rng = Rng::from_state(seed ^ 0x6A09_E667_F3BC_C909);
        let g = Self::generic();
        g.zip_with(&g, |v, _| v * (0.8 + 0.4 * rng.unit()))
    }

    /// The face a fraction `t` of the way from `self` to `other`, parameter by parameter: with
    /// `t` = 0.5, a person half as far from the generic (tests/sim_adapted.rs compares how an
    /// expression's transfer degrades with that distance).
    pub fn toward(&self, other: &Self, t: f32) -> Self {
        self.zip_with(other, |a, b| a + (b - a) * t)
    }

    /// Each parameter of `self` and `other` through `f`, in field order (which fixes the order of
    /// `person`'s random draws).
    fn zip_with(&self, other: &Self, mut f: impl FnMut(f32, f32) -> f32) -> Self {
        Self {
            intercanthal_width_mm: f(self.intercanthal_width_mm, other.intercanthal_width_mm),
            biocular_width_mm: f(self.biocular_width_mm, other.biocular_width_mm),
            eye_fissure_height_mm: f(self.eye_fissure_height_mm, other.eye_fissure_height_mm),
            nasion_height_mm: f(self.nasion_height_mm, other.nasion_height_mm),
            nose_height_mm: f(self.nose_height_mm, other.nose_height_mm),
            nose_width_mm: f(self.nose_width_mm, other.nose_width_mm),
            nose_protrusion_mm: f(self.nose_protrusion_mm, other.nose_protrusion_mm),
            upper_lip_height_mm: f(self.upper_lip_height_mm, other.upper_lip_height_mm),
            mouth_width_mm: f(self.mouth_width_mm, other.mouth_width_mm),
            upper_vermilion_mm: f(self.upper_vermilion_mm, other.upper_vermilion_mm),
            lower_vermilion_mm: f(self.lower_vermilion_mm, other.lower_vermilion_mm),
            lip_fullness_mm: f(self.lip_fullness_mm, other.lip_fullness_mm),
            lower_face_height_mm: f(self.lower_face_height_mm, other.lower_face_height_mm),
            chin_projection_mm: f(self.chin_projection_mm, other.chin_projection_mm),
            cheekbone_prominence_mm: f(self.cheekbone_prominence_mm, other.cheekbone_prominence_mm),
            brow_ridge_mm: f(self.brow_ridge_mm, other.brow_ridge_mm),
            eye_recess_mm: f(self.eye_recess_mm, other.eye_recess_mm),
            face_width_mm: f(self.face_width_mm, other.face_width_mm),
            jaw_width_mm: f(self.jaw_width_mm, other.jaw_width_mm),
            head_width_mm: f(self.head_width_mm, other.head_width_mm),
            head_depth_mm: f(self.head_depth_mm, other.head_depth_mm),
            forehead_slope_deg: f(self.forehead_slope_deg, other.forehead_slope_deg),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn half_way_to_a_person_halves_each_difference() {
        let (g, p) = (FaceParams::generic(), FaceParams::person(3));
        assert_eq!(g.toward(&p, 0.0), g);
        let half = g.toward(&p, 0.5);
        let expected = (g.mouth_width_mm + p.mouth_width_mm) / 2.0;
        assert!((half.mouth_width_mm - expected).abs() < 1e-4);
        let expected = (g.face_width_mm + p.face_width_mm) / 2.0;
        assert!((half.face_width_mm - expected).abs() < 1e-4);
        assert!((g.toward(&p, 1.0).nose_height_mm - p.nose_height_mm).abs() < 1e-4);
    }
}
