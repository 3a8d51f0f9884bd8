//! Stage 1 of the pipeline: file formats. Design YAML, URDF and sample JSON are read here
//! and turned into neutral descriptions ([`chain::ChainDesc`]); nothing here judges
//! whether the values make a usable arm (that is [`crate::model`]). Every error carries
//! the file, line and column.

pub mod chain;
pub mod design;
pub mod error;
pub mod path;
pub mod range;
pub mod requirements;
pub mod samples;
pub mod scene;
pub mod study;
pub mod tolerance;
pub mod urdf;
pub mod yaml;

pub use error::{Location, SpecError};

/// Movable joints per arm at most (designs, URDF chains and study joint counts): a
/// bound that keeps every per-joint table small, refused with a clear error beyond it.
pub const MAX_JOINTS: usize = 256;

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
