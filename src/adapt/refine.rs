//! The refined mode (beyond the paper): an optimal-step non-rigid ICP after Amberg, Romdhani & Vetter,
//! "Optimal Step Nonrigid ICP Algorithms for Surface Registration" (CVPR 2007), started from the global
//! adaptation (§3.2, Eqs. 4–16) instead of the cylindrical projection (§3.3), whose tangential errors
//! (sides of the nose, nostrils, under the chin, the lip seam, eyelids) closest points cannot undo.
//!
//! As in Amberg et al., the template is deformed by a sequence of regularised closest-point problems
//! whose stiffness falls step by step, so the skin first moves as a whole and only then bends into the
//! scan's details, and where the scan does not cover a vertex (holes, the border, dropped matches) the
//! stiffness term alone places it. Two changes make it about ten times cheaper per step than their
//! per-vertex affine unknowns (4n × 3) while keeping what those buy:
//!
//! 1. *Infinite stiffness first*: one affine map of the whole template (Amberg's α → ∞ limit, 12
//!    unknowns) is fitted to the closest points and the landmarks, and becomes the reference shape `r`.
//! 2. *Then positions*: over the skin positions `x` (3 × n unknowns, one shared n × n matrix),
//!
//!    `E(x) = Σ_i w_i |x_i − c_i|² + α Σ_i s_i |(L (x − r))_i|² + β Σ_k |B_k x − t_k|²`
//!
//!    - `c_i`: the closest scan point to `x_i`, with `w_i = 1`, dropped (`w_i = 0`) as Amberg et al. do
//!      when it is farther than `max_distance_iod` × IOD, when the scan's normal there disagrees with the
//!      skin's (`normal_cos_min`), or, if `border_cos_min` > 0, when it lies on the scan's border (the
//!      offset to it leaves the scan triangle's normal: the query does not project inside the scan);
//!      vertices on the eye-opening and mouth loops are masked (`w_i = 0`): behind them lie the eyeball
//!      and the lips' seam, not skin they should stick to;
//!    - `L`: the uniform graph Laplacian, so the stiffness is the bending of the displacement from the
//!      affinely fitted reference (its affine part, which Amberg's stiffness leaves free, was fitted in
//!      step 1), `s_i` = 1 except where fold-over repair stiffens;
//!    - `B_k x = t_k`: the six landmarks on their targets (Amberg's landmark term, weight `β`);
//!    - `α` falls geometrically from `stiffness_start` to `stiffness_end` over `steps` steps of
//!      `iterations_per_step` closest-point iterations each.
//!
//! The normal equations `(W + α Lᵀ S L + β BᵀB) x = W c + α Lᵀ S L r + β Bᵀ t` have the pattern of the
//! generic's 2-ring, fixed by the generic: `adapt::refine_normal` orders and analyses it once per
//! generic (kept in `Prepared`) and refactors it numerically (sparse Cholesky) every iteration.
//! Fold-over repair: where triangles flipped from the global stage, `s_i` rises around them and the
//! system is solved again.
//!
//! A fit can record what it did (`RefineTrace`: each closest-point pass's queries and answers, each
//! solve's matrix and factor) and a later fit of the same scan replay it (`adapt::warm`): a query at the
//! same point takes the recorded answer, another one starts its search bounded by the recorded answer's
//! distance, and a solve whose matrix is the same reuses the recorded factor. Every such reuse returns
//! what the work would have, so a replayed fit is the fit.

use glam::{DAffine3, DMat4, DVec3, DVec4, Vec3};

use super::control::{Cancelled, Control};
use super::global::{try_inverse, TransformF32 as _};
use super::refine_normal::{Normal, PatternCache, SolveKey, SolveTrace};
use crate::geom::bvh::{ClosestPoint, MeshBvh};
use crate::geom::quality::flipped_triangle_ids;
use crate::geom::{SurfacePoint, TriMesh};
use crate::io::rig::Regions;
use crate::model::keypoints::KeyPoints;

/// The largest factor fold-over repair raises a vertex's stiffness by.
const MAX_STIFFENING: f64 = 1e4;

