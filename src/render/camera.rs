//! `Camera`: the one camera of facefit. The editor's viewport, the CLI's views and the landmark image
//! (paper §3.1, Fig. 4a) all use it, so a pixel clicked anywhere maps back to the same ray.
//!
//! Pure glam: no GPU, so every property is unit-tested without an adapter.
//!
//! An orbit camera: it looks at `target` from `distance` away, turned by `yaw` about the world Y axis
//! and tilted by `pitch`. At yaw = pitch = 0 it sits on +Z looking toward -Z, so it sees the face
//! (which looks toward +Z) from the front. Clip space is wgpu's: x, y in [-1, 1], depth in [0, 1].

use glam::camera::rh::proj::directx as proj;
use glam::{Mat4, Quat, Vec2, Vec3, Vec4Swizzles as _};

/// How the camera projects.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Projection {
    /// A pinhole camera with the field of view `Camera::fov_rad`.
    Perspective,
    /// Parallel rays. The visible half-extent of the shorter image side is `distance * tan(fov / 2)`,
    /// so zooming (changing `distance`) works the same way in both projections.
    Orthographic,
}

/// The named views of the CLI and the editor's view buttons.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ViewPreset {
    /// From +Z, facing the face.
    Front,
    /// From the front, turned 35° toward the subject's left (+X) and 10° from above.
    ThreeQuarter,
    /// From +X: the subject's left profile.
    Side,
    /// From +Y, looking down; the face points down the image.
    Top,
}

/// The default field of view (of the shorter image side): a mild portrait lens that keeps a face's
/// proportions, about an 85 mm lens on a full-frame camera held in portrait.
pub const DEFAULT_FOV_RAD: f32 = 0.5;

/// Extra room around a framed bounding box, as a factor of its half-extent.
pub const FRAME_MARGIN: f32 = 1.08;

/// An orbit camera; see the module docs for the angles' meaning.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// The point the camera orbits and looks at, in world coordinates.
    pub target: Vec3,
    /// Rotation about the world Y axis, radians; positive turns the camera toward +X.
    pub yaw_rad: f32,
    /// Elevation above the target's horizontal plane, radians, in [-π/2, π/2].
    pub pitch_rad: f32,
    /// Distance from the target to the eye, world units (> 0).
    pub distance: f32,
    /// Field of view of the shorter image side, radians (also sets the orthographic extent).
    pub fov_rad: f32,
    /// Perspective or orthographic.
    pub projection: Projection,
    /// Radius of the content around `target` (world units); sets the near and far planes so that
    /// nothing within it is clipped while depth precision stays good.
    pub scene_radius: f32,
}

impl Default for Camera {
    fn default() -> Self {
        Self {
            target: Vec3::ZERO,
            yaw_rad: 0.0,
            pitch_rad: 0.0,
            distance: 1.0,
            fov_rad: DEFAULT_FOV_RAD,
            projection: Projection::Perspective,
            scene_radius: 1.0,
        }
    }
}

impl Camera {
    /// A camera looking from `preset`'s direction, framing the box `bounds = (min, max)`.
    pub fn preset(preset: ViewPreset, bounds: (Vec3, Vec3), projection: Projection) -> Self {
        let mut camera = Self {
            projection,
            ..Self::default()
        };
        camera.set_view(preset);
        camera.frame(bounds);
        camera
    }

    /// Perspective front view framing `bounds`.
    pub fn front(bounds: (Vec3, Vec3)) -> Self {
        Self::preset(ViewPreset::Front, bounds, Projection::Perspective)
    }

    /// Perspective three-quarter view framing `bounds`.
    pub fn three_quarter(bounds: (Vec3, Vec3)) -> Self {
        Self::preset(ViewPreset::ThreeQuarter, bounds, Projection::Perspective)
    }

    /// Perspective side (left profile) view framing `bounds`.
    pub fn side(bounds: (Vec3, Vec3)) -> Self {
        Self::preset(ViewPreset::Side, bounds, Projection::Perspective)
    }

    /// Perspective top view framing `bounds`.
    pub fn top(bounds: (Vec3, Vec3)) -> Self {
        Self::preset(ViewPreset::Top, bounds, Projection::Perspective)
    }

    /// Turns the camera to `preset`'s direction, keeping target and distance.
    pub fn set_view(&mut self, preset: ViewPreset) {
        let (yaw_deg, pitch_deg): (f32, f32) = match preset {
            ViewPreset::Front => (0.0, 0.0),
            ViewPreset::ThreeQuarter => (35.0, 10.0),
            ViewPreset::Side => (90.0, 0.0),
            ViewPreset::Top => (0.0, 90.0),
        };
        self.yaw_rad = yaw_deg.to_radians();
        self.pitch_rad = pitch_deg.to_radians();
    }

