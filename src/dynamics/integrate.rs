//! Integrators of ordinary differential equations y' = f(t, y), shared by forward
//! dynamics, redundancy resolution along paths, the shooting of boundary value problems
//! and the torque methods: classical RK4 with a fixed step, and the adaptive
//! Dormand-Prince 5(4) pair with error control (first same as last). Allocation-free
//! after the first call (stage buffers live in [`OdeScratch`]).

/// How to integrate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Integrator {
    /// Explicit Euler with a fixed step (s): the zero-order hold of a discrete
    /// controller that decides once per step (the per-step QP).
    Euler { step: f64 },
    /// Classical fourth-order Runge-Kutta with a fixed step (s); the step is shrunk to
    /// fit the interval in whole steps.
    Rk4 { step: f64 },
    /// Dormand-Prince 5(4) with relative and absolute tolerances per component.
    DormandPrince { rtol: f64, atol: f64 },
}

impl Integrator {
    /// The integrator of this name: `dp5` (Dormand-Prince with `rtol` and an absolute
    /// tolerance of `rtol` / 100), `rk4` or `euler` (fixed `step`, s).
    pub fn named(name: &str, step: f64, rtol: f64) -> Option<Integrator> {
        match name {
            "dp5" => Some(Integrator::DormandPrince {
                rtol,
                atol: rtol * 1e-2,
            }),
            "rk4" => Some(Integrator::Rk4 { step }),
            "euler" => Some(Integrator::Euler { step }),
            _ => None,
        }
    }
}

impl Default for Integrator {
    fn default() -> Self {
        Integrator::DormandPrince {
            rtol: 1e-9,
            atol: 1e-12,
        }
    }
}

/// Why an integration stopped early.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum IntegrateError<E> {
    /// The right-hand side refused the state (a singular matrix, say).
    #[error("{0}")]
    Rhs(E),
    #[error("the integrator could not meet the tolerance (step fell below {h:e} s at t = {t} s)")]
    StepTooSmall { h: f64, t: f64 },
    #[error("the state became non-finite at t = {0} s")]
    NonFinite(f64),
    #[error("more than {0} steps: the solution varies too fast to follow")]
    TooManySteps(usize),
}

/// What the observer wants after an accepted step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Control {
    Continue,
    /// End the integration here (the observer found what it was looking for).
    Stop,
}

/// Counts of one integration.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Stats {
    pub accepted: usize,
    pub rejected: usize,
    pub evaluations: usize,
    /// The time reached (t1 unless the observer stopped early).
    pub t: f64,
}

/// Stage buffers, reused between integrations of the same dimension.
#[derive(Debug, Clone, Default)]
pub struct OdeScratch {
    k: Vec<Vec<f64>>,
    tmp: Vec<f64>,
    y5: Vec<f64>,
}

/// Accepted steps at most, per integration (a runaway solution ends with an error).
pub const MAX_STEPS: usize = 10_000_000;

