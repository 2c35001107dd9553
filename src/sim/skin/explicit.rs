//! Playback: [`Skin::step`] integrates `m x'' + γ m x' + ∇E(x) = 0` with *semi-implicit
//! (symplectic) Euler* in substeps: `v ← (v + h f(x)/m) / (1 + h γ)`, `x ← x + h v`.
//!
//! Symplectic Euler does not add energy to a linear system as long as `h ω_max < 2`, and the
//! damping term is taken implicitly so it never limits the step. `ω_max` is bounded at setup over
//! the *soft* stiffness `K₀` (edge springs in their soft phase, cross and tissue springs, each
//! spring taken isotropically, `k I ≥ k u uᵀ`, so the bound holds in every configuration): the
//! smaller of Gershgorin's bound and a power iteration on `M^{-1/2} K₀ M^{-1/2}`; substeps are
//! `step_safety` (0.8) of `2 / ω_max`. With the default parameters the stiffness covered
//! explicitly is slope ≤ 1 (edge stiffness per unit strain) on edges between −25 % and +15 %
//! strain, 0.3 on cross springs and the tissue springs' `k_n`; everything stiffer is implicit.
//!
//! What is stiffer only where the skin is strained far — an edge spring's extra slope in its stiff
//! phase, an active anti-inversion barrier — is a rank-one stiffness `c w wᵀ` on a few vertices,
//! taken implicitly on the velocity by Sherman–Morrison (linearised backward Euler for that term:
//! unconditionally stable, and it leaves the equilibrium alone). Counted in the explicit limit
//! instead, these forces, zero at rest, would shrink the substep many times over on small
//! triangles. Each substep is one pass over the springs, which is what makes a 60 Hz frame cheap.
//!
//! What stays explicit beyond `K₀` — an active barrier's curvature beyond its Gauss–Newton part,
//! the transverse stiffness of a spring stretched past ~48 %, a pull near its pole, and on slivers
//! the barrier's whole curvature, whose linearisation does not hold over a substep — shortens that
//! substep (`Skin::explicit_step_limit`, down to 1/256 of the soft one), so a model with
//! slivers plays more substeps while barriers there are active. The barrier itself measures area
//! in edge units on slivers (`SLIVER_QUALITY`), which is what keeps a slipping sliver from reading
//! as an inversion.

use glam::DVec3;

use super::state::{Skin, StepTerms, StiffTerm};

/// `step` shortens a substep for explicit stiffness (see `Skin::explicit_step_limit`) down to
/// `substep_s` over this at most, so a badly degenerate mesh slows playback but cannot stall it.
const MAX_SUBSTEP_SPLIT: f64 = 256.0;

impl Skin {
    /// `2 / ω_max` in seconds for the part of the stiffness `step` takes explicitly: explicit
    /// steps beyond it are unstable. `ω_max²` is bounded by the largest eigenvalue of `M⁻¹K₀`,
    /// `K₀` the edge springs in their soft phase, the cross springs and the tissue springs, each
    /// isotropic (see `soft_eigen_bound`), and by Gershgorin's bound on it. The stiff phase's
    /// extra slope and the anti-inversion barrier, which act only on the few springs and triangles
    /// strained that far, are taken implicitly by `step` and so do not limit the step.
    pub fn stability_limit_s(&self) -> f64 {
        let mut row = vec![0.0f64; self.x.len()];
        let soft = self.params.edge.soft_slope();
        for (n, s) in self.springs.iter().enumerate() {
            let k = if n < self.edge_springs {
                soft
            } else {
                self.params.bending_stiffness
            } * s.inv_rest;
            row[s.i as usize] += 2.0 * k;
            row[s.j as usize] += 2.0 * k;
        }
        let mut lambda: f64 = 0.0;
        for (i, r) in row.iter().enumerate() {
            let (kn, kt) = self.tissue_k[i];
            lambda = lambda.max((r + kn.max(kt)) / self.mass[i]);
        }
        // Gershgorin bounds λ_max from above for every configuration; the power iteration finds
        // it (from below, to well under the step safety margin) for the bound `K₀` itself.
        lambda = lambda.min(self.soft_eigen_bound());
        if lambda > 0.0 {
            2.0 / lambda.sqrt()
        } else {
            f64::INFINITY
        }
    }

