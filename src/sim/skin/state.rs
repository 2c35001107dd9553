//! The `Skin` itself: its state (rest shape, positions, velocities, masses, springs, tissue
//! anchors, pulls, eyeball contacts), the per-element data the phases share, and the read-only
//! accessors. Imports only `params`; the phase files (`build`, `inputs`, `forces`, `explicit`,
//! `hessian`, `newton`) add their `impl Skin` blocks on top of it.

use glam::{DVec3, Vec3};

use super::params::{Pull, SimFrame, SkinParams};

/// The mass–spring skin. See the module documentation for the model and the integrators.
#[derive(Clone, Debug)]
pub struct Skin {
    pub(super) frame: SimFrame,
    pub(super) params: SkinParams,
    pub(super) triangles: Vec<[u32; 3]>,
    pub(super) rest: Vec<DVec3>,
    pub(super) x: Vec<DVec3>,
    pub(super) v: Vec<DVec3>,
    pub(super) mass: Vec<f64>,
    /// Lumped area over the mean lumped area (mean 1): muscle force density → force.
    pub(super) area_weight: Vec<f64>,
    pub(super) springs: Vec<Spring>,
    /// The first cross spring in `springs`.
    pub(super) edge_springs: usize,
    /// Tissue anchor direction at rest (unit), per vertex.
    pub(super) tissue_normal_rest: Vec<DVec3>,
    /// Normal and tangential tissue stiffness (force per displacement), per vertex.
    pub(super) tissue_k: Vec<(f64, f64)>,
    /// Current tissue targets (rest positions moved by the jaw and eyelid pose) and directions.
    pub(super) target: Vec<DVec3>,
    pub(super) tissue_normal: Vec<DVec3>,
    pub(super) pulls: Vec<Pull>,
    /// Rest shape per triangle, for the anti-inversion barrier.
    pub(super) triangle_rest: Vec<TriangleRest>,
    /// The vertices held outside the eyeballs (see `set_eyeballs`).
    pub(super) eye_contacts: Vec<EyeContact>,
    pub(super) substep_s: f64,
    /// Scratch of `step` (kept so the step loop does not allocate): forces and stiff terms.
    pub(super) scratch_f: Vec<DVec3>,
    pub(super) scratch_terms: StepTerms,
    pub(super) last_substeps: usize,
}

/// One spring between two skin vertices. Edge springs come first in `Skin::springs`, then the
/// cross springs (from `Skin::edge_springs` on), so the force loops need no per-spring branch.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Spring {
    pub(super) i: u32,
    pub(super) j: u32,
    pub(super) rest: f64,
    /// `1 / l_ref`: strain is `(l − rest) / l_ref`, `l_ref` the reference's rest length in this
    /// skin's units (`rest` itself on a generic; see `build::reference_scale`). Stored inverted so
    /// the step loop multiplies instead of dividing.
    pub(super) inv_rest: f64,
}

impl Spring {
    /// The spring between `i` and `j`, at rest in `rest`, its strain measured against `reference`
    /// (whose lengths times `scale` are this skin's units).
    pub(super) fn new(i: u32, j: u32, rest: &[DVec3], reference: &[DVec3], scale: f64) -> Self {
        let l = (rest[i as usize] - rest[j as usize]).length();
        let l_ref = (reference[i as usize] - reference[j as usize]).length() * scale;
        Self {
            i,
            j,
            rest: l,
            inv_rest: if l_ref > 0.0 { 1.0 / l_ref } else { 0.0 },
        }
    }
}

/// What the anti-inversion barrier needs of one triangle's rest shape.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct TriangleRest {
    /// Unit rest normal (zero for a degenerate triangle, which gets no barrier).
    pub(super) normal: DVec3,
    /// Rest area `A₀`.
    pub(super) area: f64,
    /// The area unit of the barrier, `max(A₀, SLIVER_QUALITY · A_eq)` (see `SLIVER_QUALITY`).
    pub(super) unit: f64,
}

