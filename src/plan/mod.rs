//! Globally optimal redundancy resolution (seed sections 3.2, 4.2, 4.3): the
//! joint motion along a task path that minimises the integral of |qdot|^2, as boundary
//! value problems solved by shooting over the initial value problems of [`ode`], every
//! root enumerated and refined, checked against a direct transcription
//! ([`transcription`]) and the pseudo-inverse.
//!
//! The four problems ([`Bvp`]):
//! - initial: the start configuration and the initial null-space velocity given;
//! - natural: both ends free on their self-motions; necessary conditions: null-space
//!   velocity zero at both ends. Shooting over the start posture phi (arc length along
//!   each self-motion component at x(0)) with alpha(0) = 0, for the zeros of
//!   alpha(T);
//! - two-point: the configuration given at both ends; shooting over alpha(0) for
//!   n(q_end)^T (q(T) - q_end) = 0 (q(T) is on the end's self-motion already);
//! - periodic (closed paths): q(T) = q(0) and qdot(T) = qdot(0); a two-dimensional
//!   Newton search over (phi, alpha(0)) from a grid of seeds.
//!
//! Shooting scans its parameters, brackets every sign change, refines each root, and
//! rejects spurious ones (a sign change through a pole, a root that does not meet the
//! boundary conditions, a duplicate); every solution is reported with its cost, least
//! first. Costs are rad^2/s (per cycle for a periodic problem).

pub mod ode;
pub mod shooting;
mod solve;
pub mod transcription;

pub use ode::{Formulation, Motion, PlanOde};
pub use solve::solve;

/// Which boundary value problem.
#[derive(Debug, Clone, PartialEq)]
pub enum Bvp {
    /// Start configuration given (the plan's start) and initial null-space velocity
    /// alpha0 (r values, rad/s).
    Initial {
        alpha0: Vec<f64>,
    },
    Natural,
    /// Start given (the plan's start), end given.
    TwoPoint {
        end: End,
    },
    Periodic,
}

/// Which boundary value problem, by name (`initial`, `natural`, `two-point`,
/// `periodic`), before its data is given.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BvpKind {
    Initial,
    Natural,
    TwoPoint,
    Periodic,
}

impl std::str::FromStr for BvpKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Ok(match s {
            "initial" => Self::Initial,
            "natural" => Self::Natural,
            "two-point" => Self::TwoPoint,
            "periodic" => Self::Periodic,
            _ => {
                return Err(format!(
                    "`{s}`: expected initial, natural, two-point or periodic"
                ));
            }
        })
    }
}

impl Bvp {
    /// The problem of `kind`: `alpha0` for an initial-value one, `end` (None: where the
    /// pseudo-inverse ends) for a two-point one.
    pub fn of(kind: BvpKind, alpha0: &[f64], end: Option<&[f64]>) -> Self {
        match kind {
            BvpKind::Initial => Bvp::Initial {
                alpha0: alpha0.to_vec(),
            },
            BvpKind::Natural => Bvp::Natural,
            BvpKind::Periodic => Bvp::Periodic,
            BvpKind::TwoPoint => Bvp::TwoPoint {
                end: end.map_or(End::WherePinvEnds, |e| End::At(e.to_vec())),
            },
        }
    }
}

/// The end configuration of a two-point problem.
#[derive(Debug, Clone, PartialEq)]
pub enum End {
    /// This configuration (rad, m).
    At(Vec<f64>),
    /// Where the pseudo-inverse (the resolver's default settings) ends from the start
    /// after one cycle.
    WherePinvEnds,
}

impl End {
    /// The configuration, once known.
    pub fn configuration(&self) -> Option<&[f64]> {
        match self {
            End::At(q) => Some(q),
            End::WherePinvEnds => None,
        }
    }
}

impl Bvp {
    pub fn name(&self) -> &'static str {
        match self {
            Bvp::Initial { .. } => "initial",
            Bvp::Natural => "natural",
            Bvp::TwoPoint { .. } => "two-point",
            Bvp::Periodic => "periodic",
        }
    }
}

/// Why a plan could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PlanError {
    #[error("the task leaves no redundancy (r = {0}): there is nothing to optimise")]
    NotRedundant(isize),
    #[error("this boundary value problem needs one degree of redundancy, the task leaves {0}")]
    NotRedundantByOne(isize),
    #[error(
        "the redundancy parameter fails to parametrise the self-motion at t = {t} s (a removable singularity of the reduced form)"
    )]
    RemovableSingularity { t: f64 },
    #[error("integration failed: {0}")]
    Integration(String),
    #[error("{0}")]
    Options(String),
    #[error("a periodic problem needs a closed path (it must end where it starts)")]
    OpenPath,
}

/// One solution of a boundary value problem.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// Integral of |qdot|^2 dt, rad^2/s.
    pub cost: f64,
    pub q_start: Vec<f64>,
    pub qdot_start: Vec<f64>,
    pub q_end: Vec<f64>,
    pub qdot_end: Vec<f64>,
    /// The shooting parameters that give it (phi: arc length on the start's
    /// self-motion component; alpha0: initial null-space velocity).
    pub phi: Option<f64>,
    pub component: Option<usize>,
    pub alpha0: Vec<f64>,
    /// How well it meets its boundary conditions (the shooting residual's norm).
    pub residual: f64,
    pub max_position_error: f64,
    pub max_orientation_error: f64,
    pub motion: Motion,
}

/// A sample of the shooting landscape.
#[derive(Debug, Clone, PartialEq)]
pub struct LandscapePoint {
    pub component: usize,
    /// phi (natural, periodic) or alpha0 (two-point).
    pub parameter: f64,
    pub alpha0: f64,
    /// None where the initial value problem failed.
    pub cost: Option<f64>,
    pub residual: Option<f64>,
}

/// Settings of a plan.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanOptions {
    pub bvp: Bvp,
    pub formulation: Formulation,
    /// Shooting samples per self-motion component (natural, periodic) or over alpha0
    /// (two-point).
    pub scan: usize,
    /// alpha0 is scanned over [-range, range], rad/s (default from the path).
    pub alpha_range: Option<f64>,
    /// Nodes of the direct transcription (0: none).
    pub transcription_nodes: usize,
    /// Relative tolerance of the integrator.
    pub rtol: f64,
}

impl Default for PlanOptions {
    fn default() -> Self {
        Self {
            bvp: Bvp::Natural,
            formulation: Formulation::Direct,
            scan: 32,
            alpha_range: None,
            transcription_nodes: 80,
            rtol: 1e-10,
        }
    }
}

/// A solved boundary value problem.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Plan {
    pub bvp: String,
    /// Every solution found, least cost first.
    pub solutions: Vec<Solution>,
    /// The pseudo-inverse along the same path from the same start (per cycle for a
    /// periodic problem: the orbit repeated pinv loops settle into).
    pub pinv_cost: f64,
    pub pinv: Motion,
    /// The direct transcription's optimum (None when not run), and its cost started from
    /// the pseudo-inverse alone.
    pub transcription_cost: Option<f64>,
    pub transcription_cost_from_pinv: Option<f64>,
    pub landscape: Vec<LandscapePoint>,
    /// Initial value problems solved.
    pub evaluations: usize,
}
