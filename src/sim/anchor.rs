//! Skull anchors of the tissue layer: for each skin vertex, the closest point of the skull, found
//! once at setup (the skull "is used only while constructing … the initialization of the animation
//! system, not during the runtime", paper §2).
//!
//! The search is exact over the triangles around the nearest skull vertex and its neighbours; on a
//! skull tessellated finer than the tissue is thick (every model facefit builds) that is the true
//! closest point. Setup cost is one pass over the skull's vertices per skin vertex, about 10⁷
//! distance evaluations for the generic, well under the time a model takes to load.

use glam::DVec3;

use crate::geom::TriMesh;

/// For each of `points`, the closest point on `skull` (which must have vertices and triangles).
pub fn closest_skull_points(points: &[DVec3], skull: &TriMesh) -> Vec<DVec3> {
    let skull_positions: Vec<DVec3> = skull.positions.iter().map(|p| p.as_dvec3()).collect();
    // Triangles around each skull vertex, so a vertex hit expands to the surface patch around it.
    let mut incident: Vec<Vec<u32>> = vec![Vec::new(); skull_positions.len()];
    for (t, tri) in skull.triangles.iter().enumerate() {
        for &v in tri {
            if let Some(list) = incident.get_mut(v as usize) {
                list.push(t as u32);
            }
        }
    }
    points
        .iter()
        .map(|&p| {
            let mut best_vertex = 0usize;
            let mut best_d2 = f64::INFINITY;
            for (k, q) in skull_positions.iter().enumerate() {
                let d2 = (*q - p).length_squared();
                if d2 < best_d2 {
                    best_d2 = d2;
                    best_vertex = k;
                }
            }
            let mut best = skull_positions.get(best_vertex).copied().unwrap_or(p);
            let mut best_d2 = (best - p).length_squared();
            // The nearest vertex's triangles and their corners' triangles (a two-ring patch).
            let mut patch: Vec<u32> = Vec::new();
            for &t in incident.get(best_vertex).map(Vec::as_slice).unwrap_or(&[]) {
                for &v in &skull.triangles[t as usize] {
                    patch.extend_from_slice(&incident[v as usize]);
                }
            }
            patch.sort_unstable();
            patch.dedup();
            for t in patch {
                let [a, b, c] = skull.triangles[t as usize];
                let q = closest_on_triangle(
                    p,
                    skull_positions[a as usize],
                    skull_positions[b as usize],
                    skull_positions[c as usize],
                );
                let d2 = (q - p).length_squared();
                if d2 < best_d2 {
                    best_d2 = d2;
                    best = q;
                }
            }
            best
        })
        .collect()
}

/// The closest point to `p` on triangle `abc` (Ericson, Real-Time Collision Detection §5.1.5).
fn closest_on_triangle(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> DVec3 {
    let ab = b - a;
    let ac = c - a;
    let ap = p - a;
    let d1 = ab.dot(ap);
    let d2 = ac.dot(ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = p - b;
    let d3 = ab.dot(bp);
    let d4 = ac.dot(bp);
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = p - c;
    let d5 = ab.dot(cp);
    let d6 = ac.dot(cp);
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = va + vb + vc;
    if denom.abs() < f64::MIN_POSITIVE {
        return a;
    }
    a + ab * (vb / denom) + ac * (vc / denom)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    #[test]
    fn finds_the_point_inside_a_triangle_not_just_the_nearest_vertex() {
        let skull = TriMesh::new(
            vec![
                Vec3::new(-10.0, -10.0, 0.0),
                Vec3::new(10.0, -10.0, 0.0),
                Vec3::new(0.0, 10.0, 0.0),
            ],
            vec![[0, 1, 2]],
        );
        let anchors = closest_skull_points(&[DVec3::new(0.5, 0.2, 4.0)], &skull);
        assert!((anchors[0] - DVec3::new(0.5, 0.2, 0.0)).length() < 1e-9);
    }
}
