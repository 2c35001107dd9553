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

    /// A person of the realistic family: each parameter the generic's times `1 + δ`, where δ is a
    /// Gaussian whose standard deviation is the parameter's `SPREAD` (5.5–7.5 %, Farkas-style) and which
    /// is correlated with the others through the four principal modes of `MODE_LOADINGS` (overall size,
    /// face height against width, nose with midface, jaw) plus an independent part. Every draw is a
    /// standard normal truncated at ±`TRUNCATION_SD` and rescaled to unit variance, and every factor is
    /// clamped into the uniform family's [0.8, 1.2] box, so a realistic person is always a face the
    /// uniform family could have drawn. Deterministic per seed, a different stream from `person`.
    pub fn realistic_person(seed: u64) -> Self {
        let mut rng = Rng::from_state(seed ^ 0xBB67_AE85_84CA_A73B);
        let modes: [f32; MODE_COUNT] = std::array::from_fn(|_| truncated_normal(&mut rng));
        let factors: [f32; PARAM_COUNT] = std::array::from_fn(|i| {
            let shared: f32 = (0..MODE_COUNT)
                .map(|k| MODE_LOADINGS[i][k] * modes[k])
                .sum();
            let own = independent_spread(i) * truncated_normal(&mut rng);
            (1.0 + shared + own).clamp(0.8, 1.2)
        });
        let mut i = 0;
        let g = Self::generic();
        g.zip_with(&g, |v, _| {
            i += 1;
            v * factors[i - 1]
        })
    }

    /// The parameters in field order (the order of `PARAM_NAMES`, `SPREAD` and `MODE_LOADINGS`).
    pub fn values(&self) -> [f32; PARAM_COUNT] {
        let mut out = [0.0; PARAM_COUNT];
        let mut i = 0;
        self.zip_with(self, |v, _| {
            out[i] = v;
            i += 1;
            v
        });
        out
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

/// Number of `FaceParams` fields.
pub const PARAM_COUNT: usize = 22;

/// The fields' names in field order.
pub const PARAM_NAMES: [&str; PARAM_COUNT] = [
    "intercanthal_width_mm",
    "biocular_width_mm",
    "eye_fissure_height_mm",
    "nasion_height_mm",
    "nose_height_mm",
    "nose_width_mm",
    "nose_protrusion_mm",
    "upper_lip_height_mm",
    "mouth_width_mm",
    "upper_vermilion_mm",
    "lower_vermilion_mm",
    "lip_fullness_mm",
    "lower_face_height_mm",
    "chin_projection_mm",
    "cheekbone_prominence_mm",
    "brow_ridge_mm",
    "eye_recess_mm",
    "face_width_mm",
    "jaw_width_mm",
    "head_width_mm",
    "head_depth_mm",
    "forehead_slope_deg",
];

/// Standard deviation of each parameter in the realistic family, as a fraction of the generic's value,
/// in field order. Farkas 1994 reports coefficients of variation of about 4–5 % for the large widths
/// (zy–zy, eu–eu, ex–ex), 6–8 % for the nose, mouth and lower-face measures and more for small
/// soft-tissue measures; the family keeps every one inside the 5–8 % band (5.5 % for the large widths,
/// 7.5 % for the shape amplitudes).
pub const SPREAD: [f32; PARAM_COUNT] = [
    0.070, 0.055, 0.070, 0.075, 0.065, 0.070, 0.075, 0.070, 0.065, 0.075, 0.075, //
    0.075, 0.070, 0.075, 0.075, 0.075, 0.075, 0.055, 0.065, 0.055, 0.055, 0.075,
];

/// Number of principal modes of the realistic family.
pub const MODE_COUNT: usize = 4;

/// The modes' names, in column order of `MODE_LOADINGS`.
pub const MODE_NAMES: [&str; MODE_COUNT] = ["size", "height_vs_width", "nose_with_midface", "jaw"];

/// Fractional change of each parameter (row, field order) per standard deviation of each mode (column):
/// size scales every length alike; height-against-width lengthens the face's vertical measures and
/// narrows its widths (the facial index); nose-with-midface enlarges the nose together with the midface
/// height and projection (nasion, upper lip, cheekbones); jaw widens and lengthens the mandible and
/// projects the chin. The rest of each parameter's `SPREAD` is its own.
pub const MODE_LOADINGS: [[f32; MODE_COUNT]; PARAM_COUNT] = [
    [0.035, -0.015, 0.020, 0.0], // intercanthal width
    [0.035, -0.015, 0.0, 0.0],   // biocular width
    [0.035, 0.0, 0.0, 0.0],      // eye fissure height
    [0.035, 0.015, 0.030, 0.0],  // nasion height
    [0.035, 0.025, 0.030, 0.0],  // nose height
    [0.035, -0.015, 0.035, 0.0], // nose width
    [0.035, 0.0, 0.045, 0.0],    // nose protrusion
    [0.035, 0.025, 0.025, 0.0],  // upper lip height
    [0.035, -0.015, 0.0, 0.010], // mouth width
    [0.035, 0.0, 0.0, 0.0],      // upper vermilion
    [0.035, 0.0, 0.0, 0.0],      // lower vermilion
    [0.035, 0.0, 0.0, 0.0],      // lip fullness
    [0.035, 0.030, 0.0, 0.035],  // lower face height
    [0.035, 0.0, 0.0, 0.050],    // chin projection
    [0.035, 0.0, 0.030, 0.0],    // cheekbone prominence
    [0.035, 0.0, 0.015, 0.0],    // brow ridge
    [0.035, 0.0, 0.0, 0.0],      // eye recess
    [0.035, -0.025, 0.0, 0.015], // face width
    [0.035, -0.020, 0.0, 0.040], // jaw width
    [0.035, -0.020, 0.0, 0.0],   // head width
    [0.035, 0.0, 0.0, 0.0],      // head depth
    [0.0, 0.0, 0.0, 0.0],        // forehead slope
];

/// Where the realistic family truncates its standard normal draws, in standard deviations.
pub const TRUNCATION_SD: f32 = 2.5;

/// Standard deviation of a standard normal truncated at ±`TRUNCATION_SD`: 1 − 2aφ(a)/(2Φ(a) − 1) is its
/// variance for a = 2.5.
const TRUNCATED_SD: f32 = 0.954_5;

/// The part of parameter `i`'s spread its modes leave over: √(SPREAD² − Σ loading²).
fn independent_spread(i: usize) -> f32 {
    let shared: f32 = MODE_LOADINGS[i].iter().map(|l| l * l).sum();
    (SPREAD[i] * SPREAD[i] - shared).max(0.0).sqrt()
}

/// The realistic family's designed correlation of parameters `i` and `j` (before truncation and the
/// clamp, which change it by well under 0.01): the modes' shared covariance over the two spreads.
pub fn designed_correlation(i: usize, j: usize) -> f32 {
    if i == j {
        return 1.0;
    }
    let shared: f32 = (0..MODE_COUNT)
        .map(|k| MODE_LOADINGS[i][k] * MODE_LOADINGS[j][k])
        .sum();
    shared / (SPREAD[i] * SPREAD[j])
}

/// A standard normal draw truncated at ±`TRUNCATION_SD` (redrawn outside) and rescaled to unit variance:
/// Box–Muller on two uniforms.
fn truncated_normal(rng: &mut Rng) -> f32 {
    loop {
        let (u1, u2) = (rng.unit(), rng.unit());
        // 1 − u1 lies in (0, 1], so the logarithm is finite.
        let z = (-2.0 * (1.0 - u1).ln()).sqrt() * (std::f32::consts::TAU * u2).cos();
        if z.abs() <= TRUNCATION_SD {
            return z / TRUNCATED_SD;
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