/// Parameters of the refined mode.
#[derive(Clone, Debug, PartialEq)]
pub struct RefineOptions {
    /// Closest-point iterations of the affine fit (Amberg's infinite stiffness).
    pub affine_iterations: usize,
    /// Stiffness steps.
    pub steps: usize,
    /// Closest-point iterations per stiffness step.
    pub iterations_per_step: usize,
    /// `α` of the first step.
    pub stiffness_start: f32,
    /// `α` of the last step.
    pub stiffness_end: f32,
    /// `β`, the landmarks' weight (a matched vertex weighs 1).
    pub landmark_weight: f32,
    /// Correspondences farther than this × IOD are dropped.
    pub max_distance_iod: f32,
    /// Correspondences whose scan normal makes a cosine below this with the skin normal are dropped.
    pub normal_cos_min: f32,
    /// Correspondences whose offset makes a cosine below this with the scan triangle's normal lie on
    /// the scan's border and are dropped (0 turns the test off).
    pub border_cos_min: f32,
    /// The border test applies to offsets longer than this × IOD: shorter ones are noise and their
    /// direction says nothing about the border.
    pub border_offset_iod: f32,
    /// Rounds of fold-over repair at most.
    pub repair_rounds: usize,
}

impl Default for RefineOptions {
    /// Chosen on the benchmark scans (120k triangles, seeds 1–3; `benches/compare`): more
    /// and softer steps fit the surface a little closer but let vertices slide along it (three steps
    /// of one iteration: correspondence 0.118 × IOD; five of two: 0.121), and rejecting border matches
    /// cost correspondence (0.130 against 0.121), so the border test is off by default.
    fn default() -> Self {
        Self {
            affine_iterations: 2,
            steps: 3,
            iterations_per_step: 1,
            stiffness_start: 300.0,
            stiffness_end: 0.3,
            landmark_weight: 100.0,
            max_distance_iod: 0.3,
            normal_cos_min: 0.3,
            border_cos_min: 0.0,
            border_offset_iod: 0.02,
            repair_rounds: 6,
        }
    }
}

/// The run's cancel flag and progress, and the part of the run's progress (`from..to`) the refinement
/// spans.
pub struct RefineControl<'a> {
    /// The run's control.
    pub control: &'a Control<'a>,
    /// Progress when the refinement starts.
    pub from: f32,
    /// Progress when it ends.
    pub to: f32,
}

/// What a refined fit did, kept so that a later fit of the same scan and generic can reuse it
/// (`adapt::warm`): each closest-point pass's queries and answers and each solve's matrix and factor,
/// in the order the schedule ran them.
#[derive(Clone, Default)]
pub struct RefineTrace {
    passes: Vec<PassTrace>,
    solves: Vec<SolveTrace>,
}

impl RefineTrace {
    /// Closest-point passes recorded.
    pub fn passes(&self) -> usize {
        self.passes.len()
    }

    /// Solves recorded.
    pub fn solves(&self) -> usize {
        self.solves.len()
    }
}

/// One closest-point pass: where each vertex asked (scan frame) and what it found within `max_distance`.
#[derive(Clone)]
struct PassTrace {
    max_distance: f32,
    queries: Vec<Vec3>,
    hits: Vec<Option<Hit>>,
}

/// A closest scan point (scan frame).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Hit {
    triangle: u32,
    point: Vec3,
    distance: f32,
    /// The triangle's scaled normal (`TriMesh::triangle_normal_scaled`), kept with the hit because
    /// reading the scan's corners again is a cache miss per vertex.
    normal: Vec3,
}

