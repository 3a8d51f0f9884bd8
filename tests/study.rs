//! Studies: determinism over threads, shards and merge, resume after SIGKILL.

mod common;

use std::path::{Path, PathBuf};
use std::time::Duration;

use assert_cmd::Command;
use common::{repo, run_ok};

/// A small study (12 designs on a coarse grid) written next to `dir`.
fn small_study(dir: &Path, count: usize) -> PathBuf {
    let p = dir.join("study.yaml");
    std::fs::write(
        &p,
        format!(
            "name: small\nbase: {}\nscenes: [{}]\nparameters:\n  - {{ name: l1, type: length, joint: 1, min: 0.6, max: 1.4 }}\n  - {{ name: l3, type: length, joint: 3, min: 0.6, max: 1.4 }}\n  - {{ name: t3, type: joint_type, joint: 3, choices: [revolute, prismatic] }}\nobjective:\n  - {{ figure: w_free, weight: 1.0 }}\n  - {{ figure: reach_behind_area, obstacle: wall, weight: 2.0 }}\nconstraints: {{ total_length: {{ max: 3.4 }} }}\nsampler: {{ type: latin_hypercube, count: {count}, seed: 3 }}\nevaluation: {{ resolution: 20 }}\n",
            repo("designs/planar-3r.yaml").display(),
            repo("obstacles/wall.yaml").display()
        ),
    )
    .unwrap();
    p
}

/// [`small_study`] with an `optimiser` block (its flow-mapping body, e.g.
/// `particles: 1, evaluations: 6`).
fn small_study_with_optimiser(dir: &Path, count: usize, optimiser: &str) -> PathBuf {
    let s = small_study(dir, count);
    let mut text = std::fs::read_to_string(&s).unwrap();
    // The sensitivities have their own tests (tests/design_search.rs).
    text.push_str(&format!(
        "optimiser: {{ {optimiser} }}\nsensitivity: {{ enabled: false }}\n"
    ));
    std::fs::write(&s, text).unwrap();
    s
}

fn study(args: &[&str]) -> Command {
    let mut c = Command::cargo_bin("redarm").unwrap();
    c.arg("study").args(args);
    c
}

fn results(dir: &Path) -> (Vec<u8>, Vec<u8>) {
    (
        std::fs::read(dir.join("results.jsonl")).unwrap(),
        std::fs::read(dir.join("results.csv")).unwrap(),
    )
}

#[test]
fn same_results_for_one_and_two_threads() {
    let d = tempfile::tempdir().unwrap();
    let s = small_study(d.path(), 12);
    let (a, b) = (d.path().join("a"), d.path().join("b"));
    run_ok(&mut study(&[
        s.to_str().unwrap(),
        "--out",
        a.to_str().unwrap(),
        "--threads",
        "1",
    ]));
    run_ok(&mut study(&[
        s.to_str().unwrap(),
        "--out",
        b.to_str().unwrap(),
        "--threads",
        "2",
    ]));
    assert_eq!(results(&a), results(&b));
    let text = String::from_utf8(results(&a).0).unwrap();
    assert_eq!(text.lines().count(), 13, "a header and one row per design");
    assert!(text.contains("\"status\":\"ok\""));
}

/// Shards run by hand, out of order, merge into the single-process results byte for
/// byte; a missing shard makes merge fail and say which.
#[test]
fn shards_merge_to_the_single_run() {
    let d = tempfile::tempdir().unwrap();
    let s = small_study(d.path(), 12);
    let single = d.path().join("single");
    run_ok(&mut study(&[
        s.to_str().unwrap(),
        "--out",
        single.to_str().unwrap(),
    ]));
    let sharded = d.path().join("sharded");
    for k in ["3/3", "1/3"] {
        run_ok(&mut study(&[
            s.to_str().unwrap(),
            "--out",
            sharded.to_str().unwrap(),
            "--shard",
            k,
        ]));
    }
    let out = Command::cargo_bin("redarm")
        .unwrap()
        .arg("merge")
        .arg(&sharded)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("shards [2] of 3 are missing"), "{err}");
    // K from the Slurm array index.
    run_ok(
        study(&[
            s.to_str().unwrap(),
            "--out",
            sharded.to_str().unwrap(),
            "--shard",
            "/3",
        ])
        .env("SLURM_ARRAY_TASK_ID", "2"),
    );
    run_ok(
        Command::cargo_bin("redarm")
            .unwrap()
            .arg("merge")
            .arg(&sharded),
    );
    assert_eq!(results(&single), results(&sharded));
}

