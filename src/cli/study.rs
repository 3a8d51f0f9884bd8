//! `redarm study`, `merge`, `report`, `compare` and `export`: design studies
//! ([`crate::study`]) and their reports ([`crate::report::files`]).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use super::progress::Progress;
use super::{CliError, output};
use crate::report::files::{self, ReportError, is_html, read_results};
use crate::study::export::{ExportError, Which, export as export_design};
use crate::study::run::{self, RunOptions};
use crate::study::{Study, analysis, optimise};

/// `--shard K/N`, or `/N` with K from SLURM_ARRAY_TASK_ID (clap value parser).
fn shard(text: &str) -> Result<(usize, usize), String> {
    let task = std::env::var("SLURM_ARRAY_TASK_ID").ok();
    run::parse_shard(text, task.as_deref()).map_err(|e| e.to_string())
}

#[derive(Debug, clap::Args)]
pub struct StudyArgs {
    /// Study YAML.
    #[arg(value_name = "STUDY")]
    pub study: PathBuf,
    /// Output directory (default: `studies/<name>`).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Run part K of N (designs with index % N == K - 1); `/N` takes K from
    /// SLURM_ARRAY_TASK_ID.
    #[arg(long, value_name = "K/N", value_parser = shard)]
    pub shard: Option<(usize, usize)>,
    /// Continue an interrupted run in the same directory.
    #[arg(long)]
    pub resume: bool,
    /// Replace an earlier run (of this or another study) in the output directory.
    #[arg(long, conflicts_with = "resume")]
    pub force: bool,
    /// Worker threads, 1 to 1024 (default: one per core); results do not depend on it.
    #[arg(long, value_name = "T", value_parser = super::args::thread_count)]
    pub threads: Option<usize>,
    /// Print a JSON summary instead of the results path.
    #[arg(long)]
    pub json: bool,
    /// Also write report.md and report.html (with maps of the best designs) into
    /// the output directory.
    #[arg(long)]
    pub report: bool,
}

#[derive(Debug, clap::Args)]
pub struct ReportArgs {
    /// results.jsonl files or study run directories.
    #[arg(required = true, value_name = "RESULTS")]
    pub results: Vec<PathBuf>,
    /// The report: .md for Markdown, .html for HTML (SVG plots are written beside it).
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,
}

#[derive(Debug, clap::Args)]
pub struct CompareArgs {
    /// First design YAML (or study results/run directory).
    #[arg(value_name = "A")]
    pub a: PathBuf,
    /// Second design YAML (or study results/run directory).
    #[arg(value_name = "B")]
    pub b: PathBuf,
    #[command(flatten)]
    pub scenes: super::eval::SceneArgs,
    #[command(flatten)]
    pub accuracy: super::eval::AccuracyArgs,
    /// The comparison: .md for Markdown, .html for HTML.
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,
}

#[derive(Debug, clap::Args)]
pub struct ExportArgs {
    /// Study YAML.
    #[arg(value_name = "STUDY")]
    pub study: PathBuf,
    /// Design index (as in results.jsonl), or `optimum` (read from the run directory's
    /// optimum.json).
    #[arg(value_name = "DESIGN", value_parser = super::args::parsed::<Which>)]
    pub design: Which,
    /// The study's run directory, for `optimum` (default: `studies/<name>`).
    #[arg(long, value_name = "DIR")]
    pub run: Option<PathBuf>,
    /// The design YAML to write.
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,
}

#[derive(Debug, clap::Args)]
pub struct MergeArgs {
    /// The study output directory holding `shard-K-of-N/` parts.
    #[arg(value_name = "DIR")]
    pub dir: PathBuf,
}

