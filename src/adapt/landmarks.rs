//! Landmark location (§3.1, Eq. 1): from a click or a file to a point on a mesh surface.
//!
//! - Source (generic): the rig's definitions, or a click on the offscreen-rendered landmark image, which
//!   the caller turns into a ray with the render camera; the ray's first hit on the skin is the landmark.
//! - Target (scan): a pixel of the reflectance image → its texture coordinate → the scan triangle whose UV
//!   triangle contains it → barycentric → 3D (Eq. 1); or a 3D point from a file, snapped to the surface.

use glam::{Vec2, Vec3};

use crate::geom::bary::{barycentric2, interpolate2, interpolate3};
use crate::geom::bvh::MeshBvh;
use crate::geom::{SurfacePoint, TriMesh};
use crate::io::landmarks::LANDMARK_NAMES;
use crate::model::keypoints::iod_f64;

/// How far (× IOD) a `points3d` landmark may lie off the scan surface and still be snapped onto it.
pub const SNAP_TOLERANCE_IOD: f32 = 0.02;

/// Why a landmark could not be put on the mesh.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LocateError {
    /// The pixel's texture coordinate lies in no scan triangle.
    #[error("landmark {name} at pixel ({x:.1}, {y:.1}) is not on the scan (background or a hole in the scan); move it onto the face")]
    OffSurface {
        /// Landmark name.
        name: &'static str,
        /// Pixel x.
        x: f32,
        /// Pixel y.
        y: f32,
    },
    /// The pixel is outside the image.
    #[error("landmark {name} at pixel ({x:.1}, {y:.1}) is outside the {width}×{height} image")]
    OutsideImage {
        /// Landmark name.
        name: &'static str,
        /// Pixel x.
        x: f32,
        /// Pixel y.
        y: f32,
        /// Image width.
        width: u32,
        /// Image height.
        height: u32,
    },
    /// The scan has no texture coordinates to map pixels through.
    #[error("the scan has no texture coordinates, so pixel landmarks cannot be mapped onto it; give the landmarks as \"points3d\"")]
    NoUvs,
    /// A 3D landmark is too far from the surface.
    #[error("landmark {name} is {distance:.3} from the scan surface ({fraction:.3} × IOD, more than {SNAP_TOLERANCE_IOD}); it is not on this scan")]
    FarFromSurface {
        /// Landmark name.
        name: &'static str,
        /// Its distance, scan units.
        distance: f32,
        /// The same as a fraction of the IOD.
        fraction: f32,
    },
    /// A click ray misses the mesh.
    #[error("the click misses the model")]
    RayMissed,
    /// Every pixel landmark lies on surface facing away from the reflectance camera, which therefore
    /// cannot have seen it (see `facing_away`).
    #[error("all six landmarks lie on surface that faces away from the reflectance camera (the scan's +z): the image shows the back of the scan, or the scan's triangles are wound inside out; if the texture is an atlas rather than a camera image, turn the scan to face +z")]
    FacingAway,
}

/// How a landmark was put on a mesh: the route decides which checks apply (only a pixel mapped
/// through the UVs can fall on an overlapping chart or on surface the reflectance camera never saw).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Route {
    /// A pixel of the reflectance image through the scan's texture coordinates (Eq. 1).
    Uv,
    /// A click on a rendered image: the first hit of its ray.
    Ray,
    /// A 3D point (a file's `points3d`, a saved project) snapped onto the surface.
    Snap,
}

impl Route {
    /// `uv`, `ray` or `snap`, as a project file records it.
    pub fn name(self) -> &'static str {
        match self {
            Route::Uv => "uv",
            Route::Ray => "ray",
            Route::Snap => "snap",
        }
    }

    /// The route a project file names.
    pub fn from_name(name: &str) -> Option<Self> {
        [Route::Uv, Route::Ray, Route::Snap]
            .into_iter()
            .find(|r| r.name() == name)
    }
}

/// A landmark located on a mesh.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Located {
    /// Where on the surface.
    pub surface: SurfacePoint,
    /// Its 3D position (Eq. 1).
    pub position: Vec3,
    /// How many surface candidates the UV chart held for it (more than one: overlapping charts).
    pub candidates: usize,
    /// How it was found.
    pub route: Route,
}

