//! `Animator`: one control model made animatable — its skin, muscle layer, jaw and eyelids wired
//! together and driven by expressions or raw controls, and the posed meshes it produces.

use glam::{DAffine3, Vec3};

use super::error::SimError;
use super::expression::Expression;
use super::muscle::MuscleField;
use super::pose::{JawPose, PoseRig};
use super::script::Script;
use super::skin::{EquilibriumReport, SimFrame, Skin, SkinParams};
use crate::geom::TriMesh;
use crate::model::keypoints;
use crate::model::FaceModel;

/// Force of a strength-1 muscle at full contraction on a vertex of mean area, in units of the
/// edge stiffness. Calibrated on the generic so that zygomaticus major at full contraction moves
/// the mouth corner by about 0.15 IOD (≈ 10 mm), the range measured on smiling adults. Twice this
/// reads better in renders but buckles the thin eyelids under orbicularis oculi at full
/// contraction into crumples that differ between the left and the right eye (a sheet compressed
/// past its soft range has several minima), so the expressions use stronger contractions instead.
pub const DEFAULT_MUSCLE_FORCE: f64 = 0.3;

/// Eyelid closure per unit of orbicularis oculi contraction, on its side. The muscle's palpebral
/// part closes the lids by sliding them over the eyeball; as a pull in the face's plane toward its
/// epicentre it could only press the lid skin onto the globe (which the skin's eyeball contact
/// holds off), so that part of it turns the lids about the eyeball's centre as the eyelid control
/// does, and the pull does the orbital part's work on the skin around.
pub const PALPEBRAL_CLOSURE: f32 = 1.0;

/// The controls of a face at one instant, resolved against a rig.
#[derive(Clone, Debug, PartialEq)]
pub struct Controls {
    /// Contraction in [0, 1] of each rig muscle, in the rig's order.
    pub contractions: Vec<f32>,
    /// Jaw opening, degrees.
    pub jaw_deg: f32,
    /// Eyelid closure of both eyes (see `pose`).
    pub eyelids: f32,
    /// Closure added to one eye: the subject's right, then the left (a blink, a wink).
    pub eyelids_each: [f32; 2],
}

/// The parts of a posed face, in the model's coordinates.
#[derive(Clone, Debug, PartialEq)]
pub struct PosedFace {
    /// The skin, with the model's UVs and topology.
    pub skin: TriMesh,
    /// The eyeballs (they do not move).
    pub eyes: TriMesh,
    /// The upper teeth (fixed to the skull).
    pub teeth_upper: TriMesh,
    /// The lower teeth, on the jaw.
    pub teeth_lower: TriMesh,
    /// The mandible.
    pub jaw: TriMesh,
}

/// A control model set up for animation.
#[derive(Clone, Debug)]
pub struct Animator {
    model: FaceModel,
    skin: Skin,
    muscles: MuscleField,
    pose: PoseRig,
    controls: Controls,
    iod: f32,
    /// The muscle indices of orbicularis oculi on the subject's right and left (see
    /// `PALPEBRAL_CLOSURE`).
    palpebral: [Option<usize>; 2],
}

impl Animator {
    /// Sets up `model` with the default parameters.
    pub fn new(model: &FaceModel) -> Result<Self, SimError> {
        Self::with_params(model, SkinParams::default(), DEFAULT_MUSCLE_FORCE)
    }

