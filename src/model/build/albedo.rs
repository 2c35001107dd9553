//! The generic's albedo texture over the skin's UV chart (the normalised face chart): skin tone with
//! darker brows, lip vermilion, a little colour over the cheeks and darker nostrils.

use glam::{Vec2, Vec3};

use crate::model::shape::FaceShape;

/// Width and height of the albedo image, pixels.
pub const ALBEDO_SIZE: u32 = 512;

/// The UV (OBJ convention, v up) of chart point `c`.
pub fn chart_uv(c: Vec2) -> Vec2 {
    let (lo, hi) = FaceShape::chart_bounds();
    (c - lo) / (hi - lo)
}

/// The chart point at UV `uv`.
pub fn uv_chart(uv: Vec2) -> Vec2 {
    let (lo, hi) = FaceShape::chart_bounds();
    lo + uv * (hi - lo)
}

/// sRGB colours (0–1) of the albedo.
const SKIN: Vec3 = Vec3::new(0.87, 0.68, 0.58);
const CHEEK: Vec3 = Vec3::new(0.88, 0.60, 0.55);
const LIPS: Vec3 = Vec3::new(0.72, 0.40, 0.40);
const BROW: Vec3 = Vec3::new(0.33, 0.23, 0.17);
const NOSTRIL: Vec3 = Vec3::new(0.35, 0.20, 0.17);
const EYE: Vec3 = Vec3::new(0.25, 0.15, 0.13);

/// Paints the albedo of `shape` (pixel centres at +0.5; row 0 is the top, v = 1).
pub fn paint_albedo(shape: &FaceShape) -> image::RgbImage {
    let n = ALBEDO_SIZE;
    let cheek_chart = FaceShape::generic_chart_of(42.0, -30.0);
    image::RgbImage::from_fn(n, n, |x, y| {
        let uv = Vec2::new(
            (x as f32 + 0.5) / n as f32,
            1.0 - (y as f32 + 0.5) / n as f32,
        );
        let c = uv_chart(uv);
        let f = shape.features(c);
        let cheek = {
            let d = (Vec2::new(c.x.abs(), c.y) - cheek_chart).length() / 16.0;
            0.6 * (-d * d).exp()
        };
        let mut colour = SKIN.lerp(CHEEK, cheek);
        colour = colour.lerp(LIPS, f.lips);
        colour = colour.lerp(BROW, f.brow * 0.9);
        colour = colour.lerp(NOSTRIL, f.nostril);
        colour = colour.lerp(EYE, f.eye_opening);
        let rgb = (colour.clamp(Vec3::ZERO, Vec3::ONE) * 255.0).round();
        image::Rgb([rgb.x as u8, rgb.y as u8, rgb.z as u8])
    })
}