impl Located {
    /// A point found by the route `route` at `surface` of `mesh` (one candidate).
    pub fn on(mesh: &TriMesh, surface: SurfacePoint, route: Route) -> Self {
        Self {
            surface,
            position: surface.position(&mesh.positions, &mesh.triangles),
            candidates: 1,
            route,
        }
    }
}

/// The rig's six landmarks on `skin`, in `LANDMARK_NAMES` order.
pub fn source_from_rig(
    skin: &TriMesh,
    landmarks: &std::collections::BTreeMap<String, SurfacePoint>,
) -> Option<[SurfacePoint; 6]> {
    let mut out = [SurfacePoint {
        triangle: 0,
        bary: [1.0, 0.0, 0.0],
    }; 6];
    for (slot, name) in out.iter_mut().zip(LANDMARK_NAMES) {
        let sp = *landmarks.get(name)?;
        if sp.triangle as usize >= skin.triangles.len() {
            return None;
        }
        *slot = sp;
    }
    Some(out)
}

/// A landmark clicked on a rendered image of `mesh` (whose BVH is `bvh`): the first hit of the click's
/// ray.
pub fn locate_by_ray(
    mesh: &TriMesh,
    bvh: &MeshBvh,
    origin: Vec3,
    dir: Vec3,
) -> Result<Located, LocateError> {
    let hit = bvh
        .ray_hit(origin, dir, f32::INFINITY)
        .ok_or(LocateError::RayMissed)?;
    let surface = SurfacePoint {
        triangle: hit.triangle,
        bary: hit.bary,
    };
    Ok(Located::on(mesh, surface, Route::Ray))
}

/// The six pixel landmarks on the scan through its texture coordinates (one pass over the triangles).
///
/// Where UV charts overlap (atlases, mirrored UVs) a texture coordinate has several surface points;
/// the reflectance camera looked at the face, so we take the candidate whose normal faces `toward_viewer`
/// most (the scan's +z, DESIGN §2) and report how many there were.
pub fn locate_pixels(
    scan: &TriMesh,
    pixels: &[Vec2; 6],
    image_size: (u32, u32),
    toward_viewer: Vec3,
) -> Result<[Located; 6], LocateError> {
    let queries: [(usize, Vec2); 6] = std::array::from_fn(|i| (i, pixels[i]));
    let located = locate_through_uvs(scan, &queries, image_size, toward_viewer)?;
    Ok(std::array::from_fn(|i| located[i]))
}

/// Landmark `index` clicked at `pixel` of the reflectance image (`image_size`), as `locate_pixels`
/// locates each of the six: the editor's click and the CLI's pixel file take this one route.
pub fn locate_pixel(
    scan: &TriMesh,
    index: usize,
    pixel: Vec2,
    image_size: (u32, u32),
    toward_viewer: Vec3,
) -> Result<Located, LocateError> {
    let located = locate_through_uvs(scan, &[(index, pixel)], image_size, toward_viewer)?;
    Ok(located[0])
}

