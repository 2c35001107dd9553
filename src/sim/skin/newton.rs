//! Statics: [`Skin::solve_equilibrium`] minimises `E` directly with Newton's method. Each
//! iteration solves `H d = f` by block-Jacobi-preconditioned conjugate gradients (`cg`); should
//! compressed springs make `H` indefinite (CG meets negative curvature), a Levenberg–Marquardt
//! shift `μ·diag(H)` is raised until it is not, so Newton heads for a minimum, never a saddle, and
//! is lowered again after each step. Then it backtracks on `E` (Armijo). Every iterate lowers the
//! energy, so the solver cannot blow up whatever the muscle forces, and it converges
//! quadratically near the rest state the dynamics would reach.
//!
//! The Newton path is sensitive to rounding (reordering the same solver changes its iteration
//! count severalfold), and on paper-method adapted models a changed path can end in a
//! neighbouring minimum among the chin's slivers (the playback test of `tests/sim_adapted.rs`
//! notices), so a change to the solver must be judged on that test, not on the benchmark
//! (`cargo bench --bench sim_expressions`) alone.

use glam::DVec3;

use super::cg::CgScratch;
use super::hessian::Hessian;
use super::state::Skin;

/// The conjugate-gradient tolerance (relative residual) of each Newton iteration lies in this range
/// (see `solve_equilibrium`).
const CG_TOLERANCE_MIN: f64 = 1e-4;
const CG_TOLERANCE_MAX: f64 = 0.1;

/// The forcing term of inexact Newton (Eisenstat & Walker 1996): the relative residual each Newton
/// iteration asks of CG. Far from the minimum a rough direction is as good as an exact one; near it
/// the tolerance tightens in step with the force, which keeps the convergence fast.
///
/// While the path is still being chosen (the force above a tenth of where it started, or the
/// Hessian shifted because compressed springs made it indefinite) the tolerance is the force
/// relative to its first value: which of the neighbouring minima of a sliver the iteration ends in
/// depends on this part of the path, and the adapted playback test holds the result to it. After
/// that it is Eisenstat–Walker's choice 2, `0.9 (‖f_k‖ / ‖f_k-1‖)²` with their safeguard, which asks
/// for less where Newton is converging well.
#[derive(Clone, Copy, Debug, Default)]
struct Forcing {
    /// The force norms of the first and of the previous iteration (none before the first).
    norms: Option<(f64, f64)>,
    /// The previous iteration's tolerance.
    previous: f64,
}

impl Forcing {
    /// The tolerance for the iteration whose force has L2 norm `norm`; `shifted` while the Hessian
    /// carries a Levenberg–Marquardt shift.
    fn next(&mut self, norm: f64, shifted: bool) -> f64 {
        let (first, previous) = self.norms.unwrap_or((norm, 0.0));
        let eta = match () {
            _ if first <= 0.0 => CG_TOLERANCE_MIN,
            _ if !shifted && previous > 0.0 && norm / first <= CG_TOLERANCE_MAX => {
                let mut eta = 0.9 * (norm / previous).powi(2);
                let guard = 0.9 * self.previous * self.previous;
                if guard > 0.1 {
                    eta = eta.max(guard);
                }
                eta
            }
            _ => norm / first,
        };
        let eta = eta.clamp(CG_TOLERANCE_MIN, CG_TOLERANCE_MAX);
        self.norms = Some((first, norm));
        self.previous = eta;
        eta
    }
}

/// What `Skin::solve_equilibrium` did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EquilibriumReport {
    /// Newton iterations used.
    pub iterations: usize,
    /// Conjugate-gradient iterations over all Newton iterations.
    pub cg_iterations: usize,
    /// Largest vertex move of the last iteration, in model units.
    pub last_step: f32,
    /// Largest remaining force on a vertex, in units of the edge stiffness.
    pub residual_force: f64,
    /// True when `last_step` fell under the tolerance.
    pub converged: bool,
}

