//! The self-motion set with joints held fixed (`redarm ik --lock`): the search of
//! [`super::search`] on the arm that remains once each held joint is locked at its value
//! ([`Robot::with_joint_locked`]), its configurations given back as the full arm's, the
//! held values inserted. A seven-joint arm under a full pose with one joint held is a
//! six-joint problem: every posture comes from the remaining chain's closed form, the
//! general elimination when it has no geometric one.
//!
//! The singularity measures (sigma_min, manipulability) are those of the remaining
//! arm's task Jacobian: a posture is singular here when the joints that are free to
//! move cannot move the tool every way.
//!
//! The arm angle of a spherical-shoulder-and-wrist arm is held the same way
//! ([`search_arm_angle`], `redarm ik --arm-angle`): every posture at that angle, in
//! closed form ([`crate::ik::arm_angle`]).

use super::{DISTINCT, SearchOptions, SearchReport, SearchScratch, SelfMotion, isolated, search};
use crate::ik::arm_angle::ArmAngle;
use crate::ik::{self, Solver};
use crate::model::{ModelError, Robot};
use crate::task::{Goal, TaskScratch};

/// Why the arm angle cannot be held.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ArmAngleError {
    #[error(
        "the arm has no arm angle: that needs seven revolute joints with a spherical shoulder and wrist (axes 1-3 and 5-7 concurrent); hold a joint instead (--lock)"
    )]
    NotSphericalShoulderAndWrist,
    #[error("the arm angle is held under a full pose (position and orientation)")]
    NotFullPose,
    #[error("expected a finite arm angle in rad")]
    NotFinite,
    #[error(
        "the arm angle is undefined at this pose (the wrist centre on the first joint's axis, or the elbow on the shoulder-wrist line), or a shoulder or wrist joint is left free"
    )]
    Undefined,
}

/// Every posture of `robot` at `goal` (a full pose) with arm angle `psi` (rad), within
/// the limits, as isolated solutions.
pub fn search_arm_angle(
    robot: &Robot,
    goal: &Goal,
    psi: f64,
    opts: &SearchOptions,
) -> Result<(SelfMotion, SearchReport), ArmAngleError> {
    if !psi.is_finite() {
        return Err(ArmAngleError::NotFinite);
    }
    let aa = ArmAngle::detect(robot).ok_or(ArmAngleError::NotSphericalShoulderAndWrist)?;
    if !ik::is_full_pose(robot, goal) {
        return Err(ArmAngleError::NotFullPose);
    }
    let sols = ik::solve_arm_angle(robot, goal, &aa, psi, &opts.ik, DISTINCT)
        .map_err(|_| ArmAngleError::Undefined)?;
    // Only the task Jacobian, for each posture's singularity measures.
    let mut s = TaskScratch::new(robot, goal);
    let report = SearchReport {
        solver: Solver::ArmAngle,
        starts: 0,
        found_once: 0,
        found_twice: 0,
        held: None,
    };
    Ok((isolated(robot, goal, sols, &mut s), report))
}

/// A joint held at a value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lock {
    /// 0-based.
    pub joint: usize,
    /// rad or m, within the joint's limits.
    pub value: f64,
}

/// What [`search_locked`] found.
#[derive(Debug, Clone)]
pub struct LockedSearch {
    /// The components, as configurations of the full arm.
    pub set: SelfMotion,
    pub report: SearchReport,
    /// The arm that remains (one joint fewer per lock).
    pub remaining: Robot,
    /// The locks, in joint order.
    pub locks: Vec<Lock>,
}

