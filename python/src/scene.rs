//! `Obstacle`, `Scene` and `Path`: obstacle scenes and task paths, from files (errors
//! located by file, line and column) or built in memory. Positions in m, angles in rad,
//! in the robot's base frame; spatial orientations as URDF roll-pitch-yaw.

use std::path::PathBuf;

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use redarm::collision::{Obstacle as Core, Obstacles, PlanarShape, SpatialShape, planar_pose};
use redarm::model::frame::pose_xyz_rpy;
use redarm::model::{MeshMode, Robot};
use redarm::spec::error::Location;
use redarm::spec::path::{PathDesc, StartError};
use redarm::spec::scene::SceneDesc;
use redarm::task::path::{Law, PathDef, TaskPath};

use crate::errors;

/// One obstacle: a shape placed in the base frame, with a clearance margin (m).
///
/// Build with the constructors: ``Obstacle.rectangle``, ``Obstacle.circle``,
/// ``Obstacle.polygon`` (planar), ``Obstacle.box``, ``Obstacle.sphere``,
/// ``Obstacle.cylinder``, ``Obstacle.capsule``, ``Obstacle.mesh`` (spatial).
#[pyclass(module = "redarm", frozen, from_py_object)]
#[derive(Clone)]
pub struct Obstacle {
    inner: Kind,
}

#[derive(Clone)]
enum Kind {
    Planar(Core<PlanarShape>),
    Spatial(Core<SpatialShape>),
}

fn planar(
    name: &str,
    shape: PlanarShape,
    at: (f64, f64),
    angle: f64,
    margin: f64,
) -> PyResult<Obstacle> {
    let o = Core::new(name, shape, planar_pose(at.0, at.1, angle))
        .and_then(|o| o.with_margin(margin))
        .map_err(errors::scene)?;
    Ok(Obstacle {
        inner: Kind::Planar(o),
    })
}

fn spatial(
    name: &str,
    shape: SpatialShape,
    at: [f64; 3],
    rpy: [f64; 3],
    margin: f64,
) -> PyResult<Obstacle> {
    let o = Core::new(name, shape, pose_xyz_rpy(at, rpy))
        .and_then(|o| o.with_margin(margin))
        .map_err(errors::scene)?;
    Ok(Obstacle {
        inner: Kind::Spatial(o),
    })
}

#[pymethods]
impl Obstacle {
    /// A planar rectangle of ``size`` (width along x, height along y, m) centred at
    /// ``at``, turned by ``angle`` (rad) about z.
    #[staticmethod]
    #[pyo3(signature = (name, size, at, *, angle=0.0, margin=0.0))]
    fn rectangle(
        name: &str,
        size: (f64, f64),
        at: (f64, f64),
        angle: f64,
        margin: f64,
    ) -> PyResult<Self> {
        let shape = PlanarShape::rectangle([size.0, size.1]).map_err(errors::scene)?;
        planar(name, shape, at, angle, margin)
    }

    /// A planar disc of ``radius`` (m) centred at ``at``.
    #[staticmethod]
    #[pyo3(signature = (name, radius, at, *, margin=0.0))]
    fn circle(name: &str, radius: f64, at: (f64, f64), margin: f64) -> PyResult<Self> {
        let shape = PlanarShape::circle(radius).map_err(errors::scene)?;
        planar(name, shape, at, 0.0, margin)
    }

    /// A convex planar polygon of ``points`` (counter-clockwise, m), placed at ``at``.
    #[staticmethod]
    #[pyo3(signature = (name, points, at=(0.0, 0.0), *, angle=0.0, margin=0.0))]
    fn polygon(
        name: &str,
        points: Vec<[f64; 2]>,
        at: (f64, f64),
        angle: f64,
        margin: f64,
    ) -> PyResult<Self> {
        let shape = PlanarShape::polygon(&points).map_err(errors::scene)?;
        planar(name, shape, at, angle, margin)
    }

