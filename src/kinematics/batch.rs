//! The tool pose of [`LANES`] configurations at once, for batches (the Python package's
//! `fk` over many samples): [`tool_pose`](fn@super::tool_pose)'s steps on lanes of
//! numbers (`kinematics::lanes`), every operation in the scalar kernel's order, so each
//! lane's pose is the scalar one bit for bit while the compiler runs the lanes as SIMD
//! (AVX2 where the CPU has it, chosen at run time). Base frame, m.

#[cfg(target_arch = "x86_64")]
use super::lanes::{
    Avx2, Mat3, V, Vec3, add, lane3, mul_mat, mul_vec, placed, scale, sin_cos, splat3, splat33,
};
use super::tool_pose;
use crate::model::{Chain, Frame, JointKind};

/// Configurations per call of [`tool_pose_lanes`] and of `dynamics::batch::rnea_lanes`.
pub const LANES: usize = 4;

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn walk(t: Avx2, chain: &Chain, q: &[&[f64]; LANES]) -> [Frame; LANES] {
    let (one, zero) = (V::splat(t, 1.0), V::splat(t, 0.0));
    let mut rot: Mat3 = std::array::from_fn(|k| if k % 4 == 0 { one } else { zero });
    let mut pos: Vec3 = [zero; 3];
    for (i, joint) in chain.aligned().iter().enumerate() {
        let qi = V::gather(t, |l| q[l][i]);
        let r = placed(t, joint, &rot);
        let moved = add(&pos, &mul_vec(&rot, &splat3(t, &joint.placement.pos)));
        match joint.kind {
            JointKind::Revolute => {
                let (s, c) = sin_cos(t, qi);
                let mut next = r;
                for e in 0..3 {
                    let (r0, r1) = (r[e], r[3 + e]);
                    next[e] = r0 * c + r1 * s;
                    next[3 + e] = r1 * c - r0 * s;
                }
                rot = next;
                pos = moved;
            }
            JointKind::Prismatic => {
                pos = add(&moved, &scale(&[r[6], r[7], r[8]], qi));
                rot = r;
            }
        }
    }
    let tool = chain.aligned_tool();
    let out_rot = mul_mat(&rot, &splat33(t, &tool.rot)).map(V::to_array);
    let out_pos = add(&pos, &mul_vec(&rot, &splat3(t, &tool.pos)));
    std::array::from_fn(|l| Frame {
        rot: nalgebra::Matrix3::from_fn(|i, j| out_rot[3 * j + i][l]),
        pos: lane3(&out_pos, l),
    })
}

/// The tool poses of [`LANES`] configurations, each equal bit for bit to
/// [`tool_pose`](fn@super::tool_pose) of it: in AVX2 registers where the CPU has them,
/// else one by one. Allocation-free.
///
/// Panics if a configuration's length differs from the chain's joint count.
pub fn tool_pose_lanes(chain: &Chain, q: &[&[f64]; LANES]) -> [Frame; LANES] {
    assert!(
        q.iter().all(|q| q.len() == chain.dof()),
        "q has the wrong length"
    );
    #[cfg(target_arch = "x86_64")]
    if let Some(t) = Avx2::detect() {
        // SAFETY: the token says the CPU has AVX2.
        return unsafe { walk(t, chain, q) };
    }
    q.map(|q| tool_pose(chain, q))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::tool_pose;
    use crate::model::{Robot, RobotBuilder};
    use nalgebra::{Isometry3, Vector3};
    use rand::{Rng, SeedableRng};

    /// Arms with general and axis-permutation placements, revolute and prismatic joints.
    fn arms() -> Vec<Robot> {
        let general = RobotBuilder::spatial("general")
            .revolute(
                "a",
                Isometry3::new(Vector3::new(0.0, 0.0, 0.3), Vector3::new(0.2, -0.1, 0.3)),
                Vector3::z(),
            )
            .prismatic(
                "b",
                Isometry3::translation(0.2, 0.0, 0.0),
                Vector3::new(1.0, 1.0, 0.0).normalize(),
            )
            .limits(1, -0.5, 0.5)
            .revolute(
                "c",
                Isometry3::new(Vector3::new(0.0, 0.1, 0.0), Vector3::new(0.0, 0.7, 0.0)),
                Vector3::y(),
            )
            .revolute("d", Isometry3::translation(0.1, 0.1, 0.1), Vector3::x())
            .revolute(
                "e",
                Isometry3::translation(0.0, 0.0, 0.2),
                Vector3::new(0.3, -0.4, 0.5).normalize(),
            )
            .tool(Isometry3::new(
                Vector3::new(0.1, 0.0, 0.05),
                Vector3::new(0.1, 0.2, 0.3),
            ))
            .build()
            .unwrap();
        vec![
            general,
            RobotBuilder::planar(&[1.0, 0.7, 0.4]).build().unwrap(),
            crate::testing::ur5_like(),
            crate::testing::puma_560(),
        ]
    }

    #[test]
    fn lanes_return_the_scalar_poses_bit_for_bit() {
        let mut rng = rand::rngs::StdRng::seed_from_u64(7);
        for (k, robot) in arms().iter().enumerate() {
            let n = robot.dof();
            for _ in 0..200 {
                // Random angles, and now and then a multiple of pi/2 (the reduction's
                // further rounds) or a huge angle (the platform's sin and cos).
                let angle = |rng: &mut rand::rngs::StdRng| match rng.random_range(0..10) {
                    0 => rng.random_range(-8..8) as f64 * std::f64::consts::FRAC_PI_2,
                    1 => rng.random_range(-1e7..1e7),
                    _ => rng.random_range(-7.0..7.0),
                };
                let q: Vec<Vec<f64>> = (0..LANES)
                    .map(|_| (0..n).map(|_| angle(&mut rng)).collect())
                    .collect();
                let qs: [&[f64]; LANES] = std::array::from_fn(|l| q[l].as_slice());
                let poses = tool_pose_lanes(&robot.chain, &qs);
                for l in 0..LANES {
                    let want = tool_pose(&robot.chain, &q[l]);
                    let bits = |f: &Frame| {
                        f.rot
                            .iter()
                            .chain(f.pos.iter())
                            .map(|x| x.to_bits())
                            .collect::<Vec<_>>()
                    };
                    assert_eq!(bits(&poses[l]), bits(&want), "arm {k}");
                }
            }
        }
    }
}
