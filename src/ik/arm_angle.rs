//! The arm angle of a seven-revolute arm with a spherical shoulder and a spherical wrist
//! (S-R-S, as the KUKA LBR iiwa): the redundancy parameter its users know, and every
//! posture at a given arm angle in closed form.
//!
//! Joints 1-3 turn about axes through one point S (the shoulder), joints 5-7 about axes
//! through one point W (the wrist), and joint 4 (the elbow) about an axis through
//! neither. S is fixed in the base; the elbow point E is the foot of the perpendicular
//! from S onto joint 4's axis. The arm angle psi is the angle of E about the line from S
//! to W, measured from the half-plane that holds that line and the first joint's axis
//! (psi = 0: the elbow on the side the first joint's axis points to), positive by the
//! right-hand rule about S -> W. It is undefined where W lies on the first joint's axis
//! or E on the line S-W (the arm stretched or folded).
//!
//! At a pose, W is fixed by the tool; |SW| fixes the elbow angle (two values at most);
//! psi then places E, which fixes the rotation of the upper arm about S, and the
//! shoulder's three angles follow (two sets at most), then the wrist's (two sets at
//! most): at most eight postures.
//!
//! Frames: base frame, axes at q = 0 (the product of exponentials); angles in (-pi, pi].

use nalgebra::{Matrix3, Vector3};

use super::closed_form::{axes, distance_to_line, meet};
use super::subproblems::{Degenerate, rot, sp1, sp3, sp4};
use crate::model::joint_space::wrap_angle;
use crate::model::{Frame, Robot};

/// The arm angle of one S-R-S arm.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmAngle {
    h: [Vector3<f64>; 7],
    o: [Vector3<f64>; 7],
    m: Frame,
    /// The shoulder, the wrist at q = 0 and the elbow point at q = 0.
    s: Vector3<f64>,
    w: Vector3<f64>,
    e: Vector3<f64>,
    /// Lengths below this are zero (m).
    tol: f64,
}

impl ArmAngle {
    /// The arm angle of `robot`, when it has seven revolute joints with a spherical
    /// shoulder and wrist (axes concurrent to 1e-9 of the arm's size) and an elbow
    /// off both; None otherwise.
    pub fn detect(robot: &Robot) -> Option<ArmAngle> {
        let (h, o, m) = axes(robot)?;
        if h.len() != 7 {
            return None;
        }
        let tol = 1e-9 * robot.characteristic_length.max(1e-3);
        let centre = |i: usize| -> Option<Vector3<f64>> {
            let (c, d) = meet(&o[i], &h[i], &o[i + 1], &h[i + 1])?;
            (d <= tol && distance_to_line(&c, &o[i + 2], &h[i + 2]) <= tol).then_some(c)
        };
        let s = centre(0)?;
        let w = centre(4)?;
        let foot = |p: &Vector3<f64>| o[3] + h[3] * h[3].dot(&(p - o[3]));
        let e = foot(&s);
        let off = |p: &Vector3<f64>| distance_to_line(p, &o[3], &h[3]) > 1e3 * tol;
        (off(&s) && off(&w)).then(|| ArmAngle {
            h: std::array::from_fn(|i| h[i]),
            o: std::array::from_fn(|i| o[i]),
            m,
            s,
            w,
            e,
            tol,
        })
    }

    /// The shoulder's rotation (joints 1-3) at `q`.
    fn shoulder(&self, q: &[f64]) -> Matrix3<f64> {
        rot(&self.h[0], q[0]) * rot(&self.h[1], q[1]) * rot(&self.h[2], q[2])
    }

    /// The wrist centre at elbow angle `q4` before the shoulder turns, from S.
    fn wrist_from_shoulder(&self, q4: f64) -> Vector3<f64> {
        self.o[3] + rot(&self.h[3], q4) * (self.w - self.o[3]) - self.s
    }

    /// The arm angle at `q` (rad, in (-pi, pi]); None where it is undefined.
    pub fn angle(&self, q: &[f64]) -> Option<f64> {
        let r = self.shoulder(q);
        self.angle_of(
            &(r * (self.e - self.s)),
            &(r * self.wrist_from_shoulder(q[3])),
        )
    }

