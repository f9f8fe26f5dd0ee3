//! Errors of the library: one type, with a kind that decides the exit status.
//!
//! Every error caused by what a user handed in (a file, a flag, a parameter)
//! is [`ErrorKind::BadInput`] and carries where it was found: the file, the
//! line (1-based) when there is one, and the field or key. The binary maps
//! `BadInput` to exit status 2 and everything else to 1.

use std::fmt;
use std::path::{Path, PathBuf};

/// What went wrong, coarsely: decides the exit status of the binary.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ErrorKind {
    /// The input is wrong: a file that is missing, malformed or out of range,
    /// a parameter that is NaN or negative, a start on a blocked cell.
    BadInput,
    /// The run itself failed (for example an output file could not be written).
    Failed,
}

/// An error with its location: file, line and field, each optional.
#[derive(Debug, Clone, PartialEq)]
pub struct Error {
    kind: ErrorKind,
    file: Option<PathBuf>,
    line: Option<usize>,
    field: Option<String>,
    message: String,
}

/// Result alias of the library.
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    /// A bad-input error with a message and no location yet.
    pub fn bad_input(message: impl Into<String>) -> Self {
        Error {
            kind: ErrorKind::BadInput,
            file: None,
            line: None,
            field: None,
            message: message.into(),
        }
    }

    /// A failure of the run itself.
    pub fn failed(message: impl Into<String>) -> Self {
        Error {
            kind: ErrorKind::Failed,
            file: None,
            line: None,
            field: None,
            message: message.into(),
        }
    }

    /// A parameter outside its valid range: names the parameter, the value and the range.
    /// Very large and very small magnitudes are shown in scientific notation
    /// (`1e-300`, not three hundred digits).
    pub fn out_of_range(field: &str, value: f64, range: &str) -> Self {
        Error::bad_input(format!(
            "{} is out of range, expected {range}",
            number(value)
        ))
        .with_field(field)
    }

    /// [`Error::out_of_range`] for a count or an index, shown exactly.
    pub fn out_of_range_count(field: &str, value: u64, range: &str) -> Self {
        Error::bad_input(format!("{value} is out of range, expected {range}")).with_field(field)
    }

    /// A file that could not be read (missing, unreadable): bad input.
    pub fn unreadable(path: &Path, err: &std::io::Error) -> Self {
        Error::bad_input(format!("cannot read file: {err}")).with_file(path)
    }

    /// Sets the file, keeping one already set.
    #[must_use]
    pub fn with_file(mut self, file: impl AsRef<Path>) -> Self {
        if self.file.is_none() {
            self.file = Some(file.as_ref().to_path_buf());
        }
        self
    }

    /// Sets the 1-based line, keeping one already set.
    #[must_use]
    pub fn with_line(mut self, line: usize) -> Self {
        if self.line.is_none() {
            self.line = Some(line);
        }
        self
    }

    /// Sets the field or key, keeping one already set.
    #[must_use]
    pub fn with_field(mut self, field: impl Into<String>) -> Self {
        if self.field.is_none() {
            self.field = Some(field.into());
        }
        self
    }

    /// Prefixes the field with a section name: `radius` becomes `robot.radius`.
    #[must_use]
    pub fn in_section(mut self, section: &str) -> Self {
        self.field = Some(match self.field.take() {
            Some(f) => format!("{section}.{f}"),
            None => section.to_string(),
        });
        self
    }

    /// The kind of the error.
    pub fn kind(&self) -> ErrorKind {
        self.kind
    }

    /// The file the error was found in, if any.
    pub fn file(&self) -> Option<&Path> {
        self.file.as_deref()
    }

    /// The 1-based line the error was found on, if any.
    pub fn line(&self) -> Option<usize> {
        self.line
    }

    /// The field or key the error concerns, if any.
    pub fn field(&self) -> Option<&str> {
        self.field.as_deref()
    }

    /// The message without location.
    pub fn message(&self) -> &str {
        &self.message
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(file) = &self.file {
            write!(f, "{}", file.display())?;
            if let Some(line) = self.line {
                write!(f, ":{line}")?;
            }
            write!(f, ": ")?;
        } else if let Some(line) = self.line {
            write!(f, "line {line}: ")?;
        }
        if let Some(field) = &self.field {
            write!(f, "{field}: ")?;
        }
        write!(f, "{}", self.message)
    }
}

impl std::error::Error for Error {}

/// A number as messages show it: plain digits from 1e-6 to 1e16 in
/// magnitude, scientific notation beyond (never 300 digits).
pub fn number(value: f64) -> String {
    if value != 0.0 && value.is_finite() && !(1e-6..1e16).contains(&value.abs()) {
        format!("{value:e}")
    } else {
        format!("{value}")
    }
}
