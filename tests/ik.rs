//! Inverse kinematics against closed forms and the reference Panda.

mod common;

use nalgebra::Vector3;
use redarm::ik::{self, IkOptions, IkScratch};
use redarm::kinematics::tool_pose;
use redarm::model::Space;
use redarm::model::joint_space::{joint_distance, random_configuration, rng, wrap_angle};
use redarm::spec::load_robot;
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

/// The UR5 pose: the closed form (axes 2-4 parallel) gives all eight postures,
/// whatever the seed, and each reaches the pose to 1e-9 within the limits.
#[test]
fn ur5_pose_has_eight_postures_for_every_seed() {
    use redarm::ik::Solver;
    use redarm::selfmotion::{self, SearchOptions, SearchScratch};
    let robot = load_robot(&common::data("robots/ur5.urdf"), Some("tool0")).unwrap();
    let x = Vector3::new(0.03958547138795287, 0.0148617478252627, -0.1185247090816102);
    let r = redarm::model::frame::rotation_rpy([
        1.3887099167996513,
        0.4328776565996834,
        -0.5393278631572048,
    ]);
    let goal = Goal::pose(Space::Spatial, x, *r.to_rotation_matrix().matrix());
    let mut s = SearchScratch::new(&robot, &goal);
    for seed in 0..20 {
        let mut opts = SearchOptions::default();
        opts.ik.seed = seed;
        let (sm, report) = selfmotion::search(&robot, &goal, &[&robot.home], &opts, &mut s);
        assert!(matches!(report.solver, Solver::ClosedForm(_)), "{report:?}");
        assert_eq!(sm.components(), 8, "seed {seed}");
        for p in sm.points() {
            let t = tool_pose(&robot.chain, &p.q);
            assert!((t.pos - x).norm() < 1e-9);
            assert!(redarm::model::joint_space::out_of_limits(&robot, &p.q).is_none());
        }
    }
}

/// 1000 random reachable poses of the UR5 (axes 2-4 parallel): the closed form and an
/// exhaustive multi-start count the same postures.
#[test]
fn ur5_closed_form_agrees_with_exhaustive_multistart() {
    closed_form_agrees(&common::data("robots/ur5.urdf"), Some("tool0"), 1000);
}

/// The same on the UR5-like design (Denavit-Hartenberg rows, joint limits +-2 pi).
#[test]
fn ur5_like_closed_form_agrees_with_exhaustive_multistart() {
    closed_form_agrees(&common::repo("designs/ur5-like-6r.yaml"), None, 1000);
}

/// The same on a spherical wrist (PUMA 560) and a spherical shoulder.
#[test]
fn pieper_closed_forms_agree_with_exhaustive_multistart() {
    closed_form_agrees(&common::data("arms/puma-560.yaml"), None, 200);
    closed_form_agrees(&common::data("arms/shoulder-6r.yaml"), None, 200);
}

/// The reference Panda with each joint held in turn (at a random value within its
/// limits) is a six-joint arm: its closed form (the general elimination, or the
/// spherical shoulder's with the last joint held) agrees with an exhaustive multi-start.
#[test]
fn a_locked_panda_is_solved_completely() {
    let robot = load_robot(&common::data("robots/panda.urdf"), Some("panda_hand_tcp")).unwrap();
    let mut g = rng(21);
    let mut q = vec![0.0; 7];
    for joint in 0..7 {
        random_configuration(&robot, &mut g, &mut q);
        let locked = robot.with_joint_locked(joint, q[joint]).unwrap();
        let label = format!("panda, joint {} held at {}", joint + 1, q[joint]);
        closed_form_agrees_on(&locked, &label, 12);
    }
}

