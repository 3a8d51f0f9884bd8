//! File formats, an adapter on top of the domain: design YAML, URDF, scenes, paths,
//! samples, studies and requirements are read here, turned into the domain's own
//! descriptions (a [`crate::model::RobotBuilder`], a [`crate::collision::Scene`]'s
//! obstacles, a [`crate::task::path::PathDef`]) and built by the domain's validation.
//! This layer keeps where every value is written, so that each error it returns carries
//! the file, line and column; the domain below it knows no files.

pub mod design;
pub mod error;
pub mod mesh;
pub mod output;
pub mod path;
pub mod requirements;
pub mod robot;
pub mod samples;
pub mod scene;
pub mod study;
pub mod tolerance;
pub mod urdf;
pub mod yaml;

pub use error::{Location, SpecError};
pub use mesh::set_package_path;
pub use robot::{build_robot, load_robot};

/// Movable joints per arm at most (designs, URDF chains and study joint counts).
pub use crate::model::MAX_JOINTS;

use std::path::Path;

/// Whether a robot argument names a URDF (by extension, or by content starting with `<`).
pub fn is_urdf(path: &Path) -> bool {
    match path.extension().and_then(|e| e.to_str()) {
        Some(e) if e.eq_ignore_ascii_case("urdf") || e.eq_ignore_ascii_case("xml") => true,
        Some(e) if e.eq_ignore_ascii_case("yaml") || e.eq_ignore_ascii_case("yml") => false,
        _ => std::fs::read_to_string(path).is_ok_and(|t| t.trim_start().starts_with('<')),
    }
}

/// JSON Schema of the design file, for editors.
pub fn design_schema() -> serde_json::Value {
    serde_json::to_value(schemars::schema_for!(design::DesignFile)).expect("schema serialises")
}
