//! The two-view reflectance atlas (`facefit synth --atlas two-view`), as stereo rigs deliver it: two
//! photos side by side in one image of the usual size, each half of the face one UV island.
//!
//! Layout (the image keeps `SynthOptions::image_size`, 640×480 by default):
//! - the left half of the image (columns `0..width/2`) is a camera on the subject's right, turned
//!   `TWO_VIEW_YAW_DEG` about the vertical axis, and its island is the subject's right half of the face
//!   (x < 0 in the person's frame);
//! - the right half (columns `width/2..width`) is the mirror camera on the subject's left, with the
//!   left half of the face (x ≥ 0).
//!
//! Each camera frames its own half-face, with a margin, in its half of the image, so background shows
//! between the two photos: a mesh interpolating one UV per vertex across the seam samples that gap and
//! shows a dark band, while the scan's per-corner UVs never cross it. A triangle belongs to the island
//! of its centroid; the vertices on the seam carry one UV per island (scan.obj `f v/vt` with two `vt`
//! for one `v`). Each photo also shows `SEAM_OVERLAP_MM` of the other half, so bilinear sampling at the
//! seam reads surface, not background.
//!
//! Shading is the frontal model's in the person's frame (the same key and fill on the same normals), so
//! a surface point has one colour in whichever photo it appears, the colour of the single atlas.

use glam::{Mat3, Vec2, Vec3};
use image::RgbImage;

use super::reflectance::{rasterize, shade, FrontalCamera, BACKGROUND};

/// How far each camera is turned from frontal about the vertical axis, degrees.
pub const TWO_VIEW_YAW_DEG: f32 = 30.0;

/// How far past the midline (millimetres, in x) each photo renders the other half of the face.
pub const SEAM_OVERLAP_MM: f32 = 3.0;

/// The two halves of the face, by the subject's side.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Island {
    /// The subject's right half (x < 0): the left half of the image.
    Right = 0,
    /// The subject's left half (x ≥ 0): the right half of the image.
    Left = 1,
}

impl Island {
    /// The island of a point (or a triangle's centroid) with this x in the person's frame.
    pub fn of_x(x_in_person: f32) -> Self {
        if x_in_person < 0.0 {
            Island::Right
        } else {
            Island::Left
        }
    }
}

/// One photo of the atlas: an orthographic camera turned about the vertical axis, drawn into a
/// rectangle of the atlas image.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AtlasView {
    /// Rotation from the person's frame into the camera's, which looks down its −Z.
    pub camera_from_person: Mat3,
    /// The camera's projection into its own rectangle (`size` is the rectangle's).
    pub camera: FrontalCamera,
    /// The rectangle's top-left pixel in the atlas.
    pub origin_px: Vec2,
    /// The whole atlas image's width and height in pixels.
    pub atlas_size: (u32, u32),
}

impl AtlasView {
    /// The atlas pixel of a point in the person's frame.
    pub fn pixel(&self, p_in_person: Vec3) -> Vec2 {
        self.origin_px + self.camera.pixel(self.camera_from_person * p_in_person)
    }

    /// The OBJ texture coordinate of a point in the person's frame: `u = x / width`,
    /// `v = 1 − y / height` of the atlas (DESIGN §2).
    pub fn uv(&self, p_in_person: Vec3) -> Vec2 {
        let px = self.pixel(p_in_person);
        let (w, h) = (self.atlas_size.0 as f32, self.atlas_size.1 as f32);
        Vec2::new(px.x / w, 1.0 - px.y / h)
    }

    /// The direction toward this camera, in the person's frame.
    pub fn toward_camera(&self) -> Vec3 {
        self.camera_from_person.transpose() * Vec3::Z
    }
}

/// The two views of the atlas, indexed by `Island as usize`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TwoView {
    /// `[subject's right camera (left of the image), subject's left camera (right of the image)]`.
    pub views: [AtlasView; 2],
}

impl TwoView {
    /// Frames each half of `triangles` (positions in the person's frame, millimetres) in its half of an
    /// atlas of `size`.
    pub fn framing(positions: &[Vec3], triangles: &[[u32; 3]], size: (u32, u32)) -> Self {
        let left_width = size.0 / 2;
        let rects = [(0u32, left_width), (left_width, size.0 - left_width)];
        let view = |island: Island| {
            let yaw = TWO_VIEW_YAW_DEG.to_radians();
            // A camera on the subject's right (−x) sees the face turned toward +x: rotate by +yaw.
            let camera_from_person = match island {
                Island::Right => Mat3::from_rotation_y(yaw),
                Island::Left => Mat3::from_rotation_y(-yaw),
            };
            let (x0, width) = rects[island as usize];
            let mut lo = Vec3::splat(f32::INFINITY);
            let mut hi = Vec3::splat(f32::NEG_INFINITY);
            for tri in triangles
                .iter()
                .filter(|t| in_photo(island, centroid_x(positions, t)))
            {
                for &v in tri {
                    let p = camera_from_person * positions[v as usize];
                    lo = lo.min(p);
                    hi = hi.max(p);
                }
            }
            if !lo.is_finite() || !hi.is_finite() {
                (lo, hi) = (Vec3::splat(-1.0), Vec3::ONE);
            }
            AtlasView {
                camera_from_person,
                camera: FrontalCamera::framing(lo, hi, (width.max(1), size.1)),
                origin_px: Vec2::new(x0 as f32, 0.0),
                atlas_size: size,
            }
        };
        Self {
            views: [view(Island::Right), view(Island::Left)],
        }
    }