    /// A box of ``size`` (x, y, z extents, m) centred at ``at``, oriented by ``rpy``.
    #[staticmethod]
    #[pyo3(name = "box", signature = (name, size, at, *, rpy=[0.0; 3], margin=0.0))]
    fn cuboid(
        name: &str,
        size: [f64; 3],
        at: [f64; 3],
        rpy: [f64; 3],
        margin: f64,
    ) -> PyResult<Self> {
        let shape = SpatialShape::cuboid(size).map_err(errors::scene)?;
        spatial(name, shape, at, rpy, margin)
    }

    /// A sphere of ``radius`` (m) centred at ``at``.
    #[staticmethod]
    #[pyo3(signature = (name, radius, at, *, margin=0.0))]
    fn sphere(name: &str, radius: f64, at: [f64; 3], margin: f64) -> PyResult<Self> {
        let shape = SpatialShape::sphere(radius).map_err(errors::scene)?;
        spatial(name, shape, at, [0.0; 3], margin)
    }

    /// A cylinder of ``radius`` and ``length`` (m, along its z) centred at ``at``.
    #[staticmethod]
    #[pyo3(signature = (name, radius, length, at, *, rpy=[0.0; 3], margin=0.0))]
    fn cylinder(
        name: &str,
        radius: f64,
        length: f64,
        at: [f64; 3],
        rpy: [f64; 3],
        margin: f64,
    ) -> PyResult<Self> {
        let shape = SpatialShape::cylinder(radius, length).map_err(errors::scene)?;
        spatial(name, shape, at, rpy, margin)
    }

    /// A capsule: a segment of ``length`` (m, along its z) swept by a sphere of
    /// ``radius``, centred at ``at``.
    #[staticmethod]
    #[pyo3(signature = (name, length, radius, at, *, rpy=[0.0; 3], margin=0.0))]
    fn capsule(
        name: &str,
        length: f64,
        radius: f64,
        at: [f64; 3],
        rpy: [f64; 3],
        margin: f64,
    ) -> PyResult<Self> {
        let shape = SpatialShape::capsule(length, radius).map_err(errors::scene)?;
        spatial(name, shape, at, rpy, margin)
    }

    /// A mesh file (STL, OBJ, PLY, Collada) scaled by ``scale`` and placed at ``at``;
    /// ``mode``: ``parts`` (default), ``hull``, ``decomposition`` or ``exact``.
    #[staticmethod]
    #[pyo3(signature = (name, file, at=[0.0; 3], *, rpy=[0.0; 3], scale=1.0, mode="parts", margin=0.0))]
    #[allow(clippy::too_many_arguments)]
    fn mesh(
        py: Python<'_>,
        name: &str,
        file: PathBuf,
        at: [f64; 3],
        rpy: [f64; 3],
        scale: f64,
        mode: &str,
        margin: f64,
    ) -> PyResult<Self> {
        let mode: MeshMode = serde_json::from_value(serde_json::Value::String(mode.into()))
            .map_err(|_| {
                PyValueError::new_err(format!(
                    "mode: expected parts, hull, decomposition or exact, found `{mode}`"
                ))
            })?;
        let here = Location::start(&file);
        let mesh = py
            .detach(|| redarm::spec::mesh::read_mesh(&file, [scale; 3], &here))
            .map_err(errors::spec)?;
        spatial(name, SpatialShape::mesh(mesh, mode), at, rpy, margin)
    }

    /// The obstacle's name (unique in a scene).
    #[getter]
    fn name(&self) -> &str {
        match &self.inner {
            Kind::Planar(o) => o.name(),
            Kind::Spatial(o) => o.name(),
        }
    }

    fn __repr__(&self) -> String {
        let space = match &self.inner {
            Kind::Planar(_) => "planar",
            Kind::Spatial(_) => "spatial",
        };
        format!("Obstacle(name={:?}, {space})", self.name())
    }
}

/// Obstacles the arm works among: scene files, or obstacles built in memory.
///
/// ``Scene.load("obstacles/wall.yaml")`` reads a scene file (names unique across the
/// files of one evaluation); ``Scene([Obstacle.rectangle(...)], name="cell")`` builds
/// one. An empty ``Scene()`` has no obstacles.
#[pyclass(module = "redarm", frozen, from_py_object)]
#[derive(Clone)]
pub struct Scene {
    pub descs: Vec<SceneDesc>,
}

