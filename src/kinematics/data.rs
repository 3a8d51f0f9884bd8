//! One robot's kinematic state at one configuration, Pinocchio-style: the model
//! ([`Chain`]) is constant and shared, the [`Data`] holds what one evaluation computes and
//! is reused for the next. One forward pass serves everyone downstream: the Jacobian,
//! the task layer's measures and the collision module's link capsules all read the same
//! frames.
//!
//! Frames: the aligned joint frames G_i (joint axis = local z) and the tool pose, all in
//! the base frame; `points` are the joint origins followed by the tool point (n + 1).

use nalgebra::{Matrix6xX, Vector3};

use super::forward::aligned_frames;
use super::jacobian::jacobian_from_frames;
use crate::model::{Chain, Frame};

/// Kinematic data of one configuration (see the module docs). Allocate once per robot.
#[derive(Debug, Clone)]
pub struct Data {
    /// Aligned joint frames G_i, base frame.
    pub frames: Vec<Frame>,
    /// Tool pose, base frame.
    pub tool: Frame,
    /// Joint origins then the tool point (n + 1 points), base frame, m.
    pub points: Vec<Vector3<f64>>,
    /// 6 x n geometric Jacobian (linear, angular; base-frame axes), valid after
    /// [`Data::jacobian`].
    pub jac: Matrix6xX<f64>,
}

impl Data {
    pub fn new(chain: &Chain) -> Self {
        let n = chain.dof();
        Self {
            frames: vec![Frame::IDENTITY; n],
            tool: Frame::IDENTITY,
            points: vec![Vector3::zeros(); n + 1],
            jac: Matrix6xX::zeros(n),
        }
    }

    /// Forward kinematics at q: frames, tool pose and link points. Allocation-free.
    pub fn forward(&mut self, chain: &Chain, q: &[f64]) -> &Frame {
        let last = aligned_frames(chain, q, &mut self.frames);
        self.tool = last.compose(chain.aligned_tool());
        for (p, f) in self.points.iter_mut().zip(&self.frames) {
            *p = f.pos;
        }
        let n = self.frames.len();
        self.points[n] = self.tool.pos;
        &self.tool
    }

    /// Forward kinematics and the geometric Jacobian at q. Allocation-free.
    pub fn jacobian(&mut self, chain: &Chain, q: &[f64]) -> &Frame {
        self.forward(chain, q);
        jacobian_from_frames(chain, &self.frames, &self.tool, &mut self.jac);
        &self.tool
    }

    /// The link segments (start, end) of the last update.
    pub fn segments(&self) -> impl Iterator<Item = (&Vector3<f64>, &Vector3<f64>)> {
        self.points.iter().zip(self.points.iter().skip(1))
    }
}
