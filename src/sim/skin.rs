//! `Skin`: the mass–spring skin of paper §2 (after Zhang et al. 2003) and its two solvers.
//!
//! **What is simulated.** Point masses at the skin vertices (lumped from the triangle areas), and
//! an energy made of
//! - *edge springs* on every mesh edge with the biphasic law of [`Biphasic`] (the paper's nonlinear
//!   stress–strain springs);
//! - *cross (bending) springs* between the two vertices opposite each interior edge, which resist
//!   folding about that edge, so the thin sheet neither collapses nor buckles into creases;
//! - *tissue springs* from every vertex to its skull anchor (the closest skull point, found at
//!   setup, or the rig's own anchors on an adapted model: `sim::anchor`): stiff along the anchor direction (the fat and muscle layer resists compression and
//!   lifting) and soft across it (skin slides over the skull). Their stiffness is per unit strain of
//!   the tissue thickness, so thin tissue (forehead) holds harder than thick tissue (cheeks);
//! - *eyeball contact*: the lids and the skin around the eyes may slide over the eyeballs but not
//!   sink into them ([`Skin::set_eyeballs`]): a stiff one-sided spring `½ k δ²` on each such
//!   vertex while it is a depth `δ` inside the eyeball's tangent plane under it. Without it
//!   orbicularis oculi (the smile's cheek raiser) drew the lower lid and the outer corners through
//!   the eyeball, whose white and iris then showed through the skin;
//! - *pulls*: the muscle forces, each a force of constant magnitude toward a point (the muscle's
//!   attachment or the sphincter's epicentre), which is the gradient of `magnitude · distance` and
//!   therefore conservative.
//!
//! Jaw and eyelids move the tissue springs' anchors rigidly ([`Skin::set_tissue_pose`]), so the
//! skin that rests on the mandible follows it by its weights and the rest of the sheet is dragged
//! along elastically.
//!
//! **Units.** Internally every position is divided by the model's inter-ocular distance (IOD) about
//! the eye midpoint ([`SimFrame`]): a model in metres and the same model in millimetres run the
//! identical computation. Tension is per unit strain, muscle force per unit of the edge stiffness, so
//! no parameter has a length in it (DESIGN §2).
//!
//! **Integrators.**
//! - [`Skin::step`] (playback) integrates `m x'' + γ m x' + ∇E(x) = 0` with *semi-implicit
//!   (symplectic) Euler* in substeps: `v ← (v + h f(x)/m) / (1 + h γ)`, `x ← x + h v`. Symplectic
//!   Euler does not add energy to a linear system as long as `h ω_max < 2`, and the damping term is
//!   taken implicitly so it never limits the step. `ω_max` is bounded at setup over the *soft*
//!   stiffness `K₀` (edge springs in their soft phase, cross and tissue springs, each spring taken
//!   isotropically, `k I ≥ k u uᵀ`, so the bound holds in every configuration): the smaller of
//!   Gershgorin's bound and a power iteration on `M^{-1/2} K₀ M^{-1/2}`; substeps are 0.8 of
//!   `2 / ω_max`. **Stability limits** on the generic (3,214 vertices): `2 / ω_max` = 5.45 ms,
//!   substep 4.36 ms, 4 substeps per 60 Hz frame; the stiffness covered explicitly is slope ≤ 1
//!   (edge stiffness per unit strain) on edges between −25 % and +15 % strain, 0.3 on cross
//!   springs and the tissue springs' `k_n`; everything stiffer is implicit (next point). What is stiffer only where the skin is strained far
//!   — an edge spring's extra slope in its stiff phase, an active anti-inversion barrier — is a
//!   rank-one stiffness `c w wᵀ` on a few vertices, taken implicitly on the velocity by
//!   Sherman–Morrison (linearised backward Euler for that term: unconditionally stable, and it
//!   leaves the equilibrium alone). Counting those in the explicit limit, as a first version did,
//!   shrank the substep tenfold on the generic's small triangles for forces that are zero at rest.
//!   Each substep is one pass over the springs, which is what makes a 60 Hz frame cheap.
//!   What stays explicit beyond `K₀` — an active barrier's curvature beyond its Gauss–Newton part,
//!   the transverse stiffness of a spring stretched past ~48 %, a pull near its pole, and on
//!   slivers the barrier's whole curvature, whose linearisation does not hold over a substep —
//!   shortens that substep (`Skin::explicit_step_limit`, down to 1/256 of the soft one): on the
//!   generic a frame stays at 4–5 substeps, on a paper-method adapted model (slivers of quality
//!   0.02 along the chin) it takes up to ~35 while barriers there are active. The barrier itself
//!   measures area in edge units on slivers (`SLIVER_QUALITY`), which is what keeps a slipping
//!   sliver from reading as an inversion.
//! - [`Skin::solve_equilibrium`] minimises `E` directly with Newton's method: each iteration solves
//!   `H d = f` by block-Jacobi-preconditioned conjugate gradients; should compressed springs
//!   make `H` indefinite (CG meets negative curvature), a Levenberg–Marquardt shift `μ·diag(H)` is
//!   raised until it is not, so Newton heads for a minimum, never a saddle, and is lowered again
//!   after each step. Then it backtracks on `E` (Armijo). Every iterate lowers the energy, so the solver cannot blow up whatever the
//!   muscle forces, and it converges quadratically near the rest state the dynamics would reach.
//!   **Cost** (generic, happiness from rest, release, one core): 25 Newton and 859 CG iterations,
//!   about 150 ms with a per-spring scatter product, ~115 ms with the row-gathered SIMD product
//!   (`Hessian`), against issue 5's 50 ms (`cargo bench --bench sim_expressions` gives all seven
//!   expressions). The product `H v` is 147 µs as a scatter over the springs, 133 µs gathered by
//!   rows (scalar: the scatter was not what it cost), 75 µs gathered four rows abreast in AVX2
//!   lanes, all three bit for bit the same; a Hessian build is 0.7 ms, an energy or force pass
//!   0.35 ms. What keeps it slow is the Newton count: exact directions (faer's sparse Cholesky,
//!   56 ms a factorisation here) still take 28 iterations, the path is sensitive to rounding (the
//!   same solver reordered takes 45 to 101 on shouting), and on paper-method adapted models a
//!   changed path can end in a neighbouring minimum among the chin's slivers (the playback test
//!   of `tests/sim_adapted.rs` notices), so a change to the solver must be judged on that test,
//!   not on the benchmark alone.

