//! One test per malformed-input class: each gives a message with file:line:column and what
//! was expected, exit code 2, and no panic.

mod common;

use std::path::{Path, PathBuf};

use assert_cmd::Command;
use common::mesh::{binary_stl, binary_stl_declaring as stl, box_triangles};

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// Run `redarm check FILE` (or `kin` for URDFs with a tip) and return stderr, asserting
/// exit code 2, a `name:line:col` location and no panic.
fn rejected(args: &[&str], file: &Path, line: u64, col: u64, phrase: &str) {
    let out = Command::cargo_bin("redarm")
        .unwrap()
        .args(args)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    let all = format!("{}{}", String::from_utf8_lossy(&out.stdout), stderr);
    assert_eq!(out.status.code(), Some(2), "exit code for {args:?}: {all}");
    assert!(!all.contains("panicked"), "panic: {all}");
    let loc = format!("{}:{line}:{col}", file.display());
    assert!(all.contains(&loc), "expected location {loc} in: {all}");
    assert!(all.contains(phrase), "expected `{phrase}` in: {all}");
}

fn check(file: &Path, line: u64, col: u64, phrase: &str) {
    rejected(&["check", file.to_str().unwrap()], file, line, col, phrase);
}

const PLANAR: &str = "name: x\nplanar:\n  joints:\n";

#[test]
fn bad_yaml_syntax() {
    let d = tempfile::tempdir().unwrap();
    let f = write(
        d.path(),
        "a.yaml",
        &format!("{PLANAR}    - {{ length: 1.0\n"),
    );
    check(&f, 4, 7, "unclosed bracket");
}

#[test]
fn wrong_type() {
    let d = tempfile::tempdir().unwrap();
    let f = write(
        d.path(),
        "a.yaml",
        &format!("{PLANAR}    - length: \"long\"\n"),
    );
    check(&f, 4, 15, "invalid floating point");
}

#[test]
fn unknown_field() {
    let d = tempfile::tempdir().unwrap();
    let f = write(
        d.path(),
        "a.yaml",
        &format!("{PLANAR}    - length: 1.0\n      lenght: 2\n"),
    );
    check(&f, 5, 7, "unknown field `lenght`, expected one of");
}

#[test]
fn negative_and_zero_length() {
    let d = tempfile::tempdir().unwrap();
    let f = write(
        d.path(),
        "a.yaml",
        &format!("{PLANAR}    - length: 1.0\n    - length: -0.5\n"),
    );
    check(
        &f,
        5,
        15,
        "the link length is -0.5: expected a length from 1e-6 m to 1e4 m",
    );
    let f = write(d.path(), "b.yaml", &format!("{PLANAR}    - length: 0\n"));
    check(&f, 4, 15, "the link length is 0: expected a length from");
}

#[test]
fn zero_axis() {
    let d = tempfile::tempdir().unwrap();
    let f = write(
        d.path(),
        "a.yaml",
        "name: x\nspatial:\n  joints:\n    - axis: [0, 0, 0]\n",
    );
    check(&f, 4, 13, "axis must be a non-zero vector");
}

#[test]
fn unknown_joint_type() {
    let d = tempfile::tempdir().unwrap();
    let f = write(
        d.path(),
        "a.yaml",
        "name: x\nspatial:\n  joints:\n    - type: spherical\n",
    );
    check(
        &f,
        4,
        13,
        "unknown variant `spherical`, expected one of revolute, prismatic",
    );
}

#[test]
fn limits_out_of_order_and_home_outside() {
    let d = tempfile::tempdir().unwrap();
    let f = write(
        d.path(),
        "a.yaml",
        &format!("{PLANAR}    - length: 1.0\n      limits: {{ lower_deg: 10, upper_deg: -10 }}\n"),
    );
    check(&f, 4, 7, "expected lower <= upper");
    let f = write(
        d.path(),
        "b.yaml",
        &format!(
            "{PLANAR}    - length: 1.0\n      limits: {{ lower_deg: -10, upper_deg: 10 }}\nhome_deg: [20]\n"
        ),
    );
    check(&f, 6, 11, "outside its limits");
}

