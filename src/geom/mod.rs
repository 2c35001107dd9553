//! Geometry: triangle meshes, barycentric coordinates, spatial queries (BVH, 2D charts), the cylindrical
//! projection of Eq. 17 and mesh quality. Imports only glam and obvhs: no I/O, no GPU, no UI.

pub mod bary;
pub mod bvh;
pub mod chart2d;
pub mod cylinder;
pub mod mesh;
pub mod quality;
pub mod subdivide;

pub use bary::SurfacePoint;
pub use mesh::TriMesh;