use glam::{DAffine3, DMat3, DVec3, Vec3};

use super::anchor::closest_skull_points;
use super::error::SimError;
use super::law::Biphasic;
use crate::geom::{SurfacePoint, TriMesh};
use crate::io::rig::tissue_anchor_problem;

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
/// for less where Newton is converging well: happiness from rest takes 244 CG iterations instead of
/// 407 (`benches/sim_expressions.rs`). Choice 2 from the first iteration saved more (28 % over all
/// seven expressions) but led surprise on the adapted model to another minimum of the chin slivers.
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

/// A pull's stiffness across its direction below this fraction of `m ω_max²` is left out of
/// `Skin::explicit_step_limit` (it is covered by the safety margin of the substep).
const PULL_STIFFNESS_NEGLIGIBLE: f64 = 0.05;

/// `step` shortens a substep for explicit stiffness (see `Skin::explicit_step_limit`) down to
/// `substep_s` over this at most, so a badly degenerate mesh slows playback but cannot stall it.
const MAX_SUBSTEP_SPLIT: f64 = 256.0;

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

/// What the anti-inversion barrier needs of one triangle's rest shape.
#[derive(Clone, Copy, Debug, PartialEq)]
struct TriangleRest {
    /// Unit rest normal (zero for a degenerate triangle, which gets no barrier).
    normal: DVec3,
    /// Rest area `A₀`.
    area: f64,
    /// The area unit of the barrier, `max(A₀, SLIVER_QUALITY · A_eq)` (see `SLIVER_QUALITY`).
    unit: f64,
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

/// One spring between two skin vertices. Edge springs come first in `Skin::springs`, then the
/// cross springs (from `Skin::edge_springs` on), so the force loops need no per-spring branch.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Spring {
    i: u32,
    j: u32,
    rest: f64,
    /// `1 / rest`, so the step loop multiplies instead of dividing.
    inv_rest: f64,
}

impl Spring {
    fn new(i: u32, j: u32, rest: &[DVec3]) -> Self {
        let l = (rest[i as usize] - rest[j as usize]).length();
        Self {
            i,
            j,
            rest: l,
            inv_rest: if l > 0.0 { 1.0 / l } else { 0.0 },
        }
    }
}

/// A stiffness met during a substep that the stability limit does not cover and that `Skin::step`
/// therefore takes implicitly: `c · w wᵀ` with `w` the gradient of a scalar over a few vertices.
#[derive(Clone, Copy, Debug, PartialEq)]
enum StiffTerm {
    /// A spring in its stiff phase: the slope beyond the soft one, along the unit `u` from i to j.
    Spring { i: u32, j: u32, u: DVec3, c: f64 },
    /// An active anti-inversion barrier: its Gauss–Newton curvature and the area gradient at
    /// each corner.
    Barrier { t: [u32; 3], g: [DVec3; 3], c: f64 },
    /// A vertex pressing on an eyeball: the contact stiffness along the tangent plane's unit
    /// normal `u`.
    Contact { i: u32, u: DVec3, c: f64 },
}

/// One vertex held outside an eyeball: it stays on the outer side of the plane `radius` from
/// `centre` (simulation coordinates) across the direction to its posed tissue target (see
/// `Skin::eye_contact`).
#[derive(Clone, Copy, Debug, PartialEq)]
struct EyeContact {
    vertex: u32,
    centre: DVec3,
    radius: f64,
}

/// Contact stiffness, per unit of the edge stiffness, times the vertex's area weight: stiff enough
/// that the strongest lid pull (orbicularis oculi at full contraction) presses a vertex under
/// 0.1 % of the IOD into the eyeball, and taken implicitly in `step`, so it does not shorten it.
const EYE_CONTACT_STIFFNESS: f64 = 400.0;

/// Skin this much farther than the eyeball's radius from its centre (as a fraction of the radius) is
/// the nearest it may come: the lid's own thickness, and room for a skin triangle's chord.
const EYE_CONTACT_MARGIN: f64 = 0.02;

/// Vertices within this many eyeball radii of an eye's centre at rest are the ones held.
const EYE_CONTACT_REACH: f64 = 1.8;

/// What one force evaluation of `Skin::step` meets beyond the soft stiffness its substep is sized
/// for: the terms it takes implicitly, and the stiffness it must take explicitly (which shortens
/// the substep, see `Skin::explicit_step_limit`).
#[derive(Clone, Debug, Default)]
struct StepTerms {
    implicit: Vec<StiffTerm>,
    /// `(vertex, stiffness)`: a Gershgorin row-sum contribution to the explicit stiffness at
    /// `vertex` beyond what `stability_limit_s` covers.
    explicit: Vec<(u32, f64)>,
    /// Per-vertex sums of `explicit`, all zero between calls.
    row: Vec<f64>,
}

impl StepTerms {
    fn clear(&mut self) {
        self.implicit.clear();
        self.explicit.clear();
    }
}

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

