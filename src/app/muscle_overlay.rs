//! The muscle overlay of the 3D view (issue 7): each linear muscle as a line from its attachment on the
//! skull to its insertion in the skin, coloured by its activation, the sphincters as their ellipses
//! (Eqs. 27–30), and the attachment and insertion points, through the renderer's line and point overlays.
//! Drawn over the skin (x-ray) or hidden by it, by a toggle.

use glam::Vec3;

use crate::io::rig::Muscle;
use crate::model::FaceModel;
use crate::render::{Depth, LineSet, PointSet};

/// Segments of a sphincter's ellipse.
const ELLIPSE_SEGMENTS: usize = 48;

/// Colour of a muscle at `activation` in [0, 1]: a cool blue at rest to a hot red at full contraction.
pub fn activation_color(activation: f32) -> [f32; 4] {
    let t = activation.clamp(0.0, 1.0);
    let rest = Vec3::new(0.35, 0.65, 1.0);
    let full = Vec3::new(1.0, 0.25, 0.15);
    let c = rest.lerp(full, t);
    [c.x, c.y, c.z, 1.0]
}

/// The overlay of `model`'s muscles, with the skin at `skin` (its positions now, so insertions follow
/// an animated skin) and `contractions` in rig order (missing ones at rest).
pub fn muscle_overlay(
    model: &FaceModel,
    skin: &[Vec3],
    contractions: &[f32],
    depth: Depth,
) -> (Vec<LineSet>, Vec<PointSet>) {
    let tris = &model.skin.triangles;
    let mut lines = Vec::new();
    let mut attachments = Vec::new();
    let mut insertions = Vec::new();
    for (index, muscle) in model.rig.muscles.iter().enumerate() {
        let activation = contractions.get(index).copied().unwrap_or(0.0);
        let segments = match muscle {
            Muscle::Linear(m) => {
                let a = Vec3::from(m.attachment);
                let Some(i) = surface_position(m.insertion, skin, tris) else {
                    continue;
                };
                attachments.push(a);
                insertions.push(i);
                vec![[a, i]]
            }
            Muscle::Sphincter(s) => {
                let o = Vec3::from(s.centre);
                let a = Vec3::from(s.axis_point_a) - o;
                let b = Vec3::from(s.axis_point_b) - o;
                (0..ELLIPSE_SEGMENTS)
                    .map(|k| {
                        let at = |k: usize| {
                            let t = std::f32::consts::TAU * k as f32 / ELLIPSE_SEGMENTS as f32;
                            o + a * t.cos() + b * t.sin()
                        };
                        [at(k), at(k + 1)]
                    })
                    .collect()
            }
        };
        lines.push(LineSet {
            segments,
            color: activation_color(activation),
            width_px: 2.0 + 2.0 * activation.clamp(0.0, 1.0),
            depth,
        });
    }
    let points = vec![
        PointSet {
            positions: attachments,
            color: [0.95, 0.95, 0.95, 1.0],
            size_px: 6.0,
            depth,
        },
        PointSet {
            positions: insertions,
            color: [1.0, 0.85, 0.2, 1.0],
            size_px: 6.0,
            depth,
        },
    ];
    (lines, points)
}

/// A rig surface point on the skin at `positions`.
fn surface_position(
    sp: crate::geom::SurfacePoint,
    positions: &[Vec3],
    triangles: &[[u32; 3]],
) -> Option<Vec3> {
    let [a, b, c] = *triangles.get(sp.triangle as usize)?;
    let corner = |v: u32| positions.get(v as usize).copied();
    Some(crate::geom::bary::interpolate3(
        sp.bary,
        corner(a)?,
        corner(b)?,
        corner(c)?,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn activation_runs_from_blue_to_red() {
        let rest = activation_color(0.0);
        let full = activation_color(1.0);
        assert!(rest[2] > rest[0], "at rest blue dominates: {rest:?}");
        assert!(full[0] > full[2], "contracted red dominates: {full:?}");
        assert_eq!(activation_color(2.0), full, "clamped");
    }
}