/// The iiwa's arm angle (tests/data/arms/iiwa14-like.yaml): at random configurations'
/// own arm angles, every posture found reaches the pose to 1e-12 at that angle (to
/// 1e-12, polished) within the limits, the generating configuration among them.
#[test]
fn the_iiwa_is_solved_at_its_arm_angle() {
    use redarm::ik::arm_angle::ArmAngle;
    use redarm::model::joint_space::{out_of_limits, posture_distance};
    let robot = load_robot(&common::data("arms/iiwa14-like.yaml"), None).unwrap();
    let aa = ArmAngle::detect(&robot).expect("a spherical shoulder and wrist");
    let mut g = rng(4);
    let mut q = vec![0.0; 7];
    let (mut total, mut polished, mut worst) = (0, 0, 0.0f64);
    for case in 0..200 {
        random_configuration(&robot, &mut g, &mut q);
        let t = tool_pose(&robot.chain, &q);
        let goal = Goal::pose(Space::Spatial, t.pos, t.rot);
        let psi = aa.angle(&q).unwrap();
        let sols =
            ik::solve_arm_angle(&robot, &goal, &aa, psi, &IkOptions::default(), 1e-4).unwrap();
        assert!(
            sols.iter()
                .any(|s| posture_distance(&robot, &s.q, &q) < 1e-9),
            "case {case}"
        );
        for s in &sols {
            assert!(out_of_limits(&robot, &s.q).is_none(), "case {case}");
            assert!(
                s.position_error < 1e-12 && s.orientation_error < 1e-12,
                "case {case}"
            );
            let off = wrap_angle(aa.angle(&s.q).unwrap() - psi).abs();
            assert!(off < 1e-12, "case {case}: {off}");
            worst = worst.max(off);
            polished += usize::from(s.iterations > 0);
        }
        total += sols.len();
    }
    eprintln!(
        "iiwa: {total} postures at 200 arm angles, {polished} moved by the polish; worst arm angle error {worst:e}"
    );
}

/// The complete self-motion search and the arm angle's closed form agree on the iiwa:
/// at random poses and random arm angles, the postures at that angle are as many as
/// the traced components' crossings of it (each traced curve read as the arm angle
/// along it, continuous; angles within 1e-3 rad of a curve's end value skipped).
#[test]
fn the_iiwa_arm_angle_postures_are_the_traced_curves_crossings() {
    use redarm::ik::arm_angle::ArmAngle;
    use redarm::selfmotion::{SearchOptions, SearchScratch, SelfMotion, search};
    let robot = load_robot(&common::data("arms/iiwa14-like.yaml"), None).unwrap();
    let aa = ArmAngle::detect(&robot).unwrap();
    let opts = SearchOptions::complete_search(200, 64, 0);
    let mut g = rng(8);
    let mut q = vec![0.0; 7];
    let (mut compared, mut postures) = (0, 0);
    for case in 0..10 {
        random_configuration(&robot, &mut g, &mut q);
        let t = tool_pose(&robot.chain, &q);
        let goal = Goal::pose(Space::Spatial, t.pos, t.rot);
        let mut s = SearchScratch::new(&robot, &goal);
        let (set, _) = search(&robot, &goal, &[&robot.home], &opts, &mut s);
        let SelfMotion::Curves(curves) = &set else {
            panic!("case {case}: r = 1 gives curves");
        };
        for k in 0..8 {
            let psi = -3.0 + 0.75 * k as f64 + 0.1 * case as f64;
            let mut crossings = 0;
            let mut near_end = false;
            for c in curves {
                let mut pts: Vec<&[f64]> = c.points.iter().map(|p| p.q.as_slice()).collect();
                if c.closed() {
                    pts.push(&c.points[0].q);
                } else {
                    for end in [pts[0], pts[pts.len() - 1]] {
                        near_end |= wrap_angle(aa.angle(end).unwrap() - psi).abs() < 1e-3;
                    }
                }
                for w in pts.windows(2) {
                    let a = wrap_angle(aa.angle(w[0]).unwrap() - psi);
                    let step = wrap_angle(aa.angle(w[1]).unwrap() - aa.angle(w[0]).unwrap());
                    let b = a + step;
                    // A crossing of psi (mod 2 pi) on the short turn from a to b.
                    if (a <= 0.0) != (b <= 0.0) && a.abs() < 3.0 && b.abs() < 3.0 {
                        crossings += 1;
                    }
                }
            }
            if near_end {
                continue;
            }
            let sols =
                ik::solve_arm_angle(&robot, &goal, &aa, psi, &IkOptions::default(), 1e-4).unwrap();
            assert_eq!(sols.len(), crossings, "case {case}, psi {psi}");
            compared += 1;
            postures += sols.len();
        }
    }
    eprintln!("iiwa: {compared} arm angles compared, {postures} postures");
    assert!(compared >= 60, "{compared}");
}

