//! Design search beyond one score: the Pareto front with its hypervolume and ties, the
//! NSGA-II search over lengths and layouts together (deterministic, resumable), and the
//! sensitivities with the tolerance analysis.

mod common;

use std::path::{Path, PathBuf};

use assert_cmd::Command;
use common::{repo, run_ok};
use serde_json::Value;

fn study(args: &[&str]) -> Command {
    let mut c = Command::cargo_bin("redarm").unwrap();
    c.arg("study").args(args);
    c
}

fn json(p: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

fn lines(p: &Path) -> Vec<Value> {
    std::fs::read_to_string(p)
        .unwrap()
        .lines()
        .filter_map(|l| serde_json::from_str(l).ok())
        .filter(|r: &Value| r.get("status").is_some())
        .collect()
}

/// A planar study of two lengths, a joint count and the third joint's type, with two
/// Pareto figures and the search.
fn search_study(dir: &Path) -> PathBuf {
    let p = dir.join("search.yaml");
    std::fs::write(
        &p,
        format!(
            "name: search\nbase: {}\nscenes: [{}]\nparameters:\n  - {{ name: l1, type: length, joint: 1, min: 0.6, max: 1.4 }}\n  - {{ name: l2, type: length, joint: 2, min: 0.6, max: 1.4 }}\n  - {{ name: joints, type: joint_count, choices: [2, 3, 4] }}\n  - {{ name: t2, type: joint_type, joint: 2, choices: [revolute, prismatic] }}\nobjective:\n  - {{ figure: w_free, weight: 1.0 }}\npareto:\n  - {{ figure: reach_behind_depth, obstacle: wall, sense: max }}\n  - {{ figure: w_free, sense: max }}\nsampler: {{ type: sobol, count: 4, seed: 2 }}\nevaluation: {{ resolution: 16 }}\npareto_search: {{ population: 8, evaluations: 16, seed: 4 }}\nsensitivity: {{ pareto_points: 2 }}\n",
            repo("designs/planar-3r.yaml").display(),
            repo("obstacles/wall.yaml").display()
        ),
    )
    .unwrap();
    p
}

fn layout(r: &Value) -> (String, String) {
    (
        r["parameters"]["joints"].to_string(),
        r["parameters"]["t2"].to_string(),
    )
}

#[test]
fn the_pareto_search_is_deterministic_resumable_and_reaches_new_layouts() {
    let d = tempfile::tempdir().unwrap();
    let s = search_study(d.path());
    let run = |name: &str, threads: &str, resume: bool| {
        let out = d.path().join(name);
        let mut args = vec![
            s.to_str().unwrap().to_string(),
            "--out".into(),
            out.to_str().unwrap().into(),
            "--threads".into(),
            threads.into(),
        ];
        if resume {
            args.push("--resume".into());
        }
        let a: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = run_ok(&mut study(&a));
        (out, String::from_utf8_lossy(&o.stderr).into_owned())
    };
    let (a, _) = run("a", "1", false);
    let (b, _) = run("b", "2", false);
    let file = |dir: &Path, f: &str| std::fs::read(dir.join(f)).unwrap();
    for f in ["pareto_search.jsonl", "front.json", "sensitivity.json"] {
        assert_eq!(
            file(&a, f),
            file(&b, f),
            "{f} differs between 1 and 2 threads"
        );
    }
    let children = lines(&a.join("pareto_search.jsonl"));
    assert_eq!(children.len(), 16);
    for (k, c) in children.iter().enumerate() {
        assert_eq!(c["index"], format!("nsga-{k}"));
    }
    // Kill the search's record after five children, with a torn sixth line: a resumed
    // run takes the five from it and ends with the same bytes.
    let text = String::from_utf8(file(&b, "pareto_search.jsonl")).unwrap();
    let kept: Vec<&str> = text.lines().take(6).collect();
    let torn = format!("{}\n{{\"index\":\"nsga-5\",\"para", kept.join("\n"));
    std::fs::write(b.join("pareto_search.jsonl"), torn).unwrap();
    let (b, err) = run("b", "2", true);
    assert!(err.contains("5 from an earlier run"), "{err}");
    for f in ["pareto_search.jsonl", "front.json", "sensitivity.json"] {
        assert_eq!(file(&a, f), file(&b, f), "{f} differs after the resume");
    }
    // The children reach a layout (joint count, joint type) that no sample has.
    let samples = lines(&a.join("results.jsonl"));
    let sampled: std::collections::BTreeSet<_> = samples.iter().map(layout).collect();
    let searched: std::collections::BTreeSet<_> = children.iter().map(layout).collect();
    assert!(sampled.len() < 6);
    assert!(
        searched.difference(&sampled).next().is_some(),
        "searched {searched:?}, sampled {sampled:?}"
    );

    // The front: no feasible design of the run dominates a front point, and every
    // feasible design off the front is dominated by one.
    let front = json(&a.join("front.json"));
    let value = |r: &Value| {
        (
            r["figures"]["reach_behind_depth[wall]"].as_f64().unwrap(),
            r["figures"]["w_free"].as_f64().unwrap(),
        )
    };
    let all: Vec<&Value> = samples
        .iter()
        .chain(&children)
        .filter(|r| r["status"] == "ok")
        .collect();
    let points: Vec<(f64, f64)> = front["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            (
                p["values"][0].as_f64().unwrap(),
                p["values"][1].as_f64().unwrap(),
            )
        })
        .collect();
    assert!(!points.is_empty());
    let dominates = |a: (f64, f64), b: (f64, f64)| a.0 >= b.0 && a.1 >= b.1 && a != b;
    for p in &points {
        assert!(!all.iter().any(|r| dominates(value(r), *p)));
    }
    for r in &all {
        let v = value(r);
        assert!(points.iter().any(|p| *p == v || dominates(*p, v)));
    }
    // Its hypervolume against the worst values, by the staircase, and its range.
    let reference = (
        front["reference"][0].as_f64().unwrap(),
        front["reference"][1].as_f64().unwrap(),
    );
    let mut sorted = points.clone();
    sorted.sort_by(|a, b| b.0.total_cmp(&a.0));
    let (mut area, mut top) = (0.0, reference.1);
    for p in &sorted {
        if p.1 > top {
            area += (p.0 - reference.0) * (p.1 - top);
            top = p.1;
        }
    }
    let hv = front["hypervolume"].as_f64().unwrap();
    assert!((hv - area).abs() <= 1e-12 * area.max(1.0), "{hv} vs {area}");
    let range = &front["hypervolume_range"];
    assert!(range[0].as_f64().unwrap() <= hv && hv <= range[1].as_f64().unwrap());
    assert!(front["hypervolume_error"].as_f64().unwrap() > 0.0);

    let report = run_ok(Command::cargo_bin("redarm").unwrap().args([
        "report",
        a.to_str().unwrap(),
        "--out",
        a.join("r.md").to_str().unwrap(),
    ]));
    assert!(report.status.success());
    let md = std::fs::read_to_string(a.join("r.md")).unwrap();
    assert!(md.contains("## Front of every design evaluated") && md.contains("Hypervolume"));
    assert!(md.contains("## Sensitivities") && md.contains("per m of l1"));

    // Two runs compared: the fronts are the same, so each covers all of the other's
    // points and their hypervolumes agree.
    run_ok(Command::cargo_bin("redarm").unwrap().args([
        "compare",
        a.to_str().unwrap(),
        b.to_str().unwrap(),
        "--out",
        a.join("c.md").to_str().unwrap(),
    ]));
    let c = std::fs::read_to_string(a.join("c.md")).unwrap();
    let n = points.len();
    assert!(c.contains("# Fronts compared"), "{c}");
    assert!(
        c.contains(&format!("covers {n} of the {n} points")) && c.contains("(+0.00 %)"),
        "{c}"
    );
}