/// The fit's inputs: the scan, the generic and the earlier stages' results.
pub struct RefineInput<'a> {
    /// The scan.
    pub scan: &'a TriMesh,
    /// The scan's BVH, scan coordinates.
    pub bvh: &'a MeshBvh,
    /// Rigid.
    pub scan_from_aligned: &'a DAffine3,
    /// The generic skin's triangles.
    pub triangles: &'a [[u32; 3]],
    /// Its vertex neighbours.
    pub neighbours: &'a [Vec<u32>],
    /// The global adaptation, aligned frame.
    pub global: &'a [Vec3],
    /// The generic's regions (the eye and mouth loops are masked).
    pub regions: &'a Regions,
    /// The generic's six landmarks on its skin.
    pub landmarks: &'a [SurfacePoint; 6],
    /// Their targets, aligned frame.
    pub targets: &'a [Vec3; 6],
}

/// What a fit may reuse and whether it records its own trace.
pub struct RefineMemo<'a> {
    /// The normal equations' pattern, analysed once per generic and its landmarks.
    pub pattern: &'a PatternCache,
    /// An earlier fit of the same scan and generic with the same options to replay, if any.
    pub previous: Option<&'a RefineTrace>,
    /// Record this fit's trace.
    pub record: bool,
}

/// The refined skin (aligned frame) and, when asked for, its trace.
pub struct Refined {
    /// The skin; `None` when the normal equations cannot be solved (the caller keeps the paper's
    /// §3.3 result).
    pub skin: Option<Vec<Vec3>>,
    /// What the fit did (`RefineMemo::record`); `None` also when it could not solve.
    pub trace: Option<RefineTrace>,
}

