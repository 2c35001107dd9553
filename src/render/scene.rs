//! The scene description: plain data saying what to draw, with no GPU objects in it. The editor builds
//! one every frame (cheaply: meshes and textures are shared through `Arc`), the CLI once; the
//! `SceneRenderer` turns it into draw calls and uploads only what changed.

use std::sync::Arc;

use glam::Vec3;

use crate::geom::TriMesh;

/// An sRGB-encoded colour with linear alpha, each channel in [0, 1] (what a colour picker shows).
pub type Rgba = [f32; 4];

/// How a mesh's surface is coloured.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Surface {
    /// Lit with one flat colour (the clay look that shows form best).
    Shaded(Rgba),
    /// Lit, coloured by the mesh's texture at its UVs (falls back to `Shaded` grey when the mesh has no
    /// texture or no UVs).
    Textured,
    /// Lit, coloured by the mesh's per-vertex colours (falls back to `Shaded` grey without them).
    VertexColored,
    /// Not drawn (a wireframe overlay may still be).
    Hidden,
}

/// How a mesh is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeshStyle {
    /// The surface colouring.
    pub surface: Surface,
    /// Opacity of the surface in [0, 1]; below 1 it is drawn after the opaque meshes, blended, without
    /// writing depth (so overlays and meshes inside it show through).
    pub alpha: f32,
    /// A wireframe of the mesh's edges drawn over its surface, in this colour.
    pub wireframe: Option<Rgba>,
}

impl Default for MeshStyle {
    fn default() -> Self {
        Self {
            surface: Surface::Shaded(CLAY),
            alpha: 1.0,
            wireframe: None,
        }
    }
}

/// The default surface colour: a warm light clay, neutral enough to judge form.
pub const CLAY: Rgba = [0.80, 0.74, 0.68, 1.0];

/// The default background: a neutral mid grey, dark enough that a light face reads against it.
pub const BACKGROUND: Rgba = [0.23, 0.24, 0.26, 1.0];

/// One mesh of the scene.
#[derive(Clone, Debug)]
pub struct SceneMesh {
    /// Identifies the mesh across frames ("scan", "adapted skin", "eyes"): the renderer keeps its GPU
    /// buffers under this name and re-uploads only when `mesh` or `texture` is a different `Arc`.
    pub name: String,
    /// The geometry (with optional UVs and per-vertex colours). Normals are recomputed from the
    /// positions when the mesh has none.
    pub mesh: Arc<TriMesh>,
    /// The RGBA texture (sRGB) for `Surface::Textured`.
    pub texture: Option<Arc<image::RgbaImage>>,
    /// How to draw it.
    pub style: MeshStyle,
}

impl SceneMesh {
    /// A mesh drawn with `style` and no texture.
    pub fn new(name: impl Into<String>, mesh: Arc<TriMesh>, style: MeshStyle) -> Self {
        Self {
            name: name.into(),
            mesh,
            texture: None,
            style,
        }
    }

    /// The same mesh, textured with `texture`.
    pub fn with_texture(mut self, texture: Arc<image::RgbaImage>) -> Self {
        self.texture = Some(texture);
        self
    }
}

/// Whether an overlay is hidden by surfaces in front of it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Depth {
    /// Depth-tested: hidden behind opaque surfaces (visible through translucent ones).
    Occluded,
    /// Drawn over everything (x-ray), after all meshes.
    OnTop,
}

/// Line segments of one colour and width.
#[derive(Clone, Debug, PartialEq)]
pub struct LineSet {
    /// Segments `[start, end]` in world coordinates.
    pub segments: Vec<[Vec3; 2]>,
    /// Colour of every segment.
    pub color: Rgba,
    /// Width on screen, pixels.
    pub width_px: f32,
    /// Hidden by surfaces, or drawn over them.
    pub depth: Depth,
}

/// Round markers of one colour and size.
#[derive(Clone, Debug, PartialEq)]
pub struct PointSet {
    /// Marker centres in world coordinates.
    pub positions: Vec<Vec3>,
    /// Colour of every marker.
    pub color: Rgba,
    /// Diameter on screen, pixels.
    pub size_px: f32,
    /// Hidden by surfaces, or drawn over them.
    pub depth: Depth,
}

