//! Dynamics. Inverse dynamics by recursive Newton-Euler ([`mod@rnea`]), the inertia
//! matrix by the composite-rigid-body algorithm with its derivatives and the Coriolis
//! matrix ([`crba`]), forward dynamics ([`forward`]), ODE integrators ([`mod@integrate`]),
//! on the public spatial algebra of [`spatial`].
//!
//! Equation of motion: tau = H(q) a + C(q, v) v + g(q), gravity from the design (base
//! frame). Kernels take scratch space and allocate nothing.

pub mod batch;
pub mod crba;
pub mod forward;
pub mod integrate;
pub mod rnea;
pub mod spatial;

pub use crba::{CrbaScratch, coriolis_matrix, inertia_derivatives, inertia_matrix};
pub use forward::{DynamicsError, ForwardScratch, Trajectory, forward_dynamics, simulate};
pub use integrate::{Control, IntegrateError, Integrator, OdeScratch, integrate};
pub use rnea::{RneaScratch, coriolis_torque, gravity_torque, rnea};
