//! Errors of the animation layer: what is wrong with a model, an expression or a script, said so a
//! user can fix it.

/// What went wrong while setting up or driving a simulation.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    /// The skin has no triangles or a non-finite vertex.
    #[error("the skin cannot be simulated: {0}")]
    BadSkin(String),
    /// The skull mesh has no vertices, so the skin has nothing to be anchored to.
    #[error("the skull mesh is empty: the skin's tissue layer needs a skull to anchor to")]
    EmptySkull,
    /// The rig does not have the two eyes needed for the model's scale (IOD) and the eyelids.
    #[error("the rig has {0} eyes; it needs the right and the left eye")]
    MissingEyes(usize),
    /// A rig surface point or vertex index is outside the skin.
    #[error("{what} refers to {index}, but the skin has only {count}")]
    OutOfRange {
        /// What holds the bad index (e.g. `muscle zygomaticus_major_left insertion`).
        what: String,
        /// The bad index.
        index: u32,
        /// How many there are.
        count: usize,
    },
    /// An expression or script names a muscle the rig does not have.
    #[error("unknown muscle `{name}`; this model has: {known}")]
    UnknownMuscle {
        /// The name given.
        name: String,
        /// The rig's muscle names, comma-separated.
        known: String,
    },
    /// A contraction or angle is not a finite number.
    #[error("{what} must be a finite number, got {value}")]
    NotFinite {
        /// Which control.
        what: String,
        /// The value given.
        value: f32,
    },
    /// An unknown built-in expression name.
    #[error("unknown expression `{name}`; known: {known}")]
    UnknownExpression {
        /// The name given.
        name: String,
        /// The built-in names, comma-separated.
        known: String,
    },
    /// A malformed animation script.
    #[error("{0}")]
    Script(String),
    /// A malformed ARKit shape file (`sim::arkit`).
    #[error("{0}")]
    Shapes(String),
}
