//! An arm with one joint held fixed: the chain that remains when a joint is locked at a
//! value (a seven-joint arm with one joint locked is the six-joint problem its users
//! solve; `redarm ik --lock`). Stage: model, in memory; frames as in [`super::Joint`];
//! units m, rad, kg.
//!
//! Locking joint j at v replaces its motion by the constant pose `P_j M_j(v)` (its
//! placement, then the turn or slide by v): the next joint is placed through it (or the
//! tool, for the last joint), the link joint j carried rides on the link before it (on
//! the base for the first joint, where it no longer moves and drops out of the
//! dynamics), and so do its collision parts. The tool pose of the locked arm at the
//! remaining joints equals the full arm's at those joints with v inserted.

use nalgebra::{Isometry3, Translation3, UnitQuaternion};

use super::description::{Description, JointDesc};
use super::error::ModelError;
use super::geometry::{BodyPart, LinkGeometry};
use super::validate::assemble;
use super::{Joint, JointKind, Robot};

/// How far past a limit a locked value may be (then it is taken as on the limit).
const LIMIT_SLACK: f64 = 1e-9;

/// The constant pose of joint `j` at `value`: its placement, then its own motion.
pub fn joint_pose(j: &Joint, value: f64) -> Isometry3<f64> {
    let motion = match j.kind {
        JointKind::Revolute => Isometry3::from_parts(
            Translation3::identity(),
            UnitQuaternion::from_axis_angle(&j.axis, value),
        ),
        JointKind::Prismatic => Isometry3::from_parts(
            Translation3::from(j.axis.into_inner() * value),
            UnitQuaternion::identity(),
        ),
    };
    j.placement * motion
}

impl Robot {
    /// This arm with joint `joint` (0-based) fixed at `value` (rad or m, within its
    /// limits to 1e-9): one joint fewer, the same tool, task, home (less the locked
    /// joint), gravity and characteristic length. The locked joint's link and collision
    /// parts ride on the link before it; with capsule links, the link before it becomes
    /// one capsule to the next joint, of the larger of the two radii (the locked arm is
    /// a kinematic model first: check collisions on the full arm). Self-collision pairs
    /// that name the locked joint's body are dropped.
    pub fn with_joint_locked(&self, joint: usize, value: f64) -> Result<Robot, ModelError> {
        let joints = self.chain.joints();
        let n = joints.len();
        if joint >= n {
            return Err(ModelError::LockIndex { joint, dof: n });
        }
        let locked = &joints[joint];
        let (lower, upper) = (locked.limits.lower, locked.limits.upper);
        if !value.is_finite() || value < lower - LIMIT_SLACK || value > upper + LIMIT_SLACK {
            return Err(ModelError::LockOutsideLimits {
                joint,
                name: locked.name.clone(),
                value,
                lower,
                upper,
            });
        }
        if n == 1 {
            return Err(ModelError::NoJoints);
        }
        let value = value.clamp(lower, upper);
        let pose = joint_pose(locked, value);
        let mut descs: Vec<JointDesc> = joints
            .iter()
            .map(|j| JointDesc {
                name: j.name.clone(),
                kind: j.kind,
                placement: j.placement,
                axis: j.axis.into_inner(),
                limits: j.limits,
                radius: j.radius,
                body: Some(j.body),
            })
            .collect();
        let mut tool = *self.chain.tool();
        if joint + 1 < n {
            descs[joint + 1].placement = pose * descs[joint + 1].placement;
        } else {
            tool = pose * tool;
        }
        if joint > 0 {
            let before = &mut descs[joint - 1];
            let carried = locked.body.transformed(&pose);
            before.body = before.body.map(|b| b.merged(&carried));
            before.radius = before.radius.max(locked.radius);
        }
        descs.remove(joint);
        let geometry = match &self.geometry {
            LinkGeometry::Capsules => LinkGeometry::Capsules,
            LinkGeometry::Bodies(bodies) => {
                let mut bodies = bodies.clone();
                // Body joint + 1 rides on joint `joint`; it joins body `joint`, which
                // rides on the joint before (or is the base), where the locked joint's
                // frame is `pose`.
                let gone = bodies.remove(joint + 1);
                bodies[joint]
                    .parts
                    .extend(gone.parts.into_iter().map(|p| BodyPart {
                        origin: pose * p.origin,
                        shape: p.shape,
                    }));
                LinkGeometry::Bodies(bodies)
            }
        };
        let gone_name = match &self.geometry {
            LinkGeometry::Capsules => locked.name.clone(),
            LinkGeometry::Bodies(b) => b[joint + 1].name.clone(),
        };
        let mut self_collision = self.self_collision.clone();
        let names_gone = |p: &[String; 2]| p.contains(&gone_name);
        self_collision.allow.retain(|p| !names_gone(p));
        self_collision.check.retain(|p| !names_gone(p));
        let mut home = self.home.clone();
        home.remove(joint);
        let mut notes = self.notes.clone();
        notes.push(format!("joint `{}` locked at {value}", locked.name));
        assemble(Description {
            name: self.name.clone(),
            space: self.space,
            joints: descs,
            tool,
            home: Some(home),
            task: self.task,
            gravity: Some(self.gravity),
            characteristic_length: Some(self.characteristic_length),
            notes,
            geometry,
            self_collision,
        })
    }

