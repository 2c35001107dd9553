//! What the skin is set up and driven with: the frame between model and simulation coordinates,
//! the elastic and dynamic parameters, the muscle pulls, and the anti-inversion barrier's
//! constants. The lowest file of `skin`: it imports none of the others.

use glam::{DVec3, Vec3};

use crate::sim::law::Biphasic;

/// The map from the model's coordinates to the unit-free simulation coordinates:
/// `x_sim = (x_model − origin) / length`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimFrame {
    /// The model point at the simulation origin (the eye midpoint).
    pub origin: DVec3,
    /// The model length that is 1 in the simulation (the IOD).
    pub length: f64,
}

impl SimFrame {
    /// Model coordinates → simulation coordinates.
    #[inline]
    pub fn to_sim(&self, p: Vec3) -> DVec3 {
        (p.as_dvec3() - self.origin) / self.length
    }

    /// Simulation coordinates → model coordinates.
    #[inline]
    pub fn to_model(&self, p: DVec3) -> Vec3 {
        (self.origin + p * self.length).as_vec3()
    }
}

/// The skin's elastic and dynamic parameters, all unit-free (see the module doc).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SkinParams {
    /// The edge springs' law; its `stiffness` is the unit every other force is measured in.
    pub edge: Biphasic,
    /// Cross (bending) springs' stiffness per unit strain, linear.
    pub bending_stiffness: f64,
    /// Tissue springs: stiffness along the anchor direction per unit strain of the tissue thickness.
    pub tissue_normal_stiffness: f64,
    /// Tissue springs: stiffness across the anchor direction (sliding over the skull), same units.
    pub tissue_tangent_stiffness: f64,
    /// Tissue thickness is clamped to this range, in IODs, so bone-thin spots do not become rigid
    /// and cartilage (nose) or lips far from bone are still held.
    pub tissue_thickness_range: (f64, f64),
    /// Mass of a vertex with the mean lumped area. It sets the time scale of the motion and
    /// nothing else (the equilibrium does not depend on it): 5e-3 puts the tissue layer's
    /// resonances at about 2–6 Hz with the damping below (soft tissue sways, it does not
    /// ring), and the explicit step's limit at 5.5 ms on the generic, 4 substeps a 60 Hz frame.
    pub vertex_mass: f64,
    /// No vertex is lighter than this fraction of `vertex_mass` (mass scaling): the explicit
    /// step's limit goes as `√(m / k)` and, with mass ∝ area and stiffness ∝ 1 / edge length, the
    /// smallest triangles (eyelid and lip rims) would set it for the whole face. Mass changes how
    /// fast the skin gets somewhere, never where it settles.
    pub min_mass_fraction: f64,
    /// Mass-proportional damping rate γ, per second.
    pub damping_per_s: f64,
    /// Substeps are this fraction of the stability limit `2 / ω_max`.
    pub step_safety: f64,
    /// `solve_equilibrium` stops when no vertex moves more than this (IODs) in a Newton iteration.
    pub equilibrium_tolerance: f64,
    /// Newton iterations at most.
    pub max_newton_iterations: usize,
    /// Conjugate-gradient iterations at most per Newton iteration.
    pub max_cg_iterations: usize,
    /// Stiffness of the anti-inversion barrier of each triangle (see `AREA_FLOOR`).
    pub area_barrier_stiffness: f64,
}

impl Default for SkinParams {
    fn default() -> Self {
        Self {
            edge: Biphasic {
                stiffness: 1.0,
                threshold: 0.15,
                stiff_ratio: 4.0,
                compression_ratio: 0.3,
                compression_limit: -0.25,
            },
            bending_stiffness: 0.3,
            tissue_normal_stiffness: 2.0,
            tissue_tangent_stiffness: 0.3,
            tissue_thickness_range: (0.05, 0.4),
            vertex_mass: 5.0e-3,
            min_mass_fraction: 0.5,
            damping_per_s: 25.0,
            step_safety: 0.8,
            equilibrium_tolerance: 1.0e-5,
            max_newton_iterations: 200,
            max_cg_iterations: 300,
            area_barrier_stiffness: 20.0,
        }
    }
}

/// A triangle whose area, measured along its rest normal, falls below this fraction of its rest
/// area is pushed back by a quadratic barrier: the sheet may crumple but not turn inside out.
pub const AREA_FLOOR: f64 = 0.25;

/// The barrier measures lost area in units of `max(A₀, SLIVER_QUALITY · A_eq)`, `A_eq` the area of
/// the equilateral triangle with the same mean squared edge (`√3/4 · mean l²`), i.e. in units of
/// its rest area `A₀` unless the triangle's shape quality `A₀ / A_eq` is below this. A sliver's rest
/// area is a tiny number next to its edges: an apex slipping sideways by its altitude (0.05 mm on
/// the quality-0.02 triangles a cylindrical adaptation leaves under the chin) reads as a whole
/// inversion, and the barrier's force and curvature, which go as `1 / A₀`, throw the sheet apart in
/// playback. In edge units the barrier acts on slivers as on well-shaped triangles. Every triangle of
/// the generic has quality ≥ 0.39, so on it the barrier is the plain rest-area one.
pub const SLIVER_QUALITY: f64 = 0.3;

/// A muscle force on one vertex: constant `magnitude` toward `toward`, optionally only its part
/// within the plane whose normal is `plane_normal` (sphincters draw within the face's plane).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pull {
    /// Skin vertex.
    pub vertex: u32,
    /// The point pulled toward, in simulation coordinates.
    pub toward: DVec3,
    /// Force magnitude, in units of the edge stiffness.
    pub magnitude: f64,
    /// Unit normal of the plane the pull acts within, if any.
    pub plane_normal: Option<DVec3>,
}
