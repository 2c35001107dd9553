//! The unit tests' skin: a small curved patch over a concentric "skull".

use glam::{DVec3, Vec3};

use super::params::{SimFrame, SkinParams};
use super::state::Skin;
use crate::geom::TriMesh;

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

/// The patch as a `Skin` in a unit frame with the default parameters.
pub(super) fn skin() -> Skin {
    let (s, k) = patch();
    let frame = SimFrame {
        origin: DVec3::ZERO,
        length: 1.0,
    };
    Skin::new(&s, &k, None, None, frame, SkinParams::default()).unwrap()
}