    /// The view whose island holds this island.
    pub fn view(&self, island: Island) -> &AtlasView {
        &self.views[island as usize]
    }

    /// Renders both photos into one atlas: each camera's z-buffered raster of its half-face (plus the
    /// overlap), shaded with the frontal model on the person-frame `normals`, on `BACKGROUND`.
    pub fn render(
        &self,
        positions: &[Vec3],
        normals: &[Vec3],
        chart: &[Vec2],
        triangles: &[[u32; 3]],
        albedo: &(impl Fn(Vec2) -> Vec3 + Sync),
    ) -> RgbImage {
        let (width, height) = self.views[0].atlas_size;
        let mut atlas = RgbImage::from_pixel(width, height, image::Rgb(BACKGROUND));
        for island in [Island::Right, Island::Left] {
            let view = self.view(island);
            let turned: Vec<Vec3> = positions
                .iter()
                .map(|&p| view.camera_from_person * p)
                .collect();
            let mine: Vec<[u32; 3]> = triangles
                .iter()
                .filter(|t| in_photo(island, centroid_x(positions, t)))
                .copied()
                .collect();
            // The normals stay in the person's frame, where `shade`'s lights are the frontal ones.
            let raster = rasterize(&view.camera, &turned, normals, chart, &mine);
            let photo = shade(&raster, albedo);
            image::imageops::replace(
                &mut atlas,
                &photo,
                i64::from(view.origin_px.x as u32),
                i64::from(view.origin_px.y as u32),
            );
        }
        atlas
    }
}

/// The x of a triangle's centroid.
pub fn centroid_x(positions: &[Vec3], tri: &[u32; 3]) -> f32 {
    tri.iter().map(|&v| positions[v as usize].x).sum::<f32>() / 3.0
}

/// Whether a triangle with this centroid x is drawn in `island`'s photo: its own island and a strip
/// of `SEAM_OVERLAP_MM` beyond the midline.
fn in_photo(island: Island, centroid_x: f32) -> bool {
    match island {
        Island::Right => centroid_x < SEAM_OVERLAP_MM,
        Island::Left => centroid_x >= -SEAM_OVERLAP_MM,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_camera_sees_its_side_of_the_face_in_its_half_of_the_image() {
        // A strip from x = −50 to 50 mm at z = 0, with a bump toward the viewer at the midline.
        let positions = vec![
            Vec3::new(-50.0, -50.0, 0.0),
            Vec3::new(0.0, -50.0, 30.0),
            Vec3::new(0.0, 50.0, 30.0),
            Vec3::new(-50.0, 50.0, 0.0),
            Vec3::new(50.0, -50.0, 0.0),
            Vec3::new(50.0, 50.0, 0.0),
        ];
        let triangles = vec![[0, 1, 2], [0, 2, 3], [1, 4, 5], [1, 5, 2]];
        let two = TwoView::framing(&positions, &triangles, (640, 480));
        let right = two.view(Island::Right);
        let left = two.view(Island::Left);
        // The subject's right camera is on −x, the left one on +x.
        assert!(right.toward_camera().x < -0.4 && right.toward_camera().z > 0.8);
        assert!(left.toward_camera().x > 0.4);
        for p in [positions[0], positions[3]] {
            assert!(right.pixel(p).x < 320.0 && right.pixel(p).x >= 0.0);
        }
        for p in [positions[4], positions[5]] {
            assert!(left.pixel(p).x >= 320.0 && left.pixel(p).x < 640.0);
        }
        // The seam vertex appears in both photos, apart by the gap.
        let seam = positions[1];
        assert!(left.pixel(seam).x - right.pixel(seam).x > 30.0);
        assert!((right.uv(seam).x - right.pixel(seam).x / 640.0).abs() < 1e-6);
        let image = two.render(
            &positions,
            &[Vec3::Z; 6],
            &[Vec2::ZERO; 6],
            &triangles,
            &|_| Vec3::splat(0.8),
        );
        assert_eq!(image.dimensions(), (640, 480));
        assert_eq!(image.get_pixel(320, 240).0, BACKGROUND, "the gap");
        let r = right.pixel(Vec3::new(-25.0, 0.0, 15.0));
        assert_ne!(image.get_pixel(r.x as u32, r.y as u32).0, BACKGROUND);
    }
}
