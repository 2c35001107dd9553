//! Comparing two displacement fields: the same expression on two faces (DESIGN §7).
//!
//! Each field is divided by its face's IOD; the relative L2 difference is taken over the vertices
//! whose displacement on the reference (the generic) exceeds 0.01 IOD, so the still parts of the
//! face neither dilute nor dominate the figure. Both fields must be expressed in the same
//! orientation (an adapted model lives in the scan's frame: rotate its displacements into the
//! generic's first); vertex `i` of one field corresponds to vertex `i` of the other, which every
//! facefit skin guarantees (DESIGN §4).

use glam::Vec3;

/// Vertices whose reference displacement is at most this fraction of the IOD are left out.
pub const MOVING_THRESHOLD_IOD: f32 = 0.01;

/// `‖a/iod_a − b/iod_b‖ / ‖a/iod_a‖` over the vertices where `|a_i| / iod_a > 0.01`. Returns `None`
/// when the lengths differ, an IOD is not positive, or no vertex of `a` moves that much.
pub fn relative_l2(
    reference: &[Vec3],
    reference_iod: f32,
    other: &[Vec3],
    other_iod: f32,
) -> Option<f32> {
    if reference.len() != other.len()
        || reference_iod.is_nan()
        || reference_iod <= 0.0
        || other_iod.is_nan()
        || other_iod <= 0.0
    {
        return None;
    }
    let mut diff = 0.0f64;
    let mut norm = 0.0f64;
    for (a, b) in reference.iter().zip(other) {
        let a = (*a / reference_iod).as_dvec3();
        if a.length() as f32 <= MOVING_THRESHOLD_IOD {
            continue;
        }
        let b = (*b / other_iod).as_dvec3();
        diff += (a - b).length_squared();
        norm += a.length_squared();
    }
    (norm > 0.0).then(|| (diff / norm).sqrt() as f32)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_scaled_copy_agrees_and_a_different_field_does_not() {
        let a = vec![
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.0, 0.01, 0.0),
            Vec3::new(0.0, 2.0, 0.0),
        ];
        let scaled: Vec<Vec3> = a.iter().map(|v| *v * 1e-3).collect();
        let r = relative_l2(&a, 60.0, &scaled, 0.06).unwrap();
        assert!(r < 1e-5, "{r}");
        let mut off = scaled.clone();
        off[2].y *= 0.5;
        let r = relative_l2(&a, 60.0, &off, 0.06).unwrap();
        assert!(r > 0.4, "{r}");
        assert!(relative_l2(&a, 60.0, &a[..2], 60.0).is_none());
        assert!(relative_l2(&[Vec3::ZERO], 60.0, &[Vec3::X], 60.0).is_none());
    }
}
