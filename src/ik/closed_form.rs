//! Closed-form inverse kinematics of six-revolute arms whose geometry allows it,
//! detected from the chain itself:
//!
//! - **spherical wrist** (Pieper): axes 4, 5 and 6 meet in a point. The wrist centre
//!   fixes joints 1-3 through a trigonometric polynomial of degree at most 4 in q3
//!   (every real root found from a companion matrix), then joints 4-6 follow from the
//!   orientation by subproblems 4 and 1. Up to 8 postures.
//! - **spherical shoulder**: axes 1, 2 and 3 meet in a point; solved as the reversed
//!   chain's spherical wrist.
//! - **three parallel axes** (UR-type): axes 2, 3 and 4 parallel (or 3, 4 and 5, by
//!   reversal). The components along the common axis give two equations separable in
//!   q1 and q5 ([`separable_pair`]), then q6, q2 + q3 + q4, and a planar two-link
//!   problem. Up to 8 postures.
//! - **general** (any other six-revolute chain): the algebraic elimination of
//!   [`super::general`]. Up to 16 postures.
//!
//! Frames: everything in the base frame at q = 0, as a product of exponentials: joint i
//! turns about the line through `o[i]` along unit `h[i]`, and the tool pose is
//! `T(q) = e^{xi_1 q_1} ... e^{xi_6 q_6} M`. Angles are returned in (-pi, pi], before
//! any joint-limit filtering (the caller maps them into the limits).

use nalgebra::{Matrix3, Vector3};

use super::general::General;
use super::subproblems::{self, Degenerate, TrigPoly, rot, separable_pair, sp1, sp3, sp4};
use crate::kinematics::{aligned_frames, tool_pose};
use crate::model::joint_space::wrap_angle;
use crate::model::{Frame, JointKind, Robot};

/// Which decomposition applies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Family {
    /// Axes 4, 5, 6 concurrent.
    SphericalWrist,
    /// Axes 1, 2, 3 concurrent.
    SphericalShoulder,
    /// Axes 2, 3, 4 parallel.
    ThreeParallel,
    /// Axes 3, 4, 5 parallel.
    ThreeParallelReversed,
    /// No special geometry: the algebraic elimination of [`super::general`] (up to 16
    /// postures).
    General,
}

impl Family {
    pub fn name(self) -> &'static str {
        match self {
            Family::SphericalWrist => "closed form (spherical wrist)",
            Family::SphericalShoulder => "closed form (spherical shoulder)",
            Family::ThreeParallel => "closed form (axes 2-4 parallel)",
            Family::ThreeParallelReversed => "closed form (axes 3-5 parallel)",
            Family::General => "algebraic elimination (general 6R)",
        }
    }

    /// Whether the family is a geometric special case (not the general elimination).
    pub fn is_special(self) -> bool {
        self != Family::General
    }
}

/// A six-revolute chain as a product of exponentials (base frame, q = 0).
#[derive(Debug, Clone, PartialEq)]
struct Poe {
    h: [Vector3<f64>; 6],
    o: [Vector3<f64>; 6],
    /// Tool pose at q = 0.
    m: Frame,
}

/// Axis directions, points on the axes, and the tool pose at q = 0.
pub(super) type Axes = (Vec<Vector3<f64>>, Vec<Vector3<f64>>, Frame);

/// Every joint axis (unit direction, a point on it) and the tool pose of an all-revolute
/// chain at q = 0, base frame; None with a prismatic joint.
pub(super) fn axes(robot: &Robot) -> Option<Axes> {
    let chain = &robot.chain;
    if chain.joints().iter().any(|j| j.kind != JointKind::Revolute) {
        return None;
    }
    let zero = vec![0.0; chain.dof()];
    let mut frames = vec![Frame::IDENTITY; chain.dof()];
    aligned_frames(chain, &zero, &mut frames);
    Some((
        frames
            .iter()
            .map(|f| f.rot.column(2).into_owned())
            .collect(),
        frames.iter().map(|f| f.pos).collect(),
        tool_pose(chain, &zero),
    ))
}

impl Poe {
    fn of(robot: &Robot) -> Option<Poe> {
        let (h, o, m) = axes(robot)?;
        (h.len() == 6).then(|| Poe {
            h: std::array::from_fn(|i| h[i]),
            o: std::array::from_fn(|i| o[i]),
            m,
        })
    }

