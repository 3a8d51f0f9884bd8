//! Forward dynamics a = H^-1 (tau - c - g), and simulating an arm under given torques
//! with the integrators of [`mod@super::integrate`].

use nalgebra::DMatrix;

use super::crba::{CrbaScratch, inertia_matrix};
use super::integrate::{Control, IntegrateError, Integrator, OdeScratch, integrate};
use super::rnea::{RneaScratch, rnea};
use crate::model::Robot;
use crate::task::cholesky;

/// Scratch for [`forward_dynamics`].
#[derive(Debug, Clone)]
pub struct ForwardScratch {
    rnea: RneaScratch,
    crba: CrbaScratch,
    h: DMatrix<f64>,
    bias: Vec<f64>,
    zeros: Vec<f64>,
}

impl ForwardScratch {
    pub fn new(robot: &Robot) -> Self {
        let n = robot.dof();
        Self {
            rnea: RneaScratch::new(&robot.chain),
            crba: CrbaScratch::new(&robot.chain),
            h: DMatrix::zeros(n, n),
            bias: vec![0.0; n],
            zeros: vec![0.0; n],
        }
    }
}

/// Why a forward-dynamics step failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum DynamicsError {
    #[error("the inertia matrix is not positive definite (a massless joint?)")]
    SingularInertia,
    #[error("the integrator could not meet the tolerance (step fell below {0:e} s at t = {1} s)")]
    StepTooSmall(f64, f64),
    #[error("the state became non-finite at t = {0} s")]
    NonFinite(f64),
    #[error("more than {0} integration steps")]
    TooManySteps(usize),
}

/// Joint accelerations for torques `tau` at (q, v): solves H a = tau - c - g by an
/// in-place Cholesky factorisation. Allocation-free.
pub fn forward_dynamics(
    robot: &Robot,
    q: &[f64],
    v: &[f64],
    tau: &[f64],
    s: &mut ForwardScratch,
    a: &mut [f64],
) -> Result<(), DynamicsError> {
    let n = robot.dof();
    rnea(
        &robot.chain,
        &robot.gravity,
        q,
        v,
        &s.zeros,
        &mut s.rnea,
        &mut s.bias,
    );
    inertia_matrix(&robot.chain, q, &mut s.crba, &mut s.h);
    for i in 0..n {
        a[i] = tau[i] - s.bias[i];
    }
    // H is symmetric: its column-major storage reads as the row-major layout.
    if cholesky::spd_solve(s.h.as_mut_slice(), n, 0.0, &mut a[..n]) {
        Ok(())
    } else {
        Err(DynamicsError::SingularInertia)
    }
}

/// A simulated motion: times and states (q, v) at each accepted step.
#[derive(Debug, Clone, Default)]
pub struct Trajectory {
    pub t: Vec<f64>,
    pub q: Vec<Vec<f64>>,
    pub v: Vec<Vec<f64>>,
}

/// Simulate from (q0, v0) over [0, t_end] under `torque(t, q, v, tau)`.
pub fn simulate(
    robot: &Robot,
    q0: &[f64],
    v0: &[f64],
    t_end: f64,
    integrator: Integrator,
    mut torque: impl FnMut(f64, &[f64], &[f64], &mut [f64]),
) -> Result<Trajectory, DynamicsError> {
    let n = robot.dof();
    let mut s = ForwardScratch::new(robot);
    let mut tau = vec![0.0; n];
    let mut acc = vec![0.0; n];
    let mut y: Vec<f64> = q0.iter().chain(v0).copied().collect();
    let mut traj = Trajectory::default();
    let mut ode = OdeScratch::default();
    integrate(
        &mut y,
        0.0,
        t_end,
        integrator,
        &mut ode,
        // State derivative: y = (q, v), dy = (v, a).
        |t, y, dy| {
            let (q, v) = y.split_at(n);
            torque(t, q, v, &mut tau);
            forward_dynamics(robot, q, v, &tau, &mut s, &mut acc)?;
            dy[..n].copy_from_slice(v);
            dy[n..].copy_from_slice(&acc);
            Ok(())
        },
        |t, y| {
            traj.t.push(t);
            traj.q.push(y[..n].to_vec());
            traj.v.push(y[n..].to_vec());
            Control::Continue
        },
    )
    .map_err(|e| match e {
        IntegrateError::Rhs(e) => e,
        IntegrateError::StepTooSmall { h, t } => DynamicsError::StepTooSmall(h, t),
        IntegrateError::NonFinite(t) => DynamicsError::NonFinite(t),
        IntegrateError::TooManySteps(n) => DynamicsError::TooManySteps(n),
    })?;
    Ok(traj)
}
