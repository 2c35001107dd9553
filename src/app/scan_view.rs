//! What the scan's landmark pane shows: the reflectance image or the scan's own render, and where a
//! placed landmark appears on it. Free of the editor, so the Landmarks view draws from it.

use glam::{Vec2, Vec3};

use super::locate::PaneSource;
use super::session::{ScanOrigin, Session};
use super::state::{Pick, ScanPaneMode};
use super::viewport_state::Viewport3d;
use crate::geom::bary::interpolate2;
use crate::geom::bvh::MeshBvh;
use crate::geom::TriMesh;

/// The scan's BVH: the scan render's, else the one the 3D view keeps for the session's scan (built on
/// first use); `None` without a scan.
pub fn scan_bvh(session: &Session, view3d: &mut Viewport3d) -> Option<std::sync::Arc<MeshBvh>> {
    let meshes = session.meshes.as_ref()?;
    if let Some(render) = &session.scan_render {
        if std::sync::Arc::ptr_eq(render.mesh(), &meshes.scan) {
            return Some(render.bvh().clone());
        }
    }
    Some(view3d.scan_bvh_for(&meshes.scan))
}

/// What the scan pane shows: the render where the scan has no image, else the user's `choice`.
pub fn pane_mode(session: &Session, choice: ScanPaneMode) -> ScanPaneMode {
    match (&session.scan, &session.scan_render) {
        (None, Some(_)) => ScanPaneMode::Render,
        (Some(_), Some(_)) => choice,
        _ => ScanPaneMode::Image,
    }
}

/// The scan pane's image and locator for what it shows.
pub fn pane_source(session: &Session, choice: ScanPaneMode) -> Option<PaneSource> {
    match (pane_mode(session, choice), &session.scan_render) {
        (ScanPaneMode::Render, Some(render)) => {
            let name = session
                .scan
                .as_ref()
                .map(|s| s.name.clone())
                .or_else(|| scan_file_name(session))
                .unwrap_or_else(|| "scan".into());
            Some(render.pane(name))
        }
        _ => session.scan.clone(),
    }
}

/// Where the scan pane draws a placed landmark: the render projects its 3D point; the reflectance
/// image keeps the clicked pixel unless the point was placed elsewhere (on the render, in the 3D
/// view), when its texture coordinates say where. `None` when the render's view hides it.
pub fn marker_pixel(session: &Session, choice: ScanPaneMode, pick: &Pick) -> Option<Vec2> {
    let render = session.scan_render.as_ref();
    match (pane_mode(session, choice), render) {
        (ScanPaneMode::Render, Some(render)) => render.project(pick.point()),
        (ScanPaneMode::Image, Some(render)) => {
            let size = session.scan.as_ref().map(|s| s.image.size)?;
            let size = (size[0] as u32, size[1] as u32);
            match uv_pixel(render.mesh(), render.bvh(), pick.point(), size) {
                // Within a few pixels: the click itself, exact.
                Some(p) if p.distance(pick.pixel) > 3.0 => Some(p),
                _ => Some(pick.pixel),
            }
        }
        _ => Some(pick.pixel),
    }
}

/// The pixel of the `size` image a scan's texture coordinates put the scan point nearest `point` at.
fn uv_pixel(mesh: &TriMesh, bvh: &MeshBvh, point: Vec3, size: (u32, u32)) -> Option<Vec2> {
    let uvs = mesh.uvs.as_ref()?;
    let hit = bvh.closest_point(point)?;
    let [a, b, c] = *mesh.triangles.get(hit.triangle as usize)?;
    let uv = |v: u32| uvs.get(v as usize).copied();
    let uv = interpolate2(hit.bary, uv(a)?, uv(b)?, uv(c)?);
    Some(Vec2::new(
        uv.x * size.0 as f32,
        (1.0 - uv.y) * size.1 as f32,
    ))
}

/// The scan file's name, for the render pane's header of a scan without an image.
fn scan_file_name(session: &Session) -> Option<String> {
    match session.scan_origin.as_ref()? {
        ScanOrigin::File { path, .. } => path.file_name().map(|n| n.to_string_lossy().into_owned()),
        ScanOrigin::Sample { seed, .. } => Some(format!("sample (synthetic, seed {seed})")),
    }
}
