//! Shared helpers for the integration tests: the reference data shipped in tests/data.
#![allow(dead_code)]

pub mod mesh;

use std::path::{Path, PathBuf};

use std::sync::OnceLock;

use redarm::model::Robot;
use redarm::spec::load_robot;
use serde_json::Value;

pub fn data(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(rel)
}

pub fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

/// Every reference (URDF, JSON) pair.
pub fn reference_files() -> Vec<(PathBuf, PathBuf)> {
    let mut out = Vec::new();
    for dir in ["chains", "robots"] {
        let mut entries: Vec<_> = std::fs::read_dir(data(dir))
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "json"))
            .collect();
        entries.sort();
        for json in entries {
            out.push((json.with_extension("urdf"), json));
        }
    }
    assert!(out.len() >= 14, "reference data missing");
    out
}

pub fn read_json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

pub fn vec_of(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// Row-major flattening of nested arrays.
pub fn flat(v: &Value) -> Vec<f64> {
    match v {
        Value::Array(a) => a.iter().flat_map(flat).collect(),
        Value::Number(n) => vec![n.as_f64().unwrap()],
        other => panic!("not numeric: {other}"),
    }
}

pub fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len(), "length mismatch");
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// Every reference robot, loaded once per test binary (to its reference tool frame).
pub fn reference_robots() -> &'static Vec<Robot> {
    static ROBOTS: OnceLock<Vec<Robot>> = OnceLock::new();
    ROBOTS.get_or_init(|| {
        reference_files()
            .iter()
            .map(|(urdf, json)| {
                let tip = read_json(json)["tool_frame"].as_str().unwrap().to_string();
                load_robot(urdf, Some(&tip)).unwrap()
            })
            .collect()
    })
}

/// Run a prepared command, assert it succeeded (showing its stderr otherwise) and return
/// its output.
pub fn run_ok(cmd: &mut assert_cmd::Command) -> std::process::Output {
    let out = cmd.output().unwrap();
    assert!(
        out.status.success(),
        "{:?}: {}",
        cmd,
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// The redarm binary as a command.
#[allow(dead_code)]
pub fn redarm_cmd() -> assert_cmd::Command {
    assert_cmd::Command::cargo_bin("redarm").unwrap()
}

/// A spatial 3R for a position task (a waist about z, shoulder and elbow about y, with
/// limits): no redundancy, so that its evaluation is cheap.
pub const SPATIAL_3R: &str = "name: spatial-3r
spatial:
  joints:
    - { name: waist, origin: { xyz: [0, 0, 0.3] }, axis: [0, 0, 1], radius: 0.03 }
    - { name: shoulder, axis: [0, 1, 0], radius: 0.03, limits: { lower: -2.1, upper: 2.1 } }
    - { name: elbow, origin: { xyz: [0.35, 0, 0] }, axis: [0, 1, 0], radius: 0.025, limits: { lower: -2.6, upper: 2.6 } }
  tool: { xyz: [0.30, 0, 0] }
task: { type: position }
";

/// A block in front of [`SPATIAL_3R`].
pub const BLOCK: &str = "name: block
spatial:
  - name: block
    shape: { type: box, size: [0.2, 0.4, 0.3] }
    pose: { xyz: [0.45, 0.0, 0.3] }
";

/// A study of two link radii of [`SPATIAL_3R`] by [`BLOCK`] at 9 nodes per axis, written
/// into `dir` as `radii.yaml` beside `arm.yaml` and `block.yaml`.
pub fn write_radii_study(dir: &std::path::Path) {
    std::fs::write(dir.join("arm.yaml"), SPATIAL_3R).unwrap();
    std::fs::write(dir.join("block.yaml"), BLOCK).unwrap();
    std::fs::write(
        dir.join("radii.yaml"),
        "name: radii
base: arm.yaml
scenes: [block.yaml]
parameters:
  - { name: radius, type: radius, min: 0.02, max: 0.04 }
objective:
  - { figure: w_free, weight: 1.0 }
sampler: { type: grid, levels: 2 }
evaluation: { resolution: 9, tolerance: none }
",
    )
    .unwrap();
}
