//! The library's analyses from Python, each returning the CLI's report (`Report`):
//! inverse kinematics and self-motion (methods of `Robot`), figures of merit
//! (`evaluate`), motions along task paths (`track`, `plan`, `torque`) and studies
//! (`run_study`). Long calls run with the GIL released and stop on Ctrl-C.

use std::sync::Arc;

use nalgebra::{Matrix3, Vector3};
use numpy::{AllowTypeChange, PyArrayLikeDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use redarm::fom::{self, EvalOptions};
use redarm::model::{Robot as Core, Stop, Task};
use redarm::report::{EvalReport, PlanReport, SceneRef, TorqueReport, TrackReport};
use redarm::selfmotion::SearchOptions;
use redarm::task::Goal;

use crate::errors;
use crate::report::{Plots, Report, interruptible};
use crate::robot::Robot;
use crate::scene::{Path, Scene};

/// The CLI's complete self-motion search (`--starts`, `--patience`, `--seed`).
pub(crate) fn search_options(starts: usize, patience: usize, seed: u64) -> SearchOptions {
    SearchOptions::complete_search(starts, patience, seed)
}

/// A pose given as a 4 x 4 matrix, or as X,Y,ANGLE (planar) / X,Y,Z,ROLL,PITCH,YAW.
pub(crate) fn pose_of(
    robot: &Core,
    values: &[f64],
    shape: &[usize],
) -> PyResult<(Vector3<f64>, Matrix3<f64>)> {
    if shape == [4, 4] {
        let m = |i: usize, j: usize| values[4 * i + j];
        let x = Vector3::new(m(0, 3), m(1, 3), m(2, 3));
        let r = Matrix3::from_fn(m);
        let orthonormal =
            (r.transpose() * r - Matrix3::identity()).norm() < 1e-9 && r.determinant() > 0.0;
        if !orthonormal {
            return Err(errors::ik(
                "pose: the rotation block of the 4 x 4 pose is not a rotation",
            ));
        }
        return Ok((x, r));
    }
    redarm::task::pose_of(robot.space, values).map_err(|e| errors::ik(format!("pose: {e}")))
}

pub(crate) fn finite(values: &[f64], what: &str) -> PyResult<()> {
    match values.iter().find(|v| !v.is_finite()) {
        Some(v) => Err(PyValueError::new_err(format!("{what}: {v} is not finite"))),
        None => Ok(()),
    }
}

/// The goal of `pose` or `point` (one of them), as `ik` and `selfmotion` take it.
pub(crate) fn goal(
    robot: &Core,
    pose: Option<&PyArrayLikeDyn<'_, f64, AllowTypeChange>>,
    point: Option<Vec<f64>>,
    for_ik: bool,
) -> PyResult<Goal> {
    let goal = match (pose, point) {
        (Some(p), None) => {
            let values: Vec<f64> = p.as_array().iter().copied().collect();
            finite(&values, "pose")?;
            let (x, r) = pose_of(robot, &values, p.shape())?;
            Goal::pose(robot.space, x, r)
        }
        (None, Some(p)) => {
            finite(&p, "point")?;
            let x = redarm::task::point_of(robot.space, &p)
                .map_err(|e| errors::ik(format!("point: {e}")))?;
            if for_ik && robot.task == Task::Pose {
                Goal::position(robot.space, x)
            } else {
                Goal::for_task(robot, x, None)
            }
        }
        _ => return Err(PyValueError::new_err("give one of pose or point")),
    };
    if goal.dim() > robot.dof() {
        return Err(errors::ik(format!(
            "the goal prescribes {} coordinates; the arm has {} joints",
            goal.dim(),
            robot.dof()
        )));
    }
    Ok(goal)
}

pub(crate) fn solutions_array<'py>(
    py: Python<'py>,
    q: &[Vec<f64>],
    dof: usize,
) -> PyResult<Bound<'py, PyAny>> {
    let flat: Vec<f64> = q.iter().flatten().copied().collect();
    Ok(numpy::PyArray1::from_vec(py, flat)
        .reshape([q.len(), dof])?
        .into_any())
}

/// `report` wrapped in the Python class `class` of `redarm._results`.
pub(crate) fn wrap<'py>(
    py: Python<'py>,
    class: &str,
    report: Report,
) -> PyResult<Bound<'py, PyAny>> {
    let cls = py.import("redarm._results")?.getattr(class)?;
    cls.call1((Bound::new(py, report)?,))
}

