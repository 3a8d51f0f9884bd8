//! `ik` and `selfmotion`: the solutions found at a target, one per self-motion
//! component, and per component its figures. Joint values in rad (revolute) and m
//! (prismatic); positions in m, base frame; singularity measures unit-free.

use serde::Serialize;

use super::rows;
use crate::collision::Scene;
use crate::kinematics::tool_pose;
use crate::model::Robot;
use crate::selfmotion::{self, SearchReport, SelfMotion, Span, TracePoint, planar3r};
use crate::task::{Goal, rotation_log};

/// How the components were searched.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SearchSummary {
    /// `closed form (...)`, `sweep (...)` or `multi-start`.
    pub solver: String,
    /// Starts tried (0 for a closed form).
    pub starts: usize,
    /// Components exactly one start found.
    pub found_once: usize,
    /// Components exactly two starts found.
    pub found_twice: usize,
    /// Chao's estimate of the components no start found.
    pub estimated_missing: f64,
}

impl SearchSummary {
    pub fn new(r: &SearchReport) -> Self {
        Self {
            solver: r.solver.name().to_string(),
            starts: r.starts,
            found_once: r.found_once,
            found_twice: r.found_twice,
            estimated_missing: r.estimated_missing(),
        }
    }
}

/// The goal solved for.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GoalReport {
    /// Rows of the 6 x n geometric Jacobian the goal prescribes.
    pub rows: Vec<usize>,
    /// m.
    pub position: Vec<f64>,
    /// 3 x 3, base frame (for goals with an orientation).
    pub rotation: Vec<Vec<f64>>,
}

/// One solution: a configuration on one component.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SolutionReport {
    pub component: usize,
    pub q: Vec<f64>,
    /// |tool position - goal|, m.
    pub position_error: f64,
    /// The rotation angle between the tool and the goal, rad (goals with an orientation).
    pub orientation_error: Option<f64>,
    pub sigma_min: f64,
    pub manipulability: f64,
    /// The arm angle, rad, for an arm with a spherical shoulder and wrist
    /// ([`crate::ik::arm_angle`]; absent for other arms, or where it is undefined).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub arm_angle: Option<f64>,
}

/// A traced curve's shape.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CurveReport {
    pub closed: bool,
    /// Joint-space length, rad or m.
    pub length: f64,
    pub points: usize,
}

/// A joint held at a value (`--lock`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LockReport {
    /// 1-based, as `--lock` takes it.
    pub joint: usize,
    pub name: String,
    /// rad or m.
    pub value: f64,
}

impl LockReport {
    /// The reports of `locks` on `robot`.
    pub fn of(robot: &Robot, locks: &[selfmotion::Lock]) -> Vec<LockReport> {
        locks
            .iter()
            .map(|l| LockReport {
                joint: l.joint + 1,
                name: robot.chain.joints()[l.joint].name.clone(),
                value: l.value,
            })
            .collect()
    }
}

/// `redarm ik`: every distinct solution found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct IkReport {
    pub robot: String,
    pub goal: GoalReport,
    /// r = n - m, of the joints left free (n less the locked ones).
    pub redundancy: isize,
    /// The joints held (`--lock`); the solutions hold them at these values, and their
    /// singularity measures are those of the free joints' Jacobian.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub locked: Vec<LockReport>,
    /// The arm angle held (`--arm-angle`), rad.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub arm_angle: Option<f64>,
    pub components: usize,
    pub search: SearchSummary,
    pub solutions: Vec<SolutionReport>,
    /// r = 1: the traced curves.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub curves: Option<Vec<CurveReport>>,
    /// `rad`, or each joint's unit when some are prismatic (for the text table).
    #[serde(skip)]
    pub joint_units: String,
}