#[pymethods]
impl Scene {
    #[new]
    #[pyo3(signature = (obstacles=Vec::new(), *, name="scene"))]
    fn new(obstacles: Vec<Obstacle>, name: &str) -> PyResult<Self> {
        if obstacles.is_empty() {
            return Ok(Self { descs: Vec::new() });
        }
        let mut planar = Vec::new();
        let mut spatial = Vec::new();
        for o in obstacles {
            match o.inner {
                Kind::Planar(p) => planar.push(p),
                Kind::Spatial(s) => spatial.push(s),
            }
        }
        let obstacles = match (planar.is_empty(), spatial.is_empty()) {
            (false, true) => Obstacles::Planar(planar),
            (true, false) => Obstacles::Spatial(spatial),
            _ => {
                return Err(errors::scene(
                    "a scene holds planar or spatial obstacles, not both",
                ));
            }
        };
        let nowhere = Location::new(std::path::Path::new(""), 0, 0);
        let desc = SceneDesc {
            name: name.to_string(),
            path: PathBuf::new(),
            locations: vec![nowhere; obstacles.len()],
            obstacles,
        };
        Ok(Self { descs: vec![desc] })
    }

    /// Read scene files (YAML); raises ``InputError`` located in the file.
    #[staticmethod]
    #[pyo3(signature = (*paths))]
    fn load(py: Python<'_>, paths: Vec<PathBuf>) -> PyResult<Self> {
        let descs = py
            .detach(|| {
                paths
                    .iter()
                    .map(|p| SceneDesc::read(p))
                    .collect::<Result<Vec<_>, _>>()
            })
            .map_err(errors::spec)?;
        Ok(Self { descs })
    }

    /// The obstacles' names.
    #[getter]
    fn names(&self) -> Vec<String> {
        self.descs
            .iter()
            .flat_map(|d| d.obstacles.names_and_margins())
            .map(|(name, _)| name.to_string())
            .collect()
    }

    /// This scene and ``other`` together.
    fn __add__(&self, other: &Scene) -> Self {
        let mut descs = self.descs.clone();
        descs.extend(other.descs.iter().cloned());
        Self { descs }
    }

    fn __len__(&self) -> usize {
        self.descs.iter().map(|d| d.obstacles.len()).sum()
    }

    fn __repr__(&self) -> String {
        format!("Scene({:?})", self.names())
    }
}

impl Scene {
    /// The collision scene for `robot` and the warnings on it (obstacles out of reach,
    /// huge meshes), as the CLI prints them.
    pub fn for_robot(&self, robot: &Robot) -> PyResult<(redarm::collision::Scene, Vec<String>)> {
        let scene = redarm::spec::scene::scene(&self.descs, robot.space).map_err(errors::spec)?;
        let warnings = redarm::spec::scene::lint(robot, &self.descs, &scene);
        Ok((scene, warnings))
    }

    /// The scenes of an optional argument (None: no obstacles).
    pub fn of(scenes: Option<&Bound<'_, PyAny>>) -> PyResult<Scene> {
        let Some(s) = scenes else {
            return Ok(Scene { descs: Vec::new() });
        };
        if let Ok(one) = s.cast::<Scene>() {
            return Ok(one.get().clone());
        }
        let many: Vec<Scene> = s
            .extract()
            .map_err(|_| PyValueError::new_err("scene: expected a Scene or a list of Scenes"))?;
        Ok(Scene {
            descs: many.into_iter().flat_map(|s| s.descs).collect(),
        })
    }
}

/// A task path: a path file (YAML, see ``designs/paths/``), or built in memory from the
/// start pose: ``Path("line", duration=2.0).line([2.0, 0.5])``, with ``polyline``,
/// ``spline``, ``circle`` and ``cycles`` likewise. Points in m, duration in s; the timing
/// law is ``quintic`` (default), ``constant_speed`` or ``trapezoidal`` (with ``ramp``).
#[pyclass(module = "redarm", frozen)]
#[derive(Clone)]
pub struct Path {
    inner: PathKind,
}

#[derive(Clone)]
enum PathKind {
    File(Box<PathDesc>),
    Memory(PathDef),
}

