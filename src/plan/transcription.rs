//! Direct transcription: the same velocity-optimal problem, discretised in time and
//! minimised (argmin, L-BFGS) as an independent check of the shooting optimum.
//!
//! N + 1 nodes t_j = j T / N; node j's configuration is q_j = C_j(qref_j + phi_j n_j):
//! a reference configuration on x(t_j)'s self-motion moved by phi_j along its unit null
//! vector n_j and corrected back onto f(q) = x(t_j) (r = 1). The cost is
//! sum |q_{j+1} - q_j|^2 / dt, second-order accurate in dt; two resolutions (N and 2N)
//! are extrapolated (Richardson) to fourth order. Boundary conditions: natural leaves
//! every phi free; two-point fixes the end nodes; periodic identifies node N with node
//! 0. The gradient is exact up to rounding: phi_j moves only q_j, so it is a local
//! central difference.

use argmin::core::{CostFunction, Error, Executor, Gradient};
use argmin::solver::linesearch::MoreThuenteLineSearch;
use argmin::solver::quasinewton::LBFGS;

use super::ode::{Motion, PlanOde, goal_at};
use super::{Bvp, PlanError};
use crate::model::Robot;
use crate::model::joint_space::wrap_if_unlimited;
use crate::task::{Goal, TaskScratch};

struct Problem<'a> {
    robot: &'a Robot,
    goals: Vec<Goal>,
    reference: Vec<Vec<f64>>,
    null: Vec<Vec<f64>>,
    dt: f64,
    /// Nodes whose configuration is fixed (two-point ends), by index.
    fixed: Vec<Option<Vec<f64>>>,
    periodic: bool,
    scratch: std::cell::RefCell<TaskScratch>,
}

impl Problem<'_> {
    /// Node j's configuration for parameter phi.
    fn node(&self, j: usize, phi: f64) -> Vec<f64> {
        if let Some(q) = &self.fixed[j] {
            return q.clone();
        }
        let mut q: Vec<f64> = self.reference[j]
            .iter()
            .zip(&self.null[j])
            .map(|(r, n)| r + phi * n)
            .collect();
        let mut s = self.scratch.borrow_mut();
        let _ = s.correct(self.robot, &self.goals[j], &mut q, 1e-14, 30, None);
        q
    }

    fn nodes(&self, phi: &[f64]) -> Vec<Vec<f64>> {
        let count = self.goals.len();
        (0..count)
            .map(|j| self.node(j, phi.get(self.var(j)).copied().unwrap_or(0.0)))
            .collect()
    }

    /// Which variable moves node j (periodic: the last node is the first).
    fn var(&self, j: usize) -> usize {
        if self.periodic && j + 1 == self.goals.len() {
            0
        } else {
            j
        }
    }

    fn term(&self, a: &[f64], b: &[f64]) -> f64 {
        (0..a.len())
            .map(|i| wrap_if_unlimited(self.robot, i, b[i] - a[i]).powi(2))
            .sum::<f64>()
            / self.dt
    }

    fn total(&self, q: &[Vec<f64>]) -> f64 {
        q.windows(2).map(|w| self.term(&w[0], &w[1])).sum()
    }
}

impl CostFunction for &Problem<'_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, phi: &Self::Param) -> Result<f64, Error> {
        Ok(self.total(&self.nodes(phi)))
    }
}

impl Gradient for &Problem<'_> {
    type Param = Vec<f64>;
    type Gradient = Vec<f64>;
    fn gradient(&self, phi: &Self::Param) -> Result<Vec<f64>, Error> {
        let q = self.nodes(phi);
        let count = q.len();
        let h = 1e-6;
        let mut g = vec![0.0; phi.len()];
        for v in 0..phi.len() {
            // The nodes this variable moves (two for the shared node of a periodic path).
            let moved: Vec<usize> = (0..count)
                .filter(|&j| self.var(j) == v && self.fixed[j].is_none())
                .collect();
            let local = |delta: f64| -> f64 {
                let mut sum = 0.0;
                let mut qq: Vec<Option<Vec<f64>>> = vec![None; count];
                for &j in &moved {
                    qq[j] = Some(self.node(j, phi[v] + delta));
                }
                let at = |j: usize| qq[j].as_ref().unwrap_or(&q[j]).clone();
                let mut terms = std::collections::BTreeSet::new();
                for &j in &moved {
                    if j > 0 {
                        terms.insert(j - 1);
                    }
                    if j + 1 < count {
                        terms.insert(j);
                    }
                }
                for t in terms {
                    sum += self.term(&at(t), &at(t + 1));
                }
                sum
            };
            g[v] = (local(h) - local(-h)) / (2.0 * h);
        }
        Ok(g)
    }
}

