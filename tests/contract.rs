//! The JSON contract: what every command prints with `--json` (or, for the per-sample
//! commands, as JSON lines) on the shipped examples, held as snapshots (insta). A change
//! to any key or value shows up as a diff in review (`cargo insta review`, or
//! `INSTA_UPDATE=always cargo test --test contract` to accept it); the README's "JSON
//! schema versions" says what changed between schema versions.
//!
//! The inputs are small (coarse lattices, short motions) so that the whole binary runs in
//! well under a minute; the figures are deterministic for a given build, whatever the
//! thread count.

mod common;

use common::{redarm_cmd, repo};

/// stdout of a successful command run from the repository root, with the checkout's
/// absolute path replaced by `.`.
fn stdout(args: &[&str]) -> String {
    let out = redarm_cmd()
        .args(args)
        .current_dir(repo(""))
        .output()
        .unwrap();
    assert!(
        out.status.code().is_some_and(|c| c <= 1),
        "redarm {}: {}",
        args.join(" "),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).replace(env!("CARGO_MANIFEST_DIR"), ".")
}

/// The document is one JSON value (or one per line) and nothing else.
fn json(args: &[&str]) -> String {
    let text = stdout(args);
    for line in text.lines().filter(|l| l.starts_with('{')) {
        if !line.ends_with('}') {
            // A pretty document: parse it whole below.
            break;
        }
        serde_json::from_str::<serde_json::Value>(line).expect("a JSON line");
    }
    if text.starts_with("{\n") {
        serde_json::from_str::<serde_json::Value>(&text).expect("one JSON document");
    }
    text
}

#[test]
fn kin_and_dyn() {
    insta::assert_snapshot!(
        "kin-planar-3r",
        json(&[
            "kin",
            "designs/planar-3r.yaml",
            "--at",
            "designs/samples/planar-3r.json"
        ])
    );
    insta::assert_snapshot!(
        "kin-panda-urdf",
        json(&[
            "kin",
            "designs/panda-urdf.yaml",
            "--at",
            "designs/samples/panda.json"
        ])
    );
    insta::assert_snapshot!(
        "dyn-planar-3r",
        json(&[
            "dyn",
            "designs/planar-3r.yaml",
            "--at",
            "designs/samples/planar-3r.json"
        ])
    );
}

#[test]
fn ik() {
    insta::assert_snapshot!(
        "ik-ur5-point",
        json(&[
            "ik",
            "designs/ur5-like-6r.yaml",
            "--point",
            "0.4,0.2,0.3",
            "--json"
        ])
    );
    insta::assert_snapshot!(
        "ik-planar-3r",
        json(&[
            "ik",
            "designs/planar-3r.yaml",
            "--point",
            "1.2,0.5",
            "--json"
        ])
    );
    insta::assert_snapshot!(
        "ik-panda-pose",
        json(&[
            "ik",
            "designs/panda-like-7r.yaml",
            "--pose",
            "0.4,0.2,0.5,3.14159,0,0",
            "--json"
        ])
    );
}

#[test]
fn selfmotion() {
    insta::assert_snapshot!(
        "selfmotion-planar-3r-wall",
        json(&[
            "selfmotion",
            "designs/planar-3r.yaml",
            "--point",
            "1.2,0.5",
            "--obstacles",
            "obstacles/wall.yaml",
            "--json"
        ])
    );
    insta::assert_snapshot!(
        "selfmotion-panda-pose",
        json(&[
            "selfmotion",
            "designs/panda-like-7r.yaml",
            "--pose",
            "0.4,0.2,0.5,3.14159,0,0",
            "--json"
        ])
    );
}

#[test]
fn eval() {
    insta::assert_snapshot!(
        "eval-planar-3r-wall",
        json(&[
            "eval",
            "designs/planar-3r.yaml",
            "--obstacles",
            "obstacles/wall.yaml",
            "--resolution",
            "9",
            "--tolerance",
            "none",
            "--json"
        ])
    );
    insta::assert_snapshot!(
        "eval-planar-3r-window-refined",
        json(&[
            "eval",
            "designs/planar-3r.yaml",
            "--obstacles",
            "obstacles/window.yaml",
            "--resolution",
            "9",
            "--tolerance",
            "5%",
            "--max-nodes",
            "17",
            "--json"
        ])
    );
    insta::assert_snapshot!(
        "eval-spatial-4r-table",
        json(&[
            "eval",
            "designs/spatial-4r.yaml",
            "--obstacles",
            "obstacles/table.yaml",
            "--resolution",
            "5",
            "--tolerance",
            "none",
            "--json"
        ])
    );
}

