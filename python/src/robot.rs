//! `Robot`: a validated arm (from a design YAML, a URDF, or built in memory), with its
//! kinematics and dynamics on numpy arrays. Frames are the base frame's; poses are 4 x 4
//! homogeneous matrices (m); Jacobians are 6 x n with the linear rows (m/s per joint
//! rate) first, then the angular ones (rad/s); torques in N m (N for prismatic joints).

use std::sync::Arc;

use nalgebra::{DMatrix, Matrix6xX, Vector3};
use numpy::{AllowTypeChange, PyArrayLikeDyn, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use redarm::dynamics::batch::{LANES, RneaLanesScratch, rnea_lanes};
use redarm::dynamics::{CrbaScratch, RneaScratch, gravity_torque, inertia_matrix, rnea};
use redarm::kinematics::batch::tool_pose_lanes;
use redarm::kinematics::{Measures, RANK_TOL, jacobian, tool_pose};
use redarm::model::{Frame, Robot as Core, RobotBuilder, Space};
use redarm::task::{Goal, TaskScratch};

use crate::analysis::{finite, goal, pose_of, search_options, solutions_array, warn, wrap};
use crate::arrays::{Rows, map_row_groups, map_rows, rows};
use crate::errors;
use crate::report::{Plots, Report};
use crate::scene::Scene;
use rayon::prelude::*;
use redarm::report::{IkReport, SelfMotionReport};
use redarm::selfmotion::{self, Hold, Lock, SearchScratch};

/// An arm: its joints, limits, home and task, validated once.
///
/// Load one with ``Robot.load("designs/planar-3r.yaml")`` (a design YAML or a URDF) or
/// build one with ``Robot.planar([1.0, 1.0, 1.0])``. Kinematics and dynamics take one
/// configuration ``(dof,)`` or a batch ``(n, dof)``; batches run in parallel with the GIL
/// released.
#[pyclass(module = "redarm", frozen)]
pub struct Robot {
    pub inner: Arc<Core>,
    /// The self-motion search's scratch for full-pose goals (its closed-form and
    /// held-joint detection done once), cloned for each call.
    pose_scratch: std::sync::OnceLock<redarm::selfmotion::SearchScratch>,
}

impl Robot {
    pub fn new(inner: Core) -> Self {
        Self {
            inner: Arc::new(inner),
            pose_scratch: std::sync::OnceLock::new(),
        }
    }

    /// A search scratch for `goal`: a clone of the cached one for a full pose.
    pub fn scratch(&self, goal: &Goal) -> redarm::selfmotion::SearchScratch {
        let robot = &*self.inner;
        if redarm::ik::is_full_pose(robot, goal) {
            let make = || redarm::selfmotion::SearchScratch::new(robot, goal);
            self.pose_scratch.get_or_init(make).clone()
        } else {
            redarm::selfmotion::SearchScratch::new(robot, goal)
        }
    }

    fn q<'a>(
        &self,
        q: &'a PyArrayLikeDyn<'_, f64, AllowTypeChange>,
        what: &str,
    ) -> PyResult<Rows<'a>> {
        rows(q, self.inner.dof(), what)
    }
}

fn write_pose(f: &Frame, out: &mut [f64]) {
    for i in 0..3 {
        for j in 0..3 {
            out[4 * i + j] = f.rot[(i, j)];
        }
        out[4 * i + 3] = f.pos[i];
    }
    out[12..16].copy_from_slice(&[0.0, 0.0, 0.0, 1.0]);
}

/// A matrix into `out`, row by row (numpy's C order).
fn write_rows<R: nalgebra::Dim, C: nalgebra::Dim, S: nalgebra::RawStorage<f64, R, C>>(
    m: &nalgebra::Matrix<f64, R, C, S>,
    out: &mut [f64],
) {
    let cols = m.ncols();
    for (i, row) in out.chunks_exact_mut(cols).enumerate().take(m.nrows()) {
        for (j, o) in row.iter_mut().enumerate() {
            *o = m[(i, j)];
        }
    }
}

