//! The refined mode (beyond the paper): starting from §3.3's result, regularised closest-point
//! iterations fix what the cylindrical projection gets wrong where the surface turns away from the
//! cylinder's rays (sides of the nose, nostrils, under the chin, the lip seam, eyelids).
//!
//! Each iteration minimises, over the skin positions `x` (aligned frame),
//!
//! `Σ w_i |x_i − c_i|² + λ Σ λ_i |(L x)_i − δ_i|² + μ Σ_k |B_k x − t_k|²`
//!
//! - `c_i`: the closest scan point to `x_i`, kept (`w_i = 1`) when it is within `max_distance_iod` × IOD
//!   and the scan's normal there agrees with the skin's (`normal_cos_min`), else `w_i = 0`; vertices on
//!   the eye-opening and mouth loops are masked (`w_i = 0`), since behind them lie the eyeball and the
//!   lips' seam, not skin they should stick to;
//! - `L`: the uniform graph Laplacian; `δ = L x_global` keeps the generic's mesh structure (its edge flow
//!   and spacing), so vertices do not bunch or fold while they slide onto the surface;
//! - `B_k x = t_k`: the six landmarks stay on their targets (weight `μ`);
//! - `λ` falls geometrically from `smoothness_start` to `smoothness_end`; `λ_i` starts at 1 and is raised
//!   around triangles that flipped (fold-over repair) before a final solve.
//!
//! The normal equations `(W + λ Lᵀ Λ L + μ BᵀB) x = W c + λ Lᵀ Λ δ + μ Bᵀ t` are SPD and solved by
//! conjugate gradients, warm-started from the previous iterate.

use glam::Vec3;

use super::control::{Cancelled, Control};
use super::fill::conjugate_gradient;
use super::global::Affine;
use crate::geom::bvh::MeshBvh;
use crate::geom::quality::flipped_triangle_ids;
use crate::geom::{SurfacePoint, TriMesh};
use crate::io::rig::Regions;

/// The largest factor fold-over repair raises a vertex's structure weight by.
const MAX_STIFFENING: f32 = 1e4;

/// Parameters of the refined mode.
#[derive(Clone, Debug, PartialEq)]
pub struct RefineOptions {
    /// Closest-point iterations.
    pub iterations: usize,
    /// `λ` of the first iteration.
    pub smoothness_start: f32,
    /// `λ` of the last iteration.
    pub smoothness_end: f32,
    /// `μ`, the landmarks' weight.
    pub landmark_weight: f32,
    /// Correspondences farther than this × IOD are dropped.
    pub max_distance_iod: f32,
    /// Correspondences whose scan normal makes a cosine below this with the skin normal are dropped.
    pub normal_cos_min: f32,
    /// Rounds of fold-over repair at most.
    pub repair_rounds: usize,
}