/// Integrate `y` from `t0` to `t1` (t1 > t0) in place. `observe(t, y)` sees the initial
/// state and every accepted step, and may stop the integration.
pub fn integrate<E>(
    y: &mut [f64],
    t0: f64,
    t1: f64,
    integrator: Integrator,
    s: &mut OdeScratch,
    mut f: impl FnMut(f64, &[f64], &mut [f64]) -> Result<(), E>,
    mut observe: impl FnMut(f64, &[f64]) -> Control,
) -> Result<Stats, IntegrateError<E>> {
    let dim = y.len();
    if s.tmp.len() != dim {
        s.k = vec![vec![0.0; dim]; 7];
        s.tmp = vec![0.0; dim];
        s.y5 = vec![0.0; dim];
    }
    let mut stats = Stats {
        t: t0,
        ..Stats::default()
    };
    let mut t = t0;
    if observe(t, y) == Control::Stop || t1 <= t0 {
        return Ok(stats);
    }
    let k = &mut s.k;
    let tmp = &mut s.tmp;
    let mut eval = |t: f64, y: &[f64], dy: &mut [f64], stats: &mut Stats| {
        stats.evaluations += 1;
        f(t, y, dy).map_err(IntegrateError::Rhs)
    };
    match integrator {
        Integrator::Euler { step } => {
            let steps = ((t1 - t0) / step).ceil().max(1.0);
            if !(steps < MAX_STEPS as f64) {
                return Err(IntegrateError::TooManySteps(MAX_STEPS));
            }
            let steps = steps as usize;
            let h = (t1 - t0) / steps as f64;
            for i in 0..steps {
                eval(t, y, &mut k[0], &mut stats)?;
                for j in 0..dim {
                    y[j] += h * k[0][j];
                }
                t = if i + 1 == steps {
                    t1
                } else {
                    t0 + (i + 1) as f64 * h
                };
                if y.iter().any(|x| !x.is_finite()) {
                    return Err(IntegrateError::NonFinite(t));
                }
                stats.accepted += 1;
                stats.t = t;
                if observe(t, y) == Control::Stop {
                    return Ok(stats);
                }
            }
        }
        Integrator::Rk4 { step } => {
            let steps = ((t1 - t0) / step).ceil().max(1.0);
            if !(steps < MAX_STEPS as f64) {
                return Err(IntegrateError::TooManySteps(MAX_STEPS));
            }
            let steps = steps as usize;
            let h = (t1 - t0) / steps as f64;
            for i in 0..steps {
                let (k0, rest) = k.split_at_mut(1);
                let (k1, rest) = rest.split_at_mut(1);
                let (k2, rest) = rest.split_at_mut(1);
                let (k0, k1, k2, k3) = (&mut k0[0], &mut k1[0], &mut k2[0], &mut rest[0]);
                eval(t, y, k0, &mut stats)?;
                axpy(y, h / 2.0, k0, tmp);
                eval(t + h / 2.0, tmp, k1, &mut stats)?;
                axpy(y, h / 2.0, k1, tmp);
                eval(t + h / 2.0, tmp, k2, &mut stats)?;
                axpy(y, h, k2, tmp);
                eval(t + h, tmp, k3, &mut stats)?;
                for j in 0..dim {
                    y[j] += h / 6.0 * (k0[j] + 2.0 * k1[j] + 2.0 * k2[j] + k3[j]);
                }
                // The last step lands on t1 exactly.
                t = if i + 1 == steps {
                    t1
                } else {
                    t0 + (i + 1) as f64 * h
                };
                if y.iter().any(|x| !x.is_finite()) {
                    return Err(IntegrateError::NonFinite(t));
                }
                stats.accepted += 1;
                stats.t = t;
                if observe(t, y) == Control::Stop {
                    return Ok(stats);
                }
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
            let span = t1 - t0;
            let mut h = (span * 1e-3).max(1e-9 * span.max(1e-300));
            let y5 = &mut s.y5;
            eval(t, y, &mut k[0], &mut stats)?;
            while t < t1 {
                // The last step ends on t1 exactly.
                let last = t + h >= t1 - 1e-14 * span.max(1.0);
                if last {
                    h = t1 - t;
                }
                if h < 1e-14 * span.max(1.0) && !last {
                    return Err(IntegrateError::StepTooSmall { h, t });
                }
                for stage in 1..7 {
                    for i in 0..dim {
                        let mut x = y[i];
                        for (j, kj) in k.iter().enumerate().take(stage) {
                            x += h * A[stage][j] * kj[i];
                        }
                        tmp[i] = x;
                    }
                    let (done, rest) = k.split_at_mut(stage);
                    let _ = done;
                    eval(t + C[stage] * h, tmp, &mut rest[0], &mut stats)?;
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
                    return Err(IntegrateError::NonFinite(t));
                }
                if err <= 1.0 {
                    t = if last { t1 } else { t + h };
                    y.copy_from_slice(y5);
                    // First-same-as-last: the 7th stage is the next step's first.
                    k.swap(0, 6);
                    stats.accepted += 1;
                    stats.t = t;
                    if stats.accepted > MAX_STEPS {
                        return Err(IntegrateError::TooManySteps(MAX_STEPS));
                    }
                    if observe(t, y) == Control::Stop {
                        return Ok(stats);
                    }
                } else {
                    stats.rejected += 1;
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
    Ok(stats)
}

fn axpy(y: &[f64], h: f64, k: &[f64], out: &mut [f64]) {
    for ((o, a), b) in out.iter_mut().zip(y).zip(k) {
        *o = a + h * b;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// y' = -y from 1: y(1) = e^-1, to the method's order.
    #[test]
    fn both_integrators_solve_exponential_decay() {
        let mut s = OdeScratch::default();
        for (integrator, tol) in [
            (Integrator::Rk4 { step: 0.01 }, 1e-9),
            (
                Integrator::DormandPrince {
                    rtol: 1e-11,
                    atol: 1e-13,
                },
                1e-10,
            ),
        ] {
            let mut y = [1.0];
            let mut seen = 0;
            let st = integrate::<()>(
                &mut y,
                0.0,
                1.0,
                integrator,
                &mut s,
                |_, y, dy| {
                    dy[0] = -y[0];
                    Ok(())
                },
                |_, _| {
                    seen += 1;
                    Control::Continue
                },
            )
            .unwrap();
            assert!(
                (y[0] - (-1.0f64).exp()).abs() < tol,
                "{integrator:?}: {}",
                y[0]
            );
            assert_eq!(st.t, 1.0);
            assert_eq!(seen, st.accepted + 1);
        }
    }

    #[test]
    fn the_observer_can_stop_and_errors_surface() {
        let mut s = OdeScratch::default();
        let mut y = [0.0];
        let st = integrate::<()>(
            &mut y,
            0.0,
            10.0,
            Integrator::Rk4 { step: 0.1 },
            &mut s,
            |_, _, dy| {
                dy[0] = 1.0;
                Ok(())
            },
            |t, _| {
                if t >= 1.0 {
                    Control::Stop
                } else {
                    Control::Continue
                }
            },
        )
        .unwrap();
        assert!((st.t - 1.0).abs() < 1e-9 && (y[0] - 1.0).abs() < 1e-9);
        let e = integrate(
            &mut [1.0],
            0.0,
            1.0,
            Integrator::default(),
            &mut s,
            |t, _, dy| {
                dy[0] = 1.0;
                if t > 0.5 { Err("singular") } else { Ok(()) }
            },
            |_, _| Control::Continue,
        );
        assert_eq!(e, Err(IntegrateError::Rhs("singular")));
    }
}