/// W0 of an arm without limits is pi R^2 with R the sum of its links: its derivative by
/// every length is 2 pi R, and the central differences give it to the figure's error.
#[test]
fn sensitivities_match_the_closed_form_and_the_tolerance_corner_scores_as_predicted() {
    let d = tempfile::tempdir().unwrap();
    let p = d.path().join("w0.yaml");
    std::fs::write(
        &p,
        format!(
            "name: w0\nbase: {}\nscenes: [{}]\nparameters:\n  - {{ name: l1, type: length, joint: 1, min: 0.6, max: 1.4 }}\n  - {{ name: l3, type: length, joint: 3, min: 0.6, max: 1.4 }}\nobjective:\n  - {{ figure: w_free, weight: 1.0 }}\n  - {{ figure: reach_behind_area, obstacle: wall, weight: 2.0 }}\nsampler: {{ type: sobol, count: 4, seed: 1 }}\nevaluation: {{ resolution: 16 }}\noptimiser: {{ particles: 1, evaluations: 4 }}\nsensitivity: {{ step: 0.1, tolerance: 0.01 }}\n",
            repo("designs/planar-3r.yaml").display(),
            repo("obstacles/wall.yaml").display()
        ),
    )
    .unwrap();
    let out = d.path().join("run");
    run_ok(&mut study(&[
        p.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]));
    let s = json(&out.join("sensitivity.json"));
    let at = &s["designs"][0];
    assert_eq!(at["design"], "optimum");
    let l = |k: &str| at["parameters"][k].as_f64().unwrap();
    let r = l("l1") + 1.0 + l("l3");
    let mut checked = 0;
    for p in at["by_parameter"].as_array().unwrap() {
        assert_eq!(p["step"].as_f64().unwrap(), 0.08);
        let w0 = p["derivatives"]
            .as_array()
            .unwrap()
            .iter()
            .find(|x| x["figure"] == "w0")
            .unwrap();
        let (v, e) = (w0["value"].as_f64().unwrap(), w0["error"].as_f64().unwrap());
        let exact = 2.0 * std::f64::consts::PI * r;
        assert!(
            (v - exact).abs() <= e.max(1e-9) && (v - exact).abs() < 1e-3 * exact,
            "{}: {v} ± {e} vs {exact}",
            p["parameter"]
        );
        assert_eq!(w0["unit"], "m^2/m");
        assert!(w0["consistent"].as_bool().unwrap());
        assert!((w0["half_step"].as_f64().unwrap() - exact).abs() < 1e-3 * exact);
        // The score's derivative is the weighted sum of its figures' derivatives.
        let d = |f: &str| {
            p["derivatives"]
                .as_array()
                .unwrap()
                .iter()
                .find(|x| x["figure"] == f)
                .unwrap()["value"]
                .as_f64()
                .unwrap()
        };
        let sum = d("w_free") + 2.0 * d("reach_behind_area[wall]");
        assert!((d("score") - sum).abs() < 1e-9 * sum.abs().max(1.0));
        checked += 1;
    }
    assert_eq!(checked, 2);
    // The tolerance corner: each length 1 cm against the score, predicted to first
    // order and evaluated.
    let t = &at["tolerance"];
    assert_eq!(t["tolerance"].as_f64().unwrap(), 0.01);
    assert!(t["agrees"].as_bool().unwrap(), "{t}");
    let corner = &t["corner"];
    for k in ["l1", "l3"] {
        assert!(((corner[k].as_f64().unwrap() - l(k)).abs() - 0.01).abs() < 1e-12);
    }
    assert!(t["worst_spread"].as_f64().unwrap() > 0.0);
}
