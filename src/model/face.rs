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

impl FaceModel {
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
