//! The task: which tool coordinates are prescribed, their target, the unit-free residual
//! and the scaled task Jacobian.
//!
//! A [`Goal`] prescribes rows of the 6 x n geometric Jacobian (linear x y z = 0 1 2,
//! angular x y z = 3 4 5; the table is [`Task::rows`]), a target position (base frame,
//! m) and a target orientation (base frame). The residual of a linear row is the
//! position error divided by the characteristic length L; that of an angular row is the
//! rotation vector of R_goal R_tool^T (rad). Both are unit-free, and the task Jacobian's
//! linear rows are divided by L to match (SPEC "Conventions").

use nalgebra::{DMatrix, Matrix3, Matrix6xX, Rotation3, Vector3};

use crate::kinematics::tool_pose;
use crate::model::{Frame, Robot, Space, Task};

/// Which tool coordinates to reach, and where.
#[derive(Debug, Clone, PartialEq)]
pub struct Goal {
    /// Prescribed rows of the geometric Jacobian (a subset of 0..6, increasing).
    pub rows: &'static [usize],
    /// Target tool position, base frame, m.
    pub position: Vector3<f64>,
    /// Target tool orientation, base frame (used by the angular rows).
    pub rotation: Matrix3<f64>,
}

/// The size of a tool pose's error against a goal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Residual {
    /// Squared norm of the unit-free residual.
    pub norm2: f64,
    /// |position error| over the prescribed linear rows, m.
    pub position: f64,
    /// |rotation vector| over the prescribed angular rows, rad (0 without them).
    pub orientation: f64,
}

impl Goal {
    /// The robot's own task at tool position `position`, with the task's fixed
    /// orientation (planar angle, or spatial orientation). For a full-pose task the
    /// orientation must be given: pass it in `rotation`, else the home tool orientation
    /// is used.
    pub fn for_task(robot: &Robot, position: Vector3<f64>, rotation: Option<Matrix3<f64>>) -> Goal {
        Goal {
            rows: robot.task.rows(robot.space),
            position,
            rotation: rotation.unwrap_or_else(|| task_rotation(robot)),
        }
    }

    /// Position only (planar: x, y; spatial: x, y, z).
    pub fn position(space: Space, position: Vector3<f64>) -> Goal {
        Goal {
            rows: Task::Position.rows(space),
            position,
            rotation: Matrix3::identity(),
        }
    }

    /// Position and orientation (planar: x, y and the angle about z).
    pub fn pose(space: Space, position: Vector3<f64>, rotation: Matrix3<f64>) -> Goal {
        Goal {
            rows: Task::Pose.rows(space),
            position,
            rotation,
        }
    }

    /// Task dimension m.
    pub fn dim(&self) -> usize {
        self.rows.len()
    }

    pub fn has_angular(&self) -> bool {
        self.rows.iter().any(|&r| r >= 3)
    }

    /// The scale of Jacobian row `row` in the unit-free task: 1/L for linear rows.
    #[inline(always)]
    pub fn row_scale(row: usize, inv_l: f64) -> f64 {
        if row < 3 { inv_l } else { 1.0 }
    }

    /// The unit-free residual of `tool` into the first `dim()` entries of `e`.
    pub fn residual(&self, tool: &Frame, inv_l: f64, e: &mut [f64]) -> Residual {
        let dp = self.position - tool.pos;
        let dw = if self.has_angular() {
            rotation_log(&(self.rotation * tool.rot.transpose()))
        } else {
            Vector3::zeros()
        };
        let (mut pos2, mut rot2, mut norm2) = (0.0, 0.0, 0.0);
        for (i, &r) in self.rows.iter().enumerate() {
            let v = if r < 3 {
                pos2 += dp[r] * dp[r];
                dp[r] * inv_l
            } else {
                rot2 += dw[r - 3] * dw[r - 3];
                dw[r - 3]
            };
            e[i] = v;
            norm2 += v * v;
        }
        Residual {
            norm2,
            position: pos2.sqrt(),
            orientation: rot2.sqrt(),
        }
    }

    /// The task Jacobian (m x n) from the geometric one, each row multiplied by its
    /// [`Goal::row_scale`] (pass `inv_l = 1` for the unscaled task Jacobian).
    pub fn task_jacobian(&self, jac: &Matrix6xX<f64>, inv_l: f64, out: &mut DMatrix<f64>) {
        debug_assert_eq!(out.shape(), (self.dim(), jac.ncols()));
        for c in 0..jac.ncols() {
            for (i, &r) in self.rows.iter().enumerate() {
                out[(i, c)] = jac[(r, c)] * Self::row_scale(r, inv_l);
            }
        }
    }
}

