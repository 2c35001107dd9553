//! The scene of a control model (generic or adapted): the skin textured with its albedo where there is
//! one (else clay-shaded), the eyeballs in their vertex colours (sclera, iris, pupil), and both rows
//! of teeth. Used by `facefit render --model`, the landmark image and the editor's model display.

use std::sync::Arc;

use super::scene::{MeshStyle, Scene, SceneMesh, Surface};
use crate::model::FaceModel;

/// Scene mesh names used for a model's parts (the editor updates positions under these names).
pub const SKIN: &str = "skin";
/// See `SKIN`.
pub const EYES: &str = "eyes";
/// See `SKIN`.
pub const TEETH_UPPER: &str = "teeth_upper";
/// See `SKIN`.
pub const TEETH_LOWER: &str = "teeth_lower";

/// Tooth enamel, a warm off-white (sRGB).
pub const TEETH_COLOR: [f32; 4] = [0.90, 0.87, 0.78, 1.0];

/// The model's skin, eyes and teeth as scene meshes. `albedo` is the skin's texture (the caller loads
/// `model.texture`); without it, or without skin UVs, the skin is clay-shaded.
pub fn model_scene(model: &FaceModel, albedo: Option<Arc<image::RgbaImage>>) -> Scene {
    let mut skin_style = MeshStyle::default();
    let mut skin = SceneMesh::new(SKIN, Arc::new(model.skin.clone()), skin_style);
    if let (Some(albedo), Some(_)) = (albedo, &model.skin.uvs) {
        skin_style.surface = Surface::Textured;
        skin = skin.with_texture(albedo);
        skin.style = skin_style;
    }
    let mut meshes = vec![skin];
    let parts = [
        (EYES, &model.eyes, Surface::VertexColored),
        (
            TEETH_UPPER,
            &model.teeth_upper,
            Surface::Shaded(TEETH_COLOR),
        ),
        (
            TEETH_LOWER,
            &model.teeth_lower,
            Surface::Shaded(TEETH_COLOR),
        ),
    ];
    for (name, mesh, surface) in parts {
        // A model folder may lack a part (an artist's edit); an empty mesh has nothing to draw.
        if mesh.triangles.is_empty() {
            continue;
        }
        meshes.push(SceneMesh::new(
            name,
            Arc::new(mesh.clone()),
            MeshStyle {
                surface,
                ..Default::default()
            },
        ));
    }
    Scene {
        meshes,
        ..Default::default()
    }
}
