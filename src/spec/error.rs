//! Errors of the file layer: every one names the file, a 1-based line and column, and
//! what was expected there.

use std::fmt;
use std::path::{Path, PathBuf};

/// A place in an input file (1-based line and column; 0 means "unknown").
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Location {
    pub file: PathBuf,
    pub line: u64,
    pub column: u64,
}

impl Location {
    pub fn new(file: &Path, line: u64, column: u64) -> Self {
        Self {
            file: file.to_path_buf(),
            line,
            column,
        }
    }

    /// The start of a file, for problems that belong to the whole document.
    pub fn start(file: &Path) -> Self {
        Self::new(file, 1, 1)
    }

    /// From a serde-saphyr location; unknown positions map to the start of the file.
    pub fn from_yaml(file: &Path, loc: &serde_saphyr::Location) -> Self {
        if loc.line() == 0 {
            Self::start(file)
        } else {
            Self::new(file, loc.line(), loc.column())
        }
    }

    /// From a byte offset into `text` (used for XML, where the parser gives offsets).
    pub fn from_offset(file: &Path, text: &str, offset: usize) -> Self {
        let offset = offset.min(text.len());
        let before = &text[..offset];
        let line = before.matches('\n').count() as u64 + 1;
        let column = before.rfind('\n').map_or(before.chars().count(), |nl| {
            before[nl + 1..].chars().count()
        }) as u64
            + 1;
        Self::new(file, line, column)
    }
}

impl Location {
    /// The byte offset of this line and column in `text` (None past its end).
    pub fn offset_in(&self, text: &str) -> Option<usize> {
        let start = if self.line <= 1 {
            0
        } else {
            text.match_indices('\n').nth((self.line - 2) as usize)?.0 + 1
        };
        let rest = &text[start..];
        let col = rest
            .char_indices()
            .nth(self.column.saturating_sub(1) as usize)
            .map_or(rest.len(), |(i, _)| i);
        let o = start + col;
        (o < text.len()).then_some(o)
    }
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}:{}", self.file.display(), self.line, self.column)
    }
}

/// An input file that could not be read or does not describe a valid object.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SpecError {
    #[error("{path}: cannot read: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The file is not well-formed, or a value is not of the expected form.
    #[error("{location}: {message}")]
    Invalid { location: Location, message: String },
    /// A file of another kind than the one expected (a scene given as a design).
    #[error("{location}: this is {}, not {}", .found.name(), .expected.name())]
    WrongKind {
        location: Location,
        found: super::yaml::FileKind,
        expected: super::yaml::FileKind,
    },
    /// A URDF with several leaf links and no tool link named.
    #[error(
        "{location}: the URDF has {} leaf links; name the tool link, one of: {}",
        .leaves.len(),
        .leaves.join(", ")
    )]
    AmbiguousTip {
        location: Location,
        leaves: Vec<String>,
    },
}

impl SpecError {
    pub fn invalid(location: Location, message: impl Into<String>) -> Self {
        Self::Invalid {
            location,
            message: message.into(),
        }
    }

    pub fn location(&self) -> Option<&Location> {
        match self {
            Self::Io { .. } => None,
            Self::Invalid { location, .. }
            | Self::WrongKind { location, .. }
            | Self::AmbiguousTip { location, .. } => Some(location),
        }
    }

    /// The message without its location.
    pub fn message(&self) -> String {
        match self {
            Self::Io { source, .. } => format!("cannot read: {source}"),
            Self::Invalid { message, .. } => message.clone(),
            other => {
                let text = other.to_string();
                let at = other.location().map(|l| l.to_string()).unwrap_or_default();
                text.strip_prefix(&format!("{at}: "))
                    .unwrap_or(&text)
                    .to_string()
            }
        }
    }
}

/// Put a domain error (a value out of range, a shape that cannot be built) where its
/// value is written.
pub(crate) trait Located<T> {
    fn located(self, location: &Location) -> Result<T, SpecError>;
}

impl<T, E: fmt::Display> Located<T> for Result<T, E> {
    fn located(self, location: &Location) -> Result<T, SpecError> {
        self.map_err(|e| SpecError::invalid(location.clone(), e.to_string()))
    }
}

/// Read a whole file as UTF-8 text.
pub fn read_text(path: &Path) -> Result<String, SpecError> {
    std::fs::read_to_string(path).map_err(|source| SpecError::Io {
        path: path.to_path_buf(),
        source,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offsets_map_to_line_and_column() {
        let text = "ab\ncde\nf";
        let p = Path::new("x");
        assert_eq!(Location::from_offset(p, text, 0).to_string(), "x:1:1");
        assert_eq!(Location::from_offset(p, text, 4).to_string(), "x:2:2");
        assert_eq!(Location::from_offset(p, text, 7).to_string(), "x:3:1");
    }
}