    /// The reversed chain: T^-1 = e^{xi'_1 q'_1} ... e^{xi'_6 q'_6} M^-1 with joint k of
    /// the reversed chain being joint 7 - k, q' = -q and the axes carried by M^-1.
    fn reversed(&self) -> Poe {
        let rt = self.m.rot.transpose();
        let h = std::array::from_fn(|k| rt * self.h[5 - k]);
        let o = std::array::from_fn(|k| rt * (self.o[5 - k] - self.m.pos));
        Poe {
            h,
            o,
            m: Frame {
                rot: rt,
                pos: -(rt * self.m.pos),
            },
        }
    }

    #[cfg(test)]
    fn position(&self, q: &[f64; 6]) -> Vector3<f64> {
        let mut r = Matrix3::identity();
        let mut p = self.o[0];
        for (i, qi) in q.iter().enumerate() {
            r *= rot(&self.h[i], *qi);
            let next = if i < 5 { self.o[i + 1] } else { self.m.pos };
            p += r * (next - self.o[i]);
        }
        p
    }
}

/// The closest points of two lines (o_a + s h_a, o_b + t h_b) and their distance; None
/// for parallel lines.
pub(super) fn meet(
    oa: &Vector3<f64>,
    ha: &Vector3<f64>,
    ob: &Vector3<f64>,
    hb: &Vector3<f64>,
) -> Option<(Vector3<f64>, f64)> {
    let n = ha.cross(hb);
    let nn = n.norm_squared();
    if nn < 1e-12 {
        return None;
    }
    let d = ob - oa;
    let s = d.cross(hb).dot(&n) / nn;
    let t = d.cross(ha).dot(&n) / nn;
    let pa = oa + ha * s;
    let pb = ob + hb * t;
    Some((0.5 * (pa + pb), (pa - pb).norm()))
}

pub(super) fn distance_to_line(p: &Vector3<f64>, o: &Vector3<f64>, h: &Vector3<f64>) -> f64 {
    let d = p - o;
    (d - h * h.dot(&d)).norm()
}

/// A closed-form solver for one robot.
#[derive(Debug, Clone, PartialEq)]
pub struct ClosedForm {
    pub family: Family,
    /// The chain the family's solver works on (the reversed one for the reversed
    /// families).
    poe: Poe,
    /// The centre of the spherical wrist (spherical families).
    centre: Vector3<f64>,
    /// The elimination (general family).
    general: Option<General>,
}

impl ClosedForm {
    /// The solver for a six-revolute `robot`: a geometric closed form when three
    /// consecutive axes are concurrent or parallel (to 1e-9 of the arm's size), else the
    /// general elimination. None for other arms.
    pub fn detect(robot: &Robot) -> Option<ClosedForm> {
        Self::from_poe(Poe::of(robot)?, robot.characteristic_length)
    }

    /// The general elimination for a six-revolute `robot`, even where a geometric
    /// closed form applies (to compare the two); None for other arms.
    pub fn general(robot: &Robot) -> Option<ClosedForm> {
        let poe = Poe::of(robot)?;
        Some(ClosedForm {
            family: Family::General,
            general: Some(General::new(
                &poe.h,
                &poe.o,
                &poe.m,
                robot.characteristic_length,
            )),
            poe,
            centre: Vector3::zeros(),
        })
    }

    fn from_poe(poe: Poe, length: f64) -> Option<ClosedForm> {
        Self::special(poe.clone(), length).or_else(|| {
            Some(ClosedForm {
                family: Family::General,
                general: Some(General::new(&poe.h, &poe.o, &poe.m, length)),
                poe,
                centre: Vector3::zeros(),
            })
        })
    }

