//! The muscle overlay of the 3D view: each linear muscle as a line from its attachment on the
//! skull to its insertion in the skin, coloured by its activation, the sphincters as their ellipses
//! (Eqs. 27–30), and the attachment and insertion points, through the renderer's line and point overlays.
//! Drawn over the skin (x-ray) or hidden by it, by a toggle. Hovering a line names the muscle; clicking
//! it selects it in the Animate panel's muscle list, and the selected muscle is drawn white. In the
//! paper's Fig. 7 colours instead, the overlay shows every muscle point and its point on the skin.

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

/// One muscle as the overlay draws it: its segments (a line, or a sphincter's ellipse) and, for a
/// linear muscle, its attachment and insertion.
pub struct MuscleShape {
    /// The muscle's index in the rig.
    pub index: usize,
    /// The muscle's rig name.
    pub name: String,
    /// Segments in model coordinates.
    pub segments: Vec<[Vec3; 2]>,
    /// Attachment (on the skull) and insertion (in the skin) of a linear muscle.
    pub ends: Option<(Vec3, Vec3)>,
}

/// The shapes of `model`'s muscles with the skin at `skin` (its positions now, so insertions follow
/// an animated skin). What the overlay draws and what hovering picks from: one geometry for both.
pub fn muscle_shapes(model: &FaceModel, skin: &[Vec3]) -> Vec<MuscleShape> {
    let tris = &model.skin.triangles;
    let mut shapes = Vec::new();
    for (index, muscle) in model.rig.muscles.iter().enumerate() {
        match muscle {
            Muscle::Linear(m) => {
                let a = Vec3::from(m.attachment);
                let Some(i) = surface_position(m.insertion, skin, tris) else {
                    continue;
                };
                shapes.push(MuscleShape {
                    index,
                    name: m.name.clone(),
                    segments: vec![[a, i]],
                    ends: Some((a, i)),
                });
            }
            Muscle::Sphincter(s) => {
                let o = Vec3::from(s.centre);
                let a = Vec3::from(s.axis_point_a) - o;
                let b = Vec3::from(s.axis_point_b) - o;
                let at = |k: usize| {
                    let t = std::f32::consts::TAU * k as f32 / ELLIPSE_SEGMENTS as f32;
                    o + a * t.cos() + b * t.sin()
                };
                shapes.push(MuscleShape {
                    index,
                    name: s.name.clone(),
                    segments: (0..ELLIPSE_SEGMENTS).map(|k| [at(k), at(k + 1)]).collect(),
                    ends: None,
                });
            }
        }
    }
    shapes
}

/// Colour of the muscle the pointer is over or the muscle list has selected.
const HIGHLIGHT: [f32; 4] = [1.0, 1.0, 1.0, 1.0];

