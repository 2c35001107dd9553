//! The paper's cylindrical view as data (§3.3, Figs. 4c/g and 6): the scan's triangles and the generic's
//! skin after the global stage, both projected by Eq. 17 in the aligned frame of §3.2, with the
//! landmarks, the key points of Eqs. 2–3, and what the local stage made of each generic vertex. No GPU
//! and no UI: the Cylindrical tab draws it.

use std::sync::Arc;

use glam::{Vec2, Vec3};

use crate::adapt::global::TransformF32;
use crate::adapt::keypoints::KeyPoints;
use crate::adapt::local::VertexMatch;
use crate::adapt::Adapted;
use crate::geom::TriMesh;

/// Both meshes in the (u, v) plane of Eq. 17: `u` the angle about the cylinder's axis (0 straight
/// ahead, positive toward the subject's left) times the generic's mean distance from the axis, `v` the
/// height; both in scan units, aligned frame.
pub struct CylinderChart {
    /// The scan, for its triangles, colours and texture coordinates.
    pub scan: Arc<TriMesh>,
    /// Each scan vertex's (u, v).
    pub scan_uv: Vec<Vec2>,
    /// Each scan vertex's shade: how squarely its surface faces out of the cylinder (0 edge-on, 1
    /// facing), which is what makes a ray graze.
    pub scan_shade: Vec<f32>,
    /// The scan triangles to draw, as index triples: those not straddling the seam behind the head,
    /// the layers nearest the axis first.
    pub scan_triangles: Vec<u32>,
    /// Each generic skin vertex's (u, v) after the global stage.
    pub generic_uv: Vec<Vec2>,
    /// The generic skin's edges, each once.
    pub generic_edges: Vec<[u32; 2]>,
    /// The scan's six landmarks and the generic's six after the global stage.
    pub landmarks: [[Vec2; 6]; 2],
    /// The key points of Eqs. 2–3 (right eye, left eye, centre, mouth) of the scan and of the generic
    /// after the global stage.
    pub key_points: [[Vec2; 4]; 2],
    /// What the local stage made of each generic vertex.
    pub matches: Vec<VertexMatch>,
}

impl CylinderChart {
    /// The chart of `adapted`'s global and local stages over `scan`.
    pub fn new(adapted: &Adapted, scan: Arc<TriMesh>) -> Self {
        let stages = &adapted.stages;
        let fit = &stages.global;
        let aligned_from_scan = fit.aligned_from_scan;
        let aligned_from_generic = fit.aligned_from_generic;
        let axis = fit.cylinder.axis_point;
        // `u` in radians times the generic's mean distance from the axis, so both axes are lengths.
        let global: Vec<Vec3> = stages
            .global_skin
            .iter()
            .map(|&p| aligned_from_scan.point(p))
            .collect();
        let radius = global
            .iter()
            .map(|p| Vec2::new(p.x - axis.x, p.z - axis.z).length())
            .sum::<f32>()
            / global.len().max(1) as f32;
        let chart_of = |p: Vec3| {
            let uv = fit.cylinder.project(p);
            Vec2::new(uv.x * radius, uv.y)
        };
        let project = |p_scan: Vec3| chart_of(aligned_from_scan.point(p_scan));
        let from_generic = |p: Vec3| chart_of(aligned_from_generic.point(p));
        let scan_uv: Vec<Vec2> = scan.positions.iter().map(|&p| project(p)).collect();
        let normals = scan.compute_vertex_normals();
        // Each scan vertex's distance from the axis, and its shade.
        let (scan_radius, scan_shade): (Vec<f32>, Vec<f32>) = scan
            .positions
            .iter()
            .zip(&normals)
            .map(|(&p, &n)| {
                let p = aligned_from_scan.point(p);
                let n = aligned_from_scan.vector(n).normalize_or_zero();
                let out = (p - axis) * Vec3::new(1.0, 0.0, 1.0);
                (out.length(), n.dot(out.normalize_or_zero()).max(0.0))
            })
            .unzip();
        // A triangle across u = ±π would span the whole chart. The rest are drawn inner layers first,
        // so where a ray crosses several (the nose over the lip, the chin over the neck) the chart
        // shows the outermost, the one the cylinder's rays meet first.
        let mut kept: Vec<(f32, [u32; 3])> = scan
            .triangles
            .iter()
            .filter(|t| {
                let u = t.map(|v| scan_uv[v as usize].x);
                let span = u[0].max(u[1]).max(u[2]) - u[0].min(u[1]).min(u[2]);
                span < std::f32::consts::PI * radius
            })
            .map(|&t| (t.iter().map(|&v| scan_radius[v as usize]).sum::<f32>(), t))
            .collect();
        kept.sort_by(|a, b| a.0.total_cmp(&b.0));
        let scan_triangles = kept.into_iter().flat_map(|(_, t)| t).collect();
        let generic_uv: Vec<Vec2> = global.iter().map(|&p| chart_of(p)).collect();
        let generic_edges = adapted
            .model
            .skin
            .edges()
            .into_iter()
            .map(|(a, b)| [a, b])
            .collect();
        // The generic's landmarks after the global stage: its own six through Eq. 11.
        let generic_landmarks = stages.source_points.map(from_generic);
        let keys = |k: KeyPoints| [k.right_eye, k.left_eye, k.centre, k.mouth];
        let scan_keys = keys(KeyPoints::from_landmarks(&stages.target_points)).map(&project);
        let generic_keys = keys(KeyPoints::from_landmarks(&stages.source_points)).map(from_generic);
        Self {
            landmarks: [stages.target_points.map(&project), generic_landmarks],
            key_points: [scan_keys, generic_keys],
            scan,
            scan_uv,
            scan_shade,
            scan_triangles,
            generic_uv,
            generic_edges,
            matches: stages.vertex_matches.clone(),
        }
    }

    /// The generic vertex nearest `uv` within `radius` (chart units), if any.
    pub fn vertex_near(&self, uv: Vec2, radius: f32) -> Option<usize> {
        self.generic_uv
            .iter()
            .enumerate()
            .map(|(i, p)| (i, p.distance_squared(uv)))
            .filter(|(_, d)| *d <= radius * radius)
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(i, _)| i)
    }

    /// The bounds of the generic's chart (where the view frames first).
    pub fn generic_bounds(&self) -> Option<(Vec2, Vec2)> {
        let mut lo = Vec2::splat(f32::INFINITY);
        let mut hi = Vec2::splat(f32::NEG_INFINITY);
        for p in self.generic_uv.iter().filter(|p| p.is_finite()) {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        (lo.x <= hi.x).then_some((lo, hi))
    }
}