    /// The geometric closed form, if the chain has one.
    fn special(poe: Poe, length: f64) -> Option<ClosedForm> {
        let tol = 1e-9 * length.max(1e-3);
        let concurrent = |p: &Poe, i: usize| -> Option<Vector3<f64>> {
            let (c, d) = meet(&p.o[i], &p.h[i], &p.o[i + 1], &p.h[i + 1])?;
            (d <= tol && distance_to_line(&c, &p.o[i + 2], &p.h[i + 2]) <= tol).then_some(c)
        };
        let parallel =
            |p: &Poe, i: usize| (i..i + 2).all(|k| p.h[k].cross(&p.h[k + 1]).norm() <= 1e-9);
        let rev = poe.reversed();
        if let Some(c) = concurrent(&poe, 3) {
            return Some(ClosedForm {
                family: Family::SphericalWrist,
                poe,
                centre: c,
                general: None,
            });
        }
        if let Some(c) = concurrent(&rev, 3) {
            return Some(ClosedForm {
                family: Family::SphericalShoulder,
                poe: rev,
                centre: c,
                general: None,
            });
        }
        if parallel(&poe, 1) {
            return Some(ClosedForm {
                family: Family::ThreeParallel,
                poe,
                centre: Vector3::zeros(),
                general: None,
            });
        }
        if parallel(&rev, 1) {
            return Some(ClosedForm {
                family: Family::ThreeParallelReversed,
                poe: rev,
                centre: Vector3::zeros(),
                general: None,
            });
        }
        None
    }

    fn reversed(&self) -> bool {
        matches!(
            self.family,
            Family::SphericalShoulder | Family::ThreeParallelReversed
        )
    }

    /// Every solution for the tool pose (`rot`, `pos`) in the base frame, each joint in
    /// (-pi, pi], unpolished (the caller refines them by Newton and checks limits). Err
    /// when the pose is singular in a way that leaves a joint free.
    pub fn solve(
        &self,
        rot_goal: &Matrix3<f64>,
        pos_goal: &Vector3<f64>,
        out: &mut Vec<[f64; 6]>,
    ) -> Result<(), Degenerate> {
        out.clear();
        let (r, p) = if self.reversed() {
            let rt = rot_goal.transpose();
            (rt, -(rt * pos_goal))
        } else {
            (*rot_goal, *pos_goal)
        };
        match self.family {
            Family::SphericalWrist | Family::SphericalShoulder => self.spherical(&r, &p, out)?,
            Family::ThreeParallel | Family::ThreeParallelReversed => {
                self.three_parallel(&r, &p, out)?
            }
            Family::General => {
                let general = self.general.as_ref().expect("the general family has one");
                general.solve(&r, &p, out)?;
            }
        }
        if self.reversed() {
            for q in out.iter_mut() {
                q.reverse();
                q.iter_mut().for_each(|v| *v = wrap_angle(-*v));
            }
        }
        Ok(())
    }

