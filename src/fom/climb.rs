//! Climbing out of contact on a sampled self-motion set (r > 1).
//!
//! With two or more redundant degrees of freedom the lattice samples each self-motion
//! component by a random walk of a few hundred steps, which covers a small patch of a
//! manifold that can span the whole joint torus. Where no sample is free, the free part
//! may still be near: [`climb_free`] takes the samples of a component with the largest
//! clearance and climbs the clearance along the self-motion manifold. Each step moves q
//! along the clearance gradient of the active link-obstacle pair
//! (`collision::clearance_gradient`) projected onto the null space of the task
//! Jacobian, by the length that the linear model predicts will clear the contact
//! tolerance (at most [`ClimbOptions::max_step`]); the task corrector then brings q
//! back onto f(q) = x. A step that does not raise the clearance is halved.
//!
//! Units: clearances in m, steps in joint-space length (rad for revolute joints, m for
//! prismatic ones). The climb is deterministic: it depends only on the samples.

use super::window::{self, Probe};
use crate::collision::{self, CONTACT_TOLERANCE, Scene};
use crate::model::Robot;
use crate::model::joint_space::{joint_distance, out_of_limits};
use crate::selfmotion::TracePoint;
use crate::task::{Goal, TaskScratch};

/// How far the climb goes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClimbOptions {
    /// Samples (the clearest) each component is climbed from.
    pub starts: usize,
    /// Accepted or halved steps per start.
    pub steps: usize,
    /// Longest step (joint-space length).
    pub max_step: f64,
    /// Steps shorter than this end the climb (joint-space length).
    pub min_step: f64,
    /// Corrector tolerance (unit-free residual).
    pub tolerance: f64,
}

impl Default for ClimbOptions {
    fn default() -> Self {
        Self {
            starts: 3,
            steps: 40,
            max_step: 0.2,
            min_step: 1e-4,
            tolerance: 1e-9,
        }
    }
}

/// The clearance at q and the part of its active pair's gradient in the null space of
/// the task Jacobian at q (`s` is left linearised there).
fn probe(robot: &Robot, scene: &Scene, goal: &Goal, q: &[f64], s: &mut TaskScratch) -> Probe {
    let mut p = window::probe(robot, scene, q, s);
    s.linearise(robot, goal, q);
    if !s.project_null(&mut p.gradient) {
        // Near a singularity: project on the SVD's null basis instead.
        s.decompose(false);
        let g = std::mem::replace(&mut p.gradient, vec![0.0; q.len()]);
        for k in goal.dim()..q.len() {
            let v = s.svd.right(k);
            let c: f64 = v.iter().zip(&g).map(|(a, b)| a * b).sum();
            for (a, vi) in p.gradient.iter_mut().zip(v.iter()) {
                *a += c * vi;
            }
        }
    }
    p
}

/// A collision-free configuration on the self-motion component sampled by `samples`
/// (all in collision), if climbing the clearance from its clearest samples reaches one:
/// the point with its sigma_min and manipulability (its `arc` is the start's plus the
/// joint-space length climbed).
pub(super) fn climb_free(
    robot: &Robot,
    scene: &Scene,
    goal: &Goal,
    samples: &[TracePoint],
    opts: &ClimbOptions,
    s: &mut TaskScratch,
) -> Option<TracePoint> {
    // The clearest samples, distinct, ties to the earlier one.
    let mut ranked: Vec<(f64, usize)> = samples
        .iter()
        .enumerate()
        .map(|(i, p)| {
            s.data.forward(&robot.chain, &p.q);
            let c = collision::clearance(robot, scene, &s.data, robot.characteristic_length);
            (c.value, i)
        })
        .collect();
    ranked.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
    let mut starts: Vec<usize> = Vec::with_capacity(opts.starts);
    for &(_, i) in &ranked {
        if starts.len() == opts.starts {
            break;
        }
        let distinct = starts
            .iter()
            .all(|&j| joint_distance(robot, &samples[i].q, &samples[j].q) > opts.max_step);
        if distinct {
            starts.push(i);
        }
    }
    starts
        .into_iter()
        .find_map(|i| climb(robot, scene, goal, &samples[i], opts, s))
}