    /// Keeps the orientation and moves the camera so the box `bounds = (min, max)` fills the view
    /// (its shorter side) with a small margin, its centre in the image centre: the box's corners,
    /// seen along the current direction, fit the field of view. Empty or non-finite boxes leave the
    /// camera unchanged.
    pub fn frame(&mut self, bounds: (Vec3, Vec3)) {
        let (lo, hi) = bounds;
        if !lo.is_finite() || !hi.is_finite() || lo.cmpgt(hi).any() {
            return;
        }
        let centre = (lo + hi) * 0.5;
        let radius = ((hi - lo) * 0.5).length().max(1e-6);
        let view_rotation_inv = self.world_rotation_from_view().inverse();
        let tan_half = (self.fov_rad * 0.5).tan();
        let mut half = Vec2::ZERO;
        // Perspective: the distance at which every corner is inside the (square) field of view;
        // a corner nearer the eye by z (view space, +z toward the eye) needs d ≥ |x| / tan + z.
        let mut perspective_distance: f32 = 0.0;
        for i in 0..8 {
            let corner = Vec3::new(
                if i & 1 == 0 { lo.x } else { hi.x },
                if i & 2 == 0 { lo.y } else { hi.y },
                if i & 4 == 0 { lo.z } else { hi.z },
            );
            let v = view_rotation_inv * (corner - centre);
            let extent = v.x.abs().max(v.y.abs()) * FRAME_MARGIN;
            half = half.max(Vec2::new(v.x.abs(), v.y.abs()));
            perspective_distance = perspective_distance.max(extent / tan_half + v.z);
        }
        let half_extent = half.x.max(half.y).max(1e-6) * FRAME_MARGIN;
        // The box's centre stays in the image centre: what is inside the box is unknown.
        self.target = centre;
        self.scene_radius = radius;
        self.distance = match self.projection {
            Projection::Orthographic => half_extent / tan_half,
            Projection::Perspective => perspective_distance.max(radius * 1e-3),
        };
    }

    /// Keeps the orientation and moves the camera so that all `points` are in view, as large as a
    /// small margin allows, and centred: the tightest symmetric fit of the field of view (shorter
    /// image side). Framing a mesh's vertices centres what is drawn, where framing its bounding box
    /// centres the box. Non-finite points are ignored; with none left the camera is unchanged.
    pub fn frame_points(&mut self, points: &[Vec3]) {
        let finite = || points.iter().copied().filter(|p| p.is_finite());
        let Some((lo, hi)) = finite()
            .map(|p| (p, p))
            .reduce(|(a, b), (p, q)| (a.min(p), b.max(q)))
        else {
            return;
        };
        let rotation = self.world_rotation_from_view();
        let view_from_world_rotation = rotation.inverse();
        // View-space coordinates relative to the box centre (x right, y up, z toward the eye).
        let reference = (lo + hi) * 0.5;
        let tan_half = (self.fov_rad * 0.5).tan() / FRAME_MARGIN;
        let in_view: Vec<Vec3> = finite()
            .map(|p| view_from_world_rotation * (p - reference))
            .collect();
        let mut view_lo = Vec3::splat(f32::MAX);
        let mut view_hi = Vec3::splat(f32::MIN);
        // For the perspective fit: max of z ± x / tan and z ± y / tan over the points.
        let mut plus = Vec2::splat(f32::MIN);
        let mut minus = Vec2::splat(f32::MIN);
        for &v in &in_view {
            view_lo = view_lo.min(v);
            view_hi = view_hi.max(v);
            plus = plus.max(Vec2::new(v.z + v.x / tan_half, v.z + v.y / tan_half));
            minus = minus.max(Vec2::new(v.z - v.x / tan_half, v.z - v.y / tan_half));
        }
        let depth_centre = 0.5 * (view_lo.z + view_hi.z);
        let radius = ((hi - lo) * 0.5).length().max(1e-6);
        let eye_in_view = match self.projection {
            Projection::Orthographic => {
                let half = 0.5 * (view_hi - view_lo);
                let half_extent = half.x.max(half.y).max(radius * 1e-3);
                let centre = 0.5 * (view_lo + view_hi);
                Vec3::new(centre.x, centre.y, depth_centre + half_extent / tan_half)
            }
            Projection::Perspective => {
                // A point (x, z) is inside the frustum of an eye at (ex, ez) when
                // ez ≥ z + |x − ex| / tan; per axis the lowest such eye balances both sides:
                // ex = (max(z + x/tan) − max(z − x/tan)) · tan / 2, ez = their mean.
                let eye_z = (0.5 * (plus + minus))
                    .max_element()
                    .max(view_hi.z + radius * 1e-3);
                // The eye is as far as the tighter axis needs; the other axis is re-balanced at
                // that distance so the content stays centred in both directions.
                let balanced = |axis: usize| {
                    let extremes = |e: f32| {
                        in_view.iter().fold((f32::MIN, f32::MIN), |(r, l), v| {
                            let depth = (eye_z - v.z).max(1e-9);
                            (r.max((v[axis] - e) / depth), l.max((e - v[axis]) / depth))
                        })
                    };
                    let (mut lo, mut hi) = (view_lo[axis], view_hi[axis]);
                    for _ in 0..40 {
                        let mid = 0.5 * (lo + hi);
                        let (right, left) = extremes(mid);
                        if right > left {
                            lo = mid;
                        } else {
                            hi = mid;
                        }
                    }
                    0.5 * (lo + hi)
                };
                Vec3::new(balanced(0), balanced(1), eye_z)
            }
        };
        self.distance = (eye_in_view.z - depth_centre).max(radius * 1e-3);
        self.target = reference + rotation * Vec3::new(eye_in_view.x, eye_in_view.y, depth_centre);
        self.scene_radius = radius;
    }

