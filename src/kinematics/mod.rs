//! Stage 3: kinematics. Joint frames and the tool pose ([`forward`]), the geometric
//! Jacobian and drift acceleration ([`jacobian`]), the task Jacobian and its singularity
//! measures from a one-sided Jacobi SVD ([`measures`], [`svd`]).
//!
//! Frames: everything in the base frame; Jacobian rows are linear velocity of the tool
//! origin then angular velocity (SPEC). Kernels take scratch space and allocate nothing.

pub mod baseline;
pub mod dense;
pub mod forward;
pub mod ik;
pub mod jacobian;
pub mod measures;
pub mod svd;

pub use forward::{forward, joint_frame, tool_pose};
pub use jacobian::{drift_acceleration, jacobian};
pub use measures::{KinScratch, Measures, measures};
