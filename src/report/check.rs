//! `check`: each file's verdict (`pass`, `uncertain`, `fail`, `invalid`), its
//! requirements' outcomes (value, error estimate and unit, bound, verdict, where the
//! requirement is written), and the totals.

use serde::Serialize;

use crate::check::{CheckError, CheckedRequirement, FileCheck};
use crate::fom::Verdict;

/// One file.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FileReport {
    pub file: String,
    /// `pass`, `uncertain`, `fail` or `invalid`.
    pub verdict: &'static str,
    /// What the file describes (valid files).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub summary: Option<String>,
    /// Why the file is invalid, and where.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub location: Option<String>,
    pub requirements: Vec<CheckedRequirement>,
    pub notes: Vec<String>,
}

/// `redarm check`: every file, and how many passed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CheckReport {
    pub schema_version: u32,
    /// Whether an uncertain requirement counts as failed.
    pub strict: bool,
    pub files: Vec<FileReport>,
    pub passed: usize,
    pub uncertain: usize,
    pub failed: usize,
    pub invalid: usize,
}

impl CheckReport {
    /// The last line of the text output: files and requirements by verdict.
    pub fn summary(&self) -> String {
        let (p, u, f, i) = (self.passed, self.uncertain, self.failed, self.invalid);
        let n = self.files.len();
        format!("{n} files: {p} passed, {u} uncertain, {f} failed requirements, {i} invalid")
    }

    pub fn new(results: &[(String, Result<FileCheck, CheckError>)], strict: bool) -> Self {
        let files: Vec<FileReport> = results
            .iter()
            .map(|(name, r)| match r {
                Err(e) => FileReport {
                    file: name.clone(),
                    verdict: "invalid",
                    summary: None,
                    error: Some(e.message()),
                    location: e.location().map(|l| l.to_string()),
                    requirements: Vec::new(),
                    notes: Vec::new(),
                },
                Ok(c) => FileReport {
                    file: name.clone(),
                    verdict: file_verdict(c, strict),
                    summary: Some(c.summary.clone()),
                    error: None,
                    location: None,
                    requirements: c.outcomes.clone(),
                    notes: c.notes.clone(),
                },
            })
            .collect();
        let count = |v: &str| files.iter().filter(|f| f.verdict == v).count();
        Self {
            schema_version: super::SCHEMA_VERSION,
            strict,
            passed: count("pass"),
            uncertain: count("uncertain"),
            failed: count("fail"),
            invalid: count("invalid"),
            files,
        }
    }

    /// 2 when a file is invalid, else 1 when a requirement failed (or, strict, is
    /// uncertain), else 0.
    pub fn exit_code(&self) -> u8 {
        if self.invalid > 0 {
            2
        } else if self.failed > 0 {
            1
        } else {
            0
        }
    }
}

/// `fail` when a requirement fails (or, strict, is uncertain), `uncertain` when one is,
/// else `pass`.
pub fn file_verdict(c: &FileCheck, strict: bool) -> &'static str {
    let (bad, unsure) = (c.count(Verdict::Fail), c.count(Verdict::Uncertain));
    if bad > 0 || (strict && unsure > 0) {
        "fail"
    } else if unsure > 0 {
        "uncertain"
    } else {
        "pass"
    }
}

/// A requirement that did not pass, said where it is written: `error` (failed, or
/// uncertain under `strict`) or `warning` (uncertain).
#[derive(Debug, Clone, PartialEq)]
pub struct Annotation {
    pub level: &'static str,
    pub location: crate::spec::Location,
    pub message: String,
}

/// Every requirement of `check` that did not pass.
pub fn annotations(check: &FileCheck, strict: bool) -> Vec<Annotation> {
    check
        .outcomes
        .iter()
        .filter(|o| o.outcome.verdict != Verdict::Pass)
        .map(|c| {
            let (o, r) = (&c.outcome, &c.outcome.requirement);
            let fail = o.verdict == Verdict::Fail;
            Annotation {
                level: if fail || strict { "error" } else { "warning" },
                location: c.location.clone(),
                message: format!(
                    "requirement {} {} {}: measured {:.6} ± {:.6} {}",
                    r.label(),
                    r.bound(),
                    if fail {
                        "not met"
                    } else {
                        "uncertain (the margin is within the error estimate)"
                    },
                    o.value,
                    o.error,
                    o.unit
                ),
            }
        })
        .collect()
}

/// The file's verdict line (`PASS name: summary, k of n requirements met`) and its table
/// of requirements (value, error estimate, unit, bound, verdict).
pub fn file_table(name: &str, check: &FileCheck, strict: bool) -> String {
    let n = check.outcomes.len();
    let (met, unsure) = (check.count(Verdict::Pass), check.count(Verdict::Uncertain));
    let tally = if n == 0 {
        String::new()
    } else if unsure > 0 {
        format!(", {met} of {n} requirements met, {unsure} uncertain")
    } else {
        format!(", {met} of {n} requirements met")
    };
    let verdict = file_verdict(check, strict).to_uppercase();
    let mut out = format!("{verdict} {name}: {}{tally}\n", check.summary);
    for c in &check.outcomes {
        let (o, r) = (&c.outcome, &c.outcome.requirement);
        out.push_str(&format!(
            "    {:<32} {:>28} {:<4} {:<18} {}\n",
            r.label(),
            format!("{:.6} ± {:.6}", o.value, o.error),
            o.unit,
            r.bound(),
            o.verdict.name()
        ));
    }
    out
}