    /// The largest eigenvalue of `M⁻¹ K₀`, `K₀` the scalar stiffness Laplacian of the soft
    /// springs (each spring `k (eᵢ − eⱼ)(eᵢ − eⱼ)ᵀ`, which bounds its 3-D block `k u uᵀ` in every
    /// direction `u`) plus the tissue springs' larger stiffness: power iteration on the symmetric
    /// `M^{-1/2} K₀ M^{-1/2}`. Its Rayleigh quotient converges from below, to within far less than
    /// the 0.8 step safety after 200 iterations, and is well under Gershgorin's bound.
    fn soft_eigen_bound(&self) -> f64 {
        let n = self.x.len();
        let soft = self.params.edge.soft_slope();
        let inv_sqrt_m: Vec<f64> = self.mass.iter().map(|m| 1.0 / m.sqrt()).collect();
        let mut v: Vec<f64> = (0..n)
            .map(|k| 1.0 + ((k * 7919) % 13) as f64 * 0.01)
            .collect();
        let mut w = vec![0.0f64; n];
        let mut lambda = 0.0;
        for _ in 0..200 {
            for (k, w) in w.iter_mut().enumerate() {
                let (kn, kt) = self.tissue_k[k];
                *w = kn.max(kt) * v[k] * inv_sqrt_m[k];
            }
            for (idx, s) in self.springs.iter().enumerate() {
                let k = if idx < self.edge_springs {
                    soft
                } else {
                    self.params.bending_stiffness
                } * s.inv_rest;
                let (i, j) = (s.i as usize, s.j as usize);
                let d = k * (v[i] * inv_sqrt_m[i] - v[j] * inv_sqrt_m[j]);
                w[i] += d;
                w[j] -= d;
            }
            for (w, m) in w.iter_mut().zip(&inv_sqrt_m) {
                *w *= m;
            }
            let norm = w.iter().map(|x| x * x).sum::<f64>().sqrt();
            let vn = v.iter().map(|x| x * x).sum::<f64>().sqrt();
            lambda = norm / vn;
            for (v, w) in v.iter_mut().zip(&w) {
                *v = w / norm;
            }
        }
        lambda
    }

    /// Advances the dynamics by `dt` seconds in substeps no longer than `substep_s`, shorter
    /// where the state meets stiffness they do not cover (see `explicit_step_limit`).
    pub fn step(&mut self, dt: f64) {
        if !(dt.is_finite() && dt > 0.0) {
            return;
        }
        let substeps = (dt / self.substep_s).ceil().max(1.0) as usize;
        let h_soft = dt / substeps as f64;
        let mut f = std::mem::take(&mut self.scratch_f);
        let mut terms = std::mem::take(&mut self.scratch_terms);
        f.resize(self.x.len(), DVec3::ZERO);
        terms.row.resize(self.x.len(), 0.0);
        let mut remaining = dt;
        let mut taken = 0usize;
        while remaining > 1e-9 * dt {
            f.iter_mut().for_each(|f| *f = DVec3::ZERO);
            terms.clear();
            self.accumulate_forces_and_stiff(&self.x, &mut f, Some(&mut terms));
            let h_limit = self.explicit_step_limit(&mut terms);
            // The last substep takes what is left; a substep a hair short of the remainder would
            // leave a sliver of a step behind.
            let mut h = h_soft.min(h_limit).max(h_soft / MAX_SUBSTEP_SPLIT);
            if h >= remaining * (1.0 - 1e-9) {
                h = remaining;
            }
            self.substep(h, &mut f, &terms.implicit);
            remaining -= h;
            taken += 1;
        }
        self.last_substeps = taken;
        self.scratch_f = f;
        self.scratch_terms = terms;
    }

    /// The substeps the last `step` took.
    pub fn last_substeps(&self) -> usize {
        self.last_substeps
    }

