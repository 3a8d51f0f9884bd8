//! Forward dynamics a = H^-1 (tau - c - g) and integrators for simulating an arm under
//! given torques: classical RK4 with a fixed step, and the adaptive Dormand-Prince 5(4)
//! pair with error control.

use nalgebra::DMatrix;

use super::crba::{CrbaScratch, inertia_matrix};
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

/// How to integrate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Integrator {
    /// Classical fourth-order Runge-Kutta with a fixed step (s).
    Rk4 { step: f64 },
    /// Dormand-Prince 5(4) with relative and absolute tolerances.
    DormandPrince { rtol: f64, atol: f64 },
}

impl Default for Integrator {
    fn default() -> Self {
        Integrator::DormandPrince {
            rtol: 1e-9,
            atol: 1e-12,
        }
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
    // State derivative: y = (q, v), dy = (v, a).
    let mut deriv = |t: f64, y: &[f64], dy: &mut [f64]| -> Result<(), DynamicsError> {
        let (q, v) = y.split_at(n);
        torque(t, q, v, &mut tau);
        forward_dynamics(robot, q, v, &tau, &mut s, &mut acc)?;
        dy[..n].copy_from_slice(v);
        dy[n..].copy_from_slice(&acc);
        Ok(())
    };
    let mut y: Vec<f64> = q0.iter().chain(v0).copied().collect();
    let mut traj = Trajectory::default();
    let record = |traj: &mut Trajectory, t: f64, y: &[f64]| {
        traj.t.push(t);
        traj.q.push(y[..n].to_vec());
        traj.v.push(y[n..].to_vec());
    };
    record(&mut traj, 0.0, &y);
    let dim = 2 * n;
    let mut k: Vec<Vec<f64>> = vec![vec![0.0; dim]; 7];
    let mut tmp = vec![0.0; dim];
    let mut t = 0.0;
    match integrator {
        Integrator::Rk4 { step } => {
            let steps = (t_end / step).ceil().max(1.0) as usize;
            let h = t_end / steps as f64;
            for _ in 0..steps {
                deriv(t, &y, &mut k[0])?;
                axpy(&y, h / 2.0, &k[0], &mut tmp);
                deriv(t + h / 2.0, &tmp, &mut k[1])?;
                axpy(&y, h / 2.0, &k[1], &mut tmp);
                deriv(t + h / 2.0, &tmp, &mut k[2])?;
                axpy(&y, h, &k[2], &mut tmp);
                deriv(t + h, &tmp, &mut k[3])?;
                for i in 0..dim {
                    y[i] += h / 6.0 * (k[0][i] + 2.0 * k[1][i] + 2.0 * k[2][i] + k[3][i]);
                }
                t += h;
                if y.iter().any(|x| !x.is_finite()) {
                    return Err(DynamicsError::NonFinite(t));
                }
                record(&mut traj, t, &y);
            }
        }
        Integrator::DormandPrince { rtol, atol } => {
            const C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
            const A: [[f64; 6]; 7] = [
                [0.0; 6],
                [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
                [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
                [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
                [
                    19372.0 / 6561.0,
                    -25360.0 / 2187.0,
                    64448.0 / 6561.0,
                    -212.0 / 729.0,
                    0.0,
                    0.0,
                ],
                [
                    9017.0 / 3168.0,
                    -355.0 / 33.0,
                    46732.0 / 5247.0,
                    49.0 / 176.0,
                    -5103.0 / 18656.0,
                    0.0,
                ],
                [
                    35.0 / 384.0,
                    0.0,
                    500.0 / 1113.0,
                    125.0 / 192.0,
                    -2187.0 / 6784.0,
                    11.0 / 84.0,
                ],
            ];
            // First same as last: the 5th-order weights are the last stage row (and 0).
            const B5: [f64; 7] = {
                let r = A[6];
                [r[0], r[1], r[2], r[3], r[4], r[5], 0.0]
            };
            const B4: [f64; 7] = [
                5179.0 / 57600.0,
                0.0,
                7571.0 / 16695.0,
                393.0 / 640.0,
                -92097.0 / 339200.0,
                187.0 / 2100.0,
                1.0 / 40.0,
            ];
            let mut h = (t_end * 1e-3).max(1e-6);
            let mut y5 = vec![0.0; dim];
            deriv(t, &y, &mut k[0])?;
            while t < t_end {
                h = h.min(t_end - t);
                if h < 1e-14 * t_end.max(1.0) {
                    return Err(DynamicsError::StepTooSmall(h, t));
                }
                for stage in 1..7 {
                    for i in 0..dim {
                        let mut x = y[i];
                        for (j, kj) in k.iter().enumerate().take(stage) {
                            x += h * A[stage][j] * kj[i];
                        }
                        tmp[i] = x;
                    }
                    deriv(t + C[stage] * h, &tmp, &mut k[stage])?;
                }
                let mut err: f64 = 0.0;
                for i in 0..dim {
                    let mut hi = 0.0;
                    let mut lo = 0.0;
                    for j in 0..7 {
                        hi += B5[j] * k[j][i];
                        lo += B4[j] * k[j][i];
                    }
                    y5[i] = y[i] + h * hi;
                    let scale = atol + rtol * y[i].abs().max(y5[i].abs());
                    err = err.max((h * (hi - lo) / scale).abs());
                }
                if !err.is_finite() {
                    return Err(DynamicsError::NonFinite(t));
                }
                if err <= 1.0 {
                    t += h;
                    y.copy_from_slice(&y5);
                    // First-same-as-last: the 7th stage is the next step's first.
                    k.swap(0, 6);
                    record(&mut traj, t, &y);
                }
                let factor = if err == 0.0 {
                    5.0
                } else {
                    (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
                };
                h *= factor;
            }
        }
    }
    Ok(traj)
}

fn axpy(y: &[f64], h: f64, k: &[f64], out: &mut [f64]) {
    for ((o, a), b) in out.iter_mut().zip(y).zip(k) {
        *o = a + h * b;
    }
}
