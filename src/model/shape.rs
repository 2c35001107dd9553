//! The parametric face family (DESIGN §6), shared by the generic model's builder and the synthetic-scan
//! generator: a smooth head surface over a fixed 2D chart plus anatomical features as smooth localised
//! terms, every parameter in millimetres and tied to an anthropometric figure.
//!
//! The chart is the same for every person. It is the generic's own cylindrical chart, `u = R · φ`
//! (φ the angle about a vertical axis inside the head, `R = CHART_RADIUS_MM`, positive toward the
//! subject's left, +x) and `v` = height in mm. A person maps the chart through a warp that is exact at the
//! anatomical levels (nasion, subnasale, stomion, ...) and widths (en, ex, ch): chart point `c` is the same
//! anatomical point on every person, and the generic's warp is the identity.
//!
//! Surface construction, for chart point `c` of a person:
//! 1. warp `c` to the person's angle φ and height `Y`;
//! 2. a horizontal superellipse cross-section of half-width `W(Y)` and front depth `D(Y)` gives the
//!    base point; the midline profile (forehead slope, face plane) sets `D(Y)`;
//! 3. features (brow ridge, eye sockets and lids over the eyeballs, nose dorsum, tip and alae,
//!    cheekbones, philtrum, lip lobes, mentolabial sulcus, chin) displace it along +z, as a height field
//!    over the frontal coordinates `(x, Y)`, faded out toward the ears;
//! 4. below the jaw line the surface turns under the chin and the mandible's lower border, runs back
//!    along the submental shelf and then down the neck, so the chin and the jaw line show from the side.
//!
//! Coordinates: millimetres, Y up, the face looks toward +z, the midpoint of the two eye centres (the
//! midpoints of en and ex) at the origin.

use glam::{Vec2, Vec3};

/// The chart's radius: chart `u` is this times the generic's cylindrical angle, so chart units are
/// about millimetres on the face.
pub const CHART_RADIUS_MM: f32 = 80.0;

/// Largest cylindrical angle of the chart (just short of the ears), radians.
const PHI_MAX: f32 = 1.55;
/// Chart height above the eye line (mid-forehead, below the hairline).
const CHART_TOP_MM: f32 = 62.0;
/// Chart depth below the generic's gnathion (under the chin and down the neck at the sides).
const CHART_BELOW_GNATHION_MM: f32 = 42.0;
/// Superellipse exponent of the horizontal cross-sections (2 = ellipse; larger = flatter face front).
const SECTION_EXPONENT: f32 = 2.6;
/// Radius of the turn under the chin and the mandible's lower border.
const JAW_TURN_RADIUS_MM: f32 = 10.0;
/// Position of the nose tip (pronasale) between nasion (0) and subnasale (1), from Farkas' nasal tip
/// protrusion and nose height: the tip lies about 9 mm above subnasale on a 53 mm nose.
const TIP_FRACTION: f32 = 0.83;
/// Eyeball radius (axial length ≈ 24 mm).
pub const EYEBALL_RADIUS_MM: f32 = 12.0;
/// Lid thickness over the eyeball at the lid margin.
const LID_THICKNESS_MM: f32 = 2.2;

/// The parameters of one face, in millimetres unless named otherwise.
///
/// Generic values are adult means (sexes pooled, rounded) from L. G. Farkas, *Anthropometry of the Head
/// and Face*, 2nd ed., Raven Press 1994 (North American Caucasian norms), where the measurement exists
/// there; the rest (lip fullness, chin and cheekbone prominence, eye recess, forehead slope) are shape
/// amplitudes chosen so that the profile matches the soft-tissue profile norms of the same source
/// (nasal tip protrusion, lip positions) and named as such.
#[derive(Clone, Debug, PartialEq)]
pub struct FaceParams {
    /// en–en, intercanthal width (Farkas: 33.3 male, 31.8 female).
    pub intercanthal_width_mm: f32,
    /// ex–ex, biocular width (Farkas: 91.2 male, 87.8 female).
    pub biocular_width_mm: f32,
    /// ps–pi, height of the palpebral fissure (Farkas: 10.8 male, 10.4 female).
    pub eye_fissure_height_mm: f32,
    /// Height of the nasion above the line through the eye corners.
    pub nasion_height_mm: f32,
    /// n–sn, nose height (Farkas: 54.8 male, 50.6 female).
    pub nose_height_mm: f32,
    /// al–al, nose width (Farkas: 34.9 male, 31.4 female).
    pub nose_width_mm: f32,
    /// sn–prn, nasal tip protrusion (Farkas: 21.0 male, 19.4 female).
    pub nose_protrusion_mm: f32,
    /// sn–sto, upper lip height (Farkas: 22.3 male, 19.9 female).
    pub upper_lip_height_mm: f32,
    /// ch–ch, mouth width (Farkas: 54.5 male, 50.2 female; DESIGN's 50).
    pub mouth_width_mm: f32,
    /// ls–sto, upper vermilion height (Farkas: 8.9 male, 8.4 female).
    pub upper_vermilion_mm: f32,
    /// sto–li, lower vermilion height (Farkas: 9.7 male, 9.4 female).
    pub lower_vermilion_mm: f32,
    /// How far the vermilion lobes stand out from the lip skin (shape amplitude).
    pub lip_fullness_mm: f32,
    /// sto–gn, lower face height (Farkas: 49.8 male, 45.6 female); with n–sn and sn–sto this gives
    /// n–gn ≈ 120 (Farkas: 121.3 male, 112.8 female).
    pub lower_face_height_mm: f32,
    /// Forward prominence of the soft-tissue chin (pogonion) over the face plane (shape amplitude).
    pub chin_projection_mm: f32,
    /// Forward prominence of the cheekbones over the cheek (shape amplitude).
    pub cheekbone_prominence_mm: f32,
    /// Forward prominence of the brow ridge and glabella (shape amplitude).
    pub brow_ridge_mm: f32,
    /// How far the corneal apex sits behind the smooth face surface at the eye centre (shape amplitude).
    pub eye_recess_mm: f32,
    /// zy–zy, face width at the cheekbones (Farkas: 139.1 male, 130.0 female).
    pub face_width_mm: f32,
    /// go–go, mandible width (Farkas: 97.4 male, 90.0 female; here over soft tissue).
    pub jaw_width_mm: f32,
    /// eu–eu, head width (Farkas: 151.1 male, 144.1 female).
    pub head_width_mm: f32,
    /// Depth from the face front to the head's vertical axis: half of g–op, head length (Farkas: 196.8
    /// male, 185.1 female).
    pub head_depth_mm: f32,
    /// Backward inclination of the forehead from the vertical, degrees.
    pub forehead_slope_deg: f32,
}

