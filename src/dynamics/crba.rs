//! Composite-rigid-body inertia matrix H(q), its partial derivatives dH/dq_k, and the
//! Coriolis matrix C(q, v) from Christoffel symbols (so that Hdot - 2C is skew).
//!
//! Spatial algebra ([`super::spatial`]) in the base frame about the base origin. Joint
//! i's motion subspace is S_i = (z_i, o_i x z_i) for a revolute joint and (0, z_i) for a
//! prismatic one.

use nalgebra::{DMatrix, Vector3};

use super::spatial::{Inertia, Motion, parallel_axis, rotate_symmetric};
use crate::kinematics::forward::aligned_frames;
use crate::model::{Chain, Frame, JointKind};

/// Scratch for [`inertia_matrix`] and [`inertia_derivatives`].
#[derive(Debug, Clone)]
pub struct CrbaScratch {
    frames: Vec<Frame>,
    subspace: Vec<Motion>,
    composite: Vec<Inertia>,
}

impl CrbaScratch {
    pub fn new(chain: &Chain) -> Self {
        let n = chain.dof();
        Self {
            frames: vec![Frame::IDENTITY; n],
            subspace: vec![Motion::ZERO; n],
            composite: vec![Inertia::ZERO; n],
        }
    }

    /// Joint subspaces and composite inertias (bodies i..n) at q.
    fn prepare(&mut self, chain: &Chain, q: &[f64]) {
        aligned_frames(chain, q, &mut self.frames);
        let mut acc = Inertia::ZERO;
        for i in (0..chain.dof()).rev() {
            let g = &self.frames[i];
            let b = &chain.aligned()[i].body;
            let c = g.point(&b.com);
            let ic = rotate_symmetric(&g.rot, &b.inertia);
            let body = Inertia {
                m: b.mass,
                h: c * b.mass,
                j: ic + parallel_axis(&c, b.mass),
            };
            acc = acc.add(&body);
            self.composite[i] = acc;
            let z: Vector3<f64> = g.rot.column(2).into_owned();
            self.subspace[i] = match chain.aligned()[i].kind {
                JointKind::Revolute => Motion {
                    w: z,
                    v: g.pos.cross(&z),
                },
                JointKind::Prismatic => Motion {
                    w: Vector3::zeros(),
                    v: z,
                },
            };
        }
    }
}

/// The joint-space inertia matrix H(q) into `h` (n x n, full symmetric).
/// Allocation-free.
pub fn inertia_matrix(chain: &Chain, q: &[f64], s: &mut CrbaScratch, h: &mut DMatrix<f64>) {
    let n = chain.dof();
    assert_eq!(h.shape(), (n, n), "h has the wrong shape");
    s.prepare(chain, q);
    for j in 0..n {
        let f = s.composite[j].apply(&s.subspace[j]);
        for i in 0..=j {
            let v = s.subspace[i].dot(&f);
            h[(i, j)] = v;
            h[(j, i)] = v;
        }
    }
}

/// The partial derivatives dH/dq_k into `dh[k]` (each n x n).
#[allow(clippy::needless_range_loop)] // (i, j, k) index three arrays symmetrically
pub fn inertia_derivatives(chain: &Chain, q: &[f64], s: &mut CrbaScratch, dh: &mut [DMatrix<f64>]) {
    let n = chain.dof();
    assert_eq!(dh.len(), n, "dh needs one matrix per joint");
    s.prepare(chain, q);
    for m in dh.iter_mut() {
        m.fill(0.0);
    }
    for j in 0..n {
        let sj = s.subspace[j];
        let fj = s.composite[j].apply(&sj);
        for i in 0..=j {
            let si = s.subspace[i];
            // i < k <= j: S_j and the composite of j move with joint k.
            for k in i + 1..=j {
                let v = si.cross(&s.subspace[k]).dot(&fj);
                dh[k][(i, j)] = v;
                dh[k][(j, i)] = v;
            }
            // k > j: only the bodies after k move.
            for k in j + 1..n {
                let sk = s.subspace[k];
                let ck = &s.composite[k];
                let v = si.cross(&sk).dot(&ck.apply(&sj)) - si.dot(&ck.apply(&sk.cross(&sj)));
                dh[k][(i, j)] = v;
                dh[k][(j, i)] = v;
            }
        }
    }
}

/// The Coriolis matrix C(q, v) = sum_k Gamma_ijk v_k with the Christoffel symbols of H,
/// into `c`; `dh` is scratch of n matrices n x n. C v equals the Coriolis torques and
/// Hdot - 2C is skew-symmetric.
pub fn coriolis_matrix(
    chain: &Chain,
    q: &[f64],
    v: &[f64],
    s: &mut CrbaScratch,
    dh: &mut [DMatrix<f64>],
    c: &mut DMatrix<f64>,
) {
    let n = chain.dof();
    inertia_derivatives(chain, q, s, dh);
    for i in 0..n {
        for j in 0..n {
            let mut sum = 0.0;
            for (k, &vk) in v.iter().enumerate() {
                sum += 0.5 * (dh[k][(i, j)] + dh[j][(i, k)] - dh[i][(j, k)]) * vk;
            }
            c[(i, j)] = sum;
        }
    }
}