pub fn run(a: &StudyArgs) -> Result<ExitCode, CliError> {
    let study = Study::load(&a.study)?;
    let opts = RunOptions {
        out: a.out.clone().unwrap_or_else(|| study.default_dir()),
        shard: a.shard,
        resume: a.resume,
        force: a.force,
        threads: a.threads,
        stop: None,
    };
    let progress = Progress::new(&format!("study {}", study.desc.name), 1);
    let started = std::time::Instant::now();
    let summary = run::run(&study, &opts, &|d, t| progress.update(d, t))?;
    progress.finish();
    if let (Some(o), None) = (&study.desc.file.optimiser, opts.shard) {
        let bar = Progress::new("optimiser", 1);
        let optimum =
            optimise::optimise_run(&study, &summary.dir, &o.value, &|d, t| bar.update(d, t))?;
        bar.finish();
        eprintln!("{}", crate::report::study::optimiser_line(&optimum));
    }
    if opts.shard.is_none() {
        let search = Progress::new("pareto search", 1);
        let sens = Progress::new("sensitivities", 1);
        let a = analysis::analyse_run(&study, &summary.dir, &|stage, d, t| {
            if stage == "sensitivities" {
                sens.update(d, t)
            } else {
                search.update(d, t)
            }
        })?;
        search.finish();
        sens.finish();
        for line in crate::report::study::analysis_lines(&a) {
            eprintln!("{line}");
        }
    }
    if a.report && opts.shard.is_some() {
        eprintln!("note: a shard writes no report: merge the shards, then run `redarm report`");
    } else if a.report {
        files::write_run_report(&study, &summary.dir)?;
        eprintln!("wrote the report in {}", summary.dir.display());
    }
    let seconds = started.elapsed().as_secs_f64();
    eprintln!(
        "{} in {seconds:.1} s",
        crate::report::study::run_line(&summary)
    );
    if a.json {
        output::print_json(&summary)?;
    } else {
        println!("{}", summary.dir.join("results.csv").display());
    }
    Ok(ExitCode::SUCCESS)
}

pub fn merge(a: &MergeArgs) -> Result<ExitCode, CliError> {
    let (s, rows) = (run::merge(&a.dir)?, a.dir.join("results.jsonl"));
    let (designs, ok) = (s.designs, s.ok);
    println!("merged {designs} designs ({ok} ok) into {}", rows.display());
    Ok(ExitCode::SUCCESS)
}

/// `redarm report RESULTS... --out FILE`, with the maps of the best designs the first
/// run left (copied beside the report when it goes elsewhere).
pub fn report(a: &ReportArgs) -> Result<ExitCode, CliError> {
    is_html(&a.out)?;
    let studies = a
        .results
        .iter()
        .map(|p| read_results(p))
        .collect::<Result<Vec<_>, _>>()?;
    let (extra, copies) = files::run_maps(&a.results[0], &a.out)?;
    let plots = files::write_report(&studies, &a.out, &extra, &copies)?;
    eprintln!("wrote {} and {plots} plots", a.out.display());
    Ok(ExitCode::SUCCESS)
}

/// `redarm compare A B --out FILE [--obstacles SCENE...]`: two studies (results files or
/// run directories) as one report, or two designs evaluated in the same scenes side by
/// side (a table of their figures and their workspace maps).
pub fn compare(args: &CompareArgs) -> Result<ExitCode, CliError> {
    let out = args.out.as_path();
    is_html(out)?;
    let is_results = |p: &Path| p.is_dir() || p.extension().is_some_and(|e| e == "jsonl");
    if is_results(&args.a) && is_results(&args.b) {
        let studies = [read_results(&args.a)?, read_results(&args.b)?];
        files::write_report(&studies, out, &[], &[])?;
        return Ok(ExitCode::SUCCESS);
    }
    let load = |path: &Path| -> Result<_, CliError> {
        let robot = super::load(path, None)?;
        let scene = args.scenes.load(&robot)?;
        let opts = args.accuracy.options(robot.space);
        Ok((robot, scene, opts))
    };
    let (a, b) = (load(&args.a)?, load(&args.b)?);
    let md = files::write_comparison([(&a.0, &a.1, &a.2), (&b.0, &b.1, &b.2)], out)?;
    print!("{md}");
    Ok(ExitCode::SUCCESS)
}

/// `redarm export STUDY DESIGN --out FILE`: the design as a standalone design file that
/// `check` evaluates as the study did.
pub fn export(a: &ExportArgs) -> Result<ExitCode, CliError> {
    let study = Study::load(&a.study)?;
    let run_dir = a.run.clone().unwrap_or_else(|| study.default_dir());
    let text = export_design(&study, &a.design, &run_dir, &a.out).map_err(|e| match e {
        ExportError::NoOptimum { .. } => CliError::Usage(format!("{e}, or pass --run DIR")),
        other => CliError::Usage(other.to_string()),
    })?;
    output::write_atomic(&a.out, text.as_bytes())?;
    eprintln!("wrote {}", a.out.display());
    Ok(ExitCode::SUCCESS)
}

impl From<ReportError> for CliError {
    fn from(e: ReportError) -> Self {
        match e {
            ReportError::Format(p) => CliError::Usage(format!(
                "--out {}: expected a .md (Markdown) or .html (HTML) file",
                p.display()
            )),
            ReportError::Io { path, source } => CliError::Write { path, source },
            ReportError::Study(s) => s.into(),
            ReportError::Fom(f) => f.into(),
            ReportError::Plot(p) => p.into(),
        }
    }
}
