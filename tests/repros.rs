//! The hardening issue's fuzz findings, each a regression test: every one ends in a clear
//! refusal (exit 2) or a correct answer, never a panic, an abort or a null/NaN number on
//! stdout. New findings of `fuzz/run` (in `fuzz/findings/`) belong here too.

mod common;

use std::path::{Path, PathBuf};

use common::mesh::{binary_stl, box_triangles};
use common::{data, redarm_cmd, repo};

/// Exit 0, 1 or 2, no panic, and no null or NaN where a number goes on stdout (only
/// `unstable_at` may be null). Returns (exit code, stdout, stderr).
fn handled(args: &[&str]) -> (i32, String, String) {
    let out = redarm_cmd()
        .args(args)
        .current_dir(repo(""))
        .output()
        .unwrap();
    let (stdout, stderr) = (
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    );
    let code = out
        .status
        .code()
        .unwrap_or_else(|| panic!("{args:?}: killed by a signal\n{stderr}"));
    assert!((0..=2).contains(&code), "{args:?}: exit {code}\n{stderr}");
    assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    let docs: Vec<serde_json::Value> = match serde_json::from_str(&stdout) {
        Ok(v) => vec![v],
        Err(_) => stdout
            .lines()
            .filter_map(|l| serde_json::from_str(l).ok())
            .collect(),
    };
    fn bad(v: &serde_json::Value, key: &str) -> bool {
        match v {
            serde_json::Value::Null => key != "unstable_at",
            serde_json::Value::Array(a) => a.iter().any(|x| bad(x, key)),
            serde_json::Value::Object(o) => o.iter().any(|(k, x)| bad(x, k)),
            _ => false,
        }
    }
    assert!(
        !docs.iter().any(|d| bad(d, "")),
        "{args:?}: null on stdout\n{stdout}"
    );
    assert!(!stdout.contains("NaN"), "{args:?}: NaN on stdout");
    (code, stdout, stderr)
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The shipped planar study with its references made absolute and `edits` applied.
fn study(dir: &Path, name: &str, edits: &[(&str, &str)]) -> PathBuf {
    let root = env!("CARGO_MANIFEST_DIR");
    let mut text = std::fs::read_to_string(repo("designs/study-planar-wall.yaml"))
        .unwrap()
        .replace(
            "base: planar-3r.yaml",
            &format!("base: {root}/designs/planar-3r.yaml"),
        )
        .replace(
            "[../obstacles/wall.yaml]",
            &format!("[{root}/obstacles/wall.yaml]"),
        )
        .replace("count: 256", "count: 2")
        .replace(
            "resolution: 25, tolerance: 2%",
            "resolution: 9, tolerance: none",
        );
    for (from, to) in edits {
        assert!(text.contains(from), "the shipped study changed: {from}");
        text = text.replace(from, to);
    }
    write(dir, name, &text)
}

#[test]
fn huge_shapes_and_origins() {
    // A capsule of length 1e308 (parry's EPA panicked on it).
    let (code, _, err) = handled(&[
        "eval",
        "designs/spatial-4r.yaml",
        "--obstacles",
        s(&data("repros/huge-capsule.yaml")),
        "--resolution",
        "2",
        "--json",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("huge-capsule.yaml:4:"), "{err}");
    // URDF origins of 1e308: refused, not a pose of nulls.
    let (code, _, err) = handled(&[
        "dyn",
        s(&data("repros/huge-origin.urdf")),
        "--at",
        s(&data("repros/huge-origin-samples.json")),
    ]);
    assert_eq!(code, 2, "{err}");
    let (code, ..) = handled(&[
        "kin",
        s(&data("repros/huge-origin.urdf")),
        "--at",
        s(&data("repros/huge-origin-samples.json")),
    ]);
    assert_eq!(code, 2);
    // A planar box of 1e300 m (covering the grid) is refused as a size out of range.
    let d = tempfile::tempdir().unwrap();
    let big = write(
        d.path(),
        "big.yaml",
        "name: big\nplanar:\n  - name: big\n    shape: { type: box, size: [1e300, 1e300] }\n    pose: { xy: [0, 0] }\n",
    );
    let (code, _, err) = handled(&[
        "eval",
        "designs/planar-3r.yaml",
        "--obstacles",
        s(&big),
        "--resolution",
        "8",
        "--json",
    ]);
    assert_eq!(code, 2);
    assert!(
        err.contains("big.yaml:4:") && err.contains("1e300"),
        "{err}"
    );
}

#[test]
fn deep_xml_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let head = r#"<robot name="r"><link name="b"/><joint name="j" type="revolute"><parent link="b"/><child link="c"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint><link name="c"/>"#;
    let urdf = write(
        d.path(),
        "deep.urdf",
        &format!(
            "{head}{}{}</robot>",
            "<a>".repeat(30_000),
            "</a>".repeat(30_000)
        ),
    );
    let (code, _, err) = handled(&["kin", s(&urdf), "--at", s(&data("repros/deep-q.json"))]);
    assert_eq!(code, 2, "{err}");
}

#[test]
fn overflowing_samples_are_refused() {
    let d = tempfile::tempdir().unwrap();
    let f = write(
        d.path(),
        "s.json",
        r#"[{"q": [0.3, -0.8, 1.2], "v": [0.5, -0.5, 1.0], "a": [0.2, -1e308, -0.3]}]"#,
    );
    for cmd in ["dyn", "kin"] {
        let (code, _, err) = handled(&[cmd, "designs/planar-3r.yaml", "--at", s(&f)]);
        assert_eq!(code, 2, "{err}");
        assert!(err.contains("sample 0: `a`[1] is -1e308"), "{err}");
    }
}

#[test]
fn unvalidated_fields_are_validated() {
    let d = tempfile::tempdir().unwrap();
    let g = write(
        d.path(),
        "g.yaml",
        &std::fs::read_to_string(repo("designs/planar-2r.yaml"))
            .unwrap()
            .replace("task:", "gravity: [.nan, 0, 0]\ntask:"),
    );
    let (code, _, err) = handled(&["check", s(&g)]);
    assert_eq!(code, 2);
    assert!(
        err.contains("expected a finite number in `gravity`"),
        "{err}"
    );
    for (i, (from, to, phrase)) in [
        (
            "reach: { max: 3.6 }",
            "reach: { max: 3.6 }, total_length: { max: .nan }",
            "expected a finite number in `max`",
        ),
        (
            "tolerance: none }",
            "tolerance: none, eps: .nan }",
            "expected a finite number in `eps`",
        ),
        (
            "iterations: 400",
            "iterations: 1000000000",
            "optimiser.iterations must be 1 to",
        ),
        (
            "particles: 4,",
            "particles: 4294967296,",
            "optimiser.particles must be 1 to",
        ),
        (
            "choices: [3, 4]",
            "choices: [3, 9223372036854775807]",
            "joint counts from 1 to 256",
        ),
    ]
    .into_iter()
    .enumerate()
    {
        let f = study(d.path(), &format!("s{i}.yaml"), &[(from, to)]);
        let (code, _, err) = handled(&[
            "study",
            s(&f),
            "--out",
            s(&d.path().join(format!("out{i}"))),
        ]);
        assert_eq!(code, 2, "{from} -> {to}: {err}");
        assert!(err.contains(phrase), "{from} -> {to}: {err}");
    }
    // 300 Sobol parameters (sobol_burley panicked past its 256 dimensions).
    let params: String = (0..300)
        .map(|k| format!("  - {{ name: p{k}, type: radius, min: 0.01, max: 0.02 }}\n"))
        .collect();
    let f = study(
        d.path(),
        "many.yaml",
        &[(
            "  - { name: l1, type: length",
            &format!("{params}  - {{ name: l1, type: length"),
        )],
    );
    let (code, _, err) = handled(&["study", s(&f), "--out", s(&d.path().join("many"))]);
    assert_eq!(code, 2);
    assert!(
        err.contains("the Sobol sampler supports at most 256"),
        "{err}"
    );
}

#[test]
fn extreme_weights_and_tiny_links() {
    let d = tempfile::tempdir().unwrap();
    // An objective weight of -1e308: a score for every ok row, never null.
    let f = study(
        d.path(),
        "w.yaml",
        &[
            ("weight: 1.0 }", "weight: -1e308 }"),
            ("count: 2", "count: 8"),
        ],
    );
    let out = d.path().join("w");
    let (code, _, err) = handled(&["study", s(&f), "--out", s(&out)]);
    assert!(code == 0 || code == 2, "{err}");
    if code == 0 {
        let text = std::fs::read_to_string(out.join("results.jsonl")).unwrap();
        for line in text.lines().skip(1) {
            let row: serde_json::Value = serde_json::from_str(line).unwrap();
            if row["status"] == "ok" {
                assert!(row["score"].as_f64().is_some_and(f64::is_finite), "{line}");
            }
        }
    }
    // A planar 3R of 1e-9 m links: one self-motion component, as its closed form says.
    let tiny = write(
        d.path(),
        "tiny.yaml",
        "name: tiny\nplanar:\n  joints:\n    - { name: a, length: 1e-9 }\n    - { name: b, length: 1e-9 }\n    - { name: c, length: 1e-9 }\n",
    );
    let (code, stdout, err) = handled(&["selfmotion", s(&tiny), "--point", "1e-9,1e-9", "--json"]);
    if code == 0 {
        let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
        assert_eq!(v["components"], 1, "{stdout}");
    } else {
        assert_eq!(code, 2, "{err}");
    }
}

/// Found by `fuzz/run` (path target): a cycle of 1e-320 s made every velocity overflow and
/// the track JSON full of null. Durations below a millisecond are refused.
#[test]
fn vanishing_path_duration_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(repo("designs/paths/line-3r.yaml"))
        .unwrap()
        .replace("duration: 1.0", "duration: 1e-320");
    let f = write(d.path(), "p.yaml", &text);
    let (code, _, err) = handled(&[
        "track",
        "designs/planar-3r.yaml",
        "--path",
        s(&f),
        "--method",
        "pinv",
        "--json",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("duration is 1e-320 s: expected 0.001 s to 1e6 s"),
        "{err}"
    );
}

/// Links of 1e-12 m (eval reported up to 57 components per cell) are below the physical
/// range of lengths and refused with their location.
#[test]
fn sub_micron_links_are_refused() {
    let d = tempfile::tempdir().unwrap();
    let f = write(
        d.path(),
        "t.yaml",
        "name: t\nplanar:\n  joints:\n    - { length: 1e-12 }\n    - { length: 1e-12 }\n    - { length: 1e-12 }\n",
    );
    let (code, _, err) = handled(&["eval", s(&f), "--resolution", "8", "--json"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("t.yaml:4:17") && err.contains("expected a length from 1e-6 m to 1e4 m"),
        "{err}"
    );
}

/// A mesh of a closed box and a loose triangle (an open piece), used as `parts`: parry
/// cannot nest the triangle's surface in a compound of hulls (it panicked, a finding of
/// `fuzz/run` on a mutated `shelf.stl`); such a mesh is used as its triangles.
#[test]
fn a_mesh_with_an_open_piece() {
    let d = tempfile::tempdir().unwrap();
    let mut tris = box_triangles([0.5, 0.0, 0.3], [0.05; 3]);
    tris.push([[0.0, 0.5, 0.5], [0.1, 0.5, 0.5], [0.0, 0.6, 0.5]]);
    let stl = binary_stl(&tris);
    std::fs::write(d.path().join("m.stl"), stl).unwrap();
    let scene = write(
        d.path(),
        "m.yaml",
        "name: m\nspatial:\n  - { name: m, shape: { type: mesh, file: m.stl } }\n",
    );
    let at = data("meshes/spatial-4r-samples.json");
    let (code, out, _) = handled(&[
        "clearance",
        "designs/spatial-4r.yaml",
        "--obstacles",
        s(&scene),
        "--at",
        at.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, 0);
    // The posture at rest (links along x at 0.3 m up) passes through the box.
    let first: serde_json::Value = serde_json::from_str(out.lines().next().unwrap()).unwrap();
    assert_eq!(first["free"], false, "{out}");
}
