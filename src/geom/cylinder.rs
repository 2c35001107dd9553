//! The cylindrical projection of Eq. 17, about a vertical axis (parallel to +y) through `axis_point`.
//!
//! Eq. 17 writes `u = arctan(x / z)` about the world y-axis; we use `atan2(x - a_x, z - a_z)` so the
//! angle is continuous across the whole front of the face (the seam at ±π lies behind the head) and the
//! axis can sit inside the head rather than at the eye centre (see `adapt::global` for where it goes).

use glam::{Vec2, Vec3};

/// A vertical cylinder axis for the projection of Eq. 17.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cylinder {
    /// Any point on the axis; the axis direction is +y.
    pub axis_point: Vec3,
}

impl Cylinder {
    /// `(u, v)` of Eq. 17: the angle about the axis (radians, 0 straight ahead on +z, positive toward +x)
    /// and the height.
    #[inline]
    pub fn project(&self, p: Vec3) -> Vec2 {
        let d = p - self.axis_point;
        Vec2::new(d.x.atan2(d.z), d.y)
    }

    /// The ray of §3.3 for chart point `uv`: from radius `radius` on the cylinder, pointing radially in
    /// toward the axis. Returns `(origin, unit direction)`.
    pub fn inward_ray(&self, uv: Vec2, radius: f32) -> (Vec3, Vec3) {
        let outward = Vec3::new(uv.x.sin(), 0.0, uv.x.cos());
        let origin = Vec3::new(self.axis_point.x, uv.y, self.axis_point.z) + outward * radius;
        (origin, -outward)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_inward_ray_of_a_projected_point_passes_through_it() {
        let cyl = Cylinder {
            axis_point: Vec3::new(0.0, 0.0, -80.0),
        };
        let p = Vec3::new(30.0, 12.0, 10.0);
        let uv = cyl.project(p);
        assert!((uv.y - 12.0).abs() < 1e-6);
        let (origin, dir) = cyl.inward_ray(uv, 500.0);
        let t = (p - origin).dot(dir);
        assert!((origin + dir * t - p).length() < 1e-3);
        // Straight ahead is u = 0; the subject's left (+x) is positive.
        assert!(cyl.project(Vec3::new(0.0, 0.0, 10.0)).x.abs() < 1e-6);
        assert!(uv.x > 0.0);
    }
}
