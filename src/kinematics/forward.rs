//! Forward kinematics: the aligned joint frames G_i and the tool pose, in the base frame.
//!
//! G_i = G_{i-1} * P_i * M_z(q_i) with M_z a rotation about local z (revolute) or a
//! translation along it (prismatic); the joint axis in the base frame is G_i's z column
//! and the joint origin is G_i's translation. The described joint frame is
//! F_i = G_i A_i^T ([`joint_frame`]).

use super::trig::sin_cos;
use crate::model::{AlignedJoint, Chain, Frame, JointKind};

/// One joint step: `parent * placement * M_z(q)`, with `(s, c)` the sine and cosine of
/// `q` (unused by a prismatic joint).
#[inline(always)]
fn step(parent: &Frame, joint: &AlignedJoint, q: f64, (s, c): (f64, f64)) -> Frame {
    let p = &joint.placement;
    match joint.kind {
        JointKind::Revolute => {
            // parent.rot * placement.rot * Rz(q): mix the first two columns.
            let r = joint.placed(&parent.rot);
            let c0 = r.column(0) * c + r.column(1) * s;
            let c1 = r.column(1) * c - r.column(0) * s;
            let mut rot = r;
            rot.set_column(0, &c0);
            rot.set_column(1, &c1);
            Frame {
                rot,
                pos: parent.pos + parent.rot * p.pos,
            }
        }
        JointKind::Prismatic => {
            let rot = joint.placed(&parent.rot);
            Frame {
                pos: parent.pos + parent.rot * p.pos + rot.column(2) * q,
                rot,
            }
        }
    }
}

/// The tool pose in the base frame. Allocation-free; needs no scratch.
///
/// Panics if `q.len()` differs from the chain's joint count.
///
/// ```
/// use redarm::kinematics::tool_pose;
/// use redarm::model::RobotBuilder;
///
/// let robot = RobotBuilder::planar(&[1.0, 1.0]).build()?;
/// let t = tool_pose(&robot.chain, &[0.0, std::f64::consts::FRAC_PI_2]);
/// assert!((t.pos.x - 1.0).abs() < 1e-15 && (t.pos.y - 1.0).abs() < 1e-15);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn tool_pose(chain: &Chain, q: &[f64]) -> Frame {
    let joints = chain.aligned();
    assert_eq!(q.len(), joints.len(), "q has the wrong length");
    walk(joints, q, |_, _| ()).compose(chain.aligned_tool())
}

/// Every aligned joint frame G_i into `frames` (length n) and the tool pose.
pub fn forward(chain: &Chain, q: &[f64], frames: &mut [Frame]) -> Frame {
    aligned_frames(chain, q, frames).compose(chain.aligned_tool())
}

/// Every aligned joint frame G_i into `frames` (length n); returns the last one.
pub fn aligned_frames(chain: &Chain, q: &[f64], frames: &mut [Frame]) -> Frame {
    let joints = chain.aligned();
    assert_eq!(q.len(), joints.len(), "q has the wrong length");
    assert_eq!(frames.len(), joints.len(), "frames has the wrong length");
    walk(joints, q, |i, g| frames[i] = *g)
}

/// The joint steps from the base, `visit(i, G_i)` after each; returns the last frame.
#[inline(always)]
fn walk(joints: &[AlignedJoint], q: &[f64], mut visit: impl FnMut(usize, &Frame)) -> Frame {
    let mut g = Frame::IDENTITY;
    for (i, (joint, &qi)) in joints.iter().zip(q).enumerate() {
        g = step(&g, joint, qi, sin_cos(qi));
        visit(i, &g);
    }
    g
}

/// The described frame F_i of joint `i` (its child link frame) from its aligned frame.
pub fn joint_frame(chain: &Chain, i: usize, aligned: &Frame) -> Frame {
    Frame {
        rot: aligned.rot * chain.aligned()[i].align.transpose(),
        pos: aligned.pos,
    }
}
