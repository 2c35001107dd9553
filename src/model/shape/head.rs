//! The smooth head before features: the anatomical levels a face is measured at, and the horizontal
//! superellipse cross-sections (width from the head, face and jaw widths, depth from the midline
//! profile) that give a base point for each angle and height.

use super::curves::{smooth_interp, smoothstep};
use super::params::FaceParams;

/// Chart height above the eye line (mid-forehead, below the hairline).
const CHART_TOP_MM: f32 = 62.0;
/// Superellipse exponent of the horizontal cross-sections (2 = ellipse; larger = flatter face front).
const SECTION_EXPONENT: f32 = 2.6;
/// Position of the nose tip (pronasale) between nasion (0) and subnasale (1), from Farkas' nasal tip
/// protrusion and nose height: the tip lies about 9 mm above subnasale on a 53 mm nose.
pub(super) const TIP_FRACTION: f32 = 0.83;

/// Heights (Y, mm) of the anatomical levels the person warp is exact at, bottom to top.
#[derive(Clone, Copy, Debug)]
pub(super) struct Levels {
    pub(super) gnathion: f32,
    pub(super) pogonion: f32,
    pub(super) labrale_inferius: f32,
    pub(super) stomion: f32,
    pub(super) labrale_superius: f32,
    pub(super) subnasale: f32,
    pub(super) pronasale: f32,
    pub(super) nasion: f32,
    pub(super) brow: f32,
    pub(super) top: f32,
}

impl Levels {
    pub(super) fn of(p: &FaceParams) -> Self {
        let nasion = p.nasion_height_mm;
        let subnasale = nasion - p.nose_height_mm;
        let stomion = subnasale - p.upper_lip_height_mm;
        let gnathion = stomion - p.lower_face_height_mm;
        Self {
            gnathion,
            pogonion: gnathion + 0.3 * p.lower_face_height_mm,
            labrale_inferius: stomion - p.lower_vermilion_mm,
            stomion,
            labrale_superius: stomion + p.upper_vermilion_mm,
            subnasale,
            pronasale: subnasale + (1.0 - TIP_FRACTION) * p.nose_height_mm,
            nasion,
            brow: nasion + 1.1 * p.eye_fissure_height_mm,
            top: nasion + (CHART_TOP_MM - 9.0) * p.nose_height_mm / 53.0,
        }
    }

    pub(super) fn knots(&self) -> [f32; 11] {
        [
            self.gnathion,
            self.pogonion,
            self.labrale_inferius,
            self.stomion,
            self.labrale_superius,
            self.subnasale,
            self.pronasale,
            0.0,
            self.nasion,
            self.brow,
            self.top,
        ]
    }
}

/// Half-width (mm) of the head's cross-section at height Y: head width above the ears, face width at
/// the cheekbones, mandible width at the jaw angle.
fn half_width(p: &FaceParams, y: f32) -> f32 {
    let l = Levels::of(p);
    let gonion_y = l.stomion - 0.35 * p.lower_face_height_mm;
    let ys = [
        l.gnathion - 30.0,
        l.gnathion,
        gonion_y,
        l.subnasale,
        0.0,
        l.top - 25.0,
        l.top + 20.0,
    ];
    let ws = [
        0.5 * p.jaw_width_mm - 4.0,
        0.5 * p.jaw_width_mm,
        0.5 * p.jaw_width_mm + 6.0,
        0.5 * p.face_width_mm,
        0.5 * p.head_width_mm - 3.0,
        0.5 * p.head_width_mm,
        0.5 * p.head_width_mm - 8.0,
    ];
    smooth_interp(&ys, &ws, y)
}

/// The angle φ ≥ 0 at which the base section at height Y reaches frontal x.
pub(super) fn phi_of_x(p: &FaceParams, x: f32, y: f32) -> f32 {
    let levels = Levels::of(p);
    let (mut lo, mut hi) = (0.0f32, std::f32::consts::FRAC_PI_2);
    if x <= 0.0 {
        return 0.0;
    }
    // x grows monotonically with φ on the convex section: bisect.
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if section_point(p, &levels, mid, y).0 < x {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Base cross-section point (x, z) at polar angle φ ≥ 0 about the head's axis and height Y: the
/// superellipse |x/W|^n + |(z + A)/D|^n = 1 (W the half-width, D the front depth from the axis at
/// z = −A), parametrised by the polar angle so the chart is regular at the midline.
pub(super) fn section_point(p: &FaceParams, levels: &Levels, phi: f32, y: f32) -> (f32, f32) {
    let w = half_width(p, y);
    let a = p.head_depth_mm;
    let d = a + profile_of(p, levels, y);
    let (s, c) = phi.sin_cos();
    let n = SECTION_EXPONENT;
    let r = ((s.abs() / w).powf(n) + (c.abs() / d).powf(n)).powf(-1.0 / n);
    (r * s.abs(), -a + r * c)
}

/// The midline profile of the smooth head before features (z at φ = 0): the lower face leans back
/// slightly below the glabella, the forehead slopes back above it and curves over toward the crown.
/// Built from its slope, which eases from one inclination to the other, so the profile is C1.
fn profile_of(p: &FaceParams, levels: &Levels, y: f32) -> f32 {
    let glabella = levels.nasion + 6.0;
    let lower = 0.06;
    let upper = p.forehead_slope_deg.to_radians().tan();
    // dz/dy = lower − (lower + upper)·smoothstep((y − y0)/L) − max(0, y − glabella)/R.
    let (y0, l) = (glabella - 10.0, 30.0);
    let t = (y - y0) / l;
    let eased = if t <= 0.0 {
        0.0
    } else if t <= 1.0 {
        t * t * t - 0.5 * t * t * t * t
    } else {
        t - 0.5
    };
    let h = (y - glabella).max(0.0);
    lower * (y - glabella) - (lower + upper) * l * eased - h * h / (2.0 * 110.0)
}

/// Features fade out toward the ears.
pub(super) fn front_fade(phi: f32) -> f32 {
    1.0 - smoothstep(0.95, 1.35, phi.abs())
}
