//! `redarm study STUDY [--out DIR] [--shard K/N] [--resume]` and `redarm merge DIR`.

use std::path::Path;
use std::process::ExitCode;

use super::progress::Progress;
use super::{CliError, output};
use crate::study::run::{self, RunOptions};
use crate::study::{Study, StudyError};

impl From<StudyError> for CliError {
    fn from(e: StudyError) -> Self {
        match e {
            StudyError::Spec(s) => CliError::Spec(s),
            StudyError::Collision(c) => c.into(),
            StudyError::Io { path, source } => CliError::Write { path, source },
            StudyError::Invalid(m) => CliError::Usage(m),
        }
    }
}

/// `K/N`, or `/N` with K from SLURM_ARRAY_TASK_ID (array indices 1..N).
pub fn parse_shard(text: &str) -> Result<(usize, usize), CliError> {
    let bad = |why: &str| {
        CliError::Usage(format!(
            "--shard {text}: {why}; expected K/N with 1 <= K <= N, or /N under a Slurm job array"
        ))
    };
    let (k, n) = text.split_once('/').ok_or_else(|| bad("no `/`"))?;
    let n: usize = n.trim().parse().map_err(|_| bad("N is not a number"))?;
    let k: usize = if k.trim().is_empty() {
        std::env::var("SLURM_ARRAY_TASK_ID")
            .map_err(|_| bad("K is empty and SLURM_ARRAY_TASK_ID is not set"))?
            .trim()
            .parse()
            .map_err(|_| bad("SLURM_ARRAY_TASK_ID is not a number"))?
    } else {
        k.trim().parse().map_err(|_| bad("K is not a number"))?
    };
    if n == 0 || k == 0 || k > n {
        return Err(bad("out of range"));
    }
    Ok((k, n))
}

pub struct StudyArgs<'a> {
    pub study: &'a Path,
    pub out: Option<&'a Path>,
    pub shard: Option<&'a str>,
    pub resume: bool,
    pub threads: Option<usize>,
    pub json: bool,
}

pub fn run(a: &StudyArgs) -> Result<ExitCode, CliError> {
    let study = Study::load(a.study)?;
    let out = a.out.map_or_else(
        || Path::new("studies").join(&study.desc.name),
        Path::to_path_buf,
    );
    let opts = RunOptions {
        out,
        shard: a.shard.map(parse_shard).transpose()?,
        resume: a.resume,
        threads: a.threads,
    };
    let progress = Progress::new(&format!("study {}", study.desc.name), 1);
    let started = std::time::Instant::now();
    let summary = run::run(&study, &opts, &|d, t| progress.update(d, t))?;
    progress.finish();
    eprintln!(
        "study {}: {} designs ({} evaluated now, {} from an earlier run), {} ok, in {:.1} s",
        study.desc.name,
        summary.designs,
        summary.evaluated,
        summary.resumed,
        summary.ok,
        started.elapsed().as_secs_f64()
    );
    if a.json {
        output::print_json(&serde_json::json!({
            "study": study.desc.name,
            "dir": summary.dir.display().to_string(),
            "designs": summary.designs,
            "evaluated": summary.evaluated,
            "resumed": summary.resumed,
            "ok": summary.ok,
        }))?;
    } else {
        println!("{}", summary.dir.join("results.csv").display());
    }
    Ok(ExitCode::SUCCESS)
}

pub fn merge(dir: &Path) -> Result<ExitCode, CliError> {
    let s = run::merge(dir)?;
    println!(
        "merged {} designs ({} ok) into {}",
        s.designs,
        s.ok,
        dir.join("results.jsonl").display()
    );
    Ok(ExitCode::SUCCESS)
}
