//! The skin's energy `E` and its force `−∇E`: edge and cross springs, tissue springs, pulls,
//! eyeball contacts and the anti-inversion barrier. The force pass also hands `explicit` the
//! stiffness its substep must take care of (`StepTerms`).

use glam::DVec3;

use super::params::{Pull, AREA_FLOOR};
use super::state::{EyeContact, Skin, StepTerms, StiffTerm, TriangleRest};
use crate::sim::law::Biphasic;

/// A pull's stiffness across its direction below this fraction of `m ω_max²` is left out of
/// `Skin::explicit_step_limit` (it is covered by the safety margin of the substep).
const PULL_STIFFNESS_NEGLIGIBLE: f64 = 0.05;

/// Contact stiffness, per unit of the edge stiffness, times the vertex's area weight: stiff enough
/// that the strongest lid pull (orbicularis oculi at full contraction) presses a vertex under
/// 0.1 % of the IOD into the eyeball, and taken implicitly in `step`, so it does not shorten it.
const EYE_CONTACT_STIFFNESS: f64 = 400.0;

impl Skin {
    /// The energy stored in the current state (edge-stiffness units × IOD).
    pub fn current_energy(&self) -> f64 {
        self.energy(&self.x)
    }

    /// An active eyeball contact at `x`: `(stiffness, depth, unit normal)`. The vertex is held on
    /// the outer side of the eyeball's tangent plane under its tissue target (which the eyelid pose
    /// turns about the centre), not outside the sphere itself: the half-space is convex, so the
    /// contact adds no minima of its own (with the sphere, playback and Newton could settle the
    /// smile's outer eye corners in different minima), and it lies outside the sphere, so the skin
    /// still never enters the eyeball.
    #[inline]
    pub(super) fn eye_contact(&self, c: &EyeContact, x: &[DVec3]) -> Option<(f64, f64, DVec3)> {
        let k = c.vertex as usize;
        let n = (self.target[k] - c.centre).normalize_or_zero();
        let depth = c.radius - n.dot(x[k] - c.centre);
        (depth > 0.0 && n != DVec3::ZERO)
            .then(|| (EYE_CONTACT_STIFFNESS * self.area_weight[k], depth, n))
    }

    /// The law of spring number `n` of `springs`.
    #[inline]
    pub(super) fn spring_law(&self, n: usize) -> Biphasic {
        if n < self.edge_springs {
            self.params.edge
        } else {
            Biphasic::linear(self.params.bending_stiffness)
        }
    }

    /// Adds −∇E(x) to `f`.
    pub(super) fn accumulate_forces(&self, x: &[DVec3], f: &mut [DVec3]) {
        self.accumulate_forces_and_stiff(x, f, None);
    }

