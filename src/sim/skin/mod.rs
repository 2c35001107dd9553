//! `Skin`: the mass–spring skin of paper §2 (after Zhang et al. 2003) and its two solvers.
//!
//! **What is simulated.** Point masses at the skin vertices (lumped from the triangle areas), and
//! an energy made of
//! - *edge springs* on every mesh edge with the biphasic law of
//!   [`Biphasic`](crate::sim::law::Biphasic) (the paper's nonlinear stress–strain springs);
//! - *cross (bending) springs* between the two vertices opposite each interior edge, which resist
//!   folding about that edge, so the thin sheet neither collapses nor buckles into creases;
//! - *tissue springs* from every vertex to its skull anchor (the closest skull point, found at
//!   setup, or the rig's own anchors on an adapted model: `sim::anchor`): stiff along the anchor
//!   direction (the fat and muscle layer resists compression and lifting) and soft across it (skin
//!   slides over the skull). Their stiffness is per unit strain of the tissue thickness, so thin
//!   tissue (forehead) holds harder than thick tissue (cheeks);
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
//! **Adapted skins.** Strain is measured against the rest lengths of a reference skin, and the
//! lumped areas are its: the generic an adapted model came from (`Rig::reference`), the skin itself
//! otherwise. An adapted face then has its generic's stiffness and force density vertex for vertex,
//! wherever the fit stretched it (see `build::reference_scale`).
//!
//! **Units.** Internally every position is divided by the model's inter-ocular distance (IOD) about
//! the eye midpoint ([`SimFrame`]): a model in metres and the same model in millimetres run the
//! identical computation. Tension is per unit strain, muscle force per unit of the edge stiffness, so
//! no parameter has a length in it (DESIGN §2).
//!
//! **Integrators.**
//! - [`Skin::step`] (playback, `explicit`) integrates the dynamics with semi-implicit Euler in
//!   substeps sized for the soft stiffness, and takes what is stiffer only where the skin is
//!   strained far implicitly, so each substep is one pass over the springs.
//! - [`Skin::solve_equilibrium`] (statics, `newton`) minimises `E` directly with Newton's method
//!   and preconditioned conjugate gradients, every iterate lowering the energy.
//!
//! **Files**, each importing only those listed before it: `params` (frame, parameters, pulls),
//! `state` (the `Skin` and the per-element data its phases share), then the phases: `build`
//! (setup), `inputs` (pose, eyeballs, pulls), `forces` (energy and `−∇E`), `explicit` (playback),
//! `hessian` (`∇²E` and its SIMD product), `cg` (the linear solve), `newton` (statics).

mod build;
mod cg;
mod explicit;
#[cfg(test)]
mod fixture;
mod forces;
mod hessian;
mod inputs;
mod newton;
mod params;
mod state;

pub use newton::EquilibriumReport;
pub use params::{Pull, SimFrame, SkinParams, AREA_FLOOR, SLIVER_QUALITY};
pub use state::Skin;
