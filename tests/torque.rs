//! Torque-optimal redundancy resolution (seed section 5): the local methods' qualitative
//! result on planar-3r (UNS far below UPI on short moves, unstable on long ones), the
//! global optimum against them at every length, shooting against the direct
//! transcription, the come-to-rest end condition, and the torque QP's limits.

mod common;

use common::{data, redarm_cmd, repo};
use redarm::kinematics::tool_pose;
use redarm::model::Robot;
use redarm::spec::load_robot;
use redarm::spec::path::PathDesc;
use redarm::task::path::TaskPath;
use redarm::torque::{
    TorqueMethod, TorqueOptions, TorqueResult, TorqueStatus, Trouble, solve as run,
};

/// From home (tool at (2, 1)) straight toward (0.5, 2.0), `length` m, rest to rest with a
/// quintic timing law in 1 s: the seed's experiment.
fn line(robot: &Robot, length: f64, dir: &tempfile::TempDir) -> TaskPath {
    let (x0, y0) = (2.0, 1.0);
    let (dx, dy) = (0.5 - x0, 2.0 - y0);
    let d = f64::hypot(dx, dy);
    let to = (x0 + dx * length / d, y0 + dy * length / d);
    let file = dir.path().join(format!("line-{length}.yaml"));
    std::fs::write(
        &file,
        format!(
            "name: line-{length}\nstart: home\nsegments:\n  - {{ type: line, to: [{}, {}] }}\ntiming: {{ law: quintic, duration: 1.0 }}\n",
            to.0, to.1
        ),
    )
    .unwrap();
    let desc = PathDesc::read(&file).unwrap();
    let start = tool_pose(&robot.chain, &robot.home);
    assert!((start.pos.x - x0).abs() < 1e-12 && (start.pos.y - y0).abs() < 1e-12);
    TaskPath::new(&desc.def, robot, &start).unwrap()
}

fn torque(robot: &Robot, path: &TaskPath, method: TorqueMethod, rest: bool) -> TorqueResult {
    let opts = TorqueOptions {
        method,
        come_to_rest: rest,
        ..TorqueOptions::default()
    };
    run(robot, path, &robot.home, &vec![0.0; robot.dof()], &opts).unwrap()
}

fn planar_3r() -> Robot {
    load_robot(&repo("designs/planar-3r.yaml"), None).unwrap()
}

/// Seed section 5.1: on a short move UNS has a far lower integral of tau^2 than UPI, IWPI
/// in between; on a long one UNS blows up (torques, final speed; after links 2 and 3
/// align) while UPI stays bounded. All track the path.
#[test]
fn local_methods_short_and_long_moves() {
    let robot = planar_3r();
    let dir = tempfile::tempdir().unwrap();
    let short = line(&robot, 0.4, &dir);
    let [upi, iwpi, uns, wns] = TorqueMethod::LOCAL.map(|m| torque(&robot, &short, m, false));
    for r in [&upi, &iwpi, &uns, &wns] {
        assert_eq!(r.status, TorqueStatus::Ok, "{:?}: {:?}", r.method, r.events);
        assert!(
            r.max_tracking_error < 1e-8,
            "{:?} tracks: {}",
            r.method,
            r.max_tracking_error
        );
    }
    assert!(
        uns.int_tau2 < 0.3 * upi.int_tau2,
        "UNS {} far below UPI {}",
        uns.int_tau2,
        upi.int_tau2
    );
    assert!(
        uns.int_tau2 < iwpi.int_tau2 && iwpi.int_tau2 < upi.int_tau2,
        "IWPI {} between",
        iwpi.int_tau2
    );
    assert!(
        wns.int_tau2 < iwpi.int_tau2,
        "WNS {} is a null-space method too",
        wns.int_tau2
    );

    let long = line(&robot, 2.2, &dir);
    let upi = torque(&robot, &long, TorqueMethod::Upi, false);
    let uns = torque(&robot, &long, TorqueMethod::Uns, false);
    assert_eq!(upi.status, TorqueStatus::Ok, "{:?}", upi.events);
    assert!(
        upi.peak_tau_ratio < 0.5 && upi.final_qdot < 1.0,
        "UPI bounded: {} {}",
        upi.peak_tau_ratio,
        upi.final_qdot
    );
    assert_eq!(uns.status, TorqueStatus::Unstable);
    let at = uns.unstable_at.expect("the time it blew up");
    assert!(at > 0.5 && at < 1.0, "late in the move: {at}");
    assert!(
        uns.peak_tau_ratio > 10.0 && uns.final_qdot > 10.0 * upi.final_qdot,
        "blow-up: {} {}",
        uns.peak_tau_ratio,
        uns.final_qdot
    );
    let kinds: Vec<Trouble> = uns.events.iter().map(|e| e.kind).collect();
    assert!(
        kinds.contains(&Trouble::Alignment) && kinds.contains(&Trouble::Torque),
        "{kinds:?}"
    );
    let align = uns
        .events
        .iter()
        .find(|e| e.kind == Trouble::Alignment)
        .unwrap();
    assert!(
        align.t < at,
        "the links align ({}) before it blows up ({at})",
        align.t
    );
    assert!(uns.int_tau2 > 50.0 * upi.int_tau2);
}

