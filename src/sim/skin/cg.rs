//! The linear solve of each Newton iteration: `H d = f` by block-Jacobi-preconditioned conjugate
//! gradients, to the inexact-Newton tolerance `newton` asks for, reporting negative curvature so
//! that `newton` can raise its Levenberg–Marquardt shift.

use glam::DVec3;

use super::hessian::Hessian;

/// Conjugate-gradient scratch (kept across Newton iterations so `Hessian::solve` does not
/// allocate): residual, preconditioned residual, direction, `H p`.
#[derive(Default)]
pub(super) struct CgScratch {
    r: Vec<DVec3>,
    z: Vec<DVec3>,
    p: Vec<DVec3>,
    hp: Vec<DVec3>,
}

impl Hessian {
    /// Solves `H d = rhs` by preconditioned conjugate gradients to a relative residual of
    /// `tolerance` (inexact Newton: the line search covers the rest). Returns the iterations used
    /// and false when it met a direction of negative curvature (then `d` is what it had so far).
    /// The vector updates and dot products are fused into two passes an iteration besides the
    /// product, each summing in the same order as separate passes would.
    pub(super) fn solve(
        &self,
        rhs: &[DVec3],
        d: &mut [DVec3],
        tolerance: f64,
        max_iterations: usize,
        scratch: &mut CgScratch,
    ) -> (usize, bool) {
        let n = rhs.len();
        let CgScratch { r, z, p, hp } = scratch;
        d.iter_mut().for_each(|d| *d = DVec3::ZERO);
        r.clear();
        r.extend_from_slice(rhs);
        z.clear();
        z.extend(r.iter().zip(&self.diag_inv).map(|(r, m)| *m * *r));
        p.clear();
        p.extend_from_slice(z);
        // One element of padding (see `Hessian::apply_dot`).
        p.push(DVec3::ZERO);
        hp.resize(n, DVec3::ZERO);
        let (r, z, p, hp) = (&mut r[..n], &mut z[..n], &mut p[..n + 1], &mut hp[..n]);
        let (d, diag_inv) = (&mut d[..n], &self.diag_inv[..n]);
        let dot = |a: &[DVec3], b: &[DVec3]| a.iter().zip(b).map(|(a, b)| a.dot(*b)).sum::<f64>();
        let mut rz = dot(r, z);
        let r0 = dot(r, r).sqrt();
        if r0 == 0.0 {
            return (0, true);
        }
        for it in 0..max_iterations {
            let php = self.apply_dot(p, hp);
            if php <= 0.0 || !php.is_finite() {
                // Negative curvature: keep what was solved so far, or the preconditioned
                // gradient if nothing was (still a descent direction for the line search).
                if it == 0 {
                    d.copy_from_slice(&p[..n]);
                }
                return (it, false);
            }
            let alpha = rz / php;
            let (mut rr, mut rz_new) = (-0.0, -0.0);
            for k in 0..n {
                d[k] += p[k] * alpha;
                let rk = r[k] - hp[k] * alpha;
                r[k] = rk;
                rr += rk.dot(rk);
                let zk = diag_inv[k] * rk;
                z[k] = zk;
                rz_new += rk.dot(zk);
            }
            if rr.sqrt() < tolerance * r0 {
                return (it + 1, true);
            }
            let beta = rz_new / rz;
            rz = rz_new;
            for k in 0..n {
                p[k] = z[k] + p[k] * beta;
            }
        }
        (max_iterations, true)
    }
}
