//! Why a robot description is not a usable arm: one variant per rule the model checks,
//! each naming the [`Part`] of the description it is about, so that a file adapter can
//! say where that part is written (the model itself knows no files).

use super::range::RangeError;

/// The part of a robot description an error is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Part {
    /// The chain as a whole.
    Chain,
    /// Joint `i` (0-based) and the link it carries.
    Joint(usize),
    /// The tool frame.
    Tool,
    /// The home configuration.
    Home,
    /// The task.
    Task,
    /// The characteristic length L.
    CharacteristicLength,
    /// Gravity.
    Gravity,
}

/// A robot description that does not make a usable arm.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ModelError {
    #[error("an arm needs at least one joint")]
    NoJoints,
    #[error("{count} joints: an arm has at most {max}")]
    TooManyJoints { count: usize, max: usize },
    #[error("duplicate joint name `{name}`")]
    DuplicateName { joint: usize, name: String },
    #[error("joint `{name}`: axis must be a non-zero vector")]
    ZeroAxis { joint: usize, name: String },
    #[error("joint `{name}`: expected lower <= upper limit, found [{lower}, {upper}]")]
    LimitOrder {
        joint: usize,
        name: String,
        lower: f64,
        upper: f64,
    },
    #[error(
        "joint `{name}`: velocity and effort limits must be > 0, found {velocity} and {effort}"
    )]
    Rates {
        joint: usize,
        name: String,
        velocity: f64,
        effort: f64,
    },
    #[error("joint `{name}`: link inertia {why}")]
    Inertia {
        joint: usize,
        name: String,
        why: String,
    },
    #[error("{what}: the rotation is not finite")]
    RotationNotFinite { part: Part, what: String },
    /// A value outside its physical range ([`super::range`]).
    #[error("{source}")]
    OutOfRange {
        part: Part,
        #[source]
        source: RangeError,
    },
    #[error("expected {expected} home values (one per joint), found {found}")]
    HomeLength { expected: usize, found: usize },
    #[error(
        "home value {value} of joint {} (`{name}`) is outside its limits [{lower}, {upper}]",
        .joint + 1
    )]
    HomeOutsideLimits {
        joint: usize,
        name: String,
        value: f64,
        lower: f64,
        upper: f64,
    },
    #[error("task `{task}` does not apply to a {space} arm: expected {expected}")]
    TaskMismatch {
        task: &'static str,
        space: &'static str,
        expected: &'static str,
    },
    #[error(
        "the links have no length: set characteristic_length (m) to scale singularity measures"
    )]
    NoLength,
    #[error(
        "joint `{name}` leaves the plane: a planar arm needs z axes and origins in the xy-plane"
    )]
    LeavesPlane { joint: usize, name: String },
    #[error("the tool point leaves the xy-plane")]
    ToolLeavesPlane,
    #[error("expected {expected} collision bodies (the base and one per joint), found {found}")]
    BodyCount { expected: usize, found: usize },
    #[error("a planar arm's links are capsules: collision bodies need a spatial arm")]
    PlanarBodies,
    #[error("joint {}: the arm has {dof} joints", .joint + 1)]
    LockIndex { joint: usize, dof: usize },
    #[error("joint {} is locked twice", .joint + 1)]
    LockTwice { joint: usize },
    #[error(
        "joint {} (`{name}`) cannot be locked at {value}: outside its limits [{lower}, {upper}]",
        .joint + 1
    )]
    LockOutsideLimits {
        joint: usize,
        name: String,
        value: f64,
        lower: f64,
        upper: f64,
    },
    #[error("self-collision pair [{a}, {b}]: `{unknown}` names no link; links are: {known}")]
    UnknownPairName {
        a: String,
        b: String,
        unknown: String,
        known: String,
    },
}

impl ModelError {
    /// The part of the description the error is about.
    pub fn part(&self) -> Part {
        use ModelError as E;
        match self {
            E::NoJoints | E::TooManyJoints { .. } | E::NoLength => Part::Chain,
            E::DuplicateName { joint, .. }
            | E::ZeroAxis { joint, .. }
            | E::LimitOrder { joint, .. }
            | E::Rates { joint, .. }
            | E::Inertia { joint, .. }
            | E::LeavesPlane { joint, .. }
            | E::LockOutsideLimits { joint, .. } => Part::Joint(*joint),
            E::LockIndex { .. } => Part::Chain,
            E::LockTwice { joint } => Part::Joint(*joint),
            E::RotationNotFinite { part, .. } | E::OutOfRange { part, .. } => *part,
            E::HomeLength { .. } | E::HomeOutsideLimits { .. } => Part::Home,
            E::TaskMismatch { .. } => Part::Task,
            E::ToolLeavesPlane => Part::Tool,
            E::BodyCount { .. } | E::PlanarBodies | E::UnknownPairName { .. } => Part::Chain,
        }
    }

    pub(crate) fn range(part: Part) -> impl Fn(RangeError) -> ModelError {
        move |source| ModelError::OutOfRange { part, source }
    }
}
