//! `redarm check FILES... [--junit FILE] [--sarif FILE] [--strict]`: validate design,
//! study and URDF files and check the requirements designs state on their figures of
//! merit. Every file is checked (one bad file hides no other). Output: a
//! `PASS`/`FAIL`/`UNCERTAIN` line per file, a table of its requirements (value, error
//! estimate, unit, bound, verdict), and for each failed or uncertain requirement one line
//! `file:line:column: error|warning: ...` that CI logs can annotate (under GitHub Actions
//! also a workflow command). Exit code 2 when a file is invalid, else 1 when a
//! requirement fails (or, under `--strict`, is uncertain), else 0.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use super::{CliError, output};
use crate::fom::check::{self, DesignCheck, Verdict};
use crate::report::{junit, sarif};
use crate::spec::is_urdf;
use crate::spec::yaml::{FileKind, kind_of};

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
}

fn check_file(file: &Path) -> Result<DesignCheck, CliError> {
    let is_study = !is_urdf(file)
        && std::fs::read_to_string(file).is_ok_and(|t| kind_of(&t) == Some(FileKind::Study));
    if is_study {
        let s = crate::study::Study::load(file)?;
        return Ok(DesignCheck::summary_only(format!(
            "study {} ({} designs over {} parameters)",
            s.desc.name,
            s.len(),
            s.params.len()
        )));
    }
    Ok(check::check_design(file)?)
}

pub fn run(a: &CheckArgs) -> Result<ExitCode, CliError> {
    let (mut invalid, mut failed, mut uncertain) = (0, 0, 0);
    let github = std::env::var("GITHUB_ACTIONS").is_ok_and(|v| v == "true");
    let results: Vec<(String, Result<DesignCheck, CliError>)> = a
        .files
        .iter()
        .map(|f| (f.display().to_string(), check_file(f)))
        .collect();
    for (name, result) in &results {
        let check = match result {
            Err(e) => {
                invalid += 1;
                println!("FAIL {name}");
                e.report();
                continue;
            }
            Ok(c) => c,
        };
        let count = |v: Verdict| check.outcomes.iter().filter(|o| o.verdict == v).count();
        let (bad, unsure) = (count(Verdict::Fail), count(Verdict::Uncertain));
        let verdict = if bad > 0 || (a.strict && unsure > 0) {
            "FAIL"
        } else if unsure > 0 {
            "UNCERTAIN"
        } else {
            "PASS"
        };
        let tally = if check.outcomes.is_empty() {
            String::new()
        } else {
            format!(
                ", {} of {} requirements met{}",
                count(Verdict::Pass),
                check.outcomes.len(),
                if unsure > 0 {
                    format!(", {unsure} uncertain")
                } else {
                    String::new()
                }
            )
        };
        println!("{verdict} {name}: {}{tally}", check.summary);
        for note in &check.notes {
            eprintln!("{note}");
        }
        for o in &check.outcomes {
            let r = &o.requirement;
            println!(
                "    {:<32} {:>28} {:<4} {:<18} {}",
                r.label(),
                format!("{:.6} ± {:.6}", o.value, o.error),
                o.unit,
                r.bound(),
                o.verdict.name()
            );
        }
        for o in check.outcomes.iter().filter(|o| o.verdict != Verdict::Pass) {
            let r = &o.requirement;
            let error = o.verdict == Verdict::Fail || a.strict;
            let msg = format!(
                "requirement {} {} {}: measured {:.6} ± {:.6} {}",
                r.label(),
                r.bound(),
                if o.verdict == Verdict::Fail {
                    "not met"
                } else {
                    "uncertain (the margin is within the error estimate)"
                },
                o.value,
                o.error,
                o.unit
            );
            let level = if error { "error" } else { "warning" };
            eprintln!("{}: {level}: {msg}", r.location);
            if github {
                println!(
                    "::{level} file={},line={},col={}::{msg}",
                    r.location.file.display(),
                    r.location.line,
                    r.location.column
                );
            }
        }
        failed += usize::from(verdict == "FAIL");
        uncertain += usize::from(verdict == "UNCERTAIN");
    }
    let files = results.len();
    println!(
        "{files} files: {} passed, {uncertain} uncertain, {failed} failed requirements, {invalid} invalid",
        files - invalid - failed - uncertain,
    );
    if let Some(path) = &a.junit {
        let items: Vec<(String, junit::FileResult)> = results
            .iter()
            .map(|(n, r)| (n.clone(), r.as_ref().map_err(|e| e.to_string())))
            .collect();
        let xml = junit::report(&items, a.strict).map_err(CliError::Usage)?;
        output::write_atomic(path, xml.as_bytes())?;
    }
    if let Some(path) = &a.sarif {
        let items: Vec<(String, sarif::FileResult)> = results
            .iter()
            .map(|(n, r)| {
                (
                    n.clone(),
                    r.as_ref().map_err(|e| (e.location().cloned(), e.message())),
                )
            })
            .collect();
        output::write_atomic(path, sarif::report(&items, a.strict).as_bytes())?;
    }
    Ok(if invalid > 0 {
        ExitCode::from(2)
    } else if failed > 0 {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}