/// Warnings (obstacles out of reach, huge meshes) as Python warnings.
pub(crate) fn warn(py: Python<'_>, warnings: &[String]) -> PyResult<()> {
    if warnings.is_empty() {
        return Ok(());
    }
    let w = py.import("warnings")?;
    for m in warnings {
        w.call_method1(
            "warn",
            (
                m.as_str(),
                py.get_type::<pyo3::exceptions::PyUserWarning>(),
                2,
            ),
        )?;
    }
    Ok(())
}

/// A tolerance argument: None (the default for the space), ``"none"``, ``"0.2%"`` (of
/// W0), or a number in the figure's unit.
fn tolerance(t: Option<&Bound<'_, PyAny>>) -> PyResult<Option<Option<fom::Tolerance>>> {
    let Some(t) = t else { return Ok(None) };
    let text = match t.extract::<f64>() {
        Ok(v) => format!("{v}"),
        Err(_) => t.extract::<String>().map_err(|_| {
            PyValueError::new_err(
                "tolerance: expected a number, a percentage such as \"0.2%\", or \"none\"",
            )
        })?,
    };
    let s: redarm::spec::tolerance::ToleranceSetting = text
        .parse()
        .map_err(|e| PyValueError::new_err(format!("tolerance: {e}")))?;
    Ok(Some(s.0))
}

/// The figures of merit of ``robot`` among ``scene`` (a ``Scene``, a list of them, or
/// None), as ``redarm eval`` computes them, with its options and defaults: refined
/// (doubling the nodes per axis from ``resolution``: 33 planar, 25 spatial) until every
/// error estimate is within ``tolerance`` (``"0.2%"`` of W0 planar, ``"5%"`` spatial; a
/// number in the figure's unit; ``"none"``: no refinement), never beyond ``max_nodes``
/// (300 000); ``eps``: the sigma_min threshold of the singular figures (0.02);
/// ``starts``: random IK starts per node; ``max_memory``: bytes a grid may take (what is
/// available). Returns an ``Evaluation``: each figure with value, error and unit, the
/// CLI's report, and the workspace maps. ``progress(done, total)`` is called as lattice
/// lines finish; Ctrl-C stops it (``KeyboardInterrupt``).
#[pyfunction]
#[pyo3(signature = (robot, scene=None, *, tolerance=None, resolution=None, max_nodes=None, starts=None, eps=None, seed=0, threads=None, max_memory=None, progress=None))]
#[allow(clippy::too_many_arguments)]
pub fn evaluate<'py>(
    py: Python<'py>,
    robot: &Robot,
    scene: Option<&Bound<'py, PyAny>>,
    tolerance: Option<&Bound<'py, PyAny>>,
    resolution: Option<usize>,
    max_nodes: Option<usize>,
    starts: Option<usize>,
    eps: Option<f64>,
    seed: u64,
    threads: Option<usize>,
    max_memory: Option<u64>,
    progress: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let core = robot.inner.clone();
    let scenes = Scene::of(scene)?;
    let (scene, warnings) = scenes.for_robot(&core)?;
    warn(py, &warnings)?;
    let mut opts = EvalOptions::single(core.space);
    opts.resolution = resolution.unwrap_or(opts.resolution);
    if let Some(t) = self::tolerance(tolerance)? {
        opts.tolerance = t;
    }
    opts.max_nodes = max_nodes.unwrap_or(fom::DEFAULT_MAX_NODES);
    opts.search.ik.starts = starts.unwrap_or(opts.search.ik.starts);
    opts.eps = eps.unwrap_or(fom::DEFAULT_EPS);
    opts.seed = seed;
    opts.threads = threads;
    opts.memory_limit = max_memory.unwrap_or(opts.memory_limit);
    opts.search.ik.seed = seed;
    let stop = Stop::new();
    opts.stop = Some(stop.clone());
    let scene = Arc::new(scene);
    let (r, s, o) = (core.clone(), scene.clone(), opts.clone());
    let e = interruptible(py, progress, &stop, true, move |p| {
        fom::evaluate(&r, &s, &o, p)
    })?
    .map_err(errors::eval)?;
    let doc = EvalReport::new(&core, scene_refs(&scenes), &opts, &e);
    let figures = named_figures(&e.figures, core.space)
        .into_pyobject(py)?
        .into_any();
    let plots: Plots = Box::new(move || {
        let arms = e.drawn_postures(&core, &scene, &opts);
        redarm::report::plot::workspace_maps(&core, &scene, &e, &arms, &core.name)
            .map_err(|e| e.to_string())
    });
    let r = Report::new(py, "eval", &doc, vec![("figures", figures)], Some(plots))?;
    wrap(py, "Evaluation", r)
}

