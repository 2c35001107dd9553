//! The realistic family's departures from the parametric face (`model::shape`), per person: soft-tissue
//! thickness as an offset along the skin's normal, then a smooth warp of 3D space (left/right asymmetry
//! of widths and heights, a deviated nose, and a low-frequency flow of the face's regions).
//!
//! Why: the parametric face is a function over the generic's cylindrical chart, and a person of it puts
//! each chart point where the cylinder about the same axis would put it after a per-level stretch. Paper
//! mode projects along that cylinder's rays (Eqs. 17–19), so on such a person it is favoured by
//! construction. The warp moves every anatomical point sideways along the surface by millimetres and
//! bends the surface, by amounts no method knows, so the truth's chart is no longer that cylinder; the
//! truth stays exact because the truth correspondence is this same map of the same chart point.
//!
//! The space warp is `p ↦ p + d(p)` with `d` smooth and Lipschitz with constant below 1
//! (`PersonWarp::lipschitz_bound`), hence injective: it cannot fold the surface. The thickness offset
//! is at most `MAX_TISSUE_MM` and only where the skin is gently curved (cheeks, forehead, jowls, under
//! the chin; zero at the eyes, nose and lips), far below the radii of curvature there.

use glam::{Vec2, Vec3};

use crate::model::shape::FaceShape;

use super::rng::Rng;

/// Largest soft-tissue thickness change, mm (either sign).
pub const MAX_TISSUE_MM: f32 = 2.0;
/// Standard deviation of a tissue pad's thickness change, mm.
const TISSUE_SD_MM: f32 = 1.0;
/// Range of the left/right asymmetry of lateral distances (eye and mouth corners, cheeks from the
/// midsagittal plane), as a fraction: |left − right| / mean.
pub const LATERAL_ASYMMETRY: (f32, f32) = (0.01, 0.03);
/// Range of the height difference of the left and right eye (and, independently, mouth) corners, mm.
const LIFT_MM: (f32, f32) = (0.3, 1.2);
/// Width of the midline transition of the asymmetry, mm: both sides differ fully from about 2× this.
const SIDE_WIDTH_MM: f32 = 8.0;
/// Range of the sideways deviation of the nose tip, mm.
const NOSE_DEVIATION_MM: (f32, f32) = (0.0, 1.5);
/// Standard deviation of each component of a flow's displacement, mm.
const FLOW_SD_MM: f32 = 1.0;
/// Largest component of a flow's displacement, mm.
const FLOW_MAX_MM: f32 = 2.0;
/// Width (σ) of each flow's Gaussian, mm.
const FLOW_SIGMA_MM: f32 = 30.0;
/// The warp's Lipschitz bound is kept below this (flows are scaled down when a draw exceeds it).
pub const MAX_LIPSCHITZ: f32 = 0.8;

/// Centres of the flows in the person's frame (x ≥ 0, Y), mm: forehead, midface and chin on the
/// midline; temples, cheeks and jaw angles on the left, each mirrored to the right with its
/// displacement mirrored, so that the flows keep the face's symmetry (the asymmetry is the explicit
/// terms' alone, and measurable).
const FLOW_CENTRES_MM: [[f32; 2]; 6] = [
    [0.0, 40.0],
    [0.0, -35.0],
    [0.0, -105.0],
    [40.0, 25.0],
    [45.0, -35.0],
    [35.0, -90.0],
];

/// Soft-tissue pads over the chart: (u, v) centre and radius, chart units (about mm). Each lies where
/// the skin is smooth and well away from the eyes, the nose and the lips, and off the turn under the
/// jaw at the sides (a thinner skin there would sharpen its 10 mm radius).
const TISSUE_PADS: [[f32; 3]; 6] = [
    [0.0, 42.0, 24.0],    // forehead
    [50.0, -40.0, 26.0],  // left cheek
    [-50.0, -40.0, 26.0], // right cheek
    [55.0, -66.0, 15.0],  // left jowl
    [-55.0, -66.0, 15.0], // right jowl
    [0.0, -135.0, 28.0],  // under the chin
];

