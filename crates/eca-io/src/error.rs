//! The one error type of the I/O libraries: [`Error`], a kind and a
//! one-line message.

use std::fmt;
use std::io;

/// What kind of failure an error is (the `eca` command maps it to its exit
/// code: 2, 1 and 0 in this order).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum ErrorKind {
    /// Bad input: an argument, a config file, a value.
    Input,
    /// Anything else: I/O failures, a solver that does not converge,
    /// internal errors.
    Failure,
    /// The reader of the output went away (`eca … | head`): not an error,
    /// a command ends quietly.
    BrokenPipe,
}

/// An error of the toolkit's I/O libraries (`eca-io`, `eca-fit`): a kind and
/// a one-line message that names the parameter (key, column, file), the
/// bad value and what is allowed.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Error {
    kind: ErrorKind,
    message: String,
    detail: Option<Box<Detail>>,
}

/// What a bad-input error is about, where it is known, for front ends that
/// show more than the message (the Python package's `ConfigError`
/// attributes). The message says the same in words.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Detail {
    /// The key (`mla.pitch`, `main.1.position`).
    pub key: Option<String>,
    /// The rejected value, as given or as the shortest text of the number.
    pub value: Option<String>,
    /// What is allowed, in words.
    pub allowed: Option<String>,
    /// The closest valid key, for an unknown one.
    pub closest: Option<String>,
}

impl Error {
    /// Bad input. Line breaks in `message` become spaces.
    pub fn input(message: impl Into<String>) -> Error {
        Error::new(ErrorKind::Input, message.into())
    }

    /// A failure that is not the user's input.
    pub fn failure(message: impl Into<String>) -> Error {
        Error::new(ErrorKind::Failure, message.into())
    }

    /// An I/O error while doing `context`; a broken pipe becomes
    /// [`ErrorKind::BrokenPipe`].
    pub fn io(context: impl fmt::Display, err: &io::Error) -> Error {
        if err.kind() == io::ErrorKind::BrokenPipe {
            Error::new(ErrorKind::BrokenPipe, String::new())
        } else {
            Error::new(ErrorKind::Failure, format!("{context}: {err}"))
        }
    }

    /// A CSV writer error while writing `context`.
    pub fn csv(context: impl fmt::Display, err: csv::Error) -> Error {
        match err.into_kind() {
            csv::ErrorKind::Io(e) => Error::io(context, &e),
            other => Error::failure(format!("{context}: {other:?}")),
        }
    }

    fn new(kind: ErrorKind, message: String) -> Error {
        let message = one_line(&message);
        Error {
            kind,
            message,
            detail: None,
        }
    }

    /// The same error with what it is about.
    pub fn with_detail(mut self, detail: Detail) -> Error {
        self.detail = Some(Box::new(detail));
        self
    }

    /// What the error is about, where known.
    pub fn detail(&self) -> Option<&Detail> {
        self.detail.as_deref()
    }

    /// The kind of error.
    pub fn kind(&self) -> ErrorKind {
        self.kind
    }

    /// The one-line message (empty for a broken pipe).
    pub fn message(&self) -> &str {
        &self.message
    }

    /// The same error with `prefix: ` in front of the message.
    pub fn context(mut self, prefix: impl fmt::Display) -> Error {
        if self.kind != ErrorKind::BrokenPipe {
            self.message = format!("{prefix}: {}", self.message);
        }
        self
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for Error {}

/// Collapses line breaks and runs of white space so that a message fits on
/// one line.
pub fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// Shorthand for results of the I/O libraries.
pub type Result<T, E = Error> = std::result::Result<T, E>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kinds() {
        assert_eq!(Error::input("x").kind(), ErrorKind::Input);
        assert_eq!(Error::failure("x").kind(), ErrorKind::Failure);
        let pipe = io::Error::from(io::ErrorKind::BrokenPipe);
        assert_eq!(Error::io("writing", &pipe).kind(), ErrorKind::BrokenPipe);
    }

    #[test]
    fn messages_are_one_line() {
        let e = Error::input("a\n  b\tc").context("ctx");
        assert_eq!(e.message(), "ctx: a b c");
    }
}
