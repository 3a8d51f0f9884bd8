//! Python exceptions, one class per layer of the library, all under `RedarmError`.
//! Errors read from a file carry `file`, `line` and `column` (1-based) and `message`.

use pyo3::exceptions::{PyException, PyKeyboardInterrupt};
use pyo3::prelude::*;

pyo3::create_exception!(
    redarm,
    RedarmError,
    PyException,
    "The base of every error redarm raises."
);
pyo3::create_exception!(
    redarm,
    InputError,
    RedarmError,
    "A file that cannot be read or does not describe a valid object; `file`, `line`, `column` (1-based) and `message` say where and what."
);
pyo3::create_exception!(
    redarm,
    ModelError,
    RedarmError,
    "A robot that cannot be built (a joint, the home, the task or gravity); `part` names it."
);
pyo3::create_exception!(
    redarm,
    SceneError,
    RedarmError,
    "An obstacle or scene that cannot be built (a shape's size, a name, a pose)."
);
pyo3::create_exception!(
    redarm,
    PathError,
    RedarmError,
    "A task path that cannot be built or placed at its start."
);
pyo3::create_exception!(
    redarm,
    IkError,
    RedarmError,
    "A target that is unreachable, singular, or not of the task's form."
);
pyo3::create_exception!(
    redarm,
    EvalError,
    RedarmError,
    "Figures of merit that cannot be evaluated (a grid too large for memory, no reach)."
);
pyo3::create_exception!(
    redarm,
    MotionError,
    RedarmError,
    "A motion (track, plan, torque) that cannot be computed as asked."
);
pyo3::create_exception!(
    redarm,
    StudyError,
    RedarmError,
    "A study that cannot run, resume or merge."
);

/// Register the exception classes on the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("RedarmError", py.get_type::<RedarmError>())?;
    m.add("InputError", py.get_type::<InputError>())?;
    m.add("ModelError", py.get_type::<ModelError>())?;
    m.add("SceneError", py.get_type::<SceneError>())?;
    m.add("PathError", py.get_type::<PathError>())?;
    m.add("IkError", py.get_type::<IkError>())?;
    m.add("EvalError", py.get_type::<EvalError>())?;
    m.add("MotionError", py.get_type::<MotionError>())?;
    m.add("StudyError", py.get_type::<StudyError>())?;
    Ok(())
}

/// A file-layer error with its location as attributes.
pub fn spec(e: redarm::spec::SpecError) -> PyErr {
    let err = InputError::new_err(e.to_string());
    Python::attach(|py| {
        let v = err.value(py);
        let (file, line, column) = match e.location() {
            Some(l) => (l.file.display().to_string(), l.line, l.column),
            None => match &e {
                redarm::spec::SpecError::Io { path, .. } => (path.display().to_string(), 0, 0),
                _ => (String::new(), 0, 0),
            },
        };
        // Setting attributes on a fresh exception instance cannot fail.
        let _ = v.setattr("file", file);
        let _ = v.setattr("line", line);
        let _ = v.setattr("column", column);
        let _ = v.setattr("message", e.message());
    });
    err
}

pub fn model(e: redarm::model::ModelError) -> PyErr {
    let err = ModelError::new_err(e.to_string());
    Python::attach(|py| {
        let part = match e.part() {
            redarm::model::Part::Joint(i) => format!("joint {i}"),
            other => format!("{other:?}").to_lowercase(),
        };
        let _ = err.value(py).setattr("part", part);
    });
    err
}

/// A `ModelError` about `part` (``joint 2``, ``home``).
pub fn model_part(part: &str, e: impl std::fmt::Display) -> PyErr {
    let err = ModelError::new_err(format!("{part}: {e}"));
    Python::attach(|py| {
        let _ = err.value(py).setattr("part", part);
    });
    err
}

pub fn scene(e: impl std::fmt::Display) -> PyErr {
    SceneError::new_err(e.to_string())
}

pub fn path(e: impl std::fmt::Display) -> PyErr {
    PathError::new_err(e.to_string())
}

pub fn ik(e: impl std::fmt::Display) -> PyErr {
    IkError::new_err(e.to_string())
}

pub fn motion(e: impl std::fmt::Display) -> PyErr {
    MotionError::new_err(e.to_string())
}

pub fn eval(e: redarm::fom::FomError) -> PyErr {
    match e {
        redarm::fom::FomError::Stopped => PyKeyboardInterrupt::new_err("evaluation stopped"),
        other => EvalError::new_err(other.to_string()),
    }
}

pub fn study(e: redarm::study::StudyError) -> PyErr {
    use redarm::study::{RunError, StudyError as E};
    match e {
        E::Spec(s) => spec(s),
        E::Run(RunError::Stopped { journal }) => PyKeyboardInterrupt::new_err(format!(
            "study stopped; {} keeps the finished rows: run again with resume=True",
            journal.display()
        )),
        other => StudyError::new_err(other.to_string()),
    }
}

pub fn plot(e: impl std::fmt::Display) -> PyErr {
    RedarmError::new_err(e.to_string())
}
