//! The scanner's reflectance image: a frontal orthographic camera and a small CPU rasteriser with a
//! z-buffer (plain Rust, so the core needs no GPU), shaded with a soft Lambert key and fill light.
//!
//! The raster keeps each pixel's chart coordinate, so colours (brows, lips, eye openings) are evaluated
//! per pixel from the face's own feature functions and stay crisp at any mesh density.

use glam::{Vec2, Vec3};
use image::{Rgb, RgbImage};
use rayon::prelude::*;

/// Fraction of the image kept free around the face on its longer-fitting side.
const MARGIN: f32 = 0.06;

/// The background colour of the reflectance image: a blue-grey no face colour uses, so "on the face"
/// is a plain pixel test.
pub const BACKGROUND: [u8; 3] = [18, 20, 30];

/// An orthographic camera looking down −Z at the person in the generic's frame (Y up, face toward +Z),
/// mapping millimetres to pixels (origin top-left, y down, pixel centres at +0.5; DESIGN §2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrontalCamera {
    /// Pixels per millimetre.
    pub pixels_per_mm: f32,
    /// The point (x, y) in millimetres that maps to the image centre.
    pub centre_mm: Vec2,
    /// Image width and height in pixels.
    pub size: (u32, u32),
}

impl FrontalCamera {
    /// A camera that fits the x–y extent `[lo, hi]` (millimetres) into an image of `size`, centred, with
    /// a small margin.
    pub fn framing(lo: Vec3, hi: Vec3, size: (u32, u32)) -> Self {
        let extent = (hi - lo).truncate().max(Vec2::splat(1e-3));
        let usable = Vec2::new(size.0 as f32, size.1 as f32) * (1.0 - 2.0 * MARGIN);
        Self {
            pixels_per_mm: (usable / extent).min_element(),
            centre_mm: ((lo + hi) * 0.5).truncate(),
            size,
        }
    }

    /// The pixel position of a point (its z is ignored: the projection is orthographic).
    #[inline]
    pub fn pixel(&self, p: Vec3) -> Vec2 {
        let half = Vec2::new(self.size.0 as f32, self.size.1 as f32) * 0.5;
        let d = (p.truncate() - self.centre_mm) * self.pixels_per_mm;
        Vec2::new(half.x + d.x, half.y - d.y)
    }

    /// The OBJ texture coordinate of a point: `u = x / width`, `v = 1 − y / height` (DESIGN §2).
    #[inline]
    pub fn uv(&self, p: Vec3) -> Vec2 {
        let px = self.pixel(p);
        Vec2::new(px.x / self.size.0 as f32, 1.0 - px.y / self.size.1 as f32)
    }
}

/// What the rasteriser saw at each pixel: the nearest surface's depth, chart coordinate and normal.
#[derive(Clone, Debug)]
pub struct Raster {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Depth (z, larger is nearer the camera) per pixel, `-inf` where the background shows.
    pub depth: Vec<f32>,
    /// Interpolated chart coordinate per pixel.
    pub chart: Vec<Vec2>,
    /// Interpolated (unnormalised) vertex normal per pixel.
    pub normal: Vec<Vec3>,
}

impl Raster {
    /// Whether pixel `(x, y)` shows the surface.
    pub fn covered(&self, x: u32, y: u32) -> bool {
        x < self.width
            && y < self.height
            && self.depth[(y * self.width + x) as usize] > f32::NEG_INFINITY
    }
}

/// Rasterises a mesh (positions in millimetres, the camera's frame) with per-vertex normals and chart
/// coordinates, keeping the nearest surface per pixel centre.
pub fn rasterize(
    camera: &FrontalCamera,
    positions: &[Vec3],
    normals: &[Vec3],
    chart: &[Vec2],
    triangles: &[[u32; 3]],
) -> Raster {
    let (width, height) = camera.size;
    let n = (width * height) as usize;
    let mut raster = Raster {
        width,
        height,
        depth: vec![f32::NEG_INFINITY; n],
        chart: vec![Vec2::ZERO; n],
        normal: vec![Vec3::ZERO; n],
    };
    let screen: Vec<Vec2> = positions.iter().map(|&p| camera.pixel(p)).collect();
    for &[a, b, c] in triangles {
        let (a, b, c) = (a as usize, b as usize, c as usize);
        let (pa, pb, pc) = (screen[a], screen[b], screen[c]);
        let area = (pb - pa).perp_dot(pc - pa);
        if area.abs() < 1e-12 || !area.is_finite() {
            continue;
        }
        let lo = pa.min(pb).min(pc);
        let hi = pa.max(pb).max(pc);
        // Pixel centres x + 0.5 inside [lo, hi].
        let x0 = (lo.x - 0.5).ceil().max(0.0) as i64;
        let y0 = (lo.y - 0.5).ceil().max(0.0) as i64;
        let x1 = ((hi.x - 0.5).floor() as i64).min(width as i64 - 1);
        let y1 = ((hi.y - 0.5).floor() as i64).min(height as i64 - 1);
        for y in y0..=y1 {
            for x in x0..=x1 {
                let p = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
                let wa = (pc - pb).perp_dot(p - pb) / area;
                let wb = (pa - pc).perp_dot(p - pc) / area;
                let wc = 1.0 - wa - wb;
                // Both windings are drawn: which side faces the camera is the z-buffer's business.
                if wa < 0.0 || wb < 0.0 || wc < 0.0 {
                    continue;
                }
                let z = wa * positions[a].z + wb * positions[b].z + wc * positions[c].z;
                let i = (y as u32 * width + x as u32) as usize;
                if z > raster.depth[i] {
                    raster.depth[i] = z;
                    raster.chart[i] = chart[a] * wa + chart[b] * wb + chart[c] * wc;
                    raster.normal[i] = normals[a] * wa + normals[b] * wb + normals[c] * wc;
                }
            }
        }
    }
    raster
}

