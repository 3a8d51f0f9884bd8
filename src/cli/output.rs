//! Output helpers: JSON on stdout (objects with their keys sorted), files written
//! atomically (temp file, then rename).

use std::io::Write;
use std::path::Path;
use std::process::ExitCode;

use serde::Serialize;

use super::CliError;

/// Print one JSON document on stdout (pretty), its object keys sorted.
pub fn print_json(doc: &impl Serialize) -> Result<(), CliError> {
    write_json(&mut std::io::stdout().lock(), doc, true)
}

/// Write one JSON document (on a single line unless `pretty`), its object keys sorted.
pub fn write_json(
    out: &mut impl Write,
    doc: &impl Serialize,
    pretty: bool,
) -> Result<(), CliError> {
    let value = serde_json::to_value(doc).expect("a report serialises");
    let written = if pretty {
        serde_json::to_writer_pretty(&mut *out, &value)
    } else {
        serde_json::to_writer(&mut *out, &value)
    };
    written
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

/// Reports on stdout as JSON lines.
pub fn json_lines<R: Serialize>(reports: impl Iterator<Item = R>) -> Result<ExitCode, CliError> {
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    for r in reports {
        write_json(&mut out, &r, false)?;
    }
    flush(&mut out).map(|()| ExitCode::SUCCESS)
}

/// Reports on stdout as text, one per line.
pub fn text_lines<R: std::fmt::Display>(
    reports: impl Iterator<Item = R>,
) -> Result<ExitCode, CliError> {
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    for r in reports {
        writeln!(out, "{r}").map_err(stdout_error)?;
    }
    flush(&mut out).map(|()| ExitCode::SUCCESS)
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

/// A report on stdout ([`print()`]), and into `svg` (when given) the plots `plots` draws.
pub fn emit<R: Serialize + std::fmt::Display>(
    report: &R,
    json: bool,
    svg: Option<&Path>,
    plots: impl FnOnce() -> Result<Vec<(String, String)>, crate::report::plot::PlotError>,
) -> Result<(), CliError> {
    print(report, json)?;
    match svg {
        Some(dir) => write_files(dir, &plots()?),
        None => Ok(()),
    }
}

/// Exit code 0 when the result is ok, else 1 (a result, not an error).
pub fn status(ok: bool) -> std::process::ExitCode {
    std::process::ExitCode::from(if ok { 0 } else { 1 })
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

/// A motion page ([`crate::report::html3d::motion_page`]) written atomically to `path`,
/// with `figures` as (name, value, unit) summary lines.
pub fn write_motion_page(
    path: &Path,
    title: &str,
    subtitle: &str,
    view: &crate::report::motion3d::MotionView,
    figures: &[(&str, f64, &str)],
) -> Result<(), CliError> {
    use crate::report::html3d::{FigureLine, motion_page};
    let lines: Vec<FigureLine> = figures
        .iter()
        .map(|&(name, value, unit)| FigureLine {
            name: name.to_string(),
            value,
            error: f64::NAN,
            unit: unit.to_string(),
        })
        .collect();
    let html = motion_page(title, subtitle, view, &lines);
    write_atomic(path, html.as_bytes())?;
    eprintln!(
        "wrote {} ({:.1} KiB, {} instants)",
        path.display(),
        html.len() as f64 / 1024.0,
        view.t.len()
    );
    Ok(())
}