/// The overlay of `shapes`, coloured by `contractions` in rig order (missing ones at rest), with
/// `highlight` (hovered or selected) drawn white and wider.
pub fn muscle_overlay(
    shapes: &[MuscleShape],
    contractions: &[f32],
    highlight: &[usize],
    depth: Depth,
) -> (Vec<LineSet>, Vec<PointSet>) {
    let mut lines = Vec::new();
    let mut attachments = Vec::new();
    let mut insertions = Vec::new();
    for shape in shapes {
        let activation = contractions.get(shape.index).copied().unwrap_or(0.0);
        if let Some((a, i)) = shape.ends {
            attachments.push(a);
            insertions.push(i);
        }
        let lit = highlight.contains(&shape.index);
        lines.push(LineSet {
            segments: shape.segments.clone(),
            color: if lit {
                HIGHLIGHT
            } else {
                activation_color(activation)
            },
            width_px: 2.0 + 2.0 * activation.clamp(0.0, 1.0) + if lit { 2.0 } else { 0.0 },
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

/// Fig. 7's colours: insertion points red, attachment points green, sphincter axis points yellow,
/// their points on the skin azure, central fibres blue.
pub const FIG7_INSERTION: [f32; 4] = [0.95, 0.2, 0.2, 1.0];
/// Linear muscle attachment points (on the skull).
pub const FIG7_ATTACHMENT: [f32; 4] = [0.2, 0.85, 0.3, 1.0];
/// Sphincter axis points `m^a`, `m^b`.
pub const FIG7_SPHINCTER: [f32; 4] = [1.0, 0.9, 0.2, 1.0];
/// The skin points of the attachments (Eq. 23) and of the sphincter axis points (Eq. 27).
pub const FIG7_SKIN: [f32; 4] = [0.3, 0.9, 1.0, 1.0];
/// Central fibres and sphincter ellipses.
pub const FIG7_FIBRE: [f32; 4] = [0.25, 0.4, 1.0, 1.0];

/// The muscle points of Fig. 7 on `model` with its skin at `skin` (`shapes` from `muscle_shapes` on the
/// same skin): the fibres and ellipses in blue, the points in the figure's colours (`FIG7_*`),
/// `highlight` drawn white.
pub fn fig7_overlay(
    model: &FaceModel,
    shapes: &[MuscleShape],
    skin: &[Vec3],
    highlight: &[usize],
    depth: Depth,
) -> (Vec<LineSet>, Vec<PointSet>) {
    let tris = &model.skin.triangles;
    let lines = shapes
        .iter()
        .map(|shape| LineSet {
            segments: shape.segments.clone(),
            color: if highlight.contains(&shape.index) {
                HIGHLIGHT
            } else {
                FIG7_FIBRE
            },
            width_px: 2.0,
            depth,
        })
        .collect();
    let (attachments, insertions): (Vec<Vec3>, Vec<Vec3>) =
        shapes.iter().filter_map(|shape| shape.ends).unzip();
    let (mut sphincter, mut on_skin) = (Vec::new(), Vec::new());
    for muscle in &model.rig.muscles {
        match muscle {
            Muscle::Linear(m) => {
                on_skin.extend(surface_position(m.attachment_skin, skin, tris));
            }
            Muscle::Sphincter(s) => {
                sphincter.push(Vec3::from(s.axis_point_a));
                sphincter.push(Vec3::from(s.axis_point_b));
                on_skin.extend(surface_position(s.axis_point_a_skin, skin, tris));
                on_skin.extend(surface_position(s.axis_point_b_skin, skin, tris));
            }
        }
    }
    let set = |positions, color| PointSet {
        positions,
        color,
        size_px: 8.0,
        depth,
    };
    let points = vec![
        set(on_skin, FIG7_SKIN),
        set(attachments, FIG7_ATTACHMENT),
        set(sphincter, FIG7_SPHINCTER),
        set(insertions, FIG7_INSERTION),
    ];
    (lines, points)
}

/// How close to a muscle's drawn line the pointer must be to pick it, in points.
pub const PICK_RADIUS_PX: f32 = 7.0;

/// The muscle whose drawn line passes nearest `pointer` (window points), within [`PICK_RADIUS_PX`],
/// given `project` from model coordinates to window points (`None` behind the camera).
pub fn pick_muscle(
    shapes: &[MuscleShape],
    pointer: glam::Vec2,
    project: impl Fn(Vec3) -> Option<glam::Vec2>,
) -> Option<usize> {
    let mut best: Option<(f32, usize)> = None;
    for shape in shapes {
        for [a, b] in &shape.segments {
            let (Some(a), Some(b)) = (project(*a), project(*b)) else {
                continue;
            };
            let d = super::gizmo_math::distance_to_segment(pointer, a, b);
            if d <= PICK_RADIUS_PX && best.is_none_or(|(bd, _)| d < bd) {
                best = Some((d, shape.index));
            }
        }
    }
    best.map(|(_, index)| index)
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

    #[test]
    fn the_pointer_picks_the_nearest_line_within_the_pick_radius() {
        let line = |index, y: f32| MuscleShape {
            index,
            name: format!("muscle {index}"),
            segments: vec![[Vec3::new(0.0, y, 0.0), Vec3::new(100.0, y, 0.0)]],
            ends: None,
        };
        let shapes = [line(3, 10.0), line(5, 14.0)];
        let flat = |p: Vec3| Some(glam::Vec2::new(p.x, p.y));
        assert_eq!(
            pick_muscle(&shapes, glam::Vec2::new(50.0, 11.0), flat),
            Some(3)
        );
        assert_eq!(
            pick_muscle(&shapes, glam::Vec2::new(50.0, 13.5), flat),
            Some(5)
        );
        // Past the end of the segments, and too far from both.
        assert_eq!(
            pick_muscle(&shapes, glam::Vec2::new(120.0, 10.0), flat),
            None
        );
        assert_eq!(
            pick_muscle(&shapes, glam::Vec2::new(50.0, 30.0), flat),
            None
        );
    }
}
