//! `redarm check FILES... [--junit FILE]`: validate design (and study) files and check the
//! requirements they state on their figures of merit. Every file is checked (one bad
//! file hides no other). Output: a `PASS`/`FAIL` line per file, a table of its
//! requirements (value, error estimate, bound, verdict), and for each failure one line
//! `file:line:column: error: ...` that CI logs can annotate (under GitHub Actions also a
//! `::error` workflow command). Exit code 2 when a file is invalid, else 1 when a
//! requirement fails, else 0.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use super::{CliError, output};
use crate::collision::Scene;
use crate::fom::{self, EvalOptions};
use crate::model::load_robot;
use crate::report::junit::{self, FileResult};
use crate::spec::design::LoadedDesign;
use crate::spec::scene::SceneDesc;
use crate::spec::{SpecError, is_urdf};

enum Verdict {
    Invalid(CliError),
    Checked(Vec<fom::check::Outcome>, String),
}

/// A study file (top-level `base:` and `parameters:`), rather than a design.
fn is_study(file: &Path) -> bool {
    std::fs::read_to_string(file).is_ok_and(|t| {
        t.lines().any(|l| l.starts_with("base:")) && t.lines().any(|l| l.starts_with("parameters:"))
    })
}

fn check_file(file: &Path) -> Verdict {
    if !is_urdf(file) && is_study(file) {
        return match crate::study::Study::load(file) {
            Ok(s) => Verdict::Checked(
                Vec::new(),
                format!(
                    "study {} ({} designs over {} parameters)",
                    s.desc.name,
                    s.len(),
                    s.params.len()
                ),
            ),
            Err(e) => Verdict::Invalid(e.into()),
        };
    }
    let robot = match load_robot(file, None) {
        Ok(r) => r,
        Err(e) => return Verdict::Invalid(e.into()),
    };
    let summary = format!(
        "{} ({} joints, task {}, r = {})",
        robot.name,
        robot.dof(),
        robot.task.name(),
        robot.redundancy()
    );
    if is_urdf(file) {
        return Verdict::Checked(Vec::new(), summary);
    }
    let requirements = match LoadedDesign::read(file).and_then(|d| d.requirements()) {
        Ok(Some(r)) => r,
        Ok(None) => return Verdict::Checked(Vec::new(), summary),
        Err(e) => return Verdict::Invalid(e.into()),
    };
    let scenes = match requirements
        .scenes
        .iter()
        .map(|p| SceneDesc::read(p))
        .collect::<Result<Vec<_>, SpecError>>()
    {
        Ok(s) => s,
        Err(e) => return Verdict::Invalid(e.into()),
    };
    let scene = match Scene::new(&scenes, robot.space) {
        Ok(s) => s,
        Err(e) => return Verdict::Invalid(e.into()),
    };
    if let Err(e) = fom::check::validate(&requirements.items, &scene) {
        return Verdict::Invalid(e.into());
    }
    let opts = EvalOptions {
        resolution: requirements
            .resolution
            .unwrap_or_else(|| fom::default_resolution(robot.space)),
        eps: requirements.eps.unwrap_or(fom::DEFAULT_EPS),
        memory_limit: fom::available_memory(),
        ..EvalOptions::default()
    };
    match fom::evaluate(&robot, &scene, &opts, &|_, _| {}) {
        Ok(e) => Verdict::Checked(fom::check::check(&e.figures, &requirements.items), summary),
        Err(e) => Verdict::Invalid(e.into()),
    }
}

#[derive(Debug, clap::Args)]
pub struct CheckArgs {
    /// Design (or study) YAML files and URDFs.
    #[arg(required = true, value_name = "FILES")]
    pub files: Vec<PathBuf>,
    /// Write a JUnit XML report here.
    #[arg(long, value_name = "FILE")]
    pub junit: Option<PathBuf>,
}

pub fn run(a: &CheckArgs) -> Result<ExitCode, CliError> {
    let (files, junit_path) = (&a.files, a.junit.as_deref());
    let (mut invalid, mut failed) = (0, 0);
    let github = std::env::var("GITHUB_ACTIONS").is_ok_and(|v| v == "true");
    let mut junit_files = Vec::new();
    for file in files {
        let name = file.display().to_string();
        match check_file(file) {
            Verdict::Invalid(e) => {
                invalid += 1;
                println!("FAIL {name}");
                e.report();
                junit_files.push((name, FileResult::Invalid(e.to_string())));
            }
            Verdict::Checked(outcomes, summary) => {
                let bad = outcomes.iter().filter(|o| !o.pass).count();
                println!(
                    "{} {name}: {summary}{}",
                    if bad == 0 { "PASS" } else { "FAIL" },
                    if outcomes.is_empty() {
                        String::new()
                    } else {
                        format!(
                            ", {} of {} requirements met",
                            outcomes.len() - bad,
                            outcomes.len()
                        )
                    }
                );
                let mut items = Vec::new();
                for o in &outcomes {
                    let r = &o.requirement;
                    let value = format!("{:.6} ± {:.6}", o.value, o.error);
                    println!(
                        "    {:<32} {:>26}  {:<18} {}",
                        r.label(),
                        value,
                        r.bound(),
                        if o.pass { "pass" } else { "FAIL" }
                    );
                    let message = format!(
                        "requirement {} {} not met: measured {value}",
                        r.label(),
                        r.bound()
                    );
                    items.push((
                        format!("{} {}", r.label(), r.bound()),
                        value,
                        o.pass,
                        message,
                    ));
                }
                for o in outcomes.iter().filter(|o| !o.pass) {
                    let r = &o.requirement;
                    let msg = format!(
                        "requirement {} {} not met: measured {:.6} ± {:.6}",
                        r.label(),
                        r.bound(),
                        o.value,
                        o.error
                    );
                    eprintln!("{}: error: {msg}", r.location);
                    if github {
                        println!(
                            "::error file={},line={},col={}::{msg}",
                            r.location.file.display(),
                            r.location.line,
                            r.location.column
                        );
                    }
                }
                failed += usize::from(bad > 0);
                junit_files.push((name, FileResult::Checked(items)));
            }
        }
    }
    println!(
        "{} files: {} passed, {} failed requirements, {} invalid",
        files.len(),
        files.len() - invalid - failed,
        failed,
        invalid
    );
    if let Some(path) = junit_path {
        let xml = junit::report(&junit_files).map_err(CliError::Usage)?;
        output::write_atomic(path, xml.as_bytes())?;
    }
    Ok(if invalid > 0 {
        ExitCode::from(2)
    } else if failed > 0 {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}