/// Everything to draw in one view.
#[derive(Clone, Debug)]
pub struct Scene {
    /// Meshes, drawn opaque ones first, translucent ones after in this order.
    pub meshes: Vec<SceneMesh>,
    /// Line overlays.
    pub lines: Vec<LineSet>,
    /// Point overlays.
    pub points: Vec<PointSet>,
    /// Background colour (its alpha is written to the image, so 0 gives a transparent background).
    pub background: Rgba,
}

impl Default for Scene {
    fn default() -> Self {
        Self {
            meshes: Vec::new(),
            lines: Vec::new(),
            points: Vec::new(),
            background: BACKGROUND,
        }
    }
}

impl Scene {
    /// Axis-aligned bounds `(min, max)` of the visible meshes (and overlays), for framing a camera;
    /// `None` for an empty scene.
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        let mesh_bounds = self
            .meshes
            .iter()
            .filter(|m| m.style.surface != Surface::Hidden || m.style.wireframe.is_some())
            .filter_map(|m| m.mesh.bounds());
        let line_points = self
            .lines
            .iter()
            .flat_map(|l| l.segments.iter().flatten())
            .map(|&p| (p, p));
        let points = self
            .points
            .iter()
            .flat_map(|p| p.positions.iter())
            .map(|&p| (p, p));
        mesh_bounds
            .chain(line_points)
            .chain(points)
            .filter(|(lo, hi)| lo.is_finite() && hi.is_finite())
            .reduce(|(a_lo, a_hi), (b_lo, b_hi)| (a_lo.min(b_lo), a_hi.max(b_hi)))
    }
}

impl Scene {
    /// Every position that is drawn (visible meshes' vertices and overlay points), for
    /// `Camera::frame_points`, which centres what is drawn rather than its bounding box.
    pub fn framing_points(&self) -> Vec<Vec3> {
        let meshes = self
            .meshes
            .iter()
            .filter(|m| m.style.surface != Surface::Hidden || m.style.wireframe.is_some())
            .flat_map(|m| m.mesh.positions.iter().copied());
        let lines = self
            .lines
            .iter()
            .flat_map(|l| l.segments.iter().flatten().copied());
        let points = self.points.iter().flat_map(|p| p.positions.iter().copied());
        meshes.chain(lines).chain(points).collect()
    }
}

/// sRGB-encoded channel to linear light (the GPU blends and lights in linear).
pub fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// An sRGB `Rgba` as linear RGB with the same alpha.
pub fn rgba_to_linear(c: Rgba) -> [f32; 4] {
    [
        srgb_to_linear(c[0]),
        srgb_to_linear(c[1]),
        srgb_to_linear(c[2]),
        c[3],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounds_cover_meshes_and_overlays_but_not_hidden_meshes() {
        let quad = Arc::new(TriMesh::new(
            vec![Vec3::ZERO, Vec3::X, Vec3::Y],
            vec![[0, 1, 2]],
        ));
        let far = Arc::new(TriMesh::new(
            vec![Vec3::splat(100.0), Vec3::splat(101.0), Vec3::splat(102.0)],
            vec![[0, 1, 2]],
        ));
        let hidden = MeshStyle {
            surface: Surface::Hidden,
            ..Default::default()
        };
        let scene = Scene {
            meshes: vec![
                SceneMesh::new("a", quad, MeshStyle::default()),
                SceneMesh::new("b", far, hidden),
            ],
            points: vec![PointSet {
                positions: vec![Vec3::new(0.0, 0.0, -5.0)],
                color: [1.0, 0.0, 0.0, 1.0],
                size_px: 4.0,
                depth: Depth::OnTop,
            }],
            ..Default::default()
        };
        let (lo, hi) = scene.bounds().unwrap();
        assert_eq!(lo, Vec3::new(0.0, 0.0, -5.0));
        assert_eq!(hi, Vec3::new(1.0, 1.0, 0.0));
        assert!(Scene::default().bounds().is_none());
    }

    #[test]
    fn srgb_mid_grey_is_about_a_fifth_linear() {
        assert!((srgb_to_linear(0.5) - 0.214).abs() < 1e-3);
        assert_eq!(srgb_to_linear(0.0), 0.0);
        assert!((srgb_to_linear(1.0) - 1.0).abs() < 1e-6);
    }
}
