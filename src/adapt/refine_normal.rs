//! The refined mode's normal equations (`adapt::refine`):
//! `(W + α Lᵀ S L + β BᵀB) x = W c + α Lᵀ S L r + β Bᵀ t`, on the pattern of the generic's 2-ring.
//!
//! What depends only on the generic and its six landmarks (the pattern, its ordering and symbolic
//! factorisation, where each term lands in it) is a `NormalPattern`, built once and shared; a fit's
//! `Normal` adds its reference shape and refactors the values numerically on each solve. A solve can be
//! handed the trace of the same solve of an earlier fit: where its matrix was the same (the same
//! stiffness step, stiffening and correspondence weights) the kept factor solves again, unfactored.

use std::sync::{Arc, Mutex, PoisonError};

use glam::{DVec3, Vec3};

use super::spd::{SpdError, SpdFactor, SpdPattern, SpdSystem};
use crate::geom::SurfacePoint;

/// Weight of the pull towards the previous iterate that keeps the system positive definite where
/// nothing else constrains a vertex (negligible against every other term).
const ANCHOR: f64 = 1e-6;

/// The most rank-one changes (a vertex whose correspondence weight or stiffening changed) by which a
/// kept factor is updated (Sherman–Morrison–Woodbury) instead of refactoring the matrix: each costs one
/// more column in the solve with the kept factor, and about twenty cost a refactorisation.
const MAX_UPDATE_RANK: usize = 24;

/// The pattern of the normal equations and where each term lands in it: fixed by the generic's
/// triangles and neighbours and its six landmarks.
pub struct NormalPattern {
    spd: Arc<SpdPattern>,
    triangle_count: usize,
    landmarks: [SurfacePoint; 6],
    /// Row `i` of `Lᵀ L`'s contributions: `(slot, l_ip l_iq)` for `p ≥ q` in `i`'s closed ring.
    lap_terms: Vec<(u32, f64)>,
    lap_offsets: Vec<usize>,
    diagonal: Vec<usize>,
    /// The landmarks' `(slot, b_a b_b)`.
    landmark_terms: Vec<(usize, f64)>,
}

impl NormalPattern {
    /// Analyses the pattern of the generic's 2-ring plus its landmarks' triangles.
    pub fn new(
        triangles: &[[u32; 3]],
        neighbours: &[Vec<u32>],
        landmarks: &[SurfacePoint; 6],
    ) -> Result<Self, SpdError> {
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
        let spd = SpdPattern::new(n, entries)?;
        let slot = |p: usize, q: usize| spd.slot(p, q).unwrap_or(usize::MAX);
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
        Ok(Self {
            spd: Arc::new(spd),
            triangle_count: triangles.len(),
            landmarks: *landmarks,
            lap_terms,
            lap_offsets,
            diagonal,
            landmark_terms,
        })
    }

    /// Whether this is the pattern for a skin of these sizes and these landmarks.
    pub fn is_for(&self, triangles: usize, n: usize, landmarks: &[SurfacePoint; 6]) -> bool {
        self.triangle_count == triangles && self.spd.n() == n && &self.landmarks == landmarks
    }
}

/// The `NormalPattern` of one generic, built on its first refined fit and shared by the later ones
/// (held by `Prepared`; the editor fits on a worker thread, hence the lock).
#[derive(Default)]
pub struct PatternCache(Mutex<Option<Arc<NormalPattern>>>);

impl PatternCache {
    /// The pattern for this skin and these landmarks: the kept one if it was built for them, else a new
    /// one, which is kept.
    pub fn get(
        &self,
        triangles: &[[u32; 3]],
        neighbours: &[Vec<u32>],
        landmarks: &[SurfacePoint; 6],
    ) -> Result<Arc<NormalPattern>, SpdError> {
        let mut slot = self.0.lock().unwrap_or_else(PoisonError::into_inner);
        if let Some(pattern) = slot
            .as_ref()
            .filter(|p| p.is_for(triangles.len(), neighbours.len(), landmarks))
        {
            return Ok(pattern.clone());
        }
        let pattern = Arc::new(NormalPattern::new(triangles, neighbours, landmarks)?);
        *slot = Some(pattern.clone());
        Ok(pattern)
    }
}

/// One solve's matrix, as far as it changes between solves of one generic: the stiffness `α`, the
/// stiffening `s_i` and the correspondence weights `w_i` (the landmark weight `β` is the fit's option).
#[derive(Clone, Debug, PartialEq)]
pub struct SolveKey {
    /// `α`.
    pub alpha: f64,
    /// `s_i`.
    pub stiffness: Vec<f64>,
    /// `w_i`.
    pub weights: Vec<f32>,
}

/// A solve as an earlier fit ran it: its matrix and that matrix's numeric factor.
#[derive(Clone)]
pub struct SolveTrace {
    key: SolveKey,
    factor: Arc<SpdFactor>,
}

