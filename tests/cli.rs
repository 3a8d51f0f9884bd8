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

/// `check` over every shipped design: each loads, those with requirements are checked,
/// and the verdicts are what the files and the error estimates say: planar-3r passes,
/// planar-2r-long fails its reach-behind area (exit 1) and its singular_interior is
/// uncertain, and a requirement whose margin is
/// inside its error estimate is uncertain (panda-like-7r's w_free), a failure under
/// `--strict`. JUnit XML and SARIF agree with the table, and SARIF locates each
/// finding at the requirement's line and column in the design file.
#[test]
fn check_judges_the_shipped_designs_as_their_requirements_say() {
    let mut designs: Vec<_> = std::fs::read_dir(repo("designs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "yaml"))
        .collect();
    designs.sort();
    assert!(designs.len() >= 5);
    // The verdict of each file at the resolution it states.
    let expected = |name: &str| match name {
        "panda-like-7r.yaml" => "UNCERTAIN",
        "planar-2r-long.yaml" => "FAIL",
        _ => "PASS",
    };
    let dir = tempfile::tempdir().unwrap();
    let junit = dir.path().join("check.xml");
    let sarif = dir.path().join("check.sarif");
    let out = redarm()
        .arg("check")
        .args(&designs)
        .arg("--junit")
        .arg(&junit)
        .arg("--sarif")
        .arg(&sarif)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stdout}{stderr}");
    let mut uncertain = 0;
    for d in &designs {
        let name = d.file_name().unwrap().to_str().unwrap();
        let verdict = expected(name);
        uncertain += usize::from(verdict == "UNCERTAIN");
        assert!(
            stdout.contains(&format!("{verdict} {}", d.display())),
            "{name}: {stdout}"
        );
    }
    assert!(
        stdout.contains(&format!(
            "{uncertain} uncertain, 1 failed requirements, 0 invalid"
        )),
        "{stdout}"
    );
    // One annotatable line per finding: file:line:column: warning|error: ...
    let finding = stderr
        .lines()
        .find(|l| l.contains("warning: requirement w_free >= 1.6 uncertain"))
        .expect("a one-line message");
    assert!(finding.starts_with(&format!(
        "{}:",
        repo("designs/panda-like-7r.yaml").display()
    )));
    let failed = stderr
        .lines()
        .find(|l| l.contains("error: requirement reach_behind_area(wall) >= 1.4"))
        .expect("a one-line message");
    assert!(
        failed.starts_with(&format!(
            "{}:",
            repo("designs/planar-2r-long.yaml").display()
        )),
        "{failed}"
    );
    // JUnit: uncertain requirements are skipped with a message, the failed one fails.
    let xml = std::fs::read_to_string(&junit).unwrap();
    let doc = roxmltree::Document::parse(&xml).expect("well-formed XML");
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "testsuites");
    // planar-2r-long fails one: its reach-behind area. Its singular_interior (the disc
    // around its base where the folded elbow is singular in both postures, about 0.06 m
    // across at 0.1 m spacing) is uncertain: 0.0072 +- 0.0030 m^2 at the check's 65
    // nodes, its coarse levels still finding the disc (0.0111 at 257 nodes).
    assert_eq!(root.attribute("failures"), Some("1"));
    assert_eq!(root.attribute("errors"), Some("0"));
    let suites: Vec<_> = root
        .children()
        .filter(|n| n.has_tag_name("testsuite"))
        .collect();
    assert_eq!(suites.len(), designs.len());
    let skipped: Vec<_> = doc
        .descendants()
        .filter(|n| n.has_tag_name("skipped"))
        .collect();
    let table_uncertain = stdout
        .lines()
        .filter(|l| l.starts_with("    ") && l.trim_end().ends_with(" uncertain"))
        .count();
    assert_eq!(skipped.len(), table_uncertain);
    assert!(
        skipped
            .iter()
            .all(|n| n.attribute("message").unwrap().contains("uncertain"))
    );
    // SARIF: a warning per uncertain requirement and an error per failed one, each at its
    // line and column.
    let log: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&sarif).unwrap()).unwrap();
    assert_eq!(log["version"], "2.1.0");
    let results = log["runs"][0]["results"].as_array().unwrap();
    assert_eq!(results.len(), table_uncertain + 1);
    for r in results {
        let (level, rule) = (r["level"].as_str().unwrap(), r["ruleId"].as_str().unwrap());
        assert!(
            (level, rule) == ("warning", "redarm/requirement-uncertain")
                || (level, rule) == ("error", "redarm/requirement-failed"),
            "{level} {rule}"
        );
        let loc = &r["locations"][0]["physicalLocation"];
        let file = loc["artifactLocation"]["uri"].as_str().unwrap();
        let line = loc["region"]["startLine"].as_u64().unwrap() as usize;
        let text = std::fs::read_to_string(file).unwrap();
        let written = text.lines().nth(line - 1).unwrap();
        let col = loc["region"]["startColumn"].as_u64().unwrap() as usize;
        assert!(
            written[col - 1..].starts_with('{') || written[col - 1..].starts_with("figure"),
            "{file}:{line}:{col}: {written}"
        );
        let figure = r["message"]["text"]
            .as_str()
            .unwrap()
            .split_whitespace()
            .nth(1)
            .unwrap();
        let figure = figure.split('(').next().unwrap();
        assert!(
            written.contains(figure),
            "{file}:{line}: {written} vs {figure}"
        );
    }
    // Under --strict an uncertain requirement fails.
    let strict = redarm()
        .arg("check")
        .args(&designs)
        .arg("--strict")
        .output()
        .unwrap();
    assert_eq!(strict.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&strict.stdout).contains(&format!(
        "FAIL {}",
        repo("designs/panda-like-7r.yaml").display()
    )));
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

