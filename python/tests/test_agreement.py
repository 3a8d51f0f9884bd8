"""The Python package returns what the CLI prints with --json, value for value (exact
float equality: both come from the same library and the same serialiser)."""

import json

import numpy as np
import pytest

import redarm


def samples(path):
    with open(path) as f:
        doc = json.load(f)
    return doc["samples"] if isinstance(doc, dict) else doc


@pytest.mark.parametrize(
    "design,at",
    [
        ("designs/planar-3r.yaml", "designs/samples/planar-3r.json"),
        ("designs/panda-urdf.yaml", "designs/samples/panda.json"),
    ],
)
def test_kinematics_and_dynamics_equal_kin_and_dyn(cli, design, at):
    robot = redarm.Robot.load(design)
    kin = cli("kin", design, "--at", at)
    dyn = cli("dyn", design, "--at", at)
    for s, k, d in zip(samples(at), kin, dyn):
        q = np.array(s["q"])
        assert robot.fk(q).tolist() == k["tool_pose"]
        assert robot.jacobian(q).tolist() == k["jacobian_world"]
        m = robot.measures(q)
        assert m["sigma_min"] == k["task"]["sigma_min"]
        assert m["singular_values"].tolist() == k["task"]["singular_values"]
        assert m["rank"] == k["task"]["rank"]
        if "v" in s and "a" in s:
            assert robot.rnea(q, s["v"], s["a"]).tolist() == d["tau"]
        assert robot.crba(q).tolist() == d["inertia"]
        assert robot.gravity(q).tolist() == d["gravity_torque"]


@pytest.mark.parametrize(
    "design,kind,target",
    [
        ("designs/ur5-like-6r.yaml", "point", [0.4, 0.2, 0.3]),
        ("designs/planar-3r.yaml", "point", [1.2, 0.5]),
        ("designs/panda-like-7r.yaml", "pose", [0.4, 0.2, 0.5, 3.14159, 0.0, 0.0]),
    ],
)
def test_ik_equals_cli(cli, design, kind, target):
    robot = redarm.Robot.load(design)
    r = robot.ik(point=target) if kind == "point" else robot.ik(target)
    want = cli("ik", design, f"--{kind}", ",".join(map(str, target)), "--json")
    assert r.report == want
    assert r.solutions.tolist() == [s["q"] for s in want["solutions"]]
    assert r.components == want["components"]


@pytest.mark.parametrize(
    "design,kwargs,flags",
    [
        ("designs/panda-like-7r.yaml", {"lock": {"panda_joint3": 0.3}}, ["--lock", "panda_joint3=0.3"]),
        ("designs/panda-like-7r.yaml", {"lock": {6: 0.5}}, ["--lock", "7=0.5"]),
        ("tests/data/arms/iiwa14-like.yaml", {"arm_angle": 0.5}, ["--arm-angle", "0.5"]),
    ],
)
def test_ik_holding_a_joint_or_the_arm_angle_equals_cli(cli, design, kwargs, flags):
    target = [0.5, 0.1, 0.4, 3.14159, 0.0, 0.0]
    robot = redarm.Robot.load(design)
    r = robot.ik(target, **kwargs)
    want = cli("ik", design, "--pose", ",".join(map(str, target)), *flags, "--json")
    assert r.report == want
    assert r.solutions.tolist() == [s["q"] for s in want["solutions"]]
    assert len(r) >= 1


def test_a_bad_hold_is_refused():
    robot = redarm.Robot.load("designs/panda-like-7r.yaml")
    target = [0.5, 0.1, 0.4, 3.14159, 0.0, 0.0]
    with pytest.raises(ValueError, match="no joint named `elbow`"):
        robot.ik(target, lock={"elbow": 0.0})
    with pytest.raises(ValueError, match="expected 0 to 6"):
        robot.ik(target, lock={7: 0.0})
    with pytest.raises(ValueError, match="not both"):
        robot.ik(target, lock={0: 0.0}, arm_angle=0.1)
    with pytest.raises(redarm.IkError, match="outside its limits"):
        robot.ik(target, lock={3: 0.5})
    with pytest.raises(redarm.IkError, match="no arm angle"):
        robot.ik(target, arm_angle=0.5)


def test_ik_of_a_4x4_pose_equals_its_pose_vector():
    robot = redarm.Robot.load("designs/ur5-like-6r.yaml")
    q = np.array([0.3, -1.0, 1.2, -0.4, 1.1, 0.2])
    pose = robot.fk(q)
    r = robot.ik(pose)
    assert len(r) >= 1
    # Every solution reaches the pose, and the configuration we started from is one.
    for s in r.solutions:
        assert np.allclose(robot.fk(s), pose, atol=1e-9)
    assert min(np.abs(r.solutions - q).max(axis=1)) < 1e-8


def test_selfmotion_equals_cli(cli):
    robot = redarm.Robot.load("designs/planar-3r.yaml")
    wall = redarm.Scene.load("obstacles/wall.yaml")
    r = robot.selfmotion(point=[1.2, 0.5], scene=wall)
    want = cli("selfmotion", "designs/planar-3r.yaml", "--point", "1.2,0.5", "--obstacles", "obstacles/wall.yaml", "--json")
    assert r.report == want
    (name, svg), = r.plots()
    assert name.endswith(".svg") and svg.startswith("<svg")