/// Every self-motion component of `robot` at `goal` with the `locks` held: the search on
/// the remaining arm, seeded by `seeds` (full configurations, the held entries dropped).
/// Err when a lock names no joint, holds one twice, or puts one outside its limits.
pub fn search_locked(
    robot: &Robot,
    goal: &Goal,
    locks: &[Lock],
    seeds: &[&[f64]],
    opts: &SearchOptions,
) -> Result<LockedSearch, ModelError> {
    let mut locks = locks.to_vec();
    locks.sort_by_key(|l| l.joint);
    if let Some(w) = locks.windows(2).find(|w| w[0].joint == w[1].joint) {
        return Err(ModelError::LockTwice { joint: w[0].joint });
    }
    // Highest first, so that the indices of the ones still to lock stay valid.
    let mut remaining = robot.clone();
    for l in locks.iter().rev() {
        if l.joint >= robot.dof() {
            return Err(ModelError::LockIndex {
                joint: l.joint,
                dof: robot.dof(),
            });
        }
        remaining = remaining.with_joint_locked(l.joint, l.value)?;
    }
    // The values as locked (clamped onto a limit they were within 1e-9 of).
    for l in &mut locks {
        let lim = robot.chain.joints()[l.joint].limits;
        l.value = l.value.clamp(lim.lower, lim.upper);
    }
    let reduce = |q: &[f64]| -> Vec<f64> {
        q.iter()
            .enumerate()
            .filter(|(i, _)| locks.iter().all(|l| l.joint != *i))
            .map(|(_, v)| *v)
            .collect()
    };
    let reduced: Vec<Vec<f64>> = seeds.iter().map(|q| reduce(q)).collect();
    let reduced_refs: Vec<&[f64]> = reduced.iter().map(|q| q.as_slice()).collect();
    let mut s = SearchScratch::new(&remaining, goal);
    let (mut set, mut report) = search(&remaining, goal, &reduced_refs, opts, &mut s);
    // The sweep's held joint, as the full arm numbers it.
    report.held = report.held.and_then(|h| {
        (0..robot.dof())
            .filter(|i| locks.iter().all(|l| l.joint != *i))
            .nth(h)
    });
    set.map_configurations(|q| {
        for l in &locks {
            *q = Robot::unlock_configuration(l.joint, l.value, q);
        }
    });
    Ok(LockedSearch {
        set,
        report,
        remaining,
        locks,
    })
}

/// What a search holds besides the goal: nothing, joints at values, or the arm angle.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum Hold {
    #[default]
    Nothing,
    /// Joints at values ([`search_locked`]).
    Joints(Vec<Lock>),
    /// The arm angle, rad ([`search_arm_angle`]).
    ArmAngle(f64),
}