/// The orientation a task holds fixed (planar angle, spatial orientation); for position
/// and full-pose tasks, the tool orientation at home.
pub fn task_rotation(robot: &Robot) -> Matrix3<f64> {
    match robot.task {
        Task::PositionAngle { angle } => {
            *Rotation3::from_axis_angle(&Vector3::z_axis(), angle).matrix()
        }
        Task::PositionOrientation { orientation } => *orientation.to_rotation_matrix().matrix(),
        Task::Position | Task::Pose => tool_pose(&robot.chain, &robot.home).rot,
    }
}

/// The rotation vector (axis times angle, |angle| <= pi) of a rotation matrix: the log
/// map of SO(3). Accurate to rounding for small angles (unlike acos of the trace): the
/// skew part gives sin(angle) times the axis, the trace cos(angle); near pi the axis
/// comes from the symmetric part.
pub fn rotation_log(r: &Matrix3<f64>) -> Vector3<f64> {
    let v = Vector3::new(
        r[(2, 1)] - r[(1, 2)],
        r[(0, 2)] - r[(2, 0)],
        r[(1, 0)] - r[(0, 1)],
    ) * 0.5;
    let s = v.norm();
    let c = ((r.trace() - 1.0) * 0.5).clamp(-1.0, 1.0);
    let angle = s.atan2(c);
    if s < 1e-300 && c > 0.0 {
        return Vector3::zeros();
    }
    if c > -0.9 {
        return v * (angle / s);
    }
    // Near pi: the symmetric part of R is cos I + (1 - cos) a a^T; take the axis from the
    // column of a a^T with the largest diagonal, signed by the skew part.
    let b = ((r + r.transpose()) * 0.5 - Matrix3::identity() * c) / (1.0 - c);
    let k = (0..3)
        .max_by(|&i, &j| b[(i, i)].total_cmp(&b[(j, j)]))
        .unwrap_or(0);
    let mut axis: Vector3<f64> = b.column(k).into_owned() / b[(k, k)].max(1e-300).sqrt();
    axis /= axis.norm().max(1e-300);
    if axis.dot(&v) < 0.0 {
        axis = -axis;
    }
    axis * angle
}

#[cfg(test)]
mod tests {
    use super::rotation_log;
    use nalgebra::{Rotation3, Vector3};

    #[test]
    fn rotation_log_inverts_exp() {
        for (axis, angle) in [
            (Vector3::new(1.0, 2.0, -0.5), 1e-9),
            (Vector3::new(0.3, -1.0, 0.2), 0.7),
            (Vector3::new(-1.0, 0.1, 0.4), 3.0),
            (Vector3::new(0.0, 0.0, 1.0), std::f64::consts::PI - 1e-7),
        ] {
            let w = axis.normalize() * angle;
            let r = Rotation3::new(w);
            let back = rotation_log(r.matrix());
            assert!(
                (back - w).norm() < 1e-12 * angle.max(1.0) + 1e-20,
                "{w} -> {back}"
            );
        }
    }
}

/// Coordinates that do not make a point or a pose of an arm.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum CoordinatesError {
    #[error("a planar arm takes X,Y (metres), got {0} numbers")]
    PlanarPoint(usize),
    #[error("a spatial arm takes X,Y,Z (metres), got {0} numbers")]
    SpatialPoint(usize),
    #[error("a planar arm takes X,Y,ANGLE (metres, radians), got {0} numbers")]
    PlanarPose(usize),
    #[error("a spatial arm takes X,Y,Z,ROLL,PITCH,YAW (metres, radians), got {0} numbers")]
    SpatialPose(usize),
}

/// A tool position from its coordinates: x, y (planar) or x, y, z (spatial), m, base
/// frame.
pub fn point_of(space: Space, v: &[f64]) -> Result<Vector3<f64>, CoordinatesError> {
    match (space, v) {
        (Space::Planar, [x, y]) => Ok(Vector3::new(*x, *y, 0.0)),
        (Space::Spatial, [x, y, z]) => Ok(Vector3::new(*x, *y, *z)),
        (Space::Planar, _) => Err(CoordinatesError::PlanarPoint(v.len())),
        (Space::Spatial, _) => Err(CoordinatesError::SpatialPoint(v.len())),
    }
}

/// A tool pose from its coordinates: x, y and the angle about z (planar), or x, y, z and
/// URDF roll-pitch-yaw (spatial); m and rad, base frame.
pub fn pose_of(space: Space, v: &[f64]) -> Result<(Vector3<f64>, Matrix3<f64>), CoordinatesError> {
    match (space, v) {
        (Space::Planar, [x, y, a]) => Ok((
            Vector3::new(*x, *y, 0.0),
            *nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), *a).matrix(),
        )),
        (Space::Spatial, [x, y, z, r, p, w]) => Ok((
            Vector3::new(*x, *y, *z),
            *crate::model::frame::rotation_rpy([*r, *p, *w])
                .to_rotation_matrix()
                .matrix(),
        )),
        (Space::Planar, _) => Err(CoordinatesError::PlanarPose(v.len())),
        (Space::Spatial, _) => Err(CoordinatesError::SpatialPose(v.len())),
    }
}