#[test]
fn task_that_does_not_fit_the_arm() {
    let d = tempfile::tempdir().unwrap();
    let f = write(
        d.path(),
        "a.yaml",
        &format!("{PLANAR}    - length: 1.0\ntask: {{ type: pose }}\n"),
    );
    check(&f, 5, 7, "does not apply to a planar arm");
}

const URDF_HEAD: &str = "<?xml version=\"1.0\"?>\n<robot name=\"r\">\n  <link name=\"base\"/>\n  <link name=\"a\"/>\n  <link name=\"b\"/>\n";

/// A revolute URDF joint about z from link `p` to link `c`.
fn urdf_joint(name: &str, p: &str, c: &str) -> String {
    format!(
        "  <joint name=\"{name}\" type=\"revolute\">\n    <parent link=\"{p}\"/>\n    <child link=\"{c}\"/>\n    <axis xyz=\"0 0 1\"/>\n  </joint>\n"
    )
}

#[test]
fn urdf_missing_link() {
    let d = tempfile::tempdir().unwrap();
    let f = write(
        d.path(),
        "r.urdf",
        &format!(
            "{URDF_HEAD}  <joint name=\"j1\" type=\"revolute\">\n    <parent link=\"base\"/>\n    <child link=\"nowhere\"/>\n  </joint>\n</robot>\n"
        ),
    );
    check(&f, 8, 5, "names no <link>");
}

#[test]
fn urdf_with_a_loop() {
    let d = tempfile::tempdir().unwrap();
    let f = write(
        d.path(),
        "r.urdf",
        &format!(
            "{URDF_HEAD}{}{}{}</robot>\n",
            urdf_joint("j1", "base", "a"),
            urdf_joint("j2", "a", "b"),
            urdf_joint("j3", "b", "a")
        ),
    );
    check(&f, 16, 3, "a URDF must be a tree");
}

#[test]
fn urdf_tip_not_found_and_ambiguous_leaves() {
    let d = tempfile::tempdir().unwrap();
    let f = write(
        d.path(),
        "r.urdf",
        &format!(
            "{URDF_HEAD}{}{}</robot>\n",
            urdf_joint("j1", "base", "a"),
            urdf_joint("j2", "base", "b")
        ),
    );
    let samples = write(d.path(), "s.json", "[{\"q\": [0.0]}]");
    let args = |tip: Option<&str>| {
        let mut v = vec!["kin".to_string(), f.to_str().unwrap().to_string()];
        if let Some(t) = tip {
            v.extend(["--tip".to_string(), t.to_string()]);
        }
        v.extend(["--at".to_string(), samples.to_str().unwrap().to_string()]);
        v
    };
    let a = args(Some("hand"));
    rejected(
        &a.iter().map(String::as_str).collect::<Vec<_>>(),
        &f,
        1,
        1,
        "tip link `hand` not found; links are: a, b, base",
    );
    let a = args(None);
    rejected(
        &a.iter().map(String::as_str).collect::<Vec<_>>(),
        &f,
        1,
        1,
        "name the tool link, one of: a, b (--tip, or `tip:` in a design file)",
    );
    // With a valid tip it works and says nothing about b's joint being on the chain.
    let out = Command::cargo_bin("redarm")
        .unwrap()
        .args(args(Some("a")))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains("joint `j2` is off the chain"));
}

#[test]
fn urdf_not_well_formed_and_bad_numbers() {
    let d = tempfile::tempdir().unwrap();
    let f = write(
        d.path(),
        "r.urdf",
        &format!("{URDF_HEAD}  <joint name=\"j1\" type=\"revolute\">\n</robot>\n"),
    );
    check(&f, 7, 1, "not well-formed XML: expected 'joint' tag");
    let f = write(
        d.path(),
        "s.urdf",
        &format!(
            "{URDF_HEAD}  <joint name=\"j1\" type=\"revolute\">\n    <parent link=\"base\"/>\n    <child link=\"a\"/>\n    <origin xyz=\"0 0\"/>\n  </joint>\n</robot>\n"
        ),
    );
    check(&f, 9, 13, "expected 3 finite numbers");
}