impl FaceParams {
    /// The generic adult face: Farkas 1994 means (see the field docs).
    pub fn generic() -> Self {
        Self {
            intercanthal_width_mm: 33.0,
            biocular_width_mm: 90.0,
            eye_fissure_height_mm: 10.6,
            nasion_height_mm: 9.0,
            nose_height_mm: 53.0,
            nose_width_mm: 34.0,
            nose_protrusion_mm: 20.0,
            upper_lip_height_mm: 21.0,
            mouth_width_mm: 50.0,
            upper_vermilion_mm: 8.6,
            lower_vermilion_mm: 9.5,
            lip_fullness_mm: 4.0,
            lower_face_height_mm: 47.0,
            chin_projection_mm: 6.0,
            cheekbone_prominence_mm: 4.0,
            brow_ridge_mm: 3.5,
            eye_recess_mm: 4.0,
            face_width_mm: 136.0,
            jaw_width_mm: 100.0,
            head_width_mm: 150.0,
            head_depth_mm: 95.0,
            forehead_slope_deg: 12.0,
        }
    }

    /// A different person: every parameter of the generic scaled by its own factor, uniform in
    /// [0.8, 1.2] (±20 %), deterministic per seed (splitmix64, no global state).
    pub fn person(seed: u64) -> Self {
        let mut rng = SplitMix64(seed ^ 0x6A09_E667_F3BC_C909);
        let g = Self::generic();
        g.zip_with(&g, |v, _| v * (0.8 + 0.4 * rng.next_unit()))
    }

    /// The face a fraction `t` of the way from `self` to `other`, parameter by parameter: with
    /// `t` = 0.5, a person half as far from the generic (tests/sim_adapted.rs compares how an
    /// expression's transfer degrades with that distance).
    pub fn toward(&self, other: &Self, t: f32) -> Self {
        self.zip_with(other, |a, b| a + (b - a) * t)
    }

    /// Each parameter of `self` and `other` through `f`, in field order (which fixes the order of
    /// `person`'s random draws).
    fn zip_with(&self, other: &Self, mut f: impl FnMut(f32, f32) -> f32) -> Self {
        Self {
            intercanthal_width_mm: f(self.intercanthal_width_mm, other.intercanthal_width_mm),
            biocular_width_mm: f(self.biocular_width_mm, other.biocular_width_mm),
            eye_fissure_height_mm: f(self.eye_fissure_height_mm, other.eye_fissure_height_mm),
            nasion_height_mm: f(self.nasion_height_mm, other.nasion_height_mm),
            nose_height_mm: f(self.nose_height_mm, other.nose_height_mm),
            nose_width_mm: f(self.nose_width_mm, other.nose_width_mm),
            nose_protrusion_mm: f(self.nose_protrusion_mm, other.nose_protrusion_mm),
            upper_lip_height_mm: f(self.upper_lip_height_mm, other.upper_lip_height_mm),
            mouth_width_mm: f(self.mouth_width_mm, other.mouth_width_mm),
            upper_vermilion_mm: f(self.upper_vermilion_mm, other.upper_vermilion_mm),
            lower_vermilion_mm: f(self.lower_vermilion_mm, other.lower_vermilion_mm),
            lip_fullness_mm: f(self.lip_fullness_mm, other.lip_fullness_mm),
            lower_face_height_mm: f(self.lower_face_height_mm, other.lower_face_height_mm),
            chin_projection_mm: f(self.chin_projection_mm, other.chin_projection_mm),
            cheekbone_prominence_mm: f(self.cheekbone_prominence_mm, other.cheekbone_prominence_mm),
            brow_ridge_mm: f(self.brow_ridge_mm, other.brow_ridge_mm),
            eye_recess_mm: f(self.eye_recess_mm, other.eye_recess_mm),
            face_width_mm: f(self.face_width_mm, other.face_width_mm),
            jaw_width_mm: f(self.jaw_width_mm, other.jaw_width_mm),
            head_width_mm: f(self.head_width_mm, other.head_width_mm),
            head_depth_mm: f(self.head_depth_mm, other.head_depth_mm),
            forehead_slope_deg: f(self.forehead_slope_deg, other.forehead_slope_deg),
        }
    }
}