impl Default for RefineOptions {
    fn default() -> Self {
        Self {
            iterations: 8,
            smoothness_start: 1.0,
            smoothness_end: 0.02,
            landmark_weight: 10.0,
            max_distance_iod: 0.15,
            normal_cos_min: 0.3,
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

/// Refines `local` (the paper's result, aligned frame) onto `scan`. `bvh` is the scan's, in scan
/// coordinates; `scan_from_aligned` is rigid. Checks `control` before each iteration.
#[allow(clippy::too_many_arguments)]
pub fn refine(
    control: &RefineControl<'_>,
    options: &RefineOptions,
    scan: &TriMesh,
    bvh: &MeshBvh,
    scan_from_aligned: &Affine,
    triangles: &[[u32; 3]],
    neighbours: &[Vec<u32>],
    global: &[Vec3],
    local: &[Vec3],
    regions: &Regions,
    landmarks: &[SurfacePoint; 6],
    targets: &[Vec3; 6],
) -> Result<Vec<Vec3>, Cancelled> {
    let n = local.len();
    let aligned_from_scan = scan_from_aligned.inverse().unwrap_or(Affine::IDENTITY);
    let iod = ((targets[2] + targets[3]) * 0.5 - (targets[0] + targets[1]) * 0.5).length();
    let max_distance = options.max_distance_iod * iod;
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
    let system = System {
        triangles,
        neighbours,
        landmarks,
        delta: laplacian(neighbours, global),
    };
    // Where the cylindrical projection folded the skin, start from a harmonic fill of the displacement
    // instead: closest points of a folded vertex lie on the fold and would keep it.
    let mut x = unfold_start(triangles, neighbours, global, local);
    let mut lambda_i = vec![1.0f32; n];
    let mut weights = vec![0.0f32; n];
    let mut closest = vec![Vec3::ZERO; n];
    let steps = options.iterations.max(1);
    let ratio =
        (options.smoothness_end / options.smoothness_start).powf(1.0 / (steps.max(2) - 1) as f32);
    let mut lambda = options.smoothness_start;
    let rounds = steps + options.repair_rounds;
    let report = |round: usize| {
        let f = round as f32 / rounds.max(1) as f32;
        control
            .control
            .report(control.from + (control.to - control.from) * f, "refine");
    };
    for step in 0..steps {
        control.control.check()?;
        report(step);
        correspondences(
            scan,
            bvh,
            scan_from_aligned,
            &aligned_from_scan,
            triangles,
            &x,
            &masked,
            max_distance,
            options.normal_cos_min,
            &mut weights,
            &mut closest,
        );
        x = system.solve(
            &x,
            &weights,
            &closest,
            lambda,
            &lambda_i,
            options.landmark_weight,
            targets,
        );
        lambda *= ratio;
    }
    lambda /= ratio;
    // Fold-over repair: stiffen the structure term around flipped triangles and solve again.
    for round in 0..options.repair_rounds {
        control.control.check()?;
        report(steps + round);
        let flipped: Vec<usize> = flipped_triangle_ids(triangles, global, &x).collect();
        if flipped.is_empty() {
            break;
        }
        // Each vertex of a flipped triangle and its ring stiffen once per round, boundedly: repeated
        // multiplication per adjacent flip overflowed to infinity on scans with many folds.
        let mut stiffen = vec![1.0f32; n];
        for t in flipped {
            for &v in &triangles[t] {
                stiffen[v as usize] = 8.0;
                for &w in &neighbours[v as usize] {
                    stiffen[w as usize] = stiffen[w as usize].max(2.0);
                }
            }
        }
        for (i, (l, s)) in lambda_i.iter_mut().zip(&stiffen).enumerate() {
            *l = (*l * s).min(MAX_STIFFENING);
            // A folded vertex's closest point lies on the fold: let structure alone place it.
            if *s > 1.0 {
                weights[i] = 0.0;
            }
        }
        x = system.solve(
            &x,
            &weights,
            &closest,
            lambda,
            &lambda_i,
            options.landmark_weight,
            targets,
        );
    }
    Ok(x)
}

#[allow(clippy::too_many_arguments)]
fn correspondences(
    scan: &TriMesh,
    bvh: &MeshBvh,
    scan_from_aligned: &Affine,
    aligned_from_scan: &Affine,
    triangles: &[[u32; 3]],
    x: &[Vec3],
    masked: &[bool],
    max_distance: f32,
    normal_cos_min: f32,
    weights: &mut [f32],
    closest: &mut [Vec3],
) {
    let mut normals = vec![Vec3::ZERO; x.len()];
    for t in triangles {
        let (a, b, c) = (x[t[0] as usize], x[t[1] as usize], x[t[2] as usize]);
        let n = (b - a).cross(c - a);
        for &v in t {
            normals[v as usize] += n;
        }
    }
    for i in 0..x.len() {
        weights[i] = 0.0;
        closest[i] = x[i];
        if masked[i] {
            continue;
        }
        let Some(hit) = bvh.closest_point_within(scan_from_aligned.point(x[i]), max_distance)
        else {
            continue;
        };
        let scan_normal = aligned_from_scan
            .vector(scan.triangle_normal_scaled(hit.triangle as usize))
            .normalize_or_zero();
        if scan_normal.dot(normals[i].normalize_or_zero()) < normal_cos_min {
            continue;
        }
        weights[i] = 1.0;
        closest[i] = aligned_from_scan.point(hit.point);
    }
}

/// `local`, except that the vertices of triangles that flipped from `global` (and their ring) take a
/// harmonic fill of the displacement from the rest.
fn unfold_start(
    triangles: &[[u32; 3]],
    neighbours: &[Vec<u32>],
    global: &[Vec3],
    local: &[Vec3],
) -> Vec<Vec3> {
    let mut known = vec![true; local.len()];
    for t in flipped_triangle_ids(triangles, global, local) {
        for &v in &triangles[t] {
            known[v as usize] = false;
            for &w in &neighbours[v as usize] {
                known[w as usize] = false;
            }
        }
    }
    let mut displacement: Vec<Vec3> = local.iter().zip(global).map(|(l, g)| *l - *g).collect();
    super::fill::harmonic_fill(neighbours, &known, &mut displacement);
    global
        .iter()
        .zip(&displacement)
        .map(|(g, d)| *g + *d)
        .collect()
}

/// `(L x)_i = x_i − mean of its neighbours`.
fn laplacian(neighbours: &[Vec<u32>], x: &[Vec3]) -> Vec<Vec3> {
    neighbours
        .iter()
        .enumerate()
        .map(|(i, nb)| {
            if nb.is_empty() {
                return Vec3::ZERO;
            }
            let mean = nb.iter().map(|&j| x[j as usize]).sum::<Vec3>() / nb.len() as f32;
            x[i] - mean
        })
        .collect()
}

struct System<'a> {
    triangles: &'a [[u32; 3]],
    neighbours: &'a [Vec<u32>],
    landmarks: &'a [SurfacePoint; 6],
    delta: Vec<Vec3>,
}

impl System<'_> {
    /// One solve of the normal equations, warm-started at `x0`.
    #[allow(clippy::too_many_arguments)]
    fn solve(
        &self,
        x0: &[Vec3],
        w: &[f32],
        c: &[Vec3],
        lambda: f32,
        lambda_i: &[f32],
        mu: f32,
        targets: &[Vec3; 6],
    ) -> Vec<Vec3> {
        let n = x0.len();
        let to64 = |v: Vec3| [v.x as f64, v.y as f64, v.z as f64];
        let lam: Vec<f64> = lambda_i.iter().map(|&l| (l * lambda) as f64).collect();
        let apply = |x: &[[f64; 3]], out: &mut [[f64; 3]]| {
            // Lᵀ Λ L x.
            let lx = lap64(self.neighbours, x);
            let scaled: Vec<[f64; 3]> = lx
                .iter()
                .zip(&lam)
                .map(|(v, l)| [v[0] * l, v[1] * l, v[2] * l])
                .collect();
            lap64_transpose(self.neighbours, &scaled, out);
            for i in 0..n {
                let wi = w[i] as f64;
                for k in 0..3 {
                    out[i][k] += wi * x[i][k];
                }
            }
            // μ BᵀB x.
            for sp in self.landmarks {
                let tri = self.triangles[sp.triangle as usize];
                let mut bx = [0.0; 3];
                for (j, &v) in tri.iter().enumerate() {
                    for k in 0..3 {
                        bx[k] += sp.bary[j] as f64 * x[v as usize][k];
                    }
                }
                for (j, &v) in tri.iter().enumerate() {
                    for k in 0..3 {
                        out[v as usize][k] += mu as f64 * sp.bary[j] as f64 * bx[k];
                    }
                }
            }
        };
        // Right-hand side: W c + λ Lᵀ Λ δ + μ Bᵀ t.
        let delta: Vec<[f64; 3]> = self
            .delta
            .iter()
            .zip(&lam)
            .map(|(d, l)| [d.x as f64 * l, d.y as f64 * l, d.z as f64 * l])
            .collect();
        let mut rhs = vec![[0.0; 3]; n];
        lap64_transpose(self.neighbours, &delta, &mut rhs);
        for i in 0..n {
            let wc = to64(c[i]);
            for k in 0..3 {
                rhs[i][k] += w[i] as f64 * wc[k];
            }
        }
        for (sp, t) in self.landmarks.iter().zip(targets) {
            let tri = self.triangles[sp.triangle as usize];
            let t = to64(*t);
            for (j, &v) in tri.iter().enumerate() {
                for k in 0..3 {
                    rhs[v as usize][k] += mu as f64 * sp.bary[j] as f64 * t[k];
                }
            }
        }
        // Warm start: solve A Δ = rhs − A x0.
        let x0_64: Vec<[f64; 3]> = x0.iter().map(|&v| to64(v)).collect();
        let mut ax0 = vec![[0.0; 3]; n];
        apply(&x0_64, &mut ax0);
        let residual: Vec<[f64; 3]> = rhs
            .iter()
            .zip(&ax0)
            .map(|(r, a)| [r[0] - a[0], r[1] - a[1], r[2] - a[2]])
            .collect();
        let dx = conjugate_gradient(apply, &residual, 1e-7, 1500);
        x0_64
            .iter()
            .zip(&dx)
            .map(|(x, d)| {
                Vec3::new(
                    (x[0] + d[0]) as f32,
                    (x[1] + d[1]) as f32,
                    (x[2] + d[2]) as f32,
                )
            })
            .collect()
    }
}

fn lap64(neighbours: &[Vec<u32>], x: &[[f64; 3]]) -> Vec<[f64; 3]> {
    neighbours
        .iter()
        .enumerate()
        .map(|(i, nb)| {
            if nb.is_empty() {
                return [0.0; 3];
            }
            let inv = 1.0 / nb.len() as f64;
            let mut v = x[i];
            for &j in nb {
                for k in 0..3 {
                    v[k] -= x[j as usize][k] * inv;
                }
            }
            v
        })
        .collect()
}

fn lap64_transpose(neighbours: &[Vec<u32>], y: &[[f64; 3]], out: &mut [[f64; 3]]) {
    out.copy_from_slice(y);
    for (i, nb) in neighbours.iter().enumerate() {
        if nb.is_empty() {
            continue;
        }
        let inv = 1.0 / nb.len() as f64;
        for &j in nb {
            for k in 0..3 {
                out[j as usize][k] -= y[i][k] * inv;
            }
        }
    }
}