    /// Sets up `model` with explicit skin parameters and muscle force scale.
    pub fn with_params(
        model: &FaceModel,
        params: SkinParams,
        muscle_force: f64,
    ) -> Result<Self, SimError> {
        let eyes = &model.rig.eyes;
        if eyes.len() < 2 {
            return Err(SimError::MissingEyes(eyes.len()));
        }
        let (re, le) = (Vec3::from(eyes[0].centre), Vec3::from(eyes[1].centre));
        let iod = keypoints::iod(re, le);
        if !(iod.is_finite() && iod > 0.0) {
            return Err(SimError::BadSkin(format!(
                "the eye centres are {iod} apart; the IOD sets the model's scale and must be positive"
            )));
        }
        let frame = SimFrame {
            origin: ((re + le) * 0.5).as_dvec3(),
            length: f64::from(iod),
        };
        // An adapted model is simulated against its generic (`Rig::reference`); a generic, whose
        // reference is itself, and a model without one, against its own rest shape.
        let reference = model.rig.reference.as_ref().filter(|r| {
            r.skin.len() == model.skin.positions.len()
                && r.skin
                    .iter()
                    .zip(&model.skin.positions)
                    .any(|(a, b)| Vec3::from(*a) != *b)
        });
        let reference_skin: Option<Vec<Vec3>> =
            reference.map(|r| r.skin.iter().map(|p| Vec3::from(*p)).collect());
        let mut skin = Skin::new(
            &model.skin,
            &model.skull,
            model.rig.tissue_anchors.as_deref(),
            reference_skin.as_deref(),
            frame,
            params,
        )?;
        let eyeballs: Vec<(Vec3, f32)> = eyes
            .iter()
            .map(|e| (Vec3::from(e.centre), e.radius))
            .collect();
        skin.set_eyeballs(&eyeballs);
        let muscles = MuscleField::new(
            &model.rig,
            &model.skin,
            &skin,
            &model.skull,
            &model.jaw,
            muscle_force,
            reference,
        )?;
        let pose = PoseRig::new(&model.rig, &model.skin.positions)?;
        let controls = Controls {
            contractions: vec![0.0; muscles.len()],
            jaw_deg: 0.0,
            eyelids: 0.0,
            eyelids_each: [0.0; 2],
        };
        let mut animator = Self {
            model: model.clone(),
            skin,
            muscles,
            pose,
            controls,
            iod,
            palpebral: [None; 2],
        };
        animator.palpebral = ["orbicularis_oculi_right", "orbicularis_oculi_left"]
            .map(|name| animator.muscle_index(name));
        Ok(animator)
    }

    /// The model's inter-ocular distance (its scale), model units.
    pub fn iod(&self) -> f32 {
        self.iod
    }

    /// The model being animated (rest pose).
    pub fn model(&self) -> &FaceModel {
        &self.model
    }

    /// The skin simulation.
    pub fn skin(&self) -> &Skin {
        &self.skin
    }

    /// The skin simulation, mutable (reset, direct positions).
    pub fn skin_mut(&mut self) -> &mut Skin {
        &mut self.skin
    }

    /// The muscle layer.
    pub fn muscles(&self) -> &MuscleField {
        &self.muscles
    }

    /// The controls in effect.
    pub fn controls(&self) -> &Controls {
        &self.controls
    }

    /// Index of the rig muscle called `name` (full name).
    pub fn muscle_index(&self, name: &str) -> Option<usize> {
        self.muscles.names().position(|n| n == name)
    }

    /// Resolves an expression's muscle keys against this rig: a key is a full muscle name or a bare
    /// name standing for its `_left` and `_right` muscles. Unknown keys are an error.
    pub fn controls_for(&self, expression: &Expression) -> Result<Controls, SimError> {
        let names: Vec<&str> = self.muscles.names().collect();
        let mut contractions = vec![0.0f32; names.len()];
        for (key, &value) in &expression.muscles {
            if !value.is_finite() {
                return Err(SimError::NotFinite {
                    what: format!("contraction of {key}"),
                    value,
                });
            }
            let mut found = false;
            for (k, name) in names.iter().enumerate() {
                let matches = *name == key
                    || name
                        .strip_prefix(key.as_str())
                        .is_some_and(|rest| rest == "_left" || rest == "_right");
                if matches {
                    contractions[k] = value.clamp(0.0, 1.0);
                    found = true;
                }
            }
            if !found {
                return Err(SimError::UnknownMuscle {
                    name: key.clone(),
                    known: names.join(", "),
                });
            }
        }
        for (what, value) in [
            ("jaw_deg", expression.jaw_deg),
            ("eyelids", expression.eyelids),
        ] {
            if !value.is_finite() {
                return Err(SimError::NotFinite {
                    what: what.to_string(),
                    value,
                });
            }
        }
        Ok(Controls {
            contractions,
            jaw_deg: expression.jaw_deg,
            eyelids: expression.eyelids,
            eyelids_each: [0.0; 2],
        })
    }

    /// Applies `expression` (see `controls_for`).
    pub fn set_expression(&mut self, expression: &Expression) -> Result<(), SimError> {
        let controls = self.controls_for(expression)?;
        self.set_controls(controls);
        Ok(())
    }