#[pymethods]
impl Robot {
    /// Load a design YAML or a URDF (``tip``: the URDF's tool link, where it has several
    /// leaves). Raises ``InputError`` (with ``file``, ``line``, ``column``) on bad input.
    #[staticmethod]
    #[pyo3(signature = (path, tip=None))]
    fn load(py: Python<'_>, path: std::path::PathBuf, tip: Option<String>) -> PyResult<Self> {
        let robot = py
            .detach(|| redarm::spec::load_robot(&path, tip.as_deref()))
            .map_err(errors::spec)?;
        Ok(Self::new(robot))
    }

    /// A planar arm of revolute joints about z with links of ``lengths`` (m).
    ///
    /// ``limits``: one ``(lower, upper)`` pair per joint, rad (default: none);
    /// ``home``: the home configuration, rad (default: zeros); ``radii``: link capsule
    /// radii, m. Raises ``ModelError`` naming the part at fault.
    #[staticmethod]
    #[pyo3(signature = (lengths, *, limits=None, home=None, radii=None, name=None))]
    fn planar(
        lengths: Vec<f64>,
        limits: Option<Vec<(f64, f64)>>,
        home: Option<Vec<f64>>,
        radii: Option<Vec<f64>>,
        name: Option<String>,
    ) -> PyResult<Self> {
        for (i, &l) in lengths.iter().enumerate() {
            let what = format!("the length of link {}", i + 1);
            redarm::model::range::length(l, &what)
                .map_err(|e| errors::model_part(&format!("joint {i}"), e))?;
        }
        let mut b = RobotBuilder::planar(&lengths);
        if let Some(name) = name {
            b = b.name(&name);
        }
        for (i, (lo, hi)) in limits.unwrap_or_default().into_iter().enumerate() {
            b = b.limits(i, lo, hi);
        }
        for (i, r) in radii.unwrap_or_default().into_iter().enumerate() {
            b = b.radius(i, r);
        }
        if let Some(h) = home {
            b = b.home(&h);
        }
        Ok(Self::new(b.build().map_err(errors::model)?))
    }

