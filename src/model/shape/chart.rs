//! The chart every person shares and `FaceShape`, one person's face over it: the person warp (exact at
//! the anatomical levels and widths) and where the landmarks, the eye openings and the jaw line lie in
//! the chart. The surface itself is built in `surface`, `relief` and `eyes`.

use glam::Vec2;

use super::curves::{piecewise_linear, smoothstep};
use super::head::{phi_of_x, Levels};
use super::params::FaceParams;

/// The chart's radius: chart `u` is this times the generic's cylindrical angle, so chart units are
/// about millimetres on the face.
pub const CHART_RADIUS_MM: f32 = 80.0;

/// Largest cylindrical angle of the chart (just short of the ears), radians.
const PHI_MAX: f32 = 1.55;
/// Chart depth below the generic's gnathion (under the chin and down the neck at the sides).
const CHART_BELOW_GNATHION_MM: f32 = 42.0;

/// One face of the family: its parameters and the quantities derived from them once.
#[derive(Clone, Debug)]
pub struct FaceShape {
    /// The parameters this shape was built from.
    pub params: FaceParams,
    pub(super) levels: Levels,
    /// Generic → person knots of the vertical warp (chart v → Y).
    pub(super) v_knots: ([f32; 11], [f32; 11]),
    /// Generic → person knots of the lateral warp at the eye line (chart u → φ).
    pub(super) eye_knots: ([f32; 5], [f32; 5]),
    /// Generic → person knots of the lateral warp at the mouth line.
    pub(super) mouth_knots: ([f32; 3], [f32; 3]),
    /// Eye centre (mid en–ex) x, for the left eye (+x).
    pub(super) eye_x: f32,
    pub(super) en_x: f32,
    pub(super) ex_x: f32,
    /// Corneal apex z before the final shift.
    pub(super) eye_apex_z: f32,
    /// Shift along z that puts the mid-eye point at z = 0.
    pub(super) z_shift: f32,
}

/// The generic's chart position of the levels and widths (chart = generic physical coordinates).
struct GenericChart {
    levels: Levels,
    en_u: f32,
    ex_u: f32,
    eye_u: f32,
    ch_u: f32,
}

impl GenericChart {
    fn new() -> Self {
        let g = FaceParams::generic();
        let levels = Levels::of(&g);
        let phi = |x: f32, y: f32| CHART_RADIUS_MM * phi_of_x(&g, x, y);
        Self {
            levels,
            en_u: phi(g.intercanthal_width_mm / 2.0, 0.0),
            ex_u: phi(g.biocular_width_mm / 2.0, 0.0),
            eye_u: phi((g.intercanthal_width_mm + g.biocular_width_mm) / 4.0, 0.0),
            ch_u: phi(g.mouth_width_mm / 2.0, levels.stomion),
        }
    }

    /// The generic's levels, computed on demand (cheap).
    fn levels_cached() -> Levels {
        Levels::of(&FaceParams::generic())
    }
}

impl FaceShape {
    /// Precomputes the warp and the eye placement of `params`.
    pub fn new(params: FaceParams) -> Self {
        let generic = GenericChart::new();
        let levels = Levels::of(&params);
        let p = &params;
        let eye_x = (p.intercanthal_width_mm + p.biocular_width_mm) / 4.0;
        let en_x = p.intercanthal_width_mm / 2.0;
        let ex_x = p.biocular_width_mm / 2.0;
        let phi_umax = PHI_MAX * CHART_RADIUS_MM;
        let eye_knots = (
            [0.0, generic.en_u, generic.eye_u, generic.ex_u, phi_umax],
            [
                0.0,
                phi_of_x(p, en_x, 0.0),
                phi_of_x(p, eye_x, 0.0),
                phi_of_x(p, ex_x, 0.0),
                PHI_MAX,
            ],
        );
        let mouth_knots = (
            [0.0, generic.ch_u, phi_umax],
            [
                0.0,
                phi_of_x(p, p.mouth_width_mm / 2.0, levels.stomion),
                PHI_MAX,
            ],
        );
        let mut shape = Self {
            params: params.clone(),
            levels,
            v_knots: (generic.levels.knots(), levels.knots()),
            eye_knots,
            mouth_knots,
            eye_x,
            en_x,
            ex_x,
            eye_apex_z: 0.0,
            z_shift: 0.0,
        };
        let (_, bz) = shape.section(phi_of_x(p, eye_x, 0.0), 0.0);
        shape.eye_apex_z = bz + shape.brow_and_socket(eye_x, 0.0) - p.eye_recess_mm;
        let en = shape.point_unshifted(shape.physical_point(en_x, 0.0));
        let ex = shape.point_unshifted(shape.physical_point(ex_x, 0.0));
        shape.z_shift = -(en.z + ex.z) / 2.0;
        shape
    }