    /// Rotation taking view-space directions (camera looks down -Z, Y up) to world space.
    fn world_rotation_from_view(&self) -> Quat {
        // Yaw about world Y, then pitch about the camera's own X: negative pitch angle about X
        // lifts the eye (which sits on the view's +Z) upward.
        Quat::from_rotation_y(self.yaw_rad) * Quat::from_rotation_x(-self.pitch_rad)
    }

    /// The eye position in world coordinates.
    pub fn eye(&self) -> Vec3 {
        self.target + self.world_rotation_from_view() * Vec3::new(0.0, 0.0, self.distance)
    }

    /// The unit direction the camera looks along, in world coordinates.
    pub fn forward(&self) -> Vec3 {
        self.world_rotation_from_view() * Vec3::NEG_Z
    }

    /// The unit direction of the image's "up", in world coordinates.
    pub fn up(&self) -> Vec3 {
        self.world_rotation_from_view() * Vec3::Y
    }

    /// The unit direction of the image's "right", in world coordinates.
    pub fn right(&self) -> Vec3 {
        self.world_rotation_from_view() * Vec3::X
    }

    /// The camera's pose: view space (looking down -Z) to world.
    pub fn world_from_view(&self) -> Mat4 {
        Mat4::from_rotation_translation(self.world_rotation_from_view(), self.eye())
    }

    /// World to view space (the camera looks down -Z, Y up).
    pub fn view_from_world(&self) -> Mat4 {
        self.world_from_view().inverse()
    }

    /// Near and far plane distances from the eye, along the view direction.
    pub fn near_far(&self) -> (f32, f32) {
        let r = self.scene_radius.max(1e-6);
        let far = self.distance + 2.0 * r;
        let near = match self.projection {
            // A parallel projection has no eye singularity: the near plane may lie behind the eye,
            // so zooming in never clips the content.
            Projection::Orthographic => self.distance - 2.0 * r,
            Projection::Perspective => (self.distance - 2.0 * r).max(far * 1e-4),
        };
        (near, far)
    }

    /// Half-extents (x, y) of the view volume at unit distance (perspective) or absolute
    /// (orthographic), for an image of `viewport = (width, height)` pixels.
    fn half_extents(&self, viewport: (u32, u32)) -> Vec2 {
        let w = viewport.0.max(1) as f32;
        let h = viewport.1.max(1) as f32;
        let mut half_short = (self.fov_rad * 0.5).tan();
        if self.projection == Projection::Orthographic {
            half_short *= self.distance;
        }
        // The field of view belongs to the shorter side, so a framed box fits at any aspect ratio.
        if w >= h {
            Vec2::new(half_short * w / h, half_short)
        } else {
            Vec2::new(half_short, half_short * h / w)
        }
    }

