//! Building a `Skin` from a skin mesh and its skull: lumped masses, edge and cross springs, tissue
//! anchors and stiffness, the barrier's rest shapes, and the substep from the stability limit.

use glam::{DVec3, Vec3};

use super::params::{SimFrame, SkinParams, SLIVER_QUALITY};
use super::state::{Skin, Spring, StepTerms, TriangleRest};
use crate::geom::{SurfacePoint, TriMesh};
use crate::io::rig::tissue_anchor_problem;
use crate::sim::anchor::closest_skull_points;
use crate::sim::error::SimError;

impl Skin {
    /// Sets up the skin on `skin`'s rest shape, anchored to `skull`, in `frame`: vertex `i` to the
    /// skull point `anchors[i]` when given (an adapted model's rig), otherwise to its closest skull
    /// point. `reference` is the rest skin of the generic this one was adapted from (vertex for
    /// vertex, any frame and unit): the stiffness and the force density follow it (see
    /// `Reference`); without it the skin is its own reference.
    pub fn new(
        skin: &TriMesh,
        skull: &TriMesh,
        anchors: Option<&[SurfacePoint]>,
        reference: Option<&[Vec3]>,
        frame: SimFrame,
        params: SkinParams,
    ) -> Result<Self, SimError> {
        skin.validate()
            .map_err(|e| SimError::BadSkin(e.to_string()))?;
        if skull.positions.is_empty() || skull.triangles.is_empty() {
            return Err(SimError::EmptySkull);
        }
        if !(frame.length.is_finite() && frame.length > 0.0) {
            return Err(SimError::BadSkin(format!(
                "the model's scale (IOD) is {}, it must be positive",
                frame.length
            )));
        }
        let n = skin.positions.len();
        let rest: Vec<DVec3> = skin.positions.iter().map(|&p| frame.to_sim(p)).collect();
        let reference: Vec<DVec3> = match reference {
            Some(r) if r.len() == n && r.iter().all(|p| p.is_finite()) => {
                r.iter().map(|p| p.as_dvec3()).collect()
            }
            _ => rest.clone(),
        };

        // Lumped masses: a third of each adjacent triangle's area (the reference's: see
        // `reference_scale`).
        let mut area = vec![0.0f64; n];
        for &[a, b, c] in &skin.triangles {
            let (pa, pb, pc) = (
                reference[a as usize],
                reference[b as usize],
                reference[c as usize],
            );
            let third = (pb - pa).cross(pc - pa).length() / 6.0;
            for k in [a, b, c] {
                area[k as usize] += third;
            }
        }
        let used: Vec<f64> = area.iter().copied().filter(|a| *a > 0.0).collect();
        let mean_area = if used.is_empty() {
            1.0
        } else {
            used.iter().sum::<f64>() / used.len() as f64
        };
        // A vertex no triangle uses still gets a mass, so it is simply held by its tissue spring.
        let area_weight: Vec<f64> = area
            .iter()
            .map(|&a| if a > 0.0 { a / mean_area } else { 1.0 })
            .collect();
        let mass: Vec<f64> = area_weight
            .iter()
            .map(|w| w.max(params.min_mass_fraction) * params.vertex_mass)
            .collect();

        let edges: Vec<(u32, u32)> = skin.edges().into_iter().filter(|(a, b)| a != b).collect();
        let scale = reference_scale(&edges, &rest, &reference);
        let spring = |(i, j)| Spring::new(i, j, &rest, &reference, scale);
        let mut springs: Vec<Spring> = edges
            .iter()
            .copied()
            .map(spring)
            .filter(|s| s.rest > 1e-12 && s.inv_rest > 0.0)
            .collect();
        let edge_springs = springs.len();
        springs.extend(
            cross_springs(&skin.triangles)
                .into_iter()
                .map(spring)
                .filter(|s| s.rest > 1e-12 && s.inv_rest > 0.0),
        );

        let anchors = match anchors {
            Some(anchors) => {
                if let Some(problem) = tissue_anchor_problem(anchors, n, skull.triangles.len()) {
                    return Err(SimError::BadSkin(problem));
                }
                anchors
                    .iter()
                    .map(|a| frame.to_sim(a.position(&skull.positions, &skull.triangles)))
                    .collect()
            }
            None => {
                let skull_sim = TriMesh::new(
                    skull
                        .positions
                        .iter()
                        .map(|&p| frame.to_sim(p).as_vec3())
                        .collect(),
                    skull.triangles.clone(),
                );
                closest_skull_points(&rest, &skull_sim)
            }
        };
        let normals = {
            let mut m = TriMesh::new(
                rest.iter().map(|p| p.as_vec3()).collect(),
                skin.triangles.clone(),
            );
            m.normals = None;
            m.compute_vertex_normals()
        };
        let (t_min, t_max) = params.tissue_thickness_range;
        let mut tissue_normal_rest = Vec::with_capacity(n);
        let mut tissue_k = Vec::with_capacity(n);
        for k in 0..n {
            let offset = rest[k] - anchors[k];
            let thickness = offset.length();
            let skin_normal = normals[k].as_dvec3();
            // The anchor direction, unless the skull point is (nearly) the vertex itself or lies
            // outside the skin: then the skin's own inward normal says where the skull is.
            let dir = if thickness > 1e-6 && offset.dot(skin_normal) > 0.0 {
                offset / thickness
            } else if skin_normal.length_squared() > 0.5 {
                skin_normal
            } else {
                DVec3::Z
            };
            let h = thickness.clamp(t_min, t_max);
            tissue_normal_rest.push(dir);
            tissue_k.push((
                params.tissue_normal_stiffness * area_weight[k] / h,
                params.tissue_tangent_stiffness * area_weight[k] / h,
            ));
        }

        let triangle_rest = skin
            .triangles
            .iter()
            .map(|&[a, b, c]| {
                let (pa, pb, pc) = (rest[a as usize], rest[b as usize], rest[c as usize]);
                let n = (pb - pa).cross(pc - pa);
                let area = 0.5 * n.length();
                let mean_sq_edge = ((pb - pa).length_squared()
                    + (pc - pb).length_squared()
                    + (pa - pc).length_squared())
                    / 3.0;
                let equilateral = 3f64.sqrt() / 4.0 * mean_sq_edge;
                TriangleRest {
                    normal: n.normalize_or_zero(),
                    area,
                    unit: area.max(SLIVER_QUALITY * equilateral),
                }
            })
            .collect();
        let mut skin_state = Self {
            frame,
            params,
            triangles: skin.triangles.clone(),
            x: rest.clone(),
            v: vec![DVec3::ZERO; n],
            target: rest.clone(),
            tissue_normal: tissue_normal_rest.clone(),
            rest,
            mass,
            area_weight,
            springs,
            edge_springs,
            tissue_normal_rest,
            tissue_k,
            pulls: Vec::new(),
            triangle_rest,
            eye_contacts: Vec::new(),
            substep_s: 0.0,
            scratch_f: vec![DVec3::ZERO; n],
            scratch_terms: StepTerms {
                row: vec![0.0; n],
                ..StepTerms::default()
            },
            last_substeps: 0,
        };
        skin_state.substep_s = skin_state.stability_limit_s() * params.step_safety;
        Ok(skin_state)
    }
}

