//! Inverse dynamics of [`LANES`] configurations at once, for batches (the Python
//! package's `rnea` over many samples): the Luh-Walker-Paul recursion of
//! [`rnea`](fn@super::rnea) on lanes of numbers (a structure of arrays,
//! `dynamics::lanes`), every operation in the scalar kernel's order, so each lane's
//! torques are the scalar ones bit for bit while the compiler runs the lanes as SIMD (AVX
//! where the CPU has it, chosen at run time): 1.3 times faster per sample than the scalar
//! kernel on the Panda (measured through the Python package, one thread). N m for
//! revolute joints, N for prismatic ones.

use nalgebra::Vector3;

pub use super::lanes::LANES;
use super::lanes::{
    Mat3, V, Vec3, add, column, cross, lanes, mul_vec, neg, scale, scale_by, splat3, splat33,
    tr_mul_vec, turn_z,
};
use crate::model::{Chain, JointKind};

/// Per-link scratch of [`rnea_lanes`]: allocate once per chain.
#[derive(Debug, Clone)]
pub struct RneaLanesScratch {
    rot: Vec<Mat3>,
    pos: Vec<Vec3>,
    force: Vec<Vec3>,
    moment: Vec<Vec3>,
}

impl RneaLanesScratch {
    pub fn new(chain: &Chain) -> Self {
        let n = chain.dof();
        let zero3 = [[0.0; LANES]; 3];
        Self {
            rot: vec![[[0.0; LANES]; 9]; n],
            pos: vec![zero3; n],
            force: vec![zero3; n],
            moment: vec![zero3; n],
        }
    }
}

