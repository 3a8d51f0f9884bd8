"""Type stubs of the redarm package (the native core and the result classes)."""

import os
from typing import Any, Callable, Dict, Iterator, List, NamedTuple, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from . import study as study

__version__: str
SCHEMA_VERSION: int

PathLike = Union[str, "os.PathLike[str]"]
ArrayLike = npt.ArrayLike
Progress = Callable[[int, int], None]
SceneArg = Union["Scene", Sequence["Scene"], None]

class RedarmError(Exception):
    """The base of every error redarm raises."""

class InputError(RedarmError):
    """A file that cannot be read or does not describe a valid object."""

    file: str
    line: int
    column: int
    message: str

class ModelError(RedarmError):
    """A robot that cannot be built; ``part`` names the part at fault."""

    part: str

class SceneError(RedarmError):
    """An obstacle or scene that cannot be built."""

class PathError(RedarmError):
    """A task path that cannot be built or placed at its start."""

class IkError(RedarmError):
    """A target that is unreachable, singular, or not of the task's form."""

class EvalError(RedarmError):
    """Figures of merit that cannot be evaluated."""

class MotionError(RedarmError):
    """A motion (track, plan, torque) that cannot be computed as asked."""

class StudyError(RedarmError):
    """A study that cannot run, resume or merge."""

class Robot:
    """An arm: its joints, limits, home and task, validated once."""

    @staticmethod
    def load(path: PathLike, tip: Optional[str] = None) -> Robot:
        """Load a design YAML or a URDF."""
    @staticmethod
    def planar(
        lengths: Sequence[float],
        *,
        limits: Optional[Sequence[Tuple[float, float]]] = None,
        home: Optional[Sequence[float]] = None,
        radii: Optional[Sequence[float]] = None,
        name: Optional[str] = None,
    ) -> Robot:
        """A planar arm of revolute joints with links of ``lengths`` (m)."""
    name: str
    dof: int
    space: str
    task: str
    redundancy: int
    joint_names: List[str]
    home: np.ndarray
    limits: np.ndarray
    reach: Optional[float]
    notes: List[str]
    def fk(self, q: ArrayLike) -> np.ndarray:
        """Tool pose(s): (4, 4) or (n, 4, 4)."""
    def jacobian(self, q: ArrayLike) -> np.ndarray:
        """Geometric Jacobian(s), base-frame axes: (6, dof) or (n, 6, dof)."""
    def rnea(self, q: ArrayLike, v: ArrayLike, a: ArrayLike) -> np.ndarray:
        """Inverse dynamics tau = H a + C v + g: (dof,) or (n, dof)."""
    def crba(self, q: ArrayLike) -> np.ndarray:
        """Joint-space inertia matrix H: (dof, dof) or (n, dof, dof)."""
    def gravity(self, q: ArrayLike) -> np.ndarray:
        """Gravity torque g(q): (dof,) or (n, dof)."""
    def measures(self, q: ArrayLike) -> Dict[str, Any]:
        """sigma_min, manipulability, condition, rank and singular_values."""
    def ik(
        self,
        pose: Optional[ArrayLike] = None,
        *,
        point: Optional[Sequence[float]] = None,
        lock: Optional[Dict[Union[str, int], float]] = None,
        arm_angle: Optional[float] = None,
        starts: int = 2000,
        patience: int = 64,
        seed: int = 0,
    ) -> IkResult:
        """Every distinct inverse-kinematics solution for a pose or a point."""
    def ik_many(self, poses: ArrayLike, *, starts: int = 2000, patience: int = 64, seed: int = 0) -> List[np.ndarray]:
        """Every posture for each pose of a batch, in parallel."""
    def selfmotion(
        self,
        pose: Optional[ArrayLike] = None,
        *,
        point: Optional[Sequence[float]] = None,
        scene: SceneArg = None,
        lock: Optional[Dict[Union[str, int], float]] = None,
        starts: int = 2000,
        patience: int = 64,
        seed: int = 0,
    ) -> SelfMotion:
        """The self-motion set at a pose or point, component by component."""

class Obstacle:
    """One obstacle: a shape placed in the base frame, with a clearance margin (m)."""

    name: str
    @staticmethod
    def rectangle(name: str, size: Tuple[float, float], at: Tuple[float, float], *, angle: float = 0.0, margin: float = 0.0) -> Obstacle:
        """A planar rectangle."""
    @staticmethod
    def circle(name: str, radius: float, at: Tuple[float, float], *, margin: float = 0.0) -> Obstacle:
        """A planar disc."""
    @staticmethod
    def polygon(
        name: str, points: Sequence[Tuple[float, float]], at: Tuple[float, float] = (0.0, 0.0), *, angle: float = 0.0, margin: float = 0.0
    ) -> Obstacle:
        """A convex planar polygon."""
    @staticmethod
    def box(name: str, size: Sequence[float], at: Sequence[float], *, rpy: Sequence[float] = ..., margin: float = 0.0) -> Obstacle:
        """A box."""
    @staticmethod
    def sphere(name: str, radius: float, at: Sequence[float], *, margin: float = 0.0) -> Obstacle:
        """A sphere."""
    @staticmethod
    def cylinder(name: str, radius: float, length: float, at: Sequence[float], *, rpy: Sequence[float] = ..., margin: float = 0.0) -> Obstacle:
        """A cylinder along its z."""
    @staticmethod
    def capsule(name: str, length: float, radius: float, at: Sequence[float], *, rpy: Sequence[float] = ..., margin: float = 0.0) -> Obstacle:
        """A capsule along its z."""
    @staticmethod
    def mesh(
        name: str,
        file: PathLike,
        at: Sequence[float] = ...,
        *,
        rpy: Sequence[float] = ...,
        scale: float = 1.0,
        mode: str = "parts",
        margin: float = 0.0,
    ) -> Obstacle:
        """A mesh file (STL, OBJ, PLY, Collada)."""