#[test]
fn urdf_floating_joint_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let f = write(
        d.path(),
        "r.urdf",
        &format!(
            "{}  <joint name=\"j1\" type=\"floating\">\n    <parent link=\"base\"/>\n    <child link=\"a\"/>\n  </joint>\n</robot>\n",
            URDF_HEAD.replace("  <link name=\"b\"/>\n", "")
        ),
    );
    let g = write(
        d.path(),
        "d.yaml",
        "name: x\nurdf: { file: r.urdf, tip: a }\n",
    );
    rejected(
        &["check", g.to_str().unwrap()],
        &f,
        5,
        3,
        "only revolute, continuous, prismatic and fixed joints",
    );
}

#[test]
fn missing_file_and_bad_samples() {
    let d = tempfile::tempdir().unwrap();
    let out = Command::cargo_bin("redarm")
        .unwrap()
        .args(["check", "/nonexistent/x.yaml"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let design = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("designs/planar-3r.yaml");
    let s = write(d.path(), "s.json", "[{\"q\": [0.0, 1.0]}]");
    rejected(
        &["kin", design.to_str().unwrap(), "--at", s.to_str().unwrap()],
        &s,
        1,
        1,
        "`q` has 2 entries, the robot has 3 joints",
    );
    let s = write(d.path(), "t.json", "[{\"q\": [0.0, 1.0, 2.0]},\n  oops]");
    rejected(
        &["kin", design.to_str().unwrap(), "--at", s.to_str().unwrap()],
        &s,
        2,
        3,
        "not valid JSON",
    );
}

fn scene_rejected(scene: &Path, line: u64, col: u64, phrase: &str) {
    let design = Path::new(env!("CARGO_MANIFEST_DIR")).join("designs/planar-3r.yaml");
    rejected(
        &[
            "eval",
            design.to_str().unwrap(),
            "--resolution",
            "4",
            "--obstacles",
            scene.to_str().unwrap(),
        ],
        scene,
        line,
        col,
        phrase,
    );
}

#[test]
fn scene_unknown_shape() {
    let d = tempfile::tempdir().unwrap();
    let f = write(
        d.path(),
        "s.yaml",
        "planar:\n  - name: a\n    shape: { type: torus, radius: 1 }\n",
    );
    scene_rejected(
        &f,
        3,
        14,
        "unknown variant `torus`, expected one of circle, box, polygon, capsule",
    );
}

#[test]
fn scene_negative_size() {
    let d = tempfile::tempdir().unwrap();
    let f = write(
        d.path(),
        "s.yaml",
        "planar:\n  - name: a\n    shape: { type: box, size: [0.2, -1.0] }\n",
    );
    scene_rejected(
        &f,
        3,
        12,
        "box size y is -1: expected a length from 1e-6 m to 1e4 m",
    );
}

#[test]
fn scene_degenerate_polygon() {
    let d = tempfile::tempdir().unwrap();
    let f = write(
        d.path(),
        "s.yaml",
        "planar:\n  - name: a\n    shape: { type: polygon, points: [[0, 0], [1, 0], [2, 0]] }\n",
    );
    scene_rejected(&f, 3, 12, "degenerate polygon");
    let g = write(
        d.path(),
        "t.yaml",
        "planar:\n  - name: a\n    shape: { type: polygon, points: [[0, 0], [2, 0], [1, 0.5], [2, 2], [0, 2]] }\n",
    );
    scene_rejected(&g, 3, 12, "not convex");
}

#[test]
fn scene_duplicate_name() {
    let d = tempfile::tempdir().unwrap();
    let f = write(
        d.path(),
        "s.yaml",
        "planar:\n  - name: a\n    shape: { type: circle, radius: 0.1 }\n  - name: a\n    shape: { type: circle, radius: 0.2 }\n    pose: { xy: [1, 1] }\n",
    );
    scene_rejected(&f, 4, 5, "duplicate obstacle name `a`");
}

#[test]
fn scene_of_the_wrong_space_and_unknown_field() {
    let d = tempfile::tempdir().unwrap();
    let f = write(
        d.path(),
        "s.yaml",
        "planar:\n  - name: a\n    shape: { type: circle, radius: 0.1 }\n    colour: red\n",
    );
    scene_rejected(&f, 4, 5, "unknown field `colour`");
    let g = write(
        d.path(),
        "t.yaml",
        "spatial:\n  - name: a\n    shape: { type: sphere, radius: 0.1 }\n",
    );
    let design = Path::new(env!("CARGO_MANIFEST_DIR")).join("designs/planar-3r.yaml");
    let out = Command::cargo_bin("redarm")
        .unwrap()
        .args([
            "eval",
            design.to_str().unwrap(),
            "--obstacles",
            g.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("a spatial scene cannot be used with a planar arm"),
        "{err}"
    );
}

/// A grid beyond the memory allowed is refused before anything is allocated (the
/// 10^5-cells-per-axis cube would need petabytes) with exit code 2.
#[test]
fn grid_too_large_for_memory() {
    let design = Path::new(env!("CARGO_MANIFEST_DIR")).join("designs/panda-like-7r.yaml");
    for (res, mem) in [("100000", None), ("64", Some("1M"))] {
        let mut cmd = Command::cargo_bin("redarm").unwrap();
        cmd.args(["eval", design.to_str().unwrap(), "--resolution", res]);
        if let Some(m) = mem {
            cmd.args(["--max-memory", m]);
        }
        let out = cmd.output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(err.contains("lower --resolution"), "{err}");
        assert!(!err.contains("panicked"), "{err}");
    }
}

#[test]
fn unreachable_ik_target_and_bad_point() {
    let design = Path::new(env!("CARGO_MANIFEST_DIR")).join("designs/planar-2r.yaml");
    for (point, phrase) in [
        ("3,0", "unreachable"),
        ("1,x", "`x` is not a finite number"),
        ("1,0,0", "takes X,Y"),
    ] {
        let out = Command::cargo_bin("redarm")
            .unwrap()
            .args(["ik", design.to_str().unwrap(), "--point", point])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(err.contains(phrase), "{point}: {err}");
    }
    // The 2R stretched to its full reach is singular.
    let out = Command::cargo_bin("redarm")
        .unwrap()
        .args(["ik", design.to_str().unwrap(), "--point", "1.5,0"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("singular"));
}

#[test]
fn requirement_on_an_unknown_obstacle_or_without_bounds() {
    let d = tempfile::tempdir().unwrap();
    let wall = Path::new(env!("CARGO_MANIFEST_DIR")).join("obstacles/wall.yaml");
    let f = write(
        d.path(),
        "a.yaml",
        &format!(
            "{PLANAR}    - {{ length: 1.0 }}\n    - {{ length: 1.0 }}\nrequirements:\n  scenes: [{}]\n  resolution: 8\n  figures:\n    - {{ figure: reach_behind_depth, obstacle: door, min: 0.5 }}\n",
            wall.display()
        ),
    );
    check(
        &f,
        10,
        7,
        "no obstacle `door` in the requirement scenes (they have: wall)",
    );
    let g = write(
        d.path(),
        "b.yaml",
        &format!(
            "{PLANAR}    - {{ length: 1.0 }}\nrequirements:\n  figures:\n    - {{ figure: w_free }}\n"
        ),
    );
    check(&g, 7, 7, "needs `min`, `max` or both");
}

/// A very long line (beyond what the diagnostic renderer can lay out) still gives the
/// location and exit 2, without the snippet.
#[test]
fn very_long_line() {
    let d = tempfile::tempdir().unwrap();
    let name = "a".repeat(70_000);
    let f = write(
        d.path(),
        "long.yaml",
        &format!("{{name: {name}, bogus: 1}}\n"),
    );
    check(&f, 1, 70_010, "unknown field `bogus`");
}

/// Joint counts beyond the supported bound are refused in designs and studies before
/// anything is allocated for them.
#[test]
fn too_many_joints() {
    let d = tempfile::tempdir().unwrap();
    let joints = "    - { length: 0.01 }\n".repeat(300);
    let f = write(d.path(), "many.yaml", &format!("{PLANAR}{joints}"));
    check(&f, 3, 3, "at most 256");
    let study = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/designs/study-planar-wall.yaml"
    ))
    .unwrap()
    .replace("choices: [3, 4]", "choices: [3, 9223372036854775807]")
    .replace(
        "base: planar-3r.yaml",
        &format!(
            "base: {}/designs/planar-3r.yaml",
            env!("CARGO_MANIFEST_DIR")
        ),
    );
    let s = write(d.path(), "study.yaml", &study);
    let line = study
        .lines()
        .position(|l| l.contains("joint_count"))
        .unwrap() as u64
        + 1;
    rejected(
        &[
            "study",
            s.to_str().unwrap(),
            "--out",
            d.path().join("out").to_str().unwrap(),
        ],
        &s,
        line,
        5,
        "joint counts from 1 to 256",
    );
}

/// Reports and comparisons are Markdown or HTML; another extension is refused up front.
#[test]
fn report_extension() {
    let d = tempfile::tempdir().unwrap();
    let root = env!("CARGO_MANIFEST_DIR");
    let out = Command::cargo_bin("redarm")
        .unwrap()
        .args([
            "compare",
            &format!("{root}/designs/planar-3r.yaml"),
            &format!("{root}/designs/planar-2r-long.yaml"),
            "--out",
        ])
        .arg(d.path().join("c.pdf"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&out.stderr)
            .contains("expected a .md (Markdown) or .html (HTML) file")
    );
    assert!(!d.path().join("c.pdf").exists());
}

/// Likely unit mistakes are accepted with a warning that gives the location: links over
/// 20 m, revolute limits beyond 4 pi in a radian field (not in a degree field: a joint
/// of several turns), an obstacle out of reach.
#[test]
fn unit_mistakes_warn_with_locations() {
    let d = tempfile::tempdir().unwrap();
    let f = write(
        d.path(),
        "mm.yaml",
        &format!(
            "{PLANAR}    - {{ length: 800 }}\n    - {{ length: 1.0, limits: {{ lower: -160, upper: 160 }} }}\n    - {{ length: 1.0, limits: {{ lower_deg: -800, upper_deg: 800 }} }}\n"
        ),
    );
    let out = Command::cargo_bin("redarm")
        .unwrap()
        .arg("check")
        .arg(&f)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(&format!("{}:4:7: warning: a link of 800 m", f.display())),
        "{err}"
    );
    assert!(
        err.contains(&format!(
            "{}:5:7: warning: lower limit -160 rad is beyond 4 pi",
            f.display()
        )),
        "{err}"
    );
    assert!(!err.contains(&format!("{}:6:", f.display())), "{err}");
    let scene = write(
        d.path(),
        "far.yaml",
        "name: far\nplanar:\n  - name: far\n    shape: { type: box, size: [1, 1] }\n    pose: { xy: [1200, 0] }\n",
    );
    let out = Command::cargo_bin("redarm")
        .unwrap()
        .args([
            "eval",
            concat!(env!("CARGO_MANIFEST_DIR"), "/designs/planar-3r.yaml"),
            "--resolution",
            "8",
            "--obstacles",
        ])
        .arg(&scene)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(&format!(
            "{}:3:5: warning: obstacle `far` is 1199.5000 m from the base",
            scene.display()
        )),
        "{err}"
    );
}