fn json_of(out: std::process::Output) -> serde_json::Value {
    serde_json::from_slice(&out.stdout).expect("stdout is one JSON document")
}

/// `ik --json`: both elbow solutions of the 2R, each reaching the point.
#[test]
fn ik_lists_every_solution() {
    let v = json_of(run_ok(redarm().args([
        "ik",
        repo("designs/planar-2r.yaml").to_str().unwrap(),
        "--point",
        "0.9,0.4",
        "--json",
    ])));
    assert_eq!(v["redundancy"], 0);
    let sols = v["solutions"].as_array().unwrap();
    assert_eq!(sols.len(), 2);
    for s in sols {
        assert!(s["position_error"].as_f64().unwrap() < 1e-9);
    }
    // The redundant 3R: one solution per self-motion component (two inside radius 1).
    let v = json_of(run_ok(redarm().args([
        "ik",
        repo("designs/planar-3r.yaml").to_str().unwrap(),
        "--point",
        "0.3,-0.4",
        "--json",
    ])));
    assert_eq!(v["components"], 2);
    assert_eq!(v["curves"].as_array().unwrap().len(), 2);
}

/// `ik --lock`: every solution holds the joint at its value and reaches the goal; the
/// planar 3R with its first joint held is a 2R (two elbows at 0.6 m from its second
/// joint); a value outside the limits or a joint the arm lacks exits 2, naming it.
#[test]
fn ik_with_a_joint_locked_holds_it() {
    let v = json_of(run_ok(redarm().args([
        "ik",
        repo("designs/planar-3r.yaml").to_str().unwrap(),
        "--point",
        "1.5,0.5",
        "--lock",
        "1=0.2",
        "--json",
    ])));
    assert_eq!(v["redundancy"], 0);
    assert_eq!(v["locked"][0]["joint"], 1);
    assert_eq!(v["locked"][0]["value"], 0.2);
    let sols = v["solutions"].as_array().unwrap();
    assert_eq!(sols.len(), 2, "{v}");
    for s in sols {
        assert_eq!(s["q"][0], 0.2);
        assert!(s["position_error"].as_f64().unwrap() < 1e-9);
    }
    let panda = repo("designs/panda-like-7r.yaml");
    let pose = "0.5,0.1,0.4,3.14159,0,0";
    let v = json_of(run_ok(redarm().args([
        "ik",
        panda.to_str().unwrap(),
        "--pose",
        pose,
        "--lock",
        "panda_joint3=0.3",
        "--json",
    ])));
    assert_eq!(v["locked"][0]["name"], "panda_joint3");
    let sols = v["solutions"].as_array().unwrap();
    assert!(!sols.is_empty(), "{v}");
    for s in sols {
        assert_eq!(s["q"][2], 0.3);
        assert!(s["position_error"].as_f64().unwrap() < 1e-9);
        assert!(s["orientation_error"].as_f64().unwrap() < 1e-9);
    }
    for (lock, says) in [
        ("4=0.5", "cannot be locked at 0.5: outside its limits"),
        ("9=0", "expected 1 to 7"),
        ("elbow=0", "no joint of that name"),
    ] {
        let out = redarm()
            .args([
                "ik",
                panda.to_str().unwrap(),
                "--pose",
                pose,
                "--lock",
                lock,
            ])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{lock}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(says), "{lock}: {err}");
    }
}