@pytest.mark.parametrize(
    "design,scene,args,kwargs",
    [
        ("designs/planar-3r.yaml", "obstacles/wall.yaml", ["--resolution", "9", "--tolerance", "none"], dict(resolution=9, tolerance="none")),
        (
            "designs/planar-3r.yaml",
            "obstacles/window.yaml",
            ["--resolution", "9", "--tolerance", "5%", "--max-nodes", "17"],
            dict(resolution=9, tolerance="5%", max_nodes=17),
        ),
        ("designs/spatial-4r.yaml", "obstacles/table.yaml", ["--resolution", "5", "--tolerance", "none"], dict(resolution=5, tolerance="none")),
    ],
)
def test_evaluate_equals_eval(cli, design, scene, args, kwargs):
    robot = redarm.Robot.load(design)
    e = redarm.evaluate(robot, redarm.Scene.load(scene), **kwargs)
    want = cli("eval", design, "--obstacles", scene, *args, "--json")
    assert e.report == want
    f = e.figures
    assert f["w0"].value == want["figures"]["w0"]["value"]
    assert f["w0"].error == want["figures"]["w0"]["error"]
    assert f["w0"].unit == want["grid"]["unit"]


@pytest.mark.parametrize("method", ["pinv", "nullspace", "extended-jacobian"])
def test_track_equals_cli(cli, method):
    robot = redarm.Robot.load("designs/planar-3r.yaml")
    m = redarm.track(robot, redarm.Path.load("designs/paths/line-3r.yaml"), method)
    want = cli("track", "designs/planar-3r.yaml", "--path", "designs/paths/line-3r.yaml", "--method", method, "--json")
    assert m.report == want
    assert m.ok


def test_track_qp_among_obstacles_equals_cli(cli):
    robot = redarm.Robot.load("designs/planar-3r.yaml")
    wall = redarm.Scene.load("obstacles/wall.yaml")
    m = redarm.track(robot, redarm.Path.load("designs/paths/line-3r.yaml"), "qp", control_step=0.01, scene=wall)
    want = cli(
        "track", "designs/planar-3r.yaml", "--path", "designs/paths/line-3r.yaml", "--method", "qp",
        "--control-step", "0.01", "--obstacles", "obstacles/wall.yaml", "--json",
    )
    assert m.report == want


def test_plan_equals_cli(cli):
    robot = redarm.Robot.load("designs/planar-3r.yaml")
    p = redarm.plan(robot, redarm.Path.load("designs/paths/line-3r.yaml"), "natural", scan=8, nodes=20)
    want = cli(
        "plan", "designs/planar-3r.yaml", "--path", "designs/paths/line-3r.yaml", "--bvp", "natural",
        "--scan", "8", "--nodes", "20", "--json",
    )
    assert p.report == want


@pytest.mark.parametrize("method", ["iwpi", "uns"])
def test_torque_equals_cli(cli, method):
    robot = redarm.Robot.load("designs/planar-3r.yaml")
    t = redarm.torque(robot, redarm.Path.load("designs/paths/line-3r.yaml"), method)
    want = cli("torque", "designs/planar-3r.yaml", "--path", "designs/paths/line-3r.yaml", "--method", method, "--json")
    assert t.report == want


SMALL_STUDY = """name: small
base: designs/planar-3r.yaml
scenes: [obstacles/wall.yaml]
parameters:
  - { name: l1, type: length, joint: 1, min: 0.6, max: 1.4 }
  - { name: t3, type: joint_type, joint: 3, choices: [revolute, prismatic] }
objective:
  - { figure: w_free, weight: 1.0 }
  - { figure: reach_behind_area, obstacle: wall, weight: 2.0 }
pareto:
  - { figure: w_free, sense: max }
  - { figure: excluded, sense: min }
sampler: { type: sobol, count: 4, seed: 3 }
evaluation: { resolution: 9, tolerance: none }
"""


def small_study(tmp_path):
    for f in ["designs/planar-3r.yaml", "obstacles/wall.yaml"]:
        (tmp_path / f).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / f).write_bytes(open(f, "rb").read())
    study = tmp_path / "small.yaml"
    study.write_text(SMALL_STUDY)
    return study


def test_study_writes_what_the_cli_writes(cli, tmp_path):
    study = small_study(tmp_path)
    run = redarm.study.run(study, tmp_path / "py")
    want = cli("study", str(study), "--out", str(tmp_path / "cli"), "--json")
    assert {k: v for k, v in run.summary.items() if k != "dir"} == {k: v for k, v in want.items() if k != "dir"}
    assert (tmp_path / "py" / "results.jsonl").read_bytes() == (tmp_path / "cli" / "results.jsonl").read_bytes()
    assert (tmp_path / "py" / "results.csv").read_bytes() == (tmp_path / "cli" / "results.csv").read_bytes()
    # The front and the sensitivities at its points, as the CLI writes them.
    for f in ["front.json", "sensitivity.json"]:
        assert (tmp_path / "py" / f).read_bytes() == (tmp_path / "cli" / f).read_bytes(), f
    assert len(run.rows) == 4 and [r["index"] for r in run.rows] == [0, 1, 2, 3]
    assert run.header["study"] == "small"
