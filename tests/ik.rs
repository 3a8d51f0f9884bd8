//! Inverse kinematics against closed forms and the reference Panda.

mod common;

use nalgebra::Vector3;
use redarm::ik::{self, IkOptions, IkScratch};
use redarm::kinematics::tool_pose;
use redarm::model::joint_space::{joint_distance, random_configuration, rng, wrap_angle};
use redarm::model::{Space, load_robot};
use redarm::task::Goal;

/// The planar 2R has exactly two solutions (elbow up and down) inside its annulus, given
/// in closed form; the multi-start solver finds both and nothing else.
#[test]
fn planar_2r_matches_the_closed_form() {
    let robot = load_robot(&common::repo("designs/planar-2r.yaml"), None).unwrap();
    let (l1, l2) = (0.75, 0.75);
    let mut s = IkScratch::with_dim(&robot, 2);
    for &(x, y) in &[(1.0, 0.3), (-0.2, 0.9), (0.5, -1.2), (0.1, 0.05)] {
        let goal = Goal::position(Space::Planar, Vector3::new(x, y, 0.0));
        let sols = ik::solve_all(&robot, &goal, &[], &IkOptions::default(), 1e-6, &mut s);
        let c2: f64 = (x * x + y * y - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
        let mut expected: Vec<[f64; 2]> = [1.0, -1.0]
            .iter()
            .map(|sign| {
                let t2 = sign * c2.acos();
                let t1 = y.atan2(x) - (l2 * t2.sin()).atan2(l1 + l2 * t2.cos());
                [wrap_angle(t1), wrap_angle(t2)]
            })
            .collect();
        expected.sort_by(|a, b| a[1].total_cmp(&b[1]));
        let mut got: Vec<Vec<f64>> = sols.iter().map(|s| s.q.clone()).collect();
        got.sort_by(|a, b| a[1].total_cmp(&b[1]));
        assert_eq!(got.len(), 2, "({x}, {y}): {got:?}");
        for (g, e) in got.iter().zip(&expected) {
            assert!(joint_distance(&robot, g, e) < 1e-8, "{g:?} vs {e:?}");
        }
    }
    // Outside the annulus nothing converges.
    let goal = Goal::position(Space::Planar, Vector3::new(1.6, 0.0, 0.0));
    assert!(ik::solve_all(&robot, &goal, &[], &IkOptions::default(), 1e-6, &mut s).is_empty());
}

/// 1000 random reachable full poses of the reference Panda (from random configurations
/// within limits): the solver must reach at least 99.5 % of them to 1e-9.
#[test]
fn panda_reaches_random_poses() {
    let robot = load_robot(&common::data("robots/panda.urdf"), Some("panda_hand_tcp")).unwrap();
    let mut rng = rng(7);
    let mut s = IkScratch::with_dim(&robot, 6);
    let opts = IkOptions {
        starts: 40,
        ..IkOptions::default()
    };
    let mut q = vec![0.0; robot.dof()];
    let mut ok = 0;
    let total = 1000;
    for _ in 0..total {
        random_configuration(&robot, &mut rng, &mut q);
        let target = tool_pose(&robot.chain, &q);
        let goal = Goal::pose(Space::Spatial, target.pos, target.rot);
        let sol = ik::solve_first(&robot, &goal, &[&robot.home], &opts, &mut rng, &mut s);
        if sol.converged() {
            let reached = tool_pose(&robot.chain, &sol.q);
            assert!((reached.pos - target.pos).norm() <= 1e-9);
            assert!(
                robot
                    .chain
                    .joints()
                    .iter()
                    .zip(&sol.q)
                    .all(|(j, v)| j.limits.contains(*v))
            );
            ok += 1;
        }
    }
    assert!(ok as f64 >= 0.995 * total as f64, "{ok} of {total}");
}