/// Study sizes are refused before anything is allocated: designs per study, Sobol
/// dimensions and seed, worker threads.
#[test]
fn study_resource_limits() {
    let d = tempfile::tempdir().unwrap();
    let root = env!("CARGO_MANIFEST_DIR");
    let base = std::fs::read_to_string(format!("{root}/designs/study-planar-wall.yaml"))
        .unwrap()
        .replace(
            "base: planar-3r.yaml",
            &format!("base: {root}/designs/planar-3r.yaml"),
        )
        .replace(
            "[../obstacles/wall.yaml]",
            &format!("[{root}/obstacles/wall.yaml]"),
        );
    let line = base
        .lines()
        .position(|l| l.starts_with("sampler:"))
        .unwrap() as u64
        + 1;
    let out = d.path().join("out");
    for (i, (from, to, phrase)) in [
        (
            "count: 256",
            "count: 1000000000",
            "a study samples at most 1000000 designs",
        ),
        (
            "count: 256",
            "count: 18446744073709551615",
            "a study samples at most 1000000 designs",
        ),
        (
            "seed: 7",
            "seed: 4294967303",
            "the Sobol sampler's seed is 0 to 4294967295",
        ),
    ]
    .into_iter()
    .enumerate()
    {
        assert!(base.contains(from), "the shipped study changed: {from}");
        let s = write(d.path(), &format!("s{i}.yaml"), &base.replace(from, to));
        rejected(
            &["study", s.to_str().unwrap(), "--out", out.to_str().unwrap()],
            &s,
            line,
            10,
            phrase,
        );
    }
    let s = write(d.path(), "ok.yaml", &base);
    let r = Command::cargo_bin("redarm")
        .unwrap()
        .args([
            "study",
            s.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--threads",
            "20000",
        ])
        .output()
        .unwrap();
    assert_eq!(r.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&r.stderr).contains("expected a thread count from 1 to 1024"));
    assert!(!out.exists(), "nothing written");
}

