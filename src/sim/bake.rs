//! Baking the muscle system into blend shapes: each expression (or each muscle at full
//! contraction) simulated to equilibrium, for formats that play morph targets instead of
//! simulating (glTF export).
//!
//! Every shape is solved from the rest pose independently of the others, so the result does not
//! depend on their order and they can be solved in parallel. A blend shape is only meaningful as
//! a difference from the neutral face, so the neutral equilibrium is solved too and returned beside
//! the shapes: `delta = shape − neutral` keeps whatever the skin does with no controls at all out
//! of every target.

use glam::Vec3;
use rayon::prelude::*;

use super::animator::{Animator, Controls};
use super::arkit::ArkitShapes;
use super::error::SimError;
use super::expression::{require, EXPRESSION_NAMES};
use super::skin::EquilibriumReport;
use crate::model::FaceModel;

/// Name of the muscle-set shape that opens the jaw fully with every muscle relaxed.
pub const JAW_OPEN: &str = "jaw_open";
/// Name of the muscle-set shape that closes both eyes with every muscle relaxed.
pub const EYELIDS_CLOSED: &str = "eyelids_closed";

/// Which blend shapes to bake.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShapeSet {
    /// One per built-in expression but neutral (the paper's six and fear), by bare name.
    Expressions,
    /// One per rig muscle at full contraction (full muscle names), then `jaw_open` and
    /// `eyelids_closed`, so that any control setting is a weighted sum of the shapes.
    Muscles,
    /// ARKit's blendshapes by their exact names, as the bundled `assets/arkit.json` makes them
    /// (`sim::arkit`; the omitted ones are left out).
    Arkit,
}

/// One baked shape.
#[derive(Clone, Debug, PartialEq)]
pub struct BakedShape {
    /// The shape's name (expression or muscle name).
    pub name: String,
    /// The controls it was solved under.
    pub controls: Controls,
    /// Skin positions at equilibrium, model coordinates, the skin's vertex order.
    pub skin: Vec<Vec3>,
    /// How the equilibrium solve ended.
    pub report: EquilibriumReport,
}

/// The neutral face and the shapes of one set.
#[derive(Clone, Debug, PartialEq)]
pub struct Baked {
    /// Skin positions at equilibrium with every control at zero.
    pub neutral: Vec<Vec3>,
    /// The shapes, in the set's order.
    pub shapes: Vec<BakedShape>,
}

/// The controls of every shape of `set` on `animator`'s rig, named.
pub fn shape_controls(
    animator: &Animator,
    set: ShapeSet,
) -> Result<Vec<(String, Controls)>, SimError> {
    let relaxed = Controls {
        contractions: vec![0.0; animator.muscles().len()],
        jaw_deg: 0.0,
        eyelids: 0.0,
        eyelids_each: [0.0; 2],
    };
    match set {
        ShapeSet::Expressions => EXPRESSION_NAMES
            .iter()
            .filter(|n| **n != "neutral")
            .map(|n| Ok((n.to_string(), animator.controls_for(&require(n)?)?)))
            .collect(),
        ShapeSet::Muscles => {
            let mut out: Vec<(String, Controls)> = animator
                .muscles()
                .names()
                .enumerate()
                .map(|(k, name)| {
                    let mut c = relaxed.clone();
                    c.contractions[k] = 1.0;
                    (name.to_string(), c)
                })
                .collect();
            out.push((
                JAW_OPEN.to_string(),
                Controls {
                    jaw_deg: animator.max_jaw_deg(),
                    ..relaxed.clone()
                },
            ));
            out.push((
                EYELIDS_CLOSED.to_string(),
                Controls {
                    eyelids: 1.0,
                    ..relaxed
                },
            ));
            Ok(out)
        }
        ShapeSet::Arkit => ArkitShapes::bundled()?
            .made()
            .map(|shape| Ok((shape.name.clone(), shape.controls(animator)?)))
            .collect(),
    }
}

/// Bakes `set` on `model`, solving the shapes in parallel.
pub fn bake(model: &FaceModel, set: ShapeSet) -> Result<Baked, SimError> {
    bake_with_progress(model, set, &|_| {})
}

/// `bake`, calling `on_shape(total)` as each of the `total` shapes is done (from any thread), so a
/// caller can show progress.
pub fn bake_with_progress(
    model: &FaceModel,
    set: ShapeSet,
    on_shape: &(dyn Fn(usize) + Sync),
) -> Result<Baked, SimError> {
    let animator = Animator::new(model)?;
    let controls = shape_controls(&animator, set)?;
    let total = controls.len();
    let solve = |controls: Controls| -> (Vec<Vec3>, EquilibriumReport) {
        let mut a = animator.clone();
        a.set_controls(controls);
        let report = a.solve_equilibrium_from_rest();
        (a.skin_positions(), report)
    };
    let relaxed = Controls {
        contractions: vec![0.0; animator.muscles().len()],
        jaw_deg: 0.0,
        eyelids: 0.0,
        eyelids_each: [0.0; 2],
    };
    let (neutral, shapes) = rayon::join(
        || solve(relaxed).0,
        || {
            controls
                .into_par_iter()
                .map(|(name, c)| {
                    let (skin, report) = solve(c.clone());
                    on_shape(total);
                    BakedShape {
                        name,
                        controls: c,
                        skin,
                        report,
                    }
                })
                .collect::<Vec<_>>()
        },
    );
    Ok(Baked { neutral, shapes })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn generic() -> FaceModel {
        crate::model::load_model(std::path::Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/assets/generic"
        )))
        .unwrap()
    }

    #[test]
    fn expressions_bake_to_settled_shapes_that_move_the_face_and_neutral_is_the_rest_face() {
        let model = generic();
        let baked = bake(&model, ShapeSet::Expressions).unwrap();
        let names: Vec<&str> = baked.shapes.iter().map(|s| s.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "happiness",
                "anger",
                "surprise",
                "sadness",
                "disgust",
                "shouting",
                "fear"
            ]
        );
        let iod = Animator::new(&model).unwrap().iod();
        let rest_gap = baked
            .neutral
            .iter()
            .zip(&model.skin.positions)
            .map(|(a, b)| a.distance(*b))
            .fold(0.0f32, f32::max);
        assert!(rest_gap < 1e-3 * iod, "neutral moved {rest_gap} from rest");
        for shape in &baked.shapes {
            // At rest: the solver's last step is far under anything visible.
            assert!(
                shape.report.last_step < 1e-3 * iod,
                "{}: {:?}",
                shape.name,
                shape.report
            );
            let moved = shape
                .skin
                .iter()
                .zip(&baked.neutral)
                .map(|(a, b)| a.distance(*b))
                .fold(0.0f32, f32::max);
            // Every expression visibly moves some part of the face (over 2 % of the IOD).
            assert!(moved > 0.02 * iod, "{} moved only {moved}", shape.name);
        }
    }
}
