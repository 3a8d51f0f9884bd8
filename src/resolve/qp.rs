//! The bounded QP step (clarabel):
//!
//!   minimise 1/2 qdot^T W qdot + 1/2 rho |s|^2,  s = v - J qdot (the task's slack)
//!   subject to lb_i <= qdot_i <= ub_i                (velocity and position limits)
//!              -grad c^T qdot <= xi (c - c_s) / (c_i - c_s)   when c < c_i
//!
//! solved with the slack substituted: P = W + rho J^T J, q = -rho J^T v, so that the
//! problem has n variables and 2n + 1 inequalities (the damper row is kept, loose, when
//! no obstacle is near, so that the pattern never changes and clarabel's factorisation
//! is set up once per resolver and updated in place each step).
//!
//! with lb_i = max(-vmax_i, beta (lower_i - q_i) / dt) and ub_i likewise: a joint may
//! cover at most the fraction beta of its remaining range in one control step dt, so a
//! step of explicit Euler (the per-step controller's zero-order hold) never crosses a
//! limit. The last row is the velocity damper of the closest link-obstacle pair (c its
//! clearance, c_i the influence distance, c_s the safety distance, xi the approach speed
//! at c_i). rho weighs the slack heavily: the task is met whenever the bounds allow, and
//! |s| says how much of it was given up otherwise.

// Small dense kernels: joint and row indices read clearer than iterator chains.
#![allow(clippy::needless_range_loop)]

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus};

use super::{ResolveError, Resolver, StepInfo, Weights};
use crate::collision::{clearance, clearance_gradient};
use crate::dynamics::inertia_matrix;

/// A CSC matrix of a fixed pattern: `pattern(c)` lists the rows stored in column c
/// (zeros included), so that later values can overwrite them in place.
fn csc(
    rows: usize,
    cols: usize,
    pattern: impl Fn(usize) -> Vec<usize>,
    at: impl Fn(usize, usize) -> f64,
) -> CscMatrix<f64> {
    let mut colptr = Vec::with_capacity(cols + 1);
    let mut rowval = Vec::new();
    let mut nzval = Vec::new();
    colptr.push(0);
    for c in 0..cols {
        for r in pattern(c) {
            rowval.push(r);
            nzval.push(at(r, c));
        }
        colptr.push(rowval.len());
    }
    CscMatrix::new(rows, cols, colptr, rowval, nzval)
}

/// The solver, set up once per resolver with the problem's fixed pattern, then updated
/// in place each step (clarabel keeps its symbolic factorisation).
pub struct QpState {
    solver: DefaultSolver<f64>,
    p: Vec<f64>,
    q: Vec<f64>,
    a: Vec<f64>,
    b: Vec<f64>,
}

impl std::fmt::Debug for QpState {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("QpState").finish_non_exhaustive()
    }
}

/// The velocity bounds of joint i at q for a control step dt.
pub fn bounds(r: &Resolver, q: &[f64], dt: f64, i: usize) -> (f64, f64) {
    let l = &r.robot.chain.joints()[i].limits;
    let beta = r.opts.qp.limit_gain;
    let vmax = l.velocity;
    let lo = (-vmax).max(beta * (l.lower - q[i]) / dt);
    let hi = vmax.min(beta * (l.upper - q[i]) / dt);
    // Already beyond a limit (a start outside it): move back, never further out.
    (lo.min(hi.max(0.0)), hi.max(lo.min(0.0)))
}