/// The reference's length unit in this skin's: `Σ l / Σ l_ref` over the mesh edges (1 when the
/// skin is its own reference). An adapted skin keeps its generic's stiffness and force density
/// vertex by vertex: each spring's strain is measured against the generic's rest length (times this
/// scale), not its own, and each vertex's lumped area is the generic's. Then a stretch of 20 % in
/// one region of the fit neither stiffens nor softens that region (springs with tension per unit
/// strain are a sheet whose modulus goes as 1 / edge length, so the same pull moved a stretched
/// region by the cube of its stretch), and the same contractions move the adapted face as they move
/// the generic, vertex for vertex, in proportion to its size.
fn reference_scale(edges: &[(u32, u32)], rest: &[DVec3], reference: &[DVec3]) -> f64 {
    let (mut own, mut theirs) = (0.0, 0.0);
    for &(i, j) in edges {
        let (i, j) = (i as usize, j as usize);
        own += rest[i].distance(rest[j]);
        theirs += reference[i].distance(reference[j]);
    }
    if own > 0.0 && theirs > 0.0 && (own / theirs).is_finite() {
        own / theirs
    } else {
        1.0
    }
}

/// For each interior edge, the two vertices opposite it (one per adjacent triangle).
fn cross_springs(triangles: &[[u32; 3]]) -> Vec<(u32, u32)> {
    let mut half: Vec<((u32, u32), u32)> = triangles
        .iter()
        .flat_map(|&[a, b, c]| [((a, b), c), ((b, c), a), ((c, a), b)])
        .map(|((p, q), o)| ((p.min(q), p.max(q)), o))
        .collect();
    half.sort_unstable();
    let mut out = Vec::new();
    for pair in half.windows(2) {
        let ((e0, o0), (e1, o1)) = (pair[0], pair[1]);
        if e0 == e1 && o0 != o1 {
            out.push((o0.min(o1), o0.max(o1)));
        }
    }
    out.sort_unstable();
    out.dedup();
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cross_springs_span_each_interior_edge() {
        let tris = vec![[0, 1, 2], [0, 2, 3]];
        assert_eq!(cross_springs(&tris), vec![(1, 3)]);
    }
}
