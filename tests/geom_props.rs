//! Property tests: the BVH and the 2D chart give what a brute-force scan of every triangle gives, on random
//! triangle soups and random (jittered, diagonal-flipped) grids, including queries exactly on edges and
//! vertices.

use facefit::geom::bary::{interpolate2, interpolate3};
use facefit::geom::bvh::MeshBvh;
use facefit::geom::chart2d::Chart2d;
use facefit::geom::quality::topology;
use glam::{DVec2, DVec3, EulerRot, Quat, Vec2, Vec3};
use proptest::prelude::*;

// ---------------------------------------------------------------------------------------------------------
// Brute force, written from the definitions in the API docs rather than from the implementation.

/// Triangles `MeshBvh` documents as skipped: repeated index, out of range, non-finite, or the near-zero
/// area test of `TriMesh::validate`.
fn bvh_usable(positions: &[Vec3], tri: [u32; 3]) -> Option<[DVec3; 3]> {
    let [i, j, k] = tri;
    if i == j || j == k || i == k {
        return None;
    }
    let get = |i: u32| positions.get(i as usize).copied();
    let (a, b, c) = (get(i)?, get(j)?, get(k)?);
    let (lo, hi) = positions
        .iter()
        .fold((positions[0], positions[0]), |(lo, hi), &p| {
            (lo.min(p), hi.max(p))
        });
    let eps = ((hi - lo).length() * 1e-7).powi(2);
    if (b - a).cross(c - a).length_squared() <= eps {
        return None;
    }
    Some([a.as_dvec3(), b.as_dvec3(), c.as_dvec3()])
}

/// Ray parameter of the hit with triangle `(a, b, c)` by solving `o + t d = a + u (b-a) + v (c-a)` with
/// Cramer's rule; with the barycentric weights.
fn brute_ray(o: DVec3, d: DVec3, [a, b, c]: [DVec3; 3], t_max: f64) -> Option<(f64, [f64; 3])> {
    let (e1, e2, r) = (b - a, c - a, o - a);
    let det = -d.dot(e1.cross(e2));
    if det == 0.0 {
        return None;
    }
    let u = -d.dot(r.cross(e2)) / det;
    let v = -d.dot(e1.cross(r)) / det;
    let t = r.dot(e1.cross(e2)) / det;
    let inside = u >= 0.0 && v >= 0.0 && u + v <= 1.0;
    (inside && (0.0..=t_max).contains(&t)).then_some((t, [1.0 - u - v, u, v]))
}

/// Distance from `p` to the triangle, by projecting into the plane or onto the nearest edge.
fn brute_distance(p: DVec3, [a, b, c]: [DVec3; 3]) -> f64 {
    let n = (b - a).cross(c - a);
    let inside = [(a, b), (b, c), (c, a)]
        .iter()
        .all(|&(s, e)| (e - s).cross(p - s).dot(n) >= 0.0);
    if inside {
        return (p - a).dot(n).abs() / n.length();
    }
    [(a, b), (b, c), (c, a)]
        .iter()
        .map(|&(s, e)| {
            let t = ((p - s).dot(e - s) / (e - s).length_squared()).clamp(0.0, 1.0);
            (p - (s + (e - s) * t)).length()
        })
        .fold(f64::INFINITY, f64::min)
}