/// Every named figure ([`redarm::study::named_figures`]) as (name, value, error, unit).
fn named_figures(
    f: &fom::Figures,
    space: redarm::model::Space,
) -> Vec<(String, f64, f64, &'static str)> {
    redarm::study::named_figures(f, space)
        .into_iter()
        .map(|(name, m, unit)| (name, m.value, m.error, unit))
        .collect()
}

fn scene_refs(scenes: &Scene) -> Vec<SceneRef> {
    SceneRef::of(&scenes.descs)
}

/// Follow ``path`` with a local redundancy resolution (``method``: pinv, dls,
/// nullspace, wpinv, extended-jacobian or qp), as ``redarm track`` does; options as its
/// flags (``objectives="joint-limits=1,clearance=1"``, ``weights="inertia"``, ...).
/// Returns a ``Motion`` (the CLI's report, its plots).
#[pyfunction]
#[pyo3(signature = (robot, path, method, *, start=None, scene=None, cycles=None, gain=10.0, rank_tol=1e-6, dls_threshold=0.05, dls_lambda=0.05, objectives="joint-limits=1", nullspace_gain=1.0, weights=None, objective_weights=None, constraint=None, constraint_gain=10.0, control_step=1e-3, integrator=None, step=None, rtol=1e-10, progress=None))]
#[allow(clippy::too_many_arguments)]
pub fn track<'py>(
    py: Python<'py>,
    robot: &Robot,
    path: &Path,
    method: &str,
    start: Option<Vec<f64>>,
    scene: Option<&Bound<'py, PyAny>>,
    cycles: Option<usize>,
    gain: f64,
    rank_tol: f64,
    dls_threshold: f64,
    dls_lambda: f64,
    objectives: &str,
    nullspace_gain: f64,
    weights: Option<&str>,
    objective_weights: Option<Vec<f64>>,
    constraint: Option<&str>,
    constraint_gain: f64,
    control_step: f64,
    integrator: Option<&str>,
    step: Option<f64>,
    rtol: f64,
    progress: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    use redarm::resolve::track::{TrackOptions, TrackStatus};
    use redarm::resolve::{Constraint, Method, Objectives, Options, Weights};
    let bad = |what: &str, e: String| PyValueError::new_err(format!("{what}: {e}"));
    let method: Method = method
        .parse()
        .map_err(|e: redarm::resolve::parse::ParseError| bad("method", e.to_string()))?;
    let objectives: Objectives = objectives
        .parse()
        .map_err(|e: redarm::resolve::parse::ParseError| bad("objectives", e.to_string()))?;
    let weights: Weights = match weights {
        None => Weights::Uniform,
        Some(w) => w
            .parse()
            .map_err(|e: redarm::resolve::parse::ParseError| bad("weights", e.to_string()))?,
    };
    let constraint: Option<Constraint> =
        match constraint {
            None => None,
            Some(c) => Some(c.parse().map_err(|e: redarm::resolve::parse::ParseError| {
                bad("constraint", e.to_string())
            })?),
        };
    let core = robot.inner.clone();
    let (task, q0, scene) = setup(py, &core, path, start, scene)?;
    let step_h = step.unwrap_or(control_step);
    let constraint = Constraint::or_optimal(
        constraint.as_ref(),
        objective_weights.as_deref(),
        core.dof(),
    );
    let integrator = match integrator {
        None => None,
        Some(name) => Some(
            redarm::dynamics::Integrator::named(name, step_h, rtol).ok_or_else(|| {
                bad(
                    "integrator",
                    format!("expected dp5, rk4 or euler, found `{name}`"),
                )
            })?,
        ),
    };
    let opts = TrackOptions {
        resolve: Options {
            method,
            rank_tol,
            dls_threshold,
            dls_lambda,
            objectives,
            nullspace_gain,
            weights,
            constraint,
            constraint_gain,
            ..Options::default()
        },
        gain,
        integrator,
        rtol,
        control_step,
        cycles,
        ..TrackOptions::default()
    };
    let (r, t, s, o) = (core.clone(), Arc::new(task), Arc::new(scene), opts.clone());
    let (t2, s2) = (t.clone(), s.clone());
    let result = interruptible(py, progress, &Stop::new(), false, move |_| {
        let scene_ref = redarm::collision::checks_anything(&r, &s2).then_some(&*s2);
        redarm::resolve::track::track(&r, &t2, &q0, &o, scene_ref)
    })?
    .map_err(errors::motion)?;
    let name = opts.resolve.method.name();
    let doc = TrackReport::new(&core, &t, name, &result);
    let ok = result.status == TrackStatus::Ok;
    let plots: Plots = Box::new(move || {
        redarm::report::motion::track_plots(&core, &s, &t, &result, name).map_err(|e| e.to_string())
    });
    motion(py, "track", &doc, ok, plots)
}