/// The global optimum is no worse than the best stable local method at every length, and
/// its shooting solution agrees with the direct transcription where it converges.
#[test]
fn global_beats_every_local_method_at_every_length() {
    let robot = planar_3r();
    let dir = tempfile::tempdir().unwrap();
    for length in [0.4, 1.0, 1.8, 2.2] {
        let path = line(&robot, length, &dir);
        let g = torque(&robot, &path, TorqueMethod::Global, false);
        assert_eq!(
            g.status,
            TorqueStatus::Ok,
            "L = {length}: {:?} {:?}",
            g.message,
            g.events
        );
        let info = g.global.as_ref().unwrap();
        let best = info
            .starts
            .iter()
            .filter(|s| s.2 == "ok")
            .map(|s| s.1)
            .fold(f64::INFINITY, f64::min);
        assert!(best.is_finite());
        assert!(
            g.int_tau2 <= best,
            "L = {length}: global {} vs best local {best}",
            g.int_tau2
        );
        assert!(info.transcription_cost <= best);
        assert!(
            g.max_tracking_error < 1e-8,
            "L = {length}: {}",
            g.max_tracking_error
        );
        if info.shooting_converged {
            let gap = (g.int_tau2 - info.transcription_cost).abs() / g.int_tau2;
            assert!(
                gap < 1e-2,
                "L = {length}: shooting {} vs transcription {}",
                g.int_tau2,
                info.transcription_cost
            );
            assert!(info.residual < 1e-6);
        }
        // The cost reported is the integral of the recorded torques.
        let sq = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>();
        let trapezoid: f64 =
            g.t.windows(2)
                .zip(g.tau.windows(2))
                .map(|(t, v)| 0.5 * (t[1] - t[0]) * (sq(&v[0]) + sq(&v[1])))
                .sum();
        assert!(
            (trapezoid - g.int_tau2).abs() < 2e-2 * g.int_tau2,
            "L = {length}: {trapezoid} vs {}",
            g.int_tau2
        );
    }
}

/// Shooting converges on the seed's lengths (multiple shooting on the long ones), and the
/// transcription approaches it from above as its mesh refines.
#[test]
fn shooting_and_transcription_agree() {
    let robot = planar_3r();
    let dir = tempfile::tempdir().unwrap();
    for length in [1.0, 1.8] {
        let path = line(&robot, length, &dir);
        let mut gaps = Vec::new();
        for nodes in [20, 80] {
            let opts = TorqueOptions {
                method: TorqueMethod::Global,
                nodes,
                ..TorqueOptions::default()
            };
            let g = run(&robot, &path, &robot.home, &[0.0; 3], &opts).unwrap();
            let info = g.global.unwrap();
            assert!(info.shooting_converged, "L = {length}, {nodes} nodes");
            gaps.push((info.transcription_cost - g.int_tau2) / g.int_tau2);
        }
        assert!(gaps[1].abs() < 2e-3, "L = {length}: {gaps:?}");
        assert!(
            gaps[1].abs() < gaps[0].abs(),
            "L = {length}: refining closes the gap {gaps:?}"
        );
    }
}