    /// The design's name.
    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }

    /// Number of joints.
    #[getter]
    fn dof(&self) -> usize {
        self.inner.dof()
    }

    /// ``"planar"`` or ``"spatial"``.
    #[getter]
    fn space(&self) -> &'static str {
        match self.inner.space {
            Space::Planar => "planar",
            Space::Spatial => "spatial",
        }
    }

    /// The task, by name (``position``, ``pose``, ...).
    #[getter]
    fn task(&self) -> &'static str {
        self.inner.task.name()
    }

    /// Degree of redundancy: joints minus task coordinates.
    #[getter]
    fn redundancy(&self) -> isize {
        self.inner.redundancy()
    }

    /// The joints' names.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.inner
            .chain
            .joints()
            .iter()
            .map(|j| j.name.clone())
            .collect()
    }

    /// The home configuration, rad (m for prismatic joints), shape ``(dof,)``.
    #[getter]
    fn home<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        numpy::PyArray1::from_slice(py, &self.inner.home)
    }

    /// Joint limits, shape ``(dof, 2)``: lower, upper (rad or m; infinite where none).
    #[getter]
    fn limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let rows: Vec<Vec<f64>> = (self.inner.chain.joints().iter())
            .map(|j| vec![j.limits.lower, j.limits.upper])
            .collect();
        Ok(numpy::PyArray2::from_vec2(py, &rows)
            .map_err(|e| PyValueError::new_err(e.to_string()))?
            .into_any())
    }

    /// Reach from the base, m (None for an arm with unlimited prismatic joints).
    #[getter]
    fn reach(&self) -> Option<f64> {
        self.inner.chain.reach()
    }

    /// Notes from loading (locked joints, geometry used), as the CLI prints them.
    #[getter]
    fn notes(&self) -> Vec<String> {
        self.inner.notes.clone()
    }

    fn __repr__(&self) -> String {
        let r = &self.inner;
        format!(
            "Robot(name={:?}, dof={}, space={:?}, task={:?})",
            r.name,
            r.dof(),
            self.space(),
            r.task.name()
        )
    }

    /// Tool pose(s): ``(4, 4)`` for ``q`` of shape ``(dof,)``, ``(n, 4, 4)`` for
    /// ``(n, dof)``.
    fn fk<'py>(
        &self,
        py: Python<'py>,
        q: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let chain = &self.inner.chain;
        let q = self.q(&q, "q")?;
        // Whole groups through the batch kernel (bit for bit the scalar poses), the rest one
        // by one.
        map_row_groups(
            py,
            q.batch,
            &[4, 4],
            LANES,
            || (),
            |_, first, rows, out| {
                if rows == LANES {
                    let qs: [&[f64]; LANES] = std::array::from_fn(|l| q.row(first + l));
                    let poses = tool_pose_lanes(chain, &qs);
                    for (pose, o) in poses.iter().zip(out.chunks_exact_mut(16)) {
                        write_pose(pose, o);
                    }
                } else {
                    for (l, o) in out.chunks_exact_mut(16).enumerate() {
                        write_pose(&tool_pose(chain, q.row(first + l)), o);
                    }
                }
            },
        )
    }

    /// Geometric Jacobian(s) of the tool origin, base-frame axes: ``(6, dof)`` or
    /// ``(n, 6, dof)``, linear rows first.
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        q: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (robot, n) = (&*self.inner, self.inner.dof());
        let q = self.q(&q, "q")?;
        map_rows(
            py,
            q.batch,
            &[6, n],
            || (vec![Frame::IDENTITY; n], Matrix6xX::zeros(n)),
            |(frames, jac), k, out| {
                jacobian(&robot.chain, q.row(k), frames, jac);
                write_rows(jac, out);
            },
        )
    }

    /// Inverse dynamics (RNEA): tau = H(q) a + C(q, v) v + g(q), ``(dof,)`` or
    /// ``(n, dof)``; q, v, a of the same shape (rad, rad/s, rad/s^2).
    fn rnea<'py>(
        &self,
        py: Python<'py>,
        q: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
        v: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
        a: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (robot, n) = (&*self.inner, self.inner.dof());
        let (q, v, a) = (self.q(&q, "q")?, self.q(&v, "v")?, self.q(&a, "a")?);
        if q.batch != v.batch || q.batch != a.batch {
            return Err(PyValueError::new_err(
                "q, v and a: expected the same shape, one configuration or the same batch",
            ));
        }
        // Whole groups through the batch kernel (bit for bit the scalar torques), the rest
        // one by one.
        let chain = &robot.chain;
        let g = &robot.gravity;
        let scratch = || (RneaLanesScratch::new(chain), RneaScratch::new(chain));
        map_row_groups(
            py,
            q.batch,
            &[n],
            LANES,
            scratch,
            |(s4, s1), first, rows, out| {
                if rows == LANES {
                    let qs: [&[f64]; LANES] = std::array::from_fn(|l| q.row(first + l));
                    let vs: [&[f64]; LANES] = std::array::from_fn(|l| v.row(first + l));
                    let as_: [&[f64]; LANES] = std::array::from_fn(|l| a.row(first + l));
                    let mut it = out.chunks_exact_mut(n);
                    let mut tau: [&mut [f64]; LANES] =
                        std::array::from_fn(|_| it.next().expect("LANES rows"));
                    rnea_lanes(chain, g, &qs, &vs, &as_, s4, &mut tau);
                } else {
                    for (l, o) in out.chunks_exact_mut(n).enumerate() {
                        let k = first + l;
                        rnea(chain, g, q.row(k), v.row(k), a.row(k), s1, o);
                    }
                }
            },
        )
    }

    /// The joint-space inertia matrix H(q) (CRBA), ``(dof, dof)`` or ``(n, dof, dof)``.
    fn crba<'py>(
        &self,
        py: Python<'py>,
        q: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (robot, n) = (&*self.inner, self.inner.dof());
        let q = self.q(&q, "q")?;
        map_rows(
            py,
            q.batch,
            &[n, n],
            || (CrbaScratch::new(&robot.chain), DMatrix::zeros(n, n)),
            |(s, h), k, out| {
                inertia_matrix(&robot.chain, q.row(k), s, h);
                write_rows(h, out);
            },
        )
    }

    /// Gravity torque g(q), ``(dof,)`` or ``(n, dof)``.
    fn gravity<'py>(
        &self,
        py: Python<'py>,
        q: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (robot, n) = (&*self.inner, self.inner.dof());
        let q = self.q(&q, "q")?;
        map_rows(
            py,
            q.batch,
            &[n],
            || RneaScratch::new(&robot.chain),
            |s, k, out| gravity_torque(robot, q.row(k), s, out),
        )
    }

    /// Singularity measures of the task Jacobian (linear rows divided by the
    /// characteristic length, so unit-free): a dict of ``sigma_min``, ``manipulability``,
    /// ``condition`` and ``rank`` (floats, or arrays of shape ``(n,)`` for a batch) and
    /// ``singular_values`` (``(m,)`` or ``(n, m)``, largest first).
    fn measures<'py>(
        &self,
        py: Python<'py>,
        q: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let (robot, n) = (&*self.inner, self.inner.dof());
        let q = self.q(&q, "q")?;
        let goal = Goal::for_task(robot, Vector3::zeros(), None);
        let m = goal.dim().min(n);
        // sigma_min, manipulability, condition, rank, then the m singular values.
        let all = map_rows(
            py,
            q.batch,
            &[4 + m],
            || (TaskScratch::new(robot, &goal), Measures::empty()),
            |(s, out_m), k, out| {
                s.linearise(robot, &goal, q.row(k));
                s.measures(RANK_TOL, out_m);
                out[0] = out_m.sigma_min;
                out[1] = out_m.manipulability;
                out[2] = out_m.condition;
                out[3] = out_m.rank as f64;
                out[4..].copy_from_slice(&out_m.singular_values[..m]);
            },
        )?;
        let d = PyDict::new(py);
        let column = |k: usize| all.get_item((pyo3::types::PySlice::full(py), k));
        let batch = q.batch.is_some();
        for (k, key) in ["sigma_min", "manipulability", "condition", "rank"]
            .iter()
            .enumerate()
        {
            let v = if batch { column(k)? } else { all.get_item(k)? };
            let v = if *key == "rank" {
                match batch {
                    true => v.call_method1("astype", ("int64",))?,
                    false => v.call_method0("__int__")?,
                }
            } else if batch {
                v
            } else {
                v.call_method0("__float__")?
            };
            d.set_item(key, v)?;
        }
        let sv = match batch {
            true => all.get_item((
                pyo3::types::PySlice::full(py),
                pyo3::types::PySlice::new(py, 4, (4 + m) as isize, 1),
            ))?,
            false => all.get_item(pyo3::types::PySlice::new(py, 4, (4 + m) as isize, 1))?,
        };
        d.set_item("singular_values", sv.call_method0("copy")?)?;
        Ok(d)
    }

    /// Every distinct inverse-kinematics solution for a ``pose`` (a 4 x 4 matrix, or
    /// X,Y,ANGLE / X,Y,Z,ROLL,PITCH,YAW) or a ``point`` (X,Y / X,Y,Z at the task's fixed
    /// orientation): all postures for r = 0 (in closed form where the arm has one), one
    /// per self-motion component for r >= 1. ``lock`` holds joints (``{name or 0-based
    /// index: value}``, rad or m) and solves the arm that remains; ``arm_angle`` (rad)
    /// gives every posture of a spherical-shoulder-and-wrist 7R at that arm angle (as
    /// ``redarm ik --lock`` and ``--arm-angle``). Returns an ``IkResult``: the solutions
    /// as an ``(m, dof)`` array, the report's figures as attributes. Raises ``IkError``
    /// when the target is unreachable or singular, or the hold cannot be searched.
    #[pyo3(signature = (pose=None, *, point=None, lock=None, arm_angle=None, starts=2000, patience=64, seed=0))]
    #[allow(clippy::too_many_arguments)]
    fn ik<'py>(
        &self,
        py: Python<'py>,
        pose: Option<PyArrayLikeDyn<'py, f64, AllowTypeChange>>,
        point: Option<Vec<f64>>,
        lock: Option<&Bound<'py, PyDict>>,
        arm_angle: Option<f64>,
        starts: usize,
        patience: usize,
        seed: u64,
    ) -> PyResult<Bound<'py, PyAny>> {
        let robot = &*self.inner;
        let goal = goal(robot, pose.as_ref(), point, true)?;
        let hold = hold_of(robot, lock, arm_angle)?;
        let opts = search_options(starts, patience, seed);
        let (doc, q) = py
            .detach(|| {
                let found = selfmotion::search_holding(robot, &goal, &hold, &[&robot.home], &opts)
                    .map_err(|e| e.to_string())?;
                let doc = IkReport::of_held(robot, &goal, &found).map_err(|e| e.to_string())?;
                let q: Vec<Vec<f64>> = doc.solutions.iter().map(|s| s.q.clone()).collect();
                Ok::<_, String>((doc, q))
            })
            .map_err(errors::ik)?;
        let solutions = solutions_array(py, &q, robot.dof())?;
        let r = Report::new(py, "ik", &doc, vec![("solutions", solutions)], None)?;
        wrap(py, "IkResult", r)
    }

    /// Every posture for each pose of a batch (``(n, 4, 4)`` matrices or ``(n, k)`` pose
    /// vectors), in parallel with the GIL released: a list of ``(m_i, dof)`` arrays (empty
    /// where a pose is unreachable). The solutions are those of ``ik``, without the
    /// reports and the singularity check (a pose where every posture is singular keeps
    /// them).
    #[pyo3(signature = (poses, *, starts=2000, patience=64, seed=0))]
    fn ik_many<'py>(
        &self,
        py: Python<'py>,
        poses: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
        starts: usize,
        patience: usize,
        seed: u64,
    ) -> PyResult<Vec<Bound<'py, PyAny>>> {
        let robot = &*self.inner;
        let shape = poses.shape().to_vec();
        let (n, each): (usize, Vec<usize>) = match shape.as_slice() {
            [n, 4, 4] => (*n, vec![4, 4]),
            [n, k] => (*n, vec![*k]),
            _ => {
                return Err(PyValueError::new_err(format!(
                    "poses: expected (n, 4, 4) or (n, k), found {}",
                    crate::arrays::shape_text(&shape)
                )));
            }
        };
        let values: Vec<f64> = poses.as_array().iter().copied().collect();
        finite(&values, "poses")?;
        let width: usize = each.iter().product();
        let goals = (values.chunks_exact(width.max(1)).take(n))
            .map(|v| pose_of(robot, v, &each).map(|(x, r)| Goal::pose(robot.space, x, r)))
            .collect::<PyResult<Vec<Goal>>>()?;
        if goals.first().is_some_and(|g| g.dim() > robot.dof()) {
            return Err(errors::ik(format!(
                "a pose prescribes more coordinates than the arm's {} joints",
                robot.dof()
            )));
        }
        let opts = search_options(starts, patience, seed);
        let solve = |s: &mut Option<SearchScratch>, goal: &Goal| -> Vec<Vec<f64>> {
            let s = s.get_or_insert_with(|| self.scratch(goal));
            if let Some(postures) = selfmotion::closed_form_postures(robot, goal, &opts, s) {
                return postures.into_iter().map(|p| p.q).collect();
            }
            let (sm, report) = selfmotion::search(robot, goal, &[&robot.home], &opts, s);
            selfmotion::checked_solutions(&sm, &report, &goal.position)
                .map(|sol| sol.iter().map(|p| p.q.clone()).collect())
                .unwrap_or_default()
        };
        let all: Vec<Vec<Vec<f64>>> = if n < crate::arrays::PARALLEL_FROM {
            let mut s = None;
            goals.iter().map(|g| solve(&mut s, g)).collect()
        } else {
            py.detach(|| {
                goals
                    .par_iter()
                    .map_init(|| None, |s, g| solve(s, g))
                    .collect()
            })
        };
        all.iter()
            .map(|q| solutions_array(py, q, robot.dof()))
            .collect()
    }

    /// The self-motion set at a ``pose`` or ``point``: per component its length, ends,
    /// sigma_min and clearance range (among ``scene``), singular crossings. Returns a
    /// ``SelfMotion`` (the CLI's report; ``plots()`` draws it).
    #[pyo3(signature = (pose=None, *, point=None, scene=None, lock=None, starts=2000, patience=64, seed=0))]
    #[allow(clippy::too_many_arguments)]
    fn selfmotion<'py>(
        &self,
        py: Python<'py>,
        pose: Option<PyArrayLikeDyn<'py, f64, AllowTypeChange>>,
        point: Option<Vec<f64>>,
        scene: Option<&Bound<'py, PyAny>>,
        lock: Option<&Bound<'py, PyDict>>,
        starts: usize,
        patience: usize,
        seed: u64,
    ) -> PyResult<Bound<'py, PyAny>> {
        let robot = self.inner.clone();
        let goal = goal(&robot, pose.as_ref(), point, false)?;
        let (scene, warnings) = Scene::of(scene)?.for_robot(&robot)?;
        warn(py, &warnings)?;
        let hold = hold_of(&robot, lock, None)?;
        let opts = search_options(starts, patience, seed);
        let (sm, report, locks) = py
            .detach(|| match &hold {
                // The robot's kept scratch (its closed form detected once).
                Hold::Nothing => {
                    let mut s = self.scratch(&goal);
                    let (sm, report) =
                        selfmotion::search(&robot, &goal, &[&robot.home], &opts, &mut s);
                    Ok((sm, report, Vec::new()))
                }
                _ => selfmotion::search_holding(&robot, &goal, &hold, &[&robot.home], &opts)
                    .map(|f| (f.set, f.report, f.locks)),
            })
            .map_err(errors::ik)?;
        if sm.is_empty() {
            return Err(errors::ik(
                "unreachable: no configuration within the joint limits reaches it",
            ));
        }
        let doc =
            SelfMotionReport::new(&robot, &scene, &goal, &sm, &report, opts.trace.singular_eps)
                .with_locks(&robot, &locks);
        let title = format!("{}: self-motion at {:?}", robot.name, doc.point);
        let plots: Plots = Box::new(move || {
            redarm::report::plot::self_motion(&robot, &scene, &sm, &title)
                .map(|svg| vec![("selfmotion.svg".to_string(), svg)])
                .map_err(|e| e.to_string())
        });
        let r = Report::new(py, "selfmotion", &doc, vec![], Some(plots))?;
        wrap(py, "SelfMotion", r)
    }
}

