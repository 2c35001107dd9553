//! What a synthetic scan should look like: the person (family and seed), the sampling density, the scanner
//! artefacts, the pose and the units (DESIGN §5, `facefit synth`).

/// Fewest triangles `generate` samples; smaller requests are raised to this.
pub const MIN_TRIANGLES: usize = 10_000;
/// Most triangles `generate` samples; larger requests are lowered to this.
pub const MAX_TRIANGLES: usize = 2_000_000;
/// The default density, about that of a consumer face scan.
pub const DEFAULT_TRIANGLES: usize = 120_000;

/// How the scan is placed relative to the generic's frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Pose {
    /// The generic's frame: Y up, face toward +Z, origin where the generic has it.
    #[default]
    Frontal,
    /// A seeded rigid motion: up to ±25° about each axis and up to ±150 mm along each, so no code can
    /// assume the generic's frame.
    Random,
}

/// The length unit of the scan's coordinates.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Units {
    /// Millimetres, the generic's unit.
    #[default]
    Mm,
    /// Metres: every coordinate is the millimetre value / 1000.
    M,
}

impl Units {
    /// Scan units per millimetre.
    pub fn per_mm(self) -> f32 {
        match self {
            Units::Mm => 1.0,
            Units::M => 1e-3,
        }
    }

    /// The unit's symbol as written into scan.obj's header and truth.json: `mm` or `m`.
    pub fn symbol(self) -> &'static str {
        match self {
            Units::Mm => "mm",
            Units::M => "m",
        }
    }
}

/// How the reflectance image and the scan's UVs are laid out.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Atlas {
    /// One frontal photo; the UVs are its projection.
    #[default]
    Single,
    /// Two photos side by side, from the subject's right (left half of the image) and left (right
    /// half), each half-face one UV island, cut at the midline with per-corner UVs (`synth::atlas`).
    TwoView,
}

impl Atlas {
    /// The name `--atlas` takes: `single` or `two-view`.
    pub fn name(self) -> &'static str {
        match self {
            Atlas::Single => "single",
            Atlas::TwoView => "two-view",
        }
    }
}

/// Which family of faces the person is drawn from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Family {
    /// Correlated Farkas-style proportions (`FaceParams::realistic_person`), mild left/right asymmetry,
    /// soft-tissue thickness and a smooth warp of space (`synth::warp`), so that the truth's chart is
    /// not the generic's cylinder.
    #[default]
    Realistic,
    /// Every parameter scaled independently by 0.8–1.2 (`FaceParams::person`), mirror-symmetric, over
    /// the generic's cylindrical chart: the family of earlier figures, reproduced bit for bit.
    Uniform,
}

impl Family {
    /// The name `--family` takes: `realistic` or `uniform`.
    pub fn name(self) -> &'static str {
        match self {
            Family::Realistic => "realistic",
            Family::Uniform => "uniform",
        }
    }
}

/// Everything that determines a synthetic scan; `generate` is a pure function of it.
#[derive(Clone, Debug, PartialEq)]
pub struct SynthOptions {
    /// The family the person is drawn from.
    pub family: Family,
    /// Seeds the person (of `family`), the triangulation's jitter, the noise, the holes and the
    /// pose.
    pub seed: u64,
    /// Requested triangle count of the scan, `MIN_TRIANGLES..=MAX_TRIANGLES`; met within ±5 % (also with
    /// holes, which the sampling density compensates for).
    pub triangles: usize,
    /// Standard deviation of the Gaussian scanner noise along the surface normal, millimetres
    /// (whatever the output units). 0 for none.
    pub noise_mm: f32,
    /// Holes at the nostrils, under the chin, a few random ones, and a ragged border.
    pub holes: bool,
    /// Frontal or a random rigid pose.
    pub pose: Pose,
    /// Output length unit.
    pub units: Units,
    /// Width and height of the reflectance image in pixels (640×480 like the paper's scanner); a
    /// two-view atlas keeps the size and gives each photo half the width.
    pub image_size: (u32, u32),
    /// One frontal photo or the two-view atlas.
    pub atlas: Atlas,
}

impl Default for SynthOptions {
    fn default() -> Self {
        Self {
            family: Family::Realistic,
            seed: 0,
            triangles: DEFAULT_TRIANGLES,
            noise_mm: 0.0,
            holes: false,
            pose: Pose::Frontal,
            units: Units::Mm,
            image_size: (640, 480),
            atlas: Atlas::Single,
        }
    }
}

impl SynthOptions {
    /// The triangle count actually aimed for: the request clamped to `MIN_TRIANGLES..=MAX_TRIANGLES`.
    pub fn target_triangles(&self) -> usize {
        self.triangles.clamp(MIN_TRIANGLES, MAX_TRIANGLES)
    }

    /// The noise σ actually applied, mm: negative and non-finite requests mean none.
    pub fn effective_noise_mm(&self) -> f32 {
        if self.noise_mm.is_finite() && self.noise_mm > 0.0 {
            self.noise_mm
        } else {
            0.0
        }
    }

    /// The image size actually rendered: each side at least 16 pixels and at most 8192.
    pub fn effective_image_size(&self) -> (u32, u32) {
        (
            self.image_size.0.clamp(16, 8192),
            self.image_size.1.clamp(16, 8192),
        )
    }
}