/// `selfmotion` on the iiwa: the sweep's held joint and, per component, its range and
/// the arm angle's, each containing every point's value; `ik --arm-angle` at the middle
/// of a component's arm-angle range finds postures, each at that angle.
#[test]
fn selfmotion_gives_each_components_held_joint_and_arm_angle_ranges() {
    let iiwa = repo("tests/data/arms/iiwa14-like.yaml");
    let pose = "0.5,0.1,0.4,3.14159,0,0";
    let v = json_of(run_ok(redarm().args([
        "selfmotion",
        iiwa.to_str().unwrap(),
        "--pose",
        pose,
        "--json",
    ])));
    let held = v["held_joint"].as_u64().expect("the sweep holds a joint") as usize;
    let comps = v["self_motion"].as_array().unwrap();
    assert!(!comps.is_empty());
    let mut widest = (0.0, 0.0);
    for c in comps {
        let h = &c["held_range"];
        let (lo, hi) = (h[0].as_f64().unwrap(), h[1].as_f64().unwrap());
        for q in c["q"].as_array().unwrap() {
            let x = q[held - 1].as_f64().unwrap();
            assert!(lo <= x && x <= hi, "{x} outside [{lo}, {hi}]");
        }
        let a = &c["arm_angle_range"];
        let (alo, ahi) = (a[0].as_f64().unwrap(), a[1].as_f64().unwrap());
        assert!(alo <= ahi);
        if ahi - alo > widest.1 - widest.0 {
            widest = (alo, ahi);
        }
    }
    let mid = 0.5 * (widest.0 + widest.1);
    let psi = (mid + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
    let v = json_of(run_ok(redarm().args([
        "ik",
        iiwa.to_str().unwrap(),
        "--pose",
        pose,
        "--arm-angle",
        &psi.to_string(),
        "--json",
    ])));
    assert_eq!(v["arm_angle"], psi);
    let sols = v["solutions"].as_array().unwrap();
    assert!(
        !sols.is_empty(),
        "no posture at {psi} inside [{}, {}]",
        widest.0,
        widest.1
    );
    for s in sols {
        assert!((s["arm_angle"].as_f64().unwrap() - psi).abs() < 1e-9);
    }
}

/// `eval --json` is byte-identical for any thread count, and `--svg` writes the map.
#[test]
fn eval_is_deterministic_and_draws_the_map() {
    let dir = tempfile::tempdir().unwrap();
    let run = |threads: &str, svg: bool| {
        let mut cmd = redarm();
        cmd.args([
            "eval",
            repo("designs/planar-3r.yaml").to_str().unwrap(),
            "--obstacles",
            repo("obstacles/window.yaml").to_str().unwrap(),
            "--resolution",
            "40",
            "--threads",
            threads,
            "--json",
        ]);
        if svg {
            cmd.args(["--svg", dir.path().to_str().unwrap()]);
        }
        run_ok(&mut cmd).stdout
    };
    let one = run("1", true);
    assert_eq!(one, run("2", false));
    let v: serde_json::Value = serde_json::from_slice(&one).unwrap();
    let f = &v["figures"];
    assert_eq!(f["obstacles"].as_array().unwrap().len(), 2);
    assert!(f["w_free"]["value"].as_f64().unwrap() < f["w0"]["value"].as_f64().unwrap());
    let svg = std::fs::read_to_string(dir.path().join("workspace.svg")).unwrap();
    for label in ["W_free", "reach behind", "excluded", "x (m)", "y (m)"] {
        assert!(svg.contains(label), "map lacks {label}");
    }
}

/// `selfmotion`: the 3R's components agree with the closed form; the plot is written.
#[test]
fn selfmotion_reports_components_and_plots() {
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("sm.svg");
    let v = json_of(run_ok(redarm().args([
        "selfmotion",
        repo("designs/planar-3r.yaml").to_str().unwrap(),
        "--point",
        "1.2,0.5",
        "--obstacles",
        repo("obstacles/wall.yaml").to_str().unwrap(),
        "--json",
        "--svg",
        svg.to_str().unwrap(),
    ])));
    assert_eq!(v["components"], v["closed_form_components"]);
    let c = &v["self_motion"][0];
    assert_eq!(c["closed"], true);
    let free = c["free_fraction"].as_f64().unwrap();
    assert!(
        free > 0.0 && free < 1.0,
        "the wall blocks part of the curve: {free}"
    );
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.contains("joint-space arc length") && text.contains("j1"));
}

