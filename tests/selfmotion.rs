//! Self-motion: the tracer and the component search against the planar 3R closed form,
//! and invariants on the Panda-like arm.

mod common;

use nalgebra::Vector3;
use redarm::kinematics::tool_pose;
use redarm::model::joint_space::wrap_angle;
use redarm::model::{Robot, load_robot};
use redarm::selfmotion::{self, SearchOptions, SearchScratch, SelfMotion, planar3r};
use redarm::task::Goal;

fn robot(name: &str) -> Robot {
    load_robot(&common::repo(&format!("designs/{name}.yaml")), None).unwrap()
}

fn curves(robot: &Robot, x: Vector3<f64>) -> Vec<selfmotion::Trace> {
    let goal = Goal::for_task(robot, x, None);
    let mut s = SearchScratch::new(robot, &goal);
    match selfmotion::find_components(
        robot,
        &goal,
        &[&robot.home],
        &SearchOptions::default(),
        &mut s,
    ) {
        SelfMotion::Curves(c) => c,
        other => panic!("expected curves, got {other:?}"),
    }
}

/// Over a sweep of radii the number of components found equals the closed form, every
/// traced point reaches x, and lies on the closed-form curve of its last-link angle.
#[test]
fn planar_3r_components_match_the_closed_form() {
    let robot = robot("planar-3r");
    let l = planar3r::lengths(&robot).expect("unit 3R without offsets");
    for k in 0..15 {
        let rho = 0.1 + 0.2 * k as f64 + 0.013;
        let x = Vector3::new(rho * 0.6, rho * 0.8, 0.0);
        let found = curves(&robot, x);
        assert_eq!(
            found.len(),
            planar3r::component_count(l, rho),
            "rho = {rho}"
        );
        for c in &found {
            assert!(c.closed(), "rho = {rho}: unlimited arm, curves close");
            for p in &c.points {
                assert!((tool_pose(&robot.chain, &p.q).pos - x).norm() < 1e-9);
                let phi = p.q.iter().sum::<f64>();
                let on_curve = planar3r::configurations(l, [x.x, x.y], phi)
                    .iter()
                    .any(|cf| {
                        cf.iter()
                            .zip(&p.q)
                            .all(|(a, b)| wrap_angle(a - b).abs() < 1e-7)
                    });
                assert!(on_curve, "rho = {rho}: {:?} off the closed form", p.q);
            }
        }
    }
}

/// Total joint-space length of the traced curves equals that of the closed-form curves
/// (integrated finely over the last-link angle).
#[test]
fn planar_3r_curve_length_matches_the_closed_form() {
    let robot = robot("planar-3r");
    let l = [1.0, 1.0, 1.0];
    for &rho in &[0.55, 1.7, 2.6] {
        let x = [rho, 0.0];
        let traced: f64 = curves(&robot, Vector3::new(x[0], x[1], 0.0))
            .iter()
            .map(|c| c.length)
            .sum();
        let steps = 200_000;
        let mut closed_form = 0.0;
        let mut prev = planar3r::configurations(l, x, 0.0);
        for i in 1..=steps {
            let phi = std::f64::consts::TAU * i as f64 / steps as f64;
            let now = planar3r::configurations(l, x, phi);
            let dist = |a: &[f64; 3], b: &[f64; 3]| {
                a.iter()
                    .zip(b)
                    .map(|(u, v)| wrap_angle(u - v).powi(2))
                    .sum::<f64>()
                    .sqrt()
            };
            if now.len() == prev.len() {
                for (a, b) in now.iter().zip(&prev) {
                    closed_form += dist(a, b);
                }
            } else {
                // An arc end: the two elbow branches join between these angles.
                let ends = if now.len() == 2 { &now } else { &prev };
                closed_form += dist(&ends[0], &ends[1]);
            }
            prev = now;
        }
        let rel = (traced - closed_form).abs() / closed_form;
        assert!(
            rel < 2e-3,
            "rho = {rho}: traced {traced}, closed form {closed_form}"
        );
    }
}