/// Refines the global adaptation onto the scan (see the module's doc). Checks `control` before each
/// iteration.
pub fn refine(
    control: &RefineControl<'_>,
    options: &RefineOptions,
    input: &RefineInput<'_>,
    memo: RefineMemo<'_>,
) -> Result<Refined, Cancelled> {
    let RefineInput {
        scan,
        bvh,
        scan_from_aligned,
        triangles,
        neighbours,
        global,
        regions,
        landmarks,
        targets,
    } = *input;
    let fallback = || Refined {
        skin: None,
        trace: None,
    };
    let n = global.len();
    let iod = KeyPoints::from_landmarks(targets).iod();
    let mut matcher = Matcher {
        scan,
        bvh,
        scan_from_aligned,
        aligned_from_scan: try_inverse(scan_from_aligned).unwrap_or(DAffine3::IDENTITY),
        triangles,
        masked: loop_mask(n, regions),
        max_distance: options.max_distance_iod * iod,
        normal_cos_min: options.normal_cos_min,
        border_cos_min: options.border_cos_min,
        border_offset: options.border_offset_iod * iod,
        last_hit: vec![None; n],
    };
    let landmark_weight = options.landmark_weight as f64;
    let rounds = options.affine_iterations + options.steps * options.iterations_per_step + 1;
    let mut round = 0;
    let mut next = |control: &RefineControl<'_>| -> Result<(), Cancelled> {
        control.control.check()?;
        let f = round as f32 / rounds.max(1) as f32;
        control
            .control
            .report(control.from + (control.to - control.from) * f, "refine");
        round += 1;
        Ok(())
    };
    let mut trace = RefineTrace::default();
    let previous = memo.previous;
    // Each pass and solve is paired with the one at the same place in the previous fit's schedule.
    let correspond = |matcher: &mut Matcher<'_>,
                      trace: &mut RefineTrace,
                      x: &[Vec3],
                      weights: &mut [f32],
                      closest: &mut [Vec3]| {
        let kept = previous.and_then(|p| p.passes.get(trace.passes.len()));
        let pass = matcher.correspond(x, weights, closest, kept);
        trace.passes.push(pass);
    };

    // 1. Amberg's infinite stiffness: one affine map of the whole template.
    let mut weights = vec![0.0f32; n];
    let mut closest = vec![Vec3::ZERO; n];
    let mut x = global.to_vec();
    for _ in 0..options.affine_iterations {
        next(control)?;
        correspond(&mut matcher, &mut trace, &x, &mut weights, &mut closest);
        if let Some(fit) = fit_affine(
            global,
            &weights,
            &closest,
            triangles,
            landmarks,
            targets,
            landmark_weight,
        ) {
            x = global.iter().map(|&p| fit.point(p)).collect();
        }
    }
    let reference = x.clone();

    // 2. The stiffness schedule over positions.
    let Ok(pattern) = memo.pattern.get(triangles, neighbours, landmarks) else {
        return Ok(fallback());
    };
    let Ok(mut system) = Normal::new(pattern, triangles, neighbours, &reference) else {
        return Ok(fallback());
    };
    let solve = |system: &mut Normal<'_>,
                 trace: &mut RefineTrace,
                 x: &[Vec3],
                 closest: &[Vec3],
                 key: SolveKey|
     -> Option<Vec<Vec3>> {
        let kept = previous.and_then(|p| p.solves.get(trace.solves.len()));
        let (solved, solve_trace) =
            system.solve(x, closest, key, landmark_weight, targets, kept, memo.record)?;
        trace.solves.extend(solve_trace);
        Some(solved)
    };
    let mut stiffness = vec![1.0f64; n];
    let steps = options.steps.max(1);
    let ratio = if steps > 1 {
        (options.stiffness_end as f64 / options.stiffness_start as f64)
            .powf(1.0 / (steps - 1) as f64)
    } else {
        1.0
    };
    let mut alpha = options.stiffness_start as f64;
    for _ in 0..steps {
        for _ in 0..options.iterations_per_step.max(1) {
            next(control)?;
            correspond(&mut matcher, &mut trace, &x, &mut weights, &mut closest);
            let key = SolveKey {
                alpha,
                stiffness: stiffness.clone(),
                weights: weights.clone(),
            };
            match solve(&mut system, &mut trace, &x, &closest, key) {
                Some(solved) => x = solved,
                None => return Ok(fallback()),
            }
        }
        alpha *= ratio;
    }
    alpha /= ratio;

    // 3. Fold-over repair: stiffen around flipped triangles and solve again.
    next(control)?;
    for _ in 0..options.repair_rounds {
        control.control.check()?;
        let flipped: Vec<usize> = flipped_triangle_ids(triangles, global, &x).collect();
        if flipped.is_empty() {
            break;
        }
        // Each vertex of a flipped triangle and its ring stiffen once per round, boundedly.
        let mut raise = vec![1.0f64; n];
        for t in flipped {
            for &v in &triangles[t] {
                raise[v as usize] = 8.0;
                for &w in &neighbours[v as usize] {
                    raise[w as usize] = raise[w as usize].max(2.0);
                }
            }
        }
        for (i, (s, r)) in stiffness.iter_mut().zip(&raise).enumerate() {
            *s = (*s * r).min(MAX_STIFFENING);
            // A folded vertex's closest point lies on the fold: let the stiffness alone place it.
            if *r > 1.0 {
                weights[i] = 0.0;
            }
        }
        let key = SolveKey {
            alpha,
            stiffness: stiffness.clone(),
            weights: weights.clone(),
        };
        match solve(&mut system, &mut trace, &x, &closest, key) {
            Some(solved) => x = solved,
            None => break,
        }
    }
    Ok(Refined {
        skin: Some(x),
        trace: memo.record.then_some(trace),
    })
}

/// The vertices of the eye-opening and mouth loops.
fn loop_mask(n: usize, regions: &Regions) -> Vec<bool> {
    let mut masked = vec![false; n];
    for &i in regions
        .eye_loop_right
        .iter()
        .chain(&regions.eye_loop_left)
        .chain(&regions.mouth_loop)
    {
        if let Some(m) = masked.get_mut(i as usize) {
            *m = true;
        }
    }
    masked
}

/// Closest points on the scan with Amberg et al.'s rejections.
struct Matcher<'a> {
    scan: &'a TriMesh,
    bvh: &'a MeshBvh,
    scan_from_aligned: &'a DAffine3,
    aligned_from_scan: DAffine3,
    triangles: &'a [[u32; 3]],
    masked: Vec<bool>,
    max_distance: f32,
    normal_cos_min: f32,
    border_cos_min: f32,
    border_offset: f32,
    /// Each vertex's closest scan point of the previous pass (scan frame), if it had one: the surface
    /// is no farther from the vertex's new position than that point, which bounds the next search.
    last_hit: Vec<Option<Vec3>>,
}

