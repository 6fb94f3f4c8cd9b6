//! One error type for everything a user can get wrong: files, parameters, trajectories.
//!
//! Every variant that comes from a file carries the file name and, where the format has them,
//! the line and column, so that a message reads like a compiler's: `arm.ron:12:5: ...`.

use std::fmt;
use std::path::PathBuf;

/// A place in an input file: file name, line and column (1-based; 0 when unknown).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Location {
    /// The file the problem is in (or a label such as `<bundled happee1994_arm>`).
    pub file: PathBuf,
    /// 1-based line, 0 when unknown.
    pub line: usize,
    /// 1-based column, 0 when unknown.
    pub column: usize,
}

impl Location {
    /// A location with line and column.
    pub fn new(file: impl Into<PathBuf>, line: usize, column: usize) -> Self {
        Self {
            file: file.into(),
            line,
            column,
        }
    }
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file.display())?;
        if self.line > 0 {
            write!(f, ":{}", self.line)?;
            if self.column > 0 {
                write!(f, ":{}", self.column)?;
            }
        }
        Ok(())
    }
}

/// Everything that can go wrong in myoinverse, as a value.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A model file that cannot be read as the schema expects (syntax, unknown field, wrong type).
    #[error("{location}: {message}")]
    ModelSyntax {
        /// Where in the file.
        location: Location,
        /// What was expected.
        message: String,
    },
    /// A model whose values are wrong (negative Fmax, unknown DOF name, ...).
    #[error("{file}: {path}: {message}", file = file.display())]
    ModelInvalid {
        /// The model file.
        file: PathBuf,
        /// Where in the model, e.g. `muscles[1] (retroflexor).fmax`.
        path: String,
        /// What is wrong and what was expected.
        message: String,
    },
    /// A data file (CSV motion, inputs) with a problem at a given place.
    #[error("{location}: {message}")]
    Data {
        /// Where in the file (line = CSV line, column = CSV column number).
        location: Location,
        /// What is wrong.
        message: String,
    },
    /// Arguments to a library call that do not fit the model (sizes, names, options).
    #[error("{0}")]
    Invalid(String),
    /// A file that cannot be opened, read or written.
    #[error("{path}: {source}", path = path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
}

impl Error {
    /// An [`Error::Invalid`] from anything printable.
    pub fn invalid(message: impl Into<String>) -> Self {
        Error::Invalid(message.into())
    }

    /// An [`Error::Io`] for a path.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            source,
        }
    }
}

/// Result with [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