/// The mass–spring skin. See the module documentation for the model and the integrators.
#[derive(Clone, Debug)]
pub struct Skin {
    frame: SimFrame,
    params: SkinParams,
    triangles: Vec<[u32; 3]>,
    rest: Vec<DVec3>,
    x: Vec<DVec3>,
    v: Vec<DVec3>,
    mass: Vec<f64>,
    /// Lumped area over the mean lumped area (mean 1): muscle force density → force.
    area_weight: Vec<f64>,
    springs: Vec<Spring>,
    /// The first cross spring in `springs`.
    edge_springs: usize,
    /// Tissue anchor direction at rest (unit), per vertex.
    tissue_normal_rest: Vec<DVec3>,
    /// Normal and tangential tissue stiffness (force per displacement), per vertex.
    tissue_k: Vec<(f64, f64)>,
    /// Current tissue targets (rest positions moved by the jaw and eyelid pose) and directions.
    target: Vec<DVec3>,
    tissue_normal: Vec<DVec3>,
    pulls: Vec<Pull>,
    /// Rest shape per triangle, for the anti-inversion barrier.
    triangle_rest: Vec<TriangleRest>,
    /// The vertices held outside the eyeballs (see `set_eyeballs`).
    eye_contacts: Vec<EyeContact>,
    substep_s: f64,
    /// Scratch of `step` (kept so the step loop does not allocate): forces and stiff terms.
    scratch_f: Vec<DVec3>,
    scratch_terms: StepTerms,
    last_substeps: usize,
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
    /// Sets up the skin on `skin`'s rest shape, anchored to `skull`, in `frame`: vertex `i` to the
    /// skull point `anchors[i]` when given (an adapted model's rig), otherwise to its closest skull
    /// point.
    pub fn new(
        skin: &TriMesh,
        skull: &TriMesh,
        anchors: Option<&[SurfacePoint]>,
        frame: SimFrame,
        params: SkinParams,
    ) -> Result<Self, SimError> {
        skin.validate()
            .map_err(|e| SimError::BadSkin(e.to_string()))?;
        if skull.positions.is_empty() || skull.triangles.is_empty() {
            return Err(SimError::EmptySkull);
        }
        if !(frame.length.is_finite() && frame.length > 0.0) {
            return Err(SimError::BadSkin(format!(
                "the model's scale (IOD) is {}, it must be positive",
                frame.length
            )));
        }
        let n = skin.positions.len();
        let rest: Vec<DVec3> = skin.positions.iter().map(|&p| frame.to_sim(p)).collect();

        // Lumped masses: a third of each adjacent triangle's area.
        let mut area = vec![0.0f64; n];
        for &[a, b, c] in &skin.triangles {
            let (pa, pb, pc) = (rest[a as usize], rest[b as usize], rest[c as usize]);
            let third = (pb - pa).cross(pc - pa).length() / 6.0;
            for k in [a, b, c] {
                area[k as usize] += third;
            }
        }
        let used: Vec<f64> = area.iter().copied().filter(|a| *a > 0.0).collect();
        let mean_area = if used.is_empty() {
            1.0
        } else {
            used.iter().sum::<f64>() / used.len() as f64
        };
        // A vertex no triangle uses still gets a mass, so it is simply held by its tissue spring.
        let area_weight: Vec<f64> = area
            .iter()
            .map(|&a| if a > 0.0 { a / mean_area } else { 1.0 })
            .collect();
        let mass: Vec<f64> = area_weight
            .iter()
            .map(|w| w.max(params.min_mass_fraction) * params.vertex_mass)
            .collect();

        let mut springs: Vec<Spring> = skin
            .edges()
            .into_iter()
            .filter(|(a, b)| a != b)
            .map(|(i, j)| Spring::new(i, j, &rest))
            .filter(|s| s.rest > 1e-12)
            .collect();
        let edge_springs = springs.len();
        springs.extend(
            cross_springs(&skin.triangles)
                .into_iter()
                .map(|(i, j)| Spring::new(i, j, &rest))
                .filter(|s| s.rest > 1e-12),
        );

        let anchors = match anchors {
            Some(anchors) => {
                if let Some(problem) = tissue_anchor_problem(anchors, n, skull.triangles.len()) {
                    return Err(SimError::BadSkin(problem));
                }
                anchors
                    .iter()
                    .map(|a| frame.to_sim(a.position(&skull.positions, &skull.triangles)))
                    .collect()
            }
            None => {
                let skull_sim = TriMesh::new(
                    skull
                        .positions
                        .iter()
                        .map(|&p| frame.to_sim(p).as_vec3())
                        .collect(),
                    skull.triangles.clone(),
                );
                closest_skull_points(&rest, &skull_sim)
            }
        };
        let normals = {
            let mut m = TriMesh::new(
                rest.iter().map(|p| p.as_vec3()).collect(),
                skin.triangles.clone(),
            );
            m.normals = None;
            m.compute_vertex_normals()
        };
        let (t_min, t_max) = params.tissue_thickness_range;
        let mut tissue_normal_rest = Vec::with_capacity(n);
        let mut tissue_k = Vec::with_capacity(n);
        for k in 0..n {
            let offset = rest[k] - anchors[k];
            let thickness = offset.length();
            let skin_normal = normals[k].as_dvec3();
            // The anchor direction, unless the skull point is (nearly) the vertex itself or lies
            // outside the skin: then the skin's own inward normal says where the skull is.
            let dir = if thickness > 1e-6 && offset.dot(skin_normal) > 0.0 {
                offset / thickness
            } else if skin_normal.length_squared() > 0.5 {
                skin_normal
            } else {
                DVec3::Z
            };
            let h = thickness.clamp(t_min, t_max);
            tissue_normal_rest.push(dir);
            tissue_k.push((
                params.tissue_normal_stiffness * area_weight[k] / h,
                params.tissue_tangent_stiffness * area_weight[k] / h,
            ));
        }

        let triangle_rest = skin
            .triangles
            .iter()
            .map(|&[a, b, c]| {
                let (pa, pb, pc) = (rest[a as usize], rest[b as usize], rest[c as usize]);
                let n = (pb - pa).cross(pc - pa);
                let area = 0.5 * n.length();
                let mean_sq_edge = ((pb - pa).length_squared()
                    + (pc - pb).length_squared()
                    + (pa - pc).length_squared())
                    / 3.0;
                let equilateral = 3f64.sqrt() / 4.0 * mean_sq_edge;
                TriangleRest {
                    normal: n.normalize_or_zero(),
                    area,
                    unit: area.max(SLIVER_QUALITY * equilateral),
                }
            })
            .collect();
        let mut skin_state = Self {
            frame,
            params,
            triangles: skin.triangles.clone(),
            x: rest.clone(),
            v: vec![DVec3::ZERO; n],
            target: rest.clone(),
            tissue_normal: tissue_normal_rest.clone(),
            rest,
            mass,
            area_weight,
            springs,
            edge_springs,
            tissue_normal_rest,
            tissue_k,
            pulls: Vec::new(),
            triangle_rest,
            eye_contacts: Vec::new(),
            substep_s: 0.0,
            scratch_f: vec![DVec3::ZERO; n],
            scratch_terms: StepTerms {
                row: vec![0.0; n],
                ..StepTerms::default()
            },
            last_substeps: 0,
        };
        skin_state.substep_s = skin_state.stability_limit_s() * params.step_safety;
        Ok(skin_state)
    }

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
    /// the 0.8 step safety after 200 iterations; Gershgorin's bound is 1.56× higher on the generic.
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