/// How far `p` lies outside the triangle's edge lines (the largest signed distance outside any of its
/// three half-planes; ≤ 0 inside). This is the quantity `Chart2d`'s tolerance bounds.
fn outside_edges(p: DVec2, [a, b, c]: [DVec2; 3]) -> f64 {
    let orient = (b - a).perp_dot(c - a).signum();
    [(b, c), (c, a), (a, b)]
        .iter()
        .map(|&(s, e)| -orient * (e - s).perp_dot(p - s) / (e - s).length())
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Triangles `Chart2d` documents as skipped.
fn chart_usable(points: &[Vec2], tri: [u32; 3]) -> Option<[DVec2; 3]> {
    let [i, j, k] = tri;
    if i == j || j == k || i == k {
        return None;
    }
    let get = |i: u32| points.get(i as usize).map(|p| p.as_dvec2());
    let (a, b, c) = (get(i)?, get(j)?, get(k)?);
    let det = (b - a).perp_dot(c - a).abs();
    let longest2 = (b - a)
        .length_squared()
        .max((c - b).length_squared())
        .max((a - c).length_squared());
    (det > 1e-6 * longest2).then_some([a, b, c])
}

// ---------------------------------------------------------------------------------------------------------
// Random inputs.

fn coord() -> impl Strategy<Value = f32> {
    -10.0f32..10.0
}

fn vec3() -> impl Strategy<Value = Vec3> {
    (coord(), coord(), coord()).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

/// A random triangle soup: overlapping, intersecting, some degenerate (repeated indices).
fn soup() -> impl Strategy<Value = (Vec<Vec3>, Vec<[u32; 3]>)> {
    prop::collection::vec(vec3(), 3..40).prop_flat_map(|positions| {
        let n = positions.len() as u32;
        let tri = [0..n, 0..n, 0..n];
        (Just(positions), prop::collection::vec(tri, 1..80))
    })
}

/// A jittered `nx × ny` grid triangulation with random diagonals: a valid planar chart with shared edges.
fn grid_chart() -> impl Strategy<Value = (Vec<Vec2>, Vec<[u32; 3]>)> {
    (2usize..9, 2usize..9, 0.01f32..3.0).prop_flat_map(|(nx, ny, scale)| {
        let jitter = prop::collection::vec((-0.3f32..0.3, -0.3f32..0.3), nx * ny);
        let flips = prop::collection::vec(any::<bool>(), (nx - 1) * (ny - 1));
        (jitter, flips).prop_map(move |(jitter, flips)| {
            let points = (0..nx * ny)
                .map(|i| {
                    let (x, y) = ((i % nx) as f32, (i / nx) as f32);
                    Vec2::new(x + jitter[i].0, y + jitter[i].1) * scale
                })
                .collect();
            let mut triangles = Vec::new();
            for y in 0..ny - 1 {
                for x in 0..nx - 1 {
                    let i = (y * nx + x) as u32;
                    let (r, u, ru) = (i + 1, i + nx as u32, i + nx as u32 + 1);
                    if flips[y * (nx - 1) + x] {
                        triangles.push([i, r, ru]);
                        triangles.push([i, ru, u]);
                    } else {
                        triangles.push([i, r, u]);
                        triangles.push([r, ru, u]);
                    }
                }
            }
            (points, triangles)
        })
    })
}

/// A query point with a chance of lying exactly on a vertex or (up to f32 rounding) on an edge.
#[derive(Clone, Debug)]
enum ChartQuery {
    Free(f32, f32),
    Vertex(usize),
    Edge(usize, usize, f32),
}

fn chart_query() -> impl Strategy<Value = ChartQuery> {
    prop_oneof![
        (-1.0f32..30.0, -1.0f32..30.0).prop_map(|(x, y)| ChartQuery::Free(x, y)),
        any::<usize>().prop_map(ChartQuery::Vertex),
        (any::<usize>(), 0usize..3, 0.0f32..=1.0).prop_map(|(t, e, s)| ChartQuery::Edge(t, e, s)),
    ]
}

fn query_point(q: &ChartQuery, points: &[Vec2], triangles: &[[u32; 3]]) -> Vec2 {
    match *q {
        ChartQuery::Free(x, y) => {
            // Scale free points to the chart's extent so that most land inside.
            let hi = points.iter().fold(Vec2::ZERO, |m, p| m.max(*p));
            Vec2::new(x, y) * hi / 28.0
        }
        ChartQuery::Vertex(i) => points[i % points.len()],
        ChartQuery::Edge(t, e, s) => {
            let tri = triangles[t % triangles.len()];
            let (a, b) = (points[tri[e] as usize], points[tri[(e + 1) % 3] as usize]);
            a + (b - a) * s
        }
    }
}

// ---------------------------------------------------------------------------------------------------------

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn bvh_rays_agree_with_brute_force(
        (positions, triangles) in soup(),
        origin in vec3(),
        target in vec3(),
        axis_parallel in any::<bool>(),
        t_max in prop_oneof![Just(f32::INFINITY), 0.1f32..3.0],
    ) {
        let mut dir = target - origin;
        if axis_parallel {
            dir = Vec3::new(0.0, 0.0, if dir.z < 0.0 { -1.0 } else { 1.0 });
        }
        prop_assume!(dir != Vec3::ZERO);
        let bvh = MeshBvh::build(&positions, &triangles);
        let (o, d) = (origin.as_dvec3(), dir.as_dvec3());

        let mut want: Vec<(f64, u32)> = triangles
            .iter()
            .enumerate()
            .filter_map(|(t, &tri)| {
                let corners = bvh_usable(&positions, tri)?;
                brute_ray(o, d, corners, t_max as f64).map(|(hit_t, _)| (hit_t, t as u32))
            })
            .collect();
        want.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));

        let all = bvh.ray_hits(origin, dir, t_max);
        let got: Vec<u32> = all.iter().map(|h| h.triangle).collect();
        let mut got_sorted = got.clone();
        got_sorted.sort_unstable();
        let mut want_sorted: Vec<u32> = want.iter().map(|w| w.1).collect();
        want_sorted.sort_unstable();
        prop_assert_eq!(&got_sorted, &want_sorted);
        prop_assert!(all.windows(2).all(|w| w[0].t <= w[1].t), "hits not sorted by t");

        let closest = bvh.ray_hit(origin, dir, t_max);
        match (closest, want.first()) {
            (None, None) => {}
            (Some(hit), Some(&(t, _))) => {
                prop_assert!((hit.t as f64 - t).abs() <= 1e-4 * (1.0 + t), "t {} vs {}", hit.t, t);
                let [a, b, c] = triangles[hit.triangle as usize].map(|i| positions[i as usize]);
                let on_triangle = interpolate3(hit.bary, a, b, c);
                prop_assert!((on_triangle - hit.point).length() <= 1e-3);
                prop_assert!((origin + dir * hit.t - hit.point).length() <= 1e-3);
                let normal = (b - a).cross(c - a);
                prop_assert_eq!(hit.front_facing, dir.as_dvec3().dot(normal.as_dvec3()) < 0.0);
            }
            (got, want) => prop_assert!(false, "closest hit {:?}, brute force {:?}", got, want),
        }
    }

    #[test]
    fn bvh_closest_point_agrees_with_brute_force(
        (positions, triangles) in soup(),
        p in vec3(),
        radius in 0.0f32..8.0,
    ) {
        let bvh = MeshBvh::build(&positions, &triangles);
        let q = p.as_dvec3();
        let want = triangles
            .iter()
            .filter_map(|&tri| bvh_usable(&positions, tri))
            .map(|corners| brute_distance(q, corners))
            .fold(f64::INFINITY, f64::min);

        match bvh.closest_point(p) {
            None => prop_assert!(want.is_infinite(), "no closest point, brute force {}", want),
            Some(cp) => {
                prop_assert!((cp.distance as f64 - want).abs() <= 1e-4, "{} vs {}", cp.distance, want);
                prop_assert!(((cp.point - p).length() - cp.distance).abs() <= 1e-4);
                let [a, b, c] = triangles[cp.triangle as usize].map(|i| positions[i as usize]);
                prop_assert!((interpolate3(cp.bary, a, b, c) - cp.point).length() <= 1e-3);
                prop_assert!(cp.bary.iter().all(|&w| (-1e-6..=1.0 + 1e-6).contains(&w)));
                prop_assert!((cp.bary.iter().sum::<f32>() - 1.0).abs() <= 1e-5);
            }
        }
        // Within a radius: found exactly when the nearest surface is that close (margin for rounding).
        let within = bvh.closest_point_within(p, radius);
        if want < radius as f64 - 1e-4 {
            prop_assert!(within.is_some());
        } else if want > radius as f64 + 1e-4 {
            prop_assert!(within.is_none());
        }
        if let Some(cp) = within {
            prop_assert!(cp.distance <= radius);
        }
    }

    #[test]
    fn bvh_batch_closest_points_equal_single_queries_on_soups(
        (positions, triangles) in soup(),
        queries in prop::collection::vec(batch_query(), 0..40),
    ) {
        check_batch(&positions, &triangles, &queries)?;
    }

    #[test]
    fn bvh_batch_closest_points_equal_single_queries_on_sheets(
        (points, triangles) in grid_chart(),
        heights in prop::collection::vec(prop_oneof![Just(0.0f32), -0.5f32..0.5], 81),
        queries in prop::collection::vec(batch_query(), 0..40),
    ) {
        // A sheet (flat where the heights are zero) with queries on and above its vertices: many exact
        // ties between the triangles of a fan, the case where seeding from the previous answer could
        // change which triangle wins.
        let positions: Vec<Vec3> = points
            .iter()
            .enumerate()
            .map(|(i, p)| Vec3::new(p.x, p.y, heights[i % heights.len()]))
            .collect();
        check_batch(&positions, &triangles, &queries)?;
    }

    #[test]
    fn bvh_queries_on_a_tilted_sheet_far_from_the_origin_agree_with_brute_force(
        (points, triangles) in grid_chart(),
        heights in prop::collection::vec(-0.2f32..0.2, 81),
        angles in (-3.2f32..3.2, -3.2f32..3.2, -3.2f32..3.2),
        offset in prop_oneof![Just(0.0f32), 100.0f32..2000.0],
        near in prop::collection::vec((any::<usize>(), vec3()), 1..30),
    ) {
        // A sheet at any tilt, far from the origin (where f32 rounding is coarse): the walks'
        // bounds must stay conservative there, so the nearest triangle is still found and a ray
        // toward it still hits.
        let turn = Quat::from_euler(EulerRot::XYZ, angles.0, angles.1, angles.2);
        let positions: Vec<Vec3> = points
            .iter()
            .enumerate()
            .map(|(i, p)| turn * Vec3::new(p.x, p.y, heights[i % heights.len()]) + Vec3::splat(offset))
            .collect();
        let bvh = MeshBvh::build(&positions, &triangles);
        let usable: Vec<[DVec3; 3]> =
            triangles.iter().filter_map(|&tri| bvh_usable(&positions, tri)).collect();
        let tolerance = 1e-4 + 4e-7 * offset as f64;
        let queries: Vec<Vec3> = near
            .iter()
            .map(|&(v, d)| positions[v % positions.len()] + d * 0.2)
            .collect();
        let batch = bvh.closest_points(&queries);
        for (&p, batch) in queries.iter().zip(batch) {
            let want = usable
                .iter()
                .map(|&corners| brute_distance(p.as_dvec3(), corners))
                .fold(f64::INFINITY, f64::min);
            let cp = bvh.closest_point(p);
            prop_assert_eq!(batch, cp);
            let cp = cp.expect("a sheet has a closest point");
            prop_assert!((cp.distance as f64 - want).abs() <= tolerance, "{} vs {}", cp.distance, want);
            // A ray from the query to a closest point inside a triangle (so along its normal) meets
            // the sheet there or nearer.
            let dir = cp.point - p;
            if dir.length() > 1e-2 && cp.bary.iter().all(|&w| w > 1e-3) {
                let hit = bvh.ray_hit(p, dir, 1.01);
                prop_assert!(hit.is_some(), "the ray to the closest point missed");
            }
        }
    }

    #[test]
    fn bvh_vertical_rays_through_vertices_and_edges_never_slip_through(
        (points, triangles) in grid_chart(),
        heights in prop::collection::vec(-0.5f32..0.5, 81),
        vertex in any::<usize>(),
        corner in any::<usize>(),
        along in prop_oneof![Just(0.0f32), Just(0.5), 0.0f32..0.999],
        down in any::<bool>(),
    ) {
        // The chart lifted into a heightfield: a sheet with shared edges and vertices that a vertical
        // ray over its interior must meet exactly once.
        let positions: Vec<Vec3> = points
            .iter()
            .enumerate()
            .map(|(i, p)| Vec3::new(p.x, p.y, heights[i % heights.len()]))
            .collect();
        // Start at an interior vertex (its edges all have triangles on both sides) and move along one
        // of its edges, stopping short of the far end, which may lie on the boundary.
        let boundary: Vec<u32> = topology(&triangles, positions.len()).boundary_loops.concat();
        let interior: Vec<u32> = (0..positions.len() as u32).filter(|v| !boundary.contains(v)).collect();
        prop_assume!(!interior.is_empty());
        let v = interior[vertex % interior.len()];
        let fan: Vec<[u32; 3]> = triangles.iter().copied().filter(|t| t.contains(&v)).collect();
        let tri = fan[corner % fan.len()];
        let other = *tri.iter().find(|&&i| i != v).unwrap_or(&v);
        let (a, b) = (positions[v as usize], positions[other as usize]);
        let xy = a.truncate() + (b.truncate() - a.truncate()) * along;
        let (z0, dir) = if down { (5.0, -Vec3::Z) } else { (-5.0, Vec3::Z) };
        let bvh = MeshBvh::build(&positions, &triangles);
        let hits = bvh.ray_hits(xy.extend(z0), dir, f32::INFINITY);
        prop_assert!(!hits.is_empty(), "a vertical ray at {} missed", xy);
        let hit = bvh.ray_hit(xy.extend(z0), dir, f32::INFINITY);
        prop_assert!(hit.is_some_and(|h| h.front_facing == down));
    }

    #[test]
    fn chart_locate_agrees_with_brute_force_on_grids(
        (points, triangles) in grid_chart(),
        queries in prop::collection::vec(chart_query(), 1..20),
    ) {
        check_chart(&points, &triangles, &queries)?;
    }

    #[test]
    fn chart_locate_agrees_with_brute_force_on_soups(
        (positions, triangles) in soup(),
        queries in prop::collection::vec(chart_query(), 1..20),
    ) {
        let points: Vec<Vec2> = positions.iter().map(|p| Vec2::new(p.x + 10.0, p.y + 10.0)).collect();
        check_chart(&points, &triangles, &queries)?;
    }
}