/// One Gaussian flow of the space warp: on the midline (no sideways part), or a left one and its
/// mirror image on the right.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Flow {
    centre: Vec2,
    displacement: Vec3,
}

impl Flow {
    fn mirrored(&self) -> bool {
        self.centre.x != 0.0
    }
}

/// One person's departures from the parametric face. `apply` maps a chart point to the surface.
#[derive(Clone, Debug, PartialEq)]
pub struct PersonWarp {
    /// Signed left/right asymmetry of lateral distances: far from the midline the left side's (+x)
    /// distances are `1 + a/2` times the parametric face's, the right side's `1 − a/2`.
    pub lateral_asymmetry: f32,
    /// How much higher the left eye region sits than the right, mm (the mouth corner's separately).
    pub eye_lift_mm: f32,
    /// How much higher the left mouth corner sits than the right, mm.
    pub mouth_lift_mm: f32,
    /// Sideways (+x) shift of the nose tip, mm.
    pub nose_deviation_mm: f32,
    /// Thickness change of each `TISSUE_PADS` pad at its centre, mm.
    pub tissue_mm: [f32; TISSUE_PADS.len()],
    flows: [Flow; FLOW_CENTRES_MM.len()],
    eye_y_mm: f32,
    mouth_y_mm: f32,
    nose_tip_y_mm: f32,
}

impl PersonWarp {
    /// The warp of `seed` (its own stream), placed by the generic's levels.
    pub fn new(seed: u64) -> Self {
        let mut rng = Rng::new(seed, 0x7761_7270);
        let signed_in = |rng: &mut Rng, (lo, hi): (f32, f32)| {
            let magnitude = rng.range(lo, hi);
            if rng.unit() < 0.5 {
                -magnitude
            } else {
                magnitude
            }
        };
        let lateral_asymmetry = signed_in(&mut rng, LATERAL_ASYMMETRY);
        let eye_lift_mm = signed_in(&mut rng, LIFT_MM);
        let mouth_lift_mm = signed_in(&mut rng, LIFT_MM);
        let nose_deviation_mm = signed_in(&mut rng, NOSE_DEVIATION_MM);
        let tissue_mm = std::array::from_fn(|_| {
            (TISSUE_SD_MM * normal(&mut rng)).clamp(-MAX_TISSUE_MM, MAX_TISSUE_MM)
        });
        let flows = FLOW_CENTRES_MM.map(|[x, y]| {
            let mut displacement = Vec3::from_array(std::array::from_fn(|_| {
                (FLOW_SD_MM * normal(&mut rng)).clamp(-FLOW_MAX_MM, FLOW_MAX_MM)
            }));
            if x == 0.0 {
                displacement.x = 0.0;
            }
            Flow {
                centre: Vec2::new(x, y),
                displacement,
            }
        });
        let level = |name: &str| FaceShape::landmark_chart(name).map_or(0.0, |c| c.y);
        let mut warp = Self {
            lateral_asymmetry,
            eye_lift_mm,
            mouth_lift_mm,
            nose_deviation_mm,
            tissue_mm,
            flows,
            eye_y_mm: level("left_eye_outer"),
            mouth_y_mm: level("stomion"),
            nose_tip_y_mm: level("pronasale"),
        };
        // Keep the warp a contraction-plus-identity whatever the draw (a rare draw of many large flows).
        let bound = warp.lipschitz_bound();
        if bound > MAX_LIPSCHITZ {
            // The first stage may keep L₁ with L₁ + L₂ (1 + L₁) = MAX_LIPSCHITZ.
            let lateral = (bound - warp.first_stage_lipschitz_bound())
                / (1.0 + warp.first_stage_lipschitz_bound());
            let allowed = (MAX_LIPSCHITZ - lateral) / (1.0 + lateral);
            let flows_bound = warp.flows_lipschitz_bound();
            let others = warp.first_stage_lipschitz_bound() - flows_bound;
            let scale = ((allowed - others) / flows_bound).clamp(0.0, 1.0);
            for f in &mut warp.flows {
                f.displacement *= scale;
            }
        }
        warp
    }

