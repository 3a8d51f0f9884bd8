//! Globally optimal redundancy resolution (seed sections 4.2, 4.3): the boundary value
//! problems by shooting, against the pseudo-inverse, a direct transcription and each
//! other, and the three formulations of the optimality condition against each other.

mod common;

use common::{redarm_cmd, repo};
use redarm::kinematics::tool_pose;
use redarm::model::Robot;
use redarm::plan::solve as plan;
use redarm::plan::{Bvp, Formulation, Plan, PlanOptions};
use redarm::spec::load_robot;
use redarm::spec::path::PathDesc;
use redarm::task::path::TaskPath;

fn setup(design: &str, file: &str) -> (Robot, TaskPath) {
    let robot = load_robot(&repo(design), None).unwrap();
    let desc = PathDesc::read(&repo(file)).unwrap();
    let path = TaskPath::new(&desc.def, &robot, &tool_pose(&robot.chain, &robot.home)).unwrap();
    (robot, path)
}

fn solve(robot: &Robot, path: &TaskPath, bvp: Bvp, nodes: usize) -> Plan {
    let opts = PlanOptions {
        bvp,
        transcription_nodes: nodes,
        ..PlanOptions::default()
    };
    plan(robot, path, &robot.home, &opts).unwrap()
}

fn speed(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// planar-3r from home along line-3r (rest to rest): natural <= two-point (end where
/// pinv ends) <= pinv; the acceleration-level solution from rest does not end at rest,
/// the natural one does; every solution tracks the path to 1e-8.
#[test]
fn natural_two_point_and_pinv_on_the_line() {
    let (r3, line) = setup("designs/planar-3r.yaml", "designs/paths/line-3r.yaml");
    let natural = solve(&r3, &line, Bvp::Natural, 0);
    assert!(natural.solutions.len() >= 2, "several stationary motions");
    let pinv_end = natural.pinv.q_end.clone();
    let two = solve(
        &r3,
        &line,
        Bvp::TwoPoint {
            end: redarm::plan::End::At(pinv_end.clone()),
        },
        0,
    );
    assert!(!two.solutions.is_empty());
    let (n, t, p) = (
        natural.solutions[0].cost,
        two.solutions[0].cost,
        natural.pinv_cost,
    );
    assert!(n <= t && t <= p, "natural {n}, two-point {t}, pinv {p}");
    assert!(n < 0.9 * p, "the free ends buy a clear saving: {n} vs {p}");
    for s in natural.solutions.iter().chain(&two.solutions) {
        assert!(
            s.max_position_error < 1e-8,
            "tracking {}",
            s.max_position_error
        );
    }
    // Natural: null-space velocity zero at both ends, so a rest-to-rest path ends at rest.
    for s in &natural.solutions {
        assert!(
            speed(&s.qdot_start) < 1e-9 && speed(&s.qdot_end) < 1e-8,
            "{} / {}",
            speed(&s.qdot_start),
            speed(&s.qdot_end)
        );
    }
    // Two-point: it ends where it was told to.
    let d: f64 = two.solutions[0]
        .q_end
        .iter()
        .zip(&pinv_end)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(d < 1e-7, "end missed by {d}");
    // From rest at home the acceleration-level solution keeps moving at the end.
    let initial = solve(&r3, &line, Bvp::Initial { alpha0: vec![0.0] }, 0);
    let s = &initial.solutions[0];
    assert!(speed(&s.qdot_start) < 1e-12);
    assert!(
        speed(&s.qdot_end) > 1e-2,
        "|qdot(T)| = {}",
        speed(&s.qdot_end)
    );
}

/// circle-3r: periodic solutions exist; the least-cost one is cheaper per cycle than the
/// orbit repeated pinv loops settle into; the direct transcription (started from that
/// pinv orbit, and from the shooting optimum) agrees with the shooting optimum.
#[test]
fn periodic_solutions_beat_the_settled_pinv_orbit() {
    let (r3, circle) = setup("designs/planar-3r.yaml", "designs/paths/circle-3r.yaml");
    let p = solve(&r3, &circle, Bvp::Periodic, 60);
    assert!(!p.solutions.is_empty());
    let best = &p.solutions[0];
    assert!(best.cost < p.pinv_cost, "{} vs {}", best.cost, p.pinv_cost);
    // Periodic: back to the start posture and velocity.
    let dq: f64 = best
        .q_end
        .iter()
        .zip(&best.q_start)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    let dv: f64 = best
        .qdot_end
        .iter()
        .zip(&best.qdot_start)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(dq < 1e-7 && dv < 1e-6, "{dq} {dv}");
    let tc = p.transcription_cost.unwrap();
    assert!(
        (tc - best.cost).abs() < 1e-5 * best.cost,
        "transcription {tc} vs shooting {}",
        best.cost
    );
    let from_pinv = p.transcription_cost_from_pinv.unwrap();
    assert!(
        from_pinv >= best.cost * (1.0 - 1e-5),
        "the transcription from pinv finds nothing cheaper: {from_pinv}"
    );
    // Sorted, least first.
    assert!(p.solutions.windows(2).all(|w| w[0].cost <= w[1].cost));
}

/// The direct, null-space-velocity and reduced (redundancy parameter) forms of the
/// optimality condition give the same motion from the same initial state, to integration
/// tolerance; the null-space-velocity form also for r = 2 (planar 4R).
#[test]
fn the_three_formulations_agree() {
    let (r3, line) = setup("designs/planar-3r.yaml", "designs/paths/line-3r.yaml");
    let run = |robot: &Robot, path: &TaskPath, form: Formulation, alpha0: Vec<f64>| {
        let opts = PlanOptions {
            bvp: Bvp::Initial { alpha0 },
            formulation: form,
            transcription_nodes: 0,
            ..PlanOptions::default()
        };
        plan(robot, path, &robot.home, &opts)
            .unwrap()
            .solutions
            .remove(0)
    };
    let d = run(&r3, &line, Formulation::Direct, vec![0.3]);
    for form in [Formulation::NullspaceVelocity, Formulation::Reduced] {
        let s = run(&r3, &line, form, vec![0.3]);
        let dq: f64 = s
            .q_end
            .iter()
            .zip(&d.q_end)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(dq < 1e-8, "{form:?}: {dq}");
        assert!(
            (s.cost - d.cost).abs() < 1e-8 * d.cost,
            "{form:?}: {} vs {}",
            s.cost,
            d.cost
        );
    }
    let r4 = load_robot(&repo("designs/planar-4r.yaml"), None).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let f = tmp.path().join("l4.yaml");
    std::fs::write(
        &f,
        "segments:\n  - { type: line, to: [0.6, 0.8] }\ntiming: { law: quintic, duration: 1.0 }\n",
    )
    .unwrap();
    let path4 = TaskPath::new(
        &PathDesc::read(&f).unwrap().def,
        &r4,
        &tool_pose(&r4.chain, &r4.home),
    )
    .unwrap();
    let a = run(&r4, &path4, Formulation::Direct, vec![0.2, -0.1]);
    let b = run(&r4, &path4, Formulation::NullspaceVelocity, vec![0.2, -0.1]);
    let dq: f64 = a
        .q_end
        .iter()
        .zip(&b.q_end)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    assert!(dq < 1e-8, "r = 2: {dq}");
    // The reduced form needs r = 1.
    let opts = PlanOptions {
        bvp: Bvp::Initial {
            alpha0: vec![0.0, 0.0],
        },
        formulation: Formulation::Reduced,
        ..PlanOptions::default()
    };
    assert!(plan(&r4, &path4, &r4.home, &opts).is_err());
}

/// `redarm plan --json` gives the documented keys; a periodic problem on an open path
/// is refused.
#[test]
fn plan_cli() {
    let out = redarm_cmd()
        .args([
            "plan",
            repo("designs/planar-3r.yaml").to_str().unwrap(),
            "--path",
            repo("designs/paths/line-3r.yaml").to_str().unwrap(),
            "--bvp",
            "two-point",
            "--scan",
            "8",
            "--nodes",
            "20",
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
    let s = &v["solutions"][0];
    for k in [
        "cost",
        "q_start",
        "qdot_start",
        "q_end",
        "qdot_end",
        "max_tracking_error",
    ] {
        assert!(s.get(k).is_some(), "no {k}");
    }
    assert!(v["pinv_cost"].as_f64().unwrap() >= s["cost"].as_f64().unwrap());
    assert!(v["transcription_cost"].as_f64().is_some());
    // Every root within the scanned range of alpha0 (the shooting polishes inside its
    // brackets).
    let scanned: Vec<f64> = v["landscape"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["alpha0"].as_f64().unwrap())
        .collect();
    let (lo, hi) = scanned
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    for s in v["solutions"].as_array().unwrap() {
        let a = s["alpha0"][0].as_f64().unwrap();
        assert!((lo..=hi).contains(&a), "alpha0 {a} outside [{lo}, {hi}]");
    }
    let out = redarm_cmd()
        .args([
            "plan",
            repo("designs/planar-3r.yaml").to_str().unwrap(),
            "--path",
            repo("designs/paths/line-3r.yaml").to_str().unwrap(),
            "--bvp",
            "periodic",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("closed path"));
}
