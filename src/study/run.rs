//! Running a study: designs in parallel, rows streamed to a journal as they finish,
//! resumable after any interruption, shardable, and merged back.
//!
//! Files in the output directory (a shard writes to `shard-K-of-N/` inside it):
//! - `journal.jsonl`: a header line, then one entry per finished design in the order
//!   they finished, each written whole and flushed before the next. An entry carries the
//!   study's fingerprint and a checksum of its row, so that a corrupted, edited or
//!   foreign entry is refused by its line number. On `--resume` a torn last line (the
//!   process was killed mid-write) is cut off and the designs already there are
//!   skipped, so no row is lost or written twice.
//! - `results.jsonl` and `results.csv`, written atomically when every design of the run
//!   is done: the header and the rows sorted by design index. They are the same bytes for
//!   any thread count, for a resumed run, and (after `merge`) for a sharded one.
//! - `.lock` while a run is writing: a second run into the same directory is refused.

use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::row::{Header, Row, RowId, Status};
use super::{MergeError, RunError, Study, StudyError};
use crate::fom::EvalOptions;

/// How to run.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    pub out: PathBuf,
    /// (K, N): this run does the designs with index % N == K - 1.
    pub shard: Option<(usize, usize)>,
    pub resume: bool,
    /// Replace an earlier run (of this or another study) in the directory.
    pub force: bool,
    pub threads: Option<usize>,
    /// Stop early when this is requested: designs not yet started are left, the one
    /// being evaluated is abandoned (no row written for it), and the run returns
    /// [`RunError::Stopped`]; the journal keeps every finished row, so `resume`
    /// continues from there.
    pub stop: Option<crate::model::Stop>,
}

/// A shard argument that is not `K/N` with 1 <= K <= N.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{why}; expected K/N with 1 <= K <= N, or /N under a Slurm job array")]
pub struct ShardError {
    pub why: &'static str,
}