    /// Adds −∇E(x) to `f` and, when `stiff` is given, pushes there the stiffness that
    /// `stability_limit_s` leaves out (stiff-phase springs, active barriers) for `step`.
    pub(super) fn accumulate_forces_and_stiff(
        &self,
        x: &[DVec3],
        f: &mut [DVec3],
        mut terms: Option<&mut StepTerms>,
    ) {
        let edge = self.params.edge;
        let soft = edge.soft_slope();
        let (edges, crosses) = self.springs.split_at(self.edge_springs);
        for s in edges {
            let (i, j) = (s.i as usize, s.j as usize);
            let d = x[j] - x[i];
            let l = d.length();
            if l <= 0.0 {
                continue;
            }
            let strain = (l - s.rest) * s.inv_rest;
            let force = d * (edge.tension(strain) / l);
            f[i] += force;
            f[j] -= force;
            if let Some(terms) = terms.as_deref_mut() {
                let excess = edge.slope(strain) - soft;
                if excess > 0.0 {
                    terms.implicit.push(StiffTerm::Spring {
                        i: s.i,
                        j: s.j,
                        u: d / l,
                        c: excess * s.inv_rest,
                    });
                    let transverse = edge.tension(strain) / l - soft * s.inv_rest;
                    if transverse > 0.0 {
                        terms.explicit.push((s.i, 2.0 * transverse));
                        terms.explicit.push((s.j, 2.0 * transverse));
                    }
                }
            }
        }
        let bend = self.params.bending_stiffness;
        for s in crosses {
            let (i, j) = (s.i as usize, s.j as usize);
            let d = x[j] - x[i];
            let l = d.length();
            if l <= 0.0 {
                continue;
            }
            let force = d * (bend * (l - s.rest) * s.inv_rest / l);
            f[i] += force;
            f[j] -= force;
        }
        for k in 0..x.len() {
            let (kn, kt) = self.tissue_k[k];
            let n = self.tissue_normal[k];
            let off = x[k] - self.target[k];
            let along = n * off.dot(n);
            f[k] -= along * kn + (off - along) * kt;
        }
        let omega_soft = 2.0 * self.params.step_safety / self.substep_s;
        let pull_reference = omega_soft * omega_soft;
        for p in &self.pulls {
            let k = p.vertex as usize;
            let dir = pull_vector(p, x[k]);
            let len = dir.length();
            if len > 1e-9 {
                f[k] += dir * (p.magnitude / len);
                if let Some(terms) = terms.as_deref_mut() {
                    // Only where it matters: most pulls are far from their pole.
                    let across = p.magnitude / len;
                    if across > PULL_STIFFNESS_NEGLIGIBLE * self.mass[k] * pull_reference {
                        terms.explicit.push((p.vertex, across));
                    }
                }
            }
        }
        for c in &self.eye_contacts {
            if let Some((k, depth, u)) = self.eye_contact(c, x) {
                f[c.vertex as usize] += u * (k * depth);
                if let Some(terms) = terms.as_deref_mut() {
                    terms.implicit.push(StiffTerm::Contact {
                        i: c.vertex,
                        u,
                        c: k,
                    });
                }
            }
        }
        for (t, r) in self.triangles.iter().zip(&self.triangle_rest) {
            if let Some((coef, g, _)) = self.barrier(t, r, x) {
                for (k, g) in t.iter().zip(g) {
                    f[*k as usize] += g * coef;
                }
                if let Some(terms) = terms.as_deref_mut() {
                    let c = self.barrier_curvature(r.unit);
                    terms.implicit.push(StiffTerm::Barrier { t: *t, g, c });
                    // On a sliver the area gradient turns over within a substep (the apex crosses
                    // its base line by moving its tiny altitude), so the linearised implicit term
                    // above does not hold there: the Gauss–Newton part is counted explicitly too,
                    // or playback of a model with slivers never comes to rest. Elsewhere it is not
                    // needed and would multiply the substeps under expressions that press
                    // triangles.
                    if r.unit > r.area {
                        let g_sum: f64 = g.iter().map(|g| g.length()).sum();
                        for (&k, g) in t.iter().zip(&g) {
                            terms.explicit.push((k, coef + c * g.length() * g_sum));
                        }
                    } else {
                        for &k in t {
                            terms.explicit.push((k, coef));
                        }
                    }
                }
            }
        }
    }

    /// d²E/da² of an active barrier on a triangle of barrier area unit `unit`.
    #[inline]
    pub(super) fn barrier_curvature(&self, unit: f64) -> f64 {
        2.0 * self.params.area_barrier_stiffness * unit.sqrt() / (unit * unit)
    }