/// Killed with SIGKILL at several points and resumed each time, a study ends with the
/// results of an uninterrupted run; a torn last journal line is cut off, not duplicated.
#[test]
fn resumes_after_sigkill_without_losing_or_duplicating_rows() {
    let d = tempfile::tempdir().unwrap();
    let s = small_study(d.path(), 32);
    let clean = d.path().join("clean");
    run_ok(&mut study(&[
        s.to_str().unwrap(),
        "--out",
        clean.to_str().unwrap(),
    ]));
    let killed = d.path().join("killed");
    let bin = assert_cmd::cargo::cargo_bin("redarm");
    let mut kills = 0;
    for delay_ms in [150u64, 300, 450, 600, 900] {
        let mut child = std::process::Command::new(&bin)
            .args([
                "study",
                s.to_str().unwrap(),
                "--out",
                killed.to_str().unwrap(),
                "--resume",
                "--threads",
                "1",
            ])
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_millis(delay_ms));
        if child.try_wait().unwrap().is_none() {
            child.kill().unwrap(); // SIGKILL on Unix
            kills += 1;
        }
        child.wait().unwrap();
        if killed.join("results.jsonl").exists() {
            break;
        }
        // Simulate a kill in the middle of writing a row.
        let journal = killed.join("journal.jsonl");
        if journal.exists() {
            let mut f = std::fs::OpenOptions::new()
                .append(true)
                .open(&journal)
                .unwrap();
            std::io::Write::write_all(&mut f, b"{\"index\":3,\"parame").unwrap();
        }
    }
    assert!(
        kills >= 1,
        "the study finished before any kill: make it longer"
    );
    run_ok(&mut study(&[
        s.to_str().unwrap(),
        "--out",
        killed.to_str().unwrap(),
        "--resume",
    ]));
    assert_eq!(results(&clean), results(&killed));
    // Without --resume an existing run is not overwritten.
    let out = study(&[s.to_str().unwrap(), "--out", killed.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("pass --resume"));
}

/// `--report` writes Markdown and HTML with the ranking, the Pareto front and plots, and
/// maps of the best designs; `redarm report` renders the same from results alone.
#[test]
fn reports_rank_designs_and_plot_them() {
    let d = tempfile::tempdir().unwrap();
    let s = small_study(d.path(), 8);
    let text = std::fs::read_to_string(&s).unwrap().replace(
        "constraints:",
        "pareto:\n  - { figure: w_free, sense: max }\n  - { figure: singular_interior, sense: min }\nconstraints:",
    );
    std::fs::write(&s, text).unwrap();
    let out = d.path().join("out");
    run_ok(&mut study(&[
        s.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--report",
    ]));
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    for part in [
        "# Study `small`",
        "## Ranking",
        "## Pareto front",
        "report-0-pareto.svg",
        "best-1-design-",
    ] {
        assert!(md.contains(part), "report lacks {part}");
    }
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    // The ranking and the Pareto front are both sortable tables.
    assert!(
        html.starts_with("<!doctype html>")
            && html.contains("<table class=\"sortable\" id=\"rank0\">")
            && html.contains("<table class=\"sortable\" id=\"front0\">")
    );
    for img in md.lines().filter_map(|l| {
        l.strip_prefix("![")
            .and_then(|r| r.split_once("]("))
            .map(|(_, f)| f.trim_end_matches(')'))
    }) {
        assert!(out.join(img).exists(), "{img} is linked but missing");
    }
    let again = d.path().join("again.md");
    run_ok(Command::cargo_bin("redarm").unwrap().args([
        "report",
        out.join("results.jsonl").to_str().unwrap(),
        "--out",
        again.to_str().unwrap(),
    ]));
    assert!(
        std::fs::read_to_string(&again)
            .unwrap()
            .contains("## Ranking")
    );
}