#[inline(always)]
fn recursion(
    chain: &Chain,
    gravity: &Vector3<f64>,
    q: &[&[f64]; LANES],
    v: &[&[f64]; LANES],
    a: &[&[f64]; LANES],
    s: &mut RneaLanesScratch,
    tau: &mut [&mut [f64]; LANES],
) {
    let n = chain.dof();
    let z = splat3(&Vector3::z());
    let zero = splat3(&Vector3::zeros());
    let mut w = zero;
    let mut dw = zero;
    let mut acc = neg(&splat3(gravity));
    for (i, joint) in chain.aligned().iter().enumerate() {
        let (qi, vi, ai): (V, V, V) = (lanes(|l| q[l][i]), lanes(|l| v[l][i]), lanes(|l| a[l][i]));
        let p = &joint.placement;
        let (prot, ppos) = (splat33(&p.rot), splat3(&p.pos));
        let (rot, pos) = match joint.kind {
            JointKind::Revolute => {
                let sc: [(f64, f64); LANES] = std::array::from_fn(|l| qi[l].sin_cos());
                (turn_z(&prot, &sc), ppos)
            }
            JointKind::Prismatic => (prot, add(&ppos, &scale(&column(&prot, 2), &qi))),
        };
        let acc_parent = add(&add(&acc, &cross(&dw, &pos)), &cross(&w, &cross(&w, &pos)));
        let w_in = tr_mul_vec(&rot, &w);
        match joint.kind {
            JointKind::Revolute => {
                w = add(&w_in, &scale(&z, &vi));
                dw = add(
                    &add(&tr_mul_vec(&rot, &dw), &scale(&cross(&w_in, &z), &vi)),
                    &scale(&z, &ai),
                );
                acc = tr_mul_vec(&rot, &acc_parent);
            }
            JointKind::Prismatic => {
                w = w_in;
                dw = tr_mul_vec(&rot, &dw);
                let two_v = lanes(|l| 2.0 * vi[l]);
                acc = add(
                    &add(
                        &tr_mul_vec(&rot, &acc_parent),
                        &scale(&cross(&w, &z), &two_v),
                    ),
                    &scale(&z, &ai),
                );
            }
        }
        let b = &joint.body;
        let (com, inertia) = (splat3(&b.com), splat33(&b.inertia));
        let acc_com = add(&add(&acc, &cross(&dw, &com)), &cross(&w, &cross(&w, &com)));
        s.force[i] = scale_by(&acc_com, b.mass);
        s.moment[i] = add(&mul_vec(&inertia, &dw), &cross(&w, &mul_vec(&inertia, &w)));
        s.rot[i] = rot;
        s.pos[i] = pos;
    }
    let mut f = zero;
    let mut m = zero;
    for i in (0..n).rev() {
        let joint = &chain.aligned()[i];
        let (f_child, m_child, p_child) = if i + 1 < n {
            (
                mul_vec(&s.rot[i + 1], &f),
                mul_vec(&s.rot[i + 1], &m),
                s.pos[i + 1],
            )
        } else {
            (zero, zero, zero)
        };
        let fi = s.force[i];
        let com = splat3(&joint.body.com);
        f = add(&f_child, &fi);
        m = add(
            &add(&add(&s.moment[i], &m_child), &cross(&com, &fi)),
            &cross(&p_child, &f_child),
        );
        for (l, t) in tau.iter_mut().enumerate() {
            t[i] = match joint.kind {
                JointKind::Revolute => m[2][l],
                JointKind::Prismatic => f[2][l],
            };
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
fn recursion_avx(
    chain: &Chain,
    gravity: &Vector3<f64>,
    q: &[&[f64]; LANES],
    v: &[&[f64]; LANES],
    a: &[&[f64]; LANES],
    s: &mut RneaLanesScratch,
    tau: &mut [&mut [f64]; LANES],
) {
    recursion(chain, gravity, q, v, a, s, tau)
}

/// Inverse dynamics of [`LANES`] samples (q, v, a) into `tau`, each equal bit for bit to
/// [`rnea`](fn@super::rnea) of it, for gravity `gravity` (base frame, m/s^2).
/// Allocation-free.
///
/// Panics if a vector's length differs from the chain's joint count.
pub fn rnea_lanes(
    chain: &Chain,
    gravity: &Vector3<f64>,
    q: &[&[f64]; LANES],
    v: &[&[f64]; LANES],
    a: &[&[f64]; LANES],
    s: &mut RneaLanesScratch,
    tau: &mut [&mut [f64]; LANES],
) {
    let n = chain.dof();
    let fits = |x: &[f64]| x.len() == n;
    assert!(
        q.iter().chain(v).chain(a).all(|x| fits(x)) && tau.iter().all(|t| fits(t)),
        "wrong vector length"
    );
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: the CPU has AVX, checked just above.
        return unsafe { recursion_avx(chain, gravity, q, v, a, s, tau) };
    }
    recursion(chain, gravity, q, v, a, s, tau)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::{RneaScratch, rnea};
    use crate::model::Robot;
    use rand::{Rng, SeedableRng};

    pub fn bits(values: impl Iterator<Item = f64>) -> Vec<u64> {
        values.map(f64::to_bits).collect()
    }

    /// Arms of every joint kind: a revolute-prismatic-revolute chain, and the fixtures.
    pub fn arms() -> Vec<Robot> {
        use nalgebra::{Isometry3, Vector3};
        let prismatic = crate::model::RobotBuilder::spatial("rpr")
            .revolute("a", Isometry3::translation(0.0, 0.0, 0.3), Vector3::z())
            .prismatic("b", Isometry3::translation(0.2, 0.0, 0.0), Vector3::x())
            .limits(1, -0.5, 0.5)
            .revolute("c", Isometry3::translation(0.0, 0.1, 0.0), Vector3::y())
            .body(
                2,
                1.5,
                Vector3::new(0.05, 0.0, 0.01),
                nalgebra::Matrix3::from_diagonal(&Vector3::new(0.01, 0.02, 0.015)),
            )
            .tool(Isometry3::translation(0.1, 0.0, 0.05))
            .build()
            .unwrap();
        vec![
            prismatic,
            crate::testing::planar_3r(),
            crate::testing::ur5_like(),
            crate::testing::puma_560(),
            crate::testing::shoulder_6r(),
        ]
    }

    /// `LANES` random configurations of `n` joints.
    pub fn configurations(rng: &mut impl Rng, n: usize) -> Vec<Vec<f64>> {
        (0..LANES)
            .map(|_| (0..n).map(|_| rng.random_range(-7.0..7.0)).collect())
            .collect()
    }

    #[test]
    fn every_lane_is_the_scalar_torque_bit_for_bit() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        for robot in arms() {
            let n = robot.dof();
            let gravity = Vector3::new(0.3, -0.2, -9.81);
            let mut s = RneaLanesScratch::new(&robot.chain);
            let mut one = RneaScratch::new(&robot.chain);
            for _ in 0..200 {
                let (q, v, a) = (
                    configurations(&mut rng, n),
                    configurations(&mut rng, n),
                    configurations(&mut rng, n),
                );
                let qv: [&[f64]; LANES] = std::array::from_fn(|l| q[l].as_slice());
                let vv: [&[f64]; LANES] = std::array::from_fn(|l| v[l].as_slice());
                let av: [&[f64]; LANES] = std::array::from_fn(|l| a[l].as_slice());
                let mut out = vec![vec![0.0; n]; LANES];
                {
                    let mut it = out.iter_mut();
                    let mut tau: [&mut [f64]; LANES] =
                        std::array::from_fn(|_| it.next().unwrap().as_mut_slice());
                    rnea_lanes(&robot.chain, &gravity, &qv, &vv, &av, &mut s, &mut tau);
                }
                for l in 0..LANES {
                    let mut want = vec![0.0; n];
                    rnea(
                        &robot.chain,
                        &gravity,
                        &q[l],
                        &v[l],
                        &a[l],
                        &mut one,
                        &mut want,
                    );
                    assert_eq!(
                        bits(out[l].iter().copied()),
                        bits(want.iter().copied()),
                        "{} lane {l}",
                        robot.name
                    );
                }
            }
        }
    }
}
