//! Output helpers: JSON on stdout (objects with their keys sorted), files written
//! atomically (temp file, then rename).

use std::io::Write;
use std::path::Path;

use serde::Serialize;

use super::CliError;

fn value(doc: &impl Serialize) -> serde_json::Value {
    serde_json::to_value(doc).expect("a report serialises")
}

/// Print one JSON document (pretty) on stdout.
pub fn print_json(doc: &impl Serialize) -> Result<(), CliError> {
    let mut out = std::io::stdout().lock();
    serde_json::to_writer_pretty(&mut out, &value(doc))
        .map_err(std::io::Error::from)
        .and_then(|()| writeln!(out))
        .map_err(stdout_error)
}

/// Print one JSON document on a single line (for per-sample output).
pub fn print_json_line(out: &mut impl Write, doc: &impl Serialize) -> Result<(), CliError> {
    serde_json::to_writer(&mut *out, &value(doc))
        .map_err(std::io::Error::from)
        .and_then(|()| writeln!(out))
        .map_err(stdout_error)
}

/// A report on stdout: one JSON document with `json`, else its text.
pub fn print<R: Serialize + std::fmt::Display>(report: &R, json: bool) -> Result<(), CliError> {
    if json {
        print_json(report)
    } else {
        let mut out = std::io::stdout().lock();
        write!(out, "{report}").map_err(stdout_error)
    }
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

/// Write `bytes` to `path` atomically.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), CliError> {
    crate::spec::output::write_atomic(path, bytes).map_err(|source| CliError::Write {
        path: path.to_path_buf(),
        source,
    })
}

/// Write named files into `dir` atomically, saying so on stderr.
pub fn write_files(dir: &Path, files: &[(String, String)]) -> Result<(), CliError> {
    for (name, text) in files {
        let path = dir.join(name);
        write_atomic(&path, text.as_bytes())?;
        eprintln!("wrote {}", path.display());
    }
    Ok(())
}
