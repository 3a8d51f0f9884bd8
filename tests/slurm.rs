//! The cluster path: a study run as a 4-task Slurm job array plus `merge` equals a
//! single-process run byte for byte. Needs a running Slurm cluster, so it is ignored by
//! a plain `cargo test`; `.ci/run` starts a one-node cluster (`.ci/slurm-up`) and runs it
//! with `cargo test --test slurm -- --ignored`.

mod common;

use std::process::Command;

use common::repo;

#[test]
#[ignore = "needs a Slurm cluster: .ci/run starts one and runs this with --ignored"]
fn study_as_a_slurm_job_array_equals_a_single_run() {
    let d = tempfile::tempdir().unwrap();
    let study = d.path().join("study.yaml");
    std::fs::write(
        &study,
        format!(
            "name: array\nbase: {}\nscenes: [{}]\nparameters:\n  - {{ name: l1, type: length, joint: 1, min: 0.6, max: 1.4 }}\n  - {{ name: l2, type: length, joint: 2, min: 0.6, max: 1.4 }}\nobjective:\n  - {{ figure: w_free, weight: 1.0 }}\nsampler: {{ type: sobol, count: 10, seed: 5 }}\nevaluation: {{ resolution: 16 }}\n",
            repo("designs/planar-3r.yaml").display(),
            repo("obstacles/wall.yaml").display()
        ),
    )
    .unwrap();
    let bin = assert_cmd::cargo::cargo_bin("redarm");
    let single = d.path().join("single");
    let ok = Command::new(&bin)
        .args([
            "study",
            study.to_str().unwrap(),
            "--out",
            single.to_str().unwrap(),
        ])
        .status()
        .unwrap();
    assert!(ok.success());
    let array = d.path().join("array");
    let wrap = format!(
        "{} study {} --out {} --shard /4 --threads 1",
        bin.display(),
        study.display(),
        array.display()
    );
    let out = Command::new("sbatch")
        .args([
            "--array=1-4",
            "--wait",
            "--output",
            d.path().join("slurm-%A_%a.out").to_str().unwrap(),
            "--wrap",
            &wrap,
        ])
        .output()
        .expect("sbatch runs");
    assert!(
        out.status.success(),
        "sbatch: {}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    for k in 1..=4 {
        assert!(
            array.join(format!("shard-{k}-of-4/results.jsonl")).exists(),
            "shard {k} did not finish"
        );
    }
    let merged = Command::new(&bin)
        .arg("merge")
        .arg(&array)
        .status()
        .unwrap();
    assert!(merged.success());
    for f in ["results.jsonl", "results.csv"] {
        assert_eq!(
            std::fs::read(single.join(f)).unwrap(),
            std::fs::read(array.join(f)).unwrap(),
            "{f} differs from the single run"
        );
    }
}