    /// The longest stable substep, seconds, given the explicit stiffness in `terms` beyond the
    /// soft stiffness `substep_s` is sized for (infinite when there is none). With
    /// `λ_extra = max_v Σ k / m_v` over those row sums, the symplectic-Euler limit becomes
    /// `h² (ω_max² + λ_extra) < (2 · step_safety)²`. The terms (see `accumulate_forces_and_stiff`):
    /// - an active barrier's curvature beyond its Gauss–Newton part, `coef · ∇²a` (the area is
    ///   quadratic in the corners; `∇²a` couples each corner to the other two by `½ [n₀]×`, a row
    ///   sum of `coef`). `coef` grows as `δ / √U`, many times `ω_max²` on small triangles pressed
    ///   hard; on a sliver (see `SLIVER_QUALITY`) also the Gauss–Newton part `c g gᵀ` (row sums
    ///   `c |g_k| Σ|g|`), whose linearisation does not hold there over a substep;
    /// - a spring stretched far into its stiff phase: its transverse (geometric) stiffness
    ///   `T / l` exceeds the soft `k / l₀` past about 48 % strain (row sum twice the excess);
    /// - a muscle pull close to its pole: `magnitude / distance` across the pull.
    ///
    /// Taking those explicitly at the soft substep is what made playback of such models blow up.
    fn explicit_step_limit(&self, terms: &mut StepTerms) -> f64 {
        if terms.explicit.is_empty() {
            return f64::INFINITY;
        }
        for &(v, k) in &terms.explicit {
            terms.row[v as usize] += k;
        }
        let mut lambda = 0.0f64;
        for &(v, _) in &terms.explicit {
            let v = v as usize;
            lambda = lambda.max(terms.row[v] / self.mass[v]);
            terms.row[v] = 0.0;
        }
        let omega_soft = 2.0 * self.params.step_safety / self.substep_s;
        2.0 * self.params.step_safety / (omega_soft * omega_soft + lambda).sqrt()
    }

    /// One semi-implicit Euler substep of length `h` from the forces `f` at the current positions
    /// and the stiff terms met there.
    fn substep(&mut self, h: f64, f: &mut [DVec3], stiff: &[StiffTerm]) {
        let h2 = h * h;
        let damp = 1.0 / (1.0 + h * self.params.damping_per_s);
        // The explicit velocity, kept in `f`: y = v + h f / m.
        for ((y, v), m) in f.iter_mut().zip(&self.v).zip(&self.mass) {
            *y = *v + *y * (h / m);
        }
        // The stiffness the step does not resolve explicitly, implicitly: each term
        // `c w wᵀ` turns y into (M + h² c w wᵀ)⁻¹ M y (Sherman–Morrison), the linearised
        // backward-Euler velocity for that term. Each such map shrinks y's M-norm, so any
        // number of them in any order keeps the step stable; none moves the equilibrium.
        for term in stiff {
            match *term {
                StiffTerm::Spring { i, j, u, c } => {
                    let (i, j) = (i as usize, j as usize);
                    let (wi, wj) = (1.0 / self.mass[i], 1.0 / self.mass[j]);
                    let beta = h2 * c / (1.0 + h2 * c * (wi + wj));
                    let s = beta * u.dot(f[j] - f[i]);
                    f[i] += u * (s * wi);
                    f[j] -= u * (s * wj);
                }
                StiffTerm::Contact { i, u, c } => {
                    let i = i as usize;
                    let w = 1.0 / self.mass[i];
                    let s = h2 * c / (1.0 + h2 * c * w) * u.dot(f[i]);
                    f[i] -= u * (s * w);
                }
                StiffTerm::Barrier { t, g, c } => {
                    let mut s = 0.0;
                    let mut q = 0.0;
                    for (k, g) in t.iter().zip(&g) {
                        let k = *k as usize;
                        s += g.dot(f[k]);
                        q += g.length_squared() / self.mass[k];
                    }
                    let s = s * h2 * c / (1.0 + h2 * c * q);
                    for (k, g) in t.iter().zip(&g) {
                        let k = *k as usize;
                        f[k] -= *g * (s / self.mass[k]);
                    }
                }
            }
        }
        for ((x, v), y) in self.x.iter_mut().zip(&mut self.v).zip(f.iter()) {
            *v = *y * damp;
            *x += *v * h;
        }
    }
}