    /// Applies resolved controls: moves the tissue anchors (jaw, eyelids) and sets the muscle
    /// forces. Contractions beyond [0, 1] and out-of-range angles are clamped.
    pub fn set_controls(&mut self, mut controls: Controls) {
        controls.contractions.resize(self.muscles.len(), 0.0);
        let jaw = self.jaw_pose_for(controls.jaw_deg);
        let mut closure = [0.0; 2];
        for ((lid, m), each) in closure
            .iter_mut()
            .zip(self.palpebral)
            .zip(controls.eyelids_each)
        {
            let contraction = m
                .and_then(|m| controls.contractions.get(m))
                .map_or(0.0, |c| c.clamp(0.0, 1.0));
            let each = if each.is_finite() { each } else { 0.0 };
            *lid = controls.eyelids + each + PALPEBRAL_CLOSURE * contraction;
        }
        let tissue = self.pose.tissue_pose(&jaw, closure);
        self.skin.set_tissue_pose(&tissue);
        let pulls = self.muscles.pulls(&controls.contractions, &jaw, &self.skin);
        self.skin.set_pulls(pulls);
        self.controls = controls;
    }

    fn jaw_pose_for(&self, jaw_deg: f32) -> JawPose {
        self.pose.jaw(jaw_deg)
    }

    /// Where the mandible (and the lower teeth on it) goes from rest at a jaw opening of `jaw_deg`
    /// (clamped like the controls), as a model-space transform.
    pub fn jaw_transform(&self, jaw_deg: f32) -> DAffine3 {
        self.jaw_pose_for(jaw_deg).transform(1.0)
    }

    /// The largest jaw opening of this rig, degrees.
    pub fn max_jaw_deg(&self) -> f32 {
        self.pose.max_open_deg()
    }

    /// Advances the dynamics by `dt` seconds (playback).
    pub fn step(&mut self, dt: f64) {
        self.skin.step(dt);
    }

    /// Brings the skin to rest under the current controls, starting from where it is now.
    pub fn solve_equilibrium(&mut self) -> EquilibriumReport {
        self.skin.solve_equilibrium()
    }

    /// The pose the current controls define, whatever was shown before: the skin is put back at
    /// rest and brought to equilibrium from there. Where the skin bunches up it has neighbouring
    /// equilibria, and a solve from the previous pose can end millimetres away (anger after
    /// happiness: 2.2 mm), so the command line, the baked morph targets and the editor all pose
    /// through this.
    pub fn solve_equilibrium_from_rest(&mut self) -> EquilibriumReport {
        self.skin.reset();
        self.skin.solve_equilibrium()
    }

    /// The skin's current positions, model coordinates.
    pub fn skin_positions(&self) -> Vec<Vec3> {
        self.skin.positions()
    }

    /// Every part of the face in its current pose.
    pub fn posed(&self) -> PosedFace {
        let mut skin = self.model.skin.clone();
        skin.positions = self.skin.positions();
        if skin.normals.is_some() {
            skin.normals = Some(skin.compute_vertex_normals());
        }
        let jaw_from_rest = self.jaw_transform(self.controls.jaw_deg);
        let on_jaw = |mesh: &TriMesh| {
            let mut m = mesh.clone();
            m.map_positions(|p| jaw_from_rest.transform_point3(p.as_dvec3()).as_vec3());
            m
        };
        PosedFace {
            skin,
            eyes: self.model.eyes.clone(),
            teeth_upper: self.model.teeth_upper.clone(),
            teeth_lower: on_jaw(&self.model.teeth_lower),
            jaw: on_jaw(&self.model.jaw),
        }
    }

    /// Plays `script` from the current state at its frame rate, calling `on_frame(index, time,
    /// self)` after each frame's dynamics. Stops at the first frame whose controls do not resolve.
    pub fn play(
        &mut self,
        script: &Script,
        mut on_frame: impl FnMut(usize, f32, &Animator),
    ) -> Result<(), SimError> {
        let dt = 1.0 / f64::from(script.fps);
        for frame in 0..script.frame_count() {
            let time = frame as f32 / script.fps;
            self.set_expression(&script.sample(time))?;
            if frame > 0 {
                self.step(dt);
            }
            on_frame(frame, time, self);
        }
        Ok(())
    }
}