    /// The reference direction: the first joint's axis, normal to the unit `u` (S -> W).
    fn reference(&self, u: &Vector3<f64>) -> Option<Vector3<f64>> {
        let v = self.h[0] - u * u.dot(&self.h[0]);
        (v.norm() > 1e-9).then(|| v.normalize())
    }

    /// The arm angle of elbow point S + `se` and wrist S + `sw`.
    fn angle_of(&self, se: &Vector3<f64>, sw: &Vector3<f64>) -> Option<f64> {
        let n = sw.norm();
        if n <= self.tol {
            return None;
        }
        let u = sw / n;
        let v = self.reference(&u)?;
        let pe = se - u * u.dot(se);
        if pe.norm() <= self.tol {
            return None;
        }
        Some(u.dot(&v.cross(&pe)).atan2(v.dot(&pe)))
    }

    /// Every posture at arm angle `psi` (rad) reaching the tool pose (`rot_goal`,
    /// `pos_goal`) in the base frame, joints in (-pi, pi], unchecked against the
    /// limits. Err where the arm angle is undefined at that pose or a joint is left free
    /// (a shoulder or wrist singularity).
    pub fn solve(
        &self,
        psi: f64,
        rot_goal: &Matrix3<f64>,
        pos_goal: &Vector3<f64>,
        out: &mut Vec<[f64; 7]>,
    ) -> Result<(), Degenerate> {
        out.clear();
        let (h, s) = (&self.h, &self.s);
        let tool_rot = rot_goal * self.m.rot.transpose();
        let wg = pos_goal + tool_rot * (self.w - self.m.pos);
        let d = (wg - s).norm();
        if d <= self.tol {
            return Err(Degenerate);
        }
        let u = (wg - s) / d;
        let v = self.reference(&u).ok_or(Degenerate)?;
        let (sp, cp) = psi.sin_cos();
        let b2 = v * cp + u.cross(&v) * sp;
        let world = Matrix3::from_columns(&[u, b2, u.cross(&b2)]);
        let e0 = self.e - s;
        let q4s = sp3(&h[3], &(self.w - self.o[3]), &(s - self.o[3]), d)?;
        let mut shoulder = Vec::with_capacity(2);
        let mut wrist = Vec::with_capacity(2);
        for &q4 in q4s.as_slice() {
            let a1 = self.wrist_from_shoulder(q4).normalize();
            let a2 = e0 - a1 * a1.dot(&e0);
            if a2.norm() <= self.tol {
                return Err(Degenerate);
            }
            let a2 = a2.normalize();
            let local = Matrix3::from_columns(&[a1, a2, a1.cross(&a2)]);
            let r3 = world * local.transpose();
            spherical([&h[0], &h[1], &h[2]], &r3, &mut shoulder)?;
            let rw = (r3 * rot(&h[3], q4)).transpose() * tool_rot;
            spherical([&h[4], &h[5], &h[6]], &rw, &mut wrist)?;
            for a in &shoulder {
                for b in &wrist {
                    out.push([a[0], a[1], a[2], wrap_angle(q4), b[0], b[1], b[2]]);
                }
            }
        }
        Ok(())
    }
}

impl ArmAngle {
    /// Refine `q` by Newton on the seven equations of the goal and the arm angle `psi`
    /// (the goal's unit-free residual, and psi - angle(q)), the angle's gradient by
    /// central differences: a few steps from a closed-form posture, to the rounding
    /// floor. Stops where the system is singular or a step does not lower the residual
    /// (keeping the best `q`); returns the steps taken.
    pub fn polish(
        &self,
        robot: &Robot,
        goal: &crate::task::Goal,
        psi: f64,
        q: &mut [f64],
        s: &mut crate::task::TaskScratch,
    ) -> usize {
        const STEPS: usize = 6;
        const H: f64 = 1e-6;
        let size = |s: &crate::task::TaskScratch, d: f64| {
            s.residual.iter().map(|r| r * r).sum::<f64>() + d * d
        };
        let mut trial = q.to_vec();
        let mut steps = 0;
        for _ in 0..STEPS {
            s.linearise(robot, goal, q);
            let Some(at) = self.angle(q) else {
                return steps;
            };
            let d = wrap_angle(psi - at);
            let before = size(s, d);
            if before < 1e-30 {
                return steps;
            }
            let mut a = nalgebra::SMatrix::<f64, 7, 7>::zeros();
            let mut b = nalgebra::SVector::<f64, 7>::zeros();
            for r in 0..6 {
                for c in 0..7 {
                    a[(r, c)] = s.scaled[(r, c)];
                }
                b[r] = s.residual[r];
            }
            for c in 0..7 {
                trial.copy_from_slice(q);
                trial[c] += H;
                let up = self.angle(&trial);
                trial[c] -= 2.0 * H;
                let down = self.angle(&trial);
                let (Some(up), Some(down)) = (up, down) else {
                    return steps;
                };
                a[(6, c)] = wrap_angle(up - down) / (2.0 * H);
            }
            b[6] = d;
            let Some(dq) = a.lu().solve(&b) else {
                return steps;
            };
            trial.copy_from_slice(q);
            trial.iter_mut().zip(dq.iter()).for_each(|(t, v)| *t += v);
            s.linearise(robot, goal, &trial);
            let Some(after) = self.angle(&trial).map(|at| size(s, wrap_angle(psi - at))) else {
                return steps;
            };
            if after >= before {
                return steps;
            }
            q.copy_from_slice(&trial);
            steps += 1;
        }
        steps
    }
}