#[test]
fn track() {
    for method in ["pinv", "dls", "nullspace", "wpinv", "extended-jacobian"] {
        insta::assert_snapshot!(
            format!("track-line-3r-{method}"),
            json(&[
                "track",
                "designs/planar-3r.yaml",
                "--path",
                "designs/paths/line-3r.yaml",
                "--method",
                method,
                "--json"
            ])
        );
    }
    insta::assert_snapshot!(
        "track-line-3r-qp-wall",
        json(&[
            "track",
            "designs/planar-3r.yaml",
            "--path",
            "designs/paths/line-3r.yaml",
            "--method",
            "qp",
            "--control-step",
            "0.01",
            "--obstacles",
            "obstacles/wall.yaml",
            "--json"
        ])
    );
    insta::assert_snapshot!(
        "track-circle-3r-cycles",
        json(&[
            "track",
            "designs/planar-3r.yaml",
            "--path",
            "designs/paths/circle-3r.yaml",
            "--method",
            "pinv",
            "--cycles",
            "2",
            "--json"
        ])
    );
}

#[test]
fn plan() {
    insta::assert_snapshot!(
        "plan-line-3r-natural",
        json(&[
            "plan",
            "designs/planar-3r.yaml",
            "--path",
            "designs/paths/line-3r.yaml",
            "--bvp",
            "natural",
            "--scan",
            "8",
            "--nodes",
            "20",
            "--json"
        ])
    );
    insta::assert_snapshot!(
        "plan-circle-3r-periodic",
        json(&[
            "plan",
            "designs/planar-3r.yaml",
            "--path",
            "designs/paths/circle-3r.yaml",
            "--bvp",
            "periodic",
            "--scan",
            "8",
            "--nodes",
            "20",
            "--json"
        ])
    );
}

#[test]
fn torque() {
    for method in ["upi", "iwpi", "uns", "wns", "qp"] {
        insta::assert_snapshot!(
            format!("torque-line-3r-{method}"),
            json(&[
                "torque",
                "designs/planar-3r.yaml",
                "--path",
                "designs/paths/line-3r.yaml",
                "--method",
                method,
                "--json"
            ])
        );
    }
    insta::assert_snapshot!(
        "torque-sweep",
        json(&[
            "torque",
            "designs/planar-3r.yaml",
            "--path",
            "designs/paths/line-3r.yaml",
            "--sweep",
            "0.4,1.0",
            "--method",
            "upi,uns",
            "--json"
        ])
    );
}

#[test]
fn torque_global() {
    insta::assert_snapshot!(
        "torque-line-3r-global",
        json(&[
            "torque",
            "designs/planar-3r.yaml",
            "--path",
            "designs/paths/line-3r.yaml",
            "--method",
            "global",
            "--nodes",
            "12",
            "--json"
        ])
    );
}

#[test]
fn study_summary_and_rows() {
    // Copies beside the study, named relatively: the study's fingerprint hashes its
    // text, which must not depend on where the checkout is.
    let dir = tempfile::tempdir().unwrap();
    for f in ["designs/planar-3r.yaml", "obstacles/wall.yaml"] {
        std::fs::create_dir_all(dir.path().join(f).parent().unwrap()).unwrap();
        std::fs::copy(repo(f), dir.path().join(f)).unwrap();
    }
    let study = dir.path().join("small.yaml");
    std::fs::write(
        &study,
        "name: small\nbase: designs/planar-3r.yaml\nscenes: [obstacles/wall.yaml]\nparameters:\n  - { name: l1, type: length, joint: 1, min: 0.6, max: 1.4 }\n  - { name: t3, type: joint_type, joint: 3, choices: [revolute, prismatic] }\nobjective:\n  - { figure: w_free, weight: 1.0 }\n  - { figure: reach_behind_area, obstacle: wall, weight: 2.0 }\npareto:\n  - { figure: w_free, sense: max }\n  - { figure: excluded, sense: min }\nconstraints: { total_length: { max: 3.4 } }\nsampler: { type: sobol, count: 4, seed: 3 }\nevaluation: { resolution: 9, tolerance: none }\n",
    )
    .unwrap();
    let out = dir.path().join("run");
    let s = study.to_str().unwrap();
    let o = out.to_str().unwrap();
    let summary = json(&["study", s, "--out", o, "--json"]).replace(o, "RUN");
    insta::assert_snapshot!("study-summary", summary);
    let rows = std::fs::read_to_string(out.join("results.jsonl")).unwrap();
    insta::assert_snapshot!("study-results", rows);
}

#[test]
fn schema() {
    insta::assert_snapshot!("schema", json(&["schema"]));
}

/// `bench --json`: the timings differ from run to run, the keys do not.
#[test]
fn bench_keys() {
    let text = stdout(&[
        "bench",
        "designs/planar-3r.yaml",
        "--json",
        "--seconds",
        "0.01",
    ]);
    let doc: serde_json::Value = serde_json::from_str(&text).unwrap();
    fn keys(v: &serde_json::Value, prefix: &str, out: &mut Vec<String>) {
        if let serde_json::Value::Object(m) = v {
            for (k, v) in m {
                let p = format!("{prefix}{k}");
                out.push(p.clone());
                keys(v, &format!("{p}."), out);
            }
        }
    }
    let mut all = Vec::new();
    keys(&doc, "", &mut all);
    insta::assert_snapshot!("bench-keys", all.join("\n"));
}
