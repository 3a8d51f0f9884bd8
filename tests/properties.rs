//! Property tests: Jacobian and drift against central finite differences, planar closed
//! forms, the DH designs against the URDFs they transcribe, SVD invariants.

mod common;

use common::*;
use nalgebra::{Matrix3, Matrix6xX, Vector3};
use proptest::prelude::*;
use redarm::kinematics::{drift_acceleration, forward, jacobian, joint_frame, tool_pose};
use redarm::model::Frame;
use redarm::spec::load_robot;
use redarm::task::{Goal, TaskScratch, measures};

fn vee(m: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(
        m[(2, 1)] - m[(1, 2)],
        m[(0, 2)] - m[(2, 0)],
        m[(1, 0)] - m[(0, 1)],
    ) * 0.5
}

fn config(n: usize) -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(-2.5f64..2.5, n)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn jacobian_matches_central_differences(k in 0usize..14, seed in config(9)) {
        let robot = &reference_robots()[k % reference_robots().len()];
        let n = robot.dof();
        let q = &seed[..n];
        let mut frames = vec![Frame::IDENTITY; n];
        let mut jac = Matrix6xX::zeros(n);
        let tool = jacobian(&robot.chain, q, &mut frames, &mut jac);
        let h = 1e-6;
        for i in 0..n {
            let mut qp = q.to_vec();
            let mut qm = q.to_vec();
            qp[i] += h;
            qm[i] -= h;
            let (tp, tm) = (tool_pose(&robot.chain, &qp), tool_pose(&robot.chain, &qm));
            let lin = (tp.pos - tm.pos) / (2.0 * h);
            let ang = vee(&((tp.rot - tm.rot) / (2.0 * h) * tool.rot.transpose()));
            for r in 0..3 {
                prop_assert!((jac[(r, i)] - lin[r]).abs() < 1e-7, "linear {r},{i}");
                prop_assert!((jac[(r + 3, i)] - ang[r]).abs() < 1e-7, "angular {r},{i}");
            }
        }
    }

    /// The aligned kernel against the naive isometry product over the described frames.
    #[test]
    fn aligned_kernel_equals_naive_forward_kinematics(k in 0usize..16, seed in config(9)) {
        let robot = &reference_robots()[k % reference_robots().len()];
        let q = &seed[..robot.dof()];
        let fast = tool_pose(&robot.chain, q);
        let naive = redarm::kinematics::baseline::tool_pose_naive(&robot.chain, q);
        let naive = Frame::from_isometry(&naive);
        prop_assert!((fast.pos - naive.pos).norm() < 1e-12);
        prop_assert!((fast.rot - naive.rot).norm() < 1e-12);
    }

    #[test]
    fn drift_matches_differentiated_jacobian(k in 0usize..14, seed in config(9), vseed in config(9)) {
        let robot = &reference_robots()[k % reference_robots().len()];
        let n = robot.dof();
        let (q, v) = (&seed[..n], &vseed[..n]);
        let mut frames = vec![Frame::IDENTITY; n];
        let drift = drift_acceleration(&robot.chain, q, v, &mut frames);
        let h = 1e-6;
        let qp: Vec<f64> = q.iter().zip(v).map(|(a, b)| a + h * b).collect();
        let qm: Vec<f64> = q.iter().zip(v).map(|(a, b)| a - h * b).collect();
        let (mut jp, mut jm) = (Matrix6xX::zeros(n), Matrix6xX::zeros(n));
        jacobian(&robot.chain, &qp, &mut frames, &mut jp);
        jacobian(&robot.chain, &qm, &mut frames, &mut jm);
        let fd = (jp - jm) / (2.0 * h) * nalgebra::DVector::from_column_slice(v);
        for r in 0..6 {
            prop_assert!((drift[r] - fd[r]).abs() < 1e-6 * (1.0 + fd[r].abs()), "row {r}: {} vs {}", drift[r], fd[r]);
        }
    }

    /// Planar 2R: x = l1 cos q1 + l2 cos(q1 + q2), y likewise; and the two closed-form
    /// inverse solutions land back on the point.
    #[test]
    fn planar_2r_closed_forms(q1 in -3.1f64..3.1, q2 in -3.1f64..3.1) {
        let robot = load_robot(&repo("designs/planar-2r.yaml"), None).unwrap();
        let (l1, l2) = (0.75, 0.75);
        let p = tool_pose(&robot.chain, &[q1, q2]).pos;
        prop_assert!((p.x - (l1 * q1.cos() + l2 * (q1 + q2).cos())).abs() < 1e-14);
        prop_assert!((p.y - (l1 * q1.sin() + l2 * (q1 + q2).sin())).abs() < 1e-14);
        prop_assert!(p.z.abs() < 1e-15);
        let c2 = ((p.x * p.x + p.y * p.y - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)).clamp(-1.0, 1.0);
        let mut found_original = false;
        for sign in [1.0, -1.0] {
            let t2 = sign * c2.acos();
            let t1 = p.y.atan2(p.x) - (l2 * t2.sin()).atan2(l1 + l2 * t2.cos());
            let back = tool_pose(&robot.chain, &[t1, t2]).pos;
            prop_assert!((back - p).norm() < 1e-9);
            let wrap = |a: f64| (a + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI) - std::f64::consts::PI;
            if (wrap(t2 - q2)).abs() < 1e-6 && (wrap(t1 - q1)).abs() < 1e-6 {
                found_original = true;
            }
        }
        prop_assert!(found_original || (q2.sin().abs() < 1e-6));
    }

    /// The Panda-like DH design describes the same arm as the Panda URDF: every joint
    /// frame and the TCP pose agree (the URDF's frames are Craig's DH frames).
    #[test]
    fn panda_dh_design_matches_panda_urdf(x in prop::collection::vec(0.0f64..1.0, 7)) {
        let dh = load_robot(&repo("designs/panda-like-7r.yaml"), None).unwrap();
        let urdf = load_robot(&data("robots/panda.urdf"), Some("panda_hand_tcp")).unwrap();
        let q: Vec<f64> = x.iter().zip(urdf.chain.joints()).map(|(t, j)| j.limits.lower + t * (j.limits.upper - j.limits.lower)).collect();
        let (mut fa, mut fb) = (vec![Frame::IDENTITY; 7], vec![Frame::IDENTITY; 7]);
        let ta = forward(&dh.chain, &q, &mut fa);
        let tb = forward(&urdf.chain, &q, &mut fb);
        prop_assert!((ta.rot - tb.rot).norm() < 1e-9 && (ta.pos - tb.pos).norm() < 1e-9);
        for i in 0..7 {
            let (a, b) = (joint_frame(&dh.chain, i, &fa[i]), joint_frame(&urdf.chain, i, &fb[i]));
            prop_assert!((a.rot - b.rot).norm() < 1e-9 && (a.pos - b.pos).norm() < 1e-9, "joint {i}");
        }
    }

    /// The UR5-like DH design and the UR5 URDF: the URDF's `tool0` in `base_link` is the
    /// DH flange turned by pi about the base z axis (the URDF's base_link faces the other
    /// way from the DH base frame, which is its `base` link).
    #[test]
    fn ur5_dh_design_matches_ur5_urdf(q in prop::collection::vec(-3.0f64..3.0, 6)) {
        let dh = load_robot(&repo("designs/ur5-like-6r.yaml"), None).unwrap();
        let urdf = load_robot(&data("robots/ur5.urdf"), Some("tool0")).unwrap();
        let ta = tool_pose(&dh.chain, &q);
        let tb = tool_pose(&urdf.chain, &q);
        let rz = Frame { rot: Matrix3::new(-1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 1.0), pos: Vector3::zeros() };
        let ta = rz.compose(&ta);
        prop_assert!((ta.pos - tb.pos).norm() < 1e-9, "{:?} vs {:?}", ta.pos, tb.pos);
        prop_assert!((ta.rot - tb.rot).norm() < 1e-9);
    }

    /// SVD invariants on the task Jacobian: J N = 0, N orthonormal, sigma^2 = eig(J J^T),
    /// manipulability = sqrt(det(J J^T)).
    #[test]
    fn task_jacobian_svd_invariants(x in prop::collection::vec(0.05f64..0.95, 7)) {
        let robot = load_robot(&repo("designs/panda-like-7r.yaml"), None).unwrap();
        let q: Vec<f64> = x.iter().zip(robot.chain.joints()).map(|(t, j)| j.limits.lower + t * (j.limits.upper - j.limits.lower)).collect();
        let goal = Goal::for_task(&robot, Vector3::zeros(), None);
        let mut s = TaskScratch::new(&robot, &goal);
        let m = measures(&robot, &q, &mut s);
        prop_assert_eq!(m.singular_values.len(), 6);
        let mut nb = nalgebra::DMatrix::zeros(0, 0);
        s.null_space(m.rank, &mut nb);
        prop_assert_eq!(nb.ncols(), 7 - m.rank);
        let mut task = nalgebra::DMatrix::zeros(6, 7);
        goal.task_jacobian(&s.data.jac, 1.0, &mut task);
        prop_assert!((&task * &nb).norm() < 1e-12);
        prop_assert!((nb.transpose() * &nb - nalgebra::DMatrix::identity(nb.ncols(), nb.ncols())).norm() < 1e-12);
        let jjt = &s.scaled * s.scaled.transpose();
        let mut e: Vec<f64> = jjt.symmetric_eigenvalues().iter().map(|v| v.max(0.0).sqrt()).collect();
        e.sort_by(|a, b| b.total_cmp(a));
        for (a, b) in e.iter().zip(&m.singular_values) {
            prop_assert!((a - b).abs() < 1e-9 * (1.0 + a));
        }
        prop_assert!((m.manipulability - jjt.determinant().max(0.0).sqrt()).abs() < 1e-9);
        prop_assert!((m.condition - m.singular_values[0] / m.sigma_min).abs() < 1e-9 * m.condition);
    }
}