/// splitmix64 (Steele, Lea & Flood 2014): a tiny, well-mixed, reproducible generator.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    fn next_unit(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 / (1u64 << 24) as f32
    }
}

/// Feature masks in [0, 1] at a chart point, for colouring.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Features {
    /// Eyebrow hair.
    pub brow: f32,
    /// Lip vermilion.
    pub lips: f32,
    /// Inside the palpebral fissure (the eyeball shows).
    pub eye_opening: f32,
    /// The iris disc (inside the eye opening).
    pub iris: f32,
    /// The nostril openings under the nose tip.
    pub nostril: f32,
}

/// Heights (Y, mm) of the anatomical levels the person warp is exact at, bottom to top.
#[derive(Clone, Copy, Debug)]
struct Levels {
    gnathion: f32,
    pogonion: f32,
    labrale_inferius: f32,
    stomion: f32,
    labrale_superius: f32,
    subnasale: f32,
    pronasale: f32,
    nasion: f32,
    brow: f32,
    top: f32,
}

impl Levels {
    fn of(p: &FaceParams) -> Self {
        let nasion = p.nasion_height_mm;
        let subnasale = nasion - p.nose_height_mm;
        let stomion = subnasale - p.upper_lip_height_mm;
        let gnathion = stomion - p.lower_face_height_mm;
        Self {
            gnathion,
            pogonion: gnathion + 0.3 * p.lower_face_height_mm,
            labrale_inferius: stomion - p.lower_vermilion_mm,
            stomion,
            labrale_superius: stomion + p.upper_vermilion_mm,
            subnasale,
            pronasale: subnasale + (1.0 - TIP_FRACTION) * p.nose_height_mm,
            nasion,
            brow: nasion + 1.1 * p.eye_fissure_height_mm,
            top: nasion + (CHART_TOP_MM - 9.0) * p.nose_height_mm / 53.0,
        }
    }

    fn knots(&self) -> [f32; 11] {
        [
            self.gnathion,
            self.pogonion,
            self.labrale_inferius,
            self.stomion,
            self.labrale_superius,
            self.subnasale,
            self.pronasale,
            0.0,
            self.nasion,
            self.brow,
            self.top,
        ]
    }
}

/// One face of the family: its parameters and the quantities derived from them once.
#[derive(Clone, Debug)]
pub struct FaceShape {
    /// The parameters this shape was built from.
    pub params: FaceParams,
    levels: Levels,
    /// Generic → person knots of the vertical warp (chart v → Y).
    v_knots: ([f32; 11], [f32; 11]),
    /// Generic → person knots of the lateral warp at the eye line (chart u → φ).
    eye_knots: ([f32; 5], [f32; 5]),
    /// Generic → person knots of the lateral warp at the mouth line.
    mouth_knots: ([f32; 3], [f32; 3]),
    /// Eye centre (mid en–ex) x, for the left eye (+x).
    eye_x: f32,
    en_x: f32,
    ex_x: f32,
    /// Corneal apex z before the final shift.
    eye_apex_z: f32,
    /// Shift along z that puts the mid-eye point at z = 0.
    z_shift: f32,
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

    /// The surface point (mm) at chart point `c`; defined and smooth over the whole chart, including the
    /// eye openings (the eyeball's front) and the mouth (closed lips). Exactly mirror-symmetric:
    /// `point((-u, v))` is `point((u, v))` with x negated.
    pub fn point(&self, c: Vec2) -> Vec3 {
        let (phi, y) = self.warp(Vec2::new(c.x.abs(), c.y));
        let mut p = self.point_unshifted((phi, y));
        p.z += self.z_shift;
        if c.x < 0.0 {
            p.x = -p.x;
        }
        p
    }

