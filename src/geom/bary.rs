//! Barycentric coordinates and points on a mesh surface (triangle + barycentric), the representation of
//! Eq. 1, Eq. 19 and Eqs. 21–25.

use glam::{Vec2, Vec3};
use serde::{Deserialize, Serialize};

/// A point on a mesh surface: a triangle index and barycentric weights that sum to 1.
///
/// Serialised as `{"triangle": i, "bary": [b0, b1, b2]}` (DESIGN §4).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SurfacePoint {
    /// 0-based index into the mesh's triangles.
    pub triangle: u32,
    /// Weights of the triangle's three corners.
    pub bary: [f32; 3],
}

impl SurfacePoint {
    /// The 3D position of this point on `positions` / `triangles` (Eq. 1, Eq. 22).
    pub fn position(&self, positions: &[Vec3], triangles: &[[u32; 3]]) -> Vec3 {
        let [a, b, c] = triangles[self.triangle as usize];
        interpolate3(
            self.bary,
            positions[a as usize],
            positions[b as usize],
            positions[c as usize],
        )
    }
}

/// `b0 * a + b1 * b + b2 * c`.
#[inline]
pub fn interpolate3(bary: [f32; 3], a: Vec3, b: Vec3, c: Vec3) -> Vec3 {
    a * bary[0] + b * bary[1] + c * bary[2]
}

/// `b0 * a + b1 * b + b2 * c` for 2D values (texture coordinates, Eq. 20).
#[inline]
pub fn interpolate2(bary: [f32; 3], a: Vec2, b: Vec2, c: Vec2) -> Vec2 {
    a * bary[0] + b * bary[1] + c * bary[2]
}

/// Barycentric coordinates of `p` in the 2D triangle `(a, b, c)`, computed in f64 so that points on edges
/// of large charts keep their sign. `None` for a degenerate (zero-area) triangle.
pub fn barycentric2(p: Vec2, a: Vec2, b: Vec2, c: Vec2) -> Option<[f32; 3]> {
    let (px, py) = (p.x as f64, p.y as f64);
    let (ax, ay) = (a.x as f64, a.y as f64);
    let (bx, by) = (b.x as f64, b.y as f64);
    let (cx, cy) = (c.x as f64, c.y as f64);
    let det = (bx - ax) * (cy - ay) - (cx - ax) * (by - ay);
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let l1 = ((px - ax) * (cy - ay) - (cx - ax) * (py - ay)) / det;
    let l2 = ((bx - ax) * (py - ay) - (px - ax) * (by - ay)) / det;
    Some([(1.0 - l1 - l2) as f32, l1 as f32, l2 as f32])
}

/// Barycentric coordinates of the projection of `p` onto the plane of the 3D triangle `(a, b, c)`.
/// `None` for a degenerate triangle.
pub fn barycentric3(p: Vec3, a: Vec3, b: Vec3, c: Vec3) -> Option<[f32; 3]> {
    let (v0, v1, v2) = ((b - a).as_dvec3(), (c - a).as_dvec3(), (p - a).as_dvec3());
    let (d00, d01, d11) = (v0.dot(v0), v0.dot(v1), v1.dot(v1));
    let (d20, d21) = (v2.dot(v0), v2.dot(v1));
    let denom = d00 * d11 - d01 * d01;
    if denom <= 0.0 || !denom.is_finite() {
        return None;
    }
    let v = (d11 * d20 - d01 * d21) / denom;
    let w = (d00 * d21 - d01 * d20) / denom;
    Some([(1.0 - v - w) as f32, v as f32, w as f32])
}

/// The point of the triangle `(a, b, c)` nearest to `p`, as barycentric weights (Ericson, Real-Time
/// Collision Detection, 5.1.5). A degenerate triangle answers with one of its corners or edges.
pub fn closest_on_triangle(p: Vec3, a: Vec3, b: Vec3, c: Vec3) -> [f32; 3] {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return [1.0, 0.0, 0.0];
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return [0.0, 1.0, 0.0];
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return [1.0 - v, v, 0.0];
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return [0.0, 0.0, 1.0];
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return [1.0 - w, 0.0, w];
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return [0.0, 1.0 - w, w];
    }
    let denom = 1.0 / (va + vb + vc);
    let (v, w) = (vb * denom, vc * denom);
    if !(v.is_finite() && w.is_finite()) {
        return [1.0, 0.0, 0.0];
    }
    [1.0 - v - w, v, w]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn barycentric2_recovers_the_weights_that_made_the_point() {
        let (a, b, c) = (
            Vec2::new(0.0, 0.0),
            Vec2::new(4.0, 0.0),
            Vec2::new(0.0, 2.0),
        );
        let w = [0.2, 0.3, 0.5];
        let p = interpolate2(w, a, b, c);
        let got = barycentric2(p, a, b, c).unwrap();
        for i in 0..3 {
            assert!((got[i] - w[i]).abs() < 1e-6, "{got:?}");
        }
        assert!(barycentric2(p, a, a, a).is_none());
    }

    #[test]
    fn barycentric3_of_a_corner_is_a_unit_weight() {
        let (a, b, c) = (Vec3::ZERO, Vec3::X, Vec3::Y);
        let got = barycentric3(b, a, b, c).unwrap();
        assert!((got[1] - 1.0).abs() < 1e-6 && got[0].abs() < 1e-6 && got[2].abs() < 1e-6);
    }

    #[test]
    fn the_closest_point_on_a_triangle_is_the_bvhs_in_every_region() {
        let (a, b, c) = (
            Vec3::ZERO,
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(0.5, 1.5, 0.0),
        );
        let mesh = crate::geom::TriMesh::new(vec![a, b, c], vec![[0, 1, 2]]);
        let bvh = crate::geom::bvh::MeshBvh::from_mesh(&mesh);
        for i in 0..400 {
            let t = i as f32;
            let p = Vec3::new(
                (t * 0.37).sin() * 3.0 + 0.8,
                (t * 0.71).cos() * 3.0 + 0.5,
                (t * 0.13).sin(),
            );
            let bary = closest_on_triangle(p, a, b, c);
            let expected = bvh.closest_point(p).unwrap().point;
            let got = interpolate3(bary, a, b, c);
            assert!(got.distance(expected) < 1e-4, "{p}: {got} vs {expected}");
        }
    }
}
