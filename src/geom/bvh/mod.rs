//! Bounding-volume hierarchy over a mesh's triangles: closest ray hit, all hits along a ray and the closest
//! point on the surface. The one wrapper over obvhs in facefit.
//!
//! obvhs builds the tree (PLOC, one core); we copy `Bvh2::nodes` into a layout of our own and walk it
//! ourselves, because the queries are bound by dependent memory reads: four-wide nodes (an obvhs node's
//! grandchildren) whose boxes one SIMD pass measures, laid out depth first, with the children a walk will
//! visit prefetched. A leaf's triangles are stored four to an entry as structure of arrays, so the
//! closest-point walk measures a whole leaf in one branch-free SIMD pass. The closest-point query has no
//! counterpart in obvhs, and the ray walk is ours too because obvhs' slab test replaces tiny direction
//! components by `±1/ε`, which culls boxes a nearly axis-parallel ray really passes through.
//!
//! Files, lowest first: `simd` (the four-wide node and triangle packets and their SIMD measures),
//! `layout` (obvhs' binary tree copied into them), `tree` (`MeshBvh`, its build and what both walks
//! share), then the two queries, `closest` and `ray`. Imports glam and obvhs only, besides `geom`.

mod closest;
mod layout;
mod ray;
mod simd;
mod tree;

pub use closest::ClosestPoint;
pub use ray::RayHit;
pub use tree::MeshBvh;