/// `selfmotion` at a point on the wall's face (issue 10's "touching counted as free"):
/// the tool touches the wall along the whole curve, so no point is free, and the reported
/// largest clearance is the touching link's (about 0), not a farther link's.
#[test]
fn selfmotion_on_an_obstacle_face_is_never_free() {
    let v = json_of(run_ok(redarm().args([
        "selfmotion",
        repo("designs/planar-3r.yaml").to_str().unwrap(),
        "--point",
        "1.5,0.3",
        "--obstacles",
        repo("obstacles/wall.yaml").to_str().unwrap(),
        "--json",
    ])));
    for c in v["self_motion"].as_array().unwrap() {
        assert_eq!(c["free_fraction"].as_f64().unwrap(), 0.0, "{c}");
        let max = c["clearance"]["max"].as_f64().unwrap();
        assert!(max.abs() < 1e-8, "largest clearance {max}");
    }
}

/// `compare` lays two designs side by side: the redundant 3R reaches more area behind the
/// wall than the 2R of the same reach.
#[test]
fn compare_two_designs_side_by_side() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("cmp.md");
    let stdout = run_ok(redarm().args([
        "compare",
        repo("designs/planar-2r-long.yaml").to_str().unwrap(),
        repo("designs/planar-3r.yaml").to_str().unwrap(),
        "--obstacles",
        repo("obstacles/wall.yaml").to_str().unwrap(),
        "--resolution",
        "48",
        "--out",
        out.to_str().unwrap(),
    ]))
    .stdout;
    let md = String::from_utf8(stdout).unwrap();
    assert_eq!(md, std::fs::read_to_string(&out).unwrap());
    let row = md
        .lines()
        .find(|l| l.starts_with("| reach_behind_area(wall)"))
        .unwrap();
    let values: Vec<f64> = row
        .split('|')
        .skip(2)
        .filter_map(|c| c.split('±').next()?.trim().parse().ok())
        .collect();
    assert_eq!(values.len(), 2);
    assert!(values[1] > values[0], "{row}");
    assert!(
        dir.path().join("cmp-1-workspace.svg").exists()
            && dir.path().join("cmp-2-workspace.svg").exists()
    );
}

/// `eval --gltf` and `--html` write a binary glTF and a 3D page of the arm, the
/// obstacles and the sets' surfaces, with the names a CAD tool shows, and leave the
/// JSON report as it is without them.
#[test]
fn eval_exports_gltf_and_keeps_its_report() {
    let d = tempfile::tempdir().unwrap();
    let glb = d.path().join("view.glb");
    let page = d.path().join("view.html");
    std::fs::write(d.path().join("arm.yaml"), common::SPATIAL_3R).unwrap();
    std::fs::write(d.path().join("block.yaml"), common::BLOCK).unwrap();
    let args = [
        "eval",
        "arm.yaml",
        "--obstacles",
        "block.yaml",
        "--resolution",
        "9",
        "--tolerance",
        "none",
        "--json",
    ];
    let plain = run_ok(redarm().current_dir(d.path()).args(args));
    let with = run_ok(
        redarm()
            .current_dir(d.path())
            .args(args)
            .arg("--gltf")
            .arg(&glb)
            .arg("--html")
            .arg(&page)
            .args(["--posture", "0.3,-0.5,0.8"]),
    );
    assert_eq!(plain.stdout, with.stdout);
    let log = String::from_utf8_lossy(&with.stderr);
    assert!(
        log.contains("view.glb") && log.contains("view.html"),
        "{log}"
    );
    let html = std::fs::read_to_string(&page).unwrap();
    assert!(html.contains("var THREE=") && html.contains("\"name\":\"W_free\""));
    let bytes = std::fs::read(&glb).unwrap();
    let g = gltf::binary::Glb::from_slice(&bytes).unwrap();
    let doc: gltf::json::Root = gltf::json::deserialize::from_slice(&g.json).unwrap();
    let names: Vec<&str> = doc.nodes.iter().filter_map(|n| n.name.as_deref()).collect();
    for want in [
        "redarm",
        "arm",
        "obstacles",
        "sets",
        "link/shoulder",
        "link/elbow",
        "posture/shoulder",
        "posture/elbow",
        "obstacle/block",
        "W0",
        "W_free",
    ] {
        assert!(names.contains(&want), "no node {want} in {names:?}");
    }
    assert_eq!(doc.buffers.len(), 1);
    assert_eq!(doc.buffers[0].byte_length.0 as usize, g.bin.unwrap().len());
    assert!(html.contains("\"name\":\"posture/elbow\""));
    // A posture of the wrong length, or without a view to draw it in, is a usage error.
    for extra in [
        &["--posture", "0.3,0.1", "--html", "x.html"][..],
        &["--posture", "0.3,0.1,0.2"],
    ] {
        let out = redarm()
            .current_dir(d.path())
            .args(args)
            .args(extra)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{extra:?}");
        assert!(String::from_utf8_lossy(&out.stderr).contains("--posture"));
    }
}