    /// Moves the tissue anchors: vertex `i`'s anchor and rest target follow `pose[i]` (model
    /// coordinates, e.g. the jaw's rotation scaled by the vertex's jaw weight). An empty slice is the
    /// rest pose. Positions and velocities are not touched: the dynamics catches up.
    pub fn set_tissue_pose(&mut self, pose: &[DAffine3]) {
        if pose.len() != self.rest.len() {
            self.target.clone_from(&self.rest);
            self.tissue_normal.clone_from(&self.tissue_normal_rest);
            return;
        }
        let frame = self.frame;
        for (k, m) in pose.iter().enumerate() {
            let p_model = frame.origin + self.rest[k] * frame.length;
            self.target[k] = (m.transform_point3(p_model) - frame.origin) / frame.length;
            self.tissue_normal[k] = m
                .transform_vector3(self.tissue_normal_rest[k])
                .normalize_or(self.tissue_normal_rest[k]);
        }
    }

    /// The eyeballs, as spheres `(centre, radius)` in model coordinates: the skin near each may slide
    /// over it but not sink into it. A vertex nearer than the eyeball's radius (plus a margin for the
    /// lid's thickness) at rest may come no nearer than it is, so the rest shape stays at rest.
    pub fn set_eyeballs(&mut self, eyeballs: &[(Vec3, f32)]) {
        self.eye_contacts.clear();
        for &(centre, radius) in eyeballs {
            let centre = self.frame.to_sim(centre);
            let radius = f64::from(radius) / self.frame.length;
            if !(centre.is_finite() && radius.is_finite() && radius > 0.0) {
                continue;
            }
            for (k, p) in self.rest.iter().enumerate() {
                let d = p.distance(centre);
                if d < EYE_CONTACT_REACH * radius {
                    self.eye_contacts.push(EyeContact {
                        vertex: k as u32,
                        centre,
                        radius: (radius * (1.0 + EYE_CONTACT_MARGIN)).min(d),
                    });
                }
            }
        }
    }

    /// An active eyeball contact at `x`: `(stiffness, depth, unit normal)`. The vertex is held on
    /// the outer side of the eyeball's tangent plane under its tissue target (which the eyelid pose
    /// turns about the centre), not outside the sphere itself: the half-space is convex, so the
    /// contact adds no minima of its own (with the sphere, playback and Newton from rest settled
    /// the smile's outer eye corners in two minima 2.5 mm apart on an adapted face), and it lies
    /// outside the sphere, so the skin still never enters the eyeball.
    #[inline]
    fn eye_contact(&self, c: &EyeContact, x: &[DVec3]) -> Option<(f64, f64, DVec3)> {
        let k = c.vertex as usize;
        let n = (self.target[k] - c.centre).normalize_or_zero();
        let depth = c.radius - n.dot(x[k] - c.centre);
        (depth > 0.0 && n != DVec3::ZERO)
            .then(|| (EYE_CONTACT_STIFFNESS * self.area_weight[k], depth, n))
    }

    /// Replaces the muscle forces.
    pub fn set_pulls(&mut self, pulls: Vec<Pull>) {
        let n = self.x.len() as u32;
        self.pulls = pulls
            .into_iter()
            .filter(|p| p.vertex < n && p.magnitude.is_finite() && p.magnitude > 0.0)
            .collect();
    }

    /// Puts the skin back at rest (positions and velocities; pose and pulls are kept).
    pub fn reset(&mut self) {
        self.x.clone_from(&self.rest);
        self.v.iter_mut().for_each(|v| *v = DVec3::ZERO);
    }