    /// The anti-inversion barrier of one triangle, when active: `E = k √U δ²` with
    /// `δ = (A₀ − a) / U − (1 − AREA_FLOOR)`, `a` the area along the rest normal and `U` the area
    /// unit (`A₀`, where this is `AREA_FLOOR − a / A₀`, but for slivers, see `SLIVER_QUALITY`).
    /// Returns `−dE/da`, `da/dx` for the three corners, and `δ`.
    #[inline(always)]
    pub(super) fn barrier(
        &self,
        t: &[u32; 3],
        rest: &TriangleRest,
        x: &[DVec3],
    ) -> Option<(f64, [DVec3; 3], f64)> {
        if rest.area <= 0.0 {
            return None;
        }
        let n0 = rest.normal;
        let (a, b, c) = (x[t[0] as usize], x[t[1] as usize], x[t[2] as usize]);
        let signed = 0.5 * n0.dot((b - a).cross(c - a));
        let delta = (rest.area - signed) / rest.unit - (1.0 - AREA_FLOOR);
        if delta <= 0.0 {
            return None;
        }
        let gb = 0.5 * (c - a).cross(n0);
        let gc = 0.5 * n0.cross(b - a);
        let ga = -(gb + gc);
        let coef = 2.0 * self.params.area_barrier_stiffness * delta / rest.unit.sqrt();
        Some((coef, [ga, gb, gc], delta))
    }

    /// The energy at `x`.
    pub(super) fn energy(&self, x: &[DVec3]) -> f64 {
        let mut e = 0.0;
        for (n, s) in self.springs.iter().enumerate() {
            let l = (x[s.j as usize] - x[s.i as usize]).length();
            // Per unit of the strain's length (`1 / inv_rest`), so that −∇E is the force.
            e += self.spring_law(n).energy_density((l - s.rest) * s.inv_rest) / s.inv_rest;
        }
        for (k, x) in x.iter().enumerate() {
            let (kn, kt) = self.tissue_k[k];
            let n = self.tissue_normal[k];
            let off = *x - self.target[k];
            let a = off.dot(n);
            e += 0.5 * (kn * a * a + kt * (off.length_squared() - a * a));
        }
        for p in &self.pulls {
            e += p.magnitude * pull_vector(p, x[p.vertex as usize]).length();
        }
        for (t, r) in self.triangles.iter().zip(&self.triangle_rest) {
            if let Some((_, _, delta)) = self.barrier(t, r, x) {
                e += self.params.area_barrier_stiffness * r.unit.sqrt() * delta * delta;
            }
        }
        for c in &self.eye_contacts {
            if let Some((k, depth, _)) = self.eye_contact(c, x) {
                e += 0.5 * k * depth * depth;
            }
        }
        e
    }
}

/// The vector from the vertex at `x` to the pull's point, within the pull's plane if it has one.
#[inline]
pub(super) fn pull_vector(p: &Pull, x: DVec3) -> DVec3 {
    let d = p.toward - x;
    match p.plane_normal {
        Some(n) => d - n * d.dot(n),
        None => d,
    }
}

#[cfg(test)]
mod tests {
    use glam::DVec3;

    use super::super::fixture::skin;
    use super::super::params::Pull;

    #[test]
    fn forces_are_the_negative_energy_gradient() {
        let mut s = skin();
        s.set_pulls(vec![Pull {
            vertex: 40,
            toward: DVec3::new(0.5, 0.5, 1.0),
            magnitude: 0.3,
            plane_normal: None,
        }]);
        let mut x = s.rest.clone();
        for (k, p) in x.iter_mut().enumerate() {
            *p += DVec3::new((k as f64 * 0.7).sin(), (k as f64 * 1.3).cos(), 0.3) * 0.02;
        }
        let mut f = vec![DVec3::ZERO; x.len()];
        s.accumulate_forces(&x, &mut f);
        for k in [0usize, 40, 41, 80] {
            for axis in 0..3 {
                let h = 1e-6;
                let mut xp = x.clone();
                let mut xm = x.clone();
                xp[k][axis] += h;
                xm[k][axis] -= h;
                let numeric = -(s.energy(&xp) - s.energy(&xm)) / (2.0 * h);
                assert!(
                    (numeric - f[k][axis]).abs() < 1e-5 * (1.0 + numeric.abs()),
                    "vertex {k} axis {axis}: {numeric} vs {}",
                    f[k][axis]
                );
            }
        }
    }
}
