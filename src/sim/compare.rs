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

use glam::Vec3;

use super::align::similarity;
use super::error::SimError;
use super::expression::{require, EXPRESSION_NAMES};
use super::Animator;
use crate::model::FaceModel;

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
            .map(|d| to_generic.vector(d))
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
}