#[pymethods]
impl Path {
    #[new]
    #[pyo3(signature = (name, duration, *, law="quintic", ramp=0.25))]
    fn new(name: &str, duration: f64, law: &str, ramp: f64) -> PyResult<Self> {
        let law = match law {
            "quintic" => Law::Quintic,
            "constant_speed" => Law::ConstantSpeed,
            "trapezoidal" => Law::Trapezoidal { ramp },
            other => {
                return Err(PyValueError::new_err(format!(
                    "law: expected quintic, constant_speed or trapezoidal, found `{other}`"
                )));
            }
        };
        Ok(Self {
            inner: PathKind::Memory(PathDef::new(name, law, duration)),
        })
    }

    /// Read a path file; raises ``InputError`` located in the file.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let desc = py.detach(|| PathDesc::read(&path)).map_err(errors::spec)?;
        Ok(Self {
            inner: PathKind::File(Box::new(desc)),
        })
    }

    /// Then a straight line to ``to``.
    fn line(&self, to: Vec<f64>) -> PyResult<Self> {
        self.then(|d| d.line(&to))
    }

    /// Then straight lines through ``points``.
    fn polyline(&self, points: Vec<Vec<f64>>) -> PyResult<Self> {
        let p: Vec<&[f64]> = points.iter().map(Vec::as_slice).collect();
        self.then(|d| d.polyline(&p))
    }

    /// Then a smooth spline through ``points``.
    fn spline(&self, points: Vec<Vec<f64>>) -> PyResult<Self> {
        let p: Vec<&[f64]> = points.iter().map(Vec::as_slice).collect();
        self.then(|d| d.spline(&p))
    }

    /// Then ``turns`` of a circle about ``centre`` (counter-clockwise for positive).
    #[pyo3(signature = (centre, turns=1.0))]
    fn circle(&self, centre: Vec<f64>, turns: f64) -> PyResult<Self> {
        self.then(|d| d.circle(&centre, turns))
    }

    /// The same path run ``cycles`` times (a closed path).
    fn cycles(&self, cycles: usize) -> PyResult<Self> {
        self.then(|d| d.cycles(cycles))
    }

    /// The path's name.
    #[getter]
    fn name(&self) -> String {
        match &self.inner {
            PathKind::File(d) => d.def.name.clone(),
            PathKind::Memory(d) => d.name.clone(),
        }
    }

    fn __repr__(&self) -> String {
        format!("Path({:?})", self.name())
    }
}

impl Path {
    fn then(&self, f: impl FnOnce(PathDef) -> PathDef) -> PyResult<Self> {
        match &self.inner {
            PathKind::Memory(d) => Ok(Self {
                inner: PathKind::Memory(f(d.clone())),
            }),
            PathKind::File(_) => Err(errors::path(
                "a path read from a file is not extended in code",
            )),
        }
    }

    /// The path placed for `robot` at its start configuration (`start`, else the
    /// file's, else home), and that configuration.
    pub fn task_path(
        &self,
        robot: &Robot,
        start: Option<Vec<f64>>,
    ) -> PyResult<(TaskPath, Vec<f64>)> {
        match &self.inner {
            PathKind::File(desc) => {
                let q0 = desc.start(robot, start).map_err(|e| match e {
                    StartError::Given(m) => PyValueError::new_err(format!("start: {m}")),
                    StartError::File(e) => errors::spec(e),
                })?;
                let pose = redarm::kinematics::tool_pose(&robot.chain, &q0);
                let path = desc.task_path(robot, &pose).map_err(errors::spec)?;
                Ok((path, q0))
            }
            PathKind::Memory(def) => {
                let q0 = start.unwrap_or_else(|| robot.home.clone());
                if q0.len() != robot.dof() {
                    return Err(PyValueError::new_err(format!(
                        "start: {} values, the arm has {} joints",
                        q0.len(),
                        robot.dof()
                    )));
                }
                let pose = redarm::kinematics::tool_pose(&robot.chain, &q0);
                let path = TaskPath::new(def, robot, &pose).map_err(errors::path)?;
                Ok((path, q0))
            }
        }
    }
}