impl Matcher<'_> {
    /// Sets `weights[i]` to 1 and `closest[i]` to the scan point of each kept vertex, 0 and `x[i]` for
    /// the rest. `kept`: the same pass of an earlier fit of this scan, whose answers are taken for
    /// queries at the same point and bound the search of the others. Returns this pass.
    fn correspond(
        &mut self,
        x: &[Vec3],
        weights: &mut [f32],
        closest: &mut [Vec3],
        kept: Option<&PassTrace>,
    ) -> PassTrace {
        let n = x.len();
        let mut normals = vec![Vec3::ZERO; n];
        for t in self.triangles {
            let (a, b, c) = (x[t[0] as usize], x[t[1] as usize], x[t[2] as usize]);
            let normal = (b - a).cross(c - a);
            for &v in t {
                normals[v as usize] += normal;
            }
        }
        let queries: Vec<Vec3> = x.iter().map(|&p| self.scan_from_aligned.point(p)).collect();
        let kept = kept.filter(|k| k.queries.len() == n && k.hits.len() == n);

        // The earlier answer at the same point is the answer: it was the nearest surface point
        // within that pass's bound, so within this one it is either still the nearest or there is none.
        let mut hits: Vec<Option<Hit>> = vec![None; n];
        let mut known = vec![false; n];
        if let Some(kept) = kept {
            for i in 0..n {
                if self.masked[i] {
                    continue;
                }
                if queries[i] != kept.queries[i] {
                    continue;
                }
                match kept.hits[i] {
                    Some(h) => {
                        hits[i] = (h.distance <= self.max_distance).then_some(h);
                        known[i] = true;
                    }
                    None => known[i] = self.max_distance <= kept.max_distance,
                }
            }
        }
        // A hair over the distance to an earlier answer (a point on the surface), so that point itself
        // is still found.
        let reach = |q: Vec3, h: Vec3| q.distance(h) * (1.0 + 1e-4) + 1e-6;
        // One batch call for all vertices: it orders the queries so that neighbouring walks share the
        // cache (`MeshBvh::closest_points_within`). Masked and known vertices get no search (a
        // negative bound).
        let bound = |i: usize| {
            if self.masked[i] || known[i] {
                return -1.0;
            }
            let mut bound = self.max_distance;
            if let Some(h) = self.last_hit[i] {
                bound = bound.min(reach(queries[i], h));
            }
            if let Some(h) = kept.and_then(|k| k.hits[i]) {
                bound = bound.min(reach(queries[i], h.point));
            }
            bound
        };
        let found = closest_points_in_halves(self.bvh, &queries, &bound);
        for (i, hit) in found.into_iter().enumerate() {
            if !known[i] {
                hits[i] = hit.map(|c| {
                    let kept_normal = kept
                        .and_then(|k| k.hits[i])
                        .filter(|h| h.triangle == c.triangle)
                        .map(|h| h.normal);
                    Hit {
                        triangle: c.triangle,
                        point: c.point,
                        distance: c.distance,
                        normal: kept_normal.unwrap_or_else(|| {
                            self.scan.triangle_normal_scaled(c.triangle as usize)
                        }),
                    }
                });
            }
        }
        for (i, hit) in hits.iter().enumerate() {
            weights[i] = 0.0;
            closest[i] = x[i];
            if self.masked[i] {
                continue;
            }
            let Some(hit) = hit else {
                self.last_hit[i] = None;
                continue;
            };
            self.last_hit[i] = Some(hit.point);
            let scan_normal = self
                .aligned_from_scan
                .vector(hit.normal)
                .normalize_or_zero();
            if scan_normal.dot(normals[i].normalize_or_zero()) < self.normal_cos_min {
                continue;
            }
            let point = self.aligned_from_scan.point(hit.point);
            let offset = x[i] - point;
            let length = offset.length();
            if length > self.border_offset
                && offset.dot(scan_normal).abs() < self.border_cos_min * length
            {
                continue;
            }
            weights[i] = 1.0;
            closest[i] = point;
        }
        PassTrace {
            max_distance: self.max_distance,
            queries,
            hits,
        }
    }
}

