//! Running a study: designs in parallel, rows streamed to a journal as they finish,
//! resumable after any interruption, shardable, and merged back.
//!
//! Files in the output directory (a shard writes to `shard-K-of-N/` inside it):
//! - `journal.jsonl`: a header line, then one row per finished design in the order they
//!   finished, each written whole and flushed before the next. On `--resume` a torn last
//!   line (the process was killed mid-write) is cut off and the designs already there
//!   are skipped, so no row is lost or written twice.
//! - `results.jsonl` and `results.csv`, written atomically when every design of the run
//!   is done: the header and the rows sorted by design index. They are the same bytes for
//!   any thread count, for a resumed run, and (after `merge`) for a sharded one.

use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;
use serde_json::{Value as Json, json};

use super::{Study, StudyError, column_name, space};

/// How to run.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    pub out: PathBuf,
    /// (K, N): this run does the designs with index % N == K - 1.
    pub shard: Option<(usize, usize)>,
    pub resume: bool,
    pub threads: Option<usize>,
}

/// What a run did.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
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

/// The header every results file of this study starts with (no shard information).
pub fn header(study: &Study) -> Json {
    json!({
        "study": study.desc.name,
        "fingerprint": study.fingerprint,
        "designs": study.len(),
        "parameters": study.params.iter().map(|p| space::parameter_name(p).to_string()).collect::<Vec<_>>(),
        "figures": study.figure_columns().iter().map(|(f, o)| column_name(*f, o.as_deref())).collect::<Vec<_>>(),
        "objective": study.desc.file.objective.iter().map(|t| json!({
            "column": column_name(t.value.figure, t.value.obstacle.as_deref()),
            "weight": t.value.weight,
        })).collect::<Vec<_>>(),
        "pareto": study.desc.file.pareto.iter().map(|t| json!({
            "column": column_name(t.value.figure, t.value.obstacle.as_deref()),
            "sense": match t.value.sense { crate::spec::study::Sense::Max => "max", crate::spec::study::Sense::Min => "min" },
        })).collect::<Vec<_>>(),
    })
}

/// The directory a run writes to.
pub fn run_dir(opts: &RunOptions) -> PathBuf {
    match opts.shard {
        Some((k, n)) => opts.out.join(format!("shard-{k}-of-{n}")),
        None => opts.out.clone(),
    }
}

/// Read a journal: its header and rows by index; a torn last line is cut off the file.
fn read_journal(path: &Path) -> Result<(Json, BTreeMap<usize, String>), StudyError> {
    let bytes = std::fs::read(path).map_err(io(path))?;
    let complete = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
    if complete < bytes.len() {
        // Killed mid-line: keep only whole lines.
        let f = std::fs::OpenOptions::new()
            .write(true)
            .open(path)
            .map_err(io(path))?;
        f.set_len(complete as u64).map_err(io(path))?;
    }
    let text = String::from_utf8_lossy(&bytes[..complete]);
    let mut lines = text.lines();
    let header: Json = lines
        .next()
        .and_then(|l| serde_json::from_str(l).ok())
        .ok_or_else(|| StudyError::Invalid(format!("{}: no header line", path.display())))?;
    let mut rows = BTreeMap::new();
    for line in lines {
        let row: Json = serde_json::from_str(line).map_err(|e| {
            StudyError::Invalid(format!("{}: a row is not JSON: {e}", path.display()))
        })?;
        let index = row["index"].as_u64().ok_or_else(|| {
            StudyError::Invalid(format!("{}: a row has no index", path.display()))
        })?;
        rows.insert(index as usize, line.to_string());
    }
    Ok((header, rows))
}