/// Obstacles per scene and fixed integration steps per motion are bounded, and refused
/// with what the limit is before any work starts.
#[test]
fn scene_and_motion_limits() {
    let d = tempfile::tempdir().unwrap();
    let many = "  - { name: o, shape: { type: circle, radius: 0.1 }, pose: { xy: [5, 5] } }\n"
        .repeat(10_001);
    let scene = write(
        d.path(),
        "many.yaml",
        &format!("name: many\nplanar:\n{many}"),
    );
    let root = env!("CARGO_MANIFEST_DIR");
    rejected(
        &[
            "eval",
            &format!("{root}/designs/planar-3r.yaml"),
            "--obstacles",
            scene.to_str().unwrap(),
        ],
        &scene,
        3,
        3,
        "a scene holds at most 10000",
    );
    for cmd in [
        vec!["torque", "--method", "qp", "--control-step", "1e-9"],
        vec!["track", "--method", "qp", "--control-step", "1e-9"],
    ] {
        let out = Command::cargo_bin("redarm")
            .unwrap()
            .args(&cmd[..1])
            .arg(format!("{root}/designs/planar-3r.yaml"))
            .args(["--path", &format!("{root}/designs/paths/line-3r.yaml")])
            .args(&cmd[1..])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{cmd:?}");
        assert!(
            String::from_utf8_lossy(&out.stderr)
                .contains("steps over the 1.000000 s motion; at most 1e8"),
            "{cmd:?}"
        );
    }
}