    /// View space to wgpu clip space for an image of `viewport = (width, height)` pixels.
    pub fn clip_from_view(&self, viewport: (u32, u32)) -> Mat4 {
        let half = self.half_extents(viewport);
        let (near, far) = self.near_far();
        match self.projection {
            Projection::Perspective => {
                // wgpu's clip space is Direct3D's: y up, depth in [0, 1].
                proj::perspective(2.0 * half.y.atan(), half.x / half.y, near, far)
            }
            Projection::Orthographic => {
                proj::orthographic(-half.x, half.x, -half.y, half.y, near, far)
            }
        }
    }

    /// World to wgpu clip space for an image of `viewport = (width, height)` pixels.
    pub fn clip_from_world(&self, viewport: (u32, u32)) -> Mat4 {
        self.clip_from_view(viewport) * self.view_from_world()
    }

    /// The ray through pixel position `px` (origin top-left, y down, pixel centres at +0.5) of an
    /// image of `viewport = (width, height)`: `(origin, unit direction)` in world coordinates. The origin
    /// lies on the near plane, so everything the pixel shows is at positive ray parameters.
    pub fn ray_through_pixel(&self, px: Vec2, viewport: (u32, u32)) -> (Vec3, Vec3) {
        let w = viewport.0.max(1) as f32;
        let h = viewport.1.max(1) as f32;
        let ndc = Vec2::new(2.0 * px.x / w - 1.0, 1.0 - 2.0 * px.y / h);
        let half = self.half_extents(viewport);
        let (near, _) = self.near_far();
        let (origin_in_view, dir_in_view) = match self.projection {
            Projection::Perspective => {
                let dir = Vec3::new(ndc.x * half.x, ndc.y * half.y, -1.0);
                (dir * near, dir.normalize())
            }
            Projection::Orthographic => (
                Vec3::new(ndc.x * half.x, ndc.y * half.y, -near),
                Vec3::NEG_Z,
            ),
        };
        let world_from_view = self.world_from_view();
        (
            world_from_view.transform_point3(origin_in_view),
            world_from_view.transform_vector3(dir_in_view).normalize(),
        )
    }

    /// Where `point_in_world` appears in an image of `viewport = (width, height)`, in pixels (origin
    /// top-left, y down, centres at +0.5). `None` when the point is outside the near–far range (for
    /// a perspective camera that includes points behind the eye). The pixel may lie outside the image.
    pub fn project(&self, point_in_world: Vec3, viewport: (u32, u32)) -> Option<Vec2> {
        let clip = self.clip_from_world(viewport) * point_in_world.extend(1.0);
        if clip.w <= 0.0 || !clip.is_finite() {
            return None;
        }
        let ndc = clip.xyz() / clip.w;
        if !(0.0..=1.0).contains(&ndc.z) {
            return None;
        }
        let w = viewport.0.max(1) as f32;
        let h = viewport.1.max(1) as f32;
        Some(Vec2::new((ndc.x + 1.0) * 0.5 * w, (1.0 - ndc.y) * 0.5 * h))
    }

    /// Orbits by `delta_yaw_rad` and `delta_pitch_rad` about the target; pitch stays within ±90°.
    pub fn orbit(&mut self, delta_yaw_rad: f32, delta_pitch_rad: f32) {
        self.yaw_rad = (self.yaw_rad + delta_yaw_rad).rem_euclid(std::f32::consts::TAU);
        self.pitch_rad = (self.pitch_rad + delta_pitch_rad)
            .clamp(-std::f32::consts::FRAC_PI_2, std::f32::consts::FRAC_PI_2);
    }

    /// Moves target and eye together so the content under the cursor follows a drag of
    /// `delta_px` pixels (x right, y down) in an image of `viewport = (width, height)`.
    pub fn pan_pixels(&mut self, delta_px: Vec2, viewport: (u32, u32)) {
        let h = viewport.1.max(1) as f32;
        let w = viewport.0.max(1) as f32;
        let half = self.half_extents(viewport);
        // World units per pixel at the target's depth.
        let scale = match self.projection {
            Projection::Perspective => self.distance,
            Projection::Orthographic => 1.0,
        };
        let world_per_px = Vec2::new(2.0 * half.x * scale / w, 2.0 * half.y * scale / h);
        self.target +=
            -self.right() * delta_px.x * world_per_px.x + self.up() * delta_px.y * world_per_px.y;
    }