/// The optimiser searches from the best sampled design first (its first candidate is
/// that design, scoring what the sample scored), finds a candidate that scores more than
/// every sample, spends no more than its budget, and gives the same result for 1 and 2
/// threads.
#[test]
fn optimiser_improves_on_the_samples_deterministically() {
    let d = tempfile::tempdir().unwrap();
    let s = small_study_with_optimiser(
        d.path(),
        6,
        "particles: 2, iterations: 100, evaluations: 30",
    );
    let run = |name: &str, threads: &str| {
        let out = d.path().join(name);
        run_ok(&mut study(&[
            s.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--threads",
            threads,
        ]));
        let doc: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("optimum.json")).unwrap())
                .unwrap();
        let rows = |f: &str| -> Vec<serde_json::Value> {
            std::fs::read_to_string(out.join(f))
                .unwrap()
                .lines()
                .filter_map(|l| serde_json::from_str(l).ok())
                .filter(|r: &serde_json::Value| r.get("status").is_some())
                .collect()
        };
        (doc, rows("results.jsonl"), rows("optimiser.jsonl"))
    };
    let (a, sampled, history) = run("a", "1");
    let (b, _, history_b) = run("b", "2");
    assert_eq!(a, b);
    assert_eq!(history, history_b);
    let best = sampled
        .iter()
        .filter(|r| r["status"] == "ok")
        .max_by(|x, y| {
            x["score"]
                .as_f64()
                .unwrap()
                .total_cmp(&y["score"].as_f64().unwrap())
        })
        .unwrap();
    assert_eq!(a["from_design"], best["index"]);
    assert_eq!(history[0]["parameters"], best["parameters"]);
    assert_eq!(history[0]["score"], best["score"]);
    assert!(history.len() <= 30 && a["evaluations"].as_u64().unwrap() as usize == history.len());
    let searched = history
        .iter()
        .filter(|r| r["status"] == "ok")
        .map(|r| r["score"].as_f64().unwrap())
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(
        searched > best["score"].as_f64().unwrap(),
        "the search found nothing better than its start: {searched} vs {}",
        best["score"]
    );
}

/// Axis layouts as discrete choices on a spatial origin/axis design: every layout is
/// evaluated, and turning elbow and wrist about the link direction (x, x) reaches less
/// than the planar-like (y, y) layout.
#[test]
fn axis_layouts_are_study_parameters() {
    let d = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(repo("designs/study-spatial-axes.yaml"))
        .unwrap()
        .replace(
            "base: spatial-4r.yaml",
            &format!("base: {}", repo("designs/spatial-4r.yaml").display()),
        )
        .replace(
            "scenes: [../obstacles/table.yaml]",
            &format!("scenes: [{}]", repo("obstacles/table.yaml").display()),
        )
        // The layouts alone (one radius) on a coarse lattice: the claim is about axes.
        .replace(
            "  - { name: radius, type: radius, min: 0.02, max: 0.05 }\n",
            "",
        )
        .replace(
            "resolution: 13, tolerance: 5%",
            "resolution: 7, tolerance: none",
        );
    let s = d.path().join("axes.yaml");
    std::fs::write(&s, text).unwrap();
    let out = d.path().join("out");
    run_ok(&mut study(&[
        s.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]));
    let rows: Vec<serde_json::Value> = std::fs::read_to_string(out.join("results.jsonl"))
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(rows.len(), 9, "3 x 3 layouts");
    assert!(rows.iter().all(|r| r["status"] == "ok"), "{rows:?}");
    let w0 = |e: &str, w: &str| {
        rows.iter()
            .find(|r| r["parameters"]["elbow_axis"] == e && r["parameters"]["wrist_axis"] == w)
            .unwrap()["figures"]["w0"]
            .as_f64()
            .unwrap()
    };
    assert!(w0("x", "x") < w0("y", "y"));
}