impl IkReport {
    /// The report of `solutions` (one per component, [`selfmotion::solutions`]).
    pub fn new(
        robot: &Robot,
        goal: &Goal,
        sm: &SelfMotion,
        report: &SearchReport,
        solutions: &[&TracePoint],
    ) -> Self {
        let arm_angle = crate::ik::arm_angle::ArmAngle::detect(robot);
        Self {
            robot: robot.name.clone(),
            goal: GoalReport {
                rows: goal.rows.to_vec(),
                position: goal.position.as_slice().to_vec(),
                rotation: rows(&goal.rotation),
            },
            redundancy: robot.dof() as isize - goal.dim() as isize,
            locked: Vec::new(),
            arm_angle: None,
            components: sm.components(),
            search: SearchSummary::new(report),
            solutions: solutions
                .iter()
                .enumerate()
                .map(|(k, p)| {
                    let t = tool_pose(&robot.chain, &p.q);
                    SolutionReport {
                        component: k,
                        q: p.q.clone(),
                        position_error: (t.pos - goal.position).norm(),
                        orientation_error: goal
                            .has_angular()
                            .then(|| rotation_log(&(goal.rotation * t.rot.transpose())).norm()),
                        sigma_min: p.sigma_min,
                        manipulability: p.manipulability,
                        arm_angle: arm_angle.as_ref().and_then(|a| a.angle(&p.q)),
                    }
                })
                .collect(),
            curves: match sm {
                SelfMotion::Curves(c) => Some(
                    c.iter()
                        .map(|c| CurveReport {
                            closed: c.closed(),
                            length: c.length,
                            points: c.points.len(),
                        })
                        .collect(),
                ),
                _ => None,
            },
            joint_units: joint_units(robot),
        }
    }
}

impl IkReport {
    /// The same report, saying which joints were held: `locks` of `robot`, the
    /// redundancy that of the joints left free.
    pub fn with_locks(mut self, robot: &Robot, locks: &[selfmotion::Lock]) -> Self {
        self.redundancy -= locks.len() as isize;
        self.locked = LockReport::of(robot, locks);
        self
    }

    /// The same report, saying that the arm angle was held at `psi` (one degree of
    /// redundancy fewer).
    pub fn with_arm_angle(mut self, psi: f64) -> Self {
        self.redundancy -= 1;
        self.arm_angle = Some(psi);
        self
    }

    /// The report of a held search ([`selfmotion::search_holding`]): its solutions (one
    /// per component, checked), and what was held. Err when no solution is usable.
    pub fn of_held(
        robot: &Robot,
        goal: &Goal,
        found: &selfmotion::HeldSearch,
    ) -> Result<Self, selfmotion::TargetError> {
        let solutions = selfmotion::checked_solutions(&found.set, &found.report, &goal.position)?;
        let r = Self::new(robot, goal, &found.set, &found.report, &solutions)
            .with_locks(robot, &found.locks);
        Ok(match found.arm_angle {
            Some(psi) => r.with_arm_angle(psi),
            None => r,
        })
    }
}

impl SelfMotionReport {
    /// The same report, saying which joints were held (see [`IkReport::with_locks`]).
    pub fn with_locks(mut self, robot: &Robot, locks: &[selfmotion::Lock]) -> Self {
        self.redundancy -= locks.len() as isize;
        self.locked = LockReport::of(robot, locks);
        self
    }
}

/// The least and greatest of `values` (None when there are none).
fn span(values: impl Iterator<Item = f64>) -> Option<[f64; 2]> {
    values.fold(None, |acc, v| match acc {
        None => Some([v, v]),
        Some([lo, hi]) => Some([lo.min(v), hi.max(v)]),
    })
}

/// The span of angles taken in order, each step read as the shortest turn (so the
/// values are continuous along the sequence), from the first in (-pi, pi].
fn unwrapped_span(angles: &[f64]) -> Option<[f64; 2]> {
    let first = *angles.first()?;
    let mut at = first;
    let mut prev = first;
    span(std::iter::once(first).chain(angles[1..].iter().map(|&a| {
        at += crate::model::joint_space::wrap_angle(a - prev);
        prev = a;
        at
    })))
}

/// `rad`, or each joint's unit when some are prismatic.
fn joint_units(robot: &Robot) -> String {
    let units: Vec<&str> = robot
        .chain
        .joints()
        .iter()
        .map(|j| match j.kind {
            crate::model::JointKind::Prismatic => "m",
            crate::model::JointKind::Revolute => "rad",
        })
        .collect();
    if units.iter().all(|u| *u == "rad") {
        "rad".to_string()
    } else {
        units.join(", ")
    }
}