/// The memory check honours the process's own limit (an address-space rlimit), not only
/// what the machine has free.
#[test]
fn memory_check_honours_the_rlimit() {
    let bin = assert_cmd::cargo::cargo_bin("redarm");
    let out = std::process::Command::new("bash")
        .arg("-c")
        .arg(format!(
            "ulimit -v 400000; exec {} eval {}/designs/planar-3r.yaml --resolution 3000",
            bin.display(),
            env!("CARGO_MANIFEST_DIR")
        ))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("more than the 409600000 bytes allowed"),
        "{err}"
    );
}

/// A report that cannot be written completely leaves none of its files behind (here the
/// report file itself cannot be created, after its plots were written).
#[test]
fn failed_report_leaves_no_partial_files() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("r.md");
    std::fs::create_dir(&out).unwrap();
    let r = Command::cargo_bin("redarm")
        .unwrap()
        .args([
            "report",
            concat!(env!("CARGO_MANIFEST_DIR"), "/reports/study-planar-wall"),
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(
        r.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&r.stderr)
    );
    let left: Vec<_> = std::fs::read_dir(d.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(
        left,
        vec![std::ffi::OsString::from("r.md")],
        "only the directory that was there"
    );
}

/// A scene with one mesh obstacle of `file` (line 4, column 12 is its shape).
fn mesh_scene(dir: &Path, file: &str) -> PathBuf {
    write(
        dir,
        "cell.yaml",
        &format!(
            "name: cell\nspatial:\n  - name: part\n    shape: {{ type: mesh, file: {file} }}\n"
        ),
    )
}

fn clearance_rejects(dir: &Path, scene: &Path, phrase: &str) {
    let design = concat!(env!("CARGO_MANIFEST_DIR"), "/designs/spatial-4r.yaml");
    let at = write(dir, "at.json", "[{\"q\": [0, 0, 0, 0]}]");
    rejected(
        &[
            "clearance",
            design,
            "--obstacles",
            scene.to_str().unwrap(),
            "--at",
            at.to_str().unwrap(),
        ],
        scene,
        4,
        12,
        phrase,
    );
}

#[test]
fn bad_meshes() {
    let d = tempfile::tempdir().unwrap();
    let tri = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
    // Empty; a NaN vertex; three triangles on one edge; more triangles than allowed.
    let cases: [(&str, Vec<u8>, &str); 4] = [
        ("empty.stl", stl(&[], 0), "no triangles"),
        (
            "nan.stl",
            stl(&[[tri[0], tri[1], [f32::NAN, 1.0, 0.0]]], 1),
            "not a finite number",
        ),
        (
            "fan.stl",
            stl(
                &[
                    [tri[0], tri[1], [0.0, 1.0, 0.0]],
                    [tri[1], tri[0], [0.0, -1.0, 0.0]],
                    [tri[0], tri[1], [0.0, 0.0, 1.0]],
                ],
                3,
            ),
            "not a manifold",
        ),
        ("huge.stl", stl(&[], 5_000_000), "more than the 1000000"),
    ];
    for (name, bytes, phrase) in cases {
        std::fs::write(d.path().join(name), bytes).unwrap();
        let scene = mesh_scene(d.path(), name);
        clearance_rejects(d.path(), &scene, phrase);
        // The message names the mesh file.
        clearance_rejects(d.path(), &scene, name);
    }
    std::fs::write(d.path().join("model.step"), b"ISO-10303-21;").unwrap();
    clearance_rejects(
        d.path(),
        &mesh_scene(d.path(), "model.step"),
        "expected .stl, .obj, .dae or .ply",
    );
    let scene = mesh_scene(d.path(), "missing.stl");
    clearance_rejects(d.path(), &scene, "not found (tried");
    clearance_rejects(
        d.path(),
        &scene,
        &d.path().join("missing.stl").display().to_string(),
    );
}

#[test]
fn missing_package_meshes_name_the_search_path() {
    let d = tempfile::tempdir().unwrap();
    let urdf = write(
        d.path(),
        "arm.urdf",
        "<robot name=\"a\">\n  <link name=\"base\"/>\n  <link name=\"l1\">\n    <collision><geometry><mesh filename=\"package://nopkg/meshes/l1.stl\"/></geometry></collision>\n  </link>\n  <joint name=\"j1\" type=\"revolute\"><parent link=\"base\"/><child link=\"l1\"/><origin xyz=\"0 0 0.1\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>\n</robot>\n",
    );
    let design = write(
        d.path(),
        "arm.yaml",
        "name: a\nurdf: { file: arm.urdf }\ncollision: urdf\ncharacteristic_length: 1\n",
    );
    rejected(
        &["check", design.to_str().unwrap()],
        &urdf,
        4,
        5,
        "no package `nopkg`",
    );
    rejected(
        &["check", design.to_str().unwrap()],
        &urdf,
        4,
        5,
        "--package-path",
    );
    // Without `collision: urdf` the arm falls back to capsules, and says why.
    let bare = write(
        d.path(),
        "bare.yaml",
        "name: a\nurdf: { file: arm.urdf }\ncharacteristic_length: 1\n",
    );
    let out = Command::cargo_bin("redarm")
        .unwrap()
        .args(["check", bare.to_str().unwrap()])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    assert!(
        stderr.contains("capsules of the joint radii instead"),
        "{stderr}"
    );
}

#[test]
fn a_mesh_in_millimetres_draws_a_warning() {
    let d = tempfile::tempdir().unwrap();
    // A 0.2 m cube written in millimetres.
    let tris = box_triangles([300.0; 3], [100.0; 3]);
    std::fs::write(d.path().join("cube-mm.stl"), binary_stl(&tris)).unwrap();
    let scene = mesh_scene(d.path(), "cube-mm.stl");
    let at = write(d.path(), "at.json", "[{\"q\": [0, 0, 0, 0]}]");
    let out = Command::cargo_bin("redarm")
        .unwrap()
        .args([
            "clearance",
            concat!(env!("CARGO_MANIFEST_DIR"), "/designs/spatial-4r.yaml"),
            "--obstacles",
        ])
        .arg(&scene)
        .arg("--at")
        .arg(&at)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    assert!(
        stderr.contains("millimetres") && stderr.contains("scale: 0.001"),
        "{stderr}"
    );
}
