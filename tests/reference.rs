//! Agreement with the Pinocchio reference values (tests/data, copied from the shared
//! reference set) to 1e-9: tool pose, joint frames, Jacobian, drift acceleration, RNEA
//! torques, inertia matrix and gravity torques, for every chain and robot.

mod common;

use common::*;
use nalgebra::DMatrix;
use redarm::dynamics::{CrbaScratch, RneaScratch, inertia_matrix, rnea};
use redarm::kinematics::{drift_acceleration, jacobian, joint_frame};
use redarm::model::Frame;
use redarm::spec::load_robot;

const TOL: f64 = 1e-9;

#[test]
fn kinematics_and_dynamics_match_pinocchio() {
    let mut checked = 0;
    for (urdf, json) in reference_files() {
        let reference = read_json(&json);
        let tip = reference["tool_frame"].as_str().unwrap();
        let robot = load_robot(&urdf, Some(tip)).unwrap();
        let n = robot.dof();
        assert_eq!(
            n as u64,
            reference["dof"].as_u64().unwrap(),
            "{}",
            json.display()
        );
        assert_eq!(
            robot.gravity.as_slice(),
            vec_of(&reference["gravity"]).as_slice()
        );
        let mut frames = vec![Frame::IDENTITY; n];
        let mut jac = nalgebra::Matrix6xX::zeros(n);
        let mut rs = RneaScratch::new(&robot.chain);
        let mut cs = CrbaScratch::new(&robot.chain);
        let mut h = DMatrix::zeros(n, n);
        let mut tau = vec![0.0; n];
        let zeros = vec![0.0; n];
        for (k, s) in reference["samples"].as_array().unwrap().iter().enumerate() {
            let (q, v, a) = (vec_of(&s["q"]), vec_of(&s["v"]), vec_of(&s["a"]));
            let what = |key: &str| format!("{} sample {k}: {key}", json.display());
            let tool = jacobian(&robot.chain, &q, &mut frames, &mut jac);
            let pose: Vec<f64> = tool.to_rows().iter().flatten().copied().collect();
            assert!(
                max_abs_diff(&pose, &flat(&s["tool_pose"])) < TOL,
                "{}",
                what("tool_pose")
            );
            let jf: Vec<f64> = frames
                .iter()
                .enumerate()
                .flat_map(|(i, g)| {
                    joint_frame(&robot.chain, i, g)
                        .to_rows()
                        .into_iter()
                        .flatten()
                })
                .collect();
            assert!(
                max_abs_diff(&jf, &flat(&s["joint_frames"])) < TOL,
                "{}",
                what("joint_frames")
            );
            let j_rows: Vec<f64> = (0..6)
                .flat_map(|r| (0..n).map(move |c| (r, c)))
                .map(|(r, c)| jac[(r, c)])
                .collect();
            assert!(
                max_abs_diff(&j_rows, &flat(&s["jacobian_world"])) < TOL,
                "{}",
                what("jacobian")
            );
            let drift = drift_acceleration(&robot.chain, &q, &v, &mut frames);
            assert!(
                max_abs_diff(drift.as_slice(), &flat(&s["drift_acceleration_world"])) < TOL,
                "{}",
                what("drift")
            );
            rnea(&robot.chain, &robot.gravity, &q, &v, &a, &mut rs, &mut tau);
            assert!(
                max_abs_diff(&tau, &flat(&s["tau"])) < TOL,
                "{}",
                what("tau")
            );
            inertia_matrix(&robot.chain, &q, &mut cs, &mut h);
            let h_rows: Vec<f64> = (0..n)
                .flat_map(|r| (0..n).map(move |c| (r, c)))
                .map(|(r, c)| h[(r, c)])
                .collect();
            assert!(
                max_abs_diff(&h_rows, &flat(&s["inertia"])) < TOL,
                "{}",
                what("inertia")
            );
            rnea(
                &robot.chain,
                &robot.gravity,
                &q,
                &zeros,
                &zeros,
                &mut rs,
                &mut tau,
            );
            assert!(
                max_abs_diff(&tau, &flat(&s["gravity_torque"])) < TOL,
                "{}",
                what("gravity")
            );
            checked += 1;
        }
    }
    assert!(checked >= 140, "only {checked} samples checked");
}

/// The same agreement through the command line: `redarm kin` and `redarm dyn` print one
/// JSON line per sample with the reference keys.
#[test]
fn kin_and_dyn_commands_match_pinocchio() {
    for (urdf, json) in reference_files() {
        let reference = read_json(&json);
        let tip = reference["tool_frame"].as_str().unwrap();
        let samples = reference["samples"].as_array().unwrap();
        for (command, keys) in [
            (
                "kin",
                &[
                    "tool_pose",
                    "joint_frames",
                    "jacobian_world",
                    "drift_acceleration_world",
                ][..],
            ),
            ("dyn", &["tau", "inertia", "gravity_torque"][..]),
        ] {
            let out = run_ok(assert_cmd::Command::cargo_bin("redarm").unwrap().args([
                command,
                urdf.to_str().unwrap(),
                "--tip",
                tip,
                "--at",
                json.to_str().unwrap(),
            ]));
            let lines: Vec<serde_json::Value> = String::from_utf8(out.stdout)
                .unwrap()
                .lines()
                .map(|l| serde_json::from_str(l).unwrap())
                .collect();
            assert_eq!(lines.len(), samples.len());
            for (line, s) in lines.iter().zip(samples) {
                for key in keys {
                    let d = max_abs_diff(&flat(&line[*key]), &flat(&s[*key]));
                    assert!(d < TOL, "{command} {} {key}: {d:e}", json.display());
                }
            }
        }
    }
}

/// The kernels' fast path for quarter-turn placements (`AlignedJoint::axes`) is the one
/// the Panda takes at every joint, so the agreement above covers it; the UR5 URDF's
/// `1.57079632679` is 4.9e-12 rad short of a quarter turn, and those joints stay general
/// (the other path).
#[test]
fn the_reference_arms_take_both_placement_paths() {
    let mut seen = Vec::new();
    for (urdf, json) in reference_files() {
        let reference = read_json(&json);
        let robot = load_robot(&urdf, Some(reference["tool_frame"].as_str().unwrap())).unwrap();
        let joints = robot.chain.aligned();
        for joint in joints {
            if let Some(axes) = joint.axes {
                assert_eq!(axes.matrix(), joint.placement.rot);
            }
        }
        let name = urdf.file_name().unwrap().to_string_lossy().into_owned();
        seen.push((
            name,
            joints.iter().filter(|j| j.axes.is_some()).count(),
            joints.len(),
        ));
    }
    seen.sort();
    let of = |n: &str| seen.iter().find(|s| s.0 == n).map(|s| (s.1, s.2));
    assert_eq!(of("panda.urdf"), Some((7, 7)), "{seen:?}");
    let (ur5_axes, ur5_all) = of("ur5.urdf").unwrap();
    assert!(ur5_axes < ur5_all, "{seen:?}");
}