/// On the Panda-like arm with its fixed tool orientation (r = 1), traced points reach
/// the goal, stay within limits, and the tangent spans the null space.
#[test]
fn panda_self_motion_stays_on_the_goal() {
    let robot = robot("panda-like-7r");
    let x = Vector3::new(0.45, 0.1, 0.35);
    let found = curves(&robot, x);
    assert!(!found.is_empty());
    let goal = Goal::for_task(&robot, x, None);
    let mut task = redarm::task::TaskScratch::new(&robot, &goal);
    for c in &found {
        assert!(c.points.len() > 10);
        // The curve's secants run along the null vector: J s is second order in the
        // step, and s is parallel to the null vector at the step's start.
        for w in c.points.windows(2) {
            let s: Vec<f64> = w[1].q.iter().zip(&w[0].q).map(|(a, b)| a - b).collect();
            let h = s.iter().map(|v| v * v).sum::<f64>().sqrt();
            task.linearise(&robot, &goal, &w[0].q);
            task.decompose(false);
            let js = &task.scaled * nalgebra::DVector::from_column_slice(&s);
            assert!(
                js.norm() <= 2.0 * h * h,
                "|J s| = {} for a step of {h}",
                js.norm()
            );
            let along = task
                .null_vector()
                .iter()
                .zip(&s)
                .map(|(n, v)| n * v)
                .sum::<f64>()
                .abs()
                / h;
            assert!(
                along > 1.0 - h,
                "secant off the null vector: cos {along}, step {h}"
            );
        }
        for p in &c.points {
            let t = tool_pose(&robot.chain, &p.q);
            assert!((t.pos - x).norm() < 1e-9);
            assert!(
                (t.rot - goal.rotation).norm() < 1e-9,
                "{}",
                (t.rot - goal.rotation).norm()
            );
            assert!(
                robot
                    .chain
                    .joints()
                    .iter()
                    .zip(&p.q)
                    .all(|(j, v)| j.limits.contains(*v))
            );
        }
    }
}

/// For r > 1 the output lists exactly the components it counts: one random walk per
/// component, each from its own IK solution, with the later solutions that landed on
/// it, in text and JSON.
#[test]
fn sampled_components_are_listed_as_counted() {
    let out = common::redarm_cmd()
        .args([
            "selfmotion",
            "designs/planar-4r.yaml",
            "--point",
            "1.0,0.5",
            "--json",
        ])
        .current_dir(common::repo(""))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["redundancy"], 2);
    let listed = v["self_motion"].as_array().unwrap();
    assert!(!listed.is_empty());
    assert_eq!(v["components"].as_u64().unwrap() as usize, listed.len());
    let mut joined = 0;
    for c in listed {
        assert_eq!(c["sampled"], true);
        assert!(
            c["walk_length"].as_f64().unwrap() > 0.0,
            "each walk moves along its component"
        );
        // The samples are the walk's and the later starts' that landed on it.
        let points = c["points"].as_u64().unwrap() as usize;
        assert_eq!(c["q"].as_array().unwrap().len(), points);
        let j = c["joined"].as_u64().unwrap() as usize;
        assert!(points > j, "a walk has samples of its own");
        joined += j;
    }
    assert!(
        joined > 0,
        "the default starts land on components found before"
    );
}

/// For r > 1 every converged start is kept: a solution that lands on a component found
/// before is one more sample of it (`joined`), on the task to the IK tolerance, and the
/// component's points are its walk and those. More starts never lose a sample the
/// fewer found (the starts are drawn in the same order).
#[test]
fn later_solutions_on_a_known_component_are_kept_as_its_samples() {
    use redarm::ik::IkOptions;
    use redarm::task::TaskScratch;
    let robot = load_robot(&common::repo("designs/planar-4r.yaml"), None).unwrap();
    let goal = Goal::for_task(&robot, Vector3::new(1.0, 0.5, 0.0), None);
    let mut s = SearchScratch::new(&robot, &goal);
    let run = |starts: usize, s: &mut SearchScratch| {
        let opts = SearchOptions {
            ik: IkOptions {
                starts,
                seed: 3,
                ..IkOptions::default()
            },
            ..SearchOptions::default()
        };
        selfmotion::find_components(&robot, &goal, &[], &opts, s)
    };
    let (few, many) = (run(4, &mut s), run(40, &mut s));
    let SelfMotion::Sampled { walks, joined, .. } = &many else {
        panic!("r = 2 is sampled")
    };
    assert_eq!(walks.len(), joined.len());
    let kept: usize = joined.iter().map(Vec::len).sum();
    assert!(kept > 0, "40 starts land on components found before");
    assert_eq!(
        many.points().count(),
        walks.iter().map(Vec::len).sum::<usize>() + kept
    );
    let mut t = TaskScratch::new(&robot, &goal);
    for p in joined.iter().flatten() {
        t.data.forward(&robot.chain, &p.q);
        let tip = t.data.points.last().unwrap();
        assert!(
            (tip - goal.position).norm() < 1e-7,
            "a joined sample is on the task"
        );
        assert!(p.sigma_min.is_finite() && p.sigma_min >= 0.0);
    }
    for p in few.points() {
        assert!(
            many.points().any(|m| m.q == p.q),
            "a sample of the shorter search is lost"
        );
    }
}