class Scene:
    """Obstacles the arm works among."""

    def __init__(self, obstacles: Sequence[Obstacle] = ..., *, name: str = "scene") -> None: ...
    @staticmethod
    def load(*paths: PathLike) -> Scene:
        """Read scene files (YAML)."""
    names: List[str]
    def __add__(self, other: Scene) -> Scene: ...
    def __len__(self) -> int: ...

class Path:
    """A task path: a path file, or built in memory from the start pose."""

    def __init__(self, name: str, duration: float, *, law: str = "quintic", ramp: float = 0.25) -> None: ...
    @staticmethod
    def load(path: PathLike) -> Path:
        """Read a path file."""
    name: str
    def line(self, to: Sequence[float]) -> Path:
        """Then a straight line."""
    def polyline(self, points: Sequence[Sequence[float]]) -> Path:
        """Then straight lines through points."""
    def spline(self, points: Sequence[Sequence[float]]) -> Path:
        """Then a spline through points."""
    def circle(self, centre: Sequence[float], turns: float = 1.0) -> Path:
        """Then turns of a circle."""
    def cycles(self, cycles: int) -> Path:
        """The path run several times."""

class Result:
    """A report of one analysis: ``report`` (dict), its arrays, its plots."""

    kind: str
    report: Dict[str, Any]
    def to_json(self, indent: Optional[int] = None) -> str: ...
    def plots(self) -> List[Tuple[str, str]]: ...
    def save_plots(self, directory: PathLike) -> List[str]: ...
    def __getattr__(self, name: str) -> Any: ...
    def _repr_html_(self) -> str: ...

class IkResult(Result):
    """Every inverse-kinematics solution found."""

    solutions: np.ndarray
    def __len__(self) -> int: ...
    def __iter__(self) -> Iterator[np.ndarray]: ...
    def __array__(self, dtype: Any = None, copy: Any = None) -> np.ndarray: ...

class SelfMotion(Result):
    """The self-motion set at a point or pose."""

class Figure(NamedTuple):
    """One figure of merit: value, error estimate, unit."""

    value: Optional[float]
    error: Optional[float]
    unit: str

class Evaluation(Result):
    """Figures of merit of a design among obstacles."""

    figures: Dict[str, Figure]
    converged: bool

class Motion(Result):
    """A motion along a task path (track, plan or torque)."""

    ok: bool

class StudyRun:
    """A finished study run: summary, header, rows."""

    summary: Dict[str, Any]
    dir: str
    header: Dict[str, Any]
    rows: List[Dict[str, Any]]
    def __init__(self, summary_json: str) -> None: ...
    def to_pandas(self) -> Any: ...
    def __len__(self) -> int: ...
    def _repr_html_(self) -> str: ...

def evaluate(
    robot: Robot,
    scene: SceneArg = None,
    *,
    tolerance: Union[str, float, None] = None,
    resolution: Optional[int] = None,
    max_nodes: Optional[int] = None,
    starts: Optional[int] = None,
    eps: Optional[float] = None,
    seed: int = 0,
    threads: Optional[int] = None,
    max_memory: Optional[int] = None,
    progress: Optional[Progress] = None,
) -> Evaluation:
    """The figures of merit of robot among scene."""

def track(
    robot: Robot,
    path: Path,
    method: str,
    *,
    start: Optional[Sequence[float]] = None,
    scene: SceneArg = None,
    cycles: Optional[int] = None,
    gain: float = 10.0,
    rank_tol: float = 1e-6,
    dls_threshold: float = 0.05,
    dls_lambda: float = 0.05,
    objectives: str = "joint-limits=1",
    nullspace_gain: float = 1.0,
    weights: Optional[str] = None,
    objective_weights: Optional[Sequence[float]] = None,
    constraint: Optional[str] = None,
    constraint_gain: float = 10.0,
    control_step: float = 1e-3,
    integrator: Optional[str] = None,
    step: Optional[float] = None,
    rtol: float = 1e-10,
    progress: Optional[Progress] = None,
) -> Motion:
    """Follow path with a local redundancy resolution."""

def plan(
    robot: Robot,
    path: Path,
    bvp: str,
    *,
    start: Optional[Sequence[float]] = None,
    scene: SceneArg = None,
    end: Optional[Sequence[float]] = None,
    alpha0: Sequence[float] = ...,
    formulation: str = "direct",
    scan: int = 32,
    nodes: int = 80,
    rtol: float = 1e-10,
    progress: Optional[Progress] = None,
) -> Motion:
    """Velocity-optimal motions along path as a boundary value problem."""

def torque(
    robot: Robot,
    path: Path,
    method: str,
    *,
    start: Optional[Sequence[float]] = None,
    scene: SceneArg = None,
    kp: float = 100.0,
    kv: float = 20.0,
    come_to_rest: bool = False,
    nodes: int = 40,
    control_step: float = 1e-3,
    rtol: float = 1e-9,
    progress: Optional[Progress] = None,
) -> Motion:
    """Joint torques along path under a torque-oriented resolution."""

def set_package_path(paths: Sequence[PathLike]) -> None:
    """Directories that package:// mesh addresses resolve against."""
