"""redarm: design and motion programming of kinematically redundant robot manipulators.

The Python face of the Rust library: robots from design YAML or URDF (or built in code),
kinematics and dynamics on numpy arrays (batched, in parallel, GIL released), every
inverse-kinematics solution, self-motion analysis, figures of merit with error
estimates, motions along task paths, and design studies. Each analysis returns the same
report as the command line's ``--json``, value for value.

    >>> import redarm
    >>> robot = redarm.Robot.load("designs/planar-3r.yaml")
    >>> robot.fk(robot.home).shape
    (4, 4)

Units: m, rad, s, kg; frames are the robot's base frame.
"""

from . import study
from ._redarm import (
    SCHEMA_VERSION,
    EvalError,
    IkError,
    InputError,
    ModelError,
    MotionError,
    Obstacle,
    Path,
    PathError,
    RedarmError,
    Robot,
    Scene,
    SceneError,
    StudyError,
    __version__,
    evaluate,
    plan,
    set_package_path,
    torque,
    track,
)
from ._results import Evaluation, Figure, IkResult, Motion, Result, SelfMotion, StudyRun

__all__ = [
    "SCHEMA_VERSION",
    "EvalError",
    "Evaluation",
    "Figure",
    "IkError",
    "IkResult",
    "InputError",
    "ModelError",
    "Motion",
    "MotionError",
    "Obstacle",
    "Path",
    "PathError",
    "RedarmError",
    "Result",
    "Robot",
    "Scene",
    "SceneError",
    "SelfMotion",
    "StudyError",
    "StudyRun",
    "__version__",
    "evaluate",
    "plan",
    "set_package_path",
    "study",
    "torque",
    "track",
]