/// The come-to-rest variant ends at rest and pays for it; the free-end optimum does not
/// end at rest.
#[test]
fn come_to_rest_ends_at_rest() {
    let robot = planar_3r();
    let dir = tempfile::tempdir().unwrap();
    let path = line(&robot, 1.0, &dir);
    let free = torque(&robot, &path, TorqueMethod::Global, false);
    let rest = torque(&robot, &path, TorqueMethod::Global, true);
    assert_eq!(rest.status, TorqueStatus::Ok, "{:?}", rest.message);
    assert!(rest.global.as_ref().unwrap().shooting_converged);
    assert!(rest.final_qdot < 1e-6, "at rest: {}", rest.final_qdot);
    assert!(
        free.final_qdot > 0.1,
        "the free end moves on: {}",
        free.final_qdot
    );
    assert!(
        rest.int_tau2 >= free.int_tau2,
        "rest {} vs free {}",
        rest.int_tau2,
        free.int_tau2
    );
}

/// The torque QP never exceeds its torque, speed or position limits, even where they make
/// the path infeasible (then it reports leaving the path); with loose limits it tracks.
#[test]
fn qp_keeps_within_its_limits() {
    let tight = load_robot(&data("planar-3r-tight.yaml"), None).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = line(&tight, 1.8, &dir);
    let r = torque(&tight, &path, TorqueMethod::Qp, false);
    let upi = torque(&tight, &path, TorqueMethod::Upi, false);
    assert!(
        upi.peak_tau_ratio > 1.2,
        "the limits bind: UPI needs {}",
        upi.peak_tau_ratio
    );
    assert!(r.peak_tau_ratio <= 1.0 + 1e-9, "{}", r.peak_tau_ratio);
    for (k, (q, qd)) in r.q.iter().zip(&r.qdot).enumerate() {
        for (i, j) in tight.chain.joints().iter().enumerate() {
            assert!(r.tau[k][i].abs() <= j.limits.effort * (1.0 + 1e-9));
            assert!(
                qd[i].abs() <= j.limits.velocity * (1.0 + 1e-9),
                "t = {}: joint {i} {}",
                r.t[k],
                qd[i]
            );
            assert!(
                q[i] >= j.limits.lower - 1e-9 && q[i] <= j.limits.upper + 1e-9,
                "t = {}: joint {i} {}",
                r.t[k],
                q[i]
            );
        }
    }
    assert_eq!(r.status, TorqueStatus::Unstable);
    assert!(r.events.iter().any(|e| e.kind == Trouble::LeavesPath));

    let robot = planar_3r();
    let path = line(&robot, 1.0, &dir);
    let r = torque(&robot, &path, TorqueMethod::Qp, false);
    assert_eq!(r.status, TorqueStatus::Ok, "{:?}", r.events);
    assert!(r.max_tracking_error < 1e-2, "{}", r.max_tracking_error);
}

/// `redarm torque --json` gives the documented keys; a sweep prints its table.
#[test]
fn cli_json_and_sweep() {
    let out = redarm_cmd()
        .args([
            "torque",
            "designs/planar-3r.yaml",
            "--path",
            "designs/paths/line-3r.yaml",
            "--method",
            "uns",
            "--json",
        ])
        .current_dir(repo(""))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in [
        "status",
        "int_tau2",
        "peak_tau",
        "peak_tau_ratio",
        "final_qdot",
        "unstable_at",
        "max_tracking_error",
    ] {
        assert!(v.get(key).is_some(), "{key} in {v}");
    }
    assert_eq!(v["status"], "ok");
    assert!(v["int_tau2"].as_f64().unwrap() > 0.0);

    let dir = tempfile::tempdir().unwrap();
    let out = redarm_cmd()
        .args([
            "torque",
            "designs/planar-3r.yaml",
            "--path",
            "designs/paths/line-3r.yaml",
            "--method",
            "upi,uns",
            "--sweep",
            "0.4,2.2",
            "--svg",
        ])
        .arg(dir.path())
        .current_dir(repo(""))
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("unstable"), "{text}");
    assert_eq!(
        text.lines()
            .filter(|l| l.trim_start().starts_with("0.400") || l.trim_start().starts_with("2.200"))
            .count(),
        4,
        "{text}"
    );
    assert!(dir.path().join("sweep.svg").exists());
}