/// Every (x, y, z) with `rot(h0, x) rot(h1, y) rot(h2, z) = r` (two at most). Err when a
/// joint is left free.
fn spherical(
    h: [&Vector3<f64>; 3],
    r: &Matrix3<f64>,
    out: &mut Vec<[f64; 3]>,
) -> Result<(), Degenerate> {
    out.clear();
    let y_target = r * h[2];
    for &y in sp4(h[0], h[1], h[2], h[0].dot(&y_target))?.as_slice() {
        let x = sp1(h[0], &(rot(h[1], y) * h[2]), &y_target)?;
        let rest = (rot(h[0], x) * rot(h[1], y)).transpose() * r;
        let p = normal_to(h[2]);
        let z = sp1(h[2], &p, &(rest * p))?;
        out.push([wrap_angle(x), wrap_angle(y), wrap_angle(z)]);
    }
    Ok(())
}

/// A unit vector normal to unit `v`.
fn normal_to(v: &Vector3<f64>) -> Vector3<f64> {
    let t = if v.x.abs() < 0.6 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    (t - v * v.dot(&t)).normalize()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::tool_pose;
    use crate::model::joint_space::{random_configuration, rng};

    #[test]
    fn every_posture_at_the_arm_angle_is_found_and_keeps_it() {
        let robot = crate::testing::iiwa14_like();
        let aa = ArmAngle::detect(&robot).expect("the iiwa is S-R-S");
        let mut g = rng(5);
        let mut q = vec![0.0; 7];
        let mut out = Vec::new();
        let mut counts = [0usize; 9];
        for case in 0..300 {
            random_configuration(&robot, &mut g, &mut q);
            let t = tool_pose(&robot.chain, &q);
            let psi = aa.angle(&q).unwrap();
            aa.solve(psi, &t.rot, &t.pos, &mut out).unwrap();
            counts[out.len()] += 1;
            let nearest = out
                .iter()
                .map(|s| {
                    s.iter()
                        .zip(&q)
                        .map(|(a, b)| wrap_angle(a - b).abs())
                        .fold(0.0, f64::max)
                })
                .fold(f64::INFINITY, f64::min);
            assert!(nearest < 1e-9, "case {case}: {q:?} not among {out:?}");
            for sol in &out {
                let ts = tool_pose(&robot.chain, sol);
                assert!(
                    (ts.pos - t.pos).norm() < 1e-9,
                    "case {case}: {}",
                    (ts.pos - t.pos).norm()
                );
                assert!(
                    (ts.rot - t.rot).norm() < 1e-9,
                    "case {case}: {}",
                    (ts.rot - t.rot).norm()
                );
                let a = aa.angle(sol).unwrap();
                assert!(
                    wrap_angle(a - psi).abs() < 1e-9,
                    "case {case}: {a} vs {psi}"
                );
            }
        }
        // Away from singular poses there are eight postures at every arm angle.
        assert_eq!(counts[8], 300, "{counts:?}");
    }

    #[test]
    fn arms_without_a_spherical_shoulder_and_wrist_have_none() {
        assert!(ArmAngle::detect(&crate::testing::panda_like()).is_none());
        assert!(ArmAngle::detect(&crate::testing::ur5_like()).is_none());
    }
}
