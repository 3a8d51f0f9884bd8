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
            Self::Invalid { location, .. } => Some(location),
        }
    }

    pub fn message(&self) -> String {
        match self {
            Self::Io { source, .. } => format!("cannot read: {source}"),
            Self::Invalid { message, .. } => message.clone(),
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
