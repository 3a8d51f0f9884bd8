//! `kin` and `dyn`: one document per sample, with the keys of the reference data
//! (`tests/data/*/*.json`, Pinocchio's conventions): poses as 4 x 4 row-major matrices in
//! the base frame, Jacobians with the linear rows (m/s per joint rate) first, then the
//! angular ones (rad/s), base-frame axes.

use nalgebra::{DMatrix, Vector3};
use serde::Serialize;

use super::rows;
use crate::dynamics::{CrbaScratch, RneaScratch, gravity_torque, inertia_matrix, rnea};
use crate::kinematics::{Data, Measures, RANK_TOL, drift_acceleration, joint_frame};
use crate::model::{Frame, Robot};
use crate::task::{Goal, TaskScratch};

/// The task's Jacobian and its singularity measures (computed with the linear rows
/// divided by L: unit-free).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TaskMeasures {
    /// The task, by name (`position`, `pose`, ...).
    #[serde(rename = "type")]
    pub task: &'static str,
    /// m x n: the task's rows of `jacobian_world` (m/s and rad/s per joint rate).
    pub jacobian: Vec<Vec<f64>>,
    /// Largest first.
    pub singular_values: Vec<f64>,
    pub sigma_min: f64,
    /// sigma_max / sigma_min (null at a singularity).
    pub condition: f64,
    /// Yoshikawa's measure: the product of the singular values.
    pub manipulability: f64,
    pub rank: usize,
}

/// Forward kinematics at one sample.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct KinSample {
    pub index: usize,
    /// rad, m.
    pub q: Vec<f64>,
    /// rad/s, m/s (when the sample has it).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub v: Option<Vec<f64>>,
    /// The tool frame in the base frame.
    pub tool_pose: [[f64; 4]; 4],
    /// Each joint frame in the base frame.
    pub joint_frames: Vec<[[f64; 4]; 4]>,
    /// 6 x n geometric Jacobian of the tool origin.
    pub jacobian_world: Vec<Vec<f64>>,
    /// Jdot v: the tool's acceleration at zero joint acceleration (m/s^2, rad/s^2; when
    /// the sample has `v`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub drift_acceleration_world: Option<Vec<f64>>,
    pub task: TaskMeasures,
}

/// Inverse dynamics at one sample.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DynSample {
    pub index: usize,
    pub q: Vec<f64>,
    pub v: Vec<f64>,
    pub a: Vec<f64>,
    /// RNEA: tau = H a + C v + g (N m, N).
    pub tau: Vec<f64>,
    /// CRBA: the joint-space inertia matrix H (kg m^2, kg).
    pub inertia: Vec<Vec<f64>>,
    /// g(q) (N m, N).
    pub gravity_torque: Vec<f64>,
}

/// The scratch behind [`KinSample`] and [`DynSample`], reused from sample to sample.
pub struct PerSample<'a> {
    robot: &'a Robot,
    goal: Goal,
    task: TaskScratch,
    jacobian: DMatrix<f64>,
    measures: Measures,
    drift: Vec<Frame>,
    rnea: RneaScratch,
    crba: CrbaScratch,
}

impl<'a> PerSample<'a> {
    pub fn new(robot: &'a Robot) -> Self {
        // The task's rows at whatever point the sample reaches: only the Jacobian is used.
        let goal = Goal::for_task(robot, Vector3::zeros(), None);
        Self {
            task: TaskScratch::new(robot, &goal),
            jacobian: DMatrix::zeros(goal.dim(), robot.dof()),
            measures: Measures::empty(),
            drift: Data::new(&robot.chain).frames,
            rnea: RneaScratch::new(&robot.chain),
            crba: CrbaScratch::new(&robot.chain),
            goal,
            robot,
        }
    }

    /// Forward kinematics of sample `index` at `q` (and `v`).
    pub fn kin(&mut self, index: usize, q: &[f64], v: Option<&[f64]>) -> KinSample {
        let (robot, chain) = (self.robot, &self.robot.chain);
        let s = &mut self.task;
        s.linearise(robot, &self.goal, q);
        self.goal
            .task_jacobian(&s.data.jac, 1.0, &mut self.jacobian);
        s.measures(RANK_TOL, &mut self.measures);
        let m = &self.measures;
        KinSample {
            index,
            q: q.to_vec(),
            v: v.map(<[f64]>::to_vec),
            tool_pose: s.data.tool.to_rows(),
            joint_frames: s
                .data
                .frames
                .iter()
                .enumerate()
                .map(|(i, g)| joint_frame(chain, i, g).to_rows())
                .collect(),
            jacobian_world: rows(&s.data.jac),
            drift_acceleration_world: v.map(|v| {
                drift_acceleration(chain, q, v, &mut self.drift)
                    .as_slice()
                    .to_vec()
            }),
            task: TaskMeasures {
                task: robot.task.name(),
                jacobian: rows(&self.jacobian),
                singular_values: m.singular_values.clone(),
                sigma_min: m.sigma_min,
                condition: m.condition,
                manipulability: m.manipulability,
                rank: m.rank,
            },
        }
    }

    /// Inverse dynamics of sample `index` at (q, v, a).
    pub fn dynamics(&mut self, index: usize, q: &[f64], v: &[f64], a: &[f64]) -> DynSample {
        let (robot, n) = (self.robot, self.robot.dof());
        let mut tau = vec![0.0; n];
        let mut g = vec![0.0; n];
        let mut h = DMatrix::zeros(n, n);
        rnea(
            &robot.chain,
            &robot.gravity,
            q,
            v,
            a,
            &mut self.rnea,
            &mut tau,
        );
        inertia_matrix(&robot.chain, q, &mut self.crba, &mut h);
        gravity_torque(robot, q, &mut self.rnea, &mut g);
        DynSample {
            index,
            q: q.to_vec(),
            v: v.to_vec(),
            a: a.to_vec(),
            tau,
            inertia: rows(&h),
            gravity_torque: g,
        }
    }
}
