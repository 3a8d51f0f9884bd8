//! redarm: design and motion programming of kinematically redundant manipulators.
//!
//! The modules follow the data flow, each using only those before it. The domain comes
//! first and is built in memory: [`model`] (validated robot, its builder) ->
//! [`kinematics`] (forward, Jacobians, measures) -> [`task`] (task goals, the damped step,
//! task paths in time) -> [`ik`] -> [`collision`] (obstacles and scenes, link clearance;
//! the only parry user) -> [`dynamics`] -> [`qp`] (the one clarabel wrapper) ->
//! [`selfmotion`] (tracing, sampling, the planar
//! 3R closed form) -> [`resolve`] (local redundancy resolution along a path) -> [`plan`]
//! (velocity-optimal motions as boundary value problems) -> [`torque`] (torque-optimal
//! resolution, local and global) -> [`fom`] (figures of merit on a grid, requirements) ->
//! [`mod@bench`] (kernel timings).
//! File formats are an adapter on top: [`spec`] (designs, URDF, scenes, paths, samples,
//! studies; every error located by file, line and column). Then the work that reads
//! files: [`study`] (sampler, optimiser, journal, shards, export) -> [`check`] (design
//! files against their requirements, for CI) -> [`report`] (SVG plots and reports; the
//! only plotters user) -> [`cli`] (commands, output formats, progress).

// `!(x > 0.0)` is deliberate throughout: it rejects NaN along with non-positive values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod model;

pub mod kinematics;

pub mod task;

pub mod ik;

pub mod collision;

pub mod dynamics;

pub mod qp;

pub mod selfmotion;

pub mod resolve;

pub mod plan;

pub mod torque;

pub mod fom;

pub mod bench;

pub mod spec;

pub mod study;

pub mod check;

pub mod report;

#[cfg(feature = "cli")]
pub mod cli;

#[cfg(test)]
mod testing;
