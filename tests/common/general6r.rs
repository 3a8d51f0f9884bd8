#![allow(dead_code)]
//! The general 6R solver against exhaustive multi-start, shared by `tests/general_6r.rs`
//! (a budget that fits CI) and `examples/general_6r_check.rs` (the full 20000 starts).

use std::path::Path;

use redarm::ik::closed_form::{ClosedForm, Family};
use redarm::ik::{self, IkOptions, IkScratch, solve_closed_form};
use redarm::kinematics::tool_pose;
use redarm::model::joint_space::{posture_distance, random_configuration, rng, wrap_angle};
use redarm::model::{Robot, Space};
use redarm::spec::load_robot;
use redarm::task::Goal;

/// The ten real arms of `tests/data/general-6r` (see its generate.py for the sources).
pub const REAL_ARMS: [&str; 10] = [
    "fanuc-crx-10ia",
    "fanuc-crx-10ia-l",
    "fanuc-crx-20ia-l",
    "abb-crb-15000",
    "ufactory-xarm6",
    "kinova-jaco2-6dof-curved",
    "kinova-jaco-v1",
    "kinova-mico",
    "kinova-link-6",
    "automata-eva",
];

/// A random chain of `joints` revolute joints as URDF: every joint origin a random
/// offset (up to 0.4 m per axis) and a random orientation, limits one full turn.
pub fn random_chain_urdf(seed: u64, joints: usize) -> String {
    use rand::Rng;
    let mut g = rng(seed);
    let mut s = format!(
        "<?xml version=\"1.0\"?>\n<robot name=\"random-{joints}r\">\n  <link name=\"l0\"/>\n"
    );
    for i in 0..=joints {
        let xyz: Vec<f64> = (0..3).map(|_| 0.8 * (g.random::<f64>() - 0.5)).collect();
        let rpy: Vec<f64> = (0..3)
            .map(|_| std::f64::consts::PI * (2.0 * g.random::<f64>() - 1.0))
            .collect();
        let kind = if i < joints { "revolute" } else { "fixed" };
        s += &format!(
            "  <link name=\"l{}\"/>\n  <joint name=\"j{}\" type=\"{kind}\">\n    <parent link=\"l{i}\"/>\n    <child link=\"l{}\"/>\n    <origin xyz=\"{} {} {}\" rpy=\"{} {} {}\"/>\n    <axis xyz=\"0 0 1\"/>\n    <limit lower=\"-3.141592653589793\" upper=\"3.141592653589793\" effort=\"1\" velocity=\"1\"/>\n  </joint>\n",
            i + 1,
            i + 1,
            i + 1,
            xyz[0],
            xyz[1],
            xyz[2],
            rpy[0],
            rpy[1],
            rpy[2]
        );
    }
    s + "</robot>\n"
}

/// A random chain of `joints` revolute joints loaded as a robot (through a temporary
/// URDF in `dir`).
pub fn random_chain(seed: u64, joints: usize, dir: &Path) -> Robot {
    let path = dir.join(format!("random-{joints}r-{seed}.urdf"));
    std::fs::write(&path, random_chain_urdf(seed, joints)).unwrap();
    load_robot(&path, None).unwrap()
}

/// What one comparison found.
#[derive(Debug, Default, Clone)]
pub struct Tally {
    pub poses: usize,
    /// Poses where the multi-start found a posture the algebraic solver lacks.
    pub missed: usize,
    /// Poses whose generating configuration is not among the algebraic postures.
    pub lost: usize,
    /// Poses where no cut was well conditioned (the solver fell back).
    pub degenerate: usize,
    /// Poses with an odd number of postures over the whole torus, or more than 16.
    pub odd_or_many: usize,
    /// Histogram of the number of postures over the whole torus.
    pub counts: [usize; 17],
    /// Postures found by the algebraic solver only (within limits), summed.
    pub algebraic_only: usize,
    /// Postures within limits, summed over the poses.
    pub postures: usize,
}

