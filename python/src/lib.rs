//! `redarm._redarm`: the native core of the Python package `redarm`. A thin layer over
//! the library: each function reads its arguments into the library's validated types,
//! calls one entry point, and returns numpy arrays or the CLI's typed report. The
//! package's Python modules (`redarm/__init__.py`, `redarm/_results.py`) add the result
//! classes, and `redarm/__init__.pyi` the types.

use pyo3::prelude::*;

mod analysis;
mod arrays;
mod errors;
mod report;
mod robot;
mod scene;

/// The crate's version (the package's, too).
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// Set the directories that `package://NAME/...` mesh addresses resolve against (ahead
/// of ROS_PACKAGE_PATH), as the CLI's ``--package-path`` does.
#[pyfunction]
fn set_package_path(paths: Vec<std::path::PathBuf>) {
    redarm::spec::set_package_path(paths);
}

#[pymodule]
fn _redarm(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", VERSION)?;
    m.add("SCHEMA_VERSION", redarm::report::SCHEMA_VERSION)?;
    errors::register(m)?;
    m.add_class::<robot::Robot>()?;
    m.add_class::<scene::Obstacle>()?;
    m.add_class::<scene::Scene>()?;
    m.add_class::<scene::Path>()?;
    m.add_class::<report::Report>()?;
    m.add_function(wrap_pyfunction!(analysis::evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::track, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::plan, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::torque, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::run_study, m)?)?;
    m.add_function(wrap_pyfunction!(set_package_path, m)?)?;
    Ok(())
}
