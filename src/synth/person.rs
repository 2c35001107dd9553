//! The synthetic person: a face of the parametric family (`model::shape`) with a skin tone, seen by the
//! scanner through the `FaceSurface` interface.

use glam::{Vec2, Vec3};

use crate::model::shape::{FaceParams, FaceShape, Features};

use super::options::Family;
use super::rng::Rng;
use super::warp::PersonWarp;

/// Reflectances (sRGB in [0, 1]) of the parts the reflectance image shows.
const BROW: Vec3 = Vec3::new(0.26, 0.19, 0.15);
const LIPS: Vec3 = Vec3::new(0.70, 0.38, 0.38);
const NOSTRIL: Vec3 = Vec3::new(0.30, 0.17, 0.15);
/// Eye openings read dark in a scanner's reflectance image (the wet cornea reflects the flash away).
const EYE_OPENING: Vec3 = Vec3::new(0.24, 0.20, 0.19);
const IRIS: Vec3 = Vec3::new(0.11, 0.08, 0.07);

/// A person of the face family with a skin tone.
#[derive(Clone, Debug)]
pub struct Person {
    /// The parametric face.
    pub shape: FaceShape,
    /// The realistic family's tissue thickness, asymmetry and space warp on top of `shape` (`None`: the
    /// surface is `shape`'s own).
    pub warp: Option<PersonWarp>,
    /// Skin reflectance, sRGB in [0, 1].
    pub skin_tone: Vec3,
}

impl Person {
    /// The person of `seed` in the uniform family: `FaceParams::person(seed)` and a seeded skin tone
    /// (lighter or darker, warmer or cooler than an average light skin).
    pub fn new(seed: u64) -> Self {
        Self::with_params(FaceParams::person(seed), seed)
    }

    /// The person of `seed` in `family`: for the realistic family `FaceParams::realistic_person(seed)`
    /// under the warp `PersonWarp::new(seed)`; the skin tone of `seed` in either.
    pub fn of_family(seed: u64, family: Family) -> Self {
        match family {
            Family::Uniform => Self::new(seed),
            Family::Realistic => Self {
                warp: Some(PersonWarp::new(seed)),
                ..Self::with_params(FaceParams::realistic_person(seed), seed)
            },
        }
    }

    /// A person with given face parameters, no warp, and the skin tone of `seed`.
    pub fn with_params(params: FaceParams, seed: u64) -> Self {
        let mut rng = Rng::new(seed, 0x736b_696e);
        let lightness = rng.range(0.72, 1.04);
        let warmth = rng.range(-0.04, 0.04);
        let base = Vec3::new(0.86, 0.66, 0.54);
        Self {
            shape: FaceShape::new(params),
            warp: None,
            skin_tone: (base * lightness + Vec3::new(warmth, 0.0, -warmth))
                .clamp(Vec3::ZERO, Vec3::ONE),
        }
    }

    /// The colour of a surface point with feature masks `f`.
    pub fn albedo_of(&self, f: &Features) -> Vec3 {
        let mut c = self.skin_tone;
        c = c.lerp(BROW, f.brow.clamp(0.0, 1.0) * 0.85);
        c = c.lerp(
            LIPS * (self.skin_tone / Vec3::new(0.86, 0.66, 0.54)).min(Vec3::ONE),
            f.lips.clamp(0.0, 1.0) * 0.8,
        );
        c = c.lerp(NOSTRIL, f.nostril.clamp(0.0, 1.0));
        c = c.lerp(EYE_OPENING, f.eye_opening.clamp(0.0, 1.0));
        c.lerp(IRIS, f.iris.clamp(0.0, 1.0))
    }
}

impl Person {
    /// The chart rectangle `(min, max)` the face is defined over.
    pub fn chart_bounds(&self) -> (Vec2, Vec2) {
        FaceShape::chart_bounds()
    }

    /// The surface point (mm, generic frame) at chart coordinate `c`.
    pub fn point(&self, c: Vec2) -> Vec3 {
        match &self.warp {
            Some(warp) => warp.apply(&self.shape, c),
            None => self.shape.point(c),
        }
    }

    /// The reflectance at `c`, sRGB in [0, 1].
    pub fn albedo(&self, c: Vec2) -> Vec3 {
        self.albedo_of(&self.shape.features(c))
    }

    /// How much `c` is inside a nostril, in [0, 1] (a scanner sees nothing there).
    pub fn nostril(&self, c: Vec2) -> f32 {
        self.shape.features(c).nostril
    }
}
