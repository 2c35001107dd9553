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
        let system = SpdSystem::with_pattern(pattern.spd.clone(), 3)?;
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
        let trace = match kept.filter(|k| k.key == key) {
            Some(kept) => {
                self.system.solve_with(&kept.factor, &mut rhs).ok()?;
                record.then(|| kept.clone())
            }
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

    /// The matrix `W + α Lᵀ S L + β BᵀB` (+ the anchor) into the system's values.
    fn assemble(&mut self, key: &SolveKey, beta: f64) {
        let pattern = &*self.pattern;
        let values = self.system.values_mut();
        values.fill(0.0);
        for (i, &stiff) in key.stiffness.iter().enumerate() {
            let s = key.alpha * stiff;
            for &(slot, coef) in &pattern.lap_terms[pattern.lap_offsets[i]..pattern.lap_offsets[i + 1]]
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