/// The hold of ``lock`` (``{joint name or 0-based index: value}``) or ``arm_angle``.
fn hold_of(
    robot: &Core,
    lock: Option<&Bound<'_, PyDict>>,
    arm_angle: Option<f64>,
) -> PyResult<Hold> {
    let lock = lock.filter(|d| !d.is_empty());
    match (lock, arm_angle) {
        (Some(_), Some(_)) => Err(PyValueError::new_err("give lock or arm_angle, not both")),
        (None, Some(psi)) => Ok(Hold::ArmAngle(psi)),
        (None, None) => Ok(Hold::Nothing),
        (Some(d), None) => {
            let mut locks = Vec::with_capacity(d.len());
            for (k, v) in d.iter() {
                let joint = if let Ok(name) = k.extract::<String>() {
                    robot.joint_index(&name).ok_or_else(|| {
                        let names: Vec<&str> = robot
                            .chain
                            .joints()
                            .iter()
                            .map(|j| j.name.as_str())
                            .collect();
                        PyValueError::new_err(format!(
                            "lock: no joint named `{name}`; the joints are: {}",
                            names.join(", ")
                        ))
                    })?
                } else {
                    let i: usize = k.extract().map_err(|_| {
                        PyValueError::new_err("lock: keys are joint names or 0-based indices")
                    })?;
                    if i >= robot.dof() {
                        return Err(PyValueError::new_err(format!(
                            "lock: joint index {i}: expected 0 to {} (the arm has {} joints)",
                            robot.dof() - 1,
                            robot.dof()
                        )));
                    }
                    i
                };
                let value: f64 = v
                    .extract()
                    .map_err(|_| PyValueError::new_err("lock: values are numbers (rad or m)"))?;
                locks.push(Lock { joint, value });
            }
            Ok(Hold::Joints(locks))
        }
    }
}
