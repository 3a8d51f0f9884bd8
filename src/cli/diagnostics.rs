//! CLI errors and how they are shown: miette reports with the offending line of the file.

use std::path::PathBuf;

use miette::{Diagnostic, NamedSource, SourceSpan};

use crate::spec::yaml::FileKind;
use crate::spec::{Location, SpecError};
use crate::study::StudyError;

/// Everything a command can fail with, by exit code.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// Bad input: exit code 2.
    #[error(transparent)]
    Spec(#[from] SpecError),
    /// Bad arguments that clap could not catch: exit code 2.
    #[error("{0}")]
    Usage(String),
    /// The evaluation could not run (too large a grid, bad options): exit code 2.
    #[error(transparent)]
    Fom(crate::fom::FomError),
    /// A study could not run (its directory, journal or shards): exit code 2.
    #[error(transparent)]
    Study(StudyError),
    /// A plot or report could not be drawn: exit code 2.
    #[error(transparent)]
    Plot(#[from] crate::report::plot::PlotError),
    /// Writing output failed: exit code 2.
    #[error("cannot write {path}: {source}")]
    Write {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

impl From<crate::check::CheckError> for CliError {
    fn from(e: crate::check::CheckError) -> Self {
        use crate::check::CheckError;
        match e {
            CheckError::Spec(s) => s.into(),
            CheckError::Fom(f) => f.into(),
            CheckError::Study(s) => s.into(),
        }
    }
}

impl From<crate::fom::FomError> for CliError {
    fn from(e: crate::fom::FomError) -> Self {
        match e {
            crate::fom::FomError::TooLarge { .. } => {
                CliError::Usage(format!("{e}: lower --resolution (or raise --max-memory)"))
            }
            other => CliError::Fom(other),
        }
    }
}

impl From<StudyError> for CliError {
    fn from(e: StudyError) -> Self {
        use crate::study::{MergeError as M, RunError as R};
        let advice = match &e {
            StudyError::Run(R::InUse { .. }) => ": wait for it, or use another --out",
            StudyError::Run(R::Foreign { .. }) => ": pass --force to replace it",
            StudyError::Run(R::CorruptJournal { .. }) => {
                " (remove the line, or run again with --force)"
            }
            StudyError::Run(R::Exists { .. }) => {
                ": pass --resume to continue that run, or --force to replace it"
            }
            StudyError::Run(R::OtherStudy { .. }) => {
                ": pass --force to replace them, or use another --out"
            }
            StudyError::Merge(M::Missing { .. }) => {
                ": run them (redarm study ... --shard K/N) before merging"
            }
            StudyError::Merge(M::Unfinished { .. }) => ": resume it with --resume",
            _ => "",
        };
        match e {
            StudyError::Spec(s) => CliError::Spec(s),
            StudyError::Io { path, source } => CliError::Write { path, source },
            other if !advice.is_empty() => CliError::Usage(format!("{other}{advice}")),
            other => CliError::Study(other),
        }
    }
}

impl CliError {
    /// Print to stderr: a located error with its source line (and advice on the flag
    /// that mends it), or a plain message.
    pub fn report(&self) {
        let CliError::Spec(e) = self else {
            return eprintln!("error: {self}");
        };
        let advice = match e {
            SpecError::WrongKind { found, .. } => match found {
                FileKind::Design => ": give it as the DESIGN or ROBOT argument",
                FileKind::Scene => ": give it with --obstacles",
                FileKind::Study => ": run it with `redarm study`",
                FileKind::Path => ": give it with --path",
            },
            SpecError::AmbiguousTip { .. } => " (--tip, or `tip:` in a design file)",
            _ => "",
        };
        match e.location() {
            Some(at) => eprintln!(
                "{:?}",
                located_report(at, &format!("{}{advice}", e.message()))
            ),
            None => eprintln!("error: {self}"),
        }
    }
}

/// Print a file's check error as [`CliError::report`] prints it.
pub fn report_check_error(e: &crate::check::CheckError) {
    match e.location() {
        Some(location) => eprintln!("{:?}", located_report(location, &e.message())),
        None => eprintln!("error: {e}"),
    }
}

#[derive(Debug, thiserror::Error, Diagnostic)]
#[error("{location}: {message}")]
#[diagnostic(code(redarm::input))]
struct Located {
    location: String,
    message: String,
    #[source_code]
    src: Option<NamedSource<String>>,
    #[label("here")]
    span: Option<SourceSpan>,
}

/// Long messages stay on one line so that CI logs can match and annotate them.
fn install_hook() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let _ = miette::set_hook(Box::new(|_| {
            Box::new(miette::MietteHandlerOpts::new().wrap_lines(false).build())
        }));
    });
}

/// Bytes of a source line beyond which its snippet is not shown.
const MAX_SNIPPET_LINE: usize = 500;

fn located_report(location: &Location, message: &str) -> miette::Report {
    install_hook();
    // The snippet is left out for a very long line: the handler cannot lay it out (and the
    // message already gives file, line and column).
    let text = std::fs::read_to_string(&location.file).ok().filter(|t| {
        let line = t
            .lines()
            .nth(location.line.saturating_sub(1) as usize)
            .unwrap_or("");
        line.len() <= MAX_SNIPPET_LINE
    });
    let span = text
        .as_ref()
        .and_then(|t| location.offset_in(t))
        .map(|o| SourceSpan::from((o, 1)));
    let src = text.map(|t| NamedSource::new(location.file.display().to_string(), t));
    miette::Report::new(Located {
        location: location.to_string(),
        message: message.to_string(),
        src: if span.is_some() { src } else { None },
        span,
    })
}