    /// The chart's bounds `(min, max)`: ear to ear in `u`, below the chin to mid-forehead in `v`.
    pub fn chart_bounds() -> (Vec2, Vec2) {
        let g = Levels::of(&FaceParams::generic());
        let u = PHI_MAX * CHART_RADIUS_MM;
        (
            Vec2::new(-u, g.gnathion - CHART_BELOW_GNATHION_MM),
            Vec2::new(u, g.top),
        )
    }

    /// Chart position of a landmark (`io::landmarks::LANDMARK_NAMES`) or an evaluation point (DESIGN §3:
    /// `pronasale`, `subnasale`, `nasion`, `labrale_superius`, `labrale_inferius`, `pogonion`,
    /// `gnathion`, `right_brow_mid`, `left_brow_mid`, and `stomion`). The same for every person.
    pub fn landmark_chart(name: &str) -> Option<Vec2> {
        let g = GenericChart::new();
        let l = &g.levels;
        let c = match name {
            "right_eye_outer" => Vec2::new(-g.ex_u, 0.0),
            "right_eye_inner" => Vec2::new(-g.en_u, 0.0),
            "left_eye_inner" => Vec2::new(g.en_u, 0.0),
            "left_eye_outer" => Vec2::new(g.ex_u, 0.0),
            "mouth_right" => Vec2::new(-g.ch_u, l.stomion),
            "mouth_left" => Vec2::new(g.ch_u, l.stomion),
            "pronasale" => Vec2::new(0.0, l.pronasale),
            "subnasale" => Vec2::new(0.0, l.subnasale),
            "nasion" => Vec2::new(0.0, l.nasion),
            "labrale_superius" => Vec2::new(0.0, l.labrale_superius),
            "labrale_inferius" => Vec2::new(0.0, l.labrale_inferius),
            "stomion" => Vec2::new(0.0, l.stomion),
            "pogonion" => Vec2::new(0.0, l.pogonion),
            "gnathion" => Vec2::new(0.0, l.gnathion),
            "right_brow_mid" => Vec2::new(-g.eye_u, l.brow),
            "left_brow_mid" => Vec2::new(g.eye_u, l.brow),
            _ => return None,
        };
        Some(c)
    }

    /// Chart point of the left eye's opening boundary at parameter `t` in [0, 1) around it (0 = en,
    /// 0.5 = ex; upper lid first), for the builder's eye loops. Mirror `u` for the right eye.
    pub fn eye_opening_chart(t: f32) -> Vec2 {
        let g = FaceShape::new(FaceParams::generic());
        let (x, y) = g.eye_opening_boundary(t);
        Vec2::new(CHART_RADIUS_MM * phi_of_x(&g.params, x, y), y)
    }

    /// The chart point of a frontal position `(x, Y)` of the generic (x ≥ 0, above the jaw line).
    pub fn generic_chart_of(x: f32, y: f32) -> Vec2 {
        Vec2::new(
            CHART_RADIUS_MM * phi_of_x(&FaceParams::generic(), x.abs(), y) * x.signum(),
            y,
        )
    }

    /// Chart height where the surface turns under the jaw, at chart column `u` (the generic's mandible
    /// lower border; gnathion lies 45° round the turn at the front).
    pub fn jaw_line_chart(u: f32) -> f32 {
        let g = FaceShape::new(FaceParams::generic());
        g.jaw_line(u.abs() / CHART_RADIUS_MM)
    }

    /// Warps a chart point (u ≥ 0) to the person's angle φ and linear height Y.
    pub(super) fn warp(&self, c: Vec2) -> (f32, f32) {
        let y = piecewise_linear(&self.v_knots.0, &self.v_knots.1, c.y);
        let gl = &GenericChart::levels_cached();
        let w = smoothstep(-5.0, gl.stomion + 5.0, c.y);
        let w = 1.0 - w; // 1 at the eyes, 0 at the mouth
        let phi_eye = piecewise_linear(&self.eye_knots.0, &self.eye_knots.1, c.x);
        let phi_mouth = piecewise_linear(&self.mouth_knots.0, &self.mouth_knots.1, c.x);
        (w * phi_eye + (1.0 - w) * phi_mouth, y)
    }

    /// The person's (φ, Y) of a frontal position above the jaw line.
    pub(super) fn physical_point(&self, x: f32, y: f32) -> (f32, f32) {
        (phi_of_x(&self.params, x, y), y)
    }
}