    /// Sets positions (model coordinates) and zeroes velocities; a wrong length is ignored.
    pub fn set_positions(&mut self, positions: &[Vec3]) {
        if positions.len() == self.x.len() {
            for (x, p) in self.x.iter_mut().zip(positions) {
                *x = self.frame.to_sim(*p);
            }
            self.v.iter_mut().for_each(|v| *v = DVec3::ZERO);
        }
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

    /// The energy stored in the current state (edge-stiffness units × IOD).
    pub fn current_energy(&self) -> f64 {
        self.energy(&self.x)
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

    /// The law of spring number `n` of `springs`.
    #[inline]
    fn spring_law(&self, n: usize) -> Biphasic {
        if n < self.edge_springs {
            self.params.edge
        } else {
            Biphasic::linear(self.params.bending_stiffness)
        }
    }

    /// Adds −∇E(x) to `f`.
    fn accumulate_forces(&self, x: &[DVec3], f: &mut [DVec3]) {
        self.accumulate_forces_and_stiff(x, f, None);
    }

    /// Adds −∇E(x) to `f` and, when `stiff` is given, pushes there the stiffness that
    /// `stability_limit_s` leaves out (stiff-phase springs, active barriers) for `step`.
    fn accumulate_forces_and_stiff(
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
                    // above does not hold: measured on a paper-method adapted model, playback
                    // stayed in motion (3 mm a frame after 5 s) unless the Gauss–Newton part is
                    // also counted here; elsewhere it is not needed and would quadruple the
                    // generic's substeps under expressions that press triangles.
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
    fn barrier_curvature(&self, unit: f64) -> f64 {
        2.0 * self.params.area_barrier_stiffness * unit.sqrt() / (unit * unit)
    }

    /// The anti-inversion barrier of one triangle, when active: `E = k √U δ²` with
    /// `δ = (A₀ − a) / U − (1 − AREA_FLOOR)`, `a` the area along the rest normal and `U` the area
    /// unit (`A₀`, where this is `AREA_FLOOR − a / A₀`, but for slivers, see `SLIVER_QUALITY`). Returns `−dE/da`, `da/dx` for the three
    /// corners, and `δ`.
    #[inline(always)]
    fn barrier(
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
    fn energy(&self, x: &[DVec3]) -> f64 {
        let mut e = 0.0;
        for (n, s) in self.springs.iter().enumerate() {
            let l = (x[s.j as usize] - x[s.i as usize]).length();
            e += s.rest * self.spring_law(n).energy_density((l - s.rest) * s.inv_rest);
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

    /// ∇²E(x) as 3×3 blocks.
    fn build_hessian(&self, x: &[DVec3], h: &mut Hessian) {
        h.diag.iter_mut().for_each(|m| *m = DMat3::ZERO);
        for (n, (slots, s)) in h.slots.iter().zip(&self.springs).enumerate() {
            let (i, j) = (s.i as usize, s.j as usize);
            let d = x[j] - x[i];
            let l = d.length().max(1e-12);
            let u = d / l;
            let law = self.spring_law(n);
            let strain = (l - s.rest) * s.inv_rest;
            let axial = law.slope(strain) * s.inv_rest;
            // Exact, including the negative geometric stiffness of compressed springs (see the
            // Levenberg–Marquardt shift in `solve_equilibrium`).
            let geometric = law.tension(strain) / l;
            let uu = outer(u, u);
            let block = uu * axial + (DMat3::IDENTITY - uu) * geometric;
            for slot in slots {
                let lanes = &mut h.lanes[*slot as usize / 4];
                let l = *slot as usize % 4;
                lanes.ux[l] = u.x;
                lanes.uy[l] = u.y;
                lanes.uz[l] = u.z;
                lanes.axial_minus_geometric[l] = axial - geometric;
                lanes.geometric[l] = geometric;
            }
            h.diag[i] += block;
            h.diag[j] += block;
        }
        for k in 0..x.len() {
            let (kn, kt) = self.tissue_k[k];
            let n = self.tissue_normal[k];
            let nn = outer(n, n);
            h.diag[k] += nn * kn + (DMat3::IDENTITY - nn) * kt;
        }
        for p in &self.pulls {
            let k = p.vertex as usize;
            let dir = pull_vector(p, x[k]);
            let len = dir.length().max(1e-6);
            let q = dir / len;
            let plane = match p.plane_normal {
                Some(n) => DMat3::IDENTITY - outer(n, n),
                None => DMat3::IDENTITY,
            };
            h.diag[k] += (plane - outer(q, q)) * (p.magnitude / len);
        }
        // A contact's curvature `k n nᵀ`.
        for c in &self.eye_contacts {
            if let Some((k, _, u)) = self.eye_contact(c, x) {
                h.diag[c.vertex as usize] += outer(u, u) * k;
            }
        }
        // The barrier's Gauss–Newton curvature `c g gᵀ` over the triangle's three corners.
        h.cross.clear();
        for (t, r) in self.triangles.iter().zip(&self.triangle_rest) {
            if let Some((_, g, _)) = self.barrier(t, r, x) {
                let curvature = self.barrier_curvature(r.unit);
                for a in 0..3 {
                    h.diag[t[a] as usize] += outer(g[a], g[a]) * curvature;
                    for b in a + 1..3 {
                        h.cross.push((t[a], t[b], outer(g[a], g[b]) * curvature));
                    }
                }
            }
        }
        h.index_cross();
    }
}

/// The vector from the vertex at `x` to the pull's point, within the pull's plane if it has one.
#[inline]
fn pull_vector(p: &Pull, x: DVec3) -> DVec3 {
    let d = p.toward - x;
    match p.plane_normal {
        Some(n) => d - n * d.dot(n),
        None => d,
    }
}

#[inline]
fn outer(a: DVec3, b: DVec3) -> DMat3 {
    DMat3::from_cols(a * b.x, a * b.y, a * b.z)
}

/// For each interior edge, the two vertices opposite it (one per adjacent triangle).
fn cross_springs(triangles: &[[u32; 3]]) -> Vec<(u32, u32)> {
    let mut half: Vec<((u32, u32), u32)> = triangles
        .iter()
        .flat_map(|&[a, b, c]| [((a, b), c), ((b, c), a), ((c, a), b)])
        .map(|((p, q), o)| ((p.min(q), p.max(q)), o))
        .collect();
    half.sort_unstable();
    let mut out = Vec::new();
    for pair in half.windows(2) {
        let ((e0, o0), (e1, o1)) = (pair[0], pair[1]);
        if e0 == e1 && o0 != o1 {
            out.push((o0.min(o1), o0.max(o1)));
        }
    }
    out.sort_unstable();
    out.dedup();
    out
}

/// The spring blocks of four consecutive rows of the Hessian, one from each (a lane per row): the
/// block `−(axial · u uᵀ + geometric · (I − u uᵀ))` applied to the vector at vertex `at / 3`, kept
/// as its axis and two scalars (5 numbers instead of 9, half the flops). Lanes whose row has
/// fewer spring blocks than the longest of the four are padding (`active` 0).
#[derive(Clone, Copy, Debug, Default)]
#[repr(C, align(32))]
struct Lanes {
    ux: [f64; 4],
    uy: [f64; 4],
    uz: [f64; 4],
    axial_minus_geometric: [f64; 4],
    geometric: [f64; 4],
    /// Three times the column: the index of its x among the vector's `f64`s.
    at: [i32; 4],
    /// −1 where the lane holds a block, 0 where it is padding.
    active: [i32; 4],
}

/// The sparse Hessian as block rows: per-vertex diagonal blocks; per row, the blocks of the
/// springs at that vertex in spring order, stored four rows abreast (`Lanes`) so the product runs
/// four rows at once in SIMD lanes; then the barriers' general blocks. Each row is gathered and
/// written once, adding the same terms in the same order as a per-spring scatter would, so the
/// product is bit for bit the per-spring one (the Newton path is sensitive to rounding, see the
/// module doc), only faster.
struct Hessian {
    /// Rows `4g..4g + 4` have their spring blocks in `lanes[group_start[g]..group_start[g + 1]]`.
    group_start: Vec<u32>,
    lanes: Vec<Lanes>,
    /// Per spring, where its block lies in row i and in row j: `4 · (index in lanes) + lane`.
    slots: Vec<[u32; 2]>,
    /// General off-diagonal blocks `(i, j, M)`: row i gets `M v_j`, row j gets `Mᵀ v_i`.
    cross: Vec<(u32, u32, DMat3)>,
    /// `cross` by row (row `k`'s are `cross_rows[cross_start[k]..cross_start[k + 1]]`, in the order
    /// of `cross`), `(column, block)`; `cross_start` is empty when `cross` is.
    cross_start: Vec<u32>,
    cross_rows: Vec<(u32, DMat3)>,
    diag: Vec<DMat3>,
    /// Per-vertex Levenberg–Marquardt shift `μ · trace(diag) / 3`.
    shift: Vec<f64>,
    diag_inv: Vec<DMat3>,
    /// The CPU runs AVX2 (`Hessian::apply_dot_avx2`).
    avx2: bool,
}

/// Conjugate-gradient scratch (kept across Newton iterations so `Hessian::solve` does not
/// allocate): residual, preconditioned residual, direction, `H p`.
#[derive(Default)]
struct CgScratch {
    r: Vec<DVec3>,
    z: Vec<DVec3>,
    p: Vec<DVec3>,
    hp: Vec<DVec3>,
}

impl Hessian {
    fn new(n: usize, springs: &[Spring]) -> Self {
        assert!(
            3 * n < i32::MAX as usize,
            "too many vertices for the Hessian's indices"
        );
        let mut len = vec![0u32; n];
        for s in springs {
            len[s.i as usize] += 1;
            len[s.j as usize] += 1;
        }
        let mut group_start = vec![0u32];
        for rows in len.chunks(4) {
            let longest = rows.iter().copied().max().unwrap_or(0);
            group_start.push(group_start[group_start.len() - 1] + longest);
        }
        let mut lanes = vec![Lanes::default(); group_start[group_start.len() - 1] as usize];
        let mut cursor = vec![0u32; n];
        let mut place = |row: u32, col: u32| {
            let r = row as usize;
            let index = group_start[r / 4] + cursor[r];
            cursor[r] += 1;
            let l = &mut lanes[index as usize];
            l.at[r % 4] = 3 * col as i32;
            l.active[r % 4] = -1;
            4 * index + (r % 4) as u32
        };
        let slots = springs
            .iter()
            .map(|s| [place(s.i, s.j), place(s.j, s.i)])
            .collect();
        Self {
            group_start,
            lanes,
            slots,
            cross: Vec::new(),
            cross_start: Vec::new(),
            cross_rows: Vec::new(),
            diag: vec![DMat3::ZERO; n],
            shift: vec![0.0; n],
            diag_inv: vec![DMat3::IDENTITY; n],
            avx2: avx2(),
        }
    }

    /// Sorts `cross` into rows (a counting sort that keeps the order of `cross` within a row).
    fn index_cross(&mut self) {
        self.cross_rows.clear();
        self.cross_start.clear();
        if self.cross.is_empty() {
            return;
        }
        let n = self.diag.len();
        self.cross_start.resize(n + 1, 0);
        for &(i, j, _) in &self.cross {
            self.cross_start[i as usize + 1] += 1;
            self.cross_start[j as usize + 1] += 1;
        }
        for k in 0..n {
            self.cross_start[k + 1] += self.cross_start[k];
        }
        let mut cursor = self.cross_start.clone();
        self.cross_rows
            .resize(2 * self.cross.len(), (0, DMat3::ZERO));
        for &(i, j, m) in &self.cross {
            let a = &mut cursor[i as usize];
            self.cross_rows[*a as usize] = (j, m);
            *a += 1;
            let b = &mut cursor[j as usize];
            self.cross_rows[*b as usize] = (i, m.transpose());
            *b += 1;
        }
    }

    /// Sets the Levenberg–Marquardt factor μ and rebuilds the block-Jacobi preconditioner.
    fn set_shift(&mut self, mu: f64) {
        for ((inv, m), shift) in self
            .diag_inv
            .iter_mut()
            .zip(&self.diag)
            .zip(&mut self.shift)
        {
            *shift = mu * (m.x_axis.x + m.y_axis.y + m.z_axis.z).abs() / 3.0;
            let m = *m + DMat3::from_diagonal(DVec3::splat(*shift));
            let det = m.determinant();
            *inv = if det.abs() > 1e-300 {
                m.inverse()
            } else {
                DMat3::IDENTITY
            };
        }
    }

    /// `out = H v`; returns `v · H v`. `v` may be one longer than `out` (then the last element
    /// is padding that the SIMD path reads past its last vertex).
    fn apply_dot(&self, v: &[DVec3], out: &mut [DVec3]) -> f64 {
        // (`avx2` is false off x86-64.)
        if self.avx2 && v.len() > out.len() {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: the CPU has AVX2 (checked at `Hessian::new`).
            return unsafe { self.apply_dot_avx2(v, out) };
        }
        let n = out.len();
        let v = &v[..n];
        let mut vhv = -0.0;
        for (g, group) in self.group_start.windows(2).enumerate() {
            let blocks = &self.lanes[group[0] as usize..group[1] as usize];
            for l in 0..4 {
                let k = 4 * g + l;
                if k >= n {
                    break;
                }
                let mut o = self.row_start(k, v);
                for b in blocks.iter().filter(|b| b.active[l] != 0) {
                    let vj = v[b.at[l] as usize / 3];
                    let u = DVec3::new(b.ux[l], b.uy[l], b.uz[l]);
                    o -= vj * b.geometric[l] + u * (b.axial_minus_geometric[l] * u.dot(vj));
                }
                vhv = self.row_end(k, v, o, out, vhv);
            }
        }
        vhv
    }

    /// A row's diagonal term, before its spring blocks.
    #[inline(always)]
    fn row_start(&self, k: usize, v: &[DVec3]) -> DVec3 {
        let x = v[k];
        self.diag[k] * x + x * self.shift[k]
    }

    /// A row's barrier blocks after its spring blocks; writes the row and adds it to `v · H v`
    /// (−0.0 to start with, the neutral element `Iterator::sum` starts from, so the sum is the
    /// same to the bit).
    #[inline(always)]
    fn row_end(&self, k: usize, v: &[DVec3], mut o: DVec3, out: &mut [DVec3], vhv: f64) -> f64 {
        if !self.cross_start.is_empty() {
            let (a, b) = (self.cross_start[k], self.cross_start[k + 1]);
            for &(j, m) in &self.cross_rows[a as usize..b as usize] {
                o += m * v[j as usize];
            }
        }
        out[k] = o;
        vhv + v[k].dot(o)
    }

    /// `apply_dot` four rows at a time in AVX2 lanes, each lane doing the scalar path's operations
    /// in its order (no fused multiply–add), so the result is the same to the bit.
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn apply_dot_avx2(&self, v: &[DVec3], out: &mut [DVec3]) -> f64 {
        use std::arch::x86_64::*;
        let n = out.len();
        assert!(v.len() > n);
        // Every `at` is 3 · (a column < n), so the four f64 read from `base + at` lie within `v`
        // (the last vertex's are followed by the padding element).
        let base = v.as_ptr() as *const f64;
        let v = &v[..n];
        let mut vhv = -0.0;
        for (g, group) in self.group_start.windows(2).enumerate() {
            let rows = 4 * g..(4 * g + 4).min(n);
            let mut o = [DVec3::ZERO; 4];
            for (o, k) in o.iter_mut().zip(rows.clone()) {
                *o = self.row_start(k, v);
            }
            let mut ox = _mm256_setr_pd(o[0].x, o[1].x, o[2].x, o[3].x);
            let mut oy = _mm256_setr_pd(o[0].y, o[1].y, o[2].y, o[3].y);
            let mut oz = _mm256_setr_pd(o[0].z, o[1].z, o[2].z, o[3].z);
            for b in &self.lanes[group[0] as usize..group[1] as usize] {
                // SAFETY: `Lanes` is 32-byte aligned and its arrays are 32 (f64) or 16 (i32)
                // bytes at 32- or 16-byte offsets; the column loads read within `v` (above).
                let (r0, r1, r2, r3, ux, uy, uz, amg, geo, active) = unsafe {
                    (
                        _mm256_loadu_pd(base.add(b.at[0] as usize)),
                        _mm256_loadu_pd(base.add(b.at[1] as usize)),
                        _mm256_loadu_pd(base.add(b.at[2] as usize)),
                        _mm256_loadu_pd(base.add(b.at[3] as usize)),
                        _mm256_load_pd(b.ux.as_ptr()),
                        _mm256_load_pd(b.uy.as_ptr()),
                        _mm256_load_pd(b.uz.as_ptr()),
                        _mm256_load_pd(b.axial_minus_geometric.as_ptr()),
                        _mm256_load_pd(b.geometric.as_ptr()),
                        _mm_load_si128(b.active.as_ptr() as *const __m128i),
                    )
                };
                // The four columns (x, y, z, junk each) transposed into x, y and z lanes. (Gathers
                // measured slower here.)
                let (t0, t1) = (_mm256_unpacklo_pd(r0, r1), _mm256_unpackhi_pd(r0, r1));
                let (t2, t3) = (_mm256_unpacklo_pd(r2, r3), _mm256_unpackhi_pd(r2, r3));
                let vx = _mm256_permute2f128_pd::<0x20>(t0, t2);
                let vy = _mm256_permute2f128_pd::<0x20>(t1, t3);
                let vz = _mm256_permute2f128_pd::<0x31>(t0, t2);
                let active = _mm256_castsi256_pd(_mm256_cvtepi32_epi64(active));
                // u · v_j = (ux vx + uy vy) + uz vz, as `DVec3::dot`.
                let dot = _mm256_add_pd(
                    _mm256_add_pd(_mm256_mul_pd(ux, vx), _mm256_mul_pd(uy, vy)),
                    _mm256_mul_pd(uz, vz),
                );
                let t = _mm256_mul_pd(amg, dot);
                let wx = _mm256_add_pd(_mm256_mul_pd(vx, geo), _mm256_mul_pd(ux, t));
                let wy = _mm256_add_pd(_mm256_mul_pd(vy, geo), _mm256_mul_pd(uy, t));
                let wz = _mm256_add_pd(_mm256_mul_pd(vz, geo), _mm256_mul_pd(uz, t));
                ox = _mm256_blendv_pd(ox, _mm256_sub_pd(ox, wx), active);
                oy = _mm256_blendv_pd(oy, _mm256_sub_pd(oy, wy), active);
                oz = _mm256_blendv_pd(oz, _mm256_sub_pd(oz, wz), active);
            }
            let (mut xs, mut ys, mut zs) = ([0.0; 4], [0.0; 4], [0.0; 4]);
            // SAFETY: unaligned stores into local arrays of four f64.
            unsafe {
                _mm256_storeu_pd(xs.as_mut_ptr(), ox);
                _mm256_storeu_pd(ys.as_mut_ptr(), oy);
                _mm256_storeu_pd(zs.as_mut_ptr(), oz);
            }
            for (l, k) in rows.enumerate() {
                vhv = self.row_end(k, v, DVec3::new(xs[l], ys[l], zs[l]), out, vhv);
            }
        }
        vhv
    }

    /// Solves `H d = rhs` by preconditioned conjugate gradients to a relative residual of
    /// `tolerance` (inexact Newton: the line search covers the rest). Returns the iterations used
    /// and false when it met a direction of negative curvature (then `d` is what it had so far).
    /// The vector updates and dot products are fused into two passes an iteration besides the
    /// product, each summing in the same order as separate passes would.
    fn solve(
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

/// Whether the CPU runs AVX2 (for `Hessian::apply_dot_avx2`).
fn avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 9×9 vertex patch of a sphere of radius 2 IOD-ish units over a concentric "skull".
    fn patch() -> (TriMesh, TriMesh) {
        let grid = |radius: f32| {
            let mut p = Vec::new();
            for r in 0..9 {
                for c in 0..9 {
                    let (u, v) = (c as f32 / 8.0 - 0.5, r as f32 / 8.0 - 0.5);
                    p.push(Vec3::new(u.sin(), v.sin(), 1.0).normalize() * radius);
                }
            }
            let mut t = Vec::new();
            for r in 0..8u32 {
                for c in 0..8u32 {
                    let a = r * 9 + c;
                    t.push([a, a + 1, a + 10]);
                    t.push([a, a + 10, a + 9]);
                }
            }
            TriMesh::new(p, t)
        };
        (grid(2.0), grid(1.8))
    }

    fn skin() -> Skin {
        let (s, k) = patch();
        let frame = SimFrame {
            origin: DVec3::ZERO,
            length: 1.0,
        };
        Skin::new(&s, &k, None, frame, SkinParams::default()).unwrap()
    }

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

    /// The Hessian product as a scatter over the springs (what `Hessian` replaced), from the
    /// blocks `build_hessian` stored.
    fn scatter_product(skin: &Skin, h: &Hessian, v: &[DVec3]) -> Vec<DVec3> {
        let mut out: Vec<DVec3> = (0..v.len())
            .map(|k| h.diag[k] * v[k] + v[k] * h.shift[k])
            .collect();
        for (s, slots) in skin.springs.iter().zip(&h.slots) {
            let (b, l) = (&h.lanes[slots[0] as usize / 4], slots[0] as usize % 4);
            let u = DVec3::new(b.ux[l], b.uy[l], b.uz[l]);
            let (amg, g) = (b.axial_minus_geometric[l], b.geometric[l]);
            let (i, j) = (s.i as usize, s.j as usize);
            let (vi, vj) = (v[i], v[j]);
            out[i] -= vj * g + u * (amg * u.dot(vj));
            out[j] -= vi * g + u * (amg * u.dot(vi));
        }
        for &(i, j, m) in &h.cross {
            let (i, j) = (i as usize, j as usize);
            out[i] += m * v[j];
            out[j] += m.transpose() * v[i];
        }
        out
    }

    /// A deterministic vector with entries of both signs and varied magnitudes.
    fn probe(n: usize) -> Vec<DVec3> {
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        (0..=n)
            .map(|_| DVec3::new(next(), next(), next()))
            .collect()
    }

    /// The row-gathered product, scalar and SIMD, is the per-spring scatter to the bit, with
    /// compressed springs, a shift and active barriers (whose blocks go by rows too).
    #[test]
    fn the_hessian_product_is_the_per_spring_scatter_to_the_bit() {
        let mut a = skin();
        for (x, r) in a.x.iter_mut().zip(&a.rest) {
            if r.x < 0.0 {
                *x = DVec3::new(r.x * 0.4, r.y * 0.4, r.z);
            }
        }
        let mut h = Hessian::new(a.x.len(), &a.springs);
        a.build_hessian(&a.x, &mut h);
        assert!(!h.cross.is_empty(), "no barrier is active");
        h.set_shift(0.3);
        let n = a.x.len();
        let v = probe(n);
        let reference = scatter_product(&a, &h, &v[..n]);
        let dot: f64 = v[..n].iter().zip(&reference).map(|(v, o)| v.dot(*o)).sum();
        for avx2 in [false, h.avx2] {
            h.avx2 = avx2;
            let mut out = vec![DVec3::ZERO; n];
            let vhv = h.apply_dot(&v, &mut out);
            assert_eq!(vhv.to_bits(), dot.to_bits(), "avx2 {avx2}");
            for (o, r) in out.iter().zip(&reference) {
                assert_eq!(
                    o.to_array().map(f64::to_bits),
                    r.to_array().map(f64::to_bits)
                );
            }
        }
    }

    /// Times the Hessian product on the generic (`cargo test --release --lib -- --ignored
    /// hessian_product_cost --nocapture`): per-spring scatter, row gather, row gather in SIMD.
    #[test]
    #[ignore = "a timing, not a test"]
    fn hessian_product_cost() {
        let model = crate::model::build::build_generic().model;
        let mut anim = crate::sim::Animator::new(&model).unwrap();
        let e = crate::sim::expression::require("happiness").unwrap();
        anim.set_expression(&e).unwrap();
        let skin = anim.skin();
        let n = skin.x.len();
        let mut h = Hessian::new(n, &skin.springs);
        skin.build_hessian(&skin.x, &mut h);
        h.set_shift(0.0);
        let v = probe(n);
        let mut out = vec![DVec3::ZERO; n];
        let avx2 = h.avx2;
        let mut best = [f64::INFINITY; 3];
        for _ in 0..20 {
            for (variant, best) in best.iter_mut().enumerate() {
                let t = std::time::Instant::now();
                for _ in 0..100 {
                    match variant {
                        0 => out = scatter_product(skin, &h, &v[..n]),
                        1 => {
                            h.avx2 = false;
                            h.apply_dot(&v, &mut out);
                        }
                        _ => {
                            h.avx2 = avx2;
                            h.apply_dot(&v, &mut out);
                        }
                    }
                    std::hint::black_box(&out);
                }
                *best = best.min(t.elapsed().as_secs_f64() * 1e4);
            }
        }
        println!(
            "H v on the generic ({n} vertices, {} springs), best of 20 × 100, µs: scatter {:.1}, \
             row gather {:.1}, row gather SIMD {:.1} (AVX2 {avx2})",
            skin.springs.len(),
            best[0],
            best[1],
            best[2]
        );
    }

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

    #[test]
    fn cross_springs_span_each_interior_edge() {
        let tris = vec![[0, 1, 2], [0, 2, 3]];
        assert_eq!(cross_springs(&tris), vec![(1, 3)]);
    }
}
