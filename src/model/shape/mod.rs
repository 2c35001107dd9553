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
//!
//! Files, lowest first: `curves` (1D helpers), `params`, `head` (levels and base sections), `chart`
//! (`FaceShape`, the chart and the person warp), then what is drawn on it: `surface`, `relief`, `eyes`
//! and `features`. Imports glam and `model::rng` only.

mod chart;
mod curves;
mod eyes;
mod features;
mod head;
pub mod params;
mod relief;
mod surface;

pub use chart::{FaceShape, CHART_RADIUS_MM};
pub use eyes::EYEBALL_RADIUS_MM;
pub use features::Features;
pub use params::FaceParams;