/// Shades a raster: `albedo(chart)` (sRGB in [0, 1]) lit by a soft key light from the camera's upper
/// left and a weaker fill from the right, in linear light; the background is `BACKGROUND`.
pub fn shade(raster: &Raster, albedo: &(impl Fn(Vec2) -> Vec3 + Sync)) -> RgbImage {
    let key = Vec3::new(-0.35, 0.45, 1.0).normalize();
    let fill = Vec3::new(0.7, -0.1, 0.7).normalize();
    let width = raster.width as usize;
    let mut bytes = vec![0u8; width * raster.height as usize * 3];
    bytes
        .par_chunks_mut(width * 3)
        .enumerate()
        .for_each(|(y, row)| {
            for x in 0..width {
                let i = y * width + x;
                let rgb = if raster.depth[i] == f32::NEG_INFINITY {
                    BACKGROUND
                } else {
                    let n = raster.normal[i].normalize_or(Vec3::Z);
                    // Wrapped Lambert: light reaches a little past the terminator, as on skin.
                    let wrap = |l: Vec3| ((n.dot(l) + 0.3) / 1.3).clamp(0.0, 1.0);
                    let light = 0.18 + 0.72 * wrap(key) + 0.22 * wrap(fill);
                    let linear = srgb_to_linear(albedo(raster.chart[i])) * light;
                    linear_to_srgb8(linear)
                };
                row[x * 3..x * 3 + 3].copy_from_slice(&rgb);
            }
        });
    RgbImage::from_raw(raster.width, raster.height, bytes)
        .unwrap_or_else(|| RgbImage::from_pixel(raster.width, raster.height, Rgb(BACKGROUND)))
}

fn srgb_to_linear(c: Vec3) -> Vec3 {
    c.clamp(Vec3::ZERO, Vec3::ONE).powf(2.2)
}

fn linear_to_srgb8(c: Vec3) -> [u8; 3] {
    let s = c.clamp(Vec3::ZERO, Vec3::ONE).powf(1.0 / 2.2) * 255.0;
    let mut rgb = [s.x.round() as u8, s.y.round() as u8, s.z.round() as u8];
    // Keep every lit pixel distinguishable from the background, however dark its albedo.
    if rgb == BACKGROUND {
        rgb[0] += 1;
    }
    rgb
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A square in the z = 0 plane and a smaller one in front of it at z = 10.
    fn two_squares() -> (Vec<Vec3>, Vec<[u32; 3]>) {
        let mut positions = Vec::new();
        for (half, z) in [(40.0, 0.0), (10.0, 10.0)] {
            for (x, y) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                positions.push(Vec3::new(x * half, y * half, z));
            }
        }
        (positions, vec![[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7]])
    }

    #[test]
    fn the_nearer_surface_wins_and_the_margin_stays_background() {
        let (positions, triangles) = two_squares();
        let camera = FrontalCamera::framing(Vec3::splat(-40.0), Vec3::splat(40.0), (64, 48));
        let normals = vec![Vec3::Z; 8];
        let chart: Vec<Vec2> = (0..8).map(|i| Vec2::splat(i as f32)).collect();
        let raster = rasterize(&camera, &positions, &normals, &chart, &triangles);
        let centre = (24 * 64 + 32) as usize;
        assert_eq!(raster.depth[centre], 10.0);
        assert!(raster.chart[centre].x >= 4.0, "front square's chart");
        assert!(!raster.covered(0, 0) && !raster.covered(63, 24));
        assert!(raster.covered(32, 4));
        assert!(raster.covered(12, 24));
        let image = shade(&raster, &|_| Vec3::new(0.8, 0.6, 0.5));
        assert_eq!(image.get_pixel(0, 0).0, BACKGROUND);
        assert_ne!(image.get_pixel(32, 24).0, BACKGROUND);
    }

    #[test]
    fn uvs_follow_the_obj_convention() {
        let camera = FrontalCamera::framing(Vec3::splat(-50.0), Vec3::splat(50.0), (640, 480));
        let uv = camera.uv(Vec3::new(0.0, 0.0, 3.0));
        assert!((uv - Vec2::splat(0.5)).length() < 1e-6);
        // Up in space is up in v and up (smaller y) in the image.
        let up = Vec3::new(0.0, 20.0, 0.0);
        assert!(camera.uv(up).y > 0.5 && camera.pixel(up).y < 240.0);
        // The subject's left (+x) is on the image's right.
        assert!(camera.pixel(Vec3::new(20.0, 0.0, 0.0)).x > 320.0);
    }
}
