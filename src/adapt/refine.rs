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
//! generic's 2-ring, fixed by the generic: `adapt::spd` orders and analyses it once and refactors it
//! numerically (sparse Cholesky) every iteration. Fold-over repair: where triangles flipped from the
//! global stage, `s_i` rises around them and the system is solved again.

use glam::{DAffine3, DMat4, DVec3, DVec4, Vec3};

use super::control::{Cancelled, Control};
use super::global::{try_inverse, TransformF32 as _};
use super::spd::SpdSystem;
use crate::geom::bvh::MeshBvh;
use crate::geom::quality::flipped_triangle_ids;
use crate::geom::{SurfacePoint, TriMesh};
use crate::io::rig::Regions;
use crate::model::keypoints::KeyPoints;

/// The largest factor fold-over repair raises a vertex's stiffness by.
const MAX_STIFFENING: f64 = 1e4;

/// Weight of the pull towards the previous iterate that keeps the system positive definite where
/// nothing else constrains a vertex (negligible against every other term).
const ANCHOR: f64 = 1e-6;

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

/// Refines the global adaptation `global` (aligned frame) onto `scan`. `bvh` is the scan's, in scan
/// coordinates; `scan_from_aligned` is rigid. `local` (the paper's §3.3 result) is returned unchanged
/// if the normal equations cannot be solved. Checks `control` before each iteration.
#[allow(clippy::too_many_arguments)]
pub fn refine(
    control: &RefineControl<'_>,
    options: &RefineOptions,
    scan: &TriMesh,
    bvh: &MeshBvh,
    scan_from_aligned: &DAffine3,
    triangles: &[[u32; 3]],
    neighbours: &[Vec<u32>],
    global: &[Vec3],
    local: &[Vec3],
    regions: &Regions,
    landmarks: &[SurfacePoint; 6],
    targets: &[Vec3; 6],
) -> Result<Vec<Vec3>, Cancelled> {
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

    // 1. Amberg's infinite stiffness: one affine map of the whole template.
    let mut weights = vec![0.0f32; n];
    let mut closest = vec![Vec3::ZERO; n];
    let mut x = global.to_vec();
    for _ in 0..options.affine_iterations {
        next(control)?;
        matcher.correspond(&x, &mut weights, &mut closest);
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
    let Ok(mut system) = Normal::new(triangles, neighbours, landmarks, &reference) else {
        return Ok(local.to_vec());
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
            matcher.correspond(&x, &mut weights, &mut closest);
            match system.solve(
                &x,
                &weights,
                &closest,
                alpha,
                &stiffness,
                landmark_weight,
                targets,
            ) {
                Some(solved) => x = solved,
                None => return Ok(local.to_vec()),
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
        match system.solve(
            &x,
            &weights,
            &closest,
            alpha,
            &stiffness,
            landmark_weight,
            targets,
        ) {
            Some(solved) => x = solved,
            None => break,
        }
    }
    Ok(x)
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
    /// the rest.
    fn correspond(&mut self, x: &[Vec3], weights: &mut [f32], closest: &mut [Vec3]) {
        let mut normals = vec![Vec3::ZERO; x.len()];
        for t in self.triangles {
            let (a, b, c) = (x[t[0] as usize], x[t[1] as usize], x[t[2] as usize]);
            let n = (b - a).cross(c - a);
            for &v in t {
                normals[v as usize] += n;
            }
        }
        let queries: Vec<Vec3> = x.iter().map(|&p| self.scan_from_aligned.point(p)).collect();
        // One batch call for all vertices: it orders the queries so that neighbouring walks share the
        // cache (`MeshBvh::closest_points_within`). Masked vertices get no search (a negative bound).
        let hits = self.bvh.closest_points_within(&queries, |i| {
            if self.masked[i] {
                return -1.0;
            }
            self.last_hit[i].map_or(self.max_distance, |h| {
                // A hair over the distance to the old point, so that point itself is still found.
                self.max_distance
                    .min(queries[i].distance(h) * (1.0 + 1e-4) + 1e-6)
            })
        });
        for (i, hit) in hits.into_iter().enumerate() {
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
                .vector(self.scan.triangle_normal_scaled(hit.triangle as usize))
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

/// The normal equations of `E(x)` on the generic's fixed pattern.
struct Normal<'a> {
    system: SpdSystem,
    neighbours: &'a [Vec<u32>],
    triangles: &'a [[u32; 3]],
    landmarks: &'a [SurfacePoint; 6],
    /// `(L r)_i`.
    lap_reference: Vec<DVec3>,
    /// Row `i` of `Lᵀ L`'s contributions: `(slot, l_ip l_iq)` for `p ≥ q` in `i`'s closed ring.
    lap_terms: Vec<(u32, f64)>,
    lap_offsets: Vec<usize>,
    diagonal: Vec<usize>,
    /// The landmarks' `(slot, b_a b_b)`.
    landmark_terms: Vec<(usize, f64)>,
}

impl<'a> Normal<'a> {
    fn new(
        triangles: &'a [[u32; 3]],
        neighbours: &'a [Vec<u32>],
        landmarks: &'a [SurfacePoint; 6],
        reference: &[Vec3],
    ) -> Result<Self, super::spd::SpdError> {
        let n = neighbours.len();
        // Row i of L: (i, 1) and (j, −1/deg) for its neighbours.
        let row = |i: usize| -> Vec<(usize, f64)> {
            let nb = &neighbours[i];
            if nb.is_empty() {
                return Vec::new();
            }
            let inv = 1.0 / nb.len() as f64;
            std::iter::once((i, 1.0))
                .chain(nb.iter().map(|&j| (j as usize, -inv)))
                .collect()
        };
        let landmark_triangles: Vec<[u32; 3]> = landmarks
            .iter()
            .filter_map(|sp| triangles.get(sp.triangle as usize).copied())
            .collect();
        let mut entries = Vec::new();
        for i in 0..n {
            let r = row(i);
            for &(p, _) in &r {
                for &(q, _) in &r {
                    if p > q {
                        entries.push((p, q));
                    }
                }
            }
        }
        for t in &landmark_triangles {
            for &a in t {
                for &b in t {
                    entries.push((a as usize, b as usize));
                }
            }
        }
        let system = SpdSystem::new(n, entries, 3)?;
        let slot = |p: usize, q: usize| system.slot(p, q).unwrap_or(usize::MAX);
        let mut lap_terms = Vec::new();
        let mut lap_offsets = Vec::with_capacity(n + 1);
        lap_offsets.push(0);
        for i in 0..n {
            let r = row(i);
            for &(p, lp) in &r {
                for &(q, lq) in &r {
                    if p >= q {
                        lap_terms.push((slot(p, q) as u32, lp * lq));
                    }
                }
            }
            lap_offsets.push(lap_terms.len());
        }
        let mut landmark_terms = Vec::new();
        for sp in landmarks {
            let Some(t) = triangles.get(sp.triangle as usize) else {
                continue;
            };
            for a in 0..3 {
                for b in 0..=a {
                    let (va, vb) = (t[a] as usize, t[b] as usize);
                    // Unordered pairs of distinct corners count twice in the full matrix, once in its
                    // lower triangle; the diagonal once.
                    let coef = sp.bary[a] as f64 * sp.bary[b] as f64;
                    let coef = if a != b && va == vb { 2.0 * coef } else { coef };
                    landmark_terms.push((slot(va, vb), coef));
                }
            }
        }
        let diagonal = (0..n).map(|i| slot(i, i)).collect();
        let lap_reference = laplacian(neighbours, reference);
        Ok(Self {
            system,
            neighbours,
            triangles,
            landmarks,
            lap_reference,
            lap_terms,
            lap_offsets,
            diagonal,
            landmark_terms,
        })
    }

    /// Minimises `E(x)` for the given correspondences; `None` if the system is not positive definite.
    #[allow(clippy::too_many_arguments)]
    fn solve(
        &mut self,
        previous: &[Vec3],
        w: &[f32],
        c: &[Vec3],
        alpha: f64,
        stiffness: &[f64],
        beta: f64,
        targets: &[Vec3; 6],
    ) -> Option<Vec<Vec3>> {
        let n = self.system.n();
        let values = self.system.values_mut();
        values.fill(0.0);
        for (i, &stiff) in stiffness.iter().enumerate().take(n) {
            let s = alpha * stiff;
            for &(slot, coef) in &self.lap_terms[self.lap_offsets[i]..self.lap_offsets[i + 1]] {
                if let Some(v) = values.get_mut(slot as usize) {
                    *v += s * coef;
                }
            }
        }
        for (i, &d) in self.diagonal.iter().enumerate() {
            if let Some(v) = values.get_mut(d) {
                *v += w[i] as f64 + ANCHOR;
            }
        }
        for &(slot, coef) in &self.landmark_terms {
            if let Some(v) = values.get_mut(slot) {
                *v += beta * coef;
            }
        }
        // Right-hand side: W c + α Lᵀ S L r + β Bᵀ t + ANCHOR x_prev, one column per coordinate.
        let mut rhs = vec![0.0f64; 3 * n];
        let mut add = |i: usize, v: DVec3| {
            rhs[i] += v.x;
            rhs[n + i] += v.y;
            rhs[2 * n + i] += v.z;
        };
        for i in 0..n {
            add(
                i,
                c[i].as_dvec3() * w[i] as f64 + previous[i].as_dvec3() * ANCHOR,
            );
            let nb = &self.neighbours[i];
            if nb.is_empty() {
                continue;
            }
            let y = self.lap_reference[i] * (alpha * stiffness[i]);
            add(i, y);
            let inv = 1.0 / nb.len() as f64;
            for &j in nb {
                add(j as usize, -y * inv);
            }
        }
        for (sp, &t) in self.landmarks.iter().zip(targets) {
            let Some(tri) = self.triangles.get(sp.triangle as usize) else {
                continue;
            };
            for (k, &v) in tri.iter().enumerate() {
                add(v as usize, t.as_dvec3() * (beta * sp.bary[k] as f64));
            }
        }
        self.system.solve(&mut rhs).ok()?;
        let x: Vec<Vec3> = (0..n)
            .map(|i| DVec3::new(rhs[i], rhs[n + i], rhs[2 * n + i]).as_vec3())
            .collect();
        x.iter().all(|p| p.is_finite()).then_some(x)
    }
}

/// `(L x)_i = x_i − mean of its neighbours`.
fn laplacian(neighbours: &[Vec<u32>], x: &[Vec3]) -> Vec<DVec3> {
    neighbours
        .iter()
        .enumerate()
        .map(|(i, nb)| {
            if nb.is_empty() {
                return DVec3::ZERO;
            }
            let mean =
                nb.iter().map(|&j| x[j as usize].as_dvec3()).sum::<DVec3>() / nb.len() as f64;
            x[i].as_dvec3() - mean
        })
        .collect()
}