    /// Feature masks at chart point `c`.
    pub fn features(&self, c: Vec2) -> Features {
        let (phi, y_lin) = self.warp(Vec2::new(c.x.abs(), c.y));
        let (x, _) = self.section(phi, y_lin);
        let p = &self.params;
        let l = &self.levels;
        let below_jaw = (self.jaw_line(phi) - y_lin).max(0.0);
        let on_face = 1.0 - smoothstep(0.0, 6.0, below_jaw);
        let eye = self.eye_opening_mask(x, y_lin);
        let iris_r = ((x - self.eye_x).powi(2) + y_lin.powi(2)).sqrt();
        let iris = eye * (1.0 - smoothstep(5.4, 6.2, iris_r));
        // Eyebrow: an arched band over the upper orbital rim, from above en to beyond ex.
        let t = (x - (self.en_x - 4.0)) / (self.ex_x + 8.0 - (self.en_x - 4.0));
        let arch = l.brow + 0.35 * p.eye_fissure_height_mm * (std::f32::consts::PI * t).sin();
        let thickness = 3.4 * (1.0 - (2.0 * t - 0.8).powi(2)).max(0.0).sqrt() + 0.6;
        let brow = if (0.0..=1.0).contains(&t) {
            1.0 - smoothstep(thickness * 0.6, thickness, (y_lin - arch).abs())
        } else {
            0.0
        };
        let lips = self.vermilion_mask(x, y_lin);
        let nostril = {
            let nx = (x - 0.2 * p.nose_width_mm) / (0.1 * p.nose_width_mm);
            let ny = (y_lin - (l.subnasale + 2.5)) / 2.2;
            1.0 - smoothstep(0.6, 1.0, (nx * nx + ny * ny).sqrt())
        };
        Features {
            brow: brow * on_face,
            lips: lips * on_face,
            eye_opening: eye,
            iris,
            nostril: nostril * on_face,
        }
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

    /// The left eyeball's centre and radius (mm, in the same frame as `point`); mirror x for the right.
    pub fn eyeball(&self) -> (Vec3, f32) {
        (
            Vec3::new(
                self.eye_x,
                0.0,
                self.eye_apex_z - EYEBALL_RADIUS_MM + self.z_shift,
            ),
            EYEBALL_RADIUS_MM,
        )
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

    /// The outward unit normal of the surface at chart point `c` (central differences in the chart).
    pub fn normal(&self, c: Vec2) -> Vec3 {
        let h = 0.05;
        let du = self.point(c + Vec2::new(h, 0.0)) - self.point(c - Vec2::new(h, 0.0));
        let dv = self.point(c + Vec2::new(0.0, h)) - self.point(c - Vec2::new(0.0, h));
        du.cross(dv).normalize_or_zero()
    }

    /// The outward unit normal of the bony surface (`bone_point`) at chart point `c`.
    pub fn normal_bone(&self, c: Vec2) -> Vec3 {
        let h = 0.05;
        let du = self.bone_point(c + Vec2::new(h, 0.0)) - self.bone_point(c - Vec2::new(h, 0.0));
        let dv = self.bone_point(c + Vec2::new(0.0, h)) - self.bone_point(c - Vec2::new(0.0, h));
        du.cross(dv).normalize_or_zero()
    }

    /// Warps a chart point (u ≥ 0) to the person's angle φ and linear height Y.
    fn warp(&self, c: Vec2) -> (f32, f32) {
        let y = piecewise_linear(&self.v_knots.0, &self.v_knots.1, c.y);
        let gl = &GenericChart::levels_cached();
        let w = smoothstep(-5.0, gl.stomion + 5.0, c.y);
        let w = 1.0 - w; // 1 at the eyes, 0 at the mouth
        let phi_eye = piecewise_linear(&self.eye_knots.0, &self.eye_knots.1, c.x);
        let phi_mouth = piecewise_linear(&self.mouth_knots.0, &self.mouth_knots.1, c.x);
        (w * phi_eye + (1.0 - w) * phi_mouth, y)
    }

    /// The person's (φ, Y) of a frontal position above the jaw line.
    fn physical_point(&self, x: f32, y: f32) -> (f32, f32) {
        (phi_of_x(&self.params, x, y), y)
    }

    /// The surface at (φ ≥ 0, Y) before the z shift.
    fn point_unshifted(&self, at: (f32, f32)) -> Vec3 {
        self.surface(at, true)
    }

    /// The bony relief only (no nose, lips or lids; the eye openings smoothed over): what the skull's
    /// outer surface parallels, for chart point `c`.
    pub fn bone_point(&self, c: Vec2) -> Vec3 {
        let (phi, y) = self.warp(Vec2::new(c.x.abs(), c.y));
        let mut p = self.surface((phi, y), false);
        p.z += self.z_shift;
        if c.x < 0.0 {
            p.x = -p.x;
        }
        p
    }

    /// The surface at (φ ≥ 0, Y) before the z shift; `soft` adds the soft-tissue features.
    fn surface(&self, (phi, y_lin): (f32, f32), soft: bool) -> Vec3 {
        let jaw_y = self.jaw_line(phi);
        if y_lin >= jaw_y {
            let (x, z) = self.section(phi, y_lin);
            let fade = front_fade(phi);
            Vec3::new(x, y_lin, z + fade * self.relief(x, y_lin, z, soft))
        } else {
            // Below the jaw line: turn under (radius R), run back along the shelf, turn down the neck.
            let t = jaw_y - y_lin;
            let (x, z) = self.section(phi, jaw_y);
            let fade = front_fade(phi);
            let top = Vec3::new(x, jaw_y, z + fade * self.relief(x, jaw_y, z, soft));
            let inward = {
                // Along increasing φ the section runs from the front (+z) toward +x; turning its
                // tangent (tx, tz) to (tz, −tx) points toward the axis.
                // Central difference, mirrored across φ = 0, so the midline's normal has no x part.
                let h = 1e-3;
                let (x1, z1) = self.section(phi + h, jaw_y);
                let (x0, z0) = self.section((phi - h).abs(), jaw_y);
                let x0 = if phi < h { -x0 } else { x0 };
                let tangent = Vec2::new(x1 - x0, z1 - z0).normalize_or_zero();
                Vec2::new(tangent.y, -tangent.x)
            };
            let r = JAW_TURN_RADIUS_MM;
            let arc = std::f32::consts::FRAC_PI_2 * r;
            let shelf = 8.0 + 30.0 * phi.cos().max(0.0).powi(2);
            let r2 = 8.0;
            let arc2 = std::f32::consts::FRAC_PI_2 * r2;
            let (down, back) = if t <= arc {
                let a = t / r;
                (r * a.sin(), r * (1.0 - a.cos()))
            } else if t <= arc + shelf {
                let s = t - arc;
                (r + 0.25 * s, r + s)
            } else if t <= arc + shelf + arc2 {
                let b = (t - arc - shelf) / r2;
                (
                    r + 0.25 * shelf + r2 * (1.0 - b.cos()) + 0.25 * r2 * b.sin(),
                    r + shelf + r2 * b.sin(),
                )
            } else {
                let s = t - arc - shelf - arc2;
                (r + 0.25 * shelf + r2 * 1.25 + s, r + shelf + r2)
            };
            Vec3::new(
                top.x + inward.x * back,
                jaw_y - down,
                top.z + inward.y * back,
            )
        }
    }

    /// Height of the mandible's lower border (where the surface turns under) at angle φ: 45° below
    /// the turn's start is gnathion at the front; it rises to the angle of the jaw near φ ≈ 75°.
    fn jaw_line(&self, phi: f32) -> f32 {
        let front = self.levels.gnathion + JAW_TURN_RADIUS_MM * std::f32::consts::FRAC_PI_4;
        let gonion = self.levels.stomion - 0.35 * self.params.lower_face_height_mm;
        let t = (phi.abs() / 1.3).min(1.0);
        let rise = t * t * (3.0 - 2.0 * t);
        front + (gonion - front) * rise + 25.0 * (phi.abs() - 1.3).max(0.0)
    }

    /// Base cross-section point (x, z) at angle φ ≥ 0 and height Y.
    fn section(&self, phi: f32, y: f32) -> (f32, f32) {
        section_point(&self.params, &self.levels, phi, y)
    }

    /// The brow ridge, glabella and the broad orbital depression: the part of the relief the eyes
    /// are placed against.
    fn brow_and_socket(&self, x: f32, y: f32) -> f32 {
        let p = &self.params;
        let l = &self.levels;
        let brow_y = l.brow - 2.0 + 0.05 * (x - self.eye_x);
        let ridge = p.brow_ridge_mm
            * gauss((y - brow_y) / 6.5)
            * bell((x - self.eye_x + 4.0) / (self.ex_x - self.eye_x + 22.0));
        let glabella =
            0.9 * p.brow_ridge_mm * gauss(x / 11.0) * gauss((y - (l.nasion + 7.0)) / 9.0);
        let socket = -0.6 * p.eye_recess_mm * gauss((x - self.eye_x) / 17.0) * gauss(y / 12.0);
        ridge + glabella + socket
    }

    /// All features as a forward displacement over the base at frontal (x ≥ 0, Y), base depth `z`.
    fn relief(&self, x: f32, y: f32, z: f32, soft: bool) -> f32 {
        let p = &self.params;
        let l = &self.levels;
        let mut d = self.brow_and_socket(x, y);
        if !soft {
            d += p.cheekbone_prominence_mm
                * gauss((x - 0.52 * p.biocular_width_mm) / 15.0)
                * gauss((y - (l.subnasale * 0.45)) / 13.0);
            d += p.chin_projection_mm * gauss(x / 17.0) * gauss((y - l.pogonion) / 13.0);
            return d;
        }
        // Cheekbones: over the zygomatic body, below and lateral to the eye.
        d += p.cheekbone_prominence_mm
            * gauss((x - 0.52 * p.biocular_width_mm) / 15.0)
            * gauss((y - (l.subnasale * 0.45)) / 13.0);
        d += self.nose(x, y);
        d += self.mouth(x, y);
        // Mentolabial sulcus and chin.
        let sulcus_y = l.labrale_inferius - 0.35 * (l.labrale_inferius - l.pogonion);
        d -= 2.2 * gauss((y - sulcus_y) / 5.0) * bell(x / 26.0);
        d += p.chin_projection_mm * gauss(x / 17.0) * gauss((y - l.pogonion) / 13.0);
        // The eye region: lids over the eyeball, the eyeball in the opening.
        let face = z + d;
        let eye_w = self.eye_region_weight(x, y);
        if eye_w > 0.0 {
            let ball = self.eyeball_front(x, y);
            let open = self.eye_opening_mask(x, y);
            let lid = ball + LID_THICKNESS_MM + self.lid_crease(x, y);
            let eye = lid + (ball - lid) * open;
            let blended = face + (eye - face) * eye_w;
            return blended - z;
        }
        d
    }

    /// Nose: dorsum ridge from nasion to tip, the tip lobule, the columella dropping to subnasale, and
    /// the alae.
    fn nose(&self, x: f32, y: f32) -> f32 {
        let p = &self.params;
        let l = &self.levels;
        let s = (l.nasion - y) / (l.nasion - l.subnasale);
        if !(-0.3..=1.15).contains(&s) {
            return 0.0;
        }
        let tip = p.nose_protrusion_mm;
        let root = 0.14 * tip;
        // Dorsum height above the face plane along the nose, rising to the tip, then the columella.
        let h = if s <= TIP_FRACTION {
            let q = (s / TIP_FRACTION).max(0.0);
            root + (tip - root) * q.powf(1.35)
        } else {
            let q = ((s - TIP_FRACTION) / (1.0 - TIP_FRACTION)).min(1.0);
            tip * (1.0 - q * q).max(0.0).sqrt()
        };
        let top_fade = smoothstep(-0.3, 0.02, s);
        let half_width = 7.0 + 9.0 * s.clamp(0.0, 1.0).powf(1.5);
        let dorsum = h * top_fade * bell(x / half_width);
        // Alae: rounded wings beside the tip, above subnasale.
        let ala_x = 0.5 * p.nose_width_mm - 5.5;
        let ala_y = l.subnasale + 5.5;
        let ala = 0.33
            * tip
            * bell(((x - ala_x) / 7.0).hypot((y - ala_y) / 6.5))
            * smoothstep(1.12, 0.95, s);
        let lateral_nostril =
            -1.4 * bell(((x - 0.2 * p.nose_width_mm) / 3.2).hypot((y - l.subnasale - 2.5) / 2.2));
        dorsum.max(ala) + 0.3 * dorsum.min(ala) + lateral_nostril * smoothstep(0.7, 0.95, s)
    }

    /// Lips: the upper lip skin and philtrum sloping forward from subnasale, the vermilion lobes, the
    /// line where the lips meet, and the mouth corners drawn back.
    fn mouth(&self, x: f32, y: f32) -> f32 {
        let p = &self.params;
        let l = &self.levels;
        let half = p.mouth_width_mm / 2.0;
        let across = bell(x / (half + 10.0));
        // Upper lip skin: rises from subnasale toward the vermilion border.
        let s = ((l.subnasale - y) / (l.subnasale - l.labrale_superius)).clamp(0.0, 1.0);
        let skin =
            0.55 * p.lip_fullness_mm * s * s * across * smoothstep(l.stomion - 4.0, l.stomion, y);
        let philtrum = 0.7
            * s
            * (gauss((x - 5.5) / 2.2) - 0.6 * gauss(x / 2.5))
            * smoothstep(l.labrale_superius - 1.0, l.labrale_superius + 2.0, y);
        let lobe = |x: f32| {
            let q = (1.0 - (x / half).powi(2)).max(0.0);
            q.powf(0.6) * smoothstep(0.0, 0.25, q)
        };
        let upper_c = l.stomion + 0.45 * p.upper_vermilion_mm;
        let upper =
            p.lip_fullness_mm * lobe(x) * gauss((y - upper_c) / (0.62 * p.upper_vermilion_mm));
        let lower_c = l.stomion - 0.5 * p.lower_vermilion_mm;
        let lower = 0.95
            * p.lip_fullness_mm
            * lobe(x * 0.97)
            * gauss((y - lower_c) / (0.62 * p.lower_vermilion_mm));
        let crease = -1.8 * gauss((y - l.stomion) / 1.1) * bell(x / (half + 1.5));
        let corner = -2.2 * gauss((x - half) / 6.0) * gauss((y - l.stomion) / 6.0);
        skin + philtrum + upper + lower + crease + corner
    }

    /// Weight of the eye region (lids on the eyeball) at (x, Y): 1 around the opening, 0 away from it.
    fn eye_region_weight(&self, x: f32, y: f32) -> f32 {
        let a = (self.ex_x - self.en_x) / 2.0 + 5.0;
        let b = self.params.eye_fissure_height_mm / 2.0 + 7.0;
        let d = ((x - self.eye_x) / a).hypot(y / b);
        1.0 - smoothstep(0.75, 1.45, d)
    }

    /// The eyeball's visible front as a height field (a paraboloid of the eyeball's curvature, tilted
    /// so the medial canthus sits forward of the lateral one), before the z shift.
    fn eyeball_front(&self, x: f32, y: f32) -> f32 {
        let dx = x - self.eye_x;
        self.eye_apex_z - (dx * dx + y * y) / (2.0 * EYEBALL_RADIUS_MM) - 0.22 * dx
    }

    /// A shallow supratarsal crease above the upper lid.
    fn lid_crease(&self, x: f32, y: f32) -> f32 {
        let t = (x - self.en_x) / (self.ex_x - self.en_x);
        if !(-0.2..=1.2).contains(&t) {
            return 0.0;
        }
        let y_upper = self.upper_lid(t.clamp(0.0, 1.0));
        -0.9 * gauss((y - (y_upper + 3.5)) / 1.4) * bell((t - 0.5) / 0.7)
    }

    /// Upper lid margin height at t ∈ [0, 1] from en to ex (highest a little lateral of centre).
    fn upper_lid(&self, t: f32) -> f32 {
        let h = self.params.eye_fissure_height_mm;
        let q = (4.0 * t * (1.0 - t)).max(0.0);
        0.62 * h * q.powf(0.6) * (1.0 + 0.15 * (t - 0.5))
    }

    /// Lower lid margin height (negative) at t ∈ [0, 1].
    fn lower_lid(&self, t: f32) -> f32 {
        let h = self.params.eye_fissure_height_mm;
        let q = (4.0 * t * (1.0 - t)).max(0.0);
        -0.38 * h * q.powf(0.8) * (1.0 - 0.2 * (t - 0.5))
    }

    /// The opening's boundary at parameter t ∈ [0, 1): upper lid from en (0) to ex (0.5), then the
    /// lower lid back.
    fn eye_opening_boundary(&self, t: f32) -> (f32, f32) {
        let t = t.rem_euclid(1.0);
        if t <= 0.5 {
            let s = t * 2.0;
            (self.en_x + (self.ex_x - self.en_x) * s, self.upper_lid(s))
        } else {
            let s = 2.0 - t * 2.0;
            (self.en_x + (self.ex_x - self.en_x) * s, self.lower_lid(s))
        }
    }

    /// 1 well inside the palpebral fissure, 0 on and outside the lid margins (soft over ~1.2 mm).
    fn eye_opening_mask(&self, x: f32, y: f32) -> f32 {
        let t = (x - self.en_x) / (self.ex_x - self.en_x);
        if !(0.0..=1.0).contains(&t) {
            return 0.0;
        }
        let inside = (self.upper_lid(t) - y).min(y - self.lower_lid(t));
        let len = self.ex_x - self.en_x;
        let inside = inside.min(t * len).min((1.0 - t) * len);
        smoothstep(0.0, 1.2, inside)
    }

    /// 1 on the lip vermilion, 0 on the skin.
    fn vermilion_mask(&self, x: f32, y: f32) -> f32 {
        let p = &self.params;
        let l = &self.levels;
        let half = p.mouth_width_mm / 2.0;
        let q = (1.0 - (x / half).powi(2)).max(0.0);
        // Cupid's bow: the upper border peaks a little beside the midline.
        let bow = 1.0 - 0.12 * gauss(x / 2.5) + 0.08 * gauss((x - 6.0) / 4.0);
        let top = l.stomion + p.upper_vermilion_mm * q.powf(0.55) * bow;
        let bottom = l.stomion - p.lower_vermilion_mm * q.powf(0.6);
        let inside = (top - y).min(y - bottom);
        smoothstep(-0.6, 0.6, inside) * smoothstep(half + 0.5, half - 1.5, x)
    }
}

impl GenericChart {
    /// The generic's levels, computed on demand (cheap).
    fn levels_cached() -> Levels {
        Levels::of(&FaceParams::generic())
    }
}

/// Half-width (mm) of the head's cross-section at height Y: head width above the ears, face width at
/// the cheekbones, mandible width at the jaw angle.
fn half_width(p: &FaceParams, y: f32) -> f32 {
    let l = Levels::of(p);
    let gonion_y = l.stomion - 0.35 * p.lower_face_height_mm;
    let ys = [
        l.gnathion - 30.0,
        l.gnathion,
        gonion_y,
        l.subnasale,
        0.0,
        l.top - 25.0,
        l.top + 20.0,
    ];
    let ws = [
        0.5 * p.jaw_width_mm - 4.0,
        0.5 * p.jaw_width_mm,
        0.5 * p.jaw_width_mm + 6.0,
        0.5 * p.face_width_mm,
        0.5 * p.head_width_mm - 3.0,
        0.5 * p.head_width_mm,
        0.5 * p.head_width_mm - 8.0,
    ];
    smooth_interp(&ys, &ws, y)
}

/// The angle φ ≥ 0 at which the base section at height Y reaches frontal x.
fn phi_of_x(p: &FaceParams, x: f32, y: f32) -> f32 {
    let levels = Levels::of(p);
    let (mut lo, mut hi) = (0.0f32, std::f32::consts::FRAC_PI_2);
    if x <= 0.0 {
        return 0.0;
    }
    // x grows monotonically with φ on the convex section: bisect.
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if section_point(p, &levels, mid, y).0 < x {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Base cross-section point (x, z) at polar angle φ ≥ 0 about the head's axis and height Y: the
/// superellipse |x/W|^n + |(z + A)/D|^n = 1 (W the half-width, D the front depth from the axis at
/// z = −A), parametrised by the polar angle so the chart is regular at the midline.
fn section_point(p: &FaceParams, levels: &Levels, phi: f32, y: f32) -> (f32, f32) {
    let w = half_width(p, y);
    let a = p.head_depth_mm;
    let d = a + profile_of(p, levels, y);
    let (s, c) = phi.sin_cos();
    let n = SECTION_EXPONENT;
    let r = ((s.abs() / w).powf(n) + (c.abs() / d).powf(n)).powf(-1.0 / n);
    (r * s.abs(), -a + r * c)
}

/// The midline profile of the smooth head before features (z at φ = 0): the lower face leans back
/// slightly below the glabella, the forehead slopes back above it and curves over toward the crown.
/// Built from its slope, which eases from one inclination to the other, so the profile is C1.
fn profile_of(p: &FaceParams, levels: &Levels, y: f32) -> f32 {
    let glabella = levels.nasion + 6.0;
    let lower = 0.06;
    let upper = p.forehead_slope_deg.to_radians().tan();
    // dz/dy = lower − (lower + upper)·smoothstep((y − y0)/L) − max(0, y − glabella)/R.
    let (y0, l) = (glabella - 10.0, 30.0);
    let t = (y - y0) / l;
    let eased = if t <= 0.0 {
        0.0
    } else if t <= 1.0 {
        t * t * t - 0.5 * t * t * t * t
    } else {
        t - 0.5
    };
    let h = (y - glabella).max(0.0);
    lower * (y - glabella) - (lower + upper) * l * eased - h * h / (2.0 * 110.0)
}

/// Features fade out toward the ears.
fn front_fade(phi: f32) -> f32 {
    1.0 - smoothstep(0.95, 1.35, phi.abs())
}

/// Piecewise-linear interpolation through increasing knots `xs`, extrapolated with slope 1 beyond.
fn piecewise_linear<const N: usize>(xs: &[f32; N], ys: &[f32; N], x: f32) -> f32 {
    if x <= xs[0] {
        return ys[0] + (x - xs[0]);
    }
    for i in 1..N {
        if x <= xs[i] {
            let t = (x - xs[i - 1]) / (xs[i] - xs[i - 1]);
            return ys[i - 1] + t * (ys[i] - ys[i - 1]);
        }
    }
    ys[N - 1] + (x - xs[N - 1])
}

/// Interpolation through knots with smoothstep easing between them (C1, flat at the knots), constant
/// beyond the ends.
fn smooth_interp(xs: &[f32], ys: &[f32], x: f32) -> f32 {
    if x <= xs[0] {
        return ys[0];
    }
    for i in 1..xs.len() {
        if x <= xs[i] {
            let t = (x - xs[i - 1]) / (xs[i] - xs[i - 1]);
            let t = t * t * (3.0 - 2.0 * t);
            return ys[i - 1] + t * (ys[i] - ys[i - 1]);
        }
    }
    ys[ys.len() - 1]
}

/// Hermite smoothstep from `e0` to `e1` (either order).
fn smoothstep(e0: f32, e1: f32, x: f32) -> f32 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// exp(−r²).
fn gauss(r: f32) -> f32 {
    (-r * r).exp()
}

/// A compact C1 bump: (1 − r²)² for |r| < 1, else 0.
fn bell(r: f32) -> f32 {
    let q = 1.0 - r * r;
    if q > 0.0 {
        q * q
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_generic_has_farkas_proportions_at_its_landmarks() {
        let shape = FaceShape::new(FaceParams::generic());
        let at = |n: &str| shape.point(FaceShape::landmark_chart(n).unwrap());
        let en = at("left_eye_inner").distance(at("right_eye_inner"));
        let ex = at("left_eye_outer").distance(at("right_eye_outer"));
        let ch = at("mouth_left").distance(at("mouth_right"));
        assert!((en - 33.0).abs() < 0.5, "en–en {en}");
        assert!((ex - 90.0).abs() < 0.5, "ex–ex {ex}");
        assert!((ch - 50.0).abs() < 0.5, "ch–ch {ch}");
        let prn = at("pronasale");
        let sn = at("subnasale");
        assert!(
            (prn.z - sn.z - 20.0).abs() < 3.0,
            "tip protrusion {}",
            prn.z - sn.z
        );
        let mid = (at("left_eye_inner")
            + at("left_eye_outer")
            + at("right_eye_inner")
            + at("right_eye_outer"))
            / 4.0;
        assert!(mid.length() < 1e-3, "mid-eye {mid}");
    }

    #[test]
    fn a_person_is_deterministic_and_different() {
        assert_eq!(FaceParams::person(7), FaceParams::person(7));
        assert_ne!(FaceParams::person(7), FaceParams::person(8));
        let g = FaceParams::generic();
        let p = FaceParams::person(7);
        let ratio = p.mouth_width_mm / g.mouth_width_mm;
        assert!((0.8..=1.2).contains(&ratio));
        // The landmarks land on the person's own measurements.
        let shape = FaceShape::new(p.clone());
        let at = |n: &str| shape.point(FaceShape::landmark_chart(n).unwrap());
        let ch = at("mouth_left").distance(at("mouth_right"));
        assert!(
            (ch - p.mouth_width_mm).abs() < 0.5,
            "{ch} vs {}",
            p.mouth_width_mm
        );
    }

    #[test]
    fn half_way_to_a_person_halves_each_difference() {
        let (g, p) = (FaceParams::generic(), FaceParams::person(3));
        assert_eq!(g.toward(&p, 0.0), g);
        let half = g.toward(&p, 0.5);
        let expected = (g.mouth_width_mm + p.mouth_width_mm) / 2.0;
        assert!((half.mouth_width_mm - expected).abs() < 1e-4);
        let expected = (g.face_width_mm + p.face_width_mm) / 2.0;
        assert!((half.face_width_mm - expected).abs() < 1e-4);
        assert!((g.toward(&p, 1.0).nose_height_mm - p.nose_height_mm).abs() < 1e-4);
    }

    #[test]
    fn the_surface_is_mirror_symmetric_and_finite_over_the_chart() {
        for seed in 1..=8 {
            let shape = FaceShape::new(FaceParams::person(seed));
            check_symmetric_and_finite(&shape);
        }
        check_symmetric_and_finite(&FaceShape::new(FaceParams::generic()));
    }

    fn check_symmetric_and_finite(shape: &FaceShape) {
        let (lo, hi) = FaceShape::chart_bounds();
        for i in 0..=40 {
            for j in 0..=40 {
                let c = lo + (hi - lo) * Vec2::new(i as f32 / 40.0, j as f32 / 40.0);
                let p = shape.point(c);
                let q = shape.point(Vec2::new(-c.x, c.y));
                assert!(p.is_finite());
                assert!(
                    (p.x + q.x).abs() < 1e-5
                        && (p.y - q.y).abs() < 1e-5
                        && (p.z - q.z).abs() < 1e-5,
                    "{c} {p} {q}"
                );
            }
        }
    }
}
