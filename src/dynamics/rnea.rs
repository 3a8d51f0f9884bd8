//! Recursive Newton-Euler inverse dynamics: tau(q, v, a) = H a + c(q, v) + g(q).
//!
//! Luh-Walker-Paul form in each link's aligned frame (joint axis = local z): a forward
//! pass of angular velocity, angular acceleration and origin acceleration (gravity enters
//! as a base acceleration of -g), then a backward pass of forces and moments. Units: N m
//! for revolute joints, N for prismatic ones.

use nalgebra::Vector3;

use crate::kinematics::trig::sin_cos;
use crate::model::{AlignedJoint, Chain, JointKind, Robot};

/// `Rz(q)^T u` for `sc = (sin q, cos q)`.
#[inline(always)]
fn turn_back(u: &Vector3<f64>, (s, c): (f64, f64)) -> Vector3<f64> {
    Vector3::new(c * u.x + s * u.y, c * u.y - s * u.x, u.z)
}

/// `Rz(q) u` for `sc = (sin q, cos q)`.
#[inline(always)]
fn turn(u: &Vector3<f64>, (s, c): (f64, f64)) -> Vector3<f64> {
    Vector3::new(c * u.x - s * u.y, s * u.x + c * u.y, u.z)
}

/// `R_i^T v`, with R_i = placement.rot Rz(q_i) (no turn for a prismatic joint, `sc` None)
/// link i's axes in link i-1's: a vector from link i-1's axes into link i's.
#[inline(always)]
fn into_link(joint: &AlignedJoint, sc: Option<(f64, f64)>, v: &Vector3<f64>) -> Vector3<f64> {
    let u = joint.unplace(v);
    match sc {
        Some(sc) => turn_back(&u, sc),
        None => u,
    }
}

/// `R_i u`: a vector from link i's axes into link i-1's.
#[inline(always)]
fn out_of_link(joint: &AlignedJoint, sc: Option<(f64, f64)>, u: &Vector3<f64>) -> Vector3<f64> {
    joint.place(&match sc {
        Some(sc) => turn(u, sc),
        None => *u,
    })
}

/// Per-link scratch for [`rnea`]: allocate once per chain.
#[derive(Debug, Clone)]
pub struct RneaScratch {
    turn: Vec<Option<(f64, f64)>>, // (sin q_i, cos q_i) of a revolute joint
    pos: Vec<Vector3<f64>>,        // p_i: link i's origin in link i-1's frame
    force: Vec<Vector3<f64>>,
    moment: Vec<Vector3<f64>>,
    zeros: Vec<f64>,
}

impl RneaScratch {
    pub fn new(chain: &Chain) -> Self {
        let n = chain.dof();
        Self {
            turn: vec![None; n],
            pos: vec![Vector3::zeros(); n],
            force: vec![Vector3::zeros(); n],
            moment: vec![Vector3::zeros(); n],
            zeros: vec![0.0; n],
        }
    }
}

/// Inverse dynamics into `tau` for joint positions q, velocities v, accelerations a and
/// gravity `gravity` (base frame, m/s^2). Allocation-free.
pub fn rnea(
    chain: &Chain,
    gravity: &Vector3<f64>,
    q: &[f64],
    v: &[f64],
    a: &[f64],
    s: &mut RneaScratch,
    tau: &mut [f64],
) {
    let n = chain.dof();
    assert!(
        q.len() == n && v.len() == n && a.len() == n && tau.len() == n,
        "wrong vector length"
    );
    let z = Vector3::z();
    let mut w = Vector3::zeros();
    let mut dw = Vector3::zeros();
    let mut acc = -gravity;
    for (i, joint) in chain.aligned().iter().enumerate() {
        let p = &joint.placement;
        let (sc, pos) = match joint.kind {
            JointKind::Revolute => (Some(sin_cos(q[i])), p.pos),
            JointKind::Prismatic => (None, p.pos + p.rot.column(2) * q[i]),
        };
        // Origin acceleration of link i, still in link i-1's axes.
        let acc_parent = acc + dw.cross(&pos) + w.cross(&w.cross(&pos));
        let w_in = into_link(joint, sc, &w);
        match joint.kind {
            JointKind::Revolute => {
                w = w_in + z * v[i];
                dw = into_link(joint, sc, &dw) + w_in.cross(&z) * v[i] + z * a[i];
                acc = into_link(joint, sc, &acc_parent);
            }
            JointKind::Prismatic => {
                w = w_in;
                dw = into_link(joint, sc, &dw);
                acc = into_link(joint, sc, &acc_parent) + w.cross(&z) * (2.0 * v[i]) + z * a[i];
            }
        }
        let b = &joint.body;
        let acc_com = acc + dw.cross(&b.com) + w.cross(&w.cross(&b.com));
        s.force[i] = acc_com * b.mass;
        s.moment[i] = b.inertia * dw + w.cross(&(b.inertia * w));
        s.turn[i] = sc;
        s.pos[i] = pos;
    }
    let mut f = Vector3::zeros();
    let mut m = Vector3::zeros();
    for i in (0..n).rev() {
        let body = &chain.aligned()[i].body;
        let (f_child, m_child, p_child) = if i + 1 < n {
            let (child, sc) = (&chain.aligned()[i + 1], s.turn[i + 1]);
            (
                out_of_link(child, sc, &f),
                out_of_link(child, sc, &m),
                s.pos[i + 1],
            )
        } else {
            (Vector3::zeros(), Vector3::zeros(), Vector3::zeros())
        };
        let fi = s.force[i];
        f = f_child + fi;
        m = s.moment[i] + m_child + body.com.cross(&fi) + p_child.cross(&f_child);
        tau[i] = match chain.aligned()[i].kind {
            JointKind::Revolute => m.z,
            JointKind::Prismatic => f.z,
        };
    }
}

/// Gravity torques g(q) = RNEA(q, 0, 0): what holds the arm still. Allocation-free.
pub fn gravity_torque(robot: &Robot, q: &[f64], s: &mut RneaScratch, tau: &mut [f64]) {
    let zeros = std::mem::take(&mut s.zeros);
    rnea(&robot.chain, &robot.gravity, q, &zeros, &zeros, s, tau);
    s.zeros = zeros;
}

/// Coriolis and centrifugal torques c(q, v) = RNEA(q, v, 0) without gravity.
pub fn coriolis_torque(chain: &Chain, q: &[f64], v: &[f64], s: &mut RneaScratch, tau: &mut [f64]) {
    let zeros = std::mem::take(&mut s.zeros);
    rnea(chain, &Vector3::zeros(), q, v, &zeros, s, tau);
    s.zeros = zeros;
}