/// `track`, `plan` and `torque` with `--html` write a motion page of the planar 3R along
/// the line path (its three links in their plane, every instant of a short motion, the
/// task path, the plots), and print the same `--json` report as without it; a torque
/// sweep, which has no one motion, refuses `--html` as a usage error.
#[test]
fn motion_commands_write_their_pages_and_keep_their_reports() {
    let d = tempfile::tempdir().unwrap();
    let base = [
        "designs/planar-3r.yaml",
        "--path",
        "designs/paths/line-3r.yaml",
        "--json",
    ];
    let cases: [(&str, &[&str]); 3] = [
        ("track", &["--method", "pinv"]),
        ("plan", &["--bvp", "natural", "--scan", "8", "--nodes", "0"]),
        ("torque", &["--method", "upi"]),
    ];
    for (command, extra) in cases {
        let page = d.path().join(format!("{command}.html"));
        let args: Vec<&str> = [&[command][..], &base[..], extra].concat();
        let plain = redarm()
            .current_dir(common::repo(""))
            .args(&args)
            .output()
            .unwrap();
        let with = redarm()
            .current_dir(common::repo(""))
            .args(&args)
            .arg("--html")
            .arg(&page)
            .output()
            .unwrap();
        assert_eq!(plain.status.code(), with.status.code(), "{command}");
        assert_eq!(plain.stdout, with.stdout, "{command}: the same report");
        let html = std::fs::read_to_string(&page).unwrap();
        let data = &html[html
            .find("<script type=\"application/json\" id=\"data\">")
            .unwrap()..];
        let data = &data[data.find('>').unwrap() + 1..data.find("</script>").unwrap()];
        let v: serde_json::Value = serde_json::from_str(data).unwrap();
        let m = &v["motion"];
        let links: Vec<&str> = m["links"]
            .as_array()
            .unwrap()
            .iter()
            .map(|l| l["name"].as_str().unwrap())
            .collect();
        assert_eq!(links.len(), 3, "{command}: {links:?}");
        let t = m["t"].as_array().unwrap();
        assert!(
            t.len() >= 2 && t.len() <= 400,
            "{command}: {} instants",
            t.len()
        );
        // 15 f32 per link and instant (base64 of 4 bytes each, padded).
        let placements = m["placements"].as_str().unwrap().len();
        assert_eq!(
            placements,
            (t.len() * 3 * 15 * 4).div_ceil(3) * 4,
            "{command}"
        );
        assert!(m["path"].is_string(), "{command}: the task path is drawn");
        let titles: Vec<&str> = m["plots"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p["title"].as_str().unwrap())
            .collect();
        assert!(
            titles.contains(&"joint positions")
                && titles.contains(&"sigma_min of the task Jacobian"),
            "{command}: {titles:?}"
        );
        for p in m["plots"].as_array().unwrap() {
            for s in p["series"].as_array().unwrap() {
                assert_eq!(
                    s[1].as_array().unwrap().len(),
                    t.len(),
                    "{command}: {}",
                    p["title"]
                );
            }
        }
    }
    let out = redarm()
        .current_dir(common::repo(""))
        .args([
            "torque",
            "designs/planar-3r.yaml",
            "--path",
            "designs/paths/line-3r.yaml",
        ])
        .args(["--sweep", "0.1,0.2", "--html"])
        .arg(d.path().join("sweep.html"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--html"));
}