    /// Pieper: the wrist centre from joints 1-3, then the wrist's orientation.
    fn spherical(
        &self,
        r: &Matrix3<f64>,
        p: &Vector3<f64>,
        out: &mut Vec<[f64; 6]>,
    ) -> Result<(), Degenerate> {
        let Poe { h, o, m } = &self.poe;
        let w0 = r * m.rot.transpose();
        // The centre does not move with joints 4-6.
        let pw = w0 * (self.centre - m.pos) + p;
        let d = pw - o[0];
        let p12 = o[1] - o[0];
        let p23 = o[2] - o[1];
        let p3w = self.centre - o[2];
        let scale = p12.norm() + p23.norm() + p3w.norm() + d.norm();
        let dd = d.norm_squared();
        let hd = h[0].dot(&d);
        // In the plane normal to h2 (basis x, y = h2 x x): with W the part of
        // u = p23 + rot3 p3w normal to h2 and Z = rot2 W, |v| = |d| and h1.v = h1.d
        // (v = p12 + rot2 u) read 2 P.Z = kA(q3) and H.Z = kB(q3), where P and H are the
        // parts of p12 and h1 normal to h2. Both k are of degree 1 in q3.
        let ex = any_normal(&h[1]);
        let ex = (ex - h[1] * h[1].dot(&ex)).normalize();
        let ey = h[1].cross(&ex);
        let plane = |v: &Vector3<f64>| [v.dot(&ex), v.dot(&ey)];
        let pp = plane(&p12);
        let hh = plane(&h[0]);
        let (h2p12, h1h2) = (h[1].dot(&p12), h[0].dot(&h[1]));
        let at = |q3: f64| {
            let u = p23 + rot(&h[2], q3) * p3w;
            let hu = h[1].dot(&u);
            let ka = dd - p12.norm_squared() - u.norm_squared() - 2.0 * h2p12 * hu;
            let kb = hd - h[0].dot(&p12) - h1h2 * hu;
            (u, 0.5 * ka, kb)
        };
        let cross = pp[0] * hh[1] - pp[1] * hh[0];
        let np = pp[0].hypot(pp[1]);
        let nh = hh[0].hypot(hh[1]);
        let mut q3s: Vec<f64> = Vec::with_capacity(4);
        let mut q23: Vec<(f64, f64)> = Vec::with_capacity(8);
        if cross.abs() > 1e-9 * (np * nh).max(1e-300) && cross.abs() > 1e-12 * scale {
            // Z = K^-1 (kA/2, kB); |Z|^2 = |W|^2 is of degree 2 in q3.
            let z_of = |ka: f64, kb: f64| {
                [
                    (hh[1] * ka - pp[1] * kb) / cross,
                    (-hh[0] * ka + pp[0] * kb) / cross,
                ]
            };
            let g = |q3: f64| {
                let (u, ka, kb) = at(q3);
                let z = z_of(ka, kb);
                let w = plane(&u);
                z[0] * z[0] + z[1] * z[1] - w[0] * w[0] - w[1] * w[1]
            };
            const N: usize = 8;
            let samples: [f64; N] =
                std::array::from_fn(|i| g(2.0 * std::f64::consts::PI * i as f64 / N as f64));
            TrigPoly::from_samples(&samples, 2).roots(&mut q3s)?;
            for &q3 in &q3s {
                let (u, ka, kb) = at(q3);
                let z = z_of(ka, kb);
                let z3 = ex * z[0] + ey * z[1];
                let w3 = u - h[1] * h[1].dot(&u);
                q23.push((sp1(&h[1], &w3, &z3)?, q3));
            }
        } else {
            // P and H parallel (axes 1 and 2 meet, or are parallel): a combination of the
            // two equations is free of q2 and fixes q3; then H.Z = kB (or 2 P.Z = kA) is a
            // line that meets the circle |Z| = |W| twice.
            let (big, lam, use_h) = if nh >= np {
                (
                    hh,
                    if nh > 0.0 {
                        (pp[0] * hh[0] + pp[1] * hh[1]) / (nh * nh)
                    } else {
                        0.0
                    },
                    true,
                )
            } else {
                (pp, (pp[0] * hh[0] + pp[1] * hh[1]) / (np * np), false)
            };
            if big[0].hypot(big[1]) <= 1e-12 {
                return Err(Degenerate);
            }
            // ka - lam kb = 0 (use_h) or kb - lam ka = 0: degree 1 in q3, sampled at 3 points.
            let e = |q3: f64| {
                let (_, ka, kb) = at(q3);
                if use_h { ka - lam * kb } else { kb - lam * ka }
            };
            let samples: [f64; 3] =
                std::array::from_fn(|i| e(2.0 * std::f64::consts::PI * i as f64 / 3.0));
            TrigPoly::from_samples(&samples, 1).roots(&mut q3s)?;
            for &q3 in &q3s {
                let (u, ka, kb) = at(q3);
                let k = if use_h { kb } else { ka };
                let dir = ex * big[0] + ey * big[1];
                let w3 = u - h[1] * h[1].dot(&u);
                for &q2 in sp4(&dir, &h[1], &w3, k)?.as_slice() {
                    q23.push((q2, q3));
                }
            }
        }
        for &(q2, q3) in &q23 {
            let r2 = rot(&h[1], q2);
            let r3 = rot(&h[2], q3);
            let v = p12 + r2 * (p23 + r3 * p3w);
            let q1 = sp1(&h[0], &v, &d)?;
            let r123 = rot(&h[0], q1) * r2 * r3;
            let w = r123.transpose() * w0;
            // rot4 rot5 h6 = W h6, then rot6 from any vector normal to h6.
            let wh6 = w * h[5];
            for &q5 in sp4(&h[3], &h[4], &h[5], h[3].dot(&wh6))?.as_slice() {
                let r5h6 = rot(&h[4], q5) * h[5];
                let q4 = sp1(&h[3], &r5h6, &wh6)?;
                let x = h[5].cross(&any_normal(&h[5])).normalize();
                let r45 = rot(&h[3], q4) * rot(&h[4], q5);
                let q6 = sp1(&h[5], &x, &(r45.transpose() * w * x))?;
                out.push([q1, q2, q3, q4, q5, q6]);
            }
        }
        Ok(())
    }

