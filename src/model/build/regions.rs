//! The skin's vertex groups: the jaw-driven skin with weights, the eyelids with weights, the lips, and
//! the boundary loops of the eye openings and the mouth slit.

use crate::io::rig::{Regions, WeightedVertex};
use crate::model::shape::FaceShape;

use super::skin::SkinLayout;

/// Smooth 0 → 1 step.
fn smoothstep(e0: f32, e1: f32, x: f32) -> f32 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// Builds the regions of the generic skin from its layout.
pub fn build_regions(layout: &SkinLayout) -> Regions {
    let stomion = FaceShape::landmark_chart("stomion")
        .map(|c| c.y)
        .unwrap_or(-65.0);
    let mut regions = Regions {
        eye_loop_right: layout.eye_loop_right.clone(),
        eye_loop_left: layout.eye_loop_left.clone(),
        mouth_loop: layout.mouth_loop.clone(),
        ..Default::default()
    };
    for (i, &c) in layout.chart.iter().enumerate() {
        let v = i as u32;
        // Jaw: everything below the mouth slit follows the mandible, fading toward the cheeks and up
        // the sides, and nothing at or above the upper lip edge.
        let below = match layout.mouth_ring[i] {
            Some(_) => {
                if c.y < stomion {
                    1.0
                } else {
                    0.0
                }
            }
            None => 1.0 - smoothstep(stomion - 14.0, stomion + 2.0, c.y),
        };
        let lateral = 1.0 - smoothstep(45.0, 100.0, c.x.abs());
        let w = below * lateral;
        if w > 1e-3 {
            regions.jaw.push(WeightedVertex {
                vertex: v,
                weight: round3(w),
            });
        }
        // Eyelids: the inner three rings, weight 1 at the margin; the corners belong to neither lid.
        if let Some(ring) = layout.eye_ring[i] {
            if ring <= 2 && c.y.abs() > 1e-4 {
                let weighted = WeightedVertex {
                    vertex: v,
                    weight: round3(1.0 - ring as f32 / 3.0),
                };
                // The eye corners lie at chart height 0: above it is the upper lid.
                let upper = c.y > 0.0;
                match (c.x > 0.0, upper) {
                    (true, true) => regions.upper_eyelid_left.push(weighted),
                    (true, false) => regions.lower_eyelid_left.push(weighted),
                    (false, true) => regions.upper_eyelid_right.push(weighted),
                    (false, false) => regions.lower_eyelid_right.push(weighted),
                }
            }
        }
        // Lips: the inner rings round the slit, split at stomion (the corners belong to neither).
        if let Some(ring) = layout.mouth_ring[i] {
            if ring <= 3 && (c.y - stomion).abs() > 1e-4 {
                if c.y > stomion {
                    regions.upper_lip.push(v);
                } else {
                    regions.lower_lip.push(v);
                }
            }
        }
    }
    regions
}

/// Rounds a weight to 3 decimals, so rig.json stays short and stable.
fn round3(w: f32) -> f32 {
    (w * 1000.0).round() / 1000.0
}
