//! `FaceModel`: one control model in memory, generic or adapted.

use std::path::PathBuf;

use std::sync::Arc;

use crate::geom::TriMesh;
use crate::io::rig::Rig;
use crate::model::bindings::{BindingCache, SkinBindings};

/// A control model: the meshes of a model folder plus its rig.
///
/// The skin is the animated layer; its vertex order and triangle order are the generic's, always.
#[derive(Clone, Debug, PartialEq)]
pub struct FaceModel {
    /// The skin (with UVs: the generic's albedo chart, or the scan texture's after Eq. 20).
    pub skin: TriMesh,
    /// The skull without the mandible; muscle attachments lie on it.
    pub skull: TriMesh,
    /// The mandible; rotates about `rig.jaw`.
    pub jaw: TriMesh,
    /// Both eyeballs in one mesh, right eye's vertices first, coloured (sclera, iris, pupil) by `colors`.
    pub eyes: TriMesh,
    /// Number of `eyes` vertices belonging to the right eye (the rest are the left's).
    pub right_eye_vertices: u32,
    /// Upper teeth row (fixed to the skull).
    pub teeth_upper: TriMesh,
    /// Lower teeth row (rides on the jaw).
    pub teeth_lower: TriMesh,
    /// Muscles, landmarks, regions, jaw and eyes.
    pub rig: Rig,
    /// The skin's texture image, if any (the generic's albedo, or the scan's reflectance image).
    pub texture: Option<PathBuf>,
    /// The skull's and jaw's bindings to the skin, computed on first use (`skin_bindings`).
    pub bindings: BindingCache,
}

/// What a `FaceModel` is made of: every field but its caches. Loading a model folder, building the
/// generic and adapting all make one of these and call `FaceModel::new`, so a model always starts with
/// empty caches.
#[derive(Clone, Debug, PartialEq)]
pub struct FaceParts {
    /// `FaceModel::skin`.
    pub skin: TriMesh,
    /// `FaceModel::skull`.
    pub skull: TriMesh,
    /// `FaceModel::jaw`.
    pub jaw: TriMesh,
    /// `FaceModel::eyes`.
    pub eyes: TriMesh,
    /// `FaceModel::right_eye_vertices`.
    pub right_eye_vertices: u32,
    /// `FaceModel::teeth_upper`.
    pub teeth_upper: TriMesh,
    /// `FaceModel::teeth_lower`.
    pub teeth_lower: TriMesh,
    /// `FaceModel::rig`.
    pub rig: Rig,
    /// `FaceModel::texture`.
    pub texture: Option<PathBuf>,
}

impl FaceModel {
    /// The model of `parts`, its bindings not yet computed (the first `skin_bindings` call does).
    pub fn new(parts: FaceParts) -> Self {
        let FaceParts {
            skin,
            skull,
            jaw,
            eyes,
            right_eye_vertices,
            teeth_upper,
            teeth_lower,
            rig,
            texture,
        } = parts;
        Self {
            skin,
            skull,
            jaw,
            eyes,
            right_eye_vertices,
            teeth_upper,
            teeth_lower,
            rig,
            texture,
            bindings: BindingCache::default(),
        }
    }

    /// The skin neighbours and the skull, jaw and pivot bound to the skin, which every adaptation of
    /// this model needs: computed on the first call, then reused while the meshes stay the same.
    pub fn skin_bindings(&self) -> Arc<SkinBindings> {
        self.bindings.get(
            &self.skin,
            &self.skull,
            &self.jaw,
            glam::Vec3::from_array(self.rig.jaw.pivot),
        )
    }
}