/// Random reachable poses of the reference Panda (r = 1 under a full pose): the
/// complete search (joint 7 held at a sweep of values, the other six in closed form as
/// a spherical shoulder) finds every component that the tracer finds from an exhaustive
/// multi-start, and the tracer run from each swept component gives its length to
/// 0.5 %. The sweep also finds the tiny arcs (a curve grazing a joint limit) that no
/// random start lands on.
#[test]
fn panda_sweep_and_tracer_agree_on_components_and_lengths() {
    use redarm::ik::Adaptive;
    use redarm::ik::closed_form::HeldJoint;
    use redarm::model::joint_space::{random_configuration, rng};
    use redarm::selfmotion::sweep::{SweepOptions, sweep};
    let robot = load_robot(&common::data("robots/panda.urdf"), Some("panda_hand_tcp")).unwrap();
    let held = HeldJoint::detect(&robot).expect("the Panda holds a joint into a closed form");
    let mut g = rng(21);
    let mut q = vec![0.0; 7];
    let mut opts = SearchOptions::default();
    opts.ik.starts = 3000;
    opts.ik.adaptive = Some(Adaptive { patience: 300 });
    opts.trace.max_step = 0.02;
    opts.trace.step = 0.01;
    let (mut worst, mut tiny, mut total) = (0.0f64, 0, 0);
    for case in 0..12 {
        random_configuration(&robot, &mut g, &mut q);
        let t = tool_pose(&robot.chain, &q);
        let goal = Goal::pose(redarm::model::Space::Spatial, t.pos, t.rot);
        let mut s = SearchScratch::new(&robot, &goal);
        let swept = sweep(&robot, &goal, &held, &SweepOptions::default(), &mut s);
        let SelfMotion::Curves(curves) =
            selfmotion::find_components(&robot, &goal, &[&q], &opts, &mut s)
        else {
            panic!("r = 1 gives curves");
        };
        // Every traced component is a swept one.
        for c in &curves {
            let d = swept
                .iter()
                .map(|sc| {
                    sc.points
                        .iter()
                        .map(|p| c.distance_to(&robot, p))
                        .fold(0.0, f64::max)
                })
                .fold(f64::INFINITY, f64::min);
            assert!(
                d < 0.02,
                "case {case}: a traced component is off every swept one by {d}"
            );
        }
        assert!(swept.len() >= curves.len(), "case {case}");
        // Each swept component, traced from its middle, has the swept length.
        for c in &swept {
            let mid = &c.points[c.points.len() / 2];
            let tr = selfmotion::trace(&robot, &goal, mid, &opts.trace, &mut s.trace);
            let rel = (c.length - tr.length).abs() / tr.length;
            worst = worst.max(rel);
            assert!(
                rel < 0.005,
                "case {case}: swept length {} vs traced {} ({} points)",
                c.length,
                tr.length,
                c.points.len()
            );
            assert_eq!(c.closed, tr.closed(), "case {case}");
        }
        tiny += swept.len() - curves.len();
        total += swept.len();
    }
    eprintln!(
        "{total} components, {tiny} found by the sweep only; worst relative length difference {worst:.2e}"
    );
}