impl Skin {
    /// Minimises the energy from the current positions (Newton + PCG, see the module doc) and
    /// leaves the skin at rest there.
    pub fn solve_equilibrium(&mut self) -> EquilibriumReport {
        let n = self.x.len();
        let mut f = vec![DVec3::ZERO; n];
        let mut d = vec![DVec3::ZERO; n];
        let mut trial = vec![DVec3::ZERO; n];
        let mut hessian = Hessian::new(n, &self.springs);
        let mut cg = CgScratch::default();
        let mut report = EquilibriumReport {
            iterations: 0,
            cg_iterations: 0,
            last_step: 0.0,
            residual_force: 0.0,
            converged: false,
        };
        let mut energy = self.energy(&self.x);
        if !energy.is_finite() {
            // A state already blown up (non-finite positions) is no minimum: say so rather than
            // let the line search's "no decrease possible" report it as converged.
            report.residual_force = f64::INFINITY;
            return report;
        }
        let mut shift = 0.0f64;
        let mut forcing_term = Forcing::default();
        for iteration in 0..self.params.max_newton_iterations {
            f.iter_mut().for_each(|f| *f = DVec3::ZERO);
            self.accumulate_forces(&self.x, &mut f);
            report.residual_force = f.iter().map(|f| f.length()).fold(0.0, f64::max);
            let norm = f.iter().map(|f| f.length_squared()).sum::<f64>().sqrt();
            let forcing = forcing_term.next(norm, shift > 0.0);
            report.iterations = iteration;
            if report.residual_force < 1e-12 {
                report.converged = true;
                report.last_step = 0.0;
                break;
            }
            self.build_hessian(&self.x, &mut hessian);
            // Levenberg–Marquardt: where compressed springs make H indefinite (CG meets negative
            // curvature) Newton would head for a saddle, a buckled sheet balanced on edge; the
            // shift H + μ·diag(H) is raised until the system is positive definite, and lowered
            // again after each good step so the iteration ends as plain Newton.
            loop {
                hessian.set_shift(shift);
                let (used, positive) =
                    hessian.solve(&f, &mut d, forcing, self.params.max_cg_iterations, &mut cg);
                report.cg_iterations += used;
                if positive || shift > 1e6 {
                    break;
                }
                shift = (shift * 4.0).max(1e-3);
            }
            shift *= 0.25;
            if shift < 1e-6 {
                shift = 0.0;
            }
            // Backtracking line search on the energy (Armijo); CG from zero with a positive
            // definite preconditioner always returns a descent direction.
            let slope: f64 = f.iter().zip(&d).map(|(f, d)| f.dot(*d)).sum();
            let mut alpha = 1.0;
            let mut accepted = false;
            for _ in 0..30 {
                for k in 0..n {
                    trial[k] = self.x[k] + d[k] * alpha;
                }
                let e = self.energy(&trial);
                if e.is_finite() && e <= energy - 1e-4 * alpha * slope.max(0.0) {
                    energy = e;
                    accepted = true;
                    break;
                }
                alpha *= 0.5;
            }
            if !accepted {
                // No decrease possible along d: we are at the minimum to rounding precision.
                report.converged = true;
                report.last_step = 0.0;
                break;
            }
            std::mem::swap(&mut self.x, &mut trial);
            let step = d.iter().map(|d| d.length()).fold(0.0, f64::max) * alpha;
            report.last_step = (step * self.frame.length) as f32;
            report.iterations = iteration + 1;
            if step < self.params.equilibrium_tolerance {
                report.converged = true;
                break;
            }
        }
        self.v.iter_mut().for_each(|v| *v = DVec3::ZERO);
        f.iter_mut().for_each(|f| *f = DVec3::ZERO);
        self.accumulate_forces(&self.x, &mut f);
        report.residual_force = f.iter().map(|f| f.length()).fold(0.0, f64::max);
        report
    }
}

#[cfg(test)]
mod tests {
    use glam::{DVec3, Vec3};

    use super::super::fixture::skin;
    use super::super::params::Pull;

    #[test]
    fn dynamics_and_statics_agree_on_the_equilibrium() {
        let mut a = skin();
        let pull = Pull {
            vertex: 40,
            toward: DVec3::new(0.0, 3.0, 0.0),
            magnitude: 0.05,
            plane_normal: None,
        };
        a.set_pulls(vec![pull]);
        let mut b = a.clone();
        let report = a.solve_equilibrium();
        assert!(report.converged, "{report:?}");
        for _ in 0..600 {
            b.step(1.0 / 60.0);
        }
        let moved = (a.x[40] - a.rest[40]).length();
        assert!(moved > 1e-3, "the pull did not move the skin");
        let diff =
            a.x.iter()
                .zip(&b.x)
                .map(|(p, q)| (*p - *q).length())
                .fold(0.0, f64::max);
        assert!(
            diff < 1e-3 * moved.max(1e-3) + 1e-6,
            "dynamics ended {diff} from the statics"
        );
        assert!(
            a.x[40].y > a.rest[40].y,
            "pulled upward, moved {:?}",
            a.x[40] - a.rest[40]
        );
    }

    #[test]
    fn a_blown_up_state_is_not_reported_as_converged() {
        let mut s = skin();
        let mut p = s.positions();
        p[40] = Vec3::splat(f32::NAN);
        s.set_positions(&p);
        let report = s.solve_equilibrium();
        assert!(!report.converged, "{report:?}");
    }
}