/// One component of a self-motion set.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ComponentReport {
    pub points: usize,
    pub sigma_min: Span,
    /// m; null without obstacles.
    pub clearance: Option<Span>,
    pub free_fraction: f64,
    /// r = 1: whether the curve closes, how each end ended (`Closed`, `Limit(j)`,
    /// `Stuck`, `Truncated`), its length (rad, m) and its local minima of sigma_min below
    /// the trace's threshold.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub closed: Option<bool>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ends: Option<Vec<String>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub length: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub singular_crossings: Option<usize>,
    /// r > 1: the component is sampled; the walk's length (rad, m) and how many later
    /// solutions landed on it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sampled: Option<bool>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub walk_length: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub joined: Option<usize>,
    /// The complete sweep's held joint's least and greatest value on the component
    /// (rad; see [`SelfMotionReport::held_joint`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub held_range: Option<[f64; 2]>,
    /// The arm angle's least and greatest value along the component (rad, continuous
    /// along it, the first point's in (-pi, pi]; a span of 2 pi or more: every arm
    /// angle), for arms with a spherical shoulder and wrist.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub arm_angle_range: Option<[f64; 2]>,
    /// The configurations, in order along the component.
    pub q: Vec<Vec<f64>>,
}

/// `redarm selfmotion`: the self-motion set at a point or pose, component by component.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SelfMotionReport {
    pub design: String,
    /// m, base frame.
    pub point: Vec<f64>,
    /// r = n - m, of the joints left free.
    pub redundancy: isize,
    /// The joints held (`--lock`).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub locked: Vec<LockReport>,
    pub components: usize,
    pub search: SearchSummary,
    /// The joint the complete sweep held (1-based), whose range each component gives.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub held_joint: Option<usize>,
    /// The planar 3R's closed-form count at this point (position goals of planar 3R
    /// arms; null otherwise).
    pub closed_form_components: Option<usize>,
    pub self_motion: Vec<ComponentReport>,
}

impl SelfMotionReport {
    /// `singular_eps`: the threshold of the singular crossings along traced curves.
    pub fn new(
        robot: &Robot,
        scene: &Scene,
        goal: &Goal,
        sm: &SelfMotion,
        report: &SearchReport,
        singular_eps: f64,
    ) -> Self {
        let arm_angle = crate::ik::arm_angle::ArmAngle::detect(robot);
        let base = |points: &[TracePoint]| {
            let f = selfmotion::summary::figures(robot, scene, points);
            let held_range = report
                .held
                .and_then(|h| span(points.iter().map(|p| p.q[h])));
            let arm_angle_range = arm_angle.as_ref().and_then(|a| {
                let psi: Option<Vec<f64>> = points.iter().map(|p| a.angle(&p.q)).collect();
                unwrapped_span(&psi?)
            });
            ComponentReport {
                held_range,
                arm_angle_range,
                points: f.points,
                sigma_min: f.sigma_min,
                clearance: f.clearance,
                free_fraction: f.free_fraction,
                closed: None,
                ends: None,
                length: None,
                singular_crossings: None,
                sampled: None,
                walk_length: None,
                joined: None,
                q: points.iter().map(|p| p.q.clone()).collect(),
            }
        };
        let self_motion = match sm {
            SelfMotion::Curves(c) => c
                .iter()
                .map(|c| ComponentReport {
                    closed: Some(c.closed()),
                    ends: Some(c.ends.iter().map(|e| format!("{e:?}")).collect()),
                    length: Some(c.length),
                    singular_crossings: Some(c.singular_crossings(singular_eps)),
                    ..base(&c.points)
                })
                .collect(),
            SelfMotion::Isolated(p) => p.iter().map(|p| base(std::slice::from_ref(p))).collect(),
            // One entry per component counted: the random walk from its IK solution, then
            // the later starts' solutions that landed on it.
            SelfMotion::Sampled { walks, joined, .. } => walks
                .iter()
                .zip(joined)
                .map(|(w, j)| {
                    let samples: Vec<TracePoint> = w.iter().chain(j).cloned().collect();
                    ComponentReport {
                        sampled: Some(true),
                        walk_length: Some(w.last().map_or(0.0, |p| p.arc)),
                        joined: Some(j.len()),
                        ..base(&samples)
                    }
                })
                .collect(),
        };
        let x = goal.position;
        Self {
            design: robot.name.clone(),
            point: x.as_slice().to_vec(),
            redundancy: robot.dof() as isize - goal.dim() as isize,
            locked: Vec::new(),
            components: sm.components(),
            search: SearchSummary::new(report),
            held_joint: report.held.map(|h| h + 1),
            closed_form_components: planar3r::lengths(robot)
                .filter(|_| goal.dim() == 2)
                .map(|l| planar3r::component_count(l, (x - robot.chain.base_point()).norm())),
            self_motion,
        }
    }
}
