//! Comparing two displacement fields: the same expression on two faces (`expression_transfer`,
//! DESIGN §5 and §7).
//!
//! The other face (an adapted model, in the scan's frame and units) is brought into the reference's
//! (the generic's) by the similarity, rotation and scale, that best maps its rest skin onto the
//! reference's rest skin (Umeyama 1991, least squares over every vertex); its displacements are
//! turned and scaled by it, and the relative L2 difference `‖a − s R b‖ / ‖a‖` is taken over every
//! skin vertex. Vertex `i` of one field corresponds to vertex `i` of the other, which every facefit
//! skin guarantees (DESIGN §4). The paper's claim (§1, §4) that an adapted face "can be animated
//! immediately with the given muscle parameters" is this figure being small.

use std::collections::BTreeMap;

use glam::{DMat3, DVec3, Vec3};

use super::error::SimError;
use super::expression::{require, EXPRESSION_NAMES};
use super::Animator;
use crate::model::FaceModel;

/// The rotation and scale that carry one face's vectors into another face's frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Similarity {
    /// A proper rotation.
    pub rotation: DMat3,
    /// A positive scale.
    pub scale: f64,
}

impl Similarity {
    /// `s R v`.
    pub fn apply(&self, v: Vec3) -> Vec3 {
        (self.rotation * v.as_dvec3() * self.scale).as_vec3()
    }
}

/// The similarity `(R, s)` minimising `Σ |s R (p_i − p̄) − (q_i − q̄)|²` (the translation is then
/// `q̄ − s R p̄`, which displacements do not need). `None` when the lengths differ, a set is
/// degenerate (all points on a line) or not finite.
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
    (scale.is_finite() && scale > 0.0).then_some(Similarity { rotation, scale })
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
        let change = (next - r).to_cols_array().iter().map(|x| x.abs()).sum::<f64>();
        r = next;
        if change < 1e-13 {
            break;
        }
    }
    r.is_finite().then_some(r)
}

/// `‖a − b‖ / ‖a‖` over every vertex. `None` when the lengths differ or `a` is still.
pub fn relative_l2(reference: &[Vec3], other: &[Vec3]) -> Option<f32> {
    if reference.len() != other.len() {
        return None;
    }
    let mut diff = 0.0f64;
    let mut norm = 0.0f64;
    for (a, b) in reference.iter().zip(other) {
        let (a, b) = (a.as_dvec3(), b.as_dvec3());
        diff += (a - b).length_squared();
        norm += a.length_squared();
    }
    (norm > 0.0 && diff.is_finite()).then(|| (diff / norm).sqrt() as f32)
}

/// One expression's displacement field on a face: where each skin vertex moved from rest, model
/// coordinates.
pub fn displacement(animator: &mut Animator, expression: &str) -> Result<Vec<Vec3>, SimError> {
    animator.set_expression(&require(expression)?)?;
    animator.solve_equilibrium_from_rest();
    Ok(animator
        .skin_positions()
        .iter()
        .zip(&animator.model().skin.positions)
        .map(|(p, q)| *p - *q)
        .collect())
}

/// `expression_transfer` of DESIGN §5: for each built-in expression but neutral, the relative L2
/// difference between its displacement on `generic` and on `adapted` (turned and scaled into the
/// generic's frame by the similarity of their rest skins). Fails when the two skins do not
/// correspond vertex by vertex, or either model cannot be simulated.
pub fn expression_transfer(
    generic: &FaceModel,
    adapted: &FaceModel,
) -> Result<BTreeMap<String, f64>, SimError> {
    let (gs, ms) = (&generic.skin.positions, &adapted.skin.positions);
    if gs.len() != ms.len() {
        return Err(SimError::BadSkin(format!(
            "the adapted skin has {} vertices and the generic's {}: not adapted from this generic",
            ms.len(),
            gs.len()
        )));
    }
    let to_generic = similarity(ms, gs).ok_or_else(|| {
        SimError::BadSkin("the adapted skin cannot be aligned with the generic's".into())
    })?;
    let mut ga = Animator::new(generic)?;
    let mut ma = Animator::new(adapted)?;
    let mut out = BTreeMap::new();
    for name in EXPRESSION_NAMES.iter().skip(1) {
        let dg = displacement(&mut ga, name)?;
        let dm: Vec<Vec3> = displacement(&mut ma, name)?
            .into_iter()
            .map(|d| to_generic.apply(d))
            .collect();
        if let Some(r) = relative_l2(&dg, &dm) {
            out.insert(name.to_string(), f64::from(r));
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_turned_scaled_copy_agrees_and_a_different_field_does_not() {
        let a = vec![
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.0, 0.01, 0.0),
            Vec3::new(0.0, 2.0, 0.0),
        ];
        let scaled: Vec<Vec3> = a.iter().map(|v| *v * 1e-3).collect();
        assert!(relative_l2(&a, &a).unwrap() < 1e-7);
        let r = relative_l2(&a, &scaled).unwrap();
        assert!((r - 0.999).abs() < 1e-4, "{r}");
        let mut off = a.clone();
        off[2].y *= 0.5;
        let r = relative_l2(&a, &off).unwrap();
        assert!(r > 0.4, "{r}");
        assert!(relative_l2(&a, &a[..2]).is_none());
        assert!(relative_l2(&[Vec3::ZERO], &[Vec3::X]).is_none());
    }

    #[test]
    fn the_similarity_undoes_a_turn_and_a_scale() {
        let pts: Vec<Vec3> = (0..40)
            .map(|i| {
                let t = i as f32 * 0.7;
                Vec3::new(t.sin() * 30.0, (t * 1.3).cos() * 20.0, t.cos() * 10.0 + i as f32)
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
        assert!(s.apply(d).distance(Vec3::new(2.0, 0.0, -1.0)) < 1e-4);
        // A set on a line has no rotation.
        let line: Vec<Vec3> = (0..5).map(|i| Vec3::X * i as f32).collect();
        assert!(similarity(&line, &line).is_none());
    }
}