/// A point for the batch closest-point tests: free, on or above a vertex, or not finite; with its bound.
#[derive(Clone, Debug)]
enum BatchQuery {
    Free(Vec3, f32),
    AboveVertex(usize, f32, f32),
    NotFinite,
}

fn batch_query() -> impl Strategy<Value = BatchQuery> {
    let bound = prop_oneof![Just(f32::INFINITY), 0.0f32..6.0, Just(-1.0), Just(f32::NAN)];
    prop_oneof![
        4 => (vec3(), bound.clone()).prop_map(|(p, b)| BatchQuery::Free(p, b)),
        4 => (any::<usize>(), prop_oneof![Just(0.0f32), -2.0f32..2.0], bound)
            .prop_map(|(v, h, b)| BatchQuery::AboveVertex(v, h, b)),
        1 => Just(BatchQuery::NotFinite),
    ]
}

/// `closest_points` and `closest_points_within` give exactly what one `closest_point(_within)` call per
/// point gives, in the caller's order, and the distances are brute force's.
fn check_batch(
    positions: &[Vec3],
    triangles: &[[u32; 3]],
    queries: &[BatchQuery],
) -> Result<(), TestCaseError> {
    let bvh = MeshBvh::build(positions, triangles);
    let (points, bounds): (Vec<Vec3>, Vec<f32>) = queries
        .iter()
        .map(|q| match *q {
            BatchQuery::Free(p, b) => (p, b),
            BatchQuery::AboveVertex(v, h, b) => (positions[v % positions.len()] + Vec3::Z * h, b),
            BatchQuery::NotFinite => (Vec3::new(f32::NAN, 0.0, f32::INFINITY), f32::INFINITY),
        })
        .unzip();
    let all = bvh.closest_points(&points);
    let within = bvh.closest_points_within(&points, |i| bounds[i]);
    prop_assert_eq!(all.len(), points.len());
    prop_assert_eq!(within.len(), points.len());
    for (i, &p) in points.iter().enumerate() {
        prop_assert_eq!(
            all[i],
            bvh.closest_point(p),
            "closest_points[{}] at {}",
            i,
            p
        );
        prop_assert_eq!(
            within[i],
            bvh.closest_point_within(p, bounds[i]),
            "closest_points_within[{}] at {} within {}",
            i,
            p,
            bounds[i]
        );
        let want = triangles
            .iter()
            .filter_map(|&tri| bvh_usable(positions, tri))
            .map(|corners| brute_distance(p.as_dvec3(), corners))
            .fold(f64::INFINITY, f64::min);
        match all[i] {
            None => prop_assert!(!p.is_finite() || want.is_infinite()),
            Some(cp) => prop_assert!(
                (cp.distance as f64 - want).abs() <= 1e-4,
                "{} vs {}",
                cp.distance,
                want
            ),
        }
    }
    Ok(())
}