/// The normal equations of one fit: the shared pattern and the fit's reference shape `r`.
pub struct Normal<'a> {
    pattern: Arc<NormalPattern>,
    system: SpdSystem,
    neighbours: &'a [Vec<u32>],
    triangles: &'a [[u32; 3]],
    /// `(L r)_i`.
    lap_reference: Vec<DVec3>,
}

impl<'a> Normal<'a> {
    /// The system of a fit whose affinely fitted reference shape is `reference` (aligned frame).
    pub fn new(
        pattern: Arc<NormalPattern>,
        triangles: &'a [[u32; 3]],
        neighbours: &'a [Vec<u32>],
        reference: &[Vec3],
    ) -> Result<Self, SpdError> {
        let system = SpdSystem::with_pattern(pattern.spd.clone(), 3, 3 + MAX_UPDATE_RANK)?;
        Ok(Self {
            pattern,
            system,
            neighbours,
            triangles,
            lap_reference: laplacian(neighbours, reference),
        })
    }

    /// Minimises `E(x)` for the given correspondences; `None` if the system is not positive definite.
    /// `kept`: the same solve of an earlier fit on this pattern, whose factor is reused when `key`
    /// equals its key (the answer is then the same as refactoring). With `record`, also returns this
    /// solve's trace.
    #[allow(clippy::too_many_arguments)]
    pub fn solve(
        &mut self,
        previous: &[Vec3],
        c: &[Vec3],
        key: SolveKey,
        beta: f64,
        targets: &[Vec3; 6],
        kept: Option<&SolveTrace>,
        record: bool,
    ) -> Option<(Vec<Vec3>, Option<SolveTrace>)> {
        let n = self.system.n();
        if key.weights.len() != n || key.stiffness.len() != n {
            return None;
        }
        let mut rhs = self.rhs(previous, c, &key, beta, targets);
        let reused = kept.and_then(|kept| {
            if kept.key == key {
                self.system.solve_with(&kept.factor, &mut rhs).ok()?;
            } else {
                let update = self.update(&kept.key, &key)?;
                rhs = self.solve_updated(&kept.factor, &update, &rhs)?;
            }
            Some(kept.clone())
        });
        let trace = match reused {
            Some(kept) => record.then_some(kept),
            None => {
                self.assemble(&key, beta);
                self.system.solve(&mut rhs).ok()?;
                match record {
                    true => Some(SolveTrace {
                        factor: Arc::new(self.system.factor_copy()?),
                        key,
                    }),
                    false => None,
                }
            }
        };
        let x: Vec<Vec3> = (0..n)
            .map(|i| DVec3::new(rhs[i], rhs[n + i], rhs[2 * n + i]).as_vec3())
            .collect();
        x.iter().all(|p| p.is_finite()).then_some((x, trace))
    }

    /// The change from the matrix of `from` to that of `to` as `U D Uᵀ` (columns `e_i` for a changed
    /// weight, `l_i` for a changed stiffening), if both have the same `α` and it has at most
    /// `MAX_UPDATE_RANK` columns.
    fn update(&self, from: &SolveKey, to: &SolveKey) -> Option<Update> {
        let n = self.system.n();
        if from.alpha != to.alpha || from.weights.len() != n || from.stiffness.len() != n {
            return None;
        }
        let mut update = Update::default();
        for i in 0..n {
            let dw = to.weights[i] as f64 - from.weights[i] as f64;
            if dw != 0.0 {
                update.push(vec![(i, 1.0)], dw)?;
            }
        }
        for i in 0..n {
            let ds = to.stiffness[i] - from.stiffness[i];
            let nb = &self.neighbours[i];
            if ds == 0.0 || nb.is_empty() {
                continue;
            }
            let inv = 1.0 / nb.len() as f64;
            let row = std::iter::once((i, 1.0))
                .chain(nb.iter().map(|&j| (j as usize, -inv)))
                .collect();
            update.push(row, to.alpha * ds)?;
        }
        Some(update)
    }