pub(super) fn step(
    r: &mut Resolver,
    q: &[f64],
    v: &[f64],
    dt: f64,
    qdot: &mut [f64],
) -> Result<StepInfo, ResolveError> {
    let (m, n) = r.task.scaled.shape();
    let o = r.opts.qp;
    if matches!(r.opts.weights, Weights::Inertia) {
        inertia_matrix(&r.robot.chain, q, &mut r.crba, &mut r.h);
    }
    let rows = 2 * n + 1;
    let mut damper_row = [0.0; 64];
    let mut damper_bound = 1e6;
    if let Some(scene) = r.scene {
        let c = clearance(r.robot, scene, &r.task.data, o.influence);
        if c.link.is_some() && c.value < o.influence {
            clearance_gradient(r.robot, &c, &r.task.data, &mut r.grad);
            for i in 0..n {
                damper_row[i] = -r.grad[i];
            }
            damper_bound = o.damper_speed * (c.value - o.safety) / (o.influence - o.safety);
        }
    }
    let weights = &r.opts.weights;
    let h = &r.h;
    let j = &r.task.scaled;
    let rho = o.slack_weight;
    let p_at = |i: usize, k: usize| -> f64 {
        let w = match weights {
            Weights::Uniform => f64::from(u8::from(i == k)),
            Weights::Joints(w) => {
                if i == k {
                    w[i]
                } else {
                    0.0
                }
            }
            Weights::Inertia => h[(i, k)],
        };
        w + rho * (0..m).map(|t| j[(t, i)] * j[(t, k)]).sum::<f64>()
    };
    let a_at = |row: usize, col: usize| {
        if row < n {
            f64::from(u8::from(col == row))
        } else if row < 2 * n {
            -f64::from(u8::from(col == row - n))
        } else {
            damper_row[col]
        }
    };
    let mut qlin = vec![0.0; n];
    for (c, x) in qlin.iter_mut().enumerate() {
        *x = -rho * (0..m).map(|t| j[(t, c)] * v[t]).sum::<f64>();
    }
    let mut lo = [0.0; 64];
    let mut hi = [0.0; 64];
    let mut b = vec![0.0; rows];
    for i in 0..n {
        (lo[i], hi[i]) = bounds(r, q, dt, i);
        b[i] = hi[i];
        b[n + i] = -lo[i];
    }
    b[2 * n] = damper_bound;
    let p_pattern = |c: usize| (0..=c).collect::<Vec<usize>>();
    let a_pattern = |c: usize| vec![c, n + c, 2 * n];
    if let Some(state) = r.qp.as_mut() {
        let mut k = 0;
        for c in 0..n {
            for i in p_pattern(c) {
                state.p[k] = p_at(i, c);
                k += 1;
            }
        }
        let mut k = 0;
        for c in 0..n {
            for row in a_pattern(c) {
                state.a[k] = a_at(row, c);
                k += 1;
            }
        }
        state.q.copy_from_slice(&qlin);
        state.b.copy_from_slice(&b);
        let update = |e: clarabel::solver::DataUpdateError| ResolveError::Qp(format!("{e:?}"));
        state.solver.update_P(&state.p).map_err(update)?;
        state.solver.update_q(&state.q).map_err(update)?;
        state.solver.update_A(&state.a).map_err(update)?;
        state.solver.update_b(&state.b).map_err(update)?;
    } else {
        let p = csc(n, n, p_pattern, p_at);
        let a = csc(rows, n, a_pattern, a_at);
        let cones = [NonnegativeConeT(rows)];
        let settings = DefaultSettings {
            verbose: false,
            max_iter: 100,
            presolve_enable: false,
            input_sparse_dropzeros: false,
            max_threads: 1,
            iterative_refinement_enable: false,
            ..DefaultSettings::default()
        };
        let solver = DefaultSolver::new(&p, &qlin, &a, &b, &cones, settings)
            .map_err(|e| ResolveError::Qp(format!("{e:?}")))?;
        r.qp = Some(QpState {
            solver,
            p: p.nzval.clone(),
            q: qlin.clone(),
            a: a.nzval.clone(),
            b: b.clone(),
        });
    }
    let state = r.qp.as_mut().expect("set up");
    state.solver.solve();
    match state.solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => {}
        other => return Err(ResolveError::Qp(format!("{other:?}"))),
    }
    let x = &state.solver.solution.x;
    for i in 0..n {
        // The solver meets the bounds to its tolerance: project onto them exactly.
        qdot[i] = x[i].clamp(lo[i], hi[i]);
    }
    let mut slack2 = 0.0;
    for t in 0..m {
        let s = v[t] - (0..n).map(|c| j[(t, c)] * qdot[c]).sum::<f64>();
        slack2 += s * s;
    }
    Ok(StepInfo {
        slack: slack2.sqrt(),
        ..StepInfo::default()
    })
}
