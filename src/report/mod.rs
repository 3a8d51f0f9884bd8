//! Reports: what every command answers, as typed documents, and how they are drawn.
//!
//! The typed reports ([`KinSample`], [`DynSample`], [`IkReport`], [`SelfMotionReport`],
//! [`EvalReport`], [`TrackReport`], [`PlanReport`], [`TorqueReport`], [`SweepReport`],
//! [`CheckReport`], [`BenchReport`]) are the JSON contract of the command line and what
//! the bindings hand out: plain `Serialize` structs whose fields say their units. Each is
//! built from the domain's result by its `new`; nothing here computes a figure. Non-finite
//! numbers serialise as `null` (JSON has no infinity); the command line prints objects
//! with their keys sorted. [`SCHEMA_VERSION`] names this contract; the README's "JSON
//! schema versions" says what changed between versions.
//!
//! With the `report` feature: SVG figures drawn with plotters (the only plotters user):
//! workspace maps, self-motion plots, motion plots; study reports and side-by-side
//! comparisons in Markdown and HTML; JUnit XML and SARIF of `check`.

mod bench;
pub mod check;
mod clearance;
mod eval;
mod ik;
mod kin;
pub mod motion3d;
mod plan;
mod text;
mod torque;
mod track;
pub mod view3d;

pub use bench::{BenchReport, KernelTime};
pub use check::{CheckReport, FileReport};
pub use clearance::{ClearanceReport, PairReport, min_clearance};
pub use eval::{EvalReport, GridReport, SceneRef, unit as eval_unit};
pub use ik::{
    ComponentReport, GoalReport, IkReport, LockReport, SearchSummary, SelfMotionReport,
    SolutionReport,
};
pub use kin::{DynSample, KinSample, PerSample, TaskMeasures};
pub use plan::PlanReport;
pub use torque::{SweepReport, SweepRow, TorqueReport};
pub use track::TrackReport;

/// The version of the JSON documents the reports serialise to.
pub const SCHEMA_VERSION: u32 = 1;

#[cfg(feature = "report")]
pub mod compare;
#[cfg(feature = "report")]
pub mod files;
#[cfg(feature = "report")]
pub mod gltf;
#[cfg(feature = "report")]
pub mod html3d;
#[cfg(feature = "report")]
pub mod junit;
#[cfg(feature = "report")]
pub mod motion;
#[cfg(feature = "report")]
pub mod plot;
#[cfg(feature = "report")]
pub mod sarif;
#[cfg(feature = "report")]
pub mod scatter;
#[cfg(feature = "report")]
pub mod study;

/// A matrix as row-major nested arrays.
pub fn rows<R: nalgebra::Dim, C: nalgebra::Dim, S: nalgebra::RawStorage<f64, R, C>>(
    m: &nalgebra::Matrix<f64, R, C, S>,
) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}
