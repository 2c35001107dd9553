//! Feature masks for colouring: eyebrows, lip vermilion, the eye opening and iris, the nostrils.

use glam::Vec2;

use super::chart::FaceShape;
use super::curves::{gauss, smoothstep};

/// Feature masks in [0, 1] at a chart point, for colouring.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Features {
    /// Eyebrow hair.
    pub brow: f32,
    /// Lip vermilion.
    pub lips: f32,
    /// Inside the palpebral fissure (the eyeball shows).
    pub eye_opening: f32,
    /// The iris disc (inside the eye opening).
    pub iris: f32,
    /// The nostril openings under the nose tip.
    pub nostril: f32,
}

impl FaceShape {
    /// Feature masks at chart point `c`.
    pub fn features(&self, c: Vec2) -> Features {
        let (phi, y_lin) = self.warp(Vec2::new(c.x.abs(), c.y));
        let (x, _) = self.section(phi, y_lin);
        let p = &self.params;
        let l = &self.levels;
        let below_jaw = (self.jaw_line(phi) - y_lin).max(0.0);
        let on_face = 1.0 - smoothstep(0.0, 6.0, below_jaw);
        let eye = self.eye_opening_mask(x, y_lin);
        let iris_r = ((x - self.eye_x).powi(2) + y_lin.powi(2)).sqrt();
        let iris = eye * (1.0 - smoothstep(5.4, 6.2, iris_r));
        // Eyebrow: an arched band over the upper orbital rim, from above en to beyond ex.
        let t = (x - (self.en_x - 4.0)) / (self.ex_x + 8.0 - (self.en_x - 4.0));
        let arch = l.brow + 0.35 * p.eye_fissure_height_mm * (std::f32::consts::PI * t).sin();
        let thickness = 3.4 * (1.0 - (2.0 * t - 0.8).powi(2)).max(0.0).sqrt() + 0.6;
        let brow = if (0.0..=1.0).contains(&t) {
            1.0 - smoothstep(thickness * 0.6, thickness, (y_lin - arch).abs())
        } else {
            0.0
        };
        let lips = self.vermilion_mask(x, y_lin);
        let nostril = {
            let nx = (x - 0.2 * p.nose_width_mm) / (0.1 * p.nose_width_mm);
            let ny = (y_lin - (l.subnasale + 2.5)) / 2.2;
            1.0 - smoothstep(0.6, 1.0, (nx * nx + ny * ny).sqrt())
        };
        Features {
            brow: brow * on_face,
            lips: lips * on_face,
            eye_opening: eye,
            iris,
            nostril: nostril * on_face,
        }
    }

    /// 1 on the lip vermilion, 0 on the skin.
    fn vermilion_mask(&self, x: f32, y: f32) -> f32 {
        let p = &self.params;
        let l = &self.levels;
        let half = p.mouth_width_mm / 2.0;
        let q = (1.0 - (x / half).powi(2)).max(0.0);
        // Cupid's bow: the upper border peaks a little beside the midline.
        let bow = 1.0 - 0.12 * gauss(x / 2.5) + 0.08 * gauss((x - 6.0) / 4.0);
        let top = l.stomion + p.upper_vermilion_mm * q.powf(0.55) * bow;
        let bottom = l.stomion - p.lower_vermilion_mm * q.powf(0.6);
        let inside = (top - y).min(y - bottom);
        smoothstep(-0.6, 0.6, inside) * smoothstep(half + 0.5, half - 1.5, x)
    }
}