/// Run (or resume) a study. `progress(done, total)` is called as designs finish.
pub fn run(
    study: &Study,
    opts: &RunOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Summary, StudyError> {
    let dir = run_dir(opts);
    std::fs::create_dir_all(&dir).map_err(io(&dir))?;
    let journal = dir.join("journal.jsonl");
    let mut journal_header = header(study);
    journal_header["shard"] = json!(opts.shard.map(|(k, n)| format!("{k}/{n}")));
    let mut done = BTreeMap::new();
    if journal.exists() {
        if !opts.resume {
            return Err(StudyError::Invalid(format!(
                "{} exists: pass --resume to continue that run, or remove it",
                journal.display()
            )));
        }
        let (h, rows) = read_journal(&journal)?;
        if h != journal_header {
            return Err(StudyError::Invalid(format!(
                "{} belongs to another study or shard (fingerprint {}, shard {}): cannot resume",
                journal.display(),
                h["fingerprint"],
                h["shard"]
            )));
        }
        done = rows;
    } else {
        // The header appears atomically: a kill now leaves no journal or a whole one.
        atomic(&journal, format!("{journal_header}\n").as_bytes())?;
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
    let work = || {
        todo.par_iter().for_each(|&i| {
            let line = format!("{}\n", study.evaluate(i));
            let mut f = writer.lock().unwrap_or_else(|e| e.into_inner());
            // One write per row: a kill leaves at most a torn last line.
            if let Err(e) = f.write_all(line.as_bytes()).and_then(|()| f.flush()) {
                *failure.lock().unwrap_or_else(|p| p.into_inner()) = Some(io(&journal)(e));
            }
            drop(f);
            progress(finished.fetch_add(1, Ordering::Relaxed) + 1, mine.len());
        })
    };
    match opts.threads {
        Some(t) => rayon::ThreadPoolBuilder::new()
            .num_threads(t.max(1))
            .build()
            .map_err(|e| StudyError::Invalid(format!("cannot start {t} threads: {e}")))?
            .install(work),
        None => work(),
    }
    if let Some(e) = failure.into_inner().unwrap_or_else(|p| p.into_inner()) {
        return Err(e);
    }
    drop(writer);
    let (_, rows) = read_journal(&journal)?;
    if let Some(missing) = mine.iter().find(|i| !rows.contains_key(i)) {
        return Err(StudyError::Invalid(format!(
            "design {missing} has no row in {}",
            journal.display()
        )));
    }
    let ok = rows
        .values()
        .filter(|r| r.contains("\"status\":\"ok\""))
        .count();
    write_results(&dir, &header(study), &rows)?;
    Ok(Summary {
        dir,
        designs: mine.len(),
        evaluated: todo.len(),
        resumed,
        ok,
    })
}

/// Write results.jsonl and results.csv (atomically) from the header and sorted rows.
fn write_results(
    dir: &Path,
    header: &Json,
    rows: &BTreeMap<usize, String>,
) -> Result<(), StudyError> {
    let mut jsonl = format!("{header}\n");
    for r in rows.values() {
        jsonl.push_str(r);
        jsonl.push('\n');
    }
    atomic(&dir.join("results.jsonl"), jsonl.as_bytes())?;
    atomic(&dir.join("results.csv"), csv(header, rows).as_bytes())
}

/// One CSV row per design: index, parameters, status, score, length, mass, figures.
fn csv(header: &Json, rows: &BTreeMap<usize, String>) -> String {
    let names = |k: &str| -> Vec<String> {
        header[k]
            .as_array()
            .map(|a| {
                a.iter()
                    .filter_map(|v| v.as_str().map(str::to_string))
                    .collect()
            })
            .unwrap_or_default()
    };
    let (params, figures) = (names("parameters"), names("figures"));
    let quote = |s: &str| {
        if s.contains([',', '"', '\n']) {
            format!("\"{}\"", s.replace('"', "\"\""))
        } else {
            s.to_string()
        }
    };
    let cell = |v: &Json| match v {
        Json::Null => String::new(),
        Json::String(s) => quote(s),
        other => other.to_string(),
    };
    let mut out = String::new();
    let mut head = vec!["index".to_string()];
    head.extend(params.iter().map(|p| quote(p)));
    head.extend(["status", "score", "total_length", "mass"].map(String::from));
    head.extend(figures.iter().map(|f| quote(f)));
    out.push_str(&head.join(","));
    out.push('\n');
    for r in rows.values() {
        let row: Json = serde_json::from_str(r).unwrap_or(Json::Null);
        let mut cells = vec![cell(&row["index"])];
        cells.extend(params.iter().map(|p| cell(&row["parameters"][p])));
        for k in ["status", "score", "total_length", "mass"] {
            cells.push(cell(&row[k]));
        }
        cells.extend(figures.iter().map(|f| cell(&row["figures"][f])));
        out.push_str(&cells.join(","));
        out.push('\n');
    }
    out
}

fn atomic(path: &Path, bytes: &[u8]) -> Result<(), StudyError> {
    crate::spec::error::write_atomic(path, bytes).map_err(io(path))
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
            return Err(StudyError::Invalid(format!(
                "{} has shards of {} and of {n} parts: they are not one run",
                dir.display(),
                total.unwrap_or(0)
            )));
        }
        shards.insert(k, (n, e.path()));
    }
    let n = total.ok_or_else(|| {
        StudyError::Invalid(format!("{}: no shard-K-of-N directories", dir.display()))
    })?;
    let missing: Vec<usize> = (1..=n).filter(|k| !shards.contains_key(k)).collect();
    if !missing.is_empty() {
        return Err(StudyError::Invalid(format!(
            "{}: shards {missing:?} of {n} are missing: run them (redarm study ... --shard K/{n}) before merging",
            dir.display()
        )));
    }
    let mut header: Option<Json> = None;
    let mut rows = BTreeMap::new();
    for (k, (_, path)) in &shards {
        let results = path.join("results.jsonl");
        if !results.exists() {
            return Err(StudyError::Invalid(format!(
                "shard {k} of {n} is not finished ({} missing): resume it with --resume",
                results.display()
            )));
        }
        let (h, r) = read_journal(&results)?;
        match &header {
            None => header = Some(h),
            Some(first) if *first != h => {
                return Err(StudyError::Invalid(format!(
                    "shard {k} belongs to another study (fingerprint {} vs {})",
                    h["fingerprint"], first["fingerprint"]
                )));
            }
            _ => {}
        }
        for (i, line) in r {
            if rows.insert(i, line).is_some() {
                return Err(StudyError::Invalid(format!(
                    "design {i} appears in two shards"
                )));
            }
        }
    }
    let header = header.expect("at least one shard");
    let designs = header["designs"].as_u64().unwrap_or(0) as usize;
    if let Some(i) = (0..designs).find(|i| !rows.contains_key(i)) {
        return Err(StudyError::Invalid(format!(
            "design {i} of {designs} is in no shard"
        )));
    }
    if rows.len() != designs {
        return Err(StudyError::Invalid(format!(
            "{} rows for a study of {designs} designs",
            rows.len()
        )));
    }
    let ok = rows
        .values()
        .filter(|r| r.contains("\"status\":\"ok\""))
        .count();
    write_results(dir, &header, &rows)?;
    Ok(Summary {
        dir: dir.to_path_buf(),
        designs,
        evaluated: 0,
        resumed: designs,
        ok,
    })
}
