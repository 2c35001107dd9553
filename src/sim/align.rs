//! The similarity (rotation, scale, translation) that best carries one face's skin onto another's,
//! vertex for vertex: how an adapted model's displacements are compared with its generic's
//! (`compare`), and how its generic's muscle zones are laid onto it (`muscle`).

use glam::{DMat3, DVec3, Vec3};

/// The similarity `p ↦ s R p + t` that carries one face onto another.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Similarity {
    /// A proper rotation.
    pub rotation: DMat3,
    /// A positive scale.
    pub scale: f64,
    /// The translation.
    pub translation: DVec3,
}

impl Similarity {
    /// `s R v`: a displacement carried over.
    pub fn vector(&self, v: Vec3) -> Vec3 {
        (self.rotation * v.as_dvec3() * self.scale).as_vec3()
    }

    /// `s R p + t`.
    pub fn point(&self, p: DVec3) -> DVec3 {
        self.rotation * p * self.scale + self.translation
    }
}

/// The similarity minimising `Σ |s R p_i + t − q_i|²` (Umeyama 1991). `None` when the lengths
/// differ, a set is degenerate (all points on a line) or not finite.
pub fn similarity(from: &[Vec3], onto: &[Vec3]) -> Option<Similarity> {
    if from.len() != onto.len() || from.len() < 3 {
        return None;
    }
    let n = from.len() as f64;
    let mean = |p: &[Vec3]| p.iter().map(|v| v.as_dvec3()).sum::<DVec3>() / n;
    let (pm, qm) = (mean(from), mean(onto));
    // Cross-covariance M = Σ (q − q̄)(p − p̄)ᵀ and the spread of `from`.
    let mut m = DMat3::ZERO;
    let mut spread = 0.0;
    for (p, q) in from.iter().zip(onto) {
        let (p, q) = (p.as_dvec3() - pm, q.as_dvec3() - qm);
        m += DMat3::from_cols(q * p.x, q * p.y, q * p.z);
        spread += p.length_squared();
    }
    let rotation = nearest_rotation(m)?;
    // Umeyama's scale: tr(Rᵀ M) / Σ |p − p̄|².
    let t = rotation.transpose() * m;
    let scale = (t.x_axis.x + t.y_axis.y + t.z_axis.z) / spread;
    (scale.is_finite() && scale > 0.0).then(|| Similarity {
        rotation,
        scale,
        translation: qm - rotation * pm * scale,
    })
}

/// The rotation nearest `m` (the orthogonal factor of its polar decomposition, which is what
/// Umeyama's SVD gives when `det m > 0`), by Newton's iteration `R ← (R + R⁻ᵀ) / 2`. Faces that
/// correspond vertex by vertex never need the reflection case; it is refused.
fn nearest_rotation(m: DMat3) -> Option<DMat3> {
    let norm = m.to_cols_array().iter().map(|x| x * x).sum::<f64>().sqrt();
    if !(norm.is_finite() && norm > 0.0) || m.determinant() <= 1e-12 * norm * norm * norm {
        return None;
    }
    let mut r = m * (1.0 / norm);
    for _ in 0..100 {
        let next = (r + r.inverse().transpose()) * 0.5;
        let change = (next - r)
            .to_cols_array()
            .iter()
            .map(|x| x.abs())
            .sum::<f64>();
        r = next;
        if change < 1e-13 {
            break;
        }
    }
    r.is_finite().then_some(r)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_similarity_undoes_a_turn_and_a_scale() {
        let pts: Vec<Vec3> = (0..40)
            .map(|i| {
                let t = i as f32 * 0.7;
                Vec3::new(
                    t.sin() * 30.0,
                    (t * 1.3).cos() * 20.0,
                    t.cos() * 10.0 + i as f32,
                )
            })
            .collect();
        let turn = glam::Mat3::from_rotation_y(0.5) * glam::Mat3::from_rotation_x(-0.3);
        let moved: Vec<Vec3> = pts
            .iter()
            .map(|p| turn * *p * 0.001 + Vec3::new(0.3, -1.2, 0.7))
            .collect();
        let s = similarity(&moved, &pts).unwrap();
        assert!((s.scale - 1000.0).abs() < 1e-3, "{}", s.scale);
        let d = turn * Vec3::new(0.002, 0.0, -0.001);
        assert!(s.vector(d).distance(Vec3::new(2.0, 0.0, -1.0)) < 1e-4);
        assert!(s.point(moved[7].as_dvec3()).distance(pts[7].as_dvec3()) < 1e-3);
        // A set on a line has no rotation.
        let line: Vec<Vec3> = (0..5).map(|i| Vec3::X * i as f32).collect();
        assert!(similarity(&line, &line).is_none());
    }
}
