//! What rides along with the skin: the skull and the mandible follow the skin's local displacement (each
//! vertex keeps its offset to the nearest skin point, `model::bindings`, as Eq. 26 does for muscle
//! attachments), and the eyes
//! and teeth, which the paper moves globally and tunes by hand, are auto-placed behind the adapted eye
//! openings and lips (the paper's future work, §4).

use glam::Vec3;

use crate::geom::{SurfacePoint, TriMesh};

/// Moves globally transformed points by the skin displacement at their bound skin points.
pub fn follow_skin(
    points_global: &mut [Vec3],
    bindings: &[SurfacePoint],
    triangles: &[[u32; 3]],
    skin_global: &[Vec3],
    skin_adapted: &[Vec3],
) {
    for (p, b) in points_global.iter_mut().zip(bindings) {
        *p += b.position(skin_adapted, triangles) - b.position(skin_global, triangles);
    }
}

/// Centroid and width (largest extent along the aligned x-axis) of a boundary loop.
pub fn loop_centre_and_width(positions: &[Vec3], loop_vertices: &[u32]) -> Option<(Vec3, f32)> {
    if loop_vertices.is_empty() {
        return None;
    }
    let mut sum = Vec3::ZERO;
    let (mut lo, mut hi) = (f32::MAX, f32::MIN);
    for &i in loop_vertices {
        let p = *positions.get(i as usize)?;
        sum += p;
        lo = lo.min(p.x);
        hi = hi.max(p.x);
    }
    Some((
        sum / loop_vertices.len() as f32,
        (hi - lo).max(f32::MIN_POSITIVE),
    ))
}

/// A similarity `x ↦ centre_new + k · rotation · (x - centre_old)`, the placement of a rigid part.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Placement {
    /// The part's reference point before (generic frame).
    pub centre_old: Vec3,
    /// Where it goes (aligned frame).
    pub centre_new: Vec3,
    /// Uniform scale (eyes and teeth stay round under Eq. 16's anisotropic scale).
    pub scale: f32,
    /// The rotation part of the global transform.
    pub rotation: glam::Mat3,
}

impl Placement {
    /// Applies the placement to a point.
    pub fn point(&self, p: Vec3) -> Vec3 {
        self.centre_new + self.rotation * ((p - self.centre_old) * self.scale)
    }

    /// Applies it to every vertex of `mesh` (normals rotated).
    pub fn apply(&self, mesh: &mut TriMesh) {
        for p in &mut mesh.positions {
            *p = self.point(*p);
        }
        if let Some(normals) = &mut mesh.normals {
            for n in normals {
                *n = (self.rotation * *n).normalize_or_zero();
            }
        }
    }
}

/// Auto-placement of a part that sits behind a skin loop (an eyeball behind its eye opening, the teeth
/// behind the mouth): the part keeps its offset from the loop's centre, scaled by how much the loop
/// widened from the generic to the adapted skin.
///
/// `generic_skin` is the generic's own skin, `adapted_skin` the adapted one in the aligned frame, and
/// `rotation` the rotation part of Eq. 11's transform.
pub fn place_behind_loop(
    loop_vertices: &[u32],
    part_centre: Vec3,
    generic_skin: &[Vec3],
    adapted_skin: &[Vec3],
    rotation: glam::Mat3,
) -> Option<Placement> {
    let (c_generic, w_generic) = loop_centre_and_width(generic_skin, loop_vertices)?;
    let (c_adapted, w_adapted) = loop_centre_and_width(adapted_skin, loop_vertices)?;
    let scale = w_adapted / w_generic;
    Some(Placement {
        centre_old: part_centre,
        centre_new: c_adapted + rotation * ((part_centre - c_generic) * scale),
        scale,
        rotation,
    })
}

/// How far an eyeball (centre `centre`, radius `radius`) must move along the unit direction `back` (into
/// the head) so that none of the skin points `lids` lies inside it: the largest root `t ≥ 0` of
/// `|v − (c + t·back)| = r` over the points `v` in front of the centre (`(v − c)·back < 0`; moving back
/// frees those). Points beside or behind the centre are not counted: moving back cannot clear them.
///
/// The eyelids are fitted to the scan while the eyeball is placed from the eye opening alone, so on a
/// face whose lids sit closer to the eye than the generic's (closed or hooded eyes) the eyeball pokes
/// through the lower lid: this is the shift that makes the lids cover it again.
pub fn lid_clearance(centre: Vec3, radius: f32, back: Vec3, lids: &[Vec3]) -> f32 {
    lids.iter()
        .map(|&v| {
            let w = v - centre;
            let wb = w.dot(back);
            let inside = radius * radius - w.length_squared();
            if wb >= 0.0 || inside <= 0.0 {
                0.0
            } else {
                wb + (wb * wb + inside).sqrt()
            }
        })
        .fold(0.0, f32::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_part_behind_a_widened_loop_keeps_its_scaled_offset() {
        let generic = [
            Vec3::new(-10., 0., 0.),
            Vec3::new(10., 0., 0.),
            Vec3::new(0., 5., 0.),
        ];
        let adapted: Vec<Vec3> = generic
            .iter()
            .map(|p| *p * 1.5 + Vec3::new(100., 0., 0.))
            .collect();
        let p = place_behind_loop(
            &[0, 1, 2],
            Vec3::new(0.0, 0.0, -12.0),
            &generic,
            &adapted,
            glam::Mat3::IDENTITY,
        )
        .unwrap();
        assert!((p.scale - 1.5).abs() < 1e-6);
        // Loop centre (0, 5/3, 0) → (100, 2.5, 0); the offset (0, -5/3, -12) scales by 1.5.
        let c = p.point(Vec3::new(0.0, 0.0, -12.0));
        assert!(c.distance(Vec3::new(100.0, 0.0, -18.0)) < 1e-4, "{c}");
    }

    #[test]
    fn an_eyeball_moves_back_just_far_enough_to_clear_its_lids() {
        let back = Vec3::NEG_Z;
        // A lid point 2 mm in front of the centre of a 12 mm eyeball: 10 mm inside it.
        let lids = [Vec3::new(0.0, 0.0, 2.0), Vec3::new(0.0, 20.0, 0.0)];
        let t = lid_clearance(Vec3::ZERO, 12.0, back, &lids);
        assert!((t - 10.0).abs() < 1e-5, "{t}");
        // An off-axis point: after the shift it lies on the sphere.
        let v = Vec3::new(6.0, 0.0, 5.0);
        let t = lid_clearance(Vec3::ZERO, 12.0, back, &[v]);
        assert!(((v - back * t).length() - 12.0).abs() < 1e-4);
        // Lids already outside, or beside the centre, ask for nothing.
        assert_eq!(
            lid_clearance(Vec3::ZERO, 12.0, back, &[Vec3::new(0.0, 0.0, 13.0)]),
            0.0
        );
        assert_eq!(
            lid_clearance(Vec3::ZERO, 12.0, back, &[Vec3::new(0.0, 3.0, -1.0)]),
            0.0
        );
    }
}
