//! Output helpers: JSON on stdout, files written atomically (temp file, then rename).

use std::io::Write;
use std::path::Path;

use super::CliError;

/// Print one JSON document (pretty) on stdout.
pub fn print_json(value: &serde_json::Value) -> Result<(), CliError> {
    let mut out = std::io::stdout().lock();
    serde_json::to_writer_pretty(&mut out, value)
        .map_err(std::io::Error::from)
        .and_then(|()| writeln!(out))
        .map_err(stdout_error)
}

/// Print one JSON document on a single line (for per-sample output).
pub fn print_json_line(out: &mut impl Write, value: &serde_json::Value) -> Result<(), CliError> {
    serde_json::to_writer(&mut *out, value)
        .map_err(std::io::Error::from)
        .and_then(|()| writeln!(out))
        .map_err(stdout_error)
}

/// Flush buffered stdout.
pub fn flush(out: &mut impl Write) -> Result<(), CliError> {
    out.flush().map_err(stdout_error)
}

fn stdout_error(source: std::io::Error) -> CliError {
    CliError::Write {
        path: "<stdout>".into(),
        source,
    }
}

/// Write `bytes` to `path` atomically ([`crate::spec::error::write_atomic`]).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), CliError> {
    crate::spec::error::write_atomic(path, bytes).map_err(|source| CliError::Write {
        path: path.to_path_buf(),
        source,
    })
}

/// Several files written as one: each atomically, and on the first failure the files this
/// set created are removed again (files it replaced keep their new content), so that a
/// full disk leaves no partial report behind.
#[derive(Default)]
pub struct FileSet {
    created: Vec<std::path::PathBuf>,
}

impl FileSet {
    pub fn write(&mut self, path: &Path, bytes: &[u8]) -> Result<(), CliError> {
        let existed = path.exists();
        match write_atomic(path, bytes) {
            Ok(()) => {
                if !existed {
                    self.created.push(path.to_path_buf());
                }
                Ok(())
            }
            Err(e) => {
                self.rollback();
                Err(e)
            }
        }
    }

    /// Remove every file this set created.
    pub fn rollback(&mut self) {
        for p in self.created.drain(..) {
            let _ = std::fs::remove_file(p);
        }
    }
}

/// A matrix as row-major nested arrays.
pub fn rows<R: nalgebra::Dim, C: nalgebra::Dim, S: nalgebra::RawStorage<f64, R, C>>(
    m: &nalgebra::Matrix<f64, R, C, S>,
) -> serde_json::Value {
    serde_json::Value::from(
        (0..m.nrows())
            .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect::<Vec<f64>>())
            .collect::<Vec<_>>(),
    )
}

/// A JSON number, or null for non-finite values (JSON has no infinity).
pub fn num(x: f64) -> serde_json::Value {
    if x.is_finite() {
        x.into()
    } else {
        serde_json::Value::Null
    }
}