/// The planar 3R at home (0, pi/2, -pi/2) with unit links: elbow at (1, 1), tool at
/// (2, 1) facing +x.
#[test]
fn planar_3r_home_is_where_it_should_be() {
    let robot = load_robot(&repo("designs/planar-3r.yaml"), None).unwrap();
    assert_eq!(robot.dof(), 3);
    assert_eq!(robot.redundancy(), 1);
    assert!((robot.characteristic_length - 3.0).abs() < 1e-15);
    let t = tool_pose(&robot.chain, &robot.home);
    assert!((t.pos - Vector3::new(2.0, 1.0, 0.0)).norm() < 1e-12);
    assert!((t.rot - Matrix3::identity()).norm() < 1e-12);
}

/// A stretched planar arm is singular for a position task: sigma_min = 0, rank 1.
#[test]
fn stretched_planar_arm_is_singular() {
    let robot = load_robot(&repo("designs/planar-3r.yaml"), None).unwrap();
    let goal = Goal::for_task(&robot, Vector3::zeros(), None);
    let mut s = TaskScratch::new(&robot, &goal);
    let m = measures(&robot, &[0.3, 0.0, 0.0], &mut s);
    assert!(m.sigma_min < 1e-12, "{}", m.sigma_min);
    assert_eq!(m.rank, 1);
    assert!(m.condition > 1e12);
    let bent = measures(&robot, &robot.home, &mut s);
    assert_eq!(bent.rank, 2);
    assert!(bent.sigma_min > 0.1);
}