/// Each `(landmark index, pixel)` of `queries` through the scan's UVs; errors name the landmark.
fn locate_through_uvs(
    scan: &TriMesh,
    queries: &[(usize, Vec2)],
    image_size: (u32, u32),
    toward_viewer: Vec3,
) -> Result<Vec<Located>, LocateError> {
    let uvs = scan.uvs.as_ref().ok_or(LocateError::NoUvs)?;
    let name = |i: usize| LANDMARK_NAMES.get(i).copied().unwrap_or("?");
    let (w, h) = (image_size.0 as f32, image_size.1 as f32);
    let mut targets = Vec::with_capacity(queries.len());
    for &(i, p) in queries {
        if !(p.x >= 0.0 && p.y >= 0.0 && p.x <= w && p.y <= h) {
            return Err(LocateError::OutsideImage {
                name: name(i),
                x: p.x,
                y: p.y,
                width: image_size.0,
                height: image_size.1,
            });
        }
        // DESIGN §2: u = x / width, v = 1 - y / height.
        targets.push(Vec2::new(p.x / w, 1.0 - p.y / h));
    }
    let mut best: Vec<Option<(f32, Located)>> = vec![None; queries.len()];
    let mut seen: Vec<Vec<Vec3>> = vec![Vec::new(); queries.len()];
    for (t, &[a, b, c]) in scan.triangles.iter().enumerate() {
        let (ua, ub, uc) = (uvs[a as usize], uvs[b as usize], uvs[c as usize]);
        let lo = ua.min(ub).min(uc);
        let hi = ua.max(ub).max(uc);
        for (i, q) in targets.iter().enumerate() {
            if q.x < lo.x || q.y < lo.y || q.x > hi.x || q.y > hi.y {
                continue;
            }
            let Some(bary) = barycentric2(*q, ua, ub, uc) else {
                continue;
            };
            const EPS: f32 = -1e-6;
            if bary.iter().any(|&b| b < EPS) {
                continue;
            }
            let bary = clamp_bary(bary);
            let [pa, pb, pc] = scan.corners(t);
            let position = interpolate3(bary, pa, pb, pc);
            // A point on an edge or vertex shared by several triangles is one candidate, not several.
            let tolerance = 1e-5 * (pb - pa).length().max((pc - pa).length());
            if seen[i].iter().all(|q| q.distance(position) > tolerance) {
                seen[i].push(position);
            }
            let facing = (pb - pa)
                .cross(pc - pa)
                .normalize_or_zero()
                .dot(toward_viewer);
            let located = Located {
                surface: SurfacePoint {
                    triangle: t as u32,
                    bary,
                },
                position,
                candidates: 0,
                route: Route::Uv,
            };
            if best[i].is_none_or(|(f, _)| facing > f) {
                best[i] = Some((facing, located));
            }
        }
    }
    let mut out = Vec::with_capacity(queries.len());
    for (k, &(i, pixel)) in queries.iter().enumerate() {
        let (_, mut located) = best[k].ok_or(LocateError::OffSurface {
            name: name(i),
            x: pixel.x,
            y: pixel.y,
        })?;
        located.candidates = seen[k].len();
        out.push(located);
    }
    Ok(out)
}

/// The checks every set of six target landmarks passes before the fit, whatever route located them:
/// pixels mapped through the UVs must not all lie on surface facing away from the reflectance camera
/// (`facing_away`), and each one that fell on overlapping charts gets a warning saying which was taken.
pub fn check_targets(
    scan: &TriMesh,
    located: &[Located; 6],
    toward_viewer: Vec3,
    warnings: &mut Vec<String>,
) -> Result<(), LocateError> {
    if located.iter().all(|l| l.route == Route::Uv) && facing_away(scan, located, toward_viewer) {
        return Err(LocateError::FacingAway);
    }
    for (name, l) in LANDMARK_NAMES.iter().zip(located) {
        if l.candidates > 1 {
            warnings.push(format!(
                "landmark {name}: the UV chart holds {} surface points for its pixel (overlapping charts); took the one facing the image's viewer (+z)",
                l.candidates
            ));
        }
    }
    Ok(())
}

/// Whether every located landmark lies on a triangle whose outward normal (counter-clockwise winding)
/// faces away from `toward_viewer`. A camera cannot see such points, so pixel landmarks that all land on
/// them come from an image of the scan's back (or a mesh wound inside out). One landmark on a steep
/// side (an outer eye corner of a turned head) is normal, hence all six.
pub fn facing_away(scan: &TriMesh, located: &[Located; 6], toward_viewer: Vec3) -> bool {
    located.iter().all(|l| {
        let [a, b, c] = scan.corners(l.surface.triangle as usize);
        (b - a).cross(c - a).dot(toward_viewer) < 0.0
    })
}

/// 3D landmarks from a file snapped onto the scan surface; refused when farther than
/// `SNAP_TOLERANCE_IOD` × IOD (the IOD of the given points).
pub fn snap_points(bvh: &MeshBvh, points: &[Vec3; 6]) -> Result<[Located; 6], LocateError> {
    // In f64: for points far out (1e20 and beyond) the f32 IOD and distances overflow to infinity, and
    // `inf > 0.02 × inf` would accept any point (found by fuzzing, fuzz/ pipeline target).
    let p64 = points.map(|p| p.as_dvec3());
    let iod = iod_f64(points).max(f64::MIN_POSITIVE);
    let mut out = Vec::with_capacity(6);
    for (i, p) in points.iter().enumerate() {
        let far = |distance: f64| LocateError::FarFromSurface {
            name: LANDMARK_NAMES[i],
            distance: distance as f32,
            fraction: (distance / iod) as f32,
        };
        let located = snap_point(bvh, *p).ok_or(far(f64::INFINITY))?;
        let distance = located.position.as_dvec3().distance(p64[i]);
        // A NaN distance or IOD is refused too.
        let within = distance.is_finite() && distance <= f64::from(SNAP_TOLERANCE_IOD) * iod;
        if !within {
            return Err(far(distance));
        }
        out.push(located);
    }
    Ok([out[0], out[1], out[2], out[3], out[4], out[5]])
}

