//! Reading colour off a scan and off an adapted model: bilinear texture sampling and the scan's colour at
//! a surface point, through that scan triangle's own corner UVs or its vertex colours. The bake
//! (`adapt::bake`) and the texture-fidelity figure (`adapt::fidelity`) both read colour this way, so the
//! figure measures the bake with the rule it was made by.

use glam::{Vec2, Vec3};

use crate::geom::TriMesh;

/// A borrowed 8-bit image (RGB or RGBA; alpha is ignored), sampled in its own encoding (sRGB bytes).
#[derive(Clone, Copy, Debug)]
pub struct Texels<'a> {
    data: &'a [u8],
    width: u32,
    height: u32,
    channels: usize,
}

impl<'a> Texels<'a> {
    /// An RGBA image.
    pub fn rgba(image: &'a image::RgbaImage) -> Self {
        Self {
            data: image.as_raw(),
            width: image.width(),
            height: image.height(),
            channels: 4,
        }
    }

    /// An RGB image.
    pub fn rgb(image: &'a image::RgbImage) -> Self {
        Self {
            data: image.as_raw(),
            width: image.width(),
            height: image.height(),
            channels: 3,
        }
    }

    /// Width and height in texels.
    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    #[inline]
    fn texel(&self, x: u32, y: u32) -> Vec3 {
        let i = (y as usize * self.width as usize + x as usize) * self.channels;
        Vec3::new(
            self.data[i] as f32,
            self.data[i + 1] as f32,
            self.data[i + 2] as f32,
        )
    }

    /// The colour (0–255 per channel) at texture coordinate `uv` (OBJ convention, v up), bilinear
    /// between texel centres at `(i + 0.5) / size`, clamped at the image's edges. Black for an empty
    /// image or a non-finite `uv`.
    #[inline]
    pub fn sample(&self, uv: Vec2) -> Vec3 {
        if self.width == 0 || self.height == 0 || !uv.is_finite() {
            return Vec3::ZERO;
        }
        let x = uv.x * self.width as f32 - 0.5;
        let y = (1.0 - uv.y) * self.height as f32 - 0.5;
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let clamp_x = |v: f32| v.clamp(0.0, (self.width - 1) as f32) as u32;
        let clamp_y = |v: f32| v.clamp(0.0, (self.height - 1) as f32) as u32;
        let (xa, xb) = (clamp_x(x0), clamp_x(x0 + 1.0));
        let (ya, yb) = (clamp_y(y0), clamp_y(y0 + 1.0));
        let top = self.texel(xa, ya).lerp(self.texel(xb, ya), fx);
        let bottom = self.texel(xa, yb).lerp(self.texel(xb, yb), fx);
        top.lerp(bottom, fy)
    }
}

/// Where a scan's colour comes from.
#[derive(Clone, Copy, Debug)]
pub enum ScanColour<'a> {
    /// A texture read through each scan triangle's own corner UVs (the loaders split positions at UV
    /// seams, so a triangle's corners carry the UVs of its own atlas island).
    Texture {
        /// The image.
        texels: Texels<'a>,
        /// One UV per scan vertex.
        uvs: &'a [Vec2],
    },
    /// Per-vertex colours in [0, 1] (PLY `red/green/blue`, OBJ `v x y z r g b`), taken as sRGB.
    Vertex(&'a [Vec3]),
}

impl<'a> ScanColour<'a> {
    /// The colour source of `scan`: its texture when it has one and UVs to read it by, else its vertex
    /// colours, else `None` (a geometry-only scan).
    pub fn of(scan: &'a TriMesh, texture: Option<&'a image::RgbaImage>) -> Option<Self> {
        match (texture, &scan.uvs, &scan.colors) {
            (Some(texture), Some(uvs), _) => Some(ScanColour::Texture {
                texels: Texels::rgba(texture),
                uvs,
            }),
            (_, _, Some(colors)) => Some(ScanColour::Vertex(colors)),
            _ => None,
        }
    }

    /// The colour (0–255 per channel) the scan shows at `bary` on its triangle `[a, b, c]`.
    #[inline]
    pub fn at(&self, [a, b, c]: [u32; 3], bary: [f32; 3]) -> Vec3 {
        let (a, b, c) = (a as usize, b as usize, c as usize);
        match self {
            ScanColour::Texture { texels, uvs } => {
                texels.sample(uvs[a] * bary[0] + uvs[b] * bary[1] + uvs[c] * bary[2])
            }
            ScanColour::Vertex(colors) => {
                (colors[a] * bary[0] + colors[b] * bary[1] + colors[c] * bary[2])
                    .clamp(Vec3::ZERO, Vec3::ONE)
                    * 255.0
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bilinear_sampling_hits_texel_centres_and_blends_between_them() {
        // 2×1: left texel black, right texel white; v up, so row 0 is the top.
        let image = image::RgbImage::from_raw(2, 1, vec![0, 0, 0, 255, 255, 255]).unwrap();
        let t = Texels::rgb(&image);
        assert_eq!(t.sample(Vec2::new(0.25, 0.5)), Vec3::ZERO);
        assert_eq!(t.sample(Vec2::new(0.75, 0.5)), Vec3::splat(255.0));
        assert_eq!(t.sample(Vec2::new(0.5, 0.5)), Vec3::splat(127.5));
        // Clamped past the edges.
        assert_eq!(t.sample(Vec2::new(-3.0, 0.5)), Vec3::ZERO);
        assert_eq!(t.sample(Vec2::new(1.5, 7.0)), Vec3::splat(255.0));
    }

    #[test]
    fn v_is_up() {
        // 1×2: top row red, bottom row blue.
        let image = image::RgbImage::from_raw(1, 2, vec![255, 0, 0, 0, 0, 255]).unwrap();
        let t = Texels::rgb(&image);
        assert_eq!(t.sample(Vec2::new(0.5, 0.75)), Vec3::new(255.0, 0.0, 0.0));
        assert_eq!(t.sample(Vec2::new(0.5, 0.25)), Vec3::new(0.0, 0.0, 255.0));
    }

    #[test]
    fn vertex_colours_interpolate_and_texture_wins_when_both_exist() {
        let mut mesh = TriMesh::new(vec![Vec3::ZERO, Vec3::X, Vec3::Y], vec![[0, 1, 2]]);
        mesh.colors = Some(vec![Vec3::X, Vec3::Y, Vec3::Z]);
        let colour = ScanColour::of(&mesh, None).unwrap();
        let c = colour.at([0, 1, 2], [0.5, 0.5, 0.0]);
        assert!((c - Vec3::new(127.5, 127.5, 0.0)).length() < 1e-3, "{c}");
        let image = image::RgbaImage::from_pixel(1, 1, image::Rgba([9, 9, 9, 255]));
        assert!(
            ScanColour::of(&mesh, Some(&image)).is_some_and(|c| matches!(c, ScanColour::Vertex(_))),
            "a texture without UVs cannot be read"
        );
        mesh.uvs = Some(vec![Vec2::ZERO; 3]);
        let c = ScanColour::of(&mesh, Some(&image))
            .unwrap()
            .at([0, 1, 2], [1.0, 0.0, 0.0]);
        assert_eq!(c, Vec3::splat(9.0));
        mesh.uvs = None;
        mesh.colors = None;
        assert!(ScanColour::of(&mesh, Some(&image)).is_none());
    }
}