/// dJ/dq_k from the frames equals central differences of the Jacobian, on the Panda URDF
/// (revolute) and on a random reference chain with prismatic joints; and sum_k dJ/dq_k v_k
/// times v equals the drift acceleration Jdot v.
#[test]
fn jacobian_derivatives_match_finite_differences() {
    use redarm::kinematics::{Data, jacobian_derivative};
    for robot in common::reference_robots() {
        let n = robot.dof();
        let q: Vec<f64> = (0..n)
            .map(|i| 0.3 + 0.17 * i as f64 - 0.05 * (i * i) as f64)
            .collect();
        let v: Vec<f64> = (0..n).map(|i| 0.4 - 0.11 * i as f64).collect();
        let mut d = Data::new(&robot.chain);
        d.jacobian(&robot.chain, &q);
        let mut djk = nalgebra::Matrix6xX::zeros(n);
        let mut jdot = nalgebra::Matrix6xX::zeros(n);
        let h = 1e-6;
        for k in 0..n {
            jacobian_derivative(&robot.chain, &d.frames, &d.tool, &d.jac, k, &mut djk);
            jdot += &djk * v[k];
            let mut dp = Data::new(&robot.chain);
            let mut dm = Data::new(&robot.chain);
            let (mut qp, mut qm) = (q.clone(), q.clone());
            qp[k] += h;
            qm[k] -= h;
            dp.jacobian(&robot.chain, &qp);
            dm.jacobian(&robot.chain, &qm);
            let fd = (&dp.jac - &dm.jac) / (2.0 * h);
            assert!(
                (&fd - &djk).norm() < 1e-7 * (1.0 + fd.norm()),
                "{}: joint {k}: {}",
                robot.name,
                (&fd - &djk).norm()
            );
        }
        let mut frames = vec![Frame::IDENTITY; n];
        let drift = drift_acceleration(&robot.chain, &q, &v, &mut frames);
        let jv = jdot * nalgebra::DVector::from_column_slice(&v);
        for r in 0..6 {
            assert!(
                (jv[r] - drift[r]).abs() < 1e-10 * (1.0 + drift.norm()),
                "{}: row {r}",
                robot.name
            );
        }
    }
}
