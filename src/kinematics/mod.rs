//! Kinematics. Joint frames and the tool pose ([`mod@forward`]) with their sine and
//! cosine ([`trig`], the same bits one angle at a time or in lanes), the geometric
//! Jacobian and drift acceleration ([`mod@jacobian`]), the per-robot [`Data`] one forward
//! pass fills for everyone downstream, a one-sided Jacobi SVD ([`svd`]) and the
//! singularity measures of a decomposition ([`measures`]).
//!
//! Frames: everything in the base frame; Jacobian rows are linear velocity of the tool
//! origin then angular velocity (SPEC). Kernels take scratch space and allocate nothing.

pub mod baseline;
pub mod batch;
mod data;
pub mod forward;
pub mod jacobian;
#[cfg(target_arch = "x86_64")]
pub(crate) mod lanes;
pub mod measures;
pub mod svd;
pub mod trig;

pub use data::Data;
pub use forward::{aligned_frames, forward, joint_frame, tool_pose};
pub use jacobian::{
    drift_acceleration, drift_from_frames, jacobian, jacobian_derivative, jacobian_from_frames,
};
pub use measures::{DEFAULT_SINGULAR_EPS, Measures, RANK_TOL};
pub use svd::SvdScratch;
