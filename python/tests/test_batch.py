"""Batches equal single calls bit for bit (whether they run serially or in parallel),
and agree with Pinocchio's reference values and with closed forms."""

import json
import math

import numpy as np
import pytest

import redarm

RNG = np.random.default_rng(7)


def configurations(robot, n):
    lo, hi = robot.limits[:, 0], robot.limits[:, 1]
    lo = np.where(np.isfinite(lo), lo, -math.pi)
    hi = np.where(np.isfinite(hi), hi, math.pi)
    return lo + (hi - lo) * RNG.random((n, robot.dof))


@pytest.mark.parametrize("design", ["designs/planar-3r.yaml", "designs/panda-urdf.yaml", "designs/ur5-like-6r.yaml"])
@pytest.mark.parametrize("n", [5, 300])  # below and above the parallel threshold
def test_batch_equals_single_calls(design, n):
    robot = redarm.Robot.load(design)
    q = configurations(robot, n)
    v = RNG.standard_normal((n, robot.dof))
    a = RNG.standard_normal((n, robot.dof))
    fk, jac, crba, g = robot.fk(q), robot.jacobian(q), robot.crba(q), robot.gravity(q)
    tau = robot.rnea(q, v, a)
    m = robot.measures(q)
    assert fk.shape == (n, 4, 4) and jac.shape == (n, 6, robot.dof) and crba.shape == (n, robot.dof, robot.dof)
    for k in range(n):
        assert np.array_equal(fk[k], robot.fk(q[k]))
        assert np.array_equal(jac[k], robot.jacobian(q[k]))
        assert np.array_equal(crba[k], robot.crba(q[k]))
        assert np.array_equal(g[k], robot.gravity(q[k]))
        assert np.array_equal(tau[k], robot.rnea(q[k], v[k], a[k]))
        one = robot.measures(q[k])
        assert m["sigma_min"][k] == one["sigma_min"] and m["rank"][k] == one["rank"]


def test_inverse_dynamics_invariants():
    robot = redarm.Robot.load("designs/panda-urdf.yaml")
    q = configurations(robot, 50)
    v = RNG.standard_normal((50, robot.dof))
    a = RNG.standard_normal((50, robot.dof))
    h = robot.crba(q)
    zero = np.zeros_like(q)
    # tau = H a + C v + g, with C v + g = rnea(q, v, 0) and g = rnea(q, 0, 0).
    tau = robot.rnea(q, v, a)
    bias = robot.rnea(q, v, zero)
    assert np.allclose(tau, np.einsum("nij,nj->ni", h, a) + bias, atol=1e-10)
    assert np.allclose(robot.rnea(q, zero, zero), robot.gravity(q), atol=1e-12)
    for hk in h:
        assert np.allclose(hk, hk.T, atol=1e-14)
        assert np.linalg.eigvalsh(hk).min() > 0


def test_pinocchio_reference_values():
    # tests/data/robots/panda.json holds Pinocchio's values on panda.urdf.
    with open("tests/data/robots/panda.json") as f:
        ref = json.load(f)
    robot = redarm.Robot.load("tests/data/robots/panda.urdf", tip=ref["tool_frame"])
    checked = 0
    for s in ref["samples"]:
        q = np.array(s["q"])
        if "tool_pose" in s:
            assert np.allclose(robot.fk(q), np.array(s["tool_pose"]), atol=1e-9, rtol=0)
            assert np.allclose(robot.jacobian(q), np.array(s["jacobian_world"]), atol=1e-9, rtol=0)
            checked += 1
        if "tau" in s and "v" in s and "a" in s:
            assert np.allclose(robot.rnea(q, s["v"], s["a"]), s["tau"], atol=1e-9, rtol=0)
            checked += 1
        if "inertia" in s:
            assert np.allclose(robot.crba(q), np.array(s["inertia"]), atol=1e-9, rtol=0)
            checked += 1
    assert checked > 0


def test_jacobian_by_finite_differences():
    robot = redarm.Robot.load("designs/spatial-4r.yaml")
    q = configurations(robot, 1)[0]
    j = robot.jacobian(q)
    h = 1e-6
    for i in range(robot.dof):
        dq = np.zeros(robot.dof)
        dq[i] = h
        dp = (robot.fk(q + dq)[:3, 3] - robot.fk(q - dq)[:3, 3]) / (2 * h)
        assert np.allclose(j[:3, i], dp, atol=1e-8)


def test_planar_2r_inverse_kinematics_closed_form():
    robot = redarm.Robot.planar([1.0, 0.7])
    x, y = 1.1, 0.6
    r = robot.ik(point=[x, y])
    c2 = (x * x + y * y - 1.0 - 0.49) / (2 * 0.7)
    want = sorted(math.atan2(s, c2) for s in (math.sqrt(1 - c2 * c2), -math.sqrt(1 - c2 * c2)))
    # The numerical solver stops within its position tolerance (about 1e-9 m).
    assert sorted(r.solutions[:, 1].tolist()) == pytest.approx(want, abs=1e-8)
    for s in r.solutions:
        assert robot.fk(s)[:2, 3] == pytest.approx([x, y], abs=1e-8)


def test_in_memory_evaluation_matches_the_closed_form_area():
    robot = redarm.Robot.planar([1.0, 1.0, 1.0])
    e = redarm.evaluate(robot, tolerance="1%")
    w0 = e.figures["w0"]
    assert abs(w0.value - 9 * math.pi) <= max(w0.error, 1e-9) + 0.01 * 9 * math.pi
    assert w0.unit == "m^2"


def test_in_memory_scene_and_path():
    robot = redarm.Robot.planar([1.0, 1.0, 1.0], home=[0.0, math.pi / 2, -math.pi / 2], limits=[(-3.0, 3.0)] * 3)
    wall = redarm.Obstacle.rectangle("wall", (0.2, 2.0), (1.6, 0.0), margin=0.005)
    scene = redarm.Scene([wall], name="cell")
    assert scene.names == ["wall"] and len(scene) == 1
    e = redarm.evaluate(robot, scene, resolution=9, tolerance="none")
    assert e.report["scenes"] == [{"name": "cell", "file": ""}]
    assert "reach_behind_area[wall]" in e.figures
    path = redarm.Path("over", 2.0).polyline([[1.4, 1.5], [2.0, 1.2]])
    m = redarm.track(robot, path, "nullspace", scene=scene, objectives="joint-limits=1,clearance=1")
    assert m.ok and m.status == "ok"


@pytest.mark.parametrize("design,tip", [("tests/data/robots/ur5.urdf", "tool0"), ("designs/ur5-like-6r.yaml", None)])
def test_ik_many_equals_ik_one_pose_at_a_time(design, tip):
    robot = redarm.Robot.load(design, tip=tip)
    q = configurations(robot, 80)  # above the parallel threshold
    poses = robot.fk(q)
    many = robot.ik_many(poses)
    assert len(many) == len(poses)
    compared = 0
    for k, (pose, sols) in enumerate(zip(poses, many)):
        try:
            one = robot.ik(pose)
        except redarm.IkError as e:
            # ik refuses a pose where every posture is singular; ik_many keeps them.
            assert "singular" in str(e) and len(sols) > 0
            continue
        compared += 1
        assert np.array_equal(sols, one.solutions), k
        # The configuration the pose came from is among the postures, up to whole turns
        # (one representative of each posture is kept within joint limits wider than 2 pi).
        turns = np.remainder(sols - q[k] + np.pi, 2 * np.pi) - np.pi
        assert np.abs(turns).max(axis=1).min() < 1e-8
    assert compared > 60