    /// The surface point of `shape` at chart point `c` for this person: the parametric point moved
    /// along the skin's normal by the tissue thickness there, then through the space warp.
    pub fn apply(&self, shape: &FaceShape, c: Vec2) -> Vec3 {
        let p = shape.point(c);
        let t = self.tissue_at(c);
        let p = if t != 0.0 { p + shape.normal(c) * t } else { p };
        self.warp_point(p)
    }

    /// The space warp: the flows, lifts and nose deviation (`displacement`), then the lateral
    /// asymmetry, scaling each side's distance from the midsagittal plane by `1 ± a/2` (applied last,
    /// so that the left and right distances differ by exactly `a` far from the midline).
    pub fn warp_point(&self, p: Vec3) -> Vec3 {
        let q = p + self.displacement(p);
        let side = (q.x / SIDE_WIDTH_MM).tanh();
        Vec3::new(q.x * (1.0 + 0.5 * self.lateral_asymmetry * side), q.y, q.z)
    }

    /// The tissue thickness change at chart point `c`, mm: each pad's value times the C2 bump
    /// (1 − (r/R)²)³ inside its radius.
    pub fn tissue_at(&self, c: Vec2) -> f32 {
        TISSUE_PADS
            .iter()
            .zip(&self.tissue_mm)
            .map(|(&[u, v, radius], &t)| {
                let q = (c - Vec2::new(u, v)).length_squared() / (radius * radius);
                if q >= 1.0 {
                    0.0
                } else {
                    t * (1.0 - q).powi(3)
                }
            })
            .sum()
    }

    /// The warp's first stage, `d(p)` at a point of the person's frame: the lifts, the nose deviation
    /// and the flows.
    fn displacement(&self, p: Vec3) -> Vec3 {
        let side = (p.x / SIDE_WIDTH_MM).tanh();
        let band = |y: f32, at: f32, width: f32| (-((y - at) / width).powi(2)).exp();
        let mut d = Vec3::new(
            0.0,
            side * (self.eye_lift_mm * band(p.y, self.eye_y_mm, EYE_BAND_MM)
                + self.mouth_lift_mm * band(p.y, self.mouth_y_mm, MOUTH_BAND_MM)),
            0.0,
        );
        d.x += self.nose_deviation_mm
            * band(p.y, self.nose_tip_y_mm, NOSE_BAND_MM)
            * band(p.x, 0.0, NOSE_BAND_MM);
        let two_sigma2 = 2.0 * FLOW_SIGMA_MM * FLOW_SIGMA_MM;
        let at = Vec2::new(p.x, p.y);
        let gauss = |centre: Vec2| (-(at - centre).length_squared() / two_sigma2).exp();
        for f in &self.flows {
            d += f.displacement * gauss(f.centre);
            if f.mirrored() {
                let mirror = Vec2::new(-f.centre.x, f.centre.y);
                d += f.displacement * Vec3::new(-1.0, 1.0, 1.0) * gauss(mirror);
            }
        }
        d
    }

    /// An upper bound of the Lipschitz constant of the warp's displacement `warp_point(p) − p`: with
    /// `L₁` the first stage's (the sum of its terms' bounds) and `L₂` the lateral scaling's,
    /// `L₁ + L₂ (1 + L₁)`. Below 1, the warp is injective, so it cannot make the surface cross itself.
    pub fn lipschitz_bound(&self) -> f32 {
        // max |u sech² u| = 0.4483.
        let lateral = 0.5 * self.lateral_asymmetry.abs() * (1.0 + 0.4483);
        let first = self.first_stage_lipschitz_bound();
        first + lateral * (1.0 + first)
    }