/// Every triangle within half the tolerance of `p` is reported, none beyond twice it, each exactly once
/// and in order, with weights that rebuild `p`; `locate` and `for_each_hit` agree with `locate_all`.
fn check_chart(
    points: &[Vec2],
    triangles: &[[u32; 3]],
    queries: &[ChartQuery],
) -> Result<(), TestCaseError> {
    let chart = Chart2d::build(points, triangles);
    let tol = chart.tolerance();
    for q in queries {
        let p = query_point(q, points, triangles);
        let hits = chart.locate_all(p);
        let got: Vec<u32> = hits.iter().map(|h| h.triangle).collect();
        prop_assert!(got.windows(2).all(|w| w[0] < w[1]), "{:?}", got);
        for (t, &tri) in triangles.iter().enumerate() {
            let Some(corners) = chart_usable(points, tri) else {
                prop_assert!(!got.contains(&(t as u32)), "degenerate {} reported", t);
                continue;
            };
            let outside = outside_edges(p.as_dvec2(), corners);
            if outside <= 0.5 * tol {
                prop_assert!(
                    got.contains(&(t as u32)),
                    "{:?}: missed {} ({})",
                    q,
                    t,
                    outside
                );
            } else if outside > 2.0 * tol {
                prop_assert!(
                    !got.contains(&(t as u32)),
                    "{:?}: {} is {} outside",
                    q,
                    t,
                    outside
                );
            }
        }
        for hit in &hits {
            let [a, b, c] = triangles[hit.triangle as usize].map(|i| points[i as usize]);
            let rebuilt = interpolate2(hit.bary, a, b, c);
            // Clamping a weight that is at most `tol·|edge| / det` below zero moves the point by at most
            // about that weight times the triangle's size.
            let size = (b - a).length().max((c - a).length()).max((c - b).length()) as f64;
            let det = (b - a).as_dvec2().perp_dot((c - a).as_dvec2()).abs();
            let bound = 1e-5 * (1.0 + size) + 3.0 * tol * size * size / det;
            prop_assert!(
                ((rebuilt - p).length() as f64) <= bound,
                "{} > {}",
                (rebuilt - p).length(),
                bound
            );
        }
        prop_assert_eq!(chart.locate(p), hits.first().copied());
        let mut each = Vec::new();
        chart.for_each_hit(p, |h| each.push(h));
        prop_assert_eq!(each, hits);
    }
    Ok(())
}
