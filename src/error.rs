//! Typed errors of the library.
//!
//! Every error names what failed: the parameter, the file and position, or the
//! reason. The binary adds context (with `anyhow`) and prints them; library code
//! never panics on bad input.

use std::path::PathBuf;

/// Result alias used across the crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Where in an input a problem was found.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Position {
    /// No position (the whole input).
    None,
    /// A 1-based line number, with an optional column (1-based index or name).
    Line {
        /// 1-based line number.
        line: usize,
        /// The column (its header name or 1-based index), when known.
        column: Option<String>,
    },
    /// A byte offset from the start of a binary file.
    Byte(u64),
}

impl std::fmt::Display for Position {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Position::None => Ok(()),
            Position::Line { line, column: None } => write!(f, "line {line}"),
            Position::Line {
                line,
                column: Some(c),
            } => write!(f, "line {line}, column {c}"),
            Position::Byte(b) => write!(f, "byte offset {b}"),
        }
    }
}

/// Errors of brdfkit.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A model parameter is missing, unknown, malformed or out of range.
    #[error("parameter `{name}`: {reason}")]
    Param {
        /// The parameter's name (e.g. `f`, `rho_d`, `lobe`).
        name: String,
        /// What is wrong with it.
        reason: String,
    },
    /// An unknown model name.
    #[error("unknown model `{0}` (expected one of: lambert, phong, cook-torrance)")]
    UnknownModel(String),
    /// A file could not be parsed.
    #[error("{}{}: {reason}", path.display(), if matches!(position, Position::None) { String::new() } else { format!(", {position}") })]
    Parse {
        /// The file (or `<stdin>`, `<memory>`).
        path: PathBuf,
        /// Where in the file.
        position: Position,
        /// What is wrong.
        reason: String,
    },
    /// An I/O error on a named file.
    #[error("{}: {cause}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error (in the message; not repeated as a source).
        cause: std::io::Error,
    },
    /// An output file exists and overwriting was not asked for.
    #[error("{}: file exists (use --force to overwrite)", .0.display())]
    Exists(PathBuf),
    /// Input data cannot be used for the requested operation.
    #[error("invalid data: {0}")]
    Data(String),
    /// A fit failed.
    #[error("fit failed: {0}")]
    Fit(String),
}

impl Error {
    /// A parameter error.
    pub fn param(name: impl Into<String>, reason: impl Into<String>) -> Self {
        Error::Param {
            name: name.into(),
            reason: reason.into(),
        }
    }

    /// A parse error at a position in a file.
    pub fn parse(path: impl Into<PathBuf>, position: Position, reason: impl Into<String>) -> Self {
        Error::Parse {
            path: path.into(),
            position,
            reason: reason.into(),
        }
    }

    /// An I/O error on a file.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            cause: source,
        }
    }
}