/// Velocity-optimal motions along ``path`` as a boundary value problem (``bvp``:
/// initial, natural, two-point or periodic), every shooting solution with its cost, as
/// ``redarm plan`` does. Returns a ``Motion``.
#[pyfunction]
#[pyo3(signature = (robot, path, bvp, *, start=None, scene=None, end=None, alpha0=vec![0.0], formulation="direct", scan=32, nodes=80, rtol=1e-10, progress=None))]
#[allow(clippy::too_many_arguments)]
pub fn plan<'py>(
    py: Python<'py>,
    robot: &Robot,
    path: &Path,
    bvp: &str,
    start: Option<Vec<f64>>,
    scene: Option<&Bound<'py, PyAny>>,
    end: Option<Vec<f64>>,
    alpha0: Vec<f64>,
    formulation: &str,
    scan: usize,
    nodes: usize,
    rtol: f64,
    progress: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    use redarm::plan::{Bvp, BvpKind, Formulation, PlanOptions};
    let kind: BvpKind = bvp
        .parse()
        .map_err(|e: String| PyValueError::new_err(format!("bvp: {e}")))?;
    let formulation: Formulation = formulation
        .parse()
        .map_err(|e| PyValueError::new_err(format!("formulation: {e}")))?;
    if !(rtol > 0.0 && rtol < 0.01) {
        return Err(PyValueError::new_err(format!(
            "rtol: expected a value in (0, 0.01), found {rtol}"
        )));
    }
    let core = robot.inner.clone();
    let (task, q0, scene) = setup(py, &core, path, start, scene)?;
    let opts = PlanOptions {
        bvp: Bvp::of(kind, &alpha0, end.as_deref()),
        formulation,
        scan: scan.clamp(4, 100_000),
        transcription_nodes: nodes.min(100_000),
        rtol,
        ..PlanOptions::default()
    };
    let (r, o) = (core.clone(), opts.clone());
    let name = task.name.clone();
    let p = interruptible(py, progress, &Stop::new(), false, move |_| {
        redarm::plan::solve(&r, &task, &q0, &o)
    })?
    .map_err(errors::motion)?;
    let doc = PlanReport::new(&core, &name, &p, opts.formulation).with_clearance(&core, &scene, &p);
    let ok = !p.solutions.is_empty();
    let plots: Plots = Box::new(move || {
        redarm::report::motion::plan_plots(&core, &scene, &name, &p).map_err(|e| e.to_string())
    });
    motion(py, "plan", &doc, ok, plots)
}

/// The joint torques along ``path`` under a torque-oriented resolution (``method``:
/// upi, iwpi, uns, wns, global or qp), as ``redarm torque`` computes them. Returns a
/// ``Motion``.
#[pyfunction]
#[pyo3(signature = (robot, path, method, *, start=None, scene=None, kp=100.0, kv=20.0, come_to_rest=false, nodes=40, control_step=1e-3, rtol=1e-9, progress=None))]
#[allow(clippy::too_many_arguments)]
pub fn torque<'py>(
    py: Python<'py>,
    robot: &Robot,
    path: &Path,
    method: &str,
    start: Option<Vec<f64>>,
    scene: Option<&Bound<'py, PyAny>>,
    kp: f64,
    kv: f64,
    come_to_rest: bool,
    nodes: usize,
    control_step: f64,
    rtol: f64,
    progress: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    use redarm::torque::{TorqueMethod, TorqueOptions, TorqueStatus};
    let method: TorqueMethod = method
        .parse()
        .map_err(|e| PyValueError::new_err(format!("method: {e}")))?;
    let core = robot.inner.clone();
    let (task, q0, scene) = setup(py, &core, path, start, scene)?;
    let opts = TorqueOptions {
        method,
        kp,
        kv,
        rtol,
        come_to_rest,
        nodes: nodes.clamp(4, 10_000),
        control_step,
    };
    let qdot0 = vec![0.0; core.dof()];
    let r = core.clone();
    let name = task.name.clone();
    let result = interruptible(py, progress, &Stop::new(), false, move |_| {
        redarm::torque::solve(&r, &task, &q0, &qdot0, &opts)
    })?
    .map_err(errors::motion)?;
    let doc = TorqueReport::new(&core, &name, &result).with_clearance(&core, &scene, &result);
    let ok = result.status == TorqueStatus::Ok;
    let plots: Plots = Box::new(move || {
        redarm::report::motion::torque_plots(&core, &name, &[&result]).map_err(|e| e.to_string())
    });
    motion(py, "torque", &doc, ok, plots)
}