/// Random reachable poses (from random configurations within limits): the closed form
/// contains the configuration that made the pose, and an exhaustive multi-start
/// (stopping after 300 fruitless starts) finds exactly its postures.
fn closed_form_agrees(path: &std::path::Path, tip: Option<&str>, poses: usize) {
    let robot = load_robot(path, tip).unwrap();
    closed_form_agrees_on(&robot, &path.display().to_string(), poses);
}

/// [`closed_form_agrees`] on an arm in memory, named `label` in the messages.
fn closed_form_agrees_on(robot: &redarm::model::Robot, label: &str, poses: usize) {
    use redarm::ik::closed_form::ClosedForm;
    use redarm::ik::{Adaptive, solve_closed_form};
    use redarm::model::joint_space::posture_distance;
    let cf = ClosedForm::detect(robot).expect("a closed form");
    let mut g = rng(11);
    let mut s = IkScratch::with_dim(robot, 6);
    let mut q = vec![0.0; 6];
    let mut deep = 0;
    let exhaustive = IkOptions {
        starts: 5000,
        adaptive: Some(Adaptive { patience: 300 }),
        ..IkOptions::default()
    };
    for case in 0..poses {
        random_configuration(robot, &mut g, &mut q);
        let t = tool_pose(&robot.chain, &q);
        let goal = Goal::pose(Space::Spatial, t.pos, t.rot);
        let closed = solve_closed_form(robot, &goal, &cf, &exhaustive, 1e-4, &mut s)
            .expect("a generic pose");
        assert!(
            closed
                .iter()
                .any(|c| posture_distance(robot, &c.q, &q) < 1e-6),
            "{label} case {case}: the generating configuration is missing"
        );
        assert!(closed.len() <= 8);
        let mut multi = adaptive_all(robot, &goal, &exhaustive, &mut s);
        if multi.len() < closed.len() {
            // Near a singularity some basins are small: 20000 more starts, then agree.
            let deeper = IkOptions {
                starts: 20_000,
                seed: 1 + case as u64,
                adaptive: None,
                ..exhaustive.clone()
            };
            for m in adaptive_all(robot, &goal, &deeper, &mut s) {
                if multi.iter().all(|f| posture_distance(robot, f, &m) > 1e-4) {
                    multi.push(m);
                }
            }
            deep += 1;
        }
        assert_eq!(
            closed.len(),
            multi.len(),
            "{label} case {case}: closed form {:?} vs multi-start {:?}",
            closed.iter().map(|c| &c.q).collect::<Vec<_>>(),
            multi
        );
        for m in &multi {
            assert!(
                closed
                    .iter()
                    .any(|c| posture_distance(robot, &c.q, m) < 1e-4)
            );
        }
    }
    eprintln!("{label}: {poses} poses agree ({deep} needed 20000 more starts)");
}

/// Distinct postures from random starts, stopping after `patience` fruitless ones.
fn adaptive_all(
    robot: &redarm::model::Robot,
    goal: &Goal,
    opts: &IkOptions,
    s: &mut IkScratch,
) -> Vec<Vec<f64>> {
    use redarm::model::joint_space::posture_distance;
    let mut found: Vec<Vec<f64>> = Vec::new();
    let mut g = rng(opts.seed);
    let mut q0 = vec![0.0; robot.dof()];
    let mut last_new = 0;
    let patience = opts.adaptive.map_or(opts.starts, |a| a.patience);
    for k in 0..opts.starts {
        if k >= last_new + patience {
            break;
        }
        random_configuration(robot, &mut g, &mut q0);
        let sol = ik::solve(robot, goal, &q0, opts, s);
        if sol.converged()
            && found
                .iter()
                .all(|f| posture_distance(robot, f, &sol.q) > 1e-4)
        {
            found.push(sol.q);
            last_new = k + 1;
        }
    }
    found
}
