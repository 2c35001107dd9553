//! What the scan generator needs of a face: a surface over a 2D chart, its colours, and where its
//! nostrils are; plus the generic's vertices and named points as chart coordinates.
//!
//! The chart is the parametric face family's (`model::shape`): the same chart coordinate is the same
//! anatomical point on every person, which is what makes the ground truth exact.

use std::collections::BTreeMap;

use glam::{Vec2, Vec3};

/// A face surface over a rectangular chart, in millimetres in the generic's frame (Y up, face toward
/// +Z), defined and watertight over the whole rectangle.
pub trait FaceSurface: Sync {
    /// The chart rectangle `(min, max)`.
    fn chart_bounds(&self) -> (Vec2, Vec2);
    /// The surface point at chart coordinate `c`.
    fn point(&self, c: Vec2) -> Vec3;
    /// The skin's reflectance at `c`: sRGB in [0, 1].
    fn albedo(&self, c: Vec2) -> Vec3;
    /// How much `c` is inside a nostril, in [0, 1] (scanners see nothing there).
    fn nostril(&self, c: Vec2) -> f32;
}

/// The generic model's skin vertices and named points as chart coordinates, the bridge that turns a
/// person's surface into the generic's ground-truth correspondence.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct GenericCharts {
    /// Chart coordinate of each generic skin vertex, in the generic's vertex order.
    pub skin: Vec<Vec2>,
    /// Chart coordinates of the six landmarks (DESIGN §3).
    pub landmarks: BTreeMap<String, Vec2>,
    /// Chart coordinates of the evaluation points (DESIGN §3).
    pub evaluation_points: BTreeMap<String, Vec2>,
}