/// What the commands along a path share: the path placed at its start configuration
/// (`start`, the file's, or home), that configuration, and the scene (its warnings as
/// Python warnings).
fn setup(
    py: Python<'_>,
    robot: &Core,
    path: &Path,
    start: Option<Vec<f64>>,
    scene: Option<&Bound<'_, PyAny>>,
) -> PyResult<(
    redarm::task::path::TaskPath,
    Vec<f64>,
    redarm::collision::Scene,
)> {
    let (task, q0) = path.task_path(robot, start)?;
    let (scene, warnings) = Scene::of(scene)?.for_robot(robot)?;
    warn(py, &warnings)?;
    Ok((task, q0, scene))
}

/// A motion's report (`kind`: track, plan or torque) as a `Motion`, with `ok` (the CLI's
/// exit status 0) and its plots.
fn motion<'py>(
    py: Python<'py>,
    kind: &'static str,
    doc: &impl serde::Serialize,
    ok: bool,
    plots: Plots,
) -> PyResult<Bound<'py, PyAny>> {
    let ok = pyo3::types::PyBool::new(py, ok).to_owned().into_any();
    let r = Report::new(py, kind, doc, vec![("ok", ok)], Some(plots))?;
    wrap(py, "Motion", r)
}

/// Run (or, with ``resume``, continue) a design study as ``redarm study`` does: every
/// design evaluated in parallel, rows streamed to the journal, ``results.jsonl`` and
/// ``results.csv`` written into ``out`` (default ``studies/<name>``), then the study's
/// optimiser, its Pareto search, front and sensitivities (``front.json``,
/// ``sensitivity.json``), and with ``report`` the Markdown and HTML reports. ``progress(done,
/// total)`` is called as designs finish. Ctrl-C stops it (``KeyboardInterrupt``), the
/// journal keeping every finished row: run again with ``resume=True``. Returns the
/// summary as the CLI's ``--json`` prints it.
#[pyfunction]
#[pyo3(signature = (study, out=None, *, resume=false, force=false, threads=None, report=false, progress=None))]
#[allow(clippy::too_many_arguments)]
pub fn run_study<'py>(
    py: Python<'py>,
    study: std::path::PathBuf,
    out: Option<std::path::PathBuf>,
    resume: bool,
    force: bool,
    threads: Option<usize>,
    report: bool,
    progress: Option<&Bound<'py, PyAny>>,
) -> PyResult<String> {
    use redarm::study::run::{self, RunOptions};
    use redarm::study::{Study, optimise};
    if resume && force {
        return Err(PyValueError::new_err("resume and force: give one of them"));
    }
    let s = py.detach(|| Study::load(&study)).map_err(errors::study)?;
    let stop = Stop::new();
    let opts = RunOptions {
        out: out.unwrap_or_else(|| s.default_dir()),
        shard: None,
        resume,
        force,
        threads,
        stop: Some(stop.clone()),
    };
    let work =
        move |p: &(dyn Fn(usize, usize) + Sync)| -> Result<String, redarm::study::StudyError> {
            let summary = run::run(&s, &opts, p)?;
            if let Some(o) = &s.desc.file.optimiser {
                optimise::optimise_run(&s, &summary.dir, &o.value, &|_, _| {})?;
            }
            redarm::study::analysis::analyse_run(&s, &summary.dir, &|_, _, _| {})?;
            if report {
                redarm::report::files::write_run_report(&s, &summary.dir).map_err(|e| match e {
                    redarm::report::files::ReportError::Study(s) => s,
                    other => redarm::study::StudyError::Io {
                        path: summary.dir.clone(),
                        source: std::io::Error::other(other.to_string()),
                    },
                })?;
            }
            Ok(crate::report::to_json(&summary))
        };
    interruptible(py, progress, &stop, true, work)?.map_err(errors::study)
}