/// `K/N`, or `/N` with K from `task_id` (a Slurm array task's index, 1..N).
pub fn parse_shard(text: &str, task_id: Option<&str>) -> Result<(usize, usize), ShardError> {
    let bad = |why| ShardError { why };
    let (k, n) = text.split_once('/').ok_or(bad("no `/`"))?;
    let n: usize = n.trim().parse().map_err(|_| bad("N is not a number"))?;
    let k: usize = if k.trim().is_empty() {
        task_id
            .ok_or(bad("K is empty and SLURM_ARRAY_TASK_ID is not set"))?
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

/// What a run did: the study, the run directory, how many designs it has, how many were
/// evaluated now and how many came from an earlier run's journal, and how many are ok.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[non_exhaustive]
pub struct Summary {
    pub study: String,
    pub dir: PathBuf,
    pub designs: usize,
    pub evaluated: usize,
    pub resumed: usize,
    pub ok: usize,
}

fn io(path: &Path) -> impl Fn(std::io::Error) -> StudyError + '_ {
    move |source| StudyError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// FNV-1a 64 of some bytes, as 16 hex digits.
pub fn fnv(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// One journal line after the header.
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Entry {
    fingerprint: String,
    /// [`fnv`] of the row's JSON.
    checksum: String,
    row: Row,
}

fn entry_line(fingerprint: &str, row: &Row) -> String {
    let text = serde_json::to_string(row).expect("rows serialise");
    format!(
        "{{\"fingerprint\":\"{fingerprint}\",\"checksum\":\"{}\",\"row\":{text}}}\n",
        fnv(text.as_bytes())
    )
}

/// The directory a run writes to.
pub fn run_dir(opts: &RunOptions) -> PathBuf {
    match opts.shard {
        Some((k, n)) => opts.out.join(format!("shard-{k}-of-{n}")),
        None => opts.out.clone(),
    }
}

/// Holds `.lock` in a run directory; removes it when dropped.
struct Lock(PathBuf);

impl Lock {
    fn take(dir: &Path) -> Result<Self, StudyError> {
        let path = dir.join(".lock");
        for _ in 0..2 {
            match std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&path)
            {
                Ok(mut f) => {
                    let _ = writeln!(f, "{}", std::process::id());
                    return Ok(Lock(path));
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    let holder = std::fs::read_to_string(&path).unwrap_or_default();
                    let pid: Option<u32> = holder.trim().parse().ok();
                    let alive = pid.is_some_and(|p| Path::new(&format!("/proc/{p}")).exists());
                    if alive {
                        return Err(RunError::InUse {
                            dir: dir.to_path_buf(),
                            pid: holder.trim().to_string(),
                        }
                        .into());
                    }
                    // Left by a run that was killed: take it over.
                    let _ = std::fs::remove_file(&path);
                }
                Err(e) => return Err(io(&path)(e)),
            }
        }
        Err(RunError::Lock {
            dir: dir.to_path_buf(),
        }
        .into())
    }
}

impl Drop for Lock {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

/// Read a journal: its header and rows by index, each entry checked (fingerprint,
/// checksum, an index of this study and shard, no repeats). A torn last line is cut off
/// the file when `repair` is set.
fn read_journal(
    path: &Path,
    expected: &Header,
    shard: Option<(usize, usize)>,
    repair: bool,
) -> Result<BTreeMap<usize, Row>, StudyError> {
    let bytes = std::fs::read(path).map_err(io(path))?;
    let complete = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
    if complete < bytes.len() && repair {
        // Killed mid-line: keep only whole lines.
        let f = std::fs::OpenOptions::new()
            .write(true)
            .open(path)
            .map_err(io(path))?;
        f.set_len(complete as u64).map_err(io(path))?;
    }
    let text = String::from_utf8_lossy(&bytes[..complete]);
    let mut lines = text.lines();
    let header: Header = lines
        .next()
        .and_then(|l| serde_json::from_str(l).ok())
        .ok_or_else(|| RunError::NoHeader {
            path: path.to_path_buf(),
        })?;
    if &header != expected {
        return Err(RunError::Foreign {
            path: path.to_path_buf(),
            found: header.fingerprint.clone(),
            found_shard: header.shard.clone().unwrap_or_else(|| "none".into()),
            expected: expected.fingerprint.clone(),
            expected_shard: expected.shard.clone().unwrap_or_else(|| "none".into()),
        }
        .into());
    }
    let mut rows = BTreeMap::new();
    for (k, line) in lines.enumerate() {
        let at = format!("{}:{}", path.display(), k + 2);
        let bad = |why: String| {
            StudyError::from(RunError::CorruptJournal {
                at: at.clone(),
                why,
            })
        };
        let entry: Entry =
            serde_json::from_str(line).map_err(|e| bad(format!("not a journal entry ({e})")))?;
        if entry.fingerprint != expected.fingerprint {
            return Err(bad(format!(
                "an entry of another study (fingerprint {})",
                entry.fingerprint
            )));
        }
        let text = serde_json::to_string(&entry.row).expect("rows serialise");
        if fnv(text.as_bytes()) != entry.checksum {
            return Err(bad("the row does not match its checksum".into()));
        }
        let index = entry
            .row
            .design()
            .filter(|&i| i < expected.designs)
            .ok_or_else(|| {
                bad(format!(
                    "row {} is not a design of this study ({} designs)",
                    entry.row.index, expected.designs
                ))
            })?;
        if shard.is_some_and(|(k, n)| index % n != k - 1) {
            return Err(bad(format!("design {index} is not in this shard")));
        }
        if rows.insert(index, entry.row).is_some() {
            return Err(bad(format!("design {index} appears twice")));
        }
    }
    Ok(rows)
}

/// Run (or resume) a study. `progress(done, total)` is called as designs finish.
///
/// ```no_run
/// use redarm::study::Study;
/// use redarm::study::run::{RunOptions, run};
///
/// let study = Study::load(std::path::Path::new("designs/study-planar-wall.yaml"))?;
/// let opts = RunOptions { out: "studies/planar-wall".into(), resume: true, ..RunOptions::default() };
/// let summary = run(&study, &opts, &|done, total| eprintln!("{done}/{total}"))?;
/// println!("{} designs, {} ok, in {}", summary.designs, summary.ok, summary.dir.display());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn run(
    study: &Study,
    opts: &RunOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Summary, StudyError> {
    let dir = run_dir(opts);
    std::fs::create_dir_all(&dir).map_err(io(&dir))?;
    let _lock = Lock::take(&dir)?;
    let journal = dir.join("journal.jsonl");
    let mut journal_header = study.header();
    journal_header.shard = opts.shard.map(|(k, n)| format!("{k}/{n}"));
    let mut done = BTreeMap::new();
    if opts.force {
        for f in ["journal.jsonl", "results.jsonl", "results.csv"] {
            let p = dir.join(f);
            if p.exists() {
                std::fs::remove_file(&p).map_err(io(&p))?;
            }
        }
    }
    if journal.exists() {
        if !opts.resume {
            return Err(RunError::Exists {
                journal: journal.clone(),
            }
            .into());
        }
        done = read_journal(&journal, &journal_header, opts.shard, true)?;
    } else {
        let results = dir.join("results.jsonl");
        if results.exists() {
            let first = std::fs::read_to_string(&results).unwrap_or_default();
            let theirs: Option<Header> = first
                .lines()
                .next()
                .and_then(|l| serde_json::from_str(l).ok());
            if theirs.is_none_or(|h| h.fingerprint != journal_header.fingerprint) {
                return Err(RunError::OtherStudy { dir: dir.clone() }.into());
            }
        }
        // The header appears atomically: a kill now leaves no journal or a whole one.
        let head = serde_json::to_string(&journal_header).expect("headers serialise");
        atomic(&journal, format!("{head}\n").as_bytes())?;
    }
    let mine: Vec<usize> = (0..study.len())
        .filter(|i| opts.shard.is_none_or(|(k, n)| i % n == k - 1))
        .collect();
    let todo: Vec<usize> = mine
        .iter()
        .copied()
        .filter(|i| !done.contains_key(i))
        .collect();
    let resumed = mine.len() - todo.len();
    let file = std::fs::OpenOptions::new()
        .append(true)
        .open(&journal)
        .map_err(io(&journal))?;
    let writer = Mutex::new(file);
    let finished = AtomicUsize::new(resumed);
    let failure: Mutex<Option<StudyError>> = Mutex::new(None);
    let fingerprint = &study.fingerprint;
    let stopped = || crate::model::stop::requested(opts.stop.as_ref());
    let work = || {
        todo.par_iter().for_each(|&i| {
            if failure.lock().unwrap_or_else(|p| p.into_inner()).is_some() || stopped() {
                return;
            }
            let row = match &opts.stop {
                None => study.evaluate(i),
                Some(stop) => {
                    let eval = EvalOptions {
                        stop: Some(stop.clone()),
                        ..study.eval.clone()
                    };
                    study.evaluate_values(RowId::Design(i), &study.values(i), &eval)
                }
            };
            if stopped() {
                return;
            }
            let line = entry_line(fingerprint, &row);
            let mut f = writer.lock().unwrap_or_else(|e| e.into_inner());
            // One write per row: a kill leaves at most a torn last line.
            if let Err(e) = f.write_all(line.as_bytes()).and_then(|()| f.flush()) {
                *failure.lock().unwrap_or_else(|p| p.into_inner()) = Some(io(&journal)(e));
            }
            drop(f);
            progress(finished.fetch_add(1, Ordering::Relaxed) + 1, mine.len());
        })
    };
    in_pool(opts.threads, work)?;
    if let Some(e) = failure.into_inner().unwrap_or_else(|p| p.into_inner()) {
        return Err(e);
    }
    if stopped() {
        return Err(RunError::Stopped {
            journal: journal.clone(),
        }
        .into());
    }
    drop(writer);
    let rows = read_journal(&journal, &journal_header, opts.shard, false)?;
    if let Some(missing) = mine.iter().find(|i| !rows.contains_key(i)) {
        return Err(RunError::MissingRow {
            design: *missing,
            journal: journal.clone(),
        }
        .into());
    }
    let ok = rows.values().filter(|r| r.status == Status::Ok).count();
    write_results(&dir, &study.header(), &rows)?;
    Ok(Summary {
        study: study.desc.name.clone(),
        dir,
        designs: mine.len(),
        evaluated: todo.len(),
        resumed,
        ok,
    })
}

/// Run `work` on a pool of `threads` (None: the global pool).
pub fn in_pool<T: Send>(
    threads: Option<usize>,
    work: impl FnOnce() -> T + Send,
) -> Result<T, StudyError> {
    match threads {
        Some(t) => Ok(rayon::ThreadPoolBuilder::new()
            .num_threads(t.max(1))
            .build()
            .map_err(|e| StudyError::Threads {
                threads: t,
                message: e.to_string(),
            })?
            .install(work)),
        None => Ok(work()),
    }
}

/// The results file's text: the header and the rows sorted by index.
pub fn results_text(header: &Header, rows: &BTreeMap<usize, Row>) -> String {
    let mut jsonl = serde_json::to_string(header).expect("headers serialise");
    jsonl.push('\n');
    for r in rows.values() {
        jsonl.push_str(&serde_json::to_string(r).expect("rows serialise"));
        jsonl.push('\n');
    }
    jsonl
}

/// Write results.jsonl and results.csv (atomically) from the header and sorted rows.
fn write_results(
    dir: &Path,
    header: &Header,
    rows: &BTreeMap<usize, Row>,
) -> Result<(), StudyError> {
    atomic(
        &dir.join("results.jsonl"),
        results_text(header, rows).as_bytes(),
    )?;
    atomic(&dir.join("results.csv"), csv(header, rows).as_bytes())
}

/// One CSV row per design: index, parameters, status, score, reach, length, mass,
/// figures; the header line names each column with its unit.
fn csv(header: &Header, rows: &BTreeMap<usize, Row>) -> String {
    let quote = |s: &str| {
        if s.contains([',', '"', '\n']) {
            format!("\"{}\"", s.replace('"', "\"\""))
        } else {
            s.to_string()
        }
    };
    let num = |v: Option<f64>| v.map_or_else(String::new, |x| x.to_string());
    let mut out = String::new();
    let mut head = vec!["index".to_string()];
    head.extend(header.parameters.iter().map(|p| {
        quote(&if p.unit == "1" {
            p.name.clone()
        } else {
            format!("{} [{}]", p.name, p.unit)
        })
    }));
    head.extend(
        [
            "status",
            "reason",
            "score",
            "score_error",
            "reach [m]",
            "total_length [m]",
            "mass [kg]",
        ]
        .map(String::from),
    );
    head.extend(
        header
            .figures
            .iter()
            .map(|f| quote(&format!("{} [{}]", f.name, f.unit))),
    );
    out.push_str(&head.join(","));
    out.push('\n');
    for r in rows.values() {
        let mut cells = vec![r.index.to_string()];
        cells.extend(
            header
                .parameters
                .iter()
                .map(|p| match r.parameters.get(&p.name) {
                    Some(super::row::Value::Real(v)) => v.to_string(),
                    Some(super::row::Value::Count(n)) => n.to_string(),
                    Some(super::row::Value::Choice(c)) => quote(c),
                    None => String::new(),
                }),
        );
        cells.push(r.status.name().to_string());
        cells.push(quote(r.reason.as_deref().unwrap_or("")));
        cells.push(num(r.score));
        cells.push(num(r.score_error));
        cells.push(num(r.reach));
        cells.push(num(r.total_length));
        cells.push(num(r.mass));
        cells.extend(
            header
                .figures
                .iter()
                .map(|f| num(r.figures.get(&f.name).copied())),
        );
        out.push_str(&cells.join(","));
        out.push('\n');
    }
    out
}

fn atomic(path: &Path, bytes: &[u8]) -> Result<(), StudyError> {
    crate::spec::output::write_atomic(path, bytes).map_err(io(path))
}

/// A results file: its header and rows, each checked to belong to it.
pub fn read_results(path: &Path) -> Result<(Header, Vec<Row>), StudyError> {
    let text = std::fs::read_to_string(path).map_err(io(path))?;
    parse_results(path, &text)
}

/// Parse results text (see [`read_results`]): rows by line, with line numbers in errors.
pub fn parse_results(path: &Path, text: &str) -> Result<(Header, Vec<Row>), StudyError> {
    let mut lines = text.lines();
    let header: Header = lines
        .next()
        .and_then(|l| serde_json::from_str(l).ok())
        .ok_or_else(|| {
            StudyError::from(RunError::BadFile {
                at: format!("{}:1", path.display()),
                why: "not a study results file: the first line is not its header".into(),
            })
        })?;
    let mut rows = Vec::new();
    for (k, l) in lines.enumerate() {
        let row: Row = serde_json::from_str(l).map_err(|e| {
            StudyError::from(RunError::BadFile {
                at: format!("{}:{}", path.display(), k + 2),
                why: format!("not a result row: {e}"),
            })
        })?;
        if row.design().is_none_or(|i| i >= header.designs) {
            return Err(RunError::BadFile {
                at: format!("{}:{}", path.display(), k + 2),
                why: format!(
                    "row {} is not a design of this study ({} designs)",
                    row.index, header.designs
                ),
            }
            .into());
        }
        rows.push(row);
    }
    Ok((header, rows))
}

/// Merge the shards `shard-K-of-N/` under `dir` into `dir/results.jsonl` and `.csv`:
/// every shard must be complete, belong to the same study, and together cover every
/// design exactly once.
pub fn merge(dir: &Path) -> Result<Summary, StudyError> {
    let mut shards: BTreeMap<usize, (usize, PathBuf)> = BTreeMap::new();
    let entries = std::fs::read_dir(dir).map_err(io(dir))?;
    let mut total = None;
    for e in entries {
        let e = e.map_err(io(dir))?;
        let name = e.file_name().to_string_lossy().into_owned();
        let Some(rest) = name.strip_prefix("shard-") else {
            continue;
        };
        let parsed = rest
            .split_once("-of-")
            .and_then(|(k, n)| Some((k.parse::<usize>().ok()?, n.parse::<usize>().ok()?)));
        let Some((k, n)) = parsed else { continue };
        if *total.get_or_insert(n) != n {
            return Err(MergeError::Mixed {
                dir: dir.to_path_buf(),
                a: total.unwrap_or(0),
                b: n,
            }
            .into());
        }
        shards.insert(k, (n, e.path()));
    }
    let n = total.ok_or_else(|| {
        StudyError::from(MergeError::NoShards {
            dir: dir.to_path_buf(),
        })
    })?;
    let missing: Vec<usize> = (1..=n).filter(|k| !shards.contains_key(k)).collect();
    if !missing.is_empty() {
        return Err(MergeError::Missing {
            dir: dir.to_path_buf(),
            missing,
            n,
        }
        .into());
    }
    let mut header: Option<Header> = None;
    let mut rows = BTreeMap::new();
    for (k, (_, path)) in &shards {
        let results = path.join("results.jsonl");
        if !results.exists() {
            return Err(MergeError::Unfinished { k: *k, n, results }.into());
        }
        let (h, r) = read_results(&results)?;
        match &header {
            None => header = Some(h),
            Some(first) if *first != h => {
                return Err(MergeError::OtherStudy {
                    k: *k,
                    found: h.fingerprint.clone(),
                    first: first.fingerprint.clone(),
                }
                .into());
            }
            _ => {}
        }
        for row in r {
            let i = row.design().expect("checked by read_results");
            if i % n != k - 1 {
                return Err(MergeError::WrongShard {
                    k: *k,
                    n,
                    design: i,
                    belongs: i % n + 1,
                }
                .into());
            }
            if rows.insert(i, row).is_some() {
                return Err(MergeError::Twice(i).into());
            }
        }
    }
    let header = header.expect("at least one shard");
    let designs = header.designs;
    if let Some(i) = (0..designs).find(|i| !rows.contains_key(i)) {
        return Err(MergeError::Uncovered { design: i, designs }.into());
    }
    let ok = rows.values().filter(|r| r.status == Status::Ok).count();
    write_results(dir, &header, &rows)?;
    Ok(Summary {
        study: header.study.clone(),
        dir: dir.to_path_buf(),
        designs,
        evaluated: 0,
        resumed: designs,
        ok,
    })
}