    /// Solves `(A + U D Uᵀ) x = rhs` with the factor of `A` (Woodbury: `x = y − Z C⁻¹ Uᵀ y` with
    /// `y = A⁻¹ rhs`, `Z = A⁻¹ U`, `C = D⁻¹ + Uᵀ Z`); `None` if `C` is singular.
    fn solve_updated(
        &mut self,
        factor: &SpdFactor,
        update: &Update,
        rhs: &[f64],
    ) -> Option<Vec<f64>> {
        let n = self.system.n();
        let k = update.scale.len();
        let mut wide = Vec::with_capacity(n * (3 + k));
        wide.extend_from_slice(rhs);
        for column in &update.columns {
            let start = wide.len();
            wide.resize(start + n, 0.0);
            for &(i, u) in column {
                wide[start + i] += u;
            }
        }
        self.system.solve_with(factor, &mut wide).ok()?;
        let (y, z) = wide.split_at(3 * n);
        let dot = |column: &[(usize, f64)], v: &[f64]| -> f64 {
            column.iter().map(|&(i, u)| u * v[i]).sum()
        };
        let mut c = vec![0.0; k * k];
        for (a, column) in update.columns.iter().enumerate() {
            for b in 0..k {
                c[a * k + b] = dot(column, &z[b * n..(b + 1) * n]);
            }
            c[a * k + a] += 1.0 / update.scale[a];
        }
        let mut r = vec![0.0; k * 3];
        for (a, column) in update.columns.iter().enumerate() {
            for d in 0..3 {
                r[a * 3 + d] = dot(column, &y[d * n..(d + 1) * n]);
            }
        }
        if !solve_dense(&mut c, k, &mut r, 3) {
            return None;
        }
        let mut x = y.to_vec();
        for b in 0..k {
            let zb = &z[b * n..(b + 1) * n];
            for d in 0..3 {
                let s = r[b * 3 + d];
                for (xi, zi) in x[d * n..(d + 1) * n].iter_mut().zip(zb) {
                    *xi -= zi * s;
                }
            }
        }
        x.iter().all(|v| v.is_finite()).then_some(x)
    }

    /// The matrix `W + α Lᵀ S L + β BᵀB` (+ the anchor) into the system's values.
    fn assemble(&mut self, key: &SolveKey, beta: f64) {
        let pattern = &*self.pattern;
        let values = self.system.values_mut();
        values.fill(0.0);
        for (i, &stiff) in key.stiffness.iter().enumerate() {
            let s = key.alpha * stiff;
            for &(slot, coef) in
                &pattern.lap_terms[pattern.lap_offsets[i]..pattern.lap_offsets[i + 1]]
            {
                if let Some(v) = values.get_mut(slot as usize) {
                    *v += s * coef;
                }
            }
        }
        for (i, &d) in pattern.diagonal.iter().enumerate() {
            if let Some(v) = values.get_mut(d) {
                *v += key.weights[i] as f64 + ANCHOR;
            }
        }
        for &(slot, coef) in &pattern.landmark_terms {
            if let Some(v) = values.get_mut(slot) {
                *v += beta * coef;
            }
        }
    }

    /// The right-hand side `W c + α Lᵀ S L r + β Bᵀ t + ANCHOR x_prev`, one column per coordinate.
    fn rhs(
        &self,
        previous: &[Vec3],
        c: &[Vec3],
        key: &SolveKey,
        beta: f64,
        targets: &[Vec3; 6],
    ) -> Vec<f64> {
        let n = self.system.n();
        let (w, alpha, stiffness) = (&key.weights, key.alpha, &key.stiffness);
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
        for (sp, &t) in self.pattern.landmarks.iter().zip(targets) {
            let Some(tri) = self.triangles.get(sp.triangle as usize) else {
                continue;
            };
            for (k, &v) in tri.iter().enumerate() {
                add(v as usize, t.as_dvec3() * (beta * sp.bary[k] as f64));
            }
        }
        rhs
    }
}

/// A low-rank change `U D Uᵀ` of the matrix: sparse columns of `U` and the diagonal of `D`.
#[derive(Default)]
struct Update {
    columns: Vec<Vec<(usize, f64)>>,
    scale: Vec<f64>,
}

impl Update {
    /// Adds a column; `None` once there are more than `MAX_UPDATE_RANK`.
    fn push(&mut self, column: Vec<(usize, f64)>, scale: f64) -> Option<()> {
        if self.scale.len() >= MAX_UPDATE_RANK {
            return None;
        }
        self.columns.push(column);
        self.scale.push(scale);
        Some(())
    }
}

/// Solves the dense `k × k` system `a` (row-major) for the `m` right-hand sides `b` (`k × m`,
/// row-major) in place, by Gaussian elimination with partial pivoting; false if `a` is singular.
fn solve_dense(a: &mut [f64], k: usize, b: &mut [f64], m: usize) -> bool {
    for col in 0..k {
        let Some(pivot) =
            (col..k).max_by(|&p, &q| a[p * k + col].abs().total_cmp(&a[q * k + col].abs()))
        else {
            return false;
        };
        let p = a[pivot * k + col];
        if !(p.abs() > 0.0 && p.is_finite()) {
            return false;
        }
        if pivot != col {
            for j in 0..k {
                a.swap(pivot * k + j, col * k + j);
            }
            for j in 0..m {
                b.swap(pivot * m + j, col * m + j);
            }
        }
        for row in col + 1..k {
            let f = a[row * k + col] / p;
            if f == 0.0 {
                continue;
            }
            for j in col..k {
                a[row * k + j] -= f * a[col * k + j];
            }
            for j in 0..m {
                b[row * m + j] -= f * b[col * m + j];
            }
        }
    }
    for col in (0..k).rev() {
        for j in 0..m {
            let mut v = b[col * m + j];
            for q in col + 1..k {
                v -= a[col * k + q] * b[q * m + j];
            }
            b[col * m + j] = v / a[col * k + col];
        }
    }
    true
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
