"""Bad input raises the layer's exception (all under RedarmError), with file, line and
column where the input came from a file; nothing panics."""

import math

import numpy as np
import pytest

import redarm


def test_the_exceptions_share_one_base():
    for cls in [
        redarm.InputError, redarm.ModelError, redarm.SceneError, redarm.PathError,
        redarm.IkError, redarm.EvalError, redarm.MotionError, redarm.StudyError,
    ]:
        assert issubclass(cls, redarm.RedarmError) and issubclass(cls, Exception)


def test_malformed_yaml_is_located(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\nplanar:\n  links: [1.0, 1.0\n")
    with pytest.raises(redarm.InputError) as e:
        redarm.Robot.load(bad)
    assert e.value.file == str(bad) and e.value.line >= 3 and e.value.column >= 1
    assert str(e.value).startswith(f"{bad}:{e.value.line}:{e.value.column}: ")


def test_unknown_field_is_located(tmp_path):
    bad = tmp_path / "unknown.yaml"
    text = open("designs/planar-3r.yaml").read() + "colour: red\n"
    bad.write_text(text)
    with pytest.raises(redarm.InputError) as e:
        redarm.Robot.load(bad)
    assert e.value.line == text.count("\n") and "colour" in e.value.message


def test_a_scene_given_as_a_design():
    with pytest.raises(redarm.InputError) as e:
        redarm.Robot.load("obstacles/wall.yaml")
    assert (e.value.file, e.value.line, e.value.column) == ("obstacles/wall.yaml", 1, 1)


def test_malformed_urdf_is_located(tmp_path):
    bad = tmp_path / "bad.urdf"
    bad.write_text('<robot name="r">\n  <link name="a"/>\n  <joint name="j" type="revolute">\n</robot>\n')
    with pytest.raises(redarm.InputError) as e:
        redarm.Robot.load(bad)
    assert e.value.file == str(bad) and e.value.line >= 1


def test_missing_file():
    with pytest.raises(redarm.InputError) as e:
        redarm.Robot.load("designs/no-such-design.yaml")
    assert e.value.file == "designs/no-such-design.yaml" and "cannot read" in str(e.value)


def test_zero_length_link_names_the_joint():
    with pytest.raises(redarm.ModelError) as e:
        redarm.Robot.planar([1.0, 0.0])
    assert e.value.part == "joint 1" and "length" in str(e.value)


def test_home_outside_the_limits():
    with pytest.raises(redarm.ModelError) as e:
        redarm.Robot.planar([1.0, 1.0], limits=[(-1.0, 1.0), (-1.0, 1.0)], home=[2.0, 0.0])
    assert e.value.part == "home"


def test_unreachable_target():
    robot = redarm.Robot.load("designs/planar-3r.yaml")
    with pytest.raises(redarm.IkError, match="unreachable"):
        robot.ik(point=[10.0, 0.0])
    with pytest.raises(redarm.IkError):
        robot.selfmotion(point=[10.0, 0.0])


def test_wrong_shapes_and_non_finite_values():
    robot = redarm.Robot.load("designs/planar-3r.yaml")
    with pytest.raises(ValueError, match=r"shape \(3,\) or \(n, 3\), found \(2,\)"):
        robot.fk([0.0, 0.0])
    with pytest.raises(ValueError, match=r"q\[1, 2\] is NaN"):
        robot.fk(np.array([[0.0, 0.0, 0.0], [0.0, 0.0, math.nan]]))
    with pytest.raises(ValueError, match="same shape"):
        robot.rnea(np.zeros((2, 3)), np.zeros(3), np.zeros(3))
    with pytest.raises(ValueError):
        robot.ik()


def test_bad_shapes_and_scenes():
    with pytest.raises(redarm.SceneError):
        redarm.Obstacle.circle("c", -1.0, (0.0, 0.0))
    with pytest.raises(redarm.SceneError):
        redarm.Obstacle.rectangle("", (1.0, 1.0), (0.0, 0.0))
    planar = redarm.Obstacle.circle("c", 0.1, (1.0, 0.0))
    spatial = redarm.Obstacle.sphere("s", 0.1, (1.0, 0.0, 0.0))
    with pytest.raises(redarm.SceneError):
        redarm.Scene([planar, spatial])
    # A planar scene for a spatial arm is refused where it is written.
    with pytest.raises(redarm.InputError):
        redarm.evaluate(redarm.Robot.load("designs/spatial-4r.yaml"), redarm.Scene.load("obstacles/wall.yaml"))


def test_a_grid_too_large_for_memory_is_refused_before_allocating():
    robot = redarm.Robot.load("designs/planar-3r.yaml")
    with pytest.raises(redarm.EvalError, match="bytes"):
        redarm.evaluate(robot, resolution=100_001, tolerance="none", max_memory=1 << 20)


def test_bad_options():
    robot = redarm.Robot.load("designs/planar-3r.yaml")
    path = redarm.Path.load("designs/paths/line-3r.yaml")
    with pytest.raises(ValueError, match="method"):
        redarm.track(robot, path, "teleport")
    with pytest.raises(ValueError, match="tolerance"):
        redarm.evaluate(robot, tolerance="lots")
    with pytest.raises(ValueError, match="start"):
        redarm.track(robot, path, "pinv", start=[0.0])
    with pytest.raises(ValueError, match="law"):
        redarm.Path("p", 1.0, law="sudden")


def test_bad_path_file_is_located(tmp_path):
    bad = tmp_path / "path.yaml"
    bad.write_text("name: p\nsegments: 3\n")
    with pytest.raises(redarm.InputError) as e:
        redarm.Path.load(bad)
    assert e.value.file == str(bad)


def test_bad_study_file_is_located(tmp_path):
    bad = tmp_path / "study.yaml"
    bad.write_text("name: s\nbase: designs/planar-3r.yaml\nparameters: 7\n")
    with pytest.raises(redarm.InputError) as e:
        redarm.study.run(bad, tmp_path / "out")
    assert e.value.file == str(bad) and e.value.line >= 1