    /// Zooms by `factor` (< 1 moves closer) keeping the point under pixel `px` fixed in the image,
    /// as Blender's "zoom to mouse position" does.
    pub fn zoom_to_pixel(&mut self, factor: f32, px: Vec2, viewport: (u32, u32)) {
        if !(factor.is_finite() && factor > 0.0) {
            return;
        }
        let w = viewport.0.max(1) as f32;
        let h = viewport.1.max(1) as f32;
        let centre = Vec2::new(w * 0.5, h * 0.5);
        // In both projections the image scale at the target's depth is proportional to distance,
        // so moving the target a (1 - factor) share toward the cursor keeps that point still.
        let offset_px = px - centre;
        self.pan_pixels(-offset_px * (1.0 - factor), viewport);
        self.distance = (self.distance * factor).max(self.scene_radius * 1e-4);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const VIEW: (u32, u32) = (640, 480);

    fn face_box() -> (Vec3, Vec3) {
        (Vec3::new(-70.0, -110.0, -40.0), Vec3::new(70.0, 60.0, 60.0))
    }

    fn all_cameras() -> Vec<Camera> {
        let mut out = Vec::new();
        for preset in [
            ViewPreset::Front,
            ViewPreset::ThreeQuarter,
            ViewPreset::Side,
            ViewPreset::Top,
        ] {
            for projection in [Projection::Perspective, Projection::Orthographic] {
                out.push(Camera::preset(preset, face_box(), projection));
            }
        }
        out
    }

    #[test]
    fn front_camera_sits_on_plus_z_and_sees_x_to_the_right() {
        let camera = Camera::front(face_box());
        assert!(camera.eye().z > 60.0);
        assert!(camera.forward().abs_diff_eq(Vec3::NEG_Z, 1e-6));
        let centre = camera.project(camera.target, VIEW).unwrap();
        let plus_x = camera.project(camera.target + Vec3::X, VIEW).unwrap();
        let plus_y = camera.project(camera.target + Vec3::Y, VIEW).unwrap();
        assert!(centre.abs_diff_eq(Vec2::new(320.0, 240.0), 1e-3));
        assert!(plus_x.x > centre.x, "world +X is image right");
        assert!(plus_y.y < centre.y, "world +Y is image up");
    }

    #[test]
    fn side_and_top_views_look_along_the_expected_axes() {
        let side = Camera::side(face_box());
        assert!(side.forward().abs_diff_eq(Vec3::NEG_X, 1e-6));
        let top = Camera::top(face_box());
        assert!(top.forward().abs_diff_eq(Vec3::NEG_Y, 1e-6));
        // The face (toward +Z) points down the image in the top view.
        let t = top.project(top.target, VIEW).unwrap();
        let front = top.project(top.target + Vec3::Z * 10.0, VIEW).unwrap();
        assert!(front.y > t.y);
    }

    #[test]
    fn framed_box_is_inside_the_image_and_fills_it() {
        for camera in all_cameras() {
            let (lo, hi) = face_box();
            let mut min = Vec2::splat(f32::MAX);
            let mut max = Vec2::splat(f32::MIN);
            for i in 0..8 {
                let corner = Vec3::new(
                    if i & 1 == 0 { lo.x } else { hi.x },
                    if i & 2 == 0 { lo.y } else { hi.y },
                    if i & 4 == 0 { lo.z } else { hi.z },
                );
                let px = camera.project(corner, VIEW).expect("corner in depth range");
                min = min.min(px);
                max = max.max(px);
            }
            assert!(min.x >= 0.0 && min.y >= 0.0, "{camera:?}: {min}");
            assert!(max.x <= 640.0 && max.y <= 480.0, "{camera:?}: {max}");
            let fill = ((max.y - min.y) / 480.0).max((max.x - min.x) / 640.0);
            assert!(fill > 0.6, "{camera:?} fills only {fill}");
        }
    }

    #[test]
    fn framed_points_are_centred_and_fill_the_view() {
        // An off-centre cloud: a shell like a face scan, open at the back.
        let points: Vec<Vec3> = (0..400)
            .map(|i| {
                let a = i as f32 * 0.7;
                let b = (i % 20) as f32 / 20.0 - 0.5;
                Vec3::new(60.0 * a.sin(), 100.0 * b, 30.0 + 40.0 * a.cos().abs())
            })
            .collect();
        for preset in [
            ViewPreset::Front,
            ViewPreset::ThreeQuarter,
            ViewPreset::Side,
        ] {
            for projection in [Projection::Perspective, Projection::Orthographic] {
                let mut camera = Camera::preset(preset, (Vec3::ZERO, Vec3::ONE), projection);
                camera.frame_points(&points);
                let view = (400, 400);
                let px: Vec<Vec2> = points
                    .iter()
                    .map(|&p| camera.project(p, view).unwrap())
                    .collect();
                let lo = px.iter().copied().reduce(Vec2::min).unwrap();
                let hi = px.iter().copied().reduce(Vec2::max).unwrap();
                let centre = (lo + hi) * 0.5;
                assert!(
                    lo.min_element() >= 0.0 && hi.max_element() <= 400.0,
                    "{preset:?} {projection:?}"
                );
                assert!(
                    (centre - Vec2::splat(200.0)).abs().max_element() < 2.0,
                    "{preset:?} {projection:?}: centre {centre}"
                );
                let fill = (hi - lo).max_element() / 400.0;
                assert!(fill > 0.85, "{preset:?} {projection:?}: fill {fill}");
            }
        }
    }

    #[test]
    fn ray_through_a_projected_pixel_passes_through_the_point() {
        let points = [
            Vec3::new(10.0, -20.0, 30.0),
            Vec3::new(-60.0, 50.0, -30.0),
            Vec3::new(0.0, -100.0, 55.0),
        ];
        for camera in all_cameras() {
            for p in points {
                let px = camera.project(p, VIEW).unwrap();
                let (origin, dir) = camera.ray_through_pixel(px, VIEW);
                let t = (p - origin).dot(dir);
                assert!(t > 0.0, "point is in front of the ray origin");
                let miss = (origin + dir * t - p).length();
                assert!(miss < 1e-3, "{camera:?}: ray misses {p} by {miss}");
            }
        }
    }

    #[test]
    fn pixel_centre_convention_maps_image_corners_to_view_edges() {
        let camera = Camera::preset(ViewPreset::Front, face_box(), Projection::Orthographic);
        // Pixel (0, 0) as a position is the top-left corner of the image, i.e. NDC (-1, 1).
        let (origin, dir) = camera.ray_through_pixel(Vec2::ZERO, VIEW);
        let back = camera.project(origin + dir, VIEW).unwrap();
        assert!(back.abs_diff_eq(Vec2::ZERO, 1e-2));
        // The centre of pixel (0, 0) is half a pixel in.
        let (o, d) = camera.ray_through_pixel(Vec2::splat(0.5), VIEW);
        let px = camera.project(o + d * camera.distance, VIEW).unwrap();
        assert!(px.abs_diff_eq(Vec2::splat(0.5), 1e-2));
    }

    #[test]
    fn points_behind_a_perspective_camera_do_not_project() {
        let camera = Camera::front(face_box());
        assert!(camera
            .project(camera.eye() + Vec3::Z * 10.0, VIEW)
            .is_none());
    }

    #[test]
    fn zoom_to_pixel_keeps_the_point_under_the_cursor() {
        for projection in [Projection::Perspective, Projection::Orthographic] {
            let mut camera = Camera::preset(ViewPreset::Front, face_box(), projection);
            let cursor = Vec2::new(500.0, 100.0);
            // A point in the target's depth plane under the cursor.
            let (o, d) = camera.ray_through_pixel(cursor, VIEW);
            let t = (camera.target - o).dot(camera.forward()) / d.dot(camera.forward());
            let p = o + d * t;
            camera.zoom_to_pixel(0.5, cursor, VIEW);
            let after = camera.project(p, VIEW).unwrap();
            assert!(after.abs_diff_eq(cursor, 0.05), "{projection:?}: {after}");
        }
    }

    #[test]
    fn pan_moves_content_with_the_drag() {
        for projection in [Projection::Perspective, Projection::Orthographic] {
            let mut camera = Camera::preset(ViewPreset::ThreeQuarter, face_box(), projection);
            let p = camera.target;
            let before = camera.project(p, VIEW).unwrap();
            camera.pan_pixels(Vec2::new(30.0, -12.0), VIEW);
            let after = camera.project(p, VIEW).unwrap();
            assert!((after - before).abs_diff_eq(Vec2::new(30.0, -12.0), 1e-2));
        }
    }

    #[test]
    fn orbit_clamps_pitch_so_the_camera_never_flips() {
        let mut camera = Camera::front(face_box());
        camera.orbit(0.3, 10.0);
        assert!((camera.pitch_rad - std::f32::consts::FRAC_PI_2).abs() < 1e-6);
        assert!(camera.up().is_finite());
    }

    #[test]
    fn framing_rejects_an_inverted_box() {
        let mut camera = Camera::front(face_box());
        let before = camera;
        camera.frame((Vec3::ONE, Vec3::ZERO));
        assert_eq!(camera, before);
    }
}
