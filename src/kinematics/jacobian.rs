//! The geometric Jacobian of the tool origin and its drift acceleration Jdot * qdot.
//!
//! Rows 0-2: linear velocity of the tool origin; rows 3-5: angular velocity of the tool;
//! both in base-frame axes (SPEC convention, as in the reference data). Column i is
//! `[z_i x (p - o_i); z_i]` for a revolute joint and `[z_i; 0]` for a prismatic one, with
//! z_i the joint axis and o_i its origin in the base frame, p the tool origin.

use nalgebra::{Matrix6xX, Vector3, Vector6};

use super::forward::forward;
use crate::model::{Chain, Frame, JointKind};

/// The 6 x n geometric Jacobian at q into `jac`; returns the tool pose. `frames` is
/// scratch of length n (left holding the aligned joint frames). Allocation-free.
pub fn jacobian(chain: &Chain, q: &[f64], frames: &mut [Frame], jac: &mut Matrix6xX<f64>) -> Frame {
    let tool = forward(chain, q, frames);
    jacobian_from_frames(chain, frames, &tool, jac);
    tool
}

/// The Jacobian from frames already computed by [`forward`].
pub fn jacobian_from_frames(
    chain: &Chain,
    frames: &[Frame],
    tool: &Frame,
    jac: &mut Matrix6xX<f64>,
) {
    assert_eq!(
        jac.ncols(),
        frames.len(),
        "jac has the wrong number of columns"
    );
    let p = tool.pos;
    for (i, (joint, g)) in chain.aligned().iter().zip(frames).enumerate() {
        let z: Vector3<f64> = g.rot.column(2).into_owned();
        let mut col = jac.column_mut(i);
        match joint.kind {
            JointKind::Revolute => {
                let lin = z.cross(&(p - g.pos));
                col.fixed_rows_mut::<3>(0).copy_from(&lin);
                col.fixed_rows_mut::<3>(3).copy_from(&z);
            }
            JointKind::Prismatic => {
                col.fixed_rows_mut::<3>(0).copy_from(&z);
                col.fixed_rows_mut::<3>(3).fill(0.0);
            }
        }
    }
}

/// Jdot * v: the classical acceleration (linear, angular) of the tool origin at (q, v)
/// with zero joint acceleration, in base-frame axes. `frames` is scratch of length n.
///
/// One pass: with w the angular velocity of the link before joint i and u_i the velocity
/// of the point o_i, d/dt z_i = w x z_i, and the revolute column's derivative is
/// `(w x z_i) x (p - o_i) + z_i x (v_p - u_i)`; the sums over i are accumulated so that
/// the tool velocity v_p is needed only at the end.
pub fn drift_acceleration(
    chain: &Chain,
    q: &[f64],
    v: &[f64],
    frames: &mut [Frame],
) -> Vector6<f64> {
    assert_eq!(v.len(), q.len(), "v has the wrong length");
    let tool = forward(chain, q, frames);
    drift_from_frames(chain, frames, &tool, v)
}

/// [`drift_acceleration`] from frames already computed at q (by [`forward`] or
/// [`super::Data::forward`]). Allocation-free.
pub fn drift_from_frames(chain: &Chain, frames: &[Frame], tool: &Frame, v: &[f64]) -> Vector6<f64> {
    let p = tool.pos;
    let mut w = Vector3::zeros(); // angular velocity of the current link
    let mut vel = Vector3::zeros(); // velocity of the current link's origin
    let mut origin = Vector3::zeros();
    let mut d = Vector3::zeros(); // sum_rev qd (w x z)
    let mut e = Vector3::zeros(); // sum_rev qd (w x z) x o
    let mut f = Vector3::zeros(); // sum_rev qd z x u
    let mut pr = Vector3::zeros(); // sum_pris qd (w x z)
    for ((joint, g), &qd) in chain.aligned().iter().zip(frames.iter()).zip(v) {
        let z: Vector3<f64> = g.rot.column(2).into_owned();
        let o = g.pos;
        let u = vel + w.cross(&(o - origin));
        let dz = w.cross(&z) * qd;
        match joint.kind {
            JointKind::Revolute => {
                d += dz;
                e += dz.cross(&o);
                f += z.cross(&u) * qd;
                w += z * qd;
                vel = u;
            }
            JointKind::Prismatic => {
                pr += dz;
                vel = u + z * qd;
            }
        }
        origin = o;
    }
    let vp = vel + w.cross(&(p - origin));
    let lin = d.cross(&p) - e + w.cross(&vp) - f + pr;
    Vector6::new(lin.x, lin.y, lin.z, d.x, d.y, d.z)
}

/// The partial derivative dJ/dq_k of the geometric Jacobian (6 x n, base-frame axes)
/// into `out`, from the frames and tool pose of the same configuration (as left by
/// [`super::Data::jacobian`] together with `jac`). With z_i, o_i the axis and origin of
/// joint i and p the tool point, for a revolute joint k:
/// - column i >= k rotates with joint k about (z_k, o_k): d z_i = z_k x z_i and
///   d (p - o_i) = z_k x (p - o_i);
/// - column i < k: only p moves, by the linear column J_k, so d J_i = (z_i x J_k, 0).
///
/// A prismatic joint k moves p (and the origins after it) along z_k without rotating
/// anything: column i < k gains z_i x z_k, columns i >= k do not change.
pub fn jacobian_derivative(
    chain: &Chain,
    frames: &[Frame],
    tool: &Frame,
    jac: &Matrix6xX<f64>,
    k: usize,
    out: &mut Matrix6xX<f64>,
) {
    let p = tool.pos;
    let zk: Vector3<f64> = frames[k].rot.column(2).into_owned();
    let jk_lin: Vector3<f64> = jac.fixed_view::<3, 1>(0, k).into_owned();
    let kind_k = chain.aligned()[k].kind;
    for (i, (joint, g)) in chain.aligned().iter().zip(frames).enumerate() {
        let zi: Vector3<f64> = g.rot.column(2).into_owned();
        let (lin, ang) = match (kind_k, i >= k) {
            (JointKind::Revolute, true) => {
                let dz = zk.cross(&zi);
                match joint.kind {
                    JointKind::Revolute => {
                        let r = p - g.pos;
                        (dz.cross(&r) + zi.cross(&zk.cross(&r)), dz)
                    }
                    JointKind::Prismatic => (dz, Vector3::zeros()),
                }
            }
            (JointKind::Revolute, false) => match joint.kind {
                JointKind::Revolute => (zi.cross(&jk_lin), Vector3::zeros()),
                JointKind::Prismatic => (Vector3::zeros(), Vector3::zeros()),
            },
            (JointKind::Prismatic, true) => (Vector3::zeros(), Vector3::zeros()),
            (JointKind::Prismatic, false) => match joint.kind {
                JointKind::Revolute => (zi.cross(&zk), Vector3::zeros()),
                JointKind::Prismatic => (Vector3::zeros(), Vector3::zeros()),
            },
        };
        let mut col = out.column_mut(i);
        col.fixed_rows_mut::<3>(0).copy_from(&lin);
        col.fixed_rows_mut::<3>(3).copy_from(&ang);
    }
}
