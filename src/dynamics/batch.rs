//! Inverse dynamics of [`LANES`] configurations at once, for batches (the Python
//! package's `rnea` over many samples): the Luh-Walker-Paul recursion of
//! [`rnea`](fn@super::rnea) on lanes of numbers in AVX registers (`kinematics::lanes`),
//! every operation in the scalar kernel's order, so each lane's torques are the scalar
//! ones bit for bit. Where the CPU has no AVX2 the lanes go through the scalar kernel one
//! by one. N m for revolute joints, N for prismatic ones.

use nalgebra::Vector3;

use super::rnea::{RneaScratch, rnea};
#[cfg(target_arch = "x86_64")]
use crate::kinematics::lanes::{
    Avx2, V, Vec3, add, cross, lane3, mul_vec, neg, place, scale, sin_cos, splat3, splat33, turn,
    turn_back, unplace,
};
use crate::model::{Chain, JointKind};

pub use crate::kinematics::batch::LANES;

/// One number per lane, as the scratch keeps it between the passes.
type Lanes = [f64; LANES];

/// Per-link scratch of [`rnea_lanes`]: allocate once per chain.
#[derive(Debug, Clone)]
pub struct RneaLanesScratch {
    turn: Vec<[Lanes; 2]>,
    pos: Vec<[Lanes; 3]>,
    force: Vec<[Lanes; 3]>,
    moment: Vec<[Lanes; 3]>,
    scalar: RneaScratch,
}

impl RneaLanesScratch {
    pub fn new(chain: &Chain) -> Self {
        let n = chain.dof();
        let zero3 = [[0.0; LANES]; 3];
        Self {
            turn: vec![[[0.0; LANES], [1.0; LANES]]; n],
            pos: vec![zero3; n],
            force: vec![zero3; n],
            moment: vec![zero3; n],
            scalar: RneaScratch::new(chain),
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[allow(clippy::too_many_arguments)]
fn recursion(
    t: Avx2,
    chain: &Chain,
    gravity: &Vector3<f64>,
    q: &[&[f64]; LANES],
    v: &[&[f64]; LANES],
    a: &[&[f64]; LANES],
    s: &mut RneaLanesScratch,
    tau: &mut [&mut [f64]; LANES],
) {
    let n = chain.dof();
    let load3 = |x: &[Lanes; 3]| x.map(|x| V::load(t, x));
    let store3 = |x: &Vec3| x.map(V::to_array);
    let z = splat3(t, &Vector3::z());
    let zero = splat3(t, &Vector3::zeros());
    let mut w = zero;
    let mut dw = zero;
    let mut acc = neg(&splat3(t, gravity));
    for (i, joint) in chain.aligned().iter().enumerate() {
        let qi = V::gather(t, |l| q[l][i]);
        let vi = V::gather(t, |l| v[l][i]);
        let ai = V::gather(t, |l| a[l][i]);
        let p = &joint.placement;
        let ppos = splat3(t, &p.pos);
        let ((sn, c), pos) = match joint.kind {
            JointKind::Revolute => (sin_cos(t, qi), ppos),
            JointKind::Prismatic => {
                let axis = splat3(t, &p.rot.column(2).into_owned());
                (
                    (V::splat(t, 0.0), V::splat(t, 1.0)),
                    add(&ppos, &scale(&axis, qi)),
                )
            }
        };
        // R_i^T v (R_i = placement.rot Rz(q_i), no turn for a prismatic joint).
        let into_link = |v: &Vec3| {
            let u = unplace(t, joint, v);
            match joint.kind {
                JointKind::Revolute => turn_back(&u, sn, c),
                JointKind::Prismatic => u,
            }
        };
        let acc_parent = add(&add(&acc, &cross(&dw, &pos)), &cross(&w, &cross(&w, &pos)));
        let w_in = into_link(&w);
        match joint.kind {
            JointKind::Revolute => {
                w = add(&w_in, &scale(&z, vi));
                dw = add(
                    &add(&into_link(&dw), &scale(&cross(&w_in, &z), vi)),
                    &scale(&z, ai),
                );
                acc = into_link(&acc_parent);
            }
            JointKind::Prismatic => {
                w = w_in;
                dw = into_link(&dw);
                let two_v = V::splat(t, 2.0) * vi;
                acc = add(
                    &add(&into_link(&acc_parent), &scale(&cross(&w, &z), two_v)),
                    &scale(&z, ai),
                );
            }
        }
        let b = &joint.body;
        let (com, inertia) = (splat3(t, &b.com), splat33(t, &b.inertia));
        let acc_com = add(&add(&acc, &cross(&dw, &com)), &cross(&w, &cross(&w, &com)));
        s.force[i] = store3(&scale(&acc_com, V::splat(t, b.mass)));
        s.moment[i] = store3(&add(
            &mul_vec(&inertia, &dw),
            &cross(&w, &mul_vec(&inertia, &w)),
        ));
        s.turn[i] = [sn.to_array(), c.to_array()];
        s.pos[i] = store3(&pos);
    }
    let mut f = zero;
    let mut m = zero;
    for i in (0..n).rev() {
        let joint = &chain.aligned()[i];
        let (f_child, m_child, p_child) = if i + 1 < n {
            let child = &chain.aligned()[i + 1];
            let [sn, c] = s.turn[i + 1].map(|x| V::load(t, x));
            let out_of_link = |u: &Vec3| match child.kind {
                JointKind::Revolute => place(t, child, &turn(u, sn, c)),
                JointKind::Prismatic => place(t, child, u),
            };
            (out_of_link(&f), out_of_link(&m), load3(&s.pos[i + 1]))
        } else {
            (zero, zero, zero)
        };
        let fi = load3(&s.force[i]);
        let com = splat3(t, &joint.body.com);
        f = add(&f_child, &fi);
        m = add(
            &add(&add(&load3(&s.moment[i]), &m_child), &cross(&com, &fi)),
            &cross(&p_child, &f_child),
        );
        for (l, out) in tau.iter_mut().enumerate() {
            out[i] = match joint.kind {
                JointKind::Revolute => lane3(&m, l).z,
                JointKind::Prismatic => lane3(&f, l).z,
            };
        }
    }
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
    if let Some(t) = Avx2::detect() {
        // SAFETY: the token says the CPU has AVX2.
        return unsafe { recursion(t, chain, gravity, q, v, a, s, tau) };
    }
    for l in 0..LANES {
        rnea(chain, gravity, q[l], v[l], a[l], &mut s.scalar, tau[l]);
    }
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