/// The affine map `A` minimising `Σ w_i |A p_i − c_i|² + β Σ_k |A B_k p − t_k|²` (`None` when the
/// points do not determine it).
fn fit_affine(
    points: &[Vec3],
    weights: &[f32],
    closest: &[Vec3],
    triangles: &[[u32; 3]],
    landmarks: &[SurfacePoint; 6],
    targets: &[Vec3; 6],
    landmark_weight: f64,
) -> Option<DAffine3> {
    // Normal equations M a_k = r_k for each output coordinate k, with p̃ = (p, 1).
    let mut m = DMat4::ZERO;
    let mut r = [DVec4::ZERO; 3];
    let mut add = |p: Vec3, c: Vec3, w: f64| {
        let p = p.as_dvec3().extend(1.0);
        m += DMat4::from_cols(p * p.x, p * p.y, p * p.z, p * p.w) * w;
        let c = c.as_dvec3();
        for (rk, ck) in r.iter_mut().zip([c.x, c.y, c.z]) {
            *rk += p * (ck * w);
        }
    };
    for ((&p, &w), &c) in points.iter().zip(weights).zip(closest) {
        if w > 0.0 {
            add(p, c, w as f64);
        }
    }
    for (sp, &t) in landmarks.iter().zip(targets) {
        add(sp.position(points, triangles), t, landmark_weight);
    }
    // M is positive semi-definite: a zero determinant means the points lie in a plane.
    let det = m.determinant();
    if !(det.is_finite() && det > 0.0) {
        return None;
    }
    let inv = m.inverse();
    let rows = r.map(|rk| inv * rk);
    let linear = glam::DMat3::from_cols(
        DVec3::new(rows[0].x, rows[1].x, rows[2].x),
        DVec3::new(rows[0].y, rows[1].y, rows[2].y),
        DVec3::new(rows[0].z, rows[1].z, rows[2].z),
    );
    let translation = DVec3::new(rows[0].w, rows[1].w, rows[2].w);
    let fit = DAffine3 {
        matrix3: linear,
        translation,
    };
    (linear.is_finite() && translation.is_finite() && linear.determinant() > 0.0).then_some(fit)
}

/// `MeshBvh::closest_points_within` on two threads, each taking the points on one side of their
/// median x (so each half's walks stay together in the tree, as the batch call's ordering wants).
/// The answers are the one-thread call's, in the caller's order.
fn closest_points_in_halves(
    bvh: &MeshBvh,
    points: &[Vec3],
    bound: &(dyn Fn(usize) -> f32 + Sync),
) -> Vec<Option<ClosestPoint>> {
    // Below this many points a second thread costs more than it saves.
    const SPLIT_AT: usize = 1024;
    if points.len() < SPLIT_AT {
        return bvh.closest_points_within(points, bound);
    }
    let mut order: Vec<u32> = (0..points.len() as u32).collect();
    let mid = points.len() / 2;
    order.select_nth_unstable_by(mid, |&a, &b| {
        points[a as usize].x.total_cmp(&points[b as usize].x)
    });
    let (left, right) = order.split_at(mid);
    let half = |ids: &[u32]| {
        let pts: Vec<Vec3> = ids.iter().map(|&i| points[i as usize]).collect();
        bvh.closest_points_within(&pts, |j| bound(ids[j] as usize))
    };
    let (a, b) = std::thread::scope(|threads| {
        let other = threads.spawn(|| half(right));
        let a = half(left);
        // As the one-thread call would: a panic of the walk (none is known) goes on up.
        (
            a,
            other
                .join()
                .unwrap_or_else(|e| std::panic::resume_unwind(e)),
        )
    });
    let mut out = vec![None; points.len()];
    for (ids, found) in [(left, a), (right, b)] {
        for (&i, hit) in ids.iter().zip(found) {
            out[i as usize] = hit;
        }
    }
    out
}
