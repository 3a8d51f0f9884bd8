//! Forward kinematics of [`LANES`] configurations at once, for batches (the Python
//! package's `fk` over many configurations). Structure of arrays ([`super::lanes`]): every
//! operation of [`tool_pose`](super::tool_pose) is done in the same order on all lanes,
//! so each result is the scalar one bit for bit (no fused multiply-add, no
//! reassociation) while the compiler runs the lanes as SIMD (AVX where the CPU has it,
//! chosen at run time). Base frame; m and rad.

use nalgebra::{Matrix3, Vector3};

pub use super::lanes::LANES;
use super::lanes::{
    Mat3, V, Vec3, add, column, lanes, mul, mul_vec, scale, splat3, splat33, turn_z,
};
use crate::model::{AlignedJoint, Chain, Frame, JointKind};

/// A frame per lane.
#[derive(Clone, Copy)]
struct Frames {
    rot: Mat3,
    pos: Vec3,
}

/// One joint step per lane: `parent * placement * M_z(q)`, as `forward::step`.
#[inline(always)]
fn step(parent: &Frames, joint: &AlignedJoint, q: &V) -> Frames {
    let p = &joint.placement;
    let rot = mul(&parent.rot, &splat33(&p.rot));
    let pos = add(&parent.pos, &mul_vec(&parent.rot, &splat3(&p.pos)));
    match joint.kind {
        JointKind::Revolute => {
            let sc: [(f64, f64); LANES] = std::array::from_fn(|l| q[l].sin_cos());
            Frames {
                rot: turn_z(&rot, &sc),
                pos,
            }
        }
        JointKind::Prismatic => Frames {
            pos: add(&pos, &scale(&column(&rot, 2), q)),
            rot,
        },
    }
}

#[inline(always)]
fn poses(chain: &Chain, q: &[&[f64]; LANES]) -> [Frame; LANES] {
    let mut g = Frames {
        rot: splat33(&Matrix3::identity()),
        pos: splat3(&Vector3::zeros()),
    };
    for (i, joint) in chain.aligned().iter().enumerate() {
        g = step(&g, joint, &lanes(|l| q[l][i]));
    }
    let t = chain.aligned_tool();
    let rot = mul(&g.rot, &splat33(&t.rot));
    let pos = add(&g.pos, &mul_vec(&g.rot, &splat3(&t.pos)));
    std::array::from_fn(|l| Frame {
        rot: Matrix3::from_fn(|i, j| rot[3 * j + i][l]),
        pos: Vector3::new(pos[0][l], pos[1][l], pos[2][l]),
    })
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
fn poses_avx(chain: &Chain, q: &[&[f64]; LANES]) -> [Frame; LANES] {
    poses(chain, q)
}

/// The tool poses of [`LANES`] configurations, each equal bit for bit to
/// [`tool_pose`](super::tool_pose) of it. Allocation-free.
///
/// Panics if a configuration's length differs from the chain's joint count.
pub fn tool_poses(chain: &Chain, q: &[&[f64]; LANES]) -> [Frame; LANES] {
    let n = chain.dof();
    assert!(q.iter().all(|q| q.len() == n), "q has the wrong length");
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: the CPU has AVX, checked just above.
        return unsafe { poses_avx(chain, q) };
    }
    poses(chain, q)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::kinematics::tool_pose;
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
    fn every_lane_is_the_scalar_pose_bit_for_bit() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        for robot in arms() {
            for _ in 0..200 {
                let q = configurations(&mut rng, robot.dof());
                let rows: [&[f64]; LANES] = std::array::from_fn(|l| q[l].as_slice());
                let batch = tool_poses(&robot.chain, &rows);
                let plain = poses(&robot.chain, &rows);
                for l in 0..LANES {
                    let f = tool_pose(&robot.chain, &q[l]);
                    let of = |f: &Frame| bits(f.rot.iter().chain(f.pos.iter()).copied());
                    assert_eq!(of(&batch[l]), of(&f), "{} lane {l}", robot.name);
                    assert_eq!(of(&plain[l]), of(&f), "{} lane {l} (portable)", robot.name);
                }
            }
        }
    }
}
