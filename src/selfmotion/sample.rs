//! Sampling a self-motion set of dimension r > 1: a random walk in the null space of the
//! task Jacobian, each step corrected back onto f(q) = x; steps that leave the joint
//! limits or fail to correct are rejected (the walk stays put).

use rand::Rng;

use super::trace::{TraceOptions, TracePoint};
use crate::model::Robot;
use crate::model::joint_space::{joint_distance, out_of_limits, rng};
use crate::task::{Goal, TaskScratch};

/// Settings of the random walk.
#[derive(Debug, Clone, PartialEq)]
pub struct SampleOptions {
    /// Samples per walk.
    pub samples: usize,
    /// Joint-space step.
    pub step: f64,
    pub seed: u64,
}

impl Default for SampleOptions {
    fn default() -> Self {
        Self {
            samples: 200,
            step: 0.1,
            seed: 0,
        }
    }
}

/// `opts.samples` points of the self-motion set through q0, by a seeded random walk.
pub fn sample(
    robot: &Robot,
    goal: &Goal,
    q0: &[f64],
    opts: &SampleOptions,
    trace: &TraceOptions,
    s: &mut TaskScratch,
) -> Vec<TracePoint> {
    let n = robot.dof();
    let m = goal.dim();
    let mut rng = rng(opts.seed);
    let mut q = q0.to_vec();
    let mut trial = vec![0.0; n];
    let mut dir = vec![0.0; n];
    let mut out = Vec::with_capacity(opts.samples);
    let mut arc = 0.0;
    // The walk's first sample leaves `s` linearised at q0.
    let first = point(robot, goal, q0, s);
    let (mut sigma, mut manip) = (first.sigma_min, first.manipulability);
    out.push(first);
    while out.len() < opts.samples {
        // A random direction in the null space at q (`scaled` is linearised there):
        // a random vector of the joint cube projected onto it, or, near a singularity,
        // random coefficients on the SVD's null basis.
        for d in dir.iter_mut() {
            *d = rng.random::<f64>() * 2.0 - 1.0;
        }
        if !s.project_null(&mut dir) {
            s.decompose(false);
            dir.fill(0.0);
            for k in m..n {
                let c: f64 = rng.random::<f64>() * 2.0 - 1.0;
                for (i, v) in s.svd.right(k).iter().enumerate() {
                    dir[i] += c * v;
                }
            }
        }
        let norm = dir.iter().map(|v| v * v).sum::<f64>().sqrt().max(1e-300);
        for i in 0..n {
            trial[i] = q[i] + opts.step * dir[i] / norm;
        }
        // A successful correction ends linearised at the trial point.
        let corrected = s
            .correct(robot, goal, &mut trial, trace.tolerance, 8, None)
            .is_some();
        if corrected && out_of_limits(robot, &trial).is_none() {
            arc += joint_distance(robot, &q, &trial);
            q.copy_from_slice(&trial);
            (sigma, manip) = measures(s);
        } else {
            // Rejected: the walk stays at q, whose measures are those already found.
            s.linearise(robot, goal, &q);
        }
        out.push(TracePoint {
            q: q.clone(),
            arc,
            sigma_min: sigma,
            manipulability: manip,
        });
    }
    out
}

/// The configuration `q` (on the task) as a sample with its singularity measures, `arc`
/// 0; `s` is left linearised at q.
pub(super) fn point(robot: &Robot, goal: &Goal, q: &[f64], s: &mut TaskScratch) -> TracePoint {
    s.linearise(robot, goal, q);
    let (sigma_min, manipulability) = measures(s);
    TracePoint {
        q: q.to_vec(),
        arc: 0.0,
        sigma_min,
        manipulability,
    }
}

/// (sigma_min, manipulability) at the last linearise: in closed form for two task rows,
/// by the SVD otherwise.
fn measures(s: &mut TaskScratch) -> (f64, f64) {
    s.two_row_measures()
        .unwrap_or_else(|| s.singular_measures())
}
