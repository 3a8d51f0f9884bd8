//! Figures of merit of a design in a scene (SPEC "Figures of merit"), on a grid
//! over task-position space: W0 (reachable within limits), W_free (reachable
//! collision-free), `excluded` and `occupied`, per obstacle its shadow and how much and
//! how far the arm reaches behind it, the singular interior and trap, dexterity and
//! self-motion statistics. Measures are areas in m^2 (planar arms) or volumes in m^3
//! (spatial ones), depths m, in the base frame; the tool orientation is the task's fixed
//! one. Every measure comes with an error estimate stated from what was measured.
//!
//! The pipeline, a file each: [`grid`] (the lattice, refused before allocating when too
//! large) -> `refine` (the driver: levels n -> 2n - 1 until every estimate is within the
//! tolerance) -> `level` (one level: `evaluate` at every node with `inherit` from the
//! coarse level, `spread` and `climb` and `window` for free postures the first search
//! missed, `edges` for the sub-cell crossings, `dip` for thin singular bands, `depth`
//! for the reach-behind depth) -> `measure` (`march`ing squares and tetrahedra over the
//! crossings, `hidden` obstacle parts, `shadow` quadrature, the `estimate` of the error)
//! -> [`Figures`]. [`figure`] names the figures, [`requirement`] judges bounds on them.
//! docs/figures-of-merit.md states every definition and the error estimate in full.

mod climb;
mod depth;
mod dip;
mod edges;
mod error;
mod estimate;
mod evaluate;
mod evaluation;
pub mod figure;
mod figures;
pub mod grid;
mod hidden;
mod inherit;
mod level;
mod march;
mod measure;
mod options;
mod plan;
mod refine;
pub mod requirement;
mod sets;
mod shadow;
mod spread;
mod surface;
pub mod tolerance;
mod window;

pub use error::FomError;
pub use evaluate::Cell;
pub use evaluation::Evaluation;
pub use figure::{Figure, Quantity};
pub use figures::{Dexterity, Figures, Measure, ObstacleFom, SelfMotionSummary, Stats};
pub use grid::{Grid, available_memory};
pub use options::{
    ByteSize, ByteSizeError, DEFAULT_EPS, DEFAULT_MAX_NODES, EvalOptions, FIGURES_VERSION,
    STUDY_TOLERANCE, default_resolution, default_tolerance, study_resolution,
};
pub use refine::evaluate;
pub use requirement::{Outcome, Requirement, RequirementError, Verdict};
pub use sets::Set;
pub use surface::{Region, Surface};
pub use tolerance::{Tolerance, ToleranceError, parse_tolerance};