/// The surface point of `bvh`'s mesh closest to `point` (a point facefit itself located before, as a
/// saved project holds them); `None` for an empty mesh or a point that is not finite.
pub fn snap_point(bvh: &MeshBvh, point: Vec3) -> Option<Located> {
    let hit = bvh.closest_point(point)?;
    Some(Located {
        surface: hit.surface_point(),
        position: hit.point,
        candidates: 1,
        route: Route::Snap,
    })
}

/// The texture coordinate at a surface point of a mesh with UVs (Eq. 20's interpolation).
pub fn uv_at(mesh: &TriMesh, sp: &SurfacePoint) -> Option<Vec2> {
    let uvs = mesh.uvs.as_ref()?;
    let [a, b, c] = *mesh.triangles.get(sp.triangle as usize)?;
    Some(interpolate2(
        sp.bary,
        uvs[a as usize],
        uvs[b as usize],
        uvs[c as usize],
    ))
}

/// Clamps tiny negative weights (points on an edge) to zero and renormalises.
fn clamp_bary(b: [f32; 3]) -> [f32; 3] {
    let c = b.map(|x| x.max(0.0));
    let s = c[0] + c[1] + c[2];
    if s > 0.0 {
        c.map(|x| x / s)
    } else {
        [1.0 / 3.0; 3]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A unit square in the x–y plane at z = 0 facing +z, UV = xy, and its mirror copy behind it at z = -1
    /// facing -z sharing the same UVs (an overlapping chart).
    fn two_layer_square() -> TriMesh {
        let mut m = TriMesh::new(
            vec![
                Vec3::new(0.0, 0.0, 0.0),
                Vec3::new(1.0, 0.0, 0.0),
                Vec3::new(1.0, 1.0, 0.0),
                Vec3::new(0.0, 1.0, 0.0),
                Vec3::new(0.0, 0.0, -1.0),
                Vec3::new(1.0, 0.0, -1.0),
                Vec3::new(1.0, 1.0, -1.0),
                Vec3::new(0.0, 1.0, -1.0),
            ],
            vec![[0, 1, 2], [0, 2, 3], [4, 6, 5], [4, 7, 6]],
        );
        let uv = |x: f32, y: f32| Vec2::new(x, y);
        m.uvs = Some(vec![
            uv(0., 0.),
            uv(1., 0.),
            uv(1., 1.),
            uv(0., 1.),
            uv(0., 0.),
            uv(1., 0.),
            uv(1., 1.),
            uv(0., 1.),
        ]);
        m
    }

    #[test]
    fn a_pixel_maps_through_uv_to_the_front_layer() {
        let m = two_layer_square();
        let px = [Vec2::new(25.0, 60.0); 6];
        let got = locate_pixels(&m, &px, (100, 100), Vec3::Z).unwrap();
        // Pixel (25, 60) of 100×100 is u = 0.25, v = 0.4.
        assert!(got[0].position.distance(Vec3::new(0.25, 0.4, 0.0)) < 1e-5);
        // On the diagonal both triangles of a layer hold the point: still one candidate per layer.
        let on_edge = locate_pixels(&m, &[Vec2::new(25.0, 75.0); 6], (100, 100), Vec3::Z).unwrap();
        assert_eq!(on_edge[0].candidates, 2);
        assert_eq!(got[0].candidates, 2);
    }

    #[test]
    fn pixels_off_the_chart_or_the_image_are_refused_by_name() {
        let mut m = two_layer_square();
        m.uvs = Some(m.uvs.unwrap().iter().map(|u| *u * 0.5).collect());
        let mut px = [Vec2::new(10.0, 90.0); 6];
        px[3] = Vec2::new(90.0, 10.0);
        let err = locate_pixels(&m, &px, (100, 100), Vec3::Z).unwrap_err();
        assert!(err.to_string().contains("left_eye_outer"), "{err}");
        px[3] = Vec2::new(-3.0, 10.0);
        assert!(matches!(
            locate_pixels(&m, &px, (100, 100), Vec3::Z),
            Err(LocateError::OutsideImage { .. })
        ));
    }
}