fn climb(
    robot: &Robot,
    scene: &Scene,
    goal: &Goal,
    start: &TracePoint,
    opts: &ClimbOptions,
    s: &mut TaskScratch,
) -> Option<TracePoint> {
    // Aim a little past the contact tolerance, so that the linear model's error does not
    // leave the step just short of it.
    let target = CONTACT_TOLERANCE + 1e-4 * robot.characteristic_length;
    let mut q = start.q.clone();
    let mut arc = start.arc;
    let mut here = probe(robot, scene, goal, &q, s);
    let mut trial = vec![0.0; q.len()];
    let mut step = opts.max_step;
    for _ in 0..opts.steps {
        let slope = here.gradient.iter().map(|v| v * v).sum::<f64>().sqrt();
        if !(slope > 1e-12) {
            return None;
        }
        let predicted = (target - here.clearance) / slope;
        let length = predicted.min(step).max(opts.min_step);
        for ((t, x), d) in trial.iter_mut().zip(&q).zip(&here.gradient) {
            *t = x + length * d / slope;
        }
        let corrected = s
            .correct(robot, goal, &mut trial, opts.tolerance, 8, None)
            .is_some()
            && out_of_limits(robot, &trial).is_none();
        let next = corrected.then(|| probe(robot, scene, goal, &trial, s));
        match next {
            Some(p) if p.clearance > here.clearance => {
                arc += joint_distance(robot, &q, &trial);
                q.copy_from_slice(&trial);
                here = p;
                if here.clearance > CONTACT_TOLERANCE {
                    s.linearise(robot, goal, &q);
                    let (sigma_min, manipulability) = s.singular_measures();
                    return Some(TracePoint {
                        q,
                        arc,
                        sigma_min,
                        manipulability,
                    });
                }
                step = (2.0 * length).min(opts.max_step);
            }
            _ => {
                step = 0.5 * length;
                if step < opts.min_step {
                    return None;
                }
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The planar 4R (r = 2) with its first two links through a post: from that one
    /// sample in collision the climb reaches a collision-free configuration that still
    /// puts the tool on the target, within the joint limits.
    #[test]
    fn climbs_out_of_a_post_onto_a_free_configuration_of_the_same_point() {
        let robot = crate::testing::planar_4r();
        let scene = crate::testing::boxes(&[("post", [0.1, 0.1], [0.65, 0.0])]);
        let q0 = vec![0.0, 0.0, 0.6, 0.6];
        let mut goal = Goal::for_task(&robot, nalgebra::Vector3::zeros(), None);
        let mut s = TaskScratch::new(&robot, &goal);
        s.data.forward(&robot.chain, &q0);
        goal.position = *s.data.points.last().unwrap();
        assert!(
            !collision::is_free(&robot, &scene, &s.data),
            "the start must collide"
        );
        let start = TracePoint {
            q: q0,
            arc: 0.0,
            sigma_min: 1.0,
            manipulability: 1.0,
        };
        let p = climb_free(
            &robot,
            &scene,
            &goal,
            &[start],
            &ClimbOptions::default(),
            &mut s,
        )
        .expect("a free configuration");
        s.data.forward(&robot.chain, &p.q);
        let c = collision::clearance(&robot, &scene, &s.data, 1.0);
        assert!(c.value > CONTACT_TOLERANCE, "clearance {}", c.value);
        assert!(collision::is_free(&robot, &scene, &s.data));
        let off = (s.data.points.last().unwrap() - goal.position).norm();
        assert!(off < 1e-8, "tool {off} m off the target");
        assert!(out_of_limits(&robot, &p.q).is_none());
        assert!(p.arc > 0.0);
    }
}