    /// The full configuration of this arm from one of the arm locked at `joint` =
    /// `value` ([`Robot::with_joint_locked`]): `q` with `value` inserted at `joint`.
    pub fn unlock_configuration(joint: usize, value: f64, q: &[f64]) -> Vec<f64> {
        let mut full = Vec::with_capacity(q.len() + 1);
        full.extend_from_slice(&q[..joint]);
        full.push(value);
        full.extend_from_slice(&q[joint..]);
        full
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::tool_pose;
    use crate::model::joint_space::{random_configuration, rng};

    fn locked_tool_matches(robot: &Robot) {
        let mut g = rng(7);
        let mut q = vec![0.0; robot.dof()];
        for case in 0..40 {
            random_configuration(robot, &mut g, &mut q);
            let joint = case % robot.dof();
            let locked = robot.with_joint_locked(joint, q[joint]).unwrap();
            assert_eq!(locked.dof(), robot.dof() - 1);
            let mut rest = q.clone();
            rest.remove(joint);
            let a = tool_pose(&robot.chain, &q);
            let b = tool_pose(&locked.chain, &rest);
            assert!((a.pos - b.pos).norm() < 1e-13, "{} case {case}", robot.name);
            assert!((a.rot - b.rot).norm() < 1e-13, "{} case {case}", robot.name);
            assert_eq!(Robot::unlock_configuration(joint, q[joint], &rest), q);
        }
    }

    #[test]
    fn the_locked_arm_reaches_where_the_full_arm_does_with_the_value_inserted() {
        locked_tool_matches(&crate::testing::panda_like());
        locked_tool_matches(&crate::testing::planar_4r());
        locked_tool_matches(&crate::testing::ur5_like());
    }

    #[test]
    fn a_prismatic_joint_locks_at_its_displacement() {
        let robot = crate::model::RobotBuilder::spatial("rp")
            .revolute("a", Isometry3::identity(), nalgebra::Vector3::z())
            .prismatic(
                "b",
                Isometry3::translation(0.3, 0.0, 0.0),
                nalgebra::Vector3::x(),
            )
            .limits(1, 0.0, 0.5)
            .revolute(
                "c",
                Isometry3::translation(0.2, 0.0, 0.0),
                nalgebra::Vector3::y(),
            )
            .tool(Isometry3::translation(0.0, 0.0, 0.1))
            .build()
            .unwrap();
        locked_tool_matches(&robot);
        let locked = robot.with_joint_locked(1, 0.25).unwrap();
        let t = tool_pose(&locked.chain, &[0.0, 0.0]);
        assert!((t.pos - nalgebra::Vector3::new(0.75, 0.0, 0.1)).norm() < 1e-15);
    }

    #[test]
    fn the_locked_arm_keeps_the_mass_that_still_moves() {
        let robot = crate::model::RobotBuilder::planar(&[1.0, 0.8, 0.6])
            .body(
                0,
                2.0,
                nalgebra::Vector3::new(0.5, 0.0, 0.0),
                nalgebra::Matrix3::identity() * 0.1,
            )
            .body(
                1,
                3.0,
                nalgebra::Vector3::new(0.4, 0.0, 0.0),
                nalgebra::Matrix3::identity() * 0.1,
            )
            .body(
                2,
                4.0,
                nalgebra::Vector3::new(0.3, 0.0, 0.0),
                nalgebra::Matrix3::identity() * 0.1,
            )
            .build()
            .unwrap();
        let middle = robot.with_joint_locked(1, 0.4).unwrap();
        assert!((middle.chain.mass() - 9.0).abs() < 1e-12);
        // Link 2 rides on link 1: its centre of mass is where the full arm's is.
        let b = &middle.chain.joints()[0].body;
        let com = (2.0 * 0.5 + 3.0 * (1.0 + 0.4 * 0.4f64.cos())) / 5.0;
        assert!((b.com.x - com).abs() < 1e-12, "{:?}", b.com);
        // The first joint's link no longer moves: it becomes part of the base.
        let base = robot.with_joint_locked(0, 0.4).unwrap();
        assert!((base.chain.mass() - 7.0).abs() < 1e-12);
    }

    #[test]
    fn a_value_outside_the_limits_or_a_joint_past_the_last_is_refused() {
        let robot = crate::testing::panda_like();
        let upper = robot.chain.joints()[3].limits.upper;
        let e = robot.with_joint_locked(3, upper + 0.1).unwrap_err();
        assert!(
            matches!(e, ModelError::LockOutsideLimits { joint: 3, .. }),
            "{e}"
        );
        assert!(e.to_string().contains("outside its limits"), "{e}");
        let e = robot.with_joint_locked(7, 0.0).unwrap_err();
        assert_eq!(e.to_string(), "joint 8: the arm has 7 joints");
        // On the limit (to rounding) is within.
        assert!(robot.with_joint_locked(3, upper + 1e-12).is_ok());
    }
}