impl Tally {
    pub fn add(&mut self, o: &Tally) {
        self.poses += o.poses;
        self.missed += o.missed;
        self.lost += o.lost;
        self.degenerate += o.degenerate;
        self.odd_or_many += o.odd_or_many;
        self.algebraic_only += o.algebraic_only;
        self.postures += o.postures;
        for (a, b) in self.counts.iter_mut().zip(o.counts) {
            *a += b;
        }
    }
}

/// `poses` random reachable poses of `robot` (from random configurations within its
/// limits, stream `seed`): the algebraic solver against `starts` random Newton starts.
pub fn compare(robot: &Robot, poses: usize, starts: usize, seed: u64) -> Tally {
    let cf = ClosedForm::detect(robot).expect("a six-revolute chain");
    assert_eq!(cf.family, Family::General, "{}", robot.name);
    let mut g = rng(seed);
    let mut s = IkScratch::with_dim(robot, 6);
    let mut q = vec![0.0; 6];
    let mut t = Tally::default();
    let opts = IkOptions::default();
    let mut raw = Vec::new();
    for case in 0..poses {
        random_configuration(robot, &mut g, &mut q);
        let pose = tool_pose(&robot.chain, &q);
        let goal = Goal::pose(Space::Spatial, pose.pos, pose.rot);
        t.poses += 1;
        let Some(algebraic) = solve_closed_form(robot, &goal, &cf, &opts, 1e-4, &mut s) else {
            t.degenerate += 1;
            continue;
        };
        if !algebraic
            .iter()
            .any(|a| posture_distance(robot, &a.q, &q) < 1e-6)
        {
            t.lost += 1;
        }
        // Over the whole torus: the raw candidates that solve the pose, once each (each
        // polished by Newton when it maps into the limits).
        cf.solve(&pose.rot, &pose.pos, &mut raw).unwrap();
        let mut torus: Vec<Vec<f64>> = Vec::new();
        for c in &raw {
            let inside: Option<Vec<f64>> = robot
                .chain
                .joints()
                .iter()
                .enumerate()
                .map(|(i, j)| ik::into_limits(c[i], j.limits.lower, j.limits.upper, robot.home[i]))
                .collect();
            let candidate = match inside {
                Some(q0) => {
                    let sol = ik::solve(robot, &goal, &q0, &opts, &mut s);
                    sol.converged().then_some(sol.q)
                }
                None => {
                    let tc = tool_pose(&robot.chain, c);
                    ((tc.pos - pose.pos).norm() < 1e-6 * robot.characteristic_length
                        && (tc.rot - pose.rot).norm() < 1e-6)
                        .then(|| c.to_vec())
                }
            };
            let Some(c) = candidate else { continue };
            let new = torus.iter().all(|u| {
                u.iter()
                    .zip(&c)
                    .map(|(a, b)| wrap_angle(a - b).abs())
                    .fold(0.0, f64::max)
                    > 1e-5
            });
            if new {
                torus.push(c);
            }
        }
        if torus.len() % 2 == 1 || torus.len() > 16 {
            t.odd_or_many += 1;
        }
        t.counts[torus.len().min(16)] += 1;
        let mut gs = rng(seed.wrapping_mul(1_000_003).wrapping_add(case as u64));
        let mut found: Vec<Vec<f64>> = Vec::new();
        let mut q0 = vec![0.0; 6];
        for _ in 0..starts {
            random_configuration(robot, &mut gs, &mut q0);
            let sol = ik::solve(robot, &goal, &q0, &opts, &mut s);
            if sol.converged()
                && found
                    .iter()
                    .all(|f| posture_distance(robot, f, &sol.q) > 1e-4)
            {
                found.push(sol.q);
            }
        }
        if found.iter().any(|m| {
            algebraic
                .iter()
                .all(|a| posture_distance(robot, &a.q, m) > 1e-4)
        }) {
            t.missed += 1;
            eprintln!(
                "{} case {case}: multi-start {found:?} vs algebraic {:?}",
                robot.name,
                algebraic.iter().map(|a| &a.q).collect::<Vec<_>>()
            );
        }
        t.postures += algebraic.len();
        t.algebraic_only += algebraic
            .iter()
            .filter(|a| {
                found
                    .iter()
                    .all(|m| posture_distance(robot, &a.q, m) > 1e-4)
            })
            .count();
    }
    t
}