/// Why a [`Hold`] cannot be searched.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum HoldError {
    #[error(transparent)]
    Lock(#[from] ModelError),
    #[error(transparent)]
    ArmAngle(#[from] ArmAngleError),
    #[error("the goal prescribes {dim} coordinates; {free} joints are left free")]
    TooFewFree { dim: usize, free: usize },
}

/// What [`search_holding`] found: the components as full configurations, how, and what
/// was held (the locks in joint order, as locked).
#[derive(Debug, Clone)]
pub struct HeldSearch {
    pub set: SelfMotion,
    pub report: SearchReport,
    pub locks: Vec<Lock>,
    pub arm_angle: Option<f64>,
}

/// The self-motion search at `goal` holding `hold`: [`search`] for nothing,
/// [`search_locked`] for joints, [`search_arm_angle`] for the arm angle.
pub fn search_holding(
    robot: &Robot,
    goal: &Goal,
    hold: &Hold,
    seeds: &[&[f64]],
    opts: &SearchOptions,
) -> Result<HeldSearch, HoldError> {
    match hold {
        Hold::Nothing => {
            let mut s = SearchScratch::new(robot, goal);
            let (set, report) = search(robot, goal, seeds, opts, &mut s);
            Ok(HeldSearch {
                set,
                report,
                locks: Vec::new(),
                arm_angle: None,
            })
        }
        Hold::Joints(locks) => {
            let free = robot.dof().saturating_sub(locks.len());
            if goal.dim() > free {
                return Err(HoldError::TooFewFree {
                    dim: goal.dim(),
                    free,
                });
            }
            let found = search_locked(robot, goal, locks, seeds, opts)?;
            Ok(HeldSearch {
                set: found.set,
                report: found.report,
                locks: found.locks,
                arm_angle: None,
            })
        }
        Hold::ArmAngle(psi) => {
            let (set, report) = search_arm_angle(robot, goal, *psi, opts)?;
            Ok(HeldSearch {
                set,
                report,
                locks: Vec::new(),
                arm_angle: Some(*psi),
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::tool_pose;
    use crate::model::joint_space::{posture_distance, random_configuration, rng};

    /// On the Panda-like arm (no geometric closed form with a joint held: the general
    /// elimination), every configuration that made a pose is among the solutions with
    /// its own value of the held joint, and every solution holds that value and reaches
    /// the pose.
    #[test]
    fn every_posture_with_the_held_value_is_found() {
        let robot = crate::testing::panda_like();
        let opts = SearchOptions::complete_search(64, 16, 0);
        let mut g = rng(11);
        let mut q = vec![0.0; 7];
        for case in 0..12 {
            random_configuration(&robot, &mut g, &mut q);
            let joint = [0, 2, 6, 3][case % 4];
            let t = tool_pose(&robot.chain, &q);
            let goal = Goal::pose(robot.space, t.pos, t.rot);
            let lock = Lock {
                joint,
                value: q[joint],
            };
            let found = search_locked(&robot, &goal, &[lock], &[], &opts).unwrap();
            assert_eq!(found.remaining.dof(), 6);
            assert!(
                matches!(found.report.solver, crate::ik::Solver::ClosedForm(_)),
                "case {case}: {:?}",
                found.report.solver
            );
            let SelfMotion::Isolated(points) = &found.set else {
                panic!("case {case}: r = 0 gives isolated postures");
            };
            for p in points {
                assert_eq!(p.q[joint], q[joint], "case {case}");
                let tp = tool_pose(&robot.chain, &p.q);
                assert!((tp.pos - t.pos).norm() < 1e-9, "case {case}");
                assert!((tp.rot - t.rot).norm() < 1e-9, "case {case}");
            }
            let nearest = points
                .iter()
                .map(|p| posture_distance(&robot, &p.q, &q))
                .fold(f64::INFINITY, f64::min);
            assert!(nearest < 1e-6, "case {case}: joint {joint}: {nearest}");
        }
    }

    /// On the iiwa, every posture at a random configuration's own arm angle includes it,
    /// and every one holds the angle.
    #[test]
    fn the_arm_angle_is_held() {
        let robot = crate::testing::iiwa14_like();
        let aa = ArmAngle::detect(&robot).unwrap();
        let opts = SearchOptions::default();
        let mut g = rng(3);
        let mut q = vec![0.0; 7];
        for case in 0..20 {
            random_configuration(&robot, &mut g, &mut q);
            let t = tool_pose(&robot.chain, &q);
            let goal = Goal::pose(robot.space, t.pos, t.rot);
            let psi = aa.angle(&q).unwrap();
            let (set, report) = search_arm_angle(&robot, &goal, psi, &opts).unwrap();
            assert_eq!(report.solver, Solver::ArmAngle);
            let SelfMotion::Isolated(points) = &set else {
                panic!("isolated postures");
            };
            for p in points {
                let a = aa.angle(&p.q).unwrap();
                assert!(crate::model::joint_space::wrap_angle(a - psi).abs() < 1e-9);
            }
            let nearest = points
                .iter()
                .map(|p| posture_distance(&robot, &p.q, &q))
                .fold(f64::INFINITY, f64::min);
            assert!(nearest < 1e-9, "case {case}: {nearest}");
        }
        let panda = crate::testing::panda_like();
        let goal = Goal::pose(
            panda.space,
            nalgebra::Vector3::new(0.5, 0.0, 0.4),
            nalgebra::Matrix3::identity(),
        );
        assert_eq!(
            search_arm_angle(&panda, &goal, 0.0, &opts).unwrap_err(),
            ArmAngleError::NotSphericalShoulderAndWrist
        );
    }

    /// Holding two of the planar 3R's joints leaves one for a two-coordinate goal: refused;
    /// holding one leaves the 2R's elbows, each with the held value.
    #[test]
    fn a_hold_that_leaves_too_few_joints_is_refused() {
        let robot = crate::testing::planar_3r();
        let goal = Goal::position(robot.space, nalgebra::Vector3::new(1.5, 0.5, 0.0));
        let opts = SearchOptions::complete_search(64, 16, 0);
        let l = |joint, value| Lock { joint, value };
        let two = Hold::Joints(vec![l(0, 0.2), l(1, 0.1)]);
        let e = search_holding(&robot, &goal, &two, &[], &opts).unwrap_err();
        assert_eq!(e, HoldError::TooFewFree { dim: 2, free: 1 });
        let one = Hold::Joints(vec![l(0, 0.2)]);
        let found = search_holding(&robot, &goal, &one, &[], &opts).unwrap();
        assert_eq!(found.set.components(), 2);
        assert!(found.set.points().all(|p| p.q[0] == 0.2));
        let e = search_holding(&robot, &goal, &Hold::ArmAngle(f64::NAN), &[], &opts).unwrap_err();
        assert_eq!(e, HoldError::ArmAngle(ArmAngleError::NotFinite));
    }

    #[test]
    fn a_joint_held_twice_or_past_the_last_is_refused() {
        let robot = crate::testing::panda_like();
        let goal = Goal::pose(
            robot.space,
            nalgebra::Vector3::new(0.5, 0.0, 0.4),
            nalgebra::Matrix3::identity(),
        );
        let opts = SearchOptions::default();
        let l = |joint| Lock { joint, value: 0.0 };
        let e = search_locked(&robot, &goal, &[l(2), l(2)], &[], &opts).unwrap_err();
        assert_eq!(e.to_string(), "joint 3 is locked twice");
        let e = search_locked(&robot, &goal, &[l(9)], &[], &opts).unwrap_err();
        assert_eq!(e.to_string(), "joint 10: the arm has 7 joints");
    }
}
