//! The features as a forward displacement over the base surface: brow ridge and orbits, cheekbones, nose,
//! lips, mentolabial sulcus and chin, and the lids over the eyeballs.

use super::chart::FaceShape;
use super::curves::{bell, gauss, smoothstep};
use super::head::TIP_FRACTION;

/// Lid thickness over the eyeball at the lid margin.
const LID_THICKNESS_MM: f32 = 2.2;

impl FaceShape {
    /// The brow ridge, glabella and the broad orbital depression: the part of the relief the eyes
    /// are placed against.
    pub(super) fn brow_and_socket(&self, x: f32, y: f32) -> f32 {
        let p = &self.params;
        let l = &self.levels;
        let brow_y = l.brow - 2.0 + 0.05 * (x - self.eye_x);
        let ridge = p.brow_ridge_mm
            * gauss((y - brow_y) / 6.5)
            * bell((x - self.eye_x + 4.0) / (self.ex_x - self.eye_x + 22.0));
        let glabella =
            0.9 * p.brow_ridge_mm * gauss(x / 11.0) * gauss((y - (l.nasion + 7.0)) / 9.0);
        let socket = -0.6 * p.eye_recess_mm * gauss((x - self.eye_x) / 17.0) * gauss(y / 12.0);
        ridge + glabella + socket
    }

    /// All features as a forward displacement over the base at frontal (x ≥ 0, Y), base depth `z`.
    pub(super) fn relief(&self, x: f32, y: f32, z: f32, soft: bool) -> f32 {
        let p = &self.params;
        let l = &self.levels;
        let mut d = self.brow_and_socket(x, y);
        if !soft {
            d += p.cheekbone_prominence_mm
                * gauss((x - 0.52 * p.biocular_width_mm) / 15.0)
                * gauss((y - (l.subnasale * 0.45)) / 13.0);
            d += p.chin_projection_mm * gauss(x / 17.0) * gauss((y - l.pogonion) / 13.0);
            return d;
        }
        // Cheekbones: over the zygomatic body, below and lateral to the eye.
        d += p.cheekbone_prominence_mm
            * gauss((x - 0.52 * p.biocular_width_mm) / 15.0)
            * gauss((y - (l.subnasale * 0.45)) / 13.0);
        d += self.nose(x, y);
        d += self.mouth(x, y);
        // Mentolabial sulcus and chin.
        let sulcus_y = l.labrale_inferius - 0.35 * (l.labrale_inferius - l.pogonion);
        d -= 2.2 * gauss((y - sulcus_y) / 5.0) * bell(x / 26.0);
        d += p.chin_projection_mm * gauss(x / 17.0) * gauss((y - l.pogonion) / 13.0);
        // The eye region: lids over the eyeball, the eyeball in the opening.
        let face = z + d;
        let eye_w = self.eye_region_weight(x, y);
        if eye_w > 0.0 {
            let ball = self.eyeball_front(x, y);
            let open = self.eye_opening_mask(x, y);
            let lid = ball + LID_THICKNESS_MM + self.lid_crease(x, y);
            let eye = lid + (ball - lid) * open;
            let blended = face + (eye - face) * eye_w;
            return blended - z;
        }
        d
    }

    /// Nose: dorsum ridge from nasion to tip, the tip lobule, the columella dropping to subnasale, and
    /// the alae.
    fn nose(&self, x: f32, y: f32) -> f32 {
        let p = &self.params;
        let l = &self.levels;
        let s = (l.nasion - y) / (l.nasion - l.subnasale);
        if !(-0.3..=1.15).contains(&s) {
            return 0.0;
        }
        let tip = p.nose_protrusion_mm;
        let root = 0.14 * tip;
        // Dorsum height above the face plane along the nose, rising to the tip, then the columella.
        let h = if s <= TIP_FRACTION {
            let q = (s / TIP_FRACTION).max(0.0);
            root + (tip - root) * q.powf(1.35)
        } else {
            let q = ((s - TIP_FRACTION) / (1.0 - TIP_FRACTION)).min(1.0);
            tip * (1.0 - q * q).max(0.0).sqrt()
        };
        let top_fade = smoothstep(-0.3, 0.02, s);
        let half_width = 7.0 + 9.0 * s.clamp(0.0, 1.0).powf(1.5);
        let dorsum = h * top_fade * bell(x / half_width);
        // Alae: rounded wings beside the tip, above subnasale.
        let ala_x = 0.5 * p.nose_width_mm - 5.5;
        let ala_y = l.subnasale + 5.5;
        let ala = 0.33
            * tip
            * bell(((x - ala_x) / 7.0).hypot((y - ala_y) / 6.5))
            * smoothstep(1.12, 0.95, s);
        let lateral_nostril =
            -1.4 * bell(((x - 0.2 * p.nose_width_mm) / 3.2).hypot((y - l.subnasale - 2.5) / 2.2));
        dorsum.max(ala) + 0.3 * dorsum.min(ala) + lateral_nostril * smoothstep(0.7, 0.95, s)
    }

    /// Lips: the upper lip skin and philtrum sloping forward from subnasale, the vermilion lobes, the
    /// line where the lips meet, and the mouth corners drawn back.
    fn mouth(&self, x: f32, y: f32) -> f32 {
        let p = &self.params;
        let l = &self.levels;
        let half = p.mouth_width_mm / 2.0;
        let across = bell(x / (half + 10.0));
        // Upper lip skin: rises from subnasale toward the vermilion border.
        let s = ((l.subnasale - y) / (l.subnasale - l.labrale_superius)).clamp(0.0, 1.0);
        let skin =
            0.55 * p.lip_fullness_mm * s * s * across * smoothstep(l.stomion - 4.0, l.stomion, y);
        let philtrum = 0.7
            * s
            * (gauss((x - 5.5) / 2.2) - 0.6 * gauss(x / 2.5))
            * smoothstep(l.labrale_superius - 1.0, l.labrale_superius + 2.0, y);
        let lobe = |x: f32| {
            let q = (1.0 - (x / half).powi(2)).max(0.0);
            q.powf(0.6) * smoothstep(0.0, 0.25, q)
        };
        let upper_c = l.stomion + 0.45 * p.upper_vermilion_mm;
        let upper =
            p.lip_fullness_mm * lobe(x) * gauss((y - upper_c) / (0.62 * p.upper_vermilion_mm));
        let lower_c = l.stomion - 0.5 * p.lower_vermilion_mm;
        let lower = 0.95
            * p.lip_fullness_mm
            * lobe(x * 0.97)
            * gauss((y - lower_c) / (0.62 * p.lower_vermilion_mm));
        let crease = -1.8 * gauss((y - l.stomion) / 1.1) * bell(x / (half + 1.5));
        let corner = -2.2 * gauss((x - half) / 6.0) * gauss((y - l.stomion) / 6.0);
        skin + philtrum + upper + lower + crease + corner
    }
}