/// The report of a spatial study holds the best design's 3D view: beside it as a page,
/// linked from the Markdown, inline in the HTML (which names nothing to load and stays
/// within the plots' size and the view's budget, `report::files::VIEW_BUDGET`).
#[test]
fn a_spatial_study_report_holds_the_best_design_in_3d() {
    let d = tempfile::tempdir().unwrap();
    common::write_radii_study(d.path());
    let out = d.path().join("run");
    run_ok(
        study(&[
            d.path().join("radii.yaml").to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--report",
        ])
        .current_dir(d.path()),
    );
    // The report of a spatial study holds the best design's 3D view: beside it as a
    // page, linked from the Markdown, inline in the HTML (which names nothing to load
    // and stays under the size the docs state).
    let view = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .find(|n| n.starts_with("best-1-design-") && n.ends_with("-view3d.html"))
        .expect("the best design's 3D view");
    let page = std::fs::read_to_string(out.join(&view)).unwrap();
    assert!(page.contains("W_free") && page.contains("link/"), "{view}");
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains(&format!("3D view (drag to turn, wheel to zoom)]({view})")));
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert_eq!(html.matches("<iframe srcdoc=\"").count(), 1);
    assert!(!html.contains("<iframe src=") && !html.contains("src=\"http"));
    let plots: usize = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".svg"))
        .map(|e| e.metadata().unwrap().len() as usize)
        .sum();
    assert!(
        html.len() > page.len() && html.len() < plots + (1 << 20) + 20_000,
        "{} bytes, the plots {plots}",
        html.len()
    );
    assert!(html.find("Best design in 3D") < html.find("<h2>Plots"));
}

/// `redarm report` of the committed run directory, written elsewhere: the optimiser's
/// verdict and path, ties marked, every scatter point with its design on hover, points
/// of mapped designs linked to their map, and the maps copied beside the report.
#[test]
fn report_of_a_run_shows_the_optimiser_ties_and_linked_points() {
    let run = concat!(env!("CARGO_MANIFEST_DIR"), "/reports/study-planar-wall");
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(format!("{run}/optimum.json")).unwrap())
            .unwrap();
    let verdict = if doc["improved"].as_bool().unwrap() {
        "Verdict: improved"
    } else {
        "Verdict: tied"
    };
    let best = std::fs::read_dir(run)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .find(|n| n.starts_with("best-1-design-"))
        .expect("the run has maps");
    let design: usize = best.split('-').nth(3).unwrap().parse().unwrap();
    let d = tempfile::tempdir().unwrap();
    for name in ["r.html", "r.md"] {
        let out = d.path().join(name);
        run_ok(Command::cargo_bin("redarm").unwrap().args([
            "report",
            run,
            "--out",
            out.to_str().unwrap(),
        ]));
        let text = std::fs::read_to_string(&out).unwrap();
        assert!(
            text.contains("Optimiser") && text.contains(verdict),
            "{name}"
        );
        assert!(text.contains("(tied with rank "), "{name}: no ties marked");
        assert!(d.path().join(&best).exists(), "the map is copied");
        if name.ends_with(".html") {
            assert!(text.contains(&format!("<title>design {design}: ")));
            assert!(text.contains(&format!("id=\"design-{design}\"")));
            assert!(text.contains(&format!("<a href=\"#design-{design}\">")));
            assert!(text.contains("optimiser: score of each evaluation"));
        }
    }
}