/// The reference configuration at time t from a recorded motion: linear interpolation,
/// corrected onto x(t).
fn reference_at(k: &mut PlanOde, m: &Motion, t: f64, goal: &Goal) -> Vec<f64> {
    let i =
        m.t.partition_point(|&s| s <= t)
            .saturating_sub(1)
            .min(m.t.len().saturating_sub(2));
    let (t0, t1) = (m.t[i], m.t[(i + 1).min(m.t.len() - 1)]);
    let w = if t1 > t0 {
        ((t - t0) / (t1 - t0)).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let j = (i + 1).min(m.q.len() - 1);
    let mut q: Vec<f64> = m.q[i]
        .iter()
        .zip(&m.q[j])
        .map(|(a, b)| a + w * (b - a))
        .collect();
    let _ = k.task.correct(k.robot, goal, &mut q, 1e-14, 30, None);
    q
}

fn solve_at(
    k: &mut PlanOde,
    bvp: &Bvp,
    reference: &Motion,
    q_start: &[f64],
    nodes: usize,
) -> Result<f64, PlanError> {
    let n = k.n();
    let big_t = k.path.duration;
    let periodic = matches!(bvp, Bvp::Periodic);
    let goals: Vec<Goal> = (0..=nodes)
        .map(|j| goal_at(k.robot, k.path, big_t * j as f64 / nodes as f64).0)
        .collect();
    let mut refs = Vec::with_capacity(nodes + 1);
    let mut nulls = Vec::with_capacity(nodes + 1);
    for (j, goal) in goals.iter().enumerate() {
        let t = big_t * j as f64 / nodes as f64;
        let q = if j == 0 {
            reference.q[0].clone()
        } else {
            reference_at(k, reference, t, goal)
        };
        k.anchor(t, &q);
        nulls.push((0..n).map(|c| k.e[(c, 0)]).collect::<Vec<f64>>());
        refs.push(q);
    }
    let mut fixed: Vec<Option<Vec<f64>>> = vec![None; nodes + 1];
    match bvp {
        Bvp::TwoPoint { end } => {
            fixed[0] = Some(q_start.to_vec());
            fixed[nodes] = end.configuration().map(<[f64]>::to_vec);
        }
        Bvp::Initial { .. } => {
            return Err(PlanError::Options(
                "an initial value problem has nothing to transcribe".into(),
            ));
        }
        _ => {}
    }
    let vars = if periodic { nodes } else { nodes + 1 };
    let problem = Problem {
        robot: k.robot,
        goals,
        reference: refs,
        null: nulls,
        dt: big_t / nodes as f64,
        fixed,
        periodic,
        scratch: std::cell::RefCell::new(TaskScratch::new(
            k.robot,
            &goal_at(k.robot, k.path, 0.0).0,
        )),
    };
    let ls = MoreThuenteLineSearch::new();
    let solver = LBFGS::new(ls, 10)
        .with_tolerance_grad(1e-12)
        .map_err(|e| PlanError::Options(e.to_string()))?
        .with_tolerance_cost(1e-15)
        .map_err(|e| PlanError::Options(e.to_string()))?;
    let res = Executor::new(&problem, solver)
        .configure(|s| s.param(vec![0.0; vars]).max_iters(400))
        .run()
        .map_err(|e| PlanError::Integration(format!("transcription: {e}")))?;
    let best = argmin::core::State::get_best_cost(res.state());
    Ok(best)
}

/// The transcription's optimal cost, extrapolated from `nodes` and 2 `nodes`, starting
/// from `reference` (a recorded motion from `q_start`).
pub fn solve(
    k: &mut PlanOde,
    bvp: &Bvp,
    reference: &Motion,
    q_start: &[f64],
    nodes: usize,
) -> Result<f64, PlanError> {
    let coarse = solve_at(k, bvp, reference, q_start, nodes)?;
    let fine = solve_at(k, bvp, reference, q_start, 2 * nodes)?;
    Ok((4.0 * fine - coarse) / 3.0)
}