    /// UR-type: axes 2, 3 and 4 parallel to h.
    fn three_parallel(
        &self,
        r: &Matrix3<f64>,
        p: &Vector3<f64>,
        out: &mut Vec<[f64; 6]>,
    ) -> Result<(), Degenerate> {
        let Poe { h, o, m } = &self.poe;
        let n = h[1];
        let w0 = r * m.rot.transpose();
        let e = p - o[0] - w0 * (m.pos - o[5]);
        // n.rot1^T e = n.(o5 - o1) + n.rot5 (o6 - o5);  n.rot1^T W0 h6 = n.rot5 h6.
        let l1 = subproblems::dot_rot(&e, &h[0], &n);
        let wh6 = w0 * h[5];
        let l2 = subproblems::dot_rot(&wh6, &h[0], &n);
        let mut r1 = subproblems::dot_rot(&n, &h[4], &(o[5] - o[4]));
        r1[2] += n.dot(&(o[4] - o[0]));
        let r2 = subproblems::dot_rot(&n, &h[4], &h[5]);
        let mut pairs = Vec::with_capacity(4);
        separable_pair([l1, l2], [r1, r2], &mut pairs)?;
        let p23 = o[2] - o[1];
        let p34 = o[3] - o[2];
        for (q1, q5) in pairs {
            let rot1 = rot(&h[0], q1);
            let rot5 = rot(&h[4], q5);
            // rot6^T (rot5^T n) = W0^T rot1 n.
            let q6 = -sp1(&h[5], &(rot5.transpose() * n), &(w0.transpose() * rot1 * n))?;
            let rot6 = rot(&h[5], q6);
            let rtheta = rot1.transpose() * w0 * rot6.transpose() * rot5.transpose();
            let x = n.cross(&any_normal(&n)).normalize();
            let theta = sp1(&n, &x, &(rtheta * x))?;
            let tail = (o[4] - o[3]) + rot5 * ((o[5] - o[4]) + rot6 * (m.pos - o[5]));
            let g = rot1.transpose() * (p - o[0]) - (o[1] - o[0]) - rot(&n, theta) * tail;
            // |p23 + rot3 p34| = |g| projected normal to n.
            let gp = g - n * n.dot(&g);
            let p23p = p23 - n * n.dot(&p23);
            let p34p = p34 - n * n.dot(&p34);
            let q3s = sp3(&n, &p34p, &(-p23p), gp.norm())?;
            for &q3 in q3s.as_slice() {
                let q2 = sp1(&n, &(p23p + rot(&n, q3) * p34p), &gp)?;
                let q4 = wrap_angle(theta - q2 - q3);
                out.push([q1, q2, q3, q4, q5, q6]);
            }
        }
        Ok(())
    }
}

/// A seven-revolute chain with one joint held at a value: the other six in closed form
/// (for the complete self-motion search of a redundant arm, r = 1).
#[derive(Debug, Clone, PartialEq)]
pub struct HeldJoint {
    /// The held joint (0-based).
    pub joint: usize,
    pub family: Family,
    h: Vec<Vector3<f64>>,
    o: Vec<Vector3<f64>>,
    m: Frame,
    length: f64,
}

impl HeldJoint {
    /// The first joint, from the last one back, whose holding leaves a six-joint chain
    /// with a geometric closed form at every held value (checked at two values).
    pub fn detect(robot: &Robot) -> Option<HeldJoint> {
        let (h, o, m) = axes(robot)?;
        if h.len() != 7 {
            return None;
        }
        // Geometric closed forms only: on general chains the sweep's linking is not
        // reliable yet (a component can stay within a hair of one held value while the
        // other joints move far), so those keep the tracer.
        (0..7).rev().find_map(|joint| {
            // The family is fixed from the first held value.
            let held = HeldJoint {
                joint,
                family: Family::General,
                h: h.clone(),
                o: o.clone(),
                m,
                length: robot.characteristic_length,
            };
            let a = held.at(0.0)?;
            let b = held.at(1.0)?;
            (a.family == b.family && a.family.is_special()).then_some(HeldJoint {
                family: a.family,
                ..held
            })
        })
    }

