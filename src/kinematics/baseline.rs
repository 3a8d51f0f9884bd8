//! A naive forward kinematics, the way a first implementation would write it: nalgebra
//! isometries with an axis-angle quaternion per joint, straight from the described joint
//! frames. It is the timing baseline of `redarm bench` and the criterion benches, and an
//! independent cross-check of the aligned kernels in the tests.

use nalgebra::{Isometry3, Translation3, UnitQuaternion};

use crate::model::{Chain, JointKind};

/// The tool pose in the base frame, computed naively.
pub fn tool_pose_naive(chain: &Chain, q: &[f64]) -> Isometry3<f64> {
    let mut t = Isometry3::identity();
    for (j, &qi) in chain.joints().iter().zip(q) {
        let motion = match j.kind {
            JointKind::Revolute => Isometry3::from_parts(
                Translation3::identity(),
                UnitQuaternion::from_axis_angle(&j.axis, qi),
            ),
            JointKind::Prismatic => Isometry3::from_parts(
                Translation3::from(j.axis.into_inner() * qi),
                UnitQuaternion::identity(),
            ),
        };
        t = t * j.placement * motion;
    }
    t * chain.tool()
}
