//! `redarm check FILES... [--junit FILE] [--sarif FILE] [--strict] [--json]`: every
//! file validated and its requirements checked ([`crate::check`]); a table per file and
//! `file:line:column: error|warning: ...` lines for CI logs. Exit code 2 when a file is
//! invalid, else 1 when a requirement fails (under `--strict`, also when uncertain).

use std::path::PathBuf;
use std::process::ExitCode;

use super::{CliError, output};
use crate::check::{CheckError, FileCheck, check_file};
use crate::report::check as report_check;
use crate::report::{CheckReport, junit, sarif};

#[derive(Debug, clap::Args)]
pub struct CheckArgs {
    /// Design (or study) YAML files and URDFs.
    #[arg(required = true, value_name = "FILES")]
    pub files: Vec<PathBuf>,
    /// Write a JUnit XML report here.
    #[arg(long, value_name = "FILE")]
    pub junit: Option<PathBuf>,
    /// Write a SARIF 2.1.0 log here (code-scanning annotations on the design files).
    #[arg(long, value_name = "FILE")]
    pub sarif: Option<PathBuf>,
    /// Count a requirement whose margin is within its error estimate as failed.
    #[arg(long)]
    pub strict: bool,
    /// Print one JSON document instead of the tables.
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: &CheckArgs) -> Result<ExitCode, CliError> {
    let results: Vec<(String, Result<FileCheck, CheckError>)> = a
        .files
        .iter()
        .map(|f| (f.display().to_string(), check_file(f)))
        .collect();
    let report = CheckReport::new(&results, a.strict);
    if a.json {
        output::print_json(&report)?;
    } else {
        for (name, result) in &results {
            match result {
                Err(e) => {
                    println!("FAIL {name}");
                    super::diagnostics::report_check_error(e);
                }
                Ok(c) => print_file(name, c, a.strict),
            }
        }
        println!("{}", report.summary());
    }
    if let Some(path) = &a.junit {
        let xml = junit::report(&results, a.strict).map_err(CliError::Usage)?;
        output::write_atomic(path, xml.as_bytes())?;
    }
    if let Some(path) = &a.sarif {
        output::write_atomic(path, sarif::report(&results, a.strict).as_bytes())?;
    }
    Ok(ExitCode::from(report.exit_code()))
}

fn print_file(name: &str, check: &FileCheck, strict: bool) {
    let github = std::env::var("GITHUB_ACTIONS").is_ok_and(|v| v == "true");
    print!("{}", report_check::file_table(name, check, strict));
    for note in &check.notes {
        eprintln!("{note}");
    }
    for a in report_check::annotations(check, strict) {
        let (level, at, msg) = (a.level, &a.location, &a.message);
        eprintln!("{at}: {level}: {msg}");
        if github {
            let file = at.file.display();
            println!(
                "::{level} file={file},line={},col={}::{msg}",
                at.line, at.column
            );
        }
    }
}