    /// The closed form of the six other joints with the held one at `v`.
    fn at(&self, v: f64) -> Option<ClosedForm> {
        let j = self.joint;
        let r = rot(&self.h[j], v);
        let carry = |i: usize, x: &Vector3<f64>| {
            if i > j {
                self.o[j] + r * (x - self.o[j])
            } else {
                *x
            }
        };
        let idx: Vec<usize> = (0..7).filter(|&i| i != j).collect();
        let poe = Poe {
            h: std::array::from_fn(|k| {
                let i = idx[k];
                if i > j { r * self.h[i] } else { self.h[i] }
            }),
            o: std::array::from_fn(|k| carry(idx[k], &self.o[idx[k]])),
            m: Frame {
                rot: r * self.m.rot,
                pos: self.o[j] + r * (self.m.pos - self.o[j]),
            },
        };
        ClosedForm::from_poe(poe, self.length)
    }

    /// Every solution with the held joint at `v`, as full seven-joint configurations
    /// (joints in (-pi, pi], the held one `v`), unpolished.
    pub fn solve(
        &self,
        v: f64,
        rot_goal: &Matrix3<f64>,
        pos_goal: &Vector3<f64>,
        out: &mut Vec<[f64; 7]>,
    ) -> Result<(), Degenerate> {
        out.clear();
        let cf = self
            .at(v)
            .filter(|c| c.family == self.family)
            .ok_or(Degenerate)?;
        let mut six = Vec::with_capacity(8);
        cf.solve(rot_goal, pos_goal, &mut six)?;
        for s in six {
            let mut q = [0.0; 7];
            let mut k = 0;
            for (i, qi) in q.iter_mut().enumerate() {
                if i == self.joint {
                    *qi = v;
                } else {
                    *qi = s[k];
                    k += 1;
                }
            }
            out.push(q);
        }
        Ok(())
    }
}

/// A unit vector not parallel to `v`.
fn any_normal(v: &Vector3<f64>) -> Vector3<f64> {
    if v.x.abs() < 0.6 {
        Vector3::x()
    } else {
        Vector3::y()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::joint_space::{random_configuration, rng, wrap_angle};

    #[test]
    fn the_product_of_exponentials_matches_forward_kinematics() {
        let ur5 = crate::testing::ur5_like();
        let poe = Poe::of(&ur5).unwrap();
        let rev = poe.reversed();
        let mut g = rng(1);
        let mut q = [0.0; 6];
        for _ in 0..20 {
            random_configuration(&ur5, &mut g, &mut q);
            let t = tool_pose(&ur5.chain, &q);
            assert!((poe.position(&q) - t.pos).norm() < 1e-12);
            // The reversed chain at -q reversed reaches T^-1.
            let mut qr = q;
            qr.reverse();
            qr.iter_mut().for_each(|v| *v = -*v);
            let inv = -(t.rot.transpose() * t.pos);
            assert!((rev.position(&qr) - inv).norm() < 1e-12);
        }
    }

    #[test]
    fn closed_forms_contain_the_configuration_that_made_the_pose() {
        for (rb, family) in [
            (crate::testing::ur5_like(), Family::ThreeParallel),
            (crate::testing::puma_560(), Family::SphericalWrist),
            (crate::testing::shoulder_6r(), Family::SphericalShoulder),
        ] {
            let path = rb.name.clone();
            let cf = ClosedForm::detect(&rb).unwrap_or_else(|| panic!("{path}: no closed form"));
            assert_eq!(cf.family, family, "{path}");
            let mut g = rng(2);
            let mut q = [0.0; 6];
            let mut out = Vec::new();
            for case in 0..500 {
                random_configuration(&rb, &mut g, &mut q);
                let t = tool_pose(&rb.chain, &q);
                cf.solve(&t.rot, &t.pos, &mut out).unwrap();
                assert!(out.len() <= 8, "{out:?}");
                let best = out
                    .iter()
                    .map(|s| {
                        s.iter()
                            .zip(&q)
                            .map(|(a, b)| wrap_angle(a - b).abs())
                            .fold(0.0, f64::max)
                    })
                    .fold(f64::INFINITY, f64::min);
                assert!(best < 1e-6, "{path} case {case}: {q:?} not among {out:?}");
                for s in &out {
                    let ts = tool_pose(&rb.chain, s);
                    assert!((ts.pos - t.pos).norm() < 1e-6, "{path} case {case}: {s:?}");
                    assert!((ts.rot - t.rot).norm() < 1e-6);
                }
            }
        }
    }
}