/// One vertex held outside an eyeball: it stays on the outer side of the plane `radius` from
/// `centre` (simulation coordinates) across the direction to its posed tissue target (see
/// `Skin::eye_contact`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct EyeContact {
    pub(super) vertex: u32,
    pub(super) centre: DVec3,
    pub(super) radius: f64,
}

/// A stiffness met during a substep that the stability limit does not cover and that `Skin::step`
/// therefore takes implicitly: `c · w wᵀ` with `w` the gradient of a scalar over a few vertices.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum StiffTerm {
    /// A spring in its stiff phase: the slope beyond the soft one, along the unit `u` from i to j.
    Spring { i: u32, j: u32, u: DVec3, c: f64 },
    /// An active anti-inversion barrier: its Gauss–Newton curvature and the area gradient at
    /// each corner.
    Barrier { t: [u32; 3], g: [DVec3; 3], c: f64 },
    /// A vertex pressing on an eyeball: the contact stiffness along the tangent plane's unit
    /// normal `u`.
    Contact { i: u32, u: DVec3, c: f64 },
}

/// What one force evaluation of `Skin::step` meets beyond the soft stiffness its substep is sized
/// for: the terms it takes implicitly, and the stiffness it must take explicitly (which shortens
/// the substep, see `Skin::explicit_step_limit`).
#[derive(Clone, Debug, Default)]
pub(super) struct StepTerms {
    pub(super) implicit: Vec<StiffTerm>,
    /// `(vertex, stiffness)`: a Gershgorin row-sum contribution to the explicit stiffness at
    /// `vertex` beyond what `stability_limit_s` covers.
    pub(super) explicit: Vec<(u32, f64)>,
    /// Per-vertex sums of `explicit`, all zero between calls.
    pub(super) row: Vec<f64>,
}

impl StepTerms {
    pub(super) fn clear(&mut self) {
        self.implicit.clear();
        self.explicit.clear();
    }
}

impl Skin {
    /// The frame between model and simulation coordinates.
    pub fn frame(&self) -> SimFrame {
        self.frame
    }

    /// The parameters in use.
    pub fn params(&self) -> &SkinParams {
        &self.params
    }

    /// Number of skin vertices.
    pub fn vertex_count(&self) -> usize {
        self.x.len()
    }

    /// Number of springs (edge plus cross).
    pub fn spring_count(&self) -> usize {
        self.springs.len()
    }

    /// The substep `step` uses, in seconds (the stability limit times `step_safety`).
    pub fn substep_s(&self) -> f64 {
        self.substep_s
    }

    /// Lumped vertex area over the mean (mean 1); muscles scale their force density by it.
    pub fn area_weight(&self, vertex: usize) -> f64 {
        self.area_weight.get(vertex).copied().unwrap_or(0.0)
    }

    /// Rest position of `vertex` in simulation coordinates.
    pub fn rest_sim(&self) -> &[DVec3] {
        &self.rest
    }

    /// Current positions in simulation coordinates.
    pub fn positions_sim(&self) -> &[DVec3] {
        &self.x
    }

    /// Current positions in model coordinates.
    pub fn positions(&self) -> Vec<Vec3> {
        self.x.iter().map(|&p| self.frame.to_model(p)).collect()
    }

    /// Kinetic energy over mass (a measure of how far from rest the dynamics is).
    pub fn mean_speed(&self) -> f64 {
        let n = self.v.len().max(1) as f64;
        self.v.iter().map(|v| v.length()).sum::<f64>() / n
    }

    /// The current (posed) tissue direction at `vertex`: the unit vector from its skull anchor
    /// outward; the skin slides across it.
    pub fn tissue_normal(&self, vertex: usize) -> DVec3 {
        self.tissue_normal.get(vertex).copied().unwrap_or(DVec3::Z)
    }

    /// Triangles whose normal turned more than 90° from its rest normal (inverted).
    pub fn inverted_triangles(&self) -> usize {
        self.triangles
            .iter()
            .filter(|&&[a, b, c]| {
                let n = |p: &[DVec3]| {
                    (p[b as usize] - p[a as usize]).cross(p[c as usize] - p[a as usize])
                };
                n(&self.rest).dot(n(&self.x)) <= 0.0
            })
            .count()
    }
}