/// `export`: a sampled design and the optimum, each written as a design file in another
/// directory (so the scene paths must be rewritten relative to it), are accepted by
/// `eval` and `check` and reproduce their rows: every figure and error estimate to the
/// last digit, at the study's accuracy for a sampled design and at the verification
/// accuracy for the optimum; `check` judges the base design's requirements on the same
/// values. A design index past the study's end is a usage error (exit 2).
#[test]
fn exported_designs_reproduce_their_rows() {
    let d = tempfile::tempdir().unwrap();
    let s = small_study_with_optimiser(d.path(), 6, "particles: 1, iterations: 20, evaluations: 6");
    let run = d.path().join("run");
    run_ok(&mut study(&[
        s.to_str().unwrap(),
        "--out",
        run.to_str().unwrap(),
    ]));
    let sampled = std::fs::read_to_string(run.join("results.jsonl"))
        .unwrap()
        .lines()
        .filter_map(|l| serde_json::from_str::<serde_json::Value>(l).ok())
        .find(|r| r["status"] == "ok")
        .expect("a feasible design");
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("optimum.json")).unwrap()).unwrap();
    let verification = doc["verification_resolution"].as_u64().unwrap().to_string();
    let cases = [
        (sampled["index"].to_string(), sampled.clone(), "21", "2%"),
        (
            "optimum".to_string(),
            doc["optimum"].clone(),
            verification.as_str(),
            "1%",
        ),
    ];
    let out_dir = d.path().join("exported");
    std::fs::create_dir(&out_dir).unwrap();
    for (which, row, resolution, tolerance) in cases {
        let file = out_dir.join(format!("{which}.yaml"));
        run_ok(Command::cargo_bin("redarm").unwrap().args([
            "export",
            s.to_str().unwrap(),
            &which,
            "--run",
            run.to_str().unwrap(),
            "--out",
            file.to_str().unwrap(),
        ]));
        let out = run_ok(Command::cargo_bin("redarm").unwrap().args([
            "eval",
            file.to_str().unwrap(),
            "--obstacles",
            repo("obstacles/wall.yaml").to_str().unwrap(),
            "--resolution",
            resolution,
            "--tolerance",
            tolerance,
            "--json",
        ]));
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let f = &v["figures"];
        let wall = &f["obstacles"][0];
        assert_eq!(wall["name"], "wall");
        let pairs = [
            ("w0", &f["w0"]),
            ("w_free", &f["w_free"]),
            ("excluded", &f["excluded"]),
            ("occupied", &f["occupied"]),
            ("singular_interior", &f["singular_interior"]),
            ("shadow[wall]", &wall["shadow"]),
            ("reach_behind_area[wall]", &wall["reach_behind_area"]),
            ("reach_behind_depth[wall]", &wall["reach_behind_depth"]),
        ];
        for (name, m) in pairs {
            assert_eq!(m["value"], row["figures"][name], "{which}: {name}");
            assert_eq!(m["error"], row["errors"][name], "{which}: {name}'s error");
        }
        if which != "optimum" {
            // `check` evaluates it at the study's accuracy, from its requirements block.
            let out = Command::cargo_bin("redarm")
                .unwrap()
                .arg("check")
                .arg(&file)
                .output()
                .unwrap();
            let stdout = String::from_utf8_lossy(&out.stdout);
            assert!(matches!(out.status.code(), Some(0 | 1)), "{stdout}");
            let w_free = format!(
                "{:.6} ± {:.6}",
                row["figures"]["w_free"].as_f64().unwrap(),
                row["errors"]["w_free"].as_f64().unwrap()
            );
            assert!(stdout.contains(&w_free), "{w_free} not in {stdout}");
        }
    }
    let out = Command::cargo_bin("redarm")
        .unwrap()
        .args(["export", s.to_str().unwrap(), "6", "--out"])
        .arg(out_dir.join("x.yaml"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("designs 0 to 5"));
}

/// A requested stop ends the run with `RunError::Stopped` and writes no row for an
/// abandoned design; the journal resumes to the same results as a run never stopped.
#[test]
fn a_stopped_run_resumes_to_the_same_results() {
    use redarm::model::Stop;
    use redarm::study::run::{RunOptions, run};
    use redarm::study::{RunError, Study, StudyError};
    let dir = tempfile::tempdir().unwrap();
    let s = small_study(dir.path(), 6);
    let study = Study::load(&s).unwrap();
    let stop = Stop::new();
    let out = dir.path().join("stopped");
    let opts = RunOptions {
        out: out.clone(),
        threads: Some(1),
        stop: Some(stop.clone()),
        ..RunOptions::default()
    };
    // Stop once two designs are done: the rest are never started.
    let e = run(&study, &opts, &|done, _| {
        if done >= 2 {
            stop.request()
        }
    })
    .unwrap_err();
    assert!(
        matches!(e, StudyError::Run(RunError::Stopped { .. })),
        "{e}"
    );
    let journal = std::fs::read_to_string(out.join("journal.jsonl")).unwrap();
    assert_eq!(journal.lines().count(), 1 + 2, "the header and two rows");
    assert!(!out.join("results.jsonl").exists());
    let resumed = RunOptions {
        resume: true,
        stop: None,
        ..opts
    };
    let summary = run(&study, &resumed, &|_, _| {}).unwrap();
    assert_eq!((summary.resumed, summary.designs), (2, 6));
    let fresh = dir.path().join("fresh");
    let whole = RunOptions {
        out: fresh.clone(),
        ..RunOptions::default()
    };
    run(&study, &whole, &|_, _| {}).unwrap();
    assert_eq!(results(&out), results(&fresh));
}
