//! Local redundancy resolution along task paths (seed sections 3.1, 4.1): the
//! pseudo-inverse is not cyclic and its drift is a property of the geometric path; the
//! extended Jacobian is cyclic; the pseudo-inverse can pass arbitrarily close to a
//! singularity that the null-space method keeps away from; the QP keeps its limits;
//! every method tracks its path.

mod common;

use common::{redarm_cmd, repo};
use redarm::kinematics::tool_pose;
use redarm::model::Robot;
use redarm::resolve::track::{TrackOptions, TrackResult, TrackStatus, track};
use redarm::resolve::{Constraint, Method, Objectives, Options};
use redarm::spec::load_robot;
use redarm::spec::path::PathDesc;
use redarm::spec::scene::SceneDesc;
use redarm::task::path::Law;
use redarm::task::path::TaskPath;

fn robot(name: &str) -> Robot {
    load_robot(&repo(name), None).unwrap()
}

fn path(robot: &Robot, file: &str, q0: &[f64]) -> TaskPath {
    let desc = PathDesc::read(&repo(file)).unwrap();
    TaskPath::new(&desc.def, robot, &tool_pose(&robot.chain, q0)).unwrap()
}

fn run(robot: &Robot, p: &TaskPath, q0: &[f64], method: Method, cycles: usize) -> TrackResult {
    let opts = TrackOptions {
        resolve: Options {
            method,
            ..Options::default()
        },
        cycles: Some(cycles),
        ..TrackOptions::default()
    };
    let r = track(robot, p, q0, &opts, None).unwrap();
    assert_eq!(r.status, TrackStatus::Ok, "{method:?}");
    r
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// pinv around circle-3r from home: a clear drift after one loop; the same drift with
/// quintic timing (dq/ds = J^+ dx/ds does not see the timing); the reverse loop from
/// where it ended comes back to the start; repeated loops keep changing the posture.
#[test]
fn pinv_is_not_cyclic_and_its_drift_is_geometric() {
    let r3 = robot("designs/planar-3r.yaml");
    let home = r3.home.clone();
    let circle = path(&r3, "designs/paths/circle-3r.yaml", &home);
    let once = run(&r3, &circle, &home, Method::Pinv, 1);
    assert!(
        once.cycles[0].drift_norm > 0.1,
        "drift {}",
        once.cycles[0].drift_norm
    );
    assert!(once.max_position_error < 1e-9);
    let mut quintic_desc = PathDesc::read(&repo("designs/paths/circle-3r.yaml")).unwrap();
    quintic_desc.def.law = Law::Quintic;
    let quintic = TaskPath::new(&quintic_desc.def, &r3, &tool_pose(&r3.chain, &home)).unwrap();
    let q2 = run(&r3, &quintic, &home, Method::Pinv, 1);
    assert!(
        max_diff(&once.q_final, &q2.q_final) < 1e-9,
        "{:?} vs {:?}",
        once.q_final,
        q2.q_final
    );
    let cw = path(&r3, "designs/paths/circle-3r-cw.yaml", &once.q_final);
    let back = run(&r3, &cw, &once.q_final, Method::Pinv, 1);
    assert!(max_diff(&back.q_final, &home) < 1e-9, "{:?}", back.q_final);
    let many = run(&r3, &circle, &home, Method::Pinv, 4);
    for (k, c) in many.cycles.iter().enumerate() {
        assert!(c.drift_norm > 1e-2, "cycle {k}: drift {}", c.drift_norm);
    }
}

/// The extended Jacobian with H = 1/2 (q2^2 + q3^2): drift below 1e-8 over 20 loops.
#[test]
fn extended_jacobian_is_cyclic() {
    let r3 = robot("designs/planar-3r.yaml");
    let home = r3.home.clone();
    let circle = path(&r3, "designs/paths/circle-3r.yaml", &home);
    let opts = TrackOptions {
        resolve: Options {
            method: Method::ExtendedJacobian,
            constraint: Constraint::Optimal {
                weights: vec![0.0, 1.0, 1.0],
            },
            ..Options::default()
        },
        cycles: Some(20),
        ..TrackOptions::default()
    };
    let r = track(&r3, &circle, &home, &opts, None).unwrap();
    assert_eq!(r.status, TrackStatus::Ok);
    assert_eq!(r.cycles.len(), 20);
    for (k, c) in r.cycles.iter().enumerate() {
        assert!(c.drift_norm < 1e-8, "cycle {k}: drift {}", c.drift_norm);
    }
    assert!(max_diff(&r.q_final, &r.q_start) < 1e-8);
    assert!(r.min_det.unwrap() > 1e-3);
    // pinv on the same path is not: its first loop drifts by more than a tenth of a rad.
    let p = run(&r3, &circle, &home, Method::Pinv, 1);
    assert!(p.cycles[0].drift_norm > 1e7 * r.cycles[0].drift_norm.max(1e-15));
}

/// A straight line from home whose direction is tuned (by golden-section search) so that
/// the pseudo-inverse passes within 1e-3 of a singularity (sigma_min of the unit-free
/// Jacobian); null-space projection of the manipulability gradient along the same line
/// stays above 0.05.
#[test]
fn pinv_passes_arbitrarily_close_to_a_singularity_and_nullspace_does_not() {
    let r3 = robot("designs/planar-3r.yaml");
    let home = r3.home.clone();
    let start = tool_pose(&r3.chain, &home);
    let line = |theta: f64| {
        let mut d = PathDesc::read(&repo("designs/paths/line-3r.yaml")).unwrap();
        d.def.segments[0].segment = redarm::task::path::Segment::Line {
            to: vec![0.5 * theta.cos(), 0.5 * theta.sin()],
        };
        TaskPath::new(&d.def, &r3, &start).unwrap()
    };
    let sigma = |theta: f64, method: Method| {
        let opts = TrackOptions {
            resolve: Options {
                method,
                objectives: Objectives {
                    joint_limits: 0.0,
                    manipulability: 1.0,
                    ..Objectives::default()
                },
                nullspace_gain: 5.0,
                ..Options::default()
            },
            ..TrackOptions::default()
        };
        track(&r3, &line(theta), &home, &opts, None)
            .unwrap()
            .min_sigma_min
    };
    let (mut a, mut b) = (0.0, 0.35);
    let g = (5f64.sqrt() - 1.0) / 2.0;
    let (mut c, mut d) = (b - g * (b - a), a + g * (b - a));
    let (mut fc, mut fd) = (sigma(c, Method::Pinv), sigma(d, Method::Pinv));
    for _ in 0..30 {
        if fc < fd {
            (b, d, fd) = (d, c, fc);
            c = b - g * (b - a);
            fc = sigma(c, Method::Pinv);
        } else {
            (a, c, fc) = (c, d, fd);
            d = a + g * (b - a);
            fd = sigma(d, Method::Pinv);
        }
    }
    let theta = if fc < fd { c } else { d };
    let pinv = fc.min(fd);
    assert!(pinv < 1e-3, "pinv's closest approach {pinv} at {theta}");
    let ns = sigma(theta, Method::Nullspace);
    assert!(ns > 0.05, "nullspace {ns}");
}

/// A 3R whose joint 2 may only move in [-0.5, 1.7] rad: around circle-3r pinv leaves that
/// range and exceeds the 3 rad/s speed limits; the QP, given the same limits, never
/// does (at any step), and says how much of the task it gave up.
#[test]
fn qp_keeps_the_limits_pinv_breaks() {
    let text = std::fs::read_to_string(repo("designs/planar-3r.yaml"))
        .unwrap()
        .replace(
            "limits: { velocity: 3.0, effort: 60 }",
            "limits: { lower: -0.5, upper: 1.7, velocity: 3.0, effort: 60 }",
        );
    let d = tempfile::tempdir().unwrap();
    let f = d.path().join("limited.yaml");
    std::fs::write(&f, text).unwrap();
    let r3 = load_robot(&f, None).unwrap();
    let home = r3.home.clone();
    let circle = path(&r3, "designs/paths/circle-3r.yaml", &home);
    let p = run(&r3, &circle, &home, Method::Pinv, 3);
    use redarm::resolve::track::LimitKind;
    assert!(
        p.violations
            .iter()
            .any(|v| v.joint == 1 && v.kind == LimitKind::Position && v.amount > 0.1)
    );
    assert!(p.violations.iter().any(|v| v.kind == LimitKind::Velocity));
    let q = run(&r3, &circle, &home, Method::Qp, 3);
    assert!(q.violations.is_empty(), "{:?}", q.violations);
    for s in &q.samples {
        for (i, j) in r3.chain.joints().iter().enumerate() {
            assert!(
                j.limits.contains(s.q[i]),
                "t {}: q{} = {}",
                s.t,
                i + 1,
                s.q[i]
            );
            assert!(
                s.qdot[i].abs() <= j.limits.velocity,
                "t {}: qdot{} = {}",
                s.t,
                i + 1,
                s.qdot[i]
            );
        }
    }
    assert!(q.max_slack > 0.0, "the limits cost some of the task");
}

/// Every method follows its path to the integration tolerance where it can: the planar
/// 3R line (position task) and the Panda-like arm along the shelf (position and
/// orientation), with the QP (explicit Euler of 1 ms) to its discretisation. Near the
/// shelf the QP's velocity damper holds the links back (the path runs within 15 mm of a
/// board): it gives up some of the task there, says so by its slack, and keeps its
/// safety distance.
#[test]
fn every_method_tracks_its_path() {
    let cases = [
        ("designs/planar-3r.yaml", "designs/paths/line-3r.yaml", None),
        (
            "designs/panda-like-7r.yaml",
            "designs/paths/panda-shelf.yaml",
            Some("obstacles/shelf.yaml"),
        ),
    ];
    for (design, file, scene_file) in cases {
        let r = robot(design);
        let home = r.home.clone();
        let p = path(&r, file, &home);
        let scene = scene_file.map(|s| {
            redarm::spec::scene::scene(&[SceneDesc::read(&repo(s)).unwrap()], r.space).unwrap()
        });
        for method in Method::ALL {
            let opts = TrackOptions {
                resolve: Options {
                    method,
                    constraint: Constraint::Optimal {
                        weights: vec![1.0; r.dof()],
                    },
                    ..Options::default()
                },
                ..TrackOptions::default()
            };
            let qp_scene = method == Method::Qp && scene.is_some();
            if qp_scene {
                let held = track(&r, &p, &home, &opts, scene.as_ref()).unwrap();
                assert_eq!(held.status, TrackStatus::Ok);
                assert!(held.max_slack > 1e-4, "the damper is active");
                assert!(held.min_clearance.unwrap() >= opts.resolve.qp.safety - 1e-6);
            }
            let out = track(
                &r,
                &p,
                &home,
                &opts,
                if qp_scene { None } else { scene.as_ref() },
            )
            .unwrap();
            assert_eq!(out.status, TrackStatus::Ok, "{design} {method:?}");
            let tol = if method == Method::Qp { 1e-5 } else { 1e-8 };
            assert!(
                out.max_position_error < tol,
                "{design} {method:?}: {} m",
                out.max_position_error
            );
            assert!(
                out.max_orientation_error < tol,
                "{design} {method:?}: {} rad",
                out.max_orientation_error
            );
            assert!(out.cost > 0.0 && out.cost.is_finite());
            if let Some(c) = out.min_clearance {
                assert!(
                    c > 0.0,
                    "{design} {method:?}: the shelf path is collision-free, clearance {c}"
                );
            }
        }
    }
}

/// `redarm track --json` gives the documented keys, numbers only (no null where a number
/// belongs), and bad path files are refused with their location (exit 2).
#[test]
fn track_cli_json_and_bad_paths() {
    let out = redarm_cmd()
        .args([
            "track",
            repo("designs/planar-3r.yaml").to_str().unwrap(),
            "--path",
            repo("designs/paths/circle-3r.yaml").to_str().unwrap(),
            "--method",
            "extended-jacobian",
            "--objective-weights",
            "0,1,1",
            "--cycles",
            "2",
            "--json",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for k in [
        "status",
        "q_final",
        "cycles",
        "cost",
        "max_tracking_error",
        "min_sigma_min",
        "min_det",
        "limit_violations",
        "trajectory",
    ] {
        assert!(v.get(k).is_some(), "no {k}");
    }
    assert_eq!(v["status"], "ok");
    assert!(
        v.get("min_clearance").is_none(),
        "no obstacles, no clearance (not null)"
    );
    assert!(
        !String::from_utf8_lossy(&out.stdout).contains("null"),
        "no null anywhere"
    );
    assert_eq!(v["cycles"].as_array().unwrap().len(), 2);
    assert!(
        v["cycles"][0]["drift"]
            .as_array()
            .unwrap()
            .iter()
            .all(|d| d.as_f64().unwrap().abs() < 1e-8)
    );
    assert!(v["cycles"][0]["cost"].as_f64().unwrap() > 0.0);
    let d = tempfile::tempdir().unwrap();
    for (text, line, what) in [
        (
            "segments:\n  - { type: line, to: [1, 2], bogus: 1 }\ntiming: { law: quintic, duration: 1 }\n",
            2,
            "bogus",
        ),
        (
            "segments:\n  - { type: line, to: [1, 2, 3, 4] }\ntiming: { law: quintic, duration: 1 }\n",
            2,
            "coordinates",
        ),
        (
            "segments:\n  - { type: line, to: [1, 2] }\ntiming: { law: quintic, duration: 1 }\ncycles: 3\n",
            1,
            "closed path",
        ),
        (
            "segments:\n  - { type: circle, centre: [1.5, 1.0] }\ntiming: { law: quintic, duration: 1 }\n",
            2,
            "turns",
        ),
        (
            "segments:\n  - { type: line, to: [1, 2] }\ntiming: { law: quintic, duration: -1 }\n",
            3,
            "duration",
        ),
    ] {
        let f = d.path().join("bad.yaml");
        std::fs::write(&f, text).unwrap();
        let out = redarm_cmd()
            .args([
                "track",
                repo("designs/planar-3r.yaml").to_str().unwrap(),
                "--path",
                f.to_str().unwrap(),
                "--method",
                "pinv",
            ])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{text}: {err}");
        assert!(err.contains(&format!("bad.yaml:{line}:")), "{text}: {err}");
        assert!(err.contains(what), "{text}: {err}");
    }
}

/// A pose path for the Panda-like arm whose segments end in given orientations: the
/// tool turns by slerp along each segment, and the arm follows position and orientation.
#[test]
fn pose_paths_turn_the_tool() {
    let r = robot("designs/panda-like-7r.yaml");
    let d = tempfile::tempdir().unwrap();
    let f = d.path().join("pose.yaml");
    std::fs::write(
        &f,
        "name: pose\nsegments:\n  - { type: line, to: [0.35, 0.1, 0.45], rpy_deg: [170, 10, 20] }\n  - { type: line, to: [0.32, -0.05, 0.5], rpy_deg: [180, 0, -30] }\ntiming: { law: quintic, duration: 2.0 }\n",
    )
    .unwrap();
    let desc = PathDesc::read(&f).unwrap();
    let home = r.home.clone();
    let p = TaskPath::new(&desc.def, &r, &tool_pose(&r.chain, &home)).unwrap();
    let out = run(&r, &p, &home, Method::Pinv, 1);
    assert!(out.max_position_error < 1e-8 && out.max_orientation_error < 1e-8);
    let end = tool_pose(&r.chain, &out.q_final);
    let want =
        redarm::model::frame::rotation_rpy([180f64.to_radians(), 0.0, (-30f64).to_radians()]);
    assert!((end.rot - want.to_rotation_matrix().matrix()).norm() < 1e-8);
    let mid = tool_pose(&r.chain, &out.samples[out.samples.len() / 4].q);
    assert!(
        (mid.rot - end.rot).norm() > 0.1,
        "the tool turns along the path"
    );
}