    /// The first stage's share of `lipschitz_bound`.
    fn first_stage_lipschitz_bound(&self) -> f32 {
        // A Gaussian exp(−(y/w)²) has slope at most √2·e^−½ / w.
        let gauss_slope = std::f32::consts::SQRT_2 * (-0.5f32).exp();
        let lift = |lift: f32, width: f32| lift.abs() * (1.0 / SIDE_WIDTH_MM + gauss_slope / width);
        let nose = self.nose_deviation_mm.abs() * 2.0 * gauss_slope / NOSE_BAND_MM;
        lift(self.eye_lift_mm, EYE_BAND_MM)
            + lift(self.mouth_lift_mm, MOUTH_BAND_MM)
            + nose
            + self.flows_lipschitz_bound()
    }

    /// The flows' share of `lipschitz_bound`: a Gaussian flow of size |D| has slope at most
    /// |D|·e^−½ / σ.
    fn flows_lipschitz_bound(&self) -> f32 {
        let slope = (-0.5f32).exp() / FLOW_SIGMA_MM;
        self.flows
            .iter()
            .map(|f| f.displacement.length() * slope * if f.mirrored() { 2.0 } else { 1.0 })
            .sum()
    }
}

/// Half-height of the band the eye lift acts in, mm.
const EYE_BAND_MM: f32 = 22.0;
/// Half-height of the band the mouth-corner lift acts in, mm.
const MOUTH_BAND_MM: f32 = 16.0;
/// Size of the region the nose deviation moves, mm.
const NOSE_BAND_MM: f32 = 15.0;

/// A standard normal draw (Box–Muller on two uniforms).
fn normal(rng: &mut Rng) -> f32 {
    let (u1, u2) = (rng.unit(), rng.unit());
    // 1 − u1 lies in (0, 1], so the logarithm is finite.
    (-2.0 * (1.0 - u1).ln()).sqrt() * (std::f32::consts::TAU * u2).cos()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_warp_is_seeded_and_an_injective_smooth_map() {
        assert_eq!(PersonWarp::new(3), PersonWarp::new(3));
        assert_ne!(PersonWarp::new(3), PersonWarp::new(4));
        for seed in 0..200 {
            let w = PersonWarp::new(seed);
            assert!(w.lipschitz_bound() <= MAX_LIPSCHITZ + 1e-4, "seed {seed}");
            // The bound holds on finite differences too.
            let h = 0.01;
            for p in [
                Vec3::new(0.0, 0.0, 10.0),
                Vec3::new(20.0, -30.0, 5.0),
                Vec3::new(-33.0, -62.0, -4.0),
                Vec3::new(-14.0, 3.0, 0.0),
            ] {
                let d = |p: Vec3| w.warp_point(p) - p;
                for axis in [Vec3::X, Vec3::Y, Vec3::Z] {
                    let slope = (d(p + axis * h) - d(p)).length() / h;
                    assert!(
                        slope <= w.lipschitz_bound() + 1e-2,
                        "seed {seed} {p} {slope}"
                    );
                }
            }
        }
    }

    #[test]
    fn tissue_is_zero_at_the_eyes_nose_and_lips() {
        let w = PersonWarp::new(9);
        for name in [
            "left_eye_inner",
            "left_eye_outer",
            "right_eye_outer",
            "pronasale",
            "subnasale",
            "nasion",
            "stomion",
            "mouth_left",
            "mouth_right",
            "labrale_inferius",
        ] {
            let c = FaceShape::landmark_chart(name).unwrap();
            assert_eq!(w.tissue_at(c), 0.0, "{name}");
        }
        assert!((w.tissue_at(Vec2::new(50.0, -40.0)) - w.tissue_mm[1]).abs() < 1e-6);
    }
}
