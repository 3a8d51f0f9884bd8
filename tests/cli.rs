//! The command line: schema, check over the shipped designs, bench --json, kin on a design.

mod common;

use assert_cmd::Command;
use common::{repo, run_ok};

fn redarm() -> Command {
    Command::cargo_bin("redarm").unwrap()
}

#[test]
fn schema_is_json_schema_of_the_design_file() {
    let out = redarm().arg("schema").output().unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["title"], "DesignFile");
    for key in [
        "planar",
        "spatial",
        "urdf",
        "home_deg",
        "task",
        "characteristic_length",
    ] {
        assert!(v["properties"].get(key).is_some(), "schema lacks {key}");
    }
    assert_eq!(
        v["additionalProperties"], false,
        "unknown fields must be refused"
    );
}

#[test]
fn check_passes_every_shipped_design() {
    let mut designs: Vec<_> = std::fs::read_dir(repo("designs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "yaml"))
        .collect();
    designs.sort();
    assert!(designs.len() >= 5);
    let out = redarm().arg("check").args(&designs).output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.contains(&format!("{} passed, 0 failed", designs.len())),
        "{stdout}"
    );
}

#[test]
fn bench_json_prints_only_json_with_every_kernel() {
    let out = redarm()
        .args([
            "bench",
            repo("designs/planar-3r.yaml").to_str().unwrap(),
            "--json",
            "--seconds",
            "0.02",
        ])
        .output()
        .unwrap();
    assert!(out.status.success());
    let v: serde_json::Value =
        serde_json::from_slice(&out.stdout).expect("stdout is one JSON document");
    for k in ["baseline_naive_fk", "fk", "jacobian", "rnea", "crba"] {
        let ns = v["kernels"][k]["ns"].as_f64().unwrap();
        assert!(ns > 0.0 && ns.is_finite(), "{k}: {ns}");
        assert!(v["kernels"][k]["ratio_to_baseline"].as_f64().unwrap() > 0.0);
    }
    assert_eq!(v["dof"], 3);
}

#[test]
fn kin_on_a_planar_design_reports_task_measures() {
    let dir = tempfile::tempdir().unwrap();
    let samples = dir.path().join("s.json");
    std::fs::write(&samples, r#"[{"q": [0, 1.5707963267948966, -1.5707963267948966], "v": [1, 0, 0]}, {"q": [0, 0, 0]}]"#).unwrap();
    let out = run_ok(redarm().args([
        "kin",
        repo("designs/planar-3r.yaml").to_str().unwrap(),
        "--at",
        samples.to_str().unwrap(),
    ]));
    let lines: Vec<serde_json::Value> = String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 2);
    let home = &lines[0];
    let pose = common::flat(&home["tool_pose"]);
    assert!((pose[3] - 2.0).abs() < 1e-12 && (pose[7] - 1.0).abs() < 1e-12);
    assert_eq!(home["task"]["jacobian"].as_array().unwrap().len(), 2);
    assert_eq!(home["task"]["rank"], 2);
    // Turning the whole arm at 1 rad/s about the base: centripetal acceleration -p.
    let drift = common::flat(&home["drift_acceleration_world"]);
    assert!((drift[0] + 2.0).abs() < 1e-12 && (drift[1] + 1.0).abs() < 1e-12);
    // Stretched: singular, condition reported as null (infinite).
    let stretched = &lines[1];
    assert_eq!(stretched["task"]["rank"], 1);
    assert!(stretched["task"]["condition"].is_null());
    assert!(stretched.get("drift_acceleration_world").is_none());
}

#[test]
fn usage_errors_exit_2() {
    let out = redarm().args(["kin"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let out = redarm().args(["frobnicate"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
}
